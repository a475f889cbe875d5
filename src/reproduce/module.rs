//! Chapter 2's single-module results on the simulated module: the Fig. 2.10 step and the
//! Table 2.4 circle, open and closed loop (Fig. 2.9), the scalability limits of Table 2.3, and
//! section 2.4.4's motion-capture formulas as printed.
//!
//! The experiments run a [`cc_hw::SimModule`] behind the simulated bus and the I2C driver, so
//! the same driver code as on hardware carries every command, and close the loop with
//! [`cc_hw::control::CableController`] on the plate poses a simulated motion-capture system
//! sees ([`Rig`], [`Tracker`]). The step and circle figures are of the true arc and tip (the
//! simulation's ground truth); the closed loop sees only the noisy plates.
//!
//! | study | dissertation | typed result |
//! | --- | --- | --- |
//! | [`step`] | Fig. 2.10: rise 0.5 s, no overshoot | [`step_study`] → [`StepStudy`] |
//! | [`circle`] | Table 2.4 ([`TABLE_2_4`]) | [`circle_study`] → [`CircleStudy`] |
//! | [`scalability`] | Table 2.3 ([`dissertation_table_2_3`]), eqs. 2.5–2.6 ([`printed_equations`]) | [`scalability_report`] → [`ScalabilityReport`] |
//!
//! [`printed_plate_estimate`] is section 2.4.4's estimator as the dissertation prints it, with
//! `φ` read from the world (camera) frame; the library's estimator,
//! [`cc_sensing::mocap::from_plates`], reads it in the base plate's frame. Both share the
//! cosine rule and the dead zone ([`cc_sensing::mocap::arc_from_chord`]): they differ only in
//! the frame of the tip offset, which is what a study of the printed formula measures.
//!
//! # Why the simulated figures differ from the dissertation's
//! The step rises in 0.3–0.45 s, set by the motor's no-load speed on the 38.6 mm travel of
//! tendon 1 (`ω₀ r` = 79 mm/s), with no overshoot, like Fig. 2.10's 0.5 s. The simulated
//! plant's error is almost a constant (the body about 1.3 mm longer than commanded: cable
//! stretch under the 4–5 N spring load, the 0.5 mm zero offset, slack), which feedback
//! removes, so the closed-loop circle errors are far below Table 2.4's, and the open-loop
//! errors are of the same millimetre order but mostly vertical (the length error). The
//! dissertation's module kept most of its error under feedback ("no significant improvement",
//! section 2.5), which points at friction, fold hysteresis and disturbances the model does not
//! have. The largest horizontal error in both loops is the lag at the start of the sweep.

use super::report::{self, Options, Section};
use cc_hw::control::{CableController, ControlSettings, LoopKind};
use cc_hw::hardware::GRAVITY;
use cc_hw::protocol::ADDRESS_CODES;
use cc_hw::scalability::{
    AxialLimit, BusLimit, ScalabilityTable, TorsionLimit, TransverseActuated, TransversePassive,
    bend_arm, scalability as first_principles,
};
use cc_hw::{ErrorKind, HwError, ModuleHardware, SimBus, SimModule, SimSettings, sim_drivers};
use cc_kinematics::nalgebra::Rotation3;
use cc_kinematics::param::{non_negative, positive};
use cc_kinematics::{ArcParams, Pose, Real, Vec3};
use cc_sensing::SensingError;
use cc_sensing::mocap::{MocapEstimate, MocapSettings, arc_from_chord, bend_angle, from_plates};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};
use std::cell::RefCell;

/// The command that reruns this module's studies.
const RERUN: &str = "cargo run --release --example reproduce -- module";

