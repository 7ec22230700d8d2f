//! The one path from a hand file to a controlled, simulated hand: chains that take their
//! joint order from the finger, movable branches locked (never dropped), the hand model's
//! mapping of tendon attributes and gravity, and the closed loop's allocation-free tick.

use sinew_control::LawKind;
use sinew_scenario::{ClosedLoop, LoopOptions};
use sinew_sim::nalgebra::Vector3;
use sinew_sim::urdf_rs;
use sinew_sim::{
    ConduitParams, FingerChain, HandModel, HandSim, JointMatrix, Kinematics, PlantOptions,
    STANDARD_GRAVITY, SimError, TendonParams, default_pretension,
};
use sinew_urdf::Hand;

use crate::alloc_counter::count;

fn hand(path: &str) -> Hand {
    Hand::from_file(format!("{}/../hands/{path}", env!("CARGO_MANIFEST_DIR"))).unwrap()
}

/// A two-link finger whose first link carries a third link on joint `branch` (of type
/// `branch_type`, origin rpy `rpy`), off the chain.
fn branched_urdf(branch_type: &str, rpy: &str) -> String {
    format!(
        r#"<robot name="b">
  <link name="base"/>
  <link name="l1"><inertial><origin xyz="0.02 0 0"/><mass value="0.02"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="3e-6" iyz="0" izz="3e-6"/></inertial></link>
  <link name="l2"><inertial><origin xyz="0.015 0 0"/><mass value="0.01"/><inertia ixx="5e-7" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial></link>
  <link name="side"><inertial><origin xyz="0 0.01 0.005"/><mass value="0.015"/><inertia ixx="2e-6" ixy="1e-7" ixz="0" iyy="1e-6" iyz="0" izz="2e-6"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0.04 0 0"/><axis xyz="0 1 0"/><limit lower="-1" upper="1.5" effort="1" velocity="1"/></joint>
  <joint name="branch" type="{branch_type}"><parent link="l1"/><child link="side"/><origin xyz="0.01 0.01 0" rpy="{rpy}"/><axis xyz="1 0 0"/><limit lower="-0.5" upper="0.5" effort="1" velocity="1"/></joint>
</robot>"#
    )
}

fn mass_matrix(chain: &FingerChain, q: &[f64]) -> JointMatrix {
    let mut kin = Kinematics::new();
    kin.update(chain, q, &[0.0; 2]);
    let mut m: JointMatrix = Default::default();
    kin.mass_matrix(chain, &mut m);
    m
}

#[test]
fn a_movable_branch_is_locked_with_its_mass_not_dropped() {
    let movable = urdf_rs::read_from_string(&branched_urdf("revolute", "0.3 0 0")).unwrap();
    let fixed = urdf_rs::read_from_string(&branched_urdf("fixed", "0.3 0 0")).unwrap();
    let locked = FingerChain::from_urdf(&movable, &["j1", "j2"]).unwrap();
    let reference = FingerChain::from_urdf(&fixed, &["j1", "j2"]).unwrap();
    assert_eq!(locked.locked_joints().len(), 1);
    assert_eq!(locked.locked_joints()[0].joint, "branch");
    assert_eq!(locked.locked_joints()[0].angle, 0.0);
    assert!(reference.locked_joints().is_empty());
    // The locked branch weighs exactly what the same link on a fixed joint does.
    assert_eq!(locked.body_specs()[0].mass, 0.035);
    for q in [[0.0, 0.0], [0.4, -0.7], [-0.9, 1.3]] {
        let (a, b) = (mass_matrix(&locked, &q), mass_matrix(&reference, &q));
        for i in 0..2 {
            for j in 0..2 {
                assert!(
                    (a[i][j] - b[i][j]).abs() <= 1e-15 * b[0][0].abs(),
                    "M[{i}][{j}] at {q:?}: {} vs {}",
                    a[i][j],
                    b[i][j]
                );
            }
        }
        // Dropping the branch would change M: the test can see the difference.
        let m_without = {
            let mut r = urdf_rs::read_from_string(&branched_urdf("fixed", "0.3 0 0")).unwrap();
            r.links[3].inertial.mass.value = 0.0;
            r.links[3].inertial.inertia = Default::default();
            mass_matrix(&FingerChain::from_urdf(&r, &["j1", "j2"]).unwrap(), &q)
        };
        assert!((m_without[0][0] - b[0][0]).abs() > 0.05 * b[0][0]);
    }
}

