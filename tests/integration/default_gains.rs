//! Gains from the hand file alone: the scenario runner (`Scenario::controller_config`),
//! `ClosedLoop::for_hand` and the hardware loop's path (`GainInputs::of_finger` +
//! `controller_config`, no plant model) give the same default controller for every finger of
//! every shipped hand, with conduit friction on and off, with a compliant (PD) drive, and
//! with per-finger overrides. Each is also checked against `sinew_control::default_config`
//! fed with the tendon attributes read here directly from the file. (The Python package's
//! path is tested in `crates/sinew-python/tests/test_default_gains.py`.)

use std::fmt::Write as _;

use sinew_control::{
    ControllerConfig, DriveStiffness, FingerDescription, LawKind, TensionLaw, default_config,
    defaults::POSITION_INTEGRATOR_LIMIT,
};
use sinew_core::{FixedVector, TensionBounds};
use sinew_scenario::scenario::Scenario;
use sinew_scenario::{ClosedLoop, GainInputs, LoopOptions, drive_stiffness};
use sinew_sim::{ActuatorParams, PlantOptions};
use sinew_urdf::{Finger, Hand};

use crate::urdf_hands::{hand_files, hands_dir};

const PERIOD: f64 = 1e-3;

/// The test hand with strong conduit friction (its integrator range depends on it), relative
/// to `hands/`.
const STIFF_CONDUITS: &str = "../tests/fixtures/stiff_conduits_2dof.urdf";

/// Every shipped hand that loads, with its path relative to `hands/`, and the test hand with
/// strong conduits.
fn shipped_hands() -> Vec<(String, Hand)> {
    let root = hands_dir();
    let mut hands: Vec<(String, Hand)> = hand_files()
        .into_iter()
        .filter_map(|p| {
            let rel = p.strip_prefix(&root).ok()?.to_string_lossy().into_owned();
            Hand::from_file(&p).ok().map(|h| (rel, h))
        })
        .collect();
    assert!(hands.len() >= 6, "only {} shipped hands load", hands.len());
    let stiff = Hand::from_file(root.join(STIFF_CONDUITS)).unwrap();
    hands.push((STIFF_CONDUITS.to_string(), stiff));
    hands
}

/// The default configuration of `finger` from its tendon attributes, read here from the file
/// with the documented defaults, through `sinew_control::default_config` directly.
fn direct(
    finger: &Finger,
    bounds: TensionBounds,
    drive: DriveStiffness,
    friction: bool,
    law: LawKind,
) -> ControllerConfig {
    let ks: Vec<f64> = finger
        .tendons()
        .iter()
        .map(|t| t.stiffness.unwrap_or(20_000.0))
        .collect();
    let ratio: Vec<f64> = finger
        .tendons()
        .iter()
        .map(|t| {
            let mu = t.conduit_friction.unwrap_or(0.10);
            let theta = t.wrap_angle.unwrap_or(std::f64::consts::FRAC_PI_2);
            (mu * theta).exp()
        })
        .collect();
    let workspace = match finger.routing() {
        Some(r) => sinew_control::workspace_maps(finger.map(), r, finger.joint_limits()),
        None => Vec::new(),
    };
    let description = FingerDescription {
        map: finger.map(),
        bounds,
        tendon_stiffness: &ks,
        conduit_ratio: &ratio,
        conduit_friction: friction,
        drive,
        period: PERIOD,
        workspace: &workspace,
    };
    default_config(&description, law).unwrap()
}

/// `ClosedLoop::for_hand`'s default configurations (before any override).
fn for_hand(hand: &Hand, plant: &PlantOptions, law: LawKind) -> Vec<ControllerConfig> {
    let mut seen = Vec::new();
    let options = LoopOptions {
        law,
        control_period: PERIOD,
        ..LoopOptions::default()
    };
    ClosedLoop::for_hand_with(hand, plant, &options, |_, config| {
        seen.push(config.clone());
        Ok(config)
    })
    .unwrap();
    seen
}

/// A scenario for every finger of the hand at `rel` (derived gains, stiffness mode, no
/// setpoints), with `plant` lines and `finger_extra` lines for the first finger, and one run
/// of `law` with conduit friction `friction`.
fn scenario(
    rel: &str,
    hand: &Hand,
    plant: &str,
    first: &str,
    law: LawKind,
    friction: bool,
) -> Scenario {
    let mut text = format!(
        "hand = {rel:?}\nduration_s = 0.1\ngain_defaults = \"derived\"\n[plant]\n{plant}\n"
    );
    for (i, f) in hand.fingers().iter().enumerate() {
        let extra = if i == 0 { first } else { "" };
        writeln!(
            text,
            "[[fingers]]\nname = {:?}\nmode = \"stiffness\"\n{extra}",
            f.name()
        )
        .unwrap();
    }
    writeln!(
        text,
        "[[runs]]\ncontroller = \"{law}\"\nconduit_friction = {friction}"
    )
    .unwrap();
    Scenario::from_str(&text, "gains.toml", &hands_dir(), "gains")
        .unwrap_or_else(|e| panic!("{rel}: {e}\n{text}"))
}

