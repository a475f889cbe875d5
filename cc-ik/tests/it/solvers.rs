//! Single-target solves: converged solutions reproduce their targets inside the limits,
//! unreachable targets are never reported as converged, invalid input is refused.

use cc_ik::{
    Cost, DlsSettings, IkError, IkStatus, IkTarget, ReachSettings, Seeding, Space, SqpSettings,
    solve_constrained, solve_dls,
};
use cc_kinematics::proptest::configuration;
use cc_kinematics::{ArcParams, ExpCoords, Pose, Robot};
use proptest::prelude::*;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// Tolerances of the success criterion (the solvers default to 10× tighter).
const POS_TOL: f64 = 1e-6;
const ROT_TOL: f64 = 1e-5;

/// The default arm, a bent configuration of it, and that configuration's full pose.
fn bent_arm_target() -> (Robot, [ArcParams; 3], IkTarget) {
    let robot = Robot::origami_arm();
    let truth = [
        ArcParams::new(0.12, 5.0, 0.3),
        ArcParams::new(0.15, 3.0, 2.0),
        ArcParams::new(0.10, 6.0, -1.0),
    ];
    let target = IkTarget::pose(robot.tip_pose(&truth).unwrap());
    (robot, truth, target)
}

fn check(robot: &Robot, target: &IkTarget, sol: &cc_ik::IkSolution) -> Result<(), TestCaseError> {
    robot
        .check_limits(&sol.config)
        .map_err(|e| TestCaseError::fail(e.to_string()))?;
    // The reported residuals are the forward model's, recomputed here independently.
    let tip = robot.tip_pose(&sol.config).unwrap();
    let dp = (tip.translation.vector - target.pose.translation.vector).norm();
    prop_assert!((dp - sol.position_error).abs() < 1e-12);
    if sol.converged() {
        prop_assert!(dp < POS_TOL, "position error {dp:e}");
        if !target.position_only {
            let (_, dr) = cc_kinematics::math::pose_distance(&tip, &target.pose);
            prop_assert!(dr < ROT_TOL, "orientation error {dr:e}");
        }
    }
    // Both spaces describe the same configuration.
    let back = robot.config_from_tendons(&sol.tendon_lengths).unwrap();
    let (dp2, _) = cc_kinematics::math::pose_distance(&robot.tip_pose(&back).unwrap(), &tip);
    prop_assert!(dp2 < 1e-12);
    Ok(())
}

fn arm_and_target() -> impl Strategy<Value = (Vec<ArcParams>, bool)> {
    (configuration(&Robot::origami_arm()), any::<bool>())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn dls_solutions_reproduce_their_targets((truth, position_only) in arm_and_target(), arc in any::<bool>()) {
        let robot = Robot::origami_arm();
        let pose = robot.tip_pose(&truth).unwrap();
        let target = IkTarget { pose, position_only };
        let settings = if arc { DlsSettings::arc_space() } else { DlsSettings::default() };
        let sol = solve_dls(&robot, &target, &robot.mid_straight(), &settings).unwrap();
        check(&robot, &target, &sol)?;
        // A non-converged result must say so honestly (the success *rate* is measured by
        // `cold_solve_success_rate`, since about 1 in 1000 reachable targets is missed).
        if !sol.converged() {
            prop_assert!(sol.position_error >= 1e-7 || sol.orientation_error >= 1e-6);
        }
    }

    #[test]
    fn constrained_solutions_reproduce_their_targets(truth in configuration(&Robot::origami_arm()), cost in 0usize..3) {
        let robot = Robot::origami_arm();
        let target = IkTarget::pose(robot.tip_pose(&truth).unwrap());
        let cost = [Cost::PoseError, Cost::MinCurvature, Cost::MinStep][cost];
        let sol = solve_constrained(&robot, &target, &robot.mid_straight(), None, &SqpSettings::with_cost(cost)).unwrap();
        check(&robot, &target, &sol)?;
        if !sol.converged() {
            prop_assert!(sol.position_error >= 1e-7 || sol.orientation_error >= 1e-6, "{cost:?}");
        }
    }

    #[test]
    fn wrap_arm_position_targets(truth in configuration(&Robot::wrap_arm())) {
        let robot = Robot::wrap_arm();
        let p = robot.tip_pose(&truth).unwrap().translation.vector;
        let target = IkTarget::position([p.x, p.y, p.z]);
        let sol = solve_dls(&robot, &target, &robot.mid_straight(), &DlsSettings::default()).unwrap();
        check(&robot, &target, &sol)?;
        if !sol.converged() {
            prop_assert!(sol.position_error >= 1e-7);
        }
    }
}

