//! Measures whether the tendons stay taut in closed loop: the shipped Robonaut-2 scenarios, a
//! joint step and a torque-mode press for every example hand, and random controllable fingers
//! with 1 to 5 joints. A measurement tool for the taut-tendon work, not a test.
//!
//! `cargo run --release -p sinew-sim --example taut_probe -- GAINS [SCRATCH_DIR]`, where GAINS
//! is `table1` (Table I everywhere, sized to each finger) or `derived`
//! ([`sinew_control::DefaultGains`]); hand files of the random fingers are written to
//! SCRATCH_DIR (default: the system's temporary directory).
//!
//! Per run it prints: the fraction of control ticks after the first 50 ms on which every sensed
//! tension is within [0.9 f_min, 1.1 f_max]; the lowest sensed tension over f_min; the ticks
//! with a tension below 0.5 f_min; the largest final joint error (stiffness mode) or the worst
//! steady-state torque ratio τ / (α τ_ref) from the sensed and from the finger-side tensions
//! (torque mode).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde_json::Value;
use sinew_control::{DefaultGains, PlantInfo, TensionLaw, table_i};
use sinew_sim::report::summary;
use sinew_sim::run::{FingerTrace, RunTrace, run};
use sinew_sim::scenario::{ControllerKind, Mode, Scenario};
use sinew_sim::{Rng, tendon};

/// Which gains replace the scenario's.
#[derive(Clone, Copy, PartialEq)]
enum Gains {
    /// Table I, vectors sized to the finger (the scenario layer's defaults).
    TableI,
    /// `DefaultGains::derive`, with the derived K.
    Derived,
}

fn derived(s: &Scenario, fi: usize) -> DefaultGains {
    let f = &s.fingers[fi];
    let finger = s.hand.finger(&f.name).expect("finger");
    let ks: Vec<f64> = finger
        .tendons()
        .iter()
        .map(|t| t.stiffness.unwrap_or(tendon::DEFAULT_STIFFNESS))
        .collect();
    let plant = PlantInfo {
        tendon_stiffness: &ks,
        period: 1.0 / s.control_rate_hz,
    };
    DefaultGains::derive(finger.map(), f.bounds, &plant).expect("derive")
}

/// Replaces every run's laws (and, for `Derived` with `set_k`, the stiffness K).
fn apply(s: &mut Scenario, gains: Gains, set_k: bool) {
    for fi in 0..s.fingers.len() {
        let n = s.fingers[fi].stiffness.len();
        let d = derived(s, fi);
        if gains == Gains::Derived && set_k && s.fingers[fi].mode == Mode::Stiffness {
            s.fingers[fi].stiffness = d.stiffness().to_vec();
        }
        for r in 0..s.runs.len() {
            let law = match (gains, s.runs[r].controller) {
                (Gains::Derived, ControllerKind::TendonSpace) => {
                    TensionLaw::TendonSpace(d.tendon_space())
                }
                (Gains::Derived, ControllerKind::JointSpace) => {
                    TensionLaw::JointSpace(d.joint_space())
                }
                (Gains::Derived, ControllerKind::TendonSpacePi) => {
                    TensionLaw::TendonPi(d.tendon_pi())
                }
                (Gains::Derived, ControllerKind::JointSpacePi) => TensionLaw::JointPi(d.joint_pi()),
                (Gains::TableI, ControllerKind::TendonSpace) => {
                    TensionLaw::TendonSpace(table_i::tendon_space_gains())
                }
                (Gains::TableI, ControllerKind::JointSpace) => {
                    let mut g = table_i::joint_space_gains();
                    g.k_p = vec![g.k_p[0]; n];
                    TensionLaw::JointSpace(g)
                }
                // The PI baselines keep the scenario layer's defaults (Table I based).
                (Gains::TableI, _) => continue,
            };
            s.runs[r].laws[fi] = law;
        }
    }
}

struct Metrics {
    in_bounds: f64,
    min_ratio: f64,
    slack: usize,
    final_err: f64,
    torque_ratio: (f64, f64),
}

