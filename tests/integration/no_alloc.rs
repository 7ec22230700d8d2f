//! The per-finger path needs no allocator (issue 23): a `FingerController` is configured from
//! fixed-size gains, built, guided or not, and ticked, and the derived defaults are computed,
//! all without one allocation. (`cargo build -p sinew-control --no-default-features` proves
//! it links without `alloc`; this proves nothing allocates at run time either.)

use sinew_control::{
    ControllerConfig, DefaultGains, DriveStiffness, FingerController, FingerDescription,
    JointPiGains, LawKind, Measurement, PlantInfo, Setpoint, TensionLaw, TorqueLaw, default_config,
    derive_defaults, table_i,
};
use sinew_core::fixtures::r2_index;
use sinew_core::{FixedVector, MAX_JOINTS, MAX_TENDONS, RoutingSite, TendonRouting, TensionBounds};

use crate::alloc_counter::count;

/// Ticks `ctrl` through a step, a fault and back; the last command must be finite.
fn exercise(ctrl: &mut FingerController) -> bool {
    let n = ctrl.joints();
    let mut ms = Measurement::zeroed(n);
    ms.f[..n + 1].fill(12.0);
    let mut q_d = [0.0; MAX_JOINTS];
    q_d[..n].fill(0.3);
    let Ok(sp) = Setpoint::position(&q_d[..n]) else {
        return false;
    };
    for i in 0..200 {
        ms.q[0] = 1e-3 * i as f64;
        ms.f[1] = if i == 50 { f64::NAN } else { 12.0 };
        ctrl.tick(&ms, &sp);
    }
    let cmd = ctrl.last_command();
    cmd.fault().is_none() && cmd.x_d().iter().all(|x| x.is_finite())
}

#[test]
fn a_finger_controller_is_configured_built_and_ticked_without_allocation() {
    let map = r2_index();
    let radii: Vec<Vec<f64>> = (0..3).map(|i| map.radii(i).to_vec()).collect();
    let none: Vec<Vec<RoutingSite>> = vec![Vec::new(); 4];
    let routing = TendonRouting::new(&radii, &[], &none).unwrap();
    let bounds = TensionBounds::new(8.9, 178.0).unwrap();
    let workspace = [map.clone(), map.clone()];

    let (results, allocs) = count(|| {
        let mut ok = [false; 16];
        let mut slot = 0;
        let mut check = |ctrl: Result<FingerController, ()>| {
            ok[slot] = ctrl.map(|mut c| exercise(&mut c)).unwrap_or(false);
            slot += 1;
        };
        // Table I, written out: the fixed-size gains of every law and torque law.
        let torque = [
            table_i::stiffness_law(),
            TorqueLaw::Impedance {
                stiffness: FixedVector::filled(2.0, 3),
                damping: FixedVector::from_slice(&[0.05, 0.04, 0.03]),
            },
        ];
        let pi = TensionLaw::JointPi(JointPiGains {
            k_p: FixedVector::filled(0.2, 1),
            k_p_internal: 1e-5,
            k_i: FixedVector::filled(100.0, 3),
            k_i_internal: 0.005,
            k_d: 0.0,
            windup_joint: 1.0,
            windup_internal: 0.02,
        });
        for t in &torque {
            for law in [
                TensionLaw::JointSpace(table_i::joint_space_gains()),
                TensionLaw::TendonSpace(table_i::tendon_space_gains()),
                pi.clone(),
            ] {
                let config = ControllerConfig::new(t.clone(), law, bounds);
                check(FingerController::new(&map, &config).map_err(|_| ()));
            }
        }
        // The derived defaults, for one map and over a workspace, and a guided finger.
        let plant = PlantInfo {
            tendon_stiffness: &[20_000.0; 4],
            period: 1e-3,
            conduit_ratio: &[1.17; 4],
        };
        let finger = FingerDescription {
            map: &map,
            bounds,
            tendon_stiffness: &[20_000.0; 4],
            conduit_ratio: &[1.17; 4],
            conduit_friction: true,
            drive: DriveStiffness::Integrating,
            period: 1e-3,
            workspace: &workspace,
        };
        if let Ok(d) = DefaultGains::derive(&map, bounds, &plant) {
            let config = ControllerConfig::new(d.stiffness_law(), d.law(LawKind::JointPi), bounds);
            check(FingerController::new(&map, &config).map_err(|_| ()));
        }
        let over = derive_defaults(&finger);
        check(over.map_err(|_| ()).and_then(|d| {
            let config =
                ControllerConfig::new(d.stiffness_law(), d.law(LawKind::JointSpace), bounds);
            FingerController::new(&map, &config).map_err(|_| ())
        }));
        for law in LawKind::ALL {
            if let Ok(config) = default_config(&finger, law) {
                check(FingerController::with_routing(&map, &routing, &config).map_err(|_| ()));
            }
        }
        (ok, slot)
    });
    assert_eq!(allocs, 0, "the per-finger path allocated");
    let (ok, slot) = results;
    assert_eq!(slot, 6 + 1 + 1 + 4);
    assert!(ok[..slot].iter().all(|&b| b), "{ok:?}");
}

