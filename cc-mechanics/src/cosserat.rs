//! Model 1: the Cosserat rod with tendons (Rucker & Webster, IEEE T-RO 2011), solved by
//! shooting from the clamped base.
//!
//! # The boundary-value problem
//! The base is clamped (`p(0)`, `R(0)` from the robot's base pose); the tool frame is free:
//! after its own loads the internal wrench there vanishes. The state carries the *total*
//! internal wrench across a cut (backbone plus severed tendons), which balances the external
//! loads alone; the strains follow from it by a strictly convex algebraic solve at every
//! point. Because every load is dead, the internal force is known in closed form (the sum of
//! the forces distal to `s`): the base force is `Σ F`, and the shooting unknowns reduce to the
//! base moment `m(0)`, with the tip moment `m(L⁺)` as residual. Its Jacobian
//! `∂m(L⁺)/∂m(0)` comes from the variational equations of the same RK4 stages: the exact
//! derivative of the discrete map, to 1e-9 relative ([`shooting_residual`], the compliance,
//! the tension sensitivities) or, inside Newton's iterations, to 1e-6 (the convergence
//! factor that costs; see `src/constitutive.rs`).
//!
//! # Newton, warm starts, continuation
//! Newton's method in a dogleg trust region, in rotation-scaled variables (`y L / EI_min`,
//! rad). Cold solves start from the moment of the external loads about the base with the
//! lever arms of the tendon-only shape; when the load parameter (`Σ |F| s² / EI + …`) says
//! several equilibria may exist (compressive part above 2, near Euler's π²/4, or total above
//! 6), they follow the load path from the unloaded rod by continuation instead, so the
//! equilibrium returned is the one the rod reaches as its loads grow.
//!
//! Warm solves start from the previous solution's base moments extrapolated along the
//! trajectory (polynomial, of the order that predicted the last step best) and iterate by
//! Broyden's method from the previous solution's Jacobian on shots *without* variational
//! columns, each strain solve starting from the strains (and the factorisation) of the same
//! integration stage in the previous solve: on a slowly changing trajectory one corrected
//! shot verifies the equilibrium. A Broyden step that fails to halve the residual hands over
//! to Newton's method with exact Jacobians, and that to continuation. Every outcome is a
//! [`SolveStatus`] with the best iterate.
//!
//! # Integrator
//! Fixed-step classical RK4 (smooth in the unknowns, so Newton sees an exactly differentiable
//! residual). The number of steps per section starts from an a-priori rule: for a rod bending
//! at `|u|` over a step `h`, RK4's local error in `R` is `(h|u|)⁵/120`, so a section of bending
//! angle `θ = L |u|` has a tip error of about `L θ (h|u|)⁴ / 240`, and `N = θ^{5/4} / (240 ε)^{1/4}`
//! steps keep it below `ε L`. That rule ignores the variation of the curvature along the
//! section (a tip force), so after convergence the integration check
//! ([`CosseratSettings::check_integration`]) compares the tool position with a shot on twice
//! the steps and refines the grid until the step-doubling estimate is below
//! `integration_tolerance × length`; the refinement is inherited by warm starts. Measured
//! against an 8× finer grid on 200 random cases of the benchmark robot (tensions 0–5 N, tip
//! forces up to 0.3 N per axis, default settings), the true error was 0.29 of the tolerance in
//! the median, 0.77 at the 90th percentile and 2.1 times it at worst.

use cc_kinematics::nalgebra::{DMatrix, Matrix3, Matrix6, Rotation3, Vector6};
use cc_kinematics::{Pose, Real, Vec3};
use serde::{Deserialize, Serialize};

use crate::error::MechanicsError;
use crate::load::LoadCase;
use crate::predict::{HISTORY, predict};
use crate::problem::Problem;
use crate::robot::ElasticRobot;
use crate::shoot::{Shooter, Shot, StationRequest, StationState};

mod iterate;
use iterate::{Outcome, broyden, continuation, estimate_error, newton, shot3};

/// Why a solver stopped. Every variant comes with the best iterate in the solution.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum SolveStatus {
    /// The residual is below the tolerance.
    Converged,
    /// The iteration cap was reached first; the best iterate is returned.
    IterationLimit,
    /// No step reduced the residual (line search and Levenberg–Marquardt both failed,
    /// continuation included): a bifurcation, a buckling load or an unreachable equilibrium.
    Stalled,
    /// The model produced NaN or infinity (e.g. a shape folding through itself under an
    /// absurd load); the best finite iterate is returned.
    NonFinite,
}

impl SolveStatus {
    /// True for [`SolveStatus::Converged`].
    pub fn is_converged(self) -> bool {
        matches!(self, Self::Converged)
    }
}

