//! Scenario files, closed-loop runs and the qualitative results of Sec. IV (Figs. 3 and 4).

use std::path::{Path, PathBuf};

use serde_json::Value;
use sinew_control::{LawKind, PositionIntegrator, defaults};
use sinew_core::units::{inch_lbf_to_newton_metres, lbf_to_newtons};
use sinew_scenario::report::{WINDOW_MIN_S, step_windows, summary};
use sinew_scenario::run::{RunTrace, run, run_reusing};
use sinew_scenario::scenario::{Mode, Scenario};
use sinew_sim::TensionGauge;

use crate::alloc_counter::count;

fn r2_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../hands/robonaut2")
}

fn scenario(name: &str) -> Scenario {
    let path = r2_dir().join("scenarios").join(name);
    Scenario::from_file(&path).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn run_all(s: &Scenario) -> Vec<RunTrace> {
    (0..s.runs().len())
        .map(|i| run(s, i, &mut |_| {}).unwrap_or_else(|e| panic!("{}: {e}", s.name())))
        .collect()
}

/// The summary's figure for `joint` in the step starting at `t_start`.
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

fn finger_of<'a>(summary: &'a Value, label: &str) -> &'a Value {
    let run = summary["runs"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["label"] == label)
        .unwrap();
    &run["fingers"][0]
}

