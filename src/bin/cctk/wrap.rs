//! `cctk wrap`: touch-based wraps of an object read from stdin (section 5.2).

use crate::Globals;
use crate::common::{DEFAULT_WRAP_ROBOT, WrapOptions, WrapRequest};
use crate::io;
use anyhow::{Context, Result};
use cc_kinematics::{ArcParams, Real};
use cc_planning::wrap::WrapStep;
use cc_planning::{Wrap, WrapMode, WrapProblem, WrapStop};
use rand::SeedableRng;
use serde::{Serialize, Serializer};
use std::path::PathBuf;
use std::time::Instant;

/// Options of `cctk wrap`.
#[derive(Debug, clap::Args)]
pub(crate) struct WrapArgs {
    #[command(flatten)]
    options: WrapOptions,
    /// Also write an SVG of the wraps (top view of the base x-z plane).
    #[arg(long)]
    plot: Option<PathBuf>,
}

/// One wrap as printed: the library's [`Wrap`] with its last step spelled out.
#[derive(Serialize)]
struct WrapView<'a> {
    #[serde(skip_serializing_if = "Option::is_none")]
    lift: Option<Real>,
    stop: WrapStop,
    configurations: usize,
    final_commanded: &'a [ArcParams],
    final_actual: &'a [ArcParams],
    contacts: &'a [bool],
    steps: &'a [WrapStep],
}

fn views<S: Serializer>(wraps: &[Wrap], s: S) -> Result<S::Ok, S::Error> {
    s.collect_seq(wraps.iter().map(|w| {
        let last = w.last();
        WrapView {
            lift: w.lift,
            stop: w.stop,
            configurations: w.steps.len(),
            final_commanded: &last.commanded,
            final_actual: &last.actual,
            contacts: &last.contacts,
            steps: &w.steps,
        }
    }))
}

/// What `cctk wrap` prints.
#[derive(Serialize)]
pub(crate) struct WrapOut {
    object: &'static str,
    mode: WrapMode,
    #[serde(serialize_with = "views")]
    wraps: Vec<Wrap>,
    plan_time_us: Real,
}

/// Reads the request, wraps, and writes the picture if asked.
pub(crate) fn run(g: &Globals, a: &WrapArgs) -> Result<WrapOut> {
    let robot = g.robot(DEFAULT_WRAP_ROBOT)?;
    let req = WrapRequest::read()?;
    let n = req.wraps()?;
    let settings = a.options.settings(req.mode)?;
    let problem = WrapProblem::new(robot, &req.object, req.mode, settings).context("wrap")?;
    let mut rng = rand::rngs::StdRng::seed_from_u64(a.options.seed());
    let start = Instant::now();
    let wraps = problem.wraps(n, &mut rng).context("wrap")?;
    let plan_time_us = start.elapsed().as_secs_f64() * 1e6;
    let out = WrapOut {
        object: req.object.spec.class().name(),
        mode: req.mode,
        wraps,
        plan_time_us,
    };
    if let Some(path) = &a.plot {
        io::check_finite(&out, "the wraps")?;
        let panel = cc_toolkit::plot::wrap_panel(&problem, &out.wraps, out.object)?;
        let svg = cc_toolkit::plot::wrap_panels_svg((700, 700), 1, &[panel])?;
        io::write_file(path, "--plot", svg.as_bytes())?;
    }
    Ok(out)
}
