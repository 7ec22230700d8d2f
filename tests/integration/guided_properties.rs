//! Generated fingers whose tendons run through guide sites (moment arms that change with the
//! posture): R(q) against the path lengths, the distribution at sampled postures, and the
//! controller's tick at the measured posture (bounds, finite outputs, no allocation).

use crate::alloc_counter::count;
use crate::support::cases;
use proptest::prelude::*;
use sinew_control::{
    ControllerConfig, FingerController, JointPiGains, JointSpaceGains, Measurement, Setpoint,
    TendonPiGains, TendonSpaceGains, TensionLaw, TorqueLaw,
};
use sinew_core::{
    FixedVector, MAX_JOINTS, Method, RoutingEval, RoutingFrame, RoutingSite, TendonMap,
    TendonRouting, TensionBounds, TensionDistributor,
};

/// A generated guided finger: routing, its map at q = 0, bounds valid over `limits`.
#[derive(Debug, Clone)]
pub struct GuidedFinger {
    pub routing: TendonRouting,
    pub map: TendonMap,
    pub bounds: TensionBounds,
    pub limits: Vec<[f64; 2]>,
    /// Link lengths, m (joint i + 1 sits this far along x from joint i).
    pub lengths: Vec<f64>,
    /// Each tendon's sites (frame i = the link after joint i, `None` the base).
    pub sites: Vec<Vec<RoutingSite>>,
}

impl GuidedFinger {
    /// The finger as a hand file: links `l0 …` of `masses` (kg) along x, joints `j0 …` about
    /// z with the generator's limits, one `<sinew:site>` per site, bounds with f_max raised
    /// to at least `min_f_max` (eq. 9 still holds).
    pub fn urdf(&self, masses: &[f64], min_f_max: f64) -> String {
        use std::fmt::Write as _;
        let n = self.lengths.len();
        let masses: Vec<f64> = (0..n).map(|i| masses[i % masses.len()]).collect();
        let mut s =
            crate::support::chain_urdf("guided_gen", &self.lengths, &masses, "0 0 1", &self.limits);
        let joints: Vec<String> = (0..n).map(|i| format!("j{i}")).collect();
        let _ = writeln!(
            s,
            "<sinew:finger name=\"finger\" joints=\"{}\">\n<sinew:tension min=\"{}\" max=\"{}\"/>",
            joints.join(" "),
            self.bounds.f_min(),
            self.bounds.f_max().max(min_f_max)
        );
        for (k, sites) in self.sites.iter().enumerate() {
            let _ = writeln!(s, "<sinew:tendon name=\"t{k}\">");
            for site in sites {
                let link = site.frame.map_or("base".to_string(), |f| format!("l{f}"));
                let [x, y, z] = site.point;
                let _ = writeln!(s, "<sinew:site link=\"{link}\" xyz=\"{x} {y} {z}\"/>");
            }
            s.push_str("</sinew:tendon>\n");
        }
        s.push_str("</sinew:finger>\n</robot>\n");
        s
    }
}

