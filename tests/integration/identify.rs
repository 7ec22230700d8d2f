//! Identification from logs (issue 22), shown on simulated hands whose truth is known: a
//! "true" copy of a hand file (radii perturbed by up to ±10 %, stiffness by up to ±30 %, gauge
//! offsets of up to 1 N, sensor noise on every channel) is run through the excitation scenario
//! of `sinew excite`; the log, identified against the nominal file, must give back R within
//! 1 % of the largest radius and the stiffness within 5 % with frictionless conduits (2 % and
//! 10 % with the file's conduit friction), and the observable part of the offsets within
//! 0.1 N.

use std::fmt::Write as _;
use std::path::PathBuf;

use sinew_control::HandController;
use sinew_identify::{
    Estimate, ExciteOptions, FitSet, Identification, IdentifyOptions, Log, LogColumns, TendonFit,
    excitation_scenario, identify, write_hand,
};
use sinew_scenario::scenario::Scenario;
use sinew_scenario::{ClosedLoop, ForHand};
use sinew_sim::{ChannelNoise, FingerStart, HandModel, HandSim, SensorParams, Sensors};
use sinew_urdf::Hand;

/// Sensor noise of the test plants (ASSUMPTION: a good bench hand): tension σ 0.05 N,
/// actuator position σ 1 µm, joint angle σ 0.2 mrad.
pub const NOISE: SensorParams = SensorParams {
    tension: ChannelNoise {
        std_dev: 0.05,
        bias: 0.0,
        quantum: 0.0,
    },
    actuator_position: ChannelNoise {
        std_dev: 1e-6,
        bias: 0.0,
        quantum: 0.0,
    },
    actuator_velocity: ChannelNoise {
        std_dev: 0.0,
        bias: 0.0,
        quantum: 0.0,
    },
    joint_position: ChannelNoise {
        std_dev: 2e-4,
        bias: 0.0,
        quantum: 0.0,
    },
    tension_gauge: None,
};

/// The true parameters of a perturbed finger.
#[derive(Debug, Clone)]
pub struct Truth {
    /// The true hand file.
    pub text: String,
    /// R, rows per joint.
    pub radii: Vec<Vec<f64>>,
    /// Stiffness per tendon, N/m.
    pub stiffness: Vec<f64>,
    /// Gauge offsets, N.
    pub offsets: Vec<f64>,
}