/// Settings of [`solve_cosserat`]. Every field states its unit and default.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CosseratSettings {
    /// Newton iterations per attempt (default: `50`).
    pub max_iterations: usize,
    /// Converged when the tip moment residual, scaled to a rotation (`|r| L / EI_min`, rad),
    /// is below this (default: `1e-9`: a tip error of about 1e-9 of the length, far below the
    /// integration error; raised automatically to the rounding floor).
    pub tolerance: Real,
    /// Target integration error of the tool position, as a fraction of the robot's length
    /// (default: `1e-5`: 6 µm on the 0.6 m SoRoSim rod, 4 µm on the 0.4 m benchmark robot).
    /// See `check_integration`.
    pub integration_tolerance: Real,
    /// Fewest RK4 steps per section (default: `4`).
    pub min_steps: usize,
    /// Most RK4 steps per section (default: `4096`).
    pub max_steps: usize,
    /// A fixed number of RK4 steps per section instead of the error rule (default: `None`).
    pub fixed_steps: Option<usize>,
    /// Fall back to continuation in load when Newton fails (default: `true`).
    pub continuation: bool,
    /// Largest number of continuation steps (default: `64`).
    pub max_continuation_steps: usize,
    /// Along a trajectory (a warm start that was itself warm-started), start from the
    /// polynomial extrapolation of the last base moments (of the order, up to cubic, that
    /// predicted the warm start's own best) instead of the last one (default: `true`).
    pub extrapolate_warm_start: bool,
    /// Check the integration error by step doubling (one extra shot with twice the steps)
    /// and refine the grid until the estimate of the tool position's error is below
    /// `integration_tolerance × length` (default: `true`). Warm solves whose curvature moved
    /// by less than 10 % since the last check inherit its estimate instead. With
    /// `fixed_steps` the estimate is reported but the grid is not refined.
    pub check_integration: bool,
}

impl Default for CosseratSettings {
    fn default() -> Self {
        Self {
            max_iterations: 50,
            tolerance: 1e-9,
            integration_tolerance: 1e-5,
            min_steps: 4,
            max_steps: 4096,
            fixed_steps: None,
            continuation: true,
            max_continuation_steps: 64,
            extrapolate_warm_start: true,
            check_integration: true,
        }
    }
}

impl CosseratSettings {
    /// For control loops: the tool position integrated to 1e-4 of the length (40 µm on the
    /// 0.4 m benchmark robot, a hundredth of the 1 % to which Cosserat models of the same
    /// robot are expected to agree) and the residual to 1e-8 rad-equivalent; about half the
    /// RK4 steps of the default.
    pub fn realtime() -> Self {
        Self {
            integration_tolerance: 1e-4,
            tolerance: 1e-8,
            ..Self::default()
        }
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`MechanicsError::Parameter`] naming the first field out of range.
    pub fn validate(&self) -> Result<(), MechanicsError> {
        use cc_kinematics::param;
        if self.max_iterations == 0 {
            return Err(MechanicsError::parameter(
                "max_iterations",
                0.0,
                "must be at least 1",
            ));
        }
        param::positive("tolerance", self.tolerance)?;
        param::positive("integration_tolerance", self.integration_tolerance)?;
        if self.min_steps == 0 || self.max_steps < self.min_steps {
            return Err(MechanicsError::parameter(
                "max_steps",
                self.max_steps as Real,
                "must be at least min_steps, and min_steps at least 1",
            ));
        }
        if self.fixed_steps == Some(0) {
            return Err(MechanicsError::parameter(
                "fixed_steps",
                0.0,
                "must be at least 1",
            ));
        }
        Ok(())
    }
}

/// An equilibrium of the Cosserat model (or the best iterate on the way to one).
///
/// Frames: world. Units: m, N, N m.
#[derive(Clone, Debug, PartialEq)]
#[must_use]
pub struct CosseratSolution {
    /// How the solve ended.
    pub status: SolveStatus,
    /// Newton iterations over all attempts (continuation steps included).
    pub iterations: usize,
    /// Continuation steps used (0 when Newton converged directly).
    pub continuation_steps: usize,
    /// Scaled tip residual `|m(L⁺)| L / EI_min`, rad-equivalent.
    pub residual: Real,
    /// Internal force at the base (the force the robot exerts on its clamp), N, world frame.
    pub base_force: Vec3,
    /// Internal moment at the base about the base point, N m, world frame.
    pub base_moment: Vec3,
    /// The base moment of the warm start this solve began from, if any (for extrapolation
    /// along trajectories).
    pub previous_base_moment: Option<Vec3>,
    /// Tool frame (after the last connector), world frame.
    pub tip: Pose,
    /// Tip plate of every section (before its connector), world frame.
    pub tip_plates: Vec<Pose>,
    /// Tendon lengths along their spans at equilibrium, m (backbone plus offset, `∫|w_i| dσ`).
    pub tendon_lengths: Vec<Real>,
    /// RK4 steps used per section.
    pub steps: Vec<usize>,
    /// Largest curvature `|u|` per section, 1/m (per unit reference length).
    pub max_curvature: Vec<Real>,
    /// Step-doubling estimate of the tool position's integration error, m (`None` when
    /// `check_integration` is off).
    pub integration_error: Option<Real>,
    /// Grid refinement over the a-priori step rule that the integration check asked for
    /// (1 = none); inherited by warm starts.
    pub refinement: Real,
    /// `max_curvature` when the integration error was last checked.
    pub checked_curvature: Vec<Real>,
    /// Integrations of the whole robot this solve took (Newton trials, step-count changes,
    /// integration checks and continuation steps), and their RK4 steps in all: the cost.
    pub shots: usize,
    /// RK4 steps over all shots.
    pub rk_steps: usize,
    /// What the next warm start reuses (private: the Jacobian and the strain hints).
    warm_data: WarmData,
}

