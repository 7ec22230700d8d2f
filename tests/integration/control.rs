//! sinew-control: construction errors, the decoupling algebra of Sec. III-C, fault handling,
//! integrators, the hand controller, zero allocation, and property tests.

use crate::alloc_counter::count;
use crate::support::cases;
use proptest::prelude::*;
use sinew_control::{
    Command, ControlError, ControllerConfig, Fault, FingerController, HandController, JointPiGains,
    JointSpaceGains, LawKind, LimitedIntegrator, Measurement, PositionIntegrator, SensorLimits,
    Setpoint, Signal, TendonPiGains, TendonSpaceGains, TensionLaw, TorqueLaw, table_i,
};
use sinew_core::fixtures::r2_index;
use sinew_core::units::lbf_to_newtons as lbf;
use sinew_core::{BoundsError, FixedVector, Method, TendonMap, TensionBounds};

fn bounds(lo_lb: f64, hi_lb: f64) -> TensionBounds {
    TensionBounds::new(lbf(lo_lb), lbf(hi_lb)).unwrap()
}

/// Table I's joint-space gains with k_d = 0 (the static tests below model no dynamics).
fn joint_law() -> TensionLaw {
    TensionLaw::JointSpace(JointSpaceGains {
        k_d: 0.0,
        ..table_i::joint_space_gains()
    })
}

fn tendon_law() -> TensionLaw {
    TensionLaw::TendonSpace(TendonSpaceGains {
        k_d: 0.0,
        ..table_i::tendon_space_gains()
    })
}

fn tendon_pi() -> TensionLaw {
    TensionLaw::TendonPi(TendonPiGains {
        k_p: 2e-5,
        k_i: 0.02,
        k_d: 0.0,
        windup: 0.01,
    })
}

fn joint_pi(n: usize) -> TensionLaw {
    TensionLaw::JointPi(JointPiGains {
        k_p: FixedVector::filled(0.2, n),
        k_p_internal: 1e-5,
        k_i: FixedVector::filled(100.0, n),
        k_i_internal: 0.005,
        k_d: 0.0,
        windup_joint: 1.0,
        windup_internal: 0.02,
    })
}

fn joint_integrating(n: usize) -> TensionLaw {
    TensionLaw::JointSpace(JointSpaceGains {
        k_p: FixedVector::filled(0.44, n),
        k_p_internal: 1.7e-5,
        k_d: 0.0,
        integrator: Some(LimitedIntegrator {
            k_i: 20.0,
            limit: 0.05,
        }),
    })
}

/// Every tension law, for a finger of n joints.
fn all_laws(n: usize) -> Vec<TensionLaw> {
    let mut jp = table_i::joint_space_gains();
    jp.k_p = FixedVector::filled(0.44, n);
    vec![
        TensionLaw::TendonSpace(table_i::tendon_space_gains()),
        TensionLaw::JointSpace(jp),
        joint_integrating(n),
        tendon_pi(),
        joint_pi(n),
    ]
}

fn r2(torque: TorqueLaw, law: TensionLaw) -> FingerController {
    FingerController::new(
        &r2_index(),
        &ControllerConfig::new(torque, law, bounds(1.0, 8.0)),
    )
    .unwrap()
}

/// [`r2`] with the taut guard off: the laws exactly as eqs. 18 and 22.
fn r2_paper(torque: TorqueLaw, law: TensionLaw) -> FingerController {
    FingerController::new(
        &r2_index(),
        &ControllerConfig::new(torque, law, bounds(1.0, 8.0)).with_taut_guard(false),
    )
    .unwrap()
}

/// A valid resting measurement of the R2 finger: tensions 10 N, x = 1 cm.
fn resting() -> Measurement {
    let mut m = Measurement::zeroed(3);
    m.f[..4].fill(10.0);
    m.x[..4].fill(0.01);
    m
}

/// (P⁻ᵀ Δx): the joint-space motion implied by an actuator displacement (eq. 21 inverted).
/// P⁻¹ = [A a], so P⁻ᵀ Δx = (Aᵀ Δx, aᵀ Δx).
fn implied_motion(map: &TendonMap, dx: &[f64]) -> Vec<f64> {
    let m = map.tendons();
    let mut out: Vec<f64> = (0..map.joints())
        .map(|j| (0..m).map(|k| map.a_row(k)[j] * dx[k]).sum())
        .collect();
    out.push((0..m).map(|k| map.a()[k] * dx[k]).sum());
    out
}

/// Column `j` of P⁻¹ = [A a].
fn p_inv_column(map: &TendonMap, j: usize) -> Vec<f64> {
    (0..map.tendons())
        .map(|k| {
            if j < map.joints() {
                map.a_row(k)[j]
            } else {
                map.a()[k]
            }
        })
        .collect()
}

// ---------------------------------------------------------------------------------------
// Construction and setters

#[test]
fn construction_rejects_bad_configurations() {
    let map = r2_index();
    let ok = ControllerConfig::new(table_i::stiffness_law(), joint_law(), bounds(1.0, 8.0));
    assert!(FingerController::new(&map, &ok).is_ok());

    let mut c = ok.clone();
    c.torque = TorqueLaw::Stiffness {
        stiffness: FixedVector::from_slice(&[1.0, -2.0, 1.0]),
    };
    assert!(matches!(
        FingerController::new(&map, &c),
        Err(ControlError::NegativeGain {
            gain: "stiffness",
            index: 1,
            ..
        })
    ));
    c.torque = TorqueLaw::Stiffness {
        stiffness: FixedVector::from_slice(&[1.0, 1.0]),
    };
    assert!(matches!(
        FingerController::new(&map, &c),
        Err(ControlError::WrongGainCount {
            gain: "stiffness",
            len: 2,
            expected: 3
        })
    ));
    let mut c = ok.clone();
    c.law = TensionLaw::TendonSpace(TendonSpaceGains {
        k_p: f64::NAN,
        k_d: 0.01,
    });
    assert!(matches!(
        FingerController::new(&map, &c),
        Err(ControlError::NonFiniteGain { gain: "k_p", .. })
    ));
    let mut c = ok.clone();
    c.law = TensionLaw::JointSpace(JointSpaceGains {
        k_p_internal: -1.0,
        ..table_i::joint_space_gains()
    });
    assert!(matches!(
        FingerController::new(&map, &c),
        Err(ControlError::NegativeGain {
            gain: "k_p_internal",
            ..
        })
    ));
    let mut c = ok.clone();
    c.law = TensionLaw::JointSpace(JointSpaceGains {
        k_p: FixedVector::filled(0.4, 4),
        ..table_i::joint_space_gains()
    });
    assert!(matches!(
        FingerController::new(&map, &c),
        Err(ControlError::WrongGainCount {
            gain: "k_p",
            len: 4,
            expected: 3
        })
    ));
    // eq. 9: for the R2 finger f_max must be ≥ f_min · max a / min a (≈ 1.9 f_min).
    let required = map.required_f_max(10.0);
    let c = ControllerConfig::new(
        TorqueLaw::Torque,
        joint_law(),
        TensionBounds::new(10.0, 0.9 * required).unwrap(),
    );
    assert!(matches!(
        FingerController::new(&map, &c),
        Err(ControlError::Bounds(
            BoundsError::BelowExistenceBound { .. }
        ))
    ));
    let c = ok.clone().with_period(0.0);
    assert!(matches!(
        FingerController::new(&map, &c),
        Err(ControlError::InvalidPeriod { .. })
    ));
    let c = ok.clone().with_sensor_limits(SensorLimits {
        min_tension: 0.0,
        max_tension: lbf(7.0),
        ..SensorLimits::for_bounds(bounds(2.0, 40.0))
    });
    assert!(matches!(
        FingerController::new(&map, &c),
        Err(ControlError::InvalidSensorLimits { .. })
    ));
    // Messages say what is wrong.
    let e = FingerController::new(&map, &ok.with_period(f64::NAN)).unwrap_err();
    assert!(e.to_string().contains("period"), "{e}");
}

