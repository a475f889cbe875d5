//! Calibration on real motion-capture data: the three-section, nine-tendon robot of the
//! opencr-mujoco project (fixtures `fixtures/ftdcr_v4/`, MIT), identified by
//! [`cc_sensing::calibrate`] from its nominal geometry and its single-tendon pulls, beside the
//! figures opencr-mujoco's MuJoCo pipeline reaches on the same recordings.
//!
//! Not a result of the dissertation: its robot carries its motors on the modules, this one runs
//! every tendon from the base, which is what most laboratories' robots do.
//!
//! Rerun: `cargo run --release --example reproduce -- calibrate`.

use super::report::{Options, Result, Section, ensure, timing};
use crate::plot::{Panel, line_panels};
use cc_kinematics::Real;
use cc_kinematics::nalgebra::Vector3;
use cc_sensing::calibrate::{
    self, Calibration, CalibrationSettings, Evaluation, FitStatus, Model, Recording, Wiring,
};
use std::path::PathBuf;
use std::time::Duration;

/// The command that reruns these studies.
pub const COMMAND: &str = "cargo run --release --example reproduce -- calibrate";

/// Section lengths of the ftdcr robot as its data's README states them, m, base first.
pub const FTDCR_LENGTHS: [Real; 3] = [0.060, 0.0625, 0.064];
/// Tendon distance from the backbone, m.
pub const FTDCR_TENDON_DISTANCE: Real = 0.0045;
/// The marker beyond the tip along the tool axis, m.
pub const FTDCR_MARKER: Real = 0.008;

/// One of opencr-mujoco's figures on these recordings: mean-offset-aligned tip RMSE, m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OpencrFigure {
    /// What was evaluated.
    pub model: &'static str,
    /// Train recording, m.
    pub train: Real,
    /// Validation recording, m.
    pub val: Real,
}

/// opencr-mujoco's figures, measured with their code on these recordings (issue 13): their
/// MuJoCo model uncalibrated, the paper's calibrated configuration, their pipeline's output
/// (geometry step from the pulls, then a multistart Powell search over tendon pretensions, each
/// evaluation a quasi-static simulation; about 75–80 minutes on this machine), and the geometry
/// step alone (their best on validation).
pub const OPENCR: [OpencrFigure; 4] = [
    OpencrFigure {
        model: "MuJoCo, nominal",
        train: 0.128,
        val: 0.137,
    },
    OpencrFigure {
        model: "MuJoCo, paper's calibration",
        train: 0.00968,
        val: 0.01211,
    },
    OpencrFigure {
        model: "MuJoCo, pipeline output (75–80 min)",
        train: 0.00668,
        val: 0.00938,
    },
    OpencrFigure {
        model: "MuJoCo, geometry step alone",
        train: 0.00823,
        val: 0.00860,
    },
];

/// opencr-mujoco's best validation figure (the geometry step), m.
pub const OPENCR_BEST_VAL: Real = 0.00860;

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures/ftdcr_v4")
        .join(name)
}

/// The study: recordings, wiring, the model before and after the fit.
#[derive(Clone, Debug)]
pub struct FtdcrStudy {
    /// Training recording (pulls and the single- and two-section patterns).
    pub train: Recording,
    /// Validation recording (all three sections at once; never seen by the fit).
    pub val: Recording,
    /// Servo wiring and hole angles derived from the single-tendon pulls.
    pub wiring: Wiring,
    /// A constant prediction (the training tips' mean) on train and validation.
    pub constant: (Evaluation, Evaluation),
    /// The nominal model (the pulls' hole angles, the base at the first sample) before the fit.
    pub nominal: (Evaluation, Evaluation),
    /// The fit.
    pub calibration: Calibration,
    /// The calibrated model on the validation recording.
    pub val_eval: Evaluation,
}

/// A constant prediction's evaluation (aligned: the recording's spread about its own mean),
/// with the statistics of [`Model::evaluate`].
fn constant_eval(rec: &Recording, at: Vector3<Real>) -> Evaluation {
    let n = rec.len() as Real;
    let err: Vec<Vector3<Real>> = rec.tips.iter().map(|m| at - m).collect();
    let mean = err.iter().fold(Vector3::zeros(), |a, e| a + e) / n;
    let rms = |v: &[Vector3<Real>], off: Vector3<Real>| {
        (v.iter().map(|e| (e - off).norm_squared()).sum::<Real>() / n).sqrt()
    };
    let max = |off: Vector3<Real>| err.iter().map(|e| (e - off).norm()).fold(0.0, Real::max);
    Evaluation {
        rmse_m: rms(&err, Vector3::zeros()),
        rmse_aligned_m: rms(&err, mean),
        max_m: max(Vector3::zeros()),
        max_aligned_m: max(mean),
        mean_offset_m: [mean.x, mean.y, mean.z],
        samples: rec.len(),
        per_pattern: Default::default(),
        per_family: Default::default(),
        predictions: vec![at; rec.len()],
    }
}

