//! Linear ball-screw drives behind an inner PD position loop (Sec. III-A: "a high-gain PD
//! controller exists around the actuator position"; Sec. IV-B: tuned critically damped).
//!
//! The drive is a mass m_a (motor, gearhead and screw inertia reflected to the nut, plus the
//! nut) with viscous friction b_a, pulled toward the finger by the actuator-side tendon
//! tension f_a:
//!
//! m_a ẍ = F − f_a − b_a ẋ,
//!
//! where x is the tendon pulled in (positive) and F the motor force. The PD loop with gains
//! k_p = m_a ω_a², k_d = 2 m_a ω_a (critically damped for the drive's mass at bandwidth ω_a) is
//! written in its velocity form so that a speed limit fits in:
//!
//! v_ref = clamp((k_p / k_d)(x_d − x), ±v_max),  F = clamp(k_d (v_ref − ẋ), ±F_max).
//!
//! Unsaturated this is exactly F = k_p (x_d − x) − k_d ẋ. x_d is held between controller ticks.

use crate::SimError;

/// Assumed reflected drive mass, kg (not in the paper).
pub const DEFAULT_MASS: f64 = 0.5;
/// Assumed inner-loop bandwidth ω_a, rad/s (2π · 40 Hz; not in the paper).
pub const DEFAULT_BANDWIDTH: f64 = 2.0 * std::f64::consts::PI * 40.0;
/// Assumed motor force limit, N (not in the paper; well above the 8 lbf ≈ 35.6 N of Sec. IV-C).
pub const DEFAULT_FORCE_LIMIT: f64 = 150.0;
/// Assumed speed limit of the nut, m/s (not in the paper).
pub const DEFAULT_SPEED_LIMIT: f64 = 0.2;
/// Assumed viscous friction of the drive, N·s/m (not in the paper).
pub const DEFAULT_VISCOUS: f64 = 1.0;

/// Parameters of one drive and its inner position loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorParams {
    /// Reflected mass m_a, kg (> 0).
    pub mass: f64,
    /// Inner-loop bandwidth ω_a, rad/s (> 0); k_p = m_a ω_a², k_d = 2 m_a ω_a.
    pub bandwidth: f64,
    /// Motor force limit F_max, N (> 0).
    pub force_limit: f64,
    /// Speed limit v_max, m/s (> 0).
    pub speed_limit: f64,
    /// Viscous friction b_a, N·s/m (≥ 0).
    pub viscous: f64,
}

impl Default for ActuatorParams {
    fn default() -> Self {
        Self {
            mass: DEFAULT_MASS,
            bandwidth: DEFAULT_BANDWIDTH,
            force_limit: DEFAULT_FORCE_LIMIT,
            speed_limit: DEFAULT_SPEED_LIMIT,
            viscous: DEFAULT_VISCOUS,
        }
    }
}

impl ActuatorParams {
    /// Checks the parameters; `k` is the tendon index for messages.
    pub fn validate(&self, k: usize) -> Result<(), SimError> {
        let checks: [(&str, f64, bool, &'static str); 5] = [
            ("mass (kg)", self.mass, self.mass > 0.0, "finite and > 0 kg"),
            (
                "bandwidth (rad/s)",
                self.bandwidth,
                self.bandwidth > 0.0,
                "finite and > 0 rad/s",
            ),
            (
                "force_limit (N)",
                self.force_limit,
                self.force_limit > 0.0,
                "finite and > 0 N",
            ),
            (
                "speed_limit (m/s)",
                self.speed_limit,
                self.speed_limit > 0.0,
                "finite and > 0 m/s",
            ),
            (
                "viscous (N·s/m)",
                self.viscous,
                self.viscous >= 0.0,
                "finite and ≥ 0 N·s/m",
            ),
        ];
        for (name, v, ok, expected) in checks {
            if !ok || !v.is_finite() {
                return Err(SimError::BadParameter {
                    what: format!("actuator {name} of tendon {k}"),
                    value: v,
                    expected,
                });
            }
        }
        Ok(())
    }

    /// Proportional gain k_p = m_a ω_a², N/m.
    #[inline]
    pub fn kp(&self) -> f64 {
        self.mass * self.bandwidth * self.bandwidth
    }

    /// Derivative gain k_d = 2 m_a ω_a, N·s/m (critical damping of the bare drive).
    #[inline]
    pub fn kd(&self) -> f64 {
        2.0 * self.mass * self.bandwidth
    }

    /// Motor force for command `x_d`, position `x`, velocity `v`, and ∂F/∂v (−k_d while the
    /// force is unsaturated, 0 when it saturates) for the linearly implicit velocity update.
    #[inline]
    pub fn motor_force(&self, x_d: f64, x: f64, v: f64) -> (f64, f64) {
        let kd = self.kd();
        let v_ref = (0.5 * self.bandwidth * (x_d - x)).clamp(-self.speed_limit, self.speed_limit);
        let f = kd * (v_ref - v);
        if f > self.force_limit {
            (self.force_limit, 0.0)
        } else if f < -self.force_limit {
            (-self.force_limit, 0.0)
        } else {
            (f, -kd)
        }
    }
}
