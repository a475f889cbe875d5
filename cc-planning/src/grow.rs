//! Grow-to-shape (follow-the-leader) planning, section 3.5.
//!
//! # Growth
//! The robot starts fully compressed at the start of the path and grows base-first: module 1
//! extends from `length_min` to its final length, then module 2, and so on, in `steps` equal
//! increments of total length. Module `m` occupies the path interval `[a_m, a_m + s_m]`, with
//! `a_{m+1} = a_m + s_m + c_m` (`c_m` its connector length, a pure `z` translation), so the
//! tip advances along the path as the robot grows. Final lengths: the segment lengths when
//! the path has one segment per module (less the connector before the module), otherwise an
//! equal share of the path length.
//!
//! # Planners
//! Every planner sets each module's `(κ, φ)` per step (lengths come from the growth):
//!
//! * [`Planner::Heuristic`] (eq. 3.10): a module inside one segment copies its `(K, Φ)`; a
//!   module across two segments interpolates `κ` and `φ` linearly by the fraction of its
//!   length on each, using `(−K_i, Φ_i + π)` for the earlier segment when
//!   `|Φ_i − Φ_{i+1}| > π/2`. **Deviations:** the angle difference is wrapped to
//!   `(−π, π]` (the printed test on raw angles treats 350° and 10° as a flip), a straight
//!   segment takes its neighbour's `Φ` (its own is meaningless), and a module across three or
//!   more segments averages the curvature vectors `K (cos Φ, sin Φ)` by length.
//! * [`Planner::Full`] (eq. 3.9): minimise `λ_path e_path + λ_tip e_tip` over every module's
//!   bending, with `e_path` the mean squared distance (m²) between `M` points per module and
//!   the path points at the same arc length and `e_tip` the distance (m, not squared) from
//!   the tip to the path point at the robot's length; `λ_path = 0.8`, `λ_tip = 0.2`, `M = 10`.
//!   The dissertation does not define the norms. A non-squared tip norm is an exact penalty:
//!   the optimum puts the tip on the path to solver precision (the dissertation's 0.0041 mm),
//!   whereas a squared one trades it against the path error (0.27 mm on the inverted S).
//!   Solved by Levenberg–Marquardt with the tip norm majorised by a reweighted square (IRLS),
//!   in exponential coordinates `(u, v)` per module from the heuristic solution, with the
//!   bend limits enforced by projection. **Deviation:** the printed bounds
//!   (`min K ≤ κ ≤ max K`, `min Φ ≤ φ ≤ max Φ`) would pin `κ` to 4.9087 1/m on the inverted S
//!   and forbid the straight transition; the module's own limits are used instead.
//! * [`Planner::Selective`]: the same optimisation over the transitioning modules only (those
//!   spanning two or more segments); the others follow the heuristic.
//!
//! # Metrics
//! Per step: the path error (max and RMS distance of `M + 1` backbone samples per module from
//! the path, closest-point distance) and the tip error (distance of the last module's tip
//! plate from the path).

use crate::error::{PlanError, at_least_one};
use crate::path::DesiredPath;
use cc_kinematics::nalgebra::{DMatrix, DVector};
use cc_kinematics::param;
use cc_kinematics::{ArcParams, ExpCoords, Point, Real, Robot, SectionShape};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::time::Instant;

/// The grow-to-shape planners.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Planner {
    /// Optimise every module every step (eq. 3.9).
    Full,
    /// Interpolate transitioning modules (eq. 3.10).
    Heuristic,
    /// Optimise only the modules in transition.
    Selective,
}

/// Settings of [`plan_growth`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct GrowSettings {
    /// Which planner.
    pub planner: Planner,
    /// Growth increments (steps + 1 configurations, from compressed to grown).
    pub steps: usize,
    /// `M`: sample points per module for the path error.
    pub points_per_module: usize,
    /// `λ_path` (`λ_tip = 1 − λ_path`).
    pub path_weight: Real,
    /// Levenberg–Marquardt iterations per step (optimising planners).
    pub max_iterations: usize,
    /// Base insertion along the path's first (straight) segment before growing, m: the
    /// linear slide of section 3.6. 0 for none.
    #[serde(default)]
    pub insertion: Real,
    /// Steps of the insertion stage (the compressed robot slides forward).
    #[serde(default)]
    pub insertion_steps: usize,
}

