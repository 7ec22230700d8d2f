//! Closed-loop runs of a [`Scenario`]: controllers from `sinew-control` ticking at the control
//! rate around the simulated fingers stepping at the physics rate.
//!
//! Per control tick and finger: read the sensors, evaluate the setpoint waveforms, tick the
//! [`FingerController`], record one [`Sample`], then step the physics with the commanded
//! actuator positions until the next tick. Everything is allocated before the loop (the
//! traces reserve one sample per tick), so the loop itself does not allocate.

use sinew_control::{FingerController, Measurement, Setpoint};
use sinew_core::{MAX_JOINTS, MAX_TENDONS};

use crate::nalgebra::Vector3;
use crate::scenario::{Mode, Scenario, ScenarioError};
use crate::{
    ChannelNoise, FingerChain, FingerModel, FingerParams, FingerSim, HardStop, SensorParams,
    SensorReadings, Sensors, SimError, StopParams, StopSide,
};

/// Why a run failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RunError {
    /// The scenario itself is invalid.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// Building or stepping the plant failed (e.g. a step above the stability bound).
    #[error("finger `{finger}`: {source}")]
    Sim {
        /// The finger.
        finger: String,
        /// The simulator's error.
        source: SimError,
    },
    /// The scenario does not match its hand (only if it was changed after validation).
    #[error("the scenario does not match its hand: {what}")]
    Inconsistent {
        /// What does not match.
        what: String,
    },
    /// A controller could not be built.
    #[error("finger `{finger}`, run `{run}`: {source}")]
    Control {
        /// The finger.
        finger: String,
        /// The run label.
        run: String,
        /// The controller's error.
        source: sinew_control::ControlError,
    },
}

/// One recorded control tick of one finger (SI units).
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
    /// One trace per finger.
    pub fingers: Vec<FingerTrace>,
}

struct FingerRig {
    sim: FingerSim,
    sensors: Sensors,
    controller: FingerController,
    readings: SensorReadings,
    n: usize,
    m: usize,
}

/// Wraps a simulator error with the finger's name (called only on the error path, so the
/// per-tick calls allocate nothing).
fn sim_error(finger: &str, source: SimError) -> RunError {
    RunError::Sim {
        finger: finger.to_string(),
        source,
    }
}

