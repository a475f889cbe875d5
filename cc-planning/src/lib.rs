//! Shape planning for constant-curvature continuum robots.
//!
//! Built on [`cc_kinematics`]. Units: metres, radians; paths and plans are in the robot's
//! base frame.
//!
//! | item | what it is |
//! | --- | --- |
//! | [`DesiredPath`], [`PathSegment`] | a chain of constant-curvature segments `{S_i, K_i, Φ_i}` |
//! | [`plan_growth`], [`GrowSettings`], [`Planner`] | grow-to-shape: full optimisation, heuristic, selective |
//! | [`GrowPlan`], [`GrowStep`] | per-step configurations, tendon lengths, path and tip errors |
//! | [`collision::Scene`], [`collision::Obstacle`] | parry3d-f64 obstacles, robot capsules, clearance |
//! | [`scenes::plan_in_scene`], [`scenes::ScenePreset`] | growth through walls and a maze, with clearance per step |
//! | [`gait_schedule`], [`GaitParams`] | lateral undulation (eq. 5.1) and sidewinding (eq. 5.2) |
//! | [`locomotion::simulate`], [`locomotion::SnakeBody`] | the OriSnake on the ground: quasi-static friction locomotion (clarabel SOCP) |
//! | [`WrapObject`], [`ObjectSpec`], [`objects::ObjectFamilies`] | bottles, boxes, teapots by size, placed next to the arm |
//! | [`WrapProblem`], [`WrapSettings`], [`TouchSettings`] | touch-based planar and spatial wraps with a geometric contact model |
//! | [`Wrap`], [`wrap::WrapStep`], [`WrapStop`] | commanded and actual shapes, contacts, why a wrap stopped |
//! | [`descriptor::ChordHistogram`] | the chord-histogram shape descriptor |
//! | [`classify::ShapeClassifier`], [`classify::simulate_dataset`] | linear SVM with Platt probabilities, trained in simulation, saved as JSON |
//! | [`PlanError`] | invalid input and refused plans |

//!
//! # Grow-to-shape (sections 3.5–3.6), measured
//! The studies of the dissertation's inverted S (each planner's path and tip errors, the
//! minimum-length and segment-length sweeps of Fig. 3.12) and the growth through the scenes
//! of section 3.6 are `cc_toolkit::reproduce::grow`: see `RESULTS.md` at the repository root,
//! sections «Grow-to-shape on the inverted S (Figs. 3.11, 3.12c–d)», «Grow-to-shape with
//! shorter modules (Fig. 3.12a)», «Grow-to-shape with longer segments (Fig. 3.12b)» and
//! «Growing through walls and a maze (Fig. 3.13)». Time per step of each planner on the
//! inverted S: `cargo bench --bench cc -- grow/` (criterion).
//!
//! # Touch-based wrapping and classification (section 5.2), measured
//! The wraps of the real objects of Tables 5.1 and 5.2 (configurations, stop reasons) and the
//! classification (held-out accuracy planar and spatial, in the default and any orientation,
//! confusion matrices, the real objects' predictions beside the tables') are
//! `cc_toolkit::reproduce::wrap`: see `RESULTS.md` at the repository root, sections
//! «Touch-based wraps of the real objects (Figs. 5.5, 5.7; Tables 5.1–5.2)» and «Shape
//! classification from simulated wraps (Tables 5.1–5.2)».
//!
//! Speed of one wrap, planning and collision checking together, by the 3-section wrap arm
//! (`cargo bench --bench cc -- wrap/`, criterion medians): 1.59 ms around bottle 1, 0.31 ms
//! against box 1, 4.26 ms around teapot 1 (target ≤ 10 ms; the dissertation cites hundreds of
//! milliseconds for Mao & Xiao's planner). A chord histogram of a 3-section shape takes
//! 26 µs.

pub mod classify;
pub mod collision;
pub mod descriptor;
mod error;
pub mod gait;
pub mod grow;
pub mod locomotion;
pub mod objects;
pub mod path;
pub mod scenes;
pub mod wrap;

pub use error::PlanError;
pub use gait::{GaitKind, GaitParams, GaitSample, GaitSamples, gait_samples, gait_schedule};
pub use grow::{
    GrowPlan, GrowSettings, GrowStep, GrowthProblem, MAX_GROW_STEPS, Planner, plan_growth,
};
pub use objects::{ObjectClass, ObjectSpec, WrapObject};
pub use path::{DesiredPath, PathSegment};
pub use wrap::{
    TouchPlacement, TouchSettings, Wrap, WrapMode, WrapProblem, WrapSettings, WrapStop,
};

pub use cc_kinematics as kinematics;
