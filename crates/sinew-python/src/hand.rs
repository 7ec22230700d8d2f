//! `sinew.Hand` and `sinew.Finger`: a hand file's validated fingers, their tendon maps as
//! numpy arrays (eqs. 1–3, 9, 11).

use std::sync::Arc;

use numpy::{PyArray1, PyArray2, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sinew_core::{MapReport, RoutingEval, TendonMap, TendonRouting, TensionBounds};
use sinew_urdf::Hand;

use crate::arrays::{out1, out2};
use crate::errors::{argument_error, hand_error, model_error, num, raise};

/// What a finger is, whether it came from a hand file or from a matrix.
#[derive(Debug)]
pub struct FingerData {
    pub name: String,
    pub joints: Vec<String>,
    pub tendons: Vec<String>,
    pub map: TendonMap,
    pub bounds: TensionBounds,
    /// Each tendon's `stiffness` attribute, N/m.
    pub tendon_stiffness: Vec<Option<f64>>,
    /// What the finger's derived gains come from (`GainInputs::of_finger` for a hand file's
    /// finger: the tendon attributes or their defaults, the workspace of a guided finger),
    /// for the default drive at the default period with conduit friction; a controller sets
    /// its own period and friction switch.
    pub gains: sinew_scenario::GainInputs,
    /// The file's `tension_gauge` attribute, if any.
    pub tension_gauge: Option<sinew_urdf::TensionGauge>,
    pub report: MapReport,
    /// The routing through guide sites, when a tendon has any (R then depends on q; `map` is
    /// the map at `reference_posture`).
    pub routing: Option<TendonRouting>,
    /// [lower, upper] of each joint, rad.
    pub joint_limits: Vec<[f64; 2]>,
    /// The posture of `map`, rad.
    pub reference_posture: Vec<f64>,
}

impl FingerData {
    fn from_finger(f: &sinew_urdf::Finger) -> Self {
        Self {
            name: f.name().to_string(),
            joints: f.joints().to_vec(),
            tendons: f.tendons().iter().map(|t| t.name.clone()).collect(),
            map: f.map().clone(),
            bounds: f.bounds(),
            tendon_stiffness: f.tendons().iter().map(|t| t.stiffness).collect(),
            gains: sinew_scenario::GainInputs::of_finger(
                f,
                sinew_scenario::drive_stiffness(&sinew_sim::ActuatorParams::default()),
                sinew_control::DEFAULT_PERIOD,
                true,
            ),
            tension_gauge: f.tension_gauge(),
            report: f.map().report(),
            routing: f.routing().cloned(),
            joint_limits: f.joint_limits().to_vec(),
            reference_posture: f.reference_posture().to_vec(),
        }
    }

    /// Number of joints n.
    pub fn n(&self) -> usize {
        self.map.joints()
    }

    /// `q` checked as a posture of this finger: n finite angles, rad.
    pub fn check_posture(&self, q: &[f64]) -> Result<(), String> {
        let n = self.n();
        if q.len() != n {
            return Err(format!(
                "finger `{}`: q has {} angles; the finger has {n} joints",
                self.name,
                q.len()
            ));
        }
        if let Some(i) = q.iter().position(|x| !x.is_finite()) {
            return Err(format!(
                "finger `{}`: q[{i}] = {} is not a finite angle (rad)",
                self.name, q[i]
            ));
        }
        Ok(())
    }

    /// R(q) and l(q) at a checked posture (R itself and zero lengths for constant arms).
    pub fn evaluate(&self, q: &[f64]) -> RoutingEval {
        let mut eval = RoutingEval::default();
        match &self.routing {
            Some(r) => r.evaluate(q, &mut eval),
            None => eval.radii = *self.map.radii_matrix(),
        }
        eval
    }

    /// The tendon map at a checked posture: `map` itself for constant arms, else `map`
    /// updated to R(q) in closed form (W kept if the file gives it).
    pub fn map_at(&self, q: &[f64]) -> Result<TendonMap, String> {
        let mut map = self.map.clone();
        if let Some(r) = &self.routing {
            let mut eval = RoutingEval::default();
            r.map_at(q, &mut eval, &mut map)
                .map_err(|e| format!("finger `{}` at q = {q:?} rad: {e}", self.name))?;
        }
        Ok(map)
    }
}

/// The default joint limits of a finger built from a matrix: [−π, π] per joint (as the loader
/// gives a continuous joint).
fn default_limits(n: usize) -> Vec<[f64; 2]> {
    vec![[-std::f64::consts::PI, std::f64::consts::PI]; n]
}

/// One finger: n joints, n + 1 tendons, the validated tendon map and default bounds.
#[pyclass(module = "sinew", name = "Finger", frozen)]
#[derive(Debug, Clone)]
pub struct PyFinger {
    pub data: Arc<FingerData>,
}

#[pymethods]
impl PyFinger {
    /// A finger from its tendon map R (n × (n+1), m), optional W and bounds (N).
    #[staticmethod]
    #[pyo3(signature = (R, f_min, f_max, W=None, name="finger"))]
    #[allow(non_snake_case)]
    fn from_matrix(
        py: Python<'_>,
        R: &Bound<'_, PyAny>,
        f_min: f64,
        f_max: f64,
        W: Option<&Bound<'_, PyAny>>,
        name: &str,
    ) -> PyResult<Self> {
        let rows = matrix_rows(py, R)?;
        let w: Option<Vec<f64>> = match W {
            None => None,
            Some(w) => Some(vector(py, w, "W")?),
        };
        let map = TendonMap::new(&rows, w.as_deref()).map_err(|e| model_error(py, e))?;
        let bounds =
            crate::distribution::plausible_bounds(f_min, f_max).map_err(|e| model_error(py, e))?;
        map.check_bounds(&bounds).map_err(|e| model_error(py, e))?;
        let n = map.joints();
        let report = map.report();
        Ok(Self {
            data: Arc::new(FingerData {
                name: name.to_string(),
                joints: (0..n).map(|i| format!("q{i}")).collect(),
                tendons: (0..=n).map(|k| format!("t{k}")).collect(),
                map,
                bounds,
                tendon_stiffness: vec![None; n + 1],
                // The hand file's defaults for every tendon.
                gains: sinew_scenario::GainInputs {
                    tendon_stiffness: vec![sinew_urdf::DEFAULT_TENDON_STIFFNESS; n + 1],
                    conduit_ratio: vec![sinew_urdf::conduit_ratio(None, None); n + 1],
                    conduit_friction: true,
                    drive: sinew_scenario::drive_stiffness(&sinew_sim::ActuatorParams::default()),
                    period: sinew_control::DEFAULT_PERIOD,
                    workspace: Vec::new(),
                },
                tension_gauge: None,
                report,
                routing: None,
                joint_limits: default_limits(n),
                reference_posture: vec![0.0; n],
            }),
        })
    }

    /// The finger's name.
    #[getter]
    fn name(&self) -> &str {
        &self.data.name
    }

    /// Joint names, in the order of R's rows.
    #[getter]
    fn joints(&self) -> Vec<String> {
        self.data.joints.clone()
    }

    /// Tendon names, in the order of R's columns.
    #[getter]
    fn tendons(&self) -> Vec<String> {
        self.data.tendons.clone()
    }

    /// Number of joints n.
    #[getter]
    fn n(&self) -> usize {
        self.data.n()
    }

    /// Tendon map R, shape (n, n+1), m (eq. 1).
    #[getter]
    #[allow(non_snake_case)]
    fn R<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (n, map) = (self.data.n(), &self.data.map);
        let v: Vec<f64> = (0..n).flat_map(|i| map.radii(i).to_vec()).collect();
        out2(py, v, n, n + 1)
    }

    /// Internal-tension row W, shape (n+1,).
    #[getter]
    #[allow(non_snake_case)]
    fn W<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out1(py, self.data.map.internal_row())
    }

    /// A of P⁻¹ = [A a], shape (n+1, n), 1/m (eq. 3).
    #[getter]
    #[allow(non_snake_case)]
    fn A<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (n, map) = (self.data.n(), &self.data.map);
        let v: Vec<f64> = (0..=n).flat_map(|k| map.a_row(k).to_vec()).collect();
        out2(py, v, n + 1, n)
    }

    /// a of P⁻¹ = [A a], shape (n+1,), all positive (eq. 3).
    #[getter]
    fn a<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out1(py, self.data.map.a())
    }

    /// Whether the finger is in a balanced configuration (eq. 11).
    #[getter]
    fn balanced(&self) -> bool {
        self.data.map.is_balanced()
    }

    /// max a / min a (1 when balanced, larger the more biased).
    #[getter]
    fn imbalance(&self) -> f64 {
        self.data.map.imbalance()
    }

    /// Ratio of the largest to the smallest singular value of R.
    #[getter]
    fn condition_number(&self) -> f64 {
        self.data.report.condition_number
    }

    /// Singular values of R, largest first.
    #[getter]
    fn singular_values<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out1(py, &self.data.report.singular_values)
    }

    /// Default lower tension bound, N.
    #[getter]
    fn f_min(&self) -> f64 {
        self.data.bounds.f_min()
    }

    /// Default upper tension bound, N.
    #[getter]
    fn f_max(&self) -> f64 {
        self.data.bounds.f_max()
    }

    /// (f_min, f_max), N.
    #[getter]
    fn bounds(&self) -> (f64, f64) {
        (self.data.bounds.f_min(), self.data.bounds.f_max())
    }

    /// Where the file puts the finger's tension gauges, "actuator" or "finger", or None.
    #[getter]
    fn tension_gauge(&self) -> Option<&'static str> {
        self.data.tension_gauge.map(|g| g.name())
    }

    /// Each tendon's `stiffness` attribute, N/m, or None.
    #[getter]
    fn tendon_stiffness(&self) -> Vec<Option<f64>> {
        self.data.tendon_stiffness.clone()
    }

    /// Whether the moment arms change with the posture (a tendon has guide sites).
    #[getter]
    fn posture_dependent(&self) -> bool {
        self.data.routing.is_some()
    }

    /// [lower, upper] of each joint, rad, shape (n, 2).
    #[getter]
    fn joint_limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let v: Vec<f64> = self.data.joint_limits.iter().flatten().copied().collect();
        out2(py, v, self.data.n(), 2)
    }

    /// The posture of `R`, `A`, `a` (and of a `Distributor` given no q), rad, shape (n,).
    #[getter]
    fn reference_posture<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out1(py, &self.data.reference_posture)
    }

    /// R(q), shape (n, n+1), m.
    #[allow(non_snake_case)]
    fn R_at<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = self.posture(py, q)?;
        let eval = self.data.evaluate(&q);
        let (n, m) = (self.data.n(), self.data.n() + 1);
        let v: Vec<f64> = (0..n).flat_map(|i| eval.radii[i][..m].to_vec()).collect();
        out2(py, v, n, m)
    }

    /// The site-path lengths l(q), shape (n+1,), m (0 for a tendon without sites).
    fn tendon_lengths<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = self.posture(py, q)?;
        let eval = self.data.evaluate(&q);
        Ok(out1(py, &eval.lengths[..self.data.n() + 1]))
    }

    /// P⁻¹(q) = [A a] at posture q, shape (n+1, n+1).
    #[allow(non_snake_case)]
    fn P_inv_at<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = self.posture(py, q)?;
        let map = self.data.map_at(&q).map_err(|e| model_error(py, e))?;
        let m = self.data.n() + 1;
        let mut v = Vec::with_capacity(m * m);
        for k in 0..m {
            v.extend_from_slice(map.a_row(k));
            v.push(map.a()[k]);
        }
        out2(py, v, m, m)
    }

    /// The least f_max for which every torque direction is feasible at f_min (eq. 9), N.
    fn required_f_max(&self, py: Python<'_>, f_min: f64) -> PyResult<f64> {
        if !(f_min.is_finite() && f_min >= 0.0) {
            return Err(model_error(
                py,
                format!("f_min = {f_min} N: give a finite tension of at least 0 N"),
            ));
        }
        let r = self.data.map.required_f_max(f_min);
        let max = crate::distribution::MAX_TENSION;
        if !(r.is_finite() && f_min <= max) {
            return Err(argument_error(
                py,
                format!(
                    "f_min = {} N is implausible: give a tension of at most {} N",
                    num(f_min),
                    num(max)
                ),
            ));
        }
        Ok(r)
    }

    /// (τ = R f, t = W f) for tensions f, N.
    fn apply<'py>(
        &self,
        py: Python<'py>,
        f: &Bound<'py, PyAny>,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, f64)> {
        let f = vector(py, f, "f")?;
        let m = self.data.n() + 1;
        if f.len() != m {
            return Err(argument_error(
                py,
                format!(
                    "f has {} entries, but finger `{}` has {m} tendons",
                    f.len(),
                    self.data.name
                ),
            ));
        }
        check_finite(py, &f, "f")?;
        let max = crate::distribution::MAX_TENSION;
        if let Some(i) = f.iter().position(|x| x.abs() > max) {
            return Err(argument_error(
                py,
                format!(
                    "f[{i}] = {} N is implausible: give tensions within ±{} N",
                    num(f[i]),
                    num(max)
                ),
            ));
        }
        let mut tau = vec![0.0; self.data.n()];
        let t = self.data.map.apply(&f, &mut tau);
        if !(t.is_finite() && tau.iter().all(|x| x.is_finite())) {
            return Err(argument_error(
                py,
                "f is too large: R f overflows; give plausible tensions (N)",
            ));
        }
        Ok((out1(py, &tau), t))
    }

    /// T = { R f : f_min ≤ f ≤ f_max } at posture q (default: the reference) as
    /// (normals (k, n), offsets (k,)) with T = { τ : normals · τ ≤ offsets }, N·m.
    #[pyo3(signature = (q=None))]
    fn torque_polytope<'py>(
        &self,
        py: Python<'py>,
        q: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<crate::capability::Halfspaces<'py>> {
        crate::capability::torque_polytope(py, self, q)
    }

    /// The vertices of T at q, shape (k, n), N·m (n ≤ 3).
    #[pyo3(signature = (q=None))]
    fn torque_vertices<'py>(
        &self,
        py: Python<'py>,
        q: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::capability::torque_vertices(py, self, q)
    }

    /// [lowest, highest] torque of each joint alone (the others at zero) at q, (n, 2), N·m.
    #[pyo3(signature = (q=None))]
    fn max_joint_torques<'py>(
        &self,
        py: Python<'py>,
        q: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::capability::max_torques(py, self, q)
    }

    /// The capacity margin of the required box [lo, hi] at q, N·m.
    #[pyo3(signature = (lo, hi, q=None))]
    fn capacity_margin(
        &self,
        py: Python<'_>,
        lo: &Bound<'_, PyAny>,
        hi: &Bound<'_, PyAny>,
        q: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<f64> {
        crate::capability::capacity_margin(py, self, lo, hi, q)
    }

    fn __repr__(&self) -> String {
        format!(
            "Finger({:?}, joints={:?}, tendons={:?}, f_min={} N, f_max={} N)",
            self.data.name,
            self.data.joints,
            self.data.tendons,
            self.data.bounds.f_min(),
            self.data.bounds.f_max()
        )
    }
}