#[test]
fn shipped_scenarios_load() {
    let s = scenario("step-response.toml");
    assert_eq!(
        s.runs()
            .iter()
            .map(|r| (r.controller, r.conduit_friction, r.tension_gauge))
            .collect::<Vec<_>>(),
        [
            (LawKind::TendonSpace, true, None),
            (LawKind::JointSpace, true, None),
            (LawKind::JointPi, true, None),
            (LawKind::JointPi, false, None),
            (LawKind::JointSpace, false, None),
            (LawKind::TendonSpace, false, None),
            (LawKind::TendonSpace, true, Some(TensionGauge::Actuator)),
            (LawKind::JointSpace, true, Some(TensionGauge::Actuator)),
            (LawKind::JointPi, true, Some(TensionGauge::Actuator)),
        ]
    );
    assert_eq!(s.fingers()[0].mode, Mode::Stiffness);
    // The taut guard is on unless a run says otherwise.
    assert!(s.runs().iter().all(|r| r.taut_guard));
    assert!(s.controller_config(0, 0).taut_guard);
    let off = GOOD.replace(
        "controller = \"joint_space\"",
        "controller = \"joint_space\"\ntaut_guard = false",
    );
    let off = Scenario::from_str(&off, "off.toml", &r2_dir(), "off").unwrap();
    assert!(!off.runs()[0].taut_guard && !off.controller_config(0, 0).taut_guard);
    // The position integrator: off with Table I's gains (the default source), on with the
    // derived ones; a run may switch it or give its gains.
    assert_eq!(s.controller_config(0, 0).position_integrator, None);
    // Tension gauges: as the hand file says unless [plant] or the run says otherwise.
    let good = Scenario::from_str(GOOD, "good.toml", &r2_dir(), "good").unwrap();
    assert_eq!(good.runs()[0].tension_gauge, None);
    let gauged = |plant: &str, run: &str| {
        let text = GOOD
            .replace(
                "duration_s = 1.0",
                &format!("duration_s = 1.0\n[plant]\n{plant}"),
            )
            .replace(
                "controller = \"joint_space\"",
                &format!("controller = \"joint_space\"\n{run}"),
            );
        Scenario::from_str(&text, "g.toml", &r2_dir(), "g")
            .unwrap()
            .runs()[0]
            .tension_gauge
    };
    assert_eq!(
        gauged("tension_gauge = \"actuator\"", ""),
        Some(TensionGauge::Actuator)
    );
    assert_eq!(
        gauged("tension_gauge = \"actuator\"", "tension_gauge = \"finger\""),
        Some(TensionGauge::Finger)
    );
    assert_eq!(
        gauged("", "tension_gauge = \"actuator\""),
        Some(TensionGauge::Actuator)
    );
    let with = |line: &str| {
        let text = GOOD.replace(
            "controller = \"joint_space\"",
            &format!("controller = \"joint_space\"\n{line}"),
        );
        Scenario::from_str(&text, "pi.toml", &r2_dir(), "pi")
            .unwrap()
            .controller_config(0, 0)
            .position_integrator
    };
    let derived = Some(PositionIntegrator {
        rate: defaults::POSITION_INTEGRATOR_RATE,
        limit: defaults::POSITION_INTEGRATOR_LIMIT,
    });
    assert_eq!(with("gain_defaults = \"derived\""), derived);
    assert_eq!(with("position_integrator = true"), derived);
    assert_eq!(
        with("gain_defaults = \"derived\"\nposition_integrator = false"),
        None
    );
    assert_eq!(
        with("position_integrator = { rate_per_s = 2.0, limit_rad = 0.1 }"),
        Some(PositionIntegrator {
            rate: 2.0,
            limit: 0.1
        })
    );
    // q_d = (0, 45, 90) degrees after 0.5 s, back to 0 at 4.5 s.
    let medial = s.fingers()[0].setpoints[2].as_ref().unwrap();
    assert!((medial.at(1.0) - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    assert_eq!(medial.at(5.0), 0.0);
    let t = scenario("torque-ramp.toml");
    assert_eq!(t.fingers()[0].mode, Mode::Torque);
    assert!((t.fingers()[0].bounds.f_min() - lbf_to_newtons(1.0)).abs() < 1e-5);
    assert!((t.fingers()[0].bounds.f_max() - lbf_to_newtons(8.0)).abs() < 1e-5);
    let peak = t.fingers()[0].setpoints[1].as_ref().unwrap().at(5.5);
    assert!((peak - inch_lbf_to_newton_metres(3.1)).abs() < 1e-12);
    assert_eq!(scenario("coupling.toml").runs().len(), 2);
}

/// Loads a scenario text with the R2 hand; returns the error message.
fn error_of(text: &str) -> String {
    match Scenario::from_str(text, "bad.toml", &r2_dir(), "bad") {
        Ok(_) => panic!("scenario was accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

const GOOD: &str = r#"
hand = "hand.urdf"
duration_s = 1.0
[[fingers]]
name = "index"
mode = "stiffness"
stiffness_nm_per_rad = [1.0, 1.0, 1.0]
  [[fingers.setpoints]]
  joint = "index_medial"
  steps = [[0.1, 0.5]]
[[runs]]
controller = "joint_space"
"#;

#[test]
fn bad_scenarios_name_the_key() {
    assert!(Scenario::from_str(GOOD, "good.toml", &r2_dir(), "good").is_ok());
    // (text of GOOD, what replaces it, the key the error must name)
    let cases = [
        ("name = \"index\"", "name = \"pinky\"", "fingers[0].name"),
        ("\"joint_space\"", "\"fuzzy\"", "runs[0].controller"),
        (
            "[1.0, 1.0, 1.0]",
            "[1.0, 1.0]",
            "fingers[0].stiffness_nm_per_rad",
        ),
        (
            "[1.0, 1.0, 1.0]",
            "[1.0, -1.0, 1.0]",
            "fingers[0].stiffness_nm_per_rad[1]",
        ),
        (
            "controller = \"joint_space\"",
            "controller = \"joint_space\"\ngains = { k_d_s = -0.01 }",
            "runs[0].gains.k_d_s",
        ),
        (
            "controller = \"joint_space\"",
            "controller = \"tendon_space\"\ngains = { k_p_rad_per_nm = [1.0] }",
            "runs[0].gains.k_p_rad_per_nm",
        ),
        (
            "joint = \"index_medial\"",
            "joint = \"index_knuckle\"",
            "fingers[0].setpoints[0].joint",
        ),
        (
            "controller = \"joint_space\"",
            "controller = \"joint_space\"\ntaut_guard = \"yes\"",
            "runs[0].taut_guard",
        ),
        (
            "controller = \"joint_space\"",
            "controller = \"joint_space\"\nposition_integrator = \"yes\"",
            "runs[0].position_integrator",
        ),
        (
            "controller = \"joint_space\"",
            "controller = \"joint_space\"\ntension_gauge = \"palm\"",
            "runs[0].tension_gauge",
        ),
        (
            "duration_s = 1.0",
            "duration_s = 1.0\n[plant]\ntension_gauge = \"wrist\"",
            "plant.tension_gauge",
        ),
        (
            "controller = \"joint_space\"",
            "controller = \"joint_space\"\nposition_integrator = { rate_per_s = -1.0, limit_rad = 0.2 }",
            "runs[0].position_integrator.rate_per_s",
        ),
        (
            "mode = \"stiffness\"",
            "mode = \"wiggle\"",
            "fingers[0].mode",
        ),
        ("duration_s = 1.0", "duration_s = -1.0", "duration_s"),
        (
            "duration_s = 1.0",
            "duration_s = 1.0\ncontrol_rate_hz = 3000",
            "control_rate_hz",
        ),
        (
            "mode = \"stiffness\"",
            "mode = \"stiffness\"\nf_min_n = 10.0\nf_max_n = 12.0",
            "fingers[0].f_max_n",
        ),
        (
            "mode = \"stiffness\"",
            "mode = \"stiffness\"\nf_min_steps_n = [[0.5, 10.0], [0.4, 12.0]]",
            "fingers[0].f_min_steps_n[1]",
        ),
        (
            "mode = \"stiffness\"",
            "mode = \"stiffness\"\nf_min_steps_n = [[0.5, -1.0]]",
            "fingers[0].f_min_steps_n[0]",
        ),
        (
            "mode = \"stiffness\"",
            "mode = \"stiffness\"\nf_min_steps_n = [[0.5, 1000.0]]",
            "fingers[0].f_min_steps_n[0]",
        ),
        ("duration_s = 1.0", "duration_s = 1.0\nbogus = 3", "bogus"),
        // Limits checked before anything is allocated: no tick, a trace too large to record,
        // too many physics steps per tick.
        ("duration_s = 1.0", "duration_s = 1e-4", "duration_s"),
        ("duration_s = 1.0", "duration_s = 1e4", "duration_s"),
        ("duration_s = 1.0", "duration_s = 1e308", "duration_s"),
        (
            "duration_s = 1.0",
            "duration_s = 1.0\nphysics_rate_hz = 1e308",
            "physics_rate_hz",
        ),
        // A finite but absurd gravity is named at its key, not as a non-finite joint angle.
        (
            "duration_s = 1.0",
            "duration_s = 1.0\ngravity_m_s2 = [1e308, 0, 0]",
            "gravity_m_s2",
        ),
        ("hand = \"hand.urdf\"", "hand = \"missing.urdf\"", "hand"),
    ];
    for (from, to, key) in cases {
        let msg = error_of(&GOOD.replace(from, to));
        assert!(
            msg.contains(key),
            "error for `{key}` does not name it: {msg}"
        );
        assert!(
            msg.starts_with("bad.toml"),
            "error does not name the file: {msg}"
        );
    }
}

#[test]
fn joint_space_control_removes_the_transient_coupling() {
    let s = scenario("coupling.toml");
    let runs = run_all(&s);
    let sum = summary(s.name(), &runs);
    let ts = finger_of(&sum, "tendon_space");
    let js = finger_of(&sum, "joint_space");
    // The medial joint steps at 0.5 s and back at 3.5 s; the proximal joint should stay put.
    for t in [0.5, 3.5] {
        let dev_ts = joint_figure(ts, t, "index_proximal", "peak_deviation_rad").unwrap();
        let dev_js = joint_figure(js, t, "index_proximal", "peak_deviation_rad").unwrap();
        assert!(
            dev_ts > 0.05,
            "the tendon-space law should couple the proximal joint (peak {dev_ts} rad)"
        );
        // The paper: the joint-space law "eliminates the coupled transience". At most a
        // quarter of the tendon-space law's kick, on both steps (docs/reproduction.md: the
        // plant was chosen by the sensitivity study from the region where this holds).
        assert!(
            dev_js <= 0.25 * dev_ts,
            "joint-space proximal deviation {dev_js} rad is not a small fraction of {dev_ts} rad"
        );
    }
}

/// The step-response scenario's runs and summary, computed once for the tests below.
fn step_response() -> &'static (Vec<RunTrace>, Value) {
    static RUNS: std::sync::OnceLock<(Vec<RunTrace>, Value)> = std::sync::OnceLock::new();
    RUNS.get_or_init(|| {
        let s = scenario("step-response.toml");
        let runs = run_all(&s);
        let sum = summary(s.name(), &runs);
        (runs, sum)
    })
}

/// The comparison plot of Fig. 3 has one column per step (0.5 s and 4.5 s), each reaching
/// past the fast runs' transients but much shorter than the 4 s between the steps.
#[test]
fn step_response_compares_one_window_per_step() {
    let (runs, _) = step_response();
    let w = step_windows(runs, 0);
    assert_eq!(w.len(), 2, "{w:?}");
    for (w, (t, next)) in w.iter().zip([(0.5, 4.5), (4.5, 8.5)]) {
        assert!((w.t_step - t).abs() < 2e-3, "{w:?}");
        assert!(
            w.start < w.t_step && w.t_step - w.start <= 0.05 + 1e-9,
            "{w:?}"
        );
        let after = w.end - w.t_step;
        assert!(after >= WINDOW_MIN_S - 1e-9, "{w:?}");
        assert!(
            after <= 0.5 * (next - t),
            "window {after} s of a {} s segment",
            next - t
        );
    }
}

#[test]
fn step_response_joint_space_is_decoupled() {
    let (runs, sum) = step_response();
    let (ts, js) = (
        finger_of(sum, "tendon_space"),
        finger_of(sum, "joint_space"),
    );
    // Table I's gains: the paper's laws run without the position integrator, and the
    // summary says so.
    for run in sum["runs"].as_array().unwrap() {
        assert_eq!(run["fingers"][0]["position_integrator"], Value::Null);
        assert_eq!(run["taut_guard"], true);
    }
    // The yaw joint does not move under the joint-space law as much as under the tendon-space law.
    for t in [0.5, 4.5] {
        let a = joint_figure(ts, t, "index_yaw", "peak_deviation_rad").unwrap();
        let b = joint_figure(js, t, "index_yaw", "peak_deviation_rad").unwrap();
        assert!(
            b < 0.6 * a,
            "yaw deviation at {t} s: joint-space {b} vs tendon-space {a}"
        );
    }
    // Every run keeps its samples finite, reports no sensor fault, and the paper's two laws
    // keep their tendons taut.
    for r in runs {
        let f = &r.fingers[0];
        assert!(
            f.samples
                .iter()
                .all(|x| x.q.iter().chain(&x.x_d).all(|v| v.is_finite()) && !x.fault)
        );
    }
    for law in [ts, js] {
        assert!(law["tension_in_bounds_fraction"].as_f64().unwrap() >= 0.99);
        assert_eq!(law["slack_ticks"].as_u64(), Some(0));
    }
}

/// Fig. 3's claims on the runs `ts` and `js` of the step-response scenario: on both steps the
/// joint-space law settles the proximal joint in under 0.85 of the tendon-space law's time,
/// and kicks the yaw by under `yaw_ratio` of its kick.
fn assert_joint_space_faster_and_decoupled(
    sum: &Value,
    ts: &str,
    js: &str,
    yaw_ratio: f64,
) -> (Value, Value) {
    let (ts, js) = (finger_of(sum, ts), finger_of(sum, js));
    for t in [0.5, 4.5] {
        let a = joint_figure(ts, t, "index_proximal", "settling_time_s").unwrap();
        let b = joint_figure(js, t, "index_proximal", "settling_time_s").unwrap();
        assert!(
            b < 0.85 * a,
            "proximal settling at {t} s: joint-space {b} s, tendon-space {a} s"
        );
        let a = joint_figure(ts, t, "index_yaw", "peak_deviation_rad").unwrap();
        let b = joint_figure(js, t, "index_yaw", "peak_deviation_rad").unwrap();
        assert!(
            b < yaw_ratio * a,
            "yaw deviation at {t} s: joint-space {b}, tendon-space {a}"
        );
    }
    (ts.clone(), js.clone())
}

/// Fig. 3 without conduit friction: the joint-space law settles the proximal joint faster than
/// the tendon-space law, on both steps, and its yaw barely moves.
#[test]
fn without_conduit_friction_joint_space_settles_the_proximal_joint_faster() {
    let (_, sum) = step_response();
    assert_joint_space_faster_and_decoupled(
        sum,
        "tendon_space_no_friction",
        "joint_space_no_friction",
        0.2,
    );
}

/// Fig. 3 as shipped: conduit friction on, the tension gauges where the hand file puts them
/// (at the finger end of the conduits, `tension_gauge="finger"`, an assumption). The
/// joint-space law settles the proximal joint faster than the tendon-space law and removes
/// most of the yaw coupling, as in the paper, and it is faster than the joint-space PI (the
/// paper: "greater speed ... than comparable PI controllers"). `docs/reproduction.md`.
#[test]
fn step_response_joint_space_settles_the_proximal_joint_faster() {
    let (_, sum) = step_response();
    let (ts, js) =
        assert_joint_space_faster_and_decoupled(sum, "tendon_space", "joint_space", 0.25);
    for f in [&ts, &js] {
        assert_eq!(f["tension_gauge"], "finger");
        assert_eq!(f["slack_ticks"], 0);
        assert!(f["tension_in_bounds_fraction"].as_f64().unwrap() >= 0.99);
    }
    let pi = finger_of(sum, "joint_space_pi");
    for joint in ["index_proximal", "index_medial"] {
        let law = joint_figure(&js, 0.5, joint, "settling_time_s").unwrap();
        let baseline = joint_figure(pi, 0.5, joint, "settling_time_s").unwrap();
        assert!(
            law < 0.5 * baseline,
            "{joint}: joint-space law {law} s, joint-space PI {baseline} s"
        );
    }
    // The run-level key says which runs override the hand file; the fingers say what was used.
    let runs = sum["runs"].as_array().unwrap();
    let run = |label: &str| runs.iter().find(|r| r["label"] == label).unwrap();
    assert_eq!(run("joint_space")["tension_gauge"], Value::Null);
    assert_eq!(run("joint_space_drive_gauges")["tension_gauge"], "actuator");
    assert_eq!(
        finger_of(sum, "joint_space_drive_gauges")["tension_gauge"],
        "actuator"
    );
}

/// With the gauges between drive and conduit instead, the conduit friction lies outside the
/// tension loop. Measured there (`docs/reproduction.md`): conduit friction slows the
/// joint-space PI by more than half again (the paper's remark that PI control "struggled"
/// with conduits, Sec. III-C), and the joint-space law's proximal joint creeps after its rise,
/// so Fig. 3's speed order does not hold on that side. This test keeps both observations, so
/// a change to the plant that alters them shows.
#[test]
fn with_gauges_at_the_drive_friction_slows_the_pi_and_the_joint_space_law() {
    let (_, sum) = step_response();
    let at_drive = finger_of(sum, "joint_space_pi_drive_gauges");
    let frictionless = finger_of(sum, "joint_space_pi_no_friction");
    let at_finger = finger_of(sum, "joint_space_pi");
    let settle = |f: &Value| joint_figure(f, 0.5, "index_proximal", "settling_time_s").unwrap();
    assert!(
        settle(at_drive) > 1.5 * settle(frictionless),
        "PI: {} s with the gauges at the drive, {} s without friction",
        settle(at_drive),
        settle(frictionless)
    );
    assert!(settle(at_finger) < 1.2 * settle(frictionless));
    let ts = finger_of(sum, "tendon_space_drive_gauges");
    let js = finger_of(sum, "joint_space_drive_gauges");
    assert!(
        settle(js) > settle(ts),
        "joint-space {} s, tendon-space {} s: the drive-side order changed; update docs/reproduction.md",
        settle(js),
        settle(ts)
    );
    for f in [ts, js] {
        assert_eq!(f["slack_ticks"], 0);
        assert!(f["tension_in_bounds_fraction"].as_f64().unwrap() >= 0.99);
    }
}

/// Fig. 3's settling claim for both moving joints: the paper has the joint-space law settle
/// the proximal (1.7 s against 2.2 s) and the medial joint (0.97 s against 1.3 s) sooner, on
/// the step up. It holds on the shipped plant, which the sensitivity study chose from the
/// region where it does (`docs/reproduction.md`, "Fig. 3 against the plant's unknowns").
#[test]
fn step_response_joint_space_settles_faster() {
    let (_, sum) = step_response();
    let (ts, js) = (
        finger_of(sum, "tendon_space"),
        finger_of(sum, "joint_space"),
    );
    for joint in ["index_proximal", "index_medial"] {
        let a = joint_figure(ts, 0.5, joint, "settling_time_s").unwrap();
        let b = joint_figure(js, 0.5, joint, "settling_time_s").unwrap();
        assert!(
            b < a,
            "{joint}: joint-space settling {b} s is not shorter than tendon-space {a} s"
        );
    }
}

#[test]
fn torque_ramp_saturates_without_coupling() {
    let s = scenario("torque-ramp.toml");
    let runs = run_all(&s);
    // A triangle has no step: a comparison of it would span the whole run.
    assert!(step_windows(&runs, 0).is_empty());
    let sum = summary(s.name(), &runs);
    let f = finger_of(&sum, "joint_space");
    let (lo, hi) = (
        f["tension_min_n"].as_f64().unwrap(),
        f["tension_max_n"].as_f64().unwrap(),
    );
    // Fig. 4: tensions within [1, 8] lb; the torque regulation's steady-state error leaves the
    // lowest tension a little under 1 lb (reported in docs/reproduction.md), so 10 % slack low.
    assert!(lo >= 0.9 * lbf_to_newtons(1.0), "lowest tension {lo} N");
    assert!(hi <= lbf_to_newtons(8.0) * 1.01, "highest tension {hi} N");
    // Scaling begins near 2.24 in·lb of proximal reference torque (the paper: about 2.3).
    let onset = f["scaling_onset"]["reference_torque_nm"].as_f64().unwrap();
    let onset_inlb = onset / inch_lbf_to_newton_metres(1.0);
    assert!(
        (onset_inlb - 2.24).abs() < 0.1,
        "scaling began at {onset_inlb} in·lb"
    );
    // The medial and yaw torques stay near zero through saturation.
    let off = f["offaxis_torque_peak_nm"].as_f64().unwrap();
    assert!(
        off < 0.1 * inch_lbf_to_newton_metres(2.24),
        "off-axis torque peak {off} N·m"
    );
}

#[test]
fn the_closed_loop_does_not_allocate_per_tick() {
    // run() allocates its traces up front (capacity for every tick) and nothing per tick, so
    // the allocation count must not grow with the duration.
    let mut s = scenario("coupling.toml");
    s.truncate_runs(1);
    s.set_duration(0.5).unwrap();
    let (_, short) = count(|| run(&s, 0, &mut |_| {}).unwrap());
    s.set_duration(2.0).unwrap();
    let (_, long) = count(|| run(&s, 0, &mut |_| {}).unwrap());
    assert_eq!(
        short, long,
        "allocations grew with the number of ticks: {short} vs {long}"
    );
}

#[test]
fn a_run_reusing_an_earlier_trace_records_the_same_samples() {
    let mut s = scenario("coupling.toml");
    s.truncate_runs(1);
    s.set_duration(0.3).unwrap();
    let fresh = run(&s, 0, &mut |_| {}).unwrap();
    // A longer earlier trace: its buffers are reused, its samples must not leak through.
    let mut longer = s.clone();
    longer.set_duration(0.6).unwrap();
    let previous = run(&longer, 0, &mut |_| {}).unwrap();
    let capacity = previous.fingers[0].samples.capacity();
    let reused = run_reusing(&s, 0, Some(previous), &mut |_| {}).unwrap();
    assert_eq!(reused.fingers.len(), fresh.fingers.len());
    for (a, b) in reused.fingers.iter().zip(&fresh.fingers) {
        assert_eq!(a.samples.len(), b.samples.len());
        assert!(a.samples == b.samples, "finger {}: samples differ", a.name);
    }
    assert_eq!(
        reused.fingers[0].samples.capacity(),
        capacity,
        "buffer not reused"
    );
    // Reusing allocates no more than a fresh run (which allocates nothing per tick).
    let earlier = Some(fresh.clone());
    let (_, allocations) = count(|| run_reusing(&s, 0, earlier, &mut |_| {}).unwrap());
    let (_, fresh_allocations) = count(|| run(&s, 0, &mut |_| {}).unwrap());
    assert!(
        allocations <= fresh_allocations,
        "reusing allocated more ({allocations}) than a fresh run ({fresh_allocations})"
    );
}

#[test]
fn cli_simulate_writes_outputs_and_json() {
    let out_dir = std::env::temp_dir().join(format!("sinew-sim-test-{}", std::process::id()));
    let path = r2_dir().join("scenarios/coupling.toml");
    let (mut out, mut err) = (Vec::new(), Vec::new());
    let args = [
        "sinew",
        "simulate",
        path.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
        "--json",
    ];
    let code = sinew_cli::run(args, &mut out, &mut err, false);
    assert_eq!(code, 0, "stderr: {}", String::from_utf8_lossy(&err));
    let v: Value = serde_json::from_slice(&out).unwrap();
    assert_eq!(v["scenario"], "coupling");
    let run0 = &v["runs"][0];
    assert_eq!(run0["controller"], "tendon_space");
    let finger = &run0["fingers"][0];
    for key in [
        "name",
        "steps",
        "tension_min_n",
        "tension_max_n",
        "offaxis_torque_peak_nm",
        "scaling_onset",
    ] {
        assert!(finger.get(key).is_some(), "summary lacks `{key}`");
    }
    let joint = &finger["steps"][1]["joints"][0];
    for key in [
        "name",
        "settling_time_s",
        "overshoot",
        "rise_time_s",
        "steady_state_error_rad",
        "peak_deviation_rad",
    ] {
        assert!(joint.get(key).is_some(), "step figures lack `{key}`");
    }
    for file in [
        "coupling-tendon_space-index.csv",
        "coupling-joint_space-index.png",
        "coupling-compare-index.png",
        "coupling-summary.json",
    ] {
        let p = out_dir.join(file);
        assert!(
            p.metadata().map(|m| m.len() > 100).unwrap_or(false),
            "{} missing or empty",
            p.display()
        );
    }
    let csv = std::fs::read_to_string(out_dir.join("coupling-joint_space-index.csv")).unwrap();
    assert!(csv.starts_with("t_s,q_index_yaw_rad,q_d_index_yaw_rad,tau_index_yaw_nm"));
    assert_eq!(
        csv.lines().count(),
        6001,
        "one header and one row per control tick"
    );
    let _ = std::fs::remove_dir_all(&out_dir);
    // A bad scenario is one error line naming the key, exit 1.
    let bad = out_dir.with_extension("toml");
    std::fs::write(
        &bad,
        GOOD.replace("\"joint_space\"", "\"fuzzy\"")
            .replace("hand.urdf", r2_dir().join("hand.urdf").to_str().unwrap()),
    )
    .unwrap();
    let (mut out, mut err) = (Vec::new(), Vec::new());
    let code = sinew_cli::run(
        ["sinew", "simulate", bad.to_str().unwrap()],
        &mut out,
        &mut err,
        false,
    );
    let msg = String::from_utf8_lossy(&err);
    assert_eq!(code, 1);
    assert!(msg.contains("runs[0].controller"), "{msg}");
    let _ = std::fs::remove_file(&bad);
}

#[test]
fn disturbances_push_the_finger() {
    let with = GOOD.replace(
        "[[runs]]",
        "[[disturbances]]\nfinger = \"index\"\njoint = \"index_yaw\"\nstart_s = 0.2\nend_s = 0.6\ntorque_nm = 0.05\n\n[[runs]]",
    );
    let yaw = |text: &str| {
        let s = Scenario::from_str(text, "d.toml", &r2_dir(), "d").unwrap();
        let trace = run(&s, 0, &mut |_| {}).unwrap();
        trace.fingers[0]
            .samples
            .iter()
            .map(|x| (x.t, x.q[0]))
            .collect::<Vec<_>>()
    };
    let (quiet, pushed) = (yaw(GOOD), yaw(&with));
    // The disturbance is the only difference between the runs: 0.05 N·m against the yaw
    // stiffness of 1 N·m/rad moves the yaw by tens of milliradians while it acts, and the
    // runs agree before it starts.
    let diff = |from: f64, to: f64| {
        quiet
            .iter()
            .zip(&pushed)
            .filter(|((t, _), _)| *t >= from && *t < to)
            .map(|((_, a), (_, b))| (a - b).abs())
            .fold(0.0, f64::max)
    };
    let (before, during) = (diff(0.0, 0.2), diff(0.2, 0.6));
    assert!(
        before < 1e-12 && during > 0.02,
        "yaw difference {before} rad before the push, {during} rad during it"
    );
    let bad = with.replace("joint = \"index_yaw\"", "joint = \"index_nail\"");
    assert!(error_of(&bad).contains("disturbances[0].joint"));
}

/// The gripper's step scenario (a hand that is not R2, three fingers of n = 2, 1 and 4, derived
/// defaults): every finger of both paper laws keeps its tendons taut.
#[test]
fn gripper_step_keeps_every_tendon_taut() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../hands/examples/scenarios/gripper-step.toml"
    );
    let s = Scenario::from_file(path).unwrap();
    assert_eq!(s.fingers().len(), 3);
    let runs = run_all(&s);
    let sum = summary(s.name(), &runs);
    for run in sum["runs"].as_array().unwrap() {
        // Derived gains: the summary says the run had the taut guard and the integrator.
        assert_eq!(run["taut_guard"], true);
        for f in run["fingers"].as_array().unwrap() {
            assert_eq!(
                f["position_integrator"],
                serde_json::json!({ "rate_per_s": 5.0, "limit_rad": 0.2 })
            );
            let inside = f["tension_in_bounds_fraction"].as_f64().unwrap();
            assert!(
                inside >= 0.99 && f["slack_ticks"] == 0,
                "{} / {}: {inside} in the band, {} slack ticks",
                run["label"],
                f["name"],
                f["slack_ticks"]
            );
        }
    }
}

/// The grasp hand's closing scenario (`hands/grasp/scenarios/close.toml`): every finger ramps
/// from open to the grasp posture under the joint-space law, keeps its tendons taut and ends
/// within 0.05 rad of the posture on every joint.
#[test]
fn grasp_close_keeps_every_tendon_taut_and_reaches_the_posture() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../hands/grasp/scenarios/close.toml"
    );
    let s = Scenario::from_file(path).unwrap();
    assert!(s.warnings().is_empty(), "{:?}", s.warnings());
    assert_eq!(s.fingers().len(), 3);
    let runs = run_all(&s);
    let sum = summary(s.name(), &runs);
    for f in sum["runs"][0]["fingers"].as_array().unwrap() {
        let inside = f["tension_in_bounds_fraction"].as_f64().unwrap();
        assert!(
            inside >= 0.99 && f["slack_ticks"] == 0 && f["fault_ticks"] == 0,
            "{}: {inside} in the band, {} slack ticks",
            f["name"],
            f["slack_ticks"]
        );
    }
    for f in &runs[0].fingers {
        let last = f.samples.last().unwrap();
        let n = f.joints.len();
        for (name, (q, q_d)) in f.joints.iter().zip(last.q[..n].iter().zip(&last.q_d[..n])) {
            assert!((q - q_d).abs() < 0.05, "{name}: q {q} rad, q_d {q_d} rad");
        }
    }
}

