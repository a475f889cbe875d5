//! Calibration of a tendon-driven robot from recorded motion: actuator commands and measured
//! tip positions in, a calibrated robot description out.
//!
//! # The model
//! Constant-curvature sections of fixed length `L_i` (`length_max`) whose tendons run from the
//! base or end in their own module ([`cc_kinematics::actuator`]), continuous routing, and:
//!
//! * **actuation**: command `d_k` (m) → displacement `y_k = g_k (d_k − o_k)`;
//! * **play** (slack/backlash band, set by the direction of the last motion): in recording
//!   order `z_k(0) = y_k(0)`, `z_k(t) = min(y_k + b_k, max(y_k − b_k, z_k(t−1)))`, reset at
//!   the start of every recording;
//! * **statics with tendons that only pull**: the shape `x = (w_i, δ_i)` (bending vector and
//!   axial shortening per section) minimises the elastic energy `½ xᵀHx` under tensions
//!   `λ ≥ 0`: `x = H⁻¹Aᵀλ`, where row `k` of `A` is tendon `k`'s path shortening
//!   `c_k = Σ_{i passed} (r_i a_{k,i}·w_i + δ_i)`, `a_{k,i} = (cos α_{k,i}, sin α_{k,i})`,
//!   `H⁻¹ = diag(kb_i L_i, kb_i L_i, ca L_i)` and tendon `k` stretches by `ct Λ_k λ_k`. The
//!   tensions solve the LCP `λ ≥ 0, s = Qλ − z ≥ 0, λ·s = 0`, `Q = A H⁻¹ Aᵀ + ct diag(Λ)`
//!   (symmetric positive definite), by a primal-dual active set warm-started from the previous
//!   sample (exhaustive search over the active sets as a fallback, never needed on the real
//!   data). A released tendon is slack (`λ_k = 0`) and does not move the tip;
//! * **kinematics**: the arcs `(s_i, u_i, v_i) = (L_i − δ_i, w_i)` on the base pose
//!   `R_b = R_nominal Rx(ρx) Ry(ρy)`, `p_b` (the base's yaw is the hole angles'), the marker at
//!   `m` in the tool frame.
//!
//! The Jacobian of the tip with respect to every parameter is analytic (active set and play
//! clamping held): `dλ_S = Q_SS⁻¹ (dz_S − (dQ λ)_S)`, `dx = dH⁻¹ Aᵀλ + H⁻¹ dAᵀ λ + H⁻¹ Aᵀ dλ`,
//! then the arcs' derivatives; the tests check every column against central differences.
//!
//! # Parameters ([`Group`])
//! Base position and tilt, marker offset, per section the hole angle and the tendon radius,
//! bending compliance of sections 1.. relative to section 0, tendon and axial compliance, per
//! actuator a zero offset, a gain and a play half-width (one shared band by default). Any subset
//! is held fixed ([`CalibrationSettings::fixed`]); by default the marker and the gains (gains
//! and radii are exactly redundant: never free both). Section lengths stay nominal.
//!
//! # Where this departs from the issue and from opencr-mujoco
//! * Lengths are not fitted: freeing them let the fit trade length for bending (unphysical
//!   values, no better validation) in the exploration that chose this model.
//! * opencr-mujoco fits a MuJoCo model's pretensions with a multistart Powell search (75–80
//!   minutes here); this is a constant-curvature model with explicit slack, fitted by
//!   Levenberg–Marquardt with an analytic Jacobian in well under a second
//!   (`cargo bench --bench cc -- calibrate/`).
//! * Orientations and extra markers are read where a file has them but not fitted yet.
//!
//! # Levenberg–Marquardt
//! Written here rather than taken from the `levenberg-marquardt` crate: its current release is
//! built on nalgebra 0.34 (this workspace is on 0.35, so its matrices are other types), it has
//! no bounds (band, compliances and radii must stay in range; here the step is projected), and
//! it factors the full `3N × P` Jacobian by QR where the normal equations of `P ≈ 25`
//! parameters are all this needs. Marquardt scaling `JᵀJ + μ diag(JᵀJ)`, Nielsen's damping
//! update, projection onto the bounds, stop on a relative cost decrease below the tolerance.
//! A Cauchy loss is available ([`Loss::Cauchy`]): the residual of each sample is rescaled so
//! that its square is the Cauchy cost, with the exact Jacobian of that rescaling.
//!
//! # Uncertainty
//! The Gauss–Newton covariance `s² (JᵀJ)⁻¹` (`s²` the residual variance) assumes independent
//! residuals; residuals within one recorded pattern are strongly correlated (the model error of
//! a pose persists along the pattern), so the report also gives the pattern-cluster sandwich
//! `(JᵀJ)⁻¹ (Σ_p g_p g_pᵀ) (JᵀJ)⁻¹`, `g_p = J_pᵀ r_p`, which is the one to quote.
//!
//! # Data
//! [`Recording`] reads opencr-mujoco's ftdcr files ([`Recording::read_ftdcr`]) and a generic
//! CSV ([`Recording::read_csv`]):
//!
//! ```text
//! timestamp,pattern_label,servo_1_m,servo_2_m,...,tip_x_m,tip_y_m,tip_z_m[,qw,qx,qy,qz]
//! ```
//!
//! `timestamp` in s (rows are sorted by it; one file is one recording), `pattern_label`
//! optional (patterns name the per-pattern residuals; `rep<k>_tendon<X>_id<Y>_pull` marks the
//! single-tendon pulls of [`derive_wiring`]), every other column ending in `_m` an actuator
//! command in metres (positive pulls), the tip (marker) position in metres in the tracker's
//! frame, and optionally the unit quaternion of the tip frame.
//!
//! # Result on real data
//! The real three-section robot of opencr-mujoco: `RESULTS.md` at the repository root,
//! section «Calibration on the real ftdcr robot» (`cargo run --release --example
//! calibrate_ftdcr`; the figures there are pinned by `tests/it/reproduce_calibrate.rs`).
//! Speed: `cargo bench --bench cc -- calibrate/` (one evaluation of the 1620 training samples,
//! with and without the Jacobian, and the whole fit).

