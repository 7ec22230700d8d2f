//! The closed loop of a hand: the simulated plant ([`HandSim`]), its [`Sensors`] and a
//! [`HandController`], ticked at the control rate with physics substeps.
//!
//! One [`tick`](ClosedLoop::tick), per finger: read the sensors into the finger's
//! [`Measurement`] (q, x, ẋ and the sensed tensions f, eqs. 15–22), tick the controller with
//! the finger's [`Setpoint`], then step the physics `substeps` times with the commanded
//! actuator positions x_d held (zero-order hold). Everything is allocated at construction;
//! a tick never allocates (but on the error path) and never panics.

use crate::ForHand;
use sinew_control::{
    ControlError, ControllerConfig, DefaultGains, DriveStiffness, FingerDescription,
    HandController, JointPiGains, JointSpaceGains, LawKind, Measurement, Setpoint, TendonPiGains,
    TensionLaw, table_i,
};
use sinew_core::{FixedVector, TendonMap, TensionBounds};
use sinew_sim::{
    ActuatorParams, FingerStart, HandModel, HandSim, HandSimError, PlantOptions, SensorParams,
    SensorReadings, Sensors, SimError, TendonVector,
};
use sinew_urdf::{Finger, Hand};

use crate::metrics::TensionMeter;

/// Most physics steps per control tick.
pub const MAX_SUBSTEPS: usize = 100_000;

/// Why a closed loop could not be built or ticked.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LoopError {
    /// The plant could not be built or stepped.
    #[error(transparent)]
    Sim(#[from] HandSimError),
    /// A controller could not be built or re-configured.
    #[error(transparent)]
    Control(#[from] ControlError),
    /// The parts do not fit together (finger counts, joint counts, rates).
    #[error("the closed loop's parts do not fit: {what}")]
    Mismatch {
        /// What does not fit.
        what: String,
    },
}

/// How [`ClosedLoop::for_hand`] controls every finger.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopOptions {
    /// Control period Δt, s (default 1 ms, an **assumption**); a whole multiple of the
    /// physics step.
    pub control_period: f64,
    /// The tension law of every finger (default the joint-space law, eq. 22).
    pub law: LawKind,
    /// Sensor imperfections of every finger (default ideal), and where their tension gauges
    /// sit: `sensors.tension_gauge` for every finger when set, else each finger's hand file
    /// ([`sinew_urdf::Finger::tension_gauge`]), else the actuator side.
    pub sensors: SensorParams,
    /// Seed of the sensor noise; finger i uses `seed + i`.
    pub seed: u64,
}

impl Default for LoopOptions {
    fn default() -> Self {
        Self {
            control_period: sinew_control::DEFAULT_PERIOD,
            law: LawKind::JointSpace,
            sensors: SensorParams::default(),
            seed: 0,
        }
    }
}

/// Where a controller's default gains come from (`gain_defaults = "derived"` or
/// `"table_i"` in scenario files).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize)]
#[serde(try_from = "String")]
pub enum GainSource {
    /// Derived from the finger's tendon map, bounds, tendon stiffness and control period
    /// (`docs/controllers.md`, "Default gains for any finger"). The default of
    /// [`ClosedLoop::for_hand`].
    #[default]
    Derived,
    /// The paper's Table I (Robonaut-2's index finger, converted to SI,
    /// [`sinew_control::table_i`]); vector gains take Table I's value on every joint. The
    /// default of scenario files, whose meaning it keeps.
    TableI,
}

impl GainSource {
    /// Every source's name.
    pub const NAMES: [&'static str; 2] = ["derived", "table_i"];

    /// The name in scenario files and Python (`gains=`): `derived` or `table_i`.
    pub fn name(self) -> &'static str {
        match self {
            GainSource::Derived => Self::NAMES[0],
            GainSource::TableI => Self::NAMES[1],
        }
    }
}

impl std::fmt::Display for GainSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Scenario files read the name through [`FromStr`](std::str::FromStr).
impl TryFrom<String> for GainSource {
    type Error = sinew_core::UnknownName;

    fn try_from(s: String) -> Result<Self, Self::Error> {
        s.parse()
    }
}

