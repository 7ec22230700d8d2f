//! The `sinew` CLI (through its library entry point `sinew_cli::run`, plus the real binary
//! when it has been built): check, distribute and sweep, units, JSON shapes, one-line errors,
//! and the sweep against an independent loop over the same grid.

use std::path::PathBuf;

use serde_json::Value;
use sinew_cli::sweep::{Grid, Tally, sweep_rows};
use sinew_core::units::{inch_lbf_to_newton_metres, lbf_to_newtons, newtons_to_lbf};
use sinew_core::{Distribution, Method, TensionBounds, TensionDistributor};
use sinew_urdf::Hand;

use crate::alloc_counter;
use crate::support::{CliRun as Output, sinew};
use crate::urdf_hands::{hand_files, hands_dir};

/// Element-wise equality up to JSON's last-digit rounding.
fn assert_close(got: &[f64], want: &[f64]) {
    assert_eq!(got.len(), want.len());
    for (g, w) in got.iter().zip(want) {
        assert!(
            (g - w).abs() <= 1e-12 * w.abs().max(1e-3),
            "{got:?} vs {want:?}"
        );
    }
}

fn json(o: &Output) -> Value {
    assert_eq!(o.code, 0, "stderr: {}", o.stderr);
    serde_json::from_str(&o.stdout).unwrap_or_else(|e| panic!("{e}: {}", o.stdout))
}

