//! The result arrays of a `Distributor`'s last fresh batch, kept for the next one.
//!
//! A fresh (N, n + 1) result is 48 N bytes (165 MB for the 151³ grid of Sec. II-D), and on a
//! virtual machine first touching that many new pages cost 60–300 ms, more than the
//! distribution itself (~75 ms on two cores). So a `Distributor` keeps a reference to the
//! arrays it last returned; when the caller has dropped every reference to all three (each
//! reference count is then 1, the cache's own, so no view, memoryview or buffer export of
//! them is alive), the next fresh batch of the same shape writes into them instead of new
//! zeroed arrays. Held arrays are never touched: a batch whose cached arrays are still
//! referenced anywhere gets new ones (a weak reference does not count: it is not a hold). The memory stays with the `Distributor` until the next
//! batch, `release_batch_arrays()`, or the `Distributor`'s end.

use std::sync::Mutex;

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;

/// (tensions (N, n + 1), α (N,), t (N,)), as a batch returns them.
pub type Batch<'py> = (
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
);

/// A [`Batch`] held beyond the GIL's lifetime.
type Kept = (Py<PyArray2<f64>>, Py<PyArray1<f64>>, Py<PyArray1<f64>>);

/// The arrays of the last fresh batch (see the module docs).
#[derive(Debug, Default)]
pub struct BatchArrays {
    last: Mutex<Option<Kept>>,
}

impl Clone for BatchArrays {
    /// A copy starts with no arrays (they belong to the original).
    fn clone(&self) -> Self {
        Self::default()
    }
}

impl BatchArrays {
    /// Arrays for a fresh batch of `rows` × `m` tensions: the cached ones when nothing else
    /// references them and they still have that shape and are writeable and C-contiguous,
    /// else new zeroed ones (numpy's, which advise huge pages for large arrays). Either way
    /// the batch overwrites every entry.
    pub fn take<'py>(&self, py: Python<'py>, rows: usize, m: usize) -> Batch<'py> {
        // A poisoned lock only means another batch panicked mid-call; the arrays are still
        // valid Python objects.
        let cached = self.last.lock().unwrap_or_else(|e| e.into_inner()).take();
        if let Some((f, a, t)) = cached {
            let (f, a, t) = (f.into_bound(py), a.into_bound(py), t.into_bound(py));
            let fits = f.shape() == [rows, m] && a.shape() == [rows] && t.shape() == [rows];
            // The caller may have made one read-only or reshaped it in place before dropping
            // it.
            let usable = f.is_c_contiguous()
                && a.is_c_contiguous()
                && t.is_c_contiguous()
                && f.try_readwrite().is_ok()
                && a.try_readwrite().is_ok()
                && t.try_readwrite().is_ok();
            // Our local is the only reference: nobody else can see what we write.
            if fits && usable && unshared(py, &[f.as_any(), a.as_any(), t.as_any()]) {
                return (f, a, t);
            }
        }
        (
            PyArray2::<f64>::zeros(py, [rows, m], false),
            PyArray1::<f64>::zeros(py, rows, false),
            PyArray1::<f64>::zeros(py, rows, false),
        )
    }

    /// Remembers the arrays a fresh batch returns.
    pub fn keep(&self, batch: &Batch<'_>) {
        let (f, a, t) = batch;
        *self.last.lock().unwrap_or_else(|e| e.into_inner()) =
            Some((f.clone().unbind(), a.clone().unbind(), t.clone().unbind()));
    }

    /// Forgets the cached arrays (their memory is freed once the caller drops them too).
    pub fn release(&self) {
        drop(self.last.lock().unwrap_or_else(|e| e.into_inner()).take());
    }
}

/// Whether each of `objects` is referenced only by its one handle here: `sys.getrefcount`
/// of each equals that of an object just made (whatever temporary references the call itself
/// adds, they are the same for both). False when the count cannot be read, and on a
/// free-threaded Python (`sys._is_gil_enabled()` false), whose counts do not tell whether
/// another thread holds an object.
fn unshared(py: Python<'_>, objects: &[&Bound<'_, PyAny>]) -> bool {
    let Ok(sys) = py.import("sys") else {
        return false;
    };
    if let Ok(gil) = sys.call_method0("_is_gil_enabled")
        && !gil.extract::<bool>().unwrap_or(false)
    {
        return false;
    }
    let count = |o: &Bound<'_, PyAny>| -> Option<isize> {
        sys.getattr("getrefcount")
            .ok()?
            .call1((o,))
            .ok()?
            .extract()
            .ok()
    };
    let alone = pyo3::types::PyList::empty(py);
    let Some(one) = count(alone.as_any()) else {
        return false;
    };
    objects.iter().all(|o| count(o) == Some(one))
}
