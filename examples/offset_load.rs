//! Chapter 2's argument in numbers: how far a module twists under an offset load with the
//! origami body's torsional stiffness (Table 3.1, 0.448 N m/deg), and with a soft body 73 times
//! weaker in torsion (the silicone actuator of section 3.2, Fig. 3.4(c)).
//!
//! A gen-2 module, and the three-module arm, stick out horizontally (base rotated so that the
//! backbone runs along world `+x`), held straight by their tendons; a 0.2 kg object hangs on
//! a 5 cm lever beside the tool frame (a gripper holding it off-axis), so its weight twists the
//! body about its axis. The twist is `∫ u_z dσ` of the Cosserat solution, beside the reduced
//! model's report and the linear estimate `m g d L / GJ`; the load point's displacement due to
//! the twist is measured against the same robot made rigid in torsion. The straight-body
//! estimate ignores the droop, which for the arm turns part of the offset load's moment away
//! from the local tangent.
//!
//! Run with `cargo run --release --example offset_load`.

use anyhow::{Context, ensure};
use cc_toolkit::kinematics::nalgebra::{Rotation3, Translation3};
use cc_toolkit::kinematics::{ExpCoords, Pose, Real, Vec3};
use cc_toolkit::mechanics::{
    ArcSettings, CosseratSettings, ElasticRobot, LoadCase, PointMass, solve_arcs, solve_cosserat,
    unloaded_tensions,
};

const MASS: Real = 0.2;
const LEVER: Real = 0.05;
/// Section 3.2: "about 73 times higher torsional stiffness in the origami module compared to
/// the silicone counterpart".
const SILICONE_FACTOR: Real = 73.0;

/// The robot horizontal, its torsional stiffness scaled by `factor`.
fn horizontal(robot: &ElasticRobot, factor: Real) -> anyhow::Result<ElasticRobot> {
    let mut d = robot.description().clone();
    for s in &mut d.sections {
        s.stiffness.torsion *= factor;
    }
    d.base = Pose::from_parts(
        Translation3::identity(),
        Rotation3::from_axis_angle(&Vec3::y_axis(), std::f64::consts::FRAC_PI_2),
    );
    Ok(ElasticRobot::new(d)?)
}

struct Row {
    gj: Real,
    twist: Real,
    reduced_twist: Real,
    linear: Real,
    moved: Real,
}

fn twist_case(robot: &ElasticRobot, factor: Real) -> anyhow::Result<Row> {
    let r = horizontal(robot, factor)?;
    let rigid = horizontal(robot, factor * 1e6)?;
    // Tensions that hold every module straight at 14 cm without load.
    let straight: Vec<ExpCoords> = (0..r.section_count())
        .map(|_| ExpCoords::new(0.14, 0.0, 0.0))
        .collect();
    let t = unloaded_tensions(&r, &straight)?.context("tensions")?;
    let load = PointMass {
        offset: Vec3::new(0.0, LEVER, 0.0),
        ..PointMass::at_tip(MASS)
    };
    let loads = LoadCase::tensions(&t)
        .with_gravity(LoadCase::earth_gravity())
        .with_mass(load);
    let settings = CosseratSettings::default();
    let sol = solve_cosserat(&r, &loads, &settings, None)?;
    let stiff = solve_cosserat(&rigid, &loads, &settings, None)?;
    ensure!(
        sol.converged() && stiff.converged(),
        "{:?} {:?}",
        sol.status,
        stiff.status
    );
    // Twist: ∫ u_z dσ by Simpson over 64 panels per section.
    let per = 64;
    let pts = sol.sample(&r, &loads, per)?;
    let mut twist = 0.0;
    for (i, sec) in r.sections().iter().enumerate() {
        let h = sec.length / per as Real;
        for k in 0..=per {
            let w = if k == 0 || k == per {
                1.0
            } else if k % 2 == 1 {
                4.0
            } else {
                2.0
            };
            twist += w * h / 3.0 * pts[i * (per + 1) + k].curvature.z;
        }
    }
    let point =
        |pose: &Pose| pose * cc_toolkit::kinematics::Point::from(Vec3::new(0.0, LEVER, 0.0));
    let moved = (point(&sol.tip) - point(&stiff.tip)).norm();
    let reduced = solve_arcs(&r, &loads, &ArcSettings::default(), None)?;
    ensure!(reduced.converged());
    let gj = r.sections()[0].stiffness.torsion;
    let length: Real = r.sections().iter().map(|s| s.length).sum();
    Ok(Row {
        gj,
        twist,
        reduced_twist: reduced.twist.iter().sum(),
        linear: MASS * 9.80665 * LEVER * length / gj,
        moved,
    })
}

fn main() -> anyhow::Result<()> {
    println!(
        "{MASS} kg on a {} cm lever beside the tool frame, body horizontal, gravity down",
        LEVER * 100.0
    );
    println!(
        "| robot | body | GJ [N m²] | twist, Cosserat [deg] | reduced model [deg] | m g d L / GJ, straight level body [deg] | load point moved by the twist [mm] |"
    );
    println!("| --- | --- | --- | --- | --- | --- | --- |");
    let mut rows = Vec::new();
    for (name, robot) in [
        ("one module", ElasticRobot::origami_gen2()),
        ("three-module arm", ElasticRobot::origami_arm()),
    ] {
        for (body, factor) in [("origami", 1.0), ("silicone-soft", 1.0 / SILICONE_FACTOR)] {
            let row = twist_case(&robot, factor)?;
            println!(
                "| {name} | {body} | {:.4} | {:.3} | {:.3} | {:.3} | {:.2} |",
                row.gj,
                row.twist.abs().to_degrees(),
                row.reduced_twist.abs().to_degrees(),
                row.linear.to_degrees(),
                row.moved * 1e3
            );
            rows.push(row);
        }
    }
    for pair in rows.chunks(2) {
        let (origami, soft) = (&pair[0], &pair[1]);
        // Twist scales with 1/GJ while it is small; at the soft body's 10–20° the lever turns
        // with it and relieves part of the torque, so the ratio falls below 73.
        let ratio = soft.twist / origami.twist;
        ensure!(
            ratio > 40.0 && ratio < SILICONE_FACTOR * 1.05,
            "twist ratio {ratio}"
        );
        // The reduced model's report integrates the same torsional moment on its arcs, without
        // letting the body twist: within a few per cent while the twist is small.
        ensure!((origami.reduced_twist / origami.twist - 1.0).abs() < 0.05);
        ensure!(origami.twist.abs().to_degrees() < 1.0 && soft.twist.abs().to_degrees() > 10.0);
        ensure!(soft.moved > 20.0 * origami.moved);
        println!(
            "the soft body twists {:.0}× more ({:.1}° vs {:.2}°) and lets the load point move {:.1} mm instead of {:.2} mm",
            ratio,
            soft.twist.abs().to_degrees(),
            origami.twist.abs().to_degrees(),
            soft.moved * 1e3,
            origami.moved * 1e3
        );
    }
    Ok(())
}