/// The source called `name` ([`GainSource::name`]); the error lists the accepted names.
impl std::str::FromStr for GainSource {
    type Err = sinew_core::UnknownName;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        [GainSource::Derived, GainSource::TableI]
            .into_iter()
            .find(|g| g.name() == s)
            .ok_or(sinew_core::UnknownName::new("gain source", &Self::NAMES))
    }
}

/// What a finger's default gains are derived from, besides its tendon map and bounds: the
/// hand file's tendon attributes (or their defaults), the drive, the control period and the
/// workspace of a guided finger. An owned [`FingerDescription`]; the derivation itself is
/// [`sinew_control::default_config`] / [`sinew_control::derive_defaults`], which every path
/// (the scenario runner, [`ClosedLoop::for_hand`], the hardware loop, the Python package)
/// calls through [`GainInputs::controller_config`] / [`GainInputs::derive`].
#[derive(Debug, Clone, PartialEq)]
pub struct GainInputs {
    /// Each tendon's own axial stiffness, N/m ([`sinew_urdf::Tendon::stiffness_or_default`]).
    /// The drive is put in series by the derivation
    /// ([`sinew_control::series_stiffness`]).
    pub tendon_stiffness: Vec<f64>,
    /// Each tendon's conduit's largest tension ratio e^{μ_s Θ}
    /// ([`sinew_urdf::Tendon::conduit_ratio`]). It sizes the position integrator's range.
    pub conduit_ratio: Vec<f64>,
    /// Whether the conduits have friction (off: the ratios are not used).
    pub conduit_friction: bool,
    /// The drive behind every tendon.
    pub drive: DriveStiffness,
    /// Control period, s.
    pub period: f64,
    /// For a finger with guide sites: its tendon maps at the postures the defaults are sized
    /// over ([`sinew_control::workspace_maps`], [`DefaultGains::derive_over`]); empty for a
    /// finger with constant arms.
    pub workspace: Vec<TendonMap>,
}

/// How stiff the simulated drive `drive` is, as the derived gains see it
/// ([`ActuatorParams::static_stiffness`]: none for a position loop with integral action).
pub fn drive_stiffness(drive: &ActuatorParams) -> DriveStiffness {
    DriveStiffness::from_stiffness(drive.static_stiffness())
}

impl GainInputs {
    /// The inputs for `finger` of a hand file (its tendons' `stiffness` and conduits, or the
    /// defaults; its workspace when it has guide sites) driven by `drive` (for a simulated
    /// drive, [`drive_stiffness`]), at control period `period`, with or without conduit
    /// friction.
    pub fn of_finger(
        finger: &Finger,
        drive: DriveStiffness,
        period: f64,
        conduit_friction: bool,
    ) -> Self {
        let tendons = finger.tendons();
        Self {
            tendon_stiffness: tendons.iter().map(|t| t.stiffness_or_default()).collect(),
            conduit_ratio: tendons.iter().map(|t| t.conduit_ratio()).collect(),
            conduit_friction,
            drive,
            period,
            workspace: match finger.routing() {
                Some(routing) => {
                    sinew_control::workspace_maps(finger.map(), routing, finger.joint_limits())
                }
                None => Vec::new(),
            },
        }
    }

    /// The finger with tendon map `map` and `bounds` on these inputs, as the derivation
    /// takes it.
    pub fn description<'a>(
        &'a self,
        map: &'a TendonMap,
        bounds: TensionBounds,
    ) -> FingerDescription<'a> {
        FingerDescription {
            map,
            bounds,
            tendon_stiffness: &self.tendon_stiffness,
            conduit_ratio: &self.conduit_ratio,
            conduit_friction: self.conduit_friction,
            drive: self.drive,
            period: self.period,
            workspace: &self.workspace,
        }
    }

    /// The default configuration of a controller for `map` with `bounds` on these inputs
    /// ([`sinew_control::default_config`]): the stiffness law with the derived K and position
    /// integrator, and the tension law `law` with the derived gains, at these inputs' period.
    /// From a hand file alone ([`GainInputs::of_finger`]) this needs no plant model.
    ///
    /// # Errors
    /// [`ControlError`] if the gains cannot be derived for this finger.
    pub fn controller_config(
        &self,
        map: &TendonMap,
        bounds: TensionBounds,
        law: LawKind,
    ) -> Result<ControllerConfig, ControlError> {
        sinew_control::default_config(&self.description(map, bounds), law)
    }

    /// The derived defaults for `map` with `bounds` on these inputs
    /// ([`sinew_control::derive_defaults`]).
    ///
    /// # Errors
    /// [`ControlError`] if they cannot be derived for this finger.
    pub fn derive(
        &self,
        map: &TendonMap,
        bounds: TensionBounds,
    ) -> Result<DefaultGains, ControlError> {
        sinew_control::derive_defaults(&self.description(map, bounds))
    }
}

