//! Touch-based continuum wrapping of unknown objects (section 5.2.3).
//!
//! # The planner
//! The arm starts straight and fully contracted next to the object (see
//! [`objects`](crate::objects) for the default placement). Every step the planner reads the
//! touch sensors (it knows nothing else: not the object, not the arm's actual shape) and
//! updates the command of every wrapping section from the most proximal one that senses the
//! object (the sections before it have done their part and hold) to the tip:
//!
//! * **advancing** — a section that senses the object: extrapolate its tip along the tip
//!   tangent of its *commanded* frame by [`WrapSettings::extend_step`] and refit the arc
//!   through the new point (`θ' = 2 atan2(x', z')`, `s' = |p'| / sinc(θ'/2)` in the bending
//!   plane, [`extrapolate`]). The section lengthens and curls and slides along the object;
//!   at full length it holds.
//! * **enclosing** — a section that senses nothing: bend it towards the object by
//!   [`WrapSettings::bend_step`]; once at its bend limit, extend it by `extend_step` to reach
//!   further; at both limits it holds.
//!
//! Commands grow monotonically, so the planner ends when no section can move, or after
//! [`WrapSettings::max_steps`]. [`WrapStop::Wrapped`] then means the final shape touches the
//! object and turns by at least π around it (the summed bends of the wrapping sections);
//! [`WrapStop::NoFeasibleMotion`] means the limits were reached short of that, as with the
//! flat side of a box ("some ... may only locally conform to the object shape", section 5.2.8).
//!
//! This is our reading of the dissertation's relaxation of Mao & Xiao's planner ("we relaxed
//! this requirement through extrapolating the robot section endpoints based on their local
//! frames", section 5.2.3), which gives no further detail.
//!
//! # Contact
//! Contact is geometric and quasi-static. After each command the arm is moved section by
//! section from the base: a section's **length is realised** and its bend moves from
//! the previous actual bend towards the commanded one and **stops at first contact**
//! (bisection on the bend angle to [`WrapSettings::contact_resolution`], with the section and
//! everything it carries checked against the object with the capsules of
//! [`collision`](crate::collision), [`WrapSettings::capsules_per_module`] per module). A
//! section that already penetrates at its previous bend (a proximal motion pushed it in) is
//! unbent until it is free, as the compliant body would be pushed back. When no bend at the
//! commanded length is free (the object is in the way of the extension itself), the section
//! changes length at its previous bend and stops at first contact (bisection on the length):
//! the one case in which a commanded length is not realised. So the commanded and
//! the actual shapes differ once contact blocks a command, as on the real robot; a missed
//! contact makes the planner keep bending a section that cannot move (the box of Table 5.1).
//! Self-collision of the arm is not modelled.
//!
//! # Spatial wraps (sections 5.2.6–5.2.7)
//! In [`WrapMode::Spatial`] the first section is held at a *lift* configuration, bent by the
//! lift angle towards base `+y` (or `−y` for a negative angle) at its minimum length, which
//! tilts and raises the plane in which the other sections wrap; several wraps use lift
//! angles spread evenly over `±`[`WrapSettings::lift_angle`].

use crate::collision::{Obstacle, RobotCapsule, Scene, robot_capsules_with};
use crate::error::{PlanError, at_least_one};
use crate::objects::WrapObject;
use cc_kinematics::math::sinc;
use cc_kinematics::param;
use cc_kinematics::{ArcParams, Pose, Real, Robot};
use rand::Rng;
use serde::{Deserialize, Serialize};
use std::f64::consts::FRAC_PI_2;

/// Where each section's touch sensor sits along it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum TouchPlacement {
    /// Centred mid-section (the 3-section arm of Fig. 5.4a).
    Middle,
    /// Ending at the section's distal plate (the 4-section arm of Fig. 5.4b).
    Distal,
    /// Centred at this fraction of the section's length (0 base, 1 tip).
    #[cfg_attr(feature = "clap", value(skip))]
    Fraction(Real),
}

