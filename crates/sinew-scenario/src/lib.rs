//! # sinew-scenario
//!
//! Experiments on simulated tendon-driven hands (Sec. IV of Abdallah et al.): the
//! [`ClosedLoop`] of a hand (the `sinew-sim` plant, its sensors and a `sinew-control`
//! [`HandController`](sinew_control::HandController)) ticked at the control rate, TOML
//! scenario files, recorded traces, step-response and tension metrics, the JSON summary, CSV
//! time series and PNG plots.
//!
//! * [`ClosedLoop`] (`closed_loop`) — one control tick: sense, control, step the physics.
//!   [`ClosedLoop::for_hand`] builds one from a hand file with defaults that fit every finger.
//! * [`scenario`] — scenario files (format and errors: `docs/scenarios.md`).
//! * [`run`] — a scenario's runs over a [`ClosedLoop`], recorded as [`run::RunTrace`]s.
//! * [`metrics`], [`report`] — the figures of Sec. IV and the outputs.
//!
//! All quantities are SI.
//!
//! ```
//! use sinew_scenario::{ClosedLoop, LoopOptions};
//! use sinew_sim::PlantOptions;
//!
//! let hand = sinew_urdf::Hand::from_file(concat!(
//!     env!("CARGO_MANIFEST_DIR"),
//!     "/../../hands/examples/planar_2dof.urdf"
//! ))?;
//! let mut cl = ClosedLoop::for_hand(&hand, &PlantOptions::default(), &LoopOptions::default())?;
//! cl.set_position(0, &[0.2, 0.4])?; // finger 0, q_d in rad
//! for _ in 0..100 {
//!     cl.tick()?; // 1 ms: sensors, controllers, 10 physics steps
//! }
//! assert!(cl.sim().fingers()[0].state().q[1] > 0.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod closed_loop;
mod hand_controller;
pub mod metrics;
pub mod report;
pub mod run;
pub mod scenario;

pub use closed_loop::{
    ClosedLoop, GainInputs, GainSource, LoopError, LoopOptions, default_law, default_law_from,
    default_stiffness, drive_stiffness,
};
pub use hand_controller::ForHand;
