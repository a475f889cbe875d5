//! Damped least squares with the variable damping of eq. 3.5.
//!
//! Each iteration computes the weighted pose error `e` and Jacobian `J` (6 × 3n, or 3 × 3n
//! for position-only targets) in the chosen [`Space`], the smallest singular value `σ_min` of
//! `J`, the damping
//!
//! ```text
//! λ² = 0                              if σ_min > ε
//! λ² = (1 − (σ_min / ε)²) λ_max²      otherwise          (eq. 3.5)
//! ```
//!
//! and the update `Δq = Jᵀ (J Jᵀ + λ² I)⁻¹ e` (eq. 3.6). Away from singularities this is the
//! minimum-norm Gauss–Newton step, which converges quadratically: no gain to tune.
//!
//! Where this departs from the dissertation: the damping fades with the error,
//! `λ² · min(1, |e|² / e_λ²)` ([`DlsSettings::damping_error_scale`], `e_λ` = 1 cm of weighted
//! error by default). Eq. 3.5 damps by `σ_min` alone, so a target whose solutions lie near a
//! singular configuration (a planar S of the default arm, the two outer sections bent alike
//! and the middle one against them: `σ_min` about 0.005, inside the singular region `ε` =
//! 0.01, so `λ²` ≈ 0.0018 ≫ `σ_min²`) is approached at a few per cent of the error per
//! iteration: the damped step shrinks the one direction the error lies in.
//! Measured on the default arm, 1000 random full poses per target set, cold: with eq. 3.5
//! alone two of eight sets of 1000 had a target that ran through every restart (780
//! iterations, ending at the iteration limit within 1e-7 m but not 1e-6 rad); with the fade
//! the slowest target of the eight sets took 41 iterations. Near a solution `|e|²` damping
//! is the Levenberg–Marquardt choice of Yamashita and Fukushima (2001), which converges
//! quadratically even to singular solutions; far from one (`|e| ≥ e_λ`) eq. 3.5 acts as
//! printed, and keeps large steps near singularities bounded.
//!
//! `σ_min` comes from a few steps of inverse iteration on the Cholesky factor of `J Jᵀ`
//! (6 × 6), which is all eq. 3.5 needs and much cheaper than an SVD; a failed factorisation
//! means `σ_min ≈ 0`. Steps are limited (per-variable caps, uniform scaling so the direction is
//! kept) and followed by a backtracking check that the weighted error decreased; iterates are
//! projected onto the limits ([`crate::project_to_limits`]). In tendon space the iterate is the
//! tendon vector, mapped to arc parameters by the exact closed-form inverse; a step the
//! routing model cannot realise is halved.
//!
//! Where the first attempt starts is [`DlsSettings::seeding`]: by default
//! ([`Seeding::Nearest`]) at the nearest entry of the robot's [`SeedTable`] unless the
//! caller's `initial` configuration is already nearer the target (a warm start). When an
//! attempt stalls or exhausts its iterations, the solver restarts from the next table
//! entries, then from a fixed, deterministic set of bent seed configurations ([`seed`]), and
//! keeps the best iterate over all attempts; [`IkSolution::restarts`] counts every attempt
//! after the first.

use crate::error::IkError;
use crate::problem::{
    IkSolution, IkStatus, IkTarget, Space, Tolerances, Weights, cap_step, check_initial,
    pose_error, project_to_limits, solution, step_config,
};
use crate::seeds::{NEIGHBOURS, SeedTable, Seeding};
use cc_kinematics::nalgebra::{
    DVector, Matrix3, Matrix6, Matrix6xX, SMatrix, SVector, Vector3, Vector6,
};
use cc_kinematics::param::positive;
use cc_kinematics::{Coordinates, ExpCoords, Expansion, Real, Robot};
use serde::{Deserialize, Serialize};

