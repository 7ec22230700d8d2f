//! Scenario files (TOML): which hand, fingers, controllers, setpoints and disturbances to
//! simulate. The format, its keys and its errors are in `docs/scenarios.md`; `hands/robonaut2/scenarios/` for
//! examples.
//!
//! Parsing is two-stage: serde reads the file into raw tables (unknown keys are errors that
//! name the key), then [`Scenario::from_str`] validates every value against the hand and
//! names the offending key in the error (`runs[1].gains.k_d_s`, `fingers[0].setpoints[2]`).

use std::path::{Path, PathBuf};

use serde::Deserialize;
use sinew_control::{
    ControllerConfig, JointPiGains, JointSpaceGains, LawKind, LimitedIntegrator,
    PositionIntegrator, TendonPiGains, TendonSpaceGains, TensionLaw, TorqueLaw, TorqueMode,
};
use sinew_core::units::{degrees_to_radians, inch_lbf_to_newton_metres};
use sinew_core::{FixedVector, Method, TensionBounds};
use sinew_sim::{Integrator, TensionGauge};
use sinew_urdf::Hand;

use crate::closed_loop::{GainInputs, GainSource};

/// Why a scenario was rejected. Every variant names the key.
///
/// [`ScenarioError::key`] gives the key path where there is one.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("{path}: cannot read the scenario: {source}")]
    Io {
        /// The scenario path.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The TOML is malformed or has an unknown or mistyped key (the message names it).
    #[error("{path}: {message}")]
    Syntax {
        /// The scenario path.
        path: String,
        /// The key path the reader stopped at (`fingers[0].mode`), when it names one.
        key: Option<String>,
        /// The TOML parser's message, with line, column and key.
        message: String,
    },
    /// A value is invalid.
    #[error("{path}: key `{key}`: {message}")]
    Invalid {
        /// The scenario path.
        path: String,
        /// The key, e.g. `runs[0].gains.k_p_m_per_n`.
        key: String,
        /// What is wrong and what would be right.
        message: String,
    },
    /// The hand file named by `hand` failed to load.
    #[error("{path}: key `hand`: the hand file failed to load:\n{source}")]
    Hand {
        /// The scenario path.
        path: String,
        /// The loader's errors.
        source: sinew_urdf::HandError,
    },
}

impl ScenarioError {
    /// The key path of the offending value (`runs[0].gains.k_p_m_per_n`, `hand`), if the
    /// error has one.
    pub fn key(&self) -> Option<&str> {
        match self {
            ScenarioError::Syntax { key, .. } => key.as_deref(),
            ScenarioError::Invalid { key, .. } => Some(key),
            ScenarioError::Hand { .. } => Some("hand"),
            ScenarioError::Io { .. } => None,
        }
    }
}

