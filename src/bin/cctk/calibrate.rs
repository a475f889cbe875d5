//! `cctk calibrate` (fit a robot to a recording, write the calibrated description) and
//! `cctk calibrate eval` (a description against a recording).
//!
//! Self-contained: it writes its files itself, whole or not at all (temporary file beside the
//! target, then a rename), and refuses an output that is one of its inputs. When the shared
//! `io` module of the CLI restructure lands, its writer replaces [`write_atomic`].

use anyhow::{Context, Result, bail};
use cc_kinematics::{Real, Robot};
use cc_sensing::calibrate::{
    self, CalibrationSettings, Evaluation, Group, Loss, Model, PatternResidual, Recording,
};
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// `cctk calibrate [eval]`.
#[derive(Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub(crate) struct CalibrateArgs {
    #[command(subcommand)]
    command: Option<CalibrateCommand>,
    #[command(flatten)]
    fit: FitArgs,
}

#[derive(Debug, clap::Subcommand)]
enum CalibrateCommand {
    /// Evaluate a (calibrated) robot on a recording: RMSE, per pattern, predictions.
    Eval(EvalArgs),
}

/// Recording file formats.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum FormatArg {
    /// Tell by the header (`servo_*_mm` columns: ftdcr).
    Auto,
    /// opencr-mujoco's ftdcr recordings (mm).
    Ftdcr,
    /// The generic format of cc_sensing::calibrate (m).
    Generic,
}

#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum LossArg {
    Linear,
    Cauchy,
}

#[derive(Debug, clap::Args)]
struct FitArgs {
    /// Training recording (CSV).
    #[arg(long)]
    data: Option<PathBuf>,
    /// Format of the recordings.
    #[arg(long, value_enum, default_value = "auto")]
    format: FormatArg,
    /// Initial robot instead of --robot: fixed-length sections of these lengths (m, base first,
    /// comma separated), three tendons each routed from the base at 120° spacing.
    #[arg(long, value_delimiter = ',')]
    lengths: Option<Vec<Real>>,
    /// With --lengths: tendon distance from the backbone, m.
    #[arg(long, requires = "lengths")]
    tendon_distance: Option<Real>,
    /// With --lengths: the tracked marker's offset beyond the tip along the tool axis, m.
    #[arg(long, default_value_t = 0.0, requires = "lengths")]
    marker: Real,
    /// Recording of single-tendon pulls (labels `rep<k>_tendon<X>_id<Y>_pull`): derive the
    /// servo wiring and the hole angles from it (may be the training file itself).
    #[arg(long)]
    pulls: Option<PathBuf>,
    /// Parameter groups held fixed in addition to the defaults (marker, gain), comma
    /// separated: base_position, base_tilt, marker, hole_angle, radius, bending,
    /// tendon_compliance, axial_compliance, gain, offset, backlash.
    #[arg(long, value_delimiter = ',')]
    fix: Vec<String>,
    /// Default-fixed groups to fit after all (e.g. gain, with radius in --fix).
    #[arg(long, value_delimiter = ',')]
    free: Vec<String>,
    /// One play band per tendon instead of one shared band.
    #[arg(long)]
    per_tendon_backlash: bool,
    /// Loss.
    #[arg(long, value_enum, default_value = "linear")]
    loss: LossArg,
    /// Cauchy loss scale, m.
    #[arg(long, default_value_t = 3e-3)]
    loss_scale: Real,
    /// Levenberg–Marquardt iteration limit.
    #[arg(long, default_value_t = 100)]
    max_iterations: usize,
    /// Output: the calibrated robot description (JSON).
    #[arg(short, long)]
    output: Option<PathBuf>,
}

#[derive(Debug, clap::Args)]
struct EvalArgs {
    /// Recording (CSV).
    #[arg(long)]
    data: PathBuf,
    /// Format of the recording.
    #[arg(long, value_enum, default_value = "auto")]
    format: FormatArg,
    /// Also write the predicted tips (m, the data's frame): timestamp,pattern_label,tip_x,tip_y,tip_z.
    #[arg(long)]
    predictions: Option<PathBuf>,
}

/// An estimate's uncertainty.
#[derive(Debug, Serialize)]
struct Uncertainty {
    /// Gauss–Newton standard deviation (independent residuals).
    sd_gauss_newton: Real,
    /// Pattern-cluster sandwich standard deviation (the one to quote).
    sd_cluster: Real,
}

#[derive(Debug, Serialize)]
struct CorrelationOut {
    a: String,
    b: String,
    value: Real,
}

