//! The elastic description of a robot: sections with stiffness and mass, tendon routes, a base.
//!
//! # Frames
//! The robot base frame is `base` (world ← base), with the unloaded backbone along its `+z`.
//! Every section's body frame has `z` along the backbone tangent; a tendon sits at
//! `r (cos α, sin α, 0)` in it, `α` measured from the body `x` axis about `z`, as in
//! cc-kinematics (eq. 2.4's angles). Section `i` ends at its tip plate; its rigid `connector`
//! (tip plate → next base, or → tool frame for the last section) is the same pose as a
//! [`cc_kinematics::Section`]'s connector, so that a later conversion from a kinematic
//! [`cc_kinematics::Robot`] only adds stiffness, mass and tendon spans.

use cc_kinematics::nalgebra::Matrix3;
use cc_kinematics::param;
use cc_kinematics::{Pose, Real, pose_serde};
use serde::{Deserialize, Serialize};

use crate::error::MechanicsError;
use crate::material::Stiffness;

/// One elastic section: a uniform Cosserat rod plus what rides on it.
///
/// | field | unit | meaning |
/// | --- | --- | --- |
/// | `length` | m | reference (unstrained) backbone length `L` |
/// | `stiffness` | N, N m² | [`Stiffness`] per unit reference length |
/// | `mass_per_length` | kg/m | distributed mass per unit reference length |
/// | `base_mass` | kg | mass lumped at the section's base (a module's motors and board) |
/// | `precurvature` | 1/m | `u*` in the body frame (bend about x, bend about y, twist) |
/// | `body_radius` | m | outer radius of body or spacer disks; tendons must lie within |
/// | `connector` | m | rigid tip plate → next base (or tool frame) |
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ElasticSection {
    /// Reference (unstrained) backbone length `L`, m (> 0).
    pub length: Real,
    /// The six stiffnesses.
    pub stiffness: Stiffness,
    /// Mass per unit reference length, kg/m (≥ 0; default 0).
    #[serde(default)]
    pub mass_per_length: Real,
    /// Mass lumped at the section's base, kg (≥ 0; default 0). For the first section it sits
    /// on the clamp and loads nothing.
    #[serde(default)]
    pub base_mass: Real,
    /// Precurvature `u*` (body frame, 1/m): bending about `x`, about `y`, twist (default 0).
    #[serde(default)]
    pub precurvature: [Real; 3],
    /// Outer radius of the body or spacer disks, m (> 0).
    pub body_radius: Real,
    /// Rigid transform from this section's tip plate to the next section's base frame
    /// (for the last section: to the tool frame).
    #[serde(with = "pose_serde")]
    pub connector: Pose,
}

impl ElasticSection {
    /// Checks every field.
    ///
    /// # Errors
    /// [`MechanicsError::Parameter`] naming the first field out of range.
    pub fn validate(&self) -> Result<(), MechanicsError> {
        param::positive("length [m]", self.length)?;
        self.stiffness
            .validate()
            .map_err(|e| e.within("stiffness"))?;
        param::non_negative("mass_per_length [kg/m]", self.mass_per_length)?;
        param::non_negative("base_mass [kg]", self.base_mass)?;
        for (i, u) in self.precurvature.iter().enumerate() {
            param::finite(
                [
                    "precurvature[0] [1/m]",
                    "precurvature[1] [1/m]",
                    "precurvature[2] [1/m]",
                ][i],
                *u,
            )?;
        }
        param::positive("body_radius [m]", self.body_radius)?;
        check_pose(&self.connector, "connector")
    }
}

/// A tendon: where it runs and over which sections. Its tension is part of the load case.
///
/// The tendon runs from the base plate of `first_section` to the tip plate of `last_section`,
/// where it terminates (the origami modules: `first = last`, each module pulls its own
/// tendons; a base-routed robot: `first = 0`, the tendon passes through every proximal
/// section). In the body frame it sits at `radius (cos α, sin α, 0)` with
/// `α = angle + angle_rate · σ`, `σ` the reference arc length from the start of its span:
/// straight routing (`angle_rate = 0`, the dissertation's and tdcr-modeling's) or a helix.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TendonRoute {
    /// Distance from the backbone, m (≥ 0, at most every spanned section's `body_radius`).
    pub radius: Real,
    /// Angle `α` about the backbone at the start of the span, rad, from body `+x` about `+z`.
    pub angle: Real,
    /// Helical routing: rate of change of `α` along the reference arc length, rad/m
    /// (default 0: straight).
    #[serde(default)]
    pub angle_rate: Real,
    /// First section the tendon runs through (its actuator sits at this section's base).
    pub first_section: usize,
    /// Section at whose tip plate the tendon terminates.
    pub last_section: usize,
}

