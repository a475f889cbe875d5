//! Objects to wrap: bottles, boxes and teapots as parry shapes, parameterised by size.
//!
//! Each object is built in its own frame: origin at the centre of its bottom face, `z` up.
//! The families follow section 5.2 (Fig. 5.4c, Tables 5.1/5.2):
//!
//! * **bottle** — a cylinder of the given diameter and height; with a [`Neck`], the body
//!   narrows through a conical shoulder (its convex hull) into a neck cylinder at the top.
//! * **box** — a cuboid `size = [x, y, z]`.
//! * **teapot** — inside the bounding box `size = [x, y, z]` (`x` from handle to spout,
//!   `z` up): a body (the convex hull of a flat-bottomed ellipsoid, 55 % of `x`, the full
//!   `y`, 80 % of `z`), a handle (a half ring of capsules on the −x side), a spout (a capsule
//!   rising towards +x) and a lid knob reaching `z`. The proportions are ours; the
//!   dissertation shows photographs only.
//!
//! # Placement next to the arm
//! [`WrapObject::placement`] puts an object where Fig. 5.4 has it, unless the caller gives
//! a pose. The arm's base frame has `z` along the straight arm; planar wraps bend towards
//! `+x` in the base `x`–`z` plane. The object stands upright with its `z` along base `+y`
//! (the arm lies on its side next to it), its `x` along base `+z`, and the wrap plane
//! `y = 0` cuts it at half its height. A teapot is then turned by [`TEAPOT_YAW`] so that its
//! spout points at the arm and its handle away (with the spout–handle axis along the arm
//! both hide behind the body, and planar wraps confuse teapots with boxes; see
//! [`classify`](crate::classify)). The bounding box's near side is [`PLACEMENT_GAP`] from the
//! straight, fully contracted arm's surface, and it starts [`PLACEMENT_SETBACK`] beyond the
//! base of the first wrapping section. The dissertation does not give the placement; these
//! are ours.

use crate::collision::{Obstacle, ObstacleShape, Part};
use crate::error::PlanError;
use cc_kinematics::nalgebra::{Matrix3, Rotation3, Translation3, Vector3};
use cc_kinematics::param;
use cc_kinematics::{Pose, Real};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Gap between the straight arm's surface and the object's near side, m.
pub const PLACEMENT_GAP: Real = 0.01;
/// Distance along the arm from the first wrapping section's base to the object, m.
pub const PLACEMENT_SETBACK: Real = 0.02;
/// Default turn of a teapot about its vertical axis, rad: its spout points at the arm.
pub const TEAPOT_YAW: Real = -std::f64::consts::FRAC_PI_2;

/// The three object families of section 5.2.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ObjectClass {
    /// Bottles (cylinders, optionally with a neck).
    Bottle,
    /// Boxes (cuboids).
    Box,
    /// Teapots (body, handle, spout).
    Teapot,
}

impl ObjectClass {
    /// All classes, in label order.
    pub const ALL: [Self; 3] = [Self::Bottle, Self::Box, Self::Teapot];

    /// The class name as in JSON (`"bottle"`, `"box"`, `"teapot"`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Bottle => "bottle",
            Self::Box => "box",
            Self::Teapot => "teapot",
        }
    }

    /// Label index (position in [`ObjectClass::ALL`]).
    pub fn index(self) -> usize {
        self as usize
    }
}

/// A bottle neck.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Neck {
    /// Neck diameter, m (smaller than the bottle's).
    pub diameter: Real,
    /// Length of shoulder plus neck, m (the top part of the bottle's height).
    pub length: Real,
}

/// An object's shape and size, as `cctk` reads it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ObjectSpec {
    /// A bottle.
    Bottle {
        /// Body diameter, m.
        diameter: Real,
        /// Height, m.
        height: Real,
        /// Optional neck.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        neck: Option<Neck>,
    },
    /// A box of `size = [x, y, z]`, m.
    Box {
        /// Edge lengths, m.
        size: [Real; 3],
    },
    /// A teapot inside the bounding box `size = [x, y, z]`, m.
    Teapot {
        /// Bounding box, m (`x` handle to spout, `z` up).
        size: [Real; 3],
    },
}

