//! `cctk magnet-field`: the field of a cylinder magnet at points read from stdin. Needs no
//! robot.

use crate::Globals;
use crate::io;
use anyhow::{Context, Result, bail};
use cc_kinematics::param::Shown;
use cc_kinematics::{Real, Vec3};
use cc_sensing::CylinderMagnet;
use serde::{Deserialize, Serialize};

/// Largest point coordinate, m: 1000 (a kilometre from a magnet of centimetres the field
/// is far below any sensor's noise; the exact formulas lose all precision long before 1e308).
const MAX_COORDINATE: Real = 1e3;

/// Options of `cctk magnet-field`. Each point coordinate is at most 1000 m in size.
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
            if let Some(v) = p.iter().find(|v| v.is_nan() || v.abs() > MAX_COORDINATE) {
                bail!(
                    "stdin: `points[{i}]` has a coordinate of {} m: each must be finite and at most {} m in size",
                    Shown(*v),
                    Shown(MAX_COORDINATE)
                );
            }
            let p = Vec3::from(*p);
            let b = if a.dipole {
                input.magnet.dipole_field(&p)
            } else {
                input.magnet.field(&p)
            }
            .with_context(|| format!("stdin: `points[{i}]`"))?;
            if !(b.x.is_finite() && b.y.is_finite() && b.z.is_finite()) {
                bail!("stdin: `points[{i}]`: the field there is not finite (the magnet is too large or too close)");
            }
            Ok([b.x, b.y, b.z])
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(FieldOut { field })
}
