//! Integration tests of cc-ik: every solver against the forward model.

mod batch;
mod seeds;
mod settings;
mod solvers;
mod trajectory;
