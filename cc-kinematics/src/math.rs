//! Scalar and pose aliases, and the entire functions that make the constant-curvature maps
//! singularity-free.
//!
//! Every constant-curvature formula that looks singular at the straight configuration
//! (`sin θ / κ`, `(1 − cos θ) / κ`, …) can be written with the bending angle entering only
//! through `x = θ²` in coefficients that are *entire* functions of `x`:
//!
//! | name | closed form | value at `θ = 0` |
//! | --- | --- | --- |
//! | [`Coefficients::a`] | `sin θ / θ` | 1 |
//! | [`Coefficients::b`] | `(1 − cos θ) / θ²` | 1/2 |
//! | [`Coefficients::c`] | `(θ − sin θ) / θ³` | 1/6 |
//! | [`Coefficients::da`] | `d a / d(θ²)` | −1/6 |
//! | [`Coefficients::db`] | `d b / d(θ²)` | −1/24 |
//!
//! For `θ² < 1` they are evaluated from their Maclaurin series in `x` (ten terms, truncation
//! below 1e-17 relative), which is exact to rounding and avoids the cancellation of the closed
//! forms near zero; above, from the closed forms, whose cancellation is then at most a few ulps.

use nalgebra::{IsometryMatrix3, Matrix3, Point3, Rotation3, Vector3};

/// The one scalar type of the crate. Everything is `f64`; the alias exists so that signatures
/// read as physics (`Real` metres, `Real` radians) and so that a reader finds the choice in one place.
pub type Real = f64;

/// A rigid transform (rotation matrix + translation), metres. Poses in this crate map
/// coordinates in a child frame to coordinates in its parent frame.
pub type Pose = IsometryMatrix3<Real>;

/// A 3-vector in metres (positions) or radians (axis-angle), depending on context.
pub type Vec3 = Vector3<Real>;

/// A point in metres.
pub type Point = Point3<Real>;

/// Number of Maclaurin terms used below `θ² = 1`.
pub(crate) const SERIES_TERMS: usize = 10;

/// Threshold on `x = θ²` below which the series is used.
const SERIES_LIMIT: Real = 1.0;

/// `1 / n!` for `n = 0..=2 * SERIES_TERMS + 3`, computed at compile time.
pub(crate) const INV_FACTORIAL: [Real; 2 * SERIES_TERMS + 4] = {
    let mut out = [1.0; 2 * SERIES_TERMS + 4];
    let mut n = 1;
    while n < out.len() {
        out[n] = out[n - 1] / n as Real;
        n += 1;
    }
    out
};

/// Maclaurin coefficients (in `x = θ²`) of a, b, c and of the derivatives of a and b.
const fn series(offset: usize, derivative: bool) -> [Real; SERIES_TERMS] {
    // Coefficient k of f(x) = Σ (−1)^k x^k / (2k + offset)!; the derivative shifts by one.
    let mut out = [0.0; SERIES_TERMS];
    let mut k = 0;
    while k < SERIES_TERMS {
        let (power, factor) = if derivative {
            (k + 1, (k + 1) as Real)
        } else {
            (k, 1.0)
        };
        let sign = if power % 2 == 0 { 1.0 } else { -1.0 };
        out[k] = sign * factor * INV_FACTORIAL[2 * power + offset];
        k += 1;
    }
    out
}

pub(crate) const A_SERIES: [Real; SERIES_TERMS] = series(1, false);
pub(crate) const B_SERIES: [Real; SERIES_TERMS] = series(2, false);
pub(crate) const C_SERIES: [Real; SERIES_TERMS] = series(3, false);
pub(crate) const DA_SERIES: [Real; SERIES_TERMS] = series(1, true);
pub(crate) const DB_SERIES: [Real; SERIES_TERMS] = series(2, true);

/// Estrin evaluation of a ten-term series `Σ c[k] x^k`: a dependency chain of depth four
/// instead of Horner's ten, which matters on the forward-kinematics hot path. Every term
/// is smaller than the one before for `x < 1`, so both schemes round alike (to about an ulp).
#[inline]
fn estrin10(c: &[Real; SERIES_TERMS], x: Real) -> Real {
    let x2 = x * x;
    let x4 = x2 * x2;
    let x8 = x4 * x4;
    let p01 = c[0] + c[1] * x;
    let p23 = c[2] + c[3] * x;
    let p45 = c[4] + c[5] * x;
    let p67 = c[6] + c[7] * x;
    let p89 = c[8] + c[9] * x;
    (p01 + p23 * x2) + (p45 + p67 * x2) * x4 + p89 * x8
}

/// Horner evaluation of `Σ coeffs[k] x^k`.
#[inline]
pub(crate) fn horner(coeffs: &[Real], x: Real) -> Real {
    coeffs.iter().rev().fold(0.0, |acc, &c| acc * x + c)
}

/// The entire-function coefficients of one section at `x = θ²` (see the [module docs](self)).
///
/// `a` and `b` are all that forward kinematics needs; `c`, `da` and `db` enter the Jacobian.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coefficients {
    /// `sin θ / θ`.
    pub a: Real,
    /// `(1 − cos θ) / θ²`.
    pub b: Real,
    /// `(θ − sin θ) / θ³`.
    pub c: Real,
    /// `d a / d(θ²) = (c − b) / 2`.
    pub da: Real,
    /// `d b / d(θ²) = (a / 2 − b) / θ²`.
    pub db: Real,
}

