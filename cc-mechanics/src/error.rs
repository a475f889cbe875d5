//! Errors for input the caller must fix. Algorithmic outcomes (convergence, iteration limits)
//! are [`crate::SolveStatus`] values inside a solution, never errors.

use cc_kinematics::Real;
use cc_kinematics::param::InvalidParameter;

/// Invalid input to a model or solver. Every variant names what to fix.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MechanicsError {
    /// A scalar parameter broke its rule (NaN, negative length, zero stiffness, …).
    /// `name` is the field as the caller wrote it, e.g. `sections[1].stiffness.bending_x [N m^2]`.
    /// Fix the named field.
    #[error("{name} = {value}: {rule}")]
    Parameter {
        /// The field, with its index path and unit.
        name: String,
        /// The value given.
        value: Real,
        /// The rule it broke.
        rule: &'static str,
    },
    /// A robot needs at least one section.
    #[error("a robot needs at least one section")]
    NoSections,
    /// A tendon's span names sections the robot does not have, or runs backwards.
    /// Spans are `first_section ..= last_section`, base = 0.
    #[error("tendon {tendon}: span {first}..={last} is not within the {sections} sections")]
    TendonSpan {
        /// Tendon index.
        tendon: usize,
        /// First section of the span.
        first: usize,
        /// Last section of the span (where the tendon terminates).
        last: usize,
        /// Number of sections of the robot.
        sections: usize,
    },
    /// A tendon runs outside the body (radius above a spanned section's `body_radius`).
    /// Move it inward or enlarge the body (spacer disks) of that section.
    #[error(
        "tendon {tendon} at {radius} m from the backbone is outside section {section}'s body ({body_radius} m)"
    )]
    TendonOutsideBody {
        /// Tendon index.
        tendon: usize,
        /// The section it leaves.
        section: usize,
        /// Tendon radius, m.
        radius: Real,
        /// The section's body radius, m.
        body_radius: Real,
    },
    /// The load case has a different number of tensions than the robot has tendons.
    /// Give one tension (N, ≥ 0) per tendon, in the robot's tendon order.
    #[error("{got} tensions given, the robot has {expected} tendons")]
    TensionCount {
        /// Tendons of the robot.
        expected: usize,
        /// Tensions given.
        got: usize,
    },
    /// A load sits on a section the robot does not have, or outside its arc length.
    #[error("load {index}: {reason}")]
    LoadLocation {
        /// Index of the load in its list (wrenches first, then masses).
        index: usize,
        /// What is wrong.
        reason: String,
    },
    /// A requested station lies outside the backbone.
    #[error("station {index}: section {section}, s = {s} m is not on the backbone")]
    Station {
        /// Index of the station in the request.
        index: usize,
        /// Section asked for.
        section: usize,
        /// Arc length asked for, m.
        s: Real,
    },
    /// A warm start does not belong to this robot (different number of sections).
    #[error("warm start has {got} sections, the robot has {expected}")]
    WarmStart {
        /// Sections of the robot.
        expected: usize,
        /// Sections of the warm start.
        got: usize,
    },
    /// The model cannot represent this input (for example helical tendons in the
    /// constant-curvature model). Use the Cosserat model for it.
    #[error("not supported by the {model} model: {what}")]
    Unsupported {
        /// Which model.
        model: &'static str,
        /// What it cannot do.
        what: &'static str,
    },
    /// A data file is malformed (see [`crate::sorosim`]). `line` is 1-based.
    #[error("line {line}: {reason}")]
    Format {
        /// The offending line.
        line: usize,
        /// What is wrong.
        reason: String,
    },
}

impl MechanicsError {
    /// A parameter error for the field `name` (owned, so that index paths can be built).
    pub(crate) fn parameter(name: impl Into<String>, value: Real, rule: &'static str) -> Self {
        Self::Parameter {
            name: name.into(),
            value,
            rule,
        }
    }

    /// The same error with `prefix.` in front of a parameter's name.
    pub(crate) fn within(self, prefix: &str) -> Self {
        match self {
            Self::Parameter { name, value, rule } => Self::Parameter {
                name: format!("{prefix}.{name}"),
                value,
                rule,
            },
            other => other,
        }
    }
}

impl From<InvalidParameter> for MechanicsError {
    fn from(e: InvalidParameter) -> Self {
        Self::parameter(e.name, e.value, e.rule)
    }
}
