//! The workspace of a robot: where its tip can go, how often, and in how many directions.
//!
//! [`Workspace::sample`] draws configurations inside every section's limits
//! ([`WorkspaceSettings::sampling`]: uniformly in the arc parameters, uniformly in tendon space,
//! or on a regular grid), computes each one's tip pose, and summarises the reachable set:
//!
//! * the point cloud of tip positions ([`Workspace::points`], world frame, m);
//! * its axis-aligned bounding box ([`Workspace::bounds`]);
//! * a voxel occupancy ([`Workspace::voxels`]): every cube of edge
//!   [`WorkspaceSettings::voxel`] that holds a tip, with how many samples reached it and its
//!   *dexterity*, the fraction of approach directions (the tip's z axis) that reach it —
//!   directions binned on the unit sphere into [`DIRECTION_BINS`] cells of equal area (8 bands
//!   of equal height in `z`, 16 sectors of equal angle each), so 1 means every direction was
//!   seen there and a voxel reached from one direction only has `1/128`;
//! * the occupied volume ([`Workspace::volume`]: voxel count × edge³, an estimate from above
//!   of the reachable volume that converges as the samples grow and the voxels shrink);
//! * cross-sections through any plane ([`Workspace::cross_section`]).
//!
//! # Determinism and parallelism
//! Samples are drawn in blocks of [`BLOCK`]; block `b` has its own random generator seeded from
//! `(seed, b)`, and the blocks run in parallel on the current rayon pool and are gathered in
//! order. The result is a function of the robot and the settings only: the same on every
//! machine and for every thread count.
//!
//! # Sampling schemes
//! * [`Sampling::Arc`]: per section `s`, `θ` and `φ` uniform within the limits
//!   ([`Robot::configuration_from_unit`]). Uniform in the parameters, not in space: straight
//!   shapes weigh as much as bent ones.
//! * [`Sampling::Tendon`]: per section the three tendon lengths uniform in the box of lengths
//!   the limits allow, mapped to arcs by the exact inverse; a section outside its arc limits
//!   is redrawn (at most [`MAX_REJECTIONS`] times, then the settings are refused). This is the
//!   distribution of a controller commanding random tendon lengths.
//! * [`Sampling::Grid`]: `k` points per axis of the `3n`-dimensional unit cube of
//!   [`Robot::configuration_from_unit`] (cell centres), `k = ⌊samples^{1/3n}⌋` (at least 2),
//!   so `k^{3n}` samples; no random numbers.
//!
//! # Performance
//! `cargo bench --bench cc -- fk/workspace/` (10⁶ samples of the default arm, 1 cm voxels) on
//! the development machine's 2 cores, otherwise idle: arc sampling 212–232 ms (386–393 ms on
//! one thread), tendon sampling 764 ms. Tendon sampling redraws each section's lengths until
//! that section is in its limits; redrawing all sections together until all are in their
//! limits, as this module first did, gives the same distribution and took 3.7 s. Figures of
//! the default arm's workspace are in `RESULTS.md`, section «Reachable workspace of the
//! default arm».
//!
//! The voxel map and the dexterity are written here rather than taken from a point-cloud
//! crate: they are a parallel sort of integer cube indices and a count and a 128-bit
//! direction mask per run, a few lines that no crate of the tree provides in f64 with this
//! output.

use crate::error::KinematicsError;
use crate::math::{Real, Vec3};
use crate::param;
use crate::robot::Robot;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Samples per block (the unit of parallel work and of the random streams).
pub const BLOCK: usize = 4096;

/// Direction cells on the unit sphere (8 bands × 16 sectors, equal areas).
pub const DIRECTION_BINS: usize = 128;

/// Redraws of one tendon-space sample before [`Workspace::sample`] gives up.
pub const MAX_REJECTIONS: usize = 1000;

/// Largest number of samples [`WorkspaceSettings::validate`] accepts (10⁸: 2.4 GB of points).
pub const MAX_SAMPLES: usize = 100_000_000;

/// How configurations are drawn (see the [module docs](self)).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Sampling {
    /// Uniform in `s`, `θ`, `φ` of every section (the default).
    #[default]
    Arc,
    /// Uniform in the tendon lengths of every section, limits by rejection.
    Tendon,
    /// A regular grid over the arc parameters.
    Grid,
}

