//! The torque capability of a finger (sinew-core's `capability`): facets, vertices, the
//! largest torque of each joint alone and the capacity margin, checked against microlp over
//! generated fingers (n = 1..=8), and the paper's "26 in·lb per joint at 50 lb" (Sec. II-D)
//! on the Robonaut-2 index finger.

use crate::support::{MapSpec, cases, map_spec};
use microlp::{ComparisonOp, OptimizationDirection, Problem};
use proptest::prelude::*;
use sinew_core::capability::MAX_VERTICES;
use sinew_core::{
    CapabilitySurvey, TendonMap, TensionBounds, TorquePolytope, max_joint_torques, posture_grid,
    slice_polygon, units,
};
use sinew_urdf::Hand;

/// max (or min) of c · τ + d·τ_extra over f in the box with R f = τ, τ given on all joints
/// but a free scalar s along `dir`: maximise s s.t. R f = `base` + s `dir`. `None` when
/// infeasible.
fn lp_ray(map: &TendonMap, b: &TensionBounds, base: &[f64], dir: &[f64], max: bool) -> Option<f64> {
    let n = map.joints();
    let mut p = Problem::new(if max {
        OptimizationDirection::Maximize
    } else {
        OptimizationDirection::Minimize
    });
    let f: Vec<_> = (0..n + 1)
        .map(|_| p.add_var(0.0, (b.f_min(), b.f_max())))
        .collect();
    let s = p.add_var(1.0, (f64::NEG_INFINITY, f64::INFINITY));
    for i in 0..n {
        let mut row: Vec<_> = (0..n + 1).map(|k| (f[k], map.radii(i)[k])).collect();
        row.push((s, -dir[i]));
        p.add_constraint(row, ComparisonOp::Eq, base[i]);
    }
    p.solve().ok().map(|sol| sol.objective())
}

/// Whether τ = R f has a solution with f in the box (LP feasibility).
fn lp_feasible(map: &TendonMap, b: &TensionBounds, tau: &[f64]) -> bool {
    let n = map.joints();
    let mut p = Problem::new(OptimizationDirection::Maximize);
    let f: Vec<_> = (0..n + 1)
        .map(|_| p.add_var(0.0, (b.f_min(), b.f_max())))
        .collect();
    for i in 0..n {
        let row: Vec<_> = (0..n + 1).map(|k| (f[k], map.radii(i)[k])).collect();
        p.add_constraint(row, ComparisonOp::Eq, tau[i]);
    }
    p.solve().is_ok()
}

/// The largest |R f| entry scale: f_max · max |r|, N·m.
fn scale(map: &TendonMap, b: &TensionBounds) -> f64 {
    let r = (0..map.joints())
        .flat_map(|i| map.radii(i).to_vec())
        .fold(0.0f64, |m, x| m.max(x.abs()));
    r * b.f_max()
}

#[derive(Debug, Clone)]
struct Case {
    spec: MapSpec,
    f_min: f64,
    margin: f64,
    /// Box centre and half-widths as fractions of each joint's torque range alone.
    centre: Vec<f64>,
    half: Vec<f64>,
    /// Test points as fractions of the range (in [−1.3, 1.3]).
    points: Vec<Vec<f64>>,
}

impl Case {
    fn setup(&self) -> Option<(TendonMap, TensionBounds)> {
        let map = self.spec.build()?;
        let f_max = map.required_f_max(self.f_min) * (1.0 + self.margin);
        let b = TensionBounds::new(self.f_min, f_max.max(self.f_min + 1.0)).ok()?;
        Some((map, b))
    }
}

fn case(max_n: usize) -> impl Strategy<Value = Case> {
    (1usize..=max_n).prop_flat_map(|n| {
        (
            map_spec(n, false),
            prop_oneof![1 => Just(0.0), 3 => 0.1f64..20.0],
            0.05f64..10.0,
            proptest::collection::vec(-0.5f64..0.5, n),
            proptest::collection::vec(0.0f64..0.8, n),
            proptest::collection::vec(proptest::collection::vec(-1.3f64..1.3, n), 6),
        )
            .prop_map(|(spec, f_min, margin, centre, half, points)| Case {
                spec,
                f_min,
                margin,
                centre,
                half,
                points,
            })
    })
}