// ---------------------------------------------------------------------------------------
// Raw file layout (serde).

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScenario {
    name: Option<String>,
    description: Option<String>,
    hand: String,
    duration_s: f64,
    physics_rate_hz: Option<f64>,
    control_rate_hz: Option<f64>,
    seed: Option<u64>,
    gravity_m_s2: Option<[f64; 3]>,
    gain_defaults: Option<GainSource>,
    #[serde(default)]
    plant: RawPlant,
    fingers: Vec<RawFinger>,
    runs: Vec<RawRun>,
    #[serde(default)]
    disturbances: Vec<RawDisturbance>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPlant {
    conduit_friction: Option<bool>,
    tension_gauge: Option<String>,
    tension_noise_n: Option<f64>,
    tension_bias_n: Option<f64>,
    tension_quantum_n: Option<f64>,
    position_noise_m: Option<f64>,
    joint_noise_rad: Option<f64>,
    actuator_mass_kg: Option<f64>,
    actuator_bandwidth_hz: Option<f64>,
    actuator_integral_hz: Option<f64>,
    integrator: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFinger {
    name: String,
    /// A [`TorqueMode`] name.
    mode: String,
    stiffness_nm_per_rad: Option<Vec<f64>>,
    damping_nms_per_rad: Option<Vec<f64>>,
    f_min_n: Option<f64>,
    f_max_n: Option<f64>,
    f_min_steps_n: Option<Vec<[f64; 2]>>,
    method: Option<String>,
    initial_q_rad: Option<Vec<f64>>,
    #[serde(default)]
    obstacles: Vec<RawObstacle>,
    #[serde(default)]
    setpoints: Vec<RawSetpoint>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawObstacle {
    joint: String,
    position_rad: f64,
    #[serde(default)]
    side: Side,
}

/// Which side of an obstacle is blocked.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
enum Side {
    /// The joint cannot exceed the position.
    #[default]
    Above,
    /// The joint cannot go under it.
    Below,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSetpoint {
    joint: String,
    unit: Option<String>,
    steps: Option<Vec<[f64; 2]>>,
    ramp: Option<RawRamp>,
    triangle: Option<RawTriangle>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRamp {
    start_s: f64,
    end_s: f64,
    from: f64,
    to: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTriangle {
    start_s: f64,
    peak_s: f64,
    end_s: f64,
    peak: f64,
    base: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawDisturbance {
    finger: String,
    joint: String,
    start_s: f64,
    end_s: f64,
    torque_nm: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRun {
    controller: String,
    label: Option<String>,
    gain_defaults: Option<GainSource>,
    conduit_friction: Option<bool>,
    tension_gauge: Option<String>,
    taut_guard: Option<bool>,
    position_integrator: Option<RawPositionIntegrator>,
    #[serde(default)]
    gains: RawGains,
}

/// `position_integrator = true | false | { rate_per_s, limit_rad }`.
#[derive(Debug, Deserialize)]
#[serde(
    untagged,
    expecting = "true, false or a table { rate_per_s = …, limit_rad = … }"
)]
enum RawPositionIntegrator {
    Switch(bool),
    Gains(RawPositionGains),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPositionGains {
    rate_per_s: f64,
    limit_rad: f64,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawGains {
    k_p_m_per_n: Option<f64>,
    k_d_s: Option<f64>,
    k_p_rad_per_nm: Option<Vec<f64>>,
    k_p_internal_m_per_n: Option<f64>,
    k_i_m_per_n_s: Option<f64>,
    k_i_rad_per_nm_s: Option<Vec<f64>>,
    k_i_internal_m_per_n_s: Option<f64>,
    windup_m: Option<f64>,
    windup_rad: Option<f64>,
    windup_internal_m: Option<f64>,
    integrator_k_i_per_s: Option<f64>,
    integrator_limit_nm: Option<f64>,
}

/// A number for a message: plain when moderate, else in scientific notation with 4 digits.
fn short(v: f64) -> String {
    if v != 0.0 && !(1e-3..1e6).contains(&v.abs()) {
        format!("{v:.3e}")
    } else {
        format!("{}", (v * 1e4).round() / 1e4)
    }
}

/// Largest gravity magnitude a scenario may give, m/s² (about 100 g).
pub const MAX_GRAVITY: f64 = 1000.0;

/// The plausible range of `plant.actuator_mass_kg`, kg (the default drive reflects 0.5 kg).
/// Beyond it k_p = m_a ω_a² is absurd or overflows (a mass of 1e308 kg once hung the step
/// bound's eigenvalue iteration).
pub const ACTUATOR_MASS_RANGE_KG: [f64; 2] = [1e-4, 1e3];

/// The plausible range of `plant.actuator_bandwidth_hz`, Hz (the default is 40 Hz).
pub const ACTUATOR_BANDWIDTH_RANGE_HZ: [f64; 2] = [0.01, 1e4];

/// Most physics steps one run may take, summed over its fingers (duration × physics rate ×
/// fingers; 10 kHz where `physics_rate_hz` is not given). About a minute at
/// [`SECONDS_PER_PHYSICS_STEP`]; checked when the scenario is read.
pub const MAX_PHYSICS_STEPS: f64 = 1e8;

/// Rough wall time of one finger's physics step in a run, s (measured on the development
/// machine with `sinew simulate`, release build); for [`Scenario::work_estimate`].
pub const SECONDS_PER_PHYSICS_STEP: f64 = 0.5e-6;

/// Rough wall time of one finger's control tick in a run, with its recording and outputs, s
/// (measured as [`SECONDS_PER_PHYSICS_STEP`]).
pub const SECONDS_PER_CONTROL_TICK: f64 = 8e-6;

/// How much work the runs of a scenario are, from the counts known when it is read.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorkEstimate {
    /// Control ticks per run and finger.
    pub control_ticks: f64,
    /// Physics steps per run, summed over the fingers (at 10 kHz where the file gives no
    /// `physics_rate_hz`: the automatic rate is at least that).
    pub physics_steps: f64,
    /// Runs.
    pub runs: usize,
    /// Rough wall time of all runs, s ([`SECONDS_PER_PHYSICS_STEP`],
    /// [`SECONDS_PER_CONTROL_TICK`]).
    pub seconds: f64,
}

/// Most memory one run's recorded trace may take, bytes (2 GiB: about 4 · 10⁶ control ticks of
/// one finger, over an hour at 1 kHz). Checked when the scenario is read.
pub const MAX_TRACE_BYTES: u64 = 2 << 30;

// ---------------------------------------------------------------------------------------
// Validated scenario.

/// What a finger's setpoints command. Read from `mode`, a [`TorqueMode`] name
/// (`"stiffness"`, `"impedance"` or `"torque"`; `"impedance"` is `"stiffness"` with
/// `damping_nms_per_rad`, which it requires).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Joint positions q_d through the stiffness law (eq. 13).
    Stiffness,
    /// Joint torques τ_d directly (Sec. IV-C).
    Torque,
}

/// A setpoint waveform of one joint, in SI (rad in stiffness mode, N·m in torque mode).
#[derive(Debug, Clone, PartialEq)]
pub enum Waveform {
    /// Piecewise constant: `(t, value)` pairs sorted by time; the value holds from t on
    /// (0 before the first).
    Steps(Vec<(f64, f64)>),
    /// Linear from `from` at `start_s` to `to` at `end_s`, constant outside.
    Ramp {
        /// Start time, s.
        start_s: f64,
        /// End time, s.
        end_s: f64,
        /// Value before and at the start.
        from: f64,
        /// Value at and after the end.
        to: f64,
    },
    /// `base` → `peak` → `base`, linear, between `start_s`, `peak_s` and `end_s`.
    Triangle {
        /// Start, s.
        start_s: f64,
        /// Time of the peak, s.
        peak_s: f64,
        /// End, s.
        end_s: f64,
        /// Peak value.
        peak: f64,
        /// Value outside the triangle.
        base: f64,
    },
}

impl Waveform {
    /// The value at time `t`.
    pub fn at(&self, t: f64) -> f64 {
        match self {
            Waveform::Steps(steps) => steps
                .iter()
                .take_while(|(ts, _)| *ts <= t)
                .last()
                .map_or(0.0, |s| s.1),
            Waveform::Ramp {
                start_s,
                end_s,
                from,
                to,
            } => {
                if t <= *start_s {
                    *from
                } else if t >= *end_s {
                    *to
                } else {
                    from + (to - from) * (t - start_s) / (end_s - start_s)
                }
            }
            Waveform::Triangle {
                start_s,
                peak_s,
                end_s,
                peak,
                base,
            } => {
                if t <= *start_s || t >= *end_s {
                    *base
                } else if t <= *peak_s {
                    base + (peak - base) * (t - start_s) / (peak_s - start_s)
                } else {
                    peak + (base - peak) * (t - peak_s) / (end_s - peak_s)
                }
            }
        }
    }
}

/// A hard stop on one joint (the "finger against a hard surface" of Sec. IV-C).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Obstacle {
    /// Index of the joint within the finger.
    pub joint: usize,
    /// Position of the surface, rad.
    pub position_rad: f64,
    /// `true`: the joint cannot exceed the position; `false`: cannot go below it.
    pub upper: bool,
}

/// One finger of a scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct FingerScenario {
    /// Finger name in the hand file.
    pub name: String,
    /// Its joints, in the order of the rows of R (from the hand file).
    pub joints: Vec<String>,
    /// Its tendons, in the order of the columns of R (from the hand file).
    pub tendons: Vec<String>,
    /// Position or torque setpoints.
    pub mode: Mode,
    /// diag K, N·m/rad (0 in torque mode; derived from the finger when the file gives
    /// none, [`crate::default_stiffness`]).
    pub stiffness: Vec<f64>,
    /// diag D, N·m·s/rad; `Some` selects the impedance law.
    pub damping: Option<Vec<f64>>,
    /// Distribution bounds (the lower one at the start of the run; see
    /// [`f_min_steps`](Self::f_min_steps)).
    pub bounds: TensionBounds,
    /// Steps of the lower tension bound during the run, `(t_s, f_min_n)` in increasing time
    /// (`f_min_steps_n`): from each time on, the controller distributes with that f_min (and
    /// the same f_max), e.g. to vary the internal tension while recording a log to identify
    /// from. Empty: the bounds hold for the whole run.
    pub f_min_steps: Vec<(f64, f64)>,
    /// Distribution method.
    pub method: Method,
    /// Initial joint positions, rad.
    pub initial_q: Vec<f64>,
    /// Hard stops (rigid obstacles), at most one per joint and side.
    pub obstacles: Vec<Obstacle>,
    /// One signal per joint (`None`: the joint holds 0).
    pub setpoints: Vec<Option<Waveform>>,
}

/// An external torque on one joint over a time window.
#[derive(Debug, Clone, PartialEq)]
pub struct Disturbance {
    /// Finger index in [`Scenario::fingers`].
    pub finger: usize,
    /// Joint index within the finger.
    pub joint: usize,
    /// Start, s.
    pub start_s: f64,
    /// End, s.
    pub end_s: f64,
    /// Torque, N·m.
    pub torque_nm: f64,
}

/// Sensor imperfections (all default to none).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SensorSettings {
    /// Standard deviation of tension noise, N.
    pub tension_noise_n: f64,
    /// Tension bias, N.
    pub tension_bias_n: f64,
    /// Tension quantisation step, N (0: none).
    pub tension_quantum_n: f64,
    /// Standard deviation of actuator position noise, m.
    pub position_noise_m: f64,
    /// Standard deviation of joint position noise, rad.
    pub joint_noise_rad: f64,
}

/// Overrides of the simulated drives (`[plant]`); `None` keeps the hand's or the default value.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DriveSettings {
    /// Reflected mass of each drive, kg.
    pub mass_kg: Option<f64>,
    /// Bandwidth of the inner position loop, Hz.
    pub bandwidth_hz: Option<f64>,
    /// Rate of the position loop's integral action, Hz (0: a plain PD loop).
    pub integral_hz: Option<f64>,
}

impl DriveSettings {
    /// The drive of every tendon: the default with these overrides.
    pub fn params(&self) -> sinew_sim::ActuatorParams {
        let mut drive = sinew_sim::ActuatorParams::default();
        if let Some(mass) = self.mass_kg {
            drive.mass = mass;
        }
        if let Some(hz) = self.bandwidth_hz {
            drive.bandwidth = 2.0 * std::f64::consts::PI * hz;
        }
        if let Some(hz) = self.integral_hz {
            drive.integral_rate = 2.0 * std::f64::consts::PI * hz;
        }
        drive
    }
}

/// One closed-loop run: a controller applied to every finger.
#[derive(Debug, Clone, PartialEq)]
pub struct RunScenario {
    /// Which controller (tension law).
    pub controller: LawKind,
    /// A label for plots and the summary (default: the controller name).
    pub label: String,
    /// Whether the conduits have friction in this run.
    pub conduit_friction: bool,
    /// Where the tension gauges sit in this run, for every finger (`tension_gauge`, default
    /// `[plant].tension_gauge`). `None`: as each finger's hand file says
    /// ([`sinew_urdf::Finger::tension_gauge`]), else the actuator side ([`TensionGauge`]).
    pub tension_gauge: Option<TensionGauge>,
    /// Whether the controllers' taut guard is on in this run (default true;
    /// [`ControllerConfig::taut_guard`]).
    pub taut_guard: bool,
    /// The position integrator of the stiffness and impedance laws in this run, per finger
    /// ([`ControllerConfig::position_integrator`]; default: each finger's derived one,
    /// [`DefaultGains::position_integrator`](sinew_control::defaults::DefaultGains::position_integrator),
    /// with `gain_defaults = "derived"`, none with `"table_i"`).
    pub position_integrator: Vec<Option<PositionIntegrator>>,
    /// The tension law with its gains, per finger (vector gains sized to each finger).
    pub laws: Vec<TensionLaw>,
}

/// A validated scenario, ready to run.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// Scenario name (default: the file stem).
    pub(crate) name: String,
    /// Free text.
    pub(crate) description: String,
    /// The hand file, resolved relative to the scenario file.
    pub(crate) hand_path: PathBuf,
    /// The loaded hand.
    pub(crate) hand: Hand,
    /// Simulated time, s.
    pub(crate) duration_s: f64,
    /// Physics rate, Hz; `None`: 10 kHz, or 10 kHz × k with the smallest whole k that the
    /// fingers' derived step bounds accept.
    pub(crate) physics_rate_hz: Option<f64>,
    /// Controller rate, Hz (divides the physics rate).
    pub(crate) control_rate_hz: f64,
    /// RNG seed for sensor noise.
    pub(crate) seed: u64,
    /// Gravity in the hand's base frame, m/s².
    pub(crate) gravity: [f64; 3],
    /// Sensor imperfections.
    pub(crate) sensors: SensorSettings,
    /// Drive overrides.
    pub(crate) drives: DriveSettings,
    /// The physics integrator (`plant.integrator`, default semi-implicit).
    pub(crate) integrator: Integrator,
    /// The simulated fingers.
    pub(crate) fingers: Vec<FingerScenario>,
    /// The runs, each simulated from the same initial state.
    pub(crate) runs: Vec<RunScenario>,
    /// External torques.
    pub(crate) disturbances: Vec<Disturbance>,
    /// What a person should know but that does not stop the run (a setpoint beyond its
    /// joint's limits, a signal that changes after the run ends), each naming its key.
    pub(crate) warnings: Vec<String>,
}

impl Scenario {
    /// Scenario name (default: the file stem).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Free text.
    pub fn description(&self) -> &str {
        &self.description
    }

    /// The hand file, resolved relative to the scenario file.
    pub fn hand_path(&self) -> &Path {
        &self.hand_path
    }

    /// The loaded hand.
    pub fn hand(&self) -> &Hand {
        &self.hand
    }

    /// Simulated time, s.
    pub fn duration_s(&self) -> f64 {
        self.duration_s
    }

    /// Physics rate, Hz; `None`: chosen from the fingers' step bounds (10 kHz · k).
    pub fn physics_rate_hz(&self) -> Option<f64> {
        self.physics_rate_hz
    }

    /// Controller rate, Hz.
    pub fn control_rate_hz(&self) -> f64 {
        self.control_rate_hz
    }

    /// RNG seed for sensor noise.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// Gravity in the hand's root frame, m/s².
    pub fn gravity(&self) -> [f64; 3] {
        self.gravity
    }

    /// Sensor imperfections.
    pub fn sensors(&self) -> SensorSettings {
        self.sensors
    }

    /// Drive overrides.
    pub fn drives(&self) -> DriveSettings {
        self.drives
    }

    /// The simulated fingers.
    pub fn fingers(&self) -> &[FingerScenario] {
        &self.fingers
    }

    /// The runs, each simulated from the same initial state.
    pub fn runs(&self) -> &[RunScenario] {
        &self.runs
    }

    /// External torques.
    pub fn disturbances(&self) -> &[Disturbance] {
        &self.disturbances
    }

    /// Warnings for a person (setpoints beyond limits, signals after the end).
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// Changes the simulated time, s, with the checks the file's `duration_s` gets (at least
    /// one control tick, a trace within [`MAX_TRACE_BYTES`], at most [`MAX_PHYSICS_STEPS`]).
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming `duration_s`.
    pub fn set_duration(&mut self, duration_s: f64) -> Result<(), ScenarioError> {
        let cx = Ctx {
            path: "(set_duration)",
            period: 1.0 / self.control_rate_hz,
            gains: GainSource::TableI,
            drive: sinew_sim::ActuatorParams::default(),
        };
        let d = cx.positive("duration_s", duration_s)?;
        cx.trace_limits(d, self.control_rate_hz, self.fingers.len())?;
        cx.physics_limit(d, self.physics_rate_hz, self.fingers.len())?;
        self.duration_s = d;
        Ok(())
    }

    /// The counts of control ticks and physics steps of the runs, and a rough wall time.
    pub fn work_estimate(&self) -> WorkEstimate {
        let fingers = self.fingers.len().max(1) as f64;
        let control_ticks = (self.duration_s * self.control_rate_hz).round();
        let physics = self
            .physics_rate_hz
            .unwrap_or(1.0 / self.integrator.default_step());
        let physics_steps = (self.duration_s * physics).round() * fingers;
        let runs = self.runs.len();
        let per_run = physics_steps * SECONDS_PER_PHYSICS_STEP
            + control_ticks * fingers * SECONDS_PER_CONTROL_TICK;
        WorkEstimate {
            control_ticks,
            physics_steps,
            runs,
            seconds: per_run * runs as f64,
        }
    }

    /// The physics integrator (`plant.integrator`).
    pub fn integrator(&self) -> Integrator {
        self.integrator
    }

    /// Changes the physics integrator and rate (as `plant.integrator` and `physics_rate_hz`
    /// would; `None`: the integrator's automatic rate, [`Integrator::default_step`]), with
    /// the checks the file's keys get (the control rate divides the physics rate, at most
    /// [`MAX_PHYSICS_STEPS`]).
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming `physics_rate_hz` or `control_rate_hz`.
    pub fn set_integrator(
        &mut self,
        integrator: Integrator,
        physics_rate_hz: Option<f64>,
    ) -> Result<(), ScenarioError> {
        let cx = Ctx {
            path: "(set_integrator)",
            period: 1.0 / self.control_rate_hz,
            gains: GainSource::TableI,
            drive: sinew_sim::ActuatorParams::default(),
        };
        let rate = physics_rate_hz
            .map(|r| cx.positive("physics_rate_hz", r))
            .transpose()?;
        let physics = rate.unwrap_or(1.0 / integrator.default_step());
        let ratio = physics / self.control_rate_hz;
        if ratio < 1.0 || (ratio - ratio.round()).abs() > 1e-9 {
            return Err(cx.err(
                "control_rate_hz",
                format!(
                    "must divide physics_rate_hz ({physics} Hz) a whole number of times (got {} Hz)",
                    self.control_rate_hz
                ),
            ));
        }
        cx.physics_limit(self.duration_s, rate, self.fingers.len())?;
        self.integrator = integrator;
        self.physics_rate_hz = rate;
        Ok(())
    }

    /// Keeps only the first `runs` runs (at least one).
    pub fn truncate_runs(&mut self, runs: usize) {
        self.runs.truncate(runs.max(1));
    }
}

struct Ctx<'a> {
    path: &'a str,
    /// The control period, s (for derived gains).
    period: f64,
    /// Where gains that a run does not give come from (top-level `gain_defaults`).
    gains: GainSource,
    /// The drive of every tendon (`[plant]` overrides on the default), for derived gains.
    drive: sinew_sim::ActuatorParams,
}

