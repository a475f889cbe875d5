//! Desired paths: chains of constant-curvature segments `{S_i, K_i, Φ_i}`.
//!
//! A path starts at the robot's base frame, heading along its `+z` axis, and chains its
//! segments like sections without connectors: segment `i` is the arc `(S_i, K_i, Φ_i)` of
//! [`cc_kinematics::arc`] from the end frame of segment `i − 1`. Lengths in metres,
//! curvature in 1/m, directions in radians.

use crate::error::PlanError;
use cc_kinematics::param;
use cc_kinematics::{ArcParams, Point, Pose, Real, Robot, SectionShape, Vec3};
use serde::{Deserialize, Serialize};

/// One segment of a desired path.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PathSegment {
    /// Arc length `S`, m (> 0).
    pub length: Real,
    /// Curvature `K`, 1/m (signed: negative bends toward `Φ + π`).
    pub curvature: Real,
    /// Bending direction `Φ`, rad.
    pub direction: Real,
}

impl PathSegment {
    fn arc(&self) -> ArcParams {
        ArcParams::new(self.length, self.curvature, self.direction)
    }
}

/// A validated desired path in the robot's base frame.
#[derive(Clone, Debug, PartialEq)]
pub struct DesiredPath {
    segments: Vec<PathSegment>,
    /// Start frame of every segment, and the end frame of the last (base frame = identity).
    frames: Vec<Pose>,
    /// Cumulative arc length at the start of every segment, and the total at the end.
    starts: Vec<Real>,
}

impl DesiredPath {
    /// Validates the segments against the robot: positive finite lengths, finite numbers,
    /// and curvatures every module can realise (`|K| ≤ curvature_max` where set, and
    /// `|K| · length_min ≤ bend_max`, so that a module at its shortest can follow the segment).
    pub fn new(segments: Vec<PathSegment>, robot: &Robot) -> Result<Self, PlanError> {
        if segments.is_empty() {
            return Err(PlanError::EmptyPath);
        }
        for (i, s) in segments.iter().enumerate() {
            let segment = |e: param::InvalidParameter| PlanError::Segment {
                index: i,
                reason: e.to_string(),
            };
            param::positive("length", s.length).map_err(segment)?;
            param::finite("curvature", s.curvature).map_err(segment)?;
            param::finite("direction", s.direction).map_err(segment)?;
            for (m, sec) in robot.sections().iter().enumerate() {
                let k = s.curvature.abs();
                if let Some(kmax) = sec.curvature_max
                    && k > kmax
                {
                    return Err(PlanError::Segment {
                        index: i,
                        reason: format!(
                            "curvature {k} 1/m exceeds module {m}'s curvature_max {kmax}"
                        ),
                    });
                }
                if k * sec.length_min > sec.bend_max {
                    return Err(PlanError::Segment {
                        index: i,
                        reason: format!(
                            "curvature {k} 1/m needs a bend of {} rad on module {m} at its shortest, beyond bend_max {}",
                            k * sec.length_min,
                            sec.bend_max
                        ),
                    });
                }
            }
        }
        let mut frames = vec![Pose::identity()];
        let mut starts = vec![0.0];
        for s in &segments {
            let last = frames[frames.len() - 1];
            frames.push(last * s.arc().transform());
            starts.push(starts[starts.len() - 1] + s.length);
        }
        Ok(Self {
            segments,
            frames,
            starts,
        })
    }

    /// The segments.
    pub fn segments(&self) -> &[PathSegment] {
        &self.segments
    }

    /// Total arc length, m.
    pub fn length(&self) -> Real {
        self.starts[self.starts.len() - 1]
    }

    /// Cumulative arc length at the start of segment `i` (and the total for `i = n`), m.
    pub fn segment_start(&self, i: usize) -> Real {
        self.starts[i.min(self.segments.len())]
    }

    /// Index of the segment containing arc length `t` (the last one beyond the end).
    pub fn segment_at(&self, t: Real) -> usize {
        let n = self.segments.len();
        (0..n).find(|&i| t < self.starts[i + 1]).unwrap_or(n - 1)
    }

    /// The path frame at arc length `t` (clamped to `[0, length]`; beyond the end the last
    /// segment is extended along its arc), base frame.
    pub fn frame_at(&self, t: Real) -> Pose {
        let t = t.max(0.0);
        let i = self.segment_at(t);
        let s = &self.segments[i];
        let local = s.arc().to_exp().sub_arc(t - self.starts[i]);
        self.frames[i] * local.transform()
    }

    /// The path point at arc length `t`, m.
    pub fn point_at(&self, t: Real) -> Point {
        self.frame_at(t).translation.vector.into()
    }

    /// Distance (m) from a point to the path: the minimum over segments of the distance to
    /// each arc, computed in closed form in the arc's plane.
    pub fn distance(&self, p: &Point) -> Real {
        self.segments
            .iter()
            .zip(&self.frames)
            .map(|(s, f)| arc_distance(s, &(f.inverse() * p)))
            .fold(Real::INFINITY, Real::min)
    }
}

/// Distance from `p` (in the segment's start frame) to the segment's arc.
///
/// Written without the radius `ρ = 1/κ`: for a nearly straight arc `ρ` is huge, and
/// `ρ − ρ cos α` or `|p − c| − ρ` would lose `ε ρ` (1.7e-11 m at `κ = 1.3e-5` 1/m).
fn arc_distance(s: &PathSegment, p: &Point) -> Real {
    let a = s.arc().canonical();
    let (k, phi, len) = (a.curvature, a.bend_direction, a.length);
    if k * len < 1e-9 {
        // Straight: distance to the segment from the origin along z.
        let z = p.z.clamp(0.0, len);
        return (p.coords - Vec3::new(0.0, 0.0, z)).norm();
    }
    // In-plane coordinates: x' toward φ, z; out-of-plane y'.
    let (sin, cos) = phi.sin_cos();
    let xp = p.x * cos + p.y * sin;
    let yp = -p.x * sin + p.y * cos;
    // The circle has its centre at (ρ, 0) in (x', z) and passes through the origin; the arc
    // runs from the origin through the angle θ = κ len about the centre. The point's angle
    // about the centre, from the origin's side, is atan2(z, ρ − x') = atan2(κ z, 1 − κ x'),
    // taken in [0, 2π) so that arcs beyond a half turn are covered.
    let theta = k * len;
    let alpha = (k * p.z)
        .atan2(1.0 - k * xp)
        .rem_euclid(std::f64::consts::TAU);
    let d_in = if (0.0..=theta).contains(&alpha) {
        // The nearest point of the circle (along the ray from the centre) is on the arc:
        // | |p − c| − ρ | = |x'² + z² − 2ρ x'| / (|p − c| + ρ), scaled by κ.
        let kr = ((1.0 - k * xp).powi(2) + (k * p.z).powi(2)).sqrt();
        ((k * (xp * xp + p.z * p.z) - 2.0 * xp) / (1.0 + kr)).abs()
    } else {
        Real::INFINITY
    };
    // Otherwise the nearest point is an end: (2 sin²(θ/2)/κ, sin θ / κ) and the origin.
    let half = (0.5 * theta).sin();
    let end = ((xp - 2.0 * half * half / k).powi(2) + (p.z - theta.sin() / k).powi(2)).sqrt();
    let start = (xp * xp + p.z * p.z).sqrt();
    let d = d_in.min(end).min(start);
    (d * d + yp * yp).sqrt()
}
