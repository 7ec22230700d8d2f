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
