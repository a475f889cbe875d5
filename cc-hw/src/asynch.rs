//! The async mirror of [`crate::Module`] and [`crate::ModuleDriver`], over
//! [`embedded_hal_async::i2c::I2c`] (the embedded-hal-async shape: same trait and type
//! names, same errors, same protocol core and retry rules as the blocking driver).
//!
//! No executor is chosen here: run the futures on embassy, tokio or any `block_on`.

use crate::driver::{
    CableCalibration, DriverError, Judgement, Link, LinkStats, Reply3, RetryPolicy,
};
pub use crate::error::{Error, ErrorKind, ErrorType};
use crate::module::{Ack, ModuleInfo, ModuleStatus};
use crate::protocol::{MAX_FRAME, Register, decode_i32x3, encode_i32x3};
use cc_kinematics::Real;
use embedded_hal_async::i2c::I2c;

/// One module, async: the methods of [`crate::Module`] as `async fn`.
#[allow(async_fn_in_trait)]
pub trait Module: ErrorType {
    /// See [`crate::Module::set_motor_targets`].
    async fn set_motor_targets(&mut self, counts: [i32; 3]) -> Result<Ack, Self::Error>;
    /// See [`crate::Module::set_cable_lengths`].
    async fn set_cable_lengths(&mut self, lengths: [Real; 3]) -> Result<Ack, Self::Error>;
    /// See [`crate::Module::encoders`].
    async fn encoders(&mut self) -> Result<[i32; 3], Self::Error>;
    /// See [`crate::Module::cable_lengths`].
    async fn cable_lengths(&mut self) -> Result<[Real; 3], Self::Error>;
    /// See [`crate::Module::magnetometer`].
    async fn magnetometer(&mut self) -> Result<[Real; 3], Self::Error>;
    /// See [`crate::Module::touch`].
    async fn touch(&mut self) -> Result<u8, Self::Error> {
        Ok(self.status().await?.touch)
    }
    /// See [`crate::Module::status`].
    async fn status(&mut self) -> Result<ModuleStatus, Self::Error>;
    /// See [`crate::Module::stop`].
    async fn stop(&mut self) -> Result<Ack, Self::Error>;
    /// See [`crate::Module::clear_faults`].
    async fn clear_faults(&mut self) -> Result<Ack, Self::Error>;
    /// See [`crate::Module::set_watchdog`].
    async fn set_watchdog(&mut self, timeout_s: Real) -> Result<Ack, Self::Error>;
}

impl<T: Module + ?Sized> Module for &mut T {
    async fn set_motor_targets(&mut self, counts: [i32; 3]) -> Result<Ack, Self::Error> {
        T::set_motor_targets(self, counts).await
    }
    async fn set_cable_lengths(&mut self, lengths: [Real; 3]) -> Result<Ack, Self::Error> {
        T::set_cable_lengths(self, lengths).await
    }
    async fn encoders(&mut self) -> Result<[i32; 3], Self::Error> {
        T::encoders(self).await
    }
    async fn cable_lengths(&mut self) -> Result<[Real; 3], Self::Error> {
        T::cable_lengths(self).await
    }
    async fn magnetometer(&mut self) -> Result<[Real; 3], Self::Error> {
        T::magnetometer(self).await
    }
    async fn touch(&mut self) -> Result<u8, Self::Error> {
        T::touch(self).await
    }
    async fn status(&mut self) -> Result<ModuleStatus, Self::Error> {
        T::status(self).await
    }
    async fn stop(&mut self) -> Result<Ack, Self::Error> {
        T::stop(self).await
    }
    async fn clear_faults(&mut self) -> Result<Ack, Self::Error> {
        T::clear_faults(self).await
    }
    async fn set_watchdog(&mut self, timeout_s: Real) -> Result<Ack, Self::Error> {
        T::set_watchdog(self, timeout_s).await
    }
}

/// The async driver of one module (see [`crate::ModuleDriver`]).
#[derive(Debug)]
pub struct ModuleDriver<I2C> {
    i2c: I2C,
    link: Link,
}

impl<I2C: I2c> ModuleDriver<I2C> {
    /// A driver for the module at `address`; takes the bus by value.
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

    async fn exchange(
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
                .write_read(self.link.address, request.as_bytes(), &mut buf[..n])
                .await;
            match self.link.judge(register, seq, attempt, r, &buf[..n]) {
                Judgement::Done(x) => return Ok((x, attempt)),
                Judgement::Retry(c) => last = Some(c),
                Judgement::Fail(e) => return Err(e),
            }
        }
        Err(self.link.exhausted(register, last))
    }

    async fn command(
        &mut self,
        register: Register,
        payload: &[u8],
    ) -> Result<Ack, DriverError<I2C::Error>> {
        let seq = self.link.next_command();
        let (r, attempts) = self.exchange(register, seq, payload).await?;
        Ok(Link::ack(&r, attempts))
    }

    async fn read(&mut self, register: Register) -> Result<[u8; 12], DriverError<I2C::Error>> {
        Ok(self.exchange(register, 0, &[]).await?.0.payload)
    }

    /// Reads the identify register.
    ///
    /// # Errors
    /// A [`DriverError`], with [`crate::Cause::NotAModule`] when the magic byte is wrong.
    pub async fn identify(&mut self) -> Result<ModuleInfo, DriverError<I2C::Error>> {
        let p = self.read(Register::Identify).await?;
        self.link.identify(&p)
    }
}

impl<I2C: I2c> ErrorType for ModuleDriver<I2C> {
    type Error = DriverError<I2C::Error>;
}

impl<I2C: I2c> Module for ModuleDriver<I2C> {
    async fn set_motor_targets(&mut self, counts: [i32; 3]) -> Result<Ack, Self::Error> {
        self.command(Register::Targets, &encode_i32x3(counts)).await
    }

    async fn set_cable_lengths(&mut self, lengths: [Real; 3]) -> Result<Ack, Self::Error> {
        let counts = self.link.counts(lengths)?;
        self.set_motor_targets(counts).await
    }

    async fn encoders(&mut self) -> Result<[i32; 3], Self::Error> {
        Ok(decode_i32x3(&self.read(Register::Encoders).await?))
    }

    async fn cable_lengths(&mut self) -> Result<[Real; 3], Self::Error> {
        let c = self.encoders().await?;
        Ok(self.link.calibration.lengths(c))
    }

    async fn magnetometer(&mut self) -> Result<[Real; 3], Self::Error> {
        let nt = decode_i32x3(&self.read(Register::Magnetometer).await?);
        Ok(nt.map(|x| Real::from(x) * 1e-9))
    }

    async fn status(&mut self) -> Result<ModuleStatus, Self::Error> {
        let p = self.read(Register::Status).await?;
        Ok(self.link.status(&p))
    }

    async fn stop(&mut self) -> Result<Ack, Self::Error> {
        self.command(Register::Stop, &[]).await
    }

    async fn clear_faults(&mut self) -> Result<Ack, Self::Error> {
        self.command(Register::ClearFaults, &[]).await
    }

    async fn set_watchdog(&mut self, timeout_s: Real) -> Result<Ack, Self::Error> {
        let p = self.link.watchdog_payload(timeout_s)?;
        self.command(Register::Watchdog, &p).await
    }
}
