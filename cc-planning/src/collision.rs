//! The collision layer: the robot as a chain of capsules, obstacles as parry shapes.
//!
//! Every parry call of the crate is in this module, and so is every conversion between
//! nalgebra (the kinematics) and glam (parry 0.31's math). **Precision:** `parry3d-f64`, so
//! distances and contacts are f64 end to end; no f32 round-off (about 1e-8 m at this scale)
//! sits between the kinematics and the clearances reported.
//!
//! The backbone of each module is covered by `K` capsules along the chords between `K + 1`
//! backbone samples; each capsule's radius is the module's body radius *plus* the chord's
//! sagitta, so that the capsules contain the true swept tube of the arc: a reported
//! clearance is a lower bound on the true one, never an overestimate. Each rigid connector
//! (including the last one, up to the tool frame) is one more capsule at the body radius.

use crate::error::{PlanError, at_least_one};
use cc_kinematics::param;
use cc_kinematics::{ArcParams, Pose, Real, Robot, SectionShape};
use parry3d_f64::bounding_volume::{Aabb, BoundingVolume};
use parry3d_f64::math::{Pose as PPose, Vector as PVec};
use parry3d_f64::query;
use parry3d_f64::shape::{Capsule, Cuboid, Cylinder, Shape, SharedShape};
use serde::{Deserialize, Serialize};

/// Capsules per module (chords along the arc).
pub const CAPSULES_PER_MODULE: usize = 4;

/// How far beyond an obstacle's bounding box a point may still count as inside it, m: far
/// more than parry's point-query tolerance (a few ulps), far less than any feature here.
pub const BOUNDS_MARGIN: Real = 1e-6;

/// An obstacle shape, in its own frame (metres).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ObstacleShape {
    /// A box with the given half extents.
    Box {
        /// Half extents along x, y, z, m.
        half_extents: [Real; 3],
    },
    /// A cylinder along the frame's z axis.
    Cylinder {
        /// Radius, m.
        radius: Real,
        /// Half height along z, m.
        half_height: Real,
    },
    /// Several shapes, each with a pose relative to this one.
    Compound {
        /// Parts and their poses.
        parts: Vec<Part>,
    },
    /// A capsule: the points within `radius` of the segment `a`–`b`.
    Capsule {
        /// One end of the axis, m.
        a: [Real; 3],
        /// The other end of the axis, m.
        b: [Real; 3],
        /// Radius, m.
        radius: Real,
    },
    /// The convex hull of a point set (a solid: a capsule inside it intersects it).
    Convex {
        /// The points, m (at least four, not coplanar).
        points: Vec<[Real; 3]>,
    },
    /// A triangle mesh (a surface: only capsules crossing a triangle intersect it).
    Mesh {
        /// Vertex positions, m.
        vertices: Vec<[Real; 3]>,
        /// Triangles as vertex-index triples.
        triangles: Vec<[u32; 3]>,
    },
}

/// A part of a compound obstacle.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Part {
    /// The part's pose in the compound's frame.
    #[serde(with = "cc_kinematics::pose_serde", default = "Pose::identity")]
    pub pose: Pose,
    /// The part's shape.
    pub shape: ObstacleShape,
}

/// A named obstacle with a pose in the robot's world frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Obstacle {
    /// Name used in error messages.
    #[serde(default)]
    pub name: String,
    /// World ← obstacle pose.
    #[serde(with = "cc_kinematics::pose_serde", default = "Pose::identity")]
    pub pose: Pose,
    /// Its shape.
    pub shape: ObstacleShape,
}

/// nalgebra pose → parry (glam) pose.
fn to_parry(p: &Pose) -> PPose {
    let q = cc_kinematics::nalgebra::UnitQuaternion::from_rotation_matrix(&p.rotation);
    let t = p.translation.vector;
    PPose::from_parts(
        PVec::new(t.x, t.y, t.z),
        parry3d_f64::glamx::DQuat::from_xyzw(q.i, q.j, q.k, q.w),
    )
}

fn to_vec(v: &cc_kinematics::Vec3) -> PVec {
    PVec::new(v.x, v.y, v.z)
}

