//! `cc_toolkit.ik` and `cc_toolkit.ik_trajectory`: the solvers of `cc-ik` with their four
//! methods, and the result objects.
//!
//! A target is a 4 × 4 pose (full pose) or a 3-vector (position only), m; `(N, 4, 4)` or
//! `(N, 3)` is a batch of independent targets, each solved from the same start, without the
//! GIL. An unreachable target is not an exception: the result's `status` says how the solve
//! ended and `config` holds the best iterate, inside the limits.

use crate::array::{self, Batch};
use crate::error::{error, invalid};
use crate::robot::PyRobot;
use crate::value;
use cc_ik::{Cost, DlsSettings, IkSolution, IkTarget, Method, Space, SqpSettings};
use cc_kinematics::{ExpCoords, Real, Robot};
use numpy::PyArrayDyn;
use pyo3::prelude::*;
use std::time::Instant;

/// The solver names `method` accepts, as `cctk ik --method` spells them.
const METHODS: &str = "\"dls\", \"pose-error\", \"min-curvature\" or \"min-step\"";

/// The solver of `method` with `settings` (a dict of `DlsSettings` or `SqpSettings` fields)
/// and, when given, the iteration `space`.
fn method(
    name: &str,
    settings: Option<&Bound<'_, PyAny>>,
    space: Option<&str>,
) -> PyResult<Method> {
    let space = match space {
        None => None,
        Some("tendon") => Some(Space::Tendon),
        Some("arc") => Some(Space::Arc),
        Some(other) => {
            return Err(invalid(format!(
                "`space` must be \"tendon\" or \"arc\", got {other:?}"
            )));
        }
    };
    let cost = match name {
        "dls" => {
            let mut s: DlsSettings = value::settings(settings, "settings")?;
            if let Some(space) = space {
                s.space = space;
            }
            s.validate().map_err(error)?;
            return Ok(Method::Dls(s));
        }
        "pose-error" => Cost::PoseError,
        "min-curvature" => Cost::MinCurvature,
        "min-step" => Cost::MinStep,
        other => {
            return Err(invalid(format!(
                "`method` must be {METHODS}, got {other:?}"
            )));
        }
    };
    let names_cost = settings
        .and_then(|s| s.cast::<pyo3::types::PyDict>().ok())
        .is_some_and(|d| d.contains("cost").unwrap_or(false));
    if names_cost {
        return Err(invalid(
            "`settings.cost`: the cost is chosen by `method`; leave it out of `settings`",
        ));
    }
    let mut s: SqpSettings = value::settings(settings, "settings")?;
    s.cost = cost;
    if let Some(space) = space {
        s.reach.space = space;
    }
    s.validate().map_err(error)?;
    Ok(Method::Constrained(s))
}

/// The targets in `obj`: `(4, 4)` / `(N, 4, 4)` poses or `(3,)` / `(N, 3)` positions.
pub(crate) fn targets(obj: &Bound<'_, PyAny>) -> PyResult<(Vec<IkTarget>, Batch)> {
    let a = array::real(obj, "target")?;
    let view = a.as_array();
    let pose_batch = array::batch_of(&view, &[4, 4], "target");
    let flat: Vec<Real> = view.iter().copied().collect();
    if let Ok(batch) = pose_batch {
        let targets = flat
            .chunks_exact(16)
            .enumerate()
            .map(|(k, m)| {
                let name = match batch {
                    Batch::One => "target".to_owned(),
                    Batch::Many(_) => format!("target[{k}]"),
                };
                array::pose_from(m, &name).map(IkTarget::pose)
            })
            .collect::<PyResult<Vec<_>>>()?;
        return Ok((targets, batch));
    }
    let batch = array::batch_of(&view, &[3], "target").map_err(|_| {
        invalid(format!(
            "`target` must be a pose, shape (4, 4) or (N, 4, 4), or a position, shape (3,) or \
             (N, 3); got {:?}",
            view.shape()
        ))
    })?;
    let targets = flat
        .chunks_exact(3)
        .map(|p| IkTarget::position([p[0], p[1], p[2]]))
        .collect();
    Ok((targets, batch))
}

