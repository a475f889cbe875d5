//! Statics under load from Python: `ElasticRobot` and `statics` (the Cosserat rod with tendons
//! and the reduced constant-curvature model of `cc-mechanics`).
//!
//! A load case is a dict of `LoadCase` fields: `tensions` (N, one per tendon), `gravity`
//! (m/s², world), `wrenches` (`[{"location": {"at": "tip"}, "force": [..], "moment": [..]}, ..]`,
//! N and N m, world) and `masses` (kg). Solver outcomes are `StaticsResult` objects with a
//! `status`; an equilibrium the solver cannot reach is a status, not an exception.

use crate::array;
use crate::error::{error, invalid};
use crate::value;
use cc_kinematics::{ArcParams, Real};
use cc_mechanics::{
    ArcSettings, ArcSolution, CosseratSettings, CosseratSolution, ElasticRobot, InverseSettings,
    InverseSolution, InverseTarget, LoadCase, PRESET_NAMES, StaticsModel, solve_arcs,
    solve_cosserat, solve_tensions,
};
use numpy::PyArrayDyn;
use pyo3::prelude::*;
use std::time::Instant;

/// Adds the mechanics functions and classes to the module.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyElasticRobot>()?;
    m.add_class::<StaticsResult>()?;
    m.add_function(wrap_pyfunction!(statics, m)?)?;
    m.add_class::<InverseResult>()?;
    m.add_function(wrap_pyfunction!(statics_inverse, m)?)?;
    Ok(())
}

/// A robot with mechanical parameters (stiffness, mass, tendon routes), in SI units.
#[pyclass(module = "cc_toolkit", name = "ElasticRobot", frozen, eq)]
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct PyElasticRobot {
    inner: ElasticRobot,
}

#[pymethods]
impl PyElasticRobot {
    /// A preset by name: one of `ElasticRobot.preset_names()`.
    #[staticmethod]
    fn preset(name: &str) -> PyResult<Self> {
        ElasticRobot::preset(name)
            .map(|inner| Self { inner })
            .ok_or_else(|| {
                invalid(format!(
                    "unknown elastic robot preset {name:?}; expected one of: {}",
                    PRESET_NAMES.join(", ")
                ))
            })
    }

    /// The names `ElasticRobot.preset` accepts.
    #[staticmethod]
    fn preset_names() -> Vec<&'static str> {
        PRESET_NAMES.to_vec()
    }

    /// A robot from its JSON description (the format of `to_json`).
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        let de = &mut serde_json::Deserializer::from_str(text);
        let inner: ElasticRobot = serde_path_to_error::deserialize(de)
            .map_err(|e| invalid(format!("elastic robot at `{}`: {}", e.path(), e.inner())))?;
        Ok(Self { inner })
    }

    /// The JSON description.
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.inner).map_err(|e| invalid(e.to_string()))
    }

    /// Number of sections.
    #[getter]
    fn section_count(&self) -> usize {
        self.inner.section_count()
    }

    /// Number of tendons (the length of a load case's `tensions`).
    #[getter]
    fn tendon_count(&self) -> usize {
        self.inner.tendon_count()
    }

    /// Reference length of the backbone, m.
    #[getter]
    fn length(&self) -> Real {
        self.inner.length()
    }

    /// Mass of the body, kg.
    #[getter]
    fn mass(&self) -> Real {
        self.inner.mass()
    }

    fn __repr__(&self) -> String {
        format!(
            "ElasticRobot(name={:?}, sections={}, tendons={})",
            self.inner.name().unwrap_or(""),
            self.inner.section_count(),
            self.inner.tendon_count()
        )
    }
}

#[derive(Clone, Debug)]
enum Solution {
    Cosserat(Box<CosseratSolution>),
    Arc(Box<ArcSolution>),
}

/// An equilibrium (or the best iterate on the way to one). Frames: world; units: m, N, N m.
#[pyclass(module = "cc_toolkit", name = "StaticsResult", frozen)]
#[derive(Clone, Debug)]
pub(crate) struct StaticsResult {
    solution: Solution,
    robot: ElasticRobot,
    loads: LoadCase,
    time_us: Real,
}

impl StaticsResult {
    fn arcs(&self) -> Vec<ArcParams> {
        match &self.solution {
            Solution::Cosserat(s) => s.fit_arcs(&self.robot),
            Solution::Arc(s) => s.arcs(),
        }
    }
}

