//! Warm-start predictors along trajectories: polynomial extrapolation of the last solutions,
//! shared by both models.

use cc_kinematics::Real;

/// Solutions kept for extrapolation along trajectories.
pub(crate) const HISTORY: usize = 5;

/// Binomial coefficients of the order-`p` extrapolation `Σ (−1)^k C(p+1, k+1) h_k`.
const C: [[Real; 4]; 4] = [
    [1.0, 0.0, 0.0, 0.0],
    [2.0, -1.0, 0.0, 0.0],
    [3.0, -3.0, 1.0, 0.0],
    [4.0, -6.0, 4.0, -1.0],
];

/// Component `i` of the order-`p` polynomial extrapolation of `h` (latest first, at least
/// `p + 1` entries) one step ahead.
#[inline]
fn extrapolate(h: &[&[Real]], p: usize, i: usize) -> Real {
    (0..=p).map(|k| C[p][k] * h[k][i]).sum()
}

/// The next solution's first guess: the coordinate vectors `h` (latest first, all of the
/// same length) extrapolated one step, by the polynomial order (0 to 3) that would have
/// predicted the latest entry best (largest component miss) from the ones before it:
/// quadratic or cubic on a smooth trajectory (on the benchmark's, a first residual of 1e-7
/// instead of 1e-5 for the linear guess), constant where the inputs jump. `None` for an
/// empty history.
pub(crate) fn predict(h: &[&[Real]]) -> Option<Vec<Real>> {
    let first = h.first()?;
    let n = first.len();
    if h.len() < 2 {
        return Some(first.to_vec());
    }
    let miss = |p: usize| {
        (0..n)
            .map(|i| (extrapolate(&h[1..], p, i) - h[0][i]).abs())
            .fold(0.0, Real::max)
    };
    let best = (0..=3.min(h.len() - 2))
        .map(|p| (p, miss(p)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map_or(0, |(p, _)| p);
    Some((0..n).map(|i| extrapolate(h, best, i)).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Order p reproduces polynomials of degree p exactly, and the selection picks the
    /// lowest order that does: a cubic sequence is continued exactly, a constant one stays.
    #[test]
    fn extrapolation_is_exact_for_polynomials_and_picks_the_order() {
        let f = |t: Real| 1.0 - 2.0 * t + 0.5 * t * t - 0.25 * t * t * t;
        let h: Vec<[Real; 2]> = (0..5).map(|k| [f(-(k as Real)), 7.0]).collect();
        let slices: Vec<&[Real]> = h.iter().map(|v| &v[..]).collect();
        let next = predict(&slices).unwrap();
        assert!(
            (next[0] - f(1.0)).abs() < 1e-12 && (next[1] - 7.0).abs() < 1e-12,
            "{next:?}"
        );
        let flat = [[3.0]; 5];
        let slices: Vec<&[Real]> = flat.iter().map(|v| &v[..]).collect();
        assert_eq!(predict(&slices), Some(vec![3.0]));
        assert_eq!(predict(&[]), None);
        assert_eq!(predict(&[&[2.0][..]]), Some(vec![2.0]));
    }
}
