//! The default origami arm carrying 0.5 kg through a pick-and-place path (section 3.6,
//! Fig. 3.13(a)): how far the tip droops when the tensions come from constant-curvature IK
//! alone, and how well IK that accounts for the load does.
//!
//! * The arm hangs from its base (gravity along the unloaded arm) and keeps its tip plate
//!   level; the 0.5 kg payload hangs at the tool frame from the pick to the place waypoint.
//! * "CC IK alone": `cc_ik::solve_dls` on the kinematic arm gives arcs; the tensions that hold
//!   them without load ([`unloaded_tensions`]) drive the Cosserat model with the arm's own
//!   weight and the payload.
//! * "Load-aware IK": inverse statics with the Cosserat model. The tensions that put the
//!   *loaded* tip on the target: Gauss–Newton on the tip's twist error with the exact tension
//!   sensitivities ([`CosseratSolution::tension_sensitivity`]), tensions projected onto
//!   `τ ≥ 0`, and the redundancy (9 tensions, 6-D target) resolved by the smallest change from
//!   the CC-IK tensions. (Re-targeting the kinematic IK instead asks the unloaded tension map
//!   for tendons that push: compensating the payload needs compression the arcs alone do not
//!   carry.)
//! * The path's lateral reach is 6 cm (60 % of the `pick_and_place` example's): with the
//!   bending stiffness of Fig. 2.7 (measured with the cables locked), a tension-driven module
//!   of 12 cm bends only about 0.2 rad before a tendon would have to push; the full path
//!   needs negative tensions (see `cc_mechanics::presets`).
//!
//! Writes a side view to `target/payload/payload.svg`. Run with
//! `cargo run --release --example payload`.

use anyhow::{Context, ensure};
use cc_ik::{DlsSettings, IkTarget, solve_dls};
use cc_toolkit::kinematics::nalgebra::{DMatrix, DVector, Rotation3, Translation3, Vector6};
use cc_toolkit::kinematics::{ArcParams, ExpCoords, Pose, Real, Robot, Vec3};
use cc_toolkit::mechanics::{
    CosseratSettings, CosseratSolution, ElasticRobot, LoadCase, PointMass, STANDARD_GRAVITY,
    solve_cosserat, unloaded_tensions,
};
use plotters::prelude::*;
use std::path::PathBuf;

/// Waypoints in the base frame (m), `z` down along the hanging arm; level tip throughout.
const WAYPOINTS: [[Real; 3]; 7] = [
    [0.00, 0.00, 0.40],
    [0.06, 0.00, 0.40],
    [0.06, 0.00, 0.44], // pick
    [0.06, 0.00, 0.40],
    [-0.024, 0.06, 0.40],
    [-0.024, 0.06, 0.44], // place
    [-0.024, 0.06, 0.40],
];
const STEPS_PER_LEG: usize = 8;
const PAYLOAD: Real = 0.5;

/// One target's outcome: tip errors (m, rad), inverse-statics passes, tension sums (N).
struct Row {
    step: usize,
    payload: bool,
    droop: Real,
    droop_rot: Real,
    left: Real,
    left_rot: Real,
    passes: usize,
    sum_cc: Real,
    sum_aware: Real,
}

/// The targets and whether the payload hangs there (from the pick to the place waypoint).
fn path() -> Vec<(Vec3, bool)> {
    let mut out = Vec::new();
    for (leg, w) in WAYPOINTS.windows(2).enumerate() {
        for k in 0..STEPS_PER_LEG {
            let t = k as Real / STEPS_PER_LEG as Real;
            let p = Vec3::from(w[0]) * (1.0 - t) + Vec3::from(w[1]) * t;
            out.push((p, (2..5).contains(&leg)));
        }
    }
    out.push((Vec3::from(WAYPOINTS[6]), false));
    out
}

