//! The reachable workspace of the default arm ([`cc_kinematics::workspace`]), sampled three
//! ways: uniformly in the arc parameters, uniformly in tendon space, and on a grid.
//!
//! The dissertation gives no workspace figures; users of continuum-robot toolkits ask for
//! them. Each scheme draws [`SAMPLES`] configurations (the grid: 4 points per axis of the
//! 9-dimensional parameter cube, `4⁹` = 262144) with seed 1, at 1 cm voxels: the tip cloud's
//! bounding box, the occupied volume, the voxel count, and dexterity (the fraction of the 128
//! equal-area approach-direction cells seen per voxel). The picture is the arc-sampled set's
//! x–z and x–y cross-sections shaded by dexterity (darkest: the largest in the picture).
//!
//! Rerun: `cargo run --release --example reproduce -- workspace`.

use super::report::{Options, Result, Section, ensure, timing};
use crate::plot::workspace::{SectionPanel, cross_sections_svg};
use cc_kinematics::workspace::{Plane, Sampling, Workspace, WorkspaceSettings};
use cc_kinematics::{Real, Robot};
use std::time::{Duration, Instant};

/// The command that reruns these studies.
pub const COMMAND: &str = "cargo run --release --example reproduce -- workspace";

/// Samples per scheme (`4⁹`, the grid's size).
pub const SAMPLES: usize = 262_144;

/// Voxel edge, m.
pub const VOXEL: Real = 0.01;

/// One scheme's workspace.
#[derive(Clone, Debug)]
pub struct SchemeRun {
    /// The scheme.
    pub sampling: Sampling,
    /// What it found.
    pub workspace: Workspace,
    /// Wall-clock time of the sampling.
    pub time: Duration,
}

/// What [`sections`] measured.
#[derive(Clone, Debug)]
pub struct WorkspaceStudy {
    /// The robot (the default `origami-arm`).
    pub robot: Robot,
    /// Arc, tendon and grid sampling, in that order.
    pub runs: Vec<SchemeRun>,
}

impl SchemeRun {
    /// Mean dexterity over the occupied voxels.
    pub fn mean_dexterity(&self) -> Real {
        let v = &self.workspace.voxels;
        v.iter().map(|x| x.dexterity).sum::<Real>() / v.len().max(1) as Real
    }

    /// Largest dexterity of a voxel.
    pub fn max_dexterity(&self) -> Real {
        self.workspace
            .voxels
            .iter()
            .map(|x| x.dexterity)
            .fold(0.0, Real::max)
    }
}

/// Samples the default arm's workspace with every scheme.
///
/// # Errors
/// A sampling fails (it does not for the default arm).
pub fn run_workspace() -> Result<WorkspaceStudy> {
    let robot = Robot::origami_arm();
    let mut runs = Vec::new();
    for sampling in [Sampling::Arc, Sampling::Tendon, Sampling::Grid] {
        let settings = WorkspaceSettings {
            samples: SAMPLES,
            sampling,
            seed: 1,
            voxel: VOXEL,
        };
        let t0 = Instant::now();
        let workspace = Workspace::sample(&robot, &settings)?;
        runs.push(SchemeRun {
            sampling,
            workspace,
            time: t0.elapsed(),
        });
    }
    Ok(WorkspaceStudy { robot, runs })
}

fn name(s: Sampling) -> &'static str {
    match s {
        Sampling::Arc => "uniform in arc parameters",
        Sampling::Tendon => "uniform in tendon lengths",
        Sampling::Grid => "grid, 4 per axis",
    }
}

