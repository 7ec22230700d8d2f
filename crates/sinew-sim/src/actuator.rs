//! Linear ball-screw drives behind an inner position loop (Sec. III-A: "a high-gain PD
//! controller exists around the actuator position"; Sec. IV-B: tuned critically damped; the
//! integral term is an addition, see below).
//!
//! The drive is a mass m_a (motor, gearhead and screw inertia reflected to the nut, plus the
//! nut) with viscous friction b_a, pulled toward the finger by the actuator-side tendon
//! tension f_a:
//!
//! m_a ẍ = F − f_a − b_a ẋ,
//!
//! where x is the tendon pulled in (positive) and F the motor force. The loop is PD with gains
//! k_p = m_a ω_a², k_d = 2 m_a ω_a (critically damped for the drive's mass at bandwidth ω_a)
//! plus an integral term I with k_i = k_p ω_i, written in velocity form so that the limits fit
//! in:
//!
//! v_ref = clamp((k_p / k_d)(x_d − x), ±v_max),  F = clamp(k_d (v_ref − ẋ) + I, ±F_max),
//! İ = k_i e_c with e_c = x_d − x while the speed limit is inactive and e_c = (k_d / k_p)
//! (v_ref − ẋ) (the velocity deficit, as a position) while it clips v_ref, and |I| ≤ F_max.
//! Anti-windup: while F saturates the integral may only move back from the limit; while the
//! drive slews at the speed limit it does not wind up (ẋ ≈ v_ref), yet a drive held back at
//! the speed limit (a stall with a large error) still builds up its force.
//!
//! Unsaturated this is F = k_p (x_d − x) − k_d ẋ + k_i ∫ (x_d − x) dt. x_d is held between
//! controller ticks.
//!
//! **Why the integral term.** A PD loop holds a tendon load f only with the position error
//! x_d − x = f / k_p. The paper's laws feed the *measured* x forward (x_d = x + k_p,c (f_d − f),
//! eq. 18; likewise eq. 22), so that error never closes: at equilibrium f / k_p = k_p,c (f_d −
//! f), f = f_d · g / (1 + g) with g = k_p k_p,c — 0.64 f_d for Table I's tendon-space gain
//! on the 0.5 kg, 40 Hz drive, 0.15 of the internal tension for its joint-space internal gain
//! (measured: the lowest tension sat at 0–0.2 f_min). Servo drives close that error with
//! integral action; with it the static stiffness of the drive is infinite (x → x_d), and the
//! laws reach f = f_d. The paper's remark that the laws have steady-state error (Sec. III-A)
//! concerns the joint angles under the stiffness law, which this does not change.

use crate::SimError;
use crate::lanes::{F64x2, Select};

/// Assumed reflected drive mass, kg (not in the paper).
pub const DEFAULT_MASS: f64 = 0.5;
/// Assumed inner-loop bandwidth ω_a, rad/s (2π · 40 Hz; not in the paper).
pub const DEFAULT_BANDWIDTH: f64 = 2.0 * std::f64::consts::PI * 40.0;
/// Assumed motor force limit, N (not in the paper): above the 50 lbf ≈ 222 N tension the
/// Robonaut-2 actuators are designed for (Sec. II-D), so that a drive can hold any tension up to
/// the reference hand's f_max = 40 lbf ≈ 178 N and still accelerate.
pub const DEFAULT_FORCE_LIMIT: f64 = 250.0;
/// Assumed speed limit of the nut, m/s (not in the paper).
pub const DEFAULT_SPEED_LIMIT: f64 = 0.2;
/// Assumed viscous friction of the drive, N·s/m (not in the paper).
pub const DEFAULT_VISCOUS: f64 = 1.0;
/// Assumed integral corner ω_i = k_i / k_p of the position loop, rad/s (ω_a / 4; not in the
/// paper). The bare drive m s³ + k_d s² + k_p s + k_i is stable for ω_i < 2 ω_a.
pub const DEFAULT_INTEGRAL_RATE: f64 = 0.25 * DEFAULT_BANDWIDTH;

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
    /// Integral corner ω_i of the position loop, rad/s (0 ≤ ω_i < 2 ω_a; 0: plain PD);
    /// k_i = k_p ω_i.
    pub integral_rate: f64,
}

