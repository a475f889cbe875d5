//! `cctk hw sim-step|circle|soak|scan`: simulated module experiments, the soak test and the
//! bus scan (cc-hw).

use crate::Globals;
use crate::common::{DEFAULT_ROBOT, hardware, hardware_choice};
use crate::io;
use anyhow::{Result, bail};
use cc_hw::control::LoopKind;
use cc_hw::{BusMaster, FaultSettings, ModuleInfo, SimBus, SimSettings};
use cc_kinematics::Real;
use cc_kinematics::param::Shown;
use cc_toolkit::reproduce::arm::{SoakReport, SoakSettings, soak};
use cc_toolkit::reproduce::module::{
    CircleErrors, Rig, StepMetrics, StepResponse, TABLE_2_4, fig_2_10_target,
};
use serde::Serialize;
use std::path::PathBuf;

/// Longest `sim-step --duration`, s: 60. The step settles in about 1 s; a minute holds sixty
/// settling times.
const MAX_STEP_DURATION: Real = 60.0;
/// Longest `circle --period`, s: 600. The dissertation's circle takes 10 s.
const MAX_PERIOD: Real = 600.0;
/// Most `soak --commands`: 10⁶ (the default 2000 takes about a second).
const MAX_COMMANDS: usize = 1_000_000;
/// `soak --rate` range, Hz: 1 to 1000 (the modules' control loop runs at 100 Hz; a command
/// slower than one a second is not a trajectory).
const RATE_RANGE: (Real, Real) = (1.0, 1_000.0);
/// Longest simulated soak, s (`commands / rate`): an hour.
const MAX_SOAK_TIME: Real = 3_600.0;
/// Most simulated module steps of one run (simulated time / `dt` × modules): 10⁸, about two
/// minutes of computing at about 1 µs a step. Bounds the work when `--sim` sets a fine `dt`.
const MAX_MODULE_STEPS: Real = 1e8;
/// Time the circle is approached before it is tracked, s.
const LEAD_IN: Real = 2.0;

/// `cctk hw` and its options shared by every hardware subcommand.
#[derive(Debug, clap::Args)]
pub(crate) struct HwArgs {
    /// Module hardware: origami-gen1, origami-gen2 or a JSON file of cc_hw::ModuleHardware
    /// [default: the --robot preset's; origami-gen2 for a robot read from a file].
    #[arg(long, global = true)]
    hardware: Option<String>,
    /// Simulation settings (JSON of cc_hw::SimSettings; missing fields keep their defaults);
    /// default: cc_hw::SimSettings::default(). A run simulates at most 1e8 module steps of
    /// `dt` (simulated time / dt × modules).
    #[arg(long, global = true)]
    sim: Option<PathBuf>,
    #[command(subcommand)]
    command: HwCommand,
}

#[derive(Debug, clap::Subcommand)]
enum HwCommand {
    /// Step response of Fig. 2.10 on the simulated first section, open and closed loop.
    SimStep {
        /// Simulated duration, s: 0.5 to 60.
        #[arg(long, default_value_t = 3.0)]
        duration: f64,
        /// Write an SVG of the four parameters over time.
        #[arg(long)]
        plot: Option<PathBuf>,
    },
    /// Circle tracking of Table 2.4 on the simulated first section, open and closed loop.
    Circle {
        /// Time for one turn of phi, s: positive, at most 600.
        #[arg(long, default_value_t = 10.0)]
        period: f64,
        /// Write an SVG of the tip paths and errors.
        #[arg(long)]
        plot: Option<PathBuf>,
    },
    /// Drive the simulated arm through a trajectory with random faults; account for every command.
    Soak {
        /// Fault rate: fraction of faulty transfers, and drop-offs / motor faults per second per module.
        #[arg(long, default_value_t = 0.05)]
        faults: f64,
        /// Seed of the fault injection.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Arm commands to give: 1 to 1000000, at most an hour of commands at --rate.
        #[arg(long, default_value_t = 2000)]
        commands: usize,
        /// Command rate, Hz: 1 to 1000.
        #[arg(long, default_value_t = 50.0)]
        rate: f64,
    },
    /// List the modules on a bus: the simulated one (one module per section), or /dev/i2c-N.
    Scan {
        /// Linux I2C device (needs the `linux-i2c` feature).
        #[arg(long)]
        device: Option<PathBuf>,
    },
}

/// The four parameters' step figures.
#[derive(Serialize)]
pub(crate) struct StepOut {
    s: StepMetrics,
    phi: StepMetrics,
    kappa: StepMetrics,
    theta: StepMetrics,
}

