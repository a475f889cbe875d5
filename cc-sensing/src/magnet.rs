//! The field of an axially magnetized cylinder magnet: exact, and as a point dipole.
//!
//! # Exact model
//! A uniformly magnetized cylinder (radius `a`, half-height `b`, remanence `B_r = μ₀M` along
//! `+z`, centred at the origin) is equivalent to a sheet of azimuthal current on its side
//! wall. Derby & Olbert (2010, *Am. J. Phys.* 78, 229) integrate it in closed form with
//! Bulirsch's generalized complete elliptic integral
//! `C(k_c, p, c, s) = ∫₀^{π/2} (c cos²φ + s sin²φ) / ((cos²φ + p sin²φ) √(cos²φ + k_c² sin²φ)) dφ`:
//!
//! ```text
//! z± = z ± b,  α± = a/√(z±² + (ρ+a)²),  β± = z±/√(z±² + (ρ+a)²),  γ = (a−ρ)/(a+ρ),
//! k±² = (z±² + (a−ρ)²) / (z±² + (a+ρ)²),   B₀ = B_r / π
//! B_ρ = B₀ [α+ C(k+, 1, 1, −1) − α− C(k−, 1, 1, −1)]
//! B_z = B₀ a/(a+ρ) [β+ C(k+, γ², 1, γ) − β− C(k−, γ², 1, γ)]
//! ```
//!
//! valid inside and outside the magnet (inside it is `B = μ₀(H + M)`). `C` is evaluated by
//! Bulirsch's (1969) descending-Landen/AGM iteration ([`cel`]), which converges
//! quadratically: stopping when the relative step is below `√ε ≈ 1.5e-8` leaves an error of
//! order `ε` after the final step. This is written here rather than taken from a crate
//! because no maintained Rust crate offers Bulirsch's `cel` (the general `p`, `c`, `s` form
//! is what makes the formula one short loop per term); it is about forty lines.
//!
//! Special points, all handled:
//! * **On the axis** (`ρ = 0`): `k± = 1`, `γ = 1` and the formula reduces to the textbook
//!   `B_z = B_r/2 [z+/√(z+² + a²) − z−/√(z−² + a²)]`; `B_x = B_y = 0` exactly (the Cartesian
//!   components are `B_ρ x/ρ`, which are set to 0 at `ρ = 0`).
//! * **Close to the axis**: `B_ρ` is `O(ρ)` and the ratio `x/ρ` is bounded, so nothing is lost.
//! * **On the side-wall extension** (`ρ = a`, `|z| > b`): `γ = 0`, where `C(k_c, 0, 1, 0)` is the
//!   complete integral of the first kind `K`; [`cel`] takes that limit explicitly.
//! * **On the side wall** (`ρ = a`, `|z| < b`): `B_z` jumps by `B_r` across the current sheet,
//!   so there is no value: [`SensingError::OnSideWall`].
//! * **On an edge circle** (`ρ = a`, `z = ±b`): the field diverges logarithmically:
//!   [`SensingError::OnEdge`]. Points near it are fine (`k_c` small but non-zero).
//! * **Far away**: the two terms of each bracket are `O(B_r)` and nearly cancel, so the
//!   absolute error stays of order `ε B_r ≈ 3e-16 T` while the field falls as `1/r³`: about
//!   1e-8 relative at 1 m from the default magnet (the field there is 3e-8 T), irrelevant for
//!   a sensor with a 1.5 µT LSB.
//!
//! The tests compare against `magpylib` 6.3.0 (an independent implementation), stored with
//! the script that made it under `tests/fixtures/`.
//!
//! # Dipole model
//! [`CylinderMagnet::dipole_field`] is the point dipole of moment `m = M π a² 2b`. It is
//! faster and exact in the far field; its relative error falls off as `(a/r)²`. At the
//! default 15 mm air gap (section 4.2.1) it is 18.7 % too strong on the axis, the worst direction (measured over polar angles
//! 0–90° at that distance by the
//! test `dipole_error_at_sensor_gap`): fine for a qualitative picture, not for the dataset.

