//! A section's arc from the poses of its base and tip plates (motion capture, section 2.4.4).
//!
//! One estimator, [`from_plates`]: section 2.4.4's method, with the bending plane read from
//! the plate normals in the base plate's frame. The plate poses `B` (base) and `T` (tip) are
//! given in any common frame (the camera's), `z` along each plate's normal:
//!
//! * the tip plate's normal in the base plate's frame, `n = R_bᵀ t_n`; for an arc
//!   `n = (sin θ cos φ, sin θ sin φ, cos θ)`, so
//! * the bend angle is the angle between the normals, `θ = atan2(‖(n_x, n_y)‖, n_z)`
//!   (the dissertation's `atan(‖t_n × b_n‖ / t_n · b_n)`, [`bend_angle`]);
//! * the bending direction is `φ = atan2(n_y, n_x)`, set to 0 while `θ` is below the dead zone
//!   [`MocapSettings::dead_zone`] (rad);
//! * chord `l = ‖p_t − p_b‖`, radius `ρ = √(l² / 2(1 − cos θ))` by the cosine rule, evaluated
//!   as `ρ = l / (2 sin(θ/2))`, so `s = ρ θ = l / sinc(θ/2)` is finite at `θ = 0`
//!   ([`arc_length_from_chord`]); `κ = θ / s`.
//!
//! The estimate ([`MocapEstimate`]) carries two diagnostics the printed formulas cannot see:
//! the **torsion** (rotation about the tip normal between the measured tip plate and the
//! fitted arc's, 0 for a constant-curvature arc) and the **position residual** (distance
//! between the measured tip position and the fitted arc's tip). Under noise, or when the
//! section is not exactly an arc (load, twist), the plate normals (which give `θ` and `φ`) and
//! the tip position (which gives `l`) describe different arcs; the residual measures by how
//! much.
//!
//! # Where this departs from the printed formulas
//! * **`φ` from the normals, in the base-plate frame.** The dissertation writes
//!   `φ = atan((p_ty − p_by)/(p_tx − p_bx))` with world (camera) coordinates: that is the
//!   section's `φ` only when the base plate is level and its `x` axis is the camera's; any
//!   other base (a tilted mount, every section but the first of an arm) biases it by the
//!   base's heading. Reading the offset in the base frame removes the bias but not the noise:
//!   the offset `s (1 − cos θ)/θ ≈ s θ / 2` is small, and both plates' position *and* the base
//!   plate's orientation noise enter it, `σ_φ ≈ 2 √(2σ_p²/s² + σ_R²) / θ`. The normals give
//!   `σ_φ ≈ √2 σ_R / θ`, at least `√2` times less at every `s`. Measured with marker rigid
//!   bodies about 50 mm across (0.2 mm per axis on positions, 0.23° on orientations), the
//!   normals' `φ` is more accurate than the base-frame offset's on every bend range, as
//!   predicted (`RESULTS.md` at the repository root, section «Shape from motion capture
//!   (section 2.4.4)»), so it is the one kept. The printed world-frame variant lives in
//!   the facade's reproduction (`cc_toolkit::reproduce::module::printed_plate_estimate`).
//! * **Dead zone on the bend angle, off by default.** The dissertation's `ε_dz` ("a small
//!   dead-zone around zero") has no value. With `φ` from the normals its noise is
//!   `√2 σ_R / θ`, a function of the bend, so the dead zone is an angle. As an estimate, a
//!   noisy `φ` is closer to the truth than a `φ` forced to 0, so the default is no dead zone;
//!   a controller that wants `φ` to hold still near straight sets one (the reproduction of
//!   Fig. 2.10 uses 0.02 rad, where a 1 mrad orientation noise moves `φ` by 4°). Near
//!   straight the tendon lengths hardly depend on `φ` (`u`, `v` are small), so the choice
//!   barely moves a cable controller either way.
//! * **`atan` is `atan2`**, quadrant-correct.

use crate::error::SensingError;
use cc_kinematics::math::{rotation_log, sinc};
use cc_kinematics::param;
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
    /// Dead zone `ε_dz` on the bend angle, rad: below it `φ = 0` (default: `0`, no dead zone;
    /// see the module docs).
    pub dead_zone: Real,
}

impl Default for MocapSettings {
    fn default() -> Self {
        Self { dead_zone: 0.0 }
    }
}

