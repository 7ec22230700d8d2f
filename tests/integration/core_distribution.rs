//! Distribution on fixed cases: the R2 index finger, edge inputs, errors, no allocation.

use crate::alloc_counter::count;
use crate::support::{initial_solution, torques_of};
use sinew_core::fixtures::r2_index;
use sinew_core::units::{inch_lbf_to_newton_metres as inlb, lbf_to_newtons as lbf};
use sinew_core::{BatchError, DistributionError, Method, TensionBounds, TensionDistributor};

fn r2(method: Method, f_min_lb: f64, f_max_lb: f64) -> TensionDistributor {
    let b = TensionBounds::new(lbf(f_min_lb), lbf(f_max_lb)).unwrap();
    TensionDistributor::new(&r2_index(), b, method).unwrap()
}

#[test]
fn small_torques_use_the_initial_solution() {
    let d = r2(Method::Exact, 2.0, 40.0);
    let tau = [inlb(0.5), inlb(2.0), inlb(-1.0)];
    let out = d.distribute(&tau).unwrap();
    assert_eq!(out.alpha, 1.0);
    assert!(!out.scaled());
    assert_eq!(out.scaled_solutions, 0);
    let init = initial_solution(&r2_index(), &tau, lbf(2.0));
    for (a, b) in out.tensions().iter().zip(&init) {
        assert!((a - b).abs() < 1e-9);
    }
    let min = out.tensions().iter().cloned().fold(f64::INFINITY, f64::min);
    assert!((min - lbf(2.0)).abs() < 1e-9);
    let paper = r2(Method::PAPER, 2.0, 40.0).distribute(&tau).unwrap();
    assert_eq!(paper.tensions(), out.tensions());
}

#[test]
fn large_torques_are_scaled_into_bounds() {
    let d = r2(Method::Exact, 2.0, 40.0);
    let tau = [inlb(-50.0), inlb(100.0), inlb(100.0)];
    let out = d.distribute(&tau).unwrap();
    assert!(out.scaled() && out.alpha > 0.0 && out.alpha < 1.0);
    let max = out.tensions().iter().cloned().fold(0.0, f64::max);
    let min = out.tensions().iter().cloned().fold(f64::INFINITY, f64::min);
    assert!((max - lbf(40.0)).abs() < 1e-9 && (min - lbf(2.0)).abs() < 1e-9);
    // The torques produced are α τ: the direction is kept, no coupling.
    let produced = torques_of(&r2_index(), out.tensions());
    for j in 0..3 {
        assert!((produced[j] - out.alpha * tau[j]).abs() < 1e-9);
    }
}

#[test]
fn paper_iterations_are_selectable_and_capped() {
    // Search the paper's grid for a point where the first scaled solution leaves the bounds.
    let first = r2(Method::Paper { iterations: 0 }, 2.0, 40.0);
    let capped = r2(Method::PAPER, 2.0, 40.0);
    let exact = r2(Method::Exact, 2.0, 40.0);
    let (lo, hi) = (lbf(2.0), lbf(40.0));
    let mut found = 0;
    for a in (-50..=100).step_by(5) {
        for b in (-50..=100).step_by(5) {
            for c in (-50..=100).step_by(5) {
                let tau = [inlb(a as f64), inlb(b as f64), inlb(c as f64)];
                let f1 = first.distribute(&tau).unwrap();
                let out = |f: &[f64]| f.iter().any(|&x| x < lo - 1e-9 || x > hi + 1e-9);
                if out(f1.tensions()) {
                    found += 1;
                    assert_eq!(f1.scaled_solutions, 1);
                    let f2 = capped.distribute(&tau).unwrap();
                    assert_eq!(
                        f2.scaled_solutions, 2,
                        "a second scaled solution is computed"
                    );
                    assert!(!f2.fallback);
                    // The exact method never leaves the bounds.
                    assert!(!out(exact.distribute(&tau).unwrap().tensions()));
                }
            }
        }
    }
    assert!(
        found > 0,
        "the unbalanced R2 finger with f_min = 2 lb must need iterations somewhere"
    );
}

