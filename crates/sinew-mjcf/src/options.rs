//! What the export can be asked to do, with documented defaults.

use std::fmt;
use std::str::FromStr;

use crate::ExportError;

/// Tendon stiffness used by [`ActuatorKind::Elastic`] for a tendon whose hand file gives
/// none, N/m (the hand file's default, [`sinew_urdf::DEFAULT_TENDON_STIFFNESS`], as the
/// simulator's).
pub const DEFAULT_TENDON_STIFFNESS: f64 = sinew_urdf::DEFAULT_TENDON_STIFFNESS;
/// Tendon damping used by [`ActuatorKind::Elastic`] for a tendon whose hand file gives none,
/// N·s/m (the hand file's default, [`sinew_urdf::DEFAULT_TENDON_DAMPING`], as the
/// simulator's).
pub const DEFAULT_TENDON_DAMPING: f64 = sinew_urdf::DEFAULT_TENDON_DAMPING;
/// Default physics step, s: the simulator's default step (0.1 ms).
pub const DEFAULT_TIMESTEP: f64 = 1e-4;
/// Default gravity in the hand's root frame, m/s² (the simulator's default).
pub const DEFAULT_GRAVITY: [f64; 3] = [0.0, 0.0, -9.80665];

/// What drives each tendon: one MuJoCo actuator per sinew tendon, on that tendon's
/// `<fixed>` tendon, pull-only with the force limited to [0, f_max] (the finger's
/// `<sinew:tension max>`).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum ActuatorKind {
    /// The commanded tension itself: a `<motor>` with `ctrl` = f in N, `ctrlrange` and
    /// `forcerange` [0, f_max]. A command below 0 gives 0 (slack), above f_max gives f_max.
    Ideal,
    /// A drive position servo in series with the tendon's stiffness: a `<general>` actuator
    /// with `ctrl` = x, the drive position in m (tendon pulled in is positive, as in the
    /// simulator), tension f = clamp(k (x − e(q)) − c ė, 0, f_max), e = Rᵀ q the tendon's
    /// excursion. k and c are the tendon's `stiffness` and `damping` from the hand file, or
    /// the defaults here.
    Elastic {
        /// k for tendons without a `stiffness` attribute, N/m (> 0).
        default_stiffness: f64,
        /// c for tendons without a `damping` attribute, N·s/m (≥ 0).
        default_damping: f64,
    },
}

impl ActuatorKind {
    /// [`ActuatorKind::Elastic`] with the simulator's default stiffness and damping
    /// ([`DEFAULT_TENDON_STIFFNESS`], [`DEFAULT_TENDON_DAMPING`]).
    pub fn elastic() -> Self {
        ActuatorKind::Elastic {
            default_stiffness: DEFAULT_TENDON_STIFFNESS,
            default_damping: DEFAULT_TENDON_DAMPING,
        }
    }

    /// `"ideal"` or `"elastic"`.
    pub fn name(&self) -> &'static str {
        match self {
            ActuatorKind::Ideal => "ideal",
            ActuatorKind::Elastic { .. } => "elastic",
        }
    }
}

impl FromStr for ActuatorKind {
    type Err = ExportError;

    /// `ideal`, or `elastic` (with the default stiffness and damping).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "ideal" => Ok(ActuatorKind::Ideal),
            "elastic" => Ok(ActuatorKind::elastic()),
            _ => Err(bad_choice("actuator", s, "ideal or elastic")),
        }
    }
}

impl fmt::Display for ActuatorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// MuJoCo's integrator (`<option integrator>`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Integrator {
    /// Semi-implicit Euler (MuJoCo's own default), joint damping implicit.
    Euler,
    /// Implicit in the velocity-dependent forces of joints and actuators (the default here:
    /// the elastic actuators' damping is then implicit too).
    ImplicitFast,
    /// Fully implicit in the velocity-dependent forces.
    Implicit,
    /// Fourth-order Runge–Kutta.
    Rk4,
}

impl Integrator {
    /// The MJCF keyword.
    pub fn name(&self) -> &'static str {
        match self {
            Integrator::Euler => "Euler",
            Integrator::ImplicitFast => "implicitfast",
            Integrator::Implicit => "implicit",
            Integrator::Rk4 => "RK4",
        }
    }
}

impl FromStr for Integrator {
    type Err = ExportError;

