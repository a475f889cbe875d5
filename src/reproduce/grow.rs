//! Grow-to-shape (section 3.5, Figs. 3.11–3.12) and growing through walls and a maze
//! (section 3.6, Fig. 3.13), in simulation.
//!
//! The planners are [`cc_planning::plan_growth`]'s (full optimisation, the eq. 3.10 heuristic
//! and selective optimisation); the scenes are [`cc_planning::scenes::ScenePreset`]'s. This
//! module holds the experiments: the "inverted S" of section 3.5
//! (`S = 0.16 m`, `K = 4.9087 1/m`, `Φ = 0, π, π`) with every planner, the sweeps of
//! Fig. 3.12a–b, and the runs through the scenes of Fig. 3.13.
//!
//! The study arm of the inverted S is the default arm ([`Robot::origami_arm`], three gen-2
//! modules) without connector offsets (the dissertation's simulation has none), with
//! `curvature_max = 8 1/m` so that very short modules stay valid; the segment-length sweep
//! lets the modules grow to 0.40 m. The scenes use the default arm itself (10 mm connectors).
//!
//! Rerun: `cargo run --release --example reproduce -- grow`.

use super::report::{Options, Result, Section, ensure, timing};
use crate::plot;
use cc_kinematics::{ArcParams, Pose, Real, Robot};
use cc_planning::collision::Scene;
use cc_planning::scenes::{ScenePreset, plan_in_scene};
use cc_planning::{DesiredPath, GrowPlan, GrowSettings, PathSegment, PlanError, Planner};
use std::f64::consts::PI;
use std::time::Duration;

/// The command that reruns these studies.
pub const COMMAND: &str = "cargo run --release --example reproduce -- grow";

/// Fig. 3.12: the full optimisation's tip error in the dissertation's simulation, m
/// ("about 0.0041 mm").
pub const FIG_3_12_FULL_TIP_ERROR: Real = 0.0041e-3;

/// Fig. 3.12c: selective optimisation's error relative to the heuristic's ("about 50 % lower
/// error").
pub const FIG_3_12C_SELECTIVE_OVER_HEURISTIC: Real = 0.5;

/// Fig. 3.12d: how much faster selective optimisation is than full optimisation ("about
/// 12-fold").
pub const FIG_3_12D_SELECTIVE_SPEEDUP: Real = 12.0;

/// Fig. 3.12b: decrease of the heuristic's tip error as the segments grow longer, m
/// ("about 2.06 mm decrease").
pub const FIG_3_12B_DECREASE: Real = 2.06e-3;

/// Fig. 3.11: largest tip error of the hardware experiment, m ("maximum tip error of 34 mm in
/// X axis"; both methods, five trials).
pub const FIG_3_11_HARDWARE_TIP_ERROR: Real = 34e-3;

/// The segment length and curvature of the inverted S (section 3.5), m and 1/m.
pub const INVERTED_S: (Real, Real) = (0.16, 4.9087);

/// Minimum module lengths of the Fig. 3.12a sweep, m.
pub const MIN_LENGTHS: [Real; 6] = [0.08, 0.06, 0.04, 0.02, 0.01, 0.005];

/// Segment lengths of the Fig. 3.12b sweep, m.
pub const SEGMENT_LENGTHS: [Real; 5] = [0.16, 0.20, 0.25, 0.30, 0.33];

/// Growth steps of every run (the compressed arm to its final shape).
pub const STEPS: usize = 100;

/// Steps of the base insertion stage before growth, in the scenes.
pub const INSERTION_STEPS: usize = 20;

/// A tip error below this is solver precision, m (the exact tip penalty of the full
/// optimisation puts the tip on the path; printed as "< 1e-6 mm").
pub const SOLVER_PRECISION: Real = 1e-9;

/// The three planners, in the order of the tables.
pub const PLANNERS: [Planner; 3] = [Planner::Full, Planner::Heuristic, Planner::Selective];

