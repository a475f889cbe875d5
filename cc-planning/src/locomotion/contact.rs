//! Contacts on the ground plane and the quasi-static rigid-body step: the planar motion that
//! minimises the power dissipated by Coulomb friction (a second-order cone program, clarabel).
//!
//! # The problem
//! A body changes its shape slowly on a horizontal plane. Over one step, contact `k` (at
//! `r_k` from the body's reference point, world axes) moves by `δu_k` because of the shape
//! change alone; the body's rigid motion `z = (Δx, Δy, Δθ)` adds `Δ + Δθ ẑ × r_k`, so the
//! contact slides by `w_k = Δ + Δθ J r_k + δu_k` (`J r = (−r_y, r_x)`). Each contact has an
//! elliptic Coulomb limit surface in its own axes (rolling direction `e_r`, lateral `e_l`):
//! the friction force `f_k` satisfies `(f·e_r / μ_r)² + (f·e_l / μ_l)² ≤ N_k²`, and the
//! maximum-dissipation principle makes the dissipated work `N_k ‖D w_k‖`, `D = diag(μ_r, μ_l)`
//! in contact axes. Without inertia, the rigid motion is the one that balances the friction
//! forces and moments, which is the minimiser of the total dissipated work
//!
//! ```text
//! minimise  Σ_k N_k ‖D_k E_kᵀ w_k(z)‖         (E_k = [e_r e_l])
//! ```
//!
//! (its optimality conditions are `Σ f_k = 0`, `Σ r_k × f_k = 0` with every `f_k` on its limit
//! surface, opposing its sliding). The cost is convex; as an SOCP it reads: minimise `Σ N_k t_k`
//! subject to `(t_k, μ_r e_r·w_k, μ_l e_l·w_k) ∈ Q³`. A passive wheel is the case `μ_r ≪ μ_l`
//! (rolling resistance against sideways sliding); an isotropic contact has `μ_r = μ_l`.
//!
//! A tiny quadratic term `ε ‖z‖²/2` (ε = 10⁻⁹ of the scaled problem) makes the minimiser unique
//! when the contacts leave a direction free (a single contact leaves rotation about it free);
//! it moves a sliding solution by a relative 10⁻⁹ and a sticking one not at all. The problem is
//! scaled so that its variables are of order one: displacements by the largest `|δu_k|`, the
//! rotation by the loads' radius of gyration.
//!
//! # Sticking contacts
//! At the minimum either every loaded contact slides, and the cost is smooth there (Newton's
//! method from the viscous guess, certified by a vanishing gradient), or some contact sticks
//! (`y_k = 0`, a kink of the cost). Sidewinding mostly pivots about one planted contact, so
//! before the cone program [`quasi_static_step`] tries that case directly: it fixes contact `j`
//! (`M_j z + c_j = 0`, two equations; with both coefficients positive the motions that keep it
//! fixed are a line `z_p + t n`, `n` the cross product of `M_j`'s rows), minimises the rest of
//! the cost along the line (Newton's method on the increasing slope, kept inside the bracket of
//! its sign changes), and certifies the point: it is the global minimum of the convex cost when
//! the sticking contact's friction can balance the others, `n_j M_jᵀ λ = −∇(Σ_{k≠j} n_k ‖y_k‖)`
//! with `‖λ‖ ≤ 1` (the subgradient condition; `λ` scaled by the limit surface is the contact's
//! friction direction). It tries the three contacts nearest to sticking at Newton's last
//! iterate. On the default sidewinding run (10 s at 100 Hz, 1551 solves with the parts of its
//! tipping steps) 95 % of the solves are certified this way and 2 % go to clarabel; on the certified steps clarabel's own answer costs more
//! every time (by 6·10⁻¹³ to 3·10⁻⁹ of the cost, its 10⁻⁸ tolerance) and lies 6·10⁻⁷ of the
//! step's scale away (median; 5·10⁻⁴ at most, along directions in which the cost is flat), so
//! the shortcut changes a run only by the cone program's own error (measured when this was
//! written: 3·10⁻⁷ of the sidewinding speed).
//!
//! The friction forces are read from the dual variables of the cones; [`PlanarStep::force_residual`]
//! and [`PlanarStep::moment_residual`] are the measured imbalance.

use cc_kinematics::Real;
use cc_kinematics::nalgebra::{Matrix2, Matrix2x3, Matrix3, Vector2, Vector3};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, SecondOrderConeT, SolverStatus, SupportedConeT,
};
use serde::{Deserialize, Serialize};

