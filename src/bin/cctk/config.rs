//! `cctk config`: configurations from tendon lengths (or actuator displacements) read from
//! stdin.

use crate::Globals;
use crate::common::DEFAULT_ROBOT;
use crate::io;
use anyhow::{Context, Result};
use cc_kinematics::{ArcParams, Real};

/// One input of `config`: a section's tendon lengths per section, or (any robot, e.g. one
/// with tendons from the base) the `3n` actuator displacements, m.
#[derive(serde::Deserialize)]
#[serde(untagged)]
enum ConfigInput {
    Tendons(Vec<[Real; 3]>),
    Actuators(Vec<Real>),
}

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
    let sets: Vec<ConfigInput> = io::stdin_json(
        "a JSON array of tendon-length sets [[[l1,l2,l3],..],..] or actuator displacements [[d0,..],..]",
    )?;
    let out = sets
        .iter()
        .enumerate()
        .map(|(i, input)| {
            let q = match input {
                ConfigInput::Tendons(l) => robot
                    .check_tendons(l)
                    .with_context(|| format!("tendon set {i}"))?,
                ConfigInput::Actuators(d) => robot
                    .check_actuators(d)
                    .with_context(|| format!("actuator displacements {i}"))?,
            };
            Ok(q.iter().map(|e| e.to_arc()).collect::<Vec<_>>())
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(out.into_iter().map(Ok))
}
