//! NumPy in and out: dtype and shape checks, and the conversions between arrays and the
//! library's configurations and poses.
//!
//! Inputs may be NumPy arrays of any real dtype (floating or integer, any strides or byte
//! order) or nested sequences of numbers; they are read as `float64`. Complex, boolean, string
//! and object arrays are refused with a `TypeError` rather than cast (a silent cast would drop
//! an imaginary part or turn `True` into 1). A wrong shape is a `cc_toolkit.Error` that states
//! the shape expected and the one given.
//!
//! Configurations are arrays of arc parameters `(s, κ, φ)` per section, in (m, 1/m, rad):
//! shape `(n, 3)` for one, `(N, n, 3)` for a batch. Poses are 4 × 4 homogeneous matrices in
//! metres (world frame), `(N, 4, 4)` for a batch.

use crate::error::{invalid, wrong_type};
use cc_kinematics::pose_serde::PoseJson;
use cc_kinematics::{ArcParams, Pose, Real};
use ndarray::{ArrayD, ArrayViewD, IxDyn};
use numpy::{
    AllowTypeChange, IntoPyArray, PyArrayDescrMethods, PyArrayDyn, PyArrayLikeDyn, PyUntypedArray,
    PyUntypedArrayMethods,
};
use pyo3::prelude::*;

/// A real array argument, read as `float64` (see the [module docs](self)).
pub(crate) type RealArray<'py> = PyArrayLikeDyn<'py, Real, AllowTypeChange>;

/// Reads argument `name` as a real array of any shape.
pub(crate) fn real<'py>(obj: &Bound<'py, PyAny>, name: &str) -> PyResult<RealArray<'py>> {
    let array: Bound<'py, PyUntypedArray> = match obj.cast::<PyUntypedArray>() {
        Ok(a) => a.clone(),
        Err(_) => {
            let np = numpy::get_array_module(obj.py())?;
            np.call_method1("asarray", (obj,))
                .map_err(|e| wrong_type(format!("`{name}` is not an array of numbers: {e}")))?
                .cast_into::<PyUntypedArray>()
                .map_err(|e| wrong_type(format!("`{name}` is not an array of numbers: {e}")))?
        }
    };
    let dtype = array.dtype();
    if !matches!(dtype.kind(), b'f' | b'i' | b'u') {
        return Err(wrong_type(format!(
            "`{name}` must hold real numbers (a float or integer dtype), got dtype {}",
            dtype.str()?
        )));
    }
    array
        .extract::<RealArray<'py>>()
        .map_err(|e| wrong_type(format!("`{name}` cannot be read as float64: {e}")))
}

/// Two `float64` arrays (e.g. `(min, max)`, `(arcs, tensions)`).
pub(crate) type ArrayPair<'py> = (Bound<'py, PyArrayDyn<Real>>, Bound<'py, PyArrayDyn<Real>>);

/// A new `float64` array of the given shape from row-major data.
pub(crate) fn new_array<'py>(
    py: Python<'py>,
    data: Vec<Real>,
    shape: &[usize],
) -> PyResult<Bound<'py, PyArrayDyn<Real>>> {
    let a = ArrayD::from_shape_vec(IxDyn(shape), data).map_err(|e| invalid(e.to_string()))?;
    Ok(a.into_pyarray(py))
}

/// Whether an argument holds one item or a batch of them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Batch {
    /// One item: the result has no leading batch axis.
    One,
    /// `N` items: the result has a leading axis of length `N`.
    Many(usize),
}

impl Batch {
    /// The number of items.
    pub(crate) fn len(self) -> usize {
        match self {
            Self::One => 1,
            Self::Many(n) => n,
        }
    }

    /// `item` with the batch axis in front when there is one.
    pub(crate) fn shape(self, item: &[usize]) -> Vec<usize> {
        match self {
            Self::One => item.to_vec(),
            Self::Many(n) => std::iter::once(n).chain(item.iter().copied()).collect(),
        }
    }
}

/// Checks that `view` has shape `item` or `(N, *item)`, and says which.
pub(crate) fn batch_of(view: &ArrayViewD<'_, Real>, item: &[usize], name: &str) -> PyResult<Batch> {
    let shape = view.shape();
    let want = |batch: bool| {
        let dims: Vec<String> = item.iter().map(usize::to_string).collect();
        if batch {
            format!("(N, {})", dims.join(", "))
        } else {
            format!("({})", dims.join(", "))
        }
    };
    if shape == item {
        Ok(Batch::One)
    } else if shape.len() == item.len() + 1 && &shape[1..] == item {
        Ok(Batch::Many(shape[0]))
    } else {
        Err(invalid(format!(
            "`{name}` must have shape {} or {}, got {:?}",
            want(false),
            want(true),
            shape
        )))
    }
}

