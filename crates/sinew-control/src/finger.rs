//! One finger's controller: a validated model built once, then ticked in real time.

use sinew_core::{
    Distribution, MAX_JOINTS, MAX_TENDONS, Method, RoutingEval, TendonMap, TendonRouting,
    TensionBounds, TensionDistributor,
};

use crate::Measurement;
use crate::{
    Command, ControlError, ControllerConfig, Fault, PositionIntegrator, SensorLimits, Setpoint,
    Signal, TensionLaw, TorqueLaw,
};

use crate::laws::{
    TorqueMode, eq13_desired_torque, eq18_tension_error, eq22_correction, eq22_torque_error,
};

use crate::LawKind;

/// Per-entry gains of the tension law, in the form the tick uses:
/// v = k_p ⊙ e + ip ⊙ i, with i = clamp(i + k_i ⊙ e Δt, ±windup).
#[derive(Debug, Clone, Copy, PartialEq)]
struct LawGains {
    kind: LawKind,
    k_d: f64,
    k_p: [f64; MAX_TENDONS],
    k_i: [f64; MAX_TENDONS],
    windup: [f64; MAX_TENDONS],
    /// true: the integrator is in error units and scaled by k_p (limited-range integrator).
    scaled_integrator: bool,
    integrating: bool,
}

fn check_scalar(gain: &'static str, value: f64) -> Result<f64, ControlError> {
    if !value.is_finite() {
        return Err(ControlError::NonFiniteGain {
            gain,
            index: 0,
            value,
        });
    }
    if value < 0.0 {
        return Err(ControlError::NegativeGain {
            gain,
            index: 0,
            value,
        });
    }
    Ok(value)
}

fn check_vec(
    gain: &'static str,
    values: &[f64],
    expected: usize,
) -> Result<[f64; MAX_TENDONS], ControlError> {
    // One value applies to every joint.
    if values.len() != expected && values.len() != 1 {
        return Err(ControlError::WrongGainCount {
            gain,
            len: values.len(),
            expected,
        });
    }
    let mut out = [0.0; MAX_TENDONS];
    for index in 0..expected {
        let value = values[if values.len() == 1 { 0 } else { index }];
        if !value.is_finite() {
            return Err(ControlError::NonFiniteGain { gain, index, value });
        }
        if value < 0.0 {
            return Err(ControlError::NegativeGain { gain, index, value });
        }
        out[index] = value;
    }
    Ok(out)
}

impl LawGains {
    fn from_law(law: &TensionLaw, n: usize) -> Result<Self, ControlError> {
        let mut g = LawGains {
            kind: LawKind::TendonSpace,
            k_d: 0.0,
            k_p: [0.0; MAX_TENDONS],
            k_i: [0.0; MAX_TENDONS],
            windup: [0.0; MAX_TENDONS],
            scaled_integrator: false,
            integrating: false,
        };
        let m = n + 1;
        match law {
            TensionLaw::TendonSpace(t) => {
                let k_p = check_scalar("k_p", t.k_p)?;
                g.k_d = check_scalar("k_d", t.k_d)?;
                g.k_p[..m].fill(k_p);
            }
            TensionLaw::JointSpace(j) => {
                g.kind = LawKind::JointSpace;
                g.k_p = check_vec("k_p", &j.k_p, n)?;
                g.k_p[n] = check_scalar("k_p_internal", j.k_p_internal)?;
                g.k_d = check_scalar("k_d", j.k_d)?;
                if let Some(int) = j.integrator {
                    let k_i = check_scalar("integrator.k_i", int.k_i)?;
                    let limit = check_scalar("integrator.limit", int.limit)?;
                    g.k_i[..n].fill(k_i);
                    g.windup[..n].fill(limit);
                    g.scaled_integrator = true;
                    g.integrating = true;
                }
            }
            TensionLaw::TendonPi(t) => {
                g.kind = LawKind::TendonPi;
                let k_p = check_scalar("k_p", t.k_p)?;
                let k_i = check_scalar("k_i", t.k_i)?;
                let windup = check_scalar("windup", t.windup)?;
                g.k_d = check_scalar("k_d", t.k_d)?;
                g.k_p[..m].fill(k_p);
                g.k_i[..m].fill(k_i);
                g.windup[..m].fill(windup);
                g.integrating = true;
            }
            TensionLaw::JointPi(j) => {
                g.kind = LawKind::JointPi;
                g.k_p = check_vec("k_p", &j.k_p, n)?;
                g.k_p[n] = check_scalar("k_p_internal", j.k_p_internal)?;
                g.k_i = check_vec("k_i", &j.k_i, n)?;
                g.k_i[n] = check_scalar("k_i_internal", j.k_i_internal)?;
                g.k_d = check_scalar("k_d", j.k_d)?;
                let wj = check_scalar("windup_joint", j.windup_joint)?;
                g.windup[..n].fill(wj);
                g.windup[n] = check_scalar("windup_internal", j.windup_internal)?;
                g.integrating = true;
            }
        }
        Ok(g)
    }
}

/// The torque-law gains: diag(K) and diag(D).
#[derive(Debug, Clone, Copy, PartialEq)]
struct TorqueGains {
    mode: TorqueMode,
    stiffness: [f64; MAX_JOINTS],
    damping: [f64; MAX_JOINTS],
}

