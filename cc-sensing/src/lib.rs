//! Proprioceptive shape sensing for tendon-driven continuum robots: the configuration of a
//! section from motion capture (dissertation section 2.4.4), models of its sensors (motor
//! encoders, a cylinder magnet and a 3-axis magnetometer, chapter 4), simulated datasets of
//! the dissertation's spiral sweep, and the two shape regressors it compares (KNN and a
//! radial-basis MLP trained like MATLAB's `trainbr`).
//!
//! **Not here:** real hardware I/O (`cc-hw`), kinematics (`cc-kinematics`, re-exported as
//! [`kinematics`]), model-based magnet fitting (an inverse of the field model; the
//! regressors learn that map instead), multi-section sensing (one module at a time, as in
//! chapter 4).
//!
//! # Main types
//! | type / function | what it is |
//! | --- | --- |
//! | [`from_plates`], [`MocapEstimate`] | `(s, κ, φ)` from base and tip plate poses, with torsion and residual ([`mocap`]) |
//! | [`CylinderMagnet`] | exact field of an axially magnetized cylinder, and a dipole ([`magnet`]) |
//! | [`Magnetometer`], [`MovingAverage`] | MLX90393-like sensor (range, LSB, noise) and the robot's filter |
//! | [`SensorPlacement`] | where magnet and sensor sit in a module; the field in the sensor frame |
//! | [`Encoder`], [`cable_slack`] | counts ↔ cable length, quantization, slack under load |
//! | [`DatasetSettings`], [`SpiralSweep`], [`LoadCases`], [`Dataset`] | section 4.2.2's data, CSV ([`dataset`]) |
//! | [`Knn`], [`Mlp`], [`ShapeModel`], [`ShapeEstimator`] | regressors, saved as JSON ([`knn`], [`mlp`], [`model`]) |
//! | [`evaluate`], [`Rms`] | RMS per arc parameter, φ on the circle ([`eval`]) |
//! | [`calibrate`], [`calibrate::Recording`], [`calibrate::Model`] | identify a robot's parameters from recorded motion (real motion-capture data), write a calibrated description |
//! | [`SensingError`] | every input error |
//!
//! # Example
//! ```
//! use cc_sensing::dataset::{DatasetSettings, FeatureSet, SpiralSweep};
//! use cc_sensing::{Knn, KnnSettings, evaluate};
//!
//! // A small training sweep (the default one has 17 208 points), and a coarser test sweep of
//! // the same module with fresh noise, its directions half a step off the training ones.
//! let sweep = SpiralSweep { turns_per_level: 2, ..SpiralSweep::default() };
//! let train = DatasetSettings { sweep, ..DatasetSettings::default() }.generate()?;
//! let sweep = SpiralSweep {
//!     turns_per_level: 2,
//!     points_per_turn: 72,
//!     passes: 1,
//!     offset: 0.5,
//!     ..SpiralSweep::default()
//! };
//! let test = DatasetSettings { sweep, seed: 2, ..DatasetSettings::default() }.generate()?;
//! let knn = Knn::train(&train, FeatureSet::Encoder, KnnSettings::default())?;
//! let rms = evaluate(&knn, &test.samples);
//! assert!(rms.s_m < 1e-3 && rms.theta_rad < 3f64.to_radians());
//! # Ok::<(), cc_sensing::SensingError>(())
//! ```
//!
//! # Units and frames
//! SI throughout: metres, radians, tesla, seconds; encoder readings are integer counts.
//! A section's base frame is cc-kinematics' (`z` along the backbone, `φ = 0` toward `+x`).
//! The magnet frame has its origin at the magnet centre and `z` along its magnetization; the
//! sensor frame is the backbone frame at the sensor turned half a turn about `x`, facing the
//! magnet ([`SensorPlacement`] explains the geometry chosen from section 4.2.1).
//! Regressors predict `(s, θ cos φ, θ sin φ)` and report `φ ∈ (−π, π]`; dataset labels store
//! `θ ≥ 0` and `φ ∈ [0, 2π)` ([`model`] explains why).
//!
//! # Measured (release build, this machine)
//! | what | time (criterion's point estimate) | command |
//! | --- | --- | --- |
//! | KNN query, 50 000 samples, encoder / magnet / both features | 0.20 / 0.44 / 1.38 µs | `cargo bench --bench cc -- sensing/knn` |
//! | MLP inference, Table 4.1 sizes, encoder / magnet / both | 0.48 / 0.70 / 0.67 µs | `cargo bench --bench cc -- sensing/mlp` |
//! | exact cylinder field, one point / dipole / in the sensor frame from `(s, κ, φ)` | 109 / 4.9 / 156 ns | `cargo bench --bench cc -- sensing/magnet` |
//! | field vs magpylib 6.3.0, 90 points, two magnets | worst relative difference 7.1e-14 | `cargo test -p cc-sensing --test it -- --nocapture` |
//! | dipole error at the 15 mm gap (on axis, the worst direction) | +18.7 % | same |
//!
//! The chapter 4 figures in simulation (Table 4.2 and Figs. 4.8–4.11 with the dissertation's
//! beside ours, the density and cross-module studies, section 2.4.4 with tracker noise) are
//! produced by `cc_toolkit::reproduce::sensing` and kept in `RESULTS.md` at the repository
//! root, sections «Shape regressors without and with external load (Table 4.2, Figs. 4.8,
//! 4.9, 4.11)», «KNN against training density (Fig. 4.10, Table 4.3)», «KNN across modules
//! (fabrication variation)» and «Shape from motion capture (section 2.4.4)»
//! (`cargo run --release --example reproduce -- sensing`). In short, and checked by those
//! studies: as in the dissertation, encoders cannot see an external load and the magnet can;
//! unlike it, the MLP beats the KNN without load (the simulated body has no hysteresis or
//! module-to-module stiffness scatter beyond [`dataset::FabricationSpread`]), the magnet-only
//! MLP rather than the combined one is the best under load, and the magnet features do not
//! transfer from one module to another. The MLPs there train on 1000 samples for at most 40
//! epochs and stop at that limit: they are not converged `trainbr` runs (the study's budget is
//! a setting).
//!
//! # Where this differs from the dissertation
//! * Section 2.4.4's formulas read `φ` in the world frame; [`mocap`] reads it in the base
//!   plate's frame and reports the torsion and residual the printed formulas cannot see.
//! * Section 4.2.1 says the magnet and sensor sit on the two ends of the module 15 mm apart;
//!   with a 0.10 m stroke they must ride on the body, and that is how they are modelled
//!   ([`SensorPlacement`]).
//! * The sweep's levels and turns, the test sweep, the number of curvature templates and all
//!   noise levels are not given; the choices are documented in [`dataset`] and, for the test
//!   sweep and the templates, in `cc_toolkit::reproduce::sensing`. The dissertation's
//!   "Table 4.3" is the density study (its Fig. 4.10); the external-load result is Fig. 4.11.
//! * The MLP standardizes targets where MATLAB uses `mapminmax`, and the number of samples
//!   and epochs used for training is an option (the full problem costs minutes per epoch on
//!   two cores).
//!
//! # Limitations
//! * Simulation only: labels are exact forward-model shapes plus a Gaussian disturbance,
//!   not motion-capture data; no magnetic interference or ferromagnetic objects.
//! * One module at a time; the magnets of neighbouring modules are not modelled.
//! * KNN models store their training set (≈ 2 MB of JSON for the default sweep).

pub mod calibrate;
pub mod dataset;
mod encoder;
mod error;
pub mod eval;
pub mod knn;
pub mod magnet;
mod magnetometer;
pub mod mlp;
pub mod mocap;
pub mod model;
mod placement;

pub use dataset::{
    Dataset, DatasetSettings, FeatureSet, LoadCases, Sample, SampleKind, SpiralSweep,
};
pub use encoder::{Encoder, cable_slack};
pub use error::SensingError;
pub use eval::{Rms, evaluate};
pub use knn::{Distance, Knn, KnnSettings};
pub use magnet::CylinderMagnet;
pub use magnetometer::{Magnetometer, MovingAverage};
pub use mlp::{Mlp, MlpSettings, TrainStatus};
pub use mocap::{MocapEstimate, MocapSettings, from_plates};
pub use model::{ShapeEstimator, ShapeModel};
pub use placement::SensorPlacement;

/// The kinematics this crate builds on.
pub use cc_kinematics as kinematics;