/// Settings of [`solve_dls`]. `Default` converges on every preset without tuning.
///
/// Missing fields of a serialized value take their defaults (`#[serde(default)]`);
/// [`DlsSettings::validate`] says which field is out of its domain.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct DlsSettings {
    /// Iteration variables (default: [`Space::Tendon`], the dissertation's choice).
    pub space: Space,
    /// `ε_λ` of eq. 3.5: the size of the singular region, in units of `σ` (the weighted
    /// Jacobian's singular values; m/m in tendon space) (default: `0.01`).
    pub singular_region: Real,
    /// `λ_max` of eq. 3.5: the damping at an exact singularity, same units as `σ`
    /// (default: `0.05`).
    pub damping_max: Real,
    /// `e_λ`: below this weighted pose error (m, orientation counted at the weights'
    /// ratio) the damping of eq. 3.5 fades as `|e|² / e_λ²` (default: `0.01`). See the
    /// [module docs](self); a tiny value (`1e-30`) gives eq. 3.5 unchanged.
    pub damping_error_scale: Real,
    /// Iterations per attempt, at least 1 (default: `60`).
    pub max_iterations: usize,
    /// Restarts after a failed attempt, from the next seed-table entries (with
    /// [`Seeding::Nearest`]) and then the seed configurations of [`seed`] (default: `16`).
    pub restarts: usize,
    /// Where the first attempt starts, and which starts the restarts take first (default:
    /// [`Seeding::Nearest`]).
    pub seeding: Seeding,
    /// Iterations of an attempt that starts at a seed-table entry, at least 1; at most
    /// `max_iterations` are used (default: `12`). From an entry the pose is within the
    /// table's spacing and Gauss–Newton converges in 3–5 iterations on the default arm (99 %
    /// of first attempts within 9, `cold_start` of `cc_toolkit::reproduce::ik`); an attempt
    /// that takes longer is crawling along a limit, and the next entry is cheaper.
    pub seed_iterations: usize,
    /// Convergence tolerances (default: [`Tolerances::default`], 1e-7 m and 1e-6 rad).
    pub tolerances: Tolerances,
    /// Error weights (default: [`Weights::default`], 1 per m and 0.1 per rad).
    pub weights: Weights,
    /// Largest change of one length variable per iteration (tendon length or `s`), m
    /// (default: `0.02`).
    pub max_length_step: Real,
    /// Largest change of `u` or `v` per iteration (arc space), rad (default: `0.4`).
    pub max_angle_step: Real,
}

impl Default for DlsSettings {
    fn default() -> Self {
        Self {
            space: Space::Tendon,
            singular_region: 0.01,
            damping_max: 0.05,
            damping_error_scale: 0.01,
            max_iterations: 60,
            restarts: 16,
            seeding: Seeding::Nearest,
            seed_iterations: 12,
            tolerances: Tolerances::default(),
            weights: Weights::default(),
            max_length_step: 0.02,
            max_angle_step: 0.4,
        }
    }
}

impl DlsSettings {
    /// The same settings iterating in arc (exponential-coordinate) space.
    pub fn arc_space() -> Self {
        Self {
            space: Space::Arc,
            ..Self::default()
        }
    }

    /// Checks every field: the real-valued ones positive and finite, `max_iterations ≥ 1`,
    /// `seed_iterations ≥ 1`.
    ///
    /// # Errors
    /// [`IkError::Setting`] naming the first field out of its domain.
    ///
    /// # Example
    /// ```
    /// use cc_ik::{DlsSettings, IkError};
    /// assert!(DlsSettings::default().validate().is_ok());
    /// let bad = DlsSettings { damping_max: f64::NAN, ..DlsSettings::default() };
    /// assert!(matches!(bad.validate(), Err(IkError::Setting { name: "damping_max", .. })));
    /// ```
    pub fn validate(&self) -> Result<(), IkError> {
        ReachSettings::from(*self).check(&PLAIN_NAMES)?;
        self.tolerances.validate()?;
        self.weights.validate()
    }
}

