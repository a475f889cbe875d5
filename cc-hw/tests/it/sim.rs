//! The same driver against the simulated bus: physics, watchdog, broadcast stop, faults.

use crate::one_module_bus;
use cc_hw::protocol::{FaultCode, flags};
use cc_hw::sim_drivers;
use cc_hw::{
    BusMaster, Error, ErrorKind, Module, ModuleBus, ModuleDriver, ModuleFault, ModuleHardware,
    MotorParams, SimBus, SimModule, SimSettings, TransferFault,
};
use cc_kinematics::{ArcParams, Section, TendonMap};
use cc_sensing::{Magnetometer, SensorPlacement};
use embedded_hal_bus::i2c::RefCellDevice;
use std::cell::RefCell;

fn driver(bus: &RefCell<SimBus>) -> ModuleDriver<RefCellDevice<'_, SimBus>> {
    let (a, c) = {
        let b = bus.borrow();
        (b.modules()[0].address(), b.modules()[0].calibration())
    };
    ModuleDriver::new(RefCellDevice::new(bus), a, c)
}

#[test]
fn gen1_motor_is_a_consistent_linear_motor() {
    let m = MotorParams::pololu_150_1();
    // Power peaks at half stall torque and half no-load speed.
    approx::assert_relative_eq!(
        m.stall_torque() / 2.0 * m.no_load_speed() / 2.0,
        m.max_power,
        max_relative = 1e-12
    );
    // The line's current at maximum power is the table's 0.39 A (exactly, in this model).
    approx::assert_relative_eq!(m.current(m.torque_at_max_power), 0.39, epsilon = 1e-12);
    // Efficiency 1 W / (12 V · 0.39 A) = 21.4 %, the table's 22 % to its precision (±1 %).
    let eff = m.max_power / (m.voltage * m.current_at_max_power);
    assert!((eff - 0.22).abs() < 0.01, "{eff}");
}

#[test]
fn a_free_motor_reaches_the_no_load_speed() {
    // Ideal plant, cable slack: drive one motor hard with the body unloaded (straight, at
    // full length the body spring is relaxed, and paying out cable only slackens it).
    let sec = Section::origami_gen1();
    let hw = ModuleHardware::origami_gen1();
    let mut m = SimModule::new(
        0x10,
        &sec,
        &hw,
        &SimSettings {
            watchdog: 0.0,
            ..SimSettings::ideal()
        },
    )
    .unwrap();
    // Pay out 6 cm: far beyond the body, so the motor runs free at −ω₀.
    m.set_motor_targets([-5000, 0, 0]).unwrap();
    m.advance(0.3);
    let w = m.speeds()[0];
    // After 10 mechanical time constants the speed is within e^-10 of ω₀ (no load).
    approx::assert_relative_eq!(w, -hw.motor.no_load_speed(), max_relative = 1e-3);
}

#[test]
fn identify_command_and_converge_through_the_driver() {
    let bus = RefCell::new(one_module_bus(&SimSettings::ideal()));
    let mut master = BusMaster::new(RefCellDevice::new(&bus));
    let found = master.discover().unwrap();
    assert_eq!(found.len(), 1);
    assert_eq!((found[0].address, found[0].generation), (0x10, 1));
    let mut m = driver(&bus);
    let sec = Section::origami_gen1();
    let target = ArcParams::from_bend_angle(0.05, 0.3, 1.0);
    let l = TendonMap::new(&sec).lengths(&target);
    for _ in 0..150 {
        m.set_cable_lengths(l).unwrap();
        bus.borrow_mut().advance(0.01);
    }
    // Encoders within a count of the target: one count is 12.2 µm of cable; the rounding of
    // the command adds half a count.
    let got = m.cable_lengths().unwrap();
    let mpc = ModuleHardware::origami_gen1().metres_per_count();
    for i in 0..3 {
        assert!(
            (got[i] - l[i]).abs() <= 1.5 * mpc + 1e-12,
            "{i}: {} vs {}",
            got[i],
            l[i]
        );
    }
    // With an ideal plant the true tendons follow the encoders to the quantization.
    let truth = bus.borrow().modules()[0].true_tendons();
    for i in 0..3 {
        assert!((truth[i] - l[i]).abs() <= 2.5 * mpc, "{i}");
    }
}