/// Checks a position integrator's gains (finite, ≥ 0).
fn check_position_integrator(
    integrator: Option<PositionIntegrator>,
) -> Result<Option<PositionIntegrator>, ControlError> {
    if let Some(p) = integrator {
        check_scalar("position_integrator.rate", p.rate)?;
        check_scalar("position_integrator.limit", p.limit)?;
    }
    Ok(integrator)
}

impl TorqueGains {
    fn from_law(law: &TorqueLaw, n: usize) -> Result<Self, ControlError> {
        let mut g = TorqueGains {
            mode: TorqueMode::Torque,
            stiffness: [0.0; MAX_JOINTS],
            damping: [0.0; MAX_JOINTS],
        };
        match law {
            TorqueLaw::Stiffness { stiffness } => {
                g.mode = TorqueMode::Stiffness;
                g.stiffness
                    .copy_from_slice(&check_vec("stiffness", stiffness, n)?[..MAX_JOINTS]);
            }
            TorqueLaw::Impedance { stiffness, damping } => {
                g.mode = TorqueMode::Impedance;
                g.stiffness
                    .copy_from_slice(&check_vec("stiffness", stiffness, n)?[..MAX_JOINTS]);
                g.damping
                    .copy_from_slice(&check_vec("damping", damping, n)?[..MAX_JOINTS]);
            }
            TorqueLaw::Torque => {}
        }
        Ok(g)
    }
}

/// The controller of one finger (Sec. III): a torque law (stiffness eq. 13, impedance or
/// torque mode), the tension distribution of Sec. II, and a tension law (tendon-space eq. 18,
/// joint-space eq. 22, or a PI baseline), producing actuator position commands x_d.
///
/// Built once with [`FingerController::new`]; [`tick`](Self::tick) is the real-time call:
/// it never allocates and never panics, and bad readings give a fault and a holding command.
/// All setters validate, never allocate, and leave the controller unchanged on error.
#[derive(Debug, Clone)]
pub struct FingerController {
    e: Engine,
    cmd: Command,
}

/// Everything of a [`FingerController`] but its own command buffer, so that a tick can
/// write into a caller's buffer ([`FingerController::tick_into`]).
#[derive(Debug, Clone)]
struct Engine {
    n: usize,
    /// P = [R; W]: rows 0..n are R, row n is W.
    p: [[f64; MAX_TENDONS]; MAX_TENDONS],
    /// a_t[j][k] = A_kj: q̇ = Aᵀ ẋ (eq. 20 inverted).
    a_t: [[f64; MAX_TENDONS]; MAX_JOINTS],
    /// a = W⁺, the internal-tension direction of the tensions (eq. 3).
    a: [f64; MAX_TENDONS],
    /// 1 / a_k (a > 0 for a controllable finger), for the taut guard.
    inv_a: [f64; MAX_TENDONS],
    /// The taut guard is on ([`ControllerConfig::taut_guard`]).
    taut_guard: bool,
    distributor: TensionDistributor,
    limits: SensorLimits,
    limits_explicit: bool,
    period: f64,
    torque: TorqueGains,
    law: LawGains,
    /// The position integrator (validated) and its state z, rad.
    position_integrator: Option<PositionIntegrator>,
    position_integral: [f64; MAX_JOINTS],
    /// Integrator state i (see [`LawGains`]).
    integral: [f64; MAX_TENDONS],
    /// PI baselines: actuator positions at engagement.
    x_ref: [f64; MAX_TENDONS],
    engaged: bool,
    /// Last finite actuator positions seen, held in a fault.
    last_x: [f64; MAX_TENDONS],
    scratch: Distribution,
    /// A finger whose moment arms depend on the posture: its routing, R(q) and P⁻¹(q) at the
    /// last tick's q. `None` for constant arms (nothing is evaluated per tick then). Inline,
    /// so that a guided finger needs no allocator either.
    posture: Option<Posture>,
    fault_events: u64,
    fault_ticks: u64,
    in_fault: bool,
}

/// The per-posture model of a guided finger: the routing (immutable) and the map it gives at
/// the current posture (scratch, updated every tick).
#[derive(Debug, Clone)]
struct Posture {
    routing: TendonRouting,
    map: TendonMap,
    eval: RoutingEval,
}

impl FingerController {
    /// Builds the controller of a finger whose moment arms depend on the posture: `map` is
    /// its map at some posture (it fixes n and, if it was given, W), `routing` gives R(q).
    /// Every tick then evaluates R(q) and P⁻¹(q) at the measured q (eqs. 1–3 pointwise) and
    /// uses them in the distribution (eq. 14), both laws (eq. 18's P⁻¹, eq. 22's Pᵀ), the
    /// sensed torque τ = R(q) f and the taut guard; all without allocation. A posture where
    /// the map is invalid or the bounds break eq. 9 gives [`Fault::Posture`] and a holding
    /// command.
    ///
    /// # Errors
    /// As [`FingerController::new`], and [`ControlError::RoutingMismatch`] when `routing` is
    /// for another number of joints than `map`.
    pub fn with_routing(
        map: &TendonMap,
        routing: &TendonRouting,
        config: &ControllerConfig,
    ) -> Result<Self, ControlError> {
        if routing.joints() != map.joints() {
            return Err(ControlError::RoutingMismatch {
                map: map.joints(),
                routing: routing.joints(),
            });
        }
        let mut c = Self::new(map, config)?;
        c.e.posture = Some(Posture {
            routing: routing.clone(),
            map: map.clone(),
            eval: RoutingEval::default(),
        });
        Ok(c)
    }

