//! `sinew.Distributor`: tension distribution within [f_min, f_max] (Sec. II), one torque
//! vector or a batch; the batch loop is `sinew sweep`'s (`distribute_into` into one result
//! buffer per task, no allocation per row), with the GIL released.

use numpy::{
    AllowTypeChange, PyArray1, PyArray2, PyArrayLike1, PyArrayLike2, PyArrayMethods,
    PyUntypedArrayMethods,
};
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

/// The batch loop of `sinew sweep`: rows in tasks of [`ROWS_PER_TASK`] over the cores (or a
/// pool of `threads`), one result buffer per task, `distribute_into` per row. Returns the
/// first failing row, if any, or the thread pool's error.
fn run_batch(
    dist: &TensionDistributor,
    input: &[f64],
    tensions: &mut [f64],
    alpha: &mut [f64],
    internal: &mut [f64],
    threads: Option<usize>,
) -> Result<Option<(usize, DistributionError)>, String> {
    let n = dist.joints();
    let m = n + 1;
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
                    if let Err(e) = dist.distribute_into(&input[row * n..row * n + n], &mut buf) {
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
    match threads {
        None => Ok(work()),
        Some(k) => rayon::ThreadPoolBuilder::new()
            .num_threads(k.max(1))
            .build()
            .map(|pool| pool.install(work))
            .map_err(|e| e.to_string()),
    }
}

/// `distribute_batch`'s `out` argument as float64 arrays of 2, 1 and 1 dimensions.
fn out_arrays<'py>(
    o: &(Bound<'py, PyAny>, Bound<'py, PyAny>, Bound<'py, PyAny>),
) -> PyResult<Batch<'py>> {
    let err = |what: &str| {
        pyo3::exceptions::PyTypeError::new_err(format!(
            "out: {what} must be a float64 numpy array (out = (tensions (N, n+1), alpha (N,), t (N,)))"
        ))
    };
    Ok((
        o.0.cast::<PyArray2<f64>>()
            .map_err(|_| err("tensions"))?
            .clone(),
        o.1.cast::<PyArray1<f64>>()
            .map_err(|_| err("alpha"))?
            .clone(),
        o.2.cast::<PyArray1<f64>>().map_err(|_| err("t"))?.clone(),
    ))
}

/// Turns `run_batch`'s outcome into the Python error, if any.
fn check(
    py: Python<'_>,
    failed: Result<Option<(usize, DistributionError)>, String>,
) -> PyResult<()> {
    match failed {
        Err(e) => Err(pyo3::exceptions::PyRuntimeError::new_err(e)),
        Ok(Some((row, e))) => Err(distribution_error(py, &e, Some(row))),
        Ok(None) => Ok(()),
    }
}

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

    /// `distribute` for every row of an (N, n) array; into `out` when given.
    #[pyo3(signature = (taus, threads=None, out=None))]
    fn distribute_batch<'py>(
        &self,
        py: Python<'py>,
        taus: PyArrayLike2<'py, f64, AllowTypeChange>,
        threads: Option<usize>,
        out: Option<(Bound<'py, PyAny>, Bound<'py, PyAny>, Bound<'py, PyAny>)>,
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
        let dist = &self.dist;
        let failed = match &out {
            None => {
                let mut tensions = vec![0.0; rows * m];
                let mut alpha = vec![0.0; rows];
                let mut internal = vec![0.0; rows];
                let failed = py.detach(|| {
                    run_batch(
                        dist,
                        input,
                        &mut tensions,
                        &mut alpha,
                        &mut internal,
                        threads,
                    )
                });
                check(py, failed)?;
                return Ok((
                    out2(py, tensions, rows, m)?,
                    PyArray1::from_vec(py, alpha),
                    PyArray1::from_vec(py, internal),
                ));
            }
            Some(o) => {
                let (f, a, t) = out_arrays(o)?;
                let shape_ok = f.shape() == [rows, m] && a.shape() == [rows] && t.shape() == [rows];
                if !shape_ok {
                    return Err(pyo3::exceptions::PyValueError::new_err(format!(
                        "out must be (tensions ({rows}, {m}), alpha ({rows},), t ({rows},)) float64 arrays; got shapes {:?}, {:?}, {:?}",
                        f.shape(),
                        a.shape(),
                        t.shape()
                    )));
                }
                let mut fw = f.try_readwrite().map_err(|e| {
                    pyo3::exceptions::PyValueError::new_err(format!("out tensions: {e}"))
                })?;
                let mut aw = a.try_readwrite().map_err(|e| {
                    pyo3::exceptions::PyValueError::new_err(format!("out alpha: {e}"))
                })?;
                let mut tw = t
                    .try_readwrite()
                    .map_err(|e| pyo3::exceptions::PyValueError::new_err(format!("out t: {e}")))?;
                if !(f.is_c_contiguous() && a.is_c_contiguous() && t.is_c_contiguous()) {
                    return Err(pyo3::exceptions::PyValueError::new_err(
                        "out arrays must be C-contiguous (row-major), e.g. from np.empty",
                    ));
                }
                let contiguous = |e| {
                    pyo3::exceptions::PyValueError::new_err(format!(
                        "out arrays must be C-contiguous: {e}"
                    ))
                };
                let fs = fw.as_slice_mut().map_err(contiguous)?;
                let as_ = aw.as_slice_mut().map_err(contiguous)?;
                let ts = tw.as_slice_mut().map_err(contiguous)?;
                py.detach(|| run_batch(dist, input, fs, as_, ts, threads))
            }
        };
        check(py, failed)?;
        match &out {
            Some(o) => out_arrays(o),
            None => Err(pyo3::exceptions::PyRuntimeError::new_err(
                "no output arrays",
            )),
        }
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