/// The default tension law `kind` for a finger with tendon map `map` and `bounds`: Table I
/// (PI baselines: Table I's proportional gains, integral time 0.1 s) or derived
/// ([`DefaultGains`]).
///
/// # Errors
/// [`ControlError`] if the gains cannot be derived for this finger.
pub fn default_law(
    kind: LawKind,
    source: GainSource,
    map: &TendonMap,
    bounds: TensionBounds,
    inputs: &GainInputs,
) -> Result<TensionLaw, ControlError> {
    match source {
        GainSource::Derived => Ok(inputs.derive(map, bounds)?.law(kind)),
        GainSource::TableI => Ok(table_i_law(kind)),
    }
}

/// [`default_law`] for a caller that already holds the finger's derivation `derived`
/// ([`GainInputs::derive`]'s result): its error counts only for [`GainSource::Derived`].
///
/// # Errors
/// The derivation's [`ControlError`], for [`GainSource::Derived`].
pub fn default_law_from(
    kind: LawKind,
    source: GainSource,
    derived: &Result<DefaultGains, ControlError>,
) -> Result<TensionLaw, ControlError> {
    match source {
        GainSource::Derived => Ok(derived.as_ref().map_err(Clone::clone)?.law(kind)),
        GainSource::TableI => Ok(table_i_law(kind)),
    }
}

/// The law `kind` with Table I's gains (the PI baselines: its proportional gains, integral
/// time 0.1 s).
fn table_i_law(kind: LawKind) -> TensionLaw {
    let ts = table_i::tendon_space_gains();
    let js = table_i::joint_space_gains();
    match kind {
        LawKind::TendonSpace => TensionLaw::TendonSpace(ts),
        LawKind::TendonPi => TensionLaw::TendonPi(TendonPiGains {
            k_p: ts.k_p,
            k_i: ts.k_p / 0.1,
            k_d: 0.0,
            windup: 0.02,
        }),
        LawKind::JointPi => TensionLaw::JointPi(JointPiGains {
            k_p: FixedVector::from_slice(&[js.k_p[0]]),
            k_p_internal: js.k_p_internal,
            k_i: FixedVector::from_slice(&[js.k_p[0] / 0.1]),
            k_i_internal: js.k_p_internal / 0.1,
            k_d: 0.0,
            windup_joint: 2.0,
            windup_internal: 0.02,
        }),
        _ => TensionLaw::JointSpace(JointSpaceGains {
            k_p: FixedVector::from_slice(&[js.k_p[0]]),
            ..js
        }),
    }
}

/// The default stiffness diag K of eq. 13 for a finger, N·m/rad (always derived from the
/// finger, [`DefaultGains::stiffness`]: Table I's K is for the three joints of R2's index
/// finger only).
///
/// # Errors
/// [`ControlError`] if it cannot be derived for this finger.
pub fn default_stiffness(
    map: &TendonMap,
    bounds: TensionBounds,
    inputs: &GainInputs,
) -> Result<Vec<f64>, ControlError> {
    Ok(inputs.derive(map, bounds)?.stiffness().to_vec())
}

/// A hand in closed loop: plant, sensors, controllers. See the module docs.
#[derive(Debug, Clone)]
pub struct ClosedLoop {
    sim: HandSim,
    sensors: Vec<Sensors>,
    readings: Vec<SensorReadings>,
    controller: HandController,
    measurements: Vec<Measurement>,
    setpoints: Vec<Setpoint>,
    commands: Vec<TendonVector>,
    substeps: usize,
    period: f64,
    ticks: u64,
}

