//! Trajectories: a sequence of targets solved with warm starts, and the dissertation's
//! jerkiness metric.

use crate::dls::{DlsSettings, solve_dls, solve_dls_seeded};
use crate::error::IkError;
use crate::problem::{IkSolution, IkTarget};
use crate::seeds::SeedTable;
use crate::sqp::{SqpSettings, solve_constrained, solve_constrained_seeded};
use cc_kinematics::{ExpCoords, Real, Robot};
use std::time::Instant;

/// Which solver a trajectory uses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Method {
    /// Damped least squares.
    Dls(DlsSettings),
    /// Constrained optimisation with one of the three costs.
    Constrained(SqpSettings),
}

impl Method {
    /// Solves one target from `initial`, with `previous` the last solution (Cost 3).
    pub fn solve(
        &self,
        robot: &Robot,
        target: &IkTarget,
        initial: &[ExpCoords],
        previous: Option<&[ExpCoords]>,
    ) -> Result<IkSolution, IkError> {
        match self {
            Self::Dls(s) => solve_dls(robot, target, initial, s),
            Self::Constrained(s) => solve_constrained(robot, target, initial, previous, s),
        }
    }

    /// [`Method::solve`] with a given seed table ([`solve_dls_seeded`],
    /// [`solve_constrained_seeded`]).
    ///
    /// # Errors
    /// As the method's solver.
    pub fn solve_seeded(
        &self,
        robot: &Robot,
        target: &IkTarget,
        initial: &[ExpCoords],
        previous: Option<&[ExpCoords]>,
        table: &SeedTable,
    ) -> Result<IkSolution, IkError> {
        match self {
            Self::Dls(s) => solve_dls_seeded(robot, target, initial, s, table),
            Self::Constrained(s) => {
                solve_constrained_seeded(robot, target, initial, previous, s, table)
            }
        }
    }
}

/// The per-step results of a trajectory.
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    /// One solution per target.
    pub steps: Vec<IkSolution>,
    /// Wall-clock solve time per step, µs (restarts included).
    pub step_times_us: Vec<Real>,
    /// Sum over steps of `Σ |Δl|` of all tendons, m ([`jerkiness`]).
    pub jerkiness: Real,
}

/// The dissertation's jerkiness: the sum of absolute tendon-length changes between
/// consecutive steps, over all tendons, m.
pub fn jerkiness(tendons: &[Vec<[Real; 3]>]) -> Real {
    tendons
        .windows(2)
        .map(|w| {
            w[0].iter()
                .flatten()
                .zip(w[1].iter().flatten())
                .map(|(a, b)| (a - b).abs())
                .sum::<Real>()
        })
        .sum()
}

/// Solves `targets` in order, each warm-started from the previous solution (the first from
/// `initial`).
pub fn solve_trajectory(
    robot: &Robot,
    targets: &[IkTarget],
    initial: &[ExpCoords],
    method: &Method,
) -> Result<Trajectory, IkError> {
    if targets.is_empty() {
        return Err(IkError::EmptyTrajectory);
    }
    let mut steps = Vec::with_capacity(targets.len());
    let mut times = Vec::with_capacity(targets.len());
    let mut current: Vec<ExpCoords> = initial.to_vec();
    for t in targets {
        let t0 = Instant::now();
        let sol = method.solve(robot, t, &current, Some(&current))?;
        times.push(t0.elapsed().as_secs_f64() * 1e6);
        current = sol.config.iter().map(|a| a.to_exp()).collect();
        steps.push(sol);
    }
    let tendons: Vec<Vec<[Real; 3]>> = steps.iter().map(|s| s.tendon_lengths.clone()).collect();
    Ok(Trajectory {
        jerkiness: jerkiness(&tendons),
        steps,
        step_times_us: times,
    })
}