/// The start configuration: `initial` (`(n, 3)` arcs, inside the limits) or every section
/// straight at mid-length.
fn start(robot: &PyRobot, initial: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<ExpCoords>> {
    match initial.filter(|i| !i.is_none()) {
        None => Ok(robot.inner.mid_straight()),
        Some(obj) => {
            let (q, batch) = robot.configs(obj, "initial")?;
            if batch != Batch::One {
                return Err(invalid("`initial` must be one configuration, shape (n, 3)"));
            }
            robot
                .inner
                .check_limits(&q)
                .map_err(|e| invalid(format!("initial: {}", crate::error::message(&e))))?;
            Ok(q.iter().map(|a| a.to_exp()).collect())
        }
    }
}

/// The outcome of one IK solve (see `cc_ik::IkSolution`).
#[pyclass(module = "cc_toolkit", name = "IkResult", frozen)]
#[derive(Clone, Debug)]
pub(crate) struct IkResult {
    solution: IkSolution,
    time_us: Real,
}

#[pymethods]
impl IkResult {
    /// How the solve ended: "converged", "iteration_limit", "infeasible" or "stalled".
    #[getter]
    fn status(&self) -> &'static str {
        self.solution.status.as_str()
    }
    /// True when `status == "converged"`.
    #[getter]
    fn converged(&self) -> bool {
        self.solution.converged()
    }
    /// Best configuration found (inside the limits), canonical `(s, κ, φ)` rows, `(n, 3)`.
    #[getter]
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<Real>>> {
        let mut out = Vec::new();
        array::arc_rows(&self.solution.config, &mut out);
        array::new_array(py, out, &[self.solution.config.len(), 3])
    }
    /// The same configuration as tendon lengths, m, `(n, 3)`.
    #[getter]
    fn tendon_lengths<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<Real>>> {
        let out: Vec<Real> = self
            .solution
            .tendon_lengths
            .iter()
            .flatten()
            .copied()
            .collect();
        array::new_array(py, out, &[self.solution.tendon_lengths.len(), 3])
    }
    /// Position error of `config`, m.
    #[getter]
    fn position_error(&self) -> Real {
        self.solution.position_error
    }
    /// Orientation error of `config` (axis-angle norm), rad; 0 for position targets.
    #[getter]
    fn orientation_error(&self) -> Real {
        self.solution.orientation_error
    }
    /// Iterations used, restarts included.
    #[getter]
    fn iterations(&self) -> usize {
        self.solution.iterations
    }
    /// Restarts used.
    #[getter]
    fn restarts(&self) -> usize {
        self.solution.restarts
    }
    /// Wall-clock time of the solve, µs (without the Python call).
    #[getter]
    fn solve_time_us(&self) -> Real {
        self.time_us
    }
    fn __repr__(&self) -> String {
        format!(
            "IkResult(status={:?}, position_error={:.3e}, orientation_error={:.3e}, iterations={}, restarts={})",
            self.status(),
            self.solution.position_error,
            self.solution.orientation_error,
            self.solution.iterations,
            self.solution.restarts
        )
    }
}

/// The outcomes of a batch of IK solves, as arrays with the target index in front.
#[pyclass(module = "cc_toolkit", name = "IkBatchResult", frozen)]
#[derive(Clone, Debug)]
pub(crate) struct IkBatchResult {
    results: Vec<IkResult>,
    sections: usize,
    /// Sum over steps of `Σ |Δl|` for trajectories, m.
    jerkiness: Option<Real>,
}

impl IkBatchResult {
    fn column<'py>(
        &self,
        py: Python<'py>,
        f: impl Fn(&IkResult) -> Real,
    ) -> PyResult<Bound<'py, PyArrayDyn<Real>>> {
        let out: Vec<Real> = self.results.iter().map(f).collect();
        let n = out.len();
        array::new_array(py, out, &[n])
    }
}