/// Binary touch sensors, one per section. Missing fields take their defaults when read.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct TouchSettings {
    /// Where along each section. Default [`TouchPlacement::Middle`] (the 3-section arm of
    /// Fig. 5.4a).
    pub placement: TouchPlacement,
    /// Length of the sensitive patch along the backbone, m. Default 0.04 m.
    pub patch_length: Real,
    /// How far beyond the body surface the patch detects the object, m (the bumper's
    /// travel). Default 0.002 m.
    pub margin: Real,
    /// Probability that a reading misses a true contact (independent per reading).
    /// Default 0.
    pub miss_probability: Real,
}

impl Default for TouchSettings {
    fn default() -> Self {
        Self {
            placement: TouchPlacement::Middle,
            patch_length: 0.04,
            margin: 0.002,
            miss_probability: 0.0,
        }
    }
}

/// Planar or spatial wraps.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum WrapMode {
    /// Every section wraps in the base `x`–`z` plane.
    Planar,
    /// The first section lifts; the others wrap (module docs).
    Spatial,
}

/// Planner settings. Units: m, rad. Missing fields take their defaults when read (JSON,
/// TOML); [`WrapSettings::validate`] checks them, and [`WrapProblem::new`] refuses settings
/// that do not pass.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct WrapSettings {
    /// Bend added per enclosing step, rad. Default 0.05 rad.
    pub bend_step: Real,
    /// Tip advance (or extension) per advancing step, m. Default 0.005 m.
    pub extend_step: Real,
    /// Step limit per wrap. Default 400 (the wraps of section 5.2 take at most about 60).
    pub max_steps: usize,
    /// Capsules per module in the contact checks (the sagitta inflation is
    /// `s/θ (1 − cos(θ/2K))`: 0.4 mm at `K = 8` for the wrap arm at full bend). Default 8.
    pub capsules_per_module: usize,
    /// Bisection tolerance on the bend angle at first contact, rad. Default 1e-3 rad.
    pub contact_resolution: Real,
    /// Largest lift angle of spatial wraps, rad. Default 0.35 rad.
    pub lift_angle: Real,
    /// Bending direction `φ` of the wrapping sections, rad (0: towards base `+x`).
    /// Default 0.
    pub wrap_direction: Real,
    /// Touch sensors. Default [`TouchSettings::default`].
    pub touch: TouchSettings,
}

impl Default for WrapSettings {
    fn default() -> Self {
        Self {
            bend_step: 0.05,
            extend_step: 0.005,
            max_steps: 400,
            capsules_per_module: 8,
            contact_resolution: 1e-3,
            lift_angle: 0.35,
            wrap_direction: 0.0,
            touch: TouchSettings::default(),
        }
    }
}

impl WrapSettings {
    /// Checks every field: positive and finite steps and contact resolution, counts of at
    /// least one, a finite non-negative lift angle, a finite wrap direction, a positive patch
    /// length, a non-negative margin, and a miss probability and placement fraction in
    /// `[0, 1]`.
    ///
    /// ```
    /// use cc_planning::WrapSettings;
    ///
    /// assert!(WrapSettings::default().validate().is_ok());
    /// let bad = WrapSettings { bend_step: -0.1, ..WrapSettings::default() };
    /// assert_eq!(
    ///     bad.validate().unwrap_err().to_string(),
    ///     "bend_step = -0.1: must be positive and finite"
    /// );
    /// ```
    ///
    /// # Errors
    /// [`PlanError::Setting`] naming the first field that breaks its rule.
    pub fn validate(&self) -> Result<(), PlanError> {
        param::positive("bend_step", self.bend_step)?;
        param::positive("extend_step", self.extend_step)?;
        at_least_one("max_steps", self.max_steps)?;
        at_least_one("capsules_per_module", self.capsules_per_module)?;
        param::positive("contact_resolution", self.contact_resolution)?;
        param::non_negative("lift_angle", self.lift_angle)?;
        param::finite("wrap_direction", self.wrap_direction)?;
        let t = &self.touch;
        param::positive("touch.patch_length", t.patch_length)?;
        param::non_negative("touch.margin", t.margin)?;
        param::fraction("touch.miss_probability", t.miss_probability)?;
        if let TouchPlacement::Fraction(f) = t.placement {
            param::fraction("touch.placement", f)?;
        }
        Ok(())
    }
}