fn loads(tensions: &[Real], payload: bool) -> LoadCase {
    // The arm hangs: gravity points from the base along the unloaded arm (+z of its frame).
    let l = LoadCase::tensions(tensions).with_gravity(Vec3::new(0.0, 0.0, STANDARD_GRAVITY));
    if payload {
        l.with_mass(PointMass::at_tip(PAYLOAD))
    } else {
        l
    }
}

/// Tensions that hold the IK solution for `target` without load, and the IK arcs. A tendon
/// that would have to push (the arcs ask for more bend than the compression allows) goes
/// slack: its tension is clamped to zero, and the most negative value is kept in `slack`.
fn cc_tensions(
    kin: &Robot,
    arm: &ElasticRobot,
    target: &Pose,
    warm: &[ExpCoords],
    slack: &mut Real,
    must_converge: bool,
) -> anyhow::Result<(Vec<Real>, Vec<ArcParams>)> {
    let ik = solve_dls(kin, &IkTarget::pose(*target), warm, &DlsSettings::default())?;
    // A commanded pose of the load-aware loop may lie beyond the kinematic reach: the best
    // in-limit configuration is used, and the loaded tip's error says how well it does.
    ensure!(
        !must_converge || ik.converged(),
        "IK did not converge: {:?}",
        ik.status
    );
    let q: Vec<ExpCoords> = ik.config.iter().map(ArcParams::to_exp).collect();
    let t = unloaded_tensions(arm, &q)?.context("tensions")?;
    *slack = t.iter().copied().fold(*slack, Real::min);
    Ok((t.iter().map(|x| x.max(0.0)).collect(), ik.config))
}

/// World twist from the target to the tip: `(p_tip − p_target, log(R_tip R_targetᵀ))`.
fn twist_error(target: &Pose, tip: &Pose) -> Vector6<Real> {
    let dp = tip.translation.vector - target.translation.vector;
    let dr = (tip.rotation * target.rotation.inverse()).scaled_axis();
    Vector6::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z)
}

fn tip_error(target: &Pose, tip: &Pose) -> (Real, Real) {
    cc_toolkit::kinematics::math::pose_distance(target, tip)
}

fn main() -> anyhow::Result<()> {
    let kin = Robot::origami_arm();
    let arm = ElasticRobot::origami_arm();
    let settings = CosseratSettings::default();
    let out_dir =
        PathBuf::from(std::env::var("CARGO_TARGET_DIR").unwrap_or_else(|_| "target".into()))
            .join("payload");
    std::fs::create_dir_all(&out_dir)?;

    let run = simulate(&kin, &arm, &settings)?;
    summarise(&run)?;
    plot(&kin, &arm, run.snapshot.context("snapshot")?, &out_dir)
}

/// The middle of the carry: target, kinematic arcs, CC-only and load-aware solutions, loads.
type Snapshot = (
    Vec3,
    Vec<ArcParams>,
    CosseratSolution,
    CosseratSolution,
    LoadCase,
    LoadCase,
);

/// What the path simulation produced.
struct Run {
    rows: Vec<Row>,
    snapshot: Option<Snapshot>,
    /// Most negative tension the CC-only arcs asked for, N.
    slack: Real,
    elapsed: std::time::Duration,
}

