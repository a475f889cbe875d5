//! Inverse statics: the tendon tensions that put the tip at a target pose under a load.
//!
//! [`solve_tensions`] runs Levenberg–Marquardt on the tensions with the exact tension
//! sensitivity of the chosen model's equilibrium
//! ([`crate::CosseratSolution::tension_sensitivity`] or
//! [`crate::ArcSolution::tension_sensitivity`]), each forward solve warm-started from the
//! last accepted one. Tensions stay ≥ 0 (a tendon pulls, never pushes) by an active set: a
//! slack tendon that the step would make push is held at zero. The error is `[p − p*; L θ]`
//! (`θ` the world rotation vector of `R R*ᵀ`, `L` the robot's length as the
//! metre-per-radian weight); a position-only target drops the rotation rows.
//!
//! The module lengths are not separate unknowns: an extensible module (the origami
//! modules) shortens under its tendons' pull through its axial stiffness, so its length is
//! part of the equilibrium the tensions produce. [`InverseSolution::config`] reports the
//! arcs, lengths included, and [`InverseSolution::tendon_lengths`] the tendon lengths a
//! length-controlled actuator would be commanded to.
//!
//! The outcome is an [`InverseStatus`] with the best iterate, never a silent miss: a
//! target that would need a tendon to push ends `infeasible` with the nearest pose found.
//!
//! The tip can be placed no more accurately than the forward model computes it. The
//! Cosserat model's adaptive grid integrates the tip to `integration_tolerance` of the
//! length (4 µm on the 0.4 m benchmark robot by default), and a warm solve that refines its
//! grid moves the tip by that much; below the 1 µm default tolerance a full-pose target may
//! then end at the iteration limit a few µm away. Use [`CosseratSettings::fixed_steps`] (a
//! smooth map of the tensions) or a tighter `integration_tolerance` for such targets.
//!
//! Units: N, m, rad; frames: world.

use cc_kinematics::math::rotation_log;
use cc_kinematics::nalgebra::{DMatrix, DVector};
use cc_kinematics::{ArcParams, Pose, Real};
use serde::{Deserialize, Serialize};

use crate::cosserat::{CosseratSettings, solve_cosserat};
use crate::error::MechanicsError;
use crate::load::LoadCase;
use crate::reduced::{ArcSettings, solve_arcs};
use crate::robot::ElasticRobot;

/// Which equilibrium model a statics solve uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StaticsModel {
    /// Cosserat rod with tendons (bending, torsion, shear, extension): [`solve_cosserat`].
    #[default]
    Cosserat,
    /// One constant-curvature arc per section minimising the energy: [`solve_arcs`] (fast;
    /// see the crate docs for where it departs from the Cosserat model).
    Arc,
}

/// How [`solve_tensions`] ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InverseStatus {
    /// The tip is within both tolerances of the target.
    Converged,
    /// Out of iterations; the best iterate is returned.
    IterationLimit,
    /// No step lowers the error and some tendon would have to push: the target is out of
    /// reach under this load; the nearest pose found is returned.
    Infeasible,
    /// No step lowers the error (or a forward solve failed) with every tendon free to move:
    /// a local minimum or a buckling point.
    Stalled,
}

impl InverseStatus {
    /// The serialized name (`converged`, `iteration_limit`, `infeasible`, `stalled`).
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Converged => "converged",
            Self::IterationLimit => "iteration_limit",
            Self::Infeasible => "infeasible",
            Self::Stalled => "stalled",
        }
    }
}

/// Settings of [`solve_tensions`]. Missing fields of a serialized value take their defaults.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct InverseSettings {
    /// The forward model (default: [`StaticsModel::Cosserat`]).
    pub model: StaticsModel,
    /// Levenberg–Marquardt iterations, at least 1 (default: `60`).
    pub max_iterations: usize,
    /// Converged when the tip is within this of the target, m (default: `1e-6`) ...
    pub position_tolerance: Real,
    /// ... and within this in orientation, rad, when the target has one (default: `1e-5`).
    pub orientation_tolerance: Real,
    /// The Cosserat solves (default: [`CosseratSettings::default`]).
    pub cosserat: CosseratSettings,
    /// The arc-model solves (default: [`ArcSettings::default`]).
    pub arc: ArcSettings,
}

