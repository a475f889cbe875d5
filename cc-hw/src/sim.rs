//! A simulated module and bus: the device side of the protocol, motor and gearbox dynamics,
//! the module's low-level PID, cable slack and stretch, encoder quantization, sensor noise
//! and fault injection.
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
//! * **Magnetometer**: a dipole magnet of moment [`SimSettings::magnet_moment`] on the tip
//!   plate's axis, sensed at the base centre, plus Gaussian noise.
//! * **Faults latched by the module**: a motor driven at `|u| ≥ 0.5` whose encoder does not
//!   change for [`SimSettings::fault_window`] latches [`FaultCode::Stall`] (current near
//!   stall) or [`FaultCode::EncoderStuck`]; motion stops until `ClearFaults`.
//! * **Watchdog**: no accepted command for the timeout → hold the present position and set
//!   [`flags::WATCHDOG_EXPIRED`].
//!
//! Numbers that no source gives (rotor inertia, cable stiffness, slack, plant mismatch,
//! magnet) are assumptions, documented on their fields.

use crate::driver::CableCalibration;
use crate::error::{ErrorKind, ErrorType, HwError};
use crate::hardware::ModuleHardware;
use crate::module::{Ack, Module, ModuleStatus};
use crate::protocol::{
    self, FaultCode, Frame, MAGIC, PROTOCOL_VERSION, Register, Reply, decode_i32x3, encode_i32x3,
    flags,
};
use cc_kinematics::param::{self, fraction, non_negative, positive};
use cc_kinematics::{ArcParams, ExpCoords, Pose, Real, Section, TendonMap};
use embedded_hal::i2c::{I2c, NoAcknowledgeSource, Operation};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

/// Settings of a simulated module. Gains are on the output shaft (duty per radian).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimSettings {
    /// Integration and PID step, s (default: `1e-3`).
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
    /// True tendon radius over the model's (default: `1.03`, a 3 % fabrication error).
    pub plant_radius_scale: Real,
    /// True tendon length at zero counts minus the calibrated one, m (default: `5e-4`).
    pub zero_offset: Real,
    /// Magnet dipole moment, A·m² (default: `0.05`, assumed).
    pub magnet_moment: Real,
    /// Magnetometer noise, T, standard deviation per axis (default: `2e-7`).
    pub magnetometer_noise: Real,
    /// Watchdog timeout at power-up, s; 0 = off (default: `0.5`).
    pub watchdog: Real,
    /// Time a driven motor may show no encoder change before a fault latches, s (default: `0.05`).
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
            magnet_moment: 0.05,
            magnetometer_noise: 2e-7,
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
            magnetometer_noise: 0.0,
            ..Self::default()
        }
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`HwError::InvalidParameter`] naming the first bad field.
    pub fn validate(&self) -> Result<(), HwError> {
        positive("dt", self.dt)?;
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
        positive("plant_radius_scale", self.plant_radius_scale)?;
        param::finite("zero_offset", self.zero_offset)?;
        non_negative("magnet_moment", self.magnet_moment)?;
        non_negative("magnetometer_noise", self.magnetometer_noise)?;
        non_negative("watchdog", self.watchdog)?;
        positive("fault_window", self.fault_window)?;
        non_negative("stop_margin", self.stop_margin)?;
        Ok(())
    }
}

/// Faults that can be forced on one module (tests) or injected at random ([`FaultSettings`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ModuleFault {
    /// The module stops answering (NACKs its address), as if unplugged.
    DroppedOffBus,
    /// One encoder stops counting while its motor still turns.
    StuckEncoder,
    /// One motor is blocked (snagged cable).
    StalledMotor,
}

#[derive(Clone, Debug)]
struct Motor {
    theta: Real,
    omega: Real,
    target: i32,
    integral: Real,
    dfilt: Real,
    last_counts: i32,
    duty: Real,
    current: Real,
    /// Tendon-side end of the cable relative to the spool side (backlash state), m.
    slack_pos: Real,
    tension: Real,
    stuck_counts: Option<i32>,
    blocked: bool,
    no_motion_time: Real,
}

/// One simulated module: the device side of the protocol and the physics behind it.
#[derive(Debug)]
pub struct SimModule {
    address: u8,
    hw: ModuleHardware,
    settings: SimSettings,
    plant: Section,
    stops: Stops,
    plant_map: TendonMap,
    calibration: CableCalibration,
    true_zero: [Real; 3],
    motors: [Motor; 3],
    config: ExpCoords,
    time: Real,
    since_command: Real,
    watchdog: Real,
    status_flags: u8,
    fault: FaultCode,
    last_seq: u8,
    last_reply: Reply,
    executed: Vec<u8>,
    commands_executed: u16,
    touch: u8,
    dropped_until: Option<Real>,
    pending_clear: Vec<(Real, ModuleFault, usize)>,
    excess: Real,
    limit_steps: u64,
    new_address: Option<u8>,
    rng: StdRng,
    // Host-side numbering for the direct (bus-less) `Module` impl.
    direct_seq: u8,
}