/// The iteration settings of damped least squares: everything of [`DlsSettings`] except the
/// tolerances and weights, which a caller that runs DLS as one phase of a larger solve (the
/// reach phase of [`crate::solve_constrained`]) sets from its own.
///
/// Every field means what the [`DlsSettings`] field of the same name means and has the same
/// default (`ReachSettings::default()` is `DlsSettings::default()` without tolerances and
/// weights).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ReachSettings {
    /// Iteration variables (default: [`Space::Tendon`]).
    pub space: Space,
    /// `ε_λ` of eq. 3.5 (default: `0.01`).
    pub singular_region: Real,
    /// `λ_max` of eq. 3.5 (default: `0.05`).
    pub damping_max: Real,
    /// `e_λ`, where the damping starts to fade (default: `0.01`).
    pub damping_error_scale: Real,
    /// Iterations per attempt, at least 1 (default: `60`).
    pub max_iterations: usize,
    /// Restarts after a failed attempt (default: `16`).
    pub restarts: usize,
    /// Where the first attempt starts (default: [`Seeding::Nearest`]).
    pub seeding: Seeding,
    /// Iterations of an attempt from a seed-table entry, at least 1 (default: `12`).
    pub seed_iterations: usize,
    /// Largest change of one length variable per iteration, m (default: `0.02`).
    pub max_length_step: Real,
    /// Largest change of `u` or `v` per iteration, rad (default: `0.4`).
    pub max_angle_step: Real,
}

impl Default for ReachSettings {
    fn default() -> Self {
        DlsSettings::default().into()
    }
}

impl From<DlsSettings> for ReachSettings {
    /// The iteration settings of `s` (its tolerances and weights are dropped).
    fn from(s: DlsSettings) -> Self {
        Self {
            space: s.space,
            singular_region: s.singular_region,
            damping_max: s.damping_max,
            damping_error_scale: s.damping_error_scale,
            max_iterations: s.max_iterations,
            restarts: s.restarts,
            seeding: s.seeding,
            seed_iterations: s.seed_iterations,
            max_length_step: s.max_length_step,
            max_angle_step: s.max_angle_step,
        }
    }
}

/// Field names in errors: a field of [`DlsSettings`], or of the `reach` field of
/// [`crate::SqpSettings`].
struct FieldNames {
    singular_region: &'static str,
    seed_iterations: &'static str,
    damping_max: &'static str,
    damping_error_scale: &'static str,
    max_iterations: &'static str,
    max_length_step: &'static str,
    max_angle_step: &'static str,
}

const PLAIN_NAMES: FieldNames = FieldNames {
    singular_region: "singular_region",
    seed_iterations: "seed_iterations",
    damping_max: "damping_max",
    damping_error_scale: "damping_error_scale",
    max_iterations: "max_iterations",
    max_length_step: "max_length_step",
    max_angle_step: "max_angle_step",
};

const REACH_NAMES: FieldNames = FieldNames {
    singular_region: "reach.singular_region",
    seed_iterations: "reach.seed_iterations",
    damping_max: "reach.damping_max",
    damping_error_scale: "reach.damping_error_scale",
    max_iterations: "reach.max_iterations",
    max_length_step: "reach.max_length_step",
    max_angle_step: "reach.max_angle_step",
};

impl ReachSettings {
    /// The damped least squares of these iteration settings with the given tolerances and
    /// weights.
    pub fn dls(&self, tolerances: Tolerances, weights: Weights) -> DlsSettings {
        DlsSettings {
            space: self.space,
            singular_region: self.singular_region,
            damping_max: self.damping_max,
            damping_error_scale: self.damping_error_scale,
            max_iterations: self.max_iterations,
            restarts: self.restarts,
            seeding: self.seeding,
            seed_iterations: self.seed_iterations,
            tolerances,
            weights,
            max_length_step: self.max_length_step,
            max_angle_step: self.max_angle_step,
        }
    }

    /// Checks every field as [`DlsSettings::validate`] does; errors name the field as
    /// `reach.<field>`, its path in [`crate::SqpSettings`].
    ///
    /// # Errors
    /// [`IkError::Setting`] naming the first field out of its domain.
    pub fn validate(&self) -> Result<(), IkError> {
        self.check(&REACH_NAMES)
    }

    fn check(&self, names: &FieldNames) -> Result<(), IkError> {
        positive(names.singular_region, self.singular_region)?;
        positive(names.damping_max, self.damping_max)?;
        positive(names.damping_error_scale, self.damping_error_scale)?;
        positive(names.max_length_step, self.max_length_step)?;
        positive(names.max_angle_step, self.max_angle_step)?;
        at_least_one(names.max_iterations, self.max_iterations)?;
        at_least_one(names.seed_iterations, self.seed_iterations)
    }
}

/// `Ok` for a count of at least 1.
pub(crate) fn at_least_one(name: &'static str, n: usize) -> Result<(), IkError> {
    if n == 0 {
        return Err(IkError::Setting {
            name,
            value: 0.0,
            reason: "must be at least 1",
        });
    }
    Ok(())
}

