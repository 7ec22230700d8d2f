//! sinew-sim with guided tendons: routes through sites fixed on the links, so the moment arms
//! R(q) and the excursions e(q) change with the posture (`docs/simulation.md`, "Guided
//! tendons"). The tendon forces must be conservative (energy), the torque R(q) f, ė = R(q)ᵀ q̇,
//! the start and the step bound must use the routing, and a step must not allocate.

use sinew_core::{MAX_TENDONS, RoutingEval, RoutingFrame, RoutingSite, TendonMap, TendonRouting};
use sinew_sim::nalgebra::Vector3;
use sinew_sim::{
    BodySpec, Coupling, FingerChain, FingerModel, FingerParams, FingerSim, FingerState, HandSim,
    SimError, TendonParams,
};

use crate::alloc_counter::count;

const IDENTITY: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
/// Proximal link length, m.
const L1: f64 = 0.045;
/// Joint ranges of the test finger, rad.
const LIMITS: [(f64, f64); 2] = [(-0.4, 1.4), (-0.3, 1.5)];

/// A planar two-joint finger (axes along z, links along x). The distal link's centre of mass
/// sits on its joint axis, so M is constant (C = 0): semi-implicit Euler is then symplectic
/// and any energy drift would come from the tendon forces.
fn chain() -> FingerChain {
    let mut bodies = vec![
        BodySpec::simple(
            "proximal",
            Coupling::Actuated(0),
            [0.0; 3],
            [0.0, 0.0, 1.0],
            0.020,
            [0.0225, 0.0, 0.0],
            [1e-6, 1e-6, 4e-6],
        ),
        BodySpec::simple(
            "distal",
            Coupling::Actuated(1),
            [L1, 0.0, 0.0],
            [0.0, 0.0, 1.0],
            0.012,
            [0.0, 0.0, 0.0],
            [1e-6, 1e-6, 3e-6],
        ),
    ];
    for (b, l) in bodies.iter_mut().zip(LIMITS) {
        b.limits = Some(l);
    }
    FingerChain::new(bodies).unwrap()
}

fn site(frame: Option<usize>, x: f64, y: f64) -> RoutingSite {
    RoutingSite {
        frame,
        point: [x, y, 0.0],
    }
}

/// Tendon 0 flexes both joints through sites on the +y side (far from the proximal joint,
/// close to the distal one), tendon 1 extends both through sites on the −y side (close to
/// the proximal joint, far from the distal one), tendon 2 is a pulley-only extensor of the
/// proximal and flexor of the distal joint (6 mm each). The guided arms change by up to a
/// factor of 3 over the joint ranges; the finger stays tendon-controllable there.
fn routing() -> TendonRouting {
    let frames = [
        RoutingFrame {
            parent: None,
            rotation: IDENTITY,
            translation: [0.0; 3],
            axis: [0.0, 0.0, 1.0],
            joint: 0,
            multiplier: 1.0,
            offset: 0.0,
        },
        RoutingFrame {
            parent: Some(0),
            rotation: IDENTITY,
            translation: [L1, 0.0, 0.0],
            axis: [0.0, 0.0, 1.0],
            joint: 1,
            multiplier: 1.0,
            offset: 0.0,
        },
    ];
    let flexor = vec![
        site(None, -0.012, 0.010),
        site(Some(0), 0.012, 0.010),
        site(Some(0), L1 - 0.004, 0.0025),
        site(Some(1), 0.004, 0.0025),
    ];
    let extensor = vec![
        site(None, -0.002, -0.003),
        site(Some(0), 0.002, -0.003),
        site(Some(0), L1 - 0.003, -0.009),
        site(Some(1), 0.003, -0.009),
    ];
    let radii = [[0.0, 0.0, -0.006], [0.0, 0.0, 0.006]];
    TendonRouting::new(&radii, &frames, &[flexor, extensor, Vec::new()]).unwrap()
}

fn eval(routing: &TendonRouting, q: &[f64]) -> RoutingEval {
    let mut e = RoutingEval::default();
    routing.evaluate(q, &mut e);
    e
}

/// The tendon map at q = 0 (the reference posture).
fn reference_map(routing: &TendonRouting) -> TendonMap {
    TendonMap::from_radii(2, &eval(routing, &[0.0, 0.0]).radii, None).unwrap()
}