impl Default for GrowSettings {
    fn default() -> Self {
        Self {
            planner: Planner::Full,
            steps: 100,
            points_per_module: 10,
            path_weight: 0.8,
            max_iterations: 200,
            insertion: 0.0,
            insertion_steps: 0,
        }
    }
}

/// Most growth steps, and most insertion steps, a plan may have: 10⁴ each. A plan holds
/// every step; at 10⁴ steps a 0.5 m robot grows 50 µm per step, finer than its tendons can be
/// set, and the optimising planners take minutes.
pub const MAX_GROW_STEPS: usize = 10_000;

impl GrowSettings {
    /// Checks the counts (`steps` 1 to [`MAX_GROW_STEPS`], `insertion_steps` at most
    /// [`MAX_GROW_STEPS`], `points_per_module` at least 1) and `path_weight` in `[0, 1]`.
    /// [`GrowthProblem::new`] calls it.
    ///
    /// # Errors
    /// [`PlanError::Setting`] naming the first field that breaks its rule.
    pub fn validate(&self) -> Result<(), PlanError> {
        at_least_one("steps", self.steps)?;
        for (name, n) in [
            ("steps", self.steps),
            ("insertion_steps", self.insertion_steps),
        ] {
            if n > MAX_GROW_STEPS {
                return Err(PlanError::Setting {
                    name,
                    value: n as Real,
                    reason: "must be at most 10000",
                });
            }
        }
        at_least_one("points_per_module", self.points_per_module)?;
        param::fraction("path_weight", self.path_weight)?;
        Ok(())
    }
}

/// One step of a growth plan.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GrowStep {
    /// Base insertion along the path at this step, m.
    pub base_offset: Real,
    /// Arc parameters of every module (canonical: `κ ≥ 0`, `φ ∈ (−π, π]`).
    pub config: Vec<ArcParams>,
    /// Tendon lengths of every module, m.
    pub tendon_lengths: Vec<[Real; 3]>,
    /// Largest distance of the backbone from the path, m.
    pub path_error: Real,
    /// RMS distance of the backbone from the path, m.
    pub path_error_rms: Real,
    /// Distance of the tip from the path, m.
    pub tip_error: Real,
    /// Planner time for this step, µs.
    pub solve_time_us: Real,
}

/// A whole growth plan.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GrowPlan {
    /// Every step, compressed to grown.
    pub steps: Vec<GrowStep>,
    /// Maximum over steps of the path error, m.
    pub max_path_error: Real,
    /// Maximum over steps of the tip error, m.
    pub max_tip_error: Real,
    /// Mean planner time per step, µs.
    pub solve_time_us_per_step: Real,
}

/// The growth problem: path, module geometry and schedule, precomputed once.
#[derive(Clone, Debug)]
pub struct GrowthProblem<'a> {
    robot: &'a Robot,
    path: &'a DesiredPath,
    connectors: Vec<Real>,
    min_lengths: Vec<Real>,
    final_lengths: Vec<Real>,
    settings: GrowSettings,
}

fn wrap(a: Real) -> Real {
    let w = (a + PI).rem_euclid(2.0 * PI) - PI;
    if w == -PI { PI } else { w }
}

