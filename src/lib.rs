//! cc-toolkit: kinematics, inverse kinematics, planning, sensing and hardware abstraction for
//! tendon-driven continuum robots, in Rust. SI units (metres, radians) everywhere.
//!
//! This is the facade of the `cc-*` crate family; it also owns the `cctk` command-line tool,
//! the examples and the benchmarks.
//!
//! | module | crate | what it owns | stability |
//! | --- | --- | --- | --- |
//! | [`kinematics`] | `cc-kinematics` | arc and tendon maps, forward kinematics, Jacobians, robot descriptions, URDF export | base tier |
//! | [`ik`] | `cc-ik` | inverse kinematics: damped least squares, constrained SQPs, trajectories, task-space feedback | experimental |
//! | [`planning`] | `cc-planning` | grow-to-shape, collisions, gaits, touch-based wrapping and shape classification | experimental |
//! | [`sensing`] | `cc-sensing` | shape sensing: motion capture, magnet/magnetometer and encoder models, datasets, KNN and MLP regressors | experimental |
//! | [`hw`] | `cc-hw` | module protocol, I2C drivers, simulated module and bus, controllers, scalability | experimental |
//! | [`mechanics`] | `cc-mechanics` | statics under load: Cosserat rod with tendons, tip compliance, constant-curvature energy model | experimental |
//! | [`plot`] | this crate | SVG pictures of backbones, wraps, the cc-hw experiments and the sensing predictions | experimental |
//! | [`reproduce`] | this crate | the dissertation's experiments, printed formulas and table values; `RESULTS.md` | experimental |
//!
//! ```
//! use cc_toolkit::prelude::*;
//!
//! let robot = Robot::origami_arm();
//! let q = [ArcParams::new(0.12, 5.0, 0.0); 3];
//! let tip = robot.tip_pose(&q)?;
//! assert!(tip.translation.vector.norm() > 0.2);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub use cc_hw as hw;
pub use cc_ik as ik;
pub use cc_kinematics as kinematics;
pub use cc_mechanics as mechanics;
pub use cc_planning as planning;
pub use cc_sensing as sensing;

pub mod plot;
pub mod reproduce;

/// The README's Rust example, compiled and run as a doctest so that it cannot drift.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;

/// The value types most programs need.
pub mod prelude {
    pub use cc_kinematics::{
        ArcParams, Coordinates, ExpCoords, Expansion, Pose, Real, Robot, RobotDescription, Routing,
        Section, SectionShape, TaylorModel,
    };
}
