//! Gaits on the ground: the quasi-static simulation loop and the parameter sweeps.

use super::body::{BodyShape, Rest, RestStatus, ShapeModel, SnakeBody, candidate_friction, settle};
use super::contact::{Contact, ContactFriction, StepMethod, StepStatus, quasi_static_step};
use super::follow::{FollowReport, GaitFollower, MotorRate};
use crate::PlanError;
use crate::gait::GaitParams;
use cc_kinematics::Real;
use cc_kinematics::nalgebra::{Rotation3, Unit, Vector2, Vector3};
use cc_kinematics::param::{at_most, non_negative, positive};
use serde::{Deserialize, Serialize};

/// How to run a gait on the ground.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LocomotionSettings {
    /// Simulated time, s (default: `10`).
    pub duration: Real,
    /// Steps per second, Hz (default: `100`).
    pub rate_hz: Real,
    /// The motors' tendon-speed bound.
    pub motors: MotorRate,
    /// Time between body snapshots, s (default: `0`: none).
    pub snapshot_interval: Real,
}

impl Default for LocomotionSettings {
    fn default() -> Self {
        Self {
            duration: 10.0,
            rate_hz: 100.0,
            motors: MotorRate::default(),
            snapshot_interval: 0.0,
        }
    }
}

/// Longest part of a step in which the body tips, s: a step that tips is redone in equal parts
/// no longer than this (module docs of [`crate::locomotion`], «Step rate»).
pub const TIP_RESOLUTION: Real = 5e-3;

/// Most steps of one run (`duration × rate_hz`).
pub const MAX_STEPS: Real = 1e6;

impl LocomotionSettings {
    /// Checks every field.
    ///
    /// # Errors
    /// [`PlanError::Setting`] naming the first bad field, or a run of more than 10⁶ steps.
    pub fn validate(&self) -> Result<(), PlanError> {
        positive("duration [s]", self.duration)?;
        positive("rate_hz [Hz]", self.rate_hz)?;
        at_most(
            "duration × rate_hz",
            self.duration * self.rate_hz,
            MAX_STEPS,
            "must be at most 1e6 steps",
        )?;
        self.motors.validate()?;
        non_negative("snapshot_interval [s]", self.snapshot_interval)?;
        Ok(())
    }
}

/// One instant of a run, world frame (m, rad).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LocomotionSample {
    /// Time, s.
    pub t: Real,
    /// Centre of mass on the ground plane, m.
    pub com: [Real; 2],
    /// Direction of the tail-to-head chord, rad, unwrapped (continuous over the run).
    pub heading: Real,
    /// Loaded contacts.
    pub contacts: usize,
}

/// The body at one instant, world frame (m).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Snapshot {
    /// Time, s.
    pub t: Real,
    /// Backbone points tail to head, m.
    pub backbone: Vec<[Real; 3]>,
    /// Loaded contact points on the ground, m.
    pub contacts: Vec<[Real; 2]>,
}

/// A gait run on the ground.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Locomotion {
    /// Every step, `t = 0` first.
    pub samples: Vec<LocomotionSample>,
    /// Body snapshots ([`LocomotionSettings::snapshot_interval`]).
    pub snapshots: Vec<Snapshot>,
    /// Mean speed of the centre of mass, m/s: net displacement over the last whole gait
    /// periods of the run (the whole run when it is shorter than one period) over their time.
    pub speed: Real,
    /// Start of the window [`Self::speed`] is measured over, s.
    pub speed_from: Real,
    /// Straight body length, m.
    pub body_length: Real,
    /// `speed / body_length`, 1/s.
    pub body_lengths_per_s: Real,
    /// Gait period `2π / rate`, s.
    pub period: Real,
    /// Net displacement of the centre of mass per period over the window, m.
    pub displacement_per_period: Real,
    /// Net change of heading per period over the window, rad.
    pub rotation_per_period: Real,
    /// How the schedule was followed.
    pub follow: FollowReport,
    /// Steps simulated.
    pub steps: usize,
    /// Friction steps solved: one per step, and one more for every extra part of a step that
    /// tips ([`TIP_RESOLUTION`]). The counts below count these.
    pub solves: usize,
    /// Solves whose cone program ended [`StepStatus::Failed`].
    pub failed_steps: usize,
    /// Solves by the cone program (the others by one of the certified Newton methods,
    /// [`StepMethod`]).
    pub conic_steps: usize,
    /// Solves certified with one contact sticking ([`StepMethod::NewtonSticking`]).
    pub sticking_steps: usize,
    /// Solves whose rest did not settle ([`RestStatus::Unsettled`]).
    pub unsettled_steps: usize,
    /// Largest force imbalance of a step, relative to the body's weight.
    pub max_force_residual: Real,
    /// Work dissipated by friction over the run, J.
    pub dissipation: Real,
}

