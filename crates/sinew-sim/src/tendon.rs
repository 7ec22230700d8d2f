//! Linear, pull-only tendon springs (the plant behind eq. 15, f = k_s (x − x_o)).
//!
//! Sign convention (derived in `docs/simulation.md`): the tension f_k of tendon k applies the
//! joint torques τ = R f (eq. 1). By virtual work, the power the tendons deliver to the finger,
//! τᵀ q̇ = fᵀ Rᵀ q̇, must equal the power fᵀ ė drawn through the tendons, so the *excursion*
//! (tendon pulled in at the finger's end) is e(q) = Rᵀ q, as in eq. 21 (x = Pᵀ q̄). The
//! actuator position x_k is measured the same way: pulled in is positive. The stretch is
//! δ_k = x_k − e_k(q), and
//!
//! f_k = 0 if δ_k ≤ 0 (slack), else max(0, k_s δ_k + c_s δ̇_k),
//!
//! so an actuator that pulls in stretches the tendon, the tension is positive and the torque
//! R f turns the joints the way that takes the tendon in (which relaxes the stretch: the
//! spring is restoring). Tension is never negative and damping cannot make it negative.
//!
//! A tendon through guide sites has the geometric excursion e(q) = R⁰ᵀ q − (l(q) − l(0))
//! instead, with ė = R(q)ᵀ q̇ and τ = R(q) f (`finger_sim`, `docs/simulation.md`, "Guided
//! tendons"); the spring law below is the same.

use crate::SimError;
use crate::lanes::Select;

/// Assumed tendon stiffness when the hand file gives none, N/m (not in the paper; the hand
/// file's default, [`sinew_urdf::DEFAULT_TENDON_STIFFNESS`]).
pub const DEFAULT_STIFFNESS: f64 = sinew_urdf::DEFAULT_TENDON_STIFFNESS;
/// Assumed tendon damping when the hand file gives none, N·s/m (not in the paper;
/// [`sinew_urdf::DEFAULT_TENDON_DAMPING`]).
pub const DEFAULT_DAMPING: f64 = sinew_urdf::DEFAULT_TENDON_DAMPING;

/// Parameters of one tendon.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TendonParams {
    /// Axial stiffness k_s of the whole tendon, N/m (> 0).
    pub stiffness: f64,
    /// Axial damping c_s, N·s/m (≥ 0).
    pub damping: f64,
}

impl Default for TendonParams {
    fn default() -> Self {
        Self {
            stiffness: DEFAULT_STIFFNESS,
            damping: DEFAULT_DAMPING,
        }
    }
}

impl TendonParams {
    /// From the hand file's optional per-tendon `stiffness` (N/m) and `damping` (N·s/m)
    /// attributes; a missing value takes the documented default.
    pub fn from_optional(stiffness: Option<f64>, damping: Option<f64>) -> Self {
        Self {
            stiffness: stiffness.unwrap_or(DEFAULT_STIFFNESS),
            damping: damping.unwrap_or(DEFAULT_DAMPING),
        }
    }

    /// Checks the parameters; `k` is the tendon index for messages.
    pub fn validate(&self, k: usize) -> Result<(), SimError> {
        if !(self.stiffness > 0.0) || !self.stiffness.is_finite() {
            return Err(SimError::BadParameter {
                what: format!("stiffness of tendon {k} (N/m)"),
                value: self.stiffness,
                expected: "finite and > 0",
            });
        }
        if !(self.damping >= 0.0) || !self.damping.is_finite() {
            return Err(SimError::BadParameter {
                what: format!("damping of tendon {k} (N·s/m)"),
                value: self.damping,
                expected: "finite and ≥ 0",
            });
        }
        Ok(())
    }

    /// Tension for stretch δ (m) and stretch rate δ̇ (m/s): zero when slack, never negative.
    #[inline]
    pub fn tension(&self, stretch: f64, stretch_rate: f64) -> f64 {
        tension_lanes(self.stiffness, self.damping, stretch, stretch_rate)
    }
}

/// [`TendonParams::tension`] generic over the lane type (`f64`, or two tendons in the lanes
/// of an `F64x2`): k_s δ + c_s δ̇ where δ > 0 and that is > 0, else +0 (per lane exactly the
/// scalar result).
#[inline(always)]
pub(crate) fn tension_lanes<T: Select>(stiffness: T, damping: T, stretch: T, rate: T) -> T {
    let zero = T::zero();
    let f = stiffness * stretch + damping * rate;
    T::select(
        T::and_masks(stretch.gt_lanes(zero), f.gt_lanes(zero)),
        f,
        zero,
    )
}