/// `(points + 1)²` postures spanning [`LIMITS`], corners included.
fn workspace_grid(points: usize) -> Vec<[f64; 2]> {
    let at = |a: usize, i: usize| {
        let (lo, hi) = LIMITS[a];
        lo + (hi - lo) * i as f64 / points as f64
    };
    (0..=points)
        .flat_map(|i| (0..=points).map(move |j| [at(0, i), at(1, j)]))
        .collect()
}

/// Conservative parameters: no tendon damping, no conduit friction, stiffness `k`.
fn conservative_params(k: f64) -> FingerParams {
    let mut p = FingerParams::defaults(3).without_conduit_friction();
    for t in &mut p.tendons {
        *t = TendonParams {
            stiffness: k,
            damping: 0.0,
        };
    }
    p
}

fn guided_model(params: &FingerParams) -> FingerModel {
    let r = routing();
    FingerModel::with_routing(chain(), reference_map(&r), Some(r), params).unwrap()
}

#[test]
fn the_test_routing_is_posture_dependent_and_controllable() {
    let r = routing();
    assert!(r.has_sites());
    let (a, b) = (eval(&r, &[0.0, 0.0]), eval(&r, &[1.0, 1.2]));
    // Flexor arms positive, extensor arms negative, as built, and they change with the
    // posture.
    assert!((a.radii[0][0] - 0.010).abs() < 1e-9 && (a.radii[1][0] - 0.0025).abs() < 1e-9);
    assert!((a.radii[0][1] + 0.003).abs() < 1e-9 && (a.radii[1][1] + 0.009).abs() < 1e-9);
    assert!((a.radii[0][0] - b.radii[0][0]).abs() > 3e-3, "{a:?} {b:?}");
    assert!((a.radii[1][1] - b.radii[1][1]).abs() > 2e-3, "{a:?} {b:?}");
    // Tendon-controllable over the workspace (a map exists on a grid, corners included).
    let mut map = reference_map(&r);
    let mut e = RoutingEval::default();
    for q in workspace_grid(8) {
        r.map_at(&q, &mut e, &mut map)
            .unwrap_or_else(|err| panic!("at {q:?}: {err}"));
    }
}

/// Kinetic + gravity + tendon spring energy of `sim` (the tendons anchored at `x`).
fn total_energy(sim: &mut FingerSim, params: &FingerParams) -> f64 {
    let mut e = [0.0; MAX_TENDONS];
    let s = *sim.state();
    sim.model().excursions(&s.q[..2], &mut e);
    let spring: f64 = (0..3)
        .map(|k| {
            let d = (s.x[k] - e[k]).max(0.0);
            0.5 * params.tendons[k].stiffness * d * d
        })
        .sum();
    sim.link_energy() + spring
}

/// How far the total energy strayed from its start in a release.
struct Drift {
    /// Largest |E − E₀| over the first tenth of the run, J.
    early: f64,
    /// Largest |E − E₀| over the whole run, J.
    whole: f64,
    /// Peak kinetic energy (the energy exchanged), J.
    peak_kinetic: f64,
}

/// Releases the guided finger from a deflected posture with the tendons anchored (the
/// actuator ends put back after every step) and records the total energy over `seconds`.
fn energy_drift(dt: f64, seconds: f64) -> Drift {
    let params = conservative_params(3000.0);
    let model = guided_model(&params);
    let mut sim = FingerSim::new(model, &[0.2, 0.3], 20.0).unwrap();
    sim.set_gravity(Vector3::new(0.0, -9.81, 0.0)).unwrap();
    let anchored = *sim.state();
    // Deflect the joints with the actuator ends held where they were: the tendons now pull
    // the finger back (and beyond) from a posture 0.25 rad away.
    let mut s = anchored;
    s.q[0] += 0.25;
    s.q[1] -= 0.25;
    sim.set_state(s).unwrap();
    let e0 = total_energy(&mut sim, &params);
    let hold = [anchored.x[0], anchored.x[1], anchored.x[2]];
    let steps = (seconds / dt).round() as usize;
    let mut d = Drift {
        early: 0.0,
        whole: 0.0,
        peak_kinetic: 0.0,
    };
    let mut kin = sinew_sim::Kinematics::new();
    let chain = sim.model().chain().clone();
    for i in 0..steps {
        sim.step(dt, &hold).unwrap();
        let mut s: FingerState = *sim.state();
        s.x = anchored.x;
        s.xd = anchored.xd;
        sim.set_state(s).unwrap();
        if i % 10 == 0 {
            let err = (total_energy(&mut sim, &params) - e0).abs();
            d.whole = d.whole.max(err);
            if i < steps / 10 {
                d.early = d.whole;
            }
            kin.update(&chain, &s.q[..2], &s.qd[..2]);
            d.peak_kinetic = d.peak_kinetic.max(kin.kinetic_energy(&chain));
            assert!(
                sim.outputs().tension_finger[..3].iter().all(|&f| f > 0.0),
                "the tendons stay taut: {:?}",
                sim.outputs().tension_finger
            );
            for (a, (lo, hi)) in LIMITS.iter().enumerate() {
                assert!(s.q[a] > *lo && s.q[a] < *hi, "inside the limits: {:?}", s.q);
            }
        }
    }
    d
}