#[test]
fn cold_solve_success_rate() {
    // 200 random reachable full poses (uniform length, bend and direction per section), cold
    // from straight: the issue asks for ≥ 99.5 %; on 1000 targets
    // `cc_toolkit::reproduce::ik::cold_start` measures 99.9 %. Allowing one miss in 200 keeps this test deterministic and still fails on any
    // real regression (which shows up as several misses).
    let robot = Robot::origami_arm();
    let mut rng = StdRng::seed_from_u64(7);
    let mut misses = 0;
    for _ in 0..200 {
        let unit: Vec<[f64; 3]> = (0..3).map(|_| rng.random()).collect();
        let q = robot.configuration_from_unit(&unit).unwrap();
        let target = IkTarget::pose(robot.tip_pose(&q).unwrap());
        let sol = solve_dls(
            &robot,
            &target,
            &robot.mid_straight(),
            &DlsSettings::default(),
        )
        .unwrap();
        if !(sol.position_error < POS_TOL && sol.orientation_error < ROT_TOL) {
            misses += 1;
        }
    }
    assert!(misses <= 1, "{misses} misses in 200");
}

#[test]
fn unreachable_targets_are_never_converged() {
    let robot = Robot::origami_arm();
    // 2 m away: far outside the 0.6 m arm.
    let far = IkTarget::pose(Pose::translation(0.0, 0.0, 2.0));
    // Reachable position, impossible orientation (tip pointing straight down at the base).
    let flipped = IkTarget::pose(Pose::from_parts(
        cc_kinematics::nalgebra::Translation3::new(0.0, 0.0, 0.45),
        cc_kinematics::nalgebra::Rotation3::from_euler_angles(std::f64::consts::PI, 0.0, 0.0),
    ));
    for target in [far, flipped] {
        let dls = solve_dls(
            &robot,
            &target,
            &robot.mid_straight(),
            &DlsSettings::default(),
        )
        .unwrap();
        assert_ne!(dls.status, IkStatus::Converged);
        robot.check_limits(&dls.config).unwrap();
        for cost in [Cost::PoseError, Cost::MinCurvature, Cost::MinStep] {
            let sol = solve_constrained(
                &robot,
                &target,
                &robot.mid_straight(),
                None,
                &SqpSettings::with_cost(cost),
            )
            .unwrap();
            assert_eq!(sol.status, IkStatus::Infeasible, "{cost:?}");
            robot.check_limits(&sol.config).unwrap();
            // Best effort: a weighted error no worse than the straight start's.
            let w = cc_ik::Weights::default();
            let weighted = |p: f64, o: f64| (w.position * p).powi(2) + (w.orientation * o).powi(2);
            let (sp, so) = cc_kinematics::math::pose_distance(
                &robot.tip_pose(&robot.mid_straight()).unwrap(),
                &target.pose,
            );
            assert!(
                weighted(sol.position_error, sol.orientation_error) <= weighted(sp, so) + 1e-12,
                "{cost:?}"
            );
        }
    }
    // The far target's closest reachable pose is the arm stretched toward it.
    let sol = solve_constrained(
        &robot,
        &far,
        &robot.mid_straight(),
        None,
        &SqpSettings::with_cost(Cost::MinStep),
    )
    .unwrap();
    let reach: f64 = robot.sections().iter().map(|s| s.length_max + 0.01).sum();
    assert!(
        (sol.position_error - (2.0 - reach)).abs() < 1e-6,
        "{}",
        sol.position_error
    );
}

#[test]
fn an_sqp_out_of_iterations_says_so() {
    // A reachable target, a reach phase of one DLS iteration without restarts, and SQPs of
    // 2 and of 5 iterations: the short one runs out (it used to say Infeasible), the longer
    // one converges, so the cap was the reason. The reach starts from `initial`
    // (`Seeding::Initial`): from a seed-table entry one iteration could already be enough.
    let (robot, _, target) = bent_arm_target();
    let weak = ReachSettings {
        max_iterations: 1,
        restarts: 0,
        seeding: Seeding::Initial,
        ..ReachSettings::default()
    };
    for cost in [Cost::PoseError, Cost::MinCurvature, Cost::MinStep] {
        let settings = |max_iterations| SqpSettings {
            cost,
            max_iterations,
            reach: weak,
            ..SqpSettings::default()
        };
        let short =
            solve_constrained(&robot, &target, &robot.mid_straight(), None, &settings(2)).unwrap();
        assert_eq!(short.status, IkStatus::IterationLimit, "{cost:?}");
        assert!(short.position_error > POS_TOL, "{cost:?}");
        robot.check_limits(&short.config).unwrap();
        let long =
            solve_constrained(&robot, &target, &robot.mid_straight(), None, &settings(5)).unwrap();
        assert!(long.converged(), "{cost:?}: {:?}", long.status);
    }
}

