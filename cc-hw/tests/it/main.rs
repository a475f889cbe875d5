use cc_hw::control::*;
use cc_hw::*;
use cc_kinematics::{Robot, Section};

#[test]
fn explore() {
    let sec = Section::origami_gen1();
    let hw = ModuleHardware::origami_gen1();
    for lk in [LoopKind::Open, LoopKind::Closed] {
        let st = step_response(&sec, &hw, &SimSettings::default(), &ControlSettings::default(), lk, 3.0).unwrap();
        println!("{lk:?} s {:?}\n phi {:?}\n kappa {:?}\n theta {:?}", st.s, st.phi, st.kappa, st.theta);
        let c = circle_tracking(&sec, &hw, &SimSettings::default(), &ControlSettings::default(), lk, 10.0, 2.0).unwrap();
        println!("{lk:?} circle {} {} {} {}", c.max_horizontal_m*1e3, c.rms_horizontal_m*1e3, c.max_vertical_m*1e3, c.rms_vertical_m*1e3);
    }
    let robot = Robot::origami_arm();
    let rep = soak(&robot, &ModuleHardware::origami_gen2(), &SimSettings::default(), &SoakSettings { commands: 1000, faults: FaultSettings::at_rate(0.05, 3), ..Default::default() }).unwrap();
    println!("{}", serde_json::to_string(&rep).unwrap());
    // debug safe
    let bus = SimBus::chain(robot.sections(), &ModuleHardware::origami_gen2(), &SimSettings::default()).unwrap();
    let _ = bus;
}
