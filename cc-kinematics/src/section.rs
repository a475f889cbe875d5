//! The description of one section: tendon geometry, routing, limits and connector.

use crate::arc::SectionShape;
use crate::description::MAX_LENGTH;
use crate::error::{Bound, DescriptionError, KinematicsError};
use crate::math::{Pose, Real};
use crate::param::Shown;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Slack allowed on every limit check (m for lengths, rad for angles, 1/m for curvature), so
/// that a configuration computed exactly at a bound (for example by a tendon round trip) is
/// not refused for a rounding error. It is six orders of magnitude below any fabrication tolerance.
pub const LIMIT_SLACK: Real = 1e-12;

/// How the three tendons run from the base plate to the tip plate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum Routing {
    /// Tendons follow the backbone at constant offset: `l_i = s (1 − κ d_i)`.
    Continuous,
    /// Tendons run as straight chords between `count` equally spaced spacer disks
    /// (`count` chords per section): `l_i = 2 n sin(κ s / 2n) (1/κ − d_i)` (eq. 2.4).
    /// The dissertation's origami modules have no intermediate disks: `count = 1`.
    Disks {
        /// Number of chords `n ≥ 1`.
        count: u32,
    },
}

/// Where the motors of a section's three tendons sit, and so which sections the tendons pass.
///
/// Actuator (tendon) `k = 3 j + h` is hole `h` of section `j`, base first. A tendon of a
/// [`Motors::Module`] section starts at its own base plate; a tendon of a [`Motors::Base`]
/// section starts at the robot's base and runs through every proximal section `i < j` (at
/// [`Section::proximal_angles`], by default its own angle, and at section `i`'s
/// `tendon_radius`) to the tip plate of section `j`. See [`crate::actuator`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Motors {
    /// On the module: the tendons end in their own section (the origami modules; default).
    #[default]
    Module,
    /// At the robot's base: the tendons run from the base through every proximal section.
    Base,
}

impl Motors {
    /// True for [`Motors::Module`] (the default, left out of serialized descriptions).
    pub fn is_module(&self) -> bool {
        *self == Self::Module
    }
}

/// One constant-curvature section: its tendon geometry, limits and the rigid connector to the
/// next section.
///
/// All lengths in metres, angles in radians. Tendon `i` passes through the plates at distance
/// [`tendon_radius`](Self::tendon_radius) from the backbone, at angle `α_i =
/// tendon_angles[i]` measured from the base frame's `+x` about `+z`; its offset in the bending
/// plane is `d_i = r cos(φ − α_i)` (eq. 2.4 with the dissertation's default
/// `α = (90°, 210°, 330°)`).
///
/// A configuration is within limits when `length_min ≤ s ≤ length_max`, `|κ s| ≤ bend_max`
/// and, if set, `|κ| ≤ curvature_max` (each with [`LIMIT_SLACK`]). A section with
/// `length_min == length_max` has a fixed length: its three tendons then set only its bend
/// (see [`crate::actuator`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Section {
    /// Distance `r` of the tendons from the backbone, m.
    pub tendon_radius: Real,
    /// Angles `α_1, α_2, α_3` of the tendons about the backbone, rad. Must be distinct.
    pub tendon_angles: [Real; 3],
    /// Tendon routing model.
    pub routing: Routing,
    /// Shortest backbone length (fully compressed), m.
    pub length_min: Real,
    /// Longest backbone length (fully extended), m.
    pub length_max: Real,
    /// Largest bending angle `|θ| = |κ s|`, rad.
    pub bend_max: Real,
    /// Largest curvature `|κ|`, 1/m, where the limit is stated in curvature (chapter 5.2's arm).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub curvature_max: Option<Real>,
    /// Outer radius of the body, m, for drawing and collision checks; the tendon radius when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub body_radius: Option<Real>,
    /// Rigid transform from this section's tip plate to the next section's base frame
    /// (for the last section: to the robot's tool frame).
    #[serde(with = "crate::description::pose_serde")]
    pub connector: Pose,
    /// Where the motors of this section's tendons sit (default: [`Motors::Module`]; left out
    /// of the JSON when it is the default, so existing descriptions read and write unchanged).
    #[serde(default, skip_serializing_if = "Motors::is_module")]
    pub motors: Motors,
    /// [`Motors::Base`] only: the angles of this section's three tendons in each proximal
    /// section they pass, base first (`proximal_angles[i]` in section `i`), rad, from that
    /// section's `+x` about `+z` (holes rotated from section to section). Absent: the tendons
    /// keep `tendon_angles` in every section (straight routing).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub proximal_angles: Option<Vec<[Real; 3]>>,
}

