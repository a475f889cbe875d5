//! Inverse kinematics for constant-curvature continuum robots (not implemented yet).
//!
//! This crate will own damped least squares with variable damping, constrained optimisation
//! (clarabel), trajectories and task-space feedback, built on [`cc_kinematics`]. Until then it
//! only re-exports the kinematics it will build on.

pub use cc_kinematics as kinematics;