impl PyFinger {
    /// A posture of this finger from Python: n finite angles (rad), else `ModelError`.
    pub fn posture(&self, py: Python<'_>, q: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
        let q = vector(py, q, "q")?;
        self.data
            .check_posture(&q)
            .map_err(|e| model_error(py, e))?;
        Ok(q)
    }
}

/// The rows of a 2-D float array-like.
fn matrix_rows(py: Python<'_>, r: &Bound<'_, PyAny>) -> PyResult<Vec<Vec<f64>>> {
    let np = py.import("numpy")?;
    let arr = np
        .call_method1("asarray", (r, "float64"))
        .map_err(|e| model_error(py, format!("R must be a 2-D array of numbers: {e}")))?;
    let arr: PyReadonlyArray2<'_, f64> = arr
        .extract()
        .map_err(|_| model_error(py, "R must be a 2-D array (n rows, n + 1 columns)"))?;
    let view = arr.as_array();
    Ok(view.rows().into_iter().map(|row| row.to_vec()).collect())
}

/// A 1-D float array-like as a vector.
pub fn vector(py: Python<'_>, v: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
    let np = py.import("numpy")?;
    let arr = np.call_method1("asarray", (v, "float64")).map_err(|e| {
        raise(
            py,
            "ArgumentTypeError",
            format!("{what} must be a 1-D array of numbers: {e}"),
            &[],
        )
    })?;
    let arr: numpy::PyReadonlyArray1<'_, f64> = arr
        .extract()
        .map_err(|_| argument_error(py, format!("{what} must be a 1-D array of numbers")))?;
    Ok(crate::arrays::to_vec(&arr))
}

