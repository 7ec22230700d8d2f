//! `sinew excite` → `sinew simulate` → `sinew identify`, end to end through the CLI; the log's
//! typed errors (naming the column or row); parameters a log does not excite (named, the
//! file's value kept, not a wrong number); the `--fit` names; the write-back changing only
//! the identified values.

use serde_json::Value;
use sinew_identify::{
    FitSet, IdentifyOptions, Log, LogColumns, LogError, Quantity, identify, write_hand,
};
use sinew_urdf::Hand;

use crate::support::sinew;

fn shipped(path: &str) -> String {
    format!("{}/../{path}", env!("CARGO_MANIFEST_DIR"))
}

fn temp_dir(tag: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("sinew-identify-cli-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

#[test]
fn excite_simulate_identify_round_trip() {
    let dir = temp_dir("round-trip");
    let hand = shipped("hands/examples/planar_2dof.urdf");
    let scenario = dir.join("excite.toml");
    let r = sinew(&[
        "excite",
        &hand,
        "--finger",
        "finger",
        "-o",
        scenario.to_str().unwrap(),
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let out = dir.join("out");
    let r = sinew(&[
        "simulate",
        scenario.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let csv = std::fs::read_dir(&out)
        .expect("out")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .find(|p| p.extension().is_some_and(|e| e == "csv"))
        .expect("a CSV");
    let written = dir.join("identified.urdf");
    let r = sinew(&[
        "identify",
        csv.to_str().unwrap(),
        "--hand",
        &hand,
        "--finger",
        "finger",
        "--json",
        "-o",
        written.to_str().unwrap(),
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v: Value = serde_json::from_str(&r.stdout).expect("JSON");
    let tendons = v["tendons"].as_array().expect("tendons");
    assert_eq!(tendons.len(), 3);
    for t in tendons {
        let k = &t["stiffness_n_per_m"];
        // The simulated hand is the file itself: the stiffness comes back within 1 %.
        let (value, file) = (k["value"].as_f64().unwrap(), k["file"].as_f64().unwrap());
        assert!((value / file - 1.0).abs() < 0.01, "{t}");
        assert!(t["residual_rms_m"].as_f64().unwrap() < 2e-5, "{t}");
        for r in t["radii_m"].as_array().unwrap() {
            let e = &r["estimate"];
            let (a, b) = (e["value"].as_f64().unwrap(), e["file"].as_f64().unwrap());
            assert!((a - b).abs() < 1e-4, "{r}");
        }
    }
    assert!(v["offsets"]["unobservable"].as_array().unwrap().len() == 1);
    // The written file differs only on the tendon and route lines, and loads.
    let before = std::fs::read_to_string(&hand).unwrap();
    let after = std::fs::read_to_string(&written).unwrap();
    Hand::from_str(&after, "identified.urdf").expect("the written file loads");
    assert_eq!(before.lines().count(), after.lines().count());
    for (a, b) in before.lines().zip(after.lines()) {
        if a != b {
            assert!(
                a.contains("<sinew:tendon") || a.contains("<sinew:route"),
                "{a} → {b}"
            );
        }
    }
    // Readable text without --json.
    let r = sinew(&[
        "identify",
        csv.to_str().unwrap(),
        "--hand",
        &hand,
        "--finger",
        "finger",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(
        r.stdout.contains("stiffness") && r.stdout.contains("gauge offsets"),
        "{}",
        r.stdout
    );
    let _ = std::fs::remove_dir_all(&dir);
}

fn columns() -> LogColumns {
    LogColumns::new(&["j0"], &["t0", "t1"])
}

fn good_rows(rows: usize) -> String {
    let mut s = String::from("t_s,q_j0_rad,f_t0_n,x_t0_m,f_t1_n,x_t1_m,alpha\n");
    for r in 0..rows {
        let t = r as f64 * 1e-3;
        s += &format!("{t},{},10,0.001,12,0.002,1\n", 0.1 * t);
    }
    s
}

#[test]
fn bad_logs_name_the_column_or_row() {
    assert!(Log::from_csv(&good_rows(60), &columns()).is_ok());
    let missing = good_rows(60).replacen("x_t1_m", "x_t9_m", 1);
    assert_eq!(
        Log::from_csv(&missing, &columns()).unwrap_err(),
        LogError::MissingColumn {
            column: "x_t1_m".into(),
            what: "actuator position, m"
        }
    );
    let nan = good_rows(60).replacen("\n0.005,0.0005,10,", "\n0.005,0.0005,NaN,", 1);
    match Log::from_csv(&nan, &columns()).unwrap_err() {
        LogError::NonFinite { row, column, .. } => {
            assert_eq!((row, column.as_str()), (7, "f_t0_n"))
        }
        e => panic!("{e}"),
    }
    let word = good_rows(60).replacen("\n0.005,0.0005,10,", "\n0.005,0.0005,ten,", 1);
    let e = Log::from_csv(&word, &columns()).unwrap_err();
    assert!(
        e.to_string().contains("row 7, column `f_t0_n`: `ten`"),
        "{e}"
    );
    let back = good_rows(60).replacen("\n0.005,", "\n0.001,", 1);
    match Log::from_csv(&back, &columns()).unwrap_err() {
        LogError::TimeNotIncreasing { row, .. } => assert_eq!(row, 7),
        e => panic!("{e}"),
    }
    assert!(matches!(
        Log::from_csv(&good_rows(10), &columns()).unwrap_err(),
        LogError::TooFewRows { rows: 10, .. }
    ));
    let ragged = good_rows(60).replacen("\n0.005,0.0005,10,0.001,12,0.002,1", "\n0.005,0.0005", 1);
    assert!(matches!(
        Log::from_csv(&ragged, &columns()).unwrap_err(),
        LogError::RaggedRow {
            row: 7,
            found: 2,
            expected: 7
        }
    ));
    assert_eq!(Log::from_csv("", &columns()).unwrap_err(), LogError::Empty);
    // Through the CLI: one line naming the column.
    let dir = temp_dir("bad");
    let p = dir.join("log.csv");
    std::fs::write(&p, "t_s,q_joint1_rad\n0,0\n").unwrap();
    let hand = shipped("hands/examples/planar_2dof.urdf");
    let r = sinew(&[
        "identify",
        p.to_str().unwrap(),
        "--hand",
        &hand,
        "--finger",
        "finger",
    ]);
    assert_eq!(r.code, 1);
    assert!(
        r.stderr.contains("no column `q_joint2_rad`"),
        "{}",
        r.stderr
    );
    let r = sinew(&[
        "identify",
        p.to_str().unwrap(),
        "--hand",
        &hand,
        "--finger",
        "finger",
        "--fit",
        "radii,wobble",
    ]);
    assert_eq!(r.code, 1);
    assert!(r.stderr.contains("unknown quantity to fit"), "{}", r.stderr);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn fit_set_names_round_trip() {
    let s: FitSet = "radii, stiffness".parse().unwrap();
    assert!(s.contains(Quantity::Radii) && s.contains(Quantity::Stiffness));
    assert!(!s.contains(Quantity::Offsets));
    assert_eq!(s.to_string(), "radii,stiffness");
    assert_eq!(
        FitSet::all().to_string(),
        "radii,sites,stiffness,offsets,friction"
    );
    assert_eq!(
        FitSet::all().to_string().parse::<FitSet>().unwrap(),
        FitSet::all()
    );
    assert!("radius".parse::<FitSet>().is_err());
}

/// A log in which one joint never moves: its radii are named as undetermined and keep the
/// file's values (a warning, not a wrong number); the others are still fitted.
#[test]
fn an_unexcited_joint_is_named_not_guessed() {
    let path = shipped("hands/examples/planar_2dof.urdf");
    let text = std::fs::read_to_string(&path).unwrap();
    let hand = Hand::from_str(&text, &path).unwrap();
    let f = hand.finger("finger").unwrap();
    let (n, m) = (f.joints().len(), f.tendons().len());
    let map = f.map();
    // Exact model, joint 1 held at 0.2 rad, tensions varying.
    let rows = 400;
    let mut log = Log {
        t: vec![],
        q: vec![],
        f: vec![],
        x: vec![],
    };
    for r in 0..rows {
        let t = r as f64 * 1e-3;
        let q = vec![0.5 * (7.0 * t).sin(), 0.2];
        let fk: Vec<f64> = (0..m)
            .map(|k| 20.0 + 10.0 * (3.0 * t + k as f64).sin())
            .collect();
        let x: Vec<f64> = (0..m)
            .map(|k| {
                (0..n).map(|i| map.radii(i)[k] * q[i]).sum::<f64>()
                    + fk[k] / f.tendons()[k].stiffness_or_default()
            })
            .collect();
        log.t.push(t);
        log.q.push(q);
        log.f.push(fk);
        log.x.push(x);
    }
    let options = IdentifyOptions {
        fit: "radii,stiffness".parse().unwrap(),
        conduit_friction: false,
        ..IdentifyOptions::default()
    };
    let id = identify(&hand, "finger", &log, &options).unwrap();
    let joint = &f.joints()[1];
    assert!(
        id.undetermined
            .iter()
            .any(|u| u.contains(&format!("@{joint}"))),
        "{:?}",
        id.undetermined
    );
    for t in &id.tendons {
        if let Some(e) = t.radii[1] {
            assert!(!e.determined && e.value == e.file, "{t:?}");
        }
        if let Some(e) = t.radii[0] {
            assert!(e.determined && (e.value - e.file).abs() < 1e-9, "{t:?}");
        }
        assert!(
            (t.stiffness.value / t.stiffness.file - 1.0).abs() < 1e-6,
            "{t:?}"
        );
    }
    // The written file keeps joint 1's radii.
    let written = write_hand(&text, &path, &id).unwrap();
    let again = Hand::from_str(&written, &path).unwrap();
    let r1: Vec<f64> = again.finger("finger").unwrap().map().radii(1).to_vec();
    assert_eq!(r1, map.radii(1).to_vec());
}