// Residual vectors and Jacobian rows are walked by sample index.
#![allow(clippy::needless_range_loop)]

mod data;
mod model;
mod wiring;

pub use data::{Format, Recording, family, pattern};
pub use model::Group;
pub use wiring::{Wiring, derive_wiring};

use crate::error::SensingError;
use cc_kinematics::actuator::{Actuation, SlackStatics};
use cc_kinematics::nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use cc_kinematics::param::positive;
use cc_kinematics::{Motors, Pose, Real, Robot, Routing, Section};
use model::{Geometry, Layout};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::time::Instant;

/// The residual's loss.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Loss {
    /// Least squares (default).
    #[default]
    Linear,
    /// Cauchy: each sample costs `scale² ln(1 + |e|²/scale²)` instead of `|e|²` (a tip error
    /// much larger than `scale` counts logarithmically), minimised exactly (the residual is
    /// rescaled and its Jacobian with it).
    Cauchy {
        /// Residual scale, m.
        scale: Real,
    },
}

/// Settings of [`calibrate`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CalibrationSettings {
    /// Parameter groups held fixed (default: `[Marker, Gain]`).
    pub fixed: Vec<Group>,
    /// One play half-width for every tendon instead of one each (default: `true`).
    pub shared_backlash: bool,
    /// Loss (default: [`Loss::Linear`]).
    pub loss: Loss,
    /// Levenberg–Marquardt iterations, at least 1 (default: `100`).
    pub max_iterations: usize,
    /// Stop when an accepted step lowers the cost by less than this fraction (default: `1e-8`).
    pub tolerance: Real,
    /// Start the base position at the first sample's tip minus the straight robot's tip
    /// (the recording starts at rest; default: `true`).
    pub base_from_first_sample: bool,
}

impl Default for CalibrationSettings {
    fn default() -> Self {
        Self {
            fixed: vec![Group::Marker, Group::Gain],
            shared_backlash: true,
            loss: Loss::Linear,
            max_iterations: 100,
            tolerance: 1e-8,
            base_from_first_sample: true,
        }
    }
}

impl CalibrationSettings {
    /// Checks every field.
    ///
    /// # Errors
    /// [`SensingError::Invalid`] naming the field.
    pub fn validate(&self) -> Result<(), SensingError> {
        if self.max_iterations == 0 {
            return Err(SensingError::Invalid {
                field: "max_iterations",
                value: 0.0,
                reason: "must be at least 1",
            });
        }
        positive("tolerance", self.tolerance)?;
        if let Loss::Cauchy { scale } = self.loss {
            positive("loss.scale [m]", scale)?;
        }
        if !self.fixed.contains(&Group::Gain) && !self.fixed.contains(&Group::Radius) {
            return Err(SensingError::Invalid {
                field: "fixed",
                value: Real::NAN,
                reason: "hold gain or radius fixed: a common gain of a section's tendons and its radius are exactly redundant",
            });
        }
        Ok(())
    }
}

/// Most sections [`Model::new`] takes (15 tendons: the active-set fallback tries every subset).
pub const MAX_SECTIONS: usize = 5;

/// A calibratable robot: fixed geometry and the current parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    template: cc_kinematics::RobotDescription,
    geo: Geometry,
    layout: Layout,
    params: Vec<Real>,
    /// Nominal tendon radius per section (for the bounds), m.
    nominal_radius: Vec<Real>,
    channels: Vec<String>,
}

/// How a fit ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FitStatus {
    /// The cost stopped decreasing (relative decrease below the tolerance, or a negligible step).
    Converged,
    /// `max_iterations` ran out.
    IterationLimit,
    /// No damping found a step that lowers the cost.
    NoProgress,
}

/// Residuals of one pattern, after removing the whole set's mean offset.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PatternResidual {
    /// RMS of the aligned tip error, m.
    pub rmse_aligned_m: Real,
    /// Largest aligned tip error, m.
    pub max_aligned_m: Real,
    /// Samples.
    pub samples: usize,
}

/// A model's prediction of a recording, against the measurement.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Evaluation {
    /// RMS tip error, m.
    pub rmse_m: Real,
    /// RMS tip error after removing the mean offset (opencr-mujoco's metric), m.
    pub rmse_aligned_m: Real,
    /// Largest tip error, m.
    pub max_m: Real,
    /// Largest tip error after removing the mean offset, m.
    pub max_aligned_m: Real,
    /// Mean offset prediction − measurement, m.
    pub mean_offset_m: [Real; 3],
    /// Samples.
    pub samples: usize,
    /// Per pattern ([`pattern`]).
    pub per_pattern: BTreeMap<String, PatternResidual>,
    /// Per pattern family ([`family`]).
    pub per_family: BTreeMap<String, PatternResidual>,
    /// The predicted tips, m, same frame as the data.
    #[serde(skip)]
    pub predictions: Vec<Vector3<Real>>,
}

/// One fitted (or fixed) parameter.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Estimate {
    /// `group[index]`, or `group` for a shared value.
    pub name: String,
    /// Its group.
    pub group: Group,
    /// Value, SI (m, rad, m², or dimensionless).
    pub value: Real,
    /// Gauss–Newton standard deviation, same unit (0 when fixed).
    pub sd_gauss_newton: Real,
    /// Pattern-cluster sandwich standard deviation, same unit (0 when fixed).
    pub sd_cluster: Real,
    /// Held fixed.
    pub fixed: bool,
}

/// A correlation between two fitted parameters (Gauss–Newton).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Correlation {
    /// First parameter.
    pub a: String,
    /// Second parameter.
    pub b: String,
    /// Correlation coefficient.
    pub value: Real,
}