/// A deterministic stream of numbers in [−1, 1].
fn stream(seed: u64) -> impl FnMut() -> f64 {
    let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// The true copy of finger `finger` of the hand file `text`: every radius scaled by up to
/// ±10 %, every stiffness by up to ±30 %, gauge offsets of up to ±1 N (from `seed`).
pub fn perturb(text: &str, finger: &str, seed: u64) -> Truth {
    let hand = Hand::from_str(text, "nominal.urdf").expect("nominal hand");
    let f = hand.finger(finger).expect("finger");
    let (n, m) = (f.joints().len(), f.tendons().len());
    let mut u = stream(seed);
    // A guided finger's arms come from its sites (their fit is `identify_sites.rs`'s): only
    // its stiffness is perturbed here.
    let guided = f.posture_dependent();
    let radii: Vec<Vec<f64>> = (0..n)
        .map(|i| {
            (f.map().radii(i).iter())
                .map(|r| if guided { *r } else { r * (1.0 + 0.1 * u()) })
                .collect()
        })
        .collect();
    let stiffness: Vec<f64> = (f.tendons().iter())
        .map(|t| t.stiffness_or_default() * (1.0 + 0.3 * u()))
        .collect();
    let offsets: Vec<f64> = (0..m).map(|_| u()).collect();
    let est = |v: f64| Estimate {
        value: v,
        std_error: 0.0,
        file: v,
        determined: true,
    };
    let tendons = (f.tendons().iter().enumerate())
        .map(|(k, t)| TendonFit {
            name: t.name().to_string(),
            radii: (0..n)
                .map(|i| (radii[i][k] != 0.0 && !guided).then(|| est(radii[i][k])))
                .collect(),
            stiffness: est(stiffness[k]),
            friction: Estimate {
                determined: false,
                ..est(0.0)
            },
            wrap_angle: t.wrap_angle_or_default(),
            excursion_offset: est(0.0),
            residual_rms: 0.0,
            condition: 1.0,
        })
        .collect();
    let id = Identification {
        finger: finger.to_string(),
        joints: f.joints().to_vec(),
        fit: FitSet::all(),
        tension_gauge: Default::default(),
        tendons,
        offsets: None,
        condition: 1.0,
        undetermined: Vec::new(),
        warnings: Vec::new(),
        rows: 0,
        sites: None,
    };
    let text = write_hand(text, "nominal.urdf", &id).expect("the true hand writes");
    Truth {
        text,
        radii,
        stiffness,
        offsets,
    }
}

/// A file in the temporary directory unique to this process and `tag`.
fn temp_file(tag: &str, ext: &str) -> PathBuf {
    std::env::temp_dir().join(format!("sinew-identify-{}-{tag}.{ext}", std::process::id()))
}

/// Runs `scenario_text` (of finger `finger`, naming its hand as `hand.urdf`) on the plant of
/// the hand file `plant_text` with the controller of `controller_text`, sensors `sensors`
/// plus per-gauge `offsets`, conduit friction on or off; returns the log as the CSV of
/// `sinew simulate` (from what the controller read, one row per control tick: the raw
/// readings when `controller_text` has no `gauge_offset`s) and the closed loop's lowest and
/// highest TRUE tension at the gauges after 50 ms, and the fraction of ticks with one outside
/// [0.9 f_min, 1.1 f_max] after 50 ms.
#[allow(clippy::too_many_arguments)]
pub fn run_log(
    tag: &str,
    scenario_text: &str,
    finger: &str,
    plant_text: &str,
    controller_text: &str,
    sensors: SensorParams,
    offsets: &[f64],
    friction: bool,
) -> (String, [f64; 3]) {
    let hand_path = temp_file(tag, "urdf");
    std::fs::write(&hand_path, controller_text).expect("write the hand");
    let text = scenario_text.replace(
        "hand = \"hand.urdf\"",
        &format!("hand = {:?}", hand_path.display().to_string()),
    );
    let text = text.replace(
        "[[runs]]\n",
        &format!("[[runs]]\nconduit_friction = {friction}\n"),
    );
    let scenario = Scenario::from_str(&text, "excite.toml", &std::env::temp_dir(), "excite")
        .expect("the excitation scenario loads");
    let _ = std::fs::remove_file(&hand_path);
    let plant_hand = Hand::from_str(plant_text, "true.urdf").expect("true hand");
    let plant = sinew_scenario::run::plant_options(&scenario, 0);
    let model = HandModel::from_hand_fingers(&plant_hand, &[finger], &plant).expect("plant");
    let fs = &scenario.fingers()[0];
    let sim = HandSim::from_model(model, &[FingerStart::at(fs.initial_q.clone(), fs.bounds)])
        .expect("sim");
    let finger_file = scenario.hand().finger(finger).expect("finger");
    let sensors = Sensors::new(sensors.for_finger(finger_file.tension_gauge()), 7)
        .and_then(|s| s.with_tension_offsets(offsets))
        .expect("sensors");
    let config = scenario.controller_config(0, 0);
    let controller = HandController::from_fingers([(finger_file, &config)]).expect("controller");
    let mut cl = ClosedLoop::new(
        sim,
        vec![sensors],
        controller,
        1.0 / scenario.control_rate_hz(),
    )
    .expect("closed loop");
    let (n, m) = (fs.joints.len(), fs.tendons.len());
    let mut csv = String::from("t_s");
    for j in &fs.joints {
        let _ = write!(csv, ",q_{j}_rad");
    }
    for k in &fs.tendons {
        let _ = write!(csv, ",f_{k}_n,x_{k}_m");
    }
    csv.push('\n');
    let ticks = (scenario.duration_s() * scenario.control_rate_hz()).round() as usize;
    let (mut lo, mut hi, mut outside, mut counted) = (f64::INFINITY, 0.0f64, 0usize, 0usize);
    for tick in 0..ticks {
        let t = tick as f64 / scenario.control_rate_hz();
        sinew_scenario::run::apply_inputs(&scenario, 0, &mut cl, t).expect("inputs");
        // The true tensions at the gauges, of the step this tick reads.
        let out = cl.sim().fingers()[0].outputs();
        let truth = match cl.sensors()[0].gauge() {
            sinew_urdf::TensionGauge::Actuator => out.tension_actuator,
            sinew_urdf::TensionGauge::Finger => out.tension_finger,
        };
        cl.tick().expect("tick");
        let meas = &cl.measurements()[0];
        let _ = write!(csv, "{t}");
        for i in 0..n {
            let _ = write!(csv, ",{}", meas.q[i]);
        }
        for k in 0..m {
            let _ = write!(csv, ",{},{}", meas.f[k], meas.x[k]);
        }
        csv.push('\n');
        if t > 0.05 {
            counted += 1;
            let f = &truth[..m];
            let (a, b) = (fs.bounds.f_min(), fs.bounds.f_max());
            if f.iter().any(|&v| v < 0.9 * a || v > 1.1 * b) {
                outside += 1;
            }
            lo = f.iter().copied().fold(lo, f64::min);
            hi = f.iter().copied().fold(hi, f64::max);
        }
    }
    (csv, [lo, hi, outside as f64 / counted.max(1) as f64])
}

/// Identifies finger `finger` of the hand file `nominal` from a log of its true copy (seed
/// `seed`), with or without conduit friction; returns the truth and the identification.
pub fn recover(nominal: &str, finger: &str, seed: u64, friction: bool) -> (Truth, Identification) {
    let truth = perturb(nominal, finger, seed);
    let id = recover_truth(nominal, finger, &truth, seed, friction);
    (truth, id)
}

/// Identifies finger `finger` of the hand file `nominal` from a log of the plant `truth`.
pub fn recover_truth(
    nominal: &str,
    finger: &str,
    truth: &Truth,
    seed: u64,
    friction: bool,
) -> Identification {
    let hand = Hand::from_str(nominal, "nominal.urdf").expect("nominal");
    let scenario = excitation_scenario(&hand, finger, "hand.urdf", &ExciteOptions::default())
        .expect("scenario");
    let (csv, _) = run_log(
        &format!("{finger}-{seed}"),
        &scenario,
        finger,
        &truth.text,
        &truth.text,
        NOISE,
        &truth.offsets,
        friction,
    );
    let f = hand.finger(finger).expect("finger");
    let log = Log::from_csv(&csv, &LogColumns::of_finger(f)).expect("the log reads");
    identify(&hand, finger, &log, &IdentifyOptions::default()).expect("identifies")
}

/// (largest |ΔR| / max |R|, largest |Δk| / k, largest |Δo| of the observable part, N).
pub fn errors(truth: &Truth, id: &Identification) -> (f64, f64, f64) {
    let r = id.radii();
    let rmax = truth
        .radii
        .iter()
        .flatten()
        .fold(0.0f64, |a, v| a.max(v.abs()));
    let dr = (r.iter().flatten().zip(truth.radii.iter().flatten()))
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max)
        / rmax;
    let dk = (id.stiffness().iter().zip(&truth.stiffness))
        .map(|(a, b)| ((a - b) / b).abs())
        .fold(0.0, f64::max);
    let d_o = id.offsets.as_ref().map_or(f64::INFINITY, |of| {
        let est = of.observable_part(&id.offsets());
        let tru = of.observable_part(&truth.offsets);
        est.iter()
            .zip(&tru)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
    });
    (dr, dk, d_o)
}

