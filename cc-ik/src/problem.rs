//! Targets, settings shared by every solver, and the result type.

use crate::error::IkError;
use cc_kinematics::math::rotation_log;
use cc_kinematics::nalgebra::{DVector, Rotation3, Vector6};
use cc_kinematics::param::positive;
use cc_kinematics::{ArcParams, ExpCoords, Pose, Real, Robot};
use serde::{Deserialize, Serialize};

/// What the tip should reach: a full pose, or only its position.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkTarget {
    /// Desired tool-frame pose, world frame, metres.
    pub pose: Pose,
    /// Ignore orientation when true.
    pub position_only: bool,
}

impl IkTarget {
    /// A full-pose target.
    pub fn pose(pose: Pose) -> Self {
        Self {
            pose,
            position_only: false,
        }
    }

    /// A position-only target (m).
    pub fn position(p: [Real; 3]) -> Self {
        Self {
            pose: Pose::translation(p[0], p[1], p[2]),
            position_only: true,
        }
    }

    /// Checks what every solver checks first: finite entries, and a position within
    /// [`MAX_TARGET_DISTANCE`] of the world origin.
    ///
    /// # Errors
    /// [`IkError::NonFiniteTarget`], [`IkError::TargetOutOfRange`].
    pub fn validate(&self) -> Result<(), IkError> {
        self.check()
    }

    pub(crate) fn check(&self) -> Result<(), IkError> {
        let finite = self.pose.translation.vector.iter().all(|v| v.is_finite())
            && self.pose.rotation.matrix().iter().all(|v| v.is_finite());
        if !finite {
            return Err(IkError::NonFiniteTarget);
        }
        // Scaled by the largest entry, so that the norm of finite entries stays finite.
        let v = self.pose.translation.vector;
        let largest = v.amax();
        let distance = if largest > 0.0 {
            largest * (v / largest).norm()
        } else {
            0.0
        };
        if distance > MAX_TARGET_DISTANCE {
            return Err(IkError::TargetOutOfRange { distance });
        }
        Ok(())
    }
}

/// Farthest a target may lie from the world origin, m: 1000. No continuum robot reaches a
/// kilometre, so a farther target is a unit mistake; and the solvers square pose errors, which
/// for targets beyond about 1e150 m overflow to infinity and leave nothing to minimise.
/// Unreachable targets within the bound are solved as usual (the closest pose, not
/// converged).
pub const MAX_TARGET_DISTANCE: Real = 1e3;

/// The variables a solver iterates on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Space {
    /// Tendon lengths `(l₁, l₂, l₃)` per section, metres: the dissertation's choice.
    #[default]
    Tendon,
    /// Exponential coordinates `(s, u, v)` per section (arc-parameter space without the
    /// singularity of `φ` at straight).
    Arc,
}

/// Relative weights of position and orientation error (the dissertation's `w_p`, `w_o`).
/// Orientation error in radians is multiplied by `orientation` and position error in metres
/// by `position`; only their ratio matters for converged solutions. Both must be positive and
/// finite.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Weights {
    /// Weight of position error, 1/m (default: `1`).
    pub position: Real,
    /// Weight of orientation error, 1/rad (default: `0.1`).
    pub orientation: Real,
}

impl Weights {
    /// Both weights positive and finite; errors name `weights.position` or
    /// `weights.orientation`.
    pub(crate) fn validate(&self) -> Result<(), IkError> {
        positive("weights.position", self.position)?;
        positive("weights.orientation", self.orientation)?;
        Ok(())
    }
}

impl Default for Weights {
    /// `position = 1`, `orientation = 0.1`: one radian of orientation error weighs as much
    /// as 0.1 m of position error (the default arm is about 0.5 m long).
    fn default() -> Self {
        Self {
            position: 1.0,
            orientation: 0.1,
        }
    }
}

/// Convergence tolerances, m and rad. Both must be positive and finite.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Tolerances {
    /// Position error below which a solve has converged, m (default: `1e-7`).
    pub position: Real,
    /// Orientation error (axis-angle norm) below which a solve has converged, rad
    /// (default: `1e-6`).
    pub orientation: Real,
}

impl Tolerances {
    /// Both tolerances positive and finite; errors name `tolerances.position` or
    /// `tolerances.orientation`.
    pub(crate) fn validate(&self) -> Result<(), IkError> {
        positive("tolerances.position", self.position)?;
        positive("tolerances.orientation", self.orientation)?;
        Ok(())
    }
}

impl Default for Tolerances {
    fn default() -> Self {
        Self {
            position: 1e-7,
            orientation: 1e-6,
        }
    }
}

/// How a solve ended. Every status comes with the best iterate found, inside the limits, and
/// its residuals ([`IkSolution`]).
///
/// New statuses may be added (`#[non_exhaustive]`); [`IkStatus::as_str`] names each one as
/// serde does.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum IkStatus {
    /// Within both tolerances, inside every limit. For [`crate::Cost::MinCurvature`] and
    /// [`crate::Cost::MinStep`] this is about the pose: their cost is then minimised on the
    /// pose manifold as far as `max_iterations` allows, never at the pose's expense.
    Converged,
    /// The iteration budget ran out while still progressing: every attempt of
    /// [`crate::solve_dls`] used all its iterations, or the SQP of
    /// [`crate::Cost::PoseError`] used `max_iterations`. More iterations may converge.
    IterationLimit,
    /// The target appears unreachable within the limits: the solver returns the closest
    /// reachable pose it found (best effort). [`crate::solve_constrained`] says so only at a
    /// stationary point of the constrained pose error (a local minimum, which for a reachable
    /// target is a miss: see the restarts of [`crate::DlsSettings`]); [`crate::solve_dls`]
    /// when its attempts stopped making progress.
    Infeasible,
    /// [`crate::solve_constrained`] only: its SQP found no step that lowers the pose error at
    /// any damping, although its linearised model still predicted that the pose could come
    /// closer by more than the (weighted) tolerance, or no QP subproblem could be solved.
    /// The best iterate is returned; another start or other settings may do better.
    Stalled,
}

