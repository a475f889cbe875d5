//! URDF export: a rigid-link approximation whose section-end frames are exact for every `K`.
//!
//! # Structure
//! Each section `i` becomes, from its base frame:
//!
//! 1. `s{i}_phi` — revolute about `z` by `φ`;
//! 2. for `j = 0..K`: `s{i}_bend{j}` — revolute about `y` (by `θ/2K` for `j = 0`, `θ/K` after),
//!    then `s{i}_chord{j}` — prismatic along `z` by the chord length `c = (s/K) sinc(θ/2K)`;
//! 3. `s{i}_bend{K}` — revolute about `y` by `θ/2K`;
//! 4. `s{i}_unphi` — revolute about `z` by `−φ`, giving the tip plate link `s{i}_plate`;
//! 5. `s{i}_connector` — fixed joint with the section's connector to the next section's base.
//!
//! The chords are the sides of a polygon inscribed in the arc, with the bends at the polygon's
//! vertices and half bends at its ends, so the end frame equals the arc's tip frame exactly for
//! every `K`; between the ends the polygon deviates from the arc by at most the sagitta
//! [`sagitta`]`= ρ (1 − cos(θ/2K))` per section.
//!
//! Only `s{i}_phi`, `s{i}_bend0` and `s{i}_chord0` are independent: the other bends mimic
//! `s{i}_bend0` (multiplier 2, or 1 for the last), the other chords mimic `s{i}_chord0`, and
//! `s{i}_unphi` mimics `s{i}_phi` with multiplier −1, so the model keeps three degrees of
//! freedom per section. The chord length is a nonlinear function of `(s, θ)`, which URDF's
//! affine `<mimic>` cannot express: the exported model is parameterised by `(φ, θ/2K, c)`
//! and [`Robot::urdf_joint_values`] does the conversion.
//!
//! The root link is `world`; a fixed joint `base` carries the robot's base pose to
//! `base_link`; the last connector leads to link `tool`. Links carry no inertia or geometry;
//! joint `effort` and `velocity` limits are not modelled and written as 1.

use crate::arc::SectionShape;
use crate::error::UrdfError;
use crate::math::{Coefficients, Pose, Real};
use crate::robot::Robot;
use crate::section::Section;
use std::collections::BTreeMap;
use std::f64::consts::PI;

/// Backbone deviation bound of `K` chords on an arc of length `s` (m) and bend `θ` (rad):
/// the sagitta `ρ (1 − cos(θ/2K)) = s θ b((θ/2K)²) / 4K²`, m (exact to rounding at `θ = 0`).
pub fn sagitta(length: Real, bend_angle: Real, links_per_section: usize) -> Real {
    let k = links_per_section.max(1) as Real;
    let theta = bend_angle.abs();
    let half = theta / (2.0 * k);
    let (_, b) = Coefficients::forward_from_theta(half);
    length * theta * b / (4.0 * k * k)
}

/// Most chord links per section [`Robot::to_urdf`] and [`Robot::urdf_joint_values`] accept:
/// 100. The chords then lie within [`sagitta`] `≈ s θ / 8K²` of the arc, 8 µm for a 0.2 m
/// section bent by π, far below what a module can be positioned to; more links only make the
/// file larger (several joints and links per chord, per section).
pub const MAX_LINKS_PER_SECTION: usize = 100;

fn check_links(k: usize) -> Result<(), UrdfError> {
    if k == 0 || k > MAX_LINKS_PER_SECTION {
        Err(UrdfError::LinksPerSection(k))
    } else {
        Ok(())
    }
}

fn urdf_pose(p: &Pose) -> urdf_rs::Pose {
    let (roll, pitch, yaw) = p.rotation.euler_angles();
    urdf_rs::Pose {
        xyz: urdf_rs::Vec3(p.translation.vector.into()),
        rpy: urdf_rs::Vec3([roll, pitch, yaw]),
    }
}

fn link(name: String) -> urdf_rs::Link {
    urdf_rs::Link {
        name,
        inertial: urdf_rs::Inertial::default(),
        visual: Vec::new(),
        collision: Vec::new(),
    }
}

struct JointSpec<'a> {
    name: String,
    kind: urdf_rs::JointType,
    parent: &'a str,
    child: &'a str,
    origin: Pose,
    axis: [Real; 3],
    limits: (Real, Real),
    mimic: Option<(String, Real)>,
}

fn joint(spec: JointSpec<'_>) -> urdf_rs::Joint {
    urdf_rs::Joint {
        name: spec.name,
        joint_type: spec.kind,
        origin: urdf_pose(&spec.origin),
        parent: urdf_rs::LinkName {
            link: spec.parent.to_owned(),
        },
        child: urdf_rs::LinkName {
            link: spec.child.to_owned(),
        },
        axis: urdf_rs::Axis {
            xyz: urdf_rs::Vec3(spec.axis),
        },
        limit: urdf_rs::JointLimit {
            lower: spec.limits.0,
            upper: spec.limits.1,
            effort: 1.0,
            velocity: 1.0,
            ..Default::default()
        },
        calibration: None,
        dynamics: None,
        mimic: spec.mimic.map(|(joint, multiplier)| urdf_rs::Mimic {
            joint,
            multiplier: Some(multiplier),
            offset: None,
        }),
        safety_controller: None,
    }
}

/// Chord-length range `[min, max]` (m) of one link over the section's reachable set.
fn chord_range(sec: &Section, k: usize) -> (Real, Real) {
    let kf = k as Real;
    let bend = sec.bend_limit_at(sec.length_min);
    let lower = sec.length_min / kf * crate::math::sinc(bend / (2.0 * kf));
    (lower, sec.length_max / kf)
}

