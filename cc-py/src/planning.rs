//! Planning from Python: grow-to-shape (`grow`), gait schedules (`gait`), locomotion on the
//! ground (`locomote`), touch-based wrapping (`wrap`) and the shape classifier
//! (`ShapeClassifier`) of `cc-planning`.
//!
//! Settings are dicts with the field names of the Rust settings structs (missing fields keep
//! their defaults); objects are dicts in the `cctk wrap` format
//! (`{"kind": "bottle", "diameter": m, "height": m}`, `{"kind": "box", "size": [x, y, z]}`, …).
//! Results are plain dicts and NumPy arrays.

use crate::array;
use crate::error::{error, invalid};
use crate::robot::PyRobot;
use crate::value;
use cc_kinematics::Real;
use cc_planning::classify::{
    Perturbation, ShapeClassifier, SvmSettings, WrapDatasetSettings, simulate_dataset, trial,
};
use cc_planning::objects::ObjectFamilies;
use cc_planning::{
    DesiredPath, GaitKind, GaitParams, GrowSettings, PathSegment, WrapMode, WrapObject,
    WrapProblem, WrapSettings, gait_schedule, plan_growth,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rand::SeedableRng;
use rand::rngs::StdRng;

/// Most wraps one call may ask for (each is a whole planning run).
const MAX_WRAPS: usize = 100;

/// Adds the planning functions and classes to the module.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(grow, m)?)?;
    m.add_function(wrap_pyfunction!(gait, m)?)?;
    m.add_function(wrap_pyfunction!(wrap, m)?)?;
    m.add_class::<PyShapeClassifier>()?;
    m.add_function(wrap_pyfunction!(locomote, m)?)?;
    Ok(())
}

/// Grow-to-shape (follow-the-leader) planning of `robot` along a desired path.
///
/// `path`: `(m, 3)` rows `(S, K, Φ)` of constant-curvature segments (m, 1/m, rad) starting at
/// the base along `+z`. `settings`: a dict of `GrowSettings` fields (`planner`: "full",
/// "heuristic" or "selective"; `steps`; `path_weight`; …). Returns a dict with `config`
/// `(steps + 1, n, 3)`, `tendon_lengths` `(steps + 1, n, 3)`, `base_offset`, `path_error`,
/// `path_error_rms`, `tip_error`, `solve_time_us` (one entry per step, m and µs) and the
/// maxima `max_path_error`, `max_tip_error`, `solve_time_us_per_step`.
#[pyfunction]
#[pyo3(signature = (robot, path, settings = None))]
fn grow<'py>(
    py: Python<'py>,
    robot: &PyRobot,
    path: &Bound<'py, PyAny>,
    settings: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let a = array::real(path, "path")?;
    let view = a.as_array();
    let shape = view.shape().to_vec();
    if shape.len() != 2 || shape[1] != 3 || shape[0] == 0 {
        return Err(invalid(format!(
            "`path` must have shape (m, 3) with m ≥ 1 rows (S, K, Φ), got {shape:?}"
        )));
    }
    let flat: Vec<Real> = view.iter().copied().collect();
    let segments: Vec<PathSegment> = flat
        .chunks_exact(3)
        .map(|r| PathSegment {
            length: r[0],
            curvature: r[1],
            direction: r[2],
        })
        .collect();
    let settings: GrowSettings = value::settings(settings, "settings")?;
    let r = &robot.inner;
    let plan = py
        .detach(|| {
            let path = DesiredPath::new(segments, r)?;
            plan_growth(r, &path, &settings)
        })
        .map_err(error)?;
    let n = r.section_count();
    let k = plan.steps.len();
    let out = PyDict::new(py);
    let mut config = Vec::with_capacity(k * n * 3);
    for s in &plan.steps {
        array::arc_rows(&s.config, &mut config);
    }
    out.set_item("config", array::new_array(py, config, &[k, n, 3])?)?;
    let tendons: Vec<Real> = plan
        .steps
        .iter()
        .flat_map(|s| s.tendon_lengths.iter().flatten().copied())
        .collect();
    out.set_item("tendon_lengths", array::new_array(py, tendons, &[k, n, 3])?)?;
    let column = |f: fn(&cc_planning::GrowStep) -> Real| plan.steps.iter().map(f).collect();
    out.set_item(
        "base_offset",
        array::new_array(py, column(|s| s.base_offset), &[k])?,
    )?;
    out.set_item(
        "path_error",
        array::new_array(py, column(|s| s.path_error), &[k])?,
    )?;
    out.set_item(
        "path_error_rms",
        array::new_array(py, column(|s| s.path_error_rms), &[k])?,
    )?;
    out.set_item(
        "tip_error",
        array::new_array(py, column(|s| s.tip_error), &[k])?,
    )?;
    out.set_item(
        "solve_time_us",
        array::new_array(py, column(|s| s.solve_time_us), &[k])?,
    )?;
    out.set_item("max_path_error", plan.max_path_error)?;
    out.set_item("max_tip_error", plan.max_tip_error)?;
    out.set_item("solve_time_us_per_step", plan.solve_time_us_per_step)?;
    Ok(out)
}