/// One step of a wrap: the commanded and the actual shapes after the step, and the sensors.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WrapStep {
    /// Configuration sent to the arm.
    pub commanded: Vec<ArcParams>,
    /// Configuration reached (stopped at first contact).
    pub actual: Vec<ArcParams>,
    /// True contact of each section's sensor patch with the object.
    pub contacts: Vec<bool>,
    /// What the sensors reported (a true contact may be missed).
    pub sensed: Vec<bool>,
}

/// Why a wrap ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WrapStop {
    /// No section can move; the final shape touches the object and turns by at least π.
    Wrapped,
    /// No section can move, short of a wrap (module docs).
    NoFeasibleMotion,
    /// [`WrapSettings::max_steps`] ran out.
    StepLimit,
}

impl WrapStop {
    /// The JSON name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Wrapped => "wrapped",
            Self::NoFeasibleMotion => "no_feasible_motion",
            Self::StepLimit => "step_limit",
        }
    }
}

/// A finished wrap.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Wrap {
    /// Lift angle of the first section (spatial wraps), rad.
    pub lift: Option<Real>,
    /// Every step, the start configuration first.
    pub steps: Vec<WrapStep>,
    /// Why it ended.
    pub stop: WrapStop,
}

impl Wrap {
    /// The last step (every wrap has at least the start).
    pub fn last(&self) -> &WrapStep {
        self.steps
            .last()
            .unwrap_or_else(|| unreachable!("a wrap always records its start"))
    }
}

/// A robot, an object and the settings: everything a wrap needs, validated once.
#[derive(Clone, Debug)]
pub struct WrapProblem {
    robot: Robot,
    scene: Scene,
    obstacle: Obstacle,
    mode: WrapMode,
    settings: WrapSettings,
}

/// A signed bend `θ` in the plane of direction `φ`, as arc parameters with `κ ≥ 0`.
fn planar_arc(s: Real, theta: Real, phi: Real) -> ArcParams {
    if theta >= 0.0 {
        ArcParams::from_bend_angle(s, theta, phi)
    } else {
        ArcParams::from_bend_angle(s, -theta, phi + std::f64::consts::PI)
    }
}

/// Section state as the planner sees it: length and signed bend in its wrap plane.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Planar {
    s: Real,
    theta: Real,
}

impl WrapProblem {
    /// Sets up a wrap of `object` by `robot`. The object's pose is relative to the robot's
    /// base; without one it gets the default placement next to the first wrapping section.
    pub fn new(
        robot: Robot,
        object: &WrapObject,
        mode: WrapMode,
        settings: WrapSettings,
    ) -> Result<Self, PlanError> {
        settings.validate()?;
        let n = robot.sections().len();
        let need = if mode == WrapMode::Spatial { 2 } else { 1 };
        if n < need {
            return Err(PlanError::InvalidRobot {
                reason: format!("{mode:?} wraps need at least {need} sections, the robot has {n}"),
            });
        }
        let base = robot.description().base;
        let mut obstacle = object.obstacle_at(match object.pose {
            Some(p) => p,
            None => Self::default_placement(&robot, &object.spec, mode)?,
        })?;
        obstacle.pose = base * obstacle.pose;
        let scene = Scene::new(vec![obstacle.clone()])?;
        let problem = Self {
            robot,
            scene,
            obstacle,
            mode,
            settings,
        };
        // The start must be free: the planner assumes it begins out of contact.
        for lift in problem.lifts(3) {
            let q = problem.start(lift);
            if problem.collides(&q)? {
                return Err(PlanError::StartCollision {
                    object: object.spec.class().name().to_owned(),
                });
            }
        }
        Ok(problem)
    }

    /// The default base ← object pose of `spec` for `robot` in `mode`: next to the first
    /// wrapping section in its straight, contracted start (see
    /// [`WrapObject::placement`]).
    pub fn default_placement(
        robot: &Robot,
        spec: &crate::objects::ObjectSpec,
        mode: WrapMode,
    ) -> Result<Pose, PlanError> {
        let first = usize::from(mode == WrapMode::Spatial);
        let straight: Vec<ArcParams> = robot
            .sections()
            .iter()
            .map(|s| ArcParams::straight(s.length_min))
            .collect();
        let fwd = robot.forward(&straight)?;
        let base = robot.description().base;
        let z_start = (base.inverse() * fwd.section_bases[first]).translation.z;
        Ok(WrapObject::placement(
            spec,
            z_start,
            robot.sections()[first].body_radius(),
        ))
    }

