//! Chapter 4 (proprioceptive shape sensing) and section 2.4.4 (shape from motion capture),
//! reproduced in simulation.
//!
//! The library ([`cc_sensing`]) holds the methods: the sensor models, the simulated dataset of
//! a module along any sweep, the KNN and MLP regressors, the plate estimator. This module holds
//! the dissertation's choices (the hyper-parameters of Table 4.1, the coarser test sweep of
//! section 4.2.4, the curvature templates of Fig. 4.5), the figures it printed, and the studies
//! that put ours beside them:
//!
//! | study | dissertation | what |
//! | --- | --- | --- |
//! | [`mocap`] | section 2.4.4 | the printed plate formulas against the library's estimator, with tracker noise |
//! | [`regressors`] | Table 4.2, Figs. 4.8, 4.9, 4.11 | KNN and MLP on encoder, magnet and combined features, without and with external load |
//! | [`density`] | Fig. 4.10, Table 4.3 | KNN against the density of its training set |
//! | [`cross_module`] | section 4.4 | KNN trained on one module, tested on another fabrication draw |
//!
//! [`sections`] runs them in that order, at the configuration of `RESULTS.md`
//! ([`SensingStudy::default`]); `cargo run --release --example reproduce -- sensing` writes them.
//! Each study also has a function returning its typed figures (`*_results`), which the tests
//! check.
//!
//! Data: per module, the training sweep ([`SpiralSweep::default`], 17 208 points), the test
//! sweep ([`test_sweep`], 576 points) and the load cases ([`fig_4_5_load_cases`], 15
//! readings), each with its own noise seed ([`module_data`]).

use crate::plot::{Panel, line_panels};
use crate::reproduce::report::{Options, Result, Section, ensure, timing};
use cc_kinematics::math::pose;
use cc_kinematics::{ArcParams, Pose, Real, Section as KinematicSection, Vec3};
use cc_sensing::dataset::{
    Dataset, DatasetSettings, FeatureSet, LoadCases, Sample, SampleKind, SpiralSweep,
};
use cc_sensing::eval::{Rms, angle_difference, evaluate};
use cc_sensing::mlp::TrainingReport;
use cc_sensing::{
    Distance, Knn, KnnSettings, Mlp, MlpSettings, SensingError, ShapeEstimator, TrainStatus,
};
use nalgebra::Rotation3;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, Normal};
use std::f64::consts::PI;
use std::sync::{Arc, Mutex, PoisonError};
use std::time::{Duration, Instant};

/// The command that reruns these studies.
pub const COMMAND: &str = "cargo run --release --example reproduce -- sensing";

/// Table 4.1's KNN: one neighbour, Euclidean distance. The table does not say whether the
/// features were standardized; they are here (the library's default), so that encoder counts
/// do not swamp the magnetometer's tesla in the combined set.
pub fn table_4_1_knn() -> KnnSettings {
    KnnSettings {
        k: 1,
        distance: Distance::Euclidean,
        ..KnnSettings::default()
    }
}

/// Table 4.1's hidden layers: `[30, 15]` (encoder only), `[30, 30]` (magnet only),
/// `[36, 18, 9]` (encoder and magnet).
pub fn table_4_1_hidden(features: FeatureSet) -> Vec<usize> {
    match features {
        FeatureSet::Encoder => vec![30, 15],
        FeatureSet::Magnet => vec![30, 30],
        FeatureSet::Both => vec![36, 18, 9],
    }
}

/// Table 4.1's MLP for `features`: its hidden layers, every other setting the library's
/// default (`trainbr`'s `mu` schedule; radbas units are the library's only kind).
pub fn table_4_1_mlp(features: FeatureSet) -> MlpSettings {
    MlpSettings {
        hidden: table_4_1_hidden(features),
        ..MlpSettings::default()
    }
}

