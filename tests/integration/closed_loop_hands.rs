//! Tendons stay taut in closed loop for any valid hand, with defaults only: random
//! controllable fingers written as hand files (n = 1..5, random radii and links, bounds
//! satisfying eq. 9), each stepped under the default joint-space and tendon-space
//! controllers. Also every hand shipped in `hands/`.
//!
//! Targets (issue "Any hand, end to end"): after the first 50 ms every sensed tension within
//! [0.9 f_min, 1.1 f_max] on ≥ 99 % of control ticks; none below 0.5 f_min ever; all finite.
//! The shipped hands and a fixed sample of generated fingers are held to all of them.

use std::fmt::Write as _;

use proptest::prelude::*;
use sinew_control::{LawKind, PositionIntegrator};
use sinew_core::FixedVector;
use sinew_scenario::metrics::TensionFigures;
use sinew_scenario::{ClosedLoop, LoopOptions};
use sinew_sim::PlantOptions;
use sinew_urdf::Hand;

use crate::support::cases;

/// Largest condition number of R among the generated fingers (R2's index finger: 2.8).
const MAX_CONDITION: f64 = 5.0;
/// Largest eq. 9 factor max a / min a among them (R2's index finger: 1.88).
const MAX_IMBALANCE: f64 = 2.0;

/// Largest eq. 9 factor over the joint box of the generated guided fingers (the shipped
/// guided finger: 3.7).
const GUIDED_MAX_IMBALANCE: f64 = 4.0;
/// Largest cond(R) over the joint box of the generated guided fingers (shipped: 4.6).
const GUIDED_MAX_CONDITION: f64 = 8.0;

/// Smallest f_max of the generated fingers, N (R2's index finger: 178 N).
const MIN_F_MAX: f64 = 60.0;

/// A generated finger: link lengths and masses, R (rows per joint), bounds.
#[derive(Debug, Clone)]
pub(crate) struct FingerFile {
    lengths: Vec<f64>,
    masses: Vec<f64>,
    radii: Vec<Vec<f64>>,
    f_min: f64,
    f_max_factor: f64,
}

impl FingerFile {
    /// The hand file (one finger called `finger`, joints `j0 … j{n-1}` about y, limits
    /// [−0.5, 1.5] rad), or `None` if R is not tendon-controllable or is not a finger a
    /// designer would build: condition number of R above [`MAX_CONDITION`] or eq. 9 factor
    /// max a / min a above [`MAX_IMBALANCE`].
    pub(crate) fn urdf(&self) -> Option<String> {
        let n = self.lengths.len();
        let map = sinew_core::TendonMap::new(&self.radii, None).ok()?;
        let report = map.report();
        if report.condition_number > MAX_CONDITION || map.imbalance() > MAX_IMBALANCE {
            return None;
        }
        // At least MIN_F_MAX, so that the tendons can hold the links against gravity with a
        // wide margin (a finger that cannot lift itself is no test of the tension loop).
        let f_max = (map.required_f_max(self.f_min) * self.f_max_factor).max(MIN_F_MAX);
        let mut s = crate::support::chain_urdf(
            "gen",
            &self.lengths,
            &self.masses,
            "0 1 0",
            &vec![[-0.5, 1.5]; n],
        );
        let joints: Vec<String> = (0..n).map(|i| format!("j{i}")).collect();
        let _ = writeln!(
            s,
            "<sinew:finger name=\"finger\" joints=\"{}\">\n<sinew:tension min=\"{}\" max=\"{f_max}\"/>",
            joints.join(" "),
            self.f_min
        );
        for k in 0..=n {
            let _ = writeln!(s, "<sinew:tendon name=\"t{k}\">");
            for (i, row) in self.radii.iter().enumerate() {
                if row[k] != 0.0 {
                    let _ = writeln!(s, "<sinew:route joint=\"j{i}\" radius=\"{}\"/>", row[k]);
                }
            }
            s.push_str("</sinew:tendon>\n");
        }
        s.push_str("</sinew:finger>\n</robot>\n");
        Some(s)
    }
}

/// Random fingers: a positive null vector ν, rows of R orthogonal to it with entries of a
/// few millimetres (rounded to 0.1 mm, like a drawing), links of 2–5 cm and 5–30 g.
pub(crate) fn finger() -> impl Strategy<Value = FingerFile> {
    (1usize..=5).prop_flat_map(|n| {
        (
            prop::collection::vec(0.6f64..1.6, n + 1),
            prop::collection::vec(prop::collection::vec(-1.0f64..1.0, n + 1), n),
            prop::collection::vec(0.02f64..0.05, n),
            prop::collection::vec(0.005f64..0.03, n),
            5.0f64..20.0,
            2.0f64..6.0,
        )
            .prop_map(|(null, rows, lengths, masses, f_min, f_max_factor)| {
                let nn: f64 = null.iter().map(|v| v * v).sum();
                let radii = rows
                    .iter()
                    .map(|v| {
                        let d: f64 = v.iter().zip(&null).map(|(a, b)| a * b).sum::<f64>() / nn;
                        let r: Vec<f64> = v.iter().zip(&null).map(|(a, b)| a - d * b).collect();
                        let scale = 0.012 / r.iter().map(|x| x.abs()).fold(1e-9, f64::max);
                        r.iter().map(|x| (x * scale * 1e4).round() / 1e4).collect()
                    })
                    .collect();
                FingerFile {
                    lengths,
                    masses,
                    radii,
                    f_min,
                    f_max_factor,
                }
            })
    })
}