use crate::error::SensingError;
use cc_kinematics::param::{finite, positive};
use cc_kinematics::{Real, Vec3};
use serde::{Deserialize, Serialize};
use std::f64::consts::FRAC_PI_2;

/// An axially magnetized cylinder magnet, centred at its frame's origin, magnetized along `+z`.
///
/// Serialised as `{"diameter": m, "thickness": m, "remanence": T}` (the `cctk magnet-field`
/// contract).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CylinderMagnet {
    /// Diameter `2a`, m (default: 7/16" = 11.1125 mm).
    pub diameter: Real,
    /// Thickness (height along the axis) `2b`, m (default: 2/32" = 1.5875 mm, two stacked
    /// 1/32" discs).
    pub thickness: Real,
    /// Remanence `B_r = μ₀ M`, T (default: 1.32 T, the COMSOL value of section 4.2.1).
    pub remanence: Real,
}

impl Default for CylinderMagnet {
    fn default() -> Self {
        Self::dissertation()
    }
}

impl CylinderMagnet {
    /// The magnet of section 4.2.1: 7/16" diameter × 2/32" thick, 1.32 T.
    pub fn dissertation() -> Self {
        Self {
            diameter: 7.0 / 16.0 * 0.0254,
            thickness: 2.0 / 32.0 * 0.0254,
            remanence: 1.32,
        }
    }

    /// Checks that the dimensions are finite and positive and the remanence finite.
    pub fn validate(&self) -> Result<(), SensingError> {
        positive("magnet.diameter [m]", self.diameter)?;
        positive("magnet.thickness [m]", self.thickness)?;
        finite("magnet.remanence [T]", self.remanence)?;
        Ok(())
    }

    /// Exact flux density `B` (T) at `point` (m), both in the magnet frame.
    ///
    /// Errors: a non-finite point ([`SensingError::Invalid`]), a point on the edge circle
    /// ([`SensingError::OnEdge`]) or on the side wall ([`SensingError::OnSideWall`]).
    /// Call [`validate`](Self::validate) once for the magnet itself; this method does not
    /// re-check it (it is the hot path).
    #[inline]
    pub fn field(&self, point: &Vec3) -> Result<Vec3, SensingError> {
        finite("point.x [m]", point.x)?;
        finite("point.y [m]", point.y)?;
        finite("point.z [m]", point.z)?;
        let a = 0.5 * self.diameter;
        let b = 0.5 * self.thickness;
        let rho = point.x.hypot(point.y);
        let z = point.z;
        let tol = 1e-12 * a;
        if (rho - a).abs() <= tol {
            if (z.abs() - b).abs() <= tol {
                return Err(SensingError::OnEdge { rho, z });
            }
            if z.abs() < b {
                return Err(SensingError::OnSideWall { rho, z });
            }
        }
        let (b_rho, b_z) = cylinder_field_rz(a, b, self.remanence, rho, z);
        if rho == 0.0 {
            return Ok(Vec3::new(0.0, 0.0, b_z));
        }
        let f = b_rho / rho;
        Ok(Vec3::new(f * point.x, f * point.y, b_z))
    }

    /// Magnetic moment `m = (B_r/μ₀) π a² (2b)`, A·m², along `+z`.
    pub fn moment(&self) -> Real {
        let a = 0.5 * self.diameter;
        self.remanence / MU_0 * std::f64::consts::PI * a * a * self.thickness
    }

    /// Point-dipole approximation of [`field`](Self::field), T, with the same moment.
    /// Exact only far away (error `O((a/r)²)`, see the module docs); refuses the origin.
    #[inline]
    pub fn dipole_field(&self, point: &Vec3) -> Result<Vec3, SensingError> {
        finite("point.x [m]", point.x)?;
        finite("point.y [m]", point.y)?;
        finite("point.z [m]", point.z)?;
        let r2 = point.norm_squared();
        if r2 == 0.0 {
            return Err(SensingError::Invalid {
                field: "point [m]",
                value: 0.0,
                reason: "the dipole field is singular at the magnet centre",
            });
        }
        let a = 0.5 * self.diameter;
        // μ₀ m / 4π = B_r a² (2b) / 4 = B_r a² b / 2 with b the half-height.
        let c = self.remanence * a * a * self.thickness / 4.0;
        let r = r2.sqrt();
        let r5 = r2 * r2 * r;
        // (3 (m·r) r − m r²) / r⁵ with m = ẑ.
        let mz = point.z;
        Ok(Vec3::new(
            c * 3.0 * mz * point.x / r5,
            c * 3.0 * mz * point.y / r5,
            c * (3.0 * mz * mz - r2) / r5,
        ))
    }
}

