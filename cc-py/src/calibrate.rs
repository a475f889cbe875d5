//! Calibration from Python: `Recording`, `CalibrationModel`, `calibrate` and
//! `CalibrationResult`, over [`cc_sensing::calibrate`].
//!
//! A recording is read from a file (opencr-mujoco's ftdcr format in mm, or the generic CSV in
//! m) or built from NumPy arrays: actuator commands `(N, m)` in metres (positive pulls) and
//! measured tip (marker) positions `(N, 3)` in metres, in recording order, with optional
//! pattern labels. The model starts from a robot description (its `actuation` block, if any,
//! gives the starting values), optionally with the servo wiring and hole angles derived from
//! a recording of single-tendon pulls, exactly as `cctk calibrate --pulls`. The fit runs
//! without the GIL.
//!
//! The Rust `Model` is `CalibrationModel` here (a bare `cc_toolkit.Model` would be ambiguous
//! beside `ShapeModel`).

use crate::array;
use crate::error::{error, invalid};
use crate::robot::PyRobot;
use crate::value;
use cc_kinematics::Real;
use cc_kinematics::nalgebra::Vector3;
use cc_sensing::calibrate::{
    self as cal, Calibration, CalibrationSettings, CommandStatus, FitStatus, Format, Group, Model,
    Recording, Wiring,
};
use numpy::PyArrayDyn;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Adds the calibration functions and classes to the module.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyRecording>()?;
    m.add_class::<PyModel>()?;
    m.add_class::<CalibrationResult>()?;
    m.add_function(wrap_pyfunction!(calibrate, m)?)?;
    m.add_function(wrap_pyfunction!(nominal_robot, m)?)?;
    Ok(())
}

/// Most samples a recording built from arrays may hold (10⁷; the files have no limit but
/// their size).
const MAX_SAMPLES: usize = 10_000_000;

/// A recording: actuator commands and measured tip positions, sample by sample in recording
/// order (SI: m, s).
#[pyclass(module = "cc_toolkit", name = "Recording", frozen)]
#[derive(Clone, Debug)]
pub(crate) struct PyRecording {
    pub(crate) inner: Recording,
}

fn format(name: &str) -> PyResult<Option<Format>> {
    match name {
        "auto" => Ok(None),
        "ftdcr" => Ok(Some(Format::Ftdcr)),
        "generic" => Ok(Some(Format::Generic)),
        other => Err(invalid(format!(
            "`format` must be \"auto\", \"ftdcr\" or \"generic\", got {other:?}"
        ))),
    }
}

/// The finite values of a 2-D real array argument with `cols` columns (any number when
/// `None`), row-major, with its row count.
fn matrix(
    obj: &Bound<'_, PyAny>,
    cols: Option<usize>,
    name: &str,
) -> PyResult<(Vec<Real>, usize, usize)> {
    let a = array::real(obj, name)?;
    let view = a.as_array();
    let shape = view.shape();
    let ok = shape.len() == 2 && cols.is_none_or(|c| shape[1] == c);
    if !ok {
        let want = cols.map_or_else(|| "(N, m)".to_owned(), |c| format!("(N, {c})"));
        return Err(invalid(format!(
            "`{name}` must have shape {want}, got {shape:?}"
        )));
    }
    let (rows, width) = (shape[0], shape[1]);
    let flat: Vec<Real> = view.iter().copied().collect();
    if let Some(k) = flat.iter().position(|v| !v.is_finite()) {
        return Err(invalid(format!(
            "`{name}[{}, {}]` = {}: must be finite",
            k / width.max(1),
            k % width.max(1),
            flat[k]
        )));
    }
    Ok((flat, rows, width))
}