/// Runs `gait` on `body` for `settings.duration` seconds (module docs of
/// [`crate::locomotion`]).
///
/// # Errors
/// [`PlanError::Setting`] or [`PlanError::InvalidRobot`] for bad parameters.
///
/// # Example
/// ```
/// use cc_planning::GaitParams;
/// use cc_planning::locomotion::{LocomotionSettings, SnakeBody, simulate};
/// let settings = LocomotionSettings { duration: 2.0, ..LocomotionSettings::default() };
/// let run = simulate(&SnakeBody::orisnake(), &GaitParams::serpentine(), &settings)?;
/// assert_eq!(run.samples.len(), 201);
/// assert!(run.speed > 0.0);
/// # Ok::<(), cc_planning::PlanError>(())
/// ```
pub fn simulate(
    body: &SnakeBody,
    gait: &GaitParams,
    settings: &LocomotionSettings,
) -> Result<Locomotion, PlanError> {
    settings.validate()?;
    let model = ShapeModel::new(body)?;
    let robot = model.robot().clone();
    let mut follower = GaitFollower::new(&robot, gait, body.module_length, settings.motors)?;
    let dt = 1.0 / settings.rate_hz;
    let n = (settings.duration * settings.rate_hz).round() as usize;
    let weight = body.mass() * super::body::GRAVITY;

    let mut shape = model.shape(&follower.config(&robot)?)?;
    // World ← body: the body's z along world x, its y (up) along world z, so its x (the
    // serpentine bending direction) along world y. The columns are the body axes in world
    // axes.
    let mut rot = Rotation3::from_matrix_unchecked(cc_kinematics::nalgebra::Matrix3::new(
        0.0, 0.0, 1.0, //
        1.0, 0.0, 0.0, //
        0.0, 1.0, 0.0,
    ));
    let rest = settle(
        &shape,
        -Vector3::y_axis(),
        body.suspension_travel,
        body.shell_compliance,
    );
    rot = level(&rot, &rest) * rot;
    let mut ground = Ground {
        prev_pos: shape.candidates.iter().map(|c| rot * c).collect(),
        prev_load: loads(&rest, shape.candidates.len()),
        prev_friction: frictions(&shape, body, &rot),
        rot,
        origin: Vector2::zeros(),
        rest,
        contacts: Vec::new(),
        weight,
    };

    let mut out = Locomotion {
        samples: Vec::with_capacity(n + 1),
        snapshots: Vec::new(),
        speed: 0.0,
        speed_from: 0.0,
        body_length: body.length(),
        body_lengths_per_s: 0.0,
        period: std::f64::consts::TAU / gait.rate,
        displacement_per_period: 0.0,
        rotation_per_period: 0.0,
        follow: FollowReport::default(),
        steps: n,
        solves: 0,
        failed_steps: 0,
        conic_steps: 0,
        sticking_steps: 0,
        unsettled_steps: 0,
        max_force_residual: 0.0,
        dissipation: 0.0,
    };
    let mut next_snapshot = 0.0;
    let mut record = |out: &mut Locomotion,
                      t: Real,
                      shape: &super::body::BodyShape,
                      rot: &Rotation3<Real>,
                      origin: &Vector2<Real>,
                      rest: &Rest,
                      heading: &mut Real| {
        let com = rot * shape.com;
        let chord = rot * shape.backbone.last().copied().unwrap_or_else(Vector3::z);
        let h = chord.y.atan2(chord.x);
        *heading += wrap(h - *heading);
        out.samples.push(LocomotionSample {
            t,
            com: [origin.x + com.x, origin.y + com.y],
            heading: *heading,
            contacts: rest.contacts.len(),
        });
        if settings.snapshot_interval > 0.0 && t + 1e-9 >= next_snapshot {
            next_snapshot += settings.snapshot_interval;
            let world = |p: &Vector3<Real>| {
                let w = rot * p;
                [origin.x + w.x, origin.y + w.y, w.z]
            };
            out.snapshots.push(Snapshot {
                t,
                backbone: shape.backbone.iter().map(world).collect(),
                contacts: rest
                    .contacts
                    .iter()
                    .map(|c| {
                        let w = world(&shape.candidates[c.candidate]);
                        [w[0], w[1]]
                    })
                    .collect(),
            });
        }
    };
    let mut heading = {
        let chord = ground.rot * shape.backbone.last().copied().unwrap_or_else(Vector3::z);
        chord.y.atan2(chord.x)
    };
    record(
        &mut out,
        0.0,
        &shape,
        &ground.rot,
        &ground.origin,
        &ground.rest,
        &mut heading,
    );

    for k in 1..=n {
        let t = k as Real * dt;
        let before = follower.clone();
        let q = follower.advance(&robot, t, dt)?;
        shape = model.shape(&q)?;
        let mut rest = ground.settle(&shape, body);
        // A tip is an event inside the step: redo a step that tips in parts of at most
        // TIP_RESOLUTION, so that the tip is placed to that resolution whatever the step rate
        // (module docs of `crate::locomotion`, «Step rate»).
        let parts = if rest.tips > 0 {
            (dt / TIP_RESOLUTION * (1.0 - 1e-9)).ceil().max(1.0) as usize
        } else {
            1
        };
        if parts > 1 {
            let mut sub = before;
            let h = dt / parts as Real;
            for j in 1..parts {
                let q = sub.advance(&robot, t - dt + h * j as Real, h)?;
                let part = model.shape(&q)?;
                let part_rest = ground.settle(&part, body);
                ground.step(&part, part_rest, body, &mut out)?;
            }
            rest = ground.settle(&shape, body);
        }
        ground.step(&shape, rest, body, &mut out)?;
        record(
            &mut out,
            t,
            &shape,
            &ground.rot,
            &ground.origin,
            &ground.rest,
            &mut heading,
        );
    }
    out.follow = follower.report;
    // Speed over the last whole periods.
    let periods = (settings.duration / out.period).floor();
    let from = if periods >= 1.0 {
        settings.duration - periods * out.period
    } else {
        0.0
    };
    let i0 = ((from * settings.rate_hz).round() as usize).min(n);
    let (a, b) = (&out.samples[i0], &out.samples[n]);
    let dist = ((b.com[0] - a.com[0]).powi(2) + (b.com[1] - a.com[1]).powi(2)).sqrt();
    let span = b.t - a.t;
    out.speed_from = a.t;
    out.speed = if span > 0.0 { dist / span } else { 0.0 };
    out.body_lengths_per_s = out.speed / out.body_length;
    let per = if periods >= 1.0 {
        periods
    } else {
        span / out.period
    };
    out.displacement_per_period = if per > 0.0 { dist / per } else { 0.0 };
    out.rotation_per_period = if per > 0.0 {
        (b.heading - a.heading) / per
    } else {
        0.0
    };
    Ok(out)
}

