//! The capability traits: one module ([`Module`]) and a bus of modules ([`ModuleBus`]).
//!
//! Blocking, in the embedded-hal 1.0 shape: an associated error type with a
//! [`kind`](crate::Error::kind), blanket impls for `&mut T`. Implemented by the I2C driver
//! ([`crate::ModuleDriver`], [`crate::BusMaster`]) and, without a bus, by the simulated
//! module itself ([`crate::SimModule`]); consumed by the controllers and the arm supervisor.

use crate::error::ErrorType;
use crate::protocol::{FaultCode, flags};
use cc_kinematics::Real;
use serde::Serialize;

/// A command acknowledged by a module.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Ack {
    /// The command's sequence number (echoed by the module).
    pub seq: u8,
    /// Transfers it took (1 = first try).
    pub attempts: u32,
    /// The module had already executed this number (a retry after a lost acknowledgement):
    /// it was executed exactly once.
    pub duplicate: bool,
}

/// What a module reports about itself ([`crate::protocol::Register::Status`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct ModuleStatus {
    /// Raw status flags ([`flags`]).
    pub flags: u8,
    /// The latched fault, if any.
    pub fault: FaultCode,
    /// Sequence number of the last executed command.
    pub last_seq: u8,
    /// Touch-sensor bits (bit `i` = pad `i` pressed).
    pub touch: u8,
    /// Commands executed since power-up (wrapping).
    pub commands_executed: u16,
}

impl ModuleStatus {
    /// Holding position (stopped, watchdog expired or faulted): motors do not follow targets.
    pub fn holding(&self) -> bool {
        self.flags & flags::HOLDING != 0
    }
    /// The watchdog expired since the last command.
    pub fn watchdog_expired(&self) -> bool {
        self.flags & flags::WATCHDOG_EXPIRED != 0
    }
    /// A stop is in force.
    pub fn stopped(&self) -> bool {
        self.flags & flags::STOPPED != 0
    }
    /// A fault is latched.
    pub fn faulted(&self) -> bool {
        self.flags & flags::FAULT != 0
    }
}

/// A module found on a bus.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct ModuleInfo {
    /// 7-bit address.
    pub address: u8,
    /// Protocol version it speaks.
    pub protocol_version: u8,
    /// Tendons (motors) it drives.
    pub tendons: u8,
    /// Hardware generation (1 or 2).
    pub generation: u8,
}

/// One origami module: three tendons with motor, encoder and spool; a magnetometer; touch pads.
///
/// Cable lengths are tendon lengths in metres (eq. 2.4's `l_i`); encoder counts are the
/// module's own units (12 counts per motor revolution × 150:1 gearbox on the first
/// generation). Every command is numbered and acknowledged ([`Ack`]) or fails with an error.
///
/// A module knows its travel, not the robot's tendon limits: callers that hold a
/// [`cc_kinematics::Robot`] go through [`crate::Arm`] or [`crate::control::CableController`],
/// which refuse out-of-limit commands before anything is sent.
pub trait Module: ErrorType {
    /// Sets the three motor position targets, encoder counts (positive reels cable in).
    fn set_motor_targets(&mut self, counts: [i32; 3]) -> Result<Ack, Self::Error>;
    /// Sets the three tendon lengths, m (converted to counts with the module's calibration).
    fn set_cable_lengths(&mut self, lengths: [Real; 3]) -> Result<Ack, Self::Error>;
    /// Encoder counts of the three motors.
    fn encoders(&mut self) -> Result<[i32; 3], Self::Error>;
    /// Tendon lengths from the encoders, m.
    fn cable_lengths(&mut self) -> Result<[Real; 3], Self::Error>;
    /// Magnetic field at the module's magnetometer, tesla, in the sensor's own axes (the
    /// sensor rides on the body and faces the magnet, so the firmware cannot know the base
    /// frame; `cc_sensing::SensorPlacement` describes the geometry and the datasets use this
    /// frame).
    fn magnetometer(&mut self) -> Result<[Real; 3], Self::Error>;
    /// Touch-sensor bits.
    fn touch(&mut self) -> Result<u8, Self::Error> {
        Ok(self.status()?.touch)
    }
    /// Status flags, latched fault and counters.
    fn status(&mut self) -> Result<ModuleStatus, Self::Error>;
    /// Holds the present position until the next target command.
    fn stop(&mut self) -> Result<Ack, Self::Error>;
    /// Clears a latched fault (and the sequence-gap and bad-frame flags).
    fn clear_faults(&mut self) -> Result<Ack, Self::Error>;
    /// Sets the watchdog: with no fresh command for `timeout_s` seconds the module holds
    /// position and reports it. `0` disables it. Resolution 1 ms, at most 65.535 s.
    fn set_watchdog(&mut self, timeout_s: Real) -> Result<Ack, Self::Error>;
}

impl<T: Module + ?Sized> Module for &mut T {
    fn set_motor_targets(&mut self, counts: [i32; 3]) -> Result<Ack, Self::Error> {
        T::set_motor_targets(self, counts)
    }
    fn set_cable_lengths(&mut self, lengths: [Real; 3]) -> Result<Ack, Self::Error> {
        T::set_cable_lengths(self, lengths)
    }
    fn encoders(&mut self) -> Result<[i32; 3], Self::Error> {
        T::encoders(self)
    }
    fn cable_lengths(&mut self) -> Result<[Real; 3], Self::Error> {
        T::cable_lengths(self)
    }
    fn magnetometer(&mut self) -> Result<[Real; 3], Self::Error> {
        T::magnetometer(self)
    }
    fn touch(&mut self) -> Result<u8, Self::Error> {
        T::touch(self)
    }
    fn status(&mut self) -> Result<ModuleStatus, Self::Error> {
        T::status(self)
    }
    fn stop(&mut self) -> Result<Ack, Self::Error> {
        T::stop(self)
    }
    fn clear_faults(&mut self) -> Result<Ack, Self::Error> {
        T::clear_faults(self)
    }
    fn set_watchdog(&mut self, timeout_s: Real) -> Result<Ack, Self::Error> {
        T::set_watchdog(self, timeout_s)
    }
}

/// A bus of modules: discovery and the broadcast stop.
pub trait ModuleBus: ErrorType {
    /// Probes every usable address and returns the modules that identify themselves.
    fn discover(&mut self) -> Result<Vec<ModuleInfo>, Self::Error>;
    /// Stops every module at once (general call). Modules that miss it still stop on their
    /// watchdog; callers that must know should read each module's status afterwards.
    fn broadcast_stop(&mut self) -> Result<(), Self::Error>;
}

impl<T: ModuleBus + ?Sized> ModuleBus for &mut T {
    fn discover(&mut self) -> Result<Vec<ModuleInfo>, Self::Error> {
        T::discover(self)
    }
    fn broadcast_stop(&mut self) -> Result<(), Self::Error> {
        T::broadcast_stop(self)
    }
}
