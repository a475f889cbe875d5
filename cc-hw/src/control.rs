//! Cable controllers of Fig. 2.9 on one module, and the experiments of sections 2.4.4–2.4.5:
//! the step response (Fig. 2.10) and circle tracking (Table 2.4).
//!
//! * **Open loop** (Fig. 2.9a): the desired arc `(s_d, θ_d, φ_d)` → tendon lengths by the
//!   model's eq. 2.4 → encoder targets for the module's PID.
//! * **Closed loop** (Fig. 2.9b): the measured arc (motion capture) → measured tendon lengths
//!   `l_m` by the same map; a PI on `e = l_d − l_m` is added to the feed-forward:
//!   `l_c = l_d + K_p e + K_i ∫ e dt`.
//!
//! The measurement is section 2.4.4's estimator from the base and tip plate poses,
//! [`cc_sensing::mocap::from_plates`] (φ in the base-plate frame, a dead zone of
//! [`MocapSettings::dead_zone`] metres on the horizontal tip offset):
//! [`CableController::tick_from_plates`] runs it and closes the loop on its arc.
//!
//! [`CableController`] implements both over the generic [`Module`] trait, one tick at
//! [`ControlSettings::rate`]; the
//! experiments here put a [`SimModule`] behind a [`SimBus`] and the I2C driver, so the same
//! driver code as on hardware carries every command. The closed loop holds its correction
//! while any tendon error exceeds [`ControlSettings::gate`] (during a slew the error is the
//! feed-forward's lag, and integrating it would overshoot).
//!
//! # Measured on the simulated first-generation module (`cargo run --release --example hw_sim`)
//! Step of Fig. 2.10 from straight at 6.5 cm to `s = 4.5 cm, θ = 30°, φ = 90°`, true arc:
//!
//! | loop | s rise / overshoot | κ rise / overshoot | θ rise / overshoot | κ final − target |
//! | --- | --- | --- | --- | --- |
//! | open | 0.40 s / 0.3 % | 0.31 s / 0.5 % | 0.30 s / 0.5 % | −0.65 1/m (−5.6 %) |
//! | closed | 0.45 s / 0.0 % | 0.33 s / 0.0 % | 0.31 s / 0.0 % | −0.007 1/m |
//! | dissertation | 0.5 s, no overshoot, steady within 1 s | | | |
//!
//! The rise is the motor's slew: tendon 1 travels 38.6 mm at up to `ω₀ r` = 79 mm/s.
//! φ jumps to 90° as soon as the bend leaves the dead zone (0.18 s): a step from straight
//! has no φ transient to speak of.
//!
//! Circle of Table 2.4 (φ once round in 10 s), tip-plate error in mm, ours | dissertation:
//!
//! | | open loop | closed loop |
//! | --- | --- | --- |
//! | max horizontal | 0.456 \| 1.237 | 0.415 \| 1.097 |
//! | RMS horizontal | 0.181 \| 0.734 | 0.090 \| 0.681 |
//! | max vertical | 1.517 \| 0.970 | 0.111 \| 0.820 |
//! | RMS vertical | 1.456 \| 0.579 | 0.027 \| 0.373 |
//!
//! The simulated plant's error is almost a constant (the body 1.3 mm longer than commanded:
//! cable stretch under the 4–5 N spring load, zero offset, slack), which feedback removes,
//! hence the small closed-loop figures; the dissertation's module kept most of its error
//! under feedback ("no significant improvement", section 2.5), which points at disturbances
//! and hysteresis the model does not have. The maximum horizontal error in both loops is
//! the lag at the start of the sweep.

use crate::driver::ModuleDriver;
use crate::error::{Error, ErrorKind, HwError};
use crate::hardware::ModuleHardware;
use crate::module::Module;
use crate::sim::{SimBus, SimModule, SimSettings};
use cc_kinematics::nalgebra::{Rotation3, Vector3};
use cc_kinematics::param::{non_negative, positive};
use cc_kinematics::{ArcParams, Pose, Real, Section, TendonMap};
use cc_sensing::mocap::{MocapEstimate, MocapSettings, from_plates};
use embedded_hal_bus::i2c::RefCellDevice;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};
use std::cell::RefCell;

