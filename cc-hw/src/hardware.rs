//! Physical parameters of a module that the kinematic description does not carry: masses,
//! stiffnesses, the motor (Table 2.1), spool, encoder, electrical limits.
//!
//! Plain serde structs with [`Default`] (the first-generation module) and named presets.
//! Geometry (lengths, bend limits, tendon radius) stays in [`cc_kinematics::Section`].
//!
//! # The Table 2.1 motor as a linear DC motor
//! Table 2.1 lists maximum power `P = 1.0 W`, torque at maximum power `τ_P = 88.26 N·mm`
//! (9 kg·mm, output shaft), current at maximum power 0.39 A, no-load current 0.06 A and stall
//! current 0.72 A at 12 V. A brushed DC motor has a linear torque–speed line, and its power
//! peaks at half the stall torque and half the no-load speed, so
//!
//! * stall torque `τ_s = 2 τ_P = 176.5 N·mm`,
//! * no-load speed `ω_0 = 2 P / τ_P = 22.66 rad/s` (216 rpm at the output),
//!
//! and the line is consistent with the table: the current at maximum power is
//! `(0.72 + 0.06) / 2 = 0.39 A` and the efficiency `1.0 W / (12 V × 0.39 A) = 21 %` (the
//! table's 22 %). [`MotorParams::stall_torque`] and [`MotorParams::no_load_speed`] compute
//! these; nothing else is assumed about the motor except the rotor inertia (not in the table;
//! `1.0e-8 kg·m²`, typical of a 10 mm micro motor, giving a 29 ms mechanical time constant
//! through the 150:1 gearbox).

use crate::error::HwError;
use cc_kinematics::Real;
use cc_kinematics::param::{at_most, fraction, non_negative, positive};
use cc_kinematics::presets::RobotPreset;
use serde::{Deserialize, Serialize};

/// Standard gravity, m/s².
pub const GRAVITY: Real = 9.81;

/// A geared brushed DC motor, output-shaft quantities (Table 2.1 plus gearbox and encoder).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MotorParams {
    /// Supply voltage, V (default: `12`).
    pub voltage: Real,
    /// Maximum mechanical power, W (default: `1.0`, Table 2.1).
    pub max_power: Real,
    /// Output torque at maximum power, N·m (default: `0.08826`, Table 2.1).
    pub torque_at_max_power: Real,
    /// Current at maximum power, A (default: `0.39`, Table 2.1).
    pub current_at_max_power: Real,
    /// No-load current, A (default: `0.06`, Table 2.1).
    pub no_load_current: Real,
    /// Stall current, A (default: `0.72`, Table 2.1).
    pub stall_current: Real,
    /// Gear ratio (default: `150`).
    pub gear_ratio: Real,
    /// Encoder counts per motor revolution (default: `12`, Pololu magnetic encoder).
    pub encoder_cpr: Real,
    /// Rotor inertia, kg·m², motor side (default: `1.0e-8`, assumed; not in Table 2.1).
    pub rotor_inertia: Real,
}

impl Default for MotorParams {
    fn default() -> Self {
        Self::pololu_150_1()
    }
}

impl MotorParams {
    /// The Pololu 12 V 150:1 micro metal gearmotor of Table 2.1.
    pub fn pololu_150_1() -> Self {
        Self {
            voltage: 12.0,
            max_power: 1.0,
            torque_at_max_power: 0.08826,
            current_at_max_power: 0.39,
            no_load_current: 0.06,
            stall_current: 0.72,
            gear_ratio: 150.0,
            encoder_cpr: 12.0,
            rotor_inertia: 1.0e-8,
        }
    }

    /// Stall torque at the output, N·m: `2 τ_P` (linear torque–speed line).
    pub fn stall_torque(&self) -> Real {
        2.0 * self.torque_at_max_power
    }

    /// No-load speed at the output, rad/s: `2 P / τ_P`.
    pub fn no_load_speed(&self) -> Real {
        2.0 * self.max_power / self.torque_at_max_power
    }

    /// Rotor inertia reflected to the output, kg·m²: `J N²`.
    pub fn output_inertia(&self) -> Real {
        self.rotor_inertia * self.gear_ratio * self.gear_ratio
    }

