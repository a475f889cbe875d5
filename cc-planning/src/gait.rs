//! Snake gaits of section 5.1: lateral undulation (eq. 5.1) and sidewinding (eq. 5.2).
//!
//! * Lateral undulation: `κ_i(t) = (β / s) sin(γ t + i α)`, in a fixed bending plane
//!   (`φ_i = 0`, the ground plane's lateral direction).
//! * Sidewinding: `κ_i(t) = β / s` and `φ_i(t) = ω t + i α`, with `α = π/2`. The printed eq. 5.2
//!   labels its second line `θ_i(t)` while the text defines `φ_i(t)`: it is the bending
//!   direction that rotates.
//!
//! Defaults are the dissertation's best parameters: `β = 45°`, `α = 50°` for undulation,
//! `β = 45°`, `ω = 276°/s` for sidewinding. The undulation rate `γ` is not reported; 180°/s
//! (a 2 s period) is assumed. Modules are at length `s` (default: the midpoint of the
//! module's range); schedules are converted to tendon lengths with each module's map.

use crate::error::{PlanError, at_least_one};
use cc_kinematics::param;
use cc_kinematics::{ArcParams, Real, Robot};
use serde::{Deserialize, Serialize};

/// Which gait.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum GaitKind {
    /// Lateral undulation (serpentine), eq. 5.1.
    Serpentine,
    /// Sidewinding, eq. 5.2.
    Sidewinding,
}

/// Gait parameters (radians, rad/s).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct GaitParams {
    /// Which gait.
    pub kind: GaitKind,
    /// `β`: maximum bending angle of a module, rad.
    pub bend: Real,
    /// `α`: phase offset between neighbouring modules, rad.
    pub offset: Real,
    /// `γ` (undulation) or `ω` (sidewinding), rad/s.
    pub rate: Real,
}

impl GaitParams {
    /// The dissertation's best serpentine parameters (`β = 45°`, `α = 50°`, `γ = 180°/s` assumed).
    pub fn serpentine() -> Self {
        Self {
            kind: GaitKind::Serpentine,
            bend: 45f64.to_radians(),
            offset: 50f64.to_radians(),
            rate: 180f64.to_radians(),
        }
    }

    /// The dissertation's best sidewinding parameters (`β = 45°`, `ω = 276°/s`, `α = π/2`).
    pub fn sidewinding() -> Self {
        Self {
            kind: GaitKind::Sidewinding,
            bend: 45f64.to_radians(),
            offset: std::f64::consts::FRAC_PI_2,
            rate: 276f64.to_radians(),
        }
    }

    /// Default parameters of a kind.
    pub fn of(kind: GaitKind) -> Self {
        match kind {
            GaitKind::Serpentine => Self::serpentine(),
            GaitKind::Sidewinding => Self::sidewinding(),
        }
    }

    /// Arc parameters of module `i` at time `t` (s), for module length `s` (m).
    pub fn module_at(&self, i: usize, t: Real, s: Real) -> ArcParams {
        let i = i as Real;
        match self.kind {
            GaitKind::Serpentine => ArcParams::new(
                s,
                self.bend / s * (self.rate * t + i * self.offset).sin(),
                0.0,
            ),
            GaitKind::Sidewinding => {
                ArcParams::new(s, self.bend / s, self.rate * t + i * self.offset)
            }
        }
    }
}

/// Most samples a schedule may hold (`duration × rate`).
const MAX_SAMPLES: Real = 1e7;

/// One sample of a gait schedule.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GaitSample {
    /// Time, s.
    pub t: Real,
    /// Arc parameters per module.
    pub config: Vec<ArcParams>,
    /// Tendon lengths per module, m.
    pub tendon_lengths: Vec<[Real; 3]>,
}

/// The schedule of `modules` modules of `robot` (the first `modules` sections, or the first
/// section repeated when the robot has fewer) over `duration` seconds at `rate_hz` samples per
/// second. Every sample is checked against the module limits. [`gait_samples`] gives the same
/// samples one at a time.
///
/// # Errors
/// [`PlanError::Setting`] for a non-positive or non-finite duration, rate, bend or gait rate,
/// a non-finite offset, no modules, or more than 10⁷ samples; a kinematics error when a
/// sample leaves the module limits.
pub fn gait_schedule(
    robot: &Robot,
    params: &GaitParams,
    modules: usize,
    duration: Real,
    rate_hz: Real,
) -> Result<Vec<GaitSample>, PlanError> {
    gait_samples(robot, params, modules, duration, rate_hz)?.collect()
}

/// The samples of [`gait_schedule`], computed one at a time as the iterator advances, so that
/// a long schedule is never held whole (a consumer can write each sample out).
///
/// # Errors
/// As [`gait_schedule`], for the settings; each item is an error when its sample leaves
/// the module limits.
pub fn gait_samples(
    robot: &Robot,
    params: &GaitParams,
    modules: usize,
    duration: Real,
    rate_hz: Real,
) -> Result<GaitSamples, PlanError> {
    param::positive("duration [s]", duration)?;
    param::positive("rate [Hz]", rate_hz)?;
    param::positive("bend [rad]", params.bend)?;
    param::finite("offset [rad]", params.offset)?;
    param::positive("gait rate [rad/s]", params.rate)?;
    // A schedule holds every sample: refuse a request that could not fit in memory.
    param::at_most(
        "duration × rate",
        duration * rate_hz,
        MAX_SAMPLES,
        "must be at most 1e7 samples",
    )?;
    at_least_one("modules", modules)?;
    let mut d = robot.description().clone();
    let proto = d.sections[0].clone();
    d.sections = (0..modules)
        .map(|i| {
            robot
                .sections()
                .get(i)
                .cloned()
                .unwrap_or_else(|| proto.clone())
        })
        .collect();
    let snake = Robot::new(d).map_err(|e| PlanError::InvalidRobot {
        reason: e.to_string(),
    })?;
    Ok(GaitSamples {
        snake,
        params: *params,
        rate_hz,
        next: 0,
        last: (duration * rate_hz).floor() as usize,
    })
}

/// The iterator of [`gait_samples`].
#[derive(Clone, Debug)]
pub struct GaitSamples {
    snake: Robot,
    params: GaitParams,
    rate_hz: Real,
    next: usize,
    last: usize,
}

impl Iterator for GaitSamples {
    type Item = Result<GaitSample, PlanError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.next > self.last {
            return None;
        }
        let t = self.next as Real / self.rate_hz;
        self.next += 1;
        let config: Vec<ArcParams> = self
            .snake
            .sections()
            .iter()
            .enumerate()
            .map(|(i, s)| {
                self.params
                    .module_at(i, t, 0.5 * (s.length_min + s.length_max))
            })
            .collect();
        let sample = self.snake.check_limits(&config).and_then(|()| {
            Ok(GaitSample {
                t,
                tendon_lengths: self.snake.tendon_lengths(&config)?,
                config,
            })
        });
        Some(sample.map_err(PlanError::from))
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        let left = (self.last + 1).saturating_sub(self.next);
        (left, Some(left))
    }
}
