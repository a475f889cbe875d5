//! Hardware abstraction for origami continuum modules on an I2C bus: the module protocol,
//! drivers generic over `embedded-hal` 1.0, a simulated module and bus with fault injection,
//! the cable controllers of Fig. 2.9, an arm supervisor, and the scalability analysis of
//! section 2.4.3.
//!
//! Each module of the dissertation's robot (sections 2.2 and 3.2) is a board with three
//! geared motors, encoders and a microcontroller, addressed over I2C. This crate speaks a
//! documented, checksummed, sequence-numbered protocol to such modules ([`protocol`]), runs
//! the same driver code against a Linux `/dev/i2c-N`, against scripted `embedded-hal-mock`
//! transactions and against a physical simulation of the Table 2.1 motor ([`sim`]), blocking
//! or async ([`asynch`]).
//!
//! **Not here:** firmware for the modules (the simulator's device side documents what it must
//! do); inverse kinematics (`cc-ik`: a driver user does not build a solver); the experiments
//! that reproduce the dissertation on this simulation (the Fig. 2.10 step, the Table 2.4
//! circle, the section 3.4 task-space loop, the soak run with bus faults, the printed
//! Table 2.3), which live in the facade, `cc_toolkit::reproduce::module` and `::arm`; and any
//! claim that the simulated numbers are the robot's: they are a model's, with its
//! assumptions listed in [`sim`] and [`hardware`].
//!
//! # Main types
//! | type | what it is |
//! | --- | --- |
//! | [`Module`], [`ModuleBus`] | capability traits: one module; discovery and broadcast stop |
//! | [`asynch`] | the async mirror of [`Module`] and [`ModuleDriver`] (embedded-hal-async) |
//! | [`Error`], [`ErrorKind`], [`ErrorType`] | the embedded-hal-shaped error traits |
//! | [`protocol`] | addresses (112 usable of 128), register map, frames, CRC-8, sequence numbers |
//! | [`ModuleDriver`], [`BusMaster`] | the driver, generic over [`embedded_hal::i2c::I2c`], with bounded retries |
//! | [`SimModule`], [`SimBus`] | motor, PID, cable slack and stretch, encoder, magnetometer, faults; an `I2c` bus |
//! | [`Arm`] | limits checked before the bus, a ledger of every command, watchdog, safe stop |
//! | [`control`] | the open- and closed-loop cable controllers of Fig. 2.9 |
//! | [`ModuleHardware`], [`MotorParams`], [`HardwarePreset`] | masses, stiffnesses, motor, spool, power: presets for both generations, chosen by name |
//! | [`scalability`](mod@scalability) | Table 2.3's limits and the battery life from first principles |
//! | [`HwError`] | invalid input or settings |
//!
//! # Example
//! The same driver on the simulated bus; a command outside the limits never reaches it.
//! ```
//! use cc_hw::{Arm, ArmSettings, ModuleDriver, ModuleHardware, SimBus, SimSettings};
//! use cc_kinematics::Robot;
//! use embedded_hal_bus::i2c::RefCellDevice;
//! use std::cell::RefCell;
//!
//! let robot = Robot::origami_arm();
//! let bus = RefCell::new(SimBus::chain(robot.sections(), &ModuleHardware::origami_gen2(), &SimSettings::default())?);
//! let cal: Vec<_> = bus.borrow().modules().iter().map(|m| (m.address(), m.calibration())).collect();
//! let drivers = cal.iter().map(|(a, c)| ModuleDriver::new(RefCellDevice::new(&bus), *a, *c)).collect();
//! let mut arm = Arm::new(robot.clone(), drivers, ArmSettings::default())?;
//!
//! let q = robot.mid_straight();
//! let tendons = robot.tendon_lengths(&q)?;
//! for _ in 0..100 {
//!     arm.command(&tendons)?; // acknowledged by all three modules
//!     bus.borrow_mut().advance(0.02);
//! }
//! assert!(arm.command(&[[0.5; 3]; 3]).is_err()); // refused before the bus
//! let sim_s = bus.borrow().modules()[0].true_config().length;
//! assert!((sim_s - q[0].length).abs() < 3e-3); // the plant is not the model: mm off
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Units and frames
//! SI throughout: tendon lengths and cable travel in m, time in s, angles in rad, torque in
//! N·m, field in T. Encoder counts are the module's unit (12 CPR × 150:1 = 1800 per spool
//! turn, 12.2 µm of cable on the 7 mm spool). Positive counts reel cable in (shorten the
//! tendon). Module frames are cc-kinematics' section frames (base plate, `+z` along the
//! backbone); the magnetometer reads in its own frame (it rides on the body, facing the
//! magnet: `cc_sensing::SensorPlacement`).
//!
//! # Where this differs from the dissertation
//! * **Addresses.** 7-bit I2C has 128 codes, but 16 are reserved: one bus addresses 112 modules.
//! * **Scalability.** Eqs. 2.5/2.6 print `n!` and `(n−1)!` where the moment sum has triangular
//!   numbers; first principles carry more modules in the actuated-base and torsion cases and
//!   one fewer axially ([`scalability`](mod@scalability) explains each row).
//! * **Magnetometer.** The simulated module carries section 4.2.1's magnet and sensor on its
//!   body, with cc-sensing's exact field and sensor model ([`sim`]); the register reports the
//!   field in the sensor's frame.
//! * **Step, circle, task space, soak.** The simulated figures beside the dissertation's, and
//!   why they differ, are in `RESULTS.md` at the repository root, sections «Step response
//!   (Fig. 2.10)», «Circle tracking (Table 2.4)», «Scalability (Table 2.3)», «Task-space
//!   feedback through the drivers (section 3.4)» and «Soak under bus faults»
//!   (`cargo run --release --example reproduce -- module arm`).
//!
//! # Speed
//! Criterion medians (`cargo bench --bench cc -- hw/`, release, this project's shared 2-core
//! machine; an earlier run under more load measured about 1.5× these): a Targets frame
//! encodes in 15 ns and decodes in 10 ns; one 100 Hz host tick (a command through the driver
//! and the simulated bus, then 10 ms of physics and PID at 1 kHz) takes 3.2 µs, so the
//! simulation runs about 3000× faster than real time. Measured later by the same command
//! under a load average of 6–7 on the two cores (the frame encode then took 27 ns, 1.8× its
//! quiet median): the first-principles scalability table 0.24 µs, and the section 2.4.4
//! plate estimate the closed loop runs (`hw/tick/measure_arc_from_plates`, cc-sensing's
//! `mocap::from_plates` with its torsion and residual) 0.23 µs.
//!
//! # Features
//! None in this crate. The root package's `linux-i2c` feature adds `linux-embedded-hal` for
//! `cctk hw scan --device /dev/i2c-N`.
//!
//! # Limitations
//! * The async mirror ([`asynch`]) covers the module trait and driver; the supervisor,
//!   controllers and bus discovery are blocking.
//! * The simulated body is quasi-static (no body dynamics, no gravity sag); the tension is the
//!   axial spring shared equally by the three tendons.
//! * Module faults are detected by the module only as "driven without encoder motion".

pub mod arm;
pub mod asynch;
pub mod control;
pub mod driver;
mod error;
pub mod hardware;
mod module;
pub mod protocol;
pub mod scalability;
pub mod sim;

pub use arm::{Arm, ArmError, ArmSettings};
pub use control::{ControlSettings, LoopKind};
pub use driver::{
    BusMaster, CableCalibration, Cause, DriverError, LinkStats, ModuleDriver, RetryPolicy,
    ScanReport,
};
pub use error::{Error, ErrorKind, ErrorType, HwError};
pub use hardware::{Deployment, DutyCycle, HardwarePreset, ModuleHardware, MotorParams};
pub use module::{Ack, Module, ModuleBus, ModuleInfo, ModuleStatus};
pub use sim::{
    FaultSettings, FaultTally, ModuleFault, SimBus, SimBusError, SimModule, SimSettings,
    TransferFault, sim_drivers,
};

pub use cc_kinematics as kinematics;
/// The I2C traits the drivers are generic over.
pub use embedded_hal;
/// Bus sharing: [`sim_drivers`] hands out drivers over its `RefCellDevice`.
pub use embedded_hal_bus;
