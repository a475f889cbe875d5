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
//! | [`PlanError`] | invalid input and refused plans |

mod error;
mod grow;
mod path;

pub use error::PlanError;
pub use grow::{GrowPlan, GrowSettings, GrowStep, GrowthProblem, Planner, plan_growth};
pub use path::{DesiredPath, PathSegment};

pub use cc_kinematics as kinematics;
