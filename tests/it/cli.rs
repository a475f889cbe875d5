//! The `cctk` contract: shapes of the JSON, agreement with the library, and refusals.

use cc_toolkit::kinematics::{ArcParams, Robot};
use serde_json::{Value, json};
use std::io::Write;
use std::process::{Command, Stdio};

/// Runs cctk with `args` and `stdin`; returns (status ok, stdout, stderr).
pub(crate) fn cctk(args: &[&str], stdin: &str) -> (bool, String, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_cctk"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("cctk runs");
    // cctk may refuse before reading stdin (a bad --robot): a broken pipe is fine then.
    let _ = child.stdin.take().unwrap().write_all(stdin.as_bytes());
    let out = child.wait_with_output().unwrap();
    (
        out.status.success(),
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}

pub(crate) fn ok_json(args: &[&str], stdin: &str) -> Value {
    let (ok, out, err) = cctk(args, stdin);
    assert!(ok, "cctk {args:?} failed: {err}");
    serde_json::from_str(&out).unwrap_or_else(|e| panic!("{e}: {out}"))
}

pub(crate) fn refused(args: &[&str], stdin: &str) -> String {
    let (ok, out, err) = cctk(args, stdin);
    assert!(!ok, "cctk {args:?} accepted {stdin}: {out}");
    assert!(out.is_empty(), "refusal printed to stdout: {out}");
    err
}

const ARM_CONFIG: &str = r#"[[{"s":0.14,"kappa":6.0,"phi":0.3},{"s":0.16,"kappa":0.0,"phi":0.0},{"s":0.12,"kappa":-7.5,"phi":2.8}]]"#;

#[test]
fn robot_json_is_accepted_back_as_a_robot_file() {
    for name in cc_toolkit::kinematics::PRESET_NAMES {
        let v = ok_json(&["robot", "--robot", name], "");
        for field in ["base", "sections"] {
            assert!(!v[field].is_null(), "{name}: no {field}");
        }
        let path = std::env::temp_dir().join(format!("cctk-{}-{name}.json", std::process::id()));
        std::fs::write(&path, v.to_string()).unwrap();
        let again = ok_json(&["robot", "--robot", path.to_str().unwrap()], "");
        assert_eq!(again, v);
        std::fs::remove_file(&path).unwrap();
    }
    // The default robot is the three-module arm.
    assert_eq!(ok_json(&["robot"], "")["name"], "origami-arm");
}

#[test]
fn fk_matches_the_library_and_the_contract() {
    let v = ok_json(&["fk"], ARM_CONFIG);
    let robot = Robot::origami_arm();
    let q: Vec<Vec<ArcParams>> = serde_json::from_str(ARM_CONFIG).unwrap();
    let fwd = robot.forward(&q[0]).unwrap();
    let r = &v[0];
    assert_eq!(r["frames"].as_array().unwrap().len(), 3);
    assert_eq!(r["tendon_lengths"].as_array().unwrap().len(), 3);
    let t = fwd.tip.translation.vector;
    for k in 0..3 {
        // serde_json prints the shortest representation that round-trips: bit-exact.
        assert_eq!(r["tip"]["translation"][k].as_f64().unwrap(), t[k]);
        assert_eq!(
            r["frames"][1]["translation"][k].as_f64().unwrap(),
            fwd.tip_plates[1].translation.vector[k]
        );
    }
    assert_eq!(
        r["tip"]["rotation"][0][2].as_f64().unwrap(),
        fwd.tip.rotation.matrix()[(0, 2)]
    );
    // config inverts fk's tendon lengths.
    let tendons = json!([r["tendon_lengths"]]).to_string();
    let c = ok_json(&["config"], &tendons);
    let back: Vec<Vec<ArcParams>> = serde_json::from_value(c).unwrap();
    let (dp, dr) =
        cc_toolkit::kinematics::math::pose_distance(&robot.tip_pose(&back[0]).unwrap(), &fwd.tip);
    assert!(dp < 1e-12 && dr < 1e-12);
    // Canonical output: kappa >= 0, phi = 0 on the straight section.
    assert!(back[0].iter().all(|a| a.curvature >= 0.0));
    assert_eq!(back[0][1].bend_direction, 0.0);
}

#[test]
fn jacobian_and_urdf_subcommands() {
    let j = ok_json(&["jacobian", "--wrt", "tendon"], ARM_CONFIG);
    assert_eq!(j[0]["rows"], 6);
    assert_eq!(j[0]["cols"], 9);
    assert_eq!(j[0]["matrix"].as_array().unwrap().len(), 6);
    let t = ok_json(&["jacobian", "--wrt", "arc", "--taylor", "10"], ARM_CONFIG);
    assert_eq!(t[0]["wrt"], "arc");

    let joints = ok_json(&["urdf-joints", "--links-per-section", "3"], ARM_CONFIG);
    let map = joints[0].as_object().unwrap();
    assert_eq!(map.len(), 3 * (2 + 4 + 3));
    assert!(map.contains_key("s2_chord0"));

    let path = std::env::temp_dir().join(format!("cctk-{}.urdf", std::process::id()));
    let s = ok_json(
        &[
            "export-urdf",
            "--links-per-section",
            "3",
            "-o",
            path.to_str().unwrap(),
        ],
        "",
    );
    assert_eq!(s["movable_joints"], 27);
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains("<mimic"));
    std::fs::remove_file(&path).unwrap();
}