/// One finger's figures from a step run.
#[derive(Debug, Clone, Copy)]
pub(crate) struct StepFigures {
    tension: TensionFigures,
    /// Lowest sensed tension, N.
    lowest: f64,
    /// Largest final joint error, rad.
    error: f64,
    /// Largest overshoot past the target in the direction of the step, rad.
    overshoot: f64,
}

/// Steps every joint of every finger of `hand` at 0.1 s to the fraction `to` of its range
/// (0.3 rad × `to` / 0.3 for a continuous joint) under `law` with the defaults, for
/// `seconds`; `integrator` replaces the default position integrator if given.
fn step_run_with(
    hand: &Hand,
    law: LawKind,
    to: f64,
    seconds: f64,
    integrator: Option<Option<PositionIntegrator>>,
) -> Vec<StepFigures> {
    step_run_plant(hand, &PlantOptions::default(), law, to, seconds, integrator)
}

/// [`step_run`] on the plant `plant` (e.g. another integrator).
pub(crate) fn step_run_on(
    hand: &Hand,
    plant: &PlantOptions,
    law: LawKind,
    to: f64,
    seconds: f64,
) -> Vec<StepFigures> {
    step_run_plant(hand, plant, law, to, seconds, None)
}

/// [`step_run_with`] on the plant `plant`.
fn step_run_plant(
    hand: &Hand,
    plant: &PlantOptions,
    law: LawKind,
    to: f64,
    seconds: f64,
    integrator: Option<Option<PositionIntegrator>>,
) -> Vec<StepFigures> {
    let options = LoopOptions {
        law,
        ..LoopOptions::default()
    };
    let mut cl = ClosedLoop::for_hand_with(hand, plant, &options, |_, c| {
        Ok(match integrator {
            Some(p) => c.with_position_integrator(p),
            None => c,
        })
    })
    .unwrap();
    let targets = cl.range_targets(to);
    let mut meters = cl.tension_meters();
    let mut overshoot = vec![0.0f64; targets.len()];
    let ticks = (seconds / cl.control_period()).round() as usize;
    for _ in 0..ticks {
        let t = cl.time();
        if t >= 0.1 {
            for (i, q) in targets.iter().enumerate() {
                cl.set_position(i, q).unwrap();
            }
        }
        cl.tick().unwrap();
        cl.record_tensions(t, &mut meters);
        if t >= 0.1 {
            for ((f, target), o) in cl.sim().fingers().iter().zip(&targets).zip(&mut overshoot) {
                for (q, g) in f.state().q.iter().zip(target) {
                    *o = o.max((q - g) * g.signum());
                }
            }
        }
    }
    cl.sim()
        .fingers()
        .iter()
        .zip(&targets)
        .zip(&meters)
        .zip(&overshoot)
        .map(|(((f, target), meter), &overshoot)| {
            let q = &f.state().q;
            assert!(q.iter().all(|x| x.is_finite()));
            let error = target
                .iter()
                .zip(q)
                .map(|(t, q)| (t - q).abs())
                .fold(0.0, f64::max);
            StepFigures {
                tension: meter.figures(),
                lowest: meter.extremes().map_or(f64::NAN, |e| e.0),
                error,
                overshoot,
            }
        })
        .collect()
}

/// [`step_run_with`] with the default configuration.
fn step_run(hand: &Hand, law: LawKind, to: f64, seconds: f64) -> Vec<StepFigures> {
    step_run_with(hand, law, to, seconds, None)
}

pub(crate) fn check_taut(what: &str, hand: &Hand, figures: &[StepFigures]) {
    for (f, s) in hand.fingers().iter().zip(figures) {
        let (fig, lowest) = (&s.tension, &s.lowest);
        let b = f.bounds();
        let inside = fig.in_bounds_fraction.unwrap_or(0.0);
        assert!(
            inside >= 0.99 && fig.slack_ticks == 0 && *lowest >= 0.5 * b.f_min(),
            "{what}, finger `{}`: {:.1} % of ticks in [0.9 f_min, 1.1 f_max], {} slack ticks, lowest {lowest:.3} N (f_min {:.3} N)",
            f.name(),
            100.0 * inside,
            fig.slack_ticks,
            b.f_min()
        );
    }
}

/// Every hand file in `hands/`.
pub(crate) const SHIPPED: [&str; 7] = [
    "robonaut2/hand.urdf",
    "examples/planar_2dof.urdf",
    "examples/guided_3dof.urdf",
    "examples/balanced_3dof.urdf",
    "examples/thumb_4dof.urdf",
    "examples/gripper_3finger.urdf",
    "grasp/hand.urdf",
];

