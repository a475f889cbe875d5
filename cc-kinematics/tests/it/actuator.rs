//! Actuator space: tendons routed from the base, fixed-length sections, round trips and
//! Jacobians against finite differences.

use crate::common::{central_jacobian, flatten_exp, pose_gap, unflatten_exp};
use cc_kinematics::nalgebra::{DMatrix, Matrix6xX};
use cc_kinematics::proptest::{any_robot_and_config, routed_robot_and_config};
use cc_kinematics::{ArcParams, ExpCoords, KinematicsError, Motors, Real, Robot};
use proptest::prelude::*;

/// Round trips through closed forms: every step is a few flops on O(0.1 m) lengths, so they
/// agree to rounding (1e-15); 1e-12 m / rad is the crate's round-trip tolerance.
const ROUND_TRIP: Real = 1e-12;

fn check_arcs_round_trip(robot: &Robot, q: &[ArcParams]) -> Result<(), TestCaseError> {
    let d = robot.actuator_displacements(q).unwrap();
    let back = robot
        .check_actuators(&d)
        .map_err(|e| TestCaseError::fail(e.to_string()))?;
    let fa = robot.forward(q).unwrap();
    let fb = robot.forward(&back).unwrap();
    for (a, b) in fa.tip_plates.iter().zip(&fb.tip_plates) {
        let (dp, dr) = pose_gap(a, b);
        prop_assert!(
            dp < ROUND_TRIP && dr < ROUND_TRIP,
            "pose {dp:e} m {dr:e} rad"
        );
    }
    // Displacements of the recovered arcs are the ones we started from: the arcs' image
    // is consistent, including the common mode of fixed-length sections.
    let d2 = robot.actuator_displacements(&back).unwrap();
    for (a, b) in d.iter().zip(&d2) {
        prop_assert!((a - b).abs() < ROUND_TRIP, "displacement {a} vs {b}");
    }
    Ok(())
}

