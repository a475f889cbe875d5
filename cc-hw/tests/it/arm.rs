//! The supervisor: limits before the bus, module count.

use cc_hw::sim_drivers;
use cc_hw::{Arm, ArmError, ArmSettings, ModuleHardware, SimBus, SimSettings};
use cc_kinematics::Robot;
use std::cell::RefCell;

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
    // An in-limit configuration: lengths at 75 % of their range, bends at 35 % of the limit.
    let q = robot
        .configuration_from_unit(&[[0.75, 0.35, 0.0]; 3])
        .unwrap();
    let good = robot.tendon_lengths(&q).unwrap();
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