fn shipped(path: &str) -> String {
    std::fs::read_to_string(format!("{}/../{path}", env!("CARGO_MANIFEST_DIR"))).expect(path)
}

#[test]
fn balanced_3dof_frictionless_recovers_radii_stiffness_offsets() {
    let (truth, id) = recover(
        &shipped("hands/examples/balanced_3dof.urdf"),
        "finger",
        1,
        false,
    );
    let (dr, dk, d_o) = errors(&truth, &id);
    eprintln!(
        "frictionless: dR {dr:.4} dk {dk:.4} do {d_o:.4} N; {:?} {:?}",
        id.undetermined, id.warnings
    );
    for t in &id.tendons {
        eprintln!(
            "  {} k {:.1} friction {:.4} rms {:.3e} cond {:.1}",
            t.name, t.stiffness.value, t.friction.value, t.residual_rms, t.condition
        );
    }
    assert!(dr < 0.01, "R off by {dr} of the largest radius");
    assert!(dk < 0.05, "stiffness off by {dk}");
    assert!(d_o < 0.1, "offsets off by {d_o} N");
}

#[test]
fn balanced_3dof_with_friction_recovers_radii_stiffness_offsets() {
    let (truth, id) = recover(
        &shipped("hands/examples/balanced_3dof.urdf"),
        "finger",
        2,
        true,
    );
    let (dr, dk, d_o) = errors(&truth, &id);
    eprintln!(
        "friction: dR {dr:.4} dk {dk:.4} do {d_o:.4} N; {:?} {:?}",
        id.undetermined, id.warnings
    );
    for t in &id.tendons {
        eprintln!(
            "  {} k {:.1} friction {:.4} rms {:.3e} cond {:.1}",
            t.name, t.stiffness.value, t.friction.value, t.residual_rms, t.condition
        );
    }
    assert!(dr < 0.02, "R off by {dr} of the largest radius");
    assert!(dk < 0.10, "stiffness off by {dk}");
    assert!(d_o < 0.1, "offsets off by {d_o} N");
}

