//! The comparison of Figs. 3.5–3.6 on a pick-and-place trajectory for the default arm:
//! smoothness (jerkiness) and time per step of each inverse-kinematics method, as a table,
//! and a plot of every tendon length over time (`target/pick_and_place/tendons.svg`).
//!
//! The tip keeps its plate parallel to the ground (identity orientation) while it approaches
//! an object, picks it up, carries it and places it, as in Fig. 3.7.
//!
//! Run with `cargo run --release --example pick_and_place`.

use anyhow::ensure;
use cc_ik::{Cost, DlsSettings, IkTarget, Method, SqpSettings, solve_trajectory};
use cc_toolkit::kinematics::Pose;
use cc_toolkit::plot::{Panel, line_panels};
use cc_toolkit::prelude::*;
use std::path::PathBuf;

/// Waypoints (m) of the tip, orientation level throughout.
const WAYPOINTS: [[f64; 3]; 7] = [
    [0.00, 0.00, 0.42],
    [0.10, 0.00, 0.38],
    [0.10, 0.00, 0.33],
    [0.10, 0.00, 0.38],
    [-0.04, 0.10, 0.38],
    [-0.04, 0.10, 0.33],
    [-0.04, 0.10, 0.38],
];
const STEPS_PER_LEG: usize = 25;

fn targets() -> Vec<IkTarget> {
    let mut out = Vec::new();
    for w in WAYPOINTS.windows(2) {
        for k in 0..STEPS_PER_LEG {
            let t = k as f64 / STEPS_PER_LEG as f64;
            let p: Vec<f64> = (0..3).map(|i| w[0][i] + t * (w[1][i] - w[0][i])).collect();
            out.push(IkTarget::pose(Pose::translation(p[0], p[1], p[2])));
        }
    }
    let last = WAYPOINTS[WAYPOINTS.len() - 1];
    out.push(IkTarget::pose(Pose::translation(last[0], last[1], last[2])));
    out
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() -> anyhow::Result<()> {
    let robot = Robot::origami_arm();
    let targets = targets();
    let out_dir =
        PathBuf::from(std::env::var("CARGO_TARGET_DIR").unwrap_or_else(|_| "target".into()))
            .join("pick_and_place");
    std::fs::create_dir_all(&out_dir)?;
    // "Bad damping": a singular region and damping so large that every step is heavily
    // damped, the dissertation's unstable/slow gradient-descent case.
    let bad = DlsSettings {
        singular_region: 5.0,
        damping_max: 2.0,
        max_iterations: 400,
        ..DlsSettings::default()
    };
    let methods = [
        (
            "DLS, good damping (eq. 3.5 defaults)",
            Method::Dls(DlsSettings::default()),
            "0.042",
        ),
        ("DLS, bad damping", Method::Dls(bad), "0.565"),
        (
            "Cost 1: pose error",
            Method::Constrained(SqpSettings::with_cost(Cost::PoseError)),
            "-",
        ),
        (
            "Cost 2: min curvature",
            Method::Constrained(SqpSettings::with_cost(Cost::MinCurvature)),
            "0.052",
        ),
        (
            "Cost 3: min step",
            Method::Constrained(SqpSettings::with_cost(Cost::MinStep)),
            "~0.052",
        ),
    ];
    // Every method starts at the same solution of the first waypoint, so that jerkiness
    // measures the trajectory, not the move from the straight start to it.
    let first = cc_ik::solve_dls(
        &robot,
        &targets[0],
        &robot.mid_straight(),
        &DlsSettings::default(),
    )?;
    ensure!(first.converged(), "first waypoint unreachable");
    let start: Vec<ExpCoords> = first.config.iter().map(|a| a.to_exp()).collect();
    println!(
        "pick-and-place, default arm, {} steps, level tip; warm-started trajectory",
        targets.len()
    );
    println!(
        "| method | converged steps | jerkiness [m] | median µs/step | mean µs/step | max position error [m] | dissertation s/step (MATLAB) |"
    );
    println!("| --- | --- | --- | --- | --- | --- | --- |");
    let mut panels = Vec::new();
    for (name, method, diss) in &methods {
        // Repeat a few times and keep the fastest run per step: timing noise, not results.
        let mut best: Option<cc_ik::Trajectory> = None;
        for _ in 0..3 {
            let t = solve_trajectory(&robot, &targets, &start, method)?;
            best = Some(match best {
                None => t,
                Some(mut b) => {
                    for (x, y) in b.step_times_us.iter_mut().zip(&t.step_times_us) {
                        *x = x.min(*y);
                    }
                    b
                }
            });
        }
        let traj = best.expect("three runs");
        let converged = traj.steps.iter().filter(|s| s.converged()).count();
        let max_err = traj
            .steps
            .iter()
            .map(|s| s.position_error)
            .fold(0.0, f64::max);
        let mean = traj.step_times_us.iter().sum::<f64>() / traj.step_times_us.len() as f64;
        println!(
            "| {name} | {converged}/{} | {:.4} | {:.1} | {:.1} | {:.1e} | {diss} |",
            traj.steps.len(),
            traj.jerkiness,
            median(traj.step_times_us.clone()),
            mean,
            max_err
        );
        for s in &traj.steps {
            robot.check_limits(&s.config)?;
        }
        let mut series = Vec::new();
        for sec in 0..robot.section_count() {
            for tendon in 0..3 {
                let pts = traj
                    .steps
                    .iter()
                    .enumerate()
                    .map(|(k, s)| (k as f64, s.tendon_lengths[sec][tendon] * 1e3))
                    .collect();
                series.push((format!("module {} l{}", sec + 1, tendon + 1), pts));
            }
        }
        panels.push(Panel {
            title: name.to_string(),
            x_label: "step".into(),
            y_label: "tendon length [mm]".into(),
            series,
        });
        if !name.contains("bad") {
            ensure!(
                converged == traj.steps.len(),
                "{name}: not every step converged"
            );
        }
    }
    let svg = out_dir.join("tendons.svg");
    line_panels(&svg, (1500, 900), 3, &panels)?;
    println!("\ntendon lengths over time: {}", svg.display());
    Ok(())
}
