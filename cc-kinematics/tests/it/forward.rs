//! Forward kinematics: against eq. 3.1 written with trigonometry, orthonormality, frames,
//! continuity through the straight configuration, and input errors.

use crate::common::pose_gap;
use cc_kinematics::nalgebra::{Matrix3, Rotation3, Vector3};
use cc_kinematics::proptest::{any_robot_and_config, robot_and_config};
use cc_kinematics::{ArcParams, Bound, ExpCoords, KinematicsError, Pose, Real, Robot};
use proptest::prelude::*;

/// The section transform written with trigonometry, as eq. 3.1 prints it: Rz(φ) [Ry(θ) | p]
/// Rz(−φ), with p from (1 − cos θ)/κ and sin θ/κ.
fn trigonometric_transform(a: &ArcParams) -> Pose {
    let (s, k, phi) = (a.length, a.curvature, a.bend_direction);
    let rz = |x: Real| Rotation3::from_axis_angle(&Vector3::z_axis(), x);
    let theta = k * s;
    let p = if k == 0.0 {
        Vector3::new(0.0, 0.0, s)
    } else {
        Vector3::new(
            phi.cos() * (1.0 - theta.cos()) / k,
            phi.sin() * (1.0 - theta.cos()) / k,
            theta.sin() / k,
        )
    };
    let ry = Rotation3::from_axis_angle(&Vector3::y_axis(), theta);
    Pose::from_parts(p.into(), rz(phi) * ry * rz(-phi))
}

proptest! {
    #[test]
    fn matches_the_trigonometric_transform_chained((robot, q) in any_robot_and_config(4)) {
        // Eq. 3.1's (1 − cos θ)/κ has absolute error ε s / θ; keep it below 1e-14 m by
        // straightening bends below 1e-2 rad (rejecting them instead discarded half the cases).
        let q: Vec<ArcParams> = q
            .iter()
            .map(|a| {
                let small = a.bend_angle() != 0.0 && a.bend_angle().abs() < 1e-2;
                if small { ArcParams::straight(a.length) } else { *a }
            })
            .collect();
        let mut acc = *robot.base();
        for (sec, a) in robot.sections().iter().zip(&q) {
            acc = acc * trigonometric_transform(a) * sec.connector;
        }
        let tip = robot.tip_pose(&q).unwrap();
        let (dp, dr) = pose_gap(&tip, &acc);
        // Both sides are rounded products of up to 12 transforms of O(1) entries.
        prop_assert!(dp < 1e-13 && dr < 1e-13, "dp = {dp:e}, dr = {dr:e}");
    }

    #[test]
    fn rotations_stay_orthonormal((robot, q) in any_robot_and_config(4)) {
        let fwd = robot.forward(&q).unwrap();
        for p in fwd.tip_plates.iter().chain([&fwd.tip]) {
            let m = p.rotation.matrix();
            let err = (m.transpose() * m - Matrix3::identity()).norm();
            // A product of two rotations is orthonormal to γ₃ ‖A‖_F ‖B‖_F ≈ 3ε · 3 = 2e-15
            // (Frobenius); up to 9 products (base, 4 sections, 4 connectors) give ≤ 2e-14.
            prop_assert!(err < 4e-14, "|RᵀR − I| = {err:e}");
            prop_assert!((m.determinant() - 1.0).abs() < 4e-14);
        }
    }

    #[test]
    fn arc_and_exponential_inputs_agree((robot, q) in robot_and_config()) {
        let e: Vec<ExpCoords> = q.iter().map(ArcParams::to_exp).collect();
        let (dp, dr) = pose_gap(&robot.tip_pose(&q).unwrap(), &robot.tip_pose(&e).unwrap());
        // Two rounding paths (sin_cos of φ first, or not): about ε per operation on O(0.5 m)
        // and O(1) quantities, some twenty operations along the chain.
        prop_assert!(dp < 5e-15 && dr < 5e-15, "{dp:e} {dr:e}");
    }

    #[test]
    fn frames_chain_consistently((robot, q) in any_robot_and_config(3)) {
        let fwd = robot.forward(&q).unwrap();
        let n = q.len();
        let last = fwd.tip_plates[n - 1] * robot.sections()[n - 1].connector;
        let (dp, dr) = pose_gap(&last, &fwd.tip);
        prop_assert!(dp == 0.0 && dr < 1e-15);
        for i in 0..n {
            let start = robot.frame_at(&q, i, 0.0).unwrap();
            let end = robot.frame_at(&q, i, q[i].length).unwrap();
            let (d0, r0) = pose_gap(&start, &fwd.section_bases[i]);
            let (d1, r1) = pose_gap(&end, &fwd.tip_plates[i]);
            // frame_at evaluates the arc through (s, u, v), forward through (s, κ, φ): the same
            // rounding argument as `arc_and_exponential_inputs_agree`.
            prop_assert!(d0 < 5e-15 && r0 < 5e-15 && d1 < 5e-15 && r1 < 5e-15);
        }
        let mut plates = vec![Pose::identity(); n];
        let tip = robot.tip_plates_into(&q, &mut plates).unwrap();
        prop_assert_eq!(plates, fwd.tip_plates);
        prop_assert_eq!(tip, fwd.tip);
    }

    #[test]
    fn backbone_points_lie_on_the_arc((robot, q) in any_robot_and_config(3)) {
        // Every sample is at the arc's radius of curvature from its centre of curvature,
        // in the section's bending plane.
        let samples = robot.backbone(&q, 8).unwrap();
        prop_assert_eq!(samples.len(), q.len() * 9);
        let fwd = robot.forward(&q).unwrap();
        for smp in &samples {
            let a = q[smp.section].canonical();
            if a.curvature < 1e-3 { continue; }
            let base = fwd.section_bases[smp.section];
            let rho = 1.0 / a.curvature;
            let dir = Vector3::new(a.bend_direction.cos(), a.bend_direction.sin(), 0.0);
            let centre = base * cc_kinematics::Point::from(dir * rho);
            let r = (smp.point() - centre).norm();
            prop_assert!((r - rho).abs() < 1e-12 * rho.max(1.0), "{r} vs {rho}");
        }
    }
}

