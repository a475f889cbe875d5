//! Material, cross-section and the six stiffnesses of a Cosserat rod.
//!
//! A rod's constitutive law is linear in its strains (Rucker & Webster 2011, eq. 7):
//!
//! ```text
//! body-frame internal force  n_b = K_se (v − v*),   K_se = diag(GA_x, GA_y, EA)
//! body-frame internal moment m_b = K_bt (u − u*),   K_bt = diag(EI_x, EI_y, GJ)
//! ```
//!
//! where `v` is the shear/extension strain (`(0, 0, 1)` unstrained) and `u` the curvature/twist
//! (1/m), both per unit *reference* arc length, and `z` is the backbone tangent of the body
//! frame. [`Stiffness`] holds the six diagonal entries. It can be written directly (the origami
//! modules, whose stiffnesses were measured, not derived from a material), or computed from a
//! [`Material`] and a [`CrossSection`] with [`Stiffness::from_material`].

use cc_kinematics::Real;
use cc_kinematics::param;
use serde::{Deserialize, Serialize};

use crate::error::MechanicsError;

/// How the shear modulus is given.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Shear {
    /// The shear modulus `G`, Pa.
    Modulus(Real),
    /// Poisson's ratio `ν`; `G = E / (2 (1 + ν))` (isotropic material). `−1 < ν < 0.5`.
    PoissonRatio(Real),
}

/// An isotropic, linear-elastic material.
///
/// | field | symbol | unit |
/// | --- | --- | --- |
/// | `youngs_modulus` | E | Pa |
/// | `shear` | G or ν | Pa or 1 |
/// | `density` | ρ | kg/m³ |
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// Young's modulus `E`, Pa (> 0).
    pub youngs_modulus: Real,
    /// Shear modulus or Poisson's ratio.
    pub shear: Shear,
    /// Density `ρ`, kg/m³ (≥ 0; 0 = massless).
    pub density: Real,
}

impl Material {
    /// Spring steel of the SoRoSim rod: E = 200 GPa, ν = 0.33, ρ = 7870 kg/m³.
    pub const fn spring_steel() -> Self {
        Self {
            youngs_modulus: 200e9,
            shear: Shear::PoissonRatio(0.33),
            density: 7870.0,
        }
    }

    /// The nitinol-like backbone of tdcr-modeling's benchmark robot: E = 54 GPa, ν = 0.3,
    /// ρ = 6450 kg/m³ (nitinol; the benchmark itself runs without gravity).
    pub const fn nitinol_like() -> Self {
        Self {
            youngs_modulus: 54e9,
            shear: Shear::PoissonRatio(0.3),
            density: 6450.0,
        }
    }

    /// The shear modulus `G`, Pa.
    pub fn shear_modulus(&self) -> Real {
        match self.shear {
            Shear::Modulus(g) => g,
            Shear::PoissonRatio(nu) => self.youngs_modulus / (2.0 * (1.0 + nu)),
        }
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`MechanicsError::Parameter`] naming the first field out of range.
    pub fn validate(&self) -> Result<(), MechanicsError> {
        param::positive("youngs_modulus [Pa]", self.youngs_modulus)?;
        match self.shear {
            Shear::Modulus(g) => {
                param::positive("shear.modulus [Pa]", g)?;
            }
            Shear::PoissonRatio(nu) => {
                if !(nu.is_finite() && nu > -1.0 && nu < 0.5) {
                    return Err(MechanicsError::parameter(
                        "shear.poisson_ratio",
                        nu,
                        "must lie in (-1, 0.5)",
                    ));
                }
            }
        }
        param::non_negative("density [kg/m^3]", self.density)?;
        Ok(())
    }
}

/// Geometry of a uniform cross-section (body frame: `x`, `y` in the section plane).
///
/// | field | symbol | unit |
/// | --- | --- | --- |
/// | `area` | A | m² |
/// | `second_moment_x`, `second_moment_y` | I_x, I_y | m⁴ |
/// | `torsion_constant` | J | m⁴ (the polar moment `I_x + I_y` for circles and tubes) |
/// | `shear_factor` | k | 1 (Timoshenko coefficient: shear area = k A) |
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CrossSection {
    /// Area `A`, m² (> 0).
    pub area: Real,
    /// Second moment about the body `x` axis (bending about `x`), m⁴ (> 0).
    pub second_moment_x: Real,
    /// Second moment about the body `y` axis, m⁴ (> 0).
    pub second_moment_y: Real,
    /// Torsion constant `J`, m⁴ (> 0); the polar moment for circular sections.
    pub torsion_constant: Real,
    /// Shear coefficient `k` (default: `1`, as Rucker & Webster, SoRoSim and tdcr-modeling use).
    pub shear_factor: Real,
}

impl CrossSection {
    /// A solid circle of radius `r` (m): `A = π r²`, `I = π r⁴ / 4`, `J = π r⁴ / 2`, `k = 1`.
    pub fn solid_circle(radius: Real) -> Self {
        Self::tube(radius, 0.0)
    }

