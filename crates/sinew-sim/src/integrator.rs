//! Which fixed-step scheme advances a finger ([`Integrator`]), named for scenario files,
//! the CLI and Python.
//!
//! * [`Integrator::SemiImplicit`] (the default): semi-implicit Euler with the damping terms
//!   linearly implicit and the stiffnesses explicit (`finger_sim`, "Integrator"); its step
//!   bound is set by the tendon springs, drive loops and stops, about 0.27 ms on the reference
//!   hand, so it runs at 10 kHz.
//! * [`Integrator::Implicit`]: linearly implicit (Rosenbrock–Euler) on the coupled joints and
//!   drives, with the tendon springs and dampers, the drives' k_p and k_d and the stop
//!   stiffnesses in one Jacobian solved once per step (`finger_sim`, "Implicit step"); stable
//!   at 1 ms on every shipped hand, so a closed loop can take one physics step per 1 kHz
//!   control tick.

use core::fmt;
use core::str::FromStr;

use sinew_core::UnknownName;

/// The default physics step of [`Integrator::Implicit`], s (1 kHz: one step per control
/// tick of the default 1 ms control period). **Assumption** (not in the paper), inside the
/// derived bound of every shipped hand (`docs/simulation.md`, "Step bound").
pub const DEFAULT_IMPLICIT_STEP: f64 = 1e-3;

/// The weight θ of [`Integrator::Implicit`]: the forces are linearised at the point
/// (y + θ Δy, v + θ Δv) of the step, Δy = h (v + θ Δv) (the linearly implicit θ-method on
/// the coupled joints and drives). θ ≥ 1/2 is stable for every step on the linear system;
/// θ = 1/2 is second order but leaves the stiff tendon modes undamped, θ = 1 (implicit
/// Euler) damps them fully but also the drive and closed-loop modes at a 1 ms step (the
/// R2 step's tension peaks 4.5 % of f_max low). **Assumption**, chosen on the shipped
/// scenarios (`docs/simulation.md`, "Implicit step"): 0.6, a per-step amplification of
/// (1 − θ) / θ = 2/3 for the stiffest modes and tension peaks within 1.7 % of the 0.1 ms
/// reference.
pub const IMPLICIT_THETA: f64 = 0.6;

/// The fixed-step scheme of the physics.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[non_exhaustive]
pub enum Integrator {
    /// Semi-implicit Euler, stiffnesses explicit (today's scheme; the default).
    #[default]
    SemiImplicit,
    /// Linearly implicit Euler on the coupled joints and drives (stiff terms implicit).
    Implicit,
}

impl Integrator {
    /// Every integrator, in the order of [`NAMES`](Self::NAMES).
    pub const ALL: [Integrator; 2] = [Integrator::SemiImplicit, Integrator::Implicit];
    /// Every integrator's name ([`name`](Self::name)), as accepted by `str::parse`.
    pub const NAMES: [&'static str; 2] = ["semi_implicit", "implicit"];

    /// The physics step a plant takes with this scheme when none is given, s
    /// ([`crate::DEFAULT_PHYSICS_STEP`] or [`DEFAULT_IMPLICIT_STEP`]; a finger whose bound is
    /// smaller gets this / k, `HandModel::from_hand`).
    pub fn default_step(self) -> f64 {
        match self {
            Integrator::SemiImplicit => crate::DEFAULT_PHYSICS_STEP,
            Integrator::Implicit => DEFAULT_IMPLICIT_STEP,
        }
    }

    /// The name used by scenario files and Python.
    pub fn name(self) -> &'static str {
        match self {
            Integrator::SemiImplicit => Self::NAMES[0],
            Integrator::Implicit => Self::NAMES[1],
        }
    }
}

impl fmt::Display for Integrator {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// `"semi_implicit"` or `"implicit"`; the error lists the accepted names.
impl FromStr for Integrator {
    type Err = UnknownName;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .into_iter()
            .find(|i| i.name() == s)
            .ok_or(UnknownName::new("integrator", &Self::NAMES))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_unknown_lists_them() {
        for i in Integrator::ALL {
            assert_eq!(i.to_string().parse::<Integrator>(), Ok(i));
        }
        let e = "rk4".parse::<Integrator>().unwrap_err();
        assert_eq!(
            e.to_string(),
            "unknown integrator: use one of semi_implicit, implicit"
        );
    }
}
