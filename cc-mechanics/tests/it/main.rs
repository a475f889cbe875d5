//! Integration tests of cc-mechanics: one binary, one module per concern.

mod closed_forms;
mod common;
mod errors;
mod inverse;
mod properties;
mod reduced;
mod sorosim;