/// The output of `cctk calibrate`.
#[derive(Debug, Serialize)]
pub(crate) struct FitOut {
    train_rmse_m: Real,
    train_rmse_aligned_m: Real,
    /// Every parameter (fitted and fixed), SI.
    parameters: BTreeMap<String, Real>,
    /// The fitted parameters' uncertainties.
    uncertainty: BTreeMap<String, Uncertainty>,
    iterations: usize,
    fit_time_s: Real,
    status: calibrate::FitStatus,
    evaluations: usize,
    samples: usize,
    train_max_m: Real,
    fixed: Vec<String>,
    correlations: Vec<CorrelationOut>,
    condition_number: Real,
    per_pattern: BTreeMap<String, PatternResidual>,
    #[serde(skip_serializing_if = "Option::is_none")]
    wiring: Option<calibrate::Wiring>,
    output: String,
}

/// The output of `cctk calibrate eval`.
#[derive(Debug, Serialize)]
pub(crate) struct EvalOut {
    rmse_m: Real,
    rmse_aligned_m: Real,
    max_m: Real,
    samples: usize,
    per_pattern: BTreeMap<String, PatternResidual>,
    max_aligned_m: Real,
    mean_offset_m: [Real; 3],
    per_family: BTreeMap<String, PatternResidual>,
    #[serde(skip_serializing_if = "Option::is_none")]
    predictions: Option<String>,
}

/// Either output.
#[derive(Debug, Serialize)]
#[serde(untagged)]
pub(crate) enum CalibrateOut {
    Fit(Box<FitOut>),
    Eval(EvalOut),
}

fn read(path: &Path, format: FormatArg) -> Result<Recording> {
    let r = match format {
        FormatArg::Auto => Recording::read_any(path),
        FormatArg::Ftdcr => Recording::read_ftdcr(path),
        FormatArg::Generic => Recording::read_csv(path),
    };
    r.with_context(|| format!("--data {}", path.display()))
}

fn group(name: &str, flag: &str) -> Result<Group> {
    Group::from_name(name.trim()).with_context(|| {
        let known: Vec<&str> = Group::ALL.iter().map(|g| g.name()).collect();
        format!(
            "{flag}: unknown parameter group {name:?} (known: {})",
            known.join(", ")
        )
    })
}

/// Refuses `output` when it names one of `inputs` (same file after resolving links).
fn not_an_input(output: &Path, inputs: &[&Path]) -> Result<()> {
    let out = std::fs::canonicalize(output).ok();
    for i in inputs {
        let same = match (&out, std::fs::canonicalize(i).ok()) {
            (Some(a), Some(b)) => *a == b,
            _ => output == *i,
        };
        if same {
            bail!(
                "output {} is also an input; refusing to overwrite it",
                output.display()
            );
        }
    }
    Ok(())
}

/// Writes `text` to `path` whole or not at all: a temporary file beside it, then a rename.
fn write_atomic(path: &Path, text: &str) -> Result<()> {
    let name = path
        .file_name()
        .with_context(|| format!("{} is not a file name", path.display()))?;
    let tmp = path.with_file_name(format!(
        ".{}.tmp{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    std::fs::write(&tmp, text).with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| {
        let _ = std::fs::remove_file(&tmp);
        format!("renaming {} to {}", tmp.display(), path.display())
    })
}

fn finite(what: &str, v: Real) -> Result<Real> {
    if v.is_finite() {
        Ok(v)
    } else {
        bail!("{what} is {v}: the fit is degenerate (hold more parameters fixed with --fix)")
    }
}

/// Runs `cctk calibrate` (fit) or `cctk calibrate eval`; `robot` is the global `--robot`.
pub(crate) fn run(args: &CalibrateArgs, robot: Option<&str>) -> Result<CalibrateOut> {
    match &args.command {
        Some(CalibrateCommand::Eval(e)) => Ok(CalibrateOut::Eval(eval(e, robot)?)),
        None => Ok(CalibrateOut::Fit(Box::new(fit(&args.fit, robot)?))),
    }
}

