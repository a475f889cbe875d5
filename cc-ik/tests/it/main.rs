//! Integration tests of cc-ik: every solver against the forward model.

mod solvers;
mod trajectory;