#[pymethods]
impl IkBatchResult {
    /// Status of every solve (see `IkResult.status`).
    #[getter]
    fn status(&self) -> Vec<&'static str> {
        self.results.iter().map(|r| r.status()).collect()
    }
    /// Whether each solve converged, `(N,)` bool.
    #[getter]
    fn converged(&self) -> Vec<bool> {
        self.results.iter().map(|r| r.converged()).collect()
    }
    /// Best configurations, `(N, n, 3)` canonical arcs.
    #[getter]
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<Real>>> {
        let mut out = Vec::new();
        for r in &self.results {
            array::arc_rows(&r.solution.config, &mut out);
        }
        array::new_array(py, out, &[self.results.len(), self.sections, 3])
    }
    /// Tendon lengths of the configurations, m, `(N, n, 3)`.
    #[getter]
    fn tendon_lengths<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<Real>>> {
        let out: Vec<Real> = self
            .results
            .iter()
            .flat_map(|r| r.solution.tendon_lengths.iter().flatten().copied())
            .collect();
        array::new_array(py, out, &[self.results.len(), self.sections, 3])
    }
    /// Position errors, m, `(N,)`.
    #[getter]
    fn position_error<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<Real>>> {
        self.column(py, |r| r.solution.position_error)
    }
    /// Orientation errors, rad, `(N,)`.
    #[getter]
    fn orientation_error<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<Real>>> {
        self.column(py, |r| r.solution.orientation_error)
    }
    /// Iterations of every solve.
    #[getter]
    fn iterations(&self) -> Vec<usize> {
        self.results.iter().map(|r| r.solution.iterations).collect()
    }
    /// Restarts of every solve.
    #[getter]
    fn restarts(&self) -> Vec<usize> {
        self.results.iter().map(|r| r.solution.restarts).collect()
    }
    /// Wall-clock time of every solve, µs, `(N,)`.
    #[getter]
    fn solve_time_us<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<Real>>> {
        self.column(py, |r| r.time_us)
    }
    /// For `ik_trajectory`: the sum over steps of the absolute tendon-length changes, m;
    /// `None` for independent targets.
    #[getter]
    fn jerkiness(&self) -> Option<Real> {
        self.jerkiness
    }
    fn __len__(&self) -> usize {
        self.results.len()
    }
    /// The result of target `i`.
    fn __getitem__(&self, i: isize) -> PyResult<IkResult> {
        let n = self.results.len() as isize;
        let k = if i < 0 { i + n } else { i };
        if !(0..n).contains(&k) {
            return Err(pyo3::exceptions::PyIndexError::new_err(format!(
                "index {i} is out of range for {n} results"
            )));
        }
        Ok(self.results[k as usize].clone())
    }
    fn __repr__(&self) -> String {
        let ok = self.results.iter().filter(|r| r.converged()).count();
        format!(
            "IkBatchResult({} targets, {ok} converged)",
            self.results.len()
        )
    }
}

fn solve(
    robot: &Robot,
    method: &Method,
    target: &IkTarget,
    start: &[ExpCoords],
    previous: Option<&[ExpCoords]>,
) -> Result<IkResult, cc_ik::IkError> {
    let t0 = Instant::now();
    let solution = method.solve(robot, target, start, previous)?;
    Ok(IkResult {
        solution,
        time_us: t0.elapsed().as_secs_f64() * 1e6,
    })
}