/// [`vector`], or one number as a vector of one (broadcast to every joint by the caller).
pub fn scalar_or_vector(py: Python<'_>, v: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
    if let Ok(x) = v.extract::<f64>()
        && !v.is_instance_of::<pyo3::types::PyString>()
    {
        return Ok(vec![x]);
    }
    vector(py, v, what)
}

/// Every value of `v` finite, else an `ArgumentError` naming `what` and the entry.
pub fn check_finite(py: Python<'_>, v: &[f64], what: &str) -> PyResult<()> {
    match v.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(i) => Err(argument_error(
            py,
            format!("{what}[{i}] = {}: give finite numbers", num(v[i])),
        )),
    }
}

/// The largest gravity accepted (`Hand.bias`, `Hand.to_mjcf`), m/s²: a scenario's limit.
pub const MAX_GRAVITY: f64 = sinew_scenario::scenario::MAX_GRAVITY;

/// A gravity vector, m/s²: finite, magnitude at most [`MAX_GRAVITY`].
pub fn check_gravity(py: Python<'_>, g: (f64, f64, f64), what: &str) -> PyResult<[f64; 3]> {
    let v = [g.0, g.1, g.2];
    let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    if v.iter().all(|x| x.is_finite()) && norm <= MAX_GRAVITY {
        Ok(v)
    } else {
        Err(argument_error(
            py,
            format!(
                "{what} = ({}, {}, {}) m/s²: give finite components with a magnitude of at most \
                 {MAX_GRAVITY} m/s² (about 100 g)",
                num(v[0]),
                num(v[1]),
                num(v[2])
            ),
        ))
    }
}

