//! Simulated sensor datasets of one module, the method of section 4.2.2: a spiral sweep,
//! sensor features from the models of this crate, labels from the forward model, and
//! external-load cases as in section 4.2.4. The sweep, fabrication spread, noise and load cases
//! are parameters ([`DatasetSettings`]); the dissertation's test sweep and curvature templates
//! are in `cc_toolkit::reproduce::sensing`.
//!
//! # The simulated experiment
//! For each commanded arc `q_c` of the sweep ([`SpiralSweep`]):
//! 1. the controller winds the cables to the **nominal** model's lengths
//!    `l = TendonMap(nominal section)(q_c)`; the encoders count them ([`Encoder::counts`],
//!    quantized, zeroed at the straight fully extended module);
//! 2. the module takes the shape those cable lengths give on **its own, as-built** geometry
//!    (tendon radius and spool diameter drawn once per module from
//!    [`FabricationSpread`]), plus a small per-sample shape disturbance
//!    ([`NoiseSettings::shape_length`], [`NoiseSettings::shape_bend`]) standing in for the
//!    origami body's hysteresis and compliance. That shape is the **label** (what the motion
//!    capture measured; the forward model gives it exactly);
//! 3. the magnetometer reads the exact cylinder field at its as-built placement
//!    ([`SensorPlacement`], magnet offset, tilt and remanence drawn per module), with noise,
//!    saturation and LSB ([`Magnetometer`]), through the robot's moving average
//!    ([`MovingAverage`]) along the time series.
//!
//! Under an **external load** ([`LoadCases`]), the module starts at a commanded arc
//! `(s_c, θ_c, φ_c)` and is pushed onto a curvature template: the encoders keep the commanded
//! lengths (the inner cables go slack, [`crate::cable_slack`]), while the body and the magnet
//! take the template's arc `(s_c, θ_t, φ_c)`. Each template is read `repeats` times, each
//! after a 10 s wait (the moving average then holds only readings of the static field).
//!
//! # Timing
//! Section 4.2.2: 50 ms between points while `φ` advances, 5 s when the length changes
//! "significantly from 0.15 to 0.12 m", about 15 minutes in all. The default sweep
//! ([`SpiralSweep::default`]) has two passes, each climbing four length levels 0.12 → 0.15 m
//! (10 mm apart) with nine turns of `φ` per level (239 points per turn, a 1.506° step) while
//! `θ` spirals once between π/9 and π/4; the second pass is offset by half a step in `φ` and
//! runs `θ` the other way. That is 2 passes × 4 levels × 9 turns × 239 points = 17 208
//! points: 860.4 s of 50 ms steps plus two 5 s waits (one before each pass), 870.4 s or
//! 14.5 minutes.
//!
//! ```
//! use cc_sensing::SpiralSweep;
//!
//! let sweep = SpiralSweep::default();
//! assert_eq!(sweep.len(), 2 * 4 * 9 * 239);
//! assert_eq!(sweep.len(), 17_208);
//! let points = sweep.points()?;
//! let end = points[points.len() - 1].time + sweep.point_period;
//! assert!((end - (17_208.0 * 0.05 + 2.0 * 5.0)).abs() < 1e-9);
//! # Ok::<(), cc_sensing::SensingError>(())
//! ```
//!
//! # Files
//! CSV with a header row ([`Dataset::write_csv`], [`Dataset::read_csv`]), one row per
//! [`Sample`], columns named after its fields with units (`s_m`, `bx_t`, …).

use crate::encoder::Encoder;
use crate::error::SensingError;
use crate::magnetometer::{Magnetometer, MovingAverage};
use crate::placement::SensorPlacement;
use cc_kinematics::param::{finite, non_negative, positive};
use cc_kinematics::{ArcParams, ExpCoords, Real, Section, TendonMap, Vec3};
use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_4, PI, TAU};
use std::path::Path;

