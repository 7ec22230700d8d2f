//! # sinew-core
//!
//! The model and the hot path of **sinew**: tendon maps for fingers driven by n+1 pull-only
//! tendons and the bounded tension distribution of Abdallah et al., *Applied Joint-Space Torque
//! and Stiffness Control of Tendon-Driven Fingers*, Sec. II.
//!
//! * [`TendonMap`] — the immutable, validated model of one finger: the tendon map R
//!   (n × (n+1), signed radii in metres, τ = R f), the internal-tension row W and the
//!   precomputed inverse P⁻¹ = [A a] of P = [R; W] (eqs. 1–3).
//! * [`TorquePolytope`] — what a finger can do: the zonotope T = { R f : f_min ≤ f ≤ f_max }
//!   of its joint torques, its capacity margin for a required torque box and the largest
//!   torque of each joint alone ([`capability`]; over a workspace, [`CapabilitySurvey`]).
//! * [`TensionDistributor`] — a tendon map plus tension bounds \[f_min, f_max\] and a
//!   [`Method`], validated against the existence bound (eq. 9) once; its
//!   [`distribute`](TensionDistributor::distribute) call is the real-time path: it never
//!   allocates and never panics.
//!
//! All quantities are SI: metres, newtons, newton-metres. [`units`] converts the paper's
//! inches and pounds.
//!
//! ```
//! use sinew_core::{Method, TendonMap, TensionBounds, TensionDistributor};
//!
//! // A 2-joint finger with 3 tendons (radii in metres).
//! let map = TendonMap::new(
//!     &[[0.010, -0.010, 0.0], [0.008, 0.008, -0.012]],
//!     None, // W defaults to the positive unit null vector of R
//! )?;
//! let bounds = TensionBounds::new(5.0, 100.0)?;
//! let dist = TensionDistributor::new(&map, bounds, Method::Exact)?;
//! let out = dist.distribute(&[0.2, -0.1])?; // joint torques, N·m
//! assert!(out.tensions().iter().all(|&f| (5.0..=100.0).contains(&f)));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! ## Features
//! * `std` (default) — building maps from raw radii with faer, and [`MapReport`].
//!   Without it the crate is `#![no_std]`; build maps on a host and load them with
//!   [`TendonMap::from_parts`].
#![cfg_attr(not(feature = "std"), no_std)]

mod bounds;
pub mod capability;
#[cfg(feature = "std")]
mod capability_survey;
mod closed_form;
mod distribution;
mod error;
pub mod fdlibm;
mod fixed_vector;
pub mod fixtures;
#[cfg(feature = "std")]
mod map_report;
mod names;
pub mod routing;
pub mod tendon_map;
mod trig;
pub mod units;
#[cfg(feature = "std")]
mod workspace;

pub use bounds::{MAX_TENSION, TensionBounds};
pub use capability::{
    CapabilityError, MAX_FACETS, TorquePolytope, max_joint_torque, max_joint_torques,
};
#[cfg(feature = "std")]
pub use capability_survey::{
    CapabilityFigures, CapabilitySurvey, MAX_GRID_POSTURES, PostureCapability, posture_grid,
    slice_polygon,
};
pub use closed_form::VOLUME_TOLERANCE;
pub use distribution::{Distribution, Method, TensionDistributor};
pub use error::{BatchError, BoundsError, DistributionError, ModelError};
pub use fixed_vector::FixedVector;
#[cfg(feature = "std")]
pub use map_report::MapReport;
pub use names::UnknownName;
pub use routing::{RoutingError, RoutingEval, RoutingFrame, RoutingSite, TendonRouting};
pub use tendon_map::{MAX_RADIUS, MIN_RADIUS, Radii, TendonMap};
#[cfg(feature = "std")]
pub use workspace::{
    HALTON_CAP, HALTON_PER_JOINT, WorkspaceFailure, WorkspaceSurvey, condition_number,
    sample_postures,
};

/// Largest number of joints n a finger may have.
pub const MAX_JOINTS: usize = 8;
/// Largest number of tendons (n + 1) a finger may have.
pub const MAX_TENDONS: usize = MAX_JOINTS + 1;

/// Absolute value without `std` (`f64::abs` needs `std` on older toolchains).
#[inline(always)]
pub(crate) fn abs(x: f64) -> f64 {
    if x < 0.0 { -x } else { x }
}
