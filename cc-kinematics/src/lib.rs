//! Constant-curvature kinematics of tendon-driven continuum robots.
//!
//! A continuum robot here is a chain of sections, each a circular arc of length `s`,
//! curvature `κ` and bending direction `φ`, bent by three tendons. This crate maps between
//! arc parameters, exponential coordinates, tendon lengths and poses, exactly and without
//! singularities at the straight configuration; it gives tip Jacobians in all three
//! coordinate sets, reads and validates robot descriptions, and exports a URDF rigid-link
//! approximation. It is the base of the `cc-toolkit` family (`cc-ik`, `cc-planning`, …).
//!
//! **Not here:** inverse kinematics (`cc-ik`), collision checking (`cc-planning`), mechanics
//! (tendon tension, gravity, Cosserat rods): the model is purely kinematic.
//!
//! # Main types
//! | type | what it is |
//! | --- | --- |
//! | [`ArcParams`], [`ExpCoords`] | one section's shape as `(s, κ, φ)` or `(s, u, v)` |
//! | [`Section`], [`Routing`] | one section's tendon geometry, limits and connector |
//! | [`TendonMap`] | arc ↔ tendon lengths, closed form both ways ([`tendon`]) |
//! | [`Motors`] | tendons that end in their own section or run from the base ([`actuator`]: displacements ↔ arcs, Jacobians) |
//! | [`Robot`] | a validated chain on a base pose: forward kinematics, frames, backbone |
//! | [`Coordinates`], [`Expansion`] | which Jacobian ([`jacobian`]), exact or [`TaylorModel`] |
//! | [`RobotDescription`] | the serde (JSON/TOML) form, with field-naming validation |
//! | [`KinematicsError`], [`DescriptionError`], [`UrdfError`] | what can go wrong |
//! | [`param`] | the parameter checks every crate of the family shares ([`param::InvalidParameter`]) |
//! | [`workspace::Workspace`] | the sampled reachable set: point cloud, bounds, voxel counts and dexterity, cross-sections |
//!
//! Presets for the dissertation's robots are named constructors: [`Robot::origami_gen1`],
//! [`Robot::origami_gen2`], [`Robot::origami_arm`] (the default), [`Robot::wrap_arm`] and
//! [`Robot::wrap_arm_4`], also by name through [`presets::RobotPreset`] (see [`presets`] for
//! the numbers and the assumptions behind them).
//!
//! # Example
//! ```
//! use cc_kinematics::{ArcParams, Coordinates, Robot};
//!
//! let robot = Robot::origami_arm();
//! let q = [
//!     ArcParams::new(0.12, 5.0, 0.0),
//!     ArcParams::straight(0.15),
//!     ArcParams::new(0.10, -8.0, 1.2),
//! ];
//! robot.check_limits(&q)?;
//! let tip = robot.tip_pose(&q)?;
//! let tendons = robot.tendon_lengths(&q)?;
//! let back = robot.config_from_tendons(&tendons)?;
//! let again = robot.tip_pose(&back)?;
//! assert!((tip.translation.vector - again.translation.vector).norm() < 1e-12);
//!
//! // 6 × 9, full rank even though the second section is straight.
//! let j = robot.jacobian(&q, Coordinates::Tendon)?;
//! assert_eq!(j.svd(false, false).rank(1e-9), 6);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Units and frames
//! SI everywhere: metres, radians, 1/m for curvature. A section's base frame has `+z` along
//! the backbone tangent; `φ = 0` bends toward `+x`; tendon `i` sits at angle `α_i` about `+z`
//! (default 90°, 210°, 330°, eq. 2.4). The section transform is the twist-free
//! `Rz(φ) [Ry(θ) | p] Rz(−φ)` of eq. 3.1 ([`arc`]). Robot frames chain as
//! `base · T₁ C₁ · T₂ C₂ ⋯` with connectors `C_i` ([`Robot`]); all returned poses are in the
//! world frame. Jacobians are geometric, world axes, tip origin ([`jacobian`]).
//!
#![doc = include_str!("../docs/arc-frames.svg")]
//!
//! # Singularity-free forms
//! Every coefficient that looks like `0/0` at `θ = 0` is an entire function of `θ²`,
//! evaluated from its series near zero ([`math`]); the tendon maps are linear in `(s, u, v)`
//! up to a chord factor, and their inverse works from tendon-length differences ([`tendon`]).
//! Round trips reproduce tendon lengths and poses to 1e-12 (m, rad) over the whole reachable
//! set, straight or fully bent, as the property tests assert (typically to 1e-16).
//!
//! # Features
//! * `proptest-support`: proptest strategies for sections, robots and configurations
//!   (the `proptest` module), used by this crate's tests and available to dependants.
//!
//! # Limitations
//! * Constant curvature per section; no torsion or shear.
//! * Three tendons per section (ending in their own section, or routed from the base through the
//!   proximal ones: [`actuator`]).
//! * The URDF export is kinematic only (no inertia or geometry).

pub mod actuator;
pub mod arc;
pub mod description;
mod error;
pub mod jacobian;
pub mod math;
pub mod param;
pub mod presets;
#[cfg(feature = "proptest-support")]
pub mod proptest;
mod robot;
mod section;
pub mod taylor;
pub mod tendon;
pub mod urdf;
pub mod workspace;

pub use arc::{ArcParams, ExpCoords, SectionShape};
pub use description::{RobotDescription, pose_serde};
pub use error::{Bound, DescriptionError, KinematicsError, TendonIssue, UrdfError};
pub use jacobian::{Coordinates, Expansion};
pub use math::{Point, Pose, Real, Vec3};
pub use presets::PRESET_NAMES;
pub use robot::{BackboneSample, Forward, Robot};
pub use section::{DEFAULT_TENDON_ANGLES, LIMIT_SLACK, Motors, Routing, Section};
pub use taylor::TaylorModel;
pub use tendon::TendonMap;

/// The linear-algebra crate of the public API.
pub use nalgebra;
