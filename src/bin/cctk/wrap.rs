//! `cctk wrap` and `cctk classify`: touch-based wraps and shape classification (section 5.2).

use crate::kinematics::{print_json, read_stdin};
use anyhow::{Context, Result, bail};
use cc_kinematics::{ArcParams, Real, Robot};
use cc_planning::classify::{
    Perturbation, ShapeClassifier, SvmSettings, WrapDatasetSettings, simulate_dataset, trial,
};
use cc_planning::objects::ObjectFamilies;
use cc_planning::{TouchPlacement, Wrap, WrapMode, WrapObject, WrapProblem, WrapSettings};
use rand::SeedableRng;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Robot of the wrap commands when `--robot` is not given.
pub(crate) const DEFAULT_ROBOT: &str = "wrap-arm";

/// Wrap mode on the command line and in requests.
#[derive(Clone, Copy, Debug, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub(crate) enum Mode {
    /// Every section wraps in the base x–z plane.
    Planar,
    /// The first section lifts the others; several wrapping planes.
    Spatial,
}

impl From<Mode> for WrapMode {
    fn from(m: Mode) -> Self {
        match m {
            Mode::Planar => Self::Planar,
            Mode::Spatial => Self::Spatial,
        }
    }
}

/// Touch-sensor placement on the command line.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub(crate) enum Sensor {
    /// Mid-section (the 3-section arm).
    Middle,
    /// At the distal end (the 4-section arm).
    Distal,
}

/// Options shared by `wrap` and `classify predict`.
#[derive(Clone, Debug, clap::Args)]
pub(crate) struct WrapOptions {
    /// Seed of the missed-touch draws.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Probability that a touch reading misses a true contact.
    #[arg(long, default_value_t = 0.0)]
    miss_probability: Real,
    /// Where each section's touch sensor sits [default: middle for planar wraps, distal for
    /// spatial ones, as on the dissertation's 3- and 4-section arms].
    #[arg(long, value_enum)]
    sensor: Option<Sensor>,
}

impl WrapOptions {
    fn settings(&self, mode: Mode) -> WrapSettings {
        let mut s = WrapSettings::default();
        s.touch.miss_probability = self.miss_probability;
        s.touch.placement = match (self.sensor, mode) {
            (Some(Sensor::Middle), _) | (None, Mode::Planar) => TouchPlacement::Middle,
            (Some(Sensor::Distal), _) | (None, Mode::Spatial) => TouchPlacement::Distal,
        };
        s
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct WrapRequest {
    object: WrapObject,
    #[serde(default = "planar")]
    mode: Mode,
    #[serde(default)]
    wraps: Option<usize>,
}

fn planar() -> Mode {
    Mode::Planar
}

const REQUEST: &str = "a wrap request {\"object\":{\"kind\":\"bottle\"|\"box\"|\"teapot\",..},\"mode\":\"planar\"|\"spatial\",\"wraps\":N}";

#[derive(Serialize)]
struct StepOut<'a> {
    commanded: &'a [ArcParams],
    actual: &'a [ArcParams],
    contacts: &'a [bool],
    sensed: &'a [bool],
}

#[derive(Serialize)]
struct WrapOut<'a> {
    #[serde(skip_serializing_if = "Option::is_none")]
    lift: Option<Real>,
    stop: &'static str,
    configurations: usize,
    final_commanded: &'a [ArcParams],
    final_actual: &'a [ArcParams],
    contacts: &'a [bool],
    steps: Vec<StepOut<'a>>,
}

fn wrap_out(w: &Wrap) -> WrapOut<'_> {
    let last = w.last();
    WrapOut {
        lift: w.lift,
        stop: w.stop.name(),
        configurations: w.steps.len(),
        final_commanded: &last.commanded,
        final_actual: &last.actual,
        contacts: &last.contacts,
        steps: w
            .steps
            .iter()
            .map(|s| StepOut {
                commanded: &s.commanded,
                actual: &s.actual,
                contacts: &s.contacts,
                sensed: &s.sensed,
            })
            .collect(),
    }
}

fn wraps_count(req: &WrapRequest) -> Result<usize> {
    let n = req.wraps.unwrap_or(match req.mode {
        Mode::Planar => 1,
        Mode::Spatial => 3,
    });
    if n == 0 || n > 100 {
        bail!("wraps must be in 1..=100, got {n}");
    }
    Ok(n)
}