impl SimModule {
    /// A module at `address` with hardware `hw` and model geometry `model` (the host's
    /// section), straight at its longest (homed: zero counts). The true geometry is `model`
    /// with the tendon radius scaled by `settings.plant_radius_scale`.
    ///
    /// # Errors
    /// [`HwError`] for invalid settings, hardware, or a reserved address.
    pub fn new(
        address: u8,
        model: &Section,
        hw: &ModuleHardware,
        settings: &SimSettings,
    ) -> Result<Self, HwError> {
        if !protocol::is_usable_address(address) {
            return Err(HwError::ReservedAddress { address });
        }
        settings.validate()?;
        hw.validate()?;
        let mut plant = model.clone();
        plant.tendon_radius *= settings.plant_radius_scale;
        let home = ArcParams::straight(model.length_max);
        let calibration = CableCalibration {
            length_at_zero: TendonMap::new(model).lengths(&home),
            metres_per_count: hw.metres_per_count(),
        };
        let stops = Stops {
            length: settings.stop_margin,
            bend: settings.stop_margin / plant.tendon_radius,
        };
        let plant_map = TendonMap::new(&plant);
        let plant_home = plant_map.lengths(&home);
        let true_zero = plant_home.map(|l| l + settings.zero_offset);
        let motor = Motor {
            theta: 0.0,
            omega: 0.0,
            target: 0,
            integral: 0.0,
            dfilt: 0.0,
            last_counts: 0,
            duty: 0.0,
            current: 0.0,
            slack_pos: 0.0,
            tension: 0.0,
            stuck_counts: None,
            blocked: false,
            no_motion_time: 0.0,
        };
        let mut m = Self {
            address,
            hw: hw.clone(),
            settings: settings.clone(),
            plant,
            stops,
            plant_map,
            calibration,
            true_zero,
            motors: [motor.clone(), motor.clone(), motor],
            config: home.to_exp(),
            time: 0.0,
            since_command: 0.0,
            watchdog: settings.watchdog,
            status_flags: 0,
            fault: FaultCode::None,
            last_seq: 0,
            last_reply: Reply::Ok,
            executed: Vec::new(),
            commands_executed: 0,
            touch: 0,
            dropped_until: None,
            pending_clear: Vec::new(),
            excess: 0.0,
            limit_steps: 0,
            new_address: None,
            rng: StdRng::seed_from_u64(settings.seed ^ u64::from(address)),
            direct_seq: 0,
        };
        m.update_plant(true);
        Ok(m)
    }

    /// The 7-bit address.
    pub fn address(&self) -> u8 {
        self.address
    }

    /// The host calibration that matches this module's encoders (model geometry, homed).
    pub fn calibration(&self) -> CableCalibration {
        self.calibration
    }

    /// Simulated time, s.
    pub fn time(&self) -> Real {
        self.time
    }

    /// The true arc of the module (ground truth, what motion capture would see).
    pub fn true_config(&self) -> ExpCoords {
        self.config
    }

    /// The true tendon lengths, m.
    pub fn true_tendons(&self) -> [Real; 3] {
        self.plant_map.lengths(&self.config)
    }

    /// The true geometry of the module.
    pub fn plant(&self) -> &Section {
        &self.plant
    }

    /// Encoder counts as the module reads them.
    pub fn encoder_counts(&self) -> [i32; 3] {
        std::array::from_fn(|i| self.counts(i))
    }

    /// Present duty of each motor, in `[−1, 1]`.
    pub fn duties(&self) -> [Real; 3] {
        std::array::from_fn(|i| self.motors[i].duty)
    }

    /// Supply current of the module's motors, A.
    pub fn current(&self) -> Real {
        self.motors.iter().map(|m| m.current).sum()
    }

    /// Motor speeds, rad/s at the output.
    pub fn speeds(&self) -> [Real; 3] {
        std::array::from_fn(|i| self.motors[i].omega)
    }

    /// Sequence numbers of the commands executed, in order (the device-side ledger).
    pub fn executed(&self) -> &[u8] {
        &self.executed
    }

    /// Status flags as the module would report them now.
    pub fn flags(&self) -> u8 {
        self.status_flags
            | if self.fault != FaultCode::None {
                flags::FAULT | flags::HOLDING
            } else {
                0
            }
    }

    /// Integration steps (of `dt`) in which a motor pushed the body against its compression
    /// or bend stop and stalled there: 0 when the host only ever commanded in-limit arcs
    /// and no fault drove a motor blind.
    pub fn limit_steps(&self) -> u64 {
        self.limit_steps
    }

    /// The latched fault.
    pub fn fault(&self) -> FaultCode {
        self.fault
    }

    /// True while the module is off the bus.
    pub fn is_dropped(&self) -> bool {
        self.dropped_until.is_some_and(|t| self.time < t)
    }

    /// True when the module is not driving toward a host target: holding (stopped,
    /// watchdog, fault); its motors de-energized (fault latched) or every motor slower than
    /// 1 rad/s and within 20 counts (0.24 mm of cable, below the slack) of its hold target;
    /// and the body inside its limits to the same 20 counts of tendon travel (it may rest a
    /// few counts into the [`SimSettings::stop_margin`] after a command at a limit).
    pub fn is_safe(&self) -> bool {
        let holding = self.flags() & flags::HOLDING != 0;
        let at_rest = self.fault != FaultCode::None
            || (0..3).all(|i| {
                let m = &self.motors[i];
                (self.raw_counts(i) - m.target).abs() <= 20 && m.omega.abs() < 1.0
            });
        let band = 20.0 * self.calibration.metres_per_count;
        let rest_band = Stops {
            length: band,
            bend: band / self.plant.tendon_radius,
        };
        let in_limits = self.config.is_finite()
            && compression_excess(&self.plant, rest_band, &self.config) == 0.0;
        holding && at_rest && in_limits
    }