#[test]
fn guided_tendons_conserve_energy() {
    // M is constant here, so semi-implicit Euler is symplectic: the energy error is bounded
    // (no drift) and of order h. A torque that were not −∂V/∂q of the spring energy
    // ½ k (x − e(q))² would pump or drain energy every swing instead.
    let coarse = energy_drift(2e-6, 1.0);
    let fine = energy_drift(1e-6, 1.0);
    let rel = |d: &Drift| d.whole / d.peak_kinetic;
    eprintln!(
        "energy error / peak kinetic energy {:.3e} J: {:.3e} at 2 µs, {:.3e} at 1 µs (first 0.1 s: {:.3e})",
        fine.peak_kinetic,
        rel(&coarse),
        rel(&fine),
        fine.early / fine.peak_kinetic
    );
    assert!(
        fine.peak_kinetic > 1e-4,
        "the finger must swing: {} J",
        fine.peak_kinetic
    );
    assert!(
        rel(&fine) < 2e-4,
        "energy error {} of the peak kinetic energy",
        rel(&fine)
    );
    assert!(
        rel(&fine) < 0.7 * rel(&coarse),
        "the error must fall with the step ({} → {})",
        rel(&coarse),
        rel(&fine)
    );
    assert!(
        fine.whole < 1.5 * fine.early,
        "bounded, not drifting: {} over 1 s vs {} over the first 0.1 s",
        fine.whole,
        fine.early
    );
}

#[test]
fn the_torque_is_r_of_q_times_the_finger_tension() {
    let mut params = FingerParams::defaults(3);
    params.tendons[0].damping = 20.0;
    let model = guided_model(&params);
    let r = routing();
    let mut sim = FingerSim::new(model, &[0.3, 0.6], 15.0).unwrap();
    let mut s = *sim.state();
    s.q[0] = 0.9;
    s.q[1] = 1.1;
    s.qd[0] = 0.7;
    s.qd[1] = -1.3;
    // Every tendon taut at the new posture (x from its excursions), tendon 0 the most.
    let mut e0 = [0.0; MAX_TENDONS];
    sim.model().excursions(&s.q[..2], &mut e0);
    for k in 0..3 {
        s.x[k] = e0[k] + 15.0 / params.tendons[k].stiffness;
    }
    s.x[0] += 0.001;
    s.xd[1] = 0.01;
    sim.set_state(s).unwrap();
    let x = [s.x[0] + 0.002, s.x[1], s.x[2]];
    sim.step(1e-5, &x).unwrap();
    let out = *sim.outputs();
    let ev = eval(&r, &s.q[..2]);
    let mut e = [0.0; MAX_TENDONS];
    r.excursions(&ev, &s.q[..2], &mut e[..3]);
    for k in 0..3 {
        // Stretch from the geometric length, rate from R(q)ᵀ q̇.
        let ed: f64 = (0..2).map(|i| ev.radii[i][k] * s.qd[i]).sum();
        let expected = params.tendons[k].tension(s.x[k] - e[k], s.xd[k] - ed);
        assert!(
            (out.tension_finger[k] - expected).abs() < 1e-9 * expected.max(1.0),
            "tendon {k}: {} vs {expected}",
            out.tension_finger[k]
        );
        assert!(out.tension_finger[k] > 1.0);
    }
    for i in 0..2 {
        let tau: f64 = (0..3).map(|k| ev.radii[i][k] * out.tension_finger[k]).sum();
        assert!(
            (out.joint_torque[i] - tau).abs() < 1e-12,
            "joint {i}: {} vs {tau}",
            out.joint_torque[i]
        );
        // … and differs from the torque of the reference map, so the test can fail.
        let tau0: f64 = (0..3)
            .map(|k| sim.model().map().radii(i)[k] * out.tension_finger[k])
            .sum();
        assert!((tau - tau0).abs() > 1e-3, "joint {i}: {tau} vs {tau0}");
    }
    // The model's R(q) is the routing's.
    let arms = sim.model().radii_at(&s.q[..2]);
    assert_eq!(arms, ev.radii);
}

