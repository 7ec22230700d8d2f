//! sinew-identify: guide-site positions from a logged motion (`sinew_identify::sites`). On
//! `hands/examples/guided_3dof.urdf`, sites moved by about 1 mm (a "true" hand written
//! through the write-back) are recovered from noisy samples of the true routing, fitted from
//! the nominal file; the undetermined coordinates are the structural ones; the write-back
//! re-parses to the fitted routing and changes no other byte; bad input gives typed errors.

use std::path::Path;

use sinew_identify::sites::{
    SiteFit, SiteFitError, SiteFitOptions, SiteLog, UnobservableKind, fit_sites, write_sites,
};
use sinew_urdf::{Finger, Hand};

/// Noise σ of the logged x, m (10 µm).
const SIGMA: f64 = 10e-6;

fn guided_text() -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../hands/examples/guided_3dof.urdf");
    std::fs::read_to_string(path).unwrap()
}

fn finger_of(text: &str) -> Finger {
    Hand::from_str(text, "guided_3dof.urdf")
        .unwrap()
        .finger("finger")
        .unwrap()
        .clone()
}

/// SplitMix64: uniform in [0, 1) and standard normal (Box–Muller).
struct Rng(u64);

impl Rng {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    fn normal(&mut self) -> f64 {
        let (a, b) = (self.uniform().max(1e-300), self.uniform());
        (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
    }
}

/// A logged motion of the `truth` hand's finger: postures uniform over the joint box,
/// tensions uniform in [3, 60] N, x = c + e(q) + f/k + N(0, σ²).
struct Log {
    q: Vec<Vec<f64>>,
    x: Vec<Vec<f64>>,
    f: Vec<Vec<f64>>,
}

fn log_of(truth: &Finger, samples: usize, offsets: &[f64], rng: &mut Rng) -> Log {
    let routing = truth.routing().unwrap();
    let n = routing.joints();
    let mut eval = sinew_core::RoutingEval::default();
    let mut e = vec![0.0; n + 1];
    let mut log = Log {
        q: Vec::new(),
        x: Vec::new(),
        f: Vec::new(),
    };
    for _ in 0..samples {
        let q: Vec<f64> = truth
            .joint_limits()
            .iter()
            .map(|[lo, hi]| lo + (hi - lo) * rng.uniform())
            .collect();
        routing.evaluate(&q, &mut eval);
        routing.excursions(&eval, &q, &mut e);
        let f: Vec<f64> = (0..=n).map(|_| 3.0 + 57.0 * rng.uniform()).collect();
        let x = (0..=n)
            .map(|k| {
                let stretch = f[k] / truth.tendons()[k].stiffness_or_default();
                offsets[k] + e[k] + stretch + SIGMA * rng.normal()
            })
            .collect();
        log.q.push(q);
        log.x.push(x);
        log.f.push(f);
    }
    log
}

fn site_log(log: &Log) -> SiteLog<'_> {
    SiteLog {
        postures: &log.q,
        excursions: &log.x,
        tensions: Some(&log.f),
    }
}

/// `options` changed by `change`.
fn with(mut options: SiteFitOptions, change: impl FnOnce(&mut SiteFitOptions)) -> SiteFitOptions {
    change(&mut options);
    options
}

fn full_options() -> SiteFitOptions {
    let mut options = SiteFitOptions::new(SIGMA);
    options.fit_offsets = true;
    options.fit_compliance = true;
    options
}

/// The file's site coordinates of every tendon.
fn file_xyz(finger: &Finger) -> Vec<Vec<[f64; 3]>> {
    finger
        .tendons()
        .iter()
        .map(|t| t.sites.iter().map(|s| s.xyz).collect())
        .collect()
}

/// The coordinates a fit held, as (tendon, site, axis).
fn held(fit: &SiteFit) -> Vec<(usize, usize, usize)> {
    fit.unobservable
        .iter()
        .map(|u| {
            (
                u.coordinate.tendon_index,
                u.coordinate.site,
                u.coordinate.axis,
            )
        })
        .collect()
}

