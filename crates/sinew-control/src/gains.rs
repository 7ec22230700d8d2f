//! The control laws and their gains, in SI units (see `docs/controllers.md`).
//!
//! A controller is a [`TorqueLaw`] (where the desired joint torques τ_d come from) followed by
//! a [`TensionLaw`] (how τ_d, distributed to tensions, becomes commanded actuator positions
//! x_d for the inner position loop). Gain vectors are [`FixedVector`]s (inline, at most
//! [`sinew_core::MAX_TENDONS`] entries, no heap), so a configuration is built without an
//! allocator; the setters on [`crate::FingerController`] take slices and never allocate.
//! A per-joint gain vector may also hold a single value, which then applies to every joint.

use sinew_core::{FixedVector, UnknownName};

/// Where the desired joint torques τ_d (N·m) come from.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum TorqueLaw {
    /// The stiffness law (eq. 13): τ_d = K (q_d − q) + τ_ff, K diagonal.
    Stiffness {
        /// Diagonal of K, one entry per joint, N·m/rad (≥ 0).
        stiffness: FixedVector,
    },
    /// The impedance extension of Sec. III: τ_d = K (q_d − q) + D (q̇_d − q̇) + τ_ff.
    ///
    /// Without a measured q̇ the joint velocity is estimated from the actuator velocities by
    /// inverting eq. 20: (q̇, θ̇) = P⁻ᵀ ẋ, i.e. q̇ = Aᵀ ẋ.
    Impedance {
        /// Diagonal of K, N·m/rad (≥ 0).
        stiffness: FixedVector,
        /// Diagonal of D, N·m·s/rad (≥ 0).
        damping: FixedVector,
    },
    /// Torque mode (Sec. IV-C): τ_d is the setpoint's torque, commanded directly.
    Torque,
}

impl TorqueLaw {
    /// Its mode, without the gains.
    pub fn mode(&self) -> TorqueMode {
        match self {
            TorqueLaw::Stiffness { .. } => TorqueMode::Stiffness,
            TorqueLaw::Impedance { .. } => TorqueMode::Impedance,
            TorqueLaw::Torque => TorqueMode::Torque,
        }
    }

    /// A short name ([`TorqueMode::name`]): `"stiffness"`, `"impedance"` or `"torque"`.
    pub fn name(&self) -> &'static str {
        self.mode().name()
    }
}

/// Which torque law, without its gains (the *mode*): the one name of each, used by
/// [`TorqueLaw::name`], the controllers, scenario files (`mode = …`) and Python (`mode=`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum TorqueMode {
    /// The stiffness law (eq. 13).
    Stiffness,
    /// Its impedance extension.
    Impedance,
    /// Torque mode (Sec. IV-C).
    Torque,
}

impl TorqueMode {
    /// Every mode, in the order of [`NAMES`](Self::NAMES).
    pub const ALL: [TorqueMode; 3] = [
        TorqueMode::Stiffness,
        TorqueMode::Impedance,
        TorqueMode::Torque,
    ];
    /// Every mode's name.
    pub const NAMES: [&'static str; 3] = ["stiffness", "impedance", "torque"];

    /// The name in files, Python and summaries: `stiffness`, `impedance` or `torque`.
    pub fn name(self) -> &'static str {
        match self {
            TorqueMode::Stiffness => Self::NAMES[0],
            TorqueMode::Impedance => Self::NAMES[1],
            TorqueMode::Torque => Self::NAMES[2],
        }
    }
}

impl core::fmt::Display for TorqueMode {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.name())
    }
}

/// The mode called `name` ([`TorqueMode::name`]); the error lists the accepted names.
impl core::str::FromStr for TorqueMode {
    type Err = UnknownName;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or(UnknownName::new("torque mode", &Self::NAMES))
    }
}

/// Gains of the tendon-space law (eq. 18): x_d = x − k_d ẋ + k_p (f_d − f).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TendonSpaceGains {
    /// k_p, m/N: actuator travel per newton of tension error (≈ 1 / k_s of eq. 17).
    pub k_p: f64,
    /// k_d, s: damping on the actuator velocity.
    pub k_d: f64,
}