/// The result of [`calibrate`].
#[derive(Clone, Debug, PartialEq)]
pub struct Calibration {
    /// The calibrated model ([`Model::robot`] gives its description).
    pub model: Model,
    /// How the fit ended.
    pub status: FitStatus,
    /// Levenberg–Marquardt iterations.
    pub iterations: usize,
    /// Model evaluations (with or without Jacobian).
    pub evaluations: usize,
    /// Wall-clock time of the fit, s.
    pub fit_time_s: Real,
    /// The training recording's residuals.
    pub train: Evaluation,
    /// Every parameter, free ones first in fit order, then the fixed ones.
    pub parameters: Vec<Estimate>,
    /// The ten strongest correlations between free parameters (what the data cannot separate).
    pub correlations: Vec<Correlation>,
    /// Condition number of `JᵀJ` at the solution, its columns scaled to unit norm (so that
    /// the parameters' units do not set it).
    pub condition_number: Real,
}

impl Model {
    /// A model of `robot` (its `actuation` block, if any, gives the starting values; without
    /// it: offsets 0, gains 1, play 0.05 mm, bending compliances 1, tendon and axial
    /// compliance `0.1 r²` and `0.025 r²`, `r` the mean tendon radius).
    ///
    /// # Errors
    /// [`SensingError::Invalid`] for a robot the model cannot describe: routing other than
    /// continuous.
    pub fn new(robot: &Robot) -> Result<Self, SensingError> {
        let d = robot.description();
        let n = d.sections.len();
        if d.sections.iter().any(|s| s.routing != Routing::Continuous) {
            return Err(SensingError::Invalid {
                field: "sections[].routing",
                value: Real::NAN,
                reason: "the calibration model needs continuous routing",
            });
        }
        if n > MAX_SECTIONS {
            return Err(SensingError::Invalid {
                field: "sections",
                value: n as Real,
                reason: "the calibration model takes at most 5 sections",
            });
        }
        let layout = Layout::new(n);
        let mut routes = Vec::with_capacity(3 * n);
        for j in 0..n {
            for h in 0..3 {
                let route = robot.actuator_route(3 * j + h).unwrap_or(&[]);
                let phi = d.sections[j].tendon_angles[0];
                routes.push(route.iter().map(|&(i, a)| (i, a - phi)).collect());
            }
        }
        let connectors = d.sections[..n - 1]
            .iter()
            .map(|s| {
                (
                    *s.connector.rotation.matrix(),
                    s.connector.translation.vector,
                )
            })
            .collect();
        let last = &d.sections[n - 1].connector;
        let geo = Geometry {
            lengths: d.sections.iter().map(|s| s.length_max).collect(),
            routes,
            connectors,
            tool_rotation: *last.rotation.matrix(),
            base_rotation: *d.base.rotation.matrix(),
        };
        let mut p = vec![0.0; layout.total];
        let put = |p: &mut Vec<Real>, g: Group, i: usize, v: Real| p[layout.at(g) + i] = v;
        let t = d.base.translation.vector;
        for c in 0..3 {
            put(&mut p, Group::BasePosition, c, t[c]);
            put(&mut p, Group::Marker, c, last.translation.vector[c]);
        }
        let mean_r = d.sections.iter().map(|s| s.tendon_radius).sum::<Real>() / n as Real;
        for (i, s) in d.sections.iter().enumerate() {
            put(&mut p, Group::HoleAngle, i, s.tendon_angles[0]);
            put(&mut p, Group::Radius, i, s.tendon_radius);
        }
        let act = d.actuation.clone().unwrap_or_default();
        let statics = act.statics.clone().unwrap_or_else(|| SlackStatics {
            bending: vec![1.0; n],
            tendon: 0.1 * mean_r * mean_r,
            axial: 0.025 * mean_r * mean_r,
        });
        for i in 0..n {
            put(&mut p, Group::Bending, i, statics.bending[i]);
        }
        put(&mut p, Group::TendonCompliance, 0, statics.tendon);
        put(&mut p, Group::AxialCompliance, 0, statics.axial);
        let default_band = if d.actuation.is_some() { 0.0 } else { 5e-5 };
        for k in 0..3 * n {
            put(&mut p, Group::Gain, k, act.gain(k));
            put(&mut p, Group::Offset, k, act.offset(k));
            put(
                &mut p,
                Group::Backlash,
                k,
                if act.backlash.is_empty() {
                    default_band
                } else {
                    act.backlash(k)
                },
            );
        }
        Ok(Self {
            template: d.clone(),
            geo,
            layout,
            params: p,
            nominal_radius: d.sections.iter().map(|s| s.tendon_radius).collect(),
            channels: act.channels,
        })
    }

    /// A model whose data channels are `wiring`'s (its hole angles applied to `robot` first).
    ///
    /// # Errors
    /// As [`Self::new`].
    pub fn with_wiring(robot: &Robot, wiring: &Wiring) -> Result<Self, SensingError> {
        let mut m = Self::new(&wiring.apply(robot)?)?;
        m.channels = wiring.channels.clone();
        Ok(m)
    }

    /// Number of sections.
    pub fn sections(&self) -> usize {
        self.layout.n
    }

    /// The value of `group[index]`.
    pub fn parameter(&self, group: Group, index: usize) -> Real {
        self.params[self.layout.at(group) + index]
    }

    /// Sets `group[index]` (for studies and tests; [`calibrate`] sets them all).
    pub fn set_parameter(&mut self, group: Group, index: usize, value: Real) {
        let i = self.layout.at(group) + index;
        self.params[i] = value;
    }

    /// The data channel of each actuator (empty: columns in actuator order).
    pub fn channels(&self) -> &[String] {
        &self.channels
    }

