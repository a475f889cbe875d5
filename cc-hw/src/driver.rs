//! The I2C driver: one [`ModuleDriver`] per module and a [`BusMaster`] for discovery and the
//! broadcast stop, both generic over [`embedded_hal::i2c::I2c`].
//!
//! The same code runs on a Linux host (`linux-embedded-hal`'s `I2cdev` on `/dev/i2c-N`), on
//! the simulated bus ([`crate::SimBus`]) and against `embedded-hal-mock` transactions in the
//! tests. Drivers take the bus by value; to put several on one bus, give each an
//! [`embedded_hal_bus::i2c::RefCellDevice`] (or `&mut bus` one at a time).
//!
//! Every exchange is retried up to [`RetryPolicy::max_attempts`] times on a bus error, a
//! response with a bad checksum or sequence number, or a request the module received
//! corrupted; a retry reuses the sequence number, so a command is executed at most once
//! (see [`crate::protocol`]). A refusal (fault latched, out of travel) is not retried. Every
//! command therefore ends as an [`Ack`] or a [`DriverError`] naming the register, the
//! attempts and the last cause.

use crate::error::{Error, ErrorKind, ErrorType};
use crate::module::{Ack, Module, ModuleBus, ModuleInfo, ModuleStatus};
use crate::protocol::{
    self, FaultCode, FrameError, MAGIC, MAX_FRAME, Register, Reply, decode_i32x3, encode_i32x3,
};
use cc_kinematics::Real;
use embedded_hal::i2c::I2c;
use serde::{Deserialize, Serialize};

/// How often an exchange is tried before it is reported as failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default)]
pub struct RetryPolicy {
    /// Transfers per exchange, at least 1 (default: `3`).
    pub max_attempts: u32,
}

impl Default for RetryPolicy {
    fn default() -> Self {
        Self { max_attempts: 3 }
    }
}

/// Tendon length ↔ encoder count map of one module: `l_i = length_at_zero[i] − counts_i ·
/// metres_per_count` (positive counts reel cable in).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CableCalibration {
    /// Tendon lengths at zero counts (power-up, homed), m.
    pub length_at_zero: [Real; 3],
    /// Cable travel per encoder count, m: `π d_spool / (CPR · gear ratio)`.
    pub metres_per_count: Real,
}

impl CableCalibration {
    /// Counts for tendon lengths, rounded to the nearest count.
    ///
    /// # Errors
    /// [`Cause::InvalidInput`] for a non-finite length or one beyond the i32 count range.
    pub fn counts<E>(&self, lengths: [Real; 3]) -> Result<[i32; 3], Cause<E>> {
        let mut out = [0i32; 3];
        for i in 0..3 {
            let c = ((self.length_at_zero[i] - lengths[i]) / self.metres_per_count).round();
            if !(c.is_finite() && c.abs() < 2.0e9) {
                return Err(Cause::InvalidInput {
                    what: "tendon length [m]",
                    value: lengths[i],
                });
            }
            // Range checked just above.
            out[i] = c as i32;
        }
        Ok(out)
    }

    /// Tendon lengths for counts, m.
    pub fn lengths(&self, counts: [i32; 3]) -> [Real; 3] {
        std::array::from_fn(|i| {
            self.length_at_zero[i] - Real::from(counts[i]) * self.metres_per_count
        })
    }
}

/// Why an exchange failed (the last cause when it was retried).
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum Cause<E> {
    /// The I2C transfer failed.
    Bus(E),
    /// The response failed to decode (checksum, length).
    Frame(FrameError),
    /// The response echoed another sequence number (a stale or misrouted frame).
    SeqMismatch {
        /// Number sent.
        expected: u8,
        /// Number echoed.
        got: u8,
    },
    /// The module refused the request.
    Refused(Reply),
    /// The reply code is not in the protocol.
    UnknownReply(u8),
    /// The device at the address did not identify as a module.
    NotAModule {
        /// First identify byte received.
        magic: u8,
    },
    /// The input could not be encoded (NaN, overflow); nothing was sent.
    InvalidInput {
        /// What was wrong.
        what: &'static str,
        /// The value.
        value: Real,
    },
}

