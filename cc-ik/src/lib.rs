//! Inverse kinematics for constant-curvature continuum robots.
//!
//! Built on [`cc_kinematics`]. Every solver works on an n-section robot, in tendon-length
//! space (the dissertation's choice) or in arc-parameter space (through the exponential
//! coordinates `(s, u, v)`, full rank at the straight configuration), for full-pose or
//! position-only targets, and respects every section's limits. Invalid input is an
//! [`IkError`]; every algorithmic outcome is an [`IkStatus`] inside an [`IkSolution`], with
//! the best iterate in both spaces and its residuals.
//!
//! | item | what it is |
//! | --- | --- |
//! | [`solve_dls`], [`DlsSettings`] | damped least squares with the variable damping of eq. 3.5 |
//! | [`solve_constrained`], [`SqpSettings`], [`ReachSettings`], [`Cost`] | eqs. 3.7–3.8 as SQPs with exact limit cones (clarabel) |
//! | [`solve_trajectory`], [`Method`], [`jerkiness`] | warm-started sequences and their smoothness |
//! | [`solve_many`] | independent targets in parallel (rayon), the same results for every thread count |
//! | [`SeedTable`], [`Seeding`] | cold starts from the nearest of a table of poses over the workspace |
//! | [`TaskSpaceFeedback`], [`SimulatedPlant`] | the task-space loop of Fig. 3.8 and a plant with model error |
//! | [`IkTarget`], [`Space`], [`Weights`], [`Tolerances`] | what to solve, and how |
//! | [`IkSolution`], [`IkStatus`] | what came out |
//!
//! ```
//! use cc_ik::{IkTarget, DlsSettings, solve_dls};
//! use cc_kinematics::{ArcParams, Robot};
//!
//! let robot = Robot::origami_arm();
//! let truth = [ArcParams::new(0.12, 5.0, 0.3), ArcParams::new(0.15, 3.0, 2.0), ArcParams::new(0.10, 6.0, -1.0)];
//! let target = IkTarget::pose(robot.tip_pose(&truth)?);
//! let sol = solve_dls(&robot, &target, &robot.mid_straight(), &DlsSettings::default())?;
//! assert!(sol.converged() && sol.position_error < 1e-6);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Units: metres, radians. Pose errors are world-frame: position difference and the
//! axis-angle of `R_target R_currentᵀ`, as in the dissertation. Tendon-length limits are the
//! ones the arc limits imply (each section's `length_min..length_max`, `bend_max`,
//! `curvature_max`), enforced exactly.
//!
//! # Performance
//!
//! Success rates and per-solve times of cold solves from straight on 1000 random reachable
//! poses (every method, both spaces, with how the misses end) are in `RESULTS.md` at the
//! repository root, section «Cold solves from straight (section 3.3)»; jerkiness and time per
//! step of every method on a warm-started trajectory, beside the dissertation's MATLAB times,
//! in section «Pick-and-place with every IK method (Figs. 3.5–3.6)». `cargo run --release
//! --example ik_cold` adds the `k` crate's Jacobian IK on the 33-joint URDF to the cold-solve
//! table.
//!
//! Criterion (`cargo bench --bench cc -- ik/`, default arm, full pose, on the 2-core
//! development machine): a warm trajectory step takes 4.2 µs with damped least squares and
//! 7.5 µs with Cost 3 (`ik/trajectory_step_warm`). Cold solves start from the seed table
//! ([`SeedTable`]); `ik/cold_tail/` prints median, mean, p99 and maximum per target over the
//! 1000 targets of `RESULTS.md`: damped least squares in tendon space 10.1 µs median, mean
//! 1.12×, p99 3.1× and maximum 10.3× the median (in arc space 9.7 µs, 1.11×, 3.0×, 7.5×), on
//! a machine shared with other builds. `ik/solve_many/` measures batch throughput.

pub mod batch;
pub mod dls;
mod error;
pub mod feedback;
mod problem;
pub mod seeds;
pub mod sqp;
pub mod trajectory;

pub use batch::solve_many;
pub use dls::{DlsSettings, ReachSettings, seed, solve_dls, solve_dls_seeded};
pub use error::IkError;
pub use feedback::{SimulatedPlant, TaskSpaceFeedback};
pub use problem::{
    IkSolution, IkStatus, IkTarget, MAX_TARGET_DISTANCE, Space, Tolerances, Weights, pose_error,
    project_to_limits,
};
pub use seeds::{SeedTable, SeedTableSettings, Seeding};
pub use sqp::{Cost, SqpSettings, solve_constrained, solve_constrained_seeded};
pub use trajectory::{Method, Trajectory, jerkiness, solve_trajectory};

pub use cc_kinematics as kinematics;
