//! The Python package `cc_toolkit`, built from the cc-toolkit crates with PyO3 (abi3, CPython
//! ≥ 3.9) and maturin: `pip install ./cc-py`.
//!
//! The Python API mirrors the Rust library, not the `cctk` command line:
//!
//! | Python | Rust |
//! | --- | --- |
//! | `Robot` (presets, JSON/TOML descriptions, `forward`, `tendon_lengths`, `arcs_from_tendons`, `jacobian`, `export_urdf`, …) | [`cc_kinematics::Robot`] |
//! | `ik`, `ik_trajectory`, `IkResult`, `IkBatchResult` | [`cc_ik`] solvers and [`cc_ik::IkSolution`] |
//! | `grow`, `gait` | [`cc_planning::plan_growth`], [`cc_planning::gait_schedule`] |
//! | `wrap`, `ShapeClassifier` | [`cc_planning::WrapProblem`], [`cc_planning::classify`] |
//! | `magnet_field`, `generate_dataset`, `ShapeModel` (KNN and MLP) | [`cc_sensing`] |
//! | `Recording`, `nominal_robot`, `CalibrationModel`, `calibrate`, `CalibrationResult` | [`cc_sensing::calibrate`] |
//! | `workspace`, `Workspace` | [`cc_kinematics::workspace`] |
//! | `ElasticRobot`, `statics`, `StaticsResult` | [`cc_mechanics`] (Cosserat rod, reduced arc model) |
//!
//! Units are SI everywhere (metres, radians, seconds, tesla); configurations are `(s, κ, φ)`
//! rows in (m, 1/m, rad); poses are 4 × 4 homogeneous matrices in the world frame. Batch
//! calls take and return NumPy arrays with the batch index first and run without the GIL.
//! Bad input raises `cc_toolkit.Error` (a `ValueError`) with the library's message; solver
//! outcomes are result objects with a `status`. See `cc-py/README.md`.

mod array;
mod calibrate;
mod error;
mod ik;
mod mechanics;
mod planning;
mod robot;
mod sensing;
mod value;
mod workspace;

use pyo3::prelude::*;

/// The extension module; `cc_toolkit/__init__.py` re-exports it.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("Error", m.py().get_type::<error::Error>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<robot::PyRobot>()?;
    m.add_class::<ik::IkResult>()?;
    m.add_class::<ik::IkBatchResult>()?;
    m.add_function(wrap_pyfunction!(ik::ik, m)?)?;
    m.add_function(wrap_pyfunction!(ik::ik_trajectory, m)?)?;
    calibrate::register(m)?;
    mechanics::register(m)?;
    planning::register(m)?;
    sensing::register(m)?;
    workspace::register(m)?;
    Ok(())
}
