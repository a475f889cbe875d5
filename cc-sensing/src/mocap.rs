//! A section's configuration from the poses of its base and tip plates (motion capture).
//!
//! Two estimators of `(s, κ, φ)` from the plate poses `B` (base) and `T` (tip), both in the
//! world (camera) frame, `z` along the plate normal:
//!
//! * [`from_plates_dissertation`], section 2.4.4 as printed:
//!   `θ = atan(‖t_n × b_n‖ / t_n·b_n)` from the plate normals, chord `l = ‖p_b − p_t‖`,
//!   `ρ = √(l² / 2(1 − cos θ))` by the cosine rule, `κ = 1/ρ`, `s = ρθ`, and
//!   `φ = atan((p_ty − p_by)/(p_tx − p_bx))` from the tip offset, set to 0 inside a dead-zone
//!   `ε_dz` (m) of horizontal offset. The cosine rule is evaluated in the equivalent stable
//!   form `ρ = l / (2 sin(θ/2))`, `s = l / sinc(θ/2)`, which is finite at `θ = 0`; `atan` is
//!   the quadrant-correct `atan2`.
//! * [`from_plates_exact`], the exact inverse of the forward map
//!   ([`ExpCoords::transform`]): the relative transform `B⁻¹T` has the rotation
//!   `exp([(−v, u, 0)]×)`, so `(u, v)` come from the rotation logarithm
//!   ([`rotation_log`]), and `s` is the least-squares fit of the position
//!   `p = s (b u, b v, a)`. Any component of the rotation about the base `z` axis is
//!   torsion, which the constant-curvature model does not have; it is reported
//!   ([`MocapEstimate::torsion`]) and ignored.
//!
//! # Where the dissertation's formulas lose accuracy
//! 1. **`φ` is read in the world frame.** The printed `φ` uses world `x`, `y` of the tip
//!    offset; it equals the section's `φ` only when the base plate is level and its `x` axis
//!    is the world's. A rotated or tilted base (any section but the first of an arm, or a
//!    tilted mount) biases it by the base's heading, without limit. The exact inverse uses
//!    `B⁻¹T` and has no such bias (test `dissertation_phi_is_world_frame`).
//! 2. **`φ` is noisy near straight, in both estimators.** The horizontal tip offset is
//!    `s (1 − cos θ)/θ ≈ sθ/2`, so position noise `σ_p` on both plates gives
//!    `σ_φ ≈ √2 σ_p / (sθ/2)` for the printed formula; the exact inverse takes `φ` from the
//!    relative rotation, `σ_φ ≈ √2 σ_R / θ`. Which is better depends on the tracker. Measured
//!    by the `sensing_eval` example (2000 pose pairs per row, 0.2 mm per axis on positions,
//!    0.23° per axis on orientations, i.e. marker rigid bodies about 50 mm across), φ RMS on a
//!    level base: 8.1° (printed) vs 9.6° (exact) for θ ∈ [1°, 5°], 0.52° vs 0.62° for
//!    θ ∈ [20°, 45°], 0.27° vs 0.31° for θ ∈ [45°, 90°]; `s` and `θ` agree to the digit
//!    (≈ 0.3 mm, 0.32°). So with this noise the printed `φ` is slightly better on a level,
//!    unrotated base; the dead-zone (0.5 mm by default) only suppresses the smallest offsets.
//!    On a base tilted 20° and turned 30°, the printed `φ` is off by 101°, 73° and 39° RMS in
//!    the three bands, the exact one by 9.2°, 0.61° and 0.31° (item 1).
//! 3. **Bending plane and tip offset can disagree.** Under noise, or when the section is not
//!    exactly a constant-curvature arc (load, twist), the rotation axis (which gives `θ`) and
//!    the tip offset (which gives `φ` and `l`) describe different arcs; the printed
//!    formulas mix them without a consistency check. [`MocapEstimate::position_residual`] of
//!    the exact inverse reports the disagreement (distance between the measured tip
//!    position and the one of the fitted arc).

