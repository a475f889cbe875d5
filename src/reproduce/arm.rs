//! Section 3.4's arm on the simulated modules: the task-space feedback loop through the
//! supervisor and the I2C drivers, and the soak run that checks the supervisor's guarantees
//! under random bus faults.
//!
//! | study | dissertation | typed result |
//! | --- | --- | --- |
//! | [`task_space`] | Fig. 3.9: feedback cuts the error about 5× (position) and 2.5× (orientation) | [`task_space_study`] → [`TaskSpaceReport`] |
//! | [`fault_soak`] | (none: the dissertation's arm ran without fault injection) | [`soak_study`] → [`SoakReport`] |
//!
//! [`task_space_tracking`] runs cc-ik's [`TaskSpaceFeedback`] (IK feed-forward plus `K J⁺ e`
//! from the measured tool pose) and sends its tendon lengths through [`cc_hw::Arm`] and the
//! drivers to simulated modules whose true geometry differs from the model
//! ([`SimSettings`]). [`soak`] drives the arm through [`soak_configuration`] with faults
//! injected, stops it, and replays the supervisor's ledger against the modules' own record
//! of what they executed, so "lost" and "duplicated" are measured, not assumed.

use super::report::{self, Options, Section};
use cc_hw::arm::StopReport;
use cc_hw::embedded_hal_bus::i2c::RefCellDevice;
use cc_hw::{
    Arm, ArmError, ArmSettings, BusMaster, FaultSettings, FaultTally, HwError, ModuleHardware,
    SimBus, SimSettings, sim_drivers,
};
use cc_ik::{DlsSettings, IkTarget, TaskSpaceFeedback, solve_dls};
use cc_kinematics::math::pose_distance;
use cc_kinematics::nalgebra::{Rotation3, Vector3};
use cc_kinematics::param::{non_negative, positive};
use cc_kinematics::{ArcParams, ExpCoords, Pose, Real, Robot};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};
use std::cell::RefCell;

/// The command that reruns this module's studies.
const RERUN: &str = "cargo run --release --example reproduce -- arm";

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
    let drivers = sim_drivers(&bus);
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

/// Settings of [`task_space_tracking`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TaskSpaceSettings {
    /// Waypoints along the path (default: `30`).
    pub waypoints: usize,
    /// Control ticks per waypoint (default: `15`).
    pub ticks_per_waypoint: usize,
    /// Control rate, Hz (default: `50`).
    pub rate: Real,
    /// Time at the first waypoint, open loop, before the path starts (the arm starts homed,
    /// straight at full length), s (default: `3`).
    pub lead_in: Real,
    /// Feedback gain `K` (default: `0.3`).
    pub gain: Real,
    /// Motion-capture position noise, m (default: `1e-4`).
    pub position_noise: Real,
    /// Motion-capture orientation noise, rad (default: `1e-3`).
    pub orientation_noise: Real,
    /// Seed (default: `11`).
    pub seed: u64,
}

impl Default for TaskSpaceSettings {
    fn default() -> Self {
        Self {
            waypoints: 30,
            ticks_per_waypoint: 15,
            rate: 50.0,
            lead_in: 3.0,
            gain: 0.3,
            position_noise: 1e-4,
            orientation_noise: 1e-3,
            seed: 11,
        }
    }
}

/// Errors of one run, at the last tick of every waypoint.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TaskSpaceRun {
    /// RMS tool position error, m.
    pub rms_position_m: Real,
    /// RMS tool orientation error, rad.
    pub rms_orientation_rad: Real,
    /// Corrected commands outside the limits: replaced by the feed-forward, and the
    /// accumulated correction is reset.
    pub refused: usize,
    /// Position error at every waypoint, m.
    #[serde(skip)]
    pub position_errors: Vec<Real>,
}

/// Open and closed loop on the same path and plant.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TaskSpaceReport {
    /// IK feed-forward only.
    pub open_loop: TaskSpaceRun,
    /// Feed-forward plus task-space feedback.
    pub closed_loop: TaskSpaceRun,
}