/// An object and, optionally, its pose in the arm's base frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WrapObject {
    /// Shape and size.
    #[serde(flatten)]
    pub spec: ObjectSpec,
    /// Base ← object pose (bottom-face centre, `z` up). `None`: the default placement.
    #[serde(
        default,
        with = "cc_kinematics::pose_serde::option",
        skip_serializing_if = "Option::is_none"
    )]
    pub pose: Option<Pose>,
}

impl ObjectSpec {
    /// The object's class.
    pub fn class(&self) -> ObjectClass {
        match self {
            Self::Bottle { .. } => ObjectClass::Bottle,
            Self::Box { .. } => ObjectClass::Box,
            Self::Teapot { .. } => ObjectClass::Teapot,
        }
    }

    /// Bounding box `[x, y, z]` of the object in its own frame, m.
    pub fn size(&self) -> [Real; 3] {
        match self {
            Self::Bottle {
                diameter, height, ..
            } => [*diameter, *diameter, *height],
            Self::Box { size } | Self::Teapot { size } => *size,
        }
    }

    /// Checks every dimension: positive and finite, at most 5 m (a tabletop object), and a
    /// bottle's neck narrower and shorter than the bottle.
    ///
    /// # Errors
    /// [`PlanError::Obstacle`] naming the object class, the dimension and its rule.
    pub fn validate(&self) -> Result<(), PlanError> {
        let bad = |reason: String| PlanError::Obstacle {
            name: self.class().name().to_owned(),
            reason,
        };
        let check = |name: &'static str, v: Real| {
            param::positive(name, v)
                .and_then(|v| {
                    param::at_most(name, v, 5.0, "is not a tabletop object (at most 5 m)")
                })
                .map_err(|e| bad(e.to_string()))
        };
        match self {
            Self::Bottle {
                diameter,
                height,
                neck,
            } => {
                check("diameter", *diameter)?;
                check("height", *height)?;
                if let Some(n) = neck {
                    check("neck.diameter", n.diameter)?;
                    check("neck.length", n.length)?;
                    if !(n.diameter < *diameter && n.length < *height) {
                        return Err(bad(format!(
                            "neck diameter must be in (0, {diameter}) and length in (0, {height}), got {} and {}",
                            n.diameter, n.length
                        )));
                    }
                }
            }
            Self::Box { size } | Self::Teapot { size } => {
                for (name, v) in ["size[0]", "size[1]", "size[2]"].into_iter().zip(size) {
                    check(name, *v)?;
                }
            }
        }
        Ok(())
    }

    /// The object as an obstacle in its own frame (bottom-face centre, `z` up).
    pub fn shape(&self) -> Result<ObstacleShape, PlanError> {
        self.validate()?;
        Ok(match self {
            Self::Bottle {
                diameter,
                height,
                neck,
            } => bottle(*diameter, *height, neck.as_ref()),
            Self::Box { size } => ObstacleShape::Compound {
                parts: vec![Part {
                    pose: lift(size[2] / 2.0),
                    shape: ObstacleShape::Box {
                        half_extents: [size[0] / 2.0, size[1] / 2.0, size[2] / 2.0],
                    },
                }],
            },
            Self::Teapot { size } => teapot(*size),
        })
    }
}

fn lift(z: Real) -> Pose {
    Pose::from_parts(Translation3::new(0.0, 0.0, z), Rotation3::identity())
}