/// The study arm (module docs): no connectors, `curvature_max = 8 1/m`, modules from
/// `length_min` to `length_max`.
///
/// # Errors
/// The lengths do not make a valid module.
pub fn study_arm(length_min: Real, length_max: Real) -> Result<Robot> {
    let mut d = Robot::origami_arm().description().clone();
    for s in &mut d.sections {
        s.connector = Pose::identity();
        s.length_min = length_min;
        s.length_max = length_max;
        s.curvature_max = Some(8.0);
    }
    Ok(Robot::new(d)?)
}

/// The inverted S with segments of length `segment` (m): `K = 4.9087 1/m`, `Φ = 0, π, π`.
pub fn inverted_s_path(segment: Real) -> Vec<PathSegment> {
    [0.0, PI, PI]
        .iter()
        .map(|&direction| PathSegment {
            length: segment,
            curvature: INVERTED_S.1,
            direction,
        })
        .collect()
}

/// One growth of `robot` along the inverted S of segment length `segment` with `planner`.
///
/// # Errors
/// The path or the plan is refused (see [`cc_planning::plan_growth`]).
pub fn grow(robot: &Robot, segment: Real, planner: Planner) -> Result<GrowPlan> {
    let path = DesiredPath::new(inverted_s_path(segment), robot)?;
    Ok(cc_planning::plan_growth(
        robot,
        &path,
        &GrowSettings {
            planner,
            steps: STEPS,
            ..GrowSettings::default()
        },
    )?)
}

/// A planner's name in the tables.
pub fn planner_name(p: Planner) -> &'static str {
    match p {
        Planner::Full => "full optimisation (eq. 3.9)",
        Planner::Heuristic => "heuristic (eq. 3.10)",
        Planner::Selective => "selective optimisation",
    }
}

/// A length in mm with `decimals` decimals.
fn mm(x: Real, decimals: usize) -> String {
    format!("{:.decimals$} mm", x * 1e3)
}

/// A tip error in mm: "< 1e-6 mm" at solver precision, else with `decimals` decimals.
fn tip_mm(x: Real, decimals: usize) -> String {
    if x < SOLVER_PRECISION {
        "< 1e-6 mm".into()
    } else {
        mm(x, decimals)
    }
}

/// Every twentieth configuration of a plan (growth snapshots, as in Fig. 3.11).
fn snapshots(plan: &GrowPlan) -> Vec<Vec<ArcParams>> {
    plan.steps
        .iter()
        .step_by(20)
        .map(|s| s.config.clone())
        .collect()
}

/// One planner's growth along the inverted S.
#[derive(Clone, Debug)]
pub struct PlannerRun {
    /// Which planner.
    pub planner: Planner,
    /// Largest distance of the backbone from the path over the growth, m.
    pub max_path_error: Real,
    /// Largest distance of the tip from the path over the growth, m.
    pub max_tip_error: Real,
    /// Mean planner time per step (machine-dependent).
    pub time_per_step: Duration,
}

impl PlannerRun {
    fn of(planner: Planner, plan: &GrowPlan) -> Self {
        Self {
            planner,
            max_path_error: plan.max_path_error,
            max_tip_error: plan.max_tip_error,
            time_per_step: Duration::from_secs_f64(plan.solve_time_us_per_step * 1e-6),
        }
    }
}

/// The three planners on the inverted S (Figs. 3.11, 3.12c–d).
#[derive(Clone, Debug)]
pub struct InvertedS {
    /// One run per planner, in [`PLANNERS`] order.
    pub runs: Vec<PlannerRun>,
    /// Snapshots of the full optimisation's growth.
    pub snapshots: Vec<Vec<ArcParams>>,
    /// The study arm (modules from 0.08 m).
    pub robot: Robot,
}

impl InvertedS {
    /// Grows the study arm (modules from 0.08 to 0.18 m) along the inverted S with every
    /// planner.
    ///
    /// # Errors
    /// A plan is refused.
    pub fn run() -> Result<Self> {
        let robot = study_arm(0.08, 0.18)?;
        let mut runs = Vec::new();
        let mut snaps = Vec::new();
        for planner in PLANNERS {
            let plan = grow(&robot, INVERTED_S.0, planner)?;
            if planner == Planner::Full {
                snaps = snapshots(&plan);
            }
            runs.push(PlannerRun::of(planner, &plan));
        }
        Ok(Self {
            runs,
            snapshots: snaps,
            robot,
        })
    }