    /// Presses (or releases) touch pad `pad` (0..8).
    pub fn set_touch(&mut self, pad: u8, pressed: bool) {
        if pad < 8 {
            if pressed {
                self.touch |= 1 << pad;
            } else {
                self.touch &= !(1 << pad);
            }
        }
    }

    /// Forces a fault for `duration` s (infinite for permanent), on motor `motor` where it
    /// applies.
    pub fn inject(&mut self, fault: ModuleFault, motor: usize, duration: Real) {
        let until = self.time + duration;
        let i = motor.min(2);
        match fault {
            ModuleFault::DroppedOffBus => self.dropped_until = Some(until),
            ModuleFault::StuckEncoder => {
                self.motors[i].stuck_counts = Some(self.counts(i));
                self.pending_clear.push((until, fault, i));
            }
            ModuleFault::StalledMotor => {
                self.motors[i].blocked = true;
                self.pending_clear.push((until, fault, i));
            }
        }
    }

    fn raw_counts(&self, i: usize) -> i32 {
        let c = (self.motors[i].theta * self.hw.motor.counts_per_output_rev()
            / std::f64::consts::TAU)
            .floor();
        // Bounded by the travel check on targets; saturate rather than wrap regardless.
        c.clamp(i32::MIN as Real, i32::MAX as Real) as i32
    }

    fn counts(&self, i: usize) -> i32 {
        self.motors[i]
            .stuck_counts
            .unwrap_or_else(|| self.raw_counts(i))
    }

    fn hold(&mut self) {
        for i in 0..3 {
            let c = self.counts(i);
            let m = &mut self.motors[i];
            m.target = c;
            m.integral = 0.0;
        }
    }

    /// Advances the physics by `duration` s in steps of `dt`.
    pub fn advance(&mut self, duration: Real) {
        let steps = (duration / self.settings.dt).round().max(0.0) as u64;
        for _ in 0..steps {
            self.step();
        }
    }

    fn step(&mut self) {
        let dt = self.settings.dt;
        self.time += dt;
        let now = self.time;
        let mut cleared = Vec::new();
        self.pending_clear.retain(|&(t, f, i)| {
            if now >= t {
                cleared.push((f, i));
                false
            } else {
                true
            }
        });
        for (f, i) in cleared {
            match f {
                ModuleFault::StuckEncoder => {
                    // The encoder resumes, counting from where the shaft now is.
                    self.motors[i].stuck_counts = None;
                }
                ModuleFault::StalledMotor => self.motors[i].blocked = false,
                ModuleFault::DroppedOffBus => {}
            }
        }
        if self.dropped_until.is_some_and(|t| now >= t) {
            self.dropped_until = None;
        }
        self.since_command += dt;
        if self.watchdog > 0.0
            && self.since_command > self.watchdog
            && self.status_flags & flags::WATCHDOG_EXPIRED == 0
        {
            self.status_flags |= flags::WATCHDOG_EXPIRED | flags::HOLDING;
            self.hold();
        }
        let mp = self.hw.motor.clone();
        let r = self.hw.spool_radius();
        let j = mp.output_inertia();
        let cpr = mp.counts_per_output_rev();
        let rad_per_count = std::f64::consts::TAU / cpr;
        let faulted = self.fault != FaultCode::None;
        let old_theta: [Real; 3] = std::array::from_fn(|i| self.motors[i].theta);
        for i in 0..3 {
            let counts = self.counts(i);
            let s = &self.settings;
            let m = &mut self.motors[i];
            let e = Real::from(m.target - counts) * rad_per_count;
            // Filtered speed estimate from the encoder (derivative on measurement).
            let raw_speed = Real::from(counts - m.last_counts) * rad_per_count / dt;
            let a = dt / (s.derivative_filter + dt);
            m.dfilt += a * (raw_speed - m.dfilt);
            m.last_counts = counts;
            let u_free = s.kp * e + s.ki * m.integral - s.kd * m.dfilt;
            let u = if faulted {
                0.0
            } else {
                u_free.clamp(-1.0, 1.0)
            };
            if !faulted && (u_free.abs() < 1.0 || e * m.integral < 0.0) {
                m.integral += e * dt;
            }
            m.duty = u;
            let load = m.tension * r;
            let tau_drive = mp.stall_torque() * u;
            if m.blocked {
                m.omega = 0.0;
                m.current = mp.current(tau_drive);
            } else {
                let inv_tm = mp.stall_torque() / (mp.no_load_speed() * j);
                m.omega = (m.omega + dt * (tau_drive - load) / j) / (1.0 + dt * inv_tm);
                m.theta += dt * m.omega;
                m.current = mp.current(mp.torque(u, m.omega));
            }
        }
        if !self.update_plant(false) {
            self.limit_steps += 1;
            // The body is at a limit: the motors reeling in stall there.
            for (m, old) in self.motors.iter_mut().zip(old_theta) {
                if m.theta > old {
                    m.theta = old;
                    m.omega = 0.0;
                    m.current = mp.current(mp.stall_torque() * m.duty);
                }
            }
            self.update_plant(true);
        }
        // Fault detection: driven hard, encoder not moving.
        if !faulted {
            let window = self.settings.fault_window;
            for i in 0..3 {
                let counts = self.counts(i);
                let m = &mut self.motors[i];
                if m.duty.abs() >= 0.5 && counts == m.last_counts {
                    m.no_motion_time += dt;
                } else {
                    m.no_motion_time = 0.0;
                }
                if m.no_motion_time > window {
                    let loaded = mp.no_load_current
                        + 0.5 * (mp.stall_current - mp.no_load_current) * m.duty.abs();
                    self.fault = if m.current > loaded {
                        FaultCode::Stall
                    } else {
                        FaultCode::EncoderStuck
                    };
                    break;
                }
            }
            if self.fault != FaultCode::None {
                self.status_flags |= flags::HOLDING;
                self.hold();
                for m in &mut self.motors {
                    m.no_motion_time = 0.0;
                }
            }
        }
    }

