//! Robot descriptions: the serde format (JSON and TOML), validation, files.
//!
//! The JSON shape is the `cctk` contract:
//!
//! ```json
//! {"name": "origami-arm",
//!  "base": {"translation": [0, 0, 0], "rotation": [[1,0,0],[0,1,0],[0,0,1]]},
//!  "sections": [{"tendon_radius": 0.04, "tendon_angles": [1.5708, 3.6652, 5.7596],
//!                "routing": {"kind": "disks", "count": 1},
//!                "length_min": 0.08, "length_max": 0.18, "bend_max": 1.6668,
//!                "body_radius": 0.04,
//!                "connector": {"translation": [0, 0, 0.01], "rotation": [[1,0,0],[0,1,0],[0,0,1]]}}]}
//! ```
//!
//! Poses are `{"translation": [x, y, z], "rotation": [[r00, r01, r02], [r10, ..], [r20, ..]]}`
//! with the rotation matrix row-major, metres. A rotation must be orthonormal with determinant
//! +1 to 1e-6 (so that six printed decimals are accepted); it is then projected onto the
//! nearest rotation, so that downstream products stay orthonormal to rounding.
//! `curvature_max`, `body_radius` and `name` may be omitted (and are left out of the JSON
//! when unset: no number is ever written as `null`). Every length is at most [`MAX_LENGTH`]. Unknown fields are refused, so a
//! misspelt field name is reported rather than ignored.

use crate::error::DescriptionError;
use crate::math::{Pose, Real};
use crate::section::Section;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The plain, serialisable description of a robot. [`crate::Robot::new`] validates it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotDescription {
    /// Optional name (the preset name for presets).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// World ← robot-base pose.
    #[serde(with = "pose_serde")]
    pub base: Pose,
    /// Sections, base first.
    pub sections: Vec<Section>,
    /// Motor commands and statics, as a calibration identified them (default: none; left out
    /// of the JSON when absent). See [`crate::actuator::Actuation`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub actuation: Option<crate::actuator::Actuation>,
}

impl RobotDescription {
    /// Checks every field; errors name the field path (`sections[1].length_min`).
    pub fn validate(&self) -> Result<(), DescriptionError> {
        if self.sections.is_empty() {
            return Err(DescriptionError::Invalid {
                field: "sections".into(),
                reason: "a robot needs at least one section".into(),
            });
        }
        validate_pose(&self.base, "base")?;
        for (i, s) in self.sections.iter().enumerate() {
            s.validate(&format!("sections[{i}]"))?;
            if let Some(p) = &s.proximal_angles
                && p.len() != i
            {
                return Err(DescriptionError::Invalid {
                    field: format!("sections[{i}].proximal_angles"),
                    reason: format!(
                        "has {} entries; a tendon of section {i} passes {i} proximal section(s), one entry each",
                        p.len()
                    ),
                });
            }
        }
        if let Some(a) = &self.actuation {
            a.validate(&self.sections)?;
        }
        Ok(())
    }
}

/// Largest length a description may hold, m: 1000, for every section length and radius and
/// every translation of a pose (the base, the connectors). The longest continuum robots are a
/// few metres; a kilometre is a unit mistake, and far beyond it the kinematics overflows
/// (a connector of 1e308 m turns the Jacobian infinite).
pub const MAX_LENGTH: Real = 1e3;

/// Refuses non-finite poses and translations beyond [`MAX_LENGTH`]. (Orthonormality is
/// enforced when a pose is parsed.)
pub(crate) fn validate_pose(p: &Pose, field: &str) -> Result<(), DescriptionError> {
    let finite = p.translation.vector.iter().all(|v| v.is_finite())
        && p.rotation.matrix().iter().all(|v| v.is_finite());
    if !finite {
        return Err(DescriptionError::Invalid {
            field: field.into(),
            reason: "pose has non-finite entries".into(),
        });
    }
    if let Some((i, v)) = p
        .translation
        .vector
        .iter()
        .enumerate()
        .find(|(_, v)| v.abs() > MAX_LENGTH)
    {
        return Err(DescriptionError::Invalid {
            field: format!("{field}.translation[{i}]"),
            reason: format!(
                "{} m: must be at most {MAX_LENGTH} m in size",
                crate::param::Shown(*v)
            ),
        });
    }
    Ok(())
}

/// Deserialises a description, reporting the path of the failing field.
fn parse_description<'de, D: serde::Deserializer<'de>>(
    de: D,
    format: &'static str,
) -> Result<RobotDescription, DescriptionError> {
    serde_path_to_error::deserialize(de).map_err(|e| DescriptionError::Parse {
        format,
        field: Some(e.path().to_string()),
        message: e.inner().to_string(),
    })
}

impl crate::Robot {
    /// Parses and validates a JSON description.
    pub fn from_json_str(text: &str) -> Result<Self, DescriptionError> {
        let de = &mut serde_json::Deserializer::from_str(text);
        Self::new(parse_description(de, "JSON")?)
    }

