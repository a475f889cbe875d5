//! Task-space feedback (Figs. 3.8–3.9) on a simulated plant with model error: the tip follows
//! a straight line with its plate level, open loop (IK feed-forward only) and closed loop
//! (feed-forward plus `K J⁺ e` from the measured pose). Prints RMS position and orientation
//! errors and their ratio, and plots both runs (`target/feedback/errors.svg`).
//!
//! The plant's tendons sit +8 %, −5 % and +4 % off the model's radius in modules 1–3, every tendon
//! is 3 mm longer than commanded (an error in the minimum length `L₀`), and the "motion
//! capture" adds seeded Gaussian-like noise of 0.1 mm and 1 mrad.
//!
//! Run with `cargo run --release --example feedback`.

use anyhow::ensure;
use cc_ik::{DlsSettings, IkTarget, SimulatedPlant, TaskSpaceFeedback, solve_dls};
use cc_toolkit::kinematics::math::pose_distance;
use cc_toolkit::kinematics::nalgebra::{Rotation3, Translation3, Vector3};
use cc_toolkit::plot::{Panel, line_panels};
use cc_toolkit::prelude::*;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::path::PathBuf;

/// Seeded, roughly normal noise: the sum of twelve uniforms minus six (unit variance).
struct Noise(StdRng);
impl Noise {
    fn normal(&mut self) -> f64 {
        (0..12).map(|_| self.0.random::<f64>()).sum::<f64>() - 6.0
    }
    fn vector(&mut self, sigma: f64) -> Vector3<f64> {
        Vector3::new(self.normal(), self.normal(), self.normal()) * sigma
    }
}

const WAYPOINTS: usize = 60;
const TICKS_PER_WAYPOINT: usize = 8;

fn main() -> anyhow::Result<()> {
    let model = Robot::origami_arm();
    let mut truth = model.description().clone();
    // Fabrication variation: each module's tendons are off by a different amount.
    for (s, f) in truth.sections.iter_mut().zip([1.08, 0.95, 1.04]) {
        s.tendon_radius *= f;
    }
    let plant = SimulatedPlant {
        robot: Robot::new(truth)?,
        tendon_offset: 0.003,
    };
    let out_dir =
        PathBuf::from(std::env::var("CARGO_TARGET_DIR").unwrap_or_else(|_| "target".into()))
            .join("feedback");
    std::fs::create_dir_all(&out_dir)?;

    // Straight line, tip plate level (identity orientation).
    let targets: Vec<IkTarget> = (0..WAYPOINTS)
        .map(|k| {
            let t = k as f64 / (WAYPOINTS - 1) as f64;
            IkTarget::pose(Pose::from_parts(
                Translation3::new(-0.06 + 0.14 * t, 0.04, 0.38),
                Rotation3::identity(),
            ))
        })
        .collect();
    // Feed-forward: the model's IK along the line, warm-started.
    let mut q = model.mid_straight();
    let mut ff = Vec::new();
    for t in &targets {
        let sol = solve_dls(&model, t, &q, &DlsSettings::default())?;
        ensure!(sol.converged(), "feed-forward IK failed");
        q = sol.config.iter().map(|a| a.to_exp()).collect();
        ff.push((q.clone(), sol.tendon_lengths));
    }

    let mut results = Vec::new();
    for closed in [false, true] {
        let mut noise = Noise(StdRng::seed_from_u64(42));
        let mut fb = TaskSpaceFeedback::new(0.5);
        let (mut pos, mut rot) = (Vec::new(), Vec::new());
        let mut measured = plant.measure(&ff[0].1)?;
        for (k, (t, (qk, lk))) in targets.iter().zip(&ff).enumerate() {
            for tick in 0..TICKS_PER_WAYPOINT {
                let cmd = if closed {
                    fb.command(&model, qk, &measured, t)?
                } else {
                    lk.clone()
                };
                let actual = plant.measure(&cmd)?;
                let (ep, er) = pose_distance(&actual, &t.pose);
                pos.push(((k * TICKS_PER_WAYPOINT + tick) as f64, ep * 1e3));
                rot.push(((k * TICKS_PER_WAYPOINT + tick) as f64, er.to_degrees()));
                // What the motion capture reports.
                let n_p = noise.vector(1e-4);
                let n_r = noise.vector(1e-3);
                measured = Pose::from_parts(
                    (actual.translation.vector + n_p).into(),
                    Rotation3::new(n_r) * actual.rotation,
                );
            }
        }
        results.push((closed, pos, rot));
    }
    let rms = |v: &[(f64, f64)], skip: usize| {
        (v[skip..].iter().map(|p| p.1 * p.1).sum::<f64>() / (v.len() - skip) as f64).sqrt()
    };
    // Steady state: after the first waypoint's settling ticks.
    let skip = TICKS_PER_WAYPOINT;
    let (op, or) = (rms(&results[0].1, skip), rms(&results[0].2, skip));
    let (cp, cr) = (rms(&results[1].1, skip), rms(&results[1].2, skip));
    println!(
        "straight line, level tip, {WAYPOINTS} waypoints × {TICKS_PER_WAYPOINT} control ticks; plant: r +8/−5/+4 %, tendons +3 mm"
    );
    println!("| loop | RMS position error [mm] | RMS orientation error [deg] |");
    println!("| --- | --- | --- |");
    println!("| open (feed-forward only) | {op:.3} | {or:.3} |");
    println!("| closed (K = 0.5) | {cp:.3} | {cr:.3} |");
    println!("| reduction | {:.1}× | {:.1}× |", op / cp, or / cr);
    println!("(dissertation, real robot: about 5× in position and 2.5× in orientation)");
    ensure!(cp < op && cr < or, "feedback did not help");

    let panel = |title: &str, unit: &str, idx: usize| Panel {
        title: title.into(),
        x_label: "control tick".into(),
        y_label: unit.into(),
        series: results
            .iter()
            .map(|r| {
                (
                    if r.0 { "closed loop" } else { "open loop" }.to_string(),
                    if idx == 0 { r.1.clone() } else { r.2.clone() },
                )
            })
            .collect(),
    };
    let svg = out_dir.join("errors.svg");
    line_panels(
        &svg,
        (1200, 420),
        2,
        &[
            panel("tip position error", "error [mm]", 0),
            panel("tip orientation error", "error [deg]", 1),
        ],
    )?;
    println!("\n{}", svg.display());
    Ok(())
}