/// What a solution hands to the next warm start besides its public fields.
#[derive(Clone, Debug, Default, PartialEq)]
struct WarmData {
    /// `∂m(L⁺)/∂m(0)` near the solution (exact from the last Newton shot, or Broyden-updated).
    jacobian: Option<Matrix3<Real>>,
    /// Strains at every RK4 stage of the last shot, and the step counts they belong to: the
    /// next solve starts its strain solves from them.
    memory: Vec<Vector6<Real>>,
    memory_grid: Vec<usize>,
    /// The strain factors at the same stages.
    factors: Vec<crate::constitutive::Factor>,
    /// The warm start's own `memory` when it was on the same grid (else empty): with both,
    /// the next solve extrapolates the strains linearly along the trajectory.
    previous_memory: Vec<Vector6<Real>>,
    /// Base moments of this solution and the warm starts before it, latest first (at most
    /// `HISTORY`): the next warm start extrapolates them (`crate::predict`).
    history: Vec<Vec3>,
}

impl CosseratSolution {
    /// True when the solve converged.
    pub fn converged(&self) -> bool {
        self.status.is_converged()
    }

    /// Frames, internal wrenches and strains at `(section, s)` stations (reference arc
    /// length `s` within the section, m), in the order given, by re-integrating from this
    /// solution's base wrench on its step grid. Pass the robot and load case it was solved for.
    ///
    /// # Errors
    /// As [`solve_cosserat`] for the robot and loads, [`MechanicsError::WarmStart`] if the
    /// robot has a different number of sections, [`MechanicsError::Station`] for a station
    /// off the backbone.
    pub fn backbone(
        &self,
        robot: &ElasticRobot,
        loads: &LoadCase,
        stations: &[(usize, Real)],
    ) -> Result<Vec<BackbonePoint>, MechanicsError> {
        self.check_robot(robot)?;
        loads.validate(robot)?;
        for (index, &(section, s)) in stations.iter().enumerate() {
            let ok = robot
                .sections()
                .get(section)
                .is_some_and(|sec| s >= 0.0 && s <= sec.length);
            if !ok {
                return Err(MechanicsError::Station { index, section, s });
            }
        }
        let mut order: Vec<usize> = (0..stations.len()).collect();
        order.sort_by(|&a, &b| {
            stations[a]
                .0
                .cmp(&stations[b].0)
                .then(stations[a].1.total_cmp(&stations[b].1))
        });
        let requests: Vec<StationRequest> = order
            .iter()
            .map(|&i| StationRequest {
                section: stations[i].0,
                s: stations[i].1,
            })
            .collect();
        let problem = Problem::new(robot, loads);
        let mut shooter = Shooter::new(&problem, self.steps.clone(), robot.tendon_count());
        let mut recorded = Vec::with_capacity(stations.len());
        // A shot from a solution that was computed from the same numbers cannot fail; if the
        // caller passes other loads it may, and then every entry is NaN rather than a panic.
        let ok = shooter
            .shoot::<0>(&self.base_moment, &[], &[], &requests, &mut recorded)
            .is_ok();
        let mut out = vec![BackbonePoint::nan(); stations.len()];
        if ok {
            for (k, &i) in order.iter().enumerate() {
                out[i] = BackbonePoint::from_state(stations[i].0, stations[i].1, &recorded[k]);
            }
        }
        Ok(out)
    }

    /// `per_section + 1` equally spaced stations on every section (both ends), base first.
    ///
    /// # Errors
    /// As [`CosseratSolution::backbone`].
    pub fn sample(
        &self,
        robot: &ElasticRobot,
        loads: &LoadCase,
        per_section: usize,
    ) -> Result<Vec<BackbonePoint>, MechanicsError> {
        let per = per_section.max(1);
        let stations: Vec<(usize, Real)> = robot
            .sections()
            .iter()
            .enumerate()
            .flat_map(|(i, sec)| {
                // k/per·L can round above L at k = per: end exactly on the tip plate.
                (0..=per).map(move |k| {
                    (
                        i,
                        if k == per {
                            sec.length
                        } else {
                            sec.length * k as Real / per as Real
                        },
                    )
                })
            })
            .collect();
        self.backbone(robot, loads, &stations)
    }

    /// The 6 × 6 compliance of the tool frame at this equilibrium: the world-frame tip twist
    /// `(δp, δθ)` (m, rad) per unit world-frame wrench `(δF, δM)` (N, N m) added at the tool
    /// frame's origin, from the variational equations (implicit differentiation of the
    /// boundary-value problem, no finite differences).
    ///
    /// # Errors
    /// As [`CosseratSolution::backbone`]. A singular boundary-value Jacobian (a buckling
    /// point) gives infinite entries rather than an error.
    pub fn compliance(
        &self,
        robot: &ElasticRobot,
        loads: &LoadCase,
    ) -> Result<Matrix6<Real>, MechanicsError> {
        self.check_robot(robot)?;
        loads.validate(robot)?;
        let problem = Problem::new(robot, loads);
        let mut shooter = Shooter::new(&problem, self.steps.clone(), robot.tendon_count());
        let e = [Vec3::x(), Vec3::y(), Vec3::z()];
        let z = Vec3::zeros();
        let seeds_n = [e[0], e[1], e[2], z, z, z];
        let seeds_m = [z, z, z, e[0], e[1], e[2]];
        let Ok(shot) =
            shooter.shoot::<6>(&self.base_moment, &seeds_m, &seeds_n, &[], &mut Vec::new())
        else {
            return Ok(Matrix6::from_element(Real::NAN));
        };
        let mut jy = Matrix6::zeros();
        let mut jx = Matrix6::zeros();
        let rt = shot.end.r.transpose();
        for c in 0..6 {
            let col = &shot.end.cols[c];
            // Residual (n_end, m_end) = (n0 − ΣF, m_end): ∂n_end/∂n0 = I.
            let dn = if c < 3 { e[c] } else { z };
            let w = col.dr * rt;
            let dtheta = Vec3::new(
                w[(2, 1)] - w[(1, 2)],
                w[(0, 2)] - w[(2, 0)],
                w[(1, 0)] - w[(0, 1)],
            ) * 0.5;
            for r in 0..3 {
                jy[(r, c)] = dn[r];
                jy[(r + 3, c)] = col.dm[r];
                jx[(r, c)] = col.dp[r];
                jx[(r + 3, c)] = dtheta[r];
            }
        }
        Ok(match jy.try_inverse() {
            Some(inv) => jx * inv,
            None => Matrix6::from_element(Real::INFINITY),
        })
    }

