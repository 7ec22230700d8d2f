//! Several fingers simulated together as one hand, stepped at one physics rate.
//!
//! The fingers of a hand share only the palm, which is fixed; they do not interact
//! dynamically, so the hand steps each finger with its own command. The hand orientation is
//! one gravity vector in the hand's (URDF root) frame, turned into each finger's base frame.

use nalgebra::Vector3;
use sinew_core::{RoutingEval, TendonMap, TensionBounds};

use crate::SimError;
use crate::finger_sim::{FingerModel, FingerSim, TendonVector};
use crate::hand_model::HandModel;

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
#[derive(Debug, Clone)]
pub struct HandSim {
    names: Vec<String>,
    fingers: Vec<FingerSim>,
    dt: f64,
    steps: u64,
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
        Ok(Self {
            names,
            fingers,
            dt,
            steps: 0,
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
        Ok(Self {
            names,
            fingers,
            dt,
            steps: 0,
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
        for (i, (f, c)) in self.fingers.iter_mut().zip(commands).enumerate() {
            let m = f.model().tendons();
            if let Err(error) = f.step(self.dt, &c[..m]) {
                return Err(HandSimError::new(i, &self.names[i], error));
            }
        }
        self.steps += 1;
        Ok(())
    }
}
