//! Hardware abstraction for origami continuum modules (not implemented yet).
//!
//! This crate will own traits for modules on an I2C bus (after embedded-hal 1.0), a simulated
//! module, cable controllers and the scalability analysis, built on [`cc_kinematics`]. Until
//! then it only re-exports the kinematics it will build on.

pub use cc_kinematics as kinematics;
