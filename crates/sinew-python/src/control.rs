//! `sinew.FingerController`, `sinew.HandController`, `sinew.Command`, `sinew.Fault`: the
//! controllers of `sinew-control` (Sec. III) with the defaults `ClosedLoop::for_hand` uses.
//! A tick's faults are values (`Command.fault`), never exceptions.

use numpy::{AllowTypeChange, PyArray1, PyArrayLike1};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use sinew_control::{
    Command, ControllerConfig, Fault, FingerController, HandController, JointSpaceGains, LawKind,
    LimitedIntegrator, Measurement, PositionIntegrator, Setpoint, TensionLaw, TorqueLaw,
    TorqueMode,
};
use sinew_core::{FixedVector, MAX_JOINTS};
use sinew_scenario::ForHand;
use sinew_scenario::{GainInputs, GainSource, default_law_from};

use crate::arrays::{out1, with_slice};
use crate::distribution::method;
use crate::errors::control_error;
use crate::hand::{FingerData, PyFinger, PyHand, finger_index};

/// The tension law called `name` (`LawKind`'s `FromStr`), or a `ControlError` listing the
/// names.
pub fn law_kind(py: Python<'_>, name: &str) -> PyResult<LawKind> {
    name.parse()
        .map_err(|e| control_error(py, format!("law={name:?}: {e}")))
}

/// The torque mode called `name` (`TorqueMode`'s `FromStr`), or a `ControlError` listing the
/// names.
pub fn torque_mode(py: Python<'_>, name: &str) -> PyResult<TorqueMode> {
    name.parse()
        .map_err(|e| control_error(py, format!("mode={name:?}: {e}")))
}

/// A per-joint gain vector for `n` joints: a single value applies to every joint.
fn per_joint(v: &[f64], n: usize) -> Vec<f64> {
    if v.len() == 1 {
        vec![v[0]; n]
    } else {
        v.to_vec()
    }
}

/// A per-joint gain from Python as the configurations hold it (inline, at most
/// [`MAX_JOINTS`] entries): a longer one is a `ControlError`, never truncated.
fn fixed(py: Python<'_>, gain: &str, v: &[f64]) -> PyResult<FixedVector> {
    if v.len() > MAX_JOINTS {
        return Err(control_error(
            py,
            format!(
                "gain `{gain}` has {} entries; a finger has at most {MAX_JOINTS} joints",
                v.len()
            ),
        ));
    }
    Ok(FixedVector::from_slice(v))
}

/// The keyword arguments that configure one finger's controller.
#[derive(Debug, Clone)]
pub struct Options {
    pub law: String,
    pub mode: String,
    pub period: f64,
    pub f_min: Option<f64>,
    pub f_max: Option<f64>,
    pub method: String,
    pub iterations: i64,
    pub stiffness: Option<Vec<f64>>,
    pub damping: Option<Vec<f64>>,
    pub table_i: bool,
    pub gains: Vec<(String, GainValue)>,
    pub taut_guard: bool,
    /// The position integrator as asked for (`position_integrator=`).
    pub position_integrator: IntegratorChoice,
    /// Whether the plant's conduits have friction (`ClosedLoop(conduit_friction=)`; true for
    /// a controller on its own): it sizes the derived position integrator.
    pub conduit_friction: bool,
}

/// What `position_integrator=` asked for: None, False, True or a dict.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum IntegratorChoice {
    /// None: the finger's derived one with derived gains, off with Table I.
    #[default]
    Default,
    /// False: off.
    Off,
    /// True, or a dict: the finger's derived one with the given rate and limit replaced.
    Derived {
        /// "rate", 1/s.
        rate: Option<f64>,
        /// "limit", rad.
        limit: Option<f64>,
    },
}

impl IntegratorChoice {
    /// The integrator for a finger with Table I's gains if `table_i`; `derived` gives the
    /// finger's derived one (`DefaultGains::position_integrator`) and is called only when the
    /// choice needs it.
    pub fn resolve(
        self,
        table_i: bool,
        derived: impl FnOnce() -> PyResult<PositionIntegrator>,
    ) -> PyResult<Option<PositionIntegrator>> {
        Ok(match self {
            IntegratorChoice::Off => None,
            IntegratorChoice::Default if table_i => None,
            IntegratorChoice::Derived {
                rate: Some(rate),
                limit: Some(limit),
            } => Some(PositionIntegrator { rate, limit }),
            IntegratorChoice::Default => Some(derived()?),
            IntegratorChoice::Derived { rate, limit } => {
                let d = derived()?;
                Some(PositionIntegrator {
                    rate: rate.unwrap_or(d.rate),
                    limit: limit.unwrap_or(d.limit),
                })
            }
        })
    }
}