impl TendonRoute {
    /// A straight tendon at `radius` (m) and `angle` (rad) over `first..=last`.
    pub const fn straight(
        radius: Real,
        angle: Real,
        first_section: usize,
        last_section: usize,
    ) -> Self {
        Self {
            radius,
            angle,
            angle_rate: 0.0,
            first_section,
            last_section,
        }
    }

    /// True when the tendon runs through section `i`.
    pub fn spans(&self, i: usize) -> bool {
        (self.first_section..=self.last_section).contains(&i)
    }
}

/// The serialisable description of an elastic robot; [`ElasticRobot::new`] validates it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ElasticRobotDescription {
    /// Optional name (the preset name for presets).
    #[serde(default)]
    pub name: Option<String>,
    /// World ← robot-base pose; the unloaded backbone leaves it along its `+z`.
    #[serde(with = "pose_serde")]
    pub base: Pose,
    /// Sections, base first.
    pub sections: Vec<ElasticSection>,
    /// Tendons, in the order of the load case's tensions.
    #[serde(default)]
    pub tendons: Vec<TendonRoute>,
}

/// A validated elastic robot: an immutable value, like [`cc_kinematics::Robot`].
///
/// Build it from an [`ElasticRobotDescription`] or a preset ([`ElasticRobot::origami_arm`],
/// [`ElasticRobot::tdcr_benchmark`], [`ElasticRobot::spring_steel_rod`], …). Load cases and
/// solutions are separate values.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "ElasticRobotDescription", into = "ElasticRobotDescription")]
pub struct ElasticRobot {
    description: ElasticRobotDescription,
    /// Reference arc length at the start of each section (sections concatenated), m.
    starts: Vec<Real>,
}

impl TryFrom<ElasticRobotDescription> for ElasticRobot {
    type Error = MechanicsError;
    fn try_from(d: ElasticRobotDescription) -> Result<Self, Self::Error> {
        Self::new(d)
    }
}

impl From<ElasticRobot> for ElasticRobotDescription {
    fn from(r: ElasticRobot) -> Self {
        r.description
    }
}

impl ElasticRobot {
    /// Validates a description.
    ///
    /// # Errors
    /// [`MechanicsError::NoSections`], [`MechanicsError::Parameter`] (with the field path,
    /// e.g. `sections[1].stiffness.axial [N]`), [`MechanicsError::TendonSpan`] or
    /// [`MechanicsError::TendonOutsideBody`].
    pub fn new(description: ElasticRobotDescription) -> Result<Self, MechanicsError> {
        if description.sections.is_empty() {
            return Err(MechanicsError::NoSections);
        }
        check_pose(&description.base, "base")?;
        for (i, s) in description.sections.iter().enumerate() {
            s.validate()
                .map_err(|e| e.within(&format!("sections[{i}]")))?;
        }
        let n = description.sections.len();
        for (t, route) in description.tendons.iter().enumerate() {
            let at = |f: &str| format!("tendons[{t}].{f}");
            if !(route.radius.is_finite() && route.radius >= 0.0) {
                return Err(MechanicsError::parameter(
                    at("radius [m]"),
                    route.radius,
                    "must be finite and not negative",
                ));
            }
            if !route.angle.is_finite() {
                return Err(MechanicsError::parameter(
                    at("angle [rad]"),
                    route.angle,
                    "must be finite",
                ));
            }
            if !route.angle_rate.is_finite() {
                return Err(MechanicsError::parameter(
                    at("angle_rate [rad/m]"),
                    route.angle_rate,
                    "must be finite",
                ));
            }
            if route.first_section > route.last_section || route.last_section >= n {
                return Err(MechanicsError::TendonSpan {
                    tendon: t,
                    first: route.first_section,
                    last: route.last_section,
                    sections: n,
                });
            }
            for i in route.first_section..=route.last_section {
                let body = description.sections[i].body_radius;
                if route.radius > body {
                    return Err(MechanicsError::TendonOutsideBody {
                        tendon: t,
                        section: i,
                        radius: route.radius,
                        body_radius: body,
                    });
                }
            }
        }
        let mut starts = Vec::with_capacity(n);
        let mut acc = 0.0;
        for s in &description.sections {
            starts.push(acc);
            acc += s.length;
        }
        Ok(Self {
            description,
            starts,
        })
    }

