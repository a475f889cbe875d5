//! Cable controllers of Fig. 2.9 on one module.
//!
//! * **Open loop** (Fig. 2.9a): the desired arc `(s_d, θ_d, φ_d)` → tendon lengths by the
//!   model's eq. 2.4 → encoder targets for the module's PID.
//! * **Closed loop** (Fig. 2.9b): the measured arc → measured tendon lengths `l_m` by the same
//!   map; a PI on `e = l_d − l_m` is added to the feed-forward:
//!   `l_c = l_d + K_p e + K_i ∫ e dt`.
//!
//! [`CableController`] implements both over the generic [`Module`] trait, one tick at
//! [`ControlSettings::rate`], so the same controller drives a [`crate::SimModule`] directly,
//! a module behind the simulated bus and the I2C driver, or a real module. The measured arc
//! comes from any sensor; [`CableController::tick_from_plates`] takes it from motion capture
//! through section 2.4.4's estimator ([`cc_sensing::mocap::from_plates`], the bending plane
//! from the plate normals in the base-plate frame). The closed loop holds its correction while any tendon error exceeds
//! [`ControlSettings::gate`] (during a slew the error is the feed-forward's lag, and
//! integrating it would overshoot), and never commands outside the section's limits.
//!
//! The experiments of sections 2.4.4–2.4.5 (the Fig. 2.10 step and the Table 2.4 circle on the
//! simulated module) are in the facade's reproduction, `cc_toolkit::reproduce::module`; their
//! figures are in `RESULTS.md` at the repository root, section «Step response (Fig. 2.10)» and
//! «Circle tracking (Table 2.4)».

use crate::error::{Error, ErrorKind, HwError};
use crate::module::Module;
use cc_kinematics::param::{non_negative, positive};
use cc_kinematics::{ArcParams, Pose, Real, Section, TendonMap};
use cc_sensing::mocap::{MocapEstimate, MocapSettings, from_plates};
use serde::{Deserialize, Serialize};

/// Which controller of Fig. 2.9.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LoopKind {
    /// Feed-forward tendon lengths only.
    Open,
    /// Feed-forward plus PI on the cable-length error from the measured arc.
    Closed,
}

/// Settings of the host-side controllers: rate and gains (the measurement's noise and the
/// estimator's dead zone belong to whoever measures).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ControlSettings {
    /// Control rate, Hz (default: `100`).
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
}

impl Default for ControlSettings {
    fn default() -> Self {
        Self {
            rate: 100.0,
            kp: 0.2,
            ki: 3.0,
            max_correction: 0.005,
            gate: 0.002,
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
    /// section 2.4.4's estimator ([`from_plates`] with `mocap`, whose dead zone is on the bend
    /// angle), then [`tick`](Self::tick) with it. Returns the
    /// acknowledgement and the estimate.
    ///
    /// # Errors
    /// [`TickError::Measurement`] for non-finite poses or invalid estimator settings (nothing
    /// sent), then as [`tick`](Self::tick).
    pub fn tick_from_plates<M: Module>(
        &mut self,
        module: &mut M,
        desired: &ArcParams,
        base: &Pose,
        tip: &Pose,
        mocap: &MocapSettings,
    ) -> Result<(crate::Ack, MocapEstimate), TickError<M::Error>> {
        let m = from_plates(base, tip, mocap).map_err(TickError::Measurement)?;
        let ack = self.tick(module, desired, Some(&m.arc))?;
        Ok((ack, m))
    }
}
