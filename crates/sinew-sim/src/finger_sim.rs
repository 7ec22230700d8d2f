//! One simulated finger: the model (chain, tendon map, tendons, conduits, drives, stops), its
//! state and the fixed-step integrator.
//!
//! ## Integrator
//! Semi-implicit Euler at the physics rate: velocities first, then positions from the new
//! velocities. It is chosen over RK4 because it is one force evaluation per step (the
//! CRBA/RNEA pass dominates the cost), and the pull-only tendons, one-sided stops and
//! saturations are non-smooth, where RK4's order is lost anyway. It is first order and, with
//! the configuration-dependent M, not symplectic: the energy error of the bare chain grows
//! in proportion to the step (measured in `docs/simulation.md`). Damping terms that can be
//! very stiff are linearly implicit in each subsystem's own velocity — joint viscous damping, smooth Coulomb joint friction and stop
//! damping in (M + h D) q̈ = τ − h(q, q̇), the PD loop's k_d in the drive's update, the
//! conduit state in its own update — so they never limit the step. The remaining explicit
//! terms give the step bound of [`crate::step_bound`].
//!
//! ## Per step (dt, commanded x_d held from the controller)
//! 1. Kinematics, excursions e = Rᵀ q, ė = Rᵀ q̇; stretches δ = x − e. A finger with guide
//!    sites ([`FingerModel::with_routing`]) evaluates its routing at q first: R = R(q),
//!    e = R⁰ᵀ q − (l(q) − l(0)) and ė = R(q)ᵀ q̇ (`docs/simulation.md`, "Guided tendons").
//! 2. Conduit state with the sliding speed v = (ẋ + ė)/2, ratio ρ_k = f_a/f_f.
//! 3. Tensions: finger side f_f = tendon law (pull-only), actuator side f_a = ρ f_f.
//! 4. Joint torques τ_t = R f_f (eq. 1; R = R(q) for a guided finger), stops and limits, joint damping and friction.
//! 5. Joints: (M + h D) q̈ = τ_t + τ_stop + τ_friction − h; q̇ += h q̈; q += h q̇.
//! 6. Drives: m_a ẍ = F(x_d, x, ẋ, I) − f_a − b_a ẋ (k_d implicit); ẋ += h ẍ; x += h ẋ;
//!    the loop's integral term I += h k_i e_c (explicit; see [`crate::actuator`]).
//!
//! The reported outputs (tensions, torques, contact torques, motor forces) are those that
//! acted during the step, evaluated at the start-of-step state.
//!
//! ## Implicit step
//! With [`Integrator::Implicit`] steps 1–4 are the same, then the stiff terms are linearised
//! about the start-of-step state (the linearly implicit θ-method, θ = [`IMPLICIT_THETA`]):
//! (M_s + θ h C + θ² h² K) Δv = h (F − θ h K v), v⁺ = v + Δv, y⁺ = y + h (v + θ Δv) over
//! y = (q, x), with the taut tendons' k_s, c_s (through R, times ρ on the drive side), the
//! drives' k_p, k_d, b_a, the engaged stops, joint damping and friction slopes and a guided
//! finger's geometric stiffness in K and C, and each drive's integral term taken at the θ
//! point, I_θ = I + θ h İ(x_θ) (İ linearised in x). The drive rows are condensed into the joint rows,
//! so one n × n Cholesky solves the step. The outputs are the end-of-step tensions and motor
//! forces, linearised as in the update (`docs/simulation.md`, "Implicit step").

use nalgebra::Vector3;
use sinew_core::{MAX_TENDONS, RoutingEval, TendonMap, TendonRouting};

use crate::SimError;
use crate::actuator::{ActuatorParams, DriveStepper};
use crate::chain::{FingerChain, MAX_ACTUATED, MAX_BODIES};
use crate::conduit::{ConduitParams, ConduitStepper};
use crate::contact::{HardStop, StopParams, StopSide};
use crate::dynamics::{JointMatrix, JointVector, Kinematics, cholesky_solve};
use crate::integrator::{IMPLICIT_THETA, Integrator};
use crate::joint_update::{JointInputs, semi_implicit_joints, semi_implicit_system};
use crate::lanes::{F64x2, Lane};
use crate::step_bound::{self, BoundInputs, StepBound};
use crate::tendon::{TendonParams, tension_lanes};

/// Largest number of hard stops (obstacles) per finger.
pub const MAX_HARD_STOPS: usize = 8;
/// Assumed speed scale of the smooth joint Coulomb friction τ = −F tanh(q̇ / ω_f), rad/s.
pub const DEFAULT_FRICTION_SPEED: f64 = 0.01;
/// Standard gravity, m/s².
pub const STANDARD_GRAVITY: f64 = 9.80665;

/// A per-tendon or per-finger vector, inline.
pub type TendonVector = [f64; MAX_TENDONS];

/// Everything about one finger that is not the chain or the tendon map. Per-tendon vectors
/// have one entry per tendon (n + 1).
#[derive(Debug, Clone, PartialEq)]
pub struct FingerParams {
    /// Tendon stiffness and damping.
    pub tendons: Vec<TendonParams>,
    /// Conduit friction.
    pub conduits: Vec<ConduitParams>,
    /// Drives and their position loops.
    pub actuators: Vec<ActuatorParams>,
    /// Stiffness and damping of the URDF joint-limit stops.
    pub limit_stops: StopParams,
    /// Rigid obstacles (at most [`MAX_HARD_STOPS`]).
    pub hard_stops: Vec<HardStop>,
    /// Speed scale ω_f of the smooth Coulomb joint friction, rad/s (> 0).
    pub friction_speed: f64,
    /// The fixed-step scheme (default [`Integrator::SemiImplicit`]); the step bound is
    /// derived for it.
    pub integrator: Integrator,
}

impl FingerParams {
    /// The documented default (assumed) parameters for a finger with `tendons` tendons.
    pub fn defaults(tendons: usize) -> Self {
        Self {
            tendons: vec![TendonParams::default(); tendons],
            conduits: vec![ConduitParams::default(); tendons],
            actuators: vec![ActuatorParams::default(); tendons],
            limit_stops: StopParams::default(),
            hard_stops: Vec::new(),
            friction_speed: DEFAULT_FRICTION_SPEED,
            integrator: Integrator::SemiImplicit,
        }
    }

    /// The same with every conduit frictionless.
    pub fn without_conduit_friction(mut self) -> Self {
        for c in &mut self.conduits {
            *c = ConduitParams::frictionless();
        }
        self
    }
}

