//! Where the magnet and the magnetometer sit in a module, and the field the sensor sees.
//!
//! # Geometry (section 4.2.1, Fig. 4.1)
//! The magnet and the sensor are "suspended inside the origami foldable body" on 3-D
//! printed centerpieces whose arms clip into the body's corners, "15 mm apart when the
//! module is at its straight configuration and maximum length". They are therefore carried
//! by the body, not by the end plates: with plates 0.18 m apart at full length and a 0.10 m
//! stroke, plate-mounted parts 15 mm apart would collide when the module shortens. (The
//! issue text says "on one plate and … on the other"; this crate follows the dissertation's
//! description.) The origami body compresses uniformly, so a point of the body keeps its
//! fraction of the arc length: the magnet rides on the backbone at arc length
//! `t_m = f_m s` and the sensor at `t_s = f_s s`, both centred on the backbone, their axes
//! along the local tangent, and the 15 mm gap shrinks with `s` (10 mm at `s = 0.12 m`).
//!
//! Default ([`SensorPlacement::origami_gen2`]): the pair is centred at mid-length; the gap of
//! 15 mm is the **air gap from the magnet's upper face to the sensing point** at
//! `s = 0.18 m`, so the magnet's centre is `15 mm + h/2` below the sensor. The magnet is
//! magnetized toward the tip (`+z` of its frame = backbone tangent); the sensor faces the
//! magnet: its frame is the backbone frame at `t_s` turned half a turn about its `x` axis
//! (`z_sensor = −tangent`), so the axial reading is negative and grows in magnitude as the
//! two approach, as section 4.3 reports ("B_z becomes … more negative … as the sensor and the
//! magnet pair become closer"). Mounting errors ([`SensorPlacement::magnet_offset`],
//! [`SensorPlacement::magnet_tilt`]) model fabrication variation.

use crate::error::SensingError;
use crate::magnet::CylinderMagnet;
use cc_kinematics::math::pose;
use cc_kinematics::param::{finite, positive};
use cc_kinematics::{ExpCoords, Pose, Real, SectionShape, Vec3};
use nalgebra::Rotation3;
use serde::{Deserialize, Serialize};

/// Magnet and sensor placement in one module (module docs). Lengths in m, angles in rad.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensorPlacement {
    /// The magnet.
    pub magnet: CylinderMagnet,
    /// Air gap between the magnet's face and the sensing point at `full_length`, m
    /// (default: 0.015).
    pub gap: Real,
    /// Module length at which `gap` holds (straight), m (default: 0.18, gen2's maximum).
    pub full_length: Real,
    /// Arc fraction of the midpoint between magnet centre and sensor (default: 0.5).
    pub centre_fraction: Real,
    /// Offset of the magnet centre from the backbone in its own frame, m (default: 0).
    pub magnet_offset: [Real; 3],
    /// Tilt of the magnet axis as an axis-angle vector in its frame, rad (default: 0).
    pub magnet_tilt: [Real; 3],
}

impl Default for SensorPlacement {
    fn default() -> Self {
        Self::origami_gen2()
    }
}

impl SensorPlacement {
    /// The second-generation module of chapter 4 (module docs).
    pub fn origami_gen2() -> Self {
        Self {
            magnet: CylinderMagnet::dissertation(),
            gap: 0.015,
            full_length: 0.18,
            centre_fraction: 0.5,
            magnet_offset: [0.0; 3],
            magnet_tilt: [0.0; 3],
        }
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<(), SensingError> {
        self.magnet.validate()?;
        positive("placement.gap [m]", self.gap)?;
        positive("placement.full_length [m]", self.full_length)?;
        let (fm, fs) = self.fractions();
        if !(0.0..=1.0).contains(&fm) || !(0.0..=1.0).contains(&fs) {
            return Err(SensingError::Invalid {
                field: "placement.centre_fraction",
                value: self.centre_fraction,
                reason: "magnet and sensor must both lie within the module",
            });
        }
        for v in self.magnet_offset.iter().chain(&self.magnet_tilt) {
            finite("placement offsets", *v)?;
        }
        Ok(())
    }

    /// Arc fractions `(f_m, f_s)` of the magnet centre and of the sensor.
    pub fn fractions(&self) -> (Real, Real) {
        let half = 0.5 * (self.gap + 0.5 * self.magnet.thickness) / self.full_length;
        (self.centre_fraction - half, self.centre_fraction + half)
    }

    /// Poses of the magnet and of the sensor in the section's base frame for the shape `q`.
    pub fn poses<S: SectionShape>(&self, q: &S) -> (Pose, Pose) {
        let e: ExpCoords = q.exp_coords();
        let (fm, fs) = self.fractions();
        let mount = pose(
            Vec3::from(self.magnet_offset),
            Rotation3::new(Vec3::from(self.magnet_tilt)),
        );
        let magnet = e.sub_arc(fm * e.length).transform() * mount;
        let flip = pose(
            Vec3::zeros(),
            Rotation3::from_axis_angle(&Vec3::x_axis(), std::f64::consts::PI),
        );
        let sensor = e.sub_arc(fs * e.length).transform() * flip;
        (magnet, sensor)
    }

    /// True field (T) at the sensor, in the sensor frame, for the shape `q` (exact model).
    pub fn field<S: SectionShape>(&self, q: &S) -> Result<Vec3, SensingError> {
        let (m, s) = self.poses(q);
        let rel = m.inverse() * s; // sensor in the magnet frame
        let b_m = self.magnet.field(&rel.translation.vector)?;
        Ok(rel.rotation.inverse() * b_m)
    }

    /// As [`field`](Self::field) with the dipole model.
    pub fn dipole_field<S: SectionShape>(&self, q: &S) -> Result<Vec3, SensingError> {
        let (m, s) = self.poses(q);
        let rel = m.inverse() * s;
        let b_m = self.magnet.dipole_field(&rel.translation.vector)?;
        Ok(rel.rotation.inverse() * b_m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use cc_kinematics::ArcParams;

    #[test]
    fn straight_full_length_has_the_stated_gap_and_sign() {
        let p = SensorPlacement::origami_gen2();
        let q = ArcParams::straight(0.18);
        let (m, s) = p.poses(&q);
        let d = (s.translation.vector - m.translation.vector).norm();
        assert!((d - (0.015 + p.magnet.thickness / 2.0)).abs() < 1e-15);
        let b = p.field(&q).unwrap();
        // On the axis: only B_z, negative in the flipped sensor frame.
        assert!(b.x.abs() < 1e-15 && b.y.abs() < 1e-15 && b.z < 0.0, "{b}");
        let closer = p.field(&ArcParams::straight(0.12)).unwrap();
        assert!(closer.z < b.z);
        // Bending toward +x moves the sensor off the magnet axis: a transverse field appears.
        let bent = p
            .field(&ArcParams::from_bend_angle(0.14, 0.6, 0.0))
            .unwrap();
        assert!(bent.x.abs() > 1e-5 && bent.y.abs() < 1e-12, "{bent}");
        assert!(
            SensorPlacement {
                centre_fraction: 0.99,
                ..p
            }
            .validate()
            .is_err()
        );
    }
}