impl ClosedLoop {
    /// The closed loop of `sim` with one [`Sensors`] and one controller of `controller` per
    /// finger (same order and joint counts), ticked every `control_period` seconds (a whole
    /// multiple of the physics step, at most [`MAX_SUBSTEPS`] steps).
    ///
    /// The plant is stepped once at rest (the actuators holding) so that the first reading
    /// has tensions; the setpoints start at zero (q_d = 0, τ = 0).
    ///
    /// # Errors
    /// [`LoopError::Mismatch`] when the parts do not fit; [`LoopError::Sim`] if the first
    /// step fails.
    pub fn new(
        mut sim: HandSim,
        sensors: Vec<Sensors>,
        controller: HandController,
        control_period: f64,
    ) -> Result<Self, LoopError> {
        let fingers = sim.fingers().len();
        let mismatch = |what: String| Err(LoopError::Mismatch { what });
        if sensors.len() != fingers || controller.len() != fingers {
            return mismatch(format!(
                "{fingers} simulated fingers, {} sensor sets, {} controllers (give one of each per finger)",
                sensors.len(),
                controller.len()
            ));
        }
        for (i, f) in sim.fingers().iter().enumerate() {
            let n = f.model().joints();
            let c = controller.finger(i).map_or(0, |c| c.joints());
            if n != c {
                return mismatch(format!(
                    "finger `{}` has {n} joints in the plant but {c} in its controller",
                    sim.names()[i]
                ));
            }
        }
        let ratio = control_period / sim.dt();
        let substeps = ratio.round();
        if !(control_period.is_finite() && substeps >= 1.0)
            || (ratio - substeps).abs() > 1e-6 * ratio
            || substeps > MAX_SUBSTEPS as f64
        {
            return mismatch(format!(
                "the control period {control_period} s must be a whole multiple (1 to {MAX_SUBSTEPS}) of the physics step {} s",
                sim.dt()
            ));
        }
        // The holding command is also the command buffer the ticks overwrite.
        let hold: Vec<TendonVector> = sim.fingers().iter().map(|f| f.state().x).collect();
        sim.step(&hold)?;
        let measurements = controller.measurement_buffer();
        let setpoints = controller.setpoint_buffer();
        Ok(Self {
            readings: vec![SensorReadings::default(); fingers],
            sim,
            sensors,
            controller,
            measurements,
            setpoints,
            commands: hold,
            substeps: substeps as usize,
            period: control_period,
            ticks: 0,
        })
    }

    /// The closed loop of every finger of `hand` with the plant of `plant`, each finger
    /// starting at rest at q = 0 with the default pre-tension
    /// ([`FingerStart::at_rest`]) and controlled in stiffness mode by `options.law` with
    /// the defaults derived for it from the hand file, `plant.drive` and
    /// `plant.conduit_friction` ([`GainInputs::of_finger`], [`sinew_control::default_config`])
    /// and the finger's bounds from the hand file.
    ///
    /// # Errors
    /// [`LoopError`] naming the finger.
    pub fn for_hand(
        hand: &Hand,
        plant: &PlantOptions,
        options: &LoopOptions,
    ) -> Result<Self, LoopError> {
        Self::for_hand_with(hand, plant, options, |_, config| Ok(config))
    }

    /// [`for_hand`](Self::for_hand), with each finger's default configuration passed through
    /// `configure(finger index, config)` first (to change gains, mode or bounds per finger).
    ///
    /// # Errors
    /// [`LoopError`] naming the finger.
    pub fn for_hand_with(
        hand: &Hand,
        plant: &PlantOptions,
        options: &LoopOptions,
        mut configure: impl FnMut(usize, ControllerConfig) -> Result<ControllerConfig, ControlError>,
    ) -> Result<Self, LoopError> {
        let model = HandModel::from_hand(hand, plant)?;
        let mut configs = Vec::with_capacity(hand.fingers().len());
        for (i, (finger, fm)) in hand.fingers().iter().zip(model.fingers()).enumerate() {
            let named = |e: ControlError| ControlError::Finger {
                finger: finger.name().to_string(),
                source: Box::new(e),
            };
            let inputs = GainInputs::of_finger(
                finger,
                drive_stiffness(&plant.drive),
                options.control_period,
                plant.conduit_friction,
            );
            let config = inputs
                .controller_config(fm.map(), finger.bounds(), options.law)
                .map_err(named)?;
            configs.push(configure(i, config).map_err(named)?);
        }
        let starts: Vec<FingerStart> = hand
            .fingers()
            .iter()
            .zip(&configs)
            .map(|(f, c)| FingerStart::at_rest(f.joints().len(), c.bounds))
            .collect();
        let sim = HandSim::from_model(model, &starts)?;
        let sensors = (hand.fingers().iter().enumerate())
            .map(|(i, f)| {
                let params = options.sensors.for_finger(f.tension_gauge());
                Sensors::new(params, options.seed.wrapping_add(i as u64))
            })
            .collect::<Result<Vec<_>, SimError>>()
            .map_err(|e| HandSimError::new(0, "", e))?;
        let controller = HandController::for_hand(hand, &configs)?;
        Self::new(sim, sensors, controller, options.control_period)
    }