fn bottle(d: Real, h: Real, neck: Option<&Neck>) -> ObstacleShape {
    let r = d / 2.0;
    let Some(n) = neck else {
        return ObstacleShape::Compound {
            parts: vec![Part {
                pose: lift(h / 2.0),
                shape: ObstacleShape::Cylinder {
                    radius: r,
                    half_height: h / 2.0,
                },
            }],
        };
    };
    // Body up to the shoulder, a conical shoulder over half the neck length, then the neck.
    let body = h - n.length;
    let shoulder = n.length / 2.0;
    let rn = n.diameter / 2.0;
    let ring = |radius: Real, z: Real| {
        (0..16).map(move |k| {
            let a = 2.0 * PI * k as Real / 16.0;
            [radius * a.cos(), radius * a.sin(), z]
        })
    };
    // The hull's 16-gon is inscribed: scale it so that its flats reach the true radius.
    let out = 1.0 / (PI / 16.0).cos();
    let points = ring(r * out, body)
        .chain(ring(rn * out, body + shoulder))
        .collect();
    ObstacleShape::Compound {
        parts: vec![
            Part {
                pose: lift(body / 2.0),
                shape: ObstacleShape::Cylinder {
                    radius: r,
                    half_height: body / 2.0,
                },
            },
            Part {
                pose: Pose::identity(),
                shape: ObstacleShape::Convex { points },
            },
            Part {
                pose: lift(body + shoulder + (n.length - shoulder) / 2.0),
                shape: ObstacleShape::Cylinder {
                    radius: rn,
                    half_height: (n.length - shoulder) / 2.0,
                },
            },
        ],
    }
}

fn teapot([x, y, z]: [Real; 3]) -> ObstacleShape {
    // Body: a flat-bottomed ellipsoid.
    let (ax, ay, az) = (0.275 * x, y / 2.0, 0.4 * z);
    let cx = -x / 2.0 + 0.2 * x + ax;
    let cz = az;
    // Seven rings of twelve points and the top pole; the lower rings are flattened onto
    // z = 0. (Fewer hull points make each GJK support query cheaper.)
    let mut points = vec![[cx, 0.0, cz + az]];
    for i in 1..8 {
        let el = -PI / 2.0 + PI * i as Real / 8.0;
        for k in 0..12 {
            let a = 2.0 * PI * k as Real / 12.0;
            let pz = (cz + az * el.sin()).max(0.0);
            points.push([cx + ax * el.cos() * a.cos(), ay * el.cos() * a.sin(), pz]);
        }
    }
    let mut parts = vec![Part {
        pose: Pose::identity(),
        shape: ObstacleShape::Convex { points },
    }];
    // Handle: a half ring in the x–z plane from the body's back out to x = -x/2.
    let tube = (0.05 * z).clamp(0.004, 0.02);
    let (hr, hz) = (0.2 * z, 0.45 * z);
    let at_body = cx - 0.8 * ax;
    let reach = at_body - (-x / 2.0 + tube);
    // t from -π/2 (bottom, at the body) through 0 (farthest back) to π/2 (top, at the body).
    let ring_point = |t: Real| [at_body - reach * t.cos(), 0.0, hz + hr * t.sin()];
    for k in 0..6 {
        let t0 = -PI / 2.0 + PI * k as Real / 6.0;
        let t1 = -PI / 2.0 + PI * (k + 1) as Real / 6.0;
        parts.push(Part {
            pose: Pose::identity(),
            shape: ObstacleShape::Capsule {
                a: ring_point(t0),
                b: ring_point(t1),
                radius: tube,
            },
        });
    }
    // Spout: from the body's front, low, up to the box's +x face.
    let sr = (0.06 * z).clamp(0.004, 0.025);
    parts.push(Part {
        pose: Pose::identity(),
        shape: ObstacleShape::Capsule {
            a: [cx + 0.7 * ax, 0.0, 0.3 * z],
            b: [x / 2.0 - sr, 0.0, 0.75 * z],
            radius: sr,
        },
    });
    // Lid knob up to the top.
    let kr = (0.08 * z).min(0.25 * y).max(0.004);
    parts.push(Part {
        pose: Pose::identity(),
        shape: ObstacleShape::Capsule {
            a: [cx, 0.0, 0.75 * z],
            b: [cx, 0.0, z - kr],
            radius: kr,
        },
    });
    ObstacleShape::Compound { parts }
}