/// Reads `position_integrator`: None (the default), True, False or a dict
/// {"rate": 1/s, "limit": rad}.
pub fn position_integrator_option(
    py: Python<'_>,
    v: Option<&Bound<'_, PyAny>>,
) -> PyResult<IntegratorChoice> {
    let Some(v) = v else {
        return Ok(IntegratorChoice::Default);
    };
    if v.is_none() {
        return Ok(IntegratorChoice::Default);
    }
    let bad = || {
        control_error(
            py,
            "position_integrator must be None (the default), True, False or a dict {\"rate\": 1/s, \"limit\": rad}",
        )
    };
    if let Ok(b) = v.cast::<pyo3::types::PyBool>() {
        return Ok(if b.is_true() {
            IntegratorChoice::Derived {
                rate: None,
                limit: None,
            }
        } else {
            IntegratorChoice::Off
        });
    }
    let d = v.cast::<PyDict>().map_err(|_| bad())?;
    let (mut rate, mut limit) = (None, None);
    for (k, x) in d.iter() {
        let key: String = k.extract().map_err(|_| bad())?;
        let value: f64 = x.extract().map_err(|_| {
            control_error(py, format!("position_integrator[{key:?}] must be a number"))
        })?;
        match key.as_str() {
            "rate" => rate = Some(value),
            "limit" => limit = Some(value),
            other => {
                return Err(control_error(
                    py,
                    format!(
                        "unknown position_integrator key {other:?}: use \"rate\" (1/s) and \"limit\" (rad)"
                    ),
                ));
            }
        }
    }
    Ok(IntegratorChoice::Derived { rate, limit })
}

/// A position integrator as Python sees it: `{"rate": 1/s, "limit": rad}`.
pub fn position_integrator_dict<'py>(
    py: Python<'py>,
    p: PositionIntegrator,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("rate", p.rate)?;
    d.set_item("limit", p.limit)?;
    Ok(d)
}

/// One gain override: a number, or one number per joint.
#[derive(Debug, Clone)]
pub enum GainValue {
    Scalar(f64),
    Vector(Vec<f64>),
}

impl GainValue {
    fn scalar(&self, py: Python<'_>, key: &str) -> PyResult<f64> {
        match self {
            GainValue::Scalar(x) => Ok(*x),
            GainValue::Vector(_) => Err(control_error(
                py,
                format!("gain `{key}` takes one number, not a list"),
            )),
        }
    }

    fn vector(&self, py: Python<'_>, key: &str) -> PyResult<FixedVector> {
        match self {
            GainValue::Scalar(x) => Ok(FixedVector::filled(*x, 1)),
            GainValue::Vector(v) => fixed(py, key, v),
        }
    }
}

impl Options {
    /// Default options for `law` and `mode`.
    pub fn new(law: &str, mode: &str, period: f64, method: &str) -> Self {
        Self {
            law: law.to_string(),
            mode: mode.to_string(),
            period,
            f_min: None,
            f_max: None,
            method: method.to_string(),
            iterations: 1,
            stiffness: None,
            damping: None,
            table_i: false,
            gains: Vec::new(),
            taut_guard: true,
            position_integrator: IntegratorChoice::Default,
            conduit_friction: true,
        }
    }

    /// Reads `gains` (None, "table_i", "derived" or a dict of overrides).
    pub fn set_gains(&mut self, py: Python<'_>, gains: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
        let Some(g) = gains else {
            return Ok(());
        };
        if g.is_none() {
            return Ok(());
        }
        if let Ok(s) = g.cast::<PyString>() {
            let s = s.to_str()?;
            let source: GainSource = s
                .parse()
                .map_err(|e| control_error(py, format!("gains={s:?}: {e}, or a dict of gains")))?;
            self.table_i = source == GainSource::TableI;
            return Ok(());
        }
        let d = g.cast::<PyDict>().map_err(|_| {
            control_error(
                py,
                "gains must be \"derived\", \"table_i\" or a dict {name: value}",
            )
        })?;
        for (k, v) in d.iter() {
            let key: String = k
                .extract()
                .map_err(|_| control_error(py, "gain names must be strings"))?;
            let value = if let Ok(x) = v.extract::<f64>() {
                GainValue::Scalar(x)
            } else {
                GainValue::Vector(crate::hand::vector(py, &v, &format!("gain `{key}`"))?)
            };
            self.gains.push((key, value));
        }
        Ok(())
    }

