//! `cctk statics`: the JSON contract through the binary, agreement with the library, closed
//! forms, the inverse solve, and refusals.

use crate::cli::{ok_json, refused};
use cc_toolkit::kinematics::Vec3;
use cc_toolkit::mechanics::{
    ArcSettings, CosseratSettings, ElasticRobot, LoadCase, PointWrench, solve_arcs, solve_cosserat,
};
use serde_json::Value;

/// The `tensions` groups of an `--inverse` output, flattened in tendon order.
fn printed_tensions(v: &Value) -> Vec<f64> {
    v["tensions"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|g| g.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()))
        .collect()
}

fn vec3(v: &Value) -> Vec3 {
    Vec3::new(
        v[0].as_f64().unwrap(),
        v[1].as_f64().unwrap(),
        v[2].as_f64().unwrap(),
    )
}

const BENCH_REQUEST: &str = r#"{"tensions":[[2.0,0.0,1.0],[0.0,1.5,0.0]],"gravity":[0,0,0],"tip_wrench":{"force":[0.1,0.1,-0.1],"moment":[0,0,0]}}"#;

fn bench_loads() -> LoadCase {
    LoadCase::tensions(&[2.0, 0.0, 1.0, 0.0, 1.5, 0.0]).with_wrench(PointWrench::at_tip(
        Vec3::new(0.1, 0.1, -0.1),
        Vec3::zeros(),
    ))
}

/// The printed tip is the library's (same settings, same arithmetic: to the 17 digits JSON
/// keeps), the shape has every documented field, and the compliance is the library's.
#[test]
fn robot_mode_prints_the_library_equilibrium() {
    let robot = ElasticRobot::tdcr_benchmark();
    let v = ok_json(&["statics", "--robot", "tdcr-benchmark"], BENCH_REQUEST);
    assert_eq!(v["status"], "converged");
    assert_eq!(v["model"], "cosserat");
    let sol = solve_cosserat(&robot, &bench_loads(), &CosseratSettings::default(), None).unwrap();
    let tip = vec3(&v["tip"]["translation"]);
    assert!((tip - sol.tip.translation.vector).norm() < 1e-15, "{tip}");
    let backbone = v["backbone"].as_array().unwrap();
    assert_eq!(backbone.len(), 22);
    assert!((vec3(&backbone[21]) - tip).norm() < 1e-12);
    assert_eq!(vec3(&backbone[0]), Vec3::zeros());
    assert_eq!(v["config"].as_array().unwrap().len(), 2);
    assert_eq!(v["tendon_lengths"].as_array().unwrap().len(), 6);
    assert!(v["residual"].as_f64().unwrap() <= 1e-9);
    assert!(v["iterations"].as_u64().is_some() && v["solve_time_us"].as_f64().unwrap() > 0.0);
    let c = sol.compliance(&robot, &bench_loads()).unwrap();
    let printed = &v["compliance"];
    for r in 0..6 {
        for k in 0..6 {
            assert_eq!(printed[r][k].as_f64().unwrap(), c[(r, k)]);
        }
    }
    assert!(v.get("twist").is_none());
}

#[test]
fn arc_model_prints_the_reduced_equilibrium() {
    let robot = ElasticRobot::tdcr_benchmark();
    let v = ok_json(
        &["statics", "--robot", "tdcr-benchmark", "--model", "arc"],
        BENCH_REQUEST,
    );
    assert_eq!(v["model"], "arc");
    assert_eq!(v["status"], "converged");
    let sol = solve_arcs(&robot, &bench_loads(), &ArcSettings::default(), None).unwrap();
    let tip = vec3(&v["tip"]["translation"]);
    assert!((tip - sol.tip.translation.vector).norm() < 1e-15);
    // The last backbone point is the last arc's end: the tip before the (zero) connector.
    let backbone = v["backbone"].as_array().unwrap();
    assert!((vec3(&backbone[21]) - tip).norm() < 1e-12);
    assert_eq!(v["twist"].as_array().unwrap().len(), 2);
    assert!(v.get("compliance").is_none());
}

