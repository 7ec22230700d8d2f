//! `sinew.Distributor`: tension distribution within [f_min, f_max] (Sec. II), one torque
//! vector or a batch; the batch runs the core's batch kernel (`distribute_rows`, straight into
//! the arrays, no allocation per row) per task, with the GIL released. For a finger whose moment
//! arms depend on the posture, at one posture or one per row (the map updated to R(q) in
//! closed form, `TendonRouting::map_at` and `TensionDistributor::set_map`, per row).

use std::sync::Arc;

use numpy::{
    AllowTypeChange, PyArray1, PyArray2, PyArrayLike1, PyArrayLike2, PyArrayMethods,
    PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use rayon::prelude::*;
use sinew_core::{
    BatchError, Distribution, DistributionError, Method, RoutingEval, TendonMap, TensionBounds,
    TensionDistributor,
};

use crate::arrays::{out1, with_slice};
use crate::batch_arrays::{Batch, BatchArrays};
use crate::errors::{model_error, num, raise};
use crate::hand::{FingerData, PyFinger};

/// Rows per parallel task of a batch.
const ROWS_PER_TASK: usize = 4096;

/// Tasks per thread in a chunk of a batch: between chunks the GIL is taken back briefly to
/// check for signals (Ctrl-C raises `KeyboardInterrupt`). At ~0.85 µs a row at most (a
/// posture per row), a chunk takes some 7 ms.
const TASKS_PER_THREAD_AND_CHUNK: usize = 2;

/// Threads per core that `distribute_batch(threads=…)` accepts at most.
pub const THREADS_PER_CORE: usize = 4;

/// The largest tension bound accepted, N (a `Distributor`'s, a controller's,
/// `Finger.from_matrix`'s): far beyond any tendon, small enough that products stay finite.
pub const MAX_TENSION: f64 = 1e9;

/// The narrowest tension range [f_min, f_max] accepted, N: below it α and the tensions
/// underflow (f_max = 5e-324 gave α = 0 for every torque).
pub const MIN_TENSION_RANGE: f64 = 1e-6;

/// The most threads `distribute_batch` accepts: [`THREADS_PER_CORE`] × the cores.
pub fn max_threads() -> usize {
    THREADS_PER_CORE * std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// `distribute_batch`'s `threads` as a count (range checked by the caller); its conversion
/// errors name it.
fn batch_threads(py: Python<'_>, threads: Option<&Bound<'_, PyAny>>) -> PyResult<Option<usize>> {
    let Some(t) = threads.filter(|t| !t.is_none()) else {
        return Ok(None);
    };
    t.extract::<usize>().map(Some).map_err(|e| {
        let class = if e.is_instance_of::<pyo3::exceptions::PyOverflowError>(py) {
            "ArgumentOverflowError"
        } else {
            "ArgumentTypeError"
        };
        raise(
            py,
            class,
            format!(
                "threads must be a whole number from 1 to {} or None, not {}: {e}",
                max_threads(),
                t.repr().map_or_else(|_| "?".to_owned(), |r| r.to_string())
            ),
            &[],
        )
    })
}

/// Tension bounds [f_min, f_max], N, checked (`TensionBounds::new`) and plausible: f_max at
/// most [`MAX_TENSION`], f_max − f_min at least [`MIN_TENSION_RANGE`]. The message names the
/// argument at fault.
pub fn plausible_bounds(f_min: f64, f_max: f64) -> Result<TensionBounds, String> {
    let bounds = TensionBounds::new(f_min, f_max).map_err(|e| e.to_string())?;
    if f_max > MAX_TENSION {
        return Err(format!(
            "f_max = {} N is implausible: give at most {} N",
            num(f_max),
            num(MAX_TENSION)
        ));
    }
    if f_max - f_min < MIN_TENSION_RANGE {
        return Err(format!(
            "f_max = {} N is too close to f_min = {} N: the range must be at least {} N wide",
            num(f_max),
            num(f_min),
            num(MIN_TENSION_RANGE)
        ));
    }
    Ok(bounds)
}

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

/// Why a row of a batch failed.
#[derive(Debug)]
enum RowError {
    /// The torques (`DistributionError`).
    Torque(DistributionError),
    /// The posture: not finite, or the map or the bounds (eq. 9) fail there (`ModelError`).
    Posture(String),
    /// The batch's slices (`BatchError::Shape`; the tasks cut whole rows, so only a bug here).
    Shape(String),
}

impl From<DistributionError> for RowError {
    fn from(e: DistributionError) -> Self {
        RowError::Torque(e)
    }
}

/// `sinew.errors.ModelError` for a posture, with `.row` (None outside a batch).
fn posture_error(py: Python<'_>, message: &str, row: Option<usize>) -> PyErr {
    let message = match row {
        Some(r) => format!("row {r}: {message}"),
        None => message.to_owned(),
    };
    match row.into_pyobject(py) {
        Ok(r) => raise(py, "ModelError", message, &[("row", r.into_any())]),
        Err(e) => e.into(),
    }
}

/// `dist` (built on `finger`'s reference map) moved to posture `q` (checked): the map at q
/// into `map`, then into the distributor (eq. 9 checked at q). Both are left as they were on
/// error. No allocation on success.
fn move_to(
    finger: &FingerData,
    q: &[f64],
    eval: &mut RoutingEval,
    map: &mut TendonMap,
    dist: &mut TensionDistributor,
) -> Result<(), String> {
    let Some(routing) = &finger.routing else {
        return Ok(());
    };
    let at = |e: &dyn std::fmt::Display| format!("finger `{}` at q = {q:?} rad: {e}", finger.name);
    routing.map_at(q, eval, map).map_err(|e| at(&e))?;
    dist.set_map(map).map_err(|e| at(&e))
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
    match name.parse::<Method>() {
        Ok(Method::Paper { .. }) => Ok(Method::Paper { iterations }),
        Ok(m) => Ok(m),
        Err(e) => Err(model_error(py, format!("method={name:?}: {e}"))),
    }
}

/// The batch loop: rows in tasks of [`ROWS_PER_TASK`] over the cores (or a pool of
/// `threads`), `TensionDistributor::distribute_rows` per task (with postures per row: one
/// result buffer per task, the map moved and `distribute_into` per row); in chunks of
/// [`TASKS_PER_THREAD_AND_CHUNK`] tasks a thread with the GIL released, the signals checked between chunks (a
/// `KeyboardInterrupt` is returned as `Err`). Returns the first failing row, if any.
#[allow(clippy::too_many_arguments)] // the batch's inputs and its three outputs
fn run_batch(
    py: Python<'_>,
    dist: &TensionDistributor,
    postures: Option<(&FingerData, &[f64])>,
    input: &[f64],
    tensions: &mut [f64],
    alpha: &mut [f64],
    internal: &mut [f64],
    threads: Option<usize>,
) -> PyResult<Option<(usize, RowError)>> {
    let n = dist.joints();
    let m = n + 1;
    let pool = match threads {
        None => None,
        Some(k) => Some(
            rayon::ThreadPoolBuilder::new()
                .num_threads(k.max(1))
                .build()
                .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?,
        ),
    };
    let workers = pool
        .as_ref()
        .map_or_else(rayon::current_num_threads, |p| p.current_num_threads());
    let chunk_rows = ROWS_PER_TASK * TASKS_PER_THREAD_AND_CHUNK * workers.max(1);
    let rows = alpha.len();
    let mut start = 0;
    for ((f, a), t) in tensions
        .chunks_mut(chunk_rows * m)
        .zip(alpha.chunks_mut(chunk_rows))
        .zip(internal.chunks_mut(chunk_rows))
    {
        let end = start + a.len();
        let tau = &input[start * n..end * n];
        let qs = postures.map(|(finger, qs)| (finger, &qs[start * n..end * n]));
        let failed = py.detach(|| match &pool {
            None => chunk(dist, qs, tau, f, a, t),
            Some(pool) => pool.install(|| chunk(dist, qs, tau, f, a, t)),
        });
        if let Some((row, e)) = failed {
            return Ok(Some((start + row, e)));
        }
        start = end;
        if start < rows {
            py.check_signals()?;
        }
    }
    Ok(None)
}

/// One chunk of [`run_batch`] (rows counted from the chunk's first).
fn chunk(
    dist: &TensionDistributor,
    postures: Option<(&FingerData, &[f64])>,
    input: &[f64],
    tensions: &mut [f64],
    alpha: &mut [f64],
    internal: &mut [f64],
) -> Option<(usize, RowError)> {
    let n = dist.joints();
    let m = n + 1;
    tensions
        .par_chunks_mut(ROWS_PER_TASK * m)
        .zip(alpha.par_chunks_mut(ROWS_PER_TASK))
        .zip(internal.par_chunks_mut(ROWS_PER_TASK))
        .enumerate()
        .filter_map(|(task, ((f, a), t))| {
            let first = task * ROWS_PER_TASK;
            if postures.is_none() {
                // Constant arms: the core's batch kernel, straight into the arrays.
                let tau = &input[first * n..(first + a.len()) * n];
                return match dist.distribute_rows(tau, f, a, t) {
                    Ok(()) => None,
                    Err(BatchError::Row { row, error }) => Some((first + row, error.into())),
                    // The task's slices are cut to whole rows; anything else is a bug here.
                    Err(e) => Some((first, RowError::Shape(e.to_string()))),
                };
            }
            let mut buf = Distribution::zeroed(m);
            // Per task: its own distributor and map to move to each row's posture.
            let mut moving = postures.map(|(finger, qs)| {
                (
                    finger,
                    qs,
                    dist.clone(),
                    finger.map.clone(),
                    RoutingEval::default(),
                )
            });
            for (i, (a, t)) in a.iter_mut().zip(t.iter_mut()).enumerate() {
                let row = first + i;
                let tau = &input[row * n..row * n + n];
                let result = match &mut moving {
                    None => dist.distribute_into(tau, &mut buf).map_err(RowError::from),
                    Some((finger, qs, d, map, eval)) => {
                        let q = &qs[row * n..row * n + n];
                        finger
                            .check_posture(q)
                            .and_then(|()| move_to(finger, q, eval, map, d))
                            .map_err(RowError::Posture)
                            .and_then(|()| d.distribute_into(tau, &mut buf).map_err(RowError::from))
                    }
                };
                if let Err(e) = result {
                    return Some((row, e));
                }
                f[i * m..i * m + m].copy_from_slice(buf.tensions());
                *a = buf.alpha;
                *t = buf.internal;
            }
            None
        })
        .min_by_key(|(row, _)| *row)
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
fn check(py: Python<'_>, failed: PyResult<Option<(usize, RowError)>>) -> PyResult<()> {
    match failed {
        Err(e) => Err(e),
        Ok(Some((row, RowError::Torque(e)))) => Err(distribution_error(py, &e, Some(row))),
        Ok(Some((row, RowError::Posture(e)))) => Err(posture_error(py, &e, Some(row))),
        Ok(Some((row, RowError::Shape(e)))) => Err(pyo3::exceptions::PyValueError::new_err(
            format!("distribute_batch, rows from {row}: {e}"),
        )),
        Ok(None) => Ok(()),
    }
}

/// The `q` of `distribute_batch`: none, one posture for every row, or one per row.
enum BatchPostures {
    None,
    One(Vec<f64>),
    PerRow(Vec<f64>),
}

/// Tension distribution for one finger.
#[pyclass(module = "sinew", name = "Distributor", frozen)]
#[derive(Debug, Clone)]
pub struct PyDistributor {
    /// At the finger's reference posture.
    dist: TensionDistributor,
    finger: Arc<FingerData>,
    /// The last fresh batch's arrays, for the next one.
    arrays: BatchArrays,
}

impl PyDistributor {
    /// The distributor at posture `q` (n angles, rad, checked): `self.dist` itself for a
    /// finger with constant arms.
    fn at(&self, q: &[f64]) -> Result<TensionDistributor, String> {
        self.finger.check_posture(q)?;
        let mut dist = self.dist.clone();
        let mut map = self.finger.map.clone();
        move_to(
            &self.finger,
            q,
            &mut RoutingEval::default(),
            &mut map,
            &mut dist,
        )?;
        Ok(dist)
    }

    /// `distribute_batch`'s `q`: (n,) or (rows, n) angles, rad.
    fn batch_postures(
        &self,
        py: Python<'_>,
        q: Option<&Bound<'_, PyAny>>,
        rows: usize,
    ) -> PyResult<BatchPostures> {
        let Some(q) = q else {
            return Ok(BatchPostures::None);
        };
        let n = self.dist.joints();
        let arr = py
            .import("numpy")?
            .call_method1("asarray", (q, "float64"))
            .map_err(|e| model_error(py, format!("q must be an array of angles (rad): {e}")))?;
        let shape: Vec<usize> = arr.getattr("shape")?.extract()?;
        match shape.as_slice() {
            [k] if *k == n => {
                let a: PyReadonlyArray1<'_, f64> = arr.extract()?;
                Ok(BatchPostures::One(a.as_array().to_vec()))
            }
            [r, k] if *r == rows && *k == n => {
                let a: PyReadonlyArray2<'_, f64> = arr.extract()?;
                Ok(BatchPostures::PerRow(
                    a.as_array().iter().copied().collect(),
                ))
            }
            _ => Err(model_error(
                py,
                format!(
                    "finger `{}`: q must have shape ({n},) (one posture) or ({rows}, {n}) (one \
                     per row of taus); got {shape:?}",
                    self.finger.name
                ),
            )),
        }
    }
}

#[pymethods]
impl PyDistributor {
    /// The constructor (signature: `_new`'s; see `errors::construct`).
    #[new]
    #[pyo3(signature = (*args, **kwargs), text_signature = "(finger, f_min=None, f_max=None, method='exact', iterations=1)")]
    fn py_new(
        py: Python<'_>,
        args: &Bound<'_, pyo3::types::PyTuple>,
        kwargs: Option<&Bound<'_, pyo3::types::PyDict>>,
    ) -> PyResult<Py<Self>> {
        crate::errors::construct::<Self>(py, args, kwargs)
    }

    #[staticmethod]
    #[pyo3(name = "_new")]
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
        let bounds = plausible_bounds(
            f_min.unwrap_or(d.bounds.f_min()),
            f_max.unwrap_or(d.bounds.f_max()),
        )
        .map_err(|e| model_error(py, e))?;
        let method = self::method(py, method, iterations)?;
        let dist =
            TensionDistributor::new(&d.map, bounds, method).map_err(|e| model_error(py, e))?;
        Ok(Self {
            dist,
            finger: Arc::clone(d),
            arrays: BatchArrays::default(),
        })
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

    /// Whether the finger's moment arms change with the posture (then `q` matters).
    #[getter]
    fn posture_dependent(&self) -> bool {
        self.finger.routing.is_some()
    }

    /// (tensions, α, t) for joint torques τ, N·m, at posture `q` (rad; default: the finger's
    /// reference posture).
    #[pyo3(signature = (tau, q=None))]
    fn distribute<'py>(
        &self,
        py: Python<'py>,
        tau: PyArrayLike1<'py, f64, AllowTypeChange>,
        q: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, f64, f64)> {
        let moved;
        let dist = match q {
            None => &self.dist,
            Some(q) => {
                let q = crate::hand::vector(py, q, "q")?;
                moved = self.at(&q).map_err(|e| posture_error(py, &e, None))?;
                &moved
            }
        };
        let mut out = Distribution::zeroed(self.dist.joints() + 1);
        with_slice(&tau, |t| dist.distribute_into(t, &mut out))
            .map_err(|e| distribution_error(py, &e, None))?;
        Ok((out1(py, out.tensions()), out.alpha, out.internal))
    }

    /// `distribute` for every row of an (N, n) array; into `out` when given; at one posture
    /// `q` (n,) or one per row (N, n), rad (default: the reference posture).
    #[pyo3(signature = (taus, threads=None, out=None, q=None))]
    fn distribute_batch<'py>(
        &self,
        py: Python<'py>,
        taus: PyArrayLike2<'py, f64, AllowTypeChange>,
        threads: Option<&Bound<'py, PyAny>>,
        out: Option<(Bound<'py, PyAny>, Bound<'py, PyAny>, Bound<'py, PyAny>)>,
        q: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Batch<'py>> {
        let threads = batch_threads(py, threads)?;
        if let Some(k) = threads {
            let cap = max_threads();
            if !(1..=cap).contains(&k) {
                return Err(crate::errors::argument_error(
                    py,
                    format!(
                        "threads = {k}: give 1 to {cap} ({THREADS_PER_CORE} per core), or None \
                         for one per core"
                    ),
                ));
            }
        }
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
        let postures = self.batch_postures(py, q, rows)?;
        let moved;
        let (dist, per_row) = match &postures {
            BatchPostures::None => (&self.dist, None),
            BatchPostures::One(q) => {
                moved = self.at(q).map_err(|e| posture_error(py, &e, None))?;
                (&moved, None)
            }
            // A finger with constant arms ignores the postures (after checking them).
            BatchPostures::PerRow(qs) => (&self.dist, Some((&*self.finger, qs.as_slice()))),
        };
        // Fresh results are the last fresh batch's arrays when the caller has dropped them
        // (`batch_arrays`), else numpy's own zeroed arrays (calloc: the pages are mapped as the
        // worker threads first write them, and numpy advises huge pages for large arrays, so a
        // fresh batch faults in 2 MB pages instead of 4 kB ones), filled in place as `out=` is.
        let (f, a, t) = match &out {
            None => self.arrays.take(py, rows, m),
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
                (f, a, t)
            }
        };
        {
            let mut fw = f.try_readwrite().map_err(|e| {
                pyo3::exceptions::PyValueError::new_err(format!("out tensions: {e}"))
            })?;
            let mut aw = a
                .try_readwrite()
                .map_err(|e| pyo3::exceptions::PyValueError::new_err(format!("out alpha: {e}")))?;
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
            check(
                py,
                run_batch(py, dist, per_row, input, fs, as_, ts, threads),
            )?;
        }
        let batch = (f, a, t);
        if out.is_none() {
            self.arrays.keep(&batch);
        }
        Ok(batch)
    }

    /// Frees the arrays this distributor keeps from its last fresh `distribute_batch` (for
    /// reuse by the next batch of the same shape once you have dropped them; see
    /// `docs/python.md`). Their memory is returned once you drop your references too.
    fn release_batch_arrays(&self) {
        self.arrays.release();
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