use crate::PlanError;

/// The Coulomb coefficients of one contact in its own axes (dimensionless).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContactFriction {
    /// Coefficient along the rolling direction `e_r` (a wheel's rolling resistance).
    pub rolling: Real,
    /// Coefficient across it (a wheel's sideways sliding).
    pub lateral: Real,
}

impl ContactFriction {
    /// The same coefficient in every direction.
    pub const fn isotropic(mu: Real) -> Self {
        Self {
            rolling: mu,
            lateral: mu,
        }
    }
}

/// One contact of a step, in world axes on the ground plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    /// Position relative to the body's reference point, m.
    pub position: Vector2<Real>,
    /// Displacement of the contact point during the step due to the shape change alone, m.
    pub shape_displacement: Vector2<Real>,
    /// Unit rolling direction `e_r` (any unit vector for an isotropic contact).
    pub rolling_direction: Vector2<Real>,
    /// Normal force, N (contacts with `N ≤ 0` carry nothing and are skipped).
    pub normal_force: Real,
    /// Friction coefficients.
    pub friction: ContactFriction,
}

/// How the step's cone program ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StepStatus {
    /// Clarabel reached its tolerances.
    Solved,
    /// Clarabel reached its reduced tolerances.
    AlmostSolved,
    /// Nothing to solve: no loaded contact, or no shape change (the body stays put).
    Trivial,
    /// Clarabel stopped without a solution (iteration limit, numerical trouble); the step
    /// moves the body by its best iterate.
    Failed,
}

/// The rigid-body step of the body's reference frame (world axes) and its friction forces.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanarStep {
    /// Translation of the reference point, m.
    pub translation: Vector2<Real>,
    /// Rotation about the vertical through the reference point, rad (counter-clockwise).
    pub rotation: Real,
    /// Work dissipated by friction over the step, J.
    pub dissipation: Real,
    /// Friction force on each given contact (zero for unloaded ones), N, in the order given.
    pub forces: Vec<Vector2<Real>>,
    /// `|Σ f_k|`, N.
    pub force_residual: Real,
    /// `|Σ r_k × f_k|`, N·m.
    pub moment_residual: Real,
    /// How the solve ended.
    pub status: StepStatus,
    /// Which method solved it.
    pub method: StepMethod,
    /// Iterations (Newton or interior-point).
    pub iterations: u32,
}

/// Relative weight of the regularising term (see the module docs).
const REGULARISATION: Real = 1e-9;

/// How many contacts [`quasi_static_step`] tries as the sticking one before it calls the cone
/// program (the nearest to sticking at Newton's last iterate first).
const STICKING_TRIES: usize = 3;

/// Which method produced a step.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StepMethod {
    /// Newton's method on the smooth cost, certified: every loaded contact slides, so the
    /// cost is differentiable at the point found and its gradient vanishes there (a convex
    /// function's global minimum).
    Newton,
    /// Newton's method on the motions that keep one contact fixed (it sticks) while every
    /// other one slides, certified: stationary along those motions, and the sticking
    /// contact's friction, inside its limit surface, balances the others (the optimality
    /// conditions of the convex problem, so its global minimum).
    NewtonSticking,
    /// The cone program, solved by clarabel (more than one contact sticks, or neither Newton
    /// method certified).
    Conic,
    /// Nothing to solve.
    None,
}

/// The cone program's answer: the scaled motion, how it ended, its iterations and the
/// cones' dual vectors.
type ConicSolution = (Vector3<Real>, StepStatus, u32, Vec<[Real; 2]>);

/// A certified shortcut's answer: the scaled motion, the method, its iterations and the
/// contacts' scaled friction directions times their load shares.
type ShortcutSolution = (Vector3<Real>, StepMethod, u32, Vec<[Real; 2]>);

/// The step problem in scaled variables `z = (Δx/σ, Δy/σ, Δθ L/σ)` (module docs): per loaded
/// contact its share `n_k` of the load and `y_k = M_k z + c_k`, the scaled `D E^T w_k`.
struct Scaled {
    loaded: Vec<usize>,
    share: Vec<Real>,
    m: Vec<[[Real; 3]; 2]>,
    c: Vec<[Real; 2]>,
    scale: Real,
    gyration: Real,
    total: Real,
}