/// Which sensor readings a regressor sees.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum FeatureSet {
    /// The three encoder counts.
    Encoder,
    /// The three filtered magnetometer axes.
    Magnet,
    /// Both (six features).
    Both,
}

impl FeatureSet {
    /// All three, in the dissertation's order.
    pub const ALL: [Self; 3] = [Self::Encoder, Self::Magnet, Self::Both];

    /// Number of features.
    pub fn len(self) -> usize {
        match self {
            Self::Encoder | Self::Magnet => 3,
            Self::Both => 6,
        }
    }

    /// Always false (every set has features); for clippy's `len_without_is_empty`.
    pub fn is_empty(self) -> bool {
        false
    }

    /// Short name: `encoder`, `magnet`, `both`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Encoder => "encoder",
            Self::Magnet => "magnet",
            Self::Both => "both",
        }
    }

    /// The features of `sample` (counts, then tesla), written into `out[..self.len()]`.
    #[inline]
    pub fn extract(self, sample: &Sample, out: &mut [Real; 6]) {
        let e = [
            sample.enc1 as Real,
            sample.enc2 as Real,
            sample.enc3 as Real,
        ];
        let b = [sample.bx_t, sample.by_t, sample.bz_t];
        match self {
            Self::Encoder => out[..3].copy_from_slice(&e),
            Self::Magnet => out[..3].copy_from_slice(&b),
            Self::Both => {
                out[..3].copy_from_slice(&e);
                out[3..].copy_from_slice(&b);
            }
        }
    }
}

/// How a sample was taken.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum SampleKind {
    /// A point of the spiral sweep (no external load).
    Sweep,
    /// A module pushed onto a curvature template.
    Load,
}

/// One row of a dataset: features and label. SI units, counts as integers.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sample {
    /// Module index (fabrication draw).
    pub module: u32,
    /// Sweep point or load case.
    pub kind: SampleKind,
    /// Time since the start of the run, s.
    pub time_s: Real,
    /// Label: arc length `s`, m.
    pub s_m: Real,
    /// Label: bending angle `θ ≥ 0`, rad.
    pub theta_rad: Real,
    /// Label: bending direction `φ ∈ [0, 2π)`, rad.
    pub phi_rad: Real,
    /// Encoder count of tendon 1 (positive = cable reeled in).
    pub enc1: i64,
    /// Encoder count of tendon 2.
    pub enc2: i64,
    /// Encoder count of tendon 3.
    pub enc3: i64,
    /// Filtered magnetometer reading, sensor x axis, T.
    pub bx_t: Real,
    /// Filtered magnetometer reading, sensor y axis, T.
    pub by_t: Real,
    /// Filtered magnetometer reading, sensor z axis, T.
    pub bz_t: Real,
}

impl Sample {
    /// The label as arc parameters.
    pub fn arc(&self) -> ArcParams {
        ArcParams::from_bend_angle(self.s_m, self.theta_rad, self.phi_rad)
    }
}

/// A spiral sweep as in section 4.2.2 (module docs); the defaults are the training sweep
/// described there. Lengths in m, angles in rad, times in s.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SpiralSweep {
    /// Shortest arc length, m (default: 0.12).
    pub s_min: Real,
    /// Longest arc length, m (default: 0.15).
    pub s_max: Real,
    /// Number of length levels from `s_min` to `s_max` (default: 4).
    pub s_levels: usize,
    /// Smallest bending angle, rad (default: π/9).
    pub theta_min: Real,
    /// Largest bending angle, rad (default: π/4).
    pub theta_max: Real,
    /// Turns of `φ` per length level, over which `θ` spirals once between its bounds
    /// (default: 9).
    pub turns_per_level: usize,
    /// Points per turn of `φ` (default: 239, a step of 1.506°; module docs).
    pub points_per_turn: usize,
    /// Passes over all levels (default: 2).
    pub passes: usize,
    /// Time between points, s (default: 0.05).
    pub point_period: Real,
    /// Wait for the long length change from `s_max` back to `s_min`, s (default: 5).
    pub reset_wait: Real,
    /// Offset of `φ`, as a fraction of one `φ` step (default: 0); pass `p` adds another
    /// `p/2` of a step. An offset of 0.5 puts the points of a sweep between those of a sweep
    /// with the same `points_per_turn`.
    pub offset: Real,
}