/// The body's placement on the ground between steps.
struct Ground {
    /// World ← body rotation.
    rot: Rotation3<Real>,
    /// The reference point (body origin) on the ground plane, m.
    origin: Vector2<Real>,
    /// How the body rests.
    rest: Rest,
    /// Candidates relative to the reference point, world axes, m.
    prev_pos: Vec<Vector3<Real>>,
    /// Candidates' loads, N.
    prev_load: Vec<Real>,
    /// Candidates' friction and rolling directions, world axes.
    prev_friction: Vec<(ContactFriction, Vector2<Real>)>,
    contacts: Vec<Contact>,
    weight: Real,
}

impl Ground {
    /// How `shape` rests, tipping from the current ground plane.
    fn settle(&self, shape: &BodyShape, body: &SnakeBody) -> Rest {
        settle(
            shape,
            self.rest.down,
            body.suspension_travel,
            body.shell_compliance,
        )
    }

    /// Moves the body to `shape` resting as `rest`: the tips, then the quasi-static friction
    /// step of the shape change.
    fn step(
        &mut self,
        shape: &BodyShape,
        rest: Rest,
        body: &SnakeBody,
        out: &mut Locomotion,
    ) -> Result<(), PlanError> {
        if rest.status == RestStatus::Unsettled {
            out.unsettled_steps += 1;
        }
        let new_load = loads(&rest, shape.candidates.len());
        // Each tip turns the body about its own support edge, x ↦ r (x − p) + p, in order;
        // the last turn also levels away the rounding of the rest's plane.
        let (mut tilt, mut shift) = (Rotation3::identity(), Vector3::zeros());
        for tip in &rest.tipping {
            let d = tilt * self.rot * tip.down.into_inner();
            let r =
                Rotation3::rotation_between(&d, &-Vector3::z()).unwrap_or_else(Rotation3::identity);
            let p = tilt * (self.rot * tip.pivot) + shift;
            shift = r * (shift - p) + p;
            tilt = r * tilt;
        }
        let r = level(&(tilt * self.rot), &rest);
        tilt = r * tilt;
        shift = r * shift;
        let tilted = tilt * self.rot;
        // The step is solved in a frame that turns with the body (its tail's heading), so that
        // a shape change and its reverse give opposite twists there, which the update undoes
        // exactly: pose ← pose · exp(twist).
        let frame = {
            let a = self.rot * Vector3::z();
            Rotation3::from_axis_angle(&Vector3::z_axis(), -a.y.atan2(a.x))
        };
        let new_pos: Vec<Vector3<Real>> = shape
            .candidates
            .iter()
            .map(|c| frame * (tilted * c + shift))
            .collect();
        self.contacts.clear();
        let to_frame = frame * tilted;
        for c in 0..shape.candidates.len() {
            let load = 0.5 * (self.prev_load[c] + new_load[c]);
            if load <= 0.0 {
                continue;
            }
            // The tip turns the body first, as a whole (no sliding: the edge it turns about
            // stays put, the rest is in the air); the friction step then takes the shape change
            // alone, both ends seen in the tipped pose.
            let prev = frame * (tilt * self.prev_pos[c] + shift);
            let mid = 0.5 * (prev + new_pos[c]);
            // Friction and rolling direction at the middle of the step (the mean of its ends),
            // so that a step and its reverse see the same contact.
            let (f_new, d_new) = candidate_friction(shape, body, c, &to_frame);
            let (f_old, d_old) = self.prev_friction[c];
            let d_old = frame * Vector3::new(d_old.x, d_old.y, 0.0);
            let sum = d_new + Vector2::new(d_old.x, d_old.y);
            let rolling_direction = if sum.norm() > 1e-9 {
                sum.normalize()
            } else {
                d_new
            };
            let friction = ContactFriction {
                rolling: 0.5 * (f_new.rolling + f_old.rolling),
                lateral: 0.5 * (f_new.lateral + f_old.lateral),
            };
            self.contacts.push(Contact {
                position: Vector2::new(mid.x, mid.y),
                shape_displacement: Vector2::new(new_pos[c].x - prev.x, new_pos[c].y - prev.y),
                rolling_direction,
                normal_force: load,
                friction,
            });
        }
        let step = quasi_static_step(&self.contacts)?;
        out.solves += 1;
        if step.status == StepStatus::Failed {
            out.failed_steps += 1;
        }
        match step.method {
            StepMethod::Conic => out.conic_steps += 1,
            StepMethod::NewtonSticking => out.sticking_steps += 1,
            StepMethod::Newton | StepMethod::None => {}
        }
        out.max_force_residual = out
            .max_force_residual
            .max(step.force_residual / self.weight);
        out.dissipation += step.dissipation;
        // exp of the planar twist (Δ, Δθ): p ↦ R(Δθ) p + V(Δθ) Δ.
        let th = step.rotation;
        let (sa, ca) = th.sin_cos();
        let (a, b) = if th.abs() < 1e-9 {
            (1.0 - th * th / 6.0, th / 2.0)
        } else {
            (sa / th, (1.0 - ca) / th)
        };
        let d = step.translation;
        let local = Vector3::new(a * d.x - b * d.y, b * d.x + a * d.y, 0.0);
        let world = frame.inverse() * local;
        let spin = Rotation3::from_axis_angle(&Vector3::z_axis(), th);
        // Points relative to the reference point were `tilted · c + shift` before the step
        // and are `spin · (tilted · c + shift) + world` after it.
        let moved = spin * shift;
        self.origin += Vector2::new(world.x + moved.x, world.y + moved.y);
        self.rot = spin * tilted;
        self.prev_pos = shape.candidates.iter().map(|c| self.rot * c).collect();
        self.prev_load = new_load;
        self.prev_friction = frictions(shape, body, &self.rot);
        self.rest = rest;
        Ok(())
    }
}

