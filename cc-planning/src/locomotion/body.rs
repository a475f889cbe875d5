//! The snake's body: modules in series, a head board, wheels, masses, and how the body rests
//! on the ground.
//!
//! # Frames
//! The body frame is the robot base frame at the tail end: `z` along the straight body
//! (towards the head), `x` the bending direction `φ = 0` (so the serpentine gait, which bends
//! in `φ = 0`, bends in the ground plane), `y` up in the straight body's resting pose; the
//! wheels hang below, along `−y`. Module `i`'s rigid base (controller board and motors,
//! [`SnakeBody::rigid_length`]) is followed by its origami arc and then the next module's
//! base; the head board follows the last arc.
//!
//! # Contact candidates
//! * Two wheels per axle (left and right, [`SnakeBody::wheel_track`] apart), one axle under
//!   every module's rigid base and one under the head board, reaching
//!   [`SnakeBody::wheel_drop`] below the shell. A wheel rolls along its base's axis while its
//!   axle is within [`SnakeBody::wheel_tilt_max`] of level; otherwise it scrapes like the shell.
//! * The shell: rings of points of the body radius around the backbone (at every rigid base,
//!   at [`SnakeBody::shell_rings_per_module`] places along every arc and at the head), with
//!   isotropic friction. Rings of [`SnakeBody::shell_points_per_ring`] points make the tube a
//!   prism; a 12-sided one rolls 1.1 % shorter per turn than the circle.
//!
//! # Resting on the ground (quasi-static)
//! [`settle`] finds the ground plane in the body frame: starting from the previous step's
//! plane, the body tips about the point or edge of its support nearest to its centre of mass
//! until the centre of mass projects inside the support (the supporting plane of the candidates
//! rolls over the convex hull, one contact at a time). Candidates within
//! [`SnakeBody::suspension_travel`] of that plane are loaded, as by springs whose share fades
//! linearly to zero over the travel: the loads minimise `Σ N_k² / w_k` (`w_k = 1 − gap_k /
//! travel`) under force and moment balance, which is what equal linear springs under a rigid
//! body give at zero gap.

use crate::PlanError;
use cc_kinematics::nalgebra::{Matrix3, Rotation3, Unit, Vector2, Vector3};
use cc_kinematics::param::{finite, non_negative, positive};
use cc_kinematics::{Pose, Real, Robot, RobotDescription, Section, SectionShape};
use serde::{Deserialize, Serialize};

use super::contact::ContactFriction;

/// Standard gravity, m/s².
pub const GRAVITY: Real = 9.81;

/// Friction coefficients of the body (dimensionless). The dissertation gives none; the
/// defaults are typical values, named here so that a study can vary them.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FrictionParams {
    /// A wheel's resistance along its rolling direction, `μ_r` (default: `0.05`, small hard
    /// wheels with plain axles on a floor: rolling resistance plus axle friction).
    pub wheel_rolling: Real,
    /// A wheel's sideways sliding coefficient, `μ_l` (default: `0.5`, plastic or rubber on a
    /// floor).
    pub wheel_lateral: Real,
    /// The shell's (PET film, board edges) isotropic coefficient (default: `0.3`).
    pub shell: Real,
}

impl Default for FrictionParams {
    fn default() -> Self {
        Self {
            wheel_rolling: 0.05,
            wheel_lateral: 0.5,
            shell: 0.3,
        }
    }
}

impl FrictionParams {
    /// Every contact isotropic with coefficient `mu` (wheels included).
    pub const fn isotropic(mu: Real) -> Self {
        Self {
            wheel_rolling: mu,
            wheel_lateral: mu,
            shell: mu,
        }
    }

    /// Checks every coefficient.
    ///
    /// # Errors
    /// [`PlanError::Setting`] naming the first coefficient that is negative or not finite,
    /// or a wheel with both coefficients zero.
    pub fn validate(&self) -> Result<(), PlanError> {
        non_negative("friction.wheel_rolling", self.wheel_rolling)?;
        non_negative("friction.wheel_lateral", self.wheel_lateral)?;
        positive("friction.shell", self.shell)?;
        positive(
            "friction.wheel_rolling + friction.wheel_lateral",
            self.wheel_rolling + self.wheel_lateral,
        )?;
        Ok(())
    }
}