    /// The commands of a recording in actuator order, and where the recording starts.
    fn commands(&self, rec: &Recording) -> Result<(Vec<Vec<Real>>, Vec<bool>), SensingError> {
        let nt = 3 * self.layout.n;
        let cols: Vec<usize> = if self.channels.is_empty() {
            if rec.channels.len() != nt {
                return Err(SensingError::DimensionMismatch {
                    what: "actuator columns of the recording",
                    expected: nt,
                    got: rec.channels.len(),
                });
            }
            (0..nt).collect()
        } else {
            self.channels
                .iter()
                .map(|name| {
                    rec.channels
                        .iter()
                        .position(|c| {
                            c == name
                                || c.strip_suffix("_mm").or_else(|| c.strip_suffix("_m"))
                                    == name.strip_suffix("_mm").or_else(|| name.strip_suffix("_m"))
                        })
                        .ok_or_else(|| {
                            SensingError::Csv(format!(
                                "{}: no column for actuator channel {name}",
                                rec.source
                            ))
                        })
                })
                .collect::<Result<_, _>>()?
        };
        let d = rec
            .commands
            .iter()
            .map(|row| cols.iter().map(|&c| row[c]).collect())
            .collect();
        let mut starts = vec![false; rec.len()];
        if let Some(s) = starts.first_mut() {
            *s = true;
        }
        Ok((d, starts))
    }

    /// The predicted tip of every sample (m, the recording's frame).
    ///
    /// # Errors
    /// Columns that do not match the model's channels.
    pub fn predict(&self, rec: &Recording) -> Result<Vec<Vector3<Real>>, SensingError> {
        let (d, starts) = self.commands(rec)?;
        Ok(model::predict(&self.geo, &self.layout, &self.params, &d, &starts, false).tips)
    }

    /// The prediction against the measurement.
    ///
    /// # Errors
    /// As [`Self::predict`]; an empty recording.
    pub fn evaluate(&self, rec: &Recording) -> Result<Evaluation, SensingError> {
        if rec.is_empty() {
            return Err(SensingError::Empty { what: "recording" });
        }
        Ok(evaluation(self.predict(rec)?, rec))
    }

    /// The calibrated robot description: the fitted geometry (tendon radii, hole angles, base
    /// pose, marker as the tool connector) and an `actuation` block with the channels, offsets,
    /// gains, play and statics. [`Model::new`] reads it back.
    ///
    /// # Errors
    /// A parameter the description refuses (e.g. a radius too large for the bend limit).
    pub fn robot(&self) -> Result<Robot, SensingError> {
        let mut d = self.template.clone();
        let n = self.layout.n;
        d.base = model::base_pose(&self.geo, &self.layout, &self.params);
        for (j, sec) in d.sections.iter_mut().enumerate() {
            sec.tendon_radius = self.parameter(Group::Radius, j);
            let phi = self.parameter(Group::HoleAngle, j);
            let own: [Real; 3] = std::array::from_fn(|h| {
                let route = &self.geo.routes[3 * j + h];
                phi + route.iter().find(|(i, _)| *i == j).map_or(0.0, |r| r.1)
            });
            sec.tendon_angles = own;
            if sec.motors == Motors::Base && j > 0 {
                let prox: Vec<[Real; 3]> = (0..j)
                    .map(|i| {
                        std::array::from_fn(|h| {
                            let route = &self.geo.routes[3 * j + h];
                            phi + route.iter().find(|(ii, _)| *ii == i).map_or(0.0, |r| r.1)
                        })
                    })
                    .collect();
                let straight = prox.iter().all(|row| row == &own);
                sec.proximal_angles = (!straight).then_some(prox);
            }
        }
        let last = &mut d.sections[n - 1].connector;
        last.translation.vector = Vector3::new(
            self.parameter(Group::Marker, 0),
            self.parameter(Group::Marker, 1),
            self.parameter(Group::Marker, 2),
        );
        let nt = 3 * n;
        d.actuation = Some(Actuation {
            channels: self.channels.clone(),
            offsets: (0..nt).map(|k| self.parameter(Group::Offset, k)).collect(),
            gains: (0..nt).map(|k| self.parameter(Group::Gain, k)).collect(),
            backlash: (0..nt)
                .map(|k| self.parameter(Group::Backlash, k))
                .collect(),
            statics: Some(SlackStatics {
                bending: (0..n).map(|i| self.parameter(Group::Bending, i)).collect(),
                tendon: self.parameter(Group::TendonCompliance, 0),
                axial: self.parameter(Group::AxialCompliance, 0),
            }),
        });
        Ok(Robot::new(d)?)
    }

    /// The shape (arcs, tensions) of every sample of a recording.
    ///
    /// # Errors
    /// As [`Self::predict`].
    pub fn shapes(&self, rec: &Recording) -> Result<Vec<SampleShape>, SensingError> {
        let (d, starts) = self.commands(rec)?;
        let p = model::predict(&self.geo, &self.layout, &self.params, &d, &starts, false);
        Ok(p.shapes
            .into_iter()
            .map(|s| SampleShape {
                arcs: s.arcs,
                tensions: s.tension,
            })
            .collect())
    }

    /// Places the base so that the straight robot's tip is at `tip` (the base rotation kept).
    pub fn place_base(&mut self, tip: Vector3<Real>) {
        let straight = vec![vec![0.0; 3 * self.layout.n]];
        let mut p = self.params.clone();
        for c in 0..3 {
            p[self.layout.at(Group::BasePosition) + c] = 0.0;
        }
        // Zero commands with zero offsets put every tendon at rest: the straight robot.
        for k in 0..3 * self.layout.n {
            p[self.layout.at(Group::Offset) + k] = 0.0;
        }
        let t = model::predict(&self.geo, &self.layout, &p, &straight, &[true], false).tips[0];
        for c in 0..3 {
            self.params[self.layout.at(Group::BasePosition) + c] = tip[c] - t[c];
        }
    }

