//! Constrained optimisation (eqs. 3.7–3.8) as sequential quadratic programs.
//!
//! The variables are the exponential coordinates `(s, u, v)` of every section, so that the
//! limits are *convex* and exact in every subproblem: `length_min ≤ s ≤ length_max` are
//! linear, `‖(u, v)‖ ≤ bend_max` and `‖(u, v)‖ ≤ curvature_max · s` are second-order cones.
//! The costs are the dissertation's, in tendon lengths `l(q)`:
//!
//! * [`Cost::PoseError`] (Cost 1): `w_p² |e_p|² + w_o² |e_o|²` within the limits. The
//!   dissertation writes `w_o |e_o|` (not squared); the squared form has the same minimisers
//!   when the pose is reachable and is smooth at zero error.
//! * [`Cost::MinCurvature`] (Cost 2): `Σ (l_i1 − l_i2)² + (l_i1 − l_i3)² + (l_i2 − l_i3)²`
//!   subject to the pose.
//! * [`Cost::MinStep`] (Cost 3, the dissertation's final choice): `Σ |l_i − l_i,prev|²`
//!   subject to the pose.
//!
//! Each SQP iteration linearises the pose error (`e − J d`) and the tendon map (`l + L d`)
//! and solves a QP with a trust region `|d_s| ≤ Δ_s`, `|d_u|, |d_v| ≤ Δ_θ` and the exact limit
//! cones. The QP is first solved without its inequalities (a dense KKT solve); when that
//! solution satisfies them it *is* the QP's solution (the QP is convex), otherwise
//! `clarabel` solves the full conic QP. Cost 1 is Levenberg–Marquardt-damped (the damping
//! adapts to the achieved reduction); Costs 2 and 3 start by reaching the pose with
//! [`crate::solve_dls`] and then keep the pose as a linearised equality, with a Gauss–Newton
//! restoration after each step. Where the pose is not reached, Costs 2 and 3 return Cost 1's
//! result and status: the closest reachable pose with [`IkStatus::Infeasible`] when Cost 1
//! ended at a stationary point, else [`IkStatus::IterationLimit`] or [`IkStatus::Stalled`]
//! with its best iterate.
//!
//! Convergence argument: Cost 1 is a trust-region Gauss–Newton method with exact convex
//! constraints, accepting only steps that reduce the cost, so the cost decreases
//! monotonically to a constrained stationary point. Costs 2/3 iterate projected
//! Newton steps on the pose manifold and stop when the step falls below `step_tolerance`.
//!
//! Warm starts: trajectories start each step from the previous solution (SQP-level warm
//! start). Clarabel is an interior-point method without a primal warm start, and its
//! presolve is off so that it never prints; `verbose` is off.

use crate::dls::{DlsSettings, ReachSettings, Table, at_least_one, solve_dls_from};
use crate::error::IkError;
use crate::problem::{
    IkSolution, IkStatus, IkTarget, Tolerances, Weights, cap_step, check_initial, pose_error,
    project_to_limits, solution, step_config,
};
use crate::seeds::SeedTable;
use cc_kinematics::nalgebra::{DMatrix, DVector, Matrix6xX};
use cc_kinematics::param::{at_most, non_negative, positive};
use cc_kinematics::{Coordinates, ExpCoords, Expansion, Real, Robot};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SecondOrderConeT, SolverStatus,
    SupportedConeT, ZeroConeT,
};
use serde::{Deserialize, Serialize};

/// The cost functions of eq. 3.8.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Cost {
    /// Cost 1: weighted pose error within the limits.
    PoseError,
    /// Cost 2: minimum tendon-length differences (curvature) subject to the pose.
    MinCurvature,
    /// Cost 3: minimum tendon-length change from the previous solution subject to the pose.
    MinStep,
}

