//! The tick's output: commanded actuator positions plus what produced them.

use sinew_core::{MAX_JOINTS, MAX_TENDONS};

use crate::Fault;
use crate::signals::clamp_joints;

/// One finger's command for one tick (SI), stored inline (`Copy`, no heap).
///
/// [`x_d`](Self::x_d) goes to the inner actuator position loop; the rest is for logging.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command {
    pub(crate) joints: usize,
    pub(crate) x_d: [f64; MAX_TENDONS],
    pub(crate) correction: [f64; MAX_TENDONS],
    pub(crate) error: [f64; MAX_TENDONS],
    pub(crate) f_d: [f64; MAX_TENDONS],
    pub(crate) tau_d: [f64; MAX_JOINTS],
    pub(crate) alpha: f64,
    pub(crate) t_d: f64,
    pub(crate) fault: Option<Fault>,
    pub(crate) fault_ticks: u64,
    pub(crate) guarded: u16,
}

impl Command {
    /// A zero command for a finger of `joints` joints (α = 1, no fault).
    pub const fn zeroed(joints: usize) -> Self {
        Self {
            joints: clamp_joints(joints),
            x_d: [0.0; MAX_TENDONS],
            correction: [0.0; MAX_TENDONS],
            error: [0.0; MAX_TENDONS],
            f_d: [0.0; MAX_TENDONS],
            tau_d: [0.0; MAX_JOINTS],
            alpha: 1.0,
            t_d: 0.0,
            fault: None,
            fault_ticks: 0,
            guarded: 0,
        }
    }

    /// Number of joints n.
    pub fn joints(&self) -> usize {
        self.joints
    }

    /// Commanded actuator positions x_d, m (n + 1). Always finite.
    pub fn x_d(&self) -> &[f64] {
        &self.x_d[..self.joints + 1]
    }

    /// The feedback correction Δx = x_d − base + k_d ẋ, m (n + 1), where base is x (tendon- and
    /// joint-space laws) or x_ref (PI baselines): k_p (f_d − f) for eq. 18,
    /// Pᵀ K_p (τ̄_d − τ̄) for eq. 22, the PI output for the baselines; before the over-tension
    /// guard (see [`guarded`](Self::guarded)). Where the taut guard releases a tendon's brake
    /// (below f_min, taking up) x_d = base + Δx for that tendon. Zero in a fault.
    pub fn correction(&self) -> &[f64] {
        &self.correction[..self.joints + 1]
    }

    /// The error the law acted on (n + 1): f_d − f for the tendon-space laws, τ̄_d − τ̄ (N·m for
    /// the joints, then N for the internal tension) for the joint-space laws. Zero in a fault.
    pub fn error(&self) -> &[f64] {
        &self.error[..self.joints + 1]
    }

    /// Desired tensions f_d from the distribution, N (n + 1), within the bounds.
    /// In a fault: the last valid ones.
    pub fn f_d(&self) -> &[f64] {
        &self.f_d[..self.joints + 1]
    }

    /// Desired joint torques τ_d before scaling, N·m (n). In a fault: the last valid ones.
    pub fn tau_d(&self) -> &[f64] {
        &self.tau_d[..self.joints]
    }

    /// The distribution's torque scale α ∈ (0, 1] (eq. 7): the torques produced are α τ_d.
    pub fn alpha(&self) -> f64 {
        self.alpha
    }

    /// The desired internal tension t_d (eq. 14), N (per unit of W).
    pub fn t_d(&self) -> f64 {
        self.t_d
    }

    /// The fault of this tick, if any (then x_d holds position).
    pub fn fault(&self) -> Option<Fault> {
        self.fault
    }

    /// Ticks spent in a fault since the controller was built ([`crate::FingerController::reset`]
    /// keeps the count).
    pub fn fault_ticks(&self) -> u64 {
        self.fault_ticks
    }

    /// Bit k set: tendon k read above f_max, so its command was limited to x_d ≤ x (the
    /// over-tension guard: never pull harder on an over-tensioned tendon).
    pub fn guarded(&self) -> u16 {
        self.guarded
    }
}
