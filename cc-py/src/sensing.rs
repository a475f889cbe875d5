//! Sensing from Python: the magnet's field (`magnet_field`), simulated datasets
//! (`generate_dataset`, `Dataset`) and the KNN and MLP shape regressors (`ShapeModel`) of
//! `cc-sensing`.

use crate::array::{self, Batch};
use crate::error::{error, invalid};
use crate::value;
use cc_kinematics::{ArcParams, Real, Vec3};
use cc_sensing::dataset::{DatasetSettings, FeatureSet, Sample};
use cc_sensing::{
    CylinderMagnet, Dataset, Knn, KnnSettings, Mlp, MlpSettings, ShapeEstimator, ShapeModel,
    evaluate,
};
use numpy::PyArrayDyn;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Adds the sensing functions and classes to the module.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(magnet_field, m)?)?;
    m.add_function(wrap_pyfunction!(generate_dataset, m)?)?;
    m.add_class::<PyDataset>()?;
    m.add_class::<PyShapeModel>()?;
    Ok(())
}

/// Flux density `B` (T) of the cylinder magnet at `points` (m, magnet frame: centre at the
/// origin, magnetised along `+z`), `(3,)` or `(N, 3)`. `magnet`: a dict `{"diameter": m,
/// "thickness": m, "remanence": T}` over the dissertation's magnet; `dipole`: the point-dipole
/// approximation instead of the exact field.
#[pyfunction]
#[pyo3(signature = (points, magnet = None, dipole = false))]
fn magnet_field<'py>(
    py: Python<'py>,
    points: &Bound<'py, PyAny>,
    magnet: Option<&Bound<'py, PyAny>>,
    dipole: bool,
) -> PyResult<Bound<'py, PyArrayDyn<Real>>> {
    let magnet: CylinderMagnet = value::settings(magnet, "magnet")?;
    magnet.validate().map_err(error)?;
    let a = array::real(points, "points")?;
    let view = a.as_array();
    let batch = array::batch_of(&view, &[3], "points")?;
    let flat: Vec<Real> = view.iter().copied().collect();
    let data = py.detach(|| {
        let mut out = Vec::with_capacity(flat.len());
        for (k, p) in flat.chunks_exact(3).enumerate() {
            let x = Vec3::new(p[0], p[1], p[2]);
            let b = if dipole {
                magnet.dipole_field(&x)
            } else {
                magnet.field(&x)
            };
            let b = b.map_err(|e| match batch {
                Batch::One => error(e),
                Batch::Many(_) => crate::error::at(format!("points[{k}]"), e),
            })?;
            out.extend(b.iter());
        }
        Ok::<_, PyErr>(out)
    })?;
    array::new_array(py, data, &batch.shape(&[3]))
}

/// A dataset of sensor samples with their shape labels (section 4.2.2).
#[pyclass(module = "cc_toolkit", name = "Dataset", frozen)]
#[derive(Clone, Debug)]
pub(crate) struct PyDataset {
    inner: Dataset,
}

/// Simulates a module's dataset: a spiral sweep read through encoders and the magnetometer,
/// with noise and fabrication spread. `settings`: a dict of `DatasetSettings` fields
/// (`sweep`, `noise`, `fabrication`, `seed`, …) over the defaults.
#[pyfunction]
#[pyo3(signature = (settings = None))]
fn generate_dataset(py: Python<'_>, settings: Option<&Bound<'_, PyAny>>) -> PyResult<PyDataset> {
    let settings: DatasetSettings = value::settings(settings, "settings")?;
    let inner = py.detach(|| settings.generate()).map_err(error)?;
    Ok(PyDataset { inner })
}

fn features(name: &str) -> PyResult<FeatureSet> {
    match name {
        "encoder" => Ok(FeatureSet::Encoder),
        "magnet" => Ok(FeatureSet::Magnet),
        "both" => Ok(FeatureSet::Both),
        other => Err(invalid(format!(
            "`features` must be \"encoder\", \"magnet\" or \"both\", got {other:?}"
        ))),
    }
}

#[pymethods]
impl PyDataset {
    /// A dataset from a CSV file written by `save` (or `cctk sense generate`).
    #[staticmethod]
    fn load(path: std::path::PathBuf) -> PyResult<Self> {
        Ok(Self {
            inner: Dataset::load(&path).map_err(error)?,
        })
    }

    /// Writes the dataset as CSV with a header row.
    fn save(&self, path: std::path::PathBuf) -> PyResult<()> {
        self.inner.save(&path).map_err(error)
    }

    /// Every `n`-th sample, starting with the first.
    fn every_nth(&self, n: usize) -> PyResult<Self> {
        if n == 0 {
            return Err(invalid("`n` must be at least 1"));
        }
        Ok(Self {
            inner: self.inner.every_nth(n),
        })
    }

