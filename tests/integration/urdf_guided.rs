//! sinew-urdf: tendons routed through guide sites (`<sinew:site>`), whose moment arms change
//! with the posture: the fixture loads, R(q) is −∂l/∂q plus the pulley radii, the finger is
//! surveyed over its joint box, every site error is located, pulley-only hands are unchanged,
//! and `sinew check` reports the workspace figures.

use std::path::{Path, PathBuf};

use serde_json::Value;
use sinew_core::{RoutingEval, TendonMap, sample_postures};
use sinew_urdf::{Hand, HandError, LoadError, Problem, urdf_rs};

use crate::support::sinew;
use crate::urdf_hands::hand_files;

fn fixture_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/guided_2dof.urdf")
}

fn fixture_text() -> String {
    std::fs::read_to_string(fixture_path()).unwrap()
}

/// The fixture with `from` replaced by `to` (which must occur exactly once).
fn variant(from: &str, to: &str) -> String {
    let text = fixture_text();
    assert_eq!(text.matches(from).count(), 1, "`{from}` in the fixture");
    text.replacen(from, to, 1)
}

/// 1-based line and column (in characters) of the `nth` (0-based) occurrence of `needle`.
fn position(text: &str, needle: &str, nth: usize) -> (u32, u32) {
    let at = text
        .match_indices(needle)
        .nth(nth)
        .unwrap_or_else(|| panic!("`{needle}` #{nth} not in the text"))
        .0;
    let before = &text[..at];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().unwrap().chars().count() + 1;
    (line as u32, col as u32)
}

fn problems(text: &str) -> Vec<LoadError> {
    match Hand::from_str(text, "guided.urdf") {
        Ok(_) => panic!("expected the hand to be refused"),
        Err(HandError::Invalid { problems }) => problems,
        Err(e) => panic!("unexpected error {e}"),
    }
}

/// The only problem of `text`, and its line and column.
fn only_problem(text: &str) -> (Problem, (u32, u32)) {
    let list = problems(text);
    assert_eq!(list.len(), 1, "{list:#?}");
    let p = &list[0];
    assert_eq!(p.location.file, "guided.urdf");
    (p.problem.clone(), (p.location.line, p.location.column))
}

#[test]
fn the_guided_fixture_loads_with_arms_that_depend_on_the_posture() {
    let hand = Hand::from_file(fixture_path()).unwrap();
    let finger = hand.finger("finger").unwrap();
    assert!(finger.posture_dependent());
    assert_eq!(finger.joint_limits(), [[-0.2, 1.4], [0.0, 1.5]]);
    assert_eq!(finger.reference_posture(), [0.0, 0.0]);
    let tendons = finger.tendons();
    assert_eq!(tendons[0].sites.len(), 6);
    assert_eq!(tendons[0].sites[2].link, "p1");
    assert_eq!(tendons[0].sites[2].xyz, [0.004, 0.0, 0.006]);
    assert_eq!(tendons[2].sites.len(), 2);
    // At q = 0 the straight segments across the joints are parallel to z: arms = |x|.
    let map = finger.map();
    let expect = [[0.004, -0.006, -0.001], [0.004, 0.0045, -0.006]];
    for (i, row) in expect.iter().enumerate() {
        for (k, &r) in row.iter().enumerate() {
            assert!((map.radii(i)[k] - r).abs() < 1e-12, "R[{i}][{k}]");
        }
    }
    let survey = finger.workspace().unwrap();
    let samples = sample_postures(finger.joint_limits());
    assert_eq!(survey.samples, samples.len());
    assert_eq!(survey.samples, 4 + 1 + 512);
    // Every site-driven arm varies by at least 30 % over the joint box.
    for (i, k) in [(0, 0), (0, 1), (1, 0), (1, 1), (1, 2)] {
        let [lo, hi] = survey.arm_ranges[i][k];
        assert!(
            hi.abs().max(lo.abs()) / hi.abs().min(lo.abs()) >= 1.3,
            "R[{i}][{k}] in [{lo}, {hi}]"
        );
    }
    assert_eq!(
        survey.arm_ranges[0][2],
        [-0.001, -0.001],
        "the pulley is constant"
    );
    // The survey's figures are those of the maps at the samples.
    let mut worst = 0.0_f64;
    for q in &samples {
        let m = finger.map_at(q).unwrap();
        assert!(m.a().iter().all(|&a| a > 0.0));
        worst = worst.max(m.imbalance());
    }
    assert_eq!(survey.imbalance_range[1], worst);
    let at_worst = finger.map_at(&survey.worst_posture).unwrap();
    assert_eq!(at_worst.imbalance(), worst);
    assert!(finger.bounds().f_max() >= survey.required_f_max(finger.bounds().f_min()));
    assert!(survey.condition_range[0] >= 1.0 && survey.condition_range[1] < 2.0);
    let report = finger.map().report();
    assert!(
        survey.condition_range[0] <= report.condition_number + 1e-9
            && report.condition_number <= survey.condition_range[1] + 1e-9
    );
}