/// Limits with the file's conduit friction: R within 2 % of the largest radius, stiffness
/// within 10 %, observable offsets within 0.1 N.
const FRICTION_LIMITS: (f64, f64, f64) = (0.02, 0.10, 0.1);

/// Every finger of the hand file at `path` recovered with the file's conduit friction (seed
/// per finger); a guided finger through the guide-site fit (its stiffness and, since its
/// sites are the file's, its arms; offsets are not fitted for it).
fn every_finger_of(path: &str) {
    let text = shipped(path);
    let hand = Hand::from_str(&text, path).expect("shipped hand");
    for (i, f) in hand.fingers().iter().enumerate() {
        let (truth, id) = recover(&text, f.name(), 10 + i as u64, true);
        let (mut dr, dk, d_o) = errors(&truth, &id);
        if f.posture_dependent() {
            // R at the reference posture of the written file (the fitted sites).
            let written = write_hand(&text, path, &id).expect("writes");
            let hand = Hand::from_str(&written, path).expect("loads");
            let map = hand.finger(f.name()).expect("finger").map().clone();
            let r: Vec<Vec<f64>> = (0..f.joints().len())
                .map(|i| map.radii(i).to_vec())
                .collect();
            let rmax = truth
                .radii
                .iter()
                .flatten()
                .fold(0.0f64, |a, v| a.max(v.abs()));
            dr = (r.iter().flatten().zip(truth.radii.iter().flatten()))
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
                / rmax;
        }
        eprintln!(
            "{path} {}: dR {:.3} % of max, dk {:.2} %, offsets {d_o:.3} N; undetermined {:?}",
            f.name(),
            100.0 * dr,
            100.0 * dk,
            id.undetermined
        );
        let (lr, lk, lo) = FRICTION_LIMITS;
        assert!(dr < lr, "{path} {}: R off by {dr}", f.name());
        assert!(dk < lk, "{path} {}: stiffness off by {dk}", f.name());
        if f.posture_dependent() {
            assert!(
                id.sites.is_some() && id.offsets.is_none(),
                "{path} {}",
                f.name()
            );
        } else {
            assert!(d_o < lo, "{path} {}: offsets off by {d_o} N", f.name());
        }
    }
}

#[test]
fn robonaut2_every_finger() {
    every_finger_of("hands/robonaut2/hand.urdf");
}

#[test]
fn grasp_every_finger() {
    every_finger_of("hands/grasp/hand.urdf");
}

#[test]
fn guided_3dof_through_the_site_fit() {
    every_finger_of("hands/examples/guided_3dof.urdf");
}

#[test]
fn examples_every_finger() {
    for p in [
        "hands/examples/gripper_3finger.urdf",
        "hands/examples/planar_2dof.urdf",
        "hands/examples/thumb_4dof.urdf",
    ] {
        every_finger_of(p);
    }
}

/// `text` with finger `finger`'s tendons' `gauge_offset`s set to `offsets` (N), through
/// `write_hand` (the rest of `id` dropped).
fn with_offsets(text: &str, id: &Identification, offsets: &[f64]) -> String {
    let mut of = id.offsets.clone().expect("offsets fitted");
    for (e, &o) in of.value.iter_mut().zip(offsets) {
        e.value = o;
    }
    let only = Identification {
        offsets: Some(of),
        sites: None,
        tendons: (id.tendons.iter())
            .map(|t| TendonFit {
                radii: t.radii.iter().map(|_| None).collect(),
                stiffness: Estimate {
                    determined: false,
                    ..t.stiffness
                },
                friction: Estimate {
                    determined: false,
                    ..t.friction
                },
                ..t.clone()
            })
            .collect(),
        ..id.clone()
    };
    write_hand(text, "nominal.urdf", &only).expect("writes")
}