impl Default for ActuatorParams {
    fn default() -> Self {
        Self {
            mass: DEFAULT_MASS,
            bandwidth: DEFAULT_BANDWIDTH,
            force_limit: DEFAULT_FORCE_LIMIT,
            speed_limit: DEFAULT_SPEED_LIMIT,
            viscous: DEFAULT_VISCOUS,
            integral_rate: DEFAULT_INTEGRAL_RATE,
        }
    }
}

impl ActuatorParams {
    /// Checks the parameters; `k` is the tendon index for messages.
    pub fn validate(&self, k: usize) -> Result<(), SimError> {
        let checks: [(&str, f64, bool, &'static str); 6] = [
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
            (
                "integral_rate (rad/s)",
                self.integral_rate,
                self.integral_rate >= 0.0 && self.integral_rate < 2.0 * self.bandwidth,
                "finite, ≥ 0 and < 2 × bandwidth rad/s (stability of the bare drive)",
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

    /// Integral gain k_i = k_p ω_i, N/(m·s).
    #[inline]
    pub fn ki(&self) -> f64 {
        self.kp() * self.integral_rate
    }

    /// The drive's static stiffness against a load, N/m: k_p for a PD loop, infinite with
    /// integral action (the integrator removes the position error under a constant load).
    pub fn static_stiffness(&self) -> f64 {
        if self.integral_rate > 0.0 {
            f64::INFINITY
        } else {
            self.kp()
        }
    }

    /// Motor force for command `x_d`, position `x`, velocity `v` and integral term `integral`
    /// (N), with ∂F/∂v (−k_d while the force is unsaturated, 0 when it saturates) for the
    /// linearly implicit velocity update, and the rate İ of the integral term.
    #[inline]
    pub fn motor_force(&self, x_d: f64, x: f64, v: f64, integral: f64) -> DriveForce {
        DriveStepper::new(self).force(x_d, x, v, integral)
    }
}

/// The constants of [`ActuatorParams::motor_force`], derived once per model so that the
/// step multiplies only; in the lane type `T` (`f64`, or two tendons' drives, one per lane of
/// [`F64x2`]: [`DriveStepper::pair`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct DriveStepper<T = f64> {
    kd: T,
    half_bandwidth: T,
    /// k_i · 2 / ω_a: the integral rate per unit of velocity command.
    integral_gain: T,
    speed_limit: T,
    force_limit: T,
    /// b_a, for the velocity update.
    viscous: T,
}

impl DriveStepper {
    pub(crate) fn new(p: &ActuatorParams) -> Self {
        Self {
            kd: p.kd(),
            half_bandwidth: 0.5 * p.bandwidth,
            integral_gain: p.ki() * (2.0 / p.bandwidth),
            speed_limit: p.speed_limit,
            force_limit: p.force_limit,
            viscous: p.viscous,
        }
    }

    /// [`ActuatorParams::motor_force`].
    #[inline]
    pub(crate) fn force(&self, x_d: f64, x: f64, v: f64, integral: f64) -> DriveForce {
        let (force, slope, integral_rate) = self.force_lanes(x_d, x, v, integral);
        DriveForce {
            force,
            slope,
            integral_rate,
        }
    }
}

impl DriveStepper<F64x2> {
    /// The drives `a` (first lane) and `b` (second lane).
    pub(crate) fn pair(a: &DriveStepper, b: &DriveStepper) -> Self {
        Self {
            kd: F64x2::new(a.kd, b.kd),
            half_bandwidth: F64x2::new(a.half_bandwidth, b.half_bandwidth),
            integral_gain: F64x2::new(a.integral_gain, b.integral_gain),
            speed_limit: F64x2::new(a.speed_limit, b.speed_limit),
            force_limit: F64x2::new(a.force_limit, b.force_limit),
            viscous: F64x2::new(a.viscous, b.viscous),
        }
    }
}

impl<T: Select> DriveStepper<T> {
    /// [`force`](DriveStepper::force) generic over the lane type: (F, ∂F/∂ẋ, İ), the
    /// saturation branches as selects (per lane exactly the scalar result).
    #[inline(always)]
    pub(crate) fn force_lanes(&self, x_d: T, x: T, v: T, integral: T) -> (T, T, T) {
        let kd = self.kd;
        let v_cmd = self.half_bandwidth * (x_d - x);
        let v_ref = v_cmd.clamp_lanes(-self.speed_limit, self.speed_limit);
        let f = kd * (v_ref - v) + integral;
        // The integrator sees the position error x_d − x = (2 / ω_a) v_cmd; while the speed
        // limit clips the command, only the velocity deficit (2 / ω_a)(v_ref − ẋ): no windup
        // while the drive slews at the limit, force build-up while it is held back.
        let e_c = T::select(v_ref.eq_lanes(v_cmd), v_cmd, v_ref - v);
        let rate = self.integral_gain * e_c;
        let limit = self.force_limit;
        let (high, low) = (f.gt_lanes(limit), f.lt_lanes(-limit));
        let zero = T::zero();
        let force = T::select(high, limit, T::select(low, -limit, f));
        let slope = T::select(high, zero, T::select(low, zero, -kd));
        let rate = T::select(
            high,
            rate.min_lanes(zero),
            T::select(low, rate.max_lanes(zero), rate),
        );
        (force, slope, rate)
    }

    /// The semi-implicit drive update of `finger_sim` (step 6; k_d implicit) generic over
    /// the lane type: with `inv` = [1 / (m_a + h (b_a + k_d)), 1 / (m_a + h b_a)] (the
    /// unsaturated and saturated reciprocals), command `x_d`, state (x, ẋ, I) and
    /// actuator-side tension `f_a`, returns (F, ẋ⁺, x⁺, I⁺).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(crate) fn semi_implicit_step(
        &self,
        inv: [T; 2],
        dt: T,
        x_d: T,
        x: T,
        xd: T,
        integral: T,
        f_a: T,
    ) -> (T, T, T, T) {
        let (force, slope, rate) = self.force_lanes(x_d, x, xd, integral);
        // (f − f_a − b ẋ) / (m + h (b − ∂F/∂v)), ∂F/∂v = −k_d or 0.
        let inv = T::select(slope.eq_lanes(T::zero()), inv[1], inv[0]);
        let acc = (force - f_a - self.viscous * xd) * inv;
        let xd1 = xd + dt * acc;
        let x1 = x + dt * xd1;
        let limit = self.force_limit;
        let i1 = (integral + dt * rate).clamp_lanes(-limit, limit);
        (force, xd1, x1, i1)
    }
}

impl DriveStepper {
    /// −∂F/∂x of the force `d` returned by [`force`](Self::force) for `x_d`, `x`: k_p while
    /// the force is unsaturated and the speed limit does not clip the command, else 0 (for
    /// the implicit integrator, `finger_sim`, "Implicit step").
    #[inline]
    pub(crate) fn position_slope(&self, x_d: f64, x: f64, d: &DriveForce) -> f64 {
        if self.is_linear(x_d, x, d) {
            self.kd * self.half_bandwidth
        } else {
            0.0
        }
    }

    /// Whether the force `d` for `x_d`, `x` is in the loop's linear range: unsaturated, and
    /// the speed limit does not clip the command.
    #[inline]
    fn is_linear(&self, x_d: f64, x: f64, d: &DriveForce) -> bool {
        let v_cmd = self.half_bandwidth * (x_d - x);
        !(d.slope == 0.0 || v_cmd.abs() > self.speed_limit)
    }

    /// −∂İ/∂x of the integral rate of the force `d` returned by [`force`](Self::force) for
    /// `x_d`, `x`: k_i while the force is unsaturated and the speed limit does not clip the
    /// command, else 0 (for the implicit integrator, `finger_sim`, "Implicit step": while the
    /// speed limit clips, the integrator sees the velocity deficit of the slew, and its rate
    /// stays explicit — with its slope in the Jacobian the Robonaut-2 step's tension peak
    /// moved 5.5 % of f_max off the 0.1 ms reference, against 1.0 % without).
    #[inline]
    pub(crate) fn integral_slope(&self, x_d: f64, x: f64, d: &DriveForce) -> f64 {
        if self.is_linear(x_d, x, d) {
            self.integral_gain * self.half_bandwidth
        } else {
            0.0
        }
    }
}

/// The output of [`ActuatorParams::motor_force`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveForce {
    /// Motor force F, N.
    pub force: f64,
    /// ∂F/∂ẋ, N·s/m: −k_d while unsaturated, 0 while the force saturates.
    pub slope: f64,
    /// İ, N/s: k_i e_c (see the module docs), 0 while the force saturates in the direction
    /// the integral would push it.
    pub integral_rate: f64,
}
