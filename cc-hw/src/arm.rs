//! The arm supervisor: commands a chain of modules on one bus so that no command is lost
//! silently, refuses commands outside the tendon limits before they reach the bus, and
//! brings the arm to a safe state.
//!
//! # Guarantees
//! * [`Arm::command`] checks the tendon lengths against the robot's limits
//!   ([`cc_kinematics::Robot::check_tendons`]) first; a refused command sends nothing.
//! * Every module command ends acknowledged (possibly as a duplicate of a retry, executed
//!   once) or reported as failed to the caller, after at most [`RetryPolicy::max_attempts`]
//!   transfers. The ledger keeps each command's sequence number and outcome.
//! * A module that misses commands (off the bus, or its commands failing) holds position on
//!   its watchdog ([`ArmSettings::watchdog`]); [`Arm::stop_all`] broadcasts a stop and then
//!   confirms every module's status, stopping stragglers one by one.
//!
//! The ledger ([`Arm::ledger`]) can be replayed against a simulated module's own record of
//! what it executed ([`crate::SimModule::executed`]), so that "lost" and "duplicated" are
//! measured, not assumed: the soak run of the facade's reproduction
//! (`cc_toolkit::reproduce::arm::soak`) does so under random bus faults, with its figures in
//! `RESULTS.md` at the repository root, section «Soak under bus faults».

use crate::driver::{ModuleDriver, RetryPolicy};
use crate::error::{Error, ErrorKind, HwError};
use crate::module::{Module, ModuleBus};
use crate::protocol;
use cc_kinematics::param::positive;
use cc_kinematics::{KinematicsError, Real, Robot};
use embedded_hal::i2c::I2c;
use serde::{Deserialize, Serialize};

/// Settings of the supervisor.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ArmSettings {
    /// Watchdog timeout set on every module, s (default: `0.2`).
    pub watchdog: Real,
    /// Retries per exchange.
    pub retry: RetryPolicy,
    /// Clear a latched module fault and carry on (default: `true`); otherwise stop the arm.
    pub clear_faults: bool,
}

impl Default for ArmSettings {
    fn default() -> Self {
        Self {
            watchdog: 0.2,
            retry: RetryPolicy::default(),
            clear_faults: true,
        }
    }
}

/// One module command in the ledger.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct LedgerEntry {
    /// Module index (base = 0).
    pub module: usize,
    /// Sequence number used.
    pub seq: u8,
    /// Acknowledged (true) or reported failed (false).
    pub acknowledged: bool,
    /// Generic error kind when failed.
    #[serde(skip)]
    pub error: Option<ErrorKind>,
}

/// Why an arm command did not fully succeed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ArmError {
    /// The tendon lengths are outside the limits; nothing was sent.
    #[error("refused before the bus: {0}")]
    Refused(#[source] KinematicsError),
    /// Some modules did not acknowledge after the retries; the others did.
    #[error("{} module(s) failed: {}", failed.len(), failed.iter().map(|(i, k)| format!("module {i}: {k}")).collect::<Vec<_>>().join("; "))]
    Modules {
        /// Module index and error kind of each failure.
        failed: Vec<(usize, ErrorKind)>,
    },
}

/// Outcome of [`Arm::stop_all`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StopReport {
    /// The broadcast was acknowledged by at least one module.
    pub broadcast_acknowledged: bool,
    /// Modules whose status confirmed they hold position.
    pub confirmed: Vec<usize>,
    /// Modules that had to be stopped individually after the broadcast.
    pub stopped_individually: Vec<usize>,
    /// Modules that could not be reached; they hold on their watchdog.
    pub unreachable: Vec<usize>,
}

/// A chain of modules on one bus, one [`ModuleDriver`] per section (base first).
#[derive(Debug)]
pub struct Arm<I2C> {
    robot: Robot,
    modules: Vec<ModuleDriver<I2C>>,
    settings: ArmSettings,
    ledger: Vec<LedgerEntry>,
    commands: u64,
    acknowledged: u64,
    failed: u64,
    refused: u64,
    faults_cleared: u64,
}

