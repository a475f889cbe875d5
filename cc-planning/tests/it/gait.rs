//! Snake gaits against eqs. 5.1 and 5.2.

use cc_kinematics::Robot;
use cc_planning::{GaitKind, GaitParams, GaitSample, gait_schedule};

/// Signed bend angle `θ = κ s` of every module of a sample, rad.
fn bends(sample: &GaitSample) -> Vec<f64> {
    sample
        .config
        .iter()
        .map(|a| a.curvature * a.length)
        .collect()
}

/// Bends are a few ulps of `β` (0.8 rad) off: `sin` near 0 and π sees the round-off of its
/// argument (about 4e-16), times `β`; 1e-12 rad is wide.
const TOL: f64 = 1e-12;

#[test]
fn serpentine_bends_take_hand_computed_values_in_a_fixed_plane() {
    // β = 45°, α = 50°, γ = 180°/s: module 3 is 150° ahead of module 0, and a quarter period
    // is 0.5 s. At 10 Hz, samples 0, 5, 10 and 15 are t = 0, 0.5, 1 and 1.5 s.
    let robot = Robot::origami_arm();
    let sched = gait_schedule(&robot, &GaitParams::serpentine(), 4, 2.0, 10.0).unwrap();
    assert_eq!(sched.len(), 21);
    let deg = |d: f64| d.to_radians();
    let half_root3 = 3f64.sqrt() / 2.0;
    // (sample, θ of module 0, θ of module 3): 45° sin(90° k/5 + 150° i).
    let hand = [
        (0, 0.0, deg(22.5)),
        (5, deg(45.0), -deg(45.0) * half_root3),
        (10, 0.0, -deg(22.5)),
        (15, -deg(45.0), deg(45.0) * half_root3),
    ];
    for (k, first, last) in hand {
        let b = bends(&sched[k]);
        assert!((b[0] - first).abs() < TOL, "t = {}: {b:?}", sched[k].t);
        assert!((b[3] - last).abs() < TOL, "t = {}: {b:?}", sched[k].t);
    }
    for smp in &sched {
        for a in &smp.config {
            // A fixed bending plane, bends within ±β.
            assert_eq!(a.bend_direction, 0.0);
            assert!(a.bend_angle() <= deg(45.0) + TOL);
        }
        assert_eq!(smp.tendon_lengths.len(), 4);
    }
    // Half a period (1 s) later every bend is mirrored; a whole period (2 s) later, repeated.
    for k in 0..=10 {
        let (now, half) = (bends(&sched[k]), bends(&sched[k + 10]));
        for (a, b) in now.iter().zip(&half) {
            assert!(
                (a + b).abs() < TOL,
                "t = {}: {now:?} vs {half:?}",
                sched[k].t
            );
        }
    }
    let (start, end) = (bends(&sched[0]), bends(&sched[20]));
    for (a, b) in start.iter().zip(&end) {
        assert!((a - b).abs() < TOL, "{start:?} vs {end:?}");
    }
}

#[test]
fn serpentine_is_a_wave_travelling_along_the_modules() {
    // With α = 45° and γ = 90°/s the phase lag between neighbours is α / γ = 0.5 s, five
    // samples at 10 Hz: module i + 1 now bends as module i will in 0.5 s.
    let params = GaitParams {
        offset: 45f64.to_radians(),
        rate: 90f64.to_radians(),
        ..GaitParams::serpentine()
    };
    let sched = gait_schedule(&Robot::origami_arm(), &params, 4, 3.0, 10.0).unwrap();
    for k in 0..sched.len() - 5 {
        let (now, later) = (bends(&sched[k]), bends(&sched[k + 5]));
        for i in 0..3 {
            assert!(
                (now[i + 1] - later[i]).abs() < TOL,
                "t = {}: {now:?} vs {later:?}",
                sched[k].t
            );
        }
    }
}

#[test]
fn sidewinding_rotates_the_bending_plane() {
    let robot = Robot::origami_arm();
    let p = GaitParams::of(GaitKind::Sidewinding);
    assert_eq!(p.offset, std::f64::consts::FRAC_PI_2);
    let sched = gait_schedule(&robot, &p, 3, 1.0, 4.0).unwrap();
    for smp in &sched {
        for (i, a) in smp.config.iter().enumerate() {
            assert!((a.bend_angle() - p.bend).abs() < 1e-15);
            assert!((a.bend_direction - (p.rate * smp.t + i as f64 * p.offset)).abs() < 1e-15);
        }
    }
    // Bends beyond a module's limit are refused (gen 1 bends at most 38.2°).
    assert!(gait_schedule(&Robot::origami_gen1(), &p, 2, 1.0, 4.0).is_err());
    assert!(gait_schedule(&robot, &p, 0, 1.0, 4.0).is_err());
    let e = gait_schedule(&robot, &p, 2, f64::NAN, 4.0).unwrap_err();
    assert!(e.to_string().contains("duration"), "{e}");
    // More samples than memory holds are refused, not attempted (1e300 s at 4 Hz).
    let e = gait_schedule(&robot, &p, 2, 1e300, 4.0).unwrap_err();
    assert!(e.to_string().contains("samples"), "{e}");
}