#[pymethods]
impl PyRecording {
    /// A recording from arrays: `commands` `(N, m)` actuator commands (m, positive pulls,
    /// columns named by `channels`, default `actuator_<k>_m`), `tips` `(N, 3)` measured tip
    /// (marker) positions (m, the tracker's frame), optional `labels` (N pattern labels; they
    /// name the per-pattern residuals) and `timestamps` (N, s, non-decreasing; default
    /// 0, 1, 2, …). The rows are in recording order (the play of the tendons depends on it).
    #[new]
    #[pyo3(signature = (commands, tips, labels = None, timestamps = None, channels = None))]
    fn new(
        commands: &Bound<'_, PyAny>,
        tips: &Bound<'_, PyAny>,
        labels: Option<Vec<String>>,
        timestamps: Option<&Bound<'_, PyAny>>,
        channels: Option<Vec<String>>,
    ) -> PyResult<Self> {
        let (c, n, m) = matrix(commands, None, "commands")?;
        let (t, nt, _) = matrix(tips, Some(3), "tips")?;
        if n == 0 {
            return Err(invalid("`commands`: the recording is empty (no samples)"));
        }
        if m == 0 {
            return Err(invalid("`commands` has no actuator columns"));
        }
        if n > MAX_SAMPLES {
            return Err(invalid(format!(
                "`commands`: at most {MAX_SAMPLES} samples, got {n}"
            )));
        }
        if nt != n {
            return Err(invalid(format!(
                "`tips` has {nt} rows but `commands` has {n}: one tip per sample"
            )));
        }
        let labels = labels.unwrap_or_else(|| vec![String::new(); n]);
        if labels.len() != n {
            return Err(invalid(format!(
                "`labels` has {} entries but the recording has {n} samples",
                labels.len()
            )));
        }
        let timestamps = match timestamps.filter(|t| !t.is_none()) {
            None => (0..n).map(|i| i as Real).collect(),
            Some(obj) => {
                let a = array::real(obj, "timestamps")?;
                let v: Vec<Real> = a.as_array().iter().copied().collect();
                if a.as_array().ndim() != 1 || v.len() != n {
                    return Err(invalid(format!(
                        "`timestamps` must have shape ({n},), got {:?}",
                        a.as_array().shape()
                    )));
                }
                if let Some(k) = v.iter().position(|x| !x.is_finite()) {
                    return Err(invalid(format!(
                        "`timestamps[{k}]` = {}: must be finite",
                        v[k]
                    )));
                }
                if let Some(k) = (1..n).find(|&k| v[k] < v[k - 1]) {
                    return Err(invalid(format!(
                        "`timestamps[{k}]` = {} is before `timestamps[{}]` = {}: samples must be in recording order",
                        v[k],
                        k - 1,
                        v[k - 1]
                    )));
                }
                v
            }
        };
        let channels =
            channels.unwrap_or_else(|| (0..m).map(|k| format!("actuator_{k}_m")).collect());
        if channels.len() != m {
            return Err(invalid(format!(
                "`channels` has {} names but `commands` has {m} columns",
                channels.len()
            )));
        }
        Ok(Self {
            inner: Recording {
                source: "arrays".into(),
                timestamps,
                labels,
                channels,
                commands: c.chunks_exact(m).map(<[Real]>::to_vec).collect(),
                tips: t
                    .chunks_exact(3)
                    .map(|p| Vector3::new(p[0], p[1], p[2]))
                    .collect(),
                orientations: None,
            },
        })
    }

    /// Reads a recording file: `format` `"ftdcr"` (opencr-mujoco: `servo_<id>_mm` columns and
    /// the tip in mm, converted to m), `"generic"` (`*_m` actuator columns and `tip_x_m,
    /// tip_y_m, tip_z_m` in m) or `"auto"` (ftdcr when a header ends in `_mm`). Rows are
    /// sorted by `timestamp`.
    #[staticmethod]
    #[pyo3(signature = (path, format = "auto"))]
    fn read(path: std::path::PathBuf, format: &str) -> PyResult<Self> {
        let inner = match self::format(format)? {
            None => Recording::read_any(&path),
            Some(Format::Ftdcr) => Recording::read_ftdcr(&path),
            Some(Format::Generic) => Recording::read_csv(&path),
        }
        .map_err(error)?;
        Ok(Self { inner })
    }