impl Scaled {
    fn new(contacts: &[Contact]) -> Option<Self> {
        let loaded: Vec<usize> = (0..contacts.len())
            .filter(|&k| contacts[k].normal_force > 0.0)
            .collect();
        let scale = loaded
            .iter()
            .map(|&k| contacts[k].shape_displacement.norm())
            .fold(0.0, Real::max);
        if loaded.is_empty() || scale == 0.0 {
            return None;
        }
        let total: Real = loaded.iter().map(|&k| contacts[k].normal_force).sum();
        // Radius of gyration of the loads about the reference point: the length that turns
        // the rotation into a displacement of the same order as the translation.
        let gyration = (loaded
            .iter()
            .map(|&k| contacts[k].normal_force * contacts[k].position.norm_squared())
            .sum::<Real>()
            / total)
            .sqrt()
            .max(1e-6);
        let mut out = Self {
            share: Vec::with_capacity(loaded.len()),
            m: Vec::with_capacity(loaded.len()),
            c: Vec::with_capacity(loaded.len()),
            loaded,
            scale,
            gyration,
            total,
        };
        for &k in &out.loaded {
            let ct = &contacts[k];
            let er = ct.rolling_direction;
            let el = Vector2::new(-er.y, er.x);
            let jr = Vector2::new(-ct.position.y, ct.position.x) / gyration;
            let du = ct.shape_displacement / scale;
            let row = |mu: Real, e: Vector2<Real>| [mu * e.x, mu * e.y, mu * e.dot(&jr)];
            out.share.push(ct.normal_force / total);
            out.m
                .push([row(ct.friction.rolling, er), row(ct.friction.lateral, el)]);
            out.c.push([
                ct.friction.rolling * er.dot(&du),
                ct.friction.lateral * el.dot(&du),
            ]);
        }
        Some(out)
    }

    fn y(&self, j: usize, z: &Vector3<Real>) -> Vector2<Real> {
        let m = &self.m[j];
        Vector2::new(
            m[0][0] * z.x + m[0][1] * z.y + m[0][2] * z.z + self.c[j][0],
            m[1][0] * z.x + m[1][1] * z.y + m[1][2] * z.z + self.c[j][1],
        )
    }

    fn mat(&self, j: usize) -> Matrix2x3<Real> {
        let m = &self.m[j];
        Matrix2x3::new(m[0][0], m[0][1], m[0][2], m[1][0], m[1][1], m[1][2])
    }

    fn cost(&self, z: &Vector3<Real>) -> Real {
        (0..self.loaded.len())
            .map(|j| self.share[j] * self.y(j, z).norm())
            .sum::<Real>()
            + 0.5 * REGULARISATION * z.norm_squared()
    }

    /// Newton's method from the viscous (least-squares) guess: `Ok` only when certified, else
    /// `Err` with the last iterate (`None` when even the guess could not be formed).
    fn newton(&self) -> Result<(Vector3<Real>, u32), Option<Vector3<Real>>> {
        let k = self.loaded.len();
        // Least squares: minimise Σ n ‖M z + c‖².
        let mut h = Matrix3::identity() * REGULARISATION;
        let mut g = Vector3::zeros();
        for j in 0..k {
            let m = self.mat(j);
            h += m.transpose() * m * self.share[j];
            g += m.transpose() * Vector2::new(self.c[j][0], self.c[j][1]) * self.share[j];
        }
        let mut z = -(h.try_inverse().ok_or(None)? * g);
        let mut f = self.cost(&z);
        for it in 1..=40u32 {
            let mut h = Matrix3::identity() * REGULARISATION;
            let mut g = z * REGULARISATION;
            let mut smallest = Real::INFINITY;
            for j in 0..k {
                let y = self.y(j, &z);
                let r = y.norm();
                smallest = smallest.min(r);
                if r < 1e-14 {
                    return Err(Some(z));
                }
                let m = self.mat(j);
                let u = y / r;
                g += m.transpose() * u * self.share[j];
                let p = (Matrix2::identity() - u * u.transpose()) * (self.share[j] / r);
                h += m.transpose() * p * m;
            }
            // Certified optimum: smooth there (every contact slides by more than 1e-7 of
            // the step's scale) and stationary to 1e-12 (the cost is of order one).
            if g.norm() <= 1e-12 && smallest > 1e-7 {
                return Ok((z, it));
            }
            let Some(inv) = h.try_inverse() else {
                return Err(Some(z));
            };
            let d = -(inv * g);
            let mut t = 1.0;
            loop {
                let cand = z + d * t;
                let fc = self.cost(&cand);
                if fc <= f + 1e-4 * t * g.dot(&d) {
                    z = cand;
                    f = fc;
                    break;
                }
                t *= 0.5;
                if t < 1e-10 {
                    return Err(Some(z));
                }
            }
        }
        Err(Some(z))
    }