    /// Recomputes cable, tension and body from the spool angles. Returns false (and changes
    /// nothing) when the motion would compress or bend the body further past its limits,
    /// unless `force`. Extension past the longest length slackens the cables instead.
    fn update_plant(&mut self, force: bool) -> bool {
        let r = self.hw.spool_radius();
        let kc = self.settings.cable_stiffness;
        let half = 0.5 * self.settings.slack;
        let mut lengths = [0.0; 3];
        let mut slack = [0.0; 3];
        for (i, l) in lengths.iter_mut().enumerate() {
            let m = &self.motors[i];
            let spool = self.true_zero[i] - r * m.theta;
            // Backlash band: the tendon end stays put until the spool side moves `half` past it.
            let rel = spool - m.slack_pos;
            slack[i] = if rel > half {
                spool - half
            } else if rel < -half {
                spool + half
            } else {
                m.slack_pos
            };
            let stretch = if kc.is_finite() { m.tension / kc } else { 0.0 };
            *l = slack[i] + stretch;
        }
        let q = self.plant_map.arc(lengths).unwrap_or(self.config);
        let excess = compression_excess(&self.plant, self.stops, &q);
        if !force && excess > self.excess + 1e-12 {
            return false;
        }
        self.excess = excess;
        for (m, sp) in self.motors.iter_mut().zip(slack) {
            m.slack_pos = sp;
        }
        self.config = clamp_to(&self.plant, self.stops, q);
        let s = self.config.length;
        let total = (self.hw.axial_stiffness * (self.plant.length_max - s)).max(0.0);
        for m in &mut self.motors {
            m.tension = total / 3.0;
        }
        true
    }

    /// The magnetic field at the base centre, T, module base frame (with noise).
    pub fn field(&mut self) -> [Real; 3] {
        let tip: Pose = self.config.transform();
        let p = tip.translation.vector;
        let moment = tip.rotation * cc_kinematics::Vec3::z() * self.settings.magnet_moment;
        let rvec = -p;
        let d = rvec.norm().max(1e-6);
        let rhat = rvec / d;
        let b = (rhat * (3.0 * moment.dot(&rhat)) - moment) * (1e-7 / (d * d * d));
        let sigma = self.settings.magnetometer_noise;
        std::array::from_fn(|k| b[k] + sigma * self.rng.sample::<Real, _>(StandardNormal))
    }

    fn travel_counts(&self) -> i32 {
        let c = self.plant.length_max / self.calibration.metres_per_count;
        c.min(1.0e9) as i32
    }