impl Default for SpiralSweep {
    /// The training sweep of section 4.2.2 (module docs): 17 208 points, 14.5 min.
    fn default() -> Self {
        Self {
            s_min: 0.12,
            s_max: 0.15,
            s_levels: 4,
            theta_min: PI / 9.0,
            theta_max: FRAC_PI_4,
            turns_per_level: 9,
            points_per_turn: 239,
            passes: 2,
            point_period: 0.05,
            reset_wait: 5.0,
            offset: 0.0,
        }
    }
}

/// A commanded point of a sweep.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SweepPoint {
    /// Time, s.
    pub time: Real,
    /// Commanded arc.
    pub arc: ArcParams,
    /// True at the first point after a length reset (filters restart there).
    pub after_reset: bool,
}

impl SpiralSweep {
    /// Checks the fields.
    pub fn validate(&self) -> Result<(), SensingError> {
        positive("sweep.s_min [m]", self.s_min)?;
        positive("sweep.s_max [m]", self.s_max)?;
        non_negative("sweep.theta_min [rad]", self.theta_min)?;
        non_negative("sweep.theta_max [rad]", self.theta_max)?;
        non_negative("sweep.point_period [s]", self.point_period)?;
        non_negative("sweep.reset_wait [s]", self.reset_wait)?;
        finite("sweep.offset", self.offset)?;
        if self.s_max < self.s_min || self.theta_max < self.theta_min {
            return Err(SensingError::Invalid {
                field: "sweep.s_max / theta_max",
                value: self.s_max,
                reason: "upper bounds must not be below lower bounds",
            });
        }
        for (field, n) in [
            ("sweep.s_levels", self.s_levels),
            ("sweep.turns_per_level", self.turns_per_level),
            ("sweep.points_per_turn", self.points_per_turn),
            ("sweep.passes", self.passes),
        ] {
            if n == 0 {
                return Err(SensingError::Invalid {
                    field,
                    value: 0.0,
                    reason: "must be >= 1",
                });
            }
        }
        Ok(())
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.passes * self.s_levels * self.turns_per_level * self.points_per_turn
    }

    /// True when the sweep has no points (never, once validated).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The commanded points, in time order.
    pub fn points(&self) -> Result<Vec<SweepPoint>, SensingError> {
        self.validate()?;
        let mut out = Vec::with_capacity(self.len());
        let per_level = self.turns_per_level * self.points_per_turn;
        let mut t = 0.0;
        for pass in 0..self.passes {
            t += self.reset_wait;
            let shift = self.offset + 0.5 * pass as Real;
            for level in 0..self.s_levels {
                let s = if self.s_levels == 1 {
                    0.5 * (self.s_min + self.s_max)
                } else {
                    self.s_min
                        + (self.s_max - self.s_min) * level as Real / (self.s_levels - 1) as Real
                };
                // θ spirals out on even levels, in on odd ones (reversed on odd passes).
                let outward = (level + pass) % 2 == 0;
                for i in 0..per_level {
                    let f = if per_level == 1 {
                        0.5
                    } else {
                        i as Real / (per_level - 1) as Real
                    };
                    let f = if outward { f } else { 1.0 - f };
                    let theta = self.theta_min + (self.theta_max - self.theta_min) * f;
                    let phi =
                        (TAU * (i as Real + shift) / self.points_per_turn as Real).rem_euclid(TAU);
                    out.push(SweepPoint {
                        time: t,
                        arc: ArcParams::from_bend_angle(s, theta, phi),
                        after_reset: level == 0 && i == 0,
                    });
                    t += self.point_period;
                }
            }
        }
        Ok(out)
    }
}