impl IkStatus {
    /// The status's name, as `serde` writes it and `cctk ik` prints it: `"converged"`,
    /// `"iteration_limit"`, `"infeasible"`, `"stalled"`.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Converged => "converged",
            Self::IterationLimit => "iteration_limit",
            Self::Infeasible => "infeasible",
            Self::Stalled => "stalled",
        }
    }
}

/// The result of one solve: status, the best iterate in both spaces, residuals.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct IkSolution {
    /// How the solve ended.
    pub status: IkStatus,
    /// Best configuration found (inside the limits), canonical arc parameters.
    pub config: Vec<ArcParams>,
    /// The same configuration as tendon lengths, m.
    pub tendon_lengths: Vec<[Real; 3]>,
    /// Position error of `config`, m.
    pub position_error: Real,
    /// Orientation error of `config` (axis-angle norm), rad; 0 for position-only targets.
    pub orientation_error: Real,
    /// Iterations used, all restarts included.
    pub iterations: usize,
    /// Restarts used.
    pub restarts: usize,
}

impl IkSolution {
    /// True when the status is [`IkStatus::Converged`].
    pub fn converged(&self) -> bool {
        self.status == IkStatus::Converged
    }
}

/// Pose error `(target − current)` as a world-frame twist-like 6-vector: position difference
/// (m) and the axis-angle of `R_target R_currentᵀ` (rad), the dissertation's `[e_p; e_o]`.
pub fn pose_error(target: &Pose, current: &Pose) -> Vector6<Real> {
    let dp = target.translation.vector - current.translation.vector;
    let r = Rotation3::from_matrix_unchecked(
        target.rotation.matrix() * current.rotation.matrix().transpose(),
    );
    let w = rotation_log(&r);
    Vector6::new(dp.x, dp.y, dp.z, w.x, w.y, w.z)
}

/// Projects exponential coordinates onto a robot's limits: clamps `s`, then scales `(u, v)`
/// radially to the bend limit at that `s` (the nearest point for fixed `s`).
pub fn project_to_limits(robot: &Robot, q: &mut [ExpCoords]) {
    for (sec, e) in robot.sections().iter().zip(q.iter_mut()) {
        e.length = e.length.clamp(sec.length_min, sec.length_max);
        let theta = e.bend_angle();
        let max = sec.bend_limit_at(e.length);
        if theta > max {
            let f = max / theta;
            e.u *= f;
            e.v *= f;
        }
    }
}

/// `q + d` for a flat step `d = (Δs, Δu, Δv, …)`, projected onto the limits.
pub(crate) fn step_config(robot: &Robot, q: &[ExpCoords], d: &DVector<Real>) -> Vec<ExpCoords> {
    let mut out: Vec<ExpCoords> = q
        .iter()
        .enumerate()
        .map(|(i, e)| ExpCoords::new(e.length + d[3 * i], e.u + d[3 * i + 1], e.v + d[3 * i + 2]))
        .collect();
    project_to_limits(robot, &mut out);
    out
}

/// Scales a flat step uniformly (keeping its direction) so that no length entry exceeds
/// `length_cap` (m) and no `u`/`v` entry exceeds `angle_cap` (rad).
pub(crate) fn cap_step(d: &mut DVector<Real>, length_cap: Real, angle_cap: Real) {
    let mut scale: Real = 1.0;
    for (k, v) in d.iter().enumerate() {
        let cap = if k % 3 == 0 { length_cap } else { angle_cap };
        if v.abs() > cap {
            scale = scale.min(cap / v.abs());
        }
    }
    *d *= scale;
}

/// Checks an initial configuration: right size, finite.
pub(crate) fn check_initial(robot: &Robot, q: &[ExpCoords]) -> Result<(), IkError> {
    robot.tip_pose(q).map(|_| ()).map_err(IkError::Initial)
}

/// Builds the solution record of a configuration.
pub(crate) fn solution(
    robot: &Robot,
    target: &IkTarget,
    q: &[ExpCoords],
    status: IkStatus,
    iterations: usize,
    restarts: usize,
) -> Result<IkSolution, IkError> {
    let tip = robot.tip_pose(q).map_err(IkError::Initial)?;
    let e = pose_error(&target.pose, &tip);
    Ok(IkSolution {
        status,
        config: q.iter().map(ExpCoords::to_arc).collect(),
        tendon_lengths: robot.tendon_lengths(q).map_err(IkError::Initial)?,
        position_error: e.fixed_rows::<3>(0).norm(),
        orientation_error: if target.position_only {
            0.0
        } else {
            e.fixed_rows::<3>(3).norm()
        },
        iterations,
        restarts,
    })
}
