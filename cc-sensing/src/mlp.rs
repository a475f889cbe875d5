//! A multilayer perceptron with radial-basis hidden units, trained by Levenberg–Marquardt
//! with Bayesian regularization (MATLAB's `trainbr`).
//!
//! # Network
//! `x → standardize → [W₁, b₁, radbas] → … → [W_L, b_L, linear] → unstandardize → (s, u, v)`
//! with `radbas(n) = exp(−n²)` on every hidden layer (section 4.2.3) and a linear output layer
//! (`feedforwardnet`'s default). Targets are standardized too (MATLAB maps them to [−1, 1]
//! with `mapminmax`; standardizing serves the same purpose). The hidden sizes are a setting
//! ([`MlpSettings::hidden`]); the dissertation's per feature set are in
//! `cc_toolkit::reproduce::sensing`.
//!
//! # Training (Foresee & Hagan 1997; MacKay 1992)
//! Minimize `F(w) = β E_D + α E_W`, `E_D = Σ e²` over all samples and outputs,
//! `E_W = Σ w²`. Each epoch:
//! 1. Gauss–Newton pieces at `w`: `JᵀJ`, `Jᵀe` (J accumulated in blocks, never stored whole);
//! 2. Levenberg–Marquardt: solve `(β JᵀJ + (α + μ) I) Δ = −(β Jᵀe + α w)`; accept when `F`
//!    drops (then `μ ← μ · 0.1`), else `μ ← μ · 10` and retry, up to `μ_max = 1e10`
//!    (`trainbr`'s `mu`, `mu_dec`, `mu_inc`, `mu_max`);
//! 3. Bayesian update: effective number of parameters `γ = N − α tr((β JᵀJ + α I)⁻¹)`,
//!    then `α = γ / (2 E_W)`, `β = (n − γ) / (2 E_D)` with `n` the number of error terms.
//!
//! Starting from `α = 0`, `β = 1` as Foresee & Hagan do. Training stops at the epoch limit,
//! when `μ` exceeds `μ_max`, or when the gradient norm falls below `min_gradient`; the
//! outcome is a [`TrainStatus`] inside the [`TrainingReport`], never an error.
//!
//! # Why not the `levenberg-marquardt` crate
//! That crate minimizes a fixed least-squares objective with its own (MINPACK) trust-region
//! control; `trainbr` changes the objective (α, β) between steps from the Hessian's trace, and
//! needs the Gauss–Newton matrix itself, which the crate does not expose. The loop here is
//! short, on nalgebra's Cholesky, and `JᵀJ` is accumulated in blocks through nalgebra's
//! `gemm` (matrixmultiply) so the full `n × N` Jacobian is never held.

use crate::dataset::FeatureSet;
use crate::error::SensingError;
use crate::model::{Scaler, ShapeEstimator};
use cc_kinematics::Real;
use cc_kinematics::param::{non_negative, positive};
use serde::{Deserialize, Serialize};

mod training;

pub use training::{MAX_PARAMETERS, parameter_count};

/// MLP and training settings (module docs). Dimensionless: `μ`, `α` and the gradient refer
/// to the objective `F` over standardized targets.
///
/// Missing fields take their defaults when read from JSON or TOML (`serde(default)`);
/// unknown fields are refused. [`validate`](Self::validate) checks a value built by hand;
/// [`Mlp::train`] calls it.
///
/// ```
/// use cc_sensing::MlpSettings;
///
/// let settings: MlpSettings = serde_json::from_str(r#"{"hidden": [8, 4], "epochs": 20}"#)?;
/// assert_eq!(settings.mu, MlpSettings::default().mu);
/// settings.validate()?;
/// assert!(MlpSettings { mu_increase: 0.5, ..settings }.validate().is_err());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MlpSettings {
    /// Hidden-layer widths, each `≥ 1`, at least one layer (default: `[30, 15]`, the
    /// dissertation's network for encoder features).
    pub hidden: Vec<usize>,
    /// Epoch limit (default: 100; `trainbr`'s is 1000).
    pub epochs: usize,
    /// Initial Marquardt parameter `μ > 0` (default: 0.005, `trainbr`'s `mu`).
    pub mu: Real,
    /// Factor on `μ` after an accepted step, in `(0, 1)` (default: 0.1, `trainbr`'s `mu_dec`).
    pub mu_decrease: Real,
    /// Factor on `μ` after a rejected step, `> 1` (default: 10, `trainbr`'s `mu_inc`).
    pub mu_increase: Real,
    /// Give up above this `μ > 0` (default: 1e10, `trainbr`'s `mu_max`).
    pub mu_max: Real,
    /// Stop when `‖∇F‖` falls below this, `≥ 0` (default: 1e-7, `trainbr`'s `min_grad`).
    pub min_gradient: Real,
    /// Train on at most this many samples, evenly spaced (default: none = all; `Some(0)`,
    /// or a number not below the dataset's size, also takes all). The cost of an epoch is
    /// `O(n N²)` for `n` samples and `N` weights.
    pub max_samples: Option<usize>,
    /// Initial weight-decay coefficient `α ≥ 0` (default: 0, Foresee & Hagan). With `α = 0` the
    /// first Bayesian update counts every weight as well determined (`γ = N`), which
    /// collapses the network when the number of error terms is not well above `N`; a small
    /// positive value lets the first `γ` come from the Hessian.
    pub initial_alpha: Real,
    /// Seed of the initial weights (default: 1).
    pub seed: u64,
}