    /// Applies per-finger keyword overrides from a dict.
    pub fn update(&mut self, py: Python<'_>, d: &Bound<'_, PyDict>) -> PyResult<()> {
        for (k, v) in d.iter() {
            let key: String = k.extract()?;
            match key.as_str() {
                "law" => self.law = v.extract()?,
                "mode" => self.mode = v.extract()?,
                "period" => self.period = v.extract()?,
                "f_min" => self.f_min = v.extract()?,
                "f_max" => self.f_max = v.extract()?,
                "method" => self.method = v.extract()?,
                "iterations" => self.iterations = v.extract()?,
                "stiffness" => {
                    self.stiffness = Some(crate::hand::scalar_or_vector(py, &v, "stiffness")?)
                }
                "damping" => self.damping = Some(crate::hand::scalar_or_vector(py, &v, "damping")?),
                "gains" => self.set_gains(py, Some(&v))?,
                "taut_guard" => self.taut_guard = v.extract()?,
                "position_integrator" => {
                    self.position_integrator = position_integrator_option(py, Some(&v))?
                }
                other => {
                    return Err(control_error(
                        py,
                        format!(
                            "unknown finger option `{other}`: use law, mode, period, f_min, f_max, method, iterations, stiffness, damping, gains, taut_guard or position_integrator"
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    /// The controller configuration for finger `d`.
    pub fn config(&self, py: Python<'_>, d: &FingerData) -> PyResult<ControllerConfig> {
        Ok(self.config_and_integrator(py, d)?.0)
    }

    /// [`config`](Self::config), and the finger's derived position integrator (for
    /// `set_position_integrator(True)`; `None` when the finger's defaults cannot be derived).
    pub fn config_and_integrator(
        &self,
        py: Python<'_>,
        d: &FingerData,
    ) -> PyResult<(ControllerConfig, Option<PositionIntegrator>)> {
        let kind = law_kind(py, &self.law)?;
        let mode = torque_mode(py, &self.mode)?;
        if !(self.period.is_finite() && self.period > 0.0) {
            return Err(control_error(
                py,
                format!(
                    "period must be a positive number of seconds, not {}",
                    self.period
                ),
            ));
        }
        let bounds = crate::distribution::plausible_bounds(
            self.f_min.unwrap_or(d.bounds.f_min()),
            self.f_max.unwrap_or(d.bounds.f_max()),
        )
        .map_err(|e| control_error(py, e))?;
        d.map
            .check_bounds(&bounds)
            .map_err(|e| control_error(py, e))?;
        let method = method(py, &self.method, self.iterations)
            .map_err(|e| control_error(py, e.value(py).to_string()))?;
        let inputs = gain_inputs(d, self.period, self.conduit_friction);
        let source = if self.table_i {
            GainSource::TableI
        } else {
            GainSource::Derived
        };
        let named =
            |e: sinew_control::ControlError| control_error(py, format!("finger `{}`: {e}", d.name));
        // Derived once; its error counts only where the configuration uses it.
        let derived = inputs.derive(&d.map, bounds);
        let gains = || derived.as_ref().map_err(|e| named(e.clone()));
        let mut law = default_law_from(kind, source, &derived).map_err(named)?;
        for (key, value) in &self.gains {
            set_gain(py, &mut law, key, value)?;
        }
        let stiffness = match &self.stiffness {
            Some(k) => fixed(py, "stiffness", k)?,
            None => FixedVector::from_slice(gains()?.stiffness()),
        };
        let torque = match mode {
            TorqueMode::Torque => TorqueLaw::Torque,
            TorqueMode::Impedance => TorqueLaw::Impedance {
                stiffness,
                damping: fixed(
                    py,
                    "damping",
                    self.damping.as_deref().ok_or_else(|| {
                    control_error(
                        py,
                        format!(
                            "finger `{}`: impedance mode needs damping=[D_1, …] (N·m·s/rad per joint, or one value): sinew has no default for D",
                            d.name
                        ),
                    )
                })?,
                )?,
            },
            _ => TorqueLaw::Stiffness { stiffness },
        };
        let position = self
            .position_integrator
            .resolve(self.table_i, || Ok(gains()?.position_integrator()))?;
        let config = ControllerConfig::new(torque, law, bounds)
            .with_method(method)
            .with_period(self.period)
            .with_taut_guard(self.taut_guard)
            .with_position_integrator(position);
        let derived_integrator = derived.as_ref().ok().map(|g| g.position_integrator());
        Ok((config, derived_integrator))
    }
}

/// What the derived gains are computed from: the finger's (`FingerData::gains`) at the
/// controller's period, with conduit friction as the options say.
fn gain_inputs(d: &FingerData, period: f64, conduit_friction: bool) -> GainInputs {
    GainInputs {
        period,
        conduit_friction,
        ..d.gains.clone()
    }
}

/// Sets gain `key` of `law`.
fn set_gain(py: Python<'_>, law: &mut TensionLaw, key: &str, v: &GainValue) -> PyResult<()> {
    let kind = law.kind();
    // The names are those of the one table shared with scenario files
    // (`sinew_control::GAIN_NAMES`).
    let unknown = || {
        let mut valid: Vec<&str> = kind.gains().map(|g| g.python).collect();
        valid.dedup();
        Err(control_error(
            py,
            format!(
                "the {kind} law has no gain `{key}`: its gains are {}",
                valid.join(", ")
            ),
        ))
    };
    if kind.gain_by_python_name(key).is_none() {
        return unknown();
    }
    match law {
        TensionLaw::TendonSpace(g) => match key {
            "k_p" => g.k_p = v.scalar(py, key)?,
            "k_d" => g.k_d = v.scalar(py, key)?,
            _ => return unknown(),
        },
        TensionLaw::JointSpace(g) => match key {
            "k_p" => g.k_p = v.vector(py, key)?,
            "k_p_internal" => g.k_p_internal = v.scalar(py, key)?,
            "k_d" => g.k_d = v.scalar(py, key)?,
            "integrator_k_i" | "integrator_limit" => {
                let x = v.scalar(py, key)?;
                let i = g.integrator.get_or_insert(LimitedIntegrator {
                    k_i: 0.0,
                    limit: 0.0,
                });
                if key == "integrator_k_i" {
                    i.k_i = x;
                } else {
                    i.limit = x;
                }
            }
            _ => return unknown(),
        },
        TensionLaw::TendonPi(g) => match key {
            "k_p" => g.k_p = v.scalar(py, key)?,
            "k_i" => g.k_i = v.scalar(py, key)?,
            "k_d" => g.k_d = v.scalar(py, key)?,
            "windup" => g.windup = v.scalar(py, key)?,
            _ => return unknown(),
        },
        TensionLaw::JointPi(g) => match key {
            "k_p" => g.k_p = v.vector(py, key)?,
            "k_p_internal" => g.k_p_internal = v.scalar(py, key)?,
            "k_i" => g.k_i = v.vector(py, key)?,
            "k_i_internal" => g.k_i_internal = v.scalar(py, key)?,
            "k_d" => g.k_d = v.scalar(py, key)?,
            "windup_joint" => g.windup_joint = v.scalar(py, key)?,
            "windup_internal" => g.windup_internal = v.scalar(py, key)?,
            _ => return unknown(),
        },
        _ => return unknown(),
    }
    Ok(())
}

/// The gains of `law` as a dict.
fn gains_dict<'py>(py: Python<'py>, law: &TensionLaw, n: usize) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    // A per-joint gain given as one value applies to every joint: show it per joint.
    let per_joint = |v: &[f64]| per_joint(v, n);
    match law {
        TensionLaw::TendonSpace(g) => {
            d.set_item("k_p", g.k_p)?;
            d.set_item("k_d", g.k_d)?;
        }
        TensionLaw::JointSpace(JointSpaceGains {
            k_p,
            k_p_internal,
            k_d,
            integrator,
        }) => {
            d.set_item("k_p", per_joint(k_p))?;
            d.set_item("k_p_internal", *k_p_internal)?;
            d.set_item("k_d", *k_d)?;
            if let Some(i) = integrator {
                d.set_item("integrator_k_i", i.k_i)?;
                d.set_item("integrator_limit", i.limit)?;
            }
        }
        TensionLaw::TendonPi(g) => {
            d.set_item("k_p", g.k_p)?;
            d.set_item("k_i", g.k_i)?;
            d.set_item("k_d", g.k_d)?;
            d.set_item("windup", g.windup)?;
        }
        TensionLaw::JointPi(g) => {
            d.set_item("k_p", per_joint(&g.k_p))?;
            d.set_item("k_p_internal", g.k_p_internal)?;
            d.set_item("k_i", per_joint(&g.k_i))?;
            d.set_item("k_i_internal", g.k_i_internal)?;
            d.set_item("k_d", g.k_d)?;
            d.set_item("windup_joint", g.windup_joint)?;
            d.set_item("windup_internal", g.windup_internal)?;
        }
        _ => {}
    }
    Ok(d)
}

/// Why a tick held the actuators.
#[pyclass(module = "sinew", name = "Fault", frozen)]
#[derive(Debug, Clone, Copy)]
pub struct PyFault {
    fault: Fault,
}

#[pymethods]
impl PyFault {
    /// `wrong_size`, `non_finite`, `tension_out_of_range`, `out_of_range`, `overflow` or
    /// `other`.
    #[getter]
    fn kind(&self) -> &'static str {
        match self.fault {
            Fault::WrongSize { .. } => "wrong_size",
            Fault::NonFinite { .. } => "non_finite",
            Fault::TensionOutOfRange { .. } => "tension_out_of_range",
            Fault::OutOfRange { .. } => "out_of_range",
            Fault::Overflow => "overflow",
            Fault::Posture => "posture",
            _ => "other",
        }
    }

    /// The input it was found in, if any.
    #[getter]
    fn signal(&self) -> Option<&'static str> {
        match self.fault {
            Fault::NonFinite { signal, .. } | Fault::OutOfRange { signal, .. } => {
                Some(signal.name())
            }
            Fault::TensionOutOfRange { .. } => Some("f"),
            _ => None,
        }
    }

    /// Entry index, if any.
    #[getter]
    fn index(&self) -> Option<usize> {
        match self.fault {
            Fault::NonFinite { index, .. } | Fault::OutOfRange { index, .. } => Some(index),
            Fault::TensionOutOfRange { tendon, .. } => Some(tendon),
            _ => None,
        }
    }

    /// The offending value, if any.
    #[getter]
    fn value(&self) -> Option<f64> {
        match self.fault {
            Fault::NonFinite { value, .. }
            | Fault::OutOfRange { value, .. }
            | Fault::TensionOutOfRange { value, .. } => Some(value),
            _ => None,
        }
    }

    /// The fault's message.
    #[getter]
    fn message(&self) -> String {
        self.fault.to_string()
    }

    fn __str__(&self) -> String {
        self.fault.to_string()
    }

    fn __repr__(&self) -> String {
        format!("Fault({:?}, {:?})", self.kind(), self.fault.to_string())
    }
}

/// One tick's output for one finger.
#[pyclass(module = "sinew", name = "Command", frozen)]
#[derive(Debug, Clone, Copy)]
pub struct PyCommand {
    pub cmd: Command,
}

impl PyCommand {
    /// The fault as a Python value (None when healthy).
    pub fn fault_value(&self) -> Option<PyFault> {
        self.cmd.fault().map(|fault| PyFault { fault })
    }
}

#[pymethods]
impl PyCommand {
    /// Commanded actuator positions, m.
    #[getter]
    fn x_d<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out1(py, self.cmd.x_d())
    }
    /// Desired tensions, N.
    #[getter]
    fn f_d<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out1(py, self.cmd.f_d())
    }
    /// Desired joint torques before scaling, N·m.
    #[getter]
    fn tau_d<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out1(py, self.cmd.tau_d())
    }
    /// The law's feedback correction Δx, m.
    #[getter]
    fn correction<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out1(py, self.cmd.correction())
    }
    /// The law's error vector.
    #[getter]
    fn error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out1(py, self.cmd.error())
    }
    /// Torque scale α ∈ (0, 1].
    #[getter]
    fn alpha(&self) -> f64 {
        self.cmd.alpha()
    }
    /// Internal tension of the distribution, N.
    #[getter]
    fn t_d(&self) -> f64 {
        self.cmd.t_d()
    }
    /// The fault, or None.
    #[getter]
    fn fault(&self) -> Option<PyFault> {
        self.fault_value()
    }
    /// Ticks spent in a fault since the controller was built (`reset` keeps it).
    #[getter]
    fn fault_ticks(&self) -> u64 {
        self.cmd.fault_ticks()
    }

    fn __repr__(&self) -> String {
        format!(
            "Command(x_d={:?}, f_d={:?}, alpha={}, fault={:?})",
            self.cmd.x_d(),
            self.cmd.f_d(),
            self.cmd.alpha(),
            self.cmd.fault().map(|f| f.to_string())
        )
    }
}