/// The serpentine or sidewinding schedule (eqs. 5.1/5.2 of the dissertation) of `modules`
/// modules over `duration` s at `rate_hz` samples per second.
///
/// `kind`: "serpentine" or "sidewinding"; `params`: a dict of `GaitParams` fields over the
/// kind's defaults (`bend` β rad, `offset` α rad, `rate` γ or ω rad/s). Returns a dict with
/// `t` `(k,)` s, `config` `(k, modules, 3)` arcs and `tendon_lengths` `(k, modules, 3)` m.
#[pyfunction]
#[pyo3(signature = (robot, kind = "serpentine", params = None, modules = 4, duration = 2.0, rate_hz = 50.0))]
fn gait<'py>(
    py: Python<'py>,
    robot: &PyRobot,
    kind: &str,
    params: Option<&Bound<'py, PyAny>>,
    modules: usize,
    duration: Real,
    rate_hz: Real,
) -> PyResult<Bound<'py, PyDict>> {
    let params = gait_params(kind, params)?;
    let r = &robot.inner;
    let schedule = py
        .detach(|| gait_schedule(r, &params, modules, duration, rate_hz))
        .map_err(error)?;
    let k = schedule.len();
    let out = PyDict::new(py);
    let t: Vec<Real> = schedule.iter().map(|s| s.t).collect();
    out.set_item("t", array::new_array(py, t, &[k])?)?;
    let mut config = Vec::with_capacity(k * modules * 3);
    for s in &schedule {
        array::arc_rows(&s.config, &mut config);
    }
    out.set_item("config", array::new_array(py, config, &[k, modules, 3])?)?;
    let tendons: Vec<Real> = schedule
        .iter()
        .flat_map(|s| s.tendon_lengths.iter().flatten().copied())
        .collect();
    out.set_item(
        "tendon_lengths",
        array::new_array(py, tendons, &[k, modules, 3])?,
    )?;
    Ok(out)
}

fn gait_params(kind: &str, params: Option<&Bound<'_, PyAny>>) -> PyResult<GaitParams> {
    let kind = match kind {
        "serpentine" => GaitKind::Serpentine,
        "sidewinding" => GaitKind::Sidewinding,
        other => {
            return Err(invalid(format!(
                "`kind` must be \"serpentine\" or \"sidewinding\", got {other:?}"
            )));
        }
    };
    let mut base =
        serde_json::to_value(GaitParams::of(kind)).map_err(|e| invalid(e.to_string()))?;
    if let Some(p) = params.filter(|p| !p.is_none()) {
        let given: serde_json::Value = value::from_py(p, "params")?;
        if given.get("kind").is_some() {
            return Err(invalid("`params.kind`: choose the gait with `kind`"));
        }
        value::overlay_value(&mut base, given, "params")?;
    }
    serde_json::from_value(base).map_err(|e| invalid(format!("`params`: {e}")))
}

