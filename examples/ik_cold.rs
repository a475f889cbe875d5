//! Cold-solve study: random reachable full-pose targets for the default arm (targets are the
//! forward kinematics of random in-limit configurations), solved cold from the straight,
//! mid-length configuration. Prints `cc_toolkit::reproduce::ik::cold_start`'s table (success
//! rates at 1e-6 m / 1e-5 rad, how the misses end, median, mean, p99 and maximum solve time
//! and their ratios to the median, for each method and space), then checks the goals on this
//! machine and exits with an error if one fails: 100 % success, and for every method the mean
//! within 1.5×, the p99 within 4× and the maximum within 10× of the median
//! (`COLD_TAIL_GOALS`). Last it adds the `k` crate's Jacobian IK on our 33-joint URDF, which
//! takes about 40 s for 1000 targets and so stays out of `RESULTS.md` (skip it with `--no-k`).
//!
//! Run with `cargo run --release --example ik_cold [-- COUNT SEED REPEATS] [--no-k]` (default
//! 1000 targets, seed 1, 3 solves per target timed by the fastest: the configuration of
//! `RESULTS.md`). Pin it to one core (`taskset -c 1`) on a shared machine.

use cc_toolkit::reproduce::Options;
use cc_toolkit::reproduce::ik::{
    COLD_TAIL_GOALS, ColdStartSettings, cold_start_section, run_cold_start,
};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::time::{Duration, Instant};

#[path = "../benches/cc/kcompare.rs"]
mod kcompare;
use k::InverseKinematicsSolver;

fn main() -> anyhow::Result<()> {
    let all: Vec<String> = std::env::args().collect();
    let skip_k = all.iter().any(|a| a == "--no-k");
    let args: Vec<String> = all.into_iter().filter(|a| a != "--no-k").collect();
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
        repeats: args
            .get(3)
            .map(|s| s.parse())
            .transpose()?
            .unwrap_or(defaults.repeats),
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

    // The goals, on this machine.
    let (g_mean, g_p99, g_max) = COLD_TAIL_GOALS;
    let mut failed = Vec::new();
    for run in &study.runs {
        let (mean, p99, max) = run.tail_ratios();
        let name = format!("{} {:?}", run.method, run.space);
        if run.successes != study.targets.len() {
            failed.push(format!("{name}: {} misses", run.misses.len()));
        }
        for (what, ratio, goal) in [
            ("mean", mean, g_mean),
            ("p99", p99, g_p99),
            ("max", max, g_max),
        ] {
            if ratio > goal {
                failed.push(format!(
                    "{name}: {what} {ratio:.2}× the median (goal {goal}×)"
                ));
            }
        }
    }
    if failed.is_empty() {
        println!(
            "Goals hold: 100 % success; mean ≤ {g_mean}×, p99 ≤ {g_p99}×, max ≤ {g_max}× the \
             median for every method and space."
        );
    } else {
        println!("Goals missed:\n  {}", failed.join("\n  "));
    }
    if skip_k {
        return finish(&failed);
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
    finish(&failed)
}

fn finish(failed: &[String]) -> anyhow::Result<()> {
    if failed.is_empty() {
        Ok(())
    } else {
        anyhow::bail!("{} cold-solve goals missed", failed.len())
    }
}