fn fit(a: &FitArgs, robot_arg: Option<&str>) -> Result<FitOut> {
    let data = a.data.as_deref().context("--data is required")?;
    let output = a
        .output
        .as_deref()
        .context("-o/--output is required (the calibrated robot description)")?;
    let mut inputs: Vec<&Path> = vec![data];
    if let Some(p) = &a.pulls {
        inputs.push(p);
    }
    if let Some(r) = robot_arg {
        inputs.push(Path::new(r));
    }
    not_an_input(output, &inputs)?;
    let initial = match (&a.lengths, robot_arg) {
        (Some(_), Some(_)) => bail!("give --robot or --lengths, not both"),
        (Some(l), None) => {
            let d = a
                .tendon_distance
                .context("--lengths needs --tendon-distance (m)")?;
            calibrate::nominal_robot(l, d, a.marker).context("--lengths/--tendon-distance")?
        }
        (None, Some(r)) => Robot::from_preset_or_file(r).context("--robot")?,
        (None, None) => bail!(
            "give the initial robot: --robot FILE|PRESET, or --lengths L1,L2,.. --tendon-distance D"
        ),
    };
    let train = read(data, a.format)?;
    let (model, wiring) = match &a.pulls {
        Some(p) => {
            let pulls = read(p, a.format).with_context(|| format!("--pulls {}", p.display()))?;
            let w = calibrate::derive_wiring(&pulls, &initial)
                .with_context(|| format!("--pulls {}", p.display()))?;
            (Model::with_wiring(&initial, &w)?, Some(w))
        }
        None => (Model::new(&initial)?, None),
    };
    let mut settings = CalibrationSettings {
        shared_backlash: !a.per_tendon_backlash,
        max_iterations: a.max_iterations,
        loss: match a.loss {
            LossArg::Linear => Loss::Linear,
            LossArg::Cauchy => Loss::Cauchy {
                scale: a.loss_scale,
            },
        },
        ..Default::default()
    };
    for f in &a.free {
        let g = group(f, "--free")?;
        settings.fixed.retain(|x| *x != g);
    }
    for f in &a.fix {
        let g = group(f, "--fix")?;
        if !settings.fixed.contains(&g) {
            settings.fixed.push(g);
        }
    }
    let c = calibrate::calibrate(&model, &train, &settings)?;
    let robot = c.model.robot().context("the calibrated description")?;
    let json = serde_json::to_string_pretty(robot.description())?;
    write_atomic(output, &(json + "\n"))?;
    let mut parameters = BTreeMap::new();
    let mut uncertainty = BTreeMap::new();
    for p in &c.parameters {
        parameters.insert(p.name.clone(), finite(&p.name, p.value)?);
        if !p.fixed {
            uncertainty.insert(
                p.name.clone(),
                Uncertainty {
                    sd_gauss_newton: finite(&format!("sd of {}", p.name), p.sd_gauss_newton)?,
                    sd_cluster: finite(&format!("cluster sd of {}", p.name), p.sd_cluster)?,
                },
            );
        }
    }
    Ok(FitOut {
        train_rmse_m: c.train.rmse_m,
        train_rmse_aligned_m: c.train.rmse_aligned_m,
        parameters,
        uncertainty,
        iterations: c.iterations,
        fit_time_s: c.fit_time_s,
        status: c.status,
        evaluations: c.evaluations,
        samples: c.train.samples,
        train_max_m: c.train.max_m,
        fixed: settings.fixed.iter().map(|g| g.name().to_owned()).collect(),
        correlations: c
            .correlations
            .iter()
            .map(|k| CorrelationOut {
                a: k.a.clone(),
                b: k.b.clone(),
                value: k.value,
            })
            .collect(),
        condition_number: finite("the condition number of JᵀJ", c.condition_number)?,
        per_pattern: c.train.per_pattern.clone(),
        wiring,
        output: output.display().to_string(),
    })
}

fn eval(a: &EvalArgs, robot_arg: Option<&str>) -> Result<EvalOut> {
    let robot_arg = robot_arg.context("--robot CALIBRATED.json is required")?;
    if let Some(p) = &a.predictions {
        not_an_input(p, &[&a.data, Path::new(robot_arg)])?;
    }
    let robot = Robot::from_preset_or_file(robot_arg).context("--robot")?;
    let model = Model::new(&robot).context("--robot")?;
    let rec = read(&a.data, a.format)?;
    let e: Evaluation = model.evaluate(&rec)?;
    if let Some(p) = &a.predictions {
        let mut s = String::from("timestamp,pattern_label,tip_x,tip_y,tip_z\n");
        for (i, t) in e.predictions.iter().enumerate() {
            let _ = writeln!(
                s,
                "{},{},{},{},{}",
                rec.timestamps[i], rec.labels[i], t.x, t.y, t.z
            );
        }
        write_atomic(p, &s)?;
    }
    Ok(EvalOut {
        rmse_m: e.rmse_m,
        rmse_aligned_m: e.rmse_aligned_m,
        max_m: e.max_m,
        samples: e.samples,
        per_pattern: e.per_pattern,
        max_aligned_m: e.max_aligned_m,
        mean_offset_m: e.mean_offset_m,
        per_family: e.per_family,
        predictions: a.predictions.as_ref().map(|p| p.display().to_string()),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_groups_name_the_flag_and_the_known_ones() {
        let e = group("radious", "--fix").unwrap_err().to_string();
        assert!(e.contains("--fix") && e.contains("radius"), "{e}");
        assert_eq!(group(" offset", "--fix").unwrap(), Group::Offset);
    }
}