/// A spring-steel cantilever (the SoRoSim rod) under a small lateral tip force: the tip
/// deflects by F L³ / (3 E I). The relative departures are the geometric nonlinearity, of
/// order (F L² / EI)² = (1e-4 · 0.36 / 0.0643)² ≈ 3e-7, and shear, F L / (κ G A) over
/// F L³ / 3EI ≈ 3 (r / L)² ≈ 5e-6. The integration adds nothing comparable: the curvature is
/// linear in s, so the linearised deflection is a cubic that RK4 integrates exactly, and the
/// rest is of the nonlinearity's order. 1e-4 covers the sum with room.
#[test]
fn passive_rod_mode_matches_the_small_deflection_cantilever() {
    let (l, r, e) = (0.6_f64, 0.8e-3_f64, 200e9_f64);
    let f = 1e-4;
    let req = format!(
        r#"{{"rod":{{"length":{l},"radius":{r},"youngs_modulus":{e},"poisson_ratio":0.33,"density":0}},
            "gravity":[0,0,0],"point_wrenches":[{{"s":{l},"force":[{f},0,0],"moment":[0,0,0]}}],
            "stations":[0.0,0.3,0.6]}}"#
    );
    let v = ok_json(&["statics"], &req);
    assert_eq!(v["status"], "converged");
    let ei = e * std::f64::consts::PI * r.powi(4) / 4.0;
    let expect = f * l.powi(3) / (3.0 * ei);
    let st = v["stations"].as_array().unwrap();
    assert_eq!(st.len(), 3);
    let x_tip = st[2]["position"][0].as_f64().unwrap();
    assert!(
        ((x_tip - expect) / expect).abs() < 1e-4,
        "{x_tip} vs {expect}"
    );
    // Mid-span: F s² (3L − s) / 6EI.
    let s = 0.3;
    let mid = f * s * s * (3.0 * l - s) / (6.0 * ei);
    let x_mid = st[1]["position"][0].as_f64().unwrap();
    assert!(((x_mid - mid) / mid).abs() < 1e-4, "{x_mid} vs {mid}");
    assert_eq!(vec3(&st[0]["position"]), Vec3::zeros());
    let tip = vec3(&v["tip"]["translation"]);
    assert!((tip - vec3(&st[2]["position"])).norm() < 1e-12);
    assert_eq!(v["compliance"].as_array().unwrap().len(), 6);
}

/// `--inverse` finds tensions for a pose reached by known tensions under a tip load: the
/// printed tip is within the solver's 1 µm of the target, and the printed tensions, solved
/// forward again by the library, put the tip there too.
#[test]
fn inverse_finds_tensions_for_a_reachable_target() {
    let robot = ElasticRobot::tdcr_benchmark();
    let loads = |t: &[f64]| {
        LoadCase::tensions(t).with_wrench(PointWrench::at_tip(
            Vec3::new(0.05, 0.0, -0.05),
            Vec3::zeros(),
        ))
    };
    let truth = [1.5, 0.0, 0.5, 0.8, 0.0, 0.0];
    let s = CosseratSettings::default();
    let target = solve_cosserat(&robot, &loads(&truth), &s, None)
        .unwrap()
        .tip;
    let p = target.translation.vector;
    let req = format!(
        r#"{{"target":{{"translation":[{},{},{}]}},"tip_wrench":{{"force":[0.05,0,-0.05]}}}}"#,
        p.x, p.y, p.z
    );
    let v = ok_json(&["statics", "--robot", "tdcr-benchmark", "--inverse"], &req);
    assert_eq!(v["status"], "converged", "{v}");
    assert!(v["position_error"].as_f64().unwrap() <= 1e-6);
    let tensions = printed_tensions(&v);
    assert!(tensions.iter().all(|&t| t >= 0.0));
    let back = solve_cosserat(&robot, &loads(&tensions), &s, None).unwrap();
    // Cold and warm solves differ by the integration error (≤ a few 1e-5 of 0.4 m).
    assert!((back.tip.translation.vector - p).norm() < 2e-5);
}