fn metrics(s: &Scenario, fi: usize, tr: &FingerTrace) -> Metrics {
    let finger = s.hand.finger(&s.fingers[fi].name).expect("finger");
    let map = finger.map();
    let (n, m) = (map.joints(), map.tendons());
    let (lo, hi) = (0.9 * tr.f_min, 1.1 * tr.f_max);
    let mut ok = 0usize;
    let mut counted = 0usize;
    let mut min_f = f64::INFINITY;
    let mut slack = 0usize;
    for x in &tr.samples {
        let f = &x.f[..m];
        min_f = f.iter().copied().fold(min_f, f64::min);
        if f.iter().any(|&v| v < 0.5 * tr.f_min) {
            slack += 1;
        }
        if x.t >= 0.05 {
            counted += 1;
            if f.iter().all(|&v| v >= lo && v <= hi) {
                ok += 1;
            }
        }
    }
    let last = tr.samples.last().expect("samples");
    let final_err = (0..n)
        .map(|i| (last.q[i] - last.q_d[i]).abs())
        .fold(0.0, f64::max);
    // Torque mode: means over the last 0.3 s.
    let t_end = last.t;
    let tail: Vec<_> = tr.samples.iter().filter(|x| x.t > t_end - 0.3).collect();
    let mut worst = (1.0_f64, 1.0_f64);
    if tr.mode == Mode::Torque {
        for i in 0..n {
            let reference: f64 =
                tail.iter().map(|x| x.alpha * x.tau_ref[i]).sum::<f64>() / tail.len() as f64;
            if reference.abs() < 1e-9 {
                continue;
            }
            let sensed: f64 = tail.iter().map(|x| x.tau[i]).sum::<f64>() / tail.len() as f64;
            let finger_side: f64 = tail
                .iter()
                .map(|x| (0..m).map(|k| map.radii(i)[k] * x.f_finger[k]).sum::<f64>())
                .sum::<f64>()
                / tail.len() as f64;
            let (a, b) = (sensed / reference, finger_side / reference);
            if (a - 1.0).abs() > (worst.0 - 1.0).abs() {
                worst.0 = a;
            }
            if (b - 1.0).abs() > (worst.1 - 1.0).abs() {
                worst.1 = b;
            }
        }
    }
    Metrics {
        in_bounds: ok as f64 / counted.max(1) as f64,
        min_ratio: min_f / tr.f_min,
        slack,
        final_err,
        torque_ratio: worst,
    }
}

/// Verdict flags of the targets for one run.
fn verdict(m: &Metrics, mode: Mode) -> String {
    let mut v = String::new();
    if m.in_bounds < 0.99 {
        v.push_str(" BOUNDS");
    }
    if m.slack > 0 {
        v.push_str(" SLACK");
    }
    match mode {
        Mode::Stiffness if m.final_err > 0.1 => v.push_str(" ERR"),
        Mode::Torque if (m.torque_ratio.0 - 1.0).abs() > 0.05 => v.push_str(" TORQUE"),
        _ => {}
    }
    v
}

fn report(case: &str, s: &Scenario, runs: &[RunTrace]) -> Vec<(String, String, bool)> {
    let mut out = Vec::new();
    for r in runs {
        for (fi, tr) in r.fingers.iter().enumerate() {
            let m = metrics(s, fi, tr);
            let v = verdict(&m, tr.mode);
            let last = match tr.mode {
                Mode::Stiffness => format!("err {:.3} rad", m.final_err),
                Mode::Torque => format!(
                    "τ/ατref sensed {:.3} finger {:.3}",
                    m.torque_ratio.0, m.torque_ratio.1
                ),
            };
            println!(
                "{case:<28} {:<26} {:<8} in-bounds {:6.2}%  min f/f_min {:5.2}  slack {:5}  {last}{v}",
                r.label,
                tr.name,
                100.0 * m.in_bounds,
                m.min_ratio,
                m.slack,
            );
            out.push((case.to_string(), r.label.clone(), v.is_empty()));
        }
    }
    out
}