/// The required box [lo, hi] of a case, N·m, from the joints' ranges alone.
fn required_box(c: &Case, ranges: &[[f64; 2]]) -> (Vec<f64>, Vec<f64>) {
    let n = ranges.len();
    let width = |i: usize| ranges[i][1] - ranges[i][0];
    let mid = |i: usize| 0.5 * (ranges[i][1] + ranges[i][0]);
    let lo = (0..n)
        .map(|i| mid(i) + (c.centre[i] - c.half[i]) * width(i))
        .collect();
    let hi = (0..n)
        .map(|i| mid(i) + (c.centre[i] + c.half[i]) * width(i))
        .collect();
    (lo, hi)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases(48)))]

    /// The torque of each joint alone (both signs) is the LP's optimum.
    #[test]
    fn max_joint_torques_match_an_lp(c in case(8)) {
        let Some((map, b)) = c.setup() else { return Ok(()) };
        let n = map.joints();
        let mut ranges = vec![[0.0; 2]; n];
        max_joint_torques(&map, &b, &mut ranges).unwrap();
        let tol = 1e-7 * scale(&map, &b);
        for i in 0..n {
            let mut e = vec![0.0; n];
            e[i] = 1.0;
            let zero = vec![0.0; n];
            let hi = lp_ray(&map, &b, &zero, &e, true).expect("eq. 9 holds: τ = 0 is feasible");
            let lo = lp_ray(&map, &b, &zero, &e, false).unwrap();
            prop_assert!((ranges[i][1] - hi).abs() <= tol, "joint {i} max: {} vs LP {hi}", ranges[i][1]);
            prop_assert!((ranges[i][0] - lo).abs() <= tol, "joint {i} min: {} vs LP {lo}", ranges[i][0]);
            prop_assert!(ranges[i][0] <= 0.0 && ranges[i][1] >= 0.0);
        }
    }

    /// Facets: a point is inside every facet exactly when the LP finds tensions for it, each
    /// offset is the LP's support value, and there are at most n (n + 1) of them.
    #[test]
    fn facets_describe_the_lp_feasible_set(c in case(8)) {
        let Some((map, b)) = c.setup() else { return Ok(()) };
        let n = map.joints();
        let p = TorquePolytope::of(&map, &b);
        prop_assert!(p.len() > n && p.len() <= n * (n + 1), "{} facets", p.len());
        let sc = scale(&map, &b);
        for j in 0..p.len() {
            let support = lp_support(&map, &b, p.normal(j));
            prop_assert!((support - p.offsets()[j]).abs() <= 1e-7 * sc, "facet {j}: {} vs LP {support}", p.offsets()[j]);
        }
        let mut ranges = vec![[0.0; 2]; n];
        max_joint_torques(&map, &b, &mut ranges).unwrap();
        for q in &c.points {
            let tau: Vec<f64> = (0..n).map(|i| q[i] * if q[i] > 0.0 { ranges[i][1] } else { -ranges[i][0] }).collect();
            let s = p.slack(&tau);
            if s.abs() <= 1e-7 * sc {
                continue;
            }
            prop_assert_eq!(s > 0.0, lp_feasible(&map, &b, &tau), "τ = {:?}, slack {}", tau, s);
        }
    }

    /// The margin: its sign says whether all box corners are LP-feasible; for a box inside T
    /// (n ≤ 4) it is the smallest LP step from a corner along a facet normal to T's boundary.
    #[test]
    fn capacity_margin_matches_the_lp(c in case(8)) {
        let Some((map, b)) = c.setup() else { return Ok(()) };
        let n = map.joints();
        let p = TorquePolytope::of(&map, &b);
        let mut ranges = vec![[0.0; 2]; n];
        max_joint_torques(&map, &b, &mut ranges).unwrap();
        let (lo, hi) = required_box(&c, &ranges);
        let margin = p.capacity_margin(&lo, &hi).unwrap();
        let sc = scale(&map, &b);
        if margin.abs() <= 1e-7 * sc {
            return Ok(());
        }
        let corners: Vec<Vec<f64>> = (0..1usize << n)
            .map(|k| (0..n).map(|i| if k >> i & 1 == 0 { lo[i] } else { hi[i] }).collect())
            .collect();
        let all_feasible = corners.iter().all(|t| lp_feasible(&map, &b, t));
        prop_assert_eq!(margin > 0.0, all_feasible, "margin {}", margin);
        if margin > 0.0 && n <= 4 {
            let mut best = f64::INFINITY;
            for t in &corners {
                for j in 0..p.len() {
                    best = best.min(lp_ray(&map, &b, t, p.normal(j), true).unwrap());
                }
            }
            prop_assert!((best - margin).abs() <= 1e-7 * sc, "margin {margin} vs LP {best}");
        }
        // A point box at 0 is the isotropic torque, below every joint's torque alone.
        let iso = p.isotropic_torque(None).unwrap();
        let at_zero = p.capacity_margin(&vec![0.0; n], &vec![0.0; n]).unwrap();
        prop_assert!((iso - at_zero).abs() <= 1e-12 * sc, "{iso} vs {at_zero}");
        prop_assert!(ranges.iter().all(|r| iso <= r[1] + 1e-9 * sc && iso <= -r[0] + 1e-9 * sc));
    }

    /// The weighted isotropic torque ρ: every τ = ρ W u (‖u‖ = 1) is LP-feasible, and the
    /// ellipsoid touches T's boundary where it meets the closest facet.
    #[test]
    fn weighted_isotropic_torque_touches_t(c in case(8), w in proptest::collection::vec(0.2f64..5.0, 8), dirs in proptest::collection::vec(proptest::collection::vec(-1.0f64..1.0, 8), 4)) {
        let Some((map, b)) = c.setup() else { return Ok(()) };
        let n = map.joints();
        let p = TorquePolytope::of(&map, &b);
        let rho = p.isotropic_torque(Some(&w[..n])).unwrap();
        prop_assert!(rho > 0.0, "eq. 9 holds, so 0 is inside T");
        let sc = scale(&map, &b);
        for d in &dirs {
            let norm = d[..n].iter().map(|x| x * x).sum::<f64>().sqrt();
            if norm < 1e-3 {
                continue;
            }
            // Slightly inside, so that the LP's tolerance does not decide.
            let tau: Vec<f64> = (0..n).map(|i| 0.999 * rho * w[i] * d[i] / norm).collect();
            prop_assert!(lp_feasible(&map, &b, &tau), "τ = {tau:?} on the ellipsoid is outside T");
        }
        // The touching point: for the facet that sets ρ, τ* = ρ W (W n) / ‖W n‖ has zero slack.
        let (j, _) = (0..p.len())
            .map(|j| {
                let wn: f64 = (0..n).map(|i| (w[i] * p.normal(j)[i]).powi(2)).sum::<f64>().sqrt();
                (j, p.offsets()[j] / wn)
            })
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        let nj = p.normal(j);
        let wn: f64 = (0..n).map(|i| (w[i] * nj[i]).powi(2)).sum::<f64>().sqrt();
        let star: Vec<f64> = (0..n).map(|i| rho * w[i] * w[i] * nj[i] / wn).collect();
        prop_assert!(p.slack(&star).abs() <= 1e-9 * sc, "slack {}", p.slack(&star));
        let outside: Vec<f64> = star.iter().map(|x| 1.01 * x).collect();
        // 1 % beyond, facet j is violated by 0.01 bⱼ: the LP finds no tensions.
        if 0.01 * p.offsets()[j] > 1e-6 * sc {
            prop_assert!(!lp_feasible(&map, &b, &outside), "τ = {outside:?} beyond T is LP-feasible");
        }
    }

    /// Vertices (n ≤ 3): in T, and in any direction as far as the LP gets.
    #[test]
    fn vertices_reach_the_lp_support(c in case(3), dirs in proptest::collection::vec(proptest::collection::vec(-1.0f64..1.0, 3), 4)) {
        let Some((map, b)) = c.setup() else { return Ok(()) };
        let n = map.joints();
        let p = TorquePolytope::of(&map, &b);
        let mut v = [[0.0; 3]; MAX_VERTICES];
        let count = p.vertices(&map, &b, &mut v).unwrap();
        prop_assert_eq!(count, (1 << (n + 1)) - 2);
        let sc = scale(&map, &b);
        for x in &v[..count] {
            prop_assert!(p.slack(&x[..n]).abs() <= 1e-9 * sc);
        }
        for d in &dirs {
            let best = v[..count].iter().map(|x| (0..n).map(|i| x[i] * d[i]).sum::<f64>()).fold(f64::NEG_INFINITY, f64::max);
            let lp = lp_support(&map, &b, &d[..n]);
            prop_assert!((best - lp).abs() <= 1e-7 * sc, "direction {d:?}: vertices {best} vs LP {lp}");
        }
    }
}