impl WrapObject {
    /// An object at its default placement.
    pub fn new(spec: ObjectSpec) -> Self {
        Self { spec, pose: None }
    }

    /// The default base ← object pose next to an arm whose first wrapping section starts at
    /// `z_start` along the base `z` axis and has body radius `body_radius` (module docs).
    pub fn placement(spec: &ObjectSpec, z_start: Real, body_radius: Real) -> Pose {
        let [sx, sy, sz] = spec.size();
        let yaw = if matches!(spec, ObjectSpec::Teapot { .. }) {
            TEAPOT_YAW
        } else {
            0.0
        };
        // Object x → base z, object y → base x, object z → base y (a rotation: det = +1),
        // then turned about the object's vertical axis by `yaw`.
        let r = Matrix3::new(0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0)
            * Rotation3::from_axis_angle(&Vector3::z_axis(), yaw).into_inner();
        // Half extents of the turned bounding box along base x and z.
        let h = Vector3::new(sx / 2.0, sy / 2.0, sz / 2.0);
        let hb = r.abs() * h;
        let centre_x = body_radius + PLACEMENT_GAP + hb.x;
        let centre_z = z_start + PLACEMENT_SETBACK + hb.z;
        Pose::from_parts(
            Translation3::from(Vector3::new(centre_x, -sz / 2.0, centre_z)),
            Rotation3::from_matrix_unchecked(r),
        )
    }

    /// The object as a named obstacle at `pose` (base ← object).
    pub fn obstacle_at(&self, pose: Pose) -> Result<Obstacle, PlanError> {
        Ok(Obstacle {
            name: self.spec.class().name().to_owned(),
            pose,
            shape: self.spec.shape()?,
        })
    }
}

/// Size ranges of the simulated object families (metres), from which training and test
/// objects are drawn uniformly. They bracket the real objects of Tables 5.1 and 5.2.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ObjectFamilies {
    /// Bottle diameter range, m.
    pub bottle_diameter: [Real; 2],
    /// Bottle height range, m.
    pub bottle_height: [Real; 2],
    /// Probability that a bottle has a neck.
    pub bottle_neck_probability: Real,
    /// Box edge ranges `[x, y, z]`, m.
    pub box_size: [[Real; 2]; 3],
    /// Teapot bounding-box ranges `[x, y, z]`, m.
    pub teapot_size: [[Real; 2]; 3],
}

impl Default for ObjectFamilies {
    fn default() -> Self {
        Self {
            bottle_diameter: [0.06, 0.10],
            bottle_height: [0.18, 0.30],
            bottle_neck_probability: 0.5,
            box_size: [[0.10, 0.30], [0.08, 0.24], [0.14, 0.30]],
            teapot_size: [[0.18, 0.27], [0.13, 0.20], [0.14, 0.24]],
        }
    }
}

impl ObjectFamilies {
    /// A random object of `class`.
    pub fn sample<R: rand::Rng + ?Sized>(&self, class: ObjectClass, rng: &mut R) -> ObjectSpec {
        let mut u = |r: [Real; 2]| r[0] + (r[1] - r[0]) * rng.random::<Real>();
        match class {
            ObjectClass::Bottle => {
                let diameter = u(self.bottle_diameter);
                let height = u(self.bottle_height);
                let neck = (u([0.0, 1.0]) < self.bottle_neck_probability).then(|| Neck {
                    diameter: diameter * u([0.3, 0.5]),
                    length: height * u([0.25, 0.35]),
                });
                ObjectSpec::Bottle {
                    diameter,
                    height,
                    neck,
                }
            }
            ObjectClass::Box => ObjectSpec::Box {
                size: self.box_size.map(&mut u),
            },
            ObjectClass::Teapot => ObjectSpec::Teapot {
                size: self.teapot_size.map(&mut u),
            },
        }
    }
}