fn run_all(s: &Scenario) -> Vec<RunTrace> {
    let mut runs = Vec::new();
    for i in 0..s.runs.len() {
        match run(s, i, &mut |_| {}) {
            Ok(r) => runs.push(r),
            // The model refuses 10 kHz: say so and run at 20 kHz.
            Err(e) if e.to_string().contains("largest stable step") && s.physics_rate_hz < 2e4 => {
                println!("    NOTE {}: {e}; running at 20 kHz", s.name);
                let mut s2 = s.clone();
                s2.physics_rate_hz = 2e4;
                return run_all(&s2);
            }
            Err(e) => panic!("{}: {e}", s.name),
        }
    }
    runs
}

fn joint_figure(finger: &Value, t_start: f64, joint: &str, key: &str) -> Option<f64> {
    let step = finger["steps"]
        .as_array()?
        .iter()
        .find(|s| (s["t_start_s"].as_f64().unwrap_or(-1.0) - t_start).abs() < 1e-9)?;
    step["joints"]
        .as_array()?
        .iter()
        .find(|j| j["name"] == joint)?[key]
        .as_f64()
}

fn finger_of<'a>(sum: &'a Value, label: &str) -> &'a Value {
    let run = sum["runs"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["label"] == label || r["controller"] == label)
        .unwrap();
    &run["fingers"][0]
}

/// Joint limits (lower, upper) of the finger's joints; `None` for continuous joints.
fn limits(s: &Scenario, fi: usize) -> Vec<Option<(f64, f64)>> {
    let finger = s.hand.finger(&s.fingers[fi].name).expect("finger");
    finger
        .joints()
        .iter()
        .map(|name| {
            let j = s
                .hand
                .robot()
                .joints
                .iter()
                .find(|j| &j.name == name)
                .expect("joint");
            match j.joint_type {
                sinew_sim::urdf_rs::JointType::Continuous => None,
                _ => Some((j.limit.lower, j.limit.upper)),
            }
        })
        .collect()
}

const RUNS: &str = "[[runs]]\ncontroller = \"tendon_space\"\n\n[[runs]]\ncontroller = \"joint_space\"\n\n[[runs]]\ncontroller = \"tendon_space_pi\"\n\n[[runs]]\ncontroller = \"joint_space_pi\"\n";

/// A step of every joint to 30 % of its range (0.3 rad if continuous) at 0.1 s, 1.1 s long.
fn step_scenario(hand: &Path, gains: Gains) -> Scenario {
    let probe = load(hand, "probe", "mode = \"torque\"\n", "duration_s = 0.01\n");
    let fname = probe.fingers[0].name.clone();
    let lim = limits(&probe, 0);
    let d = derived(&probe, 0);
    let n = lim.len();
    let k: Vec<f64> = match gains {
        Gains::Derived => d.stiffness().to_vec(),
        Gains::TableI if n == 3 => table_i::STIFFNESS_INLB_PER_DEG
            .map(table_i::stiffness_to_si)
            .to_vec(),
        Gains::TableI => vec![table_i::stiffness_to_si(0.2); n],
    };
    let finger = probe.hand.finger(&fname).expect("finger");
    let mut body = format!("mode = \"stiffness\"\nstiffness_nm_per_rad = {k:?}\n");
    for (i, l) in lim.iter().enumerate() {
        let target = l.map_or(0.3, |(lo, hi)| lo + 0.3 * (hi - lo));
        let _ = write!(
            body,
            "  [[fingers.setpoints]]\n  joint = \"{}\"\n  steps = [[0.1, {target}]]\n",
            finger.joints()[i]
        );
    }
    let mut s = load(hand, "step", &body, "duration_s = 1.1\n");
    apply(&mut s, gains, false);
    s
}

