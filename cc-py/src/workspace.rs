//! The sampled workspace from Python: `workspace` and `Workspace`, over
//! [`cc_kinematics::workspace`].
//!
//! The result is a function of the robot and the settings only (the seed included): the
//! library draws its samples in blocks with their own random streams, so it is the same for
//! every thread count (`threads`), and the same as `cctk workspace` with the same options.

use crate::array;
use crate::error::{error, invalid};
use crate::robot::PyRobot;
use crate::value;
use cc_kinematics::Real;
use cc_kinematics::workspace::{DIRECTION_BINS, Plane, Voxel, Workspace, WorkspaceSettings};
use numpy::{PyArray1, PyArrayDyn, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Adds the workspace function and class to the module.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyWorkspace>()?;
    m.add_function(wrap_pyfunction!(workspace, m)?)?;
    m.add("DIRECTION_BINS", DIRECTION_BINS)?;
    Ok(())
}

/// Most threads `workspace` starts.
const MAX_THREADS: usize = 1024;

/// Samples the workspace of `robot` without the GIL. `settings`: a dict of
/// `WorkspaceSettings` fields over the defaults — `samples` (100000, at most 10⁸; a grid uses
/// the largest `k^{3n}` not above it), `sampling` (`"arc"`: uniform in each section's `s`,
/// `θ`, `φ`; `"tendon"`: uniform in tendon lengths, limits by rejection; `"grid"`), `seed`
/// (1), `voxel` (edge, m, 0.01). `threads`: size of the thread pool (0: one per core); the
/// result does not depend on it.
#[pyfunction]
#[pyo3(signature = (robot, settings = None, threads = 0))]
fn workspace(
    py: Python<'_>,
    robot: &PyRobot,
    settings: Option<&Bound<'_, PyAny>>,
    threads: usize,
) -> PyResult<PyWorkspace> {
    let settings: WorkspaceSettings = value::settings(settings, "settings")?;
    settings.validate().map_err(error)?;
    if threads > MAX_THREADS {
        return Err(invalid(format!(
            "`threads` must be at most {MAX_THREADS}, got {threads}"
        )));
    }
    let inner = py.detach(|| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| invalid(format!("`threads`: cannot start the thread pool: {e}")))?;
        pool.install(|| Workspace::sample(&robot.inner, &settings))
            .map_err(error)
    })?;
    Ok(PyWorkspace { inner })
}

/// The sampled workspace of a robot: tip point cloud, bounds, voxel occupancy with counts and
/// dexterity, occupied volume, cross-sections. World frame, m.
#[pyclass(module = "cc_toolkit", name = "Workspace", frozen)]
#[derive(Clone, Debug)]
pub(crate) struct PyWorkspace {
    inner: Workspace,
}

/// Voxels as a dict of arrays: `index` `(V, 3)` int64 (the voxel spans `index · edge ..
/// (index + 1) · edge`), `center` `(V, 3)` m, `count` `(V,)` int64, `dexterity` `(V,)`.
fn voxel_dict<'py, 'a>(
    py: Python<'py>,
    voxels: impl ExactSizeIterator<Item = &'a Voxel> + Clone,
) -> PyResult<Bound<'py, PyDict>> {
    let n = voxels.len();
    let out = PyDict::new(py);
    let index: Vec<i64> = voxels.clone().flat_map(|v| v.index).collect();
    out.set_item("index", PyArray1::from_vec(py, index).reshape([n, 3])?)?;
    let center: Vec<Real> = voxels.clone().flat_map(|v| v.center).collect();
    out.set_item("center", array::new_array(py, center, &[n, 3])?)?;
    let count: Vec<i64> = voxels.clone().map(|v| v.count as i64).collect();
    out.set_item("count", PyArray1::from_vec(py, count))?;
    let dex: Vec<Real> = voxels.map(|v| v.dexterity).collect();
    out.set_item("dexterity", array::new_array(py, dex, &[n])?)?;
    Ok(out)
}

