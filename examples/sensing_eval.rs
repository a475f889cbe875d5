//! Chapter 4 reproduced in simulation: shape from motion capture (section 2.4.4), then KNN and
//! MLP shape regressors on encoder, magnet and combined features (Table 4.2, Fig. 4.9),
//! KNN against feature density (Fig. 4.10, Table 4.3) and the external-load case (Fig. 4.11),
//! with predictions against truth plotted like Fig. 4.8 (`target/sensing/fig_4_8.svg`).
//!
//! Run with `cargo run --release --example sensing_eval [-- OPTIONS]`:
//! * `--mlp-samples N` training samples per MLP (default 1000; `0` = all 17 208),
//! * `--epochs N` MLP epoch limit (default 40; `trainbr`'s is 1000),
//! * `--modules N` origami modules, each its own fabrication draw (default 1; chapter 4 had 2),
//! * `--features encoder|magnet|both` only one feature set,
//! * `--alpha-milli N` initial α of the Bayesian regularization in thousandths (default 0),
//! * `--full` = `--mlp-samples 0 --epochs 300` (hours on two cores: an epoch of the
//!   1143-weight magnet network on all samples costs about 13 s).
//!
//! Training data: the default spiral sweep (17 208 points, 14.5 min of robot time) per module;
//! test data: the coarser, offset test sweep (576 points) of the same module with fresh noise.

use cc_sensing::dataset::{DatasetSettings, FeatureSet, SampleKind, SpiralSweep};
use cc_sensing::eval::{Rms, angle_difference, evaluate};
use cc_sensing::kinematics::math::pose;
use cc_sensing::kinematics::{ArcParams, Pose, Real, Section, Vec3};
use cc_sensing::mocap::{DissertationMocap, from_plates_dissertation, from_plates_exact};
use cc_sensing::{Knn, Mlp, MlpSettings, ShapeEstimator};
use cc_toolkit::plot::{Panel, line_panels};
use cc_toolkit::reproduce::sensing::{
    fig_4_5_load_cases, table_4_1_knn, table_4_1_mlp, test_sweep,
};
use nalgebra::Rotation3;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, Normal};
use std::path::PathBuf;
use std::time::Instant;

fn arg(args: &[String], name: &str) -> Option<usize> {
    args.iter()
        .position(|a| a == name)
        .and_then(|i| args.get(i + 1))
        .and_then(|v| v.parse().ok())
}

fn row(name: &str, r: &Rms) -> String {
    format!(
        "| {name} | {:.2} | {:.2} | {:.2} |",
        1e3 * r.s_m,
        r.theta_rad.to_degrees(),
        r.phi_rad.to_degrees()
    )
}