/// Per-candidate friction and rolling direction, world axes.
fn frictions(
    shape: &super::body::BodyShape,
    body: &SnakeBody,
    rot: &Rotation3<Real>,
) -> Vec<(ContactFriction, Vector2<Real>)> {
    (0..shape.candidates.len())
        .map(|c| candidate_friction(shape, body, c, rot))
        .collect()
}

/// Per-candidate loads of a rest.
fn loads(rest: &Rest, n: usize) -> Vec<Real> {
    let mut l = vec![0.0; n];
    for c in &rest.contacts {
        l[c.candidate] = c.normal_force;
    }
    l
}

/// The smallest rotation that turns the rest's ground normal (body frame, through `rot`) to
/// world down.
fn level(rot: &Rotation3<Real>, rest: &Rest) -> Rotation3<Real> {
    let d = rot * rest.down.into_inner();
    Rotation3::rotation_between(&d, &-Vector3::z()).unwrap_or_else(|| {
        Rotation3::from_axis_angle(&Unit::new_normalize(Vector3::x()), std::f64::consts::PI)
    })
}

fn wrap(a: Real) -> Real {
    (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
}

/// One run of a sweep.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepRow {
    /// The gait.
    pub gait: GaitParams,
    /// Mean speed, m/s ([`Locomotion::speed`]).
    pub speed: Real,
    /// Body lengths per second.
    pub body_lengths_per_s: Real,
    /// Net heading change per period, rad.
    pub rotation_per_period: Real,
    /// The motors could not follow the schedule.
    pub limited_by_motors: bool,
}