    /// A robot on the identity base from sections and tendons.
    ///
    /// # Errors
    /// As [`ElasticRobot::new`].
    pub fn from_parts(
        sections: Vec<ElasticSection>,
        tendons: Vec<TendonRoute>,
    ) -> Result<Self, MechanicsError> {
        Self::new(ElasticRobotDescription {
            name: None,
            base: Pose::identity(),
            sections,
            tendons,
        })
    }

    /// The same robot on another base pose (world ← robot base).
    ///
    /// # Errors
    /// [`MechanicsError::Parameter`] if the pose is not finite and orthonormal.
    pub fn with_base(&self, base: Pose) -> Result<Self, MechanicsError> {
        let mut d = self.description.clone();
        d.base = base;
        Self::new(d)
    }

    /// The description this robot was built from.
    pub fn description(&self) -> &ElasticRobotDescription {
        &self.description
    }

    /// Name, when the description has one.
    pub fn name(&self) -> Option<&str> {
        self.description.name.as_deref()
    }

    /// World ← robot-base pose.
    pub fn base(&self) -> &Pose {
        &self.description.base
    }

    /// The sections, base first.
    pub fn sections(&self) -> &[ElasticSection] {
        &self.description.sections
    }

    /// The tendons, in tension order.
    pub fn tendons(&self) -> &[TendonRoute] {
        &self.description.tendons
    }

    /// Number of sections.
    pub fn section_count(&self) -> usize {
        self.description.sections.len()
    }

    /// Number of tendons (= tensions in a load case).
    pub fn tendon_count(&self) -> usize {
        self.description.tendons.len()
    }

    /// Total reference backbone length (connectors excluded), m.
    pub fn length(&self) -> Real {
        let last = self.section_count() - 1;
        self.starts[last] + self.description.sections[last].length
    }

    /// Reference arc length (m) at which section `i` starts, sections concatenated.
    pub fn section_start(&self, i: usize) -> Option<Real> {
        self.starts.get(i).copied()
    }

    /// The section and the arc length within it (m) of a reference arc length `s` from the
    /// base (sections concatenated, connectors have no length). A boundary belongs to the
    /// proximal section (its tip plate). `None` outside `[0, length]` or for NaN.
    pub fn locate(&self, s: Real) -> Option<(usize, Real)> {
        if !(s >= 0.0 && s <= self.length()) {
            return None;
        }
        for (i, sec) in self.sections().iter().enumerate() {
            let local = s - self.starts[i];
            if local <= sec.length {
                return Some((i, local.max(0.0)));
            }
        }
        let last = self.section_count() - 1;
        Some((last, self.sections()[last].length))
    }

    /// Total mass of the robot (distributed and lumped, first section's base mass included), kg.
    pub fn mass(&self) -> Real {
        self.sections()
            .iter()
            .map(|s| s.mass_per_length * s.length + s.base_mass)
            .sum()
    }
}

/// Refuses non-finite poses and rotations that are not orthonormal to 1e-9.
fn check_pose(p: &Pose, field: &str) -> Result<(), MechanicsError> {
    let t = p.translation.vector;
    for (k, v) in t.iter().enumerate() {
        if !v.is_finite() {
            return Err(MechanicsError::parameter(
                format!("{field}.translation[{k}] [m]"),
                *v,
                "must be finite",
            ));
        }
    }
    let r = p.rotation.matrix();
    if let Some(v) = r.iter().find(|v| !v.is_finite()) {
        return Err(MechanicsError::parameter(
            format!("{field}.rotation"),
            *v,
            "must be finite",
        ));
    }
    let err = (r.transpose() * r - Matrix3::identity()).amax();
    if err > 1e-9 || r.determinant() <= 0.0 {
        return Err(MechanicsError::parameter(
            format!("{field}.rotation"),
            err,
            "must be a rotation (orthonormal to 1e-9, determinant +1)",
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn locate_splits_at_section_boundaries() {
        let r = ElasticRobot::tdcr_benchmark();
        assert_eq!(r.locate(0.0), Some((0, 0.0)));
        assert_eq!(r.locate(0.2), Some((0, 0.2)));
        let (i, s) = r.locate(0.3).unwrap();
        assert_eq!(i, 1);
        assert!((s - 0.1).abs() < 1e-15);
        assert_eq!(r.locate(0.4000001), None);
        assert_eq!(r.locate(Real::NAN), None);
    }
}