impl From<&StepResponse> for StepOut {
    fn from(r: &StepResponse) -> Self {
        Self {
            s: r.s,
            phi: r.phi,
            kappa: r.kappa,
            theta: r.theta,
        }
    }
}

/// The commanded step: an arc and its bend angle.
#[derive(Serialize)]
pub(crate) struct Target {
    s: Real,
    kappa: Real,
    phi: Real,
    theta: Real,
}

/// The step response as the dissertation states it.
#[derive(Serialize)]
pub(crate) struct PrintedStep {
    rise_time_s: Real,
    overshoot: Real,
    settling_time_s: Real,
}

/// What `hw sim-step` prints.
#[derive(Serialize)]
pub(crate) struct SimStepOut {
    /// Absent for an unnamed robot (no JSON `null`).
    #[serde(skip_serializing_if = "Option::is_none")]
    robot: Option<String>,
    section: usize,
    target: Target,
    open_loop: StepOut,
    closed_loop: StepOut,
    dissertation: PrintedStep,
}

/// Table 2.4's errors, m.
#[derive(Serialize)]
pub(crate) struct PrintedErrors {
    max_horizontal_m: Real,
    rms_horizontal_m: Real,
    max_vertical_m: Real,
    rms_vertical_m: Real,
}

impl PrintedErrors {
    fn row(i: usize) -> Self {
        let r = TABLE_2_4[i];
        Self {
            max_horizontal_m: r[0],
            rms_horizontal_m: r[1],
            max_vertical_m: r[2],
            rms_vertical_m: r[3],
        }
    }
}

/// Table 2.4 as printed.
#[derive(Serialize)]
pub(crate) struct PrintedCircle {
    open_loop: PrintedErrors,
    closed_loop: PrintedErrors,
}

/// What `hw circle` prints.
#[derive(Serialize)]
pub(crate) struct CircleOut {
    /// Absent for an unnamed robot (no JSON `null`).
    #[serde(skip_serializing_if = "Option::is_none")]
    robot: Option<String>,
    section: usize,
    period_s: Real,
    open_loop: CircleErrors,
    closed_loop: CircleErrors,
    dissertation: PrintedCircle,
}

/// What `hw scan` prints.
#[derive(Serialize)]
pub(crate) struct ScanOut {
    bus: String,
    modules: Vec<ModuleInfo>,
    failed: Vec<(u8, String)>,
}

/// The output of the subcommand run.
#[derive(Serialize)]
#[serde(untagged)]
pub(crate) enum HwOut {
    SimStep(Box<SimStepOut>),
    Circle(Box<CircleOut>),
    Soak(SoakReport),
    Scan(ScanOut),
}

fn in_range(option: &str, value: Real, (lo, hi): (Real, Real), unit: &str) -> Result<()> {
    if !(lo..=hi).contains(&value) {
        bail!(
            "{option} {}: must be {} to {} {unit}",
            Shown(value),
            Shown(lo),
            Shown(hi)
        );
    }
    Ok(())
}