/// The immutable, validated model of one finger.
#[derive(Debug, Clone)]
pub struct FingerModel {
    chain: FingerChain,
    map: TendonMap,
    n: usize,
    m: usize,
    /// The constant moment arms (the map's R); unused per step by a guided finger.
    radii: [[f64; MAX_TENDONS]; MAX_ACTUATED],
    /// The routing through guide sites of a guided finger (boxed: a finger without one stays
    /// small), `None` for constant moment arms.
    routing: Option<Box<TendonRouting>>,
    /// W, the internal-tension row of eq. 2 (a copy of the map's, inline).
    internal_row: TendonVector,
    tendons: [TendonParams; MAX_TENDONS],
    conduits: [ConduitParams; MAX_TENDONS],
    /// The conduits' step constants, derived once.
    conduit_steppers: [ConduitStepper; MAX_TENDONS],
    /// The same for tendons 2p and 2p + 1 in the lanes of pair p.
    conduit_pairs: [ConduitStepper<F64x2>; MAX_TENDONS / 2],
    /// The stiffness and damping of tendons 2p and 2p + 1 in the lanes of pair p (the step
    /// evaluates two tendons at a time).
    tendon_pairs: [(F64x2, F64x2); MAX_TENDONS / 2],
    /// The drives' step constants, derived once.
    drive_steppers: [DriveStepper; MAX_TENDONS],
    /// The same for tendons 2p and 2p + 1 in the lanes of pair p (the semi-implicit step
    /// updates two drives at a time).
    drive_pairs: [DriveStepper<F64x2>; MAX_TENDONS / 2],
    actuators: [ActuatorParams; MAX_TENDONS],
    limit_stops: StopParams,
    /// 1 / ω_f.
    inv_friction_speed: f64,
    /// Per body, F / ω_f: the friction's slope at zero rate (∂/∂q̇ of F tanh(q̇ / ω_f) is
    /// this times 1 − tanh²).
    friction_slope: [f64; MAX_BODIES],
    hard_stops: [HardStop; MAX_HARD_STOPS],
    hard_stop_count: usize,
    integrator: Integrator,
    bound: StepBound,
}

impl FingerModel {
    /// Validates the parts and derives the step bound: a finger with the constant moment arms
    /// of `map`.
    pub fn new(
        chain: FingerChain,
        map: TendonMap,
        params: &FingerParams,
    ) -> Result<Self, SimError> {
        Self::with_routing(chain, map, None, params)
    }

    /// As [`new`](Self::new), and with `Some(routing)` a *guided* finger: its tendons run
    /// through the routing's guide sites, so the moment arms are R(q) and the excursions
    /// e(q) = R⁰ᵀ q − (l(q) − l(0)) ([`TendonRouting`]), evaluated every step. `map` is then
    /// the map at a reference posture (what [`map`](Self::map) returns, e.g.
    /// `sinew_urdf::Finger::map`); the physics uses R(q) only. The step bound covers the
    /// workspace: the chain's joint limits, [−π, π] for a joint without
    /// ([`crate::step_bound`]). `None` is exactly [`new`](Self::new).
    ///
    /// # Errors
    /// As [`new`](Self::new), and [`SimError::RoutingMismatch`] for a routing of another size.
    pub fn with_routing(
        chain: FingerChain,
        map: TendonMap,
        routing: Option<TendonRouting>,
        params: &FingerParams,
    ) -> Result<Self, SimError> {
        let n = chain.joints();
        if map.joints() != n {
            return Err(SimError::MapMismatch {
                map_joints: map.joints(),
                chain_joints: n,
            });
        }
        let m = map.tendons();
        if let Some(r) = &routing
            && (r.joints() != n || r.tendons() != m)
        {
            return Err(SimError::RoutingMismatch {
                routing_joints: r.joints(),
                routing_tendons: r.tendons(),
                joints: n,
                tendons: m,
            });
        }
        for (what, len) in [
            ("tendon parameters", params.tendons.len()),
            ("conduit parameters", params.conduits.len()),
            ("actuator parameters", params.actuators.len()),
        ] {
            if len != m {
                return Err(SimError::WrongLength {
                    what,
                    len,
                    expected: m,
                });
            }
        }
        if params.hard_stops.len() > MAX_HARD_STOPS {
            return Err(SimError::TooLarge {
                what: "hard stops",
                count: params.hard_stops.len(),
                max: MAX_HARD_STOPS,
            });
        }
        let mut radii = [[0.0; MAX_TENDONS]; MAX_ACTUATED];
        for (i, row) in radii.iter_mut().enumerate().take(n) {
            row[..m].copy_from_slice(map.radii(i));
        }
        let mut tendons = [TendonParams::default(); MAX_TENDONS];
        let mut conduits = [ConduitParams::frictionless(); MAX_TENDONS];
        let mut actuators = [ActuatorParams::default(); MAX_TENDONS];
        for k in 0..m {
            params.tendons[k].validate(k)?;
            params.conduits[k].validate(k)?;
            params.actuators[k].validate(k)?;
            tendons[k] = params.tendons[k];
            conduits[k] = params.conduits[k];
            actuators[k] = params.actuators[k];
        }
        params.limit_stops.validate("joint-limit stop")?;
        let placeholder = HardStop {
            body: 0,
            position: 0.0,
            side: StopSide::Upper,
            params: StopParams::default(),
        };
        let mut hard_stops = [placeholder; MAX_HARD_STOPS];
        for (i, s) in params.hard_stops.iter().enumerate() {
            if s.body >= chain.bodies() {
                return Err(SimError::BadParameter {
                    what: format!("body index of hard stop {i}"),
                    value: s.body as f64,
                    expected: "a body of the chain (FingerChain::body_index)",
                });
            }
            if !s.position.is_finite() {
                return Err(SimError::BadParameter {
                    what: format!("position of hard stop {i} (rad)"),
                    value: s.position,
                    expected: "finite",
                });
            }
            s.params.validate("hard stop")?;
            hard_stops[i] = *s;
        }
        if !(params.friction_speed > 0.0) || !params.friction_speed.is_finite() {
            return Err(SimError::BadParameter {
                what: "friction_speed (rad/s)".to_string(),
                value: params.friction_speed,
                expected: "finite and > 0",
            });
        }
        let bound = step_bound::derive(&BoundInputs {
            chain: &chain,
            radii: &radii,
            routing: routing.as_ref(),
            tendons: &tendons[..m],
            conduits: &conduits[..m],
            actuators: &actuators[..m],
            limit_stops: &params.limit_stops,
            hard_stops: &params.hard_stops,
            integrator: params.integrator,
        })?;
        let mut internal_row = [0.0; MAX_TENDONS];
        internal_row[..m].copy_from_slice(map.internal_row());
        let inv_friction_speed = 1.0 / params.friction_speed;
        let mut friction_slope = [0.0; MAX_BODIES];
        for (f, b) in friction_slope.iter_mut().zip(chain.body_specs()) {
            *f = b.friction * inv_friction_speed;
        }
        Ok(Self {
            chain,
            map,
            n,
            m,
            radii,
            routing: routing.map(Box::new),
            internal_row,
            tendons,
            conduit_steppers: conduits.map(|c| ConduitStepper::new(&c)),
            conduit_pairs: std::array::from_fn(|p| {
                let (a, b) = (&conduits[2 * p], &conduits[2 * p + 1]);
                ConduitStepper::pair(&ConduitStepper::new(a), &ConduitStepper::new(b))
            }),
            tendon_pairs: std::array::from_fn(|p| {
                let (a, b) = (&tendons[2 * p], &tendons[2 * p + 1]);
                (
                    F64x2::new(a.stiffness, b.stiffness),
                    F64x2::new(a.damping, b.damping),
                )
            }),
            drive_steppers: actuators.map(|a| DriveStepper::new(&a)),
            drive_pairs: std::array::from_fn(|p| {
                let (a, b) = (&actuators[2 * p], &actuators[2 * p + 1]);
                DriveStepper::pair(&DriveStepper::new(a), &DriveStepper::new(b))
            }),
            conduits,
            actuators,
            limit_stops: params.limit_stops,
            inv_friction_speed,
            friction_slope,
            hard_stops,
            hard_stop_count: params.hard_stops.len(),
            integrator: params.integrator,
            bound,
        })
    }

