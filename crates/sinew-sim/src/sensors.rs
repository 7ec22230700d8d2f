//! Sensors of a finger as the controllers see them (Sec. IV-A): tendon tension from a strain
//! gauge on the actuator side of the conduit (or its finger side, [`TensionGauge`]), actuator
//! position and velocity, joint position;
//! each with optional Gaussian noise, a constant bias and quantisation, drawn from a seeded
//! [`Rng`] so that runs are deterministic for a seed.

use sinew_core::MAX_TENDONS;

use crate::SimError;
use crate::chain::MAX_ACTUATED;
use crate::finger_sim::FingerSim;
use crate::rng::Rng;

/// Imperfections of one sensor channel: reading = quantise(true + bias + σ·N(0, 1)).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ChannelNoise {
    /// Standard deviation σ of white Gaussian noise (channel units, ≥ 0).
    pub std_dev: f64,
    /// Constant bias (channel units).
    pub bias: f64,
    /// Quantisation step (channel units; 0 = none).
    pub quantum: f64,
}

impl ChannelNoise {
    fn validate(&self, what: &str) -> Result<(), SimError> {
        for (name, v) in [("std_dev", self.std_dev), ("quantum", self.quantum)] {
            if !(v >= 0.0) || !v.is_finite() {
                return Err(SimError::BadParameter {
                    what: format!("{what} sensor {name}"),
                    value: v,
                    expected: "finite and ≥ 0",
                });
            }
        }
        if !self.bias.is_finite() {
            return Err(SimError::BadParameter {
                what: format!("{what} sensor bias"),
                value: self.bias,
                expected: "finite",
            });
        }
        Ok(())
    }

    #[inline]
    fn apply(&self, v: f64, rng: &mut Rng) -> f64 {
        let mut r = v + self.bias;
        if self.std_dev > 0.0 {
            r += self.std_dev * rng.normal();
        }
        if self.quantum > 0.0 {
            r = (r / self.quantum).round() * self.quantum;
        }
        r
    }
}

pub use sinew_urdf::TensionGauge;

/// Noise of every channel of a finger (all ideal by default), and where the tension gauges
/// sit.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SensorParams {
    /// Tension, N.
    pub tension: ChannelNoise,
    /// Actuator position, m.
    pub actuator_position: ChannelNoise,
    /// Actuator velocity, m/s.
    pub actuator_velocity: ChannelNoise,
    /// Joint position, rad.
    pub joint_position: ChannelNoise,
    /// Which side of the conduit the tension channel reads. `None` (the default): as the
    /// hand file says for the finger ([`sinew_urdf::Finger::tension_gauge`], applied by
    /// [`SensorParams::for_finger`]), else the actuator side.
    pub tension_gauge: Option<TensionGauge>,
}

impl SensorParams {
    /// These parameters for a finger whose hand file says its gauges sit at `file_says`
    /// ([`sinew_urdf::Finger::tension_gauge`]): a gauge side set here wins, else the file's.
    pub fn for_finger(self, file_says: Option<TensionGauge>) -> Self {
        Self {
            tension_gauge: self.tension_gauge.or(file_says),
            ..self
        }
    }

    /// The side the tension channel reads: [`tension_gauge`](Self::tension_gauge), else the
    /// actuator side.
    pub fn gauge(&self) -> TensionGauge {
        self.tension_gauge.unwrap_or_default()
    }
}

/// One set of readings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorReadings {
    /// Tensions at the gauges ([`TensionGauge`]; by default the actuator side of each
    /// conduit), N.
    pub tension: [f64; MAX_TENDONS],
    /// Actuator positions, m.
    pub actuator_position: [f64; MAX_TENDONS],
    /// Actuator velocities, m/s.
    pub actuator_velocity: [f64; MAX_TENDONS],
    /// Joint positions, rad.
    pub joint_position: [f64; MAX_ACTUATED],
}

