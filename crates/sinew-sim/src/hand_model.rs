//! The plant of a whole hand built from its hand file: one [`FingerModel`] per finger, every
//! per-tendon attribute of the file mapped once, gravity turned into each finger's base frame.
//!
//! This is the one path from a [`sinew_urdf::Hand`] to simulated fingers; the scenario
//! runner, the benchmarks and user code all build their plant here. A finger whose tendons
//! run through guide sites ([`Finger::routing`]) becomes a guided [`FingerModel`]
//! ([`FingerModel::with_routing`]): moment arms R(q), excursions from the path lengths.

use nalgebra::Vector3;
use sinew_urdf::{Finger, Hand};

use crate::SimError;
use crate::actuator::ActuatorParams;
use crate::chain::FingerChain;
use crate::conduit::ConduitParams;
use crate::contact::{HardStop, StopParams, StopSide};
use crate::finger_sim::{FingerModel, FingerParams, STANDARD_GRAVITY};
use crate::hand_sim::HandSimError;
use crate::integrator::Integrator;
use crate::tendon::TendonParams;

/// Default physics step, s (10 kHz). **Assumption**: well inside the derived step bound of
/// the reference hand (≈ 2.5 · 10⁻⁴ s, `docs/simulation.md`). A hand whose fingers need a
/// smaller step gets [`DEFAULT_PHYSICS_STEP`] / k with the smallest whole k they accept
/// (so that the step still divides a 1 ms control period).
pub const DEFAULT_PHYSICS_STEP: f64 = 1e-4;

/// Largest gravity magnitude of a plant, m/s² (about 100 g; beyond it the joint-limit stops
/// no longer hold a finger and the state overflows).
pub const MAX_GRAVITY: f64 = 1000.0;

/// A rigid obstacle on one joint of one finger (the "finger against a hard surface" of
/// Sec. IV-C), named as in the hand file.
#[derive(Debug, Clone, PartialEq)]
pub struct Obstacle {
    /// The finger's name.
    pub finger: String,
    /// The joint's name (an actuated or mimic joint of the finger).
    pub joint: String,
    /// The stop angle, rad.
    pub position: f64,
    /// Which side is blocked.
    pub side: StopSide,
    /// Stiffness and damping of the contact.
    pub params: StopParams,
}

/// Everything about the simulated plant that the hand file does not say. Every default is
/// an assumption of this project (`docs/simulation.md`, "Parameters the paper does not
/// give").
#[derive(Debug, Clone, PartialEq)]
pub struct PlantOptions {
    /// Gravity in the hand's root frame (the URDF root link), m/s². Default (0, 0, −g₀) with
    /// g₀ = [`STANDARD_GRAVITY`].
    pub gravity: [f64; 3],
    /// Physics step, s, checked against each finger's derived step bound; `None` (the
    /// default) takes [`DEFAULT_PHYSICS_STEP`] / k with the smallest whole k that every
    /// finger's bound accepts.
    pub dt: Option<f64>,
    /// Whether the conduits have friction (the hand file's `conduit_friction` μ and
    /// `wrap_angle` Θ as capstan(μ, Θ), or the defaults where the file gives none).
    pub conduit_friction: bool,
    /// The drive of every tendon (default [`ActuatorParams::default`]).
    pub drive: ActuatorParams,
    /// Stiffness and damping of the URDF joint-limit stops.
    pub limit_stops: StopParams,
    /// Rigid obstacles.
    pub obstacles: Vec<Obstacle>,
    /// The fixed-step scheme of every finger (default [`Integrator::SemiImplicit`]). With
    /// [`Integrator::Implicit`] and `dt: None` the step is [`crate::DEFAULT_IMPLICIT_STEP`] / k
    /// (the smallest whole k the bounds accept) instead of [`DEFAULT_PHYSICS_STEP`] / k.
    pub integrator: Integrator,
}

impl Default for PlantOptions {
    fn default() -> Self {
        Self {
            gravity: [0.0, 0.0, -STANDARD_GRAVITY],
            dt: None,
            conduit_friction: true,
            drive: ActuatorParams::default(),
            limit_stops: StopParams::default(),
            obstacles: Vec::new(),
            integrator: Integrator::SemiImplicit,
        }
    }
}

/// The validated plant of a hand: one [`FingerModel`] per finger in the hand file's order,
/// each with its gravity vector in its own base frame and the physics step checked.
#[derive(Debug, Clone)]
pub struct HandModel {
    names: Vec<String>,
    fingers: Vec<FingerModel>,
    gravity: Vec<Vector3<f64>>,
    dt: f64,
}

/// The per-finger parameters of `finger` from its hand-file attributes and `options`.
pub fn finger_params(finger: &Finger, options: &PlantOptions) -> FingerParams {
    let m = finger.tendons().len();
    let mut params = FingerParams::defaults(m);
    for (k, t) in finger.tendons().iter().enumerate() {
        params.tendons[k] = TendonParams::from_optional(t.stiffness, t.damping);
        params.conduits[k] = if options.conduit_friction {
            ConduitParams::of_tendon(t)
        } else {
            ConduitParams::frictionless()
        };
    }
    params.actuators.fill(options.drive);
    params.limit_stops = options.limit_stops;
    params.integrator = options.integrator;
    params
}

