//! `cctk classify train|predict`: shape classification from simulated wraps (section 5.2).

use crate::Globals;
use crate::common::{DEFAULT_WRAP_ROBOT, MAX_WRAPS, WrapOptions, WrapRequest};
use crate::io;
use anyhow::{Context, Result, bail};
use cc_kinematics::{Real, Robot};
use cc_planning::WrapMode;
use cc_planning::classify::{
    Perturbation, ShapeClassifier, SvmSettings, WrapDatasetSettings, simulate_dataset, trial,
};
use cc_planning::objects::ObjectFamilies;
use rand::SeedableRng;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Instant;

/// Most simulated objects of one class in `classify train`: 1000 (the default trains on 26
/// in all; each object is a few wraps of tens of milliseconds).
const MAX_OBJECTS: usize = 1000;

/// `cctk classify` and its subcommand.
#[derive(Debug, clap::Args)]
pub(crate) struct ClassifyArgs {
    #[command(subcommand)]
    action: ClassifyAction,
}

#[derive(Debug, clap::Subcommand)]
enum ClassifyAction {
    /// Simulate wraps of random bottles, boxes and teapots and train a linear SVM on them.
    Train(TrainArgs),
    /// Wrap the object read from stdin in simulation and classify it.
    Predict(PredictArgs),
}

#[derive(Debug, clap::Args)]
struct TrainArgs {
    /// Where to write the model (JSON).
    #[arg(long)]
    out: PathBuf,
    /// Wrap mode of the training wraps.
    #[arg(long, value_enum, default_value = "planar")]
    mode: WrapMode,
    /// Wraps per object, 1 to 100 (default 1 planar, 3 spatial).
    #[arg(long)]
    wraps: Option<usize>,
    /// Simulated bottles, at most 1000.
    #[arg(long, default_value_t = 10)]
    bottles: usize,
    /// Simulated boxes, at most 1000.
    #[arg(long, default_value_t = 10)]
    boxes: usize,
    /// Simulated teapots, at most 1000.
    #[arg(long, default_value_t = 6)]
    teapots: usize,
    /// Seed of the simulated objects.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// SVM soft-margin penalty C.
    #[arg(long, default_value_t = 1.0)]
    c: Real,
}

#[derive(Debug, clap::Args)]
struct PredictArgs {
    /// Model written by `classify train`.
    #[arg(long)]
    model: PathBuf,
    #[command(flatten)]
    options: WrapOptions,
}

/// What `classify train` prints.
#[derive(Serialize)]
pub(crate) struct TrainOut {
    model: String,
    examples: [usize; 3],
    features: usize,
    mode: WrapMode,
    wraps_per_object: usize,
    train_time_s: Real,
}

/// What `classify predict` prints.
#[derive(Serialize)]
pub(crate) struct PredictOut {
    class: &'static str,
    probabilities: BTreeMap<String, Real>,
    wraps: usize,
    stops: Vec<&'static str>,
    plan_time_us: Real,
}

/// The output of the subcommand run.
#[derive(Serialize)]
#[serde(untagged)]
pub(crate) enum ClassifyOut {
    Train(TrainOut),
    Predict(PredictOut),
}

/// Runs `cctk classify …`.
pub(crate) fn run(g: &Globals, a: &ClassifyArgs) -> Result<ClassifyOut> {
    match &a.action {
        ClassifyAction::Train(o) => train(g, o).map(ClassifyOut::Train),
        ClassifyAction::Predict(o) => predict(g, o).map(ClassifyOut::Predict),
    }
}

fn train(g: &Globals, o: &TrainArgs) -> Result<TrainOut> {
    for (option, n) in [
        ("--bottles", o.bottles),
        ("--boxes", o.boxes),
        ("--teapots", o.teapots),
    ] {
        if n > MAX_OBJECTS {
            bail!("{option} {n}: must be at most {MAX_OBJECTS}");
        }
    }
    let robot = g.robot(DEFAULT_WRAP_ROBOT)?;
    let mut settings = match o.mode {
        WrapMode::Planar => WrapDatasetSettings::default(),
        WrapMode::Spatial => WrapDatasetSettings::spatial(),
    };
    if let Some(w) = o.wraps {
        if w == 0 || w > MAX_WRAPS {
            bail!("--wraps {w}: must be 1 to {MAX_WRAPS}");
        }
        settings.wraps = w;
    }
    let svm = SvmSettings {
        c: o.c,
        ..SvmSettings::default()
    };
    let counts = [o.bottles, o.boxes, o.teapots];
    let total: usize = counts.iter().sum();
    let bar = crate::progress::bar(total as u64, "simulated wraps");
    let start = Instant::now();
    let noise = Perturbation {
        position: 0.005,
        yaw: 0.1,
        ..Perturbation::none()
    };
    let trials = simulate_dataset(
        &robot,
        &ObjectFamilies::default(),
        counts,
        &settings,
        &noise,
        o.seed,
        |done, _| bar.set_position(done as u64),
    )?;
    bar.finish_and_clear();
    let model =
        ShapeClassifier::train_on(&trials, settings, Some(robot.description().clone()), svm)?;
    io::write_json_file(&o.out, "--out", &model)?;
    Ok(TrainOut {
        model: o.out.display().to_string(),
        examples: counts,
        features: settings.descriptor.len(),
        mode: o.mode,
        wraps_per_object: settings.wraps,
        train_time_s: start.elapsed().as_secs_f64(),
    })
}

fn predict(g: &Globals, o: &PredictArgs) -> Result<PredictOut> {
    let text = io::read_text(&o.model, "--model")?;
    let model = ShapeClassifier::from_json(&text)
        .with_context(|| format!("--model {}", o.model.display()))?;
    let req = WrapRequest::read()?;
    let n = req.wraps()?;
    if req.mode != model.dataset.mode {
        bail!(
            "stdin: `mode` {:?}: the model was trained on {:?} wraps",
            req.mode,
            model.dataset.mode
        );
    }
    // The robot the model was trained with, unless --robot overrides it.
    let robot = match (&g.robot, &model.robot) {
        (Some(_), _) => g.robot(DEFAULT_WRAP_ROBOT)?,
        (None, Some(d)) => {
            let r = Robot::new(d.clone()).context("the model's robot")?;
            if r.sections().len() > crate::MAX_SECTIONS {
                bail!(
                    "--model {}: its robot has {} sections: at most {}",
                    o.model.display(),
                    r.sections().len(),
                    crate::MAX_SECTIONS
                );
            }
            r
        }
        (None, None) => Robot::preset(DEFAULT_WRAP_ROBOT)?,
    };
    let mut settings = model.dataset;
    settings.wraps = n;
    settings.wrap = o.options.settings(req.mode)?;
    let mut rng = rand::rngs::StdRng::seed_from_u64(o.options.seed());
    let start = Instant::now();
    let t = trial(
        &robot,
        &req.object,
        &settings,
        &Perturbation::none(),
        &mut rng,
    )?;
    let plan_time_us = start.elapsed().as_secs_f64() * 1e6;
    let p = model.predict(&t.descriptor)?;
    Ok(PredictOut {
        class: p.class.name(),
        probabilities: p.probabilities,
        wraps: t.wraps.len(),
        stops: t.wraps.iter().map(|w| w.stop.name()).collect(),
        plan_time_us,
    })
}