/// Which controller of Fig. 2.9.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LoopKind {
    /// Feed-forward tendon lengths only.
    Open,
    /// Feed-forward plus PI on the cable-length error from the measured arc.
    Closed,
}

/// Settings of the host-side controllers and the measurement.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ControlSettings {
    /// Control and motion-capture rate, Hz (default: `100`).
    pub rate: Real,
    /// Proportional gain on the cable-length error (default: `0.2`).
    pub kp: Real,
    /// Integral gain, 1/s (default: `3.0`).
    pub ki: Real,
    /// Largest correction added to a feed-forward length, m (default: `0.005`).
    pub max_correction: Real,
    /// Cable-length error beyond which the PI holds its correction (a slew is under way,
    /// the feed-forward leads), m (default: `0.002`).
    pub gate: Real,
    /// Motion-capture position noise, m, standard deviation per axis (default: `1e-4`).
    pub position_noise: Real,
    /// Motion-capture orientation noise, rad, standard deviation per axis (default: `1e-3`).
    pub orientation_noise: Real,
    /// Section 2.4.4's estimator: the dead zone on the horizontal tip offset, m (default:
    /// [`MocapSettings::default`], 0.5 mm, which at the Fig. 2.10 step's `s = 4.5 cm` is a
    /// 0.02 rad bend).
    pub mocap: MocapSettings,
    /// Seed of the measurement noise (default: `7`).
    pub seed: u64,
}

impl Default for ControlSettings {
    fn default() -> Self {
        Self {
            rate: 100.0,
            kp: 0.2,
            ki: 3.0,
            max_correction: 0.005,
            gate: 0.002,
            position_noise: 1e-4,
            orientation_noise: 1e-3,
            mocap: MocapSettings::default(),
            seed: 7,
        }
    }
}

impl ControlSettings {
    /// Checks every field.
    ///
    /// # Errors
    /// [`HwError::InvalidParameter`] naming the first bad field.
    pub fn validate(&self) -> Result<(), HwError> {
        positive("rate", self.rate)?;
        non_negative("kp", self.kp)?;
        non_negative("ki", self.ki)?;
        non_negative("max_correction", self.max_correction)?;
        positive("gate", self.gate)?;
        non_negative("position_noise", self.position_noise)?;
        non_negative("orientation_noise", self.orientation_noise)?;
        self.mocap.validate()?;
        Ok(())
    }
}

