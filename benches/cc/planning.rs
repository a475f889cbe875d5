//! cc-planning: grow-to-shape steps on the inverted S and collision checks in the maze.

use cc_planning::collision::{Scene, robot_capsules};
use cc_planning::scenes::ScenePreset;
use cc_planning::{DesiredPath, GrowSettings, GrowthProblem, PathSegment, Planner};
use cc_toolkit::kinematics::Pose;
use cc_toolkit::prelude::*;
use criterion::{Criterion, criterion_group};
use std::f64::consts::PI;
use std::hint::black_box;

fn grow_steps(c: &mut Criterion) {
    let mut d = Robot::origami_arm().description().clone();
    for s in &mut d.sections {
        s.connector = Pose::identity();
    }
    let robot = Robot::new(d).expect("valid");
    let segs: Vec<PathSegment> = [0.0, PI, PI]
        .iter()
        .map(|&d| PathSegment {
            length: 0.16,
            curvature: 4.9087,
            direction: d,
        })
        .collect();
    let path = DesiredPath::new(segs, &robot).expect("valid path");
    let problem =
        GrowthProblem::new(&robot, &path, GrowSettings::default()).expect("valid problem");
    let n = problem.step_count();
    let mut g = c.benchmark_group("grow/step_inverted_s");
    for (name, planner) in [
        ("heuristic", Planner::Heuristic),
        ("selective", Planner::Selective),
        ("full", Planner::Full),
    ] {
        if planner == Planner::Full {
            g.sample_size(20);
        }
        let mut k = 0;
        g.bench_function(name, |b| {
            b.iter(|| {
                k = (k + 1) % n;
                problem.plan_step(black_box(k), planner)
            })
        });
    }
    g.finish();
}

fn collisions(c: &mut Criterion) {
    let robot = Robot::origami_arm();
    let maze = ScenePreset::maze(&robot).expect("maze");
    assert_eq!(maze.obstacles.len(), 10);
    let scene = Scene::new(maze.obstacles).expect("scene");
    let q = vec![
        ArcParams::new(0.15, 4.0, 0.0),
        ArcParams::new(0.15, 4.0, PI),
        ArcParams::new(0.15, 4.0, PI),
    ];
    let base = cc_toolkit::kinematics::math::z_offset(0.12);
    let mut g = c.benchmark_group("collision/maze_10_obstacles");
    g.bench_function("capsules_and_intersection", |b| {
        b.iter(|| {
            let caps = robot_capsules(&robot, black_box(&q), &base).expect("valid");
            scene.first_collision(&caps)
        })
    });
    g.bench_function("capsules_and_clearance", |b| {
        b.iter(|| {
            let caps = robot_capsules(&robot, black_box(&q), &base).expect("valid");
            scene.clearance(&caps)
        })
    });
    g.finish();
}

/// One whole wrap (planning and collision checking) of each dissertation object by the
/// 3-section arm, planar; and the chord histogram of a final shape.
fn wraps(c: &mut Criterion) {
    use cc_planning::descriptor::{ChordHistogram, DescriptorSettings};
    use cc_planning::{WrapMode, WrapObject, WrapProblem, WrapSettings};
    use cc_toolkit::reproduce::wrap::dissertation_objects;
    use rand::SeedableRng;
    let robot = cc_kinematics::Robot::wrap_arm();
    let mut g = c.benchmark_group("wrap/planar_3_section");
    let mut last = None;
    for (name, spec) in dissertation_objects() {
        if !["bottle1", "box1", "teapot1"].contains(&name) {
            continue;
        }
        let p = WrapProblem::new(
            robot.clone(),
            &WrapObject::new(spec),
            WrapMode::Planar,
            WrapSettings::default(),
        )
        .unwrap();
        let mut rng = rand::rngs::StdRng::seed_from_u64(1);
        g.bench_function(name, |b| b.iter(|| p.wrap(None, &mut rng).unwrap()));
        last = Some(p.wrap(None, &mut rng).unwrap().last().actual.clone());
    }
    g.finish();
    let q = last.unwrap();
    c.bench_function("wrap/chord_histogram_3_sections", |b| {
        b.iter(|| {
            let mut h =
                ChordHistogram::for_robot(DescriptorSettings::default(), &robot, 0).unwrap();
            h.add_shape(&robot, &q, 0).unwrap();
            h.descriptor()
        })
    });
}

criterion_group!(benches, grow_steps, collisions, wraps);
