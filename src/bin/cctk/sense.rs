//! `cctk sense dataset|train|eval`: simulated shape-sensing datasets, regressors trained on
//! them, and their errors (chapter 4).

use crate::Globals;
use crate::common::DEFAULT_ROBOT;
use crate::io;
use anyhow::{Context, Result, bail};
use cc_kinematics::Real;
use cc_kinematics::param::Shown;
use cc_sensing::dataset::{DatasetSettings, FeatureSet, SampleKind};
use cc_sensing::{Dataset, Distance, Knn, KnnSettings, Mlp, ShapeEstimator, ShapeModel, evaluate};
use cc_toolkit::reproduce::sensing as dissertation;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Largest `--noise` scale: 100 times the default sensor and shape noise. The readings are
/// then noise (a magnetometer σ of 100 µT against a field of a few mT); larger values only
/// push the simulated module outside its limits.
const MAX_NOISE: Real = 100.0;
/// Most MLP epochs: 10⁴, ten times MATLAB `trainbr`'s limit.
const MAX_EPOCHS: usize = 10_000;

/// `cctk sense` and its subcommand.
#[derive(Debug, clap::Args)]
pub(crate) struct SenseArgs {
    #[command(subcommand)]
    command: SenseCommand,
}

#[derive(Debug, clap::Subcommand)]
enum SenseCommand {
    /// Simulate the spiral sweep of section 4.2.2 and write a CSV dataset.
    Dataset(DatasetArgs),
    /// Train a regressor on a CSV dataset and write it as JSON.
    Train(TrainArgs),
    /// RMS errors of a saved model on a CSV dataset.
    Eval(EvalArgs),
}

#[derive(Debug, clap::Args)]
struct DatasetArgs {
    /// Output CSV file.
    #[arg(short, long)]
    output: PathBuf,
    /// Seed of the sensor and shape noise.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Scale of every noise term: 0 (noiseless) to 100; 1 = the defaults of cc-sensing.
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
}

#[derive(Debug, clap::Args)]
struct TrainArgs {
    /// Regressor.
    #[arg(long, value_enum)]
    model: ModelKind,
    /// Features.
    #[arg(long, value_enum)]
    features: FeatureSet,
    /// Training CSV (sweep samples are used; load cases are skipped), at most 256 MiB.
    #[arg(long)]
    data: PathBuf,
    /// Output model file (JSON).
    #[arg(short, long)]
    output: PathBuf,
    /// KNN: number of neighbours (Table 4.1: 1), at most the number of samples.
    #[arg(long, default_value_t = 1)]
    k: usize,
    /// KNN: distance (Table 4.1: euclidean).
    #[arg(long, value_enum, default_value = "euclidean")]
    distance: Distance,
    /// MLP: epoch limit, at most 10000.
    #[arg(long, default_value_t = 100)]
    epochs: usize,
    /// MLP: train on at most this many evenly spaced samples (0 = all).
    #[arg(long, default_value_t = 2000)]
    max_samples: usize,
    /// MLP: hidden-layer widths, comma separated (default: Table 4.1 for the features); at
    /// most 5000 weights and biases in all (cc_sensing::mlp::MAX_PARAMETERS).
    #[arg(long, value_delimiter = ',')]
    hidden: Option<Vec<usize>>,
    /// MLP: seed of the initial weights.
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

#[derive(Debug, clap::Args)]
struct EvalArgs {
    /// Model file written by `sense train`.
    #[arg(long)]
    model: PathBuf,
    /// Test CSV, at most 256 MiB.
    #[arg(long)]
    data: PathBuf,
    /// Which samples.
    #[arg(long, value_enum, default_value = "all")]
    samples: Which,
    /// Also write predictions against truth as an SVG (like Fig. 4.8).
    #[arg(long)]
    plot: Option<PathBuf>,
}

/// Regressor (the library's [`ShapeModel`] holds a trained model, so the command line names
/// the kind here).
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum ModelKind {
    /// K nearest neighbours on a k-d tree.
    Knn,
    /// Radial-basis MLP trained by LM with Bayesian regularization.
    Mlp,
}

/// Sample selection: one [`SampleKind`] or all of them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum Which {
    /// Sweep samples only.
    Sweep,
    /// Load cases only.
    Load,
    /// Every sample.
    All,
}

/// What `sense dataset` prints.
#[derive(Serialize)]
pub(crate) struct DatasetOut {
    file: String,
    samples: usize,
    sweep_samples: usize,
    load_samples: usize,
    duration_s: Real,
    section: usize,
    module: u32,
}

/// What `sense train` prints.
#[derive(Serialize)]
pub(crate) struct TrainOut {
    file: String,
    model: &'static str,
    features: &'static str,
    samples: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    training: Option<cc_sensing::mlp::TrainingReport>,
}

#[derive(Serialize)]
pub(crate) struct RmsOut {
    s_m: Real,
    theta_rad: Real,
    phi_rad: Real,
    kappa_per_m: Real,
}

/// What `sense eval` prints.
#[derive(Serialize)]
pub(crate) struct EvalOut {
    rms: RmsOut,
    samples: usize,
    model: &'static str,
    features: &'static str,
}

