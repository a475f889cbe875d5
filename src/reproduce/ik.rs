//! Chapter 3.3–3.4's inverse kinematics reproduced: the comparison of Figs. 3.5–3.6 on a
//! pick-and-place trajectory, the task-space feedback of Figs. 3.8–3.9, and cold solves of
//! random reachable poses.
//!
//! * [`pick_and_place`]: the tip keeps its plate level (identity orientation) while it
//!   approaches an object, picks it up, carries it and places it, as in Fig. 3.7; every IK
//!   method of section 3.3 solves the same warm-started trajectory. Smoothness (the
//!   dissertation's jerkiness), convergence and time per step, and every tendon length over
//!   time (Fig. 3.6).
//! * [`feedback`]: the task-space loop of Fig. 3.8 ([`cc_ik::TaskSpaceFeedback`]) against a
//!   simulated plant with model error ([`cc_ik::SimulatedPlant`]) and a noisy motion capture:
//!   the tip follows a straight line with its plate level, open loop (IK feed-forward only)
//!   and closed loop, as in Fig. 3.9(a).
//! * [`cold_start`]: section 3.3's solvers from the straight configuration on 1000 random
//!   reachable poses: success rates, how the misses end, iterations and solve times. (The
//!   `ik_cold` example runs it and adds the `k` crate's rigid-chain IK, too slow for here.)
//!
//! Rerun with `cargo run --release --example reproduce -- ik`.

use super::report::{self, Options, Result, Section};
use crate::plot::{Panel, line_panels};
use cc_ik::{
    Cost, DlsSettings, IkStatus, IkTarget, Method, SimulatedPlant, Space, SqpSettings,
    TaskSpaceFeedback, Trajectory, solve_dls, solve_trajectory,
};
use cc_kinematics::math::pose_distance;
use cc_kinematics::nalgebra::{Rotation3, Translation3, Vector3};
use cc_kinematics::{ExpCoords, Pose, Real, Robot};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rand_distr::StandardNormal;
use std::time::{Duration, Instant};

/// The rerun command of this module's sections.
const COMMAND: &str = "cargo run --release --example reproduce -- ik";

/// Waypoints (m) of the pick-and-place tip path, orientation level throughout: above the
/// object, down to it, up, across, down to the drop, up.
pub const PICK_AND_PLACE_WAYPOINTS: [[Real; 3]; 7] = [
    [0.00, 0.00, 0.42],
    [0.10, 0.00, 0.38],
    [0.10, 0.00, 0.33],
    [0.10, 0.00, 0.38],
    [-0.04, 0.10, 0.38],
    [-0.04, 0.10, 0.33],
    [-0.04, 0.10, 0.38],
];

/// Trajectory steps per leg between two waypoints.
pub const PICK_AND_PLACE_STEPS_PER_LEG: usize = 25;

/// The pick-and-place targets: the waypoints joined by straight legs of
/// [`PICK_AND_PLACE_STEPS_PER_LEG`] steps, level tip (151 targets).
pub fn pick_and_place_targets() -> Vec<IkTarget> {
    let w = PICK_AND_PLACE_WAYPOINTS;
    let mut out = Vec::new();
    for leg in w.windows(2) {
        for k in 0..PICK_AND_PLACE_STEPS_PER_LEG {
            let t = k as Real / PICK_AND_PLACE_STEPS_PER_LEG as Real;
            let p: Vec<Real> = (0..3)
                .map(|i| leg[0][i] + t * (leg[1][i] - leg[0][i]))
                .collect();
            out.push(IkTarget::pose(Pose::translation(p[0], p[1], p[2])));
        }
    }
    let last = w[w.len() - 1];
    out.push(IkTarget::pose(Pose::translation(last[0], last[1], last[2])));
    out
}

/// The section 3.3 methods of the comparison, with the dissertation's time per step (Fig.
/// 3.5(d), MATLAB `fmincon`) where it gives one.
pub fn pick_and_place_methods() -> Vec<(&'static str, Method, Option<&'static str>)> {
    // "Bad damping": a singular region and damping so large that every step is heavily
    // damped, the dissertation's unstable/slow gradient-descent case.
    let bad = DlsSettings {
        singular_region: 5.0,
        damping_max: 2.0,
        max_iterations: 400,
        ..DlsSettings::default()
    };
    vec![
        (
            "DLS, good damping (eq. 3.5 defaults)",
            Method::Dls(DlsSettings::default()),
            Some("0.042 s"),
        ),
        ("DLS, bad damping", Method::Dls(bad), Some("0.565 s")),
        (
            "Cost 1: pose error",
            Method::Constrained(SqpSettings::with_cost(Cost::PoseError)),
            None,
        ),
        (
            "Cost 2: min curvature",
            Method::Constrained(SqpSettings::with_cost(Cost::MinCurvature)),
            Some("0.052 s"),
        ),
        (
            "Cost 3: min step",
            Method::Constrained(SqpSettings::with_cost(Cost::MinStep)),
            Some("≈ 0.052 s"),
        ),
    ]
}

