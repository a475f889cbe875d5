//! cc-hw on the simulated first-generation module and arm: the Fig. 2.10 step response and
//! the Table 2.4 circle, open and closed loop (Fig. 2.9), beside the dissertation's figures;
//! the Table 2.3 scalability limits; a soak run with random faults; the task-space loop of
//! section 3.4 through the I2C drivers. Writes `target/hw_sim/step.svg` and `circle.svg`.
//!
//! Run with `cargo run --release --example hw_sim`.

use anyhow::ensure;
use cc_hw::control::LoopKind;
use cc_hw::task::{TaskSpaceSettings, task_space_tracking};
use cc_hw::{FaultSettings, ModuleHardware, SimSettings, SoakSettings, soak};
use cc_toolkit::plot::hw::{circle_svg, step_response_svg};
use cc_toolkit::prelude::*;
use cc_toolkit::reproduce::module::{Rig, TABLE_2_4, scalability_report};
use std::path::PathBuf;

fn main() -> anyhow::Result<()> {
    let out_dir =
        PathBuf::from(std::env::var("CARGO_TARGET_DIR").unwrap_or_else(|_| "target".into()))
            .join("hw_sim");
    std::fs::create_dir_all(&out_dir)?;
    let sec = Section::origami_gen1();
    let hw = ModuleHardware::origami_gen1();
    let sim = SimSettings::default();
    let rig = Rig::new(&sec, &hw, &sim);

    // Fig. 2.10: step from straight at 6.5 cm to s = 4.5 cm, θ = 30°, φ = 90°.
    let open = rig.step_response(LoopKind::Open, 3.0)?;
    let closed = rig.step_response(LoopKind::Closed, 3.0)?;
    println!("Fig. 2.10 step (dissertation: rise 0.5 s, no overshoot, steady within 1 s)");
    println!(
        "| loop | parameter | rise [s] | overshoot [%] | settling (5 %) [s] | final − target |"
    );
    println!("| --- | --- | --- | --- | --- | --- |");
    for (name, r) in [("open", &open), ("closed", &closed)] {
        for (p, m) in [
            ("s [m]", r.s),
            ("phi [rad]", r.phi),
            ("kappa [1/m]", r.kappa),
            ("theta [rad]", r.theta),
        ] {
            println!(
                "| {name} | {p} | {:.2} | {:.2} | {:.2} | {:+.4} |",
                m.rise_time_s.unwrap_or(f64::NAN),
                100.0 * m.overshoot,
                m.settling_time_s.unwrap_or(f64::NAN),
                m.steady_state_error
            );
        }
    }
    for m in [
        open.s,
        open.kappa,
        open.theta,
        closed.s,
        closed.kappa,
        closed.theta,
    ] {
        let rise = m.rise_time_s.unwrap_or(f64::NAN);
        ensure!((0.2..0.7).contains(&rise), "rise time {rise} s");
        ensure!(m.overshoot < 0.02, "overshoot {}", m.overshoot);
    }
    ensure!(closed.kappa.steady_state_error.abs() < open.kappa.steady_state_error.abs());
    step_response_svg(&out_dir.join("step.svg"), &open, &closed)?;

    // Table 2.4: φ swept once round in 10 s at the step's s and κ.
    let co = rig.circle_tracking(LoopKind::Open, 10.0, 2.0)?;
    let cc = rig.circle_tracking(LoopKind::Closed, 10.0, 2.0)?;
    println!("\nTable 2.4 circle tracking [mm] (ours | dissertation)");
    println!("| | open loop | closed loop |");
    println!("| --- | --- | --- |");
    let rows = [
        (
            "max horizontal",
            co.max_horizontal_m,
            cc.max_horizontal_m,
            0,
        ),
        (
            "RMS horizontal",
            co.rms_horizontal_m,
            cc.rms_horizontal_m,
            1,
        ),
        ("max vertical", co.max_vertical_m, cc.max_vertical_m, 2),
        ("RMS vertical", co.rms_vertical_m, cc.rms_vertical_m, 3),
    ];
    for (name, o, c, k) in rows {
        println!(
            "| {name} | {:.3} \\| {:.3} | {:.3} \\| {:.3} |",
            o * 1e3,
            TABLE_2_4[0][k] * 1e3,
            c * 1e3,
            TABLE_2_4[1][k] * 1e3
        );
    }
    ensure!(cc.rms_vertical_m < co.rms_vertical_m && cc.rms_horizontal_m < co.rms_horizontal_m);
    circle_svg(&out_dir.join("circle.svg"), &co, &cc)?;

    // Table 2.3 and the battery example.
    let r = scalability_report(&sec, &hw)?;
    println!("\nTable 2.3 (first principles | dissertation)");
    println!(
        "axial {} | {}, transverse passive {} | {}, actuated {} (+{:.0} g) | {} (+{:.0} g), torsion {} ({:.1}°) | {} ({:.1}°), motor {} | {}, bus {} | {}, current {} | {}, battery {:.1} | {:.1} min",
        r.ours.axial.modules,
        r.dissertation.axial.modules,
        r.ours.transverse_passive.modules,
        r.dissertation.transverse_passive.modules,
        r.ours.transverse_actuated.modules,
        r.ours.transverse_actuated.extra_payload_kg * 1e3,
        r.dissertation.transverse_actuated.modules,
        r.dissertation.transverse_actuated.extra_payload_kg * 1e3,
        r.ours.torsion.modules,
        r.ours.torsion.twist_deg,
        r.dissertation.torsion.modules,
        r.dissertation.torsion.twist_deg,
        r.ours.motor_torque.modules,
        r.dissertation.motor_torque.modules,
        r.ours.bus_addresses.modules,
        r.dissertation.bus_addresses.modules,
        r.ours.interconnect_current.modules,
        r.dissertation.interconnect_current.modules,
        r.ours.battery_minutes,
        r.dissertation.battery_minutes
    );
    ensure!(r.ours.motor_torque.modules == 70 && r.ours.interconnect_current.modules == 9);
    ensure!((r.ours.battery_minutes - 42.5).abs() < 0.05);

    // Soak: the three-module arm with faults on 5 % of transfers.
    let arm = Robot::origami_arm();
    let gen2 = ModuleHardware::origami_gen2();
    let s = soak(
        &arm,
        &gen2,
        &sim,
        &SoakSettings {
            commands: 3000,
            faults: FaultSettings::at_rate(0.05, 1),
            ..SoakSettings::default()
        },
    )?;
    println!(
        "\nsoak: {} commands, {} acknowledged, {} failed and reported ({} refused before the bus), {} lost, {} duplicated, {} retries, safe state {} (verified {})",
        s.commands,
        s.acknowledged,
        s.failed_reported,
        s.refused_before_bus,
        s.lost,
        s.duplicated,
        s.retries,
        s.safe_state,
        s.safe_state_verified
    );
    ensure!(s.lost == 0 && s.duplicated == 0 && s.safe_state && s.safe_state_verified);
    ensure!(s.acknowledged + s.failed_reported == s.commands);

    // Section 3.4: task-space feedback (cc-ik) through the arm supervisor and drivers.
    let t = task_space_tracking(&arm, &gen2, &sim, &TaskSpaceSettings::default())?;
    println!(
        "task space: RMS position {:.2} → {:.2} mm ({:.1}×), orientation {:.2} → {:.2}° ({:.1}×) (dissertation: about 5× and 2.5×)",
        t.open_loop.rms_position_m * 1e3,
        t.closed_loop.rms_position_m * 1e3,
        t.open_loop.rms_position_m / t.closed_loop.rms_position_m,
        t.open_loop.rms_orientation_rad.to_degrees(),
        t.closed_loop.rms_orientation_rad.to_degrees(),
        t.open_loop.rms_orientation_rad / t.closed_loop.rms_orientation_rad
    );
    ensure!(t.closed_loop.rms_position_m < t.open_loop.rms_position_m);
    println!(
        "\nwrote {} and {}",
        out_dir.join("step.svg").display(),
        out_dir.join("circle.svg").display()
    );
    Ok(())
}