impl Ctx<'_> {
    fn err(&self, key: impl Into<String>, message: impl Into<String>) -> ScenarioError {
        ScenarioError::Invalid {
            path: self.path.to_string(),
            key: key.into(),
            message: message.into(),
        }
    }

    fn positive(&self, key: &str, v: f64) -> Result<f64, ScenarioError> {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(self.err(key, format!("must be a finite number > 0 (got {v})")))
        }
    }

    /// A finite number within `[lo, hi]` (`unit` for the message).
    fn within(
        &self,
        key: &str,
        v: f64,
        [lo, hi]: [f64; 2],
        unit: &str,
    ) -> Result<f64, ScenarioError> {
        if v >= lo && v <= hi {
            Ok(v)
        } else {
            Err(self.err(
                key,
                format!(
                    "must be within the plausible range [{}, {}] {unit} (got {})",
                    short(lo),
                    short(hi),
                    short(v)
                ),
            ))
        }
    }

    fn non_negative(&self, key: &str, v: f64) -> Result<f64, ScenarioError> {
        if v.is_finite() && v >= 0.0 {
            Ok(v)
        } else {
            Err(self.err(key, format!("must be a finite number ≥ 0 (got {v})")))
        }
    }

    fn finite(&self, key: &str, v: f64) -> Result<f64, ScenarioError> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.err(key, format!("must be a finite number (got {v})")))
        }
    }

    /// A per-joint vector: exactly `n` finite non-negative entries, or one entry for all.
    fn joint_vector(&self, key: &str, v: &[f64], n: usize) -> Result<Vec<f64>, ScenarioError> {
        for (i, &x) in v.iter().enumerate() {
            self.non_negative(&format!("{key}[{i}]"), x)?;
        }
        match v.len() {
            1 => Ok(vec![v[0]; n]),
            len if len == n => Ok(v.to_vec()),
            len => Err(self.err(
                key,
                format!("has {len} entries; this finger has {n} joints (give {n}, or 1 for all)"),
            )),
        }
    }
}