/// The snake: modules, head board, wheels, masses, friction (SI units).
///
/// [`SnakeBody::default`] is [`SnakeBody::orisnake`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SnakeBody {
    /// Geometry and limits of one module (tendon radius and angles, routing, length and bend
    /// limits, body radius). Default: [`Section::origami_gen2`] (see [`SnakeBody::orisnake`]).
    pub module: Section,
    /// Number of modules (default: `4`).
    pub modules: usize,
    /// Backbone length every module holds during the gaits, m (default: `0.08`, the module's
    /// shortest).
    pub module_length: Real,
    /// Length of each module's rigid base (plates, controller board), m (default: `0.01`).
    pub rigid_length: Real,
    /// Mass of one module, kg (default: `0.135`, Table 3.1).
    pub module_mass: Real,
    /// Fraction of a module's mass in its rigid base; the rest is spread along the arc
    /// (default: `0.5526`, Table 3.1's motors and board, `(38.1 + 36.5) / 135`).
    pub rigid_mass_fraction: Real,
    /// Length of the head board, m (default: `0.04`).
    pub head_length: Real,
    /// Mass of the head board, kg (default: `0.05`, assumed: a master controller board).
    pub head_mass: Real,
    /// Distance between the two wheels of an axle, m (default: `0.06`).
    pub wheel_track: Real,
    /// How far a wheel's contact point reaches below the shell, m (default: `0.01`).
    pub wheel_drop: Real,
    /// Largest tilt of an axle from level at which its wheels roll, rad (default: 30°).
    pub wheel_tilt_max: Real,
    /// Suspension travel: wheels this close to the ground plane carry load, m
    /// (default: `0.005`).
    pub suspension_travel: Real,
    /// The shell's compliance: shell points this close to the ground plane carry load, m
    /// (default: `0.001`).
    pub shell_compliance: Real,
    /// Fabrication twist of every module's top plate about the module axis, rad (default:
    /// `0`; the dissertation's discussion of section 5.1 blames such twists, held by the
    /// module's high torsional stiffness, for wheels that did not touch the ground).
    pub module_twist: Real,
    /// Friction coefficients.
    pub friction: FrictionParams,
    /// Shell rings along each arc (default: `4`).
    pub shell_rings_per_module: usize,
    /// Points per shell ring (default: `12`).
    pub shell_points_per_ring: usize,
}

impl Default for SnakeBody {
    fn default() -> Self {
        Self::orisnake()
    }
}