/// The optional limited-range integrator on the joint-space law (Sec. IV-B).
///
/// Each joint keeps z_j = clamp(z_j + k_i e_j Δt, ±limit), with e_j the joint-torque error
/// (N·m), and the law acts on e_j + z_j instead of e_j. The internal tension is not
/// integrated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LimitedIntegrator {
    /// k_i, 1/s: integral gain relative to the proportional gain.
    pub k_i: f64,
    /// Range of z, N·m: the most torque error the integrator may add on a joint.
    pub limit: f64,
}

/// A limited-range integrator on the *position* error of the stiffness and impedance laws
/// (the remedy the paper names for their steady-state error, Sec. IV-B; its form is a
/// **design choice**, `docs/controllers.md`, "Position integrator").
///
/// Each joint keeps z_i = clamp(z_i + rate (q_d,i − q_i) Δt, ±limit), and the torque law
/// acts on q_d − q + z: τ_d = K (q_d − q + z) + … . At most K·limit of torque is added, so a
/// joint held against a stop pushes with at most that much more than K (q_d − q).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PositionIntegrator {
    /// Integration rate, 1/s (≥ 0): z grows by `rate` · error per second.
    pub rate: f64,
    /// Range of z, rad (≥ 0): the most position error the integrator may add on a joint.
    pub limit: f64,
}

/// Gains of the joint-space law (eq. 22): x_d = x − k_d ẋ + Pᵀ K_p (τ̄_d − τ̄).
#[derive(Debug, Clone, PartialEq)]
pub struct JointSpaceGains {
    /// Joint entries of diag(K_p), rad/(N·m), one per joint (≥ 0).
    pub k_p: FixedVector,
    /// Internal-tension entry of diag(K_p), m/N (per unit of t = W f; W as given to the map).
    pub k_p_internal: f64,
    /// k_d, s (scalar, so that the damping maps to the tendon space).
    pub k_d: f64,
    /// Optional limited-range integrator on the joint torques.
    pub integrator: Option<LimitedIntegrator>,
}

/// Gains of the tendon-space PI baseline (Salisbury & Craig style), one PI per tension:
/// x_d = x_ref − k_d ẋ + k_p e + i, with e = f_d − f and i = clamp(i + k_i e Δt, ±windup).
///
/// x_ref is the actuator position at engagement (the first valid tick after construction or
/// [`reset`](crate::FingerController::reset)): the PI has no feed-forward of x, its
/// integrator supplies the travel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TendonPiGains {
    /// k_p, m/N.
    pub k_p: f64,
    /// k_i, m/(N·s).
    pub k_i: f64,
    /// k_d, s (0 for a pure PI).
    pub k_d: f64,
    /// Anti-windup: the integrator state i (m of actuator travel) is clamped to ±windup.
    pub windup: f64,
}

/// Gains of the joint-space PI baseline (Platt et al. style), a PI on each entry of τ̄:
/// x_d = x_ref − k_d ẋ + Pᵀ (K_p e + i), with e = τ̄_d − τ̄ and
/// i = clamp(i + K_i e Δt, ±windup).
///
/// Joint entries of i are in rad, the internal entry in m; x_ref as for [`TendonPiGains`].
#[derive(Debug, Clone, PartialEq)]
pub struct JointPiGains {
    /// Joint entries of diag(K_p), rad/(N·m).
    pub k_p: FixedVector,
    /// Internal entry of diag(K_p), m/N.
    pub k_p_internal: f64,
    /// Joint entries of diag(K_i), rad/(N·m·s).
    pub k_i: FixedVector,
    /// Internal entry of diag(K_i), m/(N·s).
    pub k_i_internal: f64,
    /// k_d, s.
    pub k_d: f64,
    /// Anti-windup on the joint entries of i, rad.
    pub windup_joint: f64,
    /// Anti-windup on the internal entry of i, m.
    pub windup_internal: f64,
}

/// Which tension law, without its gains: the one name of each law, used by
/// [`TensionLaw::kind`], the controllers, scenario files and summaries.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum LawKind {
    /// The tendon-space controller (eqs. 14–18).
    TendonSpace,
    /// The joint-space controller (eqs. 19–22).
    JointSpace,
    /// Tendon-space PI baseline.
    TendonPi,
    /// Joint-space PI baseline.
    JointPi,
}

impl LawKind {
    /// Every law, in this order.
    pub const ALL: [LawKind; 4] = [
        LawKind::TendonSpace,
        LawKind::JointSpace,
        LawKind::TendonPi,
        LawKind::JointPi,
    ];