#[test]
fn setters_validate_and_leave_the_controller_unchanged_on_error() {
    let mut c = r2(table_i::stiffness_law(), joint_law());
    assert!(c.set_stiffness(&[1.0, 1.0, 1.0]).is_ok());
    assert!(c.set_stiffness(&[1.0, f64::INFINITY, 1.0]).is_err());
    assert!(c.set_k_d(-0.1).is_err());
    let before = c.distributor().bounds();
    assert!(
        c.set_bounds(TensionBounds::new(10.0, 11.0).unwrap())
            .is_err()
    );
    assert_eq!(c.distributor().bounds(), before);
    assert!(c.set_bounds(bounds(2.0, 40.0)).is_ok());
    // Default sensor limits follow the bounds.
    assert_eq!(c.sensor_limits().max_tension, 2.0 * lbf(40.0));
    c.set_method(Method::PAPER);
    assert_eq!(c.distributor().method(), Method::PAPER);
    let mut t = r2(TorqueLaw::Torque, joint_law());
    assert!(matches!(
        t.set_stiffness(&[1.0; 3]),
        Err(ControlError::GainNotInLaw { .. })
    ));
    assert!(t.set_law(&tendon_law()).is_ok());
    assert_eq!(t.law_name(), "tendon_space");
    assert_eq!(t.law_kind(), LawKind::TendonSpace);
    assert!(t.set_period(-1.0).is_err());
}

#[test]
fn gains_and_settings_change_between_ticks_without_allocation() {
    let mut c = r2(table_i::stiffness_law(), joint_law());
    let m = resting();
    let s = Setpoint::position(&[0.0, 0.5, 1.0]).unwrap();
    c.tick(&m, &s);
    let law = tendon_law();
    let b = bounds(2.0, 40.0);
    let (_, allocs) = count(|| {
        for i in 0..100 {
            let k = 1.0 + i as f64 * 0.01;
            c.set_stiffness(&[k, k, k]).unwrap();
            c.set_k_d(0.005).unwrap();
            c.set_law(&law).unwrap();
            c.set_bounds(b).unwrap();
            c.set_method(Method::Exact);
            c.tick(&m, &s);
        }
    });
    assert_eq!(allocs, 0);
}

// ---------------------------------------------------------------------------------------
// The stiffness law and its variants

#[test]
fn stiffness_law_commands_k_times_the_position_error() {
    let k = [1.9, 1.3, 1.3];
    let mut c = r2(
        TorqueLaw::Stiffness {
            stiffness: FixedVector::from_slice(&k),
        },
        joint_law(),
    );
    let mut m = resting();
    m.q[..3].copy_from_slice(&[0.1, 0.2, -0.3]);
    let mut s = Setpoint::position(&[0.0, 0.5, 0.1]).unwrap();
    s.tau[0] = 0.05; // feed-forward
    let cmd = *c.tick(&m, &s);
    let expected = [
        k[0] * (0.0 - 0.1) + 0.05,
        k[1] * (0.5 - 0.2),
        k[2] * (0.1 + 0.3),
    ];
    for j in 0..3 {
        assert!((cmd.tau_d()[j] - expected[j]).abs() < 1e-12);
    }
    // The distribution produces α τ_d (eq. 7).
    let mut tau = [0.0; 3];
    let t = r2_index().apply(cmd.f_d(), &mut tau);
    for j in 0..3 {
        assert!((tau[j] - cmd.alpha() * cmd.tau_d()[j]).abs() < 1e-9);
    }
    assert!((t - cmd.t_d()).abs() < 1e-9);
}

#[test]
fn impedance_estimates_joint_velocity_from_actuator_velocity() {
    let map = r2_index();
    let law = TorqueLaw::Impedance {
        stiffness: FixedVector::filled(1.0, 3),
        damping: FixedVector::from_slice(&[0.02, 0.03, 0.04]),
    };
    let mut c = r2(law, joint_law());
    // ẋ = Pᵀ (q̇, θ̇) (eq. 20) for a known q̇.
    let q_dot = [0.3, -0.5, 0.8];
    let theta_dot = 0.01;
    let mut m = resting();
    for k in 0..4 {
        m.x_dot[k] = (0..3).map(|j| map.radii(j)[k] * q_dot[j]).sum::<f64>()
            + map.internal_row()[k] * theta_dot;
    }
    let s = Setpoint::position(&[0.0; 3]).unwrap();
    let estimated = *c.tick(&m, &s);
    let sensed = *c.tick(&m.with_q_dot(&q_dot).unwrap(), &s);
    for j in 0..3 {
        assert!((estimated.tau_d()[j] - sensed.tau_d()[j]).abs() < 1e-12);
    }
    assert!((sensed.tau_d()[2] - (-0.04 * 0.8)).abs() < 1e-12);
}

#[test]
fn torque_mode_commands_the_setpoint_torque() {
    let mut c = r2(TorqueLaw::Torque, joint_law());
    let mut m = resting();
    m.q[..3].copy_from_slice(&[1.0, 2.0, 3.0]); // ignored
    let s = Setpoint::torque(&[0.0, 0.2, 0.0]).unwrap();
    let cmd = c.tick(&m, &s);
    assert_eq!(cmd.tau_d(), &[0.0, 0.2, 0.0]);
}

// ---------------------------------------------------------------------------------------
// Sec. III-C: decoupling. P⁻ᵀ Δx is the joint-space motion the inner loop is asked for.