    /// The minimum with contact `j` sticking (`y_j = 0`) and every other contact sliding,
    /// from `guess`; `Some((z, iterations, λ))` only when certified (module docs, «Sticking
    /// contacts»), `λ` the sticking contact's friction direction (norm ≤ 1).
    fn sticking(
        &self,
        j: usize,
        guess: &Vector3<Real>,
    ) -> Option<(Vector3<Real>, u32, Vector2<Real>)> {
        let mj = self.mat(j);
        let cj = Vector2::new(self.c[j][0], self.c[j][1]);
        let gram = mj * mj.transpose();
        // Rank 2 (both coefficients positive): the motions keeping the contact fixed are the
        // line z_p + t n, n the rows' cross product.
        let gram_inv = gram.try_inverse()?;
        let n = Vector3::new(mj[(0, 0)], mj[(0, 1)], mj[(0, 2)]).cross(&Vector3::new(
            mj[(1, 0)],
            mj[(1, 1)],
            mj[(1, 2)],
        ));
        let n = n.try_normalize(1e-12)?;
        let zp = -(mj.transpose() * (gram_inv * cj));
        let on_line = |t: Real| zp + n * t;
        let k = self.loaded.len();
        // Slope and curvature of the cost along the line, and the smallest other sliding.
        let along = |t: Real| -> Option<(Real, Real, Vector3<Real>, Real)> {
            let z = on_line(t);
            let mut g = z * REGULARISATION;
            let mut h = REGULARISATION;
            let mut smallest = Real::INFINITY;
            for i in (0..k).filter(|&i| i != j) {
                let y = self.y(i, &z);
                let r = y.norm();
                smallest = smallest.min(r);
                if r < 1e-14 {
                    return None;
                }
                let m = self.mat(i);
                let u = y / r;
                g += m.transpose() * u * self.share[i];
                let mn = m * n;
                h += (mn.norm_squared() - u.dot(&mn).powi(2)) * self.share[i] / r;
            }
            Some((g.dot(&n), h, g, smallest))
        };
        // The slope is increasing (a convex cost): Newton's method on it, kept inside the
        // bracket of the sign changes seen so far (bisection when a step leaves it).
        let mut t = n.dot(&(guess - zp));
        let (mut lo, mut hi) = (Real::NEG_INFINITY, Real::INFINITY);
        for it in 1..=60u32 {
            let (slope, h, g, smallest) = along(t)?;
            // Stationary: the Newton step is below 1e-10 of the step's scale (the cost and
            // its gradient are of order one in the scaled variables), or the bracket has
            // shrunk to rounding.
            let pinned = hi - lo <= 1e-14 * (1.0 + t.abs());
            if (slope.abs() <= 1e-10 * h || pinned) && smallest > 1e-7 {
                // Stationary on the line; optimal in all of z when the sticking contact's
                // friction can balance the rest: share_j M_jᵀ λ = −g with ‖λ‖ ≤ 1 (the
                // least-squares λ leaves exactly the slope along n unbalanced).
                let lambda = -(gram_inv * (mj * g)) / self.share[j];
                return (lambda.norm() <= 1.0).then_some((on_line(t), it, lambda));
            }
            if slope < 0.0 {
                lo = t;
            } else {
                hi = t;
            }
            let newton = t - slope / h;
            t = if newton > lo && newton < hi {
                newton
            } else {
                0.5 * (lo + hi)
            };
            if !t.is_finite() {
                return None;
            }
        }
        None
    }

    /// Newton, then the sticking contacts nearest to sticking at Newton's last iterate
    /// ([`STICKING_TRIES`] of them): the first certified answer with its duals, or `None`.
    fn shortcut(&self) -> Option<ShortcutSolution> {
        let guess = match self.newton() {
            Ok((z, it)) => {
                let duals = (0..self.loaded.len())
                    .map(|j| {
                        let u = self.y(j, &z).normalize() * self.share[j];
                        [u.x, u.y]
                    })
                    .collect();
                return Some((z, StepMethod::Newton, it, duals));
            }
            Err(guess) => guess?,
        };
        let mut order: Vec<(Real, usize)> = (0..self.loaded.len())
            .map(|j| (self.y(j, &guess).norm(), j))
            .collect();
        order.sort_by(|a, b| a.0.total_cmp(&b.0));
        for &(_, j) in order.iter().take(STICKING_TRIES) {
            if let Some((z, it, lambda)) = self.sticking(j, &guess) {
                let duals = (0..self.loaded.len())
                    .map(|i| {
                        let u = if i == j {
                            lambda
                        } else {
                            self.y(i, &z).normalize()
                        } * self.share[i];
                        [u.x, u.y]
                    })
                    .collect();
                return Some((z, StepMethod::NewtonSticking, it, duals));
            }
        }
        None
    }

