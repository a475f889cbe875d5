//! `cctk config`: configurations from tendon lengths (or actuator displacements) read from
//! stdin.

use crate::Globals;
use crate::common::DEFAULT_ROBOT;
use crate::io;
use anyhow::{Context, Result};
use cc_kinematics::{ArcParams, Real};

/// One input of `config`: a section's tendon lengths per section, or (any robot, e.g. one
/// with tendons from the base) the `3n` actuator displacements, m.
enum ConfigInput {
    Tendons(Vec<[Real; 3]>),
    Actuators(Vec<Real>),
}

const SHAPE: &str = "a JSON array of tendon-length sets [[[l1,l2,l3],..],..] or actuator displacements [[d0,..],..]";

impl ConfigInput {
    /// Set `i` of the input: tendon triples when its first element is an array, otherwise
    /// actuator displacements; errors name the element (`[0][1]`) as the rest of `cctk` does.
    fn parse(i: usize, v: serde_json::Value) -> Result<Self> {
        let triples = v
            .as_array()
            .and_then(|a| a.first())
            .is_some_and(serde_json::Value::is_array);
        let bytes = serde_json::to_vec(&v)?;
        let at = format!("stdin: `[{i}]`");
        Ok(if triples {
            Self::Tendons(io::parse_json(&bytes, &at, SHAPE).map_err(|e| {
                anyhow::anyhow!(
                    "{}",
                    e.to_string()
                        .replacen(&format!("{at}: `"), &format!("stdin: `[{i}]"), 1)
                )
            })?)
        } else {
            Self::Actuators(io::parse_json(&bytes, &at, SHAPE)?)
        })
    }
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
    let sets: Vec<serde_json::Value> = io::stdin_json(SHAPE)?;
    let sets = sets
        .into_iter()
        .enumerate()
        .map(|(i, v)| ConfigInput::parse(i, v))
        .collect::<Result<Vec<_>>>()?;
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
