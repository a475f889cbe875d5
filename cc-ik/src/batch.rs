//! Batch solving: many independent targets on every core.
//!
//! [`solve_many`] solves each target of a slice from the same start, in parallel on the
//! current [rayon] thread pool (all cores by default; run it inside
//! [`rayon::ThreadPool::install`] to choose the thread count). Each solve is a pure function
//! of its target, the start and the settings (the seed table is a deterministic function of
//! the robot, and no solver keeps state between calls), and the results come back in input
//! order, so the output is bit for bit the same for every thread count and every schedule.

use crate::error::IkError;
use crate::problem::{IkSolution, IkTarget};
use crate::trajectory::Method;
use cc_kinematics::{ExpCoords, Robot};
use rayon::prelude::*;

/// Solves every target independently with `method` from `initial` (exponential
/// coordinates; `previous` as in [`Method::solve`], the same for every target), in parallel.
/// Returns one result per target, in input order; a target that the solver refuses (a
/// non-finite pose, say) gets its [`IkError`] without stopping the others.
///
/// The seed table of a [`crate::Seeding::Nearest`] solve is built once, before the targets
/// are shared out ([`crate::SeedTable::shared`]).
///
/// ```
/// use cc_ik::{DlsSettings, IkTarget, Method, solve_many};
/// use cc_kinematics::{ArcParams, Robot};
///
/// let robot = Robot::origami_arm();
/// let targets: Vec<IkTarget> = [0.5, 1.0, 2.0]
///     .iter()
///     .map(|&k| IkTarget::pose(robot.tip_pose(&[ArcParams::new(0.12, k, 0.3); 3]).unwrap()))
///     .collect();
/// let method = Method::Dls(DlsSettings::default());
/// let sols = solve_many(&robot, &targets, &robot.mid_straight(), None, &method);
/// assert!(sols.iter().all(|s| s.as_ref().is_ok_and(|s| s.converged())));
/// ```
pub fn solve_many(
    robot: &Robot,
    targets: &[IkTarget],
    initial: &[ExpCoords],
    previous: Option<&[ExpCoords]>,
    method: &Method,
) -> Vec<Result<IkSolution, IkError>> {
    let seeded = match method {
        Method::Dls(s) => s.seeding,
        Method::Constrained(s) => s.reach.seeding,
    } == crate::Seeding::Nearest;
    if seeded && !targets.is_empty() {
        // Build the shared table once, rather than on whichever thread gets there first
        // while the others wait on its lock.
        crate::SeedTable::shared(robot);
    }
    targets
        .par_iter()
        .map(|t| method.solve(robot, t, initial, previous))
        .collect()
}