/// The fit from the nominal file on exact nominal data with `log`'s postures and tensions
/// (the same Jacobian at the start, so the same held coordinates as a fit of `log`).
fn nominal_fit(nominal: &Finger, log: &Log, options: &SiteFitOptions) -> SiteFit {
    let routing = nominal.routing().unwrap();
    let mut eval = sinew_core::RoutingEval::default();
    let mut exact = Vec::new();
    for (q, f) in log.q.iter().zip(&log.f) {
        let mut e = vec![0.0; 4];
        routing.evaluate(q, &mut eval);
        routing.excursions(&eval, q, &mut e);
        if options.fit_compliance {
            (0..4).for_each(|k| e[k] += f[k] / 20_000.0);
        }
        exact.push(e);
    }
    let exact_log = SiteLog {
        postures: &log.q,
        excursions: &exact,
        tensions: Some(&log.f),
    };
    fit_sites(nominal, &exact_log, options).unwrap()
}

#[test]
fn the_undetermined_coordinates_are_the_structural_ones() {
    let text = guided_text();
    let nominal = finger_of(&text);
    let mut rng = Rng(1);
    let log = log_of(&nominal, 300, &[0.0; 4], &mut rng);
    // The file's sites fit exact data without an iteration.
    let no_iterations = with(SiteFitOptions::new(SIGMA), |o| o.max_iterations = 0);
    let fit = nominal_fit(&nominal, &log, &no_iterations);
    assert_eq!(fit.iterations, 0);
    let held = held(&fit);
    // Every y (along every joint axis) and every coordinate of each first site (in a segment
    // within the palm only) changes nothing.
    for (k, t) in nominal.tendons().iter().enumerate() {
        for s in 0..t.sites.len() {
            assert!(held.contains(&(k, s, 1)), "{} site {s} y", t.name);
        }
        assert!(held.contains(&(k, 0, 0)) && held.contains(&(k, 0, 2)));
    }
    for u in &fit.unobservable {
        let expect = if u.coordinate.axis == 1 || u.coordinate.site == 0 {
            UnobservableKind::NoEffect
        } else {
            UnobservableKind::Dependent
        };
        assert_eq!(u.kind, expect, "{}", u.coordinate);
    }
    // Two per segment across a joint (fdp 3, fds 2, ext_mcp 1, ext_tip 3): turning both its
    // ends about the axis, and (as the file places both ends at one distance from the axis)
    // moving one end out and the other in, which changes no length to first order.
    let dependent = fit
        .unobservable
        .iter()
        .filter(|u| u.kind == UnobservableKind::Dependent)
        .count();
    assert_eq!(dependent, 2 * 9, "{:#?}", fit.unobservable);
    assert_eq!(fit.unobservable.len(), 22 + 4 * 2 + 2 * 9);
    assert!(fit.condition.is_finite() && fit.condition >= 1.0);
    println!(
        "held {} of 66 coordinates; condition {:.1}",
        fit.unobservable.len(),
        fit.condition
    );
}

/// What a recovery run measured.
struct Recovery {
    /// Largest |fitted − true| over the coordinates free at the file's sites, m.
    worst: f64,
    /// Largest standard error among them, m.
    worst_se: f64,
    /// Largest |fitted − true| / standard error over every free coordinate.
    worst_z: f64,
    /// Coordinates freed by a later pass.
    freed: usize,
    /// Largest |fitted − true| over the free coordinates with a standard error ≤ 0.1 mm, m.
    worst_determined: f64,
    fit: SiteFit,
    offsets: [f64; 4],
}