    /// Motor commands (m, actuator order, as the `offsets` of the description) that put the
    /// tip (marker) at `target` (m, the data's frame) in this model, statics included, with
    /// every tendon kept taut at no less than the tension a common pull of `pretension` (m)
    /// gives the straight robot.
    ///
    /// Solved in tension space, where the model is smooth: with every tension positive the
    /// tendon displacements are `z = Q λ` and the shape `x = H⁻¹ Aᵀ λ` (see the [module
    /// docs](self)), so damped least-norm Gauss–Newton steps on `λ` (3 tip coordinates, `3n`
    /// tensions; projected onto `λ ≥ λ_min`) converge without the kinks that slack tendons
    /// put into the map from commands; the commands are then `d = o + z / g`. The play is not
    /// applied (it depends on the approach; the answer is a tendon at the centre of its band).
    ///
    /// The target is approached by continuation (eight equal stages from the straight robot's
    /// tip, each warm-started from the last): one Gauss–Newton run from straight crawls on
    /// strongly bent targets. A target out of reach ends [`CommandStatus::Stalled`] with the
    /// best commands.
    ///
    /// # Errors
    /// [`SensingError::Invalid`] for a non-finite target or a pretension that is not positive.
    pub fn solve_commands(
        &self,
        target: Vector3<Real>,
        pretension: Real,
    ) -> Result<CommandSolution, SensingError> {
        let nt = 3 * self.layout.n;
        if let Some(v) = target.iter().copied().find(|v| !v.is_finite()) {
            return Err(SensingError::Invalid {
                field: "target",
                value: v,
                reason: "must be finite",
            });
        }
        positive("pretension [m]", pretension)?;
        let mut p = self.params.clone();
        let band = self.layout.at(Group::Backlash);
        p[band..band + nt].iter_mut().for_each(|b| *b = 0.0);
        let q = model::compliance(&self.geo, &self.layout, &p);
        let row_max = (0..nt)
            .map(|k| q.row(k).sum())
            .fold(Real::NEG_INFINITY, Real::max)
            .max(Real::MIN_POSITIVE);
        let lambda_min = pretension / row_max;
        let gains: Vec<Real> = (0..nt).map(|k| self.parameter(Group::Gain, k)).collect();
        let offsets: Vec<Real> = (0..nt).map(|k| self.parameter(Group::Offset, k)).collect();
        let commands = |lam: &DVector<Real>| -> Vec<Real> {
            let z = &q * lam;
            (0..nt).map(|k| offsets[k] + z[k] / gains[k]).collect()
        };
        // Tip and ∂tip/∂λ = ∂tip/∂d · diag(1/g) · Q, with ∂tip/∂d_k = −∂tip/∂o_k.
        let tip_jac = |lam: &DVector<Real>| {
            let d = commands(lam);
            let pr = model::predict(&self.geo, &self.layout, &p, &[d], &[true], true);
            let j = pr
                .jacobian
                .unwrap_or_else(|| DMatrix::zeros(3, self.layout.total));
            let off = self.layout.at(Group::Offset);
            let jd = DMatrix::from_fn(3, nt, |r, k| -j[(r, off + k)] / gains[k]);
            (pr.tips[0], jd * &q)
        };
        let mut lam = DVector::from_element(nt, lambda_min);
        let (mut tip, mut jl) = tip_jac(&lam);
        let start = tip;
        let mut err = (target - tip).norm();
        let mut status = CommandStatus::IterationLimit;
        let mut iterations = 0;
        // Continuation: the target approached in STAGES equal steps from the straight robot's
        // tip, each stage warm-started from the last (the map bends strongly; one Gauss–Newton
        // run from straight can crawl), the last stage solved to 1 nm.
        const STAGES: usize = 8;
        for stage in 1..=STAGES {
            let last = stage == STAGES;
            let goal = start + (target - start) * (stage as Real / STAGES as Real);
            let tol = if last { 1e-9 } else { 1e-7 };
            let mut e_goal = (goal - tip).norm();
            let mut mu: Real = 1e-6;
            for _ in 0..if last { 100 } else { 30 } {
                if e_goal < tol {
                    break;
                }
                iterations += 1;
                let e = goal - tip;
                let mut improved = false;
                for _ in 0..30 {
                    // Least-norm damped step on the tensions off their bound: drop those the
                    // step would push below it and solve again (at most 3n times).
                    let mut free: Vec<bool> = vec![true; nt];
                    let mut step = DVector::zeros(nt);
                    for _ in 0..=nt {
                        let jf =
                            DMatrix::from_fn(3, nt, |r, k| if free[k] { jl[(r, k)] } else { 0.0 });
                        let jjt = &jf * jf.transpose();
                        let a = &jjt + Matrix3::identity() * (mu * jjt.trace().max(1e-300) / 3.0);
                        step = match a.try_inverse() {
                            Some(inv) => jf.transpose() * (inv * e),
                            None => DVector::zeros(nt),
                        };
                        let mut dropped = false;
                        for k in 0..nt {
                            if free[k] && lam[k] + step[k] < lambda_min {
                                free[k] = false;
                                dropped = true;
                            }
                        }
                        if !dropped {
                            break;
                        }
                    }
                    let ln = (&lam + step).map(|v| v.max(lambda_min));
                    let (tn, jn) = tip_jac(&ln);
                    let en = (goal - tn).norm();
                    if en < e_goal {
                        (lam, tip, jl, e_goal) = (ln, tn, jn, en);
                        mu = (mu * 0.3).max(1e-12);
                        improved = true;
                        break;
                    }
                    mu *= 10.0;
                }
                if !improved {
                    if last {
                        status = CommandStatus::Stalled;
                    }
                    break;
                }
            }
            err = (target - tip).norm();
        }
        if err < 1e-9 {
            status = CommandStatus::Converged;
        }
        Ok(CommandSolution {
            status,
            commands: commands(&lam),
            tensions: lam.iter().copied().collect(),
            tip,
            position_error: err,
            iterations,
        })
    }

    /// The full Jacobian (3N × P) of the tips with respect to every parameter, in the order of
    /// [`Group::ALL`] (for tests against finite differences).
    ///
    /// # Errors
    /// As [`Self::predict`].
    pub fn jacobian(&self, rec: &Recording) -> Result<DMatrix<Real>, SensingError> {
        let (d, starts) = self.commands(rec)?;
        let p = model::predict(&self.geo, &self.layout, &self.params, &d, &starts, true);
        Ok(p.jacobian.unwrap_or_else(|| DMatrix::zeros(0, 0)))
    }

