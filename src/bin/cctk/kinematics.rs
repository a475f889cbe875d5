//! The kinematics subcommands: robot, fk, config, jacobian, export-urdf, urdf-joints.

use crate::{Cli, Command};
use anyhow::{Context, Result, bail};
use cc_kinematics::pose_serde::PoseJson;
use cc_kinematics::{ArcParams, Coordinates, Expansion, Real, Robot};
use serde::Serialize;
use serde::de::DeserializeOwned;
use std::io::Read;

/// Jacobian column coordinates on the command line.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub(crate) enum Wrt {
    /// (s, kappa, phi) per section.
    Arc,
    /// (s, u, v) per section.
    Exponential,
    /// (l1, l2, l3) per section.
    Tendon,
}

impl Wrt {
    fn coordinates(self) -> Coordinates {
        match self {
            Self::Arc => Coordinates::Arc,
            Self::Exponential => Coordinates::Exponential,
            Self::Tendon => Coordinates::Tendon,
        }
    }
    fn name(self) -> &'static str {
        match self {
            Self::Arc => "arc",
            Self::Exponential => "exponential",
            Self::Tendon => "tendon",
        }
    }
}

/// Reads and parses stdin, naming the offending element on failure (`[0][1].kappa`).
pub(crate) fn read_stdin<T: DeserializeOwned>(what: &str) -> Result<T> {
    let mut text = String::new();
    std::io::stdin()
        .read_to_string(&mut text)
        .context("reading stdin")?;
    let de = &mut serde_json::Deserializer::from_str(&text);
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let at = if path == "." {
            String::new()
        } else {
            format!(" at `{path}`")
        };
        anyhow::anyhow!("stdin is not {what}{at}: {}", e.inner())
    })
}

pub(crate) fn write<T: Serialize>(value: &T, pretty: bool) -> Result<()> {
    let text = if pretty {
        serde_json::to_string_pretty(value)?
    } else {
        serde_json::to_string(value)?
    };
    emit(&text)
}

/// Writes one line to stdout; a closed pipe (`cctk ... | head`) is not an error.
fn emit(text: &str) -> Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match writeln!(out, "{text}").and_then(|()| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        other => Ok(other.context("writing stdout")?),
    }
}

/// Prints JSON text produced by a subcommand, re-indented with `--pretty`.
pub(crate) fn print_json(text: &str, pretty: bool) -> Result<()> {
    if pretty {
        let v: serde_json::Value = serde_json::from_str(text)?;
        emit(&serde_json::to_string_pretty(&v)?)
    } else {
        emit(text)
    }
}

fn configs(robot: &Robot) -> Result<Vec<Vec<ArcParams>>> {
    let qs: Vec<Vec<ArcParams>> =
        read_stdin("a JSON array of configurations [[{\"s\",\"kappa\",\"phi\"},..],..]")?;
    for (i, q) in qs.iter().enumerate() {
        robot
            .check_limits(q)
            .with_context(|| format!("configuration {i}"))?;
    }
    Ok(qs)
}

#[derive(Serialize)]
struct FkOut {
    tip: PoseJson,
    frames: Vec<PoseJson>,
    tendon_lengths: Vec<[Real; 3]>,
    /// Robots with tendons from the base: each actuator's displacement, m.
    #[serde(skip_serializing_if = "Option::is_none")]
    actuator_displacements: Option<Vec<Real>>,
}

/// One input of `config`: a section's tendon lengths per section, or (any robot, e.g. one
/// with tendons from the base) the `3n` actuator displacements.
#[derive(serde::Deserialize)]
#[serde(untagged)]
enum ConfigInput {
    Tendons(Vec<[Real; 3]>),
    Actuators(Vec<Real>),
}

#[derive(Serialize)]
struct JacobianOut {
    wrt: &'static str,
    rows: usize,
    cols: usize,
    matrix: Vec<Vec<Real>>,
}

#[derive(Serialize)]
struct UrdfSummary {
    file: Option<String>,
    links_per_section: usize,
    movable_joints: usize,
    sagitta_bound_m: Vec<Real>,
}

/// Robot of the kinematics, IK and growth commands when `--robot` is not given.
pub(crate) const DEFAULT_ROBOT: &str = "origami-arm";

