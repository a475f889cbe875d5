//! `cctk sense dataset|train|eval` and `cctk magnet-field`.

use anyhow::{Context, Result, bail};
use cc_kinematics::{Real, Robot, Vec3};
use cc_sensing::dataset::{DatasetSettings, FeatureSet, SampleKind};
use cc_sensing::{
    CylinderMagnet, Dataset, Distance, Knn, KnnSettings, Mlp, MlpSettings, ShapeEstimator,
    ShapeModel, evaluate,
};
use cc_toolkit::reproduce::sensing as dissertation;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// `cctk sense` subcommands.
#[derive(Debug, clap::Subcommand)]
pub(crate) enum SenseCommand {
    /// Simulate the spiral sweep of section 4.2.2 and write a CSV dataset.
    Dataset {
        /// Output CSV file.
        #[arg(short, long)]
        output: PathBuf,
        /// Seed of the sensor and shape noise.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Scale of every noise term (0 = noiseless, 1 = the defaults of cc-sensing).
        #[arg(long, default_value_t = 1.0)]
        noise: Real,
        /// Append the external-load cases (five curvature templates, three repeats each).
        #[arg(long)]
        load: bool,
        /// Use the coarser test sweep of section 4.2.4 instead of the training sweep.
        #[arg(long)]
        test_sweep: bool,
        /// Module index: selects the module's fabrication draw.
        #[arg(long, default_value_t = 0)]
        module: u32,
        /// Seed of the fabrication draws.
        #[arg(long, default_value_t = 1)]
        fabrication_seed: u64,
        /// No fabrication variation (every module nominal).
        #[arg(long)]
        nominal: bool,
        /// Which section of the robot to simulate.
        #[arg(long, default_value_t = 0)]
        section: usize,
    },
    /// Train a regressor on a CSV dataset and write it as JSON.
    Train {
        /// Regressor.
        #[arg(long, value_enum)]
        model: ModelKind,
        /// Features.
        #[arg(long, value_enum)]
        features: Features,
        /// Training CSV (sweep samples are used; load cases are skipped).
        #[arg(long)]
        data: PathBuf,
        /// Output model file (JSON).
        #[arg(short, long)]
        output: PathBuf,
        /// KNN: number of neighbours (Table 4.1: 1).
        #[arg(long, default_value_t = 1)]
        k: usize,
        /// KNN: distance (Table 4.1: euclidean).
        #[arg(long, value_enum, default_value = "euclidean")]
        distance: DistanceArg,
        /// MLP: epoch limit.
        #[arg(long, default_value_t = 100)]
        epochs: usize,
        /// MLP: train on at most this many evenly spaced samples (0 = all).
        #[arg(long, default_value_t = 2000)]
        max_samples: usize,
        /// MLP: hidden-layer widths, comma separated (default: Table 4.1 for the features).
        #[arg(long, value_delimiter = ',')]
        hidden: Option<Vec<usize>>,
        /// MLP: seed of the initial weights.
        #[arg(long, default_value_t = 1)]
        seed: u64,
    },
    /// RMS errors of a saved model on a CSV dataset.
    Eval {
        /// Model file written by `sense train`.
        #[arg(long)]
        model: PathBuf,
        /// Test CSV.
        #[arg(long)]
        data: PathBuf,
        /// Which samples: sweep, load or all.
        #[arg(long, value_enum, default_value = "all")]
        samples: Which,
        /// Also write predictions against truth as an SVG (like Fig. 4.8).
        #[arg(long)]
        plot: Option<PathBuf>,
    },
}

/// Regressor on the command line.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub(crate) enum ModelKind {
    /// K nearest neighbours on a k-d tree.
    Knn,
    /// Radial-basis MLP trained by LM with Bayesian regularization.
    Mlp,
}

/// Feature set on the command line.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub(crate) enum Features {
    /// Encoder counts.
    Encoder,
    /// Magnetometer.
    Magnet,
    /// Both.
    Both,
}