    /// Whether this controller evaluates R(q) every tick ([`with_routing`](Self::with_routing)).
    pub fn posture_dependent(&self) -> bool {
        self.e.posture.is_some()
    }

    /// The tendon map at the last valid tick's posture, for a posture-dependent finger (the
    /// construction map before the first tick); `None` for a finger with constant arms,
    /// whose map is the one it was built with.
    pub fn map_at_last_tick(&self) -> Option<&TendonMap> {
        self.e.posture.as_ref().map(|p| &p.map)
    }

    /// Builds the controller of the finger `map` from `config`.
    ///
    /// # Errors
    /// * [`ControlError::WrongGainCount`], [`ControlError::NonFiniteGain`],
    ///   [`ControlError::NegativeGain`] for a bad gain;
    /// * [`ControlError::Bounds`] when the bounds fail eq. 9 for this finger;
    /// * [`ControlError::InvalidSensorLimits`], [`ControlError::InvalidPeriod`].
    pub fn new(map: &TendonMap, config: &ControllerConfig) -> Result<Self, ControlError> {
        let n = map.joints();
        let m = n + 1;
        let torque = TorqueGains::from_law(&config.torque, n)?;
        let law = LawGains::from_law(&config.law, n)?;
        let position_integrator = check_position_integrator(config.position_integrator)?;
        let distributor = TensionDistributor::new(map, config.bounds, config.method)?;
        let limits = config
            .sensor_limits
            .unwrap_or_else(|| SensorLimits::for_bounds(config.bounds));
        limits.validate(config.bounds)?;
        let period = check_period(config.period)?;
        let mut p = [[0.0; MAX_TENDONS]; MAX_TENDONS];
        for i in 0..n {
            p[i][..m].copy_from_slice(map.radii(i));
        }
        p[n][..m].copy_from_slice(map.internal_row());
        let mut a_t = [[0.0; MAX_TENDONS]; MAX_JOINTS];
        let mut a = [0.0; MAX_TENDONS];
        let mut inv_a = [0.0; MAX_TENDONS];
        load_inverse(map, &mut a_t, &mut a, &mut inv_a);
        Ok(Self {
            e: Engine {
                n,
                p,
                a_t,
                a,
                inv_a,
                distributor,
                limits,
                limits_explicit: config.sensor_limits.is_some(),
                taut_guard: config.taut_guard,
                period,
                torque,
                law,
                position_integrator,
                position_integral: [0.0; MAX_JOINTS],
                integral: [0.0; MAX_TENDONS],
                x_ref: [0.0; MAX_TENDONS],
                engaged: false,
                last_x: [0.0; MAX_TENDONS],
                scratch: Distribution::zeroed(m),
                posture: None,
                fault_events: 0,
                fault_ticks: 0,
                in_fault: false,
            },
            cmd: Command::zeroed(n),
        })
    }

    /// Number of joints n.
    pub fn joints(&self) -> usize {
        self.e.n
    }

    /// Number of tendons n + 1.
    pub fn tendons(&self) -> usize {
        self.e.n + 1
    }

    /// The tension law's name (`"tendon-space"`, `"joint-space"`, `"tendon-pi"`, `"joint-pi"`).
    pub fn law_kind(&self) -> LawKind {
        self.e.law.kind
    }