impl SnakeBody {
    /// The OriSnake of section 5.1: four origami modules in series with a head board and
    /// passive wheels.
    ///
    /// The dissertation gives the number of modules, the head board and the wheels, and the
    /// body length only through its speeds (40.5 mm/s is 0.1 body lengths per second and
    /// 35 mm/s is 0.09: about 0.40 m). The rest is taken as follows:
    /// * **Module.** The second-generation module ([`Section::origami_gen2`], Table 3.1:
    ///   8 cm diameter, tendons at 4 cm, one chord per tendon, 95.5° bend limit). The chapter's
    ///   searches command β = 45° and 60° and report them apart; the first-generation module
    ///   (Table 2.2, 38.2°) cannot bend that far (its tendons at 3.5 cm would leave nothing of
    ///   a 3 cm module at 60°), Table 3.1's can.
    /// * **Length.** Each module is held at its shortest backbone length, 8 cm, and its rigid
    ///   base (plates, board) is the presets' 10 mm connector: four modules and a 4 cm head
    ///   board then make the dissertation's 0.40 m.
    /// * **Masses.** 135 g per module (Table 3.1), its motors and board (38.1 + 36.5 g) in the
    ///   rigid base, its origami body and wires (48 + 12.4 g) along the arc; head board 50 g
    ///   (assumed).
    /// * **Wheels.** An axle under every rigid base and under the head, 6 cm track, 1 cm below
    ///   the shell, on a 5 mm suspension (the dissertation's "simple but effective suspension
    ///   system ... for constant contact").
    /// * **Friction.** [`FrictionParams::default`].
    pub fn orisnake() -> Self {
        Self {
            module: Section::origami_gen2(),
            modules: 4,
            module_length: 0.08,
            rigid_length: 0.01,
            module_mass: 0.135,
            rigid_mass_fraction: (38.1 + 36.5) / 135.0,
            head_length: 0.04,
            head_mass: 0.05,
            wheel_track: 0.06,
            wheel_drop: 0.01,
            wheel_tilt_max: 30f64.to_radians(),
            suspension_travel: 0.005,
            shell_compliance: 0.001,
            module_twist: 0.0,
            friction: FrictionParams::default(),
            shell_rings_per_module: 4,
            shell_points_per_ring: 12,
        }
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`PlanError::Setting`] naming the first bad field; [`PlanError::InvalidRobot`] when the
    /// module geometry is invalid or the module length is outside its range.
    pub fn validate(&self) -> Result<(), PlanError> {
        self.module
            .validate("module")
            .map_err(|e| PlanError::InvalidRobot {
                reason: e.to_string(),
            })?;
        crate::error::at_least_one("modules", self.modules)?;
        cc_kinematics::param::at_most("modules", self.modules as Real, 64.0, "must be at most 64")?;
        positive("module_length [m]", self.module_length)?;
        if self.module_length < self.module.length_min - cc_kinematics::LIMIT_SLACK
            || self.module_length > self.module.length_max + cc_kinematics::LIMIT_SLACK
        {
            return Err(PlanError::InvalidRobot {
                reason: format!(
                    "module_length {} m is outside the module's range [{}, {}] m",
                    self.module_length, self.module.length_min, self.module.length_max
                ),
            });
        }
        non_negative("rigid_length [m]", self.rigid_length)?;
        positive("module_mass [kg]", self.module_mass)?;
        cc_kinematics::param::fraction("rigid_mass_fraction", self.rigid_mass_fraction)?;
        non_negative("head_length [m]", self.head_length)?;
        non_negative("head_mass [kg]", self.head_mass)?;
        positive("wheel_track [m]", self.wheel_track)?;
        non_negative("wheel_drop [m]", self.wheel_drop)?;
        positive("wheel_tilt_max [rad]", self.wheel_tilt_max)?;
        cc_kinematics::param::at_most(
            "wheel_tilt_max [rad]",
            self.wheel_tilt_max,
            std::f64::consts::FRAC_PI_2,
            "must be at most pi/2",
        )?;
        positive("suspension_travel [m]", self.suspension_travel)?;
        positive("shell_compliance [m]", self.shell_compliance)?;
        finite("module_twist [rad]", self.module_twist)?;
        self.friction.validate()?;
        crate::error::at_least_one("shell_rings_per_module", self.shell_rings_per_module)?;
        if self.shell_points_per_ring < 3 {
            return Err(PlanError::Setting {
                name: "shell_points_per_ring",
                value: self.shell_points_per_ring as Real,
                reason: "must be at least 3",
            });
        }
        Ok(())
    }

    /// Length of the straight body, tail to head, m.
    pub fn length(&self) -> Real {
        self.modules as Real * (self.rigid_length + self.module_length) + self.head_length
    }

    /// Total mass, kg.
    pub fn mass(&self) -> Real {
        self.modules as Real * self.module_mass + self.head_mass
    }

    /// The body as a [`Robot`]: base at the tail's rigid base end (`z` offset by
    /// `rigid_length`), every connector the next module's rigid base (and the fabrication
    /// twist), the last connector the head board. Frames as in the module docs.
    ///
    /// # Errors
    /// As [`Self::validate`].
    pub fn robot(&self) -> Result<Robot, PlanError> {
        self.validate()?;
        let twist = Rotation3::from_axis_angle(&Vector3::z_axis(), self.module_twist);
        let sections = (0..self.modules)
            .map(|i| {
                let length = if i + 1 == self.modules {
                    self.head_length
                } else {
                    self.rigid_length
                };
                let mut s = self.module.clone();
                s.connector = Pose::from_parts(Vector3::new(0.0, 0.0, length).into(), twist);
                s
            })
            .collect();
        Robot::new(RobotDescription {
            name: Some("orisnake".to_owned()),
            base: cc_kinematics::math::z_offset(self.rigid_length),
            sections,
            actuation: None,
        })
        .map_err(|e| PlanError::InvalidRobot {
            reason: e.to_string(),
        })
    }
}

/// What a contact candidate is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CandidateKind {
    /// A wheel; its axle belongs to rigid base `axle` (the head's axle is number `modules`).
    Wheel {
        /// Axle index, tail first.
        axle: usize,
    },
    /// A point of the shell.
    Shell,
}