/// Every target of the path: CC IK alone, then inverse statics that accounts for the load.
fn simulate(kin: &Robot, arm: &ElasticRobot, settings: &CosseratSettings) -> anyhow::Result<Run> {
    let mut warm_ik: Vec<ExpCoords> = kin.mid_straight();
    let mut warm_cc: Option<CosseratSolution> = None;
    let mut rows = Vec::new();
    let mut snapshot = None;
    let mut slack: Real = 0.0;
    let start = std::time::Instant::now();
    for (i, (p, payload)) in path().into_iter().enumerate() {
        let target = Pose::from_parts(Translation3::from(p), Rotation3::identity());
        // Constant-curvature IK alone.
        let (t_cc, arcs) = cc_tensions(kin, arm, &target, &warm_ik, &mut slack, true)?;
        warm_ik = arcs.iter().map(ArcParams::to_exp).collect();
        let cc = solve_cosserat(arm, &loads(&t_cc, payload), settings, warm_cc.as_ref())?;
        ensure!(cc.converged(), "step {i}: {:?}", cc.status);
        let (droop, droop_rot) = tip_error(&target, &cc.tip);
        // Load-aware: inverse statics in tension space. Gauss–Newton on the loaded tip's twist
        // error (rotation weighted by 0.1 m) with the exact tension sensitivities, tensions
        // projected onto τ ≥ 0, regularised toward the CC tensions (the 3 redundant directions
        // of a 6-D target for 9 tensions take the smallest change from them).
        let l = |t: &[Real]| loads(t, payload);
        let mut t_aware = t_cc.clone();
        let mut aware = cc.clone();
        let mut passes = 0;
        loop {
            let f = twist_error(&target, &aware.tip);
            let (e_p, e_r) = (f.fixed_rows::<3>(0).norm(), f.fixed_rows::<3>(3).norm());
            if e_p < 1e-5 && e_r < 1e-4 {
                break;
            }
            ensure!(
                passes < 30,
                "step {i}: inverse statics did not settle ({e_p} m, {e_r} rad)"
            );
            passes += 1;
            let j = aware.tension_sensitivity(arm, &l(&t_aware))?;
            let w = DMatrix::from_diagonal(&DVector::from_vec(vec![1.0, 1.0, 1.0, 0.1, 0.1, 0.1]));
            let (wj, wf) = (&w * &j, &w * DVector::from_column_slice(f.as_slice()));
            let mu = 1e-10; // m²/N²: a tie-breaker far below the residual's scale
            let dev = DVector::from_iterator(9, t_aware.iter().zip(&t_cc).map(|(a, b)| a - b));
            let step = active_set_step(&wj, &wf, &dev, &t_aware, mu)?;
            let mut alpha = 1.0;
            let before = wf.norm_squared() + mu * dev.norm_squared();
            loop {
                let trial: Vec<Real> = t_aware
                    .iter()
                    .zip(step.iter())
                    .map(|(t, d)| (t + alpha * d).max(0.0))
                    .collect();
                let sol = solve_cosserat(arm, &l(&trial), settings, Some(&aware))?;
                let ft = &w * DVector::from_column_slice(twist_error(&target, &sol.tip).as_slice());
                let devt: Real = trial.iter().zip(&t_cc).map(|(a, b)| (a - b).powi(2)).sum();
                if sol.converged() && (ft.norm_squared() + mu * devt < before || alpha < 1e-3) {
                    t_aware = trial;
                    aware = sol;
                    break;
                }
                alpha *= 0.5;
            }
        }
        let (left, left_rot) = tip_error(&target, &aware.tip);
        ensure!(t_aware.iter().all(|&t| t >= 0.0));
        if i == 2 * STEPS_PER_LEG + STEPS_PER_LEG / 2 {
            snapshot = Some((
                p,
                arcs.clone(),
                cc.clone(),
                aware.clone(),
                loads(&t_cc, payload),
                loads(&t_aware, payload),
            ));
        }
        rows.push(Row {
            step: i,
            payload,
            droop,
            droop_rot,
            left,
            left_rot,
            passes,
            sum_cc: t_cc.iter().sum(),
            sum_aware: t_aware.iter().sum(),
        });
        warm_cc = Some(cc);
    }
    let elapsed = start.elapsed();
    Ok(Run {
        rows,
        snapshot,
        slack,
        elapsed,
    })
}