/// Why a controller tick did not command the module.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TickError<E: core::fmt::Debug> {
    /// The desired arc is outside the section's limits; nothing was sent.
    #[error("desired arc refused before the bus: {0}")]
    Refused(#[source] HwError),
    /// The module did not acknowledge (after the driver's retries).
    #[error("module: {0:?}")]
    Module(E),
    /// The plate poses could not be turned into an arc (a non-finite pose); nothing was sent.
    #[error("measurement refused: {0}")]
    Measurement(#[source] cc_sensing::SensingError),
}

impl<E: Error> Error for TickError<E> {
    fn kind(&self) -> ErrorKind {
        match self {
            Self::Refused(_) => ErrorKind::OutOfRange,
            Self::Module(e) => e.kind(),
            Self::Measurement(_) => ErrorKind::Other,
        }
    }
}

/// The cable controller of Fig. 2.9 for one module, over any [`Module`].
///
/// ```
/// use cc_hw::control::{CableController, LoopKind, ControlSettings};
/// use cc_hw::{ModuleHardware, SimModule, SimSettings};
/// use cc_kinematics::{ArcParams, Section};
/// let sec = Section::origami_gen1();
/// let mut module = SimModule::new(0x10, &sec, &ModuleHardware::origami_gen1(), &SimSettings::default())?;
/// let mut ctl = CableController::new(&sec, LoopKind::Open, &ControlSettings::default())?;
/// let target = ArcParams::from_bend_angle(0.05, 0.3, 0.0);
/// for _ in 0..100 {
///     ctl.tick(&mut module, &target, None)?; // the module trait, no bus
///     module.advance(0.01);
/// }
/// assert!((module.true_config().length - 0.05).abs() < 3e-3);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Debug)]
pub struct CableController {
    section: Section,
    map: TendonMap,
    kind: LoopKind,
    settings: ControlSettings,
    integral: [Real; 3],
}

impl CableController {
    /// A controller for a module of geometry `section` (the model).
    ///
    /// # Errors
    /// [`HwError::InvalidParameter`] for invalid settings.
    pub fn new(
        section: &Section,
        kind: LoopKind,
        settings: &ControlSettings,
    ) -> Result<Self, HwError> {
        settings.validate()?;
        Ok(Self {
            section: section.clone(),
            map: TendonMap::new(section),
            kind,
            settings: settings.clone(),
            integral: [0.0; 3],
        })
    }

    /// Forgets the integral of the closed loop.
    pub fn reset(&mut self) {
        self.integral = [0.0; 3];
    }

    /// The tendon command `l_c` (m) for a desired arc and, closed loop, the measured one.
    /// Open loop (or closed loop without a measurement) it is the feed-forward `l_d`.
    ///
    /// # Errors
    /// [`HwError::Kinematics`] when the desired arc is outside the limits.
    pub fn command(
        &mut self,
        desired: &ArcParams,
        measured: Option<&ArcParams>,
    ) -> Result<[Real; 3], HwError> {
        self.section.check_arc(desired)?;
        let ld = self.map.lengths(desired);
        let (LoopKind::Closed, Some(m)) = (self.kind, measured) else {
            return Ok(ld);
        };
        let s = &self.settings;
        let dt = 1.0 / s.rate;
        let lm = self.map.lengths(m);
        let cmax = s.max_correction;
        // During a slew the error is the feed-forward's lag, not a model error: hold the
        // correction until every tendon is within the gate.
        let settled = (0..3).all(|i| (ld[i] - lm[i]).abs() < s.gate);
        let mut lc = ld;
        for i in 0..3 {
            let e = if settled { ld[i] - lm[i] } else { 0.0 };
            let candidate = self.integral[i] + e * dt;
            // Anti-windup: the integral alone may not exceed the correction bound.
            if (s.ki * candidate).abs() <= cmax {
                self.integral[i] = candidate;
            }
            lc[i] = ld[i] + (s.kp * e + s.ki * self.integral[i]).clamp(-cmax, cmax);
        }
        // Never command outside the limits: fall back to the feed-forward.
        if self
            .map
            .arc(lc)
            .is_ok_and(|q| self.section.check_arc(&q).is_ok())
        {
            Ok(lc)
        } else {
            Ok(ld)
        }
    }

    /// One control tick: computes the command and sends it to `module`.
    ///
    /// # Errors
    /// [`TickError::Refused`] (nothing sent) or [`TickError::Module`].
    pub fn tick<M: Module>(
        &mut self,
        module: &mut M,
        desired: &ArcParams,
        measured: Option<&ArcParams>,
    ) -> Result<crate::Ack, TickError<M::Error>> {
        let l = self
            .command(desired, measured)
            .map_err(TickError::Refused)?;
        module.set_cable_lengths(l).map_err(TickError::Module)
    }

    /// One tick closed on motion capture: the arc from the base and tip plate poses by
    /// section 2.4.4's estimator ([`from_plates`], with [`ControlSettings::mocap`]), then
    /// [`tick`](Self::tick) with it. Returns the acknowledgement and the estimate.
    ///
    /// # Errors
    /// [`TickError::Measurement`] for non-finite poses, then as [`tick`](Self::tick).
    pub fn tick_from_plates<M: Module>(
        &mut self,
        module: &mut M,
        desired: &ArcParams,
        base: &Pose,
        tip: &Pose,
    ) -> Result<(crate::Ack, MocapEstimate), TickError<M::Error>> {
        let m = from_plates(base, tip, &self.settings.mocap).map_err(TickError::Measurement)?;
        let ack = self.tick(module, desired, Some(&m.arc))?;
        Ok((ack, m))
    }
}

/// One module on the simulated bus, driven through the I2C driver, with motion capture.
#[derive(Debug)]
pub struct Rig {
    section: Section,
    bus: RefCell<SimBus>,
    settings: ControlSettings,
    rng: StdRng,
}

/// One sample of an experiment.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Sample {
    /// Time, s.
    pub t: Real,
    /// Desired arc.
    pub desired: ArcParams,
    /// Measured arc (motion capture, with noise).
    pub measured: MocapEstimate,
    /// True arc (the simulation's ground truth through the same estimator, so φ is read
    /// with the same dead zone).
    pub truth: MocapEstimate,
    /// True tip-plate position, m, module base frame.
    pub tip: [Real; 3],
    /// Desired tip-plate position, m.
    pub desired_tip: [Real; 3],
}