/// Settings of [`Workspace::sample`].
///
/// Missing fields of a serialized value take their defaults (`#[serde(default)]`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct WorkspaceSettings {
    /// Number of samples, 1 to [`MAX_SAMPLES`] (default: `100000`); a grid uses the largest
    /// `k^{3n}` not above it (at least `2^{3n}`).
    pub samples: usize,
    /// The sampling scheme (default: [`Sampling::Arc`]).
    pub sampling: Sampling,
    /// Seed of the random samples (default: `1`).
    pub seed: u64,
    /// Voxel edge, m, positive (default: `0.01`).
    pub voxel: Real,
}

impl Default for WorkspaceSettings {
    fn default() -> Self {
        Self {
            samples: 100_000,
            sampling: Sampling::Arc,
            seed: 1,
            voxel: 0.01,
        }
    }
}

fn invalid(e: param::InvalidParameter) -> KinematicsError {
    KinematicsError::InvalidSetting {
        name: e.name,
        value: e.value,
        reason: e.rule,
    }
}

impl WorkspaceSettings {
    /// Checks every field: `samples` in 1..=[`MAX_SAMPLES`], `voxel` positive and finite.
    ///
    /// # Errors
    /// [`KinematicsError::InvalidSetting`] naming the field.
    pub fn validate(&self) -> Result<(), KinematicsError> {
        if self.samples == 0 || self.samples > MAX_SAMPLES {
            return Err(KinematicsError::InvalidSetting {
                name: "samples",
                value: self.samples as Real,
                reason: "must be between 1 and 100000000",
            });
        }
        param::positive("voxel", self.voxel).map_err(invalid)?;
        Ok(())
    }
}

/// An axis-aligned box, world frame, m.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Bounds {
    /// Smallest x, y, z.
    pub min: [Real; 3],
    /// Largest x, y, z.
    pub max: [Real; 3],
}

impl Bounds {
    /// Volume of the box, m³.
    pub fn volume(&self) -> Real {
        (0..3).map(|k| self.max[k] - self.min[k]).product()
    }

    /// Whether `p` lies in the box (boundary included).
    pub fn contains(&self, p: &[Real; 3]) -> bool {
        (0..3).all(|k| self.min[k] <= p[k] && p[k] <= self.max[k])
    }
}

/// One occupied voxel.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Voxel {
    /// Integer index: the voxel spans `index · edge .. (index + 1) · edge` on each axis.
    pub index: [i64; 3],
    /// Its centre, world frame, m.
    pub center: [Real; 3],
    /// Samples whose tip lies in it.
    pub count: usize,
    /// Fraction of the [`DIRECTION_BINS`] approach-direction cells seen in it, 0 to 1.
    pub dexterity: Real,
}

/// A plane for [`Workspace::cross_section`]: a point on it and its normal (world frame; the
/// normal need not be unit length, but must not be zero).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Plane {
    /// A point of the plane, m.
    pub point: [Real; 3],
    /// Its normal.
    pub normal: [Real; 3],
}

impl Plane {
    /// The plane `y = 0` (the x–z plane), seen along +y.
    pub const XZ: Self = Self {
        point: [0.0, 0.0, 0.0],
        normal: [0.0, 1.0, 0.0],
    };
    /// The plane `z = height` (parallel to x–y), seen along −z.
    pub fn xy(height: Real) -> Self {
        Self {
            point: [0.0, 0.0, height],
            normal: [0.0, 0.0, 1.0],
        }
    }
}

/// The voxels a plane cuts, in the plane's own 2-D coordinates.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CrossSection {
    /// The plane.
    pub plane: Plane,
    /// In-plane unit axes: a point `p` of the plane is at `(u · (p − point), v · (p − point))`.
    /// For a normal along a world axis they are world axes (x–z plane: `u = x`, `v = z`; x–y
    /// plane: `u = x`, `v = y`).
    pub axes: [[Real; 3]; 2],
    /// Every voxel the plane passes through: its centre's in-plane coordinates (m), with the
    /// voxel.
    pub cells: Vec<([Real; 2], Voxel)>,
}

/// The sampled workspace of a robot (see the [module docs](self)).
#[derive(Clone, Debug, PartialEq)]
pub struct Workspace {
    /// The settings it was sampled with (for a grid, `samples` is the grid's size).
    pub settings: WorkspaceSettings,
    /// Tip positions, world frame, m, in sample order.
    pub points: Vec<[Real; 3]>,
    /// The direction cell of each sample's approach direction (tip z axis), below
    /// [`DIRECTION_BINS`].
    pub directions: Vec<u8>,
    /// Bounding box of `points`.
    pub bounds: Bounds,
    /// Occupied voxels, sorted by index (x, then y, then z).
    pub voxels: Vec<Voxel>,
}