#[pymethods]
impl StaticsResult {
    /// "converged", "iteration_limit", "stalled" or "non_finite".
    #[getter]
    fn status(&self) -> PyResult<String> {
        let status = match &self.solution {
            Solution::Cosserat(s) => s.status,
            Solution::Arc(s) => s.status,
        };
        match serde_json::to_value(status).map_err(|e| invalid(e.to_string()))? {
            serde_json::Value::String(s) => Ok(s),
            other => Ok(other.to_string()),
        }
    }
    /// True when the solve converged.
    #[getter]
    fn converged(&self) -> bool {
        match &self.solution {
            Solution::Cosserat(s) => s.converged(),
            Solution::Arc(s) => s.converged(),
        }
    }
    /// "cosserat" or "arc".
    #[getter]
    fn model(&self) -> &'static str {
        match self.solution {
            Solution::Cosserat(_) => "cosserat",
            Solution::Arc(_) => "arc",
        }
    }
    /// Scaled residual (rad-equivalent) of the final iterate.
    #[getter]
    fn residual(&self) -> Real {
        match &self.solution {
            Solution::Cosserat(s) => s.residual,
            Solution::Arc(s) => s.residual,
        }
    }
    /// Newton iterations, continuation included.
    #[getter]
    fn iterations(&self) -> usize {
        match &self.solution {
            Solution::Cosserat(s) => s.iterations,
            Solution::Arc(s) => s.iterations,
        }
    }
    /// Wall-clock time of the solve, µs.
    #[getter]
    fn solve_time_us(&self) -> Real {
        self.time_us
    }
    /// Tool frame, (4, 4), m.
    #[getter]
    fn tip<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<Real>>> {
        let tip = match &self.solution {
            Solution::Cosserat(s) => s.tip,
            Solution::Arc(s) => s.tip,
        };
        let mut out = Vec::with_capacity(16);
        array::push_pose(&tip, &mut out);
        array::new_array(py, out, &[4, 4])
    }
    /// Tip plate of every section, (n, 4, 4).
    #[getter]
    fn tip_plates<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<Real>>> {
        let plates = match &self.solution {
            Solution::Cosserat(s) => &s.tip_plates,
            Solution::Arc(s) => &s.tip_plates,
        };
        let mut out = Vec::with_capacity(16 * plates.len());
        for p in plates {
            array::push_pose(p, &mut out);
        }
        array::new_array(py, out, &[plates.len(), 4, 4])
    }
    /// Tendon lengths along their spans at equilibrium, m.
    #[getter]
    fn tendon_lengths(&self) -> Vec<Real> {
        match &self.solution {
            Solution::Cosserat(s) => s.tendon_lengths.clone(),
            Solution::Arc(s) => s.tendon_lengths.clone(),
        }
    }
    /// One constant-curvature arc per section, (n, 3) `(s, κ, φ)`: the reduced model's arcs,
    /// or the arcs through the Cosserat shape's tip plates.
    #[getter]
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<Real>>> {
        let arcs = self.arcs();
        let mut out = Vec::with_capacity(3 * arcs.len());
        array::arc_rows(&arcs, &mut out);
        array::new_array(py, out, &[arcs.len(), 3])
    }
    /// Backbone positions, `per_section + 1` per section, m (Cosserat: re-integrated from the
    /// solution; arc model: points on its arcs).
    #[pyo3(signature = (per_section = 20))]
    fn backbone<'py>(
        &self,
        py: Python<'py>,
        per_section: usize,
    ) -> PyResult<Bound<'py, PyArrayDyn<Real>>> {
        const MAX: usize = 100_000;
        if per_section == 0 || per_section > MAX {
            return Err(invalid(format!(
                "`per_section` must be in 1..={MAX}, got {per_section}"
            )));
        }
        let mut out = Vec::new();
        match &self.solution {
            Solution::Cosserat(s) => {
                let points = s
                    .sample(&self.robot, &self.loads, per_section)
                    .map_err(error)?;
                for p in &points {
                    out.extend(p.position().iter());
                }
            }
            Solution::Arc(s) => {
                let mut base = *self.robot.base();
                for (e, (plate, sec)) in s
                    .config
                    .iter()
                    .zip(s.tip_plates.iter().zip(self.robot.sections()))
                {
                    for k in 0..=per_section {
                        let t = k as Real / per_section as Real;
                        let p = base * e.sub_arc(t).transform();
                        out.extend(p.translation.vector.iter());
                    }
                    base = plate * sec.connector;
                }
            }
        }
        let n = out.len() / 3;
        array::new_array(py, out, &[n, 3])
    }
    /// The 6 × 6 compliance of the tool frame (Cosserat model): world-frame tip twist
    /// `(δp, δθ)` (m, rad) per unit world-frame wrench `(δF, δM)` (N, N m) at the tool frame.
    fn compliance<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<Real>>> {
        let Solution::Cosserat(s) = &self.solution else {
            return Err(invalid(
                "the compliance is computed by the Cosserat model: solve with model=\"cosserat\"",
            ));
        };
        let c = s.compliance(&self.robot, &self.loads).map_err(error)?;
        let mut out = Vec::with_capacity(36);
        for r in 0..6 {
            out.extend(c.row(r).iter());
        }
        array::new_array(py, out, &[6, 6])
    }
    /// Reduced model only: the twist each section would take and the arcs cannot, rad.
    #[getter]
    fn twist(&self) -> Option<Vec<Real>> {
        match &self.solution {
            Solution::Arc(s) => Some(s.twist.clone()),
            Solution::Cosserat(_) => None,
        }
    }
    fn __repr__(&self) -> PyResult<String> {
        Ok(format!(
            "StaticsResult(model={:?}, status={:?}, residual={:.3e}, iterations={})",
            self.model(),
            self.status()?,
            self.residual(),
            self.iterations()
        ))
    }
}