/// The closed loop on the true plant (R2's index finger, perturbed, with gauge offsets and
/// noise) meets the tension targets of "Any hand, end to end" (after 50 ms: every true
/// tension at the gauges within [0.9 f_min, 1.1 f_max] on ≥ 99 % of ticks, none below
/// 0.5 f_min) when its controller is built from the identified file (its `gauge_offset`s
/// included); the same with the identified file without its offsets, with the file's
/// offsets set to the truth and with the nominal file is reported.
///
/// The written offsets are the observable estimate: they differ from the truth by c u along
/// the unobservable combination u (internal tension at rest), so the loop then holds the
/// true tensions c u below what it aims at. On a second plant whose offsets have no part
/// along u (the observable part of the first's), the identified offsets must bring the
/// lowest tension to within 0.15 N of the truth-offset run (the offsets are identified to
/// 0.1 N), and closer to it than without
/// them.
#[test]
fn closed_loop_on_the_true_plant_with_the_identified_file() {
    let nominal = shipped("hands/robonaut2/hand.urdf");
    let hand = Hand::from_str(&nominal, "nominal.urdf").expect("nominal");
    let bounds = hand.finger("index").expect("index").bounds();
    let scenario = excitation_scenario(&hand, "index", "hand.urdf", &ExciteOptions::default())
        .expect("scenario");
    let line = |name: &str, f: &[f64; 3]| {
        format!(
            "{name}: lowest {:.3} N, highest {:.3} N, {:.3} % of ticks outside",
            f[0],
            f[1],
            100.0 * f[2]
        )
    };
    let (truth, id) = recover(&nominal, "index", 3, true);
    let of = id.offsets.as_ref().expect("offsets fitted");
    let observable = of.observable_part(&truth.offsets);
    let along: Vec<f64> = (truth.offsets.iter().zip(&observable))
        .map(|(a, b)| a - b)
        .collect();
    let second = Truth {
        offsets: observable.clone(),
        ..truth.clone()
    };
    let id2 = recover_truth(&nominal, "index", &second, 3, true);
    for (name, truth, id) in [("plant 1", &truth, &id), ("plant 2", &second, &id2)] {
        let figures = |tag: &str, controller: &str| {
            run_log(
                &format!("{tag}-{}", &name[6..]),
                &scenario,
                "index",
                &truth.text,
                controller,
                NOISE,
                &truth.offsets,
                true,
            )
            .1
        };
        let identified = write_hand(&nominal, "nominal.urdf", id).expect("writes");
        // The identified file without its gauge offsets (as written before they were).
        let without_offsets = write_hand(
            &nominal,
            "nominal.urdf",
            &Identification {
                offsets: None,
                ..id.clone()
            },
        )
        .expect("writes");
        assert!(identified.contains("gauge_offset=") && !without_offsets.contains("gauge_offset="));
        let true_offsets = with_offsets(&identified, id, &truth.offsets);
        let with_identified = figures("cl-identified", &identified);
        let with_no_offsets = figures("cl-no-offsets", &without_offsets);
        let with_true = figures("cl-true-offsets", &true_offsets);
        let with_nominal = figures("cl-nominal", &nominal);
        eprintln!(
            "R2 index, {name} (true tensions at the gauges; gauge offsets {:.3?} N, identified {:.3?} N, f_min {} N): {}; {}; {}; {}",
            truth.offsets,
            id.offsets(),
            bounds.f_min(),
            line("identified file", &with_identified),
            line("identified without its offsets", &with_no_offsets),
            line("identified with the true offsets", &with_true),
            line("nominal file", &with_nominal),
        );
        assert!(with_identified[2] <= 0.01, "{name}: {with_identified:?}");
        assert!(
            with_identified[0] >= 0.5 * bounds.f_min(),
            "{name}: {with_identified:?}"
        );
        assert!(with_true[2] <= 0.01, "{name}: {with_true:?}");
        if name == "plant 2" {
            let gap = (with_identified[0] - with_true[0]).abs();
            let gap_without = (with_no_offsets[0] - with_true[0]).abs();
            assert!(
                gap < 0.15 && gap < gap_without,
                "{name}: lowest {:.3} N with the identified offsets, {:.3} N without, {:.3} N with the truth",
                with_identified[0],
                with_no_offsets[0],
                with_true[0]
            );
        }
    }
    eprintln!(
        "plant 1's offsets along the unobservable combination: {:.3?} N",
        along
    );
}

