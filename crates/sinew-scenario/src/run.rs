//! Closed-loop runs of a [`Scenario`]: controllers from `sinew-control` ticking at the control
//! rate around the simulated fingers stepping at the physics rate.
//!
//! Per control tick: evaluate each finger's setpoint waveforms and disturbances, record the
//! plant's state, then [`ClosedLoop::tick`] (sensors, controllers, physics substeps) and
//! record what the controllers read and commanded, one [`Sample`] per finger. Everything is
//! allocated before the loop (the traces reserve one sample per tick), so the loop itself
//! does not allocate.

use crate::ForHand;
use sinew_control::HandController;
use sinew_core::{MAX_JOINTS, MAX_TENDONS};
use sinew_sim::{
    ChannelNoise, FingerStart, HandModel, HandSim, HandSimError, Obstacle, PlantOptions,
    SensorParams, Sensors, StopParams, StopSide,
};

use crate::closed_loop::{ClosedLoop, LoopError};
use crate::scenario::{Mode, Scenario, ScenarioError};

/// Why a run failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RunError {
    /// The scenario itself is invalid.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// Building or ticking the closed loop failed (e.g. a step above the stability bound).
    #[error("run `{run}`: {source}")]
    Loop {
        /// The run label.
        run: String,
        /// The closed loop's error (names the finger).
        source: LoopError,
    },
    /// The scenario does not match its hand (only if it was changed after validation).
    #[error("the scenario does not match its hand: {what}")]
    Inconsistent {
        /// What does not match.
        what: String,
    },
}

/// One recorded control tick of one finger (SI units): the plant's state at the start of
/// the tick, what the controller read and what it commanded.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time, s.
    pub t: f64,
    /// Joint angles q (true), rad.
    pub q: [f64; MAX_JOINTS],
    /// Joint setpoints q_d, rad (stiffness mode; 0 in torque mode).
    pub q_d: [f64; MAX_JOINTS],
    /// Joint torques from the sensed tensions, τ = R f (eq. 1), N·m.
    pub tau: [f64; MAX_JOINTS],
    /// Desired joint torques τ_d from the torque law (before scaling), N·m.
    pub tau_d: [f64; MAX_JOINTS],
    /// The torque reference of the setpoint (torque mode), N·m.
    pub tau_ref: [f64; MAX_JOINTS],
    /// Sensed tensions (actuator side), N.
    pub f: [f64; MAX_TENDONS],
    /// Tensions at the finger side of the conduits, N.
    pub f_finger: [f64; MAX_TENDONS],
    /// Distributed tension setpoints f_d, N.
    pub f_d: [f64; MAX_TENDONS],
    /// Actuator positions, m.
    pub x: [f64; MAX_TENDONS],
    /// Commanded actuator positions x_d, m.
    pub x_d: [f64; MAX_TENDONS],
    /// The distribution's torque scale α.
    pub alpha: f64,
    /// Whether the controller reported a sensor fault on this tick.
    pub fault: bool,
}

impl Sample {
    /// A sample at time `t` with every signal zero and α = 1.
    pub fn zeroed(t: f64) -> Self {
        Self {
            t,
            q: [0.0; MAX_JOINTS],
            q_d: [0.0; MAX_JOINTS],
            tau: [0.0; MAX_JOINTS],
            tau_d: [0.0; MAX_JOINTS],
            tau_ref: [0.0; MAX_JOINTS],
            f: [0.0; MAX_TENDONS],
            f_finger: [0.0; MAX_TENDONS],
            f_d: [0.0; MAX_TENDONS],
            x: [0.0; MAX_TENDONS],
            x_d: [0.0; MAX_TENDONS],
            alpha: 1.0,
            fault: false,
        }
    }
}