/// Issue "Hardening": a setpoint beyond its joint's limits and a step after the end of the
/// run gave no warning.
#[test]
fn setpoints_beyond_limits_or_after_the_end_warn() {
    let ok = Scenario::from_str(GOOD, "good.toml", &r2_dir(), "good").unwrap();
    assert!(ok.warnings().is_empty(), "{:?}", ok.warnings());
    let beyond = GOOD.replace("steps = [[0.1, 0.5]]", "steps = [[0.1, 3.0]]");
    let s = Scenario::from_str(&beyond, "b.toml", &r2_dir(), "b").unwrap();
    assert!(
        s.warnings()
            .iter()
            .any(|w| w.contains("index_medial") && w.contains("limits")),
        "{:?}",
        s.warnings()
    );
    let late = GOOD.replace("steps = [[0.1, 0.5]]", "steps = [[2.0, 0.5]]");
    let s = Scenario::from_str(&late, "l.toml", &r2_dir(), "l").unwrap();
    assert!(
        s.warnings()
            .iter()
            .any(|w| w.contains("after the run ends")),
        "{:?}",
        s.warnings()
    );
}

/// Issue "What a person reads": a ramp became one `steps` entry per tick, and a joint that
/// never got near its setpoint was reported as settled.
#[test]
fn ramps_are_one_segment_and_unreached_setpoints_say_so() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../hands/examples");
    let text = r#"