#[test]
fn the_excursion_rate_is_r_of_q_transposed_times_the_joint_rate() {
    let model = guided_model(&FingerParams::defaults(3));
    let r = routing();
    for (q, qd) in [
        ([0.0, 0.0], [1.0, 0.0]),
        ([0.3, 0.9], [-0.4, 1.1]),
        ([1.2, -0.2], [0.8, 0.8]),
    ] {
        let h = 1e-6;
        let (mut ep, mut em) = ([0.0; MAX_TENDONS], [0.0; MAX_TENDONS]);
        model.excursions(&[q[0] + h * qd[0], q[1] + h * qd[1]], &mut ep);
        model.excursions(&[q[0] - h * qd[0], q[1] - h * qd[1]], &mut em);
        let ev = eval(&r, &q);
        for k in 0..3 {
            let fd = (ep[k] - em[k]) / (2.0 * h);
            let exact: f64 = (0..2).map(|i| ev.radii[i][k] * qd[i]).sum();
            assert!(
                (fd - exact).abs() < 1e-8,
                "q {q:?} tendon {k}: {fd} vs {exact}"
            );
        }
    }
    // e(0) = 0.
    let mut e = [1.0; MAX_TENDONS];
    model.excursions(&[0.0, 0.0], &mut e);
    assert!(e[..3].iter().all(|v| v.abs() < 1e-15), "{e:?}");
}

#[test]
fn a_guided_finger_starts_from_its_excursions() {
    let params = FingerParams::defaults(3);
    let model = guided_model(&params);
    let q0 = [0.7, 0.9];
    let mut e = [0.0; MAX_TENDONS];
    model.excursions(&q0, &mut e);
    let r = routing();
    let ev = eval(&r, &q0);
    // Not what the constant arms R⁰ or R(0) would give.
    let linear: f64 = (0..2).map(|i| ev.radii[i][0] * q0[i]).sum();
    assert!((linear - e[0]).abs() > 1e-4);
    let sim = FingerSim::new(model, &q0, 12.0).unwrap();
    for k in 0..3 {
        let expected = e[k] + 12.0 / params.tendons[k].stiffness;
        assert!((sim.state().x[k] - expected).abs() < 1e-15);
    }
    // At rest there, every tendon pulls the pre-tension.
    let mut sim = sim;
    sim.set_gravity(Vector3::zeros()).unwrap();
    let hold = [sim.state().x[0], sim.state().x[1], sim.state().x[2]];
    sim.step(1e-5, &hold).unwrap();
    for k in 0..3 {
        assert!((sim.outputs().tension_finger[k] - 12.0).abs() < 1e-9);
    }
}