/// Settings of [`solve_constrained`]. Each setting has one field: the reach phase's
/// tolerances and weights are derived from [`tolerances`](Self::tolerances) and
/// [`weights`](Self::weights), and only its iteration settings are in
/// [`reach`](Self::reach).
///
/// Missing fields of a serialized value take their defaults (`#[serde(default)]`);
/// [`SqpSettings::validate`] says which field is out of its domain.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SqpSettings {
    /// Which cost (default: [`Cost::MinStep`], the dissertation's final choice).
    pub cost: Cost,
    /// Convergence tolerances on the pose (default: [`Tolerances::default`], 1e-7 m and
    /// 1e-6 rad). The reach phase works to half of them, so that its result passes them.
    pub tolerances: Tolerances,
    /// Error weights of Cost 1 and of the reach phase (default: [`Weights::default`]).
    pub weights: Weights,
    /// Iterations of each SQP phase (Cost 1's, and the pose-manifold one of Costs 2/3), at
    /// least 1 (default: `40`).
    pub max_iterations: usize,
    /// Trust region on `s`, m (default: `0.03`).
    pub trust_length: Real,
    /// Trust region on `u` and `v`, rad (default: `0.6`).
    pub trust_angle: Real,
    /// A step whose largest entry is below this (m or rad) ends an SQP phase at a stationary
    /// point; `0` never stops on the step size. At most `trust_length` and `trust_angle`
    /// (default: `1e-6`).
    pub step_tolerance: Real,
    /// Iteration settings of the damped least squares that first reaches the pose (default:
    /// [`ReachSettings::default`], the same as [`DlsSettings::default`]).
    pub reach: ReachSettings,
}

impl Default for SqpSettings {
    fn default() -> Self {
        Self {
            cost: Cost::MinStep,
            tolerances: Tolerances::default(),
            weights: Weights::default(),
            max_iterations: 40,
            trust_length: 0.03,
            trust_angle: 0.6,
            step_tolerance: 1e-6,
            reach: ReachSettings::default(),
        }
    }
}

impl SqpSettings {
    /// Default settings for a cost.
    pub fn with_cost(cost: Cost) -> Self {
        Self {
            cost,
            ..Self::default()
        }
    }

    /// Checks every field: tolerances, weights and trust region positive and finite, the step
    /// tolerance finite, not negative and at most the trust region (a step the trust region caps
    /// would otherwise read as a stationary point), iteration counts at least 1, and the
    /// reach phase's settings ([`ReachSettings::validate`]).
    ///
    /// # Errors
    /// [`IkError::Setting`] naming the first field out of its domain (`trust_angle`,
    /// `reach.damping_max`, …).
    ///
    /// # Example
    /// ```
    /// use cc_ik::{IkError, SqpSettings};
    /// assert!(SqpSettings::default().validate().is_ok());
    /// let bad = SqpSettings { trust_length: f64::NAN, ..SqpSettings::default() };
    /// assert!(matches!(bad.validate(), Err(IkError::Setting { name: "trust_length", .. })));
    /// ```
    pub fn validate(&self) -> Result<(), IkError> {
        self.tolerances.validate()?;
        self.weights.validate()?;
        at_least_one("max_iterations", self.max_iterations)?;
        positive("trust_length", self.trust_length)?;
        positive("trust_angle", self.trust_angle)?;
        non_negative("step_tolerance", self.step_tolerance)?;
        at_most(
            "step_tolerance",
            self.step_tolerance,
            self.trust_length.min(self.trust_angle),
            "must not exceed trust_length or trust_angle",
        )?;
        self.reach.validate()
    }

    /// The damped least squares of the reach phase: [`reach`](Self::reach) at half the
    /// tolerances, with the same weights.
    fn reach_dls(&self) -> DlsSettings {
        let tol = self.tolerances;
        self.reach.dls(
            Tolerances {
                position: 0.5 * tol.position,
                orientation: 0.5 * tol.orientation,
            },
            self.weights,
        )
    }
}

/// One QP: `min ½ dᵀ H d + gᵀ d` s.t. `E d = f` (if any), the trust region and the limits.
struct Qp<'a> {
    h: DMatrix<Real>,
    g: DVector<Real>,
    eq: Option<(DMatrix<Real>, DVector<Real>)>,
    robot: &'a Robot,
    q: &'a [ExpCoords],
    /// Trust region `(Δ_s, Δ_θ)`; `None` for none (the caller scales the step instead).
    trust: Option<(Real, Real)>,
    /// Bend cones linearised at `q` (linear inequalities, solved by the active set alone)
    /// instead of exact (second-order cones, clarabel).
    linear_cones: bool,
}

/// A constraint of the active set, held as the equality `a · d = b`.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Active {
    /// A box bound `d_var = value`; `upper` for an upper bound.
    Bound {
        var: usize,
        value: Real,
        upper: bool,
    },
    /// Section `section`'s bend cone (`curvature = false`: `|w| ≤ bend_max`; `true`:
    /// `|w| ≤ κ_max s`) linearised at the current iterate:
    /// `n · d_w − slope d_s ≤ rhs`, `n` the unit normal (`w / |w|`).
    Cone {
        section: usize,
        curvature: bool,
        normal: [Real; 2],
        slope: Real,
        rhs: Real,
    },
}

