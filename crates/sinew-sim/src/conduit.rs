//! Conduit (sheath) friction between the actuator and the finger: capstan friction with a
//! smooth LuGre-type state, giving hysteresis and stick-slip at fixed time steps.
//!
//! A tendon sliding through a conduit that wraps a total angle Θ sees the capstan relation
//! f_a = f_f · e^{μΘ} when it slides toward the actuator (pulled in) and f_a = f_f · e^{−μΘ}
//! when it slides toward the finger. Here the friction coefficient in use, μ_eff, comes from
//! a LuGre state z (m, a bristle deflection; σ₁ = σ₂ = 0, i.e. a Dahl model with a Stribeck
//! curve):
//!
//! ż = v − |v| z / z_ss(v),  z_ss(v) = s₀ · g(v) / μ_c,  g(v) = μ_c + (μ_s − μ_c) e^{−(v/v_s)²},
//! μ_eff = μ_c z / s₀,  f_a = f_f · e^{μ_eff Θ},
//!
//! where v is the tendon's sliding speed in the conduit (positive toward the actuator), s₀ the
//! presliding distance, μ_c / μ_s the sliding / static coefficients and v_s the Stribeck speed.
//! While sliding steadily μ_eff → ±g(v) (the capstan ratio e^{±μΘ}); when the motion stops z
//! stays where it was (stiction: the ratio holds anywhere in [e^{−μ_sΘ}, e^{μ_sΘ}]), and a
//! reversal must first travel ≈ 2 s₀ before the ratio flips (hysteresis). μ_s > μ_c makes the
//! friction drop once sliding starts, which gives stick-slip with a compliant drive.
//!
//! The state is advanced with the decay term implicit, z⁺ = (z + h v) / (1 + h |v| / z_ss),
//! which is stable for every step and keeps |z| ≤ max(|z|, z_ss). μ_c = μ_s = 0 switches the
//! conduit off: f_a = f_f exactly.

use crate::SimError;
use crate::lanes::{F64x2, Select};

/// Assumed sliding friction coefficient of tendon on conduit (not in the paper).
pub const DEFAULT_COULOMB: f64 = 0.08;
/// Assumed static friction coefficient (not in the paper;
/// [`sinew_urdf::DEFAULT_CONDUIT_STATIC_FRICTION`], which the derived gains also use).
pub const DEFAULT_STATIC: f64 = sinew_urdf::DEFAULT_CONDUIT_STATIC_FRICTION;
/// Assumed total wrap angle of a conduit, rad (not in the paper;
/// [`sinew_urdf::DEFAULT_WRAP_ANGLE`]).
pub const DEFAULT_WRAP_ANGLE: f64 = sinew_urdf::DEFAULT_WRAP_ANGLE;
/// Assumed Stribeck speed, m/s.
pub const DEFAULT_STRIBECK_SPEED: f64 = 0.001;
/// Assumed presliding distance, m.
pub const DEFAULT_PRESLIDING: f64 = 1e-4;

/// Parameters of one conduit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConduitParams {
    /// Sliding (Coulomb) friction coefficient μ_c (≥ 0).
    pub coulomb: f64,
    /// Static friction coefficient μ_s (≥ μ_c).
    pub static_friction: f64,
    /// Total wrap angle Θ of the conduit, rad (≥ 0).
    pub wrap_angle: f64,
    /// Stribeck speed v_s, m/s (> 0).
    pub stribeck_speed: f64,
    /// Presliding distance s₀, m (> 0).
    pub presliding: f64,
}

impl Default for ConduitParams {
    fn default() -> Self {
        Self {
            coulomb: DEFAULT_COULOMB,
            static_friction: DEFAULT_STATIC,
            wrap_angle: DEFAULT_WRAP_ANGLE,
            stribeck_speed: DEFAULT_STRIBECK_SPEED,
            presliding: DEFAULT_PRESLIDING,
        }
    }
}

impl ConduitParams {
    /// A frictionless conduit (the friction switched off).
    pub fn frictionless() -> Self {
        Self {
            coulomb: 0.0,
            static_friction: 0.0,
            ..Self::default()
        }
    }

    /// A conduit with sliding and static coefficient `mu` over wrap angle `theta` (no
    /// Stribeck drop), other parameters default. This is how the hand file's per-tendon
    /// `conduit_friction` and `wrap_angle` map onto the model.
    pub fn capstan(mu: f64, theta: f64) -> Self {
        Self {
            coulomb: mu,
            static_friction: mu,
            wrap_angle: theta,
            ..Self::default()
        }
    }