#[test]
fn watchdog_holds_and_reports_and_a_new_command_releases() {
    let bus = RefCell::new(one_module_bus(&SimSettings::default()));
    let mut m = driver(&bus);
    m.set_watchdog(0.1).unwrap();
    let l = [0.060, 0.062, 0.062];
    m.set_cable_lengths(l).unwrap();
    bus.borrow_mut().advance(0.05);
    assert!(!m.status().unwrap().holding());
    bus.borrow_mut().advance(0.1);
    let s = m.status().unwrap();
    assert!(s.watchdog_expired() && s.holding(), "{s:?}");
    let held = m.encoders().unwrap();
    bus.borrow_mut().advance(0.3);
    let later = m.encoders().unwrap();
    for i in 0..3 {
        assert!(
            (later[i] - held[i]).abs() <= 20,
            "motor {i} moved while holding"
        );
    }
    m.set_cable_lengths(l).unwrap();
    assert!(!m.status().unwrap().holding());
}

#[test]
fn broadcast_stop_reaches_every_module() {
    let secs = vec![Section::origami_gen2(); 4];
    let bus = RefCell::new(
        SimBus::chain(
            &secs,
            &ModuleHardware::origami_gen2(),
            &SimSettings::default(),
        )
        .unwrap(),
    );
    let mut drivers = sim_drivers(&bus);
    for d in &mut drivers {
        d.set_cable_lengths([0.15, 0.16, 0.16]).unwrap();
    }
    bus.borrow_mut().advance(0.05);
    BusMaster::new(RefCellDevice::new(&bus))
        .broadcast_stop()
        .unwrap();
    for d in &mut drivers {
        let s = d.status().unwrap();
        assert!(s.stopped() && s.holding(), "{:#x}: {s:?}", d.address());
    }
}

#[test]
fn a_timeout_after_delivery_does_not_execute_twice() {
    let bus = RefCell::new(one_module_bus(&SimSettings::default()));
    let mut m = driver(&bus);
    bus.borrow_mut().inject_next(&[TransferFault::Timeout]);
    let ack = m.set_cable_lengths([0.06, 0.06, 0.06]).unwrap();
    assert!(ack.duplicate && ack.attempts == 2, "{ack:?}");
    bus.borrow_mut().inject_next(&[
        TransferFault::CorruptRequest,
        TransferFault::CorruptResponse,
    ]);
    let ack = m.set_cable_lengths([0.061, 0.06, 0.06]).unwrap();
    // Corrupted request: refused (BadChecksum), resent; corrupted response: resent, duplicate.
    assert!(ack.duplicate && ack.attempts == 3, "{ack:?}");
    let executed = bus.borrow().modules()[0].executed().to_vec();
    assert_eq!(executed, vec![1, 2]);
    let s = m.status().unwrap();
    assert_eq!(s.flags & flags::BAD_FRAME_SEEN, flags::BAD_FRAME_SEEN);
    assert_eq!(s.commands_executed, 2);
}

#[test]
fn a_dropped_module_nacks_then_returns() {
    let bus = RefCell::new(one_module_bus(&SimSettings::default()));
    let mut m = driver(&bus);
    bus.borrow_mut().modules_mut()[0].inject(ModuleFault::DroppedOffBus, 0, 0.2);
    let e = m.stop().unwrap_err();
    assert!(matches!(e.kind(), ErrorKind::Bus(_)));
    assert_eq!(e.attempts, 3);
    bus.borrow_mut().advance(0.25);
    m.stop().unwrap();
}