impl<I2C: I2c> Arm<I2C> {
    /// Supervises `modules` (one per section of `robot`) and sets their watchdogs.
    ///
    /// # Errors
    /// [`HwError::ModuleCount`] for a count mismatch, [`HwError::InvalidParameter`] for a bad
    /// watchdog. A module that does not take its watchdog is recorded as a failed command.
    pub fn new(
        robot: Robot,
        modules: Vec<ModuleDriver<I2C>>,
        settings: ArmSettings,
    ) -> Result<Self, HwError> {
        if modules.len() != robot.section_count() {
            return Err(HwError::ModuleCount {
                expected: robot.section_count(),
                got: modules.len(),
            });
        }
        positive("watchdog", settings.watchdog)?;
        let modules = modules
            .into_iter()
            .map(|m| m.with_retry(settings.retry))
            .collect();
        let mut arm = Self {
            robot,
            modules,
            settings,
            ledger: Vec::new(),
            commands: 0,
            acknowledged: 0,
            failed: 0,
            refused: 0,
            faults_cleared: 0,
        };
        for i in 0..arm.modules.len() {
            let w = arm.settings.watchdog;
            let r = arm.modules[i].set_watchdog(w);
            arm.record(i, r.map(|_| ()).map_err(|e| e.kind()));
        }
        Ok(arm)
    }

    fn record(&mut self, module: usize, r: Result<(), ErrorKind>) {
        self.ledger.push(LedgerEntry {
            module,
            seq: self.modules[module].last_seq(),
            acknowledged: r.is_ok(),
            error: r.err(),
        });
    }

    /// The robot whose limits are enforced.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// The drivers.
    pub fn modules(&self) -> &[ModuleDriver<I2C>] {
        &self.modules
    }

    /// Every module command sent, in order.
    pub fn ledger(&self) -> &[LedgerEntry] {
        &self.ledger
    }

    /// Arm commands given / fully acknowledged / with a reported failure / refused before the bus.
    pub fn counts(&self) -> (u64, u64, u64, u64) {
        (self.commands, self.acknowledged, self.failed, self.refused)
    }

    /// Latched faults cleared so far.
    pub fn faults_cleared(&self) -> u64 {
        self.faults_cleared
    }

    /// Commands tendon lengths (m, one triple per section, base first).
    ///
    /// # Errors
    /// [`ArmError::Refused`] when outside the limits (nothing sent); [`ArmError::Modules`]
    /// when some modules failed after their retries (the others were commanded).
    pub fn command(&mut self, tendons: &[[Real; 3]]) -> Result<(), ArmError> {
        self.commands += 1;
        if let Err(e) = self.robot.check_tendons(tendons) {
            self.refused += 1;
            return Err(ArmError::Refused(e));
        }
        let mut failed = Vec::new();
        for (i, l) in tendons.iter().enumerate() {
            let r = self.modules[i].set_cable_lengths(*l);
            let r = r.map(|_| ()).map_err(|e| e.kind());
            if let Err(k) = r {
                failed.push((i, k));
            }
            self.record(i, r);
        }
        if failed.is_empty() {
            self.acknowledged += 1;
            Ok(())
        } else {
            self.failed += 1;
            Err(ArmError::Modules { failed })
        }
    }

    /// Reads the status of modules whose last response flagged a fault and, if
    /// [`ArmSettings::clear_faults`], clears it. Returns the modules that were faulted.
    pub fn recover(&mut self) -> Vec<usize> {
        let mut faulted = Vec::new();
        for i in 0..self.modules.len() {
            if self.modules[i].last_flags() & protocol::flags::FAULT == 0 {
                continue;
            }
            faulted.push(i);
            if self.settings.clear_faults {
                let r = self.modules[i].clear_faults();
                if r.is_ok() {
                    self.faults_cleared += 1;
                }
                self.record(i, r.map(|_| ()).map_err(|e| e.kind()));
            }
        }
        faulted
    }

    /// Broadcasts a stop through `bus`, then confirms every module's status and stops the
    /// ones that did not hear it individually.
    pub fn stop_all<B: ModuleBus>(&mut self, bus: &mut B) -> StopReport {
        let broadcast_acknowledged = bus.broadcast_stop().is_ok();
        let mut report = StopReport {
            broadcast_acknowledged,
            confirmed: Vec::new(),
            stopped_individually: Vec::new(),
            unreachable: Vec::new(),
        };
        for i in 0..self.modules.len() {
            match self.modules[i].status() {
                Ok(s) if s.stopped() || s.holding() => report.confirmed.push(i),
                _ => {
                    let r = self.modules[i].stop();
                    let ok = r.is_ok();
                    self.record(i, r.map(|_| ()).map_err(|e| e.kind()));
                    if ok {
                        report.stopped_individually.push(i);
                    } else {
                        report.unreachable.push(i);
                    }
                }
            }
        }
        report
    }
}