hand = "planar_2dof.urdf"
duration_s = 1.5
gain_defaults = "derived"
[[fingers]]
name = "finger"
mode = "stiffness"
  [[fingers.setpoints]]
  joint = "joint1"
  ramp = { start_s = 0.2, end_s = 1.0, from = 0.0, to = 0.6 }
  [[fingers.setpoints]]
  joint = "joint2"
  steps = [[0.1, 3.0]]
[[runs]]
controller = "joint_space"
"#;
    let s = Scenario::from_str(text, "ramp.toml", &dir, "ramp").unwrap();
    // joint2's setpoint is beyond its 1.6 rad limit: a warning, and the joint stops short.
    assert!(s.warnings().iter().any(|w| w.contains("joint2")));
    let runs = run_all(&s);
    let sum = summary(s.name(), &runs);
    let f = &sum["runs"][0]["fingers"][0];
    assert_eq!(f["steps"].as_array().unwrap().len(), 2, "{}", f["steps"]);
    let ramps = f["ramps"].as_array().unwrap();
    assert_eq!(ramps.len(), 1);
    let j1 = &ramps[0]["joints"][0];
    let lag = j1["lag_s"].as_f64().unwrap();
    // Behind, and by less than the ramp lasts (joint2 pressing on its limit scales α down).
    assert!(lag > 0.0 && lag < 0.8, "lag {lag}");
    assert!(j1["rms_error_rad"].as_f64().unwrap() <= j1["peak_error_rad"].as_f64().unwrap());
    let j2 = &f["steps"][1]["joints"][1];
    assert_eq!(j2["reached_setpoint"], false, "{j2}");
    assert!(j2["steady_state_error_rad"].as_f64().unwrap() > 1.0);
}