fn from_vec(v: PVec) -> cc_kinematics::Point {
    cc_kinematics::Point::new(v.x, v.y, v.z)
}

/// Builds the parry shapes of an obstacle as leaves (no nesting: parry 0.31 refuses
/// composite shapes inside a compound), each with its pose in the obstacle's frame, checking
/// every number.
fn build(
    shape: &ObstacleShape,
    at: PPose,
    what: &str,
    out: &mut Vec<(PPose, SharedShape)>,
) -> Result<(), PlanError> {
    let bad = |reason: String| PlanError::Obstacle {
        name: what.to_owned(),
        reason,
    };
    let positive =
        |name: &'static str, v: Real| param::positive(name, v).map_err(|e| bad(e.to_string()));
    let leaf = match shape {
        ObstacleShape::Box { half_extents } => {
            let names = ["half_extents[0]", "half_extents[1]", "half_extents[2]"];
            for (name, h) in names.into_iter().zip(half_extents) {
                positive(name, *h)?;
            }
            SharedShape::new(Cuboid::new(PVec::new(
                half_extents[0],
                half_extents[1],
                half_extents[2],
            )))
        }
        ObstacleShape::Cylinder {
            radius,
            half_height,
        } => {
            positive("radius", *radius)?;
            positive("half_height", *half_height)?;
            // parry's cylinder runs along y: turn it onto z.
            let turn = PPose::from_parts(
                PVec::ZERO,
                parry3d_f64::glamx::DQuat::from_rotation_x(std::f64::consts::FRAC_PI_2),
            );
            out.push((
                at * turn,
                SharedShape::new(Cylinder::new(*half_height, *radius)),
            ));
            return Ok(());
        }
        ObstacleShape::Compound { parts } => {
            if parts.is_empty() {
                return Err(bad("a compound needs at least one part".into()));
            }
            for (i, p) in parts.iter().enumerate() {
                build(
                    &p.shape,
                    at * to_parry(&p.pose),
                    &format!("{what}.parts[{i}]"),
                    out,
                )?;
            }
            return Ok(());
        }
        ObstacleShape::Capsule { a, b, radius } => {
            positive("radius", *radius)?;
            if a.iter().chain(b).any(|v| !v.is_finite()) {
                return Err(bad("a capsule end is not finite".into()));
            }
            SharedShape::new(Capsule::new(
                PVec::new(a[0], a[1], a[2]),
                PVec::new(b[0], b[1], b[2]),
                *radius,
            ))
        }
        ObstacleShape::Convex { points } => {
            if points.iter().flatten().any(|v| !v.is_finite()) {
                return Err(bad("a point is not finite".into()));
            }
            let v: Vec<PVec> = points.iter().map(|p| PVec::new(p[0], p[1], p[2])).collect();
            SharedShape::convex_hull(&v)
                .ok_or_else(|| bad("the points have no 3-D convex hull".into()))?
        }
        ObstacleShape::Mesh {
            vertices,
            triangles,
        } => {
            if vertices.iter().flatten().any(|v| !v.is_finite()) {
                return Err(bad("a vertex is not finite".into()));
            }
            if triangles.is_empty()
                || triangles
                    .iter()
                    .flatten()
                    .any(|&i| i as usize >= vertices.len())
            {
                return Err(bad(
                    "triangles must be non-empty and index existing vertices".into(),
                ));
            }
            let v: Vec<PVec> = vertices
                .iter()
                .map(|p| PVec::new(p[0], p[1], p[2]))
                .collect();
            SharedShape::trimesh(v, triangles.clone())
                .map_err(|e| bad(format!("invalid mesh: {e:?}")))?
        }
    };
    out.push((at, leaf));
    Ok(())
}

/// One capsule of the robot: its module, end points (world, m) and radius (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobotCapsule {
    /// Module (section) index.
    pub module: usize,
    /// Start of the axis, m.
    pub a: cc_kinematics::Point,
    /// End of the axis, m.
    pub b: cc_kinematics::Point,
    /// Radius, m (body radius plus the chord's sagitta).
    pub radius: Real,
}