/// One method's run of [`pick_and_place`].
#[derive(Clone, Debug, PartialEq)]
pub struct TrajectoryRun {
    /// The method's name in the table.
    pub method: &'static str,
    /// The dissertation's time per step, if it gives one.
    pub dissertation_step_time: Option<&'static str>,
    /// The trajectory (steps, jerkiness; `step_times_us` the fastest of the timing runs).
    pub trajectory: Trajectory,
}

impl TrajectoryRun {
    /// Steps that converged.
    pub fn converged(&self) -> usize {
        self.trajectory
            .steps
            .iter()
            .filter(|s| s.converged())
            .count()
    }

    /// Largest tip position error over the steps, m.
    pub fn max_position_error(&self) -> Real {
        self.trajectory
            .steps
            .iter()
            .map(|s| s.position_error)
            .fold(0.0, Real::max)
    }

    /// Largest tip orientation error over the steps, rad.
    pub fn max_orientation_error(&self) -> Real {
        self.trajectory
            .steps
            .iter()
            .map(|s| s.orientation_error)
            .fold(0.0, Real::max)
    }

    /// Mean solver iterations per step (restarts included).
    pub fn mean_iterations(&self) -> Real {
        let steps = &self.trajectory.steps;
        steps.iter().map(|s| s.iterations).sum::<usize>() as Real / steps.len() as Real
    }

    /// Median wall-clock time per step.
    pub fn median_step_time(&self) -> Duration {
        let mut t = self.trajectory.step_times_us.clone();
        t.sort_by(Real::total_cmp);
        Duration::from_secs_f64(t[t.len() / 2] * 1e-6)
    }

    /// Mean wall-clock time per step.
    pub fn mean_step_time(&self) -> Duration {
        let t = &self.trajectory.step_times_us;
        Duration::from_secs_f64(t.iter().sum::<Real>() / t.len() as Real * 1e-6)
    }
}

/// What [`pick_and_place`] measured.
#[derive(Clone, Debug, PartialEq)]
pub struct PickAndPlace {
    /// The robot (the default `origami-arm`).
    pub robot: Robot,
    /// One run per method, in [`pick_and_place_methods`] order.
    pub runs: Vec<TrajectoryRun>,
}

/// Solves the pick-and-place trajectory with every method. Every method starts at the same
/// solution of the first waypoint, so that jerkiness measures the trajectory, not the move
/// from the straight start to it. Each trajectory is solved `timing_runs` times (at least
/// once) and keeps the fastest time per step; the solutions are the same every time.
pub fn run_pick_and_place(timing_runs: usize) -> Result<PickAndPlace> {
    let robot = Robot::origami_arm();
    let targets = pick_and_place_targets();
    let first = cc_ik::solve_dls(
        &robot,
        &targets[0],
        &robot.mid_straight(),
        &DlsSettings::default(),
    )?;
    report::ensure(first.converged(), || "first waypoint unreachable".into())?;
    let start: Vec<ExpCoords> = first.config.iter().map(|a| a.to_exp()).collect();
    let mut runs = Vec::new();
    for (method, m, diss) in pick_and_place_methods() {
        let mut best = solve_trajectory(&robot, &targets, &start, &m)?;
        for _ in 1..timing_runs {
            let again = solve_trajectory(&robot, &targets, &start, &m)?;
            report::ensure(again.steps == best.steps, || {
                format!("{method}: a second run gave other solutions")
            })?;
            for (x, y) in best.step_times_us.iter_mut().zip(&again.step_times_us) {
                *x = x.min(*y);
            }
        }
        runs.push(TrajectoryRun {
            method,
            dissertation_step_time: diss,
            trajectory: best,
        });
    }
    Ok(PickAndPlace { robot, runs })
}

/// Jerkiness differences below this (m) are within what the pose tolerance leaves free: 151
/// steps × 9 tendons × 2 × 1e-7 m (the default position tolerance), 0.27 mm.
pub const SAME_PATH_JERKINESS: Real = 151.0 * 9.0 * 2.0 * 1e-7;

/// Figs. 3.5–3.6: every section 3.3 IK method on the pick-and-place trajectory of the default
/// arm (151 level-tip poses, warm-started), timed over three runs; see
/// [`pick_and_place_section`].
///
/// # Errors
/// A solve fails, a claim does not hold, or the picture cannot be written.
pub fn pick_and_place(opts: &Options) -> Result<Section> {
    pick_and_place_section(&run_pick_and_place(3)?, opts)
}