/// Fabrication variation between modules: standard deviations of the as-built geometry.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FabricationSpread {
    /// Tendon radius, m (default: 5e-4).
    pub tendon_radius: Real,
    /// Relative spool diameter (default: 0.01).
    pub spool_diameter: Real,
    /// Magnet lateral and axial mounting offset, m per axis (default: 3e-4).
    pub magnet_offset: Real,
    /// Magnet tilt, rad per axis (default: 0.0175, 1°).
    pub magnet_tilt: Real,
    /// Relative remanence (default: 0.02).
    pub remanence: Real,
}

impl Default for FabricationSpread {
    fn default() -> Self {
        Self {
            tendon_radius: 5e-4,
            spool_diameter: 0.01,
            magnet_offset: 3e-4,
            magnet_tilt: 0.0175,
            remanence: 0.02,
        }
    }
}

impl FabricationSpread {
    /// No variation: every module is the nominal one.
    pub fn none() -> Self {
        Self {
            tendon_radius: 0.0,
            spool_diameter: 0.0,
            magnet_offset: 0.0,
            magnet_tilt: 0.0,
            remanence: 0.0,
        }
    }
}

/// Per-sample noise. Sensor noise itself is in [`Magnetometer`]; encoders are exact up to
/// their quantization.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NoiseSettings {
    /// Scale of every noise term, sensor and shape (default: 1; 0 = noiseless).
    pub scale: Real,
    /// Shape disturbance of the arc length, m, 1 σ (default: 1e-4).
    pub shape_length: Real,
    /// Shape disturbance of each bending component `u`, `v`, rad, 1 σ (default: 0.003).
    pub shape_bend: Real,
    /// Moving-average window of the magnetometer, samples (default: 5).
    pub filter_window: usize,
}

impl Default for NoiseSettings {
    fn default() -> Self {
        Self {
            scale: 1.0,
            shape_length: 1e-4,
            shape_bend: 0.003,
            filter_window: 5,
        }
    }
}

/// External-load cases (module docs): a commanded arc and the curvature templates the module
/// is pushed onto. No defaults: every field is part of the experiment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadCases {
    /// Commanded arc before pushing; its length and direction are the templates' too.
    pub commanded: ArcParams,
    /// Bending angles `θ_t` of the templates at the commanded length, rad.
    pub template_bend_angles: Vec<Real>,
    /// Readings per template.
    pub repeats: usize,
}

impl LoadCases {
    /// Template curvatures, 1/m.
    pub fn template_curvatures(&self) -> Vec<Real> {
        self.template_bend_angles
            .iter()
            .map(|t| t / self.commanded.length)
            .collect()
    }
}

/// Everything that defines a generated dataset.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DatasetSettings {
    /// Nominal section (its tendon geometry and limits).
    pub section: Section,
    /// Nominal sensor placement.
    pub placement: SensorPlacement,
    /// Encoders.
    pub encoder: Encoder,
    /// Magnetometer.
    pub magnetometer: Magnetometer,
    /// The sweep.
    pub sweep: SpiralSweep,
    /// Noise.
    pub noise: NoiseSettings,
    /// Fabrication variation between modules.
    pub fabrication: FabricationSpread,
    /// External-load cases, appended after the sweep when present (default: none).
    pub load: Option<LoadCases>,
    /// Index of the module (selects its fabrication draw together with the seed; module 0
    /// is drawn too, there is no privileged nominal module unless the spread is zero).
    pub module: u32,
    /// Seed of the module's fabrication draw (default: 1). Fabrication depends on
    /// `(fabrication_seed, module)` only, so training and test runs of one module share it.
    pub fabrication_seed: u64,
    /// Seed of the per-sample noise (default: 1).
    pub seed: u64,
}

