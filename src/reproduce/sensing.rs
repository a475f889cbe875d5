//! Chapter 4 (proprioceptive shape sensing) and section 2.4.4 (shape from motion capture),
//! reproduced in simulation.
//!
//! The library ([`cc_sensing`]) holds the methods: the sensor models, the simulated dataset of
//! a module along any sweep, the KNN and MLP regressors. This module holds the dissertation's
//! choices: the hyper-parameters of Table 4.1, the coarser test sweep of section 4.2.4 and the
//! curvature templates of Fig. 4.5.

use cc_kinematics::{ArcParams, Real};
use cc_sensing::dataset::{FeatureSet, LoadCases, SpiralSweep};
use cc_sensing::{Distance, KnnSettings, MlpSettings};
use std::f64::consts::PI;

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