/// Deterministic seed configurations for restarts: seed 0 is the caller's start; seed `k ≥ 1`
/// has every section at a length and bend spread over the workspace, in directions spaced by
/// the golden angle.
pub fn seed(robot: &Robot, k: usize, start: &[ExpCoords]) -> Vec<ExpCoords> {
    if k == 0 {
        return start.to_vec();
    }
    let golden = 2.399_963_229_728_653;
    robot
        .sections()
        .iter()
        .enumerate()
        .map(|(i, sec)| {
            let f = [0.5, 0.25, 0.75][(k + i) % 3];
            let s = sec.length_min + f * (sec.length_max - sec.length_min);
            let theta =
                0.5 * sec.bend_limit_at(s) * if (k + i).is_multiple_of(2) { 1.0 } else { 0.5 };
            let phi = golden * (k * 3 + i) as Real;
            ExpCoords::new(s, theta * phi.cos(), theta * phi.sin())
        })
        .collect()
}

/// Reusable buffers of one solve.
struct Work {
    jac: Matrix6xX<Real>,
    /// Per section: the metric-inverse block `P_i` (3 × 3) of the current step.
    blocks: Vec<Matrix3<Real>>,
    /// `J P`, 6 × 3n.
    jp: Matrix6xX<Real>,
}

/// Which limits are held fixed in the current step of one section.
#[derive(Clone, Copy, Default)]
struct Held {
    length: bool,
    bend: bool,
}

/// `P_i = N (Nᵀ M N)⁻¹ Nᵀ` for the section's metric `M` and the null space `N` of its held
/// limits: the step metric restricted to directions that keep held limits fixed.
fn metric_block(robot: &Robot, i: usize, e: &ExpCoords, space: Space, held: Held) -> Matrix3<Real> {
    let sec = &robot.sections()[i];
    let m = match space {
        Space::Tendon => match robot.tendon_map(i) {
            Some(map) => {
                let l = map.length_jacobian(e);
                l.transpose() * l
            }
            None => Matrix3::identity(),
        },
        // Scale u, v by the tendon radius so that a unit of every variable moves a tendon
        // by about a metre: the arc-space step is then comparable to the tendon-space one.
        Space::Arc => {
            let r2 = sec.tendon_radius * sec.tendon_radius;
            Matrix3::from_diagonal(&Vector3::new(1.0, r2, r2))
        }
    };
    let theta = e.bend_angle();
    let radial_free = !held.bend || theta == 0.0;
    let mut cols: Vec<Vector3<Real>> = Vec::with_capacity(3);
    if !held.length {
        cols.push(Vector3::x());
    }
    if radial_free {
        cols.push(Vector3::y());
        cols.push(Vector3::z());
    } else {
        cols.push(Vector3::new(0.0, -e.v / theta, e.u / theta));
    }
    if cols.len() == 3 {
        return m.try_inverse().unwrap_or_else(Matrix3::identity);
    }
    let n = cc_kinematics::nalgebra::Matrix3xX::from_columns(&cols);
    let g = n.transpose() * m * &n;
    match g.try_inverse() {
        Some(gi) => &n * gi * n.transpose(),
        None => Matrix3::zeros(),
    }
}

/// Limits that the unconstrained step would push further out of, for sections already on them.
fn newly_held(robot: &Robot, q: &[ExpCoords], dq: &DVector<Real>, held: &mut [Held]) -> bool {
    const ON: Real = 1e-9;
    let mut changed = false;
    for (i, (sec, e)) in robot.sections().iter().zip(q).enumerate() {
        let ds = dq[3 * i];
        if !held[i].length
            && ((e.length <= sec.length_min + ON && ds < 0.0)
                || (e.length >= sec.length_max - ON && ds > 0.0))
        {
            held[i].length = true;
            changed = true;
        }
        let theta = e.bend_angle();
        let outward = e.u * dq[3 * i + 1] + e.v * dq[3 * i + 2] > 0.0;
        if !held[i].bend && theta > 0.0 && theta >= sec.bend_limit_at(e.length) - ON && outward {
            held[i].bend = true;
            changed = true;
        }
    }
    changed
}

