//! Paths and grow-to-shape planners against the forward model.

use cc_kinematics::nalgebra::Vector3;
use cc_kinematics::{Pose, Robot, SectionShape};
use cc_planning::{
    DesiredPath, GrowSettings, GrowthProblem, PathSegment, PlanError, Planner, plan_growth,
};
use proptest::prelude::*;
use std::f64::consts::PI;

/// The default arm without connectors (the dissertation's simulation).
fn study_arm() -> Robot {
    let mut d = Robot::origami_arm().description().clone();
    for s in &mut d.sections {
        s.connector = Pose::identity();
    }
    Robot::new(d).unwrap()
}

fn inverted_s() -> Vec<PathSegment> {
    [0.0, PI, PI]
        .iter()
        .map(|&d| PathSegment {
            length: 0.16,
            curvature: 4.9087,
            direction: d,
        })
        .collect()
}

proptest! {
    #[test]
    fn path_points_are_on_the_path(t in 0.0..0.48f64) {
        let robot = study_arm();
        let path = DesiredPath::new(inverted_s(), &robot).unwrap();
        prop_assert!(path.distance(&path.point_at(t)) < 1e-12);
    }

    #[test]
    fn path_distance_is_the_closest_point_distance(x in -0.2..0.3f64, y in -0.1..0.1f64, z in -0.05..0.5f64) {
        // Against a brute-force minimum over a fine sampling of the path (spacing 0.1 mm:
        // the sampled minimum overestimates by at most (0.05 mm)² / d, plus 0.05 mm).
        let robot = study_arm();
        let path = DesiredPath::new(inverted_s(), &robot).unwrap();
        let p = cc_kinematics::Point::new(x, y, z);
        let brute = (0..=4800).map(|i| (path.point_at(i as f64 * 1e-4) - p).norm()).fold(f64::INFINITY, f64::min);
        let exact = path.distance(&p);
        prop_assert!(exact <= brute + 1e-12 && brute - exact < 6e-5, "{exact} vs {brute}");
    }

    #[test]
    fn heuristic_follows_single_segment_paths_exactly(k in -6.0..6.0f64, phi in -3.0..3.0f64) {
        // One segment per module, all equal: no module ever transitions, so the robot lies
        // exactly on the path at every step.
        let robot = study_arm();
        let segs = vec![PathSegment { length: 0.15, curvature: k, direction: phi }; 3];
        let path = DesiredPath::new(segs, &robot).unwrap();
        let plan = plan_growth(&robot, &path, &GrowSettings { planner: Planner::Heuristic, steps: 20, ..GrowSettings::default() }).unwrap();
        prop_assert!(plan.max_path_error < 1e-12 && plan.max_tip_error < 1e-12, "{} {}", plan.max_path_error, plan.max_tip_error);
    }
}

/// Points offset from an arc along its in-plane normal by `d` and out of its plane by `y`
/// are `√(d² + y²)` from the path. Nearly straight arcs (where a formula through `ρ = 1/κ`
/// loses `ε ρ`, 1.7e-11 m at `κ = 1.3e-5`) and arcs beyond a half turn (where an angle in
/// `(−π, π]` misses the far part) included. The offset points are built from the path's
/// own frames, good to a few ulps of their 0.5 m coordinates, so 1e-14 m is a wide bound.
#[test]
fn path_distance_is_exact_for_nearly_straight_and_long_arcs() {
    let robot = study_arm();
    let cases = [
        (1e-7, 0.3),
        (1.3e-5, 0.3),
        (1e-3, 0.3),
        (1.0, 0.3),
        (5.0, 0.1),
        (5.0, 0.5),
        (5.0, 0.9),
        (5.0, 1.2),
    ];
    for (k, len) in cases {
        for phi in [0.0, 1.0, -2.5] {
            let seg = PathSegment {
                length: len,
                curvature: k,
                direction: phi,
            };
            let path = DesiredPath::new(vec![seg], &robot).unwrap();
            for i in 1..10 {
                let t = len * i as f64 / 10.0;
                let alpha = k * t;
                let q = path.point_at(t);
                let n = Vector3::new(
                    phi.cos() * alpha.cos(),
                    phi.sin() * alpha.cos(),
                    -alpha.sin(),
                );
                let b = Vector3::new(-phi.sin(), phi.cos(), 0.0);
                for (d, y) in [(1e-3, 0.0), (-2e-3, 1e-3), (0.0, 5e-4), (0.01, 0.0)] {
                    let p = q + n * d + b * y;
                    let got = path.distance(&p);
                    let want = f64::hypot(d, y);
                    assert!(
                        (got - want).abs() < 1e-14,
                        "k {k} len {len} phi {phi} t {t} ({d}, {y}): {got} vs {want}"
                    );
                }
            }
        }
    }
}

