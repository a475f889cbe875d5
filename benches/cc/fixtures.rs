//! Shared bench inputs: seeded random reachable targets and a warm-start trajectory.

use cc_ik::IkTarget;
use cc_toolkit::kinematics::Pose;
use cc_toolkit::prelude::*;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// `n` full-pose targets: forward kinematics of random in-limit configurations (uniform in
/// `s`, `θ`, `φ` per section, seeded).
pub(crate) fn random_targets(robot: &Robot, n: usize, seed: u64) -> Vec<IkTarget> {
    let mut rng = StdRng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let unit: Vec<[f64; 3]> = (0..robot.section_count()).map(|_| rng.random()).collect();
            let q = robot.configuration_from_unit(&unit).expect("unit samples");
            IkTarget::pose(robot.tip_pose(&q).expect("in-limit configuration"))
        })
        .collect()
}

/// A level-tip straight line of `n` poses, 1 mm apart: consecutive trajectory steps.
pub(crate) fn line_targets(n: usize) -> Vec<IkTarget> {
    (0..n)
        .map(|k| IkTarget::pose(Pose::translation(-0.05 + 0.001 * k as f64, 0.03, 0.38)))
        .collect()
}
