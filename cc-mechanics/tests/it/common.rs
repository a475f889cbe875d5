//! Shared helpers: Carlson's symmetric elliptic integrals, the cantilever elastica, test robots.

use cc_kinematics::{Pose, Real};
use cc_mechanics::{ElasticRobot, ElasticSection, Stiffness, TendonRoute};

/// Carlson's `R_F(x, y, z)` by the duplication theorem (Carlson 1995; the error of the final
/// fifth-order series is below `tol⁶ / 4` relative, 1e-16 for `tol = 0.0025`).
pub(crate) fn carlson_rf(mut x: Real, mut y: Real, mut z: Real) -> Real {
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
pub(crate) fn carlson_rd(mut x: Real, mut y: Real, mut z: Real) -> Real {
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
pub(crate) fn elliptic_f(phi: Real, m: Real) -> Real {
    let (s, c) = phi.sin_cos();
    s * carlson_rf(c * c, 1.0 - m * s * s, 1.0)
}

/// Incomplete elliptic integral of the second kind `E(φ | k²)`.
pub(crate) fn elliptic_e(phi: Real, m: Real) -> Real {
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
pub(crate) fn elastica_tip(lambda: Real, length: Real) -> (Real, Real) {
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

/// A single massless section of length `length` with the given stiffness and tendons.
pub(crate) fn one_section(
    length: Real,
    stiffness: Stiffness,
    tendons: Vec<TendonRoute>,
) -> ElasticRobot {
    ElasticRobot::from_parts(
        vec![ElasticSection {
            length,
            stiffness,
            mass_per_length: 0.0,
            base_mass: 0.0,
            precurvature: [0.0; 3],
            body_radius: 0.05,
            connector: Pose::identity(),
        }],
        tendons,
    )
    .expect("valid test robot")
}

/// `EI = GJ = 1`, `EA = GA = 1e12` (N, N m²): the inextensible, unshearable elastica.
pub(crate) fn elastica_stiffness() -> Stiffness {
    Stiffness {
        shear_x: 1e12,
        shear_y: 1e12,
        axial: 1e12,
        bending_x: 1.0,
        bending_y: 1.0,
        torsion: 1.0,
    }
}

#[test]
fn elliptic_integrals_match_reference_values() {
    // K(1/2) and E(1/2) (Abramowitz & Stegun, table 17.1); F and E at φ = π/3, m = 0.8
    // against the composite midpoint rule with 2·10⁵ panels on the smooth integrands
    // (error h² |f''| φ / 24 ≈ 1e-11).
    let half_pi = std::f64::consts::FRAC_PI_2;
    assert!((elliptic_f(half_pi, 0.5) - 1.854_074_677_301_372).abs() < 1e-14);
    assert!((elliptic_e(half_pi, 0.5) - 1.350_643_881_047_675_5).abs() < 1e-14);
    let (phi, m) = (std::f64::consts::FRAC_PI_3, 0.8);
    let n = 200_000;
    let h = phi / n as Real;
    let (mut f, mut e) = (0.0, 0.0);
    for i in 0..n {
        let t = (i as Real + 0.5) * h;
        let q = 1.0 - m * t.sin().powi(2);
        f += h / q.sqrt();
        e += h * q.sqrt();
    }
    assert!(
        (elliptic_f(phi, m) - f).abs() < 1e-10,
        "{} {f}",
        elliptic_f(phi, m)
    );
    assert!(
        (elliptic_e(phi, m) - e).abs() < 1e-10,
        "{} {e}",
        elliptic_e(phi, m)
    );
}

#[test]
fn elastica_reduces_to_the_linear_cantilever() {
    // The nonlinear correction to δ = P L³/3EI is O((λL²)³) L: ~1e-10 L at λL² = 1e-3; the
    // axial shortening is O((λL²)²) L, ~1e-7 L.
    let (along, across) = elastica_tip(1e-3, 1.0);
    assert!((across - 1e-3 / 3.0).abs() < 1e-9, "{across}");
    assert!((along - 1.0).abs() < 1e-6, "{along}");
}
