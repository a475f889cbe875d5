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
}

pub(crate) fn run(
    robot: &Robot,
    method: IkMethod,
    space: IkSpace,
    trajectory: bool,
    threads: usize,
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
    let out = |sol: cc_ik::IkSolution, us: Real| Out {
        status: sol.status.as_str(),
        config: sol.config,
        tendon_lengths: sol.tendon_lengths,
        position_error: sol.position_error,
        orientation_error: sol.orientation_error,
        iterations: sol.iterations,
        restarts: sol.restarts,
        solve_time_us: us,
    };
    let timed = |t: &IkTarget, start: &[ExpCoords]| {
        let t0 = Instant::now();
        let sol = method.solve(robot, t, start, Some(start));
        (sol, t0.elapsed().as_secs_f64() * 1e6)
    };
    let mut results = Vec::with_capacity(targets.len());
    if trajectory {
        // Each target warm from the previous solution: sequential.
        let mut current = initial.clone();
        for t in &targets {
            let (sol, us) = timed(t, &current);
            let sol = sol?;
            current = sol.config.iter().map(ArcParams::to_exp).collect();
            results.push(out(sol, us));
        }
    } else {
        // Independent targets: in parallel, results in input order (each solve is a function
        // of its target alone, so the output does not depend on `threads`).
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .context("--threads: cannot start the thread pool")?;
        let solved: Vec<_> = pool.install(|| {
            use rayon::prelude::*;
            // Every method here seeds from the robot's table: build it once, up front.
            cc_ik::SeedTable::shared(robot);
            targets.par_iter().map(|t| timed(t, &initial)).collect()
        });
        for (i, (sol, us)) in solved.into_iter().enumerate() {
            results.push(out(sol.with_context(|| format!("targets[{i}]"))?, us));
        }
    }
    let out = results;
    Ok(serde_json::to_string(&out)?)
}
