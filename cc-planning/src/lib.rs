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
//! | [`WrapObject`], [`ObjectSpec`], [`objects::ObjectFamilies`] | bottles, boxes, teapots by size, placed next to the arm |
//! | [`WrapProblem`], [`WrapSettings`], [`TouchSettings`] | touch-based planar and spatial wraps with a geometric contact model |
//! | [`Wrap`], [`wrap::WrapStep`], [`WrapStop`] | commanded and actual shapes, contacts, why a wrap stopped |
//! | [`descriptor::ChordHistogram`] | the chord-histogram shape descriptor |
//! | [`classify::ShapeClassifier`], [`classify::simulate_dataset`] | linear SVM with Platt probabilities, trained in simulation, saved as JSON |
//! | [`PlanError`] | invalid input and refused plans |

//!
//! # The inverted-S study (section 3.5), measured
//! `cargo run --release --example grow_to_shape` (3 gen-2 modules without connector
//! offsets, from 0.08 m, 100 growth steps; `S = 0.16 m`, `K = 4.9087 1/m`, `Φ = 0, π, π`):
//!
//! | planner | max path error | max tip error | time per step |
//! | --- | --- | --- | --- |
//! | full optimisation | 2.22 mm | 7.5e-13 mm | 133 µs |
//! | heuristic (eq. 3.10) | 7.82 mm | 7.02 mm | 0.3 µs |
//! | selective | 5.57 mm | 0.51 mm | 8 µs |
//!
//! The dissertation's simulation: 0.0041 mm for full optimisation (ours is at solver
//! precision, see [`grow`](crate::GrowSettings) on the exact tip penalty), selective about
//! 50 % below the heuristic (ours: 93 % below in tip error, 29 % in path error) and about
//! 12× faster than full optimisation (ours: 17×, criterion).
//!
//! The heuristic's tip error shrinks with the minimum module length and approaches the
//! optimisation's, as in Fig. 3.12a: 7.02 mm at 0.08 m, 4.41 at 0.06, 1.95 at 0.04, 0.49 at
//! 0.02, 0.12 at 0.01 and 0.026 mm at 0.005 m. Longer segments (Fig. 3.12b) do *not* lower it
//! here (7.0–7.8 mm for S = 0.16–0.33 m): with base-first growth the transition is always
//! made by a module at its minimum length, so the error depends on `length_min`, not on `S`;
//! the dissertation reports a 2.06 mm decrease, which its text does not explain.
//!
//! Through the scenes of section 3.6 (`cargo run --release --example walls`, default arm with
//! 10 mm connectors, 0.12 m insertion): minimum clearance 24.3 mm (wall with a hole),
//! 15.5 mm (two walls), 45.4 mm (maze) with full optimisation; a wall moved 6 cm sideways is
//! refused with the step, module and obstacle named.
//!
//! # Touch-based wrapping and classification (section 5.2), measured
//! One wrap, planning and collision checking together, by the 3-section wrap arm
//! (`cargo bench --bench cc -- wrap/`, criterion medians): 1.59 ms around bottle 1, 0.31 ms
//! against box 1, 4.26 ms around teapot 1 (target ≤ 10 ms; the dissertation cites hundreds of
//! milliseconds for Mao & Xiao's planner). A chord histogram of a 3-section shape takes
//! 26 µs. Wraps take 14–56 configurations (Tables 5.1/5.2: 10–61).
//!
//! `cargo run --release --example classify` trains on 10 bottles, 10 boxes and 6 teapots as
//! the dissertation did, and tests on 150 held-out objects of other sizes with 10 % missed
//! touches, 5 mm / 5° object-pose noise and 1 mm / 1° shape-measurement noise:
//!
//! | wraps | objects in the default orientation | in any orientation |
//! | --- | --- | --- |
//! | planar, 1 wrap, 3-section arm, mid-section sensors | 92.7 % | 69.3 % |
//! | spatial, 3 wraps (lifts −0.35, 0, 0.35 rad), 4-section arm, distal sensors | 91.3 % | 83.3 % |
//!
//! With four times the training objects (`-- 4`): 93.3 % and 99.3 % in the default
//! orientation, 76.0 % and 93.3 % in any. The confusion that remains is teapots taken for
//! bottles (8 of 50 planar, 12 of 50 spatial; boxes are almost never wrong): a wrap that
//! meets only the spout, or the body without its handle, curls like a wrap of a bottle — the
//! confusion the dissertation reports ("sometimes the handles of the teapots ... are not
//! captured", section 5.2.8). In any orientation, boxes met edge-on and teapots with the
//! spout along the arm lose their distinctive contacts; one planar wrap no longer tells them
//! apart, three wraps in tilted planes mostly still do.

pub mod classify;
pub mod collision;
pub mod descriptor;
mod error;
pub mod gait;
pub mod grow;
pub mod objects;
pub mod path;
pub mod scenes;
pub mod wrap;

pub use error::PlanError;
pub use gait::{GaitKind, GaitParams, GaitSample, gait_schedule};
pub use grow::{GrowPlan, GrowSettings, GrowStep, GrowthProblem, Planner, plan_growth};
pub use objects::{ObjectClass, ObjectSpec, WrapObject};
pub use path::{DesiredPath, PathSegment};
pub use wrap::{
    TouchPlacement, TouchSettings, Wrap, WrapMode, WrapProblem, WrapSettings, WrapStop,
};

pub use cc_kinematics as kinematics;