impl Coefficients {
    /// All five coefficients at `x = θ² ≥ 0`.
    #[inline]
    pub fn new(x: Real) -> Self {
        if x < SERIES_LIMIT {
            Self {
                a: estrin10(&A_SERIES, x),
                b: estrin10(&B_SERIES, x),
                c: estrin10(&C_SERIES, x),
                da: estrin10(&DA_SERIES, x),
                db: estrin10(&DB_SERIES, x),
            }
        } else {
            let theta = x.sqrt();
            let (sin, cos) = theta.sin_cos();
            let a = sin / theta;
            let b = (1.0 - cos) / x;
            let c = (theta - sin) / (theta * x);
            Self {
                a,
                b,
                c,
                da: 0.5 * (c - b),
                db: (0.5 * a - b) / x,
            }
        }
    }

    /// Only `a` and `b`, from the signed bending angle `θ` (no square root needed).
    #[inline]
    pub(crate) fn forward_from_theta(theta: Real) -> (Real, Real) {
        let x = theta * theta;
        if x < SERIES_LIMIT {
            (estrin10(&A_SERIES, x), estrin10(&B_SERIES, x))
        } else {
            let (sin, cos) = theta.sin_cos();
            (sin / theta, (1.0 - cos) / x)
        }
    }

    /// Only `a` and `b` at `x = θ²`.
    #[inline]
    pub(crate) fn forward(x: Real) -> (Real, Real) {
        if x < SERIES_LIMIT {
            (estrin10(&A_SERIES, x), estrin10(&B_SERIES, x))
        } else {
            Self::forward_from_theta(x.sqrt())
        }
    }
}

/// `sin t / t`, exact to rounding for every `t` (series near 0).
#[inline]
pub fn sinc(t: Real) -> Real {
    Coefficients::forward_from_theta(t).0
}

/// The skew-symmetric matrix `[w]×` with `[w]× y = w × y`.
#[inline]
pub fn skew(w: &Vec3) -> Matrix3<Real> {
    Matrix3::new(0.0, -w.z, w.y, w.z, 0.0, -w.x, -w.y, w.x, 0.0)
}

/// Axis-angle vector (radians) of a rotation: the logarithm map of SO(3).
///
/// Uses `atan2(|vee(R − Rᵀ)| / 2, (tr R − 1) / 2)` for the angle, which keeps full relative
/// precision for small rotations (an `acos` of the trace loses half the digits there), and
/// falls back to nalgebra's eigen-based form within 0.15 rad of π, where the antisymmetric
/// part vanishes.
pub fn rotation_log(r: &Rotation3<Real>) -> Vec3 {
    let m = r.matrix();
    let w = Vec3::new(
        m[(2, 1)] - m[(1, 2)],
        m[(0, 2)] - m[(2, 0)],
        m[(1, 0)] - m[(0, 1)],
    );
    let sin = 0.5 * w.norm();
    let cos = 0.5 * (m.trace() - 1.0);
    let angle = sin.atan2(cos);
    if angle < std::f64::consts::PI - 0.15 {
        w * (0.5 / sinc(angle))
    } else {
        r.scaled_axis()
    }
}

/// Rotation angle (rad) of a rotation, accurate for small angles (see [`rotation_log`]).
pub fn rotation_angle(r: &Rotation3<Real>) -> Real {
    rotation_log(r).norm()
}

/// Builds a pose from a translation (m) and a rotation.
#[inline]
pub fn pose(translation: Vec3, rotation: Rotation3<Real>) -> Pose {
    Pose::from_parts(translation.into(), rotation)
}

/// A pure translation along `z` (m): the usual connector between stacked modules.
#[inline]
pub fn z_offset(length: Real) -> Pose {
    pose(Vec3::new(0.0, 0.0, length), Rotation3::identity())
}

/// Position (m) and rotation-angle (rad) distance between two poses.
pub fn pose_distance(a: &Pose, b: &Pose) -> (Real, Real) {
    let dp = (a.translation.vector - b.translation.vector).norm();
    let dr = rotation_angle(&(a.rotation.inverse() * b.rotation));
    (dp, dr)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference values from the closed forms far from zero, and limits at zero.
    #[test]
    fn series_and_closed_forms_agree_at_the_switch() {
        let below = Coefficients::new(SERIES_LIMIT * (1.0 - 1e-15));
        let above = Coefficients::new(SERIES_LIMIT);
        for (l, r) in [
            (below.a, above.a),
            (below.b, above.b),
            (below.c, above.c),
            (below.da, above.da),
            (below.db, above.db),
        ] {
            // A few ulps of the closed forms' cancellation at θ = 1 (c and db lose ≤ 12 ulps).
            assert!((l - r).abs() <= 1e-14 * r.abs(), "{l} vs {r}");
        }
        let zero = Coefficients::new(0.0);
        assert_eq!(zero.a, 1.0);
        assert_eq!(zero.b, 0.5);
        assert_eq!(zero.c, 1.0 / 6.0);
        assert_eq!(zero.da, -1.0 / 6.0);
        assert_eq!(zero.db, -1.0 / 24.0);
    }

    #[test]
    fn series_match_closed_forms_in_the_interior() {
        // At θ = 0.9 the closed forms lose at most ~|value / cancelled part| ulps:
        // c and db here lose about 1e-15 relative, so 1e-13 leaves margin and still catches
        // a wrong coefficient (which would be off by ≥ 1e-8).
        let theta: Real = 0.9;
        let x = theta * theta;
        let s = Coefficients::new(x);
        let (sin, cos) = theta.sin_cos();
        let a = sin / theta;
        let b = (1.0 - cos) / x;
        let c = (theta - sin) / (theta * x);
        assert!((s.a - a).abs() < 1e-15);
        assert!((s.b - b).abs() < 1e-15);
        assert!((s.c - c).abs() < 1e-13);
        assert!((s.da - 0.5 * (c - b)).abs() < 1e-13);
        assert!((s.db - (0.5 * a - b) / x).abs() < 1e-13);
    }
}
