//! `cctk magnet-field`: the field of a cylinder magnet at points read from stdin. Needs no
//! robot.

use crate::Globals;
use crate::io;
use anyhow::{Context, Result};
use cc_kinematics::{Real, Vec3};
use cc_sensing::CylinderMagnet;
use serde::{Deserialize, Serialize};

/// Options of `cctk magnet-field`.
#[derive(Debug, clap::Args)]
pub(crate) struct MagnetFieldArgs {
    /// Point-dipole approximation instead of the exact field.
    #[arg(long)]
    dipole: bool,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FieldIn {
    magnet: CylinderMagnet,
    points: Vec<[Real; 3]>,
}

/// The field at each point, T.
#[derive(Serialize)]
pub(crate) struct FieldOut {
    field: Vec<[Real; 3]>,
}

/// Reads the magnet and the points, checks them, and evaluates the field.
pub(crate) fn run(_g: &Globals, a: &MagnetFieldArgs) -> Result<FieldOut> {
    let input: FieldIn = io::stdin_json(
        "{\"magnet\":{\"diameter\":m,\"thickness\":m,\"remanence\":T},\"points\":[[x,y,z],..]}",
    )?;
    input.magnet.validate().context("stdin: `magnet`")?;
    let field = input
        .points
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let p = Vec3::from(*p);
            let b = if a.dipole {
                input.magnet.dipole_field(&p)
            } else {
                input.magnet.field(&p)
            }
            .with_context(|| format!("stdin: `points[{i}]`"))?;
            Ok([b.x, b.y, b.z])
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(FieldOut { field })
}