    /// Writes the generic CSV (m), which `Recording.read(path, "generic")` and `cctk
    /// calibrate --format generic` read back exactly.
    fn save(&self, path: std::path::PathBuf) -> PyResult<()> {
        self.inner.write_csv(&path).map_err(error)
    }

    /// The samples at `indices` (in the order given; keep it increasing to keep the
    /// recording order), as a new recording.
    fn select(&self, indices: Vec<usize>) -> PyResult<Self> {
        let n = self.inner.len();
        if let Some(&i) = indices.iter().find(|&&i| i >= n) {
            return Err(invalid(format!(
                "`indices`: {i} is out of range for a recording of {n} samples"
            )));
        }
        let r = &self.inner;
        Ok(Self {
            inner: Recording {
                source: r.source.clone(),
                timestamps: indices.iter().map(|&i| r.timestamps[i]).collect(),
                labels: indices.iter().map(|&i| r.labels[i].clone()).collect(),
                channels: r.channels.clone(),
                commands: indices.iter().map(|&i| r.commands[i].clone()).collect(),
                tips: indices.iter().map(|&i| r.tips[i]).collect(),
                orientations: r
                    .orientations
                    .as_ref()
                    .map(|o| indices.iter().map(|&i| o[i]).collect()),
            },
        })
    }

    /// The samples whose label `keep(label)` accepts, as a new recording.
    fn filter(&self, keep: &Bound<'_, PyAny>) -> PyResult<Self> {
        let mut idx = Vec::new();
        for (i, l) in self.inner.labels.iter().enumerate() {
            if keep.call1((l.as_str(),))?.is_truthy()? {
                idx.push(i);
            }
        }
        self.select(idx)
    }

    /// Actuator commands `(N, m)`, m, columns in `channels` order.
    #[getter]
    fn commands<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<Real>>> {
        let m = self.inner.channels.len();
        let data: Vec<Real> = self.inner.commands.iter().flatten().copied().collect();
        array::new_array(py, data, &[self.inner.len(), m])
    }

    /// Measured tip positions `(N, 3)`, m.
    #[getter]
    fn tips<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<Real>>> {
        let data: Vec<Real> = self
            .inner
            .tips
            .iter()
            .flat_map(|p| p.iter().copied())
            .collect();
        array::new_array(py, data, &[self.inner.len(), 3])
    }

    /// Time of each sample `(N,)`, s.
    #[getter]
    fn timestamps<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<Real>>> {
        array::new_array(py, self.inner.timestamps.clone(), &[self.inner.len()])
    }

    /// Pattern label of each sample.
    #[getter]
    fn labels(&self) -> Vec<String> {
        self.inner.labels.clone()
    }

    /// Name of each actuator column.
    #[getter]
    fn channels(&self) -> Vec<String> {
        self.inner.channels.clone()
    }

    /// The tip orientations `(N, 4)` as unit quaternions `(w, x, y, z)` where the file has
    /// them, else `None` (the fit does not use them).
    #[getter]
    fn orientations<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArrayDyn<Real>>>> {
        let Some(o) = &self.inner.orientations else {
            return Ok(None);
        };
        let data: Vec<Real> = o.iter().flat_map(|q| [q.w, q.i, q.j, q.k]).collect();
        Ok(Some(array::new_array(py, data, &[o.len(), 4])?))
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Recording({} samples, {} channels, source={:?})",
            self.inner.len(),
            self.inner.channels.len(),
            self.inner.source
        )
    }
}