/// Central differences with step h: truncation h² |f'''| / 6, rounding ε |f| / h. With
/// displacements of O(1 mm) moving the tip by O(10 mm) (|f'''| up to about 1e6 for r = 1 cm),
/// h = 1e-7 keeps both near 1e-8; 1e-6 relative to the column scale still fails any wrong term.
fn assert_close(exact: &Matrix6xX<Real>, numeric: &Matrix6xX<Real>) -> Result<(), TestCaseError> {
    for k in 0..exact.ncols() {
        let scale = exact
            .column(k)
            .norm()
            .max(numeric.column(k).norm())
            .max(1.0);
        let err = (exact.column(k) - numeric.column(k)).norm();
        prop_assert!(
            err <= 1e-6 * scale,
            "column {k}: |Δ| = {err:e}, scale {scale:e}\nexact {}\nnumeric {}",
            exact.column(k).transpose(),
            numeric.column(k).transpose()
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn arcs_to_displacements_to_arcs((robot, q) in routed_robot_and_config(4)) {
        check_arcs_round_trip(&robot, &q)?;
    }

    #[test]
    fn module_robots_keep_their_tendon_lengths((robot, q) in any_robot_and_config(4)) {
        // Without base routing, d_k = length_max_j − l_{j,h}, and the round trip holds as well.
        let d = robot.actuator_displacements(&q).unwrap();
        let l = robot.tendon_lengths(&q).unwrap();
        for (j, sec) in robot.sections().iter().enumerate() {
            for h in 0..3 {
                prop_assert!((d[3 * j + h] - (sec.length_max - l[j][h])).abs() < ROUND_TRIP);
            }
        }
        check_arcs_round_trip(&robot, &q)?;
    }

    #[test]
    fn actuator_jacobian_matches_finite_differences((robot, q) in routed_robot_and_config(4)) {
        let d0 = robot.actuator_displacements(&q).unwrap();
        let exact = robot.actuator_jacobian(&q).unwrap();
        let numeric = central_jacobian(&d0, 1e-7, |d| {
            robot.tip_pose(&robot.config_from_actuators(d).unwrap()).unwrap()
        });
        assert_close(&exact, &numeric)?;
    }

    #[test]
    fn displacement_jacobian_matches_finite_differences((robot, q) in routed_robot_and_config(4)) {
        let e: Vec<ExpCoords> = q.iter().map(ArcParams::to_exp).collect();
        let x0 = flatten_exp(&e);
        let exact = robot.displacement_jacobian(&e).unwrap();
        let h = 1e-7;
        for c in 0..x0.len() {
            let mut xp = x0.clone();
            xp[c] += h;
            let mut xm = x0.clone();
            xm[c] -= h;
            let dp = robot.actuator_displacements(&unflatten_exp(&xp)).unwrap();
            let dm = robot.actuator_displacements(&unflatten_exp(&xm)).unwrap();
            for k in 0..dp.len() {
                let fd = (dp[k] - dm[k]) / (2.0 * h);
                prop_assert!((fd - exact[(k, c)]).abs() < 1e-7 * (1.0 + fd.abs()), "({k},{c}): {fd} vs {}", exact[(k, c)]);
            }
        }
        // ∂q/∂d is its inverse on the variable-length sections' rows: ∂q/∂d · ∂d/∂q = I
        // there (fixed-length sections: the s row is zero and s is not a free variable).
        let dq = robot.config_jacobian(&e).unwrap();
        let prod: DMatrix<Real> = &dq * &exact;
        for (j, sec) in robot.sections().iter().enumerate() {
            let rows: Vec<usize> = if sec.is_fixed_length() { vec![3 * j + 1, 3 * j + 2] } else { (3 * j..3 * j + 3).collect() };
            for &r in &rows {
                for c in 0..prod.ncols() {
                    // Columns of s of fixed-length sections do not belong to the domain.
                    let fixed_col = robot.sections()[c / 3].is_fixed_length() && c % 3 == 0;
                    if fixed_col { continue; }
                    let want = if r == c { 1.0 } else { 0.0 };
                    prop_assert!((prod[(r, c)] - want).abs() < 1e-9, "({r},{c}) = {}", prod[(r, c)]);
                }
            }
        }
    }
}

#[test]
fn base_routed_tendons_add_their_proximal_lengths() {
    // Two continuous sections, both driven from the base: a tendon of section 1 passes
    // section 0 at its own angle, so bending section 0 alone pulls it by r θ cos(φ − α).
    let robot = Robot::tdcr_benchmark();
    assert!(robot.has_base_routing());
    assert_eq!(robot.actuator_count(), 6);
    assert_eq!(robot.actuator_route(4).unwrap().len(), 2);
    assert_eq!(robot.actuator_route(1).unwrap().len(), 1);
    let theta = 0.7;
    let q = [
        ArcParams::from_bend_angle(0.2, theta, 0.3),
        ArcParams::straight(0.2),
    ];
    let d = robot.actuator_displacements(&q).unwrap();
    let sec = &robot.sections()[0];
    for (k, dk) in d.iter().enumerate() {
        let alpha = sec.tendon_angles[k % 3];
        let want = 0.010 * theta * (0.3 - alpha).cos();
        assert!((dk - want).abs() < 1e-15, "tendon {k}: {dk} vs {want}");
    }
    // Section 1's tendons pulled by the same amounts as section 0's: section 1 stays straight.
    let back = robot.config_from_actuators(&d).unwrap();
    assert!(back[1].bend_angle() < 1e-14);
    // The fixed-length sections ignore a common-mode pull of all three of their tendons.
    let mut d2 = d.clone();
    for v in &mut d2[3..6] {
        *v += 0.001;
    }
    let q2 = robot.config_from_actuators(&d2).unwrap();
    assert!((q2[1].bend_angle()).abs() < 1e-12 && q2[1].length == 0.2);
}

#[test]
fn rotated_holes_change_the_coupling() {
    // The same robot with the second section's tendons rotated by 40° in the first section:
    // bending section 0 now pulls them by r θ cos(φ − α − 40°).
    let mut desc = Robot::tdcr_benchmark().description().clone();
    let rot = 40f64.to_radians();
    let own = desc.sections[1].tendon_angles;
    desc.sections[1].proximal_angles = Some(vec![own.map(|a| a + rot)]);
    let robot = Robot::new(desc).unwrap();
    let theta = 0.5;
    let q = [
        ArcParams::from_bend_angle(0.2, theta, 1.0),
        ArcParams::straight(0.2),
    ];
    let d = robot.actuator_displacements(&q).unwrap();
    for h in 0..3 {
        let want = 0.010 * theta * (1.0 - own[h] - rot).cos();
        assert!((d[3 + h] - want).abs() < 1e-15);
    }
    let back = robot.config_from_actuators(&d).unwrap();
    assert!(back[1].bend_angle() < 1e-14, "{:?}", back[1]);
}

#[test]
fn bad_displacements_and_descriptions_are_refused_by_name() {
    let robot = Robot::tdcr_benchmark();
    assert!(matches!(
        robot.config_from_actuators(&[0.0; 5]),
        Err(KinematicsError::BufferSize {
            expected: 6,
            got: 5
        })
    ));
    let e = robot
        .config_from_actuators(&[0.0, 0.0, 0.0, 0.0, Real::NAN, 0.0])
        .unwrap_err();
    assert!(
        matches!(
            e,
            KinematicsError::NonFinite {
                section: 1,
                quantity: "d2",
                ..
            }
        ),
        "{e}"
    );
    // Proximal angles need base routing and one entry per proximal section.
    let mut desc = Robot::tdcr_benchmark().description().clone();
    desc.sections[1].proximal_angles = Some(vec![]);
    let e = Robot::new(desc.clone()).unwrap_err().to_string();
    assert!(e.contains("sections[1].proximal_angles"), "{e}");
    desc.sections[1].proximal_angles = Some(vec![[0.0, 2.0, Real::NAN]]);
    let e = Robot::new(desc.clone()).unwrap_err().to_string();
    assert!(e.contains("sections[1].proximal_angles[0][2]"), "{e}");
    desc.sections[1].motors = Motors::Module;
    desc.sections[1].proximal_angles = Some(vec![[0.0, 2.0, 4.0]]);
    let e = Robot::new(desc).unwrap_err().to_string();
    assert!(e.contains("motors"), "{e}");
    // The JSON field names the value it refuses.
    let json = Robot::tdcr_benchmark()
        .to_json_string()
        .replace("\"base\"\n", "\"spool\"\n");
    let e = Robot::from_json_str(&json).unwrap_err().to_string();
    assert!(e.contains("motors") && e.contains("spool"), "{e}");
}

#[test]
fn tdcr_benchmark_matches_the_mechanics_preset() {
    // Same geometry as cc-mechanics' ElasticRobot::tdcr_benchmark (checked there against
    // this preset too): two 0.2 m segments, 10 mm pitch, 90°, −30°, 210°, from the base.
    let r = Robot::tdcr_benchmark();
    assert_eq!(r.section_count(), 2);
    for s in r.sections() {
        assert_eq!(
            (s.length_min, s.length_max, s.tendon_radius),
            (0.2, 0.2, 0.010)
        );
        assert!(s.is_fixed_length());
        assert_eq!(s.motors, Motors::Base);
        let deg = s.tendon_angles.map(Real::to_degrees);
        for (a, b) in deg.iter().zip([90.0, -30.0, 210.0]) {
            assert!((a - b).abs() < 1e-12);
        }
    }
    assert_eq!(*r.base(), cc_kinematics::Pose::identity());
    let tip = r.tip_pose(&r.mid_straight()).unwrap();
    assert!((tip.translation.vector.z - 0.4).abs() < 1e-15);
    // Existing presets write no routing fields: their JSON is unchanged.
    let arm = Robot::origami_arm().to_json_string();
    assert!(
        !arm.contains("motors") && !arm.contains("proximal_angles") && !arm.contains("actuation")
    );
    // The base-routed preset round-trips through JSON and TOML.
    assert_eq!(Robot::from_json_str(&r.to_json_string()).unwrap(), r);
    assert_eq!(
        Robot::from_toml_str(&r.to_toml_string().unwrap()).unwrap(),
        r
    );
}