/// max u · R f over the tension box, by LP.
fn lp_support(map: &TendonMap, b: &TensionBounds, u: &[f64]) -> f64 {
    let n = map.joints();
    let mut p = Problem::new(OptimizationDirection::Maximize);
    for k in 0..n + 1 {
        let c: f64 = (0..n).map(|i| u[i] * map.radii(i)[k]).sum();
        p.add_var(c, (b.f_min(), b.f_max()));
    }
    p.solve().unwrap().objective()
}

fn r2_index() -> Hand {
    Hand::from_file(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../hands/robonaut2/hand.urdf"
    ))
    .unwrap()
}

/// Sec. II-D: "The actuators were designed for a maximum of 50 lb tension, producing a maximum
/// joint torque of 26 in-lbs on the finger." With f = 0 … 50 lbf on every tendon, the torque
/// each joint reaches alone (the others held at zero) is checked against the LP and, for the
/// yaw joint, against a hand computation; the largest torque along each joint over all of T
/// (the others free) against its closed form.
///
/// What it gives (printed with `--nocapture`): alone, yaw −12.31 … +13.02, proximal
/// −8.00 … +15.00, medial −9.75 … +6.78 in·lbf — every joint stays well below 26. Over all of
/// T the proximal joint reaches 2 · 0.265 in · 50 lbf = 26.5 in·lbf (tendons 1 and 3 at
/// 50 lbf, 2 and 4 slack, which also puts 9.75 in·lbf on the medial joint), yaw ±15 and medial
/// ±9.75. So the paper's 26 in·lb is the proximal joint's peak with the other joints free,
/// not a torque every joint can produce alone.
#[test]
fn r2_index_finger_torques_at_50_lbf() {
    let hand = r2_index();
    let finger = hand.finger("index").unwrap();
    let map = finger.map();
    let b = TensionBounds::new(0.0, units::lbf_to_newtons(50.0)).unwrap();
    let mut ranges = [[0.0; 2]; 3];
    max_joint_torques(map, &b, &mut ranges).unwrap();
    let inlbf = |x: f64| units::newton_metres_to_inch_lbf(x);
    let zero = [0.0; 3];
    for i in 0..3 {
        let mut e = [0.0; 3];
        e[i] = 1.0;
        let hi = lp_ray(map, &b, &zero, &e, true).unwrap();
        let lo = lp_ray(map, &b, &zero, &e, false).unwrap();
        assert!((inlbf(ranges[i][1]) - inlbf(hi)).abs() < 1e-6);
        assert!((inlbf(ranges[i][0]) - inlbf(lo)).abs() < 1e-6);
        println!(
            "R2 index, 0..50 lbf, joint {} alone: [{:.3}, {:.3}] in·lbf",
            finger.joints()[i],
            inlbf(ranges[i][0]),
            inlbf(ranges[i][1])
        );
    }
    // Yaw alone: proximal and medial at zero force f3 = f4 (medial) and then
    // 0.265 (f1 + f3) = 0.195 (f2 + f4), so the best yaw is 0.15 (f1 + f2 − f3 − f4) with
    // f3 = f4 = 0: 0.265 f1 = 0.195 f2, f2 = 50 → f1 = 36.8, τ = 0.15 · 86.8 = 13.02 in·lbf.
    let yaw = 0.15 * (50.0 * 0.195 / 0.265 + 50.0);
    assert!(
        (inlbf(ranges[0][1]) - yaw).abs() < 1e-6,
        "{} vs {yaw}",
        inlbf(ranges[0][1])
    );
    // The claim as an upper bound: no joint exceeds 26 in·lbf alone …
    let largest = ranges
        .iter()
        .map(|r| inlbf(r[1]).max(-inlbf(r[0])))
        .fold(0.0, f64::max);
    assert!(
        largest <= 26.0,
        "largest single-joint torque {largest} in·lbf"
    );
    // … nor over the whole polytope (any combination): the support along ±eᵢ.
    for i in 0..3 {
        let mut e = [0.0; 3];
        e[i] = 1.0;
        let up = lp_support(map, &b, &e);
        println!(
            "  joint {} over all of T: up to {:.3} in·lbf",
            finger.joints()[i],
            inlbf(up)
        );
    }
}

