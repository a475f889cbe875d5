//! The collision layer against closed-form distances, and the scenes.

use cc_kinematics::{ArcParams, Pose, Robot};
use cc_planning::collision::{Obstacle, ObstacleShape, Scene, robot_capsules};
use cc_planning::scenes::{ScenePreset, plan_in_scene};
use cc_planning::{DesiredPath, GrowSettings, PlanError, Planner};

fn boxed(name: &str, x: f64, half: [f64; 3]) -> Obstacle {
    Obstacle {
        name: name.into(),
        pose: Pose::translation(x, 0.0, 0.07),
        shape: ObstacleShape::Box { half_extents: half },
    }
}

#[test]
fn straight_robot_clearance_matches_geometry() {
    // Straight gen-2 module along z, body radius 0.04: a box whose face is at x = 0.1 is
    // 0.1 − 0.04 = 0.06 m away (the sagitta of a straight arc is zero).
    let robot = Robot::origami_gen2();
    let q = [ArcParams::straight(0.15)];
    let caps = robot_capsules(&robot, &q, &Pose::identity()).unwrap();
    // K chord capsules and one for the connector up to the tool frame.
    assert_eq!(caps.len(), cc_planning::collision::CAPSULES_PER_MODULE + 1);
    let scene = Scene::new(vec![boxed("slab", 0.11, [0.01, 0.05, 0.02])]).unwrap();
    let c = scene.clearance(&caps).unwrap();
    assert!((c.distance - 0.06).abs() < 1e-12, "{}", c.distance);
    assert!(scene.first_collision(&caps).is_none());
    // The contact points are on the robot's surface and the box's face.
    assert!(
        (c.points.0.x - 0.04).abs() < 1e-9 && (c.points.1.x - 0.1).abs() < 1e-9,
        "{:?}",
        c.points
    );
    let touching = Scene::new(vec![boxed("slab", 0.045, [0.01, 0.05, 0.02])]).unwrap();
    assert_eq!(touching.first_collision(&caps), Some((0, 0)));
    assert_eq!(touching.clearance(&caps).unwrap().distance, 0.0);
}

#[test]
fn cylinders_compounds_and_meshes() {
    let robot = Robot::origami_gen2();
    let caps = robot_capsules(&robot, &[ArcParams::straight(0.15)], &Pose::identity()).unwrap();
    // A vertical cylinder (axis z) of radius 0.02 centred at x = 0.2: 0.2 − 0.02 − 0.04.
    let cyl = Obstacle {
        name: "post".into(),
        pose: Pose::translation(0.2, 0.0, 0.1),
        shape: ObstacleShape::Cylinder {
            radius: 0.02,
            half_height: 0.05,
        },
    };
    let clearance = |o: Obstacle| {
        Scene::new(vec![o])
            .unwrap()
            .clearance(&caps)
            .unwrap()
            .distance
    };
    let d = clearance(cyl);
    assert!((d - 0.14).abs() < 1e-9, "{d}");
    // A triangle in the plane x = 0.3.
    let mesh = Obstacle {
        name: "panel".into(),
        pose: Pose::identity(),
        shape: ObstacleShape::Mesh {
            vertices: vec![[0.3, -0.1, 0.0], [0.3, 0.1, 0.0], [0.3, 0.0, 0.2]],
            triangles: vec![[0, 1, 2]],
        },
    };
    let d = clearance(mesh);
    assert!((d - 0.26).abs() < 1e-9, "{d}");
    let bad = Obstacle {
        name: "bad".into(),
        pose: Pose::identity(),
        shape: ObstacleShape::Box {
            half_extents: [0.1, -1.0, 0.1],
        },
    };
    assert!(matches!(
        Scene::new(vec![bad]),
        Err(PlanError::Obstacle { .. })
    ));
}