/// Runs the study: reads the fixtures, derives the wiring, fits with the default settings.
///
/// # Errors
/// A fixture cannot be read, or the fit fails.
pub fn ftdcr_study() -> Result<FtdcrStudy> {
    let train = Recording::read_ftdcr(fixture("train.csv"))?;
    let val = Recording::read_ftdcr(fixture("val.csv"))?;
    let pulls = Recording::read_ftdcr(fixture("tendon_pull.csv"))?;
    let nominal_robot =
        calibrate::nominal_robot(&FTDCR_LENGTHS, FTDCR_TENDON_DISTANCE, FTDCR_MARKER)?;
    let wiring = calibrate::derive_wiring(&pulls, &nominal_robot)?;
    let mut m0 = Model::with_wiring(&nominal_robot, &wiring)?;
    m0.place_base(train.tips[0]);
    let nominal = (m0.evaluate(&train)?, m0.evaluate(&val)?);
    let mean = train.tips.iter().fold(Vector3::zeros(), |a, t| a + t) / train.len() as Real;
    let constant = (constant_eval(&train, mean), constant_eval(&val, mean));
    let calibration = calibrate::calibrate(&m0, &train, &CalibrationSettings::default())?;
    let val_eval = calibration.model.evaluate(&val)?;
    Ok(FtdcrStudy {
        train,
        val,
        wiring,
        constant,
        nominal,
        calibration,
        val_eval,
    })
}

fn mm(v: Real) -> String {
    format!("{:.2}", v * 1e3)
}

/// A parameter's value and uncertainties in the unit a reader expects.
fn shown(group: calibrate::Group, v: Real) -> (Real, &'static str) {
    use calibrate::Group as G;
    match group {
        G::BaseTilt | G::HoleAngle => (v.to_degrees(), "°"),
        G::TendonCompliance | G::AxialCompliance => (v * 1e6, "mm²"),
        G::Bending | G::Gain => (v, ""),
        _ => (v * 1e3, "mm"),
    }
}

