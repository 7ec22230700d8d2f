//! Several fingers simulated together as one hand, stepped at one physics rate.
//!
//! The fingers of a hand share only the palm, which is fixed; they do not interact
//! dynamically, so the hand steps each finger with its own command. The hand orientation is
//! one gravity vector in the hand's (URDF root) frame, turned into each finger's base frame.

use nalgebra::Vector3;
use sinew_core::{RoutingEval, TendonMap, TensionBounds};

use crate::SimError;
use crate::chain::{MAX_ACTUATED, MAX_BODIES};
use crate::dynamics::{ChainLanes, Frames, cholesky_solve_lanes, pivot_result};
use crate::finger_sim::{FingerModel, FingerSim, TendonVector};
use crate::hand_model::HandModel;
use crate::integrator::Integrator;
use crate::joint_update::{JointInputs, semi_implicit_joints, semi_implicit_system};
use crate::lanes::F64x2;

/// A failure of one finger of a hand: building it or stepping it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("finger `{name}`: {error}")]
pub struct HandSimError {
    /// Zero-based finger index (`usize::MAX` when the finger is not in the hand).
    pub finger: usize,
    /// The finger's name.
    pub name: String,
    /// What went wrong.
    pub error: SimError,
}

impl HandSimError {
    /// An error of finger `finger` called `name` (built only on the error path).
    pub fn new(finger: usize, name: &str, error: SimError) -> Self {
        Self {
            finger,
            name: name.to_string(),
            error,
        }
    }
}

/// Pre-tension of every tendon at the start of a run, as a fraction of the way from f_min to
/// f_max: f_pre = f_min + 0.1 (f_max − f_min). **Assumption** (the paper does not say how the
/// finger starts).
pub const PRETENSION_FRACTION: f64 = 0.1;

/// How one finger starts: at rest at joint angles q0, the actuators holding at
/// x = e(q0) + f / k_s, with tendon tensions f that apply no joint torque — f along the
/// positive null vector a = W⁺ of R (eq. 3; of R(q0) for a guided finger), the lowest
/// tension f_pre:
/// f_k = f_pre a_k / min a (lowered, if need be, so that the highest stays within f_max).
#[derive(Debug, Clone, PartialEq)]
pub struct FingerStart {
    /// Initial joint angles q0, rad (one per actuated joint).
    pub q0: Vec<f64>,
    /// The lowest pre-tension f_pre, N.
    pub pretension: f64,
    /// The highest tension the start may have, N (the upper bound f_max).
    pub f_max: f64,
}

/// The start tensions of a finger with tendon map `map` for the lowest tension `pretension`
/// and the upper bound `f_max`: zero joint torque (f ∝ a = W⁺), min f = pretension, max f
/// at most f_max.
pub fn start_tensions(map: &TendonMap, pretension: f64, f_max: f64, out: &mut [f64]) {
    let a = map.a();
    let lo = a.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = a.iter().copied().fold(0.0, f64::max);
    let f_low = pretension.min(f_max * lo / hi);
    for (o, &ak) in out.iter_mut().zip(a) {
        *o = f_low * ak / lo;
    }
}

/// A guided finger's map at its start posture `q0` (its null vector then gives tensions
/// without joint torque there); `None` for constant moment arms, a `q0` of the wrong size
/// (refused later) or a map that is not valid at `q0` (the model's reference map is used).
fn start_map(model: &FingerModel, q0: &[f64]) -> Option<TendonMap> {
    let routing = model.routing()?;
    if q0.len() != model.joints() || !q0.iter().all(|v| v.is_finite()) {
        return None;
    }
    let mut map = model.map().clone();
    let mut eval = RoutingEval::default();
    routing.map_at(q0, &mut eval, &mut map).ok()?;
    Some(map)
}

impl FingerStart {
    /// At q0 = 0 with the default pre-tension for `bounds` ([`PRETENSION_FRACTION`]) and
    /// f_max.
    pub fn at_rest(joints: usize, bounds: TensionBounds) -> Self {
        Self::at(vec![0.0; joints], bounds)
    }