/// The initial robot of `cctk calibrate --lengths`: fixed-length sections (`lengths`, m, base
/// first) with three tendons each routed from the base `tendon_distance` (m) from the
/// backbone at 120° spacing, continuous routing, the tracked marker `marker` (m) beyond the
/// tip along the tool axis.
#[pyfunction]
#[pyo3(signature = (lengths, tendon_distance, marker = 0.0))]
fn nominal_robot(lengths: Vec<Real>, tendon_distance: Real, marker: Real) -> PyResult<PyRobot> {
    if lengths.is_empty() {
        return Err(invalid("`lengths` must name at least one section"));
    }
    for (name, v) in std::iter::once(("tendon_distance", tendon_distance))
        .chain(std::iter::once(("marker", marker)))
        .chain(lengths.iter().map(|&l| ("lengths", l)))
    {
        if !v.is_finite() {
            return Err(invalid(format!("`{name}` = {v}: must be finite")));
        }
    }
    let inner = cal::nominal_robot(&lengths, tendon_distance, marker).map_err(error)?;
    Ok(PyRobot { inner })
}

/// A calibratable robot: the model of `cc_sensing::calibrate` (constant-curvature sections,
/// tendons that only pull, actuator offsets, gains and play) with its current parameters.
#[pyclass(module = "cc_toolkit", name = "CalibrationModel", frozen)]
#[derive(Clone, Debug)]
pub(crate) struct PyModel {
    inner: Model,
    wiring: Option<Wiring>,
}

#[pymethods]
impl PyModel {
    /// The model of `robot` (continuous routing, at most 5 sections; its `actuation` block,
    /// if any, gives the starting values). With `pulls`, a recording of single-tendon pulls
    /// (labels `rep<k>_tendon<X>_id<Y>_pull`), the servo wiring and hole angles are derived
    /// from it first (`cctk calibrate --pulls`); see `wiring`.
    #[new]
    #[pyo3(signature = (robot, pulls = None))]
    fn new(robot: &PyRobot, pulls: Option<&PyRecording>) -> PyResult<Self> {
        match pulls {
            None => Ok(Self {
                inner: Model::new(&robot.inner).map_err(error)?,
                wiring: None,
            }),
            Some(p) => {
                let w = cal::derive_wiring(&p.inner, &robot.inner)
                    .map_err(|e| crate::error::at("pulls", e))?;
                Ok(Self {
                    inner: Model::with_wiring(&robot.inner, &w).map_err(error)?,
                    wiring: Some(w),
                })
            }
        }
    }

