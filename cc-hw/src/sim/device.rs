//! The simulated module's firmware: the device side of the protocol (frames, sequence
//! numbers, the ledger of executed commands), the watchdog, fault detection and latching,
//! touch pads, and the faults a test or the bus can force on it. The physics it drives is
//! [`super::plant`].

use super::SimSettings;
use super::plant::Plant;
use crate::driver::CableCalibration;
use crate::error::{ErrorKind, ErrorType, HwError};
use crate::hardware::ModuleHardware;
use crate::module::{Ack, Module, ModuleStatus};
use crate::protocol::{
    self, FaultCode, Frame, MAGIC, PROTOCOL_VERSION, Register, Reply, decode_i32x3, encode_i32x3,
    flags,
};
use cc_kinematics::{ArcParams, ExpCoords, Real, Section, TendonMap};
use serde::Serialize;

/// Faults that can be forced on one module (tests) or injected at random ([`FaultSettings`](super::FaultSettings)).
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

/// One simulated module: the firmware (this module) and the physics behind it.
#[derive(Debug)]
pub struct SimModule {
    address: u8,
    settings: SimSettings,
    plant: Plant,
    calibration: CableCalibration,
    time: Real,
    since_command: Real,
    watchdog: Real,
    status_flags: u8,
    fault: FaultCode,
    /// Per motor: time driven hard without an encoder change, s.
    no_motion_time: [Real; 3],
    last_seq: u8,
    last_reply: Reply,
    executed: Vec<u8>,
    commands_executed: u16,
    touch: u8,
    dropped_until: Option<Real>,
    pending_clear: Vec<(Real, ModuleFault, usize)>,
    new_address: Option<u8>,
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
        let home = ArcParams::straight(model.length_max);
        let calibration = CableCalibration {
            length_at_zero: TendonMap::new(model).lengths(&home),
            metres_per_count: hw.metres_per_count(),
        };
        Ok(Self {
            address,
            settings: settings.clone(),
            plant: Plant::new(model, hw, settings, settings.seed ^ u64::from(address))?,
            calibration,
            time: 0.0,
            since_command: 0.0,
            watchdog: settings.watchdog,
            status_flags: 0,
            fault: FaultCode::None,
            no_motion_time: [0.0; 3],
            last_seq: 0,
            last_reply: Reply::Ok,
            executed: Vec::new(),
            commands_executed: 0,
            touch: 0,
            dropped_until: None,
            pending_clear: Vec::new(),
            new_address: None,
            direct_seq: 0,
        })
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
        self.plant.config()
    }

    /// The true tendon lengths, m.
    pub fn true_tendons(&self) -> [Real; 3] {
        self.plant.true_tendons()
    }

    /// The true geometry of the module.
    pub fn plant(&self) -> &Section {
        self.plant.section()
    }

    /// Encoder counts as the module reads them.
    pub fn encoder_counts(&self) -> [i32; 3] {
        std::array::from_fn(|i| self.plant.counts(i))
    }

    /// Present duty of each motor, in `[−1, 1]`.
    pub fn duties(&self) -> [Real; 3] {
        std::array::from_fn(|i| self.plant.duty(i))
    }

    /// Supply current of the module's motors, A.
    pub fn current(&self) -> Real {
        (0..3).map(|i| self.plant.current(i)).sum()
    }

    /// Motor speeds, rad/s at the output.
    pub fn speeds(&self) -> [Real; 3] {
        std::array::from_fn(|i| self.plant.speed(i))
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
        self.plant.limit_steps()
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
        let at_rest = self.fault != FaultCode::None || self.plant.motors_at_rest(20);
        holding && at_rest && self.plant.inside_limits(20)
    }

    /// One magnetometer reading, T, in the sensor's frame, with the sensor's noise, range and
    /// LSB (what the `Magnetometer` register reports, before its rounding to nT).
    pub fn field(&mut self) -> [Real; 3] {
        self.plant.field()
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
                self.plant.stick_encoder(i);
                self.pending_clear.push((until, fault, i));
            }
            ModuleFault::StalledMotor => {
                self.plant.set_blocked(i, true);
                self.pending_clear.push((until, fault, i));
            }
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
                ModuleFault::StuckEncoder => self.plant.release_encoder(i),
                ModuleFault::StalledMotor => self.plant.set_blocked(i, false),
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
            self.plant.hold();
        }
        let faulted = self.fault != FaultCode::None;
        let before: [i32; 3] = std::array::from_fn(|i| self.plant.counts(i));
        self.plant.step(!faulted);
        if !faulted {
            self.detect_faults(&before);
        }
    }

    /// Fault detection: a motor driven at `|u| ≥ 0.5` whose encoder did not change in this
    /// step for longer than the fault window latches a stall (current near stall) or a stuck
    /// encoder; the module then holds.
    fn detect_faults(&mut self, before: &[i32; 3]) {
        let dt = self.settings.dt;
        let window = self.settings.fault_window;
        let mp = &self.plant.hardware().motor;
        for (i, &was) in before.iter().enumerate() {
            let duty = self.plant.duty(i);
            if duty.abs() >= 0.5 && self.plant.counts(i) == was {
                self.no_motion_time[i] += dt;
            } else {
                self.no_motion_time[i] = 0.0;
            }
            if self.no_motion_time[i] > window {
                let loaded =
                    mp.no_load_current + 0.5 * (mp.stall_current - mp.no_load_current) * duty.abs();
                self.fault = if self.plant.current(i) > loaded {
                    FaultCode::Stall
                } else {
                    FaultCode::EncoderStuck
                };
                break;
            }
        }
        if self.fault != FaultCode::None {
            self.status_flags |= flags::HOLDING;
            self.plant.hold();
            self.no_motion_time = [0.0; 3];
        }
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
                let generation = self.plant.hardware().generation;
                p[..4].copy_from_slice(&[MAGIC, PROTOCOL_VERSION, 3, generation]);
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
                let b = self.plant.field();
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
                    let travel = self.plant.travel_counts();
                    if t.iter().any(|c| c.unsigned_abs() > travel.unsigned_abs()) {
                        Reply::OutOfTravel
                    } else {
                        self.plant.set_targets(t);
                        self.status_flags &=
                            !(flags::HOLDING | flags::STOPPED | flags::WATCHDOG_EXPIRED);
                        self.since_command = 0.0;
                        Reply::Ok
                    }
                }
            }
            Register::Stop => {
                self.plant.hold();
                self.status_flags |= flags::STOPPED | flags::HOLDING;
                self.since_command = 0.0;
                Reply::Ok
            }
            Register::ClearFaults => {
                self.fault = FaultCode::None;
                self.status_flags &= !(flags::SEQ_GAP | flags::BAD_FRAME_SEEN);
                self.plant.hold();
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