/// Without the friction term the same log gives biased radii and stiffness (the issue's
/// measurement: 1–4 % and 22–36 % on a 3-finger hand); with it they come back. Shown on
/// R2's index finger (μΘ = 0.31) with its gauges moved to the actuator side.
#[test]
fn the_friction_term_removes_the_bias() {
    let nominal = shipped("hands/robonaut2/hand.urdf")
        .replace("tension_gauge=\"finger\"", "tension_gauge=\"actuator\"");
    let (truth, with) = recover(&nominal, "index", 4, true);
    let hand = Hand::from_str(&nominal, "nominal.urdf").expect("nominal");
    let scenario = excitation_scenario(&hand, "index", "hand.urdf", &ExciteOptions::default())
        .expect("scenario");
    let (csv, _) = run_log(
        "bias",
        &scenario,
        "index",
        &truth.text,
        &truth.text,
        NOISE,
        &truth.offsets,
        true,
    );
    let f = hand.finger("index").expect("index");
    let log = Log::from_csv(&csv, &LogColumns::of_finger(f)).expect("log");
    let plain = IdentifyOptions {
        fit: "radii,stiffness,offsets".parse().expect("fit"),
        conduit_friction: false,
        ..IdentifyOptions::default()
    };
    let without = identify(&hand, "index", &log, &plain).expect("identifies");
    let (dr1, dk1, _) = errors(&truth, &with);
    let (dr0, dk0, _) = errors(&truth, &without);
    eprintln!(
        "R2 index, gauges on the actuator side: without friction dR {:.2} % dk {:.1} %; with dR {:.3} % dk {:.2} %",
        100.0 * dr0,
        100.0 * dk0,
        100.0 * dr1,
        100.0 * dk1
    );
    assert!(dk0 > 0.10, "the plain fit should be biased: {dk0}");
    assert!(dr1 < 0.02 && dk1 < 0.10, "{dr1} {dk1}");
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig {
        cases: crate::support::cases(3),
        ..proptest::prelude::ProptestConfig::default()
    })]
    /// Generated fingers (`closed_loop_hands`' generator: n = 1..5, random radii, links and
    /// bounds), frictionless conduits: R within 1 % of the largest radius, stiffness within
    /// 5 %, observable offsets within 0.1 N (or named as not observable when no row of the
    /// log is quasi-static).
    #[test]
    fn generated_fingers_are_recovered(spec in crate::closed_loop_hands::finger(), seed in 0u64..1000) {
        let Some(text) = spec.urdf() else {
            return Err(proptest::test_runner::TestCaseError::reject("not a designer's finger"));
        };
        let (truth, id) = recover(&text, "finger", seed, false);
        let (dr, dk, d_o) = errors(&truth, &id);
        proptest::prop_assert!(dr < 0.01, "R off by {}", dr);
        proptest::prop_assert!(dk < 0.05, "stiffness off by {}", dk);
        // Where the log has no quasi-static rows (every joint still at once), the offsets are
        // not observable from it: then it must say so rather than give numbers.
        let unobserved = id.undetermined.iter().any(|u| u.starts_with("offsets (no quasi-static"));
        proptest::prop_assert!(d_o < 0.1 || unobserved, "offsets off by {} N", d_o);
        if unobserved {
            proptest::prop_assert!(id.offsets().iter().all(|&o| o == 0.0));
        }
    }
}