#[test]
fn capsules_contain_the_bent_backbone() {
    // Every backbone point is within the capsule radius of some capsule axis.
    let robot = Robot::origami_arm();
    let q = [
        ArcParams::new(0.17, 9.0, 0.4),
        ArcParams::new(0.1, 5.0, 2.0),
        ArcParams::new(0.15, 8.0, -1.0),
    ];
    let caps = robot_capsules(&robot, &q, &Pose::identity()).unwrap();
    for s in robot.backbone(&q, 200).unwrap() {
        let p = s.point();
        let inside = caps.iter().filter(|c| c.module == s.section).any(|c| {
            let ab = c.b - c.a;
            let t = ((p - c.a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
            (p - (c.a + ab * t)).norm()
                <= c.radius - robot.sections()[s.section].body_radius() + 1e-12
        });
        assert!(inside);
    }
}

#[test]
fn scenes_are_traversed_with_positive_clearance_and_collisions_refused() {
    let robot = Robot::origami_arm();
    for preset in ScenePreset::all(&robot).unwrap() {
        let path = DesiredPath::new(preset.segments.clone(), &robot).unwrap();
        let scene = Scene::new(preset.obstacles.clone()).unwrap();
        let settings = GrowSettings {
            planner: Planner::Heuristic,
            steps: 40,
            insertion: preset.insertion,
            insertion_steps: 8,
            ..GrowSettings::default()
        };
        let run = plan_in_scene(&robot, &path, &settings, &scene).unwrap();
        assert!(run.min_clearance > 0.0, "{}", preset.name);
        assert_eq!(run.clearance.len(), run.plan.steps.len());
        assert!(run.plan.steps.iter().any(|s| s.base_offset > 0.0));
    }
    let mut preset = ScenePreset::wall_with_hole(&robot).unwrap();
    preset.obstacles[0].pose.translation.vector.x += 0.06;
    let path = DesiredPath::new(preset.segments.clone(), &robot).unwrap();
    let settings = GrowSettings {
        planner: Planner::Heuristic,
        steps: 40,
        insertion: preset.insertion,
        insertion_steps: 8,
        ..GrowSettings::default()
    };
    let err = plan_in_scene(
        &robot,
        &path,
        &settings,
        &Scene::new(preset.obstacles).unwrap(),
    )
    .unwrap_err();
    match &err {
        PlanError::Collision {
            obstacle: 0, name, ..
        } => assert_eq!(name, "wall"),
        other => panic!("{other:?}"),
    }
    assert!(err.to_string().contains("step") && err.to_string().contains("wall"));
}

#[test]
fn scene_bounds_hold_the_obstacles() {
    assert!(Scene::new(vec![]).unwrap().bounds().is_none());
    // A box of half extents (0.1, 0.2, 0.3) at (1, 2, 3) and a sphere-like capsule of radius
    // 0.05 at the origin: the box from (0.9, 1.8, 2.7) to (1.1, 2.2, 3.3) and the capsule's
    // (−0.05, −0.05, −0.05), loosened by the margin.
    let scene = Scene::new(vec![
        Obstacle {
            name: "box".into(),
            pose: Pose::translation(1.0, 2.0, 3.0),
            shape: ObstacleShape::Box {
                half_extents: [0.1, 0.2, 0.3],
            },
        },
        Obstacle {
            name: "ball".into(),
            pose: Pose::identity(),
            shape: ObstacleShape::Capsule {
                a: [0.0; 3],
                b: [0.0; 3],
                radius: 0.05,
            },
        },
    ])
    .unwrap();
    let (lo, hi) = scene.bounds().unwrap();
    let m = cc_planning::collision::BOUNDS_MARGIN;
    for (got, want) in [
        (lo.x, -0.05 - m),
        (lo.y, -0.05 - m),
        (lo.z, -0.05 - m),
        (hi.x, 1.1 + m),
        (hi.y, 2.2 + m),
        (hi.z, 3.3 + m),
    ] {
        assert!((got - want).abs() < 1e-12, "{got} vs {want}");
    }
    // Bounds prune the point queries, never the answer: corners inside, points just beyond
    // a face outside.
    assert!(scene.contains(&cc_kinematics::Point::new(
        1.1 - 1e-9,
        2.2 - 1e-9,
        3.3 - 1e-9
    )));
    assert!(!scene.contains(&cc_kinematics::Point::new(1.1 + 1e-9, 2.0, 3.0)));
    assert!(scene.contains(&cc_kinematics::Point::new(0.0, 0.0, 0.05 - 1e-9)));
}