impl Default for InverseSettings {
    fn default() -> Self {
        Self {
            model: StaticsModel::Cosserat,
            max_iterations: 60,
            position_tolerance: 1e-6,
            orientation_tolerance: 1e-5,
            cosserat: CosseratSettings::default(),
            arc: ArcSettings::default(),
        }
    }
}

impl InverseSettings {
    /// Checks every field.
    ///
    /// # Errors
    /// [`MechanicsError::Parameter`] naming the first field out of range.
    pub fn validate(&self) -> Result<(), MechanicsError> {
        if self.max_iterations == 0 {
            return Err(MechanicsError::parameter(
                "max_iterations",
                0.0,
                "must be at least 1",
            ));
        }
        cc_kinematics::param::positive("position_tolerance", self.position_tolerance)?;
        cc_kinematics::param::positive("orientation_tolerance", self.orientation_tolerance)?;
        self.cosserat.validate()
    }
}

/// A target of [`solve_tensions`]: a tool pose, world frame, with or without its orientation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InverseTarget {
    /// The tool frame to reach.
    pub pose: Pose,
    /// Whether the orientation counts (false: position only).
    pub orientation: bool,
}

impl InverseTarget {
    /// A full pose.
    pub fn pose(pose: Pose) -> Self {
        Self {
            pose,
            orientation: true,
        }
    }

    /// A position only, m.
    pub fn position(p: [Real; 3]) -> Self {
        Self {
            pose: Pose::translation(p[0], p[1], p[2]),
            orientation: false,
        }
    }
}

/// The result of [`solve_tensions`]: the best iterate, however the solve ended.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct InverseSolution {
    /// How the solve ended.
    pub status: InverseStatus,
    /// Tensions, N, in the robot's tendon order.
    pub tensions: Vec<Real>,
    /// The tool frame at those tensions under the load, world frame.
    pub tip: Pose,
    /// `|p − p*|`, m.
    pub position_error: Real,
    /// `|θ|`, rad (0 for a position-only target).
    pub orientation_error: Real,
    /// Tendon lengths along their spans at the equilibrium, m.
    pub tendon_lengths: Vec<Real>,
    /// One arc per section (actual lengths): the arcs of the arc model, or the arcs fitted
    /// to the Cosserat shape ([`crate::CosseratSolution::fit_arcs`]).
    pub config: Vec<ArcParams>,
    /// Levenberg–Marquardt iterations.
    pub iterations: usize,
    /// Forward solves, trial steps included.
    pub forward_solves: usize,
}

/// One forward equilibrium of either model, as the solver needs it.
enum Forward {
    Cosserat(Box<crate::CosseratSolution>),
    Arc(Box<crate::ArcSolution>),
}

impl Forward {
    fn solve(
        robot: &ElasticRobot,
        loads: &LoadCase,
        settings: &InverseSettings,
        warm: Option<&Self>,
    ) -> Result<Self, MechanicsError> {
        Ok(match settings.model {
            StaticsModel::Cosserat => {
                let warm = match warm {
                    Some(Self::Cosserat(w)) => Some(&**w),
                    _ => None,
                };
                Self::Cosserat(Box::new(solve_cosserat(
                    robot,
                    loads,
                    &settings.cosserat,
                    warm,
                )?))
            }
            StaticsModel::Arc => {
                let warm = match warm {
                    Some(Self::Arc(w)) => Some(&**w),
                    _ => None,
                };
                Self::Arc(Box::new(solve_arcs(robot, loads, &settings.arc, warm)?))
            }
        })
    }

    fn converged(&self) -> bool {
        match self {
            Self::Cosserat(s) => s.converged(),
            Self::Arc(s) => s.converged(),
        }
    }

    fn tip(&self) -> &Pose {
        match self {
            Self::Cosserat(s) => &s.tip,
            Self::Arc(s) => &s.tip,
        }
    }