/// Moves the coordinates a fit from `text`'s sites determines by `lo`..`hi` m each (random
/// sign), writes the true hand through the write-back, logs it (400 samples, offsets ±5 mm,
/// 20 kN/m, σ = 10 µm) and fits from the nominal file with offsets and compliances. `None`
/// when the moved sites make an invalid hand.
fn recovery(text: &str, seed: u64, lo: f64, hi: f64) -> Option<Recovery> {
    let nominal = finger_of(text);
    let mut rng = Rng(seed);
    let offsets = [0.004, -0.003, 0.005, -0.001];
    // The postures and tensions of the log, to learn which coordinates a fit holds.
    let mut log = log_of(&nominal, 400, &offsets, &mut rng);
    let held = held(&nominal_fit(&nominal, &log, &full_options()));
    let mut xyz = file_xyz(&nominal);
    for (k, sites) in xyz.iter_mut().enumerate() {
        for (s, p) in sites.iter_mut().enumerate() {
            for (a, v) in p.iter_mut().enumerate() {
                if !held.contains(&(k, s, a)) {
                    let sign = if rng.uniform() < 0.5 { -1.0 } else { 1.0 };
                    *v += sign * (lo + (hi - lo) * rng.uniform());
                }
            }
        }
    }
    let true_text = write_sites(text, &nominal, &xyz).unwrap();
    let truth = Hand::from_str(&true_text, "true.urdf")
        .ok()?
        .finger("finger")?
        .clone();
    // The true hand's x at the same postures and tensions.
    let routing = truth.routing().unwrap();
    let mut eval = sinew_core::RoutingEval::default();
    for (s, q) in log.q.iter().enumerate() {
        let mut e = vec![0.0; 4];
        routing.evaluate(q, &mut eval);
        routing.excursions(&eval, q, &mut e);
        for k in 0..4 {
            log.x[s][k] = offsets[k] + e[k] + log.f[s][k] / 20_000.0 + SIGMA * rng.normal();
        }
    }
    let fit = fit_sites(&nominal, &site_log(&log), &full_options()).unwrap();
    // At most the coordinates held at the file's sites (a later pass may free some).
    let held_now = self::held(&fit);
    assert!(held_now.iter().all(|h| held.contains(h)), "{held_now:?}");
    let mut out = Recovery {
        worst: 0.0,
        worst_se: 0.0,
        worst_z: 0.0,
        freed: 0,
        worst_determined: 0.0,
        fit: fit.clone(),
        offsets,
    };
    for site in &fit.sites {
        let truth = xyz[site.tendon_index][site.site];
        for a in 0..3 {
            let err = (site.fitted[a] - truth[a]).abs();
            match site.std_error[a] {
                Some(se) => {
                    assert!(se > 0.0, "{site:?}");
                    out.worst_z = out.worst_z.max(err / se);
                    if se <= 0.1e-3 {
                        out.worst_determined = out.worst_determined.max(err);
                    }
                    if held.contains(&(site.tendon_index, site.site, a)) {
                        out.freed += 1;
                    } else {
                        out.worst = out.worst.max(err);
                        out.worst_se = out.worst_se.max(se);
                    }
                }
                None => assert_eq!(site.fitted[a], site.file[a]),
            }
        }
    }
    Some(out)
}