impl Robot {
    /// The URDF text of the rigid-link approximation with `K = links_per_section` chords per
    /// section (see the [module docs](crate::urdf)).
    pub fn to_urdf(&self, links_per_section: usize) -> Result<String, UrdfError> {
        let k = links_per_section;
        check_links(k)?;
        let mut links = vec![link("world".into()), link("base_link".into())];
        let mut joints = vec![joint(JointSpec {
            name: "base".into(),
            kind: urdf_rs::JointType::Fixed,
            parent: "world",
            child: "base_link",
            origin: *self.base(),
            axis: [1.0, 0.0, 0.0],
            limits: (0.0, 0.0),
            mimic: None,
        })];
        let n = self.section_count();
        for (i, sec) in self.sections().iter().enumerate() {
            let base_link = if i == 0 {
                "base_link".to_owned()
            } else {
                format!("s{i}_base")
            };
            let kf = k as Real;
            let half_bend = sec.bend_max / (2.0 * kf);
            let chords = chord_range(sec, k);
            // Links in chain order.
            let mut chain = vec![base_link.clone(), format!("s{i}_phi_link")];
            for j in 0..k {
                chain.push(format!("s{i}_bend{j}_link"));
                chain.push(format!("s{i}_chord{j}_link"));
            }
            chain.push(format!("s{i}_bend{k}_link"));
            chain.push(format!("s{i}_plate"));
            let next = if i + 1 == n {
                "tool".to_owned()
            } else {
                format!("s{}_base", i + 1)
            };
            links.extend(chain.iter().skip(1).cloned().map(link));
            links.push(link(next.clone()));

            let revolute = urdf_rs::JointType::Revolute;
            let mut at = 0;
            let mut add = |name: String, kind, axis, limits, mimic| {
                joints.push(joint(JointSpec {
                    name,
                    kind,
                    parent: &chain[at],
                    child: &chain[at + 1],
                    origin: Pose::identity(),
                    axis,
                    limits,
                    mimic,
                }));
                at += 1;
            };
            let (z, y) = ([0.0, 0.0, 1.0], [0.0, 1.0, 0.0]);
            add(format!("s{i}_phi"), revolute.clone(), z, (-PI, PI), None);
            for j in 0..k {
                let (limits, mimic) = if j == 0 {
                    ((-half_bend, half_bend), None)
                } else {
                    (
                        (-2.0 * half_bend, 2.0 * half_bend),
                        Some((format!("s{i}_bend0"), 2.0)),
                    )
                };
                add(format!("s{i}_bend{j}"), revolute.clone(), y, limits, mimic);
                let mimic = (j > 0).then(|| (format!("s{i}_chord0"), 1.0));
                add(
                    format!("s{i}_chord{j}"),
                    urdf_rs::JointType::Prismatic,
                    z,
                    chords,
                    mimic,
                );
            }
            add(
                format!("s{i}_bend{k}"),
                revolute.clone(),
                y,
                (-half_bend, half_bend),
                Some((format!("s{i}_bend0"), 1.0)),
            );
            add(
                format!("s{i}_unphi"),
                revolute,
                z,
                (-PI, PI),
                Some((format!("s{i}_phi"), -1.0)),
            );
            joints.push(joint(JointSpec {
                name: format!("s{i}_connector"),
                kind: urdf_rs::JointType::Fixed,
                parent: &chain[chain.len() - 1],
                child: &next,
                origin: sec.connector,
                axis: [1.0, 0.0, 0.0],
                limits: (0.0, 0.0),
                mimic: None,
            }));
        }
        let robot = urdf_rs::Robot {
            name: self.name().unwrap_or("cc_robot").to_owned(),
            version: None,
            links,
            joints,
            materials: Vec::new(),
        };
        urdf_rs::write_to_string(&robot).map_err(|e| UrdfError::Write(e.to_string()))
    }

    /// Values of every movable joint of [`Self::to_urdf`]'s model (rad or m) that reproduce
    /// a configuration, mimic joints included (for consumers that ignore `<mimic>`).
    /// The configuration is used in canonical form (`κ ≥ 0`, `φ ∈ (−π, π]`).
    pub fn urdf_joint_values<S: SectionShape>(
        &self,
        q: &[S],
        links_per_section: usize,
    ) -> Result<BTreeMap<String, Real>, UrdfError> {
        let k = links_per_section;
        check_links(k)?;
        self.check_input(q)?;
        let mut out = BTreeMap::new();
        let kf = k as Real;
        for (i, shape) in q.iter().enumerate() {
            let arc = shape.arc_params().canonical();
            let theta = arc.bend_angle();
            let half = theta / (2.0 * kf);
            let chord = arc.length / kf * crate::math::sinc(half);
            out.insert(format!("s{i}_phi"), arc.bend_direction);
            out.insert(format!("s{i}_unphi"), 0.0 - arc.bend_direction);
            for j in 0..=k {
                let bend = if j == 0 || j == k { half } else { 2.0 * half };
                out.insert(format!("s{i}_bend{j}"), bend);
            }
            for j in 0..k {
                out.insert(format!("s{i}_chord{j}"), chord);
            }
        }
        Ok(out)
    }

    /// The largest backbone deviation (m) of the `K`-link model from the arcs over each
    /// section's reachable set: the sagitta at full length and full bend.
    pub fn urdf_sagitta_bounds(&self, links_per_section: usize) -> Vec<Real> {
        self.sections()
            .iter()
            .map(|s| {
                sagitta(
                    s.length_max,
                    s.bend_limit_at(s.length_max),
                    links_per_section,
                )
            })
            .collect()
    }
}