/// A failed exchange with one module.
#[derive(Clone, Debug, PartialEq)]
pub struct DriverError<E> {
    /// Module address (0 for a broadcast).
    pub address: u8,
    /// Register of the exchange.
    pub register: Register,
    /// Transfers tried.
    pub attempts: u32,
    /// The last cause.
    pub cause: Cause<E>,
}

impl<E: core::fmt::Debug> core::fmt::Display for DriverError<E> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "module {:#04x}, register {:?}, after {} attempt(s): ",
            self.address, self.register, self.attempts
        )?;
        match &self.cause {
            Cause::Bus(e) => write!(f, "bus error {e:?}"),
            Cause::Frame(e) => write!(f, "bad response: {e}"),
            Cause::SeqMismatch { expected, got } => {
                write!(f, "response for command {got}, expected {expected}")
            }
            Cause::Refused(r) => write!(f, "refused: {r:?}"),
            Cause::UnknownReply(c) => write!(f, "unknown reply code {c:#04x}"),
            Cause::NotAModule { magic } => write!(f, "not a module (identify byte {magic:#04x})"),
            Cause::InvalidInput { what, value } => write!(f, "invalid {what}: {value}"),
        }
    }
}

impl<E: core::fmt::Debug> std::error::Error for DriverError<E> {}

impl<E: embedded_hal::i2c::Error> Error for DriverError<E> {
    fn kind(&self) -> ErrorKind {
        match &self.cause {
            Cause::Bus(e) => ErrorKind::Bus(e.kind()),
            Cause::Frame(_) | Cause::SeqMismatch { .. } | Cause::UnknownReply(_) => {
                ErrorKind::Protocol
            }
            Cause::Refused(Reply::Faulted) => ErrorKind::Fault,
            Cause::Refused(Reply::BadChecksum) => ErrorKind::Protocol,
            Cause::Refused(_) | Cause::NotAModule { .. } => ErrorKind::Refused,
            Cause::InvalidInput { .. } => ErrorKind::OutOfRange,
        }
    }
}

/// Transfer counters of a driver.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct LinkStats {
    /// I2C transfers started.
    pub transfers: u64,
    /// Transfers that were repeats of a failed one.
    pub retries: u64,
    /// Exchanges reported as failed.
    pub failures: u64,
    /// Commands acknowledged as duplicates (executed once, acknowledgement lost before).
    pub duplicates: u64,
}

/// The protocol state of one module, shared by the blocking and the async driver: address,
/// calibration, numbering, retry policy and counters, and the judgement of each transfer.
#[derive(Debug, Clone)]
pub(crate) struct Link {
    pub(crate) address: u8,
    pub(crate) calibration: CableCalibration,
    pub(crate) retry: RetryPolicy,
    pub(crate) last_seq: u8,
    pub(crate) last_flags: u8,
    pub(crate) stats: LinkStats,
}

/// An acknowledged or answered exchange.
pub(crate) struct Reply3 {
    pub(crate) seq: u8,
    pub(crate) reply: Reply,
    pub(crate) payload: [u8; protocol::MAX_PAYLOAD],
}

/// What to do after one transfer.
pub(crate) enum Judgement<E> {
    Done(Reply3),
    Retry(Cause<E>),
    Fail(DriverError<E>),
}

impl Link {
    pub(crate) fn new(address: u8, calibration: CableCalibration) -> Self {
        Self {
            address,
            calibration,
            retry: RetryPolicy::default(),
            last_seq: 0,
            last_flags: 0,
            stats: LinkStats::default(),
        }
    }

    pub(crate) fn attempts(&self) -> u32 {
        self.retry.max_attempts.max(1)
    }