#[test]
fn a_stuck_encoder_and_a_stalled_motor_latch_distinct_faults() {
    for (fault, code) in [
        (ModuleFault::StuckEncoder, FaultCode::EncoderStuck),
        (ModuleFault::StalledMotor, FaultCode::Stall),
    ] {
        let bus = RefCell::new(one_module_bus(&SimSettings::default()));
        let mut m = driver(&bus);
        bus.borrow_mut().modules_mut()[0].inject(fault, 1, 10.0);
        m.set_cable_lengths([0.055, 0.055, 0.055]).unwrap();
        bus.borrow_mut().advance(0.2);
        let s = m.status().unwrap();
        assert!(s.faulted() && s.holding(), "{fault:?}: {s:?}");
        assert_eq!(s.fault, code);
        // Motion is refused until the fault is cleared; the refusal is not retried.
        let e = m.set_cable_lengths([0.056, 0.056, 0.056]).unwrap_err();
        assert_eq!((e.kind(), e.attempts), (ErrorKind::Fault, 1));
        m.clear_faults().unwrap();
        assert!(!m.status().unwrap().faulted());
    }
}

/// Home (straight at full length) on the ideal plant, noiseless sensor: the sensor sits on the
/// magnet's axis with the magnet's centre `gap + h/2` below it (section 4.2.1's 15 mm air gap),
/// so the reading is the textbook on-axis field of a cylinder,
/// `B_z = B_r/2 [(d+b)/√((d+b)² + a²) − (d−b)/√((d−b)² + a²)]`, negative in the sensor frame
/// (it faces the magnet), and nothing across. The sensor rounds to its LSB (2.42 µT on z) and
/// the register to 1 nT: the reading is within half of each.
#[test]
fn the_magnetometer_sees_the_body_magnet_on_its_axis() {
    let sec = Section::origami_gen1();
    let hw = ModuleHardware::origami_gen1();
    let mut m = SimModule::new(0x10, &sec, &hw, &SimSettings::ideal()).unwrap();
    assert_eq!(m.true_config().length, sec.length_max);
    let p = SensorPlacement::origami_gen2();
    let (a, b, br) = (
        p.magnet.diameter / 2.0,
        p.magnet.thickness / 2.0,
        p.magnet.remanence,
    );
    let d = p.gap + b;
    let bz = br / 2.0
        * ((d + b) / ((d + b).powi(2) + a * a).sqrt() - (d - b) / ((d - b).powi(2) + a * a).sqrt());
    let got = m.magnetometer().unwrap();
    let lsb = Magnetometer::mlx90393();
    assert!(
        (got[2] + bz).abs() <= 0.5 * lsb.resolution_z + 0.5e-9,
        "{got:?} vs {}",
        -bz
    );
    // About 6.9 mT: thousands of LSB and inside the ±50 mT range, so the check above is
    // neither of a vanishing nor of a saturated value.
    assert!(bz > 1000.0 * lsb.resolution_z && bz < lsb.range_z, "{bz}");
    assert!(got[0].abs() < 1e-9 && got[1].abs() < 1e-9, "{got:?}");
    m.set_touch(2, true);
    assert_eq!(m.touch().unwrap(), 0b100);
}

/// Bent, the module's register reports cc-sensing's field in the sensor frame for the true
/// arc, with the placement's default (section 4.2.1's pair, full length = the module's
/// longest): within half an LSB per axis (1.50 µT across, 2.42 µT along) and the register's
/// 1 nT rounding. The sensor, at 62 % of a 0.5 rad bend, is turned about 0.31 rad from the
/// base: a reading in the base frame would move millitesla of the 13.7 mT axial field into
/// the transverse axes, which here carry about 0.6 mT (400 LSB).
#[test]
fn the_magnetometer_reads_cc_sensing_fields_in_the_sensor_frame() {
    let sec = Section::origami_gen1();
    let hw = ModuleHardware::origami_gen1();
    let mut m = SimModule::new(0x10, &sec, &hw, &SimSettings::ideal()).unwrap();
    let l = TendonMap::new(&sec).lengths(&ArcParams::from_bend_angle(0.05, 0.5, 0.7));
    for _ in 0..200 {
        m.set_cable_lengths(l).unwrap();
        m.advance(0.01);
    }
    let placement = SensorPlacement {
        full_length: sec.length_max,
        ..SensorPlacement::origami_gen2()
    };
    let want = placement.field(&m.true_config()).unwrap();
    let got = m.magnetometer().unwrap();
    let s = Magnetometer::mlx90393();
    let tol = [s.resolution_xy, s.resolution_xy, s.resolution_z].map(|q| 0.5 * q + 0.5e-9);
    for k in 0..3 {
        assert!((got[k] - want[k]).abs() <= tol[k], "{k}: {got:?} vs {want}");
    }
    assert!(
        want.xy().norm() > 100.0 * s.resolution_xy,
        "the bend must put a transverse field on the sensor: {want}"
    );
}

