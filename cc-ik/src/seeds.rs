//! Seeds from where the answer is: a table of in-limit configurations spread over the
//! workspace, looked up by the nearest tip pose.
//!
//! A cold solve from the straight configuration is fast when the target is close to straight
//! and slow when it is not: the iteration has to travel the whole way, and on the way it can
//! press a section against its bend limit and stall in a local minimum, after which only
//! restarts help. A [`SeedTable`] removes that walk: it holds `entries` configurations spread
//! evenly over the configuration space and the tip pose of each, in a k-d tree
//! ([`kiddo`], exact search), and [`SeedTable::nearest`] returns the configurations whose
//! tips are nearest to a target. A solve that starts there is a few Gauss–Newton steps from
//! the answer, on the right side of the limits (the seed is itself in the limits, and its
//! pose is next to the target's).
//!
//! # The table
//! Entry `i` is the configuration of the point `x_i = frac(½ + i α)` of Roberts' additive
//! recurrence (the `R_d` low-discrepancy sequence, `α_j = φ_d^{−(j+1)}` with `φ_d` the
//! positive root of `x^{d+1} = x + 1`, `d = 3n`), read per section as fractions
//! `(f_s, f_θ, f_φ)`: `s = s_min + f_s (s_max − s_min)`, `θ = √f_θ · θ_max(s)` and
//! `φ = 2π f_φ`. The square root makes the bending vector `(u, v) = θ (cos φ, sin φ)` uniform
//! over the disk of the bend limit, so strongly bent shapes — where the hard targets are —
//! are as densely covered as straight ones. No random numbers: the table is a function of the
//! robot and [`SeedTableSettings`] alone, the same on every machine and thread.
//!
//! # The metric
//! Two poses `(p₁, R₁)`, `(p₂, R₂)` are `√(|Δp|² + c² · 2 (1 − cos Δθ))` apart, with `Δθ`
//! the rotation angle of `R₁ᵀ R₂` and `c` = [`SeedTableSettings::orientation_scale`] in
//! m/rad: for small angles `√(|Δp|² + c² Δθ²)`, the weighted pose error of the solvers with
//! `w_o / w_p = c` (the default weights give `c = 0.1 m/rad`). It is the Euclidean distance
//! of the 12-vectors `(p, c/√2 · R)` (the columns of `R` scaled), exactly.
//!
//! The k-d tree does not search those 12-vectors: in twelve dimensions a k-d tree of a few
//! thousand points prunes almost nothing (measured: 20–60 µs per query at 32768 entries).
//! It searches the 6-vectors `(p, c ω)`, `ω` the rotation vector of `R` (`|ω| ≤ π`), whose
//! distance agrees with the metric to first order; an entry with `|ω| > π − 1` is stored a
//! second time as `ω (|ω| − 2π) / |ω|` (the same rotation, on the far side of the ball), so
//! that a target near `|ω| = π` still finds the entries across. Candidates are ranked by the
//! exact metric. For position-only targets a second tree holds the positions alone.
//!
//! # Size
//! The default 65536 entries are a trade of the one-time build against the tail of cold
//! solves. On the default arm, 1000 random full poses (`cold_start` of
//! `cc_toolkit::reproduce::ik`), damped least squares in tendon space: with 32768 entries the
//! slowest target took 28 iterations (two failed attempts before the third converged) against
//! a median of 4; with 65536, 26 against a median of 4 and the slowest time 8.1× the median
//! instead of 10.3× (fastest of 5 solves per target, one core); 131072 entries gave no further
//! gain (8.3×) at twice the build.
//!
//! # Cost
//! Building the default table takes one forward kinematics per entry and a k-d tree build:
//! tens of milliseconds on the default arm (`cargo bench --bench cc -- ik/seed_table`). A lookup of the nearest entries takes microseconds. [`SeedTable::shared`]
//! builds the table of a robot on first use and keeps it for the life of the process, so
//! solvers that use it (the default [`Seeding::Nearest`]) pay the build once per robot.
//!
//! Where this departs from the dissertation: section 3.3 starts every solve from the previous
//! configuration (or straight); the table and the choice of start are this library's.

