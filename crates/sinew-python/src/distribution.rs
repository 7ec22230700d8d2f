//! `sinew.Distributor`: tension distribution within [f_min, f_max] (Sec. II), one torque
//! vector or a batch; the batch loop is `sinew sweep`'s (`distribute_into` into one result
//! buffer per task, no allocation per row), with the GIL released.

use numpy::{AllowTypeChange, PyArray1, PyArray2, PyArrayLike1, PyArrayLike2};
use pyo3::prelude::*;
use rayon::prelude::*;
use sinew_core::{Distribution, DistributionError, Method, TensionBounds, TensionDistributor};

use crate::arrays::{out1, out2, with_slice};
use crate::errors::{model_error, raise};
use crate::hand::PyFinger;

/// Rows per parallel task of a batch.
const ROWS_PER_TASK: usize = 4096;

/// `sinew.errors.DistributionError` with `.row` and `.joint`.
fn distribution_error(py: Python<'_>, e: &DistributionError, row: Option<usize>) -> PyErr {
    let joint = match e {
        DistributionError::NonFiniteTorque { joint, .. } => Some(*joint),
        _ => None,
    };
    let message = match row {
        Some(r) => format!("row {r}: {e}"),
        None => e.to_string(),
    };
    let attrs = (|| -> PyResult<_> {
        Ok([
            ("row", row.into_pyobject(py)?.into_any()),
            ("joint", joint.into_pyobject(py)?.into_any()),
        ])
    })();
    match attrs {
        Ok(a) => raise(py, "DistributionError", message, &a),
        Err(err) => err,
    }
}

/// The method called `name`.
pub fn method(py: Python<'_>, name: &str, iterations: i64) -> PyResult<Method> {
    let iterations = u8::try_from(iterations)
        .ok()
        .filter(|i| *i <= 100)
        .ok_or_else(|| {
            model_error(
                py,
                format!("iterations must be an integer from 0 to 100, not {iterations}"),
            )
        })?;
    match name {
        "exact" => Ok(Method::Exact),
        "paper" => Ok(Method::Paper { iterations }),
        other => Err(model_error(
            py,
            format!("unknown method {other:?}: use \"exact\" or \"paper\""),
        )),
    }
}

/// What `distribute_batch` returns: tensions (N, n+1), α (N,), t (N,).
type Batch<'py> = (
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
);

/// Tension distribution for one finger.
#[pyclass(module = "sinew", name = "Distributor", frozen)]
#[derive(Debug, Clone)]
pub struct PyDistributor {
    dist: TensionDistributor,
}

#[pymethods]
impl PyDistributor {
    #[new]
    #[pyo3(signature = (finger, f_min=None, f_max=None, method="exact", iterations=1))]
    fn new(
        py: Python<'_>,
        finger: &PyFinger,
        f_min: Option<f64>,
        f_max: Option<f64>,
        method: &str,
        iterations: i64,
    ) -> PyResult<Self> {
        let d = &finger.data;
        let bounds = TensionBounds::new(
            f_min.unwrap_or(d.bounds.f_min()),
            f_max.unwrap_or(d.bounds.f_max()),
        )
        .map_err(|e| model_error(py, e))?;
        let method = self::method(py, method, iterations)?;
        let dist =
            TensionDistributor::new(&d.map, bounds, method).map_err(|e| model_error(py, e))?;
        Ok(Self { dist })
    }

    /// Lower tension bound, N.
    #[getter]
    fn f_min(&self) -> f64 {
        self.dist.bounds().f_min()
    }

    /// Upper tension bound, N.
    #[getter]
    fn f_max(&self) -> f64 {
        self.dist.bounds().f_max()
    }

