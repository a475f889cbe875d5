//! Inverse statics: the arc model's tension sensitivity against central differences, and
//! `solve_tensions` against the forward models it inverts.

use cc_kinematics::math::pose_distance;
use cc_kinematics::{Real, Vec3};
use cc_mechanics::{
    ArcSettings, ElasticRobot, InverseSettings, InverseStatus, InverseTarget, LoadCase,
    PointWrench, StaticsModel, solve_arcs, solve_tensions,
};

fn tip_force() -> PointWrench {
    PointWrench::at_tip(Vec3::new(0.1, 0.05, -0.1), Vec3::zeros())
}

/// `∂(tip)/∂τ` of the arc model against central differences of `solve_arcs`. The forward
/// solves stop at a scaled residual of 1e-13 here, which moves the tip by about 1e-13 of
/// the 0.4 m length: with h = 1e-3 N the differences carry ~4e-11 m/N of that noise. The
/// truncation error is h²/6 |∂³tip/∂τ³| ≲ 1e-6 · 0.4 m / (1 N)³ / 6 ≈ 7e-8 m/N at tensions
/// of order 1 N. Both are below 1e-5 of the sensitivity's scale (≳ 1e-2 m/N), which any
/// wrong term (a sign, a missing load) exceeds by orders of magnitude.
#[test]
fn arc_tension_sensitivity_matches_central_differences() {
    let robot = ElasticRobot::tdcr_benchmark();
    let settings = ArcSettings {
        tolerance: 1e-13,
        ..ArcSettings::default()
    };
    let tau = [2.0, 0.5, 1.0, 0.3, 1.5, 0.2];
    let case = |t: &[Real]| LoadCase::tensions(t).with_wrench(tip_force());
    let sol = solve_arcs(&robot, &case(&tau), &settings, None).unwrap();
    assert!(sol.converged());
    let s = sol.tension_sensitivity(&robot, &case(&tau)).unwrap();
    let scale = s.amax();
    assert!(scale > 1e-2, "{scale}");
    let h = 1e-3;
    for i in 0..tau.len() {
        let mut plus = tau;
        plus[i] += h;
        let mut minus = tau;
        minus[i] -= h;
        let p = solve_arcs(&robot, &case(&plus), &settings, Some(&sol)).unwrap();
        let m = solve_arcs(&robot, &case(&minus), &settings, Some(&sol)).unwrap();
        assert!(p.converged() && m.converged());
        let dp = (p.tip.translation.vector - m.tip.translation.vector) / (2.0 * h);
        let dr = cc_kinematics::math::rotation_log(&(p.tip.rotation * m.tip.rotation.inverse()))
            / (2.0 * h);
        for r in 0..3 {
            assert!(
                (dp[r] - s[(r, i)]).abs() < 1e-5 * scale,
                "tendon {i} row {r}"
            );
            assert!(
                (dr[r] - s[(r + 3, i)]).abs() < 1e-5 * scale,
                "tendon {i} row {}",
                r + 3
            );
        }
    }
}

