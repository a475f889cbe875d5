//! A section's arc from the poses of its base and tip plates (motion capture, section 2.4.4).
//!
//! One estimator, [`from_plates`]: section 2.4.4's method with the bending direction read in
//! the base plate's frame. The plate poses `B` (base) and `T` (tip) are given in any common
//! frame (the camera's), `z` along each plate's normal:
//!
//! * bend angle from the plate normals, `θ = atan2(‖b_n × t_n‖, b_n · t_n)` ([`bend_angle`]);
//! * chord `l = ‖p_t − p_b‖`, radius `ρ = √(l² / 2(1 − cos θ))` by the cosine rule, evaluated
//!   as `ρ = l / (2 sin(θ/2))`, so `s = ρ θ = l / sinc(θ/2)` is finite at `θ = 0`; `κ = θ / s`;
//! * bending direction from the tip offset **in the base-plate frame**,
//!   `d = R_bᵀ (p_t − p_b)`, `φ = atan2(d_y, d_x)`, set to 0 while the horizontal offset
//!   `√(d_x² + d_y²)` is below the dead zone [`MocapSettings::dead_zone`] (metres).
//!
//! [`arc_from_chord`] is the last two steps on their own: the arc of a given bend angle whose
//! tip lies at a given offset, `φ` read in the offset's frame.
//!
//! The estimate ([`MocapEstimate`]) carries two diagnostics the printed formulas cannot see:
//! the **torsion** (rotation about the tip normal between the measured tip plate and the
//! fitted arc's, 0 for a constant-curvature arc) and the **position residual** (distance
//! between the measured tip position and the fitted arc's tip). Under noise, or when the
//! section is not exactly an arc (load, twist), the plate normals (which give `θ`) and the tip
//! offset (which gives `φ` and `l`) describe different arcs; the residual measures by how much.
//!
//! # Where this departs from the printed formulas
//! * **`φ` in the base-plate frame.** The dissertation writes
//!   `φ = atan((p_ty − p_by)/(p_tx − p_bx))` with world (camera) coordinates: that is the
//!   section's `φ` only when the base plate is level and its `x` axis is the camera's; any
//!   other base (a tilted mount, every section but the first of an arm) biases it by the base's
//!   heading. Here the offset is rotated into the base plate's frame first. The printed
//!   world-frame variant is kept, to measure that bias, in the facade's reproduction
//!   (`cc_toolkit::reproduce::module::printed_plate_estimate`).
//! * **Dead zone in metres.** The dissertation's `ε_dz` has no value; the default 0.5 mm is of
//!   the order of the tracker's sub-millimetre noise and equals the horizontal offset
//!   `s (1 − cos θ)/θ ≈ s θ / 2` of a 0.02 rad bend of a 4.5 cm section (the Fig. 2.10 step).
//! * **`atan` is `atan2`**, quadrant-correct.
//!
//! # Why φ comes from the offset, not from the rotation
//! The exact inverse of the forward map could also take `φ` from the logarithm of the relative
//! rotation `B⁻¹T` (noise `σ_φ ≈ √2 σ_R / θ`) instead of the tip offset (`σ_φ ≈ √2 σ_p /
//! (s θ / 2)`). With marker rigid bodies about 50 mm across (0.2 mm per axis on positions,
//! 0.23° per axis on orientations) the offset was measured slightly better on every bend
//! range when issue 11 chose between them (8.1° against 9.6° RMS for θ ∈ [1°, 5°], 0.52°
//! against 0.62° for θ ∈ [20°, 45°]), and `s`, `θ` agreed to the digit, so only the
//! offset-based estimator is kept.

use crate::error::SensingError;
use cc_kinematics::math::{rotation_log, sinc};
use cc_kinematics::param::{self, InvalidParameter};
use cc_kinematics::{ArcParams, Pose, Real, Vec3};
use serde::{Deserialize, Serialize};

/// A section's arc estimated from plate poses, with the estimator's diagnostics.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MocapEstimate {
    /// The arc: `s` (m), `κ ≥ 0` (1/m), `φ ∈ (−π, π]` in the base-plate frame.
    pub arc: ArcParams,
    /// Rotation about the tip normal from the fitted arc's tip plate to the measured one, rad
    /// (0 for a constant-curvature arc without noise).
    pub torsion: Real,
    /// Distance between the measured tip position and the fitted arc's tip, m.
    pub position_residual: Real,
}