/// Weighted error and convergence test at `q`. Returns (weighted error, converged, cost).
fn evaluate(
    robot: &Robot,
    target: &IkTarget,
    q: &[ExpCoords],
    w: &Weights,
    tol: &Tolerances,
) -> Result<(Vector6<Real>, bool, Real), IkError> {
    let tip = robot.tip_pose(q).map_err(IkError::Initial)?;
    let mut e = pose_error(&target.pose, &tip);
    let ep = e.fixed_rows::<3>(0).norm();
    let eo = if target.position_only {
        0.0
    } else {
        e.fixed_rows::<3>(3).norm()
    };
    let done = ep < tol.position && eo < tol.orientation;
    for k in 0..3 {
        e[k] *= w.position;
        e[k + 3] = if target.position_only {
            0.0
        } else {
            e[k + 3] * w.orientation
        };
    }
    Ok((e, done, e.norm_squared()))
}

/// Smallest eigenvalue of a symmetric positive (semi)definite matrix by inverse iteration on
/// its Cholesky factor; `None` when the factorisation fails (numerically singular).
pub(crate) fn smallest_eigenvalue<const N: usize>(a: &SMatrix<Real, N, N>) -> Option<Real> {
    let chol = a.cholesky()?;
    let mut x = SVector::<Real, N>::repeat(1.0 / (N as Real).sqrt());
    let mut lambda = Real::INFINITY;
    for _ in 0..6 {
        let y = chol.solve(&x);
        let n = y.norm();
        if !(n.is_finite() && n > 0.0) {
            return None;
        }
        lambda = 1.0 / n;
        x = y / n;
    }
    Some(lambda)
}

/// Damping factor λ² of eq. 3.5 from `A = J Jᵀ` (`rows` = 6, or 3 for position only),
/// faded by `min(1, |e|² / e_λ²)` for a weighted error `e` (see the [module docs](self)).
fn damping(a: &Matrix6<Real>, rows: usize, e: &Vector6<Real>, settings: &DlsSettings) -> Real {
    let eps = settings.singular_region;
    let fade = (e.norm_squared() / settings.damping_error_scale.powi(2)).min(1.0);
    let lmax2 = settings.damping_max * settings.damping_max * fade;
    if lmax2 == 0.0 {
        return 0.0;
    }
    let smallest = if rows == 6 {
        smallest_eigenvalue(a)
    } else {
        smallest_eigenvalue(&a.fixed_view::<3, 3>(0, 0).clone_owned())
    };
    let Some(lambda_min) = smallest else {
        return lmax2;
    };
    let sigma = lambda_min.max(0.0).sqrt();
    if sigma > eps {
        0.0
    } else {
        (1.0 - (sigma / eps).powi(2)) * lmax2
    }
}