use crate::error::SensingError;
use cc_kinematics::math::{Coefficients, rotation_log, sinc};
use cc_kinematics::{ArcParams, ExpCoords, Pose, Real, Vec3};
use serde::{Deserialize, Serialize};

/// A configuration estimated from plate poses.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MocapEstimate {
    /// The arc, `κ ≥ 0`, `φ ∈ (−π, π]`.
    pub arc: ArcParams,
    /// Rotation about the base normal left over after fitting the arc, rad (0 for the
    /// dissertation's formulas, which cannot see it).
    pub torsion: Real,
    /// Distance between the measured tip position and the fitted arc's tip, m.
    pub position_residual: Real,
}

/// Settings of the dissertation's estimator.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DissertationMocap {
    /// Dead-zone `ε_dz` on the horizontal tip offset, m: below it `φ = 0` (default: 5e-4,
    /// a value of the order of the tracker's sub-millimetre noise; the dissertation gives none).
    pub dead_zone: Real,
}

impl Default for DissertationMocap {
    fn default() -> Self {
        Self { dead_zone: 5e-4 }
    }
}

fn check_pose(what: &'static str, p: &Pose) -> Result<(), SensingError> {
    let finite = p.translation.vector.iter().all(|x| x.is_finite())
        && p.rotation.matrix().iter().all(|x| x.is_finite());
    if !finite {
        return Err(SensingError::Invalid {
            field: what,
            value: Real::NAN,
            reason: "pose must be finite",
        });
    }
    Ok(())
}

/// Section 2.4.4's estimator (module docs), with the plate poses in the world frame.
pub fn from_plates_dissertation(
    base: &Pose,
    tip: &Pose,
    settings: &DissertationMocap,
) -> Result<MocapEstimate, SensingError> {
    check_pose("base plate pose", base)?;
    check_pose("tip plate pose", tip)?;
    crate::error::non_negative("dead_zone [m]", settings.dead_zone)?;
    let bn: Vec3 = base.rotation * Vec3::z();
    let tn: Vec3 = tip.rotation * Vec3::z();
    let theta = bn.cross(&tn).norm().atan2(bn.dot(&tn));
    let d = tip.translation.vector - base.translation.vector;
    let l = d.norm();
    // ρ = √(l²/2(1 − cos θ)) = l / (2 sin(θ/2)); s = ρ θ = l / sinc(θ/2).
    let s = l / sinc(0.5 * theta);
    let kappa = if theta == 0.0 { 0.0 } else { theta / s };
    let phi = if d.x.hypot(d.y) < settings.dead_zone {
        0.0
    } else {
        d.y.atan2(d.x)
    };
    let arc = ArcParams::new(s, kappa, phi);
    let fitted = base * arc.to_exp().transform();
    Ok(MocapEstimate {
        arc,
        torsion: 0.0,
        position_residual: (fitted.translation.vector - tip.translation.vector).norm(),
    })
}

/// The exact inverse of the forward map (module docs): `(s, κ, φ)` from `B⁻¹T`.
pub fn from_plates_exact(base: &Pose, tip: &Pose) -> Result<MocapEstimate, SensingError> {
    check_pose("base plate pose", base)?;
    check_pose("tip plate pose", tip)?;
    from_relative_transform(&(base.inverse() * tip))
}

