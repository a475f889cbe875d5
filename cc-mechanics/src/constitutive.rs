//! Strains of a cross-section from the wrench that crosses it, tendons included.
//!
//! A cut through the robot at reference arc length `s` severs the backbone and every tendon
//! that runs through `s`. The *total* internal wrench `(n, m)` transmitted across the cut
//! (world frame, moment about the backbone point) balances the external loads distal to it;
//! tendon tensions are internal to that free body and do not appear. The backbone carries
//! the total minus what the severed tendons carry. With `w_i = v + u × r_i + r_i'` the body-
//! frame tangent of tendon `i` (unnormalised, Rucker & Webster 2011 eq. 9) and `t_i = w_i/|w_i|`,
//! in the body frame:
//!
//! ```text
//! F(z) = K (z − z*) + Σ τ_i [t_i ; r_i × t_i] − [Rᵀn ; Rᵀm] = 0,   z = (v, u)
//! ```
//!
//! `F` is the gradient of `½ (z − z*)ᵀ K (z − z*) + Σ τ_i |w_i(z)| − yᵀz`, which is strictly
//! convex (a positive definite quadratic plus norms of affine maps with `τ_i ≥ 0`): the strains
//! are unique and Newton's method with a descent safeguard finds them. Its Jacobian
//!
//! ```text
//! ∂F/∂z = K + Σ τ_i/|w_i| Bᵢᵀ (I − t_i t_iᵀ) Bᵢ,   Bᵢ = [I, −[r_i]×]
//! ```
//!
//! is symmetric positive definite (Cholesky). This is the algebraic form of Rucker & Webster's
//! tendon coupling: differentiating `F(z(s)) = y(s)` along `s` gives their linear system for
//! `(v', u')`. Solving it algebraically at every point keeps the force balance exact.

use cc_kinematics::nalgebra::Vector6;
use cc_kinematics::{Real, Vec3};

/// A tendon at one point: body-frame position, its arc-length derivative and its tension.
#[derive(Clone, Copy, Debug)]
pub(crate) struct TendonAt {
    pub(crate) r: Vec3,
    pub(crate) dr: Vec3,
    pub(crate) tension: Real,
}

/// How `∂F/∂z` was factorised at the solution, for the variational equations.
#[derive(Clone, Copy, Debug)]
#[allow(clippy::large_enum_variant)] // Copy, on the stack, one per evaluation: no boxing wanted
pub(crate) enum Factor {
    /// No tensioned tendon: `∂F/∂z = K`.
    Diagonal,
    /// `∂F/∂z` with tendons.
    Dense(Chol6),
}

impl Factor {
    /// `(∂F/∂z)⁻¹ rhs`.
    #[inline]
    pub(crate) fn solve(&self, k: &[Real; 6], rhs: &Vector6<Real>) -> Vector6<Real> {
        match self {
            Self::Diagonal => Vector6::from_fn(|i, _| rhs[i] / k[i]),
            Self::Dense(c) => c.solve(rhs),
        }
    }
}

/// `L D Lᵀ` factors (unit lower triangle, row-major) of a symmetric positive definite 6 × 6
/// matrix, written out on arrays: this solve runs at every integration stage.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Chol6 {
    l: [[Real; 6]; 6],
    inv_d: [Real; 6],
}