/// The equilibrium of `robot` under `loads` (a dict of `LoadCase` fields).
///
/// `model`: "cosserat" (the rod with tendons: bending, torsion, shear, extension) or "arc" (each
/// section a constant-curvature arc minimising the elastic energy); `settings`: a dict of
/// `CosseratSettings` or `ArcSettings` fields; `warm`: a previous `StaticsResult` of the same
/// robot and model to start from (one step of a slowly changing load).
#[pyfunction]
#[pyo3(signature = (robot, loads, model = "cosserat", settings = None, warm = None))]
fn statics(
    py: Python<'_>,
    robot: &PyElasticRobot,
    loads: &Bound<'_, PyAny>,
    model: &str,
    settings: Option<&Bound<'_, PyAny>>,
    warm: Option<&StaticsResult>,
) -> PyResult<StaticsResult> {
    let loads: LoadCase = value::settings(Some(loads), "loads")?;
    let r = &robot.inner;
    let solution = match model {
        "cosserat" => {
            let s: CosseratSettings = value::settings(settings, "settings")?;
            let warm = match warm.map(|w| &w.solution) {
                None => None,
                Some(Solution::Cosserat(w)) => Some(&**w),
                Some(Solution::Arc(_)) => {
                    return Err(invalid(
                        "`warm` is an arc-model result; pass a cosserat one",
                    ));
                }
            };
            let t0 = Instant::now();
            let sol = py
                .detach(|| solve_cosserat(r, &loads, &s, warm))
                .map_err(error)?;
            (Solution::Cosserat(Box::new(sol)), t0.elapsed())
        }
        "arc" => {
            let s: ArcSettings = value::settings(settings, "settings")?;
            let warm = match warm.map(|w| &w.solution) {
                None => None,
                Some(Solution::Arc(w)) => Some(&**w),
                Some(Solution::Cosserat(_)) => {
                    return Err(invalid(
                        "`warm` is a cosserat result; pass an arc-model one",
                    ));
                }
            };
            let t0 = Instant::now();
            let sol = py
                .detach(|| solve_arcs(r, &loads, &s, warm))
                .map_err(error)?;
            (Solution::Arc(Box::new(sol)), t0.elapsed())
        }
        other => {
            return Err(invalid(format!(
                "`model` must be \"cosserat\" or \"arc\", got {other:?}"
            )));
        }
    };
    Ok(StaticsResult {
        solution: solution.0,
        robot: r.clone(),
        loads,
        time_us: solution.1.as_secs_f64() * 1e6,
    })
}

/// The result of `statics_inverse`: the best tensions found, however the solve ended.
#[pyclass(module = "cc_toolkit", name = "InverseStaticsResult", frozen)]
#[derive(Clone, Debug)]
pub(crate) struct InverseResult {
    solution: InverseSolution,
    time_us: Real,
}

