//! `cctk jacobian`: tip Jacobians of configurations read from stdin.

use crate::Globals;
use crate::common::{DEFAULT_ROBOT, read_configs};
use anyhow::Result;
use cc_kinematics::nalgebra::Matrix6xX;
use cc_kinematics::{Coordinates, Expansion, Real};
use clap::ValueEnum;
use serde::Serialize;

/// Options of `cctk jacobian`.
#[derive(Debug, clap::Args)]
pub(crate) struct JacobianArgs {
    /// Coordinates of the columns.
    #[arg(long, value_enum, default_value = "tendon")]
    wrt: Coordinates,
    /// Use the Taylor-expanded model of this degree (2 to 19) instead of the exact one.
    #[arg(long)]
    taylor: Option<u32>,
}

/// One configuration's Jacobian, rows `vx, vy, vz, wx, wy, wz` of the tip in world axes.
#[derive(Serialize)]
pub(crate) struct JacobianOut {
    wrt: String,
    rows: usize,
    cols: usize,
    matrix: Vec<Vec<Real>>,
}

/// Reads and checks every configuration, then yields their Jacobians in turn.
pub(crate) fn run(
    g: &Globals,
    a: &JacobianArgs,
) -> Result<impl Iterator<Item = Result<JacobianOut>>> {
    let robot = g.robot(DEFAULT_ROBOT)?;
    let expansion = match a.taylor {
        None => Expansion::Exact,
        Some(degree) => Expansion::Taylor { degree },
    };
    let qs = read_configs(&robot)?;
    let wrt = a.wrt;
    let name = wrt
        .to_possible_value()
        .map(|v| v.get_name().to_owned())
        .unwrap_or_default();
    let mut j = Matrix6xX::zeros(robot.dof());
    Ok(qs.into_iter().map(move |q| {
        robot.jacobian_into(&q, wrt, expansion, &mut j)?;
        Ok(JacobianOut {
            wrt: name.clone(),
            rows: 6,
            cols: j.ncols(),
            matrix: j.row_iter().map(|r| r.iter().copied().collect()).collect(),
        })
    }))
}
