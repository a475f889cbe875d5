//! Section 2.4.3 from first principles.

use cc_hw::ModuleHardware;
use cc_hw::hardware::GRAVITY;
use cc_hw::scalability::{moment_sum_torque, scalability};
use cc_kinematics::Section;
use proptest::prelude::*;

fn gen1() -> (Section, ModuleHardware) {
    (Section::origami_gen1(), ModuleHardware::origami_gen1())
}

#[test]
fn first_principles_figures_of_the_first_generation_module() {
    let (sec, hw) = gen1();
    let r = scalability(&sec, &hw).unwrap();
    // 6 × 0.11 × 9.81 / 748.2 = 0.865 cm ≤ 1 cm < 7 modules' 1.0096 cm.
    assert_eq!(r.axial.modules, 6);
    assert_eq!(r.transverse_passive.modules, 3);
    // Base arm 4.75 cm: 4 modules 0.766 N·m ≤ 1.1266 < 5 modules 1.133 N·m.
    assert_eq!(r.transverse_actuated.modules, 4);
    let payload = (1.1266 - 0.11 * GRAVITY * (4.0 * 0.0475 + 8.0 * 0.065))
        / (GRAVITY * (0.0475 + 4.0 * 0.065));
    approx::assert_relative_eq!(
        r.transverse_actuated.extra_payload_kg,
        payload,
        max_relative = 1e-12
    );
    assert_eq!(r.torsion.modules, 7);
    assert!(r.torsion.twist_deg <= 16.3 && r.torsion.twist_deg > 15.0);
    assert_eq!(r.motor_torque.modules, 70);
    assert_eq!(r.bus_addresses.modules, 112);
    assert_eq!(r.interconnect_current.modules, 9);
    // 2.2 A·h / (3 · 3 · 0.345 A) = 0.70853 h = 42.512 min.
    approx::assert_relative_eq!(
        r.battery_minutes,
        60.0 * 2.2 / (9.0 * 0.345),
        max_relative = 1e-12
    );
}

#[test]
fn factorial_and_moment_sum_agree_only_for_one_and_three_modules() {
    let (sec, hw) = gen1();
    let l = sec.length_max;
    let w = hw.mass * GRAVITY;
    let fact = [1.0, 1.0, 2.0, 6.0, 24.0];
    for (n, f) in fact.iter().enumerate().skip(1) {
        let printed = w * (n as f64 * l / 2.0 + f * l);
        let ours = moment_sum_torque(&hw, l, l, n);
        // n! equals the triangular number n(n+1)/2 only for n = 1 and n = 3.
        if n == 1 || n == 3 {
            approx::assert_relative_eq!(printed, ours, max_relative = 1e-12);
        } else {
            assert!((printed - ours).abs() > 0.05 * ours, "n = {n}");
        }
    }
}

#[test]
fn invalid_parameters_are_refused() {
    let (sec, hw) = gen1();
    for bad in [
        ModuleHardware {
            mass: 0.0,
            ..hw.clone()
        },
        ModuleHardware {
            axial_stiffness: f64::NAN,
            ..hw.clone()
        },
        ModuleHardware {
            spool_diameter: -0.007,
            ..hw.clone()
        },
    ] {
        assert!(scalability(&sec, &bad).is_err());
    }
    let mut d = hw.clone();
    d.deployment.duty.stall = 0.5;
    assert!(
        scalability(&sec, &d).is_err(),
        "fractions that do not add to 1"
    );
}

#[test]
fn second_generation_preset_runs() {
    let r = scalability(&Section::origami_gen2(), &ModuleHardware::origami_gen2()).unwrap();
    // 261.25 N/m against 0.135 kg: 1 cm carries 1 module (1.32 N / 261.25 = 5.1 mm).
    assert_eq!(r.axial.modules, 1);
    assert_eq!(r.bus_addresses.modules, 112);
}

proptest! {
    /// The closed form `m g (n L_b + n² L / 2)` equals the sum over modules of weight times
    /// the distance of each centre of mass (at half its length) from the base pivot.
    #[test]
    fn moment_sum_matches_brute_force(n in 0usize..40, l in 0.02f64..0.3, lb in 0.0f64..0.3, m in 0.01f64..1.0) {
        let hw = ModuleHardware { mass: m, ..ModuleHardware::origami_gen1() };
        let brute: f64 = (1..=n).map(|k| m * GRAVITY * (lb + (k as f64 - 1.0) * l + 0.5 * l)).sum();
        let closed = moment_sum_torque(&hw, l, lb, n);
        prop_assert!((brute - closed).abs() <= 1e-12 * brute.abs().max(1.0));
    }
}
