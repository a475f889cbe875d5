//! Actuator space: tendons that end in their own section, or run from the base through every
//! proximal section; displacements ↔ arcs in closed form, and their Jacobians.
//!
//! # Actuators
//! A robot of `n` sections has `3n` actuators (tendons), `k = 3 j + h` for hole `h` of section
//! `j`, base first. Where tendon `k` runs is set by its section's [`Motors`]:
//!
//! * [`Motors::Module`] (the origami modules): it passes only section `j`;
//! * [`Motors::Base`]: it starts at the robot's base and passes every section `i ≤ j`, at angle
//!   `α_{k,i}` ([`Section::tendon_angle_in`]: `proximal_angles[i][h]`, by default the section's
//!   own `tendon_angles[h]`) and at section `i`'s tendon radius `r_i`.
//!
//! Its path length is the sum over the sections it passes of the length within each,
//!
//! ```text
//! ℓ_k(q) = Σ_{i passed} σ_i(θ_i²) (s_i − r_i (u_i cos α_{k,i} + v_i sin α_{k,i}))
//! ```
//!
//! (the section's routing factor `σ_i`, [`crate::tendon`]), and its **displacement** is how far
//! its motor has pulled it in from the reference, every section straight at `length_max`:
//!
//! ```text
//! d_k = ℓ_k(straight at length_max) − ℓ_k(q) = Σ_{i passed} length_max_i − ℓ_k(q)     (m, positive pulls)
//! ```
//!
//! # Forward (displacements → arcs), outward from the base
//! Section `j`'s own tendons `k = 3j..3j+2` end in it. Once the sections below it are known,
//! subtracting their contributions leaves the three lengths inside section `j`,
//! `l_{j,h} = ℓ_k − Σ_{i<j, passed} l_i(q_i; α_{k,i})`, and the closed-form inverse of the
//! section ([`TendonMap::arc`]) gives `q_j`. No iteration, for any hole angles.
//!
//! A section with `length_min == length_max` has fixed length: its bend comes from the length
//! *differences* alone ([`TendonMap::arc_fixed_length`]) and `s = length_max`. The common mode of
//! its three tendons cannot move it (in the real robot it is taken up by slack or by the
//! backbone's compression; `cc_sensing::calibrate` models that), so `arcs → displacements →
//! arcs` is exact and `displacements → arcs → displacements` returns the displacements with
//! that common mode replaced by the one the geometry implies.
//!
//! # Jacobians
//! [`Robot::displacement_jacobian`] is `∂d/∂q` (`3n × 3n`, block lower triangular: tendon `k`
//! depends on the sections it passes), [`Robot::config_jacobian`] is the derivative `∂q/∂d` of the
//! forward map (its inverse for variable-length sections; rows of `s` zero for fixed-length
//! ones), and [`Robot::actuator_jacobian`] the tip Jacobian `J_q ∂q/∂d` (`6 × 3n`, world axes,
//! tool origin, as [`crate::jacobian`]).
//!
//! For robots whose motors all sit on their modules, `d_k = length_max_j − l_{j,h}`: the
//! displacements are the tendon lengths of [`Robot::tendon_lengths`] measured from the straight,
//! fully extended section.

use crate::arc::{ExpCoords, SectionShape};
use crate::error::KinematicsError;
use crate::jacobian::Coordinates;
use crate::math::Real;
use crate::robot::Robot;
use crate::section::Motors;
use nalgebra::{DMatrix, Matrix6xX};
use serde::{Deserialize, Serialize};

/// Where one actuator's tendon runs: `(section, angle)` for every section it passes, base first.
pub(crate) type Route = Vec<(usize, Real)>;

/// The routes of every actuator of a robot's sections and their reference path lengths.
pub(crate) fn routes(sections: &[crate::Section]) -> (Vec<Route>, Vec<Real>) {
    let mut routes = Vec::with_capacity(3 * sections.len());
    let mut reference = Vec::with_capacity(3 * sections.len());
    for (j, sec) in sections.iter().enumerate() {
        for h in 0..3 {
            let first = match sec.motors {
                Motors::Module => j,
                Motors::Base => 0,
            };
            let route: Route = (first..=j)
                .map(|i| (i, sec.tendon_angle_in(i, j, h)))
                .collect();
            reference.push(route.iter().map(|(i, _)| sections[*i].length_max).sum());
            routes.push(route);
        }
    }
    (routes, reference)
}

