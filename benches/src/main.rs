//! `sinew-bench`: measures the real-time paths in one process and prints a report.
//!
//! `sinew-bench --json` prints one JSON object with the median nanoseconds per call of each
//! case; without `--json` it prints a table. Each case runs several passes over the same
//! inputs; the median over passes is reported.

use std::hint::black_box;
use std::time::Instant;

mod capability;

use serde_json::{Value, json};
use sinew_benches::{MatVec, lp_distribute, paper_grid_sample, r2_distributor};
use sinew_control::{
    ControllerConfig, FingerController, HandController, Measurement, Setpoint, TensionLaw,
    TorqueLaw, table_i,
};
use sinew_core::fixtures::r2_index;
use sinew_core::units::lbf_to_newtons;
use sinew_core::{Distribution, FixedVector, MAX_TENDONS, Method, TendonMap, TensionBounds};

/// The scenario timed by `sim_realtime_factor`: both fingers of the reference hand.
const SIM_SCENARIO: &str = r#"
hand = "hand.urdf"
duration_s = 4.0
physics_rate_hz = 10000
control_rate_hz = 1000
[[fingers]]
name = "index"
mode = "stiffness"
stiffness_nm_per_rad = [1.942066, 1.294711, 1.294711]
  [[fingers.setpoints]]
  joint = "index_proximal"
  steps = [[0.5, 0.785], [2.5, 0.0]]
  [[fingers.setpoints]]
  joint = "index_medial"
  steps = [[0.5, 1.571], [2.5, 0.0]]
[[fingers]]
name = "middle"
mode = "stiffness"
stiffness_nm_per_rad = [1.942066, 1.294711, 1.294711]
  [[fingers.setpoints]]
  joint = "middle_medial"
  steps = [[1.0, 1.0], [3.0, 0.0]]
[[runs]]
controller = "joint_space"
"#;

/// Points of the grid solved by the LP reference per pass.
const LP_POINTS: usize = 1_000;
/// How often the exact distribution sweeps those points per pass, beside one LP pass.
const EXACT_REPEATS: usize = 20;

/// Timed runs of [`SIM_SCENARIO`] (after one warm-up); the median is reported.
const SIM_TIMED_RUNS: usize = 5;

/// The reference hand, compiled in so that the report does not depend on the working
/// directory.
const REFERENCE_HAND: &str = include_str!("../../hands/robonaut2/hand.urdf");

/// A finger of R2's size (3 joints, 4 tendons) whose tendons run through guide sites.
const GUIDED_HAND: &str = include_str!("../../hands/examples/guided_3dof.urdf");

/// Postures timed on the guided finger (a walk over its joint box).
const GUIDED_POSTURES: usize = 2_000;

/// A stiffness controller (Table I's K) with `law` for `map` within `bounds`.
fn stiffness_controller(
    map: &TendonMap,
    bounds: TensionBounds,
    law: TensionLaw,
) -> FingerController {
    let config = ControllerConfig::new(table_i::stiffness_law(), law, bounds);
    FingerController::new(map, &config).expect("Table I gains are valid")
}

/// Joint positions q (q_d = 0) for which Table I's stiffness law commands each grid torque,
/// τ_d = K (0 − q) = τ: the controller ticks distribute the same torques as
/// `distribute_exact`.
fn grid_positions(grid: &[[f64; 3]]) -> Vec<[f64; 3]> {
    let TorqueLaw::Stiffness { stiffness } = table_i::stiffness_law() else {
        unreachable!("table_i::stiffness_law is a stiffness law")
    };
    grid.iter()
        .map(|tau| [0, 1, 2].map(|j| -tau[j] / stiffness[j]))
        .collect()
}

/// A plausible resting measurement of an R2-like finger (tensions 20–40 N, SI).
fn resting_measurement() -> Measurement {
    let mut m = Measurement::zeroed(3);
    m.f[..4].copy_from_slice(&[20.0, 30.0, 25.0, 40.0]);
    m.x[..4].copy_from_slice(&[0.010, 0.011, 0.012, 0.013]);
    m.x_dot[..4].copy_from_slice(&[1e-3, -1e-3, 2e-3, 0.0]);
    m
}

