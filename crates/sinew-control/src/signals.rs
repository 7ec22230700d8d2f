//! The tick's inputs: sensor readings and setpoints, stored inline (`Copy`, no heap).

use sinew_core::{MAX_JOINTS, MAX_TENDONS};

use crate::ControlError;

/// `joints` clamped to [`MAX_JOINTS`], for the `const` constructors of the inline signals.
pub(crate) const fn clamp_joints(joints: usize) -> usize {
    if joints > MAX_JOINTS {
        MAX_JOINTS
    } else {
        joints
    }
}

fn copy_into<const L: usize>(
    signal: &'static str,
    src: &[f64],
    expected: usize,
) -> Result<[f64; L], ControlError> {
    if src.len() != expected {
        return Err(ControlError::WrongSignalLength {
            signal,
            len: src.len(),
            expected,
        });
    }
    let mut out = [0.0; L];
    out[..expected].copy_from_slice(src);
    Ok(out)
}

fn check_joints(joints: usize) -> Result<(), ControlError> {
    if joints > MAX_JOINTS {
        return Err(ControlError::TooManyJoints {
            joints,
            max: MAX_JOINTS,
        });
    }
    Ok(())
}

/// One finger's sensor readings for one tick (SI). Entries past `joints` (q) or `joints + 1`
/// (x, ẋ, f) are ignored.
///
/// The fields are public so that a sensor loop can write them in place; the tick checks the
/// size and every value (see [`crate::Fault`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement {
    /// Number of joints n this measurement is for.
    pub joints: usize,
    /// Joint positions q, rad.
    pub q: [f64; MAX_JOINTS],
    /// Joint velocities q̇, rad/s, if sensed (only the impedance law uses them; without them it
    /// estimates q̇ = Aᵀ ẋ from eq. 20).
    pub q_dot: Option<[f64; MAX_JOINTS]>,
    /// Actuator positions x, m (increasing x pulls the tendon, eq. 15).
    pub x: [f64; MAX_TENDONS],
    /// Actuator velocities ẋ, m/s.
    pub x_dot: [f64; MAX_TENDONS],
    /// Sensed tendon tensions f, N.
    pub f: [f64; MAX_TENDONS],
}

impl Measurement {
    /// All zeros for a finger of `joints` joints (clamped to [`MAX_JOINTS`]), no q̇.
    pub const fn zeroed(joints: usize) -> Self {
        Self {
            joints: clamp_joints(joints),
            q: [0.0; MAX_JOINTS],
            q_dot: None,
            x: [0.0; MAX_TENDONS],
            x_dot: [0.0; MAX_TENDONS],
            f: [0.0; MAX_TENDONS],
        }
    }

    /// Builds a measurement from slices: q (n), x, ẋ and f (n + 1 each).
    ///
    /// # Errors
    /// [`ControlError::TooManyJoints`] or [`ControlError::WrongSignalLength`].
    pub fn from_slices(
        q: &[f64],
        x: &[f64],
        x_dot: &[f64],
        f: &[f64],
    ) -> Result<Self, ControlError> {
        let n = q.len();
        check_joints(n)?;
        Ok(Self {
            joints: n,
            q: copy_into("q", q, n)?,
            q_dot: None,
            x: copy_into("x", x, n + 1)?,
            x_dot: copy_into("x_dot", x_dot, n + 1)?,
            f: copy_into("f", f, n + 1)?,
        })
    }

    /// Adds sensed joint velocities q̇ (n entries).
    ///
    /// # Errors
    /// [`ControlError::WrongSignalLength`].
    pub fn with_q_dot(mut self, q_dot: &[f64]) -> Result<Self, ControlError> {
        self.q_dot = Some(copy_into("q_dot", q_dot, self.joints)?);
        Ok(self)
    }

    /// q, first n entries.
    pub fn q(&self) -> &[f64] {
        &self.q[..self.joints.min(MAX_JOINTS)]
    }

    /// f, first n + 1 entries.
    pub fn f(&self) -> &[f64] {
        &self.f[..(self.joints + 1).min(MAX_TENDONS)]
    }
}

/// One finger's setpoint for one tick (SI). Which fields matter depends on the
/// [`crate::TorqueLaw`]: stiffness uses q_d and τ (as feed-forward τ_ff), impedance also
/// q̇_d, torque mode only τ (as τ_d).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Setpoint {
    /// Number of joints n this setpoint is for.
    pub joints: usize,
    /// Desired joint positions q_d, rad.
    pub q_d: [f64; MAX_JOINTS],
    /// Desired joint velocities q̇_d, rad/s (impedance law only).
    pub q_dot_d: [f64; MAX_JOINTS],
    /// Torque, N·m: the feed-forward τ_ff (stiffness, impedance) or τ_d itself (torque mode).
    pub tau: [f64; MAX_JOINTS],
}

impl Setpoint {
    /// All zeros for a finger of `joints` joints (clamped to [`MAX_JOINTS`]).
    pub const fn zeroed(joints: usize) -> Self {
        Self {
            joints: clamp_joints(joints),
            q_d: [0.0; MAX_JOINTS],
            q_dot_d: [0.0; MAX_JOINTS],
            tau: [0.0; MAX_JOINTS],
        }
    }

    /// A position setpoint q_d (stiffness or impedance law), no feed-forward.
    ///
    /// # Errors
    /// [`ControlError::TooManyJoints`].
    pub fn position(q_d: &[f64]) -> Result<Self, ControlError> {
        check_joints(q_d.len())?;
        let mut s = Self::zeroed(q_d.len());
        s.q_d[..q_d.len()].copy_from_slice(q_d);
        Ok(s)
    }

    /// A torque setpoint (torque mode: τ_d; otherwise the feed-forward τ_ff).
    ///
    /// # Errors
    /// [`ControlError::TooManyJoints`].
    pub fn torque(tau: &[f64]) -> Result<Self, ControlError> {
        check_joints(tau.len())?;
        let mut s = Self::zeroed(tau.len());
        s.tau[..tau.len()].copy_from_slice(tau);
        Ok(s)
    }
}
