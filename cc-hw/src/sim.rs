//! A simulated module and bus: the device side of the protocol, motor and gearbox dynamics,
//! the module's low-level PID, cable slack and stretch, encoder quantization, sensor noise
//! and fault injection.
//!
//! One concept per module, re-exported here: the physics of one module (motors, PID, cables,
//! body, magnet and sensor; private), its firmware ([`SimModule`]: protocol, watchdog,
//! latched faults) and the bus with fault injection ([`SimBus`], [`FaultSettings`]).
//!
//! [`SimBus`] implements [`embedded_hal::i2c::I2c`], so the same [`crate::ModuleDriver`] runs
//! against it, against `embedded-hal-mock` and against `/dev/i2c-N`. [`SimModule`] also
//! implements [`crate::Module`] directly (its own frames, no bus), like ratatui's
//! `TestBackend`.
//!
//! # Model of one module (fixed step `dt`, default 1 ms)
//! * **Motor** ([`crate::MotorParams`]): output torque `τ_s (u − ω/ω₀)` at duty `u`, inertia
//!   `J N²`, load `T r` from the cable tension `T` on the spool radius `r`; integrated
//!   semi-implicitly (the back-EMF term implicitly), stable for `dt ≪ J ω₀ / τ_s` = 29 ms.
//! * **Encoder**: `⌊θ · CPR · N / 2π⌋` counts (12 × 150 = 1800 per output turn, 12.2 µm of cable).
//! * **Low-level PID** on encoder counts at `1/dt`: `u = K_p e + K_i ∫e − K_d ω̂`, derivative
//!   on the measurement through a first-order filter, integration only while unsaturated
//!   (anti-windup), `|u| ≤ 1`.
//! * **Cable**: the spool pays out `l_zero − r θ`; slack is lost motion of [`SimSettings::slack`]
//!   on each reversal (a backlash band), stretch is `T / k_c`; `T = k_a (L_max − s) / 3`
//!   per cable, the body's axial spring shared by the three tendons.
//! * **Body**: the true arc follows from the true tendon lengths by the plant's tendon map
//!   (a [`Section`] that may differ from the host's model, [`SimSettings::plant_radius_scale`]);
//!   a motion that would push it past its mechanical stops is blocked (the motor stalls).
//!   The stops lie [`SimSettings::stop_margin`] of tendon travel beyond the section's
//!   limits, as a robot's hard stops lie beyond its software limits: a command at a limit
//!   is inside the travel, and PID overshoot there does not drive a motor into a stop.
//! * **Magnet and magnetometer**: cc-sensing's model of section 4.2.1, the same one its
//!   datasets use: the dissertation's cylinder magnet (7/16″ × 2/32″, 1.32 T, about
//!   0.16 A·m²) and a 3-axis sensor riding on the body ([`SensorPlacement`], 15 mm air gap at
//!   full length), the exact cylinder field ([`cc_sensing::CylinderMagnet::field`]) in the
//!   sensor's frame, read by an MLX90393-like sensor with its range, LSB and noise
//!   ([`SimSettings::magnetometer`]). The `Magnetometer` register reports that reading in nT.
//! * **Faults latched by the module**: a motor driven at `|u| ≥ 0.5` whose encoder does not
//!   change for [`SimSettings::fault_window`] latches [`FaultCode::Stall`](crate::protocol::FaultCode::Stall) (current near
//!   stall) or [`FaultCode::EncoderStuck`](crate::protocol::FaultCode::EncoderStuck); motion stops until `ClearFaults`.
//! * **Watchdog**: no accepted command for the timeout → hold the present position and set
//!   [`flags::WATCHDOG_EXPIRED`](crate::protocol::flags::WATCHDOG_EXPIRED).
//!
//! Numbers that no source gives (rotor inertia, cable stiffness, slack, plant mismatch) are
//! assumptions, documented on their fields.

mod bus;
mod device;
mod plant;

pub use bus::{FaultSettings, FaultTally, SimBus, SimBusError, TransferFault, sim_drivers};
pub use device::{ModuleFault, SimModule};

use crate::error::HwError;
use cc_kinematics::param::{self, non_negative, positive};
use cc_kinematics::{Real, Section};
use cc_sensing::{Magnetometer, SensorPlacement};
use serde::{Deserialize, Serialize};

/// Smallest [`SimSettings::dt`], s: 10 µs.
pub const MIN_DT: Real = 1e-5;