/// The observable coordinates moved by 0.5-1 mm each (random sign); the offsets, ±5 mm; the
/// stiffness, the file's 20 kN/m. Fitted jointly from the nominal file: recovered within
/// 0.3 mm, errors within a few standard errors, residuals at the noise.
#[test]
fn perturbed_sites_are_recovered_within_0_3_mm() {
    let text = guided_text();
    let run = recovery(&text, 2, 0.5e-3, 1e-3).unwrap();
    let fit = &run.fit;
    assert!(run.worst < 0.3e-3, "worst site error {} m", run.worst);
    assert!(
        run.worst_z < 5.0,
        "worst |error| / standard error {}",
        run.worst_z
    );
    assert!(
        (0.85..1.15).contains(&fit.reduced_chi_square),
        "{}",
        fit.reduced_chi_square
    );
    for t in &fit.tendons {
        assert!(
            (0.8 * SIGMA..1.2 * SIGMA).contains(&t.residual_rms),
            "{}: {}",
            t.tendon,
            t.residual_rms
        );
        let c = t.offset.unwrap();
        let w = t.compliance.unwrap();
        let k = t.tendon_index;
        assert!(
            (c.value - run.offsets[k]).abs() < 5.0 * c.std_error,
            "{c:?}"
        );
        assert!(
            (w.value - 1.0 / 20_000.0).abs() < 5.0 * w.std_error,
            "{w:?}"
        );
    }
    println!(
        "worst site error {:.1} µm (largest standard error {:.1} µm; worst {:.2} standard \
         errors over all {} free, {} freed by a later pass), {} iterations, condition {:.1}, \
         residual RMS {:?} µm",
        run.worst * 1e6,
        run.worst_se * 1e6,
        run.worst_z,
        66 - fit.unobservable.len(),
        run.freed,
        fit.iterations,
        fit.condition,
        fit.tendons
            .iter()
            .map(|t| (t.residual_rms * 1e7).round() / 10.0)
            .collect::<Vec<_>>()
    );
    // The fit did something: the nominal sites miss by far more than the noise.
    let nominal = finger_of(&text);
    let mut rng = Rng(2);
    let log = log_of(
        &finger_of(&write_sites(&text, &nominal, fit.link_xyz()).unwrap()),
        200,
        &[0.0; 4],
        &mut rng,
    );
    let start = fit_sites(
        &nominal,
        &site_log(&log),
        &with(full_options(), |o| o.max_iterations = 0),
    );
    assert!(matches!(start, Err(SiteFitError::NoConvergence { rms, .. }) if rms > 10.0));
}

/// A site on a link fixed to the proximal phalanx by a turned and shifted joint: its
/// coordinates are fitted and written in that link's frame.
#[test]
fn a_site_on_a_fixed_link_is_fitted_in_its_own_frame() {
    let base = guided_text();
    let text = base
        .replacen(
            "  <sinew:finger",
            "  <link name=\"eyelet\"/>\n  <joint name=\"eyelet_fix\" type=\"fixed\"><parent \
             link=\"proximal\"/><child link=\"eyelet\"/><origin xyz=\"0.002 0.001 0.03\" \
             rpy=\"-0.4 0.3 0.5\"/></joint>\n  <sinew:finger",
            1,
        )
        .replacen(
            "<sinew:site link=\"proximal\" xyz=\"0.009 0 0.039\"/>",
            "<sinew:site link=\"eyelet\" xyz=\"0.006 -0.001 0.008\"/>",
            1,
        );
    let finger = finger_of(&text);
    let site = &finger.tendons()[1].sites[3];
    assert_eq!(site.link, "eyelet");
    assert!(site.frame_transform.rotation[0][1].abs() > 0.1);
    let run = recovery(&text, 8, 0.3e-3, 0.8e-3).unwrap();
    // The turned eyelet makes some coordinates only weakly determined (standard errors up
    // to a millimetre): those within their standard errors, the well-determined within 0.3 mm.
    assert!(run.worst_determined < 0.3e-3, "{}", run.worst_determined);
    assert!(run.worst_z < 5.0, "{}", run.worst_z);
    println!(
        "fixed link: worst error {:.1} µm of the well-determined, {:.1} µm of the file-determined \
         (largest standard error {:.1} µm), worst {:.2} standard errors",
        run.worst_determined * 1e6,
        run.worst * 1e6,
        run.worst_se * 1e6,
        run.worst_z
    );
    assert!(
        run.fit.reduced_chi_square < 1.15,
        "{}",
        run.fit.reduced_chi_square
    );
    let written = write_sites(&text, &finger, run.fit.link_xyz()).unwrap();
    assert_eq!(finger_of(&written).routing().unwrap(), run.fit.routing());
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(crate::support::cases(6)))]

    /// Any seed and size of perturbation up to 1 mm: every observable coordinate within 5
    /// standard errors, the well-determined ones (standard error ≤ 0.1 mm) within 0.3 mm. (A
    /// weakly determined coordinate may be off by more: seed 819028 has one 0.32 mm off with
    /// a standard error of 0.17 mm, 2.4 standard errors; it is kept in the regressions file.)
    #[test]
    fn random_perturbations_are_recovered(seed in 10u64..1_000_000, size in 0.1e-3..1e-3f64) {
        let run = recovery(&guided_text(), seed, 0.0, size);
        proptest::prop_assume!(run.is_some());
        let run = run.unwrap();
        proptest::prop_assert!(run.worst_determined < 0.3e-3, "{}", run.worst_determined);
        proptest::prop_assert!(run.worst_z < 5.0, "{}", run.worst_z);
    }
}