/// One block's tip positions and direction cells.
type Block = (Vec<[Real; 3]>, Vec<u8>);

/// The direction cell of a unit vector: band by `z` (equal heights are equal areas on the
/// sphere, Archimedes), sector by azimuth.
pub fn direction_bin(d: &Vec3) -> u8 {
    const BANDS: usize = 8;
    const SECTORS: usize = DIRECTION_BINS / BANDS;
    let z = d.z.clamp(-1.0, 1.0);
    let band = (((z + 1.0) / 2.0 * BANDS as Real) as usize).min(BANDS - 1);
    let az = d.y.atan2(d.x) + std::f64::consts::PI;
    let sector = ((az / std::f64::consts::TAU * SECTORS as Real) as usize).min(SECTORS - 1);
    // At most 127: fits.
    (band * SECTORS + sector) as u8
}

/// Per section, the box of tendon lengths the limits allow: the extremes over the limit
/// circle at both end lengths, and the straight lengths (tendon length is affine in `(s, u,
/// v)` for the default routing, so its extremes over the convex limit set lie on its
/// boundary; 720 directions resolve the circle to 4e-6 of its radius).
fn tendon_boxes(robot: &Robot) -> Result<Vec<[[Real; 2]; 3]>, KinematicsError> {
    let mut boxes = Vec::with_capacity(robot.section_count());
    for (i, sec) in robot.sections().iter().enumerate() {
        let mut b = [[Real::INFINITY, Real::NEG_INFINITY]; 3];
        let mut add = |l: [Real; 3]| {
            for k in 0..3 {
                b[k][0] = b[k][0].min(l[k]);
                b[k][1] = b[k][1].max(l[k]);
            }
        };
        for s in [sec.length_min, sec.length_max] {
            let mut q = robot.mid_straight();
            q[i] = crate::ExpCoords::new(s, 0.0, 0.0);
            add(robot.tendon_lengths(&q)?[i]);
            let theta = sec.bend_limit_at(s);
            for j in 0..720 {
                let phi = std::f64::consts::TAU * j as Real / 720.0;
                q[i] = crate::ExpCoords::new(s, theta * phi.cos(), theta * phi.sin());
                add(robot.tendon_lengths(&q)?[i]);
            }
        }
        boxes.push(b);
    }
    Ok(boxes)
}

/// Section `i`'s arc from tendon lengths uniform in its box `b`, redrawn until the arc is in
/// the section's limits (at most [`MAX_REJECTIONS`] draws).
fn tendon_draw(
    robot: &Robot,
    i: usize,
    b: &[[Real; 2]; 3],
    rng: &mut StdRng,
) -> Result<crate::ArcParams, KinematicsError> {
    let (Some(map), Some(sec)) = (robot.tendon_map(i), robot.sections().get(i)) else {
        return Err(KinematicsError::InvalidSetting {
            name: "section",
            value: i as Real,
            reason: "is not a section of the robot",
        });
    };
    for _ in 0..MAX_REJECTIONS {
        let l = b.map(|[lo, hi]| lo + rng.random::<Real>() * (hi - lo));
        if let Ok(e) = map.arc(l) {
            let a = crate::SectionShape::arc_params(&e);
            if sec.check_arc(&a).is_ok() {
                return Ok(a);
            }
        }
    }
    Err(KinematicsError::InvalidSetting {
        name: "sampling",
        value: MAX_REJECTIONS as Real,
        reason: "tendon sampling found no in-limit lengths in this many draws",
    }
    .at_section(i))
}

/// The unit-cube coordinates of grid point `index` with `k` points per axis.
fn grid_unit(index: usize, k: usize, sections: usize) -> Vec<[Real; 3]> {
    let mut rest = index;
    (0..sections)
        .map(|_| {
            let mut f = [0.0; 3];
            for v in &mut f {
                *v = ((rest % k) as Real + 0.5) / k as Real;
                rest /= k;
            }
            f
        })
        .collect()
}