impl Default for MlpSettings {
    fn default() -> Self {
        Self {
            hidden: vec![30, 15],
            epochs: 100,
            mu: 0.005,
            mu_decrease: 0.1,
            mu_increase: 10.0,
            mu_max: 1e10,
            min_gradient: 1e-7,
            max_samples: None,
            initial_alpha: 0.0,
            seed: 1,
        }
    }
}

impl MlpSettings {
    /// Checks every field against the rule in its doc.
    ///
    /// # Errors
    /// [`SensingError::Invalid`] naming the first field that breaks its rule.
    pub fn validate(&self) -> Result<(), SensingError> {
        if self.hidden.is_empty() || self.hidden.contains(&0) {
            return Err(SensingError::Invalid {
                field: "mlp.hidden",
                value: 0.0,
                reason: "at least one hidden layer, each with >= 1 neuron",
            });
        }
        positive("mlp.mu", self.mu)?;
        positive("mlp.mu_decrease", self.mu_decrease)?;
        if self.mu_decrease >= 1.0 {
            return Err(SensingError::Invalid {
                field: "mlp.mu_decrease",
                value: self.mu_decrease,
                reason: "must be below 1 (it lowers mu after an accepted step)",
            });
        }
        positive("mlp.mu_increase", self.mu_increase)?;
        if self.mu_increase <= 1.0 {
            return Err(SensingError::Invalid {
                field: "mlp.mu_increase",
                value: self.mu_increase,
                reason: "must be above 1 (it raises mu after a rejected step)",
            });
        }
        positive("mlp.mu_max", self.mu_max)?;
        non_negative("mlp.min_gradient", self.min_gradient)?;
        non_negative("mlp.initial_alpha", self.initial_alpha)?;
        Ok(())
    }
}

/// Why training stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TrainStatus {
    /// The epoch limit was reached.
    EpochLimit,
    /// No step lowered `F` even at `μ_max`: a (regularized) minimum, to the step's resolution.
    MuLimit,
    /// The gradient fell below `min_gradient`.
    SmallGradient,
}

/// What training did.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrainingReport {
    /// Why it stopped.
    pub status: TrainStatus,
    /// Epochs run.
    pub epochs: usize,
    /// Number of weights and biases `N`.
    pub parameters: usize,
    /// Effective number of parameters `γ` at the end.
    pub effective_parameters: Real,
    /// Final `α` (weight-decay coefficient).
    pub alpha: Real,
    /// Final `β` (inverse noise variance of the standardized targets).
    pub beta: Real,
    /// Final mean squared error over the standardized targets of the training samples.
    pub mse: Real,
    /// Number of training samples used.
    pub samples: usize,
}

/// One layer, `out × in` weights row-major, then biases.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct Layer {
    inputs: usize,
    outputs: usize,
    weights: Vec<Real>,
    biases: Vec<Real>,
}

/// A trained MLP. Serialised with its scalers, layers and training report.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mlp {
    features: FeatureSet,
    input_scaler: Scaler,
    output_scaler: Scaler,
    layers: Vec<Layer>,
    report: TrainingReport,
}