/// The section of a study: the table, and the claims checked on it (every sample counted
/// once, the cloud inside the arm's reach, the occupied volume inside the box, the grid of
/// the expected size).
///
/// # Errors
/// A claim does not hold, or the picture cannot be written.
pub fn workspace_section(study: &WorkspaceStudy, opts: &Options) -> Result<Section> {
    let reach: Real = study
        .robot
        .sections()
        .iter()
        .map(|s| s.length_max + s.connector.translation.vector.norm())
        .sum();
    for run in &study.runs {
        let ws = &run.workspace;
        ensure(ws.points.len() == SAMPLES, || {
            format!("{:?}: {} samples", run.sampling, ws.points.len())
        })?;
        ensure(
            ws.voxels.iter().map(|v| v.count).sum::<usize>() == SAMPLES,
            || format!("{:?}: voxel counts do not add up", run.sampling),
        )?;
        ensure(
            ws.points.iter().all(|p| {
                (cc_kinematics::Vec3::from(*p) - study.robot.base().translation.vector).norm()
                    <= reach
            }),
            || format!("{:?}: a tip beyond the arm's reach", run.sampling),
        )?;
        ensure(ws.volume() <= ws.bounds.volume(), || {
            format!("{:?}: occupied volume above the box's", run.sampling)
        })?;
    }
    let mut s = Section::new("Reachable workspace of the default arm", COMMAND);
    s.line(format!(
        "Default arm (three modules), {SAMPLES} configurations per scheme (seed 1; the grid has \
         4 points per axis of the 9 parameters), {:.0} cm voxels. Occupied volume = occupied \
         voxels × voxel³ (an estimate from above that shrinks with the voxel); dexterity = the \
         fraction of the 128 equal-area cells of tip approach directions seen in a voxel. \
         `cctk workspace` prints the voxels; the dissertation gives no workspace figures.",
        VOXEL * 100.0
    ));
    let rows: Vec<Vec<String>> = study
        .runs
        .iter()
        .map(|r| {
            let b = &r.workspace.bounds;
            vec![
                name(r.sampling).into(),
                format!("{:.3} … {:.3}", b.min[0], b.max[0]),
                format!("{:.3} … {:.3}", b.min[1], b.max[1]),
                format!("{:.3} … {:.3}", b.min[2], b.max[2]),
                format!("{:.4}", b.volume()),
                r.workspace.voxels.len().to_string(),
                format!("{:.4}", r.workspace.volume()),
                format!("{:.3}", r.mean_dexterity()),
                format!("{:.3}", r.max_dexterity()),
                timing(r.time),
            ]
        })
        .collect();
    s.table(
        &[
            "sampling",
            "x range [m]",
            "y range [m]",
            "z range [m]",
            "box [m³]",
            "voxels",
            "occupied [m³]",
            "mean dexterity",
            "max dexterity",
            "time",
        ],
        &rows,
    );
    let arc = &study.runs[0].workspace;
    let grid = &study.runs[2].workspace;
    // Grid points are cell centres: each parameter stays within 1/8 … 7/8 of its range, so
    // the grid's cloud lies inside the arc-sampled box (which reaches nearer the limits).
    ensure(
        (0..3).all(|k| {
            grid.bounds.min[k] >= arc.bounds.min[k] && grid.bounds.max[k] <= arc.bounds.max[k]
        }),
        || "the grid's box is not inside the arc-sampled box".into(),
    )?;
    s.line(format!(
        "The occupied voxels fill {:.0} % of the arc-sampled cloud's box. The grid's box is \
         inside it (checked): grid points are cell centres, so every parameter stays within \
         1/8 … 7/8 of its range. The speed goal (10⁶ samples in under 0.5 s on 2 cores) is \
         measured by `cargo bench --bench cc -- fk/workspace`.",
        100.0 * arc.volume() / arc.bounds.volume()
    ));
    let mid = 0.5 * (arc.bounds.min[2] + arc.bounds.max[2]);
    let picture = "workspace_sections.svg";
    if let Some(path) = opts.plot_path(picture)? {
        cross_sections_svg(
            &path,
            (1000, 500),
            &[
                SectionPanel {
                    title: "x–z cross-section (y = 0)".into(),
                    axes: ["x [m]".into(), "z [m]".into()],
                    section: arc.cross_section(&Plane::XZ)?,
                    voxel: VOXEL,
                },
                SectionPanel {
                    title: format!("x–y cross-section (z = {mid:.3} m)"),
                    axes: ["x [m]".into(), "y [m]".into()],
                    section: arc.cross_section(&Plane::xy(mid))?,
                    voxel: VOXEL,
                },
            ],
        )?;
    }
    s.plot(picture);
    Ok(s)
}

/// Every study of this module.
///
/// # Errors
/// The first study that fails.
pub fn sections(opts: &Options) -> Result<Vec<Section>> {
    Ok(vec![workspace_section(&run_workspace()?, opts)?])
}