#[test]
fn bad_input_is_refused_with_a_message_naming_it() {
    let e = refused(&["fk"], r#"[[{"s":0.1,"kappa":NaN,"phi":0}]]"#);
    assert!(e.contains("[0][0].kappa") || e.contains("[0][0]"), "{e}");
    let e = refused(
        &["fk", "--robot", "origami-gen2"],
        r#"[[{"s":0.1,"kappa":1}]]"#,
    );
    assert!(
        e.contains("missing field `phi`") && e.contains("[0][0]"),
        "{e}"
    );
    let e = refused(
        &["fk", "--robot", "origami-gen2"],
        r#"[[{"s":0.3,"kappa":1,"phi":0}]]"#,
    );
    assert!(
        e.contains("configuration 0") && e.contains("length_max"),
        "{e}"
    );
    let e = refused(&["fk"], r#"[[{"s":0.1,"kappa":1,"phi":0}]]"#);
    assert!(e.contains("3 sections") || e.contains("has 1"), "{e}");
    let e = refused(
        &["config", "--robot", "origami-gen2"],
        "[[[0.1, 0.1, -0.1]]]",
    );
    assert!(
        e.contains("tendon set 0") && e.contains("not positive"),
        "{e}"
    );
    let e = refused(
        &["config", "--robot", "origami-gen2"],
        "[[[0.20, 0.05, 0.05]]]",
    );
    assert!(e.contains("tendon set 0"), "{e}");
    let e = refused(&["fk", "--robot", "origami-gen3"], "[]");
    assert!(e.contains("origami-gen3") && e.contains("wrap-arm"), "{e}");
    let e = refused(&["urdf-joints", "--links-per-section", "0"], ARM_CONFIG);
    assert!(e.contains("at least 1"), "{e}");
    let e = refused(&["fk"], r#"{"s":1}"#);
    assert!(e.contains("array"), "{e}");
}

#[test]
fn help_documents_the_contract() {
    let (ok, out, _) = cctk(&["--help"], "");
    assert!(ok);
    for word in [
        "fk",
        "config",
        "export-urdf",
        "urdf-joints",
        "translation",
        "tendon_lengths",
    ] {
        assert!(out.contains(word), "--help lacks {word}");
    }
}

#[test]
fn ik_contract_and_refusals() {
    let robot = Robot::origami_arm();
    let truth = [
        ArcParams::new(0.12, 5.0, 0.3),
        ArcParams::new(0.15, 3.0, 2.0),
        ArcParams::new(0.10, 6.0, -1.0),
    ];
    let tip = robot.tip_pose(&truth).unwrap();
    let pose =
        serde_json::to_value(cc_toolkit::kinematics::pose_serde::PoseJson::from(&tip)).unwrap();
    let far =
        json!({"translation": [0.0, 0.0, 2.0], "rotation": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]});
    let request = json!({"targets": [pose, far]}).to_string();
    for method in ["dls", "pose-error", "min-curvature", "min-step"] {
        let v = ok_json(&["ik", "--method", method], &request);
        let ok = &v[0];
        assert_eq!(ok["status"], "converged", "{method}");
        for field in [
            "config",
            "tendon_lengths",
            "position_error",
            "orientation_error",
            "iterations",
            "solve_time_us",
        ] {
            assert!(!ok[field].is_null(), "{method}: no {field}");
        }
        // The reported configuration reproduces the target through forward kinematics.
        let q: Vec<ArcParams> = serde_json::from_value(ok["config"].clone()).unwrap();
        let (dp, dr) =
            cc_toolkit::kinematics::math::pose_distance(&robot.tip_pose(&q).unwrap(), &tip);
        assert!(dp < 1e-6 && dr < 1e-5, "{method}: {dp} {dr}");
        // Unreachable: never a false "converged".
        assert_ne!(v[1]["status"], "converged", "{method}");
        assert!(v[1]["position_error"].as_f64().unwrap() > 1.0);
    }
    let traj = ok_json(&["ik", "--trajectory", "--space", "arc"], &request);
    assert_eq!(traj.as_array().unwrap().len(), 2);
    // Independent targets on 1 and on 3 threads: the same answers, in input order (every
    // field but the wall-clock time).
    let many = json!({"targets": [pose.clone(), far.clone(), pose.clone(), far.clone(), pose]})
        .to_string();
    let strip = |mut v: serde_json::Value| {
        for r in v.as_array_mut().unwrap() {
            r.as_object_mut().unwrap().remove("solve_time_us");
        }
        v
    };
    let one = strip(ok_json(&["ik", "--threads", "1"], &many));
    let three = strip(ok_json(&["ik", "--threads", "3"], &many));
    assert_eq!(one, three);
    assert_eq!(one[0], one[2]);
    assert_eq!(one[0]["status"], "converged");
    assert_ne!(one[1]["status"], "converged");
    let e = refused(&["ik"], r#"{"targets":[{"translation":[0,0]}]}"#);
    assert!(
        e.contains("targets[0].translation") || e.contains("targets"),
        "{e}"
    );
    let e = refused(
        &["ik"],
        r#"{"targets":[{"translation":[0,0,0.3],"rotation":[[1,0,0],[0,1,0],[0,0,2]]}]}"#,
    );
    assert!(e.contains("targets[0]") && e.contains("rotation"), "{e}");
    let e = refused(&["ik"], r#"{"targets":[]}"#);
    assert!(e.contains("empty"), "{e}");
    let e = refused(
        &["ik"],
        r#"{"targets":[{"translation":[0,0,0.3]}],"position_only":true,"initial":[{"s":1,"kappa":0,"phi":0}]}"#,
    );
    assert!(e.contains("initial"), "{e}");
}

#[test]
fn grow_and_gait_contracts() {
    let request = r#"{"segments":[{"length":0.16,"curvature":4.9087,"direction":0},{"length":0.16,"curvature":4.9087,"direction":3.141592653589793},{"length":0.16,"curvature":4.9087,"direction":3.141592653589793}],"steps":20}"#;
    for method in ["full", "heuristic", "selective"] {
        let v = ok_json(&["grow", "--method", method], request);
        let steps = v["steps"].as_array().unwrap();
        assert_eq!(steps.len(), 21, "{method}");
        for field in ["config", "tendon_lengths", "path_error", "tip_error"] {
            assert!(!steps[5][field].is_null(), "{method}: {field}");
        }
        for field in ["max_path_error", "max_tip_error", "solve_time_us_per_step"] {
            assert!(v[field].as_f64().is_some(), "{method}: {field}");
        }
        // The maximum is over the steps.
        let max = steps
            .iter()
            .map(|s| s["tip_error"].as_f64().unwrap())
            .fold(0.0, f64::max);
        assert_eq!(v["max_tip_error"].as_f64().unwrap(), max);
    }
    // A wall in the way is refused, naming the step and the obstacle.
    let blocked = r#"{"segments":[{"length":0.45,"curvature":0,"direction":0}],"steps":10,
        "obstacles":[{"name":"plate","pose":{"translation":[0,0,0.35],"rotation":[[1,0,0],[0,1,0],[0,0,1]]},"shape":{"kind":"box","half_extents":[0.2,0.2,0.005]}}]}"#;
    let e = refused(&["grow", "--method", "heuristic"], blocked);
    assert!(e.contains("step") && e.contains("plate"), "{e}");
    let e = refused(&["grow"], r#"{"segments":[{"length":0.1,"curvature":1}]}"#);
    assert!(e.contains("direction"), "{e}");
    let g = ok_json(
        &[
            "gait",
            "--kind",
            "serpentine",
            "--modules",
            "3",
            "--duration",
            "1",
            "--rate",
            "5",
        ],
        "",
    );
    assert_eq!(g.as_array().unwrap().len(), 6);
    assert_eq!(g[0]["config"].as_array().unwrap().len(), 3);
}