    pub(crate) fn error<E>(
        &self,
        register: Register,
        attempts: u32,
        cause: Cause<E>,
    ) -> DriverError<E> {
        DriverError {
            address: self.address,
            register,
            attempts,
            cause,
        }
    }

    /// The request frame and the response length to read.
    pub(crate) fn request<E>(
        &self,
        register: Register,
        seq: u8,
        payload: &[u8],
    ) -> Result<(protocol::Frame, usize), DriverError<E>> {
        let frame = protocol::encode_request(self.address, register as u8, seq, payload)
            .map_err(|e| self.error(register, 0, Cause::Frame(e)))?;
        Ok((frame, protocol::HEADER + register.response_len() + 1))
    }

    /// Counts a transfer about to start.
    pub(crate) fn start(&mut self, attempt: u32) {
        self.stats.transfers += 1;
        if attempt > 1 {
            self.stats.retries += 1;
        }
    }

    /// Judges one transfer: its bus result and the bytes read.
    pub(crate) fn judge<E>(
        &mut self,
        register: Register,
        seq: u8,
        attempt: u32,
        transfer: Result<(), E>,
        bytes: &[u8],
    ) -> Judgement<E> {
        if let Err(e) = transfer {
            return Judgement::Retry(Cause::Bus(e));
        }
        let resp = match protocol::decode_response(self.address, bytes, register.response_len()) {
            Ok(r) => r,
            Err(e) => return Judgement::Retry(Cause::Frame(e)),
        };
        if resp.seq != seq {
            return Judgement::Retry(Cause::SeqMismatch {
                expected: seq,
                got: resp.seq,
            });
        }
        self.last_flags = resp.flags;
        let Some(reply) = Reply::from_code(resp.reply) else {
            return Judgement::Retry(Cause::UnknownReply(resp.reply));
        };
        match reply {
            Reply::Ok | Reply::Duplicate => {
                let mut payload = [0u8; protocol::MAX_PAYLOAD];
                payload[..resp.payload.len()].copy_from_slice(resp.payload);
                if reply == Reply::Duplicate {
                    self.stats.duplicates += 1;
                }
                Judgement::Done(Reply3 {
                    seq: resp.seq,
                    reply,
                    payload,
                })
            }
            // Corrupted on the way in: nothing executed, safe to resend.
            Reply::BadChecksum => Judgement::Retry(Cause::Refused(reply)),
            _ => {
                self.stats.failures += 1;
                Judgement::Fail(self.error(register, attempt, Cause::Refused(reply)))
            }
        }
    }

    /// The error after the last attempt.
    pub(crate) fn exhausted<E>(
        &mut self,
        register: Register,
        last: Option<Cause<E>>,
    ) -> DriverError<E> {
        self.stats.failures += 1;
        let cause = last.unwrap_or(Cause::Frame(FrameError::Truncated { need: 1, got: 0 }));
        self.error(register, self.attempts(), cause)
    }

    /// The number for a new command.
    pub(crate) fn next_command(&mut self) -> u8 {
        self.last_seq = protocol::next_seq(self.last_seq);
        self.last_seq
    }

    pub(crate) fn ack(r: &Reply3, attempts: u32) -> Ack {
        Ack {
            seq: r.seq,
            attempts,
            duplicate: r.reply == Reply::Duplicate,
        }
    }

    pub(crate) fn counts<E>(&self, lengths: [Real; 3]) -> Result<[i32; 3], DriverError<E>> {
        self.calibration
            .counts(lengths)
            .map_err(|cause| self.error(Register::Targets, 0, cause))
    }

    pub(crate) fn watchdog_payload<E>(&self, timeout_s: Real) -> Result<[u8; 2], DriverError<E>> {
        let ms = (timeout_s * 1e3).round();
        if !(ms.is_finite() && (0.0..=65535.0).contains(&ms)) {
            return Err(self.error(
                Register::Watchdog,
                0,
                Cause::InvalidInput {
                    what: "watchdog timeout [s] (0 to 65.535)",
                    value: timeout_s,
                },
            ));
        }
        // In range, checked above.
        Ok((ms as u16).to_le_bytes())
    }

