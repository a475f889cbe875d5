//! Trajectories: warm starts, continuity, jerkiness; and the task-space feedback loop.

use cc_ik::{
    Cost, DlsSettings, IkError, IkTarget, Method, SimulatedPlant, SqpSettings, TaskSpaceFeedback,
    jerkiness, solve_dls, solve_trajectory,
};
use cc_kinematics::nalgebra::{Rotation3, Translation3};
use cc_kinematics::{ArcParams, ExpCoords, Pose, Robot};

/// A smooth path of reachable poses: the forward kinematics of a slowly varying configuration.
fn smooth_targets(robot: &Robot, n: usize) -> Vec<IkTarget> {
    (0..n)
        .map(|k| {
            let t = k as f64 / (n - 1) as f64;
            let q = [
                ArcParams::new(0.12 + 0.03 * t, 4.0 + 3.0 * t, 0.2 + t),
                ArcParams::new(0.14, 2.0 - 3.0 * t, 1.0),
                ArcParams::new(0.13 - 0.02 * t, 5.0, -0.5 + 2.0 * t),
            ];
            IkTarget::pose(robot.tip_pose(&q).unwrap())
        })
        .collect()
}

#[test]
fn trajectories_are_continuous_and_converge() {
    let robot = Robot::origami_arm();
    let targets = smooth_targets(&robot, 40);
    let start = robot.mid_straight();
    for method in [
        Method::Dls(DlsSettings::default()),
        Method::Constrained(SqpSettings::with_cost(Cost::MinStep)),
        Method::Constrained(SqpSettings::with_cost(Cost::PoseError)),
    ] {
        let traj = solve_trajectory(&robot, &targets, &start, &method).unwrap();
        assert_eq!(traj.steps.len(), 40);
        assert!(traj.steps.iter().all(|s| s.converged()), "{method:?}");
        // Continuity: after the first step, no tendon jumps by more than 1 cm per step
        // (the targets move by about 2 mm per step).
        for w in traj.steps[1..].windows(2) {
            let jump = w[0]
                .tendon_lengths
                .iter()
                .flatten()
                .zip(w[1].tendon_lengths.iter().flatten())
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(jump < 0.01, "{method:?}: jump {jump}");
        }
        let tendons: Vec<_> = traj
            .steps
            .iter()
            .map(|s| s.tendon_lengths.clone())
            .collect();
        assert_eq!(traj.jerkiness, jerkiness(&tendons));
        assert!(traj.step_times_us.iter().all(|t| *t > 0.0));
    }
    assert!(matches!(
        solve_trajectory(&robot, &[], &start, &Method::Dls(DlsSettings::default())),
        Err(IkError::EmptyTrajectory)
    ));
}

#[test]
fn jerkiness_sums_absolute_changes() {
    let a = vec![[0.1, 0.1, 0.1]];
    let b = vec![[0.11, 0.09, 0.1]];
    let c = vec![[0.11, 0.09, 0.12]];
    assert!((jerkiness(&[a, b, c]) - 0.04).abs() < 1e-15);
}

#[test]
fn feedback_cuts_steady_state_error_under_model_error() {
    let model = Robot::origami_arm();
    // The true robot: tendons 8 % farther out and 3 mm longer than the model believes.
    let mut d = model.description().clone();
    for s in &mut d.sections {
        s.tendon_radius *= 1.08;
    }
    let plant = SimulatedPlant {
        robot: Robot::new(d).unwrap(),
        tendon_offset: 0.003,
    };
    let level = Rotation3::identity();
    let target = IkTarget::pose(Pose::from_parts(Translation3::new(0.05, 0.02, 0.40), level));
    let ff = solve_dls(
        &model,
        &target,
        &model.mid_straight(),
        &DlsSettings::default(),
    )
    .unwrap();
    assert!(ff.converged());
    let q_ff: Vec<ExpCoords> = ff.config.iter().map(|a| a.to_exp()).collect();
    let open = plant.measure(&ff.tendon_lengths).unwrap();
    let (open_p, open_r) = cc_kinematics::math::pose_distance(&open, &target.pose);
    let mut fb = TaskSpaceFeedback::new(0.5);
    let mut measured = open;
    for _ in 0..40 {
        let cmd = fb.command(&model, &q_ff, &measured, &target).unwrap();
        measured = plant.measure(&cmd).unwrap();
    }
    let (closed_p, closed_r) = cc_kinematics::math::pose_distance(&measured, &target.pose);
    assert!(open_p > 1e-3, "model error too small to test: {open_p}");
    assert!(
        closed_p < 0.2 * open_p && closed_r < 0.4 * open_r,
        "{open_p} -> {closed_p}, {open_r} -> {closed_r}"
    );
}

#[test]
fn feedback_refuses_bad_settings() {
    let model = Robot::origami_arm();
    let q = model.mid_straight();
    let target = IkTarget::pose(model.tip_pose(&q).unwrap());
    let measured = target.pose;
    let mut fb = TaskSpaceFeedback::new(f64::NAN);
    assert!(matches!(
        fb.command(&model, &q, &measured, &target),
        Err(IkError::Setting { name: "gain", .. })
    ));
    let mut fb = TaskSpaceFeedback::new(0.5);
    fb.damping = -1e-3;
    assert!(matches!(
        fb.command(&model, &q, &measured, &target),
        Err(IkError::Setting {
            name: "damping",
            ..
        })
    ));
    fb.damping = 1e-3;
    assert!(fb.command(&model, &q, &measured, &target).is_ok());
}