    fn sensitivity(
        &self,
        robot: &ElasticRobot,
        loads: &LoadCase,
    ) -> Result<DMatrix<Real>, MechanicsError> {
        match self {
            Self::Cosserat(s) => s.tension_sensitivity(robot, loads),
            Self::Arc(s) => s.tension_sensitivity(robot, loads),
        }
    }
}

/// The weighted tip error `[p − p*; L θ]` (rotation rows only for a full-pose target).
fn tip_error(tip: &Pose, target: &InverseTarget, length: Real) -> Vec<Real> {
    let dp = tip.translation.vector - target.pose.translation.vector;
    let mut e = vec![dp.x, dp.y, dp.z];
    if target.orientation {
        let th = rotation_log(&(tip.rotation * target.pose.rotation.inverse()));
        e.extend([th.x * length, th.y * length, th.z * length]);
    }
    e
}

fn norm(e: &[Real]) -> Real {
    e.iter().map(|v| v * v).sum::<Real>().sqrt()
}

/// Checks the target and the start and returns the load case of the first solve.
fn start_case(
    robot: &ElasticRobot,
    target: &InverseTarget,
    loads: &LoadCase,
) -> Result<LoadCase, MechanicsError> {
    let nt = robot.tendon_count();
    if nt == 0 {
        return Err(MechanicsError::parameter(
            "tendons",
            0.0,
            "inverse statics needs a robot with tendons",
        ));
    }
    let p = target.pose.translation.vector;
    if let Some(v) = p
        .iter()
        .chain(target.pose.rotation.matrix().iter())
        .find(|v| !v.is_finite())
    {
        return Err(MechanicsError::parameter("target", *v, "must be finite"));
    }
    let mut case = loads.clone();
    if case.tensions.is_empty() {
        case.tensions = vec![0.0; nt];
    }
    if let Some(t) = case
        .tensions
        .iter()
        .find(|t| !(t.is_finite() && **t >= 0.0))
    {
        return Err(MechanicsError::parameter(
            "tensions",
            *t,
            "the start must be finite and not negative (N)",
        ));
    }
    case.validate(robot)?;
    Ok(case)
}

/// The iterate of [`solve_tensions`]: the accepted load case, its equilibrium and tip error.
struct Iterate {
    case: LoadCase,
    sol: Forward,
    err: Vec<Real>,
}

/// What one Levenberg–Marquardt iteration did.
enum Step {
    /// A step lowered the error.
    Accepted(Iterate),
    /// No step did; whether some tendon was held at zero (it would have to push).
    Rejected { at_bound: bool },
}

/// The solver's fixed context.
struct Solver<'a> {
    robot: &'a ElasticRobot,
    target: &'a InverseTarget,
    settings: &'a InverseSettings,
    length: Real,
    forward_solves: usize,
}

