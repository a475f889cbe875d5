//! Integration tests of the root package: the `cctk` JSON contract and the plots.

mod cli;
mod cli_calibrate;
mod hw;
mod plot;
mod reproduce_calibrate;
mod reproduce_hw;
mod reproduce_ik;
mod reproduce_planning;
mod reproduce_sensing;
mod results;
mod sensing;
mod wrap;