/// The section of [`pick_and_place`] for a run: converged steps, jerkiness, iterations, time
/// per step and worst errors beside the dissertation's times; tendon lengths over time per
/// method (`ik_pick_and_place_tendons.svg`, Fig. 3.6). Checks that every step of every method
/// is inside the limits, that every method but the badly damped DLS converges at every step,
/// and the smoothness and effort statements it prints.
///
/// # Errors
/// A claim does not hold, or the picture cannot be written.
pub fn pick_and_place_section(study: &PickAndPlace, opts: &Options) -> Result<Section> {
    let robot = &study.robot;
    for run in &study.runs {
        for s in &run.trajectory.steps {
            robot.check_limits(&s.config)?;
        }
        if !run.method.contains("bad") {
            report::ensure(run.converged() == run.trajectory.steps.len(), || {
                format!("{}: not every step converged", run.method)
            })?;
        }
    }
    let run = |name: &str| {
        study
            .runs
            .iter()
            .find(|r| r.method.starts_with(name))
            .ok_or_else(|| format!("no {name} run"))
    };
    let (good, bad, curvature) = (run("DLS, good")?, run("DLS, bad")?, run("Cost 2")?);
    let reference = good.trajectory.jerkiness;
    for r in &study.runs {
        let same = (r.trajectory.jerkiness - reference).abs() <= SAME_PATH_JERKINESS;
        // Every method but Cost 2 on DLS's path; Cost 2 off it.
        let expected = !std::ptr::eq(r, curvature);
        report::ensure(same == expected, || {
            format!(
                "{}: jerkiness {:.6} m against DLS's {reference:.6} m",
                r.method, r.trajectory.jerkiness
            )
        })?;
    }
    report::ensure(curvature.trajectory.jerkiness > reference, || {
        "Cost 2 is not rougher than DLS".into()
    })?;
    let effort = bad.mean_iterations() / good.mean_iterations();
    report::ensure(effort > 10.0, || {
        format!("bad damping takes only {effort:.1}x the iterations")
    })?;
    let mut section = Section::new(
        "Pick-and-place with every IK method (Figs. 3.5–3.6)",
        COMMAND,
    );
    section.line(format!(
        "Default arm (three second-generation modules), {} level-tip poses along the \
         pick-and-place path of Fig. 3.7, each step warm-started from the previous solution; \
         every method starts at the same solution of the first pose. Jerkiness is the \
         dissertation's: the sum of absolute tendon-length changes between steps. Times are \
         the fastest of three runs; the dissertation's are MATLAB `fmincon`, Fig. 3.5(d).",
        study.runs[0].trajectory.steps.len()
    ));
    let rows: Vec<Vec<String>> = study
        .runs
        .iter()
        .map(|run| {
            vec![
                run.method.to_string(),
                format!("{}/{}", run.converged(), run.trajectory.steps.len()),
                format!("{:.4}", run.trajectory.jerkiness),
                format!("{:.1}", run.mean_iterations()),
                report::timing(run.median_step_time()),
                report::timing(run.mean_step_time()),
                format!("{:.1e}", run.max_position_error()),
                format!("{:.1e}", run.max_orientation_error()),
                run.dissertation_step_time.unwrap_or("–").to_string(),
            ]
        })
        .collect();
    section.table(
        &[
            "method",
            "converged steps",
            "jerkiness [m]",
            "iterations/step",
            "median time/step",
            "mean time/step",
            "max position error [m]",
            "max orientation error [rad]",
            "dissertation time/step",
        ],
        &rows,
    );
    section.line(format!(
        "The dissertation found DLS with good damping the smoothest, Cost 3 slightly behind \
         it and ahead of Costs 1 and 2, and DLS with bad damping unstable and slowest. Here \
         both DLS, Cost 1 (which keeps a converged DLS answer) and Cost 3 follow the same \
         tendon path: their jerkiness agrees to within {:.2} mm, what the 1e-7 m position \
         tolerance leaves free over 151 steps × 9 tendons. Cost 2, which minimises \
         curvature instead, is {:.0} % rougher. Bad damping does not go unstable (each step \
         backtracks to a decrease) but takes {effort:.0}× the iterations.",
        SAME_PATH_JERKINESS * 1e3,
        100.0 * (curvature.trajectory.jerkiness / reference - 1.0),
    ));
    if let Some(path) = opts.plot_path("ik_pick_and_place_tendons.svg")? {
        let panels: Vec<Panel> = study
            .runs
            .iter()
            .map(|run| tendon_panel(run, robot.section_count()))
            .collect();
        line_panels(&path, (1500, 900), 3, &panels)?;
        section.plot("ik_pick_and_place_tendons.svg");
    }
    Ok(section)
}

