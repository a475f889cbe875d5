//! Errors for input the caller must fix. Algorithmic outcomes are [`crate::IkStatus`] values.

use cc_kinematics::KinematicsError;
use cc_kinematics::param::InvalidParameter;

/// Invalid input to a solver.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum IkError {
    /// A target pose has a NaN or infinite entry.
    #[error("target pose has a non-finite entry")]
    NonFiniteTarget,
    /// A target lies farther than [`crate::MAX_TARGET_DISTANCE`] from the world origin.
    #[error("target position is {} m from the world origin: at most 1000 m", cc_kinematics::param::Shown(*distance))]
    TargetOutOfRange {
        /// Its distance, m.
        distance: f64,
    },
    /// The initial or previous configuration is not valid for the robot (size, NaN, sign).
    #[error("initial configuration: {0}")]
    Initial(#[source] KinematicsError),
    /// A setting is out of its domain. `name` says which.
    #[error("{name} = {}: {reason}", cc_kinematics::param::Shown(*value))]
    Setting {
        /// Setting name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What it must be.
        reason: &'static str,
    },
    /// A [`crate::SeedTable`] built for another robot was given to a solver: build one with
    /// [`crate::SeedTable::new`] for this robot, or use [`crate::SeedTable::shared`].
    #[error("the seed table was built for another robot")]
    SeedTableRobot,
    /// An empty trajectory was given.
    #[error("a trajectory needs at least one target")]
    EmptyTrajectory,
}

impl From<InvalidParameter> for IkError {
    /// A setting that failed a [`cc_kinematics::param`] check: its name, value and rule.
    fn from(e: InvalidParameter) -> Self {
        Self::Setting {
            name: e.name,
            value: e.value,
            reason: e.rule,
        }
    }
}
