//! `cctk ik`: inverse kinematics of JSON targets.

use crate::Globals;
use crate::common::DEFAULT_ROBOT;
use crate::io;
use anyhow::{Context, Result, bail};
use cc_ik::{Cost, DlsSettings, IkSolution, IkTarget, Method, ReachSettings, Space, SqpSettings};
use cc_kinematics::pose_serde::PoseJson;
use cc_kinematics::{ArcParams, ExpCoords, Pose, Real, Robot};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Solver choice: damped least squares or the constrained solver with one of its costs
/// (the library's [`Method`] carries settings, so the command line names it here).
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub(crate) enum IkMethod {
    /// Damped least squares.
    Dls,
    /// Cost 1: minimum weighted pose error within the limits.
    PoseError,
    /// Cost 2: minimum curvature subject to the pose.
    MinCurvature,
    /// Cost 3: minimum step from the previous solution subject to the pose.
    MinStep,
}

/// Options of `cctk ik`.
#[derive(Debug, clap::Args)]
pub(crate) struct IkArgs {
    /// Solver.
    #[arg(long, value_enum, default_value = "dls")]
    method: IkMethod,
    /// Iteration space.
    #[arg(long, value_enum, default_value = "tendon")]
    space: Space,
    /// Solve the targets as a trajectory, each warm-started from the previous solution
    /// (otherwise each from `initial`, by default every section straight at mid length).
    #[arg(long)]
    trajectory: bool,
    /// Threads for independent targets (not with --trajectory), at most 1024; 0: one per
    /// core. The results are the same for every thread count.
    #[arg(long, default_value_t = 0)]
    threads: usize,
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

/// One target's solution and its solve time.
#[derive(Serialize)]
pub(crate) struct IkOut {
    #[serde(flatten)]
    solution: IkSolution,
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

/// Most `--threads` (more only costs memory: the solves are CPU-bound).
const MAX_THREADS: usize = 1024;

const REQUEST: &str =
    "an ik request {\"targets\":[POSE,..],\"initial\":CONFIG?,\"position_only\":bool?}";

/// Reads the request, checks every target, and solves them: in turn along a trajectory,
/// otherwise in parallel.
pub(crate) fn run(g: &Globals, a: &IkArgs) -> Result<Vec<IkOut>> {
    let robot = g.robot(DEFAULT_ROBOT)?;
    let req: Request = io::stdin_json(REQUEST)?;
    if req.targets.is_empty() {
        bail!("stdin: `targets` is empty: give at least one target");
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
            let target = IkTarget {
                pose,
                position_only: req.position_only,
            };
            target.validate().with_context(|| format!("targets[{i}]"))?;
            Ok(target)
        })
        .collect::<Result<Vec<_>>>()?;
    let initial: Vec<ExpCoords> = match &req.initial {
        Some(q) => {
            robot.check_limits(q).context("initial")?;
            q.iter().map(ArcParams::to_exp).collect()
        }
        None => robot.mid_straight(),
    };
    let space = a.space;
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
    let method = match a.method {
        IkMethod::Dls => Method::Dls(DlsSettings {
            space,
            ..DlsSettings::default()
        }),
        IkMethod::PoseError => constrained(Cost::PoseError),
        IkMethod::MinCurvature => constrained(Cost::MinCurvature),
        IkMethod::MinStep => constrained(Cost::MinStep),
    };
    let timed = |t: &IkTarget, start: &[ExpCoords]| {
        let t0 = Instant::now();
        let sol = method.solve(&robot, t, start, Some(start));
        (sol, t0.elapsed().as_secs_f64() * 1e6)
    };
    let solved: Vec<(Result<IkSolution, cc_ik::IkError>, Real)> = if a.trajectory {
        // Each target warm from the previous solution: sequential.
        let mut current = initial.clone();
        let mut solved = Vec::with_capacity(targets.len());
        for t in &targets {
            let (sol, us) = timed(t, &current);
            if let Ok(s) = &sol {
                current = s.config.iter().map(ArcParams::to_exp).collect();
            }
            let failed = sol.is_err();
            solved.push((sol, us));
            if failed {
                break;
            }
        }
        solved
    } else {
        // Independent targets: in parallel, results in input order (each solve is a function
        // of its target alone, so the output does not depend on `threads`).
        if a.threads > MAX_THREADS {
            bail!("--threads {}: at most {MAX_THREADS}", a.threads);
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(a.threads)
            .build()
            .context("--threads: cannot start the thread pool")?;
        pool.install(|| {
            use rayon::prelude::*;
            // Every method here seeds from the robot's table: build it once, up front.
            cc_ik::SeedTable::shared(&robot);
            targets.par_iter().map(|t| timed(t, &initial)).collect()
        })
    };
    let mut out = Vec::with_capacity(solved.len());
    for (i, (sol, us)) in solved.into_iter().enumerate() {
        let sol = sol.with_context(|| format!("targets[{i}]"))?;
        io::check_finite(&sol, &format!("the solution of targets[{i}]"))?;
        let actuator_displacements = if robot.has_base_routing() {
            Some(robot.actuator_displacements(&sol.config)?)
        } else {
            None
        };
        let motor_commands = motor_commands(&robot, &sol.config, &targets[i].pose)?;
        out.push(IkOut {
            solution: sol,
            solve_time_us: us,
            actuator_displacements,
            motor_commands,
        });
    }
    Ok(out)
}
