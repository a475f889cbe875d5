//! Shape planning for continuum robots (not implemented yet).
//!
//! This crate will own grow-to-shape (follow-the-leader) planning, touch-based wrapping with a
//! parry3d collision layer, shape descriptors and classification, and snake gaits, built on
//! [`cc_kinematics`]. Until then it only re-exports the kinematics it will build on.

pub use cc_kinematics as kinematics;