/// The sensor model and the placement are validated with the module, and a placement that
/// does not fit the module (the pair would stick out of a 1 cm module) is refused too.
#[test]
fn magnet_and_sensor_settings_are_checked() {
    let sec = Section::origami_gen1();
    let hw = ModuleHardware::origami_gen1();
    let noisy = SimSettings {
        magnetometer: Magnetometer {
            noise_z: -1.0,
            ..Magnetometer::mlx90393()
        },
        ..SimSettings::default()
    };
    assert!(SimModule::new(0x10, &sec, &hw, &noisy).is_err());
    let tiny = Section {
        length_min: 0.005,
        length_max: 0.01,
        ..sec.clone()
    };
    let e = SimModule::new(0x10, &tiny, &hw, &SimSettings::default()).unwrap_err();
    assert!(e.to_string().contains("centre_fraction"), "{e}");
}

#[test]
fn bad_settings_are_typed_errors() {
    let sec = Section::origami_gen1();
    let hw = ModuleHardware::origami_gen1();
    assert!(SimModule::new(0x05, &sec, &hw, &SimSettings::default()).is_err());
    for dt in [f64::NAN, 0.1] {
        let settings = SimSettings {
            dt,
            ..SimSettings::default()
        };
        assert!(
            SimModule::new(0x10, &sec, &hw, &settings).is_err(),
            "dt = {dt}"
        );
    }
    let bad_hw = ModuleHardware {
        mass: -1.0,
        ..hw.clone()
    };
    assert!(SimModule::new(0x10, &sec, &bad_hw, &SimSettings::default()).is_err());
    let a = SimModule::new(0x10, &sec, &hw, &SimSettings::default()).unwrap();
    let b = SimModule::new(0x10, &sec, &hw, &SimSettings::default()).unwrap();
    assert!(SimBus::new(vec![a, b]).is_err());
    let e = cc_hw::HwError::ReservedAddress { address: 3 };
    assert_eq!(e.kind(), ErrorKind::Other);
}

#[test]
fn scan_reports_a_module_that_answers_garbage_instead_of_hiding_it() {
    let secs = vec![Section::origami_gen2(); 2];
    let mut bus = SimBus::chain(
        &secs,
        &ModuleHardware::origami_gen2(),
        &SimSettings::default(),
    )
    .unwrap();
    // The first present module's three identify attempts all come back corrupted.
    bus.inject_next(&[TransferFault::CorruptResponse; 3]);
    let mut master = BusMaster::new(bus);
    let r = master.scan();
    assert_eq!(
        r.modules.iter().map(|m| m.address).collect::<Vec<_>>(),
        vec![0x11]
    );
    assert_eq!(r.failed.len(), 1);
    assert_eq!(r.failed[0].0, 0x10);
    assert!(r.failed[0].1.contains("checksum"), "{}", r.failed[0].1);
    // Strict discovery stops with the error.
    let mut bus = master.release();
    bus.inject_next(&[TransferFault::CorruptResponse; 3]);
    assert!(BusMaster::new(bus).discover().is_err());
}