/// Default pre-tension of every tendon at start, as a fraction between f_min and f_max.
const PRETENSION_FRACTION: f64 = 0.1;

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
    let dt = 1.0 / scenario.physics_rate_hz;
    let substeps = (scenario.physics_rate_hz / scenario.control_rate_hz).round() as usize;
    let ticks = (scenario.duration_s * scenario.control_rate_hz).round() as usize;
    let dt_control = 1.0 / scenario.control_rate_hz;

    let mut rigs = Vec::new();
    let mut traces = Vec::new();
    for (fi, fs) in scenario.fingers.iter().enumerate() {
        let Some(finger) = scenario.hand.finger(&fs.name) else {
            return Err(RunError::Inconsistent {
                what: format!("finger `{}` is not in the hand", fs.name),
            });
        };
        let names: Vec<&str> = finger.joints().iter().map(String::as_str).collect();
        let chain = FingerChain::from_urdf(scenario.hand.robot(), &names)
            .map_err(|e| sim_error(&fs.name, e))?;
        let m = finger.tendons().len();
        let mut params = FingerParams::defaults(m);
        for (k, t) in finger.tendons().iter().enumerate() {
            if let Some(s) = t.stiffness {
                params.tendons[k].stiffness = s;
            }
            if let Some(d) = t.damping {
                params.tendons[k].damping = d;
            }
            if let Some(mu) = t.conduit_friction {
                params.conduits[k].coulomb = mu;
                params.conduits[k].static_friction = params.conduits[k].static_friction.max(mu);
            }
            if let Some(w) = t.wrap_angle {
                params.conduits[k].wrap_angle = w;
            }
        }
        for a in &mut params.actuators {
            if let Some(mass) = scenario.drives.mass_kg {
                a.mass = mass;
            }
            if let Some(hz) = scenario.drives.bandwidth_hz {
                a.bandwidth = 2.0 * std::f64::consts::PI * hz;
            }
        }
        if !spec.conduit_friction {
            params = params.without_conduit_friction();
        }
        for o in &fs.obstacles {
            let Some(body) = finger
                .joints()
                .get(o.joint)
                .and_then(|j| chain.body_index(j))
            else {
                return Err(RunError::Inconsistent {
                    what: format!(
                        "obstacle joint {} of finger `{}` is not in its chain",
                        o.joint, fs.name
                    ),
                });
            };
            params.hard_stops.push(HardStop {
                body,
                position: o.position_rad,
                side: if o.upper {
                    StopSide::Upper
                } else {
                    StopSide::Lower
                },
                params: StopParams::default(),
            });
        }
        let model = FingerModel::new(chain, finger.map().clone(), &params)
            .map_err(|e| sim_error(&fs.name, e))?;
        model.check_step(dt).map_err(|e| sim_error(&fs.name, e))?;
        let pretension =
            fs.bounds.f_min() + PRETENSION_FRACTION * (fs.bounds.f_max() - fs.bounds.f_min());
        let mut sim =
            FingerSim::new(model, &fs.initial_q, pretension).map_err(|e| sim_error(&fs.name, e))?;
        let g = scenario.gravity;
        sim.set_gravity(Vector3::new(g[0], g[1], g[2]))
            .map_err(|e| sim_error(&fs.name, e))?;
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
        };
        let sensors = Sensors::new(sensor_params, scenario.seed.wrapping_add(fi as u64))
            .map_err(|e| sim_error(&fs.name, e))?;
        let config = scenario.controller_config(index, fi);
        let controller =
            FingerController::new(finger.map(), &config).map_err(|source| RunError::Control {
                finger: fs.name.clone(),
                run: spec.label.clone(),
                source,
            })?;
        let n = finger.joints().len();
        rigs.push(FingerRig {
            sim,
            sensors,
            controller,
            readings: SensorReadings::default(),
            n,
            m,
        });
        // The earlier trace's buffer of this finger, if any, emptied; room for every tick.
        let mut samples = spare.get_mut(fi).map(std::mem::take).unwrap_or_default();
        samples.clear();
        samples.reserve(ticks);
        traces.push(FingerTrace {
            name: fs.name.clone(),
            joints: finger.joints().to_vec(),
            tendons: finger.tendons().iter().map(|t| t.name.clone()).collect(),
            mode: fs.mode,
            f_min: fs.bounds.f_min(),
            f_max: fs.bounds.f_max(),
            samples,
        });
    }

    // Prime the sensors with one step of the resting plant.
    for (rig, fs) in rigs.iter_mut().zip(&scenario.fingers) {
        let hold = rig.sim.state().x;
        rig.sim
            .step(dt, &hold[..rig.m])
            .map_err(|e| sim_error(&fs.name, e))?;
    }

    let report_every = (ticks / 100).max(1);
    for tick in 0..ticks {
        let t = tick as f64 * dt_control;
        for (fi, ((rig, fs), trace)) in rigs
            .iter_mut()
            .zip(&scenario.fingers)
            .zip(traces.iter_mut())
            .enumerate()
        {
            let (n, m) = (rig.n, rig.m);
            rig.sensors.read(&rig.sim, &mut rig.readings);
            let r = &rig.readings;
            let mut sample = Sample {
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
            };
            let mut value = [0.0; MAX_JOINTS];
            for (j, w) in fs.setpoints.iter().enumerate() {
                value[j] = w.as_ref().map_or(0.0, |w| w.at(t));
            }
            let setpoint = match fs.mode {
                Mode::Stiffness => {
                    sample.q_d = value;
                    Setpoint::position(&value[..n])
                }
                Mode::Torque => {
                    sample.tau_ref = value;
                    Setpoint::torque(&value[..n])
                }
            };
            let measurement = Measurement::from_slices(
                &r.joint_position[..n],
                &r.actuator_position[..m],
                &r.actuator_velocity[..m],
                &r.tension[..m],
            );
            let (Ok(setpoint), Ok(measurement)) = (setpoint, measurement) else {
                // Sizes come from the same finger; a mismatch cannot happen. Hold position.
                continue;
            };
            let mut external = [0.0; MAX_JOINTS];
            for d in scenario.disturbances.iter().filter(|d| d.finger == fi) {
                if t >= d.start_s && t < d.end_s {
                    external[d.joint] += d.torque_nm;
                }
            }
            rig.sim
                .set_external_torque(&external[..n])
                .map_err(|e| sim_error(&fs.name, e))?;
            let command = rig.controller.tick(&measurement, &setpoint);
            let mut x_d = [0.0; MAX_TENDONS];
            x_d[..m].copy_from_slice(command.x_d());
            sample.tau_d[..n].copy_from_slice(command.tau_d());
            sample.f_d[..m].copy_from_slice(command.f_d());
            sample.alpha = command.alpha();
            sample.fault = command.fault().is_some();
            let state = rig.sim.state();
            sample.q[..n].copy_from_slice(&state.q[..n]);
            sample.x[..m].copy_from_slice(&state.x[..m]);
            sample.f[..m].copy_from_slice(&r.tension[..m]);
            sample.f_finger[..m].copy_from_slice(&rig.sim.outputs().tension_finger[..m]);
            rig.sim
                .model()
                .map()
                .apply(&sample.f[..m], &mut sample.tau[..n]);
            sample.x_d = x_d;
            trace.samples.push(sample);
            for _ in 0..substeps {
                rig.sim
                    .step(dt, &x_d[..m])
                    .map_err(|e| sim_error(&fs.name, e))?;
            }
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
        fingers: traces,
    })
}
