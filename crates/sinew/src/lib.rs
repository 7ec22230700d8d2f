//! # sinew
//!
//! The facade crate: re-exports the workspace's crates under one name, and the few types a
//! user needs to go from a hand file to a controlled, simulated hand.
//!
//! * [`core`] — tendon maps and bounded tension distribution (`sinew-core`).
//! * [`urdf`] — hand description files (`sinew-urdf`).
//! * [`control`] — finger and hand controllers (`sinew-control`).
//! * [`sim`] — the physics of a hand (`sinew-sim`).
//! * [`scenario`] — closed loops, scenario files and their outputs (`sinew-scenario`).
//! * [`mjcf`] — MJCF export of a hand for MuJoCo (`sinew-mjcf`).
//! * [`hardware`] — the controller on a real hand: [`hardware::HandIo`] and the fixed-period
//!   [`hardware::LoopRunner`]; [`udp`] a small UDP protocol for it and [`udp_plant`] a
//!   simulated hand behind that protocol (`docs/hardware.md`).
//!
//! ```
//! use sinew::{ClosedLoop, Hand, LoopOptions, PlantOptions};
//!
//! let hand = Hand::from_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../hands/robonaut2/hand.urdf"))?;
//! // Every finger: the default plant, a joint-space controller in stiffness mode with gains
//! // derived from the finger.
//! let mut cl = ClosedLoop::for_hand(&hand, &PlantOptions::default(), &LoopOptions::default())?;
//! for _ in 0..50 {
//!     cl.tick()?;
//! }
//! assert!(cl.commands().iter().all(|c| c.fault().is_none()));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod hardware;
pub mod udp;
pub mod udp_plant;

pub use sinew_control as control;
pub use sinew_core as core;
pub use sinew_mjcf as mjcf;
pub use sinew_scenario as scenario;
pub use sinew_sim as sim;
pub use sinew_urdf as urdf;

pub use sinew_control::HandController;
pub use sinew_scenario::{ClosedLoop, ForHand, LoopOptions};
pub use sinew_sim::{HandModel, HandSim, PlantOptions};
pub use sinew_urdf::Hand;

/// The README's Rust examples, compiled (and run, where they need no files) as doc tests.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
pub struct ReadmeDoctests;