#[pymethods]
impl InverseResult {
    /// "converged", "iteration_limit", "infeasible" (a tendon would have to push) or
    /// "stalled".
    #[getter]
    fn status(&self) -> &'static str {
        self.solution.status.as_str()
    }
    /// True when the tip is within both tolerances of the target.
    #[getter]
    fn converged(&self) -> bool {
        self.solution.status == cc_mechanics::InverseStatus::Converged
    }
    /// Tensions, N, in the robot's tendon order.
    #[getter]
    fn tensions(&self) -> Vec<Real> {
        self.solution.tensions.clone()
    }
    /// Tool frame at those tensions under the load, (4, 4), m.
    #[getter]
    fn tip<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<Real>>> {
        let mut out = Vec::with_capacity(16);
        array::push_pose(&self.solution.tip, &mut out);
        array::new_array(py, out, &[4, 4])
    }
    /// Distance of the tip from the target, m.
    #[getter]
    fn position_error(&self) -> Real {
        self.solution.position_error
    }
    /// Rotation angle between the tip and the target, rad (0 for a position target).
    #[getter]
    fn orientation_error(&self) -> Real {
        self.solution.orientation_error
    }
    /// Tendon lengths along their spans at the equilibrium, m.
    #[getter]
    fn tendon_lengths(&self) -> Vec<Real> {
        self.solution.tendon_lengths.clone()
    }
    /// (n, 3) arcs (s, kappa, phi) of the equilibrium, actual lengths.
    #[getter]
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<Real>>> {
        let mut out = Vec::new();
        array::arc_rows(&self.solution.config, &mut out);
        array::new_array(py, out, &[self.solution.config.len(), 3])
    }
    /// Levenberg–Marquardt iterations.
    #[getter]
    fn iterations(&self) -> usize {
        self.solution.iterations
    }
    /// Forward equilibrium solves, trial steps included.
    #[getter]
    fn forward_solves(&self) -> usize {
        self.solution.forward_solves
    }
    /// Wall-clock time of the solve, µs.
    #[getter]
    fn solve_time_us(&self) -> Real {
        self.time_us
    }
    fn __repr__(&self) -> String {
        format!(
            "InverseStaticsResult(status={:?}, position_error={:.3e} m, iterations={})",
            self.solution.status.as_str(),
            self.solution.position_error,
            self.solution.iterations
        )
    }
}

/// Tensions that put the tool frame of `robot` at `target` under `loads`.
///
/// `target`: a (4, 4) pose or a (3,) position, m, world frame; `loads`: a dict of
/// `LoadCase` fields (its `tensions`, if given, are the start; default all zero);
/// `model`: "cosserat" or "arc"; `settings`: a dict of `InverseSettings` fields
/// (`max_iterations`, `position_tolerance` m, `orientation_tolerance` rad, `cosserat`,
/// `arc`). Module lengths follow from the tensions (axial stiffness).
#[pyfunction]
#[pyo3(signature = (robot, target, loads = None, model = "cosserat", settings = None))]
fn statics_inverse(
    py: Python<'_>,
    robot: &PyElasticRobot,
    target: &Bound<'_, PyAny>,
    loads: Option<&Bound<'_, PyAny>>,
    model: &str,
    settings: Option<&Bound<'_, PyAny>>,
) -> PyResult<InverseResult> {
    let loads: LoadCase = value::settings(loads, "loads")?;
    let mut s: InverseSettings = value::settings(settings, "settings")?;
    s.model = match model {
        "cosserat" => StaticsModel::Cosserat,
        "arc" => StaticsModel::Arc,
        other => {
            return Err(invalid(format!(
                "`model` must be \"cosserat\" or \"arc\", got {other:?}"
            )));
        }
    };
    let target = match crate::ik::targets(target)? {
        (t, array::Batch::One) => InverseTarget {
            pose: t[0].pose,
            orientation: !t[0].position_only,
        },
        (_, array::Batch::Many(n)) => {
            return Err(invalid(format!(
                "`target` must be one (4, 4) pose or (3,) position, got a batch of {n}"
            )));
        }
    };
    let r = &robot.inner;
    let t0 = Instant::now();
    let solution = py
        .detach(|| solve_tensions(r, &target, &loads, &s))
        .map_err(error)?;
    Ok(InverseResult {
        solution,
        time_us: t0.elapsed().as_secs_f64() * 1e6,
    })
}
