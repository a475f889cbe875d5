//! One constant-curvature arc in exponential coordinates `q = (s, u, v)` with its first and
//! second derivatives: the building block of the reduced model's exact Newton matrix.
//!
//! `R = I + a K + b K²`, `K = [(−v, u, 0)]×`, `p = s (b u, b v, a)` (as in
//! [`cc_kinematics::arc`]), and the centroid of the arc `p̄ = s (c u, c v, b)`
//! (`∫₀ˢ p dt = s² (c u, c v, b)`), with `a, b, c` the entire functions
//! `f_n(x) = Σ (−1)^k x^k / (2k + n)!` of `x = u² + v²` for `n = 1, 2, 3`. Their derivatives
//! follow from `2x f_n' = f_{n−1} − n f_n` (`f_0 = cos θ`, `f_0' = −a/2`): from the series below
//! `x = 4` and from the recurrence above, where it loses at most two digits.

use cc_kinematics::nalgebra::Matrix3;
use cc_kinematics::{Real, Vec3};

/// `f_n` and its first two derivatives in `x` for `n = 1, 2, 3` (a, b, c).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Coeffs {
    pub(crate) f: [Real; 3],
    pub(crate) d1: [Real; 3],
    pub(crate) d2: [Real; 3],
}

/// Series terms below `x = 1` (truncation `x^11/(22+n)!` < 1e-21) and below `x = 4`
/// (`4^16/(32+n)!` < 1e-25).
const TERMS_SMALL: usize = 11;
const TERMS: usize = 16;
const SERIES_LIMIT: Real = 4.0;

/// Maclaurin coefficients of `f_n`, `f_n'` and `f_n''` in `x` for `n = 1, 2, 3`:
/// `f_n = Σ (−1)^k x^k / (2k + n)!`.
const fn series(n: usize, derivative: usize) -> [Real; TERMS] {
    let mut out = [0.0; TERMS];
    let mut k = 0;
    while k < TERMS {
        // Coefficient of x^k in the `derivative`-th derivative: term k + d of f, times its
        // falling factorial.
        let kk = k + derivative;
        let mut inv = 1.0;
        let mut m = 1;
        while m <= 2 * kk + n {
            inv /= m as Real;
            m += 1;
        }
        let mut fall = 1.0;
        let mut j = 0;
        while j < derivative {
            fall *= (kk - j) as Real;
            j += 1;
        }
        let sign = if kk.is_multiple_of(2) { 1.0 } else { -1.0 };
        out[k] = sign * fall * inv;
        k += 1;
    }
    out
}

const SERIES: [[[Real; TERMS]; 3]; 3] = [
    [series(1, 0), series(1, 1), series(1, 2)],
    [series(2, 0), series(2, 1), series(2, 2)],
    [series(3, 0), series(3, 1), series(3, 2)],
];

#[inline]
fn horner(c: &[Real], x: Real) -> Real {
    c.iter().rev().fold(0.0, |acc, &v| acc * x + v)
}

impl Coeffs {
    /// Values and first derivatives only (`d2` left zero).
    fn first(x: Real) -> Self {
        if x < SERIES_LIMIT {
            let terms = if x < 1.0 { TERMS_SMALL } else { TERMS };
            let mut f = [0.0; 3];
            let mut d1 = [0.0; 3];
            for i in 0..3 {
                f[i] = horner(&SERIES[i][0][..terms], x);
                d1[i] = horner(&SERIES[i][1][..terms], x);
            }
            Self {
                f,
                d1,
                d2: [0.0; 3],
            }
        } else {
            Self::new(x)
        }
    }

    pub(crate) fn new(x: Real) -> Self {
        if x < SERIES_LIMIT {
            let terms = if x < 1.0 { TERMS_SMALL } else { TERMS };
            let mut f = [0.0; 3];
            let mut d1 = [0.0; 3];
            let mut d2 = [0.0; 3];
            for i in 0..3 {
                f[i] = horner(&SERIES[i][0][..terms], x);
                d1[i] = horner(&SERIES[i][1][..terms], x);
                d2[i] = horner(&SERIES[i][2][..terms], x);
            }
            Self { f, d1, d2 }
        } else {
            let theta = x.sqrt();
            let (sin, cos) = theta.sin_cos();
            let a = sin / theta;
            let b = (1.0 - cos) / x;
            let c = (theta - sin) / (theta * x);
            let f = [a, b, c];
            let f0 = cos;
            let d0 = -0.5 * a;
            let mut d1 = [0.0; 3];
            let prev = [f0, a, b];
            for i in 0..3 {
                d1[i] = (prev[i] - (i + 1) as Real * f[i]) / (2.0 * x);
            }
            let dprev = [d0, d1[0], d1[1]];
            let mut d2 = [0.0; 3];
            for i in 0..3 {
                d2[i] = (dprev[i] - (i + 3) as Real * d1[i]) / (2.0 * x);
            }
            Self { f, d1, d2 }
        }
    }
}

