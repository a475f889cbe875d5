//! The dissertation's robots as named constructors.
//!
//! | preset | constructor | source |
//! | --- | --- | --- |
//! | `origami-gen1` | [`Robot::origami_gen1`] | one first-generation module, Table 2.2 |
//! | `origami-gen2` | [`Robot::origami_gen2`] | one second-generation module, Table 3.1 |
//! | `origami-arm` | [`Robot::origami_arm`] | three gen-2 modules in series (the default robot) |
//! | `wrap-arm` | [`Robot::wrap_arm`] | the three-section planar-wrap arm of chapter 5.2 |
//! | `wrap-arm-4` | [`Robot::wrap_arm_4`] | the four-section spatial-wrap arm of section 5.2.6 |
//! | `tdcr-benchmark` | [`Robot::tdcr_benchmark`] | tdcr-modeling's two-segment benchmark robot, tendons from the base |
//!
//! [`RobotPreset`] is the same list as a value, for code that acts on the choice of preset.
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
//! * **tdcr benchmark** (Rao, Peyron, Lilge & Burgner-Kahrs 2021, the same geometry as
//!   `cc_mechanics::ElasticRobot::tdcr_benchmark`): two 0.2 m segments of a backbone that does
//!   not change length (`length_min == length_max`), tendons at 10 mm pitch radius at 90°,
//!   −30°, 210° in both segments, all driven from the base (the second segment's through the
//!   first), continuous routing as in cc-mechanics, base at the origin along `+z`, no connector.
//!   The benchmark states no bend limit; half a turn per segment (`bend_max = π`, 1.1 % strain
//!   of its 0.7 mm nitinol backbone) is assumed.

use crate::description::RobotDescription;
use crate::error::DescriptionError;
use crate::math::{Pose, Real, z_offset};
use crate::robot::Robot;
use crate::section::{DEFAULT_TENDON_ANGLES, Motors, Routing, Section};

/// Names accepted by [`Robot::preset`] and by `cctk --robot`, in the order of
/// [`RobotPreset::ALL`].
pub const PRESET_NAMES: [&str; 6] = [
    "origami-gen1",
    "origami-gen2",
    "origami-arm",
    "wrap-arm",
    "wrap-arm-4",
    "tdcr-benchmark",
];

/// A robot preset as a value: what `cctk --robot NAME` parses, so that code which must act on
/// the choice (say, the module hardware that goes with a robot) matches on the preset, never
/// on a robot's name string (a robot read from a file may carry any name).
///
/// ```
/// use cc_kinematics::presets::RobotPreset;
/// let p: RobotPreset = "origami-arm".parse()?;
/// assert_eq!(p, RobotPreset::OrigamiArm);
/// assert_eq!(p.robot().section_count(), 3);
/// assert_eq!(RobotPreset::from_name("my-robot.json"), None);
/// # Ok::<(), cc_kinematics::DescriptionError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum RobotPreset {
    /// `origami-gen1`: [`Robot::origami_gen1`].
    OrigamiGen1,
    /// `origami-gen2`: [`Robot::origami_gen2`].
    OrigamiGen2,
    /// `origami-arm`: [`Robot::origami_arm`].
    OrigamiArm,
    /// `wrap-arm`: [`Robot::wrap_arm`].
    WrapArm,
    /// `wrap-arm-4`: [`Robot::wrap_arm_4`].
    WrapArm4,
    /// `tdcr-benchmark`: [`Robot::tdcr_benchmark`].
    TdcrBenchmark,
}

impl RobotPreset {
    /// Every preset, in the order of [`PRESET_NAMES`].
    pub const ALL: [Self; 6] = [
        Self::OrigamiGen1,
        Self::OrigamiGen2,
        Self::OrigamiArm,
        Self::WrapArm,
        Self::WrapArm4,
        Self::TdcrBenchmark,
    ];