impl Active {
    /// The row `a` (sparse: at most three entries) and `b`.
    fn row(&self) -> ([(usize, Real); 3], usize, Real) {
        match *self {
            Self::Bound { var, value, .. } => ([(var, 1.0), (0, 0.0), (0, 0.0)], 1, value),
            Self::Cone {
                section,
                normal,
                slope,
                rhs,
                ..
            } => (
                [
                    (3 * section + 1, normal[0]),
                    (3 * section + 2, normal[1]),
                    (3 * section, -slope),
                ],
                3,
                rhs,
            ),
        }
    }

    /// `a · d − b`: positive when `d` violates the inequality.
    fn excess(&self, d: &DVector<Real>) -> Real {
        let (a, len, b) = self.row();
        a[..len].iter().map(|&(k, c)| c * d[k]).sum::<Real>() - b
    }
}

impl Qp<'_> {
    /// Box bounds `(lower, upper)` on `d_k` from the trust region and the length limits.
    fn box_bounds(&self, k: usize) -> (Real, Real) {
        let (i, var) = (k / 3, k % 3);
        let (ts, ta) = self.trust.unwrap_or((Real::INFINITY, Real::INFINITY));
        if var == 0 {
            let sec = &self.robot.sections()[i];
            let s = self.q[i].length;
            (
                -ts.min(s - sec.length_min).max(0.0),
                ts.min(sec.length_max - s).max(0.0),
            )
        } else {
            (-ta, ta)
        }
    }

    /// Whether `d` satisfies the bend cones (with a tiny slack).
    fn cones_hold(&self, d: &DVector<Real>) -> bool {
        const SLACK: Real = 1e-12;
        self.robot
            .sections()
            .iter()
            .zip(self.q)
            .enumerate()
            .all(|(i, (sec, e))| {
                let s = e.length + d[3 * i];
                let theta = (e.u + d[3 * i + 1]).hypot(e.v + d[3 * i + 2]);
                theta <= sec.bend_max + SLACK
                    && sec.curvature_max.is_none_or(|k| theta <= k * s + SLACK)
            })
    }

    /// The linearised cones of section `i` that `d` violates (by more than `slack`), as
    /// [`Active::Cone`] constraints with their excess. The normal is `w / |w|` at the
    /// current iterate, or the direction of `w + d_w` at a straight section (where `|w|` has
    /// no gradient).
    fn violated_cones(&self, i: usize, d: &DVector<Real>, slack: Real) -> Vec<(Active, Real)> {
        let (sec, e) = (&self.robot.sections()[i], &self.q[i]);
        let theta = e.bend_angle();
        let normal = if theta > 1e-12 {
            [e.u / theta, e.v / theta]
        } else {
            let (wu, wv) = (e.u + d[3 * i + 1], e.v + d[3 * i + 2]);
            let t = wu.hypot(wv);
            if t == 0.0 {
                return Vec::new();
            }
            [wu / t, wv / t]
        };
        let along = normal[0] * e.u + normal[1] * e.v;
        let mut out = Vec::new();
        let mut push = |curvature: bool, slope: Real, limit: Real| {
            let c = Active::Cone {
                section: i,
                curvature,
                normal,
                slope,
                rhs: limit - along,
            };
            let x = c.excess(d);
            if x > slack {
                out.push((c, x));
            }
        };
        push(false, 0.0, sec.bend_max);
        if let Some(k) = sec.curvature_max {
            push(true, k, k * e.length);
        }
        out
    }

    /// Dense KKT solve with the equality rows plus the `active` constraints held as
    /// equalities. Returns the step and the multipliers of the active constraints.
    fn kkt(&self, active: &[Active]) -> Option<(DVector<Real>, Vec<Real>)> {
        let n = self.g.len();
        let m_eq = self.eq.as_ref().map_or(0, |(e, _)| e.nrows());
        let m = m_eq + active.len();
        let mut k = DMatrix::zeros(n + m, n + m);
        k.view_mut((0, 0), (n, n)).copy_from(&self.h);
        let mut rhs = DVector::zeros(n + m);
        rhs.rows_mut(0, n).copy_from(&(-&self.g));
        if let Some((e, f)) = &self.eq {
            k.view_mut((n, 0), (m_eq, n)).copy_from(e);
            k.view_mut((0, n), (n, m_eq)).copy_from(&e.transpose());
            rhs.rows_mut(n, m_eq).copy_from(f);
        }
        for (r, c) in active.iter().enumerate() {
            let (a, len, b) = c.row();
            for &(var, coef) in &a[..len] {
                k[(n + m_eq + r, var)] = coef;
                k[(var, n + m_eq + r)] = coef;
            }
            rhs[n + m_eq + r] = b;
        }
        let sol = k.lu().solve(&rhs)?;
        if sol.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let nu = (0..active.len()).map(|r| sol[n + m_eq + r]).collect();
        Some((sol.rows(0, n).into_owned(), nu))
    }

    /// Solves the QP; `None` when it is infeasible or clarabel fails.
    ///
    /// First an active-set method with dense KKT solves: the most violated constraint joins
    /// the active set (held as an equality), a held constraint whose multiplier has the wrong
    /// sign leaves it, and a solution that satisfies every constraint with every multiplier of
    /// the right sign satisfies the KKT conditions of this convex QP, so it is its solution.
    /// The constraints are the box bounds and, with `linear_cones`, the linearised bend cones;
    /// with exact cones, a step that would cross a cone (or an active set that does not
    /// settle) goes to clarabel, which solves the conic QP.
    fn solve(&self) -> Option<DVector<Real>> {
        const SLACK: Real = 1e-12;
        let n = self.g.len();
        let mut active: Vec<Active> = Vec::new();
        for _ in 0..16 {
            let Some((d, nu)) = self.kkt(&active) else {
                if self.linear_cones {
                    return None;
                }
                break;
            };
            if !self.linear_cones && !self.cones_hold(&d) {
                break;
            }
            // The most violated free constraint, if any, joins the active set.
            let mut worst: Option<(Active, Real)> = None;
            let mut consider = |c: Active, excess: Real| {
                if worst.is_none_or(|w| excess > w.1) {
                    worst = Some((c, excess));
                }
            };
            for k in 0..n {
                if active
                    .iter()
                    .any(|c| matches!(c, Active::Bound { var, .. } if *var == k))
                {
                    continue;
                }
                let (lo, hi) = self.box_bounds(k);
                if d[k] > hi + SLACK {
                    consider(
                        Active::Bound {
                            var: k,
                            value: hi,
                            upper: true,
                        },
                        d[k] - hi,
                    );
                } else if d[k] < lo - SLACK {
                    consider(
                        Active::Bound {
                            var: k,
                            value: lo,
                            upper: false,
                        },
                        lo - d[k],
                    );
                }
            }
            if self.linear_cones {
                for i in 0..self.q.len() {
                    for (c, excess) in self.violated_cones(i, &d, SLACK) {
                        let held = active.iter().any(|a| {
                            matches!((a, &c),
                                (Active::Cone { section, curvature, .. },
                                 Active::Cone { section: s2, curvature: c2, .. })
                                if section == s2 && curvature == c2)
                        });
                        if !held {
                            consider(c, excess);
                        }
                    }
                }
            }
            if let Some((c, _)) = worst {
                active.push(c);
                continue;
            }
            // Stationarity H d + g + Σ ν_r a_r = 0 matches the inequality form
            // H d + g + z a = 0 with z ≥ 0 for `a · d ≤ b`: ν ≥ 0 on held upper bounds and
            // cones, ν ≤ 0 on held lower bounds (`−d_k ≤ −lo`). A held constraint with the
            // wrong sign leaves the active set.
            let wrong = active
                .iter()
                .zip(&nu)
                .enumerate()
                .map(|(r, (c, &v))| {
                    let lower = matches!(c, Active::Bound { upper: false, .. });
                    (r, if lower { v } else { -v })
                })
                .filter(|(_, bad)| *bad > 0.0)
                .max_by(|a, b| a.1.total_cmp(&b.1));
            match wrong {
                None => return Some(d),
                Some((r, _)) => {
                    active.remove(r);
                }
            }
        }
        self.solve_conic()
    }

    fn solve_conic(&self) -> Option<DVector<Real>> {
        let n = self.g.len();
        // Rows of A (dense, then converted) and b, with the cone list.
        let mut rows: Vec<Vec<Real>> = Vec::new();
        let mut b: Vec<Real> = Vec::new();
        let mut cones: Vec<SupportedConeT<Real>> = Vec::new();
        if let Some((e, f)) = &self.eq {
            for r in 0..e.nrows() {
                rows.push(e.row(r).iter().copied().collect());
                b.push(f[r]);
            }
            cones.push(ZeroConeT(e.nrows()));
        }
        let unit = |k: usize, v: Real| {
            let mut row = vec![0.0; n];
            row[k] = v;
            row
        };
        let mut nonneg = 0;
        for k in 0..n {
            // Box bounds: lo ≤ d_k ≤ hi (trust region and length limits).
            let (lo, hi) = self.box_bounds(k);
            if hi.is_finite() {
                rows.push(unit(k, 1.0));
                b.push(hi);
                nonneg += 1;
            }
            if lo.is_finite() {
                rows.push(unit(k, -1.0));
                b.push(-lo);
                nonneg += 1;
            }
        }
        cones.push(NonnegativeConeT(nonneg));
        for (i, (sec, e)) in self.robot.sections().iter().zip(self.q).enumerate() {
            // (bend_max, u + d_u, v + d_v) ∈ SOC.
            rows.push(vec![0.0; n]);
            b.push(sec.bend_max);
            rows.push(unit(3 * i + 1, -1.0));
            b.push(e.u);
            rows.push(unit(3 * i + 2, -1.0));
            b.push(e.v);
            cones.push(SecondOrderConeT(3));
            if let Some(k) = sec.curvature_max {
                // (k (s + d_s), u + d_u, v + d_v) ∈ SOC.
                rows.push(unit(3 * i, -k));
                b.push(k * e.length);
                rows.push(unit(3 * i + 1, -1.0));
                b.push(e.u);
                rows.push(unit(3 * i + 2, -1.0));
                b.push(e.v);
                cones.push(SecondOrderConeT(3));
            }
        }
        let a = dense_to_csc(rows.len(), n, |r, c| rows[r][c]);
        let p = dense_to_csc(n, n, |r, c| if r <= c { self.h[(r, c)] } else { 0.0 });
        let settings = DefaultSettings::<Real> {
            verbose: false,
            presolve_enable: false,
            max_iter: 100,
            ..DefaultSettings::default()
        };
        let mut solver =
            DefaultSolver::new(&p, self.g.as_slice(), &a, &b, &cones, settings).ok()?;
        solver.solve();
        match solver.solution.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => {
                Some(DVector::from_vec(solver.solution.x.clone()))
            }
            _ => None,
        }
    }
}

