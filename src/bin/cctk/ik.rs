//! `cctk ik`: inverse kinematics of JSON targets.

use crate::Globals;
use crate::common::DEFAULT_ROBOT;
use crate::io;
use anyhow::{Context, Result, bail};
use cc_ik::{Cost, DlsSettings, IkSolution, IkTarget, Method, ReachSettings, Space, SqpSettings};
use cc_kinematics::pose_serde::PoseJson;
use cc_kinematics::{ArcParams, ExpCoords, Pose, Real};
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
}

const REQUEST: &str =
    "an ik request {\"targets\":[POSE,..],\"initial\":CONFIG?,\"position_only\":bool?}";

/// Reads the request, checks every target, and solves them in turn.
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
    let mut current = initial.clone();
    let mut out = Vec::with_capacity(targets.len());
    for (i, t) in targets.iter().enumerate() {
        let start = if a.trajectory {
            current.clone()
        } else {
            initial.clone()
        };
        let t0 = Instant::now();
        let sol = method
            .solve(&robot, t, &start, Some(&start))
            .with_context(|| format!("targets[{i}]"))?;
        let us = t0.elapsed().as_secs_f64() * 1e6;
        current = sol.config.iter().map(ArcParams::to_exp).collect();
        io::check_finite(&sol, &format!("the solution of targets[{i}]"))?;
        out.push(IkOut {
            solution: sol,
            solve_time_us: us,
        });
    }
    Ok(out)
}