    /// Every law's name, in the order of [`ALL`](Self::ALL).
    pub const NAMES: [&'static str; 4] = [
        "tendon_space",
        "joint_space",
        "tendon_space_pi",
        "joint_space_pi",
    ];

    /// The name in files and summaries: `tendon_space`, `joint_space`, `tendon_space_pi`,
    /// `joint_space_pi`.
    pub fn name(self) -> &'static str {
        match self {
            LawKind::TendonSpace => Self::NAMES[0],
            LawKind::JointSpace => Self::NAMES[1],
            LawKind::TendonPi => Self::NAMES[2],
            LawKind::JointPi => Self::NAMES[3],
        }
    }

    /// The law called `name` ([`name`](Self::name)), if any (`str::parse` says which names
    /// are accepted).
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }

    /// Whether the law acts on τ̄ through Pᵀ (else on the tensions directly).
    pub fn is_joint_space(self) -> bool {
        matches!(self, LawKind::JointSpace | LawKind::JointPi)
    }

    /// Whether the law is a PI baseline (acting from x_ref instead of x).
    pub fn is_pi(self) -> bool {
        matches!(self, LawKind::TendonPi | LawKind::JointPi)
    }
}

impl core::fmt::Display for LawKind {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.name())
    }
}

/// The law called `name` ([`LawKind::name`]); the error lists the accepted names.
impl core::str::FromStr for LawKind {
    type Err = UnknownName;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::from_name(s).ok_or(UnknownName::new("tension law", &Self::NAMES))
    }
}

/// How τ_d becomes commanded actuator positions x_d.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum TensionLaw {
    /// The tendon-space controller (eqs. 14–18).
    TendonSpace(TendonSpaceGains),
    /// The joint-space controller (eqs. 19–22).
    JointSpace(JointSpaceGains),
    /// Tendon-space PI baseline with anti-windup.
    TendonPi(TendonPiGains),
    /// Joint-space PI baseline with anti-windup.
    JointPi(JointPiGains),
}

impl TensionLaw {
    /// Which law this is.
    pub fn kind(&self) -> LawKind {
        match self {
            TensionLaw::TendonSpace(_) => LawKind::TendonSpace,
            TensionLaw::JointSpace(_) => LawKind::JointSpace,
            TensionLaw::TendonPi(_) => LawKind::TendonPi,
            TensionLaw::JointPi(_) => LawKind::JointPi,
        }
    }

    /// The law's name ([`LawKind::name`]).
    pub fn name(&self) -> &'static str {
        self.kind().name()
    }
}

/// One gain of the tension laws, by name: the one table of gain names and units shared by
/// scenario files (`[runs.gains]`, keys with the unit in the name) and Python (`gains={…}`,
/// `FingerController.gains`, the field names of the gain structs). See [`GAIN_NAMES`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GainName {
    /// The name in Python and the field of the gain struct (`k_p`, `k_d`, …).
    pub python: &'static str,
    /// The key in scenario files (`k_p_m_per_n`, …).
    pub toml: &'static str,
    /// The SI unit.
    pub unit: &'static str,
    /// Whether one value per joint (else one number).
    pub per_joint: bool,
    /// The laws that have it.
    pub laws: &'static [LawKind],
}

const TENDON_LAWS: &[LawKind] = &[LawKind::TendonSpace, LawKind::TendonPi];
const JOINT_LAWS: &[LawKind] = &[LawKind::JointSpace, LawKind::JointPi];