/// Section 2.4.4 against the exact inverse, on plate poses with tracker noise.
fn mocap_study() -> anyhow::Result<()> {
    let mut rng = StdRng::seed_from_u64(7);
    let section = Section::origami_gen2();
    let (sig_p, sig_r) = (2e-4, 2e-4 / 0.05); // 0.2 mm markers, rigid bodies 50 mm across
    let np = Normal::new(0.0, sig_p)?;
    let nr = Normal::new(0.0, sig_r)?;
    let noisy = |p: &Pose, rng: &mut StdRng| {
        let dp = Vec3::new(np.sample(rng), np.sample(rng), np.sample(rng));
        let dr = Vec3::new(nr.sample(rng), nr.sample(rng), nr.sample(rng));
        pose(p.translation.vector + dp, Rotation3::new(dr) * p.rotation)
    };
    println!("\n## Shape from motion capture (section 2.4.4), 2000 noisy plate-pose pairs");
    println!("noise: 0.2 mm per axis on plate positions, 0.23° per axis on plate orientations");
    println!("| base | θ range | estimator | s RMS (mm) | θ RMS (°) | φ RMS (°) |");
    println!("| --- | --- | --- | --- | --- | --- |");
    for (base_name, base) in [
        ("level", Pose::identity()),
        (
            "tilted 20°, turned 30°",
            pose(
                Vec3::new(0.1, -0.2, 0.3),
                Rotation3::from_axis_angle(&Vec3::z_axis(), 30f64.to_radians())
                    * Rotation3::from_axis_angle(&Vec3::x_axis(), 20f64.to_radians()),
            ),
        ),
    ] {
        for (lo, hi) in [(1.0, 5.0), (20.0, 45.0), (45.0, 90.0)] {
            let mut errs = [[0.0; 3]; 2];
            let n = 2000;
            for _ in 0..n {
                let s = rng.random_range(section.length_min..section.length_max);
                let theta = rng.random_range(lo..hi as Real).to_radians();
                let phi = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
                let truth = ArcParams::from_bend_angle(s, theta, phi);
                let tip = base * truth.to_exp().transform();
                let (b, t) = (noisy(&base, &mut rng), noisy(&tip, &mut rng));
                let d = from_plates_dissertation(&b, &t, &DissertationMocap::default())?.arc;
                let x = from_plates_exact(&b, &t)?.arc;
                for (k, e) in [d, x].iter().enumerate() {
                    errs[k][0] += (e.length - s).powi(2);
                    errs[k][1] += (e.bend_angle() - theta).powi(2);
                    errs[k][2] += angle_difference(e.bend_direction, phi).powi(2);
                }
            }
            for (k, name) in ["dissertation 2.4.4", "exact inverse"].iter().enumerate() {
                let r = errs[k].map(|v| (v / n as Real).sqrt());
                println!(
                    "| {base_name} | {lo}–{hi}° | {name} | {:.3} | {:.3} | {:.2} |",
                    1e3 * r[0],
                    r[1].to_degrees(),
                    r[2].to_degrees()
                );
            }
            if base_name == "level" {
                // Both are unbiased here; the exact one is never much worse.
                let (d, x) = (errs[0][2], errs[1][2]);
                assert!(x < 4.0 * d, "exact φ should not be far worse: {x} vs {d}");
            } else {
                // The printed φ is read in the world frame: a turned base biases it.
                assert!(errs[0][2] > 10.0 * errs[1][2]);
            }
        }
    }
    Ok(())
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let full = args.iter().any(|a| a == "--full");
    let mlp_samples = arg(&args, "--mlp-samples").unwrap_or(if full { 0 } else { 1000 });
    let epochs = arg(&args, "--epochs").unwrap_or(if full { 300 } else { 40 });
    let modules = arg(&args, "--modules").unwrap_or(1).max(1);
    let only: Option<FeatureSet> = args
        .iter()
        .position(|a| a == "--features")
        .and_then(|i| args.get(i + 1))
        .and_then(|v| FeatureSet::ALL.into_iter().find(|f| f.name() == v));
    let out_dir =
        PathBuf::from(std::env::var("CARGO_TARGET_DIR").unwrap_or_else(|_| "target".into()))
            .join("sensing");
    std::fs::create_dir_all(&out_dir)?;
    let t0 = Instant::now();

    mocap_study()?;

    // Datasets per module: training sweep, test sweep, load cases.
    let mut data = Vec::new();
    for m in 0..modules {
        let base = DatasetSettings {
            module: m as u32,
            seed: 100 + m as u64,
            ..DatasetSettings::default()
        };
        let train = base.generate()?;
        let test = DatasetSettings {
            sweep: test_sweep(),
            seed: 200 + m as u64,
            ..base.clone()
        }
        .generate()?;
        let load = DatasetSettings {
            sweep: SpiralSweep {
                s_levels: 1,
                turns_per_level: 1,
                points_per_turn: 1,
                passes: 1,
                ..test_sweep()
            },
            load: Some(fig_4_5_load_cases()),
            seed: 300 + m as u64,
            ..base
        }
        .generate()?
        .of_kind(SampleKind::Load);
        data.push((train, test, load));
    }
    println!(
        "\n{modules} module(s): {} training, {} test, {} load samples each",
        data[0].0.len(),
        data[0].1.len(),
        data[0].2.len()
    );

    // Table 4.2 / Fig. 4.9.
    println!("\n## Test RMS per model, feature set and module (Fig. 4.9, Table 4.2)");
    println!(
        "MLP: Table 4.1 layers, radbas, LM + Bayesian regularization, {} training samples, ≤ {epochs} epochs",
        if mlp_samples == 0 {
            data[0].0.len()
        } else {
            mlp_samples
        }
    );
    println!("| model / features / module | s (mm) | θ (°) | φ (°) |");
    println!("| --- | --- | --- | --- |");
    let mut best: [(Real, String); 3] = std::array::from_fn(|_| (Real::INFINITY, String::new()));
    let mut worst: [(Real, String); 3] = std::array::from_fn(|_| (0.0, String::new()));
    let mut load_rows = Vec::new();
    let mut fig_4_8 = None;
    for (m, (train, test, load)) in data.iter().enumerate() {
        for features in FeatureSet::ALL {
            if only.is_some_and(|o| o != features) {
                continue;
            }
            let knn = Knn::train(train, features, table_4_1_knn())?;
            let t = Instant::now();
            let mlp = Mlp::train(
                train,
                features,
                &MlpSettings {
                    epochs,
                    max_samples: (mlp_samples > 0).then_some(mlp_samples),
                    initial_alpha: arg(&args, "--alpha-milli").map_or(0.0, |v| v as Real * 1e-3),
                    ..table_4_1_mlp(features)
                },
            )?;
            let train_s = t.elapsed().as_secs_f64();
            for (name, model) in [("KNN", &knn as &dyn ShapeEstimator), ("MLP", &mlp)] {
                let r = evaluate(model, &test.samples);
                let label = format!("{name} / {} / {m}", features.name());
                println!("{}", row(&label, &r));
                for (i, v) in [r.s_m, r.theta_rad, r.phi_rad].iter().enumerate() {
                    if *v < best[i].0 {
                        best[i] = (*v, label.clone());
                    }
                    if *v > worst[i].0 {
                        worst[i] = (*v, label.clone());
                    }
                }
                let lr = evaluate(model, &load.samples);
                load_rows.push((label, lr.kappa_per_m));
            }
            let rep = mlp.report();
            eprintln!(
                "  (MLP {}/{m}: {:?} after {} epochs, γ = {:.0} of {} parameters, {:.1} s)",
                features.name(),
                rep.status,
                rep.epochs,
                rep.effective_parameters,
                rep.parameters,
                train_s
            );
            if m == 0 && features == FeatureSet::Encoder {
                fig_4_8 = Some((
                    knn.estimate_batch(&test.samples),
                    mlp.estimate_batch(&test.samples),
                ));
            }
        }
    }
    if data.len() > 1 {
        println!(
            "\n## Fabrication variation: KNN trained on module 0, tested on module 1's test sweep"
        );
        println!("| model / features | s (mm) | θ (°) | φ (°) |");
        println!("| --- | --- | --- | --- |");
        for features in FeatureSet::ALL {
            let knn = Knn::train(&data[0].0, features, table_4_1_knn())?;
            let r = evaluate(&knn, &data[1].1.samples);
            println!("{}", row(&format!("KNN / {} / 0 → 1", features.name()), &r));
        }
    }
    println!("\n| parameter | best here | dissertation best | worst here | dissertation worst |");
    println!("| --- | --- | --- | --- | --- |");
    let dis_best = ["KNN-CM 0.18 mm", "KNN-C 0.29°", "KNN-C 1.87°"];
    let dis_worst = ["MLP-M 15.48 mm", "MLP-M 13.37°", "MLP-M 110.2°"];
    for (i, p) in ["s", "θ", "φ"].iter().enumerate() {
        let f = |v: Real| {
            if i == 0 {
                format!("{:.2} mm", 1e3 * v)
            } else {
                format!("{:.2}°", v.to_degrees())
            }
        };
        println!(
            "| {p} | {} ({}) | {} | {} ({}) | {} |",
            f(best[i].0),
            best[i].1,
            dis_best[i],
            f(worst[i].0),
            worst[i].1,
            dis_worst[i]
        );
    }

    // Fig. 4.10 / Table 4.3: KNN against feature density, module 0.
    println!("\n## KNN test RMS against training density, module 0 (Fig. 4.10)");
    println!("| every n-th sample | features | samples | s (mm) | θ (°) | φ (°) |");
    println!("| --- | --- | --- | --- | --- | --- |");
    let (train, test, _) = &data[0];
    let mut change = Vec::new();
    for features in FeatureSet::ALL {
        let mut first = None;
        let mut last = Rms::default();
        for n in [1, 10, 20, 30, 40, 50] {
            let sub = train.every_nth(n);
            let knn = Knn::train(&sub, features, table_4_1_knn())?;
            let r = evaluate(&knn, &test.samples);
            println!(
                "| {n} | {} | {} | {:.2} | {:.2} | {:.2} |",
                features.name(),
                sub.len(),
                1e3 * r.s_m,
                r.theta_rad.to_degrees(),
                r.phi_rad.to_degrees()
            );
            if first.is_none() {
                first = Some(r);
            }
            last = r;
        }
        let f = first.unwrap_or_default();
        let pct = |a: Real, b: Real| 100.0 * (b - a) / a;
        change.push((
            features,
            pct(f.s_m, last.s_m),
            pct(f.theta_rad, last.theta_rad),
            pct(f.phi_rad, last.phi_rad),
        ));
    }
    println!(
        "(every 40th sample advances φ by 60.25°, clustering each length level's samples on six directions;\n every 50th by 75.3°, about 24 directions: hence the φ error's drop from 40 to 50)"
    );
    println!(
        "\n## Percent change of KNN RMS, densest → every 50th sample (Table 4.3; the dissertation's in brackets)"
    );
    println!("| parameter | encoder | magnet | both |");
    println!("| --- | --- | --- | --- |");
    let dis = [[87.2, 16.8, 84.2], [94.9, -1.0, 90.4], [84.4, 17.8, 86.2]];
    for (i, p) in ["s", "θ", "φ"].iter().enumerate() {
        let v: Vec<String> = change
            .iter()
            .enumerate()
            .map(|(j, c)| format!("{:.1} ({})", [c.1, c.2, c.3][i], dis[i][j]))
            .collect();
        println!("| {p} | {} |", v.join(" | "));
    }

    // Fig. 4.11: external load.
    println!("\n## External load: curvature RMS (1/m) over the templates (Fig. 4.11)");
    println!("| model / features / module | κ RMS (1/m) |");
    println!("| --- | --- |");
    for (label, k) in &load_rows {
        println!("| {label} | {k:.3} |");
    }
    println!(
        "dissertation: encoder (KNN, MLP) = (5.891, 5.855), magnet = (4.337, 3.014), both = (5.524, 3.198) 1/m"
    );

    // Sanity: what the dissertation found qualitatively must hold here too.
    let get = |l: &str| {
        load_rows
            .iter()
            .find(|r| r.0 == l)
            .map_or(Real::NAN, |r| r.1)
    };
    let knn_enc = evaluate(
        &Knn::train(train, FeatureSet::Encoder, table_4_1_knn())?,
        &test.samples,
    );
    assert!(
        knn_enc.s_m < 1e-3
            && knn_enc.theta_rad < 1f64.to_radians()
            && knn_enc.phi_rad < 5f64.to_radians(),
        "KNN on encoders should be sub-mm and sub-degree: {knn_enc:?}"
    );
    if only.is_none() {
        assert!(
            get("KNN / encoder / 0") > 4.0,
            "encoders cannot see the load"
        );
        assert!(
            get("KNN / magnet / 0") < get("KNN / encoder / 0"),
            "the magnet sees the load"
        );
        assert!(get("MLP / both / 0") < get("MLP / encoder / 0"));
    }

    // Fig. 4.8: predictions against truth, encoder features, module 0.
    if let Some((knn_p, mlp_p)) = fig_4_8 {
        let truth = &test.samples;
        let series = |f: &dyn Fn(&ArcParams) -> Real, pred: &[ArcParams]| -> Vec<(Real, Real)> {
            pred.iter()
                .enumerate()
                .map(|(i, a)| (i as Real, f(&a.canonical())))
                .collect()
        };
        let label = |f: &dyn Fn(&ArcParams) -> Real| -> Vec<(Real, Real)> {
            truth
                .iter()
                .enumerate()
                .map(|(i, s)| (i as Real, f(&s.arc())))
                .collect()
        };
        let s_mm = |a: &ArcParams| 1e3 * a.length;
        let th = |a: &ArcParams| a.bend_angle().to_degrees();
        let ph = |a: &ArcParams| {
            a.bend_direction
                .rem_euclid(std::f64::consts::TAU)
                .to_degrees()
        };
        let mut panels = Vec::new();
        for (name, model) in [("KNN", &knn_p), ("MLP", &mlp_p)] {
            for (title, unit, f) in [
                ("arc length", "s (mm)", &s_mm as &dyn Fn(&ArcParams) -> Real),
                ("bending angle", "θ (°)", &th),
                ("bending direction", "φ (°)", &ph),
            ] {
                panels.push(Panel {
                    title: format!("{name}, encoder features: {title}"),
                    x_label: "test sample".into(),
                    y_label: unit.into(),
                    series: vec![
                        ("truth".into(), label(f)),
                        ("predicted".into(), series(f, model)),
                    ],
                });
            }
        }
        let svg = out_dir.join("fig_4_8.svg");
        line_panels(&svg, (1500, 700), 3, &panels)?;
        println!("\n{}", svg.display());
    }
    println!("total {:.1} s", t0.elapsed().as_secs_f64());
    Ok(())
}