/// Every tendon length (mm) over the steps of one run: one panel of Fig. 3.6.
fn tendon_panel(run: &TrajectoryRun, sections: usize) -> Panel {
    let mut series = Vec::new();
    for sec in 0..sections {
        for tendon in 0..3 {
            let pts = run
                .trajectory
                .steps
                .iter()
                .enumerate()
                .map(|(k, s)| (k as Real, s.tendon_lengths[sec][tendon] * 1e3))
                .collect();
            series.push((format!("module {} l{}", sec + 1, tendon + 1), pts));
        }
    }
    Panel {
        title: run.method.to_string(),
        x_label: "step".into(),
        y_label: "tendon length [mm]".into(),
        series,
    }
}

/// The experiment of [`feedback`]: plant, path, loop and motion-capture noise.
#[derive(Clone, Debug, PartialEq)]
pub struct FeedbackSettings {
    /// Factors on the model's tendon radius, per module, that the plant really has
    /// (fabrication variation; default: `[1.08, 0.95, 1.04]`).
    pub radius_factors: Vec<Real>,
    /// Added by the plant to every commanded tendon length, m (an error in the minimum
    /// length `L₀` of eq. 2.1; default: `0.003`).
    pub tendon_offset: Real,
    /// Waypoints of the straight line (default: `60`).
    pub waypoints: usize,
    /// Start and end of the line, world frame, m (default: `(−0.06, 0.04, 0.38)` to
    /// `(0.08, 0.04, 0.38)`), tip plate level throughout.
    pub line: ([Real; 3], [Real; 3]),
    /// Control ticks per waypoint (default: `8`).
    pub ticks_per_waypoint: usize,
    /// Feedback gain `K` (default: `0.5`).
    pub gain: Real,
    /// Standard deviation of the motion capture's position noise per axis, m (default:
    /// `1e-4`).
    pub position_noise: Real,
    /// Standard deviation of its rotation noise per axis (rotation vector), rad (default:
    /// `1e-3`).
    pub rotation_noise: Real,
    /// Seed of the noise; both loops see the same sequence (default: `42`).
    pub seed: u64,
}

impl Default for FeedbackSettings {
    fn default() -> Self {
        Self {
            radius_factors: vec![1.08, 0.95, 1.04],
            tendon_offset: 0.003,
            waypoints: 60,
            line: ([-0.06, 0.04, 0.38], [0.08, 0.04, 0.38]),
            ticks_per_waypoint: 8,
            gain: 0.5,
            position_noise: 1e-4,
            rotation_noise: 1e-3,
            seed: 42,
        }
    }
}

/// One loop of [`feedback`]: the true tip errors at every control tick.
#[derive(Clone, Debug, PartialEq)]
pub struct LoopRun {
    /// Tip position error at every tick, m.
    pub position_errors: Vec<Real>,
    /// Tip orientation error at every tick, rad.
    pub orientation_errors: Vec<Real>,
    /// Ticks of the first waypoint, left out of the RMS (the closed loop settles there).
    pub settling_ticks: usize,
}

impl LoopRun {
    fn rms(v: &[Real], skip: usize) -> Real {
        let tail = &v[skip.min(v.len())..];
        (tail.iter().map(|e| e * e).sum::<Real>() / tail.len().max(1) as Real).sqrt()
    }

    /// RMS position error after the first waypoint's ticks, m.
    pub fn rms_position(&self) -> Real {
        Self::rms(&self.position_errors, self.settling_ticks)
    }

    /// RMS orientation error after the first waypoint's ticks, rad.
    pub fn rms_orientation(&self) -> Real {
        Self::rms(&self.orientation_errors, self.settling_ticks)
    }
}

/// What [`feedback`] measured: the same path open and closed loop.
#[derive(Clone, Debug, PartialEq)]
pub struct FeedbackStudy {
    /// Feed-forward only.
    pub open: LoopRun,
    /// Feed-forward plus `K J⁺ e` from the measured pose.
    pub closed: LoopRun,
}

impl FeedbackStudy {
    /// Open-loop over closed-loop RMS position error.
    pub fn position_reduction(&self) -> Real {
        self.open.rms_position() / self.closed.rms_position()
    }

    /// Open-loop over closed-loop RMS orientation error.
    pub fn orientation_reduction(&self) -> Real {
        self.open.rms_orientation() / self.closed.rms_orientation()
    }
}

/// The dissertation's reductions with feedback on the real robot (section 3.4: "about 5-fold
/// for the position and 2.5-fold for orientation").
pub const DISSERTATION_REDUCTION: (Real, Real) = (5.0, 2.5);

