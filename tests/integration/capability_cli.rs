//! `sinew analyze` (and `sinew design`): JSON consistent with the library, text, plots, and
//! clear errors for bad arguments.

use crate::support::sinew;
use sinew_core::{TorquePolytope, max_joint_torques, units};
use sinew_urdf::Hand;

fn hand_path(rel: &str) -> String {
    format!("{}/../hands/{rel}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn analyze_json_matches_the_library() {
    let path = hand_path("robonaut2/hand.urdf");
    let run = sinew(&[
        "analyze",
        &path,
        "--finger",
        "index",
        "--required=-0.2:0.2,-0.1:0.4,-0.1:0.1",
        "--json",
    ]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let v: serde_json::Value = serde_json::from_str(&run.stdout).unwrap();
    let f = &v["fingers"][0];
    let hand = Hand::from_file(&path).unwrap();
    let finger = hand.finger("index").unwrap();
    let p = TorquePolytope::of(finger.map(), &finger.bounds());
    let margin = p
        .capacity_margin(&[-0.2, -0.1, -0.1], &[0.2, 0.4, 0.1])
        .unwrap();
    assert!((f["at_reference"]["margin"].as_f64().unwrap() - margin).abs() < 1e-12);
    assert_eq!(f["feasible"], margin >= 0.0);
    assert_eq!(f["polytope"]["offsets"].as_array().unwrap().len(), p.len());
    let mut ranges = [[0.0; 2]; 3];
    max_joint_torques(finger.map(), &finger.bounds(), &mut ranges).unwrap();
    for i in 0..3 {
        let got = &f["at_reference"]["max_torques"][i];
        assert!((got[1].as_f64().unwrap() - ranges[i][1]).abs() < 1e-12);
        assert!((got[0].as_f64().unwrap() - ranges[i][0]).abs() < 1e-12);
    }
    assert!(f["workspace"].is_null());
    // Imperial: the same margin in in·lbf.
    let run = sinew(&[
        "--units", "imperial", "analyze", &path, "--finger", "index", "--json",
    ]);
    let v: serde_json::Value = serde_json::from_str(&run.stdout).unwrap();
    let iso = p.isotropic_torque(None).unwrap();
    let got = v["fingers"][0]["at_reference"]["margin"].as_f64().unwrap();
    assert!((got - units::newton_metres_to_inch_lbf(iso)).abs() < 1e-9);
}

#[test]
fn analyze_guided_finger_text_and_plots() {
    let path = hand_path("examples/guided_3dof.urdf");
    let dir = std::env::temp_dir().join(format!("sinew-analyze-{}", std::process::id()));
    let run = sinew(&[
        "analyze",
        &path,
        "--required=-0.3:0.3,-0.1:0.3,-0.05:0.05",
        "--points",
        "5",
        "--plot",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    assert!(
        run.stdout.contains("over the posture grid (125 postures)"),
        "{}",
        run.stdout
    );
    assert!(run.stdout.contains("worst posture"));
    let pngs: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        pngs.iter().filter(|n| n.contains("_slice_")).count(),
        3,
        "{pngs:?}"
    );
    assert_eq!(
        pngs.iter().filter(|n| n.contains("_margin_")).count(),
        3,
        "{pngs:?}"
    );
    for name in &pngs {
        let bytes = std::fs::read(dir.join(name)).unwrap();
        assert_eq!(&bytes[1..4], b"PNG", "{name}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn analyze_rejects_bad_arguments_by_name() {
    let path = hand_path("robonaut2/hand.urdf");
    let cases: [(&str, &str); 5] = [
        ("--required=0:1,0:1", "--required has 2 entries"),
        ("--required=1:0,0:1,0:1", "LO = 1 > HI = 0"),
        ("--required=0:inf,0:1,0:1", "not a finite number"),
        ("--required=0-1,0:1,0:1", "is not LO:HI"),
        ("--required=a:1,0:1,0:1", "is not a number"),
    ];
    for (arg, message) in cases {
        let run = sinew(&["analyze", &path, "--finger", "index", arg]);
        assert_eq!(run.code, 1, "{arg}");
        assert!(run.stderr.contains(message), "{arg}: {}", run.stderr);
        assert!(run.stderr.contains("--required"), "{arg}: {}", run.stderr);
    }
    let guided = hand_path("examples/guided_3dof.urdf");
    let run = sinew(&["analyze", &guided, "--points", "1"]);
    assert_eq!(run.code, 1);
    assert!(run.stderr.contains("--points"), "{}", run.stderr);
    let run = sinew(&["analyze", &path, "--finger", "nope"]);
    assert_eq!(run.code, 1);
    assert!(run.stderr.contains("no finger `nope`"), "{}", run.stderr);
}

/// The byte ranges where `a` and `b` differ, merged per line (both files have the same lines).
fn changed_values(a: &str, b: &str) -> Vec<(String, String)> {
    let la: Vec<&str> = a.lines().collect();
    let lb: Vec<&str> = b.lines().collect();
    assert_eq!(la.len(), lb.len(), "the design keeps every line");
    let mut out = Vec::new();
    for (x, y) in la.iter().zip(&lb) {
        if x != y {
            out.push((x.to_string(), y.to_string()));
        }
    }
    out
}

/// Every changed line differs only inside one `radius="…"` value.
fn only_radius_values_differ(old: &str, new: &str) {
    let attr = |line: &str| -> (String, String) {
        let at = line.find("radius=\"").expect("a route line") + 8;
        let end = at + line[at..].find('"').unwrap();
        (
            format!("{}{}", &line[..at], &line[end..]),
            line[at..end].to_string(),
        )
    };
    for (x, y) in changed_values(old, new) {
        let (rx, vx) = attr(&x);
        let (ry, vy) = attr(&y);
        assert_eq!(rx, ry, "only the value changes:\n{x}\n{y}");
        assert_ne!(vx, vy);
        let (fx, fy): (f64, f64) = (vx.parse().unwrap(), vy.parse().unwrap());
        assert_eq!(fx.signum(), fy.signum(), "the sign is kept: {x} → {y}");
    }
}

fn design_run(hand: &str, args: &[&str]) -> (String, serde_json::Value) {
    let out = std::env::temp_dir().join(format!(
        "sinew-design-{}-{}.urdf",
        std::process::id(),
        args.join("").len()
    ));
    let mut all = vec!["design", hand, "--json", "-o", out.to_str().unwrap()];
    all.extend_from_slice(args);
    let run = sinew(&all);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let text = std::fs::read_to_string(&out).unwrap();
    let _ = std::fs::remove_file(&out);
    (text, serde_json::from_str(&run.stdout).unwrap())
}

#[test]
fn design_improves_the_margin_and_rewrites_only_radii() {
    for (rel, finger, required) in [
        (
            "robonaut2/hand.urdf",
            "index",
            "--required=-0.5:0.5,-0.5:1,-0.3:0.3",
        ),
        (
            "examples/gripper_3finger.urdf",
            "left",
            "--required=-0.5:0.5,-0.2:0.6",
        ),
    ] {
        let path = hand_path(rel);
        let old = std::fs::read_to_string(&path).unwrap();
        for extra in [None, Some("--keep-balanced")] {
            let mut args = vec!["--finger", finger, required];
            args.extend(extra);
            let (new, report) = design_run(&path, &args);
            only_radius_values_differ(&old, &new);
            let before = report["before"]["margin"].as_f64().unwrap();
            let after = report["after"]["margin"].as_f64().unwrap();
            assert!(after >= before, "{rel} {extra:?}: {after} < {before}");
            // The new file passes `sinew check`, and its margin is the reported one.
            let file = std::env::temp_dir()
                .join(format!("sinew-design-check-{}.urdf", std::process::id()));
            std::fs::write(&file, &new).unwrap();
            let check = sinew(&["check", file.to_str().unwrap()]);
            assert_eq!(check.code, 0, "{}", check.stderr);
            let hand = Hand::from_file(&file).unwrap();
            let _ = std::fs::remove_file(&file);
            let f = hand.finger(finger).unwrap();
            let n = f.joints().len();
            let p = TorquePolytope::of(f.map(), &f.bounds());
            let (lo, hi) = required_box(required, n);
            let margin = p.capacity_margin(&lo, &hi).unwrap();
            assert!((margin - after).abs() < 1e-9, "{margin} vs {after}");
            if extra.is_some() {
                assert!(f.map().is_balanced(), "{rel}: --keep-balanced");
            }
            assert_eq!(report["feasible"], after >= 0.0);
        }
    }
}

fn required_box(arg: &str, n: usize) -> (Vec<f64>, Vec<f64>) {
    let v = arg.trim_start_matches("--required=");
    let pairs: Vec<(f64, f64)> = v
        .split(',')
        .map(|p| {
            let (a, b) = p.split_once(':').unwrap();
            (a.parse().unwrap(), b.parse().unwrap())
        })
        .collect();
    assert_eq!(pairs.len(), n);
    (
        pairs.iter().map(|p| p.0).collect(),
        pairs.iter().map(|p| p.1).collect(),
    )
}

#[test]
fn design_of_an_impossible_box_says_the_margin_stays_negative() {
    let path = hand_path("examples/gripper_3finger.urdf");
    let out = std::env::temp_dir().join(format!("sinew-design-neg-{}.urdf", std::process::id()));
    let run = sinew(&[
        "design",
        &path,
        "--finger",
        "left",
        "--required=-50:50,-50:50",
        "-o",
        out.to_str().unwrap(),
    ]);
    let _ = std::fs::remove_file(&out);
    assert_eq!(run.code, 0, "{}", run.stderr);
    assert!(run.stdout.contains("stays negative"), "{}", run.stdout);
}

#[test]
fn design_rejects_bad_arguments_by_name() {
    let path = hand_path("examples/gripper_3finger.urdf");
    for (args, message) in [
        (vec!["--required=1:0,0:1"], "LO = 1 > HI = 0"),
        (vec!["--required=0:1"], "--required has 1 entries"),
        (vec!["--required=0:nan,0:1"], "not a finite number"),
        (
            vec!["--required=0:1,0:1", "--radius-range", "0.02,0.01"],
            "--radius-range is empty",
        ),
        (
            vec!["--required=0:1,0:1", "--radius-range", "0.01"],
            "--radius-range must be MIN,MAX",
        ),
        (
            vec!["--required=0:1,0:1", "--radius-range", "-1,0.01"],
            "--radius-range: MIN",
        ),
    ] {
        let mut all = vec!["design", path.as_str(), "--finger", "left"];
        all.extend(args.iter().copied());
        let run = sinew(&all);
        assert_eq!(run.code, 1, "{args:?}");
        assert!(run.stderr.contains(message), "{args:?}: {}", run.stderr);
    }
    let guided = hand_path("examples/guided_3dof.urdf");
    let run = sinew(&[
        "design",
        &guided,
        "--finger",
        "finger",
        "--required=0:0.1,0:0.1,0:0.01",
    ]);
    assert_eq!(run.code, 1);
    assert!(run.stderr.contains("guide sites"), "{}", run.stderr);
}