/// Vacuum permeability, T·m/A (CODATA 2018 value, `4π·1e-7 (1 + 5.5e-10)`).
pub const MU_0: Real = 1.256_637_062_12e-6;

/// `(B_ρ, B_z)` of the cylinder by Derby & Olbert's formula (module docs). No checks.
#[inline]
fn cylinder_field_rz(a: Real, b: Real, br: Real, rho: Real, z: Real) -> (Real, Real) {
    let b0 = br / std::f64::consts::PI;
    let zp = z + b;
    let zm = z - b;
    let apr = a + rho;
    let amr = a - rho;
    let term = |zz: Real| {
        let d_plus = zz * zz + apr * apr;
        let inv = 1.0 / d_plus.sqrt();
        let alpha = a * inv;
        let beta = zz * inv;
        let kc = ((zz * zz + amr * amr) / d_plus).sqrt();
        (alpha, beta, kc)
    };
    let (alpha_p, beta_p, k_p) = term(zp);
    let (alpha_m, beta_m, k_m) = term(zm);
    let gamma = amr / apr;
    let b_rho = b0 * (alpha_p * cel(k_p, 1.0, 1.0, -1.0) - alpha_m * cel(k_m, 1.0, 1.0, -1.0));
    let g2 = gamma * gamma;
    let b_z =
        b0 * a / apr * (beta_p * cel(k_p, g2, 1.0, gamma) - beta_m * cel(k_m, g2, 1.0, gamma));
    (b_rho, b_z)
}