/// Inverse kinematics of one target or a batch of independent targets.
///
/// `method`: "dls" (damped least squares), "pose-error" (Cost 1), "min-curvature" (Cost 2)
/// or "min-step" (Cost 3, from `previous`). `settings`: a dict of `DlsSettings` fields for
/// "dls", of `SqpSettings` fields otherwise (missing fields take their defaults). `space`:
/// "tendon" or "arc" iteration variables. `initial`: the start, `(n, 3)` arcs (default: every
/// section straight at mid-length). `threads`: worker threads for a batch (0: one per core;
/// default 1, the calling thread); the results are the same for every thread count.
#[pyfunction]
#[pyo3(signature = (robot, target, *, method = "dls", initial = None, previous = None, settings = None, space = None, threads = 1))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn ik<'py>(
    py: Python<'py>,
    robot: &PyRobot,
    target: &Bound<'py, PyAny>,
    method: &str,
    initial: Option<&Bound<'py, PyAny>>,
    previous: Option<&Bound<'py, PyAny>>,
    settings: Option<&Bound<'py, PyAny>>,
    space: Option<&str>,
    threads: usize,
) -> PyResult<Bound<'py, PyAny>> {
    const MAX_THREADS: usize = 1024;
    if threads > MAX_THREADS {
        return Err(invalid(format!(
            "`threads` must be at most {MAX_THREADS}, got {threads}"
        )));
    }
    let solver = self::method(method, settings, space)?;
    let (targets, batch) = targets(target)?;
    let start = start(robot, initial)?;
    let previous = match previous {
        Some(p) if !p.is_none() => Some(self::start(robot, Some(p))?),
        _ => None,
    };
    let r = &robot.inner;
    let results = py.detach(|| {
        let run = || {
            use rayon::prelude::*;
            targets
                .par_iter()
                .map(|t| solve(r, &solver, t, &start, previous.as_deref()))
                .collect::<Vec<_>>()
        };
        if threads == 1 {
            // On the calling thread: no pool to start for a single solve.
            return Ok(targets
                .iter()
                .map(|t| solve(r, &solver, t, &start, previous.as_deref()))
                .collect());
        }
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map(|pool| pool.install(run))
            .map_err(|e| e.to_string())
    });
    let results: Vec<Result<IkResult, cc_ik::IkError>> = results.map_err(invalid)?;
    let results = results
        .into_iter()
        .enumerate()
        .map(|(k, r)| {
            r.map_err(|e| match batch {
                Batch::One => error(e),
                Batch::Many(_) => crate::error::at(format!("target[{k}]"), e),
            })
        })
        .collect::<PyResult<Vec<_>>>()?;
    match batch {
        Batch::One => Ok(Bound::new(py, results[0].clone())?.into_any()),
        Batch::Many(_) => Ok(Bound::new(
            py,
            IkBatchResult {
                results,
                sections: robot.inner.section_count(),
                jerkiness: None,
            },
        )?
        .into_any()),
    }
}

/// A trajectory: `targets` (`(N, 4, 4)` or `(N, 3)`) solved in order, each warm-started
/// from the previous solution (the first from `initial`); "min-step" minimises the change
/// from the previous step. Arguments as for `ik`.
#[pyfunction]
#[pyo3(signature = (robot, targets, *, method = "min-step", initial = None, settings = None, space = None))]
pub(crate) fn ik_trajectory(
    py: Python<'_>,
    robot: &PyRobot,
    targets: &Bound<'_, PyAny>,
    method: &str,
    initial: Option<&Bound<'_, PyAny>>,
    settings: Option<&Bound<'_, PyAny>>,
    space: Option<&str>,
) -> PyResult<IkBatchResult> {
    let solver = self::method(method, settings, space)?;
    let (targets, _) = self::targets(targets)?;
    let mut current = start(robot, initial)?;
    let r = &robot.inner;
    let results = py.detach(|| {
        let mut out = Vec::with_capacity(targets.len());
        for t in &targets {
            let step = solve(r, &solver, t, &current, Some(&current))?;
            current = step.solution.config.iter().map(|a| a.to_exp()).collect();
            out.push(step);
        }
        Ok::<_, cc_ik::IkError>(out)
    });
    let results = results.map_err(error)?;
    let tendons: Vec<Vec<[Real; 3]>> = results
        .iter()
        .map(|s| s.solution.tendon_lengths.clone())
        .collect();
    Ok(IkBatchResult {
        jerkiness: Some(cc_ik::jerkiness(&tendons)),
        results,
        sections: robot.inner.section_count(),
    })
}
