//! Integration tests of the root package: the `cctk` JSON contract and the plots.

mod cli;
mod cli_calibrate;
mod hostile;
mod hw;
mod locomote;
mod plot;
mod reproduce_calibrate;
mod reproduce_hw;
mod reproduce_ik;
mod reproduce_locomotion;
mod reproduce_mechanics;
mod reproduce_planning;
mod reproduce_sensing;
mod reproduce_workspace;
mod results;
mod sensing;
mod statics;
mod workspace;
mod wrap;