/// The correction Δx each law commands for a torque error `e` on entry `j` of τ̄, with the
/// sensed tensions chosen as f = f_d − P⁻¹ (e δ_j), so that τ̄_d − τ̄ = e δ_j.
fn correction_for_error(law: TensionLaw, j: usize, e: f64) -> (Vec<f64>, Vec<f64>) {
    let map = r2_index();
    let mut c = FingerController::new(
        &map,
        &ControllerConfig::new(TorqueLaw::Torque, law, bounds(2.0, 40.0)).with_taut_guard(false),
    )
    .unwrap();
    let s = Setpoint::torque(&[0.1, 0.3, 0.2]).unwrap();
    let mut m = resting();
    let f_d = c.tick(&m, &s).f_d().to_vec();
    let col = p_inv_column(&map, j);
    for k in 0..4 {
        m.f[k] = f_d[k] - e * col[k];
    }
    let cmd = c.tick(&m, &s);
    assert!(cmd.fault().is_none());
    (cmd.correction().to_vec(), cmd.error().to_vec())
}

#[test]
fn joint_space_law_confines_the_motion_to_the_joint_in_error() {
    let map = r2_index();
    let gains = table_i::joint_space_gains();
    for j in 0..4 {
        let e = if j < 3 { 0.05 } else { 2.0 }; // N·m, or N for the internal tension
        let (dx, err) = correction_for_error(joint_law(), j, e);
        // The law saw exactly the error on entry j.
        for i in 0..4 {
            let want = if i == j { e } else { 0.0 };
            assert!((err[i] - want).abs() < 1e-9, "error {err:?}");
        }
        let motion = implied_motion(&map, &dx);
        let gain = if j < 3 {
            gains.k_p[j]
        } else {
            gains.k_p_internal
        };
        for i in 0..4 {
            let want = if i == j { gain * e } else { 0.0 };
            assert!(
                (motion[i] - want).abs() <= 1e-9 * (gain * e).abs(),
                "joint {j}: implied motion {motion:?}"
            );
        }
        assert!(dx.iter().any(|v| v.abs() > 0.0));
    }
}

#[test]
fn tendon_space_law_couples_the_motion_through_p_p_transpose_inverse() {
    let map = r2_index();
    let k_p = table_i::tendon_space_gains().k_p;
    // Reference: P⁻ᵀ P⁻¹ = [A a]ᵀ [A a], computed from the map, column j.
    let coupled = |j: usize| -> Vec<f64> {
        let col = p_inv_column(&map, j);
        (0..4)
            .map(|i| {
                let other = p_inv_column(&map, i);
                other.iter().zip(&col).map(|(a, b)| a * b).sum()
            })
            .collect()
    };
    let e = 0.05;
    // A proximal torque error moves the medial joint too (their rows of R are not
    // orthogonal), but not the yaw joint (its row is orthogonal to the others, eq. 12).
    let (dx, _) = correction_for_error(tendon_law(), 1, e);
    let motion = implied_motion(&map, &dx);
    let reference = coupled(1);
    for i in 0..4 {
        assert!((motion[i] - k_p * e * reference[i]).abs() <= 1e-9 * (k_p * e * reference[1]));
    }
    assert!(motion[2].abs() > 0.1 * motion[1].abs(), "medial {motion:?}");
    assert!(motion[0].abs() < 1e-12 * motion[1].abs(), "yaw {motion:?}");
    // And a medial error moves the proximal joint.
    let (dx, _) = correction_for_error(tendon_law(), 2, e);
    let motion = implied_motion(&map, &dx);
    assert!(
        motion[1].abs() > 0.1 * motion[2].abs(),
        "proximal {motion:?}"
    );
    // The joint-space law on the same error does not.
    let (dx, _) = correction_for_error(joint_law(), 2, e);
    let motion = implied_motion(&map, &dx);
    assert!(
        motion[1].abs() < 1e-9 * motion[2].abs(),
        "joint-space {motion:?}"
    );
}

// ---------------------------------------------------------------------------------------
// Closing the loop around a static finger (ideal inner loop, linear tendon springs)

/// Runs `ticks` ticks on a finger held still, with f = k_s (x − x₀) and x = x_d of the last
/// tick; returns the final max |f − f_d| and the final command.
fn static_loop(c: &mut FingerController, s: &Setpoint, k_s: f64, ticks: usize) -> f64 {
    let mut m = resting();
    m.x[..4].fill(0.002); // 10 N at k_s = 5000 N/m
    let x0 = [0.0; 4];
    let name = c.law_name();
    let mut worst = f64::INFINITY;
    for _ in 0..ticks {
        for k in 0..4 {
            m.f[k] = k_s * (m.x[k] - x0[k]);
        }
        let cmd = c.tick(&m, s);
        assert!(cmd.fault().is_none(), "{name}: {:?}", cmd.fault());
        worst = (0..4)
            .map(|k| (cmd.f_d()[k] - m.f[k]).abs())
            .fold(0.0, f64::max);
        m.x[..4].copy_from_slice(cmd.x_d());
    }
    worst
}

#[test]
fn every_law_drives_the_tensions_to_the_distribution_on_a_static_finger() {
    let s = Setpoint::torque(&[0.02, 0.3, 0.1]).unwrap();
    for law in all_laws(3) {
        let name = law.name();
        let mut c = r2(TorqueLaw::Torque, law);
        let err = static_loop(&mut c, &s, 5000.0, 3000);
        assert!(err < 1e-3, "{name}: |f − f_d| = {err} N after 3000 ticks");
    }
}

// ---------------------------------------------------------------------------------------
// Integrators and anti-windup

#[test]
fn pi_integrators_stay_within_their_windup_range() {
    // Tensions stuck at 5 N (a jammed actuator): the error never closes.
    for law in [tendon_pi(), joint_pi(3), joint_integrating(3)] {
        let name = law.name();
        let mut c = r2(TorqueLaw::Torque, law.clone());
        let s = Setpoint::torque(&[0.0, 0.4, 0.0]).unwrap();
        let mut m = resting();
        m.f[..4].fill(5.0);
        for _ in 0..20_000 {
            c.tick(&m, &s);
        }
        let state = c.integrator_state().to_vec();
        let range: Vec<f64> = match &law {
            TensionLaw::TendonPi(g) => vec![g.windup; 4],
            TensionLaw::JointPi(g) => vec![
                g.windup_joint,
                g.windup_joint,
                g.windup_joint,
                g.windup_internal,
            ],
            TensionLaw::JointSpace(g) => {
                let l = g.integrator.unwrap().limit;
                vec![l, l, l, 0.0]
            }
            _ => unreachable!(),
        };
        assert!(state.iter().any(|v| v.abs() > 0.0), "{name}: {state:?}");
        for k in 0..4 {
            assert!(
                state[k].abs() <= range[k] * (1.0 + 1e-12),
                "{name}: {state:?} vs {range:?}"
            );
        }
        // At least one entry saturated: the clamp is what held it.
        assert!((0..4).any(|k| range[k] > 0.0 && (state[k].abs() - range[k]).abs() < 1e-12));
        // Recovery is immediate: once the error reverses, the state leaves the limit.
        let before = c.integrator_state().to_vec();
        // Tendons 1 and 3 at 60 N > f_max: the proximal, medial and tendon errors flip sign.
        m.f[..4].copy_from_slice(&[60.0, 5.0, 60.0, 5.0]);
        c.tick(&m, &s);
        assert_ne!(c.integrator_state(), &before[..], "{name}");
        c.reset();
        assert!(c.integrator_state().iter().all(|v| *v == 0.0));
    }
}