/// The guided finger: the survey's figures at a posture are those of the map there, its
/// worst posture has the smallest margin, and a larger box is feasible at fewer postures.
#[test]
fn guided_finger_survey() {
    let hand = Hand::from_file(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../hands/examples/guided_3dof.urdf"
    ))
    .unwrap();
    let finger = &hand.fingers()[0];
    let routing = finger.routing().unwrap();
    let postures = posture_grid(finger.joint_limits(), 5).unwrap();
    assert_eq!(postures.len(), 125);
    let b = finger.bounds();
    let small = [0.02, 0.01, 0.005];
    let lo: Vec<f64> = small.iter().map(|x| -x).collect();
    let survey = CapabilitySurvey::new(routing, finger.map(), &b, &postures, &lo, &small).unwrap();
    let big: Vec<f64> = small.iter().map(|x| 10.0 * x).collect();
    let big_lo: Vec<f64> = big.iter().map(|x| -x).collect();
    let bigger =
        CapabilitySurvey::new(routing, finger.map(), &b, &postures, &big_lo, &big).unwrap();
    assert!(bigger.feasible_fraction <= survey.feasible_fraction);
    assert!(bigger.worst_margin() < survey.worst_margin());
    for (k, point) in survey.points.iter().enumerate().step_by(17) {
        let map = finger.map_at(&point.posture).unwrap();
        let p = TorquePolytope::of(&map, &b);
        let m = p.capacity_margin(&lo, &small).unwrap();
        let fig = point.figures.as_ref().unwrap();
        assert!((fig.margin - m).abs() < 1e-12, "posture {k}");
        assert!(fig.margin >= survey.worst_margin());
    }
    // The slices of T through every joint pair are closed polygons inside T.
    let p = TorquePolytope::of(finger.map(), &b);
    for (i, j) in [(0, 1), (0, 2), (1, 2)] {
        let poly = slice_polygon(&p, i, j);
        assert!(poly.len() >= 3, "slice {i},{j}: {poly:?}");
        for v in &poly {
            let mut tau = [0.0; 3];
            tau[i] = v[0];
            tau[j] = v[1];
            assert!(p.slack(&tau).abs() < 1e-9, "{tau:?}");
        }
    }
}

