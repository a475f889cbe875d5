//! The SoRoSim static-equilibrium format of opencr-mujoco's spring-steel rod, read and mapped
//! onto this crate's conventions.
//!
//! # Format (`SpringSteelRod_statics.csv`)
//! * Row 1: `rowLabel, gravity, mid_wrench, tip_wrench, seg1_s01..seg1_s07, seg2_s01..seg2_s07`.
//! * Row 2: `arclength`, three zeros, then the normalised arc length of each station within
//!   its half of the rod: the 7 Gauss–Lobatto points `0, 0.0469, …, 1` twice (the halves meet
//!   at mid-length, which appears as `seg1_s07` and `seg2_s01`).
//! * Then 6 rows per shape, labelled `EulX_sNNN, EulY_sNNN, EulZ_sNNN, Px_sNNN, Py_sNNN,
//!   Pz_sNNN`.
//!
//! # Conventions, confirmed from the data (see `tests/fixtures/README.md`)
//! * **Frame.** Rod clamped at the origin along `+x`; the body `x` axis is the tangent.
//! * **Euler angles.** `R = Rx(EulX) · Ry(EulY) · Rz(EulZ)` (intrinsic x–y′–z″): its first
//!   column matches the tangent of the positions to the rounding of the data (median 1.7 mrad
//!   over all 7000 stations), every other order is off by 0.04–0.08 rad (median).
//! * **Wrenches.** In the `mid_wrench` and `tip_wrench` columns the `Eul` rows are a moment
//!   (N m) and the `P` rows a force (N), both in the world frame, applied at the backbone
//!   point: the curvature at the tip equals `Rᵀ M_tip / EI` (fit factor 0.997), the jump of
//!   curvature across mid-length equals `−Rᵀ M_mid / EI` (0.997), and the curvature at the
//!   base equals the moment of both wrenches and of gravity about the base (1.001); reading
//!   the moments in the body frame (0.87) or the P rows as moments (0.008) fails.
//! * **Gravity.** The `P` rows of the `gravity` column, m/s² (all of norm 9.81), acting on
//!   ρA = 7870 · π (0.8 mm)² kg/m; leaving it out breaks the base balance (median error 8×).
//!
//! [`SorosimShape::load_case`] and [`robot`] put these on this crate's rod, whose body `z` is
//! the tangent: the robot's base is rotated by [`base_pose`], and [`file_rotation`] maps a
//! backbone frame back to the file's Euler convention.

use cc_kinematics::nalgebra::{Matrix3, Rotation3, Vector3};
use cc_kinematics::{Pose, Real, Vec3};

use crate::error::MechanicsError;
use crate::load::{LoadCase, PointWrench};
use crate::robot::ElasticRobot;

/// Length of the rod, m.
pub const ROD_LENGTH: Real = 0.6;

/// One station: arc length from the base (m), position (m) and Euler angles (rad), file frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SorosimStation {
    /// Arc length from the base, m.
    pub s: Real,
    /// Position, m, file frame.
    pub position: Vec3,
    /// `(EulX, EulY, EulZ)`, rad: `R = Rx Ry Rz`.
    pub euler: Vec3,
}

impl SorosimStation {
    /// The station's rotation in the file frame (body `x` = tangent).
    pub fn rotation(&self) -> Rotation3<Real> {
        let r = |axis: Vector3<Real>, a: Real| {
            Rotation3::from_axis_angle(&cc_kinematics::nalgebra::Unit::new_unchecked(axis), a)
        };
        r(Vector3::x(), self.euler.x)
            * r(Vector3::y(), self.euler.y)
            * r(Vector3::z(), self.euler.z)
    }
}

/// One static shape and its loads (file frame).
#[derive(Clone, Debug, PartialEq)]
pub struct SorosimShape {
    /// Shape number from the row labels (1-based).
    pub number: usize,
    /// Gravitational acceleration, m/s².
    pub gravity: Vec3,
    /// Force at mid-length, N.
    pub mid_force: Vec3,
    /// Moment at mid-length, N m.
    pub mid_moment: Vec3,
    /// Force at the tip, N.
    pub tip_force: Vec3,
    /// Moment at the tip, N m.
    pub tip_moment: Vec3,
    /// The 14 stations, base first (mid-length twice).
    pub stations: Vec<SorosimStation>,
}

impl SorosimShape {
    /// The loads on [`robot`]: gravity, the mid-length wrench at `s = 0.3 m`, the tip wrench.
    pub fn load_case(&self) -> LoadCase {
        LoadCase {
            tensions: Vec::new(),
            gravity: self.gravity,
            wrenches: vec![
                PointWrench::along(0, 0.5 * ROD_LENGTH, self.mid_force, self.mid_moment),
                PointWrench::at_tip(self.tip_force, self.tip_moment),
            ],
            masses: Vec::new(),
        }
    }

    /// The tip station.
    pub fn tip(&self) -> &SorosimStation {
        &self.stations[self.stations.len() - 1]
    }
}