/// The test sweep of section 4.2.4, "with coarser increments on the desired arc parameters
/// and still within the range of the training data": the training sweep's four length levels
/// (0.12, 0.13, 0.14, 0.15 m), two turns per level, 72 points per turn (5°), one pass, `φ`
/// offset by half a step. 576 points.
///
/// The length levels coincide with the training levels on purpose: the dissertation's KNN
/// length error of 0.18 mm is impossible with a one-neighbour search if test lengths fell
/// between training levels 10 mm apart (the error would be up to 5 mm), so its test lengths
/// must have been commanded on the training grid.
pub fn test_sweep() -> SpiralSweep {
    SpiralSweep {
        turns_per_level: 2,
        points_per_turn: 72,
        passes: 1,
        offset: 0.5,
        ..SpiralSweep::default()
    }
}

/// The external-load experiment of section 4.2.4 with Fig. 4.5's curvature templates: the
/// module is commanded to `(0.14 m, π/9, 0)` and pushed onto templates of κ ∈ [3.74, 11.22] 1/m
/// at s = 0.14 m, i.e. θ ∈ [π/6, π/2], each "repeated three times". The number of templates is
/// not stated; five equally spaced angles are used (π/6, π/4, π/3, 5π/12, π/2).
pub fn fig_4_5_load_cases() -> LoadCases {
    LoadCases {
        commanded: ArcParams::from_bend_angle(0.14, PI / 9.0, 0.0),
        template_bend_angles: (0..5).map(|i| PI / 6.0 + i as Real * PI / 12.0).collect(),
        repeats: 3,
    }
}

/// Table 4.2 as printed: the best model per arc parameter `s`, `θ`, `φ` and its RMS in mm,
/// degrees and degrees. The labels are the table's: `M` is the magnet-only set (the worst
/// rows); the table does not define `C` and `CM`.
pub const TABLE_4_2_BEST: [(&str, Real); 3] = [("KNN-CM", 0.18), ("KNN-C", 0.29), ("KNN-C", 1.87)];

/// Table 4.2's worst models, as [`TABLE_4_2_BEST`].
pub const TABLE_4_2_WORST: [(&str, Real); 3] =
    [("MLP-M", 15.48), ("MLP-M", 13.37), ("MLP-M", 110.2)];

/// Fig. 4.11's curvature RMS under external load as printed in section 4.3, 1/m:
/// `(features, KNN, MLP)`.
pub const FIG_4_11_KAPPA_RMS: [(FeatureSet, Real, Real); 3] = [
    (FeatureSet::Encoder, 5.891, 5.855),
    (FeatureSet::Magnet, 4.337, 3.014),
    (FeatureSet::Both, 5.524, 3.198),
];

/// Table 4.3 as printed: percent change of the KNN's RMS from the densest to the sparsest
/// training set, rows `s`, `θ`, `φ`, columns encoder, magnet, both.
pub const TABLE_4_3_PERCENT: [[Real; 3]; 3] =
    [[87.2, 16.8, 84.2], [94.9, -1.0, 90.4], [84.4, 17.8, 86.2]];

/// The sparser training sets of Fig. 4.10: every `n`-th sample of the densest.
pub const FIG_4_10_EVERY_NTH: [usize; 6] = [1, 10, 20, 30, 40, 50];

/// The options of the chapter 4 studies. [`Default`] is the configuration of `RESULTS.md`
/// (about 100 s in release on two cores, nearly all of it MLP training).
#[derive(Clone, Debug, PartialEq)]
pub struct SensingStudy {
    /// Training samples per MLP, evenly spaced over the training sweep (default: `Some(1000)`;
    /// `None` = all 17 208). An epoch costs `O(n N²)` for `n` samples and `N` weights.
    pub mlp_samples: Option<usize>,
    /// MLP epoch limit (default: 40; `trainbr`'s is 1000).
    pub epochs: usize,
    /// Modules of the regressor study, each its own fabrication draw (default: 1; chapter 4
    /// had two). The cross-module study always uses modules 0 and 1.
    pub modules: u32,
    /// Feature sets of the regressor study (default: all three, in the dissertation's order).
    pub features: Vec<FeatureSet>,
    /// Initial `α` of the MLPs' Bayesian regularization (default: 0, Foresee & Hagan).
    pub initial_alpha: Real,
}