    /// The columns as NumPy arrays: `time_s`, the labels `s_m`, `theta_rad`, `phi_rad`, the
    /// encoder counts `enc` `(N, 3)` and the field `b_t` `(N, 3)` (T).
    fn columns<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = &self.inner.samples;
        let n = s.len();
        let out = PyDict::new(py);
        let col = |f: fn(&Sample) -> Real| s.iter().map(f).collect::<Vec<Real>>();
        out.set_item("time_s", array::new_array(py, col(|x| x.time_s), &[n])?)?;
        out.set_item("s_m", array::new_array(py, col(|x| x.s_m), &[n])?)?;
        out.set_item(
            "theta_rad",
            array::new_array(py, col(|x| x.theta_rad), &[n])?,
        )?;
        out.set_item("phi_rad", array::new_array(py, col(|x| x.phi_rad), &[n])?)?;
        let enc: Vec<Real> = s
            .iter()
            .flat_map(|x| [x.enc1 as Real, x.enc2 as Real, x.enc3 as Real])
            .collect();
        out.set_item("enc", array::new_array(py, enc, &[n, 3])?)?;
        let b: Vec<Real> = s.iter().flat_map(|x| [x.bx_t, x.by_t, x.bz_t]).collect();
        out.set_item("b_t", array::new_array(py, b, &[n, 3])?)?;
        Ok(out)
    }

    /// The labels as arcs `(N, 3)`.
    fn labels<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<Real>>> {
        let arcs: Vec<ArcParams> = self.inner.samples.iter().map(Sample::arc).collect();
        let mut out = Vec::with_capacity(3 * arcs.len());
        array::arc_rows(&arcs, &mut out);
        array::new_array(py, out, &[arcs.len(), 3])
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }

    fn __repr__(&self) -> String {
        format!("Dataset({} samples)", self.inner.len())
    }
}

/// A trained shape regressor (KNN or MLP) from sensor readings to a section's arc.
#[pyclass(module = "cc_toolkit", name = "ShapeModel", frozen)]
#[derive(Clone, Debug)]
pub(crate) struct PyShapeModel {
    inner: ShapeModel,
}

#[pymethods]
impl PyShapeModel {
    /// K nearest neighbours on `features` ("encoder", "magnet" or "both"); `settings`: a dict
    /// of `KnnSettings` fields (`k`, `distance`, `standardize`).
    #[staticmethod]
    #[pyo3(signature = (data, features = "both", settings = None))]
    fn train_knn(
        py: Python<'_>,
        data: &PyDataset,
        features: &str,
        settings: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let fs = self::features(features)?;
        let settings: KnnSettings = value::settings(settings, "settings")?;
        let knn = py
            .detach(|| Knn::train(&data.inner, fs, settings))
            .map_err(error)?;
        Ok(Self {
            inner: ShapeModel::Knn(knn),
        })
    }

    /// A Bayesian-regularised multilayer perceptron on `features`; `settings`: a dict of
    /// `MlpSettings` fields. How training ended is in `report`.
    #[staticmethod]
    #[pyo3(signature = (data, features = "both", settings = None))]
    fn train_mlp(
        py: Python<'_>,
        data: &PyDataset,
        features: &str,
        settings: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let fs = self::features(features)?;
        let settings: MlpSettings = value::settings(settings, "settings")?;
        let net = py
            .detach(|| Mlp::train(&data.inner, fs, &settings))
            .map_err(error)?;
        Ok(Self {
            inner: ShapeModel::Mlp(net),
        })
    }

    /// "knn" or "mlp".
    #[getter]
    fn kind(&self) -> &'static str {
        self.inner.kind()
    }

    /// The MLP's training report (`status`, `epochs`, `mse`, …) as a dict; `None` for KNN.
    #[getter]
    fn report<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        match &self.inner {
            ShapeModel::Mlp(net) => Ok(Some(value::to_py(py, net.report())?)),
            ShapeModel::Knn(_) => Ok(None),
        }
    }

    /// The estimated arcs `(N, 3)` of every sample of `data` (its labels are ignored).
    fn predict<'py>(
        &self,
        py: Python<'py>,
        data: &PyDataset,
    ) -> PyResult<Bound<'py, PyArrayDyn<Real>>> {
        let arcs = py.detach(|| self.inner.estimate_batch(&data.inner.samples));
        let mut out = Vec::with_capacity(3 * arcs.len());
        array::arc_rows(&arcs, &mut out);
        array::new_array(py, out, &[arcs.len(), 3])
    }

    /// RMS errors against `data`'s labels: `s_m`, `theta_rad`, `phi_rad`, `kappa_per_m`,
    /// `samples`.
    fn evaluate<'py>(&self, py: Python<'py>, data: &PyDataset) -> PyResult<Bound<'py, PyAny>> {
        let rms = py.detach(|| evaluate(&self.inner, &data.inner.samples));
        value::to_py(py, &rms)
    }

    /// The model as JSON (the `cctk sense` model file).
    fn to_json(&self) -> PyResult<String> {
        self.inner.to_json().map_err(error)
    }

    /// A model from its JSON, validated.
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        Ok(Self {
            inner: ShapeModel::from_json(text).map_err(error)?,
        })
    }

    fn __repr__(&self) -> String {
        format!("ShapeModel(kind={:?})", self.inner.kind())
    }
}