impl Chol6 {
    /// Factorises the lower triangle of `a`; `None` unless it is positive definite.
    #[inline]
    fn new(a: &[[Real; 6]; 6]) -> Option<Self> {
        let mut l = [[0.0; 6]; 6];
        let mut d = [0.0; 6];
        let mut inv_d = [0.0; 6];
        for i in 0..6 {
            // l[i][j] d[j] for j < i, kept in `ld` to avoid recomputing.
            let mut ld = [0.0; 6];
            for j in 0..i {
                let mut sum = a[i][j];
                for k in 0..j {
                    sum -= ld[k] * l[j][k];
                }
                ld[j] = sum;
                l[i][j] = sum * inv_d[j];
            }
            let mut di = a[i][i];
            for k in 0..i {
                di -= ld[k] * l[i][k];
            }
            if di.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
                return None;
            }
            d[i] = di;
            inv_d[i] = 1.0 / di;
            l[i][i] = 1.0;
        }
        Some(Self { l, inv_d })
    }

    /// `A⁻¹ b`.
    #[inline]
    #[allow(clippy::needless_range_loop)] // triangular solves read best with indices
    fn solve(&self, b: &Vector6<Real>) -> Vector6<Real> {
        let mut y = [0.0; 6];
        for i in 0..6 {
            let mut sum = b[i];
            for k in 0..i {
                sum -= self.l[i][k] * y[k];
            }
            y[i] = sum;
        }
        let mut x = [0.0; 6];
        for i in (0..6).rev() {
            let mut sum = y[i] * self.inv_d[i];
            for k in i + 1..6 {
                sum -= self.l[k][i] * x[k];
            }
            x[i] = sum;
        }
        Vector6::from_column_slice(&x)
    }
}

/// Why the strains could not be found (non-finite input or no convergence).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct StrainFailure;

/// Maximum Newton iterations of the strain solve (quadratic convergence from the previous
/// point's strains needs 2–3; the cap only matters for garbage input).
const MAX_NEWTON: usize = 40;

/// Newton stops after a step below this, relative to `max(1, |z|∞)`, when the variational
/// equations need the Jacobian: the error left after the step is of order its square (1e-18),
/// and the Jacobian, taken before that step, is within 1e-9 × (tendon coupling, ≤ 0.1 here)
/// of the one at the solution.
const STEP_TOLERANCE: Real = 1e-9;

/// ... and when only the strains matter (shots without variational columns): the error left
/// after a step of 1e-6 is below (coupling ≤ 0.1) × 1e-12 relative.
const STEP_TOLERANCE_VALUE_ONLY: Real = 1e-6;

/// Solves `F(z) = y` for `z = (v, u)`, starting from `z` (the previous point's strains) and
/// overwriting it. Writes `|w_i|` (the tendon length per unit reference length) into
/// `speeds`. Returns the factorisation of `∂F/∂z` at the solution.
pub(crate) fn solve_strains(
    exact_jacobian: bool,
    k: &[Real; 6],
    zstar: &[Real; 6],
    tendons: &[TendonAt],
    y: &Vector6<Real>,
    z: &mut Vector6<Real>,
    speeds: &mut [Real],
) -> Result<Factor, StrainFailure> {
    let tensioned = tendons.iter().any(|t| t.tension > 0.0);
    if !tensioned {
        for i in 0..6 {
            z[i] = zstar[i] + y[i] / k[i];
        }
        for (t, sp) in tendons.iter().zip(speeds.iter_mut()) {
            *sp = tendon_tangent(z, t).norm();
        }
        return if z.iter().all(|x| x.is_finite()) {
            Ok(Factor::Diagonal)
        } else {
            Err(StrainFailure)
        };
    }
    if !z.iter().all(|x| x.is_finite()) {
        *z = Vector6::from_fn(|i, _| zstar[i] + y[i] / k[i]);
    }
    for _ in 0..MAX_NEWTON {
        let scale = z.amax().max(1.0);
        let (f, jac, phi) = evaluate(k, zstar, tendons, y, z, true);
        let chol = Chol6::new(&jac.ok_or(StrainFailure)?).ok_or(StrainFailure)?;
        let step = -chol.solve(&f);
        if !step.iter().all(|x| x.is_finite()) {
            return Err(StrainFailure);
        }
        let size = step.amax();
        // Descent safeguard on the convex potential, only for large steps (a poor start):
        // from the previous point's strains Newton's full step is right, and near the
        // solution the potential is flat to rounding anyway.
        let mut alpha = 1.0;
        if size > 1e-2 * scale {
            let slope = f.dot(&step);
            for _ in 0..30 {
                let trial = *z + step * alpha;
                let (_, _, phi_t) = evaluate(k, zstar, tendons, y, &trial, false);
                if phi_t <= phi + 1e-4 * alpha * slope {
                    break;
                }
                alpha *= 0.5;
            }
        }
        *z += step * alpha;
        let stop = if exact_jacobian {
            STEP_TOLERANCE
        } else {
            STEP_TOLERANCE_VALUE_ONLY
        };
        if size <= stop * scale {
            for (t, sp) in tendons.iter().zip(speeds.iter_mut()) {
                *sp = tendon_tangent(z, t).norm();
            }
            return Ok(Factor::Dense(chol));
        }
    }
    Err(StrainFailure)
}

