//! The task-space loop of section 3.4 (Fig. 3.8) on the simulated arm: cc-ik's
//! [`TaskSpaceFeedback`] (IK feed-forward plus `K J⁺ e` from the measured tool pose) sends
//! tendon lengths through the [`Arm`] supervisor and the I2C drivers to simulated modules
//! whose true geometry differs from the model ([`SimSettings`]).

use crate::arm::{Arm, ArmError, ArmSettings};
use crate::error::HwError;
use crate::hardware::ModuleHardware;
use crate::sim::{SimBus, SimSettings};
use cc_ik::{DlsSettings, IkTarget, TaskSpaceFeedback, solve_dls};
use cc_kinematics::math::pose_distance;
use cc_kinematics::nalgebra::{Rotation3, Vector3};
use cc_kinematics::param::{non_negative, positive};
use cc_kinematics::{ExpCoords, Pose, Real, Robot};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};
use std::cell::RefCell;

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
    // Feed-forward: the model's IK along the path, warm-started.
    let mut q = robot.mid_straight();
    let mut ff = Vec::with_capacity(targets.len());
    for t in &targets {
        let sol = solve_dls(robot, t, &q, &DlsSettings::default()).map_err(|_| {
            HwError::InvalidParameter {
                name: "path",
                value: 0.0,
                reason: "the model's IK failed on a target",
            }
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
        let drivers = crate::sim::sim_drivers(&bus);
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
