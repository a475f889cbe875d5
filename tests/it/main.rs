//! Integration tests of the root package: the `cctk` JSON contract and the plots.

mod cli;
mod plot;
mod sensing;
