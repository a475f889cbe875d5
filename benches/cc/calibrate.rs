//! cc-sensing calibration on the real ftdcr recordings: one model evaluation of the training
//! recording (1620 samples) with and without the analytic Jacobian, and the whole fit.

use cc_toolkit::reproduce::calibrate::{FTDCR_LENGTHS, FTDCR_MARKER, FTDCR_TENDON_DISTANCE};
use cc_toolkit::sensing::calibrate::{self, CalibrationSettings, Model, Recording};
use criterion::{Criterion, criterion_group};
use std::hint::black_box;
use std::path::PathBuf;

fn setup() -> (Model, Recording) {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("fixtures/ftdcr_v4");
    let train = Recording::read_ftdcr(dir.join("train.csv")).expect("train.csv");
    let pulls = Recording::read_ftdcr(dir.join("tendon_pull.csv")).expect("tendon_pull.csv");
    let nominal = calibrate::nominal_robot(&FTDCR_LENGTHS, FTDCR_TENDON_DISTANCE, FTDCR_MARKER)
        .expect("nominal robot");
    let w = calibrate::derive_wiring(&pulls, &nominal).expect("wiring");
    let mut m = Model::with_wiring(&nominal, &w).expect("model");
    m.place_base(train.tips[0]);
    (m, train)
}

fn bench(c: &mut Criterion) {
    let (m, train) = setup();
    let mut g = c.benchmark_group("calibrate");
    g.bench_function("ftdcr_predict_train", |b| {
        b.iter(|| m.predict(black_box(&train)).expect("predict"))
    });
    g.bench_function("ftdcr_jacobian_train", |b| {
        b.iter(|| m.jacobian(black_box(&train)).expect("jacobian"))
    });
    g.sample_size(10);
    g.bench_function("ftdcr_fit_compact", |b| {
        b.iter(|| {
            calibrate::calibrate(black_box(&m), &train, &CalibrationSettings::default())
                .expect("fit")
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