/// Every coordinate moved, the undetermined ones too: the fit still explains the data (the
/// held coordinates are truly not needed), and predicts the true excursions at new postures.
#[test]
fn every_coordinate_perturbed_still_predicts_the_true_excursions() {
    let text = guided_text();
    let nominal = finger_of(&text);
    let mut rng = Rng(3);
    let mut xyz = file_xyz(&nominal);
    for p in xyz.iter_mut().flatten() {
        for v in p.iter_mut() {
            *v += 1e-3 * (2.0 * rng.uniform() - 1.0);
        }
    }
    let truth = finger_of(&write_sites(&text, &nominal, &xyz).unwrap());
    let log = log_of(&truth, 400, &[0.0; 4], &mut rng);
    let fit = fit_sites(&nominal, &site_log(&log), &full_options()).unwrap();
    let fresh = log_of(&truth, 200, &[0.0; 4], &mut rng);
    let (mut eval_t, mut eval_f) = Default::default();
    let (mut et, mut ef) = (vec![0.0; 4], vec![0.0; 4]);
    let mut worst: f64 = 0.0;
    for q in &fresh.q {
        truth.routing().unwrap().evaluate(q, &mut eval_t);
        truth.routing().unwrap().excursions(&eval_t, q, &mut et);
        fit.routing().evaluate(q, &mut eval_f);
        fit.routing().excursions(&eval_f, q, &mut ef);
        for k in 0..4 {
            // The fitted offset takes up the difference of e at q = 0.
            let c = fit.tendons[k].offset.unwrap().value;
            worst = worst.max((et[k] - ef[k] - c).abs());
        }
    }
    // The nominal routing's own error, for scale.
    let mut worst_nominal: f64 = 0.0;
    for q in &fresh.q {
        nominal.routing().unwrap().evaluate(q, &mut eval_f);
        nominal.routing().unwrap().excursions(&eval_f, q, &mut ef);
        truth.routing().unwrap().evaluate(q, &mut eval_t);
        truth.routing().unwrap().excursions(&eval_t, q, &mut et);
        for k in 0..4 {
            worst_nominal = worst_nominal.max((et[k] - ef[k]).abs());
        }
    }
    println!(
        "excursion error at new postures: fitted {:.1} µm, nominal {:.1} µm; chi2/dof {:.3}",
        worst * 1e6,
        worst_nominal * 1e6,
        fit.reduced_chi_square
    );
    assert!(worst < 10e-6, "{worst}");
    assert!(worst_nominal > 30.0 * worst, "{worst_nominal}");
    assert!(fit.reduced_chi_square < 1.3, "{}", fit.reduced_chi_square);
}