impl FtdcrStudy {
    fn section(&self, opts: &Options) -> Result<Section> {
        let c = &self.calibration;
        let v = &self.val_eval;
        ensure(c.status == FitStatus::Converged, || {
            format!("the fit ended {:?}", c.status)
        })?;
        ensure(v.rmse_aligned_m <= 0.006, || {
            format!("validation RMSE {} m above the 6 mm goal", v.rmse_aligned_m)
        })?;
        ensure(v.rmse_aligned_m < OPENCR_BEST_VAL, || {
            "not below opencr-mujoco's best validation figure".into()
        })?;
        ensure(
            self.nominal.1.rmse_aligned_m > v.rmse_aligned_m
                && self.constant.1.rmse_aligned_m > self.nominal.1.rmse_aligned_m,
            || "the fit does not improve on the nominal model, or the nominal on a constant".into(),
        )?;
        let mut s = Section::new("Calibration on the real ftdcr robot", COMMAND);
        s.line(format!(
            "Motion capture of a real three-section robot with nine tendons all routed from the \
             base (opencr-mujoco's ftdcr_v4 recordings, MIT; `fixtures/ftdcr_v4/`): {} training \
             samples (single-tendon pulls, one and two sections at a time), {} validation \
             samples (all three sections at once, never seen by the fit). The robot starts from \
             its nominal geometry (lengths 60, 62.5, 64 mm, tendons 4.5 mm out) and the servo \
             wiring and hole angles derived from the pulls; `cc_sensing::calibrate` fits {} \
             parameters by Levenberg–Marquardt with an analytic Jacobian in {} iterations \
             ({} model evaluations), {} on one core. Tip RMSE, mm; «aligned» removes the mean \
             offset (opencr-mujoco's metric).",
            self.train.len(),
            self.val.len(),
            c.parameters.iter().filter(|p| !p.fixed).count(),
            c.iterations,
            c.evaluations,
            timing(Duration::from_secs_f64(c.fit_time_s)),
        ));
        let mut rows = vec![vec![
            "constant prediction (training mean)".into(),
            mm(self.constant.0.rmse_aligned_m),
            mm(self.constant.0.rmse_m),
            mm(self.constant.1.rmse_aligned_m),
            mm(self.constant.1.rmse_m),
            mm(self.constant.1.max_m),
        ]];
        for f in OPENCR {
            rows.push(vec![
                format!("opencr-mujoco: {}", f.model),
                mm(f.train),
                "".into(),
                mm(f.val),
                "".into(),
                "".into(),
            ]);
        }
        rows.push(vec![
            "this model, nominal (slack rule, no fit)".into(),
            mm(self.nominal.0.rmse_aligned_m),
            mm(self.nominal.0.rmse_m),
            mm(self.nominal.1.rmse_aligned_m),
            mm(self.nominal.1.rmse_m),
            mm(self.nominal.1.max_m),
        ]);
        rows.push(vec![
            "this model, calibrated".into(),
            mm(c.train.rmse_aligned_m),
            mm(c.train.rmse_m),
            mm(v.rmse_aligned_m),
            mm(v.rmse_m),
            mm(v.max_m),
        ]);
        s.table(
            &[
                "model",
                "train aligned",
                "train",
                "val aligned",
                "val",
                "val max",
            ],
            &rows,
        );
        s.line(format!(
            "Wiring from the pulls (servo of tendons 0–8): {}; hole numbering {:?}; hole \
             angles {} ° before the fit.",
            self.wiring
                .channels
                .iter()
                .map(|c| c.trim_start_matches("servo_").trim_end_matches("_mm"))
                .collect::<Vec<_>>()
                .join(", "),
            self.wiring.numbering,
            self.wiring
                .hole_angle
                .iter()
                .map(|a| format!("{:.1}", a.to_degrees()))
                .collect::<Vec<_>>()
                .join(", "),
        ));
        s.line("");
        s.line(
            "Identified parameters: value ± Gauss–Newton sd [pattern-cluster sandwich sd, the \
             one to quote: residuals within a pattern are correlated].",
        );
        let prow: Vec<Vec<String>> = c
            .parameters
            .iter()
            .filter(|p| !p.fixed)
            .map(|p| {
                let (val, unit) = shown(p.group, p.value);
                let (gn, _) = shown(p.group, p.sd_gauss_newton);
                let (cl, _) = shown(p.group, p.sd_cluster);
                let digits = if unit == "°" || unit.is_empty() {
                    2
                } else {
                    3
                };
                vec![
                    p.name.clone(),
                    format!("{val:.digits$} {unit}"),
                    format!("{gn:.digits$}"),
                    format!("{cl:.digits$}"),
                ]
            })
            .collect();
        s.table(&["parameter", "value", "GN sd", "cluster sd"], &prow);
        let corr: Vec<Vec<String>> = c
            .correlations
            .iter()
            .take(6)
            .map(|k| vec![format!("{} ~ {}", k.a, k.b), format!("{:+.2}", k.value)])
            .collect();
        s.line(format!(
            "What the data cannot separate: the strongest correlations (condition number of JᵀJ \
             {:.1e}).",
            c.condition_number
        ));
        s.table(&["parameters", "correlation"], &corr);
        let mut fam: Vec<Vec<String>> = Vec::new();
        for (name, e) in [("train", &c.train), ("val", v)] {
            for (f, p) in &e.per_family {
                fam.push(vec![
                    name.into(),
                    f.clone(),
                    p.samples.to_string(),
                    mm(p.rmse_aligned_m),
                    mm(p.max_aligned_m),
                ]);
            }
        }
        s.line("Residual per pattern family (aligned with the whole recording's mean offset):");
        s.table(&["set", "family", "samples", "RMSE", "max"], &fam);
        let worst = |e: &Evaluation, fam: bool| {
            let map = if fam { &e.per_family } else { &e.per_pattern };
            map.iter()
                .max_by(|a, b| a.1.rmse_aligned_m.total_cmp(&b.1.rmse_aligned_m))
                .map(|(k, p)| (k.clone(), p.rmse_aligned_m))
                .unwrap_or_default()
        };
        let (wv, rv) = worst(v, false);
        let (wt, rt) = worst(&c.train, true);
        s.line(format!(
            "What remains: the worst validation pattern is {wv} ({} mm); validation drives all \
             three sections at once, which no training pattern does. The hardest training family \
             is {wt} ({} mm).",
            mm(rv),
            mm(rt)
        ));
        s.line("");
        let name = "calibrate_ftdcr_val_paths.svg";
        if let Some(path) = opts.plot_path(name)? {
            let series = |tips: &[Vector3<Real>], a: usize, b: usize| -> Vec<(Real, Real)> {
                tips.iter().map(|t| (t[a] * 1e3, t[b] * 1e3)).collect()
            };
            let m0 = &self.nominal.1.predictions;
            let m1 = &v.predictions;
            let meas = &self.val.tips;
            let panel = |title: &str, pred: &[Vector3<Real>], a: usize, b: usize, yl: &str| Panel {
                title: title.into(),
                x_label: if a == 0 { "x (mm)" } else { "y (mm)" }.into(),
                y_label: yl.into(),
                series: vec![
                    ("measured".into(), series(meas, a, b)),
                    ("predicted".into(), series(pred, a, b)),
                ],
            };
            line_panels(
                &path,
                (900, 760),
                2,
                &[
                    panel("top view, nominal", m0, 0, 1, "y (mm)"),
                    panel("top view, calibrated", m1, 0, 1, "y (mm)"),
                    panel("side view, nominal", m0, 0, 2, "z (mm)"),
                    panel("side view, calibrated", m1, 0, 2, "z (mm)"),
                ],
            )?;
        }
        s.plot(name);
        Ok(s)
    }
}

/// The sections of this area.
///
/// # Errors
/// A study fails or a claim it prints does not hold.
pub fn sections(opts: &Options) -> Result<Vec<Section>> {
    Ok(vec![ftdcr_study()?.section(opts)?])
}
