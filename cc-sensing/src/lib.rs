//! Proprioceptive shape sensing for continuum robots (dissertation section 2.4.4 and chapter 4).
//!
//! WIP crate docs (rewritten below once the crate is complete).

mod encoder;
mod error;
pub mod magnet;
mod magnetometer;
pub mod mocap;
mod placement;

pub use encoder::{Encoder, cable_slack};
pub use error::SensingError;
pub use magnet::CylinderMagnet;
pub use magnetometer::{Magnetometer, MovingAverage};
pub use mocap::{DissertationMocap, MocapEstimate, from_plates_dissertation, from_plates_exact};
pub use placement::SensorPlacement;

/// The kinematics this crate builds on.
pub use cc_kinematics as kinematics;