    /// One control tick (see the module docs): [`control`](Self::control), then
    /// [`substeps`](Self::substeps) × [`step_plant`](Self::step_plant). No allocation but on
    /// the error path.
    ///
    /// # Errors
    /// [`LoopError::Sim`] if a physics step fails (a non-finite state); the controllers'
    /// faults are not errors but part of their commands ([`commands`](Self::commands)).
    pub fn tick(&mut self) -> Result<(), LoopError> {
        self.control();
        for _ in 0..self.substeps {
            self.step_plant()?;
        }
        self.ticks += 1;
        Ok(())
    }

    /// The control half of a tick: read every finger's sensors into its [`Measurement`]
    /// (the tensions less the controller's gauge offsets, a hand file's `gauge_offset`s:
    /// [`HandController::correct_tensions`]), tick the controllers with the setpoints and hold their x_d for the physics. Does not
    /// advance time. For co-simulation, where another engine steps the joints (the Python
    /// package's MuJoCo bridge); [`tick`](Self::tick) is the usual call. No allocation.
    pub fn control(&mut self) {
        for (i, f) in self.sim.fingers().iter().enumerate() {
            let r = &mut self.readings[i];
            self.sensors[i].read(f, r);
            let meas = &mut self.measurements[i];
            let n = f.model().joints();
            let m = n + 1;
            meas.q[..n].copy_from_slice(&r.joint_position[..n]);
            meas.x[..m].copy_from_slice(&r.actuator_position[..m]);
            meas.x_dot[..m].copy_from_slice(&r.actuator_velocity[..m]);
            meas.f[..m].copy_from_slice(&r.tension[..m]);
            self.controller.correct_tensions(i, meas);
        }
        let commands = self.controller.tick(&self.measurements, &self.setpoints);
        for (c, cmd) in self.commands.iter_mut().zip(commands) {
            let x_d = cmd.x_d();
            c[..x_d.len()].copy_from_slice(x_d);
        }
    }

    /// One physics step of the plant with the held commands (the physics half of a tick;
    /// see [`control`](Self::control)). Does not count a tick. No allocation.
    ///
    /// # Errors
    /// [`LoopError::Sim`] if the step fails (a non-finite state).
    pub fn step_plant(&mut self) -> Result<(), LoopError> {
        self.sim.step(&self.commands)?;
        Ok(())
    }

    /// Counts one control tick done by hand ([`control`](Self::control) and
    /// [`substeps`](Self::substeps) plant steps), so that [`time`](Self::time) advances.
    pub fn count_tick(&mut self) {
        self.ticks += 1;
    }

    /// Per finger, a setpoint for every joint at `fraction` of its way from its lower to its
    /// upper URDF limit, or `fraction` rad for a continuous joint (or one without a range).
    pub fn range_targets(&self, fraction: f64) -> Vec<Vec<f64>> {
        self.sim
            .fingers()
            .iter()
            .map(|f| {
                let chain = f.model().chain();
                (0..chain.joints())
                    .map(|i| {
                        chain
                            .joint_limits(i)
                            .map_or(fraction, |(lo, hi)| lo + fraction * (hi - lo))
                    })
                    .collect()
            })
            .collect()
    }

