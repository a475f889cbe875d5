//! `cctk locomote`: the OriSnake on the ground ([`cc_planning::locomotion`]), one gait or the
//! parameter search of section 5.1.

use anyhow::{Context, Result, bail};
use cc_kinematics::Real;
use cc_planning::locomotion::{
    Locomotion, LocomotionSettings, SnakeBody, SweepRow, fastest, simulate, sweep_with_progress,
};
use cc_planning::{GaitKind, GaitParams};
use serde::Serialize;
use std::path::PathBuf;

/// Which gait.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub(crate) enum LocomoteGait {
    /// Lateral undulation.
    Serpentine,
    /// Sidewinding.
    Sidewinding,
}

/// Arguments of `cctk locomote`.
#[derive(Debug, clap::Args)]
pub(crate) struct LocomoteArgs {
    /// Gait.
    #[arg(long, value_enum)]
    gait: LocomoteGait,
    /// Maximum bending angle β, rad (default: 45°).
    #[arg(long, conflicts_with = "sweep")]
    beta: Option<Real>,
    /// Offset between modules α, rad (default: 50° serpentine, π/2 sidewinding).
    #[arg(long, conflicts_with = "sweep")]
    alpha: Option<Real>,
    /// Bending rate γ (serpentine) or bending-plane rate ω (sidewinding), rad/s, positive and
    /// at most 100 (default: 180°/s serpentine, 276°/s sidewinding).
    #[arg(long)]
    omega: Option<Real>,
    /// Simulated time, s.
    #[arg(long, default_value_t = 10.0)]
    duration: Real,
    /// Steps per second, Hz.
    #[arg(long, default_value_t = 100.0)]
    rate_hz: Real,
    /// Run the parameter search instead of one gait (serpentine: β ∈ {45°, 60°} × α from 10°
    /// to 90° in 10° steps at --omega; sidewinding: β ∈ {30°, 45°, 60°} × ω ∈ {92, 184, 276,
    /// 368}°/s).
    #[arg(long)]
    sweep: bool,
    /// The body (`cc_planning::locomotion::SnakeBody` as JSON; missing fields keep the
    /// OriSnake's values).
    #[arg(long)]
    body: Option<PathBuf>,
}

/// Output of one gait.
#[derive(Debug, Serialize)]
pub(crate) struct LocomoteOutput {
    /// `[t, x, y]` of the centre of mass per step (s, m), world frame.
    com: Vec<[Real; 3]>,
    /// Heading of the tail-to-head chord per step, rad (unwrapped).
    heading: Vec<Real>,
    /// Mean speed over the last whole gait periods, m/s.
    speed_m_s: Real,
    /// Speed in body lengths per second.
    body_lengths_per_s: Real,
    /// Whether the motors could not follow the schedule.
    limited_by_motors: bool,
    /// Wall-clock time per step, µs.
    solve_time_us_per_step: Real,
    /// The gait run.
    gait: GaitJson,
    /// Fastest tendon speed the schedule asked for, m/s.
    required_tendon_speed_m_s: Real,
    /// Fastest tendon speed the motors have, m/s.
    tendon_speed_max_m_s: Real,
    /// Net heading change per gait period, rad.
    rotation_per_period_rad: Real,
    /// Steps whose cone program failed.
    failed_steps: usize,
}

/// A gait's parameters in the output.
#[derive(Clone, Copy, Debug, Serialize)]
pub(crate) struct GaitJson {
    kind: &'static str,
    beta: Real,
    alpha: Real,
    omega: Real,
}

impl From<&GaitParams> for GaitJson {
    fn from(g: &GaitParams) -> Self {
        Self {
            kind: match g.kind {
                GaitKind::Serpentine => "serpentine",
                GaitKind::Sidewinding => "sidewinding",
            },
            beta: g.bend,
            alpha: g.offset,
            omega: g.rate,
        }
    }
}

/// One row of a sweep.
#[derive(Clone, Copy, Debug, Serialize)]
pub(crate) struct SweepJson {
    beta: Real,
    alpha: Real,
    omega: Real,
    speed_m_s: Real,
    body_lengths_per_s: Real,
    limited_by_motors: bool,
    rotation_per_period_rad: Real,
}

impl From<&SweepRow> for SweepJson {
    fn from(r: &SweepRow) -> Self {
        Self {
            beta: r.gait.bend,
            alpha: r.gait.offset,
            omega: r.gait.rate,
            speed_m_s: r.speed,
            body_lengths_per_s: r.body_lengths_per_s,
            limited_by_motors: r.limited_by_motors,
            rotation_per_period_rad: r.rotation_per_period,
        }
    }
}

/// Output of a sweep.
#[derive(Debug, Serialize)]
pub(crate) struct SweepOutput {
    rows: Vec<SweepJson>,
    best: SweepJson,
}

/// What `cctk locomote` prints.
#[derive(Debug, Serialize)]
#[serde(untagged)]
pub(crate) enum Output {
    /// One gait.
    Run(Box<LocomoteOutput>),
    /// The parameter search.
    Sweep(SweepOutput),
}