/// Issue 25 ("Hardening, second round"): an absurd drive (`actuator_mass_kg = 1e308`,
/// `actuator_bandwidth_hz = 1e300`) made k_p = m_a ω_a² overflow and the step bound's
/// eigenvalue iteration spin for ever. Such values are refused at their key with the
/// plausible range, before anything is built (bounded work: the file is only read).
#[test]
fn absurd_drive_values_are_refused_at_their_key_with_the_range() {
    for (value, key) in [
        ("actuator_mass_kg = 1e308", "plant.actuator_mass_kg"),
        ("actuator_mass_kg = 1e-300", "plant.actuator_mass_kg"),
        ("actuator_mass_kg = nan", "plant.actuator_mass_kg"),
        (
            "actuator_bandwidth_hz = 1e300",
            "plant.actuator_bandwidth_hz",
        ),
        (
            "actuator_bandwidth_hz = 1e-300",
            "plant.actuator_bandwidth_hz",
        ),
        ("actuator_bandwidth_hz = inf", "plant.actuator_bandwidth_hz"),
    ] {
        let text = GOOD.replace(
            "duration_s = 1.0",
            &format!("duration_s = 1.0\n[plant]\n{value}"),
        );
        let msg = error_of(&text);
        assert!(msg.contains(&format!("key `{key}`")), "{value}: {msg}");
        assert!(msg.contains("plausible range"), "{value}: {msg}");
    }
    // The ends of the ranges are accepted.
    use sinew_scenario::scenario::{ACTUATOR_BANDWIDTH_RANGE_HZ, ACTUATOR_MASS_RANGE_KG};
    for (key, range) in [
        ("actuator_mass_kg", ACTUATOR_MASS_RANGE_KG),
        ("actuator_bandwidth_hz", ACTUATOR_BANDWIDTH_RANGE_HZ),
    ] {
        for v in range {
            let text = GOOD.replace(
                "duration_s = 1.0",
                &format!("duration_s = 1.0\n[plant]\n{key} = {v:e}"),
            );
            assert!(
                Scenario::from_str(&text, "ok.toml", &r2_dir(), "ok").is_ok(),
                "{key} = {v:e} refused"
            );
        }
    }
}

