//! `cctk robot`: the robot description, as JSON (accepted back by `--robot FILE.json`).

use crate::Globals;
use crate::common::DEFAULT_ROBOT;
use anyhow::Result;
use cc_kinematics::RobotDescription;

/// `cctk robot` takes no options of its own.
#[derive(Debug, clap::Args)]
pub(crate) struct RobotArgs {}

/// The description of `--robot`.
pub(crate) fn run(g: &Globals, _a: &RobotArgs) -> Result<RobotDescription> {
    Ok(g.robot(DEFAULT_ROBOT)?.description().clone())
}
