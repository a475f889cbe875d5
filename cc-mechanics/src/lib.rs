//! Statics of tendon-driven continuum robots under load (work in progress: the elastic
//! description of a robot and its loads; the solvers follow).
//!
//! | item | what it is |
//! | --- | --- |
//! | [`ElasticRobot`], [`ElasticSection`], [`TendonRoute`] | the robot: sections with [`Stiffness`] and mass, tendon spans, base pose; presets in [`presets`] |
//! | [`Material`], [`CrossSection`], [`Stiffness`] | `E`, `G`/`ν`, `ρ`, `A`, `I`, `J` → `EA`, `GA`, `EI`, `GJ` |
//! | [`LoadCase`], [`PointWrench`], [`PointMass`], [`Location`] | tensions (N), gravity (m/s²), dead point loads |
//! | [`MechanicsError`] | input the caller must fix |
//!
//! SI units throughout; loads in the world frame.

mod error;
pub mod load;
pub mod material;
pub mod presets;
mod robot;

pub use error::MechanicsError;
pub use load::{LoadCase, Location, PointMass, PointWrench, STANDARD_GRAVITY};
pub use material::{CrossSection, Material, Shear, Stiffness};
pub use presets::PRESET_NAMES;
pub use robot::{ElasticRobot, ElasticRobotDescription, ElasticSection, TendonRoute};

/// The linear-algebra crate of the public API.
pub use cc_kinematics::nalgebra;
