//! Training of an [`Mlp`]: Levenberg–Marquardt with Bayesian regularization, the epoch
//! loop and its steps (the parent module's docs, "Training", give the method).

use super::{Layer, Mlp, MlpSettings, TrainStatus, TrainingReport, radbas};
use crate::dataset::{Dataset, FeatureSet, Sample};
use crate::error::SensingError;
use crate::model::{Scaler, design};
use cc_kinematics::Real;
use nalgebra::{DMatrix, DVector};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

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

/// Most weights and biases a network [`Mlp::train`] accepts: 5000. Each epoch builds the
/// `N × N` Gauss–Newton matrix and solves it (200 MB and about 4·10¹⁰ operations at 5000,
/// seconds per epoch); Table 4.1's networks have a few hundred.
pub const MAX_PARAMETERS: usize = 5000;

/// Weights and biases of a network of `inputs` inputs, `hidden` layers and 3 outputs
/// (saturating: a huge layer gives `usize::MAX`, not a wrapped count).
pub fn parameter_count(inputs: usize, hidden: &[usize]) -> usize {
    let mut n: usize = 0;
    let mut prev = inputs;
    for &h in hidden.iter().chain(&[3]) {
        n = n.saturating_add(prev.saturating_add(1).saturating_mul(h));
        prev = h;
    }
    n
}

impl Mlp {
    /// Trains a network on `data` (module docs).
    ///
    /// # Errors
    /// [`SensingError::Invalid`] for invalid settings ([`MlpSettings::validate`]) or a
    /// network of more than [`MAX_PARAMETERS`] weights and biases,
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
        let np = parameter_count(features.len(), &settings.hidden);
        if np > MAX_PARAMETERS {
            return Err(SensingError::Invalid {
                field: "mlp.hidden",
                value: np as Real,
                reason: "weights and biases these hidden layers give: at most 5000 (training \
                         holds a square matrix of that size per epoch)",
            });
        }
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