/// The controller holds its guided finger's model inline (the routing's site arrays are most
/// of it: about 31 KiB of its 44 KiB, measured; 4 KiB without them): its size stays
/// bounded, and moving it allocates nothing.
#[test]
fn a_finger_controller_is_inline_and_of_sane_size() {
    let size = size_of::<FingerController>();
    let config_size = size_of::<ControllerConfig>();
    assert!(size < 64 * 1024, "FingerController is {size} bytes");
    // Two gain vectors of MAX_TENDONS f64 each, plus the scalars.
    assert!(
        config_size < 4 * MAX_TENDONS * 8 + 512,
        "ControllerConfig is {config_size} bytes"
    );
    let map = r2_index();
    let config = ControllerConfig::new(
        table_i::stiffness_law(),
        TensionLaw::JointSpace(table_i::joint_space_gains()),
        TensionBounds::new(8.9, 178.0).unwrap(),
    );
    let ctrl = FingerController::new(&map, &config).unwrap();
    let (moved, allocs) = count(move || [ctrl]);
    assert_eq!(allocs, 0);
    assert_eq!(moved[0].joints(), 3);
}

/// Gains too long for the fixed-size storage never reach it silently: `try_from_slice`
/// refuses them, and a too-long vector a caller truncated still fails the count check.
#[test]
fn too_long_gains_are_refused() {
    assert!(FixedVector::try_from_slice(&[1.0; MAX_TENDONS + 1]).is_none());
    assert_eq!(
        FixedVector::try_from_slice(&[1.0; MAX_TENDONS]).map(|v| v.len()),
        Some(MAX_TENDONS)
    );
    let map = r2_index();
    let config = ControllerConfig::new(
        TorqueLaw::Stiffness {
            stiffness: FixedVector::filled(1.0, MAX_TENDONS),
        },
        TensionLaw::JointSpace(table_i::joint_space_gains()),
        TensionBounds::new(8.9, 178.0).unwrap(),
    );
    assert!(matches!(
        FingerController::new(&map, &config),
        Err(sinew_control::ControlError::WrongGainCount {
            gain: "stiffness",
            len: MAX_TENDONS,
            expected: 3,
        })
    ));
}

/// The implicit integrator's step (issue 26) allocates nothing either: the closed loop of a
/// hand with constant arms, one with guide sites (its geometric-stiffness differences) and a
/// finger pressed on an obstacle (stop stiffness in the Jacobian), one physics step per tick.
#[test]
fn the_implicit_step_allocates_nothing() {
    use sinew_scenario::{ClosedLoop, LoopOptions};
    use sinew_sim::{Integrator, Obstacle, PlantOptions, StopParams, StopSide};
    for path in [
        "robonaut2/hand.urdf",
        "examples/guided_3dof.urdf",
        "examples/planar_2dof.urdf",
    ] {
        let hand = crate::closed_loop_hands::shipped(path);
        let first = &hand.fingers()[0];
        let plant = PlantOptions {
            integrator: Integrator::Implicit,
            obstacles: vec![Obstacle {
                finger: first.name().to_string(),
                joint: first.joints()[0].clone(),
                position: 0.1,
                side: StopSide::Upper,
                params: StopParams::default(),
            }],
            ..PlantOptions::default()
        };
        let mut cl = ClosedLoop::for_hand(&hand, &plant, &LoopOptions::default()).unwrap();
        assert_eq!(cl.substeps(), 1, "{path}: one 1 ms step per tick");
        for (i, f) in hand.fingers().iter().enumerate() {
            cl.set_position(i, &vec![0.3; f.joints().len()]).unwrap();
        }
        cl.tick().unwrap();
        let (result, allocations) = count(|| {
            for _ in 0..300 {
                cl.tick()?;
            }
            Ok::<(), sinew_scenario::LoopError>(())
        });
        result.unwrap();
        assert_eq!(allocations, 0, "{path}: the implicit tick allocated");
        let f = &cl.sim().fingers()[0];
        assert!(
            f.state().q[0] > 0.09,
            "{path}: pressed on the stop at 0.1 rad"
        );
        assert!(
            f.outputs().contact_torque.iter().any(|t| *t < 0.0),
            "{path}: the obstacle pushes back"
        );
        assert!(f.outputs().tension_actuator.iter().all(|t| t.is_finite()));
    }
}

