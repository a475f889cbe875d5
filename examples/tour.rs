//! A tour of cc-toolkit on the default robot (`origami-arm`: three second-generation
//! origami modules): forward kinematics, tendon lengths, the tendon-space Jacobian, inverse
//! kinematics back to the same pose, grow-to-shape along the inverted S, a snake gait, a
//! URDF export, and a picture of the backbone.
//!
//! Run with `cargo run --release --example tour`. Files go to `target/tour/`.

use anyhow::{Context, ensure};
use cc_toolkit::kinematics::math::pose_distance;
use cc_toolkit::prelude::*;
use std::path::PathBuf;

fn main() -> anyhow::Result<()> {
    let robot = Robot::default();
    let out_dir =
        PathBuf::from(std::env::var("CARGO_TARGET_DIR").unwrap_or_else(|_| "target".into()))
            .join("tour");
    std::fs::create_dir_all(&out_dir).with_context(|| format!("creating {}", out_dir.display()))?;

    // A pick-and-place-like pose: base bends out, middle straight, tip bends back.
    let q = [
        ArcParams::new(0.14, 6.0, 0.0),
        ArcParams::straight(0.16),
        ArcParams::new(0.12, 7.5, std::f64::consts::PI),
    ];
    robot.check_limits(&q)?;
    println!(
        "robot: {} ({} sections, SI units)",
        robot.name().unwrap_or("?"),
        robot.section_count()
    );

    println!("\n== forward kinematics (world frame, m) ==");
    let fwd = robot.forward(&q)?;
    for (i, p) in fwd.tip_plates.iter().enumerate() {
        let t = p.translation.vector;
        println!(
            "section {i} tip plate: [{:+.5}, {:+.5}, {:+.5}]",
            t.x, t.y, t.z
        );
    }
    let tip = fwd.tip;
    let t = tip.translation.vector;
    println!(
        "robot tip:            [{:+.5}, {:+.5}, {:+.5}]",
        t.x, t.y, t.z
    );
    let (roll, pitch, yaw) = tip.rotation.euler_angles();
    println!("tip rpy [rad]:        [{roll:+.5}, {pitch:+.5}, {yaw:+.5}]");

    println!("\n== tendon lengths (m) ==");
    let tendons = robot.tendon_lengths(&q)?;
    for (i, l) in tendons.iter().enumerate() {
        println!(
            "section {i}: l1 = {:.6}, l2 = {:.6}, l3 = {:.6}",
            l[0], l[1], l[2]
        );
    }
    let back = robot.check_tendons(&tendons)?;
    let (dp, dr) = pose_distance(&robot.tip_pose(&back)?, &tip);
    println!("round trip tendons -> arcs -> tip: {dp:.1e} m, {dr:.1e} rad");
    ensure!(dp < 1e-12 && dr < 1e-12, "tendon round trip drifted");

    println!("\n== tendon-space Jacobian, 6 x 9 (rows vx vy vz wx wy wz; m/m, rad/m) ==");
    let j = robot.jacobian(&q, Coordinates::Tendon)?;
    for r in 0..6 {
        let row: Vec<String> = (0..j.ncols())
            .map(|c| format!("{:+8.3}", j[(r, c)]))
            .collect();
        println!("{}", row.join(" "));
    }
    let sv = j.svd(false, false).singular_values;
    println!(
        "singular values: {:?}",
        sv.iter().map(|s| format!("{s:.3}")).collect::<Vec<_>>()
    );
    ensure!(sv.min() > 1e-3, "Jacobian lost rank");

    println!("\n== inverse kinematics (cold, from straight at mid length) ==");
    let target = cc_ik::IkTarget::pose(tip);
    for (name, method) in [
        (
            "damped least squares",
            cc_ik::Method::Dls(cc_ik::DlsSettings::default()),
        ),
        (
            "min step (Cost 3)",
            cc_ik::Method::Constrained(cc_ik::SqpSettings::default()),
        ),
    ] {
        let t0 = std::time::Instant::now();
        let sol = method.solve(&robot, &target, &robot.mid_straight(), None)?;
        let us = t0.elapsed().as_secs_f64() * 1e6;
        println!(
            "{name}: {:?} in {} iterations, {us:.0} µs; error {:.1e} m, {:.1e} rad",
            sol.status, sol.iterations, sol.position_error, sol.orientation_error
        );
        ensure!(sol.converged(), "{name} did not converge");
    }

    println!("\n== grow-to-shape: the inverted S, follow-the-leader ==");
    let segments: Vec<cc_planning::PathSegment> = [0.0, std::f64::consts::PI, std::f64::consts::PI]
        .iter()
        .map(|&d| cc_planning::PathSegment {
            length: 0.16,
            curvature: 4.9087,
            direction: d,
        })
        .collect();
    let path = cc_planning::DesiredPath::new(segments, &robot)?;
    for planner in [cc_planning::Planner::Heuristic, cc_planning::Planner::Full] {
        let settings = cc_planning::GrowSettings {
            planner,
            steps: 50,
            ..Default::default()
        };
        let plan = cc_planning::plan_growth(&robot, &path, &settings)?;
        println!(
            "{planner:?}: {} steps, max path error {:.2} mm, max tip error {:.2} mm, {:.1} µs/step (10 mm connectors included)",
            plan.steps.len(),
            plan.max_path_error * 1e3,
            plan.max_tip_error * 1e3,
            plan.solve_time_us_per_step
        );
    }

    println!("\n== sidewinding gait, 4 modules, first 0.5 s ==");
    let gait =
        cc_planning::gait_schedule(&robot, &cc_planning::GaitParams::sidewinding(), 4, 0.5, 4.0)?;
    for g in &gait {
        let phis: Vec<String> = g
            .config
            .iter()
            .map(|a| format!("{:+.2}", a.bend_direction))
            .collect();
        println!("t = {:.2} s: phi = [{}] rad", g.t, phis.join(", "));
    }

    println!("\n== URDF export ==");
    let k = 4;
    let urdf_path = out_dir.join("origami-arm.urdf");
    std::fs::write(&urdf_path, robot.to_urdf(k)?)?;
    let joints = robot.urdf_joint_values(&q, k)?;
    let bounds = robot.urdf_sagitta_bounds(k);
    println!(
        "{} ({} links per section, {} movable joints, backbone deviation <= {:.2} mm)",
        urdf_path.display(),
        k,
        joints.len(),
        bounds.iter().fold(0.0f64, |a, b| a.max(*b)) * 1e3
    );

    println!("\n== picture ==");
    let svg = out_dir.join("origami-arm.svg");
    let straight = robot.mid_straight().iter().map(|e| e.to_arc()).collect();
    let curl = vec![ArcParams::new(0.15, 5.0, 1.2); 3];
    cc_toolkit::plot::backbone_views(&robot, &[q.to_vec(), straight, curl], &svg, (1200, 420))?;
    println!("{}", svg.display());
    Ok(())
}
