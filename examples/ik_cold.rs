//! Cold-solve study: random reachable full-pose targets for the default arm (targets are the
//! forward kinematics of random in-limit configurations), solved from the straight,
//! mid-length configuration. Prints `cc_toolkit::reproduce::ik::cold_start`'s table (success
//! rates at 1e-6 m / 1e-5 rad, how the misses end, solve-time percentiles for each method and
//! space) and adds the `k` crate's Jacobian IK on our 33-joint URDF, which takes about 40 s
//! for 1000 targets and so stays out of `RESULTS.md`.
//!
//! Run with `cargo run --release --example ik_cold [-- COUNT SEED]` (default 1000 targets,
//! seed 1: the configuration of `RESULTS.md`).

use cc_toolkit::reproduce::Options;
use cc_toolkit::reproduce::ik::{ColdStartSettings, cold_start_section, run_cold_start};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::time::{Duration, Instant};

#[path = "../benches/cc/kcompare.rs"]
mod kcompare;
use k::InverseKinematicsSolver;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let defaults = ColdStartSettings::default();
    let settings = ColdStartSettings {
        targets: args
            .get(1)
            .map(|s| s.parse())
            .transpose()?
            .unwrap_or(defaults.targets),
        seed: args
            .get(2)
            .map(|s| s.parse())
            .transpose()?
            .unwrap_or(defaults.seed),
    };
    let study = run_cold_start(&settings).map_err(|e| anyhow::anyhow!(e))?;
    let section =
        cold_start_section(&study, &Options::default()).map_err(|e| anyhow::anyhow!(e))?;
    println!("## {}\n\n{}", section.title, section.body);
    for run in &study.runs {
        for m in run.misses.iter().take(5) {
            eprintln!(
                "  {} {:?} miss: target {} {} {:.2e} m {:.2e} rad",
                run.method,
                run.space,
                m.target,
                m.status.as_str(),
                m.position_error,
                m.orientation_error
            );
        }
    }

    // The generic peer: k's Jacobian IK on the 33-joint rigid model, same accuracy, with up to
    // `K_RESTARTS` restarts from random postures after the straight one.
    const K_RESTARTS: usize = 20;
    let robot = &study.robot;
    let chain = kcompare::k_chain(robot);
    let arm = k::SerialChain::from_end(chain.find("s2_connector").expect("tool joint"));
    let straight = kcompare::straight_posture(&arm);
    let solver = k::JacobianIkSolver::new(1e-6, 1e-5, 0.5, 200);
    let limits: Vec<(f64, f64)> = arm
        .iter_joints()
        .map(|j| j.limits.map_or((-1.0, 1.0), |l| (l.min, l.max)))
        .collect();
    let mut rng = StdRng::seed_from_u64(settings.seed ^ 0xABCD);
    let (mut ok, mut times) = (0, Vec::new());
    for t in &study.targets {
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
        times.push(t0.elapsed());
        ok += usize::from(solved);
    }
    times.sort();
    let q = |p: f64| times[((times.len() - 1) as f64 * p).round() as usize];
    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    println!(
        "k 0.32 JacobianIkSolver, 33-joint URDF, ≤ {K_RESTARTS} restarts: {:.1} % success, \
         median {:.1} ms, p90 {:.1} ms, max {:.1} ms",
        100.0 * ok as f64 / times.len() as f64,
        ms(q(0.5)),
        ms(q(0.9)),
        ms(q(1.0))
    );
    Ok(())
}