impl Robot {
    /// Number of actuators (tendons), `3 × sections`.
    pub fn actuator_count(&self) -> usize {
        3 * self.section_count()
    }

    /// The sections actuator `k` passes, with its angle in each (rad), base first; `None` for
    /// `k ≥ 3n`.
    pub fn actuator_route(&self, k: usize) -> Option<&[(usize, Real)]> {
        self.routes().get(k).map(Vec::as_slice)
    }

    /// True when some section's tendons run from the base ([`Motors::Base`]).
    pub fn has_base_routing(&self) -> bool {
        self.sections().iter().any(|s| s.motors == Motors::Base)
    }

    /// Path lengths `ℓ_k` (m) of every actuator's tendon, in actuator order (see the [module
    /// docs](crate::actuator)). Checks size, finiteness and `s ≥ 0`.
    pub fn actuator_lengths<S: SectionShape>(&self, q: &[S]) -> Result<Vec<Real>, KinematicsError> {
        self.check_input(q)?;
        Ok(self
            .routes()
            .iter()
            .map(|route| {
                route
                    .iter()
                    .map(|&(i, a)| self.maps_at(i).length_at(&q[i], a))
                    .sum()
            })
            .collect())
    }

    /// Displacements `d_k` (m, positive pulls) that produce a configuration: the reference
    /// path lengths (every section straight at `length_max`) minus [`Self::actuator_lengths`].
    pub fn actuator_displacements<S: SectionShape>(
        &self,
        q: &[S],
    ) -> Result<Vec<Real>, KinematicsError> {
        let l = self.actuator_lengths(q)?;
        Ok(self
            .actuator_reference()
            .iter()
            .zip(l)
            .map(|(r, l)| r - l)
            .collect())
    }

    /// The configuration (exponential coordinates) that actuator displacements `d` (m) produce,
    /// in closed form, outward from the base (see the [module docs](crate::actuator)). Does not
    /// check limits: see [`Self::check_actuators`].
    ///
    /// # Errors
    /// [`KinematicsError::BufferSize`] unless `d` has `3n` entries; a non-finite entry; lengths
    /// no arc of a section's routing produces ([`KinematicsError::UnreachableTendons`], with the
    /// section named).
    pub fn config_from_actuators(&self, d: &[Real]) -> Result<Vec<ExpCoords>, KinematicsError> {
        self.config_from_actuators_with(d, |_, _, _| ())
    }

    /// [`Self::config_from_actuators`], then the limits of every section.
    pub fn check_actuators(&self, d: &[Real]) -> Result<Vec<ExpCoords>, KinematicsError> {
        let q = self.config_from_actuators(d)?;
        self.check_limits(&q)?;
        Ok(q)
    }