/// `w = v + u × r + r'`.
#[inline]
fn tendon_tangent(z: &Vector6<Real>, t: &TendonAt) -> Vec3 {
    let v = Vec3::new(z[0], z[1], z[2]);
    let u = Vec3::new(z[3], z[4], z[5]);
    v + u.cross(&t.r) + t.dr
}

/// `F(z)`, optionally `∂F/∂z` (lower triangle), and the potential whose gradient `F` is.
#[inline]
#[allow(clippy::needless_range_loop)] // the index loops mirror the block formulas
fn evaluate(
    k: &[Real; 6],
    zstar: &[Real; 6],
    tendons: &[TendonAt],
    y: &Vector6<Real>,
    z: &Vector6<Real>,
    with_jacobian: bool,
) -> (Vector6<Real>, Option<[[Real; 6]; 6]>, Real) {
    let mut f = Vector6::zeros();
    let mut phi = 0.0;
    for i in 0..6 {
        let d = z[i] - zstar[i];
        f[i] = k[i] * d - y[i];
        phi += 0.5 * k[i] * d * d - y[i] * z[i];
    }
    // Tendon part of ∂F/∂z: Σ c_i (BᵢᵀBᵢ − q_i q_iᵀ) with c = τ/|w|, q = Bᵀt = (t, r × t) and
    // BᵀB = [I, −[r]×; [r]×, |r|² I − r rᵀ] (B = [I, −[r]×]): sums of c, c r, c r rᵀ, c |r|².
    let mut qq = [[0.0; 6]; 6];
    let (mut sc, mut scr, mut scr2) = (0.0, Vec3::zeros(), 0.0);
    let mut scrr = [[0.0; 3]; 3];
    for t in tendons.iter().filter(|t| t.tension > 0.0) {
        let w = tendon_tangent(z, t);
        let len = w.norm();
        if len.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return (f, None, Real::NAN);
        }
        let tan = w / len;
        let m = t.r.cross(&tan);
        phi += t.tension * len;
        let q = [tan.x, tan.y, tan.z, m.x, m.y, m.z];
        for i in 0..6 {
            f[i] += t.tension * q[i];
        }
        if with_jacobian {
            let c = t.tension / len;
            sc += c;
            scr += t.r * c;
            scr2 += c * t.r.norm_squared();
            for r in 0..3 {
                for q2 in 0..=r {
                    scrr[r][q2] += c * t.r[r] * t.r[q2];
                }
            }
            for r in 0..6 {
                let cq = c * q[r];
                for q2 in 0..=r {
                    qq[r][q2] += cq * q[q2];
                }
            }
        }
    }
    let mut j = [[0.0; 6]; 6];
    if with_jacobian {
        // Lower triangle of Σ c BᵀB.
        for r in 0..3 {
            j[r][r] = sc;
            j[r + 3][r + 3] = scr2;
            for q2 in 0..=r {
                j[r + 3][q2 + 3] -= scrr[r][q2];
            }
        }
        // Lower-left block Σ c [r]×.
        let rx = [
            [0.0, -scr.z, scr.y],
            [scr.z, 0.0, -scr.x],
            [-scr.y, scr.x, 0.0],
        ];
        for r in 0..3 {
            for q2 in 0..3 {
                j[r + 3][q2] = rx[r][q2];
            }
        }
        for r in 0..6 {
            for q2 in 0..=r {
                j[r][q2] -= qq[r][q2];
            }
        }
    }
    if !with_jacobian {
        return (f, None, phi);
    }
    for i in 0..6 {
        j[i][i] += k[i];
    }
    (f, Some(j), phi)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stiff() -> ([Real; 6], [Real; 6]) {
        // tdcr-benchmark backbone: GA, EA ~ 3e4, 8e4 N; EI ~ 1e-2 N m².
        (
            [3.2e4, 3.2e4, 8.3e4, 1.02e-2, 1.02e-2, 7.8e-3],
            [0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
        )
    }

    #[test]
    fn jacobian_matches_central_differences() {
        let (k, zs) = stiff();
        let tendons = [
            TendonAt {
                r: Vec3::new(0.0, 0.01, 0.0),
                dr: Vec3::zeros(),
                tension: 4.0,
            },
            TendonAt {
                r: Vec3::new(0.0087, -0.005, 0.0),
                dr: Vec3::new(0.001, 0.0017, 0.0),
                tension: 2.5,
            },
        ];
        let y = Vector6::new(0.1, -0.2, -6.0, 0.02, 0.01, 0.003);
        let z = Vector6::new(1e-5, -2e-5, 0.9999, 3.0, -1.5, 0.2);
        let (_, jac, _) = evaluate(&k, &zs, &tendons, &y, &z, true);
        let low = jac.unwrap();
        let jac =
            cc_kinematics::nalgebra::Matrix6::from_fn(
                |r, c| if r >= c { low[r][c] } else { low[c][r] },
            );
        // Central differences: truncation h² |F'''| and rounding ε |F| / h. With h = 1e-6 and
        // |F| ≲ 1e5 the rounding term is ~1e-5, small beside the entries (≥ 1e-2 off the
        // zero pattern); compare relative to each column's scale.
        let h = 1e-6;
        for c in 0..6 {
            let mut zp = z;
            let mut zm = z;
            zp[c] += h;
            zm[c] -= h;
            let (fp, _, _) = evaluate(&k, &zs, &tendons, &y, &zp, false);
            let (fm, _, _) = evaluate(&k, &zs, &tendons, &y, &zm, false);
            let fd = (fp - fm) / (2.0 * h);
            let col = jac.column(c);
            let scale = col.amax().max(1.0);
            assert!(
                (fd - col).amax() < 1e-6 * scale + 2e-5,
                "column {c}: {fd} vs {col}"
            );
        }
    }

    #[test]
    fn newton_solves_and_is_unique_from_far_starts() {
        let (k, zs) = stiff();
        let tendons = [TendonAt {
            r: Vec3::new(0.01, 0.0, 0.0),
            dr: Vec3::zeros(),
            tension: 5.0,
        }];
        let y = Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        let mut speeds = [0.0];
        let mut a = Vector6::new(0.0, 0.0, 1.0, 0.0, 0.0, 0.0);
        let mut b = Vector6::new(0.1, 0.2, 0.5, 30.0, -40.0, 10.0);
        solve_strains(true, &k, &zs, &tendons, &y, &mut a, &mut speeds).unwrap();
        solve_strains(true, &k, &zs, &tendons, &y, &mut b, &mut speeds).unwrap();
        assert!((a - b).amax() < 1e-12, "{a} {b}");
        // Pure tendon moment: u_y = τ r / EI bends toward the tendon (+x), v_z = 1 − τ/EA.
        assert!((a[4] - 5.0 * 0.01 / k[4]).abs() < 1e-9);
        assert!((a[2] - (1.0 - 5.0 / k[2])).abs() < 1e-12);
    }
}
