//! `cctk sense` and `cctk magnet-field`: the JSON contract and agreement with the library.

use crate::cli::{cctk, ok_json};
use cc_toolkit::sensing::CylinderMagnet;
use cc_toolkit::sensing::kinematics::Vec3;
use std::path::PathBuf;

fn refused(args: &[&str], stdin: &str) -> String {
    let (ok, out, err) = cctk(args, stdin);
    assert!(!ok, "cctk {args:?} accepted: {out}");
    assert!(out.is_empty());
    err
}

/// The arguments of `cctk sense eval --model MODEL --data DATA EXTRA…`.
fn eval_args<'a>(model: &'a str, data: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec!["sense", "eval", "--model", model, "--data", data];
    args.extend_from_slice(extra);
    args
}

fn tmp(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("sensing-cli");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn dataset_train_eval_round_trip() {
    let train = tmp("train.csv");
    let test = tmp("test.csv");
    let (train_s, test_s) = (train.to_str().unwrap(), test.to_str().unwrap());
    let out = ok_json(&["sense", "dataset", "-o", train_s, "--seed", "3"], "");
    // The default sweep: 17 208 points over about 14.5 minutes.
    assert_eq!(out["samples"], 17_208);
    assert_eq!(out["load_samples"], 0);
    let d = out["duration_s"].as_f64().unwrap();
    assert!((800.0..960.0).contains(&d), "{d}");
    let out = ok_json(
        &[
            "sense",
            "dataset",
            "-o",
            test_s,
            "--seed",
            "4",
            "--test-sweep",
            "--load",
        ],
        "",
    );
    assert_eq!(out["load_samples"], 15);
    let header = std::fs::read_to_string(&test).unwrap();
    assert!(
        header.starts_with(
            "module,kind,time_s,s_m,theta_rad,phi_rad,enc1,enc2,enc3,bx_t,by_t,bz_t\n"
        )
    );

    let knn = tmp("knn.json");
    let knn_s = knn.to_str().unwrap();
    let out = ok_json(
        &[
            "sense",
            "train",
            "--model",
            "knn",
            "--features",
            "encoder",
            "--data",
            train_s,
            "-o",
            knn_s,
        ],
        "",
    );
    assert_eq!(out["model"], "knn");
    let svg = tmp("pred.svg");
    let ev = ok_json(
        &eval_args(
            knn_s,
            test_s,
            &["--samples", "sweep", "--plot", svg.to_str().unwrap()],
        ),
        "",
    );
    let rms = &ev["rms"];
    for key in ["s_m", "theta_rad", "phi_rad"] {
        assert!(rms[key].as_f64().unwrap() >= 0.0, "{key}: {ev}");
    }
    // Encoder KNN on its own module: sub-millimetre, about a degree at most.
    assert!(rms["s_m"].as_f64().unwrap() < 1e-3, "{ev}");
    assert!(rms["theta_rad"].as_f64().unwrap() < 0.035, "{ev}");
    assert!(std::fs::read_to_string(&svg).unwrap().contains("<svg"));
    // Under load the encoders do not see the bend: a large curvature error.
    let ev = ok_json(&eval_args(knn_s, test_s, &["--samples", "load"]), "");
    assert!(ev["rms"]["kappa_per_m"].as_f64().unwrap() > 3.0, "{ev}");

    let mlp = tmp("mlp.json");
    let out = ok_json(
        &[
            "sense",
            "train",
            "--model",
            "mlp",
            "--features",
            "both",
            "--data",
            train_s,
            "-o",
            mlp.to_str().unwrap(),
            "--epochs",
            "3",
            "--max-samples",
            "150",
            "--hidden",
            "6,4",
        ],
        "",
    );
    assert_eq!(out["training"]["samples"], 150);
    assert_eq!(
        out["training"]["parameters"],
        6 * 6 + 6 + 6 * 4 + 4 + 4 * 3 + 3
    );
    let ev = ok_json(&eval_args(mlp.to_str().unwrap(), test_s, &[]), "");
    assert_eq!(ev["samples"], 591);

    // Refusals: a missing file, a malformed model, a bad section.
    refused(&eval_args("/nonexistent.json", test_s, &[]), "");
    let bad = tmp("bad.json");
    std::fs::write(&bad, "{\"model\":\"mlp\"}").unwrap();
    refused(&eval_args(bad.to_str().unwrap(), test_s, &[]), "");
    refused(&["sense", "dataset", "-o", train_s, "--section", "7"], "");
    refused(&eval_args(knn_s, bad.to_str().unwrap(), &[]), "");
}

#[test]
fn magnet_field_matches_the_library() {
    let m = CylinderMagnet::dissertation();
    let input = format!(
        "{{\"magnet\":{{\"diameter\":{},\"thickness\":{},\"remanence\":{}}},\"points\":[[0,0,0.0157938],[0.004,-0.002,0.01],[0.02,0.01,-0.003]]}}",
        m.diameter, m.thickness, m.remanence
    );
    let out = ok_json(&["magnet-field"], &input);
    let field = out["field"].as_array().unwrap();
    assert_eq!(field.len(), 3);
    for (f, p) in field.iter().zip([
        [0.0, 0.0, 0.0157938],
        [0.004, -0.002, 0.01],
        [0.02, 0.01, -0.003],
    ]) {
        let want = m.field(&Vec3::from(p)).unwrap();
        for j in 0..3 {
            assert_eq!(f[j].as_f64().unwrap(), want[j]);
        }
    }
    let dip = ok_json(&["magnet-field", "--dipole"], &input);
    assert_ne!(dip["field"][0][2], out["field"][0][2]);
    let edge = r#"{"magnet":{"diameter":0.01,"thickness":0.002,"remanence":1.3},"points":[[0.005,0,0.001]]}"#;
    assert!(refused(&["magnet-field"], edge).contains("edge"));
    refused(
        &["magnet-field"],
        "{\"magnet\":{\"diameter\":-0.01,\"thickness\":0.002,\"remanence\":1.3},\"points\":[]}",
    );
    refused(
        &["magnet-field"],
        "{\"magnet\":{\"diameter\":0.01,\"thickness\":0.002},\"points\":[]}",
    );
    refused(
        &["magnet-field"],
        "{\"magnet\":{\"diameter\":0.01,\"thickness\":0.002,\"remanence\":1.3},\"points\":[[1,2]]}",
    );
}