/// Bulirsch's generalized complete elliptic integral `C(k_c, p, c, s)` (module docs).
///
/// `k_c ≠ 0`; `p > 0`, or `p < 0` (Cauchy principal value), or `p = 0` with `s = 0` (then
/// the value is `c K(k_c)`). Returns NaN at `k_c = 0` (the integral diverges).
pub fn cel(kc: Real, p: Real, c: Real, s: Real) -> Real {
    if kc == 0.0 {
        return Real::NAN;
    }
    if p == 0.0 {
        return if s == 0.0 {
            c * cel(kc, 1.0, 1.0, 1.0)
        } else {
            Real::INFINITY * s.signum()
        };
    }
    const ERRTOL: Real = 1.5e-8; // √ε: the iteration converges quadratically.
    let mut k = kc.abs();
    let mut em = 1.0;
    let (mut pp, mut cc, mut ss);
    if p > 0.0 {
        pp = p.sqrt();
        cc = c;
        ss = s / pp;
    } else {
        let mut f = kc * kc;
        let mut q = 1.0 - f;
        let g = 1.0 - p;
        f -= p;
        q *= s - c * p;
        pp = (f / g).sqrt();
        cc = (c - s) / g;
        ss = -q / (g * g * pp) + cc * pp;
    }
    let mut f = cc;
    cc += ss / pp;
    let mut g = k / pp;
    ss = 2.0 * (ss + f * g);
    pp += g;
    g = em;
    em += k;
    let mut kk = k;
    let mut iterations = 0;
    while (g - k).abs() > g * ERRTOL && iterations < 64 {
        k = 2.0 * kk.sqrt();
        kk = k * em;
        f = cc;
        cc += ss / pp;
        g = kk / pp;
        ss = 2.0 * (ss + f * g);
        pp += g;
        g = em;
        em += k;
        iterations += 1;
    }
    FRAC_PI_2 * (ss + cc * em) / (em * (em + pp))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `C(k_c, 1, 1, 1) = K(k)`, `C(k_c, 1, 1, k_c²) = E(k)` with `k² = 1 − k_c²`;
    /// reference values from the arithmetic-geometric mean, independent of `cel`.
    #[test]
    fn cel_reduces_to_k_and_e() {
        for &kc in &[1.0, 0.8, 0.3, 1e-3, 2.5] {
            let (mut a, mut g) = (1.0_f64, kc);
            for _ in 0..40 {
                let an = 0.5 * (a + g);
                g = (a * g).sqrt();
                a = an;
            }
            let big_k = FRAC_PI_2 / a;
            assert!(
                (cel(kc, 1.0, 1.0, 1.0) - big_k).abs() <= 1e-14 * big_k,
                "K at {kc}"
            );
        }
        // E(k) with k² = 0.5 (k_c² = 0.5): 1.350643881047675 (A&S table 17.1).
        let e = cel(0.5_f64.sqrt(), 1.0, 1.0, 0.5);
        assert!((e - 1.350_643_881_047_675).abs() < 1e-14, "{e}");
        // p = 0, s = 0 limit.
        assert_eq!(cel(0.4, 0.0, 2.0, 0.0), 2.0 * cel(0.4, 1.0, 1.0, 1.0));
        assert!(cel(0.0, 1.0, 1.0, 1.0).is_nan());
    }

    /// The textbook on-axis formula, derived separately from the current sheet.
    #[test]
    fn on_axis_matches_closed_form() {
        let m = CylinderMagnet::dissertation();
        let (a, b) = (m.diameter / 2.0, m.thickness / 2.0);
        for &z in &[0.0, 0.3 * b, 2.0 * b, 0.015, -0.02, 0.5] {
            let f = m.field(&Vec3::new(0.0, 0.0, z)).unwrap();
            let zp = z + b;
            let zm = z - b;
            let want =
                m.remanence / 2.0 * (zp / (zp * zp + a * a).sqrt() - zm / (zm * zm + a * a).sqrt());
            assert_eq!((f.x, f.y), (0.0, 0.0));
            // Both forms subtract two O(B_r) terms: absolute rounding of a few ε B_r.
            let tol = 1e-13 * want.abs() + 8.0 * Real::EPSILON * m.remanence;
            assert!((f.z - want).abs() <= tol, "{z}: {} vs {want}", f.z);
        }
    }

    /// Approaching the axis, B_x, B_y → 0 linearly and B_z → its on-axis value.
    #[test]
    fn near_axis_limit_is_continuous() {
        let m = CylinderMagnet::dissertation();
        for &z in &[0.0, 0.0005, 0.003, -0.0158] {
            let on = m.field(&Vec3::new(0.0, 0.0, z)).unwrap();
            for &r in &[1e-12, 1e-9, 1e-7] {
                let near = m.field(&Vec3::new(r * 0.6, r * 0.8, z)).unwrap();
                assert!(
                    (near.z - on.z).abs() <= 1e-9 * on.z.abs().max(1e-3),
                    "{z} {r}"
                );
                // |B_ρ| ≤ C ρ with C ~ |∂B_z/∂z| / 2 ≲ B_r / a.
                assert!(near.xy().norm() <= 2.0 * m.remanence / (m.diameter / 2.0) * r);
            }
        }
    }

    #[test]
    fn singular_points_are_refused() {
        let m = CylinderMagnet::dissertation();
        let (a, b) = (m.diameter / 2.0, m.thickness / 2.0);
        assert!(matches!(
            m.field(&Vec3::new(a, 0.0, b)),
            Err(SensingError::OnEdge { .. })
        ));
        assert!(matches!(
            m.field(&Vec3::new(0.0, a, -b)),
            Err(SensingError::OnEdge { .. })
        ));
        assert!(matches!(
            m.field(&Vec3::new(a, 0.0, 0.1 * b)),
            Err(SensingError::OnSideWall { .. })
        ));
        assert!(m.field(&Vec3::new(Real::NAN, 0.0, 0.0)).is_err());
        // On the wall's extension the field is continuous and finite.
        let on = m.field(&Vec3::new(a, 0.0, 3.0 * b)).unwrap();
        let near = m.field(&Vec3::new(a * (1.0 + 1e-9), 0.0, 3.0 * b)).unwrap();
        assert!((on - near).norm() < 1e-6 * on.norm());
        assert!(m.dipole_field(&Vec3::zeros()).is_err());
    }
}
