//! Arc parameters ↔ tendon lengths, for both routing models, in closed form both ways.
//!
//! # The maps
//! With `d_i = r cos(φ − α_i)` the offset of tendon `i` in the bending plane, eq. 2.4 and its
//! continuous limit read, in exponential coordinates `q = (s, u, v)`,
//!
//! ```text
//! l_i = σ(θ²) · (s − r (u cos α_i + v sin α_i)),     i.e.   l = σ(θ²) · M q,
//! σ = 1                      (continuous routing)
//! σ = sin(θ / 2n) / (θ / 2n)  (n straight chords between spacer disks)
//! ```
//!
//! where `M` has rows `(1, −r cos α_i, −r sin α_i)`. Three distinct tendon angles put three
//! distinct points on a circle, which are never collinear, so `M` is invertible for *any* hole
//! angles: no Newton iteration is ever needed.
//!
//! # The inverse
//! `w = M⁻¹ l = σ · q`. For continuous routing that is the answer. For chords,
//! `|(w_u, w_v)| = σ θ = 2n sin(θ / 2n)`, so `θ = 2n asin(|(w_u, w_v)| / 2n)` and `q = w / σ`:
//! the exact closed-form inverse of the chord model (Jones & Walker 2006 give it for the
//! 120° layout), unique for `θ < nπ`.
//!
//! `w_u` and `w_v` are linear combinations of tendon-length *differences* (the rows of `M⁻¹`
//! for `u` and `v` sum to zero), and they are evaluated that way. The dissertation's eqs. 2.1–2.3
//! instead take the square root of `l₁² + l₂² + l₃² − l₁l₂ − l₁l₃ − l₂l₃`, which cancels
//! catastrophically near straight: `cc_toolkit::reproduce::kinematics` keeps that form and
//! measures the digits it loses (see `RESULTS.md` at the repository root, section
//! «Tendon-length inverse near straight (eqs. 2.1–2.3)»).

use crate::arc::{ExpCoords, SectionShape};
use crate::error::{KinematicsError, TendonIssue};
use crate::math::{Coefficients, Real};
use crate::section::{Routing, Section};
use nalgebra::{Matrix3, Vector3};

/// The tendon geometry of one section, with its trigonometry and `M⁻¹` precomputed.
///
/// Built once per section by [`TendonMap::new`] (a [`crate::Robot`] holds one per section).
/// Lengths in metres; configurations in exponential coordinates or arc parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TendonMap {
    radius: Real,
    cos: [Real; 3],
    sin: [Real; 3],
    m: Matrix3<Real>,
    m_inv: Matrix3<Real>,
    /// `2n` for chord routing, `None` for continuous.
    two_n: Option<Real>,
}

impl TendonMap {
    /// Precomputes the map of a section. The section should have passed
    /// [`Section::validate`]; with coincident tendon angles `M` is singular and the inverse map
    /// returns non-finite values.
    pub fn new(section: &Section) -> Self {
        let r = section.tendon_radius;
        let mut cos = [0.0; 3];
        let mut sin = [0.0; 3];
        for (i, a) in section.tendon_angles.iter().enumerate() {
            (sin[i], cos[i]) = a.sin_cos();
        }
        let m = Matrix3::from_fn(|i, j| match j {
            0 => 1.0,
            1 => -r * cos[i],
            _ => -r * sin[i],
        });
        let m_inv = m
            .try_inverse()
            .unwrap_or_else(|| Matrix3::from_element(Real::NAN));
        let two_n = match section.routing {
            Routing::Continuous => None,
            Routing::Disks { count } => Some(2.0 * Real::from(count)),
        };
        Self {
            radius: r,
            cos,
            sin,
            m,
            m_inv,
            two_n,
        }
    }