/// Tracks a path of full-pose targets (the tool poses of configurations interpolated between
/// two in-limit configurations, so every target is reachable) open and closed loop.
///
/// # Errors
/// [`HwError`] for invalid settings, or when the model's IK does not converge on a target.
pub fn task_space_tracking(
    robot: &Robot,
    hw: &ModuleHardware,
    sim: &SimSettings,
    settings: &TaskSpaceSettings,
) -> Result<TaskSpaceReport, HwError> {
    positive("rate", settings.rate)?;
    positive("gain", settings.gain)?;
    non_negative("position_noise", settings.position_noise)?;
    non_negative("orientation_noise", settings.orientation_noise)?;
    non_negative("lead_in", settings.lead_in)?;
    let n = robot.section_count();
    let a = robot.configuration_from_unit(&vec![[0.4, 0.25, 0.1]; n])?;
    let b = robot.configuration_from_unit(&vec![[0.7, 0.45, 0.3]; n])?;
    let waypoints = settings.waypoints.max(2);
    let targets: Vec<IkTarget> = (0..waypoints)
        .map(|k| {
            let t = k as Real / (waypoints - 1) as Real;
            let q: Vec<ExpCoords> = a
                .iter()
                .zip(&b)
                .map(|(x, y)| {
                    let (x, y) = (x.to_exp(), y.to_exp());
                    ExpCoords::new(
                        x.length + t * (y.length - x.length),
                        x.u + t * (y.u - x.u),
                        x.v + t * (y.v - x.v),
                    )
                })
                .collect();
            robot.tip_pose(&q).map(IkTarget::pose)
        })
        .collect::<Result<_, _>>()?;
    // Feed-forward: the model's IK along the path, warm-started from the straight arm as in
    // the dissertation (`Seeding::Initial`: no jump to the nearest seed-table pose).
    let mut q = robot.mid_straight();
    let mut ff = Vec::with_capacity(targets.len());
    let ik = DlsSettings {
        seeding: cc_ik::Seeding::Initial,
        ..DlsSettings::default()
    };
    for t in &targets {
        let sol = solve_dls(robot, t, &q, &ik).map_err(|_| HwError::InvalidParameter {
            name: "path",
            value: 0.0,
            reason: "the model's IK failed on a target",
        })?;
        if !sol.converged() {
            return Err(HwError::InvalidParameter {
                name: "path",
                value: sol.position_error,
                reason: "the model's IK did not converge on a target",
            });
        }
        q = sol.config.iter().map(|c| c.to_exp()).collect();
        ff.push((q.clone(), sol.tendon_lengths));
    }
    let mut runs = Vec::new();
    for closed in [false, true] {
        let bus = RefCell::new(SimBus::chain(robot.sections(), hw, sim)?);
        let drivers = sim_drivers(&bus);
        let mut arm = Arm::new(robot.clone(), drivers, ArmSettings::default())?;
        let mut fb = TaskSpaceFeedback::new(settings.gain);
        let mut rng = StdRng::seed_from_u64(settings.seed);
        let dt = 1.0 / settings.rate;
        let mut refused = 0;
        let (mut pos, mut rot) = (Vec::new(), Vec::new());
        let truth = |bus: &RefCell<SimBus>| -> Result<Pose, HwError> {
            let q: Vec<ExpCoords> = bus
                .borrow()
                .modules()
                .iter()
                .map(|m| m.true_config())
                .collect();
            Ok(robot.tip_pose(&q)?)
        };
        // Lead-in: reach the first waypoint open loop.
        for _ in 0..(settings.lead_in / dt).round() as usize {
            let _ = arm.command(&ff[0].1);
            bus.borrow_mut().advance(dt);
        }
        for (t, (qk, lk)) in targets.iter().zip(&ff) {
            for _ in 0..settings.ticks_per_waypoint.max(1) {
                let mut measured = truth(&bus)?;
                let mut n3 = || Vector3::from_fn(|_, _| rng.sample::<Real, _>(StandardNormal));
                measured.translation.vector += n3() * settings.position_noise;
                let w = n3() * settings.orientation_noise;
                measured.rotation = Rotation3::new(w) * measured.rotation;
                let cmd = if closed {
                    fb.command(robot, qk, &measured, t)
                        .unwrap_or_else(|_| lk.clone())
                } else {
                    lk.clone()
                };
                // Module failures are counted by the arm's ledger; a refusal is handled here.
                if let Err(ArmError::Refused(_)) = arm.command(&cmd) {
                    refused += 1;
                    fb.reset();
                    // The feed-forward is the model's in-limit IK solution.
                    let _ = arm.command(lk);
                }
                bus.borrow_mut().advance(dt);
            }
            let (dp, dr) = pose_distance(&truth(&bus)?, &t.pose);
            pos.push(dp);
            rot.push(dr);
        }
        let rms =
            |v: &[Real]| (v.iter().map(|x| x * x).sum::<Real>() / v.len().max(1) as Real).sqrt();
        runs.push(TaskSpaceRun {
            rms_position_m: rms(&pos),
            rms_orientation_rad: rms(&rot),
            refused,
            position_errors: pos,
        });
    }
    let closed_loop = runs.pop().unwrap_or_else(|| unreachable!("two runs"));
    let open_loop = runs.pop().unwrap_or_else(|| unreachable!("two runs"));
    Ok(TaskSpaceReport {
        open_loop,
        closed_loop,
    })
}