    /// The chain.
    pub fn chain(&self) -> &FingerChain {
        &self.chain
    }

    /// The tendon map (for a guided finger, the map at the reference posture it was built
    /// with; the physics uses R(q), see [`radii_at`](Self::radii_at)).
    pub fn map(&self) -> &TendonMap {
        &self.map
    }

    /// The routing through guide sites of a guided finger ([`with_routing`](Self::with_routing)),
    /// `None` for constant moment arms.
    pub fn routing(&self) -> Option<&TendonRouting> {
        self.routing.as_deref()
    }

    /// The moment arms R(q) the physics uses at joint angles `q` (rows = joints, m): the
    /// map's R for a finger with constant arms, the routing's R(q) for a guided one. No
    /// allocation.
    ///
    /// # Panics
    /// If `q` has fewer than n entries.
    pub fn radii_at(&self, q: &[f64]) -> [[f64; MAX_TENDONS]; MAX_ACTUATED] {
        match self.routing.as_deref() {
            None => self.radii,
            Some(r) => {
                let mut eval = RoutingEval::default();
                r.evaluate(&q[..self.n], &mut eval);
                eval.radii
            }
        }
    }

    /// Actuated joints n.
    pub fn joints(&self) -> usize {
        self.n
    }

    /// Tendons n + 1.
    pub fn tendons(&self) -> usize {
        self.m
    }

    /// The fixed-step scheme the model was built for.
    pub fn integrator(&self) -> Integrator {
        self.integrator
    }

    /// The derived step bound (of [`integrator`](Self::integrator)).
    pub fn step_bound(&self) -> &StepBound {
        &self.bound
    }

    /// Tendon parameters of tendon `k`.
    pub fn tendon(&self, k: usize) -> &TendonParams {
        &self.tendons[k]
    }

    /// Conduit parameters of tendon `k`.
    pub fn conduit(&self, k: usize) -> &ConduitParams {
        &self.conduits[k]
    }

    /// Actuator parameters of tendon `k`.
    pub fn actuator(&self, k: usize) -> &ActuatorParams {
        &self.actuators[k]
    }

    /// Checks a physics step against the bound: `Ok` or [`SimError::StepTooLarge`] /
    /// [`SimError::BadStep`].
    pub fn check_step(&self, dt: f64) -> Result<(), SimError> {
        if !(dt > 0.0) || !dt.is_finite() {
            return Err(SimError::BadStep { dt });
        }
        if dt > self.bound.max_step {
            return Err(SimError::StepTooLarge {
                dt,
                max_stable: self.bound.max_step,
                limited_by: self.bound.limited_by,
            });
        }
        Ok(())
    }

    /// Excursions e(q) (tendon taken in by the finger's motion, m): Rᵀ q with constant
    /// moment arms, R⁰ᵀ q − (l(q) − l(0)) for a guided finger
    /// ([`TendonRouting::excursions`]). No allocation.
    ///
    /// # Panics
    /// If `q` has fewer than n entries.
    pub fn excursions(&self, q: &[f64], out: &mut TendonVector) {
        match self.routing.as_deref() {
            None => {
                for k in 0..self.m {
                    out[k] = (0..self.n).map(|i| self.radii[i][k] * q[i]).sum();
                }
            }
            Some(r) => {
                let mut eval = RoutingEval::default();
                r.evaluate(&q[..self.n], &mut eval);
                r.excursions(&eval, &q[..self.n], &mut out[..self.m]);
            }
        }
    }
}

/// The dynamic state of one finger.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FingerState {
    /// Actuated joint angles q, rad.
    pub q: JointVector,
    /// Joint rates q̇, rad/s.
    pub qd: JointVector,
    /// Actuator positions x (tendon pulled in, m; zero stretch at x = e(q), = Rᵀ q with
    /// constant moment arms).
    pub x: TendonVector,
    /// Actuator velocities ẋ, m/s.
    pub xd: TendonVector,
    /// Conduit friction states z, m.
    pub z: TendonVector,
    /// Integral terms I of the drives' position loops, N (see [`crate::actuator`]).
    pub drive_integral: TendonVector,
}

/// What acted during the last step (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FingerOutputs {
    /// Tensions at the finger end of each conduit f_f, N.
    pub tension_finger: TendonVector,
    /// Tensions at the actuator end f_a (where the strain gauge sits by default), N.
    pub tension_actuator: TendonVector,
    /// Joint torques from the tendons, τ = R f_f (eq. 1), N·m.
    pub joint_torque: JointVector,
    /// Internal tension t = W f_f (eq. 2), N.
    pub internal_tension: f64,
    /// Torques of hard stops (obstacles) on each body's joint, N·m.
    pub contact_torque: [f64; MAX_BODIES],
    /// Torques of joint-limit stops on each body's joint, N·m.
    pub limit_torque: [f64; MAX_BODIES],
    /// Motor forces F, N.
    pub motor_force: TendonVector,
    /// The commanded actuator positions x_d used, m.
    pub command: TendonVector,
}

impl FingerOutputs {
    fn zeroed() -> Self {
        Self {
            tension_finger: [0.0; MAX_TENDONS],
            tension_actuator: [0.0; MAX_TENDONS],
            joint_torque: [0.0; MAX_ACTUATED],
            internal_tension: 0.0,
            contact_torque: [0.0; MAX_BODIES],
            limit_torque: [0.0; MAX_BODIES],
            motor_force: [0.0; MAX_TENDONS],
            command: [0.0; MAX_TENDONS],
        }
    }
}

/// A simulated finger: model, state, last outputs and scratch.
#[derive(Debug, Clone)]
pub struct FingerSim {
    model: FingerModel,
    /// The state, double-buffered: `states[cur]` is the current one; a step reads it, writes
    /// the other and flips `cur` on success (no copy of the start-of-step state). The entries
    /// beyond the used n joints and m tendons are equal in both.
    states: [FingerState; 2],
    cur: usize,
    out: FingerOutputs,
    kin: Kinematics,
    gravity: Vector3<f64>,
    time: f64,
    /// External joint torques (disturbances), N·m, added to the tendon torques each step.
    external: JointVector,
    /// The step the drive reciprocals below were computed for (NaN: none yet).
    drive_dt: f64,
    /// Per tendon, 1 / (m_a + h (b_a + k_d)) (force unsaturated, `[0]`) and 1 / (m_a + h b_a)
    /// (saturated, `[1]`): the drive's implicit velocity update without a division.
    drive_inv: [TendonVector; 2],
    /// Per body, h G_jm²: the weight of its damping slope on M's diagonal.
    slope_weight: [f64; MAX_BODIES],
    /// Scratch for M + h D and its factor.
    mass: JointMatrix,
    /// The bias forces h(q, q̇) of the step.
    bias: JointVector,
    /// Scratch for a guided finger's R(q) and l(q) (untouched without a routing).
    routing_eval: RoutingEval,
    /// Scratch for the implicit step's finite differences of a guided finger's R(q).
    routing_probe: RoutingEval,
}

impl FingerSim {
    /// A finger at rest at joint angles `q0` with every tendon pre-tensioned to `pretension`
    /// newtons (actuators at x = e(q0) + f/k_s — e = Rᵀ q0 with constant moment arms, the
    /// routing's excursions for a guided finger — holding there with x_d = x; a drive with
    /// integral action starts with I = the pre-tension, so it holds without sagging; one
    /// without sags by f/k_p). Gravity defaults
    /// to −9.80665 m/s² along the base frame's z axis.
    pub fn new(model: FingerModel, q0: &[f64], pretension: f64) -> Result<Self, SimError> {
        let tensions = [pretension; MAX_TENDONS];
        let m = model.m;
        Self::with_tensions(model, q0, &tensions[..m])
    }

