//! # sinew-control
//!
//! Finger controllers of Abdallah et al., *Applied Joint-Space Torque and Stiffness Control
//! of Tendon-Driven Fingers*, Sec. III, built on the tendon model and tension distribution of
//! [`sinew_core`]. Every law produces commanded actuator positions x_d for an inner,
//! high-gain actuator position loop.
//!
//! * Torque laws ([`TorqueLaw`]): the stiffness law τ_d = K (q_d − q) (eq. 13), its impedance
//!   extension, and torque mode (τ_d commanded directly, Sec. IV-C); optionally a
//!   limited-range integrator on the position error ([`PositionIntegrator`]).
//! * Tension laws ([`TensionLaw`]): the tendon-space law x_d = x − k_d ẋ + k_p (f_d − f)
//!   (eqs. 14–18), the joint-space law x_d = x − k_d ẋ + Pᵀ K_p (τ̄_d − τ̄) (eqs. 19–22) with an
//!   optional limited-range integrator, and the tendon- and joint-space PI baselines.
//! * [`FingerController`]: one finger, built once and validated, then
//!   [`tick`](FingerController::tick)ed without allocation; bad readings become a [`Fault`]
//!   and a holding command.
//! * [`HandController`]: one controller per finger, ticked together.
//! * [`table_i`]: the paper's Table I gains and their conversion to SI.
//! * [`defaults`]: default gains for any finger ([`DefaultGains`]), derived from its tendon
//!   map, bounds, tendon stiffness and control period; [`default_config`]: a finger's
//!   complete default [`ControllerConfig`] from what its hand file says
//!   ([`FingerDescription`]), with no physics model.
//!
//! All quantities are SI (m, N, N·m, rad, s). See `docs/controllers.md`.
//!
//! ## Features
//! * `std` (default, implies `alloc`) — sinew-core's model building from raw radii and `std`
//!   error types. Without it the crate is `#![no_std]`. Build the tendon maps on a host and
//!   load them with `TendonMap::from_parts`. The crate does not read hand files: the
//!   controller of every finger of a hand file is `sinew_scenario::ForHand` (re-exported by
//!   `sinew`).
//! * `alloc` — what needs a heap: [`HandController`], `workspace_maps`, and the hand's error
//!   variants (`ControlError::Finger`, `ControlError::DuplicateFinger`). Without it
//!   (`cargo build -p sinew-control --no-default-features`, no allocator at all) the
//!   per-finger path is complete: configurations hold inline [`sinew_core::FixedVector`]s,
//!   a [`FingerController`] (guided or not) is built and ticked, and the derived defaults
//!   ([`DefaultGains`], [`default_config`]) work.
//!
//! ```
//! use sinew_control::{table_i, ControllerConfig, FingerController, Measurement, Setpoint, TensionLaw};
//! use sinew_core::{fixtures::r2_index, units::lbf_to_newtons, TensionBounds};
//!
//! let map = r2_index();
//! let bounds = TensionBounds::new(lbf_to_newtons(1.0), lbf_to_newtons(8.0))?;
//! let config = ControllerConfig::new(
//!     table_i::stiffness_law(),
//!     TensionLaw::JointSpace(table_i::joint_space_gains()),
//!     bounds,
//! );
//! let mut ctrl = FingerController::new(&map, &config)?;
//! let mut m = Measurement::zeroed(3);
//! m.f[..4].fill(10.0); // sensed tensions, N
//! let s = Setpoint::position(&[0.0, 0.5, 1.0])?; // q_d, rad
//! let cmd = ctrl.tick(&m, &s);
//! assert!(cmd.fault().is_none());
//! assert!(cmd.x_d().iter().all(|x| x.is_finite()));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![cfg_attr(not(feature = "std"), no_std)]

#[cfg(feature = "alloc")]
extern crate alloc;

mod command;
mod config;
mod default_config;
pub mod defaults;
mod error;
mod fault;
mod finger;
mod gains;
#[cfg(feature = "alloc")]
mod hand;
mod laws;
mod signals;
pub mod table_i;

pub use command::Command;
pub use config::{
    ControllerConfig, DEFAULT_ABSURD_FACTOR, DEFAULT_MAX_ACTUATOR_POSITION,
    DEFAULT_MAX_ACTUATOR_VELOCITY, DEFAULT_MAX_JOINT_POSITION, DEFAULT_NEGATIVE_ALLOWANCE,
    DEFAULT_PERIOD, SensorLimits,
};
pub use default_config::{
    DriveStiffness, FingerDescription, config_from, default_config, derive_defaults,
    series_stiffness,
};
#[cfg(feature = "alloc")]
pub use defaults::workspace_maps;
pub use defaults::{DefaultGains, PlantInfo};
pub use error::ControlError;
pub use fault::{Fault, Signal};
pub use finger::FingerController;
pub use gains::{
    GAIN_NAMES, GainName, JointPiGains, JointSpaceGains, LawKind, LimitedIntegrator,
    PositionIntegrator, TendonPiGains, TendonSpaceGains, TensionLaw, TorqueLaw, TorqueMode,
};
#[cfg(feature = "alloc")]
pub use hand::HandController;
pub use signals::{Measurement, Setpoint};