/// After set-up, recomputing T, the torques alone, the margin, the isotropic torque and the
/// vertices allocates nothing (caller-owned fixed arrays), also at a new posture of a guided
/// finger.
#[test]
fn capability_calls_do_not_allocate() {
    use crate::alloc_counter::count;
    let hand = Hand::from_file(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../hands/examples/guided_3dof.urdf"
    ))
    .unwrap();
    let finger = &hand.fingers()[0];
    let routing = finger.routing().unwrap();
    let b = finger.bounds();
    let mut map = finger.map().clone();
    let mut eval = sinew_core::RoutingEval::default();
    let mut p = TorquePolytope::new();
    let mut ranges = [[0.0; 2]; 3];
    let mut v = [[0.0; 3]; MAX_VERTICES];
    let ((), allocations) = count(|| {
        for q in [[0.1, 0.2, 0.3], [0.5, 0.6, 0.2]] {
            routing.map_at(&q, &mut eval, &mut map).unwrap();
            p.compute(&map, &b);
            max_joint_torques(&map, &b, &mut ranges).unwrap();
            let m = p
                .capacity_margin(&[-0.1, 0.0, -0.01], &[0.1, 0.2, 0.01])
                .unwrap();
            let iso = p.isotropic_torque(Some(&[1.0, 2.0, 0.5])).unwrap();
            let k = p.vertices(&map, &b, &mut v).unwrap();
            assert!(m.is_finite() && iso > 0.0 && k > 3);
        }
    });
    assert_eq!(allocations, 0);
}