#[test]
fn the_step_bound_covers_the_guided_workspace() {
    let params = FingerParams::defaults(3);
    let guided = guided_model(&params);
    let r = routing();
    let bound = guided.step_bound().max_step;
    // No looser than the constant-arm bound with the arms of any posture of the workspace.
    let mut loosest_constant: f64 = 0.0;
    let mut tightest_constant = f64::INFINITY;
    for q in workspace_grid(6) {
        let map = TendonMap::from_radii(2, &eval(&r, &q).radii, None).unwrap();
        let constant = FingerModel::new(chain(), map, &params).unwrap();
        let b = constant.step_bound().max_step;
        loosest_constant = loosest_constant.max(b);
        tightest_constant = tightest_constant.min(b);
    }
    eprintln!(
        "guided bound {bound:.4e} s; constant-arm bounds over the workspace {tightest_constant:.4e} … {loosest_constant:.4e} s"
    );
    assert!(bound <= tightest_constant, "{bound} vs {tightest_constant}");
    assert!(bound > 0.5 * tightest_constant, "not needlessly tight");
    // The finger runs at its bound through a swing across the workspace.
    let mut sim = FingerSim::new(guided, &[0.0, 0.0], 10.0).unwrap();
    let x0 = sim.state().x;
    for s in 0..20_000 {
        let phase = (s as f64 / 20_000.0 * std::f64::consts::TAU).sin();
        let cmd = [x0[0] + 0.008 * phase, x0[1] - 0.008 * phase, x0[2]];
        sim.step(bound, &cmd).unwrap();
    }
    let q = sim.state().q;
    assert!(
        q[..2].iter().all(|v| v.is_finite() && v.abs() < 2.0),
        "{q:?}"
    );
    // A larger step is refused.
    let err = sim.step(bound * 1.01, &[x0[0], x0[1], x0[2]]).unwrap_err();
    assert!(matches!(err, SimError::StepTooLarge { .. }), "{err}");
}

#[test]
fn a_routing_of_another_size_is_refused() {
    let r = routing();
    let chain3 = FingerChain::new(sinew_sim::fixtures::r2_like_index_bodies(1.0)).unwrap();
    let err = FingerModel::with_routing(
        chain3,
        sinew_core::fixtures::r2_index(),
        Some(r),
        &FingerParams::defaults(4),
    )
    .unwrap_err();
    assert!(
        matches!(
            err,
            SimError::RoutingMismatch {
                routing_joints: 2,
                joints: 3,
                ..
            }
        ),
        "{err}"
    );
}

#[test]
fn without_routing_the_model_is_the_constant_arm_one() {
    let r = routing();
    let map = reference_map(&r);
    let params = FingerParams::defaults(3);
    let a = FingerModel::new(chain(), map.clone(), &params).unwrap();
    let b = FingerModel::with_routing(chain(), map, None, &params).unwrap();
    assert!(a.routing().is_none() && b.routing().is_none());
    assert_eq!(a.step_bound(), b.step_bound());
    let mut sa = FingerSim::new(a, &[0.2, 0.4], 10.0).unwrap();
    let mut sb = FingerSim::new(b, &[0.2, 0.4], 10.0).unwrap();
    let x = sa.state().x;
    for _ in 0..1000 {
        sa.step(1e-5, &[x[0] + 0.001, x[1], x[2]]).unwrap();
        sb.step(1e-5, &[x[0] + 0.001, x[1], x[2]]).unwrap();
    }
    assert_eq!(sa.state(), sb.state());
}

#[test]
fn a_guided_step_allocates_nothing() {
    let mut params = FingerParams::defaults(3);
    params.tendons[1].damping = 10.0;
    let make = || {
        let mut sim = FingerSim::new(guided_model(&params), &[0.2, 0.5], 10.0).unwrap();
        sim.set_gravity(Vector3::new(0.0, -9.81, 0.0)).unwrap();
        sim
    };
    let mut hand = HandSim::new(vec![make(), make()], 1e-5).unwrap();
    let mut cmds = [[0.0; MAX_TENDONS]; 2];
    for (c, f) in cmds.iter_mut().zip(hand.fingers()) {
        c[..3].copy_from_slice(&f.state().x[..3]);
        c[0] += 0.002;
    }
    let (res, allocations) = count(|| {
        for _ in 0..2000 {
            hand.step(&cmds)?;
        }
        Ok::<(), sinew_sim::HandSimError>(())
    });
    res.unwrap();
    assert_eq!(allocations, 0, "a guided finger's step must not allocate");
    let f = &hand.fingers()[0];
    assert!(f.state().q[..2].iter().all(|v| v.is_finite()));
    let t = f.outputs().tension_finger;
    assert!(
        t.iter().all(|v| v.is_finite() && *v >= 0.0) && t.iter().sum::<f64>() > 1.0,
        "{t:?}"
    );
}