/// The exact inverse from the relative transform `T_rel` (tip plate in the base-plate frame).
pub fn from_relative_transform(rel: &Pose) -> Result<MocapEstimate, SensingError> {
    check_pose("relative pose", rel)?;
    let w = rotation_log(&rel.rotation);
    let (u, v) = (w.y, -w.x);
    let c = Coefficients::new(u * u + v * v);
    let dir = Vec3::new(c.b * u, c.b * v, c.a);
    let p = rel.translation.vector;
    // |dir| ≥ a(θ) > 0 for θ < π: the fit is well posed on every reachable arc.
    let s = p.dot(&dir) / dir.norm_squared();
    if !(s.is_finite() && s > 0.0) {
        return Err(SensingError::Invalid {
            field: "relative pose: fitted arc length [m]",
            value: s,
            reason: "the tip plate is not ahead of the base plate",
        });
    }
    let exp = ExpCoords::new(s, u, v);
    Ok(MocapEstimate {
        arc: exp.to_arc(),
        torsion: w.z,
        position_residual: (p - dir * s).norm(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use cc_kinematics::Section;
    use cc_kinematics::math::pose;
    use cc_kinematics::proptest::section_arc;
    use nalgebra::Rotation3;
    use proptest::prelude::*;

    fn wrap(a: Real) -> Real {
        (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
    }

    proptest! {
        /// The exact inverse reproduces the forward map's arc, from any base pose.
        #[test]
        fn exact_inverse_round_trips(
            a in section_arc(&Section::origami_gen2()),
            base_rot in prop::array::uniform3(-3.0..3.0f64),
            base_pos in prop::array::uniform3(-1.0..1.0f64),
        ) {
            let base = pose(Vec3::from(base_pos), Rotation3::new(Vec3::from(base_rot)));
            let tip = base * a.to_exp().transform();
            let e = from_plates_exact(&base, &tip).unwrap();
            let want = a.canonical();
            prop_assert!((e.arc.length - want.length).abs() < 1e-12);
            prop_assert!((e.arc.bend_angle() - want.bend_angle()).abs() < 1e-12);
            if want.bend_angle() > 1e-6 {
                prop_assert!(wrap(e.arc.bend_direction - want.bend_direction).abs() < 1e-9);
            }
            prop_assert!(e.torsion.abs() < 1e-12 && e.position_residual < 1e-12);
        }

        /// With a level, unrotated base the dissertation's formulas are exact too (outside
        /// the dead-zone).
        #[test]
        fn dissertation_exact_with_world_aligned_base(a in section_arc(&Section::origami_gen2())) {
            let base = Pose::identity();
            let tip = a.to_exp().transform();
            let e = from_plates_dissertation(&base, &tip, &DissertationMocap::default()).unwrap();
            let want = a.canonical();
            prop_assert!((e.arc.length - want.length).abs() < 1e-12);
            prop_assert!((e.arc.bend_angle() - want.bend_angle()).abs() < 1e-12);
            let offset = tip.translation.vector.xy().norm();
            if offset > 1e-3 {
                prop_assert!(wrap(e.arc.bend_direction - want.bend_direction).abs() < 1e-9);
            } else if offset < 5e-4 {
                prop_assert_eq!(e.arc.bend_direction, 0.0);
            }
        }
    }

    /// A base rotated about the world z by 0.7 rad biases the printed φ by exactly 0.7 rad.
    #[test]
    fn dissertation_phi_is_world_frame() {
        let a = ArcParams::new(0.14, 4.0, 0.3);
        let base = pose(
            Vec3::zeros(),
            Rotation3::from_axis_angle(&Vec3::z_axis(), 0.7),
        );
        let tip = base * a.to_exp().transform();
        let d = from_plates_dissertation(&base, &tip, &DissertationMocap::default()).unwrap();
        let x = from_plates_exact(&base, &tip).unwrap();
        assert!((wrap(d.arc.bend_direction - 1.0)).abs() < 1e-12);
        assert!((x.arc.bend_direction - 0.3).abs() < 1e-12);
        // θ and s do not depend on the frame.
        assert!((d.arc.bend_angle() - 0.56).abs() < 1e-12);
        assert!((d.arc.length - 0.14).abs() < 1e-12);
    }

    #[test]
    fn bad_poses_are_refused() {
        let mut p = Pose::identity();
        p.translation.vector.x = Real::NAN;
        assert!(from_plates_exact(&Pose::identity(), &p).is_err());
        let behind = pose(Vec3::new(0.0, 0.0, -0.1), Rotation3::identity());
        assert!(from_plates_exact(&Pose::identity(), &behind).is_err());
        let settings = DissertationMocap { dead_zone: -1.0 };
        assert!(from_plates_dissertation(&Pose::identity(), &behind, &settings).is_err());
    }
}
