//! Shape-based object classification from wraps: chord histograms and a linear SVM with
//! class probabilities (section 5.2.4).
//!
//! # Model
//! One linear SVM per class against the others (one-vs-rest), trained with `linfa-svm`'s SMO
//! solver on standardised descriptors (each feature centred and scaled by its training
//! standard deviation; constant features are left unscaled). Each SVM's decision value
//! `f = w·x − ρ` becomes a probability by Platt scaling, `P = 1 / (1 + exp(A f + B))`, with
//! `A, B` fitted by `linfa`'s Newton method on **cross-validated** decision values (5 folds),
//! as Platt recommends (decision values on the training set itself sit beyond the margins and
//! make the probabilities overconfident). The three one-vs-rest probabilities are normalised
//! to sum to one; the prediction is the most probable class. (The dissertation used a linear
//! SVM with probabilities without saying how they were made.)
//!
//! The trained model is a plain serde struct — weights, offsets, Platt coefficients, the
//! standardisation and the settings the descriptors were made with — so a model trained in
//! simulation can be saved and used later ([`ShapeClassifier::to_json`],
//! [`ShapeClassifier::from_json`]).
//!
//! # Data
//! [`simulate_dataset`] draws objects from [`ObjectFamilies`], places each at the default
//! placement perturbed by [`Perturbation`] (position and yaw of the object, missed touches,
//! and noise on the measured final shape, as a tracker would report it), wraps it
//! [`WrapDatasetSettings::wraps`] times and accumulates the chords of the final shapes into one
//! descriptor per object.

use crate::descriptor::{ChordHistogram, DescriptorSettings};
use crate::error::{PlanError, at_least_one};
use crate::objects::{ObjectClass, ObjectFamilies, ObjectSpec, WrapObject};
use crate::wrap::{Wrap, WrapMode, WrapProblem, WrapSettings};
use cc_kinematics::nalgebra::{Rotation3, Translation3, Vector3};
use cc_kinematics::param;
use cc_kinematics::{ArcParams, Pose, Real, Robot};
use linfa::composing::platt_scaling::{PlattParams, platt_newton_method};
use linfa::prelude::*;
use linfa_svm::Svm;
use ndarray::{Array1, Array2};
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Which shape the descriptor is made from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ShapeSource {
    /// The shape the arm reached (as motion capture measures it; section 5.2.8).
    Actual,
    /// The shape the planner commanded (section 5.2.5 used these).
    Commanded,
}

/// Random disturbances of one simulated trial. Standard deviations; zero disables.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Perturbation {
    /// Object position noise in each base axis, m.
    pub position: Real,
    /// Object yaw noise about its vertical axis, rad.
    pub yaw: Real,
    /// Half-width of an additional uniform yaw about the vertical axis, rad (`π`: any
    /// orientation).
    pub yaw_spread: Real,
    /// Probability that a touch reading misses a true contact.
    pub miss_probability: Real,
    /// Noise on each measured section length, m.
    pub shape_length: Real,
    /// Noise on each measured section bend angle, rad.
    pub shape_bend: Real,
}

impl Default for Perturbation {
    fn default() -> Self {
        Self::none()
    }
}

impl Perturbation {
    /// No disturbance.
    pub const fn none() -> Self {
        Self {
            position: 0.0,
            yaw: 0.0,
            yaw_spread: 0.0,
            miss_probability: 0.0,
            shape_length: 0.0,
            shape_bend: 0.0,
        }
    }

    /// The evaluation's disturbances: 5 mm and 5° on the object, 10 % missed touches, 1 mm
    /// and 1° on the measured shape.
    pub const fn evaluation() -> Self {
        Self {
            position: 0.005,
            yaw: 5.0 * std::f64::consts::PI / 180.0,
            yaw_spread: 0.0,
            miss_probability: 0.1,
            shape_length: 0.001,
            shape_bend: std::f64::consts::PI / 180.0,
        }
    }