/// Tendon angles of eq. 2.4: 90°, 210°, 330°.
pub const DEFAULT_TENDON_ANGLES: [Real; 3] = [PI / 2.0, 7.0 * PI / 6.0, 11.0 * PI / 6.0];

impl Section {
    /// Outer radius of the body (m): [`body_radius`](Self::body_radius) or the tendon radius.
    pub fn body_radius(&self) -> Real {
        self.body_radius.unwrap_or(self.tendon_radius)
    }

    /// Largest bending angle reachable at arc length `s` (m): `bend_max`, or
    /// `curvature_max · s` where that is smaller.
    pub fn bend_limit_at(&self, s: Real) -> Real {
        match self.curvature_max {
            Some(k) => self.bend_max.min(k * s),
            None => self.bend_max,
        }
    }

    /// Checks that a configuration of this section is finite and within limits.
    /// Errors report section index 0; [`crate::Robot`] methods report the real index.
    pub fn check_arc<S: SectionShape>(&self, shape: &S) -> Result<(), KinematicsError> {
        check_finite(0, shape)?;
        let arc = shape.arc_params();
        let s = arc.length;
        let out = |bound, quantity, value, limit| KinematicsError::OutOfLimits {
            section: 0,
            bound,
            quantity,
            value,
            limit,
        };
        if s < self.length_min - LIMIT_SLACK {
            return Err(out(Bound::LengthMin, "s [m]", s, self.length_min));
        }
        if s > self.length_max + LIMIT_SLACK {
            return Err(out(Bound::LengthMax, "s [m]", s, self.length_max));
        }
        let theta = arc.bend_angle().abs();
        if theta > self.bend_max + LIMIT_SLACK {
            return Err(out(Bound::BendMax, "|kappa s| [rad]", theta, self.bend_max));
        }
        if let Some(kmax) = self.curvature_max {
            let k = arc.curvature.abs();
            if k > kmax + LIMIT_SLACK {
                return Err(out(Bound::CurvatureMax, "|kappa| [1/m]", k, kmax));
            }
        }
        Ok(())
    }

    /// True when `length_min == length_max`: the section cannot change its length.
    pub fn is_fixed_length(&self) -> bool {
        self.length_min == self.length_max
    }

    /// The angle (rad) of this section's tendon `h` in section `i` (`i` ≤ this section's
    /// index `j`): `proximal_angles[i][h]` when given and `i < j`, else `tendon_angles[h]`.
    pub fn tendon_angle_in(&self, i: usize, j: usize, h: usize) -> Real {
        match &self.proximal_angles {
            Some(p) if i < j && i < p.len() => p[i][h],
            _ => self.tendon_angles[h],
        }
    }