/// Section 3.4's loop on the three-module arm of second-generation modules, default plant and
/// settings ([`TaskSpaceSettings::default`]).
///
/// # Errors
/// As [`task_space_tracking`].
pub fn task_space_study() -> Result<TaskSpaceReport, HwError> {
    task_space_tracking(
        &Robot::origami_arm(),
        &ModuleHardware::origami_gen2(),
        &SimSettings::default(),
        &TaskSpaceSettings::default(),
    )
}

/// The soak of `RESULTS.md`: the three-module arm, 3000 commands at 50 Hz, faults on 5 % of
/// the transfers and drop-offs and motor faults at 0.05 per second per module (seed 1).
///
/// # Errors
/// As [`soak`].
pub fn soak_study() -> Result<SoakReport, HwError> {
    soak(
        &Robot::origami_arm(),
        &ModuleHardware::origami_gen2(),
        &SimSettings::default(),
        &SoakSettings {
            commands: 3000,
            faults: FaultSettings::at_rate(0.05, 1),
            ..SoakSettings::default()
        },
    )
}

/// Fig. 3.9's claim on the simulated arm: RMS tool errors open and closed loop, beside the
/// dissertation's improvement factors.
///
/// # Errors
/// A failed run, or a claim that does not hold: feedback at least halves both RMS errors
/// and no corrected command is refused.
pub fn task_space(_opts: &Options) -> report::Result<Section> {
    let r = task_space_study()?;
    let (o, c) = (&r.open_loop, &r.closed_loop);
    let s = TaskSpaceSettings::default();
    let mut sec = Section::new(
        "Task-space feedback through the drivers (section 3.4)",
        RERUN,
    );
    sec.line(format!(
        "Three second-generation modules on the simulated bus, {} full-pose targets along a \
         path, {} ticks each at {} Hz after a {} s lead-in; cc-ik's IK feed-forward plus \
         K J⁺ e (K = {}) from a tool pose measured with {} mm / {} mrad noise, through the \
         arm supervisor and the I2C drivers; errors at the last tick of every target.",
        s.waypoints,
        s.ticks_per_waypoint,
        s.rate,
        s.lead_in,
        s.gain,
        s.position_noise * 1e3,
        s.orientation_noise * 1e3
    ));
    sec.table(
        &[
            "RMS error",
            "open loop",
            "closed loop",
            "ratio",
            "dissertation's ratio",
        ],
        &[
            vec![
                "position".into(),
                format!("{:.2} mm", o.rms_position_m * 1e3),
                format!("{:.2} mm", c.rms_position_m * 1e3),
                format!("{:.1}×", o.rms_position_m / c.rms_position_m),
                "about 5×".into(),
            ],
            vec![
                "orientation".into(),
                format!("{:.2}°", o.rms_orientation_rad.to_degrees()),
                format!("{:.2}°", c.rms_orientation_rad.to_degrees()),
                format!("{:.1}×", o.rms_orientation_rad / c.rms_orientation_rad),
                "about 2.5×".into(),
            ],
        ],
    );
    report::ensure(
        c.rms_position_m < 0.5 * o.rms_position_m
            && c.rms_orientation_rad < 0.5 * o.rms_orientation_rad,
        || format!("feedback does not halve the errors: {r:?}"),
    )?;
    report::ensure(c.refused == 0, || {
        format!("{} corrected commands were refused", c.refused)
    })?;
    Ok(sec)
}

