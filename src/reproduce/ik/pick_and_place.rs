//! Figs. 3.5–3.6: every section 3.3 IK method on a pick-and-place trajectory.

use super::COMMAND;
use crate::plot::{Panel, line_panels};
use crate::reproduce::report::{self, Options, Result, Section};
use cc_ik::{Cost, DlsSettings, IkTarget, Method, SqpSettings, Trajectory, solve_trajectory};
use cc_kinematics::{ExpCoords, Pose, Real, Robot};
use std::time::Duration;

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
    // damped, the dissertation's unstable/slow gradient-descent case (eq. 3.5 as printed,
    // the damping not fading near the target).
    let bad = DlsSettings {
        singular_region: 5.0,
        damping_max: 2.0,
        damping_error_scale: 1e-30,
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
