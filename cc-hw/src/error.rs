//! Error traits and kinds in the embedded-hal 1.0 shape, and the crate's input errors.
//!
//! Generic code (controllers, the arm supervisor) only needs [`Error::kind`]; concrete error
//! types ([`crate::DriverError`], [`crate::SimError`]) keep the details.

use cc_kinematics::param::InvalidParameter;
use cc_kinematics::{KinematicsError, Real};
use cc_sensing::SensingError;

/// What generic code can learn about any cc-hw error.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum ErrorKind {
    /// The I2C transfer failed; the bus-level reason is kept (NACK, arbitration, …).
    Bus(embedded_hal::i2c::ErrorKind),
    /// The transfer did not complete in time (clock stretched too long, or no answer).
    Timeout,
    /// A frame failed its checksum, had the wrong length or the wrong sequence number.
    Protocol,
    /// The module refused the command: outside its travel, or an unknown register.
    Refused,
    /// The command is outside the tendon limits; refused before it reached the bus.
    OutOfRange,
    /// The module latched a fault (stalled motor, stuck encoder) and needs `clear_faults`.
    Fault,
    /// Anything else; the concrete error has details.
    Other,
}

impl core::fmt::Display for ErrorKind {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Bus(k) => write!(f, "bus error: {k}"),
            Self::Timeout => f.write_str("timeout"),
            Self::Protocol => f.write_str("protocol error (checksum, length or sequence number)"),
            Self::Refused => f.write_str("refused by the module"),
            Self::OutOfRange => f.write_str("outside the tendon limits"),
            Self::Fault => f.write_str("module fault latched"),
            Self::Other => f.write_str("other error"),
        }
    }
}

/// A cc-hw error: anything that can say which [`ErrorKind`] it is.
pub trait Error: core::fmt::Debug {
    /// The generic kind of this error.
    fn kind(&self) -> ErrorKind;
}

impl Error for ErrorKind {
    fn kind(&self) -> ErrorKind {
        *self
    }
}

impl Error for core::convert::Infallible {
    fn kind(&self) -> ErrorKind {
        match *self {}
    }
}

/// Types that have a cc-hw error type (embedded-hal's `ErrorType` pattern).
pub trait ErrorType {
    /// The error of every fallible method.
    type Error: Error;
}

impl<T: ErrorType + ?Sized> ErrorType for &mut T {
    type Error = T::Error;
}

/// Invalid input or settings given to cc-hw (not a bus or module outcome).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum HwError {
    /// A setting or parameter is outside its domain. Fix the named field.
    #[error("`{name}` = {}: {reason}", cc_kinematics::param::Shown(*value))]
    InvalidParameter {
        /// Field name.
        name: &'static str,
        /// The offending value.
        value: Real,
        /// What it must be.
        reason: &'static str,
    },
    /// A 7-bit address is reserved by the I2C specification or out of range.
    #[error("I2C address {address:#04x} is not a usable 7-bit device address (0x08..=0x77)")]
    ReservedAddress {
        /// The address given.
        address: u8,
    },
    /// Two modules were given the same address.
    #[error("I2C address {address:#04x} is used by two modules")]
    DuplicateAddress {
        /// The address given twice.
        address: u8,
    },
    /// The number of modules does not match the robot's sections.
    #[error("{got} modules for a robot with {expected} sections")]
    ModuleCount {
        /// Sections of the robot.
        expected: usize,
        /// Modules given.
        got: usize,
    },
    /// A kinematic precondition failed (limits, sizes, NaN).
    #[error(transparent)]
    Kinematics(#[from] KinematicsError),
    /// A sensor model of cc-sensing (motion capture, magnet, magnetometer) refused its input
    /// for a reason other than a bad parameter; the message is cc-sensing's.
    #[error("sensor model: {message}")]
    Sensor {
        /// cc-sensing's message.
        message: String,
    },
}

impl From<InvalidParameter> for HwError {
    /// The parameter's name, value and broken rule, as [`HwError::InvalidParameter`].
    fn from(e: InvalidParameter) -> Self {
        Self::InvalidParameter {
            name: e.name,
            value: e.value,
            reason: e.rule,
        }
    }
}

impl From<SensingError> for HwError {
    /// A bad parameter keeps its name, value and rule; kinematic errors keep their type.
    fn from(e: SensingError) -> Self {
        match e {
            SensingError::Invalid {
                field,
                value,
                reason,
            } => Self::InvalidParameter {
                name: field,
                value,
                reason,
            },
            SensingError::Kinematics(k) => Self::Kinematics(k),
            other => Self::Sensor {
                message: other.to_string(),
            },
        }
    }
}

impl Error for HwError {
    fn kind(&self) -> ErrorKind {
        match self {
            Self::Kinematics(_) => ErrorKind::OutOfRange,
            _ => ErrorKind::Other,
        }
    }
}