/// One attempt from `start`. Returns (best q, best cost, converged, iterations).
fn attempt(
    robot: &Robot,
    target: &IkTarget,
    start: Vec<ExpCoords>,
    settings: &DlsSettings,
    work: &mut Work,
) -> Result<(Vec<ExpCoords>, Real, bool, usize), IkError> {
    let (w, tol) = (&settings.weights, &settings.tolerances);
    let rows = if target.position_only { 3 } else { 6 };
    let mut q = start;
    project_to_limits(robot, &mut q);
    let (mut e, mut done, mut cost) = evaluate(robot, target, &q, w, tol)?;
    // Accepted steps always lower the cost, so the current iterate is the best one seen.
    let mut reference = cost;
    let mut last_improvement = 0;
    for it in 0..settings.max_iterations {
        if done {
            return Ok((q, cost, true, it));
        }
        robot
            .jacobian_into(
                &q,
                Coordinates::Exponential,
                Expansion::Exact,
                &mut work.jac,
            )
            .map_err(IkError::Initial)?;
        let jac = &mut work.jac;
        for mut row in jac.row_iter_mut().take(3) {
            row *= w.position;
        }
        for mut row in jac.row_iter_mut().skip(3) {
            if target.position_only {
                row.fill(0.0);
            } else {
                row *= w.orientation;
            }
        }
        // Active set: hold the limits a step would push further out of, and re-solve.
        let mut held = vec![Held::default(); q.len()];
        let mut dq = DVector::zeros(robot.dof());
        for _ in 0..4 {
            work.blocks.clear();
            for (i, e) in q.iter().enumerate() {
                work.blocks
                    .push(metric_block(robot, i, e, settings.space, held[i]));
            }
            // J P (6 × 3n), block by block, then A = J P Jᵀ (6 × 6).
            let jp = &mut work.jp;
            for (i, b) in work.blocks.iter().enumerate() {
                let block = jac.fixed_columns::<3>(3 * i) * b;
                jp.fixed_columns_mut::<3>(3 * i).copy_from(&block);
            }
            let mut a: Matrix6<Real> = &*jp * jac.transpose();
            let lambda2 = damping(&a, rows, &e, settings);
            for k in 0..6 {
                a[(k, k)] += if k < rows { lambda2 } else { 1.0 };
            }
            let Some(chol) = a.cholesky() else { break };
            dq = jp.transpose() * chol.solve(&e);
            if !newly_held(robot, &q, &dq, &mut held) {
                break;
            }
        }
        // Step limiting: scale uniformly so that no variable exceeds its cap.
        cap_step(&mut dq, settings.max_length_step, settings.max_angle_step);
        // Backtracking: accept the first step that lowers the weighted error.
        let mut accepted = false;
        for _ in 0..6 {
            let cand = step_config(robot, &q, &dq);
            let (e2, done2, cost2) = evaluate(robot, target, &cand, w, tol)?;
            if cost2 < cost || done2 {
                (q, e, done, cost) = (cand, e2, done2, cost2);
                accepted = true;
                break;
            }
            dq *= 0.5;
        }
        if !accepted {
            return Ok((q, cost, false, it + 1));
        }
        // Stall: less than 1e-6 relative progress over 15 iterations.
        if cost < reference * (1.0 - 1e-6) {
            reference = cost;
            last_improvement = it;
        } else if it - last_improvement > 15 {
            return Ok((q, cost, false, it + 1));
        }
    }
    Ok((q, cost, done, settings.max_iterations))
}

/// Solves one target by damped least squares from `initial` (exponential coordinates; use
/// [`Robot::mid_straight`] for the default start). See the [module docs](self). With
/// [`Seeding::Nearest`] (the default) a cold start uses the robot's shared seed table
/// ([`SeedTable::shared`], built on first use).
///
/// # Errors
/// [`IkError`] for invalid settings, a non-finite target or an `initial` that does not fit
/// the robot.
pub fn solve_dls(
    robot: &Robot,
    target: &IkTarget,
    initial: &[ExpCoords],
    settings: &DlsSettings,
) -> Result<IkSolution, IkError> {
    solve_dls_from(robot, target, initial, settings, Table::Shared)
}

/// [`solve_dls`] with a given seed table instead of the shared one (used only with
/// [`Seeding::Nearest`]).
///
/// # Errors
/// As [`solve_dls`], and [`IkError::SeedTableRobot`] when `table` was built for another
/// robot.
pub fn solve_dls_seeded(
    robot: &Robot,
    target: &IkTarget,
    initial: &[ExpCoords],
    settings: &DlsSettings,
    table: &SeedTable,
) -> Result<IkSolution, IkError> {
    solve_dls_from(robot, target, initial, settings, Table::Given(table))
}

/// Which seed table a solve uses.
#[derive(Clone, Copy)]
pub(crate) enum Table<'a> {
    /// [`SeedTable::shared`], fetched when first needed.
    Shared,
    /// The caller's.
    Given(&'a SeedTable),
}

impl Table<'_> {
    /// Checks that a given table belongs to `robot`.
    pub(crate) fn check(&self, robot: &Robot) -> Result<(), IkError> {
        match self {
            Table::Given(t) if t.robot() != robot => Err(IkError::SeedTableRobot),
            _ => Ok(()),
        }
    }
}

/// The start configurations of one solve, in the order they are tried (see
/// [`Seeding::Nearest`]), each with whether its attempt is short (`seed_iterations`).
struct Starts<'a> {
    robot: &'a Robot,
    target: &'a IkTarget,
    initial: &'a [ExpCoords],
    table: HeldTable<'a>,
    list: Vec<(Vec<ExpCoords>, bool)>,
    /// More table entries join the list after the first attempt.
    pending: bool,
}