impl Solver<'_> {
    fn done(&self, e: &[Real]) -> bool {
        norm(&e[..3]) <= self.settings.position_tolerance
            && (e.len() == 3 || norm(&e[3..]) / self.length <= self.settings.orientation_tolerance)
    }

    fn solve(&mut self, case: LoadCase, warm: Option<&Forward>) -> Result<Iterate, MechanicsError> {
        let sol = Forward::solve(self.robot, &case, self.settings, warm)?;
        self.forward_solves += 1;
        let err = tip_error(sol.tip(), self.target, self.length);
        Ok(Iterate { case, sol, err })
    }

    /// One iteration from `it`: the Levenberg–Marquardt step of the weighted tip error,
    /// with `lambda` raised until a step lowers the error (at most 12 times) and lowered
    /// after one does.
    fn step(&mut self, it: &Iterate, lambda: &mut Real) -> Result<Step, MechanicsError> {
        let nt = self.robot.tendon_count();
        let s = it.sol.sensitivity(self.robot, &it.case)?;
        let length = self.length;
        let j = DMatrix::from_fn(it.err.len(), nt, |r, c| {
            if r < 3 { s[(r, c)] } else { s[(r, c)] * length }
        });
        let jtj = j.transpose() * &j;
        let g = j.transpose() * DVector::from_column_slice(&it.err);
        let scale = jtj.diagonal().amax().max(Real::MIN_POSITIVE);
        // Tendons slack at zero whose gradient would make them push stay out of the step
        // (the active set of the bound τ ≥ 0); the others take the Levenberg–Marquardt step.
        let held: Vec<bool> = (0..nt)
            .map(|i| it.case.tensions[i] == 0.0 && g[i] > 0.0)
            .collect();
        for _ in 0..12 {
            let mut a = &jtj + DMatrix::identity(nt, nt) * (*lambda * scale);
            let mut rhs = -&g;
            for i in (0..nt).filter(|&i| held[i]) {
                a.row_mut(i).fill(0.0);
                a.column_mut(i).fill(0.0);
                a[(i, i)] = 1.0;
                rhs[i] = 0.0;
            }
            let Some(step) = a.cholesky().map(|c| c.solve(&rhs)) else {
                *lambda *= 10.0;
                continue;
            };
            let mut trial = it.case.clone();
            for (t, d) in trial.tensions.iter_mut().zip(step.iter()) {
                *t = (*t + d).max(0.0);
            }
            let next = self.solve(trial, Some(&it.sol))?;
            if next.sol.converged() && norm(&next.err) < norm(&it.err) {
                *lambda = (*lambda * 0.3).max(1e-12);
                return Ok(Step::Accepted(next));
            }
            *lambda *= 10.0;
        }
        Ok(Step::Rejected {
            at_bound: held.iter().any(|h| *h),
        })
    }
}

/// Tensions that put the tool frame at `target` under the other loads of `loads` (gravity,
/// wrenches, masses); `loads.tensions` is the start (empty: all zero). See the
/// [module docs](self).
///
/// # Errors
/// Invalid settings, target or loads ([`MechanicsError::Parameter`], or what the forward
/// model refuses); a robot without tendons. A target that cannot be reached is not an
/// error: it ends [`InverseStatus::Infeasible`] or [`InverseStatus::Stalled`].
pub fn solve_tensions(
    robot: &ElasticRobot,
    target: &InverseTarget,
    loads: &LoadCase,
    settings: &InverseSettings,
) -> Result<InverseSolution, MechanicsError> {
    settings.validate()?;
    let case = start_case(robot, target, loads)?;
    let mut solver = Solver {
        robot,
        target,
        settings,
        length: robot.length(),
        forward_solves: 0,
    };
    let mut it = solver.solve(case, None)?;
    let mut lambda = 1e-6;
    let mut status = InverseStatus::IterationLimit;
    let mut iterations = 0;
    while iterations < settings.max_iterations {
        if !it.sol.converged() {
            status = InverseStatus::Stalled;
            break;
        }
        if solver.done(&it.err) {
            status = InverseStatus::Converged;
            break;
        }
        iterations += 1;
        match solver.step(&it, &mut lambda)? {
            Step::Accepted(next) => it = next,
            // No step lowers the error: at a bound (a tendon would have to push) the target
            // is out of reach under this load; elsewhere the solver stalled.
            Step::Rejected { at_bound } => {
                status = if at_bound {
                    InverseStatus::Infeasible
                } else {
                    InverseStatus::Stalled
                };
                break;
            }
        }
    }
    if status == InverseStatus::IterationLimit && solver.done(&it.err) {
        status = InverseStatus::Converged;
    }
    let (tendon_lengths, config) = match &it.sol {
        Forward::Cosserat(s) => (s.tendon_lengths.clone(), s.fit_arcs(robot)),
        Forward::Arc(s) => (s.tendon_lengths.clone(), s.arcs()),
    };
    Ok(InverseSolution {
        status,
        tip: *it.sol.tip(),
        position_error: norm(&it.err[..3]),
        orientation_error: if target.orientation {
            norm(&it.err[3..]) / solver.length
        } else {
            0.0
        },
        tensions: it.case.tensions,
        tendon_lengths,
        config,
        iterations,
        forward_solves: solver.forward_solves,
    })
}