/// The parsed file.
#[derive(Clone, Debug, PartialEq)]
pub struct SorosimData {
    /// Normalised station positions within each half (row 2).
    pub station_fractions: Vec<Real>,
    /// The shapes, in file order.
    pub shapes: Vec<SorosimShape>,
}

/// Our body frame (`z` tangent) → the file's body frame (`x` tangent): columns are the
/// file's body axes in ours, `x_file = z`, `y_file = x`, `z_file = y`.
fn q() -> Matrix3<Real> {
    Matrix3::new(0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0)
}

/// The base pose that puts this crate's rod (tangent `z`) along the file's `+x` with the
/// file's base frame: `R_base = Qᵀ`.
pub fn base_pose() -> Pose {
    Pose::from_parts(
        Vec3::zeros().into(),
        Rotation3::from_matrix_unchecked(q().transpose()),
    )
}

/// The rod of the file on [`base_pose`]: [`ElasticRobot::spring_steel_rod`] along `+x`.
pub fn robot() -> ElasticRobot {
    ElasticRobot::spring_steel_rod()
        .with_base(base_pose())
        .unwrap_or_else(|e| unreachable!("the base pose is a rotation: {e}"))
}

/// A backbone rotation of this crate (body `z` tangent) in the file's convention (body `x`).
pub fn file_rotation(r: &Rotation3<Real>) -> Rotation3<Real> {
    Rotation3::from_matrix_unchecked(r.matrix() * q())
}

/// Parses the CSV text.
///
/// # Errors
/// [`MechanicsError::Format`] with the 1-based line for a missing or wrong label, a wrong
/// number of columns or a number that does not parse.
pub fn parse(text: &str) -> Result<SorosimData, MechanicsError> {
    let bad = |line: usize, reason: String| MechanicsError::Format { line, reason };
    let rows: Vec<(usize, Vec<&str>)> = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(i, l)| (i + 1, l.split(',').map(str::trim).collect()))
        .collect();
    let (hl, header) = rows.first().ok_or_else(|| bad(1, "empty file".into()))?;
    if header.len() != 18
        || header[0] != "rowLabel"
        || header[1] != "gravity"
        || header[2] != "mid_wrench"
        || header[3] != "tip_wrench"
    {
        return Err(bad(
            *hl,
            "expected `rowLabel,gravity,mid_wrench,tip_wrench` and 14 stations".into(),
        ));
    }
    let number = |line: usize, s: &str| -> Result<Real, MechanicsError> {
        s.parse::<Real>()
            .map_err(|_| bad(line, format!("`{s}` is not a number")))
    };
    let (al, arc) = rows
        .get(1)
        .ok_or_else(|| bad(2, "missing arclength row".into()))?;
    if arc.len() != 18 || arc[0] != "arclength" {
        return Err(bad(*al, "expected the `arclength` row".into()));
    }
    let fractions: Vec<Real> = arc[4..11]
        .iter()
        .map(|s| number(*al, s))
        .collect::<Result<_, _>>()?;
    let body = &rows[2..];
    if !body.len().is_multiple_of(6) {
        return Err(bad(
            body.last().map_or(3, |r| r.0),
            "the shape rows are not a multiple of 6".into(),
        ));
    }
    let labels = ["EulX", "EulY", "EulZ", "Px", "Py", "Pz"];
    let mut shapes = Vec::with_capacity(body.len() / 6);
    for chunk in body.chunks(6) {
        let mut vals = [[0.0; 17]; 6];
        let mut num = 0;
        for (k, (line, cells)) in chunk.iter().enumerate() {
            if cells.len() != 18 {
                return Err(bad(*line, format!("{} columns, 18 expected", cells.len())));
            }
            let (label, suffix) = cells[0]
                .split_once("_s")
                .ok_or_else(|| bad(*line, format!("label `{}`", cells[0])))?;
            if label != labels[k] {
                return Err(bad(
                    *line,
                    format!("label `{label}`, `{}` expected", labels[k]),
                ));
            }
            let n: usize = suffix
                .parse()
                .map_err(|_| bad(*line, format!("shape number `{suffix}`")))?;
            if k == 0 {
                num = n;
            } else if n != num {
                return Err(bad(*line, format!("shape {n} inside shape {num}")));
            }
            for c in 0..17 {
                vals[k][c] = number(*line, cells[c + 1])?;
            }
        }
        let v = |col: usize, rows: [usize; 3]| {
            Vec3::new(vals[rows[0]][col], vals[rows[1]][col], vals[rows[2]][col])
        };
        let (eul, pos) = ([0, 1, 2], [3, 4, 5]);
        let stations = (0..14)
            .map(|k| {
                let half = (k / 7) as Real;
                SorosimStation {
                    s: 0.5 * ROD_LENGTH * (half + fractions[k % 7]),
                    position: v(3 + k, pos),
                    euler: v(3 + k, eul),
                }
            })
            .collect();
        shapes.push(SorosimShape {
            number: num,
            gravity: v(0, pos),
            mid_force: v(1, pos),
            mid_moment: v(1, eul),
            tip_force: v(2, pos),
            tip_moment: v(2, eul),
            stations,
        });
    }
    Ok(SorosimData {
        station_fractions: fractions,
        shapes,
    })
}