    /// The tension law's name ([`LawKind::name`]).
    pub fn law_name(&self) -> &'static str {
        self.e.law.kind.name()
    }

    /// The torque law's mode.
    pub fn torque_mode(&self) -> TorqueMode {
        self.e.torque.mode
    }

    /// The torque law's name ([`TorqueMode::name`]: `"stiffness"`, `"impedance"`, `"torque"`).
    pub fn torque_law_name(&self) -> &'static str {
        self.e.torque.mode.name()
    }

    /// The distributor (bounds and method in force).
    pub fn distributor(&self) -> &TensionDistributor {
        &self.e.distributor
    }

    /// The sensor plausibility limits in force.
    pub fn sensor_limits(&self) -> SensorLimits {
        self.e.limits
    }

    /// The control period Δt, s.
    pub fn period(&self) -> f64 {
        self.e.period
    }

    /// The command of the last tick (a zero command before the first).
    pub fn last_command(&self) -> &Command {
        &self.cmd
    }

    /// The integrator state (n + 1 entries; all zero for laws without an integrator): N·m
    /// (joints) for the limited-range integrator, m for the tendon-space PI, rad / m for the
    /// joint-space PI.
    pub fn integrator_state(&self) -> &[f64] {
        &self.e.integral[..self.e.n + 1]
    }

    /// The position integrator's state z (n entries, rad; all zero when it is off or in
    /// torque mode), see [`PositionIntegrator`].
    pub fn position_integral(&self) -> &[f64] {
        &self.e.position_integral[..self.e.n]
    }

    /// The position integrator in force (`None`: off).
    pub fn position_integrator(&self) -> Option<PositionIntegrator> {
        self.e.position_integrator
    }

    /// Replaces the position integrator (`None`: off, its state cleared). The state is kept,
    /// clamped to the new range. No allocation.
    ///
    /// # Errors
    /// A negative or non-finite rate or limit; the controller is left unchanged.
    pub fn set_position_integrator(
        &mut self,
        integrator: Option<PositionIntegrator>,
    ) -> Result<(), ControlError> {
        self.e.position_integrator = check_position_integrator(integrator)?;
        let limit = integrator.map_or(0.0, |p| p.limit);
        for z in &mut self.e.position_integral {
            *z = clamp_sym(*z, limit);
        }
        Ok(())
    }

    /// Transitions from normal operation into a fault since construction.
    pub fn fault_events(&self) -> u64 {
        self.e.fault_events
    }

    /// Ticks spent in a fault since construction.
    pub fn fault_ticks(&self) -> u64 {
        self.e.fault_ticks
    }

    /// Clears the integrators (the tension law's and the position integrator) and re-engages
    /// the PI baselines (x_ref is taken again on the next valid tick). Fault counters are kept.
    pub fn reset(&mut self) {
        self.e.integral = [0.0; MAX_TENDONS];
        self.e.position_integral = [0.0; MAX_JOINTS];
        self.e.engaged = false;
    }

    /// Replaces the torque law and its gains (no allocation: the vectors are copied).
    ///
    /// # Errors
    /// A bad gain; the controller is left unchanged.
    pub fn set_torque_law(&mut self, law: &TorqueLaw) -> Result<(), ControlError> {
        self.e.torque = TorqueGains::from_law(law, self.e.n)?;
        Ok(())
    }

    /// Replaces diag(K) of the stiffness or impedance law (N·m/rad, n entries).
    ///
    /// # Errors
    /// [`ControlError::GainNotInLaw`] in torque mode, or a bad gain.
    pub fn set_stiffness(&mut self, stiffness: &[f64]) -> Result<(), ControlError> {
        if self.e.torque.mode == TorqueMode::Torque {
            return Err(ControlError::GainNotInLaw {
                gain: "stiffness",
                law: "torque",
                expected: "no gains (τ_d is the setpoint torque)",
            });
        }
        let k = check_vec("stiffness", stiffness, self.e.n)?;
        self.e.torque.stiffness.copy_from_slice(&k[..MAX_JOINTS]);
        Ok(())
    }

    /// Replaces the tension law and its gains (no allocation). If the kind of law changes,
    /// the integrators are reset.
    ///
    /// # Errors
    /// A bad gain; the controller is left unchanged.
    pub fn set_law(&mut self, law: &TensionLaw) -> Result<(), ControlError> {
        let g = LawGains::from_law(law, self.e.n)?;
        if g.kind != self.e.law.kind || g.scaled_integrator != self.e.law.scaled_integrator {
            self.reset();
        }
        self.e.law = g;
        // The state must stay inside the (possibly narrower) new range.
        for k in 0..=self.e.n {
            self.e.integral[k] = clamp_sym(self.e.integral[k], self.e.law.windup[k]);
        }
        Ok(())
    }

    /// Replaces the damping gain k_d, s (every law has one).
    ///
    /// # Errors
    /// A negative or non-finite value.
    pub fn set_k_d(&mut self, k_d: f64) -> Result<(), ControlError> {
        self.e.law.k_d = check_scalar("k_d", k_d)?;
        Ok(())
    }

    /// Turns the taut guard on or off ([`ControllerConfig::taut_guard`]). No allocation.
    pub fn set_taut_guard(&mut self, on: bool) {
        self.e.taut_guard = on;
    }

    /// Whether the taut guard is on.
    pub fn taut_guard(&self) -> bool {
        self.e.taut_guard
    }

    /// Replaces the tension bounds (checked against eq. 9). Default sensor limits follow the
    /// new bounds; explicit ones must still contain them.
    ///
    /// # Errors
    /// [`ControlError::Bounds`] or [`ControlError::InvalidSensorLimits`]; nothing changes.
    pub fn set_bounds(&mut self, bounds: TensionBounds) -> Result<(), ControlError> {
        let limits = if self.e.limits_explicit {
            self.e.limits
        } else {
            SensorLimits::for_bounds(bounds)
        };
        limits.validate(bounds)?;
        self.e.distributor.set_bounds(bounds)?;
        self.e.limits = limits;
        Ok(())
    }

    /// Replaces the distribution method.
    pub fn set_method(&mut self, method: Method) {
        self.e.distributor.set_method(method);
    }

    /// Replaces the sensor plausibility limits.
    ///
    /// # Errors
    /// [`ControlError::InvalidSensorLimits`] if they do not contain the bounds.
    pub fn set_sensor_limits(&mut self, limits: SensorLimits) -> Result<(), ControlError> {
        limits.validate(self.e.distributor.bounds())?;
        self.e.limits = limits;
        self.e.limits_explicit = true;
        Ok(())
    }

    /// Replaces the control period Δt, s.
    ///
    /// # Errors
    /// [`ControlError::InvalidPeriod`] unless finite and > 0.
    pub fn set_period(&mut self, period: f64) -> Result<(), ControlError> {
        self.e.period = check_period(period)?;
        Ok(())
    }

    /// One control tick: reads `measurement` and `setpoint`, returns the command.
    ///
    /// Never allocates, never panics, never returns a non-finite x_d. On bad input (wrong
    /// size, non-finite value, implausible tension, overflow) the command carries a
    /// [`Fault`] and holds the actuator positions.
    pub fn tick(&mut self, measurement: &Measurement, setpoint: &Setpoint) -> &Command {
        self.e.tick_into(measurement, setpoint, &mut self.cmd);
        &self.cmd
    }

    /// The holding command without a measurement, for a loop whose measurement did not arrive
    /// ([`Fault::NoMeasurement`]) or was refused before the controller saw it: x_d = the last
    /// plausible actuator positions, integrators frozen, the fault counted as by
    /// [`tick`](Self::tick). No allocation.
    pub fn hold(&mut self, fault: Fault) -> &Command {
        self.e.hold_last(fault, &mut self.cmd);
        &self.cmd
    }

    /// [`tick`](Self::tick) into a caller-owned command instead of the controller's own (which
    /// [`last_command`](Self::last_command) then does not see). Pass the same buffer every
    /// tick: in a fault, its f_d, τ_d, α and t_d are left as they were (the last valid ones).
    pub fn tick_into(&mut self, measurement: &Measurement, setpoint: &Setpoint, out: &mut Command) {
        self.e.tick_into(measurement, setpoint, out);
    }
}