pub(crate) fn run(cli: &Cli) -> Result<()> {
    let robot = Robot::from_preset_or_file(cli.robot.as_deref().unwrap_or(DEFAULT_ROBOT))
        .context("--robot")?;
    let pretty = cli.pretty;
    match &cli.command {
        // These pick their own default robot or hardware; `main` dispatches them before this.
        Command::Wrap { .. }
        | Command::Calibrate(_)
        | Command::Classify { .. }
        | Command::Hw { .. }
        | Command::Scalability { .. } => {
            unreachable!("wrap, calibrate, classify, hw and scalability are dispatched in main")
        }
        Command::Robot => write(robot.description(), pretty),
        Command::Fk => {
            let out = configs(&robot)?
                .iter()
                .map(|q| {
                    let fwd = robot.forward(q)?;
                    Ok(FkOut {
                        tip: (&fwd.tip).into(),
                        frames: fwd.tip_plates.iter().map(PoseJson::from).collect(),
                        tendon_lengths: robot.tendon_lengths(q)?,
                        actuator_displacements: if robot.has_base_routing() {
                            Some(robot.actuator_displacements(q)?)
                        } else {
                            None
                        },
                    })
                })
                .collect::<Result<Vec<_>>>()?;
            write(&out, pretty)
        }
        Command::Config => {
            let sets: Vec<ConfigInput> = read_stdin(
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
            write(&out, pretty)
        }
        Command::Jacobian { wrt, taylor } => {
            let expansion = match taylor {
                None => Expansion::Exact,
                Some(degree) => Expansion::Taylor { degree: *degree },
            };
            let mut j = cc_kinematics::nalgebra::Matrix6xX::zeros(robot.dof());
            let out = configs(&robot)?
                .iter()
                .map(|q| {
                    robot.jacobian_into(q, wrt.coordinates(), expansion, &mut j)?;
                    Ok(JacobianOut {
                        wrt: wrt.name(),
                        rows: 6,
                        cols: j.ncols(),
                        matrix: j.row_iter().map(|r| r.iter().copied().collect()).collect(),
                    })
                })
                .collect::<Result<Vec<_>>>()?;
            write(&out, pretty)
        }
        Command::ExportUrdf {
            links_per_section,
            output,
        } => {
            let text = robot.to_urdf(*links_per_section)?;
            let Some(path) = output else {
                print!("{text}");
                return Ok(());
            };
            std::fs::write(path, &text).with_context(|| format!("writing {}", path.display()))?;
            let movable = robot
                .urdf_joint_values(&robot.mid_straight(), *links_per_section)?
                .len();
            write(
                &UrdfSummary {
                    file: Some(path.display().to_string()),
                    links_per_section: *links_per_section,
                    movable_joints: movable,
                    sagitta_bound_m: robot.urdf_sagitta_bounds(*links_per_section),
                },
                pretty,
            )
        }
        Command::Ik {
            method,
            space,
            trajectory,
        } => {
            let mut text = String::new();
            std::io::stdin()
                .read_to_string(&mut text)
                .context("reading stdin")?;
            print_json(
                &crate::ik::run(&robot, *method, *space, *trajectory, &text)?,
                pretty,
            )
        }
        Command::Grow { method } => {
            let mut text = String::new();
            std::io::stdin()
                .read_to_string(&mut text)
                .context("reading stdin")?;
            print_json(&crate::planning::grow(&robot, *method, &text)?, pretty)
        }
        Command::Gait {
            kind,
            modules,
            duration,
            rate,
        } => print_json(
            &crate::planning::gait(&robot, *kind, *modules, *duration, *rate)?,
            pretty,
        ),
        Command::Sense { command } => crate::sensing::sense(&robot, command, pretty),
        Command::MagnetField { dipole } => crate::sensing::magnet_field(*dipole, pretty),
        Command::UrdfJoints { links_per_section } => {
            if *links_per_section == 0 {
                bail!("--links-per-section must be at least 1");
            }
            let out = configs(&robot)?
                .iter()
                .map(|q| Ok(robot.urdf_joint_values(q, *links_per_section)?))
                .collect::<Result<Vec<_>>>()?;
            write(&out, pretty)
        }
    }
}
