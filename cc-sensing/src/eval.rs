//! Errors of shape estimates: RMS per arc parameter, with φ compared on the circle.

use crate::dataset::Sample;
use crate::model::ShapeEstimator;
use cc_kinematics::{ArcParams, Real};
use serde::{Deserialize, Serialize};
use std::f64::consts::{PI, TAU};

/// Root-mean-square errors of `(s, θ, φ)` and of the curvature. SI units.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Rms {
    /// Arc length, m.
    pub s_m: Real,
    /// Bending angle, rad.
    pub theta_rad: Real,
    /// Bending direction, rad, each error wrapped into `(−π, π]`.
    pub phi_rad: Real,
    /// Curvature `κ = θ/s`, 1/m.
    pub kappa_per_m: Real,
    /// Number of samples.
    pub samples: usize,
}

/// `a − b` wrapped into `(−π, π]`.
pub fn angle_difference(a: Real, b: Real) -> Real {
    let d = (a - b).rem_euclid(TAU);
    if d > PI { d - TAU } else { d }
}

/// RMS errors of `estimates` against the labels of `samples` (paired in order).
pub fn rms(samples: &[Sample], estimates: &[ArcParams]) -> Rms {
    let n = samples.len().min(estimates.len());
    if n == 0 {
        return Rms::default();
    }
    let (mut s, mut t, mut p, mut k) = (0.0, 0.0, 0.0, 0.0);
    for (x, e) in samples.iter().zip(estimates) {
        let e = e.canonical();
        s += (e.length - x.s_m).powi(2);
        t += (e.bend_angle() - x.theta_rad).powi(2);
        p += angle_difference(e.bend_direction, x.phi_rad).powi(2);
        k += (e.curvature - x.theta_rad / x.s_m).powi(2);
    }
    let m = n as Real;
    Rms {
        s_m: (s / m).sqrt(),
        theta_rad: (t / m).sqrt(),
        phi_rad: (p / m).sqrt(),
        kappa_per_m: (k / m).sqrt(),
        samples: n,
    }
}

/// RMS errors of a model on a dataset.
pub fn evaluate<E: ShapeEstimator + ?Sized>(model: &E, samples: &[Sample]) -> Rms {
    rms(samples, &model.estimate_batch(samples))
}
