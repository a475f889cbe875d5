//! One constant-curvature arc: its parameterisations and its rigid transform.
//!
//! Three readings of the same arc, all in SI units:
//!
//! * [`ArcParams`] `(s, κ, φ)`: arc length (m), signed curvature (1/m), bending direction (rad).
//!   The dissertation's parameters. `φ` is undefined when the arc is straight, and a negative
//!   `κ` is the same arc as `(s, −κ, φ + π)`.
//! * `(s, θ, φ)` with `θ = κ s` the bending angle (rad): [`ArcParams::bend_angle`],
//!   [`ArcParams::from_bend_angle`].
//! * [`ExpCoords`] `(s, u, v)` with `u = θ cos φ`, `v = θ sin φ`: exponential coordinates,
//!   smooth and one-to-one through the straight configuration. `(−v, u, 0)` is the axis-angle
//!   vector of the tip rotation in the section base frame.
//!
//! # Frames
//! The section base frame has `z` along the backbone tangent at the base; `φ = 0` bends toward
//! `+x`. The tip frame is the twist-free transform of eq. 3.1,
//! `T = Rz(φ) [Ry(θ) | p] Rz(−φ)` (Webster & Jones 2010), written singularity-free as
//!
//! ```text
//! R = I + a K + b K²,   K = [(−v, u, 0)]×,
//! p = s (b u, b v, a),
//! ```
//! with `a = sin θ / θ` and `b = (1 − cos θ) / θ²` (see [`crate::math`]).

use crate::math::{Coefficients, Pose, Real, Vec3};
use nalgebra::{Matrix3, Rotation3};
use serde::{Deserialize, Serialize};

/// Arc parameters of one section: `(s, κ, φ)` in (m, 1/m, rad).
///
/// Serialised as `{"s": .., "kappa": .., "phi": ..}`, the `cctk` configuration format.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArcParams {
    /// Arc length `s` of the backbone, metres.
    #[serde(rename = "s")]
    pub length: Real,
    /// Signed curvature `κ`, 1/m. Negative values bend toward `φ + π`.
    #[serde(rename = "kappa")]
    pub curvature: Real,
    /// Bending direction `φ`, radians, measured from the base frame's `+x` about `+z`.
    #[serde(rename = "phi")]
    pub bend_direction: Real,
}

impl ArcParams {
    /// `(s, κ, φ)` in (m, 1/m, rad). No checks: see [`crate::Section::check_arc`] for limits.
    pub const fn new(length: Real, curvature: Real, bend_direction: Real) -> Self {
        Self {
            length,
            curvature,
            bend_direction,
        }
    }

    /// A straight arc of length `s` (m), with `φ = 0`.
    pub const fn straight(length: Real) -> Self {
        Self::new(length, 0.0, 0.0)
    }

    /// From `(s, θ, φ)`: length (m), bending angle (rad), direction (rad).
    /// At `s = 0` the curvature is set to 0 (a zero-length arc cannot bend).
    pub fn from_bend_angle(length: Real, bend_angle: Real, bend_direction: Real) -> Self {
        let curvature = if length == 0.0 {
            0.0
        } else {
            bend_angle / length
        };
        Self::new(length, curvature, bend_direction)
    }

    /// Bending angle `θ = κ s`, radians (signed like `κ`).
    pub fn bend_angle(&self) -> Real {
        self.curvature * self.length
    }

    /// The exponential coordinates of this arc.
    pub fn to_exp(&self) -> ExpCoords {
        let theta = self.bend_angle();
        let (sin, cos) = self.bend_direction.sin_cos();
        ExpCoords::new(self.length, theta * cos, theta * sin)
    }

    /// The same arc with `κ ≥ 0` and `φ ∈ (−π, π]`; `φ = 0` when straight.
    pub fn canonical(&self) -> Self {
        self.to_exp().to_arc()
    }

    /// True when every field is finite.
    pub fn is_finite(&self) -> bool {
        self.length.is_finite() && self.curvature.is_finite() && self.bend_direction.is_finite()
    }
}

/// Exponential coordinates `(s, u, v)` of one section: length (m) and the bending vector
/// `(u, v) = θ (cos φ, sin φ)` (rad). Smooth through the straight configuration.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExpCoords {
    /// Arc length `s`, metres.
    #[serde(rename = "s")]
    pub length: Real,
    /// `u = θ cos φ`, radians.
    pub u: Real,
    /// `v = θ sin φ`, radians.
    pub v: Real,
}

impl ExpCoords {
    /// `(s, u, v)` in (m, rad, rad).
    pub const fn new(length: Real, u: Real, v: Real) -> Self {
        Self { length, u, v }
    }

    /// Unsigned bending angle `|θ| = √(u² + v²)`, radians.
    pub fn bend_angle(&self) -> Real {
        self.u.hypot(self.v)
    }

    /// Arc parameters with `κ ≥ 0` and `φ ∈ (−π, π]` (`φ = 0` when straight).
    /// At `s = 0` the curvature is reported as 0.
    pub fn to_arc(&self) -> ArcParams {
        let theta = self.bend_angle();
        let phi = if theta == 0.0 {
            0.0
        } else {
            self.v.atan2(self.u)
        };
        ArcParams::from_bend_angle(self.length, theta, phi)
    }

    /// True when every field is finite.
    pub fn is_finite(&self) -> bool {
        self.length.is_finite() && self.u.is_finite() && self.v.is_finite()
    }