/// Runs the feedback experiment: the model's IK along the line (warm-started damped least
/// squares) as feed-forward, then the plant driven open loop and closed loop for
/// `ticks_per_waypoint` ticks per waypoint, the closed loop fed the noisy measured pose.
///
/// # Errors
/// Settings that do not fit the arm, an IK or plant failure.
pub fn run_feedback(settings: &FeedbackSettings) -> Result<FeedbackStudy> {
    let model = Robot::origami_arm();
    let mut truth = model.description().clone();
    report::ensure(
        settings.radius_factors.len() == truth.sections.len(),
        || {
            format!(
                "{} radius factors for {} modules",
                settings.radius_factors.len(),
                truth.sections.len()
            )
        },
    )?;
    report::ensure(
        settings.waypoints >= 2 && settings.ticks_per_waypoint >= 1,
        || "at least two waypoints and one tick per waypoint".into(),
    )?;
    for (s, f) in truth.sections.iter_mut().zip(&settings.radius_factors) {
        s.tendon_radius *= f;
    }
    let plant = SimulatedPlant {
        robot: Robot::new(truth)?,
        tendon_offset: settings.tendon_offset,
    };
    let (a, b) = settings.line;
    let targets: Vec<IkTarget> = (0..settings.waypoints)
        .map(|k| {
            let t = k as Real / (settings.waypoints - 1) as Real;
            let p = |i: usize| a[i] + t * (b[i] - a[i]);
            IkTarget::pose(Pose::from_parts(
                Translation3::new(p(0), p(1), p(2)),
                Rotation3::identity(),
            ))
        })
        .collect();
    // Feed-forward: the model's IK along the line, warm-started.
    let mut q = model.mid_straight();
    let mut ff = Vec::with_capacity(targets.len());
    for t in &targets {
        let sol = solve_dls(&model, t, &q, &DlsSettings::default())?;
        report::ensure(sol.converged(), || "feed-forward IK failed".into())?;
        q = sol.config.iter().map(|a| a.to_exp()).collect();
        ff.push((q.clone(), sol.tendon_lengths));
    }
    let run = |closed: bool| -> Result<LoopRun> {
        let mut rng = StdRng::seed_from_u64(settings.seed);
        let mut noise = |sigma: Real| {
            let mut n = || rng.sample::<Real, _>(StandardNormal) * sigma;
            Vector3::new(n(), n(), n())
        };
        let mut fb = TaskSpaceFeedback::new(settings.gain);
        let (mut pos, mut rot) = (Vec::new(), Vec::new());
        let mut measured = plant.measure(&ff[0].1)?;
        for (t, (qk, lk)) in targets.iter().zip(&ff) {
            for _ in 0..settings.ticks_per_waypoint {
                let cmd = if closed {
                    fb.command(&model, qk, &measured, t)?
                } else {
                    lk.clone()
                };
                let actual = plant.measure(&cmd)?;
                let (ep, er) = pose_distance(&actual, &t.pose);
                pos.push(ep);
                rot.push(er);
                // What the motion capture reports.
                let n_p = noise(settings.position_noise);
                let n_r = noise(settings.rotation_noise);
                measured = Pose::from_parts(
                    (actual.translation.vector + n_p).into(),
                    Rotation3::new(n_r) * actual.rotation,
                );
            }
        }
        Ok(LoopRun {
            position_errors: pos,
            orientation_errors: rot,
            settling_ticks: settings.ticks_per_waypoint,
        })
    };
    Ok(FeedbackStudy {
        open: run(false)?,
        closed: run(true)?,
    })
}

/// Fig. 3.9: task-space feedback on the default arm against a plant with model error
/// ([`FeedbackSettings::default`]); see [`feedback_section`].
///
/// # Errors
/// The experiment fails, a claim does not hold, or the picture cannot be written.
pub fn feedback(opts: &Options) -> Result<Section> {
    let settings = FeedbackSettings::default();
    feedback_section(&run_feedback(&settings)?, &settings, opts)
}