    /// The run of `planner`.
    pub fn of(&self, planner: Planner) -> &PlannerRun {
        let i = PLANNERS.iter().position(|&p| p == planner).unwrap_or(0);
        &self.runs[i]
    }

    /// Checks the claims, renders the section and draws the snapshots.
    ///
    /// # Errors
    /// A claim does not hold, or the picture cannot be written.
    pub fn section(&self, opts: &Options) -> Result<Section> {
        let (full, heur, sel) = (
            self.of(Planner::Full),
            self.of(Planner::Heuristic),
            self.of(Planner::Selective),
        );
        ensure(full.max_tip_error < SOLVER_PRECISION, || {
            format!(
                "full optimisation: tip error {} m, not at solver precision",
                full.max_tip_error
            )
        })?;
        ensure(
            full.max_tip_error < sel.max_tip_error && sel.max_tip_error < heur.max_tip_error,
            || "tip errors are not ordered full < selective < heuristic".into(),
        )?;
        ensure(
            full.max_path_error < sel.max_path_error && sel.max_path_error < heur.max_path_error,
            || "path errors are not ordered full < selective < heuristic".into(),
        )?;
        ensure(
            sel.max_tip_error <= FIG_3_12C_SELECTIVE_OVER_HEURISTIC * heur.max_tip_error,
            || "selective optimisation is not at least 50 % below the heuristic".into(),
        )?;
        let mut s = Section::new(
            "Grow-to-shape on the inverted S (Figs. 3.11, 3.12c–d)",
            COMMAND,
        );
        s.line(format!(
            "Three modules growing base-first from 0.08 m along `S = {} m`, `K = {} 1/m`, \
             `Φ = 0, π, π`, in {STEPS} steps (section 3.5; no connector offsets, as in the \
             dissertation's simulation).",
            INVERTED_S.0, INVERTED_S.1
        ));
        let dissertation = |p: Planner| match p {
            Planner::Full => format!(
                "tip error about {:.4} mm; the slowest",
                FIG_3_12_FULL_TIP_ERROR * 1e3
            ),
            Planner::Heuristic => "the largest error; the fastest".into(),
            Planner::Selective => format!(
                "about {:.0} % below the heuristic's error; about {FIG_3_12D_SELECTIVE_SPEEDUP}× \
                 faster than full optimisation",
                100.0 * (1.0 - FIG_3_12C_SELECTIVE_OVER_HEURISTIC)
            ),
        };
        let rows: Vec<Vec<String>> = self
            .runs
            .iter()
            .map(|r| {
                vec![
                    planner_name(r.planner).into(),
                    mm(r.max_path_error, 2),
                    tip_mm(r.max_tip_error, 2),
                    timing(r.time_per_step),
                    dissertation(r.planner),
                ]
            })
            .collect();
        s.table(
            &[
                "planner",
                "max path error",
                "max tip error",
                "time per step",
                "dissertation (simulation)",
            ],
            &rows,
        );
        s.line(format!(
            "Full optimisation puts the tip on the path to solver precision (its tip term is an \
             exact penalty, see `cc_planning::grow`), below the dissertation's {:.4} mm; \
             selective optimisation's tip error is {:.0} % below the heuristic's (dissertation: \
             about 50 %). The hardware runs of Fig. 3.11 reached {:.0} mm of tip error, which a \
             simulation does not reproduce.",
            FIG_3_12_FULL_TIP_ERROR * 1e3,
            100.0 * (1.0 - sel.max_tip_error / heur.max_tip_error),
            FIG_3_11_HARDWARE_TIP_ERROR * 1e3
        ));
        let name = "grow_inverted_s.svg";
        if let Some(path) = opts.plot_path(name)? {
            plot::backbone_views(&self.robot, &self.snapshots, &path, (1200, 420))?;
        }
        s.plot(name);
        Ok(s)
    }
}

/// The three planners on the inverted S (Figs. 3.11, 3.12c–d): [`InvertedS`].
///
/// # Errors
/// A plan is refused or a claim does not hold.
pub fn inverted_s(opts: &Options) -> Result<Section> {
    InvertedS::run()?.section(opts)
}

