//! Shared bench inputs: seeded random reachable targets and a warm-start trajectory.

use cc_ik::IkTarget;
use cc_toolkit::kinematics::Pose;
use cc_toolkit::prelude::*;

/// SplitMix64.
pub(crate) struct Rng(pub(crate) u64);
impl Rng {
    pub(crate) fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// `n` full-pose targets: forward kinematics of random in-limit configurations.
pub(crate) fn random_targets(robot: &Robot, n: usize, seed: u64) -> Vec<IkTarget> {
    let mut rng = Rng(seed);
    (0..n)
        .map(|_| {
            let q: Vec<ArcParams> = robot
                .sections()
                .iter()
                .map(|s| {
                    let len = s.length_min + rng.next() * (s.length_max - s.length_min);
                    let theta = rng.next() * s.bend_limit_at(len);
                    ArcParams::from_bend_angle(len, theta, std::f64::consts::TAU * rng.next())
                })
                .collect();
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