/// The residual series: with the identified parameters their RMS is each tendon's reported
/// residual RMS (to the last pass's offset update) and far below the nominal file's, whose
/// radii and stiffness are off; a guided finger gets the typed error.
#[test]
fn residual_series_before_and_after() {
    let nominal = shipped("hands/examples/balanced_3dof.urdf");
    let truth = perturb(&nominal, "finger", 3);
    let hand = Hand::from_str(&nominal, "nominal.urdf").expect("nominal");
    let scenario = excitation_scenario(&hand, "finger", "hand.urdf", &ExciteOptions::default())
        .expect("scenario");
    let (csv, _) = run_log(
        "residuals",
        &scenario,
        "finger",
        &truth.text,
        &truth.text,
        NOISE,
        &truth.offsets,
        true,
    );
    let f = hand.finger("finger").expect("finger");
    let log = Log::from_csv(&csv, &LogColumns::of_finger(f)).expect("the log reads");
    let options = IdentifyOptions::default();
    let id = identify(&hand, "finger", &log, &options).expect("identifies");
    let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
    let after = sinew_identify::excursion_residuals(&hand, "finger", &log, &options, Some(&id))
        .expect("after");
    let before =
        sinew_identify::excursion_residuals(&hand, "finger", &log, &options, None).expect("before");
    assert_eq!(after.len(), 4);
    for (k, t) in id.tendons.iter().enumerate() {
        assert_eq!(after[k].len(), log.len());
        let (a, b) = (rms(&after[k]), rms(&before[k]));
        eprintln!(
            "{}: residual RMS before {b:.3e} m, after {a:.3e} m (fit {:.3e})",
            t.name, t.residual_rms
        );
        assert!(
            (a / t.residual_rms - 1.0).abs() < 0.2,
            "{a} vs {}",
            t.residual_rms
        );
        assert!(b > 5.0 * a, "before {b}, after {a}");
    }
    let guided = shipped("hands/examples/guided_3dof.urdf");
    let g = Hand::from_str(&guided, "guided.urdf").expect("guided");
    let gf = &g.fingers()[0];
    let cols = LogColumns::of_finger(gf);
    let rows = 60;
    let mut text = String::from("t_s");
    for c in cols.q.iter().chain(&cols.f).chain(&cols.x) {
        text += &format!(",{c}");
    }
    text.push('\n');
    for r in 0..rows {
        text += &format!("{}", r as f64 * 1e-3);
        for _ in 0..(cols.q.len() + cols.f.len() + cols.x.len()) {
            text += ",0";
        }
        text.push('\n');
    }
    let glog = Log::from_csv(&text, &cols).expect("log");
    assert!(matches!(
        sinew_identify::excursion_residuals(&g, gf.name(), &glog, &options, None),
        Err(sinew_identify::IdentifyError::GuidedResiduals { .. })
    ));
}

/// `write_hand` writes the fitted gauge offsets (`gauge_offset`, inserted where the file
/// lacks it, replaced where it has it), the file re-parses with them, and no line but the
/// tendons' changes; offsets fitted from no rows are not written.
#[test]
fn write_hand_round_trips_the_gauge_offsets() {
    let nominal = shipped("hands/examples/balanced_3dof.urdf");
    let (truth, id) = recover(&nominal, "finger", 1, false);
    let written = write_hand(&nominal, "nominal.urdf", &id).expect("writes");
    let hand = Hand::from_str(&written, "written.urdf").expect("re-parses");
    let f = hand.finger("finger").expect("finger");
    let read: Vec<f64> = f
        .tendons()
        .iter()
        .map(|t| t.gauge_offset_or_default())
        .collect();
    for (r, e) in read.iter().zip(id.offsets()) {
        assert!(
            (r - e).abs() <= 1e-6 * (1.0 + e.abs()),
            "{read:?} vs {:?}",
            id.offsets()
        );
    }
    assert!(f.tendons().iter().all(|t| t.gauge_offset.is_some()));
    // The observable part of the truth, to the identification's 0.1 N.
    let of = id.offsets.as_ref().expect("fitted");
    let tru = of.observable_part(&truth.offsets);
    for (r, t) in of.observable_part(&read).iter().zip(&tru) {
        assert!(
            (r - t).abs() < 0.1,
            "{read:?} vs the truth's observable part {tru:?}"
        );
    }
    // Only tendon and route lines change.
    let (a, b): (Vec<&str>, Vec<&str>) = (nominal.lines().collect(), written.lines().collect());
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        assert!(
            x == y || x.contains("<sinew:tendon") || x.contains("<sinew:route"),
            "{x}\n{y}"
        );
    }
    // Written again over a file that has the attribute: replaced, not repeated.
    let mut again = id.clone();
    if let Some(o) = again.offsets.as_mut() {
        for e in &mut o.value {
            e.value += 0.5;
        }
    }
    let rewritten = write_hand(&written, "written.urdf", &again).expect("writes again");
    assert_eq!(
        rewritten.matches("gauge_offset=").count(),
        f.tendons().len()
    );
    let hand = Hand::from_str(&rewritten, "rewritten.urdf").expect("re-parses");
    for (t, e) in hand
        .finger("finger")
        .unwrap()
        .tendons()
        .iter()
        .zip(id.offsets())
    {
        assert!((t.gauge_offset_or_default() - e - 0.5).abs() < 1e-6);
    }
    // Offsets not fitted (no quasi-static rows): the file's kept.
    let mut none = id.clone();
    if let Some(o) = none.offsets.as_mut() {
        o.rows = 0;
    }
    let kept = write_hand(&written, "written.urdf", &none).expect("writes");
    let hand = Hand::from_str(&kept, "kept.urdf").expect("re-parses");
    let kept_read: Vec<f64> = (hand.finger("finger").unwrap().tendons().iter())
        .map(|t| t.gauge_offset_or_default())
        .collect();
    assert_eq!(kept_read, read);
}

