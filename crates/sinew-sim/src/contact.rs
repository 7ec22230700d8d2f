//! Rigid obstacles and joint limits as stiff, one-sided spring–dampers on joint angles.
//!
//! A stop at angle q_s that blocks motion above it (side [`StopSide::Upper`]) pushes back with
//! τ = −k (q − q_s) − c q̇ while q > q_s, and never pulls (τ is clamped to ≤ 0); a
//! [`StopSide::Lower`] stop mirrors it. This is the "finger against a hard surface" of
//! Sec. IV-C and the URDF `<limit lower upper>` of each joint. The damping part is integrated
//! implicitly (see `finger_sim`), so only the stiffness enters the step bound.

use crate::SimError;

/// Assumed stiffness of joint-limit stops and hard surfaces, N·m/rad (not in the paper).
pub const DEFAULT_STOP_STIFFNESS: f64 = 50.0;
/// Assumed damping of joint-limit stops and hard surfaces, N·m·s/rad (not in the paper).
pub const DEFAULT_STOP_DAMPING: f64 = 0.05;

/// Which side of the stop angle is blocked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopSide {
    /// Angles above the stop are blocked (the obstacle is in the +q direction).
    Upper,
    /// Angles below the stop are blocked.
    Lower,
}

/// Stiffness and damping of a stop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StopParams {
    /// k, N·m/rad (> 0).
    pub stiffness: f64,
    /// c, N·m·s/rad (≥ 0).
    pub damping: f64,
}

impl Default for StopParams {
    fn default() -> Self {
        Self {
            stiffness: DEFAULT_STOP_STIFFNESS,
            damping: DEFAULT_STOP_DAMPING,
        }
    }
}

impl StopParams {
    /// Checks the parameters.
    pub fn validate(&self, what: &str) -> Result<(), SimError> {
        if !(self.stiffness > 0.0) || !self.stiffness.is_finite() {
            return Err(SimError::BadParameter {
                what: format!("{what} stiffness (N·m/rad)"),
                value: self.stiffness,
                expected: "finite and > 0",
            });
        }
        if !(self.damping >= 0.0) || !self.damping.is_finite() {
            return Err(SimError::BadParameter {
                what: format!("{what} damping (N·m·s/rad)"),
                value: self.damping,
                expected: "finite and ≥ 0",
            });
        }
        Ok(())
    }

    /// Torque of a stop at `at` on `side` for joint angle `q` and rate `qd`, and the damping
    /// slope c when in contact (0 otherwise).
    #[inline]
    pub fn torque(&self, side: StopSide, at: f64, q: f64, qd: f64) -> (f64, f64) {
        let (t, c, _) = self.torque_with_stiffness(side, at, q, qd);
        (t, c)
    }

    /// [`torque`](Self::torque), and the stiffness slope −∂τ/∂q (k in contact, 0 otherwise)
    /// for the implicit integrator (`finger_sim`, "Implicit step").
    #[inline]
    pub fn torque_with_stiffness(
        &self,
        side: StopSide,
        at: f64,
        q: f64,
        qd: f64,
    ) -> (f64, f64, f64) {
        match side {
            StopSide::Upper => {
                let pen = q - at;
                if pen > 0.0 {
                    let t = -self.stiffness * pen - self.damping * qd;
                    (t.min(0.0), self.damping, self.stiffness)
                } else {
                    (0.0, 0.0, 0.0)
                }
            }
            StopSide::Lower => {
                let pen = at - q;
                if pen > 0.0 {
                    let t = self.stiffness * pen - self.damping * qd;
                    (t.max(0.0), self.damping, self.stiffness)
                } else {
                    (0.0, 0.0, 0.0)
                }
            }
        }
    }
}

/// A rigid obstacle that stops one joint (of any moving body, actuated or mimic) at an angle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HardStop {
    /// Body index in the chain ([`crate::FingerChain::body_index`]).
    pub body: usize,
    /// Stop angle q_s, rad.
    pub position: f64,
    /// Which side is blocked.
    pub side: StopSide,
    /// Stiffness and damping.
    pub params: StopParams,
}
