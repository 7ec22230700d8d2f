//! # sinew
//!
//! The facade crate: re-exports the workspace's crates under one name.
//!
//! * [`core`] — tendon maps and bounded tension distribution (`sinew-core`).
//! * [`urdf`] — hand description files (`sinew-urdf`).
//! * [`control`] — finger controllers (`sinew-control`).
//! * [`sim`] — multi-finger simulation (`sinew-sim`).

pub use sinew_control as control;
pub use sinew_core as core;
pub use sinew_sim as sim;
pub use sinew_urdf as urdf;
