//! Tendon maps: round trips over the whole reachable set, the chord model against its
//! trigonometric form, and refused inputs. (The closed-form inverse against the dissertation's
//! printed one is tested with `cc_toolkit::reproduce::kinematics`.)

use crate::common::{limit_corners, pose_gap};
use cc_kinematics::proptest::{any_robot_and_config, section};
use cc_kinematics::{ArcParams, KinematicsError, Robot, Routing, Section, TendonIssue, TendonMap};
use proptest::prelude::*;

/// Round-trip tolerance of the issue: tendon lengths and poses to 1e-12 (m, rad).
const ROUND_TRIP: f64 = 1e-12;

fn round_trip(robot: &Robot, q: &[ArcParams]) -> Result<(), TestCaseError> {
    let l = robot.tendon_lengths(q).unwrap();
    let back = robot
        .check_tendons(&l)
        .map_err(|e| TestCaseError::fail(e.to_string()))?;
    let l2 = robot.tendon_lengths(&back).unwrap();
    for (a, b) in l.iter().flatten().zip(l2.iter().flatten()) {
        prop_assert!((a - b).abs() < ROUND_TRIP, "tendon {a} vs {b}");
    }
    let fwd_a = robot.forward(q).unwrap();
    let fwd_b = robot.forward(&back).unwrap();
    for (pa, pb) in fwd_a.tip_plates.iter().zip(&fwd_b.tip_plates) {
        let (dp, dr) = pose_gap(pa, pb);
        prop_assert!(
            dp < ROUND_TRIP && dr < ROUND_TRIP,
            "pose {dp:e} m {dr:e} rad"
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn arc_to_tendons_to_arc((robot, q) in any_robot_and_config(4)) {
        round_trip(&robot, &q)?;
    }

    #[test]
    fn tendons_to_arc_to_tendons(sec in section(), f in proptest::array::uniform3(0.0..1.0f64)) {
        // Start from tendon lengths: the image of a random in-limit arc, perturbed along
        // the length-only direction so that the start is a tendon triple, not an arc.
        let map = TendonMap::new(&sec);
        let len = sec.length_min + f[0] * (sec.length_max - sec.length_min);
        let arc = ArcParams::from_bend_angle(len, (2.0 * f[1] - 1.0) * sec.bend_limit_at(len), 6.0 * f[2]);
        let l = map.lengths(&arc);
        let back = map.arc(l).unwrap();
        let l2 = map.lengths(&back);
        for (a, b) in l.iter().zip(&l2) {
            prop_assert!((a - b).abs() < ROUND_TRIP);
        }
    }

    #[test]
    fn near_straight_round_trips_keep_every_digit(sec in section(), t in -1e-8..1e-8f64, phi in -3.0..3.0f64) {
        let map = TendonMap::new(&sec);
        let arc = ArcParams::from_bend_angle(sec.length_min, t, phi);
        let back = map.arc(map.lengths(&arc)).unwrap();
        let e = arc.to_exp();
        // u, v are recovered to a few ulps of the tendon lengths divided by r.
        let tol = 64.0 * f64::EPSILON * sec.length_max / sec.tendon_radius;
        prop_assert!((back.u - e.u).abs() < tol && (back.v - e.v).abs() < tol,
            "{:e} {:e} (tol {tol:e})", back.u - e.u, back.v - e.v);
    }

    #[test]
    fn strategies_stay_in_limits((robot, q) in any_robot_and_config(4)) {
        robot.check_limits(&q).map_err(|e| TestCaseError::fail(e.to_string()))?;
    }
}

#[test]
fn corners_of_the_reachable_set_round_trip() {
    for robot in [
        Robot::origami_gen1(),
        Robot::origami_arm(),
        Robot::wrap_arm(),
    ] {
        for q in limit_corners(&robot) {
            round_trip(&robot, &q).unwrap();
        }
    }
}

#[test]
fn chord_model_matches_the_trigonometric_form() {
    // Eq. 2.4 as printed (n = 1): l1 = 2n sin(κs/2n)(1/κ − r sin φ), etc.
    let sec = Section::origami_gen2();
    let map = TendonMap::new(&sec);
    let (s, k, phi, r, n): (f64, f64, f64, f64, f64) = (0.15, 6.0, 0.4, sec.tendon_radius, 1.0);
    let f = 2.0 * n * (k * s / (2.0 * n)).sin();
    let expect = [
        f * (1.0 / k - r * phi.sin()),
        f * (1.0 / k + r * (std::f64::consts::FRAC_PI_3 + phi).sin()),
        f * (1.0 / k - r * (std::f64::consts::FRAC_PI_6 + phi).cos()),
    ];
    let got = map.lengths(&ArcParams::new(s, k, phi));
    for (a, b) in got.iter().zip(&expect) {
        assert!((a - b).abs() < 1e-16, "{a} vs {b}");
    }
}

#[test]
fn chords_converge_to_continuous_routing() {
    let arc = ArcParams::new(0.15, 8.0, 1.1);
    let mut sec = Section::origami_gen2();
    sec.routing = Routing::Continuous;
    let cont = TendonMap::new(&sec).lengths(&arc);
    sec.routing = Routing::Disks { count: 1000 };
    let disks = TendonMap::new(&sec).lengths(&arc);
    for (a, b) in cont.iter().zip(&disks) {
        // l_disks / l_cont = sinc(θ/2n) = 1 − θ²/24n² + O(θ⁴/n⁴): 6e-8 at θ = 1.2, n = 1000.
        let expect = 1.2f64.powi(2) / (24.0 * 1000f64.powi(2));
        let rel = (a - b) / a;
        assert!(
            (rel - expect).abs() < 1e-3 * expect,
            "{rel:e} vs {expect:e}"
        );
    }
}

#[test]
fn arbitrary_hole_angles_invert_in_closed_form() {
    let mut sec = Section::origami_gen2();
    sec.tendon_angles = [0.1, 1.3, 4.0];
    sec.routing = Routing::Disks { count: 3 };
    let robot = Robot::from_sections(vec![sec]).unwrap();
    let q = [ArcParams::new(0.13, 9.0, -2.0)];
    round_trip(&robot, &q).unwrap();
}

#[test]
fn impossible_tendon_lengths_are_refused() {
    let robot = Robot::origami_gen2();
    let err = |l: [f64; 3]| robot.config_from_tendons(&[l]).unwrap_err();
    assert!(matches!(
        err([0.1, f64::NAN, 0.1]),
        KinematicsError::NonFinite { quantity: "l2", .. }
    ));
    assert!(matches!(
        err([0.1, -0.01, 0.1]),
        KinematicsError::UnreachableTendons {
            reason: TendonIssue::NonPositive,
            ..
        }
    ));
    // One chord of radius r spans at most a difference of 2 × (3/2) r between tendons.
    assert!(matches!(
        err([0.30, 0.01, 0.01]),
        KinematicsError::UnreachableTendons {
            reason: TendonIssue::BeyondChordModel,
            ..
        }
    ));
    // Invertible but beyond the bend limit: check_tendons says which bound.
    let sec = &robot.sections()[0];
    let over = ArcParams::from_bend_angle(0.17, sec.bend_max * 1.01, 0.0);
    let l = robot.tendon_lengths(&[over]).unwrap();
    assert!(robot.config_from_tendons(&l).is_ok());
    assert!(matches!(
        robot.check_tendons(&l),
        Err(KinematicsError::OutOfLimits {
            bound: cc_kinematics::Bound::BendMax,
            ..
        })
    ));
    assert!(matches!(
        robot.config_from_tendons(&[[0.1; 3], [0.1; 3]]),
        Err(KinematicsError::SectionCount { .. })
    ));
}