/// The supervisor under random bus faults: every command acknowledged or reported, none lost
/// or executed twice, the arm safe at the end.
///
/// # Errors
/// A failed run, or a claim that does not hold: no command lost or duplicated, every command
/// acknowledged or reported, the safe state confirmed by the host and by the simulation.
pub fn fault_soak(_opts: &Options) -> report::Result<Section> {
    let r = soak_study()?;
    let t = r.injected;
    let mut sec = Section::new("Soak under bus faults", RERUN);
    sec.line(
        "Three second-generation modules on the simulated bus, 3000 arm commands at 50 Hz \
         along a smooth in-limit trajectory (every 97th deliberately out of limits), 5 % of the \
         transfers faulty (NACK, corrupted request or response, timeout after delivery), \
         drop-offs and motor faults at 0.05 per second per module; the ledger is replayed \
         against what each module executed. The dissertation ran no such test.",
    );
    let n = |x: u64| x.to_string();
    sec.table(
        &["measure", "count"],
        &[
            vec!["arm commands".into(), n(r.commands)],
            vec!["acknowledged by every module".into(), n(r.acknowledged)],
            vec![
                "failed and reported (refused before the bus)".into(),
                format!("{} ({})", r.failed_reported, r.refused_before_bus),
            ],
            vec!["lost".into(), n(r.lost)],
            vec!["executed twice".into(), n(r.duplicated)],
            vec![
                "transient faults injected".into(),
                n(t.nack + t.corrupted_request + t.timeout + t.corrupted_response),
            ],
            vec![
                "drop-offs / stuck encoders / stalled motors".into(),
                format!("{} / {} / {}", t.dropped, t.stuck_encoder, t.stalled_motor),
            ],
            vec!["driver retries".into(), n(r.retries)],
            vec!["duplicate acknowledgements".into(), n(r.duplicate_acks)],
            vec!["faults cleared".into(), n(r.faults_cleared)],
            vec![
                "safe at the end (host / simulation)".into(),
                format!("{} / {}", r.safe_state, r.safe_state_verified),
            ],
        ],
    );
    report::ensure(r.lost == 0 && r.duplicated == 0, || {
        format!("{} lost, {} duplicated", r.lost, r.duplicated)
    })?;
    report::ensure(r.acknowledged + r.failed_reported == r.commands, || {
        format!("unaccounted commands: {r:?}")
    })?;
    report::ensure(r.safe_state && r.safe_state_verified, || {
        format!("not safe at the end: {r:?}")
    })?;
    Ok(sec)
}

/// Every study of this module, in order: [`task_space`], [`fault_soak`].
///
/// # Errors
/// The first study that fails.
pub fn sections(opts: &Options) -> report::Result<Vec<Section>> {
    Ok(vec![task_space(opts)?, fault_soak(opts)?])
}
