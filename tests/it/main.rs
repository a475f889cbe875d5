//! Integration tests of the root package: the `cctk` JSON contract and the plots.

mod cli;
mod hw;
mod plot;
mod reproduce_planning;
mod sensing;
mod wrap;