/// The heuristic's and the full optimisation's tip errors at one minimum module length.
#[derive(Clone, Copy, Debug)]
pub struct MinLengthPoint {
    /// Minimum module length, m.
    pub length_min: Real,
    /// Heuristic, largest tip error, m.
    pub heuristic: Real,
    /// Full optimisation, largest tip error, m.
    pub full: Real,
}

/// Fig. 3.12a: the tip error as the minimum module length shrinks.
#[derive(Clone, Debug)]
pub struct MinLengthSweep {
    /// One point per length of [`MIN_LENGTHS`].
    pub points: Vec<MinLengthPoint>,
}

impl MinLengthSweep {
    /// Grows the inverted S with modules from each length of [`MIN_LENGTHS`] (to 0.18 m).
    ///
    /// # Errors
    /// A plan is refused.
    pub fn run() -> Result<Self> {
        let points = MIN_LENGTHS
            .iter()
            .map(|&length_min| {
                let robot = study_arm(length_min, 0.18)?;
                Ok(MinLengthPoint {
                    length_min,
                    heuristic: grow(&robot, INVERTED_S.0, Planner::Heuristic)?.max_tip_error,
                    full: grow(&robot, INVERTED_S.0, Planner::Full)?.max_tip_error,
                })
            })
            .collect::<Result<_>>()?;
        Ok(Self { points })
    }

    /// Checks the claims, renders the section and draws the curve.
    ///
    /// # Errors
    /// A claim does not hold, or the picture cannot be written.
    pub fn section(&self, opts: &Options) -> Result<Section> {
        for w in self.points.windows(2) {
            ensure(w[1].heuristic < w[0].heuristic, || {
                format!(
                    "the heuristic's tip error does not fall from {} m to {} m modules",
                    w[0].length_min, w[1].length_min
                )
            })?;
            // A halved length: the transition's error is a bend over the module's length,
            // so it falls as length_min², by about four.
            if (w[0].length_min / w[1].length_min - 2.0).abs() < 1e-9 {
                let ratio = w[0].heuristic / w[1].heuristic;
                ensure((3.0..=5.0).contains(&ratio), || {
                    format!(
                        "halving the minimum length from {} m divides the tip error by \
                         {ratio}, not about 4",
                        w[0].length_min
                    )
                })?;
            }
        }
        for p in &self.points {
            ensure(p.full < SOLVER_PRECISION, || {
                format!(
                    "full optimisation with {} m modules: tip error {} m",
                    p.length_min, p.full
                )
            })?;
        }
        let mut s = Section::new("Grow-to-shape with shorter modules (Fig. 3.12a)", COMMAND);
        s.line(
            "The inverted S with modules compressed to shorter minimum lengths (to 0.18 m), \
             largest tip error over the growth.",
        );
        let rows: Vec<Vec<String>> = self
            .points
            .iter()
            .map(|p| {
                vec![
                    format!("{} m", p.length_min),
                    tip_mm(p.heuristic, 4),
                    tip_mm(p.full, 4),
                ]
            })
            .collect();
        s.table(&["minimum length", "heuristic", "full optimisation"], &rows);
        s.line(format!(
            "As in Fig. 3.12a the heuristic's error falls with the minimum length and approaches \
             the optimisation's (dissertation: about {:.4} mm). It falls as the square of the \
             length (each halving divides it by 3 to 5): a module at its minimum length makes \
             the transition between segments, and the tip error of a wrong bend over a length \
             `l` grows as `l²`.",
            FIG_3_12_FULL_TIP_ERROR * 1e3
        ));
        let curve = |f: fn(&MinLengthPoint) -> Real| {
            self.points
                .iter()
                .map(|p| (p.length_min * 1e3, f(p) * 1e3))
                .collect()
        };
        let panel = plot::Panel {
            title: "largest tip error vs minimum module length (Fig. 3.12a)".into(),
            x_label: "minimum length [mm]".into(),
            y_label: "tip error [mm]".into(),
            series: vec![
                ("heuristic".into(), curve(|p| p.heuristic)),
                ("full optimisation".into(), curve(|p| p.full)),
            ],
        };
        draw_panel(opts, &mut s, "grow_min_length.svg", panel)?;
        Ok(s)
    }
}

