//! What can go wrong in cc-sensing.

use thiserror::Error;

/// Input errors of cc-sensing. Every variant names the offending quantity.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum SensingError {
    /// A parameter is NaN, infinite, or outside its documented range. Fix the input.
    #[error("{field} = {}: {reason}", cc_kinematics::param::Shown(*value))]
    Invalid {
        /// Which parameter.
        field: &'static str,
        /// The value given.
        value: f64,
        /// Why it is refused.
        reason: &'static str,
    },
    /// The field point lies on the magnet's edge circle (`ρ = a`, `z = ±h/2`), where the
    /// field of a uniformly magnetized cylinder is infinite.
    #[error(
        "field point on the magnet's edge circle (rho = {rho} m, z = {z} m): the field is singular there"
    )]
    OnEdge {
        /// Radial distance of the point from the magnet axis, m.
        rho: f64,
        /// Axial coordinate of the point, m.
        z: f64,
    },
    /// The field point lies on the magnet's side wall (`ρ = a`, `|z| < h/2`), where the axial
    /// field jumps by the remanence (the surface current sheet). Move the point off the wall.
    #[error(
        "field point on the magnet's side wall (rho = {rho} m, z = {z} m): B_z is discontinuous there"
    )]
    OnSideWall {
        /// Radial distance of the point from the magnet axis, m.
        rho: f64,
        /// Axial coordinate of the point, m.
        z: f64,
    },
    /// Two arrays that must have the same length do not.
    #[error("{what}: expected {expected}, got {got}")]
    DimensionMismatch {
        /// What was being matched.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Length given.
        got: usize,
    },
    /// A dataset or model has no samples where at least one is needed.
    #[error("{what} is empty")]
    Empty {
        /// What is empty.
        what: &'static str,
    },
    /// A kinematics call refused the configuration (e.g. out of the section's limits).
    #[error(transparent)]
    Kinematics(#[from] cc_kinematics::KinematicsError),
    /// The section description is invalid.
    #[error(transparent)]
    Description(#[from] cc_kinematics::DescriptionError),
    /// A dataset file could not be read or written, or a row is malformed.
    #[error("dataset file: {0}")]
    Csv(String),
    /// A model file could not be parsed.
    #[error("model file: {0}")]
    Model(String),
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
}

impl From<cc_kinematics::param::InvalidParameter> for SensingError {
    /// A parameter that broke a [`cc_kinematics::param`] rule becomes
    /// [`SensingError::Invalid`], keeping its name, value and rule.
    fn from(e: cc_kinematics::param::InvalidParameter) -> Self {
        Self::Invalid {
            field: e.name,
            value: e.value,
            reason: e.rule,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::CylinderMagnet;

    #[test]
    fn parameter_errors_keep_name_value_and_rule() {
        let bad = CylinderMagnet {
            diameter: -0.01,
            ..CylinderMagnet::dissertation()
        };
        match bad.validate() {
            Err(SensingError::Invalid {
                field,
                value,
                reason,
            }) => {
                assert_eq!(field, "magnet.diameter [m]");
                assert_eq!(value, -0.01);
                assert_eq!(reason, "must be positive and finite");
            }
            other => panic!("expected Invalid, got {other:?}"),
        }
        let e = SensingError::from(cc_kinematics::param::finite("x [m]", f64::NAN).unwrap_err());
        assert_eq!(e.to_string(), "x [m] = NaN: must be finite");
    }
}