/// Section 2.4.4 as printed: `θ = atan(‖t_n × b_n‖ / t_n · b_n)`, `l = ‖p_b − p_t‖`,
/// `ρ = √(l² / 2(1 − cos θ))`, `κ = 1/ρ`, `φ = atan((p_ty − p_by)/(p_tx − p_bx))` with world
/// (camera) coordinates, and the dead zone on the world horizontal offset. Equal to the
/// library's [`cc_sensing::mocap::from_plates`] when the base plate is level with its `x`
/// axis along the camera's; biased by the base's heading otherwise.
///
/// The torsion is reported as 0 (the printed formulas cannot see it); the position residual
/// is the distance from the measured tip to the fitted arc's tip placed on the base plate.
///
/// # Errors
/// [`SensingError::Invalid`] for non-finite poses or a negative dead zone.
pub fn printed_plate_estimate(
    base: &Pose,
    tip: &Pose,
    settings: &MocapSettings,
) -> Result<MocapEstimate, SensingError> {
    let finite = |p: &Pose| {
        p.translation.vector.iter().all(|x| x.is_finite())
            && p.rotation.matrix().iter().all(|x| x.is_finite())
    };
    if !(finite(base) && finite(tip)) {
        return Err(SensingError::Invalid {
            field: "plate pose",
            value: Real::NAN,
            reason: "pose must be finite",
        });
    }
    let world_chord = tip.translation.vector - base.translation.vector;
    let arc = arc_from_chord(bend_angle(base, tip), &world_chord, settings)?;
    let fitted = base * arc.to_exp().transform();
    Ok(MocapEstimate {
        arc,
        torsion: 0.0,
        position_residual: (fitted.translation.vector - tip.translation.vector).norm(),
    })
}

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
    /// The estimator (default: [`MocapSettings::default`], a 0.5 mm dead zone, which at the
    /// step's `s = 4.5 cm` is a 0.02 rad bend).
    pub mocap: MocapSettings,
    /// Seed of the noise (default: `7`).
    pub seed: u64,
}

