//! Model 2 (constant-curvature arcs): derivatives, exact cases, and where it matches model 1.

use cc_kinematics::{ExpCoords, Real, Vec3};
use cc_mechanics::{
    ArcSettings, CosseratSettings, ElasticRobot, LoadCase, PointMass, PointWrench, arc_residual,
    solve_arcs, solve_cosserat,
};
use proptest::prelude::*;

fn config(n: usize) -> impl Strategy<Value = Vec<ExpCoords>> {
    // Lengths near the modules', bends through straight (u = v = 0 on purpose) up to 1.5 rad.
    proptest::collection::vec(
        (
            0.08..0.2,
            prop_oneof![1 => Just(0.0), 1 => -1e-6..1e-6, 4 => -1.5..1.5],
            -1.5..1.5,
        )
            .prop_map(|(s, u, v)| ExpCoords::new(s, u, v)),
        n,
    )
}

fn arm_loads(t: &[Real], f: [Real; 3], m: [Real; 3], off: [Real; 3]) -> LoadCase {
    LoadCase::tensions(t)
        .with_gravity(Vec3::new(0.0, -9.81, -3.0))
        .with_mass(PointMass::at_tip(0.3))
        .with_wrench(PointWrench::at_tip(Vec3::from(f), Vec3::from(m)).with_offset(Vec3::from(off)))
        .with_wrench(
            PointWrench::along(1, 0.07, Vec3::new(0.5, 0.0, -1.0), Vec3::zeros())
                .with_offset(Vec3::new(0.0, 0.03, 0.0)),
        )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// Without point moments every load has a potential: the residual is its gradient.
    /// Central differences with h = 1e-7 (m and rad): truncation h² |V'''| ≲ 1e-14 · 1e3,
    /// rounding ε |V| / h ≈ 2e-16 · 10 / 1e-7 = 2e-8 (N, N m); compared at 1e-6 of the
    /// residual's scale plus 1e-7.
    #[test]
    fn residual_is_the_gradient_of_the_potential(
        q in config(3),
        t in proptest::collection::vec(0.0..8.0, 9),
        f in [-3.0..3.0, -3.0..3.0, -3.0..3.0],
        off in [-0.05..0.05, -0.05..0.05, 0.0..0.05],
    ) {
        let robot = ElasticRobot::origami_arm();
        let loads = arm_loads(&t, f, [0.0; 3], off);
        let at = arc_residual(&robot, &loads, &q).expect("valid");
        let h = 1e-7;
        let scale = at.residual.amax().max(1.0);
        for i in 0..9 {
            let mut qp = q.clone();
            let mut qm = q.clone();
            bump(&mut qp, i, h);
            bump(&mut qm, i, -h);
            let vp = arc_residual(&robot, &loads, &qp).expect("valid").potential;
            let vm = arc_residual(&robot, &loads, &qm).expect("valid").potential;
            let fd = (vp - vm) / (2.0 * h);
            prop_assert!((fd - at.residual[i]).abs() < 1e-6 * scale + 1e-7, "{}: {} vs {}", i, fd, at.residual[i]);
        }
    }

    /// The exact Jacobian (point moments included, so not symmetric) against central
    /// differences of the residual: h = 1e-6, truncation h² |r'''| ≲ 1e-12 · 1e3 and rounding
    /// ε |r| / h ≈ 2e-16 · 100 / 1e-6 = 2e-8; compared at 1e-6 of the scale plus 1e-6.
    #[test]
    fn jacobian_matches_central_differences(
        q in config(3),
        t in proptest::collection::vec(0.0..8.0, 9),
        f in [-3.0..3.0, -3.0..3.0, -3.0..3.0],
        m in [-0.3..0.3, -0.3..0.3, -0.3..0.3],
        off in [-0.05..0.05, -0.05..0.05, 0.0..0.05],
    ) {
        let robot = ElasticRobot::origami_arm();
        let loads = arm_loads(&t, f, m, off);
        let at = arc_residual(&robot, &loads, &q).expect("valid");
        let h = 1e-6;
        let scale = at.jacobian.amax().max(1.0);
        for j in 0..9 {
            let mut qp = q.clone();
            let mut qm = q.clone();
            bump(&mut qp, j, h);
            bump(&mut qm, j, -h);
            let rp = arc_residual(&robot, &loads, &qp).expect("valid").residual;
            let rm = arc_residual(&robot, &loads, &qm).expect("valid").residual;
            let fd = (rp - rm) / (2.0 * h);
            for i in 0..9 {
                prop_assert!((fd[i] - at.jacobian[(i, j)]).abs() < 1e-6 * scale + 1e-6,
                    "({}, {}): {} vs {}", i, j, fd[i], at.jacobian[(i, j)]);
            }
        }
    }

    /// Solutions satisfy the equations they solve.
    #[test]
    fn solutions_zero_the_residual(t in proptest::collection::vec(0.0..6.0, 9), f in [-1.0..1.0, -1.0..1.0, -1.0..1.0]) {
        let robot = ElasticRobot::origami_arm();
        let loads = arm_loads(&t, f, [0.0; 3], [0.0; 3]);
        let sol = solve_arcs(&robot, &loads, &ArcSettings::default(), None).expect("valid");
        prop_assert!(sol.converged(), "{:?}", sol.status);
        let at = arc_residual(&robot, &loads, &sol.config).expect("valid");
        // Scaled by the elastic diagonal (≥ 0.2 N m / 0.18 m and 47 N / 0.18 m): within tolerance.
        prop_assert!(at.residual.amax() < 1e-10 * 261.25 * 0.18);
        let tip = robot_tip(&robot, &sol.config);
        let (dp, dr) = cc_kinematics::math::pose_distance(&tip, &sol.tip);
        prop_assert!(dp < 1e-14 && dr < 1e-13);
    }
}

