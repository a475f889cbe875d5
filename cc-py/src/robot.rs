//! `cc_toolkit.Robot`: descriptions, presets, forward kinematics, tendon maps, Jacobians and
//! URDF export of [`cc_kinematics::Robot`].
//!
//! Every method that takes a configuration accepts one `(n, 3)` array of `(s, κ, φ)` rows or
//! a batch `(N, n, 3)` and answers in the same form (`(4, 4)` or `(N, 4, 4)` poses, and so
//! on); batches run without the GIL.

use crate::array::{self, Batch};
use crate::error::{at, error, invalid, message};
use cc_kinematics::{
    ArcParams, Coordinates, Expansion, PRESET_NAMES, Real, Robot, SectionShape, nalgebra,
};
use numpy::PyArrayDyn;
use pyo3::prelude::*;
use rand::{Rng, SeedableRng, rngs::StdRng};

/// A continuum robot: a chain of constant-curvature sections (see the Rust crate
/// `cc-kinematics`). Lengths in metres, angles in radians, poses in the world frame.
#[pyclass(module = "cc_toolkit", name = "Robot", frozen, eq)]
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct PyRobot {
    pub(crate) inner: Robot,
}

impl PyRobot {
    /// The configurations in `obj` (`(n, 3)` or `(N, n, 3)` arcs), flattened, with the batch.
    pub(crate) fn configs(
        &self,
        obj: &Bound<'_, PyAny>,
        name: &str,
    ) -> PyResult<(Vec<ArcParams>, Batch)> {
        array::configs(obj, self.inner.section_count(), name)
    }

    /// Runs `f` on every configuration of the batch (without the GIL), each writing its
    /// `item`-shaped output straight into its slot of the result; errors name the batch
    /// index.
    fn map_configs<'py, F>(
        &self,
        py: Python<'py>,
        config: &Bound<'py, PyAny>,
        item: &[usize],
        f: F,
    ) -> PyResult<Bound<'py, PyArrayDyn<Real>>>
    where
        F: Fn(&Robot, &[ArcParams], &mut [Real]) -> Result<(), String> + Send + Sync,
    {
        let (q, batch) = self.configs(config, "config")?;
        let n = self.inner.section_count();
        let per: usize = item.iter().product();
        let robot = &self.inner;
        let data = py.detach(|| -> Result<Vec<Real>, (usize, String)> {
            let mut out = vec![0.0; per * batch.len()];
            for (k, (qk, slot)) in q.chunks_exact(n).zip(out.chunks_exact_mut(per)).enumerate() {
                f(robot, qk, slot).map_err(|e| (k, e))?;
            }
            Ok(out)
        });
        let data = data.map_err(|(k, e)| match batch {
            Batch::One => invalid(e),
            Batch::Many(_) => invalid(format!("config[{k}]: {e}")),
        })?;
        array::new_array(py, data, &batch.shape(item))
    }
}

fn coordinates(wrt: &str) -> PyResult<Coordinates> {
    match wrt {
        "arc" => Ok(Coordinates::Arc),
        "exponential" => Ok(Coordinates::Exponential),
        "tendon" => Ok(Coordinates::Tendon),
        other => Err(invalid(format!(
            "`wrt` must be \"arc\", \"exponential\" or \"tendon\", got {other:?}"
        ))),
    }
}

#[pymethods]
impl PyRobot {
    /// The default robot: the three-module origami arm (`Robot.preset("origami-arm")`).
    #[new]
    fn new() -> Self {
        Self {
            inner: Robot::default(),
        }
    }

    /// A robot of the dissertation by name: one of `Robot.preset_names()`.
    #[staticmethod]
    fn preset(name: &str) -> PyResult<Self> {
        Ok(Self {
            inner: Robot::preset(name).map_err(error)?,
        })
    }