impl Default for DatasetSettings {
    fn default() -> Self {
        Self {
            section: Section::origami_gen2(),
            placement: SensorPlacement::origami_gen2(),
            encoder: Encoder::pololu_150(),
            magnetometer: Magnetometer::mlx90393(),
            sweep: SpiralSweep::default(),
            noise: NoiseSettings::default(),
            fabrication: FabricationSpread::default(),
            load: None,
            module: 0,
            fabrication_seed: 1,
            seed: 1,
        }
    }
}

/// One as-built module: what [`FabricationSpread`] drew.
#[derive(Clone, Debug, PartialEq)]
pub struct BuiltModule {
    /// The section with its as-built tendon radius.
    pub section: Section,
    /// The as-built encoder (spool diameter).
    pub encoder: Encoder,
    /// The as-built sensor placement.
    pub placement: SensorPlacement,
}

fn gauss(rng: &mut StdRng, sd: Real) -> Real {
    if sd > 0.0 {
        Normal::new(0.0, sd).map_or(0.0, |n| n.sample(rng))
    } else {
        0.0
    }
}

impl DatasetSettings {
    /// Checks every part.
    pub fn validate(&self) -> Result<(), SensingError> {
        self.section.validate("section")?;
        self.placement.validate()?;
        self.encoder.validate()?;
        self.magnetometer.validate()?;
        self.sweep.validate()?;
        non_negative("noise.scale", self.noise.scale)?;
        non_negative("noise.shape_length [m]", self.noise.shape_length)?;
        non_negative("noise.shape_bend [rad]", self.noise.shape_bend)?;
        if self.noise.filter_window == 0 {
            return Err(SensingError::Invalid {
                field: "noise.filter_window",
                value: 0.0,
                reason: "must be >= 1",
            });
        }
        let f = &self.fabrication;
        for (field, v) in [
            ("fabrication.tendon_radius [m]", f.tendon_radius),
            ("fabrication.spool_diameter", f.spool_diameter),
            ("fabrication.magnet_offset [m]", f.magnet_offset),
            ("fabrication.magnet_tilt [rad]", f.magnet_tilt),
            ("fabrication.remanence", f.remanence),
        ] {
            non_negative(field, v)?;
        }
        // The sweep's corners must be reachable by the section.
        for (s, t) in [
            (self.sweep.s_min, self.sweep.theta_max),
            (self.sweep.s_max, self.sweep.theta_max),
        ] {
            self.section
                .check_arc(&ArcParams::from_bend_angle(s, t, 0.0))?;
        }
        if let Some(load) = &self.load {
            self.section.check_arc(&load.commanded)?;
            for &t in &load.template_bend_angles {
                self.section.check_arc(&ArcParams::from_bend_angle(
                    load.commanded.length,
                    t,
                    load.commanded.bend_direction,
                ))?;
            }
        }
        Ok(())
    }

    /// The as-built module for `(fabrication_seed, module)`.
    pub fn built_module(&self) -> BuiltModule {
        let seed = self
            .fabrication_seed
            .wrapping_mul(0x9E37_79B9_7F4A_7C15)
            .wrapping_add(u64::from(self.module));
        let mut rng = StdRng::seed_from_u64(seed);
        let f = &self.fabrication;
        let mut section = self.section.clone();
        section.tendon_radius += gauss(&mut rng, f.tendon_radius);
        let mut encoder = self.encoder;
        encoder.spool_diameter *= 1.0 + gauss(&mut rng, f.spool_diameter);
        let mut placement = self.placement;
        for i in 0..3 {
            placement.magnet_offset[i] += gauss(&mut rng, f.magnet_offset);
            placement.magnet_tilt[i] += gauss(&mut rng, f.magnet_tilt);
        }
        placement.magnet.remanence *= 1.0 + gauss(&mut rng, f.remanence);
        BuiltModule {
            section,
            encoder,
            placement,
        }
    }

    /// Generates the dataset (module docs).
    ///
    /// # Errors
    /// [`SensingError`] when a setting is invalid ([`validate`](Self::validate)) or a
    /// commanded arc leaves the section's limits.
    pub fn generate(&self) -> Result<Dataset, SensingError> {
        self.generate_with_progress(|_, _| {})
    }