/// The seed table a solve holds, if it uses one.
enum HeldTable<'a> {
    None,
    Shared(std::sync::Arc<SeedTable>),
    Given(&'a SeedTable),
}

impl<'a> Starts<'a> {
    fn new(
        robot: &'a Robot,
        target: &'a IkTarget,
        initial: &'a [ExpCoords],
        seeding: Seeding,
        table: Table<'a>,
    ) -> Result<Self, IkError> {
        let mut starts = Self {
            robot,
            target,
            initial,
            table: HeldTable::None,
            list: vec![(initial.to_vec(), false)],
            pending: false,
        };
        if seeding == Seeding::Initial {
            return Ok(starts);
        }
        starts.table = match table {
            Table::Given(t) => HeldTable::Given(t),
            Table::Shared => HeldTable::Shared(SeedTable::shared(robot)),
        };
        starts.pending = true;
        if let Some(t) = starts.table() {
            let tip = robot.tip_pose(initial).map_err(IkError::Initial)?;
            let d0 = t.distance(target, &tip);
            // A warm start is kept without a lookup, and so is an `initial` nearer than
            // every entry.
            if d0 > t.spacing()
                && let Some((q, d)) = t.nearest(target)
                && d < d0
            {
                starts.list = vec![(q.to_vec(), true), (initial.to_vec(), true)];
            }
        }
        Ok(starts)
    }

    fn table(&self) -> Option<&SeedTable> {
        match &self.table {
            HeldTable::None => None,
            HeldTable::Shared(t) => Some(t),
            HeldTable::Given(t) => Some(t),
        }
    }

    /// Start `k` (0 is the first attempt's), and whether its attempt is short.
    fn get(&mut self, k: usize) -> (Vec<ExpCoords>, bool) {
        if k > 0 && self.pending {
            // The first attempt failed: the next nearest entries.
            self.pending = false;
            if let Some(t) = self.table() {
                let more: Vec<(Vec<ExpCoords>, bool)> = t
                    .nearest_n(self.target, NEIGHBOURS)
                    .into_iter()
                    .map(|(q, _)| (q.to_vec(), true))
                    .filter(|q| !self.list.iter().any(|p| p.0 == q.0))
                    .collect();
                self.list.extend(more);
            }
        }
        match self.list.get(k) {
            Some(q) => q.clone(),
            None => (
                seed(self.robot, k + 1 - self.list.len(), self.initial),
                false,
            ),
        }
    }
}

pub(crate) fn solve_dls_from(
    robot: &Robot,
    target: &IkTarget,
    initial: &[ExpCoords],
    settings: &DlsSettings,
    table: Table<'_>,
) -> Result<IkSolution, IkError> {
    settings.validate()?;
    target.check()?;
    check_initial(robot, initial)?;
    table.check(robot)?;
    let mut work = Work {
        jac: Matrix6xX::zeros(robot.dof()),
        blocks: Vec::with_capacity(robot.section_count()),
        jp: Matrix6xX::zeros(robot.dof()),
    };
    let mut starts = Starts::new(robot, target, initial, settings.seeding, table)?;
    // Attempts from table entries stop sooner (see `seed_iterations`).
    let from_table = DlsSettings {
        max_iterations: settings.seed_iterations.min(settings.max_iterations),
        ..*settings
    };
    let mut total = 0;
    let mut exhausted = true;
    let mut best: Option<(Vec<ExpCoords>, Real)> = None;
    for k in 0..=settings.restarts {
        let (start, short) = starts.get(k);
        let s = if short { &from_table } else { settings };
        let (q, cost, converged, iterations) = attempt(robot, target, start, s, &mut work)?;
        total += iterations;
        if converged {
            return solution(robot, target, &q, IkStatus::Converged, total, k);
        }
        exhausted &= iterations >= s.max_iterations;
        if best.as_ref().is_none_or(|b| cost < b.1) {
            best = Some((q, cost));
        }
    }
    let (q, _) = best.unwrap_or_else(|| (initial.to_vec(), Real::INFINITY));
    // Every attempt stalled or ran out: report the closest pose found as best effort.
    let status = if exhausted {
        IkStatus::IterationLimit
    } else {
        IkStatus::Infeasible
    };
    solution(robot, target, &q, status, total, settings.restarts)
}
