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
//! [`cc_kinematics`] whose `(s, κ, φ)` balance the loads.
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
//! | [`arc_residual`], [`shooting_residual`] | the raw equations of either model with their exact Jacobians |
//! | [`SolveStatus`] | converged / iteration limit / stalled / non-finite, always with the best iterate |
//! | [`sorosim`] | the SoRoSim data format and its conventions, confirmed from the data |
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
//! # Performance (medians, `cargo bench --bench cc -- mechanics/`, one core of the shared
//! 2-core development machine)
//!
//! | what | this crate | tdcr-modeling (C++) | ratio |
//! | --- | --- | --- | --- |
//! | Cosserat, `tdcr-benchmark`, cold from straight, tensions only | 38 µs | 52 ms | 1370× |
//! | … cold, mid-range case (1–2 N, 0.17 N at the tip) | 161 µs (`realtime()`: 93 µs) | 52 ms | 320× (560×) |
//! | … cold, heavy corner (5 N, 0.87 N, continuation) | 1.04 ms (0.67 ms) | 52 ms | 50× (78×) |
//! | … one warm step of a tension trajectory | 85 µs (54 µs) | 6.8 ms | 80× (126×) |
//! | reduced model, `tdcr-benchmark`, cold / warm step | 17 / 15 µs | pseudo-rigid body 0.3 s | 18 000× |
//! | all 500 SoRoSim shapes, cold | 17.5 ms | (opencr-mujoco's MuJoCo: 308 s) | 17 600× |
//!
//! The issue's targets were 200 µs cold, 30 µs warm and 5 µs for the reduced model: the cold
//! target is met, the warm step misses by 2.8× (1.8× with `realtime()`), the reduced model by
//! 3.4×. A warm step is two shots of about 20 RK4 steps each, every stage a 6 × 6 strain solve
//! with two Newton iterations; an integrator exact for constant curvature (a Lie-group
//! RKMK method) would cut the steps for tendon-dominated shapes, and is the next thing to try.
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
//!   tension is the caller's choice). Inverse statics is left to the caller, with the exact
//!   [`CosseratSolution::tension_sensitivity`] (the `payload` example does it in a few lines).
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
pub use load::{LoadCase, Location, PointMass, PointWrench, STANDARD_GRAVITY};
pub use material::{CrossSection, Material, Shear, Stiffness};
pub use presets::PRESET_NAMES;
pub use reduced::{
    ArcResidual, ArcSettings, ArcSolution, arc_residual, solve_arcs, unloaded_tensions,
};
pub use robot::{ElasticRobot, ElasticRobotDescription, ElasticSection, TendonRoute};

/// The linear-algebra crate of the public API.
pub use cc_kinematics::nalgebra;