    /// [`generate`](Self::generate), calling `progress(done, total)` after each sample
    /// (sweep points, then load cases).
    ///
    /// # Errors
    /// As [`generate`](Self::generate).
    pub fn generate_with_progress(
        &self,
        mut progress: impl FnMut(usize, usize),
    ) -> Result<Dataset, SensingError> {
        self.validate()?;
        let points = self.sweep.points()?;
        let built = self.built_module();
        let nominal = TendonMap::new(&self.section);
        let actual = TendonMap::new(&built.section);
        let reference = nominal.lengths(&ArcParams::straight(self.section.length_max));
        let mut rng = StdRng::seed_from_u64(self.seed ^ (u64::from(self.module) << 32));
        let k = self.noise.scale;
        let sensor = self.magnetometer.with_noise_scale(k);
        let mut filter = MovingAverage::new(self.noise.filter_window)?;
        let n_load = self
            .load
            .as_ref()
            .map_or(0, |l| l.template_bend_angles.len() * l.repeats);
        let total = points.len() + n_load;
        let mut samples = Vec::with_capacity(total);
        let counts = |l: [Real; 3]| -> Result<[i64; 3], SensingError> {
            Ok([
                built.encoder.counts(l[0], reference[0])?,
                built.encoder.counts(l[1], reference[1])?,
                built.encoder.counts(l[2], reference[2])?,
            ])
        };
        let mut t_end = 0.0;
        for p in &points {
            if p.after_reset {
                filter.reset();
            }
            let lengths = nominal.lengths(&p.arc);
            let shape = actual.arc(lengths)?;
            let shape = ExpCoords::new(
                shape.length + gauss(&mut rng, k * self.noise.shape_length),
                shape.u + gauss(&mut rng, k * self.noise.shape_bend),
                shape.v + gauss(&mut rng, k * self.noise.shape_bend),
            );
            let b = built.placement.field(&shape)?;
            let reading = filter.push(sensor.read(&b, &mut rng));
            samples.push(make_sample(
                self.module,
                SampleKind::Sweep,
                p.time,
                &shape,
                counts(lengths)?,
                reading,
            ));
            t_end = p.time;
            progress(samples.len(), total);
        }
        if let Some(load) = &self.load {
            let lengths = nominal.lengths(&load.commanded);
            let enc = counts(lengths)?;
            let mut t = t_end;
            for &theta in &load.template_bend_angles {
                for _ in 0..load.repeats {
                    t += 10.0;
                    let shape = ArcParams::from_bend_angle(
                        load.commanded.length,
                        theta,
                        load.commanded.bend_direction,
                    )
                    .to_exp();
                    let b = built.placement.field(&shape)?;
                    // After 10 s the moving average holds `window` readings of the static field.
                    filter.reset();
                    let mut reading = Vec3::zeros();
                    for _ in 0..self.noise.filter_window {
                        reading = filter.push(sensor.read(&b, &mut rng));
                    }
                    samples.push(make_sample(
                        self.module,
                        SampleKind::Load,
                        t,
                        &shape,
                        enc,
                        reading,
                    ));
                    progress(samples.len(), total);
                }
            }
        }
        Ok(Dataset { samples })
    }
}

fn make_sample(
    module: u32,
    kind: SampleKind,
    time: Real,
    shape: &ExpCoords,
    enc: [i64; 3],
    b: Vec3,
) -> Sample {
    let arc = shape.to_arc();
    Sample {
        module,
        kind,
        time_s: time,
        s_m: arc.length,
        theta_rad: arc.bend_angle(),
        phi_rad: arc.bend_direction.rem_euclid(TAU),
        enc1: enc[0],
        enc2: enc[1],
        enc3: enc[2],
        bx_t: b.x,
        by_t: b.y,
        bz_t: b.z,
    }
}

/// A list of samples, saved and loaded as CSV with a header.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Dataset {
    /// The rows, in time order.
    pub samples: Vec<Sample>,
}