#[test]
fn continuous_through_straight_and_the_series_switch() {
    let robot = Robot::origami_gen2();
    let s = 0.15;
    // Across θ = 0 (sign change) and θ² = 1 (series ↔ closed form).
    for &(t0, t1) in &[(-1e-9, 1e-9), (1.0 - 1e-12, 1.0 + 1e-12), (0.0, 1e-300)] {
        let a = robot
            .tip_pose(&[ArcParams::from_bend_angle(s, t0, 0.7)])
            .unwrap();
        let b = robot
            .tip_pose(&[ArcParams::from_bend_angle(s, t1, 0.7)])
            .unwrap();
        let (dp, dr) = pose_gap(&a, &b);
        // The true pose moves by about s |Δθ| and |Δθ|.
        let dt = (t1 - t0).abs();
        assert!(
            dp <= s * dt + 1e-16 && dr <= dt + 1e-15,
            "θ {t0}→{t1}: {dp:e} {dr:e}"
        );
    }
}

#[test]
fn input_errors_name_the_section_and_quantity() {
    let robot = Robot::origami_arm();
    let good = ArcParams::new(0.1, 1.0, 0.0);
    let bad = ArcParams::new(0.1, f64::NAN, 0.0);
    match robot.tip_pose(&[good, bad, good]) {
        Err(KinematicsError::NonFinite {
            section: 1,
            quantity: "kappa",
            ..
        }) => {}
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        robot.tip_pose(&[good, good]),
        Err(KinematicsError::SectionCount {
            expected: 3,
            got: 2
        })
    ));
    assert!(matches!(
        robot.tip_pose(&[good, good, ArcParams::new(-0.1, 0.0, 0.0)]),
        Err(KinematicsError::NegativeLength { section: 2, .. })
    ));
    let e = robot.tip_pose(&[good, ExpCoords::new(0.1, f64::INFINITY, 0.0).to_arc(), good]);
    assert!(
        matches!(e, Err(KinematicsError::NonFinite { section: 1, .. })),
        "{e:?}"
    );
    let msg = robot.tip_pose(&[good, bad, good]).unwrap_err().to_string();
    assert!(msg.contains("section 1") && msg.contains("kappa"), "{msg}");
}

