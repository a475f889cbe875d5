//! cc-ik: warm trajectory steps, cold solves, and the `k` crate's Jacobian IK on our URDF.

use crate::fixtures::{line_targets, random_targets};
use crate::kcompare::{k_chain, straight_posture, to_k};
use cc_ik::{Cost, DlsSettings, IkTarget, Method, SqpSettings};
use cc_toolkit::prelude::*;
use criterion::{Criterion, criterion_group};
use k::InverseKinematicsSolver;
use std::hint::black_box;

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

criterion_group!(benches, trajectory_steps, cold_solves, k_comparison);