impl Rig {
    /// A rig for a module of geometry `section` (the host's model).
    ///
    /// # Errors
    /// [`HwError`] for invalid settings.
    pub fn new(
        section: &Section,
        hw: &ModuleHardware,
        sim: &SimSettings,
        settings: &ControlSettings,
    ) -> Result<Self, HwError> {
        settings.validate()?;
        let module = SimModule::new(0x10, section, hw, sim)?;
        Ok(Self {
            section: section.clone(),
            bus: RefCell::new(SimBus::new(vec![module])?),
            settings: settings.clone(),
            rng: StdRng::seed_from_u64(settings.seed),
        })
    }

    /// The true tip-plate pose and a noisy copy of it, as motion capture sees it.
    fn tip_plates(
        bus: &RefCell<SimBus>,
        rng: &mut StdRng,
        settings: &ControlSettings,
    ) -> (Pose, Pose) {
        let q = bus.borrow().modules()[0].true_config();
        let tip = q.transform();
        let sp = settings.position_noise;
        let so = settings.orientation_noise;
        let mut n3 = || Vector3::from_fn(|_, _| rng.sample::<Real, _>(StandardNormal));
        let noise_p = n3() * sp;
        let noise_r = Rotation3::new(n3() * so);
        let mut noisy = tip;
        noisy.translation.vector += noise_p;
        noisy.rotation = noise_r * noisy.rotation;
        (tip, noisy)
    }

    /// Runs `controller` for `duration` s toward the arc `desired(t)`, recording every tick.
    ///
    /// # Errors
    /// The first module error (no faults are injected on the rig, so any is a bug or a
    /// refusal); [`ErrorKind::OutOfRange`] when a desired arc is outside the limits.
    pub fn run(
        &mut self,
        controller: LoopKind,
        duration: Real,
        desired: &dyn Fn(Real) -> ArcParams,
    ) -> Result<Vec<Sample>, ErrorKind> {
        let Self {
            section,
            bus,
            settings,
            rng,
            ..
        } = self;
        let dt = 1.0 / settings.rate;
        let steps = (duration / dt).round() as usize;
        let (address, cal) = {
            let b = bus.borrow();
            (b.modules()[0].address(), b.modules()[0].calibration())
        };
        let bus = &*bus;
        let mut driver = ModuleDriver::new(RefCellDevice::new(bus), address, cal);
        let mut ctl =
            CableController::new(section, controller, settings).map_err(|_| ErrorKind::Other)?;
        let mut out = Vec::with_capacity(steps + 1);
        for k in 0..=steps {
            let t = k as Real * dt;
            let d = desired(t);
            let (tip, noisy) = Self::tip_plates(bus, rng, settings);
            let truth = from_plates(&Pose::identity(), &tip, &settings.mocap)
                .map_err(|_| ErrorKind::Other)?;
            let (_, m) = ctl
                .tick_from_plates(&mut driver, &d, &Pose::identity(), &noisy)
                .map_err(|e| e.kind())?;
            let dtip = d.to_exp().transform().translation.vector;
            let p = tip.translation.vector;
            out.push(Sample {
                t,
                desired: d,
                measured: m,
                truth,
                tip: [p.x, p.y, p.z],
                desired_tip: [dtip.x, dtip.y, dtip.z],
            });
            bus.borrow_mut().advance(dt);
        }
        Ok(out)
    }
}