#[pymethods]
impl PyWorkspace {
    /// The settings it was sampled with, as a dict (for a grid, `samples` is the grid's size).
    #[getter]
    fn settings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        value::to_py(py, &self.inner.settings)
    }

    /// Tip positions `(N, 3)`, world frame, m, in sample order.
    #[getter]
    fn points<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<Real>>> {
        let data: Vec<Real> = self.inner.points.iter().flatten().copied().collect();
        array::new_array(py, data, &[self.inner.points.len(), 3])
    }

    /// The approach-direction cell (tip z axis) of every sample `(N,)` uint8, below
    /// `DIRECTION_BINS` (8 bands of equal height in z × 16 sectors: equal areas).
    #[getter]
    fn directions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u8>> {
        PyArray1::from_slice(py, &self.inner.directions)
    }

    /// Bounding box of the points: `(min, max)`, two `(3,)` arrays, m.
    #[getter]
    fn bounds<'py>(&self, py: Python<'py>) -> PyResult<array::ArrayPair<'py>> {
        let b = &self.inner.bounds;
        Ok((
            array::new_array(py, b.min.to_vec(), &[3])?,
            array::new_array(py, b.max.to_vec(), &[3])?,
        ))
    }

    /// The occupied volume: voxel count × edge³, m³ (an estimate from above of the
    /// reachable volume).
    #[getter]
    fn volume(&self) -> Real {
        self.inner.volume()
    }

    /// Voxel edge, m.
    #[getter]
    fn voxel_edge(&self) -> Real {
        self.inner.settings.voxel
    }

    /// The occupied voxels, sorted by index (x, then y, then z), as a dict of arrays:
    /// `index` `(V, 3)` int64, `center` `(V, 3)` m, `count` `(V,)` int64 (samples in it),
    /// `dexterity` `(V,)` (fraction of the `DIRECTION_BINS` approach directions seen in it,
    /// 0 to 1).
    #[getter]
    fn voxels<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        voxel_dict(py, self.inner.voxels.iter())
    }

    /// The voxel holding `point` `(3,)` (m) as a dict `index`, `center`, `count`,
    /// `dexterity`, or `None` when no sample reached it.
    fn voxel_at<'py>(
        &self,
        py: Python<'py>,
        point: &Bound<'py, PyAny>,
    ) -> PyResult<Option<Bound<'py, PyDict>>> {
        let p = array::three(point, "point")?;
        if let Some(x) = p.iter().find(|x| !x.is_finite()) {
            return Err(invalid(format!("`point` holds {x}: must be finite")));
        }
        let Some(v) = self.inner.voxel_at(&p) else {
            return Ok(None);
        };
        let out = PyDict::new(py);
        out.set_item("index", v.index.to_vec())?;
        out.set_item("center", array::new_array(py, v.center.to_vec(), &[3])?)?;
        out.set_item("count", v.count)?;
        out.set_item("dexterity", v.dexterity)?;
        Ok(Some(out))
    }

    /// The voxels the plane through `point` (m) with normal `normal` (any length but zero)
    /// passes through (default: the x–z plane `y = 0`), as a dict: `axes` `(2, 3)` (in-plane unit axes `u`, `v`: for a normal
    /// along y they are x and z, along z x and y), `coords` `(K, 2)` (the voxel centres'
    /// in-plane coordinates, m), and `index`, `center`, `count`, `dexterity` as in `voxels`.
    #[pyo3(signature = (point = None, normal = None))]
    fn cross_section<'py>(
        &self,
        py: Python<'py>,
        point: Option<&Bound<'py, PyAny>>,
        normal: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let plane = Plane {
            point: point.map_or(Ok([0.0; 3]), |p| array::three(p, "point"))?,
            normal: normal.map_or(Ok([0.0, 1.0, 0.0]), |n| array::three(n, "normal"))?,
        };
        let c = self.inner.cross_section(&plane).map_err(error)?;
        let out = voxel_dict(py, c.cells.iter().map(|(_, v)| v))?;
        let axes: Vec<Real> = c.axes.iter().flatten().copied().collect();
        out.set_item("axes", array::new_array(py, axes, &[2, 3])?)?;
        let coords: Vec<Real> = c.cells.iter().flat_map(|(uv, _)| *uv).collect();
        out.set_item("coords", array::new_array(py, coords, &[c.cells.len(), 2])?)?;
        Ok(out)
    }

    fn __len__(&self) -> usize {
        self.inner.points.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Workspace({} samples, {} voxels of {} m, volume {:.4e} m^3)",
            self.inner.points.len(),
            self.inner.voxels.len(),
            self.inner.settings.voxel,
            self.inner.volume()
        )
    }
}