    fn validate(&self) -> Result<(), PlanError> {
        param::non_negative("position", self.position)?;
        param::non_negative("yaw", self.yaw)?;
        param::non_negative("yaw_spread", self.yaw_spread)?;
        param::non_negative("shape_length", self.shape_length)?;
        param::non_negative("shape_bend", self.shape_bend)?;
        param::fraction("miss_probability", self.miss_probability)?;
        Ok(())
    }
}

/// How descriptors are made from wraps.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct WrapDatasetSettings {
    /// Planar or spatial wraps.
    pub mode: WrapMode,
    /// Wraps per object, accumulated into one descriptor.
    pub wraps: usize,
    /// Planner settings.
    pub wrap: WrapSettings,
    /// Descriptor resolution.
    pub descriptor: DescriptorSettings,
    /// Actual or commanded final shapes.
    pub source: ShapeSource,
}

impl Default for WrapDatasetSettings {
    fn default() -> Self {
        Self {
            mode: WrapMode::Planar,
            wraps: 1,
            wrap: WrapSettings::default(),
            descriptor: DescriptorSettings::default(),
            source: ShapeSource::Actual,
        }
    }
}

impl WrapDatasetSettings {
    /// The dissertation's spatial setting: three wraps per object (section 5.2.8), touch
    /// sensors at the sections' distal ends as on the 4-section arm (section 5.2.2).
    pub fn spatial() -> Self {
        let mut wrap = WrapSettings::default();
        wrap.touch.placement = crate::wrap::TouchPlacement::Distal;
        Self {
            mode: WrapMode::Spatial,
            wraps: 3,
            wrap,
            ..Self::default()
        }
    }
}

/// One simulated trial: an object, its wraps and the descriptor.
#[derive(Clone, Debug)]
pub struct Trial {
    /// The object.
    pub object: ObjectSpec,
    /// Its class.
    pub class: ObjectClass,
    /// Where it stood (base ← object, after the perturbation).
    pub pose: Pose,
    /// The wraps.
    pub wraps: Vec<Wrap>,
    /// The descriptor accumulated over the wraps.
    pub descriptor: Vec<Real>,
}

/// A zero-mean Gaussian draw of standard deviation `sigma`; nothing is drawn for `sigma = 0`,
/// so a disabled disturbance leaves the random stream of the others unchanged.
fn gauss<R: Rng + ?Sized>(rng: &mut R, sigma: Real) -> Real {
    if sigma == 0.0 {
        return 0.0;
    }
    let z: Real = StandardNormal.sample(rng);
    sigma * z
}

/// Wraps `object` (its pose, or the default placement perturbed by `noise`) and makes its
/// descriptor.
pub fn trial<R: Rng + ?Sized>(
    robot: &Robot,
    object: &WrapObject,
    settings: &WrapDatasetSettings,
    noise: &Perturbation,
    rng: &mut R,
) -> Result<Trial, PlanError> {
    noise.validate()?;
    at_least_one("wraps", settings.wraps)?;
    let nominal = match object.pose {
        Some(p) => p,
        None => WrapProblem::default_placement(robot, &object.spec, settings.mode)?,
    };
    let jitter = Pose::from_parts(
        Translation3::from(Vector3::new(
            gauss(rng, noise.position),
            gauss(rng, noise.position),
            gauss(rng, noise.position),
        )),
        Rotation3::identity(),
    );
    let yaw = Pose::from_parts(
        Translation3::identity(),
        Rotation3::from_axis_angle(
            &Vector3::z_axis(),
            gauss(rng, noise.yaw) + noise.yaw_spread * (2.0 * rng.random::<Real>() - 1.0),
        ),
    );
    let mut wrap_settings = settings.wrap;
    wrap_settings.touch.miss_probability =
        1.0 - (1.0 - wrap_settings.touch.miss_probability) * (1.0 - noise.miss_probability);
    // A perturbed object that overlaps the arm's start is moved away from the arm (base +x)
    // in 5 mm steps, as an experimenter placing it would.
    let mut shift = 0.0;
    let problem = loop {
        let away = Pose::from_parts(Translation3::new(shift, 0.0, 0.0), Rotation3::identity());
        let pose = away * jitter * nominal * yaw;
        let placed = WrapObject {
            spec: object.spec.clone(),
            pose: Some(pose),
        };
        match WrapProblem::new(robot.clone(), &placed, settings.mode, wrap_settings) {
            Err(PlanError::StartCollision { .. }) if shift < 0.2 => shift += 0.005,
            other => break (other?, pose),
        }
    };
    let (problem, pose) = problem;
    let wraps = problem.wraps(settings.wraps, rng)?;
    let first = usize::from(settings.mode == WrapMode::Spatial);
    let mut hist = ChordHistogram::for_robot(settings.descriptor, robot, first)?;
    for w in &wraps {
        let last = w.last();
        let shape = match settings.source {
            ShapeSource::Actual => &last.actual,
            ShapeSource::Commanded => &last.commanded,
        };
        let measured: Vec<ArcParams> = shape
            .iter()
            .zip(robot.sections())
            .map(|(a, sec)| {
                let s = (a.length + gauss(rng, noise.shape_length)).max(1e-3);
                let th = (a.bend_angle() + gauss(rng, noise.shape_bend))
                    .clamp(0.0, sec.bend_max.max(a.bend_angle()));
                ArcParams::from_bend_angle(s, th, a.bend_direction)
            })
            .collect();
        hist.add_shape(robot, &measured, first)?;
    }
    Ok(Trial {
        class: object.spec.class(),
        pose,
        object: object.spec.clone(),
        wraps,
        descriptor: hist.descriptor(),
    })
}