    /// The full parameter vector, in the order of [`Group::ALL`] (see [`Self::jacobian`]).
    pub fn parameters(&self) -> &[Real] {
        &self.params
    }

    /// Replaces the full parameter vector.
    ///
    /// # Errors
    /// [`SensingError::DimensionMismatch`] for a wrong length.
    pub fn set_parameters(&mut self, p: &[Real]) -> Result<(), SensingError> {
        if p.len() != self.params.len() {
            return Err(SensingError::DimensionMismatch {
                what: "parameter vector",
                expected: self.params.len(),
                got: p.len(),
            });
        }
        self.params.copy_from_slice(p);
        Ok(())
    }

    /// The name of full-vector entry `i` (`hole_angle[2]`).
    pub fn parameter_name(&self, i: usize) -> String {
        let (g, k) = self.layout.locate(i);
        format!("{}[{k}]", g.name())
    }

    fn bounds(&self, g: Group, k: usize) -> (Real, Real) {
        match g {
            Group::Radius => (0.5 * self.nominal_radius[k], 2.0 * self.nominal_radius[k]),
            Group::Bending => (0.1, 10.0),
            Group::TendonCompliance | Group::AxialCompliance => (0.0, 1e-3),
            Group::Backlash => (0.0, 2e-3),
            Group::Gain => (0.5, 2.0),
            _ => (Real::NEG_INFINITY, Real::INFINITY),
        }
    }
}

/// How [`Model::solve_commands`] ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CommandStatus {
    /// The tip is within 1 nm of the target.
    Converged,
    /// The iteration limit (30 per intermediate stage, 100 for the last) ran out.
    IterationLimit,
    /// No damped step lowers the error (e.g. the target is out of reach): best commands
    /// returned.
    Stalled,
}

/// The answer of [`Model::solve_commands`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CommandSolution {
    /// How it ended.
    pub status: CommandStatus,
    /// Motor commands, m, actuator order (channel names: [`Model::channels`]).
    pub commands: Vec<Real>,
    /// Tendon tensions, units of the first section's bending stiffness, 1/m².
    pub tensions: Vec<Real>,
    /// The model's tip at those commands, m.
    pub tip: Vector3<Real>,
    /// Distance from the target, m.
    pub position_error: Real,
    /// Gauss–Newton iterations, all stages.
    pub iterations: usize,
}

/// The shape of one sample.
#[derive(Clone, Debug, PartialEq)]
pub struct SampleShape {
    /// Exponential coordinates of every section.
    pub arcs: Vec<cc_kinematics::ExpCoords>,
    /// Tension of every tendon, units of the first section's bending stiffness, 1/m².
    pub tensions: Vec<Real>,
}

fn residual_stats(errors: &[Vector3<Real>]) -> (Real, Real) {
    let n = errors.len().max(1) as Real;
    let rms = (errors.iter().map(|e| e.norm_squared()).sum::<Real>() / n).sqrt();
    let max = errors.iter().map(|e| e.norm()).fold(0.0, Real::max);
    (rms, max)
}

fn evaluation(pred: Vec<Vector3<Real>>, rec: &Recording) -> Evaluation {
    let err: Vec<Vector3<Real>> = pred.iter().zip(&rec.tips).map(|(p, m)| p - m).collect();
    let mean = err.iter().fold(Vector3::zeros(), |a, e| a + e) / err.len().max(1) as Real;
    let aligned: Vec<Vector3<Real>> = err.iter().map(|e| e - mean).collect();
    let (rmse, max) = residual_stats(&err);
    let (rmse_al, max_al) = residual_stats(&aligned);
    let group = |key: fn(&str) -> String| {
        let mut out: BTreeMap<String, Vec<Vector3<Real>>> = BTreeMap::new();
        for (l, e) in rec.labels.iter().zip(&aligned) {
            out.entry(key(l)).or_default().push(*e);
        }
        out.into_iter()
            .map(|(k, v)| {
                let (r, m) = residual_stats(&v);
                (
                    k,
                    PatternResidual {
                        rmse_aligned_m: r,
                        max_aligned_m: m,
                        samples: v.len(),
                    },
                )
            })
            .collect()
    };
    Evaluation {
        rmse_m: rmse,
        rmse_aligned_m: rmse_al,
        max_m: max,
        max_aligned_m: max_al,
        mean_offset_m: [mean.x, mean.y, mean.z],
        samples: err.len(),
        per_pattern: group(pattern),
        per_family: group(family),
        predictions: pred,
    }
}

/// A robot of fixed-length sections (`lengths`, m, base first) with three tendons each, routed
/// from the base, `distance` (m) from the backbone at 120° spacing (hole 0 at 90°, as the
/// dissertation's), continuous routing, no connectors, the tool `marker` (m) above the last
/// section: the initial robot of `cctk calibrate --lengths`.
///
/// # Errors
/// [`SensingError::Description`] for lengths or a distance the description refuses.
pub fn nominal_robot(
    lengths: &[Real],
    distance: Real,
    marker: Real,
) -> Result<Robot, SensingError> {
    let sections = lengths
        .iter()
        .enumerate()
        .map(|(i, &l)| Section {
            tendon_radius: distance,
            tendon_angles: cc_kinematics::DEFAULT_TENDON_ANGLES,
            routing: Routing::Continuous,
            length_min: l,
            length_max: l,
            bend_max: std::f64::consts::PI.min(0.5 * l / distance.max(Real::MIN_POSITIVE)),
            curvature_max: None,
            body_radius: None,
            connector: if i + 1 == lengths.len() {
                Pose::translation(0.0, 0.0, marker)
            } else {
                Pose::identity()
            },
            motors: Motors::Base,
            proximal_angles: None,
        })
        .collect();
    Ok(Robot::new(cc_kinematics::RobotDescription {
        name: None,
        base: Pose::identity(),
        sections,
        actuation: None,
    })?)
}

