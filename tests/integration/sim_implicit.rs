//! The implicit integrator (issue 26): its derived step bound accepts 1 ms on every shipped
//! hand (where today's scheme needs about 0.27 ms), and at 1 ms it follows today's 0.1 ms
//! reference on the shipped scenarios: RMS joint-angle difference ≤ 1 % of the commanded
//! step, tensions within 2 % of f_max, and the tension band of "Any hand, end to end".

use std::path::{Path, PathBuf};

use sinew_control::LawKind;
use sinew_scenario::run::{RunTrace, run};
use sinew_scenario::scenario::{Mode, Scenario, Waveform};
use sinew_sim::{HandModel, Integrator, PlantOptions};
use sinew_urdf::Hand;

use crate::closed_loop_hands::{SHIPPED, check_taut, shipped, step_run_on};

/// The implicit plant at its default 1 ms step.
fn implicit() -> PlantOptions {
    PlantOptions {
        integrator: Integrator::Implicit,
        ..PlantOptions::default()
    }
}

#[test]
fn the_implicit_bound_accepts_one_millisecond_on_every_shipped_hand() {
    for path in SHIPPED {
        let hand = shipped(path);
        let semi = HandModel::from_hand(&hand, &PlantOptions::default()).unwrap();
        let model = HandModel::from_hand(&hand, &implicit()).unwrap();
        assert_eq!(model.dt(), 1e-3, "{path}: the implicit default step");
        for (f, s) in model.fingers().iter().zip(semi.fingers()) {
            let b = f.step_bound();
            eprintln!(
                "{path} {}: semi-implicit {:.3e} s ({}), implicit {:.3e} s ({})",
                f.chain().joints(),
                s.step_bound().max_step,
                s.step_bound().limited_by,
                b.max_step,
                b.limited_by
            );
            assert_eq!(f.integrator(), Integrator::Implicit);
            // A derived, finite bound that is not the semi-implicit one: 1 ms passes, and so
            // does nothing above the bound.
            assert!(
                b.max_step.is_finite() && b.max_step >= 1e-3,
                "{path}: {b:?}"
            );
            assert!(
                s.step_bound().max_step < 1e-3,
                "{path}: {:?}",
                s.step_bound()
            );
            assert!(f.check_step(1e-3).is_ok());
            assert!(f.check_step(1.01 * b.max_step).is_err());
        }
    }
}

/// Scenario files shipped in `hands/`.
fn shipped_scenarios() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../hands");
    let mut out = Vec::new();
    for dir in ["robonaut2", "examples", "grasp"] {
        let d = root.join(dir).join("scenarios");
        let mut files: Vec<PathBuf> = std::fs::read_dir(&d)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "toml"))
            .collect();
        files.sort();
        out.extend(files);
    }
    out
}

/// The largest jump of a joint setpoint of a stiffness-mode finger (its commanded step), rad:
/// the largest change between consecutive step values, or a ramp's |to − from|.
fn commanded_step(w: &Waveform) -> f64 {
    match w {
        Waveform::Steps(steps) => {
            let mut last = 0.0;
            let mut big = 0.0f64;
            for &(_, v) in steps {
                big = big.max((v - last).abs());
                last = v;
            }
            big
        }
        Waveform::Ramp { from, to, .. } => (to - from).abs(),
        Waveform::Triangle { peak, base, .. } => (peak - base).abs(),
    }
}

/// The joint-angle scale of a torque-mode finger's RMS criterion, rad.
const TORQUE_MODE_STEP: f64 = 0.1;

/// Differences of one finger between two traces of the same run.
#[derive(Debug, Clone, Copy)]
struct Difference {
    /// Largest per-joint RMS joint-angle difference over the run, rad.
    q_rms: f64,
    /// Largest tension difference (sensed, actuator side), N.
    f_max_abs: f64,
    /// RMS tension difference over all tendons and ticks, N.
    f_rms: f64,
    /// Time of the largest tension difference, s.
    t_worst: f64,
}

