//! `cctk hw …` (simulated module experiments, soak, bus scan) and `cctk scalability`.

use crate::kinematics::{DEFAULT_ROBOT, print_json};
use crate::{Cli, Command};
use anyhow::{Context, Result, bail};
use cc_hw::control::LoopKind;
use cc_hw::{BusMaster, FaultSettings, HardwarePreset, ModuleHardware, SimBus, SimSettings};
use cc_kinematics::Robot;
use cc_kinematics::presets::RobotPreset;
use cc_toolkit::reproduce::arm::{SoakSettings, soak};
use cc_toolkit::reproduce::module::{
    CircleErrors, Rig, StepMetrics, StepResponse, TABLE_2_4, fig_2_10_target, scalability_report,
    scalability_rows,
};
use serde::Serialize;
use serde_json::json;
use std::path::{Path, PathBuf};

/// The `hw` subcommands.
#[derive(Debug, clap::Subcommand)]
pub(crate) enum HwCommand {
    /// Step response of Fig. 2.10 on the simulated first section, open and closed loop.
    SimStep {
        /// Simulated duration, s.
        #[arg(long, default_value_t = 3.0)]
        duration: f64,
        /// Write an SVG of the four parameters over time.
        #[arg(long)]
        plot: Option<PathBuf>,
    },
    /// Circle tracking of Table 2.4 on the simulated first section, open and closed loop.
    Circle {
        /// Time for one turn of phi, s.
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
        /// Arm commands to give.
        #[arg(long, default_value_t = 2000)]
        commands: usize,
        /// Command rate, Hz.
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

/// Parses a JSON file, naming the offending field on failure.
fn json_file<T: serde::de::DeserializeOwned>(p: &Path) -> Result<T> {
    let text = std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
    let de = &mut serde_json::Deserializer::from_str(&text);
    serde_path_to_error::deserialize(de)
        .map_err(|e| anyhow::anyhow!("{}: `{}`: {}", p.display(), e.path(), e.inner()))
}

/// Runs `cctk hw …` and `cctk scalability`: the robot from `--robot`, the module hardware
/// from `--hardware` or, by default, from the `--robot` preset ([`hardware_choice`]).
pub(crate) fn dispatch(cli: &Cli) -> Result<()> {
    let robot = Robot::from_preset_or_file(cli.robot.as_deref().unwrap_or(DEFAULT_ROBOT))
        .context("--robot")?;
    match &cli.command {
        Command::Hw {
            hardware,
            sim,
            command,
        } => {
            let choice = hardware_choice(cli.robot.as_deref(), hardware.as_deref());
            print_json(&run(&robot, choice, sim.as_deref(), command)?, cli.pretty)
        }
        Command::Scalability { table, hardware } => {
            let choice = hardware_choice(cli.robot.as_deref(), hardware.as_deref());
            let out = scalability_cmd(&robot, choice, *table)?;
            if *table {
                print!("{out}");
                Ok(())
            } else {
                print_json(&out, cli.pretty)
            }
        }
        _ => bail!("not a hardware command"),
    }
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
    let hw = match choice {
        Some(name) => match HardwarePreset::from_name(name) {
            Some(p) => p.hardware(),
            None => json_file(Path::new(name))?,
        },
        None => HardwarePreset::FOR_ROBOT_FILES.hardware(),
    };
    hw.validate().context("--hardware")?;
    Ok(hw)
}

#[derive(Serialize)]
struct StepOut<'a> {
    s: &'a StepMetrics,
    phi: &'a StepMetrics,
    kappa: &'a StepMetrics,
    theta: &'a StepMetrics,
}

fn step_out(r: &StepResponse) -> StepOut<'_> {
    StepOut {
        s: &r.s,
        phi: &r.phi,
        kappa: &r.kappa,
        theta: &r.theta,
    }
}

fn circle_out(e: &CircleErrors) -> serde_json::Value {
    json!({
        "max_horizontal_m": e.max_horizontal_m,
        "rms_horizontal_m": e.rms_horizontal_m,
        "max_vertical_m": e.max_vertical_m,
        "rms_vertical_m": e.rms_vertical_m,
    })
}

fn printed_circle_errors(row: usize) -> serde_json::Value {
    let r = TABLE_2_4[row];
    json!({"max_horizontal_m": r[0], "rms_horizontal_m": r[1], "max_vertical_m": r[2], "rms_vertical_m": r[3]})
}