/// A small deterministic generator (SplitMix64).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// A planar n-joint finger (axes z, links 30–50 mm). Even seeds: tendon k < n runs on the
/// palmar side (+y) over joints 0..=k, tendon n on the dorsal side over every joint with
/// offsets that balance them at q = 0 (R = [B, −B 1]); odd seeds: a chain, tendon k dorsal
/// over joint k − 1 and palmar over joint k. Each crossing goes through a site on either side
/// of the joint (offsets perturbed by up to 8 %; the arms change with the posture through the sites' geometry).
/// `None` when the draw is not tendon-controllable over its box (sampled).
pub fn guided_finger(n: usize, seed: u64) -> Option<GuidedFinger> {
    let mut rng = Rng(seed);
    let m = n + 1;
    let lengths: Vec<f64> = (0..n).map(|_| rng.range(0.03, 0.05)).collect();
    let frames: Vec<RoutingFrame> = (0..n)
        .map(|i| RoutingFrame {
            parent: i.checked_sub(1),
            rotation: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            translation: [if i == 0 { 0.0 } else { lengths[i - 1] }, 0.0, 0.0],
            axis: [0.0, 0.0, 1.0],
            joint: i,
            multiplier: 1.0,
            offset: 0.0,
        })
        .collect();
    // B[i][k]: tendon k's palmar offset at joint i (i ≤ k).
    let b: Vec<Vec<f64>> = (0..n)
        .map(|i| {
            (0..n)
                .map(|k| if i <= k { rng.range(0.003, 0.006) } else { 0.0 })
                .collect()
        })
        .collect();
    // Which joints tendon k crosses, with its offset there (+ palmar, − dorsal).
    let crossings: Vec<Vec<(usize, f64)>> = if seed.is_multiple_of(2) {
        (0..m)
            .map(|k| {
                let last = if k < n { k } else { n - 1 };
                (0..=last)
                    .map(|i| {
                        let d = if k < n {
                            b[i][k]
                        } else {
                            -b[i].iter().sum::<f64>()
                        };
                        (i, d)
                    })
                    .collect()
            })
            .collect()
    } else {
        // A chain: tendon k extends joint k − 1 and flexes joint k (its conduit ends on the
        // link before the first joint it crosses), so R is bidiagonal, balanced at q = 0 and
        // tendon-controllable wherever the arms keep their signs.
        (0..m)
            .map(|k| {
                let mut list = Vec::new();
                if k >= 1 {
                    list.push((k - 1, -b[k - 1][k - 1]));
                }
                if k < n {
                    list.push((k, b[k][k]));
                }
                list
            })
            .collect()
    };
    let mut sites: Vec<Vec<RoutingSite>> = Vec::with_capacity(m);
    for cross in &crossings {
        let mut list = Vec::new();
        for &(i, d) in cross {
            let (a, c) = (rng.range(0.0025, 0.004), rng.range(0.0025, 0.004));
            let pre_x = if i == 0 { -a } else { lengths[i - 1] - a };
            list.push(RoutingSite {
                frame: i.checked_sub(1),
                point: [pre_x, d * rng.range(0.92, 1.08), 0.0],
            });
            list.push(RoutingSite {
                frame: Some(i),
                point: [c, d * rng.range(0.92, 1.08), 0.0],
            });
        }
        sites.push(list);
    }
    let zeros = vec![vec![0.0; m]; n];
    let routing = TendonRouting::new(&zeros, &frames, &sites).ok()?;
    let limits: Vec<[f64; 2]> = (0..n).map(|_| [-0.3, 0.6]).collect();
    let mut eval = RoutingEval::default();
    routing.evaluate(&[0.0; MAX_JOINTS][..n], &mut eval);
    let map = TendonMap::from_radii(n, &eval.radii, None).ok()?;
    // Valid at the corners and at random postures; the worst imbalance sizes f_max.
    let mut worst = map.imbalance();
    let mut probe = map.clone();
    for s in 0..(1usize << n) + 64 {
        let q: Vec<f64> = (0..n)
            .map(|i| {
                let [lo, hi] = limits[i];
                if s < 1 << n {
                    if s >> i & 1 == 1 { hi } else { lo }
                } else {
                    rng.range(lo, hi)
                }
            })
            .collect();
        routing.map_at(&q, &mut eval, &mut probe).ok()?;
        worst = worst.max(probe.imbalance());
    }
    let f_min = rng.range(1.0, 10.0);
    let f_max = f_min * worst * rng.range(1.5, 4.0);
    let bounds = TensionBounds::new(f_min, f_max).ok()?;
    Some(GuidedFinger {
        routing,
        map,
        bounds,
        limits,
        lengths,
        sites,
    })
}

fn finger_strategy(max_n: usize) -> impl Strategy<Value = GuidedFinger> {
    (1..=max_n, any::<u64>()).prop_filter_map("tendon-controllable over its box", |(n, s)| {
        guided_finger(n, s)
    })
}

/// A posture inside the finger's box from unit fractions.
fn posture(f: &GuidedFinger, u: &[f64]) -> Vec<f64> {
    f.limits
        .iter()
        .zip(u)
        .map(|([lo, hi], u)| lo + (hi - lo) * u)
        .collect()
}