/// The section of [`feedback`] for a run: RMS position and orientation errors open and closed
/// loop and their ratio beside the dissertation's, and both loops' errors over the ticks
/// (`ik_feedback_errors.svg`). Checks that feedback cuts both errors at least as much as on
/// the dissertation's robot.
///
/// # Errors
/// A claim does not hold, or the picture cannot be written.
pub fn feedback_section(
    study: &FeedbackStudy,
    settings: &FeedbackSettings,
    opts: &Options,
) -> Result<Section> {
    let (diss_p, diss_r) = DISSERTATION_REDUCTION;
    let (red_p, red_r) = (study.position_reduction(), study.orientation_reduction());
    report::ensure(red_p >= diss_p && red_r >= diss_r, || {
        format!("feedback cuts the errors {red_p:.1}x and {red_r:.1}x, below {diss_p}x / {diss_r}x")
    })?;
    let mut section = Section::new("Task-space feedback (Fig. 3.9)", COMMAND);
    let percent = |f: &[Real]| {
        f.iter()
            .map(|x| format!("{:+.0}", 100.0 * (x - 1.0)))
            .collect::<Vec<_>>()
            .join("/")
    };
    section.line(format!(
        "Default arm, the tip along a straight line with its plate level ({} waypoints × {} \
         control ticks). The plant's tendon radii are {} % off the model's per module and every \
         tendon is {} mm longer than commanded; the motion capture adds Gaussian noise of {} mm \
         and {} mrad per axis (seed {}). Closed loop: IK feed-forward plus the incremental `K J⁺ \
         e` of Fig. 3.8, K = {}. RMS over the ticks after the first waypoint.",
        settings.waypoints,
        settings.ticks_per_waypoint,
        percent(&settings.radius_factors),
        settings.tendon_offset * 1e3,
        settings.position_noise * 1e3,
        settings.rotation_noise * 1e3,
        settings.seed,
        settings.gain,
    ));
    section.table(
        &[
            "loop",
            "RMS position error [mm]",
            "RMS orientation error [deg]",
        ],
        &[
            vec![
                "open (feed-forward only)".into(),
                format!("{:.3}", study.open.rms_position() * 1e3),
                format!("{:.3}", study.open.rms_orientation().to_degrees()),
            ],
            vec![
                format!("closed (K = {})", settings.gain),
                format!("{:.3}", study.closed.rms_position() * 1e3),
                format!("{:.3}", study.closed.rms_orientation().to_degrees()),
            ],
            vec![
                "reduction".into(),
                format!("{red_p:.1}×"),
                format!("{red_r:.1}×"),
            ],
            vec![
                "reduction, dissertation (real robot)".into(),
                format!("about {diss_p}×"),
                format!("about {diss_r}×"),
            ],
        ],
    );
    section.line(format!(
        "Feedback cuts the errors at least as much as on the dissertation's robot: {red_p:.1}× \
         and {red_r:.1}× here, in simulation."
    ));
    if let Some(path) = opts.plot_path("ik_feedback_errors.svg")? {
        let series = |run: &LoopRun, name: &str, orientation: bool| {
            let v = if orientation {
                &run.orientation_errors
            } else {
                &run.position_errors
            };
            let scale = if orientation {
                Real::to_degrees(1.0)
            } else {
                1e3
            };
            (
                name.to_string(),
                v.iter()
                    .enumerate()
                    .map(|(k, e)| (k as Real, e * scale))
                    .collect::<Vec<_>>(),
            )
        };
        let panel = |title: &str, unit: &str, orientation: bool| Panel {
            title: title.into(),
            x_label: "control tick".into(),
            y_label: unit.into(),
            series: vec![
                series(&study.open, "open loop", orientation),
                series(&study.closed, "closed loop", orientation),
            ],
        };
        line_panels(
            &path,
            (1200, 420),
            2,
            &[
                panel("tip position error", "error [mm]", false),
                panel("tip orientation error", "error [deg]", true),
            ],
        )?;
        section.plot("ik_feedback_errors.svg");
    }
    Ok(section)
}

/// The experiment of [`cold_start`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ColdStartSettings {
    /// Number of random targets (default: `1000`).
    pub targets: usize,
    /// Seed of the targets (default: `1`).
    pub seed: u64,
}

impl Default for ColdStartSettings {
    fn default() -> Self {
        Self {
            targets: 1000,
            seed: 1,
        }
    }
}

/// Position (m) and orientation (rad) errors below which a cold solve counts as a success:
/// 10× looser than the solvers' default tolerances.
pub const COLD_SUCCESS: (Real, Real) = (1e-6, 1e-5);

/// The success rate the study requires of every method and space: at least 99.5 %.
pub const COLD_REQUIRED_SUCCESS: Real = 0.995;

/// `count` full-pose targets for `robot`: the forward kinematics of random in-limit
/// configurations (uniform in `s`, `θ`, `φ` per section, [`Robot::configuration_from_unit`]),
/// seeded.
///
/// # Errors
/// Only if the robot's own limits are inconsistent.
pub fn cold_start_targets(robot: &Robot, count: usize, seed: u64) -> Result<Vec<IkTarget>> {
    let mut rng = StdRng::seed_from_u64(seed);
    (0..count)
        .map(|_| {
            let unit: Vec<[Real; 3]> = (0..robot.section_count()).map(|_| rng.random()).collect();
            Ok(IkTarget::pose(
                robot.tip_pose(&robot.configuration_from_unit(&unit)?)?,
            ))
        })
        .collect()
}

