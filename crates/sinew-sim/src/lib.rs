//! # sinew-sim
//!
//! The physics of a simulated tendon-driven hand (the plant of the experiments of Sec. IV of
//! Abdallah et al.): per finger, the rigid-body dynamics of its serial chain from the URDF,
//! pull-only tendon springs (τ = R f, eq. 1; excursion Rᵀ q, eq. 21; or, for tendons through
//! guide sites, R(q) and the excursion from the path length l(q)), capstan conduit friction
//! with a LuGre state, ball-screw drives behind a critically damped PD position loop with
//! integral action, joint limits and rigid obstacles as stiff stops, and sensors with seeded
//! noise. Fixed-step
//! integration with a step bound derived from the model.
//!
//! * [`FingerChain`] (`chain`) — the chain from a `urdf_rs::Robot` or plain data.
//! * [`Kinematics`] (`dynamics`) — M(q) by CRBA, h(q, q̇) by RNEA, energies.
//! * [`TendonParams`], [`ConduitParams`], [`ActuatorParams`], [`StopParams`] / [`HardStop`].
//! * [`FingerModel`] + [`FingerSim`] (`finger_sim`) — one finger.
//! * [`HandModel::from_hand`] (`hand_model`) — every finger of a hand file with
//!   [`PlantOptions`]; [`HandSim::from_model`] (`hand_sim`) — the fingers stepped together.
//! * [`Sensors`] — readings with noise, bias and quantisation from a seeded [`Rng`].
//! * [`fixtures`] — an R2-like index-finger chain built by hand, for examples and tests.
//!
//! All quantities are SI. Every value the paper does not give is an assumption with a
//! documented default (`docs/simulation.md`). Closed loops around this plant, scenario files
//! and their outputs are in `sinew-scenario` (`docs/scenarios.md`). The model equations are in that document and
//! in each module's docs.
//!
//! ```
//! use sinew_sim::{BodySpec, Coupling, FingerChain, FingerModel, FingerParams, FingerSim};
//!
//! // A one-joint finger with two tendons of 10 mm radius, the joint axis along z.
//! let chain = FingerChain::new(vec![BodySpec::simple(
//!     "j", Coupling::Actuated(0), [0.0; 3], [0.0, 0.0, 1.0], 0.02, [0.02, 0.0, 0.0],
//!     [1e-6, 1e-6, 1e-6],
//! )])?;
//! let map = sinew_core::TendonMap::new(&[[0.01, -0.01]], None)?;
//! let model = FingerModel::new(chain, map, &FingerParams::defaults(2))?;
//! let mut sim = FingerSim::new(model, &[0.0], 5.0)?;
//! let hold = [sim.state().x[0], sim.state().x[1]];
//! for _ in 0..100 {
//!     sim.step(1e-4, &hold)?;
//! }
//! assert!(sim.outputs().tension_actuator[0] > 0.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

/// The nalgebra version of the public API (gravity vectors, poses, inertia tensors).
pub use nalgebra;
/// The urdf-rs version that [`FingerChain::from_urdf`] reads.
pub use sinew_urdf::urdf_rs;

pub mod actuator;
pub mod chain;
pub mod conduit;
pub mod contact;
pub mod dynamics;
mod error;
pub mod finger_sim;
pub mod fixtures;
pub mod hand_model;
pub mod hand_sim;
pub mod integrator;
mod joint_update;
mod lanes;
pub mod rng;
pub mod sensors;
mod sincos;
pub mod step_bound;
pub mod tendon;

pub use actuator::{ActuatorParams, DriveForce};
pub use chain::{BodySpec, Coupling, FingerChain, LockedJoint, MAX_ACTUATED, MAX_BODIES};
pub use conduit::ConduitParams;
pub use contact::{HardStop, StopParams, StopSide};
pub use dynamics::{JointMatrix, JointVector, Kinematics, cholesky_solve};
pub use error::SimError;
pub use finger_sim::{
    FingerModel, FingerOutputs, FingerParams, FingerSim, FingerState, STANDARD_GRAVITY,
    TendonVector,
};
pub use hand_model::{DEFAULT_PHYSICS_STEP, HandModel, Obstacle, PlantOptions, finger_params};
pub use hand_sim::{FingerStart, HandSim, HandSimError, PRETENSION_FRACTION, default_pretension};
pub use integrator::{DEFAULT_IMPLICIT_STEP, Integrator};
pub use rng::Rng;
pub use sensors::{ChannelNoise, SensorParams, SensorReadings, Sensors, TensionGauge};
pub use step_bound::StepBound;
pub use tendon::TendonParams;