    /// The preset's name (`cctk --robot NAME`).
    pub const fn name(self) -> &'static str {
        match self {
            Self::OrigamiGen1 => "origami-gen1",
            Self::OrigamiGen2 => "origami-gen2",
            Self::OrigamiArm => "origami-arm",
            Self::WrapArm => "wrap-arm",
            Self::WrapArm4 => "wrap-arm-4",
            Self::TdcrBenchmark => "tdcr-benchmark",
        }
    }

    /// The preset called `name`, or `None` (a file name, a typo).
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.name() == name)
    }

    /// The robot.
    pub fn robot(self) -> Robot {
        match self {
            Self::OrigamiGen1 => Robot::origami_gen1(),
            Self::OrigamiGen2 => Robot::origami_gen2(),
            Self::OrigamiArm => Robot::origami_arm(),
            Self::WrapArm => Robot::wrap_arm(),
            Self::WrapArm4 => Robot::wrap_arm_4(),
            Self::TdcrBenchmark => Robot::tdcr_benchmark(),
        }
    }
}

impl std::fmt::Display for RobotPreset {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for RobotPreset {
    type Err = DescriptionError;

    /// # Errors
    /// [`DescriptionError::UnknownPreset`] listing the known names.
    fn from_str(name: &str) -> Result<Self, Self::Err> {
        Self::from_name(name).ok_or_else(|| DescriptionError::UnknownPreset {
            name: name.to_owned(),
            known: PRESET_NAMES.join(", "),
        })
    }
}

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
            motors: Motors::Module,
            proximal_angles: None,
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
            motors: Motors::Module,
            proximal_angles: None,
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
            motors: Motors::Module,
            proximal_angles: None,
        }
    }
}

/// Tendon angles of the tdcr benchmark: 90°, −30°, 210°.
pub const TDCR_BENCHMARK_TENDON_ANGLES: [Real; 3] = [
    std::f64::consts::FRAC_PI_2,
    -std::f64::consts::FRAC_PI_6,
    7.0 * std::f64::consts::FRAC_PI_6,
];

impl Section {
    /// A segment of the tdcr benchmark robot: 0.2 m, fixed length, tendons at 10 mm at 90°,
    /// −30°, 210°, driven from the base (see [`crate::presets`]).
    pub fn tdcr_benchmark_segment() -> Self {
        Self {
            tendon_radius: 0.010,
            tendon_angles: TDCR_BENCHMARK_TENDON_ANGLES,
            routing: Routing::Continuous,
            length_min: 0.2,
            length_max: 0.2,
            bend_max: std::f64::consts::PI,
            curvature_max: None,
            body_radius: Some(0.010),
            connector: Pose::identity(),
            motors: Motors::Base,
            proximal_angles: None,
        }
    }
}

fn build(name: &str, sections: Vec<Section>) -> Robot {
    Robot::new(RobotDescription {
        name: Some(name.to_owned()),
        base: Pose::identity(),
        sections,
        actuation: None,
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

    /// tdcr-modeling's two-segment benchmark robot (`tdcr-benchmark`): six tendons from the
    /// base, the second segment's three through the first (see [`crate::presets`]).
    pub fn tdcr_benchmark() -> Self {
        build("tdcr-benchmark", vec![Section::tdcr_benchmark_segment(); 2])
    }

    /// A preset by name (see [`PRESET_NAMES`] and [`RobotPreset`]).
    ///
    /// # Errors
    /// [`DescriptionError::UnknownPreset`] listing the known names.
    pub fn preset(name: &str) -> Result<Self, DescriptionError> {
        name.parse::<RobotPreset>().map(RobotPreset::robot)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn preset_names_and_values_agree() {
        for (p, name) in RobotPreset::ALL.into_iter().zip(PRESET_NAMES) {
            assert_eq!(p.name(), name);
            assert_eq!(RobotPreset::from_name(name), Some(p));
            // Each preset's robot carries its own name.
            assert_eq!(p.robot().name(), Some(name));
        }
        assert!("origami-gen3".parse::<RobotPreset>().is_err());
        assert!(Robot::preset("origami-gen3").is_err());
    }
}
