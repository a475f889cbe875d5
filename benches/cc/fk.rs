//! cc-kinematics: tip pose, Jacobians and tendon maps of the default three-module arm.

use cc_toolkit::kinematics::nalgebra::Matrix6xX;
use cc_toolkit::prelude::*;
use criterion::{Criterion, criterion_group};
use std::hint::black_box;

/// A bent, in-limit configuration of the default arm (one section nearly straight).
fn arm_config() -> (Robot, Vec<ArcParams>) {
    let robot = Robot::origami_arm();
    let q = vec![
        ArcParams::new(0.14, 6.0, 0.3),
        ArcParams::new(0.16, 1e-7, -1.0),
        ArcParams::new(0.12, 7.5, 2.8),
    ];
    robot
        .check_limits(&q)
        .expect("bench configuration is in limits");
    (robot, q)
}

fn tip_pose(c: &mut Criterion) {
    let (robot, q) = arm_config();
    let e: Vec<ExpCoords> = q.iter().map(ArcParams::to_exp).collect();
    let mut g = c.benchmark_group("fk/tip_pose_3_modules");
    g.bench_function("arc_params", |b| b.iter(|| robot.tip_pose(black_box(&q))));
    g.bench_function("exp_coords", |b| b.iter(|| robot.tip_pose(black_box(&e))));
    let taylor = TaylorModel::default();
    g.bench_function("taylor_10", |b| {
        b.iter(|| robot.tip_pose_taylor(black_box(&e), &taylor))
    });
    g.finish();
}

fn jacobian(c: &mut Criterion) {
    let (robot, q) = arm_config();
    let e: Vec<ExpCoords> = q.iter().map(ArcParams::to_exp).collect();
    let mut out = Matrix6xX::zeros(robot.dof());
    let mut g = c.benchmark_group("fk/jacobian_6x9");
    for (name, wrt) in [
        ("tendon", Coordinates::Tendon),
        ("exponential", Coordinates::Exponential),
        ("arc", Coordinates::Arc),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| robot.jacobian_into(black_box(&e), wrt, Expansion::Exact, &mut out))
        });
    }
    g.bench_function("tendon_taylor_10", |b| {
        b.iter(|| {
            robot.jacobian_into(
                black_box(&e),
                Coordinates::Tendon,
                Expansion::Taylor { degree: 10 },
                &mut out,
            )
        })
    });
    g.bench_function("tendon_allocating", |b| {
        b.iter(|| robot.jacobian(black_box(&e), Coordinates::Tendon))
    });
    g.finish();
}

fn tendon_maps(c: &mut Criterion) {
    let (robot, q) = arm_config();
    let map = *robot.tendon_map(0).expect("section 0");
    let a = q[0];
    let l = map.lengths(&a);
    let mut g = c.benchmark_group("fk/tendon_map_1_section");
    g.bench_function("arc_to_tendons", |b| b.iter(|| map.lengths(black_box(&a))));
    g.bench_function("tendons_to_arc", |b| b.iter(|| map.arc(black_box(l))));
    g.finish();
}

/// `fk/workspace/<scheme>_1e6`: 10⁶ samples of the default arm's workspace at 1 cm voxels on
/// the default rayon pool (every core), and on one thread for the arc scheme.
fn workspace(c: &mut Criterion) {
    use cc_toolkit::kinematics::workspace::{Sampling, Workspace, WorkspaceSettings};
    let robot = Robot::origami_arm();
    let mut g = c.benchmark_group("fk/workspace");
    g.sample_size(10)
        .throughput(criterion::Throughput::Elements(1_000_000));
    for (name, sampling) in [("arc", Sampling::Arc), ("tendon", Sampling::Tendon)] {
        let s = WorkspaceSettings {
            samples: 1_000_000,
            sampling,
            ..WorkspaceSettings::default()
        };
        g.bench_function(format!("{name}_1e6"), |b| {
            b.iter(|| Workspace::sample(&robot, black_box(&s)).map(|w| w.voxels.len()))
        });
    }
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a thread pool");
    let s = WorkspaceSettings {
        samples: 1_000_000,
        ..WorkspaceSettings::default()
    };
    g.bench_function("arc_1e6_one_thread", |b| {
        b.iter(|| one.install(|| Workspace::sample(&robot, black_box(&s)).map(|w| w.voxels.len())))
    });
    g.finish();
}

criterion_group!(benches, tip_pose, jacobian, tendon_maps, workspace);