/// Value, gradient and Hessian of a scalar function of `(s, u, v)`.
type Second = (Real, [Real; 3], [[Real; 3]; 3]);

/// `g(x)` with `x = u² + v²`: value, gradient and Hessian in `(s, u, v)` (no `s` dependence).
fn through_x(g: Real, g1: Real, g2: Real, u: Real, v: Real) -> Second {
    let gu = 2.0 * u * g1;
    let gv = 2.0 * v * g1;
    let guu = 4.0 * u * u * g2 + 2.0 * g1;
    let gvv = 4.0 * v * v * g2 + 2.0 * g1;
    let guv = 4.0 * u * v * g2;
    (
        g,
        [0.0, gu, gv],
        [[0.0; 3], [0.0, guu, guv], [0.0, guv, gvv]],
    )
}

/// Product of two functions with their gradients and Hessians.
#[allow(clippy::needless_range_loop)] // index loops mirror the product rule
fn product(a: &Second, b: &Second) -> Second {
    let mut g = [0.0; 3];
    let mut h = [[0.0; 3]; 3];
    for i in 0..3 {
        g[i] = a.1[i] * b.0 + a.0 * b.1[i];
        for j in 0..3 {
            h[i][j] = a.2[i][j] * b.0 + a.1[i] * b.1[j] + a.1[j] * b.1[i] + a.0 * b.2[i][j];
        }
    }
    (a.0 * b.0, g, h)
}

fn linear(i: usize, value: Real) -> Second {
    let mut g = [0.0; 3];
    g[i] = 1.0;
    (value, g, [[0.0; 3]; 3])
}

/// An arc and its derivatives at `q = (s, u, v)`: rotation, position and centroid.
#[derive(Clone, Debug)]
pub(crate) struct ArcDerivs {
    pub(crate) r: Matrix3<Real>,
    pub(crate) p: Vec3,
    pub(crate) dr: [Matrix3<Real>; 3],
    pub(crate) dp: [Vec3; 3],
    pub(crate) ddr: [[Matrix3<Real>; 3]; 3],
    pub(crate) ddp: [[Vec3; 3]; 3],
    /// Centroid `s (c u, c v, b)` and its derivatives.
    pub(crate) centroid: Vec3,
    pub(crate) dcentroid: [Vec3; 3],
    pub(crate) ddcentroid: [[Vec3; 3]; 3],
}

impl ArcDerivs {
    /// Value and first derivatives only when `second` is false (second derivatives zero).
    pub(crate) fn with_order(s: Real, u: Real, v: Real, second: bool) -> Self {
        if !second {
            return Self::first(s, u, v);
        }
        let x = u * u + v * v;
        let c = Coeffs::new(x);
        let a = through_x(c.f[0], c.d1[0], c.d2[0], u, v);
        let b = through_x(c.f[1], c.d1[1], c.d2[1], u, v);
        let cc = through_x(c.f[2], c.d1[2], c.d2[2], u, v);
        let (fs, fu, fv) = (linear(0, s), linear(1, u), linear(2, v));
        // Position components s·b·u, s·b·v, s·a and centroid s·c·u, s·c·v, s·b.
        let sb = product(&fs, &b);
        let sc = product(&fs, &cc);
        let comps = [product(&sb, &fu), product(&sb, &fv), product(&fs, &a)];
        let cents = [product(&sc, &fu), product(&sc, &fv), sb];
        let vec_of = |c: &[Second; 3]| -> (Vec3, [Vec3; 3], [[Vec3; 3]; 3]) {
            let v0 = Vec3::new(c[0].0, c[1].0, c[2].0);
            let d = [0, 1, 2].map(|i| Vec3::new(c[0].1[i], c[1].1[i], c[2].1[i]));
            let dd = [0, 1, 2]
                .map(|i| [0, 1, 2].map(|j| Vec3::new(c[0].2[i][j], c[1].2[i][j], c[2].2[i][j])));
            (v0, d, dd)
        };
        let (p, dp, ddp) = vec_of(&comps);
        let (centroid, dcentroid, ddcentroid) = vec_of(&cents);
        // R = I + a K + b K² with K linear in (u, v): K_u = [e_y]×, K_v = −[e_x]×.
        let k = skew(&Vec3::new(-v, u, 0.0));
        let kd = [Matrix3::zeros(), skew(&Vec3::y()), -skew(&Vec3::x())];
        let k2 = k * k;
        // (K²)_i = K_i K + K K_i, (K²)_ij = K_i K_j + K_j K_i.
        let k2d = kd.map(|ki| ki * k + k * ki);
        // K_i K_j + K_j K_i for i, j ∈ {u, v}: constants.
        let kk = [
            [Matrix3::zeros(); 3],
            [
                Matrix3::zeros(),
                kd[1] * kd[1] * 2.0,
                kd[1] * kd[2] + kd[2] * kd[1],
            ],
            [
                Matrix3::zeros(),
                kd[2] * kd[1] + kd[1] * kd[2],
                kd[2] * kd[2] * 2.0,
            ],
        ];
        let r = Matrix3::identity() + k * a.0 + k2 * b.0;
        let mut dr = [Matrix3::zeros(); 3];
        let mut ddr = [[Matrix3::zeros(); 3]; 3];
        for i in 1..3 {
            dr[i] = k * a.1[i] + kd[i] * a.0 + k2 * b.1[i] + k2d[i] * b.0;
            if !second {
                continue;
            }
            for j in 1..3 {
                ddr[i][j] = k * a.2[i][j]
                    + kd[i] * a.1[j]
                    + kd[j] * a.1[i]
                    + k2 * b.2[i][j]
                    + k2d[i] * b.1[j]
                    + k2d[j] * b.1[i]
                    + kk[i][j] * b.0;
            }
        }
        Self {
            r,
            p,
            dr,
            dp,
            ddr,
            ddp,
            centroid,
            dcentroid,
            ddcentroid,
        }
    }
}