#[test]
fn limit_checks_name_the_bound() {
    let robot = Robot::origami_arm();
    let sec = &robot.sections()[0];
    let ok = ArcParams::new(0.1, 0.0, 0.0);
    let cases = [
        (
            ArcParams::new(sec.length_min - 1e-6, 0.0, 0.0),
            Bound::LengthMin,
        ),
        (
            ArcParams::new(sec.length_max + 1e-6, 0.0, 0.0),
            Bound::LengthMax,
        ),
        (
            ArcParams::from_bend_angle(0.1, -(sec.bend_max + 1e-6), 0.3),
            Bound::BendMax,
        ),
    ];
    for (arc, bound) in cases {
        match robot.check_limits(&[ok, ok, arc]) {
            Err(KinematicsError::OutOfLimits {
                section: 2,
                bound: b,
                ..
            }) => assert_eq!(b, bound),
            other => panic!("{arc:?}: {other:?}"),
        }
    }
    // Exactly at the bounds is inside.
    let edge = ArcParams::from_bend_angle(sec.length_max, sec.bend_max, 1.0);
    robot.check_limits(&[edge, edge, edge]).unwrap();
    // The wrap arm's curvature bound.
    let wrap = Robot::wrap_arm();
    let k = ArcParams::new(0.09, 10.7, 0.0);
    assert!(matches!(
        wrap.check_limits(&[k, ArcParams::straight(0.1), ArcParams::straight(0.1)]),
        Err(KinematicsError::OutOfLimits {
            section: 0,
            bound: Bound::CurvatureMax,
            ..
        })
    ));
    let msg = wrap.check_limits(&[k, k, k]).unwrap_err().to_string();
    assert!(msg.contains("curvature_max"), "{msg}");
}

#[test]
fn frame_at_refuses_positions_off_the_arc() {
    let robot = Robot::origami_gen2();
    let q = [ArcParams::new(0.1, 3.0, 0.0)];
    assert!(matches!(
        robot.frame_at(&q, 0, 0.11),
        Err(KinematicsError::ArcPositionOutOfRange { .. })
    ));
    assert!(matches!(
        robot.frame_at(&q, 1, 0.0),
        Err(KinematicsError::SectionIndex { .. })
    ));
    assert!(robot.frame_at(&q, 0, f64::NAN).is_err());
}

#[test]
fn unit_samples_map_into_the_limits() {
    for robot in [Robot::origami_arm(), Robot::wrap_arm()] {
        let n = robot.section_count();
        for f in [0.0, 0.3, 1.0] {
            let q = robot.configuration_from_unit(&vec![[f, f, f]; n]).unwrap();
            robot.check_limits(&q).unwrap();
            let sec = &robot.sections()[0];
            let len = sec.length_min + f * (sec.length_max - sec.length_min);
            assert_eq!(q[0].length, len);
            assert!((q[0].bend_angle() - f * sec.bend_limit_at(len)).abs() < 1e-15);
        }
        assert!(
            robot
                .configuration_from_unit(&vec![[0.5, 1.5, 0.0]; n])
                .is_err()
        );
        assert!(
            robot
                .configuration_from_unit(&vec![[0.5, f64::NAN, 0.0]; n])
                .is_err()
        );
        assert!(robot.configuration_from_unit(&[[0.5; 3]]).is_err());
    }
}
