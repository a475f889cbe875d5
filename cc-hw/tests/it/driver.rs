//! The driver against scripted I2C transactions (embedded-hal-mock).

use cc_hw::protocol::*;
use cc_hw::{
    BusMaster, CableCalibration, Cause, Error, ErrorKind, Module, ModuleBus, ModuleDriver,
    RetryPolicy,
};
use embedded_hal::i2c::{ErrorKind as I2cKind, NoAcknowledgeSource};
use embedded_hal_mock::eh1::i2c::{Mock, Transaction};

const ADDR: u8 = 0x10;
const CAL: CableCalibration = CableCalibration {
    length_at_zero: [0.065; 3],
    metres_per_count: 1e-5,
};

fn req(reg: Register, seq: u8, payload: &[u8]) -> Vec<u8> {
    encode_request(ADDR, reg as u8, seq, payload)
        .unwrap()
        .as_bytes()
        .to_vec()
}

fn resp(seq: u8, reply: Reply, flags: u8, payload: &[u8]) -> Vec<u8> {
    encode_response(ADDR, seq, reply, flags, payload)
        .unwrap()
        .as_bytes()
        .to_vec()
}

const NACK: I2cKind = I2cKind::NoAcknowledge(NoAcknowledgeSource::Address);

#[test]
fn cable_lengths_become_rounded_counts_and_are_acknowledged() {
    // 0.065 − 0.060 = 5 mm = 500 counts; 0.065 − 0.0650404 = −40.4 µm rounds to −4 counts.
    let payload = encode_i32x3([500, -4, 0]);
    let expect = [Transaction::write_read(
        ADDR,
        req(Register::Targets, 1, &payload),
        resp(1, Reply::Ok, 0, &[]),
    )];
    let mut bus = Mock::new(&expect);
    let mut m = ModuleDriver::new(&mut bus, ADDR, CAL);
    let ack = m.set_cable_lengths([0.060, 0.065_040_4, 0.065]).unwrap();
    assert_eq!((ack.seq, ack.attempts, ack.duplicate), (1, 1, false));
    bus.done();
}

#[test]
fn a_nack_is_retried_with_the_same_sequence_number() {
    let r = req(Register::Stop, 1, &[]);
    let expect = [
        Transaction::write_read(ADDR, r.clone(), vec![0; 4]).with_error(NACK),
        Transaction::write_read(ADDR, r, resp(1, Reply::Ok, flags::STOPPED, &[])),
    ];
    let mut bus = Mock::new(&expect);
    let mut m = ModuleDriver::new(&mut bus, ADDR, CAL);
    let ack = m.stop().unwrap();
    assert_eq!((ack.seq, ack.attempts), (1, 2));
    assert_eq!(m.stats().retries, 1);
    bus.done();
}

#[test]
fn a_lost_acknowledgement_comes_back_as_a_duplicate() {
    // First response corrupted (bad CRC): the host retries; the module had executed it and
    // answers Duplicate, so the command ran exactly once.
    let r = req(Register::ClearFaults, 1, &[]);
    let mut bad = resp(1, Reply::Ok, 0, &[]);
    bad[1] ^= 0x40;
    let expect = [
        Transaction::write_read(ADDR, r.clone(), bad),
        Transaction::write_read(ADDR, r, resp(1, Reply::Duplicate, 0, &[])),
    ];
    let mut bus = Mock::new(&expect);
    let mut m = ModuleDriver::new(&mut bus, ADDR, CAL);
    let ack = m.clear_faults().unwrap();
    assert!(ack.duplicate);
    assert_eq!(ack.attempts, 2);
    bus.done();
}

#[test]
fn a_stale_response_with_another_number_is_not_taken_as_the_ack() {
    let r = req(Register::Stop, 1, &[]);
    let expect = [
        Transaction::write_read(ADDR, r.clone(), resp(9, Reply::Ok, 0, &[])),
        Transaction::write_read(ADDR, r, resp(1, Reply::Ok, 0, &[])),
    ];
    let mut bus = Mock::new(&expect);
    let mut m = ModuleDriver::new(&mut bus, ADDR, CAL);
    assert_eq!(m.stop().unwrap().attempts, 2);
    bus.done();
}

#[test]
fn a_refusal_is_reported_without_retrying() {
    let payload = encode_i32x3([0, 0, 0]);
    let expect = [Transaction::write_read(
        ADDR,
        req(Register::Targets, 1, &payload),
        resp(1, Reply::Faulted, flags::FAULT | flags::HOLDING, &[]),
    )];
    let mut bus = Mock::new(&expect);
    let mut m = ModuleDriver::new(&mut bus, ADDR, CAL);
    let e = m.set_motor_targets([0, 0, 0]).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Fault);
    assert_eq!(e.attempts, 1);
    assert_eq!(m.last_flags() & flags::FAULT, flags::FAULT);
    bus.done();
}