    /// From the hand file's optional per-tendon `conduit_friction` μ and `wrap_angle` Θ (rad):
    /// with μ given, μ_s = μ_c = μ ([`ConduitParams::capstan`]); a missing value takes the
    /// documented default (μ_c, μ_s or Θ).
    pub fn from_optional(friction: Option<f64>, wrap_angle: Option<f64>) -> Self {
        let theta = wrap_angle.unwrap_or(DEFAULT_WRAP_ANGLE);
        match friction {
            Some(mu) => Self::capstan(mu, theta),
            None => Self {
                wrap_angle: theta,
                ..Self::default()
            },
        }
    }

    /// The conduit of a hand file's tendon: [`from_optional`](Self::from_optional) of its
    /// `conduit_friction` and `wrap_angle`.
    pub fn of_tendon(tendon: &sinew_urdf::Tendon) -> Self {
        Self::from_optional(tendon.conduit_friction, tendon.wrap_angle)
    }

    /// Whether the conduit has any friction.
    #[inline]
    pub fn is_active(&self) -> bool {
        self.static_friction > 0.0 && self.wrap_angle > 0.0
    }

    /// Checks the parameters; `k` is the tendon index for messages.
    pub fn validate(&self, k: usize) -> Result<(), SimError> {
        let checks: [(&str, f64, bool, &'static str); 5] = [
            (
                "coulomb",
                self.coulomb,
                self.coulomb >= 0.0,
                "finite and ≥ 0",
            ),
            (
                "static_friction",
                self.static_friction,
                self.static_friction >= self.coulomb,
                "finite and ≥ the sliding coefficient",
            ),
            (
                "wrap_angle (rad)",
                self.wrap_angle,
                self.wrap_angle >= 0.0,
                "finite and ≥ 0 rad",
            ),
            (
                "stribeck_speed (m/s)",
                self.stribeck_speed,
                self.stribeck_speed > 0.0,
                "finite and > 0 m/s",
            ),
            (
                "presliding (m)",
                self.presliding,
                self.presliding > 0.0,
                "finite and > 0 m",
            ),
        ];
        for (name, v, ok, expected) in checks {
            if !ok || !v.is_finite() {
                return Err(SimError::BadParameter {
                    what: format!("conduit {name} of tendon {k}"),
                    value: v,
                    expected,
                });
            }
        }
        if self.static_friction * self.wrap_angle > 20.0 {
            return Err(SimError::BadParameter {
                what: format!("conduit static_friction × wrap_angle of tendon {k}"),
                value: self.static_friction * self.wrap_angle,
                expected: "at most 20 (a tension ratio of e^20 is not a conduit)",
            });
        }
        Ok(())
    }

    /// Largest tension ratio f_a / f_f the conduit can hold, e^{μ_s Θ}.
    #[inline]
    pub fn max_ratio(&self) -> f64 {
        (self.static_friction * self.wrap_angle).exp()
    }

    /// Advances the friction state `z` (m) by `dt` with sliding speed `v` (m/s, toward the
    /// actuator positive) and returns the tension ratio f_a / f_f = e^{μ_eff Θ}.
    #[inline]
    pub fn step(&self, z: &mut f64, v: f64, dt: f64) -> f64 {
        ConduitStepper::new(self).step(z, v, dt)
    }
}

/// The constants of [`ConduitParams::step`] derived once (no division on the hot path but the
/// state update's own), in the lane type `T` (`f64`, or two conduits in the lanes of
/// [`F64x2`], [`ConduitStepper::pair`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ConduitStepper<T = f64> {
    /// 1 for a conduit with friction, 0 without.
    active: T,
    /// μ_c, or μ_s when μ_c = 0 (pure stiction: the state is scaled by μ_s instead).
    mu_c: T,
    /// μ_s − μ_c, the Stribeck drop (0: none).
    drop: T,
    /// 1 / v_s.
    inv_stribeck: T,
    /// μ_c / s₀: the state update's decay per metre slid, divided by g.
    mu_c_per_s0: T,
    /// μ_c Θ / s₀: μ_eff Θ = this · z.
    exponent_per_z: T,
}

impl ConduitStepper {
    pub(crate) fn new(p: &ConduitParams) -> Self {
        let mu_c = if p.coulomb > 0.0 {
            p.coulomb
        } else {
            p.static_friction
        };
        Self {
            active: if p.is_active() { 1.0 } else { 0.0 },
            mu_c,
            drop: if p.static_friction > p.coulomb {
                p.static_friction - p.coulomb
            } else {
                0.0
            },
            inv_stribeck: 1.0 / p.stribeck_speed,
            mu_c_per_s0: mu_c / p.presliding,
            exponent_per_z: mu_c / p.presliding * p.wrap_angle,
        }
    }