/// The regularised Gauss–Newton step in tension space with an active set on τ ≥ 0: tendons
/// at zero that the step would push negative stay fixed (slack); the others share the work.
fn active_set_step(
    wj: &DMatrix<Real>,
    wf: &DVector<Real>,
    dev: &DVector<Real>,
    t_aware: &[Real],
    mu: Real,
) -> anyhow::Result<DVector<Real>> {
    let mut free: Vec<bool> = t_aware.iter().map(|&t| t > 0.0).collect();
    let mut step = DVector::zeros(9);
    for _ in 0..10 {
        let idx: Vec<usize> = (0..9).filter(|&k| free[k]).collect();
        let jf = DMatrix::from_fn(6, idx.len(), |r, c| wj[(r, idx[c])]);
        let devf = DVector::from_fn(idx.len(), |k, _| dev[idx[k]]);
        let lhs = jf.transpose() * &jf + DMatrix::identity(idx.len(), idx.len()) * mu;
        let rhs = -(jf.transpose() * wf) - &devf * mu;
        let sf = lhs.lu().solve(&rhs).context("Gauss–Newton step")?;
        step.fill(0.0);
        for (k, &i) in idx.iter().enumerate() {
            step[i] = sf[k];
        }
        // Release a fixed tendon when pulling it would lower the objective (KKT sign).
        let grad = wj.transpose() * (wf + wj * &step) + (dev + &step) * mu;
        let released: Vec<usize> = (0..9).filter(|&k| !free[k] && grad[k] < 0.0).collect();
        let blocked: Vec<usize> = (0..9)
            .filter(|&k| free[k] && t_aware[k] + step[k] < 0.0 && t_aware[k] <= 1e-12)
            .collect();
        if released.is_empty() && blocked.is_empty() {
            break;
        }
        for k in released {
            free[k] = true;
        }
        for k in blocked {
            free[k] = false;
        }
    }
    Ok(step)
}

/// Prints the table and the summary, and checks the claims it prints.
fn summarise(run: &Run) -> anyhow::Result<()> {
    let (rows, slack, elapsed) = (&run.rows, run.slack, run.elapsed);
    println!(
        "origami-arm hanging, level tip, 0.5 kg from pick to place; {} targets",
        rows.len()
    );
    println!(
        "| step | payload | CC IK alone: tip error [mm] / [mrad] | load-aware IK: [mm] / [mrad] | passes | Σ tensions CC / aware [N] |"
    );
    println!("| --- | --- | --- | --- | --- | --- |");
    for r in rows.iter().filter(|r| r.step % 4 == 0) {
        println!(
            "| {} | {} | {:.1} / {:.1} | {:.3} / {:.3} | {} | {:.1} / {:.1} |",
            r.step,
            if r.payload { "0.5 kg" } else { "-" },
            r.droop * 1e3,
            r.droop_rot * 1e3,
            r.left * 1e3,
            r.left_rot * 1e3,
            r.passes,
            r.sum_cc,
            r.sum_aware
        );
    }
    let carry: Vec<&Row> = rows.iter().filter(|r| r.payload).collect();
    let free: Vec<&Row> = rows.iter().filter(|r| !r.payload).collect();
    let max = |v: &[&Row], f: fn(&Row) -> Real| v.iter().map(|r| f(r)).fold(0.0, Real::max);
    let mean =
        |v: &[&Row], f: fn(&Row) -> Real| v.iter().map(|r| f(r)).sum::<Real>() / v.len() as Real;
    println!(
        "carrying 0.5 kg: CC IK alone droops {:.1} mm on average, {:.1} mm at worst; load-aware IK leaves {:.3} mm at worst",
        mean(&carry, |r| r.droop) * 1e3,
        max(&carry, |r| r.droop) * 1e3,
        max(&carry, |r| r.left) * 1e3
    );
    println!(
        "without payload (own weight only): CC IK alone {:.1} mm on average, load-aware {:.3} mm at worst",
        mean(&free, |r| r.droop) * 1e3,
        max(&free, |r| r.left) * 1e3
    );
    println!(
        "{} Cosserat solves in {elapsed:.2?}",
        rows.len() + rows.iter().map(|r| r.passes).sum::<usize>()
    );
    println!(
        "CC IK alone: most negative tension its arcs ask for {slack:.2} N (applied as a slack tendon, 0 N)"
    );
    ensure!(
        slack > -1.0,
        "the path asks tendons to push hard: {slack} N"
    );
    ensure!(
        max(&carry, |r| r.droop) > 0.01,
        "the payload should make the CC-only tip droop by centimetres"
    );
    ensure!(
        mean(&carry, |r| r.droop) > 2.0 * mean(&free, |r| r.droop),
        "the payload should dominate the droop"
    );
    ensure!(
        max(&carry, |r| r.left) < 1e-5 && max(&free, |r| r.left) < 1e-5,
        "the load-aware IK should reach every target"
    );

    Ok(())
}