use crate::error::IkError;
use crate::problem::IkTarget;
use cc_kinematics::math::rotation_log;
use cc_kinematics::param::positive;
use cc_kinematics::{ExpCoords, Pose, Real, Robot};
use kiddo::SquaredEuclidean;
use kiddo::immutable::float::kdtree::ImmutableKdTree;
use serde::{Deserialize, Serialize};
use std::num::NonZeroUsize;
use std::sync::{Arc, OnceLock, RwLock};

/// Where a solve starts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Seeding {
    /// From the caller's `initial` configuration, then the fixed restart seeds
    /// ([`crate::seed`]): the dissertation's scheme.
    Initial,
    /// From whichever is nearer the target: the caller's `initial` configuration or the
    /// nearest entries of the robot's [`SeedTable`] (the default). A warm start (an `initial`
    /// closer to the target than the table's spacing) is kept without a lookup; a cold one
    /// starts at the nearest entry, then tries the next [`NEIGHBOURS`]` − 1` entries and
    /// `initial`, and the fixed restart seeds after those.
    #[default]
    Nearest,
}

/// How many table entries a solve with [`Seeding::Nearest`] tries before the fixed restart
/// seeds (the restart budget, [`crate::DlsSettings::restarts`], counts them).
pub const NEIGHBOURS: usize = 4;

/// Settings of a [`SeedTable`].
///
/// Missing fields of a serialized value take their defaults (`#[serde(default)]`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SeedTableSettings {
    /// Number of configurations in the table, at least 1 (default: `65536`; see the
    /// [module docs](self) for why).
    pub entries: usize,
    /// The length that one radian of orientation difference counts as in the lookup, m/rad
    /// (default: `0.1`, the ratio of the default [`crate::Weights`]).
    pub orientation_scale: Real,
}

impl Default for SeedTableSettings {
    fn default() -> Self {
        Self {
            entries: 1 << 16,
            orientation_scale: 0.1,
        }
    }
}

impl SeedTableSettings {
    /// Checks every field: `entries` between 1 and `u32::MAX`, `orientation_scale` positive
    /// and finite.
    ///
    /// # Errors
    /// [`IkError::Setting`] naming the first field out of its domain.
    ///
    /// # Example
    /// ```
    /// use cc_ik::{IkError, SeedTableSettings};
    /// assert!(SeedTableSettings::default().validate().is_ok());
    /// let bad = SeedTableSettings { entries: 0, ..SeedTableSettings::default() };
    /// assert!(matches!(bad.validate(), Err(IkError::Setting { name: "entries", .. })));
    /// ```
    pub fn validate(&self) -> Result<(), IkError> {
        crate::dls::at_least_one("entries", self.entries)?;
        if u32::try_from(self.entries).is_err() {
            return Err(IkError::Setting {
                name: "entries",
                value: self.entries as Real,
                reason: "must be at most 2^32 - 1",
            });
        }
        positive("orientation_scale", self.orientation_scale)?;
        Ok(())
    }
}

type PoseTree = ImmutableKdTree<Real, u32, 6, 32>;
type PositionTree = ImmutableKdTree<Real, u32, 3, 32>;

/// In-limit configurations over a robot's workspace with their tip poses, for nearest-pose
/// lookups (see the [module docs](self)).
///
/// Build it once per robot with [`SeedTable::new`], or let [`SeedTable::shared`] build and
/// keep one with the default settings.
///
/// ```
/// use cc_ik::{IkTarget, SeedTable, SeedTableSettings};
/// use cc_kinematics::{ArcParams, Robot};
///
/// let robot = Robot::origami_arm();
/// let table = SeedTable::new(&robot, &SeedTableSettings { entries: 4096, ..Default::default() })?;
/// let q = [ArcParams::new(0.12, 5.0, 0.3), ArcParams::new(0.15, 3.0, 2.0), ArcParams::new(0.10, 6.0, -1.0)];
/// let target = IkTarget::pose(robot.tip_pose(&q)?);
/// let (seed, distance) = table.nearest(&target).expect("a non-empty table");
/// robot.check_limits(seed)?;
/// assert!(distance < 0.2);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct SeedTable {
    robot: Robot,
    settings: SeedTableSettings,
    /// `entries × sections` configurations, entry-major.
    configs: Vec<ExpCoords>,
    /// The metric's 12-vector of every entry's tip pose.
    keys: Vec<[Real; 12]>,
    /// `(p, c ω)` of every entry, some twice (see the module docs).
    poses: PoseTree,
    /// The entry of every point of `poses`.
    items: Vec<u32>,
    positions: PositionTree,
    /// The 10th percentile of the distance from an entry to its nearest other entry (pose
    /// metric), over a subsample: a start nearer the target than this is a warm start.
    spacing: Real,
}