/// Settings of a simulated module. Gains are on the output shaft (duty per radian).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimSettings {
    /// Integration and PID step, s: [`MIN_DT`] to 0.01 (default: `1e-3`).
    pub dt: Real,
    /// Proportional gain, duty/rad (default: `2.0`).
    pub kp: Real,
    /// Integral gain, duty/(rad·s) (default: `10.0`).
    pub ki: Real,
    /// Derivative gain, duty·s/rad (default: `0.06`, critical damping of the linear loop).
    pub kd: Real,
    /// Time constant of the derivative filter, s (default: `0.005`).
    pub derivative_filter: Real,
    /// Cable slack (lost motion on reversal), m (default: `3e-4`, assumed).
    pub slack: Real,
    /// Cable stiffness, N/m (default: `5000`, assumed: nylon line about 6 cm long).
    pub cable_stiffness: Real,
    /// True tendon radius over the model's, 0.5 to 2 (default: `1.03`, a 3 % fabrication
    /// error).
    pub plant_radius_scale: Real,
    /// True tendon length at zero counts minus the calibrated one, m (default: `5e-4`).
    pub zero_offset: Real,
    /// Where magnet and magnetometer sit in the module (default: `None`, the pair of
    /// [`SensorPlacement::origami_gen2`] with its `full_length` set to the model section's
    /// longest length, so that the 15 mm air gap holds at home on every module; for the
    /// second-generation module that is `origami_gen2()` itself).
    pub sensor_placement: Option<SensorPlacement>,
    /// The magnetometer: range, LSB and noise per axis (default:
    /// [`Magnetometer::mlx90393`], 3 µT / 5 µT noise, 1.5 µT / 2.4 µT LSB, ±50 mT).
    pub magnetometer: Magnetometer,
    /// Watchdog timeout at power-up, s; 0 = off (default: `0.5`).
    pub watchdog: Real,
    /// Time a driven motor may show no encoder change before a fault latches, s: at least
    /// `2 dt` (default: `0.05`).
    pub fault_window: Real,
    /// Tendon travel between the section's limits and the body's mechanical stops, m
    /// (default: `5e-4`, assumed; about 40 encoder counts). The stops are at length
    /// `length_min − stop_margin` and bend `limit + stop_margin / r` (`r` the tendon radius).
    /// With 0 the stops are the limits: overshoot of a command at a limit then presses a
    /// motor into the stop until the stall detector latches.
    pub stop_margin: Real,
    /// Seed of the module's noise (default: `1`).
    pub seed: u64,
}

impl Default for SimSettings {
    fn default() -> Self {
        Self {
            dt: 1e-3,
            kp: 2.0,
            ki: 10.0,
            kd: 0.06,
            derivative_filter: 0.005,
            slack: 3e-4,
            cable_stiffness: 5000.0,
            plant_radius_scale: 1.03,
            zero_offset: 5e-4,
            sensor_placement: None,
            magnetometer: Magnetometer::mlx90393(),
            watchdog: 0.5,
            fault_window: 0.05,
            stop_margin: 5e-4,
            seed: 1,
        }
    }
}

impl SimSettings {
    /// A plant identical to the model: no slack, rigid cables, exact geometry and zero.
    pub fn ideal() -> Self {
        Self {
            slack: 0.0,
            cable_stiffness: Real::INFINITY,
            plant_radius_scale: 1.0,
            zero_offset: 0.0,
            magnetometer: Magnetometer::mlx90393().with_noise_scale(0.0),
            ..Self::default()
        }
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`HwError::InvalidParameter`] naming the first bad field.
    pub fn validate(&self) -> Result<(), HwError> {
        positive("dt", self.dt)?;
        if self.dt < MIN_DT {
            return Err(HwError::InvalidParameter {
                name: "dt",
                value: self.dt,
                reason: "must be at least 1e-5 s (the motor's 29 ms time constant is resolved \
                         by 2900 steps; finer steps only cost time)",
            });
        }
        param::at_most(
            "dt",
            self.dt,
            0.01,
            "must be at most 0.01 s (the motor's time constant is 29 ms)",
        )?;
        non_negative("kp", self.kp)?;
        non_negative("ki", self.ki)?;
        non_negative("kd", self.kd)?;
        non_negative("derivative_filter", self.derivative_filter)?;
        non_negative("slack", self.slack)?;
        if self.cable_stiffness.is_nan() || self.cable_stiffness <= 0.0 {
            return Err(HwError::InvalidParameter {
                name: "cable_stiffness",
                value: self.cable_stiffness,
                reason: "must be positive (infinity for a rigid cable)",
            });
        }
        if !(0.5..=2.0).contains(&self.plant_radius_scale) {
            return Err(HwError::InvalidParameter {
                name: "plant_radius_scale",
                value: self.plant_radius_scale,
                reason: "must be 0.5 to 2 (a fabrication error of at most a factor of two)",
            });
        }
        param::finite("zero_offset", self.zero_offset)?;
        if let Some(p) = &self.sensor_placement {
            p.validate()?;
        }
        self.magnetometer.validate()?;
        non_negative("watchdog", self.watchdog)?;
        positive("fault_window", self.fault_window)?;
        if self.fault_window < 2.0 * self.dt {
            return Err(HwError::InvalidParameter {
                name: "fault_window",
                value: self.fault_window,
                reason: "must be at least 2 dt (a slow motor may show no encoder change for a \
                         step; a window of one step latches a fault on the first command)",
            });
        }
        non_negative("stop_margin", self.stop_margin)?;
        Ok(())
    }
}

impl SimSettings {
    /// The magnet and sensor placement of a module whose model section is `model`
    /// ([`SimSettings::sensor_placement`], or its default).
    pub fn placement_for(&self, model: &Section) -> SensorPlacement {
        self.sensor_placement.unwrap_or_else(|| SensorPlacement {
            full_length: model.length_max,
            ..SensorPlacement::origami_gen2()
        })
    }
}