fn difference(
    a: &RunTrace,
    b: &RunTrace,
    finger: usize,
    joints: usize,
    tendons: usize,
) -> Difference {
    let (sa, sb) = (&a.fingers[finger].samples, &b.fingers[finger].samples);
    assert_eq!(sa.len(), sb.len());
    let mut q_sq = vec![0.0; joints];
    let mut f_sq = 0.0;
    let mut f_max_abs = 0.0f64;
    let mut t_worst = 0.0;
    for (x, y) in sa.iter().zip(sb) {
        assert!((x.t - y.t).abs() < 1e-9);
        for j in 0..joints {
            q_sq[j] += (x.q[j] - y.q[j]).powi(2);
        }
        for k in 0..tendons {
            let d = x.f[k] - y.f[k];
            f_sq += d * d;
            if d.abs() > f_max_abs {
                f_max_abs = d.abs();
                t_worst = x.t;
            }
        }
    }
    let count = sa.len() as f64;
    Difference {
        q_rms: q_sq.iter().map(|s| (s / count).sqrt()).fold(0.0, f64::max),
        f_max_abs,
        f_rms: (f_sq / (count * tendons as f64)).sqrt(),
        t_worst,
    }
}

#[test]
fn the_implicit_step_follows_the_reference_on_the_shipped_scenarios() {
    for path in shipped_scenarios() {
        let reference = Scenario::from_file(&path).unwrap();
        let mut fast = reference.clone();
        fast.set_integrator(Integrator::Implicit, None).unwrap();

        for run_index in 0..reference.runs().len() {
            let a = run(&reference, run_index, &mut |_| {}).unwrap();
            let b = run(&fast, run_index, &mut |_| {}).unwrap();

            for (fi, fs) in reference.fingers().iter().enumerate() {
                let n = fs.joints.len();
                let m = n + 1;
                let d = difference(&a, &b, fi, n, m);

                // A torque-mode finger commands torques: its joints are held to a nominal
                // 0.1 rad step (the torque-ramp finger rests on its obstacles).
                let step = match fs.mode {
                    Mode::Torque => TORQUE_MODE_STEP,
                    _ => fs
                        .setpoints
                        .iter()
                        .flatten()
                        .map(commanded_step)
                        .fold(0.0, f64::max),
                };
                let f_max = a.fingers[fi].f_max;
                eprintln!(
                    "{} {} {}: q RMS {:.2e} rad ({:.3} % of the {step:.3} rad step), f max {:.3} N ({:.3} % of f_max), f RMS {:.3} N ({:.3} %)",
                    path.file_name().unwrap().to_string_lossy(),
                    a.label,
                    fs.name,
                    d.q_rms,
                    100.0 * d.q_rms / step,
                    d.f_max_abs,
                    100.0 * d.f_max_abs / f_max,
                    d.f_rms,
                    100.0 * d.f_rms / f_max,
                );
                assert!(
                    d.q_rms <= 0.01 * step,
                    "{}, run {}: joint-angle RMS {:.3e} rad over a {step:.3} rad step",
                    path.display(),
                    a.label,
                    d.q_rms
                );
                assert!(
                    d.f_max_abs <= 0.02 * f_max,
                    "{}, run {}: tension {:.3} N off (f_max {f_max:.1} N) at {:.3} s",
                    path.display(),
                    a.label,
                    d.f_max_abs,
                    d.t_worst
                );
                assert!(step > 0.0, "{}: no commanded step", path.display());
            }
        }
    }
}

#[test]
fn every_shipped_hand_stays_taut_at_one_millisecond() {
    for path in SHIPPED {
        let hand: Hand = shipped(path);
        for law in [LawKind::JointSpace, LawKind::TendonSpace] {
            let figures = step_run_on(&hand, &implicit(), law, 0.3, 1.0);
            check_taut(&format!("{path}, {law}, implicit 1 ms"), &hand, &figures);
        }
    }
}

/// The reference hand's plant with `options`, every finger at rest.
fn reference_hand_at_rest(options: &PlantOptions) -> sinew_sim::HandSim {
    let hand = shipped("robonaut2/hand.urdf");
    let model = HandModel::from_hand(&hand, options).unwrap();
    let starts: Vec<sinew_sim::FingerStart> = hand
        .fingers()
        .iter()
        .map(|f| sinew_sim::FingerStart::at_rest(f.joints().len(), f.bounds()))
        .collect();
    sinew_sim::HandSim::from_model(model, &starts).unwrap()
}