#[test]
fn a_hand_file_with_sites_gives_a_guided_plant() {
    use sinew_sim::{FingerStart, HandModel, PlantOptions};
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/guided_2dof.urdf");
    let hand = sinew_urdf::Hand::from_file(path).unwrap();
    let finger = &hand.fingers()[0];
    let routing = finger.routing().expect("the fixture's tendons have sites");
    let model = HandModel::from_hand(&hand, &PlantOptions::default()).unwrap();
    let fm = &model.fingers()[0];
    assert_eq!(fm.routing(), Some(routing));
    assert_eq!(fm.map(), finger.map());
    // R(q) of the plant is the finger's map at q, over its joint box.
    let limits = finger.joint_limits();
    for (a, b) in [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0), (0.3, 0.7)] {
        let q = [
            limits[0][0] + a * (limits[0][1] - limits[0][0]),
            limits[1][0] + b * (limits[1][1] - limits[1][0]),
        ];
        let arms = fm.radii_at(&q);
        let map = finger.map_at(&q).unwrap();
        for i in 0..2 {
            for k in 0..3 {
                assert!(
                    (arms[i][k] - map.radii(i)[k]).abs() < 1e-12,
                    "{q:?} {i} {k}"
                );
            }
        }
    }
    // Started at a flexed posture along the null vector of R(q0): no net joint torque.
    let q0 = vec![0.6, 0.8];
    let start = FingerStart::at(q0.clone(), finger.bounds());
    let dt = model.dt();
    let mut sim = sinew_sim::HandSim::from_model(model, &[start]).unwrap();
    let f = &sim.fingers()[0];
    let mut e = [0.0; MAX_TENDONS];
    f.model().excursions(&q0, &mut e);
    let x = f.state().x;
    let cmd = [[x[0], x[1], x[2], 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]];
    sim.step(&cmd).unwrap();
    let out = sim.fingers()[0].outputs();
    let tau = &out.joint_torque[..2];
    let scale: f64 = out.tension_finger[..3].iter().sum::<f64>() * 0.01;
    assert!(
        tau.iter().all(|t| t.abs() < 1e-9 * scale.max(1.0)),
        "torque {tau:?} at a start along R(q0)'s null vector"
    );
    assert!(out.tension_finger[..3].iter().all(|&t| t > 1.0));
    let bound = sim.fingers()[0].model().step_bound();
    eprintln!(
        "guided_2dof: step bound {:.3e} s ({}), physics step {dt:.1e} s",
        bound.max_step, bound.limited_by
    );
    assert!(dt <= bound.max_step);
    for k in 0..3 {
        assert!(x[k] > e[k], "tendon {k} starts stretched from e(q0)");
    }
}

#[test]
fn the_shipped_guided_hand_runs_at_the_default_step() {
    use sinew_sim::{FingerStart, HandModel, HandSim, PlantOptions};
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../hands/examples/guided_3dof.urdf");
    let hand = sinew_urdf::Hand::from_file(path).unwrap();
    let model = HandModel::from_hand(&hand, &PlantOptions::default()).unwrap();
    let fm = &model.fingers()[0];
    assert!(fm.routing().is_some());
    // The same finger with its arms frozen at the reference posture, for comparison.
    let finger = &hand.fingers()[0];
    let frozen = FingerModel::new(
        fm.chain().clone(),
        finger.map().clone(),
        &sinew_sim::finger_params(finger, &PlantOptions::default()),
    )
    .unwrap();
    eprintln!(
        "guided_3dof: step bound {:.3e} s guided, {:.3e} s with the arms frozen at q = 0 ({})",
        fm.step_bound().max_step,
        frozen.step_bound().max_step,
        fm.step_bound().limited_by
    );
    assert!(fm.step_bound().max_step <= frozen.step_bound().max_step);
    let n = fm.joints();
    let starts = [FingerStart::at(vec![0.3; n], finger.bounds())];
    let mut sim = HandSim::from_model(model, &starts).unwrap();
    let x = sim.fingers()[0].state().x;
    let mut cmd = [x];
    cmd[0][0] += 0.002;
    for _ in 0..5000 {
        sim.step(&cmd).unwrap();
    }
    let s = sim.fingers()[0].state();
    assert!(s.q[..n].iter().all(|v| v.is_finite()), "{:?}", s.q);
}
