//! Proprioceptive shape sensing for continuum robots (not implemented yet).
//!
//! This crate will own motion-capture shape estimation, magnet/magnetometer and encoder
//! models, and KNN and MLP shape regressors, built on [`cc_kinematics`]. Until then it only
//! re-exports the kinematics it will build on.

pub use cc_kinematics as kinematics;