    /// The wiring derived from the pulls (`channel_of_tendon`, `channels`,
    /// `tendon_direction` rad, `tendon_gain` m/m, `numbering`, `hole_angle` rad, `deviation`
    /// rad) as a dict, or `None`.
    #[getter]
    fn wiring<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.wiring
            .as_ref()
            .map(|w| value::to_py(py, w))
            .transpose()
    }

    /// Number of sections.
    #[getter]
    fn sections(&self) -> usize {
        self.inner.sections()
    }

    /// The data channel (recording column name) of each actuator; empty: columns in actuator
    /// order.
    #[getter]
    fn channels(&self) -> Vec<String> {
        self.inner.channels().to_vec()
    }

    /// Every parameter by name (`base_position[0]`, `hole_angle[2]`, `offset[4]`, …), SI
    /// (m, rad, m², or dimensionless), in the order of the full parameter vector.
    #[getter]
    fn parameters(&self) -> Vec<(String, Real)> {
        self.inner
            .parameters()
            .iter()
            .enumerate()
            .map(|(i, &v)| (self.inner.parameter_name(i), v))
            .collect()
    }

    /// The value of `group[index]` (`group`: `"base_position"`, `"base_tilt"`, `"marker"`,
    /// `"hole_angle"`, `"radius"`, `"bending"`, `"tendon_compliance"`, `"axial_compliance"`,
    /// `"gain"`, `"offset"`, `"backlash"`).
    #[pyo3(signature = (group, index = 0))]
    fn parameter(&self, group: &str, index: usize) -> PyResult<Real> {
        let g = self::group(group)?;
        let len = g.len(self.inner.sections());
        if index >= len {
            return Err(invalid(format!(
                "`index` {index} is out of range: `{group}` has {len} entries"
            )));
        }
        Ok(self.inner.parameter(g, index))
    }

    /// The same model with `group[index]` set to `value` (SI).
    #[pyo3(signature = (group, index, value))]
    fn with_parameter(&self, group: &str, index: usize, value: Real) -> PyResult<Self> {
        self.parameter(group, index)?;
        if !value.is_finite() {
            return Err(invalid(format!("`value` = {value}: must be finite")));
        }
        let mut out = self.clone();
        out.inner.set_parameter(self::group(group)?, index, value);
        Ok(out)
    }

    /// The same model with its base placed so that the straight robot's tip is at `tip`
    /// (m, the data's frame; base rotation kept), as `calibrate` starts by default.
    fn with_base_at(&self, tip: &Bound<'_, PyAny>) -> PyResult<Self> {
        let p = point(tip, "tip")?;
        let mut out = self.clone();
        out.inner.place_base(p);
        Ok(out)
    }

    /// The predicted tip of every sample of `recording` `(N, 3)`, m, the recording's frame
    /// (the play runs in recording order from the first sample).
    fn predict<'py>(
        &self,
        py: Python<'py>,
        recording: &PyRecording,
    ) -> PyResult<Bound<'py, PyArrayDyn<Real>>> {
        let tips = py
            .detach(|| self.inner.predict(&recording.inner))
            .map_err(error)?;
        let data: Vec<Real> = tips.iter().flat_map(|p| p.iter().copied()).collect();
        array::new_array(py, data, &[tips.len(), 3])
    }

    /// The prediction against the measurement, as a dict: `rmse_m`, `rmse_aligned_m` (after
    /// removing the mean offset, opencr-mujoco's metric), `max_m`, `max_aligned_m`,
    /// `mean_offset_m` (prediction − measurement), `samples`, `per_pattern` and `per_family`
    /// (`{name: {"rmse_aligned_m", "max_aligned_m", "samples"}}`); lengths in m.
    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        recording: &PyRecording,
    ) -> PyResult<Bound<'py, PyAny>> {
        let e = py
            .detach(|| self.inner.evaluate(&recording.inner))
            .map_err(error)?;
        value::to_py(py, &e)
    }

    /// Motor commands that put the tip (marker) at `target` `(3,)` (m, the data's frame) in
    /// this model, statics included, every tendon kept taut at no less than the tension a
    /// common pull of `pretension` (m) gives the straight robot. A dict: `status`
    /// (`"converged"` within 1 nm, `"iteration_limit"`, `"stalled"` e.g. out of reach, with
    /// the best commands), `commands` `(3n,)` m in actuator order, `channels` (their data
    /// channels), `tensions` `(3n,)` (units of the first section's bending stiffness, 1/m²),
    /// `tip` `(3,)` m, `position_error` m, `iterations`.
    #[pyo3(signature = (target, pretension = 5e-5))]
    fn solve_commands<'py>(
        &self,
        py: Python<'py>,
        target: &Bound<'py, PyAny>,
        pretension: Real,
    ) -> PyResult<Bound<'py, PyDict>> {
        let t = point(target, "target")?;
        let sol = py
            .detach(|| self.inner.solve_commands(t, pretension))
            .map_err(error)?;
        let out = PyDict::new(py);
        out.set_item(
            "status",
            match sol.status {
                CommandStatus::Converged => "converged",
                CommandStatus::IterationLimit => "iteration_limit",
                CommandStatus::Stalled => "stalled",
            },
        )?;
        let nc = sol.commands.len();
        out.set_item("commands", array::new_array(py, sol.commands, &[nc])?)?;
        out.set_item("channels", self.inner.channels().to_vec())?;
        let nl = sol.tensions.len();
        out.set_item("tensions", array::new_array(py, sol.tensions, &[nl])?)?;
        out.set_item(
            "tip",
            array::new_array(py, sol.tip.iter().copied().collect(), &[3])?,
        )?;
        out.set_item("position_error", sol.position_error)?;
        out.set_item("iterations", sol.iterations)?;
        Ok(out)
    }

    /// The shape of every sample: `(arcs, tensions)`, the exponential coordinates `(s, u, v)`
    /// (m, rad, rad) of every section `(N, n, 3)` and the tension of every tendon `(N, 3n)`
    /// (units of the first section's bending stiffness, 1/m²).
    fn shapes<'py>(
        &self,
        py: Python<'py>,
        recording: &PyRecording,
    ) -> PyResult<array::ArrayPair<'py>> {
        let shapes = py
            .detach(|| self.inner.shapes(&recording.inner))
            .map_err(error)?;
        let n = self.inner.sections();
        let arcs: Vec<Real> = shapes
            .iter()
            .flat_map(|s| s.arcs.iter().flat_map(|e| [e.length, e.u, e.v]))
            .collect();
        let tensions: Vec<Real> = shapes.iter().flat_map(|s| s.tensions.clone()).collect();
        Ok((
            array::new_array(py, arcs, &[shapes.len(), n, 3])?,
            array::new_array(py, tensions, &[shapes.len(), 3 * n])?,
        ))
    }

    /// The robot description of this model: the fitted geometry (tendon radii, hole angles,
    /// base pose, marker as the tool connector) and an `actuation` block (channels, offsets,
    /// gains, play, statics). `CalibrationModel(robot)` reads it back; `cc.ik` and
    /// `Robot.forward` use its kinematics.
    fn robot(&self) -> PyResult<PyRobot> {
        Ok(PyRobot {
            inner: self.inner.robot().map_err(error)?,
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "CalibrationModel(sections={}, wiring={})",
            self.inner.sections(),
            self.wiring.is_some()
        )
    }
}