    /// The outward recursion; `visit(j, q_j, own lengths)` sees every section as it is solved.
    fn config_from_actuators_with(
        &self,
        d: &[Real],
        mut visit: impl FnMut(usize, &ExpCoords, [Real; 3]),
    ) -> Result<Vec<ExpCoords>, KinematicsError> {
        let n = self.section_count();
        if d.len() != 3 * n {
            return Err(KinematicsError::BufferSize {
                expected: 3 * n,
                got: d.len(),
            });
        }
        if let Some((k, v)) = d.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(KinematicsError::NonFinite {
                section: k / 3,
                quantity: ["d1", "d2", "d3"][k % 3],
                value: *v,
            });
        }
        let reference = self.actuator_reference();
        let mut q: Vec<ExpCoords> = Vec::with_capacity(n);
        for (j, sec) in self.sections().iter().enumerate() {
            let mut own = [0.0; 3];
            for (h, l) in own.iter_mut().enumerate() {
                let k = 3 * j + h;
                let mut rest = reference[k] - d[k];
                for &(i, a) in &self.routes()[k] {
                    if i < j {
                        rest -= self.maps_at(i).length_at(&q[i], a);
                    }
                }
                *l = rest;
            }
            let map = self.maps_at(j);
            let qj = if sec.is_fixed_length() {
                map.arc_fixed_length(own, sec.length_max)
            } else {
                map.arc(own)
            }
            .map_err(|e| e.at_section(j))?;
            visit(j, &qj, own);
            q.push(qj);
        }
        Ok(q)
    }

    /// `∂d / ∂q` at a configuration (`3n × 3n`; rows actuators, columns `(s, u, v)` per section).
    pub fn displacement_jacobian<S: SectionShape>(
        &self,
        q: &[S],
    ) -> Result<DMatrix<Real>, KinematicsError> {
        self.check_input(q)?;
        let n = self.actuator_count();
        let mut out = DMatrix::zeros(n, n);
        for (k, route) in self.routes().iter().enumerate() {
            for &(i, a) in route {
                let g = self.maps_at(i).length_at_gradient(&q[i].exp_coords(), a);
                for c in 0..3 {
                    out[(k, 3 * i + c)] = -g[c];
                }
            }
        }
        Ok(out)
    }

    /// `∂q / ∂d` of [`Self::config_from_actuators`] at a configuration (`3n × 3n`; rows
    /// `(s, u, v)` per section, columns actuators). For variable-length sections it is the
    /// inverse of [`Self::displacement_jacobian`]; the `s` row of a fixed-length section is zero.
    pub fn config_jacobian<S: SectionShape>(
        &self,
        q: &[S],
    ) -> Result<DMatrix<Real>, KinematicsError> {
        self.check_input(q)?;
        let n = self.actuator_count();
        let mut out = DMatrix::<Real>::zeros(n, n);
        for (j, sec) in self.sections().iter().enumerate() {
            // ∂l_{j,h}/∂d = −e_k − Σ_{i<j} ∂l_i/∂q_i · ∂q_i/∂d, then ∂q_j/∂d = E_j ∂l_j/∂d.
            let mut dl = DMatrix::<Real>::zeros(3, n);
            for h in 0..3 {
                let k = 3 * j + h;
                dl[(h, k)] = -1.0;
                for &(i, a) in &self.routes()[k] {
                    if i < j {
                        let g = self.maps_at(i).length_at_gradient(&q[i].exp_coords(), a);
                        let rows = out.rows(3 * i, 3);
                        let contrib = g.transpose() * rows;
                        let mut row = dl.row_mut(h);
                        row -= contrib;
                    }
                }
            }
            let e = q[j].exp_coords();
            let map = self.maps_at(j);
            let ej = if sec.is_fixed_length() {
                map.exp_jacobian_fixed_length(&e)
            } else {
                map.exp_jacobian(&e)
            };
            let block = ej * dl;
            out.rows_mut(3 * j, 3).copy_from(&block);
        }
        Ok(out)
    }

    /// The tip Jacobian with respect to actuator displacements (`6 × 3n`, world axes, tool
    /// origin; columns in actuator order): [`Coordinates::Exponential`] times
    /// [`Self::config_jacobian`].
    pub fn actuator_jacobian<S: SectionShape>(
        &self,
        q: &[S],
    ) -> Result<Matrix6xX<Real>, KinematicsError> {
        let jq = self.jacobian(q, Coordinates::Exponential)?;
        let dq = self.config_jacobian(q)?;
        Ok(jq * dq)
    }
}

/// The optional `actuation` block of a robot description: how motor commands become tendon
/// displacements and, for a robot whose tendons can go slack, its statics. `cctk calibrate`
/// writes it (`cc_sensing::calibrate`); every command that reads `--robot` accepts it.
///
/// Actuator order is `k = 3 j + h` (see the [module docs](self)). A motor command `d_k` (m)
/// becomes the displacement `y_k = g_k (d_k − o_k)`, which a play (backlash) of half-width
/// `b_k` turns into the displacement the tendon sees, `z_k ∈ [y_k − b_k, y_k + b_k]`, set by the
/// direction of the last motion. The kinematic maps of this crate take displacements `z`;
/// `cc_sensing::calibrate` evaluates the whole chain, statics included.
///
/// Every list is empty (its default for every actuator) or has one entry per actuator.
///
/// ```json
/// "actuation": {"channels": ["servo_4_mm", ...], "offsets": [-0.000122, ...], "gains": [],
///               "backlash": [4.99e-5, ...],
///               "statics": {"bending": [1.0, 1.514, 2.032], "tendon": 3.6e-6, "axial": 7.56e-7}}
/// ```
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Actuation {
    /// Name of each actuator's motor channel, e.g. the data file's column (default: none; data
    /// columns are then taken in actuator order).
    pub channels: Vec<String>,
    /// Zero offset `o_k` of each command, m (default: 0).
    pub offsets: Vec<Real>,
    /// Gain `g_k` of each command, positive, dimensionless (default: 1).
    pub gains: Vec<Real>,
    /// Play (backlash) half-width `b_k` of each tendon, m, not negative (default: 0).
    pub backlash: Vec<Real>,
    /// Statics of tendons that only pull (default: none: every tendon stays taut and the
    /// kinematic maps of [`crate::actuator`] hold).
    pub statics: Option<SlackStatics>,
}