impl std::fmt::Debug for SeedTable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SeedTable")
            .field("robot", &self.robot.name())
            .field("settings", &self.settings)
            .field("spacing", &self.spacing)
            .finish_non_exhaustive()
    }
}

/// The metric's vector of a pose: position, then the rotation's columns times `c/√2`.
fn pose_key(pose: &Pose, scale: Real) -> [Real; 12] {
    let p = pose.translation.vector;
    let r = pose.rotation.matrix();
    let c = scale * std::f64::consts::FRAC_1_SQRT_2;
    let mut k = [0.0; 12];
    k[..3].copy_from_slice(&[p.x, p.y, p.z]);
    for col in 0..3 {
        for row in 0..3 {
            k[3 + 3 * col + row] = c * r[(row, col)];
        }
    }
    k
}

/// Euclidean distance of two metric vectors.
fn key_distance(a: &[Real; 12], b: &[Real; 12]) -> Real {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<Real>()
        .sqrt()
}

/// The search vector of a pose: position, then the rotation vector times `c`.
fn search_key(pose: &Pose, scale: Real) -> [Real; 6] {
    let p = pose.translation.vector;
    let w = rotation_log(&pose.rotation) * scale;
    [p.x, p.y, p.z, w.x, w.y, w.z]
}

/// Rotation vectors longer than `π − MIRROR_BAND` (rad) are stored twice.
const MIRROR_BAND: Real = 1.0;

/// `α_j = φ_d^{−(j+1)}` of Roberts' `R_d` sequence, `φ_d` the positive root of
/// `x^{d+1} = x + 1` (Newton's method from 2, where the function is convex and increasing).
fn roberts_alpha(d: usize) -> Vec<Real> {
    let mut x: Real = 2.0;
    for _ in 0..64 {
        let f = x.powi(d as i32 + 1) - x - 1.0;
        let df = (d as Real + 1.0) * x.powi(d as i32) - 1.0;
        x -= f / df;
    }
    (0..d).map(|j| x.powi(-(j as i32 + 1))).collect()
}

impl SeedTable {
    /// Builds the table of `robot` (see the [module docs](self) for how the entries are
    /// chosen). Deterministic: the same robot and settings give the same table.
    ///
    /// # Errors
    /// [`IkError::Setting`] for settings out of their domain ([`SeedTableSettings::validate`]).
    pub fn new(robot: &Robot, settings: &SeedTableSettings) -> Result<Self, IkError> {
        settings.validate()?;
        let n = robot.section_count();
        let alpha = roberts_alpha(3 * n);
        let c = settings.orientation_scale;
        let mut configs = Vec::with_capacity(settings.entries * n);
        let mut keys = Vec::with_capacity(settings.entries);
        let mut search = Vec::with_capacity(settings.entries);
        let mut items: Vec<u32> = Vec::with_capacity(settings.entries);
        let mut positions = Vec::with_capacity(settings.entries);
        // `entries` fits in u32 (validated).
        for (i, item) in (0..settings.entries).zip(0u32..) {
            let start = configs.len();
            for (k, sec) in robot.sections().iter().enumerate() {
                let f = |j: usize| (0.5 + alpha[3 * k + j] * (i + 1) as Real).fract();
                let s = sec.length_min + f(0) * (sec.length_max - sec.length_min);
                let theta = f(1).sqrt() * sec.bend_limit_at(s);
                let phi = std::f64::consts::TAU * f(2);
                configs.push(ExpCoords::new(s, theta * phi.cos(), theta * phi.sin()));
            }
            let tip = robot
                .tip_pose(&configs[start..])
                .map_err(IkError::Initial)?;
            keys.push(pose_key(&tip, c));
            let key = search_key(&tip, c);
            search.push(key);
            items.push(item);
            let angle = (key[3] * key[3] + key[4] * key[4] + key[5] * key[5]).sqrt() / c;
            if angle > std::f64::consts::PI - MIRROR_BAND {
                let f = (angle - std::f64::consts::TAU) / angle;
                search.push([key[0], key[1], key[2], key[3] * f, key[4] * f, key[5] * f]);
                items.push(item);
            }
            let p = tip.translation.vector;
            positions.push([p.x, p.y, p.z]);
        }
        let mut table = Self {
            robot: robot.clone(),
            settings: *settings,
            configs,
            keys,
            poses: PoseTree::new_from_slice(&search),
            items,
            positions: PositionTree::new_from_slice(&positions),
            spacing: 0.0,
        };
        // Nearest-other-entry distances of every 128th entry.
        let mut gaps: Vec<Real> = (0..table.len())
            .step_by(128)
            .filter_map(|i| {
                let target = IkTarget::pose(robot.tip_pose(table.entry(i)?).ok()?);
                table.nearest_n(&target, 2).get(1).map(|(_, d)| *d)
            })
            .collect();
        gaps.sort_by(Real::total_cmp);
        table.spacing = gaps.get(gaps.len() / 10).copied().unwrap_or(0.0);
        Ok(table)
    }

