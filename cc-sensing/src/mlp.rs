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

use crate::dataset::{Dataset, FeatureSet, Sample};
use crate::error::SensingError;
use crate::model::{Scaler, ShapeEstimator, design};
use cc_kinematics::Real;
use cc_kinematics::param::{non_negative, positive};
use nalgebra::{DMatrix, DVector};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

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

/// Widths of the layer outputs `[h₁, …, 3]`.
fn widths(layers: &[Layer]) -> usize {
    layers.iter().map(|l| l.outputs).max().unwrap_or(0)
}

/// The training samples: all of `data`, or `max_samples` of them evenly spaced.
fn training_subset(
    data: &Dataset,
    max_samples: Option<usize>,
) -> Result<Vec<Sample>, SensingError> {
    let samples: Vec<_> = match max_samples {
        Some(m) if m > 0 && m < data.len() => {
            let step = data.len() as Real / m as Real;
            (0..m)
                .map(|i| data.samples[(i as Real * step) as usize])
                .collect()
        }
        _ => data.samples.clone(),
    };
    if samples.is_empty() {
        return Err(SensingError::Empty {
            what: "MLP training set",
        });
    }
    Ok(samples)
}

/// Standardized features `x` and targets `t` of the training samples, with their scalers.
struct Standardized {
    x: Vec<[Real; 6]>,
    t: Vec<[Real; 3]>,
    input_scaler: Scaler,
    output_scaler: Scaler,
}

impl Standardized {
    fn new(samples: &[Sample], features: FeatureSet) -> Result<Self, SensingError> {
        let (mut x, y) = design(samples, features);
        let input_scaler = Scaler::fit(&x, features.len());
        for p in &mut x {
            input_scaler.apply(p);
        }
        let y6: Vec<[Real; 6]> = y
            .iter()
            .map(|t| [t[0], t[1], t[2], 0.0, 0.0, 0.0])
            .collect();
        let output_scaler = Scaler::fit(&y6, 3);
        let t: Vec<[Real; 3]> = y6
            .iter()
            .map(|r| {
                let mut r = *r;
                output_scaler.apply(&mut r);
                [r[0], r[1], r[2]]
            })
            .collect();
        if x.iter()
            .flatten()
            .chain(t.iter().flatten())
            .any(|v| !v.is_finite())
        {
            return Err(SensingError::Model(
                "training features or labels are not finite".into(),
            ));
        }
        Ok(Self {
            x,
            t,
            input_scaler,
            output_scaler,
        })
    }

    fn len(&self) -> usize {
        self.x.len()
    }
}

/// The Bayesian hyper-parameters of `F = β E_D + α E_W` and the effective number of
/// parameters `γ` (module docs, step 3).
struct Evidence {
    alpha: Real,
    beta: Real,
    gamma: Real,
}

impl Evidence {
    /// `α` as given, `β = 1`, `γ = N` (Foresee & Hagan's start).
    fn start(alpha: Real, parameters: usize) -> Self {
        Self {
            alpha,
            beta: 1.0,
            gamma: parameters as Real,
        }
    }

    /// MacKay's update with the Gauss–Newton Hessian `β JᵀJ + α I` of the epoch:
    /// `γ = N − α tr(H⁻¹)` (kept from the last epoch when `H` is not positive definite, `N`
    /// while `α = 0`), clamped to `[1, N]`, then `α = γ / 2E_W`, `β = (n − γ) / 2E_D` at the
    /// accepted weights `w` with `n` error terms.
    fn update(&mut self, jtj: &DMatrix<Real>, w: &DVector<Real>, ed: Real, n_err: usize) {
        let np = w.len();
        let mut h = jtj * self.beta;
        for i in 0..np {
            h[(i, i)] += self.alpha;
        }
        if self.alpha > 0.0 {
            if let Some(ch) = h.cholesky() {
                self.gamma = np as Real - self.alpha * ch.inverse().trace();
            }
        } else {
            self.gamma = np as Real;
        }
        self.gamma = self.gamma.clamp(1.0, np as Real);
        let ew = w.norm_squared();
        self.alpha = self.gamma / (2.0 * ew);
        self.beta = ((n_err as Real - self.gamma).max(1.0)) / (2.0 * ed.max(Real::MIN_POSITIVE));
    }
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