impl<'a> GrowthProblem<'a> {
    /// Checks connectors, final lengths and settings.
    pub fn new(
        robot: &'a Robot,
        path: &'a DesiredPath,
        settings: GrowSettings,
    ) -> Result<Self, PlanError> {
        settings.validate()?;
        let n = robot.section_count();
        let mut connectors = Vec::with_capacity(n);
        for (m, sec) in robot.sections().iter().enumerate() {
            let t = sec.connector.translation.vector;
            let pure = *sec.connector.rotation.matrix()
                == cc_kinematics::nalgebra::Matrix3::identity()
                && t.x == 0.0
                && t.y == 0.0;
            if !pure {
                return Err(PlanError::Connector { module: m });
            }
            connectors.push(t.z);
        }
        let d = param::non_negative("insertion", settings.insertion)?;
        let first = path.segments()[0];
        if d > 0.0 && (first.curvature != 0.0 || first.length < d - 1e-12) {
            return Err(PlanError::Segment {
                index: 0,
                reason: format!(
                    "an insertion of {d} m needs a straight first segment at least that long"
                ),
            });
        }
        // Segments left for the modules once the insertion has used the start of the path.
        let mut left: Vec<Real> = path.segments().iter().map(|s| s.length).collect();
        left[0] -= d;
        if left[0] <= 1e-12 {
            left.remove(0);
        }
        let inner: Real = connectors[..n - 1].iter().sum();
        let final_lengths: Vec<Real> = if left.len() == n {
            left.iter()
                .enumerate()
                .map(|(m, s)| s - if m > 0 { connectors[m - 1] } else { 0.0 })
                .collect()
        } else {
            vec![(path.length() - d - inner) / n as Real; n]
        };
        for (m, (sec, f)) in robot.sections().iter().zip(&final_lengths).enumerate() {
            if *f < sec.length_min - 1e-12 || *f > sec.length_max + 1e-12 {
                return Err(PlanError::FinalLength {
                    module: m,
                    length: *f,
                    min: sec.length_min,
                    max: sec.length_max,
                });
            }
        }
        // Every segment must be realisable by a module at the length it will have there: at
        // most the longest final length (a module never grows past it).
        let longest = final_lengths.iter().copied().fold(0.0, Real::max);
        for (i, seg) in path.segments().iter().enumerate() {
            for (m, sec) in robot.sections().iter().enumerate() {
                let s = longest.min(sec.length_max);
                let need = seg.curvature.abs() * s.min(seg.length);
                if need > sec.bend_limit_at(s) + 1e-12 {
                    return Err(PlanError::Segment {
                        index: i,
                        reason: format!(
                            "curvature {} 1/m over {} m needs a bend of {need} rad, beyond module {m}'s limit {}",
                            seg.curvature,
                            s.min(seg.length),
                            sec.bend_limit_at(s)
                        ),
                    });
                }
            }
        }
        Ok(Self {
            robot,
            path,
            connectors,
            min_lengths: robot.sections().iter().map(|s| s.length_min).collect(),
            final_lengths,
            settings,
        })
    }

    /// Number of configurations in the plan: insertion steps, then growth steps, plus one.
    pub fn step_count(&self) -> usize {
        self.settings.insertion_steps + self.settings.steps + 1
    }

    /// Base insertion along the path at step `k`, m.
    pub fn offset(&self, k: usize) -> Real {
        let ins = self.settings.insertion_steps;
        if k >= ins || ins == 0 {
            self.settings.insertion
        } else {
            self.settings.insertion * k as Real / ins as Real
        }
    }

    /// Module lengths at step `k` (compressed during insertion, then base-first growth).
    pub fn lengths(&self, k: usize) -> Vec<Real> {
        let g = k.saturating_sub(self.settings.insertion_steps);
        let total: Real = self
            .final_lengths
            .iter()
            .zip(&self.min_lengths)
            .map(|(f, l)| f - l)
            .sum();
        let mut grown = total * g.min(self.settings.steps) as Real / self.settings.steps as Real;
        self.final_lengths
            .iter()
            .zip(&self.min_lengths)
            .map(|(f, l)| {
                let d = grown.min(f - l).max(0.0);
                grown -= d;
                l + d
            })
            .collect()
    }

    /// Start of every module along the path, m, for base offset `d`.
    fn starts(&self, d: Real, lengths: &[Real]) -> Vec<Real> {
        let mut a = d;
        lengths
            .iter()
            .zip(&self.connectors)
            .map(|(s, c)| {
                let start = a;
                a += s + c;
                start
            })
            .collect()
    }