    /// Encoder counts per output revolution: `CPR · N`.
    pub fn counts_per_output_rev(&self) -> Real {
        self.encoder_cpr * self.gear_ratio
    }

    /// Output torque, N·m, at duty `u ∈ [−1, 1]` and output speed `ω` (rad/s):
    /// `τ_s (u − ω / ω_0)`.
    pub fn torque(&self, duty: Real, speed: Real) -> Real {
        self.stall_torque() * (duty - speed / self.no_load_speed())
    }

    /// Supply current, A, for an output torque `τ` (N·m): `I_0 + (I_s − I_0) |τ| / τ_s`.
    pub fn current(&self, torque: Real) -> Real {
        self.no_load_current
            + (self.stall_current - self.no_load_current) * (torque.abs() / self.stall_torque())
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`HwError::InvalidParameter`] naming the first bad field.
    pub fn validate(&self) -> Result<(), HwError> {
        positive("motor.voltage", self.voltage)?;
        positive("motor.max_power", self.max_power)?;
        positive("motor.torque_at_max_power", self.torque_at_max_power)?;
        positive("motor.current_at_max_power", self.current_at_max_power)?;
        non_negative("motor.no_load_current", self.no_load_current)?;
        positive("motor.stall_current", self.stall_current)?;
        positive("motor.gear_ratio", self.gear_ratio)?;
        positive("motor.encoder_cpr", self.encoder_cpr)?;
        positive("motor.rotor_inertia", self.rotor_inertia)?;
        if self.stall_current <= self.no_load_current {
            return Err(HwError::InvalidParameter {
                name: "motor.stall_current",
                value: self.stall_current,
                reason: "must exceed the no-load current",
            });
        }
        Ok(())
    }
}

/// Fractions of time a deployed robot spends in each mode (section 2.4.3's battery example).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DutyCycle {
    /// Fraction at maximum power (default: `0.7`).
    pub max_power: Real,
    /// Fraction idle, drawing `idle_current` (default: `0.2`).
    pub idle: Real,
    /// Fraction stalled (default: `0.1`).
    pub stall: Real,
    /// Current of an idle motor, A (default: `0.0`, as in the dissertation's example).
    pub idle_current: Real,
}

impl Default for DutyCycle {
    fn default() -> Self {
        Self {
            max_power: 0.7,
            idle: 0.2,
            stall: 0.1,
            idle_current: 0.0,
        }
    }
}

/// The battery and mission of section 2.4.3.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Deployment {
    /// Modules powered by the battery (default: `3`).
    pub modules: usize,
    /// Battery capacity, A·h (default: `2.2`, an 11.1 V 2200 mAh LiPo).
    pub battery_capacity: Real,
    /// Battery voltage, V (default: `11.1`; reported, not used in the current budget).
    pub battery_voltage: Real,
    /// Time fractions per mode.
    pub duty: DutyCycle,
}

impl Default for Deployment {
    fn default() -> Self {
        Self {
            modules: 3,
            battery_capacity: 2.2,
            battery_voltage: 11.1,
            duty: DutyCycle::default(),
        }
    }
}

/// The module-hardware presets by name (`cctk --hardware origami-gen1|origami-gen2`).
///
/// ```
/// use cc_hw::hardware::HardwarePreset;
/// use cc_kinematics::presets::RobotPreset;
/// assert_eq!(HardwarePreset::from_name("origami-gen1"), Some(HardwarePreset::OrigamiGen1));
/// assert_eq!(HardwarePreset::for_robot(RobotPreset::OrigamiArm), HardwarePreset::OrigamiGen2);
/// assert_eq!(HardwarePreset::OrigamiGen1.hardware().generation, 1);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum HardwarePreset {
    /// `origami-gen1`: [`ModuleHardware::origami_gen1`].
    OrigamiGen1,
    /// `origami-gen2`: [`ModuleHardware::origami_gen2`].
    OrigamiGen2,
}

impl HardwarePreset {
    /// Every preset.
    pub const ALL: [Self; 2] = [Self::OrigamiGen1, Self::OrigamiGen2];