impl Default for SensorReadings {
    fn default() -> Self {
        Self {
            tension: [0.0; MAX_TENDONS],
            actuator_position: [0.0; MAX_TENDONS],
            actuator_velocity: [0.0; MAX_TENDONS],
            joint_position: [0.0; MAX_ACTUATED],
        }
    }
}

/// The sensors of one finger with their own seeded random stream.
#[derive(Debug, Clone)]
pub struct Sensors {
    params: SensorParams,
    rng: Rng,
    /// Per-tendon offsets of the tension gauges, N, added to `params.tension.bias`.
    tension_offsets: [f64; MAX_TENDONS],
}

impl Sensors {
    /// Sensors with the given imperfections, seeded with `seed`.
    pub fn new(params: SensorParams, seed: u64) -> Result<Self, SimError> {
        params.tension.validate("tension")?;
        params.actuator_position.validate("actuator position")?;
        params.actuator_velocity.validate("actuator velocity")?;
        params.joint_position.validate("joint position")?;
        Ok(Self {
            params,
            rng: Rng::new(seed),
            tension_offsets: [0.0; MAX_TENDONS],
        })
    }

    /// These sensors with a constant offset per tension gauge (tendon k's gauge reads
    /// f_k + bias + `offsets[k]`), N; tendons past `offsets.len()` get none. For a hand whose
    /// gauges are calibrated one by one (the identification's test plants).
    ///
    /// # Errors
    /// [`SimError::BadParameter`] for a non-finite offset or more than `MAX_TENDONS`.
    pub fn with_tension_offsets(mut self, offsets: &[f64]) -> Result<Self, SimError> {
        if offsets.len() > MAX_TENDONS {
            return Err(SimError::BadParameter {
                what: "number of tension-gauge offsets".to_string(),
                value: offsets.len() as f64,
                expected: "at most MAX_TENDONS",
            });
        }
        for (k, &o) in offsets.iter().enumerate() {
            if !o.is_finite() {
                return Err(SimError::BadParameter {
                    what: format!("tension-gauge offset of tendon {k} (N)"),
                    value: o,
                    expected: "finite",
                });
            }
        }
        self.tension_offsets = [0.0; MAX_TENDONS];
        self.tension_offsets[..offsets.len()].copy_from_slice(offsets);
        Ok(self)
    }

    /// The per-gauge offsets ([`with_tension_offsets`](Self::with_tension_offsets)), N.
    pub fn tension_offsets(&self) -> &[f64; MAX_TENDONS] {
        &self.tension_offsets
    }

    /// The side of the conduit the tension channel reads ([`SensorParams::gauge`]).
    pub fn gauge(&self) -> TensionGauge {
        self.params.gauge()
    }

    /// Ideal sensors (readings equal the true values).
    pub fn ideal() -> Self {
        Self {
            params: SensorParams::default(),
            rng: Rng::new(0),
            tension_offsets: [0.0; MAX_TENDONS],
        }
    }

    /// Reads the finger's sensors into `out` (no allocation). The tension channel reads the
    /// tension of the last step at the gauge ([`SensorParams::gauge`]).
    pub fn read(&mut self, sim: &FingerSim, out: &mut SensorReadings) {
        let m = sim.model().tendons();
        let n = sim.model().joints();
        let s = sim.state();
        let o = sim.outputs();
        let p = self.params;
        let gauge = match p.gauge() {
            TensionGauge::Actuator => &o.tension_actuator,
            TensionGauge::Finger => &o.tension_finger,
        };
        for k in 0..m {
            out.tension[k] = p
                .tension
                .apply(gauge[k] + self.tension_offsets[k], &mut self.rng);
            out.actuator_position[k] = p.actuator_position.apply(s.x[k], &mut self.rng);
            out.actuator_velocity[k] = p.actuator_velocity.apply(s.xd[k], &mut self.rng);
        }
        for i in 0..n {
            out.joint_position[i] = p.joint_position.apply(s.q[i], &mut self.rng);
        }
    }
}