#[test]
fn the_write_back_reparses_to_the_fitted_routing_and_keeps_every_other_byte() {
    let text = guided_text();
    let nominal = finger_of(&text);
    // The file's own coordinates write the file unchanged.
    assert_eq!(
        write_sites(&text, &nominal, &file_xyz(&nominal)).unwrap(),
        text
    );
    let mut rng = Rng(4);
    let mut xyz = file_xyz(&nominal);
    for p in xyz.iter_mut().flatten() {
        p[0] += 0.5e-3 * (2.0 * rng.uniform() - 1.0);
        p[2] += 0.5e-3 * (2.0 * rng.uniform() - 1.0);
    }
    let truth = finger_of(&write_sites(&text, &nominal, &xyz).unwrap());
    let log = log_of(&truth, 300, &[0.0; 4], &mut rng);
    let mut options = SiteFitOptions::new(SIGMA);
    options.fit_compliance = true;
    let fit = fit_sites(&nominal, &site_log(&log), &options).unwrap();
    let written = write_sites(&text, &nominal, fit.link_xyz()).unwrap();
    let reparsed = finger_of(&written);
    assert_eq!(reparsed.routing().unwrap(), fit.routing());
    assert_ne!(fit.routing(), nominal.routing().unwrap());
    // Outside the xyz values, the texts are the same byte for byte.
    let spans = |f: &Finger| -> Vec<std::ops::Range<usize>> {
        f.tendons()
            .iter()
            .flat_map(|t| t.sites.iter().map(|s| s.xyz_span.clone()))
            .collect()
    };
    let (old, new) = (spans(&nominal), spans(&reparsed));
    let (mut a, mut b) = (0, 0);
    let mut changed = 0;
    for (o, n) in old.iter().zip(&new) {
        assert_eq!(text[a..o.start], written[b..n.start]);
        changed += usize::from(text[o.clone()] != written[n.clone()]);
        (a, b) = (o.end, n.end);
    }
    assert_eq!(text[a..], written[b..]);
    // Every site with a fitted coordinate (the others are held at the file's values).
    let fitted = fit.sites.iter().filter(|s| s.fitted != s.file).count();
    assert!(fitted >= 9, "{fitted} sites fitted");
    assert_eq!(changed, fitted);
}

#[test]
fn bad_input_gives_typed_errors() {
    let text = guided_text();
    let finger = finger_of(&text);
    let mut rng = Rng(5);
    let log = log_of(&finger, 50, &[0.0; 4], &mut rng);
    let options = full_options();
    let fit = |log: &Log, options: &SiteFitOptions| fit_sites(&finger, &site_log(log), options);

    // A finger with constant arms.
    let planar = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../hands/examples/planar_2dof.urdf"),
    )
    .unwrap();
    let hand = Hand::from_str(&planar, "planar_2dof.urdf").unwrap();
    let plain = hand.finger("finger").unwrap();
    let err = fit_sites(plain, &site_log(&log), &options).unwrap_err();
    assert_eq!(
        err,
        SiteFitError::NoSites {
            finger: "finger".into()
        }
    );

    let mut short = Log {
        q: log.q.clone(),
        x: log.x.clone(),
        f: log.f.clone(),
    };
    short.q[7].pop();
    assert!(matches!(
        fit(&short, &options),
        Err(SiteFitError::WrongLength {
            what: "postures",
            row: Some(7),
            len: 2,
            expected: 3
        })
    ));
    let mut fewer = Log {
        q: log.q.clone(),
        x: log.x.clone(),
        f: log.f.clone(),
    };
    fewer.x.pop();
    assert!(matches!(
        fit(&fewer, &options),
        Err(SiteFitError::WrongLength {
            what: "excursions",
            row: None,
            len: 49,
            expected: 50
        })
    ));
    let mut nan = Log {
        q: log.q.clone(),
        x: log.x.clone(),
        f: log.f.clone(),
    };
    nan.f[3][2] = f64::NAN;
    assert!(matches!(
        fit(&nan, &options),
        Err(SiteFitError::NonFinite {
            what: "tensions",
            row: 3,
            column: 2,
            ..
        })
    ));
    let no_tensions = SiteLog {
        postures: &log.q,
        excursions: &log.x,
        tensions: None,
    };
    assert_eq!(
        fit_sites(&finger, &no_tensions, &options).unwrap_err(),
        SiteFitError::MissingTensions
    );
    for sigma in [0.0, -1.0, f64::NAN] {
        assert!(matches!(
            fit(&log, &with(options, |o| o.sigma = sigma)),
            Err(SiteFitError::BadOption { name: "sigma", .. })
        ));
    }
    // 5 samples × 4 tendons = 20 residuals for 66 site coordinates and 8 tendon numbers.
    let few = Log {
        q: log.q[..5].to_vec(),
        x: log.x[..5].to_vec(),
        f: log.f[..5].to_vec(),
    };
    assert!(matches!(
        fit(&few, &options),
        Err(SiteFitError::TooFewSamples {
            samples: 5,
            residuals: 20,
            parameters: 74
        })
    ));
    let none = Log {
        q: Vec::new(),
        x: Vec::new(),
        f: Vec::new(),
    };
    assert!(matches!(
        fit(&none, &options),
        Err(SiteFitError::TooFewSamples { samples: 0, .. })
    ));
    // A constant tension cannot be told from the offset.
    let mut constant = Log {
        q: log.q.clone(),
        x: log.x.clone(),
        f: log.f.clone(),
    };
    constant.f.iter_mut().for_each(|f| f[1] = 10.0);
    assert_eq!(
        fit(&constant, &options).unwrap_err(),
        SiteFitError::Undetermined {
            parameter: "compliance",
            tendon: "fds".into()
        }
    );
    // Moved sites need more than one iteration.
    let mut xyz = file_xyz(&finger);
    xyz[0][3][0] += 1e-3;
    let truth = finger_of(&write_sites(&text, &finger, &xyz).unwrap());
    let moved = log_of(&truth, 50, &[0.0; 4], &mut rng);
    assert!(matches!(
        fit(&moved, &with(options, |o| o.max_iterations = 1)),
        Err(SiteFitError::NoConvergence { iterations: 1, .. })
    ));

    // The write-back: wrong shapes, a non-finite coordinate, another text.
    let mut xyz = file_xyz(&finger);
    xyz[2].pop();
    assert!(matches!(
        write_sites(&text, &finger, &xyz),
        Err(SiteFitError::WrongLength {
            what: "sites",
            row: Some(2),
            len: 2,
            expected: 3
        })
    ));
    let mut xyz = file_xyz(&finger);
    xyz[1][4][2] = f64::INFINITY;
    assert!(matches!(
        write_sites(&text, &finger, &xyz),
        Err(SiteFitError::NonFinite {
            what: "sites",
            row: 1,
            column: 14,
            ..
        })
    ));
    let other = text.replacen("0.005 0 -0.015", "0.005 0 -0.016", 1);
    let err = write_sites(&other, &finger, &file_xyz(&finger)).unwrap_err();
    assert!(
        matches!(&err, SiteFitError::TextMismatch { tendon, site: 0, .. } if tendon == "fdp"),
        "{err}"
    );
    assert!(err.to_string().starts_with("guided_3dof.urdf:"), "{err}");
    assert!(write_sites(&text[..100], &finger, &file_xyz(&finger)).is_err());
}