    /// The heuristic `(κ, φ)` of a module on `[a, a + s]` (eq. 3.10, see the module docs).
    fn heuristic_module(&self, a: Real, s: Real) -> (Real, Real) {
        let segs = self.path.segments();
        let i0 = self.path.segment_at(a);
        let i1 = self.path.segment_at((a + s - 1e-12).max(a));
        if i0 == i1 {
            return (segs[i0].curvature, segs[i0].direction);
        }
        if i1 == i0 + 1 {
            let on_first = (self.path.segment_start(i1) - a) / s;
            let on_next = 1.0 - on_first;
            let (mut k0, mut p0) = (segs[i0].curvature, segs[i0].direction);
            let (k1, mut p1) = (segs[i1].curvature, segs[i1].direction);
            if k0 == 0.0 {
                p0 = p1;
            }
            if k1 == 0.0 {
                p1 = p0;
            }
            if wrap(p0 - p1).abs() > PI / 2.0 {
                k0 = -k0;
                p0 += PI;
            }
            // Interpolate the angle along the short way round.
            let p0 = p1 + wrap(p0 - p1);
            return (on_first * k0 + on_next * k1, on_first * p0 + on_next * p1);
        }
        // Three or more segments: length-weighted curvature vector.
        let (mut x, mut y) = (0.0, 0.0);
        for (i, seg) in segs.iter().enumerate().take(i1 + 1).skip(i0) {
            let lo = self.path.segment_start(i).max(a);
            let hi = self.path.segment_start(i + 1).min(a + s);
            let w = (hi - lo).max(0.0) / s;
            x += w * seg.curvature * seg.direction.cos();
            y += w * seg.curvature * seg.direction.sin();
        }
        (x.hypot(y), y.atan2(x))
    }

    /// The heuristic configuration at step `k`, and which modules are in transition.
    pub fn heuristic(&self, k: usize) -> (Vec<ExpCoords>, Vec<bool>) {
        let lengths = self.lengths(k);
        let starts = self.starts(self.offset(k), &lengths);
        let mut q = Vec::with_capacity(lengths.len());
        let mut moving = Vec::with_capacity(lengths.len());
        for (m, (&a, &s)) in starts.iter().zip(&lengths).enumerate() {
            let (kappa, phi) = self.heuristic_module(a, s);
            let sec = &self.robot.sections()[m];
            let mut e = ArcParams::new(s, kappa, phi).to_exp();
            clamp_bend(&mut e, sec.bend_limit_at(s));
            q.push(e);
            moving.push(self.path.segment_at(a) != self.path.segment_at((a + s - 1e-12).max(a)));
        }
        (q, moving)
    }

    /// Robot backbone points (base frame) at `M` (or `M + 1` with the base) samples per module,
    /// and the tip-plate position. `with_base` adds each module's base point.
    fn points(&self, q: &[ExpCoords], with_base: bool, d: Real) -> (Vec<Point>, Point) {
        self.points_from(q, with_base, 0, &cc_kinematics::math::z_offset(d))
    }

    /// As [`Self::points`], for modules `first..` only, from the base frame `prefix` of module
    /// `first` (the earlier modules are fixed during a selective optimisation).
    fn points_from(
        &self,
        q: &[ExpCoords],
        with_base: bool,
        first: usize,
        prefix: &cc_kinematics::Pose,
    ) -> (Vec<Point>, Point) {
        let m = self.settings.points_per_module;
        let mut out = Vec::with_capacity((q.len() - first) * (m + 1));
        let mut acc = *prefix;
        let mut tip = Point::origin();
        for (e, c) in q.iter().zip(&self.connectors).skip(first) {
            let start = if with_base { 0 } else { 1 };
            for j in start..=m {
                let p = acc * e.sub_arc(e.length * j as Real / m as Real).transform();
                out.push(p.translation.vector.into());
            }
            acc *= e.transform();
            tip = acc.translation.vector.into();
            acc.translation.vector += acc.rotation.matrix().column(2) * *c;
        }
        (out, tip)
    }

    /// Base frame of module `first` for a configuration.
    fn prefix(&self, q: &[ExpCoords], first: usize, d: Real) -> cc_kinematics::Pose {
        let mut acc = cc_kinematics::math::z_offset(d);
        for (e, c) in q.iter().zip(&self.connectors).take(first) {
            acc *= e.transform();
            acc.translation.vector += acc.rotation.matrix().column(2) * *c;
        }
        acc
    }