fn r2() -> String {
    hands_dir()
        .join("robonaut2/hand.urdf")
        .display()
        .to_string()
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn check_accepts_every_hand_and_reports_the_model() {
    for path in hand_files() {
        let p = path.display().to_string();
        let text = sinew(&["check", &p]);
        assert_eq!(text.code, 0, "{p}: {}", text.stderr);
        assert!(text.stdout.contains("is valid"));
        let v = json(&sinew(&["check", &p, "--json"]));
        let hand = Hand::from_file(&path).unwrap();
        assert_eq!(v["hand"], hand.name());
        let fingers = v["fingers"].as_array().unwrap();
        assert_eq!(fingers.len(), hand.fingers().len());
        for (fv, f) in fingers.iter().zip(hand.fingers()) {
            assert_eq!(fv["name"], f.name());
            assert_eq!(fv["joints"].as_array().unwrap().len(), f.joints().len());
            assert_eq!(fv["tendons"].as_array().unwrap().len(), f.tendons().len());
            let r = fv["R"].as_array().unwrap();
            for (i, row) in r.iter().enumerate() {
                assert_close(&floats(row), f.map().radii(i));
            }
            let a_mat = fv["A"].as_array().unwrap();
            assert_eq!(a_mat.len(), f.tendons().len());
            for (k, row) in a_mat.iter().enumerate() {
                assert_close(&floats(row), f.map().a_row(k));
            }
            assert_close(&floats(&fv["a"]), f.map().a());
            assert_close(&floats(&fv["W"]), f.map().internal_row());
            assert_eq!(fv["balanced"], f.map().is_balanced());
            assert_close(
                &[fv["f_min"].as_f64().unwrap(), fv["f_max"].as_f64().unwrap()],
                &[f.bounds().f_min(), f.bounds().f_max()],
            );
            let req = fv["f_max_required"].as_f64().unwrap();
            assert!((req - f.map().required_f_max(f.bounds().f_min())).abs() < 1e-12);
            assert!(fv["condition_number"].as_f64().unwrap() >= 1.0);
            assert_eq!(
                fv["tension_gauge"].as_str(),
                f.tension_gauge().map(|g| g.name())
            );
        }
        // The text names the gauge side of every finger.
        assert_eq!(
            text.stdout.matches("  tension gauges: ").count(),
            hand.fingers().len()
        );
    }
}

#[test]
fn check_in_imperial_gives_eq_12_in_inches() {
    let v = json(&sinew(&["check", &r2(), "--json", "--units", "imperial"]));
    let index = &v["fingers"][0];
    let r = index["R"].as_array().unwrap();
    let expected = sinew_core::fixtures::R2_INDEX_RADII_INCHES;
    for (row, exp) in r.iter().zip(expected) {
        for (x, e) in floats(row).iter().zip(exp) {
            assert!((x - e).abs() < 1e-12);
        }
    }
    assert!((index["f_min"].as_f64().unwrap() - 2.0).abs() < 1e-6);
    assert!((index["f_max"].as_f64().unwrap() - 40.0).abs() < 1e-6);
    assert_eq!(index["tension_gauge"], "finger");
    // Eq. 9 for the R2 index finger with f_min = 2 lbf (the paper says "f_max ≥ 4").
    let req = index["f_max_required"].as_f64().unwrap();
    assert!((3.0..4.0).contains(&req), "{req}");
}

#[test]
fn check_reports_located_errors_on_stderr() {
    let dir = std::env::temp_dir().join(format!("sinew-cli-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.urdf");
    let text = std::fs::read_to_string(hands_dir().join("examples/planar_2dof.urdf"))
        .unwrap()
        .replace("radius=\"-0.012\"", "radius=\"twelve\"")
        .replace("min=\"5.0\"", "min=\"-5\"");
    std::fs::write(&path, &text).unwrap();
    let p = path.display().to_string();
    let o = sinew(&["check", &p]);
    assert_eq!(o.code, 1);
    assert!(o.stdout.is_empty());
    let lines: Vec<&str> = o.stderr.lines().collect();
    assert_eq!(lines.len(), 2, "{}", o.stderr);
    let twelve = text.lines().position(|l| l.contains("twelve")).unwrap() + 1;
    assert!(
        lines
            .iter()
            .any(|l| l.starts_with(&format!("{p}:{twelve}:")))
    );
    assert!(lines.iter().all(|l| l.contains(": error: ")));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn distribute_reproduces_the_torques_within_bounds() {
    let hand = Hand::from_file(r2()).unwrap();
    let finger = hand.finger("index").unwrap();
    let torques = [[0.1, -0.2, 0.05], [2.0, 3.0, -1.5], [0.0, 0.0, 0.0]];
    for tau in torques {
        for method in ["exact", "paper"] {
            let arg = format!("{},{},{}", tau[0], tau[1], tau[2]);
            let v = json(&sinew(&[
                "distribute",
                &r2(),
                "--finger",
                "index",
                "--torque",
                &arg,
                "--method",
                method,
                "--json",
            ]));
            let f = floats(&v["tensions"]);
            let alpha = v["alpha"].as_f64().unwrap();
            assert_eq!(v["method"], method);
            assert_eq!(v["scaled"], alpha < 1.0);
            // R f = α τ, by direct arithmetic.
            for (i, t) in tau.iter().enumerate() {
                let rf: f64 = finger
                    .map()
                    .radii(i)
                    .iter()
                    .zip(&f)
                    .map(|(r, f)| r * f)
                    .sum();
                assert!(
                    (rf - alpha * t).abs() < 1e-9,
                    "joint {i}: {rf} vs {}",
                    alpha * t
                );
            }
            let b = finger.bounds();
            if method == "exact" {
                assert!(f.iter().all(|&x| b.contains(x, 1e-9 * b.f_max())), "{f:?}");
            }
        }
    }
}

#[test]
fn distribute_in_imperial_is_the_si_result_converted() {
    let si = json(&sinew(&[
        "distribute",
        &r2(),
        "--finger",
        "index",
        "--json",
        "--f-min",
        &lbf_to_newtons(2.0).to_string(),
        "--f-max",
        &lbf_to_newtons(40.0).to_string(),
        "--torque",
        &format!(
            "{},{},{}",
            inch_lbf_to_newton_metres(10.0),
            inch_lbf_to_newton_metres(-20.0),
            inch_lbf_to_newton_metres(5.0)
        ),
    ]));
    let imp = json(&sinew(&[
        "distribute",
        &r2(),
        "--finger",
        "index",
        "--json",
        "--units",
        "imperial",
        "--f-min",
        "2",
        "--f-max",
        "40",
        "--torque=10,-20,5",
    ]));
    for (s, i) in floats(&si["tensions"]).iter().zip(floats(&imp["tensions"])) {
        assert!((newtons_to_lbf(*s) - i).abs() < 1e-9);
    }
    assert!((si["alpha"].as_f64().unwrap() - imp["alpha"].as_f64().unwrap()).abs() < 1e-12);
}

#[test]
fn bad_input_gives_one_line_and_a_non_zero_exit() {
    let h = r2();
    let missing = hands_dir().join("missing.urdf").display().to_string();
    // `cmd HAND --finger index` followed by `extra`.
    let on_index = |cmd: &str, extra: &[&str]| -> Vec<String> {
        [cmd, h.as_str(), "--finger", "index"]
            .iter()
            .chain(extra)
            .map(|a| a.to_string())
            .collect()
    };
    let torque = |extra: &[&str]| {
        let mut args = on_index("distribute", &["--torque", "1,2,3"]);
        args.extend(extra.iter().map(|a| a.to_string()));
        args
    };
    let sweep = |range: &str, points: &str, extra: &[&str]| {
        let range = format!("--torque-range={range}");
        let mut args = on_index("sweep", &[&range, "--points", points]);
        args.extend(extra.iter().map(|a| a.to_string()));
        args
    };
    let plain = |args: &[&str]| -> Vec<String> { args.iter().map(|a| a.to_string()).collect() };
    let cases: Vec<Vec<String>> = vec![
        plain(&["distribute", &h, "--finger", "pinky", "--torque", "1,2,3"]),
        on_index("distribute", &["--torque", "1,2"]),
        on_index("distribute", &["--torque", "1,x,2"]),
        on_index("distribute", &["--torque", "1,nan,2"]),
        torque(&["--f-min", "10", "--f-max", "12"]),
        torque(&["--f-min", "-1"]),
        torque(&["--method", "lp"]),
        sweep("1", "3", &[]),
        sweep("2,1", "3", &[]),
        sweep("1,2", "1", &[]),
        sweep("1,2", "many", &[]),
        sweep("1,2", "100000", &[]),
        sweep("1,2", "3", &["--tolerance", "nan"]),
        // Issue "Hardening": negative numbers reach the check that names them, a range whose
        // width overflows and a K that cannot be allocated are refused up front.
        sweep("1,2", "3", &["--tolerance", "-1"]),
        sweep("1,2", "-1", &[]),
        sweep("-1e308,1e308", "5", &[]),
        sweep("1,2", "4294967295", &[]),
        plain(&["check", &missing]),
        plain(&["check", &h, "--units", "cubits"]),
        plain(&["frobnicate"]),
    ];
    for case in cases {
        let args: Vec<&str> = case.iter().map(String::as_str).collect();
        let o = sinew(&args);
        assert_ne!(o.code, 0, "{args:?}");
        assert!(o.stdout.is_empty(), "{args:?}: {}", o.stdout);
        assert_eq!(o.stderr.lines().count(), 1, "{args:?}: {}", o.stderr);
        assert!(o.stderr.contains("error"), "{args:?}: {}", o.stderr);
    }
    // The argument is named, not reported as an unexpected argument.
    let o = sinew(
        &sweep("1,2", "3", &["--tolerance", "-1"])
            .iter()
            .map(String::as_str)
            .collect::<Vec<_>>(),
    );
    assert!(o.stderr.contains("--tolerance"), "{}", o.stderr);
    // The eq. 9 message gives the required value in the units of the input.
    let o = sinew(&[
        "distribute",
        &h,
        "--finger",
        "index",
        "--torque",
        "1,2,3",
        "--units",
        "imperial",
        "--f-min",
        "2",
        "--f-max",
        "3",
    ]);
    assert!(o.stderr.contains("at least 3.75 lbf"), "{}", o.stderr);
}

/// Tally of the same grid by a plain triple loop calling the allocating API.
fn independent_tally(dist: &TensionDistributor, values: &[f64], tol: f64) -> Tally {
    let b = dist.bounds();
    let mut t = Tally::default();
    for &t2 in values {
        for &t1 in values {
            for &t0 in values {
                let d = dist.distribute(&[t0, t1, t2]).unwrap();
                let f = d.tensions();
                let hi = f.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
                let lo = f.iter().cloned().fold(f64::INFINITY, f64::min);
                t.points += 1;
                t.max_tension = t.max_tension.max(hi);
                t.min_tension = t.min_tension.min(lo);
                if hi > b.f_max() + tol || lo < b.f_min() - tol {
                    t.out_of_bounds += 1;
                }
                if d.alpha < 1.0 {
                    t.scaled += 1;
                }
            }
        }
    }
    t
}

#[test]
fn sweep_matches_an_independent_loop() {
    let k = 16u32; // 10 in·lbf steps over [-50, 100]
    let hand = Hand::from_file(r2()).unwrap();
    let map = hand.finger("index").unwrap().map();
    let bounds = TensionBounds::new(lbf_to_newtons(2.0), lbf_to_newtons(40.0)).unwrap();
    let values: Vec<f64> = (0..k)
        .map(|i| inch_lbf_to_newton_metres(-50.0 + 150.0 * f64::from(i) / f64::from(k - 1)))
        .collect();
    let methods = [
        ("paper_first", Method::Paper { iterations: 0 }),
        ("paper_capped", Method::PAPER),
        ("exact", Method::Exact),
    ];
    // Default tolerance (1e-9 · f_max), and an explicit 0.1 lbf.
    for tolerance in [None, Some(0.1)] {
        let points = k.to_string();
        let tol_arg = tolerance.map(|t: f64| t.to_string());
        let hand_path = r2();
        let mut args = vec![
            "sweep",
            &hand_path,
            "--finger",
            "index",
            "--units",
            "imperial",
            "--f-min",
            "2",
            "--f-max",
            "40",
            "--torque-range=-50,100",
            "--points",
            &points,
            "--json",
        ];
        if let Some(t) = &tol_arg {
            args.extend(["--tolerance", t]);
        }
        let v = json(&sinew(&args));
        assert_eq!(v["points"], u64::from(k).pow(3));
        let tol = tolerance.map_or(1e-9 * bounds.f_max(), lbf_to_newtons);
        for (name, method) in methods {
            let dist = TensionDistributor::new(map, bounds, method).unwrap();
            let t = independent_tally(&dist, &values, tol);
            let s = &v["methods"][name];
            let p = t.points as f64;
            let close = |key: &str, x: f64| {
                let got = s[key].as_f64().unwrap();
                assert!(
                    (got - x).abs() <= 1e-9 * x.abs().max(1.0),
                    "{name}.{key}: {got} vs {x}"
                );
            };
            close("max_tension", newtons_to_lbf(t.max_tension));
            close("min_tension", newtons_to_lbf(t.min_tension));
            close("out_of_bounds_fraction", t.out_of_bounds as f64 / p);
            close("scaled_fraction", t.scaled as f64 / p);
            assert_eq!(s["out_of_bounds"], t.out_of_bounds);
            assert!(s["elapsed_s"].as_f64().unwrap() >= 0.0);
            assert!(s["points_per_second"].as_f64().unwrap() > 0.0);
        }
        // The exact method never leaves the bounds; the paper's first solution does, on this
        // unbalanced finger with f_min > 0 (Sec. II-C).
        assert_eq!(v["methods"]["exact"]["out_of_bounds_fraction"], 0.0);
        if tolerance.is_none() {
            assert!(
                v["methods"]["paper_first"]["out_of_bounds_fraction"]
                    .as_f64()
                    .unwrap()
                    > 0.0
            );
        }
    }
}

#[test]
fn exact_sweep_points_are_in_bounds_by_direct_arithmetic() {
    // Every point of a small grid, recomputed here: R f = α τ and f within the bounds.
    let hand = Hand::from_file(hands_dir().join("examples/thumb_4dof.urdf")).unwrap();
    let finger = hand.finger("thumb").unwrap();
    let map = finger.map();
    let dist = TensionDistributor::new(map, finger.bounds(), Method::Exact).unwrap();
    let grid = Grid::new(-1.5, 1.5, 5, 4).unwrap();
    let vals = grid.values();
    let b = finger.bounds();
    let mut n_points = 0;
    for a in vals {
        for c in vals {
            for d in vals {
                for e in vals {
                    let tau = [*a, *c, *d, *e];
                    let out = dist.distribute(&tau).unwrap();
                    let f = out.tensions();
                    for (i, t) in tau.iter().enumerate() {
                        let rf: f64 = map.radii(i).iter().zip(f).map(|(r, f)| r * f).sum();
                        assert!((rf - out.alpha * t).abs() < 1e-9);
                    }
                    assert!(
                        f.iter()
                            .all(|&x| x >= b.f_min() - 1e-9 && x <= b.f_max() + 1e-9)
                    );
                    n_points += 1;
                }
            }
        }
    }
    let mut tally = Tally::default();
    let mut buf = Distribution::zeroed(5);
    sweep_rows(
        &dist,
        &grid,
        1e-9 * dist.bounds().f_max(),
        0..grid.rows(),
        &mut tally,
        &mut buf,
    );
    assert_eq!(tally.points, n_points);
    assert_eq!(tally.out_of_bounds, 0);
    assert!(tally.max_tension <= b.f_max() + 1e-9 && tally.min_tension >= b.f_min() - 1e-9);
}

#[test]
fn the_grid_spans_the_range_and_the_sweep_loop_allocates_nothing() {
    let grid = Grid::new(-50.0, 100.0, 151, 3).unwrap();
    assert_eq!(grid.points(), 151u64.pow(3));
    assert_eq!(grid.values()[0], -50.0);
    assert_eq!(grid.values()[150], 100.0);
    assert!((grid.values()[50] - 0.0).abs() < 1e-12);
    assert!(Grid::new(0.0, 1.0, 1, 3).is_err());
    assert!(Grid::new(1.0, 0.0, 5, 3).is_err());
    assert!(Grid::new(0.0, f64::NAN, 5, 3).is_err());
    assert!(Grid::new(0.0, 1.0, 100_000, 3).is_err());

    let map = sinew_core::fixtures::r2_index();
    let bounds = TensionBounds::new(lbf_to_newtons(2.0), lbf_to_newtons(40.0)).unwrap();
    let grid = Grid::new(-5.0, 11.0, 21, 3).unwrap();
    for method in [
        Method::Exact,
        Method::PAPER,
        Method::Paper { iterations: 0 },
    ] {
        let dist = TensionDistributor::new(&map, bounds, method).unwrap();
        let mut tally = Tally::default();
        let mut buf = Distribution::zeroed(4);
        let ((), allocations) = alloc_counter::count(|| {
            sweep_rows(
                &dist,
                &grid,
                1e-9 * dist.bounds().f_max(),
                0..grid.rows(),
                &mut tally,
                &mut buf,
            );
        });
        assert_eq!(allocations, 0, "{method:?}");
        assert_eq!(tally.points, grid.points());
        // The parallel sweep agrees with the sequential one.
        let par = sinew_cli::sweep::sweep(&dist, &grid, 1e-9 * bounds.f_max(), None);
        assert_eq!(par, tally);
    }
}

/// The built binary next to this test executable (`target/<profile>/sinew`), if built.
fn built_binary() -> Option<PathBuf> {
    let exe = std::env::current_exe().ok()?;
    let dir = exe.parent()?.parent()?;
    let bin = dir.join(format!("sinew{}", std::env::consts::EXE_SUFFIX));
    bin.exists().then_some(bin)
}

#[test]
fn the_real_binary_if_built() {
    let Some(bin) = built_binary() else {
        eprintln!("sinew binary not built in this profile; skipping the process test");
        return;
    };
    let out = std::process::Command::new(&bin)
        .args(["check", &r2(), "--json"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["hand"], "robonaut2_hand");
    let out = std::process::Command::new(&bin)
        .args([
            "distribute",
            &r2(),
            "--finger",
            "index",
            "--torque",
            "1,x,2",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    assert_eq!(String::from_utf8_lossy(&out.stderr).lines().count(), 1);
}

/// Issue "Hardening": `check` formatted its tables with a width as long as the longest name,
/// and the formatter panics for widths of 65 536 and more. Names are limited to 256
/// characters now, and the refusal is a located error.
#[test]
fn a_very_long_tendon_name_is_a_located_error_not_a_panic() {
    let name = "t".repeat(70_000);
    let text = std::fs::read_to_string(format!(
        "{}/../hands/examples/planar_2dof.urdf",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
    .replace("planar_t1", &name);
    let dir = std::env::temp_dir().join(format!("sinew-long-name-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("long.urdf");
    std::fs::write(&path, text).unwrap();
    let o = sinew(&["check", path.to_str().unwrap()]);
    assert_eq!(o.code, 1, "{}", o.stderr);
    assert!(
        o.stderr.contains("70000 characters") && o.stderr.contains(":56:"),
        "{}",
        o.stderr
    );
    // At the limit the tables are printed.
    let at_limit = std::fs::read_to_string(&path)
        .unwrap()
        .replace(&name, &"t".repeat(sinew_urdf::MAX_NAME_LEN));
    std::fs::write(&path, at_limit).unwrap();
    let o = sinew(&["check", path.to_str().unwrap()]);
    assert_eq!(o.code, 0, "{}", o.stderr);
    assert!(o.stdout.contains(&"t".repeat(sinew_urdf::MAX_NAME_LEN)));
    std::fs::remove_dir_all(&dir).ok();
}

/// Issue "Hardening": the cause of an error was printed two or three times.
#[test]
fn an_error_says_its_cause_once() {
    let dir = hands_dir();
    let o = sinew(&["simulate", dir.to_str().unwrap()]);
    assert_ne!(o.code, 0);
    assert_eq!(
        o.stderr.matches("not a regular file").count(),
        1,
        "{}",
        o.stderr
    );
}

/// Issue "Hardening": a run in which every control tick faulted exited 0. It is an error now;
/// a run with some faulted ticks warns on stderr.
#[test]
fn a_run_that_only_faulted_is_an_error_and_some_faults_warn() {
    let dir = std::env::temp_dir().join(format!("sinew-faults-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let hand = hands_dir().join("robonaut2/hand.urdf");
    let scenario = |noise: f64| {
        format!(
            "hand = {:?}\nduration_s = 0.2\n[plant]\ntension_noise_n = {noise:e}\n[[fingers]]\nname = \"index\"\nmode = \"stiffness\"\n[[runs]]\ncontroller = \"joint_space\"\n",
            hand.display().to_string()
        )
    };
    let out = dir.join("out");
    for (noise, code, text) in [(1e308, 1, "every one"), (30.0, 0, "warning:")] {
        let path = dir.join("s.toml");
        std::fs::write(&path, scenario(noise)).unwrap();
        let o = sinew(&[
            "simulate",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(o.code, code, "noise {noise}: {}", o.stderr);
        assert!(o.stderr.contains(text), "noise {noise}: {}", o.stderr);
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// Issue "What a person reads": `check --json` on an invalid hand printed nothing on stdout;
/// `simulate --units imperial` printed SI values under an SI label; it honours the flag now.
#[test]
fn check_json_reports_problems_and_simulate_honours_units() {
    let bad = std::env::temp_dir().join(format!("sinew-bad-{}.urdf", std::process::id()));
    let text = std::fs::read_to_string(hands_dir().join("examples/planar_2dof.urdf"))
        .unwrap()
        .replace(r#"<axis xyz="0 1 0"/>"#, r#"<axis xyz="0 0 0"/>"#);
    std::fs::write(&bad, text).unwrap();
    let o = sinew(&["check", bad.to_str().unwrap(), "--json"]);
    assert_eq!(o.code, 1);
    let v: Value = serde_json::from_str(&o.stdout).unwrap_or_else(|e| panic!("{e}: {}", o.stdout));
    assert_eq!(v["valid"], false);
    let problems = v["problems"].as_array().unwrap();
    assert_eq!(problems.len(), 2, "{v}");
    for p in problems {
        assert!(p["line"].as_u64().unwrap() > 0 && p["column"].as_u64().unwrap() > 0);
        assert!(p["message"].as_str().unwrap().contains("axis"));
    }
    std::fs::remove_file(&bad).ok();
    let ok = sinew(&["check", &r2(), "--json"]);
    assert_eq!(json(&ok)["valid"], true);

    // simulate honours --units: the summary's forces and torques in lbf and in·lbf, their keys
    // saying so, and the same run's SI figures converted.
    let scenario = hands_dir().join("robonaut2/scenarios/coupling.toml");
    let out = std::env::temp_dir().join(format!("sinew-units-{}", std::process::id()));
    let run = |units: &str| {
        json(&sinew(&[
            "simulate",
            scenario.to_str().unwrap(),
            "--units",
            units,
            "--json",
            "--out",
            out.to_str().unwrap(),
        ]))
    };
    let (si, imp) = (run("si"), run("imperial"));
    assert!(imp["units"].as_str().unwrap().starts_with("imperial"));
    let (f_si, f_imp) = (&si["runs"][0]["fingers"][0], &imp["runs"][0]["fingers"][0]);
    let n = f_si["tension_max_n"].as_f64().unwrap();
    let lbf = f_imp["tension_max_lbf"].as_f64().unwrap();
    assert!(
        (n / sinew_core::units::NEWTONS_PER_LBF - lbf).abs() < 1e-9 * n,
        "{n} N vs {lbf} lbf"
    );
    assert!(f_imp.get("tension_max_n").is_none());
    let csv = std::fs::read_to_string(out.join("coupling-joint_space-index.csv")).unwrap();
    assert!(csv.lines().next().unwrap().contains("_lbf"));
    std::fs::remove_dir_all(&out).ok();
}

/// Issue "What a person reads": `sinew demo` printed only where it wrote the report. It now
/// prints each headline figure beside the paper's, and the report has paper-vs-measured
/// tables in the paper's units with the plots embedded.
#[test]
fn demo_prints_the_headline_figures_beside_the_papers() {
    let out = std::env::temp_dir().join(format!("sinew-demo-{}", std::process::id()));
    let o = sinew(&[
        "demo",
        "--hands",
        hands_dir().to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.code, 0, "{}", o.stderr);
    for needle in [
        "Sec. II-D, first scaled solution",
        "(paper: < 2 %, 41.1 / 1.2 lb)",
        "Fig. 3, proximal settling",
        "(paper: 2.2, 1.7)",
        "Fig. 4: scaling begins at 2.240 in·lb (paper: about 2.3)",
    ] {
        assert!(
            o.stdout.contains(needle),
            "missing `{needle}` in:\n{}",
            o.stdout
        );
    }
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("| Fig. 4 figure | paper | sinew |"));
    assert!(report.contains("| proximal peak deviation (deg) |"));
    assert!(report.contains(
        "![torque-ramp-joint_space-index.png](torque-ramp/torque-ramp-joint_space-index.png)"
    ));
    std::fs::remove_dir_all(&out).ok();
}

/// Issue "What a person reads": a sweep could not list the points that left the bounds. The
/// CSV has one row per such point and method, and its count agrees with the summary.
#[test]
fn sweep_writes_the_points_that_left_the_bounds() {
    let csv = std::env::temp_dir().join(format!("sinew-oob-{}.csv", std::process::id()));
    let h = r2();
    let o = sinew(&[
        "sweep",
        &h,
        "--finger",
        "index",
        "--units",
        "imperial",
        "--torque-range=-50,100",
        "--points",
        "31",
        "--f-min",
        "2",
        "--f-max",
        "40",
        "--json",
        "--out-of-bounds-csv",
        csv.to_str().unwrap(),
    ]);
    let v = json(&o);
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert!(
        lines
            .next()
            .unwrap()
            .starts_with("method,tau_index_yaw_inlbf")
    );
    let rows: Vec<&str> = lines.collect();
    for (name, _) in sinew_cli::sweep::METHODS {
        let want = v["methods"][name]["out_of_bounds"].as_u64().unwrap();
        let got = rows
            .iter()
            .filter(|r| r.starts_with(&format!("{name},")))
            .count() as u64;
        assert_eq!(got, want, "{name}");
    }
    assert!(
        rows.iter().any(|r| r.starts_with("paper_first,")),
        "the first scaled solution leaves the bounds somewhere"
    );
    std::fs::remove_file(&csv).ok();
}

/// Issue "What a person reads": long run names wrapped the progress bars' line.
#[test]
fn progress_labels_fit_their_width() {
    use sinew_cli::simulate::fit;
    assert_eq!(fit("short", 24), "short");
    let long = fit("a-very-long-scenario-name / joint_space_no_friction", 24);
    assert_eq!(long.chars().count(), 24);
    assert!(long.starts_with('…') && long.ends_with("joint_space_no_friction"));
}

/// Issue 25 ("Hardening, second round"): `simulate` with an absurd drive ran for minutes
/// without output; it exits 1 at once naming the key and its plausible range. A scenario of
/// 1 MHz physics and control is refused beyond the physics-step cap (`physics_rate_hz`) and,
/// when accepted, prints its estimate first: checked on `estimate_notice` without running it.
#[test]
fn simulate_refuses_absurd_drives_and_estimates_long_runs() {
    let dir = std::env::temp_dir().join(format!("sinew-absurd-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let hand = hands_dir().join("robonaut2/hand.urdf");
    let scenario = |top: &str, plant: &str| {
        format!(
            "hand = {:?}\nduration_s = 0.2\n{top}\n[plant]\n{plant}\n[[fingers]]\nname = \"index\"\nmode = \"stiffness\"\n[[runs]]\ncontroller = \"joint_space\"\n",
            hand.display().to_string()
        )
    };
    let out = dir.join("out");
    let path = dir.join("s.toml");
    for (top, plant, key) in [
        ("", "actuator_mass_kg = 1e308", "plant.actuator_mass_kg"),
        (
            "",
            "actuator_bandwidth_hz = 1e300",
            "plant.actuator_bandwidth_hz",
        ),
        (
            "duration_s = 200.0\nphysics_rate_hz = 1e6",
            "",
            "physics_rate_hz",
        ),
    ] {
        let text =
            scenario(top, plant).replacen("duration_s = 0.2\n", "", usize::from(!top.is_empty()));
        std::fs::write(&path, text).unwrap();
        let o = sinew(&[
            "simulate",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(o.code, 1, "{plant}{top}: {}", o.stderr);
        assert!(o.stderr.contains(&format!("key `{key}`")), "{}", o.stderr);
        assert_eq!(o.stderr.lines().count(), 1, "{}", o.stderr);
    }
    let fast = scenario("physics_rate_hz = 1e6\ncontrol_rate_hz = 1e6", "")
        .replace("duration_s = 0.2", "duration_s = 2.0");
    std::fs::write(&path, fast).unwrap();
    let s = sinew_scenario::scenario::Scenario::from_file(&path).unwrap();
    let note = sinew_cli::simulate::estimate_notice(&s).expect("a note for a long run");
    assert!(note.contains("2000000 control tick"), "{note}");
    // A short scenario gets no note.
    std::fs::write(&path, scenario("", "")).unwrap();
    let s = sinew_scenario::scenario::Scenario::from_file(&path).unwrap();
    assert_eq!(sinew_cli::simulate::estimate_notice(&s), None);
    std::fs::remove_dir_all(&dir).ok();
}