    /// See [`ConduitParams::step`].
    #[inline]
    pub(crate) fn step(&self, z: &mut f64, v: f64, dt: f64) -> f64 {
        let (z1, ratio) = self.step_lanes(*z, v, dt);
        *z = z1;
        ratio
    }
}

impl ConduitStepper<F64x2> {
    /// The conduits `a` (first lane) and `b` (second lane).
    pub(crate) fn pair(a: &ConduitStepper, b: &ConduitStepper) -> Self {
        Self {
            active: F64x2::new(a.active, b.active),
            mu_c: F64x2::new(a.mu_c, b.mu_c),
            drop: F64x2::new(a.drop, b.drop),
            inv_stribeck: F64x2::new(a.inv_stribeck, b.inv_stribeck),
            mu_c_per_s0: F64x2::new(a.mu_c_per_s0, b.mu_c_per_s0),
            exponent_per_z: F64x2::new(a.exponent_per_z, b.exponent_per_z),
        }
    }
}

impl<T: Select> ConduitStepper<T> {
    /// [`ConduitParams::step`] generic over the lane type: the new state z and the ratio
    /// f_a / f_f, the branches as selects (per lane exactly the scalar result; the
    /// exponentials are the C library's, one call per lane, and only where some lane needs
    /// them).
    #[inline(always)]
    pub(crate) fn step_lanes(&self, z: T, v: T, dt: T) -> (T, T) {
        let zero = T::zero();
        let mut g = self.mu_c;
        let r = v * self.inv_stribeck;
        let r2 = r * r;
        // e^{−r²} is exactly 0 beyond r² ≈ 745.1 (and so is the term without a drop): the
        // exponential only where some lane needs it.
        let needed = T::and_masks(self.drop.gt_lanes(zero), r2.lt_lanes(T::from_f64(746.0)));
        if T::any(needed) {
            g += T::select(needed, self.drop * (-r2).exp_lanes(), zero);
        }
        // z ← (z + h v) / (1 + h |v| / z_ss) with z_ss = s₀ g / μ_c, written with one division
        // on the dependency chain: (z + h v) g / (g + h |v| μ_c / s₀).
        let slid = z + dt * v;
        let z1 = T::select(
            g.gt_lanes(zero),
            slid * g / (g + dt * v.abs_lanes() * self.mu_c_per_s0),
            slid,
        );
        let active = self.active.gt_lanes(zero);
        let z1 = T::select(active, z1, zero);
        let ratio = T::select(active, (self.exponent_per_z * z1).exp_lanes(), T::one());
        (z1, ratio)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two conduits in the lanes of an F64x2 step exactly as each alone (f64), with other
    /// parameters per lane (one frictionless), at rest, creeping and sliding fast (past the
    /// Stribeck exponential's underflow).
    #[test]
    fn paired_conduits_step_as_each_alone_bit_for_bit() {
        let params = [
            ConduitParams::default(),
            ConduitParams::from_optional(Some(0.07), Some(0.4)),
            ConduitParams::frictionless(),
        ];
        let mut rng = crate::Rng::new(7);
        let sample = |rng: &mut crate::Rng| {
            let z = (rng.uniform() - 0.5) * 1e-4;
            let v = if rng.uniform() < 0.2 {
                0.0
            } else {
                (rng.uniform() - 0.5) * 10f64.powf(rng.uniform() * 7.0 - 5.0)
            };
            (z, v)
        };
        for a in &params {
            for b in &params {
                let (sa, sb) = (ConduitStepper::new(a), ConduitStepper::new(b));
                let pair = ConduitStepper::pair(&sa, &sb);
                for _ in 0..20_000 {
                    let ((za, va), (zb, vb)) = (sample(&mut rng), sample(&mut rng));
                    let dt = 1e-4;
                    let (z2, r2) =
                        pair.step_lanes(F64x2::new(za, zb), F64x2::new(va, vb), F64x2::splat(dt));
                    let (z_a, r_a) = sa.step_lanes(za, va, dt);
                    let (z_b, r_b) = sb.step_lanes(zb, vb, dt);
                    let bits = |v: F64x2| v.lanes().map(f64::to_bits);
                    assert_eq!(bits(z2), [z_a.to_bits(), z_b.to_bits()], "{a:?} {b:?}");
                    assert_eq!(bits(r2), [r_a.to_bits(), r_b.to_bits()], "{a:?} {b:?}");
                }
            }
        }
    }
}