#[test]
fn retries_are_bounded_and_the_failure_names_the_cause() {
    let r = req(Register::Stop, 1, &[]);
    let mut expect: Vec<_> = (0..4)
        .map(|_| Transaction::write_read(ADDR, r.clone(), vec![0; 4]).with_error(NACK))
        .collect();
    // The next command gets a new number; the module, which never saw 1, flags the gap.
    expect.push(Transaction::write_read(
        ADDR,
        req(Register::Stop, 2, &[]),
        resp(2, Reply::Ok, flags::SEQ_GAP, &[]),
    ));
    let mut bus = Mock::new(&expect);
    let mut m = ModuleDriver::new(&mut bus, ADDR, CAL).with_retry(RetryPolicy { max_attempts: 4 });
    let e = m.stop().unwrap_err();
    assert_eq!(e.attempts, 4);
    assert_eq!(e.kind(), ErrorKind::Bus(NACK));
    assert!(e.to_string().contains("after 4 attempt"), "{e}");
    assert_eq!(m.stop().unwrap().seq, 2);
    assert_eq!(m.last_flags() & flags::SEQ_GAP, flags::SEQ_GAP);
    bus.done();
}

#[test]
fn nan_and_huge_lengths_never_reach_the_bus() {
    let mut bus = Mock::new(&[]);
    let mut m = ModuleDriver::new(&mut bus, ADDR, CAL);
    for bad in [f64::NAN, f64::INFINITY, -1e9] {
        let e = m.set_cable_lengths([bad, 0.05, 0.05]).unwrap_err();
        assert!(matches!(e.cause, Cause::InvalidInput { .. }));
        assert_eq!(e.kind(), ErrorKind::OutOfRange);
    }
    assert!(m.set_watchdog(-1.0).is_err() && m.set_watchdog(70.0).is_err());
    bus.done();
}

#[test]
fn reads_decode_encoders_magnetometer_and_status() {
    let expect = [
        Transaction::write_read(
            ADDR,
            req(Register::Encoders, 0, &[]),
            resp(0, Reply::Ok, 0, &encode_i32x3([100, -200, 0])),
        ),
        Transaction::write_read(
            ADDR,
            req(Register::Magnetometer, 0, &[]),
            resp(0, Reply::Ok, 0, &encode_i32x3([1000, 0, -50_000])),
        ),
        Transaction::write_read(
            ADDR,
            req(Register::Status, 0, &[]),
            resp(
                0,
                Reply::Ok,
                flags::WATCHDOG_EXPIRED | flags::HOLDING,
                &[2, 17, 0b101, 0, 3, 1],
            ),
        ),
    ];
    let mut bus = Mock::new(&expect);
    let mut m = ModuleDriver::new(&mut bus, ADDR, CAL);
    let l = m.cable_lengths().unwrap();
    approx::assert_relative_eq!(l[0], 0.064, epsilon = 1e-15);
    approx::assert_relative_eq!(l[1], 0.067, epsilon = 1e-15);
    let b = m.magnetometer().unwrap();
    approx::assert_relative_eq!(b[2], -50e-6, epsilon = 1e-15);
    let s = m.status().unwrap();
    assert!(s.watchdog_expired() && s.holding() && !s.stopped());
    assert_eq!(
        (s.fault, s.last_seq, s.touch, s.commands_executed),
        (FaultCode::EncoderStuck, 17, 0b101, 259)
    );
    bus.done();
}

#[test]
fn discovery_probes_the_112_usable_addresses_only() {
    let present = [0x10u8, 0x2A];
    let mut expect = Vec::new();
    for a in FIRST_ADDRESS..=LAST_ADDRESS {
        let r = encode_request(a, Register::Identify as u8, 0, &[])
            .unwrap()
            .as_bytes()
            .to_vec();
        if present.contains(&a) {
            let p = [MAGIC, PROTOCOL_VERSION, 3, 1];
            let answer = encode_response(a, 0, Reply::Ok, 0, &p)
                .unwrap()
                .as_bytes()
                .to_vec();
            expect.push(Transaction::write_read(a, r, answer));
        } else {
            expect.push(Transaction::write_read(a, r, vec![0; 8]).with_error(NACK));
        }
    }
    assert_eq!(expect.len(), USABLE_ADDRESSES);
    let mut bus = Mock::new(&expect);
    let mut master = BusMaster::new(&mut bus).with_retry(RetryPolicy { max_attempts: 1 });
    let found = master.discover().unwrap();
    assert_eq!(found.iter().map(|m| m.address).collect::<Vec<_>>(), present);
    assert!(found.iter().all(|m| m.tendons == 3 && m.generation == 1));
    bus.done();
}

#[test]
fn broadcast_stop_goes_to_the_general_call_address() {
    let frame = encode_request(GENERAL_CALL, Register::Stop as u8, 0, &[])
        .unwrap()
        .as_bytes()
        .to_vec();
    let expect = [
        Transaction::write(GENERAL_CALL, frame.clone()).with_error(NACK),
        Transaction::write(GENERAL_CALL, frame),
    ];
    let mut bus = Mock::new(&expect);
    BusMaster::new(&mut bus).broadcast_stop().unwrap();
    bus.done();
}

proptest::proptest! {
    /// Lengths → counts → lengths lands within half a count of cable (the rounding).
    #[test]
    fn calibration_round_trips_to_half_a_count(l in proptest::array::uniform3(0.02f64..0.2), zero in 0.05f64..0.2, mpc in 1e-6f64..1e-4) {
        let cal = CableCalibration { length_at_zero: [zero; 3], metres_per_count: mpc };
        let counts = cal.counts::<()>(l).unwrap();
        let back = cal.lengths(counts);
        for i in 0..3 {
            proptest::prop_assert!((back[i] - l[i]).abs() <= 0.5 * mpc * (1.0 + 1e-9));
        }
        proptest::prop_assert_eq!(cal.counts::<()>(back).unwrap(), counts);
    }
}
