//! Hardware abstraction for origami continuum modules on an I2C bus (placeholder docs).

pub mod arm;
pub mod control;
pub mod driver;
mod error;
pub mod hardware;
mod module;
pub mod protocol;
pub mod scalability;
pub mod sim;
pub mod task;

pub use arm::{Arm, ArmError, ArmSettings, SoakReport, SoakSettings, soak};
pub use control::{ControlSettings, LoopKind};
pub use driver::{
    BusMaster, CableCalibration, Cause, DriverError, LinkStats, ModuleDriver, RetryPolicy,
};
pub use error::{Error, ErrorKind, ErrorType, HwError};
pub use hardware::{Deployment, DutyCycle, ModuleHardware, MotorParams};
pub use module::{Ack, Module, ModuleBus, ModuleInfo, ModuleStatus};
pub use sim::{
    FaultSettings, FaultTally, ModuleFault, SimBus, SimBusError, SimModule, SimSettings,
    TransferFault,
};

pub use cc_kinematics as kinematics;
