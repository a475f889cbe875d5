//! Property tests: the exact shooting Jacobian against central differences, and every solution
//! against the forward model it solves.

use cc_kinematics::{Real, Vec3};
use cc_mechanics::presets::benchmark_trajectory;
use cc_mechanics::{
    CosseratSettings, ElasticRobot, LoadCase, PointWrench, TendonRoute, shooting_residual,
    solve_cosserat,
};
use proptest::prelude::*;

/// The benchmark robot, its tendons optionally helical (up to a quarter turn over 0.4 m).
fn robot(helix: Real) -> ElasticRobot {
    let b = ElasticRobot::tdcr_benchmark();
    let mut d = b.description().clone();
    for t in &mut d.tendons {
        t.angle_rate = helix;
    }
    d.tendons.push(TendonRoute {
        angle_rate: -helix,
        ..TendonRoute::straight(0.006, 0.3, 1, 1)
    });
    ElasticRobot::new(d).expect("valid")
}

fn loads() -> impl Strategy<Value = (Vec<Real>, [Real; 3], [Real; 3])> {
    (
        proptest::collection::vec(prop_oneof![1 => Just(0.0), 3 => 0.0..5.0], 7),
        [-0.3..0.3, -0.3..0.3, -0.3..0.3],
        [-0.01..0.01, -0.01..0.01, -0.01..0.01],
    )
}

fn case(t: &[Real], f: [Real; 3], m: [Real; 3]) -> LoadCase {
    LoadCase::tensions(t).with_wrench(PointWrench::at_tip(Vec3::from(f), Vec3::from(m)))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// `∂m(L⁺)/∂m(0)` from the variational equations against central differences of the same
    /// discrete map. In rotation-scaled units (`y L/EI`, rad) the step is h = 4e-5 rad: the
    /// truncation error is h²/6 |r'''| ≲ 1e-9 for residuals whose third derivative is O(1)
    /// there, the rounding error ε |r| / h ≈ 1e-16 · 10 / 4e-5 ≈ 3e-11; 1e-6 of the
    /// Jacobian's scale is far above both and far below any wrong term (≥ 1e-3 relative).
    #[test]
    fn shooting_jacobian_matches_central_differences(
        (t, f, m) in loads(),
        y in [-0.03..0.03, -0.03..0.03, -0.01..0.01],
        helix in prop_oneof![Just(0.0), -4.0..4.0],
    ) {
        let robot = robot(helix);
        let loads = case(&t, f, m);
        let steps = [10, 8];
        let y = Vec3::from(y);
        let Some(exact) = shooting_residual(&robot, &loads, &steps, &y).expect("valid") else {
            return Ok(());
        };
        let h = 1e-6; // N m: 4e-5 rad-equivalent with L / EI ≈ 39 (N m)⁻¹
        let scale = exact.jacobian.amax().max(1.0);
        for c in 0..3 {
            let mut e = Vec3::zeros();
            e[c] = h;
            let plus = shooting_residual(&robot, &loads, &steps, &(y + e)).expect("valid");
            let minus = shooting_residual(&robot, &loads, &steps, &(y - e)).expect("valid");
            let (Some(p), Some(mi)) = (plus, minus) else { continue };
            let fd = (p.residual - mi.residual) / (2.0 * h);
            let col = exact.jacobian.column(c);
            prop_assert!((fd - col).amax() < 1e-6 * scale, "column {}: {} vs {}", c, fd, col);
            let fdp = (p.tip.translation.vector - mi.tip.translation.vector) / (2.0 * h);
            let colp = exact.tip_jacobian.column(c);
            prop_assert!((fdp - colp).amax() < 1e-6 * colp.amax().max(1.0), "tip column {}", c);
        }
    }

    /// Every converged solution satisfies the boundary conditions of the forward model it
    /// solves: shot again from its base moment on its grid, the tip moment residual is within
    /// the tolerance and the tip is the one reported; the base frame is the clamp; the
    /// internal wrench at the tip is the tip load.
    #[test]
    fn solutions_satisfy_the_forward_model((t, f, m) in loads(), helix in prop_oneof![Just(0.0), -4.0..4.0]) {
        let robot = robot(helix);
        let loads = case(&t, f, m);
        let settings = CosseratSettings::default();
        let sol = solve_cosserat(&robot, &loads, &settings, None).expect("valid");
        if !sol.converged() {
            // Not every load of this range converges (a helical routing at 4.2 N ended at the
            // iteration limit after 374 iterations; its seed is in the regression file). What
            // the solver promises then: a status that says so, with a finite best iterate whose
            // residual is above the tolerance.
            prop_assert!(sol.residual > settings.tolerance, "{:?} with residual {}", sol.status, sol.residual);
            prop_assert!(sol.tip.translation.vector.iter().all(|v| v.is_finite()));
            return Ok(());
        }
        let shot = shooting_residual(&robot, &loads, &sol.steps, &sol.base_moment).expect("valid").expect("finite");
        let scaled = shot.residual.norm() * robot.length() / 0.010_18;
        prop_assert!(scaled <= settings.tolerance, "residual {}", scaled);
        let (dp, dr) = cc_kinematics::math::pose_distance(&shot.tip, &sol.tip);
        // The re-shot strain solves stop at a predicted error of 1e-10 max(1, |z|) (below), so
        // the tips may differ by about L (1 + L) · 1e-10 · 10 ≈ 6e-10 (m, rad) on the 0.4 m robot.
        prop_assert!(dp < 1e-9 && dr < 1e-9, "{} {}", dp, dr);
        let ends = sol.backbone(&robot, &loads, &[(0, 0.0), (1, 0.2)]).expect("on the rod");
        let (bp, br) = cc_kinematics::math::pose_distance(&ends[0].pose, robot.base());
        prop_assert!(bp == 0.0 && br < 1e-15);
        prop_assert!((ends[1].force - Vec3::from(f)).amax() < 1e-14);
        // The backbone re-integrates the rod with its own strain solves, which stop at a
        // predicted strain error of 1e-10 1/m (|z| ≲ 1 here): the tip moment may differ from
        // the shot's by EI · 1e-10 ≈ 1e-12 N m on top of the residual tolerance (a draw at the
        // tolerance's edge differed by 2.7e-14).
        let moment_bound = settings.tolerance * 0.010_18 / robot.length() + 0.010_18 * 1e-10;
        let dm = (ends[1].moment - Vec3::from(m)).norm();
        prop_assert!(dm <= moment_bound, "tip moment off by {:e} N m, bound {:e}", dm, moment_bound);
        // Re-integrated on the same grid; every strain solve stops once its predicted error is
        // below 1e-10 max(1, |z|∞) (|u| ≲ 10/m here), so positions differ by at most about
        // L (1 + L) · 1e-10 · 10 ≈ 6e-10 m on the 0.4 m robot.
        prop_assert!((ends[1].pose.translation.vector - sol.tip.translation.vector).norm() < 1e-9);
    }
}