impl Default for SensingStudy {
    fn default() -> Self {
        Self {
            mlp_samples: Some(1000),
            epochs: 40,
            modules: 1,
            features: FeatureSet::ALL.to_vec(),
            initial_alpha: 0.0,
        }
    }
}

impl SensingStudy {
    /// Every training sample and 300 epochs: hours on two cores (an epoch of the 1143-weight
    /// magnet network on all samples costs about 13 s).
    pub fn full() -> Self {
        Self {
            mlp_samples: None,
            epochs: 300,
            ..Self::default()
        }
    }

    /// The MLP settings of `features`: Table 4.1's layers with this study's training budget.
    pub fn mlp(&self, features: FeatureSet) -> MlpSettings {
        MlpSettings {
            epochs: self.epochs,
            max_samples: self.mlp_samples,
            initial_alpha: self.initial_alpha,
            ..table_4_1_mlp(features)
        }
    }
}

/// One module's data: training sweep, test sweep, and load cases.
#[derive(Clone, Debug)]
pub struct ModuleData {
    /// The module (its fabrication draw).
    pub module: u32,
    /// The training sweep ([`SpiralSweep::default`]), noise seed `100 + module`.
    pub train: Dataset,
    /// The test sweep ([`test_sweep`]), noise seed `200 + module`.
    pub test: Dataset,
    /// The load cases ([`fig_4_5_load_cases`]), noise seed `300 + module`.
    pub load: Dataset,
}

/// The data of `module` (module docs).
///
/// # Errors
/// A dataset cannot be generated (never for the presets).
pub fn module_data(module: u32) -> Result<ModuleData> {
    let base = DatasetSettings {
        module,
        seed: 100 + u64::from(module),
        ..DatasetSettings::default()
    };
    let train = base.generate()?;
    let test = DatasetSettings {
        sweep: test_sweep(),
        seed: 200 + u64::from(module),
        ..base.clone()
    }
    .generate()?;
    // The load cases follow a one-point sweep, which is dropped.
    let load = DatasetSettings {
        sweep: SpiralSweep {
            s_levels: 1,
            turns_per_level: 1,
            points_per_turn: 1,
            passes: 1,
            ..test_sweep()
        },
        load: Some(fig_4_5_load_cases()),
        seed: 300 + u64::from(module),
        ..base
    }
    .generate()?
    .of_kind(SampleKind::Load);
    Ok(ModuleData {
        module,
        train,
        test,
        load,
    })
}

/// Appends `text` to the body as a Markdown paragraph.
fn paragraph(sec: &mut Section, text: impl AsRef<str>) {
    sec.line(text).line("");
}

/// `(s, θ, φ)` of `r` in the units of the dissertation's tables: mm, degrees, degrees.
fn table_units(r: &Rms) -> [Real; 3] {
    [
        1e3 * r.s_m,
        r.theta_rad.to_degrees(),
        r.phi_rad.to_degrees(),
    ]
}

/// [`table_units`] with two decimals, as table cells.
fn rms_cells(r: &Rms) -> [String; 3] {
    table_units(r).map(|v| format!("{v:.2}"))
}

// ---------------------------------------------------------------------------------------------
// Section 2.4.4: shape from motion capture.

/// Section 2.4.4's formulas as printed: `θ` from the plate normals, `s` from the chord by the
/// cosine rule, `φ` from the tip offset in **world** coordinates, 0 inside a 0.5 mm dead zone.
fn printed_estimate(base: &Pose, tip: &Pose) -> std::result::Result<ArcParams, SensingError> {
    let settings = cc_sensing::mocap::DissertationMocap::default();
    Ok(cc_sensing::mocap::from_plates_dissertation(base, tip, &settings)?.arc)
}

/// The library's estimator of the arc from plate poses, and its name in the table.
fn library_estimate(base: &Pose, tip: &Pose) -> std::result::Result<ArcParams, SensingError> {
    Ok(cc_sensing::mocap::from_plates_exact(base, tip)?.arc)
}