/// Settings of [`from_plates`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MocapSettings {
    /// Dead zone `ε_dz` on the horizontal tip offset, m: below it `φ = 0` (default: `5e-4`,
    /// see the module docs).
    pub dead_zone: Real,
}

impl Default for MocapSettings {
    fn default() -> Self {
        Self { dead_zone: 5e-4 }
    }
}

impl MocapSettings {
    /// Checks the dead zone (finite, `≥ 0`).
    ///
    /// # Errors
    /// [`SensingError::Invalid`] naming the field.
    pub fn validate(&self) -> Result<(), SensingError> {
        param::non_negative("mocap.dead_zone [m]", self.dead_zone).map_err(invalid)?;
        Ok(())
    }
}

fn invalid(e: InvalidParameter) -> SensingError {
    SensingError::Invalid {
        field: e.name,
        value: e.value,
        reason: e.rule,
    }
}

fn check_pose(what: &'static str, p: &Pose) -> Result<(), SensingError> {
    let finite = p.translation.vector.iter().all(|x| x.is_finite())
        && p.rotation.matrix().iter().all(|x| x.is_finite());
    if finite {
        Ok(())
    } else {
        Err(SensingError::Invalid {
            field: what,
            value: Real::NAN,
            reason: "pose must be finite",
        })
    }
}

/// The angle between the plate normals (`z` axes), rad, in `[0, π]`:
/// `θ = atan2(‖b_n × t_n‖, b_n · t_n)`.
///
/// ```
/// use cc_sensing::mocap::bend_angle;
/// use cc_sensing::kinematics::{ArcParams, Pose};
/// let tip = ArcParams::from_bend_angle(0.1, 0.4, 1.0).to_exp().transform();
/// assert!((bend_angle(&Pose::identity(), &tip) - 0.4).abs() < 1e-15);
/// ```
pub fn bend_angle(base: &Pose, tip: &Pose) -> Real {
    let bn: Vec3 = base.rotation * Vec3::z();
    let tn: Vec3 = tip.rotation * Vec3::z();
    bn.cross(&tn).norm().atan2(bn.dot(&tn))
}

/// The arc of bend angle `bend_angle` (rad) whose tip lies at `chord` (m) from its base:
/// `s = ‖chord‖ / sinc(θ/2)`, `κ = θ / s`, `φ = atan2(chord_y, chord_x)` in the frame `chord`
/// is expressed in, 0 while `√(chord_x² + chord_y²)` is below `settings.dead_zone`.
///
/// ```
/// use cc_sensing::mocap::{MocapSettings, arc_from_chord};
/// use cc_sensing::kinematics::ArcParams;
/// let a = ArcParams::from_bend_angle(0.1, 0.4, 1.0);
/// let chord = a.to_exp().transform().translation.vector;
/// let back = arc_from_chord(0.4, &chord, &MocapSettings::default())?;
/// assert!((back.length - 0.1).abs() < 1e-15 && (back.bend_direction - 1.0).abs() < 1e-12);
/// # Ok::<(), cc_sensing::SensingError>(())
/// ```
///
/// # Errors
/// [`SensingError::Invalid`] for a non-finite angle or chord, an angle outside `[0, π]`, or
/// invalid settings.
pub fn arc_from_chord(
    bend_angle: Real,
    chord: &Vec3,
    settings: &MocapSettings,
) -> Result<ArcParams, SensingError> {
    settings.validate()?;
    param::finite("chord.x [m]", chord.x).map_err(invalid)?;
    param::finite("chord.y [m]", chord.y).map_err(invalid)?;
    param::finite("chord.z [m]", chord.z).map_err(invalid)?;
    if !(0.0..=std::f64::consts::PI).contains(&bend_angle) {
        return Err(SensingError::Invalid {
            field: "bend angle [rad]",
            value: bend_angle,
            reason: "must lie in [0, pi]",
        });
    }
    // ρ = √(l²/2(1 − cos θ)) = l / (2 sin(θ/2)); s = ρ θ = l / sinc(θ/2).
    let s = chord.norm() / sinc(0.5 * bend_angle);
    let kappa = if bend_angle == 0.0 || s == 0.0 {
        0.0
    } else {
        bend_angle / s
    };
    let phi = if chord.x.hypot(chord.y) < settings.dead_zone {
        0.0
    } else {
        chord.y.atan2(chord.x)
    };
    Ok(ArcParams::new(s, kappa, phi))
}