/// Every gain of the tension laws: Python name, scenario key, unit, per joint or not, laws.
/// A Python name may stand for two scenario keys whose units differ by law (`k_p` is m/N in
/// the tendon-space laws, rad/(N·m) in the joint-space laws).
pub const GAIN_NAMES: &[GainName] = &[
    GainName {
        python: "k_p",
        toml: "k_p_m_per_n",
        unit: "m/N",
        per_joint: false,
        laws: TENDON_LAWS,
    },
    GainName {
        python: "k_p",
        toml: "k_p_rad_per_nm",
        unit: "rad/(N·m)",
        per_joint: true,
        laws: JOINT_LAWS,
    },
    GainName {
        python: "k_p_internal",
        toml: "k_p_internal_m_per_n",
        unit: "m/N",
        per_joint: false,
        laws: JOINT_LAWS,
    },
    GainName {
        python: "k_d",
        toml: "k_d_s",
        unit: "s",
        per_joint: false,
        laws: &LawKind::ALL,
    },
    GainName {
        python: "k_i",
        toml: "k_i_m_per_n_s",
        unit: "m/(N·s)",
        per_joint: false,
        laws: &[LawKind::TendonPi],
    },
    GainName {
        python: "k_i",
        toml: "k_i_rad_per_nm_s",
        unit: "rad/(N·m·s)",
        per_joint: true,
        laws: &[LawKind::JointPi],
    },
    GainName {
        python: "k_i_internal",
        toml: "k_i_internal_m_per_n_s",
        unit: "m/(N·s)",
        per_joint: false,
        laws: &[LawKind::JointPi],
    },
    GainName {
        python: "windup",
        toml: "windup_m",
        unit: "m",
        per_joint: false,
        laws: &[LawKind::TendonPi],
    },
    GainName {
        python: "windup_joint",
        toml: "windup_rad",
        unit: "rad",
        per_joint: false,
        laws: &[LawKind::JointPi],
    },
    GainName {
        python: "windup_internal",
        toml: "windup_internal_m",
        unit: "m",
        per_joint: false,
        laws: &[LawKind::JointPi],
    },
    GainName {
        python: "integrator_k_i",
        toml: "integrator_k_i_per_s",
        unit: "1/s",
        per_joint: false,
        laws: &[LawKind::JointSpace],
    },
    GainName {
        python: "integrator_limit",
        toml: "integrator_limit_nm",
        unit: "N·m",
        per_joint: false,
        laws: &[LawKind::JointSpace],
    },
];

impl LawKind {
    /// This law's gains ([`GAIN_NAMES`]), in the table's order.
    pub fn gains(self) -> impl Iterator<Item = &'static GainName> {
        GAIN_NAMES.iter().filter(move |g| g.laws.contains(&self))
    }

    /// This law's gain whose Python name is `python`, if any.
    pub fn gain_by_python_name(self, python: &str) -> Option<&'static GainName> {
        self.gains().find(|g| g.python == python)
    }

    /// This law's gain whose scenario key is `toml`, if any.
    pub fn gain_by_toml_key(self, toml: &str) -> Option<&'static GainName> {
        self.gains().find(|g| g.toml == toml)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use alloc::string::ToString;

    #[test]
    fn names_round_trip_and_unknown_ones_list_the_accepted() {
        for k in LawKind::ALL {
            assert_eq!(k.to_string().parse::<LawKind>(), Ok(k));
            assert_eq!(LawKind::from_name(k.name()), Some(k));
        }
        for m in TorqueMode::ALL {
            assert_eq!(m.to_string().parse::<TorqueMode>(), Ok(m));
        }
        assert_eq!(
            "pid".parse::<LawKind>().unwrap_err().to_string(),
            "unknown tension law: use one of tendon_space, joint_space, tendon_space_pi, joint_space_pi"
        );
        assert_eq!(
            "wiggle".parse::<TorqueMode>().unwrap_err().to_string(),
            "unknown torque mode: use one of stiffness, impedance, torque"
        );
        assert_eq!(TorqueLaw::Torque.mode(), TorqueMode::Torque);
        assert_eq!(TorqueLaw::Torque.name(), "torque");
    }

    /// Every law has k_d and a k_p; Python names are unique per law, scenario keys overall.
    #[test]
    fn the_gain_table_is_consistent() {
        for k in LawKind::ALL {
            let names: alloc::vec::Vec<&str> = k.gains().map(|g| g.python).collect();
            assert!(names.contains(&"k_p") && names.contains(&"k_d"), "{k}");
            for (i, a) in names.iter().enumerate() {
                assert!(!names[i + 1..].contains(a), "{k}: {a} twice");
            }
            assert_eq!(k.gain_by_python_name("k_d").unwrap().toml, "k_d_s");
        }
        for (i, a) in GAIN_NAMES.iter().enumerate() {
            assert!(GAIN_NAMES[i + 1..].iter().all(|b| b.toml != a.toml));
        }
        let kp = LawKind::JointSpace.gain_by_python_name("k_p").unwrap();
        assert_eq!(
            (kp.toml, kp.unit, kp.per_joint),
            ("k_p_rad_per_nm", "rad/(N·m)", true)
        );
        assert!(
            LawKind::TendonSpace
                .gain_by_toml_key("k_p_rad_per_nm")
                .is_none()
        );
    }
}