/// The robot as capsules for a configuration (world frame, with `base` in front of the
/// robot's own base pose).
pub fn robot_capsules<S: SectionShape>(
    robot: &Robot,
    q: &[S],
    base: &Pose,
) -> Result<Vec<RobotCapsule>, PlanError> {
    robot_capsules_with(robot, q, base, CAPSULES_PER_MODULE)
}

/// [`robot_capsules`] with `per_module` capsules per module (at least one): more capsules
/// hug the arc closer (the sagitta inflation falls as `1/per_module²`) at a proportional
/// cost per query.
pub fn robot_capsules_with<S: SectionShape>(
    robot: &Robot,
    q: &[S],
    base: &Pose,
    per_module: usize,
) -> Result<Vec<RobotCapsule>, PlanError> {
    at_least_one("per_module", per_module)?;
    let samples = robot.backbone(q, per_module)?;
    let mut out = Vec::with_capacity(q.len() * (per_module + 1));
    for w in samples.windows(2) {
        let m = w[0].section;
        if w[1].section != m {
            // The rigid connector between two modules: straight, at the body radius.
            out.push(RobotCapsule {
                module: m,
                a: base * w[0].point(),
                b: base * w[1].point(),
                radius: robot.sections()[m].body_radius(),
            });
            continue;
        }
        let arc: ArcParams = q[m].arc_params();
        let sag = cc_kinematics::urdf::sagitta(arc.length, arc.bend_angle(), per_module);
        out.push(RobotCapsule {
            module: m,
            a: base * w[0].point(),
            b: base * w[1].point(),
            radius: robot.sections()[m].body_radius() + sag,
        });
    }
    // The last connector, up to the tool frame.
    if let Some(last) = samples.last() {
        let tip: cc_kinematics::Point = robot.tip_pose(q)?.translation.vector.into();
        if (tip - last.point()).norm() > 0.0 {
            out.push(RobotCapsule {
                module: last.section,
                a: base * last.point(),
                b: base * tip,
                radius: robot.sections()[last.section].body_radius(),
            });
        }
    }
    Ok(out)
}

/// Nearest approach between the robot and a scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Clearance {
    /// Smallest distance between any capsule and any obstacle, m (0 when touching or
    /// penetrating).
    pub distance: Real,
    /// Which obstacle.
    pub obstacle: usize,
    /// Which module.
    pub module: usize,
    /// Closest points (robot, obstacle), world frame, m.
    pub points: (cc_kinematics::Point, cc_kinematics::Point),
}

/// Obstacles with their parry shapes and bounding boxes precomputed.
#[derive(Clone)]
pub struct Scene {
    obstacles: Vec<Obstacle>,
    /// Leaf shapes of all obstacles: (obstacle index, world pose, shape, bounding box).
    shapes: Vec<(usize, PPose, SharedShape, Aabb)>,
}

impl std::fmt::Debug for Scene {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Scene")
            .field("obstacles", &self.obstacles)
            .finish()
    }
}

impl Scene {
    /// Validates the obstacles and builds their shapes.
    pub fn new(obstacles: Vec<Obstacle>) -> Result<Self, PlanError> {
        let mut shapes = Vec::with_capacity(obstacles.len());
        let mut leaves = Vec::new();
        for (i, o) in obstacles.iter().enumerate() {
            let name = if o.name.is_empty() {
                format!("obstacles[{i}]")
            } else {
                o.name.clone()
            };
            leaves.clear();
            build(&o.shape, to_parry(&o.pose), &name, &mut leaves)?;
            for (pose, shape) in leaves.drain(..) {
                let aabb = shape.compute_aabb(&pose);
                shapes.push((i, pose, shape, aabb));
            }
        }
        Ok(Self { obstacles, shapes })
    }