impl Engine {
    /// Dispatches to the kernel for this finger's size.
    #[inline(always)]
    fn tick_into(&mut self, measurement: &Measurement, setpoint: &Setpoint, cmd: &mut Command) {
        match self.n {
            1 => self.run::<1, 2>(measurement, setpoint, cmd),
            2 => self.run::<2, 3>(measurement, setpoint, cmd),
            3 => self.run::<3, 4>(measurement, setpoint, cmd),
            4 => self.run::<4, 5>(measurement, setpoint, cmd),
            5 => self.run::<5, 6>(measurement, setpoint, cmd),
            6 => self.run::<6, 7>(measurement, setpoint, cmd),
            7 => self.run::<7, 8>(measurement, setpoint, cmd),
            _ => self.run::<8, 9>(measurement, setpoint, cmd),
        }
    }

    /// The tick for n = N joints, M = N + 1 tendons.
    #[inline(always)]
    fn run<const N: usize, const M: usize>(
        &mut self,
        ms: &Measurement,
        sp: &Setpoint,
        cmd: &mut Command,
    ) {
        // 1. Validate every input (one pass, no early exits; diagnosis is off the fast path).
        let l = &self.limits;
        let (lo, hi) = (l.min_tension, l.max_tension);
        let mut ok = ms.joints == N && sp.joints == N;
        // `|v| <= limit` is false for NaN: one comparison checks finiteness and plausibility.
        for i in 0..N {
            ok &= (ms.q[i].abs() <= l.max_joint_position)
                & sp.q_d[i].is_finite()
                & sp.q_dot_d[i].is_finite()
                & sp.tau[i].is_finite();
        }
        if let Some(q_dot) = &ms.q_dot {
            for v in &q_dot[..N] {
                ok &= v.abs() <= l.max_joint_position;
            }
        }
        for k in 0..M {
            ok &= (ms.x[k].abs() <= l.max_actuator_position)
                & (ms.x_dot[k].abs() <= l.max_actuator_velocity)
                & (ms.f[k] >= lo)
                & (ms.f[k] <= hi);
        }
        if !ok {
            let fault = self.diagnose(ms, sp);
            self.hold(fault, ms, cmd);
            return;
        }
        // 1b. A guided finger: R(q), P⁻¹(q) and the distributor at the measured posture.
        if self.posture.is_some() && !self.update_posture::<N, M>(&ms.q) {
            self.hold(Fault::Posture, ms, cmd);
            return;
        }

        // 2. Desired joint torques (eq. 13 and its extensions). The position error includes
        // the position integrator's z (committed with the command, frozen in a fault).
        let mut q_err = [0.0; N];
        let mut z = [0.0; N];
        let integrator = match self.position_integrator {
            Some(p) if p.limit > 0.0 && self.torque.mode != TorqueMode::Torque => Some(p),
            _ => None,
        };
        if self.torque.mode != TorqueMode::Torque {
            for i in 0..N {
                q_err[i] = sp.q_d[i] - ms.q[i];
            }
        }
        if let Some(p) = integrator {
            let (rate, limit) = (p.rate * self.period, p.limit);
            for i in 0..N {
                let e = q_err[i];
                let grow = if e.abs() <= limit { rate * e } else { 0.0 };
                z[i] = clamp_sym(self.position_integral[i] + grow, limit);
                q_err[i] = e + z[i];
            }
        }
        let a_t = &self.a_t;
        let tau: [f64; N] = eq13_desired_torque(
            self.torque.mode,
            &self.torque.stiffness,
            &self.torque.damping,
            &q_err,
            || {
                let mut q_dot = [0.0; N];
                match &ms.q_dot {
                    Some(v) => q_dot.copy_from_slice(&v[..N]),
                    // q̇ = Aᵀ ẋ (eq. 20 inverted).
                    None => {
                        for j in 0..N {
                            let mut acc = 0.0;
                            for k in 0..M {
                                acc += a_t[j][k] * ms.x_dot[k];
                            }
                            q_dot[j] = acc;
                        }
                    }
                }
                q_dot
            },
            &sp.q_dot_d,
            &sp.tau,
        );

        // 3. Tension distribution (eq. 14 with t_d from Sec. II).
        if self
            .distributor
            .distribute_into(&tau, &mut self.scratch)
            .is_err()
        {
            self.hold(Fault::Overflow, ms, cmd);
            return;
        }
        let alpha = self.scratch.alpha;
        let t_d = self.scratch.internal;
        let mut f_d = [0.0; M];
        f_d.copy_from_slice(&self.scratch.tensions()[..M]);

        // 4. The error the law acts on: f_d − f, or τ̄_d − τ̄ with τ̄ = P f (eq. 1).
        let law = &self.law;
        // Taut guard (an addition to eqs. 18 and 22): `lift` is how far the internal tension
        // must rise for the lowest *sensed* tension to reach f_min, max_k (f_min − f_k) / a_k
        // (eq. 4 applied to the sensed torque); negative while every tension is above f_min.
        // While a joint moves freely its torque is not realised, and the distribution's t_d
        // alone would leave the tendons meant to carry that torque near a_k t_d < f_min.
        let f_min = self.distributor.bounds().f_min();
        let guard = self.taut_guard && !law.kind.is_pi();
        let mut lift = f64::NEG_INFINITY;
        if guard {
            for k in 0..M {
                lift = lift.max((f_min - ms.f[k]) * self.inv_a[k]);
            }
        }
        let e: [f64; M] = if law.kind.is_joint_space() {
            eq22_torque_error::<N, M>(&self.p, &ms.f, alpha, &tau, t_d, lift)
        } else {
            // The sensed internal tension t_s = W f; the target's is raised to t_s + lift.
            let mut raise = 0.0;
            if guard {
                let mut t_s = 0.0;
                for k in 0..M {
                    t_s += self.p[N][k] * ms.f[k];
                }
                raise = (t_s + lift - t_d).max(0.0);
            }
            eq18_tension_error(&f_d, &self.a, raise, &ms.f)
        };

        // 5. Integrators (clamped: anti-windup / limited range), then v = k_p e + ip i.
        let mut v = [0.0; M];
        if law.integrating {
            let dt = self.period;
            for k in 0..M {
                self.integral[k] =
                    clamp_sym(self.integral[k] + law.k_i[k] * e[k] * dt, law.windup[k]);
            }
            for k in 0..M {
                let ip = if law.scaled_integrator {
                    law.k_p[k]
                } else {
                    1.0
                };
                v[k] = law.k_p[k] * e[k] + ip * self.integral[k];
            }
        } else {
            for k in 0..M {
                v[k] = law.k_p[k] * e[k];
            }
        }

        // 6. Δx: v itself (eq. 18) or Pᵀ v (eq. 22).
        let mut dx = if law.kind.is_joint_space() {
            eq22_correction(&self.p, &v)
        } else {
            v
        };
        // Taut guard, take-up (joint-space law): a tendon below f_min is pulled by the law's
        // own per-tendon gain (Pᵀ K_p P)_kk = Σ_i K_p,i P_ik² times its shortfall f_min − f_k.
        // The internal-tension lift alone acts through the slow internal gain, and a tendon
        // held by stiction in its conduit does not follow an internal move. The tendon-space
        // law's guarded error already holds this term (its target for the lowest tendon is
        // f_min plus its share of the torque error).
        if guard && law.kind.is_joint_space() {
            for k in 0..M {
                if ms.f[k] < f_min {
                    let mut g = 0.0;
                    for i in 0..M {
                        g += law.k_p[i] * self.p[i][k] * self.p[i][k];
                    }
                    dx[k] += g * (f_min - ms.f[k]);
                }
            }
        }

        // 7. x_d = base − k_d ẋ + Δx, with the over-tension guard.
        if law.kind.is_pi() && !self.engaged {
            self.x_ref[..M].copy_from_slice(&ms.x[..M]);
            self.engaged = true;
        }
        let base = if law.kind.is_pi() { &self.x_ref } else { &ms.x };
        let f_max = self.distributor.bounds().f_max();
        let mut x_d = [0.0; M];
        let mut guarded = 0u16;
        let mut finite = true;
        for k in 0..M {
            // −k_d ẋ; the taut guard lets a tendon below f_min take up without this brake.
            let mut brake = -law.k_d * ms.x_dot[k];
            if guard && ms.f[k] < f_min && brake < 0.0 {
                brake = 0.0;
            }
            let mut xd = base[k] + brake + dx[k];
            if ms.f[k] > f_max && xd > ms.x[k] {
                xd = ms.x[k];
                guarded |= 1 << k;
            }
            finite &= xd.is_finite();
            x_d[k] = xd;
        }
        if !finite {
            self.hold(Fault::Overflow, ms, cmd);
            return;
        }

        cmd.joints = N;
        cmd.x_d[..M].copy_from_slice(&x_d);
        cmd.correction[..M].copy_from_slice(&dx);
        cmd.error[..M].copy_from_slice(&e);
        cmd.f_d[..M].copy_from_slice(&f_d);
        cmd.tau_d[..N].copy_from_slice(&tau);
        cmd.alpha = alpha;
        cmd.t_d = t_d;
        cmd.fault = None;
        cmd.guarded = guarded;
        cmd.fault_ticks = self.fault_ticks;
        self.in_fault = false;
        self.last_x[..M].copy_from_slice(&ms.x[..M]);
        if integrator.is_some() {
            self.position_integral[..N].copy_from_slice(&z);
        }
    }