/// Section 2.4.4's estimator with `φ` in the base-plate frame (module docs): the arc from the
/// base and tip plate poses, both in the same (any) frame.
///
/// ```
/// use cc_sensing::mocap::{MocapSettings, from_plates};
/// use cc_sensing::kinematics::{ArcParams, Pose};
/// let a = ArcParams::from_bend_angle(0.045, 30f64.to_radians(), 1.2);
/// let tip = a.to_exp().transform();
/// let e = from_plates(&Pose::identity(), &tip, &MocapSettings::default())?;
/// assert!((e.arc.curvature - a.curvature).abs() < 1e-12);
/// assert!(e.position_residual < 1e-15 && e.torsion.abs() < 1e-15);
/// # Ok::<(), cc_sensing::SensingError>(())
/// ```
///
/// # Errors
/// [`SensingError::Invalid`] for a non-finite pose or invalid settings.
pub fn from_plates(
    base: &Pose,
    tip: &Pose,
    settings: &MocapSettings,
) -> Result<MocapEstimate, SensingError> {
    check_pose("base plate pose", base)?;
    check_pose("tip plate pose", tip)?;
    let chord = base.rotation.inverse() * (tip.translation.vector - base.translation.vector);
    let arc = arc_from_chord(bend_angle(base, tip), &chord, settings)?;
    let fitted = arc.to_exp().transform();
    let rel = base.inverse() * tip;
    let torsion = rotation_log(&(fitted.rotation.inverse() * rel.rotation)).z;
    Ok(MocapEstimate {
        arc,
        torsion,
        position_residual: (fitted.translation.vector - rel.translation.vector).norm(),
    })
}

// Transitional items, not part of the API: `examples/sensing_eval.rs` (stream SENSING of
// issue 11, which replaces that example by `cc_toolkit::reproduce::sensing`) still calls them.
// Delete them with that example.

#[doc(hidden)]
pub type DissertationMocap = MocapSettings;

#[doc(hidden)]
pub fn from_plates_dissertation(
    base: &Pose,
    tip: &Pose,
    settings: &MocapSettings,
) -> Result<MocapEstimate, SensingError> {
    check_pose("base plate pose", base)?;
    check_pose("tip plate pose", tip)?;
    let chord = tip.translation.vector - base.translation.vector;
    let arc = arc_from_chord(bend_angle(base, tip), &chord, settings)?;
    let fitted = base * arc.to_exp().transform();
    Ok(MocapEstimate {
        arc,
        torsion: 0.0,
        position_residual: (fitted.translation.vector - tip.translation.vector).norm(),
    })
}

