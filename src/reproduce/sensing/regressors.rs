//! Table 4.2, Figs. 4.8, 4.9 and 4.11: the KNN and MLP regressors without and with external
//! load.

use super::{
    COMMAND, FIG_4_11_KAPPA_RMS, SensingStudy, TABLE_4_2_BEST, TABLE_4_2_WORST, module_data,
    paragraph, rms_cells, table_4_1_knn, table_units,
};
use crate::plot::{Panel, line_panels};
use crate::reproduce::report::{Options, Result, Section, ensure, timing};
use cc_kinematics::{ArcParams, Real};
use cc_sensing::dataset::{FeatureSet, Sample};
use cc_sensing::eval::{Rms, evaluate};
use cc_sensing::mlp::TrainingReport;
use cc_sensing::{Knn, Mlp, ShapeEstimator, TrainStatus};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::{Duration, Instant};

/// A regressor of chapter 4.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// K nearest neighbours, [`table_4_1_knn`].
    Knn,
    /// Radial-basis MLP, [`table_4_1_mlp`](super::table_4_1_mlp) with the study's training budget.
    Mlp,
}

impl Method {
    /// `KNN` or `MLP`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Knn => "KNN",
            Self::Mlp => "MLP",
        }
    }
}

/// One trained regressor and its errors.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelRun {
    /// The regressor.
    pub method: Method,
    /// Its features.
    pub features: FeatureSet,
    /// The module it was trained and tested on.
    pub module: u32,
    /// RMS on the module's test sweep.
    pub test: Rms,
    /// RMS on the module's load cases (`kappa_per_m` is Fig. 4.11's figure).
    pub load: Rms,
    /// The MLP's training report.
    pub training: Option<TrainingReport>,
    /// Wall-clock training time (machine-dependent).
    pub training_time: Duration,
}

impl ModelRun {
    /// `KNN / encoder / 0`.
    pub fn label(&self) -> String {
        format!(
            "{} / {} / {}",
            self.method.name(),
            self.features.name(),
            self.module
        )
    }
}

/// Predictions against truth on module 0's test sweep, encoder features (Fig. 4.8).
#[derive(Clone, Debug, PartialEq)]
pub struct Predictions {
    /// The test samples (their labels are the truth).
    pub samples: Vec<Sample>,
    /// The KNN's estimates.
    pub knn: Vec<ArcParams>,
    /// The MLP's estimates.
    pub mlp: Vec<ArcParams>,
}

/// The figures of [`regressors`].
#[derive(Clone, Debug, PartialEq)]
pub struct RegressorResults {
    /// The configuration.
    pub study: SensingStudy,
    /// Training, test and load samples per module.
    pub sizes: [usize; 3],
    /// Every regressor, in the order module, features, KNN then MLP.
    pub runs: Vec<ModelRun>,
    /// Fig. 4.8's predictions, when encoder features were studied.
    pub predictions: Option<Predictions>,
}

impl RegressorResults {
    /// The run of `method` on `features` and `module`.
    pub fn run(&self, method: Method, features: FeatureSet, module: u32) -> Option<&ModelRun> {
        self.runs
            .iter()
            .find(|r| r.method == method && r.features == features && r.module == module)
    }

    /// The best and the worst run per parameter `s`, `θ`, `φ` on the test sweeps (the first
    /// one on ties), or `None` without runs.
    pub fn extremes(&self) -> Option<[(&ModelRun, &ModelRun); 3]> {
        let first = self.runs.first()?;
        let value = |r: &ModelRun, i: usize| [r.test.s_m, r.test.theta_rad, r.test.phi_rad][i];
        Some(std::array::from_fn(|i| {
            let (mut best, mut worst) = (first, first);
            for r in &self.runs {
                if value(r, i) < value(best, i) {
                    best = r;
                }
                if value(r, i) > value(worst, i) {
                    worst = r;
                }
            }
            (best, worst)
        }))
    }
}

/// Regressor studies already computed in this process (they are deterministic, and the
/// default one costs about 100 s in release).
static REGRESSOR_RUNS: Mutex<Vec<Arc<RegressorResults>>> = Mutex::new(Vec::new());