/// How [`library_estimate`] is called in the text.
const LIBRARY_ESTIMATOR: &str = "`cc_sensing::mocap::from_plates_exact`";

/// Pose pairs per row of the motion-capture study.
pub const MOCAP_PAIRS: usize = 2000;

/// Tracker noise of the motion-capture study: 0.2 mm per axis on plate positions, and
/// 0.2 mm / 50 mm = 4 mrad (0.23°) per axis on plate orientations, i.e. marker rigid bodies
/// about 50 mm across.
pub const MOCAP_NOISE: (Real, Real) = (2e-4, 2e-4 / 0.05);

/// How much worse than the printed formulas an estimator that reads `φ` in the measured base
/// frame may be, on a level base: `√(1 + (s_max σ_R)² / (2 σ_p²))`.
///
/// On a level base the printed formulas read the world frame, which is the base frame without
/// noise: their horizontal tip offset carries the noise of two plate positions, `√2 σ_p` per
/// axis. Reading the offset in the measured base frame adds the base's orientation error,
/// which turns the chord (length ≤ s) by `σ_R` per axis: at most `s σ_R` more per horizontal
/// axis. (Reading `φ` from the relative rotation instead gives `σ_φ ≈ √2 σ_R / θ`, the noise of
/// an offset `s θ / 2` with `s σ_R / √2` per axis: inside the same bound.) At origami-gen2's
/// longest `s = 0.18 m` the bound is 2.73.
pub fn mocap_level_phi_bound() -> Real {
    let (sp, sr) = MOCAP_NOISE;
    let s_max = KinematicSection::origami_gen2().length_max;
    (1.0 + (s_max * sr).powi(2) / (2.0 * sp * sp)).sqrt()
}

/// One row of the motion-capture study: a base pose and a band of bend angles.
#[derive(Clone, Debug, PartialEq)]
pub struct MocapRow {
    /// The base plate: `level` (the world frame) or `tilted 20°, turned 30°`.
    pub base: &'static str,
    /// The band of bend angles, degrees.
    pub theta_deg: (Real, Real),
    /// RMS errors of the printed formulas (`kappa_per_m` too).
    pub printed: Rms,
    /// RMS errors of the library's estimator.
    pub library: Rms,
}

/// The figures of [`mocap`]: for each base and bend band, both estimators' RMS errors on
/// [`MOCAP_PAIRS`] noisy pose pairs (seeded).
///
/// # Errors
/// An estimator refuses a pose pair (never for these poses).
pub fn mocap_results() -> Result<Vec<MocapRow>> {
    let mut rng = StdRng::seed_from_u64(7);
    let section = KinematicSection::origami_gen2();
    let np = Normal::new(0.0, MOCAP_NOISE.0)?;
    let nr = Normal::new(0.0, MOCAP_NOISE.1)?;
    let noisy = |p: &Pose, rng: &mut StdRng| {
        let dp = Vec3::new(np.sample(rng), np.sample(rng), np.sample(rng));
        let dr = Vec3::new(nr.sample(rng), nr.sample(rng), nr.sample(rng));
        pose(p.translation.vector + dp, Rotation3::new(dr) * p.rotation)
    };
    let tilted = pose(
        Vec3::new(0.1, -0.2, 0.3),
        Rotation3::from_axis_angle(&Vec3::z_axis(), 30f64.to_radians())
            * Rotation3::from_axis_angle(&Vec3::x_axis(), 20f64.to_radians()),
    );
    let mut rows = Vec::new();
    for (base_name, base) in [
        ("level", Pose::identity()),
        ("tilted 20°, turned 30°", tilted),
    ] {
        for (lo, hi) in [(1.0, 5.0), (20.0, 45.0), (45.0, 90.0)] {
            let mut sums = [[0.0; 4]; 2];
            for _ in 0..MOCAP_PAIRS {
                let s = rng.random_range(section.length_min..section.length_max);
                let theta = rng.random_range(lo..hi as Real).to_radians();
                let phi = rng.random_range(-PI..PI);
                let truth = ArcParams::from_bend_angle(s, theta, phi);
                let tip = base * truth.to_exp().transform();
                let (b, t) = (noisy(&base, &mut rng), noisy(&tip, &mut rng));
                for (sum, e) in sums
                    .iter_mut()
                    .zip([printed_estimate(&b, &t)?, library_estimate(&b, &t)?])
                {
                    sum[0] += (e.length - s).powi(2);
                    sum[1] += (e.bend_angle() - theta).powi(2);
                    sum[2] += angle_difference(e.bend_direction, phi).powi(2);
                    sum[3] += (e.curvature - truth.curvature).powi(2);
                }
            }
            let rms = |sum: [Real; 4]| {
                let r = sum.map(|v| (v / MOCAP_PAIRS as Real).sqrt());
                Rms {
                    s_m: r[0],
                    theta_rad: r[1],
                    phi_rad: r[2],
                    kappa_per_m: r[3],
                    samples: MOCAP_PAIRS,
                }
            };
            rows.push(MocapRow {
                base: base_name,
                theta_deg: (lo, hi),
                printed: rms(sums[0]),
                library: rms(sums[1]),
            });
        }
    }
    Ok(rows)
}

