//! `cctk fk`: forward kinematics of configurations read from stdin.

use crate::Globals;
use crate::common::{DEFAULT_ROBOT, read_configs};
use anyhow::Result;
use cc_kinematics::Real;
use cc_kinematics::pose_serde::PoseJson;
use serde::Serialize;

/// `cctk fk` takes no options of its own.
#[derive(Debug, clap::Args)]
pub(crate) struct FkArgs {}

/// One configuration's poses and tendon lengths.
#[derive(Serialize)]
pub(crate) struct FkOut {
    tip: PoseJson,
    frames: Vec<PoseJson>,
    tendon_lengths: Vec<[Real; 3]>,
    /// Robots with tendons from the base: each actuator's displacement, m.
    #[serde(skip_serializing_if = "Option::is_none")]
    actuator_displacements: Option<Vec<Real>>,
}

/// Reads and checks every configuration, then yields their forward kinematics in turn.
pub(crate) fn run(g: &Globals, _a: &FkArgs) -> Result<impl Iterator<Item = Result<FkOut>>> {
    let robot = g.robot(DEFAULT_ROBOT)?;
    let qs = read_configs(&robot)?;
    Ok(qs.into_iter().map(move |q| {
        let fwd = robot.forward(&q)?;
        Ok(FkOut {
            tip: (&fwd.tip).into(),
            frames: fwd.tip_plates.iter().map(PoseJson::from).collect(),
            tendon_lengths: robot.tendon_lengths(&q)?,
            actuator_displacements: if robot.has_base_routing() {
                Some(robot.actuator_displacements(&q)?)
            } else {
                None
            },
        })
    }))
}