    /// Path points matching [`Self::points_from`] (without bases) for modules `first..`, and
    /// the path point at the tip.
    fn path_points(&self, d: Real, lengths: &[Real], first: usize) -> (Vec<Point>, Point) {
        let m = self.settings.points_per_module;
        let starts = self.starts(d, lengths);
        let mut out = Vec::with_capacity(lengths.len() * m);
        for (&a, &s) in starts.iter().zip(lengths).skip(first) {
            for j in 1..=m {
                out.push(self.path.point_at(a + s * j as Real / m as Real));
            }
        }
        let n = lengths.len();
        (out, self.path.point_at(starts[n - 1] + lengths[n - 1]))
    }

    /// Raw residuals of eq. 3.9: path-point differences scaled by `√(λ_path / N)`, then the
    /// unscaled tip difference (3 rows).
    /// Modules before `first` are fixed: their (constant) path terms are left out, and the
    /// normalisation still counts every module's `M` points, so the objective is the same
    /// up to a constant.
    fn residuals(&self, q: &[ExpCoords], target: &Target, out: &mut Vec<Real>) {
        let (pts, tip) = self.points_from(q, false, target.first, &target.prefix);
        let wp = (self.settings.path_weight / (q.len() * self.settings.points_per_module) as Real)
            .sqrt();
        out.clear();
        for (p, d) in pts.iter().zip(&target.points) {
            out.extend((p - d).iter().map(|v| v * wp));
        }
        out.extend((tip - target.tip).iter().copied());
    }

    /// The objective `λ_path e_path + λ_tip e_tip` from raw residuals.
    fn objective(&self, r: &[Real]) -> Real {
        let n = r.len() - 3;
        let path: Real = r[..n].iter().map(|v| v * v).sum();
        let tip = (r[n] * r[n] + r[n + 1] * r[n + 1] + r[n + 2] * r[n + 2]).sqrt();
        path + (1.0 - self.settings.path_weight) * tip
    }

    /// Minimises the objective over the `(u, v)` of the `free` modules, from `q`:
    /// Levenberg–Marquardt on the smooth path term with the tip norm majorised by
    /// `|r|² / 2|r_k| + |r_k| / 2` at the current iterate (iteratively reweighted least
    /// squares), accepting only steps that lower the true objective.
    fn optimise(
        &self,
        mut q: Vec<ExpCoords>,
        free: &[usize],
        d: Real,
        lengths: &[Real],
    ) -> Vec<ExpCoords> {
        if free.is_empty() {
            return q;
        }
        let first = free.iter().copied().min().unwrap_or(0);
        let (points, tip) = self.path_points(d, lengths, first);
        let target = Target {
            points,
            tip,
            first,
            prefix: self.prefix(&q, first, d),
        };
        let nv = 2 * free.len();
        let lt = 1.0 - self.settings.path_weight;
        let mut r = Vec::new();
        let mut rp = Vec::new();
        let mut rm = Vec::new();
        self.residuals(&q, &target, &mut r);
        let mut f = self.objective(&r);
        let mut mu = 1e-6;
        let h = 1e-7;
        let rows = r.len();
        for _ in 0..self.settings.max_iterations {
            // Central-difference Jacobian of the raw residuals (cheap: a few µs each).
            let mut jac = DMatrix::zeros(rows, nv);
            for (c, &m) in free.iter().enumerate() {
                for comp in 0..2 {
                    let mut qp = q.clone();
                    let mut qm = q.clone();
                    if comp == 0 {
                        qp[m].u += h;
                        qm[m].u -= h;
                    } else {
                        qp[m].v += h;
                        qm[m].v -= h;
                    }
                    self.residuals(&qp, &target, &mut rp);
                    self.residuals(&qm, &target, &mut rm);
                    for (row, (a, b)) in rp.iter().zip(&rm).enumerate() {
                        jac[(row, 2 * c + comp)] = (a - b) / (2.0 * h);
                    }
                }
            }
            // Majorise the tip norm: weight √(λ_tip / 2|r_tip|) on its three rows.
            let tip_norm = (r[rows - 3].powi(2) + r[rows - 2].powi(2) + r[rows - 1].powi(2)).sqrt();
            let wt = (lt / (2.0 * tip_norm.max(1e-12))).sqrt();
            let mut rv = DVector::from_column_slice(&r);
            for row in rows - 3..rows {
                rv[row] *= wt;
                for c in 0..nv {
                    jac[(row, c)] *= wt;
                }
            }
            let jtj = jac.transpose() * &jac;
            let g = jac.transpose() * rv;
            let mut improved = false;
            for _ in 0..12 {
                let mut a = jtj.clone();
                for d in 0..nv {
                    a[(d, d)] += mu * (1.0 + jtj[(d, d)]);
                }
                let Some(step) = a.cholesky().map(|c| c.solve(&(-&g))) else {
                    mu *= 10.0;
                    continue;
                };
                let mut cand = q.clone();
                for (c, &m) in free.iter().enumerate() {
                    cand[m].u += step[2 * c];
                    cand[m].v += step[2 * c + 1];
                    let limit = self.robot.sections()[m].bend_limit_at(cand[m].length);
                    clamp_bend(&mut cand[m], limit);
                }
                self.residuals(&cand, &target, &mut rp);
                let f2 = self.objective(&rp);
                if f2 < f {
                    let rel = (f - f2) / f.max(1e-300);
                    q = cand;
                    std::mem::swap(&mut r, &mut rp);
                    f = f2;
                    mu = (mu / 10.0).max(1e-12);
                    improved = rel > 1e-13;
                    break;
                }
                mu *= 10.0;
            }
            if !improved {
                break;
            }
        }
        q
    }