/// Closed-loop data: the true hand (every coordinate moved up to 0.7 mm) simulated by
/// sinew-sim's FingerSim, its drives commanded to the nominal file's excursions of a slow
/// three-frequency motion plus a 30 N pre-stretch; the log is the simulated posture, the
/// actuator positions (plus 10 µm noise) and the finger-side tensions. Fitted from the
/// nominal file with offsets and compliances, the routing predicts the true excursions
/// where the motion went.
#[test]
fn closed_loop_simulator_data_fit() {
    use sinew_sim::{FingerSim, HandModel, PlantOptions};
    let text = guided_text();
    let nominal = finger_of(&text);
    let mut rng = Rng(6);
    let mut xyz = file_xyz(&nominal);
    for p in xyz.iter_mut().flatten() {
        for v in p.iter_mut() {
            *v += 0.7e-3 * (2.0 * rng.uniform() - 1.0);
        }
    }
    let true_text = write_sites(&text, &nominal, &xyz).unwrap();
    let hand = Hand::from_str(&true_text, "true.urdf").unwrap();
    let truth = hand.finger("finger").unwrap().clone();
    let plant = HandModel::from_hand(&hand, &PlantOptions::default()).unwrap();
    let dt = plant.dt();
    let limits = nominal.joint_limits().to_vec();
    let target = |t: f64| -> Vec<f64> {
        let freq = [0.31, 0.47, 0.73];
        (0..3)
            .map(|i| {
                let [lo, hi] = limits[i];
                let mid = 0.5 * (lo + hi);
                mid + 0.4 * (hi - lo) * (std::f64::consts::TAU * freq[i] * t + i as f64).sin()
            })
            .collect()
    };
    let pre = 30.0 / 20_000.0;
    let command = |q: &[f64]| -> Vec<f64> {
        let routing = nominal.routing().unwrap();
        let mut eval = sinew_core::RoutingEval::default();
        let mut e = vec![0.0; 4];
        routing.evaluate(q, &mut eval);
        routing.excursions(&eval, q, &mut e);
        e.iter().map(|e| e + pre).collect()
    };
    let q0 = target(0.0);
    let mut sim = FingerSim::new(plant.fingers()[0].clone(), &q0, 30.0).unwrap();
    let mut log = Log {
        q: Vec::new(),
        x: Vec::new(),
        f: Vec::new(),
    };
    let (duration, every) = (12.0, 0.02);
    let steps = (duration / dt).round() as usize;
    let stride = ((every / dt).round() as usize).max(1);
    for s in 0..steps {
        let t = s as f64 * dt;
        sim.step(dt, &command(&target(t))).unwrap();
        // After a settling second, every stride-th step with all tendons taut.
        let out = sim.outputs();
        if t > 1.0 && s % stride == 0 && out.tension_finger[..4].iter().all(|&f| f > 1.0) {
            let state = sim.state();
            log.q.push(state.q[..3].to_vec());
            log.x
                .push((0..4).map(|k| state.x[k] + SIGMA * rng.normal()).collect());
            log.f.push(out.tension_finger[..4].to_vec());
        }
    }
    assert!(log.q.len() > 400, "{} samples", log.q.len());
    let fit = fit_sites(&nominal, &site_log(&log), &full_options()).unwrap();
    // New postures in the part of the joint box the motion covered (mid ± 0.4 range).
    let fresh: Vec<Vec<f64>> = (0..200)
        .map(|_| {
            limits
                .iter()
                .map(|[lo, hi]| 0.5 * (lo + hi) + 0.4 * (hi - lo) * (2.0 * rng.uniform() - 1.0))
                .collect()
        })
        .collect();
    let (mut eval_t, mut eval_f) = Default::default();
    let (mut et, mut ef) = (vec![0.0; 4], vec![0.0; 4]);
    let (mut worst, mut worst_nominal): (f64, f64) = (0.0, 0.0);
    for q in &fresh {
        truth.routing().unwrap().evaluate(q, &mut eval_t);
        truth.routing().unwrap().excursions(&eval_t, q, &mut et);
        fit.routing().evaluate(q, &mut eval_f);
        fit.routing().excursions(&eval_f, q, &mut ef);
        let mut en = vec![0.0; 4];
        nominal.routing().unwrap().evaluate(q, &mut eval_f);
        nominal.routing().unwrap().excursions(&eval_f, q, &mut en);
        for k in 0..4 {
            let c = fit.tendons[k].offset.unwrap().value;
            worst = worst.max((et[k] - ef[k] - c).abs());
            worst_nominal = worst_nominal.max((et[k] - en[k]).abs());
        }
    }
    println!(
        "closed loop: {} samples, chi2/dof {:.3}, residual RMS {:?} µm, compliance {:?} m/N, \
         excursion error over the covered box: fitted {:.1} µm, nominal {:.1} µm",
        log.q.len(),
        fit.reduced_chi_square,
        fit.tendons
            .iter()
            .map(|t| (t.residual_rms * 1e7).round() / 10.0)
            .collect::<Vec<_>>(),
        fit.tendons
            .iter()
            .map(|t| t.compliance.unwrap().value)
            .collect::<Vec<_>>(),
        worst * 1e6,
        worst_nominal * 1e6
    );
    assert!(fit.reduced_chi_square < 1.5, "{}", fit.reduced_chi_square);
    for t in &fit.tendons {
        let w = t.compliance.unwrap();
        assert!(
            (w.value * 20_000.0 - 1.0).abs() < 0.05,
            "{}: {w:?}",
            t.tendon
        );
    }
    assert!(worst < 0.1 * worst_nominal, "{worst} vs {worst_nominal}");
}