    /// The cone program (module docs), solved by clarabel.
    fn conic(&self) -> Result<ConicSolution, PlanError> {
        let k = self.loaded.len();
        let n = 3 + k;
        let mut q = vec![0.0; n];
        let mut b = vec![0.0; 3 * k];
        let mut col_entries: Vec<Vec<(usize, Real)>> = vec![Vec::new(); n];
        for j in 0..k {
            q[3 + j] = self.share[j];
            let row = 3 * j;
            // s0 = t_j; (s1, s2) = M_j x + c_j.
            col_entries[3 + j].push((row, -1.0));
            for r in 0..2 {
                for (col, entries) in col_entries.iter_mut().enumerate().take(3) {
                    entries.push((row + 1 + r, -self.m[j][r][col]));
                }
                b[row + 1 + r] = self.c[j][r];
            }
        }
        let mut colptr = Vec::with_capacity(n + 1);
        let mut rowval = Vec::new();
        let mut nzval = Vec::new();
        colptr.push(0);
        for col in &col_entries {
            for &(r, v) in col {
                rowval.push(r);
                nzval.push(v);
            }
            colptr.push(rowval.len());
        }
        let a = CscMatrix::new(3 * k, n, colptr, rowval, nzval);
        let p = CscMatrix::new(
            n,
            n,
            (0..=n).map(|c| c.min(3)).collect(),
            vec![0, 1, 2],
            vec![REGULARISATION; 3],
        );
        let cones: Vec<SupportedConeT<Real>> = vec![SecondOrderConeT(3); k];
        let settings = DefaultSettings::<Real> {
            verbose: false,
            presolve_enable: false,
            max_iter: 100,
            ..DefaultSettings::default()
        };
        let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings).map_err(|_| {
            PlanError::Setting {
                name: "contacts",
                value: k as Real,
                reason: "the cone program could not be set up",
            }
        })?;
        solver.solve();
        let sol = &solver.solution;
        let status = match sol.status {
            SolverStatus::Solved => StepStatus::Solved,
            SolverStatus::AlmostSolved => StepStatus::AlmostSolved,
            _ => StepStatus::Failed,
        };
        if sol.x.iter().take(3).any(|v| !v.is_finite()) {
            return Ok((Vector3::zeros(), StepStatus::Failed, sol.iterations, vec![]));
        }
        // Clarabel's dual residual is P x + q + Aᵀ z = 0. In the t_j it gives z_j0 = n_j, in
        // the motion Σ_j M_jᵀ (z_j1, z_j2) = ε z, while the cost's gradient is
        // Σ_j n_j M_jᵀ ŷ_j + ε z: so −(z_j1, z_j2) is n_j times the unit sliding direction
        // ŷ_j of contact j (any vector of norm ≤ n_j for a sticking one).
        let duals = (0..k)
            .map(|j| [-sol.z[3 * j + 1], -sol.z[3 * j + 2]])
            .collect();
        Ok((
            Vector3::new(sol.x[0], sol.x[1], sol.x[2]),
            status,
            sol.iterations,
            duals,
        ))
    }
}