/// A CSC matrix from a dense accessor, keeping only non-zeros.
fn dense_to_csc(m: usize, n: usize, at: impl Fn(usize, usize) -> Real) -> CscMatrix<Real> {
    let mut colptr = Vec::with_capacity(n + 1);
    let mut rowval = Vec::new();
    let mut nzval = Vec::new();
    colptr.push(0);
    for c in 0..n {
        for r in 0..m {
            let v = at(r, c);
            if v != 0.0 {
                rowval.push(r);
                nzval.push(v);
            }
        }
        colptr.push(rowval.len());
    }
    CscMatrix::new(m, n, colptr, rowval, nzval)
}

/// Weighted pose residual and Jacobian (rows 3..6 zero for position-only targets).
fn linearise(
    robot: &Robot,
    target: &IkTarget,
    q: &[ExpCoords],
    w: &Weights,
    jac: &mut Matrix6xX<Real>,
) -> Result<(DVector<Real>, Real, Real), IkError> {
    let tip = robot.tip_pose(q).map_err(IkError::Initial)?;
    let e6 = pose_error(&target.pose, &tip);
    robot
        .jacobian_into(q, Coordinates::Exponential, Expansion::Exact, jac)
        .map_err(IkError::Initial)?;
    let rows = if target.position_only { 3 } else { 6 };
    let mut e = DVector::zeros(rows);
    for k in 0..rows {
        let wk = if k < 3 { w.position } else { w.orientation };
        e[k] = e6[k] * wk;
        let mut row = jac.row_mut(k);
        row *= wk;
    }
    let ep = e6.fixed_rows::<3>(0).norm();
    let eo = if target.position_only {
        0.0
    } else {
        e6.fixed_rows::<3>(3).norm()
    };
    Ok((e, ep, eo))
}