/// A hand file: its fingers by name.
#[pyclass(module = "sinew", name = "Hand", frozen)]
#[derive(Debug, Clone)]
pub struct PyHand {
    pub hand: Arc<Hand>,
    pub fingers: Vec<PyFinger>,
}

impl PyHand {
    fn new(hand: Hand) -> Self {
        let fingers = hand
            .fingers()
            .iter()
            .map(|f| PyFinger {
                data: Arc::new(FingerData::from_finger(f)),
            })
            .collect();
        Self {
            hand: Arc::new(hand),
            fingers,
        }
    }

    /// The chain of finger `key` and `q` checked against it.
    fn chain_at(
        &self,
        py: Python<'_>,
        key: &Bound<'_, PyAny>,
        q: &Bound<'_, PyAny>,
    ) -> PyResult<(sinew_sim::FingerChain, usize, Vec<f64>)> {
        let i = self.index(key)?;
        let finger = &self.hand.fingers()[i];
        let chain = sinew_sim::FingerChain::from_finger(&self.hand, finger)
            .map_err(|e| model_error(py, format!("finger `{}`: {e}", finger.name())))?;
        let n = chain.joints();
        let q = vector(py, q, "q")?;
        if q.len() != n || q.iter().any(|x| !x.is_finite()) {
            return Err(argument_error(
                py,
                format!(
                    "q must hold {n} finite joint angles (rad) for finger `{}`, got {:?}",
                    finger.name(),
                    q
                ),
            ));
        }
        Ok((chain, n, q))
    }