/// The body's shape at one instant, body frame (m): contact candidates and masses.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyShape {
    /// Contact candidates.
    pub candidates: Vec<Vector3<Real>>,
    /// What each candidate is.
    pub kinds: Vec<CandidateKind>,
    /// Per axle: its rolling direction (the rigid base's `z`) and its down direction (the
    /// base's `−y`), unit vectors.
    pub axles: Vec<(Vector3<Real>, Vector3<Real>)>,
    /// Centre of mass, m.
    pub com: Vector3<Real>,
    /// Total mass, kg.
    pub mass: Real,
    /// The backbone from tail to head, for drawing (rigid parts as their end points).
    pub backbone: Vec<Vector3<Real>>,
}

/// Computes [`BodyShape`]s of one body (its robot and sampling, precomputed).
#[derive(Clone, Debug)]
pub struct ShapeModel {
    body: SnakeBody,
    robot: Robot,
    ring: Vec<(Real, Real)>,
}

impl ShapeModel {
    /// The shape model of a body.
    ///
    /// # Errors
    /// As [`SnakeBody::validate`].
    pub fn new(body: &SnakeBody) -> Result<Self, PlanError> {
        let robot = body.robot()?;
        let n = body.shell_points_per_ring;
        let ring = (0..n)
            .map(|j| {
                let a = std::f64::consts::TAU * j as Real / n as Real;
                (a.cos(), a.sin())
            })
            .collect();
        Ok(Self {
            body: body.clone(),
            robot,
            ring,
        })
    }

    /// The body.
    pub fn body(&self) -> &SnakeBody {
        &self.body
    }

    /// The body as a robot ([`SnakeBody::robot`]).
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// The shape for module configurations `q` (one per module, tail first).
    ///
    /// # Errors
    /// A kinematics error for a wrong count or a non-finite configuration.
    pub fn shape<S: SectionShape>(&self, q: &[S]) -> Result<BodyShape, PlanError> {
        let b = &self.body;
        let fwd = self.robot.forward(q)?;
        let r_body = b.module.body_radius();
        let mut out = BodyShape {
            candidates: Vec::new(),
            kinds: Vec::new(),
            axles: Vec::new(),
            com: Vector3::zeros(),
            mass: 0.0,
            backbone: Vec::new(),
        };
        let mut moment = Vector3::zeros();
        let rigid_mass = b.module_mass * b.rigid_mass_fraction;
        let arc_mass = b.module_mass - rigid_mass;
        let rings = b.shell_rings_per_module;
        let add_ring = |out: &mut BodyShape, f: &Pose| {
            for &(c, s) in &self.ring {
                out.candidates
                    .push(f * cc_kinematics::Point::new(r_body * c, r_body * s, 0.0).coords);
                out.kinds.push(CandidateKind::Shell);
            }
        };
        let add_axle = |out: &mut BodyShape, f: &Pose, axle: usize| {
            for side in [-0.5, 0.5] {
                let p =
                    cc_kinematics::Point::new(side * b.wheel_track, -(r_body + b.wheel_drop), 0.0);
                out.candidates.push((f * p).coords);
                out.kinds.push(CandidateKind::Wheel { axle });
            }
            let m = f.rotation.matrix();
            out.axles.push((m.column(2).into_owned(), -m.column(1)));
        };
        out.backbone.push(Vector3::zeros());
        for (i, s) in q.iter().enumerate() {
            let base = &fwd.section_bases[i];
            // The rigid base: its centre carries its mass, a shell ring and an axle.
            let centre = base * cc_kinematics::math::z_offset(-0.5 * b.rigid_length);
            moment += rigid_mass * centre.translation.vector;
            add_ring(&mut out, &centre);
            add_axle(&mut out, &centre, i);
            out.backbone.push(base.translation.vector);
            // The arc: rings at the middles of equal parts, each with its share of the mass.
            let e = s.exp_coords();
            for j in 0..rings {
                let t = e.length * (j as Real + 0.5) / rings as Real;
                let f = base * e.sub_arc(t).transform();
                moment += arc_mass / rings as Real * f.translation.vector;
                add_ring(&mut out, &f);
            }
            for j in 1..=rings {
                let t = e.length * j as Real / rings as Real;
                out.backbone
                    .push((base * e.sub_arc(t).transform()).translation.vector);
            }
        }
        let last = fwd.tip_plates[q.len() - 1];
        let head = last * cc_kinematics::math::z_offset(0.5 * b.head_length);
        moment += b.head_mass * head.translation.vector;
        add_ring(&mut out, &head);
        add_axle(&mut out, &head, q.len());
        out.backbone.push(fwd.tip.translation.vector);
        out.mass = b.mass();
        out.com = moment / out.mass;
        Ok(out)
    }
}