    /// The table of `robot` with the default settings, built on first use and kept for the
    /// life of the process (the eight most recently built robots are kept). Every solver
    /// with [`Seeding::Nearest`] uses it; call it once up front to keep the build (a few
    /// milliseconds) out of a timed loop.
    pub fn shared(robot: &Robot) -> Arc<Self> {
        static TABLES: OnceLock<RwLock<Vec<Arc<SeedTable>>>> = OnceLock::new();
        let tables = TABLES.get_or_init(|| RwLock::new(Vec::new()));
        let find = |list: &[Arc<Self>]| list.iter().find(|t| t.robot == *robot).cloned();
        if let Some(t) = find(&tables.read().unwrap_or_else(|e| e.into_inner())) {
            return t;
        }
        let mut list = tables.write().unwrap_or_else(|e| e.into_inner());
        if let Some(t) = find(&list) {
            return t;
        }
        // Default settings are valid and every entry is in the limits of a validated robot,
        // so the build cannot fail; an empty table would only make the solvers fall back on
        // their restarts.
        let table = Arc::new(
            Self::new(robot, &SeedTableSettings::default()).unwrap_or_else(|_| Self::empty(robot)),
        );
        if list.len() >= 8 {
            list.remove(0);
        }
        list.push(Arc::clone(&table));
        table
    }

    /// A table without entries (lookups find nothing).
    fn empty(robot: &Robot) -> Self {
        Self {
            robot: robot.clone(),
            settings: SeedTableSettings::default(),
            configs: Vec::new(),
            keys: Vec::new(),
            poses: PoseTree::new_from_slice(&[]),
            items: Vec::new(),
            positions: PositionTree::new_from_slice(&[]),
            spacing: 0.0,
        }
    }

    /// The robot the table was built for.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// The settings it was built with.
    pub fn settings(&self) -> &SeedTableSettings {
        &self.settings
    }

    /// Number of entries.
    pub fn len(&self) -> usize {
        self.keys.len()
    }

    /// True when the table has no entries.
    pub fn is_empty(&self) -> bool {
        self.keys.is_empty()
    }

    /// Entry `i`'s configuration (exponential coordinates, inside the limits).
    pub fn entry(&self, i: usize) -> Option<&[ExpCoords]> {
        let n = self.robot.section_count();
        self.configs.get(n * i..n * (i + 1))
    }

    /// A distance in the table's metric below which a start counts as warm: the 10th
    /// percentile of the distance from an entry to its nearest other entry (m; orientation
    /// counted at [`SeedTableSettings::orientation_scale`]).
    pub fn spacing(&self) -> Real {
        self.spacing
    }

    /// The distance of a pose from a target in the table's metric (see the
    /// [module docs](self)), or of the positions for a position-only target, m.
    pub fn distance(&self, target: &IkTarget, pose: &Pose) -> Real {
        if target.position_only {
            (target.pose.translation.vector - pose.translation.vector).norm()
        } else {
            let c = self.settings.orientation_scale;
            key_distance(&pose_key(&target.pose, c), &pose_key(pose, c))
        }
    }