/// Section 2.4.4: the printed plate formulas against the library's estimator, on plate poses
/// with tracker noise, from a level base and from a tilted, turned one.
///
/// # Errors
/// A claim of the section does not hold, or an estimator fails.
pub fn mocap(_opts: &Options) -> Result<Section> {
    let rows = mocap_results()?;
    let mut sec = Section::new("Shape from motion capture (section 2.4.4)", COMMAND);
    let (sp, sr) = MOCAP_NOISE;
    paragraph(
        &mut sec,
        format!(
            "{MOCAP_PAIRS} noisy plate-pose pairs per row: {:.1} mm per axis on plate positions, \
         {:.2}° per axis on plate orientations (marker rigid bodies about 50 mm across); \
         s uniform over origami-gen2's range, φ uniform. The printed formulas read φ from the \
         tip offset in world coordinates; the library's estimator is {LIBRARY_ESTIMATOR}.",
            sp * 1e3,
            sr.to_degrees()
        ),
    );
    let mut table = Vec::new();
    for r in &rows {
        for (name, e) in [
            ("section 2.4.4 as printed", &r.printed),
            ("library", &r.library),
        ] {
            table.push(vec![
                r.base.to_owned(),
                format!("{}–{}°", r.theta_deg.0, r.theta_deg.1),
                name.to_owned(),
                format!("{:.3}", 1e3 * e.s_m),
                format!("{:.3}", e.theta_rad.to_degrees()),
                format!("{:.2}", e.phi_rad.to_degrees()),
            ]);
        }
    }
    sec.table(
        &[
            "base",
            "θ range",
            "estimator",
            "s RMS (mm)",
            "θ RMS (°)",
            "φ RMS (°)",
        ],
        &table,
    );
    // The noise of the chord is that of two plate positions, √2 σ_p per axis; at small bends
    // the chord is the arc and its length error is that component. The bend angle is the angle
    // between two normals each tilted by σ_R per axis: √2 σ_R in the bending plane.
    let (chord, tilt) = (2f64.sqrt() * sp, 2f64.sqrt() * sr);
    let level_bound = mocap_level_phi_bound();
    paragraph(
        &mut sec,
        format!(
            "Checked: both estimators' s error at small bends is the chord's noise √2 σ_p = {:.3} mm \
         and their θ error the normals' √2 σ_R = {:.3}°, within 10 % (the RMS of {MOCAP_PAIRS} \
         samples is good to 2 %), and they agree on s and θ within 5 %; from a level base the \
         library's φ error is below {level_bound:.2} times the printed one (it reads φ in the \
         measured base frame, whose orientation noise turns the chord by up to s σ_R); from the \
         tilted base the printed φ error is more than three times the library's in every band \
         (it reads the base's heading as bending direction).",
            chord * 1e3,
            tilt.to_degrees()
        ),
    );
    for r in &rows {
        let band = format!("{} {}–{}°", r.base, r.theta_deg.0, r.theta_deg.1);
        for (name, e) in [("printed", &r.printed), ("library", &r.library)] {
            ensure((e.theta_rad / tilt - 1.0).abs() < 0.1, || {
                format!(
                    "{band}: {name} θ RMS {:.3}° is not √2 σ_R",
                    e.theta_rad.to_degrees()
                )
            })?;
            if r.theta_deg.1 <= 5.0 {
                ensure((e.s_m / chord - 1.0).abs() < 0.1, || {
                    format!("{band}: {name} s RMS {:.3} mm is not √2 σ_p", e.s_m * 1e3)
                })?;
            }
        }
        ensure(
            (r.library.s_m / r.printed.s_m - 1.0).abs() < 0.05
                && (r.library.theta_rad / r.printed.theta_rad - 1.0).abs() < 0.05,
            || format!("{band}: the estimators disagree on s or θ: {r:?}"),
        )?;
        if r.base == "level" {
            ensure(r.library.phi_rad < level_bound * r.printed.phi_rad, || {
                format!("{band}: the library's φ is far worse than the printed one: {r:?}")
            })?;
        } else {
            ensure(r.printed.phi_rad > 3.0 * r.library.phi_rad, || {
                format!("{band}: the printed φ is not biased by the base: {r:?}")
            })?;
        }
    }
    Ok(sec)
}