    /// The index of the finger `key` (index or name).
    pub fn index(&self, key: &Bound<'_, PyAny>) -> PyResult<usize> {
        finger_index(
            &self
                .fingers
                .iter()
                .map(|f| f.data.name.as_str())
                .collect::<Vec<_>>(),
            key,
        )
    }
}

/// Resolves a finger key (an int, negative from the end, or a name) against `names`.
pub fn finger_index(names: &[&str], key: &Bound<'_, PyAny>) -> PyResult<usize> {
    if let Ok(i) = key.extract::<i64>() {
        let len = names.len() as i64;
        let j = if i < 0 { i + len } else { i };
        if (0..len).contains(&j) {
            return Ok(j as usize);
        }
        return Err(raise(
            key.py(),
            "ArgumentIndexError",
            format!("finger index {i} is out of range: the hand has {len} fingers"),
            &[],
        ));
    }
    if let Ok(name) = key.extract::<String>() {
        return names.iter().position(|n| *n == name).ok_or_else(|| {
            raise(
                key.py(),
                "ArgumentKeyError",
                format!(
                    "no finger named {name:?}; the fingers are: {}",
                    names.join(", ")
                ),
                &[],
            )
        });
    }
    Err(raise(
        key.py(),
        "ArgumentTypeError",
        format!(
            "a finger is given by index (int) or name (str), not {}",
            key.get_type().name()?
        ),
        &[],
    ))
}