#[test]
fn a_zero_or_non_finite_axis_is_an_error_naming_the_joint() {
    let good = branched_urdf("fixed", "0 0 0");
    for axis in ["0 0 0", "NaN 0 1", "0 inf 0"] {
        let text = good.replacen(
            r#"<axis xyz="0 1 0"/><limit lower="-1" upper="1.5""#,
            &format!(r#"<axis xyz="{axis}"/><limit lower="-1" upper="1.5""#),
            1,
        );
        assert_ne!(text, good);
        let robot = urdf_rs::read_from_string(&text).unwrap();
        match FingerChain::from_urdf(&robot, &["j1", "j2"]) {
            Err(SimError::BadAxis { joint, .. }) => assert_eq!(joint, "j2"),
            other => panic!("axis {axis}: {other:?}"),
        }
    }
}

#[test]
fn the_joint_order_comes_from_the_finger() {
    for path in [
        "robonaut2/hand.urdf",
        "examples/planar_2dof.urdf",
        "examples/thumb_4dof.urdf",
        "examples/balanced_3dof.urdf",
        "grasp/hand.urdf",
    ] {
        let h = hand(path);
        let model = HandModel::from_hand(&h, &PlantOptions::default()).unwrap();
        assert_eq!(model.fingers().len(), h.fingers().len());
        for (f, m) in h.fingers().iter().zip(model.fingers()) {
            assert_eq!(
                m.chain().actuated_names(),
                f.joints(),
                "{path} {}",
                f.name()
            );
            let chain = FingerChain::from_finger(&h, f).unwrap();
            assert_eq!(chain.actuated_names(), f.joints());
        }
    }
    // From a hand-written list the order is the caller's: reversed names, reversed state.
    let h = hand("examples/planar_2dof.urdf");
    let reversed = FingerChain::from_urdf(h.robot(), &["joint2", "joint1"]).unwrap();
    assert_eq!(reversed.actuated_names(), ["joint2", "joint1"]);
}

#[test]
fn the_hand_model_maps_every_tendon_attribute_and_turns_gravity() {
    let h = hand("robonaut2/hand.urdf");
    let g_root = [1.0, -2.0, -STANDARD_GRAVITY];
    let options = PlantOptions {
        gravity: g_root,
        ..PlantOptions::default()
    };
    let model = HandModel::from_hand(&h, &options).unwrap();
    for (i, (f, m)) in h.fingers().iter().zip(model.fingers()).enumerate() {
        for (k, t) in f.tendons().iter().enumerate() {
            assert_eq!(
                *m.tendon(k),
                TendonParams::from_optional(t.stiffness, t.damping)
            );
            assert_eq!(
                *m.conduit(k),
                ConduitParams::from_optional(t.conduit_friction, t.wrap_angle)
            );
        }
        let want = m.chain().base_pose().rotation.inverse() * Vector3::from(g_root);
        assert!((model.gravity(i).unwrap() - want).norm() < 1e-12);
    }
    // Off: every conduit frictionless.
    let off = HandModel::from_hand(
        &h,
        &PlantOptions {
            conduit_friction: false,
            ..PlantOptions::default()
        },
    )
    .unwrap();
    assert!(off.fingers()[0].conduit(0) == &ConduitParams::frictionless());
    // A step above a finger's bound names the finger.
    let err = HandModel::from_hand(
        &h,
        &PlantOptions {
            dt: Some(1e-2),
            ..PlantOptions::default()
        },
    )
    .unwrap_err();
    assert!(matches!(err.error, SimError::StepTooLarge { .. }), "{err}");
    assert!(
        err.to_string()
            .contains(&format!("`{}`", h.fingers()[0].name()))
    );
}

#[test]
fn the_hand_sim_starts_where_told_and_counts_time() {
    let h = hand("examples/thumb_4dof.urdf");
    let model = HandModel::from_hand(&h, &PlantOptions::default()).unwrap();
    let starts: Vec<_> = h
        .fingers()
        .iter()
        .map(|f| sinew_sim::FingerStart {
            q0: vec![0.1; f.joints().len()],
            pretension: default_pretension(f.bounds()),
            f_max: f.bounds().f_max(),
        })
        .collect();
    let mut sim = HandSim::from_model(model, &starts).unwrap();
    assert_eq!(sim.time(), 0.0);
    let hold: Vec<_> = sim.fingers().iter().map(|f| f.state().x).collect();
    for _ in 0..10 {
        sim.step(&hold).unwrap();
    }
    assert!((sim.time() - 10.0 * sim.dt()).abs() < 1e-15);
    let f = &sim.fingers()[0];
    assert!(
        f.state().q[..f.model().joints()]
            .iter()
            .all(|q| (q - 0.1).abs() < 1e-3)
    );
    assert_eq!(sim.names()[0], h.fingers()[0].name());
    assert!(
        HandSim::from_model(
            HandModel::from_hand(&h, &PlantOptions::default()).unwrap(),
            &[]
        )
        .is_err()
    );
}

#[test]
fn the_closed_loop_ticks_every_law_without_allocating() {
    for path in ["robonaut2/hand.urdf", "examples/thumb_4dof.urdf"] {
        let h = hand(path);
        for law in LawKind::ALL {
            let options = LoopOptions {
                law,
                ..LoopOptions::default()
            };
            let mut cl = ClosedLoop::for_hand(&h, &PlantOptions::default(), &options).unwrap();
            for (i, f) in h.fingers().iter().enumerate() {
                let q_d = vec![0.2; f.joints().len()];
                cl.set_position(i, &q_d).unwrap();
            }
            cl.tick().unwrap();
            let (result, allocations) = count(|| {
                for _ in 0..200 {
                    cl.tick()?;
                }
                Ok::<(), sinew_scenario::LoopError>(())
            });
            result.unwrap();
            assert_eq!(allocations, 0, "{path}, {law}: the tick allocated");
            assert_eq!(cl.ticks(), 201);
            assert!((cl.time() - 0.201).abs() < 1e-12);
            for c in cl.commands() {
                assert!(c.fault().is_none(), "{path}, {law}: {:?}", c.fault());
                assert!(c.x_d().iter().all(|x| x.is_finite()));
            }
        }
    }
}

#[test]
fn closed_loop_parts_must_fit() {
    let h = hand("examples/planar_2dof.urdf");
    let mut cl =
        ClosedLoop::for_hand(&h, &PlantOptions::default(), &LoopOptions::default()).unwrap();
    assert!(cl.set_position(0, &[0.1]).is_err(), "wrong length");
    assert!(cl.set_position(5, &[0.1, 0.2]).is_err(), "no such finger");
    let bad_period = LoopOptions {
        control_period: 1.5e-4,
        ..LoopOptions::default()
    };
    let err = ClosedLoop::for_hand(&h, &PlantOptions::default(), &bad_period).unwrap_err();
    assert!(err.to_string().contains("whole multiple"), "{err}");
}

/// Steps `sim` and, beside it, a clone of each of its fingers alone, `steps` times, with a
/// command that slides the conduits; every state and output must agree to the bit.
fn assert_paired_is_alone(what: &str, mut sim: HandSim, steps: usize) {
    let mut alone: Vec<sinew_sim::FingerSim> = sim.fingers().to_vec();
    let x0: Vec<[f64; sinew_core::MAX_TENDONS]> =
        sim.fingers().iter().map(|f| f.state().x).collect();
    let mut cmds = x0.clone();
    for s in 0..steps {
        let phase = ((s % 2000) as f64 / 1000.0 - 1.0).abs();
        for (c, x) in cmds.iter_mut().zip(&x0) {
            c[0] = x[0] + 0.003 * (1.0 - phase);
            c[1] = x[1] - 0.001 * phase;
        }
        sim.step(&cmds).unwrap();
        for (f, c) in alone.iter_mut().zip(&cmds) {
            let m = f.model().tendons();
            f.step(sim.dt(), &c[..m]).unwrap();
        }
    }
    for (i, (p, a)) in sim.fingers().iter().zip(&alone).enumerate() {
        let bits = |f: &sinew_sim::FingerSim| {
            let (s, o) = (f.state(), f.outputs());
            s.q.iter()
                .chain(&s.qd)
                .chain(&s.x)
                .chain(&s.xd)
                .chain(&s.z)
                .chain(&s.drive_integral)
                .chain(&o.tension_actuator)
                .chain(&o.joint_torque)
                .chain(&o.limit_torque)
                .map(|v| v.to_bits())
                .collect::<Vec<u64>>()
        };
        assert_eq!(
            bits(p),
            bits(a),
            "{what}: finger {i} differs from it stepped alone"
        );
        assert!(p.state().q[0] != x0[i][0], "{what}: finger {i} moved");
    }
}

#[test]
fn paired_fingers_step_bit_identically_to_each_finger_alone() {
    use sinew_sim::{FingerStart, Integrator};
    let mut paired_somewhere = false;
    for path in crate::closed_loop_hands::SHIPPED {
        let h = hand(path);
        for integrator in [Integrator::SemiImplicit, Integrator::Implicit] {
            let plant = PlantOptions {
                integrator,
                ..PlantOptions::default()
            };
            let model = HandModel::from_hand(&h, &plant).unwrap();
            let starts: Vec<FingerStart> = h
                .fingers()
                .iter()
                .map(|f| FingerStart::at(vec![0.2; f.joints().len()], f.bounds()))
                .collect();
            let mut sim = HandSim::from_model(model, &starts).unwrap();
            // Tilted: each finger its own gravity in its base frame.
            sim.set_gravity(Vector3::new(2.0, -3.0, -9.0)).unwrap();
            let pairs: Vec<[usize; 2]> = sim.paired_fingers().collect();
            paired_somewhere |= !pairs.is_empty();
            if path == "robonaut2/hand.urdf" {
                assert_eq!(pairs, vec![[0, 1]], "index and middle have the same shape");
            }
            assert_paired_is_alone(&format!("{path}, {integrator:?}"), sim, 3000);
        }
    }
    assert!(paired_somewhere);
}

/// An error of one finger of a pair (here a non-finite command) is that finger's, as if the
/// fingers stepped one after the other: the first finger's leaves both unstepped, the
/// second's leaves the first stepped (bit for bit as alone) and the second as it was.
#[test]
fn an_error_of_a_paired_finger_is_its_own() {
    let h = hand("robonaut2/hand.urdf");
    let model = HandModel::from_hand(&h, &PlantOptions::default()).unwrap();
    let starts: Vec<sinew_sim::FingerStart> = h
        .fingers()
        .iter()
        .map(|f| sinew_sim::FingerStart::at(vec![0.2; f.joints().len()], f.bounds()))
        .collect();
    let base = HandSim::from_model(model, &starts).unwrap();
    assert_eq!(base.paired_fingers().collect::<Vec<_>>(), vec![[0, 1]]);
    let good: Vec<[f64; sinew_core::MAX_TENDONS]> = base
        .fingers()
        .iter()
        .map(|f| {
            let mut c = f.state().x;
            c[0] += 0.003;
            c
        })
        .collect();
    for bad in [0, 1] {
        let mut sim = base.clone();
        let mut alone = base.fingers()[0].clone();
        // A few good steps first, so that the states differ from the start.
        for _ in 0..20 {
            sim.step(&good).unwrap();
            let m = alone.model().tendons();
            alone.step(sim.dt(), &good[0][..m]).unwrap();
        }
        let before: Vec<sinew_sim::FingerState> =
            sim.fingers().iter().map(|f| *f.state()).collect();
        let mut cmds = good.clone();
        cmds[bad][1] = f64::NAN;
        let err = sim.step(&cmds).unwrap_err();
        assert_eq!(err.finger, bad, "the failing finger is named");
        assert!(matches!(err.error, SimError::NonFinite { .. }), "{err}");
        assert_eq!(*sim.fingers()[1].state(), before[1], "finger 1 not stepped");
        if bad == 0 {
            assert_eq!(*sim.fingers()[0].state(), before[0], "finger 0 not stepped");
        } else {
            let m = alone.model().tendons();
            alone.step(sim.dt(), &good[0][..m]).unwrap();
            let bits = |s: &sinew_sim::FingerState| {
                s.q.iter()
                    .chain(&s.qd)
                    .chain(&s.x)
                    .chain(&s.xd)
                    .map(|v| v.to_bits())
                    .collect::<Vec<u64>>()
            };
            assert_ne!(*sim.fingers()[0].state(), before[0], "finger 0 stepped");
            assert_eq!(bits(sim.fingers()[0].state()), bits(alone.state()));
        }
        // The hand goes on from there with good commands.
        sim.step(&good).unwrap();
    }
}

#[test]
fn a_paired_finger_replaced_by_another_shape_steps_alone() {
    let h = hand("robonaut2/hand.urdf");
    let model = HandModel::from_hand(&h, &PlantOptions::default()).unwrap();
    let starts: Vec<sinew_sim::FingerStart> = h
        .fingers()
        .iter()
        .map(|f| sinew_sim::FingerStart::at(vec![0.1; f.joints().len()], f.bounds()))
        .collect();
    let mut sim = HandSim::from_model(model, &starts).unwrap();
    assert_eq!(sim.paired_fingers().count(), 1);
    // The middle finger swapped for a clone of the index finger at another posture: a chain
    // the pair was not built for (a clone of the index chain, other constants than the
    // middle's), so both fingers must step alone and still match.
    let mut other = sim.fingers()[0].clone();
    let mut state = *other.state();
    state.q[1] = 0.5;
    other.set_state(state).unwrap();
    sim.fingers_mut()[1] = other;
    assert_paired_is_alone("robonaut2, middle replaced", sim, 500);
}