/// The gauge-offset correction on the real-time paths allocates nothing: setting a hand's
/// offsets, correcting a measurement, and closed-loop ticks of a hand file with
/// `gauge_offset`s on a plant whose gauges carry offsets of their own.
#[test]
fn the_gauge_offset_correction_allocates_nothing() {
    let path = format!(
        "{}/../hands/examples/balanced_3dof.urdf",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).unwrap();
    let named: Vec<(String, f64)> = (1..=4)
        .map(|k| (format!("balanced_t{k}"), 0.25 * k as f64))
        .collect();
    let text = crate::closed_loop_hands::with_gauge_offsets(&text, &named);
    let hand = sinew_urdf::Hand::from_str(&text, "balanced_3dof.urdf").unwrap();
    let mut cl = sinew_scenario::ClosedLoop::for_hand(
        &hand,
        &sinew_sim::PlantOptions::default(),
        &sinew_scenario::LoopOptions::default(),
    )
    .unwrap();
    for s in cl.sensors_mut() {
        *s = s
            .clone()
            .with_tension_offsets(&[0.3, -0.2, 0.1, 0.4])
            .unwrap();
    }
    cl.set_position(0, &[0.2, 0.1, -0.1]).unwrap();
    cl.tick().unwrap();
    let (ok, allocs) = count(|| {
        let mut ok = true;
        for _ in 0..100 {
            ok &= cl.tick().is_ok();
        }
        let mut m = cl.measurements()[0];
        let before = m.f;
        let ctrl = cl.controller_mut();
        ok &= ctrl.set_gauge_offsets(0, &[0.5, 0.5, 0.5, 0.5]).is_ok();
        ok &= ctrl
            .set_gauge_offsets(0, &[f64::NAN, 0.0, 0.0, 0.0])
            .is_err();
        ctrl.correct_tensions(0, &mut m);
        ok & (0..4).all(|k| (before[k] - m.f[k] - 0.5).abs() < 1e-12)
    });
    assert!(ok);
    assert_eq!(allocs, 0);
}

/// The hand's paired step (two fingers of the same shape, their dynamics in the two lanes of
/// one register) allocates nothing, with either integrator.
#[test]
fn the_paired_hand_step_allocates_nothing() {
    use sinew_sim::{FingerStart, HandModel, HandSim, Integrator, PlantOptions};
    let hand = crate::closed_loop_hands::shipped("robonaut2/hand.urdf");
    for integrator in [Integrator::SemiImplicit, Integrator::Implicit] {
        let plant = PlantOptions {
            integrator,
            ..PlantOptions::default()
        };
        let model = HandModel::from_hand(&hand, &plant).unwrap();
        let starts: Vec<FingerStart> = hand
            .fingers()
            .iter()
            .map(|f| FingerStart::at(vec![0.2; f.joints().len()], f.bounds()))
            .collect();
        let mut sim = HandSim::from_model(model, &starts).unwrap();
        assert_eq!(sim.paired_fingers().count(), 1, "{integrator:?}: one pair");
        let mut cmds: Vec<[f64; MAX_TENDONS]> = sim.fingers().iter().map(|f| f.state().x).collect();
        for c in &mut cmds {
            c[0] += 0.002;
        }
        sim.step(&cmds).unwrap();
        let (result, allocations) = count(|| {
            for _ in 0..500 {
                sim.step(&cmds)?;
            }
            Ok::<(), sinew_sim::HandSimError>(())
        });
        result.unwrap();
        assert_eq!(allocations, 0, "{integrator:?}: the paired step allocated");
        assert!(sim.fingers().iter().all(|f| f.state().q[1] != 0.2));
    }
}