/// Torque mode pressing every joint against an obstacle at mid-range with `fraction` of the
/// joint's available torque, from 0.1 s, 1.5 s long.
fn torque_scenario(hand: &Path, gains: Gains, fraction: f64) -> Scenario {
    let probe = load(hand, "probe", "mode = \"torque\"\n", "duration_s = 0.01\n");
    let fname = probe.fingers[0].name.clone();
    let lim = limits(&probe, 0);
    let d = derived(&probe, 0);
    let finger = probe.hand.finger(&fname).expect("finger");
    let q0: Vec<f64> = lim
        .iter()
        .map(|l| l.map_or(0.0, |(lo, hi)| 0.5 * (lo + hi)))
        .collect();
    let mut body = format!("mode = \"torque\"\ninitial_q_rad = {q0:?}\nobstacles = [\n");
    for (i, q) in q0.iter().enumerate() {
        let _ = writeln!(
            body,
            "  {{ joint = \"{}\", position_rad = {q}, side = \"above\" }},",
            finger.joints()[i]
        );
    }
    body.push_str("]\n");
    for (i, t) in d.available_torque().iter().enumerate() {
        let _ = write!(
            body,
            "  [[fingers.setpoints]]\n  joint = \"{}\"\n  unit = \"nm\"\n  steps = [[0.1, {}]]\n",
            finger.joints()[i],
            fraction * t
        );
    }
    let mut s = load(hand, "torque", &body, "duration_s = 1.5\n");
    apply(&mut s, gains, false);
    s
}

fn load(hand: &Path, name: &str, finger_body: &str, head: &str) -> Scenario {
    let h = sinew_urdf::Hand::from_file(hand).expect("hand");
    let fname = h.fingers()[0].name().to_string();
    let text = format!(
        "hand = \"{}\"\n{head}physics_rate_hz = 10000\ncontrol_rate_hz = 1000\n\n[[fingers]]\nname = \"{fname}\"\n{finger_body}\n{RUNS}",
        hand.file_name().unwrap().to_str().unwrap()
    );
    Scenario::from_str(&text, "probe.toml", hand.parent().unwrap(), name)
        .unwrap_or_else(|e| panic!("{}: {e}\n{text}", hand.display()))
}

/// A random serial finger with `n` joints whose R has a positive null vector.
fn random_hand(n: usize, seed: u64, dir: &Path) -> PathBuf {
    // Redraw (next sub-seed) a finger whose weakest joint can get less than 5 % of
    // f_max · mean |r| from the bounds: too ill-conditioned to be a finger design.
    for sub in 0..100u64 {
        let path = random_hand_once(n, seed * 1000 + sub, dir, seed);
        let h = sinew_urdf::Hand::from_file(&path).expect("hand");
        let f = &h.fingers()[0];
        let ks = vec![tendon::DEFAULT_STIFFNESS; n + 1];
        let d = DefaultGains::derive(
            f.map(),
            f.bounds(),
            &PlantInfo {
                tendon_stiffness: &ks,
                period: 1e-3,
            },
        )
        .expect("derive");
        let mean_r: f64 = (0..n)
            .flat_map(|i| f.map().radii(i).iter().map(|r| r.abs()))
            .sum::<f64>()
            / (n * (n + 1)) as f64;
        let weakest = d
            .available_torque()
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        if weakest >= 0.05 * f.bounds().f_max() * mean_r {
            if sub > 0 {
                println!(
                    "    NOTE random finger n={n} seed {seed}: {sub} ill-conditioned draws rejected"
                );
            }
            return path;
        }
    }
    panic!("no acceptable random finger");
}

