//! Robot descriptions: presets, JSON/TOML round trips, and errors that name the field.

use cc_kinematics::{DescriptionError, PRESET_NAMES, Robot, Routing};

#[test]
fn presets_round_trip_through_json_and_toml() {
    for name in PRESET_NAMES {
        let robot = Robot::preset(name).unwrap();
        assert_eq!(robot.name(), Some(name));
        let json = robot.to_json_string();
        assert_eq!(
            Robot::from_json_str(&json).unwrap(),
            robot,
            "{name} via JSON"
        );
        let toml = robot.to_toml_string().unwrap();
        assert_eq!(
            Robot::from_toml_str(&toml).unwrap(),
            robot,
            "{name} via TOML"
        );
    }
}

#[test]
fn json_has_the_documented_contract_fields() {
    let v: serde_json::Value =
        serde_json::from_str(&Robot::origami_arm().to_json_string()).unwrap();
    assert!(v["base"]["translation"].is_array());
    assert_eq!(v["base"]["rotation"][1][1], 1.0);
    let s = &v["sections"][0];
    for field in [
        "tendon_radius",
        "tendon_angles",
        "routing",
        "length_min",
        "length_max",
        "bend_max",
        "connector",
    ] {
        assert!(!s[field].is_null(), "missing {field}");
    }
    assert_eq!(s["routing"]["kind"], "disks");
    assert_eq!(s["routing"]["count"], 1);
    assert_eq!(s["connector"]["translation"][2], 0.01);
    assert_eq!(v["sections"].as_array().unwrap().len(), 3);
}

#[test]
fn presets_follow_the_dissertation_tables() {
    let g1 = &Robot::origami_gen1().sections()[0].clone();
    let g2 = &Robot::origami_gen2().sections()[0].clone();
    // Eq. 2.2 at (l_max, l_min, l_min): θ_max = 2 (L_max − L_min) / 3r, the derivation of r.
    for (s, deg) in [(g1, 38.2_f64), (g2, 95.5)] {
        let theta = 2.0 * (s.length_max - s.length_min) / (3.0 * s.tendon_radius);
        assert!(
            (theta.to_degrees() - deg).abs() < 0.2,
            "{} vs {deg}",
            theta.to_degrees()
        );
        assert_eq!(s.routing, Routing::Disks { count: 1 });
    }
    assert_eq!((g1.length_min, g1.length_max), (0.030, 0.065));
    assert_eq!((g2.length_min, g2.length_max), (0.080, 0.180));
    let w = &Robot::wrap_arm().sections()[0].clone();
    assert_eq!(
        (w.length_min, w.length_max, w.curvature_max),
        (0.085, 0.145, Some(10.69))
    );
    assert_eq!(Robot::default(), Robot::origami_arm());
    assert_eq!(Robot::wrap_arm().section_count(), 3);
}

fn field_of(e: DescriptionError) -> String {
    match e {
        DescriptionError::Parse { field, message, .. } => {
            format!("{} | {message}", field.unwrap_or_default())
        }
        DescriptionError::Invalid { field, reason } => format!("{field} | {reason}"),
        other => other.to_string(),
    }
}

#[test]
fn errors_name_the_field() {
    let good = Robot::origami_arm().to_json_string();
    let mut v: serde_json::Value = serde_json::from_str(&good).unwrap();

    let mut missing = v.clone();
    missing["sections"][1]
        .as_object_mut()
        .unwrap()
        .remove("length_min");
    let e = field_of(Robot::from_json_str(&missing.to_string()).unwrap_err());
    assert!(
        e.starts_with("sections[1]") && e.contains("length_min"),
        "{e}"
    );

    let mut negative = v.clone();
    negative["sections"][2]["length_max"] = serde_json::json!(-0.1);
    let e = field_of(Robot::from_json_str(&negative.to_string()).unwrap_err());
    assert!(e.starts_with("sections[2].length_max"), "{e}");

    let mut swapped = v.clone();
    swapped["sections"][0]["length_min"] = serde_json::json!(0.2);
    let e = field_of(Robot::from_json_str(&swapped.to_string()).unwrap_err());
    assert!(
        e.starts_with("sections[0].length_max") && e.contains("below length_min"),
        "{e}"
    );

    let mut skewed = v.clone();
    skewed["sections"][0]["connector"]["rotation"][0][1] = serde_json::json!(0.5);
    let e = field_of(Robot::from_json_str(&skewed.to_string()).unwrap_err());
    assert!(
        e.starts_with("sections[0].connector") && e.contains("not a rotation"),
        "{e}"
    );

    let mut typo = v.clone();
    typo["sections"][0]["bend_maximum"] = serde_json::json!(1.0);
    let e = field_of(Robot::from_json_str(&typo.to_string()).unwrap_err());
    assert!(e.contains("unknown field `bend_maximum`"), "{e}");

    let mut same_angles = v.clone();
    same_angles["sections"][0]["tendon_angles"] = serde_json::json!([0.0, 0.0, 2.0]);
    let e = field_of(Robot::from_json_str(&same_angles.to_string()).unwrap_err());
    assert!(
        e.starts_with("sections[0].tendon_angles") && e.contains("coincide"),
        "{e}"
    );

    let mut too_bent = v.clone();
    too_bent["sections"][0]["bend_max"] = serde_json::json!(3.0);
    let e = field_of(Robot::from_json_str(&too_bent.to_string()).unwrap_err());
    assert!(e.starts_with("sections[0].bend_max"), "{e}");

    let mut routing = v.clone();
    routing["sections"][0]["routing"] = serde_json::json!({"kind": "spiral"});
    let e = field_of(Robot::from_json_str(&routing.to_string()).unwrap_err());
    assert!(e.starts_with("sections[0].routing"), "{e}");

    v["sections"] = serde_json::json!([]);
    let e = field_of(Robot::from_json_str(&v.to_string()).unwrap_err());
    assert!(e.starts_with("sections |"), "{e}");

    let e = Robot::from_json_str("{not json").unwrap_err().to_string();
    assert!(e.contains("JSON"), "{e}");
}

#[test]
fn toml_nan_is_refused_by_name() {
    let toml = Robot::origami_gen2().to_toml_string().unwrap();
    let bad = toml.replace("tendon_radius = 0.04", "tendon_radius = nan");
    assert_ne!(bad, toml);
    let e = field_of(Robot::from_toml_str(&bad).unwrap_err());
    assert!(
        e.starts_with("sections[0].tendon_radius") && e.contains("finite"),
        "{e}"
    );
}

#[test]
fn unknown_presets_and_missing_files_are_reported() {
    let e = Robot::from_preset_or_file("origami-gen3")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("origami-gen3") && e.contains("origami-arm"),
        "{e}"
    );
    let e = Robot::from_preset_or_file("/nonexistent/robot.json").unwrap_err();
    assert!(matches!(e, DescriptionError::Io { .. }), "{e}");
    let dir = std::env::temp_dir().join(format!("cc-kin-desc-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("arm.toml");
    std::fs::write(&path, Robot::wrap_arm().to_toml_string().unwrap()).unwrap();
    assert_eq!(
        Robot::from_preset_or_file(path.to_str().unwrap()).unwrap(),
        Robot::wrap_arm()
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