/// The kinematic tip of arcs on the elastic robot's connectors.
fn robot_tip(robot: &ElasticRobot, q: &[ExpCoords]) -> cc_kinematics::Pose {
    let mut acc = *robot.base();
    for (e, sec) in q.iter().zip(robot.sections()) {
        acc = acc * e.transform() * sec.connector;
    }
    acc
}

fn bump(q: &mut [ExpCoords], i: usize, h: Real) {
    let e = &mut q[i / 3];
    match i % 3 {
        0 => e.length += h,
        1 => e.u += h,
        _ => e.v += h,
    }
}

#[test]
fn tendon_only_arcs_are_exact_and_agree_with_the_cosserat_model() {
    // One tendon per section: the Cosserat shape is exactly constant curvature per section
    // (zero total wrench); the reduced model has no shear, which the Cosserat one shows only
    // through the tendons' compression of the shear-free arc (none here): equal to the
    // integration error.
    let robot = ElasticRobot::origami_arm();
    let t = [4.0, 0.0, 0.0, 0.0, 6.0, 0.0, 0.0, 0.0, 3.0];
    let loads = LoadCase::tensions(&t);
    let a = solve_arcs(&robot, &loads, &ArcSettings::default(), None).expect("valid");
    let c = solve_cosserat(
        &robot,
        &loads,
        &CosseratSettings {
            integration_tolerance: 1e-10,
            ..Default::default()
        },
        None,
    )
    .expect("valid");
    assert!(a.converged() && c.converged());
    assert_eq!(a.iterations, 0, "the tendon-only start is the solution");
    let (dp, dr) = cc_kinematics::math::pose_distance(&a.tip, &c.tip);
    assert!(dp < 1e-9 && dr < 1e-8, "{dp} m {dr} rad");
    for (x, y) in a.tendon_lengths.iter().zip(&c.tendon_lengths) {
        assert!((x - y).abs() < 1e-9);
    }
}

/// Tip error of model 2 against model 1 (% of length) for a load on a robot.
fn gap(robot: &ElasticRobot, loads: &LoadCase) -> Real {
    let c = solve_cosserat(robot, loads, &CosseratSettings::default(), None).expect("valid");
    let a = solve_arcs(robot, loads, &ArcSettings::default(), None).expect("valid");
    assert!(
        c.converged() && a.converged(),
        "{:?} {:?}",
        c.status,
        a.status
    );
    (c.tip.translation.vector - a.tip.translation.vector).norm() / robot.length() * 100.0
}