    /// One [`TensionMeter`] per finger, for the bounds its controller distributes within.
    pub fn tension_meters(&self) -> Vec<TensionMeter> {
        (0..self.controller.len())
            .filter_map(|i| self.controller.finger(i))
            .map(|c| {
                let b = c.distributor().bounds();
                TensionMeter::new(b.f_min(), b.f_max())
            })
            .collect()
    }

    /// Records the tensions read on the last tick, at time `t`, into `meters` (one per
    /// finger, [`tension_meters`](Self::tension_meters)). No allocation.
    pub fn record_tensions(&self, t: f64, meters: &mut [TensionMeter]) {
        for (meter, m) in meters.iter_mut().zip(&self.measurements) {
            meter.record(t, m.f());
        }
    }

    /// Sets finger `finger`'s joint setpoint q_d (rad; stiffness and impedance modes).
    ///
    /// # Errors
    /// [`LoopError::Mismatch`] for an unknown finger or a wrong length.
    pub fn set_position(&mut self, finger: usize, q_d: &[f64]) -> Result<(), LoopError> {
        let s = self.setpoint_mut(finger, q_d.len())?;
        s.q_d[..q_d.len()].copy_from_slice(q_d);
        Ok(())
    }

    /// Sets finger `finger`'s torque setpoint (N·m; τ_d in torque mode, else feed-forward).
    ///
    /// # Errors
    /// [`LoopError::Mismatch`] for an unknown finger or a wrong length.
    pub fn set_torque(&mut self, finger: usize, tau: &[f64]) -> Result<(), LoopError> {
        let s = self.setpoint_mut(finger, tau.len())?;
        s.tau[..tau.len()].copy_from_slice(tau);
        Ok(())
    }

    fn setpoint_mut(&mut self, finger: usize, len: usize) -> Result<&mut Setpoint, LoopError> {
        let names = self.sim.names();
        match self.setpoints.get_mut(finger) {
            Some(s) if s.joints == len => Ok(s),
            Some(s) => Err(LoopError::Mismatch {
                what: format!(
                    "finger `{}` has {} joints; {len} setpoint values given",
                    names[finger], s.joints
                ),
            }),
            None => Err(LoopError::Mismatch {
                what: format!("no finger {finger}; the hand has {}", names.len()),
            }),
        }
    }

    /// The setpoints, one per finger, to write in place between ticks.
    pub fn setpoints_mut(&mut self) -> &mut [Setpoint] {
        &mut self.setpoints
    }

    /// The setpoints, one per finger.
    pub fn setpoints(&self) -> &[Setpoint] {
        &self.setpoints
    }

    /// What the controllers read on the last tick, one per finger.
    pub fn measurements(&self) -> &[Measurement] {
        &self.measurements
    }

    /// The controllers' commands of the last tick (x_d, f_d, τ_d, α, faults), one per finger.
    pub fn commands(&self) -> &[sinew_control::Command] {
        self.controller.commands()
    }

    /// The sensors, one per finger ([`Sensors::gauge`] says which tension each reads).
    pub fn sensors(&self) -> &[Sensors] {
        &self.sensors
    }

    /// The sensors, mutable: to give the simulated gauges their own offsets
    /// ([`Sensors::with_tension_offsets`], the plant's truth; the hand file's
    /// `gauge_offset`s are what the controller takes out).
    pub fn sensors_mut(&mut self) -> &mut [Sensors] {
        &mut self.sensors
    }

    /// The plant.
    pub fn sim(&self) -> &HandSim {
        &self.sim
    }

    /// The plant, mutable (external torques, stops, state).
    pub fn sim_mut(&mut self) -> &mut HandSim {
        &mut self.sim
    }

    /// The hand controller.
    pub fn controller(&self) -> &HandController {
        &self.controller
    }

    /// The hand controller, mutable (gains, laws, bounds between ticks).
    pub fn controller_mut(&mut self) -> &mut HandController {
        &mut self.controller
    }

    /// Physics steps per control tick.
    pub fn substeps(&self) -> usize {
        self.substeps
    }

    /// The control period, s.
    pub fn control_period(&self) -> f64 {
        self.period
    }

    /// Control ticks so far.
    pub fn ticks(&self) -> u64 {
        self.ticks
    }

    /// Time of the next tick, s: ticks × control period (the priming step is not counted).
    pub fn time(&self) -> f64 {
        self.ticks as f64 * self.period
    }
}
