//! The rig of the single-module experiments: one simulated module behind the bus and the
//! I2C driver, a Fig. 2.9 controller, simulated motion capture; the step and circle runs and
//! their figures.

use cc_hw::control::{CableController, ControlSettings, LoopKind};
use cc_hw::{ErrorKind, HwError, ModuleHardware, SimBus, SimModule, SimSettings, sim_drivers};
use cc_kinematics::nalgebra::Rotation3;
use cc_kinematics::param::{non_negative, positive};
use cc_kinematics::{ArcParams, Pose, Real, Vec3};
use cc_sensing::mocap::{MocapEstimate, MocapSettings, from_plates};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};
use std::cell::RefCell;

/// The simulated motion-capture system of the rig: Gaussian noise on the tip plate's pose
/// (the base plate is the fixed world frame) and section 2.4.4's estimator.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Tracker {
    /// Position noise, m, standard deviation per axis (default: `1e-4`, the sub-millimetre
    /// resolution section 2.4.4 states).
    pub position_noise: Real,
    /// Orientation noise, rad, standard deviation per axis (default: `1e-3`).
    pub orientation_noise: Real,
    /// The estimator (default: φ read as 0 below a 0.02 rad bend, the dissertation's filter
    /// "around zero", whose value it does not give).
    pub mocap: MocapSettings,
    /// Seed of the noise (default: `7`).
    pub seed: u64,
}

impl Default for Tracker {
    fn default() -> Self {
        Self {
            position_noise: 1e-4,
            orientation_noise: 1e-3,
            mocap: MocapSettings { dead_zone: 0.02 },
            seed: 7,
        }
    }
}

impl Tracker {
    /// Checks every field.
    ///
    /// # Errors
    /// [`HwError::InvalidParameter`] naming the first bad field.
    pub fn validate(&self) -> Result<(), HwError> {
        non_negative("position_noise", self.position_noise)?;
        non_negative("orientation_noise", self.orientation_noise)?;
        self.mocap.validate()?;
        Ok(())
    }

    /// A noisy copy of the true tip-plate pose `tip`.
    fn observe(&self, tip: &Pose, rng: &mut StdRng) -> Pose {
        let mut n3 = || Vec3::from_fn(|_, _| rng.sample::<Real, _>(StandardNormal));
        let dp = n3() * self.position_noise;
        let dr = Rotation3::new(n3() * self.orientation_noise);
        let mut noisy = *tip;
        noisy.translation.vector += dp;
        noisy.rotation = dr * noisy.rotation;
        noisy
    }
}

/// One module on the simulated bus, driven through the I2C driver by a Fig. 2.9 controller,
/// observed by motion capture.
#[derive(Clone, Debug, PartialEq)]
pub struct Rig {
    /// The host's model of the module (the plant differs from it by `sim`).
    pub section: cc_kinematics::Section,
    /// Motor, spool and body parameters.
    pub hardware: ModuleHardware,
    /// The simulated plant and firmware.
    pub sim: SimSettings,
    /// The controller's rate and gains.
    pub control: ControlSettings,
    /// Motion capture.
    pub tracker: Tracker,
}

