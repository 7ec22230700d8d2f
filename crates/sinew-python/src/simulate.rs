//! `sinew.simulate` (through `simulate_raw`): every run of a scenario file, as
//! `sinew simulate` runs it; the summary as JSON text and the traces as numpy arrays.

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use sinew_scenario::report::{self, OutputUnits};
use sinew_scenario::run::{FingerTrace, RunTrace, run};
use sinew_scenario::scenario::{Mode, Scenario};

use crate::errors::{scenario_error, simulation_error};

/// A (samples, width) array of `get(sample)[..width] * scale`.
fn column<'py>(
    py: Python<'py>,
    trace: &FingerTrace,
    width: usize,
    scale: f64,
    get: impl Fn(&sinew_scenario::run::Sample) -> &[f64],
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let rows = trace.samples.len();
    let mut v = Vec::with_capacity(rows * width);
    for s in &trace.samples {
        v.extend(get(s)[..width].iter().map(|x| x * scale));
    }
    crate::arrays::out2(py, v, rows, width)
}

/// One finger's trace as a dict of the `sinew.Trace` fields.
fn trace_dict<'py>(
    py: Python<'py>,
    trace: &FingerTrace,
    units: OutputUnits,
) -> PyResult<Bound<'py, PyDict>> {
    let (fk, _) = units.force();
    let (tk, _) = units.torque();
    let (lk, _) = units.length();
    let (n, m) = (trace.joints.len(), trace.tendons.len());
    let d = PyDict::new(py);
    d.set_item("name", &trace.name)?;
    d.set_item("joints", trace.joints.clone())?;
    d.set_item("tendons", trace.tendons.clone())?;
    d.set_item(
        "mode",
        match trace.mode {
            Mode::Stiffness => "stiffness",
            Mode::Torque => "torque",
        },
    )?;
    d.set_item("tension_gauge", trace.tension_gauge.name())?;
    let integrator = trace
        .position_integrator
        .map(|p| crate::control::position_integrator_dict(py, p))
        .transpose()?;
    d.set_item("position_integrator", integrator)?;
    d.set_item("f_min", trace.f_min * fk)?;
    d.set_item("f_max", trace.f_max * fk)?;
    let t: Vec<f64> = trace.samples.iter().map(|s| s.t).collect();
    d.set_item("t", PyArray1::from_vec(py, t))?;
    d.set_item("q", column(py, trace, n, 1.0, |s| &s.q)?)?;
    d.set_item("q_d", column(py, trace, n, 1.0, |s| &s.q_d)?)?;
    d.set_item("tau", column(py, trace, n, tk, |s| &s.tau)?)?;
    d.set_item("tau_d", column(py, trace, n, tk, |s| &s.tau_d)?)?;
    d.set_item("tau_ref", column(py, trace, n, tk, |s| &s.tau_ref)?)?;
    d.set_item("f", column(py, trace, m, fk, |s| &s.f)?)?;
    d.set_item("f_finger", column(py, trace, m, fk, |s| &s.f_finger)?)?;
    d.set_item("f_d", column(py, trace, m, fk, |s| &s.f_d)?)?;
    d.set_item("x", column(py, trace, m, lk, |s| &s.x)?)?;
    d.set_item("x_d", column(py, trace, m, lk, |s| &s.x_d)?)?;
    let alpha: Vec<f64> = trace.samples.iter().map(|s| s.alpha).collect();
    d.set_item("alpha", PyArray1::from_vec(py, alpha))?;
    let fault: Vec<bool> = trace.samples.iter().map(|s| s.fault).collect();
    d.set_item("fault", PyArray1::from_vec(py, fault))?;
    Ok(d)
}

/// The payload of the unwind that stops a run on a signal (`run` has no way to stop early
/// but its progress callback).
struct Interrupted;

/// Every run of `scenario`, GIL released; the signals checked from the runs' progress
/// callback (1 % of a run) at most every [`crate::SIGNAL_CHECK`]: Ctrl-C stops the run and
/// raises `KeyboardInterrupt`.
fn run_all(py: Python<'_>, scenario: &Scenario) -> PyResult<Vec<RunTrace>> {
    let mut signal: Option<PyErr> = None;
    let outcome = py.detach(|| {
        let mut last = std::time::Instant::now();
        let mut progress = |_: f64| {
            if last.elapsed() < crate::SIGNAL_CHECK {
                return;
            }
            last = std::time::Instant::now();
            if let Err(e) = Python::attach(|py| py.check_signals()) {
                signal = Some(e);
                // Not a panic: no hook, no message; caught below.
                std::panic::resume_unwind(Box::new(Interrupted));
            }
        };
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            (0..scenario.runs().len())
                .map(|i| run(scenario, i, &mut progress))
                .collect::<Result<Vec<_>, _>>()
        }))
    });
    match outcome {
        Ok(runs) => runs.map_err(|e| simulation_error(py, e)),
        Err(payload) if payload.is::<Interrupted>() => {
            Err(signal
                .unwrap_or_else(|| pyo3::exceptions::PyKeyboardInterrupt::new_err("interrupted")))
        }
        Err(payload) => std::panic::resume_unwind(payload),
    }
}

/// Runs a scenario file; see `sinew.simulate`.
#[pyfunction]
#[pyo3(signature = (path, duration=None, units="si", out_dir=None))]
pub fn simulate_raw<'py>(
    py: Python<'py>,
    path: std::path::PathBuf,
    duration: Option<f64>,
    units: &str,
    out_dir: Option<std::path::PathBuf>,
) -> PyResult<(String, Bound<'py, PyList>, Vec<String>)> {
    let units = match units {
        "si" => OutputUnits::Si,
        "imperial" => OutputUnits::Imperial,
        other => {
            return Err(crate::errors::argument_error(
                py,
                format!("units={other:?}: use \"si\" or \"imperial\""),
            ));
        }
    };
    let mut scenario = py
        .detach(|| Scenario::from_file(&path))
        .map_err(|e| scenario_error(py, &e))?;
    if let Some(d) = duration {
        scenario
            .set_duration(d)
            .map_err(|e| scenario_error(py, &e))?;
    }
    let runs = run_all(py, &scenario)?;
    let mut warnings = scenario.warnings().to_vec();
    warnings.extend(report::fault_report(&runs).map_err(|e| simulation_error(py, e))?);
    if let Some(dir) = out_dir {
        py.detach(|| report::write_outputs_in(&dir, scenario.name(), &runs, units))
            .map_err(|e| simulation_error(py, format!("writing outputs: {e}")))?;
    }
    let summary = report::summary_in(scenario.name(), &runs, units);
    let list = PyList::empty(py);
    for r in &runs {
        let d = PyDict::new(py);
        d.set_item("label", &r.label)?;
        d.set_item("controller", r.controller)?;
        d.set_item("conduit_friction", r.conduit_friction)?;
        d.set_item("tension_gauge", r.tension_gauge.map(|g| g.name()))?;
        d.set_item("taut_guard", r.taut_guard)?;
        let fingers = PyList::empty(py);
        for t in &r.fingers {
            fingers.append(trace_dict(py, t, units)?)?;
        }
        d.set_item("fingers", fingers)?;
        list.append(d)?;
    }
    Ok((summary.to_string(), list, warnings))
}