/// Issue 25: the step bound itself is NaN-safe and bounded. A drive whose k_p overflows,
/// given through the simulator's API (no scenario range in the way), is a typed error, not
/// an endless eigenvalue iteration; so is a non-finite tendon stiffness product.
#[test]
fn the_step_bound_refuses_non_finite_gains_with_a_typed_error() {
    use sinew_sim::hand_model::{HandModel, PlantOptions};
    use sinew_sim::{ActuatorParams, SimError};
    let hand = sinew_urdf::Hand::from_file(r2_dir().join("hand.urdf")).unwrap();
    for drive in [
        ActuatorParams {
            mass: 1e308,
            ..ActuatorParams::default()
        },
        ActuatorParams {
            bandwidth: 1e300,
            integral_rate: 0.0,
            ..ActuatorParams::default()
        },
        ActuatorParams {
            bandwidth: 1e160,
            integral_rate: 1e160,
            ..ActuatorParams::default()
        },
    ] {
        let options = PlantOptions {
            drive,
            ..PlantOptions::default()
        };
        let err = HandModel::from_hand_fingers(&hand, &["index"], &options)
            .map(|_| ())
            .unwrap_err();
        assert!(
            matches!(err.error, SimError::StepBoundInput { value, .. } if !value.is_finite()),
            "{drive:?}: {err}"
        );
        assert!(
            err.to_string()
                .contains("largest stable step cannot be derived")
        );
    }
}

