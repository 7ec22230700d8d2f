//! A finger's complete default controller from what its hand file says: the one derivation
//! ([`default_config`], [`derive_defaults`]) the scenario runner, `ClosedLoop::for_hand`,
//! the hardware loop and the Python package all call. It needs no physics model: the tendon
//! map, the bounds, each tendon's stiffness and conduit ratio (the file's attributes or their
//! documented defaults), the control period and a small description of the drive
//! ([`DriveStiffness`]).

use sinew_core::{MAX_TENDONS, TendonMap, TensionBounds};

use crate::{ControlError, ControllerConfig, DefaultGains, LawKind, PlantInfo, TorqueLaw};

/// How stiff the drive behind each tendon is against a constant load, as the derived gains
/// see it. The controller sees each tendon in series with it ([`series_stiffness`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum DriveStiffness {
    /// A position loop with integral action: no static compliance (infinitely stiff). The
    /// default drive of the simulator is one.
    #[default]
    Integrating,
    /// A drive with a finite static stiffness, N/m (> 0; a PD position loop: its k_p).
    Static(f64),
}

impl DriveStiffness {
    /// From a static stiffness in N/m: [`Integrating`](Self::Integrating) for an infinite one
    /// (as `ActuatorParams::static_stiffness` reports a drive with integral action), else
    /// [`Static`](Self::Static).
    pub fn from_stiffness(stiffness: f64) -> Self {
        if stiffness == f64::INFINITY {
            DriveStiffness::Integrating
        } else {
            DriveStiffness::Static(stiffness)
        }
    }

    /// The static stiffness, N/m (infinite for an integrating drive).
    pub fn stiffness(self) -> f64 {
        match self {
            DriveStiffness::Integrating => f64::INFINITY,
            DriveStiffness::Static(k) => k,
        }
    }
}

/// A tendon of stiffness `tendon` (N/m) in series with `drive`, N/m: 1 / (1/k_t + 1/k_a),
/// with 1/k_a = 0 for an integrating drive. The one place this formula is written.
pub fn series_stiffness(tendon: f64, drive: DriveStiffness) -> f64 {
    1.0 / (1.0 / tendon + 1.0 / drive.stiffness())
}

/// Everything a finger's default controller is derived from. All of it is in the hand file
/// (with the documented defaults where an attribute is absent) but the drive and the period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FingerDescription<'a> {
    /// The finger's tendon map (for a guided finger, at its reference posture).
    pub map: &'a TendonMap,
    /// Its tension bounds, N.
    pub bounds: TensionBounds,
    /// Each tendon's own axial stiffness, N/m (the file's `stiffness`, else the default; one
    /// per tendon). The drive is put in series here, not by the caller.
    pub tendon_stiffness: &'a [f64],
    /// Each tendon's conduit's largest tension ratio e^{μ_s Θ} (≥ 1; one per tendon, or
    /// empty for none). Ignored when [`conduit_friction`](Self::conduit_friction) is off.
    pub conduit_ratio: &'a [f64],
    /// Whether the conduits have friction. Off, the ratios are taken as 1 (the position
    /// integrator keeps its floor range): the one place friction on/off enters the gains.
    pub conduit_friction: bool,
    /// The drive behind every tendon.
    pub drive: DriveStiffness,
    /// Control period Δt, s.
    pub period: f64,
    /// For a finger with guide sites, its tendon maps at the sampled postures
    /// ([`crate::workspace_maps`]); the gains are sized over `map` and these
    /// ([`DefaultGains::derive_over`]). Empty for a finger with constant arms.
    pub workspace: &'a [TendonMap],
}

/// The derived default gains of the finger `finger` (`docs/controllers.md`, "Default gains
/// for any finger"): [`DefaultGains::derive`], or [`DefaultGains::derive_over`] its
/// workspace, with each tendon in series with the drive and the conduit ratios dropped when
/// friction is off.
///
/// # Errors
/// [`ControlError`] as [`DefaultGains::derive`]: bounds violating eq. 9, a wrong count or a
/// bad value of the tendon attributes, a bad period.
pub fn derive_defaults(finger: &FingerDescription<'_>) -> Result<DefaultGains, ControlError> {
    let m = finger.tendon_stiffness.len();
    if m > MAX_TENDONS {
        return Err(ControlError::WrongGainCount {
            gain: "tendon_stiffness",
            len: m,
            expected: finger.map.tendons(),
        });
    }
    let mut ks = [0.0; MAX_TENDONS];
    for (k, &t) in ks.iter_mut().zip(finger.tendon_stiffness) {
        *k = series_stiffness(t, finger.drive);
    }
    let plant = PlantInfo {
        tendon_stiffness: &ks[..m],
        period: finger.period,
        conduit_ratio: if finger.conduit_friction {
            finger.conduit_ratio
        } else {
            &[]
        },
    };
    DefaultGains::derive_over_parts(finger.map, finger.workspace, finger.bounds, &plant)
}