/// The figures of [`regressors`] for `study`: Table 4.1's KNN and MLP per module and feature
/// set, their RMS on the test sweep and under load. Computed once per process and
/// configuration (the figures are deterministic; only the training times would differ).
///
/// # Errors
/// `study` has no module or no feature set, or training fails.
pub fn regressor_results(study: &SensingStudy) -> Result<Arc<RegressorResults>> {
    ensure(study.modules > 0 && !study.features.is_empty(), || {
        format!("the regressor study needs a module and a feature set: {study:?}")
    })?;
    let mut done = REGRESSOR_RUNS
        .lock()
        .unwrap_or_else(PoisonError::into_inner);
    if let Some(r) = done.iter().find(|r| r.study == *study) {
        return Ok(Arc::clone(r));
    }
    let mut runs = Vec::new();
    let mut sizes = [0; 3];
    let mut predictions = None;
    for m in 0..study.modules {
        let data = module_data(m)?;
        sizes = [data.train.len(), data.test.len(), data.load.len()];
        for &features in &study.features {
            let knn = Knn::train(&data.train, features, table_4_1_knn())?;
            let t = Instant::now();
            let mlp = Mlp::train(&data.train, features, &study.mlp(features))?;
            let mlp_time = t.elapsed();
            for (method, model, training, time) in [
                (
                    Method::Knn,
                    &knn as &dyn ShapeEstimator,
                    None,
                    Duration::ZERO,
                ),
                (Method::Mlp, &mlp, Some(*mlp.report()), mlp_time),
            ] {
                runs.push(ModelRun {
                    method,
                    features,
                    module: m,
                    test: evaluate(model, &data.test.samples),
                    load: evaluate(model, &data.load.samples),
                    training,
                    training_time: time,
                });
            }
            if m == 0 && features == FeatureSet::Encoder {
                predictions = Some(Predictions {
                    samples: data.test.samples.clone(),
                    knn: knn.estimate_batch(&data.test.samples),
                    mlp: mlp.estimate_batch(&data.test.samples),
                });
            }
        }
    }
    let results = Arc::new(RegressorResults {
        study: study.clone(),
        sizes,
        runs,
        predictions,
    });
    done.push(Arc::clone(&results));
    Ok(results)
}

/// Three panels (`s`, `θ`, `φ`) of `predicted` against the labels of `samples`, titled
/// `"{what}: arc length"` and so on, against the sample index (like Fig. 4.8).
pub fn prediction_panels(
    what: &str,
    x_label: &str,
    samples: &[Sample],
    predicted: &[ArcParams],
) -> Vec<Panel> {
    type Get = fn(&ArcParams) -> Real;
    let parts: [(&str, &str, Get); 3] = [
        ("arc length", "s (mm)", |a| 1e3 * a.length),
        ("bending angle", "θ (°)", |a| a.bend_angle().to_degrees()),
        ("bending direction", "φ (°)", |a| {
            a.bend_direction
                .rem_euclid(std::f64::consts::TAU)
                .to_degrees()
        }),
    ];
    parts
        .iter()
        .map(|(title, unit, f)| Panel {
            title: format!("{what}: {title}"),
            x_label: x_label.into(),
            y_label: (*unit).into(),
            series: vec![
                (
                    "truth".into(),
                    samples
                        .iter()
                        .enumerate()
                        .map(|(i, s)| (i as Real, f(&s.arc())))
                        .collect(),
                ),
                (
                    "predicted".into(),
                    predicted
                        .iter()
                        .enumerate()
                        .map(|(i, a)| (i as Real, f(&a.canonical())))
                        .collect(),
                ),
            ],
        })
        .collect()
}

fn status_text(r: &TrainingReport) -> String {
    let status = match r.status {
        TrainStatus::EpochLimit => "epoch limit",
        TrainStatus::MuLimit => "μ limit",
        TrainStatus::SmallGradient => "small gradient",
    };
    format!(
        "{status} after {} epochs, γ = {:.0} of {} weights",
        r.epochs, r.effective_parameters, r.parameters
    )
}