    /// At `q0` with the default pre-tension for `bounds` and f_max.
    pub fn at(q0: Vec<f64>, bounds: TensionBounds) -> Self {
        Self {
            q0,
            pretension: default_pretension(bounds),
            f_max: bounds.f_max(),
        }
    }
}

/// The default pre-tension for `bounds`: f_min + [`PRETENSION_FRACTION`] (f_max − f_min), N.
pub fn default_pretension(bounds: TensionBounds) -> f64 {
    bounds.f_min() + PRETENSION_FRACTION * (bounds.f_max() - bounds.f_min())
}

/// A hand: fingers, stepped together.
///
/// Fingers whose chains have the same shape (the same bodies, joints, mimic couplings and
/// per body the same code path: principal axis, identity origin rotation, diagonal inertia)
/// are paired once at construction: each step, the kinematics, M(q) and h(q, q̇) of a pair
/// are computed together, one finger per lane of an SSE2 register ([`F64x2`]); each finger
/// evaluates its own tendons, conduits, stops and friction; with the semi-implicit step (the
/// default) the joint update — (M + h D) q̈ = τ − h, its L D Lᵀ solve and the integration —
/// runs in lanes again, and each finger finishes with its own drives (the implicit step
/// finishes each finger alone from the shared M and h). Lane-wise arithmetic is the scalar
/// arithmetic, so a paired finger's trajectory is bit-identical to the finger stepped alone
/// ([`FingerSim::step`]).
#[derive(Debug, Clone)]
pub struct HandSim {
    names: Vec<String>,
    fingers: Vec<FingerSim>,
    dt: f64,
    steps: u64,
    /// Per finger: alone, or the first or second member of pair `p`.
    roles: Vec<Role>,
    pairs: Vec<Pair>,
}

/// A finger's part in the paired dynamics.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Role {
    Alone,
    First(usize),
    Second(usize),
}

/// Two fingers of the same shape whose dynamics run in the lanes of [`F64x2`].
#[derive(Debug, Clone)]
struct Pair {
    /// The fingers (first < second).
    fingers: [usize; 2],
    /// Their chains' ids when paired: a finger replaced since (through
    /// [`HandSim::fingers_mut`]) makes the pair step its fingers alone.
    chain_ids: [u64; 2],
    lanes: ChainLanes<F64x2>,
    frames: Frames<F64x2>,
    /// Scratch for the pair's M(q) (leading n × n block; M + h D and its factor in the
    /// semi-implicit step).
    mass: [[F64x2; MAX_ACTUATED]; MAX_ACTUATED],
    /// The pair's h(q, q̇).
    bias: [F64x2; MAX_ACTUATED],
    /// The pair's q and q̇ (first n entries).
    q: [F64x2; MAX_ACTUATED],
    qd: [F64x2; MAX_ACTUATED],
    /// Scratch for what each finger's own step gives the joint update.
    inputs: [JointInputs; 2],
}

impl Pair {
    /// The fingers still carry the chains the pair was built for.
    #[inline]
    fn current(&self, fingers: &[FingerSim]) -> bool {
        self.fingers
            .iter()
            .zip(&self.chain_ids)
            .all(|(&f, &id)| fingers.get(f).is_some_and(|f| f.model().chain().id() == id))
    }