impl Ctx<'_> {
    /// At least one control tick, and a trace within [`MAX_TRACE_BYTES`].
    fn trace_limits(
        &self,
        duration_s: f64,
        control_rate_hz: f64,
        fingers: usize,
    ) -> Result<(), ScenarioError> {
        let ticks = (duration_s * control_rate_hz).round();
        if !(ticks >= 1.0) {
            return Err(self.err(
                "duration_s",
                format!(
                    "gives no control tick at {control_rate_hz} Hz; make it at least one control period ({} s)",
                    1.0 / control_rate_hz
                ),
            ));
        }
        let bytes =
            ticks * fingers.max(1) as f64 * std::mem::size_of::<crate::run::Sample>() as f64;
        if bytes > MAX_TRACE_BYTES as f64 {
            return Err(self.err(
                "duration_s",
                format!(
                    "a run of {} s at {} Hz would record {} GiB of samples; the limit is {} GiB (shorten the run or lower control_rate_hz)",
                    short(duration_s),
                    short(control_rate_hz),
                    short(bytes / (1u64 << 30) as f64),
                    MAX_TRACE_BYTES >> 30
                ),
            ));
        }
        Ok(())
    }

    /// At most [`MAX_PHYSICS_STEPS`] physics steps per run (10 kHz without a rate).
    fn physics_limit(
        &self,
        duration_s: f64,
        physics_rate_hz: Option<f64>,
        fingers: usize,
    ) -> Result<(), ScenarioError> {
        let physics = physics_rate_hz.unwrap_or(1.0 / sinew_sim::DEFAULT_PHYSICS_STEP);
        let steps = (duration_s * physics).round() * fingers.max(1) as f64;
        if steps > MAX_PHYSICS_STEPS {
            return Err(self.err(
                if physics_rate_hz.is_some() {
                    "physics_rate_hz"
                } else {
                    "duration_s"
                },
                format!(
                    "a run of {} s at {} Hz physics over {} finger(s) would take {} physics steps; at most {} are allowed (about a minute; shorten the run or lower physics_rate_hz)",
                    short(duration_s),
                    short(physics),
                    fingers,
                    short(steps),
                    short(MAX_PHYSICS_STEPS)
                ),
            ));
        }
        Ok(())
    }

    /// The top-level timing keys: duration, rates, gravity.
    fn timing(
        &self,
        raw: &RawScenario,
        integrator: Integrator,
    ) -> Result<(f64, Option<f64>, f64, [f64; 3]), ScenarioError> {
        let duration_s = self.positive("duration_s", raw.duration_s)?;
        let physics_rate_hz = raw
            .physics_rate_hz
            .map(|r| self.positive("physics_rate_hz", r))
            .transpose()?;
        let control_rate_hz =
            self.positive("control_rate_hz", raw.control_rate_hz.unwrap_or(1_000.0))?;
        // Without a physics rate the step is chosen from the fingers' bounds: 10 kHz · k
        // (1 kHz · k for the implicit integrator).
        let physics = physics_rate_hz.unwrap_or(1.0 / integrator.default_step());
        let ratio = physics / control_rate_hz;
        if ratio < 1.0 || (ratio - ratio.round()).abs() > 1e-9 {
            return Err(self.err(
                "control_rate_hz",
                format!("must divide physics_rate_hz ({physics} Hz) a whole number of times (got {control_rate_hz} Hz)"),
            ));
        }
        // Limits checked before anything is allocated (docs/scenarios.md, "Limits").
        self.trace_limits(duration_s, control_rate_hz, raw.fingers.len())?;
        let substeps = (physics / control_rate_hz).round();
        if substeps > crate::closed_loop::MAX_SUBSTEPS as f64 {
            return Err(self.err(
                "physics_rate_hz",
                format!(
                    "gives {} physics steps per control tick; at most {} are allowed",
                    short(substeps),
                    crate::closed_loop::MAX_SUBSTEPS
                ),
            ));
        }
        self.physics_limit(duration_s, physics_rate_hz, raw.fingers.len())?;
        let gravity = raw
            .gravity_m_s2
            .unwrap_or([0.0, 0.0, -sinew_sim::STANDARD_GRAVITY]);
        for (i, g) in gravity.iter().enumerate() {
            self.finite(&format!("gravity_m_s2[{i}]"), *g)?;
        }
        let g_norm = gravity.iter().map(|g| g * g).sum::<f64>().sqrt();
        if g_norm > MAX_GRAVITY {
            return Err(self.err(
                "gravity_m_s2",
                format!(
                    "has a magnitude of {} m/s²; at most {MAX_GRAVITY} m/s² (about 100 g) is simulated",
                    short(g_norm)
                ),
            ));
        }
        Ok((duration_s, physics_rate_hz, control_rate_hz, gravity))
    }

    /// A tension gauge by name (`tension_gauge` keys).
    fn gauge(&self, key: &str, name: &str) -> Result<TensionGauge, ScenarioError> {
        name.parse().map_err(|e| {
            self.err(
                key,
                format!("`{name}`: {e} (actuator: between drive and conduit; finger: between conduit and finger)"),
            )
        })
    }

    /// The `[plant]` table.
    fn plant(&self, p: &RawPlant) -> Result<(SensorSettings, DriveSettings), ScenarioError> {
        let sensors = SensorSettings {
            tension_noise_n: self
                .non_negative("plant.tension_noise_n", p.tension_noise_n.unwrap_or(0.0))?,
            tension_bias_n: self.finite("plant.tension_bias_n", p.tension_bias_n.unwrap_or(0.0))?,
            tension_quantum_n: self.non_negative(
                "plant.tension_quantum_n",
                p.tension_quantum_n.unwrap_or(0.0),
            )?,
            position_noise_m: self
                .non_negative("plant.position_noise_m", p.position_noise_m.unwrap_or(0.0))?,
            joint_noise_rad: self
                .non_negative("plant.joint_noise_rad", p.joint_noise_rad.unwrap_or(0.0))?,
        };
        let drives = DriveSettings {
            mass_kg: p
                .actuator_mass_kg
                .map(|v| self.within("plant.actuator_mass_kg", v, ACTUATOR_MASS_RANGE_KG, "kg"))
                .transpose()?,
            bandwidth_hz: p
                .actuator_bandwidth_hz
                .map(|v| {
                    self.within(
                        "plant.actuator_bandwidth_hz",
                        v,
                        ACTUATOR_BANDWIDTH_RANGE_HZ,
                        "Hz",
                    )
                })
                .transpose()?,
            integral_hz: p
                .actuator_integral_hz
                .map(|v| self.non_negative("plant.actuator_integral_hz", v))
                .transpose()?,
        };
        let bandwidth = drives
            .bandwidth_hz
            .unwrap_or(sinew_sim::actuator::DEFAULT_BANDWIDTH / (2.0 * std::f64::consts::PI));
        if let Some(i) = drives.integral_hz
            && i >= 2.0 * bandwidth
        {
            return Err(self.err(
                    "plant.actuator_integral_hz",
                    format!("must be below twice the loop bandwidth ({bandwidth} Hz) for a stable drive (got {i} Hz)"),
                ));
        }
        Ok((sensors, drives))
    }

    /// One `[[fingers]]` table.
    fn finger(
        &self,
        hand: &Hand,
        fi: usize,
        rf: &RawFinger,
    ) -> Result<FingerScenario, ScenarioError> {
        let key = |k: &str| format!("fingers[{fi}].{k}");
        let Some(finger) = hand.finger(&rf.name) else {
            let names: Vec<&str> = hand.fingers().iter().map(|f| f.name()).collect();
            return Err(self.err(
                key("name"),
                format!(
                    "no finger `{}` in the hand (it has: {})",
                    rf.name,
                    names.join(", ")
                ),
            ));
        };
        let n = finger.joints().len();
        let torque_mode: TorqueMode = rf
            .mode
            .parse()
            .map_err(|e| self.err(key("mode"), format!("`{}`: {e}", rf.mode)))?;
        let mode = match torque_mode {
            TorqueMode::Torque => Mode::Torque,
            _ => Mode::Stiffness,
        };
        if torque_mode == TorqueMode::Impedance && rf.damping_nms_per_rad.is_none() {
            return Err(self.err(
                key("damping_nms_per_rad"),
                "mode = \"impedance\" needs damping_nms_per_rad (N·m·s/rad per joint): sinew has no default for D",
            ));
        }
        let stiffness = match (&rf.stiffness_nm_per_rad, mode) {
            (Some(k), _) => self.joint_vector(&key("stiffness_nm_per_rad"), k, n)?,
            (None, Mode::Torque) => vec![0.0; n],
            // Derived from the finger below, once the bounds are known.
            (None, Mode::Stiffness) => Vec::new(),
        };
        let damping = match &rf.damping_nms_per_rad {
            Some(d) => Some(self.joint_vector(&key("damping_nms_per_rad"), d, n)?),
            None => None,
        };
        let default_bounds = finger.bounds();
        let f_min = self.non_negative(
            &key("f_min_n"),
            rf.f_min_n.unwrap_or(default_bounds.f_min()),
        )?;
        let f_max = self.positive(
            &key("f_max_n"),
            rf.f_max_n.unwrap_or(default_bounds.f_max()),
        )?;
        let bounds = TensionBounds::new(f_min, f_max)
            .map_err(|e| self.err(key("f_max_n"), e.to_string()))?;
        finger
            .map()
            .check_bounds(&bounds)
            .map_err(|e| self.err(key("f_max_n"), e.to_string()))?;
        let mut f_min_steps = Vec::new();
        for (i, &[t, f]) in rf.f_min_steps_n.iter().flatten().enumerate() {
            let skey = key(&format!("f_min_steps_n[{i}]"));
            let t = self.non_negative(&skey, t)?;
            let f = self.non_negative(&skey, f)?;
            if let Some(&(previous, _)) = f_min_steps.last()
                && !(t > previous)
            {
                return Err(self.err(
                    skey,
                    format!("time {t} s does not come after the step before ({previous} s)"),
                ));
            }
            let step =
                TensionBounds::new(f, f_max).map_err(|e| self.err(skey.clone(), e.to_string()))?;
            finger
                .map()
                .check_bounds(&step)
                .map_err(|e| self.err(skey, e.to_string()))?;
            f_min_steps.push((t, f));
        }
        let method: Method = match &rf.method {
            None => Method::default(),
            Some(name) => name
                .parse()
                .map_err(|e| self.err(key("method"), format!("`{name}`: {e}")))?,
        };
        let initial_q = match &rf.initial_q_rad {
            None => vec![0.0; n],
            Some(q) if q.len() == n => {
                for (i, &x) in q.iter().enumerate() {
                    self.finite(&key(&format!("initial_q_rad[{i}]")), x)?;
                }
                q.clone()
            }
            Some(q) => {
                return Err(self.err(
                    key("initial_q_rad"),
                    format!("has {} entries; this finger has {n} joints", q.len()),
                ));
            }
        };
        let joint_of = |k: String, name: &str| {
            finger.joint_index(name).ok_or_else(|| {
                self.err(
                    k,
                    format!(
                        "no joint `{name}` in finger `{}` (its joints: {})",
                        rf.name,
                        finger.joints().join(", ")
                    ),
                )
            })
        };
        let mut obstacles = Vec::new();
        for (oi, o) in rf.obstacles.iter().enumerate() {
            let okey = |k: &str| key(&format!("obstacles[{oi}].{k}"));
            obstacles.push(Obstacle {
                joint: joint_of(okey("joint"), &o.joint)?,
                position_rad: self.finite(&okey("position_rad"), o.position_rad)?,
                upper: o.side == Side::Above,
            });
        }
        let mut setpoints: Vec<Option<Waveform>> = vec![None; n];
        for (si, rs) in rf.setpoints.iter().enumerate() {
            let skey = |k: &str| key(&format!("setpoints[{si}].{k}"));
            let j = joint_of(skey("joint"), &rs.joint)?;
            if setpoints[j].is_some() {
                return Err(self.err(
                    skey("joint"),
                    format!("joint `{}` has two setpoint signals", rs.joint),
                ));
            }
            setpoints[j] = Some(self.waveform(&skey, mode, rs)?);
        }
        let stiffness = if stiffness.is_empty() {
            // K does not depend on the conduits.
            let inputs = GainInputs::of_finger(
                finger,
                crate::drive_stiffness(&self.drive),
                self.period,
                true,
            );
            crate::default_stiffness(finger.map(), bounds, &inputs)
                .map_err(|e| self.err(key("stiffness_nm_per_rad"), e.to_string()))?
        } else {
            stiffness
        };
        Ok(FingerScenario {
            name: rf.name.clone(),
            joints: finger.joints().to_vec(),
            tendons: finger.tendons().iter().map(|t| t.name.clone()).collect(),
            mode,
            stiffness,
            damping,
            bounds,
            f_min_steps,
            method,
            initial_q,
            obstacles,
            setpoints,
        })
    }

    /// One `[[fingers.setpoints]]` table's signal, in SI.
    fn waveform(
        &self,
        skey: &dyn Fn(&str) -> String,
        mode: Mode,
        rs: &RawSetpoint,
    ) -> Result<Waveform, ScenarioError> {
        let unit = rs
            .unit
            .as_deref()
            .unwrap_or(if mode == Mode::Stiffness { "rad" } else { "nm" });
        let scale: fn(f64) -> f64 = match (mode, unit) {
            (Mode::Stiffness, "rad") | (Mode::Torque, "nm") => |x| x,
            (Mode::Stiffness, "deg") => degrees_to_radians,
            (Mode::Torque, "in_lbf") => inch_lbf_to_newton_metres,
            (Mode::Stiffness, u) => {
                return Err(self.err(
                    skey("unit"),
                    format!("unit `{u}` is not a position unit; use \"rad\" or \"deg\""),
                ));
            }
            (Mode::Torque, u) => {
                return Err(self.err(
                    skey("unit"),
                    format!("unit `{u}` is not a torque unit; use \"nm\" or \"in_lbf\""),
                ));
            }
        };
        Ok(match (&rs.steps, &rs.ramp, &rs.triangle) {
            (Some(steps), None, None) => {
                let mut out: Vec<(f64, f64)> = Vec::new();
                for (i, [t, v]) in steps.iter().enumerate() {
                    let t = self.non_negative(&skey(&format!("steps[{i}][0]")), *t)?;
                    let v = self.finite(&skey(&format!("steps[{i}][1]")), *v)?;
                    if out.last().is_some_and(|(tp, _)| t < *tp) {
                        return Err(self.err(
                            skey(&format!("steps[{i}][0]")),
                            "step times must not decrease",
                        ));
                    }
                    out.push((t, scale(v)));
                }
                Waveform::Steps(out)
            }
            (None, Some(r), None) => {
                let start_s = self.non_negative(&skey("ramp.start_s"), r.start_s)?;
                let end_s = self.finite(&skey("ramp.end_s"), r.end_s)?;
                if end_s <= start_s {
                    return Err(self.err(skey("ramp.end_s"), "must be after ramp.start_s"));
                }
                Waveform::Ramp {
                    start_s,
                    end_s,
                    from: scale(self.finite(&skey("ramp.from"), r.from)?),
                    to: scale(self.finite(&skey("ramp.to"), r.to)?),
                }
            }
            (None, None, Some(tr)) => {
                let start_s = self.non_negative(&skey("triangle.start_s"), tr.start_s)?;
                let peak_s = self.finite(&skey("triangle.peak_s"), tr.peak_s)?;
                let end_s = self.finite(&skey("triangle.end_s"), tr.end_s)?;
                if !(start_s < peak_s && peak_s < end_s) {
                    return Err(self.err(skey("triangle"), "needs start_s < peak_s < end_s"));
                }
                Waveform::Triangle {
                    start_s,
                    peak_s,
                    end_s,
                    peak: scale(self.finite(&skey("triangle.peak"), tr.peak)?),
                    base: scale(self.finite(&skey("triangle.base"), tr.base.unwrap_or(0.0))?),
                }
            }
            _ => {
                return Err(self.err(
                    skey("joint"),
                    "give exactly one of `steps`, `ramp` or `triangle`",
                ));
            }
        })
    }

    /// One `[[disturbances]]` table.
    fn disturbance(
        &self,
        hand: &Hand,
        fingers: &[FingerScenario],
        di: usize,
        d: &RawDisturbance,
    ) -> Result<Disturbance, ScenarioError> {
        let key = |k: &str| format!("disturbances[{di}].{k}");
        let Some(finger) = fingers.iter().position(|f| f.name == d.finger) else {
            return Err(self.err(
                key("finger"),
                format!("finger `{}` is not simulated in this scenario", d.finger),
            ));
        };
        let Some(joint) = hand.finger(&d.finger).and_then(|f| f.joint_index(&d.joint)) else {
            return Err(self.err(
                key("joint"),
                format!("no joint `{}` in finger `{}`", d.joint, d.finger),
            ));
        };
        let start_s = self.non_negative(&key("start_s"), d.start_s)?;
        let end_s = self.finite(&key("end_s"), d.end_s)?;
        if end_s <= start_s {
            return Err(self.err(key("end_s"), "must be after start_s"));
        }
        Ok(Disturbance {
            finger,
            joint,
            start_s,
            end_s,
            torque_nm: self.finite(&key("torque_nm"), d.torque_nm)?,
        })
    }

    /// One `[[runs]]` table.
    fn run(
        &self,
        hand: &Hand,
        fingers: &[FingerScenario],
        ri: usize,
        rr: &RawRun,
        friction_default: bool,
        gauge_default: Option<TensionGauge>,
    ) -> Result<RunScenario, ScenarioError> {
        let key = |k: &str| format!("runs[{ri}].{k}");
        let controller: LawKind = rr
            .controller
            .parse()
            .map_err(|e| self.err(key("controller"), format!("`{}`: {e}", rr.controller)))?;
        let source = rr.gain_defaults.unwrap_or(self.gains);
        // Whether the run takes each finger's derived position integrator.
        let derived_integrator = match &rr.position_integrator {
            None => source == GainSource::Derived,
            Some(RawPositionIntegrator::Switch(on)) => *on,
            Some(RawPositionIntegrator::Gains(_)) => false,
        };
        let mut laws = Vec::with_capacity(fingers.len());
        let mut derived_integrators = Vec::with_capacity(fingers.len());
        for f in fingers {
            let Some(finger) = hand.finger(&f.name) else {
                return Err(self.err(key("gains"), format!("no finger `{}`", f.name)));
            };
            let friction = rr.conduit_friction.unwrap_or(friction_default);
            let inputs = GainInputs::of_finger(
                finger,
                crate::drive_stiffness(&self.drive),
                self.period,
                friction,
            );
            let named = |e| self.err(key("gain_defaults"), format!("finger `{}`: {e}", f.name));
            // Derived once; its error counts only where the run uses it.
            let derived = inputs.derive(finger.map(), f.bounds);
            let base = crate::default_law_from(controller, source, &derived).map_err(named)?;
            if derived_integrator {
                let gains = derived.as_ref().map_err(|e| named(e.clone()))?;
                derived_integrators.push(Some(gains.position_integrator()));
            }
            laws.push(law_for(
                self,
                &key("gains"),
                &base,
                &rr.gains,
                f.joints.len(),
            )?);
        }
        let position_integrator = match &rr.position_integrator {
            _ if derived_integrator => derived_integrators,
            None | Some(RawPositionIntegrator::Switch(_)) => vec![None; fingers.len()],
            Some(RawPositionIntegrator::Gains(g)) => {
                let p = PositionIntegrator {
                    rate: self
                        .non_negative(&key("position_integrator.rate_per_s"), g.rate_per_s)?,
                    limit: self.non_negative(&key("position_integrator.limit_rad"), g.limit_rad)?,
                };
                vec![Some(p); fingers.len()]
            }
        };
        Ok(RunScenario {
            position_integrator,
            controller,
            label: rr
                .label
                .clone()
                .unwrap_or_else(|| controller.name().to_string()),
            conduit_friction: rr.conduit_friction.unwrap_or(friction_default),
            tension_gauge: match &rr.tension_gauge {
                None => gauge_default,
                Some(name) => Some(self.gauge(&key("tension_gauge"), name)?),
            },
            taut_guard: rr.taut_guard.unwrap_or(true),
            laws,
        })
    }
}