/// Simulates `counts[c]` random objects of each class `c` (in [`ObjectClass::ALL`] order),
/// seeded, each with one [`trial`].
pub fn simulate_dataset(
    robot: &Robot,
    families: &ObjectFamilies,
    counts: [usize; 3],
    settings: &WrapDatasetSettings,
    noise: &Perturbation,
    seed: u64,
    mut progress: impl FnMut(usize, usize),
) -> Result<Vec<Trial>, PlanError> {
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let total: usize = counts.iter().sum();
    let mut out = Vec::with_capacity(total);
    for (class, &n) in ObjectClass::ALL.iter().zip(&counts) {
        for _ in 0..n {
            let spec = families.sample(*class, &mut rng);
            out.push(trial(
                robot,
                &WrapObject::new(spec),
                settings,
                noise,
                &mut rng,
            )?);
            progress(out.len(), total);
        }
    }
    Ok(out)
}

/// Errors of training and prediction.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ClassifyError {
    /// Planning or descriptor input was invalid.
    #[error(transparent)]
    Plan(#[from] PlanError),
    /// Training needs at least two examples of every class.
    #[error("training needs at least 2 examples of every class; {class} has {count}")]
    TooFewExamples {
        /// The class.
        class: &'static str,
        /// How many it has.
        count: usize,
    },
    /// A descriptor has the wrong length or a non-finite entry.
    #[error("descriptor {index}: {reason}")]
    Descriptor {
        /// Which one.
        index: usize,
        /// What is wrong.
        reason: String,
    },
    /// The SVM solver or Platt fit failed.
    #[error("SVM training failed: {0}")]
    Svm(String),
    /// A saved model could not be read.
    #[error("invalid model: {0}")]
    Model(String),
}

/// One class's linear SVM and its Platt coefficients.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LinearSvm {
    /// Weights on the standardised descriptor.
    pub weights: Vec<Real>,
    /// Offset: the decision value is `w·x − rho`.
    pub rho: Real,
    /// Platt `A`.
    pub platt_a: Real,
    /// Platt `B`.
    pub platt_b: Real,
}

impl LinearSvm {
    fn decision(&self, x: &[Real]) -> Real {
        self.weights.iter().zip(x).map(|(w, v)| w * v).sum::<Real>() - self.rho
    }

    fn probability(&self, x: &[Real]) -> Real {
        let f = self.platt_a * self.decision(x) + self.platt_b;
        if f >= 0.0 {
            (-f).exp() / (1.0 + (-f).exp())
        } else {
            1.0 / (1.0 + f.exp())
        }
    }
}