/// The recorded time series of one finger in one run.
#[derive(Debug, Clone)]
pub struct FingerTrace {
    /// Finger name.
    pub name: String,
    /// Joint names, in the finger's order.
    pub joints: Vec<String>,
    /// Tendon names.
    pub tendons: Vec<String>,
    /// Position or torque mode.
    pub mode: Mode,
    /// Bounds used by the distribution, N.
    pub f_min: f64,
    /// Upper bound, N.
    pub f_max: f64,
    /// Where its tension gauges sat (the run's side, else the hand file's, else the actuator
    /// side).
    pub tension_gauge: sinew_sim::TensionGauge,
    /// The position integrator of its stiffness law, if it was on.
    pub position_integrator: Option<sinew_control::PositionIntegrator>,
    /// One sample per control tick.
    pub samples: Vec<Sample>,
}

/// The result of one run.
#[derive(Debug, Clone)]
pub struct RunTrace {
    /// The controller's name (`tendon_space`, …).
    pub controller: &'static str,
    /// The run's label.
    pub label: String,
    /// Whether conduit friction was on.
    pub conduit_friction: bool,
    /// Where the run put every finger's tension gauges, if it said (`None`: as each
    /// finger's hand file says; [`FingerTrace::tension_gauge`] holds the side used).
    pub tension_gauge: Option<sinew_sim::TensionGauge>,
    /// Whether the controllers' taut guard was on.
    pub taut_guard: bool,
    /// One trace per finger.
    pub fingers: Vec<FingerTrace>,
}

/// Wraps a closed-loop error with the run's label (called only on the error path).
fn loop_error(run: &str, source: LoopError) -> RunError {
    RunError::Loop {
        run: run.to_string(),
        source,
    }
}

/// The plant options of `scenario` for run `index`.
pub fn plant_options(scenario: &Scenario, index: usize) -> PlantOptions {
    let drive = scenario.drives.params();
    let mut obstacles = Vec::new();
    for fs in &scenario.fingers {
        for o in &fs.obstacles {
            obstacles.push(Obstacle {
                finger: fs.name.clone(),
                joint: fs.joints[o.joint].clone(),
                position: o.position_rad,
                side: if o.upper {
                    StopSide::Upper
                } else {
                    StopSide::Lower
                },
                params: StopParams::default(),
            });
        }
    }
    PlantOptions {
        gravity: scenario.gravity,
        dt: scenario.physics_rate_hz.map(|r| 1.0 / r),
        conduit_friction: scenario.runs[index].conduit_friction,
        drive,
        limit_stops: StopParams::default(),
        obstacles,
        integrator: scenario.integrator,
    }
}

/// The closed loop of run `index` of `scenario`, at its start state: each finger at rest at
/// its `initial_q_rad`, its tendons pre-tensioned with no joint torque, the lowest at
/// [`sinew_sim::default_pretension`] of the finger's bounds ([`FingerStart`]), the sensors
/// seeded with `seed + finger index`.
///
/// # Errors
/// [`RunError`] naming the run and the finger.
pub fn closed_loop(scenario: &Scenario, index: usize) -> Result<ClosedLoop, RunError> {
    let spec = &scenario.runs[index];
    let err = |e: LoopError| loop_error(&spec.label, e);
    let names: Vec<&str> = scenario.fingers.iter().map(|f| f.name.as_str()).collect();
    let model =
        HandModel::from_hand_fingers(&scenario.hand, &names, &plant_options(scenario, index))
            .map_err(|e| err(e.into()))?;
    let starts: Vec<FingerStart> = scenario
        .fingers
        .iter()
        .map(|fs| FingerStart::at(fs.initial_q.clone(), fs.bounds))
        .collect();
    let sim = HandSim::from_model(model, &starts).map_err(|e| err(e.into()))?;
    let s = scenario.sensors;
    let sensor_params = SensorParams {
        tension: ChannelNoise {
            std_dev: s.tension_noise_n,
            bias: s.tension_bias_n,
            quantum: s.tension_quantum_n,
        },
        actuator_position: ChannelNoise {
            std_dev: s.position_noise_m,
            ..Default::default()
        },
        actuator_velocity: ChannelNoise::default(),
        joint_position: ChannelNoise {
            std_dev: s.joint_noise_rad,
            ..Default::default()
        },
        tension_gauge: spec.tension_gauge,
    };
    let mut sensors = Vec::with_capacity(scenario.fingers.len());
    for (fi, fs) in scenario.fingers.iter().enumerate() {
        let file_says = scenario
            .hand
            .finger(&fs.name)
            .and_then(|f| f.tension_gauge());
        let params = sensor_params.for_finger(file_says);
        let s = Sensors::new(params, scenario.seed.wrapping_add(fi as u64))
            .map_err(|e| err(HandSimError::new(fi, &fs.name, e).into()))?;
        sensors.push(s);
    }
    let mut configs = Vec::with_capacity(scenario.fingers.len());
    for (fi, fs) in scenario.fingers.iter().enumerate() {
        let finger = scenario
            .hand
            .finger(&fs.name)
            .ok_or_else(|| RunError::Inconsistent {
                what: format!("finger `{}` is not in the hand", fs.name),
            })?;
        configs.push((finger, scenario.controller_config(index, fi)));
    }
    let controller = HandController::from_fingers(configs.iter().map(|(f, c)| (*f, c)))
        .map_err(|e| err(e.into()))?;
    ClosedLoop::new(sim, sensors, controller, 1.0 / scenario.control_rate_hz).map_err(err)
}

