//! The reproduction of chapter 2's single-module results and section 3.4's arm
//! (`cc_toolkit::reproduce::module` and `::arm`).

use cc_kinematics::math::pose;
use cc_kinematics::{ArcParams, Pose, Real, Section, Vec3};
use cc_sensing::mocap::{MocapSettings, from_plates};
use cc_toolkit::reproduce::module::printed_plate_estimate;
use nalgebra::Rotation3;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

fn wrap(a: Real) -> Real {
    (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
}

/// With a level, unrotated base the printed formulas are exact too (outside the dead zone):
/// the world frame is then the base frame. Rounding of unit-scale poses is ≈ 1e-16, so 1e-12
/// on `s` and `θ` (and 1e-9 on `φ` where the offset exceeds 1 mm) leaves orders of margin.
#[test]
fn printed_formulas_are_exact_with_a_world_aligned_base() {
    let sec = Section::origami_gen2();
    let mut rng = StdRng::seed_from_u64(3);
    for _ in 0..500 {
        let s = rng.random_range(sec.length_min..sec.length_max);
        let theta = rng.random_range(0.0..sec.bend_limit_at(s));
        let a = ArcParams::from_bend_angle(
            s,
            theta,
            rng.random_range(-std::f64::consts::PI..std::f64::consts::PI),
        );
        let tip = a.to_exp().transform();
        let e = printed_plate_estimate(&Pose::identity(), &tip, &MocapSettings::default()).unwrap();
        let want = a.canonical();
        assert!((e.arc.length - want.length).abs() < 1e-12);
        assert!((e.arc.bend_angle() - want.bend_angle()).abs() < 1e-12);
        let offset = tip.translation.vector.xy().norm();
        if offset > 1e-3 {
            assert!(wrap(e.arc.bend_direction - want.bend_direction).abs() < 1e-9);
        } else if offset < 4.9e-4 {
            assert_eq!(e.arc.bend_direction, 0.0);
        }
    }
}

/// A base rotated about the world z by 0.7 rad biases the printed φ by exactly 0.7 rad; the
/// library's estimator reads the base frame and is unbiased; θ and s do not depend on the frame.
#[test]
fn printed_phi_is_world_frame() {
    let a = ArcParams::new(0.14, 4.0, 0.3);
    let base = pose(
        Vec3::zeros(),
        Rotation3::from_axis_angle(&Vec3::z_axis(), 0.7),
    );
    let tip = base * a.to_exp().transform();
    let d = printed_plate_estimate(&base, &tip, &MocapSettings::default()).unwrap();
    let x = from_plates(&base, &tip, &MocapSettings::default()).unwrap();
    assert!((wrap(d.arc.bend_direction - 1.0)).abs() < 1e-12);
    assert!((x.arc.bend_direction - 0.3).abs() < 1e-12);
    assert!((d.arc.bend_angle() - 0.56).abs() < 1e-12);
    assert!((d.arc.length - 0.14).abs() < 1e-12);
    // The biased arc, placed on the base, misses the measured tip; the library's does not.
    assert!(d.position_residual > 1e-3 && x.position_residual < 1e-12);
}

#[test]
fn printed_estimate_refuses_bad_input() {
    let mut p = Pose::identity();
    p.translation.vector.x = Real::NAN;
    assert!(printed_plate_estimate(&Pose::identity(), &p, &MocapSettings::default()).is_err());
    let behind = pose(Vec3::new(0.0, 0.0, -0.1), Rotation3::identity());
    let bad = MocapSettings { dead_zone: -1.0 };
    assert!(printed_plate_estimate(&Pose::identity(), &behind, &bad).is_err());
}
