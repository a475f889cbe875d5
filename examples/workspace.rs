//! The workspace of the default 3-module arm: 10⁶ configurations sampled uniformly in the arc
//! parameters on every core, the tip point cloud's bounds, the occupied volume at 1 cm voxels,
//! dexterity (the fraction of approach directions seen per voxel), and a picture of the x–z and
//! x–y cross-sections shaded by dexterity.
//!
//! Run with `cargo run --release --example workspace [-- SAMPLES VOXEL_M OUT.svg]` (defaults
//! 1000000, 0.01, `target/workspace.svg`).

use cc_toolkit::kinematics::Robot;
use cc_toolkit::kinematics::workspace::{Workspace, WorkspaceSettings};
use cc_toolkit::plot::workspace::{cross_sections_svg, standard_panels};
use std::path::PathBuf;
use std::time::Instant;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let settings = WorkspaceSettings {
        samples: args
            .get(1)
            .map(|s| s.parse())
            .transpose()?
            .unwrap_or(1_000_000),
        voxel: args.get(2).map(|s| s.parse()).transpose()?.unwrap_or(0.01),
        ..WorkspaceSettings::default()
    };
    let out = args
        .get(3)
        .map_or_else(|| PathBuf::from("target/workspace.svg"), PathBuf::from);
    let robot = Robot::origami_arm();
    let t0 = Instant::now();
    let ws = Workspace::sample(&robot, &settings)?;
    let elapsed = t0.elapsed();
    let best = ws.voxels.iter().map(|v| v.dexterity).fold(0.0, f64::max);
    let mean = ws.voxels.iter().map(|v| v.dexterity).sum::<f64>() / ws.voxels.len() as f64;
    println!(
        "{} samples in {:.3} s on {} threads; bounds {:?} .. {:?} m; {} voxels of {} m, \
         {:.5} m³ (box {:.5} m³); dexterity mean {:.3}, max {:.3}",
        ws.points.len(),
        elapsed.as_secs_f64(),
        rayon::current_num_threads(),
        ws.bounds.min,
        ws.bounds.max,
        ws.voxels.len(),
        settings.voxel,
        ws.volume(),
        ws.bounds.volume(),
        mean,
        best
    );
    cross_sections_svg(&out, (1000, 500), &standard_panels(&ws, settings.voxel)?)?;
    println!("wrote {}", out.display());
    Ok(())
}
