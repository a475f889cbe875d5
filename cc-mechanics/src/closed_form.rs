//! Closed-form solutions the Cosserat model is validated against (tests and
//! `cc_toolkit::reproduce`): Carlson's symmetric elliptic integrals and the large-deflection
//! cantilever elastica under a dead tip force, plus the linear (Euler–Bernoulli) cantilever.
//!
//! Written here rather than taken from a crate: the two integrals are thirty lines by
//! Carlson's duplication theorem (Carlson, "Numerical computation of real or complex elliptic
//! integrals", 1995), and the special-function crates on crates.io either lack the incomplete
//! integrals or pull in a large dependency for them.

use cc_kinematics::Real;

/// Tip deflection of a linear cantilever of length `length` (m) and bending stiffness `ei`
/// (N m²) under a tip force `force` (N) perpendicular to it: `F L³ / (3 EI)`, m.
pub fn cantilever_deflection(force: Real, length: Real, ei: Real) -> Real {
    force * length.powi(3) / (3.0 * ei)
}

/// Carlson's `R_F(x, y, z)` by the duplication theorem (Carlson 1995; the error of the final
/// fifth-order series is below `tol⁶ / 4` relative, 1e-16 for `tol = 0.0025`).
pub fn carlson_rf(mut x: Real, mut y: Real, mut z: Real) -> Real {
    const TOL: Real = 0.0025;
    loop {
        let (sx, sy, sz) = (x.sqrt(), y.sqrt(), z.sqrt());
        let lambda = sx * (sy + sz) + sy * sz;
        x = 0.25 * (x + lambda);
        y = 0.25 * (y + lambda);
        z = 0.25 * (z + lambda);
        let a = (x + y + z) / 3.0;
        let (dx, dy, dz) = (1.0 - x / a, 1.0 - y / a, 1.0 - z / a);
        if dx.abs().max(dy.abs()).max(dz.abs()) < TOL {
            let e2 = dx * dy - dz * dz;
            let e3 = dx * dy * dz;
            return (1.0 + (e2 / 24.0 - 0.1 - 3.0 * e3 / 44.0) * e2 + e3 / 14.0) / a.sqrt();
        }
    }
}

/// Carlson's `R_D(x, y, z)` (same scheme; error below `tol⁶` relative for `tol = 0.0015`).
pub fn carlson_rd(mut x: Real, mut y: Real, mut z: Real) -> Real {
    const TOL: Real = 0.0015;
    let (mut sum, mut fac) = (0.0, 1.0);
    loop {
        let (sx, sy, sz) = (x.sqrt(), y.sqrt(), z.sqrt());
        let lambda = sx * (sy + sz) + sy * sz;
        sum += fac / (sz * (z + lambda));
        fac *= 0.25;
        x = 0.25 * (x + lambda);
        y = 0.25 * (y + lambda);
        z = 0.25 * (z + lambda);
        let a = (x + y + 3.0 * z) / 5.0;
        let (dx, dy, dz) = ((a - x) / a, (a - y) / a, (a - z) / a);
        if dx.abs().max(dy.abs()).max(dz.abs()) < TOL {
            let ea = dx * dy;
            let eb = dz * dz;
            let ec = ea - eb;
            let ed = ea - 6.0 * eb;
            let ee = ed + ec + ec;
            let series = 1.0
                + ed * (-3.0 / 14.0 + 9.0 / 88.0 * ed - 9.0 / 52.0 * dz * ee)
                + dz * (ee / 6.0 + dz * (-9.0 / 22.0 * ec + 3.0 / 26.0 * dz * ea));
            return 3.0 * sum + fac * series / (a * a.sqrt());
        }
    }
}

/// Incomplete elliptic integral of the first kind `F(φ | k²)`.
pub fn elliptic_f(phi: Real, m: Real) -> Real {
    let (s, c) = phi.sin_cos();
    s * carlson_rf(c * c, 1.0 - m * s * s, 1.0)
}

/// Incomplete elliptic integral of the second kind `E(φ | k²)`.
pub fn elliptic_e(phi: Real, m: Real) -> Real {
    let (s, c) = phi.sin_cos();
    let q = 1.0 - m * s * s;
    s * carlson_rf(c * c, q, 1.0) - m * s * s * s * carlson_rd(c * c, q, 1.0) / 3.0
}

/// The inextensible cantilever elastica under a dead tip force `P` perpendicular to the
/// clamped tangent, with `λ = P / EI` (1/m²): `(along, across)` tip coordinates (m), the
/// tip's distance along the clamped tangent and its deflection in the force's direction.
///
/// With `θ` the tangent angle, `EI θ'' = −P cos θ`, `θ(0) = 0`, `θ'(L) = 0`; the first integral
/// and `1 + sin θ = 2k² sin²ψ`, `k² = (1 + sin θ_L)/2`, give
/// `√λ L = K(k) − F(ψ₁, k)` with `sin ψ₁ = 1/(k√2)`, then
/// `along = √(2 sin θ_L / λ)` and `across = L − 2 (E(k) − E(ψ₁, k)) / √λ`.
pub fn elastica_tip(lambda: Real, length: Real) -> (Real, Real) {
    let target = lambda.sqrt() * length;
    let residual = |theta: Real| {
        let m = 0.5 * (1.0 + theta.sin());
        let psi1 = (1.0 / (2.0 * m).sqrt()).asin();
        elliptic_f(std::f64::consts::FRAC_PI_2, m) - elliptic_f(psi1, m) - target
    };
    // The tip angle is in (0, π/2) and the residual increases with it: bisection to rounding.
    let (mut lo, mut hi) = (0.0, std::f64::consts::FRAC_PI_2 - 1e-15);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if residual(mid) > 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let theta = 0.5 * (lo + hi);
    let m = 0.5 * (1.0 + theta.sin());
    let psi1 = (1.0 / (2.0 * m).sqrt()).asin();
    let along = (2.0 * theta.sin() / lambda).sqrt();
    let across = length
        - 2.0 * (elliptic_e(std::f64::consts::FRAC_PI_2, m) - elliptic_e(psi1, m)) / lambda.sqrt();
    (along, across)
}
