//! `cctk hw …` and `cctk scalability`: the JSON contracts of issue 7 and refusals.

use crate::cli::{cctk, ok_json, refused};

#[test]
fn sim_step_reports_every_parameter() {
    let svg = std::env::temp_dir().join(format!("cctk-step-{}.svg", std::process::id()));
    let v = ok_json(
        &[
            "hw",
            "sim-step",
            "--robot",
            "origami-gen1",
            "--plot",
            svg.to_str().unwrap(),
        ],
        "",
    );
    for lp in ["open_loop", "closed_loop"] {
        for p in ["s", "phi", "kappa", "theta"] {
            let m = &v[lp][p];
            for f in ["rise_time_s", "overshoot", "settling_time_s"] {
                assert!(m[f].is_number(), "{lp}.{p}.{f}: {m}");
            }
            assert!(m["overshoot"].as_f64().unwrap() < 0.02, "{lp}.{p}: {m}");
        }
    }
    // The gen-1 step is the dissertation's s = 4.5 cm.
    assert!((v["target"]["s"].as_f64().unwrap() - 0.045).abs() < 1e-12);
    assert_eq!(v["dissertation"]["rise_time_s"], 0.5);
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg") && text.contains("bending angle"));
    std::fs::remove_file(&svg).unwrap();
    // The default robot (origami-arm) steps its first gen-2 module.
    let d = ok_json(&["hw", "sim-step"], "");
    assert!(d["target"]["s"].as_f64().unwrap() > 0.08);
}