/// The OriSnake on the ground (section 5.1): the gait of `kind` with `params` (a dict of
/// `GaitParams` fields over the kind's defaults: `bend` β rad, `offset` α rad, `rate` γ or ω
/// rad/s) simulated quasi-statically on wheels with Coulomb friction. `settings`: a dict of
/// `LocomotionSettings` fields (`duration` s, `rate_hz`, …); `body`: a dict of `SnakeBody`
/// fields over the OriSnake's. Returns a dict with `t` `(k,)` s, `com` `(k, 2)` m and
/// `heading` `(k,)` rad (world frame, z up), `speed` m/s, `body_lengths_per_s`,
/// `rotation_per_period` rad, `follow` (whether the motors kept up) and the step counts.
#[pyfunction]
#[pyo3(signature = (kind = "serpentine", params = None, settings = None, body = None))]
fn locomote<'py>(
    py: Python<'py>,
    kind: &str,
    params: Option<&Bound<'py, PyAny>>,
    settings: Option<&Bound<'py, PyAny>>,
    body: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    use cc_planning::locomotion::{LocomotionSettings, SnakeBody, simulate};
    let gait = gait_params(kind, params)?;
    let settings: LocomotionSettings = value::settings(settings, "settings")?;
    let body: SnakeBody = match body.filter(|b| !b.is_none()) {
        None => SnakeBody::orisnake(),
        Some(b) => {
            let mut base =
                serde_json::to_value(SnakeBody::orisnake()).map_err(|e| invalid(e.to_string()))?;
            value::overlay_value(&mut base, value::from_py(b, "body")?, "body")?;
            serde_json::from_value(base).map_err(|e| invalid(format!("`body`: {e}")))?
        }
    };
    let run = py
        .detach(|| simulate(&body, &gait, &settings))
        .map_err(error)?;
    let out = value::to_py(py, &run)?.cast_into::<PyDict>()?;
    let k = run.samples.len();
    let t: Vec<Real> = run.samples.iter().map(|s| s.t).collect();
    let com: Vec<Real> = run.samples.iter().flat_map(|s| s.com).collect();
    let heading: Vec<Real> = run.samples.iter().map(|s| s.heading).collect();
    out.del_item("samples")?;
    out.set_item("t", array::new_array(py, t, &[k])?)?;
    out.set_item("com", array::new_array(py, com, &[k, 2])?)?;
    out.set_item("heading", array::new_array(py, heading, &[k])?)?;
    Ok(out)
}

fn mode(name: &str) -> PyResult<WrapMode> {
    match name {
        "planar" => Ok(WrapMode::Planar),
        "spatial" => Ok(WrapMode::Spatial),
        other => Err(invalid(format!(
            "`mode` must be \"planar\" or \"spatial\", got {other:?}"
        ))),
    }
}

fn wraps_count(wraps: Option<usize>, mode: WrapMode) -> PyResult<usize> {
    let n = wraps.unwrap_or(match mode {
        WrapMode::Planar => 1,
        WrapMode::Spatial => 3,
    });
    if n == 0 || n > MAX_WRAPS {
        return Err(invalid(format!(
            "`wraps` must be in 1..={MAX_WRAPS}, got {n}"
        )));
    }
    Ok(n)
}

/// Touch-based wrapping of an object (section 5.2): the planner sees only which touch
/// sensors fire.
///
/// `object`: a dict (`{"kind": "bottle", "diameter": m, "height": m}`, optional `"pose"`
/// `{"translation": [..], "rotation": [[..], ..]}` in the base frame); `mode`: "planar" or
/// "spatial"; `wraps`: how many (default 1 planar, 3 spatial, with different lifts);
/// `settings`: a dict of `WrapSettings` fields; `seed`: the sensor-miss draws. Returns a list
/// of wraps, each a dict with `lift`, `stop` ("wrapped", "no_feasible_motion",
/// "step_limit") and `steps` (every step's `commanded` and `actual` arcs, true `contacts` and
/// `sensed` contacts).
#[pyfunction]
#[pyo3(signature = (robot, object, mode = "planar", wraps = None, settings = None, seed = 0))]
fn wrap<'py>(
    py: Python<'py>,
    robot: &PyRobot,
    object: &Bound<'py, PyAny>,
    mode: &str,
    wraps: Option<usize>,
    settings: Option<&Bound<'py, PyAny>>,
    seed: u64,
) -> PyResult<Bound<'py, PyAny>> {
    let mode = self::mode(mode)?;
    let n = wraps_count(wraps, mode)?;
    let object: WrapObject = value::from_py(object, "object")?;
    let settings: WrapSettings = value::settings(settings, "settings")?;
    let r = robot.inner.clone();
    let wraps = py
        .detach(|| {
            let problem = WrapProblem::new(r, &object, mode, settings)?;
            problem.wraps(n, &mut StdRng::seed_from_u64(seed))
        })
        .map_err(error)?;
    value::to_py(py, &wraps)
}

/// The shape classifier of section 5.2.7: descriptors of wraps, one-vs-rest linear SVMs with
/// Platt-scaled probabilities over bottle, box and teapot.
#[pyclass(module = "cc_toolkit", name = "ShapeClassifier", frozen)]
#[derive(Clone, Debug)]
pub(crate) struct PyShapeClassifier {
    inner: ShapeClassifier,
}

