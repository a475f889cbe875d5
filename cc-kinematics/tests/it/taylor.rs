//! The Taylor-expanded model: its error bound holds, and the dissertation's 0.05 % claim is
//! measured rather than assumed.

use cc_kinematics::{ArcParams, Real, Robot, Routing, Section, TaylorModel};
use proptest::prelude::*;
use std::f64::consts::PI;

/// A single continuous-routing section of length 1 m on the identity, no connector, so that
/// the tip error is the per-section error relative to the section length.
fn unit_section() -> Robot {
    let mut sec = Section::origami_gen2();
    sec.routing = Routing::Continuous;
    sec.connector = cc_kinematics::Pose::identity();
    sec.length_min = 0.5;
    sec.length_max = 1.0;
    sec.tendon_radius = 0.1;
    sec.bend_max = 3.2;
    Robot::from_sections(vec![sec]).unwrap()
}

/// (position error / s, Frobenius rotation error) of degree `n` at bend `θ`, φ = 0.3.
fn errors(robot: &Robot, model: &TaylorModel, theta: Real) -> (Real, Real) {
    let q = [ArcParams::from_bend_angle(1.0, theta, 0.3)];
    let exact = robot.tip_pose(&q).unwrap();
    let approx = robot.tip_pose_taylor(&q, model).unwrap();
    let dp = (exact.translation.vector - approx.translation.vector).norm();
    let dr = (exact.rotation.matrix() - approx.rotation.matrix()).norm();
    (dp, dr)
}

/// Largest position error over θ ∈ [0, θ_max], sampled finely (errors grow monotonically in θ
/// here, so the grid maximum is the end value to within the grid step).
fn max_position_error(robot: &Robot, degree: u32, theta_max: Real) -> Real {
    let model = TaylorModel::new(degree).unwrap();
    (0..=2000)
        .map(|i| errors(robot, &model, theta_max * i as Real / 2000.0).0)
        .fold(0.0, Real::max)
}

#[test]
fn taylor_claim() {
    let robot = unit_section();
    let claim = 5e-4; // "a maximum error of 0.05 % given a maximum bending angle of π"
    let at_pi = max_position_error(&robot, 10, PI);
    eprintln!("degree 10, θ ≤ π: max |Δp|/s = {at_pi:.4e}");
    // The first omitted term of sin θ / θ alone is π¹⁰/11! = 2.35e-3.
    assert!(at_pi > claim, "the claim would hold: {at_pi:e}");
    assert!((2.0e-3..2.6e-3).contains(&at_pi), "{at_pi:e}");
    // Where degree 10 meets the claim.
    let mut lo: Real = 0.0;
    let mut hi = PI;
    let model = TaylorModel::new(10).unwrap();
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if errors(&robot, &model, mid).0 > claim {
            hi = mid
        } else {
            lo = mid
        }
    }
    eprintln!(
        "degree 10 meets 0.05 % up to θ = {lo:.4} rad ({:.1}°)",
        lo.to_degrees()
    );
    // Where the first omitted term of a, θ¹⁰/11!, reaches 5e-4 (θ ≈ 2.70), give or take the
    // partial cancellation with the b term.
    assert!((2.60..2.80).contains(&lo), "{lo}");
    let d12 = max_position_error(&robot, 12, PI);
    eprintln!("degree 12, θ ≤ π: {d12:.4e}");
    assert!(d12 < claim, "{d12:e}");
    // Over the presets' ranges (95.5° at most) degree 10 is far inside the claim.
    let presets = max_position_error(&robot, 10, 95.5_f64.to_radians());
    eprintln!("degree 10, θ ≤ 95.5°: {presets:.4e}");
    // θ¹⁰/11! at 1.667 rad is 4.1e-6.
    assert!(presets < 1e-5, "{presets:e}");
}

proptest! {
    #[test]
    fn error_bound_holds(degree in 2u32..=19, theta in 0.0..PI) {
        let robot = unit_section();
        let model = TaylorModel::new(degree).unwrap();
        let (dp, dr) = errors(&robot, &model, theta);
        let (bp, br) = model.section_error_bound(theta).unwrap();
        // The bound is exact arithmetic; the measured error carries a few ulps of rounding.
        prop_assert!(dp <= bp * (1.0 + 1e-9) + 1e-15, "degree {degree}, θ {theta}: {dp:e} > {bp:e}");
        prop_assert!(dr <= br * (1.0 + 1e-9) + 1e-15, "degree {degree}, θ {theta}: {dr:e} > {br:e}");
    }
}

#[test]
fn bound_is_tight_at_the_dissertation_degree() {
    let robot = unit_section();
    let model = TaylorModel::new(10).unwrap();
    let (dp, _) = errors(&robot, &model, 2.0);
    let (bp, _) = model.section_error_bound(2.0).unwrap();
    // The bound is the first omitted term; the true error is within a factor 2 of it.
    assert!(dp > 0.5 * bp && dp <= bp, "{dp:e} vs {bp:e}");
    assert!(TaylorModel::new(1).is_err() && TaylorModel::new(20).is_err());
    assert_eq!(TaylorModel::default().degree(), 10);
}