#[test]
fn an_sqp_that_stalls_says_so() {
    // An unreachable target (0.6 m out, below the base plane) where Cost 1's Levenberg–Marquardt
    // iteration creeps along a flat valley and then finds no step that lowers the error at any
    // damping, while its model still predicts a decrease of |e| of about 4e-7 (weighted
    // tolerance 1e-7): no evidence of a stationary point, so Stalled (it used to say
    // Infeasible). A regression fixture: if an improved SQP gets further here, pick another.
    // The reach phase starts from straight (`Seeding::Initial`), where the fixture was found.
    let robot = Robot::origami_arm();
    let target = IkTarget::pose(Pose::translation(
        -0.24400969220659202,
        -0.54154474071512,
        -0.09260593672688894,
    ));
    let straight = robot.tip_pose(&robot.mid_straight()).unwrap();
    let (sp, so) = cc_kinematics::math::pose_distance(&straight, &target.pose);
    let w = cc_ik::Weights::default();
    let weighted = |p: f64, o: f64| (w.position * p).powi(2) + (w.orientation * o).powi(2);
    for space in [Space::Tendon, Space::Arc] {
        for cost in [Cost::PoseError, Cost::MinCurvature, Cost::MinStep] {
            let settings = SqpSettings {
                cost,
                reach: ReachSettings {
                    space,
                    seeding: Seeding::Initial,
                    ..ReachSettings::default()
                },
                ..SqpSettings::default()
            };
            let sol =
                solve_constrained(&robot, &target, &robot.mid_straight(), None, &settings).unwrap();
            assert_eq!(sol.status, IkStatus::Stalled, "{space:?} {cost:?}");
            // Still the best effort: in limits, no farther than the straight start.
            robot.check_limits(&sol.config).unwrap();
            assert!(weighted(sol.position_error, sol.orientation_error) < weighted(sp, so));
        }
    }
}

#[test]
fn statuses_are_named_as_serde_names_them() {
    for (status, name) in [
        (IkStatus::Converged, "converged"),
        (IkStatus::IterationLimit, "iteration_limit"),
        (IkStatus::Infeasible, "infeasible"),
        (IkStatus::Stalled, "stalled"),
    ] {
        assert_eq!(status.as_str(), name);
        assert_eq!(serde_json::to_value(status).unwrap(), name);
        assert_eq!(
            serde_json::from_value::<IkStatus>(serde_json::json!(name)).unwrap(),
            status
        );
    }
}

#[test]
fn min_curvature_and_min_step_do_what_they_say() {
    let (robot, truth, target) = bent_arm_target();
    let start = robot.mid_straight();
    let reach = solve_dls(&robot, &target, &start, &DlsSettings::default()).unwrap();
    let curvature = |l: &[[f64; 3]]| -> f64 {
        l.iter()
            .map(|t| (t[0] - t[1]).powi(2) + (t[0] - t[2]).powi(2) + (t[1] - t[2]).powi(2))
            .sum()
    };
    let c2 = solve_constrained(
        &robot,
        &target,
        &start,
        None,
        &SqpSettings::with_cost(Cost::MinCurvature),
    )
    .unwrap();
    assert!(c2.converged());
    assert!(curvature(&c2.tendon_lengths) <= curvature(&reach.tendon_lengths) + 1e-12);
    assert!(
        curvature(&c2.tendon_lengths) <= curvature(&robot.tendon_lengths(&truth).unwrap()) + 1e-9
    );
    // Cost 3 from a previous solution: no farther in tendon space than the DLS answer.
    let prev: Vec<ExpCoords> = truth
        .iter()
        .map(|a| {
            ArcParams::new(a.length + 0.005, a.curvature * 0.9, a.bend_direction + 0.1).to_exp()
        })
        .collect();
    let prev_l = robot.tendon_lengths(&prev).unwrap();
    let step = |l: &[[f64; 3]]| -> f64 {
        l.iter()
            .flatten()
            .zip(prev_l.iter().flatten())
            .map(|(a, b)| (a - b).powi(2))
            .sum()
    };
    let c3 = solve_constrained(
        &robot,
        &target,
        &prev,
        Some(&prev),
        &SqpSettings::with_cost(Cost::MinStep),
    )
    .unwrap();
    let d3 = solve_dls(&robot, &target, &prev, &DlsSettings::default()).unwrap();
    assert!(c3.converged() && d3.converged());
    assert!(step(&c3.tendon_lengths) <= step(&d3.tendon_lengths) + 1e-12);
    assert!(step(&c3.tendon_lengths) <= step(&robot.tendon_lengths(&truth).unwrap()) + 1e-9);
}

