//! Jacobians against central finite differences in all three coordinate sets, and rank at
//! the straight configuration.

use crate::common::{central_jacobian, flatten_exp, unflatten_exp};
use cc_kinematics::nalgebra::Matrix6xX;
use cc_kinematics::proptest::any_robot_and_config;
use cc_kinematics::{ArcParams, Coordinates, ExpCoords, Expansion, KinematicsError, Real, Robot};
use proptest::prelude::*;

/// Central differences with step h have truncation error h² |f'''| / 6 and rounding error
/// ε |f| / h. For poses of O(1 m) and O(1 rad), h = 1e-6 gives about 1e-10 of each; the
/// tolerance below is 100× that, relative to the column scale, and a wrong term (O(1e-3) or
/// more) still fails it.
const H: Real = 1e-6;

fn assert_close(
    exact: &Matrix6xX<Real>,
    numeric: &Matrix6xX<Real>,
    tol: Real,
) -> Result<(), TestCaseError> {
    for k in 0..exact.ncols() {
        let scale = exact
            .column(k)
            .norm()
            .max(numeric.column(k).norm())
            .max(1.0);
        let err = (exact.column(k) - numeric.column(k)).norm();
        prop_assert!(
            err <= tol * scale,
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
    fn exponential_jacobian_matches_finite_differences((robot, q) in any_robot_and_config(4)) {
        let e: Vec<ExpCoords> = q.iter().map(ArcParams::to_exp).collect();
        let exact = robot.jacobian(&e, Coordinates::Exponential).unwrap();
        let numeric = central_jacobian(&flatten_exp(&e), H, |x| robot.tip_pose(&unflatten_exp(x)).unwrap());
        assert_close(&exact, &numeric, 1e-8)?;
    }

    #[test]
    fn arc_jacobian_matches_finite_differences((robot, q) in any_robot_and_config(4)) {
        let exact = robot.jacobian(&q, Coordinates::Arc).unwrap();
        let x0: Vec<Real> = q.iter().flat_map(|a| [a.length, a.curvature, a.bend_direction]).collect();
        let numeric = central_jacobian(&x0, H, |x| {
            let q: Vec<ArcParams> = x.chunks(3).map(|c| ArcParams::new(c[0], c[1], c[2])).collect();
            robot.tip_pose(&q).unwrap()
        });
        assert_close(&exact, &numeric, 1e-8)?;
    }

    #[test]
    fn tendon_jacobian_matches_finite_differences((robot, q) in any_robot_and_config(4)) {
        let exact = robot.jacobian(&q, Coordinates::Tendon).unwrap();
        let l0: Vec<Real> = robot.tendon_lengths(&q).unwrap().into_iter().flatten().collect();
        // Tendon columns are O(1/r) ≈ 100 per metre: a smaller step keeps truncation in check.
        let numeric = central_jacobian(&l0, 1e-7, |x| {
            let l: Vec<[Real; 3]> = x.chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
            robot.tip_pose(&robot.config_from_tendons(&l).unwrap()).unwrap()
        });
        assert_close(&exact, &numeric, 1e-7)?;
    }

    #[test]
    fn taylor_degree_19_is_the_exact_jacobian_to_rounding((robot, q) in any_robot_and_config(3)) {
        // The omitted tail at degree 19 is below θ²⁰/21! ≈ 2e-12 for θ ≤ 2.5 rad.
        let exact = robot.jacobian(&q, Coordinates::Tendon).unwrap();
        let mut taylor = Matrix6xX::zeros(robot.dof());
        robot.jacobian_into(&q, Coordinates::Tendon, Expansion::Taylor { degree: 19 }, &mut taylor).unwrap();
        assert_close(&exact, &taylor, 1e-9)?;
    }
}

#[test]
fn straight_configurations_lose_no_rank_in_exponential_and_tendon_space() {
    let robot = Robot::origami_arm();
    let rank = |q: &[ArcParams], wrt| robot.jacobian(q, wrt).unwrap().svd(false, false).rank(1e-9);
    // One straight section among bent ones: full rank 6 in (s, u, v) and in tendon space,
    // and in (s, κ, φ) too, because the other sections supply the lost direction.
    let mixed = [
        ArcParams::new(0.12, 5.0, 0.0),
        ArcParams::straight(0.15),
        ArcParams::new(0.1, -8.0, 1.2),
    ];
    assert_eq!(rank(&mixed, Coordinates::Exponential), 6);
    assert_eq!(rank(&mixed, Coordinates::Tendon), 6);
    // The whole arm straight: rotation about the common axis is impossible for twist-free
    // sections (a true singularity), so rank 5 is the most any parameterisation can give.
    // (s, u, v) and tendons reach it; (s, κ, φ) drops to 3 because every φ column vanishes.
    let straight = vec![ArcParams::straight(0.13); 3];
    assert_eq!(rank(&straight, Coordinates::Exponential), 5);
    assert_eq!(rank(&straight, Coordinates::Tendon), 5);
    assert_eq!(rank(&straight, Coordinates::Arc), 3);
    let j = robot.jacobian(&straight, Coordinates::Arc).unwrap();
    for i in 0..3 {
        assert_eq!(j.column(3 * i + 2).norm(), 0.0);
    }
    // One straight section: rank 3 in (s, u, v) and tendons, 2 in (s, κ, φ).
    let one = Robot::origami_gen2();
    let q = [ArcParams::straight(0.1)];
    let rank1 = |wrt| one.jacobian(&q, wrt).unwrap().svd(false, false).rank(1e-9);
    assert_eq!(rank1(Coordinates::Exponential), 3);
    assert_eq!(rank1(Coordinates::Tendon), 3);
    assert_eq!(rank1(Coordinates::Arc), 2);
    // The fifth singular value does not collapse as the arm passes through straight.
    let sigma5 = |t: Real| {
        let q = vec![ArcParams::from_bend_angle(0.13, t, 0.3); 3];
        let mut sv = robot
            .jacobian(&q, Coordinates::Tendon)
            .unwrap()
            .svd(false, false)
            .singular_values;
        sv.as_mut_slice().sort_by(|a, b| b.total_cmp(a));
        sv[4]
    };
    let (a, b) = (sigma5(0.0), sigma5(1e-9));
    assert!(a > 1e-2 && (a - b).abs() < 1e-6 * a, "{a} {b}");
}

#[test]
fn jacobian_into_checks_its_buffer_and_degree() {
    let robot = Robot::origami_arm();
    let q = vec![ArcParams::straight(0.1); 3];
    let mut small = Matrix6xX::zeros(6);
    assert!(matches!(
        robot.jacobian_into(&q, Coordinates::Arc, Expansion::Exact, &mut small),
        Err(KinematicsError::BufferSize {
            expected: 9,
            got: 6
        })
    ));
    let mut out = Matrix6xX::zeros(9);
    assert!(matches!(
        robot.jacobian_into(
            &q,
            Coordinates::Arc,
            Expansion::Taylor { degree: 0 },
            &mut out
        ),
        Err(KinematicsError::InvalidSetting { .. })
    ));
    assert!(robot.jacobian(&q[..2], Coordinates::Arc).is_err());
}