type Arr<'py> = PyArrayLike1<'py, f64, AllowTypeChange>;

/// Copies `src` into `dst[..len]` after checking its length; names the argument.
fn fill(py: Python<'_>, what: &str, src: &Arr<'_>, dst: &mut [f64], len: usize) -> PyResult<()> {
    with_slice(src, |s| {
        if s.len() != len {
            return Err(control_error(
                py,
                format!("{what} has {} entries; this finger needs {len}", s.len()),
            ));
        }
        dst[..len].copy_from_slice(s);
        Ok(())
    })
}

/// Writes one finger's tick inputs into its measurement and setpoint buffers.
#[allow(clippy::too_many_arguments)]
fn load_inputs(
    py: Python<'_>,
    n: usize,
    meas: &mut Measurement,
    sp: &mut Setpoint,
    q: &Arr<'_>,
    x: &Arr<'_>,
    f: &Arr<'_>,
    x_dot: Option<&Arr<'_>>,
    q_dot: Option<&Arr<'_>>,
    q_d: Option<&Arr<'_>>,
    q_dot_d: Option<&Arr<'_>>,
    tau: Option<&Arr<'_>>,
) -> PyResult<()> {
    let m = n + 1;
    fill(py, "q", q, &mut meas.q, n)?;
    fill(py, "x", x, &mut meas.x, m)?;
    fill(py, "f", f, &mut meas.f, m)?;
    match x_dot {
        Some(a) => fill(py, "x_dot", a, &mut meas.x_dot, m)?,
        None => meas.x_dot[..m].fill(0.0),
    }
    meas.q_dot = match q_dot {
        Some(a) => {
            let mut v = [0.0; MAX_JOINTS];
            fill(py, "q_dot", a, &mut v, n)?;
            Some(v)
        }
        None => None,
    };
    for (name, a, dst) in [
        ("q_d", q_d, &mut sp.q_d),
        ("q_dot_d", q_dot_d, &mut sp.q_dot_d),
        ("tau", tau, &mut sp.tau),
    ] {
        match a {
            Some(a) => fill(py, name, a, dst, n)?,
            None => dst[..n].fill(0.0),
        }
    }
    Ok(())
}