    /// Trains a network on `data` (module docs).
    ///
    /// # Errors
    /// [`SensingError::Invalid`] for invalid settings ([`MlpSettings::validate`]),
    /// [`SensingError::Empty`] for an empty dataset, [`SensingError::Model`] when a feature or
    /// label is not finite. How training ended is [`TrainingReport::status`], not an error.
    pub fn train(
        data: &Dataset,
        features: FeatureSet,
        settings: &MlpSettings,
    ) -> Result<Self, SensingError> {
        Self::train_with_progress(data, features, settings, |_, _| {})
    }

    /// [`train`](Self::train), calling `progress(epochs done, epoch limit)` after each epoch.
    ///
    /// # Errors
    /// As [`train`](Self::train).
    pub fn train_with_progress(
        data: &Dataset,
        features: FeatureSet,
        settings: &MlpSettings,
        mut progress: impl FnMut(usize, usize),
    ) -> Result<Self, SensingError> {
        settings.validate()?;
        let set = Standardized::new(&training_subset(data, settings.max_samples)?, features)?;
        let mut net = Self::initial(features, &set, settings);
        let np = net.parameters();
        let n_err = 3 * set.len();
        let mut w = DVector::from_vec(net.flat());
        let mut evidence = Evidence::start(settings.initial_alpha, np);
        let mut mu = settings.mu;
        let mut status = TrainStatus::EpochLimit;
        let mut epoch = 0;
        let mut ed = net.sse(&set.x, &set.t);
        while epoch < settings.epochs {
            let (jtj, jte) = net.gauss_newton(&set.x, &set.t);
            let grad = &jte * evidence.beta + &w * evidence.alpha;
            if grad.norm() < settings.min_gradient {
                status = TrainStatus::SmallGradient;
                break;
            }
            let f = evidence.beta * ed + evidence.alpha * w.norm_squared();
            let Some((w_new, ed_new)) =
                net.marquardt_step(&set, &jtj, &grad, &w, f, &evidence, &mut mu, settings)
            else {
                net.set_flat(w.as_slice());
                status = TrainStatus::MuLimit;
                break;
            };
            w = w_new;
            ed = ed_new;
            evidence.update(&jtj, &w, ed, n_err);
            epoch += 1;
            progress(epoch, settings.epochs);
        }
        net.set_flat(w.as_slice());
        net.report = TrainingReport {
            status,
            epochs: epoch,
            parameters: np,
            effective_parameters: evidence.gamma,
            alpha: evidence.alpha,
            beta: evidence.beta,
            mse: ed / n_err as Real,
            samples: set.len(),
        };
        Ok(net)
    }

    /// The untrained network `features → hidden… → 3`: weights uniform in ±2/√fan_in
    /// (radbas units then start in their active range for standardized inputs), biases
    /// uniform in ±1 to spread the centres, drawn from `settings.seed`.
    fn initial(features: FeatureSet, set: &Standardized, settings: &MlpSettings) -> Self {
        let mut rng = StdRng::seed_from_u64(settings.seed);
        let mut sizes = vec![features.len()];
        sizes.extend(&settings.hidden);
        sizes.push(3);
        let layers = sizes
            .windows(2)
            .map(|w| {
                let (i, o) = (w[0], w[1]);
                let lim = 2.0 / (i as Real).sqrt();
                let weights = (0..i * o).map(|_| rng.random_range(-lim..lim)).collect();
                let biases = (0..o).map(|_| rng.random_range(-1.0..1.0)).collect();
                Layer {
                    inputs: i,
                    outputs: o,
                    weights,
                    biases,
                }
            })
            .collect();
        let mut net = Self {
            features,
            input_scaler: set.input_scaler.clone(),
            output_scaler: set.output_scaler.clone(),
            layers,
            report: TrainingReport {
                status: TrainStatus::EpochLimit,
                epochs: 0,
                parameters: 0,
                effective_parameters: 0.0,
                alpha: 0.0,
                beta: 1.0,
                mse: 0.0,
                samples: set.len(),
            },
        };
        net.report.parameters = net.parameters();
        net
    }

