//! Section 3.3's solvers cold from straight on random reachable poses.

use super::COMMAND;
use crate::reproduce::report::{self, Options, Result, Section};
use cc_ik::{Cost, DlsSettings, IkStatus, IkTarget, Method, Space, SqpSettings};
use cc_kinematics::{Real, Robot};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::time::{Duration, Instant};

/// The experiment of [`cold_start`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ColdStartSettings {
    /// Number of random targets (default: `1000`).
    pub targets: usize,
    /// Seed of the targets (default: `1`).
    pub seed: u64,
    /// Identical solves per target, at least 1; its time is the fastest (default: `3`). The
    /// solvers are deterministic, so the repeats do the same work; the fastest keeps a
    /// preemption by another process on a shared machine out of the solver's own tail.
    pub repeats: usize,
}

impl Default for ColdStartSettings {
    fn default() -> Self {
        Self {
            targets: 1000,
            seed: 1,
            repeats: 3,
        }
    }
}

/// The tail goals of the cold solves, as ratios to the median solve time: the mean within
/// 1.5×, the 99th percentile within 4×, the maximum within 10×. Timings: checked by the
/// `ik_cold` example and printed (†) by [`cold_start`], never asserted in tests.
pub const COLD_TAIL_GOALS: (Real, Real, Real) = (1.5, 4.0, 10.0);

/// Position (m) and orientation (rad) errors below which a cold solve counts as a success:
/// 10× looser than the solvers' default tolerances.
pub const COLD_SUCCESS: (Real, Real) = (1e-6, 1e-5);

/// The success rate the study requires of every method and space: every target.
pub const COLD_REQUIRED_SUCCESS: Real = 1.0;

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
    /// Iterations of every solve.
    pub target_iterations: Vec<usize>,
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

    /// The `p`-quantile (0 to 1) of the solve times (nearest rank).
    pub fn time_quantile(&self, p: Real) -> Duration {
        let mut t = self.times.clone();
        t.sort();
        t[((t.len() - 1) as Real * p.clamp(0.0, 1.0)).round() as usize]
    }

    /// The mean solve time.
    pub fn mean_time(&self) -> Duration {
        self.times.iter().sum::<Duration>() / self.times.len().max(1) as u32
    }

    /// Mean, 99th percentile and maximum of the solve times over their median (the tail
    /// ratios of [`COLD_TAIL_GOALS`]).
    pub fn tail_ratios(&self) -> (Real, Real, Real) {
        let median = self
            .time_quantile(0.5)
            .as_secs_f64()
            .max(Real::MIN_POSITIVE);
        (
            self.mean_time().as_secs_f64() / median,
            self.time_quantile(0.99).as_secs_f64() / median,
            self.time_quantile(1.0).as_secs_f64() / median,
        )
    }

    /// The largest number of iterations of one solve.
    pub fn max_iterations(&self) -> usize {
        self.target_iterations.iter().copied().max().unwrap_or(0)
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
    /// Solves per target ([`ColdStartSettings::repeats`]).
    pub repeats: usize,
}

/// Solves every target from the straight, mid-length configuration with every method (the
/// default [`cc_ik::Seeding::Nearest`]: the robot's shared seed table, built before the
/// timed solves).
///
/// # Errors
/// A solver refuses its input, a configuration leaves the limits, or `repeats` is 0.
pub fn run_cold_start(settings: &ColdStartSettings) -> Result<ColdStart> {
    let robot = Robot::origami_arm();
    let targets = cold_start_targets(&robot, settings.targets, settings.seed)?;
    report::ensure(!targets.is_empty(), || "no targets".into())?;
    report::ensure(settings.repeats >= 1, || {
        "repeats must be at least 1".into()
    })?;
    cc_ik::SeedTable::shared(&robot);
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
            target_iterations: Vec::with_capacity(targets.len()),
            restarts: 0,
            times: Vec::with_capacity(targets.len()),
        };
        for (i, t) in targets.iter().enumerate() {
            let mut fastest = Duration::MAX;
            let mut sol = None;
            for _ in 0..settings.repeats {
                let t0 = Instant::now();
                let s = m.solve(&robot, t, &start, None)?;
                fastest = fastest.min(t0.elapsed());
                sol = Some(s);
            }
            let sol = sol.ok_or("no solve")?;
            run.times.push(fastest);
            run.iterations += sol.iterations;
            run.target_iterations.push(sol.iterations);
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
        repeats: settings.repeats,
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
         random in-limit configurations), each solved cold: the caller's start is the \
         straight, mid-length configuration, and the solvers begin at the nearest entry of \
         the robot's seed table (`cc_ik::SeedTable`, {} poses), with restarts from the next \
         entries and then fixed bent seeds as the counted fallback. Success: within {:.0e} m \
         and {:.0e} rad (10× the solvers' default tolerances). Each target's time is the \
         fastest of {} identical solves (the solvers are deterministic; the fastest keeps \
         other processes' preemptions out of the tail). The dissertation gives no cold-start \
         figures.",
        cc_ik::SeedTableSettings::default().entries,
        COLD_SUCCESS.0,
        COLD_SUCCESS.1,
        study.repeats
    ));
    let rows: Vec<Vec<String>> = study
        .runs
        .iter()
        .map(|run| {
            let mut statuses: Vec<&str> = run.misses.iter().map(|m| m.status.as_str()).collect();
            statuses.sort_unstable();
            statuses.dedup();
            let (mean, p99, max) = run.tail_ratios();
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
                run.max_iterations().to_string(),
                run.restarts.to_string(),
                report::timing(run.time_quantile(0.5)),
                report::timing(run.mean_time()),
                report::timing(run.time_quantile(0.99)),
                report::timing(run.time_quantile(1.0)),
                report::timing_ratio(mean),
                report::timing_ratio(p99),
                report::timing_ratio(max),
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
            "max iterations",
            "restarts used",
            "median time",
            "mean time",
            "p99 time",
            "max time",
            "mean/median",
            "p99/median",
            "max/median",
        ],
        &rows,
    );
    let (g_mean, g_p99, g_max) = COLD_TAIL_GOALS;
    section.line(format!(
        "Tail goals: mean within {g_mean}×, p99 within {g_p99}× and maximum within {g_max}× of \
         the median. The ratios are timings (†) like the times they come from: \
         `cargo run --release --example ik_cold` checks them on the machine it runs on, \
         `cargo bench --bench cc -- ik/cold_tail/` prints them from criterion's runs."
    ));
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
