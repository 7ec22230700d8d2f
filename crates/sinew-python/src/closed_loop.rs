//! `sinew.ClosedLoop`: a simulated hand with its sensors and controllers, stepped from
//! Python (the Rust `ClosedLoop`; `tick` releases the GIL).

use std::sync::Arc;

use numpy::{AllowTypeChange, PyArray1, PyArrayLike1, PyReadonlyArray1, PyReadwriteArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sinew_scenario::run::{apply_inputs, closed_loop};
use sinew_scenario::scenario::Scenario;
use sinew_scenario::{ClosedLoop, LoopOptions};
use sinew_sim::{Integrator, PlantOptions, SensorParams, TensionGauge};

use crate::SIGNAL_CHECK;
use crate::arrays::{out1, with_slice};
use crate::control::{Options, PyCommand, law_kind};
use crate::errors::{control_error, scenario_error, simulation_error};

/// A setter's error: the mismatch itself (which finger, how many values), else the error.
fn setter_error(py: Python<'_>, e: sinew_scenario::LoopError) -> PyErr {
    match e {
        sinew_scenario::LoopError::Mismatch { what } => control_error(py, what),
        other => control_error(py, other),
    }
}
use crate::hand::{PyHand, finger_index};

/// A hand in closed loop.
#[pyclass(module = "sinew", name = "ClosedLoop")]
#[derive(Debug, Clone)]
pub struct PyClosedLoop {
    cl: ClosedLoop,
    scenario: Option<(Arc<Scenario>, usize)>,
    names: Vec<String>,
    /// Co-simulation maps (`attach`): per finger, the other engine's qpos, qvel and ctrl
    /// indices of its joints and tendons.
    coupling: Option<Coupling>,
}

/// Where each finger's joints and tendons are in another engine's arrays.
#[derive(Debug, Clone)]
struct Coupling {
    qpos: Vec<Vec<usize>>,
    qvel: Vec<Vec<usize>>,
    ctrl: Vec<Vec<usize>>,
    /// The largest index into each array, checked against the arrays' lengths per call.
    max: [usize; 3],
}

/// The coupling set by `attach`, or the error telling the caller to attach first.
fn attached<'a>(py: Python<'_>, coupling: &'a Option<Coupling>) -> PyResult<&'a Coupling> {
    coupling
        .as_ref()
        .ok_or_else(|| control_error(py, "call attach(...) first"))
}

/// Writes `qpos` and `qvel` at the attached indices into every finger's joint state (the
/// tendons and drives keep theirs), after checking that the indices fit the arrays.
fn copy_joints(
    py: Python<'_>,
    c: &Coupling,
    cl: &mut ClosedLoop,
    qpos: PyReadonlyArray1<'_, f64>,
    qvel: PyReadonlyArray1<'_, f64>,
) -> PyResult<()> {
    let qpos = qpos.as_array();
    let qvel = qvel.as_array();
    if c.max[0] >= qpos.len() || c.max[1] >= qvel.len() {
        return Err(control_error(
            py,
            format!(
                "qpos has {} and qvel {} entries, but the attached indices reach {} and {}",
                qpos.len(),
                qvel.len(),
                c.max[0],
                c.max[1]
            ),
        ));
    }
    for (i, f) in cl.sim_mut().fingers_mut().iter_mut().enumerate() {
        let mut s = *f.state();
        for (j, (&a, &b)) in c.qpos[i].iter().zip(&c.qvel[i]).enumerate() {
            s.q[j] = qpos[a];
            s.qd[j] = qvel[b];
        }
        f.set_state(s)
            .map_err(|e| simulation_error(py, format!("finger {i}: {e}")))?;
    }
    Ok(())
}

impl PyClosedLoop {
    fn of(cl: ClosedLoop, scenario: Option<(Arc<Scenario>, usize)>) -> Self {
        let names = cl.sim().names().to_vec();
        Self {
            cl,
            scenario,
            names,
            coupling: None,
        }
    }

    fn index(&self, key: &Bound<'_, PyAny>) -> PyResult<usize> {
        let names: Vec<&str> = self.names.iter().map(String::as_str).collect();
        finger_index(&names, key)
    }

    fn n(&self, i: usize) -> usize {
        self.cl.sim().fingers()[i].model().joints()
    }

    /// A finger's true tensions (not the readings) at one end of its conduits, N.
    fn true_tensions<'py>(
        &self,
        py: Python<'py>,
        finger: &Bound<'py, PyAny>,
        end: TensionGauge,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let i = self.index(finger)?;
        let o = self.cl.sim().fingers()[i].outputs();
        let t = match end {
            TensionGauge::Finger => &o.tension_finger,
            TensionGauge::Actuator => &o.tension_actuator,
        };
        Ok(out1(py, &t[..self.n(i) + 1]))
    }
}