/// Issue 25: 1 MHz physics with 1 MHz control was slow without a word. A run's physics
/// steps are capped at `MAX_PHYSICS_STEPS` (refused at `physics_rate_hz`, or at
/// `duration_s` when the rate is automatic), and the work of what is accepted is estimated
/// (`sinew simulate` prints it above 10 s). Only reads the files.
#[test]
fn physics_steps_are_capped_and_the_work_is_estimated() {
    use sinew_scenario::scenario::MAX_PHYSICS_STEPS;
    let fast = |duration: &str| {
        GOOD.replace(
            "duration_s = 1.0",
            &format!("duration_s = {duration}\nphysics_rate_hz = 1e6\ncontrol_rate_hz = 1e6"),
        )
    };
    let s = Scenario::from_str(&fast("2.0"), "fast.toml", &r2_dir(), "fast").unwrap();
    let w = s.work_estimate();
    assert_eq!((w.control_ticks, w.physics_steps, w.runs), (2e6, 2e6, 1));
    assert!(w.seconds > 10.0, "{w:?}");
    // 1 MHz physics at a 1 kHz tick: 200 s is 2e8 steps, beyond the cap.
    let long = GOOD.replace(
        "duration_s = 1.0",
        "duration_s = 200.0\nphysics_rate_hz = 1e6",
    );
    let msg = error_of(&long);
    assert!(msg.contains("key `physics_rate_hz`"), "{msg}");
    assert!(msg.contains("physics steps"), "{msg}");
    const { assert!(200.0 * 1e6 > MAX_PHYSICS_STEPS) };
    // set_duration keeps the cap.
    let mut s = Scenario::from_str(
        &GOOD.replace(
            "duration_s = 1.0",
            "duration_s = 1.0\nphysics_rate_hz = 1e6",
        ),
        "ok.toml",
        &r2_dir(),
        "ok",
    )
    .unwrap();
    assert!(s.set_duration(200.0).is_err());
    assert!(s.set_duration(50.0).is_ok());
}