/// The guided finger (R(q) at every tick) against the same finger with its arms frozen at
/// the reference posture, over the same postures and setpoint, in one interleaved run; the
/// R(q) + P⁻¹(q) + distributor update alone; and the guided step scenario's realtime factor.
fn guided_cases(results: &mut serde_json::Map<String, Value>) {
    let hand = match sinew_urdf::Hand::from_str(GUIDED_HAND, "guided_3dof.urdf") {
        Ok(h) => h,
        Err(e) => {
            eprintln!("sinew-bench: guided cases skipped: {e}");
            return;
        }
    };
    let finger = &hand.fingers()[0];
    let Some(routing) = finger.routing() else {
        eprintln!("sinew-bench: guided cases skipped: the guided hand has no routing");
        return;
    };
    let n = finger.joints().len();
    let limits = finger.joint_limits();
    let config = ControllerConfig::new(
        TorqueLaw::Stiffness {
            stiffness: FixedVector::filled(0.3, n),
        },
        TensionLaw::JointSpace(table_i::joint_space_gains()),
        finger.bounds(),
    );
    let mut guided = FingerController::with_routing(finger.map(), routing, &config)
        .expect("Table I gains are valid");
    let mut frozen = FingerController::new(finger.map(), &config).expect("Table I gains are valid");
    // A deterministic walk over the box (golden-ratio steps per joint).
    let postures: Vec<[f64; 3]> = (0..GUIDED_POSTURES)
        .map(|s| {
            [0, 1, 2].map(|i| {
                let u = ((s as f64 + 0.5) * (0.618_034 + 0.1 * i as f64)).fract();
                limits[i][0] + u * (limits[i][1] - limits[i][0])
            })
        })
        .collect();
    let centre: Vec<f64> = limits.iter().map(|[lo, hi]| 0.5 * (lo + hi)).collect();
    let setpoint = Setpoint::position(&centre).expect("three joints");
    let (mut m_guided, mut m_frozen) = (resting_measurement(), resting_measurement());
    let mut map = finger.map().clone();
    let mut eval = sinew_core::RoutingEval::default();
    let mut dist =
        sinew_core::TensionDistributor::new(finger.map(), finger.bounds(), Method::Exact)
            .expect("eq. 9 holds");
    let (mut faults_guided, mut faults_frozen, mut updates_failed) = (0usize, 0usize, 0usize);
    let medians = interleaved_medians(
        51,
        postures.len(),
        &mut [
            &mut || {
                for q in &postures {
                    m_guided.q[..3].copy_from_slice(black_box(q));
                    let cmd = guided.tick(&m_guided, &setpoint);
                    faults_guided += usize::from(black_box(cmd).fault().is_some());
                }
            },
            &mut || {
                for q in &postures {
                    m_frozen.q[..3].copy_from_slice(black_box(q));
                    let cmd = frozen.tick(&m_frozen, &setpoint);
                    faults_frozen += usize::from(black_box(cmd).fault().is_some());
                }
            },
            &mut || {
                for q in &postures {
                    let ok = routing.map_at(black_box(q), &mut eval, &mut map).is_ok()
                        && dist.set_map(&map).is_ok();
                    updates_failed += usize::from(!black_box(ok));
                }
            },
        ],
    );
    assert_eq!(
        faults_guided + faults_frozen + updates_failed,
        0,
        "the guided benchmark postures are inside the validated box"
    );
    results.insert(
        "tick_joint_space_guided".into(),
        json!({
            "ns_per_call": medians[0],
            "x_constant_arms": medians[0] / medians[1],
            "constant_arms_ns_per_call": medians[1],
            "postures": postures.len(),
        }),
    );
    results.insert(
        "routing_update".into(),
        json!({ "ns_per_call": medians[2], "what": "R(q), l(q), P⁻¹(q) in closed form and the distributor's rows" }),
    );
    let base = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../hands/examples/scenarios");
    let text = include_str!("../../hands/examples/scenarios/guided-step.toml");
    match sinew_scenario::scenario::Scenario::from_str(text, "guided-step", &base, "guided-step") {
        Ok(sim) => {
            let (factor, best, runs) = realtime_factor(&sim);
            results.insert(
                "sim_realtime_factor_guided".into(),
                json!({
                    "factor": factor,
                    "factor_best": best,
                    "timed_runs": runs,
                    "simulated_s": sim.duration_s(),
                    "physics_rate_hz": sim.physics_rate_hz(),
                    "control_rate_hz": sim.control_rate_hz(),
                }),
            );
        }
        Err(e) => eprintln!("sinew-bench: sim_realtime_factor_guided skipped: {e}"),
    }
}