    /// Re-evaluates P = [R(q); W], P⁻¹(q) and the distributor at posture `q`; false (and
    /// nothing changed in the law's rows) when the map or eq. 9 fails there.
    #[inline(always)]
    fn update_posture<const N: usize, const M: usize>(&mut self, q: &[f64; MAX_JOINTS]) -> bool {
        let Some(post) = self.posture.as_mut() else {
            return true;
        };
        if post
            .routing
            .map_at(&q[..N], &mut post.eval, &mut post.map)
            .is_err()
            || self.distributor.set_map(&post.map).is_err()
        {
            return false;
        }
        let r = post.map.radii_matrix();
        for i in 0..N {
            for k in 0..M {
                self.p[i][k] = r[i][k];
            }
        }
        let w = post.map.internal_row();
        let a = post.map.a();
        let inv_a = self.distributor.inverse_a();
        for k in 0..M {
            self.p[N][k] = w[k];
            let row = post.map.a_row(k);
            for j in 0..N {
                self.a_t[j][k] = row[j];
            }
            self.a[k] = a[k];
            self.inv_a[k] = inv_a[k];
        }
        true
    }

    /// The first bad input (cold path; only called when validation failed).
    #[cold]
    #[inline(never)]
    fn diagnose(&self, ms: &Measurement, sp: &Setpoint) -> Fault {
        let n = self.n;
        if ms.joints != n {
            return Fault::WrongSize {
                what: "measurement",
                expected: n,
                got: ms.joints,
            };
        }
        if sp.joints != n {
            return Fault::WrongSize {
                what: "setpoint",
                expected: n,
                got: sp.joints,
            };
        }
        let q_dot = ms.q_dot.unwrap_or([0.0; MAX_JOINTS]);
        let checks: [(Signal, &[f64]); 7] = [
            (Signal::JointPosition, &ms.q[..n]),
            (Signal::JointVelocity, &q_dot[..n]),
            (Signal::ActuatorPosition, &ms.x[..n + 1]),
            (Signal::ActuatorVelocity, &ms.x_dot[..n + 1]),
            (Signal::Tension, &ms.f[..n + 1]),
            (Signal::DesiredPosition, &sp.q_d[..n]),
            (Signal::DesiredVelocity, &sp.q_dot_d[..n]),
        ];
        for (signal, values) in checks {
            if let Some((index, &value)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Fault::NonFinite {
                    signal,
                    index,
                    value,
                };
            }
        }
        if let Some((index, &value)) = sp.tau[..n].iter().enumerate().find(|(_, v)| !v.is_finite())
        {
            return Fault::NonFinite {
                signal: Signal::SetpointTorque,
                index,
                value,
            };
        }
        let l = &self.limits;
        let ranges: [(Signal, &[f64], f64); 4] = [
            (Signal::JointPosition, &ms.q[..n], l.max_joint_position),
            (Signal::JointVelocity, &q_dot[..n], l.max_joint_position),
            (
                Signal::ActuatorPosition,
                &ms.x[..n + 1],
                l.max_actuator_position,
            ),
            (
                Signal::ActuatorVelocity,
                &ms.x_dot[..n + 1],
                l.max_actuator_velocity,
            ),
        ];
        for (signal, values, limit) in ranges {
            if let Some((index, &value)) = values.iter().enumerate().find(|(_, v)| v.abs() > limit)
            {
                return Fault::OutOfRange {
                    signal,
                    index,
                    value,
                    limit,
                };
            }
        }
        let (min, max) = (self.limits.min_tension, self.limits.max_tension);
        match ms.f[..n + 1]
            .iter()
            .enumerate()
            .find(|(_, f)| !(**f >= min && **f <= max))
        {
            Some((tendon, &value)) => Fault::TensionOutOfRange {
                tendon,
                value,
                min,
                max,
            },
            // Unreachable when called after a failed validation; report something safe.
            None => Fault::Overflow,
        }
    }