/// Step-response figures of one parameter (MATLAB `stepinfo` conventions: relative to the
/// final value, the mean of the last 0.2 s).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct StepMetrics {
    /// Value before the step.
    pub initial: Real,
    /// Commanded value.
    pub target: Real,
    /// Final value reached.
    pub final_value: Real,
    /// 10 % → 90 % rise time, s (`None` when never reached).
    pub rise_time_s: Option<Real>,
    /// Largest excursion beyond the final value, as a fraction of the step.
    pub overshoot: Real,
    /// Time after which the value stays within 5 % of the step from the final value, s.
    pub settling_time_s: Option<Real>,
    /// Final value minus target.
    pub steady_state_error: Real,
}

/// Step metrics of a series `(t, y)` with the step at `t = 0`.
pub fn step_metrics(series: &[(Real, Real)], target: Real) -> StepMetrics {
    let initial = series.first().map_or(0.0, |p| p.1);
    let t_end = series.last().map_or(0.0, |p| p.0);
    let tail: Vec<Real> = series
        .iter()
        .filter(|p| p.0 >= t_end - 0.2)
        .map(|p| p.1)
        .collect();
    let final_value = tail.iter().sum::<Real>() / tail.len().max(1) as Real;
    let step = final_value - initial;
    let sign = step.signum();
    let at = |frac: Real| {
        series
            .iter()
            .find(|p| sign * (p.1 - initial) >= frac * step.abs())
            .map(|p| p.0)
    };
    let rise_time_s = match (at(0.1), at(0.9)) {
        (Some(a), Some(b)) if step.abs() > 0.0 => Some(b - a),
        _ => None,
    };
    let overshoot = if step.abs() > 0.0 {
        series
            .iter()
            .map(|p| sign * (p.1 - final_value) / step.abs())
            .fold(0.0, Real::max)
    } else {
        0.0
    };
    let band = 0.05 * step.abs();
    let settling_time_s = series
        .iter()
        .rposition(|p| (p.1 - final_value).abs() > band)
        .map(|i| series.get(i + 1).map_or(t_end, |p| p.0))
        .or(Some(0.0));
    StepMetrics {
        initial,
        target,
        final_value,
        rise_time_s,
        overshoot,
        settling_time_s,
        steady_state_error: final_value - target,
    }
}

/// The step of Fig. 2.10 for a module: from straight at full length to `θ = 30°`, `φ = 90°`
/// and the length that is 4.5 cm on the first-generation module (3.0–6.5 cm), i.e. the same
/// fraction `(4.5 − 3.0) / (6.5 − 3.0)` of the length range; `κ = θ / s` (11.64 1/m on gen 1).
pub fn fig_2_10_target(section: &Section) -> ArcParams {
    let f = (0.045 - 0.030) / (0.065 - 0.030);
    let s = section.length_min + f * (section.length_max - section.length_min);
    let theta = 30.0_f64.to_radians().min(section.bend_limit_at(s));
    ArcParams::from_bend_angle(s, theta, std::f64::consts::FRAC_PI_2)
}

/// Step figures of the four parameters of Fig. 2.10.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StepResponse {
    /// Arc length.
    pub s: StepMetrics,
    /// Bending direction.
    pub phi: StepMetrics,
    /// Curvature.
    pub kappa: StepMetrics,
    /// Bending angle.
    pub theta: StepMetrics,
    /// The run.
    #[serde(skip)]
    pub samples: Vec<Sample>,
}