/// The realtime factor of run 0 of `sim` (simulated s per wall s, one core): one warm-up
/// run, then [`SIM_TIMED_RUNS`] timed runs that record into the previous run's buffers (a
/// real-time loop keeps its logs preallocated; fresh pages would time the kernel's page
/// faults instead of the simulation). Returns (median, best, timed runs).
fn realtime_factor(sim: &sinew_scenario::scenario::Scenario) -> (f64, f64, usize) {
    let mut trace = sinew_scenario::run::run(sim, 0, &mut |_| {}).ok();
    let mut factors = Vec::new();
    for _ in 0..SIM_TIMED_RUNS {
        let t = Instant::now();
        trace = sinew_scenario::run::run_reusing(sim, 0, trace.take(), &mut |_| {}).ok();
        black_box(&trace);
        if trace.is_some() {
            factors.push(sim.duration_s() / t.elapsed().as_secs_f64());
        }
    }
    factors.sort_by(f64::total_cmp);
    let median = factors.get(factors.len() / 2).copied().unwrap_or(f64::NAN);
    let best = factors.last().copied().unwrap_or(f64::NAN);
    (median, best, factors.len())
}

/// Runs every case's pass in turn, `passes` rounds (after one warm-up round), so that slow
/// phases of a noisy machine hit all cases alike; returns each case's median ns per call.
fn interleaved_medians(passes: usize, calls: usize, cases: &mut [&mut dyn FnMut()]) -> Vec<f64> {
    interleaved_medians_counted(passes, &vec![calls; cases.len()], cases)
}

/// [`interleaved_medians`] with its own number of calls per pass for each case.
fn interleaved_medians_counted(
    passes: usize,
    calls: &[usize],
    cases: &mut [&mut dyn FnMut()],
) -> Vec<f64> {
    for case in cases.iter_mut() {
        case();
    }
    let mut samples = vec![Vec::with_capacity(passes); cases.len()];
    for _ in 0..passes {
        for ((case, out), &n) in cases.iter_mut().zip(&mut samples).zip(calls) {
            let t = Instant::now();
            case();
            out.push(t.elapsed().as_nanos() as f64 / n as f64);
        }
    }
    samples
        .into_iter()
        .map(|mut v| {
            v.sort_by(f64::total_cmp);
            v[v.len() / 2]
        })
        .collect()
}