impl MocapSettings {
    /// Checks the dead zone (finite, `≥ 0`).
    ///
    /// # Errors
    /// [`SensingError::Invalid`] naming the field.
    pub fn validate(&self) -> Result<(), SensingError> {
        param::non_negative("mocap.dead_zone [rad]", self.dead_zone)?;
        Ok(())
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

/// The arc length (m) of a circular arc of bend angle `bend_angle` (rad) whose ends are
/// `chord` (m) apart: the cosine rule's `ρ θ` with `ρ = √(l² / 2(1 − cos θ))`, written
/// `l / sinc(θ/2)` so that it is exact at `θ = 0`.
///
/// ```
/// use cc_sensing::mocap::arc_length_from_chord;
/// assert_eq!(arc_length_from_chord(0.1, 0.0), 0.1);
/// let (s, theta) = (0.1_f64, 1.0_f64);
/// let chord = 2.0 * s / theta * (theta / 2.0).sin();
/// assert!((arc_length_from_chord(chord, theta) - s).abs() < 1e-16);
/// ```
pub fn arc_length_from_chord(chord: Real, bend_angle: Real) -> Real {
    chord / sinc(0.5 * bend_angle)
}

/// Section 2.4.4's estimator with the bending plane from the plate normals in the base-plate
/// frame (module docs): the arc from the base and tip plate poses, both in the same (any)
/// frame.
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
    settings.validate()?;
    let rel = base.inverse() * tip;
    let n: Vec3 = rel.rotation * Vec3::z();
    let theta = n.xy().norm().atan2(n.z);
    let s = arc_length_from_chord(rel.translation.vector.norm(), theta);
    let kappa = if theta == 0.0 || s == 0.0 {
        0.0
    } else {
        theta / s
    };
    let phi = if theta < settings.dead_zone {
        0.0
    } else {
        n.y.atan2(n.x)
    };
    let arc = ArcParams::new(s, kappa, phi);
    let fitted = arc.to_exp().transform();
    let torsion = rotation_log(&(fitted.rotation.inverse() * rel.rotation)).z;
    Ok(MocapEstimate {
        arc,
        torsion,
        position_residual: (fitted.translation.vector - rel.translation.vector).norm(),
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
        /// rad; 1e-12 leaves four orders of margin). At θ ≥ 1e-3 rad a rounding error
        /// δ ≈ 1e-16 of the normal moves φ by δ / sin θ ≤ 1e-13.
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
            prop_assert!(e.torsion.abs() < 1e-12 && e.position_residual < 1e-12);
            if want.bend_angle() >= 1e-3 {
                prop_assert!(wrap(e.arc.bend_direction - want.bend_direction).abs() < 1e-12);
            }
            // Inside a dead zone φ reads 0: the fitted tip is the true one turned by φ about
            // the base normal, at most twice the horizontal offset s θ / 2 away, and the tip
            // plates differ by at most twice the bend angle.
            let zone = MocapSettings { dead_zone: 0.02 };
            let z = from_plates(&base, &tip, &zone).unwrap();
            if want.bend_angle() < 0.02 {
                prop_assert_eq!(z.arc.bend_direction, 0.0);
                let offset = want.length * want.bend_angle() / 2.0;
                prop_assert!(z.position_residual <= 2.0 * offset + 1e-12);
                prop_assert!(z.torsion.abs() <= 2.0 * want.bend_angle() + 1e-12);
            } else {
                prop_assert_eq!(z.arc, e.arc);
            }
        }
    }

    /// A twist of the tip plate about its own normal is reported as torsion and does not
    /// change the arc (the normal and the chord are unchanged).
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

    /// The dead zone acts on the bend angle: a bend just under it reads φ = 0, one just over
    /// it reads its direction; θ and s do not depend on it.
    #[test]
    fn dead_zone_is_on_the_bend_angle() {
        let settings = MocapSettings { dead_zone: 0.04 };
        for (theta, inside) in [(0.0399, true), (0.0401, false)] {
            let tip = ArcParams::from_bend_angle(0.05, theta, 2.0)
                .to_exp()
                .transform();
            let e = from_plates(&Pose::identity(), &tip, &settings).unwrap();
            let want = if inside { 0.0 } else { 2.0 };
            assert!((e.arc.bend_direction - want).abs() < 1e-12, "{theta}");
            assert!((e.arc.bend_angle() - theta).abs() < 1e-12);
            assert!((e.arc.length - 0.05).abs() < 1e-15);
        }
    }

    /// A straight section: θ = 0, κ = 0, s the chord, from any base.
    #[test]
    fn straight_is_exact() {
        let base = pose(
            Vec3::new(0.3, -0.1, 0.2),
            Rotation3::new(Vec3::new(0.3, 1.0, -2.0)),
        );
        let tip = base * ArcParams::straight(0.13).to_exp().transform();
        let e = from_plates(&base, &tip, &MocapSettings { dead_zone: 0.0 }).unwrap();
        assert!(e.arc.bend_angle().abs() < 1e-15 && (e.arc.length - 0.13).abs() < 1e-15);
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
        let nan = MocapSettings {
            dead_zone: Real::NAN,
        };
        assert!(nan.validate().is_err());
    }
}
