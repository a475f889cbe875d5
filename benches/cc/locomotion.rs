//! cc-planning locomotion: a 10 s gait at 100 Hz (the target: under 50 ms), one
//! quasi-static step, and the serpentine search of Fig. 5.2 (target: under 10 s).

use cc_planning::GaitParams;
use cc_planning::locomotion::{
    Contact, ContactFriction, LocomotionSettings, SnakeBody, quasi_static_step,
    quasi_static_step_conic, simulate, sweep,
};
use cc_toolkit::kinematics::nalgebra::Vector2;
use criterion::{Criterion, criterion_group};
use std::hint::black_box;

fn gaits(c: &mut Criterion) {
    let body = SnakeBody::orisnake();
    let settings = LocomotionSettings::default();
    let mut g = c.benchmark_group("locomotion/run_10s_100hz");
    g.sample_size(20);
    for (name, gait) in [
        ("serpentine", GaitParams::serpentine()),
        ("sidewinding", GaitParams::sidewinding()),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| simulate(&body, black_box(&gait), &settings).expect("runs"));
        });
    }
    g.finish();
}

fn step(c: &mut Criterion) {
    // Ten wheels of a bent body, every one sliding (Newton) or solved as a cone program.
    let contacts: Vec<Contact> = (0..10)
        .map(|k| {
            let a = 0.6 * k as f64;
            Contact {
                position: Vector2::new(0.04 * k as f64, 0.03 * a.sin()),
                shape_displacement: Vector2::new(1e-4 * a.cos(), 1e-3 * (1.3 * a).sin()),
                rolling_direction: Vector2::new(a.cos(), a.sin()),
                normal_force: 0.58,
                friction: ContactFriction {
                    rolling: 0.05,
                    lateral: 0.5,
                },
            }
        })
        .collect();
    let mut g = c.benchmark_group("locomotion/step_10_contacts");
    g.bench_function("newton", |b| {
        b.iter(|| quasi_static_step(black_box(&contacts)).expect("solves"));
    });
    g.bench_function("conic", |b| {
        b.iter(|| quasi_static_step_conic(black_box(&contacts)).expect("solves"));
    });
    g.finish();
}

fn search(c: &mut Criterion) {
    let body = SnakeBody::orisnake();
    let settings = LocomotionSettings::default();
    let gaits: Vec<GaitParams> = [45f64, 60.0]
        .iter()
        .flat_map(|&b| {
            (1..=9).map(move |k| GaitParams {
                bend: b.to_radians(),
                offset: (10.0 * f64::from(k)).to_radians(),
                ..GaitParams::serpentine()
            })
        })
        .collect();
    let mut g = c.benchmark_group("locomotion/serpentine_search");
    g.sample_size(10);
    g.bench_function("18_runs_10s_100hz", |b| {
        b.iter(|| sweep(&body, black_box(&gaits), &settings).expect("runs"));
    });
    g.finish();
}

criterion_group!(benches, gaits, step, search);