#[test]
fn limited_range_integrator_removes_the_steady_state_torque_error() {
    // An inner position loop that droops under load, x = x_d − β f (a P-only position loop
    // against the tendon), and tendon springs f = k_s x. The proportional law (22) then
    // settles with a torque error; the limited-range integrator removes it on the joints.
    let s = Setpoint::torque(&[0.02, 0.2, 0.05]).unwrap();
    let (k_s, beta) = (5000.0, 1e-6);
    let run = |law: TensionLaw| -> [f64; 3] {
        let mut c = r2(TorqueLaw::Torque, law);
        let mut m = resting();
        m.x[..4].fill(0.002);
        let mut err = [0.0; 3];
        for _ in 0..6000 {
            for k in 0..4 {
                m.f[k] = k_s * m.x[k];
            }
            let cmd = *c.tick(&m, &s);
            assert!(cmd.fault().is_none());
            err.copy_from_slice(&cmd.error()[..3]);
            for k in 0..4 {
                m.x[k] = cmd.x_d()[k] - beta * m.f[k];
            }
        }
        err
    };
    let p = run(joint_law());
    let i = run(joint_integrating(3));
    let worst = |e: [f64; 3]| e.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    assert!(
        worst(p) > 1e-3,
        "the proportional law keeps an error: {p:?} N·m"
    );
    assert!(
        worst(i) < 1e-3 * worst(p),
        "the integrator removes it: {i:?} vs {p:?}"
    );
}

// ---------------------------------------------------------------------------------------
// Faults

/// A predicate on the expected fault.
type FaultCheck = fn(&Fault) -> bool;

#[test]
fn bad_readings_fault_hold_position_and_clear() {
    for (law_index, law) in all_laws(3).into_iter().enumerate() {
        let name = law.name();
        let mut c = r2(table_i::stiffness_law(), law);
        let s = Setpoint::position(&[0.0, 0.5, 1.0]).unwrap();
        let good = resting();
        let first = *c.tick(&good, &s);
        assert!(first.fault().is_none(), "{name}");
        let cases: Vec<(Measurement, FaultCheck)> = vec![
            (
                {
                    let mut m = good;
                    m.f[2] = f64::NAN;
                    m
                },
                |f| {
                    matches!(
                        f,
                        Fault::NonFinite {
                            signal: Signal::Tension,
                            index: 2,
                            ..
                        }
                    )
                },
            ),
            (
                {
                    let mut m = good;
                    m.f[0] = -5.0;
                    m
                },
                |f| matches!(f, Fault::TensionOutOfRange { tendon: 0, .. }),
            ),
            (
                {
                    let mut m = good;
                    m.f[3] = 1e6;
                    m
                },
                |f| matches!(f, Fault::TensionOutOfRange { tendon: 3, .. }),
            ),
            (
                {
                    let mut m = good;
                    m.q[1] = f64::NAN;
                    m
                },
                |f| {
                    matches!(
                        f,
                        Fault::NonFinite {
                            signal: Signal::JointPosition,
                            index: 1,
                            ..
                        }
                    )
                },
            ),
            (
                {
                    let mut m = good;
                    m.x_dot[1] = f64::INFINITY;
                    m
                },
                |f| {
                    matches!(
                        f,
                        Fault::NonFinite {
                            signal: Signal::ActuatorVelocity,
                            ..
                        }
                    )
                },
            ),
            (
                {
                    let mut m = good;
                    m.q_dot = Some([f64::NAN; 8]);
                    m
                },
                |f| {
                    matches!(
                        f,
                        Fault::NonFinite {
                            signal: Signal::JointVelocity,
                            ..
                        }
                    )
                },
            ),
            (Measurement::zeroed(2), |f| {
                matches!(
                    f,
                    Fault::WrongSize {
                        what: "measurement",
                        expected: 3,
                        got: 2
                    }
                )
            }),
        ];
        let mut faults = 0;
        for (bad, is_expected) in cases {
            let mut bad = bad;
            bad.x[..4].copy_from_slice(&[0.011, 0.012, 0.013, 0.014]);
            let cmd = *c.tick(&bad, &s);
            faults += 1;
            let fault = cmd.fault().expect("a fault");
            assert!(is_expected(&fault), "{name}: {fault:?}");
            assert!(!fault.to_string().is_empty());
            // Hold: x_d = the measured x (or the last valid x for a wrong-size measurement).
            let held: &[f64] = if bad.joints == 3 {
                &bad.x[..4]
            } else {
                &good.x[..4]
            };
            if bad.joints == 3 {
                assert_eq!(cmd.x_d(), held, "{name}");
            }
            assert!(cmd.x_d().iter().all(|x| x.is_finite()));
            assert!(cmd.correction().iter().all(|x| *x == 0.0));
            assert_eq!(cmd.fault_ticks(), faults);
        }
        // Clears on the next valid reading.
        let cmd = *c.tick(&good, &s);
        assert!(cmd.fault().is_none(), "{name}");
        assert_eq!(cmd.fault_ticks(), faults);
        assert_eq!(c.fault_events(), 1, "{name}: one continuous fault episode");
        // Integrators were frozen during the fault: the same as two valid ticks in a row.
        let mut twin = r2(table_i::stiffness_law(), all_laws(3)[law_index].clone());
        twin.tick(&good, &s);
        let twin_cmd = *twin.tick(&good, &s);
        assert!(
            cmd.x_d()
                .iter()
                .zip(twin_cmd.x_d())
                .all(|(a, b)| (a - b).abs() < 1e-15),
            "{name}: integrators frozen in the fault"
        );
    }
}