#[pymethods]
impl PyHand {
    /// Loads and validates a hand file. Raises `HandError` with `.problems`.
    #[staticmethod]
    fn load(py: Python<'_>, path: std::path::PathBuf) -> PyResult<Self> {
        let hand = py
            .detach(|| Hand::from_file(&path))
            .map_err(|e| hand_error(py, &e))?;
        Ok(Self::new(hand))
    }

    /// Loads a hand from URDF text; `name` is the file name used in problems.
    #[staticmethod]
    #[pyo3(signature = (text, name="<string>"))]
    fn from_string(py: Python<'_>, text: &str, name: &str) -> PyResult<Self> {
        if let Some(c) = name.chars().find(|c| c.is_control()) {
            return Err(argument_error(
                py,
                format!("name = {name:?}: a file name without control characters (found {c:?})"),
            ));
        }
        let hand = Hand::from_str(text, name).map_err(|e| hand_error(py, &e))?;
        Ok(Self::new(hand))
    }

    /// The hand's (robot's) name.
    #[getter]
    fn name(&self) -> &str {
        self.hand.name()
    }

    /// The file or source name given.
    #[getter]
    fn source(&self) -> &str {
        self.hand.source()
    }

    /// Finger names, in file order.
    #[getter]
    fn finger_names(&self) -> Vec<String> {
        self.fingers.iter().map(|f| f.data.name.clone()).collect()
    }