    /// The obstacles.
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }

    /// The first (capsule, obstacle) pair that intersects, if any: `(module, obstacle)`.
    /// Bounding boxes prune the pairs before the exact test.
    pub fn first_collision(&self, capsules: &[RobotCapsule]) -> Option<(usize, usize)> {
        for c in capsules {
            let (shape, pose, aabb) = capsule_shape(c);
            for (j, opose, oshape, oaabb) in &self.shapes {
                if !aabb.intersects(oaabb) {
                    continue;
                }
                let hit = query::intersection_test(&pose, &shape, opose, oshape.as_ref());
                if hit.map(|h| h.intersecting).unwrap_or(true) {
                    return Some((c.module, *j));
                }
            }
        }
        None
    }

    /// Whether one capsule intersects (touches or penetrates) any obstacle.
    pub fn intersects(&self, capsule: &RobotCapsule) -> bool {
        let (shape, pose, aabb) = capsule_shape(capsule);
        self.shapes.iter().any(|(_, opose, oshape, oaabb)| {
            aabb.intersects(oaabb)
                && query::intersection_test(&pose, &shape, opose, oshape.as_ref())
                    .map(|h| h.intersecting)
                    .unwrap_or(true)
        })
    }

    /// Whether a point (world frame, m) is inside any obstacle (meshes count as surfaces).
    /// Only the obstacles whose bounding boxes (loosened by [`BOUNDS_MARGIN`]) hold the point
    /// are queried.
    pub fn contains(&self, p: &cc_kinematics::Point) -> bool {
        let v = PVec::new(p.x, p.y, p.z);
        self.shapes.iter().any(|(_, pose, shape, aabb)| {
            aabb.loosened(BOUNDS_MARGIN).contains_local_point(v)
                && shape.as_ref().contains_point(pose, v)
        })
    }

    /// An axis-aligned box (world frame, m: lower and upper corners) holding every obstacle,
    /// loosened by [`BOUNDS_MARGIN`]: no point outside it is [`Scene::contains`]ed. `None`
    /// for an empty scene.
    pub fn bounds(&self) -> Option<(cc_kinematics::Point, cc_kinematics::Point)> {
        let mut all = self.shapes.iter().map(|s| s.3);
        let first = all.next()?;
        let b = all.fold(first, |a, b| a.merged(&b)).loosened(BOUNDS_MARGIN);
        Some((from_vec(b.mins), from_vec(b.maxs)))
    }

    /// The nearest approach of the robot to the scene (`None` for an empty scene): the
    /// smallest capsule–obstacle distance, and the closest points of that pair from parry's
    /// contact query (both on the capsule axis when the query is unsupported).
    pub fn clearance(&self, capsules: &[RobotCapsule]) -> Option<Clearance> {
        let mut best: Option<(Real, usize, &RobotCapsule)> = None;
        for c in capsules {
            let (shape, pose, _) = capsule_shape(c);
            for (k, (_, opose, oshape, _)) in self.shapes.iter().enumerate() {
                // Unsupported pairs (none among our shapes) count as touching.
                let d = query::distance(&pose, &shape, opose, oshape.as_ref())
                    .map_or(0.0, |r| r.distance);
                if best.is_none_or(|b| d < b.0) {
                    best = Some((d, k, c));
                }
            }
        }
        let (distance, leaf, c) = best?;
        let (shape, pose, _) = capsule_shape(c);
        let (obstacle, opose, oshape, _) = &self.shapes[leaf];
        let obstacle = *obstacle;
        let points = match query::contact(&pose, &shape, opose, oshape.as_ref(), distance + 1e-6) {
            Ok(Some(k)) => (from_vec(k.point1), from_vec(k.point2)),
            _ => (c.a, c.a),
        };
        Some(Clearance {
            distance,
            obstacle,
            module: c.module,
            points,
        })
    }
}

/// A parry capsule for a robot capsule, at the identity pose, and its AABB.
fn capsule_shape(c: &RobotCapsule) -> (Capsule, PPose, Aabb) {
    let a = to_vec(&c.a.coords);
    let b = to_vec(&c.b.coords);
    let cap = Capsule::new(a, b, c.radius);
    let pose = PPose::IDENTITY;
    let aabb = cap.compute_aabb(&pose);
    (cap, pose, aabb)
}