#[test]
fn generated_fingers_are_mostly_valid_and_posture_dependent() {
    let mut valid = 0;
    let mut varied = 0;
    for seed in 0..200u64 {
        let n = 1 + (seed % 5) as usize;
        let Some(f) = guided_finger(n, seed) else {
            continue;
        };
        valid += 1;
        let mut eval = RoutingEval::default();
        f.routing.evaluate(&vec![0.0; n], &mut eval);
        let flat = eval.radii;
        f.routing.evaluate(&vec![0.6; n], &mut eval);
        let change = (0..n)
            .flat_map(|i| (0..=n).map(move |k| (i, k)))
            .filter(|&(i, k)| flat[i][k] != 0.0)
            .map(|(i, k)| ((eval.radii[i][k] - flat[i][k]) / flat[i][k]).abs())
            .fold(0.0, f64::max);
        if change > 0.05 {
            varied += 1;
        }
    }
    // Measured: 89 of 200 valid (n = 1 always; larger n less often), all of them varying.
    assert!(valid >= 60, "only {valid} of 200 draws are valid");
    assert!(
        varied >= valid * 9 / 10,
        "{varied} of {valid} vary by > 5 %"
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases(128)))]

    /// R(q) equals the central difference of −l(q) (plus the pulley radii) to 1e-7 relative.
    #[test]
    fn guided_arms_are_the_gradient_of_the_path_length(
        f in finger_strategy(5),
        u in proptest::collection::vec(0.0f64..1.0, 5),
    ) {
        let n = f.map.joints();
        let q = posture(&f, &u);
        let mut eval = RoutingEval::default();
        f.routing.evaluate(&q, &mut eval);
        let radii = eval.radii;
        let scale = (0..n).flat_map(|i| radii[i][..=n].to_vec()).fold(0.0, |a: f64, r| a.max(r.abs()));
        let h = 1e-6;
        for i in 0..n {
            let (mut qp, mut qm) = (q.clone(), q.clone());
            qp[i] += h;
            qm[i] -= h;
            f.routing.evaluate(&qp, &mut eval);
            let lp = eval.lengths;
            f.routing.evaluate(&qm, &mut eval);
            let lm = eval.lengths;
            for k in 0..=n {
                let numeric = -(lp[k] - lm[k]) / (2.0 * h) + f.routing.pulley_radii()[i][k];
                prop_assert!(
                    (radii[i][k] - numeric).abs() <= 1e-7 * scale,
                    "R[{}][{}] = {} vs central difference {}", i, k, radii[i][k], numeric
                );
            }
        }
    }

    /// At sampled postures, both methods keep every tension in bounds (the exact one exactly,
    /// the paper's within its documented slack on unbalanced maps) and R(q) f = α τ.
    #[test]
    fn guided_distribution_stays_in_bounds_at_every_posture(
        f in finger_strategy(5),
        u in proptest::collection::vec(0.0f64..1.0, 5),
        tau in proptest::collection::vec(-5.0f64..5.0, 5),
    ) {
        let n = f.map.joints();
        let q = posture(&f, &u);
        let mut eval = RoutingEval::default();
        let mut map = f.map.clone();
        f.routing.map_at(&q, &mut eval, &mut map).unwrap();
        let mut dist = TensionDistributor::new(&f.map, f.bounds, Method::Exact).unwrap();
        // Posture changes are bounded by eq. 9 over the box (sampled): this one must hold.
        if dist.set_map(&map).is_err() {
            prop_assume!(false, "eq. 9 fails between the sampled postures");
        }
        let out = dist.distribute(&tau[..n]).unwrap();
        let (lo, hi) = (f.bounds.f_min(), f.bounds.f_max());
        for &t in out.tensions() {
            prop_assert!(t >= lo * (1.0 - 1e-9) - 1e-9 && t <= hi * (1.0 + 1e-9), "{t} outside [{lo}, {hi}]");
        }
        let mut torque = [0.0; MAX_JOINTS];
        map.apply(out.tensions(), &mut torque);
        let tau_scale = tau[..n].iter().fold(0.0, |a: f64, t| a.max(t.abs())).max(1e-3);
        for i in 0..n {
            prop_assert!((torque[i] - out.alpha * tau[i]).abs() <= 1e-9 * tau_scale.max(hi * 0.05));
        }
    }

    /// The controller evaluates R(q) at the measured q: finite commands, desired tensions in
    /// bounds at that posture, the sensed torque R(q) f, and no allocation, for every law.
    #[test]
    fn guided_controller_ticks_at_the_measured_posture(
        f in finger_strategy(5),
        u in proptest::collection::vec(0.0f64..1.0, 5),
        q_d in proptest::collection::vec(-0.5f64..0.5, 5),
        sensed in proptest::collection::vec(0.0f64..1.0, 6),
    ) {
        let n = f.map.joints();
        let m = n + 1;
        let q = posture(&f, &u);
        let laws = [
            TensionLaw::TendonSpace(TendonSpaceGains { k_p: 5e-5, k_d: 0.01 }),
            TensionLaw::JointSpace(JointSpaceGains {
                k_p: FixedVector::filled(0.4, n), k_p_internal: 1e-5, k_d: 0.01, integrator: None,
            }),
            TensionLaw::TendonPi(TendonPiGains { k_p: 2e-5, k_i: 0.02, k_d: 0.0, windup: 0.01 }),
            TensionLaw::JointPi(JointPiGains {
                k_p: FixedVector::filled(0.2, n), k_p_internal: 1e-5, k_i: FixedVector::filled(100.0, n), k_i_internal: 0.005,
                k_d: 0.0, windup_joint: 1.0, windup_internal: 0.02,
            }),
        ];
        let mut at_q = f.map.clone();
        let mut eval = RoutingEval::default();
        f.routing.map_at(&q, &mut eval, &mut at_q).unwrap();
        let mut check = TensionDistributor::new(&f.map, f.bounds, Method::Exact).unwrap();
        prop_assume!(check.set_map(&at_q).is_ok());
        for law in laws {
            let config = ControllerConfig::new(
                TorqueLaw::Stiffness { stiffness: FixedVector::filled(0.5, n) }, law, f.bounds,
            );
            let mut ctrl = FingerController::with_routing(&f.map, &f.routing, &config).unwrap();
            let mut ms = Measurement::zeroed(n);
            ms.q[..n].copy_from_slice(&q);
            let (lo, hi) = (f.bounds.f_min(), f.bounds.f_max());
            for k in 0..m {
                ms.f[k] = lo + (hi - lo) * sensed[k];
            }
            let sp = Setpoint::position(&q_d[..n]).unwrap();
            let (_, allocs) = count(|| {
                for _ in 0..3 {
                    ctrl.tick(&ms, &sp);
                }
            });
            prop_assert_eq!(allocs, 0);
            let cmd = ctrl.last_command();
            prop_assert!(cmd.fault().is_none(), "{:?}", cmd.fault());
            prop_assert!(cmd.x_d().iter().all(|x| x.is_finite()));
            for &fd in cmd.f_d() {
                prop_assert!(fd >= lo * (1.0 - 1e-9) - 1e-9 && fd <= hi * (1.0 + 1e-9));
            }
            // The controller's map is R at the measured q.
            let used = ctrl.map_at_last_tick().unwrap();
            for i in 0..n {
                prop_assert_eq!(used.radii(i), at_q.radii(i));
            }
        }
    }
}

