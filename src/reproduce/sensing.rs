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

use crate::reproduce::report::{Options, Result, Section};
use cc_kinematics::{ArcParams, Real};
use cc_sensing::dataset::{
    Dataset, DatasetSettings, FeatureSet, LoadCases, SampleKind, SpiralSweep,
};
use cc_sensing::eval::Rms;
use cc_sensing::{Distance, KnnSettings, MlpSettings};
use std::f64::consts::PI;

mod cross_module;
mod density;
mod mocap;
mod regressors;

pub use cross_module::{CrossModuleRow, cross_module, cross_module_results};
pub use density::{DensityResults, DensityRow, density, density_results};
pub use mocap::{
    MOCAP_NOISE, MOCAP_OFFSET_RATIO, MOCAP_PAIRS, MocapRow, mocap, mocap_level_phi_bound,
    mocap_results,
};
pub use regressors::{
    Method, ModelRun, Predictions, RegressorResults, prediction_panels, regressor_results,
    regressors, regressors_with,
};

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