    /// The hardware of robots read from description files, which name no hardware:
    /// the second generation, the modules of every multi-module preset. Choose another
    /// explicitly (`cctk --hardware`).
    pub const FOR_ROBOT_FILES: Self = Self::OrigamiGen2;

    /// The preset's name.
    pub const fn name(self) -> &'static str {
        match self {
            Self::OrigamiGen1 => "origami-gen1",
            Self::OrigamiGen2 => "origami-gen2",
        }
    }

    /// The preset called `name`, or `None`.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.name() == name)
    }

    /// The parameters.
    pub fn hardware(self) -> ModuleHardware {
        match self {
            Self::OrigamiGen1 => ModuleHardware::origami_gen1(),
            Self::OrigamiGen2 => ModuleHardware::origami_gen2(),
        }
    }

    /// The hardware of a robot preset's modules: the first generation for `origami-gen1`, the
    /// second for `origami-gen2` and `origami-arm`. The wrap arms' modules (chapter 5) are
    /// described only by their geometry; they get the second generation, the latest module
    /// design of the dissertation (chapter 3). `tdcr-benchmark` drives its tendons from the base
    /// and has no modules; it gets the second generation too, so that the `hw` commands have
    /// parameters to run with.
    pub fn for_robot(robot: RobotPreset) -> Self {
        match robot {
            RobotPreset::OrigamiGen1 => Self::OrigamiGen1,
            RobotPreset::OrigamiGen2
            | RobotPreset::OrigamiArm
            | RobotPreset::WrapArm
            | RobotPreset::WrapArm4
            | RobotPreset::TdcrBenchmark => Self::OrigamiGen2,
        }
    }
}

/// Heaviest module [`ModuleHardware::validate`] accepts, kg: 100, a thousand times the
/// origami modules (a module no person could lift is not a continuum-robot module).
pub const MAX_MODULE_MASS: Real = 100.0;

/// Mass, stiffness, actuation and electrical parameters of one module.
///
/// Allowed displacements are the criteria of Table 2.3 ("expected displacement").
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ModuleHardware {
    /// Hardware generation reported by the module (1 or 2).
    pub generation: u8,
    /// Module mass, kg, at most [`MAX_MODULE_MASS`] (gen 1: `0.110`, Table 2.2).
    pub mass: Real,
    /// Axial stiffness, N/m (gen 1: `748.2`, Table 2.2's 7.482 N/cm).
    pub axial_stiffness: Real,
    /// Torsional stiffness, N·m/rad (gen 1: `7.311`, Table 2.2).
    pub torsional_stiffness: Real,
    /// Passive bending stiffness against a tip load, N·m/rad (gen 1: 1 kg at the tip of the
    /// fully extended module bends it 6.38°, section 2.4.2: `9.81 · 0.065 / 0.11135 = 5.727`).
    pub bend_stiffness: Real,
    /// Base torque an actuated (bent-up) base module sustains at the allowed bend, N·m
    /// (gen 1: `1.1266`, the 2.4178 kg extrapolated from Fig. 2.7(b) on a 4.75 cm arm).
    pub actuated_bend_capacity: Real,
    /// Moment arm of the actuated base module, m (gen 1: `0.0475`, halfway between 3 and 6.5 cm).
    pub actuated_base_arm: Real,
    /// Allowed axial displacement of the base module, m (default: `0.01`, Table 2.3).
    pub max_axial_deflection: Real,
    /// Allowed bend of the base module under transverse load, rad (default: 6.38°).
    pub max_bend_deflection: Real,
    /// Allowed twist of the base module, rad (default: 16.3°, the displacement Table 2.3
    /// reports for its torsion row; the dissertation states no criterion).
    pub max_twist: Real,
    /// Bend of the base module in the torsion load case, rad (default: 90°, section 2.4.3).
    pub torsion_base_bend: Real,
    /// The motor (Table 2.1).
    pub motor: MotorParams,
    /// Motors per module (default: `3`).
    pub motors: usize,
    /// Spool diameter, m (default: `0.007`).
    pub spool_diameter: Real,
    /// Current rating of the module interconnect, A (default: `20`).
    pub interconnect_current: Real,
    /// Battery and mission for the battery-life figure.
    pub deployment: Deployment,
}

