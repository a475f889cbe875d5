//! `cctk ik`: inverse kinematics of JSON targets.

use anyhow::{Context, Result, bail};
use cc_ik::{Cost, DlsSettings, IkTarget, Method, ReachSettings, Space, SqpSettings};
use cc_kinematics::pose_serde::PoseJson;
use cc_kinematics::{ArcParams, ExpCoords, Pose, Real, Robot};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Solver choice on the command line.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub(crate) enum IkMethod {
    /// Damped least squares (eqs. 3.5–3.6).
    Dls,
    /// Cost 1: minimum weighted pose error within the limits.
    PoseError,
    /// Cost 2: minimum curvature subject to the pose.
    MinCurvature,
    /// Cost 3: minimum step from the previous solution subject to the pose.
    MinStep,
}

/// Iteration space on the command line.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub(crate) enum IkSpace {
    /// Tendon lengths.
    Tendon,
    /// Arc parameters (exponential coordinates).
    Arc,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TargetJson {
    translation: [Real; 3],
    /// Required unless `position_only`.
    #[serde(default)]
    rotation: Option<[[Real; 3]; 3]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Request {
    targets: Vec<TargetJson>,
    #[serde(default)]
    initial: Option<Vec<ArcParams>>,
    #[serde(default)]
    position_only: bool,
}

#[derive(Serialize)]
struct Out {
    status: &'static str,
    config: Vec<ArcParams>,
    tendon_lengths: Vec<[Real; 3]>,
    position_error: Real,
    orientation_error: Real,
    iterations: usize,
    restarts: usize,
    solve_time_us: Real,
    /// Robots with tendons from the base: each actuator's displacement (m, positive pulls).
    #[serde(skip_serializing_if = "Option::is_none")]
    actuator_displacements: Option<Vec<Real>>,
    /// Robots with an `actuation` block: the motor commands (m, actuator order).
    #[serde(skip_serializing_if = "Option::is_none")]
    motor_commands: Option<MotorCommands>,
}

/// Motor commands for an IK answer: with the calibrated statics, solved in that model for the
/// tip position; otherwise `o + d / g` of the kinematic displacements.
#[derive(Serialize)]
struct MotorCommands {
    /// `"statics"` (the calibrated model of cc_sensing::calibrate) or `"kinematic"`.
    model: &'static str,
    commands: Vec<Real>,
    /// Channel of each command (empty: actuator order).
    channels: Vec<String>,
    /// `"converged"`, `"iteration_limit"` or `"stalled"` (statics), `"exact"` (kinematic).
    status: &'static str,
    /// Tip position error of the commands in their model, m.
    position_error: Real,
}

/// Pretension kept on every tendon by the statics solve, m (see
/// `cc_sensing::calibrate::Model::solve_commands`).
const PRETENSION_M: Real = 5e-5;

fn motor_commands(
    robot: &Robot,
    config: &[ArcParams],
    target: &Pose,
) -> Result<Option<MotorCommands>> {
    let Some(act) = &robot.description().actuation else {
        return Ok(None);
    };
    if act.statics.is_some() {
        let model = cc_sensing::calibrate::Model::new(robot)?;
        let sol = model.solve_commands(target.translation.vector, PRETENSION_M)?;
        use cc_sensing::calibrate::CommandStatus as S;
        return Ok(Some(MotorCommands {
            model: "statics",
            commands: sol.commands,
            channels: act.channels.clone(),
            status: match sol.status {
                S::Converged => "converged",
                S::IterationLimit => "iteration_limit",
                S::Stalled => "stalled",
            },
            position_error: sol.position_error,
        }));
    }
    let d = robot.actuator_displacements(config)?;
    Ok(Some(MotorCommands {
        model: "kinematic",
        commands: d
            .iter()
            .enumerate()
            .map(|(k, z)| act.offset(k) + z / act.gain(k))
            .collect(),
        channels: act.channels.clone(),
        status: "exact",
        position_error: 0.0,
    }))
}

pub(crate) fn run(
    robot: &Robot,
    method: IkMethod,
    space: IkSpace,
    trajectory: bool,
    request: &str,
) -> Result<String> {
    let de = &mut serde_json::Deserializer::from_str(request);
    let req: Request = serde_path_to_error::deserialize(de).map_err(|e| {
        anyhow::anyhow!(
            "stdin is not an ik request {{\"targets\":[POSE,..],\"initial\":CONFIG?,\"position_only\":bool?}} at `{}`: {}",
            e.path(),
            e.inner()
        )
    })?;
    if req.targets.is_empty() {
        bail!("`targets` is empty");
    }
    let targets = req
        .targets
        .iter()
        .enumerate()
        .map(|(i, t)| {
            let rotation = match (t.rotation, req.position_only) {
                (Some(r), _) => r,
                (None, true) => [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
                (None, false) => bail!("targets[{i}]: missing `rotation` (or set position_only)"),
            };
            let pose: Pose = PoseJson {
                translation: t.translation,
                rotation,
            }
            .to_pose()
            .map_err(|e| anyhow::anyhow!("targets[{i}]: {e}"))?;
            Ok(IkTarget {
                pose,
                position_only: req.position_only,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let initial: Vec<ExpCoords> = match &req.initial {
        Some(q) => {
            robot.check_limits(q).context("initial")?;
            q.iter().map(ArcParams::to_exp).collect()
        }
        None => robot.mid_straight(),
    };
    let space = match space {
        IkSpace::Tendon => Space::Tendon,
        IkSpace::Arc => Space::Arc,
    };
    let constrained = |cost| {
        Method::Constrained(SqpSettings {
            cost,
            reach: ReachSettings {
                space,
                ..ReachSettings::default()
            },
            ..SqpSettings::default()
        })
    };
    let method = match method {
        IkMethod::Dls => Method::Dls(DlsSettings {
            space,
            ..DlsSettings::default()
        }),
        IkMethod::PoseError => constrained(Cost::PoseError),
        IkMethod::MinCurvature => constrained(Cost::MinCurvature),
        IkMethod::MinStep => constrained(Cost::MinStep),
    };
    let mut current = initial.clone();
    let mut out = Vec::with_capacity(targets.len());
    for t in &targets {
        let start = if trajectory {
            current.clone()
        } else {
            initial.clone()
        };
        let t0 = Instant::now();
        let sol = method.solve(robot, t, &start, Some(&start))?;
        let us = t0.elapsed().as_secs_f64() * 1e6;
        current = sol.config.iter().map(ArcParams::to_exp).collect();
        let actuator_displacements = if robot.has_base_routing() {
            Some(robot.actuator_displacements(&sol.config)?)
        } else {
            None
        };
        let motor_commands = motor_commands(robot, &sol.config, &t.pose)?;
        out.push(Out {
            status: sol.status.as_str(),
            config: sol.config,
            tendon_lengths: sol.tendon_lengths,
            position_error: sol.position_error,
            orientation_error: sol.orientation_error,
            iterations: sol.iterations,
            restarts: sol.restarts,
            solve_time_us: us,
            actuator_displacements,
            motor_commands,
        });
    }
    Ok(serde_json::to_string(&out)?)
}
