//! Load cases: tendon tensions, gravity, point wrenches and point masses.
//!
//! Every external load is *dead*: its force and moment keep their world-frame direction while
//! the robot deforms (gravity, a hanging payload, a cable pulled from a fixed pulley). Its
//! point of application rides on the robot: a backbone point, or a point at `offset` from it
//! in the local frame (a lever: the offset load of chapter 2), so its moment arm follows
//! the shape.

use cc_kinematics::nalgebra::Vector3;
use cc_kinematics::{Real, Vec3};
use serde::{Deserialize, Serialize};

use crate::error::MechanicsError;
use crate::robot::ElasticRobot;

/// Standard gravity, m/s² (the SoRoSim data use 9.81).
pub const STANDARD_GRAVITY: Real = 9.80665;

/// Where a load acts.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "at", rename_all = "snake_case", deny_unknown_fields)]
pub enum Location {
    /// The tool frame: after the last section's connector. Offsets are in the tool frame.
    Tip,
    /// The tip plate of `section` (before its connector). Offsets are in the tip-plate frame.
    SectionEnd {
        /// Section index, base = 0.
        section: usize,
    },
    /// The backbone point of `section` at reference arc length `s` (m, `0 ≤ s ≤ L`) from
    /// the section's base. Offsets are in the body frame there.
    Along {
        /// Section index, base = 0.
        section: usize,
        /// Reference arc length within the section, m.
        s: Real,
    },
}

impl Location {
    /// `(section, s)` on the backbone, or `None` for the tool frame.
    pub(crate) fn on_backbone(&self, robot: &ElasticRobot) -> Option<(usize, Real)> {
        match *self {
            Self::Tip => None,
            Self::SectionEnd { section } => Some((
                section,
                robot
                    .sections()
                    .get(section)
                    .map_or(Real::NAN, |s| s.length),
            )),
            Self::Along { section, s } => Some((section, s)),
        }
    }
}

/// A dead point wrench: a world-frame force at a point riding on the robot, plus a
/// world-frame moment.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointWrench {
    /// Where it acts.
    pub location: Location,
    /// Force, N, world frame.
    pub force: Vec3,
    /// Moment, N m, world frame (default 0).
    #[serde(default = "zero")]
    pub moment: Vec3,
    /// Point of application relative to the location's origin, in its local frame, m
    /// (default 0).
    #[serde(default = "zero")]
    pub offset: Vec3,
}

fn zero() -> Vec3 {
    Vec3::zeros()
}

impl PointWrench {
    /// A force (N) and moment (N m), world frame, at the tool frame's origin.
    pub fn at_tip(force: Vec3, moment: Vec3) -> Self {
        Self {
            location: Location::Tip,
            force,
            moment,
            offset: Vec3::zeros(),
        }
    }

    /// A force (N) and moment (N m), world frame, at `section`'s tip plate.
    pub fn at_section_end(section: usize, force: Vec3, moment: Vec3) -> Self {
        Self {
            location: Location::SectionEnd { section },
            force,
            moment,
            offset: Vec3::zeros(),
        }
    }

    /// A force (N) and moment (N m), world frame, at reference arc length `s` (m) of `section`.
    pub fn along(section: usize, s: Real, force: Vec3, moment: Vec3) -> Self {
        Self {
            location: Location::Along { section, s },
            force,
            moment,
            offset: Vec3::zeros(),
        }
    }

    /// The same wrench applied at `offset` (m, local frame) from its location.
    pub fn with_offset(self, offset: Vec3) -> Self {
        Self { offset, ..self }
    }
}

/// A point mass (a payload, a module's motors): its weight under the load case's gravity.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointMass {
    /// Where it hangs.
    pub location: Location,
    /// Mass, kg (≥ 0).
    pub mass: Real,
    /// Centre of mass relative to the location's origin, local frame, m (default 0).
    #[serde(default = "zero")]
    pub offset: Vec3,
}

impl PointMass {
    /// A mass (kg) at the tool frame's origin.
    pub fn at_tip(mass: Real) -> Self {
        Self {
            location: Location::Tip,
            mass,
            offset: Vec3::zeros(),
        }
    }
}

/// Everything that loads the robot in one solve.
///
/// | field | unit | frame |
/// | --- | --- | --- |
/// | `tensions` | N, one per tendon (≥ 0) | — |
/// | `gravity` | m/s² | world |
/// | `wrenches` | N, N m | world (forces, moments); offsets local |
/// | `masses` | kg | offsets local |
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LoadCase {
    /// Tendon tensions, N, in the robot's tendon order (default: empty; give one per tendon).
    pub tensions: Vec<Real>,
    /// Gravitational acceleration, m/s², world frame (default: zero, no gravity).
    pub gravity: Vec3,
    /// Point wrenches (default: none).
    pub wrenches: Vec<PointWrench>,
    /// Point masses, loaded by `gravity` (default: none).
    pub masses: Vec<PointMass>,
}