    pub(crate) fn check_address<E>(&self, new_address: u8) -> Result<(), DriverError<E>> {
        if protocol::is_usable_address(new_address) {
            Ok(())
        } else {
            Err(self.error(
                Register::SetAddress,
                0,
                Cause::InvalidInput {
                    what: "7-bit address (0x08..=0x77)",
                    value: Real::from(new_address),
                },
            ))
        }
    }

    pub(crate) fn status(&self, p: &[u8; 12]) -> ModuleStatus {
        ModuleStatus {
            flags: self.last_flags,
            fault: FaultCode::from_code(p[0]).unwrap_or(FaultCode::None),
            last_seq: p[1],
            touch: p[2],
            commands_executed: u16::from_le_bytes([p[4], p[5]]),
        }
    }

    pub(crate) fn identify<E>(&self, p: &[u8; 12]) -> Result<ModuleInfo, DriverError<E>> {
        identify_from(self.address, p).map_err(|cause| self.error(Register::Identify, 1, cause))
    }
}

/// The driver of one module at a 7-bit address.
#[derive(Debug)]
pub struct ModuleDriver<I2C> {
    i2c: I2C,
    link: Link,
}

impl<I2C: I2c> ModuleDriver<I2C> {
    /// A driver for the module at `address`; takes the bus by value (pass `&mut bus` or an
    /// `embedded_hal_bus` device to share it). The first command gets number 1.
    pub fn new(i2c: I2C, address: u8, calibration: CableCalibration) -> Self {
        Self {
            i2c,
            link: Link::new(address, calibration),
        }
    }

    /// With a retry policy (`max_attempts` is raised to at least 1).
    pub fn with_retry(mut self, retry: RetryPolicy) -> Self {
        self.link.retry = RetryPolicy {
            max_attempts: retry.max_attempts.max(1),
        };
        self
    }

    /// Gives the bus back.
    pub fn release(self) -> I2C {
        self.i2c
    }

    /// The module's address.
    pub fn address(&self) -> u8 {
        self.link.address
    }

    /// The cable calibration in use.
    pub fn calibration(&self) -> &CableCalibration {
        &self.link.calibration
    }

    /// Sequence number of the last command sent (0 before the first).
    pub fn last_seq(&self) -> u8 {
        self.link.last_seq
    }

    /// Status flags of the last response received.
    pub fn last_flags(&self) -> u8 {
        self.link.last_flags
    }

    /// Transfer counters.
    pub fn stats(&self) -> LinkStats {
        self.link.stats
    }

    fn exchange(
        &mut self,
        register: Register,
        seq: u8,
        payload: &[u8],
    ) -> Result<(Reply3, u32), DriverError<I2C::Error>> {
        let (request, n) = self.link.request(register, seq, payload)?;
        let mut buf = [0u8; MAX_FRAME];
        let mut last = None;
        for attempt in 1..=self.link.attempts() {
            self.link.start(attempt);
            let r = self
                .i2c
                .write_read(self.link.address, request.as_bytes(), &mut buf[..n]);
            match self.link.judge(register, seq, attempt, r, &buf[..n]) {
                Judgement::Done(x) => return Ok((x, attempt)),
                Judgement::Retry(c) => last = Some(c),
                Judgement::Fail(e) => return Err(e),
            }
        }
        Err(self.link.exhausted(register, last))
    }

    fn command(
        &mut self,
        register: Register,
        payload: &[u8],
    ) -> Result<Ack, DriverError<I2C::Error>> {
        let seq = self.link.next_command();
        let (r, attempts) = self.exchange(register, seq, payload)?;
        Ok(Link::ack(&r, attempts))
    }