    /// The configuration a planner chooses at step `k` (exponential coordinates).
    pub fn plan_step(&self, k: usize, planner: Planner) -> Vec<ExpCoords> {
        let (q, moving) = self.heuristic(k);
        match planner {
            Planner::Heuristic => q,
            Planner::Full => {
                let free: Vec<usize> = (0..q.len()).collect();
                self.optimise(q, &free, self.offset(k), &self.lengths(k))
            }
            Planner::Selective => {
                let free: Vec<usize> = (0..q.len()).filter(|&m| moving[m]).collect();
                self.optimise(q, &free, self.offset(k), &self.lengths(k))
            }
        }
    }

    /// Path error (max, RMS) and tip error of a configuration, m.
    pub fn errors(&self, q: &[ExpCoords], d: Real) -> (Real, Real, Real) {
        let (pts, tip) = self.points(q, true, d);
        let d: Vec<Real> = pts.iter().map(|p| self.path.distance(p)).collect();
        let max = d.iter().copied().fold(0.0, Real::max);
        let rms = (d.iter().map(|v| v * v).sum::<Real>() / d.len() as Real).sqrt();
        (max, rms, self.path.distance(&tip))
    }
}

/// Path targets of one optimisation: points of modules `first..`, the tip point, and the
/// fixed base frame of module `first`.
struct Target {
    points: Vec<Point>,
    tip: Point,
    first: usize,
    prefix: cc_kinematics::Pose,
}

fn clamp_bend(e: &mut ExpCoords, max: Real) {
    let t = e.bend_angle();
    if t > max {
        e.u *= max / t;
        e.v *= max / t;
    }
}

/// Plans the whole growth with the planner of `settings` (see the [module docs](self)).
pub fn plan_growth(
    robot: &Robot,
    path: &DesiredPath,
    settings: &GrowSettings,
) -> Result<GrowPlan, PlanError> {
    let problem = GrowthProblem::new(robot, path, *settings)?;
    let mut steps = Vec::with_capacity(problem.step_count());
    for k in 0..problem.step_count() {
        let t0 = Instant::now();
        let q = problem.plan_step(k, settings.planner);
        let us = t0.elapsed().as_secs_f64() * 1e6;
        robot.check_limits(&q)?;
        let (path_error, path_error_rms, tip_error) = problem.errors(&q, problem.offset(k));
        steps.push(GrowStep {
            base_offset: problem.offset(k),
            config: q.iter().map(SectionShape::arc_params).collect(),
            tendon_lengths: robot.tendon_lengths(&q)?,
            path_error,
            path_error_rms,
            tip_error,
            solve_time_us: us,
        });
    }
    let max = |f: fn(&GrowStep) -> Real| steps.iter().map(f).fold(0.0, Real::max);
    Ok(GrowPlan {
        max_path_error: max(|s| s.path_error),
        max_tip_error: max(|s| s.tip_error),
        solve_time_us_per_step: steps.iter().map(|s| s.solve_time_us).sum::<Real>()
            / steps.len() as Real,
        steps,
    })
}