    /// `euler`, `implicitfast`, `implicit` or `rk4` (any case).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.to_ascii_lowercase().as_str() {
            "euler" => Ok(Integrator::Euler),
            "implicitfast" | "implicit-fast" | "implicit_fast" => Ok(Integrator::ImplicitFast),
            "implicit" => Ok(Integrator::Implicit),
            "rk4" => Ok(Integrator::Rk4),
            _ => Err(bad_choice(
                "integrator",
                s,
                "euler, implicitfast, implicit or rk4",
            )),
        }
    }
}

/// What a link without `<collision>` gets in MJCF.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum MissingCollision {
    /// Collision geoms copied from the link's `<visual>` primitives (box, cylinder, sphere,
    /// capsule), so that a hand file with visuals only can still touch things. The default.
    FromVisual,
    /// No collision geometry: the link passes through everything.
    None,
}

impl MissingCollision {
    /// `"from-visual"` or `"none"`.
    pub fn name(&self) -> &'static str {
        match self {
            MissingCollision::FromVisual => "from-visual",
            MissingCollision::None => "none",
        }
    }
}

impl FromStr for MissingCollision {
    type Err = ExportError;

    /// `from-visual` (or `from_visual`) or `none`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "from-visual" | "from_visual" => Ok(MissingCollision::FromVisual),
            "none" => Ok(MissingCollision::None),
            _ => Err(bad_choice("collision", s, "from-visual or none")),
        }
    }
}

/// What happens to *passive* joints: movable URDF joints that are neither a finger's
/// joint nor a `<mimic>` that follows one (a nail on a finger, a wrist joint no finger
/// lists).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum PassiveJoints {
    /// Exported as fixed, at 0 (or the nearer limit if 0 is outside them), as the simulator
    /// locks such joints: the MuJoCo model then has exactly the simulator's degrees of
    /// freedom. The default.
    Lock,
    /// Exported as free MuJoCo joints (hinge, slide or ball) with their limits, damping and
    /// friction; nothing drives them.
    Keep,
}

impl PassiveJoints {
    /// `"lock"` or `"keep"`.
    pub fn name(&self) -> &'static str {
        match self {
            PassiveJoints::Lock => "lock",
            PassiveJoints::Keep => "keep",
        }
    }
}

impl FromStr for PassiveJoints {
    type Err = ExportError;

    /// `lock` or `keep`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "lock" => Ok(PassiveJoints::Lock),
            "keep" => Ok(PassiveJoints::Keep),
            _ => Err(bad_choice("passive_joints", s, "lock or keep")),
        }
    }
}

fn bad_choice(option: &'static str, value: &str, expected: &'static str) -> ExportError {
    ExportError::BadOption {
        option,
        value: format!("{value:?}"),
        expected,
    }
}

/// `solref` (time constant, damping ratio) of the constraints that stand for the
/// simulator's rigid couplings and stiff stops: the mimic equalities (`solref`) and the joint
/// limits (`solreflimit`). Contacts keep MuJoCo's defaults.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Solref {
    /// A time constant of two physics steps, damping ratio 1: the smallest time constant
    /// MuJoCo's documentation recommends (at least twice the step). The default: with MuJoCo's own 0.02 s a mimic distal joint of the Robonaut-2 index finger
    /// trails its medial joint by up to 0.89 rad under moderate tensions, and the medial
    /// joint passes its limit by 0.34 rad (measured, 0.5 s at 0.1 ms, before the reference
    /// plant's links were made lighter); with 2 × 0.1 ms, by 3.5 · 10⁻⁴ and 1.8 · 10⁻³ rad
    /// (2.9 · 10⁻⁴ and 8.7 · 10⁻⁴ before).
    Stiff,
    /// MuJoCo's default (0.02 s, 1): no `solref` is written.
    MujocoDefault,
    /// The given time constant (s, > 0) and damping ratio (> 0).
    Given([f64; 2]),
}

impl Solref {
    /// The pair to write for physics step `timestep`, or `None` for MuJoCo's default.
    pub fn resolve(&self, timestep: f64) -> Option<[f64; 2]> {
        match self {
            Solref::Stiff => Some([2.0 * timestep, 1.0]),
            Solref::MujocoDefault => None,
            Solref::Given(s) => Some(*s),
        }
    }
}

impl FromStr for Solref {
    type Err = ExportError;