    /// The safe command from the last plausible actuator positions alone.
    #[cold]
    #[inline(never)]
    fn hold_last(&mut self, fault: Fault, cmd: &mut Command) {
        let mut none = Measurement::zeroed(self.n);
        // A size that matches no finger: `hold` keeps `last_x` untouched.
        none.joints = usize::MAX;
        self.hold(fault, &none, cmd);
    }

    /// The safe command: hold the actuator positions (x where finite and the size matches,
    /// else the last finite x), zero correction, integrators frozen, fault counted.
    #[cold]
    #[inline(never)]
    fn hold(&mut self, fault: Fault, ms: &Measurement, cmd: &mut Command) {
        let m = self.n + 1;
        let size_ok = ms.joints == self.n;
        for k in 0..m {
            // A plausible x is held; an absurd or non-finite one keeps the last plausible x.
            if size_ok && ms.x[k].abs() <= self.limits.max_actuator_position {
                self.last_x[k] = ms.x[k];
            }
        }
        if !self.in_fault {
            self.fault_events += 1;
        }
        self.in_fault = true;
        self.fault_ticks += 1;
        cmd.joints = self.n;
        cmd.x_d[..m].copy_from_slice(&self.last_x[..m]);
        cmd.correction = [0.0; MAX_TENDONS];
        cmd.error = [0.0; MAX_TENDONS];
        cmd.fault = Some(fault);
        cmd.fault_ticks = self.fault_ticks;
        cmd.guarded = 0;
    }
}