    /// A finger at rest at joint angles `q0` with tendon k pre-tensioned to `tensions[k]`
    /// newtons (one per tendon; actuators at x = e(q0) + f/k_s, holding there with x_d = x).
    pub fn with_tensions(
        model: FingerModel,
        q0: &[f64],
        tensions: &[f64],
    ) -> Result<Self, SimError> {
        let n = model.n;
        check_values(q0, n, "initial joint angles", "initial joint angle")?;
        if tensions.len() != model.m {
            return Err(SimError::WrongLength {
                what: "initial tensions",
                len: tensions.len(),
                expected: model.m,
            });
        }
        if let Some(&bad) = tensions.iter().find(|f| !(**f >= 0.0) || !f.is_finite()) {
            return Err(SimError::BadParameter {
                what: "pretension (N)".to_string(),
                value: bad,
                expected: "finite and ≥ 0",
            });
        }
        let mut state = FingerState {
            q: [0.0; MAX_ACTUATED],
            qd: [0.0; MAX_ACTUATED],
            x: [0.0; MAX_TENDONS],
            xd: [0.0; MAX_TENDONS],
            z: [0.0; MAX_TENDONS],
            drive_integral: [0.0; MAX_TENDONS],
        };
        state.q[..n].copy_from_slice(q0);
        let mut e = [0.0; MAX_TENDONS];
        model.excursions(q0, &mut e);
        for k in 0..model.m {
            state.x[k] = e[k] + tensions[k] / model.tendons[k].stiffness;
            // A drive with integral action starts holding its pre-tension (the conduit ratio
            // is 1 at z = 0), so it rests where it was put.
            let a = &model.actuators[k];
            if a.integral_rate > 0.0 {
                state.drive_integral[k] = tensions[k].min(a.force_limit);
            }
        }
        let mut out = FingerOutputs::zeroed();
        out.command = state.x;
        Ok(Self {
            model,
            states: [state; 2],
            cur: 0,
            out,
            kin: Kinematics::new(),
            gravity: Vector3::new(0.0, 0.0, -STANDARD_GRAVITY),
            time: 0.0,
            external: [0.0; MAX_ACTUATED],
            drive_dt: f64::NAN,
            drive_inv: [[0.0; MAX_TENDONS]; 2],
            slope_weight: [0.0; MAX_BODIES],
            mass: [[0.0; MAX_ACTUATED]; MAX_ACTUATED],
            bias: [0.0; MAX_ACTUATED],
            routing_eval: RoutingEval::default(),
            routing_probe: RoutingEval::default(),
        })
    }

    /// The model.
    pub fn model(&self) -> &FingerModel {
        &self.model
    }

    /// The state.
    pub fn state(&self) -> &FingerState {
        &self.states[self.cur & 1]
    }

    /// Replaces the state (e.g. to start a scenario elsewhere); rejects non-finite values.
    pub fn set_state(&mut self, state: FingerState) -> Result<(), SimError> {
        check_finite(&state)?;
        self.states = [state; 2];
        Ok(())
    }