fn group(name: &str) -> PyResult<Group> {
    Group::from_name(name).ok_or_else(|| {
        let known: Vec<&str> = Group::ALL.iter().map(|g| g.name()).collect();
        invalid(format!(
            "`group`: unknown parameter group {name:?}; expected one of: {}",
            known.join(", ")
        ))
    })
}

fn point(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vector3<Real>> {
    Ok(Vector3::from(array::three(obj, name)?))
}

/// The outcome of `calibrate`: how the fit ended, its residuals, every parameter with its
/// uncertainty, and the calibrated model and robot.
#[pyclass(module = "cc_toolkit", name = "CalibrationResult", frozen)]
#[derive(Clone, Debug)]
pub(crate) struct CalibrationResult {
    inner: Calibration,
    validation: Option<cal::Evaluation>,
    settings: CalibrationSettings,
    wiring: Option<Wiring>,
}

#[pymethods]
impl CalibrationResult {
    /// `"converged"`, `"iteration_limit"` or `"no_progress"`.
    #[getter]
    fn status(&self) -> &'static str {
        match self.inner.status {
            FitStatus::Converged => "converged",
            FitStatus::IterationLimit => "iteration_limit",
            FitStatus::NoProgress => "no_progress",
        }
    }

    /// Levenberg–Marquardt iterations.
    #[getter]
    fn iterations(&self) -> usize {
        self.inner.iterations
    }

    /// Model evaluations (with or without the Jacobian).
    #[getter]
    fn evaluations(&self) -> usize {
        self.inner.evaluations
    }

    /// Wall-clock time of the fit, s.
    #[getter]
    fn fit_time_s(&self) -> Real {
        self.inner.fit_time_s
    }

    /// RMS tip error on the training recording, m.
    #[getter]
    fn train_rmse_m(&self) -> Real {
        self.inner.train.rmse_m
    }

    /// RMS tip error on the training recording after removing the mean offset, m.
    #[getter]
    fn train_rmse_aligned_m(&self) -> Real {
        self.inner.train.rmse_aligned_m
    }

    /// RMS tip error on the validation recording, m (`None` without one).
    #[getter]
    fn validation_rmse_m(&self) -> Option<Real> {
        self.validation.as_ref().map(|v| v.rmse_m)
    }

    /// RMS tip error on the validation recording after removing the mean offset, m.
    #[getter]
    fn validation_rmse_aligned_m(&self) -> Option<Real> {
        self.validation.as_ref().map(|v| v.rmse_aligned_m)
    }

    /// The training residuals, as `CalibrationModel.evaluate` gives them (dict).
    #[getter]
    fn train<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        value::to_py(py, &self.inner.train)
    }

    /// The validation residuals (dict), or `None`.
    #[getter]
    fn validation<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.validation
            .as_ref()
            .map(|v| value::to_py(py, v))
            .transpose()
    }

    /// The training residuals per pattern: `{pattern: {"rmse_aligned_m", "max_aligned_m",
    /// "samples"}}`, m.
    #[getter]
    fn per_pattern<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        value::to_py(py, &self.inner.train.per_pattern)
    }

    /// Every parameter, free ones first in fit order, then the fixed ones: dicts with `name`,
    /// `group`, `value` (SI: m, rad, m², or dimensionless), `sd_gauss_newton` and
    /// `sd_cluster` (the pattern-cluster sandwich, the one to quote; both in the value's
    /// unit, 0 when fixed) and `fixed`.
    #[getter]
    fn parameters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        value::to_py(py, &self.inner.parameters)
    }

    /// The ten strongest correlations between free parameters (Gauss–Newton): dicts `a`,
    /// `b`, `value`, strongest first.
    #[getter]
    fn correlations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        value::to_py(py, &self.inner.correlations)
    }

    /// Condition number of `JᵀJ` at the solution, columns scaled to unit norm (`inf` when
    /// singular).
    #[getter]
    fn condition_number(&self) -> Real {
        self.inner.condition_number
    }

    /// The settings the fit ran with (the defaults merged with those given), as a dict.
    #[getter]
    fn settings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        value::to_py(py, &self.settings)
    }

    /// The calibrated model.
    #[getter]
    fn model(&self) -> PyModel {
        PyModel {
            inner: self.inner.model.clone(),
            wiring: self.wiring.clone(),
        }
    }

    /// The calibrated robot description (`CalibrationModel.robot`), the file `cctk
    /// calibrate -o` writes.
    #[getter]
    fn robot(&self) -> PyResult<PyRobot> {
        Ok(PyRobot {
            inner: self.inner.model.robot().map_err(error)?,
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "CalibrationResult(status={:?}, iterations={}, train_rmse_aligned_m={:.3e}{})",
            self.status(),
            self.inner.iterations,
            self.inner.train.rmse_aligned_m,
            self.validation.as_ref().map_or(String::new(), |v| format!(
                ", validation_rmse_aligned_m={:.3e}",
                v.rmse_aligned_m
            ))
        )
    }
}