impl Features {
    fn set(self) -> FeatureSet {
        match self {
            Self::Encoder => FeatureSet::Encoder,
            Self::Magnet => FeatureSet::Magnet,
            Self::Both => FeatureSet::Both,
        }
    }
}

/// KNN distance on the command line.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub(crate) enum DistanceArg {
    /// Euclidean.
    Euclidean,
    /// Manhattan (L1).
    Manhattan,
    /// Chebyshev (L∞).
    Chebyshev,
}

/// Sample selection on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum Which {
    /// Sweep samples only.
    Sweep,
    /// Load cases only.
    Load,
    /// Every sample.
    All,
}

#[derive(Serialize)]
struct DatasetOut {
    file: String,
    samples: usize,
    sweep_samples: usize,
    load_samples: usize,
    duration_s: Real,
    section: usize,
    module: u32,
}

#[derive(Serialize)]
struct TrainOut {
    file: String,
    model: &'static str,
    features: &'static str,
    samples: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    training: Option<cc_sensing::mlp::TrainingReport>,
}

#[derive(Serialize)]
struct RmsOut {
    s_m: Real,
    theta_rad: Real,
    phi_rad: Real,
    kappa_per_m: Real,
}

#[derive(Serialize)]
struct EvalOut {
    rms: RmsOut,
    samples: usize,
    model: &'static str,
    features: &'static str,
}

fn load_data(path: &Path) -> Result<Dataset> {
    Dataset::load(path).with_context(|| format!("reading dataset {}", path.display()))
}