    /// The sub-arc from the base to arc length `t` (m) along this arc: same curvature and
    /// direction, so `(u, v)` scale by `t / s`.
    pub fn sub_arc(&self, t: Real) -> Self {
        if self.length == 0.0 {
            return Self::new(t, 0.0, 0.0);
        }
        let f = t / self.length;
        Self::new(t, self.u * f, self.v * f)
    }

    /// Tip pose of the arc in its base frame (see the [module docs](self)).
    #[inline]
    pub fn transform(&self) -> Pose {
        let x = self.u * self.u + self.v * self.v;
        let (a, b) = Coefficients::forward(x);
        arc_transform(self.length, self.u, self.v, x, a, b)
    }
}

/// The tip pose from precomputed `x = u² + v²` and coefficients `a(x)`, `b(x)`.
#[inline]
pub(crate) fn arc_transform(s: Real, u: Real, v: Real, x: Real, a: Real, b: Real) -> Pose {
    let buv = b * u * v;
    let (au, av) = (a * u, a * v);
    // Row-major entries of R = I + a K + b K² (module docs).
    let r = Matrix3::new(
        1.0 - b * u * u,
        -buv,
        au,
        -buv,
        1.0 - b * v * v,
        av,
        -au,
        -av,
        1.0 - b * x,
    );
    let p = Vec3::new(s * b * u, s * b * v, s * a);
    Pose::from_parts(p.into(), Rotation3::from_matrix_unchecked(r))
}

/// Anything that describes one section's shape: [`ArcParams`] or [`ExpCoords`].
///
/// Forward kinematics and Jacobians are generic over it, so callers keep whichever
/// parameterisation they have without conversion code.
pub trait SectionShape: Copy {
    /// The exponential coordinates of this shape.
    fn exp_coords(&self) -> ExpCoords;
    /// The arc parameters of this shape (for `ExpCoords`, the canonical ones).
    fn arc_params(&self) -> ArcParams;
    /// The section's tip pose in its base frame.
    fn transform(&self) -> Pose;
    /// True when every number is finite.
    fn is_finite(&self) -> bool;
    /// Arc length `s`, m.
    fn length(&self) -> Real;
}

impl SectionShape for ArcParams {
    #[inline]
    fn exp_coords(&self) -> ExpCoords {
        self.to_exp()
    }
    #[inline]
    fn arc_params(&self) -> ArcParams {
        *self
    }
    #[inline]
    fn transform(&self) -> Pose {
        let theta = self.bend_angle();
        let (a, b) = Coefficients::forward_from_theta(theta);
        let (sin, cos) = self.bend_direction.sin_cos();
        let (u, v) = (theta * cos, theta * sin);
        arc_transform(self.length, u, v, theta * theta, a, b)
    }
    #[inline]
    fn is_finite(&self) -> bool {
        Self::is_finite(self)
    }
    #[inline]
    fn length(&self) -> Real {
        self.length
    }
}

impl SectionShape for ExpCoords {
    #[inline]
    fn exp_coords(&self) -> ExpCoords {
        *self
    }
    #[inline]
    fn arc_params(&self) -> ArcParams {
        self.to_arc()
    }
    #[inline]
    fn transform(&self) -> Pose {
        Self::transform(self)
    }
    #[inline]
    fn is_finite(&self) -> bool {
        Self::is_finite(self)
    }
    #[inline]
    fn length(&self) -> Real {
        self.length
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;
    use std::f64::consts::PI;

    /// Eq. 3.1 as the product Rz(φ) [Ry(θ) | p] Rz(−φ) with the textbook trigonometric forms.
    fn trigonometric_transform(s: Real, kappa: Real, phi: Real) -> Pose {
        let theta = kappa * s;
        let rz = |a: Real| Rotation3::from_axis_angle(&Vector3::z_axis(), a);
        let ry = Rotation3::from_axis_angle(&Vector3::y_axis(), theta);
        let p = Vec3::new(
            phi.cos() * (1.0 - theta.cos()) / kappa,
            phi.sin() * (1.0 - theta.cos()) / kappa,
            theta.sin() / kappa,
        );
        Pose::from_parts(p.into(), rz(phi) * ry * rz(-phi))
    }

    #[test]
    fn matches_the_trigonometric_form_away_from_straight() {
        for &(s, k, phi) in &[(0.1, 5.0, 0.3), (0.18, -9.0, 2.0), (0.05, 60.0, -PI)] {
            let ours = ArcParams::new(s, k, phi).transform();
            let reference = trigonometric_transform(s, k, phi);
            let (dp, dr) = crate::math::pose_distance(&ours, &reference);
            // Both are evaluated to a few ulps of O(s) and O(1) quantities.
            assert!(dp < 1e-15 && dr < 1e-14, "{dp} {dr}");
        }
    }

    #[test]
    fn straight_is_a_pure_translation() {
        let t = ArcParams::new(0.12, 0.0, 1.0).transform();
        assert_eq!(t.translation.vector, Vec3::new(0.0, 0.0, 0.12));
        assert_eq!(*t.rotation.matrix(), Matrix3::identity());
    }

    #[test]
    fn negative_curvature_is_the_opposite_direction() {
        let a = ArcParams::new(0.1, -7.0, 0.4).transform();
        let b = ArcParams::new(0.1, 7.0, 0.4 + PI).transform();
        let (dp, dr) = crate::math::pose_distance(&a, &b);
        assert!(dp < 1e-16 && dr < 1e-15);
    }
}
