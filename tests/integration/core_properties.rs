//! Property tests of the distribution over random tendon-controllable maps (n = 1..=6).

use crate::support::{
    MapSpec, cases, initial_solution, lp_reference, map_spec, torque_component, torques_of,
};
use proptest::prelude::*;
use sinew_core::{Distribution, Method, TendonMap, TensionBounds, TensionDistributor};

/// A random finger with bounds that satisfy eq. 9 and a torque vector.
#[derive(Debug, Clone)]
struct Case {
    spec: MapSpec,
    f_min: f64,
    /// f_max = f_min · ratio · (1 + margin), or `f_max_zero_min` when f_min = 0.
    margin: f64,
    f_max_zero_min: f64,
    tau: Vec<f64>,
}

impl Case {
    fn setup(&self, method: Method) -> Option<(TendonMap, TensionDistributor)> {
        let map = self.spec.build()?;
        let f_max = self.f_max_for(&map);
        let bounds = TensionBounds::new(self.f_min, f_max).ok()?;
        let d = TensionDistributor::new(&map, bounds, method).ok()?;
        Some((map, d))
    }
    fn f_max_for(&self, map: &TendonMap) -> f64 {
        if self.f_min == 0.0 {
            self.f_max_zero_min
        } else {
            map.required_f_max(self.f_min) * (1.0 + self.margin)
        }
    }
}

fn case(balanced: bool, zero_min: bool) -> impl Strategy<Value = Case> {
    (1usize..=6).prop_flat_map(move |n| {
        let f_min = if zero_min {
            Just(0.0).boxed()
        } else {
            prop_oneof![1 => Just(0.0), 4 => 0.1f64..50.0].boxed()
        };
        (
            map_spec(n, balanced),
            f_min,
            prop_oneof![1 => 1e-6f64..1e-3, 3 => 0.01f64..20.0],
            1.0f64..500.0,
            proptest::collection::vec(torque_component(), n),
        )
            .prop_map(|(spec, f_min, margin, f_max_zero_min, tau)| Case {
                spec,
                f_min,
                margin,
                f_max_zero_min,
                tau,
            })
    })
}

fn assert_in_bounds(out: &Distribution, b: TensionBounds) -> Result<(), TestCaseError> {
    let tol = 1e-9 * b.f_max();
    for &f in out.tensions() {
        prop_assert!(
            f >= b.f_min() - tol && f <= b.f_max() + tol,
            "tension {f} outside [{}, {}]",
            b.f_min(),
            b.f_max()
        );
    }
    Ok(())
}

