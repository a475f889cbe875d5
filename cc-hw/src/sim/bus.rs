//! The simulated I2C bus: modules on one [`embedded_hal::i2c::I2c`] bus, transient transfer
//! faults (NACK, corrupted request or response, timeout after delivery), module drop-offs and
//! motor faults injected at random or on demand, and the general-call broadcast.

use super::SimSettings;
use super::device::{ModuleFault, SimModule};
use crate::error::HwError;
use crate::hardware::ModuleHardware;
use crate::protocol::{self, Frame};
use cc_kinematics::param::{fraction, non_negative};
use cc_kinematics::{Real, Section};
use embedded_hal::i2c::{I2c, NoAcknowledgeSource, Operation};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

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
            if modules[..i].iter().any(|b| b.address() == a.address()) {
                return Err(HwError::DuplicateAddress {
                    address: a.address(),
                });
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
            .position(|m| m.address() == address && !m.is_dropped())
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