impl ArcDerivs {
    /// Value and first derivatives in closed form (the residual without its Jacobian): the
    /// product rule on `p = s (b u, b v, a)`, the centroid `s (c u, c v, b)` and
    /// `R = I + a K + b K²`, with `∂f/∂u = 2u f'`, `∂f/∂v = 2v f'`.
    fn first(s: Real, u: Real, v: Real) -> Self {
        let co = Coeffs::first(u * u + v * v);
        let [a, b, c] = co.f;
        let (au, av) = (2.0 * u * co.d1[0], 2.0 * v * co.d1[0]);
        let (bu, bv) = (2.0 * u * co.d1[1], 2.0 * v * co.d1[1]);
        let (cu, cv) = (2.0 * u * co.d1[2], 2.0 * v * co.d1[2]);
        let p = Vec3::new(s * b * u, s * b * v, s * a);
        let dp = [
            Vec3::new(b * u, b * v, a),
            Vec3::new(s * (bu * u + b), s * bu * v, s * au),
            Vec3::new(s * bv * u, s * (bv * v + b), s * av),
        ];
        let centroid = Vec3::new(s * c * u, s * c * v, s * b);
        let dcentroid = [
            Vec3::new(c * u, c * v, b),
            Vec3::new(s * (cu * u + c), s * cu * v, s * bu),
            Vec3::new(s * cv * u, s * (cv * v + c), s * bv),
        ];
        let k = skew(&Vec3::new(-v, u, 0.0));
        let k2 = k * k;
        let ku = skew(&Vec3::y());
        let kv = -skew(&Vec3::x());
        let r = Matrix3::identity() + k * a + k2 * b;
        let dr = [
            Matrix3::zeros(),
            k * au + ku * a + k2 * bu + (ku * k + k * ku) * b,
            k * av + kv * a + k2 * bv + (kv * k + k * kv) * b,
        ];
        Self {
            r,
            p,
            dr,
            dp,
            ddr: [[Matrix3::zeros(); 3]; 3],
            ddp: [[Vec3::zeros(); 3]; 3],
            centroid,
            dcentroid,
            ddcentroid: [[Vec3::zeros(); 3]; 3],
        }
    }
}

/// The centroid `s (c u, c v, b)` of the arc `(s, u, v)` alone.
pub(crate) fn centroid(s: Real, u: Real, v: Real) -> Vec3 {
    let c = Coeffs::new(u * u + v * v);
    Vec3::new(s * c.f[2] * u, s * c.f[2] * v, s * c.f[1])
}

/// `[w]×`.
pub(crate) fn skew(w: &Vec3) -> Matrix3<Real> {
    cc_kinematics::math::skew(w)
}

/// `vee` of the skew part of `m`: `(m32 − m23, m13 − m31, m21 − m12) / 2`.
pub(crate) fn vee(m: &Matrix3<Real>) -> Vec3 {
    Vec3::new(
        m[(2, 1)] - m[(1, 2)],
        m[(0, 2)] - m[(2, 0)],
        m[(1, 0)] - m[(0, 1)],
    ) * 0.5
}

#[cfg(test)]
mod tests {
    use super::*;
    use cc_kinematics::ExpCoords;

