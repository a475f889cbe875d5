//! Chapter 3.3–3.4's inverse kinematics reproduced: the comparison of Figs. 3.5–3.6 on a
//! pick-and-place trajectory, the task-space feedback of Figs. 3.8–3.9, and cold solves of
//! random reachable poses.
//!
//! * [`pick_and_place`]: the tip keeps its plate level (identity orientation) while it
//!   approaches an object, picks it up, carries it and places it, as in Fig. 3.7; every IK
//!   method of section 3.3 solves the same warm-started trajectory. Smoothness (the
//!   dissertation's jerkiness), convergence and time per step, and every tendon length over
//!   time (Fig. 3.6).
//! * [`feedback`]: the task-space loop of Fig. 3.8 ([`cc_ik::TaskSpaceFeedback`]) against a
//!   simulated plant with model error ([`cc_ik::SimulatedPlant`]) and a noisy motion capture:
//!   the tip follows a straight line with its plate level, open loop (IK feed-forward only)
//!   and closed loop, as in Fig. 3.9(a).
//! * [`cold_start`]: section 3.3's solvers from the straight configuration on 1000 random
//!   reachable poses: success rates, how the misses end, iterations and solve times. (The
//!   `ik_cold` example runs it and adds the `k` crate's rigid-chain IK, too slow for here.)
//!
//! Rerun with `cargo run --release --example reproduce -- ik`.

mod cold_start;
mod feedback;
mod pick_and_place;

pub use cold_start::{
    COLD_REQUIRED_SUCCESS, COLD_SUCCESS, COLD_TAIL_GOALS, ColdMiss, ColdRun, ColdStart,
    ColdStartSettings, cold_start, cold_start_methods, cold_start_section, cold_start_targets,
    run_cold_start,
};
pub use feedback::{
    DISSERTATION_REDUCTION, FeedbackSettings, FeedbackStudy, LoopRun, feedback, feedback_section,
    run_feedback,
};
pub use pick_and_place::{
    PICK_AND_PLACE_STEPS_PER_LEG, PICK_AND_PLACE_WAYPOINTS, PickAndPlace, SAME_PATH_JERKINESS,
    TrajectoryRun, pick_and_place, pick_and_place_methods, pick_and_place_section,
    pick_and_place_targets, run_pick_and_place,
};

use super::report::{Options, Result, Section};

/// The rerun command of this module's sections.
const COMMAND: &str = "cargo run --release --example reproduce -- ik";

/// Every study of this module, in order.
///
/// # Errors
/// The first study that fails.
pub fn sections(opts: &Options) -> Result<Vec<Section>> {
    Ok(vec![
        pick_and_place(opts)?,
        feedback(opts)?,
        cold_start(opts)?,
    ])
}