    fn read(&mut self, register: Register) -> Result<[u8; 12], DriverError<I2C::Error>> {
        Ok(self.exchange(register, 0, &[])?.0.payload)
    }

    /// Moves the module to `new_address` (after checking it is a usable 7-bit address); the
    /// driver follows it. Check first that nothing answers there ([`BusMaster::scan`]).
    ///
    /// # Errors
    /// [`Cause::InvalidInput`] for a reserved address (nothing sent), or the exchange's error
    /// (the driver then keeps the old address).
    pub fn set_address(&mut self, new_address: u8) -> Result<Ack, DriverError<I2C::Error>> {
        self.link.check_address(new_address)?;
        let ack = self.command(Register::SetAddress, &[new_address])?;
        self.link.address = new_address;
        Ok(ack)
    }

    /// Reads the identify register.
    ///
    /// # Errors
    /// A [`DriverError`], with [`Cause::NotAModule`] when the magic byte is wrong.
    pub fn identify(&mut self) -> Result<ModuleInfo, DriverError<I2C::Error>> {
        let p = self.read(Register::Identify)?;
        self.link.identify(&p)
    }
}

fn identify_from<E>(address: u8, p: &[u8]) -> Result<ModuleInfo, Cause<E>> {
    if p[0] != MAGIC {
        return Err(Cause::NotAModule { magic: p[0] });
    }
    Ok(ModuleInfo {
        address,
        protocol_version: p[1],
        tendons: p[2],
        generation: p[3],
    })
}

impl<I2C: I2c> ErrorType for ModuleDriver<I2C> {
    type Error = DriverError<I2C::Error>;
}

impl<I2C: I2c> Module for ModuleDriver<I2C> {
    fn set_motor_targets(&mut self, counts: [i32; 3]) -> Result<Ack, Self::Error> {
        self.command(Register::Targets, &encode_i32x3(counts))
    }

    fn set_cable_lengths(&mut self, lengths: [Real; 3]) -> Result<Ack, Self::Error> {
        let counts = self.link.counts(lengths)?;
        self.set_motor_targets(counts)
    }

    fn encoders(&mut self) -> Result<[i32; 3], Self::Error> {
        Ok(decode_i32x3(&self.read(Register::Encoders)?))
    }

    fn cable_lengths(&mut self) -> Result<[Real; 3], Self::Error> {
        let c = self.encoders()?;
        Ok(self.link.calibration.lengths(c))
    }

    fn magnetometer(&mut self) -> Result<[Real; 3], Self::Error> {
        let nt = decode_i32x3(&self.read(Register::Magnetometer)?);
        Ok(nt.map(|x| Real::from(x) * 1e-9))
    }

    fn status(&mut self) -> Result<ModuleStatus, Self::Error> {
        let p = self.read(Register::Status)?;
        Ok(self.link.status(&p))
    }

    fn stop(&mut self) -> Result<Ack, Self::Error> {
        self.command(Register::Stop, &[])
    }

    fn clear_faults(&mut self) -> Result<Ack, Self::Error> {
        self.command(Register::ClearFaults, &[])
    }

    fn set_watchdog(&mut self, timeout_s: Real) -> Result<Ack, Self::Error> {
        let p = self.link.watchdog_payload(timeout_s)?;
        self.command(Register::Watchdog, &p)
    }
}

/// Discovery and broadcast on a bus of modules.
#[derive(Debug)]
pub struct BusMaster<I2C> {
    i2c: I2C,
    retry: RetryPolicy,
}

impl<I2C: I2c> BusMaster<I2C> {
    /// A bus master; takes the bus by value.
    pub fn new(i2c: I2C) -> Self {
        Self {
            i2c,
            retry: RetryPolicy::default(),
        }
    }

    /// With a retry policy.
    pub fn with_retry(mut self, retry: RetryPolicy) -> Self {
        self.retry = RetryPolicy {
            max_attempts: retry.max_attempts.max(1),
        };
        self
    }

