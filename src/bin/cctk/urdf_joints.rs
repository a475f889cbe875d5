//! `cctk urdf-joints`: URDF joint values of configurations read from stdin.

use crate::Globals;
use crate::common::{DEFAULT_ROBOT, read_configs};
use anyhow::Result;
use cc_kinematics::Real;
use cc_kinematics::urdf::MAX_LINKS_PER_SECTION;
use std::collections::BTreeMap;

/// Options of `cctk urdf-joints`.
#[derive(Debug, clap::Args)]
pub(crate) struct UrdfJointsArgs {
    /// Chord links per section, as for export-urdf: 1 to 100 (at 100 the chords lie within
    /// 10 µm of the arc of any module).
    #[arg(long, default_value_t = 4)]
    links_per_section: usize,
}

/// Reads and checks every configuration, then yields its joint values (rad or m, mimic
/// joints included) in turn.
pub(crate) fn run(
    g: &Globals,
    a: &UrdfJointsArgs,
) -> Result<impl Iterator<Item = Result<BTreeMap<String, Real>>>> {
    let k = a.links_per_section;
    if k == 0 || k > MAX_LINKS_PER_SECTION {
        anyhow::bail!(
            "--links-per-section {k}: must be at least 1 and at most {MAX_LINKS_PER_SECTION}"
        );
    }
    let robot = g.robot(DEFAULT_ROBOT)?;
    let qs = read_configs(&robot)?;
    Ok(qs
        .into_iter()
        .map(move |q| Ok(robot.urdf_joint_values(&q, k)?)))
}