/// A loaded contact of a rest.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RestContact {
    /// Candidate index.
    pub candidate: usize,
    /// Normal force, N.
    pub normal_force: Real,
}

/// How [`settle`] ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RestStatus {
    /// The centre of mass projects inside the loaded support.
    Resting,
    /// The tipping did not come to rest within its iteration limit; the last plane is kept.
    Unsettled,
}

/// The body at rest on the ground.
#[derive(Clone, Debug, PartialEq)]
pub struct Rest {
    /// Unit normal of the ground plane pointing into the ground (down), body frame.
    pub down: Unit<Vector3<Real>>,
    /// Height of the ground plane along `down`: `max_k c_k · down`, m.
    pub level: Real,
    /// Loaded contacts.
    pub contacts: Vec<RestContact>,
    /// How the tipping ended.
    pub status: RestStatus,
    /// Tipping rotations it took.
    pub tips: usize,
    /// The tipping rotations in order, body frame: each turns the body about a line through
    /// `pivot` (a point of the support it tips over, on the ground plane before the tip) until
    /// `down` is the ground normal.
    pub tipping: Vec<Tip>,
}

/// One tipping rotation of [`Rest::tipping`], body frame (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tip {
    /// A point on the axis of the rotation (the support edge or point tipped over), m.
    pub pivot: Vector3<Real>,
    /// The ground normal (pointing down) after the tip.
    pub down: Unit<Vector3<Real>>,
}

/// Points closer to the ground plane than this lie on it, m (rounding of the tipping rotation).
const ON_PLANE: Real = 1e-9;
/// Most tipping rotations per call.
const MAX_TIPS: usize = 64;

/// Lets the body come to rest on the ground from the plane `down` of the previous instant
/// (module docs), and loads the wheels within `wheel_travel` and the shell points within
/// `shell_travel` of the plane (m, both positive) with the weight `mass · g`.
pub fn settle(
    shape: &BodyShape,
    down: Unit<Vector3<Real>>,
    wheel_travel: Real,
    shell_travel: Real,
) -> Rest {
    let travel = |k: usize| match shape.kinds[k] {
        CandidateKind::Wheel { .. } => wheel_travel,
        CandidateKind::Shell => shell_travel,
    };
    let mut n = down;
    let weight = shape.mass * GRAVITY;
    let mut tips = 0;
    let mut tipping = Vec::new();
    loop {
        let level = shape
            .candidates
            .iter()
            .map(|c| c.dot(&n))
            .fold(Real::NEG_INFINITY, Real::max);
        let (a, b) = plane_basis(&n);
        let project = |c: &Vector3<Real>| Vector2::new(c.dot(&a), c.dot(&b));
        let g = project(&shape.com);
        let near: Vec<usize> = (0..shape.candidates.len())
            .filter(|&k| level - shape.candidates[k].dot(&n) <= travel(k))
            .collect();
        let near_pts: Vec<Vector2<Real>> = near
            .iter()
            .map(|&k| project(&shape.candidates[k]))
            .collect();
        if inside(&convex_hull(&near_pts), &g) || tips >= MAX_TIPS {
            let weights: Vec<Real> = near
                .iter()
                .map(|&k| (1.0 - (level - shape.candidates[k].dot(&n)) / travel(k)).max(1e-6))
                .collect();
            let loads = distribute(&near_pts, &weights, &g, weight);
            let contacts = near
                .iter()
                .zip(loads)
                .filter(|(_, l)| *l > 0.0)
                .map(|(&k, l)| RestContact {
                    candidate: k,
                    normal_force: l,
                })
                .collect();
            return Rest {
                down: n,
                level,
                contacts,
                status: if tips >= MAX_TIPS {
                    RestStatus::Unsettled
                } else {
                    RestStatus::Resting
                },
                tips,
                tipping,
            };
        }
        // Tip about the point of the rigid support nearest to the centre of mass.
        let tight: Vec<Vector2<Real>> = shape
            .candidates
            .iter()
            .filter(|c| level - c.dot(&n) <= ON_PLANE)
            .map(project)
            .collect();
        let f = nearest_on_hull(&convex_hull(&tight), &g);
        let d = g - f;
        let e = (a * d.x + b * d.y).normalize();
        let f3 = a * f.x + b * f.y + n.into_inner() * level;
        let mut best: Option<Real> = None;
        for c in &shape.candidates {
            let rel = c - f3;
            let along = rel.dot(&e);
            if along > 1e-12 {
                let height = -rel.dot(&n);
                let phi = height.max(0.0).atan2(along);
                best = Some(best.map_or(phi, |b: Real| b.min(phi)));
            }
        }
        let Some(phi) = best else {
            tips = MAX_TIPS;
            continue;
        };
        n = Unit::new_normalize(n.into_inner() * phi.cos() + e * phi.sin());
        tipping.push(Tip { pivot: f3, down: n });
        tips += 1;
    }
}

