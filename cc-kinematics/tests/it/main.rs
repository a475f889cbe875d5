//! Integration tests of cc-kinematics: one binary, one module per concern.

mod actuator;
mod common;
mod description;
mod finite;
mod forward;
mod jacobian;
mod taylor;
mod tendon;
mod urdf;
mod workspace;