#[test]
fn zero_tiny_and_huge_torques() {
    let d = r2(Method::Exact, 2.0, 40.0);
    let out = d.distribute(&[0.0; 3]).unwrap();
    assert_eq!(out.alpha, 1.0);
    let min = out.tensions().iter().cloned().fold(f64::INFINITY, f64::min);
    assert!((min - lbf(2.0)).abs() < 1e-12);
    for tau in [
        [1e-300, -1e-300, 5e-310],
        [1e300, -1e308, f64::MAX],
        [-f64::MAX, f64::MAX, -f64::MAX],
        // Finite torques whose sum overflows (the finiteness test is one sum).
        [f64::MAX, f64::MAX, 1.0],
        // Each below the normalising threshold (1e150 N·m), their sum of magnitudes above
        // it: the general path without normalising.
        [6e149, -6e149, 6e149],
    ] {
        for method in [
            Method::Exact,
            Method::PAPER,
            Method::Paper { iterations: 0 },
        ] {
            let mut dd = d.clone();
            dd.set_method(method);
            let out = dd.distribute(&tau).unwrap();
            assert!(
                out.tensions().iter().all(|f| f.is_finite()),
                "{method:?} {tau:?} -> {out:?}"
            );
            assert!(out.alpha.is_finite() && out.alpha > 0.0 && out.alpha <= 1.0);
            assert!(out.internal.is_finite());
        }
    }
}

#[test]
fn bad_torques_are_errors_not_nan() {
    let d = r2(Method::Exact, 2.0, 40.0);
    assert_eq!(
        d.distribute(&[0.0, 1.0]).unwrap_err(),
        DistributionError::WrongTorqueCount {
            expected: 3,
            got: 2
        }
    );
    match d.distribute(&[0.0, f64::NAN, 1.0]).unwrap_err() {
        DistributionError::NonFiniteTorque { joint: 1, value } => assert!(value.is_nan()),
        other => panic!("{other:?}"),
    }
    let e = d.distribute(&[f64::INFINITY, 0.0, 0.0]).unwrap_err();
    assert!(e.to_string().contains("joint 0"));
    // The first non-finite joint is named, also when the finite ones overflow their sum or
    // an infinity of each sign cancels to NaN.
    for (tau, joint) in [
        ([f64::MAX, f64::MAX, f64::NEG_INFINITY], 2),
        ([1.0, f64::INFINITY, f64::NEG_INFINITY], 1),
    ] {
        match d.distribute(&tau).unwrap_err() {
            DistributionError::NonFiniteTorque { joint: j, .. } => assert_eq!(j, joint, "{tau:?}"),
            other => panic!("{other:?}"),
        }
    }
}

#[test]
fn bounds_can_change_without_rebuilding() {
    let mut d = r2(Method::Exact, 2.0, 40.0);
    let tau = [inlb(0.0), inlb(3.1), inlb(0.0)];
    assert!(!d.distribute(&tau).unwrap().scaled());
    let ((), allocs) = count(|| {
        d.set_bounds(TensionBounds::new(lbf(1.0), lbf(8.0)).unwrap())
            .unwrap()
    });
    assert_eq!(allocs, 0);
    assert!(
        d.distribute(&tau).unwrap().scaled(),
        "3.1 in·lb exceeds what [1, 8] lb allows"
    );
    assert!(
        d.set_bounds(TensionBounds::new(lbf(2.0), lbf(3.0)).unwrap())
            .is_err()
    );
    assert_eq!(
        d.bounds().f_max(),
        lbf(8.0),
        "rejected bounds leave the old ones in force"
    );
}

#[test]
fn torque_ramp_saturates_near_2_24_inlb() {
    // Sec. IV-C: bounds [1, 8] lb, proximal torque ramped from 0; the distribution alone
    // starts scaling at about 2.24 in·lb.
    let d = r2(Method::Exact, 1.0, 8.0);
    let onset = (0..=3100)
        .map(|i| i as f64 * 1e-3)
        .find(|&x| d.distribute(&[0.0, inlb(x), 0.0]).unwrap().scaled())
        .unwrap();
    assert!((onset - 2.24).abs() < 0.02, "onset at {onset} in·lb");
}