/// The `(s, κ, φ)` rows of a configuration array of shape `(n, 3)` or `(N, n, 3)`, flattened,
/// with the batch.
pub(crate) fn configs(
    obj: &Bound<'_, PyAny>,
    sections: usize,
    name: &str,
) -> PyResult<(Vec<ArcParams>, Batch)> {
    let array = real(obj, name)?;
    let view = array.as_array();
    let batch = batch_of(&view, &[sections, 3], name)?;
    let q = match view.as_slice() {
        // A C-contiguous float64 array (the usual case): read in place, one pass.
        Some(flat) => flat
            .chunks_exact(3)
            .map(|c| ArcParams::new(c[0], c[1], c[2]))
            .collect(),
        None => {
            let flat: Vec<Real> = view.iter().copied().collect();
            flat.chunks_exact(3)
                .map(|c| ArcParams::new(c[0], c[1], c[2]))
                .collect()
        }
    };
    Ok((q, batch))
}

/// The rows of an array of shape `(n, 3)` or `(N, n, 3)`, flattened, with the batch.
pub(crate) fn triples(
    obj: &Bound<'_, PyAny>,
    n: usize,
    name: &str,
) -> PyResult<(Vec<[Real; 3]>, Batch)> {
    let array = real(obj, name)?;
    let view = array.as_array();
    let batch = batch_of(&view, &[n, 3], name)?;
    let rows = match view.as_slice() {
        Some(flat) => flat.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
        None => {
            let flat: Vec<Real> = view.iter().copied().collect();
            flat.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect()
        }
    };
    Ok((rows, batch))
}

/// The arc parameters as `(s, κ, φ)` rows, flattened.
pub(crate) fn arc_rows(q: &[ArcParams], out: &mut Vec<Real>) {
    for a in q {
        out.extend([a.length, a.curvature, a.bend_direction]);
    }
}

/// Appends a pose as a row-major 4 × 4 homogeneous matrix.
pub(crate) fn push_pose(pose: &Pose, out: &mut Vec<Real>) {
    let mut m = [0.0; 16];
    write_pose(pose, &mut m);
    out.extend_from_slice(&m);
}

/// Writes a pose as a row-major 4 × 4 homogeneous matrix into `out` (16 numbers).
#[inline]
pub(crate) fn write_pose(pose: &Pose, out: &mut [Real]) {
    let r = pose.rotation.matrix();
    let t = &pose.translation.vector;
    out[..16].copy_from_slice(&[
        r[(0, 0)],
        r[(0, 1)],
        r[(0, 2)],
        t[0],
        r[(1, 0)],
        r[(1, 1)],
        r[(1, 2)],
        t[1],
        r[(2, 0)],
        r[(2, 1)],
        r[(2, 2)],
        t[2],
        0.0,
        0.0,
        0.0,
        1.0,
    ]);
}

/// A pose from a 4 × 4 homogeneous matrix (view of 16 numbers, row-major): the rotation
/// block must be orthonormal with determinant +1 and the last row `(0, 0, 0, 1)`, both to
/// [`ORTHONORMAL_TOLERANCE`](cc_kinematics::pose_serde::ORTHONORMAL_TOLERANCE).
pub(crate) fn pose_from(m: &[Real], name: &str) -> PyResult<Pose> {
    let last = [m[12], m[13], m[14], m[15]];
    let tol = cc_kinematics::pose_serde::ORTHONORMAL_TOLERANCE;
    let homogeneous = last[..3].iter().all(|v| v.abs() <= tol) && (last[3] - 1.0).abs() <= tol;
    if !homogeneous {
        return Err(invalid(format!(
            "`{name}`: the last row of a homogeneous pose must be [0, 0, 0, 1], got {last:?}"
        )));
    }
    PoseJson {
        translation: [m[3], m[7], m[11]],
        rotation: [[m[0], m[1], m[2]], [m[4], m[5], m[6]], [m[8], m[9], m[10]]],
    }
    .to_pose()
    .map_err(|e| invalid(format!("`{name}`: {e}")))
}

/// Reads argument `name` as three finite real numbers (a point or direction), shape `(3,)`.
pub(crate) fn three(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<[Real; 3]> {
    let a = real(obj, name)?;
    let view = a.as_array();
    if view.shape() != [3] {
        return Err(invalid(format!(
            "`{name}` must have shape (3,), got {:?}",
            view.shape()
        )));
    }
    let v: Vec<Real> = view.iter().copied().collect();
    if let Some(x) = v.iter().find(|x| !x.is_finite()) {
        return Err(invalid(format!("`{name}` holds {x}: must be finite")));
    }
    Ok([v[0], v[1], v[2]])
}