/// A class prediction with probabilities.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Prediction {
    /// The most probable class.
    pub class: ObjectClass,
    /// Probability of every class (they sum to one), keyed by class name.
    pub probabilities: BTreeMap<String, Real>,
}

/// Training settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SvmSettings {
    /// Soft-margin penalty `C`.
    pub c: Real,
    /// Folds of the cross-validation that feeds the Platt fit.
    pub platt_folds: usize,
}

impl SvmSettings {
    /// Checks `c` (positive and finite) and `platt_folds` (at least 2).
    ///
    /// # Errors
    /// [`PlanError::Setting`] naming the field.
    pub fn validate(&self) -> Result<(), PlanError> {
        param::positive("c", self.c)?;
        if self.platt_folds < 2 {
            return Err(PlanError::Setting {
                name: "platt_folds",
                value: self.platt_folds as Real,
                reason: "must be at least 2",
            });
        }
        Ok(())
    }
}

impl Default for SvmSettings {
    fn default() -> Self {
        Self {
            c: 1.0,
            platt_folds: 5,
        }
    }
}

/// A trained classifier with the settings its descriptors need.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShapeClassifier {
    /// How the training descriptors were made (use the same for prediction).
    pub dataset: WrapDatasetSettings,
    /// The robot it was trained with.
    pub robot: Option<cc_kinematics::RobotDescription>,
    /// Feature means (standardisation).
    pub mean: Vec<Real>,
    /// Feature scales (standardisation).
    pub scale: Vec<Real>,
    /// One model per class, in [`ObjectClass::ALL`] order.
    pub models: Vec<LinearSvm>,
    /// Training settings.
    pub svm: SvmSettings,
}

fn fit_binary(x: &Array2<Real>, y: &[bool], c: Real) -> Result<LinearSvm, ClassifyError> {
    let ds = Dataset::new(x.clone(), Array1::from(y.to_vec()));
    let svm = Svm::<Real, bool>::params()
        .pos_neg_weights(c, c)
        .linear_kernel()
        .fit(&ds)
        .map_err(|e| ClassifyError::Svm(e.to_string()))?;
    let d = x.ncols();
    let weights = (0..d)
        .map(|k| {
            let mut e = Array1::zeros(d);
            e[k] = 1.0;
            svm.weighted_sum(&e)
        })
        .collect();
    Ok(LinearSvm {
        weights,
        rho: svm.rho,
        platt_a: -1.0,
        platt_b: 0.0,
    })
}

/// Descriptors and classes agree in number, every descriptor has `d` finite entries, and
/// every class has at least two examples.
fn check_training_data(
    descriptors: &[Vec<Real>],
    classes: &[ObjectClass],
    d: usize,
) -> Result<(), ClassifyError> {
    let n = descriptors.len();
    if classes.len() != n {
        return Err(ClassifyError::Descriptor {
            index: n.min(classes.len()),
            reason: "descriptors and classes differ in number".into(),
        });
    }
    for (i, x) in descriptors.iter().enumerate() {
        if x.len() != d || x.iter().any(|v| !v.is_finite()) {
            return Err(ClassifyError::Descriptor {
                index: i,
                reason: format!("needs {d} finite entries, has {}", x.len()),
            });
        }
    }
    for class in ObjectClass::ALL {
        let count = classes.iter().filter(|&&c| c == class).count();
        if count < 2 {
            return Err(ClassifyError::TooFewExamples {
                class: class.name(),
                count,
            });
        }
    }
    Ok(())
}

/// Mean and standard deviation of every feature over the descriptors (population standard
/// deviation; 1 for a constant feature, which is then only centred).
fn standardisation(descriptors: &[Vec<Real>], d: usize) -> (Vec<Real>, Vec<Real>) {
    let n = descriptors.len() as Real;
    let mut mean = vec![0.0; d];
    for x in descriptors {
        for (m, v) in mean.iter_mut().zip(x) {
            *m += v / n;
        }
    }
    let mut scale = vec![0.0; d];
    for x in descriptors {
        for ((s, v), m) in scale.iter_mut().zip(x).zip(&mean) {
            *s += (v - m).powi(2) / n;
        }
    }
    for s in &mut scale {
        *s = if *s > 1e-18 { s.sqrt() } else { 1.0 };
    }
    (mean, scale)
}