    /// The tool frame's sensitivity to the tendon tensions at this equilibrium: column `i` is
    /// the world-frame tip twist `(δp, δθ)` (m/N, rad/N) per unit tension of tendon `i`, by
    /// implicit differentiation of the boundary-value problem with tension columns in the
    /// variational equations (`∂F/∂τ_i = [t_i; r_i × t_i]` in the strain equations; no finite
    /// differences). The Jacobian of inverse statics (tensions for a target under load).
    ///
    /// # Errors
    /// As [`CosseratSolution::backbone`]. A singular boundary-value Jacobian (a buckling
    /// point) gives infinite entries rather than an error.
    pub fn tension_sensitivity(
        &self,
        robot: &ElasticRobot,
        loads: &LoadCase,
    ) -> Result<DMatrix<Real>, MechanicsError> {
        self.check_robot(robot)?;
        loads.validate(robot)?;
        let nt = robot.tendon_count();
        let mut out = DMatrix::zeros(6, nt);
        let problem = Problem::new(robot, loads);
        // Nine tensions per shot beside the three base-moment columns.
        const PER_SHOT: usize = 9;
        let e = [Vec3::x(), Vec3::y(), Vec3::z()];
        let z = Vec3::zeros();
        let mut seeds_m = [z; 12];
        seeds_m[..3].copy_from_slice(&e);
        let seeds_n = [z; 12];
        for first in (0..nt).step_by(PER_SHOT) {
            let mut shooter = Shooter::new(&problem, self.steps.clone(), nt);
            shooter.tension_columns = (0..12)
                .map(|c| (c >= 3 && first + c - 3 < nt).then(|| first + c - 3))
                .collect();
            let Ok(shot) =
                shooter.shoot::<12>(&self.base_moment, &seeds_m, &seeds_n, &[], &mut Vec::new())
            else {
                out.fill(Real::NAN);
                return Ok(out);
            };
            let cols = &shot.end.cols;
            let jy = Matrix3::from_columns(&[cols[0].dm, cols[1].dm, cols[2].dm]);
            let Some(jy_inv) = jy.try_inverse() else {
                out.fill(Real::INFINITY);
                return Ok(out);
            };
            let rt = shot.end.r.transpose();
            let twist = |c: &crate::shoot::Col| {
                let w = c.dr * rt;
                (
                    c.dp,
                    Vec3::new(
                        w[(2, 1)] - w[(1, 2)],
                        w[(0, 2)] - w[(2, 0)],
                        w[(1, 0)] - w[(0, 1)],
                    ) * 0.5,
                )
            };
            let base: Vec<(Vec3, Vec3)> = cols[..3].iter().map(twist).collect();
            for (k, col) in cols[3..].iter().enumerate() {
                let i = first + k;
                if i >= nt {
                    break;
                }
                // dy/dτ = −J_y⁻¹ ∂m/∂τ; tip = ∂X/∂y dy/dτ + ∂X/∂τ.
                let dy = -(jy_inv * col.dm);
                let (mut dp, mut dth) = twist(col);
                for (j, (bp, bt)) in base.iter().enumerate() {
                    dp += bp * dy[j];
                    dth += bt * dy[j];
                }
                for r in 0..3 {
                    out[(r, i)] = dp[r];
                    out[(r + 3, i)] = dth[r];
                }
            }
        }
        Ok(out)
    }

    /// One constant-curvature arc per section fitted to this shape: the arc from each
    /// section's base frame through its tip-plate *position* (exact for a constant-curvature
    /// shape; for others, the chord-matching arc). Lengths are actual, not reference, arc
    /// lengths. This is the `config` of `cctk statics`.
    pub fn fit_arcs(&self, robot: &ElasticRobot) -> Vec<cc_kinematics::ArcParams> {
        let mut base = *robot.base();
        let mut out = Vec::with_capacity(self.tip_plates.len());
        for (plate, sec) in self.tip_plates.iter().zip(robot.sections()) {
            let local = base.inverse() * plate.translation.vector;
            out.push(arc_through(&Vec3::new(local.x, local.y, local.z)));
            base = plate * sec.connector;
        }
        out
    }