    /// Checks every field; `prefix` names the section in errors (e.g. `sections[2]`).
    pub fn validate(&self, prefix: &str) -> Result<(), DescriptionError> {
        let bad = |field: &str, reason: String| DescriptionError::Invalid {
            field: format!("{prefix}.{field}"),
            reason,
        };
        // The rule and the value from the shared check; the field path from `prefix`.
        let positive = |field: &'static str, v: Real| {
            crate::param::positive(field, v)
                .map(|_| ())
                .map_err(|e| bad(e.name, format!("{}, got {}", e.rule, Shown(e.value))))
        };
        // A length: positive and at most MAX_LENGTH.
        let length = |field: &'static str, v: Real| {
            positive(field, v)?;
            if v > MAX_LENGTH {
                return Err(bad(
                    field,
                    format!("{} m: must be at most {MAX_LENGTH} m", Shown(v)),
                ));
            }
            Ok(())
        };
        length("tendon_radius", self.tendon_radius)?;
        length("length_min", self.length_min)?;
        length("length_max", self.length_max)?;
        positive("bend_max", self.bend_max)?;
        if let Some(k) = self.curvature_max {
            positive("curvature_max", k)?;
        }
        if let Some(b) = self.body_radius {
            length("body_radius", b)?;
        }
        for (i, a) in self.tendon_angles.iter().enumerate() {
            if !a.is_finite() {
                return Err(bad(
                    &format!("tendon_angles[{i}]"),
                    format!("is not finite ({a})"),
                ));
            }
        }
        for i in 0..3 {
            for j in i + 1..3 {
                let d = (self.tendon_angles[i] - self.tendon_angles[j]).rem_euclid(2.0 * PI);
                if d.min(2.0 * PI - d) < 1e-3 {
                    return Err(bad(
                        "tendon_angles",
                        format!(
                            "tendons {} and {} coincide (angles must differ by more than 1 mrad)",
                            i + 1,
                            j + 1
                        ),
                    ));
                }
            }
        }
        if self.length_max < self.length_min {
            return Err(bad(
                "length_max",
                format!(
                    "{} m is below length_min = {} m",
                    Shown(self.length_max),
                    Shown(self.length_min)
                ),
            ));
        }
        if let Routing::Disks { count } = self.routing {
            if count == 0 {
                return Err(bad("routing.count", "must be at least 1".into()));
            }
            if self.bend_max >= Real::from(count) * PI {
                return Err(bad(
                    "bend_max",
                    format!(
                        "{} rad reaches {count} pi, where {count} chord(s) can no longer tell bending angles apart",
                        Shown(self.bend_max)
                    ),
                ));
            }
        }
        // Every in-limit configuration must keep all tendons taut and positive: the worst case is
        // the shortest section at its largest bend, where the inner tendon is s − r θ (times σ).
        let worst = self.length_min - self.tendon_radius * self.bend_limit_at(self.length_min);
        if worst <= 0.0 {
            return Err(bad(
                "bend_max",
                format!(
                    "at length_min = {} m a bend of {} rad would need a tendon of length {} m \
                     (tendon_radius * bend must stay below length_min)",
                    Shown(self.length_min),
                    Shown(self.bend_limit_at(self.length_min)),
                    Shown(worst)
                ),
            ));
        }
        crate::description::validate_pose(&self.connector, &format!("{prefix}.connector"))?;
        if let Some(p) = &self.proximal_angles {
            if self.motors != Motors::Base {
                return Err(bad(
                    "proximal_angles",
                    "is given, but the tendons do not run from the base (set \"motors\": \"base\")"
                        .into(),
                ));
            }
            for (i, a) in p.iter().enumerate() {
                for (h, v) in a.iter().enumerate() {
                    if !v.is_finite() {
                        return Err(bad(
                            &format!("proximal_angles[{i}][{h}]"),
                            format!("is not finite ({v})"),
                        ));
                    }
                }
            }
        }
        Ok(())
    }
}

/// NaN/infinity and negative-length check shared by every map.
#[inline]
pub(crate) fn check_finite<S: SectionShape>(
    section: usize,
    shape: &S,
) -> Result<(), KinematicsError> {
    if !shape.is_finite() {
        let a = shape.arc_params();
        let e = shape.exp_coords();
        let (quantity, value) = [
            ("s", a.length),
            ("kappa", a.curvature),
            ("phi", a.bend_direction),
            ("u", e.u),
            ("v", e.v),
        ]
        .into_iter()
        .find(|(_, v)| !v.is_finite())
        .unwrap_or(("s", a.length));
        return Err(KinematicsError::NonFinite {
            section,
            quantity,
            value,
        });
    }
    let s = shape.length();
    if s < 0.0 {
        return Err(KinematicsError::NegativeLength { section, value: s });
    }
    Ok(())
}

impl KinematicsError {
    /// The same error, reported for section `index` (single-section maps report 0).
    pub fn at_section(self, index: usize) -> Self {
        match self {
            Self::NonFinite {
                quantity, value, ..
            } => Self::NonFinite {
                section: index,
                quantity,
                value,
            },
            Self::NegativeLength { value, .. } => Self::NegativeLength {
                section: index,
                value,
            },
            Self::OutOfLimits {
                bound,
                quantity,
                value,
                limit,
                ..
            } => Self::OutOfLimits {
                section: index,
                bound,
                quantity,
                value,
                limit,
            },
            Self::UnreachableTendons {
                lengths, reason, ..
            } => Self::UnreachableTendons {
                section: index,
                lengths,
                reason,
            },
            Self::ArcPositionOutOfRange { value, length, .. } => Self::ArcPositionOutOfRange {
                section: index,
                value,
                length,
            },
            other => other,
        }
    }
}