fn close(a: &[f64], b: &[f64], tol: f64) -> bool {
    a.iter().zip(b).all(|(x, y)| (x - y).abs() <= tol)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases(384)))]

    #[test]
    fn exact_is_in_bounds_optimal_and_matches_an_lp(c in case(false, false)) {
        let Some((map, d)) = c.setup(Method::Exact) else { return Ok(()) };
        let b = d.bounds();
        let out = d.distribute(&c.tau).unwrap();
        assert_in_bounds(&out, b)?;
        prop_assert!(out.alpha > 0.0 && out.alpha <= 1.0, "α = {}", out.alpha);
        // R f = α τ.
        let produced = torques_of(&map, out.tensions());
        let rmax = (0..map.joints()).flat_map(|i| map.radii(i).to_vec()).fold(0.0f64, |m, x| m.max(x.abs()));
        for (p, t) in produced.iter().zip(&c.tau) {
            let tol = 1e-9 * (b.f_max() * rmax * map.tendons() as f64 + (out.alpha * t).abs());
            prop_assert!((p - out.alpha * t).abs() <= tol, "R f = {p}, α τ = {}", out.alpha * t);
        }
        // The lowest tension is f_min.
        let lowest = out.tensions().iter().cloned().fold(f64::INFINITY, f64::min);
        prop_assert!((lowest - b.f_min()).abs() <= 1e-9 * b.f_max());
        // α = 1 exactly when the initial solution fits.
        let init = initial_solution(&map, &c.tau, b.f_min());
        let init_max = init.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        if init_max.is_finite() && init_max <= b.f_max() * (1.0 - 1e-9) {
            prop_assert_eq!(out.alpha, 1.0);
            prop_assert!(close(out.tensions(), &init, 1e-9 * b.f_max()));
        } else if !(init_max <= b.f_max() * (1.0 + 1e-9)) {
            prop_assert!(out.alpha < 1.0);
        }
        // The same LP solved by microlp. Where the torques move the tensions by less than
        // the solver's tolerance (|A τ| < 1e-9 f_max), α is not determined to solver
        // precision (microlp then returns α ≈ 0 where α = 1 is feasible); the checks above
        // (bounds, R f = α τ, α = 1 exactly when the initial solution fits) still hold there.
        let a_tau = (0..map.tendons())
            .map(|k| map.a_row(k).iter().zip(&c.tau).map(|(a, t)| a * t).sum::<f64>().abs())
            .fold(0.0, f64::max);
        if a_tau < 1e-9 * b.f_max() {
            return Ok(());
        }
        if let Some((alpha, t)) = lp_reference(&map, &c.tau, b.f_min(), b.f_max()) {
            prop_assert!((alpha - out.alpha).abs() <= 1e-6 * alpha.abs().max(1e-300).max(out.alpha) || (alpha - out.alpha).abs() <= 1e-6,
                "α: LP {alpha} vs exact {}", out.alpha);
            prop_assert!((t - out.internal).abs() <= 1e-6 * t.abs().max(1.0), "t: LP {t} vs exact {}", out.internal);
        } else {
            // microlp fails on some badly scaled problems (proptest found a 6-joint map with a
            // 6.9e6 N·m torque, the regression file keeps it). Optimality is then checked by
            // its certificate instead: a slightly larger α leaves no internal tension t that
            // keeps every tendon within the bounds.
            prop_assert!(out.alpha < 1.0, "α = 1 is checked above; the LP failed anyway");
            let alpha = out.alpha * (1.0 + 1e-6);
            let (mut lower, mut upper) = (f64::NEG_INFINITY, f64::INFINITY);
            for k in 0..map.tendons() {
                let b_k: f64 = map.a_row(k).iter().zip(&c.tau).map(|(a, t)| a * t).sum();
                let a_k = map.a()[k];
                lower = lower.max((b.f_min() - alpha * b_k) / a_k);
                upper = upper.min((b.f_max() - alpha * b_k) / a_k);
            }
            prop_assert!(lower > upper, "α {} × (1 + 1e-6) still feasible: t in [{lower}, {upper}]", out.alpha);
        }
    }

    #[test]
    fn paper_equals_exact_when_f_min_is_zero(c in case(false, true)) {
        let Some((_, exact)) = c.setup(Method::Exact) else { return Ok(()) };
        let Some((_, paper)) = c.setup(Method::PAPER) else { return Ok(()) };
        let e = exact.distribute(&c.tau).unwrap();
        let p = paper.distribute(&c.tau).unwrap();
        assert_in_bounds(&p, paper.bounds())?;
        prop_assert!(close(p.tensions(), e.tensions(), 1e-9 * paper.bounds().f_max()), "paper {p:?} exact {e:?}");
        prop_assert!(p.scaled_solutions <= 1, "f_min = 0 needs no iteration");
    }

    #[test]
    fn paper_equals_exact_for_balanced_fingers(c in case(true, false)) {
        let Some((_, exact)) = c.setup(Method::Exact) else { return Ok(()) };
        let Some((_, paper)) = c.setup(Method::PAPER) else { return Ok(()) };
        let e = exact.distribute(&c.tau).unwrap();
        let p = paper.distribute(&c.tau).unwrap();
        assert_in_bounds(&p, paper.bounds())?;
        prop_assert!(close(p.tensions(), e.tensions(), 1e-9 * paper.bounds().f_max()), "paper {p:?} exact {e:?}");
        prop_assert!(p.scaled_solutions <= 1, "a balanced finger needs no iteration");
    }

    #[test]
    fn paper_initial_solution_equals_exact_when_unscaled(c in case(false, false)) {
        let Some((_, exact)) = c.setup(Method::Exact) else { return Ok(()) };
        let Some((_, paper)) = c.setup(Method::Paper { iterations: 0 }) else { return Ok(()) };
        let e = exact.distribute(&c.tau).unwrap();
        let p = paper.distribute(&c.tau).unwrap();
        if !e.scaled() {
            prop_assert_eq!(p.scaled_solutions, 0);
            prop_assert!(close(p.tensions(), e.tensions(), 1e-12 * paper.bounds().f_max()));
        }
        prop_assert!(p.tensions().iter().all(|f| f.is_finite()));
    }

    #[test]
    fn scaling_w_leaves_tensions_unchanged(c in case(false, false), k in prop_oneof![1e-3f64..1.0, 1.0f64..1e3]) {
        let Some(map) = c.spec.build() else { return Ok(()) };
        let w: Vec<f64> = map.internal_row().iter().map(|x| k * x).collect();
        let Ok(scaled) = TendonMap::new(&c.spec.radii, Some(&w)) else { return Ok(()) };
        let bounds = TensionBounds::new(c.f_min, c.f_max_for(&map)).unwrap();
        for method in [Method::Exact, Method::PAPER] {
            let f1 = TensionDistributor::new(&map, bounds, method).unwrap().distribute(&c.tau).unwrap();
            let Ok(d2) = TensionDistributor::new(&scaled, bounds, method) else { continue };
            let f2 = d2.distribute(&c.tau).unwrap();
            prop_assert!(close(f1.tensions(), f2.tensions(), 1e-9 * bounds.f_max()), "{method:?}: {f1:?} vs {f2:?}");
            prop_assert!((f2.internal - k * f1.internal).abs() <= 1e-9 * (k * f1.internal).abs().max(1.0));
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases(128)))]

    /// The batch kernel gives every row bit for bit what `distribute_into` gives it, for
    /// both methods, on generated maps and torques of every scale.
    #[test]
    fn distribute_rows_is_distribute_into_row_by_row(c in case(false, false)) {
        for method in [Method::Exact, Method::PAPER, Method::Paper { iterations: 0 }] {
            let Some((map, d)) = c.setup(method) else { return Ok(()) };
            let n = map.joints();
            let scales = [1.0, -1.0, 0.5, 1e-3, 1e3, 1e140, 0.0];
            // Rows that stay finite (a generated torque can be near the largest double).
            let taus: Vec<f64> = scales
                .iter()
                .filter(|&&s| c.tau.iter().all(|t| (t * s).is_finite()))
                .flat_map(|s| c.tau.iter().map(move |t| t * s))
                .collect();
            let rows = taus.len() / n;
            let (mut f, mut a, mut t) = (vec![0.0; rows * (n + 1)], vec![0.0; rows], vec![0.0; rows]);
            d.distribute_rows(&taus, &mut f, &mut a, &mut t).unwrap();
            let mut one = sinew_core::Distribution::zeroed(n + 1);
            for r in 0..rows {
                d.distribute_into(&taus[r * n..(r + 1) * n], &mut one).unwrap();
                let same = one.tensions().iter().zip(&f[r * (n + 1)..(r + 1) * (n + 1)]).all(|(x, y)| x.to_bits() == y.to_bits());
                prop_assert!(same && one.alpha.to_bits() == a[r].to_bits() && one.internal.to_bits() == t[r].to_bits(),
                    "{method:?} row {r}: {one:?} against {:?} {} {}", &f[r * (n + 1)..(r + 1) * (n + 1)], a[r], t[r]);
            }
        }
    }
}
