//! Errors for input the caller must fix, and refused plans.

use cc_kinematics::KinematicsError;
use cc_kinematics::param::{InvalidParameter, Shown};

/// Invalid planning input, or a plan that cannot be executed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PlanError {
    /// A path needs at least one segment.
    #[error("the desired path has no segments")]
    EmptyPath,
    /// A path segment is invalid for this robot.
    #[error("segments[{index}]: {reason}")]
    Segment {
        /// Segment index.
        index: usize,
        /// What is wrong.
        reason: String,
    },
    /// The robot's final module lengths would leave their limits.
    #[error("module {module}: final length {} m is outside [{}, {}] m", Shown(*length), Shown(*min), Shown(*max))]
    FinalLength {
        /// Module index.
        module: usize,
        /// Required final length, m.
        length: f64,
        /// Module minimum, m.
        min: f64,
        /// Module maximum, m.
        max: f64,
    },
    /// The connectors must be pure translations along `z` for the robot to follow a path.
    #[error("module {module}: grow-to-shape needs a connector that is a pure z translation")]
    Connector {
        /// Module index.
        module: usize,
    },
    /// A setting is out of its domain.
    #[error("{name} = {}: {reason}", Shown(*value))]
    Setting {
        /// Setting name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What it must be.
        reason: &'static str,
    },
    /// A planned configuration collides with an obstacle.
    #[error("step {step}: the robot (module {module}) collides with obstacle {obstacle} ({name})")]
    Collision {
        /// Growth step.
        step: usize,
        /// Module (capsule owner) that collides.
        module: usize,
        /// Obstacle index.
        obstacle: usize,
        /// Obstacle name.
        name: String,
    },
    /// An obstacle is malformed (non-positive size, bad mesh, ...).
    #[error("obstacle {name}: {reason}")]
    Obstacle {
        /// Obstacle name or index.
        name: String,
        /// What is wrong.
        reason: String,
    },
    /// The object overlaps the arm's start configuration of a wrap.
    #[error(
        "the {object} overlaps the arm's straight, contracted start configuration; move it away"
    )]
    StartCollision {
        /// The object's class name.
        object: String,
    },
    /// A robot description derived for planning is invalid.
    #[error("invalid robot: {reason}")]
    InvalidRobot {
        /// The validation message.
        reason: String,
    },
    /// A kinematic map failed (a bug or an invalid robot).
    #[error(transparent)]
    Kinematics(#[from] KinematicsError),
}

/// A scalar setting that broke its rule ([`cc_kinematics::param`]) is a
/// [`PlanError::Setting`] with the same name, value and rule.
impl From<InvalidParameter> for PlanError {
    fn from(e: InvalidParameter) -> Self {
        Self::Setting {
            name: e.name,
            value: e.value,
            reason: e.rule,
        }
    }
}

/// `n` if it is at least one: the counts of the settings (steps, capsules, wraps, modules).
pub(crate) fn at_least_one(name: &'static str, n: usize) -> Result<usize, PlanError> {
    if n == 0 {
        return Err(PlanError::Setting {
            name,
            value: 0.0,
            reason: "must be at least 1",
        });
    }
    Ok(n)
}