fn random_hand_once(n: usize, seed: u64, dir: &Path, name_seed: u64) -> PathBuf {
    let seed_for_name = name_seed;
    let mut rng = Rng::new(seed);
    let mut u = |a: f64, b: f64| a + (b - a) * rng.uniform();
    let m = n + 1;
    let w: Vec<f64> = (0..m).map(|_| u(0.6, 1.4)).collect();
    let ww: f64 = w.iter().map(|x| x * x).sum();
    let mut r = vec![vec![0.0; m]; n];
    for row in &mut r {
        for v in row.iter_mut() {
            let mag = u(0.003, 0.010);
            *v = if u(0.0, 1.0) < 0.5 { -mag } else { mag };
        }
        let dot: f64 = row.iter().zip(&w).map(|(a, b)| a * b).sum();
        for (v, wk) in row.iter_mut().zip(&w) {
            *v -= dot / ww * wk;
        }
    }
    let (wmin, wmax) = w
        .iter()
        .fold((f64::INFINITY, 0.0_f64), |(a, b), &x| (a.min(x), b.max(x)));
    let f_min = u(2.0, 10.0);
    let f_max = u(40.0, 120.0).max(1.5 * f_min * wmax / wmin);
    let mut x = String::from(
        "<?xml version=\"1.0\"?>\n<robot name=\"random\" xmlns:sinew=\"urn:sinew:tendon:1\">\n  <link name=\"base\"/>\n",
    );
    let mut parent = "base".to_string();
    let mut offset = 0.0;
    let mut joints = Vec::new();
    for i in 0..n {
        let len = u(0.02, 0.045);
        let mass = u(0.005, 0.02);
        let rc = 0.008;
        let (ixx, iyy) = (
            0.5 * mass * rc * rc,
            mass * (3.0 * rc * rc + len * len) / 12.0,
        );
        let axis = if u(0.0, 1.0) < 0.3 { "0 0 1" } else { "0 1 0" };
        let (lo, hi) = (u(-0.6, 0.0), u(0.8, 1.6));
        let _ = write!(
            x,
            "  <link name=\"l{i}\"><inertial><origin xyz=\"{} 0 0\" rpy=\"0 0 0\"/><mass value=\"{mass}\"/><inertia ixx=\"{ixx}\" ixy=\"0\" ixz=\"0\" iyy=\"{iyy}\" iyz=\"0\" izz=\"{iyy}\"/></inertial></link>\n  <joint name=\"j{i}\" type=\"revolute\"><parent link=\"{parent}\"/><child link=\"l{i}\"/><origin xyz=\"{offset} 0 0\" rpy=\"0 0 0\"/><axis xyz=\"{axis}\"/><limit lower=\"{lo}\" upper=\"{hi}\" effort=\"3\" velocity=\"3\"/><dynamics damping=\"0.002\" friction=\"0.001\"/></joint>\n",
            0.5 * len
        );
        parent = format!("l{i}");
        offset = len;
        joints.push(format!("j{i}"));
    }
    let _ = write!(
        x,
        "  <sinew:finger name=\"finger\" joints=\"{}\">\n    <sinew:tension min=\"{f_min}\" max=\"{f_max}\"/>\n",
        joints.join(" ")
    );
    for k in 0..m {
        let _ = writeln!(x, "    <sinew:tendon name=\"t{k}\">");
        for i in 0..n {
            let _ = writeln!(
                x,
                "      <sinew:route joint=\"j{i}\" radius=\"{}\"/>",
                r[i][k]
            );
        }
        let _ = writeln!(x, "    </sinew:tendon>");
    }
    x.push_str("  </sinew:finger>\n</robot>\n");
    let path = dir.join(format!("random_n{n}_s{seed_for_name}.urdf"));
    std::fs::write(&path, x).expect("write hand");
    path
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let gains = match args.get(1).map(String::as_str) {
        Some("table1") => Gains::TableI,
        Some("derived") => Gains::Derived,
        _ => {
            eprintln!("usage: taut_probe table1|derived [SCRATCH_DIR]");
            std::process::exit(2);
        }
    };
    let scratch = args.get(2).map_or_else(std::env::temp_dir, PathBuf::from);
    std::fs::create_dir_all(&scratch).expect("scratch dir");
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let r2 = root.join("hands/robonaut2");
    let mut verdicts = Vec::new();

    // The shipped R2 scenarios, with the plant and gain overrides removed (defaults only) and
    // the laws replaced by `gains`; K as in the files.
    for (file, strip) in [
        ("step-response.toml", false),
        ("coupling.toml", false),
        ("torque-ramp.toml", true),
        ("torque-ramp.toml", false),
    ] {
        let mut s = Scenario::from_file(r2.join("scenarios").join(file)).expect("scenario");
        let case = if strip {
            s.drives = Default::default();
            apply(&mut s, gains, false);
            format!("r2/{file} (defaults)")
        } else if file.starts_with("torque") {
            format!("r2/{file} (as shipped)")
        } else {
            apply(&mut s, gains, false);
            format!("r2/{file}")
        };
        let runs = run_all(&s);
        verdicts.extend(report(&case, &s, &runs));
        let sum = summary(&s.name, &runs);
        if file == "step-response.toml" {
            for label in ["tendon_space", "joint_space"] {
                let f = finger_of(&sum, label);
                let st = |j: &str, t: f64| joint_figure(f, t, j, "settling_time_s").unwrap_or(-1.0);
                let yaw =
                    |t: f64| joint_figure(f, t, "index_yaw", "peak_deviation_rad").unwrap_or(-1.0);
                println!(
                    "    Fig.3 {label:<13} settling up prox {:.3} s med {:.3} s; down prox {:.3} s med {:.3} s; yaw peak {:.3}/{:.3} rad",
                    st("index_proximal", 0.5),
                    st("index_medial", 0.5),
                    st("index_proximal", 4.5),
                    st("index_medial", 4.5),
                    yaw(0.5),
                    yaw(4.5)
                );
            }
        }
        if file == "coupling.toml" {
            for label in ["tendon_space", "joint_space"] {
                let f = finger_of(&sum, label);
                println!(
                    "    coupling {label:<13} proximal peak deviation up {:.3} down {:.3} rad",
                    joint_figure(f, 0.5, "index_proximal", "peak_deviation_rad").unwrap_or(-1.0),
                    joint_figure(f, 3.5, "index_proximal", "peak_deviation_rad").unwrap_or(-1.0)
                );
            }
        }
        if file.starts_with("torque") {
            let f = finger_of(&sum, "joint_space");
            let onset = f["scaling_onset"]["reference_torque_nm"]
                .as_f64()
                .map_or(-1.0, |v| {
                    v / sinew_core::units::inch_lbf_to_newton_metres(1.0)
                });
            println!(
                "    Fig.4 scaling onset {onset:.3} in·lb, tensions {:.2}–{:.2} N, off-axis peak {:.4} N·m",
                f["tension_min_n"].as_f64().unwrap_or(-1.0),
                f["tension_max_n"].as_f64().unwrap_or(-1.0),
                f["offaxis_torque_peak_nm"].as_f64().unwrap_or(-1.0)
            );
        }
    }

    // Every hand: a joint step and two torque presses (within and beyond what the bounds give).
    let mut hands: Vec<PathBuf> = ["planar_2dof", "balanced_3dof", "thumb_4dof"]
        .iter()
        .map(|h| root.join(format!("hands/examples/{h}.urdf")))
        .collect();
    hands.push(r2.join("hand.urdf"));
    for n in 1..=5 {
        for seed in 1..=3u64 {
            hands.push(random_hand(n, 1000 * n as u64 + seed, &scratch));
        }
    }
    for hand in &hands {
        let name = hand.file_stem().unwrap().to_str().unwrap().to_string();
        let s = step_scenario(hand, gains);
        verdicts.extend(report(&format!("{name} step"), &s, &run_all(&s)));
        for fraction in [0.5, 1.5] {
            let s = torque_scenario(hand, gains, fraction);
            verdicts.extend(report(
                &format!("{name} torque×{fraction}"),
                &s,
                &run_all(&s),
            ));
        }
    }
    let paper: Vec<_> = verdicts
        .iter()
        .filter(|(_, l, _)| !l.contains("pi"))
        .collect();
    let failed: Vec<_> = paper.iter().filter(|(_, _, ok)| !ok).collect();
    println!(
        "\npaper laws: {} of {} runs meet every target",
        paper.len() - failed.len(),
        paper.len()
    );
    for (c, l, _) in failed {
        println!("  missed: {c} / {l}");
    }
}
