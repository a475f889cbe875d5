//! Random finite inputs never give non-finite outputs without an error: the forward map, the
//! tendon lengths, every Jacobian and the tendon inverse, for any configuration a robot
//! accepts, on robots whose connectors and base lie anywhere within the description's
//! bounds ([`MAX_LENGTH`]); and any finite configuration or tendon set is either refused or
//! mapped to finite numbers.

use cc_kinematics::description::MAX_LENGTH;
use cc_kinematics::nalgebra::{Matrix6xX, Vector3};
use cc_kinematics::proptest::{any_robot_and_config, preset};
use cc_kinematics::{ArcParams, Coordinates, Expansion, Pose, Real, Robot};
use proptest::prelude::*;

fn finite_pose(p: &Pose) -> bool {
    p.translation.vector.iter().all(|v| v.is_finite())
        && p.rotation.matrix().iter().all(|v| v.is_finite())
}

/// Every output of the maps at `q` is finite; `q` must be accepted.
fn finite_everywhere(robot: &Robot, q: &[ArcParams]) -> Result<(), TestCaseError> {
    let fail = |e: &dyn std::fmt::Display| TestCaseError::fail(e.to_string());
    let fwd = robot.forward(q).map_err(|e| fail(&e))?;
    prop_assert!(finite_pose(&fwd.tip), "tip {:?}", fwd.tip);
    for p in fwd.tip_plates.iter().chain(&fwd.section_bases) {
        prop_assert!(finite_pose(p), "frame {p:?}");
    }
    let l = robot.tendon_lengths(q).map_err(|e| fail(&e))?;
    prop_assert!(l.iter().flatten().all(|v| v.is_finite()), "tendons {l:?}");
    let mut j = Matrix6xX::zeros(robot.dof());
    for wrt in [
        Coordinates::Arc,
        Coordinates::Exponential,
        Coordinates::Tendon,
    ] {
        for expansion in [Expansion::Exact, Expansion::Taylor { degree: 7 }] {
            robot
                .jacobian_into(q, wrt, expansion, &mut j)
                .map_err(|e| fail(&e))?;
            prop_assert!(
                j.iter().all(|v| v.is_finite()),
                "{wrt:?} {expansion:?}: {j}"
            );
        }
    }
    Ok(())
}

/// A finite number of any magnitude: tiny, ordinary and huge, either sign.
fn any_finite() -> impl Strategy<Value = Real> {
    prop_oneof![
        -1.0..1.0,
        -100.0..100.0,
        (-308.0..308.0_f64).prop_map(|e| 10f64.powf(e)),
        (-308.0..308.0_f64).prop_map(|e| -(10f64.powf(e))),
        Just(0.0),
        Just(Real::MAX),
        Just(Real::MIN),
    ]
}

proptest! {
    #[test]
    fn accepted_configurations_map_to_finite_numbers(
        (robot, q) in any_robot_and_config(4),
        offsets in prop::collection::vec(prop::array::uniform3(-MAX_LENGTH..=MAX_LENGTH), 5),
    ) {
        // Connectors and base anywhere within the bound (a kilometre).
        let mut d = robot.description().clone();
        d.base.translation.vector = Vector3::from(offsets[4]);
        for (s, o) in d.sections.iter_mut().zip(&offsets) {
            s.connector.translation.vector = Vector3::from(*o);
        }
        let robot = Robot::new(d).unwrap();
        finite_everywhere(&robot, &q)?;
    }

    #[test]
    fn finite_configurations_are_refused_or_finite(
        robot in preset(),
        values in prop::collection::vec(any_finite(), 3 * 5),
    ) {
        let q: Vec<ArcParams> = values
            .chunks(3)
            .take(robot.sections().len())
            .map(|v| ArcParams::new(v[0], v[1], v[2]))
            .collect();
        if robot.check_limits(&q).is_ok() {
            finite_everywhere(&robot, &q)?;
        }
    }

    #[test]
    fn finite_tendon_lengths_are_refused_or_finite(
        robot in preset(),
        values in prop::collection::vec(any_finite(), 3 * 5),
    ) {
        let l: Vec<[Real; 3]> = values
            .chunks(3)
            .take(robot.sections().len())
            .map(|v| [v[0], v[1], v[2]])
            .collect();
        if let Ok(q) = robot.check_tendons(&l) {
            let arcs: Vec<ArcParams> = q.iter().map(|e| e.to_arc()).collect();
            prop_assert!(
                arcs.iter().all(|a| a.length.is_finite() && a.curvature.is_finite() && a.bend_direction.is_finite()),
                "{arcs:?}"
            );
            finite_everywhere(&robot, &arcs)?;
        }
    }
}

#[test]
fn a_description_beyond_the_length_bound_is_refused() {
    let mut d = Robot::origami_arm().description().clone();
    d.sections[1].connector.translation.vector.x = 1e308;
    let e = Robot::new(d).unwrap_err().to_string();
    assert!(e.contains("sections[1].connector.translation[0]"), "{e}");
    let mut d = Robot::origami_arm().description().clone();
    d.sections[0].tendon_radius = 1e308;
    let e = Robot::new(d).unwrap_err().to_string();
    assert!(e.contains("tendon_radius") && e.contains("1e308"), "{e}");
}