/// Draws one line chart (when `opts.plots` is set) and lists it in the section.
fn draw_panel(opts: &Options, s: &mut Section, name: &str, panel: plot::Panel) -> Result<()> {
    if let Some(path) = opts.plot_path(name)? {
        plot::line_panels(&path, (700, 420), 1, &[panel])?;
    }
    s.plot(name);
    Ok(())
}

/// Fig. 3.12a: [`MinLengthSweep`].
///
/// # Errors
/// A plan is refused or a claim does not hold.
pub fn min_length_sweep(opts: &Options) -> Result<Section> {
    MinLengthSweep::run()?.section(opts)
}

/// The three planners' tip errors at one segment length.
#[derive(Clone, Copy, Debug)]
pub struct SegmentPoint {
    /// Segment length `S`, m.
    pub segment: Real,
    /// Heuristic, largest tip error, m.
    pub heuristic: Real,
    /// Selective optimisation, largest tip error, m.
    pub selective: Real,
    /// Full optimisation, largest tip error, m.
    pub full: Real,
}

/// Fig. 3.12b: the tip error as the segments grow longer.
#[derive(Clone, Debug)]
pub struct SegmentSweep {
    /// One point per length of [`SEGMENT_LENGTHS`].
    pub points: Vec<SegmentPoint>,
}

impl SegmentSweep {
    /// Grows inverted S paths with each segment length of [`SEGMENT_LENGTHS`], modules from
    /// 0.08 to 0.40 m.
    ///
    /// # Errors
    /// A plan is refused.
    pub fn run() -> Result<Self> {
        let robot = study_arm(0.08, 0.40)?;
        let points = SEGMENT_LENGTHS
            .iter()
            .map(|&segment| {
                let tip = |p| grow(&robot, segment, p).map(|plan| plan.max_tip_error);
                Ok(SegmentPoint {
                    segment,
                    heuristic: tip(Planner::Heuristic)?,
                    selective: tip(Planner::Selective)?,
                    full: tip(Planner::Full)?,
                })
            })
            .collect::<Result<_>>()?;
        Ok(Self { points })
    }

    /// The spread (largest minus smallest) of the heuristic's tip error over the sweep, m.
    pub fn heuristic_spread(&self) -> Real {
        spread(self.points.iter().map(|p| p.heuristic))
    }

    /// The spread of selective optimisation's tip error over the sweep, m.
    pub fn selective_spread(&self) -> Real {
        spread(self.points.iter().map(|p| p.selective))
    }

    /// Checks the claims, renders the section and draws the curves.
    ///
    /// # Errors
    /// A claim does not hold, or the picture cannot be written.
    pub fn section(&self, opts: &Options) -> Result<Section> {
        // The error depends on the minimum length, not on S (module docs of the sweep
        // above): longer segments must not lower it by anything like the dissertation's
        // 2.06 mm. 1 mm is half of that.
        ensure(self.heuristic_spread() < 1e-3, || {
            format!(
                "the heuristic's tip error varies by {} m over the segment lengths",
                self.heuristic_spread()
            )
        })?;
        ensure(self.selective_spread() < 1e-3, || {
            format!(
                "selective optimisation's tip error varies by {} m over the segment lengths",
                self.selective_spread()
            )
        })?;
        for p in &self.points {
            ensure(p.full < p.selective && p.selective < p.heuristic, || {
                format!(
                    "S = {} m: tip errors not ordered full < selective < heuristic",
                    p.segment
                )
            })?;
        }
        let mut s = Section::new("Grow-to-shape with longer segments (Fig. 3.12b)", COMMAND);
        s.line(
            "Inverted S paths with longer segments, modules from 0.08 m (growing to 0.40 m), \
             largest tip error over the growth.",
        );
        let rows: Vec<Vec<String>> = self
            .points
            .iter()
            .map(|p| {
                vec![
                    format!("{} m", p.segment),
                    mm(p.heuristic, 4),
                    mm(p.selective, 4),
                    mm(p.full, 4),
                ]
            })
            .collect();
        s.table(
            &[
                "segment length S",
                "heuristic",
                "selective",
                "full optimisation",
            ],
            &rows,
        );
        s.line(format!(
            "The dissertation reports a decrease of about {:.2} mm for longer segments. Here the \
             heuristic's error varies by at most {} (selective: {}): with \
             base-first growth a module at its minimum length makes every transition, so the \
             error depends on the minimum length, not on `S`; the dissertation's text does not \
             explain its decrease.",
            FIG_3_12B_DECREASE * 1e3,
            mm(self.heuristic_spread(), 4),
            mm(self.selective_spread(), 4)
        ));
        let curve = |f: fn(&SegmentPoint) -> Real| {
            self.points
                .iter()
                .map(|p| (p.segment, f(p) * 1e3))
                .collect()
        };
        let panel = plot::Panel {
            title: "largest tip error vs segment length (Fig. 3.12b)".into(),
            x_label: "segment length S [m]".into(),
            y_label: "tip error [mm]".into(),
            series: vec![
                ("heuristic".into(), curve(|p| p.heuristic)),
                ("selective".into(), curve(|p| p.selective)),
                ("full optimisation".into(), curve(|p| p.full)),
            ],
        };
        draw_panel(opts, &mut s, "grow_segment_length.svg", panel)?;
        Ok(s)
    }
}

