//! numpy arrays in and out.
//!
//! Inputs are `PyArrayLike` (numpy arrays, lists, other dtypes converted by numpy): a
//! contiguous float64 array is read in place; anything else is converted once. Outputs are
//! Rust buffers handed over to numpy, which then owns them (no copy); `distribute_batch` instead
//! fills arrays numpy allocated (its huge-page advice makes a fresh batch's page faults cheaper).

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1};
use pyo3::prelude::*;

/// Calls `f` with the array's values as a slice (in place when contiguous).
pub fn with_slice<R>(a: &PyReadonlyArray1<'_, f64>, f: impl FnOnce(&[f64]) -> R) -> R {
    match a.as_slice() {
        Ok(s) => f(s),
        Err(_) => {
            let v = a.as_array().to_vec();
            f(&v)
        }
    }
}

/// The array's values, copied.
pub fn to_vec(a: &PyReadonlyArray1<'_, f64>) -> Vec<f64> {
    with_slice(a, <[f64]>::to_vec)
}

/// A new 1-D array with `values`.
pub fn out1<'py>(py: Python<'py>, values: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, values)
}

/// A new (rows, cols) array owning `values` (row-major).
pub fn out2<'py>(
    py: Python<'py>,
    values: Vec<f64>,
    rows: usize,
    cols: usize,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    Array2::from_shape_vec((rows, cols), values)
        .map(|a| a.into_pyarray(py))
        .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))
}