    /// M(q), h(q, q̇) and q_full of both fingers at their current states, in lanes (the
    /// pair's scratch, with q and q̇), q_full copied into each finger's scratch (no
    /// allocation).
    fn dynamics(&mut self, fingers: &mut [FingerSim]) {
        let [ia, ib] = self.fingers;
        let n = self.lanes.joints().min(MAX_ACTUATED);
        let (q, qd) = (&mut self.q, &mut self.qd);
        let (sa, sb) = (fingers[ia].state(), fingers[ib].state());
        for i in 0..n {
            q[i] = F64x2::new(sa.q[i], sb.q[i]);
            qd[i] = F64x2::new(sa.qd[i], sb.qd[i]);
        }
        let (ga, gb) = (*fingers[ia].gravity(), *fingers[ib].gravity());
        let gravity = ga.zip_map(&gb, F64x2::new);
        self.frames.update(&self.lanes, &q[..n], &qd[..n]);
        self.frames.mass_matrix(&self.lanes, &mut self.mass);
        self.frames.bias(&self.lanes, &gravity, &mut self.bias);
        let nb = self.lanes.bodies().min(MAX_BODIES);
        let q_full = self.frames.q_full_lanes();
        for (lane, f) in [ia, ib].into_iter().enumerate() {
            let (_, _, kin) = fingers[f].dynamics_scratch();
            let qf = kin.q_full_mut();
            for j in 0..nb {
                qf[j] = q_full[j].lanes()[lane];
            }
            kin.set_bodies(nb);
        }
    }

    /// [`dynamics`](Self::dynamics), and M(q) and h(q, q̇) copied out of the lanes into each
    /// finger's scratch, for [`FingerSim::step_prepared`] (the implicit step).
    fn prepare(&mut self, fingers: &mut [FingerSim]) {
        self.dynamics(fingers);
        let n = self.lanes.joints().min(MAX_ACTUATED);
        let (m, h) = (&self.mass, &self.bias);
        for (lane, f) in self.fingers.into_iter().enumerate() {
            let (mass, bias, _) = fingers[f].dynamics_scratch();
            for i in 0..n {
                for l in 0..n {
                    mass[i][l] = m[i][l].lanes()[lane];
                }
                bias[i] = h[i].lanes()[lane];
            }
        }
    }

    /// Both fingers take the semi-implicit step: their joint update can run in lanes.
    #[inline]
    fn semi_implicit(&self, fingers: &[FingerSim]) -> bool {
        self.fingers
            .iter()
            .all(|&f| fingers[f].model().integrator() == Integrator::SemiImplicit)
    }
}

/// Pairs the fingers of the same shape, in order (each finger with the first unpaired one
/// after it that matches).
fn pairing(fingers: &[FingerSim]) -> (Vec<Role>, Vec<Pair>) {
    let mut roles = vec![Role::Alone; fingers.len()];
    let mut pairs = Vec::new();
    for a in 0..fingers.len() {
        if roles[a] != Role::Alone {
            continue;
        }
        let ca = fingers[a].model().chain();
        for b in (a + 1)..fingers.len() {
            if roles[b] != Role::Alone {
                continue;
            }
            let cb = fingers[b].model().chain();
            if let Some(lanes) = ChainLanes::pair(ca.lanes(), cb.lanes()) {
                roles[a] = Role::First(pairs.len());
                roles[b] = Role::Second(pairs.len());
                pairs.push(Pair {
                    fingers: [a, b],
                    chain_ids: [ca.id(), cb.id()],
                    lanes,
                    frames: Frames::new(),
                    mass: [[F64x2::splat(0.0); MAX_ACTUATED]; MAX_ACTUATED],
                    bias: [F64x2::splat(0.0); MAX_ACTUATED],
                    q: [F64x2::splat(0.0); MAX_ACTUATED],
                    qd: [F64x2::splat(0.0); MAX_ACTUATED],
                    inputs: [JointInputs::new(); 2],
                });
                break;
            }
        }
    }
    (roles, pairs)
}

impl HandSim {
    /// A hand of `fingers` stepped at `dt` seconds; every finger's model must accept `dt`.
    /// The fingers are named `finger0`, `finger1`, … ([`from_model`](Self::from_model) takes
    /// the hand file's names).
    pub fn new(fingers: Vec<FingerSim>, dt: f64) -> Result<Self, HandSimError> {
        let names: Vec<String> = (0..fingers.len()).map(|i| format!("finger{i}")).collect();
        for (i, f) in fingers.iter().enumerate() {
            f.model()
                .check_step(dt)
                .map_err(|error| HandSimError::new(i, &names[i], error))?;
        }
        let (roles, pairs) = pairing(&fingers);
        Ok(Self {
            names,
            fingers,
            dt,
            steps: 0,
            roles,
            pairs,
        })
    }

