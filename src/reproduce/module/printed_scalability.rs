//! Section 2.4.3's Table 2.3 as printed, and the printed equations that reproduce it,
//! beside cc-hw's first-principles limits.

use cc_hw::hardware::GRAVITY;
use cc_hw::protocol::ADDRESS_CODES;
use cc_hw::scalability::{
    AxialLimit, BusLimit, CurrentLimit, MotorTorqueLimit, ScalabilityTable, TorsionLimit,
    TransverseActuated, TransversePassive, bend_arm, scalability as first_principles,
};
use cc_hw::{HwError, ModuleHardware};
use cc_kinematics::Real;
use serde::Serialize;

/// Our figures, the printed ones, and the printed equations at the printed counts
/// (the JSON of `cctk scalability`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ScalabilityReport {
    /// First principles (the headline figures, [`cc_hw::scalability::scalability`]).
    #[serde(flatten)]
    pub ours: ScalabilityTable,
    /// Table 2.3 and the battery example as printed (first-generation module).
    pub dissertation: ScalabilityTable,
    /// The printed equations 2.5/2.6 (factorials) at the dissertation's module counts.
    pub printed_equations: ScalabilityTable,
}

/// Table 2.3 and the battery example as printed in the dissertation (section 2.4.3).
pub fn dissertation_table_2_3() -> ScalabilityTable {
    ScalabilityTable {
        axial: AxialLimit {
            modules: 7,
            displacement_m: 0.01,
        },
        transverse_passive: TransversePassive {
            modules: 3,
            base_torque_nm: 0.5261,
            capacity_nm: 9.81 * 0.065,
        },
        transverse_actuated: TransverseActuated {
            modules: 3,
            extra_payload_kg: 0.252,
            base_torque_nm: 0.5261,
            capacity_nm: 1.1266,
        },
        torsion: TorsionLimit {
            modules: 5,
            twist_rad: 16.3_f64.to_radians(),
            twist_deg: 16.3,
            bend_arm_m: 0.0413,
        },
        motor_torque: MotorTorqueLimit {
            modules: 70,
            payload_kg: 7.71,
        },
        bus_addresses: BusLimit {
            modules: 128,
            address_codes: 128,
        },
        interconnect_current: CurrentLimit {
            modules: 9,
            module_stall_current_a: 3.0 * 0.72,
        },
        battery_minutes: 42.5,
        motor_mean_current_a: 0.345,
    }
}

/// The printed equations evaluated at the dissertation's module counts (7 axial, 3
/// transverse, 5 torsion): eq. 2.5, `τ(n) = m g (n L/2 + n! L)`, for both transverse rows
/// (payload arm `L_b + n L`), eq. 2.6, `τ(n) = m g (n L_bend + n L/2 + (n−1)! L)`, and 128 bus
/// addresses. The motor-torque, interconnect and battery rows have no printed equation that
/// differs from first principles and are those of [`cc_hw::scalability::scalability`].
///
/// # Errors
/// [`HwError::InvalidParameter`] when `hw` fails [`ModuleHardware::validate`].
pub fn printed_equations(
    sec: &cc_kinematics::Section,
    hw: &ModuleHardware,
) -> Result<ScalabilityTable, HwError> {
    let counts = dissertation_table_2_3();
    let mut t = first_principles(sec, hw)?;
    let (w, l) = (hw.mass * GRAVITY, sec.length_max);
    let factorial = |n: usize| (1..=n).map(|k| k as Real).product::<Real>();
    let eq_2_5 = |n: usize| w * (n as Real * l / 2.0 + factorial(n) * l);
    let l_bend = bend_arm(l, hw.torsion_base_bend);
    let eq_2_6 = |n: usize| {
        w * (n as Real * l_bend + n as Real * l / 2.0 + factorial(n.saturating_sub(1)) * l)
    };
    let n = counts.axial.modules;
    t.axial = AxialLimit {
        modules: n,
        displacement_m: n as Real * w / hw.axial_stiffness,
    };
    let n = counts.transverse_passive.modules;
    t.transverse_passive = TransversePassive {
        modules: n,
        base_torque_nm: eq_2_5(n),
        capacity_nm: hw.bend_stiffness * hw.max_bend_deflection,
    };
    let n = counts.transverse_actuated.modules;
    let cap = hw.actuated_bend_capacity;
    t.transverse_actuated = TransverseActuated {
        modules: n,
        extra_payload_kg: (cap - eq_2_5(n)) / (GRAVITY * (hw.actuated_base_arm + n as Real * l)),
        base_torque_nm: eq_2_5(n),
        capacity_nm: cap,
    };
    let n = counts.torsion.modules;
    let twist = eq_2_6(n) / hw.torsional_stiffness;
    t.torsion = TorsionLimit {
        modules: n,
        twist_rad: twist,
        twist_deg: twist.to_degrees(),
        bend_arm_m: l_bend,
    };
    t.bus_addresses.modules = ADDRESS_CODES;
    Ok(t)
}

/// First principles, the printed table and the printed equations for one module design.
///
/// # Errors
/// [`HwError::InvalidParameter`] when `hw` fails [`ModuleHardware::validate`].
pub fn scalability_report(
    sec: &cc_kinematics::Section,
    hw: &ModuleHardware,
) -> Result<ScalabilityReport, HwError> {
    Ok(ScalabilityReport {
        ours: first_principles(sec, hw)?,
        dissertation: dissertation_table_2_3(),
        printed_equations: printed_equations(sec, hw)?,
    })
}