/// `f_min_steps_n` steps the controller's lower bound during the run: the lowest desired
/// tension follows it (the file's f_min before, twice it after 0.5 s, back after 0.8 s).
#[test]
fn f_min_steps_move_the_lowest_tension() {
    let s0 = Scenario::from_str(GOOD, "good.toml", &r2_dir(), "good").unwrap();
    let f_min = s0.fingers()[0].bounds.f_min();
    let text = GOOD.replace(
        "mode = \"stiffness\"",
        &format!(
            "mode = \"stiffness\"\nf_min_steps_n = [[0.5, {}], [0.8, {f_min}]]",
            2.0 * f_min
        ),
    );
    let s = Scenario::from_str(&text, "steps.toml", &r2_dir(), "steps").unwrap();
    assert_eq!(
        s.fingers()[0].f_min_steps,
        vec![(0.5, 2.0 * f_min), (0.8, f_min)]
    );
    let trace = run(&s, 0, &mut |_| {}).unwrap();
    let finger = &trace.fingers[0];
    let m = finger.tendons.len();
    let lowest = |from: f64, to: f64| {
        (finger.samples.iter())
            .filter(|x| x.t >= from && x.t < to)
            .map(|x| x.f_d[..m].iter().copied().fold(f64::INFINITY, f64::min))
            .fold(f64::INFINITY, f64::min)
    };
    let (before, during, after) = (lowest(0.3, 0.5), lowest(0.5, 0.8), lowest(0.8, 1.0));
    assert!(
        (before - f_min).abs() < 1e-6 * f_min,
        "before: {before}, f_min {f_min}"
    );
    assert!(
        (during - 2.0 * f_min).abs() < 1e-6 * f_min,
        "during: {during}"
    );
    assert!((after - f_min).abs() < 1e-6 * f_min, "after: {after}");
    // The steps allocate nothing: the run allocates as much as the same run without them.
    let (_, with_steps) = count(|| run(&s, 0, &mut |_| {}).unwrap());
    let (_, without) = count(|| run(&s0, 0, &mut |_| {}).unwrap());
    assert_eq!(with_steps, without, "the f_min steps allocated");
}