/// The smallest weighted error that the tolerances tell apart: `min(w_p tol_p, w_o tol_o)`
/// (position only: `w_p tol_p`).
fn weighted_tolerance(target: &IkTarget, tol: &Tolerances, w: &Weights) -> Real {
    let position = w.position * tol.position;
    if target.position_only {
        position
    } else {
        position.min(w.orientation * tol.orientation)
    }
}

/// Cost 1: trust-region Levenberg–Marquardt with exact limit cones. Returns the last iterate,
/// the iterations used and how it ended:
///
/// * [`IkStatus::Converged`]: within the tolerances;
/// * [`IkStatus::Infeasible`]: at a stationary point of the constrained weighted pose error,
///   the closest reachable pose found: an accepted step below `step_tolerance`, or no step
///   accepted at any damping while the least-damped QP step's predicted decrease of `|e|²`
///   bounds the possible decrease of `|e|` below the weighted tolerance (the QP of an
///   iterate is convex with the cost's gradient, so at a stationary point its solution is
///   `d = 0` and predicts nothing);
/// * [`IkStatus::Stalled`]: no step accepted at any damping although the model still
///   predicted a decrease of `|e|` above the weighted tolerance (or no QP could be solved);
/// * [`IkStatus::IterationLimit`]: `max_iterations` ran out first.
fn pose_error_sqp(
    robot: &Robot,
    target: &IkTarget,
    start: Vec<ExpCoords>,
    settings: &SqpSettings,
) -> Result<(Vec<ExpCoords>, usize, IkStatus), IkError> {
    let n = robot.dof();
    let mut jac = Matrix6xX::zeros(n);
    let mut q = start;
    project_to_limits(robot, &mut q);
    let tol = settings.tolerances;
    let mut mu = 1e-6;
    for it in 0..settings.max_iterations {
        let (e, ep, eo) = linearise(robot, target, &q, &settings.weights, &mut jac)?;
        if ep < tol.position && eo < tol.orientation {
            return Ok((q, it, IkStatus::Converged));
        }
        let rows = e.len();
        let j = jac.rows(0, rows).clone_owned();
        let jtj = j.transpose() * &j;
        let cost = e.norm_squared();
        let mut accepted = false;
        // The decrease of the weighted squared error that the linearised model predicts for
        // the least-damped QP step at this iterate.
        let mut predicted: Option<Real> = None;
        for _ in 0..8 {
            let mut h = jtj.clone();
            for k in 0..n {
                h[(k, k)] += mu * (1.0 + jtj[(k, k)]);
            }
            let qp = Qp {
                h,
                g: -(j.transpose() * &e),
                eq: None,
                robot,
                q: &q,
                trust: Some((settings.trust_length, settings.trust_angle)),
                linear_cones: false,
            };
            if let Some(d) = qp.solve() {
                predicted.get_or_insert_with(|| cost - (&e - &j * &d).norm_squared());
                let cand = step_config(robot, &q, &d);
                let (e2, ..) = linearise(robot, target, &cand, &settings.weights, &mut jac)?;
                if e2.norm_squared() < cost {
                    q = cand;
                    mu = (mu / 3.0).max(1e-12);
                    accepted = true;
                    // The step is tiny: a constrained stationary point.
                    if d.amax() < settings.step_tolerance {
                        return Ok((q, it + 1, IkStatus::Infeasible));
                    }
                    break;
                }
            }
            mu *= 8.0;
        }
        if !accepted {
            // |e| − |e'| = (|e|² − |e'|²) / (|e| + |e'|) ≤ predicted / |e|: below the weighted
            // tolerance, no step of the model can bring the pose meaningfully closer.
            let tol_w = weighted_tolerance(target, &settings.tolerances, &settings.weights);
            let stationary = predicted.is_some_and(|p| p < cost.sqrt() * tol_w);
            let status = if stationary {
                IkStatus::Infeasible
            } else {
                IkStatus::Stalled
            };
            return Ok((q, it + 1, status));
        }
    }
    let (_, ep, eo) = linearise(robot, target, &q, &settings.weights, &mut jac)?;
    let status = if ep < tol.position && eo < tol.orientation {
        IkStatus::Converged
    } else {
        IkStatus::IterationLimit
    };
    Ok((q, settings.max_iterations, status))
}