/// The methods of [`cold_start`], in table order: damped least squares and the three costs,
/// in tendon space and in arc space.
pub fn cold_start_methods() -> Vec<(&'static str, Space, Method)> {
    let mut methods = Vec::new();
    for space in [Space::Tendon, Space::Arc] {
        let dls = DlsSettings {
            space,
            ..DlsSettings::default()
        };
        methods.push(("dls", space, Method::Dls(dls)));
        for (name, cost) in [
            ("pose-error", Cost::PoseError),
            ("min-curvature", Cost::MinCurvature),
            ("min-step", Cost::MinStep),
        ] {
            methods.push((
                name,
                space,
                Method::Constrained(SqpSettings {
                    cost,
                    reach: dls.into(),
                    ..SqpSettings::default()
                }),
            ));
        }
    }
    methods
}

/// A target that a method missed: where the solve ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ColdMiss {
    /// Index of the target.
    pub target: usize,
    /// The status it returned.
    pub status: IkStatus,
    /// Position error, m.
    pub position_error: Real,
    /// Orientation error, rad.
    pub orientation_error: Real,
    /// Whether some section of the returned configuration is at its bend limit (to 1e-9 rad).
    pub at_bend_limit: bool,
    /// Restarts the solve used.
    pub restarts: usize,
}

/// One method's cold solves.
#[derive(Clone, Debug, PartialEq)]
pub struct ColdRun {
    /// The method's name (`dls`, `pose-error`, `min-curvature`, `min-step`).
    pub method: &'static str,
    /// Its iteration space.
    pub space: Space,
    /// Targets solved within [`COLD_SUCCESS`].
    pub successes: usize,
    /// The others.
    pub misses: Vec<ColdMiss>,
    /// Iterations over all targets.
    pub iterations: usize,
    /// Restarts over all targets.
    pub restarts: usize,
    /// Wall-clock time of every solve.
    pub times: Vec<Duration>,
}

impl ColdRun {
    /// Fraction of the targets solved.
    pub fn success_rate(&self) -> Real {
        self.successes as Real / self.times.len() as Real
    }

    /// The `p`-quantile (0 to 1) of the solve times.
    pub fn time_quantile(&self, p: Real) -> Duration {
        let mut t = self.times.clone();
        t.sort();
        t[((t.len() - 1) as Real * p.clamp(0.0, 1.0)).round() as usize]
    }
}

/// What [`cold_start`] measured.
#[derive(Clone, Debug, PartialEq)]
pub struct ColdStart {
    /// The robot (the default `origami-arm`).
    pub robot: Robot,
    /// The targets.
    pub targets: Vec<IkTarget>,
    /// One run per method and space, in [`cold_start_methods`] order.
    pub runs: Vec<ColdRun>,
}

/// Solves every target from the straight, mid-length configuration with every method.
///
/// # Errors
/// A solver refuses its input, or a configuration leaves the limits.
pub fn run_cold_start(settings: &ColdStartSettings) -> Result<ColdStart> {
    let robot = Robot::origami_arm();
    let targets = cold_start_targets(&robot, settings.targets, settings.seed)?;
    report::ensure(!targets.is_empty(), || "no targets".into())?;
    let start = robot.mid_straight();
    let (tol_p, tol_o) = COLD_SUCCESS;
    let mut runs = Vec::new();
    for (method, space, m) in cold_start_methods() {
        let mut run = ColdRun {
            method,
            space,
            successes: 0,
            misses: Vec::new(),
            iterations: 0,
            restarts: 0,
            times: Vec::with_capacity(targets.len()),
        };
        for (i, t) in targets.iter().enumerate() {
            let t0 = Instant::now();
            let sol = m.solve(&robot, t, &start, None)?;
            run.times.push(t0.elapsed());
            run.iterations += sol.iterations;
            run.restarts += sol.restarts;
            robot.check_limits(&sol.config)?;
            if sol.position_error < tol_p && sol.orientation_error < tol_o {
                run.successes += 1;
            } else {
                let at_bend_limit = robot
                    .sections()
                    .iter()
                    .zip(&sol.config)
                    .any(|(sec, a)| a.bend_angle().abs() >= sec.bend_limit_at(a.length) - 1e-9);
                run.misses.push(ColdMiss {
                    target: i,
                    status: sol.status,
                    position_error: sol.position_error,
                    orientation_error: sol.orientation_error,
                    at_bend_limit,
                    restarts: sol.restarts,
                });
            }
        }
        runs.push(run);
    }
    Ok(ColdStart {
        robot,
        targets,
        runs,
    })
}

/// Section 3.3's solvers cold from straight on 1000 random reachable poses of the default arm
/// ([`ColdStartSettings::default`]); see [`cold_start_section`].
///
/// # Errors
/// A solve fails, a claim does not hold.
pub fn cold_start(opts: &Options) -> Result<Section> {
    cold_start_section(&run_cold_start(&ColdStartSettings::default())?, opts)
}

