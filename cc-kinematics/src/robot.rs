//! A validated multi-section robot and its forward kinematics.

use crate::arc::{ArcParams, ExpCoords, SectionShape};
use crate::description::RobotDescription;
use crate::error::{DescriptionError, KinematicsError};
use crate::math::{Point, Pose, Real};
use crate::section::{Section, check_finite};
use crate::tendon::TendonMap;
use serde::{Deserialize, Serialize};

/// A chain of constant-curvature sections on a base pose: an immutable, validated value.
///
/// Build it from a [`RobotDescription`] (or a preset such as [`Robot::origami_arm`]); every
/// field has been checked, and the tendon maps are precomputed. Configurations are separate
/// values: slices with one [`SectionShape`] per section, base first.
///
/// # Frames
/// `base` maps the robot base frame to the world frame. Section `i` starts at frame `B_i`
/// (`B_0 = base`), ends at its tip plate `E_i = B_i T_i`, and its connector `C_i` leads to the
/// next base: `B_{i+1} = E_i C_i`. The robot tip (tool frame) is `base · Π (T_i C_i)`. Every
/// pose returned is in the world frame, in metres.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RobotDescription", into = "RobotDescription")]
pub struct Robot {
    description: RobotDescription,
    maps: Vec<TendonMap>,
    /// Per section: `Some(d)` when the connector is a pure translation by `d` along `z`
    /// (the usual module stack), applied as one column update instead of a pose product.
    z_connectors: Vec<Option<Real>>,
    base_is_identity: bool,
    /// Per actuator: the sections its tendon passes and its angle in each ([`crate::actuator`]).
    routes: Vec<crate::actuator::Route>,
    /// Per actuator: its path length with every section straight at `length_max`, m.
    reference: Vec<Real>,
}

/// The frames of one forward-kinematics evaluation, world frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Forward {
    /// Base frame `B_i` of every section.
    pub section_bases: Vec<Pose>,
    /// Tip-plate frame `E_i` of every section (before its connector).
    pub tip_plates: Vec<Pose>,
    /// Robot tip: the last tip plate followed by the last connector.
    pub tip: Pose,
}

/// One sample of the backbone curve: which section, how far along it, and the frame there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BackboneSample {
    /// Section index, base = 0.
    pub section: usize,
    /// Arc length from the section's base, m.
    pub arc_length: Real,
    /// Backbone frame at that point (z along the tangent), world frame.
    pub pose: Pose,
}

impl BackboneSample {
    /// The sample's position, m.
    pub fn point(&self) -> Point {
        self.pose.translation.vector.into()
    }
}

impl TryFrom<RobotDescription> for Robot {
    type Error = DescriptionError;
    fn try_from(d: RobotDescription) -> Result<Self, Self::Error> {
        Self::new(d)
    }
}

impl From<Robot> for RobotDescription {
    fn from(r: Robot) -> Self {
        r.description
    }
}

impl Default for Robot {
    /// The default robot: [`Robot::origami_arm`].
    fn default() -> Self {
        Self::origami_arm()
    }
}

impl Robot {
    /// Validates a description and precomputes its tendon maps.
    pub fn new(description: RobotDescription) -> Result<Self, DescriptionError> {
        description.validate()?;
        let maps = description.sections.iter().map(TendonMap::new).collect();
        let z_connectors = description
            .sections
            .iter()
            .map(|s| {
                let t = s.connector.translation.vector;
                let pure = *s.connector.rotation.matrix() == nalgebra::Matrix3::identity();
                (pure && t.x == 0.0 && t.y == 0.0).then_some(t.z)
            })
            .collect();
        let base_is_identity = description.base == Pose::identity();
        let (routes, reference) = crate::actuator::routes(&description.sections);
        Ok(Self {
            description,
            maps,
            z_connectors,
            base_is_identity,
            routes,
            reference,
        })
    }

    /// Robot on the identity base pose from a list of sections.
    pub fn from_sections(sections: Vec<Section>) -> Result<Self, DescriptionError> {
        Self::new(RobotDescription {
            name: None,
            base: Pose::identity(),
            sections,
            actuation: None,
        })
    }

    /// The same robot on another base pose (world ← robot base).
    pub fn with_base(&self, base: Pose) -> Result<Self, DescriptionError> {
        let mut d = self.description.clone();
        d.base = base;
        Self::new(d)
    }

