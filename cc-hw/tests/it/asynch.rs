//! The async driver: the same frames and retry rules as the blocking one.

use cc_hw::asynch::{Module, ModuleDriver};
use cc_hw::protocol::*;
use cc_hw::{CableCalibration, Error, ErrorKind};
use embedded_hal::i2c::{ErrorKind as I2cKind, NoAcknowledgeSource};
use embedded_hal_mock::eh1::i2c::{Mock, Transaction};
use std::future::Future;
use std::pin::pin;
use std::task::{Context, Poll, Waker};

/// Polls a future that never waits (the mock completes at once) to completion.
fn block_on<F: Future>(f: F) -> F::Output {
    let mut f = pin!(f);
    let mut cx = Context::from_waker(Waker::noop());
    loop {
        if let Poll::Ready(v) = f.as_mut().poll(&mut cx) {
            return v;
        }
    }
}

const ADDR: u8 = 0x10;
const CAL: CableCalibration = CableCalibration {
    length_at_zero: [0.065; 3],
    metres_per_count: 1e-5,
};
const NACK: I2cKind = I2cKind::NoAcknowledge(NoAcknowledgeSource::Address);

fn req(reg: Register, seq: u8, payload: &[u8]) -> Vec<u8> {
    encode_request(ADDR, reg as u8, seq, payload)
        .unwrap()
        .as_bytes()
        .to_vec()
}

fn resp(seq: u8, reply: Reply, payload: &[u8]) -> Vec<u8> {
    encode_response(ADDR, seq, reply, 0, payload)
        .unwrap()
        .as_bytes()
        .to_vec()
}

#[test]
fn async_driver_retries_and_acknowledges_like_the_blocking_one() {
    let r = req(Register::Targets, 1, &encode_i32x3([500, 0, 0]));
    let expect = [
        Transaction::write_read(ADDR, r.clone(), vec![0; 4]).with_error(NACK),
        Transaction::write_read(ADDR, r, resp(1, Reply::Duplicate, &[])),
        Transaction::write_read(
            ADDR,
            req(Register::Encoders, 0, &[]),
            resp(0, Reply::Ok, &encode_i32x3([1, 2, 3])),
        ),
        Transaction::write_read(
            ADDR,
            req(Register::Stop, 2, &[]),
            resp(2, Reply::Faulted, &[]),
        ),
    ];
    let mut bus = Mock::new(&expect);
    let mut m = ModuleDriver::new(&mut bus, ADDR, CAL);
    let ack = block_on(m.set_cable_lengths([0.060, 0.065, 0.065])).unwrap();
    assert_eq!((ack.seq, ack.attempts, ack.duplicate), (1, 2, true));
    assert_eq!(block_on(m.encoders()).unwrap(), [1, 2, 3]);
    let e = block_on(m.stop()).unwrap_err();
    assert_eq!((e.kind(), e.attempts), (ErrorKind::Fault, 1));
    assert!(block_on(m.set_cable_lengths([f64::NAN, 0.0, 0.0])).is_err());
    bus.done();
}