    fn check_robot(&self, robot: &ElasticRobot) -> Result<(), MechanicsError> {
        if self.steps.len() != robot.section_count() {
            return Err(MechanicsError::WarmStart {
                expected: robot.section_count(),
                got: self.steps.len(),
            });
        }
        Ok(())
    }
}

/// The circular arc from the origin, tangent to `+z`, through `p` (m): `φ = atan2(y, x)`,
/// `θ = 2 atan2(|p_xy|, p_z)`, `s = |p| (θ/2) / sin(θ/2)`.
pub(crate) fn arc_through(p: &Vec3) -> cc_kinematics::ArcParams {
    let rho = p.x.hypot(p.y);
    let half = rho.atan2(p.z);
    let theta = 2.0 * half;
    let s = p.norm() / cc_kinematics::math::sinc(half);
    let phi = if rho == 0.0 { 0.0 } else { p.y.atan2(p.x) };
    cc_kinematics::ArcParams::from_bend_angle(s, theta, phi)
}

/// The state of the backbone at one station.
///
/// Frames: world, except the strains (body frame). `force` and `moment` are the *total*
/// internal wrench across the cross-section (backbone plus severed tendons), on the proximal
/// side of any point load at the station: what the distal part exerts on the proximal part.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BackbonePoint {
    /// Section index.
    pub section: usize,
    /// Reference arc length within the section, m.
    pub s: Real,
    /// Backbone frame (`z` along the tangent), world frame; the rotation is orthonormalised.
    pub pose: Pose,
    /// Total internal force, N, world frame.
    pub force: Vec3,
    /// Total internal moment about the backbone point, N m, world frame.
    pub moment: Vec3,
    /// Shear/extension strain `v` (body frame; `(0, 0, 1)` unstrained).
    pub strain: Vec3,
    /// Curvature/twist `u` (body frame, 1/m of reference length).
    pub curvature: Vec3,
}

impl BackbonePoint {
    fn nan() -> Self {
        let n = Vec3::repeat(Real::NAN);
        Self {
            section: 0,
            s: Real::NAN,
            pose: Pose::from_parts(n.into(), Rotation3::identity()),
            force: n,
            moment: n,
            strain: n,
            curvature: n,
        }
    }

    fn from_state(section: usize, s: Real, st: &StationState) -> Self {
        Self {
            section,
            s,
            pose: Pose::from_parts(st.p.into(), orthonormal(&st.r)),
            force: st.n,
            moment: st.m,
            strain: Vec3::new(st.z[0], st.z[1], st.z[2]),
            curvature: Vec3::new(st.z[3], st.z[4], st.z[5]),
        }
    }

    /// Position, m.
    pub fn position(&self) -> Vec3 {
        self.pose.translation.vector
    }
}

/// The nearest rotation to an almost-orthonormal matrix (RK4 drifts by its truncation error):
/// Björck's iteration `R ← R (3I − RᵀR) / 2`, which converges quadratically to the polar
/// factor; three passes take a drift of 1e-4 to rounding.
pub(crate) fn orthonormal(r: &Matrix3<Real>) -> Rotation3<Real> {
    let mut m = *r;
    for _ in 0..3 {
        m = m * (Matrix3::identity() * 3.0 - m.transpose() * m) * 0.5;
    }
    Rotation3::from_matrix_unchecked(m)
}