    /// Outputs of the last step.
    pub fn outputs(&self) -> &FingerOutputs {
        &self.out
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Gravity in the finger's base frame, m/s².
    pub fn gravity(&self) -> &Vector3<f64> {
        &self.gravity
    }

    /// Sets gravity in the finger's base frame (hand orientation), m/s². No allocation.
    pub fn set_gravity(&mut self, g: Vector3<f64>) -> Result<(), SimError> {
        if let Some(&v) = g.iter().find(|v| !v.is_finite()) {
            return Err(SimError::NonFinite {
                what: "gravity",
                value: v,
            });
        }
        self.gravity = g;
        Ok(())
    }

    /// Sets external torques on the actuated joints (a disturbance, N·m; one per joint), held
    /// until changed. No allocation.
    pub fn set_external_torque(&mut self, torque: &[f64]) -> Result<(), SimError> {
        let n = self.model.n;
        check_values(torque, n, "external joint torques", "external joint torque")?;
        self.external[..n].copy_from_slice(torque);
        Ok(())
    }

    /// The external joint torques in force, N·m.
    pub fn external_torque(&self) -> &[f64] {
        &self.external[..self.model.n]
    }

    /// Moves hard stop `i` to angle `position` (rad). No allocation.
    pub fn set_hard_stop_position(&mut self, i: usize, position: f64) -> Result<(), SimError> {
        if i >= self.model.hard_stop_count {
            return Err(SimError::WrongLength {
                what: "hard stop index (stops configured)",
                len: i,
                expected: self.model.hard_stop_count,
            });
        }
        if !position.is_finite() {
            return Err(SimError::NonFinite {
                what: "hard stop position",
                value: position,
            });
        }
        self.model.hard_stops[i].position = position;
        Ok(())
    }

    /// Kinetic plus gravitational energy of the finger links (J), for diagnostics.
    pub fn link_energy(&mut self) -> f64 {
        let n = self.model.n;
        let s = &self.states[self.cur & 1];
        self.kin.update(&self.model.chain, &s.q[..n], &s.qd[..n]);
        self.kin.kinetic_energy(&self.model.chain)
            + self.kin.potential_energy(&self.model.chain, &self.gravity)
    }

    /// Advances the finger by `dt` seconds with the drives commanded to `x_d` (one entry per
    /// tendon, m). Never allocates and never panics; on a non-finite command or state it returns
    /// [`SimError::NonFinite`] (on a singular mass matrix [`SimError::SingularMass`]) and leaves
    /// the state and the time as they were (the outputs then describe the failed attempt).
    pub fn step(&mut self, dt: f64, x_d: &[f64]) -> Result<(), SimError> {
        self.step_with(dt, x_d, false)
    }

    /// [`step`](Self::step) with M(q), h(q, q̇) and q_full already computed for the current
    /// state (by a hand's paired dynamics, [`dynamics_scratch`](Self::dynamics_scratch)).
    pub(crate) fn step_prepared(&mut self, dt: f64, x_d: &[f64]) -> Result<(), SimError> {
        self.step_with(dt, x_d, true)
    }

    /// Where paired dynamics write M(q) (leading n × n block), h(q, q̇) and q_full (with the
    /// number of bodies) before [`step_prepared`](Self::step_prepared).
    pub(crate) fn dynamics_scratch(
        &mut self,
    ) -> (&mut JointMatrix, &mut JointVector, &mut Kinematics) {
        (&mut self.mass, &mut self.bias, &mut self.kin)
    }

    /// The body of [`step`](Self::step); `prepared`: the dynamics scratch holds M, h and
    /// q_full of the current state.
    #[inline]
    fn step_with(&mut self, dt: f64, x_d: &[f64], prepared: bool) -> Result<(), SimError> {
        self.begin(dt, x_d)?;
        // The step reads the current state and writes the other buffer, which becomes the
        // state only if the step succeeds.
        self.advance(dt, x_d, prepared)?;
        self.commit(dt);
        Ok(())
    }

    /// The checks before a step: the step size (a new one derives its constants) and the
    /// commanded actuator positions.
    #[inline(always)]
    fn begin(&mut self, dt: f64, x_d: &[f64]) -> Result<(), SimError> {
        // `drive_dt` is the last step that passed the check: repeated steps skip it.
        if dt != self.drive_dt {
            self.new_step_size(dt)?;
        }
        let m = self.model.m;
        check_values(
            x_d,
            m,
            "commanded actuator positions",
            "commanded actuator position",
        )
    }

    /// A step size other than the last one's: checked against the bound, and the constants
    /// that depend on it derived.
    #[cold]
    #[inline(never)]
    fn new_step_size(&mut self, dt: f64) -> Result<(), SimError> {
        self.model.check_step(dt)?;
        for (k, p) in self.model.actuators.iter().enumerate() {
            self.drive_inv[0][k] = 1.0 / (p.mass + dt * (p.viscous + p.kd()));
            self.drive_inv[1][k] = 1.0 / (p.mass + dt * p.viscous);
        }
        let chain = &self.model.chain;
        for (j, w) in self
            .slope_weight
            .iter_mut()
            .enumerate()
            .take(chain.bodies())
        {
            let (_, g) = chain.master_of(j);
            *w = dt * g * g;
        }
        self.drive_dt = dt;
        Ok(())
    }

    /// A step that succeeded: the buffer it wrote becomes the state.
    #[inline]
    fn commit(&mut self, dt: f64) {
        self.cur = (self.cur + 1) & 1;
        self.time += dt;
    }

    /// The body of [`FingerSim::step`]: reads the current state `s`, writes the used entries
    /// of the other buffer and `self.out`; `prepared`: M(q), h(q, q̇) and q_full of `s` are in
    /// the dynamics scratch already.
    #[inline]
    fn advance(&mut self, dt: f64, x_d: &[f64], prepared: bool) -> Result<(), SimError> {
        if !prepared {
            let n = self.model.n.min(MAX_ACTUATED);
            let chain = &self.model.chain;
            let s = &self.states[self.cur & 1];
            self.kin.update(chain, &s.q[..n], &s.qd[..n]);
            self.kin.mass_matrix(chain, &mut self.mass);
            self.kin.bias(chain, &self.gravity, &mut self.bias);
        }
        let mut forces = Forces::new();
        self.forces(dt, x_d, &mut forces);
        if self.model.integrator == Integrator::Implicit {
            return self.implicit(dt, x_d, &forces);
        }
        // Joint dynamics: (M + dt D) q̈ = τ − h, then the semi-implicit update.
        let mut inputs = JointInputs::new();
        self.joint_inputs(&forces, &mut inputs);
        let n = self.model.n.min(MAX_ACTUATED);
        let mut rhs: JointVector = [0.0; MAX_ACTUATED];
        semi_implicit_system(
            &self.model.chain,
            &mut self.mass,
            &self.bias,
            &inputs,
            &mut rhs,
        );
        cholesky_solve(&mut self.mass, n, &mut rhs)?;
        let s = &self.states[self.cur & 1];
        let (mut q1, mut qd1) = ([0.0; MAX_ACTUATED], [0.0; MAX_ACTUATED]);
        semi_implicit_joints(n, dt, &s.q, &s.qd, &rhs, &mut q1, &mut qd1);
        self.finish(dt, x_d, &q1, &qd1, 0)
    }

    /// A step of a finger paired in a hand whose M(q), h(q, q̇) and q_full the hand computed
    /// ([`dynamics_scratch`](Self::dynamics_scratch)'s q_full), up to its joint update: the
    /// checks, the tendons, conduits, stops, damping and friction, and what they give the
    /// joint update (semi-implicit only; the hand solves the pair's joints in lanes and ends
    /// the step with [`finish_paired`](Self::finish_paired)).
    /// The finger's inputs go to `inputs`.
    pub(crate) fn start_paired(
        &mut self,
        dt: f64,
        x_d: &[f64],
        inputs: &mut JointInputs,
    ) -> Result<(), SimError> {
        self.begin(dt, x_d)?;
        let mut forces = Forces::new();
        self.forces(dt, x_d, &mut forces);
        self.joint_inputs(&forces, inputs);
        Ok(())
    }

    /// The end of a paired step begun by [`start_paired`](Self::start_paired): the new joint
    /// angles and rates of the semi-implicit update (lane `lane` of `q1`, `qd1`), then the
    /// drives; on success the new state is the state.
    pub(crate) fn finish_paired(
        &mut self,
        dt: f64,
        x_d: &[f64],
        q1: &[F64x2; MAX_ACTUATED],
        qd1: &[F64x2; MAX_ACTUATED],
        lane: usize,
    ) -> Result<(), SimError> {
        self.finish(dt, x_d, q1, qd1, lane)?;
        self.commit(dt);
        Ok(())
    }

    /// The start-of-step evaluation (module docs, "Per step", steps 1–4): excursions,
    /// conduits, tensions and their outputs, joint torques, and per body the stop, damping
    /// and friction torques with their slopes; writes the conduit states of the next buffer.
    #[inline(always)]
    fn forces(&mut self, dt: f64, x_d: &[f64], forces: &mut Forces) {
        let md = &self.model;
        // The bounds, made visibly ≤ the array sizes, let the compiler drop the index checks.
        let (n, m) = (md.n.min(MAX_ACTUATED), md.m.min(MAX_TENDONS));
        let chain = &md.chain;
        let (s, next) = current_and_next(&mut self.states, self.cur);
        let out = &mut self.out;

        // Tendons and conduits: excursions e, their rates ė = Rᵀ q̇, and the moment arms R
        // of the torques below (constant, or R(q) of a guided finger: one branch per step).
        let mut e: TendonVector = [0.0; MAX_TENDONS];
        let Forces {
            ed,
            rho,
            stiff,
            slope,
            tau_extra,
        } = forces;
        let radii = match md.routing.as_deref() {
            None => {
                // Two tendons at a time, one per lane of an F64x2 (lane-wise IEEE operations
                // in the scalar order: the same bits), the odd one last.
                let mut k = 0;
                while k + 1 < m {
                    let (mut ek, mut edk) = (F64x2::splat(0.0), F64x2::splat(0.0));
                    for i in 0..n {
                        let r = F64x2::load(&md.radii[i], k);
                        ek += r * F64x2::splat(s.q[i]);
                        edk += r * F64x2::splat(s.qd[i]);
                    }
                    ek.store(&mut e, k);
                    edk.store(ed, k);
                    k += 2;
                }
                if k < m {
                    for i in 0..n {
                        e[k] += md.radii[i][k] * s.q[i];
                        ed[k] += md.radii[i][k] * s.qd[i];
                    }
                }
                &md.radii
            }
            Some(r) => {
                let eval = &mut self.routing_eval;
                r.evaluate(&s.q[..n], eval);
                r.excursions(eval, &s.q[..n], &mut e[..m]);
                for k in 0..m {
                    for i in 0..n {
                        ed[k] += eval.radii[i][k] * s.qd[i];
                    }
                }
                &eval.radii
            }
        };
        // Conduit ratios ρ_k = f_a / f_f (for the implicit step's Jacobian).
        // Two tendons at a time (one per lane of an F64x2, bit-identical), the odd one last.
        let mut k = 0;
        while k + 1 < m {
            let ld = |a: &[f64]| F64x2::load(a, k);
            let (stiffness, damping) = &md.tendon_pairs[k / 2];
            let (x, xd, ek, edk) = (ld(&s.x), ld(&s.xd), ld(&e), ld(ed));
            let v = F64x2::splat(0.5) * (xd + edk);
            let (z1, ratio) = md.conduit_pairs[k / 2].step_lanes(ld(&s.z), v, F64x2::splat(dt));
            z1.store(&mut next.z, k);
            let ff = tension_lanes(*stiffness, *damping, x - ek, xd - edk);
            ratio.store(rho, k);
            ff.store(&mut out.tension_finger, k);
            (ratio * ff).store(&mut out.tension_actuator, k);
            ld(x_d).store(&mut out.command, k);
            k += 2;
        }
        for k in k..m {
            let (e, ed) = (e[k], ed[k]);
            let mut z = s.z[k];
            let ratio = md.conduit_steppers[k].step(&mut z, 0.5 * (s.xd[k] + ed), dt);
            next.z[k] = z;
            let ff = md.tendons[k].tension(s.x[k] - e, s.xd[k] - ed);
            rho[k] = ratio;
            out.tension_finger[k] = ff;
            out.tension_actuator[k] = ratio * ff;
            out.command[k] = x_d[k];
        }
        let w = &md.internal_row;
        out.internal_tension = (0..m).map(|k| w[k] * out.tension_finger[k]).sum();
        for i in 0..n {
            out.joint_torque[i] = (0..m).map(|k| radii[i][k] * out.tension_finger[k]).sum();
        }

        // Joint-level torques per body, their implicit damping slopes and (for the implicit
        // step) their stop stiffnesses.
        let qf = self.kin.q_full();
        // A 1:1 mimic joint repeats its master's rate: reuse tanh(q̇ / ω_f).
        let mut last_tanh = (f64::NAN, 0.0);
        for (j, b) in chain.body_specs().iter().enumerate() {
            let (master, g) = chain.master_of(j);
            let qdj = g * s.qd[master];
            let q = qf[j];
            let mut t = 0.0;
            let mut c = 0.0;
            let mut kj = 0.0;
            out.limit_torque[j] = 0.0;
            if let Some((lo, hi)) = b.limits {
                // lo < hi: at most one side is engaged (the lower one iff q < lo), and the
                // other adds +0, kept so the sums are those of both sides.
                let (side, at) = if q < lo {
                    (StopSide::Lower, lo)
                } else {
                    (StopSide::Upper, hi)
                };
                let (t1, c1, k1) = md.limit_stops.torque_with_stiffness(side, at, q, qdj);
                let (t1, c1, k1) = (t1 + 0.0, c1 + 0.0, k1 + 0.0);
                out.limit_torque[j] = t1;
                t += t1;
                c += c1;
                kj += k1;
            }
            out.contact_torque[j] = 0.0;
            for hs in &md.hard_stops[..md.hard_stop_count] {
                if hs.body == j {
                    let (t1, c1, k1) =
                        hs.params
                            .torque_with_stiffness(hs.side, hs.position, q, qdj);
                    out.contact_torque[j] += t1;
                    t += t1;
                    c += c1;
                    kj += k1;
                }
            }
            t -= b.damping * qdj;
            c += b.damping;
            if b.friction > 0.0 {
                let arg = qdj * md.inv_friction_speed;
                let th = if arg == last_tanh.0 {
                    last_tanh.1
                } else {
                    arg.tanh()
                };
                last_tanh = (arg, th);
                t -= b.friction * th;
                c += md.friction_slope[j] * (1.0 - th * th);
            }
            // Projected on the actuated joints as it goes (G's entries in body order, as
            // `FingerChain::project` sums them).
            tau_extra[master] += g * t;
            slope[j] = c;
            stiff[j] = kj;
        }
    }

    /// What the semi-implicit joint update needs of `forces`, into `inputs`.
    #[inline]
    fn joint_inputs(&self, forces: &Forces, inputs: &mut JointInputs) {
        for i in 0..self.model.n.min(MAX_ACTUATED) {
            inputs.tendon[i] = self.out.joint_torque[i];
            inputs.other[i] = forces.tau_extra[i] + self.external[i];
        }
        for j in 0..self.model.chain.bodies().min(MAX_BODIES) {
            inputs.diag[j] = self.slope_weight[j] * forces.slope[j];
        }
    }

    /// The rest of an [`Integrator::Implicit`] step after [`forces`](Self::forces).
    #[inline]
    fn implicit(&mut self, dt: f64, x_d: &[f64], forces: &Forces) -> Result<(), SimError> {
        let md = &self.model;
        let (n, m) = (md.n.min(MAX_ACTUATED), md.m.min(MAX_TENDONS));
        let (s, next) = current_and_next(&mut self.states, self.cur);
        let out = &mut self.out;
        let radii = match md.routing.as_deref() {
            None => &md.radii,
            Some(_) => &self.routing_eval.radii,
        };
        let a = &mut self.mass;
        let h = &self.bias;
        let Forces {
            ed,
            rho,
            stiff,
            slope,
            tau_extra,
        } = forces;
        // A guided finger's geometric stiffness K_g = −Σ_k f_k ∂R_·k/∂q (symmetric: R is
        // the Jacobian of the excursions), by forward differences of R(q).
        let mut geo: JointMatrix = [[0.0; MAX_ACTUATED]; MAX_ACTUATED];
        let guided = if let Some(r) = md.routing.as_deref() {
            let probe = &mut self.routing_probe;
            for l in 0..n {
                let mut qp = s.q;
                qp[l] += GEOMETRIC_DIFF_STEP;
                r.evaluate(&qp[..n], probe);
                for i in 0..n {
                    let mut g = 0.0;
                    for k in 0..m {
                        g -= out.tension_finger[k] * (probe.radii[i][k] - radii[i][k]);
                    }
                    geo[i][l] = g * (1.0 / GEOMETRIC_DIFF_STEP);
                }
            }
            for i in 0..n {
                for l in 0..i {
                    let v = 0.5 * (geo[i][l] + geo[l][i]);
                    geo[i][l] = v;
                    geo[l][i] = v;
                }
            }
            true
        } else {
            false
        };
        let tendons = Linearised {
            geometric: guided.then_some(&geo),
            ed,
            rho,
            stiff,
            slope,
            radii,
            tau_extra,
            bias: h,
        };
        implicit_tail(md, dt, x_d, s, next, out, a, &self.external, &tendons)?;
        check_finite_used(next, n, m)
    }

    /// The end of a semi-implicit step: the joints' new angles and rates (lane `lane` of `q1`,
    /// `qd1`; generic over the lane type) into the next buffer, then the drives; the next
    /// state's finiteness checked.
    #[inline]
    fn finish<T: Lane>(
        &mut self,
        dt: f64,
        x_d: &[f64],
        q1: &[T; MAX_ACTUATED],
        qd1: &[T; MAX_ACTUATED],
        lane: usize,
    ) -> Result<(), SimError> {
        let md = &self.model;
        let (n, m) = (md.n.min(MAX_ACTUATED), md.m.min(MAX_TENDONS));
        let (s, next) = current_and_next(&mut self.states, self.cur);
        let out = &mut self.out;
        for i in 0..n {
            next.q[i] = q1[i].lane(lane);
            next.qd[i] = qd1[i].lane(lane);
        }

        // Drives, two at a time (one per lane of an F64x2, bit-identical), the odd one last.
        let inv = &self.drive_inv;
        let x_d = &x_d[..m];
        let mut k = 0;
        while k + 1 < m {
            let ld = |a: &[f64]| F64x2::load(a, k);
            let (force, xd1, x1, i1) = md.drive_pairs[k / 2].semi_implicit_step(
                [ld(&inv[0]), ld(&inv[1])],
                F64x2::splat(dt),
                ld(x_d),
                ld(&s.x),
                ld(&s.xd),
                ld(&s.drive_integral),
                ld(&out.tension_actuator),
            );
            force.store(&mut out.motor_force, k);
            xd1.store(&mut next.xd, k);
            x1.store(&mut next.x, k);
            i1.store(&mut next.drive_integral, k);
            k += 2;
        }
        if k < m {
            let (force, xd1, x1, i1) = md.drive_steppers[k].semi_implicit_step(
                [inv[0][k], inv[1][k]],
                dt,
                x_d[k],
                s.x[k],
                s.xd[k],
                s.drive_integral[k],
                out.tension_actuator[k],
            );
            out.motor_force[k] = force;
            next.xd[k] = xd1;
            next.x[k] = x1;
            next.drive_integral[k] = i1;
        }

        check_finite_used(next, n, m)
    }
}

/// The start-of-step evaluation of [`FingerSim::forces`] that the joint update uses.
struct Forces {
    /// Excursion rates ė, m/s.
    ed: TendonVector,
    /// Conduit ratios ρ = f_a / f_f.
    rho: TendonVector,
    /// Stop stiffness per body, N·m/rad.
    stiff: [f64; MAX_BODIES],
    /// Damping slope per body (joint damping, friction, stop damping), N·m·s/rad.
    slope: [f64; MAX_BODIES],
    /// Stop, damping and friction torques projected on the actuated joints, N·m.
    tau_extra: JointVector,
}

impl Forces {
    /// Before [`FingerSim::forces`]: zeros, and ratios of 1.
    #[inline(always)]
    fn new() -> Self {
        Self {
            ed: [0.0; MAX_TENDONS],
            rho: [1.0; MAX_TENDONS],
            stiff: [0.0; MAX_BODIES],
            slope: [0.0; MAX_BODIES],
            tau_extra: [0.0; MAX_ACTUATED],
        }
    }
}

/// The double-buffered state's current buffer (read) and the next one (written), for the
/// step counter `cur`.
#[inline(always)]
fn current_and_next(states: &mut [FingerState; 2], cur: usize) -> (&FingerState, &mut FingerState) {
    let [s0, s1] = states;
    if cur & 1 == 0 { (s0, s1) } else { (s1, s0) }
}

/// Angle step of the implicit step's forward differences of R(q), rad.
const GEOMETRIC_DIFF_STEP: f64 = 1e-6;

/// What the implicit step needs of the start-of-step evaluation in [`FingerSim::advance`].
struct Linearised<'a> {
    /// A guided finger's geometric stiffness K_g (None for constant moment arms), N·m/rad.
    geometric: Option<&'a JointMatrix>,
    /// Excursion rates ė, m/s.
    ed: &'a TendonVector,
    /// Conduit ratios ρ = f_a / f_f.
    rho: &'a TendonVector,
    /// Stop stiffness per body, N·m/rad.
    stiff: &'a [f64; MAX_BODIES],
    /// Damping slope per body (joint damping, friction, stop damping), N·m·s/rad.
    slope: &'a [f64; MAX_BODIES],
    /// Moment arms R (R(q) for a guided finger).
    radii: &'a [[f64; MAX_TENDONS]; MAX_ACTUATED],
    /// Stop, damping and friction torques projected on the actuated joints, N·m.
    tau_extra: &'a JointVector,
    /// Bias h(q, q̇) (Coriolis, centrifugal, gravity), N·m.
    bias: &'a JointVector,
}