    /// Handles one request addressed to this module (`broadcast`: via the general call) and
    /// returns the response frame. Bytes with a bad checksum are answered, not executed.
    pub fn handle(&mut self, bytes: &[u8], broadcast: bool) -> Frame {
        let addr_byte = if broadcast { 0 } else { self.address << 1 };
        let seq_echo = bytes.get(1).copied().unwrap_or(0);
        let respond =
            |m: &mut Self, seq: u8, reply: Reply, register: Option<Register>, payload: &[u8]| {
                let len = register.map_or(0, |r| r.response_len());
                let mut buf = [0u8; protocol::MAX_PAYLOAD];
                let n = payload.len().min(len);
                buf[..n].copy_from_slice(&payload[..n]);
                let payload = &buf[..len];
                // Payload is at most MAX_PAYLOAD by construction.
                protocol::encode_response(m.address, seq, reply, m.flags(), payload)
                    .unwrap_or_else(|_| unreachable!("payload bounded by MAX_PAYLOAD"))
            };
        let req = match protocol::decode_request(addr_byte, bytes) {
            Ok(r) => r,
            Err(_) => {
                self.status_flags |= flags::BAD_FRAME_SEEN;
                let reg = bytes.first().and_then(|c| Register::from_code(*c));
                return respond(self, seq_echo, Reply::BadChecksum, reg, &[]);
            }
        };
        let Some(register) = Register::from_code(req.register) else {
            return respond(self, req.seq, Reply::UnknownRegister, None, &[]);
        };
        if req.payload.len() != register.request_len() {
            return respond(self, req.seq, Reply::BadLength, Some(register), &[]);
        }
        if broadcast {
            if register == Register::Stop {
                self.execute(register, req.payload);
            }
            return respond(self, 0, Reply::Ok, Some(register), &[]);
        }
        if register.is_command() {
            if req.seq != 0 && req.seq == self.last_seq {
                let reply = if self.last_reply == Reply::Ok {
                    Reply::Duplicate
                } else {
                    self.last_reply
                };
                return respond(self, req.seq, reply, Some(register), &[]);
            }
            if req.seq != protocol::next_seq(self.last_seq) {
                self.status_flags |= flags::SEQ_GAP;
            }
            let reply = self.execute(register, req.payload);
            if reply == Reply::Ok {
                self.executed.push(req.seq);
            }
            self.last_seq = req.seq;
            self.last_reply = reply;
            let frame = respond(self, req.seq, reply, Some(register), &[]);
            // A new address takes effect after the answer, which still comes from the old one.
            if let Some(a) = self.new_address.take() {
                self.address = a;
            }
            return frame;
        }
        let payload: [u8; 12] = match register {
            Register::Identify => {
                let mut p = [0u8; 12];
                p[..4].copy_from_slice(&[MAGIC, PROTOCOL_VERSION, 3, self.hw.generation]);
                p
            }
            Register::Status => {
                let mut p = [0u8; 12];
                p[0] = self.fault as u8;
                p[1] = self.last_seq;
                p[2] = self.touch;
                p[4..6].copy_from_slice(&self.commands_executed.to_le_bytes());
                p
            }
            Register::Encoders => encode_i32x3(self.encoder_counts()),
            Register::Magnetometer => {
                let b = self.field();
                encode_i32x3(b.map(|x| (x * 1e9).round().clamp(-2.0e9, 2.0e9) as i32))
            }
            _ => [0u8; 12],
        };
        respond(self, req.seq, Reply::Ok, Some(register), &payload)
    }

    fn execute(&mut self, register: Register, payload: &[u8]) -> Reply {
        let reply = match register {
            Register::Targets => {
                if self.fault != FaultCode::None {
                    Reply::Faulted
                } else {
                    let t = decode_i32x3(payload);
                    let travel = self.travel_counts();
                    if t.iter().any(|c| c.unsigned_abs() > travel.unsigned_abs()) {
                        Reply::OutOfTravel
                    } else {
                        for (m, c) in self.motors.iter_mut().zip(t) {
                            m.target = c;
                        }
                        self.status_flags &=
                            !(flags::HOLDING | flags::STOPPED | flags::WATCHDOG_EXPIRED);
                        self.since_command = 0.0;
                        Reply::Ok
                    }
                }
            }
            Register::Stop => {
                self.hold();
                self.status_flags |= flags::STOPPED | flags::HOLDING;
                self.since_command = 0.0;
                Reply::Ok
            }
            Register::ClearFaults => {
                self.fault = FaultCode::None;
                self.status_flags &= !(flags::SEQ_GAP | flags::BAD_FRAME_SEEN);
                self.hold();
                self.since_command = 0.0;
                Reply::Ok
            }
            Register::Watchdog => {
                let ms = u16::from_le_bytes([payload[0], payload[1]]);
                self.watchdog = Real::from(ms) * 1e-3;
                self.since_command = 0.0;
                Reply::Ok
            }
            Register::SetAddress => {
                if protocol::is_usable_address(payload[0]) {
                    self.new_address = Some(payload[0]);
                    Reply::Ok
                } else {
                    Reply::OutOfTravel
                }
            }
            _ => Reply::UnknownRegister,
        };
        if reply == Reply::Ok {
            self.commands_executed = self.commands_executed.wrapping_add(1);
        }
        reply
    }
}

/// How far an arc is compressed or bent past the limits (m of length, plus rad of bend
/// times the length): 0 inside them.
/// Where the body's mechanical stops lie beyond the section's limits
/// ([`SimSettings::stop_margin`]).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Stops {
    /// Below `length_min`, m.
    length: Real,
    /// Beyond the bend limit, rad.
    bend: Real,
}

impl Stops {
    fn length_min(self, sec: &Section) -> Real {
        sec.length_min - self.length
    }

    fn bend_limit_at(self, sec: &Section, s: Real) -> Real {
        sec.bend_limit_at(s.max(sec.length_min)) + self.bend
    }
}

/// How far `q` is past the stops: length short of the shortest plus bend beyond the
/// largest (times `s`, so both are lengths); 0 inside.
fn compression_excess(sec: &Section, stops: Stops, q: &ExpCoords) -> Real {
    let s = q.length;
    let short = (stops.length_min(sec) - s).max(0.0);
    let bend = (q.bend_angle() - stops.bend_limit_at(sec, s)).max(0.0);
    short + bend * s.max(0.0)
}

/// The nearest arc inside the stops: length clamped, bend scaled down to the stop at that
/// length.
fn clamp_to(sec: &Section, stops: Stops, q: ExpCoords) -> ExpCoords {
    let s = q.length.clamp(stops.length_min(sec), sec.length_max);
    let theta = q.bend_angle();
    let limit = stops.bend_limit_at(sec, s);
    let k = if theta > limit { limit / theta } else { 1.0 };
    ExpCoords::new(s, q.u * k, q.v * k)
}