    /// One Levenberg–Marquardt step from `w` (objective `f` there): solves
    /// `(β JᵀJ + (α + μ) I) Δ = −∇F`, raising `μ` until `F` drops, and lowers `μ` after an
    /// accepted step. Returns the new weights and their `E_D`, or `None` when `μ` passed
    /// `μ_max` without a step that lowers `F` (the network then holds some rejected trial
    /// weights: the caller restores `w`).
    #[allow(clippy::too_many_arguments)]
    fn marquardt_step(
        &mut self,
        set: &Standardized,
        jtj: &DMatrix<Real>,
        grad: &DVector<Real>,
        w: &DVector<Real>,
        f: Real,
        evidence: &Evidence,
        mu: &mut Real,
        settings: &MlpSettings,
    ) -> Option<(DVector<Real>, Real)> {
        let (alpha, beta) = (evidence.alpha, evidence.beta);
        while *mu <= settings.mu_max {
            let mut a = jtj * beta;
            for i in 0..w.len() {
                a[(i, i)] += alpha + *mu;
            }
            if let Some(ch) = a.cholesky() {
                let dw = ch.solve(&(-grad));
                let w_new = w + dw;
                self.set_flat(w_new.as_slice());
                let ed_new = self.sse(&set.x, &set.t);
                let f_new = beta * ed_new + alpha * w_new.norm_squared();
                if f_new.is_finite() && f_new < f {
                    *mu *= settings.mu_decrease;
                    return Some((w_new, ed_new));
                }
            }
            *mu *= settings.mu_increase;
        }
        None
    }

    fn flat(&self) -> Vec<Real> {
        let mut v = Vec::with_capacity(self.parameters());
        for l in &self.layers {
            v.extend(&l.weights);
            v.extend(&l.biases);
        }
        v
    }

    fn set_flat(&mut self, w: &[Real]) {
        let mut k = 0;
        for l in &mut self.layers {
            let nw = l.weights.len();
            l.weights.copy_from_slice(&w[k..k + nw]);
            k += nw;
            let nb = l.biases.len();
            l.biases.copy_from_slice(&w[k..k + nb]);
            k += nb;
        }
    }

    /// `Σ‖y(x) − t‖²` over the standardized training set.
    fn sse(&self, x: &[[Real; 6]], t: &[[Real; 3]]) -> Real {
        let n = self.features.len();
        let (mut a, mut b) = (Vec::new(), Vec::new());
        x.iter()
            .zip(t)
            .map(|(xi, ti)| {
                let y = self.forward(&xi[..n], &mut a, &mut b);
                (0..3).map(|j| (y[j] - ti[j]).powi(2)).sum::<Real>()
            })
            .sum()
    }