// ---------------------------------------------------------------------------------------------
// Table 4.2, Figs. 4.8, 4.9 and 4.11: the regressors.

/// A regressor of chapter 4.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// K nearest neighbours, [`table_4_1_knn`].
    Knn,
    /// Radial-basis MLP, [`table_4_1_mlp`] with the study's training budget.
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

// ---------------------------------------------------------------------------------------------
// Fig. 4.10 and Table 4.3: density.

/// One KNN of the density study.
#[derive(Clone, Debug, PartialEq)]
pub struct DensityRow {
    /// Features.
    pub features: FeatureSet,
    /// Every `n`-th training sample was kept.
    pub every_nth: usize,
    /// Training samples kept.
    pub samples: usize,
    /// RMS on the test sweep.
    pub test: Rms,
}

/// The figures of [`density`].
#[derive(Clone, Debug, PartialEq)]
pub struct DensityResults {
    /// Per feature set, per [`FIG_4_10_EVERY_NTH`].
    pub rows: Vec<DensityRow>,
    /// Percent change of the RMS from the densest to the sparsest set: rows `s`, `θ`, `φ`,
    /// columns encoder, magnet, both (Table 4.3's layout).
    pub percent_change: [[Real; 3]; 3],
}

/// The figures of [`density`]: Table 4.1's KNN on every `n`-th sample of module 0's training
/// sweep, tested on its test sweep.
///
/// # Errors
/// A dataset or a KNN cannot be built (never for the presets).
pub fn density_results() -> Result<DensityResults> {
    let data = module_data(0)?;
    let mut rows = Vec::new();
    let mut percent_change = [[0.0; 3]; 3];
    for (j, features) in FeatureSet::ALL.into_iter().enumerate() {
        for n in FIG_4_10_EVERY_NTH {
            let sub = data.train.every_nth(n);
            let knn = Knn::train(&sub, features, table_4_1_knn())?;
            rows.push(DensityRow {
                features,
                every_nth: n,
                samples: sub.len(),
                test: evaluate(&knn, &data.test.samples),
            });
        }
        let mine = &rows[rows.len() - FIG_4_10_EVERY_NTH.len()..];
        let (first, last) = (&mine[0].test, &mine[mine.len() - 1].test);
        let pct = |a: Real, b: Real| 100.0 * (b - a) / a;
        percent_change[0][j] = pct(first.s_m, last.s_m);
        percent_change[1][j] = pct(first.theta_rad, last.theta_rad);
        percent_change[2][j] = pct(first.phi_rad, last.phi_rad);
    }
    Ok(DensityResults {
        rows,
        percent_change,
    })
}