/// Identifying again from a log of the corrected hand (its file's `gauge_offset`s taken out
/// by the loop) refines the offsets instead of replacing them by what is left over: the
/// second file's offsets are the first's plus a small change, and both are within 0.1 N of
/// the truth on the observable part.
#[test]
fn identifying_again_through_the_files_offsets_keeps_them() {
    let nominal = shipped("hands/examples/balanced_3dof.urdf");
    let (truth, first) = recover(&nominal, "finger", 5, true);
    let text1 = write_hand(&nominal, "nominal.urdf", &first).expect("first file");
    let hand1 = Hand::from_str(&text1, "first.urdf").expect("first file loads");
    let scenario = excitation_scenario(&hand1, "finger", "hand.urdf", &ExciteOptions::default())
        .expect("scenario");
    let (csv, _) = run_log(
        "again",
        &scenario,
        "finger",
        &truth.text,
        &text1,
        NOISE,
        &truth.offsets,
        true,
    );
    let f = hand1.finger("finger").expect("finger");
    let log = Log::from_csv(&csv, &LogColumns::of_finger(f)).expect("the log reads");
    let second = identify(&hand1, "finger", &log, &IdentifyOptions::default()).expect("again");
    let (o1, o2) = (first.offsets(), second.offsets());
    let of = second.offsets.as_ref().expect("offsets fitted");
    for (k, e) in of.value.iter().enumerate() {
        assert!(
            (e.file - o1[k]).abs() < 1e-6,
            "the file's offset is the first fit's"
        );
    }
    let (p1, p2, pt) = (
        of.observable_part(&o1),
        of.observable_part(&o2),
        of.observable_part(&truth.offsets),
    );
    let worst = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    };
    eprintln!(
        "first {o1:?}, second {o2:?}; observable error first {:.4} N, second {:.4} N; change {:.4} N",
        worst(&p1, &pt),
        worst(&p2, &pt),
        worst(&p1, &p2)
    );
    assert!(
        worst(&p2, &pt) < 0.1,
        "the second fit's offsets left the truth"
    );
    assert!(
        worst(&p1, &p2) < 0.1,
        "the second fit replaced the first's offsets"
    );
}

/// The excitation varies the internal tension on a pulley finger (f_min steps between the
/// file's f_min and 2 and 1.5 times it, each accepted by eq. 9 at load), not on a guided one.
#[test]
fn the_excitation_steps_the_internal_tension() {
    for (path, finger, expect) in [
        ("hands/examples/balanced_3dof.urdf", "finger", true),
        ("hands/robonaut2/hand.urdf", "index", true),
        ("hands/examples/guided_3dof.urdf", "finger", false),
    ] {
        let text = shipped(path);
        let hand = Hand::from_str(&text, path).expect("hand");
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("..")
            .join(path)
            .parent()
            .expect("folder")
            .to_path_buf();
        let name = std::path::Path::new(path)
            .file_name()
            .unwrap()
            .to_str()
            .unwrap();
        let toml =
            excitation_scenario(&hand, finger, name, &ExciteOptions::default()).expect("scenario");
        let s = Scenario::from_str(&toml, "excite.toml", &dir, "excite").expect("loads");
        let fs = &s.fingers()[0];
        assert_eq!(!fs.f_min_steps.is_empty(), expect, "{path}");
        let f_min = fs.bounds.f_min();
        for &(t, f) in &fs.f_min_steps {
            assert!(t > 0.0 && t < s.duration_s());
            assert!(
                [1.0, 1.5, 2.0]
                    .iter()
                    .any(|c| (f - c * f_min).abs() < 1e-6 * f_min)
            );
        }
        if expect {
            let distinct: std::collections::BTreeSet<u64> =
                fs.f_min_steps.iter().map(|&(_, f)| f.to_bits()).collect();
            assert!(
                distinct.len() >= 2,
                "{path}: the tension takes several levels"
            );
        }
    }
}