    /// The chord factor `σ(θ²)` and its derivative `dσ/d(θ²)`.
    #[inline]
    fn sigma(&self, x: Real) -> (Real, Real) {
        match self.two_n {
            None => (1.0, 0.0),
            Some(two_n) => {
                let scale = 1.0 / (two_n * two_n);
                let c = Coefficients::new(x * scale);
                (c.a, c.da * scale)
            }
        }
    }

    /// Tendon lengths `(l₁, l₂, l₃)` (m) of a configuration. No checks: far outside the limits
    /// a length may come out negative. Use [`crate::Robot::tendon_lengths`] for checked input.
    #[inline]
    pub fn lengths<S: SectionShape>(&self, shape: &S) -> [Real; 3] {
        let q = shape.exp_coords();
        let sigma = match self.two_n {
            None => 1.0,
            Some(two_n) => {
                let half = q.bend_angle() / two_n;
                crate::math::sinc(half)
            }
        };
        let r = self.radius;
        let l = |i: usize| sigma * (q.length - r * (q.u * self.cos[i] + q.v * self.sin[i]));
        [l(0), l(1), l(2)]
    }

    /// The exact inverse: the configuration (exponential coordinates) with these tendon
    /// lengths (m). Errors report section 0.
    pub fn arc(&self, lengths: [Real; 3]) -> Result<ExpCoords, KinematicsError> {
        let unreachable = |reason| KinematicsError::UnreachableTendons {
            section: 0,
            lengths,
            reason,
        };
        for (i, l) in lengths.iter().enumerate() {
            if !l.is_finite() {
                return Err(KinematicsError::NonFinite {
                    section: 0,
                    quantity: ["l1", "l2", "l3"][i],
                    value: *l,
                });
            }
            if *l <= 0.0 {
                return Err(unreachable(TendonIssue::NonPositive));
            }
        }
        let mi = &self.m_inv;
        // Mean-length part from the lengths; bending part from their differences (rows 1 and 2
        // of M⁻¹ sum to zero, so subtracting l₁ changes nothing but the rounding).
        let ws = mi[(0, 0)] * lengths[0] + mi[(0, 1)] * lengths[1] + mi[(0, 2)] * lengths[2];
        let (d1, d2) = (lengths[1] - lengths[0], lengths[2] - lengths[0]);
        let wu = mi[(1, 1)] * d1 + mi[(1, 2)] * d2;
        let wv = mi[(2, 1)] * d1 + mi[(2, 2)] * d2;
        if ws <= 0.0 {
            return Err(unreachable(TendonIssue::NonPositiveBackbone));
        }
        let Some(two_n) = self.two_n else {
            return Ok(ExpCoords::new(ws, wu, wv));
        };
        let t = wu.hypot(wv) / two_n;
        if t > 1.0 {
            return Err(unreachable(TendonIssue::BeyondChordModel));
        }
        let half = t.asin();
        let sigma = crate::math::sinc(half);
        Ok(ExpCoords::new(ws / sigma, wu / sigma, wv / sigma))
    }

    /// `∂l / ∂(s, u, v)` at a configuration (rows: tendons; columns: s, u, v).
    pub fn length_jacobian(&self, q: &ExpCoords) -> Matrix3<Real> {
        let x = q.u * q.u + q.v * q.v;
        let (sigma, dsigma) = self.sigma(x);
        let mq = self.m * Vector3::new(q.length, q.u, q.v);
        let grad = Vector3::new(0.0, 2.0 * q.u * dsigma, 2.0 * q.v * dsigma);
        self.m * sigma + mq * grad.transpose()
    }

    /// `∂(s, u, v) / ∂l` at a configuration: the inverse of [`Self::length_jacobian`], in closed
    /// form (Sherman–Morrison; its denominator is `cos(θ / 2n) > 0` inside the limits).
    #[inline]
    pub fn exp_jacobian(&self, q: &ExpCoords) -> Matrix3<Real> {
        if self.two_n.is_none() {
            return self.m_inv;
        }
        let x = q.u * q.u + q.v * q.v;
        let (sigma, dsigma) = self.sigma(x);
        // l = M g(q), g = σ q, ∂g/∂q = σ I + q ∇σᵀ with ∇σ = 2σ'(0, u, v).
        let qv = Vector3::new(q.length, q.u, q.v);
        let grad = Vector3::new(0.0, 2.0 * q.u * dsigma, 2.0 * q.v * dsigma);
        let denom = sigma + 2.0 * x * dsigma;
        let g_inv = (Matrix3::identity() - qv * grad.transpose() / denom) / sigma;
        g_inv * self.m_inv
    }