    #[test]
    fn coefficients_agree_across_the_switch_and_with_closed_forms() {
        let small = Coeffs::new(1.0 - 1e-15);
        let large = Coeffs::new(1.0);
        for i in 0..3 {
            // 11 vs 16 terms at x = 1: equal to rounding.
            assert!(
                (small.f[i] - large.f[i]).abs() < 1e-15
                    && (small.d2[i] - large.d2[i]).abs() < 1e-15
            );
        }
        let below = Coeffs::new(SERIES_LIMIT * (1.0 - 1e-15));
        let above = Coeffs::new(SERIES_LIMIT);
        for i in 0..3 {
            // The recurrence loses about two digits at x = 4 in the second derivatives.
            assert!((below.f[i] - above.f[i]).abs() < 1e-15);
            assert!((below.d1[i] - above.d1[i]).abs() < 1e-14);
            assert!(
                (below.d2[i] - above.d2[i]).abs() < 1e-13,
                "{i}: {} {}",
                below.d2[i],
                above.d2[i]
            );
        }
        let z = Coeffs::new(0.0);
        assert_eq!(z.f, [1.0, 0.5, 1.0 / 6.0]);
        assert_eq!(z.d1, [-1.0 / 6.0, -1.0 / 24.0, -1.0 / 120.0]);
    }

    #[test]
    fn transform_matches_cc_kinematics_and_derivatives_match_differences() {
        for &(s, u, v) in &[
            (0.12, 0.0, 0.0),
            (0.1, 0.4, -0.3),
            (0.2, 1.9, 0.8),
            (0.15, -2.5, 1.7),
        ] {
            let d = ArcDerivs::with_order(s, u, v, true);
            let t = ExpCoords::new(s, u, v).transform();
            assert!((d.r - t.rotation.matrix()).amax() < 1e-15);
            assert!((d.p - t.translation.vector).amax() < 1e-16);
            // Central differences, h = 1e-6: truncation h² |f'''| ~ 1e-12, rounding ε/h ~ 1e-10.
            let h = 1e-6;
            let q = [s, u, v];
            for i in 0..3 {
                let mut qp = q;
                let mut qm = q;
                qp[i] += h;
                qm[i] -= h;
                let (dp, dm) = (
                    ArcDerivs::with_order(qp[0], qp[1], qp[2], true),
                    ArcDerivs::with_order(qm[0], qm[1], qm[2], true),
                );
                assert!(((dp.r - dm.r) / (2.0 * h) - d.dr[i]).amax() < 1e-8);
                assert!(((dp.p - dm.p) / (2.0 * h) - d.dp[i]).amax() < 1e-8);
                assert!(((dp.centroid - dm.centroid) / (2.0 * h) - d.dcentroid[i]).amax() < 1e-8);
                for j in 0..3 {
                    assert!(((dp.dr[j] - dm.dr[j]) / (2.0 * h) - d.ddr[i][j]).amax() < 1e-7);
                    assert!(((dp.dp[j] - dm.dp[j]) / (2.0 * h) - d.ddp[i][j]).amax() < 1e-7);
                    assert!(
                        ((dp.dcentroid[j] - dm.dcentroid[j]) / (2.0 * h) - d.ddcentroid[i][j])
                            .amax()
                            < 1e-7
                    );
                }
            }
            // The centroid is the mean of the arc's points (Simpson on 2000 panels).
            let n = 2000;
            let mut acc = Vec3::zeros();
            for k in 0..=n {
                let w = if k == 0 || k == n {
                    1.0
                } else if k % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                acc += ExpCoords::new(s, u, v)
                    .sub_arc(s * k as Real / n as Real)
                    .transform()
                    .translation
                    .vector
                    * w;
            }
            let mean = acc / (3.0 * n as Real);
            assert!(
                (mean - d.centroid).amax() < 1e-13,
                "{mean} vs {}",
                d.centroid
            );
        }
    }

    /// The closed-form first order (no Hessians) is the same arithmetic regrouped: it agrees
    /// with the product-rule version to rounding (1e-13 of entries of order 1).
    #[test]
    fn first_order_matches_the_full_derivatives() {
        for &(s, u, v) in &[
            (0.2, 0.0, 0.0),
            (0.15, 0.3, -0.2),
            (0.3, 1.4, 0.9),
            (0.1, -2.5, 1.0),
        ] {
            let full = ArcDerivs::with_order(s, u, v, true);
            let first = ArcDerivs::with_order(s, u, v, false);
            assert!((full.r - first.r).amax() < 1e-13 && (full.p - first.p).amax() < 1e-13);
            assert!((full.centroid - first.centroid).amax() < 1e-13);
            for a in 0..3 {
                assert!((full.dr[a] - first.dr[a]).amax() < 1e-13, "dr {a}");
                assert!((full.dp[a] - first.dp[a]).amax() < 1e-13, "dp {a}");
                assert!(
                    (full.dcentroid[a] - first.dcentroid[a]).amax() < 1e-13,
                    "dc {a}"
                );
            }
        }
    }
}
