//! `cctk config`: configurations from tendon lengths read from stdin.

use crate::Globals;
use crate::common::DEFAULT_ROBOT;
use crate::io;
use anyhow::{Context, Result};
use cc_kinematics::{ArcParams, Real};

/// `cctk config` takes no options of its own.
#[derive(Debug, clap::Args)]
pub(crate) struct ConfigArgs {}

/// Reads the tendon-length sets, checks each against the limits (naming the first bad one)
/// and yields the configurations (canonical: `κ ≥ 0`, `φ ∈ (−π, π]`, `φ = 0` if straight).
pub(crate) fn run(
    g: &Globals,
    _a: &ConfigArgs,
) -> Result<impl Iterator<Item = Result<Vec<ArcParams>>>> {
    let robot = g.robot(DEFAULT_ROBOT)?;
    let sets: Vec<Vec<[Real; 3]>> =
        io::stdin_json("a JSON array of tendon-length sets [[[l1,l2,l3],..],..]")?;
    let out = sets
        .iter()
        .enumerate()
        .map(|(i, l)| {
            let q = robot
                .check_tendons(l)
                .with_context(|| format!("tendon set {i}"))?;
            Ok(q.iter().map(|e| e.to_arc()).collect::<Vec<_>>())
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(out.into_iter().map(Ok))
}
