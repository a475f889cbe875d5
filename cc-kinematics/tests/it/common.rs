//! Shared helpers: finite differences and pose comparison.

use cc_kinematics::math::rotation_log;
use cc_kinematics::nalgebra::{Matrix6xX, Rotation3};
use cc_kinematics::{ExpCoords, Pose, Real, Robot};

/// Position (m) and angle (rad) between two poses.
pub(crate) fn pose_gap(a: &Pose, b: &Pose) -> (Real, Real) {
    cc_kinematics::math::pose_distance(a, b)
}

/// World-frame twist between two nearby poses: (Δp, ω) with R_b R_aᵀ = exp([ω]×).
pub(crate) fn twist(a: &Pose, b: &Pose) -> [Real; 6] {
    let dp = b.translation.vector - a.translation.vector;
    let w = rotation_log(&Rotation3::from_matrix_unchecked(
        b.rotation.matrix() * a.rotation.matrix().transpose(),
    ));
    [dp.x, dp.y, dp.z, w.x, w.y, w.z]
}

/// Central differences of a pose-valued function of `n` variables, step `h`.
pub(crate) fn central_jacobian(
    x0: &[Real],
    h: Real,
    mut pose: impl FnMut(&[Real]) -> Pose,
) -> Matrix6xX<Real> {
    let mut out = Matrix6xX::zeros(x0.len());
    let mut x = x0.to_vec();
    for k in 0..x0.len() {
        x[k] = x0[k] + h;
        let plus = pose(&x);
        x[k] = x0[k] - h;
        let minus = pose(&x);
        x[k] = x0[k];
        let t = twist(&minus, &plus);
        for r in 0..6 {
            out[(r, k)] = t[r] / (2.0 * h);
        }
    }
    out
}

/// Flattens exponential coordinates to (s, u, v, s, u, v, ...).
pub(crate) fn flatten_exp(q: &[ExpCoords]) -> Vec<Real> {
    q.iter().flat_map(|e| [e.length, e.u, e.v]).collect()
}

/// The inverse of [`flatten_exp`].
pub(crate) fn unflatten_exp(x: &[Real]) -> Vec<ExpCoords> {
    x.chunks(3)
        .map(|c| ExpCoords::new(c[0], c[1], c[2]))
        .collect()
}

/// Every corner of a robot's limit box: each section at (length_min | length_max) ×
/// (straight | full bend) × a few directions.
pub(crate) fn limit_corners(robot: &Robot) -> Vec<Vec<cc_kinematics::ArcParams>> {
    use cc_kinematics::ArcParams;
    let mut out = Vec::new();
    for &phi in &[0.0, 1.0, -2.5, std::f64::consts::PI] {
        for &len_hi in &[false, true] {
            for &bent in &[0.0, 1.0, -1.0] {
                out.push(
                    robot
                        .sections()
                        .iter()
                        .map(|s| {
                            let len = if len_hi { s.length_max } else { s.length_min };
                            ArcParams::from_bend_angle(len, bent * s.bend_limit_at(len), phi)
                        })
                        .collect(),
                );
            }
        }
    }
    out
}
