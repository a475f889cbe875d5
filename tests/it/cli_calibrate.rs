//! `cctk calibrate` and `cctk calibrate eval` on the real ftdcr fixtures: the JSON contract of
//! issue 13, agreement with the library, the calibrated file accepted by `--robot`, refusals.

use crate::cli::{ok_json, refused};
use std::path::PathBuf;

fn fixture(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures/ftdcr_v4")
        .join(name)
        .display()
        .to_string()
}

#[test]
fn calibrate_then_eval_reproduces_the_library_figures() {
    let dir = std::env::temp_dir().join(format!("cctk-calibrate-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("calibrated.json").display().to_string();
    let pred = dir.join("pred.csv").display().to_string();
    let (train, val, pulls) = (
        fixture("train.csv"),
        fixture("val.csv"),
        fixture("tendon_pull.csv"),
    );
    let fit = ok_json(
        &[
            "calibrate",
            "--data",
            &train,
            "--format",
            "ftdcr",
            "--lengths",
            "0.06,0.0625,0.064",
            "--tendon-distance",
            "0.0045",
            "--marker",
            "0.008",
            "--pulls",
            &pulls,
            "-o",
            &out,
        ],
        "",
    );
    for f in [
        "train_rmse_m",
        "train_rmse_aligned_m",
        "iterations",
        "fit_time_s",
    ] {
        assert!(fit[f].is_number(), "{f}: {fit}");
    }
    assert_eq!(fit["status"], "converged");
    assert!(fit["parameters"]["radius[0]"].is_number());
    assert!(fit["parameters"]["gain[0]"].is_number(), "fixed ones too");
    assert!(fit["uncertainty"]["radius[0]"]["sd_cluster"].is_number());
    assert!(fit["uncertainty"].get("gain[0]").is_none(), "fixed: no sd");
    assert!(fit["train_rmse_aligned_m"].as_f64().unwrap() < 0.006);
    // The calibrated description is a robot every command reads.
    let robot = ok_json(&["robot", "--robot", &out], "");
    assert!(robot["actuation"]["offsets"].is_array());
    let ev = ok_json(
        &[
            "calibrate",
            "eval",
            "--robot",
            &out,
            "--data",
            &val,
            "--predictions",
            &pred,
        ],
        "",
    );
    let rmse = ev["rmse_aligned_m"].as_f64().unwrap();
    assert!(rmse <= 0.006, "{ev}");
    assert_eq!(ev["samples"], 443);
    assert!(ev["per_pattern"]["all3_same_dir0"]["rmse_aligned_m"].is_number());
    for f in ["rmse_m", "max_m"] {
        assert!(ev[f].is_number(), "{f}");
    }
    // The predictions reproduce the figure: mean-offset-aligned RMSE recomputed from the files.
    let text = std::fs::read_to_string(&pred).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("timestamp,pattern_label,tip_x,tip_y,tip_z")
    );
    let p: Vec<[f64; 3]> = lines
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            [c[2], c[3], c[4]].map(|v| v.parse().unwrap())
        })
        .collect();
    let rec = cc_sensing::calibrate::Recording::read_ftdcr(&val).unwrap();
    assert_eq!(p.len(), rec.len());
    let err: Vec<[f64; 3]> = p
        .iter()
        .zip(&rec.tips)
        .map(|(a, m)| [a[0] - m.x, a[1] - m.y, a[2] - m.z])
        .collect();
    let n = err.len() as f64;
    let mean: [f64; 3] = std::array::from_fn(|c| err.iter().map(|e| e[c]).sum::<f64>() / n);
    let again = (err
        .iter()
        .map(|e| (0..3).map(|c| (e[c] - mean[c]).powi(2)).sum::<f64>())
        .sum::<f64>()
        / n)
        .sqrt();
    // Printed with shortest round-trip digits: only the summation order differs.
    assert!((again - rmse).abs() < 1e-12, "{again} vs {rmse}");
    // fk reports the actuator displacements of the base-routed robot; config maps them back.
    let q = r#"[[{"s":0.06,"kappa":3.0,"phi":0.3},{"s":0.0625,"kappa":1.0,"phi":-2.0},{"s":0.064,"kappa":2.0,"phi":1.0}]]"#;
    let fk = ok_json(&["fk", "--robot", &out], q);
    let d = fk[0]["actuator_displacements"].clone();
    assert_eq!(d.as_array().unwrap().len(), 9);
    let back = ok_json(&["config", "--robot", &out], &format!("[{d}]"));
    let want: serde_json::Value = serde_json::from_str(q).unwrap();
    for i in 0..3 {
        for f in ["s", "kappa", "phi"] {
            let (a, b) = (
                back[0][i][f].as_f64().unwrap(),
                want[0][i][f].as_f64().unwrap(),
            );
            // Closed-form maps both ways: rounding of millimetre lengths (≈1e-17 m) over
            // 4.5 mm radii, amplified by the outward subtraction: far below 1e-9.
            assert!((a - b).abs() < 1e-9, "section {i} {f}: {a} vs {b}");
        }
    }
    // ik: the motor commands come from the calibrated statics and put its tip on the target.
    let tip = &fk[0]["tip"]["translation"];
    let ik = ok_json(
        &["ik", "--robot", &out],
        &format!(r#"{{"targets":[{{"translation":{tip}}}],"position_only":true}}"#),
    );
    assert_eq!(ik[0]["status"], "converged");
    assert!(ik[0]["actuator_displacements"].is_array());
    let mc = &ik[0]["motor_commands"];
    assert_eq!(mc["model"], "statics");
    assert_eq!(mc["status"], "converged");
    let commands: Vec<f64> = mc["commands"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let robot = cc_kinematics::Robot::from_preset_or_file(&out).unwrap();
    let model = cc_sensing::calibrate::Model::new(&robot).unwrap();
    let channels: Vec<String> = mc["channels"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap().to_owned())
        .collect();
    let one = cc_sensing::calibrate::Recording {
        source: "ik".into(),
        timestamps: vec![0.0],
        labels: vec![String::new()],
        channels,
        commands: vec![commands],
        tips: vec![cc_kinematics::nalgebra::Vector3::zeros()],
        orientations: None,
    };
    let p = model.predict(&one).unwrap()[0];
    let t: Vec<f64> = tip
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    // The solve stops within 1 nm; the play is not in a one-sample recording.
    assert!((p - cc_kinematics::nalgebra::Vector3::new(t[0], t[1], t[2])).norm() < 1e-8);
    // URDF export of the calibrated, fixed-length robot: every chord joint stops at L/K.
    let urdf = dir.join("calibrated.urdf").display().to_string();
    let sum = ok_json(
        &[
            "export-urdf",
            "--robot",
            &out,
            "--links-per-section",
            "4",
            "-o",
            &urdf,
        ],
        "",
    );
    assert_eq!(sum["links_per_section"], 4);
    let text = std::fs::read_to_string(&urdf).unwrap();
    for l in [0.06, 0.0625, 0.064] {
        let upper = format!("upper=\"{}\"", l / 4.0);
        assert!(text.contains(&upper), "no chord limit {upper}");
    }
    // Refusals: an output that is an input, an unknown group, no initial robot.
    let e = refused(
        &[
            "calibrate",
            "eval",
            "--robot",
            &out,
            "--data",
            &val,
            "--predictions",
            &val,
        ],
        "",
    );
    assert!(e.contains("also an input"), "{e}");
    let e = refused(
        &["calibrate", "--data", &train, "--robot", &out, "-o", &out],
        "",
    );
    assert!(e.contains("also an input"), "{e}");
    let e = refused(
        &[
            "calibrate",
            "--data",
            &train,
            "--lengths",
            "0.06,0.0625,0.064",
            "--tendon-distance",
            "0.0045",
            "--fix",
            "radious",
            "-o",
            &pred,
        ],
        "",
    );
    assert!(e.contains("--fix") && e.contains("radious"), "{e}");
    let e = refused(&["calibrate", "--data", &train, "-o", &pred], "");
    assert!(e.contains("--lengths"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}
