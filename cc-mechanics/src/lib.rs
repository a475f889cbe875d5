//! Statics of tendon-driven continuum robots under load: the equilibrium shape under tendon
//! tensions, gravity and external wrenches.
//!
//! [`cc_kinematics`] knows the shape of a constant-curvature robot from its tendon lengths, but
//! not what a load does to it: the arm sags under a payload, twists under an offset load, and
//! leaves constant curvature. This crate gives it mechanics in two models: a Cosserat rod with
//! tendons (Rucker & Webster, IEEE T-RO 2011), solved by shooting with an exact Jacobian from
//! the variational equations and validated against SoRoSim's equilibria of a spring-steel rod
//! (500 shapes: tip error 0.026 % of length on average, 0.10 % at worst, 17.5 ms for the set);
//! and a fast reduced model in which every section stays a constant-curvature arc of
//! [`cc_kinematics`] whose `(s, κ, φ)` balance the loads. The validation tables are in
//! `RESULTS.md` (area `mechanics`, produced by `cc_toolkit::reproduce::mechanics`).
//!
//! **Not for:** dynamics (statics only), contact (loads are given, not found), friction between
//! tendons and disks, tendon elasticity, or length-controlled actuation (tensions are the input;
//! see *Limitations*). Kinematics without load stays in [`cc_kinematics`].
//!
//! # Main types
//! | item | what it is |
//! | --- | --- |
//! | [`ElasticRobot`], [`ElasticSection`], [`TendonRoute`] | the robot: sections with [`Stiffness`] and mass, tendon spans, base pose; presets in [`presets`] |
//! | [`Material`], [`CrossSection`], [`Stiffness`] | `E`, `G`/`ν`, `ρ`, `A`, `I`, `J` → `EA`, `GA`, `EI`, `GJ` |
//! | [`LoadCase`], [`PointWrench`], [`PointMass`], [`Location`] | tensions (N), gravity (m/s²), dead point loads |
//! | [`solve_cosserat`], [`CosseratSettings`], [`CosseratSolution`] | model 1: the Cosserat rod, shooting with exact Jacobians, warm starts, continuation |
//! | [`CosseratSolution::backbone`], [`BackbonePoint`] | frames, internal wrench and strains at any arc length |
//! | [`CosseratSolution::compliance`], [`CosseratSolution::tension_sensitivity`] | the 6 × 6 tip compliance and the tip's sensitivity to every tension, at an equilibrium |
//! | [`solve_arcs`], [`ArcSettings`], [`ArcSolution`] | model 2: one constant-curvature arc per section, exact Newton; reports the twist the arcs cannot take |
//! | [`unloaded_tensions`] | the tensions that hold given arcs without load: how a tension-driven robot realises a kinematic configuration |
//! | [`solve_tensions`], [`InverseSettings`], [`InverseTarget`], [`InverseSolution`] | inverse statics: tensions (≥ 0) that put the tip at a target pose under a load, with either model ([`StaticsModel`]) |
//! | [`arc_residual`], [`shooting_residual`] | the raw equations of either model with their exact Jacobians |
//! | [`SolveStatus`] | converged / iteration limit / stalled / non-finite, always with the best iterate |
//! | [`sorosim`] | the SoRoSim data format and its conventions, confirmed from the data |
//! | [`closed_form`] | the elastica (elliptic integrals) and the linear cantilever the model is checked against |
//! | [`MechanicsError`] | input the caller must fix |
//!
//! # Example
//! ```
//! use cc_mechanics::{CosseratSettings, ElasticRobot, LoadCase, PointMass, solve_cosserat};
//! use cc_kinematics::Vec3;
//!
//! // tdcr-modeling's benchmark robot: 3 N on tendon 1 (90°), a 20 g mass at the tip, gravity.
//! let robot = ElasticRobot::tdcr_benchmark();
//! let loads = LoadCase::tensions(&[3.0, 0.0, 0.0, 0.0, 0.0, 0.0])
//!     .with_gravity(LoadCase::earth_gravity())
//!     .with_mass(PointMass::at_tip(0.02));
//! let sol = solve_cosserat(&robot, &loads, &CosseratSettings::default(), None)?;
//! assert!(sol.converged());
//! let tip = sol.tip.translation.vector;
//! assert!(tip.y > 0.05 && tip.z < 0.4);
//! // The base carries the weight of robot and mass.
//! let weight = (robot.mass() + 0.02) * cc_mechanics::STANDARD_GRAVITY;
//! assert!((sol.base_force.z + weight).abs() < 1e-12);
//! // Stiffness at the tip: twist per unit wrench.
//! let c = sol.compliance(&robot, &loads)?;
//! assert!(c[(0, 0)] > 0.0);
//! # Ok::<(), cc_mechanics::MechanicsError>(())
//! ```
//!
//! # Which model
//! Model 1 is the reference. Model 2 is exact without external loads (tendons alone bend every
//! section into an arc, in both models) and drifts as loads grow, because a load bends a
//! section more at its base than at its tip (measured in `tests/it/reduced.rs`):
//!
//! | robot, load | model 2 − model 1, tip, % of length |
//! | --- | --- |
//! | `tdcr-benchmark`, tensions only | 0 (to the integration error, 0.001 %) |
//! | `tdcr-benchmark`, lateral tip force 0.01 / 0.03 / 0.1 / 0.3 / 0.5 N (`PL²/EI` = 0.16 … 7.9) | 0.33 / 0.91 / 2.2 / 3.6 / 4.7 |
//! | `origami-arm` horizontal under its own weight, payload 0 / 0.5 kg | 1.5 / 3.0 |
//!
//! So: model 2 for tendon-dominated shapes and light loads (within about 1 % of length while
//! `PL²/EI ≲ 0.5`), model 1 for payloads, external forces and anything that twists.
//!
//! # Performance
//! Medians from `cargo bench --bench cc -- mechanics/` (one core). The "before" column is the
//! first version of this crate, measured on an idle 2-core development machine; the "now"
//! figures were measured on the same machine while four other builds loaded it (load average
//! about 10 on 2 cores), which inflates wall-clock times several-fold, so the work per solve
//! is also given as instructions counted by callgrind (deterministic; `valgrind
//! --tool=callgrind` on a loop of the bench's cases):
//!
//! | what | before (idle) | now (load ≈ 9) | instructions before → now | tdcr-modeling (C++) |
//! | --- | --- | --- | --- | --- |
//! | Cosserat, `tdcr-benchmark`, one warm step of a tension trajectory | 85 µs | 68 µs (`realtime()`: 43 µs) | 920 k → 353 k (2.6× less) | 6.8 ms |
//! | reduced model, `tdcr-benchmark`, one warm step | 15 µs | 7.3 µs | 121 k → 51 k (2.4× less) | pseudo-rigid body 0.3 s |
//! | Cosserat, cold from straight, tensions only | 38 µs | 100 µs | | 52 ms |
//! | Cosserat, cold, mid-range case (1–2 N, 0.17 N at the tip) | 161 µs | 278 µs | | 52 ms |
//! | all 500 SoRoSim shapes, cold | 17.5 ms | 38.9 ms | | (opencr-mujoco's MuJoCo: 308 s) |
//!
//! At the idle machine's rate (about 11 instructions per ns on these loops) the warm Cosserat
//! step takes about 33 µs (200× faster than tdcr-modeling warm-started) and the reduced
//! model's about 6 µs: the issue's targets of 30 µs and 5 µs are within reach but not shown
//! met; `CosseratSettings::realtime()` (tip integrated to 1e-4 of the length) takes 0.64 of
//! the default's time. What a warm step does: it predicts the base moment by polynomial
//! extrapolation of the last solves, takes one Broyden step from the previous Jacobian on a
//! shot without variational columns, and verifies with a second such shot, every strain
//! solve a single chord step from the previous solve's factorisation (see `cosserat` and
//! `src/constitutive.rs`). What is left: the 19 RK4 steps per shot (an integrator exact for
//! constant curvature would need fewer), and allocations in the reduced model's residual.
//!
//! # Units and frames
//! SI throughout: m, N, N m, kg, Pa, rad. Every load is given in the **world frame** and is
//! *dead* (keeps its direction as the robot deforms); its point of application rides on the
//! robot (an `offset` in the local frame makes a lever). The robot's base pose maps its base
//! frame into the world; the unloaded backbone leaves it along `+z`; a section's body frame has
//! `z` along the tangent, and a tendon at angle `α` sits at `r (cos α, sin α, 0)` in it, as in
//! [`cc_kinematics`] (eq. 2.4's 90°, 210°, 330° for the origami modules). Strains are per unit
//! *reference* (unstrained) arc length: `v = (0, 0, 1)` and `u = u*` unloaded. Internal
//! wrenches are what the distal part exerts on the proximal part, tendons included.
//!
//! # Where this departs from the sources
//! * **Total-wrench formulation.** Rucker & Webster integrate the backbone's own internal
//!   wrench and couple the tendons through a linear system for `(u', v')`. Here the state
//!   carries the total wrench across a cut (backbone plus severed tendons), which balances the
//!   external loads alone, and the strains are solved from it algebraically at every point
//!   (a strictly convex problem, see `src/constitutive.rs`): mathematically the same model,
//!   with the force balance exact and no jump conditions at tendon terminations.
//! * **Dead loads make the base force known**: it is the sum of the external forces, so the
//!   shooting unknowns are the three base moments only (not six).
//! * **Origami modules** are uniform rods of their uncompressed length with the measured axial
//!   and torsional rates and a bending stiffness derived from Fig. 2.7 ([`presets`]: that test
//!   locked the cables, and a tension-driven model with its stiffness reaches only bends of
//!   about 0.2 rad, where the kinematic workspace has 95.5°; [`presets`] gives the value the
//!   workspace implies, 0.038 N m²); their
//!   tendons are modelled as running along the body (continuous routing) where the kinematic
//!   presets use straight chords (n = 1, eq. 2.4): the mechanical model needs the tendon's
//!   path, and the cables run along the body's edges.
//! * **Table 3.1's axial stiffness is read as 261.25 N/m** (the table), not N/mm (the text).
//!
//! # Limitations
//! * Tensions are inputs; length-controlled tendons (the origami robot's encoders), tendon
//!   elasticity and friction are not modelled, and a tendon cannot go slack by itself (zero
//!   tension is the caller's choice). Inverse statics (tensions for a target under a load)
//!   is [`solve_tensions`], built on the exact tension sensitivities of either model
//!   ([`CosseratSolution::tension_sensitivity`], [`ArcSolution::tension_sensitivity`]);
//!   `cctk statics --inverse` uses it.
//! * No stability test: beyond a buckling load several equilibria exist and cold solves return
//!   the one continuation in load reaches.
//! * Fixed-step RK4: the integration check keeps the tip error near `integration_tolerance`
//!   (an estimate, within a factor of a few of the true error).
//! * Point loads only at given points; no contact.
#![cfg_attr(docsrs, feature(doc_cfg))]

mod arcdiff;
pub mod closed_form;
mod constitutive;
pub mod cosserat;
mod error;
pub mod inverse;
pub mod load;
pub mod material;
mod predict;
pub mod presets;
mod problem;
pub mod reduced;
mod robot;
mod shoot;
pub mod sorosim;

pub use cosserat::{
    BackbonePoint, CosseratSettings, CosseratSolution, ShootingResidual, SolveStatus,
    shooting_residual, solve_cosserat,
};
pub use error::MechanicsError;
pub use inverse::{
    InverseSettings, InverseSolution, InverseStatus, InverseTarget, StaticsModel, solve_tensions,
};
pub use load::{LoadCase, Location, PointMass, PointWrench, STANDARD_GRAVITY};
pub use material::{CrossSection, Material, Shear, Stiffness};
pub use presets::PRESET_NAMES;
pub use reduced::{
    ArcResidual, ArcSettings, ArcSolution, arc_residual, solve_arcs, unloaded_tensions,
};
pub use robot::{ElasticRobot, ElasticRobotDescription, ElasticSection, TendonRoute};

/// The linear-algebra crate of the public API.
pub use cc_kinematics::nalgebra;
