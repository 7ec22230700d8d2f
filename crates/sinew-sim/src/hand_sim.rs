//! Several fingers simulated together as one hand, stepped at one physics rate.
//!
//! The fingers of a hand share only the palm, which is fixed; they do not interact
//! dynamically, so the hand steps each finger with its own command. The hand orientation is
//! one gravity vector in the hand's (URDF root) frame, turned into each finger's base frame.

use nalgebra::Vector3;

use crate::SimError;
use crate::finger_sim::{FingerSim, TendonVector};

/// A step failure of one finger of a hand.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("finger {finger}: {error}")]
pub struct HandError {
    /// Zero-based finger index.
    pub finger: usize,
    /// What went wrong.
    pub error: SimError,
}

/// A hand: fingers, stepped together.
#[derive(Debug, Clone)]
pub struct HandSim {
    fingers: Vec<FingerSim>,
    dt: f64,
}

impl HandSim {
    /// A hand of `fingers` stepped at `dt` seconds; every finger's model must accept `dt`.
    pub fn new(fingers: Vec<FingerSim>, dt: f64) -> Result<Self, HandError> {
        for (i, f) in fingers.iter().enumerate() {
            f.model()
                .check_step(dt)
                .map_err(|error| HandError { finger: i, error })?;
        }
        Ok(Self { fingers, dt })
    }

    /// The physics step, s.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The fingers.
    pub fn fingers(&self) -> &[FingerSim] {
        &self.fingers
    }

    /// The fingers, mutable (state, stops, gravity).
    pub fn fingers_mut(&mut self) -> &mut [FingerSim] {
        &mut self.fingers
    }

    /// Sets gravity given in the hand's root frame, m/s², rotating it into each finger's base
    /// frame with the base pose from the hand file. No allocation.
    pub fn set_gravity(&mut self, g_root: Vector3<f64>) -> Result<(), HandError> {
        for (i, f) in self.fingers.iter_mut().enumerate() {
            let g = f.model().chain().base_pose().rotation.inverse() * g_root;
            f.set_gravity(g)
                .map_err(|error| HandError { finger: i, error })?;
        }
        Ok(())
    }

    /// Advances every finger by one physics step with its commanded actuator positions
    /// (`commands[i]`, first n + 1 entries used). No allocation.
    pub fn step(&mut self, commands: &[TendonVector]) -> Result<(), HandError> {
        if commands.len() != self.fingers.len() {
            return Err(HandError {
                finger: commands.len().min(self.fingers.len()),
                error: SimError::WrongLength {
                    what: "per-finger commands",
                    len: commands.len(),
                    expected: self.fingers.len(),
                },
            });
        }
        for (i, (f, c)) in self.fingers.iter_mut().zip(commands).enumerate() {
            let m = f.model().tendons();
            f.step(self.dt, &c[..m])
                .map_err(|error| HandError { finger: i, error })?;
        }
        Ok(())
    }
}