/// The velocity and position update of [`Integrator::Implicit`] (module docs, "Implicit
/// step"): `a` holds M(q) on entry (overwritten by the factor), `out` the start-of-step
/// tensions (it gets the motor forces). Fixed-size arrays only; a system that is not
/// positive definite is [`SimError::SingularMass`].
#[allow(clippy::too_many_arguments)]
#[inline]
fn implicit_tail(
    md: &FingerModel,
    dt: f64,
    x_d: &[f64],
    s: &FingerState,
    next: &mut FingerState,
    out: &mut FingerOutputs,
    a: &mut JointMatrix,
    external: &JointVector,
    lin: &Linearised<'_>,
) -> Result<(), SimError> {
    let (n, m) = (md.n.min(MAX_ACTUATED), md.m.min(MAX_TENDONS));
    let chain = &md.chain;
    // θ h and θ² h²: the Jacobian's weights in (M + θ h C + θ² h² K) Δv.
    let dth = IMPLICIT_THETA * dt;
    let dt2 = dth * dth;
    // Joint rows: M + h D + h² Gᵀ K_stop G, and h K_stop q̇ on the right.
    let mut kv: JointVector = [0.0; MAX_ACTUATED];
    for j in 0..chain.bodies() {
        let (mj, gj) = chain.master_of(j);
        let g2 = gj * gj;
        a[mj][mj] += dth * g2 * lin.slope[j] + dt2 * g2 * lin.stiff[j];
        kv[mj] += g2 * lin.stiff[j] * s.qd[mj];
    }
    let mut rhs: JointVector = [0.0; MAX_ACTUATED];
    for i in 0..n {
        rhs[i] =
            dt * (out.joint_torque[i] + lin.tau_extra[i] + external[i] - lin.bias[i] - dth * kv[i]);
    }
    // Per tendon: the drive row, condensed into the joint rows (Schur complement).
    let mut drive_rhs: TendonVector = [0.0; MAX_TENDONS];
    let mut drive_inv: TendonVector = [0.0; MAX_TENDONS];
    let mut coupling: TendonVector = [0.0; MAX_TENDONS];
    let mut integral_rate: TendonVector = [0.0; MAX_TENDONS];
    let mut integral_slope: TendonVector = [0.0; MAX_TENDONS];
    for k in 0..m {
        let p = &md.actuators[k];
        let stepper = &md.drive_steppers[k];
        let d = stepper.force(x_d[k], s.x[k], s.xd[k], s.drive_integral[k]);
        out.motor_force[k] = d.force;
        let kx = stepper.position_slope(x_d[k], s.x[k], &d);
        // The integral term at the θ point too: I_θ = I + θ h İ(x_θ), İ linearised with
        // its slope k_ix = −∂İ/∂x.
        let kix = stepper.integral_slope(x_d[k], s.x[k], &d);
        integral_slope[k] = kix;
        let (ks, cs) = if out.tension_finger[k] > 0.0 {
            (md.tendons[k].stiffness, md.tendons[k].damping)
        } else {
            (0.0, 0.0)
        };
        let rho = lin.rho[k];
        let stretch_rate = s.xd[k] - lin.ed[k];
        // s_k = h c_s + h² k_s: the tendon's entry of h C + h² K.
        let sk = dth * cs + dt2 * ks;
        let ax = p.mass + dth * (p.viscous - d.slope) + dt2 * kx + dth * dt2 * kix + rho * sk;
        let inv = 1.0 / ax;
        let bx = dt
            * (d.force
                - out.tension_actuator[k]
                - p.viscous * s.xd[k]
                - dth * (kx * s.xd[k] + rho * ks * stretch_rate)
                + dth * (d.integral_rate - kix * dth * s.xd[k]));
        drive_rhs[k] = bx;
        drive_inv[k] = inv;
        coupling[k] = rho * sk;
        // R_k R_kᵀ s_k (1 − ρ s_k / a_k) on the left, R_k (h² k_s δ̇ + s_k b_k / a_k) on
        // the right.
        let w = sk * (1.0 - rho * sk * inv);
        let r = dth * dt * ks * stretch_rate + sk * bx * inv;
        for i in 0..n {
            let ri = lin.radii[i][k];
            rhs[i] += ri * r;
            let wi = w * ri;
            for l in 0..n {
                a[i][l] += wi * lin.radii[l][k];
            }
        }
        integral_rate[k] = d.integral_rate;
    }
    match lin.geometric {
        None => cholesky_solve(a, n, &mut rhs)?,
        Some(g) => {
            // With K_g in the Jacobian when the system stays positive definite; where K_g
            // makes it indefinite (a posture the tensions destabilise), without it.
            let (a0, rhs0) = (*a, rhs);
            for i in 0..n {
                let mut gv = 0.0;
                for l in 0..n {
                    a[i][l] += dt2 * g[i][l];
                    gv += g[i][l] * s.qd[l];
                }
                rhs[i] -= dt * dth * gv;
            }
            if cholesky_solve(a, n, &mut rhs).is_err() {
                *a = a0;
                rhs = rhs0;
                cholesky_solve(a, n, &mut rhs)?;
            }
        }
    }
    for i in 0..n {
        next.qd[i] = s.qd[i] + rhs[i];
        next.q[i] = s.q[i] + dt * (s.qd[i] + IMPLICIT_THETA * rhs[i]);
    }
    for k in 0..m {
        let mut rdq = 0.0;
        for i in 0..n {
            rdq += lin.radii[i][k] * rhs[i];
        }
        next.xd[k] = s.xd[k] + (drive_rhs[k] + coupling[k] * rdq) * drive_inv[k];
        next.x[k] = s.x[k] + dt * (s.xd[k] + IMPLICIT_THETA * (next.xd[k] - s.xd[k]));
        // I⁺ = I + h İ(x_θ), with x_θ − x = θ Δx.
        let rate = integral_rate[k] - IMPLICIT_THETA * integral_slope[k] * (next.x[k] - s.x[k]);
        let limit = md.actuators[k].force_limit;
        next.drive_integral[k] = (s.drive_integral[k] + dt * rate).clamp(-limit, limit);
    }
    // The forces at the end of the step, linearised as in the update: f + k_s Δδ + c_s Δδ̇
    // (pull-only), F − k_x Δx + ∂F/∂ẋ Δẋ.
    for k in 0..m {
        let f = out.tension_finger[k];
        if f > 0.0 {
            let t = &md.tendons[k];
            let mut dd = next.x[k] - s.x[k];
            let mut rate = next.xd[k];
            for i in 0..n {
                dd -= lin.radii[i][k] * (next.q[i] - s.q[i]);
                rate -= lin.radii[i][k] * next.qd[i];
            }
            let old_rate = s.xd[k] - lin.ed[k];
            let f1 = (f + t.stiffness * dd + t.damping * (rate - old_rate)).max(0.0);
            out.tension_finger[k] = f1;
        }
        // The conduit state advanced with the end-of-step sliding speed (the one the drive
        // and finger reached), which sets the ratio reported and used from the next step on.
        let mut ed1 = 0.0;
        for i in 0..n {
            ed1 += lin.radii[i][k] * next.qd[i];
        }
        let mut z = s.z[k];
        let ratio = md.conduit_steppers[k].step(&mut z, 0.5 * (next.xd[k] + ed1), dt);
        next.z[k] = z;
        out.tension_actuator[k] = ratio * out.tension_finger[k];
        let p = &md.actuators[k];
        let stepper = &md.drive_steppers[k];
        let d = stepper.force(x_d[k], s.x[k], s.xd[k], s.drive_integral[k]);
        let kx = stepper.position_slope(x_d[k], s.x[k], &d);
        out.motor_force[k] = (d.force - kx * (next.x[k] - s.x[k])
            + d.slope * (next.xd[k] - s.xd[k])
            + (next.drive_integral[k] - s.drive_integral[k]))
            .clamp(-p.force_limit, p.force_limit);
    }
    let w = &md.internal_row;
    out.internal_tension = (0..m).map(|k| w[k] * out.tension_finger[k]).sum();
    for i in 0..n {
        out.joint_torque[i] = (0..m)
            .map(|k| lin.radii[i][k] * out.tension_finger[k])
            .sum();
    }
    Ok(())
}