/// Runs every gait of `gaits` ([`simulate`]), reporting progress as `(done, total)`.
///
/// # Errors
/// As [`simulate`], for the first gait that fails.
pub fn sweep_with_progress(
    body: &SnakeBody,
    gaits: &[GaitParams],
    settings: &LocomotionSettings,
    mut progress: impl FnMut(usize, usize),
) -> Result<Vec<SweepRow>, PlanError> {
    let mut rows = Vec::with_capacity(gaits.len());
    for (i, g) in gaits.iter().enumerate() {
        let run = simulate(body, g, settings)?;
        rows.push(SweepRow {
            gait: *g,
            speed: run.speed,
            body_lengths_per_s: run.body_lengths_per_s,
            rotation_per_period: run.rotation_per_period,
            limited_by_motors: run.follow.limited_by_motors,
        });
        progress(i + 1, gaits.len());
    }
    Ok(rows)
}

/// [`sweep_with_progress`] without progress.
///
/// # Errors
/// As [`simulate`].
pub fn sweep(
    body: &SnakeBody,
    gaits: &[GaitParams],
    settings: &LocomotionSettings,
) -> Result<Vec<SweepRow>, PlanError> {
    sweep_with_progress(body, gaits, settings, |_, _| {})
}

/// The fastest row, or `None` for no rows.
pub fn fastest(rows: &[SweepRow]) -> Option<SweepRow> {
    rows.iter()
        .copied()
        .max_by(|a, b| a.speed.total_cmp(&b.speed))
}