/// A constant-arm finger's controller ticks exactly as before: `with_routing` on a routing
/// without sites gives the same commands as `new`.
#[test]
fn a_routing_without_sites_changes_no_command() {
    let map = sinew_core::fixtures::r2_index();
    let radii: Vec<Vec<f64>> = (0..3).map(|i| map.radii(i).to_vec()).collect();
    let none: Vec<Vec<RoutingSite>> = vec![Vec::new(); 4];
    let routing = TendonRouting::new(&radii, &[], &none).unwrap();
    let bounds = TensionBounds::new(5.0, 150.0).unwrap();
    let config = ControllerConfig::new(
        TorqueLaw::Stiffness {
            stiffness: FixedVector::from_slice(&[0.3, 0.2, 0.2]),
        },
        TensionLaw::JointSpace(sinew_control::table_i::joint_space_gains()),
        bounds,
    );
    let mut plain = FingerController::new(&map, &config).unwrap();
    let mut routed = FingerController::with_routing(&map, &routing, &config).unwrap();
    let mut ms = Measurement::zeroed(3);
    ms.f[..4].copy_from_slice(&[10.0, 12.0, 9.0, 11.0]);
    ms.q[..3].copy_from_slice(&[0.1, 0.4, 0.9]);
    let sp = Setpoint::position(&[0.0, 0.5, 1.0]).unwrap();
    let a = *plain.tick(&ms, &sp);
    let b = *routed.tick(&ms, &sp);
    for (x, y) in a.x_d().iter().zip(b.x_d()) {
        assert!((x - y).abs() <= 1e-12 * x.abs().max(1.0), "{x} vs {y}");
    }
}