impl Scenario {
    /// Reads and validates a scenario file; `hand` is resolved relative to its folder.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Scenario, ScenarioError> {
        let path = path.as_ref();
        let shown = path.display().to_string();
        let text = sinew_urdf::read_text_file(path).map_err(|source| ScenarioError::Io {
            path: shown.clone(),
            source,
        })?;
        let base = path.parent().unwrap_or(Path::new("."));
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        Self::from_str(&text, &shown, base, &stem)
    }

    /// Validates scenario text; `path` is used in messages, `base` to resolve `hand`,
    /// `default_name` when the file has no `name`.
    pub fn from_str(
        text: &str,
        path: &str,
        base: &Path,
        default_name: &str,
    ) -> Result<Scenario, ScenarioError> {
        let syntax = |key: Option<String>, message: String| ScenarioError::Syntax {
            path: path.to_string(),
            key,
            message,
        };
        let de = toml::Deserializer::parse(text).map_err(|e| syntax(None, e.to_string()))?;
        let raw: RawScenario = serde_path_to_error::deserialize(de).map_err(|e| {
            let key = e.path().to_string();
            let inner = e.into_inner().to_string();
            if key == "." || key.is_empty() {
                syntax(None, inner)
            } else {
                syntax(Some(key.clone()), format!("key `{key}`: {inner}"))
            }
        })?;
        let mut cx = Ctx {
            path,
            period: 0.0,
            gains: GainSource::TableI,
            drive: sinew_sim::ActuatorParams::default(),
        };
        cx.gains = raw.gain_defaults.unwrap_or(cx.gains);
        let hand_path = base.join(&raw.hand);
        let hand = Hand::from_file(&hand_path).map_err(|source| ScenarioError::Hand {
            path: path.to_string(),
            source,
        })?;
        let integrator = match &raw.plant.integrator {
            None => Integrator::default(),
            Some(name) => name.parse().map_err(|e| {
                cx.err(
                    "plant.integrator",
                    format!("`{name}`: {e} (semi_implicit: 10 kHz physics; implicit: stiff terms implicit, 1 kHz physics)"),
                )
            })?,
        };
        let (duration_s, physics_rate_hz, control_rate_hz, gravity) =
            cx.timing(&raw, integrator)?;
        cx.period = 1.0 / control_rate_hz;
        let (sensors, drives) = cx.plant(&raw.plant)?;
        cx.drive = drives.params();
        if raw.fingers.is_empty() {
            return Err(cx.err(
                "fingers",
                "no fingers listed; add a [[fingers]] table naming a finger of the hand",
            ));
        }
        let mut fingers: Vec<FingerScenario> = Vec::with_capacity(raw.fingers.len());
        for (fi, rf) in raw.fingers.iter().enumerate() {
            let f = cx.finger(&hand, fi, rf)?;
            if fingers.iter().any(|g| g.name == f.name) {
                return Err(cx.err(
                    format!("fingers[{fi}].name"),
                    format!("finger `{}` is listed twice", f.name),
                ));
            }
            fingers.push(f);
        }
        let disturbances = raw
            .disturbances
            .iter()
            .enumerate()
            .map(|(di, d)| cx.disturbance(&hand, &fingers, di, d))
            .collect::<Result<Vec<_>, _>>()?;
        if raw.runs.is_empty() {
            return Err(cx.err(
                "runs",
                "no runs listed; add a [[runs]] table with a `controller`",
            ));
        }
        let friction_default = raw.plant.conduit_friction.unwrap_or(true);
        let gauge_default = match &raw.plant.tension_gauge {
            None => None,
            Some(name) => Some(cx.gauge("plant.tension_gauge", name)?),
        };
        let runs = raw
            .runs
            .iter()
            .enumerate()
            .map(|(ri, rr)| cx.run(&hand, &fingers, ri, rr, friction_default, gauge_default))
            .collect::<Result<Vec<_>, _>>()?;

        let warnings = setpoint_warnings(&hand, &fingers, duration_s);
        Ok(Scenario {
            name: raw.name.unwrap_or_else(|| default_name.to_string()),
            description: raw.description.unwrap_or_default(),
            hand_path,
            hand,
            duration_s,
            physics_rate_hz,
            control_rate_hz,
            seed: raw.seed.unwrap_or(0),
            gravity,
            sensors,
            drives,
            integrator,
            fingers,
            runs,
            disturbances,
            warnings,
        })
    }

    /// The controller configuration of finger `finger` in run `run`.
    pub fn controller_config(&self, run: usize, finger: usize) -> ControllerConfig {
        let f = &self.fingers[finger];
        let torque = match (f.mode, &f.damping) {
            (Mode::Torque, _) => TorqueLaw::Torque,
            // Both were checked against the finger's n ≤ MAX_JOINTS joints when parsed.
            (Mode::Stiffness, None) => TorqueLaw::Stiffness {
                stiffness: FixedVector::from_slice(&f.stiffness),
            },
            (Mode::Stiffness, Some(d)) => TorqueLaw::Impedance {
                stiffness: FixedVector::from_slice(&f.stiffness),
                damping: FixedVector::from_slice(d),
            },
        };
        ControllerConfig::new(torque, self.runs[run].laws[finger].clone(), f.bounds)
            .with_method(f.method)
            .with_period(1.0 / self.control_rate_hz)
            .with_taut_guard(self.runs[run].taut_guard)
            .with_position_integrator(self.runs[run].position_integrator[finger])
    }
}