/// The statics of a robot whose tendons only pull (the model of `cc_sensing::calibrate`): the
/// backbone bends and shortens under the tensions of the tendons that are taut.
///
/// Tensions are measured in units of the first section's bending stiffness `EI₀`: section `i`
/// bends by `w_i = bending_i L_i r_i Σ λ_k a_k` and shortens by `δ_i = axial · L_i Σ λ_k` (sums
/// over the tendons passing it, `a_k` the unit vector of the tendon's angle), and tendon `k`
/// stretches by `tendon · Λ_k λ_k`, `Λ_k` its length in the robot. `L_i` is `length_max`.
/// Needs continuous routing.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SlackStatics {
    /// Bending compliance of each section relative to the first (`bending[0] = 1`),
    /// dimensionless, positive.
    pub bending: Vec<Real>,
    /// Tendon compliance `EI₀ / (EA)_tendon`, m², not negative.
    pub tendon: Real,
    /// Axial compliance of the backbone `EI₀ / (EA)_backbone`, m², not negative. `tendon` and
    /// `axial` are not both zero.
    pub axial: Real,
}

impl Actuation {
    /// Checks the block against a robot of `sections` sections (all continuous when
    /// `continuous`); errors name the field (`actuation.gains[4]`).
    pub(crate) fn validate(
        &self,
        sections: &[crate::Section],
    ) -> Result<(), crate::DescriptionError> {
        let n = 3 * sections.len();
        let bad = |field: String, reason: String| crate::DescriptionError::Invalid {
            field: format!("actuation.{field}"),
            reason,
        };
        let count = |name: &str, len: usize| {
            if len != 0 && len != n {
                Err(bad(
                    name.into(),
                    format!("has {len} entries; give none or one per actuator ({n})"),
                ))
            } else {
                Ok(())
            }
        };
        count("channels", self.channels.len())?;
        count("offsets", self.offsets.len())?;
        count("gains", self.gains.len())?;
        count("backlash", self.backlash.len())?;
        let each = |name: &str,
                    values: &[Real],
                    check: fn(
            &'static str,
            Real,
        ) -> Result<Real, crate::param::InvalidParameter>| {
            for (k, v) in values.iter().enumerate() {
                check("value", *v)
                    .map_err(|e| bad(format!("{name}[{k}]"), format!("{}, got {v}", e.rule)))?;
            }
            Ok::<(), crate::DescriptionError>(())
        };
        each("offsets", &self.offsets, crate::param::finite)?;
        each("gains", &self.gains, crate::param::positive)?;
        each("backlash", &self.backlash, crate::param::non_negative)?;
        if let Some(st) = &self.statics {
            if st.bending.len() != sections.len() {
                return Err(bad(
                    "statics.bending".into(),
                    format!(
                        "has {} entries, the robot {} sections",
                        st.bending.len(),
                        sections.len()
                    ),
                ));
            }
            each("statics.bending", &st.bending, crate::param::positive)?;
            crate::param::non_negative("tendon", st.tendon).map_err(|e| {
                bad(
                    "statics.tendon".into(),
                    format!("{}, got {}", e.rule, st.tendon),
                )
            })?;
            crate::param::non_negative("axial", st.axial).map_err(|e| {
                bad(
                    "statics.axial".into(),
                    format!("{}, got {}", e.rule, st.axial),
                )
            })?;
            if st.tendon == 0.0 && st.axial == 0.0 {
                return Err(bad(
                    "statics".into(),
                    "tendon and axial compliance are both zero; the tensions are then not unique"
                        .into(),
                ));
            }
            if let Some(i) = sections
                .iter()
                .position(|s| s.routing != crate::Routing::Continuous)
            {
                return Err(bad(
                    "statics".into(),
                    format!("needs continuous routing; sections[{i}] has spacer disks"),
                ));
            }
        }
        Ok(())
    }

    /// Offset of actuator `k`, m (0 when none are given).
    pub fn offset(&self, k: usize) -> Real {
        self.offsets.get(k).copied().unwrap_or(0.0)
    }

    /// Gain of actuator `k` (1 when none are given).
    pub fn gain(&self, k: usize) -> Real {
        self.gains.get(k).copied().unwrap_or(1.0)
    }

    /// Play half-width of actuator `k`, m (0 when none are given).
    pub fn backlash(&self, k: usize) -> Real {
        self.backlash.get(k).copied().unwrap_or(0.0)
    }
}
