//! Criterion benches of cc-toolkit: one target, one module per crate.
//!
//! Run all with `cargo bench --bench cc`, a group with `cargo bench --bench cc -- fk/`.

mod fk;

criterion::criterion_main!(fk::benches);