/// Fig. 4.10 and Table 4.3: the KNN's test RMS against the density of its training set.
///
/// # Errors
/// A claim of the section does not hold, or a KNN cannot be built.
pub fn density(_opts: &Options) -> Result<Section> {
    let d = density_results()?;
    let mut sec = Section::new(
        "KNN against training density (Fig. 4.10, Table 4.3)",
        COMMAND,
    );
    paragraph(
        &mut sec,
        "Table 4.1's KNN trained on every n-th sample of module 0's training sweep, tested on \
         its test sweep.",
    );
    let rows: Vec<Vec<String>> = d
        .rows
        .iter()
        .map(|r| {
            let mut row = vec![
                r.every_nth.to_string(),
                r.features.name().to_owned(),
                r.samples.to_string(),
            ];
            row.extend(rms_cells(&r.test));
            row
        })
        .collect();
    sec.table(
        &[
            "every n-th sample",
            "features",
            "samples",
            "s (mm)",
            "θ (°)",
            "φ (°)",
        ],
        &rows,
    );
    let step = 360.0 / SpiralSweep::default().points_per_turn as Real;
    paragraph(
        &mut sec,
        format!(
            "Along a length level consecutive samples advance φ by 360°/239 = {step:.3}°: every 40th \
         sample by {:.2}°, which clusters a level's samples near six directions, every 50th by \
         {:.2}°, which spreads them over the circle; hence φ's error drops from every 40th to \
         every 50th sample.",
            40.0 * step,
            50.0 * step
        ),
    );
    paragraph(
        &mut sec,
        "Percent change of the RMS, densest → every 50th sample (Table 4.3's in brackets):",
    );
    let rows: Vec<Vec<String>> = ["s", "θ", "φ"]
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let mut row = vec![(*p).to_owned()];
            for (ours, printed) in d.percent_change[i].iter().zip(TABLE_4_3_PERCENT[i]) {
                row.push(format!("{ours:.1} ({printed})"));
            }
            row
        })
        .collect();
    sec.table(&["parameter", "encoder", "magnet", "both"], &rows);
    paragraph(
        &mut sec,
        "Checked: every error grows from the densest to the sparsest set, and φ's error is \
         lower at every 50th sample than at every 40th for each feature set.",
    );
    for (i, row) in d.percent_change.iter().enumerate() {
        for (j, v) in row.iter().enumerate() {
            ensure(*v > 0.0, || {
                format!(
                    "parameter {i}, {}: the error does not grow ({v:.1} %)",
                    FeatureSet::ALL[j].name()
                )
            })?;
        }
    }
    for f in FeatureSet::ALL {
        let at = |n| {
            d.rows
                .iter()
                .find(|r| r.features == f && r.every_nth == n)
                .map_or(Real::NAN, |r| r.test.phi_rad)
        };
        ensure(at(50) < at(40), || {
            format!("{}: φ at every 50th is not below every 40th", f.name())
        })?;
    }
    Ok(sec)
}

// ---------------------------------------------------------------------------------------------
// Section 4.4: across modules.

/// One feature set of the cross-module study.
#[derive(Clone, Debug, PartialEq)]
pub struct CrossModuleRow {
    /// Features.
    pub features: FeatureSet,
    /// RMS on module 0's own test sweep.
    pub same_module: Rms,
    /// RMS on module 1's test sweep.
    pub other_module: Rms,
}

/// The figures of [`cross_module`]: Table 4.1's KNN trained on module 0's training sweep,
/// tested on module 0's and on module 1's test sweeps.
///
/// # Errors
/// A dataset or a KNN cannot be built (never for the presets).
pub fn cross_module_results() -> Result<Vec<CrossModuleRow>> {
    let (zero, one) = (module_data(0)?, module_data(1)?);
    FeatureSet::ALL
        .into_iter()
        .map(|features| {
            let knn = Knn::train(&zero.train, features, table_4_1_knn())?;
            Ok(CrossModuleRow {
                features,
                same_module: evaluate(&knn, &zero.test.samples),
                other_module: evaluate(&knn, &one.test.samples),
            })
        })
        .collect()
}