/// Solves the Cosserat model for a robot under a load case.
///
/// `warm` is a previous solution of the same robot (its base moment and step counts start the
/// iteration): pass the last step's solution along a trajectory. Without it (a cold solve
/// from straight) the start is the moment of the external loads about the base with the lever
/// arms of the tendon-only shape, and heavily loaded cases (load parameter above 2, see the
/// module docs) follow the load path from the unloaded rod by continuation, so that the
/// equilibrium returned is the one the rod reaches as its loads grow.
///
/// # Errors
/// Only for input the caller must fix: the load case ([`LoadCase::validate`]), the settings
/// ([`CosseratSettings::validate`]) or a warm start of another robot
/// ([`MechanicsError::WarmStart`]). Non-convergence is a [`SolveStatus`].
///
/// # Example
/// ```
/// use cc_mechanics::{CosseratSettings, ElasticRobot, LoadCase, solve_cosserat};
///
/// let robot = ElasticRobot::tdcr_benchmark();
/// let loads = LoadCase::tensions(&[3.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
/// let sol = solve_cosserat(&robot, &loads, &CosseratSettings::default(), None)?;
/// assert!(sol.converged());
/// // Tendon 1 (at 90°) bends the robot toward +y.
/// assert!(sol.tip.translation.vector.y > 0.05);
/// # Ok::<(), cc_mechanics::MechanicsError>(())
/// ```
pub fn solve_cosserat(
    robot: &ElasticRobot,
    loads: &LoadCase,
    settings: &CosseratSettings,
    warm: Option<&CosseratSolution>,
) -> Result<CosseratSolution, MechanicsError> {
    settings.validate()?;
    loads.validate(robot)?;
    if let Some(w) = warm {
        w.check_robot(robot)?;
    }
    let problem = Problem::new(robot, loads);
    let n_sec = robot.section_count();
    let steps = match (settings.fixed_steps, warm) {
        (Some(n), _) => vec![n; n_sec],
        (None, Some(w)) => w.steps.clone(),
        (None, None) => vec![settings.min_steps; n_sec],
    };
    let mut shooter = Shooter::new(&problem, steps, robot.tendon_count());
    shooter.refinement = warm.map_or(1.0, |w| w.refinement.max(1.0));
    shooter.record_lengths = true;
    shooter.record_plates = true;
    shooter.exact_columns = false;
    let (compressive, alpha) = load_parameters(robot, &problem);
    let direct = warm.is_some() || (compressive <= DIRECT_COMPRESSIVE && alpha <= DIRECT_TOTAL);
    let mut outcome = match warm {
        Some(w) => warm_attempt(&mut shooter, w, settings),
        None if direct => {
            let (y0, curvature) = predictor(robot, loads, &problem, settings);
            shooter.shots += 1;
            // Start on the grid the tendon-only shape asks for (saves re-shoots).
            for (i, sec) in robot.sections().iter().enumerate() {
                shooter.steps[i] = step_rule(sec.length * curvature[i], settings);
            }
            newton(&mut shooter, y0, settings)
        }
        None => Outcome {
            status: SolveStatus::IterationLimit,
            y: Vec3::zeros(),
            residual: Real::INFINITY,
            iterations: 0,
            shot: None,
            last_is_best: false,
            jacobian: None,
        },
    };
    let mut iterations = outcome.iterations;
    let mut continuation_steps = 0;
    let mut extra = (0, 0);
    if !outcome.status.is_converged() && (settings.continuation || !direct) {
        let (c, its, k) = continuation(robot, loads, settings, &mut shooter, alpha, &mut extra);
        iterations += its;
        continuation_steps = k;
        if c.residual < outcome.residual || c.status.is_converged() {
            outcome = c;
        }
    }
    let (integration_error, checked_curvature) = integration_check(
        robot,
        settings,
        warm,
        &mut shooter,
        &mut outcome,
        &mut iterations,
        &mut extra,
    );
    // Recordings of the best iterate (the last shot is the best one when converged).
    let mut shot = outcome.shot;
    if !outcome.last_is_best
        && let Ok(s) = shooter.shoot::<0>(&outcome.y, &[], &[], &[], &mut Vec::new())
    {
        shot = Some(s);
    }
    let tip = match &shot {
        Some(s) => Pose::from_parts(s.end.p.into(), orthonormal(&s.end.r)),
        None => Pose::from_parts(Vec3::repeat(Real::NAN).into(), Rotation3::identity()),
    };
    Ok(CosseratSolution {
        status: outcome.status,
        iterations,
        continuation_steps,
        residual: outcome.residual,
        base_force: problem.total_force,
        base_moment: outcome.y,
        previous_base_moment: warm.map(|w| w.base_moment),
        tip,
        tip_plates: shooter.plates.clone(),
        tendon_lengths: shooter.lengths.clone(),
        steps: shooter.steps.clone(),
        max_curvature: shooter.max_u.clone(),
        integration_error,
        refinement: shooter.refinement,
        checked_curvature,
        shots: shooter.shots + extra.0,
        rk_steps: shooter.rk_steps + extra.1,
        warm_data: warm_data(warm, shooter, outcome.y, outcome.jacobian),
    })
}

/// The warm path of [`solve_cosserat`]: the previous solution's strains, factors and
/// Jacobian seed the shooter; Broyden's method from the predicted base moment, else Newton's
/// from it, else Newton's from the previous base moment itself.
fn warm_attempt(
    shooter: &mut Shooter<'_>,
    w: &CosseratSolution,
    settings: &CosseratSettings,
) -> Outcome {
    let y0 = if settings.extrapolate_warm_start && !w.warm_data.history.is_empty() {
        let h: Vec<&[Real]> = w.warm_data.history.iter().map(|v| v.as_slice()).collect();
        predict(&h).map_or(w.base_moment, |v| Vec3::from_column_slice(&v))
    } else {
        w.base_moment
    };
    let wd = &w.warm_data;
    shooter.memory = if wd.previous_memory.len() == wd.memory.len() {
        wd.memory
            .iter()
            .zip(&wd.previous_memory)
            .map(|(a, b)| a * 2.0 - b)
            .collect()
    } else {
        wd.memory.clone()
    };
    shooter.memory_grid.clone_from(&wd.memory_grid);
    shooter.factors.clone_from(&wd.factors);
    if let Some(o) = wd.jacobian.and_then(|j| broyden(shooter, y0, j, settings)) {
        return o;
    }
    let o = newton(shooter, y0, settings);
    if o.status.is_converged() || y0 == w.base_moment {
        o
    } else {
        newton(shooter, w.base_moment, settings)
    }
}