/// Two unit vectors completing `n` to a right-handed orthonormal basis.
fn plane_basis(n: &Unit<Vector3<Real>>) -> (Vector3<Real>, Vector3<Real>) {
    let helper = if n.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let a = n.cross(&helper).normalize();
    let b = n.cross(&a);
    (a, b)
}

fn cross2(o: &Vector2<Real>, a: &Vector2<Real>, b: &Vector2<Real>) -> Real {
    (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x)
}

/// Convex hull (Andrew's monotone chain), counter-clockwise, no collinear points.
fn convex_hull(points: &[Vector2<Real>]) -> Vec<Vector2<Real>> {
    let mut p: Vec<Vector2<Real>> = points.to_vec();
    p.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    p.dedup_by(|a, b| (*a - *b).norm() < 1e-12);
    if p.len() < 3 {
        return p;
    }
    let mut hull: Vec<Vector2<Real>> = Vec::with_capacity(2 * p.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &Vector2<Real>>> = if pass == 0 {
            Box::new(p.iter())
        } else {
            Box::new(p.iter().rev())
        };
        for q in iter {
            while hull.len() >= start + 2
                && cross2(&hull[hull.len() - 2], &hull[hull.len() - 1], q) <= 1e-18
            {
                hull.pop();
            }
            hull.push(*q);
        }
        hull.pop();
    }
    hull
}

/// Whether `g` lies in the hull (within [`ON_PLANE`] of a degenerate one).
fn inside(hull: &[Vector2<Real>], g: &Vector2<Real>) -> bool {
    match hull.len() {
        0 => false,
        1 | 2 => (nearest_on_hull(hull, g) - g).norm() <= ON_PLANE,
        n => (0..n).all(|i| cross2(&hull[i], &hull[(i + 1) % n], g) >= -1e-15),
    }
}

/// The point of the hull's boundary nearest to `g` (for `g` outside).
fn nearest_on_hull(hull: &[Vector2<Real>], g: &Vector2<Real>) -> Vector2<Real> {
    match hull.len() {
        0 => *g,
        1 => hull[0],
        n => {
            let edges = if n == 2 { 1 } else { n };
            let mut best = hull[0];
            let mut best_d = Real::INFINITY;
            for i in 0..edges {
                let (p, q) = (hull[i], hull[(i + 1) % n]);
                let d = q - p;
                let t = ((g - p).dot(&d) / d.norm_squared()).clamp(0.0, 1.0);
                let c = p + d * t;
                let dist = (c - g).norm_squared();
                if dist < best_d {
                    best_d = dist;
                    best = c;
                }
            }
            best
        }
    }
}

