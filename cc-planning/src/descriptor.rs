//! The chord-histogram descriptor of an arm shape (Mao & Xiao; section 5.2.4).
//!
//! # Definition
//! 1. Sample the backbone of the wrapping sections at `points_per_section + 1` equally
//!    spaced arc lengths per section (both ends; the connectors between sections are rigid
//!    and carry no samples of their own): points `p_i` with unit tangents `t_i`, in arm order.
//! 2. Every pair `i < j` is a chord `c = p_j − p_i` of length `d = |c|` and two angles
//!    `α_i = ∠(t_i, c)`, `α_j = ∠(t_j, c)`, both in `[0, π]`. A straight arm gives
//!    `α_i = α_j = 0`; a circular arc gives `α_i = α_j` = half the arc's turn.
//! 3. The chords vote into a 3-D histogram over `d ∈ [0, max_length]` (`length_bins` bins;
//!    longer chords go to the last bin) × `α_i` × `α_j` (`angle_bins` bins each over
//!    `[0, π]`), with trilinear soft binning (a chord splits its vote between the two
//!    nearest bin centres along each axis), so that a small change of shape changes the
//!    descriptor a little, not a bin at a time.
//! 4. Chords of several wraps of one object accumulate into one histogram (section 5.2.6);
//!    the descriptor is the histogram divided by its number of chords (it sums to 1).
//!
//! Bin `(l, a, b)` is element `(l · angle_bins + a) · angle_bins + b`. Lengths are absolute
//! (metres), because object size is part of what tells the classes apart ("differ in
//! lengths due to their dimensions", section 5.2.8); `max_length` defaults to the summed
//! maximum lengths of the wrapping sections, a property of the arm, not of the object.

use crate::error::PlanError;
use cc_kinematics::param;
use cc_kinematics::{ArcParams, Real, Robot, Vec3};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Descriptor resolution.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct DescriptorSettings {
    /// Backbone intervals per section (points per section minus one).
    pub points_per_section: usize,
    /// Chord-length bins.
    pub length_bins: usize,
    /// Bins per angle.
    pub angle_bins: usize,
}

impl Default for DescriptorSettings {
    fn default() -> Self {
        Self {
            points_per_section: 10,
            length_bins: 8,
            angle_bins: 6,
        }
    }
}

impl DescriptorSettings {
    /// Length of the descriptor vector.
    pub fn len(&self) -> usize {
        self.length_bins * self.angle_bins * self.angle_bins
    }

    /// Whether the descriptor would be empty (never for valid settings).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    fn validate(&self) -> Result<(), PlanError> {
        for (name, v) in [
            ("points_per_section", self.points_per_section),
            ("length_bins", self.length_bins),
            ("angle_bins", self.angle_bins),
        ] {
            if v == 0 || v > 1000 {
                return Err(PlanError::Setting {
                    name,
                    value: v as Real,
                    reason: "must be in 1..=1000",
                });
            }
        }
        Ok(())
    }
}

/// A chord histogram being accumulated.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ChordHistogram {
    settings: DescriptorSettings,
    max_length: Real,
    counts: Vec<Real>,
    chords: usize,
}

impl ChordHistogram {
    /// An empty histogram with chord lengths binned over `[0, max_length]` (m).
    pub fn new(settings: DescriptorSettings, max_length: Real) -> Result<Self, PlanError> {
        settings.validate()?;
        param::positive("max_length", max_length)?;
        Ok(Self {
            settings,
            max_length,
            counts: vec![0.0; settings.len()],
            chords: 0,
        })
    }

    /// An empty histogram for the wrapping sections `first..` of `robot` (the default
    /// `max_length`: their summed maximum lengths).
    pub fn for_robot(
        settings: DescriptorSettings,
        robot: &Robot,
        first: usize,
    ) -> Result<Self, PlanError> {
        let l: Real = robot
            .sections()
            .iter()
            .skip(first)
            .map(|s| s.length_max)
            .sum();
        Self::new(settings, l)
    }

    /// Adds the chords of the shape `q` of `robot`, sampling sections `first..`.
    pub fn add_shape(
        &mut self,
        robot: &Robot,
        q: &[ArcParams],
        first: usize,
    ) -> Result<(), PlanError> {
        let per = self.settings.points_per_section;
        let samples = robot.backbone(q, per)?;
        let pts: Vec<(Vec3, Vec3)> = samples
            .iter()
            .filter(|s| s.section >= first)
            .map(|s| {
                let r = s.pose.rotation.matrix();
                (s.pose.translation.vector, r.column(2).into_owned())
            })
            .collect();
        for i in 0..pts.len() {
            for j in i + 1..pts.len() {
                let c = pts[j].0 - pts[i].0;
                let d = c.norm();
                if d < 1e-12 {
                    continue; // coincident samples (a zero-length connector)
                }
                let u = c / d;
                let ai = pts[i].1.dot(&u).clamp(-1.0, 1.0).acos();
                let aj = pts[j].1.dot(&u).clamp(-1.0, 1.0).acos();
                self.vote(d, ai, aj);
            }
        }
        Ok(())
    }

    /// Adds one chord of length `d` (m) and angles `ai`, `aj` (rad).
    fn vote(&mut self, d: Real, ai: Real, aj: Real) {
        let (nl, na) = (self.settings.length_bins, self.settings.angle_bins);
        let axes = [
            soft(d / self.max_length * nl as Real, nl),
            soft(ai / PI * na as Real, na),
            soft(aj / PI * na as Real, na),
        ];
        for &(l, wl) in &axes[0] {
            for &(a, wa) in &axes[1] {
                for &(b, wb) in &axes[2] {
                    self.counts[(l * na + a) * na + b] += wl * wa * wb;
                }
            }
        }
        self.chords += 1;
    }

    /// Number of chords accumulated.
    pub fn chords(&self) -> usize {
        self.chords
    }

    /// The descriptor: counts divided by the number of chords (all zeros when empty).
    pub fn descriptor(&self) -> Vec<Real> {
        let n = self.chords.max(1) as Real;
        self.counts.iter().map(|c| c / n).collect()
    }

    /// The settings.
    pub fn settings(&self) -> &DescriptorSettings {
        &self.settings
    }

    /// Upper end of the chord-length bins, m.
    pub fn max_length(&self) -> Real {
        self.max_length
    }
}

/// Soft binning of a coordinate `x` in bin units over `n` bins: the two nearest bin centres
/// and their weights (clamped at the ends).
fn soft(x: Real, n: usize) -> [(usize, Real); 2] {
    let c = (x - 0.5).clamp(0.0, (n - 1) as Real);
    let lo = c.floor() as usize;
    let hi = (lo + 1).min(n - 1);
    let w = c - lo as Real;
    [(lo, 1.0 - w), (hi, w)]
}