/// Aᵀ, a and 1 / a of `map` (a > 0 for a controllable finger).
#[inline(always)]
fn load_inverse(
    map: &TendonMap,
    a_t: &mut [[f64; MAX_TENDONS]; MAX_JOINTS],
    a: &mut [f64; MAX_TENDONS],
    inv_a: &mut [f64; MAX_TENDONS],
) {
    let m = map.tendons();
    for k in 0..m {
        for (j, &v) in map.a_row(k).iter().enumerate() {
            a_t[j][k] = v;
        }
        a[k] = map.a()[k];
        inv_a[k] = 1.0 / a[k];
    }
}

/// clamp(v, −w, w) without panicking (w ≥ 0 by validation; NaN v becomes −w).
#[inline(always)]
fn clamp_sym(v: f64, w: f64) -> f64 {
    v.max(-w).min(w)
}

fn check_period(period: f64) -> Result<f64, ControlError> {
    if period.is_finite() && period > 0.0 {
        Ok(period)
    } else {
        Err(ControlError::InvalidPeriod { value: period })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{JointPiGains, TendonSpaceGains, table_i};
    use sinew_core::FixedVector;
    use sinew_core::fixtures::r2_index;

    fn controller(law: TensionLaw) -> FingerController {
        let bounds = TensionBounds::new(5.0, 150.0).unwrap();
        FingerController::new(
            &r2_index(),
            &ControllerConfig::new(TorqueLaw::Torque, law, bounds),
        )
        .unwrap()
    }

    #[test]
    fn clamp_sym_bounds_and_absorbs_nan() {
        assert_eq!(clamp_sym(3.0, 1.0), 1.0);
        assert_eq!(clamp_sym(-3.0, 1.0), -1.0);
        assert_eq!(clamp_sym(0.5, 1.0), 0.5);
        assert_eq!(clamp_sym(0.5, 0.0), 0.0);
        assert_eq!(clamp_sym(f64::NAN, 1.0), -1.0);
    }

    #[test]
    fn gains_are_stored_per_entry() {
        let g =
            LawGains::from_law(&TensionLaw::JointSpace(table_i::joint_space_gains()), 3).unwrap();
        assert!(g.kind.is_joint_space() && !g.kind.is_pi() && !g.integrating);
        assert_eq!(g.k_p[0], g.k_p[2]);
        assert!(g.k_p[3] < g.k_p[0]);
        assert_eq!(&g.k_p[4..], &[0.0; MAX_TENDONS - 4]);
        let t = LawGains::from_law(
            &TensionLaw::TendonSpace(TendonSpaceGains { k_p: 2.0, k_d: 0.0 }),
            3,
        )
        .unwrap();
        assert_eq!(&t.k_p[..4], &[2.0; 4]);
        assert_eq!(t.k_p[4], 0.0);
    }

    #[test]
    fn narrowing_the_windup_clamps_the_state() {
        let pi = |windup_joint: f64| {
            TensionLaw::JointPi(JointPiGains {
                k_p: FixedVector::filled(0.1, 3),
                k_p_internal: 1e-5,
                k_i: FixedVector::filled(10.0, 3),
                k_i_internal: 1e-3,
                k_d: 0.0,
                windup_joint,
                windup_internal: 1e-3,
            })
        };
        let mut c = controller(pi(1.0));
        let mut m = Measurement::zeroed(3);
        m.f[..4].copy_from_slice(&[10.0, 10.0, 10.0, 10.0]);
        let s = Setpoint::torque(&[0.0, 1.0, 0.0]).unwrap();
        for _ in 0..5000 {
            c.tick(&m, &s);
        }
        assert!(c.integrator_state()[1].abs() > 0.1);
        c.set_law(&pi(0.1)).unwrap();
        assert!(c.integrator_state()[..3].iter().all(|v| v.abs() <= 0.1));
        // Changing the kind of law resets the integrators.
        c.set_law(&TensionLaw::TendonSpace(table_i::tendon_space_gains()))
            .unwrap();
        assert!(c.integrator_state().iter().all(|v| *v == 0.0));
    }
}