/// Writes the inputs of run `index` of `scenario` at time `t` (s) into `cl`: each finger's
/// setpoint from its waveforms (q_d in stiffness mode, τ_ref in torque mode; joints without
/// a waveform get 0) and the external torque of the disturbances active at `t`. This is what
/// [`run`] does before every tick; a loop stepped by hand ([`closed_loop`]) calls it to
/// follow the file. No allocation.
///
/// # Errors
/// [`RunError::Loop`] if a disturbance torque is not finite (the file's validation prevents
/// it).
pub fn apply_inputs(
    scenario: &Scenario,
    index: usize,
    cl: &mut ClosedLoop,
    t: f64,
) -> Result<(), RunError> {
    let label = scenario.runs.get(index).map_or("", |r| r.label.as_str());
    let mut external = [0.0; MAX_JOINTS];
    for (fi, fs) in scenario.fingers.iter().enumerate() {
        let n = fs.joints.len();
        let Some(setpoint) = cl.setpoints_mut().get_mut(fi) else {
            continue;
        };
        for (j, w) in fs.setpoints.iter().enumerate().take(n) {
            let v = w.as_ref().map_or(0.0, |w| w.at(t));
            match fs.mode {
                Mode::Stiffness => setpoint.q_d[j] = v,
                Mode::Torque => setpoint.tau[j] = v,
            }
        }
        // The lower tension bound of the schedule at t (a step is applied on the first tick
        // at or after its time; no allocation, checked at load).
        if !fs.f_min_steps.is_empty() {
            let f_min = (fs.f_min_steps.iter().rev())
                .find(|(ts, _)| t >= *ts)
                .map_or(fs.bounds.f_min(), |&(_, f)| f);
            if let Some(c) = cl.controller_mut().finger_mut(fi)
                && c.distributor().bounds().f_min() != f_min
            {
                let bounds = sinew_core::TensionBounds::new(f_min, fs.bounds.f_max())
                    .map_err(|e| loop_error(label, sinew_control::ControlError::from(e).into()))?;
                c.set_bounds(bounds)
                    .map_err(|e| loop_error(label, e.into()))?;
            }
        }
        external[..n].fill(0.0);
        for d in scenario.disturbances.iter().filter(|d| d.finger == fi) {
            if t >= d.start_s && t < d.end_s {
                external[d.joint] += d.torque_nm;
            }
        }
        if let Some(finger) = cl.sim_mut().fingers_mut().get_mut(fi) {
            finger
                .set_external_torque(&external[..n])
                .map_err(|e| loop_error(label, HandSimError::new(fi, &fs.name, e).into()))?;
        }
    }
    Ok(())
}

/// Runs run `index` of `scenario`. `progress` is called with the fraction done (0..=1) about
/// a hundred times.
pub fn run(
    scenario: &Scenario,
    index: usize,
    progress: &mut dyn FnMut(f64),
) -> Result<RunTrace, RunError> {
    run_reusing(scenario, index, None, progress)
}

