//! The Fig. 2.9 cable controller: limits before the module, no correction without an error.

use cc_hw::control::*;
use cc_hw::{ModuleHardware, SimSettings};
use cc_kinematics::{ArcParams, Section};

#[test]
fn the_controller_refuses_out_of_limit_arcs_before_the_module() {
    use cc_hw::{Error, ErrorKind, SimModule};
    let sec = Section::origami_gen1();
    let mut module = SimModule::new(
        0x10,
        &sec,
        &ModuleHardware::origami_gen1(),
        &SimSettings::default(),
    )
    .unwrap();
    let mut ctl =
        CableController::new(&sec, LoopKind::Closed, &ControlSettings::default()).unwrap();
    for bad in [
        ArcParams::new(0.07, 0.0, 0.0),             // longer than 6.5 cm
        ArcParams::from_bend_angle(0.05, 1.0, 0.0), // beyond 38.2°
        ArcParams::new(f64::NAN, 0.0, 0.0),
    ] {
        let e = ctl.tick(&mut module, &bad, None).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::OutOfRange);
    }
    assert!(module.executed().is_empty());
    // Closed loop with a measurement equal to the desired arc adds no correction.
    let d = ArcParams::from_bend_angle(0.05, 0.3, 0.5);
    let m = ArcParams::from_bend_angle(0.05, 0.3, 0.5);
    let l = ctl.command(&d, Some(&m)).unwrap();
    let ff = cc_kinematics::TendonMap::new(&sec).lengths(&d);
    for i in 0..3 {
        assert!((l[i] - ff[i]).abs() < 1e-12);
    }
}