    /// The entry nearest to `target` in the search space (by pose, or by position for a
    /// position-only target) with its distance in the table's metric (m): the start of a
    /// cold solve. `None` for an empty table.
    pub fn nearest(&self, target: &IkTarget) -> Option<(&[ExpCoords], Real)> {
        if self.is_empty() {
            return None;
        }
        let i = if target.position_only {
            let p = target.pose.translation.vector;
            self.positions
                .nearest_one::<SquaredEuclidean>(&[p.x, p.y, p.z])
                .item as usize
        } else {
            let key = search_key(&target.pose, self.settings.orientation_scale);
            let slot = self.poses.nearest_one::<SquaredEuclidean>(&key).item as usize;
            self.items[slot] as usize
        };
        Some((self.entry(i)?, self.entry_distance(target, i)))
    }

    /// The distance of entry `i` from `target` in the table's metric.
    fn entry_distance(&self, target: &IkTarget, i: usize) -> Real {
        if target.position_only {
            let p = target.pose.translation.vector;
            let k = &self.keys[i];
            ((p.x - k[0]).powi(2) + (p.y - k[1]).powi(2) + (p.z - k[2]).powi(2)).sqrt()
        } else {
            let key = pose_key(&target.pose, self.settings.orientation_scale);
            key_distance(&key, &self.keys[i])
        }
    }

    /// About the `count` entries nearest to `target`, nearest first by the table's metric,
    /// with their distances (m): the `2 count` nearest points of the search space, each entry
    /// once, ranked by the exact metric. Ties are broken by entry index, so the order is
    /// deterministic.
    pub fn nearest_n(&self, target: &IkTarget, count: usize) -> Vec<(&[ExpCoords], Real)> {
        let Some(qty) = NonZeroUsize::new((2 * count).min(self.items.len())) else {
            return Vec::new();
        };
        let mut found: Vec<usize> = if target.position_only {
            let p = target.pose.translation.vector;
            self.positions
                .nearest_n::<SquaredEuclidean>(&[p.x, p.y, p.z], qty)
                .iter()
                .map(|nb| nb.item as usize)
                .collect()
        } else {
            let key = search_key(&target.pose, self.settings.orientation_scale);
            self.poses
                .nearest_n::<SquaredEuclidean>(&key, qty)
                .iter()
                .map(|nb| self.items[nb.item as usize] as usize)
                .collect()
        };
        found.sort_unstable();
        found.dedup();
        let mut ranked: Vec<(usize, Real)> = found
            .into_iter()
            .map(|i| (i, self.entry_distance(target, i)))
            .collect();
        ranked.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
        ranked
            .into_iter()
            .take(count)
            .filter_map(|(i, d)| self.entry(i).map(|q| (q, d)))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roberts_constants_solve_their_equation() {
        // d = 1: the golden ratio; d = 2: the plastic number.
        let a1 = roberts_alpha(1);
        assert!((1.0 / a1[0] - (1.0 + 5f64.sqrt()) / 2.0).abs() < 1e-15);
        let a2 = roberts_alpha(2);
        assert!((1.0 / a2[0] - 1.324_717_957_244_746).abs() < 1e-15);
        for d in [3, 9, 12] {
            let x = 1.0 / roberts_alpha(d)[0];
            assert!((x.powi(d as i32 + 1) - x - 1.0).abs() < 1e-13);
        }
    }

    #[test]
    fn the_pose_key_distance_is_the_rotation_angle_for_pure_rotations() {
        use cc_kinematics::nalgebra::{Rotation3, Vector3};
        let a = Pose::identity();
        let angle = 0.3;
        let b = Pose::from_parts(
            Vector3::zeros().into(),
            Rotation3::from_axis_angle(&Vector3::x_axis(), angle),
        );
        let (ka, kb) = (pose_key(&a, 1.0), pose_key(&b, 1.0));
        let d2: Real = ka.iter().zip(&kb).map(|(x, y)| (x - y) * (x - y)).sum();
        // ‖ΔR‖²_F / 2 = 2 (1 − cos θ), exactly (to rounding of O(1) numbers).
        assert!((d2 - 2.0 * (1.0 - angle.cos())).abs() < 1e-15);
    }
}
