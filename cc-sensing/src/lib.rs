//! Proprioceptive shape sensing for continuum robots (dissertation section 2.4.4 and chapter 4).
//!
//! WIP crate docs (rewritten below once the crate is complete).

pub mod dataset;
mod encoder;
mod error;
pub mod eval;
pub mod knn;
pub mod magnet;
mod magnetometer;
pub mod mlp;
pub mod mocap;
pub mod model;
mod placement;
mod progress;

pub use dataset::{Dataset, DatasetSettings, FeatureSet, LoadCases, Sample, SampleKind, SpiralSweep};
pub use encoder::{Encoder, cable_slack};
pub use error::SensingError;
pub use eval::{Rms, evaluate};
pub use knn::{Distance, Knn, KnnSettings};
pub use magnet::CylinderMagnet;
pub use magnetometer::{Magnetometer, MovingAverage};
pub use mlp::{Mlp, MlpSettings, TrainStatus};
pub use mocap::{DissertationMocap, MocapEstimate, from_plates_dissertation, from_plates_exact};
pub use model::{ShapeEstimator, ShapeModel};
pub use placement::SensorPlacement;

/// The kinematics this crate builds on.
pub use cc_kinematics as kinematics;