/// `cctk sense …`.
pub(crate) fn sense(robot: &Robot, command: &SenseCommand, pretty: bool) -> Result<()> {
    match command {
        SenseCommand::Dataset {
            output,
            seed,
            noise,
            load,
            test_sweep,
            module,
            fabrication_seed,
            nominal,
            section,
        } => {
            let Some(sec) = robot.sections().get(*section) else {
                bail!(
                    "--section {section}: the robot has {} section(s)",
                    robot.sections().len()
                );
            };
            let mut settings = DatasetSettings {
                section: sec.clone(),
                seed: *seed,
                module: *module,
                fabrication_seed: *fabrication_seed,
                load: load.then(dissertation::fig_4_5_load_cases),
                ..DatasetSettings::default()
            };
            settings.noise.scale = *noise;
            if *test_sweep {
                settings.sweep = dissertation::test_sweep();
            }
            if *nominal {
                settings.fabrication = cc_sensing::dataset::FabricationSpread::none();
            }
            let bar = crate::progress::bar(settings.sweep.len() as u64, "dataset");
            let data = settings
                .generate_with_progress(|done, total| {
                    bar.set_length(total as u64);
                    bar.set_position(done as u64);
                })
                .context("generating the dataset")?;
            bar.finish_and_clear();
            data.save(output)
                .with_context(|| format!("writing {}", output.display()))?;
            let load_samples = data.of_kind(SampleKind::Load).len();
            crate::kinematics::write(
                &DatasetOut {
                    file: output.display().to_string(),
                    samples: data.len(),
                    sweep_samples: data.len() - load_samples,
                    load_samples,
                    duration_s: data.samples.last().map_or(0.0, |s| s.time_s),
                    section: *section,
                    module: *module,
                },
                pretty,
            )
        }
        SenseCommand::Train {
            model,
            features,
            data,
            output,
            k,
            distance,
            epochs,
            max_samples,
            hidden,
            seed,
        } => {
            let train = load_data(data)?.of_kind(SampleKind::Sweep);
            let fs = features.set();
            let (m, report) = match model {
                ModelKind::Knn => {
                    let distance = match distance {
                        DistanceArg::Euclidean => Distance::Euclidean,
                        DistanceArg::Manhattan => Distance::Manhattan,
                        DistanceArg::Chebyshev => Distance::Chebyshev,
                    };
                    let settings = KnnSettings {
                        k: *k,
                        distance,
                        ..KnnSettings::default()
                    };
                    (ShapeModel::Knn(Knn::train(&train, fs, settings)?), None)
                }
                ModelKind::Mlp => {
                    let mut settings = MlpSettings {
                        epochs: *epochs,
                        max_samples: (*max_samples > 0).then_some(*max_samples),
                        seed: *seed,
                        ..dissertation::table_4_1_mlp(fs)
                    };
                    if let Some(h) = hidden {
                        settings.hidden.clone_from(h);
                    }
                    let bar = crate::progress::bar(settings.epochs as u64, "mlp");
                    let net = Mlp::train_with_progress(&train, fs, &settings, |done, _| {
                        bar.set_position(done as u64);
                    })?;
                    bar.finish_and_clear();
                    let rep = *net.report();
                    (ShapeModel::Mlp(net), Some(rep))
                }
            };
            m.save(output)
                .with_context(|| format!("writing {}", output.display()))?;
            crate::kinematics::write(
                &TrainOut {
                    file: output.display().to_string(),
                    model: m.kind(),
                    features: fs.name(),
                    samples: report.map_or(train.len(), |r| r.samples),
                    training: report,
                },
                pretty,
            )
        }
        SenseCommand::Eval {
            model,
            data,
            samples,
            plot,
        } => {
            let m = ShapeModel::load(model)
                .with_context(|| format!("reading model {}", model.display()))?;
            let all = load_data(data)?;
            let test = match samples {
                Which::Sweep => all.of_kind(SampleKind::Sweep),
                Which::Load => all.of_kind(SampleKind::Load),
                Which::All => all,
            };
            if test.is_empty() {
                bail!("{}: no samples of the requested kind", data.display());
            }
            let r = evaluate(&m, &test.samples);
            if let Some(svg) = plot {
                plot_predictions(svg, &m, &test)?;
            }
            crate::kinematics::write(
                &EvalOut {
                    rms: RmsOut {
                        s_m: r.s_m,
                        theta_rad: r.theta_rad,
                        phi_rad: r.phi_rad,
                        kappa_per_m: r.kappa_per_m,
                    },
                    samples: r.samples,
                    model: m.kind(),
                    features: m.features().name(),
                },
                pretty,
            )
        }
    }
}

/// Predictions against truth, three panels (s, θ, φ), like Fig. 4.8.
fn plot_predictions(path: &Path, m: &ShapeModel, data: &Dataset) -> Result<()> {
    let what = format!("{} {}", m.kind(), m.features().name());
    let panels = dissertation::prediction_panels(
        &what,
        "sample",
        &data.samples,
        &m.estimate_batch(&data.samples),
    );
    cc_toolkit::plot::line_panels(path, (1500, 380), 3, &panels)
        .with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FieldIn {
    magnet: CylinderMagnet,
    points: Vec<[Real; 3]>,
}

#[derive(Serialize)]
struct FieldOut {
    field: Vec<[Real; 3]>,
}

/// `cctk magnet-field`.
pub(crate) fn magnet_field(dipole: bool, pretty: bool) -> Result<()> {
    let input: FieldIn = crate::kinematics::read_stdin(
        "{\"magnet\":{\"diameter\":m,\"thickness\":m,\"remanence\":T},\"points\":[[x,y,z],..]}",
    )?;
    input.magnet.validate().context("magnet")?;
    let field = input
        .points
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let p = Vec3::from(*p);
            let b = if dipole {
                input.magnet.dipole_field(&p)
            } else {
                input.magnet.field(&p)
            }
            .with_context(|| format!("points[{i}]"))?;
            Ok([b.x, b.y, b.z])
        })
        .collect::<Result<Vec<_>>>()?;
    crate::kinematics::write(&FieldOut { field }, pretty)
}