impl Default for LoadCase {
    fn default() -> Self {
        Self {
            tensions: Vec::new(),
            gravity: Vec3::zeros(),
            wrenches: Vec::new(),
            masses: Vec::new(),
        }
    }
}

impl LoadCase {
    /// Tendon tensions only (N), no gravity, no other load.
    pub fn tensions(tensions: &[Real]) -> Self {
        Self {
            tensions: tensions.to_vec(),
            ..Self::default()
        }
    }

    /// The same load case under gravity `g` (m/s², world frame).
    pub fn with_gravity(self, gravity: Vec3) -> Self {
        Self { gravity, ..self }
    }

    /// The same load case with one more point wrench.
    pub fn with_wrench(mut self, w: PointWrench) -> Self {
        self.wrenches.push(w);
        self
    }

    /// The same load case with one more point mass.
    pub fn with_mass(mut self, m: PointMass) -> Self {
        self.masses.push(m);
        self
    }

    /// Earth's gravity along world `−z` ([`STANDARD_GRAVITY`]).
    pub fn earth_gravity() -> Vec3 {
        Vector3::new(0.0, 0.0, -STANDARD_GRAVITY)
    }

    /// Every tension, the gravity, every wrench and (through gravity) the robot's weight
    /// scaled by `lambda`: the homotopy of the continuation in load.
    pub(crate) fn scaled(&self, lambda: Real) -> Self {
        Self {
            tensions: self.tensions.iter().map(|t| t * lambda).collect(),
            gravity: self.gravity * lambda,
            wrenches: self
                .wrenches
                .iter()
                .map(|w| PointWrench {
                    force: w.force * lambda,
                    moment: w.moment * lambda,
                    ..*w
                })
                .collect(),
            masses: self.masses.clone(),
        }
    }

    /// Checks the load case against a robot.
    ///
    /// # Errors
    /// [`MechanicsError::TensionCount`], [`MechanicsError::Parameter`] (negative or NaN
    /// tension, non-finite gravity, force, moment, offset or mass) or
    /// [`MechanicsError::LoadLocation`].
    pub fn validate(&self, robot: &ElasticRobot) -> Result<(), MechanicsError> {
        if self.tensions.len() != robot.tendon_count() {
            return Err(MechanicsError::TensionCount {
                expected: robot.tendon_count(),
                got: self.tensions.len(),
            });
        }
        for (i, t) in self.tensions.iter().enumerate() {
            if !(t.is_finite() && *t >= 0.0) {
                return Err(MechanicsError::parameter(
                    format!("tensions[{i}] [N]"),
                    *t,
                    "must be finite and not negative (a tendon cannot push)",
                ));
            }
        }
        check_vec(&self.gravity, "gravity [m/s^2]")?;
        for (i, w) in self.wrenches.iter().enumerate() {
            check_vec(&w.force, &format!("wrenches[{i}].force [N]"))?;
            check_vec(&w.moment, &format!("wrenches[{i}].moment [N m]"))?;
            check_vec(&w.offset, &format!("wrenches[{i}].offset [m]"))?;
            check_location(&w.location, robot, i)?;
        }
        let n = self.wrenches.len();
        for (i, m) in self.masses.iter().enumerate() {
            if !(m.mass.is_finite() && m.mass >= 0.0) {
                return Err(MechanicsError::parameter(
                    format!("masses[{i}].mass [kg]"),
                    m.mass,
                    "must be finite and not negative",
                ));
            }
            check_vec(&m.offset, &format!("masses[{i}].offset [m]"))?;
            check_location(&m.location, robot, n + i)?;
        }
        Ok(())
    }
}

fn check_vec(v: &Vec3, name: &str) -> Result<(), MechanicsError> {
    match v.iter().find(|x| !x.is_finite()) {
        Some(x) => Err(MechanicsError::parameter(
            name.to_owned(),
            *x,
            "must be finite",
        )),
        None => Ok(()),
    }
}

fn check_location(l: &Location, robot: &ElasticRobot, index: usize) -> Result<(), MechanicsError> {
    let Some((section, s)) = l.on_backbone(robot) else {
        return Ok(());
    };
    let Some(sec) = robot.sections().get(section) else {
        return Err(MechanicsError::LoadLocation {
            index,
            reason: format!(
                "section {section} does not exist ({} sections)",
                robot.section_count()
            ),
        });
    };
    if !(s >= 0.0 && s <= sec.length) {
        return Err(MechanicsError::LoadLocation {
            index,
            reason: format!(
                "s = {s} m is outside section {section}'s [0, {}] m",
                sec.length
            ),
        });
    }
    Ok(())
}