/// Fabrication variation: a KNN trained on one module and tested on another (the
/// dissertation's Fig. 4.9 covers two modules; section 4.4 attributes part of the error to
/// "small variability in origami modules' stiffness due to fabrication process").
///
/// # Errors
/// A claim of the section does not hold, or a KNN cannot be built.
pub fn cross_module(_opts: &Options) -> Result<Section> {
    let rows = cross_module_results()?;
    let mut sec = Section::new("KNN across modules (fabrication variation)", COMMAND);
    let f = cc_sensing::dataset::FabricationSpread::default();
    paragraph(
        &mut sec,
        format!(
            "Table 4.1's KNN trained on module 0's training sweep, tested on module 0's and on \
         module 1's test sweeps. The two modules are two fabrication draws: tendon radius \
         ±{:.1} mm, spool diameter ±{:.0} %, magnet offset ±{:.1} mm and tilt ±{:.1}° per axis, \
         remanence ±{:.0} % (1 σ).",
            f.tendon_radius * 1e3,
            f.spool_diameter * 100.0,
            f.magnet_offset * 1e3,
            f.magnet_tilt.to_degrees(),
            f.remanence * 100.0
        ),
    );
    let mut table = Vec::new();
    for r in &rows {
        for (to, e) in [("0 → 0", &r.same_module), ("0 → 1", &r.other_module)] {
            let mut row = vec![format!("KNN / {} / {to}", r.features.name())];
            row.extend(rms_cells(e));
            table.push(row);
        }
    }
    sec.table(
        &["model / features / modules", "s (mm)", "θ (°)", "φ (°)"],
        &table,
    );
    paragraph(
        &mut sec,
        format!(
            "The dissertation's worst cases, for comparison: {} {} mm, {} {}°, {} {}°.",
            TABLE_4_2_WORST[0].0,
            TABLE_4_2_WORST[0].1,
            TABLE_4_2_WORST[1].0,
            TABLE_4_2_WORST[1].1,
            TABLE_4_2_WORST[2].0,
            TABLE_4_2_WORST[2].1
        ),
    );
    paragraph(
        &mut sec,
        "Checked: the encoder KNN transfers (sub-millimetre, below 2° in θ and φ on module 1); \
         the magnet features do not (on module 1 the magnet KNN's s and φ errors are more than \
         ten times the encoder KNN's).",
    );
    let get = |f: FeatureSet| rows.iter().find(|r| r.features == f);
    if let (Some(e), Some(m)) = (get(FeatureSet::Encoder), get(FeatureSet::Magnet)) {
        let (e, m) = (&e.other_module, &m.other_module);
        ensure(
            e.s_m < 1e-3 && e.theta_rad < 2f64.to_radians() && e.phi_rad < 2f64.to_radians(),
            || format!("the encoder KNN does not transfer: {e:?}"),
        )?;
        ensure(m.s_m > 10.0 * e.s_m && m.phi_rad > 10.0 * e.phi_rad, || {
            format!("the magnet KNN transfers: {m:?} vs encoder {e:?}")
        })?;
    }
    Ok(sec)
}

/// Every study of this module, in order, at the configuration of `RESULTS.md`.
///
/// # Errors
/// The first study that fails.
pub fn sections(opts: &Options) -> Result<Vec<Section>> {
    sections_with(&SensingStudy::default(), opts)
}

/// [`sections`] with the regressor study at `study`.
///
/// # Errors
/// As [`sections`].
pub fn sections_with(study: &SensingStudy, opts: &Options) -> Result<Vec<Section>> {
    Ok(vec![
        mocap(opts)?,
        regressors_with(study, opts)?,
        density(opts)?,
        cross_module(opts)?,
    ])
}