/// `--inverse --model arc`: the reduced model's tensions for a full pose it reached with
/// known tensions; printed tensions solved forward again by the library reach the target
/// within the solver's 1 µm / 1e-5 rad (the arc solves are converged to 1e-10 of their
/// elastic scale, far below).
#[test]
fn inverse_with_the_arc_model() {
    let robot = ElasticRobot::tdcr_benchmark();
    let truth = LoadCase::tensions(&[1.5, 0.0, 0.5, 0.8, 0.0, 0.3]);
    let s = ArcSettings::default();
    let target = solve_arcs(&robot, &truth, &s, None).unwrap().tip;
    let p = target.translation.vector;
    let r = target.rotation.matrix();
    let req = format!(
        r#"{{"target":{{"translation":[{},{},{}],"rotation":[[{},{},{}],[{},{},{}],[{},{},{}]]}}}}"#,
        p.x,
        p.y,
        p.z,
        r[(0, 0)],
        r[(0, 1)],
        r[(0, 2)],
        r[(1, 0)],
        r[(1, 1)],
        r[(1, 2)],
        r[(2, 0)],
        r[(2, 1)],
        r[(2, 2)]
    );
    let v = ok_json(
        &[
            "statics",
            "--robot",
            "tdcr-benchmark",
            "--inverse",
            "--model",
            "arc",
        ],
        &req,
    );
    assert_eq!(v["status"], "converged", "{v}");
    assert_eq!(v["model"], "arc");
    let tensions = printed_tensions(&v);
    let back = solve_arcs(&robot, &LoadCase::tensions(&tensions), &s, None).unwrap();
    let (dp, dr) = cc_toolkit::kinematics::math::pose_distance(&back.tip, &target);
    assert!(dp < 1e-6 + 1e-9 && dr < 1e-5 + 1e-9, "{dp} m {dr} rad");
}

/// A target the tendons cannot reach (behind the base) ends as not converged, with the
/// closest tip, and the tensions stay non-negative.
#[test]
fn inverse_reports_an_unreachable_target() {
    let v = ok_json(
        &["statics", "--robot", "tdcr-benchmark", "--inverse"],
        r#"{"target":{"translation":[0,0,-0.3]}}"#,
    );
    assert_ne!(v["status"], "converged");
    assert!(v["position_error"].as_f64().unwrap() > 0.1);
    for g in v["tensions"].as_array().unwrap() {
        for t in g.as_array().unwrap() {
            assert!(t.as_f64().unwrap() >= 0.0);
        }
    }
}

#[test]
fn bad_requests_are_refused_with_the_field_named() {
    let bench = ["statics", "--robot", "tdcr-benchmark"];
    let e = refused(&bench, r#"{"tensions":[[1,2,3]]}"#);
    assert!(e.contains("`tensions` has 1 groups"), "{e}");
    let e = refused(&bench, r#"{"tensions":[[1,2],[0,0,0]]}"#);
    assert!(e.contains("`tensions[0]`"), "{e}");
    let e = refused(&bench, r#"{"tensions":[[-1,0,0],[0,0,0]]}"#);
    assert!(e.contains("tension"), "{e}");
    let e = refused(
        &bench,
        r#"{"tensions":[[0,0,0],[0,0,0]],"tip_wrench":{"force":[1,"x",0]}}"#,
    );
    assert!(e.contains("tip_wrench.force"), "{e}");
    let e = refused(&bench, r#"{"tensions":[[0,0,0],[0,0,0]],"wrench":{}}"#);
    assert!(e.contains("wrench"), "{e}");
    let e = refused(
        &bench,
        r#"{"tensions":[[0,0,0],[0,0,0]],"section_wrenches":[{"section":5}]}"#,
    );
    assert!(e.contains("section_wrenches[0].section"), "{e}");
    let rod =
        r#"{"rod":{"length":0.6,"radius":0.0008,"youngs_modulus":2e11,"poisson_ratio":0.33}}"#;
    let e = refused(&bench, rod);
    assert!(e.contains("drop --robot"), "{e}");
    let e = refused(
        &["statics"],
        r#"{"rod":{"length":-0.6,"radius":0.0008,"youngs_modulus":2e11,"poisson_ratio":0.33}}"#,
    );
    assert!(e.contains("length"), "{e}");
    let e = refused(
        &["statics"],
        r#"{"rod":{"length":0.6,"radius":0.0008,"youngs_modulus":2e11,"poisson_ratio":0.33},"stations":[0.7]}"#,
    );
    assert!(e.contains("`stations[0]`"), "{e}");
    let e = refused(&["statics", "--robot", "no-such-robot"], BENCH_REQUEST);
    assert!(e.contains("no-such-robot"), "{e}");
    let e = refused(
        &["statics", "--model", "arc", "--inverse"],
        r#"{"target":{"translation":[0,0,NaN]}}"#,
    );
    assert!(e.contains("stdin") || e.contains("target"), "{e}");
}
