//! `cctk scalability`: the scalability limits of Table 2.3 and the battery life, from the
//! module parameters.

use crate::Globals;
use crate::common::{DEFAULT_ROBOT, hardware, hardware_choice};
use crate::io;
use anyhow::Result;
use cc_hw::ModuleHardware;
use cc_toolkit::reproduce::module::{ScalabilityReport, scalability_report, scalability_rows};
use serde::Serialize;

/// Options of `cctk scalability`.
#[derive(Debug, clap::Args)]
pub(crate) struct ScalabilityArgs {
    /// Print a readable table instead of JSON.
    #[arg(long)]
    table: bool,
    /// Module hardware: origami-gen1, origami-gen2 or a JSON file of cc_hw::ModuleHardware
    /// [default: the --robot preset's; origami-gen2 for a robot read from a file].
    #[arg(long)]
    hardware: Option<String>,
}

/// The JSON: the report, the robot's name and the hardware used.
#[derive(Serialize)]
pub(crate) struct ScalabilityJson {
    #[serde(flatten)]
    report: ScalabilityReport,
    /// Absent for an unnamed robot (no JSON `null`).
    #[serde(skip_serializing_if = "Option::is_none")]
    robot: Option<String>,
    hardware: ModuleHardware,
}

/// JSON, or the readable table of `--table`.
pub(crate) enum ScalabilityOut {
    Json(Box<ScalabilityJson>),
    Table(String),
}

impl ScalabilityOut {
    /// Prints the JSON or the table.
    pub(crate) fn print(&self, pretty: bool) -> Result<()> {
        match self {
            Self::Json(j) => io::print_json(j, pretty),
            Self::Table(t) => io::print_text(t),
        }
    }
}

/// Computes the report for the first section of `--robot`.
pub(crate) fn run(g: &Globals, a: &ScalabilityArgs) -> Result<ScalabilityOut> {
    let robot = g.robot(DEFAULT_ROBOT)?;
    let hw = hardware(hardware_choice(g.robot.as_deref(), a.hardware.as_deref()))?;
    let report = scalability_report(&robot.sections()[0], &hw)?;
    io::check_finite(&report, "the scalability figures")?;
    if !a.table {
        return Ok(ScalabilityOut::Json(Box::new(ScalabilityJson {
            report,
            robot: robot.name().map(str::to_owned),
            hardware: hw,
        })));
    }
    let mut out = format!(
        "Table 2.3 for {} (first principles | dissertation | printed eqs. at printed counts)\n",
        robot.name().unwrap_or("robot")
    );
    out += &format!(
        "{:<30} {:<20} {:<20} {:<20}\n",
        "limit", "ours", "dissertation", "printed eqs."
    );
    for [name, ours, printed, equations] in scalability_rows(&report) {
        // "axial loading" -> "Axial loading": a table row starts with a capital.
        let mut chars = name.chars();
        let name: String = chars
            .next()
            .map(|c| c.to_uppercase().chain(chars).collect())
            .unwrap_or_default();
        out += &format!("{name:<30} {ours:<20} {printed:<20} {equations:<20}\n");
    }
    Ok(ScalabilityOut::Table(out))
}
