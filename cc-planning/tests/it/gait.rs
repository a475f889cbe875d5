//! Snake gaits against eqs. 5.1 and 5.2.

use cc_kinematics::Robot;
use cc_planning::{GaitKind, GaitParams, gait_schedule};

#[test]
fn serpentine_follows_eq_5_1() {
    let robot = Robot::origami_arm();
    let p = GaitParams::serpentine();
    let sched = gait_schedule(&robot, &p, 4, 2.0, 10.0).unwrap();
    assert_eq!(sched.len(), 21);
    for smp in &sched {
        for (i, a) in smp.config.iter().enumerate() {
            let expect = p.bend / a.length * (p.rate * smp.t + i as f64 * p.offset).sin();
            assert!((a.curvature - expect).abs() < 1e-15);
            assert_eq!(a.bend_direction, 0.0);
        }
        assert_eq!(smp.tendon_lengths.len(), 4);
    }
}

#[test]
fn sidewinding_rotates_the_bending_plane() {
    let robot = Robot::origami_arm();
    let p = GaitParams::of(GaitKind::Sidewinding);
    assert_eq!(p.offset, std::f64::consts::FRAC_PI_2);
    let sched = gait_schedule(&robot, &p, 3, 1.0, 4.0).unwrap();
    for smp in &sched {
        for (i, a) in smp.config.iter().enumerate() {
            assert!((a.bend_angle() - p.bend).abs() < 1e-15);
            assert!((a.bend_direction - (p.rate * smp.t + i as f64 * p.offset)).abs() < 1e-15);
        }
    }
    // Bends beyond a module's limit are refused (gen 1 bends at most 38.2°).
    assert!(gait_schedule(&Robot::origami_gen1(), &p, 2, 1.0, 4.0).is_err());
    assert!(gait_schedule(&robot, &p, 0, 1.0, 4.0).is_err());
    let e = gait_schedule(&robot, &p, 2, f64::NAN, 4.0).unwrap_err();
    assert!(e.to_string().contains("duration"), "{e}");
    // More samples than memory holds are refused, not attempted (1e300 s at 4 Hz).
    let e = gait_schedule(&robot, &p, 2, 1e300, 4.0).unwrap_err();
    assert!(e.to_string().contains("samples"), "{e}");
}