#[pymethods]
impl PyShapeClassifier {
    /// Trains on simulated wraps of `counts` = (bottles, boxes, teapots) random objects
    /// (position noise 5 mm, yaw noise 0.1 rad), seeded. `dataset`: a dict of
    /// `WrapDatasetSettings` fields over the mode's defaults; `c`: the SVM penalty.
    #[staticmethod]
    #[pyo3(signature = (robot, counts = (10, 10, 6), mode = "planar", dataset = None, c = 1.0, seed = 1))]
    fn train(
        py: Python<'_>,
        robot: &PyRobot,
        counts: (usize, usize, usize),
        mode: &str,
        dataset: Option<&Bound<'_, PyAny>>,
        c: Real,
        seed: u64,
    ) -> PyResult<Self> {
        const MAX_OBJECTS: usize = 10_000;
        let counts = [counts.0, counts.1, counts.2];
        if counts.iter().sum::<usize>() > MAX_OBJECTS {
            return Err(invalid(format!(
                "`counts` must total at most {MAX_OBJECTS} objects, got {}",
                counts.iter().sum::<usize>()
            )));
        }
        let defaults = match self::mode(mode)? {
            WrapMode::Planar => WrapDatasetSettings::default(),
            WrapMode::Spatial => WrapDatasetSettings::spatial(),
        };
        let mut base = serde_json::to_value(defaults).map_err(|e| invalid(e.to_string()))?;
        if let Some(d) = dataset.filter(|d| !d.is_none()) {
            let given: serde_json::Value = value::from_py(d, "dataset")?;
            value::overlay_value(&mut base, given, "dataset")?;
        }
        let settings: WrapDatasetSettings =
            serde_json::from_value(base).map_err(|e| invalid(format!("`dataset`: {e}")))?;
        let r = &robot.inner;
        let noise = Perturbation {
            position: 0.005,
            yaw: 0.1,
            ..Perturbation::none()
        };
        let svm = SvmSettings {
            c,
            ..SvmSettings::default()
        };
        let inner = py.detach(|| {
            let trials = simulate_dataset(
                r,
                &ObjectFamilies::default(),
                counts,
                &settings,
                &noise,
                seed,
                |_, _| {},
            )
            .map_err(error)?;
            ShapeClassifier::train_on(&trials, settings, Some(r.description().clone()), svm)
                .map_err(error)
        })?;
        Ok(Self { inner })
    }

    /// Wraps `object` with the model's settings (`wraps` of them, default as trained) and
    /// classifies the descriptor. Returns a dict with `class`, `probabilities` (per class)
    /// and the wraps' `stops`.
    #[pyo3(signature = (robot, object, wraps = None, seed = 0))]
    fn predict<'py>(
        &self,
        py: Python<'py>,
        robot: &PyRobot,
        object: &Bound<'py, PyAny>,
        wraps: Option<usize>,
        seed: u64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let object: WrapObject = value::from_py(object, "object")?;
        let mut settings = self.inner.dataset;
        settings.wraps = wraps_count(wraps.or(Some(settings.wraps)), settings.mode)?;
        let r = &robot.inner;
        let model = &self.inner;
        let (t, p) = py.detach(|| {
            let mut rng = StdRng::seed_from_u64(seed);
            let t = trial(r, &object, &settings, &Perturbation::none(), &mut rng).map_err(error)?;
            let p = model.predict(&t.descriptor).map_err(error)?;
            Ok::<_, PyErr>((t, p))
        })?;
        let out = PyDict::new(py);
        out.set_item("class", p.class.name())?;
        out.set_item("probabilities", value::to_py(py, &p.probabilities)?)?;
        let stops: Vec<&str> = t.wraps.iter().map(|w| w.stop.name()).collect();
        out.set_item("stops", stops)?;
        Ok(out)
    }

    /// The model as JSON (the `cctk classify` model file).
    fn to_json(&self) -> String {
        self.inner.to_json()
    }

    /// A model from its JSON.
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        Ok(Self {
            inner: ShapeClassifier::from_json(text).map_err(error)?,
        })
    }

    fn __repr__(&self) -> String {
        format!("ShapeClassifier(mode={:?})", self.inner.dataset.mode)
    }
}