    /// The robot.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// The object as placed, world frame.
    pub fn obstacle(&self) -> &Obstacle {
        &self.obstacle
    }

    /// The settings.
    pub fn settings(&self) -> &WrapSettings {
        &self.settings
    }

    /// The mode.
    pub fn mode(&self) -> WrapMode {
        self.mode
    }

    /// Lift angles of `n` wraps: evenly spread over `±lift_angle` (spatial; 0 for one wrap),
    /// `None` for planar wraps.
    pub fn lifts(&self, n: usize) -> Vec<Option<Real>> {
        match self.mode {
            WrapMode::Planar => vec![None; n],
            WrapMode::Spatial if n <= 1 => vec![Some(0.0); n],
            WrapMode::Spatial => (0..n)
                .map(|k| {
                    let l = self.settings.lift_angle;
                    Some(-l + 2.0 * l * k as Real / (n - 1) as Real)
                })
                .collect(),
        }
    }

    fn first_wrapping(&self) -> usize {
        usize::from(self.mode == WrapMode::Spatial)
    }

    /// The start configuration: straight, fully contracted; the lift section bent.
    fn start(&self, lift: Option<Real>) -> Vec<ArcParams> {
        let phi = self.settings.wrap_direction;
        self.robot
            .sections()
            .iter()
            .enumerate()
            .map(|(i, sec)| match lift {
                Some(l) if i == 0 => {
                    let l = l.clamp(
                        -sec.bend_limit_at(sec.length_min),
                        sec.bend_limit_at(sec.length_min),
                    );
                    planar_arc(sec.length_min, l, FRAC_PI_2)
                }
                _ => planar_arc(sec.length_min, 0.0, phi),
            })
            .collect()
    }

    fn capsules(&self, q: &[ArcParams]) -> Result<Vec<RobotCapsule>, PlanError> {
        robot_capsules_with(
            &self.robot,
            q,
            &Pose::identity(),
            self.settings.capsules_per_module,
        )
    }

    fn collides(&self, q: &[ArcParams]) -> Result<bool, PlanError> {
        self.collides_from(q, 0)
    }

    /// Whether the capsules of sections `first..` (and their connectors) meet the object.
    fn collides_from(&self, q: &[ArcParams], first: usize) -> Result<bool, PlanError> {
        let caps = self.capsules(q)?;
        let from = caps.partition_point(|c| c.module < first);
        Ok(self.scene.first_collision(&caps[from..]).is_some())
    }

    /// True contact of every section's sensor patch.
    pub fn contacts(&self, q: &[ArcParams]) -> Result<Vec<bool>, PlanError> {
        let t = &self.settings.touch;
        let mut out = Vec::with_capacity(q.len());
        for (i, sec) in self.robot.sections().iter().enumerate() {
            let s = q[i].length;
            let w = t.patch_length.min(s);
            let (a, b) = match t.placement {
                TouchPlacement::Middle => (0.5 * (s - w), 0.5 * (s + w)),
                TouchPlacement::Distal => (s - w, s),
                TouchPlacement::Fraction(f) => {
                    let c = (f * s).clamp(w / 2.0, s - w / 2.0);
                    (c - w / 2.0, c + w / 2.0)
                }
            };
            let pa = self.robot.frame_at(q, i, a.max(0.0))?;
            let pb = self.robot.frame_at(q, i, b.min(s))?;
            let capsule = RobotCapsule {
                module: i,
                a: pa.translation.vector.into(),
                b: pb.translation.vector.into(),
                radius: sec.body_radius() + t.margin,
            };
            out.push(self.scene.intersects(&capsule));
        }
        Ok(out)
    }

    /// Moves the arm from `actual` towards `commanded`, section by section from the base,
    /// stopping each bend at first contact (module docs), and returns what each section
    /// reached.
    fn realise(
        &self,
        actual: &mut [ArcParams],
        previous: &[Planar],
        old_commands: &[Planar],
        commanded: &[Planar],
        phis: &[Real],
    ) -> Result<Vec<Planar>, PlanError> {
        let mut reached = previous.to_vec();
        // Sections before the first one whose command changed stay where they were: the
        // same command from the same proximal shape reaches the same place.
        let Some(first_change) = (0..actual.len()).find(|&i| commanded[i] != old_commands[i])
        else {
            return Ok(reached);
        };
        for i in first_change..actual.len() {
            reached[i] = self.move_section(actual, i, previous[i], commanded[i], phis[i])?;
        }
        Ok(reached)
    }