    /// `stiff`, `mujoco`, or `TIME,RATIO` (two numbers).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "stiff" => Ok(Solref::Stiff),
            "mujoco" => Ok(Solref::MujocoDefault),
            _ => {
                let parts: Vec<Option<f64>> = s.split(',').map(|p| p.trim().parse().ok()).collect();
                match parts[..] {
                    [Some(t), Some(r)] => Ok(Solref::Given([t, r])),
                    _ => Err(bad_choice(
                        "solref",
                        s,
                        "stiff, mujoco, or a time constant and a damping ratio as TIME,RATIO",
                    )),
                }
            }
        }
    }
}

/// Options of [`export`](crate::export). Start from [`ExportOptions::default`] and set the
/// fields to change; [`ExportOptions::validate`] (called by the export) checks them.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct ExportOptions {
    /// How tendons are driven. Default [`ActuatorKind::Ideal`].
    pub actuator: ActuatorKind,
    /// `<option timestep>`, s (finite, > 0). Default [`DEFAULT_TIMESTEP`] (0.1 ms, the
    /// simulator's step; MuJoCo's own 2 ms is too coarse for stiff tendons on small links).
    pub timestep: f64,
    /// `<option integrator>`. Default [`Integrator::ImplicitFast`].
    pub integrator: Integrator,
    /// `<option gravity>` in the hand's root frame (= MuJoCo's world frame), m/s² (finite).
    /// Default [`DEFAULT_GRAVITY`].
    pub gravity: [f64; 3],
    /// Collision geometry for links without `<collision>`. Default
    /// [`MissingCollision::FromVisual`].
    pub missing_collision: MissingCollision,
    /// Whether `<visual>` primitives are exported as visual-only geoms (no contacts).
    /// Default `true`.
    pub visuals: bool,
    /// Passive joints locked or kept. Default [`PassiveJoints::Lock`].
    pub passive_joints: PassiveJoints,
    /// `solref` of the mimic equalities and `solreflimit` of the joint limits. Default
    /// [`Solref::Stiff`] (2 × timestep, 1).
    pub solref: Solref,
}

impl Default for ExportOptions {
    fn default() -> Self {
        Self {
            actuator: ActuatorKind::Ideal,
            timestep: DEFAULT_TIMESTEP,
            integrator: Integrator::ImplicitFast,
            gravity: DEFAULT_GRAVITY,
            missing_collision: MissingCollision::FromVisual,
            visuals: true,
            passive_joints: PassiveJoints::Lock,
            solref: Solref::Stiff,
        }
    }
}

impl ExportOptions {
    /// The defaults with the given actuator kind.
    pub fn with_actuator(actuator: ActuatorKind) -> Self {
        Self {
            actuator,
            ..Self::default()
        }
    }

    /// Checks every option.
    ///
    /// # Errors
    /// [`ExportError::BadOption`] naming the first option out of range.
    pub fn validate(&self) -> Result<(), ExportError> {
        let bad = |option: &'static str, value: String, expected: &'static str| {
            Err(ExportError::BadOption {
                option,
                value,
                expected,
            })
        };
        if !(self.timestep > 0.0) || !self.timestep.is_finite() {
            return bad("timestep", self.timestep.to_string(), "a finite step > 0 s");
        }
        if self.gravity.iter().any(|g| !g.is_finite()) {
            return bad(
                "gravity",
                format!("{:?}", self.gravity),
                "three finite numbers, m/s²",
            );
        }
        if let ActuatorKind::Elastic {
            default_stiffness,
            default_damping,
        } = self.actuator
        {
            if !(default_stiffness > 0.0) || !default_stiffness.is_finite() {
                return bad(
                    "tendon_stiffness",
                    default_stiffness.to_string(),
                    "a finite stiffness > 0 N/m",
                );
            }
            if !(default_damping >= 0.0) || !default_damping.is_finite() {
                return bad(
                    "tendon_damping",
                    default_damping.to_string(),
                    "a finite damping ≥ 0 N·s/m",
                );
            }
        }
        if let Solref::Given(s) = self.solref
            && s.iter().any(|x| !(*x > 0.0) || !x.is_finite())
        {
            return bad(
                "solref",
                format!("{s:?}"),
                "a time constant > 0 s and a damping ratio > 0, both finite",
            );
        }
        Ok(())
    }
}