/// A descriptor centred and scaled feature by feature.
fn standardise(x: &[Real], mean: &[Real], scale: &[Real]) -> Vec<Real> {
    x.iter()
        .zip(mean)
        .zip(scale)
        .map(|((v, m), s)| (v - m) / s)
        .collect()
}

/// The one-vs-rest SVM of one class (`y`: which rows belong to it) on standardised `rows`,
/// with its Platt coefficients fitted on cross-validated decision values.
fn fit_class(
    rows: &[Vec<Real>],
    y: &[bool],
    svm: &SvmSettings,
) -> Result<LinearSvm, ClassifyError> {
    let all: Vec<usize> = (0..rows.len()).collect();
    let mut model = fit_binary(&matrix(rows, &all), y, svm.c)?;
    let values = cross_validated_decisions(rows, y, svm, &model)?;
    let params = PlattParams::<Real, ()>::default()
        .check()
        .map_err(|e| ClassifyError::Svm(e.to_string()))?;
    let (a, b) = platt_newton_method(
        Array1::from(values).view(),
        Array1::from(y.to_vec()).view(),
        &params,
    )
    .map_err(|e| ClassifyError::Svm(format!("Platt scaling: {e}")))?;
    model.platt_a = a;
    model.platt_b = b;
    Ok(model)
}

/// The rows `idx` of `rows` as a matrix.
fn matrix(rows: &[Vec<Real>], idx: &[usize]) -> Array2<Real> {
    let d = rows.first().map_or(0, Vec::len);
    Array2::from_shape_fn((idx.len(), d), |(i, k)| rows[idx[i]][k])
}

/// Decision values of every row by an SVM trained without its fold (`platt_folds` folds,
/// row `i` in fold `i mod folds`). A fold whose training part lacks one of the labels uses
/// the `full` model instead.
fn cross_validated_decisions(
    rows: &[Vec<Real>],
    y: &[bool],
    svm: &SvmSettings,
    full: &LinearSvm,
) -> Result<Vec<Real>, ClassifyError> {
    let n = rows.len();
    let folds = svm.platt_folds.min(n);
    let mut values = vec![0.0; n];
    for f in 0..folds {
        let train: Vec<usize> = (0..n).filter(|i| i % folds != f).collect();
        let yt: Vec<bool> = train.iter().map(|&i| y[i]).collect();
        let m = if yt.iter().all(|&b| b) || yt.iter().all(|&b| !b) {
            full.clone()
        } else {
            fit_binary(&matrix(rows, &train), &yt, svm.c)?
        };
        for i in (0..n).filter(|i| i % folds == f) {
            values[i] = m.decision(&rows[i]);
        }
    }
    Ok(values)
}

impl ShapeClassifier {
    /// Trains on descriptors with their classes: checks the data, standardises every
    /// feature, and fits one linear SVM per class with its Platt coefficients (module docs).
    ///
    /// # Errors
    /// [`ClassifyError::Descriptor`] for descriptors of the wrong length or with non-finite
    /// entries (or a class list of another length), [`ClassifyError::TooFewExamples`] for a
    /// class with fewer than two examples, [`ClassifyError::Plan`] for invalid `svm`
    /// settings, [`ClassifyError::Svm`] when the solver or the Platt fit fails.
    pub fn train(
        descriptors: &[Vec<Real>],
        classes: &[ObjectClass],
        dataset: WrapDatasetSettings,
        robot: Option<cc_kinematics::RobotDescription>,
        svm: SvmSettings,
    ) -> Result<Self, ClassifyError> {
        check_training_data(descriptors, classes, dataset.descriptor.len())?;
        svm.validate()?;
        let (mean, scale) = standardisation(descriptors, dataset.descriptor.len());
        let rows: Vec<Vec<Real>> = descriptors
            .iter()
            .map(|x| standardise(x, &mean, &scale))
            .collect();
        let models = ObjectClass::ALL
            .iter()
            .map(|&class| {
                let y: Vec<bool> = classes.iter().map(|&c| c == class).collect();
                fit_class(&rows, &y, &svm)
            })
            .collect::<Result<_, _>>()?;
        Ok(Self {
            dataset,
            robot,
            mean,
            scale,
            models,
            svm,
        })
    }

