//! cc-sensing: KNN queries on 50 000 samples, MLP inference, magnet fields.

use cc_toolkit::reproduce::sensing::{table_4_1_knn, table_4_1_mlp, test_sweep};
use cc_toolkit::sensing::dataset::{DatasetSettings, FeatureSet, SpiralSweep};
use cc_toolkit::sensing::kinematics::{ArcParams, Vec3};
use cc_toolkit::sensing::mlp::MlpWorkspace;
use cc_toolkit::sensing::{
    CylinderMagnet, Dataset, Knn, Mlp, MlpSettings, SensorPlacement, ShapeEstimator,
};
use criterion::{BenchmarkId, Criterion, criterion_group};
use std::hint::black_box;

fn data() -> (Dataset, Dataset) {
    // 4 levels × 27 turns × 239 points × 2 passes = 51 624 samples, cut to 50 000.
    let mut train = DatasetSettings {
        sweep: SpiralSweep {
            turns_per_level: 27,
            ..SpiralSweep::default()
        },
        ..DatasetSettings::default()
    }
    .generate()
    .expect("dataset");
    train.samples.truncate(50_000);
    let test = DatasetSettings {
        sweep: test_sweep(),
        seed: 2,
        ..DatasetSettings::default()
    }
    .generate()
    .expect("dataset");
    (train, test)
}

fn features(test: &Dataset, f: FeatureSet) -> Vec<[f64; 6]> {
    test.samples
        .iter()
        .map(|s| {
            let mut x = [0.0; 6];
            f.extract(s, &mut x);
            x
        })
        .collect()
}

fn knn(c: &mut Criterion) {
    let (train, test) = data();
    let mut g = c.benchmark_group("sensing/knn_query_50k");
    for f in FeatureSet::ALL {
        let model = Knn::train(&train, f, table_4_1_knn()).expect("knn");
        assert_eq!(model.len(), 50_000);
        let xs = features(&test, f);
        let mut i = 0;
        g.bench_with_input(BenchmarkId::from_parameter(f.name()), &xs, |b, xs| {
            b.iter(|| {
                i = (i + 1) % xs.len();
                model.predict_target(black_box(&xs[i]))
            })
        });
    }
    g.finish();
}

fn mlp(c: &mut Criterion) {
    let (_, test) = data();
    let mut g = c.benchmark_group("sensing/mlp_inference");
    for f in FeatureSet::ALL {
        // Inference cost does not depend on the weights' values: a few epochs on a small
        // subset give a network of Table 4.1's shape quickly.
        let settings = MlpSettings {
            epochs: 2,
            max_samples: Some(300),
            ..table_4_1_mlp(f)
        };
        let net = Mlp::train(&test, f, &settings).expect("mlp");
        let xs = features(&test, f);
        let mut ws = MlpWorkspace::default();
        let mut i = 0;
        g.bench_with_input(BenchmarkId::from_parameter(f.name()), &xs, |b, xs| {
            b.iter(|| {
                i = (i + 1) % xs.len();
                net.predict_target_with(&mut ws, black_box(&xs[i]))
            })
        });
    }
    g.finish();
}

fn field(c: &mut Criterion) {
    let m = CylinderMagnet::dissertation();
    let p = Vec3::new(0.003, -0.002, 0.0158);
    let mut g = c.benchmark_group("sensing/magnet_field");
    g.bench_function("exact", |b| b.iter(|| m.field(black_box(&p))));
    g.bench_function("dipole", |b| b.iter(|| m.dipole_field(black_box(&p))));
    let placement = SensorPlacement::origami_gen2();
    let q = ArcParams::from_bend_angle(0.14, 0.6, 1.0);
    g.bench_function("sensor_frame_exact", |b| {
        b.iter(|| placement.field(black_box(&q)))
    });
    g.finish();
}

criterion_group!(benches, knn, mlp, field);