/// A finger's controller.
#[pyclass(module = "sinew", name = "FingerController")]
#[derive(Debug, Clone)]
pub struct PyFingerController {
    ctl: FingerController,
    config: ControllerConfig,
    mode: String,
    meas: Measurement,
    sp: Setpoint,
    /// The finger's derived position integrator, for `set_position_integrator(True)` (`None`
    /// when the finger's defaults cannot be derived).
    derived_integrator: Option<PositionIntegrator>,
}

impl PyFingerController {
    fn build(py: Python<'_>, d: &FingerData, o: &Options) -> PyResult<Self> {
        let (config, derived_integrator) = o.config_and_integrator(py, d)?;
        // A finger with guide sites evaluates R(q), P⁻¹(q) at every tick's measured q.
        let ctl = match &d.routing {
            Some(routing) => FingerController::with_routing(&d.map, routing, &config),
            None => FingerController::new(&d.map, &config),
        }
        .map_err(|e| control_error(py, format!("finger `{}`: {e}", d.name)))?;
        let n = d.n();
        Ok(Self {
            ctl,
            config,
            mode: o.mode.clone(),
            meas: Measurement::zeroed(n),
            sp: Setpoint::zeroed(n),
            derived_integrator,
        })
    }
}

#[pymethods]
impl PyFingerController {
    /// The constructor (signature: `_new`'s; see `errors::construct`).
    #[new]
    #[pyo3(signature = (*args, **kwargs), text_signature = "(finger, law='joint_space', mode='stiffness', *, period=0.001, f_min=None, f_max=None, method='exact', iterations=1, stiffness=None, damping=None, gains=None, taut_guard=True, position_integrator=None)")]
    fn py_new(
        py: Python<'_>,
        args: &Bound<'_, pyo3::types::PyTuple>,
        kwargs: Option<&Bound<'_, pyo3::types::PyDict>>,
    ) -> PyResult<Py<Self>> {
        crate::errors::construct::<Self>(py, args, kwargs)
    }