impl ErrorType for SimModule {
    type Error = ErrorKind;
}

impl SimModule {
    fn direct(&mut self, register: Register, payload: &[u8]) -> Result<(u8, [u8; 12]), ErrorKind> {
        let seq = if register.is_command() {
            self.direct_seq = protocol::next_seq(self.direct_seq);
            self.direct_seq
        } else {
            0
        };
        let req = protocol::encode_request(self.address, register as u8, seq, payload)
            .map_err(|_| ErrorKind::Protocol)?;
        let frame = self.handle(req.as_bytes(), false);
        let resp =
            protocol::decode_response(self.address, frame.as_bytes(), register.response_len())
                .map_err(|_| ErrorKind::Protocol)?;
        match Reply::from_code(resp.reply) {
            Some(Reply::Ok | Reply::Duplicate) => {
                let mut p = [0u8; 12];
                p[..resp.payload.len()].copy_from_slice(resp.payload);
                Ok((resp.seq, p))
            }
            Some(Reply::Faulted) => Err(ErrorKind::Fault),
            Some(Reply::OutOfTravel | Reply::UnknownRegister | Reply::BadLength) => {
                Err(ErrorKind::Refused)
            }
            _ => Err(ErrorKind::Protocol),
        }
    }

    fn direct_command(&mut self, register: Register, payload: &[u8]) -> Result<Ack, ErrorKind> {
        let (seq, _) = self.direct(register, payload)?;
        Ok(Ack {
            seq,
            attempts: 1,
            duplicate: false,
        })
    }
}

/// The simulated module without a bus: the same frames, handled in place.
impl Module for SimModule {
    fn set_motor_targets(&mut self, counts: [i32; 3]) -> Result<Ack, Self::Error> {
        self.direct_command(Register::Targets, &encode_i32x3(counts))
    }
    fn set_cable_lengths(&mut self, lengths: [Real; 3]) -> Result<Ack, Self::Error> {
        let c = self
            .calibration
            .counts::<()>(lengths)
            .map_err(|_| ErrorKind::OutOfRange)?;
        self.set_motor_targets(c)
    }
    fn encoders(&mut self) -> Result<[i32; 3], Self::Error> {
        Ok(decode_i32x3(&self.direct(Register::Encoders, &[])?.1))
    }
    fn cable_lengths(&mut self) -> Result<[Real; 3], Self::Error> {
        let c = self.encoders()?;
        Ok(self.calibration.lengths(c))
    }
    fn magnetometer(&mut self) -> Result<[Real; 3], Self::Error> {
        let nt = decode_i32x3(&self.direct(Register::Magnetometer, &[])?.1);
        Ok(nt.map(|x| Real::from(x) * 1e-9))
    }
    fn status(&mut self) -> Result<ModuleStatus, Self::Error> {
        let p = self.direct(Register::Status, &[])?.1;
        Ok(ModuleStatus {
            flags: self.flags(),
            fault: FaultCode::from_code(p[0]).unwrap_or(FaultCode::None),
            last_seq: p[1],
            touch: p[2],
            commands_executed: u16::from_le_bytes([p[4], p[5]]),
        })
    }
    fn stop(&mut self) -> Result<Ack, Self::Error> {
        self.direct_command(Register::Stop, &[])
    }
    fn clear_faults(&mut self) -> Result<Ack, Self::Error> {
        self.direct_command(Register::ClearFaults, &[])
    }
    fn set_watchdog(&mut self, timeout_s: Real) -> Result<Ack, Self::Error> {
        let ms = (timeout_s * 1e3).round();
        if !(ms.is_finite() && (0.0..=65535.0).contains(&ms)) {
            return Err(ErrorKind::OutOfRange);
        }
        self.direct_command(Register::Watchdog, &(ms as u16).to_le_bytes())
    }
}

/// Random faults of the simulated bus. Rates are probabilities per I2C transfer (transient)
/// or per second per module (persistent).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FaultSettings {
    /// Probability that a transfer suffers a transient fault (default: `0`). The fault is
    /// drawn uniformly from: address NACK (not delivered), corrupted request (delivered with a
    /// flipped bit), timeout after delivery (executed, response lost), corrupted response
    /// (executed, a bit flipped on the way back).
    pub transfer_rate: Real,
    /// Module drop-offs per second per module (default: `0`).
    pub drop_rate: Real,
    /// How long a dropped module stays off the bus, s (default: `0.3`).
    pub drop_duration: Real,
    /// Stuck-encoder and stalled-motor events per second per module (default: `0`).
    pub motor_fault_rate: Real,
    /// How long a stuck encoder or a snag lasts, s (default: `0.2`).
    pub motor_fault_duration: Real,
    /// Seed (default: `0`).
    pub seed: u64,
}

impl Default for FaultSettings {
    fn default() -> Self {
        Self {
            transfer_rate: 0.0,
            drop_rate: 0.0,
            drop_duration: 0.3,
            motor_fault_rate: 0.0,
            motor_fault_duration: 0.2,
            seed: 0,
        }
    }
}