pub(crate) fn shipped(path: &str) -> Hand {
    Hand::from_file(format!("{}/../hands/{path}", env!("CARGO_MANIFEST_DIR"))).unwrap()
}

#[test]
fn every_shipped_hand_stays_taut_and_reaches_its_step() {
    for path in SHIPPED {
        let hand = shipped(path);
        for law in [LawKind::JointSpace, LawKind::TendonSpace] {
            let figures = step_run(&hand, law, 0.3, 1.0);
            check_taut(&format!("{path}, {law}"), &hand, &figures);
            for (f, s) in hand.fingers().iter().zip(&figures) {
                assert!(
                    s.error < 0.1,
                    "{path}, {law}, finger `{}`: final error {:.3} rad",
                    f.name(),
                    s.error
                );
            }
        }
    }
}

/// The generated fingers are a fixed sample (seed 0x5EED, or `SINEW_PROPTEST_SEED`), so that
/// CI tests the same hands every run (a failure shrinks towards another finger, so no failure
/// file is kept; the misses measured over larger samples are in docs/controllers.md).
fn fixed_sample(cases: u32) -> ProptestConfig {
    let seed = std::env::var("SINEW_PROPTEST_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0x5EED);
    ProptestConfig {
        cases,
        rng_seed: proptest::test_runner::RngSeed::Fixed(seed),
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

proptest! {
    #![proptest_config(fixed_sample(cases(64)))]

    #[test]
    fn generated_fingers_stay_taut_in_closed_loop(spec in finger(), to in 0.1f64..0.6, tendon_space in any::<bool>()) {
        let text = spec.urdf();
        prop_assume!(text.is_some(), "not a finger a designer would build");
        let text = text.unwrap_or_default();
        let hand = Hand::from_str(&text, "generated.urdf");
        // R from the rounded radii may lose controllability; not a hand to test.
        prop_assume!(hand.is_ok());
        let Ok(hand) = hand else { return Ok(()) };
        let law = if tendon_space { LawKind::TendonSpace } else { LawKind::JointSpace };
        let figures = step_run(&hand, law, to, 0.6);
        // Finite (step_run checks the state), never slack, and in the band on ≥ 99 % of the
        // ticks after 50 ms: the issue's targets, on this fixed sample. They are not a proof
        // for every finger: over 3 000 generated steps (docs/controllers.md) none went slack
        // and 8 kept only 95.6–99 % of their ticks in the band, 7 of them under the
        // tendon-space law, on light fingers that overshoot their step at up to 27 rad/s.
        let StepFigures { tension: fig, lowest, .. } = figures[0];
        let f_min = hand.fingers()[0].bounds().f_min();
        let inside = fig.in_bounds_fraction.unwrap_or(0.0);
        prop_assert!(
            lowest >= 0.5 * f_min && fig.slack_ticks == 0 && inside >= 0.99,
            "generated n = {}, {law}: {:.1} % of ticks in [0.9 f_min, 1.1 f_max], lowest {lowest:.3} N (f_min {f_min:.3} N), {} slack ticks\n{text}",
            spec.lengths.len(),
            100.0 * inside,
            fig.slack_ticks
        );
    }
}

proptest! {
    #![proptest_config(fixed_sample(cases(128)))]

    /// The closed-loop example's step (every joint to 30 % of its range at 0.1 s, the
    /// joint-space law, 1 s) ends within 0.1 rad on every generated finger of the fixed
    /// sample, with the default position integrator (without it, 9 of 266 such joint-space
    /// steps missed in docs/controllers.md's survey).
    #[test]
    fn generated_fingers_reach_the_examples_step(spec in finger()) {
        let text = spec.urdf();
        prop_assume!(text.is_some(), "not a finger a designer would build");
        let hand = Hand::from_str(&text.unwrap_or_default(), "generated.urdf");
        prop_assume!(hand.is_ok());
        let Ok(hand) = hand else { return Ok(()) };
        let s = step_run(&hand, LawKind::JointSpace, 0.3, 1.0)[0];
        prop_assert!(s.error < 0.1, "n = {}: final error {:.3} rad", spec.lengths.len(), s.error);
        check_taut("generated, example step", &hand, &[s]);
    }
}

/// A generated guided finger as a hand, or `None` when it is not one a designer would build
/// (not tendon-controllable over its box, refused by the loader, or over its box an eq. 9
/// factor above [`GUIDED_MAX_IMBALANCE`] or cond(R) above [`GUIDED_MAX_CONDITION`]).
fn guided_hand(n: usize, seed: u64, mass: f64) -> Option<(Hand, String)> {
    let spec = crate::guided_properties::guided_finger(n, seed)?;
    let text = spec.urdf(&[mass, 0.7 * mass], MIN_F_MAX);
    let hand = Hand::from_str(&text, "generated_guided.urdf").ok()?;
    let w = hand.fingers()[0].workspace()?;
    (w.imbalance_range[1] <= GUIDED_MAX_IMBALANCE && w.condition_range[1] <= GUIDED_MAX_CONDITION)
        .then_some((hand, text))
}

proptest! {
    #![proptest_config(fixed_sample(cases(48)))]

    /// Generated fingers whose tendons run through guide sites (n = 1..5, arms changing with
    /// the posture; `guided_properties::guided_finger`), written as hand files and stepped to
    /// a fraction of their joint box under either paper law with the defaults: the
    /// controllers evaluate R(q) at every tick and the plant stretches each tendon by its path
    /// length. The tension targets of "Any hand, end to end" on this fixed sample.
    #[test]
    fn generated_guided_fingers_stay_taut_in_closed_loop(
        n in 1usize..=5,
        seed in any::<u64>(),
        to in 0.1f64..0.6,
        tendon_space in any::<bool>(),
        mass in 0.005f64..0.03,
    ) {
        let built = guided_hand(n, seed, mass);
        prop_assume!(built.is_some(), "not a guided finger a designer would build");
        let Some((hand, text)) = built else { return Ok(()) };
        prop_assert!(hand.fingers()[0].posture_dependent());
        let law = if tendon_space { LawKind::TendonSpace } else { LawKind::JointSpace };
        let s = step_run(&hand, law, to, 0.6)[0];
        let f_min = hand.fingers()[0].bounds().f_min();
        let inside = s.tension.in_bounds_fraction.unwrap_or(0.0);
        prop_assert!(
            s.lowest >= 0.5 * f_min && s.tension.slack_ticks == 0 && inside >= 0.99,
            "guided n = {n}, {law}: {:.1} % of ticks in [0.9 f_min, 1.1 f_max], lowest {:.3} N (f_min {f_min:.3} N), {} slack ticks\n{text}",
            100.0 * inside,
            s.lowest,
            s.tension.slack_ticks
        );
    }
}

proptest! {
    #![proptest_config(fixed_sample(cases(48)))]

    /// The closed-loop example's step (every joint to 30 % of its range at 0.1 s, the
    /// joint-space law, 1 s) on generated guided fingers: within 0.1 rad, and taut.
    #[test]
    fn generated_guided_fingers_reach_the_examples_step(
        n in 1usize..=5,
        seed in any::<u64>(),
        mass in 0.005f64..0.03,
    ) {
        let built = guided_hand(n, seed, mass);
        prop_assume!(built.is_some(), "not a guided finger a designer would build");
        let Some((hand, text)) = built else { return Ok(()) };
        let s = step_run(&hand, LawKind::JointSpace, 0.3, 1.0)[0];
        prop_assert!(s.error < 0.1, "guided n = {n}: final error {:.3} rad\n{text}", s.error);
        check_taut("generated guided, example step", &hand, &[s]);
    }
}

/// The test hand files of `tests/fixtures/`.
fn fixtures() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures")
}

/// The fixture finger with strong conduit friction (below).
const STIFF_CONDUITS: &str = "stiff_conduits_2dof.urdf";

/// A generated finger (the survey's one miss of 1500 example steps before the position
/// integrator's range was sized from the conduits): light, small radii, f_min = 17.4 N, so its
/// conduits can hold 0.44 rad × K of torque. With the fixed 0.2 rad range it ended 0.105 rad
/// off; the derived range (0.44 rad) brings the example's step within 0.1 rad.
#[test]
fn a_finger_with_strong_conduit_friction_reaches_the_examples_step() {
    let hand = Hand::from_file(fixtures().join(STIFF_CONDUITS)).unwrap();
    let derived = step_run(&hand, LawKind::JointSpace, 0.3, 1.0)[0];
    assert!(derived.error < 0.1, "final error {:.4} rad", derived.error);
    check_taut("stiff conduits, example step", &hand, &[derived]);
    let fixed = step_run_with(
        &hand,
        LawKind::JointSpace,
        0.3,
        1.0,
        Some(Some(sinew_control::defaults::DEFAULT_POSITION_INTEGRATOR)),
    )[0];
    assert!(
        fixed.error > 0.1,
        "the fixed range should miss: {:.4} rad",
        fixed.error
    );
}

/// The sized range is the same on both paths, and follows the plant: scenario runs with
/// derived gains and `ClosedLoop::for_hand` give the fixture finger the same widened range
/// with conduit friction, and 0.2 rad on a plant without it.
#[test]
fn the_integrator_range_is_the_same_in_scenarios_and_for_hand() {
    use sinew_scenario::scenario::Scenario;
    let dir = fixtures();
    let text = r#"
hand = "stiff_conduits_2dof.urdf"
duration_s = 0.5
gain_defaults = "derived"
[[fingers]]
name = "finger"
mode = "stiffness"
  [[fingers.setpoints]]
  joint = "j0"
  steps = [[0.1, 0.2]]
[[runs]]
controller = "joint_space"
[[runs]]
controller = "joint_space"
conduit_friction = false
"#;
    let s = Scenario::from_str(text, "range.toml", &dir, "range").unwrap();
    let limit = |run: usize| {
        s.controller_config(run, 0)
            .position_integrator
            .unwrap()
            .limit
    };
    let hand = Hand::from_file(dir.join(STIFF_CONDUITS)).unwrap();
    let for_hand = |friction: bool| {
        let plant = PlantOptions {
            conduit_friction: friction,
            ..PlantOptions::default()
        };
        let cl = ClosedLoop::for_hand(&hand, &plant, &LoopOptions::default()).unwrap();
        cl.controller()
            .finger(0)
            .unwrap()
            .position_integrator()
            .unwrap()
            .limit
    };
    assert!(limit(0) > 0.4, "{}", limit(0));
    assert!((limit(0) - for_hand(true)).abs() < 1e-12);
    assert_eq!(limit(1), sinew_control::defaults::POSITION_INTEGRATOR_LIMIT);
    assert_eq!(for_hand(false), limit(1));
}

/// Torque mode (Sec. IV-C) against a stop on every joint of every shipped hand: the joint
/// torque computed from the sensed tensions (eq. 1, as in the paper's Fig. 4) settles within
/// 5 % of the scaled reference α τ_ref, and the tendons stay taut.
#[test]
fn every_shipped_hand_delivers_its_torque_against_a_stop() {
    use sinew_control::TorqueLaw;
    use sinew_sim::{Obstacle, StopParams, StopSide};
    for path in SHIPPED {
        let hand = shipped(path);
        // A stop 0.05 rad above the start of every joint; the reference presses into it.
        let obstacles = hand
            .fingers()
            .iter()
            .flat_map(|f| {
                f.joints().iter().map(|j| Obstacle {
                    finger: f.name().to_string(),
                    joint: j.clone(),
                    position: 0.05,
                    side: StopSide::Upper,
                    params: StopParams::default(),
                })
            })
            .collect();
        let plant = PlantOptions {
            obstacles,
            ..PlantOptions::default()
        };
        for law in [LawKind::JointSpace, LawKind::TendonSpace] {
            let options = LoopOptions {
                law,
                ..LoopOptions::default()
            };
            let mut references = Vec::new();
            let mut cl = ClosedLoop::for_hand_with(&hand, &plant, &options, |_, mut config| {
                // 0.3 of the torque the bounds allow each joint (K is that torque per rad).
                if let TorqueLaw::Stiffness { stiffness } = &config.torque {
                    references.push(stiffness.iter().map(|k| 0.3 * k).collect::<Vec<f64>>());
                }
                config.torque = TorqueLaw::Torque;
                Ok(config)
            })
            .unwrap();
            let mut meters = cl.tension_meters();
            for (i, tau) in references.iter().enumerate() {
                cl.set_torque(i, tau).unwrap();
            }
            for _ in 0..1500 {
                let t = cl.time();
                cl.tick().unwrap();
                cl.record_tensions(t, &mut meters);
            }
            for (i, f) in hand.fingers().iter().enumerate() {
                let (meas, cmd) = (&cl.measurements()[i], &cl.commands()[i]);
                let mut tau = vec![0.0; f.joints().len()];
                // The sensed torque R(q) f at the measured posture (R is constant but for
                // fingers with guide sites).
                let map = f.map_at(&meas.q[..f.joints().len()]).unwrap();
                map.apply(meas.f(), &mut tau);
                for (j, (&sensed, &reference)) in tau.iter().zip(&references[i]).enumerate() {
                    let want = cmd.alpha() * reference;
                    assert!(
                        (sensed - want).abs() <= 0.05 * want.abs(),
                        "{path}, {law}, finger `{}`, joint {j}: sensed {sensed:.4} N·m, α τ_ref {want:.4} N·m",
                        f.name()
                    );
                }
            }
            let figures: Vec<_> = meters
                .iter()
                .map(|m| StepFigures {
                    tension: m.figures(),
                    lowest: m.extremes().map_or(f64::NAN, |e| e.0),
                    error: 0.0,
                    overshoot: 0.0,
                })
                .collect();
            check_taut(&format!("{path}, {law}, torque mode"), &hand, &figures);
        }
    }
}

/// The measurement behind the rates in docs/controllers.md: `SINEW_PROPTEST_CASES` (default
/// 300) generated steps from the same generator and seed as the property test above, each
/// judged against the targets; prints every miss and a summary instead of failing.
/// `SURVEY_TO` fixes the step (fraction of the range; default random in [0.1, 0.6)),
/// `SURVEY_SECONDS` the length (default 0.6 s), `SURVEY_INTEGRATOR` the position integrator
/// (`off`, or `RATE,LIMIT` in 1/s and rad; default the derived one); `SURVEY_DUMP` a folder
/// to write each missing finger's hand file into, `SURVEY_LAW` one law for every step
/// (`joint_space` or `tendon_space`; default random). Run:
/// `cargo test --release -p sinew-tests survey_generated -- --ignored --nocapture`.
#[test]
#[ignore = "a measurement, not a check: prints rates (docs/controllers.md)"]
fn survey_generated_fingers() {
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;
    let env = |k: &str| std::env::var(k).ok().and_then(|v| v.parse::<f64>().ok());
    let integrator = std::env::var("SURVEY_INTEGRATOR").ok().map(|v| {
        let parts: Vec<f64> = v.split(',').filter_map(|p| p.trim().parse().ok()).collect();
        match parts[..] {
            [rate, limit] => Some(PositionIntegrator { rate, limit }),
            _ => None,
        }
    });
    // Overshoot past the target: the largest, and how many steps overshoot by > 0.1 rad.
    let (mut worst_overshoot, mut overshoots) = (0.0f64, 0usize);
    let n_cases = cases(300);
    let mut runner = TestRunner::new(fixed_sample(n_cases));
    let strategy = (finger(), 0.1f64..0.6, any::<bool>());
    // Per law (joint space, tendon space): steps, band misses, slack misses, error misses.
    let mut counts = [[0usize; 4]; 2];
    let (mut worst_band, mut worst_low) = (1.0f64, f64::INFINITY);
    let mut tried = 0;
    while counts[0][0] + counts[1][0] < n_cases as usize && tried < 20 * n_cases {
        tried += 1;
        let Ok(tree) = strategy.new_tree(&mut runner) else {
            continue;
        };
        let (spec, to, tendon_space) = tree.current();
        let Some(text) = spec.urdf() else { continue };
        let Ok(hand) = Hand::from_str(&text, "generated.urdf") else {
            continue;
        };
        let law = match std::env::var("SURVEY_LAW")
            .ok()
            .and_then(|l| LawKind::from_name(&l))
        {
            Some(law) => law,
            None if tendon_space => LawKind::TendonSpace,
            None => LawKind::JointSpace,
        };
        let tendon_space = law == LawKind::TendonSpace;
        let to = env("SURVEY_TO").unwrap_or(to);
        let seconds = env("SURVEY_SECONDS").unwrap_or(0.6);
        let StepFigures {
            tension: fig,
            lowest,
            error: err,
            overshoot,
        } = step_run_with(&hand, law, to, seconds, integrator)[0];
        worst_overshoot = worst_overshoot.max(overshoot);
        overshoots += (overshoot > 0.1) as usize;
        let f_min = hand.fingers()[0].bounds().f_min();
        let inside = fig.in_bounds_fraction.unwrap_or(0.0);
        let misses = [inside < 0.99, lowest < 0.5 * f_min, err >= 0.1];
        let c = &mut counts[tendon_space as usize];
        c[0] += 1;
        for (slot, miss) in c[1..].iter_mut().zip(misses) {
            *slot += miss as usize;
        }
        (worst_band, worst_low) = (worst_band.min(inside), worst_low.min(lowest / f_min));
        if misses.iter().any(|&m| m) {
            println!(
                "miss: n = {}, {law}, step to {to:.3} of the range: {:.1} % in the band, lowest {:.2} f_min, final error {err:.3} rad",
                spec.lengths.len(),
                100.0 * inside,
                lowest / f_min
            );
            if let Ok(dir) = std::env::var("SURVEY_DUMP") {
                let k = counts.iter().map(|c| c[1] + c[2] + c[3]).sum::<usize>();
                let _ = std::fs::write(format!("{dir}/miss-{k}-{law}.urdf"), &text);
            }
        }
    }
    println!(
        "survey: [steps, band misses, slack misses, final-error misses] joint space {:?}, tendon space {:?}; worst band {:.1} %, lowest tension {:.2} f_min; overshoot > 0.1 rad on {overshoots} steps, worst {worst_overshoot:.3} rad",
        counts[0],
        counts[1],
        100.0 * worst_band,
        worst_low
    );
}

/// The 1-joint finger on which a user-given stiffness far beyond the finger's torque breaks
/// the tension targets (issue "Fig. 3 whole"; `docs/controllers.md`, "Taut guard", its
/// limits): flexor 8.8 mm, extensor −3.2 mm, bounds [9.125, 72.6] N, a 42 mm, 22 g link.
fn one_joint_user_finger() -> Hand {
    let mut s = crate::support::chain_urdf("one", &[0.042], &[0.0219], "0 1 0", &[[-0.5, 1.5]]);
    s.push_str(
        "<sinew:finger name=\"finger\" joints=\"j0\"><sinew:tension min=\"9.125\" max=\"72.6\"/>\n\
         <sinew:tendon name=\"flexor\"><sinew:route joint=\"j0\" radius=\"0.0088\"/></sinew:tendon>\n\
         <sinew:tendon name=\"extensor\"><sinew:route joint=\"j0\" radius=\"-0.0032\"/></sinew:tendon>\n\
         </sinew:finger>\n</robot>\n",
    );
    Hand::from_str(&s, "one_joint_user.urdf").unwrap()
}

/// A 0.6 rad step of that finger under the joint-space law with the paper's method and the
/// user's stiffness `k` (N·m/rad), on a plant whose drives move at most `speed` m/s: the
/// lowest sensed tension over f_min, the in-band fraction and the slack ticks.
fn user_stiffness_step(k: f64, speed: f64) -> (f64, f64, usize) {
    let hand = one_joint_user_finger();
    let mut plant = PlantOptions::default();
    plant.drive.speed_limit = speed;
    let options = LoopOptions {
        law: LawKind::JointSpace,
        ..LoopOptions::default()
    };
    let mut cl = ClosedLoop::for_hand_with(&hand, &plant, &options, |_, mut c| {
        c.torque = sinew_control::TorqueLaw::Stiffness {
            stiffness: FixedVector::from_slice(&[k]),
        };
        Ok(c.with_method(sinew_core::Method::Paper { iterations: 1 }))
    })
    .unwrap();
    let mut meters = cl.tension_meters();
    for _ in 0..700 {
        let t = cl.time();
        if t >= 0.1 {
            cl.set_position(0, &[0.6]).unwrap();
        }
        cl.tick().unwrap();
        cl.record_tensions(t, &mut meters);
    }
    let fig = meters[0].figures();
    let lowest = meters[0].extremes().map_or(f64::NAN, |e| e.0);
    let f_min = hand.fingers()[0].bounds().f_min();
    (
        lowest / f_min,
        fig.in_bounds_fraction.unwrap_or(0.0),
        fig.slack_ticks,
    )
}

/// The taut guard's limit, measured. It acts on tension, through drives that can only move so
/// fast. This finger can make at most 0.61 N·m (flexor at f_max, extensor at f_min). Up to
/// K = 4 N·m/rad (2.4 N·m asked at the step) every target holds. K = 8 asks for 4.8 N·m, so
/// the distribution scales the torque to the finger's most and the light link reaches about
/// 27 rad/s: the flexor then has to be reeled in at about 0.23 m/s, past the default drive's
/// 0.2 m/s, and drops below 0.5 f_min. With drives fast enough it never does, but about 4 % of
/// the ticks still leave the band [0.9 f_min, 1.1 f_max] (the saturated, undamped stiffness
/// law swinging through the target). `docs/controllers.md`, "Taut guard", states both.
#[test]
fn a_user_stiffness_beyond_the_fingers_torque_is_the_taut_guards_limit() {
    let (lowest, inside, slack) = user_stiffness_step(4.0, 0.2);
    assert!(
        lowest >= 0.5 && inside >= 0.99 && slack == 0,
        "K = 4: lowest {lowest:.3} f_min, {inside:.4} in band, {slack} slack ticks"
    );
    let (lowest, _, slack) = user_stiffness_step(8.0, 0.2);
    assert!(
        lowest < 0.5 && slack > 0,
        "K = 8 at 0.2 m/s was the documented miss and now keeps the targets (lowest \
         {lowest:.3} f_min, {slack} slack ticks): update docs/controllers.md and this test"
    );
    let (lowest, inside, slack) = user_stiffness_step(8.0, 1.0);
    assert!(
        lowest >= 0.5 && slack == 0,
        "K = 8 at 1 m/s: lowest {lowest:.3} f_min, {slack} slack ticks"
    );
    assert!(
        inside < 0.99,
        "K = 8 at 1 m/s was documented to miss the band and now meets it ({inside:.4}): \
         update docs/controllers.md and this test"
    );
}

/// `text` with `gauge_offset="o"` on every tendon named in `offsets` (name, N).
pub(crate) fn with_gauge_offsets(text: &str, offsets: &[(String, f64)]) -> String {
    let mut out = text.to_string();
    for (name, o) in offsets {
        let tag = format!("<sinew:tendon name=\"{name}\"");
        assert!(out.contains(&tag), "no tendon `{name}`");
        out = out.replace(&tag, &format!("{tag} gauge_offset=\"{o}\""));
    }
    out
}

/// Per finger of `hand`: the figures of the TRUE tensions at its gauges (not the readings)
/// over [`step_run`]'s step to 0.3 of the range under `law` for 1 s, on a plant whose gauges
/// read f + `plant[finger][k]` (ideal otherwise); the controller is the defaults of `hand`,
/// so it takes out the file's `gauge_offset`s. Also returns the largest difference between
/// what the controller was given and the true tension at the gauge, N.
fn biased_plant_run(hand: &Hand, law: LawKind, plant: &[Vec<f64>]) -> (Vec<StepFigures>, f64) {
    let options = LoopOptions {
        law,
        ..LoopOptions::default()
    };
    let mut cl = ClosedLoop::for_hand(hand, &PlantOptions::default(), &options).unwrap();
    for (s, o) in cl.sensors_mut().iter_mut().zip(plant) {
        *s = s.clone().with_tension_offsets(o).unwrap();
    }
    let targets = cl.range_targets(0.3);
    let mut meters = cl.tension_meters();
    let mut seen = 0.0f64;
    let ticks = (1.0 / cl.control_period()).round() as usize;
    for _ in 0..ticks {
        let t = cl.time();
        if t >= 0.1 {
            for (i, q) in targets.iter().enumerate() {
                cl.set_position(i, q).unwrap();
            }
        }
        // The true tensions at the gauges of the step the controller reads now.
        let truth: Vec<Vec<f64>> = (cl.sim().fingers().iter().zip(cl.sensors()))
            .map(|(f, s)| {
                let o = f.outputs();
                match s.gauge() {
                    sinew_urdf::TensionGauge::Actuator => o.tension_actuator.to_vec(),
                    sinew_urdf::TensionGauge::Finger => o.tension_finger.to_vec(),
                }
            })
            .collect();
        cl.tick().unwrap();
        for ((meter, f), m) in meters.iter_mut().zip(&truth).zip(cl.measurements()) {
            let k = m.joints + 1;
            meter.record(t, &f[..k]);
            for (a, b) in f[..k].iter().zip(&m.f[..k]) {
                seen = seen.max((a - b).abs());
            }
        }
    }
    let figures = (meters.iter().zip(cl.sim().fingers()).zip(&targets))
        .map(|((meter, f), target)| StepFigures {
            tension: meter.figures(),
            lowest: meter.extremes().map_or(f64::NAN, |e| e.0),
            error: (target.iter().zip(&f.state().q))
                .map(|(t, q)| (t - q).abs())
                .fold(0.0, f64::max),
            overshoot: 0.0,
        })
        .collect();
    (figures, seen)
}

/// A plant whose gauges read f + o (|o| ≤ 1 N, mostly positive, so that an uncorrected
/// controller holds the true tensions near f_min − o) meets the tension targets of "Any hand,
/// end to end" on the true tensions when the hand file's `gauge_offset`s are the truth, and
/// does worse with the file's zero offsets (both measured and printed). The controller is
/// given exactly the true tension with the truth in the file.
#[test]
fn the_files_gauge_offsets_correct_a_biased_plant() {
    for path in [
        "examples/balanced_3dof.urdf",
        "examples/gripper_3finger.urdf",
    ] {
        let text =
            std::fs::read_to_string(format!("{}/../hands/{path}", env!("CARGO_MANIFEST_DIR")))
                .unwrap();
        let nominal = Hand::from_str(&text, path).unwrap();
        // Up to 1 N; mostly positive (the gauge reads high, so the loop slackens the tendon).
        let pattern = [1.0, 0.8, -0.6, 0.9, 0.7];
        let plant: Vec<Vec<f64>> = (nominal.fingers().iter().enumerate())
            .map(|(i, f)| {
                (0..f.tendons().len())
                    .map(|k| pattern[(i + k) % pattern.len()])
                    .collect()
            })
            .collect();
        let named: Vec<(String, f64)> = (nominal.fingers().iter().zip(&plant))
            .flat_map(|(f, o)| (f.tendons().iter().zip(o)).map(|(t, &o)| (t.name().to_string(), o)))
            .collect();
        let corrected = Hand::from_str(&with_gauge_offsets(&text, &named), path).unwrap();
        for (f, o) in corrected.fingers().iter().zip(&plant) {
            let file: Vec<f64> = f
                .tendons()
                .iter()
                .map(|t| t.gauge_offset_or_default())
                .collect();
            assert_eq!(&file, o);
        }
        for law in [LawKind::JointSpace, LawKind::TendonSpace] {
            let (zero, zero_seen) = biased_plant_run(&nominal, law, &plant);
            let (truth, truth_seen) = biased_plant_run(&corrected, law, &plant);
            let mut gained = 0.0f64;
            let mut zero_misses = 0;
            for ((f, z), c) in nominal.fingers().iter().zip(&zero).zip(&truth) {
                eprintln!(
                    "{path}, {law}, finger `{}` on gauges reading f + o: file offsets zero: {:.2} % of ticks in band, lowest true tension {:.3} N; file offsets = truth: {:.2} %, lowest {:.3} N (f_min {} N)",
                    f.name(),
                    100.0 * z.tension.in_bounds_fraction.unwrap_or(0.0),
                    z.lowest,
                    100.0 * c.tension.in_bounds_fraction.unwrap_or(0.0),
                    c.lowest,
                    f.bounds().f_min()
                );
                // The lowest true tension held at f_min (to the transients), and closer to it
                // than without the offsets (which hold it about the offset away, below when
                // the gauge reads high, above when it reads low).
                let f_min = f.bounds().f_min();
                assert!(c.lowest >= 0.98 * f_min, "{path}, {law}: {c:?}");
                assert!(
                    (c.lowest - f_min).abs() <= (z.lowest - f_min).abs() + 1e-3,
                    "{path}, {law}: {c:?} vs {z:?}"
                );
                gained = gained.max(c.lowest - z.lowest);
                if z.tension.in_bounds_fraction.unwrap_or(0.0) < 0.99 {
                    zero_misses += 1;
                }
                assert!(
                    c.tension.in_bounds_fraction >= z.tension.in_bounds_fraction,
                    "{path}, {law}: {c:?} vs {z:?}"
                );
                assert!(c.error < 0.1, "{path}, {law}: {c:?}");
            }
            check_taut(
                &format!("{path}, {law}, offsets corrected"),
                &corrected,
                &truth,
            );
            // Without the offsets the loop holds a tendon about its offset below f_min and
            // misses the band target on some finger.
            assert!(gained > 0.5, "{path}, {law}: lowest gained only {gained} N");
            assert!(
                zero_misses > 0,
                "{path}, {law}: zero offsets met the targets too"
            );
            // What the controller was given: the truth, to rounding, with the file's offsets
            // right; off by up to the largest offset without them.
            assert!(truth_seen < 1e-9, "{truth_seen}");
            assert!((zero_seen - 1.0).abs() < 1e-9, "{zero_seen}");
        }
    }
}
