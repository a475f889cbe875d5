//! The OriSnake on the ground (section 5.1): both parameter searches with pictures.
//!
//! * Serpentine: `β ∈ {45°, 60°}` × `α` from 10° to 90°, at a bending rate `γ = 90°/s` that
//!   the motors follow exactly.
//! * Sidewinding: `β ∈ {30°, 45°, 60°}` × `ω ∈ {92, 184, 276, 368}°/s` (`α = 90°`).
//!
//! Prints the speed tables and the fastest gaits, and writes to `target/orisnake/`:
//! `paths.svg` (centre-of-mass paths coloured by time), `speed.svg` (the speed curves) and
//! `snapshots.svg` (the body from above, once a second, for the fastest gait of each search).
//! Run with `cargo run --release --example orisnake`.

use anyhow::Context;
use cc_toolkit::planning::GaitParams;
use cc_toolkit::planning::locomotion::{Locomotion, LocomotionSettings, SnakeBody, simulate};
use cc_toolkit::plot::locomotion::{
    PathPanel, SnapshotPanel, aligned_com_path, com_paths_svg, snapshots_svg,
};
use cc_toolkit::plot::{Panel, line_panels};
use std::path::PathBuf;

fn run_all(gaits: &[GaitParams]) -> anyhow::Result<Vec<(GaitParams, Locomotion)>> {
    let body = SnakeBody::orisnake();
    let settings = LocomotionSettings {
        duration: 12.0,
        snapshot_interval: 1.0,
        ..LocomotionSettings::default()
    };
    gaits
        .iter()
        .map(|g| Ok((*g, simulate(&body, g, &settings)?)))
        .collect()
}

fn fastest(runs: &[(GaitParams, Locomotion)]) -> &(GaitParams, Locomotion) {
    runs.iter()
        .max_by(|a, b| a.1.speed.total_cmp(&b.1.speed))
        .expect("a search has runs")
}