/// Dot product with four independent accumulators, so the additions do not form one long
/// dependency chain (the 30 × 30 layer is 900 multiply-adds per inference).
#[inline]
fn dot(a: &[Real], b: &[Real]) -> Real {
    let mut acc = [0.0; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for k in 0..4 {
            acc[k] += x[k] * y[k];
        }
    }
    let tail: Real = ra.iter().zip(rb).map(|(x, y)| x * y).sum();
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

#[inline]
fn radbas(n: Real) -> Real {
    (-n * n).exp()
}

impl Mlp {
    /// The training report.
    pub fn report(&self) -> &TrainingReport {
        &self.report
    }

    /// Number of weights and biases.
    pub fn parameters(&self) -> usize {
        self.layers
            .iter()
            .map(|l| l.weights.len() + l.biases.len())
            .sum()
    }

    /// Checks a deserialized network (shapes chain, values finite).
    pub fn validate(&self) -> Result<(), SensingError> {
        let n = self.features.len();
        self.input_scaler.check(n)?;
        self.output_scaler.check(3)?;
        let mut inputs = n;
        for l in &self.layers {
            if l.inputs != inputs
                || l.weights.len() != l.inputs * l.outputs
                || l.biases.len() != l.outputs
            {
                return Err(SensingError::Model("MLP layer shapes do not chain".into()));
            }
            if l.weights.iter().chain(&l.biases).any(|v| !v.is_finite()) {
                return Err(SensingError::Model("MLP weights must be finite".into()));
            }
            inputs = l.outputs;
        }
        if inputs != 3 || self.layers.len() < 2 {
            return Err(SensingError::Model(
                "MLP must end in 3 outputs after a hidden layer".into(),
            ));
        }
        Ok(())
    }

    /// Parses and validates a network from JSON.
    pub fn from_json(text: &str) -> Result<Self, SensingError> {
        let m: Self = serde_json::from_str(text).map_err(|e| SensingError::Model(e.to_string()))?;
        m.validate()?;
        Ok(m)
    }

    /// Predicts standardized outputs for standardized inputs, using `a` and `b` as scratch.
    #[inline]
    fn forward(&self, x: &[Real], a: &mut Vec<Real>, b: &mut Vec<Real>) -> [Real; 3] {
        a.clear();
        a.extend_from_slice(x);
        let last = self.layers.len() - 1;
        for (li, l) in self.layers.iter().enumerate() {
            b.resize(l.outputs, 0.0);
            let input = &a[..l.inputs];
            for ((out, row), bias) in b
                .iter_mut()
                .zip(l.weights.chunks_exact(l.inputs))
                .zip(&l.biases)
            {
                let n = *bias + dot(row, input);
                *out = if li == last { n } else { radbas(n) };
            }
            std::mem::swap(a, b);
        }
        [a[0], a[1], a[2]]
    }
}

/// Scratch space for allocation-free MLP predictions.
#[derive(Clone, Debug, Default)]
pub struct MlpWorkspace {
    a: Vec<Real>,
    b: Vec<Real>,
}

impl Mlp {
    /// Predicted target `(s, u, v)` for raw features, reusing `ws` (no allocation once warm).
    #[inline]
    pub fn predict_target_with(&self, ws: &mut MlpWorkspace, x: &[Real; 6]) -> [Real; 3] {
        let mut q = *x;
        self.input_scaler.apply(&mut q);
        let mut y = self.forward(&q[..self.features.len()], &mut ws.a, &mut ws.b);
        self.output_scaler.invert(&mut y);
        y
    }
}

impl ShapeEstimator for Mlp {
    fn features(&self) -> FeatureSet {
        self.features
    }

    fn predict_target(&self, x: &[Real; 6]) -> [Real; 3] {
        self.predict_target_with(&mut MlpWorkspace::default(), x)
    }

    fn estimate_batch(&self, samples: &[crate::dataset::Sample]) -> Vec<cc_kinematics::ArcParams> {
        let mut ws = MlpWorkspace::default();
        samples
            .iter()
            .map(|s| {
                let mut x = [0.0; 6];
                self.features.extract(s, &mut x);
                crate::model::arc_from_target(&self.predict_target_with(&mut ws, &x))
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settings_validate_every_rule() {
        let ok = MlpSettings::default();
        ok.validate().unwrap();
        let with = |change: fn(&mut MlpSettings)| {
            let mut s = ok.clone();
            change(&mut s);
            s
        };
        let bad = [
            ("mlp.hidden", with(|s| s.hidden.clear())),
            ("mlp.hidden", with(|s| s.hidden = vec![4, 0])),
            ("mlp.mu", with(|s| s.mu = Real::NAN)),
            ("mlp.mu_decrease", with(|s| s.mu_decrease = 1.0)),
            ("mlp.mu_decrease", with(|s| s.mu_decrease = 0.0)),
            ("mlp.mu_increase", with(|s| s.mu_increase = 1.0)),
            ("mlp.mu_max", with(|s| s.mu_max = Real::INFINITY)),
            ("mlp.min_gradient", with(|s| s.min_gradient = -1e-9)),
            ("mlp.initial_alpha", with(|s| s.initial_alpha = Real::NAN)),
        ];
        for (name, s) in bad {
            match s.validate() {
                Err(SensingError::Invalid { field, .. }) => assert_eq!(field, name),
                other => panic!("{name}: {other:?}"),
            }
        }
        // Edges that are allowed: no epochs, no gradient floor, any positive α.
        with(|s| {
            s.epochs = 0;
            s.min_gradient = 0.0;
            s.initial_alpha = 1e3;
        })
        .validate()
        .unwrap();
    }
}
