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
#[derive(Clone, Copy, Debug, PartialEq)]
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
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Chol6 {
    /// The strict lower triangle of `L`, packed by rows: `(i, j)` at `i (i − 1) / 2 + j`
    /// (kept small: factors are remembered for every integration stage).
    l: [Real; 15],
    inv_d: [Real; 6],
    /// The strains at which the matrix was evaluated.
    at: Vector6<Real>,
    /// The bound `M` of [`solve_strains`] there.
    m3: Real,
}

/// Index of `(i, j)`, `j < i`, in [`Chol6::l`].
#[inline(always)]
const fn tri(i: usize, j: usize) -> usize {
    i * (i - 1) / 2 + j
}

impl Chol6 {
    /// Factorises the lower triangle of `a`, evaluated at `at`; `None` unless it is
    /// positive definite.
    #[inline]
    fn new(a: &[[Real; 6]; 6], at: &Vector6<Real>, m3: Real) -> Option<Self> {
        let mut l = [0.0; 15];
        let mut inv_d = [0.0; 6];
        for i in 0..6 {
            // l[i][j] d[j] for j < i, kept in `ld` to avoid recomputing.
            let mut ld = [0.0; 6];
            for j in 0..i {
                let mut sum = a[i][j];
                for k in 0..j {
                    sum -= ld[k] * l[tri(j, k)];
                }
                ld[j] = sum;
                l[tri(i, j)] = sum * inv_d[j];
            }
            let mut di = a[i][i];
            for k in 0..i {
                di -= ld[k] * l[tri(i, k)];
            }
            if di.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
                return None;
            }
            inv_d[i] = 1.0 / di;
        }
        Some(Self {
            l,
            inv_d,
            at: *at,
            m3,
        })
    }

    /// `A⁻¹ b`.
    #[inline]
    #[allow(clippy::needless_range_loop)] // triangular solves read best with indices
    fn solve(&self, b: &Vector6<Real>) -> Vector6<Real> {
        let mut y = [0.0; 6];
        for i in 0..6 {
            let mut sum = b[i];
            for k in 0..i {
                sum -= self.l[tri(i, k)] * y[k];
            }
            y[i] = sum;
        }
        let mut x = [0.0; 6];
        for i in (0..6).rev() {
            let mut sum = y[i] * self.inv_d[i];
            for k in i + 1..6 {
                sum -= self.l[tri(k, i)] * x[k];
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

/// Newton stops when the step just taken leaves the Jacobian (factorised before that step)
/// within this relative distance of the one at the solution, when the variational equations
/// need it exactly ...
const JACOBIAN_TOLERANCE: Real = 1e-9;

/// ... or within this, when they only feed Newton's method (whose convergence factor is the
/// Jacobian's relative error: 1e-6 costs nothing in outer iterations).
const JACOBIAN_TOLERANCE_NEWTON: Real = 1e-6;

/// ... and when the strains themselves are left within this of the solution, relative to
/// `max(1, |z|∞)` (`v_z ≈ 1`): a rotation error of 1e-10 rad per metre of backbone, a tenth of
/// the Cosserat solver's default tolerance on a 1 m robot.
const VALUE_TOLERANCE: Real = 1e-10;

/// Largest contraction factor `M d` (see [`solve_strains`]) for which a chord step with an
/// old factor is tried.
const CHORD_CONTRACTION: Real = 1e-5;

/// How exactly [`solve_strains`] must return the factor of `∂F/∂z` besides the strains.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Need {
    /// Only the strains (no variational columns).
    Value,
    /// The factor for Newton's Jacobian (`JACOBIAN_TOLERANCE_NEWTON`).
    Newton,
    /// The factor for exact derivatives (`JACOBIAN_TOLERANCE`).
    Exact,
}

/// Solves `F(z) = y` for `z = (v, u)`, starting from `z` (the previous point's strains) and
/// overwriting it. Writes `|w_i|` (the tendon length per unit reference length) into
/// `speeds`. Leaves the factorisation of `∂F/∂z` near the solution (see below) in `factor`.
///
/// With `prior`, `factor` holds one from the last shot at the same integration stage: when it
/// is close enough, one *chord* step with it (no new Jacobian, no new factorisation) replaces
/// Newton's method; not for [`Need::Exact`].
///
/// # When to stop
/// In the energy metric `x = K^{1/2} (z − z*)` the Hessian `H` of the potential is at least
/// `I`, and its third derivative is bounded by `M = 3 Σ τ_i β_i³ / |w_i|²` with
/// `β_i² = 1/min k_v + |r_i|²/min k_u` (a unit step in `x` moves `w_i` by at most `β_i`, and
/// `|D³|w|| ≤ 3/|w|²`). A step `s = −H(z_f)⁻¹ F(z)` with `H` factorised at `z_f` at distance
/// `d` from `z` (`d = 0` for Newton's method) leaves an error of at most about
/// `M (d + |s|_x/2) |s|_x` in `x` (so the strains are within that over `√min k` in `z`), and
/// the factor is within `M (d + |s|_x)` of the Hessian at the solution, relatively. Both bounds
/// are evaluated after every step, so a good starting point (the strains of the last shot)
/// costs a single step instead of a second one that only confirms the first.
#[allow(clippy::too_many_arguments)]
pub(crate) fn solve_strains(
    need: Need,
    k: &[Real; 6],
    zstar: &[Real; 6],
    tendons: &[TendonAt],
    y: &Vector6<Real>,
    z: &mut Vector6<Real>,
    speeds: &mut [Real],
    factor: &mut Factor,
    prior: bool,
) -> Result<(), StrainFailure> {
    let tensioned = tendons.iter().any(|t| t.tension > 0.0);
    if !tensioned {
        for i in 0..6 {
            z[i] = zstar[i] + y[i] / k[i];
        }
        write_speeds(z, tendons, speeds);
        *factor = Factor::Diagonal;
        return if z.iter().all(|x| x.is_finite()) {
            Ok(())
        } else {
            Err(StrainFailure)
        };
    }
    if !z.iter().all(|x| x.is_finite()) {
        *z = Vector6::from_fn(|i, _| zstar[i] + y[i] / k[i]);
    }
    let sqrt_kmin = k.iter().copied().fold(Real::INFINITY, Real::min).sqrt();
    let jacobian_tolerance = match need {
        Need::Value => Real::INFINITY,
        Need::Newton => JACOBIAN_TOLERANCE_NEWTON,
        Need::Exact => JACOBIAN_TOLERANCE,
    };
    // Accept a step of energy-norm `sx` taken with a factor at distance `d`.
    let accept = |m3: Real, d: Real, sx: Real, scale: Real| {
        m3 * (d + 0.5 * sx) * sx / sqrt_kmin <= VALUE_TOLERANCE * scale
            && m3 * (d + sx) <= jacobian_tolerance
    };
    // A chord step only when the old factor is close: its contraction factor `M d` must be
    // small enough for a single step from a good start (else Newton's first step is needed
    // anyway, and the chord's evaluation would be wasted).
    if need != Need::Exact
        && prior
        && let Factor::Dense(old) = &*factor
        && let d = energy_norm(k, &(*z - old.at))
        && old.m3 * d <= CHORD_CONTRACTION
    {
        let scale = z.amax().max(1.0);
        let e = evaluate::<false>(k, zstar, tendons, y, z);
        let step = -old.solve(&e.f);
        let sx = energy_norm(k, &step);
        if step.iter().all(|x| x.is_finite()) && accept(e.m3, d, sx, scale) {
            *z += step;
            write_speeds(z, tendons, speeds);
            return Ok(());
        }
    }
    for _ in 0..MAX_NEWTON {
        let scale = z.amax().max(1.0);
        let e = evaluate::<true>(k, zstar, tendons, y, z);
        let chol = Chol6::new(&e.jacobian.ok_or(StrainFailure)?, z, e.m3).ok_or(StrainFailure)?;
        let step = -chol.solve(&e.f);
        if !step.iter().all(|x| x.is_finite()) {
            return Err(StrainFailure);
        }
        let size = step.amax();
        // Descent safeguard on the convex potential, only for large steps (a poor start):
        // from the previous point's strains Newton's full step is right, and near the
        // solution the potential is flat to rounding anyway.
        let mut alpha = 1.0;
        if size > 1e-2 * scale {
            let slope = e.f.dot(&step);
            let phi = potential(k, zstar, tendons, y, z);
            for _ in 0..30 {
                let trial = *z + step * alpha;
                let phi_t = potential(k, zstar, tendons, y, &trial);
                if phi_t <= phi + 1e-4 * alpha * slope {
                    break;
                }
                alpha *= 0.5;
            }
        }
        *z += step * alpha;
        if alpha == 1.0 && accept(e.m3, 0.0, energy_norm(k, &step), scale) {
            write_speeds(z, tendons, speeds);
            *factor = Factor::Dense(chol);
            return Ok(());
        }
    }
    Err(StrainFailure)
}

/// `|K^{1/2} s|`.
#[inline]
fn energy_norm(k: &[Real; 6], s: &Vector6<Real>) -> Real {
    (0..6).map(|i| k[i] * s[i] * s[i]).sum::<Real>().sqrt()
}

#[inline]
fn write_speeds(z: &Vector6<Real>, tendons: &[TendonAt], speeds: &mut [Real]) {
    for (t, sp) in tendons.iter().zip(speeds.iter_mut()) {
        *sp = tendon_tangent(z, t).norm();
    }
}

/// `w = v + u × r + r'`.
#[inline]
fn tendon_tangent(z: &Vector6<Real>, t: &TendonAt) -> Vec3 {
    let v = Vec3::new(z[0], z[1], z[2]);
    let u = Vec3::new(z[3], z[4], z[5]);
    v + u.cross(&t.r) + t.dr
}

/// `max |D³|w|[d, d, d]| |w|²` over unit `d`: `D³|w|[d,d,d] = −3 c (1 − c²) / |w|²` with
/// `c = t · d`, largest at `c = 1/√3`: `2/√3`.
const THIRD_DERIVATIVE: Real = 1.154_700_538_379_251_5;

/// What [`evaluate`] returns.
struct Evaluated {
    f: Vector6<Real>,
    /// `∂F/∂z` (lower triangle) when asked for and defined.
    jacobian: Option<[[Real; 6]; 6]>,
    /// The third-derivative bound `M` of [`solve_strains`].
    m3: Real,
}

/// The potential `½ (z − z*)ᵀ K (z − z*) + Σ τ_i |w_i| − yᵀz` whose gradient `F` is (NaN
/// where a tendon tangent vanishes).
fn potential(
    k: &[Real; 6],
    zstar: &[Real; 6],
    tendons: &[TendonAt],
    y: &Vector6<Real>,
    z: &Vector6<Real>,
) -> Real {
    let mut phi = 0.0;
    for i in 0..6 {
        let d = z[i] - zstar[i];
        phi += 0.5 * k[i] * d * d - y[i] * z[i];
    }
    for t in tendons.iter().filter(|t| t.tension > 0.0) {
        let len = tendon_tangent(z, t).norm();
        if len.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return Real::NAN;
        }
        phi += t.tension * len;
    }
    phi
}

/// `F(z)`, optionally `∂F/∂z` (lower triangle), and the bound `M`.
#[inline]
#[allow(clippy::needless_range_loop)] // the index loops mirror the block formulas
fn evaluate<const WITH_JACOBIAN: bool>(
    k: &[Real; 6],
    zstar: &[Real; 6],
    tendons: &[TendonAt],
    y: &Vector6<Real>,
    z: &Vector6<Real>,
) -> Evaluated {
    let with_jacobian = WITH_JACOBIAN;
    let mut f = Vector6::zeros();
    for i in 0..6 {
        let d = z[i] - zstar[i];
        f[i] = k[i] * d - y[i];
    }
    // Tendon part of ∂F/∂z: Σ c_i (BᵢᵀBᵢ − q_i q_iᵀ) with c = τ/|w|, q = Bᵀt = (t, r × t) and
    // BᵀB = [I, −[r]×; [r]×, |r|² I − r rᵀ] (B = [I, −[r]×]): sums of c, c r, c r rᵀ, c |r|².
    let mut qq = [[0.0; 6]; 6];
    let (mut sc, mut scr, mut scr2) = (0.0, Vec3::zeros(), 0.0);
    let inv_kv = 1.0 / k[0].min(k[1]).min(k[2]);
    let inv_ku = 1.0 / k[3].min(k[4]).min(k[5]);
    let mut m3 = 0.0;
    let mut scrr = [[0.0; 3]; 3];
    for t in tendons.iter().filter(|t| t.tension > 0.0) {
        let w = tendon_tangent(z, t);
        let len = w.norm();
        if len.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return Evaluated {
                f,
                jacobian: None,
                m3: Real::INFINITY,
            };
        }
        let beta2 = inv_kv + t.r.norm_squared() * inv_ku;
        m3 += THIRD_DERIVATIVE * t.tension * beta2 * beta2.sqrt() / (len * len);
        let tan = w / len;
        let m = t.r.cross(&tan);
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
        return Evaluated {
            f,
            jacobian: None,
            m3,
        };
    }
    for i in 0..6 {
        j[i][i] += k[i];
    }
    Evaluated {
        f,
        jacobian: Some(j),
        m3,
    }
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
        let low = evaluate::<true>(&k, &zs, &tendons, &y, &z)
            .jacobian
            .unwrap();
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
            let fp = evaluate::<false>(&k, &zs, &tendons, &y, &zp).f;
            let fm = evaluate::<false>(&k, &zs, &tendons, &y, &zm).f;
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
        solve_strains(
            Need::Exact,
            &k,
            &zs,
            &tendons,
            &y,
            &mut a,
            &mut speeds,
            &mut Factor::Diagonal,
            false,
        )
        .unwrap();
        solve_strains(
            Need::Exact,
            &k,
            &zs,
            &tendons,
            &y,
            &mut b,
            &mut speeds,
            &mut Factor::Diagonal,
            false,
        )
        .unwrap();
        assert!((a - b).amax() < 1e-12, "{a} {b}");
        // Pure tendon moment: u_y = τ r / EI bends toward the tendon (+x), v_z = 1 − τ/EA.
        assert!((a[4] - 5.0 * 0.01 / k[4]).abs() < 1e-9);
        assert!((a[2] - (1.0 - 5.0 / k[2])).abs() < 1e-12);
    }
}