/// For both models: the tensions found put the tip at the target, checked by a separate
/// forward solve at those tensions; the target is the tip of known tensions under the same
/// load, so it is reachable. The Cosserat solves use a fixed grid (64 RK4 steps per
/// section): with the adaptive grid the tip moves by up to the integration tolerance
/// (1e-5 of the length, 4 µm) when a warm solve refines its grid, more than the 1 µm asked.
#[test]
fn found_tensions_reach_the_target_in_both_models() {
    let robot = ElasticRobot::tdcr_benchmark();
    let truth = [2.0, 0.0, 1.0, 0.0, 1.5, 0.5];
    for model in [StaticsModel::Cosserat, StaticsModel::Arc] {
        let settings = InverseSettings {
            model,
            cosserat: cc_mechanics::CosseratSettings {
                fixed_steps: Some(64),
                ..Default::default()
            },
            ..InverseSettings::default()
        };
        let loads = LoadCase::default().with_wrench(tip_force());
        let forward = |t: &[Real]| {
            let case = LoadCase {
                tensions: t.to_vec(),
                ..loads.clone()
            };
            match model {
                StaticsModel::Cosserat => {
                    let s = cc_mechanics::solve_cosserat(&robot, &case, &settings.cosserat, None)
                        .unwrap();
                    assert!(s.converged());
                    s.tip
                }
                StaticsModel::Arc => {
                    let s = solve_arcs(&robot, &case, &settings.arc, None).unwrap();
                    assert!(s.converged());
                    s.tip
                }
            }
        };
        let target = InverseTarget::pose(forward(&truth));
        let sol = solve_tensions(&robot, &target, &loads, &settings).unwrap();
        assert_eq!(
            sol.status,
            InverseStatus::Converged,
            "{model:?} {} {} {:?} its {} solves {}",
            sol.position_error,
            sol.orientation_error,
            sol.tensions,
            sol.iterations,
            sol.forward_solves
        );
        assert!(sol.tensions.iter().all(|t| *t >= 0.0));
        // Independent check: a cold forward solve at the returned tensions. Its tip differs
        // from the inverse's warm-started one by the forward solves' own error (≪ 1e-9 m).
        let (dp, dr) = pose_distance(&forward(&sol.tensions), &target.pose);
        assert!(
            dp <= settings.position_tolerance + 1e-9 && dr <= settings.orientation_tolerance + 1e-9,
            "{model:?}: {dp} m, {dr} rad"
        );
        assert_eq!(sol.config.len(), robot.section_count());
        assert_eq!(sol.tendon_lengths.len(), robot.tendon_count());
    }
}

/// A position-only target: three equations, six tensions; the arc model reaches it.
#[test]
fn a_position_only_target_is_reached() {
    let robot = ElasticRobot::tdcr_benchmark();
    let settings = InverseSettings {
        model: StaticsModel::Arc,
        ..InverseSettings::default()
    };
    let truth = LoadCase::tensions(&[0.0, 1.0, 0.0, 2.0, 0.0, 0.0]);
    let tip = solve_arcs(&robot, &truth, &settings.arc, None).unwrap().tip;
    let p = tip.translation.vector;
    let target = InverseTarget::position([p.x, p.y, p.z]);
    let sol = solve_tensions(&robot, &target, &LoadCase::default(), &settings).unwrap();
    assert_eq!(sol.status, InverseStatus::Converged);
    assert!(sol.position_error <= settings.position_tolerance);
    assert_eq!(sol.orientation_error, 0.0);
}

/// A target the tendons cannot reach (beside the base, where the backbone would have to
/// fold back on itself) ends with a status that says so and a finite best iterate, never
/// `converged`.
#[test]
fn an_unreachable_target_says_so() {
    let robot = ElasticRobot::tdcr_benchmark();
    for model in [StaticsModel::Cosserat, StaticsModel::Arc] {
        let settings = InverseSettings {
            model,
            max_iterations: 20,
            ..InverseSettings::default()
        };
        let target = InverseTarget::position([0.3, 0.0, -0.3]);
        let sol = solve_tensions(&robot, &target, &LoadCase::default(), &settings).unwrap();
        assert_ne!(sol.status, InverseStatus::Converged, "{model:?}");
        assert!(sol.position_error > 0.1);
        assert!(sol.tensions.iter().all(|t| t.is_finite() && *t >= 0.0));
    }
}

#[test]
fn bad_input_is_an_error_naming_it() {
    let robot = ElasticRobot::tdcr_benchmark();
    let s = InverseSettings::default();
    let nan = InverseTarget::position([Real::NAN, 0.0, 0.3]);
    let e = solve_tensions(&robot, &nan, &LoadCase::default(), &s).unwrap_err();
    assert!(e.to_string().contains("target"), "{e}");
    let ok = InverseTarget::position([0.0, 0.0, 0.3]);
    let negative = LoadCase::tensions(&[-1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let e = solve_tensions(&robot, &ok, &negative, &s).unwrap_err();
    assert!(e.to_string().contains("tensions"), "{e}");
    let zero = InverseSettings {
        max_iterations: 0,
        ..InverseSettings::default()
    };
    let e = solve_tensions(&robot, &ok, &LoadCase::default(), &zero).unwrap_err();
    assert!(e.to_string().contains("max_iterations"), "{e}");
}