    #[staticmethod]
    #[pyo3(name = "_new")]
    #[pyo3(signature = (finger, law="joint_space", mode="stiffness", *, period=1e-3, f_min=None, f_max=None, method="exact", iterations=1, stiffness=None, damping=None, gains=None, taut_guard=true, position_integrator=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        finger: &PyFinger,
        law: &str,
        mode: &str,
        period: f64,
        f_min: Option<f64>,
        f_max: Option<f64>,
        method: &str,
        iterations: i64,
        stiffness: Option<&Bound<'_, PyAny>>,
        damping: Option<&Bound<'_, PyAny>>,
        gains: Option<&Bound<'_, PyAny>>,
        taut_guard: bool,
        position_integrator: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let mut o = Options::new(law, mode, period, method);
        o.taut_guard = taut_guard;
        o.position_integrator = position_integrator_option(py, position_integrator)?;
        o.f_min = f_min;
        o.f_max = f_max;
        o.iterations = iterations;
        o.stiffness = stiffness
            .map(|s| crate::hand::scalar_or_vector(py, s, "stiffness"))
            .transpose()?;
        o.damping = damping
            .map(|s| crate::hand::scalar_or_vector(py, s, "damping"))
            .transpose()?;
        o.set_gains(py, gains)?;
        Self::build(py, &finger.data, &o)
    }

    /// The tension law's name.
    #[getter]
    fn law(&self) -> &'static str {
        self.ctl.law_name()
    }
    /// The torque law's name (mode).
    #[getter]
    fn mode(&self) -> &str {
        &self.mode
    }
    /// Number of joints n.
    #[getter]
    fn n(&self) -> usize {
        self.ctl.joints()
    }
    /// Control period, s.
    #[getter]
    fn period(&self) -> f64 {
        self.ctl.period()
    }
    /// Lower tension bound, N.
    #[getter]
    fn f_min(&self) -> f64 {
        self.ctl.distributor().bounds().f_min()
    }
    /// Upper tension bound, N.
    #[getter]
    fn f_max(&self) -> f64 {
        self.ctl.distributor().bounds().f_max()
    }
    /// Diagonal of K, N·m/rad (zeros in torque mode).
    #[getter]
    fn stiffness<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let n = self.ctl.joints();
        let k = match &self.config.torque {
            TorqueLaw::Stiffness { stiffness } | TorqueLaw::Impedance { stiffness, .. } => {
                per_joint(stiffness, n)
            }
            _ => vec![0.0; n],
        };
        out1(py, &k)
    }
    /// The tension law's gains, SI.
    #[getter]
    fn gains<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        gains_dict(py, &self.config.law, self.ctl.joints())
    }
    /// Ticks on which a fault started.
    #[getter]
    fn fault_events(&self) -> u64 {
        self.ctl.fault_events()
    }
    /// Faulty ticks in all.
    #[getter]
    fn fault_ticks(&self) -> u64 {
        self.ctl.fault_ticks()
    }
    /// The last tick's command.
    #[getter]
    fn last_command(&self) -> PyCommand {
        PyCommand {
            cmd: *self.ctl.last_command(),
        }
    }

    /// One tick; returns (command, fault or None).
    #[pyo3(signature = (q, x, f, x_dot=None, *, q_dot=None, q_d=None, q_dot_d=None, tau=None))]
    #[allow(clippy::too_many_arguments)]
    fn tick(
        &mut self,
        py: Python<'_>,
        q: Arr<'_>,
        x: Arr<'_>,
        f: Arr<'_>,
        x_dot: Option<Arr<'_>>,
        q_dot: Option<Arr<'_>>,
        q_d: Option<Arr<'_>>,
        q_dot_d: Option<Arr<'_>>,
        tau: Option<Arr<'_>>,
    ) -> PyResult<(PyCommand, Option<PyFault>)> {
        let n = self.ctl.joints();
        load_inputs(
            py,
            n,
            &mut self.meas,
            &mut self.sp,
            &q,
            &x,
            &f,
            x_dot.as_ref(),
            q_dot.as_ref(),
            q_d.as_ref(),
            q_dot_d.as_ref(),
            tau.as_ref(),
        )?;
        let cmd = PyCommand {
            cmd: *self.ctl.tick(&self.meas, &self.sp),
        };
        let fault = cmd.fault_value();
        Ok((cmd, fault))
    }

    /// Sets the diagonal of K (N·m/rad; one value or one per joint).
    fn set_stiffness(&mut self, py: Python<'_>, stiffness: Arr<'_>) -> PyResult<()> {
        let k = crate::arrays::to_vec(&stiffness);
        self.ctl
            .set_stiffness(&k)
            .map_err(|e| control_error(py, e))?;
        match &mut self.config.torque {
            // The controller accepted it: one value or one per joint (n ≤ MAX_JOINTS).
            TorqueLaw::Stiffness { stiffness } | TorqueLaw::Impedance { stiffness, .. } => {
                *stiffness = FixedVector::from_slice(&k);
            }
            _ => {}
        }
        Ok(())
    }

    /// Whether the taut guard is on (an addition to eqs. 18 and 22; docs/controllers.md).
    #[getter]
    fn taut_guard(&self) -> bool {
        self.ctl.taut_guard()
    }

    /// Turns the taut guard on or off.
    fn set_taut_guard(&mut self, on: bool) {
        self.ctl.set_taut_guard(on);
        self.config.taut_guard = on;
    }

    /// The position integrator: None (off) or {"rate": 1/s, "limit": rad}.
    #[getter]
    fn position_integrator<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        self.ctl
            .position_integrator()
            .map(|p| position_integrator_dict(py, p))
            .transpose()
    }

    /// The position integrator's state z, rad (n entries; zeros when off).
    #[getter]
    fn position_integral(&self) -> Vec<f64> {
        self.ctl.position_integral().to_vec()
    }

    /// Sets the position integrator: None or False (off), True (the finger's derived one) or
    /// {"rate": 1/s, "limit": rad} (the derived one with those replaced).
    fn set_position_integrator(
        &mut self,
        py: Python<'_>,
        integrator: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        // None turns it off here (in the constructor it means the default).
        let p = match position_integrator_option(py, integrator)? {
            IntegratorChoice::Default => None,
            choice => choice.resolve(false, || {
                self.derived_integrator.ok_or_else(|| {
                    control_error(
                        py,
                        "this finger's default position integrator cannot be derived (its default gains cannot be); give both {\"rate\", \"limit\"}",
                    )
                })
            })?,
        };
        self.ctl
            .set_position_integrator(p)
            .map_err(|e| control_error(py, e))?;
        self.config.position_integrator = p;
        Ok(())
    }

    /// Sets the law's k_d, s.
    fn set_k_d(&mut self, py: Python<'_>, k_d: f64) -> PyResult<()> {
        self.ctl.set_k_d(k_d).map_err(|e| control_error(py, e))?;
        match &mut self.config.law {
            TensionLaw::TendonSpace(g) => g.k_d = k_d,
            TensionLaw::JointSpace(g) => g.k_d = k_d,
            TensionLaw::TendonPi(g) => g.k_d = k_d,
            TensionLaw::JointPi(g) => g.k_d = k_d,
            _ => {}
        }
        Ok(())
    }

    /// Sets the tension bounds, N.
    fn set_bounds(&mut self, py: Python<'_>, f_min: f64, f_max: f64) -> PyResult<()> {
        let b = crate::distribution::plausible_bounds(f_min, f_max)
            .map_err(|e| control_error(py, e))?;
        self.ctl.set_bounds(b).map_err(|e| control_error(py, e))?;
        self.config.bounds = b;
        Ok(())
    }

    /// Clears the integrators and re-engages the PI baselines; the fault counters are kept.
    fn reset(&mut self) {
        self.ctl.reset();
    }

    fn __repr__(&self) -> String {
        format!(
            "FingerController(n={}, law={:?}, mode={:?}, period={} s)",
            self.ctl.joints(),
            self.ctl.law_name(),
            self.mode,
            self.ctl.period()
        )
    }
}