    /// The names `Robot.preset` accepts.
    #[staticmethod]
    fn preset_names() -> Vec<&'static str> {
        PRESET_NAMES.to_vec()
    }

    /// A robot from its JSON description (the format of `to_json` and of `cctk --robot FILE`).
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        Ok(Self {
            inner: Robot::from_json_str(text).map_err(error)?,
        })
    }

    /// A robot from its TOML description.
    #[staticmethod]
    fn from_toml(text: &str) -> PyResult<Self> {
        Ok(Self {
            inner: Robot::from_toml_str(text).map_err(error)?,
        })
    }

    /// A robot from a `.json` or `.toml` description file.
    #[staticmethod]
    fn from_file(path: std::path::PathBuf) -> PyResult<Self> {
        Ok(Self {
            inner: Robot::from_file(path).map_err(error)?,
        })
    }

    /// The JSON description (round-trips through `Robot.from_json` exactly).
    fn to_json(&self) -> String {
        self.inner.to_json_string()
    }

    /// The TOML description.
    fn to_toml(&self) -> PyResult<String> {
        self.inner.to_toml_string().map_err(error)
    }

    /// The robot's name, if its description has one.
    #[getter]
    fn name(&self) -> Option<&str> {
        self.inner.name()
    }

    /// Number of sections `n`.
    #[getter]
    fn section_count(&self) -> usize {
        self.inner.section_count()
    }

    /// Degrees of freedom, `3 n`.
    #[getter]
    fn dof(&self) -> usize {
        self.inner.dof()
    }

    /// World pose of the first section's base, 4 × 4, m.
    #[getter]
    fn base<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<Real>>> {
        let mut out = Vec::with_capacity(16);
        array::push_pose(self.inner.base(), &mut out);
        array::new_array(py, out, &[4, 4])
    }

    /// The same robot with another base pose (4 × 4, m).
    fn with_base(&self, pose: &Bound<'_, PyAny>) -> PyResult<Self> {
        let m = array::real(pose, "pose")?;
        let view = m.as_array();
        if view.shape() != [4, 4] {
            return Err(invalid(format!(
                "`pose` must have shape (4, 4), got {:?}",
                view.shape()
            )));
        }
        let flat: Vec<Real> = view.iter().copied().collect();
        let base = array::pose_from(&flat, "pose")?;
        Ok(Self {
            inner: self.inner.with_base(base).map_err(error)?,
        })
    }

    /// Per section `(length_min, length_max)`, m.
    fn length_limits(&self) -> Vec<(Real, Real)> {
        self.inner
            .sections()
            .iter()
            .map(|s| (s.length_min, s.length_max))
            .collect()
    }

    /// Every section straight at the middle of its length range, `(n, 3)` arcs: the default
    /// start of the IK solvers.
    fn straight<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<Real>>> {
        let q: Vec<ArcParams> = self
            .inner
            .mid_straight()
            .iter()
            .map(SectionShape::arc_params)
            .collect();
        let mut out = Vec::with_capacity(3 * q.len());
        array::arc_rows(&q, &mut out);
        array::new_array(py, out, &[q.len(), 3])
    }

    /// `count` random configurations inside the limits, `(count, n, 3)` arcs: uniform in
    /// length, in bend angle up to the limit at that length, and in direction; reproducible
    /// from `seed`.
    #[pyo3(signature = (count, seed = 0))]
    fn sample<'py>(
        &self,
        py: Python<'py>,
        count: usize,
        seed: u64,
    ) -> PyResult<Bound<'py, PyArrayDyn<Real>>> {
        const MAX: usize = 10_000_000;
        if count > MAX {
            return Err(invalid(format!(
                "`count` must be at most {MAX}, got {count}"
            )));
        }
        let n = self.inner.section_count();
        let robot = &self.inner;
        let data = py.detach(|| {
            let mut rng = StdRng::seed_from_u64(seed);
            let mut out = Vec::with_capacity(count * n * 3);
            for _ in 0..count {
                let unit: Vec<[Real; 3]> = (0..n).map(|_| rng.random()).collect();
                let q = robot.configuration_from_unit(&unit).map_err(error)?;
                array::arc_rows(&q, &mut out);
            }
            Ok::<_, PyErr>(out)
        })?;
        array::new_array(py, data, &[count, n, 3])
    }

    /// Raises `cc_toolkit.Error` unless every configuration is finite and inside every
    /// section's limits.
    fn check_limits(&self, config: &Bound<'_, PyAny>) -> PyResult<()> {
        let (q, batch) = self.configs(config, "config")?;
        let n = self.inner.section_count();
        for (k, qk) in q.chunks_exact(n).enumerate() {
            self.inner.check_limits(qk).map_err(|e| match batch {
                Batch::One => error(e),
                Batch::Many(_) => at(format!("config[{k}]"), e),
            })?;
        }
        Ok(())
    }

    /// Tip pose(s): `(4, 4)` for one configuration, `(N, 4, 4)` for a batch, m. Checks sizes,
    /// finiteness and `s ≥ 0`, not limits (see `check_limits`).
    fn forward<'py>(
        &self,
        py: Python<'py>,
        config: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<Real>>> {
        self.map_configs(py, config, &[4, 4], |robot, q, out| {
            let pose = robot.tip_pose(q).map_err(|e| message(&e))?;
            array::write_pose(&pose, out);
            Ok(())
        })
    }

    /// The tip-plate frame of every section: `(n, 4, 4)`, or `(N, n, 4, 4)` for a batch.
    fn tip_plates<'py>(
        &self,
        py: Python<'py>,
        config: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<Real>>> {
        let n = self.inner.section_count();
        self.map_configs(py, config, &[n, 4, 4], |robot, q, out| {
            let f = robot.forward(q).map_err(|e| message(&e))?;
            for (p, slot) in f.tip_plates.iter().zip(out.chunks_exact_mut(16)) {
                array::write_pose(p, slot);
            }
            Ok(())
        })
    }

    /// Backbone points: `per_section + 1` equally spaced points on every section, base
    /// first, `(n (per_section + 1), 3)` m (or with a batch axis in front).
    #[pyo3(signature = (config, per_section = 20))]
    fn backbone<'py>(
        &self,
        py: Python<'py>,
        config: &Bound<'py, PyAny>,
        per_section: usize,
    ) -> PyResult<Bound<'py, PyArrayDyn<Real>>> {
        const MAX: usize = 100_000;
        if per_section == 0 || per_section > MAX {
            return Err(invalid(format!(
                "`per_section` must be in 1..={MAX}, got {per_section}"
            )));
        }
        let points = self.inner.section_count() * (per_section + 1);
        self.map_configs(py, config, &[points, 3], |robot, q, out| {
            let points = robot.backbone(q, per_section).map_err(|e| message(&e))?;
            for (s, slot) in points.iter().zip(out.chunks_exact_mut(3)) {
                slot.copy_from_slice(s.point().coords.as_slice());
            }
            Ok(())
        })
    }

    /// Tendon lengths `(l₁, l₂, l₃)` of every section, m: `(n, 3)` or `(N, n, 3)`.
    fn tendon_lengths<'py>(
        &self,
        py: Python<'py>,
        config: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<Real>>> {
        let n = self.inner.section_count();
        self.map_configs(py, config, &[n, 3], |robot, q, out| {
            let lengths = robot.tendon_lengths(q).map_err(|e| message(&e))?;
            for (l, slot) in lengths.iter().zip(out.chunks_exact_mut(3)) {
                slot.copy_from_slice(l);
            }
            Ok(())
        })
    }

    /// The configuration(s) with the given tendon lengths (m), `(n, 3)` or `(N, n, 3)`, by
    /// the exact closed-form inverse, as canonical arcs (`κ ≥ 0`, `φ ∈ (−π, π]`). With
    /// `check_limits`, lengths whose configuration leaves a section's limits are an error.
    #[pyo3(signature = (lengths, check_limits = true))]
    fn arcs_from_tendons<'py>(
        &self,
        py: Python<'py>,
        lengths: &Bound<'py, PyAny>,
        check_limits: bool,
    ) -> PyResult<Bound<'py, PyArrayDyn<Real>>> {
        let n = self.inner.section_count();
        let (rows, batch) = array::triples(lengths, n, "lengths")?;
        let robot = &self.inner;
        let data = py.detach(|| {
            let mut out = Vec::with_capacity(rows.len() * 3);
            for (k, l) in rows.chunks_exact(n).enumerate() {
                let q = if check_limits {
                    robot.check_tendons(l)
                } else {
                    robot.config_from_tendons(l)
                };
                let q = q.map_err(|e| match batch {
                    Batch::One => error(e),
                    Batch::Many(_) => at(format!("lengths[{k}]"), e),
                })?;
                let arcs: Vec<ArcParams> = q.iter().map(SectionShape::arc_params).collect();
                array::arc_rows(&arcs, &mut out);
            }
            Ok::<_, PyErr>(out)
        })?;
        array::new_array(py, data, &batch.shape(&[n, 3]))
    }

    /// The tip Jacobian(s), `(6, 3n)` or `(N, 6, 3n)`: rows are the world-frame linear
    /// velocity (m) and angular velocity (rad) of the tip, columns the derivatives with
    /// respect to `wrt` — `"arc"` `(s, κ, φ)`, `"exponential"` `(s, u, v)` or `"tendon"`
    /// `(l₁, l₂, l₃)` per section. `taylor_degree` evaluates the trigonometric coefficients
    /// by truncated series of that degree (2 to 19) instead of exactly.
    #[pyo3(signature = (config, wrt = "arc", taylor_degree = None))]
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        config: &Bound<'py, PyAny>,
        wrt: &str,
        taylor_degree: Option<u32>,
    ) -> PyResult<Bound<'py, PyArrayDyn<Real>>> {
        let wrt = coordinates(wrt)?;
        let expansion = match taylor_degree {
            None => Expansion::Exact,
            Some(degree) => Expansion::Taylor { degree },
        };
        let dof = self.inner.dof();
        self.map_configs(py, config, &[6, dof], move |robot, q, out| {
            let mut j = nalgebra::Matrix6xX::zeros(dof);
            robot
                .jacobian_into(q, wrt, expansion, &mut j)
                .map_err(|e| message(&e))?;
            for (r, slot) in out.chunks_exact_mut(dof).enumerate() {
                for (c, x) in slot.iter_mut().enumerate() {
                    *x = j[(r, c)];
                }
            }
            Ok(())
        })
    }

    /// The URDF text of the rigid-link approximation with `links_per_section` chords per
    /// section (see `urdf_joint_values` for the joint values of a configuration).
    #[pyo3(signature = (links_per_section = 10))]
    fn export_urdf(&self, links_per_section: usize) -> PyResult<String> {
        self.inner.to_urdf(links_per_section).map_err(error)
    }

    /// The joint values of the URDF approximation for one configuration, by joint name (rad
    /// and m).
    #[pyo3(signature = (config, links_per_section = 10))]
    fn urdf_joint_values(
        &self,
        config: &Bound<'_, PyAny>,
        links_per_section: usize,
    ) -> PyResult<std::collections::BTreeMap<String, Real>> {
        let (q, batch) = self.configs(config, "config")?;
        if batch != Batch::One {
            return Err(invalid("`config` must be one configuration, shape (n, 3)"));
        }
        self.inner
            .urdf_joint_values(&q, links_per_section)
            .map_err(error)
    }

    fn __repr__(&self) -> String {
        format!(
            "Robot(name={:?}, sections={})",
            self.inner.name().unwrap_or(""),
            self.inner.section_count()
        )
    }
}