impl FaultSettings {
    /// Faults at one overall `rate`: transient faults on that fraction of transfers,
    /// drop-offs and motor faults each at `rate` per second per module.
    pub fn at_rate(rate: Real, seed: u64) -> Self {
        Self {
            transfer_rate: rate,
            drop_rate: rate,
            motor_fault_rate: rate,
            seed,
            ..Self::default()
        }
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`HwError::InvalidParameter`] naming the first bad field.
    pub fn validate(&self) -> Result<(), HwError> {
        fraction("transfer_rate", self.transfer_rate)?;
        non_negative("drop_rate", self.drop_rate)?;
        non_negative("drop_duration", self.drop_duration)?;
        non_negative("motor_fault_rate", self.motor_fault_rate)?;
        non_negative("motor_fault_duration", self.motor_fault_duration)?;
        Ok(())
    }
}

/// Counts of the faults a [`SimBus`] injected.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct FaultTally {
    /// Transfers NACKed at the address byte.
    pub nack: u64,
    /// Requests delivered with a flipped bit.
    pub corrupted_request: u64,
    /// Transfers that timed out after delivery.
    pub timeout: u64,
    /// Responses returned with a flipped bit.
    pub corrupted_response: u64,
    /// Modules that dropped off the bus.
    pub dropped: u64,
    /// Encoders that stuck.
    pub stuck_encoder: u64,
    /// Motors that stalled.
    pub stalled_motor: u64,
    /// Broadcasts a module missed.
    pub missed_broadcast: u64,
}

/// Error of a simulated transfer.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SimBusError {
    /// No device acknowledged the address.
    Nack,
    /// The target held the clock too long (reported as `ErrorKind::Other`).
    Timeout,
}

impl embedded_hal::i2c::Error for SimBusError {
    fn kind(&self) -> embedded_hal::i2c::ErrorKind {
        match self {
            Self::Nack => embedded_hal::i2c::ErrorKind::NoAcknowledge(NoAcknowledgeSource::Address),
            Self::Timeout => embedded_hal::i2c::ErrorKind::Other,
        }
    }
}

/// A transient fault of one transfer (see [`FaultSettings::transfer_rate`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TransferFault {
    /// The address byte is not acknowledged; nothing is delivered.
    Nack,
    /// The request arrives with one bit flipped.
    CorruptRequest,
    /// The request is delivered and executed, then the transfer times out.
    Timeout,
    /// The response comes back with one bit flipped.
    CorruptResponse,
}

type Transient = Option<TransferFault>;

/// A simulated I2C bus with modules on it and optional fault injection.
#[derive(Debug)]
pub struct SimBus {
    modules: Vec<SimModule>,
    faults: FaultSettings,
    rng: StdRng,
    tally: FaultTally,
    transfers: u64,
    pending: Option<Frame>,
    forced: std::collections::VecDeque<TransferFault>,
}

/// One driver per module of a shared simulated bus, in chain order, each with the module's
/// own address and cable calibration.
pub fn sim_drivers(
    bus: &std::cell::RefCell<SimBus>,
) -> Vec<crate::driver::ModuleDriver<embedded_hal_bus::i2c::RefCellDevice<'_, SimBus>>> {
    let cal: Vec<_> = bus
        .borrow()
        .modules()
        .iter()
        .map(|m| (m.address(), m.calibration()))
        .collect();
    cal.into_iter()
        .map(|(a, c)| {
            crate::driver::ModuleDriver::new(embedded_hal_bus::i2c::RefCellDevice::new(bus), a, c)
        })
        .collect()
}

impl SimBus {
    /// A bus with `modules` and no faults.
    ///
    /// # Errors
    /// [`HwError::DuplicateAddress`] when two modules share an address.
    pub fn new(modules: Vec<SimModule>) -> Result<Self, HwError> {
        for (i, a) in modules.iter().enumerate() {
            if modules[..i].iter().any(|b| b.address == a.address) {
                return Err(HwError::DuplicateAddress { address: a.address });
            }
        }
        Ok(Self {
            modules,
            faults: FaultSettings::default(),
            rng: StdRng::seed_from_u64(0),
            tally: FaultTally::default(),
            transfers: 0,
            pending: None,
            forced: std::collections::VecDeque::new(),
        })
    }

    /// `count` modules of the same hardware at addresses `0x10, 0x11, …`, with sections
    /// `sections` (one per module) and noise seeds `settings.seed + i`.
    ///
    /// # Errors
    /// As [`SimModule::new`].
    pub fn chain(
        sections: &[Section],
        hw: &ModuleHardware,
        settings: &SimSettings,
    ) -> Result<Self, HwError> {
        let modules = sections
            .iter()
            .enumerate()
            .map(|(i, sec)| {
                let s = SimSettings {
                    seed: settings.seed.wrapping_add(i as u64),
                    ..settings.clone()
                };
                // At most 112 usable addresses from 0x10: checked by SimModule::new.
                SimModule::new(0x10u8.wrapping_add(i as u8), sec, hw, &s)
            })
            .collect::<Result<Vec<_>, _>>()?;
        Self::new(modules)
    }

    /// Turns on fault injection.
    ///
    /// # Errors
    /// [`HwError::InvalidParameter`] for invalid settings.
    pub fn with_faults(mut self, faults: FaultSettings) -> Result<Self, HwError> {
        faults.validate()?;
        self.rng = StdRng::seed_from_u64(faults.seed);
        self.faults = faults;
        Ok(self)
    }