fn spread(v: impl Iterator<Item = Real> + Clone) -> Real {
    let hi = v.clone().fold(Real::NEG_INFINITY, Real::max);
    let lo = v.fold(Real::INFINITY, Real::min);
    hi - lo
}

/// Fig. 3.12b: [`SegmentSweep`].
///
/// # Errors
/// A plan is refused or a claim does not hold.
pub fn segment_sweep(opts: &Options) -> Result<Section> {
    SegmentSweep::run()?.section(opts)
}

/// One planner's growth through one scene.
#[derive(Clone, Debug)]
pub struct SceneRun {
    /// The scene's name.
    pub scene: &'static str,
    /// Which planner.
    pub planner: Planner,
    /// Smallest robot–obstacle distance over the growth, m.
    pub min_clearance: Real,
    /// Largest distance of the backbone from the path, m.
    pub max_path_error: Real,
    /// Largest distance of the tip from the path, m.
    pub max_tip_error: Real,
    /// Snapshots of the growth.
    pub snapshots: Vec<Vec<ArcParams>>,
}

/// Fig. 3.13: the default arm grows through a wall with a hole, two walls and a maze.
#[derive(Clone, Debug)]
pub struct Walls {
    /// Full optimisation and the heuristic in every scene of [`ScenePreset::all`].
    pub runs: Vec<SceneRun>,
    /// The refusal of the plan through a wall moved 6 cm sideways.
    pub misplaced: PlanError,
    /// The arm.
    pub robot: Robot,
}

impl Walls {
    /// Plans every scene with full optimisation and the heuristic (insertion in
    /// [`INSERTION_STEPS`], growth in [`STEPS`]), and the misplaced wall with full
    /// optimisation.
    ///
    /// # Errors
    /// A plan through a preset scene is refused, or the misplaced wall is not.
    pub fn run() -> Result<Self> {
        let robot = Robot::origami_arm();
        let settings = |planner, insertion| GrowSettings {
            planner,
            steps: STEPS,
            insertion,
            insertion_steps: INSERTION_STEPS,
            ..GrowSettings::default()
        };
        let mut runs = Vec::new();
        for preset in ScenePreset::all(&robot)? {
            let path = DesiredPath::new(preset.segments.clone(), &robot)?;
            let scene = Scene::new(preset.obstacles.clone())?;
            for planner in [Planner::Full, Planner::Heuristic] {
                let run =
                    plan_in_scene(&robot, &path, &settings(planner, preset.insertion), &scene)?;
                runs.push(SceneRun {
                    scene: preset.name,
                    planner,
                    min_clearance: run.min_clearance,
                    max_path_error: run.plan.max_path_error,
                    max_tip_error: run.plan.max_tip_error,
                    snapshots: snapshots(&run.plan),
                });
            }
        }
        let mut preset = ScenePreset::wall_with_hole(&robot)?;
        preset.obstacles[0].pose.translation.vector.x += 0.06;
        let path = DesiredPath::new(preset.segments.clone(), &robot)?;
        let misplaced = match plan_in_scene(
            &robot,
            &path,
            &settings(Planner::Full, preset.insertion),
            &Scene::new(preset.obstacles)?,
        ) {
            Err(e) => e,
            Ok(run) => {
                return Err(format!(
                    "the misplaced wall was not refused (clearance {} m)",
                    run.min_clearance
                )
                .into());
            }
        };
        Ok(Self {
            runs,
            misplaced,
            robot,
        })
    }