/// Warm steps (quasi-Newton from the previous solution, see `solve_cosserat`) return
/// equilibria of the forward model: every step converges, its base moment shot again on its
/// grid meets the tolerance, and it agrees with a cold solve to the integration error. And
/// they are cheap: the median step takes two shots (one guess, one corrected and verified).
#[test]
fn warm_steps_along_a_trajectory_are_equilibria_and_take_two_shots() {
    let robot = ElasticRobot::tdcr_benchmark();
    let settings = CosseratSettings::default();
    let mut prev =
        solve_cosserat(&robot, &benchmark_trajectory(0), &settings, None).expect("valid");
    let mut shots = Vec::new();
    for k in 1..300 {
        let loads = benchmark_trajectory(k);
        let sol = solve_cosserat(&robot, &loads, &settings, Some(&prev)).expect("valid");
        assert!(sol.converged(), "step {k}: {:?}", sol.status);
        shots.push(sol.shots);
        let shot = shooting_residual(&robot, &loads, &sol.steps, &sol.base_moment)
            .expect("valid")
            .expect("finite");
        // EI_min = 0.01018 N m² (tdcr-benchmark); strain-solve errors (≤ 1e-10 relative) move
        // the residual by far less than the tolerance.
        let scaled = shot.residual.norm() * robot.length() / 0.010_18;
        assert!(
            scaled <= 1.01 * settings.tolerance,
            "step {k}: residual {scaled}"
        );
        if k % 50 == 0 {
            let cold = solve_cosserat(&robot, &loads, &settings, None).expect("valid");
            // Both tips are within their integration error (estimated to within a factor of
            // a few, see the cosserat module docs: ≤ 3 × integration_tolerance × L each).
            let bound = 6.0 * settings.integration_tolerance * robot.length();
            let d = (cold.tip.translation.vector - sol.tip.translation.vector).norm();
            assert!(d < bound, "step {k}: warm and cold tips {d} m apart");
        }
        prev = sol;
    }
    shots.sort_unstable();
    assert!(
        shots[shots.len() / 2] <= 2,
        "median shots {}",
        shots[shots.len() / 2]
    );
}
