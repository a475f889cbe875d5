//! The arm supervisor: commands a chain of modules on one bus so that no command is lost
//! silently, refuses commands outside the tendon limits before they reach the bus, and
//! brings the arm to a safe state; and the soak test that checks all of it under random faults.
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
//! [`soak`] replays the ledger against the simulated modules' own record of what they
//! executed, so "lost" and "duplicated" are measured, not assumed.

use crate::driver::{ModuleDriver, RetryPolicy};
use crate::error::{Error, ErrorKind, HwError};
use crate::hardware::ModuleHardware;
use crate::module::{Module, ModuleBus};
use crate::sim::{FaultSettings, FaultTally, SimBus, SimSettings};
use crate::{BusMaster, protocol};
use cc_kinematics::param::positive;
use cc_kinematics::{ArcParams, KinematicsError, Real, Robot};
use embedded_hal::i2c::I2c;
use embedded_hal_bus::i2c::RefCellDevice;
use serde::{Deserialize, Serialize};
use std::cell::RefCell;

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

/// Settings of [`soak`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SoakSettings {
    /// Arm commands to give (default: `2000`).
    pub commands: usize,
    /// Command rate, Hz (default: `50`).
    pub rate: Real,
    /// Every `refuse_every`-th command is deliberately outside the limits, to show it is
    /// refused before the bus; 0 = never (default: `97`).
    pub refuse_every: usize,
    /// Faults to inject.
    pub faults: FaultSettings,
    /// Supervisor settings.
    pub arm: ArmSettings,
}

impl Default for SoakSettings {
    fn default() -> Self {
        Self {
            commands: 2000,
            rate: 50.0,
            refuse_every: 97,
            faults: FaultSettings::default(),
            arm: ArmSettings::default(),
        }
    }
}

/// What a soak run measured.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SoakReport {
    /// Arm commands given.
    pub commands: u64,
    /// Arm commands every module acknowledged.
    pub acknowledged: u64,
    /// Arm commands reported failed to the caller (including the refused ones).
    pub failed_reported: u64,
    /// Of those, refused before the bus (outside the tendon limits).
    pub refused_before_bus: u64,
    /// Module commands acknowledged by the host that the module never executed.
    pub lost: u64,
    /// Module commands the module executed more than once, or that the host never sent.
    pub duplicated: u64,
    /// Module commands (all registers) sent.
    pub module_commands: u64,
    /// Module commands reported failed although the module executed them (outcome unknown
    /// to the host, which said so).
    pub failed_but_executed: u64,
    /// Retries of the drivers.
    pub retries: u64,
    /// Acknowledgements that were duplicates (retry after a lost acknowledgement).
    pub duplicate_acks: u64,
    /// Latched faults cleared.
    pub faults_cleared: u64,
    /// Faults the bus injected.
    pub injected: FaultTally,
    /// The host's view: every module confirmed holding, or unreachable with its watchdog expired.
    pub safe_state: bool,
    /// The simulation's ground truth: every module holding, at rest, inside its limits.
    pub safe_state_verified: bool,
    /// How the final stop went.
    pub stop: StopReport,
    /// Simulation steps (1 ms) in which a motor drove a body against its limits (a stuck
    /// encoder runs its motor blind until the module notices), summed over modules.
    pub body_limit_steps: u64,
    /// Simulated duration, s.
    pub duration_s: Real,
}

/// The soak trajectory: every module sweeps length, bend and direction smoothly inside its
/// limits (60–90 % of the length range, up to 70 % of the bend limit).
pub fn soak_configuration(robot: &Robot, t: Real) -> Vec<ArcParams> {
    robot
        .sections()
        .iter()
        .enumerate()
        .map(|(i, sec)| {
            let w = 0.7 + 0.2 * i as Real;
            let f = 0.6 + 0.3 * (0.5 + 0.5 * (w * t).sin());
            let s = sec.length_min + f * (sec.length_max - sec.length_min);
            let theta = 0.7 * sec.bend_limit_at(s) * (0.5 + 0.5 * (0.5 * w * t + i as Real).sin());
            ArcParams::from_bend_angle(s, theta, 1.3 * t + 2.0 * i as Real)
        })
        .collect()
}

