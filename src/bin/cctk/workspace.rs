//! `cctk workspace`: the sampled workspace of a robot (cc_kinematics::workspace).

use crate::{Globals, io};
use anyhow::{Context, Result};
use cc_kinematics::Real;
use cc_kinematics::workspace::{Sampling, Workspace, WorkspaceSettings};
use cc_toolkit::plot::workspace::{cross_sections_svg_string, standard_panels};
use serde::Serialize;
use std::path::PathBuf;

/// Sampling scheme on the command line.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub(crate) enum SamplingArg {
    /// Uniform in each section's arc parameters s, theta, phi.
    Arc,
    /// Uniform in each section's tendon lengths (limits by rejection).
    Tendon,
    /// A regular grid over the arc parameters (k points per axis, k^(3n) <= samples).
    Grid,
}

#[derive(Debug, clap::Args)]
pub(crate) struct WorkspaceArgs {
    /// Number of configurations to sample (1 to 100000000).
    #[arg(long, default_value_t = 100_000)]
    samples: usize,
    /// Voxel edge, m.
    #[arg(long, default_value_t = 0.01)]
    voxel: Real,
    /// Sampling scheme.
    #[arg(long, value_enum, default_value = "arc")]
    sampling: SamplingArg,
    /// Seed of the random samples (the output is the same for every thread count).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Threads; 0: one per core.
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Also write an SVG of the x–z cross-section (y = 0) and the x–y cross-section at the
    /// middle height of the bounds, voxels shaded by dexterity.
    #[arg(long)]
    plot: Option<PathBuf>,
}

#[derive(Serialize)]
pub(crate) struct BoundsOut {
    min: [Real; 3],
    max: [Real; 3],
}

#[derive(Serialize)]
pub(crate) struct VoxelOut {
    center: [Real; 3],
    count: usize,
    dexterity: Real,
}

#[derive(Serialize)]
pub(crate) struct WorkspaceOut {
    samples: usize,
    bounds: BoundsOut,
    volume_m3: Real,
    voxels: Vec<VoxelOut>,
    voxel_m: Real,
    sampling: Sampling,
    seed: u64,
    direction_bins: usize,
}

/// Samples the workspace; writes the picture (whole or not at all) if asked.
pub(crate) fn run(g: &Globals, args: &WorkspaceArgs) -> Result<WorkspaceOut> {
    let robot = &g.robot("origami-arm")?;
    let settings = WorkspaceSettings {
        samples: args.samples,
        voxel: args.voxel,
        seed: args.seed,
        sampling: match args.sampling {
            SamplingArg::Arc => Sampling::Arc,
            SamplingArg::Tendon => Sampling::Tendon,
            SamplingArg::Grid => Sampling::Grid,
        },
    };
    settings.validate().map_err(|e| anyhow::anyhow!("--{e}"))?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads)
        .build()
        .context("--threads: cannot start the thread pool")?;
    let ws = pool.install(|| Workspace::sample(robot, &settings))?;
    if let Some(path) = &args.plot {
        let panels = standard_panels(&ws, settings.voxel)?;
        let svg = cross_sections_svg_string((1000, 500), &panels)
            .map_err(|e| anyhow::anyhow!("--plot {}: {e}", path.display()))?;
        io::write_file(path, "--plot", svg.as_bytes())?;
    }
    Ok(WorkspaceOut {
        samples: ws.points.len(),
        bounds: BoundsOut {
            min: ws.bounds.min,
            max: ws.bounds.max,
        },
        volume_m3: ws.volume(),
        voxels: ws
            .voxels
            .iter()
            .map(|v| VoxelOut {
                center: v.center,
                count: v.count,
                dexterity: v.dexterity,
            })
            .collect(),
        voxel_m: settings.voxel,
        sampling: settings.sampling,
        seed: settings.seed,
        direction_bins: cc_kinematics::workspace::DIRECTION_BINS,
    })
}