#[test]
fn non_finite_actuator_position_holds_the_last_valid_one() {
    let mut c = r2(table_i::stiffness_law(), joint_law());
    let s = Setpoint::position(&[0.0, 0.5, 1.0]).unwrap();
    let mut m = resting();
    m.x[..4].copy_from_slice(&[0.01, 0.02, 0.03, 0.04]);
    c.tick(&m, &s);
    m.x[1] = f64::NAN;
    m.x[2] = 0.05;
    let cmd = c.tick(&m, &s);
    assert!(matches!(
        cmd.fault(),
        Some(Fault::NonFinite {
            signal: Signal::ActuatorPosition,
            index: 1,
            ..
        })
    ));
    assert_eq!(cmd.x_d(), &[0.01, 0.02, 0.05, 0.04]);
}

#[test]
fn bad_setpoints_and_overflow_fault_too() {
    let mut c = r2(table_i::stiffness_law(), joint_law());
    let m = resting();
    let mut s = Setpoint::position(&[0.0, 0.5, 1.0]).unwrap();
    s.q_d[1] = f64::NAN;
    assert!(matches!(
        c.tick(&m, &s).fault(),
        Some(Fault::NonFinite {
            signal: Signal::DesiredPosition,
            index: 1,
            ..
        })
    ));
    let s = Setpoint::zeroed(4);
    assert!(matches!(
        c.tick(&m, &s).fault(),
        Some(Fault::WrongSize {
            what: "setpoint",
            ..
        })
    ));
    // Finite but extreme: K (q_d − q) overflows to infinity (q itself plausible).
    let s = Setpoint::position(&[f64::MAX, -f64::MAX, 0.0]).unwrap();
    let mut m2 = m;
    m2.q[0] = -1.0;
    let cmd = c.tick(&m2, &s);
    assert_eq!(cmd.fault(), Some(Fault::Overflow));
    assert!(cmd.x_d().iter().all(|x| x.is_finite()));
}

#[test]
fn over_tensioned_tendons_are_never_pulled_harder() {
    // A reading above f_max (but plausible) must not get a command that pulls further.
    for law in all_laws(3) {
        let name = law.name();
        let mut c = r2(TorqueLaw::Torque, law);
        let s = Setpoint::torque(&[0.0, 0.3, 0.0]).unwrap();
        let mut m = resting();
        let f_max = c.distributor().bounds().f_max();
        m.f[..4].copy_from_slice(&[1.2 * f_max, 5.0, 1.5 * f_max, 5.0]);
        m.x_dot[..4].fill(-0.01); // damping alone would pull (x_d = x − k_d ẋ > x)
        for _ in 0..50 {
            let cmd = c.tick(&m, &s);
            assert!(cmd.fault().is_none());
            assert!(
                cmd.x_d()[0] <= m.x[0] && cmd.x_d()[2] <= m.x[2],
                "{name}: {:?}",
                cmd.x_d()
            );
        }
    }
}

// ---------------------------------------------------------------------------------------
// The hand

fn two_joint_map() -> TendonMap {
    TendonMap::new(&[[0.010, -0.010, 0.0], [0.008, 0.008, -0.012]], None).unwrap()
}

#[test]
fn a_hand_ticks_fingers_of_different_sizes_and_laws() {
    let r2 = r2_index();
    let small = two_joint_map();
    let b = TensionBounds::new(2.0, 60.0).unwrap();
    let c_joint = ControllerConfig::new(table_i::stiffness_law(), joint_law(), b);
    let c_small = ControllerConfig::new(TorqueLaw::Torque, tendon_pi(), b);
    let mut hand =
        HandController::from_configs([("index", &r2, &c_joint), ("thumb", &small, &c_small)])
            .unwrap();
    assert_eq!(hand.len(), 2);
    assert_eq!(hand.names().collect::<Vec<_>>(), ["index", "thumb"]);
    assert_eq!(hand.finger_named("thumb").unwrap().joints(), 2);
    let mut ms = hand.measurement_buffer();
    let mut ss = hand.setpoint_buffer();
    for m in &mut ms {
        let t = m.joints + 1;
        m.f[..t].fill(10.0);
    }
    ss[0].q_d[1] = 0.5;
    ss[1].tau[0] = 0.1;
    let (_, allocs) = count(|| {
        for _ in 0..1000 {
            hand.tick(&ms, &ss);
        }
    });
    assert_eq!(allocs, 0);
    let cmds = hand.commands();
    assert_eq!(cmds[0].x_d().len(), 4);
    assert_eq!(cmds[1].x_d().len(), 3);
    assert!(cmds.iter().all(|c| c.fault().is_none()));
    // Missing inputs: that finger faults and holds; the others run.
    let cmds = hand.tick(&ms[..1], &ss);
    assert!(cmds[0].fault().is_none());
    assert!(matches!(cmds[1].fault(), Some(Fault::WrongSize { .. })));
    // Gains per finger between ticks.
    hand.finger_named_mut("index")
        .unwrap()
        .set_k_d(0.0)
        .unwrap();
    let dup = HandController::from_configs([("a", &r2, &c_joint), ("a", &r2, &c_joint)]);
    assert!(matches!(dup, Err(ControlError::DuplicateFinger { .. })));
}

// ---------------------------------------------------------------------------------------
// Zero allocation

#[test]
fn ticks_never_allocate_for_any_law_or_torque_mode() {
    let torque_laws = [
        table_i::stiffness_law(),
        TorqueLaw::Impedance {
            stiffness: FixedVector::filled(1.0, 3),
            damping: FixedVector::filled(0.01, 3),
        },
        TorqueLaw::Torque,
    ];
    for torque in &torque_laws {
        for law in all_laws(3) {
            let mut c = r2(torque.clone(), law);
            let mut m = resting();
            let mut s = Setpoint::position(&[0.1, 0.6, 0.9]).unwrap();
            s.tau[1] = 0.1;
            let (_, allocs) = count(|| {
                for i in 0..2000 {
                    // Vary the inputs, and pass through faults and back.
                    m.q[1] = 0.001 * i as f64;
                    m.f[0] = if i % 97 == 0 {
                        f64::NAN
                    } else {
                        8.0 + (i % 13) as f64
                    };
                    m.x_dot[2] = 1e-4 * (i % 7) as f64;
                    let cmd = c.tick(&m, &s);
                    std::hint::black_box(cmd);
                }
            });
            assert_eq!(allocs, 0, "{} / {}", torque.name(), c.law_name());
            assert!(c.fault_ticks() > 0);
        }
    }
}

// ---------------------------------------------------------------------------------------
// Properties

fn any_law() -> impl Strategy<Value = usize> {
    0usize..5
}

/// A valid R2 measurement: tensions within [0, f_max] (N), positions and velocities finite.
fn measurement(f_max: f64) -> impl Strategy<Value = Measurement> {
    (
        proptest::collection::vec(-2.0f64..2.0, 3),
        proptest::collection::vec(-0.05f64..0.05, 4),
        proptest::collection::vec(-0.5f64..0.5, 4),
        proptest::collection::vec(0.0..f_max, 4),
    )
        .prop_map(|(q, x, xd, f)| Measurement::from_slices(&q, &x, &xd, &f).unwrap())
}

