//! Grow-to-shape through the scenes of section 3.6 (Fig. 3.13): a wall with one hole, two
//! walls with offset holes, and a small maze, each with a base insertion stage. Prints the
//! minimum clearance and errors per scene and planner; writes snapshots of each run
//! (`target/walls/*.svg`). A deliberately misplaced wall shows the refusal.
//!
//! Run with `cargo run --release --example walls`.

use anyhow::ensure;
use cc_planning::collision::Scene;
use cc_planning::scenes::{ScenePreset, plan_in_scene};
use cc_planning::{DesiredPath, GrowSettings, PlanError, Planner};
use cc_toolkit::prelude::*;
use std::path::PathBuf;

fn main() -> anyhow::Result<()> {
    let robot = Robot::origami_arm();
    let out_dir =
        PathBuf::from(std::env::var("CARGO_TARGET_DIR").unwrap_or_else(|_| "target".into()))
            .join("walls");
    std::fs::create_dir_all(&out_dir)?;
    println!("default arm (10 mm connectors), insertion 0.12 m in 20 steps, growth in 100 steps");
    println!("| scene | planner | min clearance [mm] | max path error [mm] | max tip error [mm] |");
    println!("| --- | --- | --- | --- | --- |");
    for preset in ScenePreset::all(&robot)? {
        let path = DesiredPath::new(preset.segments.clone(), &robot)?;
        let scene = Scene::new(preset.obstacles.clone())?;
        for planner in [Planner::Full, Planner::Heuristic] {
            let settings = GrowSettings {
                planner,
                insertion: preset.insertion,
                insertion_steps: 20,
                ..GrowSettings::default()
            };
            let run = plan_in_scene(&robot, &path, &settings, &scene)?;
            println!(
                "| {} | {planner:?} | {:.1} | {:.2} | {:.2} |",
                preset.name,
                run.min_clearance * 1e3,
                run.plan.max_path_error * 1e3,
                run.plan.max_tip_error * 1e3
            );
            ensure!(run.min_clearance > 0.0);
            if planner == Planner::Full {
                let snaps: Vec<Vec<ArcParams>> = run
                    .plan
                    .steps
                    .iter()
                    .step_by(20)
                    .map(|s| s.config.clone())
                    .collect();
                cc_toolkit::plot::backbone_views(
                    &robot,
                    &snaps,
                    &out_dir.join(format!("{}.svg", preset.name)),
                    (1200, 420),
                )?;
            }
        }
    }
    // A wall moved 6 cm sideways: the plan is refused with the step and obstacle named.
    let mut preset = ScenePreset::wall_with_hole(&robot)?;
    preset.obstacles[0].pose.translation.vector.x += 0.06;
    let path = DesiredPath::new(preset.segments.clone(), &robot)?;
    let settings = GrowSettings {
        insertion: preset.insertion,
        insertion_steps: 20,
        ..GrowSettings::default()
    };
    match plan_in_scene(&robot, &path, &settings, &Scene::new(preset.obstacles)?) {
        Err(e @ PlanError::Collision { .. }) => println!("\nmisplaced wall: refused: {e}"),
        other => anyhow::bail!("expected a refused plan, got {other:?}"),
    }
    println!("snapshots in {}", out_dir.display());
    Ok(())
}