#[test]
fn full_optimisation_keeps_the_tip_on_the_inverted_s() {
    let robot = study_arm();
    let path = DesiredPath::new(inverted_s(), &robot).unwrap();
    let full = plan_growth(
        &robot,
        &path,
        &GrowSettings {
            steps: 40,
            ..GrowSettings::default()
        },
    )
    .unwrap();
    let heur = plan_growth(
        &robot,
        &path,
        &GrowSettings {
            planner: Planner::Heuristic,
            steps: 40,
            ..GrowSettings::default()
        },
    )
    .unwrap();
    let sel = plan_growth(
        &robot,
        &path,
        &GrowSettings {
            planner: Planner::Selective,
            steps: 40,
            ..GrowSettings::default()
        },
    )
    .unwrap();
    // The target: ≤ 0.01 mm. The exact tip penalty reaches solver precision.
    assert!(full.max_tip_error < 1e-5, "{}", full.max_tip_error);
    // Ordering of Fig. 3.12c: full < selective < heuristic.
    assert!(full.max_tip_error < sel.max_tip_error && sel.max_tip_error < heur.max_tip_error);
    // Every step is in limits, grows monotonically and ends on the path's shape.
    for w in full.steps.windows(2) {
        let len = |s: &cc_planning::GrowStep| s.config.iter().map(|a| a.length).sum::<f64>();
        assert!(len(&w[1]) >= len(&w[0]) - 1e-15);
    }
    let last = full.steps.last().unwrap();
    robot.check_limits(&last.config).unwrap();
    let tip = robot.tip_pose(&last.config).unwrap();
    assert!((tip.translation.vector - path.point_at(0.48).coords).norm() < 1e-5);
    // Tendon lengths are the configuration's.
    assert_eq!(
        last.tendon_lengths,
        robot.tendon_lengths(&last.config).unwrap()
    );
}

#[test]
fn heuristic_interpolates_across_a_flip() {
    // Segments 1 and 2 have Φ = 0 and π (|ΔΦ| > π/2): a module straddling them uses
    // (−K, Φ + π) for the first, so its signed curvature along φ = π passes linearly
    // through zero with the fraction of its length on each.
    let robot = study_arm();
    let path = DesiredPath::new(inverted_s(), &robot).unwrap();
    let settings = GrowSettings {
        planner: Planner::Heuristic,
        steps: 100,
        ..GrowSettings::default()
    };
    let problem = GrowthProblem::new(&robot, &path, settings).unwrap();
    // Compressed, module 1 ends at 0.08 and module 2 at 0.16: nothing straddles a boundary.
    assert_eq!(problem.heuristic(0).1, vec![false, false, false]);
    let k = 20;
    let lengths = problem.lengths(k);
    let (q, moving) = problem.heuristic(k);
    assert!(moving[1] && !moving[0]);
    let on_first = (0.16 - lengths[0]) / lengths[1];
    let expect = on_first * -4.9087 + (1.0 - on_first) * 4.9087;
    let arc = q[1].arc_params();
    // Canonical form has κ ≥ 0: φ = π means the signed curvature along π is +κ.
    let signed = if arc.bend_direction.abs() > 1.0 {
        arc.curvature
    } else {
        -arc.curvature
    };
    assert!((signed - expect).abs() < 1e-9, "{signed} vs {expect}");
}

#[test]
fn invalid_paths_and_plans_are_refused() {
    let robot = Robot::origami_arm();
    assert!(matches!(
        DesiredPath::new(vec![], &robot),
        Err(PlanError::EmptyPath)
    ));
    let bad = |s: PathSegment| DesiredPath::new(vec![s], &robot).unwrap_err().to_string();
    assert!(
        bad(PathSegment {
            length: 0.0,
            curvature: 1.0,
            direction: 0.0
        })
        .contains("segments[0]")
    );
    assert!(
        bad(PathSegment {
            length: 0.1,
            curvature: f64::NAN,
            direction: 0.0
        })
        .contains("curvature")
    );
    assert!(
        bad(PathSegment {
            length: 0.1,
            curvature: 40.0,
            direction: 0.0
        })
        .contains("bend_max")
    );
    // Final lengths outside the modules' range: one 2 m path for three 0.18 m modules.
    let long = DesiredPath::new(
        vec![PathSegment {
            length: 2.0,
            curvature: 0.0,
            direction: 0.0,
        }],
        &robot,
    )
    .unwrap();
    assert!(matches!(
        plan_growth(&robot, &long, &GrowSettings::default()),
        Err(PlanError::FinalLength { .. })
    ));
    // An insertion needs a straight first segment.
    let s = DesiredPath::new(inverted_s(), &robot).unwrap();
    let ins = GrowSettings {
        insertion: 0.05,
        insertion_steps: 5,
        ..GrowSettings::default()
    };
    assert!(matches!(
        plan_growth(&robot, &s, &ins),
        Err(PlanError::Segment { index: 0, .. })
    ));
}
