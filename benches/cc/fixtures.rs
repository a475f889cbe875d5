//! Shared bench inputs: seeded random reachable targets and a warm-start trajectory.

use cc_ik::IkTarget;
use cc_toolkit::kinematics::Pose;
use cc_toolkit::prelude::*;

/// `n` full-pose targets: forward kinematics of random in-limit configurations (uniform in
/// `s`, `θ`, `φ` per section, seeded), generated as the cold-start study generates its own.
pub(crate) fn random_targets(robot: &Robot, n: usize, seed: u64) -> Vec<IkTarget> {
    cc_toolkit::reproduce::ik::cold_start_targets(robot, n, seed).expect("in-limit targets")
}

/// A level-tip straight line of `n` poses, 1 mm apart: consecutive trajectory steps.
pub(crate) fn line_targets(n: usize) -> Vec<IkTarget> {
    (0..n)
        .map(|k| IkTarget::pose(Pose::translation(-0.05 + 0.001 * k as f64, 0.03, 0.38)))
        .collect()
}