/// Table 4.2, Figs. 4.8, 4.9 and 4.11 at the configuration of `RESULTS.md`
/// ([`regressors_with`] for another).
///
/// # Errors
/// A claim of the section does not hold, training fails, or the picture cannot be written.
pub fn regressors(opts: &Options) -> Result<Section> {
    regressors_with(&SensingStudy::default(), opts)
}

/// [`regressors`] for `study`. The predictions of Fig. 4.8 go to `fig_4_8.svg` when
/// `opts.plots` is set.
///
/// # Errors
/// As [`regressors`].
pub fn regressors_with(study: &SensingStudy, opts: &Options) -> Result<Section> {
    let r = regressor_results(study)?;
    let mut sec = Section::new(
        "Shape regressors without and with external load (Table 4.2, Figs. 4.8, 4.9, 4.11)",
        COMMAND,
    );
    let [n_train, n_test, n_load] = r.sizes;
    let mlp_samples = r
        .runs
        .iter()
        .find_map(|m| m.training.map(|t| t.samples))
        .unwrap_or(0);
    paragraph(
        &mut sec,
        format!(
            "{} module(s), each its own fabrication draw: {n_train} training samples (the spiral \
         sweep of section 4.2.2), {n_test} test samples (section 4.2.4's coarser sweep) and \
         {n_load} load readings (Fig. 4.5's templates). KNN: Table 4.1 (one Euclidean \
         neighbour, standardized features). MLP: Table 4.1's layers, radbas, Levenberg–Marquardt \
         with Bayesian regularization, {mlp_samples} training samples, at most {} epochs.",
            study.modules, study.epochs
        ),
    );
    let rows: Vec<Vec<String>> = r
        .runs
        .iter()
        .map(|m| {
            let mut row = vec![m.label()];
            row.extend(rms_cells(&m.test));
            row.push(m.training.as_ref().map_or_else(String::new, |t| {
                format!("{}, {}", status_text(t), timing(m.training_time))
            }));
            row
        })
        .collect();
    sec.table(
        &[
            "model / features / module",
            "s (mm)",
            "θ (°)",
            "φ (°)",
            "MLP training",
        ],
        &rows,
    );

    let extremes = r.extremes().ok_or("the regressor study has no runs")?;
    let rows: Vec<Vec<String>> = ["s", "θ", "φ"]
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let unit = if i == 0 { " mm" } else { "°" };
            let ours =
                |m: &ModelRun| format!("{:.2}{unit} ({})", table_units(&m.test)[i], m.label());
            let (best, worst) = extremes[i];
            vec![
                (*p).to_owned(),
                ours(best),
                format!("{} {}{unit}", TABLE_4_2_BEST[i].0, TABLE_4_2_BEST[i].1),
                ours(worst),
                format!("{} {}{unit}", TABLE_4_2_WORST[i].0, TABLE_4_2_WORST[i].1),
            ]
        })
        .collect();
    sec.table(
        &[
            "parameter",
            "best here",
            "dissertation best",
            "worst here",
            "dissertation worst",
        ],
        &rows,
    );

    paragraph(
        &mut sec,
        "External load: curvature RMS over the templates (Fig. 4.11).",
    );
    let rows: Vec<Vec<String>> = r
        .runs
        .iter()
        .map(|m| {
            let printed = FIG_4_11_KAPPA_RMS
                .iter()
                .find(|p| p.0 == m.features)
                .map_or(
                    Real::NAN,
                    |p| if m.method == Method::Knn { p.1 } else { p.2 },
                );
            vec![
                m.label(),
                format!("{:.3}", m.load.kappa_per_m),
                format!("{printed:.3}"),
            ]
        })
        .collect();
    sec.table(
        &[
            "model / features / module",
            "κ RMS (1/m)",
            "dissertation (1/m)",
        ],
        &rows,
    );

    check_regressor_claims(&r, &mut sec)?;

    if let (Some(p), Some(path)) = (&r.predictions, opts.plot_path("fig_4_8.svg")?) {
        let mut panels =
            prediction_panels("KNN, encoder features", "test sample", &p.samples, &p.knn);
        panels.extend(prediction_panels(
            "MLP, encoder features",
            "test sample",
            &p.samples,
            &p.mlp,
        ));
        line_panels(&path, (1500, 700), 3, &panels)?;
        paragraph(
            &mut sec,
            "Predictions against truth on module 0's test sweep, encoder features (Fig. 4.8):",
        );
        sec.plot("fig_4_8.svg");
    }
    Ok(sec)
}

