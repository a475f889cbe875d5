//! `cctk gait`: a snake-gait schedule, streamed sample by sample.

use crate::common::DEFAULT_ROBOT;
use crate::{Globals, MAX_SECTIONS};
use anyhow::{Result, bail};
use cc_kinematics::Real;
use cc_kinematics::param::Shown;
use cc_planning::{GaitKind, GaitParams, GaitSample, gait_samples};

/// Longest schedule, s: a day. A gait is a few periods of seconds; a longer request is a
/// mistake.
const MAX_DURATION: Real = 86_400.0;
/// Highest sample rate, Hz: 1 kHz, ten times the modules' 100 Hz control rate.
const MAX_RATE: Real = 1_000.0;
/// Most module samples (`duration × rate × modules`): 10⁸, about 15 GB of JSON.
const MAX_MODULE_SAMPLES: Real = 1e8;

/// Options of `cctk gait`.
#[derive(Debug, clap::Args)]
pub(crate) struct GaitArgs {
    /// Gait.
    #[arg(long, value_enum)]
    kind: GaitKind,
    /// Number of modules, 1 to 112 (one I2C bus).
    #[arg(long, default_value_t = 4)]
    modules: usize,
    /// Duration, s: positive, at most 86400 (a day).
    #[arg(long, default_value_t = 4.0)]
    duration: f64,
    /// Samples per second: positive, at most 1000 (ten times the modules' control rate);
    /// duration × rate × modules at most 1e8.
    #[arg(long, default_value_t = 20.0)]
    rate: f64,
}

fn positive_at_most(option: &str, value: Real, max: Real, unit: &str) -> Result<()> {
    if !(value.is_finite() && value > 0.0 && value <= max) {
        bail!(
            "{option} {}: must be positive and at most {} {unit}",
            Shown(value),
            Shown(max)
        );
    }
    Ok(())
}

/// Checks the options; yields the samples one at a time (printed as they come).
pub(crate) fn run(g: &Globals, a: &GaitArgs) -> Result<impl Iterator<Item = Result<GaitSample>>> {
    if a.modules == 0 || a.modules > MAX_SECTIONS {
        bail!(
            "--modules {}: must be at least 1 and at most {MAX_SECTIONS} (one I2C bus)",
            a.modules
        );
    }
    positive_at_most("--duration", a.duration, MAX_DURATION, "s (a day)")?;
    positive_at_most("--rate", a.rate, MAX_RATE, "Hz")?;
    let total = a.duration * a.rate * a.modules as Real;
    if total > MAX_MODULE_SAMPLES {
        bail!(
            "--duration {} × --rate {} × --modules {} = {} module samples: at most {}",
            Shown(a.duration),
            Shown(a.rate),
            a.modules,
            Shown(total),
            Shown(MAX_MODULE_SAMPLES)
        );
    }
    let robot = g.robot(DEFAULT_ROBOT)?;
    let samples = gait_samples(
        &robot,
        &GaitParams::of(a.kind),
        a.modules,
        a.duration,
        a.rate,
    )?;
    Ok(samples.map(|s| s.map_err(anyhow::Error::from)))
}