    /// Parses and validates a TOML description (same fields as JSON).
    pub fn from_toml_str(text: &str) -> Result<Self, DescriptionError> {
        let de = toml::Deserializer::parse(text).map_err(|e| DescriptionError::Parse {
            format: "TOML",
            field: None,
            message: e.to_string(),
        })?;
        Self::new(parse_description(de, "TOML")?)
    }

    /// Reads a description file: TOML when the name ends in `.toml`, JSON otherwise.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self, DescriptionError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| DescriptionError::Io {
            path: path.display().to_string(),
            source,
        })?;
        if path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("toml"))
        {
            Self::from_toml_str(&text)
        } else {
            Self::from_json_str(&text)
        }
    }

    /// A preset name (see [`crate::PRESET_NAMES`]) or a path to a TOML/JSON file.
    pub fn from_preset_or_file(name_or_path: &str) -> Result<Self, DescriptionError> {
        let looks_like_file = Path::new(name_or_path).exists()
            || name_or_path.ends_with(".json")
            || name_or_path.ends_with(".toml");
        if crate::PRESET_NAMES.contains(&name_or_path) || !looks_like_file {
            Self::preset(name_or_path)
        } else {
            Self::from_file(name_or_path)
        }
    }

    /// The description as pretty JSON (the format [`Self::from_json_str`] reads).
    pub fn to_json_string(&self) -> String {
        // Serialising plain numbers and strings cannot fail.
        serde_json::to_string_pretty(self.description()).unwrap_or_default()
    }

    /// The description as TOML.
    pub fn to_toml_string(&self) -> Result<String, DescriptionError> {
        toml::to_string(self.description()).map_err(|e| DescriptionError::Parse {
            format: "TOML",
            field: None,
            message: e.to_string(),
        })
    }
}

/// Serde for [`Pose`] as `{"translation": [x, y, z], "rotation": [[..], [..], [..]]}`
/// (row-major), with validation. Use with `#[serde(with = "cc_kinematics::pose_serde")]`.
pub mod pose_serde {
    use super::*;
    use nalgebra::{Matrix3, Rotation3, Vector3};
    use serde::{Deserializer, Serializer, de::Error as _};

    /// Tolerance on `‖RᵀR − I‖` and `|det R − 1|` for parsed rotations.
    pub const ORTHONORMAL_TOLERANCE: Real = 1e-6;

    /// The wire form of a pose.
    #[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct PoseJson {
        /// Translation, m.
        pub translation: [Real; 3],
        /// Rotation matrix, row-major.
        pub rotation: [[Real; 3]; 3],
    }

    impl From<&Pose> for PoseJson {
        fn from(p: &Pose) -> Self {
            let m = p.rotation.matrix();
            Self {
                translation: p.translation.vector.into(),
                rotation: [
                    [m[(0, 0)], m[(0, 1)], m[(0, 2)]],
                    [m[(1, 0)], m[(1, 1)], m[(1, 2)]],
                    [m[(2, 0)], m[(2, 1)], m[(2, 2)]],
                ],
            }
        }
    }

    impl PoseJson {
        /// Validates and converts to a [`Pose`].
        pub fn to_pose(&self) -> Result<Pose, String> {
            if self.translation.iter().any(|v| !v.is_finite()) {
                return Err("translation has a non-finite entry".into());
            }
            let r = self.rotation;
            if r.iter().flatten().any(|v| !v.is_finite()) {
                return Err("rotation has a non-finite entry".into());
            }
            let m = Matrix3::new(
                r[0][0], r[0][1], r[0][2], r[1][0], r[1][1], r[1][2], r[2][0], r[2][1], r[2][2],
            );
            let err = (m.transpose() * m - Matrix3::identity()).norm();
            let det = m.determinant();
            if err > ORTHONORMAL_TOLERANCE || (det - 1.0).abs() > ORTHONORMAL_TOLERANCE {
                return Err(format!(
                    "rotation is not a rotation matrix (|RᵀR − I| = {err:.3e}, det = {det:.6}); \
                     give an orthonormal, right-handed matrix, row-major"
                ));
            }
            let rot = Rotation3::from_matrix_eps(&m, 1e-15, 100, Rotation3::identity());
            Ok(Pose::from_parts(
                Vector3::from(self.translation).into(),
                rot,
            ))
        }
    }

    /// Serialises a pose.
    pub fn serialize<S: Serializer>(p: &Pose, s: S) -> Result<S::Ok, S::Error> {
        PoseJson::from(p).serialize(s)
    }

    /// Deserialises and validates a pose.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Pose, D::Error> {
        PoseJson::deserialize(d)?
            .to_pose()
            .map_err(D::Error::custom)
    }

    /// The same for an optional pose (`null` or absent is `None`). Use with
    /// `#[serde(default, with = "cc_kinematics::pose_serde::option")]`.
    pub mod option {
        use super::*;

        /// Serialises an optional pose.
        pub fn serialize<S: Serializer>(p: &Option<Pose>, s: S) -> Result<S::Ok, S::Error> {
            p.as_ref().map(PoseJson::from).serialize(s)
        }

        /// Deserialises and validates an optional pose.
        pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Pose>, D::Error> {
            Option::<PoseJson>::deserialize(d)?
                .map(|p| p.to_pose().map_err(D::Error::custom))
                .transpose()
        }
    }
}