/// Fits `model` to the `train` recording by Levenberg–Marquardt (`cc_sensing::calibrate`),
/// without the GIL. `settings`: a dict of `CalibrationSettings` fields over the defaults —
/// `fixed` (groups held fixed, default `["marker", "gain"]`), `shared_backlash` (`True`),
/// `loss` (`{"kind": "linear"}` or `{"kind": "cauchy", "scale": m}`), `max_iterations`
/// (100), `tolerance` (1e-8, relative cost decrease), `base_from_first_sample` (`True`). With
/// `validation`, the calibrated model is also evaluated on it.
#[pyfunction]
#[pyo3(signature = (model, train, settings = None, validation = None))]
fn calibrate(
    py: Python<'_>,
    model: &PyModel,
    train: &PyRecording,
    settings: Option<&Bound<'_, PyAny>>,
    validation: Option<&PyRecording>,
) -> PyResult<CalibrationResult> {
    let settings: CalibrationSettings = value::settings(settings, "settings")?;
    let (fit, val) = py.detach(|| {
        let fit = cal::calibrate(&model.inner, &train.inner, &settings).map_err(error)?;
        let val = validation
            .map(|v| {
                fit.model
                    .evaluate(&v.inner)
                    .map_err(|e| crate::error::at("validation", e))
            })
            .transpose()?;
        Ok::<_, PyErr>((fit, val))
    })?;
    Ok(CalibrationResult {
        inner: fit,
        validation: val,
        settings,
        wiring: model.wiring.clone(),
    })
}