    /// The description this robot was built from.
    pub fn description(&self) -> &RobotDescription {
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
    pub fn sections(&self) -> &[Section] {
        &self.description.sections
    }

    /// Number of sections.
    pub fn section_count(&self) -> usize {
        self.description.sections.len()
    }

    /// Number of configuration variables, `3 × sections`.
    pub fn dof(&self) -> usize {
        3 * self.section_count()
    }

    /// The precomputed tendon map of section `i`.
    pub fn tendon_map(&self, i: usize) -> Option<&TendonMap> {
        self.maps.get(i)
    }

    /// `acc · C_i`, exploiting the common pure-`z` connector (bit-identical to the product,
    /// since the skipped terms are exact zeros).
    #[inline]
    pub(crate) fn then_connector(&self, i: usize, acc: Pose) -> Pose {
        match self.z_connectors[i] {
            Some(d) => {
                let mut out = acc;
                out.translation.vector += acc.rotation.matrix().column(2) * d;
                out
            }
            None => acc * self.description.sections[i].connector,
        }
    }

    /// `base · T` for the first section, skipping the product when the base is the identity.
    #[inline]
    pub(crate) fn after_base(&self, t: Pose) -> Pose {
        if self.base_is_identity {
            t
        } else {
            self.description.base * t
        }
    }

    pub(crate) fn routes(&self) -> &[crate::actuator::Route] {
        &self.routes
    }

    /// Path length of every actuator's tendon with every section straight at `length_max`
    /// (the zero of the displacements, [`crate::actuator`]), m.
    pub fn actuator_reference(&self) -> &[Real] {
        &self.reference
    }

    #[inline]
    pub(crate) fn maps_at(&self, i: usize) -> &TendonMap {
        &self.maps[i]
    }

    /// Checks that `got` entries match the number of sections.
    #[inline]
    fn check_count(&self, got: usize) -> Result<(), KinematicsError> {
        if got == self.section_count() {
            Ok(())
        } else {
            Err(KinematicsError::SectionCount {
                expected: self.section_count(),
                got,
            })
        }
    }

    /// Checks size, finiteness and sign of a configuration (not its limits).
    #[inline]
    pub(crate) fn check_input<S: SectionShape>(&self, q: &[S]) -> Result<(), KinematicsError> {
        self.check_count(q.len())?;
        for (i, s) in q.iter().enumerate() {
            check_finite(i, s)?;
        }
        Ok(())
    }

    /// Checks that a configuration is complete, finite and within every section's limits.
    pub fn check_limits<S: SectionShape>(&self, q: &[S]) -> Result<(), KinematicsError> {
        self.check_input(q)?;
        for (i, (sec, s)) in self.sections().iter().zip(q).enumerate() {
            sec.check_arc(s).map_err(|e| e.at_section(i))?;
        }
        Ok(())
    }

    /// Robot tip pose (world frame) of a configuration. Checks size, finiteness and `s ≥ 0`,
    /// not limits (solvers evaluate out-of-limit iterates); use [`Self::check_limits`] for those.
    /// Allocation-free.
    #[inline]
    pub fn tip_pose<S: SectionShape>(&self, q: &[S]) -> Result<Pose, KinematicsError> {
        self.check_input(q)?;
        let mut acc = Pose::identity();
        for (i, s) in q.iter().enumerate() {
            let plate = if i == 0 {
                self.after_base(s.transform())
            } else {
                acc * s.transform()
            };
            acc = self.then_connector(i, plate);
        }
        Ok(acc)
    }

    /// Writes the tip-plate frame of every section into `tip_plates` (world frame) and
    /// returns the robot tip. Allocation-free.
    pub fn tip_plates_into<S: SectionShape>(
        &self,
        q: &[S],
        tip_plates: &mut [Pose],
    ) -> Result<Pose, KinematicsError> {
        self.check_input(q)?;
        if tip_plates.len() != q.len() {
            return Err(KinematicsError::BufferSize {
                expected: q.len(),
                got: tip_plates.len(),
            });
        }
        let mut acc = self.description.base;
        for (i, (s, out)) in q.iter().zip(tip_plates.iter_mut()).enumerate() {
            let plate = acc * s.transform();
            *out = plate;
            acc = self.then_connector(i, plate);
        }
        Ok(acc)
    }

    /// Every section frame of a configuration (world frame).
    pub fn forward<S: SectionShape>(&self, q: &[S]) -> Result<Forward, KinematicsError> {
        self.check_input(q)?;
        let n = q.len();
        let mut section_bases = Vec::with_capacity(n);
        let mut tip_plates = Vec::with_capacity(n);
        let mut acc = self.description.base;
        for (i, s) in q.iter().enumerate() {
            section_bases.push(acc);
            let plate = acc * s.transform();
            tip_plates.push(plate);
            acc = self.then_connector(i, plate);
        }
        Ok(Forward {
            section_bases,
            tip_plates,
            tip: acc,
        })
    }

    /// The backbone frame of section `section` at arc length `t ∈ [0, s]` (m) from its base,
    /// world frame.
    pub fn frame_at<S: SectionShape>(
        &self,
        q: &[S],
        section: usize,
        t: Real,
    ) -> Result<Pose, KinematicsError> {
        self.check_input(q)?;
        if section >= q.len() {
            return Err(KinematicsError::SectionIndex {
                index: section,
                sections: q.len(),
            });
        }
        let e = q[section].exp_coords();
        if !t.is_finite() || t < 0.0 || t > e.length {
            return Err(KinematicsError::ArcPositionOutOfRange {
                section,
                value: t,
                length: e.length,
            });
        }
        let mut acc = self.description.base;
        for (i, s) in q.iter().enumerate().take(section) {
            acc = self.then_connector(i, acc * s.transform());
        }
        Ok(acc * e.sub_arc(t).transform())
    }

    /// Samples the backbone: `per_section + 1` equally spaced frames on every section (both
    /// ends included), base first, world frame. `per_section` is at least 1.
    pub fn backbone<S: SectionShape>(
        &self,
        q: &[S],
        per_section: usize,
    ) -> Result<Vec<BackboneSample>, KinematicsError> {
        self.check_input(q)?;
        let per = per_section.max(1);
        let mut out = Vec::with_capacity(q.len() * (per + 1));
        let mut acc = self.description.base;
        for (i, s) in q.iter().enumerate() {
            let e = s.exp_coords();
            for k in 0..=per {
                let t = e.length * k as Real / per as Real;
                out.push(BackboneSample {
                    section: i,
                    arc_length: t,
                    pose: acc * e.sub_arc(t).transform(),
                });
            }
            acc = self.then_connector(i, acc * s.transform());
        }
        Ok(out)
    }

    /// Tendon lengths (m) of every section, checked for size, finiteness and `s ≥ 0`.
    pub fn tendon_lengths<S: SectionShape>(
        &self,
        q: &[S],
    ) -> Result<Vec<[Real; 3]>, KinematicsError> {
        self.check_input(q)?;
        Ok(self.maps.iter().zip(q).map(|(m, s)| m.lengths(s)).collect())
    }

    /// The configuration (exponential coordinates) with the given tendon lengths (m), by the
    /// exact closed-form inverse. Does not check limits: see [`Self::check_tendons`].
    pub fn config_from_tendons(
        &self,
        lengths: &[[Real; 3]],
    ) -> Result<Vec<ExpCoords>, KinematicsError> {
        self.check_count(lengths.len())?;
        self.maps
            .iter()
            .zip(lengths)
            .enumerate()
            .map(|(i, (m, l))| m.arc(*l).map_err(|e| e.at_section(i)))
            .collect()
    }

    /// Checks that tendon lengths are reachable: invertible and with the resulting
    /// configuration inside every section's limits. Returns that configuration.
    pub fn check_tendons(&self, lengths: &[[Real; 3]]) -> Result<Vec<ExpCoords>, KinematicsError> {
        let q = self.config_from_tendons(lengths)?;
        self.check_limits(&q)?;
        Ok(q)
    }

    /// An in-limit configuration from numbers in `[0, 1]`, three per section: the fraction of
    /// the length range, of the bend limit at that length, and of a full turn of `φ`. Feed it
    /// uniform random numbers to sample the reachable set (uniform in `s`, `θ` and `φ`).
    pub fn configuration_from_unit(
        &self,
        unit: &[[Real; 3]],
    ) -> Result<Vec<ArcParams>, KinematicsError> {
        self.check_count(unit.len())?;
        self.sections()
            .iter()
            .zip(unit)
            .enumerate()
            .map(|(i, (sec, f))| {
                if let Some(v) = f
                    .iter()
                    .find(|v| !(v.is_finite() && (0.0..=1.0).contains(*v)))
                {
                    return Err(KinematicsError::InvalidSetting {
                        name: "unit sample",
                        value: *v,
                        reason: "must lie in [0, 1]",
                    }
                    .at_section(i));
                }
                let s = sec.length_min + f[0] * (sec.length_max - sec.length_min);
                let theta = f[1] * sec.bend_limit_at(s);
                Ok(ArcParams::from_bend_angle(
                    s,
                    theta,
                    std::f64::consts::TAU * f[2],
                ))
            })
            .collect()
    }

    /// The configuration with every section straight at mid length: the usual IK start.
    pub fn mid_straight(&self) -> Vec<ExpCoords> {
        self.sections()
            .iter()
            .map(|s| ExpCoords::new(0.5 * (s.length_min + s.length_max), 0.0, 0.0))
            .collect()
    }
}