fn body(path: Option<&std::path::Path>) -> Result<SnakeBody> {
    let Some(path) = path else {
        return Ok(SnakeBody::orisnake());
    };
    let body: SnakeBody = crate::io::json_file(
        path,
        "--body",
        "a snake body (cc_planning::locomotion::SnakeBody as JSON)",
    )?;
    body.validate()
        .with_context(|| format!("--body {}", path.display()))?;
    Ok(body)
}

/// Largest `--omega`, rad/s: 100 rad/s is about 20 times the dissertation's fastest gait
/// (276°/s), far beyond what the modules' motors follow; larger rates only overflow the
/// schedule.
const MAX_RATE: Real = 100.0;

/// The gait options in their ranges: `|β| ≤ π`, `|α| ≤ 2π`, `0 < ω ≤ MAX_RATE`.
fn check_gait(g: &GaitParams) -> Result<()> {
    use std::f64::consts::{PI, TAU};
    for (name, v, max) in [
        ("--beta", g.bend, PI),
        ("--alpha", g.offset, TAU),
        ("--omega", g.rate, MAX_RATE),
    ] {
        let shown = cc_kinematics::param::Shown(v);
        if !v.is_finite() {
            bail!("{name} {shown} must be finite");
        }
        if v.abs() > max {
            bail!("{name} {shown}: must be at most {max:.4} in magnitude");
        }
    }
    if g.rate <= 0.0 {
        bail!(
            "--omega {}: must be positive",
            cc_kinematics::param::Shown(g.rate)
        );
    }
    Ok(())
}

fn degrees(d: Real) -> Real {
    d.to_radians()
}

/// Runs `cctk locomote`.
///
/// # Errors
/// Bad options or body file, named.
pub(crate) fn run(args: &LocomoteArgs) -> Result<Output> {
    let body = body(args.body.as_deref())?;
    let settings = LocomotionSettings {
        duration: args.duration,
        rate_hz: args.rate_hz,
        ..LocomotionSettings::default()
    };
    settings.validate().context("--duration / --rate-hz")?;
    let kind = match args.gait {
        LocomoteGait::Serpentine => GaitKind::Serpentine,
        LocomoteGait::Sidewinding => GaitKind::Sidewinding,
    };
    let base = GaitParams::of(kind);
    if let Some(w) = args.omega {
        check_gait(&GaitParams { rate: w, ..base })?;
    }
    if args.sweep {
        let gaits: Vec<GaitParams> = match kind {
            GaitKind::Serpentine => {
                let rate = args.omega.unwrap_or(base.rate);
                [45.0, 60.0]
                    .iter()
                    .flat_map(|&b| {
                        (1..=9).map(move |k| GaitParams {
                            bend: degrees(b),
                            offset: degrees(10.0 * Real::from(k)),
                            rate,
                            ..base
                        })
                    })
                    .collect()
            }
            GaitKind::Sidewinding => {
                if args.omega.is_some() {
                    bail!("--omega: the sidewinding sweep varies ω itself; leave --omega out");
                }
                [30.0, 45.0, 60.0]
                    .iter()
                    .flat_map(|&b| {
                        [92.0, 184.0, 276.0, 368.0].map(move |w| GaitParams {
                            bend: degrees(b),
                            rate: degrees(w),
                            ..base
                        })
                    })
                    .collect()
            }
        };
        let bar = crate::progress::bar(gaits.len() as u64, "locomote --sweep");
        let rows = sweep_with_progress(&body, &gaits, &settings, |done, _| {
            bar.set_position(done as u64);
        })?;
        bar.finish_and_clear();
        let best = fastest(&rows).context("the sweep is empty")?;
        return Ok(Output::Sweep(SweepOutput {
            rows: rows.iter().map(SweepJson::from).collect(),
            best: SweepJson::from(&best),
        }));
    }
    let gait = GaitParams {
        bend: args.beta.unwrap_or(base.bend),
        offset: args.alpha.unwrap_or(base.offset),
        rate: args.omega.unwrap_or(base.rate),
        ..base
    };
    check_gait(&gait)?;
    let start = std::time::Instant::now();
    let run: Locomotion = simulate(&body, &gait, &settings)?;
    let elapsed = start.elapsed().as_secs_f64();
    Ok(Output::Run(Box::new(LocomoteOutput {
        com: run
            .samples
            .iter()
            .map(|s| [s.t, s.com[0], s.com[1]])
            .collect(),
        heading: run.samples.iter().map(|s| s.heading).collect(),
        speed_m_s: run.speed,
        body_lengths_per_s: run.body_lengths_per_s,
        limited_by_motors: run.follow.limited_by_motors,
        solve_time_us_per_step: elapsed * 1e6 / run.steps.max(1) as Real,
        gait: GaitJson::from(&gait),
        required_tendon_speed_m_s: run.follow.required_tendon_speed,
        tendon_speed_max_m_s: settings.motors.tendon_speed_max,
        rotation_per_period_rad: run.rotation_per_period,
        failed_steps: run.failed_steps,
    })))
}
