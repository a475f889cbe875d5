//! A robot and a load case compiled into what both models integrate: per section its
//! stiffness, the tendons that run through it, its distributed weight and its point loads
//! sorted by arc length.

use cc_kinematics::{Pose, Real, Vec3};

use crate::constitutive::TendonAt;
use crate::load::{LoadCase, Location};
use crate::robot::ElasticRobot;

/// A point load: world force and moment at reference arc length `s` of a section (or at the
/// tool frame), applied at `offset` in the local frame.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Jump {
    pub(crate) s: Real,
    pub(crate) force: Vec3,
    pub(crate) moment: Vec3,
    pub(crate) offset: Vec3,
}

/// A tendon as seen from one section: its body-frame angle at the section's start.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SectionTendon {
    /// Index in the robot's tendon list.
    pub(crate) index: usize,
    pub(crate) radius: Real,
    /// Angle at the section's base, rad.
    pub(crate) angle: Real,
    /// rad per m of reference arc length.
    pub(crate) rate: Real,
    pub(crate) tension: Real,
}

impl SectionTendon {
    /// Body-frame position `r` and its arc-length derivative `r'` at `s` within the section.
    #[inline]
    pub(crate) fn at(&self, s: Real) -> (Vec3, Vec3) {
        let a = self.angle + self.rate * s;
        let (sin, cos) = a.sin_cos();
        let r = Vec3::new(self.radius * cos, self.radius * sin, 0.0);
        let dr = Vec3::new(
            -self.radius * self.rate * sin,
            self.radius * self.rate * cos,
            0.0,
        );
        (r, dr)
    }
}

#[derive(Clone, Debug)]
pub(crate) struct SectionProblem {
    pub(crate) length: Real,
    /// `diag(K_se, K_bt)`.
    pub(crate) k: [Real; 6],
    /// Unstrained `(v*, u*)`.
    pub(crate) zstar: [Real; 6],
    /// `ρ g`, N per metre of reference length, world frame.
    pub(crate) weight_density: Vec3,
    /// Point loads on this section, sorted by `s` (base mass at `s = 0`).
    pub(crate) jumps: Vec<Jump>,
    /// Tendons through this section.
    pub(crate) tendons: Vec<SectionTendon>,
    /// Their body-frame positions when all are straight (constant along the section).
    pub(crate) straight: Option<Vec<TendonAt>>,
    pub(crate) connector: Pose,
}

#[derive(Clone, Debug)]
pub(crate) struct Problem {
    pub(crate) base: Pose,
    pub(crate) sections: Vec<SectionProblem>,
    /// Loads at the tool frame.
    pub(crate) tip_jumps: Vec<Jump>,
    /// Sum of all external forces: the internal force at the base, N.
    pub(crate) total_force: Vec3,
    /// Total reference length, m.
    pub(crate) length: Real,
    /// Smallest bending stiffness over the sections, N m².
    pub(crate) bending_min: Real,
}

impl Problem {
    /// Compiles a validated robot and load case (call [`LoadCase::validate`] first).
    pub(crate) fn new(robot: &ElasticRobot, loads: &LoadCase) -> Self {
        let g = loads.gravity;
        let mut sections: Vec<SectionProblem> = robot
            .sections()
            .iter()
            .enumerate()
            .map(|(i, sec)| {
                let st = &sec.stiffness;
                let mut jumps = Vec::new();
                if sec.base_mass > 0.0 {
                    jumps.push(Jump {
                        s: 0.0,
                        force: g * sec.base_mass,
                        moment: Vec3::zeros(),
                        offset: Vec3::zeros(),
                    });
                }
                let start = robot.section_start(i).unwrap_or(0.0);
                let tendons: Vec<SectionTendon> = robot
                    .tendons()
                    .iter()
                    .enumerate()
                    .filter(|(_, t)| t.spans(i))
                    .map(|(index, t)| {
                        let span_start = robot.section_start(t.first_section).unwrap_or(0.0);
                        SectionTendon {
                            index,
                            radius: t.radius,
                            angle: t.angle + t.angle_rate * (start - span_start),
                            rate: t.angle_rate,
                            tension: loads.tensions.get(index).copied().unwrap_or(0.0),
                        }
                    })
                    .collect();
                let straight = tendons.iter().all(|t| t.rate == 0.0).then(|| {
                    tendons
                        .iter()
                        .map(|t| {
                            let (r, dr) = t.at(0.0);
                            TendonAt {
                                r,
                                dr,
                                tension: t.tension,
                            }
                        })
                        .collect()
                });
                SectionProblem {
                    length: sec.length,
                    k: st.diagonal(),
                    zstar: [
                        0.0,
                        0.0,
                        1.0,
                        sec.precurvature[0],
                        sec.precurvature[1],
                        sec.precurvature[2],
                    ],
                    weight_density: g * sec.mass_per_length,
                    jumps,
                    tendons,
                    straight,
                    connector: sec.connector,
                }
            })
            .collect();
        let mut tip_jumps = Vec::new();
        let mut push = |loc: &Location, force: Vec3, moment: Vec3, offset: Vec3| {
            let jump = |s| Jump {
                s,
                force,
                moment,
                offset,
            };
            match *loc {
                Location::Tip => tip_jumps.push(jump(0.0)),
                Location::SectionEnd { section } => {
                    let s = sections[section].length;
                    sections[section].jumps.push(jump(s));
                }
                Location::Along { section, s } => sections[section].jumps.push(jump(s)),
            }
        };
        for w in &loads.wrenches {
            push(&w.location, w.force, w.moment, w.offset);
        }
        for m in &loads.masses {
            push(&m.location, g * m.mass, Vec3::zeros(), m.offset);
        }
        let mut total = Vec3::zeros();
        for s in &mut sections {
            s.jumps.sort_by(|a, b| a.s.total_cmp(&b.s));
            total += s.weight_density * s.length;
            for j in &s.jumps {
                total += j.force;
            }
        }
        for j in &tip_jumps {
            total += j.force;
        }
        let bending_min = robot
            .sections()
            .iter()
            .map(|s| s.stiffness.bending_min())
            .fold(Real::INFINITY, Real::min);
        Self {
            base: *robot.base(),
            sections,
            tip_jumps,
            total_force: total,
            length: robot.length(),
            bending_min,
        }
    }
}
