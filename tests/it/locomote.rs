//! `cctk locomote`: the JSON contract (no null, finite numbers), agreement with the library,
//! and refusals naming the option.

use crate::cli::{ok_json, refused};
use cc_toolkit::planning::locomotion::{LocomotionSettings, SnakeBody, simulate};
use serde_json::Value;

fn finite_numbers(v: &Value) -> bool {
    match v {
        Value::Null => false,
        Value::Number(n) => n.as_f64().is_some_and(f64::is_finite),
        Value::Array(a) => a.iter().all(finite_numbers),
        Value::Object(o) => o.values().all(finite_numbers),
        _ => true,
    }
}

#[test]
fn cctk_locomote_prints_the_contract() {
    let v = ok_json(&["locomote", "--gait", "serpentine", "--duration", "2"], "");
    assert!(finite_numbers(&v), "{v}");
    let com = v["com"].as_array().unwrap();
    assert_eq!(com.len(), 201);
    assert_eq!(com[200][0].as_f64().unwrap(), 2.0);
    assert_eq!(v["heading"].as_array().unwrap().len(), 201);
    for key in ["speed_m_s", "body_lengths_per_s", "solve_time_us_per_step"] {
        assert!(v[key].as_f64().unwrap() > 0.0, "{key}: {v}");
    }
    assert!(v["limited_by_motors"].is_boolean());
    // The library's answer for the same gait and settings.
    let lib = simulate(
        &SnakeBody::orisnake(),
        &cc_toolkit::planning::GaitParams::serpentine(),
        &LocomotionSettings {
            duration: 2.0,
            ..LocomotionSettings::default()
        },
    )
    .unwrap();
    assert_eq!(v["speed_m_s"].as_f64().unwrap(), lib.speed);

    let s = ok_json(
        &[
            "locomote",
            "--gait",
            "sidewinding",
            "--sweep",
            "--duration",
            "1",
            "--rate-hz",
            "20",
        ],
        "",
    );
    assert!(finite_numbers(&s), "{s}");
    let rows = s["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 12);
    let top = rows
        .iter()
        .map(|r| r["speed_m_s"].as_f64().unwrap())
        .fold(f64::MIN, f64::max);
    assert_eq!(s["best"]["speed_m_s"].as_f64().unwrap(), top);
    for key in ["beta", "alpha", "omega"] {
        assert!(s["best"][key].is_number(), "{key}");
    }
}

#[test]
fn cctk_locomote_refuses_bad_options_by_name() {
    let e = refused(&["locomote", "--gait", "serpentine", "--duration=-1"], "");
    assert!(e.contains("duration"), "{e}");
    let e = refused(&["locomote", "--gait", "serpentine", "--beta", "NaN"], "");
    assert!(e.contains("beta") || e.contains("bend"), "{e}");
    let e = refused(
        &["locomote", "--gait", "serpentine", "--sweep", "--beta", "1"],
        "",
    );
    assert!(e.contains("--beta"), "{e}");
    let e = refused(
        &[
            "locomote",
            "--gait",
            "sidewinding",
            "--sweep",
            "--omega",
            "1",
        ],
        "",
    );
    assert!(e.contains("--omega"), "{e}");
    let e = refused(
        &[
            "locomote",
            "--gait",
            "serpentine",
            "--body",
            "/nonexistent/body.json",
        ],
        "",
    );
    assert!(e.contains("--body"), "{e}");
}
