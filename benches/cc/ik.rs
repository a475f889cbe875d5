//! cc-ik: the seed table, warm trajectory steps, cold solves and their tail, batch
//! throughput, and the `k` crate's Jacobian IK on our URDF.

use crate::fixtures::{line_targets, random_targets};
use crate::kcompare::{k_chain, straight_posture, to_k};
use cc_ik::{Cost, DlsSettings, IkTarget, Method, SqpSettings};
use cc_toolkit::prelude::*;
use cc_toolkit::reproduce::ik::{COLD_TAIL_GOALS, cold_start_methods};
use criterion::{Criterion, Throughput, criterion_group};
use k::InverseKinematicsSolver;
use std::hint::black_box;
use std::time::{Duration, Instant};

/// Solutions along the line, so that step `i` can be re-solved warm from solution `i − 1`.
fn warm_pairs(robot: &Robot, targets: &[IkTarget]) -> Vec<Vec<ExpCoords>> {
    let mut q = robot.mid_straight();
    targets
        .iter()
        .map(|t| {
            let s = cc_ik::solve_dls(robot, t, &q, &DlsSettings::default()).expect("valid input");
            assert!(s.converged());
            q = s.config.iter().map(|a| a.to_exp()).collect();
            q.clone()
        })
        .collect()
}

fn trajectory_steps(c: &mut Criterion) {
    let robot = Robot::origami_arm();
    let targets = line_targets(100);
    let sols = warm_pairs(&robot, &targets);
    let mut g = c.benchmark_group("ik/trajectory_step_warm");
    let methods = [
        ("dls", Method::Dls(DlsSettings::default())),
        (
            "min_step",
            Method::Constrained(SqpSettings::with_cost(Cost::MinStep)),
        ),
        (
            "pose_error",
            Method::Constrained(SqpSettings::with_cost(Cost::PoseError)),
        ),
    ];
    for (name, method) in methods {
        let mut i = 0;
        g.bench_function(name, |b| {
            b.iter(|| {
                i = i % (targets.len() - 1) + 1;
                let prev = &sols[i - 1];
                method.solve(&robot, black_box(&targets[i]), prev, Some(prev))
            })
        });
    }
    g.finish();
}

fn cold_solves(c: &mut Criterion) {
    let robot = Robot::origami_arm();
    let targets = random_targets(&robot, 200, 11);
    let start = robot.mid_straight();
    let mut g = c.benchmark_group("ik/cold_from_straight");
    g.sample_size(30);
    let methods = [
        ("dls", Method::Dls(DlsSettings::default())),
        (
            "pose_error",
            Method::Constrained(SqpSettings::with_cost(Cost::PoseError)),
        ),
        (
            "min_step",
            Method::Constrained(SqpSettings::with_cost(Cost::MinStep)),
        ),
        (
            "min_curvature",
            Method::Constrained(SqpSettings::with_cost(Cost::MinCurvature)),
        ),
    ];
    for (name, method) in methods {
        let mut i = 0;
        g.bench_function(name, |b| {
            b.iter(|| {
                i = (i + 1) % targets.len();
                method.solve(&robot, black_box(&targets[i]), &start, None)
            })
        });
    }
    g.finish();
}

fn k_comparison(c: &mut Criterion) {
    let robot = Robot::origami_arm();
    let targets = random_targets(&robot, 200, 11);
    let chain = k_chain(&robot);
    let end = chain.find("s2_connector").expect("tool joint");
    let arm = k::SerialChain::from_end(end);
    // A straight posture at mid length: every chord at s/K.
    let straight = straight_posture(&arm);
    let solver = k::JacobianIkSolver::new(1e-6, 1e-5, 0.5, 200);
    let start = robot.mid_straight();
    let mut g = c.benchmark_group("ik/vs_k_crate_cold");
    g.sample_size(30);
    let mut i = 0;
    g.bench_function("k_jacobian_ik_33_joints", |b| {
        b.iter(|| {
            i = (i + 1) % targets.len();
            arm.set_joint_positions_clamped(&straight);
            solver.solve(&arm, &to_k(&targets[i].pose)).is_ok()
        })
    });
    let mut i = 0;
    g.bench_function("cc_ik_dls", |b| {
        b.iter(|| {
            i = (i + 1) % targets.len();
            cc_ik::solve_dls(
                &robot,
                black_box(&targets[i]),
                &start,
                &DlsSettings::default(),
            )
        })
    });
    g.finish();
}