/// `values` must have `expected` entries (else [`SimError::WrongLength`] naming `what`) and
/// all be finite (else [`SimError::NonFinite`] naming `each`).
fn check_values(
    values: &[f64],
    expected: usize,
    what: &'static str,
    each: &'static str,
) -> Result<(), SimError> {
    if values.len() != expected {
        return Err(SimError::WrongLength {
            what,
            len: values.len(),
            expected,
        });
    }
    if let Some(&v) = values.iter().find(|v| !v.is_finite()) {
        return Err(SimError::NonFinite {
            what: each,
            value: v,
        });
    }
    Ok(())
}

/// [`check_finite`] for a state whose entries beyond the first `n` joints and `m` tendons are
/// copies of an already checked state: only the used entries are tested on the fast path.
#[inline]
fn check_finite_used(s: &FingerState, n: usize, m: usize) -> Result<(), SimError> {
    let (n, m) = (n.min(MAX_ACTUATED), m.min(MAX_TENDONS));
    // A NaN or infinity in any entry makes the sum non-finite (an overflow of finite entries
    // too: the full check then finds nothing). Short independent sums, then their total.
    let mut joints = 0.0;
    for i in 0..n {
        joints += s.q[i] + s.qd[i];
    }
    // Two tendons per lane of an F64x2 (the order of the sum does not change whether it is
    // finite, bar an overflow of finite entries, which the full check then clears).
    let ld = |a: &TendonVector, k: usize| F64x2::load(a, k);
    let mut pairs = F64x2::splat(0.0);
    let mut k = 0;
    while k + 1 < m {
        pairs += (ld(&s.x, k) + ld(&s.xd, k)) + (ld(&s.z, k) + ld(&s.drive_integral, k));
        k += 2;
    }
    let [a, b] = pairs.lanes();
    let mut tendons = a + b;
    if k < m {
        tendons += (s.x[k] + s.xd[k]) + (s.z[k] + s.drive_integral[k]);
    }
    if (joints + tendons).is_finite() {
        Ok(())
    } else {
        check_finite(s)
    }
}

fn check_finite(s: &FingerState) -> Result<(), SimError> {
    // Fast path: a NaN or infinity anywhere makes the sum non-finite.
    let sum: f64 =
        s.q.iter()
            .chain(&s.qd)
            .chain(&s.x)
            .chain(&s.xd)
            .chain(&s.z)
            .chain(&s.drive_integral)
            .sum();
    if sum.is_finite() {
        return Ok(());
    }
    let groups: [(&'static str, &[f64]); 6] = [
        ("joint angle", &s.q),
        ("joint rate", &s.qd),
        ("actuator position", &s.x),
        ("actuator velocity", &s.xd),
        ("conduit friction state", &s.z),
        ("drive integral term", &s.drive_integral),
    ];
    for (what, vals) in groups {
        if let Some(&v) = vals.iter().find(|v| !v.is_finite()) {
            return Err(SimError::NonFinite { what, value: v });
        }
    }
    Ok(())
}