/// The Cauchy loss as a residual: `r̃ = φ(|e|) e/|e|` with `φ(n)² = ρ(n²) = c² ln(1 + n²/c²)`,
/// so that `|r̃|² = ρ`, and its derivative `∂r̃/∂e = (φ/n)(I − ê êᵀ) + φ′ ê êᵀ`,
/// `φ′ = ρ′(n²) n / φ`, `ρ′ = 1/(1 + n²/c²)` (the exact Jacobian of the robust cost; both
/// factors tend to 1 as `n → 0`).
fn cauchy(e: Vector3<Real>, c: Real) -> (Vector3<Real>, Matrix3<Real>) {
    let n = e.norm();
    let t = (n / c).powi(2);
    if t < 1e-12 {
        return (e, Matrix3::identity());
    }
    let phi = c * t.ln_1p().sqrt();
    let ratio = phi / n;
    let dphi = n / ((1.0 + t) * phi);
    let u = e / n;
    let uu = u * u.transpose();
    let m = (Matrix3::identity() - uu) * ratio + uu * dphi;
    (e * ratio, m)
}

/// The free parameters: each a list of tied full-vector indices.
fn free_groups(model: &Model, settings: &CalibrationSettings) -> Vec<Vec<usize>> {
    let lay = &model.layout;
    let mut out = Vec::new();
    for g in Group::ALL {
        if settings.fixed.contains(&g) {
            continue;
        }
        let start = lay.at(g);
        let len = g.len(lay.n);
        match g {
            // kb_0 = 1 sets the unit of the tensions.
            Group::Bending => out.extend((start + 1..start + len).map(|i| vec![i])),
            Group::Backlash if settings.shared_backlash => out.push((start..start + len).collect()),
            _ => out.extend((start..start + len).map(|i| vec![i])),
        }
    }
    out
}