/// The section of [`cold_start`] for a run: success rate at 1e-6 m / 1e-5 rad, the statuses
/// of the misses, iterations and restarts, and solve-time percentiles, per method and space.
/// Checks that every method and space succeeds on at least 99.5 % of the targets, that no
/// miss is reported as converged, that within a space every method misses the same targets,
/// and that every miss ends against a bend limit.
///
/// # Errors
/// A claim does not hold.
pub fn cold_start_section(study: &ColdStart, _opts: &Options) -> Result<Section> {
    let count = study.targets.len();
    for run in &study.runs {
        report::ensure(run.success_rate() >= COLD_REQUIRED_SUCCESS, || {
            format!(
                "{} {:?}: {:.1} % success",
                run.method,
                run.space,
                100.0 * run.success_rate()
            )
        })?;
        for miss in &run.misses {
            report::ensure(miss.status != IkStatus::Converged, || {
                format!(
                    "{} {:?}: target {} missed but converged",
                    run.method, run.space, miss.target
                )
            })?;
            report::ensure(miss.at_bend_limit, || {
                format!(
                    "{} {:?}: the miss of target {} is not at a bend limit",
                    run.method, run.space, miss.target
                )
            })?;
            report::ensure(miss.restarts == DlsSettings::default().restarts, || {
                format!(
                    "{} {:?}: target {} missed after {} restarts",
                    run.method, run.space, miss.target, miss.restarts
                )
            })?;
        }
    }
    let missed = |run: &ColdRun| run.misses.iter().map(|m| m.target).collect::<Vec<_>>();
    let mut summary = Vec::new();
    for space in [Space::Tendon, Space::Arc] {
        let runs: Vec<&ColdRun> = study.runs.iter().filter(|r| r.space == space).collect();
        let first = runs.first().map(|r| missed(r)).unwrap_or_default();
        report::ensure(runs.iter().all(|r| missed(r) == first), || {
            format!("{space:?}: the methods miss different targets")
        })?;
        summary.push(format!(
            "{} in {} space ({})",
            first.len(),
            space_name(space),
            first
                .iter()
                .map(|t| format!("#{t}"))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    let distances: Vec<Real> = study
        .runs
        .iter()
        .flat_map(|r| r.misses.iter().map(|m| m.position_error))
        .collect();
    let mut section = Section::new("Cold solves from straight (section 3.3)", COMMAND);
    section.line(format!(
        "Default arm, {count} random reachable full poses (the forward kinematics of uniform \
         random in-limit configurations), each solved from the straight, mid-length \
         configuration. Success: within {:.0e} m and {:.0e} rad (10× the solvers' default \
         tolerances). The dissertation gives no cold-start figures.",
        COLD_SUCCESS.0, COLD_SUCCESS.1
    ));
    let rows: Vec<Vec<String>> = study
        .runs
        .iter()
        .map(|run| {
            let mut statuses: Vec<&str> = run.misses.iter().map(|m| m.status.as_str()).collect();
            statuses.sort_unstable();
            statuses.dedup();
            vec![
                run.method.to_string(),
                space_name(run.space).to_string(),
                format!("{:.1} %", 100.0 * run.success_rate()),
                if statuses.is_empty() {
                    "–".into()
                } else {
                    statuses.join(", ")
                },
                format!("{:.1}", run.iterations as Real / count as Real),
                run.restarts.to_string(),
                report::timing(run.time_quantile(0.5)),
                report::timing(run.time_quantile(0.9)),
                report::timing(run.time_quantile(1.0)),
            ]
        })
        .collect();
    section.table(
        &[
            "method",
            "space",
            "success",
            "misses end as",
            "iterations/target",
            "restarts used",
            "median time",
            "p90 time",
            "max time",
        ],
        &rows,
    );
    if distances.is_empty() {
        section.line("No method misses a target.");
    } else {
        section.line(format!(
            "Every method misses the same targets: {}. They end {:.2}–{:.2} m away, in local \
             minima pressed against a bend limit, after all {} restarts.",
            summary.join("; "),
            distances.iter().copied().fold(Real::INFINITY, Real::min),
            distances.iter().copied().fold(0.0, Real::max),
            DlsSettings::default().restarts
        ));
    }
    Ok(section)
}

fn space_name(space: Space) -> &'static str {
    match space {
        Space::Tendon => "tendon",
        Space::Arc => "arc",
    }
}

/// Every study of this module, in order.
///
/// # Errors
/// The first study that fails.
pub fn sections(opts: &Options) -> Result<Vec<Section>> {
    Ok(vec![
        pick_and_place(opts)?,
        feedback(opts)?,
        cold_start(opts)?,
    ])
}