/// `ik/cold_tail/<method>_<space>`: one criterion iteration is a sweep over the 1000 cold
/// targets of `RESULTS.md` (each solved once, from straight), so criterion's time is 1000 ×
/// the mean solve. Every solve is timed as well, and each target keeps its fastest time over
/// the sweeps (the solvers are deterministic: the same work each time); after the group the
/// median, mean, p99 and maximum of those per-target times are printed with their ratios to
/// the median and the goals of `COLD_TAIL_GOALS`.
fn cold_tail(c: &mut Criterion) {
    let robot = Robot::origami_arm();
    let targets = random_targets(&robot, 1000, 1);
    let start = robot.mid_straight();
    cc_ik::SeedTable::shared(&robot);
    let mut g = c.benchmark_group("ik/cold_tail");
    g.sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    let mut lines = Vec::new();
    for (name, space, method) in cold_start_methods() {
        let space = format!("{space:?}").to_lowercase();
        let mut fastest = vec![Duration::MAX; targets.len()];
        g.bench_function(format!("{name}_{space}"), |b| {
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                for _ in 0..iters {
                    for (t, best) in targets.iter().zip(fastest.iter_mut()) {
                        let t0 = Instant::now();
                        let sol = method.solve(&robot, black_box(t), &start, None);
                        let dt = t0.elapsed();
                        black_box(sol.ok());
                        total += dt;
                        *best = (*best).min(dt);
                    }
                }
                total
            })
        });
        if fastest.contains(&Duration::MAX) {
            // Filtered out on the command line: not run.
            continue;
        }
        let mut sorted = fastest.clone();
        sorted.sort();
        let q = |p: f64| sorted[((sorted.len() - 1) as f64 * p).round() as usize];
        let us = |d: Duration| d.as_secs_f64() * 1e6;
        let median = us(q(0.5));
        let mean = fastest.iter().map(|d| us(*d)).sum::<f64>() / fastest.len() as f64;
        let (p99, max) = (us(q(0.99)), us(q(1.0)));
        lines.push(format!(
            "{name:>13} {space:>6}: median {median:7.1} µs, mean {mean:7.1} µs ({:.2}×), \
             p99 {p99:7.1} µs ({:.2}×), max {max:7.1} µs ({:.2}×)",
            mean / median,
            p99 / median,
            max / median
        ));
    }
    g.finish();
    if lines.is_empty() {
        return;
    }
    let (a, b, c) = COLD_TAIL_GOALS;
    eprintln!(
        "ik/cold_tail per target (fastest of the sweeps), goals mean ≤ {a}×, p99 ≤ {b}×, max ≤ {c}×:"
    );
    for l in lines {
        eprintln!("  {l}");
    }
}

/// `ik/solve_many/<threads>_threads`: the 1000 cold targets as one batch on a pool of 1 and
/// 2 threads (throughput in targets per second).
fn batch(c: &mut Criterion) {
    let robot = Robot::origami_arm();
    let targets = random_targets(&robot, 1000, 1);
    let start = robot.mid_straight();
    let method = Method::Dls(DlsSettings::default());
    cc_ik::SeedTable::shared(&robot);
    let mut g = c.benchmark_group("ik/solve_many");
    g.sample_size(10)
        .throughput(Throughput::Elements(targets.len() as u64));
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("a thread pool");
        g.bench_function(format!("dls_{threads}_threads"), |b| {
            b.iter(|| pool.install(|| cc_ik::solve_many(&robot, &targets, &start, None, &method)))
        });
    }
    g.finish();
}

/// `ik/seed_table/default_arm`: building the default seed table of the default arm (paid once
/// per robot and process by the solvers' default seeding).
fn seed_table(c: &mut Criterion) {
    let robot = Robot::origami_arm();
    let settings = cc_ik::SeedTableSettings::default();
    let mut g = c.benchmark_group("ik/seed_table");
    g.sample_size(10);
    g.bench_function("default_arm", |b| {
        b.iter(|| cc_ik::SeedTable::new(&robot, black_box(&settings)))
    });
    g.finish();
}

criterion_group!(
    benches,
    seed_table,
    trajectory_steps,
    cold_solves,
    cold_tail,
    batch,
    k_comparison
);