#[test]
fn distribution_never_allocates() {
    let mut dists = vec![r2(Method::Exact, 2.0, 40.0), r2(Method::PAPER, 2.0, 40.0)];
    dists.push(r2(Method::Paper { iterations: 0 }, 0.0, 40.0));
    let torques: Vec<[f64; 3]> = (0..2000)
        .map(|i| {
            let x = i as f64;
            [
                inlb((x * 0.37).sin() * 80.0),
                inlb((x * 0.11).cos() * 120.0),
                inlb((x * 0.07).sin() * 1e6),
            ]
        })
        .collect();
    let mut sink = 0.0;
    let (_, allocs) = count(|| {
        for d in &dists {
            for tau in &torques {
                let out = d.distribute(tau).unwrap();
                sink += out.tensions()[0] + out.alpha;
            }
            let _ = d.distribute(&[f64::NAN, 0.0, 0.0]);
            let _ = d.distribute(&[0.0]);
        }
    });
    assert!(sink.is_finite());
    assert_eq!(allocs, 0, "distribute must not allocate");
}

#[test]
fn the_largest_upper_bound_keeps_every_output_finite() {
    // f_max = MAX_TENSION is accepted; above it is refused with the limit in the message.
    // (With f_max = 1e308 the products overflowed and tensions came out NaN.)
    let map = r2_index();
    let err = TensionBounds::new(1.0, 1e308).unwrap_err();
    assert!(err.to_string().contains("1000000000"), "{err}");
    assert!(TensionBounds::new(1.0, sinew_core::MAX_TENSION * 1.000_001).is_err());
    let bounds = TensionBounds::new(0.0, sinew_core::MAX_TENSION).unwrap();
    for method in [
        Method::Exact,
        Method::PAPER,
        Method::Paper { iterations: 0 },
    ] {
        let dist = TensionDistributor::new(&map, bounds, method).unwrap();
        for tau in [
            [1e308, 0.0, 0.0],
            [-1e308, 1e308, -1e308],
            [f64::MAX, f64::MAX, f64::MAX],
            [1e-308, -1e9, 1e9],
        ] {
            let d = dist.distribute(&tau).unwrap();
            assert!(
                d.alpha.is_finite() && d.internal.is_finite(),
                "{method:?} {tau:?}"
            );
            for &f in d.tensions() {
                assert!(f.is_finite(), "{method:?} {tau:?}: {:?}", d.tensions());
                assert!((-1e-6..=sinew_core::MAX_TENSION * (1.0 + 1e-9)).contains(&f));
            }
        }
    }
}

#[test]
fn a_batch_names_its_bad_row_and_refuses_a_bad_shape_without_allocating() {
    let d = r2(Method::Exact, 2.0, 40.0);
    let mut taus = vec![0.1; 3 * 5];
    taus[3 * 3 + 2] = f64::INFINITY;
    let (mut f, mut a, mut t) = (vec![-1.0; 4 * 5], vec![-1.0; 5], vec![-1.0; 5]);
    let (result, allocs) = count(|| d.distribute_rows(&taus, &mut f, &mut a, &mut t));
    assert_eq!(allocs, 0);
    match result.unwrap_err() {
        BatchError::Row {
            row: 3,
            error: DistributionError::NonFiniteTorque { joint: 2, .. },
        } => {}
        other => panic!("{other:?}"),
    }
    // The rows before it are written, the rest are not.
    assert!(a[..3].iter().all(|&x| x > 0.0) && a[3..].iter().all(|&x| x == -1.0));
    let shape = d
        .distribute_rows(&taus[..14], &mut f, &mut a, &mut t)
        .unwrap_err();
    assert!(
        matches!(shape, BatchError::Shape { taus: 14, .. }),
        "{shape:?}"
    );
    assert!(shape.to_string().contains("needs 15 torques"), "{shape}");
    let shape = d
        .distribute_rows(&taus, &mut f[..19], &mut a, &mut t)
        .unwrap_err();
    assert!(
        matches!(shape, BatchError::Shape { tensions: 19, .. }),
        "{shape}"
    );
}