/// Fits `initial` to a recording by Levenberg–Marquardt (see the [module docs](self)).
///
/// # Errors
/// Invalid settings, an empty recording, columns that do not match the model's channels.
pub fn calibrate(
    initial: &Model,
    train: &Recording,
    settings: &CalibrationSettings,
) -> Result<Calibration, SensingError> {
    settings.validate()?;
    if train.is_empty() {
        return Err(SensingError::Empty {
            what: "training recording",
        });
    }
    let t0 = Instant::now();
    let mut model = initial.clone();
    if settings.base_from_first_sample {
        model.place_base(train.tips[0]);
    }
    let (d, starts) = model.commands(train)?;
    let groups = free_groups(&model, settings);
    let np = groups.len();
    let lay = model.layout.clone();
    let bounds: Vec<(Real, Real)> = groups
        .iter()
        .map(|g| {
            let (grp, k) = lay.locate(g[0]);
            model.bounds(grp, k)
        })
        .collect();
    let get = |p: &[Real]| -> DVector<Real> {
        DVector::from_iterator(np, groups.iter().map(|g| p[g[0]]))
    };
    let set = |p: &mut Vec<Real>, x: &DVector<Real>| {
        for (g, v) in groups.iter().zip(x.iter()) {
            for &i in g {
                p[i] = *v;
            }
        }
    };
    let mut x = get(&model.params);
    for (v, (lo, hi)) in x.iter_mut().zip(&bounds) {
        *v = v.clamp(*lo, *hi);
    }
    let mut evaluations = 0;
    // Residuals (weighted) and the reduced Jacobian.
    let eval = |x: &DVector<Real>, jac: bool| {
        let mut p = model.params.clone();
        set(&mut p, x);
        let pr = model::predict(&model.geo, &lay, &p, &d, &starts, jac);
        let nres = 3 * d.len();
        let mut r = DVector::zeros(nres);
        // Per sample, the residual r̃ = M-scaled error and its derivative M = ∂r̃/∂e (3 × 3).
        let mut scale_of: Vec<Matrix3<Real>> = Vec::with_capacity(d.len());
        for (s, (t, m)) in pr.tips.iter().zip(&train.tips).enumerate() {
            let e = t - m;
            let (rs, ms) = match settings.loss {
                Loss::Linear => (e, Matrix3::identity()),
                Loss::Cauchy { scale } => cauchy(e, scale),
            };
            for c in 0..3 {
                r[3 * s + c] = rs[c];
            }
            scale_of.push(ms);
        }
        let j = pr.jacobian.map(|full| {
            let mut out = DMatrix::zeros(nres, np);
            for (col, g) in groups.iter().enumerate() {
                for &i in g {
                    let mut c = out.column_mut(col);
                    c += full.column(i);
                }
            }
            if matches!(settings.loss, Loss::Cauchy { .. }) {
                for (s, ms) in scale_of.iter().enumerate() {
                    let rows = ms * out.rows(3 * s, 3);
                    out.rows_mut(3 * s, 3).copy_from(&rows);
                }
            }
            out
        });
        (r, j)
    };
    let (mut r, j0) = eval(&x, true);
    evaluations += 1;
    let mut j = j0.unwrap_or_else(|| DMatrix::zeros(0, 0));
    let mut cost = r.norm_squared();
    let mut mu: Real = 1e-3;
    let mut nu: Real = 2.0;
    let mut status = FitStatus::IterationLimit;
    let mut iterations = 0;
    for it in 0..settings.max_iterations {
        iterations = it + 1;
        let g = j.transpose() * &r;
        let h = j.transpose() * &j;
        let dg: Vec<Real> = (0..np).map(|i| h[(i, i)].max(1e-300)).collect();
        let mut improved = None;
        for _ in 0..20 {
            let mut a = h.clone();
            for i in 0..np {
                a[(i, i)] += mu * dg[i];
            }
            let Some(step) = a.cholesky().map(|c| -c.solve(&g)) else {
                mu *= nu;
                nu *= 2.0;
                continue;
            };
            let mut xn = &x + step;
            for (v, (lo, hi)) in xn.iter_mut().zip(&bounds) {
                *v = v.clamp(*lo, *hi);
            }
            let (rn, _) = eval(&xn, false);
            evaluations += 1;
            let cn = rn.norm_squared();
            let dx = &xn - &x;
            let pred = -(2.0 * g.dot(&dx)) - dx.dot(&(&h * &dx));
            let rho = (cost - cn) / pred.max(1e-300);
            if cn < cost {
                mu *= (1.0 / 3.0 as Real).max(1.0 - (2.0 * rho - 1.0).powi(3));
                nu = 2.0;
                improved = Some((xn, cn, dx));
                break;
            }
            mu *= nu;
            nu *= 2.0;
        }
        let Some((xn, cn, dx)) = improved else {
            status = FitStatus::NoProgress;
            break;
        };
        let rel = (cost - cn) / cost;
        let step_small = dx
            .iter()
            .zip(xn.iter())
            .all(|(s, v)| s.abs() <= 1e-12 * (1e-3 + v.abs()));
        x = xn;
        cost = cn;
        let (rn, jn) = eval(&x, true);
        evaluations += 1;
        r = rn;
        j = jn.unwrap_or_else(|| DMatrix::zeros(0, 0));
        if rel < settings.tolerance || step_small {
            status = FitStatus::Converged;
            break;
        }
    }
    set(&mut model.params, &x);
    let fit_time_s = t0.elapsed().as_secs_f64();
    // ---- report
    let h = j.transpose() * &j;
    let dof = (r.len() as Real - np as Real).max(1.0);
    let s2 = r.norm_squared() / dof;
    let hinv = h
        .clone()
        .try_inverse()
        .unwrap_or_else(|| DMatrix::from_element(np, np, Real::NAN));
    let cov = &hinv * s2;
    let mut meat = DMatrix::<Real>::zeros(np, np);
    let pats: Vec<String> = train.labels.iter().map(|l| pattern(l)).collect();
    let mut by_pattern: BTreeMap<&str, DVector<Real>> = BTreeMap::new();
    for (s, p) in pats.iter().enumerate() {
        let gp = by_pattern.entry(p).or_insert_with(|| DVector::zeros(np));
        for c in 0..3 {
            let row = 3 * s + c;
            for k in 0..np {
                gp[k] += j[(row, k)] * r[row];
            }
        }
    }
    for gp in by_pattern.values() {
        meat += gp * gp.transpose();
    }
    let covc = &hinv * meat * &hinv;
    // Columns scaled to unit norm first: the parameters' units (m, rad, m²) would otherwise
    // set the condition number.
    let dscale: Vec<Real> = (0..np)
        .map(|i| 1.0 / h[(i, i)].max(1e-300).sqrt())
        .collect();
    let hs = DMatrix::from_fn(np, np, |a, b| h[(a, b)] * dscale[a] * dscale[b]);
    let eig = hs.symmetric_eigenvalues();
    let (emin, emax) = eig
        .iter()
        .fold((Real::INFINITY, 0.0 as Real), |(a, b), &e| {
            (a.min(e), b.max(e))
        });
    let name_of = |g: &Vec<usize>| {
        if g.len() > 1 {
            lay.locate(g[0]).0.name().to_owned()
        } else {
            model.parameter_name(g[0])
        }
    };
    let mut parameters: Vec<Estimate> = groups
        .iter()
        .enumerate()
        .map(|(k, g)| Estimate {
            name: name_of(g),
            group: lay.locate(g[0]).0,
            value: x[k],
            sd_gauss_newton: cov[(k, k)].max(0.0).sqrt(),
            sd_cluster: covc[(k, k)].max(0.0).sqrt(),
            fixed: false,
        })
        .collect();
    for i in 0..lay.total {
        if !groups.iter().any(|g| g.contains(&i)) {
            parameters.push(Estimate {
                name: model.parameter_name(i),
                group: lay.locate(i).0,
                value: model.params[i],
                sd_gauss_newton: 0.0,
                sd_cluster: 0.0,
                fixed: true,
            });
        }
    }
    let mut correlations = Vec::new();
    for a in 0..np {
        for b in a + 1..np {
            let c = cov[(a, b)] / (cov[(a, a)] * cov[(b, b)]).sqrt();
            if c.is_finite() {
                correlations.push(Correlation {
                    a: name_of(&groups[a]),
                    b: name_of(&groups[b]),
                    value: c,
                });
            }
        }
    }
    correlations.sort_by(|p, q| q.value.abs().total_cmp(&p.value.abs()));
    correlations.truncate(10);
    let train_eval = model.evaluate(train)?;
    Ok(Calibration {
        model,
        status,
        iterations,
        evaluations,
        fit_time_s,
        train: train_eval,
        parameters,
        correlations,
        condition_number: if emin > 0.0 {
            emax / emin
        } else {
            Real::INFINITY
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cauchy_residual_squares_to_the_loss_and_its_jacobian_matches_differences() {
        let c = 3e-3;
        for e in [
            Vector3::new(1e-3, -2e-3, 0.5e-3),
            Vector3::new(2e-2, 1e-2, -3e-2),
            Vector3::new(1e-9, 0.0, 0.0),
        ] {
            let (r, m) = cauchy(e, c);
            let rho = c * c * (e.norm_squared() / (c * c)).ln_1p();
            // A few ulps of ρ (below t = 1e-12 the residual is e itself: ρ = |e|²(1 − t/2 …)).
            assert!(
                (r.norm_squared() - rho).abs() <= 1e-12 * rho.max(1e-30),
                "{e}"
            );
            let h = 1e-9;
            for k in 0..3 {
                let mut ep = e;
                ep[k] += h;
                let mut em = e;
                em[k] -= h;
                let fd = (cauchy(ep, c).0 - cauchy(em, c).0) / (2.0 * h);
                // Central differences with h = 1e-9 m on residuals of ~1e-2 m: rounding
                // ε·1e-2/h ≈ 2e-9, truncation h²·|r'''| ≲ 1e-18 / c² ≈ 1e-13.
                assert!((fd - m.column(k)).norm() < 1e-6, "{e} column {k}");
            }
        }
    }
}