    /// `"exact"` or `"paper"`.
    #[getter]
    fn method(&self) -> &'static str {
        self.dist.method().name()
    }

    /// Re-solves of eq. 8 (paper method; 0 for exact).
    #[getter]
    fn iterations(&self) -> u8 {
        match self.dist.method() {
            Method::Paper { iterations } => iterations,
            _ => 0,
        }
    }

    /// Number of joints n.
    #[getter]
    fn n(&self) -> usize {
        self.dist.joints()
    }

    /// (tensions, α, t) for joint torques τ, N·m.
    fn distribute<'py>(
        &self,
        py: Python<'py>,
        tau: PyArrayLike1<'py, f64, AllowTypeChange>,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, f64, f64)> {
        let mut out = Distribution::zeroed(self.dist.joints() + 1);
        with_slice(&tau, |t| self.dist.distribute_into(t, &mut out))
            .map_err(|e| distribution_error(py, &e, None))?;
        Ok((out1(py, out.tensions()), out.alpha, out.internal))
    }

    /// `distribute` for every row of an (N, n) array.
    #[pyo3(signature = (taus, threads=None))]
    fn distribute_batch<'py>(
        &self,
        py: Python<'py>,
        taus: PyArrayLike2<'py, f64, AllowTypeChange>,
        threads: Option<usize>,
    ) -> PyResult<Batch<'py>> {
        let n = self.dist.joints();
        let m = n + 1;
        let view = taus.as_array();
        let (rows, cols) = view.dim();
        if cols != n {
            let e = DistributionError::WrongTorqueCount {
                expected: n,
                got: cols,
            };
            return Err(distribution_error(py, &e, None));
        }
        let owned;
        // In place only for row-major data (ndarray gives a slice for the standard layout
        // only; numpy's `as_slice` would also accept column-major memory).
        let input: &[f64] = match view.as_slice() {
            Some(s) => s,
            None => {
                owned = view.iter().copied().collect::<Vec<f64>>();
                &owned
            }
        };
        let mut tensions = vec![0.0; rows * m];
        let mut alpha = vec![0.0; rows];
        let mut internal = vec![0.0; rows];
        let dist = &self.dist;
        let mut work = || -> Option<(usize, DistributionError)> {
            tensions
                .par_chunks_mut(ROWS_PER_TASK * m)
                .zip(alpha.par_chunks_mut(ROWS_PER_TASK))
                .zip(internal.par_chunks_mut(ROWS_PER_TASK))
                .enumerate()
                .filter_map(|(task, ((f, a), t))| {
                    let first = task * ROWS_PER_TASK;
                    let mut buf = Distribution::zeroed(m);
                    for (i, (a, t)) in a.iter_mut().zip(t.iter_mut()).enumerate() {
                        let row = first + i;
                        if let Err(e) = dist.distribute_into(&input[row * n..row * n + n], &mut buf)
                        {
                            return Some((row, e));
                        }
                        f[i * m..i * m + m].copy_from_slice(buf.tensions());
                        *a = buf.alpha;
                        *t = buf.internal;
                    }
                    None
                })
                .min_by_key(|(row, _)| *row)
        };
        let failed = py.detach(|| -> Result<_, String> {
            match threads {
                None => Ok(work()),
                Some(k) => rayon::ThreadPoolBuilder::new()
                    .num_threads(k.max(1))
                    .build()
                    .map(|pool| pool.install(work))
                    .map_err(|e| e.to_string()),
            }
        });
        match failed {
            Err(e) => return Err(pyo3::exceptions::PyRuntimeError::new_err(e)),
            Ok(Some((row, e))) => return Err(distribution_error(py, &e, Some(row))),
            Ok(None) => {}
        }
        Ok((
            out2(py, tensions, rows, m)?,
            PyArray1::from_vec(py, alpha),
            PyArray1::from_vec(py, internal),
        ))
    }

    fn __repr__(&self) -> String {
        format!(
            "Distributor(n={}, f_min={} N, f_max={} N, method={:?}, iterations={})",
            self.dist.joints(),
            self.f_min(),
            self.f_max(),
            self.method(),
            self.iterations()
        )
    }
}