    /// A circular tube (m): `A = π (r_o² − r_i²)`, `I = π (r_o⁴ − r_i⁴) / 4`, `J = 2 I`, `k = 1`.
    pub fn tube(outer_radius: Real, inner_radius: Real) -> Self {
        use std::f64::consts::PI;
        let (o2, i2) = (outer_radius * outer_radius, inner_radius * inner_radius);
        let i = PI * (o2 * o2 - i2 * i2) / 4.0;
        Self {
            area: PI * (o2 - i2),
            second_moment_x: i,
            second_moment_y: i,
            torsion_constant: 2.0 * i,
            shear_factor: 1.0,
        }
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`MechanicsError::Parameter`] naming the first field out of range.
    pub fn validate(&self) -> Result<(), MechanicsError> {
        param::positive("area [m^2]", self.area)?;
        param::positive("second_moment_x [m^4]", self.second_moment_x)?;
        param::positive("second_moment_y [m^4]", self.second_moment_y)?;
        param::positive("torsion_constant [m^4]", self.torsion_constant)?;
        param::positive("shear_factor", self.shear_factor)?;
        Ok(())
    }
}

/// The six diagonal stiffnesses of a rod, per unit reference length.
///
/// | field | symbol | unit | strain it resists |
/// | --- | --- | --- | --- |
/// | `shear_x`, `shear_y` | GA_x, GA_y | N | `v_x`, `v_y` (shear) |
/// | `axial` | EA | N | `v_z − 1` (extension) |
/// | `bending_x`, `bending_y` | EI_x, EI_y | N m² | `u_x`, `u_y` (curvature) |
/// | `torsion` | GJ | N m² | `u_z` (twist) |
///
/// For a module whose axial spring rate `k_a` (N/m) and torsional rate `k_t` (N m/rad) were
/// measured at reference length `L`, `EA = k_a L` and `GJ = k_t L` (a uniform rod of length `L`
/// has axial rate `EA / L` and torsional rate `GJ / L`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Stiffness {
    /// Shear stiffness along body `x`, N (> 0).
    pub shear_x: Real,
    /// Shear stiffness along body `y`, N (> 0).
    pub shear_y: Real,
    /// Axial stiffness `EA`, N (> 0).
    pub axial: Real,
    /// Bending stiffness about body `x`, N m² (> 0).
    pub bending_x: Real,
    /// Bending stiffness about body `y`, N m² (> 0).
    pub bending_y: Real,
    /// Torsional stiffness `GJ`, N m² (> 0).
    pub torsion: Real,
}

impl Stiffness {
    /// `GA = k G A`, `EA`, `EI_x`, `EI_y`, `GJ` of a material and cross-section.
    pub fn from_material(material: &Material, section: &CrossSection) -> Self {
        let e = material.youngs_modulus;
        let g = material.shear_modulus();
        let ga = section.shear_factor * g * section.area;
        Self {
            shear_x: ga,
            shear_y: ga,
            axial: e * section.area,
            bending_x: e * section.second_moment_x,
            bending_y: e * section.second_moment_y,
            torsion: g * section.torsion_constant,
        }
    }

    /// The diagonal of `diag(K_se, K_bt)` in the order `(v_x, v_y, v_z, u_x, u_y, u_z)`.
    pub fn diagonal(&self) -> [Real; 6] {
        [
            self.shear_x,
            self.shear_y,
            self.axial,
            self.bending_x,
            self.bending_y,
            self.torsion,
        ]
    }

    /// The smaller bending stiffness, N m².
    pub fn bending_min(&self) -> Real {
        self.bending_x.min(self.bending_y)
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`MechanicsError::Parameter`] naming the first field that is not positive and finite.
    pub fn validate(&self) -> Result<(), MechanicsError> {
        param::positive("shear_x [N]", self.shear_x)?;
        param::positive("shear_y [N]", self.shear_y)?;
        param::positive("axial [N]", self.axial)?;
        param::positive("bending_x [N m^2]", self.bending_x)?;
        param::positive("bending_y [N m^2]", self.bending_y)?;
        param::positive("torsion [N m^2]", self.torsion)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circle_stiffness_of_the_sorosim_rod() {
        let k = Stiffness::from_material(
            &Material::spring_steel(),
            &CrossSection::solid_circle(0.8e-3),
        );
        // E π r⁴ / 4 with r = 0.8 mm: 200e9 · π · 4.096e-13 / 4.
        let ei = 200e9 * std::f64::consts::PI * 4.096e-13 / 4.0;
        assert!((k.bending_x - ei).abs() < 1e-15 * ei);
        // G J = E / (2 (1 + ν)) · 2 I.
        assert!((k.torsion - ei / 1.33).abs() < 1e-14 * ei);
    }

    #[test]
    fn bad_materials_are_named() {
        let mut m = Material::spring_steel();
        m.shear = Shear::PoissonRatio(0.5);
        assert!(matches!(
            m.validate(),
            Err(MechanicsError::Parameter { .. })
        ));
        m.shear = Shear::Modulus(-1.0);
        assert!(m.validate().is_err());
        let mut c = CrossSection::solid_circle(1e-3);
        c.area = Real::NAN;
        assert!(c.validate().is_err());
    }
}