/// The integration check of [`solve_cosserat`]: refine the grid until step doubling agrees
/// to the tolerance (re-solving on every refined grid), or inherit the warm start's estimate
/// when its curvature has moved by less than 10 %. Returns the estimate and the curvature it
/// was made at; updates the outcome, the iteration count and the extra cost.
#[allow(clippy::too_many_arguments)]
fn integration_check(
    robot: &ElasticRobot,
    settings: &CosseratSettings,
    warm: Option<&CosseratSolution>,
    shooter: &mut Shooter<'_>,
    outcome: &mut Outcome,
    iterations: &mut usize,
    extra: &mut (usize, usize),
) -> (Option<Real>, Vec<Real>) {
    let problem = shooter.problem;
    let n_sec = robot.section_count();
    let tol_abs = settings.integration_tolerance * robot.length();
    if !(settings.check_integration && outcome.status.is_converged()) {
        return (None, Vec::new());
    }
    let moved = |w: &CosseratSolution| {
        w.integration_error.is_none()
            || w.checked_curvature.len() != n_sec
            || shooter
                .max_u
                .iter()
                .zip(&w.checked_curvature)
                .zip(robot.sections())
                .any(|((u, c), sec)| (u - c).abs() > 0.1 * c.max(1.0 / sec.length))
    };
    if let Some(w) = warm
        && !moved(w)
        && settings.fixed_steps.is_none()
    {
        return (w.integration_error, w.checked_curvature.clone());
    }
    let mut integration_error = None;
    for _ in 0..6 {
        let tip_now = outcome.shot.as_ref().map(|s| s.end.p);
        let e = estimate_error(
            problem,
            &shooter.steps,
            &outcome.y,
            robot.tendon_count(),
            tip_now,
            extra,
        );
        integration_error = Some(e);
        if e <= tol_abs || settings.fixed_steps.is_some() || !e.is_finite() {
            break;
        }
        // RK4: the error falls as N⁻⁴; aim 20 % below the tolerance.
        let factor = ((e / tol_abs).powf(0.25) * 1.2).max(1.25);
        shooter.refinement *= factor;
        for n in shooter.steps.iter_mut() {
            *n = ((*n as Real * factor).ceil() as usize).min(settings.max_steps);
        }
        let o = newton(shooter, outcome.y, settings);
        *iterations += o.iterations;
        if !o.status.is_converged() {
            break;
        }
        *outcome = o;
    }
    // Comfortably inside the tolerance: let later (warm) solves use a coarser grid, aiming at
    // a third of it (RK4: error ∝ N⁻⁴).
    if let Some(e) = integration_error
        && e < 0.1 * tol_abs
        && shooter.refinement > 1.0
    {
        let f = (e.max(1e-300) / (0.3 * tol_abs)).powf(0.25);
        shooter.refinement = (shooter.refinement * f).max(1.0);
    }
    (integration_error, shooter.max_u.clone())
}

/// What the solution hands to the next warm start (see [`WarmData`]).
fn warm_data(
    warm: Option<&CosseratSolution>,
    shooter: Shooter<'_>,
    y: Vec3,
    jacobian: Option<Matrix3<Real>>,
) -> WarmData {
    let previous_memory = match warm {
        Some(w)
            if w.warm_data.memory_grid == shooter.memory_grid
                && w.warm_data.memory.len() == shooter.memory.len() =>
        {
            w.warm_data.memory.clone()
        }
        _ => Vec::new(),
    };
    let mut history = Vec::with_capacity(HISTORY);
    history.push(y);
    if let Some(w) = warm {
        history.extend(w.warm_data.history.iter().take(HISTORY - 1));
    }
    WarmData {
        jacobian,
        previous_memory,
        memory: shooter.memory,
        memory_grid: shooter.memory_grid,
        factors: shooter.factors,
        history,
    }
}

/// `steps × refinement`, within the settings' bounds.
fn refined(steps: usize, refinement: Real, settings: &CosseratSettings) -> usize {
    ((steps as Real * refinement).ceil() as usize).clamp(settings.min_steps, settings.max_steps)
}

/// RK4 steps for a section of bending angle `theta` (see the module docs).
pub(crate) fn step_rule(theta: Real, settings: &CosseratSettings) -> usize {
    if let Some(n) = settings.fixed_steps {
        return n;
    }
    let theta = if theta.is_finite() { theta.abs() } else { 0.0 };
    let n = theta.powf(1.25) / (240.0 * settings.integration_tolerance).powf(0.25);
    (n.ceil() as usize).clamp(settings.min_steps, settings.max_steps)
}

/// Cold solves go straight to Newton when the compressive part of the load parameter is below
/// this (see [`load_parameters`]): a cantilever under a dead axial tip load `P` buckles at
/// `P L² / EI = π²/4 ≈ 2.47` (Euler), above which it has several equilibria.
const DIRECT_COMPRESSIVE: Real = 2.0;

/// ... and when the whole load parameter is below this: lateral dead loads keep the
/// fundamental (loop-free) equilibrium that Newton finds from the predictor up to large
/// loads, but the loops that other equilibria need become reachable beyond a few units.
const DIRECT_TOTAL: Real = 6.0;

/// `(compressive, total)` load parameters: `Σ |F| s² / EI + Σ |M| s / EI + |ρ g| L³ / (3 EI)`
/// over the external loads, `s` the reference arc length of each load from the base, and the
/// same sum over the force components pushing back along the unloaded robot axis (the base
/// frame's `z`). Tendon tensions do not count: they cannot buckle a continuously routed rod.
fn load_parameters(robot: &ElasticRobot, problem: &Problem) -> (Real, Real) {
    let axis = problem.base.rotation.matrix().column(2).into_owned();
    let part = |f: &Vec3, m: &Vec3, s: Real| {
        (
            (-f.dot(&axis)).max(0.0) * s * s,
            f.norm() * s * s + m.norm() * s,
        )
    };
    let (mut comp, mut total) = (0.0, 0.0);
    for (i, sec) in problem.sections.iter().enumerate() {
        let start = robot.section_start(i).unwrap_or(0.0);
        for j in &sec.jumps {
            let (c, t) = part(&j.force, &j.moment, start + j.s);
            comp += c;
            total += t;
        }
        let end = start + sec.length;
        let w = sec.weight_density;
        // ∫ ρg σ² dσ over the section.
        let k = (end.powi(3) - start.powi(3)) / 3.0;
        total += w.norm() * k;
        comp += (-w.dot(&axis)).max(0.0) * k;
    }
    for j in &problem.tip_jumps {
        let (c, t) = part(&j.force, &j.moment, problem.length);
        comp += c;
        total += t;
    }
    (comp / problem.bending_min, total / problem.bending_min)
}