/// Runs one `hw` subcommand with the hardware `hardware_choice` ([`hardware`]); returns its
/// JSON.
pub(crate) fn run(
    robot: &Robot,
    hardware_choice: Option<&str>,
    sim_file: Option<&Path>,
    command: &HwCommand,
) -> Result<String> {
    let hw = hardware(hardware_choice)?;
    let sim: SimSettings = match sim_file {
        Some(p) => json_file(p)?,
        None => SimSettings::default(),
    };
    sim.validate().context("--sim")?;
    let section = &robot.sections()[0];
    let rig = Rig::new(section, &hw, &sim);
    match command {
        HwCommand::SimStep { duration, plot } => {
            if !(duration.is_finite() && *duration >= 0.5) {
                bail!("--duration must be at least 0.5 s, got {duration}");
            }
            let open = rig.step_response(LoopKind::Open, *duration)?;
            let closed = rig.step_response(LoopKind::Closed, *duration)?;
            if let Some(p) = plot {
                cc_toolkit::plot::hw::step_response_svg(p, &open, &closed)?;
            }
            let t = fig_2_10_target(section);
            Ok(serde_json::to_string(&json!({
                "robot": robot.name(),
                "section": 0,
                "target": {"s": t.length, "kappa": t.curvature, "phi": t.bend_direction, "theta": t.bend_angle()},
                "open_loop": step_out(&open),
                "closed_loop": step_out(&closed),
                "dissertation": {"rise_time_s": 0.5, "overshoot": 0.0, "settling_time_s": 1.0},
            }))?)
        }
        HwCommand::Circle { period, plot } => {
            let lead_in = 2.0;
            let open = rig.circle_tracking(LoopKind::Open, *period, lead_in)?;
            let closed = rig.circle_tracking(LoopKind::Closed, *period, lead_in)?;
            if let Some(p) = plot {
                cc_toolkit::plot::hw::circle_svg(p, &open, &closed)?;
            }
            Ok(serde_json::to_string(&json!({
                "robot": robot.name(),
                "section": 0,
                "period_s": period,
                "open_loop": circle_out(&open),
                "closed_loop": circle_out(&closed),
                "dissertation": {"open_loop": printed_circle_errors(0), "closed_loop": printed_circle_errors(1)},
            }))?)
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
            settings.faults.validate().context("--faults")?;
            let r = soak(robot, &hw, &sim, &settings)?;
            Ok(serde_json::to_string(&r)?)
        }
        HwCommand::Scan { device } => match device {
            None => {
                let bus = SimBus::chain(robot.sections(), &hw, &sim)?;
                let r = BusMaster::new(bus).scan();
                Ok(serde_json::to_string(
                    &json!({"bus": "simulated", "modules": r.modules, "failed": r.failed}),
                )?)
            }
            Some(path) => scan_device(path),
        },
    }
}

#[cfg(feature = "linux-i2c")]
fn scan_device(path: &Path) -> Result<String> {
    let dev = linux_embedded_hal::I2cdev::new(path)
        .with_context(|| format!("opening {}", path.display()))?;
    let r = BusMaster::new(dev).scan();
    Ok(serde_json::to_string(
        &json!({"bus": path.display().to_string(), "modules": r.modules, "failed": r.failed}),
    )?)
}

#[cfg(not(feature = "linux-i2c"))]
fn scan_device(path: &Path) -> Result<String> {
    bail!(
        "cannot open {}: cctk was built without the `linux-i2c` feature \
         (cargo build --features linux-i2c)",
        path.display()
    )
}

/// `cctk scalability` with the hardware `hardware_choice` ([`hardware`]): JSON, or a
/// readable table with `--table`.
pub(crate) fn scalability_cmd(
    robot: &Robot,
    hardware_choice: Option<&str>,
    table: bool,
) -> Result<String> {
    let hw = hardware(hardware_choice)?;
    let r = scalability_report(&robot.sections()[0], &hw)?;
    if !table {
        let mut v = serde_json::to_value(&r)?;
        v["robot"] = json!(robot.name());
        v["hardware"] = serde_json::to_value(&hw)?;
        return Ok(serde_json::to_string(&v)?);
    }
    let mut out = format!(
        "Table 2.3 for {} (first principles | dissertation | printed eqs. at printed counts)\n",
        robot.name().unwrap_or("robot")
    );
    out += &format!(
        "{:<30} {:<20} {:<20} {:<20}\n",
        "limit", "ours", "dissertation", "printed eqs."
    );
    for [name, ours, printed, equations] in scalability_rows(&r) {
        // "axial loading" -> "Axial loading": a table row starts with a capital.
        let mut chars = name.chars();
        let name: String = chars
            .next()
            .map(|c| c.to_uppercase().chain(chars).collect())
            .unwrap_or_default();
        out += &format!("{name:<30} {ours:<20} {printed:<20} {equations:<20}\n");
    }
    Ok(out)
}