/// Setpoints beyond their joint's URDF limits (stiffness mode) and signals that change only
/// after the run ends, as messages naming the key.
fn setpoint_warnings(hand: &Hand, fingers: &[FingerScenario], duration_s: f64) -> Vec<String> {
    let mut out = Vec::new();
    for (fi, f) in fingers.iter().enumerate() {
        for (j, w) in f.setpoints.iter().enumerate() {
            let Some(w) = w else { continue };
            let key = format!("fingers[{fi}] setpoint of `{}`", f.joints[j]);
            let (values, first_change): (Vec<f64>, f64) = match w {
                Waveform::Steps(steps) => (
                    steps.iter().map(|s| s.1).collect(),
                    steps.first().map_or(0.0, |s| s.0),
                ),
                Waveform::Ramp {
                    start_s, from, to, ..
                } => (vec![*from, *to], *start_s),
                Waveform::Triangle {
                    start_s,
                    peak,
                    base,
                    ..
                } => (vec![*peak, *base], *start_s),
            };
            if first_change >= duration_s {
                out.push(format!(
                    "{key}: it first changes at {} s, after the run ends ({} s)",
                    short(first_change),
                    short(duration_s)
                ));
            }
            if f.mode != Mode::Stiffness {
                continue;
            }
            let limits = hand
                .robot()
                .joints
                .iter()
                .find(|u| u.name == f.joints[j])
                .filter(|u| {
                    u.joint_type == sinew_urdf::urdf_rs::JointType::Revolute
                        && u.limit.lower < u.limit.upper
                })
                .map(|u| (u.limit.lower, u.limit.upper));
            if let Some((lo, hi)) = limits
                && let Some(v) = values.iter().find(|v| **v < lo || **v > hi)
            {
                out.push(format!(
                    "{key}: q_d = {} rad is beyond the joint's limits [{}, {}] rad; the joint-limit stops will hold it short",
                    short(*v),
                    short(lo),
                    short(hi)
                ));
            }
        }
    }
    out
}

