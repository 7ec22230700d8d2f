//! The capability methods of `sinew.Finger` (torque polytope, vertices, torques alone,
//! capacity margin; sinew-core's `capability`), as plain functions that `hand.rs` wraps.

use std::borrow::Cow;

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use sinew_core::capability::MAX_VERTICES;
use sinew_core::{TendonMap, TorquePolytope, max_joint_torques};

use crate::arrays::{out1, out2};
use crate::errors::{argument_error, model_error};
use crate::hand::{PyFinger, check_finite, vector};

/// The tendon map at `q` (the reference map, borrowed, when `q` is `None`).
fn map_at<'a>(
    py: Python<'_>,
    finger: &'a PyFinger,
    q: Option<&Bound<'_, PyAny>>,
) -> PyResult<Cow<'a, TendonMap>> {
    match q {
        Some(q) if !q.is_none() => {
            let q = finger.posture(py, q)?;
            finger
                .data
                .map_at(&q)
                .map(Cow::Owned)
                .map_err(|e| model_error(py, e))
        }
        _ => Ok(Cow::Borrowed(&finger.data.map)),
    }
}

/// (normals (k, n), offsets (k,)) as numpy arrays.
pub type Halfspaces<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<f64>>);

/// (normals (k, n), offsets (k,)) of T at `q`.
pub fn torque_polytope<'py>(
    py: Python<'py>,
    finger: &PyFinger,
    q: Option<&Bound<'py, PyAny>>,
) -> PyResult<Halfspaces<'py>> {
    let map = map_at(py, finger, q)?;
    let p = TorquePolytope::of(&map, &finger.data.bounds);
    let n = map.joints();
    let mut normals = Vec::with_capacity(p.len() * n);
    for j in 0..p.len() {
        normals.extend_from_slice(p.normal(j));
    }
    Ok((out2(py, normals, p.len(), n)?, out1(py, p.offsets())))
}

/// The vertices of T at `q`, shape (k, n), n ≤ 3.
pub fn torque_vertices<'py>(
    py: Python<'py>,
    finger: &PyFinger,
    q: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let map = map_at(py, finger, q)?;
    let b = finger.data.bounds;
    let p = TorquePolytope::of(&map, &b);
    let mut v = [[0.0; 3]; MAX_VERTICES];
    let count = p
        .vertices(&map, &b, &mut v)
        .map_err(|e| argument_error(py, format!("finger `{}`: {e}", finger.data.name)))?;
    let n = map.joints();
    let flat: Vec<f64> = v[..count].iter().flat_map(|x| x[..n].to_vec()).collect();
    out2(py, flat, count, n)
}

/// [[min, max]] torque of each joint alone at `q`, shape (n, 2).
pub fn max_torques<'py>(
    py: Python<'py>,
    finger: &PyFinger,
    q: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let map = map_at(py, finger, q)?;
    let n = map.joints();
    let mut r = vec![[0.0; 2]; n];
    max_joint_torques(&map, &finger.data.bounds, &mut r).map_err(|e| model_error(py, e))?;
    out2(py, r.iter().flatten().copied().collect(), n, 2)
}

/// The capacity margin of the box [lo, hi] at `q`, N·m.
pub fn capacity_margin(
    py: Python<'_>,
    finger: &PyFinger,
    lo: &Bound<'_, PyAny>,
    hi: &Bound<'_, PyAny>,
    q: Option<&Bound<'_, PyAny>>,
) -> PyResult<f64> {
    let lo = vector(py, lo, "lo")?;
    let hi = vector(py, hi, "hi")?;
    check_finite(py, &lo, "lo")?;
    check_finite(py, &hi, "hi")?;
    let map = map_at(py, finger, q)?;
    TorquePolytope::of(&map, &finger.data.bounds)
        .capacity_margin(&lo, &hi)
        .map_err(|e| argument_error(py, format!("finger `{}`: {e}", finger.data.name)))
}

/// The hand file `text` with finger `finger`'s radii optimised for the capacity margin of the
/// required box [lo, hi] (N·m) with the file's bounds (`sinew design`): only the changed
/// radius values differ from `text`.
#[pyfunction]
#[pyo3(signature = (text, finger, lo, hi, radius_range=None, keep_balanced=false, name="<string>"))]
#[allow(clippy::too_many_arguments)]
pub fn design_radii(
    py: Python<'_>,
    text: &str,
    finger: &str,
    lo: &Bound<'_, PyAny>,
    hi: &Bound<'_, PyAny>,
    radius_range: Option<(f64, f64)>,
    keep_balanced: bool,
    name: &str,
) -> PyResult<String> {
    let lo = vector(py, lo, "lo")?;
    let hi = vector(py, hi, "hi")?;
    check_finite(py, &lo, "lo")?;
    check_finite(py, &hi, "hi")?;
    let opts = sinew_urdf::design::DesignOptions {
        lo,
        hi,
        radius_range: radius_range.map(|(a, b)| [a, b]),
        keep_balanced,
        max_evaluations: 4000,
    };
    match sinew_urdf::design::design_radii(text, name, finger, &opts) {
        Ok(d) => Ok(d.text),
        Err(sinew_urdf::design::DesignError::Hand(e)) => Err(crate::errors::hand_error(py, &e)),
        Err(e) => Err(argument_error(py, e)),
    }
}
