//! Grow-to-shape on the dissertation's "inverted S" (section 3.5, Figs. 3.11–3.12): the error
//! of each planner, the heuristic's error as the minimum module length shrinks, the effect of
//! longer segments, and time per step; a picture of growth snapshots like Fig. 3.11
//! (`target/grow_to_shape/snapshots.svg`).
//!
//! The study arm is the default arm without connector offsets (the dissertation's simulation
//! has none), with `curvature_max = 8 1/m` so that very short modules stay valid and, for the
//! segment-length sweep, `length_max = 0.40 m`.
//!
//! Run with `cargo run --release --example grow_to_shape`.

use anyhow::ensure;
use cc_planning::{DesiredPath, GrowSettings, PathSegment, Planner, plan_growth};
use cc_toolkit::prelude::*;
use std::f64::consts::PI;
use std::path::PathBuf;

/// The study arm (see the module docs).
fn study_arm(length_min: f64, length_max: f64) -> anyhow::Result<Robot> {
    let mut d = Robot::origami_arm().description().clone();
    for s in &mut d.sections {
        s.connector = cc_toolkit::kinematics::Pose::identity();
        s.length_min = length_min;
        s.length_max = length_max;
        s.curvature_max = Some(8.0);
    }
    Ok(Robot::new(d)?)
}

/// `S = segment`, `K = 4.9087 1/m`, `Φ = (0, π, π)`.
fn inverted_s(segment: f64) -> Vec<PathSegment> {
    [0.0, PI, PI]
        .iter()
        .map(|&d| PathSegment {
            length: segment,
            curvature: 4.9087,
            direction: d,
        })
        .collect()
}

fn run(robot: &Robot, segment: f64, planner: Planner) -> anyhow::Result<cc_planning::GrowPlan> {
    let path = DesiredPath::new(inverted_s(segment), robot)?;
    Ok(plan_growth(
        robot,
        &path,
        &GrowSettings {
            planner,
            ..GrowSettings::default()
        },
    )?)
}

fn main() -> anyhow::Result<()> {
    let out_dir =
        PathBuf::from(std::env::var("CARGO_TARGET_DIR").unwrap_or_else(|_| "target".into()))
            .join("grow_to_shape");
    std::fs::create_dir_all(&out_dir)?;
    let robot = study_arm(0.08, 0.18)?;

    println!(
        "inverted S (S = 0.16 m, K = 4.9087 1/m, Φ = 0, π, π), 3 modules from 0.08 m, 100 steps"
    );
    println!("| planner | max path error [mm] | max tip error [mm] | µs per step |");
    println!("| --- | --- | --- | --- |");
    let mut full_tip = 0.0;
    for planner in [Planner::Full, Planner::Heuristic, Planner::Selective] {
        let plan = run(&robot, 0.16, planner)?;
        if planner == Planner::Full {
            full_tip = plan.max_tip_error;
        }
        println!(
            "| {planner:?} | {:.4} | {:.2e} | {:.1} |",
            plan.max_path_error * 1e3,
            plan.max_tip_error * 1e3,
            plan.solve_time_us_per_step
        );
    }
    println!(
        "(dissertation, simulation: full optimisation 0.0041 mm tip error; selective ~50 % below heuristic; selective ~12× faster than full)"
    );
    ensure!(full_tip < 1e-5, "full-optimisation tip error {full_tip} m");

    println!("\nheuristic vs minimum module length (Fig. 3.12a)");
    println!("| length_min [m] | heuristic max tip error [mm] | full max tip error [mm] |");
    println!("| --- | --- | --- |");
    for lmin in [0.08, 0.06, 0.04, 0.02, 0.01, 0.005] {
        let r = study_arm(lmin, 0.18)?;
        let h = run(&r, 0.16, Planner::Heuristic)?;
        let f = run(&r, 0.16, Planner::Full)?;
        println!(
            "| {lmin} | {:.4} | {:.2e} |",
            h.max_tip_error * 1e3,
            f.max_tip_error * 1e3
        );
    }

    println!("\nlonger segments, length_min = 0.08 m (Fig. 3.12b)");
    println!("| S [m] | heuristic [mm] | selective [mm] | full [mm] |");
    println!("| --- | --- | --- | --- |");
    let long = study_arm(0.08, 0.40)?;
    for s in [0.16, 0.20, 0.25, 0.30, 0.33] {
        let e: Vec<f64> = [Planner::Heuristic, Planner::Selective, Planner::Full]
            .iter()
            .map(|&p| run(&long, s, p).map(|plan| plan.max_tip_error * 1e3))
            .collect::<anyhow::Result<_>>()?;
        println!("| {s} | {:.4} | {:.4} | {:.2e} |", e[0], e[1], e[2]);
    }

    // Snapshots of the full-optimisation growth.
    let plan = run(&robot, 0.16, Planner::Full)?;
    let snaps: Vec<Vec<ArcParams>> = plan
        .steps
        .iter()
        .step_by(20)
        .map(|s| s.config.clone())
        .collect();
    let svg = out_dir.join("snapshots.svg");
    cc_toolkit::plot::backbone_views(&robot, &snaps, &svg, (1200, 420))?;
    println!("\nsnapshots: {}", svg.display());
    Ok(())
}
