//! Integration tests of cc-ik: every solver against the forward model.

mod settings;
mod solvers;
mod trajectory;