    /// The hand of `model`, each finger started as `starts[i]` says (one entry per finger, in
    /// the model's order), with the model's gravity and physics step.
    ///
    /// # Errors
    /// [`HandSimError`] naming the finger: a start of the wrong size or not finite, or a
    /// wrong number of starts ([`SimError::WrongLength`]).
    pub fn from_model(model: HandModel, starts: &[FingerStart]) -> Result<Self, HandSimError> {
        let (names, models, gravity, dt) = model.into_parts();
        if starts.len() != models.len() {
            return Err(HandSimError::new(
                starts.len().min(models.len()),
                "",
                SimError::WrongLength {
                    what: "finger starts",
                    len: starts.len(),
                    expected: models.len(),
                },
            ));
        }
        let mut fingers = Vec::with_capacity(models.len());
        for (i, (model, start)) in models.into_iter().zip(starts).enumerate() {
            let err = |e| HandSimError::new(i, &names[i], e);
            let mut tensions = [0.0; sinew_core::MAX_TENDONS];
            let m = model.tendons();
            let at_q0 = start_map(&model, &start.q0);
            start_tensions(
                at_q0.as_ref().unwrap_or(model.map()),
                start.pretension,
                start.f_max,
                &mut tensions[..m],
            );
            let mut sim =
                FingerSim::with_tensions(model, &start.q0, &tensions[..m]).map_err(err)?;
            sim.set_gravity(gravity[i]).map_err(err)?;
            fingers.push(sim);
        }
        let (roles, pairs) = pairing(&fingers);
        Ok(Self {
            names,
            fingers,
            dt,
            steps: 0,
            roles,
            pairs,
        })
    }