/// Runs the Fig. 2.10 step for `duration` s. The figures are of the true arc (motion-capture
/// noise would add its own amplitude, about 0.1 mm and 1 mrad, to the overshoot).
///
/// # Errors
/// As [`Rig::run`] and [`Rig::new`].
pub fn step_response(
    section: &Section,
    hw: &ModuleHardware,
    sim: &SimSettings,
    settings: &ControlSettings,
    controller: LoopKind,
    duration: Real,
) -> Result<StepResponse, HwError> {
    let mut rig = Rig::new(section, hw, sim, settings)?;
    let target = fig_2_10_target(section);
    let samples =
        rig.run(controller, duration, &|_| target)
            .map_err(|k| HwError::InvalidParameter {
                name: "step target",
                value: target.length,
                reason: if k == ErrorKind::OutOfRange {
                    "outside the module's limits"
                } else {
                    "the simulated module refused a command"
                },
            })?;
    let series = |f: &dyn Fn(&ArcParams) -> Real| -> Vec<(Real, Real)> {
        samples.iter().map(|s| (s.t, f(&s.truth.arc))).collect()
    };
    Ok(StepResponse {
        s: step_metrics(&series(&|m| m.length), target.length),
        phi: step_metrics(&series(&|m| m.bend_direction), target.bend_direction),
        kappa: step_metrics(&series(&|m| m.curvature), target.curvature),
        theta: step_metrics(&series(&|m| m.bend_angle()), target.bend_angle()),
        samples,
    })
}

/// Circle-tracking errors (Table 2.4), m.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CircleErrors {
    /// Largest horizontal (x–y) tip error.
    pub max_horizontal_m: Real,
    /// RMS horizontal tip error.
    pub rms_horizontal_m: Real,
    /// Largest vertical (z) tip error.
    pub max_vertical_m: Real,
    /// RMS vertical tip error.
    pub rms_vertical_m: Real,
    /// Time before the circle starts (not scored), s.
    pub lead_in_s: Real,
    /// The run.
    #[serde(skip)]
    pub samples: Vec<Sample>,
}

/// Tracks the circle of section 2.4.5: `s` and `κ` of the Fig. 2.10 step, `φ` swept over
/// `[0, 2π]` in `period` s, after `lead_in` s holding `φ = 0` (not scored). Errors are of the
/// true tip-plate position against the desired one.
///
/// # Errors
/// As [`Rig::run`] and [`Rig::new`].
pub fn circle_tracking(
    section: &Section,
    hw: &ModuleHardware,
    sim: &SimSettings,
    settings: &ControlSettings,
    controller: LoopKind,
    period: Real,
    lead_in: Real,
) -> Result<CircleErrors, HwError> {
    positive("period", period)?;
    non_negative("lead_in", lead_in)?;
    let mut rig = Rig::new(section, hw, sim, settings)?;
    let target = fig_2_10_target(section);
    let desired = move |t: Real| {
        let phi = if t < lead_in {
            0.0
        } else {
            std::f64::consts::TAU * ((t - lead_in) / period).min(1.0)
        };
        ArcParams::new(target.length, target.curvature, phi)
    };
    let samples = rig
        .run(controller, lead_in + period, &desired)
        .map_err(|_| HwError::InvalidParameter {
            name: "circle",
            value: target.length,
            reason: "the simulated module refused a command",
        })?;
    let scored: Vec<&Sample> = samples.iter().filter(|s| s.t >= lead_in).collect();
    let (mut mh, mut sh, mut mv, mut sv) = (0.0_f64, 0.0, 0.0_f64, 0.0);
    for s in &scored {
        let h = (s.tip[0] - s.desired_tip[0]).hypot(s.tip[1] - s.desired_tip[1]);
        let v = (s.tip[2] - s.desired_tip[2]).abs();
        mh = mh.max(h);
        mv = mv.max(v);
        sh += h * h;
        sv += v * v;
    }
    let n = scored.len().max(1) as Real;
    Ok(CircleErrors {
        max_horizontal_m: mh,
        rms_horizontal_m: (sh / n).sqrt(),
        max_vertical_m: mv,
        rms_vertical_m: (sv / n).sqrt(),
        lead_in_s: lead_in,
        samples,
    })
}

/// Table 2.4 as printed, m: (max horizontal, RMS horizontal, max vertical, RMS vertical),
/// open loop then closed loop.
pub const TABLE_2_4: [[Real; 4]; 2] = [
    [1.237e-3, 0.734e-3, 0.970e-3, 0.579e-3],
    [1.097e-3, 0.681e-3, 0.820e-3, 0.373e-3],
];
