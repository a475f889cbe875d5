//! Following a gait schedule through the module limits and the motors' speed.
//!
//! # The motor-rate bound
//! A module's bend changes only as fast as its tendons are reeled: each tendon moves at most
//! `v_max = ω_0 · r_spool`, the motor's no-load output speed times the spool radius. For
//! Table 2.1's motor (a 150:1 gearmotor, 1.0 W at 88.26 N·mm, so `ω_0 = 2P/τ_P =
//! 22.66 rad/s` on its linear torque–speed line, see `cc_hw::hardware`) on the 7 mm spool that
//! is `v_max = 0.0793 m/s`. A loaded motor is slower, so this is the bound the schedule can
//! never beat. In tendon space the bend rate follows from the module's tendon geometry: the
//! serpentine gait asks `|dl_i/dt| ≈ r |cos(φ − α_i)| β γ`, sidewinding `r β ω |sin(·)|`.
//!
//! # Following
//! At every step the commanded shape (the schedule's, with its bend clamped to the module's
//! limit at the held length) is converted to tendon lengths; the module moves its tendons
//! straight towards them, scaled as a whole so that the fastest tendon runs at `v_max` when
//! the command is out of reach in one step. That is the quickest way to the command in the
//! max-norm of tendon speeds, and keeps the direction of the shape change. Chasing a moving
//! command is a pursuit curve, and stepping it is a first-order scheme: the settled lag of a
//! rotating bend grows with the step (at β = 45°, ω = 276°/s by 2.5 % from 1 ms to 20 ms).
//! [`GaitFollower::advance`] therefore moves in parts of at most [`FOLLOW_RESOLUTION`]
//! (1 ms), whatever step the caller takes, so that the followed shape does not depend on the
//! simulation's step rate. A schedule faster
//! than the motors is thus followed as closely as they allow: a rotating bend (sidewinding)
//! settles on a smaller bend that turns at the commanded rate, a bending wave (serpentine) on a
//! smaller, lagging one. [`FollowReport`] says whether and by how much.

use crate::PlanError;
use crate::gait::GaitParams;
use cc_kinematics::param::positive;
use cc_kinematics::{ArcParams, ExpCoords, Real, Robot, SectionShape};
use serde::{Deserialize, Serialize};

/// Longest part of a step the follower moves the tendons in, s ([`GaitFollower::advance`]).
pub const FOLLOW_RESOLUTION: Real = 1e-3;

/// The tendon-speed bound of the modules' motors.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MotorRate {
    /// Fastest tendon speed, m/s (default: `0.0793`, Table 2.1's motor at no load,
    /// `2 · 1.0 W / 0.08826 N·m = 22.66 rad/s`, on a 7 mm spool).
    pub tendon_speed_max: Real,
}

impl Default for MotorRate {
    fn default() -> Self {
        Self::from_motor(2.0 * 1.0 / 0.08826, 0.0035)
    }
}

impl MotorRate {
    /// The bound of a motor with no-load output speed `no_load_speed` (rad/s) on a spool of
    /// radius `spool_radius` (m).
    pub fn from_motor(no_load_speed: Real, spool_radius: Real) -> Self {
        Self {
            tendon_speed_max: no_load_speed * spool_radius,
        }
    }

    /// Checks the bound.
    ///
    /// # Errors
    /// [`PlanError::Setting`] when it is not positive and finite.
    pub fn validate(&self) -> Result<(), PlanError> {
        positive("motors.tendon_speed_max [m/s]", self.tendon_speed_max)?;
        Ok(())
    }
}

/// What following the schedule cost.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FollowReport {
    /// Some step asked for a faster tendon than the motors have.
    pub limited_by_motors: bool,
    /// Some commanded bend exceeded the module's limit and was clamped.
    pub limited_by_module: bool,
    /// Fastest tendon speed the (clamped) schedule asked for, m/s (finite differences of
    /// the commands).
    pub required_tendon_speed: Real,
    /// Largest distance between a commanded and an actual tendon length, m.
    pub max_tendon_lag: Real,
}

/// Follows a gait schedule module by module (module docs).
#[derive(Clone, Debug)]
pub struct GaitFollower {
    gait: GaitParams,
    length: Real,
    rate: MotorRate,
    tendons: Vec<[Real; 3]>,
    previous_command: Vec<[Real; 3]>,
    /// What it has cost so far.
    pub report: FollowReport,
}

