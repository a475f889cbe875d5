//! `cctk export-urdf`: the rigid-link URDF approximation, to a file or stdout.

use crate::Globals;
use crate::common::DEFAULT_ROBOT;
use crate::io;
use anyhow::Result;
use cc_kinematics::Real;
use cc_kinematics::urdf::MAX_LINKS_PER_SECTION;
use serde::Serialize;
use std::path::PathBuf;

/// Options of `cctk export-urdf`.
#[derive(Debug, clap::Args)]
pub(crate) struct ExportUrdfArgs {
    /// Chord links per section (K): 1 to 100 (at 100 the chords lie within 10 µm of the arc
    /// of any module); section-end frames are exact for every K.
    #[arg(long, default_value_t = 4)]
    links_per_section: usize,
    /// Output file; the URDF goes to stdout when absent.
    #[arg(short, long)]
    output: Option<PathBuf>,
}

/// What `-o` prints.
#[derive(Serialize)]
pub(crate) struct UrdfSummary {
    #[serde(skip_serializing_if = "Option::is_none")]
    file: Option<String>,
    links_per_section: usize,
    movable_joints: usize,
    sagitta_bound_m: Vec<Real>,
}

/// The URDF itself (no `-o`) or the summary of the file written.
pub(crate) enum ExportOut {
    Urdf(String),
    Summary(UrdfSummary),
}

impl ExportOut {
    /// Prints the URDF text or the summary's JSON.
    pub(crate) fn print(&self, pretty: bool) -> Result<()> {
        match self {
            Self::Urdf(text) => io::print_text(text),
            Self::Summary(s) => io::print_json(s, pretty),
        }
    }
}

/// Builds the URDF; writes it to `-o` (atomically) or returns it for stdout.
pub(crate) fn run(g: &Globals, a: &ExportUrdfArgs) -> Result<ExportOut> {
    let k = a.links_per_section;
    if k == 0 || k > MAX_LINKS_PER_SECTION {
        anyhow::bail!(
            "--links-per-section {k}: must be at least 1 and at most {MAX_LINKS_PER_SECTION}"
        );
    }
    let robot = g.robot(DEFAULT_ROBOT)?;
    let text = robot.to_urdf(k)?;
    let Some(path) = &a.output else {
        return Ok(ExportOut::Urdf(text));
    };
    let summary = UrdfSummary {
        file: Some(path.display().to_string()),
        links_per_section: k,
        movable_joints: robot.urdf_joint_values(&robot.mid_straight(), k)?.len(),
        sagitta_bound_m: robot.urdf_sagitta_bounds(k),
    };
    io::check_finite(&summary, "the summary")?;
    io::write_file(path, "--output", text.as_bytes())?;
    Ok(ExportOut::Summary(summary))
}