impl Workspace {
    /// Samples the workspace of `robot` (see the [module docs](self)). Runs on the current
    /// rayon thread pool; the result does not depend on its size.
    ///
    /// # Errors
    /// [`KinematicsError::InvalidSetting`] for settings out of their domain, or when tendon
    /// sampling rejects [`MAX_REJECTIONS`] draws in a row (a robot whose limits fill almost
    /// none of its tendon box).
    ///
    /// ```
    /// use cc_kinematics::Robot;
    /// use cc_kinematics::workspace::{Workspace, WorkspaceSettings};
    ///
    /// let robot = Robot::origami_arm();
    /// let ws = Workspace::sample(&robot, &WorkspaceSettings { samples: 2000, ..Default::default() })?;
    /// assert_eq!(ws.points.len(), 2000);
    /// assert!(ws.points.iter().all(|p| ws.bounds.contains(p)));
    /// assert_eq!(ws.voxels.iter().map(|v| v.count).sum::<usize>(), 2000);
    /// # Ok::<(), cc_kinematics::KinematicsError>(())
    /// ```
    pub fn sample(robot: &Robot, settings: &WorkspaceSettings) -> Result<Self, KinematicsError> {
        settings.validate()?;
        let n = robot.section_count();
        let (total, grid_k) = match settings.sampling {
            Sampling::Grid => {
                let dims = 3 * n as u32;
                let mut k =
                    ((settings.samples as Real).powf(1.0 / dims as Real).floor() as usize).max(2);
                // Floating-point roots may be one off either way.
                while k.checked_pow(dims).is_some_and(|t| t > settings.samples) && k > 2 {
                    k -= 1;
                }
                while (k + 1)
                    .checked_pow(dims)
                    .is_some_and(|t| t <= settings.samples)
                {
                    k += 1;
                }
                let total = k.checked_pow(dims).filter(|t| *t <= MAX_SAMPLES).ok_or(
                    KinematicsError::InvalidSetting {
                        name: "samples",
                        value: settings.samples as Real,
                        reason: "the grid of 2 points per axis is larger than 100000000",
                    },
                )?;
                (total, k)
            }
            _ => (settings.samples, 0),
        };
        let boxes = match settings.sampling {
            Sampling::Tendon => tendon_boxes(robot)?,
            _ => Vec::new(),
        };
        let blocks = total.div_ceil(BLOCK);
        let parts: Vec<Result<Block, KinematicsError>> = (0..blocks)
            .into_par_iter()
            .map(|b| {
                let range = b * BLOCK..((b + 1) * BLOCK).min(total);
                let mut rng = StdRng::seed_from_u64(
                    settings.seed ^ (b as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15),
                );
                let mut pts = Vec::with_capacity(range.len());
                let mut dirs = Vec::with_capacity(range.len());
                let mut q = vec![crate::ArcParams::new(0.0, 0.0, 0.0); n];
                for index in range {
                    let tip = match settings.sampling {
                        Sampling::Arc => {
                            // As `Robot::configuration_from_unit` of uniform numbers, without
                            // its allocations.
                            for (a, sec) in q.iter_mut().zip(robot.sections()) {
                                let f: [Real; 3] = rng.random();
                                let s = sec.length_min + f[0] * (sec.length_max - sec.length_min);
                                *a = crate::ArcParams::from_bend_angle(
                                    s,
                                    f[1] * sec.bend_limit_at(s),
                                    std::f64::consts::TAU * f[2],
                                );
                            }
                            robot.tip_pose(&q)?
                        }
                        Sampling::Grid => robot.tip_pose(
                            &robot.configuration_from_unit(&grid_unit(index, grid_k, n))?,
                        )?,
                        Sampling::Tendon => {
                            // Each section's arc and limits depend on its own three lengths
                            // only, so redrawing a section until it is in its limits gives
                            // the same distribution as redrawing all of them together.
                            for (i, (b, a)) in boxes.iter().zip(q.iter_mut()).enumerate() {
                                *a = tendon_draw(robot, i, b, &mut rng)?;
                            }
                            robot.tip_pose(&q)?
                        }
                    };
                    let p = tip.translation.vector;
                    pts.push([p.x, p.y, p.z]);
                    dirs.push(direction_bin(&(tip.rotation * Vec3::z())));
                }
                Ok((pts, dirs))
            })
            .collect();
        let mut points = Vec::with_capacity(total);
        let mut directions = Vec::with_capacity(total);
        for part in parts {
            let (p, d) = part?;
            points.extend(p);
            directions.extend(d);
        }
        let mut bounds = Bounds {
            min: [Real::INFINITY; 3],
            max: [Real::NEG_INFINITY; 3],
        };
        for p in &points {
            for (k, x) in p.iter().enumerate() {
                bounds.min[k] = bounds.min[k].min(*x);
                bounds.max[k] = bounds.max[k].max(*x);
            }
        }
        let voxels = voxelise(&points, &directions, settings.voxel);
        Ok(Self {
            settings: WorkspaceSettings {
                samples: total,
                ..*settings
            },
            points,
            directions,
            bounds,
            voxels,
        })
    }

