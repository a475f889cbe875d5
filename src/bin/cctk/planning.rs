//! `cctk grow` and `cctk gait`.

use anyhow::{Context, Result};
use cc_kinematics::{Real, Robot};
use cc_planning::collision::{Obstacle, Scene};
use cc_planning::scenes::plan_in_scene;
use cc_planning::{
    DesiredPath, GaitKind, GaitParams, GrowSettings, PathSegment, Planner, gait_schedule,
};
use serde::{Deserialize, Serialize};

/// Planner on the command line.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub(crate) enum GrowMethod {
    /// Full optimisation of every module (eq. 3.9).
    Full,
    /// Interpolation heuristic (eq. 3.10).
    Heuristic,
    /// Optimise only the modules in transition.
    Selective,
}

/// Gait on the command line.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub(crate) enum Gait {
    /// Lateral undulation (eq. 5.1).
    Serpentine,
    /// Sidewinding (eq. 5.2).
    Sidewinding,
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

#[derive(Serialize)]
struct StepOut<'a> {
    base_offset: Real,
    config: &'a [cc_kinematics::ArcParams],
    tendon_lengths: &'a [[Real; 3]],
    path_error: Real,
    path_error_rms: Real,
    tip_error: Real,
    #[serde(skip_serializing_if = "Option::is_none")]
    clearance: Option<Real>,
    #[serde(skip_serializing_if = "Option::is_none")]
    nearest_obstacle: Option<usize>,
}

#[derive(Serialize)]
struct GrowOut<'a> {
    steps: Vec<StepOut<'a>>,
    max_path_error: Real,
    max_tip_error: Real,
    solve_time_us_per_step: Real,
    #[serde(skip_serializing_if = "Option::is_none")]
    min_clearance: Option<Real>,
}

pub(crate) fn grow(robot: &Robot, method: GrowMethod, request: &str) -> Result<String> {
    let de = &mut serde_json::Deserializer::from_str(request);
    let req: GrowRequest = serde_path_to_error::deserialize(de).map_err(|e| {
        anyhow::anyhow!(
            "stdin is not a grow request {{\"segments\":[{{\"length\",\"curvature\",\"direction\"}},..],\"steps\":N,\"obstacles\":[..]}} at `{}`: {}",
            e.path(),
            e.inner()
        )
    })?;
    let path = DesiredPath::new(req.segments, robot)?;
    let planner = match method {
        GrowMethod::Full => Planner::Full,
        GrowMethod::Heuristic => Planner::Heuristic,
        GrowMethod::Selective => Planner::Selective,
    };
    let settings = GrowSettings {
        planner,
        steps: req.steps,
        insertion: req.insertion,
        insertion_steps: req.insertion_steps,
        ..GrowSettings::default()
    };
    let scene = Scene::new(req.obstacles).context("obstacles")?;
    let run = plan_in_scene(robot, &path, &settings, &scene)?;
    let has_obstacles = !scene.obstacles().is_empty();
    let out = GrowOut {
        steps: run
            .plan
            .steps
            .iter()
            .enumerate()
            .map(|(k, s)| StepOut {
                base_offset: s.base_offset,
                config: &s.config,
                tendon_lengths: &s.tendon_lengths,
                path_error: s.path_error,
                path_error_rms: s.path_error_rms,
                tip_error: s.tip_error,
                clearance: run.clearance.get(k).map(|c| c.distance),
                nearest_obstacle: run.clearance.get(k).map(|c| c.obstacle),
            })
            .collect(),
        max_path_error: run.plan.max_path_error,
        max_tip_error: run.plan.max_tip_error,
        solve_time_us_per_step: run.plan.solve_time_us_per_step,
        min_clearance: has_obstacles.then_some(run.min_clearance),
    };
    Ok(serde_json::to_string(&out)?)
}

pub(crate) fn gait(
    robot: &Robot,
    kind: Gait,
    modules: usize,
    duration: Real,
    rate: Real,
) -> Result<String> {
    let params = GaitParams::of(match kind {
        Gait::Serpentine => GaitKind::Serpentine,
        Gait::Sidewinding => GaitKind::Sidewinding,
    });
    let schedule = gait_schedule(robot, &params, modules, duration, rate)?;
    Ok(serde_json::to_string(&schedule)?)
}