#[test]
fn circle_prints_the_printed_circle_errors_in_metres() {
    let v = ok_json(
        &["hw", "circle", "--robot", "origami-gen1", "--period", "6"],
        "",
    );
    for lp in ["open_loop", "closed_loop"] {
        for f in [
            "max_horizontal_m",
            "rms_horizontal_m",
            "max_vertical_m",
            "rms_vertical_m",
        ] {
            let x = v[lp][f].as_f64().unwrap();
            assert!(x > 0.0 && x < 0.01, "{lp}.{f} = {x}");
            assert!(v["dissertation"][lp][f].is_number());
        }
        assert!(v[lp]["rms_horizontal_m"].as_f64() <= v[lp]["max_horizontal_m"].as_f64());
    }
    assert_eq!(v["dissertation"]["open_loop"]["max_horizontal_m"], 0.001237);
    refused(&["hw", "circle", "--period", "-1"], "");
    // Simulation settings from a file: a plant equal to the model leaves open loop only
    // the tracking lag, far below the default plant's millimetre of vertical error.
    let path = std::env::temp_dir().join(format!("cctk-sim-{}.json", std::process::id()));
    std::fs::write(
        &path,
        r#"{"plant_radius_scale":1.0,"zero_offset":0.0,"slack":0.0,"cable_stiffness":1e12}"#,
    )
    .unwrap();
    let ideal = ok_json(
        &[
            "hw",
            "circle",
            "--robot",
            "origami-gen1",
            "--period",
            "6",
            "--sim",
            path.to_str().unwrap(),
        ],
        "",
    );
    let rms_v = |x: &serde_json::Value| x["open_loop"]["rms_vertical_m"].as_f64().unwrap();
    assert!(rms_v(&ideal) < 0.2 * rms_v(&v), "{ideal} vs {v}");
    std::fs::write(&path, r#"{"dt": 1}"#).unwrap();
    assert!(refused(&["hw", "circle", "--sim", path.to_str().unwrap()], "").contains("dt"));
    std::fs::remove_file(&path).unwrap();
}

#[test]
fn soak_accounts_for_every_command() {
    let v = ok_json(
        &[
            "hw",
            "soak",
            "--robot",
            "origami-arm",
            "--faults",
            "0.05",
            "--seed",
            "4",
            "--commands",
            "600",
        ],
        "",
    );
    assert_eq!(v["commands"], 600);
    let (a, f) = (
        v["acknowledged"].as_u64().unwrap(),
        v["failed_reported"].as_u64().unwrap(),
    );
    assert_eq!(a + f, 600);
    assert_eq!(v["lost"], 0);
    assert_eq!(v["duplicated"], 0);
    assert_eq!(v["safe_state"], true);
    assert_eq!(v["safe_state_verified"], true);
    // Same seed, same run.
    let again = ok_json(
        &[
            "hw",
            "soak",
            "--faults",
            "0.05",
            "--seed",
            "4",
            "--commands",
            "600",
        ],
        "",
    );
    assert_eq!(again, v);
    let e = refused(&["hw", "soak", "--faults", "1.5"], "");
    assert!(e.contains("transfer_rate"), "{e}");
}

#[test]
fn scalability_json_and_table() {
    let v = ok_json(&["scalability", "--robot", "origami-gen1"], "");
    for row in [
        "axial",
        "transverse_passive",
        "transverse_actuated",
        "torsion",
        "motor_torque",
        "bus_addresses",
        "interconnect_current",
    ] {
        assert!(v[row]["modules"].is_u64(), "{row}");
        assert!(
            v["dissertation"][row]["modules"].is_u64(),
            "dissertation {row}"
        );
    }
    assert!(v["transverse_actuated"]["extra_payload_kg"].is_number());
    assert_eq!(v["motor_torque"]["modules"], 70);
    assert_eq!(v["bus_addresses"]["modules"], 112);
    assert_eq!(v["dissertation"]["bus_addresses"]["modules"], 128);
    assert_eq!(v["dissertation"]["torsion"]["modules"], 5);
    assert!((v["battery_minutes"].as_f64().unwrap() - 42.51).abs() < 0.01);
    let (ok, out, _) = cctk(&["scalability", "--robot", "origami-gen1", "--table"], "");
    assert!(
        ok && out.contains("Torsional loading") && out.contains("42.5 min"),
        "{out}"
    );
    // Hardware from a file, validated.
    let path = std::env::temp_dir().join(format!("cctk-hw-{}.json", std::process::id()));
    std::fs::write(&path, r#"{"mass": 0.055}"#).unwrap();
    let light = ok_json(
        &[
            "scalability",
            "--robot",
            "origami-gen1",
            "--hardware",
            path.to_str().unwrap(),
        ],
        "",
    );
    assert_eq!(light["motor_torque"]["modules"], 140);
    std::fs::write(&path, r#"{"mass": -1}"#).unwrap();
    assert!(refused(&["scalability", "--hardware", path.to_str().unwrap()], "").contains("mass"));
    std::fs::write(&path, r#"{"mas": 1}"#).unwrap();
    assert!(refused(&["scalability", "--hardware", path.to_str().unwrap()], "").contains("mas"));
    std::fs::remove_file(&path).unwrap();
}

#[test]
fn scan_lists_the_simulated_modules() {
    let v = ok_json(&["hw", "scan"], "");
    assert_eq!(v["bus"], "simulated");
    let m = v["modules"].as_array().unwrap();
    assert_eq!(m.len(), 3);
    assert_eq!(m[0]["address"], 16);
    assert_eq!(m[0]["tendons"], 3);
    let one = ok_json(&["hw", "scan", "--robot", "origami-gen1"], "");
    assert_eq!(one["modules"][0]["generation"], 1);
    refused(&["hw", "scan", "--device", "/dev/i2c-does-not-exist"], "");
}

/// The module hardware is an explicit choice: `--hardware` names a preset or a file; without
/// it the `--robot` preset decides, and a robot read from a file gets the second generation
/// whatever name its description carries.
#[test]
fn hardware_is_chosen_explicitly_not_by_robot_name() {
    let gen1 = ok_json(&["hw", "scan", "--hardware", "origami-gen1"], "");
    let m = gen1["modules"].as_array().unwrap();
    assert_eq!(m.len(), 3);
    assert!(m.iter().all(|x| x["generation"] == 1), "{gen1}");
    // A description file whose robot is named "origami-gen1".
    let (ok, text, _) = cctk(&["robot", "--robot", "origami-gen1"], "");
    assert!(ok && text.contains("origami-gen1"), "{text}");
    let path = std::env::temp_dir().join(format!("cctk-robot-{}.json", std::process::id()));
    std::fs::write(&path, &text).unwrap();
    let file = path.to_str().unwrap();
    let v = ok_json(&["hw", "scan", "--robot", file], "");
    assert_eq!(v["modules"][0]["generation"], 2, "{v}");
    let v = ok_json(
        &["hw", "scan", "--robot", file, "--hardware", "origami-gen1"],
        "",
    );
    assert_eq!(v["modules"][0]["generation"], 1, "{v}");
    // Scalability of the gen-1 geometry with gen-2 hardware: 261.25 N/m against 0.135 kg
    // carries one module within 1 cm (1.32 N / 261.25 N/m = 5.1 mm), where gen 1 carries six.
    let s = ok_json(
        &[
            "scalability",
            "--robot",
            "origami-gen1",
            "--hardware",
            "origami-gen2",
        ],
        "",
    );
    assert_eq!(s["axial"]["modules"], 1, "{s}");
    assert_eq!(s["hardware"]["generation"], 2);
    std::fs::remove_file(&path).unwrap();
    // A name that is neither a preset nor a readable file is refused.
    let e = refused(&["scalability", "--hardware", "origami-gen3"], "");
    assert!(e.contains("origami-gen3"), "{e}");
}
