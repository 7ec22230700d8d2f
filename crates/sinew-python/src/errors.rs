//! Raising the exceptions of `sinew.errors` (Python classes, so that they can derive from
//! both `SinewError` and `ValueError` and carry attributes such as `problems` and `key`).

use pyo3::prelude::*;
use pyo3::types::PyList;

/// An instance of `sinew.errors.<class>` with message `message` and the attributes `attrs`
/// set, as a `PyErr`.
pub fn raise<'py>(
    py: Python<'py>,
    class: &str,
    message: String,
    attrs: &[(&str, Bound<'py, PyAny>)],
) -> PyErr {
    let build = || -> PyResult<PyErr> {
        let cls = py.import("sinew.errors")?.getattr(class)?;
        let err = cls.call1((message.clone(),))?;
        for (k, v) in attrs {
            err.setattr(*k, v)?;
        }
        Ok(PyErr::from_value(err))
    };
    build().unwrap_or_else(|e| e)
}

/// `sinew.errors.ModelError` for a model or bounds error.
pub fn model_error(py: Python<'_>, e: impl std::fmt::Display) -> PyErr {
    raise(py, "ModelError", e.to_string(), &[])
}

/// A number for a message: `1e308`, `5e-324`, `0.25` (not 308 digits, as `{}` writes).
pub fn num(x: f64) -> String {
    let a = x.abs();
    if x.is_finite() && a != 0.0 && !(1e-4..1e6).contains(&a) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// `sinew.errors.ArgumentError` (a `ValueError`): an argument's value, named in `message`.
pub fn argument_error(py: Python<'_>, message: impl std::fmt::Display) -> PyErr {
    raise(py, "ArgumentError", message.to_string(), &[])
}

/// `sinew.errors.ControlError`.
pub fn control_error(py: Python<'_>, e: impl std::fmt::Display) -> PyErr {
    raise(py, "ControlError", e.to_string(), &[])
}

/// `sinew.errors.SimulationError`.
pub fn simulation_error(py: Python<'_>, e: impl std::fmt::Display) -> PyErr {
    raise(py, "SimulationError", e.to_string(), &[])
}

/// `sinew.errors.HandError` with `.problems` = [(file, line, column, message)].
pub fn hand_error(py: Python<'_>, e: &sinew_urdf::HandError) -> PyErr {
    match problem_list(py, e) {
        Ok(list) => raise(py, "HandError", e.to_string(), &[("problems", list)]),
        Err(err) => err,
    }
}

/// The located problems of a hand error as a list of (file, line, column, message).
fn problem_list<'py>(py: Python<'py>, e: &sinew_urdf::HandError) -> PyResult<Bound<'py, PyAny>> {
    let problems: Vec<(String, u32, u32, String)> = e
        .problems()
        .iter()
        .map(|p| {
            (
                p.location.file.clone(),
                p.location.line,
                p.location.column,
                p.problem.to_string(),
            )
        })
        .collect();
    Ok(PyList::new(py, problems)?.into_any())
}

/// `sinew.errors.ScenarioError` with `.key` (the TOML key path, or None) and `.problems`
/// (the hand file's, when the hand failed to load; else empty).
pub fn scenario_error(py: Python<'_>, e: &sinew_scenario::scenario::ScenarioError) -> PyErr {
    use sinew_scenario::scenario::ScenarioError as E;
    let build = || -> PyResult<PyErr> {
        let problems = match e {
            E::Hand { source, .. } => problem_list(py, source)?,
            _ => PyList::empty(py).into_any(),
        };
        let key = e.key().into_pyobject(py)?.into_any();
        Ok(raise(
            py,
            "ScenarioError",
            e.to_string(),
            &[("key", key), ("problems", problems)],
        ))
    };
    build().unwrap_or_else(|e| e)
}

/// `e` as sinew's subclass of its built-in class (`sinew.errors.sinewify`: a plain
/// `TypeError` becomes `ArgumentTypeError`, …); `e` itself when it is sinew's already.
pub fn sinewify(py: Python<'_>, e: PyErr) -> PyErr {
    let converted = py
        .import("sinew.errors")
        .and_then(|m| m.getattr("sinewify"))
        .and_then(|f| f.call1((e.value(py),)));
    match converted {
        Ok(v) => PyErr::from_value(v),
        Err(_) => e,
    }
}

/// A new `T` from the arguments of its constructor, built by its static method `_new` (the
/// constructor's real signature), so that pyo3's argument-conversion errors are raised as
/// sinew's (`sinewify`): `#[new]` takes `*args, **kwargs` and calls this.
pub fn construct<T: pyo3::PyClass + pyo3::PyTypeInfo>(
    py: Python<'_>,
    args: &Bound<'_, pyo3::types::PyTuple>,
    kwargs: Option<&Bound<'_, pyo3::types::PyDict>>,
) -> PyResult<Py<T>> {
    let obj = py
        .get_type::<T>()
        .getattr("_new")?
        .call(args, kwargs)
        .map_err(|e| sinewify(py, e))?;
    Ok(obj.cast_into::<T>()?.unbind())
}