    /// The tendon radius, m.
    pub fn radius(&self) -> Real {
        self.radius
    }

    /// Length (m) within this section of a tendon that passes it at angle `angle` (rad), at
    /// this section's tendon radius and routing: `σ(θ²) (s − r (u cos α + v sin α))`. The
    /// base-routed tendons of distal sections pass a proximal section this way
    /// ([`crate::actuator`]).
    #[inline]
    pub fn length_at<S: SectionShape>(&self, shape: &S, angle: Real) -> Real {
        let q = shape.exp_coords();
        let (sin, cos) = angle.sin_cos();
        let (sigma, _) = self.sigma(q.u * q.u + q.v * q.v);
        sigma * (q.length - self.radius * (q.u * cos + q.v * sin))
    }

    /// `∂l / ∂(s, u, v)` of [`Self::length_at`].
    pub fn length_at_gradient(&self, q: &ExpCoords, angle: Real) -> Vector3<Real> {
        let (sin, cos) = angle.sin_cos();
        let (sigma, dsigma) = self.sigma(q.u * q.u + q.v * q.v);
        let r = self.radius;
        let lin = q.length - r * (q.u * cos + q.v * sin);
        Vector3::new(
            sigma,
            -sigma * r * cos + lin * 2.0 * q.u * dsigma,
            -sigma * r * sin + lin * 2.0 * q.v * dsigma,
        )
    }

    /// The inverse for a section of fixed length `length` (m): the bend `(u, v)` from the
    /// tendon-length *differences* alone (rows 2 and 3 of `M⁻¹`, as [`Self::arc`]), `s =
    /// length`. The common mode of the three lengths, which a fixed-length section cannot
    /// follow, is ignored (in a real robot it is taken up by slack or compression). Errors
    /// report section 0.
    pub fn arc_fixed_length(
        &self,
        lengths: [Real; 3],
        length: Real,
    ) -> Result<ExpCoords, KinematicsError> {
        for (i, l) in lengths.iter().enumerate() {
            if !l.is_finite() {
                return Err(KinematicsError::NonFinite {
                    section: 0,
                    quantity: ["l1", "l2", "l3"][i],
                    value: *l,
                });
            }
        }
        let mi = &self.m_inv;
        let (d1, d2) = (lengths[1] - lengths[0], lengths[2] - lengths[0]);
        let wu = mi[(1, 1)] * d1 + mi[(1, 2)] * d2;
        let wv = mi[(2, 1)] * d1 + mi[(2, 2)] * d2;
        let Some(two_n) = self.two_n else {
            return Ok(ExpCoords::new(length, wu, wv));
        };
        let t = wu.hypot(wv) / two_n;
        if t > 1.0 {
            return Err(KinematicsError::UnreachableTendons {
                section: 0,
                lengths,
                reason: TendonIssue::BeyondChordModel,
            });
        }
        let sigma = crate::math::sinc(t.asin());
        Ok(ExpCoords::new(length, wu / sigma, wv / sigma))
    }

    /// `∂(s, u, v) / ∂l` of [`Self::arc_fixed_length`]: [`Self::exp_jacobian`] with the `s`
    /// row zero (its `u` and `v` rows depend on the length differences only).
    pub fn exp_jacobian_fixed_length(&self, q: &ExpCoords) -> Matrix3<Real> {
        let mut j = self.exp_jacobian(q);
        j.row_mut(0).fill(0.0);
        j
    }
}
