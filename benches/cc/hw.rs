//! cc-hw: one simulated control tick, frame encode/decode, the scalability calculator.

use cc_hw::protocol::{Register, decode_request, encode_i32x3, encode_request};
use cc_hw::scalability::scalability;
use cc_hw::{Module, ModuleDriver, ModuleHardware, SimBus, SimSettings};
use cc_sensing::mocap::{MocapSettings, from_plates};
use cc_toolkit::prelude::*;
use criterion::{Criterion, criterion_group};
use std::hint::black_box;

fn frames(c: &mut Criterion) {
    let mut g = c.benchmark_group("hw/frame");
    let payload = encode_i32x3([1234, -5678, 91011]);
    g.bench_function("encode_targets", |b| {
        b.iter(|| {
            encode_request(
                black_box(0x10),
                Register::Targets as u8,
                black_box(7),
                &payload,
            )
        })
    });
    let f = encode_request(0x10, Register::Targets as u8, 7, &payload).expect("fits");
    g.bench_function("decode_targets", |b| {
        b.iter(|| decode_request(black_box(0x20), black_box(f.as_bytes())))
    });
    g.finish();
}

fn control_tick(c: &mut Criterion) {
    let mut g = c.benchmark_group("hw/tick");
    let sec = Section::origami_gen1();
    let hw = ModuleHardware::origami_gen1();
    let mut bus =
        SimBus::chain(std::slice::from_ref(&sec), &hw, &SimSettings::default()).expect("valid");
    let (a, cal) = (bus.modules()[0].address(), bus.modules()[0].calibration());
    let l = [0.050, 0.055, 0.056];
    // One 100 Hz host tick: a command frame through the driver and the simulated bus, then
    // 10 ms of module physics and PID at 1 kHz.
    g.bench_function("command_and_10ms_physics", |b| {
        b.iter(|| {
            let mut d = ModuleDriver::new(&mut bus, a, cal);
            let ack = d.set_cable_lengths(black_box(l));
            bus.advance(0.01);
            ack
        })
    });
    let tip = ArcParams::new(0.045, 11.64, 1.0).to_exp().transform();
    g.bench_function("measure_arc_from_plates", |b| {
        b.iter(|| {
            from_plates(
                &Pose::identity(),
                black_box(&tip),
                &MocapSettings::default(),
            )
        })
    });
    g.finish();
}

fn scalability_calc(c: &mut Criterion) {
    let sec = Section::origami_gen1();
    let hw = ModuleHardware::origami_gen1();
    c.bench_function("hw/scalability_gen1", |b| {
        b.iter(|| scalability(black_box(&sec), black_box(&hw)))
    });
}

criterion_group!(benches, frames, control_tick, scalability_calc);