    /// The modules on the bus.
    pub fn modules(&self) -> &[SimModule] {
        &self.modules
    }

    /// Mutable access to the modules (to force faults in tests).
    pub fn modules_mut(&mut self) -> &mut [SimModule] {
        &mut self.modules
    }

    /// Faults injected so far.
    pub fn tally(&self) -> FaultTally {
        self.tally
    }

    /// Transfers seen so far.
    pub fn transfers(&self) -> u64 {
        self.transfers
    }

    /// Simulated time, s (of the first module; all advance together).
    pub fn time(&self) -> Real {
        self.modules.first().map_or(0.0, SimModule::time)
    }

    /// Advances every module by `duration` s, injecting persistent faults at their rates.
    pub fn advance(&mut self, duration: Real) {
        let f = self.faults.clone();
        for m in &mut self.modules {
            if f.drop_rate > 0.0
                && !m.is_dropped()
                && self.rng.random::<Real>() < f.drop_rate * duration
            {
                m.inject(ModuleFault::DroppedOffBus, 0, f.drop_duration);
                self.tally.dropped += 1;
            }
            if f.motor_fault_rate > 0.0 && self.rng.random::<Real>() < f.motor_fault_rate * duration
            {
                let motor = self.rng.random_range(0..3);
                if self.rng.random::<bool>() {
                    m.inject(ModuleFault::StuckEncoder, motor, f.motor_fault_duration);
                    self.tally.stuck_encoder += 1;
                } else {
                    m.inject(ModuleFault::StalledMotor, motor, f.motor_fault_duration);
                    self.tally.stalled_motor += 1;
                }
            }
            m.advance(duration);
        }
    }

    /// Makes the next addressed transfers suffer these faults, in order (tests).
    pub fn inject_next(&mut self, faults: &[TransferFault]) {
        self.forced.extend(faults.iter().copied());
    }

    fn draw(&mut self) -> Transient {
        if let Some(f) = self.forced.pop_front() {
            return Some(f);
        }
        if self.faults.transfer_rate <= 0.0
            || self.rng.random::<Real>() >= self.faults.transfer_rate
        {
            return None;
        }
        Some(match self.rng.random_range(0..4) {
            0 => TransferFault::Nack,
            1 => TransferFault::CorruptRequest,
            2 => TransferFault::Timeout,
            _ => TransferFault::CorruptResponse,
        })
    }

    fn flip_bit(&mut self, bytes: &mut [u8]) {
        if bytes.is_empty() {
            return;
        }
        let i = self.rng.random_range(0..bytes.len());
        let b = self.rng.random_range(0..8);
        bytes[i] ^= 1 << b;
    }

    fn broadcast(&mut self, bytes: &[u8]) -> Result<(), SimBusError> {
        let mut heard = false;
        for k in 0..self.modules.len() {
            if self.modules[k].is_dropped() {
                continue;
            }
            if self.faults.transfer_rate > 0.0
                && self.rng.random::<Real>() < self.faults.transfer_rate
            {
                self.tally.missed_broadcast += 1;
                continue;
            }
            let _ = self.modules[k].handle(bytes, true);
            heard = true;
        }
        if heard {
            Ok(())
        } else {
            Err(SimBusError::Nack)
        }
    }
}

impl embedded_hal::i2c::ErrorType for SimBus {
    type Error = SimBusError;
}

impl I2c for SimBus {
    fn transaction(
        &mut self,
        address: u8,
        operations: &mut [Operation<'_>],
    ) -> Result<(), Self::Error> {
        self.transfers += 1;
        if address == protocol::GENERAL_CALL {
            for op in operations.iter() {
                if let Operation::Write(bytes) = op {
                    self.broadcast(bytes)?;
                }
            }
            return Ok(());
        }
        let Some(k) = self
            .modules
            .iter()
            .position(|m| m.address == address && !m.is_dropped())
        else {
            return Err(SimBusError::Nack);
        };
        let fault = self.draw();
        if fault == Some(TransferFault::Nack) {
            self.tally.nack += 1;
            return Err(SimBusError::Nack);
        }
        for op in operations.iter_mut() {
            match op {
                Operation::Write(bytes) => {
                    let mut buf = [0u8; protocol::MAX_FRAME];
                    let n = bytes.len().min(buf.len());
                    buf[..n].copy_from_slice(&bytes[..n]);
                    if fault == Some(TransferFault::CorruptRequest) {
                        self.tally.corrupted_request += 1;
                        self.flip_bit(&mut buf[..n]);
                    }
                    self.pending = Some(self.modules[k].handle(&buf[..n], false));
                    if fault == Some(TransferFault::Timeout) {
                        self.tally.timeout += 1;
                        self.pending = None;
                        return Err(SimBusError::Timeout);
                    }
                }
                Operation::Read(out) => {
                    // A read with nothing pending reads the idle bus (all ones).
                    out.fill(0xFF);
                    if let Some(mut frame) = self.pending.take() {
                        if fault == Some(TransferFault::CorruptResponse) {
                            self.tally.corrupted_response += 1;
                            self.flip_bit(frame.as_mut_bytes());
                        }
                        let src = frame.as_bytes();
                        let n = src.len().min(out.len());
                        out[..n].copy_from_slice(&src[..n]);
                    }
                }
            }
        }
        Ok(())
    }
}