impl HandModel {
    /// The plant of every finger of `hand`.
    ///
    /// # Errors
    /// [`HandSimError`] naming the finger: a chain that cannot be built (see
    /// [`FingerChain::from_urdf`]), a bad parameter, an obstacle on an unknown finger or
    /// joint, a non-finite gravity, or a step above the finger's derived bound
    /// ([`SimError::StepTooLarge`] names the largest stable step).
    pub fn from_hand(hand: &Hand, options: &PlantOptions) -> Result<Self, HandSimError> {
        let all: Vec<&str> = hand.fingers().iter().map(|f| f.name()).collect();
        Self::from_hand_fingers(hand, &all, options)
    }

    /// The plant of the fingers of `hand` called `names`, in that order (an obstacle on a
    /// finger of the hand that is not among them is ignored).
    ///
    /// # Errors
    /// As [`from_hand`](Self::from_hand), and [`SimError::UnknownFinger`] for a name that is
    /// not a finger of the hand.
    pub fn from_hand_fingers(
        hand: &Hand,
        names: &[&str],
        options: &PlantOptions,
    ) -> Result<Self, HandSimError> {
        let g_root = Vector3::from(options.gravity);
        let mut selected = Vec::with_capacity(names.len());
        for (i, &name) in names.iter().enumerate() {
            let finger = hand.finger(name).ok_or_else(|| {
                HandSimError::new(
                    i,
                    name,
                    SimError::UnknownFinger {
                        finger: name.to_string(),
                    },
                )
            })?;
            selected.push(finger);
        }
        for o in &options.obstacles {
            if hand.finger(&o.finger).is_none() {
                return Err(HandSimError::new(
                    usize::MAX,
                    &o.finger,
                    SimError::UnknownFinger {
                        finger: o.finger.clone(),
                    },
                ));
            }
        }
        let mut names = Vec::with_capacity(selected.len());
        let mut fingers = Vec::with_capacity(selected.len());
        let mut gravity = Vec::with_capacity(selected.len());
        for (i, finger) in selected.into_iter().enumerate() {
            let err = |e: SimError| HandSimError::new(i, finger.name(), e);
            let chain = FingerChain::from_finger(hand, finger).map_err(err)?;
            let mut params = finger_params(finger, options);
            for o in options
                .obstacles
                .iter()
                .filter(|o| o.finger == finger.name())
            {
                let body = chain.body_index(&o.joint).ok_or_else(|| {
                    err(SimError::UnknownJoint {
                        joint: o.joint.clone(),
                    })
                })?;
                params.hard_stops.push(HardStop {
                    body,
                    position: o.position,
                    side: o.side,
                    params: o.params,
                });
            }
            let g = chain.base_pose().rotation.inverse() * g_root;
            if !g.iter().all(|v| v.is_finite()) {
                return Err(err(SimError::BadParameter {
                    what: "gravity (m/s²)".to_string(),
                    value: g
                        .iter()
                        .copied()
                        .find(|v| !v.is_finite())
                        .unwrap_or(f64::NAN),
                    expected: "finite",
                }));
            }
            // A finger with guide sites brings its routing: R(q) per step; its map is the
            // one at the reference posture.
            let model = FingerModel::with_routing(
                chain,
                finger.map().clone(),
                finger.routing().cloned(),
                &params,
            )
            .map_err(err)?;
            names.push(finger.name().to_string());
            fingers.push(model);
            gravity.push(g);
        }
        let dt = options.dt.unwrap_or_else(|| {
            let default = options.integrator.default_step();
            let bound = fingers
                .iter()
                .map(|f| f.step_bound().max_step)
                .fold(default, f64::min);
            // The smallest whole k with default / k within every bound (bounded, so a
            // degenerate bound gives a clear StepTooLarge below instead of a huge k).
            let k = (default / bound).ceil().clamp(1.0, 1e6);
            default / k
        });
        for (i, model) in fingers.iter().enumerate() {
            model
                .check_step(dt)
                .map_err(|e| HandSimError::new(i, &names[i], e))?;
        }
        Ok(Self {
            names,
            fingers,
            gravity,
            dt,
        })
    }

    /// Finger names, in the hand file's order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The finger models, in the hand file's order.
    pub fn fingers(&self) -> &[FingerModel] {
        &self.fingers
    }

    /// Index of the finger called `name`.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// The model of the finger called `name`.
    pub fn finger(&self, name: &str) -> Option<&FingerModel> {
        self.index_of(name).map(|i| &self.fingers[i])
    }

    /// Gravity of finger `i` in its base frame, m/s².
    pub fn gravity(&self, i: usize) -> Option<&Vector3<f64>> {
        self.gravity.get(i)
    }

    /// The physics step, s.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Splits the model into its parts (names, finger models, per-finger gravity, step).
    pub(crate) fn into_parts(self) -> (Vec<String>, Vec<FingerModel>, Vec<Vector3<f64>>, f64) {
        (self.names, self.fingers, self.gravity, self.dt)
    }
}
