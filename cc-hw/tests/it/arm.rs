//! The supervisor: limits before the bus, every command accounted for, safe end state.

use cc_hw::arm::soak_configuration;
use cc_hw::sim_drivers;
use cc_hw::{
    Arm, ArmError, ArmSettings, FaultSettings, ModuleHardware, SimBus, SimSettings, SoakSettings,
    soak,
};
use cc_kinematics::Robot;
use std::cell::RefCell;

/// A soak of gen-2 modules with the default simulation.
fn soak_gen2(robot: &Robot, s: &SoakSettings) -> cc_hw::SoakReport {
    soak(
        robot,
        &ModuleHardware::origami_gen2(),
        &SimSettings::default(),
        s,
    )
    .unwrap()
}

#[test]
fn commands_outside_the_tendon_limits_never_reach_the_bus() {
    let robot = Robot::origami_arm();
    let bus = RefCell::new(
        SimBus::chain(
            robot.sections(),
            &ModuleHardware::origami_gen2(),
            &SimSettings::default(),
        )
        .unwrap(),
    );
    let drivers = sim_drivers(&bus);
    let mut arm = Arm::new(robot.clone(), drivers, ArmSettings::default()).unwrap();
    let before = bus.borrow().transfers();
    let good = robot
        .tendon_lengths(&soak_configuration(&robot, 0.0))
        .unwrap();
    for bad in [
        vec![[0.3, 0.3, 0.3], good[1], good[2]],
        vec![good[0], [f64::NAN, 0.1, 0.1], good[2]],
        vec![good[0], good[1]],
        vec![good[0], good[1], [0.081, 0.179, 0.179]],
    ] {
        assert!(
            matches!(arm.command(&bad), Err(ArmError::Refused(_))),
            "{bad:?}"
        );
    }
    assert_eq!(bus.borrow().transfers(), before);
    arm.command(&good).unwrap();
    assert_eq!(bus.borrow().transfers(), before + 3);
    assert_eq!(arm.counts(), (5, 1, 0, 4));
}

#[test]
fn module_count_must_match_the_robot() {
    let robot = Robot::origami_arm();
    let bus = RefCell::new(
        SimBus::chain(
            &robot.sections()[..2],
            &ModuleHardware::origami_gen2(),
            &SimSettings::default(),
        )
        .unwrap(),
    );
    let drivers = sim_drivers(&bus);
    assert!(Arm::new(robot, drivers, ArmSettings::default()).is_err());
}

#[test]
fn soak_without_faults_acknowledges_everything_but_the_refusals() {
    let robot = Robot::origami_arm();
    let s = SoakSettings {
        commands: 300,
        ..SoakSettings::default()
    };
    let r = soak_gen2(&robot, &s);
    assert_eq!(r.refused_before_bus, 3); // commands 96, 193, 290
    assert_eq!(r.acknowledged, 297);
    assert_eq!((r.lost, r.duplicated, r.retries), (0, 0, 0));
    assert!(r.safe_state && r.safe_state_verified);
    // Without faults the trajectory stays inside the limits, and so does every body.
    assert_eq!(r.body_limit_steps, 0);
}

#[test]
fn soak_with_random_faults_accounts_for_every_command() {
    let robot = Robot::origami_arm();
    for seed in [1, 2, 3] {
        let s = SoakSettings {
            commands: 1500,
            faults: FaultSettings::at_rate(0.05, seed),
            ..SoakSettings::default()
        };
        let r = soak_gen2(&robot, &s);
        assert_eq!(
            r.acknowledged + r.failed_reported,
            r.commands,
            "seed {seed}"
        );
        assert_eq!((r.lost, r.duplicated), (0, 0), "seed {seed}: {r:?}");
        assert!(r.safe_state && r.safe_state_verified, "seed {seed}: {r:?}");
        // Faults did happen and were handled by retries and duplicate acknowledgements.
        let t = r.injected;
        assert!(
            t.nack + t.timeout + t.corrupted_request + t.corrupted_response > 50,
            "{t:?}"
        );
        assert!(r.retries > 50 && r.duplicate_acks > 5, "{r:?}");
    }
}

#[test]
fn soak_with_a_hostile_bus_still_ends_safe() {
    // 30 % of transfers faulty, frequent drop-offs and motor faults: many commands fail,
    // all are reported, none is lost or executed twice, and the arm ends holding.
    let robot = Robot::origami_arm();
    let s = SoakSettings {
        commands: 800,
        faults: FaultSettings {
            drop_rate: 0.5,
            motor_fault_rate: 0.5,
            ..FaultSettings::at_rate(0.3, 9)
        },
        ..SoakSettings::default()
    };
    let r = soak_gen2(&robot, &s);
    assert!(r.failed_reported > 10);
    assert_eq!(r.acknowledged + r.failed_reported, r.commands);
    assert_eq!((r.lost, r.duplicated), (0, 0), "{r:?}");
    assert!(r.safe_state_verified, "{r:?}");
}