/// The cold start: the moment about the base of every external load, with the lever arms of
/// the shape the tendons alone give (exact when there are no external loads, and the
/// linearisation's starting point otherwise). One shot, no variational columns.
fn predictor(
    robot: &ElasticRobot,
    loads: &LoadCase,
    problem: &Problem,
    settings: &CosseratSettings,
) -> (Vec3, Vec<Real>) {
    let tendon_only = LoadCase::tensions(&loads.tensions);
    let pt = Problem::new(robot, &tendon_only);
    // Gauss–Legendre 3-point nodes for each section's weight.
    let gauss = [
        (0.5 - 0.5 * (0.6_f64).sqrt(), 5.0 / 18.0),
        (0.5, 8.0 / 18.0),
        (0.5 + 0.5 * (0.6_f64).sqrt(), 5.0 / 18.0),
    ];
    let mut requests = Vec::new();
    for (i, sec) in problem.sections.iter().enumerate() {
        let mut ss: Vec<Real> = sec.jumps.iter().map(|j| j.s).collect();
        ss.extend(gauss.iter().map(|g| g.0 * sec.length));
        ss.sort_by(Real::total_cmp);
        requests.extend(ss.into_iter().map(|s| StationRequest { section: i, s }));
    }
    let steps =
        vec![settings.fixed_steps.unwrap_or(settings.min_steps).max(8); robot.section_count()];
    let mut sh = Shooter::new(&pt, steps, robot.tendon_count());
    let mut states = Vec::with_capacity(requests.len());
    let Ok(shot) = sh.shoot::<0>(&Vec3::zeros(), &[], &[], &requests, &mut states) else {
        return (Vec3::zeros(), vec![0.0; robot.section_count()]);
    };
    let p0 = problem.base.translation.vector;
    let at = |section: usize, s: Real| {
        requests
            .iter()
            .position(|r| r.section == section && r.s == s)
            .map(|k| &states[k])
    };
    let mut m = Vec3::zeros();
    for (i, sec) in problem.sections.iter().enumerate() {
        for j in &sec.jumps {
            if let Some(st) = at(i, j.s) {
                let x = st.p + st.r * j.offset;
                m += (x - p0).cross(&j.force) + j.moment;
            }
        }
        for g in gauss {
            if let Some(st) = at(i, g.0 * sec.length) {
                m += (st.p - p0).cross(&(sec.weight_density * sec.length * g.1));
            }
        }
    }
    for j in &problem.tip_jumps {
        let x = shot.end.p + shot.end.r * j.offset;
        m += (x - p0).cross(&j.force) + j.moment;
    }
    (m, sh.max_u.clone())
}

/// Residual and Jacobian of the shooting problem at a given base moment: the raw map Newton
/// iterates on, for tests and for callers who drive their own solver.
#[derive(Clone, Debug, PartialEq)]
pub struct ShootingResidual {
    /// Tip moment residual `m(L⁺)`, N m, world frame.
    pub residual: Vec3,
    /// `∂m(L⁺)/∂m(0)` from the variational equations.
    pub jacobian: Matrix3<Real>,
    /// Tool frame of this shot.
    pub tip: Pose,
    /// Tool-frame position derivatives `∂p_tip/∂m(0)`, m/(N m).
    pub tip_jacobian: Matrix3<Real>,
}

/// Shoots once from base moment `base_moment` (N m, world) with `steps` RK4 steps per
/// section and returns the residual and its exact Jacobian (see [`ShootingResidual`]).
///
/// # Errors
/// As [`solve_cosserat`]; [`MechanicsError::WarmStart`] if `steps` has the wrong length.
pub fn shooting_residual(
    robot: &ElasticRobot,
    loads: &LoadCase,
    steps: &[usize],
    base_moment: &Vec3,
) -> Result<Option<ShootingResidual>, MechanicsError> {
    loads.validate(robot)?;
    if steps.len() != robot.section_count() {
        return Err(MechanicsError::WarmStart {
            expected: robot.section_count(),
            got: steps.len(),
        });
    }
    let problem = Problem::new(robot, loads);
    let mut shooter = Shooter::new(&problem, steps.to_vec(), robot.tendon_count());
    Ok(
        shot3(&mut shooter, base_moment).map(|(r, j, s)| ShootingResidual {
            residual: r,
            jacobian: j,
            tip: Pose::from_parts(s.end.p.into(), Rotation3::from_matrix_unchecked(s.end.r)),
            tip_jacobian: Matrix3::from_columns(&[
                s.end.cols[0].dp,
                s.end.cols[1].dp,
                s.end.cols[2].dp,
            ]),
        }),
    )
}