#[test]
fn the_arms_are_minus_the_gradient_of_the_path_lengths_plus_the_pulleys() {
    let hand = Hand::from_file(fixture_path()).unwrap();
    let finger = hand.finger("finger").unwrap();
    let routing = finger.routing().unwrap();
    assert_eq!(routing.pulley_radii()[0][2], -0.001);
    let lengths = |q: &[f64]| {
        let mut eval = RoutingEval::default();
        routing.evaluate(q, &mut eval);
        eval.lengths
    };
    let h = 1e-6;
    for q in [[0.0, 0.0], [0.7, 0.3], [-0.2, 1.5], [1.4, 0.0], [1.1, 1.2]] {
        let map = finger.map_at(&q).unwrap();
        for i in 0..2 {
            let mut up = q;
            let mut down = q;
            up[i] += h;
            down[i] -= h;
            let (lu, ld) = (lengths(&up), lengths(&down));
            for k in 0..3 {
                let numeric = routing.pulley_radii()[i][k] - (lu[k] - ld[k]) / (2.0 * h);
                let exact = map.radii(i)[k];
                assert!(
                    (numeric - exact).abs() < 1e-8,
                    "q = {q:?}, R[{i}][{k}] = {exact} vs {numeric}"
                );
            }
        }
    }
    // Outside its limits the finger is not validated, but map_at still answers or refuses.
    assert!(finger.map_at(&[0.1]).is_err());
}

/// The `<sinew:internal weights>` of finger `name` in `text`, if any.
fn internal_weights(text: &str, name: &str) -> Option<Vec<f64>> {
    let doc = roxmltree::Document::parse(text).unwrap();
    let finger = doc
        .descendants()
        .find(|n| n.tag_name().name() == "finger" && n.attribute("name") == Some(name))?;
    let internal = finger
        .children()
        .find(|n| n.tag_name().name() == "internal")?;
    Some(
        internal
            .attribute("weights")?
            .split_whitespace()
            .map(|w| w.parse().unwrap())
            .collect(),
    )
}

#[test]
fn pulley_only_hands_give_the_same_maps_as_before() {
    let files = hand_files();
    assert!(files.len() >= 4);
    let mut checked = 0;
    for path in &files {
        let text = std::fs::read_to_string(path).unwrap();
        let hand = Hand::from_file(path).unwrap();
        for finger in hand.fingers() {
            let what = format!("{} / {}", path.display(), finger.name());
            if finger.tendons().iter().any(|t| !t.sites.is_empty()) {
                assert!(finger.posture_dependent() && finger.workspace().is_some());
                continue;
            }
            checked += 1;
            assert!(!finger.posture_dependent(), "{what}");
            assert!(finger.routing().is_none() && finger.workspace().is_none());
            assert!(finger.tendons().iter().all(|t| t.sites.is_empty()));
            let n = finger.joints().len();
            let rows: Vec<Vec<f64>> = (0..n).map(|i| finger.map().radii(i).to_vec()).collect();
            let w = internal_weights(&text, finger.name());
            let fresh = TendonMap::new(&rows, w.as_deref()).unwrap();
            assert_eq!(finger.map(), &fresh, "{what}");
            assert_eq!(&finger.map_at(&vec![0.3; n]).unwrap(), finger.map());
            // The limits are the URDF's (continuous joints: [−π, π]).
            for (joint, limits) in finger.joints().iter().zip(finger.joint_limits()) {
                let j = hand
                    .robot()
                    .joints
                    .iter()
                    .find(|j| &j.name == joint)
                    .unwrap();
                let want = match j.joint_type {
                    urdf_rs::JointType::Continuous => [-std::f64::consts::PI, std::f64::consts::PI],
                    _ => [j.limit.lower, j.limit.upper],
                };
                assert_eq!(*limits, want, "{what}: {joint}");
            }
            for (q, [lo, hi]) in finger.reference_posture().iter().zip(finger.joint_limits()) {
                assert_eq!(*q, 0.0_f64.clamp(*lo, *hi));
            }
        }
    }
    assert!(checked >= 6, "{checked} pulley-only fingers");
}