#[test]
fn all_paths_give_the_same_defaults_on_every_shipped_hand() {
    let pd = ActuatorParams {
        integral_rate: 0.0,
        ..ActuatorParams::default()
    };
    assert!(pd.static_stiffness().is_finite());
    let mut checked = 0;
    for (rel, hand) in shipped_hands() {
        for friction in [true, false] {
            for (drive, plant_line) in [
                (ActuatorParams::default(), ""),
                (pd, "actuator_integral_hz = 0.0"),
            ] {
                let law = if friction {
                    LawKind::JointSpace
                } else {
                    LawKind::TendonSpace
                };
                let plant = PlantOptions {
                    conduit_friction: friction,
                    drive,
                    ..PlantOptions::default()
                };
                let looped = for_hand(&hand, &plant, law);
                let s = scenario(&rel, &hand, plant_line, "", law, friction);
                for (i, f) in hand.fingers().iter().enumerate() {
                    let what = format!(
                        "{rel}, finger `{}`, friction {friction}, {plant_line:?}",
                        f.name()
                    );
                    let want = direct(f, f.bounds(), drive_stiffness(&drive), friction, law);
                    let hardware =
                        GainInputs::of_finger(f, drive_stiffness(&drive), PERIOD, friction)
                            .controller_config(f.map(), f.bounds(), law)
                            .unwrap();
                    assert_eq!(hardware, want, "hardware path: {what}");
                    assert_eq!(looped[i], want, "ClosedLoop::for_hand: {what}");
                    assert_eq!(s.controller_config(0, i), want, "scenario: {what}");
                    checked += 1;
                }
            }
        }
    }
    assert!(checked >= 4 * 10, "{checked} finger configurations checked");
}

/// Friction on and off and the drive really reach the gains (the agreement above is not
/// that of constants): on a hand with strong conduits the integrator range differs, and a
/// compliant drive lowers the tendon-space gain's stiffness.
#[test]
fn friction_and_drive_change_the_defaults() {
    let hand = Hand::from_file(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/stiff_conduits_2dof.urdf"),
    )
    .unwrap();
    let f = &hand.fingers()[0];
    let cfg = |friction: bool, drive: DriveStiffness| {
        GainInputs::of_finger(f, drive, PERIOD, friction)
            .controller_config(f.map(), f.bounds(), LawKind::TendonSpace)
            .unwrap()
    };
    let on = cfg(true, DriveStiffness::Integrating);
    let off = cfg(false, DriveStiffness::Integrating);
    assert!(on.position_integrator.unwrap().limit > POSITION_INTEGRATOR_LIMIT);
    assert_eq!(
        off.position_integrator.unwrap().limit,
        POSITION_INTEGRATOR_LIMIT
    );
    let soft = cfg(true, DriveStiffness::Static(20_000.0));
    let (TensionLaw::TendonSpace(a), TensionLaw::TendonSpace(b)) = (&on.law, &soft.law) else {
        panic!("not the tendon-space law");
    };
    assert!(
        b.k_p > a.k_p,
        "a softer plant gets a larger k_p: {} vs {}",
        b.k_p,
        a.k_p
    );
}

/// Per-finger overrides: the first finger's bounds and K overridden in a scenario (and the
/// same override through `for_hand_with`) change that finger only; its derived gains are
/// those of the overridden bounds.
#[test]
fn per_finger_overrides_agree() {
    for (rel, hand) in shipped_hands() {
        let f0 = &hand.fingers()[0];
        let bounds = TensionBounds::new(f0.bounds().f_min(), 1.25 * f0.bounds().f_max()).unwrap();
        let k = FixedVector::filled(0.5, f0.joints().len());
        let first = format!("f_max_n = {}\nstiffness_nm_per_rad = {k:?}", bounds.f_max());
        for friction in [true, false] {
            let law = LawKind::JointSpace;
            let s = scenario(&rel, &hand, "", &first, law, friction);
            let plant = PlantOptions {
                conduit_friction: friction,
                ..PlantOptions::default()
            };
            let drive = drive_stiffness(&plant.drive);
            let mut want = direct(f0, bounds, drive, friction, law);
            want.torque = sinew_control::TorqueLaw::Stiffness { stiffness: k };
            assert_eq!(
                s.controller_config(0, 0),
                want,
                "{rel}, friction {friction}"
            );
            // The same override through for_hand_with.
            let options = LoopOptions {
                law,
                control_period: PERIOD,
                ..LoopOptions::default()
            };
            let mut seen = Vec::new();
            let cl = ClosedLoop::for_hand_with(&hand, &plant, &options, |i, config| {
                let config = if i == 0 {
                    let mut c = GainInputs::of_finger(f0, drive, PERIOD, friction)
                        .controller_config(f0.map(), bounds, law)?;
                    c.torque = sinew_control::TorqueLaw::Stiffness { stiffness: k };
                    c
                } else {
                    config
                };
                seen.push(config.clone());
                Ok(config)
            })
            .unwrap();
            assert_eq!(seen[0], want, "{rel}");
            assert_eq!(
                cl.controller().finger(0).unwrap().distributor().bounds(),
                bounds
            );
            for (i, f) in hand.fingers().iter().enumerate().skip(1) {
                let other = direct(f, f.bounds(), drive, friction, law);
                assert_eq!(seen[i], other, "{rel}, finger `{}`", f.name());
                assert_eq!(
                    s.controller_config(0, i),
                    other,
                    "{rel}, finger `{}`",
                    f.name()
                );
            }
        }
    }
}