impl Default for Tracker {
    fn default() -> Self {
        Self {
            position_noise: 1e-4,
            orientation_noise: 1e-3,
            mocap: MocapSettings::default(),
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
        let mut out = Vec::with_capacity(steps + 1);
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

/// Table 2.4 as printed, m: (max horizontal, RMS horizontal, max vertical, RMS vertical),
/// open loop then closed loop.
pub const TABLE_2_4: [[Real; 4]; 2] = [
    [1.237e-3, 0.734e-3, 0.970e-3, 0.579e-3],
    [1.097e-3, 0.681e-3, 0.820e-3, 0.373e-3],
];

/// Fig. 2.10 as stated in the text: rise time 0.5 s for both loops, no overshoot; the
/// steady state is reached within about 1 s.
pub const FIG_2_10: StepFigures = StepFigures {
    rise_time_s: 0.5,
    overshoot: 0.0,
    settling_time_s: 1.0,
};

/// The step figures the dissertation states (Fig. 2.10's text).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct StepFigures {
    /// Rise time, s.
    pub rise_time_s: Real,
    /// Overshoot, fraction of the step.
    pub overshoot: Real,
    /// Time to steady state, s.
    pub settling_time_s: Real,
}

/// Our figures, the printed ones, and the printed equations at the printed counts
/// (the JSON of `cctk scalability`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ScalabilityReport {
    /// First principles (the headline figures, [`cc_hw::scalability::scalability`]).
    #[serde(flatten)]
    pub ours: ScalabilityTable,
    /// Table 2.3 and the battery example as printed (first-generation module).
    pub dissertation: ScalabilityTable,
    /// The printed equations 2.5/2.6 (factorials) at the dissertation's module counts.
    pub printed_equations: ScalabilityTable,
}

/// Table 2.3 and the battery example as printed in the dissertation (section 2.4.3).
pub fn dissertation_table_2_3() -> ScalabilityTable {
    use cc_hw::scalability::{CurrentLimit, MotorTorqueLimit};
    ScalabilityTable {
        axial: AxialLimit {
            modules: 7,
            displacement_m: 0.01,
        },
        transverse_passive: TransversePassive {
            modules: 3,
            base_torque_nm: 0.5261,
            capacity_nm: 9.81 * 0.065,
        },
        transverse_actuated: TransverseActuated {
            modules: 3,
            extra_payload_kg: 0.252,
            base_torque_nm: 0.5261,
            capacity_nm: 1.1266,
        },
        torsion: TorsionLimit {
            modules: 5,
            twist_rad: 16.3_f64.to_radians(),
            twist_deg: 16.3,
            bend_arm_m: 0.0413,
        },
        motor_torque: MotorTorqueLimit {
            modules: 70,
            payload_kg: 7.71,
        },
        bus_addresses: BusLimit {
            modules: 128,
            address_codes: 128,
        },
        interconnect_current: CurrentLimit {
            modules: 9,
            module_stall_current_a: 3.0 * 0.72,
        },
        battery_minutes: 42.5,
        motor_mean_current_a: 0.345,
    }
}

/// The printed equations evaluated at the dissertation's module counts (7 axial, 3
/// transverse, 5 torsion): eq. 2.5, `τ(n) = m g (n L/2 + n! L)`, for both transverse rows
/// (payload arm `L_b + n L`), eq. 2.6, `τ(n) = m g (n L_bend + n L/2 + (n−1)! L)`, and 128 bus
/// addresses. The motor-torque, interconnect and battery rows have no printed equation that
/// differs from first principles and are those of [`cc_hw::scalability::scalability`].
///
/// # Errors
/// [`HwError::InvalidParameter`] when `hw` fails [`ModuleHardware::validate`].
pub fn printed_equations(
    sec: &cc_kinematics::Section,
    hw: &ModuleHardware,
) -> Result<ScalabilityTable, HwError> {
    let counts = dissertation_table_2_3();
    let mut t = first_principles(sec, hw)?;
    let (w, l) = (hw.mass * GRAVITY, sec.length_max);
    let factorial = |n: usize| (1..=n).map(|k| k as Real).product::<Real>();
    let eq_2_5 = |n: usize| w * (n as Real * l / 2.0 + factorial(n) * l);
    let l_bend = bend_arm(l, hw.torsion_base_bend);
    let eq_2_6 = |n: usize| {
        w * (n as Real * l_bend + n as Real * l / 2.0 + factorial(n.saturating_sub(1)) * l)
    };
    let n = counts.axial.modules;
    t.axial = AxialLimit {
        modules: n,
        displacement_m: n as Real * w / hw.axial_stiffness,
    };
    let n = counts.transverse_passive.modules;
    t.transverse_passive = TransversePassive {
        modules: n,
        base_torque_nm: eq_2_5(n),
        capacity_nm: hw.bend_stiffness * hw.max_bend_deflection,
    };
    let n = counts.transverse_actuated.modules;
    let cap = hw.actuated_bend_capacity;
    t.transverse_actuated = TransverseActuated {
        modules: n,
        extra_payload_kg: (cap - eq_2_5(n)) / (GRAVITY * (hw.actuated_base_arm + n as Real * l)),
        base_torque_nm: eq_2_5(n),
        capacity_nm: cap,
    };
    let n = counts.torsion.modules;
    let twist = eq_2_6(n) / hw.torsional_stiffness;
    t.torsion = TorsionLimit {
        modules: n,
        twist_rad: twist,
        twist_deg: twist.to_degrees(),
        bend_arm_m: l_bend,
    };
    t.bus_addresses.modules = ADDRESS_CODES;
    Ok(t)
}

/// First principles, the printed table and the printed equations for one module design.
///
/// # Errors
/// [`HwError::InvalidParameter`] when `hw` fails [`ModuleHardware::validate`].
pub fn scalability_report(
    sec: &cc_kinematics::Section,
    hw: &ModuleHardware,
) -> Result<ScalabilityReport, HwError> {
    Ok(ScalabilityReport {
        ours: first_principles(sec, hw)?,
        dissertation: dissertation_table_2_3(),
        printed_equations: printed_equations(sec, hw)?,
    })
}

/// The Fig. 2.10 step on [`Rig::origami_gen1`], both loops, 3 s.
#[derive(Clone, Debug, PartialEq)]
pub struct StepStudy {
    /// The commanded arc.
    pub target: ArcParams,
    /// Open loop.
    pub open: StepResponse,
    /// Closed loop.
    pub closed: StepResponse,
}

/// Runs the step of [`StepStudy`].
///
/// # Errors
/// As [`Rig::step_response`].
pub fn step_study() -> Result<StepStudy, HwError> {
    let rig = Rig::origami_gen1();
    Ok(StepStudy {
        target: fig_2_10_target(&rig.section),
        open: rig.step_response(LoopKind::Open, 3.0)?,
        closed: rig.step_response(LoopKind::Closed, 3.0)?,
    })
}

/// The Table 2.4 circle on [`Rig::origami_gen1`], both loops: φ once round in 10 s after a
/// 2 s lead-in.
#[derive(Clone, Debug, PartialEq)]
pub struct CircleStudy {
    /// Open loop.
    pub open: CircleErrors,
    /// Closed loop.
    pub closed: CircleErrors,
}

/// Runs the circle of [`CircleStudy`].
///
/// # Errors
/// As [`Rig::circle_tracking`].
pub fn circle_study() -> Result<CircleStudy, HwError> {
    let rig = Rig::origami_gen1();
    Ok(CircleStudy {
        open: rig.circle_tracking(LoopKind::Open, 10.0, 2.0)?,
        closed: rig.circle_tracking(LoopKind::Closed, 10.0, 2.0)?,
    })
}

/// Fig. 2.10: the step table, ours beside the dissertation's figures; `module_step.svg`.
///
/// # Errors
/// A failed run or picture, or a claim that does not hold: every rise of `s`, `κ`, `θ` in
/// 0.2–0.7 s, overshoot below 2 %, settled within 1 s, and the closed loop's curvature error
/// below 1 % where the open loop's exceeds 3 %.
pub fn step(opts: &Options) -> report::Result<Section> {
    let r = step_study()?;
    let mut sec = Section::new("Step response (Fig. 2.10)", RERUN);
    let t = r.target;
    sec.line(format!(
        "Simulated first-generation module, from straight at 6.5 cm to s = {:.1} cm, θ = {:.0}°, \
         φ = {:.0}° (κ = {:.2} 1/m), through the I2C driver; true arc, open and closed loop \
         (Fig. 2.9). The dissertation: rise {} s for both loops, no overshoot.",
        t.length * 100.0,
        t.bend_angle().to_degrees(),
        t.bend_direction.to_degrees(),
        t.curvature,
        FIG_2_10.rise_time_s
    ));
    let cell = |x: Option<Real>| x.map_or_else(|| "–".to_owned(), |v| format!("{v:.2}"));
    let mut rows = Vec::new();
    for (name, resp) in [("open", &r.open), ("closed", &r.closed)] {
        for (p, m, unit, scale) in [
            ("s", resp.s, "mm", 1e3),
            ("φ", resp.phi, "°", Real::to_degrees(1.0)),
            ("κ", resp.kappa, "1/m", 1.0),
            ("θ", resp.theta, "°", Real::to_degrees(1.0)),
        ] {
            rows.push(vec![
                name.to_owned(),
                p.to_owned(),
                cell(m.rise_time_s),
                format!("{:.1}", 100.0 * m.overshoot),
                cell(m.settling_time_s),
                format!("{:+.3} {unit}", m.steady_state_error * scale),
            ]);
        }
    }
    rows.push(vec![
        "dissertation".into(),
        "all".into(),
        format!("{:.1}", FIG_2_10.rise_time_s),
        format!("{:.0}", 100.0 * FIG_2_10.overshoot),
        format!("≈ {:.0}", FIG_2_10.settling_time_s),
        "–".into(),
    ]);
    sec.table(
        &[
            "loop",
            "parameter",
            "rise 10–90 % (s)",
            "overshoot (%)",
            "settling 5 % (s)",
            "final − target",
        ],
        &rows,
    );
    sec.line(
        "φ reads 0 until the bend leaves the estimator's dead zone, then jumps to 90°: a step \
         from straight has no φ rise to speak of.",
    );
    for (name, resp) in [("open", &r.open), ("closed", &r.closed)] {
        for (p, m) in [("s", resp.s), ("κ", resp.kappa), ("θ", resp.theta)] {
            let rise = m.rise_time_s.unwrap_or(Real::NAN);
            report::ensure((0.2..0.7).contains(&rise), || {
                format!("{name} loop {p}: rise {rise} s is not in 0.2–0.7 s")
            })?;
            report::ensure(m.overshoot < 0.02, || {
                format!("{name} loop {p}: overshoot {} ≥ 2 %", m.overshoot)
            })?;
            let settle = m.settling_time_s.unwrap_or(Real::INFINITY);
            report::ensure(settle < 1.0, || {
                format!("{name} loop {p}: settles at {settle} s, not within 1 s")
            })?;
        }
    }
    let (ko, kc) = (
        r.open.kappa.steady_state_error.abs(),
        r.closed.kappa.steady_state_error.abs(),
    );
    report::ensure(ko > 0.03 * t.curvature && kc < 0.01 * t.curvature, || {
        format!("curvature error open {ko} (must exceed 3 %), closed {kc} (must stay below 1 %)")
    })?;
    if let Some(path) = opts.plot_path("module_step.svg")? {
        crate::plot::hw::step_response_svg(&path, &r.open, &r.closed)?;
        sec.plot("module_step.svg");
    }
    Ok(sec)
}

/// Table 2.4: the circle's tip errors, ours beside the printed ones; `module_circle.svg`.
///
/// # Errors
/// A failed run or picture, or a claim that does not hold: closed loop below open loop in
/// both RMS errors, and the open loop's errors of the millimetre order (10 µm to 5 mm).
pub fn circle(opts: &Options) -> report::Result<Section> {
    let r = circle_study()?;
    let mut sec = Section::new("Circle tracking (Table 2.4)", RERUN);
    sec.line(
        "The step's s and κ with φ swept once round in 10 s (after 2 s at φ = 0, not scored); \
         true tip-plate position against the desired one, mm, ours | dissertation.",
    );
    let (o, c) = (&r.open, &r.closed);
    let rows: Vec<Vec<String>> = [
        ("max horizontal", o.max_horizontal_m, c.max_horizontal_m),
        ("RMS horizontal", o.rms_horizontal_m, c.rms_horizontal_m),
        ("max vertical", o.max_vertical_m, c.max_vertical_m),
        ("RMS vertical", o.rms_vertical_m, c.rms_vertical_m),
    ]
    .iter()
    .enumerate()
    .map(|(k, (name, open, closed))| {
        vec![
            (*name).to_owned(),
            format!("{:.3} | {:.3}", open * 1e3, TABLE_2_4[0][k] * 1e3),
            format!("{:.3} | {:.3}", closed * 1e3, TABLE_2_4[1][k] * 1e3),
        ]
    })
    .collect();
    sec.table(&["", "open loop", "closed loop"], &rows);
    report::ensure(
        c.rms_vertical_m < o.rms_vertical_m && c.rms_horizontal_m < o.rms_horizontal_m,
        || format!("closed loop does not beat open loop: {c:?} vs {o:?}"),
    )?;
    for v in [o.max_horizontal_m, o.max_vertical_m] {
        report::ensure(v > 1e-5 && v < 5e-3, || {
            format!("open-loop error {v} m is not of the millimetre order")
        })?;
    }
    if let Some(path) = opts.plot_path("module_circle.svg")? {
        crate::plot::hw::circle_svg(&path, o, c)?;
        sec.plot("module_circle.svg");
    }
    Ok(sec)
}

/// Table 2.3 and the battery life: first principles beside the printed table and the printed
/// equations at the printed counts, for the first-generation module.
///
/// # Errors
/// A claim that does not hold: the printed equations reproduce every printed figure to half
/// a unit of its last digit, and first principles give 70 modules by motor torque, 9 by
/// interconnect current and 42.5 minutes of battery.
pub fn scalability(_opts: &Options) -> report::Result<Section> {
    let sec_g1 = cc_kinematics::Section::origami_gen1();
    let r = scalability_report(&sec_g1, &ModuleHardware::origami_gen1())?;
    let mut sec = Section::new("Scalability (Table 2.3)", RERUN);
    sec.line(
        "First-generation module. First principles sum the modules' moments (triangular \
         numbers) where eqs. 2.5 and 2.6 print factorials; the printed equations at the printed \
         counts reproduce every printed figure.",
    );
    let cells = |t: &ScalabilityTable| -> Vec<String> {
        vec![
            format!(
                "{} ({:.2} cm)",
                t.axial.modules,
                t.axial.displacement_m * 100.0
            ),
            format!(
                "{} ({:.4} N·m)",
                t.transverse_passive.modules, t.transverse_passive.base_torque_nm
            ),
            format!(
                "{} (+{:.0} g)",
                t.transverse_actuated.modules,
                t.transverse_actuated.extra_payload_kg * 1e3
            ),
            format!("{} ({:.1}°)", t.torsion.modules, t.torsion.twist_deg),
            format!(
                "{} ({:.2} kg)",
                t.motor_torque.modules, t.motor_torque.payload_kg
            ),
            format!("{}", t.bus_addresses.modules),
            format!("{}", t.interconnect_current.modules),
            format!("{:.1} min", t.battery_minutes),
        ]
    };
    let names = [
        "axial loading",
        "transverse, un-actuated base",
        "transverse, actuated base",
        "torsional loading",
        "maximum motor torque",
        "I2C addresses",
        "interconnect current",
        "battery life (3 modules)",
    ];
    let (a, b, c) = (
        cells(&r.ours),
        cells(&r.dissertation),
        cells(&r.printed_equations),
    );
    let rows: Vec<Vec<String>> = (0..names.len())
        .map(|i| {
            vec![
                names[i].to_owned(),
                a[i].clone(),
                b[i].clone(),
                c[i].clone(),
            ]
        })
        .collect();
    sec.table(
        &[
            "limit",
            "first principles",
            "dissertation",
            "printed eqs. at printed counts",
        ],
        &rows,
    );
    let (p, d) = (&r.printed_equations, &r.dissertation);
    let close = |x: Real, y: Real, half_digit: Real| (x - y).abs() < half_digit;
    report::ensure(
        close(p.axial.displacement_m * 100.0, 1.0, 0.05)
            && close(
                p.transverse_passive.base_torque_nm,
                d.transverse_passive.base_torque_nm,
                0.00005,
            )
            && close(
                p.transverse_actuated.extra_payload_kg,
                d.transverse_actuated.extra_payload_kg,
                0.0005,
            )
            && close(p.torsion.twist_deg, d.torsion.twist_deg, 0.05)
            && close(p.motor_torque.payload_kg, d.motor_torque.payload_kg, 0.005)
            && close(p.battery_minutes, d.battery_minutes, 0.05),
        || format!("the printed equations do not reproduce the printed table: {p:?}"),
    )?;
    let o = &r.ours;
    report::ensure(
        o.motor_torque.modules == 70
            && o.interconnect_current.modules == 9
            && close(o.battery_minutes, 42.5, 0.05),
        || format!("first principles: {o:?}"),
    )?;
    Ok(sec)
}

/// Every study of this module, in order: [`step`], [`circle`], [`scalability`].
///
/// # Errors
/// The first study that fails.
pub fn sections(opts: &Options) -> report::Result<Vec<Section>> {
    Ok(vec![step(opts)?, circle(opts)?, scalability(opts)?])
}
