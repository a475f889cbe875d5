//! Domain helpers more than one subcommand needs. Not a subcommand: subcommand files may
//! import from here, never from each other.

use crate::io;
use anyhow::{Context, Result};
use cc_hw::{HardwarePreset, ModuleHardware};
use cc_kinematics::presets::RobotPreset;
use cc_kinematics::{ArcParams, Real, Robot};
use cc_planning::{TouchPlacement, WrapMode, WrapObject, WrapSettings};
use serde::Deserialize;
use std::path::Path;

/// Robot of the kinematics, IK, planning, sensing and hardware commands when `--robot` is
/// not given.
pub(crate) const DEFAULT_ROBOT: &str = "origami-arm";

/// Reads a JSON array of configurations from stdin and checks each against the robot's
/// limits, naming the first bad one (`configuration 3: section 1: …`).
pub(crate) fn read_configs(robot: &Robot) -> Result<Vec<Vec<ArcParams>>> {
    let qs: Vec<Vec<ArcParams>> =
        io::stdin_json("a JSON array of configurations [[{\"s\",\"kappa\",\"phi\"},..],..]")?;
    for (i, q) in qs.iter().enumerate() {
        robot
            .check_limits(q)
            .with_context(|| format!("configuration {i}"))?;
    }
    Ok(qs)
}

/// `--hardware` as given or, when it is absent and `--robot` names a preset (or is absent:
/// the default robot), the name of that preset's hardware ([`HardwarePreset::for_robot`]).
/// `None` for a robot read from a file without `--hardware`.
pub(crate) fn hardware_choice<'a>(
    robot_arg: Option<&str>,
    hardware_arg: Option<&'a str>,
) -> Option<&'a str> {
    hardware_arg.or_else(|| {
        RobotPreset::from_name(robot_arg.unwrap_or(DEFAULT_ROBOT))
            .map(|p| HardwarePreset::for_robot(p).name())
    })
}

/// The module hardware: a preset name (`origami-gen1`, `origami-gen2`), a JSON file of
/// [`ModuleHardware`], or, for `None`, [`HardwarePreset::FOR_ROBOT_FILES`] (the second
/// generation), validated.
pub(crate) fn hardware(choice: Option<&str>) -> Result<ModuleHardware> {
    let hw: ModuleHardware = match choice {
        Some(name) => match HardwarePreset::from_name(name) {
            Some(p) => p.hardware(),
            None if !Path::new(name).exists() => anyhow::bail!(
                "--hardware {name}: neither a preset (origami-gen1, origami-gen2) nor a file"
            ),
            None => io::json_file(
                Path::new(name),
                "--hardware",
                "a JSON object of cc_hw::ModuleHardware",
            )?,
        },
        None => HardwarePreset::FOR_ROBOT_FILES.hardware(),
    };
    hw.validate().context("--hardware")?;
    Ok(hw)
}

/// Robot of the wrap and classify commands when `--robot` is not given.
pub(crate) const DEFAULT_WRAP_ROBOT: &str = "wrap-arm";

/// Most wraps of one object: 100 (a spatial wrap set uses 3 lift angles by default).
pub(crate) const MAX_WRAPS: usize = 100;

/// Options shared by `wrap` and `classify predict`.
#[derive(Clone, Debug, clap::Args)]
pub(crate) struct WrapOptions {
    /// Seed of the missed-touch draws.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Probability that a touch reading misses a true contact, 0 to 1.
    #[arg(long, default_value_t = 0.0)]
    miss_probability: Real,
    /// Where each section's touch sensor sits [default: middle for planar wraps, distal for
    /// spatial ones, as on the dissertation's 3- and 4-section arms].
    #[arg(long, value_enum)]
    sensor: Option<TouchPlacement>,
}

impl WrapOptions {
    /// The seed of the missed-touch draws.
    pub(crate) fn seed(&self) -> u64 {
        self.seed
    }

    /// The planner settings for `mode`, checked.
    pub(crate) fn settings(&self, mode: WrapMode) -> Result<WrapSettings> {
        let mut s = WrapSettings::default();
        s.touch.miss_probability = self.miss_probability;
        s.touch.placement = self.sensor.unwrap_or(match mode {
            WrapMode::Planar => TouchPlacement::Middle,
            WrapMode::Spatial => TouchPlacement::Distal,
        });
        if !(0.0..=1.0).contains(&self.miss_probability) {
            anyhow::bail!(
                "--miss-probability {}: must be 0 to 1",
                cc_kinematics::param::Shown(self.miss_probability)
            );
        }
        s.validate()?;
        Ok(s)
    }
}

/// The request of `wrap` and `classify predict` on stdin.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct WrapRequest {
    pub(crate) object: WrapObject,
    #[serde(default = "planar")]
    pub(crate) mode: WrapMode,
    #[serde(default)]
    wraps: Option<usize>,
}

fn planar() -> WrapMode {
    WrapMode::Planar
}

impl WrapRequest {
    /// Reads the request from stdin.
    pub(crate) fn read() -> Result<Self> {
        io::stdin_json(
            "a wrap request {\"object\":{\"kind\":\"bottle\"|\"box\"|\"teapot\",..},\"mode\":\"planar\"|\"spatial\",\"wraps\":N}",
        )
    }

    /// The number of wraps: as given (1 to [`MAX_WRAPS`]), or 1 planar, 3 spatial.
    pub(crate) fn wraps(&self) -> Result<usize> {
        let n = self.wraps.unwrap_or(match self.mode {
            WrapMode::Planar => 1,
            WrapMode::Spatial => 3,
        });
        if n == 0 || n > MAX_WRAPS {
            anyhow::bail!("stdin: `wraps` = {n}: must be 1 to {MAX_WRAPS}");
        }
        Ok(n)
    }
}