/// Loads `N_k ≥ 0` at `points` with `Σ N = weight` and `Σ N (p − g) = 0` minimising
/// `Σ N² / w` (module docs); contacts whose load would be negative are dropped in turn.
fn distribute(
    points: &[Vector2<Real>],
    weights: &[Real],
    g: &Vector2<Real>,
    weight: Real,
) -> Vec<Real> {
    let mut active: Vec<bool> = vec![true; points.len()];
    let mut loads = vec![0.0; points.len()];
    for _ in 0..=points.len() {
        // N_k = w_k λ·a_k with a_k = (1, p_k − g); solve (Σ w a aᵀ) λ = (weight, 0, 0).
        let mut m = Matrix3::zeros();
        for k in (0..points.len()).filter(|&k| active[k]) {
            let a = Vector3::new(1.0, points[k].x - g.x, points[k].y - g.y);
            m += a * a.transpose() * weights[k];
        }
        let rhs = Vector3::new(weight, 0.0, 0.0);
        // Collinear supports make m singular: the pseudo-inverse gives the least-norm loads.
        let lambda = m
            .pseudo_inverse(1e-12 * m.norm().max(1e-300))
            .map_or_else(|_| Vector3::zeros(), |inv| inv * rhs);
        let mut worst: Option<(usize, Real)> = None;
        for k in 0..points.len() {
            loads[k] = if active[k] {
                let a = Vector3::new(1.0, points[k].x - g.x, points[k].y - g.y);
                weights[k] * lambda.dot(&a)
            } else {
                0.0
            };
            if loads[k] < 0.0 && worst.is_none_or(|(_, v)| loads[k] < v) {
                worst = Some((k, loads[k]));
            }
        }
        match worst {
            None => break,
            Some((k, _)) => active[k] = false,
        }
    }
    // Rounding and dropped contacts: rescale to the weight exactly.
    for l in &mut loads {
        *l = l.max(0.0);
    }
    let total: Real = loads.iter().sum();
    if total > 0.0 {
        for l in &mut loads {
            *l *= weight / total;
        }
    }
    loads
}

/// Friction of a candidate in a rest: a wheel rolls along its axle's rolling direction while
/// the axle is within `tilt_max` of level, else it and the shell are isotropic. Returns the
/// coefficients and the rolling direction in world axes (`world ← body` rotation `r`).
pub(crate) fn candidate_friction(
    shape: &BodyShape,
    body: &SnakeBody,
    k: usize,
    r: &Rotation3<Real>,
) -> (ContactFriction, Vector2<Real>) {
    let shell = (
        ContactFriction::isotropic(body.friction.shell),
        Vector2::new(1.0, 0.0),
    );
    match shape.kinds[k] {
        CandidateKind::Shell => shell,
        CandidateKind::Wheel { axle } => {
            let (roll, down) = shape.axles[axle];
            let down_w = r * down;
            let roll_w = r * roll;
            let planar = Vector2::new(roll_w.x, roll_w.y);
            // The axle is level when the base's down direction points at the ground.
            if -down_w.z >= body.wheel_tilt_max.cos() && planar.norm() > 1e-6 {
                (
                    ContactFriction {
                        rolling: body.friction.wheel_rolling,
                        lateral: body.friction.wheel_lateral,
                    },
                    planar.normalize(),
                )
            } else {
                shell
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hull_and_inside() {
        let pts = [
            Vector2::new(0.0, 0.0),
            Vector2::new(1.0, 0.0),
            Vector2::new(1.0, 1.0),
            Vector2::new(0.0, 1.0),
            Vector2::new(0.5, 0.5),
        ];
        let h = convex_hull(&pts);
        assert_eq!(h.len(), 4);
        assert!(inside(&h, &Vector2::new(0.3, 0.7)));
        assert!(!inside(&h, &Vector2::new(1.3, 0.7)));
        let f = nearest_on_hull(&h, &Vector2::new(1.3, 0.7));
        assert!((f - Vector2::new(1.0, 0.7)).norm() < 1e-12);
    }

    #[test]
    fn loads_balance_and_follow_springs() {
        // Four equal springs at the corners of a unit square, weight at (0.25, 0.5): the
        // rigid-body spring loads are linear in x, 3/8 and 1/8 of the weight per corner.
        let pts = [
            Vector2::new(0.0, 0.0),
            Vector2::new(1.0, 0.0),
            Vector2::new(1.0, 1.0),
            Vector2::new(0.0, 1.0),
        ];
        let l = distribute(&pts, &[1.0; 4], &Vector2::new(0.25, 0.5), 8.0);
        for (got, want) in l.iter().zip([3.0, 1.0, 1.0, 3.0]) {
            assert!((got - want).abs() < 1e-12, "{l:?}");
        }
    }
}