/// `cctk wrap`.
pub(crate) fn wrap(
    robot: &Robot,
    options: &WrapOptions,
    plot: Option<&Path>,
    pretty: bool,
) -> Result<()> {
    let req: WrapRequest = read_stdin(REQUEST)?;
    let n = wraps_count(&req)?;
    let problem = WrapProblem::new(
        robot.clone(),
        &req.object,
        req.mode.into(),
        options.settings(req.mode),
    )
    .context("wrap")?;
    let mut rng = rand::rngs::StdRng::seed_from_u64(options.seed);
    let start = Instant::now();
    let wraps = problem.wraps(n, &mut rng).context("wrap")?;
    let plan_time_us = start.elapsed().as_secs_f64() * 1e6;
    if let Some(path) = plot {
        let panel = cc_toolkit::plot::wrap_panel(&problem, &wraps, req.object.spec.class().name())?;
        cc_toolkit::plot::wrap_panels(path, (700, 700), 1, &[panel])?;
    }
    #[derive(Serialize)]
    struct Out<'a> {
        object: &'static str,
        mode: &'static str,
        wraps: Vec<WrapOut<'a>>,
        plan_time_us: Real,
    }
    let out = Out {
        object: req.object.spec.class().name(),
        mode: match req.mode {
            Mode::Planar => "planar",
            Mode::Spatial => "spatial",
        },
        wraps: wraps.iter().map(wrap_out).collect(),
        plan_time_us,
    };
    print_json(&serde_json::to_string(&out)?, pretty)
}

/// Options of `cctk classify train`.
#[derive(Clone, Debug, clap::Args)]
pub(crate) struct TrainOptions {
    /// Where to write the model (JSON).
    #[arg(long)]
    out: PathBuf,
    /// Wrap mode of the training wraps.
    #[arg(long, value_enum, default_value = "planar")]
    mode: Mode,
    /// Wraps per object (default 1 planar, 3 spatial).
    #[arg(long)]
    wraps: Option<usize>,
    /// Simulated bottles.
    #[arg(long, default_value_t = 10)]
    bottles: usize,
    /// Simulated boxes.
    #[arg(long, default_value_t = 10)]
    boxes: usize,
    /// Simulated teapots.
    #[arg(long, default_value_t = 6)]
    teapots: usize,
    /// Seed of the simulated objects.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// SVM soft-margin penalty C.
    #[arg(long, default_value_t = 1.0)]
    c: Real,
}

/// `cctk classify train`.
pub(crate) fn train(robot: &Robot, o: &TrainOptions, pretty: bool) -> Result<()> {
    let mut settings = match o.mode {
        Mode::Planar => WrapDatasetSettings::default(),
        Mode::Spatial => WrapDatasetSettings::spatial(),
    };
    if let Some(w) = o.wraps {
        if w == 0 || w > 100 {
            bail!("--wraps must be in 1..=100, got {w}");
        }
        settings.wraps = w;
    }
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
        robot,
        &ObjectFamilies::default(),
        counts,
        &settings,
        &noise,
        o.seed,
        |done, _| bar.set_position(done as u64),
    )?;
    bar.finish_and_clear();
    let model = ShapeClassifier::train_on(
        &trials,
        settings,
        Some(robot.description().clone()),
        SvmSettings {
            c: o.c,
            ..SvmSettings::default()
        },
    )?;
    std::fs::write(&o.out, model.to_json())
        .with_context(|| format!("writing {}", o.out.display()))?;
    #[derive(Serialize)]
    struct Out {
        model: String,
        examples: [usize; 3],
        features: usize,
        mode: &'static str,
        wraps_per_object: usize,
        train_time_s: Real,
    }
    let out = Out {
        model: o.out.display().to_string(),
        examples: counts,
        features: settings.descriptor.len(),
        mode: match o.mode {
            Mode::Planar => "planar",
            Mode::Spatial => "spatial",
        },
        wraps_per_object: settings.wraps,
        train_time_s: start.elapsed().as_secs_f64(),
    };
    print_json(&serde_json::to_string(&out)?, pretty)
}

/// `cctk classify predict`.
pub(crate) fn predict(
    robot: Option<&Robot>,
    model_path: &Path,
    options: &WrapOptions,
    pretty: bool,
) -> Result<()> {
    let text = std::fs::read_to_string(model_path)
        .with_context(|| format!("reading --model {}", model_path.display()))?;
    let model = ShapeClassifier::from_json(&text)
        .with_context(|| format!("--model {}", model_path.display()))?;
    let req: WrapRequest = read_stdin(REQUEST)?;
    let n = wraps_count(&req)?;
    let mode: WrapMode = req.mode.into();
    if mode != model.dataset.mode {
        bail!(
            "the model was trained on {:?} wraps; the request asks for {:?}",
            model.dataset.mode,
            mode
        );
    }
    // The robot the model was trained with, unless --robot overrides it.
    let robot = match (robot, &model.robot) {
        (Some(r), _) => r.clone(),
        (None, Some(d)) => Robot::new(d.clone()).context("the model's robot")?,
        (None, None) => Robot::preset(DEFAULT_ROBOT)?,
    };
    let mut settings = model.dataset;
    settings.wraps = n;
    settings.wrap = options.settings(req.mode);
    let mut rng = rand::rngs::StdRng::seed_from_u64(options.seed);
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
    #[derive(Serialize)]
    struct Out<'a> {
        class: &'static str,
        probabilities: &'a std::collections::BTreeMap<String, Real>,
        wraps: usize,
        stops: Vec<&'static str>,
        plan_time_us: Real,
    }
    let out = Out {
        class: p.class.name(),
        probabilities: &p.probabilities,
        wraps: t.wraps.len(),
        stops: t.wraps.iter().map(|w| w.stop.name()).collect(),
        plan_time_us,
    };
    print_json(&serde_json::to_string(&out)?, pretty)
}