/// A target whose solutions are near a singular configuration: the tip pose of a nearly
/// planar S (the outer sections bent a little alike, the middle one against them), whose
/// nearest solutions have `σ_min` ≈ 0.005 of the weighted Jacobian (inside eq. 3.5's
/// singular region of 0.01). Eq. 3.5's damping alone approaches it at about 3 % of the
/// error per iteration and ran through every restart (780 iterations, found among 1000
/// random targets); with the damping fading near the target (`damping_error_scale`)
/// Gauss–Newton converges in a few steps, so one attempt from the seed table, at most one
/// restart, suffices.
#[test]
fn a_target_near_a_singular_configuration_converges_without_a_crawl() {
    let robot = Robot::origami_arm();
    // Target 518 of the cold-start study's target set with seed 3.
    let s_shape = [
        ArcParams::from_bend_angle(
            0.148_780_749_951_248_74,
            0.092_170_073_706_916_16,
            6.055_655_732_919_533,
        ),
        ArcParams::from_bend_angle(
            0.164_778_566_330_784_2,
            0.465_645_043_306_860_3,
            3.245_477_160_947_830_3,
        ),
        ArcParams::from_bend_angle(
            0.154_985_058_449_554_85,
            0.072_854_470_144_764_75,
            6.082_822_995_469_826,
        ),
    ];
    let target = IkTarget::pose(robot.tip_pose(&s_shape).unwrap());
    let settings = DlsSettings::default();
    let sol = solve_dls(&robot, &target, &robot.mid_straight(), &settings).unwrap();
    assert!(sol.converged(), "{:?}", sol.status);
    assert!(
        sol.restarts <= 1 && sol.iterations <= 2 * settings.seed_iterations,
        "{} iterations, {} restarts",
        sol.iterations,
        sol.restarts
    );
    // The same solve with eq. 3.5 as printed crawls: it needs more than a whole attempt.
    let printed = DlsSettings {
        damping_error_scale: 1e-30,
        ..settings
    };
    let slow = solve_dls(&robot, &target, &robot.mid_straight(), &printed).unwrap();
    assert!(
        slow.iterations > 4 * sol.iterations,
        "{} vs {}",
        slow.iterations,
        sol.iterations
    );
}

#[test]
fn straight_start_and_straight_target() {
    // Both the start and the answer are the rank-5 all-straight configuration.
    let robot = Robot::origami_arm();
    let straight = vec![ExpCoords::new(0.15, 0.0, 0.0); 3];
    let target = IkTarget::pose(robot.tip_pose(&straight).unwrap());
    for space in [Space::Tendon, Space::Arc] {
        let sol = solve_dls(
            &robot,
            &target,
            &robot.mid_straight(),
            &DlsSettings {
                space,
                ..DlsSettings::default()
            },
        )
        .unwrap();
        assert!(sol.converged(), "{space:?}");
    }
}

#[test]
fn invalid_input_is_refused() {
    let robot = Robot::origami_arm();
    let start = robot.mid_straight();
    let nan = IkTarget::position([f64::NAN, 0.0, 0.3]);
    assert_eq!(
        solve_dls(&robot, &nan, &start, &DlsSettings::default()),
        Err(IkError::NonFiniteTarget)
    );
    let ok = IkTarget::position([0.0, 0.0, 0.4]);
    assert!(matches!(
        solve_dls(&robot, &ok, &start[..2], &DlsSettings::default()),
        Err(IkError::Initial(_))
    ));
    let bad = DlsSettings {
        damping_max: -1.0,
        ..DlsSettings::default()
    };
    assert!(matches!(
        solve_dls(&robot, &ok, &start, &bad),
        Err(IkError::Setting {
            name: "damping_max",
            ..
        })
    ));
    let bad_start = vec![ExpCoords::new(0.1, f64::INFINITY, 0.0); 3];
    assert!(solve_constrained(&robot, &ok, &bad_start, None, &SqpSettings::default()).is_err());
}