/// Tendon-space cost `½ |D (l + L d) − c|²` pieces for Costs 2 and 3: returns (H, g).
fn tendon_cost(
    robot: &Robot,
    q: &[ExpCoords],
    cost: Cost,
    previous: &[[Real; 3]],
) -> (DMatrix<Real>, DVector<Real>) {
    let n = robot.dof();
    let mut h = DMatrix::zeros(n, n);
    let mut g = DVector::zeros(n);
    for (i, e) in q.iter().enumerate() {
        let Some(map) = robot.tendon_map(i) else {
            continue;
        };
        let l = map.lengths(e);
        let jl = map.length_jacobian(e);
        // Residual rows r = D l − c and their Jacobian D L (per section).
        let (d, c): (Vec<[Real; 3]>, Vec<Real>) = match cost {
            Cost::MinCurvature => (
                vec![[1.0, -1.0, 0.0], [1.0, 0.0, -1.0], [0.0, 1.0, -1.0]],
                vec![0.0; 3],
            ),
            _ => (
                vec![[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
                previous[i].to_vec(),
            ),
        };
        for (row, ck) in d.iter().zip(&c) {
            let r = row[0] * l[0] + row[1] * l[1] + row[2] * l[2] - ck;
            let grad: Vec<Real> = (0..3)
                .map(|col| row[0] * jl[(0, col)] + row[1] * jl[(1, col)] + row[2] * jl[(2, col)])
                .collect();
            for a in 0..3 {
                g[3 * i + a] += 2.0 * r * grad[a];
                for b2 in 0..3 {
                    h[(3 * i + a, 3 * i + b2)] += 2.0 * grad[a] * grad[b2];
                }
            }
        }
    }
    (h, g)
}

/// Gauss–Newton restoration of the pose after a manifold step (minimum-norm corrections);
/// true when the pose is back within a tenth of the tolerances.
fn restore(
    robot: &Robot,
    target: &IkTarget,
    cand: &mut Vec<ExpCoords>,
    settings: &SqpSettings,
    jac: &mut Matrix6xX<Real>,
) -> Result<bool, IkError> {
    let tol = settings.tolerances;
    for _ in 0..4 {
        let (e2, ep, eo) = linearise(robot, target, cand, &settings.weights, jac)?;
        if ep < 0.1 * tol.position && eo < 0.1 * tol.orientation {
            return Ok(true);
        }
        let j2 = jac.rows(0, e2.len()).clone_owned();
        let Some(chol) = (&j2 * j2.transpose()).cholesky() else {
            return Ok(false);
        };
        let corr = j2.transpose() * chol.solve(&e2);
        *cand = step_config(robot, cand, &corr);
    }
    let (_, ep, eo) = linearise(robot, target, cand, &settings.weights, jac)?;
    Ok(ep < 0.1 * tol.position && eo < 0.1 * tol.orientation)
}

/// Costs 2 and 3 on the pose manifold, from a configuration that reaches the pose.
fn manifold_sqp(
    robot: &Robot,
    target: &IkTarget,
    start: Vec<ExpCoords>,
    previous: &[[Real; 3]],
    settings: &SqpSettings,
) -> Result<(Vec<ExpCoords>, usize), IkError> {
    let n = robot.dof();
    let mut jac = Matrix6xX::zeros(n);
    let mut q = start;
    let mut iterations = 0;
    for _ in 0..settings.max_iterations {
        iterations += 1;
        let (e, ..) = linearise(robot, target, &q, &settings.weights, &mut jac)?;
        let rows = e.len();
        let j = jac.rows(0, rows).clone_owned();
        let (mut h, g) = tendon_cost(robot, &q, settings.cost, previous);
        // Proximal term ½ μ |d|²: keeps H positive definite (Cost 2 does not see s) and keeps
        // the steps short; it vanishes at a fixed point (d = 0), so it does not move optima.
        let mu = 1e-3 * h.trace() / n as Real + 1e-12;
        for k in 0..n {
            h[(k, k)] += mu;
        }
        let qp = Qp {
            h,
            g,
            eq: Some((j, e)),
            robot,
            q: &q,
            trust: None,
            linear_cones: true,
        };
        let Some(mut d) = qp.solve() else { break };
        // Trust region by uniform scaling, which keeps the direction (and J d = e for e ≈ 0).
        cap_step(&mut d, settings.trust_length, settings.trust_angle);
        // Backtrack until the Gauss–Newton restoration brings the pose back within tolerance.
        let mut accepted = None;
        let mut alpha = 1.0;
        for _ in 0..4 {
            let mut cand = step_config(robot, &q, &(&d * alpha));
            if restore(robot, target, &mut cand, settings, &mut jac)? {
                accepted = Some(cand);
                break;
            }
            alpha *= 0.5;
        }
        let Some(cand) = accepted else { break };
        q = cand;
        if alpha * d.amax() < settings.step_tolerance {
            break;
        }
    }
    Ok((q, iterations))
}

/// Solves one target with the constrained formulation of eqs. 3.7–3.8 (see the
/// [module docs](self)). `previous` is the previous solution for [`Cost::MinStep`]
/// (`initial` when `None`).
///
/// Three steps: reach the pose (`reach_pose`: damped least squares, then Cost 1's SQP where
/// that did not converge); for Cost 1, or a pose that cannot be reached, that is the answer;
/// for Costs 2 and 3, minimise the cost on the pose manifold (`manifold_sqp`) and keep the
/// result only if it still reaches the pose (`keep_on_pose`).
///
/// The reach phase starts as [`ReachSettings::seeding`] says; with the default
/// [`crate::Seeding::Nearest`] a cold start uses the robot's shared seed table
/// ([`SeedTable::shared`]).
///
/// # Errors
/// [`IkError`] for invalid settings, a non-finite target or configurations that do not fit
/// the robot.
pub fn solve_constrained(
    robot: &Robot,
    target: &IkTarget,
    initial: &[ExpCoords],
    previous: Option<&[ExpCoords]>,
    settings: &SqpSettings,
) -> Result<IkSolution, IkError> {
    solve_constrained_from(robot, target, initial, previous, settings, Table::Shared)
}

/// [`solve_constrained`] with a given seed table for its reach phase instead of the shared
/// one.
///
/// # Errors
/// As [`solve_constrained`], and [`IkError::SeedTableRobot`] when `table` was built for
/// another robot.
pub fn solve_constrained_seeded(
    robot: &Robot,
    target: &IkTarget,
    initial: &[ExpCoords],
    previous: Option<&[ExpCoords]>,
    settings: &SqpSettings,
    table: &SeedTable,
) -> Result<IkSolution, IkError> {
    solve_constrained_from(
        robot,
        target,
        initial,
        previous,
        settings,
        Table::Given(table),
    )
}

pub(crate) fn solve_constrained_from(
    robot: &Robot,
    target: &IkTarget,
    initial: &[ExpCoords],
    previous: Option<&[ExpCoords]>,
    settings: &SqpSettings,
    table: Table<'_>,
) -> Result<IkSolution, IkError> {
    check_input(robot, target, initial, previous, settings)?;
    let reach = reach_pose(robot, target, initial, settings, table)?;
    if settings.cost == Cost::PoseError || reach.status != IkStatus::Converged {
        return solution(
            robot,
            target,
            &reach.q,
            reach.status,
            reach.iterations,
            reach.restarts,
        );
    }
    let previous = robot
        .tendon_lengths(previous.unwrap_or(initial))
        .map_err(IkError::Initial)?;
    let (q, iterations) = manifold_sqp(robot, target, reach.q.clone(), &previous, settings)?;
    keep_on_pose(robot, target, q, iterations, reach, settings)
}

/// Refuses invalid settings, a non-finite target and configurations that do not fit the robot.
fn check_input(
    robot: &Robot,
    target: &IkTarget,
    initial: &[ExpCoords],
    previous: Option<&[ExpCoords]>,
    settings: &SqpSettings,
) -> Result<(), IkError> {
    settings.validate()?;
    target.check()?;
    check_initial(robot, initial)?;
    if let Some(p) = previous {
        check_initial(robot, p)?;
    }
    Ok(())
}

/// Where the pose-reaching step ended.
struct Reach {
    /// The configuration that reaches the pose, or the closest one found.
    q: Vec<ExpCoords>,
    /// [`IkStatus::Converged`] when `q` is within the tolerances, else how Cost 1's SQP ended.
    status: IkStatus,
    /// Iterations of both solvers.
    iterations: usize,
    /// Restarts of the damped least squares.
    restarts: usize,
}

/// Reaches the pose with damped least squares (fast, with restarts) at half the tolerances;
/// where that does not converge, Cost 1's SQP with the exact limit cones polishes its best
/// iterate or finds the closest reachable pose.
fn reach_pose(
    robot: &Robot,
    target: &IkTarget,
    initial: &[ExpCoords],
    settings: &SqpSettings,
    table: Table<'_>,
) -> Result<Reach, IkError> {
    let dls = solve_dls_from(robot, target, initial, &settings.reach_dls(), table)?;
    let start: Vec<ExpCoords> = dls.config.iter().map(|a| a.to_exp()).collect();
    if dls.converged() {
        return Ok(Reach {
            q: start,
            status: IkStatus::Converged,
            iterations: dls.iterations,
            restarts: dls.restarts,
        });
    }
    let (q, iterations, status) = pose_error_sqp(robot, target, start, settings)?;
    Ok(Reach {
        q,
        status,
        iterations: dls.iterations + iterations,
        restarts: dls.restarts,
    })
}

/// The manifold result `q` if it still reaches the pose within the tolerances, else the
/// reaching configuration; both count every iteration.
fn keep_on_pose(
    robot: &Robot,
    target: &IkTarget,
    q: Vec<ExpCoords>,
    iterations: usize,
    reach: Reach,
    settings: &SqpSettings,
) -> Result<IkSolution, IkError> {
    let tol = settings.tolerances;
    let iterations = reach.iterations + iterations;
    let sol = solution(
        robot,
        target,
        &q,
        IkStatus::Converged,
        iterations,
        reach.restarts,
    )?;
    if sol.position_error < tol.position && sol.orientation_error < tol.orientation {
        Ok(sol)
    } else {
        solution(
            robot,
            target,
            &reach.q,
            IkStatus::Converged,
            iterations,
            reach.restarts,
        )
    }
}