/// One controller per finger of a hand.
#[pyclass(module = "sinew", name = "HandController")]
#[derive(Debug, Clone)]
pub struct PyHandController {
    ctl: HandController,
    fingers: Vec<PyFingerController>,
    names: Vec<String>,
    meas: Vec<Measurement>,
    sp: Vec<Setpoint>,
}

#[pymethods]
impl PyHandController {
    /// The constructor (signature: `_new`'s; see `errors::construct`).
    #[new]
    #[pyo3(signature = (*args, **kwargs), text_signature = "(hand, law='joint_space', mode='stiffness', *, period=0.001, method='exact', gains=None, fingers=None)")]
    fn py_new(
        py: Python<'_>,
        args: &Bound<'_, pyo3::types::PyTuple>,
        kwargs: Option<&Bound<'_, pyo3::types::PyDict>>,
    ) -> PyResult<Py<Self>> {
        crate::errors::construct::<Self>(py, args, kwargs)
    }

    #[staticmethod]
    #[pyo3(name = "_new")]
    #[pyo3(signature = (hand, law="joint_space", mode="stiffness", *, period=1e-3, method="exact", gains=None, fingers=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        hand: &PyHand,
        law: &str,
        mode: &str,
        period: f64,
        method: &str,
        gains: Option<&Bound<'_, PyAny>>,
        fingers: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let mut base = Options::new(law, mode, period, method);
        base.set_gains(py, gains)?;
        let names: Vec<String> = hand.fingers.iter().map(|f| f.data.name.clone()).collect();
        if let Some(fs) = fingers {
            for k in fs.keys() {
                let k: String = k.extract()?;
                if !names.contains(&k) {
                    return Err(control_error(
                        py,
                        format!(
                            "fingers: no finger named {k:?}; the fingers are: {}",
                            names.join(", ")
                        ),
                    ));
                }
            }
        }
        let mut built = Vec::with_capacity(names.len());
        let mut configs = Vec::with_capacity(names.len());
        for f in &hand.fingers {
            let mut o = base.clone();
            if let Some(fs) = fingers
                && let Some(d) = fs.get_item(&f.data.name)?
            {
                let d = d.cast::<PyDict>().map_err(|_| {
                    control_error(py, format!("fingers[{:?}] must be a dict", f.data.name))
                })?;
                o.update(py, d)?;
            }
            let c = PyFingerController::build(py, &f.data, &o)?;
            configs.push(c.config.clone());
            built.push(c);
        }
        let ctl =
            HandController::for_hand(&hand.hand, &configs).map_err(|e| control_error(py, e))?;
        let meas = ctl.measurement_buffer();
        let sp = ctl.setpoint_buffer();
        Ok(Self {
            ctl,
            fingers: built,
            names,
            meas,
            sp,
        })
    }

    /// Finger names, in file order.
    #[getter]
    fn finger_names(&self) -> Vec<String> {
        self.names.clone()
    }

    fn __len__(&self) -> usize {
        self.names.len()
    }

    /// A copy of one finger's controller, with its current state.
    fn __getitem__(&self, key: &Bound<'_, PyAny>) -> PyResult<PyFingerController> {
        let names: Vec<&str> = self.names.iter().map(String::as_str).collect();
        let i = finger_index(&names, key)?;
        let mut c = self.fingers[i].clone();
        if let Some(live) = self.ctl.finger(i) {
            c.ctl = live.clone();
        }
        Ok(c)
    }

    /// One tick of every finger; one array per finger in each argument.
    #[pyo3(signature = (q, x, f, x_dot=None, *, q_d=None, tau=None))]
    #[allow(clippy::too_many_arguments)]
    fn tick(
        &mut self,
        py: Python<'_>,
        q: Vec<Arr<'_>>,
        x: Vec<Arr<'_>>,
        f: Vec<Arr<'_>>,
        x_dot: Option<Vec<Arr<'_>>>,
        q_d: Option<Vec<Arr<'_>>>,
        tau: Option<Vec<Arr<'_>>>,
    ) -> PyResult<Vec<(PyCommand, Option<PyFault>)>> {
        let k = self.names.len();
        let lists: [(&str, Option<usize>); 6] = [
            ("q", Some(q.len())),
            ("x", Some(x.len())),
            ("f", Some(f.len())),
            ("x_dot", x_dot.as_ref().map(Vec::len)),
            ("q_d", q_d.as_ref().map(Vec::len)),
            ("tau", tau.as_ref().map(Vec::len)),
        ];
        for (name, len) in lists {
            if let Some(len) = len
                && len != k
            {
                return Err(control_error(
                    py,
                    format!("{name} has {len} arrays; the hand has {k} fingers (one per finger)"),
                ));
            }
        }
        for i in 0..k {
            let n = self.meas[i].joints;
            load_inputs(
                py,
                n,
                &mut self.meas[i],
                &mut self.sp[i],
                &q[i],
                &x[i],
                &f[i],
                x_dot.as_ref().map(|v| &v[i]),
                None,
                q_d.as_ref().map(|v| &v[i]),
                None,
                tau.as_ref().map(|v| &v[i]),
            )
            .map_err(|e| control_error(py, format!("finger `{}`: {e}", self.names[i])))?;
        }
        let commands = self.ctl.tick(&self.meas, &self.sp);
        Ok(commands
            .iter()
            .map(|c| {
                let c = PyCommand { cmd: *c };
                let fault = c.fault_value();
                (c, fault)
            })
            .collect())
    }

    fn __repr__(&self) -> String {
        format!("HandController(fingers={:?})", self.names)
    }
}