/// Side view (x–z, z down) at the middle of the carry: kinematic arcs, CC-only and load-aware.
fn plot(
    kin: &Robot,
    arm: &ElasticRobot,
    snapshot: Snapshot,
    out_dir: &std::path::Path,
) -> anyhow::Result<()> {
    let (p, arcs, cc, aware, l_cc, l_aware) = snapshot;
    let kin_pts: Vec<(Real, Real)> = kin
        .backbone(&arcs, 24)?
        .iter()
        .map(|s| (s.point().x, s.point().z))
        .collect();
    let shape = |sol: &CosseratSolution, l: &LoadCase| -> anyhow::Result<Vec<(Real, Real)>> {
        Ok(sol
            .sample(arm, l, 24)?
            .iter()
            .map(|b| (b.position().x, b.position().z))
            .collect())
    };
    let (cc_pts, aware_pts) = (shape(&cc, &l_cc)?, shape(&aware, &l_aware)?);
    let file = out_dir.join("payload.svg");
    let root = SVGBackend::new(&file, (640, 720)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| anyhow::anyhow!("{e:?}"))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "origami arm, 0.5 kg payload (side view, z down)",
            ("sans-serif", 18),
        )
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(48)
        .build_cartesian_2d(-0.12..0.18, 0.56..-0.02)
        .map_err(|e| anyhow::anyhow!("{e:?}"))?;
    chart
        .configure_mesh()
        .x_desc("x [m]")
        .y_desc("z below the base [m]")
        .draw()
        .map_err(|e| anyhow::anyhow!("{e:?}"))?;
    let draw = |chart: &mut ChartContext<'_, SVGBackend<'_>, _>,
                pts: Vec<(Real, Real)>,
                colour: RGBColor,
                name: &str| {
        chart
            .draw_series(LineSeries::new(pts, colour.stroke_width(3)))
            .map(|s| {
                s.label(name).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 16, y)], colour.stroke_width(3))
                });
            })
            .map_err(|e| anyhow::anyhow!("{e:?}"))
    };
    draw(
        &mut chart,
        kin_pts,
        RGBColor(127, 127, 127),
        "constant-curvature IK (what it expects)",
    )?;
    draw(
        &mut chart,
        cc_pts,
        RGBColor(214, 39, 40),
        "CC IK alone, with the load",
    )?;
    draw(
        &mut chart,
        aware_pts,
        RGBColor(31, 119, 180),
        "load-aware IK, with the load",
    )?;
    let path_pts: Vec<(Real, Real)> = path().iter().map(|(q, _)| (q.x, q.z)).collect();
    chart
        .draw_series(
            path_pts
                .iter()
                .map(|&(x, z)| Circle::new((x, z), 2, BLACK.filled())),
        )
        .map_err(|e| anyhow::anyhow!("{e:?}"))?;
    chart
        .draw_series(std::iter::once(Cross::new(
            (p.x, p.z),
            6,
            BLACK.stroke_width(2),
        )))
        .map_err(|e| anyhow::anyhow!("{e:?}"))?;
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(SeriesLabelPosition::LowerLeft)
        .draw()
        .map_err(|e| anyhow::anyhow!("{e:?}"))?;
    root.present().map_err(|e| anyhow::anyhow!("{e:?}"))?;
    println!("side view written to {}", file.display());
    Ok(())
}
