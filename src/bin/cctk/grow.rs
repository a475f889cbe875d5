//! `cctk grow`: grow-to-shape plan for a path read from stdin.

use crate::Globals;
use crate::common::DEFAULT_ROBOT;
use crate::io;
use anyhow::{Context, Result, bail};
use cc_kinematics::param::Shown;
use cc_kinematics::{ArcParams, Real};
use cc_planning::collision::{Obstacle, Scene};
use cc_planning::scenes::plan_in_scene;
use cc_planning::{DesiredPath, GrowSettings, PathSegment, Planner};
use clap::ValueEnum;
use serde::{Deserialize, Serialize};

/// Most work of an optimising plan (`full`, `selective`), in steps × sections^1.5: 5·10⁴,
/// about a minute (the 3-section arm: 9600 steps; 112 sections: 42 steps).
const MAX_WORK_OPTIMISING: Real = 5e4;
/// Most work of a `heuristic` plan, steps × sections^1.5: 5·10⁶, about a minute and a half
/// (112 sections: 4200 steps).
const MAX_WORK_HEURISTIC: Real = 5e6;

/// Options of `cctk grow`.
#[derive(Debug, clap::Args)]
pub(crate) struct GrowArgs {
    /// Planner. The request's `steps` and `insertion_steps` are at most 10000 each
    /// (cc_planning::MAX_GROW_STEPS), and (steps + insertion_steps) × sections^1.5 is at most
    /// 5e4 for full and selective, 5e6 for heuristic (about a minute of planning).
    #[arg(long, value_enum, default_value = "full")]
    method: Planner,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GrowRequest {
    segments: Vec<PathSegment>,
    #[serde(default = "default_steps")]
    steps: usize,
    #[serde(default)]
    obstacles: Vec<Obstacle>,
    #[serde(default)]
    insertion: Real,
    #[serde(default)]
    insertion_steps: usize,
}

fn default_steps() -> usize {
    100
}

/// One step of the plan.
#[derive(Serialize)]
pub(crate) struct StepOut {
    base_offset: Real,
    config: Vec<ArcParams>,
    tendon_lengths: Vec<[Real; 3]>,
    path_error: Real,
    path_error_rms: Real,
    tip_error: Real,
    #[serde(skip_serializing_if = "Option::is_none")]
    clearance: Option<Real>,
    #[serde(skip_serializing_if = "Option::is_none")]
    nearest_obstacle: Option<usize>,
}

/// The plan.
#[derive(Serialize)]
pub(crate) struct GrowOut {
    steps: Vec<StepOut>,
    max_path_error: Real,
    max_tip_error: Real,
    solve_time_us_per_step: Real,
    #[serde(skip_serializing_if = "Option::is_none")]
    min_clearance: Option<Real>,
}

const REQUEST: &str = "a grow request {\"segments\":[{\"length\",\"curvature\",\"direction\"},..],\"steps\":N,\"obstacles\":[..]}";

/// Reads the request and plans.
pub(crate) fn run(g: &Globals, a: &GrowArgs) -> Result<GrowOut> {
    let robot = g.robot(DEFAULT_ROBOT)?;
    let req: GrowRequest = io::stdin_json(REQUEST)?;
    let path = DesiredPath::new(req.segments, &robot)?;
    let settings = GrowSettings {
        planner: a.method,
        steps: req.steps,
        insertion: req.insertion,
        insertion_steps: req.insertion_steps,
        ..GrowSettings::default()
    };
    settings.validate()?;
    // The planners' cost per step grows as about sections^1.5 (measured: full 5 ms a step at
    // 3 sections, 1.2 s at 112; heuristic 20 ms at 112).
    let n = robot.sections().len();
    let total = req.steps + req.insertion_steps;
    let work = total as Real * (n as Real).powf(1.5);
    let budget = match a.method {
        Planner::Heuristic => MAX_WORK_HEURISTIC,
        Planner::Full | Planner::Selective => MAX_WORK_OPTIMISING,
    };
    if work > budget {
        bail!(
            "stdin: `steps` + `insertion_steps` = {total} on a robot of {n} sections: \
             (steps) × (sections)^1.5 = {} is more than {} for --method {}; about {} steps \
             at most (a run of a minute or two)",
            Shown(work.round()),
            Shown(budget),
            a.method
                .to_possible_value()
                .map(|v| v.get_name().to_owned())
                .unwrap_or_default(),
            (budget / (n as Real).powf(1.5)).floor()
        );
    }
    let scene = Scene::new(req.obstacles).context("obstacles")?;
    let run = plan_in_scene(&robot, &path, &settings, &scene)?;
    let has_obstacles = !scene.obstacles().is_empty();
    let min_clearance = has_obstacles.then_some(run.min_clearance);
    let plan = run.plan;
    let clearance = run.clearance;
    Ok(GrowOut {
        max_path_error: plan.max_path_error,
        max_tip_error: plan.max_tip_error,
        solve_time_us_per_step: plan.solve_time_us_per_step,
        steps: plan
            .steps
            .into_iter()
            .enumerate()
            .map(|(k, s)| StepOut {
                base_offset: s.base_offset,
                config: s.config,
                tendon_lengths: s.tendon_lengths,
                path_error: s.path_error,
                path_error_rms: s.path_error_rms,
                tip_error: s.tip_error,
                clearance: clearance.get(k).map(|c| c.distance),
                nearest_obstacle: clearance.get(k).map(|c| c.obstacle),
            })
            .collect(),
        min_clearance,
    })
}