#[doc(hidden)]
pub fn from_plates_exact(base: &Pose, tip: &Pose) -> Result<MocapEstimate, SensingError> {
    check_pose("base plate pose", base)?;
    check_pose("tip plate pose", tip)?;
    let rel = base.inverse() * tip;
    let w = rotation_log(&rel.rotation);
    let (u, v) = (w.y, -w.x);
    let c = cc_kinematics::math::Coefficients::new(u * u + v * v);
    let dir = Vec3::new(c.b * u, c.b * v, c.a);
    let p = rel.translation.vector;
    let s = p.dot(&dir) / dir.norm_squared();
    if !(s.is_finite() && s > 0.0) {
        return Err(SensingError::Invalid {
            field: "relative pose: fitted arc length [m]",
            value: s,
            reason: "the tip plate is not ahead of the base plate",
        });
    }
    Ok(MocapEstimate {
        arc: cc_kinematics::ExpCoords::new(s, u, v).to_arc(),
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
        /// Without noise the estimator inverts the forward map from any base pose: the plate
        /// frames are exact, so only rounding of poses of unit scale remains (≈ 1e-16 m and
        /// rad; 1e-12 leaves four orders of margin). φ, the torsion and the residual are exact
        /// where the horizontal offset exceeds 1 mm, outside the dead zone: there a rounding
        /// error δ ≈ 1e-16 m moves φ by δ / offset ≤ 1e-13.
        #[test]
        fn inverts_the_forward_map_from_any_base(
            a in section_arc(&Section::origami_gen2()),
            base_rot in prop::array::uniform3(-3.0..3.0f64),
            base_pos in prop::array::uniform3(-1.0..1.0f64),
        ) {
            let base = pose(Vec3::from(base_pos), Rotation3::new(Vec3::from(base_rot)));
            let tip = base * a.to_exp().transform();
            let e = from_plates(&base, &tip, &MocapSettings::default()).unwrap();
            let want = a.canonical();
            prop_assert!((e.arc.length - want.length).abs() < 1e-12);
            prop_assert!((e.arc.bend_angle() - want.bend_angle()).abs() < 1e-12);
            let offset = a.to_exp().transform().translation.vector.xy().norm();
            if offset > 1e-3 {
                prop_assert!(wrap(e.arc.bend_direction - want.bend_direction).abs() < 1e-9);
                prop_assert!(e.torsion.abs() < 1e-12 && e.position_residual < 1e-12);
            } else if offset < 4e-4 {
                // Inside the dead zone φ reads 0: the fitted tip is the true one turned by
                // φ about the base normal, at most 2 · offset away, and the tip plates differ
                // by at most twice the bend angle.
                prop_assert_eq!(e.arc.bend_direction, 0.0);
                prop_assert!(e.position_residual <= 2.0 * offset + 1e-12);
                prop_assert!(e.torsion.abs() <= 2.0 * want.bend_angle() + 1e-12);
            }
        }

        /// The plate formulas recover the arc (no noise, outside the dead zone): with
        /// `s ≥ 3 cm` and `θ ≥ 0.05` the offset `s (1 − cos θ)/θ` is at least 0.75 mm.
        #[test]
        fn plate_formulas_recover_the_arc(s in 0.03f64..0.2, theta in 0.05f64..2.5, phi in -3.1f64..3.1) {
            let a = ArcParams::from_bend_angle(s, theta, phi);
            let m = from_plates(&Pose::identity(), &a.to_exp().transform(), &MocapSettings::default()).unwrap();
            prop_assert!((m.arc.length - s).abs() < 1e-12);
            prop_assert!((m.arc.bend_angle() - theta).abs() < 1e-12);
            prop_assert!((m.arc.bend_direction - phi).abs() < 1e-9);
        }
    }

    /// A twist of the tip plate about its own normal is reported as torsion and does not
    /// change the arc (the normal and the offset are unchanged).
    #[test]
    fn torsion_is_reported_and_ignored() {
        let a = ArcParams::new(0.12, 5.0, 0.4);
        let twist = pose(
            Vec3::zeros(),
            Rotation3::from_axis_angle(&Vec3::z_axis(), 0.1),
        );
        let tip = a.to_exp().transform() * twist;
        let e = from_plates(&Pose::identity(), &tip, &MocapSettings::default()).unwrap();
        assert!((e.torsion - 0.1).abs() < 1e-12, "{}", e.torsion);
        assert!((e.arc.curvature - 5.0).abs() < 1e-12);
        assert!((e.arc.bend_direction - 0.4).abs() < 1e-12);
        assert!(e.position_residual < 1e-15);
    }

    /// The dead zone acts on the horizontal offset in metres: a bend whose offset is just
    /// under it reads φ = 0, one just over it reads its direction.
    #[test]
    fn dead_zone_is_on_the_horizontal_offset() {
        let settings = MocapSettings { dead_zone: 1e-3 };
        let s: Real = 0.05;
        // Offset s (1 − cos θ)/θ = 1 mm at θ ≈ 0.04 rad; bracket it.
        let offset = |t: Real| s * (1.0 - t.cos()) / t;
        for (theta, inside) in [(0.039, true), (0.041, false)] {
            assert_eq!(offset(theta) < 1e-3, inside);
            let tip = ArcParams::from_bend_angle(s, theta, 2.0)
                .to_exp()
                .transform();
            let e = from_plates(&Pose::identity(), &tip, &settings).unwrap();
            let want = if inside { 0.0 } else { 2.0 };
            assert!((e.arc.bend_direction - want).abs() < 1e-9, "{theta}");
            // θ and s do not depend on the dead zone.
            assert!((e.arc.bend_angle() - theta).abs() < 1e-12);
        }
    }

    #[test]
    fn bad_input_is_refused() {
        let mut p = Pose::identity();
        p.translation.vector.x = Real::NAN;
        let ok = MocapSettings::default();
        assert!(from_plates(&Pose::identity(), &p, &ok).is_err());
        assert!(from_plates(&p, &Pose::identity(), &ok).is_err());
        let bad = MocapSettings { dead_zone: -1.0 };
        assert!(from_plates(&Pose::identity(), &Pose::identity(), &bad).is_err());
        assert!(bad.validate().is_err());
        assert!(arc_from_chord(4.0, &Vec3::z(), &ok).is_err());
        assert!(arc_from_chord(0.1, &Vec3::new(Real::INFINITY, 0.0, 0.0), &ok).is_err());
    }
}
