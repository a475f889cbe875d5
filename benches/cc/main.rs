//! Criterion benches of cc-toolkit: one target, one module per crate.
//!
//! Run all with `cargo bench --bench cc`, a group with `cargo bench --bench cc -- fk/`.

mod calibrate;
mod fixtures;
mod fk;
mod hw;
mod ik;
mod kcompare;
mod locomotion;
mod mechanics;
mod planning;
mod sensing;

criterion::criterion_main!(
    fk::benches,
    ik::benches,
    planning::benches,
    hw::benches,
    sensing::benches,
    mechanics::benches,
    locomotion::benches,
    calibrate::benches
);
