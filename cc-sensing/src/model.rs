//! What the regressors share: feature scaling, the target encoding, saved models, and the
//! [`ShapeEstimator`] trait.
//!
//! # Targets: φ on the circle
//! Both regressors predict the exponential coordinates `(s, u, v) = (s, θ cos φ, θ sin φ)`
//! of the section ([`cc_kinematics::ExpCoords`]) and convert back with
//! `θ = √(u² + v²)`, `φ = atan2(v, u)`. The map is smooth and one-to-one over the sweep's
//! range (`θ ≥ π/9` keeps it far from the origin, where φ is undefined), so a regressor
//! never has to jump from 2π to 0, and averaging the `k` nearest neighbours averages
//! directions on the circle correctly (weighted by θ). Errors in φ are measured on the
//! circle too: `wrap(φ̂ − φ)` into `(−π, π]` ([`crate::eval`]).

use crate::dataset::{FeatureSet, Sample};
use crate::error::SensingError;
use cc_kinematics::{ArcParams, ExpCoords, Real};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Per-feature standardization `z = (x − mean) / scale`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Scaler {
    /// Feature means.
    pub mean: Vec<Real>,
    /// Feature scales (standard deviations, 1 where a feature is constant or scaling is off).
    pub scale: Vec<Real>,
}

impl Scaler {
    /// The identity scaler for `n` features.
    pub fn identity(n: usize) -> Self {
        Self {
            mean: vec![0.0; n],
            scale: vec![1.0; n],
        }
    }

    /// Fits means and standard deviations of `rows` (each of length `n`).
    pub fn fit(rows: &[[Real; 6]], n: usize) -> Self {
        let m = rows.len().max(1) as Real;
        let mut mean = vec![0.0; n];
        for r in rows {
            for j in 0..n {
                mean[j] += r[j] / m;
            }
        }
        let mut var = vec![0.0; n];
        for r in rows {
            for j in 0..n {
                var[j] += (r[j] - mean[j]).powi(2) / m;
            }
        }
        let scale = var
            .into_iter()
            .map(|v| if v > 0.0 { v.sqrt() } else { 1.0 })
            .collect();
        Self { mean, scale }
    }

    /// Standardizes `x[..n]` in place.
    #[inline]
    pub fn apply(&self, x: &mut [Real; 6]) {
        for (j, (m, s)) in self.mean.iter().zip(&self.scale).enumerate() {
            x[j] = (x[j] - m) / s;
        }
    }

    /// Undoes [`apply`](Self::apply) on `x[..n]`.
    #[inline]
    pub fn invert(&self, x: &mut [Real]) {
        for (j, (m, s)) in self.mean.iter().zip(&self.scale).enumerate() {
            x[j] = x[j] * s + m;
        }
    }

    pub(crate) fn check(&self, n: usize) -> Result<(), SensingError> {
        if self.mean.len() != n || self.scale.len() != n {
            return Err(SensingError::DimensionMismatch {
                what: "scaler length",
                expected: n,
                got: self.mean.len().min(self.scale.len()),
            });
        }
        if self.mean.iter().chain(&self.scale).any(|v| !v.is_finite())
            || self.scale.iter().any(|s| *s <= 0.0)
        {
            return Err(SensingError::Model(
                "scaler values must be finite, scales > 0".into(),
            ));
        }
        Ok(())
    }
}

/// The regression target of a sample: `(s, θ cos φ, θ sin φ)` (module docs).
#[inline]
pub fn target(sample: &Sample) -> [Real; 3] {
    let (sin, cos) = sample.phi_rad.sin_cos();
    [sample.s_m, sample.theta_rad * cos, sample.theta_rad * sin]
}

/// Arc parameters from a predicted target `(s, u, v)`: `κ ≥ 0`, `φ ∈ (−π, π]`.
#[inline]
pub fn arc_from_target(y: &[Real; 3]) -> ArcParams {
    ExpCoords::new(y[0], y[1], y[2]).to_arc()
}

/// Features and targets of a dataset.
pub(crate) fn design(samples: &[Sample], features: FeatureSet) -> (Vec<[Real; 6]>, Vec<[Real; 3]>) {
    let mut x = Vec::with_capacity(samples.len());
    let mut y = Vec::with_capacity(samples.len());
    for s in samples {
        let mut f = [0.0; 6];
        features.extract(s, &mut f);
        x.push(f);
        y.push(target(s));
    }
    (x, y)
}

/// Anything that estimates a section's shape from one sensor sample.
pub trait ShapeEstimator {
    /// The features this estimator reads.
    fn features(&self) -> FeatureSet;

    /// The target `(s, u, v)` (m, rad, rad) for raw features `x[..features().len()]`.
    fn predict_target(&self, x: &[Real; 6]) -> [Real; 3];

    /// The estimated arc of a sample (its label is ignored).
    fn estimate(&self, sample: &Sample) -> ArcParams {
        let mut x = [0.0; 6];
        self.features().extract(sample, &mut x);
        arc_from_target(&self.predict_target(&x))
    }

    /// [`estimate`](Self::estimate) for every sample.
    fn estimate_batch(&self, samples: &[Sample]) -> Vec<ArcParams> {
        samples.iter().map(|s| self.estimate(s)).collect()
    }
}

/// A saved model: either regressor, tagged, as JSON.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "lowercase")]
pub enum ShapeModel {
    /// K nearest neighbours.
    Knn(crate::knn::Knn),
    /// Multilayer perceptron.
    Mlp(crate::mlp::Mlp),
}

impl ShapeEstimator for ShapeModel {
    fn features(&self) -> FeatureSet {
        match self {
            Self::Knn(m) => m.features(),
            Self::Mlp(m) => m.features(),
        }
    }
    fn predict_target(&self, x: &[Real; 6]) -> [Real; 3] {
        match self {
            Self::Knn(m) => m.predict_target(x),
            Self::Mlp(m) => m.predict_target(x),
        }
    }
}

impl ShapeModel {
    /// `knn` or `mlp`.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Knn(_) => "knn",
            Self::Mlp(_) => "mlp",
        }
    }

    /// JSON text of the model.
    pub fn to_json(&self) -> Result<String, SensingError> {
        serde_json::to_string(self).map_err(|e| SensingError::Model(e.to_string()))
    }

    /// Parses JSON text written by [`to_json`](Self::to_json), validating it.
    pub fn from_json(text: &str) -> Result<Self, SensingError> {
        let m: Self = serde_json::from_str(text).map_err(|e| SensingError::Model(e.to_string()))?;
        if let Self::Mlp(net) = &m {
            net.validate()?;
        }
        Ok(m)
    }

    /// Writes the model as JSON to `path`.
    pub fn save(&self, path: &Path) -> Result<(), SensingError> {
        std::fs::write(path, self.to_json()?).map_err(|source| SensingError::Io {
            path: path.display().to_string(),
            source,
        })
    }

    /// Reads a model from the JSON file at `path`.
    pub fn load(path: &Path) -> Result<Self, SensingError> {
        let text = std::fs::read_to_string(path).map_err(|source| SensingError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Self::from_json(&text)
    }
}
