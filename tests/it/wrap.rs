//! The `cctk wrap` and `cctk classify` contracts.

use crate::cli::{ok_json, refused};
use crate::reproduce_planning::TempDir;

const BOTTLE: &str =
    r#"{"object":{"kind":"bottle","diameter":0.08,"height":0.24},"mode":"planar","wraps":1}"#;

fn config_ok(c: &serde_json::Value, sections: usize) {
    let c = c.as_array().unwrap();
    assert_eq!(c.len(), sections);
    for s in c {
        for k in ["s", "kappa", "phi"] {
            assert!(s[k].as_f64().unwrap().is_finite());
        }
    }
}

#[test]
fn wrap_contract() {
    let out = ok_json(&["wrap"], BOTTLE);
    assert!(out["plan_time_us"].as_f64().unwrap() > 0.0);
    let w = &out["wraps"].as_array().unwrap()[0];
    let stop = w["stop"].as_str().unwrap();
    assert!(["wrapped", "no_feasible_motion", "step_limit"].contains(&stop));
    // wrap-arm by default: three sections.
    config_ok(&w["final_commanded"], 3);
    config_ok(&w["final_actual"], 3);
    assert_eq!(w["contacts"].as_array().unwrap().len(), 3);
    let steps = w["steps"].as_array().unwrap();
    assert_eq!(steps.len() as u64, w["configurations"].as_u64().unwrap());
    for st in steps {
        config_ok(&st["commanded"], 3);
        config_ok(&st["actual"], 3);
        assert_eq!(st["sensed"].as_array().unwrap().len(), 3);
    }
    assert_eq!(steps.last().unwrap()["actual"], w["final_actual"]);

    // Spatial wraps on the 4-section arm: three lifts by default, spread symmetrically.
    let out = ok_json(
        &["wrap", "--robot", "wrap-arm-4"],
        r#"{"object":{"kind":"teapot","size":[0.24,0.18,0.21]},"mode":"spatial"}"#,
    );
    let lifts: Vec<f64> = out["wraps"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w["lift"].as_f64().unwrap())
        .collect();
    assert_eq!(lifts.len(), 3);
    assert!((lifts[0] + lifts[2]).abs() < 1e-12 && lifts[1] == 0.0);
}

#[test]
fn wrap_refusals_name_the_problem() {
    let e = refused(
        &["wrap"],
        r#"{"object":{"kind":"bottle","diameter":-0.08,"height":0.24}}"#,
    );
    assert!(e.contains("positive"), "{e}");
    let e = refused(
        &["wrap"],
        r#"{"object":{"kind":"vase","size":[0.1,0.1,0.1]}}"#,
    );
    assert!(e.contains("object"), "{e}");
    let e = refused(
        &["wrap"],
        r#"{"object":{"kind":"box","size":[0.2,0.2,0.2]},"wraps":0}"#,
    );
    assert!(e.contains("wraps"), "{e}");
    let on_arm = r#"{"object":{"kind":"box","size":[0.2,0.2,0.2],"pose":{"translation":[0,0,0],"rotation":[[1,0,0],[0,1,0],[0,0,1]]}}}"#;
    let e = refused(&["wrap"], on_arm);
    assert!(e.contains("overlaps"), "{e}");
}

#[test]
fn classify_train_then_predict() {
    let tmp = TempDir::new("classify");
    let dir = tmp.path();
    let model = dir.join("model.json");
    let m = model.to_str().unwrap();
    let out = ok_json(
        &[
            "classify",
            "train",
            "--out",
            m,
            "--bottles",
            "4",
            "--boxes",
            "4",
            "--teapots",
            "3",
        ],
        "",
    );
    assert_eq!(out["examples"], serde_json::json!([4, 4, 3]));
    let p = ok_json(&["classify", "predict", "--model", m], BOTTLE);
    let class = p["class"].as_str().unwrap();
    assert!(["bottle", "box", "teapot"].contains(&class));
    let probs = p["probabilities"].as_object().unwrap();
    let sum: f64 = probs.values().map(|v| v.as_f64().unwrap()).sum();
    assert!((sum - 1.0).abs() < 1e-9);
    assert_eq!(probs.len(), 3);
    // The most probable class is the one reported.
    let best = probs
        .iter()
        .max_by(|a, b| a.1.as_f64().partial_cmp(&b.1.as_f64()).unwrap())
        .unwrap();
    assert_eq!(best.0, class);
    // A model trained on planar wraps refuses spatial requests; a broken model is refused.
    let e = refused(
        &["classify", "predict", "--model", m],
        r#"{"object":{"kind":"box","size":[0.2,0.2,0.2]},"mode":"spatial"}"#,
    );
    assert!(e.contains("Planar"), "{e}");
    std::fs::write(dir.join("bad.json"), "{\"mean\":[1]}").unwrap();
    let e = refused(
        &[
            "classify",
            "predict",
            "--model",
            dir.join("bad.json").to_str().unwrap(),
        ],
        BOTTLE,
    );
    assert!(e.contains("model"), "{e}");
}