    /// The occupied volume: voxel count × edge³, m³.
    pub fn volume(&self) -> Real {
        self.voxels.len() as Real * self.settings.voxel.powi(3)
    }

    /// The voxel that holds `p`, if any sample reached it.
    pub fn voxel_at(&self, p: &[Real; 3]) -> Option<&Voxel> {
        let index = voxel_index(p, self.settings.voxel);
        self.voxels
            .binary_search_by(|v| v.index.cmp(&index))
            .ok()
            .map(|i| &self.voxels[i])
    }

    /// The voxels `plane` passes through (a voxel whose cube the plane meets), with their
    /// centres in the plane's coordinates (see [`CrossSection::axes`]).
    ///
    /// # Errors
    /// [`KinematicsError::InvalidSetting`] for a zero or non-finite normal or point.
    pub fn cross_section(&self, plane: &Plane) -> Result<CrossSection, KinematicsError> {
        for (name, v) in [("plane.point", plane.point), ("plane.normal", plane.normal)] {
            for x in v {
                param::finite(name, x).map_err(invalid)?;
            }
        }
        let n = Vec3::from(plane.normal);
        let len = n.norm();
        if len == 0.0 {
            return Err(KinematicsError::InvalidSetting {
                name: "plane.normal",
                value: 0.0,
                reason: "must not be zero",
            });
        }
        let n = n / len;
        // In-plane axes: for a normal along y, (x, z); along z, (x, y); otherwise the world
        // axis least aligned with the normal, made orthogonal, and its cross product.
        let u = if n.x.abs() < 0.9 {
            (Vec3::x() - n * n.x).normalize()
        } else {
            (Vec3::y() - n * n.y).normalize()
        };
        let v = if n.y.abs() > 0.9 {
            // x–z plane: v = z (right-handed viewing along ±y does not matter for a map).
            (Vec3::z() - n * n.z - u * u.z).normalize()
        } else {
            n.cross(&u)
        };
        let o = Vec3::from(plane.point);
        let h = 0.5 * self.settings.voxel;
        // The cube of half-edge h around c meets the plane iff |n·(c − o)| ≤ h (|nx|+|ny|+|nz|).
        let reach = h * (n.x.abs() + n.y.abs() + n.z.abs());
        let cells = self
            .voxels
            .iter()
            .filter_map(|vx| {
                let d = Vec3::from(vx.center) - o;
                (n.dot(&d).abs() <= reach).then(|| ([u.dot(&d), v.dot(&d)], *vx))
            })
            .collect();
        Ok(CrossSection {
            plane: *plane,
            axes: [[u.x, u.y, u.z], [v.x, v.y, v.z]],
            cells,
        })
    }
}

fn voxel_index(p: &[Real; 3], edge: Real) -> [i64; 3] {
    p.map(|x| (x / edge).floor() as i64)
}

/// Counts and direction masks per voxel, sorted by index: the samples' `(index, direction)`
/// pairs sorted in parallel, then counted run by run.
fn voxelise(points: &[[Real; 3]], directions: &[u8], edge: Real) -> Vec<Voxel> {
    let mut keys: Vec<([i64; 3], u8)> = points
        .par_iter()
        .zip(directions.par_iter())
        .map(|(p, &d)| (voxel_index(p, edge), d))
        .collect();
    keys.par_sort_unstable();
    let mut voxels: Vec<Voxel> = Vec::new();
    let mut mask = 0u128;
    for (k, (index, d)) in keys.iter().enumerate() {
        match voxels.last_mut() {
            Some(v) if v.index == *index => v.count += 1,
            _ => {
                if let Some(v) = voxels.last_mut() {
                    v.dexterity = mask.count_ones() as Real / DIRECTION_BINS as Real;
                }
                mask = 0;
                voxels.push(Voxel {
                    index: *index,
                    center: index.map(|i| (i as Real + 0.5) * edge),
                    count: 1,
                    dexterity: 0.0,
                });
            }
        }
        mask |= 1u128 << d;
        if k + 1 == keys.len()
            && let Some(v) = voxels.last_mut()
        {
            v.dexterity = mask.count_ones() as Real / DIRECTION_BINS as Real;
        }
    }
    voxels
}