    /// Trains on simulated trials.
    pub fn train_on(
        trials: &[Trial],
        dataset: WrapDatasetSettings,
        robot: Option<cc_kinematics::RobotDescription>,
        svm: SvmSettings,
    ) -> Result<Self, ClassifyError> {
        let x: Vec<Vec<Real>> = trials.iter().map(|t| t.descriptor.clone()).collect();
        let y: Vec<ObjectClass> = trials.iter().map(|t| t.class).collect();
        Self::train(&x, &y, dataset, robot, svm)
    }

    /// Classifies a descriptor made with [`ShapeClassifier::dataset`]'s settings.
    pub fn predict(&self, descriptor: &[Real]) -> Result<Prediction, ClassifyError> {
        if descriptor.len() != self.mean.len() || descriptor.iter().any(|v| !v.is_finite()) {
            return Err(ClassifyError::Descriptor {
                index: 0,
                reason: format!(
                    "needs {} finite entries, has {}",
                    self.mean.len(),
                    descriptor.len()
                ),
            });
        }
        let x = standardise(descriptor, &self.mean, &self.scale);
        let raw: Vec<Real> = self.models.iter().map(|m| m.probability(&x)).collect();
        let sum: Real = raw.iter().sum();
        let p: Vec<Real> = if sum > 0.0 {
            raw.iter().map(|r| r / sum).collect()
        } else {
            vec![1.0 / 3.0; 3]
        };
        let best = (0..3).max_by(|&a, &b| p[a].total_cmp(&p[b])).unwrap_or(0);
        Ok(Prediction {
            class: ObjectClass::ALL[best],
            probabilities: ObjectClass::ALL
                .iter()
                .zip(&p)
                .map(|(c, v)| (c.name().to_owned(), *v))
                .collect(),
        })
    }

    /// Serialises the model as JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).unwrap_or_else(|e| unreachable!("a model is plain data: {e}"))
    }

    /// Reads a model saved by [`ShapeClassifier::to_json`], checking its shape.
    pub fn from_json(text: &str) -> Result<Self, ClassifyError> {
        let m: Self =
            serde_json::from_str(text).map_err(|e| ClassifyError::Model(e.to_string()))?;
        let d = m.dataset.descriptor.len();
        let ok = m.mean.len() == d
            && m.scale.len() == d
            && m.models.len() == 3
            && m.models.iter().all(|s| s.weights.len() == d)
            && m.mean.iter().chain(&m.scale).all(|v| v.is_finite())
            && m.scale.iter().all(|&s| s > 0.0);
        if !ok {
            return Err(ClassifyError::Model(format!(
                "expected 3 class models over {d} features with finite, positive scales"
            )));
        }
        Ok(m)
    }
}

/// A confusion matrix: `counts[true][predicted]` in [`ObjectClass::ALL`] order.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Confusion {
    /// Counts, rows true class, columns predicted class.
    pub counts: [[usize; 3]; 3],
}

impl Confusion {
    /// Records one prediction.
    pub fn add(&mut self, truth: ObjectClass, predicted: ObjectClass) {
        self.counts[truth.index()][predicted.index()] += 1;
    }

    /// Fraction on the diagonal (0 when empty).
    pub fn accuracy(&self) -> Real {
        let total: usize = self.counts.iter().flatten().sum();
        let right: usize = (0..3).map(|i| self.counts[i][i]).sum();
        if total == 0 {
            0.0
        } else {
            right as Real / total as Real
        }
    }
}