impl Dataset {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.samples.len()
    }

    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// Every `n`-th sample, starting with the first (`n ≥ 1`): the sparser datasets of
    /// Fig. 4.10.
    pub fn every_nth(&self, n: usize) -> Self {
        Self {
            samples: self.samples.iter().step_by(n.max(1)).copied().collect(),
        }
    }

    /// Only the samples of `kind`.
    pub fn of_kind(&self, kind: SampleKind) -> Self {
        Self {
            samples: self
                .samples
                .iter()
                .filter(|s| s.kind == kind)
                .copied()
                .collect(),
        }
    }

    /// Writes CSV with a header row.
    pub fn write_csv<W: std::io::Write>(&self, writer: W) -> Result<(), SensingError> {
        let mut w = csv::Writer::from_writer(writer);
        for s in &self.samples {
            w.serialize(s)
                .map_err(|e| SensingError::Csv(e.to_string()))?;
        }
        w.flush().map_err(|e| SensingError::Csv(e.to_string()))?;
        Ok(())
    }

    /// Reads CSV with a header row; refuses unknown or missing columns, non-finite values and
    /// values far outside any module (`s_m` in `(0, 1000]` m, `theta_rad` in `[0, 1000]`,
    /// `|phi_rad| ≤ 1000`, fields at most 10 T, `|time_s| ≤ 1e9` s).
    pub fn read_csv<R: std::io::Read>(reader: R) -> Result<Self, SensingError> {
        let mut r = csv::Reader::from_reader(reader);
        let mut samples = Vec::new();
        for (i, row) in r.deserialize::<Sample>().enumerate() {
            let s = row.map_err(|e| SensingError::Csv(format!("row {}: {e}", i + 1)))?;
            // Ranges far beyond any module, so that sums of squares stay finite.
            let checks: [(&str, Real, bool, &str); 7] = [
                (
                    "time_s",
                    s.time_s,
                    s.time_s.abs() <= 1e9,
                    "must be finite and at most 1e9 s in size",
                ),
                (
                    "s_m",
                    s.s_m,
                    s.s_m > 0.0 && s.s_m <= 1e3,
                    "must be positive and at most 1000 m",
                ),
                (
                    "theta_rad",
                    s.theta_rad,
                    (0.0..=1e3).contains(&s.theta_rad),
                    "must be 0 to 1000 rad",
                ),
                (
                    "phi_rad",
                    s.phi_rad,
                    s.phi_rad.abs() <= 1e3,
                    "must be finite and at most 1000 rad in size",
                ),
                (
                    "bx_t",
                    s.bx_t,
                    s.bx_t.abs() <= 10.0,
                    "must be finite and at most 10 T in size",
                ),
                (
                    "by_t",
                    s.by_t,
                    s.by_t.abs() <= 10.0,
                    "must be finite and at most 10 T in size",
                ),
                (
                    "bz_t",
                    s.bz_t,
                    s.bz_t.abs() <= 10.0,
                    "must be finite and at most 10 T in size",
                ),
            ];
            if let Some((name, v, _, rule)) = checks.iter().find(|c| !c.2) {
                return Err(SensingError::Csv(format!(
                    "row {}: {name} = {}: {rule}",
                    i + 1,
                    cc_kinematics::param::Shown(*v)
                )));
            }
            samples.push(s);
        }
        Ok(Self { samples })
    }

    /// Writes the CSV file at `path`.
    pub fn save(&self, path: &Path) -> Result<(), SensingError> {
        let f = std::fs::File::create(path).map_err(|source| SensingError::Io {
            path: path.display().to_string(),
            source,
        })?;
        self.write_csv(std::io::BufWriter::new(f))
    }

    /// Reads the CSV file at `path`.
    pub fn load(path: &Path) -> Result<Self, SensingError> {
        let f = std::fs::File::open(path).map_err(|source| SensingError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Self::read_csv(std::io::BufReader::new(f))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_sweep_has_the_dissertations_range_and_timing() {
        let sweep = SpiralSweep::default();
        let pts = sweep.points().unwrap();
        assert_eq!(pts.len(), 17_208);
        let total = pts.last().unwrap().time + sweep.point_period;
        assert!((total - (17_208.0 * 0.05 + 10.0)).abs() < 1e-6, "{total}");
        assert!(
            (800.0..=960.0).contains(&total),
            "about 15 minutes: {total}"
        );
        for p in &pts {
            let (s, t, f) = (p.arc.length, p.arc.bend_angle(), p.arc.bend_direction);
            assert!((0.12 - 1e-12..=0.15 + 1e-12).contains(&s));
            assert!((PI / 9.0 - 1e-12..=FRAC_PI_4 + 1e-12).contains(&t));
            assert!((0.0..TAU).contains(&f));
        }
    }

    #[test]
    fn csv_round_trips_and_refuses_garbage() {
        let settings = DatasetSettings {
            sweep: SpiralSweep {
                s_levels: 2,
                turns_per_level: 1,
                points_per_turn: 10,
                passes: 1,
                ..SpiralSweep::default()
            },
            load: Some(LoadCases {
                commanded: ArcParams::from_bend_angle(0.14, PI / 9.0, 0.0),
                template_bend_angles: (0..5).map(|i| PI / 6.0 + i as Real * PI / 12.0).collect(),
                repeats: 3,
            }),
            ..DatasetSettings::default()
        };
        let mut calls = Vec::new();
        let d = settings
            .generate_with_progress(|done, total| calls.push((done, total)))
            .unwrap();
        assert_eq!(d.len(), 20 + 15);
        // One call per sample, counting up to the total.
        assert_eq!(calls, (1..=35).map(|i| (i, 35)).collect::<Vec<_>>());
        assert_eq!(settings.generate().unwrap(), d);
        let mut buf = Vec::new();
        d.write_csv(&mut buf).unwrap();
        let text = String::from_utf8(buf.clone()).unwrap();
        assert!(text.starts_with(
            "module,kind,time_s,s_m,theta_rad,phi_rad,enc1,enc2,enc3,bx_t,by_t,bz_t\n"
        ));
        let back = Dataset::read_csv(&buf[..]).unwrap();
        assert_eq!(back, d);
        assert!(Dataset::read_csv("module,kind\n0,sweep\n".as_bytes()).is_err());
        let nan = text.replacen(",sweep,5.0,", ",sweep,NaN,", 1);
        assert_ne!(nan, text);
        assert!(Dataset::read_csv(nan.as_bytes()).is_err());
        // Under load the encoders keep the commanded counts while the label changes.
        let load = d.of_kind(SampleKind::Load);
        assert!(load.samples.iter().all(|s| s.enc1 == load.samples[0].enc1));
        assert!(load.samples[14].theta_rad > load.samples[0].theta_rad + 1.0);
    }

    #[test]
    fn noiseless_nominal_labels_follow_the_command() {
        let settings = DatasetSettings {
            sweep: SpiralSweep {
                s_levels: 2,
                turns_per_level: 1,
                points_per_turn: 24,
                passes: 1,
                ..SpiralSweep::default()
            },
            noise: NoiseSettings {
                scale: 0.0,
                ..NoiseSettings::default()
            },
            fabrication: FabricationSpread::none(),
            ..DatasetSettings::default()
        };
        let d = settings.generate().unwrap();
        let pts = settings.sweep.points().unwrap();
        for (s, p) in d.samples.iter().zip(&pts) {
            assert!((s.s_m - p.arc.length).abs() < 1e-12);
            assert!((s.theta_rad - p.arc.bend_angle()).abs() < 1e-12);
        }
        let bad = DatasetSettings {
            noise: NoiseSettings {
                scale: Real::NAN,
                ..NoiseSettings::default()
            },
            ..DatasetSettings::default()
        };
        assert!(bad.generate().is_err());
    }
}