/// Extra URDF: a link `side` on another (unlisted) revolute joint of the palm, a link
/// `ground` above the palm, and a link `p3` on a mimic of j2.
const EXTRA: &str = r#"  <link name="side"/>
  <joint name="k1" type="revolute"><parent link="palm"/><child link="side"/>
    <axis xyz="1 0 0"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint>
  <link name="ground"/>
  <joint name="mount" type="fixed"><parent link="ground"/><child link="palm"/></joint>
  <link name="p3"/>
  <joint name="j3" type="revolute"><parent link="p2"/><child link="p3"/>
    <origin xyz="0 0 0.01"/><axis xyz="0 1 0"/><limit lower="0" upper="1.5" effort="1" velocity="1"/>
    <mimic joint="j2" multiplier="0.8"/></joint>
"#;

fn with_extra(from: &str, to: &str) -> String {
    variant(from, to).replacen("  <!-- flex1", &format!("{EXTRA}  <!-- flex1"), 1)
}

const EXT2_SITES: &str = r#"      <sinew:site link="p1" xyz="-0.006 0 0.038"/>
      <sinew:site link="p2" xyz="-0.006 0 0.002"/>"#;

#[test]
fn site_errors_are_reported_at_their_element_or_attribute() {
    // An unknown link: at the `link` attribute.
    let text = variant(
        r#"link="p2" xyz="-0.006 0 0.002""#,
        r#"link="p9" xyz="-0.006 0 0.002""#,
    );
    let (p, at) = only_problem(&text);
    assert!(
        matches!(&p, Problem::UnknownSiteLink { tendon, link } if tendon == "ext2" && link == "p9")
    );
    assert_eq!(at, position(&text, r#"link="p9""#, 0));

    // A link moved by a joint that is not the finger's: at the attribute, naming the joint.
    let text = with_extra(
        r#"link="p1" xyz="-0.006 0 0.038""#,
        r#"link="side" xyz="-0.006 0 0.038""#,
    );
    let (p, at) = only_problem(&text);
    match &p {
        Problem::SiteOffChain {
            tendon,
            link,
            finger,
            base,
            via,
        } => {
            assert_eq!(
                (tendon.as_str(), link.as_str(), finger.as_str()),
                ("ext2", "side", "finger")
            );
            assert_eq!(base, "palm");
            assert_eq!(via.as_deref(), Some("k1"));
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(at, position(&text, r#"link="side" xyz"#, 0));
    assert!(p.to_string().contains("joint `k1`"), "{p}");

    // A link above the base link: off the chain, no joint to blame.
    let text = with_extra(
        r#"link="p1" xyz="-0.006 0 0.038""#,
        r#"link="ground" xyz="-0.006 0 0.038""#,
    );
    let (p, at) = only_problem(&text);
    assert!(matches!(&p, Problem::SiteOffChain { via: None, link, .. } if link == "ground"));
    assert_eq!(at, position(&text, r#"link="ground" xyz"#, 0));

    // A single site: at the site.
    let text = variant(
        EXT2_SITES,
        r#"      <sinew:site link="p2" xyz="-0.006 0 0.002"/>
      <sinew:route joint="j2" radius="-0.006"/>"#,
    );
    let (p, at) = only_problem(&text);
    assert_eq!(
        p,
        Problem::SingleSite {
            tendon: "ext2".into()
        }
    );
    assert_eq!(
        at,
        position(&text, r#"<sinew:site link="p2" xyz="-0.006 0 0.002""#, 0)
    );

    // Not three finite numbers: at the `xyz` attribute.
    for bad in [
        "-0.006 0",
        "-0.006 0 0.002 1",
        "-0.006 NaN 0.002",
        "1e999 0 0",
        "",
    ] {
        let text = variant(
            r#"link="p2" xyz="-0.006 0 0.002"/>"#,
            &format!(r#"link="p2" xyz="{bad}"/>"#),
        );
        let (p, at) = only_problem(&text);
        assert_eq!(
            p,
            Problem::BadSiteXyz {
                tendon: "ext2".into(),
                xyz: bad.into()
            },
            "{bad}"
        );
        assert_eq!(at, position(&text, &format!(r#"xyz="{bad}"/>"#), 0));
    }

    // A pulley on a joint the same tendon's sites cross: at the route, naming both sites.
    let text = variant(
        EXT2_SITES,
        &format!("{EXT2_SITES}\n      <sinew:route joint=\"j2\" radius=\"-0.002\"/>"),
    );
    let (p, at) = only_problem(&text);
    let first = position(&text, r#"<sinew:site link="p1" xyz="-0.006 0 0.038""#, 0).0;
    assert_eq!(
        p,
        Problem::RouteCrossedBySites {
            tendon: "ext2".into(),
            joint: "j2".into(),
            site_lines: [first, first + 1],
        }
    );
    assert_eq!(
        at,
        position(&text, r#"<sinew:route joint="j2" radius="-0.002""#, 0)
    );
    // The pulley on j1, which ext2's sites do not cross, is fine (the fixture loads).

    // A segment across a mimic joint: at the site after it.
    let text = with_extra(
        EXT2_SITES,
        &format!("{EXT2_SITES}\n      <sinew:site link=\"p3\" xyz=\"-0.006 0 0.002\"/>"),
    );
    let (p, at) = only_problem(&text);
    assert!(
        matches!(&p, Problem::SegmentCrossesMimic { joint, mimicked, .. } if joint == "j3" && mimicked == "j2"),
        "{p:?}"
    );
    assert_eq!(at, position(&text, r#"<sinew:site link="p3""#, 0));

    // Sites on a link below a mimic joint, with no segment across it, are modelled.
    let text = with_extra(
        EXT2_SITES,
        r#"      <sinew:site link="p3" xyz="-0.006 0 0.000"/>
      <sinew:site link="p3" xyz="-0.006 0 0.010"/>
      <sinew:route joint="j2" radius="-0.006"/>"#,
    );
    assert!(Hand::from_str(&text, "guided.urdf").is_ok());

    // Consecutive sites that coincide: at the second, with the posture.
    let text = variant(
        r#"      <sinew:site link="palm" xyz="0.004 0 -0.006"/>"#,
        r#"      <sinew:site link="palm" xyz="0.004 0 -0.020"/>"#,
    );
    let (p, at) = only_problem(&text);
    match &p {
        Problem::CoincidentSites {
            tendon,
            distance,
            posture,
            ..
        } => {
            assert_eq!(tendon, "flex1");
            assert_eq!(*distance, 0.0);
            assert_eq!(posture, &[-0.2, 0.0], "the first sample, a corner");
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(
        at,
        position(&text, r#"<sinew:site link="palm" xyz="0.004 0 -0.020""#, 1)
    );
    assert!(p.to_string().contains("q = [-0.2000, 0.0000] rad"), "{p}");

    // Unknown children and attributes name the new allowed sets.
    let text = variant(
        EXT2_SITES,
        &format!("{EXT2_SITES}\n      <sinew:guide link=\"p1\"/>"),
    );
    let (p, _) = only_problem(&text);
    assert!(
        matches!(&p, Problem::UnexpectedElement { allowed, .. } if allowed.contains("<sinew:site>"))
    );
    let text = variant(
        r#"<sinew:site link="p2" xyz="-0.006 0 0.002"/>"#,
        r#"<sinew:site link="p2" xyz="-0.006 0 0.002" radius="1"/>"#,
    );
    let (p, at) = only_problem(&text);
    assert!(matches!(
        &p,
        Problem::UnknownAttribute {
            allowed: "link, xyz",
            ..
        }
    ));
    assert_eq!(at, position(&text, r#"radius="1""#, 0));
    let text = variant(
        r#"<sinew:site link="p2" xyz="-0.006 0 0.002"/>"#,
        r#"<sinew:site xyz="-0.006 0 0.002"/>"#,
    );
    let (p, _) = only_problem(&text);
    assert!(matches!(
        &p,
        Problem::MissingAttribute {
            attribute: "link",
            ..
        }
    ));
}

#[test]
fn a_finger_must_be_valid_over_its_whole_joint_box() {
    // flex1's sites around j1 meet at q1 ≈ 1.97 rad; beyond, it pushes: not controllable.
    let text = variant(r#"lower="-0.2" upper="1.4""#, r#"lower="-0.2" upper="2.3""#);
    let (p, at) = only_problem(&text);
    match &p {
        Problem::WorkspaceModel {
            finger,
            posture,
            samples,
            ..
        } => {
            assert_eq!(finger, "finger");
            assert_eq!(*samples, 517);
            assert!(posture[0] > 1.96, "{posture:?}");
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(at, position(&text, "<sinew:finger", 0));
    assert!(p.to_string().contains("rad"), "{p}");

    // Bounds that hold at q = 0 (eq. 9 needs 10.5 N there) but not at the worst posture.
    let text = variant(r#"max="150.0""#, r#"max="60.0""#);
    let (p, at) = only_problem(&text);
    match &p {
        Problem::WorkspaceBounds {
            finger,
            posture,
            source,
        } => {
            assert_eq!(finger, "finger");
            assert_eq!(posture, &[-0.2, 1.5]);
            assert!(
                matches!(source, sinew_core::BoundsError::BelowExistenceBound { required, .. } if *required > 100.0)
            );
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(at, position(&text, "<sinew:tension", 0));
    assert!(p.to_string().contains("q = [-0.2000, 1.5000] rad"), "{p}");

    // Limits that are no interval.
    let text = variant(r#"lower="-0.2" upper="1.4""#, r#"lower="1.4" upper="-0.2""#);
    let (p, at) = only_problem(&text);
    assert!(
        matches!(&p, Problem::BadJointLimits { joint, .. } if joint == "j1"),
        "{p:?}"
    );
    assert_eq!(at, position(&text, "<sinew:finger", 0));
}

#[test]
fn several_site_problems_are_reported_together() {
    let text = variant(
        EXT2_SITES,
        r#"      <sinew:site link="nowhere" xyz="0 0 0"/>
      <sinew:site link="p2" xyz="0 0"/>"#,
    )
    .replacen(
        r#"<sinew:site link="palm" xyz="-0.006 0 -0.020"/>"#,
        r#"<sinew:site link="palm" xyz="-0.006 0 -0.020" extra="1"/>"#,
        1,
    );
    let list = problems(&text);
    let kinds: Vec<&Problem> = list.iter().map(|p| &p.problem).collect();
    assert_eq!(list.len(), 3, "{kinds:#?}");
    assert!(matches!(kinds[0], Problem::UnknownAttribute { .. }));
    assert!(matches!(kinds[1], Problem::UnknownSiteLink { .. }));
    assert!(matches!(kinds[2], Problem::BadSiteXyz { .. }));
    let lines: Vec<u32> = list.iter().map(|p| p.location.line).collect();
    assert!(lines.windows(2).all(|w| w[0] < w[1]), "sorted: {lines:?}");
}

/// Equality up to JSON's last-digit rounding.
fn close(got: f64, want: f64) {
    assert!((got - want).abs() <= 1e-14 * want.abs(), "{got} vs {want}");
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn check_reports_the_workspace_of_a_guided_finger() {
    let path = fixture_path().display().to_string();
    let hand = Hand::from_file(&path).unwrap();
    let survey = hand.fingers()[0].workspace().unwrap().clone();

    let text = sinew(&["check", &path]);
    assert_eq!(text.code, 0);
    let out = &text.stdout;
    assert!(
        out.contains("moment arms depend on the posture (guide sites)"),
        "{out}"
    );
    assert!(
        out.contains("reference posture q = [0.0000, 0.0000] rad"),
        "{out}"
    );
    assert!(
        out.contains("j1 [-0.2000, 1.4000], j2 [0.0000, 1.5000] rad): 517 sampled postures"),
        "{out}"
    );
    assert!(
        out.contains("R min (m):") && out.contains("R max (m):"),
        "{out}"
    );
    let worst = format!(
        "eq. 9 at the worst posture q = [-0.2000, 1.5000] rad: f_max ≥ f_min · {:.6} = {:.6} N",
        survey.imbalance_range[1],
        5.0 * survey.imbalance_range[1]
    );
    assert!(out.contains(&worst), "{out}");
    assert!(out.contains(&format!(
        "condition number of R: [{:.6}, {:.6}]",
        survey.condition_range[0], survey.condition_range[1]
    )));

    let v: Value = serde_json::from_str(&sinew(&["check", &path, "--json"]).stdout).unwrap();
    let f = &v["fingers"][0];
    assert_eq!(f["posture_dependent"], true);
    assert_eq!(floats(&f["reference_posture"]), [0.0, 0.0]);
    assert_eq!(f["joint_limits"][1], serde_json::json!([0.0, 1.5]));
    let w = &f["workspace"];
    assert_eq!(w["samples"], 517);
    for i in 0..2 {
        let lo = floats(&w["R_min"][i]);
        let hi = floats(&w["R_max"][i]);
        for k in 0..3 {
            close(lo[k], survey.arm_ranges[i][k][0]);
            close(hi[k], survey.arm_ranges[i][k][1]);
        }
    }
    for (got, want) in floats(&w["imbalance"]).iter().zip(survey.imbalance_range) {
        close(*got, want);
    }
    for (got, want) in floats(&w["condition_number"])
        .iter()
        .zip(survey.condition_range)
    {
        close(*got, want);
    }
    assert_eq!(floats(&w["worst_posture"]), [-0.2, 1.5]);
    close(
        w["f_max_required"].as_f64().unwrap(),
        5.0 * survey.imbalance_range[1],
    );

    // Imperial: lengths in inches, forces in pounds; angles stay radians.
    let v: Value =
        serde_json::from_str(&sinew(&["check", &path, "--json", "--units", "imperial"]).stdout)
            .unwrap();
    let w = &v["fingers"][0]["workspace"];
    let lo = floats(&w["R_min"][0]);
    assert!((lo[0] - survey.arm_ranges[0][0][0] / 0.0254).abs() < 1e-12);
    let lbf = sinew_core::units::newtons_to_lbf(5.0 * survey.imbalance_range[1]);
    assert!((w["f_max_required"].as_f64().unwrap() - lbf).abs() < 1e-9);
    assert_eq!(floats(&w["worst_posture"]), [-0.2, 1.5]);
    let imperial = sinew(&["check", &path, "--units", "imperial"]).stdout;
    assert!(imperial.contains("R min (in):"), "{imperial}");

    // A pulley-only hand says so, and has no workspace.
    let r2 = crate::urdf_hands::hands_dir().join("robonaut2/hand.urdf");
    let v: Value =
        serde_json::from_str(&sinew(&["check", &r2.display().to_string(), "--json"]).stdout)
            .unwrap();
    for f in v["fingers"].as_array().unwrap() {
        assert_eq!(f["posture_dependent"], false);
        assert!(f["workspace"].is_null());
    }
}