    /// Fingers by name, in file order.
    #[getter]
    fn fingers<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for f in &self.fingers {
            d.set_item(&f.data.name, f.clone())?;
        }
        Ok(d)
    }

    fn __getitem__(&self, key: &Bound<'_, PyAny>) -> PyResult<PyFinger> {
        Ok(self.fingers[self.index(key)?].clone())
    }

    fn __len__(&self) -> usize {
        self.fingers.len()
    }

    fn __contains__(&self, name: &str) -> bool {
        self.fingers.iter().any(|f| f.data.name == name)
    }

    fn __iter__(slf: PyRef<'_, Self>) -> PyResult<Bound<'_, PyAny>> {
        let py = slf.py();
        let list = pyo3::types::PyList::new(py, slf.fingers.clone())?;
        list.into_any().try_iter().map(Bound::into_any)
    }

    /// The joint-space mass matrix M(q) of a finger's chain (actuated joints, in the order of
    /// R's rows; mimic joints and locked branches folded in), kg·m², shape (n, n).
    fn mass_matrix<'py>(
        &self,
        py: Python<'py>,
        finger: &Bound<'py, PyAny>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (chain, n, q) = self.chain_at(py, finger, q)?;
        let mut kin = sinew_sim::Kinematics::new();
        kin.update(&chain, &q, &vec![0.0; n]);
        let mut m = [[0.0; sinew_sim::MAX_ACTUATED]; sinew_sim::MAX_ACTUATED];
        kin.mass_matrix(&chain, &mut m);
        let v: Vec<f64> = (0..n).flat_map(|i| m[i][..n].to_vec()).collect();
        out2(py, v, n, n)
    }

    /// The bias torques h(q, q̇) = C(q, q̇) q̇ + g(q) of a finger's chain, N·m (n,), with
    /// `gravity` the gravity acceleration in the hand's base frame, m/s² (default standard
    /// gravity along −z, as `ClosedLoop` and the Rust `PlantOptions::default()`).
    #[pyo3(signature = (finger, q, q_dot=None, gravity=(0.0, 0.0, -9.80665)))]
    fn bias<'py>(
        &self,
        py: Python<'py>,
        finger: &Bound<'py, PyAny>,
        q: &Bound<'py, PyAny>,
        q_dot: Option<&Bound<'py, PyAny>>,
        gravity: (f64, f64, f64),
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (chain, n, q) = self.chain_at(py, finger, q)?;
        let qd = match q_dot {
            Some(v) => vector(py, v, "q_dot")?,
            None => vec![0.0; n],
        };
        if qd.len() != n {
            return Err(argument_error(
                py,
                format!("q_dot has {} entries; the finger has {n} joints", qd.len()),
            ));
        }
        check_finite(py, &qd, "q_dot")?;
        let gravity = check_gravity(py, gravity, "gravity")?;
        let mut kin = sinew_sim::Kinematics::new();
        kin.update(&chain, &q, &qd);
        let mut h = [0.0; sinew_sim::MAX_ACTUATED];
        // The chain's base frame is the finger's; rotate the hand-frame gravity into it.
        let g = chain.base_pose().rotation.inverse()
            * sinew_sim::nalgebra::Vector3::new(gravity[0], gravity[1], gravity[2]);
        kin.bias(&chain, &g, &mut h);
        if !h[..n].iter().all(|x| x.is_finite()) {
            return Err(argument_error(
                py,
                format!(
                    "q_dot = {qd:?} rad/s: too fast, the bias torques overflow; give plausible \
                     joint rates"
                ),
            ));
        }
        Ok(out1(py, &h[..n]))
    }

    /// The hand as an MJCF model for MuJoCo (`sinew_mjcf`; docs/mujoco.md): bodies, joints,
    /// inertials, mimic equalities, one `<fixed>` tendon per sinew tendon (coef = R's column,
    /// so `ten_length` = Rᵀ q) — a `<spatial>` tendon through `<site>`s for a tendon with guide
    /// sites (`ten_length` = l(q), actuator gear −1) — and one pull-only actuator per tendon
    /// (force in [0, f_max], `qfrc_actuator` = R(q) f). `None` takes the library default.
    #[pyo3(signature = (
        actuator="ideal",
        *,
        timestep=None,
        integrator=None,
        gravity=None,
        collision=None,
        visuals=true,
        passive_joints=None,
        tendon_stiffness=None,
        tendon_damping=None,
        solref=None,
    ))]
    #[allow(clippy::too_many_arguments)] // keyword arguments of one Python method
    fn to_mjcf(
        &self,
        py: Python<'_>,
        actuator: &str,
        timestep: Option<f64>,
        integrator: Option<&str>,
        gravity: Option<(f64, f64, f64)>,
        collision: Option<&str>,
        visuals: bool,
        passive_joints: Option<&str>,
        tendon_stiffness: Option<f64>,
        tendon_damping: Option<f64>,
        solref: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<String> {
        use sinew_mjcf::{ActuatorKind, ExportError, ExportOptions, Solref};
        let bad = |e: ExportError| match e {
            ExportError::BadOption { .. } => argument_error(py, format!("to_mjcf: {e}")),
            other => model_error(py, format!("hand `{}`: {other}", self.hand.name())),
        };
        let mut o = ExportOptions::default();
        o.actuator = actuator.parse().map_err(bad)?;
        match &mut o.actuator {
            ActuatorKind::Elastic {
                default_stiffness,
                default_damping,
            } => {
                *default_stiffness = tendon_stiffness.unwrap_or(*default_stiffness);
                *default_damping = tendon_damping.unwrap_or(*default_damping);
            }
            _ => {
                if tendon_stiffness.is_some() || tendon_damping.is_some() {
                    return Err(argument_error(
                        py,
                        "to_mjcf: tendon_stiffness and tendon_damping apply to \
                         actuator=\"elastic\" only",
                    ));
                }
            }
        }
        if let Some(t) = timestep {
            o.timestep = t;
        }
        if let Some(i) = integrator {
            o.integrator = i.parse().map_err(bad)?;
        }
        if let Some(g) = gravity {
            o.gravity = check_gravity(py, g, "gravity")?;
        }
        if let Some(c) = collision {
            o.missing_collision = c.parse().map_err(bad)?;
        }
        o.visuals = visuals;
        if let Some(p) = passive_joints {
            o.passive_joints = p.parse().map_err(bad)?;
        }
        if let Some(s) = solref {
            o.solref = if let Ok(name) = s.extract::<String>() {
                match name.as_str() {
                    "stiff" => Solref::Stiff,
                    "mujoco" => Solref::MujocoDefault,
                    _ => {
                        return Err(argument_error(
                            py,
                            format!(
                                "to_mjcf: solref = {name:?} is invalid: expected \"stiff\", \
                             \"mujoco\" or (time constant, damping ratio)"
                            ),
                        ));
                    }
                }
            } else {
                let (t, r) = s.extract::<(f64, f64)>().map_err(|_| {
                    argument_error(
                        py,
                        "to_mjcf: solref must be \"stiff\", \"mujoco\" or a pair \
                         (time constant s, damping ratio)",
                    )
                })?;
                Solref::Given([t, r])
            };
        }
        sinew_mjcf::export(&self.hand, &o).map_err(bad)
    }

    fn __repr__(&self) -> String {
        format!(
            "Hand({:?}, fingers={:?})",
            self.hand.name(),
            self.finger_names()
        )
    }
}