fn main() {
    let json_out = std::env::args().skip(1).any(|a| a == "--json");
    if let Some(bad) = std::env::args().skip(1).find(|a| a != "--json") {
        eprintln!("sinew-bench: unknown argument `{bad}` (the only option is --json)");
        std::process::exit(2);
    }
    let started = Instant::now();
    let grid = paper_grid_sample(20_000);
    let map = r2_index();

    let matvec = MatVec::new(&map);
    let (mut out, mut out_sized) = ([0.0; MAX_TENDONS], [0.0; MAX_TENDONS]);
    let exact = r2_distributor(Method::Exact);
    let paper = r2_distributor(Method::PAPER);
    let (mut result_exact, mut result_paper) = (Distribution::zeroed(4), Distribution::zeroed(4));
    let (mut scaled_exact, mut scaled_paper) = (0usize, 0usize);

    // Controller ticks on one R2 index finger (Table I gains, the study's bounds), driven over
    // the same grid torques as the distribution through the stiffness law.
    let study_bounds = exact.bounds();
    let positions = grid_positions(&grid);
    let mut joint_ctrl = stiffness_controller(
        &map,
        study_bounds,
        TensionLaw::JointSpace(table_i::joint_space_gains()),
    );
    let mut tendon_ctrl = stiffness_controller(
        &map,
        study_bounds,
        TensionLaw::TendonSpace(table_i::tendon_space_gains()),
    );
    let setpoint = Setpoint::zeroed(3);
    let (mut m_joint, mut m_tendon) = (resting_measurement(), resting_measurement());
    let (mut faults_joint, mut faults_tendon, mut faults_hand) = (0usize, 0usize, 0usize);

    // All fingers of the reference hand (hands/robonaut2/hand.urdf), joint-space law, each
    // with the bounds from the file.
    let reference = sinew_urdf::Hand::from_str(REFERENCE_HAND, "hands/robonaut2/hand.urdf")
        .expect("the reference hand loads");
    let mut hand = HandController::new(
        reference
            .fingers()
            .iter()
            .map(|f| {
                let ctrl = stiffness_controller(
                    f.map(),
                    f.bounds(),
                    TensionLaw::JointSpace(table_i::joint_space_gains()),
                );
                (f.name().to_owned(), ctrl)
            })
            .collect(),
    )
    .expect("finger names are unique");
    let mut hand_measurements: Vec<Measurement> = vec![resting_measurement(); hand.len()];
    let hand_setpoints = hand.setpoint_buffer();

    let medians = interleaved_medians(
        51,
        grid.len(),
        &mut [
            &mut || {
                for tau in &grid {
                    matvec.apply(black_box(tau), &mut out);
                    black_box(&out);
                }
            },
            &mut || {
                for tau in &grid {
                    matvec.apply_sized(black_box(tau), &mut out_sized);
                    black_box(&out_sized);
                }
            },
            // The same loop body as the product's: the results' counts are taken in an
            // untimed pass below.
            &mut || {
                for tau in &grid {
                    let _ = exact.distribute_into(black_box(tau), &mut result_exact);
                    black_box(&result_exact);
                }
            },
            &mut || {
                for tau in &grid {
                    let _ = paper.distribute_into(black_box(tau), &mut result_paper);
                    black_box(&result_paper);
                }
            },
            // Each pass counts faulted ticks (of every finger) in a local; all must be zero.
            &mut || {
                let mut faults = 0;
                for q in &positions {
                    m_joint.q[..3].copy_from_slice(black_box(q));
                    let cmd = joint_ctrl.tick(&m_joint, &setpoint);
                    faults += usize::from(black_box(cmd).fault().is_some());
                }
                faults_joint += faults;
            },
            &mut || {
                let mut faults = 0;
                for q in &positions {
                    m_tendon.q[..3].copy_from_slice(black_box(q));
                    let cmd = tendon_ctrl.tick(&m_tendon, &setpoint);
                    faults += usize::from(black_box(cmd).fault().is_some());
                }
                faults_tendon += faults;
            },
            &mut || {
                let mut faults = 0;
                for q in &positions {
                    for m in &mut hand_measurements {
                        m.q[..3].copy_from_slice(black_box(q));
                    }
                    let cmds = hand.tick(&hand_measurements, &hand_setpoints);
                    faults += black_box(cmds)
                        .iter()
                        .filter(|c| c.fault().is_some())
                        .count();
                }
                faults_hand += faults;
            },
        ],
    );
    assert_eq!(
        faults_joint + faults_tendon + faults_hand,
        0,
        "the benchmark inputs are valid measurements"
    );
    // The sized product's median moves to the end, so that the rest keep their indices.
    let mut medians = medians;
    let sized = medians.remove(1);
    let baseline = medians[0];
    // The counts, outside the timed loops.
    for tau in &grid {
        scaled_exact += usize::from(exact.distribute(tau).is_ok_and(|r| r.scaled()));
        scaled_paper += usize::from(paper.distribute(tau).is_ok_and(|r| r.scaled()));
    }
    let mut results = serde_json::Map::new();
    results.insert("matvec_baseline".into(), json!({ "ns_per_call": baseline }));
    results.insert(
        "matvec_sized".into(),
        json!({ "ns_per_call": sized, "what": "A τ with constant loop bounds per size, as the distributor computes c = Â τ" }),
    );
    for (key, ns, scaled) in [
        ("distribute_exact", medians[1], scaled_exact),
        ("distribute_paper", medians[2], scaled_paper),
    ] {
        results.insert(
            key.into(),
            json!({ "ns_per_call": ns, "x_matvec": ns / baseline, "x_matvec_sized": ns / sized, "scaled_fraction": scaled as f64 / grid.len() as f64 }),
        );
    }
    for (key, ns) in [
        ("tick_joint_space", medians[3]),
        ("tick_tendon_space", medians[4]),
    ] {
        results.insert(
            key.into(),
            json!({ "ns_per_call": ns, "x_distribute_exact": ns / medians[1] }),
        );
    }
    results.insert(
        "hand_tick".into(),
        json!({ "ns_per_call": medians[5], "fingers": hand.len() }),
    );
    // The LP reference, interleaved with the exact distribution over the same points (the
    // exact case repeats them to fill a pass of comparable length) so that the ratio compares
    // two measurements from the same moments of a noisy machine.
    let lp_points = &grid[..LP_POINTS];
    let (f_min, f_max) = (lbf_to_newtons(2.0), lbf_to_newtons(40.0));
    let lp_medians = interleaved_medians_counted(
        9,
        &[lp_points.len(), lp_points.len() * EXACT_REPEATS],
        &mut [
            &mut || {
                for tau in lp_points {
                    black_box(lp_distribute(&map, black_box(tau), f_min, f_max));
                }
            },
            &mut || {
                for _ in 0..EXACT_REPEATS {
                    for tau in lp_points {
                        black_box(exact.distribute_into(black_box(tau), &mut result_exact)).ok();
                    }
                }
            },
        ],
    );
    results.insert(
        "lp_microlp".into(),
        json!({ "ns_per_call": lp_medians[0], "x_exact": lp_medians[0] / lp_medians[1] }),
    );

    guided_cases(&mut results);
    capability::capability_cases(&mut results, &map, exact.bounds());

    // The whole reference hand simulated at the scenario rates (10 kHz physics, 1 kHz
    // control), joint-space law, a step on every pitch joint: simulated s per wall s, one core.
    let base = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../hands/robonaut2");
    let sim =
        sinew_scenario::scenario::Scenario::from_str(SIM_SCENARIO, "sim-bench", &base, "sim-bench");
    match sim {
        Ok(sim) => {
            let (factor, best, runs) = realtime_factor(&sim);
            results.insert(
                "sim_realtime_factor".into(),
                json!({
                    "factor": factor,
                    "factor_best": best,
                    "timed_runs": runs,
                    "fingers": sim.fingers().len(),
                    "simulated_s": sim.duration_s(),
                    "physics_rate_hz": sim.physics_rate_hz(),
                    "control_rate_hz": sim.control_rate_hz(),
                }),
            );
            // The same scenario with the implicit integrator at 1 kHz physics (one step per
            // control tick), in the same run.
            let mut implicit = sim.clone();
            match implicit.set_integrator(sinew_sim::Integrator::Implicit, Some(1_000.0)) {
                Ok(()) => {
                    let (factor_1ms, best_1ms, runs_1ms) = realtime_factor(&implicit);
                    results.insert(
                        "sim_realtime_factor_implicit_1ms".into(),
                        json!({
                            "factor": factor_1ms,
                            "factor_best": best_1ms,
                            "timed_runs": runs_1ms,
                            "x_semi_implicit_0_1ms": factor_1ms / factor,
                            "fingers": implicit.fingers().len(),
                            "simulated_s": implicit.duration_s(),
                            "physics_rate_hz": implicit.physics_rate_hz(),
                            "control_rate_hz": implicit.control_rate_hz(),
                            "integrator": implicit.integrator().to_string(),
                        }),
                    );
                }
                Err(e) => eprintln!("sinew-bench: sim_realtime_factor_implicit_1ms skipped: {e}"),
            }
        }
        Err(e) => eprintln!("sinew-bench: sim_realtime_factor skipped: {e}"),
    }

    // One ClosedLoop tick of the reference hand (sensors, both controllers, ten physics steps
    // per finger) without recording, and the physics step per finger it implies; the same
    // with the implicit integrator (one 1 ms step per finger), interleaved with it.
    let implicit_plant = sinew_sim::PlantOptions {
        integrator: sinew_sim::Integrator::Implicit,
        ..sinew_sim::PlantOptions::default()
    };
    let loops = sinew_urdf::Hand::from_str(REFERENCE_HAND, "hand.urdf")
        .map_err(|e| e.to_string())
        .and_then(|hand| {
            let build = |plant: &sinew_sim::PlantOptions| {
                sinew_scenario::ClosedLoop::for_hand(
                    &hand,
                    plant,
                    &sinew_scenario::LoopOptions::default(),
                )
                .map_err(|e| e.to_string())
            };
            Ok((
                build(&sinew_sim::PlantOptions::default())?,
                build(&implicit_plant)?,
            ))
        });
    match loops {
        Ok((mut cl, mut cl_implicit)) => {
            for c in [&mut cl, &mut cl_implicit] {
                for (i, q) in [[0.0, 0.785, 1.571], [0.0, 0.5, 1.0]].iter().enumerate() {
                    c.set_position(i, q).ok();
                }
            }
            const TICKS: usize = 1_000;
            let ns = interleaved_medians(
                7,
                TICKS,
                &mut [
                    &mut || {
                        for _ in 0..TICKS {
                            black_box(cl.tick()).ok();
                        }
                    },
                    &mut || {
                        for _ in 0..TICKS {
                            black_box(cl_implicit.tick()).ok();
                        }
                    },
                ],
            );
            for (key, c, ns) in [
                ("closed_loop_tick", &cl, ns[0]),
                ("closed_loop_tick_implicit_1ms", &cl_implicit, ns[1]),
            ] {
                let steps = (c.substeps() * c.sim().fingers().len()) as f64;
                results.insert(
                    key.into(),
                    json!({
                        "ns_per_call": ns,
                        "ns_per_physics_step_per_finger": ns / steps,
                        "fingers": c.sim().fingers().len(),
                        "substeps": c.substeps(),
                    }),
                );
            }
        }
        Err(e) => eprintln!("sinew-bench: closed_loop_tick skipped: {e}"),
    }

    // Loading a hand file of 20 000 extra links (positions from a line table: linear time; a
    // scan from the start per element took about 20 s here).
    {
        let extra: String = (0..20_000)
            .map(|i| {
                format!(
                    "<link name=\"x{i}\"/><joint name=\"xj{i}\" type=\"fixed\"><parent link=\"palm\"/><child link=\"x{i}\"/></joint>\n"
                )
            })
            .collect();
        let big = REFERENCE_HAND.replacen("</robot>", &format!("{extra}</robot>"), 1);
        let t = Instant::now();
        let loaded = sinew_urdf::Hand::from_str(&big, "big.urdf").is_ok();
        results.insert(
            "load_hand_20k_links".into(),
            json!({ "seconds": t.elapsed().as_secs_f64(), "loaded": loaded, "bytes": big.len() }),
        );
    }

    let report = json!({
        "finger": "robonaut2 index (eq. 12), bounds [2, 40] lb",
        "points": grid.len(),
        "unit": "median ns per call",
        "cases": Value::Object(results.clone()),
        "elapsed_s": started.elapsed().as_secs_f64(),
    });
    let mut flat = results;
    for (k, v) in report.as_object().into_iter().flatten() {
        if k != "cases" {
            flat.insert(k.clone(), v.clone());
        }
    }
    if json_out {
        println!("{}", Value::Object(flat));
    } else {
        println!(
            "sinew-bench: {} points of the paper's grid, median ns per call",
            grid.len()
        );
        for (k, v) in &flat {
            if let Some(ns) = v.get("ns_per_call").and_then(Value::as_f64) {
                println!("  {k:<20} {ns:>12.1} ns");
            }
        }
        println!("  elapsed {:.1} s", started.elapsed().as_secs_f64());
    }
}