    /// Gives the bus back.
    pub fn release(self) -> I2C {
        self.i2c
    }

    /// Probes every usable address like [`ModuleBus::discover`], but records the addresses
    /// that failed with anything other than a NACK instead of stopping at the first (some
    /// Linux adapters report an empty address as `EREMOTEIO`, which embedded-hal sees as
    /// `Other`).
    pub fn scan(&mut self) -> ScanReport {
        let mut report = ScanReport::default();
        for address in protocol::FIRST_ADDRESS..=protocol::LAST_ADDRESS {
            match self.probe(address) {
                Ok(Some(info)) => report.modules.push(info),
                Ok(None) => {}
                Err(e) => report.failed.push((address, e.to_string())),
            }
        }
        report
    }

    /// `Ok(None)` for an empty address (NACK on every attempt, or not a module).
    fn probe(&mut self, address: u8) -> Result<Option<ModuleInfo>, DriverError<I2C::Error>> {
        let mut probe = ModuleDriver::new(
            &mut self.i2c,
            address,
            CableCalibration {
                length_at_zero: [0.0; 3],
                metres_per_count: 1.0,
            },
        )
        .with_retry(self.retry);
        match probe.identify() {
            Ok(info) => Ok(Some(info)),
            Err(DriverError {
                cause: Cause::Bus(e),
                ..
            }) if matches!(
                embedded_hal::i2c::Error::kind(&e),
                embedded_hal::i2c::ErrorKind::NoAcknowledge(_)
            ) =>
            {
                Ok(None)
            }
            Err(DriverError {
                cause: Cause::NotAModule { .. },
                ..
            }) => Ok(None),
            Err(e) => Err(e),
        }
    }
}

/// Result of [`BusMaster::scan`].
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct ScanReport {
    /// Modules that identified themselves.
    pub modules: Vec<ModuleInfo>,
    /// Addresses that failed with something other than a NACK, and why.
    pub failed: Vec<(u8, String)>,
}

impl<I2C: I2c> ErrorType for BusMaster<I2C> {
    type Error = DriverError<I2C::Error>;
}

impl<I2C: I2c> ModuleBus for BusMaster<I2C> {
    /// Probes `0x08..=0x77` with an identify read. An address that NACKs its address byte on
    /// every attempt is empty; any other persistent failure is reported as an error.
    fn discover(&mut self) -> Result<Vec<ModuleInfo>, Self::Error> {
        let mut found = Vec::new();
        for address in protocol::FIRST_ADDRESS..=protocol::LAST_ADDRESS {
            if let Some(info) = self.probe(address)? {
                found.push(info);
            }
        }
        Ok(found)
    }

    /// Writes a [`Register::Stop`] frame (number 0) to the general-call address, repeated
    /// up to the retry bound while it is not acknowledged (stop is idempotent).
    fn broadcast_stop(&mut self) -> Result<(), Self::Error> {
        let frame = protocol::encode_request(protocol::GENERAL_CALL, Register::Stop as u8, 0, &[])
            .map_err(|e| DriverError {
                address: protocol::GENERAL_CALL,
                register: Register::Stop,
                attempts: 0,
                cause: Cause::Frame(e),
            })?;
        let attempts = self.retry.max_attempts.max(1);
        let mut last = None;
        for _ in 0..attempts {
            match self.i2c.write(protocol::GENERAL_CALL, frame.as_bytes()) {
                Ok(()) => return Ok(()),
                Err(e) => last = Some(e),
            }
        }
        Err(DriverError {
            address: protocol::GENERAL_CALL,
            register: Register::Stop,
            attempts,
            // `attempts >= 1`, so the loop ran and set `last`.
            cause: match last {
                Some(e) => Cause::Bus(e),
                None => Cause::InvalidInput {
                    what: "attempts",
                    value: 0.0,
                },
            },
        })
    }
}