/// Where the constant-curvature model matches the Cosserat rod and where it does not: the
/// table of the crate docs, measured. Exact without external loads (both are arcs); a
/// lateral tip force bends a section more at its base than at its tip, which one arc per
/// section cannot follow: on the benchmark robot (P L²/EI = 16 P with P in N) 0.3 % of the
/// length at 0.01 N, 2 % at 0.1 N, 4–5 % at 0.5 N; gravity on the horizontal origami arm
/// costs 1.5 % with no payload and 3 % with 0.5 kg.
#[test]
fn where_the_reduced_model_matches_the_cosserat_model() {
    let tdcr = ElasticRobot::tdcr_benchmark();
    let tensions = [2.0, 0.0, 1.0, 0.0, 1.5, 0.0];
    let lateral = |f: Real| {
        LoadCase::tensions(&tensions)
            .with_wrench(PointWrench::at_tip(Vec3::new(f, 0.0, 0.0), Vec3::zeros()))
    };
    let forces = [0.0, 0.01, 0.03, 0.1, 0.3, 0.5];
    let row: Vec<Real> = forces.iter().map(|&f| gap(&tdcr, &lateral(f))).collect();
    eprintln!(
        "tdcr-benchmark, lateral tip force {forces:?} N: model 2 − model 1 = {row:.2?} % of length"
    );
    // Both are arcs without external load; model 1's integration error (≤ 1e-5 L by default,
    // an estimate within a factor of a few) is all that separates them: 0.001 % of L.
    assert!(row[0] < 3e-3, "{}", row[0]);
    assert!(row.windows(2).all(|w| w[1] > w[0]), "grows with the load");
    assert!(row[1] < 0.5 && (1.0..4.0).contains(&row[3]) && row[5] < 6.0);
    let arm = ElasticRobot::origami_arm()
        .with_base(cc_kinematics::Pose::from_parts(
            Vec3::zeros().into(),
            cc_kinematics::nalgebra::Rotation3::from_axis_angle(
                &Vec3::y_axis(),
                std::f64::consts::FRAC_PI_2,
            ),
        ))
        .expect("a rotation");
    let t = [6.0, 3.0, 3.0, 4.0, 2.0, 2.0, 2.0, 1.0, 1.0];
    let payloads = [0.0, 0.1, 0.2, 0.5];
    let row: Vec<Real> = payloads
        .iter()
        .map(|&m| {
            gap(
                &arm,
                &LoadCase::tensions(&t)
                    .with_gravity(LoadCase::earth_gravity())
                    .with_mass(PointMass::at_tip(m)),
            )
        })
        .collect();
    eprintln!(
        "origami-arm horizontal, payload {payloads:?} kg: model 2 − model 1 = {row:.2?} % of length"
    );
    assert!(row[0] > 1.0 && row[3] > row[0] && row[3] < 5.0);
}

/// Warm solves along a smooth tension trajectory (Broyden from the previous solution's
/// Jacobian, see `solve_arcs`) reach the equilibrium a cold solve finds: both stop at a
/// stiffness-scaled residual of 1e-10, which moves each coordinate by about that fraction of
/// its elastic range, so the tips agree to ~1e-10 of the 0.4 m length; 1e-9 m leaves room
/// for the load's stiffening (a factor of a few). And they converge in one step.
#[test]
fn warm_arc_solves_along_a_trajectory_match_cold_solves() {
    let robot = ElasticRobot::tdcr_benchmark();
    let settings = ArcSettings::default();
    let at = |k: usize| {
        let t = std::f64::consts::TAU * k as Real / 1000.0;
        LoadCase::tensions(&[2.5 + 2.5 * t.sin(), 1.0 + t.cos(), 0.0, 0.5, 0.0, 1.5]).with_wrench(
            PointWrench::at_tip(Vec3::new(0.2, 0.0, -0.1), Vec3::zeros()),
        )
    };
    let mut prev = solve_arcs(&robot, &at(0), &settings, None).expect("valid");
    let mut iterations = Vec::new();
    for k in 1..200 {
        let warm = solve_arcs(&robot, &at(k), &settings, Some(&prev)).expect("valid");
        assert!(warm.converged(), "step {k}: {:?}", warm.status);
        iterations.push(warm.iterations);
        if k % 20 == 0 {
            let cold = solve_arcs(&robot, &at(k), &settings, None).expect("valid");
            let d = (warm.tip.translation.vector - cold.tip.translation.vector).norm();
            assert!(d < 1e-9, "step {k}: {d} m");
        }
        prev = warm;
    }
    iterations.sort_unstable();
    assert!(iterations[iterations.len() / 2] <= 1, "{iterations:?}");
}
