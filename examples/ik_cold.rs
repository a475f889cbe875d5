//! Cold-solve study: 1000 random reachable full-pose targets for the default arm (targets are
//! the forward kinematics of random in-limit configurations), solved from the straight,
//! mid-length configuration. Prints success rates at 1e-6 m / 1e-5 rad, failure modes and
//! solve-time percentiles for each method and space.
//!
//! Run with `cargo run --release --example ik_cold [-- COUNT SEED]`.

use cc_ik::{Cost, DlsSettings, IkTarget, Method, Space, SqpSettings};
use cc_toolkit::prelude::*;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::time::Instant;

#[path = "../benches/cc/kcompare.rs"]
mod kcompare;
use k::InverseKinematicsSolver;

fn percentile(sorted: &[f64], p: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

/// The table cells shared by every row: success rate, median, p90 and max time (µs).
fn timing_cells(ok: usize, times: &mut [f64]) -> String {
    times.sort_by(f64::total_cmp);
    format!(
        "{:.1} % | {:.1} | {:.1} | {:.1}",
        100.0 * ok as f64 / times.len() as f64,
        percentile(times, 0.5),
        percentile(times, 0.9),
        times[times.len() - 1]
    )
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let count: usize = args.get(1).map(|s| s.parse()).transpose()?.unwrap_or(1000);
    let seed: u64 = args.get(2).map(|s| s.parse()).transpose()?.unwrap_or(1);
    let robot = Robot::origami_arm();
    let mut rng = StdRng::seed_from_u64(seed);
    let targets: Vec<IkTarget> = (0..count)
        .map(|_| {
            let unit: Vec<[f64; 3]> = (0..robot.section_count()).map(|_| rng.random()).collect();
            Ok(IkTarget::pose(
                robot.tip_pose(&robot.configuration_from_unit(&unit)?)?,
            ))
        })
        .collect::<anyhow::Result<_>>()?;
    let start = robot.mid_straight();
    println!("{count} random reachable full-pose targets, default arm, cold start from straight");
    println!(
        "| method | space | success (1e-6 m, 1e-5 rad) | median µs | p90 µs | max µs | mean iterations | restarts used |"
    );
    println!("| --- | --- | --- | --- | --- | --- | --- | --- |");
    let mut methods = Vec::new();
    for space in [Space::Tendon, Space::Arc] {
        let dls = DlsSettings {
            space,
            ..DlsSettings::default()
        };
        methods.push(("dls", space, Method::Dls(dls)));
        for (name, cost) in [
            ("pose-error", Cost::PoseError),
            ("min-curvature", Cost::MinCurvature),
            ("min-step", Cost::MinStep),
        ] {
            methods.push((
                name,
                space,
                Method::Constrained(SqpSettings {
                    cost,
                    reach: dls.into(),
                    ..SqpSettings::default()
                }),
            ));
        }
    }
    for (name, space, method) in methods {
        let mut times = Vec::with_capacity(count);
        let (mut ok, mut iters, mut restarts) = (0, 0, 0);
        let mut failures = Vec::new();
        for (i, t) in targets.iter().enumerate() {
            let t0 = Instant::now();
            let sol = method.solve(&robot, t, &start, None)?;
            times.push(t0.elapsed().as_secs_f64() * 1e6);
            iters += sol.iterations;
            restarts += sol.restarts;
            robot.check_limits(&sol.config)?;
            if sol.position_error < 1e-6 && sol.orientation_error < 1e-5 {
                ok += 1;
            } else {
                failures.push((i, sol.status, sol.position_error, sol.orientation_error));
            }
        }
        println!(
            "| {name} | {space:?} | {} | {:.1} | {} |",
            timing_cells(ok, &mut times),
            iters as f64 / count as f64,
            restarts
        );
        for f in failures.iter().take(5) {
            eprintln!(
                "  {name} {space:?} failure: target {} {:?} {:.2e} m {:.2e} rad",
                f.0, f.1, f.2, f.3
            );
        }
    }
    // The generic peer: k's Jacobian IK on the 33-joint rigid model, same accuracy, with up to
    // `K_RESTARTS` restarts from random postures after the straight one.
    const K_RESTARTS: usize = 20;
    let chain = kcompare::k_chain(&robot);
    let arm = k::SerialChain::from_end(chain.find("s2_connector").expect("tool joint"));
    let straight = kcompare::straight_posture(&arm);
    let solver = k::JacobianIkSolver::new(1e-6, 1e-5, 0.5, 200);
    let limits: Vec<(f64, f64)> = arm
        .iter_joints()
        .map(|j| j.limits.map_or((-1.0, 1.0), |l| (l.min, l.max)))
        .collect();
    let mut rng = StdRng::seed_from_u64(seed ^ 0xABCD);
    let (mut ok, mut times) = (0, Vec::new());
    for t in &targets {
        let t0 = Instant::now();
        let goal = kcompare::to_k(&t.pose);
        let mut solved = false;
        for attempt in 0..=K_RESTARTS {
            let init: Vec<f64> = if attempt == 0 {
                straight.clone()
            } else {
                limits
                    .iter()
                    .map(|(lo, hi)| lo + rng.random::<f64>() * (hi - lo))
                    .collect()
            };
            arm.set_joint_positions_clamped(&init);
            if solver.solve(&arm, &goal).is_ok() {
                solved = true;
                break;
            }
        }
        times.push(t0.elapsed().as_secs_f64() * 1e6);
        ok += usize::from(solved);
    }
    println!(
        "| k 0.32 JacobianIkSolver, 33-joint URDF, ≤ {K_RESTARTS} restarts | joints | {} | - | - |",
        timing_cells(ok, &mut times)
    );
    Ok(())
}