/// Any valid R2 measurement: wide positions and velocities, tensions anywhere within the
/// default plausibility limits [−0.02 f_max, 2 f_max] (so the over-tension guard is active
/// for some).
fn wide_measurement(f_max: f64) -> impl Strategy<Value = Measurement> {
    (
        proptest::collection::vec(-100.0f64..100.0, 3),
        // Actuator positions and velocities within the plausibility limits (1 m, 10 m/s).
        proptest::collection::vec(-1.0f64..1.0, 4),
        proptest::collection::vec(-10.0f64..10.0, 4),
        proptest::collection::vec(-0.02 * f_max..=2.0 * f_max, 4),
        proptest::option::of(proptest::collection::vec(-100.0f64..100.0, 3)),
    )
        .prop_map(|(q, x, xd, f, q_dot)| {
            let m = Measurement::from_slices(&q, &x, &xd, &f).unwrap();
            match q_dot {
                Some(v) => m.with_q_dot(&v).unwrap(),
                None => m,
            }
        })
}

fn setpoint() -> impl Strategy<Value = Setpoint> {
    (
        proptest::collection::vec(-2.0f64..2.0, 3),
        proptest::collection::vec(-1.0f64..1.0, 3),
    )
        .prop_map(|(q_d, tau)| {
            let mut s = Setpoint::position(&q_d).unwrap();
            s.tau[..3].copy_from_slice(&tau);
            s
        })
}

fn wide_setpoint() -> impl Strategy<Value = Setpoint> {
    (
        proptest::collection::vec(-100.0f64..100.0, 3),
        proptest::collection::vec(-100.0f64..100.0, 3),
        proptest::collection::vec(-100.0f64..100.0, 3),
    )
        .prop_map(|(q_d, q_dot_d, tau)| {
            let mut s = Setpoint::position(&q_d).unwrap();
            s.q_dot_d[..3].copy_from_slice(&q_dot_d);
            s.tau[..3].copy_from_slice(&tau);
            s
        })
}

