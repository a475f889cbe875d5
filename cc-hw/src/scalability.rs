//! Scalability and deployability limits of a chain of modules (section 2.4.3, Table 2.3).
//!
//! Everything is computed from the module parameters ([`ModuleHardware`]) and geometry
//! ([`Section`]): `m` module mass, `g` gravity, `L` the fully extended length.
//!
//! | limit | first principles (this module) | dissertation |
//! | --- | --- | --- |
//! | axial | `n m g / k_a ≤ δ_a` | same |
//! | transverse | `τ(n) = m g Σ_{k=1..n} (L_b + (k − ½) L) = m g (n L_b + n² L / 2) ≤ k_b δ_b` | eq. 2.5, `m g (n L/2 + n! L)` |
//! | actuated base | same with `L_b` = the bent base's arm, capacity `τ_a`; payload `(τ_a − τ(n)) / (g (L_b + n L))` | eq. 2.5 with `L_b = L`, payload arm `L_b + n L` |
//! | torsion | base bent 90° sideways, offset `L_bend = (1 − cos θ) L / θ`; `m g (n L_bend + n² L / 2) / k_t ≤ δ_t` | eq. 2.6, `m g (n L_bend + n L/2 + (n−1)! L)` |
//! | motor torque | `motors · τ_P / r_spool / g`, then `/ m` | same |
//! | bus addresses | 112 usable 7-bit addresses ([`crate::protocol`]) | 128 |
//! | interconnect | `I_max / (motors · I_stall)` | same |
//! | battery | `C / (modules · motors · Σ duty_i I_i)` | same |
//!
//! # Where the figures differ, and why
//! Module `k` of the `n` carried by the base has its centre of mass (at half its length,
//! the dissertation's assumption) at `L_b + (k − ½) L` from the base's pivot, so the moment sum
//! has the triangular number `n(n+1)/2`, not the `n!` printed in eqs. 2.5 and 2.6 (`(n−1)!`
//! for `n(n−1)/2`). They agree for `n ≤ 3` (`3! = 6 = 1 + 2 + 3`), which is why the passive
//! transverse row (3 modules) is unchanged. They part from `n = 4` on:
//!
//! * **Actuated base.** With `n!` four modules need 1.82 N·m; with the moment sum they need
//!   0.98 N·m (base arm `L`) or 0.77 N·m (base arm 4.75 cm, used consistently here), below
//!   the 1.1266 N·m capacity: the base carries **4** modules plus a payload, not 3 + 252 g.
//! * **Torsion.** The dissertation's "5 modules at 16.3°" is eq. 2.6 with `(n−1)!`; the moment
//!   sum gives 8.6° for 5 modules, and the 16.3° allowance is reached only after **7**.
//! * **Axial.** `7 × 0.11 kg × 9.81 / 748.2 N/m = 1.0096 cm`, just over a 1 cm allowance:
//!   strictly **6** modules fit (0.87 cm); the table rounds 1.0096 cm to "1 cm".
//! * **Bus.** 128 is the number of 7-bit codes; 16 are reserved, so a bus addresses **112**.
//!
//! The printed figures, and the printed (factorial) equations that reproduce every one of
//! them, are kept in the facade's reproduction (`cc_toolkit::reproduce::module`), which puts
//! them beside these in `RESULTS.md` at the repository root, section «Scalability
//! (Table 2.3)».

use crate::error::HwError;
use crate::hardware::{GRAVITY, ModuleHardware};
use crate::protocol::{ADDRESS_CODES, USABLE_ADDRESSES};
use cc_kinematics::{Real, Section};
use serde::Serialize;

/// Axial row.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AxialLimit {
    /// Modules the base carries.
    pub modules: usize,
    /// Axial displacement of the base module with that many, m.
    pub displacement_m: Real,
}

/// Transverse row with a passive (un-actuated) base.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TransversePassive {
    /// Modules the base carries.
    pub modules: usize,
    /// Base torque with that many, N·m.
    pub base_torque_nm: Real,
    /// Torque at the allowed bend, N·m.
    pub capacity_nm: Real,
}

/// Transverse row with an actuated (bent-up) base.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TransverseActuated {
    /// Modules the base carries.
    pub modules: usize,
    /// Extra payload at the tip of the last module, kg.
    pub extra_payload_kg: Real,
    /// Base torque of the modules alone, N·m.
    pub base_torque_nm: Real,
    /// Torque the actuated base sustains, N·m.
    pub capacity_nm: Real,
}

/// Torsion row.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TorsionLimit {
    /// Modules the base carries.
    pub modules: usize,
    /// Twist of the base with that many, rad.
    pub twist_rad: Real,
    /// The same in degrees.
    pub twist_deg: Real,
    /// Lateral offset of the bent base's tip, m.
    pub bend_arm_m: Real,
}

/// Motor-torque row.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MotorTorqueLimit {
    /// Passive modules one module can lift.
    pub modules: usize,
    /// Payload the module's motors lift at maximum power, kg.
    pub payload_kg: Real,
}

/// Bus-address row.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BusLimit {
    /// Modules one bus addresses.
    pub modules: usize,
    /// Codes of a 7-bit address.
    pub address_codes: usize,
}

/// Interconnect-current row.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CurrentLimit {
    /// Modules whose motors can all stall at once through the base interconnect.
    pub modules: usize,
    /// Stall current of one module, A.
    pub module_stall_current_a: Real,
}