/// The claims of [`regressors`], written into `sec` and checked, each on module 0 and only
/// where the feature sets it needs were studied.
fn check_regressor_claims(r: &RegressorResults, sec: &mut Section) -> Result<()> {
    let get = |m, f| r.run(m, f, 0);
    let mut claims = Vec::new();
    if let Some(k) = get(Method::Knn, FeatureSet::Encoder) {
        claims.push("the encoder KNN is sub-millimetre and sub-degree in s and θ, below 5° in φ");
        let t = &k.test;
        ensure(
            t.s_m < 1e-3 && t.theta_rad < 1f64.to_radians() && t.phi_rad < 5f64.to_radians(),
            || format!("KNN on encoders should be sub-mm and sub-degree: {t:?}"),
        )?;
        ensure(k.load.kappa_per_m > 4.0, || {
            format!("encoders should not see the load: {:?}", k.load)
        })?;
        claims
            .push("encoders cannot see the load (the encoder KNN's curvature error exceeds 4 1/m)");
    }
    if let (Some(k), Some(m)) = (
        get(Method::Knn, FeatureSet::Encoder),
        get(Method::Mlp, FeatureSet::Encoder),
    ) {
        claims.push(
            "unlike in the dissertation, the encoder MLP beats the encoder KNN in s, θ and φ",
        );
        let (a, b) = (&m.test, &k.test);
        ensure(
            a.s_m < b.s_m && a.theta_rad < b.theta_rad && a.phi_rad < b.phi_rad,
            || format!("encoder MLP {a:?} vs KNN {b:?}"),
        )?;
    }
    if let (Some(e), Some(m)) = (
        get(Method::Knn, FeatureSet::Encoder),
        get(Method::Knn, FeatureSet::Magnet),
    ) {
        claims.push("the magnet sees the load (the magnet KNN's curvature error is below the encoder KNN's)");
        ensure(m.load.kappa_per_m < e.load.kappa_per_m, || {
            format!(
                "magnet KNN {:?} vs encoder KNN {:?} under load",
                m.load, e.load
            )
        })?;
    }
    if let (Some(e), Some(b)) = (
        get(Method::Mlp, FeatureSet::Encoder),
        get(Method::Mlp, FeatureSet::Both),
    ) {
        claims
            .push("adding the magnet to the encoders lowers the MLP's curvature error under load");
        ensure(b.load.kappa_per_m < e.load.kappa_per_m, || {
            format!(
                "combined MLP {:?} vs encoder MLP {:?} under load",
                b.load, e.load
            )
        })?;
    }
    if let (Some(m), Some(b)) = (
        get(Method::Mlp, FeatureSet::Magnet),
        get(Method::Mlp, FeatureSet::Both),
    ) {
        claims.push(
            "unlike in the dissertation, the magnet-only MLP, not the combined one, has the \
             lowest curvature error of the MLPs under load",
        );
        ensure(m.load.kappa_per_m < b.load.kappa_per_m, || {
            format!(
                "magnet MLP {:?} vs combined MLP {:?} under load",
                m.load, b.load
            )
        })?;
    }
    let extremes = r.extremes().ok_or("the regressor study has no runs")?;
    let best: [Real; 3] = std::array::from_fn(|i| table_units(&extremes[i].0.test)[i]);
    claims.push(
        "the best model here is at least as accurate as the dissertation's best in each parameter",
    );
    for (i, v) in best.iter().enumerate() {
        ensure(*v <= TABLE_4_2_BEST[i].1, || {
            format!("best here {v} above Table 4.2's {:?}", TABLE_4_2_BEST[i])
        })?;
    }
    paragraph(sec, format!("Checked: {}.", claims.join("; ")));
    Ok(())
}