/// The quasi-static step: the planar rigid motion that minimises the friction work over the
/// step (module docs). Newton's method answers when it can certify the minimum (every
/// contact slides), then Newton's method with one contact sticking (module docs, «Sticking
/// contacts»); clarabel solves the cone program otherwise.
///
/// # Errors
/// [`PlanError::Setting`] for a non-finite position, displacement, direction or load, a
/// rolling direction that is not a unit vector (to 10⁻⁶), or a negative or non-finite
/// friction coefficient (both coefficients zero is allowed: the contact is frictionless).
///
/// # Example
/// ```
/// use cc_planning::locomotion::{Contact, ContactFriction, quasi_static_step};
/// use cc_kinematics::nalgebra::{Matrix2, Matrix2x3, Matrix3, Vector2, Vector3};
/// // Two contacts pushed sideways by the same 1 mm: the body slides back by 1 mm, nothing
/// // slides on the ground and nothing is dissipated.
/// let c = |x: f64| Contact {
///     position: Vector2::new(x, 0.0),
///     shape_displacement: Vector2::new(0.0, 1e-3),
///     rolling_direction: Vector2::new(1.0, 0.0),
///     normal_force: 1.0,
///     friction: ContactFriction { rolling: 0.05, lateral: 0.5 },
/// };
/// let step = quasi_static_step(&[c(-0.1), c(0.1)])?;
/// assert!((step.translation.y + 1e-3).abs() < 1e-9);
/// assert!(step.dissipation.abs() < 1e-9);
/// # Ok::<(), cc_planning::PlanError>(())
/// ```
pub fn quasi_static_step(contacts: &[Contact]) -> Result<PlanarStep, PlanError> {
    quasi_static_step_by(contacts, true)
}

/// [`quasi_static_step`], always through the cone program (no Newton shortcuts): the reference
/// the shortcuts are tested against.
///
/// # Errors
/// As [`quasi_static_step`].
pub fn quasi_static_step_conic(contacts: &[Contact]) -> Result<PlanarStep, PlanError> {
    quasi_static_step_by(contacts, false)
}

fn quasi_static_step_by(contacts: &[Contact], newton: bool) -> Result<PlanarStep, PlanError> {
    for c in contacts {
        check_contact(c)?;
    }
    let Some(prob) = Scaled::new(contacts) else {
        return Ok(PlanarStep {
            translation: Vector2::zeros(),
            rotation: 0.0,
            dissipation: 0.0,
            forces: vec![Vector2::zeros(); contacts.len()],
            force_residual: 0.0,
            moment_residual: 0.0,
            status: StepStatus::Trivial,
            method: StepMethod::None,
            iterations: 0,
        });
    };
    let shortcut = if newton { prob.shortcut() } else { None };
    let (z, status, method, iterations, duals) = match shortcut {
        Some((z, method, it, duals)) => (z, StepStatus::Solved, method, it, duals),
        None => {
            let (z, status, it, duals) = prob.conic()?;
            (z, status, StepMethod::Conic, it, duals)
        }
    };
    let translation = Vector2::new(z.x, z.y) * prob.scale;
    let rotation = z.z * prob.scale / prob.gyration;
    let mut forces = vec![Vector2::zeros(); contacts.len()];
    let mut sum_f: Vector2<Real> = Vector2::zeros();
    let mut sum_m = 0.0;
    let mut dissipation = 0.0;
    for (j, &k) in prob.loaded.iter().enumerate() {
        let c = &contacts[k];
        let er = c.rolling_direction;
        let el = Vector2::new(-er.y, er.x);
        if let Some(d) = duals.get(j) {
            let f =
                -(er * (c.friction.rolling * d[0]) + el * (c.friction.lateral * d[1])) * prob.total;
            forces[k] = f;
            sum_f += f;
            sum_m += c.position.x * f.y - c.position.y * f.x;
        }
        let w = translation
            + Vector2::new(-c.position.y, c.position.x) * rotation
            + c.shape_displacement;
        let wr = c.friction.rolling * er.dot(&w);
        let wl = c.friction.lateral * el.dot(&w);
        dissipation += c.normal_force * (wr * wr + wl * wl).sqrt();
    }
    Ok(PlanarStep {
        translation,
        rotation,
        dissipation,
        forces,
        force_residual: sum_f.norm(),
        moment_residual: sum_m.abs(),
        status,
        method,
        iterations,
    })
}

fn check_contact(c: &Contact) -> Result<(), PlanError> {
    use cc_kinematics::param::{finite, non_negative};
    for v in [c.position.x, c.position.y] {
        finite("contact.position [m]", v)?;
    }
    for v in [c.shape_displacement.x, c.shape_displacement.y] {
        finite("contact.shape_displacement [m]", v)?;
    }
    finite("contact.normal_force [N]", c.normal_force)?;
    non_negative("contact.friction.rolling", c.friction.rolling)?;
    non_negative("contact.friction.lateral", c.friction.lateral)?;
    let norm = c.rolling_direction.norm();
    if !norm.is_finite() || (norm - 1.0).abs() > 1e-6 {
        return Err(PlanError::Setting {
            name: "contact.rolling_direction (norm)",
            value: norm,
            reason: "must be a unit vector",
        });
    }
    Ok(())
}