/// Table 2.3 plus the battery figure.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ScalabilityTable {
    /// Axial loading.
    pub axial: AxialLimit,
    /// Transverse loading, passive base.
    pub transverse_passive: TransversePassive,
    /// Transverse loading, actuated base.
    pub transverse_actuated: TransverseActuated,
    /// Torsional loading.
    pub torsion: TorsionLimit,
    /// Maximum motor torque.
    pub motor_torque: MotorTorqueLimit,
    /// I2C addresses.
    pub bus_addresses: BusLimit,
    /// Interconnect current rating.
    pub interconnect_current: CurrentLimit,
    /// Battery life of the deployment, minutes.
    pub battery_minutes: Real,
    /// Mean current of one motor over the duty cycle, A.
    pub motor_mean_current_a: Real,
}

/// Upper bound of the module-count searches.
const MAX_MODULES: usize = 1_000_000;
/// Relative slack on `≤` comparisons, so a count that lands exactly on a bound is kept.
const SLACK: Real = 1e-12;

fn largest(mut fits: impl FnMut(usize) -> bool) -> usize {
    let mut n = 0;
    while n < MAX_MODULES && fits(n + 1) {
        n += 1;
    }
    n
}

/// Moment-sum torque of `n` modules on a base with arm `base_arm`, N·m.
pub fn moment_sum_torque(hw: &ModuleHardware, length: Real, base_arm: Real, n: usize) -> Real {
    let n = n as Real;
    hw.mass * GRAVITY * (n * base_arm + 0.5 * n * n * length)
}

/// Lateral offset of a base of length `l` bent by `theta`: `(1 − cos θ) l / θ`, m.
pub fn bend_arm(length: Real, theta: Real) -> Real {
    (1.0 - theta.cos()) * length / theta
}

fn table(sec: &Section, hw: &ModuleHardware) -> ScalabilityTable {
    let (m, g, l) = (hw.mass, GRAVITY, sec.length_max);
    let w = m * g;
    let axial_n =
        largest(|n| n as Real * w / hw.axial_stiffness <= hw.max_axial_deflection * (1.0 + SLACK));

    let passive_cap = hw.bend_stiffness * hw.max_bend_deflection;
    let l_bend = bend_arm(l, hw.torsion_base_bend);
    let tau_passive = |n| moment_sum_torque(hw, l, l, n);
    let tau_actuated = |n| moment_sum_torque(hw, l, hw.actuated_base_arm, n);
    let tau_torsion = |n| moment_sum_torque(hw, l, l_bend, n);
    let passive_n = largest(|n| tau_passive(n) <= passive_cap * (1.0 + SLACK));
    let act_cap = hw.actuated_bend_capacity;
    let act_n = largest(|n| tau_actuated(n) <= act_cap * (1.0 + SLACK));
    let act_tau = tau_actuated(act_n);
    let payload_arm = hw.actuated_base_arm + act_n as Real * l;
    let torsion_n =
        largest(|n| tau_torsion(n) / hw.torsional_stiffness <= hw.max_twist * (1.0 + SLACK));
    let twist = tau_torsion(torsion_n) / hw.torsional_stiffness;

    let lift = hw.motors as Real * hw.motor.torque_at_max_power / hw.spool_radius() / g;
    let module_stall = hw.motors as Real * hw.motor.stall_current;
    let d = &hw.deployment.duty;
    let motor_mean = d.max_power * hw.motor.current_at_max_power
        + d.idle * d.idle_current
        + d.stall * hw.motor.stall_current;
    let total = hw.deployment.modules as Real * hw.motors as Real * motor_mean;
    ScalabilityTable {
        axial: AxialLimit {
            modules: axial_n,
            displacement_m: axial_n as Real * w / hw.axial_stiffness,
        },
        transverse_passive: TransversePassive {
            modules: passive_n,
            base_torque_nm: tau_passive(passive_n),
            capacity_nm: passive_cap,
        },
        transverse_actuated: TransverseActuated {
            modules: act_n,
            extra_payload_kg: (act_cap - act_tau) / (g * payload_arm),
            base_torque_nm: act_tau,
            capacity_nm: act_cap,
        },
        torsion: TorsionLimit {
            modules: torsion_n,
            twist_rad: twist,
            twist_deg: twist.to_degrees(),
            bend_arm_m: l_bend,
        },
        motor_torque: MotorTorqueLimit {
            modules: largest(|n| n as Real * m <= lift * (1.0 + SLACK)),
            payload_kg: lift,
        },
        bus_addresses: BusLimit {
            modules: USABLE_ADDRESSES,
            address_codes: ADDRESS_CODES,
        },
        interconnect_current: CurrentLimit {
            modules: largest(|n| {
                n as Real * module_stall <= hw.interconnect_current * (1.0 + SLACK)
            }),
            module_stall_current_a: module_stall,
        },
        battery_minutes: 60.0 * hw.deployment.battery_capacity / total,
        motor_mean_current_a: motor_mean,
    }
}

/// The scalability limits of a chain of modules with geometry `sec` and hardware `hw`, from
/// first principles (module docs).
///
/// ```
/// use cc_hw::{ModuleHardware, scalability::scalability};
/// use cc_kinematics::Section;
/// let r = scalability(&Section::origami_gen1(), &ModuleHardware::origami_gen1())?;
/// assert_eq!(r.motor_torque.modules, 70);
/// assert!((r.battery_minutes - 42.5).abs() < 0.05);
/// # Ok::<(), cc_hw::HwError>(())
/// ```
///
/// # Errors
/// [`HwError::InvalidParameter`] when a parameter fails [`ModuleHardware::validate`].
pub fn scalability(sec: &Section, hw: &ModuleHardware) -> Result<ScalabilityTable, HwError> {
    hw.validate()?;
    Ok(table(sec, hw))
}