/// Commands at the shortest length and at the bend limit (where IK solutions pressed
/// against the limits land) are realised without a stall: PID overshoot there runs into
/// the stop margin, not into the stop. With `stop_margin = 0` the first case (the seed
/// proptest found) latches a stall.
#[test]
fn commands_at_the_limits_do_not_stall() {
    let mpc = ModuleHardware::origami_gen1().metres_per_count();
    let seed = [0.0, 0.9 * 0.5728273164444403, 0.0];
    assert_eq!(
        hold_ideal_command(seed, 0.0).map(|_| ()),
        Err(FaultCode::Stall)
    );
    for f in [
        seed,
        [0.0, 1.0, 0.0],
        [0.0, 1.0, 0.3],
        [0.5, 1.0, 0.7],
        [0.0, 0.0, 0.0],
    ] {
        let (_, l, m) = hold_ideal_command(f, SimSettings::default().stop_margin).unwrap();
        let truth = m.true_tendons();
        for i in 0..3 {
            assert!(
                (truth[i] - l[i]).abs() <= 2.5 * mpc,
                "{f:?} {i}: {} vs {}",
                truth[i],
                l[i]
            );
        }
    }
}

/// A gen-1 module on the ideal plant with `stop_margin`, commanded for 2 s to the arc at
/// `unit` (`Robot::configuration_from_unit`): the arc, its tendon lengths and the module,
/// or the fault that refused a command.
fn hold_ideal_command(
    unit: [f64; 3],
    stop_margin: f64,
) -> Result<(ArcParams, [f64; 3], SimModule), FaultCode> {
    let sec = Section::origami_gen1();
    let robot = cc_kinematics::Robot::origami_gen1();
    let a = robot.configuration_from_unit(&[unit]).unwrap()[0];
    let l = TendonMap::new(&sec).lengths(&a);
    let settings = SimSettings {
        stop_margin,
        ..SimSettings::ideal()
    };
    let hw = ModuleHardware::origami_gen1();
    let mut m = SimModule::new(0x10, &sec, &hw, &settings).unwrap();
    for _ in 0..200 {
        if m.set_cable_lengths(l).is_err() {
            return Err(m.fault());
        }
        m.advance(0.01);
    }
    Ok((a, l, m))
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(12))]
    /// On an ideal plant (model geometry, rigid cables, no slack or offset) the module's PID
    /// brings the true tendons to any in-limit command, to the encoder quantization, and the
    /// true arc is the commanded one (the tendon map inverted independently of the command).
    #[test]
    fn ideal_plant_realises_any_in_limit_command(f in proptest::array::uniform3(0.0f64..1.0)) {
        let margin = SimSettings::ideal().stop_margin;
        let (a, l, m) = hold_ideal_command([f[0], 0.9 * f[1], f[2]], margin).unwrap();
        let mpc = ModuleHardware::origami_gen1().metres_per_count();
        let truth = m.true_tendons();
        for i in 0..3 {
            // Half a count of command rounding, one of encoder flooring, one of PID residual.
            proptest::prop_assert!((truth[i] - l[i]).abs() <= 2.5 * mpc, "{i}: {} vs {}", truth[i], l[i]);
        }
        let q = m.true_config().to_arc();
        proptest::prop_assert!((q.length - a.length).abs() < 5.0 * mpc);
    }
}

#[test]
fn identical_modules_are_given_their_own_addresses() {
    let bus = RefCell::new(one_module_bus(&SimSettings::default()));
    let mut m = driver(&bus);
    assert!(m.set_address(0x78).is_err(), "reserved");
    assert!(m.set_address(0x03).is_err(), "reserved");
    let ack = m.set_address(0x42).unwrap();
    assert_eq!(ack.seq, 1);
    assert_eq!(m.address(), 0x42);
    assert_eq!(bus.borrow().modules()[0].address(), 0x42);
    let found = BusMaster::new(RefCellDevice::new(&bus)).discover().unwrap();
    assert_eq!(
        found.iter().map(|i| i.address).collect::<Vec<_>>(),
        vec![0x42]
    );
    m.stop().unwrap();
}