/// Joint-space gains with some entries zeroed, so that the range of Pᵀ K_p is a proper
/// subspace.
fn sparse_joint_gains() -> impl Strategy<Value = JointSpaceGains> {
    (
        proptest::collection::vec(prop_oneof![Just(0.0), 0.01f64..2.0], 3),
        prop_oneof![Just(0.0), 1e-6f64..1e-4],
        0.0f64..0.05,
    )
        .prop_map(|(k_p, k_p_internal, k_d)| JointSpaceGains {
            k_p: FixedVector::from_slice(&k_p),
            k_p_internal,
            k_d,
            integrator: None,
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases(256)))]

    #[test]
    fn commands_are_finite_and_f_d_is_in_bounds(
        law in any_law(),
        torque in 0usize..3,
        ms in proptest::collection::vec(wide_measurement(lbf(8.0)), 1..20),
        s in wide_setpoint(),
        paper in any::<bool>(),
    ) {
        let torque_law = [
            table_i::stiffness_law(),
            TorqueLaw::Impedance { stiffness: FixedVector::filled(2.0, 3), damping: FixedVector::filled(0.05, 3) },
            TorqueLaw::Torque,
        ][torque].clone();
        let mut c = r2(torque_law, all_laws(3)[law].clone());
        // The paper's method may leave the bounds slightly for this unbalanced finger
        // (Sec. II-C); the exact method (the default) never does.
        let tol = if paper {
            c.set_method(Method::PAPER);
            0.05
        } else {
            1e-9
        };
        let b = c.distributor().bounds();
        for m in &ms {
            let cmd = c.tick(m, &s);
            prop_assert!(cmd.fault().is_none(), "{:?}", cmd.fault());
            prop_assert!(cmd.x_d().iter().all(|x| x.is_finite()));
            for &f in cmd.f_d() {
                prop_assert!(b.contains(f, tol * b.f_max()), "f_d {:?}", cmd.f_d());
            }
            prop_assert!(cmd.alpha() > 0.0 && cmd.alpha() <= 1.0);
            for k in 0..4 {
                if m.f[k] > b.f_max() {
                    prop_assert!(cmd.x_d()[k] <= m.x[k], "over-tensioned tendon {} pulled", k);
                }
            }
        }
    }

    #[test]
    fn joint_space_correction_lies_in_the_range_of_pt_kp(
        gains in sparse_joint_gains(),
        m in measurement(lbf(8.0)),
        s in setpoint(),
    ) {
        let map = r2_index();
        let mut c = r2_paper(table_i::stiffness_law(), TensionLaw::JointSpace(gains.clone()));
        let cmd = *c.tick(&m, &s);
        prop_assert!(cmd.fault().is_none());
        // The error is τ̄_d − τ̄ with τ̄ = P f (eq. 1) and τ̄_d = (α τ_d, t_d).
        let mut tau = [0.0; 3];
        let t = map.apply(m.f(), &mut tau);
        let mut expected = [0.0; 4];
        for j in 0..3 {
            expected[j] = cmd.alpha() * cmd.tau_d()[j] - tau[j];
        }
        expected[3] = cmd.t_d() - t;
        // Δx = Pᵀ K_p e  ⇔  P⁻ᵀ Δx = K_p e: entries with zero gain get exactly no motion.
        let motion = implied_motion(&map, cmd.correction());
        let k: Vec<f64> = gains.k_p.iter().copied().chain([gains.k_p_internal]).collect();
        let scale = motion.iter().fold(1e-12f64, |a, b| a.max(b.abs()));
        for i in 0..4 {
            prop_assert!((cmd.error()[i] - expected[i]).abs() <= 1e-9 * (1.0 + expected[i].abs()));
            prop_assert!((motion[i] - k[i] * expected[i]).abs() <= 1e-9 * scale,
                "entry {}: motion {:?}, K_p {:?}, e {:?}", i, motion, k, expected);
        }
        // x_d = x − k_d ẋ + Δx (eq. 22)
        for kk in 0..4 {
            let want = m.x[kk] - gains.k_d * m.x_dot[kk] + cmd.correction()[kk];
            prop_assert!((cmd.x_d()[kk] - want).abs() <= 1e-15 + 1e-12 * want.abs());
        }
    }

    #[test]
    fn correction_is_zero_at_rest_with_f_equal_f_d(
        joint in any::<bool>(),
        m in measurement(lbf(8.0)),
        s in setpoint(),
    ) {
        let law = if joint {
            TensionLaw::JointSpace(table_i::joint_space_gains())
        } else {
            TensionLaw::TendonSpace(table_i::tendon_space_gains())
        };
        let mut c = r2(table_i::stiffness_law(), law);
        let f_d = c.tick(&m, &s).f_d().to_vec();
        let mut rest = m;
        rest.x_dot = [0.0; 9];
        rest.f[..4].copy_from_slice(&f_d);
        let cmd = c.tick(&rest, &s);
        prop_assert!(cmd.fault().is_none());
        let x_scale = rest.x[..4].iter().fold(0.0f64, |a, b| a.max(b.abs()));
        for k in 0..4 {
            // Zero up to the rounding of τ̄ = P f (a few ulps of f_max times the gain).
            prop_assert!(cmd.correction()[k].abs() < 1e-12, "{:?}", cmd.correction());
            prop_assert!((cmd.x_d()[k] - rest.x[k]).abs() < 1e-12 + 1e-15 * x_scale);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases(256)))]

    /// The taut guard (on by default) against the paper's laws (off), fed the same readings:
    /// it raises only the internal-tension target, to t_s + lift with
    /// lift = max_k (f_min − f_k) / a_k, and releases the k_d ẋ brake on a tendon below f_min
    /// that is taking up. Under the joint-space law the joint entries of the error are
    /// unchanged, and the joint motion P⁻ᵀ Δx changes only by the take-up of the tendons below
    /// f_min: Δx_k += (Pᵀ K_p P)_kk (f_min − f_k), none while every tension is at f_min or above
    /// (decoupling kept).
    #[test]
    fn taut_guard_raises_only_the_internal_tension_target(
        joint in any::<bool>(),
        k_d in 0.0f64..0.05,
        m in measurement(lbf(8.0)),
        s in setpoint(),
    ) {
        let law = if joint {
            TensionLaw::JointSpace(JointSpaceGains { k_d, ..table_i::joint_space_gains() })
        } else {
            TensionLaw::TendonSpace(TendonSpaceGains { k_d, ..table_i::tendon_space_gains() })
        };
        let map = r2_index();
        let mut on = r2(table_i::stiffness_law(), law.clone());
        let mut off = r2_paper(table_i::stiffness_law(), law);
        prop_assert!(on.taut_guard() && !off.taut_guard());
        let (a, b) = (*on.tick(&m, &s), *off.tick(&m, &s));
        prop_assert!(a.fault().is_none() && b.fault().is_none());
        prop_assert_eq!(a.f_d(), b.f_d());
        let f_min = lbf(1.0);
        let lift = (0..4).map(|k| (f_min - m.f[k]) / map.a()[k]).fold(f64::NEG_INFINITY, f64::max);
        let mut tau = [0.0; 3];
        let t_s = map.apply(m.f(), &mut tau);
        let raise = (t_s + lift - b.t_d()).max(0.0);
        for i in 0..4 {
            let want = if joint {
                b.error()[i] + if i == 3 { raise } else { 0.0 }
            } else {
                b.error()[i] + map.a()[i] * raise
            };
            prop_assert!((a.error()[i] - want).abs() <= 1e-9 * (1.0 + want.abs()),
                "entry {}: guarded {:?}, paper {:?}, raise {}", i, a.error(), b.error(), raise);
        }
        if joint {
            // The take-up of every tendon below f_min, with the law's per-tendon gain.
            let g = table_i::joint_space_gains();
            let take_up: Vec<f64> = (0..4)
                .map(|k| {
                    let gain: f64 = (0..3).map(|i| g.k_p[i] * map.radii(i)[k].powi(2)).sum::<f64>()
                        + g.k_p_internal * map.internal_row()[k].powi(2);
                    gain * (f_min - m.f[k]).max(0.0)
                })
                .collect();
            let extra = implied_motion(&map, &take_up);
            let (ma, mb) = (implied_motion(&map, a.correction()), implied_motion(&map, b.correction()));
            for j in 0..3 {
                let want = mb[j] + extra[j];
                prop_assert!((ma[j] - want).abs() <= 1e-12 * (1.0 + want.abs()), "joint {}: {:?} vs {:?} + {:?}", j, ma, mb, extra);
            }
            if take_up.iter().all(|t| *t == 0.0) {
                for j in 0..3 {
                    prop_assert!((ma[j] - mb[j]).abs() <= 1e-12 * (1.0 + mb[j].abs()));
                }
            }
        }
        for k in 0..4 {
            let released = if m.f[k] < f_min && m.x_dot[k] > 0.0 { k_d * m.x_dot[k] } else { 0.0 };
            let want = b.x_d()[k] + (a.correction()[k] - b.correction()[k]) + released;
            prop_assert!((a.x_d()[k] - want).abs() <= 1e-15 + 1e-12 * want.abs());
        }
    }
}

/// The guard acts: a joint-space tick with one tendon well below f_min asks for the internal
/// tension that brings it back to f_min, not the distribution's t_d; with every tension at
/// f_d it is silent.
#[test]
fn taut_guard_lifts_a_slack_tendon_to_f_min() {
    let map = r2_index();
    let f_min = lbf(1.0);
    let s = Setpoint::torque(&[0.05, 0.1, 0.05]).unwrap();
    for joint in [true, false] {
        let law = if joint { joint_law() } else { tendon_law() };
        let mut c = r2(TorqueLaw::Torque, law.clone());
        let mut m = resting();
        let f_d = c.tick(&m, &s).f_d().to_vec();
        m.f[..4].copy_from_slice(&f_d);
        let quiet = *c.tick(&m, &s);
        let mut paper = r2_paper(TorqueLaw::Torque, law);
        let bare = *paper.tick(&m, &s);
        for k in 0..4 {
            // Equal up to rounding: the lowest f_d is f_min itself.
            assert!((quiet.correction()[k] - bare.correction()[k]).abs() < 1e-15);
        }
        // Tendon 2 at a tenth of f_min: lift = (f_min − f_2) / a_2 above the sensed t.
        m.f[2] = 0.1 * f_min;
        let cmd = *c.tick(&m, &s);
        let lift = (0..4)
            .map(|k| (f_min - m.f[k]) / map.a()[k])
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(lift > 0.0);
        if joint {
            assert!(
                (cmd.error()[3] - lift).abs() < 1e-9,
                "{:?}, lift {lift}",
                cmd.error()
            );
        } else {
            // Every tendon-space target rises along a by t_s + lift − t_d > 0.
            let mut tau = [0.0; 3];
            let raise = map.apply(m.f(), &mut tau) + lift - cmd.t_d();
            assert!(raise > 0.0);
            for k in 0..4 {
                let want = cmd.f_d()[k] + map.a()[k] * raise - m.f[k];
                assert!((cmd.error()[k] - want).abs() < 1e-9, "{:?}", cmd.error());
            }
        }
        assert!(
            cmd.correction()[2] > 0.0,
            "tendon 2 is taken up: {:?}",
            cmd.correction()
        );
    }
}