#[test]
fn a_bad_command_is_a_typed_error_and_leaves_the_state() {
    let mut sim = reference_hand_at_rest(&implicit());
    let before = *sim.fingers()[0].state();
    let mut x_d = before.x;
    x_d[1] = f64::NAN;
    let f = &mut sim.fingers_mut()[0];
    let e = f.step(1e-3, &x_d[..4]).unwrap_err();
    assert!(matches!(e, sinew_sim::SimError::NonFinite { .. }), "{e}");
    assert_eq!(*f.state(), before);
    // A step above the derived bound is refused with the bound named.
    let bound = f.model().step_bound().max_step;
    let e = f.step(2.0 * bound, &before.x[..4]).unwrap_err();
    assert!(
        matches!(e, sinew_sim::SimError::StepTooLarge { max_stable, .. } if max_stable == bound),
        "{e}"
    );
    // An absurd drive (a huge command against a far-off nut) saturates; the state stays
    // finite and the step returns Ok or a typed error, never a panic.
    let mut far = before.x;
    far[0] += 1e6;
    for _ in 0..2000 {
        if f.step(1e-3, &far[..4]).is_err() {
            break;
        }
    }
    assert!(f.state().q.iter().all(|v| v.is_finite()));
}

/// The default (semi-implicit) physics is today's to the bit: 5000 steps of the reference
/// hand's index finger from rest with two drives commanded off their hold, against the
/// state and tensions recorded (q, q̇, x, z, f_a as `f64::to_bits`) from the code before the
/// implicit integrator was added, and re-recorded once since: when the kinematics' sin/cos
/// became sinew-sim's own polynomial (`sincos`, within 1 ulp of the C library's), which
/// moved these values by rounding only (at most 7 · 10⁻¹³ relative; a joint rate near rest,
/// 7 · 10⁻⁷ rad/s, by 2 · 10⁻¹⁶ rad/s).
#[test]
fn the_default_physics_is_unchanged_to_the_bit() {
    const RECORDED: [u64; 18] = [
        4589398292107109327,
        4594091962962153645,
        13788098399126579881,
        13783715241834060563,
        13772834925723945946,
        4514947076951832967,
        4569732600893465376,
        4564185815146002410,
        4566194336813044572,
        4566194205243010034,
        13768362246087683230,
        4540157705340299207,
        13767547649932154893,
        4544581142482059337,
        4629945648302705130,
        4630978587086309578,
        4626223916398264707,
        4634520762760758114,
    ];
    let mut sim = reference_hand_at_rest(&PlantOptions::default());
    let nf = sim.fingers().len();
    let mut cmds = vec![[0.0; sinew_core::MAX_TENDONS]; nf];
    for (c, f) in cmds.iter_mut().zip(sim.fingers()) {
        let m = f.model().tendons();
        c[..m].copy_from_slice(&f.state().x[..m]);
        c[0] += 0.002;
        c[1] -= 0.001;
    }
    for _ in 0..5000 {
        sim.step(&cmds).unwrap();
    }
    let f = &sim.fingers()[0];
    let (n, m) = (f.model().joints(), f.model().tendons());
    let s = f.state();
    let bits: Vec<u64> = s.q[..n]
        .iter()
        .chain(&s.qd[..n])
        .chain(&s.x[..m])
        .chain(&s.z[..m])
        .chain(&f.outputs().tension_actuator[..m])
        .map(|v| v.to_bits())
        .collect();
    assert_eq!(bits, RECORDED);
}

#[test]
fn the_scenario_key_selects_the_integrator_and_names_itself_when_wrong() {
    let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("../hands/examples");
    let text = |integrator: &str| {
        format!(
            "hand = \"planar_2dof.urdf\"\nduration_s = 0.2\n[plant]\nintegrator = \"{integrator}\"\n\
             [[fingers]]\nname = \"finger\"\nmode = \"stiffness\"\n[[runs]]\ncontroller = \"joint_space\"\n"
        )
    };
    let s = Scenario::from_str(&text("implicit"), "t.toml", &base, "t").unwrap();
    assert_eq!(s.integrator(), Integrator::Implicit);
    let trace = run(&s, 0, &mut |_| {}).unwrap();
    assert_eq!(trace.fingers[0].samples.len(), 200);
    let cl = sinew_scenario::run::closed_loop(&s, 0).unwrap();
    assert_eq!(cl.sim().dt(), 1e-3, "one physics step per control tick");
    let semi = Scenario::from_str(&text("semi_implicit"), "t.toml", &base, "t").unwrap();
    assert_eq!(semi.integrator(), Integrator::SemiImplicit);
    let e = Scenario::from_str(&text("rk4"), "t.toml", &base, "t")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("plant.integrator") && e.contains("semi_implicit, implicit"),
        "{e}"
    );
}