/// Every key of `[runs.gains]` (the fields of [`RawGains`]) and whether `g` sets it; the keys
/// are [`sinew_control::GAIN_NAMES`]' scenario keys (tested).
fn raw_gain_keys(g: &RawGains) -> [(&'static str, bool); 12] {
    [
        ("k_p_m_per_n", g.k_p_m_per_n.is_some()),
        ("k_d_s", g.k_d_s.is_some()),
        ("k_p_rad_per_nm", g.k_p_rad_per_nm.is_some()),
        ("k_p_internal_m_per_n", g.k_p_internal_m_per_n.is_some()),
        ("k_i_m_per_n_s", g.k_i_m_per_n_s.is_some()),
        ("k_i_rad_per_nm_s", g.k_i_rad_per_nm_s.is_some()),
        ("k_i_internal_m_per_n_s", g.k_i_internal_m_per_n_s.is_some()),
        ("windup_m", g.windup_m.is_some()),
        ("windup_rad", g.windup_rad.is_some()),
        ("windup_internal_m", g.windup_internal_m.is_some()),
        ("integrator_k_i_per_s", g.integrator_k_i_per_s.is_some()),
        ("integrator_limit_nm", g.integrator_limit_nm.is_some()),
    ]
}

/// The tension law `base` with the gains the file gives in place of its own (every key is
/// checked and named; a gain of another law is an error).
fn law_for(
    cx: &Ctx<'_>,
    key: &str,
    base: &TensionLaw,
    g: &RawGains,
    n: usize,
) -> Result<TensionLaw, ScenarioError> {
    let kind = base.kind();
    let k = |name: &str| format!("{key}.{name}");
    let scalar =
        |name: &str, v: Option<f64>, default: f64| cx.non_negative(&k(name), v.unwrap_or(default));
    // A default vector of one entry applies to every joint.
    // (`joint_vector` checks the length against n ≤ MAX_JOINTS: nothing is truncated.)
    let vector = |name: &str, v: &Option<Vec<f64>>, default: &[f64]| {
        let v = match v {
            Some(v) => cx.joint_vector(&k(name), v, n),
            None => cx.joint_vector(&k(name), default, n),
        };
        v.map(|v| FixedVector::from_slice(&v))
    };
    // Gains that belong to other laws are rejected rather than silently ignored; the names
    // are those of the one table (`sinew_control::GAIN_NAMES`).
    let allowed: Vec<&str> = kind.gains().map(|g| g.toml).collect();
    let present = raw_gain_keys(g);
    if let Some((name, _)) = present
        .iter()
        .find(|(name, set)| *set && kind.gain_by_toml_key(name).is_none())
    {
        return Err(cx.err(
            k(name),
            format!(
                "is not a gain of the {} controller (its gains: {})",
                kind.name(),
                allowed.join(", ")
            ),
        ));
    }
    Ok(match base {
        TensionLaw::TendonSpace(b) => TensionLaw::TendonSpace(TendonSpaceGains {
            k_p: scalar("k_p_m_per_n", g.k_p_m_per_n, b.k_p)?,
            k_d: scalar("k_d_s", g.k_d_s, b.k_d)?,
        }),
        TensionLaw::JointSpace(b) => {
            let integrator = match (g.integrator_k_i_per_s, g.integrator_limit_nm) {
                (None, None) => b.integrator,
                (Some(k_i), Some(limit)) => Some(LimitedIntegrator {
                    k_i: cx.non_negative(&k("integrator_k_i_per_s"), k_i)?,
                    limit: cx.non_negative(&k("integrator_limit_nm"), limit)?,
                }),
                _ => {
                    return Err(cx.err(
                        k("integrator_k_i_per_s"),
                        "give both integrator_k_i_per_s and integrator_limit_nm",
                    ));
                }
            };
            TensionLaw::JointSpace(JointSpaceGains {
                k_p: vector("k_p_rad_per_nm", &g.k_p_rad_per_nm, &b.k_p)?,
                k_p_internal: scalar(
                    "k_p_internal_m_per_n",
                    g.k_p_internal_m_per_n,
                    b.k_p_internal,
                )?,
                k_d: scalar("k_d_s", g.k_d_s, b.k_d)?,
                integrator,
            })
        }
        TensionLaw::TendonPi(b) => TensionLaw::TendonPi(TendonPiGains {
            k_p: scalar("k_p_m_per_n", g.k_p_m_per_n, b.k_p)?,
            k_i: scalar("k_i_m_per_n_s", g.k_i_m_per_n_s, b.k_i)?,
            k_d: scalar("k_d_s", g.k_d_s, b.k_d)?,
            windup: scalar("windup_m", g.windup_m, b.windup)?,
        }),
        TensionLaw::JointPi(b) => TensionLaw::JointPi(JointPiGains {
            k_p: vector("k_p_rad_per_nm", &g.k_p_rad_per_nm, &b.k_p)?,
            k_p_internal: scalar(
                "k_p_internal_m_per_n",
                g.k_p_internal_m_per_n,
                b.k_p_internal,
            )?,
            k_i: vector("k_i_rad_per_nm_s", &g.k_i_rad_per_nm_s, &b.k_i)?,
            k_i_internal: scalar(
                "k_i_internal_m_per_n_s",
                g.k_i_internal_m_per_n_s,
                b.k_i_internal,
            )?,
            k_d: scalar("k_d_s", g.k_d_s, b.k_d)?,
            windup_joint: scalar("windup_rad", g.windup_rad, b.windup_joint)?,
            windup_internal: scalar("windup_internal_m", g.windup_internal_m, b.windup_internal)?,
        }),
        other => other.clone(),
    })
}

#[cfg(test)]
mod gain_name_tests {
    use super::*;

    /// The scenario file's gain keys are exactly the table's.
    #[test]
    fn raw_gains_are_the_tables_keys() {
        let keys: Vec<&str> = raw_gain_keys(&RawGains::default())
            .iter()
            .map(|(k, _)| *k)
            .collect();
        let mut table: Vec<&str> = sinew_control::GAIN_NAMES.iter().map(|g| g.toml).collect();
        let mut sorted = keys.clone();
        sorted.sort_unstable();
        table.sort_unstable();
        assert_eq!(sorted, table);
    }
}
