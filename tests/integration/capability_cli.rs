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