    /// The physics step, s.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Simulated time since construction, s (steps × dt).
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.dt
    }

    /// Finger names, in order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The fingers.
    pub fn fingers(&self) -> &[FingerSim] {
        &self.fingers
    }

    /// The pairs of fingers (by index, first < second) whose kinematics, M(q) and h(q, q̇)
    /// are computed together, one per SSE2 lane (see [`HandSim`]); decided at construction.
    pub fn paired_fingers(&self) -> impl Iterator<Item = [usize; 2]> + '_ {
        self.pairs.iter().map(|p| p.fingers)
    }

    /// The fingers, mutable (state, stops, gravity, external torques).
    pub fn fingers_mut(&mut self) -> &mut [FingerSim] {
        &mut self.fingers
    }

    /// Sets gravity given in the hand's root frame, m/s², rotating it into each finger's base
    /// frame with the base pose from the hand file. No allocation.
    pub fn set_gravity(&mut self, g_root: Vector3<f64>) -> Result<(), HandSimError> {
        for (i, f) in self.fingers.iter_mut().enumerate() {
            let g = f.model().chain().base_pose().rotation.inverse() * g_root;
            f.set_gravity(g)
                .map_err(|error| HandSimError::new(i, &self.names[i], error))?;
        }
        Ok(())
    }

    /// Advances every finger by one physics step with its commanded actuator positions
    /// (`commands[i]`, first n + 1 entries used). No allocation but on the error path.
    ///
    /// # Errors
    /// The first failing finger's, with the fingers before it stepped and it and the ones
    /// after it keeping their states (a pair's fingers are stepped together, at its first
    /// finger's turn; the second finger of a pair whose first fails may have its outputs
    /// describe the attempted step).
    pub fn step(&mut self, commands: &[TendonVector]) -> Result<(), HandSimError> {
        if commands.len() != self.fingers.len() {
            return Err(HandSimError::new(
                commands.len().min(self.fingers.len()),
                "",
                SimError::WrongLength {
                    what: "per-finger commands",
                    len: commands.len(),
                    expected: self.fingers.len(),
                },
            ));
        }
        for (i, c) in commands.iter().enumerate() {
            let prepared = match self.roles.get(i) {
                Some(&Role::First(p)) => {
                    let pair = &mut self.pairs[p];
                    let current = pair.current(&self.fingers);
                    if current && pair.semi_implicit(&self.fingers) {
                        self.step_pair(p, commands)?;
                        continue;
                    }
                    if current {
                        pair.prepare(&mut self.fingers);
                    }
                    current
                }
                Some(&Role::Second(p)) => {
                    let pair = &self.pairs[p];
                    let current = pair.current(&self.fingers);
                    if current && pair.semi_implicit(&self.fingers) {
                        // Stepped with its first finger.
                        continue;
                    }
                    current
                }
                _ => false,
            };
            let f = &mut self.fingers[i];
            let m = f.model().tendons();
            let r = if prepared {
                f.step_prepared(self.dt, &c[..m])
            } else {
                f.step(self.dt, &c[..m])
            };
            if let Err(error) = r {
                return Err(HandSimError::new(i, &self.names[i], error));
            }
        }
        self.steps += 1;
        Ok(())
    }

    /// One semi-implicit step of pair `p` (both fingers current and semi-implicit): the
    /// dynamics in lanes, each finger's tendons, stops and friction alone, the joint update
    /// ((M + h D) q̈ = τ − h, its L D Lᵀ solve and the integration) in lanes again, then each
    /// finger's drives. Errors as the fingers stepped one after the other would give them:
    /// the first finger's, else the second's (the first has then stepped).
    fn step_pair(&mut self, p: usize, commands: &[TendonVector]) -> Result<(), HandSimError> {
        let dt = self.dt;
        let pair = &mut self.pairs[p];
        let [ia, ib] = pair.fingers;
        let fingers = &mut self.fingers;
        let names = &self.names;
        let error = |i: usize, e| HandSimError::new(i, &names[i], e);
        pair.dynamics(fingers);
        let ca = &commands[ia][..fingers[ia].model().tendons()];
        let cb = &commands[ib][..fingers[ib].model().tendons()];
        let inputs = &mut pair.inputs;
        fingers[ia]
            .start_paired(dt, ca, &mut inputs[0])
            .map_err(|e| error(ia, e))?;
        // A second finger that fails its checks leaves its inputs as they were (finite values
        // of an earlier step or zeros: solved and discarded).
        let started_b = fingers[ib].start_paired(dt, cb, &mut inputs[1]);
        let chain = fingers[ia].model().chain();
        let n = chain.joints().min(MAX_ACTUATED);
        let mut rhs = [F64x2::splat(0.0); MAX_ACTUATED];
        semi_implicit_system(chain, &mut pair.mass, &pair.bias, inputs, &mut rhs);
        let [failed_a, failed_b] = cholesky_solve_lanes(&mut pair.mass, n, &mut rhs);
        pivot_result(failed_a).map_err(|e| error(ia, e))?;
        let mut q1 = [F64x2::splat(0.0); MAX_ACTUATED];
        let mut qd1 = [F64x2::splat(0.0); MAX_ACTUATED];
        let (q, qd) = (&pair.q, &pair.qd);
        semi_implicit_joints(n, F64x2::splat(dt), q, qd, &rhs, &mut q1, &mut qd1);
        fingers[ia]
            .finish_paired(dt, ca, &q1, &qd1, 0)
            .map_err(|e| error(ia, e))?;
        started_b.map_err(|e| error(ib, e))?;
        pivot_result(failed_b).map_err(|e| error(ib, e))?;
        fingers[ib]
            .finish_paired(dt, cb, &q1, &qd1, 1)
            .map_err(|e| error(ib, e))
    }
}