/// The output of the subcommand run.
#[derive(Serialize)]
#[serde(untagged)]
pub(crate) enum SenseOut {
    Dataset(DatasetOut),
    Train(TrainOut),
    Eval(EvalOut),
}

/// Runs `cctk sense …`.
pub(crate) fn run(g: &Globals, a: &SenseArgs) -> Result<SenseOut> {
    match &a.command {
        SenseCommand::Dataset(a) => dataset(g, a).map(SenseOut::Dataset),
        SenseCommand::Train(a) => train(a).map(SenseOut::Train),
        SenseCommand::Eval(a) => eval(a).map(SenseOut::Eval),
    }
}

fn load_data(path: &Path) -> Result<Dataset> {
    let bytes = io::read_file(path, "--data")?;
    Dataset::read_csv(bytes.as_slice()).with_context(|| format!("--data {}", path.display()))
}

fn dataset(g: &Globals, a: &DatasetArgs) -> Result<DatasetOut> {
    let robot = g.robot(DEFAULT_ROBOT)?;
    let Some(sec) = robot.sections().get(a.section) else {
        bail!(
            "--section {}: the robot has {} section(s), numbered from 0",
            a.section,
            robot.sections().len()
        );
    };
    if !(0.0..=MAX_NOISE).contains(&a.noise) {
        bail!(
            "--noise {}: must be 0 to {} (times the default noise)",
            Shown(a.noise),
            Shown(MAX_NOISE)
        );
    }
    let mut settings = DatasetSettings {
        section: sec.clone(),
        seed: a.seed,
        module: a.module,
        fabrication_seed: a.fabrication_seed,
        load: a.load.then(dissertation::fig_4_5_load_cases),
        ..DatasetSettings::default()
    };
    settings.noise.scale = a.noise;
    if a.test_sweep {
        settings.sweep = dissertation::test_sweep();
    }
    if a.nominal {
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
    io::check_finite(&data.samples, "the dataset")?;
    let mut csv = Vec::new();
    data.write_csv(&mut csv)?;
    io::write_file(&a.output, "--output", &csv)?;
    let load_samples = data.of_kind(SampleKind::Load).len();
    Ok(DatasetOut {
        file: a.output.display().to_string(),
        samples: data.len(),
        sweep_samples: data.len() - load_samples,
        load_samples,
        duration_s: data.samples.last().map_or(0.0, |s| s.time_s),
        section: a.section,
        module: a.module,
    })
}

fn train(a: &TrainArgs) -> Result<TrainOut> {
    if a.epochs > MAX_EPOCHS {
        bail!("--epochs {}: must be at most {MAX_EPOCHS}", a.epochs);
    }
    let train = load_data(&a.data)?.of_kind(SampleKind::Sweep);
    let fs = a.features;
    let (m, report) = match a.model {
        ModelKind::Knn => {
            let settings = KnnSettings {
                k: a.k,
                distance: a.distance,
                ..KnnSettings::default()
            };
            (ShapeModel::Knn(Knn::train(&train, fs, settings)?), None)
        }
        ModelKind::Mlp => {
            let mut settings = cc_sensing::MlpSettings {
                epochs: a.epochs,
                max_samples: (a.max_samples > 0).then_some(a.max_samples),
                seed: a.seed,
                ..dissertation::table_4_1_mlp(fs)
            };
            if let Some(h) = &a.hidden {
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
    io::write_json_file(&a.output, "--output", &m)?;
    Ok(TrainOut {
        file: a.output.display().to_string(),
        model: m.kind(),
        features: fs.name(),
        samples: report.map_or(train.len(), |r| r.samples),
        training: report,
    })
}

fn eval(a: &EvalArgs) -> Result<EvalOut> {
    let text = io::read_text(&a.model, "--model")?;
    let m =
        ShapeModel::from_json(&text).with_context(|| format!("--model {}", a.model.display()))?;
    let all = load_data(&a.data)?;
    let test = match a.samples {
        Which::Sweep => all.of_kind(SampleKind::Sweep),
        Which::Load => all.of_kind(SampleKind::Load),
        Which::All => all,
    };
    if test.is_empty() {
        bail!(
            "--data {}: no samples of the kind --samples asks for",
            a.data.display()
        );
    }
    let r = evaluate(&m, &test.samples);
    let out = EvalOut {
        rms: RmsOut {
            s_m: r.s_m,
            theta_rad: r.theta_rad,
            phi_rad: r.phi_rad,
            kappa_per_m: r.kappa_per_m,
        },
        samples: r.samples,
        model: m.kind(),
        features: m.features().name(),
    };
    io::check_finite(&out, "the errors")?;
    if let Some(svg) = &a.plot {
        let what = format!("{} {}", m.kind(), m.features().name());
        let panels = dissertation::prediction_panels(
            &what,
            "sample",
            &test.samples,
            &m.estimate_batch(&test.samples),
        );
        let text = cc_toolkit::plot::line_panels_svg((1500, 380), 3, &panels)?;
        io::write_file(svg, "--plot", text.as_bytes())?;
    }
    Ok(out)
}
