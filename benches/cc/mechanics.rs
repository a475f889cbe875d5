//! cc-mechanics: the Cosserat model of tdcr-modeling's benchmark robot (cold from straight,
//! warm along a tension trajectory), the reduced constant-curvature model, and the whole
//! SoRoSim set.
//!
//! tdcr-modeling's C++ Cosserat model takes about 52 ms per solve from straight and 6.8 ms
//! warm-started, its pseudo-rigid-body model about 0.3 s (issue 14).

use cc_toolkit::kinematics::Vec3;
use cc_toolkit::mechanics::{
    ArcSettings, ArcSolution, CosseratSettings, CosseratSolution, ElasticRobot, LoadCase,
    PointWrench, solve_arcs, solve_cosserat, sorosim,
};
use cc_toolkit::reproduce::mechanics::trajectory;
use criterion::{Criterion, criterion_group};
use std::hint::black_box;

/// A mid-range case of the benchmark's envelope: tensions of 1–2 N on three tendons, a tip
/// force of 0.17 N (P L²/EI = 2.7).
fn mid_range() -> LoadCase {
    LoadCase::tensions(&[2.0, 0.0, 1.0, 0.0, 1.5, 0.0]).with_wrench(PointWrench::at_tip(
        Vec3::new(0.1, 0.1, -0.1),
        Vec3::zeros(),
    ))
}

/// A corner of the envelope: 5 N on two tendons, 0.87 N at the tip (continuation).
fn heavy() -> LoadCase {
    LoadCase::tensions(&[5.0, 0.0, 2.0, 0.0, 5.0, 0.0]).with_wrench(PointWrench::at_tip(
        Vec3::new(0.5, -0.5, 0.5),
        Vec3::zeros(),
    ))
}

fn cosserat(c: &mut Criterion) {
    cosserat_with(
        c,
        "mechanics/cosserat_tdcr_benchmark",
        &CosseratSettings::default(),
    );
    cosserat_with(
        c,
        "mechanics/cosserat_tdcr_benchmark_realtime",
        &CosseratSettings::realtime(),
    );
}

fn cosserat_with(c: &mut Criterion, group: &str, settings: &CosseratSettings) {
    let robot = ElasticRobot::tdcr_benchmark();
    let settings = settings.clone();
    let mut g = c.benchmark_group(group);
    for (name, loads) in [
        (
            "cold_tendons_only",
            LoadCase::tensions(&[3.0, 0.0, 0.0, 0.0, 1.0, 0.0]),
        ),
        ("cold_mid_range", mid_range()),
        ("cold_heavy_continuation", heavy()),
    ] {
        let sol = solve_cosserat(&robot, &loads, &settings, None).expect("valid");
        assert!(sol.converged(), "{name}: {:?}", sol.status);
        g.bench_function(name, |b| {
            b.iter(|| solve_cosserat(&robot, black_box(&loads), &settings, None))
        });
    }
    // Warm: one step of the trajectory from the previous step's solution.
    let mut prev: CosseratSolution =
        solve_cosserat(&robot, &trajectory(0), &settings, None).expect("valid");
    for k in 1..1000 {
        prev = solve_cosserat(&robot, &trajectory(k), &settings, Some(&prev)).expect("valid");
    }
    let mut k = 0;
    g.bench_function("warm_trajectory_step", |b| {
        b.iter(|| {
            k += 1;
            let next =
                solve_cosserat(&robot, &trajectory(k), &settings, Some(&prev)).expect("valid");
            prev = next;
        })
    });
    assert!(prev.converged());
    g.finish();
}

fn reduced(c: &mut Criterion) {
    let robot = ElasticRobot::tdcr_benchmark();
    let settings = ArcSettings::default();
    let mut g = c.benchmark_group("mechanics/reduced_tdcr_benchmark");
    let loads = mid_range();
    assert!(
        solve_arcs(&robot, &loads, &settings, None)
            .expect("valid")
            .converged()
    );
    g.bench_function("cold_mid_range", |b| {
        b.iter(|| solve_arcs(&robot, black_box(&loads), &settings, None))
    });
    let mut prev: ArcSolution = solve_arcs(&robot, &trajectory(0), &settings, None).expect("valid");
    let mut k = 0;
    g.bench_function("warm_trajectory_step", |b| {
        b.iter(|| {
            k += 1;
            prev = solve_arcs(&robot, &trajectory(k), &settings, Some(&prev)).expect("valid");
        })
    });
    g.finish();
}

fn sorosim_set(c: &mut Criterion) {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/cc-mechanics/tests/fixtures/SpringSteelRod_statics.csv"
    ))
    .expect("fixture");
    let data = sorosim::parse(&text).expect("fixture parses");
    let robot = sorosim::robot();
    let settings = CosseratSettings::default();
    let cases: Vec<LoadCase> = data.shapes.iter().map(|s| s.load_case()).collect();
    let mut g = c.benchmark_group("mechanics/sorosim");
    g.sample_size(10);
    g.bench_function("all_500_cold", |b| {
        b.iter(|| {
            for l in &cases {
                assert!(
                    black_box(solve_cosserat(&robot, l, &settings, None).expect("valid"))
                        .converged()
                );
            }
        })
    });
    g.finish();
}

criterion_group!(benches, cosserat, reduced, sorosim_set);