/// One sample of a rig run, at one control tick.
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
    /// A rig for a module of model `section`, hardware `hardware` and plant `sim`, with the
    /// default controller and tracker.
    pub fn new(
        section: &cc_kinematics::Section,
        hardware: &ModuleHardware,
        sim: &SimSettings,
    ) -> Self {
        Self {
            section: section.clone(),
            hardware: hardware.clone(),
            sim: sim.clone(),
            control: ControlSettings::default(),
            tracker: Tracker::default(),
        }
    }

    /// The configuration of the figures in `RESULTS.md`: the first-generation module of
    /// chapter 2 with the default plant, controller and tracker.
    pub fn origami_gen1() -> Self {
        Self::new(
            &cc_kinematics::Section::origami_gen1(),
            &ModuleHardware::origami_gen1(),
            &SimSettings::default(),
        )
    }

    /// Runs `controller` for `duration` s toward the arc `desired(t)` on a fresh module (homed,
    /// straight at full length), recording every tick at [`ControlSettings::rate`].
    ///
    /// # Errors
    /// [`HwError`] for invalid settings, and [`HwError::InvalidParameter`] naming the time
    /// of a tick whose desired arc was refused (outside the limits) or whose command the
    /// module did not take.
    pub fn run(
        &self,
        controller: LoopKind,
        duration: Real,
        desired: &dyn Fn(Real) -> ArcParams,
    ) -> Result<Vec<Sample>, HwError> {
        self.control.validate()?;
        self.tracker.validate()?;
        non_negative("duration", duration)?;
        let module = SimModule::new(0x10, &self.section, &self.hardware, &self.sim)?;
        let bus = RefCell::new(SimBus::new(vec![module])?);
        let mut driver = sim_drivers(&bus).pop().ok_or(HwError::ModuleCount {
            expected: 1,
            got: 0,
        })?;
        let mut ctl = CableController::new(&self.section, controller, &self.control)?;
        let mut rng = StdRng::seed_from_u64(self.tracker.seed);
        let dt = 1.0 / self.control.rate;
        let steps = (duration / dt).round() as usize;
        let mut out = Vec::new();
        for k in 0..=steps {
            let t = k as Real * dt;
            let d = desired(t);
            let tip = bus.borrow().modules()[0].true_config().transform();
            let noisy = self.tracker.observe(&tip, &mut rng);
            let truth = from_plates(&Pose::identity(), &tip, &self.tracker.mocap)?;
            let (_, measured) = ctl
                .tick_from_plates(
                    &mut driver,
                    &d,
                    &Pose::identity(),
                    &noisy,
                    &self.tracker.mocap,
                )
                .map_err(|e| HwError::InvalidParameter {
                    name: "desired arc at t [s]",
                    value: t,
                    reason: match cc_hw::Error::kind(&e) {
                        ErrorKind::OutOfRange => "outside the module's limits",
                        ErrorKind::Fault => {
                            "the simulated module latched a fault (a stalled motor or a stuck \
                             encoder: see the --sim settings fault_window, slack and \
                             cable_stiffness)"
                        }
                        _ => "the simulated module refused a command",
                    },
                })?;
            let dtip = d.to_exp().transform().translation.vector;
            let p = tip.translation.vector;
            out.push(Sample {
                t,
                desired: d,
                measured,
                truth,
                tip: [p.x, p.y, p.z],
                desired_tip: [dtip.x, dtip.y, dtip.z],
            });
            bus.borrow_mut().advance(dt);
        }
        Ok(out)
    }

    /// The Fig. 2.10 step ([`fig_2_10_target`]) for `duration` s. The figures are of the true
    /// arc (motion-capture noise would add its own amplitude, about 0.1 mm and 1 mrad, to the
    /// overshoot).
    ///
    /// # Errors
    /// As [`run`](Self::run).
    pub fn step_response(
        &self,
        controller: LoopKind,
        duration: Real,
    ) -> Result<StepResponse, HwError> {
        let target = fig_2_10_target(&self.section);
        let samples = self.run(controller, duration, &|_| target)?;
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

    /// Tracks the circle of section 2.4.5: `s` and `κ` of the Fig. 2.10 step, `φ` swept over
    /// `[0, 2π]` in `period` s, after `lead_in` s holding `φ = 0` (not scored). Errors are of
    /// the true tip-plate position against the desired one.
    ///
    /// # Errors
    /// [`HwError::InvalidParameter`] for a bad period or lead-in; as [`run`](Self::run).
    pub fn circle_tracking(
        &self,
        controller: LoopKind,
        period: Real,
        lead_in: Real,
    ) -> Result<CircleErrors, HwError> {
        positive("period", period)?;
        non_negative("lead_in", lead_in)?;
        let target = fig_2_10_target(&self.section);
        let desired = move |t: Real| {
            let phi = if t < lead_in {
                0.0
            } else {
                std::f64::consts::TAU * ((t - lead_in) / period).min(1.0)
            };
            ArcParams::new(target.length, target.curvature, phi)
        };
        let samples = self.run(controller, lead_in + period, &desired)?;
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
pub fn fig_2_10_target(section: &cc_kinematics::Section) -> ArcParams {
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
