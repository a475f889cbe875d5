//! Error types. Every variant says when it happens and what to do about it.

use crate::math::Real;
use std::fmt;

/// Which limit of a section a configuration violates.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Bound {
    /// `s < length_min`.
    LengthMin,
    /// `s > length_max`.
    LengthMax,
    /// `|κ s| > bend_max`.
    BendMax,
    /// `|κ| > curvature_max`.
    CurvatureMax,
}

impl fmt::Display for Bound {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::LengthMin => "length_min",
            Self::LengthMax => "length_max",
            Self::BendMax => "bend_max",
            Self::CurvatureMax => "curvature_max",
        })
    }
}

/// Errors of the kinematic maps: bad numbers, wrong sizes, limits, impossible tendon lengths.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum KinematicsError {
    /// The configuration has a different number of sections than the robot.
    /// Pass one entry per section, base first.
    #[error("configuration has {got} sections, the robot has {expected}")]
    SectionCount {
        /// Sections of the robot.
        expected: usize,
        /// Entries supplied.
        got: usize,
    },
    /// A quantity is NaN or infinite.
    #[error("section {section}: {quantity} is not finite ({value})")]
    NonFinite {
        /// Section index, base = 0.
        section: usize,
        /// Name of the quantity (`"s"`, `"kappa"`, `"phi"`, `"u"`, `"v"`, `"l1"`, …).
        quantity: &'static str,
        /// The offending value.
        value: Real,
    },
    /// An arc length is negative.
    #[error("section {section}: arc length s = {} m is negative", crate::param::Shown(*value))]
    NegativeLength {
        /// Section index.
        section: usize,
        /// The offending length, m.
        value: Real,
    },
    /// A configuration lies outside a section's limits (see [`crate::Section::check_arc`]).
    #[error("section {section}: {quantity} = {} violates {bound} = {}", crate::param::Shown(*value), crate::param::Shown(*limit))]
    OutOfLimits {
        /// Section index.
        section: usize,
        /// The violated bound.
        bound: Bound,
        /// Name and unit of the checked quantity (`"s [m]"`, `"|kappa s| [rad]"`, `"|kappa| [1/m]"`).
        quantity: &'static str,
        /// The value that violates it.
        value: Real,
        /// The bound's value.
        limit: Real,
    },
    /// Tendon lengths that no arc of the section's routing model produces.
    #[error("section {section}: tendon lengths {lengths:?} m are not reachable: {reason}")]
    UnreachableTendons {
        /// Section index.
        section: usize,
        /// The tendon lengths given, m.
        lengths: [Real; 3],
        /// Why they are not reachable.
        reason: TendonIssue,
    },
    /// An arc-length position along a section lies outside `[0, s]`.
    #[error("section {section}: arc position {} m is outside [0, {}] m", crate::param::Shown(*value), crate::param::Shown(*length))]
    ArcPositionOutOfRange {
        /// Section index.
        section: usize,
        /// Requested position, m.
        value: Real,
        /// The section's arc length, m.
        length: Real,
    },
    /// A section index is not below the number of sections.
    #[error("section index {index} is out of range for {sections} sections")]
    SectionIndex {
        /// Requested index.
        index: usize,
        /// Number of sections.
        sections: usize,
    },
    /// An output buffer has the wrong size. Allocate it with the size named here.
    #[error("output buffer has {got} columns or entries, {expected} needed")]
    BufferSize {
        /// Required size.
        expected: usize,
        /// Size supplied.
        got: usize,
    },
    /// A setting is out of its domain (for example a Taylor degree of 0).
    #[error("{name} = {}: {reason}", crate::param::Shown(*value))]
    InvalidSetting {
        /// Setting name.
        name: &'static str,
        /// Its value.
        value: Real,
        /// What it must be.
        reason: &'static str,
    },
}

/// Why a set of tendon lengths has no arc (see [`KinematicsError::UnreachableTendons`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum TendonIssue {
    /// A length is zero or negative.
    NonPositive,
    /// The mean-length component is not positive: the backbone would have `s ≤ 0`.
    NonPositiveBackbone,
    /// The length differences exceed what `n` straight chords can produce
    /// (the chord model saturates at `θ = n π`).
    BeyondChordModel,
}

impl fmt::Display for TendonIssue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::NonPositive => "a tendon length is not positive",
            Self::NonPositiveBackbone => "the backbone length they imply is not positive",
            Self::BeyondChordModel => {
                "their differences exceed what the chord routing can produce (theta > n pi)"
            }
        })
    }
}

/// Errors reading, validating or writing a robot description.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DescriptionError {
    /// The text is not valid JSON/TOML for a robot, or a field has the wrong type or is missing.
    /// `field` is the path to the offending field (`sections[1].length_min`) where known.
    #[error("cannot parse robot {format}{}: {message}", location(field))]
    Parse {
        /// `"JSON"` or `"TOML"`.
        format: &'static str,
        /// Path of the offending field, when the parser knows it.
        field: Option<String>,
        /// The parser's message.
        message: String,
    },
    /// A field parsed but its value is not acceptable. Fix the named field.
    #[error("invalid robot description: {field}: {reason}")]
    Invalid {
        /// Path of the field, e.g. `sections[0].bend_max`.
        field: String,
        /// What is wrong with it.
        reason: String,
    },
    /// No preset has this name. Valid names are listed in the message.
    #[error("unknown robot preset {name:?} (known: {known})")]
    UnknownPreset {
        /// Name asked for.
        name: String,
        /// Comma-separated list of the presets.
        known: String,
    },
    /// The file could not be read or written.
    #[error("cannot access {path}: {source}")]
    Io {
        /// The path.
        path: String,
        /// The operating-system error.
        #[source]
        source: std::io::Error,
    },
}

fn location(field: &Option<String>) -> String {
    match field {
        Some(f) if !f.is_empty() && f != "." => format!(" at `{f}`"),
        _ => String::new(),
    }
}

/// Errors of the URDF export and import. The urdf-rs error is kept as the source, not exposed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum UrdfError {
    /// The number of links per section must be 1 to
    /// [`MAX_LINKS_PER_SECTION`](crate::urdf::MAX_LINKS_PER_SECTION).
    #[error("links per section = {0}: must be at least 1 and at most {max}", max = crate::urdf::MAX_LINKS_PER_SECTION)]
    LinksPerSection(usize),
    /// The configuration passed to the joint map is not valid for the robot.
    #[error(transparent)]
    Kinematics(#[from] KinematicsError),
    /// The URDF text could not be produced or written.
    #[error("cannot write URDF: {0}")]
    Write(String),
}