    /// `(JᵀJ, Jᵀe)` with `e = y − t`, accumulated over blocks of samples.
    fn gauss_newton(&self, x: &[[Real; 6]], t: &[[Real; 3]]) -> (DMatrix<Real>, DVector<Real>) {
        let np = self.parameters();
        let n = self.features.len();
        let mut jtj = DMatrix::<Real>::zeros(np, np);
        let mut jte = DVector::<Real>::zeros(np);
        const BLOCK: usize = 128;
        let nl = self.layers.len();
        // Activations per layer for one sample; pre-activations for the derivative.
        let mut acts: Vec<Vec<Real>> = Vec::with_capacity(nl + 1);
        let mut pre: Vec<Vec<Real>> = Vec::with_capacity(nl);
        let mut delta = vec![0.0; widths(&self.layers).max(n)];
        let mut next = delta.clone();
        for chunk in x.chunks(BLOCK).zip(t.chunks(BLOCK)) {
            let (xc, tc) = chunk;
            // G: one column per (sample, output): the gradient of that output.
            let mut g = DMatrix::<Real>::zeros(np, 3 * xc.len());
            let mut e = DVector::<Real>::zeros(3 * xc.len());
            for (si, (xi, ti)) in xc.iter().zip(tc).enumerate() {
                acts.clear();
                pre.clear();
                acts.push(xi[..n].to_vec());
                for (li, l) in self.layers.iter().enumerate() {
                    let inp = &acts[li];
                    let mut z = Vec::with_capacity(l.outputs);
                    for o in 0..l.outputs {
                        let row = &l.weights[o * l.inputs..(o + 1) * l.inputs];
                        z.push(l.biases[o] + row.iter().zip(inp).map(|(w, v)| w * v).sum::<Real>());
                    }
                    let out = if li == nl - 1 {
                        z.clone()
                    } else {
                        z.iter().map(|&v| radbas(v)).collect()
                    };
                    pre.push(z);
                    acts.push(out);
                }
                for o in 0..3 {
                    let col = 3 * si + o;
                    e[col] = acts[nl][o] - ti[o];
                    let mut gc = g.column_mut(col);
                    // Backward pass for output o.
                    delta[..3].fill(0.0);
                    delta[o] = 1.0;
                    let mut offset = np;
                    for li in (0..nl).rev() {
                        let l = &self.layers[li];
                        let inp = &acts[li];
                        offset -= l.weights.len() + l.biases.len();
                        for r in 0..l.outputs {
                            let d = delta[r];
                            let base = offset + r * l.inputs;
                            for c in 0..l.inputs {
                                gc[base + c] = d * inp[c];
                            }
                            gc[offset + l.weights.len() + r] = d;
                        }
                        if li > 0 {
                            let z = &pre[li - 1];
                            for c in 0..l.inputs {
                                let s: Real = delta[..l.outputs]
                                    .iter()
                                    .enumerate()
                                    .map(|(r, d)| l.weights[r * l.inputs + c] * d)
                                    .sum();
                                // radbas'(z) = −2 z exp(−z²)
                                next[c] = s * (-2.0 * z[c] * radbas(z[c]));
                            }
                            delta[..l.inputs].copy_from_slice(&next[..l.inputs]);
                        }
                    }
                }
            }
            let gt = g.transpose();
            jtj.gemm(1.0, &g, &gt, 1.0);
            jte.gemv(1.0, &g, &e, 1.0);
        }
        (jtj, jte)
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
    use crate::dataset::{DatasetSettings, SpiralSweep};

    fn small_data() -> Dataset {
        DatasetSettings {
            sweep: SpiralSweep {
                s_levels: 3,
                turns_per_level: 1,
                points_per_turn: 40,
                passes: 1,
                ..SpiralSweep::default()
            },
            ..DatasetSettings::default()
        }
        .generate()
        .unwrap()
    }

    #[test]
    fn settings_validate_every_rule() {
        let ok = MlpSettings::default();
        ok.validate().unwrap();
        let bad = [
            (
                "mlp.hidden",
                MlpSettings {
                    hidden: vec![],
                    ..ok.clone()
                },
            ),
            (
                "mlp.hidden",
                MlpSettings {
                    hidden: vec![4, 0],
                    ..ok.clone()
                },
            ),
            (
                "mlp.mu",
                MlpSettings {
                    mu: Real::NAN,
                    ..ok.clone()
                },
            ),
            (
                "mlp.mu_decrease",
                MlpSettings {
                    mu_decrease: 1.0,
                    ..ok.clone()
                },
            ),
            (
                "mlp.mu_decrease",
                MlpSettings {
                    mu_decrease: 0.0,
                    ..ok.clone()
                },
            ),
            (
                "mlp.mu_increase",
                MlpSettings {
                    mu_increase: 1.0,
                    ..ok.clone()
                },
            ),
            (
                "mlp.mu_max",
                MlpSettings {
                    mu_max: Real::INFINITY,
                    ..ok.clone()
                },
            ),
            (
                "mlp.min_gradient",
                MlpSettings {
                    min_gradient: -1e-9,
                    ..ok.clone()
                },
            ),
            (
                "mlp.initial_alpha",
                MlpSettings {
                    initial_alpha: Real::NAN,
                    ..ok.clone()
                },
            ),
        ];
        for (name, s) in bad {
            match s.validate() {
                Err(SensingError::Invalid { field, .. }) => assert_eq!(field, name),
                other => panic!("{name}: {other:?}"),
            }
        }
        // Edges that are allowed: no epochs, no gradient floor, any positive α.
        MlpSettings {
            epochs: 0,
            min_gradient: 0.0,
            initial_alpha: 1e3,
            ..ok
        }
        .validate()
        .unwrap();
    }

    /// Backpropagation against central differences: Jᵀe = ∇(½ Σ e²).
    #[test]
    fn gauss_newton_gradient_matches_finite_differences() {
        let data = small_data();
        let settings = MlpSettings {
            hidden: vec![4, 3],
            epochs: 0,
            ..MlpSettings::default()
        };
        let net = Mlp::train(&data, FeatureSet::Both, &settings).unwrap();
        let (mut x, y) = design(&data.samples[..20], FeatureSet::Both);
        for p in &mut x {
            net.input_scaler.apply(p);
        }
        let t: Vec<[Real; 3]> = y
            .iter()
            .map(|r| {
                let mut r6 = [r[0], r[1], r[2], 0.0, 0.0, 0.0];
                net.output_scaler.apply(&mut r6);
                [r6[0], r6[1], r6[2]]
            })
            .collect();
        let (jtj, jte) = net.gauss_newton(&x, &t);
        let w0 = net.flat();
        let mut probe = net.clone();
        let h = 1e-6;
        for i in 0..w0.len() {
            let mut w = w0.clone();
            w[i] += h;
            probe.set_flat(&w);
            let fp = probe.sse(&x, &t);
            w[i] -= 2.0 * h;
            probe.set_flat(&w);
            let fm = probe.sse(&x, &t);
            let fd = 0.25 * (fp - fm) / h;
            // Truncation O(h²) and rounding O(ε Σe² / h) ≈ 1e-9 for Σe² ~ 10: far below 1e-6.
            assert!(
                (fd - jte[i]).abs() < 1e-6 * (1.0 + jte[i].abs()),
                "w{i}: {fd} vs {}",
                jte[i]
            );
            assert!(jtj[(i, i)] >= 0.0);
        }
    }

    #[test]
    fn training_lowers_the_error_and_round_trips() {
        let data = small_data();
        let settings = MlpSettings {
            hidden: vec![8, 4],
            epochs: 100,
            ..MlpSettings::default()
        };
        let zero = MlpSettings {
            epochs: 0,
            ..settings.clone()
        };
        let untrained = Mlp::train(&data, FeatureSet::Encoder, &zero).unwrap();
        let mut calls = Vec::new();
        let net = Mlp::train_with_progress(&data, FeatureSet::Encoder, &settings, |e, n| {
            calls.push((e, n));
        })
        .unwrap();
        let r = net.report();
        // One call per epoch run, against the limit.
        assert_eq!(calls, (1..=r.epochs).map(|e| (e, 100)).collect::<Vec<_>>());
        assert_eq!(
            Mlp::train(&data, FeatureSet::Encoder, &settings).unwrap(),
            net
        );
        assert!(r.epochs > 0 && r.parameters == 3 * 8 + 8 + 8 * 4 + 4 + 4 * 3 + 3);
        assert!(r.effective_parameters > 0.0 && r.effective_parameters <= r.parameters as Real);
        let e0 = crate::eval::evaluate(&untrained, &data.samples);
        let e1 = crate::eval::evaluate(&net, &data.samples);
        assert!(
            e1.s_m < 0.2 * e0.s_m && e1.theta_rad < 0.2 * e0.theta_rad,
            "{e0:?} -> {e1:?}"
        );
        let json = serde_json::to_string(&net).unwrap();
        let back = Mlp::from_json(&json).unwrap();
        assert_eq!(back, net);
        assert!(Mlp::from_json(&json.replacen("\"inputs\":3", "\"inputs\":4", 1)).is_err());
        let bad = MlpSettings {
            hidden: vec![],
            ..settings
        };
        assert!(Mlp::train(&data, FeatureSet::Encoder, &bad).is_err());
    }
}