/// The position integrator (an addition to eq. 13, the paper's "limited-range integrator"):
/// τ_d = K (q_d − q + z) with z_i ← clamp(z_i + rate (q_d,i − q_i) Δt, ±limit), integrated
/// only while |q_d,i − q_i| ≤ limit; frozen in a fault, cleared by `reset`, unused in torque
/// mode, and off by default.
#[test]
fn position_integrator_adds_a_limited_integral_of_the_position_error() {
    let k = [0.4, 0.3, 0.5];
    let stiffness = TorqueLaw::Stiffness {
        stiffness: FixedVector::from_slice(&k),
    };
    let p = PositionIntegrator {
        rate: 5.0,
        limit: 0.2,
    };
    let config = |torque: TorqueLaw| {
        ControllerConfig::new(torque, joint_law(), bounds(1.0, 8.0))
            .with_position_integrator(Some(p))
    };
    let mut c = FingerController::new(&r2_index(), &config(stiffness.clone())).unwrap();
    assert_eq!(c.position_integrator(), Some(p));
    let m = resting();
    // Errors 0.1 (integrated), −0.15 (integrated), 0.5 (outside the range: not integrated).
    let s = Setpoint::position(&[0.1, -0.15, 0.5]).unwrap();
    let dt = c.period();
    let mut z = [0.0f64; 3];
    for tick in 0..400 {
        let cmd = *c.tick(&m, &s);
        for i in 0..3 {
            let e = s.q_d[i] - m.q[i];
            if e.abs() <= p.limit {
                z[i] = (z[i] + p.rate * e * dt).clamp(-p.limit, p.limit);
            }
            let want = k[i] * (e + z[i]);
            assert!(
                (cmd.tau_d()[i] - want).abs() < 1e-12,
                "tick {tick}, joint {i}: τ_d {} vs {want}",
                cmd.tau_d()[i]
            );
            assert!((c.position_integral()[i] - z[i]).abs() < 1e-15);
        }
    }
    // After 0.4 s: joint 0 saturated at +limit, joint 1 at −limit, joint 2 never integrated.
    assert_eq!(c.position_integral(), &[0.2, -0.2, 0.0]);
    // A fault freezes z.
    let mut bad = m;
    bad.f[1] = f64::NAN;
    assert!(c.tick(&bad, &s).fault().is_some());
    assert_eq!(c.position_integral(), &[0.2, -0.2, 0.0]);
    // A narrower range clamps the state; reset clears it; None turns it off.
    c.set_position_integrator(Some(PositionIntegrator {
        rate: 5.0,
        limit: 0.05,
    }))
    .unwrap();
    assert_eq!(c.position_integral(), &[0.05, -0.05, 0.0]);
    c.reset();
    assert_eq!(c.position_integral(), &[0.0, 0.0, 0.0]);
    c.set_position_integrator(None).unwrap();
    c.tick(&m, &s);
    assert_eq!(c.position_integral(), &[0.0, 0.0, 0.0]);
    // Bad gains are refused by name, and leave the controller unchanged.
    for (bad, gain) in [
        (
            PositionIntegrator {
                rate: -1.0,
                limit: 0.2,
            },
            "position_integrator.rate",
        ),
        (
            PositionIntegrator {
                rate: 5.0,
                limit: f64::NAN,
            },
            "position_integrator.limit",
        ),
    ] {
        let err = c.set_position_integrator(Some(bad)).unwrap_err();
        assert!(err.to_string().contains(gain), "{err}");
        assert!(
            FingerController::new(
                &r2_index(),
                &config(stiffness.clone()).with_position_integrator(Some(bad))
            )
            .is_err()
        );
    }
    assert_eq!(c.position_integrator(), None);
    // Torque mode ignores it; the default is off.
    let mut t = FingerController::new(&r2_index(), &config(TorqueLaw::Torque)).unwrap();
    let torque = Setpoint::torque(&[0.05, 0.1, 0.05]).unwrap();
    for _ in 0..10 {
        t.tick(&m, &torque);
    }
    assert_eq!(t.position_integral(), &[0.0, 0.0, 0.0]);
    assert_eq!(r2(stiffness, joint_law()).position_integrator(), None);
}

#[test]
fn tick_into_writes_the_same_command_as_tick() {
    for law in all_laws(3) {
        let name = law.name();
        let mut a = r2(table_i::stiffness_law(), law.clone());
        let mut b = r2(table_i::stiffness_law(), law);
        let s = Setpoint::position(&[0.1, 0.6, 0.9]).unwrap();
        let mut out = Command::zeroed(3);
        let mut m = resting();
        for i in 0..50 {
            m.q[1] = 0.01 * i as f64;
            m.f[2] = if i % 7 == 3 {
                f64::NAN
            } else {
                9.0 + i as f64 * 0.1
            };
            let cmd = *a.tick(&m, &s);
            b.tick_into(&m, &s, &mut out);
            // Debug text, because a fault may carry the NaN it found (NaN ≠ NaN).
            assert_eq!(format!("{cmd:?}"), format!("{out:?}"), "{name}, tick {i}");
        }
        assert_eq!(a.fault_ticks(), b.fault_ticks());
        assert_eq!(a.fault_events(), b.fault_events());
        assert!(b.fault_events() > 1);
    }
}

/// Issue "Hardening": finite but absurd readings (x or ẋ = 1e300) gave x_d ≈ −1e298 m with no
/// fault, for every law. Positions and velocities now have plausibility limits too.
#[test]
fn absurd_positions_and_velocities_fault_and_hold() {
    let laws = [joint_law(), tendon_law()];
    for law in laws {
        let mut c = r2(table_i::stiffness_law(), law);
        let s = Setpoint::position(&[0.0, 0.5, 1.0]).unwrap();
        for (what, edit) in [
            (
                "x",
                &(|m: &mut Measurement| m.x[1] = 1e300) as &dyn Fn(&mut Measurement),
            ),
            ("x_dot", &|m: &mut Measurement| m.x_dot[2] = -1e300),
            ("q", &|m: &mut Measurement| m.q[0] = 1e300),
        ] {
            let mut m = resting();
            edit(&mut m);
            let cmd = c.tick(&m, &s);
            match cmd.fault() {
                Some(Fault::OutOfRange { signal, .. }) => assert_eq!(signal.name(), what),
                other => panic!("{what}: {other:?}"),
            }
            assert!(
                cmd.x_d().iter().all(|x| x.abs() <= 1.0),
                "{what}: {:?}",
                cmd.x_d()
            );
        }
        // A plausible reading clears the fault.
        assert!(c.tick(&resting(), &s).fault().is_none());
    }
}
