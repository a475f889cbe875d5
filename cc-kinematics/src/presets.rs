//! The dissertation's robots as named constructors.
//!
//! | preset | constructor | source |
//! | --- | --- | --- |
//! | `origami-gen1` | [`Robot::origami_gen1`] | one first-generation module, Table 2.2 |
//! | `origami-gen2` | [`Robot::origami_gen2`] | one second-generation module, Table 3.1 |
//! | `origami-arm` | [`Robot::origami_arm`] | three gen-2 modules in series (the default robot) |
//! | `wrap-arm` | [`Robot::wrap_arm`] | the three-section planar-wrap arm of chapter 5.2 |
//!
//! # Numbers the dissertation does not give, and how they were chosen
//! * **Tendon radius.** Neither table lists it. Eq. 2.2 with the tendon set
//!   `(l_max, l_min, l_min)` gives the maximum bend `θ_max = 2 (L_max − L_min) / (3 r)`
//!   (continuous routing), so `r = 2 (L_max − L_min) / (3 θ_max)`: 0.0350 m for gen 1
//!   (3.5 cm stroke, 38.2°) and 0.0400 m for gen 2 (10 cm, 95.5°). Both equal the body
//!   radius (7 cm and 8 cm diameters), which is where the tendons run, so these are used.
//! * **Routing.** The modules have no spacer disks between base PCB and top plate: straight
//!   chords, `n = 1` (eq. 2.4, "n = 1 for our system").
//! * **Connector.** The rigid stack between one module's top plate and the next module's PCB
//!   (acrylic plate, standoffs, PCB) is not dimensioned; 10 mm along `z` is assumed. The last
//!   section's connector is the same plate stack, so the tool frame sits on top of it.
//! * **Wrap arm.** Chapter 5.2 gives only `s ∈ [0.085, 0.145] m` and `κ ∈ [−10.69, 10.69] 1/m`
//!   and a 7 cm diameter. The curvature bound is kept as `curvature_max`; `bend_max` is the
//!   bend it allows at full length, `10.69 × 0.145 = 1.550 rad`; tendon radius 0.035 m (the
//!   7 cm body); connector 10 mm as above.

use crate::description::RobotDescription;
use crate::error::DescriptionError;
use crate::math::{Pose, Real, z_offset};
use crate::robot::Robot;
use crate::section::{DEFAULT_TENDON_ANGLES, Routing, Section};

/// Names accepted by [`Robot::preset`] and by `cctk --robot`.
pub const PRESET_NAMES: [&str; 5] = [
    "origami-gen1",
    "origami-gen2",
    "origami-arm",
    "wrap-arm",
    "wrap-arm-4",
];

/// Assumed connector length between stacked modules, m (see the module docs).
pub const MODULE_CONNECTOR_LENGTH: Real = 0.010;

impl Section {
    /// First-generation origami module (Table 2.2): 3.0–6.5 cm, 38.2° maximum bend,
    /// tendon radius 3.5 cm (derived, see [`crate::presets`]).
    pub fn origami_gen1() -> Self {
        Self {
            tendon_radius: 0.035,
            tendon_angles: DEFAULT_TENDON_ANGLES,
            routing: Routing::Disks { count: 1 },
            length_min: 0.030,
            length_max: 0.065,
            bend_max: 38.2_f64.to_radians(),
            curvature_max: None,
            body_radius: Some(0.035),
            connector: z_offset(MODULE_CONNECTOR_LENGTH),
        }
    }

    /// Second-generation origami module (Table 3.1): 8–18 cm, 95.5° maximum bend,
    /// 8 cm diameter, tendon radius 4.0 cm (derived, see [`crate::presets`]).
    pub fn origami_gen2() -> Self {
        Self {
            tendon_radius: 0.040,
            tendon_angles: DEFAULT_TENDON_ANGLES,
            routing: Routing::Disks { count: 1 },
            length_min: 0.080,
            length_max: 0.180,
            bend_max: 95.5_f64.to_radians(),
            curvature_max: None,
            body_radius: Some(0.040),
            connector: z_offset(MODULE_CONNECTOR_LENGTH),
        }
    }

    /// A section of chapter 5.2's planar-wrap arm: `s ∈ [0.085, 0.145] m`,
    /// `|κ| ≤ 10.69 1/m`, 7 cm diameter.
    pub fn wrap_arm_section() -> Self {
        Self {
            tendon_radius: 0.035,
            tendon_angles: DEFAULT_TENDON_ANGLES,
            routing: Routing::Disks { count: 1 },
            length_min: 0.085,
            length_max: 0.145,
            bend_max: 10.69 * 0.145,
            curvature_max: Some(10.69),
            body_radius: Some(0.035),
            connector: z_offset(MODULE_CONNECTOR_LENGTH),
        }
    }
}

fn build(name: &str, sections: Vec<Section>) -> Robot {
    Robot::new(RobotDescription {
        name: Some(name.to_owned()),
        base: Pose::identity(),
        sections,
    })
    // Presets are fixed data, validated by the test suite; a failure here is a bug in this file.
    .unwrap_or_else(|e| unreachable!("preset {name} is invalid: {e}"))
}

impl Robot {
    /// One first-generation module (`origami-gen1`).
    pub fn origami_gen1() -> Self {
        build("origami-gen1", vec![Section::origami_gen1()])
    }

    /// One second-generation module (`origami-gen2`).
    pub fn origami_gen2() -> Self {
        build("origami-gen2", vec![Section::origami_gen2()])
    }

    /// Three second-generation modules in series (`origami-arm`, the default robot).
    pub fn origami_arm() -> Self {
        build("origami-arm", vec![Section::origami_gen2(); 3])
    }

    /// The three-section planar-wrap arm of chapter 5.2 (`wrap-arm`).
    pub fn wrap_arm() -> Self {
        build("wrap-arm", vec![Section::wrap_arm_section(); 3])
    }

    /// The four-section spatial-wrap arm of section 5.2.6 (`wrap-arm-4`): the dissertation
    /// gives no limits for its "more compact" modules, so this reuses the three-section
    /// arm's sections; the first one lifts the others for spatial wraps.
    pub fn wrap_arm_4() -> Self {
        build("wrap-arm-4", vec![Section::wrap_arm_section(); 4])
    }

    /// A preset by name (see [`PRESET_NAMES`]).
    pub fn preset(name: &str) -> Result<Self, DescriptionError> {
        match name {
            "origami-gen1" => Ok(Self::origami_gen1()),
            "origami-gen2" => Ok(Self::origami_gen2()),
            "origami-arm" => Ok(Self::origami_arm()),
            "wrap-arm" => Ok(Self::wrap_arm()),
            "wrap-arm-4" => Ok(Self::wrap_arm_4()),
            _ => Err(DescriptionError::UnknownPreset {
                name: name.to_owned(),
                known: PRESET_NAMES.join(", "),
            }),
        }
    }
}