#[pymethods]
impl PyClosedLoop {
    /// The constructor (signature: `_new`'s; see `errors::construct`).
    #[new]
    #[pyo3(signature = (*args, **kwargs), text_signature = "(hand, law='joint_space', *, control_period=0.001, dt=None, gravity=(0.0, 0.0, -9.80665), conduit_friction=True, tension_gauge=None, seed=0, fingers=None, integrator='semi_implicit')")]
    fn py_new(
        py: Python<'_>,
        args: &Bound<'_, pyo3::types::PyTuple>,
        kwargs: Option<&Bound<'_, pyo3::types::PyDict>>,
    ) -> PyResult<Py<Self>> {
        crate::errors::construct::<Self>(py, args, kwargs)
    }

    #[staticmethod]
    #[pyo3(name = "_new")]
    #[pyo3(signature = (hand, law="joint_space", *, control_period=1e-3, dt=None, gravity=(0.0, 0.0, -9.80665), conduit_friction=true, tension_gauge=None, seed=0, fingers=None, integrator="semi_implicit"))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        hand: &PyHand,
        law: &str,
        control_period: f64,
        dt: Option<f64>,
        gravity: (f64, f64, f64),
        conduit_friction: bool,
        tension_gauge: Option<&str>,
        seed: u64,
        fingers: Option<&Bound<'_, PyDict>>,
        integrator: &str,
    ) -> PyResult<Self> {
        let law_name = law;
        let law = law_kind(py, law)?;
        let gauge = tension_gauge
            .map(|name| {
                name.parse::<TensionGauge>().map_err(|e| {
                    simulation_error(
                        py,
                        format!(
                            "tension_gauge={name:?}: {e}, or None (as the hand file says, else the actuator side); actuator: between drive and conduit, finger: between conduit and finger"
                        ),
                    )
                })
            })
            .transpose()?;
        let integrator = integrator.parse::<Integrator>().map_err(|e| {
            simulation_error(
                py,
                format!("integrator={integrator:?}: {e} (implicit: stiff terms implicit, a 1 ms step by default)"),
            )
        })?;
        let plant = PlantOptions {
            gravity: crate::hand::check_gravity(py, gravity, "gravity")?,
            dt,
            conduit_friction,
            integrator,
            ..PlantOptions::default()
        };
        let options = LoopOptions {
            control_period,
            law,
            seed,
            sensors: SensorParams {
                tension_gauge: gauge,
                ..SensorParams::default()
            },
        };
        // Per-finger controller options (FingerController's keywords), else the defaults.
        let mut configs = vec![None; hand.fingers.len()];
        if let Some(fs) = fingers {
            for (key, value) in fs.iter() {
                let i = hand.index(&key).map_err(|_| {
                    control_error(
                        py,
                        format!(
                            "fingers: no finger {key}; the fingers are: {}",
                            hand.fingers
                                .iter()
                                .map(|f| f.data.name.as_str())
                                .collect::<Vec<_>>()
                                .join(", ")
                        ),
                    )
                })?;
                let d = value.cast::<PyDict>().map_err(|_| {
                    control_error(py, format!("fingers[{key}] must be a dict of options"))
                })?;
                let mut o = Options::new(law_name, "stiffness", control_period, "exact");
                o.update(py, d)?;
                // The controller runs at the loop's rate, on the loop's conduits.
                o.period = control_period;
                o.conduit_friction = conduit_friction;
                configs[i] = Some(o.config(py, &hand.fingers[i].data)?);
            }
        }
        let cl = ClosedLoop::for_hand_with(&hand.hand, &plant, &options, |i, default| {
            Ok(configs.get(i).cloned().flatten().unwrap_or(default))
        })
        .map_err(|e| simulation_error(py, e))?;
        Ok(Self::of(cl, None))
    }

    /// The closed loop of run `run` (index or label) of a scenario file, at its start.
    #[staticmethod]
    #[pyo3(signature = (path, run=None))]
    fn from_scenario(
        py: Python<'_>,
        path: std::path::PathBuf,
        run: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let scenario = py
            .detach(|| Scenario::from_file(&path))
            .map_err(|e| scenario_error(py, &e))?;
        let labels: Vec<&str> = scenario.runs().iter().map(|r| r.label.as_str()).collect();
        let index = match run {
            None => 0,
            Some(key) => finger_index(&labels, key).map_err(|_| {
                pyo3::exceptions::PyKeyError::new_err(format!(
                    "no run {key}; the runs are: {}",
                    labels.join(", ")
                ))
            })?,
        };
        let cl = closed_loop(&scenario, index).map_err(|e| simulation_error(py, e))?;
        Ok(Self::of(cl, Some((Arc::new(scenario), index))))
    }

    /// Finger names, in order.
    #[getter]
    fn finger_names(&self) -> Vec<String> {
        self.names.clone()
    }
    /// Time of the next tick, s.
    #[getter]
    fn time(&self) -> f64 {
        self.cl.time()
    }
    /// Control ticks so far.
    #[getter]
    fn ticks(&self) -> u64 {
        self.cl.ticks()
    }
    /// Control period, s.
    #[getter]
    fn control_period(&self) -> f64 {
        self.cl.control_period()
    }
    /// Physics step, s.
    #[getter]
    fn dt(&self) -> f64 {
        self.cl.sim().dt()
    }
    /// Physics steps per control tick.
    #[getter]
    fn substeps(&self) -> usize {
        self.cl.substeps()
    }

    /// The index of a finger given by index or name.
    fn finger_index(&self, key: &Bound<'_, PyAny>) -> PyResult<usize> {
        self.index(key)
    }

    /// Number of joints of a finger.
    fn joints(&self, finger: &Bound<'_, PyAny>) -> PyResult<usize> {
        Ok(self.n(self.index(finger)?))
    }

    /// Advances `ticks` control periods with the setpoints held (GIL released; the signals
    /// checked every [`SIGNAL_CHECK`] of work, so Ctrl-C raises `KeyboardInterrupt`).
    #[pyo3(signature = (ticks=1))]
    fn tick(&mut self, py: Python<'_>, ticks: u64) -> PyResult<()> {
        let mut left = ticks;
        while left > 0 {
            let cl = &mut self.cl;
            let done = py
                .detach(|| -> Result<u64, sinew_scenario::LoopError> {
                    let start = std::time::Instant::now();
                    let mut done = 0;
                    while done < left {
                        cl.tick()?;
                        done += 1;
                        if done % 16 == 0 && start.elapsed() >= SIGNAL_CHECK {
                            break;
                        }
                    }
                    Ok(done)
                })
                .map_err(|e| simulation_error(py, e))?;
            left -= done;
            if left > 0 {
                py.check_signals()?;
            }
        }
        Ok(())
    }

    /// Sets a finger's joint setpoint q_d, rad.
    fn set_position(
        &mut self,
        py: Python<'_>,
        finger: &Bound<'_, PyAny>,
        q_d: PyArrayLike1<'_, f64, AllowTypeChange>,
    ) -> PyResult<()> {
        let i = self.index(finger)?;
        with_slice(&q_d, |v| self.cl.set_position(i, v)).map_err(|e| setter_error(py, e))
    }

    /// Sets a finger's torque setpoint, N·m.
    fn set_torque(
        &mut self,
        py: Python<'_>,
        finger: &Bound<'_, PyAny>,
        tau: PyArrayLike1<'_, f64, AllowTypeChange>,
    ) -> PyResult<()> {
        let i = self.index(finger)?;
        with_slice(&tau, |v| self.cl.set_torque(i, v)).map_err(|e| setter_error(py, e))
    }

    /// An external torque on a finger's joints, N·m, held until changed.
    fn set_external_torque(
        &mut self,
        py: Python<'_>,
        finger: &Bound<'_, PyAny>,
        tau: PyArrayLike1<'_, f64, AllowTypeChange>,
    ) -> PyResult<()> {
        let i = self.index(finger)?;
        with_slice(&tau, |v| {
            self.cl.sim_mut().fingers_mut()[i].set_external_torque(v)
        })
        .map_err(|e| control_error(py, format!("finger `{}`: {e}", self.names[i])))
    }

    /// Sets every setpoint and disturbance from the scenario's waveforms at the current time.
    fn scenario_setpoints(&mut self, py: Python<'_>) -> PyResult<()> {
        let Some((scenario, index)) = &self.scenario else {
            return Err(control_error(
                py,
                "scenario_setpoints needs a loop built by ClosedLoop.from_scenario",
            ));
        };
        let t = self.cl.time();
        apply_inputs(scenario, *index, &mut self.cl, t).map_err(|e| simulation_error(py, e))
    }

    /// True joint positions, rad.
    fn q<'py>(
        &self,
        py: Python<'py>,
        finger: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let i = self.index(finger)?;
        Ok(out1(py, &self.cl.sim().fingers()[i].state().q[..self.n(i)]))
    }
    /// True joint velocities, rad/s.
    fn q_dot<'py>(
        &self,
        py: Python<'py>,
        finger: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let i = self.index(finger)?;
        Ok(out1(
            py,
            &self.cl.sim().fingers()[i].state().qd[..self.n(i)],
        ))
    }
    /// True actuator positions, m.
    fn x<'py>(
        &self,
        py: Python<'py>,
        finger: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let i = self.index(finger)?;
        Ok(out1(
            py,
            &self.cl.sim().fingers()[i].state().x[..self.n(i) + 1],
        ))
    }
    /// Tensions sensed on the last tick, N.
    fn tensions<'py>(
        &self,
        py: Python<'py>,
        finger: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let i = self.index(finger)?;
        Ok(out1(py, self.cl.measurements()[i].f()))
    }
    /// True tensions at the finger, N.
    fn finger_tensions<'py>(
        &self,
        py: Python<'py>,
        finger: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.true_tensions(py, finger, TensionGauge::Finger)
    }
    /// Where a finger's tension gauges sit, `"actuator"` or `"finger"`: the constructor's
    /// `tension_gauge`, else the hand file's, else the actuator side.
    fn tension_gauge(&self, finger: &Bound<'_, PyAny>) -> PyResult<&'static str> {
        let i = self.index(finger)?;
        Ok(self.cl.sensors()[i].gauge().name())
    }
    /// True tensions at the actuator end of the conduits, N.
    fn actuator_tensions<'py>(
        &self,
        py: Python<'py>,
        finger: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.true_tensions(py, finger, TensionGauge::Actuator)
    }
    /// Joint positions the controller read on the last tick, rad.
    fn measured_q<'py>(
        &self,
        py: Python<'py>,
        finger: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let i = self.index(finger)?;
        Ok(out1(py, self.cl.measurements()[i].q()))
    }
    /// The controller's command of the last tick.
    fn command(&self, finger: &Bound<'_, PyAny>) -> PyResult<PyCommand> {
        let i = self.index(finger)?;
        Ok(PyCommand {
            cmd: self.cl.commands()[i],
        })
    }
    /// R f of the sensed tensions, N·m.
    fn torques<'py>(
        &self,
        py: Python<'py>,
        finger: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let i = self.index(finger)?;
        let n = self.n(i);
        let mut tau = vec![0.0; n];
        self.cl.sim().fingers()[i]
            .model()
            .map()
            .apply(self.cl.measurements()[i].f(), &mut tau);
        Ok(out1(py, &tau))
    }

    /// The control half of a tick: read the sensors and tick the controllers (the commands
    /// are then held for the plant steps). For co-simulation; ``tick`` does it all.
    fn control(&mut self) {
        self.cl.control();
    }

    /// Counts one control tick done by hand (``control`` and ``substeps`` plant steps).
    fn count_tick(&mut self) {
        self.cl.count_tick();
    }

    /// Attaches another engine's state arrays for co-simulation: per finger (in order), the
    /// indices of its joints in that engine's qpos and qvel arrays and of its tendons' force
    /// inputs in its ctrl array.
    fn attach(
        &mut self,
        py: Python<'_>,
        qpos_index: Vec<Vec<usize>>,
        qvel_index: Vec<Vec<usize>>,
        ctrl_index: Vec<Vec<usize>>,
    ) -> PyResult<()> {
        let k = self.names.len();
        for (what, v, per) in [
            ("qpos_index", &qpos_index, 0),
            ("qvel_index", &qvel_index, 0),
            ("ctrl_index", &ctrl_index, 1),
        ] {
            if v.len() != k {
                return Err(control_error(
                    py,
                    format!("{what} has {} lists; the hand has {k} fingers", v.len()),
                ));
            }
            for (i, idx) in v.iter().enumerate() {
                let want = self.n(i) + per;
                if idx.len() != want {
                    return Err(control_error(
                        py,
                        format!(
                            "{what}[{i}] has {} indices; finger `{}` needs {want}",
                            idx.len(),
                            self.names[i]
                        ),
                    ));
                }
            }
        }
        let max = |v: &Vec<Vec<usize>>| v.iter().flatten().copied().max().unwrap_or(0);
        self.coupling = Some(Coupling {
            max: [max(&qpos_index), max(&qvel_index), max(&ctrl_index)],
            qpos: qpos_index,
            qvel: qvel_index,
            ctrl: ctrl_index,
        });
        Ok(())
    }

    /// Copies the joint positions and velocities of the attached engine into the plant's
    /// state (its tendons and drives keep theirs).
    fn sync_joints(
        &mut self,
        py: Python<'_>,
        qpos: PyReadonlyArray1<'_, f64>,
        qvel: PyReadonlyArray1<'_, f64>,
    ) -> PyResult<()> {
        let c = attached(py, &self.coupling)?;
        copy_joints(py, c, &mut self.cl, qpos, qvel)
    }

    /// One co-simulation plant step: ``sync_joints(qpos, qvel)``, then one step of sinew's
    /// tendons and drives with the held commands (its own joint update is overwritten by the
    /// next sync), and the tensions at the finger written into ``ctrl`` (N) for the other
    /// engine's tendon actuators to apply over its next step.
    fn substep(
        &mut self,
        py: Python<'_>,
        qpos: PyReadonlyArray1<'_, f64>,
        qvel: PyReadonlyArray1<'_, f64>,
        mut ctrl: PyReadwriteArray1<'_, f64>,
    ) -> PyResult<()> {
        // Every argument is checked before the plant moves.
        let c = attached(py, &self.coupling)?;
        let ctrl_len = ctrl.as_array().len();
        if c.max[2] >= ctrl_len {
            return Err(control_error(
                py,
                format!(
                    "ctrl has {ctrl_len} entries, but the attached indices reach {}",
                    c.max[2]
                ),
            ));
        }
        copy_joints(py, c, &mut self.cl, qpos, qvel)?;
        self.cl.step_plant().map_err(|e| simulation_error(py, e))?;
        let mut out = ctrl.as_array_mut();
        for (i, f) in self.cl.sim().fingers().iter().enumerate() {
            let t = &f.outputs().tension_finger;
            for (k, &a) in c.ctrl[i].iter().enumerate() {
                out[a] = t[k];
            }
        }
        Ok(())
    }

    fn __repr__(&self) -> String {
        format!(
            "ClosedLoop(fingers={:?}, control_period={} s, dt={} s, t={} s)",
            self.names,
            self.cl.control_period(),
            self.cl.sim().dt(),
            self.cl.time()
        )
    }
}