/// The complete default configuration of the finger `finger`'s controller with tension law
/// `law`: stiffness mode (eq. 13) with the derived K and position integrator, the law with
/// the derived gains ([`DefaultGains::law`]), the finger's bounds, the exact distribution,
/// the taut guard on, at `finger.period`. The one function every default controller comes
/// from.
///
/// ```
/// use sinew_control::{DriveStiffness, FingerDescription, LawKind, default_config};
/// use sinew_core::{fixtures::r2_index, TensionBounds};
///
/// let map = r2_index();
/// let finger = FingerDescription {
///     map: &map,
///     bounds: TensionBounds::new(8.9, 178.0)?,
///     tendon_stiffness: &[20_000.0; 4], // N/m, per tendon
///     conduit_ratio: &[1.17; 4],        // e^{μ_s Θ}, per tendon
///     conduit_friction: true,
///     drive: DriveStiffness::Integrating,
///     period: 1e-3,
///     workspace: &[],
/// };
/// let config = default_config(&finger, LawKind::JointSpace)?;
/// assert_eq!(config.law.kind(), LawKind::JointSpace);
/// assert!(config.position_integrator.is_some());
/// # Ok::<(), Box<dyn core::error::Error>>(())
/// ```
///
/// # Errors
/// As [`derive_defaults`].
pub fn default_config(
    finger: &FingerDescription<'_>,
    law: LawKind,
) -> Result<ControllerConfig, ControlError> {
    Ok(config_from(&derive_defaults(finger)?, finger, law))
}

/// [`default_config`] from the finger's derived gains `gains` ([`derive_defaults`] of the
/// same `finger`), for a caller that also needs them.
pub fn config_from(
    gains: &DefaultGains,
    finger: &FingerDescription<'_>,
    law: LawKind,
) -> ControllerConfig {
    let torque = TorqueLaw::Stiffness {
        stiffness: sinew_core::FixedVector::from_slice(gains.stiffness()),
    };
    ControllerConfig::new(torque, gains.law(law), finger.bounds)
        .with_period(finger.period)
        .with_position_integrator(Some(gains.position_integrator()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use sinew_core::fixtures::r2_index;

    fn finger<'a>(map: &'a TendonMap, ks: &'a [f64], ratio: &'a [f64]) -> FingerDescription<'a> {
        FingerDescription {
            map,
            bounds: TensionBounds::new(8.9, 178.0).unwrap(),
            tendon_stiffness: ks,
            conduit_ratio: ratio,
            conduit_friction: true,
            drive: DriveStiffness::Integrating,
            period: 1e-3,
            workspace: &[],
        }
    }

    #[test]
    fn series_stiffness_is_the_series_of_two_springs() {
        let k = series_stiffness(20_000.0, DriveStiffness::Integrating);
        assert!((k - 20_000.0).abs() < 1e-9, "{k}");
        let k = series_stiffness(20_000.0, DriveStiffness::Static(60_000.0));
        assert!((k - 15_000.0).abs() < 1e-9, "{k}");
        assert_eq!(
            DriveStiffness::from_stiffness(f64::INFINITY),
            DriveStiffness::Integrating
        );
        assert_eq!(
            DriveStiffness::from_stiffness(5.0).stiffness(),
            DriveStiffness::Static(5.0).stiffness()
        );
    }

    /// The drive enters the gains as the series stiffness; friction off is ratio 1.
    #[test]
    fn drive_and_friction_enter_where_documented() {
        let map = r2_index();
        let ratio = [30.0; 4];
        let stiff = finger(&map, &[20_000.0; 4], &ratio);
        let soft = FingerDescription {
            drive: DriveStiffness::Static(20_000.0),
            ..stiff
        };
        let halved = finger(&map, &[10_000.0; 4], &ratio);
        let a = derive_defaults(&soft).unwrap();
        let b = derive_defaults(&halved).unwrap();
        assert_eq!(a, b);
        assert_ne!(a, derive_defaults(&stiff).unwrap());
        // A big ratio widens the position integrator; friction off takes it back.
        let with = derive_defaults(&stiff).unwrap().position_integrator();
        let off = FingerDescription {
            conduit_friction: false,
            ..stiff
        };
        let without = derive_defaults(&off).unwrap().position_integrator();
        assert!(with.limit > without.limit, "{with:?} vs {without:?}");
        let ones = finger(&map, &[20_000.0; 4], &[1.0; 4]);
        assert_eq!(
            derive_defaults(&ones).unwrap().position_integrator(),
            without
        );
        // The config carries the derivation.
        let c = default_config(&stiff, LawKind::TendonSpace).unwrap();
        assert_eq!(c.position_integrator, Some(with));
        assert_eq!(
            c.law,
            derive_defaults(&stiff).unwrap().law(LawKind::TendonSpace)
        );
        assert_eq!(c.period, 1e-3);
    }

    #[test]
    fn a_wrong_tendon_count_is_refused() {
        let map = r2_index();
        let f = finger(&map, &[20_000.0; 3], &[]);
        assert!(matches!(
            default_config(&f, LawKind::JointSpace),
            Err(ControlError::WrongGainCount { expected: 4, .. })
        ));
        let many = [20_000.0; MAX_TENDONS + 1];
        let f = finger(&map, &many, &[]);
        assert!(derive_defaults(&f).is_err());
    }
}
