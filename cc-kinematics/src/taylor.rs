//! The Taylor-expanded (polynomial) model of Godage et al., used by the dissertation.
//!
//! A [`TaylorModel`] of degree `N` replaces `sin θ` and `cos θ` by their Maclaurin polynomials of
//! degree `N`, so every coefficient of [`crate::math::Coefficients`] becomes a polynomial in
//! `x = θ²` and forward kinematics and Jacobian are polynomials in `(s, u, v)`:
//!
//! ```text
//! a_N = Σ_{2k+1 ≤ N} (−1)^k x^k / (2k+1)!     b_N = Σ_{2k+2 ≤ N} (−1)^k x^k / (2k+2)!
//! c_N = Σ_{2k+3 ≤ N} (−1)^k x^k / (2k+3)!     a_N', b_N' their derivatives in x
//! ```
//!
//! The Taylor Jacobian is the exact Jacobian's formula ([`crate::jacobian`]) with these
//! polynomials in place of the entire functions; the Taylor forward kinematics likewise.
//! Its rotation is then only approximately orthonormal.
//!
//! # Error bound, and the dissertation's claim
//! The omitted tails are alternating series whose terms decrease while
//! `x < (2k+2)(2k+3)` at the first omitted index `k`, so each coefficient error is at most its
//! first omitted term. Per section, with `Δa`, `Δb` those bounds,
//!
//! ```text
//! |p_N − p| ≤ s (θ |Δb| + |Δa|),      ‖R_N − R‖_F ≤ √2 (θ |Δa| + θ² |Δb|),
//! ```
//!
//! returned by [`TaylorModel::section_error_bound`] and checked against the true errors in
//! the tests. For the dissertation's degree 10 at `θ = π`: `Δa ≤ π¹⁰/11! = 2.3e-3`, and the
//! measured tip-position error is 0.228 % of the section length, not the "maximum error of
//! 0.05 %" claimed in section 3.3. Degree 10 meets the claim for `θ ≤ 2.70 rad` (154.5°);
//! degree 12 meets it up to `θ = π` (0.0145 %); and over every preset's range (95.5° at most)
//! degree 10 is far inside it (4.1e-6 of the section length, 0.0004 %).
//! These figures are measured by the `taylor_claim` test (run it with `--nocapture`).

use crate::arc::{SectionShape, arc_transform};
use crate::error::KinematicsError;
use crate::math::{
    A_SERIES, B_SERIES, C_SERIES, Coefficients, DA_SERIES, DB_SERIES, INV_FACTORIAL, Pose, Real,
    horner,
};
use crate::robot::Robot;

/// Largest supported degree (the series tables hold ten terms each).
pub const MAX_TAYLOR_DEGREE: u32 = 19;

/// The dissertation's degree (section 3.3).
pub const DEFAULT_TAYLOR_DEGREE: u32 = 10;

/// Polynomial coefficients of a given degree (see the [module docs](self)).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TaylorModel {
    degree: u32,
    len_a: usize,
    len_b: usize,
    len_c: usize,
}

impl Default for TaylorModel {
    fn default() -> Self {
        Self::new(DEFAULT_TAYLOR_DEGREE).unwrap_or_else(|_| unreachable!("degree 10 is valid"))
    }
}

impl TaylorModel {
    /// A model of degree `2 ≤ degree ≤ 19` in `θ`.
    pub fn new(degree: u32) -> Result<Self, KinematicsError> {
        if !(2..=MAX_TAYLOR_DEGREE).contains(&degree) {
            return Err(KinematicsError::InvalidSetting {
                name: "Taylor degree",
                value: Real::from(degree),
                reason: "must be between 2 and 19",
            });
        }
        let n = degree as usize;
        Ok(Self {
            degree,
            len_a: n.div_ceil(2),
            len_b: n / 2,
            len_c: (n - 1) / 2,
        })
    }

    /// The degree in `θ`.
    pub fn degree(&self) -> u32 {
        self.degree
    }

    /// The truncated coefficients at `x = θ²`.
    #[inline]
    pub fn coefficients(&self, x: Real) -> Coefficients {
        Coefficients {
            a: horner(&A_SERIES[..self.len_a], x),
            b: horner(&B_SERIES[..self.len_b], x),
            c: horner(&C_SERIES[..self.len_c], x),
            da: horner(&DA_SERIES[..self.len_a - 1], x),
            db: horner(&DB_SERIES[..self.len_b.saturating_sub(1)], x),
        }
    }

    /// Bounds on one section's errors at bending angle `θ` (rad): `(position error / s,
    /// Frobenius rotation error)`. Valid while the omitted terms decrease, i.e. for
    /// `θ² < (2k+2)(2k+3)` at the first omitted index (θ < 12.4 rad for degree 10); `None` beyond.
    pub fn section_error_bound(&self, theta: Real) -> Option<(Real, Real)> {
        let x = theta * theta;
        let t = theta.abs();
        // First omitted term of a (index len_a, factorial 2k+1) and of b (index len_b, 2k+2).
        let (ka, kb) = (self.len_a, self.len_b);
        if x >= ((2 * ka + 2) * (2 * ka + 3)) as Real || x >= ((2 * kb + 3) * (2 * kb + 4)) as Real
        {
            return None;
        }
        let da = x.powi(ka as i32) * INV_FACTORIAL[2 * ka + 1];
        let db = x.powi(kb as i32) * INV_FACTORIAL[2 * kb + 2];
        let sqrt2 = std::f64::consts::SQRT_2;
        Some((t * db + da, sqrt2 * (t * da + x * db)))
    }
}

impl Robot {
    /// Tip pose of the Taylor-expanded model (its rotation is orthonormal only to the
    /// truncation error). Checks size, finiteness and `s ≥ 0`.
    pub fn tip_pose_taylor<S: SectionShape>(
        &self,
        q: &[S],
        model: &TaylorModel,
    ) -> Result<Pose, KinematicsError> {
        self.check_input(q)?;
        let mut acc = *self.base();
        for (i, shape) in q.iter().enumerate() {
            let e = shape.exp_coords();
            let x = e.u * e.u + e.v * e.v;
            let c = model.coefficients(x);
            acc = self.then_connector(i, acc * arc_transform(e.length, e.u, e.v, x, c.a, c.b));
        }
        Ok(acc)
    }
}