impl GaitFollower {
    /// A follower of `gait` for the modules of `robot` held at backbone length `length` (m),
    /// starting on the schedule's (clamped) shape at `t = 0`.
    ///
    /// # Errors
    /// [`PlanError::Setting`] for bad gait parameters or motor rate.
    pub fn new(
        robot: &Robot,
        gait: &GaitParams,
        length: Real,
        rate: MotorRate,
    ) -> Result<Self, PlanError> {
        check_gait(gait)?;
        rate.validate()?;
        positive("module_length [m]", length)?;
        let mut f = Self {
            gait: *gait,
            length,
            rate,
            tendons: Vec::new(),
            previous_command: Vec::new(),
            report: FollowReport::default(),
        };
        let start = f.command(robot, 0.0)?;
        f.tendons.clone_from(&start);
        f.previous_command = start;
        Ok(f)
    }

    /// The current configuration of every module.
    ///
    /// # Errors
    /// A kinematics error if the tendon lengths are not invertible (a bug).
    pub fn config(&self, robot: &Robot) -> Result<Vec<ExpCoords>, PlanError> {
        Ok(robot.config_from_tendons(&self.tendons)?)
    }

    /// Tendon lengths of the command at time `t` (s), with bends clamped to the module limits.
    fn command(&mut self, robot: &Robot, t: Real) -> Result<Vec<[Real; 3]>, PlanError> {
        let mut out = Vec::with_capacity(robot.section_count());
        for (i, sec) in robot.sections().iter().enumerate() {
            let arc = self.gait.module_at(i, t, self.length);
            let limit = sec.bend_limit_at(arc.length);
            let bend = arc.curvature * arc.length;
            let arc = if bend.abs() > limit {
                self.report.limited_by_module = true;
                ArcParams::new(
                    arc.length,
                    limit.copysign(bend) / arc.length,
                    arc.bend_direction,
                )
            } else {
                arc
            };
            let map = robot.tendon_map(i).ok_or_else(|| {
                PlanError::Kinematics(cc_kinematics::KinematicsError::SectionIndex {
                    index: i,
                    sections: robot.section_count(),
                })
            })?;
            out.push(map.lengths(&arc.exp_coords()));
        }
        Ok(out)
    }

    /// Advances to time `t` (s), `dt` (s) after the previous call, in equal parts of at most
    /// [`FOLLOW_RESOLUTION`] (module docs), and returns the new configurations.
    ///
    /// # Errors
    /// [`PlanError::Setting`] for a non-positive `dt`; a kinematics error (a bug).
    pub fn advance(
        &mut self,
        robot: &Robot,
        t: Real,
        dt: Real,
    ) -> Result<Vec<ExpCoords>, PlanError> {
        positive("dt [s]", dt)?;
        // Parts of at most FOLLOW_RESOLUTION (module docs, «Following»); the tiny shrink keeps
        // a step that is a whole multiple of it from gaining a part to rounding.
        let subs = (dt / FOLLOW_RESOLUTION * (1.0 - 1e-9)).ceil().max(1.0) as usize;
        let hs = dt / subs as Real;
        for s in 1..=subs {
            let ts = t - dt + hs * s as Real;
            let cmd = self.command(robot, ts)?;
            let step = self.rate.tendon_speed_max * hs;
            for (i, (cur, want)) in self.tendons.iter_mut().zip(&cmd).enumerate() {
                let asked = (0..3)
                    .map(|j| (want[j] - self.previous_command[i][j]).abs())
                    .fold(0.0, Real::max);
                self.report.required_tendon_speed =
                    self.report.required_tendon_speed.max(asked / hs);
                let gap = (0..3)
                    .map(|j| (want[j] - cur[j]).abs())
                    .fold(0.0, Real::max);
                if gap > step * (1.0 + 1e-9) {
                    self.report.limited_by_motors = true;
                    let scale = step / gap;
                    for j in 0..3 {
                        cur[j] += (want[j] - cur[j]) * scale;
                    }
                } else {
                    *cur = *want;
                }
                let lag = (0..3)
                    .map(|j| (want[j] - cur[j]).abs())
                    .fold(0.0, Real::max);
                self.report.max_tendon_lag = self.report.max_tendon_lag.max(lag);
            }
            self.previous_command = cmd;
        }
        self.config(robot)
    }
}

/// Checks gait parameters as [`crate::gait_schedule`] does.
pub(crate) fn check_gait(gait: &GaitParams) -> Result<(), PlanError> {
    positive("bend [rad]", gait.bend)?;
    cc_kinematics::param::finite("offset [rad]", gait.offset)?;
    positive("gait rate [rad/s]", gait.rate)?;
    Ok(())
}