    /// Puts section `i` of `q` at length `s` and bend `theta` in the plane `phi`, and says
    /// whether it and what it carries are free of the object (only they can meet it anew).
    fn free_at(
        &self,
        q: &mut [ArcParams],
        i: usize,
        s: Real,
        theta: Real,
        phi: Real,
    ) -> Result<bool, PlanError> {
        q[i] = planar_arc(s, theta, phi);
        Ok(!self.collides_from(q, i)?)
    }

    /// Moves section `i` from its `previous` shape towards the command `c`: the commanded
    /// bend when it is free, else the first contact between a free and a blocked bend
    /// (bisection to `contact_resolution`), else a length change stopped at first contact.
    /// Leaves the section's shape in `actual[i]` and returns it.
    fn move_section(
        &self,
        actual: &mut [ArcParams],
        i: usize,
        previous: Planar,
        c: Planar,
        phi: Real,
    ) -> Result<Planar, PlanError> {
        let limit = self.robot.sections()[i].bend_limit_at(c.s);
        let target = c.theta.clamp(-limit, limit);
        if self.free_at(actual, i, c.s, target, phi)? {
            return Ok(Planar {
                s: c.s,
                theta: target,
            });
        }
        let from = previous.theta.clamp(-limit, limit);
        // A free bend `lo` and a blocked one `hi` bracket the first contact.
        let (mut lo, mut hi) = if self.free_at(actual, i, c.s, from, phi)? {
            (from, target)
        } else if let Some(bracket) = self.unbend_until_free(actual, i, c.s, from, target, phi)? {
            bracket
        } else {
            // The object blocks the change of length itself.
            let (s, theta) = self.stop_length_change(actual, i, previous, c.s, phi)?;
            actual[i] = planar_arc(s, theta, phi);
            return Ok(Planar { s, theta });
        };
        while (hi - lo).abs() > self.settings.contact_resolution {
            let mid = 0.5 * (lo + hi);
            if self.free_at(actual, i, c.s, mid, phi)? {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        actual[i] = planar_arc(c.s, lo, phi);
        Ok(Planar { s: c.s, theta: lo })
    }

    /// Section `i` at length `s` is pushed into the object at its previous bend `from` (by a
    /// proximal motion): unbends it, away from the `target` bend, in `bend_step`s until free.
    /// Returns the first free bend and the last blocked one, or `None` when no bend within
    /// the limit is free.
    fn unbend_until_free(
        &self,
        actual: &mut [ArcParams],
        i: usize,
        s: Real,
        from: Real,
        target: Real,
        phi: Real,
    ) -> Result<Option<(Real, Real)>, PlanError> {
        let limit = self.robot.sections()[i].bend_limit_at(s);
        let dir = if target >= from { -1.0 } else { 1.0 };
        let mut hi = from;
        let mut th = from;
        while (th - from).abs() < 2.0 * limit {
            th += dir * self.settings.bend_step;
            let t = th.clamp(-limit, limit);
            if self.free_at(actual, i, s, t, phi)? {
                return Ok(Some((t, hi)));
            }
            hi = t;
            if t.abs() >= limit {
                break;
            }
        }
        Ok(None)
    }

    /// Section `i` can take no free bend at the commanded length `s_cmd`: the object is in
    /// the way of the extension (or contraction) itself. The section changes length at its
    /// previous bend (clamped to the limit at each length) and stops at first contact,
    /// found by bisection on the length to `contact_resolution · length_max`. When even the
    /// previous shape is blocked (a proximal motion pushed it in and no bend frees it), it
    /// keeps its previous shape.
    fn stop_length_change(
        &self,
        actual: &mut [ArcParams],
        i: usize,
        previous: Planar,
        s_cmd: Real,
        phi: Real,
    ) -> Result<(Real, Real), PlanError> {
        let sec = &self.robot.sections()[i];
        let bend_at = |s: Real| {
            let limit = sec.bend_limit_at(s);
            previous.theta.clamp(-limit, limit)
        };
        let mut free = |s: Real| -> Result<bool, PlanError> {
            actual[i] = planar_arc(s, bend_at(s), phi);
            Ok(!self.collides_from(actual, i)?)
        };
        if !free(previous.s)? {
            return Ok((previous.s, previous.theta));
        }
        let tol = self.settings.contact_resolution * sec.length_max;
        let (mut lo, mut hi) = (previous.s, s_cmd);
        while (hi - lo).abs() > tol {
            let mid = 0.5 * (lo + hi);
            if free(mid)? {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Ok((lo, bend_at(lo)))
    }

    /// One wrap from the start configuration with lift `lift` (spatial) or `None` (planar).
    /// `rng` draws the sensor misses.
    ///
    /// Each step reads the sensors on the actual shape, records the step, plans the next
    /// commands from what was sensed (advancing or enclosing, module docs), and moves the arm
    /// towards them, stopping at first contact; the wrap ends when no command changes or the
    /// steps run out.
    ///
    /// # Errors
    /// [`PlanError::Setting`] for a missing (spatial) or non-finite lift;
    /// [`PlanError::StartCollision`] when the object overlaps the start configuration.
    pub fn wrap<R: Rng + ?Sized>(
        &self,
        lift: Option<Real>,
        rng: &mut R,
    ) -> Result<Wrap, PlanError> {
        let lift = self.checked_lift(lift)?;
        let start = self.start(lift);
        if self.collides(&start)? {
            return Err(PlanError::StartCollision {
                object: self.obstacle.name.clone(),
            });
        }
        let phis = self.wrap_directions();
        let mut commands = self.start_commands(&start, lift);
        let mut reached = commands.clone();
        let mut actual = start;
        let mut steps: Vec<WrapStep> = Vec::new();
        let mut frozen = self.first_wrapping();
        let stop = loop {
            let step = self.sense(&commands, &actual, &phis, rng)?;
            frozen = frozen.max(self.first_sensing(&step.sensed).unwrap_or(0));
            let previous = commands.clone();
            let mut moved = false;
            for (i, c) in commands.iter_mut().enumerate().skip(frozen) {
                if let Some(next) = self.next_command(i, *c, step.sensed[i]) {
                    *c = next;
                    moved = true;
                }
            }
            steps.push(step);
            if !moved {
                break self.stop_reason(&reached, &steps[steps.len() - 1]);
            }
            if steps.len() > self.settings.max_steps {
                break WrapStop::StepLimit;
            }
            reached = self.realise(&mut actual, &reached, &previous, &commands, &phis)?;
        };
        Ok(Wrap { lift, steps, stop })
    }

    /// The lift of a wrap: required (and finite) for spatial wraps, ignored for planar ones.
    fn checked_lift(&self, lift: Option<Real>) -> Result<Option<Real>, PlanError> {
        if self.mode == WrapMode::Spatial && lift.is_none() {
            return Err(PlanError::Setting {
                name: "lift",
                value: Real::NAN,
                reason: "spatial wraps need a lift angle",
            });
        }
        if let Some(l) = lift {
            param::finite("lift", l)?;
        }
        Ok(if self.mode == WrapMode::Planar {
            None
        } else {
            lift
        })
    }

    /// Bending direction of every section: the lift section bends towards base `+y`, the
    /// wrapping sections in the wrap plane.
    fn wrap_directions(&self) -> Vec<Real> {
        let first = self.first_wrapping();
        (0..self.robot.sections().len())
            .map(|i| {
                if i < first {
                    FRAC_PI_2
                } else {
                    self.settings.wrap_direction
                }
            })
            .collect()
    }

    /// The planner's view of the start: every section at its start length, straight, the
    /// lift section at its (clamped) lift.
    fn start_commands(&self, start: &[ArcParams], lift: Option<Real>) -> Vec<Planar> {
        let sections = self.robot.sections();
        let first = self.first_wrapping();
        start
            .iter()
            .enumerate()
            .map(|(i, a)| Planar {
                s: a.length,
                theta: if i < first {
                    lift.unwrap_or(0.0).clamp(
                        -sections[i].bend_limit_at(a.length),
                        sections[i].bend_limit_at(a.length),
                    )
                } else {
                    0.0
                },
            })
            .collect()
    }

    /// Reads the sensors on the `actual` shape (a true contact is missed with the touch
    /// settings' probability, drawn from `rng`) and records the step.
    fn sense<R: Rng + ?Sized>(
        &self,
        commands: &[Planar],
        actual: &[ArcParams],
        phis: &[Real],
        rng: &mut R,
    ) -> Result<WrapStep, PlanError> {
        let contacts = self.contacts(actual)?;
        let miss = self.settings.touch.miss_probability;
        let sensed = contacts
            .iter()
            .map(|&c| c && (miss == 0.0 || rng.random::<Real>() >= miss))
            .collect();
        Ok(WrapStep {
            commanded: commands
                .iter()
                .zip(phis)
                .map(|(c, &p)| planar_arc(c.s, c.theta, p))
                .collect(),
            actual: actual.to_vec(),
            contacts,
            sensed,
        })
    }

    /// The most proximal wrapping section that senses the object: the sections before it
    /// have done their part and hold.
    fn first_sensing(&self, sensed: &[bool]) -> Option<usize> {
        (self.first_wrapping()..sensed.len()).find(|&j| sensed[j])
    }

    /// The next command of section `i` from its command `c` (module docs): advancing when it
    /// senses the object, enclosing when not, `None` when it is at its limits and holds.
    fn next_command(&self, i: usize, c: Planar, sensed: bool) -> Option<Planar> {
        const EPS: Real = 1e-12;
        let sec = &self.robot.sections()[i];
        let (ds, dth) = (self.settings.extend_step, self.settings.bend_step);
        let smax = sec.length_max;
        if sensed {
            (c.s < smax - EPS).then(|| {
                let (s1, th1) = extrapolate(c.s, c.theta, ds);
                // At least a quarter step forward, never past the maximum (a `clamp` here
                // would panic within a quarter step of `smax`).
                let s1 = s1.max(c.s + 0.25 * ds).min(smax);
                Planar {
                    s: s1,
                    theta: th1.min(sec.bend_limit_at(s1)),
                }
            })
        } else if c.theta < sec.bend_limit_at(c.s) - EPS {
            Some(Planar {
                s: c.s,
                theta: (c.theta + dth).min(sec.bend_limit_at(c.s)),
            })
        } else if c.s < smax - EPS {
            let s1 = (c.s + ds).min(smax);
            Some(Planar {
                s: s1,
                theta: c.theta.min(sec.bend_limit_at(s1)),
            })
        } else {
            None
        }
    }

    /// Why a wrap that can move no further ended: [`WrapStop::Wrapped`] when its last step
    /// touches the object and the wrapping sections' reached bends turn by at least π.
    fn stop_reason(&self, reached: &[Planar], last: &WrapStep) -> WrapStop {
        let first = self.first_wrapping();
        let turn: Real = reached[first..].iter().map(|p| p.theta).sum();
        let touching = last.contacts[first..].iter().any(|&c| c);
        if touching && turn >= std::f64::consts::PI {
            WrapStop::Wrapped
        } else {
            WrapStop::NoFeasibleMotion
        }
    }

    /// `n` wraps of the object (spatial: lifts from [`WrapProblem::lifts`]).
    pub fn wraps<R: Rng + ?Sized>(&self, n: usize, rng: &mut R) -> Result<Vec<Wrap>, PlanError> {
        self.lifts(n)
            .into_iter()
            .map(|l| self.wrap(l, rng))
            .collect()
    }
}

/// Extends a planar arc `(s, θ)` by moving its tip `d` along its tip tangent and refitting
/// the arc (tangent to the section axis at its base) through the new tip: `(s', θ')`.
pub fn extrapolate(s: Real, theta: Real, d: Real) -> (Real, Real) {
    // Tip and tangent in the bending plane (x towards the bend, z along the base axis).
    let half = 0.5 * theta;
    let chord = s * sinc(half);
    let (x, z) = (chord * half.sin(), chord * half.cos());
    let (x1, z1) = (x + d * theta.sin(), z + d * theta.cos());
    let theta1 = 2.0 * x1.atan2(z1);
    let c1 = x1.hypot(z1);
    (c1 / sinc(0.5 * theta1), theta1)
}