/// Runs one `hw` subcommand on the first section of `--robot` (sim-step, circle) or the
/// whole robot (soak, scan).
pub(crate) fn run(g: &Globals, a: &HwArgs) -> Result<HwOut> {
    // The options first: they are cheap to check and name what to fix.
    match &a.command {
        HwCommand::SimStep { duration, .. } => {
            in_range("--duration", *duration, (0.5, MAX_STEP_DURATION), "s")?;
        }
        HwCommand::Circle { period, .. } => {
            if !(period.is_finite() && *period > 0.0 && *period <= MAX_PERIOD) {
                bail!(
                    "--period {}: must be positive and at most {} s",
                    Shown(*period),
                    Shown(MAX_PERIOD)
                );
            }
        }
        HwCommand::Soak { commands, rate, .. } => {
            if *commands == 0 || *commands > MAX_COMMANDS {
                bail!("--commands {commands}: must be 1 to {MAX_COMMANDS}");
            }
            in_range("--rate", *rate, RATE_RANGE, "Hz")?;
            let time = *commands as Real / rate;
            if time > MAX_SOAK_TIME {
                bail!(
                    "--commands {commands} at --rate {} Hz last {} s: at most {} s (an hour)",
                    Shown(*rate),
                    Shown(time),
                    Shown(MAX_SOAK_TIME)
                );
            }
        }
        HwCommand::Scan { .. } => {}
    }
    let robot = g.robot(DEFAULT_ROBOT)?;
    let hw = hardware(hardware_choice(g.robot.as_deref(), a.hardware.as_deref()))?;
    let sim: SimSettings = match &a.sim {
        Some(p) => io::json_file(p, "--sim", "a JSON object of cc_hw::SimSettings")?,
        None => SimSettings::default(),
    };
    sim.validate().map_err(|e| anyhow::anyhow!("--sim: {e}"))?;
    // The work of the simulation: module steps of `dt`.
    let (simulated, modules, what) = match &a.command {
        HwCommand::SimStep { duration, .. } => (2.0 * duration, 1, "2 × --duration"),
        HwCommand::Circle { period, .. } => (2.0 * (period + LEAD_IN), 1, "2 × (--period + 2 s)"),
        HwCommand::Soak { commands, rate, .. } => (
            *commands as Real / rate,
            robot.sections().len(),
            "--commands / --rate",
        ),
        HwCommand::Scan { .. } => (0.0, 0, ""),
    };
    let steps = simulated / sim.dt * modules as Real;
    if steps > MAX_MODULE_STEPS {
        bail!(
            "{what} = {} s of simulation at --sim dt = {} s on {modules} module(s) is {} module \
             steps: at most {} (about two minutes of computing)",
            Shown(simulated),
            Shown(sim.dt),
            Shown(steps),
            Shown(MAX_MODULE_STEPS)
        );
    }
    let section = &robot.sections()[0];
    let name = robot.name().map(str::to_owned);
    let rig = Rig::new(section, &hw, &sim);
    Ok(match &a.command {
        HwCommand::SimStep { duration, plot } => {
            let open = rig.step_response(LoopKind::Open, *duration)?;
            let closed = rig.step_response(LoopKind::Closed, *duration)?;
            let t = fig_2_10_target(section);
            let out = SimStepOut {
                robot: name,
                section: 0,
                target: Target {
                    s: t.length,
                    kappa: t.curvature,
                    phi: t.bend_direction,
                    theta: t.bend_angle(),
                },
                open_loop: (&open).into(),
                closed_loop: (&closed).into(),
                dissertation: PrintedStep {
                    rise_time_s: 0.5,
                    overshoot: 0.0,
                    settling_time_s: 1.0,
                },
            };
            io::check_finite(&out, "the step response")?;
            if let Some(p) = plot {
                let svg = cc_toolkit::plot::hw::step_response_svg_string(&open, &closed)?;
                io::write_file(p, "--plot", svg.as_bytes())?;
            }
            HwOut::SimStep(Box::new(out))
        }
        HwCommand::Circle { period, plot } => {
            let open = rig.circle_tracking(LoopKind::Open, *period, LEAD_IN)?;
            let closed = rig.circle_tracking(LoopKind::Closed, *period, LEAD_IN)?;
            if let Some(p) = plot {
                io::check_finite(&(&open, &closed), "the circle errors")?;
                let svg = cc_toolkit::plot::hw::circle_svg_string(&open, &closed)?;
                io::write_file(p, "--plot", svg.as_bytes())?;
            }
            HwOut::Circle(Box::new(CircleOut {
                robot: name,
                section: 0,
                period_s: *period,
                open_loop: open,
                closed_loop: closed,
                dissertation: PrintedCircle {
                    open_loop: PrintedErrors::row(0),
                    closed_loop: PrintedErrors::row(1),
                },
            }))
        }
        HwCommand::Soak {
            faults,
            seed,
            commands,
            rate,
        } => {
            let settings = SoakSettings {
                commands: *commands,
                rate: *rate,
                faults: FaultSettings::at_rate(*faults, *seed),
                ..SoakSettings::default()
            };
            settings
                .faults
                .validate()
                .map_err(|e| anyhow::anyhow!("--faults: {e}"))?;
            HwOut::Soak(soak(&robot, &hw, &sim, &settings)?)
        }
        HwCommand::Scan { device } => match device {
            None => {
                let bus = SimBus::chain(robot.sections(), &hw, &sim)?;
                let r = BusMaster::new(bus).scan();
                HwOut::Scan(ScanOut {
                    bus: "simulated".into(),
                    modules: r.modules,
                    failed: r.failed,
                })
            }
            Some(path) => HwOut::Scan(scan_device(path)?),
        },
    })
}

#[cfg(feature = "linux-i2c")]
fn scan_device(path: &std::path::Path) -> Result<ScanOut> {
    use anyhow::Context;
    let dev = linux_embedded_hal::I2cdev::new(path)
        .with_context(|| format!("--device {}", path.display()))?;
    let r = BusMaster::new(dev).scan();
    Ok(ScanOut {
        bus: path.display().to_string(),
        modules: r.modules,
        failed: r.failed,
    })
}

#[cfg(not(feature = "linux-i2c"))]
fn scan_device(path: &std::path::Path) -> Result<ScanOut> {
    bail!(
        "--device {}: cctk was built without the `linux-i2c` feature \
         (cargo build --features linux-i2c)",
        path.display()
    )
}