fn main() -> anyhow::Result<()> {
    let out = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/orisnake");
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;

    let serp_betas = [45.0f64, 60.0];
    let alphas: Vec<f64> = (1..=9).map(|k| 10.0 * f64::from(k)).collect();
    let serp_gaits: Vec<GaitParams> = serp_betas
        .iter()
        .flat_map(|&b| {
            alphas.iter().map(move |&a| GaitParams {
                bend: b.to_radians(),
                offset: a.to_radians(),
                rate: 90f64.to_radians(),
                ..GaitParams::serpentine()
            })
        })
        .collect();
    let serp = run_all(&serp_gaits)?;

    let side_betas = [30.0f64, 45.0, 60.0];
    let omegas = [92.0f64, 184.0, 276.0, 368.0];
    let side_gaits: Vec<GaitParams> = side_betas
        .iter()
        .flat_map(|&b| {
            omegas.iter().map(move |&w| GaitParams {
                bend: b.to_radians(),
                rate: w.to_radians(),
                ..GaitParams::sidewinding()
            })
        })
        .collect();
    let side = run_all(&side_gaits)?;

    println!("serpentine, γ = 90°/s: speed [mm/s]");
    println!(
        "  α      {}",
        serp_betas.map(|b| format!("β = {b:.0}°")).join("  ")
    );
    for (i, a) in alphas.iter().enumerate() {
        let cells: Vec<String> = (0..serp_betas.len())
            .map(|j| format!("{:7.1}", serp[j * alphas.len() + i].1.speed * 1e3))
            .collect();
        println!("  {a:3.0}°  {}", cells.join("   "));
    }
    println!("sidewinding: speed [mm/s] (* motor-limited)");
    for (j, b) in side_betas.iter().enumerate() {
        let cells: Vec<String> = (0..omegas.len())
            .map(|i| {
                let r = &side[j * omegas.len() + i].1;
                let star = if r.follow.limited_by_motors { "*" } else { " " };
                format!("{:6.1}{star}", r.speed * 1e3)
            })
            .collect();
        println!("  β = {b:.0}°: {}", cells.join(" "));
    }
    let (sg, sr) = fastest(&serp);
    let (wg, wr) = fastest(&side);
    println!(
        "fastest serpentine: β = {:.0}°, α = {:.0}°, {:.1} mm/s (dissertation: β = 45°, α = 50°, 40.5 mm/s)",
        sg.bend.to_degrees(),
        sg.offset.to_degrees(),
        sr.speed * 1e3
    );
    println!(
        "fastest sidewinding: β = {:.0}°, ω = {:.0}°/s, {:.1} mm/s (dissertation: β = 45°, ω = 276°/s, 35 mm/s)",
        wg.bend.to_degrees(),
        wg.rate.to_degrees(),
        wr.speed * 1e3
    );

    let mut panels: Vec<PathPanel> = serp_betas
        .iter()
        .enumerate()
        .map(|(j, b)| PathPanel {
            title: format!("serpentine, β = {b:.0}°"),
            paths: alphas
                .iter()
                .enumerate()
                .map(|(i, a)| {
                    let r = &serp[j * alphas.len() + i].1;
                    (format!("α = {a:.0}°"), aligned_com_path(r))
                })
                .collect(),
        })
        .collect();
    panels.extend(side_betas.iter().enumerate().map(|(j, b)| {
        PathPanel {
            title: format!("sidewinding, β = {b:.0}°"),
            paths: omegas
                .iter()
                .enumerate()
                .map(|(i, w)| {
                    let r = &side[j * omegas.len() + i].1;
                    (format!("ω = {w:.0}°/s"), aligned_com_path(r))
                })
                .collect(),
        }
    }));
    com_paths_svg(&out.join("paths.svg"), (1500, 900), 3, &panels, 0.02, 12.0)?;

    let curve = |runs: &[(GaitParams, Locomotion)], x: fn(&GaitParams) -> f64| -> Vec<(f64, f64)> {
        runs.iter().map(|(g, r)| (x(g), r.speed * 1e3)).collect()
    };
    let serp_series = serp_betas
        .iter()
        .enumerate()
        .map(|(j, b)| {
            let part = &serp[j * alphas.len()..(j + 1) * alphas.len()];
            (
                format!("β = {b:.0}°"),
                curve(part, |g| g.offset.to_degrees()),
            )
        })
        .collect();
    let side_series = side_betas
        .iter()
        .enumerate()
        .map(|(j, b)| {
            let part = &side[j * omegas.len()..(j + 1) * omegas.len()];
            (format!("β = {b:.0}°"), curve(part, |g| g.rate.to_degrees()))
        })
        .collect();
    line_panels(
        &out.join("speed.svg"),
        (1200, 420),
        2,
        &[
            Panel {
                title: "serpentine speed, γ = 90°/s".into(),
                x_label: "α [deg]".into(),
                y_label: "speed [mm/s]".into(),
                series: serp_series,
            },
            Panel {
                title: "sidewinding speed".into(),
                x_label: "ω [deg/s]".into(),
                y_label: "speed [mm/s]".into(),
                series: side_series,
            },
        ],
    )?;
    snapshots_svg(
        &out.join("snapshots.svg"),
        (1200, 500),
        2,
        &[
            SnapshotPanel {
                title: format!(
                    "serpentine, β = {:.0}°, α = {:.0}°",
                    sg.bend.to_degrees(),
                    sg.offset.to_degrees()
                ),
                snapshots: sr.snapshots.clone(),
            },
            SnapshotPanel {
                title: format!(
                    "sidewinding, β = {:.0}°, ω = {:.0}°/s",
                    wg.bend.to_degrees(),
                    wg.rate.to_degrees()
                ),
                snapshots: wr.snapshots.clone(),
            },
        ],
    )?;
    println!("wrote {}/{{paths,speed,snapshots}}.svg", out.display());
    Ok(())
}