/// Drives a simulated arm (one module per section of `robot`) through [`soak_configuration`]
/// with faults injected, stops it, and accounts for every command against the modules' own
/// record of what they executed.
///
/// # Errors
/// [`HwError`] for invalid settings.
pub fn soak(
    robot: &Robot,
    hw: &ModuleHardware,
    sim: &SimSettings,
    settings: &SoakSettings,
) -> Result<SoakReport, HwError> {
    positive("rate", settings.rate)?;
    let bus = RefCell::new(
        SimBus::chain(robot.sections(), hw, sim)?.with_faults(settings.faults.clone())?,
    );
    let drivers = crate::sim::sim_drivers(&bus);
    let mut arm = Arm::new(robot.clone(), drivers, settings.arm.clone())?;
    let dt = 1.0 / settings.rate;
    let maps: Vec<_> = (0..robot.section_count())
        .filter_map(|i| robot.tendon_map(i).cloned())
        .collect();
    for k in 0..settings.commands {
        let t = k as Real * dt;
        let q = soak_configuration(robot, t);
        let mut tendons: Vec<[Real; 3]> = q.iter().zip(&maps).map(|(a, m)| m.lengths(a)).collect();
        if settings.refuse_every > 0 && k % settings.refuse_every == settings.refuse_every - 1 {
            // Beyond the longest length: must be refused before the bus.
            let sec = &robot.sections()[0];
            tendons[0] = [sec.length_max * 1.2; 3];
        }
        // The outcome is in the arm's counters and ledger, which the report accounts for.
        let _ = arm.command(&tendons);
        arm.recover();
        bus.borrow_mut().advance(dt);
    }
    let mut master = BusMaster::new(RefCellDevice::new(&bus)).with_retry(settings.arm.retry);
    let mut stop = arm.stop_all(&mut master);
    // Unreachable modules: wait out their watchdog (and a drop-off) and try once more.
    let settle = settings.arm.watchdog.max(settings.faults.drop_duration) + 0.1;
    bus.borrow_mut().advance(settle);
    if !stop.unreachable.is_empty() {
        let retry = arm.stop_all(&mut master);
        stop.unreachable = retry.unreachable;
        stop.stopped_individually.extend(retry.stopped_individually);
        stop.confirmed.retain(|i| !stop.unreachable.contains(i));
    }
    // Let the motors come to rest.
    bus.borrow_mut().advance(0.3);

    let b = bus.borrow();
    let mut lost = 0;
    let mut duplicated = 0;
    let mut failed_but_executed = 0;
    for (i, m) in b.modules().iter().enumerate() {
        let executed = m.executed();
        let mut j = 0;
        for e in arm.ledger().iter().filter(|e| e.module == i) {
            if j < executed.len() && executed[j] == e.seq {
                j += 1;
                if !e.acknowledged {
                    failed_but_executed += 1;
                }
                while j < executed.len() && executed[j] == e.seq {
                    duplicated += 1;
                    j += 1;
                }
            } else if e.acknowledged {
                lost += 1;
            }
        }
        duplicated += (executed.len() - j) as u64;
    }
    let (commands, acknowledged, failed, refused) = arm.counts();
    let retries = arm.modules().iter().map(|d| d.stats().retries).sum();
    let duplicate_acks = arm.modules().iter().map(|d| d.stats().duplicates).sum();
    // Unreachable modules have had no command for `settle` > watchdog: they hold on it.
    let safe_state = stop.unreachable.is_empty() || settle > settings.arm.watchdog;
    let safe_state_verified = b.modules().iter().all(|m| m.is_safe());
    Ok(SoakReport {
        commands,
        acknowledged,
        failed_reported: failed + refused,
        refused_before_bus: refused,
        lost,
        duplicated,
        module_commands: arm.ledger().len() as u64,
        failed_but_executed,
        retries,
        duplicate_acks,
        faults_cleared: arm.faults_cleared(),
        injected: b.tally(),
        safe_state,
        safe_state_verified,
        stop,
        body_limit_steps: b.modules().iter().map(|m| m.limit_steps()).sum(),
        duration_s: b.time(),
    })
}
