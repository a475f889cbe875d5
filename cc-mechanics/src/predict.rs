//! Warm-start predictors along trajectories: polynomial extrapolation of the last solutions,
//! shared by both models.

use cc_kinematics::Real;
use std::ops::{Add, Mul};

/// Solutions kept for extrapolation along trajectories.
pub(crate) const HISTORY: usize = 5;

/// Polynomial extrapolation of order `p` (0–3) of `h` (latest first, at least `p + 1` entries)
/// one step ahead: the binomial formulas `Σ (−1)^k C(p+1, k+1) h_k`.
pub(crate) fn extrapolate<T>(h: &[T], p: usize) -> T
where
    T: Clone + Add<Output = T> + Mul<Real, Output = T>,
{
    const C: [[Real; 4]; 4] = [
        [1.0, 0.0, 0.0, 0.0],
        [2.0, -1.0, 0.0, 0.0],
        [3.0, -3.0, 1.0, 0.0],
        [4.0, -6.0, 4.0, -1.0],
    ];
    let mut out = h[0].clone() * C[p][0];
    for k in 1..=p {
        out = out + h[k].clone() * C[p][k];
    }
    out
}

/// The next solution's first guess: `h` (latest first) extrapolated one step, by the
/// polynomial order (0 to 3) that would have predicted the latest entry best from the ones
/// before it (`dist` measures the miss): quadratic or cubic on a smooth trajectory (on the
/// benchmark's, a first residual of 1e-7 instead of 1e-5 for the linear guess), constant
/// where the inputs jump. `None` for an empty history.
pub(crate) fn predict<T>(h: &[T], dist: impl Fn(&T, &T) -> Real) -> Option<T>
where
    T: Clone + Add<Output = T> + Mul<Real, Output = T>,
{
    if h.len() < 2 {
        return h.first().cloned();
    }
    let best = (0..=3.min(h.len() - 2))
        .map(|p| (p, dist(&extrapolate(&h[1..], p), &h[0])))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map_or(0, |(p, _)| p);
    Some(extrapolate(h, best))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Order p reproduces polynomials of degree p exactly, and the selection picks the
    /// lowest order that does: a cubic sequence is continued exactly, a constant one stays.
    #[test]
    fn extrapolation_is_exact_for_polynomials_and_picks_the_order() {
        let f = |t: Real| 1.0 - 2.0 * t + 0.5 * t * t - 0.25 * t * t * t;
        let h: Vec<Real> = (0..5).map(|k| f(-(k as Real))).collect();
        let next = predict(&h, |a, b| (a - b).abs()).unwrap();
        assert!((next - f(1.0)).abs() < 1e-12, "{next}");
        let flat = [3.0; 5];
        assert_eq!(predict(&flat, |a, b| (a - b).abs()), Some(3.0));
        assert_eq!(predict::<Real>(&[], |a, b| (a - b).abs()), None);
        assert_eq!(predict(&[2.0], |a, b| (a - b).abs()), Some(2.0));
    }
}