impl Default for ModuleHardware {
    fn default() -> Self {
        Self::origami_gen1()
    }
}

impl ModuleHardware {
    /// The first-generation module (chapter 2: Tables 2.1–2.3, section 2.4).
    pub fn origami_gen1() -> Self {
        Self {
            generation: 1,
            mass: 0.110,
            axial_stiffness: 748.2,
            torsional_stiffness: 7.311,
            bend_stiffness: GRAVITY * 0.065 / 6.38_f64.to_radians(),
            actuated_bend_capacity: 1.1266,
            actuated_base_arm: 0.0475,
            max_axial_deflection: 0.01,
            max_bend_deflection: 6.38_f64.to_radians(),
            max_twist: 16.3_f64.to_radians(),
            torsion_base_bend: std::f64::consts::FRAC_PI_2,
            motor: MotorParams::pololu_150_1(),
            motors: 3,
            spool_diameter: 0.007,
            interconnect_current: 20.0,
            deployment: Deployment::default(),
        }
    }

    /// The second-generation module (Table 3.1): 135 g, axial 261.25 N/m (the table's unit;
    /// the text's "N/mm", 261 250 N/m, would make the PET body 349 times stiffer than the
    /// first generation's 748.2 N/m, where the table's unit makes it 2.9 times softer),
    /// torsion 0.448 N·m/deg. Chapter 3 measures no bending; the gen-1 bending figures are
    /// kept (same radial size and film), scaled for the actuated arm to halfway between 8
    /// and 18 cm.
    pub fn origami_gen2() -> Self {
        Self {
            generation: 2,
            mass: 0.135,
            axial_stiffness: 261.25,
            torsional_stiffness: 0.448_f64.to_degrees(),
            actuated_base_arm: 0.13,
            ..Self::origami_gen1()
        }
    }

    /// Spool radius, m.
    pub fn spool_radius(&self) -> Real {
        0.5 * self.spool_diameter
    }

    /// Cable travel per encoder count, m: `π d / (CPR · N)` (12.2 µm for gen 1).
    pub fn metres_per_count(&self) -> Real {
        std::f64::consts::PI * self.spool_diameter / self.motor.counts_per_output_rev()
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`HwError::InvalidParameter`] naming the first bad field.
    pub fn validate(&self) -> Result<(), HwError> {
        positive("mass", self.mass)?;
        at_most(
            "mass",
            self.mass,
            MAX_MODULE_MASS,
            "must be at most 100 kg (the scalability figures multiply it by module counts)",
        )?;
        positive("axial_stiffness", self.axial_stiffness)?;
        positive("torsional_stiffness", self.torsional_stiffness)?;
        positive("bend_stiffness", self.bend_stiffness)?;
        positive("actuated_bend_capacity", self.actuated_bend_capacity)?;
        positive("actuated_base_arm", self.actuated_base_arm)?;
        positive("max_axial_deflection", self.max_axial_deflection)?;
        positive("max_bend_deflection", self.max_bend_deflection)?;
        positive("max_twist", self.max_twist)?;
        positive("torsion_base_bend", self.torsion_base_bend)?;
        positive("spool_diameter", self.spool_diameter)?;
        positive("interconnect_current", self.interconnect_current)?;
        if self.motors == 0 {
            return Err(HwError::InvalidParameter {
                name: "motors",
                value: 0.0,
                reason: "must be at least 1",
            });
        }
        self.motor.validate()?;
        positive(
            "deployment.battery_capacity",
            self.deployment.battery_capacity,
        )?;
        let d = &self.deployment.duty;
        fraction("deployment.duty.max_power", d.max_power)?;
        fraction("deployment.duty.idle", d.idle)?;
        fraction("deployment.duty.stall", d.stall)?;
        non_negative("deployment.duty.idle_current", d.idle_current)?;
        let total = d.max_power + d.idle + d.stall;
        if (total - 1.0).abs() > 1e-9 {
            return Err(HwError::InvalidParameter {
                name: "deployment.duty",
                value: total,
                reason: "fractions must add up to 1",
            });
        }
        Ok(())
    }
}
