//! Growing through obstacles (section 3.6): scene presets and collision-checked plans.
//!
//! The scenes follow Fig. 3.13: a wall with one hole, two walls with offset holes, and a small
//! maze. Each comes with the path the robot grows along (a straight start covered by the base
//! insertion stage, then the inverted S of section 3.5) and its obstacles, placed from the
//! path itself so that the holes are where the path crosses the walls. Walls are 1 cm thick;
//! holes are 16 cm square for the 8 cm body.

use crate::collision::{Clearance, Obstacle, ObstacleShape, Part, Scene, robot_capsules};
use crate::error::PlanError;
use crate::grow::{GrowPlan, GrowSettings, plan_growth};
use crate::path::{DesiredPath, PathSegment};
use cc_kinematics::nalgebra::{Rotation3, Vector3};
use cc_kinematics::{Pose, Real, Robot, math};
use serde::Serialize;
use std::f64::consts::PI;

/// A ready-made scene: path segments, insertion length and obstacles.
#[derive(Clone, Debug, PartialEq)]
pub struct ScenePreset {
    /// Name (`wall-with-hole`, `two-walls`, `maze`).
    pub name: &'static str,
    /// The path, in the slide's (world) frame.
    pub segments: Vec<PathSegment>,
    /// Base insertion along the first, straight segment, m.
    pub insertion: Real,
    /// Obstacles.
    pub obstacles: Vec<Obstacle>,
}

/// Length of the straight insertion segment of every preset, m.
pub const INSERTION: Real = 0.12;

fn scene_path() -> Vec<PathSegment> {
    let mut segs = vec![PathSegment {
        length: INSERTION,
        curvature: 0.0,
        direction: 0.0,
    }];
    for d in [0.0, PI, PI] {
        segs.push(PathSegment {
            length: 0.16,
            curvature: 4.9087,
            direction: d,
        });
    }
    segs
}

/// A square wall (`size` × `size`, 1 cm thick) perpendicular to z at the path point at arc
/// length `t`, with a `hole` × `hole` square hole centred on that point.
fn wall_at(path: &DesiredPath, t: Real, size: Real, hole: Real, name: &str) -> Obstacle {
    let c = path.point_at(t);
    let half = 0.5 * size;
    let h = 0.5 * hole;
    let th = 0.005;
    // Four bars around the hole: left, right (full height), bottom, top (between them).
    let side = 0.5 * (half - h);
    let part = |x: Real, y: Real, hx: Real, hy: Real| Part {
        pose: Pose::translation(x, y, 0.0),
        shape: ObstacleShape::Box {
            half_extents: [hx, hy, th],
        },
    };
    let parts = vec![
        part(-(h + side), 0.0, side, half),
        part(h + side, 0.0, side, half),
        part(0.0, -(h + side), h, side),
        part(0.0, h + side, h, side),
    ];
    Obstacle {
        name: name.to_owned(),
        pose: Pose::translation(c.x, c.y, c.z),
        shape: ObstacleShape::Compound { parts },
    }
}

impl ScenePreset {
    /// A wall with one hole, crossed by the path in its second curved segment.
    pub fn wall_with_hole(robot: &Robot) -> Result<Self, PlanError> {
        let segments = scene_path();
        let path = DesiredPath::new(segments.clone(), robot)?;
        let obstacles = vec![wall_at(&path, INSERTION + 0.24, 0.6, 0.16, "wall")];
        Ok(Self {
            name: "wall-with-hole",
            segments,
            insertion: INSERTION,
            obstacles,
        })
    }

    /// Two walls whose holes are offset sideways (the path curves between them).
    pub fn two_walls(robot: &Robot) -> Result<Self, PlanError> {
        let segments = scene_path();
        let path = DesiredPath::new(segments.clone(), robot)?;
        let obstacles = vec![
            wall_at(&path, INSERTION + 0.14, 0.6, 0.16, "first wall"),
            wall_at(&path, INSERTION + 0.40, 0.6, 0.16, "second wall"),
        ];
        Ok(Self {
            name: "two-walls",
            segments,
            insertion: INSERTION,
            obstacles,
        })
    }

    /// A small maze: ten blocks lining both sides of the curved part of the path.
    pub fn maze(robot: &Robot) -> Result<Self, PlanError> {
        let segments = scene_path();
        let path = DesiredPath::new(segments.clone(), robot)?;
        let mut obstacles = Vec::new();
        for k in 0..5 {
            let t = INSERTION + 0.05 + 0.09 * k as Real;
            let f = path.frame_at(t);
            // In-plane normal of the path (the paths here bend in the x–z plane).
            let tangent = f.rotation * Vector3::z();
            let normal = Vector3::y().cross(&tangent).normalize();
            let rot = Rotation3::face_towards(&tangent, &Vector3::y());
            for (side, sign) in [("left", -1.0), ("right", 1.0)] {
                let c = f.translation.vector + normal * (sign * 0.1);
                obstacles.push(Obstacle {
                    name: format!("maze block {k} {side}"),
                    pose: math::pose(c, rot),
                    shape: ObstacleShape::Box {
                        half_extents: [0.01, 0.1, 0.02],
                    },
                });
            }
        }
        Ok(Self {
            name: "maze",
            segments,
            insertion: INSERTION,
            obstacles,
        })
    }

    /// All presets.
    pub fn all(robot: &Robot) -> Result<Vec<Self>, PlanError> {
        Ok(vec![
            Self::wall_with_hole(robot)?,
            Self::two_walls(robot)?,
            Self::maze(robot)?,
        ])
    }
}

/// Clearance of one step.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct StepClearance {
    /// Smallest robot–obstacle distance, m.
    pub distance: Real,
    /// Nearest obstacle index.
    pub obstacle: usize,
    /// Module nearest to it.
    pub module: usize,
}

/// A growth plan checked against a scene.
#[derive(Clone, Debug, PartialEq)]
pub struct ScenePlan {
    /// The plan.
    pub plan: GrowPlan,
    /// Clearance per step (empty for an empty scene).
    pub clearance: Vec<StepClearance>,
    /// Smallest clearance over the plan, m (infinite for an empty scene).
    pub min_clearance: Real,
}

/// Plans the growth (with its insertion stage) and checks every step against the scene.
/// Refuses a plan that collides, naming the step, module and obstacle.
pub fn plan_in_scene(
    robot: &Robot,
    path: &DesiredPath,
    settings: &GrowSettings,
    scene: &Scene,
) -> Result<ScenePlan, PlanError> {
    let plan = plan_growth(robot, path, settings)?;
    let mut clearance = Vec::with_capacity(plan.steps.len());
    for (k, step) in plan.steps.iter().enumerate() {
        let capsules = robot_capsules(robot, &step.config, &math::z_offset(step.base_offset))?;
        if let Some((module, obstacle)) = scene.first_collision(&capsules) {
            return Err(PlanError::Collision {
                step: k,
                module,
                obstacle,
                name: scene.obstacles()[obstacle].name.clone(),
            });
        }
        if let Some(Clearance {
            distance,
            obstacle,
            module,
            ..
        }) = scene.clearance(&capsules)
        {
            clearance.push(StepClearance {
                distance,
                obstacle,
                module,
            });
        }
    }
    let min_clearance = clearance
        .iter()
        .map(|c| c.distance)
        .fold(Real::INFINITY, Real::min);
    Ok(ScenePlan {
        plan,
        clearance,
        min_clearance,
    })
}