    /// Checks the claims, renders the section and draws the full optimisation's growth in
    /// every scene.
    ///
    /// # Errors
    /// A claim does not hold, or a picture cannot be written.
    pub fn section(&self, opts: &Options) -> Result<Section> {
        for r in &self.runs {
            ensure(r.min_clearance > 0.0, || {
                format!("{} ({:?}): the arm touches an obstacle", r.scene, r.planner)
            })?;
            if r.planner == Planner::Full {
                ensure(r.max_tip_error < SOLVER_PRECISION, || {
                    format!(
                        "{}: full optimisation's tip error {} m",
                        r.scene, r.max_tip_error
                    )
                })?;
            }
        }
        for planner in [Planner::Full, Planner::Heuristic] {
            let errors: Vec<Real> = self
                .runs
                .iter()
                .filter(|r| r.planner == planner)
                .map(|r| r.max_path_error)
                .collect();
            ensure(errors.windows(2).all(|w| w[0] == w[1]), || {
                format!("{planner:?}: the plans differ between the scenes")
            })?;
        }
        ensure(
            matches!(self.misplaced, PlanError::Collision { .. }),
            || {
                format!(
                    "the misplaced wall was refused for another reason: {}",
                    self.misplaced
                )
            },
        )?;
        let mut s = Section::new("Growing through walls and a maze (Fig. 3.13)", COMMAND);
        s.line(format!(
            "The default arm (three gen-2 modules, 10 mm connectors) slides in by 0.12 m in \
             {INSERTION_STEPS} steps, then grows along the inverted S in {STEPS} steps through \
             each scene of `cc_planning::scenes` (walls 1 cm thick with 16 cm holes for the \
             8 cm body). The dissertation shows the hardware passing through such walls and a \
             maze (Fig. 3.13b–d) without figures."
        ));
        let rows: Vec<Vec<String>> = self
            .runs
            .iter()
            .map(|r| {
                vec![
                    r.scene.into(),
                    planner_name(r.planner).into(),
                    mm(r.min_clearance, 1),
                    mm(r.max_path_error, 2),
                    tip_mm(r.max_tip_error, 2),
                ]
            })
            .collect();
        s.table(
            &[
                "scene",
                "planner",
                "min clearance",
                "max path error",
                "max tip error",
            ],
            &rows,
        );
        s.line(format!(
            "The planners follow the path and the scene only checks each step, so a planner \
             makes the same plan in every scene; the clearance differs. Every plan keeps a \
             positive clearance (capsules that contain the body, so a lower bound). A wall \
             moved 6 cm sideways is refused: \"{}\". The picture shows the full \
             optimisation's growth after the insertion (the slide is not drawn).",
            self.misplaced
        ));
        let name = "walls_growth.svg";
        if let Some(path) = opts.plot_path(name)? {
            let full = self.runs.iter().find(|r| r.planner == Planner::Full);
            let snaps = full.map(|r| r.snapshots.as_slice()).unwrap_or_default();
            plot::backbone_views(&self.robot, snaps, &path, (1200, 420))?;
        }
        s.plot(name);
        Ok(s)
    }
}

/// Fig. 3.13: [`Walls`].
///
/// # Errors
/// A plan is refused or a claim does not hold.
pub fn walls(opts: &Options) -> Result<Section> {
    Walls::run()?.section(opts)
}

/// Every study of this module, in order: [`inverted_s`], [`min_length_sweep`],
/// [`segment_sweep`], [`walls`].
///
/// # Errors
/// The first study that fails.
pub fn sections(opts: &Options) -> Result<Vec<Section>> {
    Ok(vec![
        inverted_s(opts)?,
        min_length_sweep(opts)?,
        segment_sweep(opts)?,
        walls(opts)?,
    ])
}