/// [`run`], recording into the sample buffers of `previous` (an earlier trace, e.g. of the
/// same scenario) instead of fresh ones: repeated runs then touch no new memory while they
/// record, as a real-time loop with preallocated logs would. The returned trace holds only
/// this run's samples.
pub fn run_reusing(
    scenario: &Scenario,
    index: usize,
    previous: Option<RunTrace>,
    progress: &mut dyn FnMut(f64),
) -> Result<RunTrace, RunError> {
    let mut spare: Vec<Vec<Sample>> = previous
        .map(|p| p.fingers.into_iter().map(|f| f.samples).collect())
        .unwrap_or_default();
    let spec = &scenario.runs[index];
    let ticks = (scenario.duration_s * scenario.control_rate_hz).round() as usize;
    let dt_control = 1.0 / scenario.control_rate_hz;
    let mut cl = closed_loop(scenario, index)?;

    let mut traces = Vec::with_capacity(scenario.fingers.len());
    for (fi, fs) in scenario.fingers.iter().enumerate() {
        // The earlier trace's buffer of this finger, if any, emptied; room for every tick.
        let mut samples = spare.get_mut(fi).map(std::mem::take).unwrap_or_default();
        samples.clear();
        samples.reserve(ticks);
        traces.push(FingerTrace {
            name: fs.name.clone(),
            joints: fs.joints.clone(),
            tendons: fs.tendons.clone(),
            mode: fs.mode,
            f_min: fs.bounds.f_min(),
            f_max: fs.bounds.f_max(),
            tension_gauge: cl.sensors()[fi].gauge(),
            position_integrator: spec.position_integrator[fi],
            samples,
        });
    }

    let report_every = (ticks / 100).max(1);
    for tick in 0..ticks {
        let t = tick as f64 * dt_control;
        apply_inputs(scenario, index, &mut cl, t)?;
        for (fi, (fs, trace)) in scenario.fingers.iter().zip(traces.iter_mut()).enumerate() {
            let n = fs.joints.len();
            let m = n + 1;
            let setpoint = &cl.setpoints()[fi];
            let mut sample = Sample::zeroed(t);
            match fs.mode {
                Mode::Stiffness => sample.q_d[..n].copy_from_slice(&setpoint.q_d[..n]),
                Mode::Torque => sample.tau_ref[..n].copy_from_slice(&setpoint.tau[..n]),
            }
            let finger = &cl.sim().fingers()[fi];
            let state = finger.state();
            sample.q[..n].copy_from_slice(&state.q[..n]);
            sample.x[..m].copy_from_slice(&state.x[..m]);
            sample.f_finger[..m].copy_from_slice(&finger.outputs().tension_finger[..m]);
            trace.samples.push(sample);
        }
        cl.tick().map_err(|e| loop_error(&spec.label, e))?;
        for (fi, trace) in traces.iter_mut().enumerate() {
            let (meas, command) = (&cl.measurements()[fi], &cl.commands()[fi]);
            let n = meas.joints;
            let m = n + 1;
            let Some(sample) = trace.samples.last_mut() else {
                continue;
            };
            sample.tau_d[..n].copy_from_slice(command.tau_d());
            sample.f_d[..m].copy_from_slice(command.f_d());
            sample.x_d[..m].copy_from_slice(command.x_d());
            sample.alpha = command.alpha();
            sample.fault = command.fault().is_some();
            sample.f[..m].copy_from_slice(&meas.f[..m]);
            cl.sim().fingers()[fi]
                .model()
                .map()
                .apply(&sample.f[..m], &mut sample.tau[..n]);
        }
        if tick % report_every == 0 {
            progress(tick as f64 / ticks as f64);
        }
    }
    progress(1.0);
    Ok(RunTrace {
        controller: spec.controller.name(),
        label: spec.label.clone(),
        conduit_friction: spec.conduit_friction,
        tension_gauge: spec.tension_gauge,
        taut_guard: spec.taut_guard,
        fingers: traces,
    })
}
