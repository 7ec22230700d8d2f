//! `sinew.identify`: a finger's parameters fitted to a logged motion (sinew-identify), from
//! a mapping of column names to arrays (a pandas DataFrame or a dict).

use std::collections::HashMap;

use numpy::PyArray2;
use pyo3::prelude::*;
use pyo3::types::PyString;
use sinew_identify::{
    FitSet, IdentifyError, IdentifyOptions, Log, LogColumns, LogError, excursion_residuals,
    identify, write_hand,
};
use sinew_urdf::Hand;

use crate::arrays::out2;
use crate::errors::{argument_error, hand_error, raise};
use crate::hand::vector;

/// `sinew.errors.IdentifyError` with `.column` and `.row` (0-based) where the log names them.
fn log_error(py: Python<'_>, e: &LogError) -> PyErr {
    let (column, row) = match e {
        LogError::MissingColumn { column, .. }
        | LogError::DuplicateColumn { column }
        | LogError::ColumnLength { column, .. } => (Some(column.clone()), None),
        LogError::NotANumber { row, column, .. } | LogError::NonFinite { row, column, .. } => {
            (Some(column.clone()), Some(*row))
        }
        LogError::TimeNotIncreasing { row, .. } => (Some("t_s".to_string()), Some(*row)),
        _ => (None, None),
    };
    let mut attrs = Vec::new();
    if let Some(c) = column {
        attrs.push(("column", PyString::new(py, &c).into_any()));
    }
    if let Some(r) = row {
        attrs.push((
            "row",
            r.into_pyobject(py)
                .map_or_else(|_| py.None().into_bound(py), |v| v.into_any()),
        ));
    }
    raise(py, "IdentifyError", format!("the log: {e}"), &attrs)
}

/// The residual series, before (the file's values) and after (the identified ones), shape
/// (tendons, rows); `None` for a guided finger.
pub type ResidualPair<'py> = Option<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>)>;

/// The compiled part of `sinew.identify`: (the identification as JSON text, the corrected
/// hand text, the residual series before and after, or `None` for a guided finger). `columns` maps column names (`t_s`, `q_<joint>_rad`, `f_<tendon>_n`,
/// `x_<tendon>_m`) to 1-D arrays; other keys are ignored.
#[pyfunction]
#[pyo3(signature = (text, finger, columns, fit=None, tension_gauge=None, name="<string>"))]
pub fn identify_raw<'py>(
    py: Python<'py>,
    text: &str,
    finger: &str,
    columns: &Bound<'_, PyAny>,
    fit: Option<&str>,
    tension_gauge: Option<&str>,
    name: &str,
) -> PyResult<(String, String, ResidualPair<'py>)> {
    let hand = Hand::from_str(text, name).map_err(|e| hand_error(py, &e))?;
    let f = hand.finger(finger).ok_or_else(|| {
        let names: Vec<&str> = hand.fingers().iter().map(|f| f.name()).collect();
        argument_error(
            py,
            format!("finger = {finger:?}: the hand has {}", names.join(", ")),
        )
    })?;
    let mut options = IdentifyOptions::default();
    if let Some(fit) = fit {
        options.fit = fit
            .parse::<FitSet>()
            .map_err(|e| argument_error(py, format!("fit = {fit:?}: {e}")))?;
    }
    if let Some(g) = tension_gauge {
        options.tension_gauge = Some(
            g.parse()
                .map_err(|e| argument_error(py, format!("tension_gauge = {g:?}: {e}")))?,
        );
    }
    let names = LogColumns::of_finger(f);
    // Only the columns the finger needs are converted (a DataFrame's other columns may hold
    // anything).
    let mut arrays: HashMap<String, Vec<f64>> = HashMap::new();
    let wanted = std::iter::once("t_s".to_string())
        .chain(names.q.iter().cloned())
        .chain(names.f.iter().cloned())
        .chain(names.x.iter().cloned());
    for c in wanted {
        if columns.contains(&c).unwrap_or(false) {
            let v = vector(py, &columns.get_item(&c)?, &format!("log[{c:?}]"))?;
            arrays.insert(c, v);
        }
    }
    let log = Log::from_columns(|c| arrays.get(c).map(Vec::as_slice), &names)
        .map_err(|e| log_error(py, &e))?;
    let id = py
        .detach(|| identify(&hand, finger, &log, &options))
        .map_err(|e| raise(py, "IdentifyError", e.to_string(), &[]))?;
    let corrected =
        write_hand(text, name, &id).map_err(|e| raise(py, "IdentifyError", e.to_string(), &[]))?;
    let json = sinew_identify::report::to_json(&id).to_string();
    let series = |id| match excursion_residuals(&hand, finger, &log, &options, id) {
        Ok(r) => {
            let (m, rows) = (r.len(), log.len());
            out2(py, r.concat(), m, rows).map(Some)
        }
        Err(IdentifyError::GuidedResiduals { .. }) => Ok(None),
        Err(e) => Err(raise(py, "IdentifyError", e.to_string(), &[])),
    };
    let residuals = match (series(None)?, series(Some(&id))?) {
        (Some(before), Some(after)) => Some((before, after)),
        _ => None,
    };
    Ok((json, corrected, residuals))
}

/// The compiled part of `sinew.excite`: the excitation scenario's TOML text for finger
/// `finger` of the hand `text`, naming the hand file as `hand_ref`.
#[pyfunction]
#[pyo3(signature = (text, finger, hand_ref, hold_s=0.4, levels=20, range_fraction=0.7, control_rate_hz=1000.0, name="<string>"))]
#[allow(clippy::too_many_arguments)]
pub fn excite_raw(
    py: Python<'_>,
    text: &str,
    finger: &str,
    hand_ref: &str,
    hold_s: f64,
    levels: usize,
    range_fraction: f64,
    control_rate_hz: f64,
    name: &str,
) -> PyResult<String> {
    let hand = Hand::from_str(text, name).map_err(|e| hand_error(py, &e))?;
    let options = sinew_identify::ExciteOptions {
        hold_s,
        levels,
        range_fraction,
        control_rate_hz,
    };
    sinew_identify::excitation_scenario(&hand, finger, hand_ref, &options)
        .map_err(|e| argument_error(py, e))
}
