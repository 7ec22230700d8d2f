//! sinew-urdf: every hand file in `hands/` loads; the Robonaut-2 hand matches eq. 12; every
//! validation error is reported at its line; several problems are reported together; no
//! truncated or mutated hand file makes the loader panic.

use std::path::{Path, PathBuf};

use sinew_core::fixtures::{R2_INDEX_INTERNAL, r2_index, r2_index_radii};
use sinew_core::units::lbf_to_newtons;
use sinew_core::{BoundsError, ModelError};
use sinew_urdf::{Hand, HandError, LoadError, Problem, TensionGauge, urdf_rs};

/// The repository's `hands/` directory.
pub fn hands_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../hands")
}

/// Every `.urdf` file under `hands/`, sorted.
pub fn hand_files() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        let Ok(entries) = std::fs::read_dir(dir) else {
            return;
        };
        for entry in entries.flatten() {
            let path = entry.path();
            if path.is_dir() {
                walk(&path, out);
            } else if path.extension().is_some_and(|e| e == "urdf") {
                out.push(path);
            }
        }
    }
    let mut out = Vec::new();
    walk(&hands_dir(), &mut out);
    out.sort();
    out
}

#[test]
fn every_hand_file_loads_and_is_consistent() {
    let files = hand_files();
    assert!(
        files.len() >= 4,
        "expected the reference hand and three examples, found {files:?}"
    );
    for path in &files {
        let hand = match Hand::from_file(path) {
            Ok(h) => h,
            Err(e) => panic!("{} does not load:\n{e}", path.display()),
        };
        assert!(!hand.fingers().is_empty(), "{}", path.display());
        let robot = hand.robot();
        for finger in hand.fingers() {
            let n = finger.joints().len();
            let map = finger.map();
            assert_eq!(map.joints(), n);
            assert_eq!(finger.tendons().len(), n + 1);
            assert!(map.a().iter().all(|&a| a > 0.0));
            assert!(map.check_bounds(&finger.bounds()).is_ok());
            assert!(map.inverse_residual() < 1e-9);
            assert_eq!(hand.finger(finger.name()), Some(finger));
            for name in finger.joints() {
                let joint = robot
                    .joints
                    .iter()
                    .find(|j| &j.name == name)
                    .expect("finger joint in the URDF");
                assert!(matches!(
                    joint.joint_type,
                    urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous
                ));
                assert!(joint.mimic.is_none());
            }
        }
    }
}

#[test]
fn robonaut2_index_is_eq_12() {
    let hand = Hand::from_file(hands_dir().join("robonaut2/hand.urdf")).unwrap();
    assert_eq!(hand.name(), "robonaut2_hand");
    let index = hand.finger("index").unwrap();
    assert_eq!(
        index.joints(),
        ["index_yaw", "index_proximal", "index_medial"]
    );
    let names: Vec<&str> = index.tendons().iter().map(|t| t.name()).collect();
    assert_eq!(names, ["index_t1", "index_t2", "index_t3", "index_t4"]);
    let expected = r2_index_radii();
    for i in 0..3 {
        for k in 0..4 {
            assert!(
                (index.map().radii(i)[k] - expected[i][k]).abs() < 1e-12,
                "R[{i}][{k}]"
            );
        }
    }
    assert_eq!(index.map().internal_row(), R2_INDEX_INTERNAL);
    // Same inverse as the built-in fixture.
    let fixture = r2_index();
    for k in 0..4 {
        assert!((index.map().a()[k] - fixture.a()[k]).abs() < 1e-9);
        for j in 0..3 {
            assert!((index.map().a_row(k)[j] - fixture.a_row(k)[j]).abs() < 1e-6);
        }
    }
    // 2 lbf and 40 lbf, rounded to the µN in the file.
    assert!((index.bounds().f_min() - lbf_to_newtons(2.0)).abs() < 1e-6);
    assert!((index.bounds().f_max() - lbf_to_newtons(40.0)).abs() < 1e-6);
    // Assumed tendon parameters are present and non-negative.
    for t in index.tendons() {
        assert!(t.stiffness.is_some_and(|k| k > 0.0));
        assert!(t.conduit_friction.is_some_and(|m| m >= 0.0));
    }
    // The distal joint follows the medial one (Fig. 2); yaw is perpendicular to the pitches.
    let robot = hand.robot();
    let joint = |name: &str| robot.joints.iter().find(|j| j.name == name).unwrap();
    let distal = joint("index_distal");
    assert_eq!(distal.mimic.as_ref().unwrap().joint, "index_medial");
    let yaw = joint("index_yaw").axis.xyz.0;
    for pitch in ["index_proximal", "index_medial", "index_distal"] {
        let p = joint(pitch).axis.xyz.0;
        let dot: f64 = yaw.iter().zip(&p).map(|(a, b)| a * b).sum();
        assert!(dot.abs() < 1e-12, "{pitch} is not perpendicular to yaw");
    }
    // Link lengths (joint offsets along the finger): proximal 45 mm, medial 25 mm.
    assert!((joint("index_medial").origin.xyz.0[0] - 0.045).abs() < 1e-12);
    assert!((joint("index_distal").origin.xyz.0[0] - 0.025).abs() < 1e-12);
}

#[test]
fn example_hands_have_the_documented_shapes() {
    let load = |p: &str| Hand::from_file(hands_dir().join(p)).unwrap();
    let planar = load("examples/planar_2dof.urdf");
    let f = &planar.fingers()[0];
    assert_eq!((f.joints().len(), f.tendons().len()), (2, 3));
    assert!(!f.map().is_balanced());
    let balanced = load("examples/balanced_3dof.urdf");
    let f = &balanced.fingers()[0];
    assert_eq!((f.joints().len(), f.tendons().len()), (3, 4));
    assert!(f.map().is_balanced());
    let thumb = load("examples/thumb_4dof.urdf");
    let f = thumb.finger("thumb").unwrap();
    assert_eq!((f.joints().len(), f.tendons().len()), (4, 5));
    assert!(f.tendons().iter().all(|t| t.stiffness.is_none()));
}

/// `grasp/hand.urdf` (grasp/README.md): two three-joint fingers and a two-joint thumb, all
/// balanced, each joint able to take at least 0.1 N·m alone within the bounds; a collision
/// shape (box or cylinder) on the palm and on every phalanx, and physically valid inertias.
#[test]
fn grasp_hand_has_the_documented_shape() {
    use sinew_core::{Method, TensionDistributor};
    let hand = Hand::from_file(hands_dir().join("grasp/hand.urdf")).unwrap();
    assert_eq!(hand.name(), "grasp_hand");
    let shapes: Vec<(&str, usize, usize)> = hand
        .fingers()
        .iter()
        .map(|f| (f.name(), f.joints().len(), f.tendons().len()))
        .collect();
    assert_eq!(shapes, [("index", 3, 4), ("middle", 3, 4), ("thumb", 2, 3)]);
    for f in hand.fingers() {
        let (map, b) = (f.map(), f.bounds());
        assert!(map.is_balanced(), "{}", f.name());
        assert!((map.required_f_max(b.f_min()) - b.f_min()).abs() < 1e-9);
        let dist = TensionDistributor::new(map, b, Method::Exact).unwrap();
        for j in 0..f.joints().len() {
            let mut tau = vec![0.0; f.joints().len()];
            tau[j] = 0.1;
            let out = dist.distribute(&tau).unwrap();
            assert!(
                out.alpha >= 1.0 - 1e-9,
                "{} joint {j}: α {}",
                f.name(),
                out.alpha
            );
        }
    }
    for link in &hand.robot().links {
        if link.inertial.mass.value == 0.0 {
            continue; // the massless fingertip frames
        }
        assert!(!link.visual.is_empty(), "{}", link.name);
        assert!(
            !link.collision.is_empty()
                && link.collision.iter().all(|c| matches!(
                    c.geometry,
                    urdf_rs::Geometry::Box { .. } | urdf_rs::Geometry::Cylinder { .. }
                )),
            "{}: no box or cylinder collision",
            link.name
        );
        let i = &link.inertial.inertia;
        let (a, b, c) = (i.ixx, i.iyy, i.izz);
        assert!(
            a > 0.0 && b > 0.0 && c > 0.0 && a + b >= c && b + c >= a && a + c >= b,
            "{}: inertia ({a}, {b}, {c})",
            link.name
        );
    }
}

// ---------------------------------------------------------------------------------------
// Error paths. Each bad hand is a small inline URDF; the expected line is found from a
// needle in the text, so each assertion checks the reported position.

const FILE: &str = "test.urdf";

/// Links and joints shared by the inline hands: j1, j2 revolute, jc continuous, jf fixed,
/// jm a mimic of j2, jp prismatic.
const KINEMATICS: &str = r#"  <link name="base"/>
  <link name="l1"/>
  <link name="l2"/>
  <link name="l3"/>
  <link name="l4"/>
  <link name="l5"/>
  <link name="l6"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 1 0"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><axis xyz="0 1 0"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint>
  <joint name="jc" type="continuous"><parent link="l2"/><child link="l3"/><axis xyz="0 1 0"/></joint>
  <joint name="jf" type="fixed"><parent link="l3"/><child link="l4"/></joint>
  <joint name="jm" type="revolute"><parent link="l4"/><child link="l5"/><axis xyz="0 1 0"/><limit lower="0" upper="1" effort="1" velocity="1"/><mimic joint="j2"/></joint>
  <joint name="jp" type="prismatic"><parent link="l5"/><child link="l6"/><axis xyz="1 0 0"/><limit lower="0" upper="0.01" effort="1" velocity="1"/></joint>
"#;

/// A valid planar finger over j1, j2 (R = [[.01, -.01, 0], [.008, .008, -.012]]).
const TENDONS: &str = r#"    <sinew:tendon name="t1"><sinew:route joint="j1" radius="0.010"/><sinew:route joint="j2" radius="0.008"/></sinew:tendon>
    <sinew:tendon name="t2"><sinew:route joint="j1" radius="-0.010"/><sinew:route joint="j2" radius="0.008"/></sinew:tendon>
    <sinew:tendon name="t3"><sinew:route joint="j2" radius="-0.012"/></sinew:tendon>
"#;

const TENSION: &str = r#"    <sinew:tension min="5" max="100"/>
"#;

fn robot(body: &str) -> String {
    format!(
        "<?xml version=\"1.0\"?>\n<robot name=\"t\" xmlns:sinew=\"urn:sinew:tendon:1\">\n{KINEMATICS}{body}</robot>\n"
    )
}

fn finger(name: &str, joints: &str, inner: &str) -> String {
    format!("  <sinew:finger name=\"{name}\" joints=\"{joints}\">\n{inner}  </sinew:finger>\n")
}

fn good_finger() -> String {
    finger("f", "j1 j2", &format!("{TENSION}{TENDONS}"))
}

/// 1-based line of the first line containing `needle` (panics if absent: a test bug).
fn line_of(text: &str, needle: &str) -> u32 {
    let i = text
        .lines()
        .position(|l| l.contains(needle))
        .unwrap_or_else(|| panic!("needle {needle:?} not in the test text"));
    i as u32 + 1
}

fn problems(text: &str) -> Vec<LoadError> {
    match Hand::from_str(text, FILE) {
        Ok(_) => panic!("expected the hand to be rejected:\n{text}"),
        Err(HandError::Invalid { problems }) => {
            assert!(!problems.is_empty());
            problems
        }
        Err(e) => panic!("unexpected error kind: {e}"),
    }
}

/// Asserts that loading `text` reports a problem matching `pred` on the line of `needle`.
fn expect(text: &str, needle: &str, pred: impl Fn(&Problem) -> bool) -> LoadError {
    let line = line_of(text, needle);
    let all = problems(text);
    match all.iter().find(|p| pred(&p.problem)) {
        Some(p) => {
            assert_eq!(p.location.file, FILE);
            assert_eq!(
                p.location.line, line,
                "wrong line for {p}; all problems:\n{all:#?}"
            );
            assert!(p.location.column >= 1);
            p.clone()
        }
        None => panic!("no matching problem; got:\n{all:#?}"),
    }
}

#[test]
fn the_inline_base_hand_is_valid() {
    let hand = Hand::from_str(&robot(&good_finger()), FILE).unwrap();
    assert_eq!(hand.fingers().len(), 1);
    assert_eq!(hand.finger("f").unwrap().map().radii(0), [0.01, -0.01, 0.0]);
}

#[test]
fn malformed_xml_is_located() {
    let text = robot("  <link name=\"bad\"></joint>\n");
    let p = expect(&text, "name=\"bad\"", |p| {
        matches!(p, Problem::MalformedXml { .. })
    });
    assert!(p.to_string().starts_with("test.urdf:"));
    // An undeclared prefix is malformed too.
    let text = "<robot name=\"x\">\n  <sinew:finger name=\"f\"/>\n</robot>\n";
    expect(text, "sinew:finger", |p| {
        matches!(p, Problem::MalformedXml { .. })
    });
}

#[test]
fn root_must_be_robot() {
    let text = "<?xml version=\"1.0\"?>\n<hand name=\"x\"/>\n";
    expect(
        text,
        "<hand",
        |p| matches!(p, Problem::NotARobot { found } if found == "hand"),
    );
}

#[test]
fn urdf_rs_rejections_are_reported_at_robot() {
    let text = robot(&format!(
        "  <joint name=\"jx\" type=\"hinge\"><parent link=\"base\"/><child link=\"l1\"/></joint>\n{}",
        good_finger()
    ));
    expect(&text, "<robot", |p| matches!(p, Problem::Urdf { .. }));
}

#[test]
fn duplicate_links_and_joints() {
    let text = robot(&format!("  <link name=\"l2\"/>\n{}", good_finger()));
    // The duplicate is the second `<link name="l2"/>`.
    let line = text
        .lines()
        .enumerate()
        .filter(|(_, l)| l.contains("<link name=\"l2\"/>"))
        .nth(1)
        .map(|(i, _)| i as u32 + 1)
        .unwrap();
    let all = problems(&text);
    let p = all
        .iter()
        .find(|p| matches!(&p.problem, Problem::DuplicateLink { name, first_line } if name == "l2" && *first_line == line_of(&text, "<link name=\"l2\"/>")))
        .expect("duplicate link reported");
    assert_eq!(p.location.line, line);

    let text = robot(&format!(
        "  <joint name=\"j1\" type=\"fixed\"><parent link=\"base\"/><child link=\"l6\"/></joint> <!-- dup -->\n{}",
        good_finger()
    ));
    expect(
        &text,
        "<!-- dup -->",
        |p| matches!(p, Problem::DuplicateJoint { name, .. } if name == "j1"),
    );
}

#[test]
fn dangling_links_and_mimic_targets() {
    let text = robot(&format!(
        "  <joint name=\"jx\" type=\"fixed\">\n    <parent link=\"nowhere\"/>\n    <child link=\"void\"/>\n  </joint>\n  <joint name=\"jy\" type=\"revolute\"><parent link=\"base\"/><child link=\"l1\"/><limit effort=\"1\" velocity=\"1\"/>\n    <mimic joint=\"ghost\"/></joint>\n{}",
        good_finger()
    ));
    expect(
        &text,
        "nowhere",
        |p| matches!(p, Problem::DanglingLink { role: "parent", link, .. } if link == "nowhere"),
    );
    expect(
        &text,
        "void",
        |p| matches!(p, Problem::DanglingLink { role: "child", link, .. } if link == "void"),
    );
    expect(
        &text,
        "ghost",
        |p| matches!(p, Problem::DanglingMimic { target, .. } if target == "ghost"),
    );
}

/// A predicate on a problem.
type Check = fn(&Problem) -> bool;

#[test]
fn finger_joint_problems() {
    let cases: [(&str, Check); 6] = [
        (
            "j1 nope",
            |p| matches!(p, Problem::UnknownFingerJoint { joint, candidates, .. } if joint == "nope" && candidates.contains("j1")),
        ),
        (
            "j1 j1",
            |p| matches!(p, Problem::JointListedTwice { joint, .. } if joint == "j1"),
        ),
        (
            "j1 jf",
            |p| matches!(p, Problem::WrongJointType { joint, joint_type, .. } if joint == "jf" && joint_type == "fixed"),
        ),
        (
            "j1 jp",
            |p| matches!(p, Problem::WrongJointType { joint_type, .. } if joint_type == "prismatic"),
        ),
        (
            "j1 jm",
            |p| matches!(p, Problem::MimicJoint { joint, mimicked, .. } if joint == "jm" && mimicked == "j2"),
        ),
        ("", |p| matches!(p, Problem::NoJoints { .. })),
    ];
    for (joints, pred) in cases {
        let text = robot(&finger("f", joints, &format!("{TENSION}{TENDONS}")));
        expect(&text, "<sinew:finger", pred);
    }
    // A continuous joint is allowed.
    let text = robot(&finger(
        "f",
        "j1 jc",
        &format!("{TENSION}{}", TENDONS.replace("\"j2\"", "\"jc\"")),
    ));
    assert!(Hand::from_str(&text, FILE).is_ok());
    // Nine joints: more than the core supports.
    let text = robot(&finger(
        "f",
        "j1 j2 a b c d e f g",
        &format!("{TENSION}{TENDONS}"),
    ));
    expect(&text, "<sinew:finger", |p| {
        matches!(p, Problem::TooManyJoints { joints: 9, .. })
    });
}

#[test]
fn a_joint_belongs_to_one_finger() {
    let second = "  <sinew:finger name=\"g\" joints=\"j2 jc\"> <!-- second -->\n".to_owned()
        + TENSION
        + &TENDONS
            .replace("name=\"t", "name=\"u")
            .replace("\"j1\"", "\"jc\"")
        + "  </sinew:finger>\n";
    let text = robot(&format!("{}{second}", good_finger()));
    expect(
        &text,
        "<!-- second -->",
        |p| matches!(p, Problem::JointInTwoFingers { joint, other, .. } if joint == "j2" && other == "f"),
    );
}

#[test]
fn route_problems() {
    let bad_joint = TENDONS.replace(
        "<sinew:route joint=\"j2\" radius=\"-0.012\"/>",
        "<sinew:route joint=\"j2\" radius=\"-0.012\"/><sinew:route joint=\"jc\" radius=\"0.001\"/>",
    );
    let text = robot(&finger("f", "j1 j2", &format!("{TENSION}{bad_joint}")));
    expect(
        &text,
        "joint=\"jc\" radius=\"0.001\"",
        |p| matches!(p, Problem::UnknownRouteJoint { joint, tendon, .. } if joint == "jc" && tendon == "t3"),
    );
    let twice = TENDONS.replace(
        "<sinew:route joint=\"j2\" radius=\"-0.012\"/>",
        "<sinew:route joint=\"j2\" radius=\"-0.012\"/><sinew:route joint=\"j2\" radius=\"-0.001\"/>",
    );
    let text = robot(&finger("f", "j1 j2", &format!("{TENSION}{twice}")));
    expect(
        &text,
        "-0.001",
        |p| matches!(p, Problem::DuplicateRoute { joint, .. } if joint == "j2"),
    );
    for bad in ["nan", "abc", "inf", "", "1e999"] {
        let text = robot(&finger(
            "f",
            "j1 j2",
            &format!(
                "{TENSION}{}",
                TENDONS.replace("radius=\"-0.012\"", &format!("radius=\"{bad}\""))
            ),
        ));
        expect(
            &text,
            "name=\"t3\"",
            |p| matches!(p, Problem::InvalidNumber { attribute, value, .. } if attribute == "radius" && value == bad),
        );
    }
    // A joint no tendon routes over.
    let text = robot(&finger(
        "f",
        "j1 j2 jc",
        &format!(
            "{TENSION}{TENDONS}    <sinew:tendon name=\"t4\"><sinew:route joint=\"j1\" radius=\"0.001\"/></sinew:tendon>\n"
        ),
    ));
    expect(
        &text,
        "<sinew:finger",
        |p| matches!(p, Problem::UnroutedJoint { joint, .. } if joint == "jc"),
    );
}

#[test]
fn tendon_count_and_names() {
    let two = TENDONS.replace(
        "    <sinew:tendon name=\"t3\"><sinew:route joint=\"j2\" radius=\"-0.012\"/></sinew:tendon>\n",
        "",
    );
    let text = robot(&finger("f", "j1 j2", &format!("{TENSION}{two}")));
    expect(&text, "<sinew:finger", |p| {
        matches!(
            p,
            Problem::TendonCount {
                joints: 2,
                tendons: 2,
                expected: 3,
                ..
            }
        )
    });
    let dup = TENDONS.replace("name=\"t3\"", "name=\"t1\"");
    let text = robot(&finger("f", "j1 j2", &format!("{TENSION}{dup}")));
    expect(
        &text,
        "-0.012",
        |p| matches!(p, Problem::DuplicateTendon { name, first_line } if name == "t1" && *first_line == line_of(&text, "name=\"t1\"")),
    );
    // Duplicate finger names (on a second finger over other joints).
    let second = "  <sinew:finger name=\"f\" joints=\"jc\"> <!-- again -->\n".to_owned()
        + TENSION
        + "    <sinew:tendon name=\"u1\"><sinew:route joint=\"jc\" radius=\"0.005\"/></sinew:tendon>\n"
        + "    <sinew:tendon name=\"u2\"><sinew:route joint=\"jc\" radius=\"-0.005\"/></sinew:tendon>\n"
        + "  </sinew:finger>\n";
    let text = robot(&format!("{}{second}", good_finger()));
    expect(
        &text,
        "<!-- again -->",
        |p| matches!(p, Problem::DuplicateFinger { name, .. } if name == "f"),
    );
    // The same second finger under another name is fine: two fingers, each its own n.
    let text = robot(&format!(
        "{}{}",
        good_finger(),
        second.replace("name=\"f\"", "name=\"g\"")
    ));
    let hand = Hand::from_str(&text, FILE).unwrap();
    assert_eq!(hand.fingers().len(), 2);
    assert_eq!(hand.finger("g").unwrap().joints().len(), 1);
}

#[test]
fn bound_problems() {
    let with = |tension: &str| {
        robot(&finger(
            "f",
            "j1 j2",
            &format!("    {tension} <!-- T -->\n{TENDONS}"),
        ))
    };
    let text = with("<sinew:tension min=\"-1\" max=\"100\"/>");
    expect(&text, "<!-- T -->", |p| {
        matches!(
            p,
            Problem::Bounds {
                source: BoundsError::NegativeMin { .. },
                ..
            }
        )
    });
    let text = with("<sinew:tension min=\"50\" max=\"50\"/>");
    expect(&text, "<!-- T -->", |p| {
        matches!(
            p,
            Problem::Bounds {
                source: BoundsError::MaxNotAboveMin { .. },
                ..
            }
        )
    });
    // The planar finger's eq. 9 factor is 4/3: f_min = 30 needs f_max ≥ 40.
    let text = with("<sinew:tension min=\"30\" max=\"35\"/>");
    let p = expect(&text, "<!-- T -->", |p| {
        matches!(
            p,
            Problem::Bounds {
                source: BoundsError::BelowExistenceBound { .. },
                ..
            }
        )
    });
    let Problem::Bounds {
        source: BoundsError::BelowExistenceBound { required, .. },
        ..
    } = p.problem
    else {
        unreachable!()
    };
    assert!((required - 40.0).abs() < 1e-9);
    assert!(p.to_string().contains("at least 40"));
    for (tension, attr) in [
        ("<sinew:tension min=\"NaN\" max=\"100\"/>", "min"),
        ("<sinew:tension min=\"1\" max=\"lots\"/>", "max"),
        ("<sinew:tension min=\"1\" max=\"inf\"/>", "max"),
    ] {
        let text = with(tension);
        expect(
            &text,
            "<!-- T -->",
            |p| matches!(p, Problem::InvalidNumber { attribute, .. } if attribute == attr),
        );
    }
    let text = with("<sinew:tension max=\"100\"/>");
    expect(&text, "<!-- T -->", |p| {
        matches!(
            p,
            Problem::MissingAttribute {
                attribute: "min",
                ..
            }
        )
    });
    let text = robot(&finger("f", "j1 j2", TENDONS));
    expect(&text, "<sinew:finger", |p| {
        matches!(p, Problem::MissingTension { .. })
    });
    let text = with(
        "<sinew:tension min=\"1\" max=\"100\"/>\n    <sinew:tension min=\"2\" max=\"90\"/> <!-- again -->",
    );
    expect(&text, "<!-- again -->", |p| {
        matches!(p, Problem::RepeatedElement { .. })
    });
}

#[test]
fn model_problems_from_the_core() {
    // Rank-deficient: joint 2's row is twice joint 1's.
    let tendons = r#"    <sinew:tendon name="t1"><sinew:route joint="j1" radius="0.010"/><sinew:route joint="j2" radius="0.020"/></sinew:tendon>
    <sinew:tendon name="t2"><sinew:route joint="j1" radius="-0.010"/><sinew:route joint="j2" radius="-0.020"/></sinew:tendon>
    <sinew:tendon name="t3"><sinew:route joint="j1" radius="0.005"/><sinew:route joint="j2" radius="0.010"/></sinew:tendon>
"#;
    let text = robot(&finger("f", "j1 j2", &format!("{TENSION}{tendons}")));
    expect(&text, "<sinew:finger", |p| {
        matches!(
            p,
            Problem::Model {
                source: ModelError::RankDeficient { .. },
                ..
            }
        )
    });
    // Not tendon-controllable: t3 pulls both joints the same way as t1, nothing opposes j2.
    let tendons = r#"    <sinew:tendon name="t1"><sinew:route joint="j1" radius="0.010"/><sinew:route joint="j2" radius="0.008"/></sinew:tendon>
    <sinew:tendon name="t2"><sinew:route joint="j1" radius="-0.010"/></sinew:tendon>
    <sinew:tendon name="t3"><sinew:route joint="j1" radius="0.004"/><sinew:route joint="j2" radius="0.010"/></sinew:tendon>
"#;
    let text = robot(&finger("f", "j1 j2", &format!("{TENSION}{tendons}")));
    let all = problems(&text);
    let p = all
        .iter()
        .find(|p| {
            matches!(
                p.problem,
                Problem::NotTendonControllable {
                    source: ModelError::NotTendonControllable { .. },
                    ..
                }
            )
        })
        .expect("not tendon-controllable");
    // Reported at the offending tendon's element, named by its name.
    let Problem::NotTendonControllable {
        tendon: name,
        source: ModelError::NotTendonControllable { tendon, .. },
        ..
    } = &p.problem
    else {
        unreachable!()
    };
    assert_eq!(name, &format!("t{}", tendon + 1));
    assert!(p.to_string().contains(&format!("tendon `{name}`")), "{p}");
    assert_eq!(
        p.location.line,
        line_of(&text, &format!("name=\"t{}\"", tendon + 1))
    );
    // W in the row space of R: P singular.
    let text = robot(&finger(
        "f",
        "j1 j2",
        &format!("{TENSION}{TENDONS}    <sinew:internal weights=\"0.01 -0.01 0\"/>\n"),
    ));
    expect(&text, "<sinew:internal", |p| {
        matches!(
            p,
            Problem::Model {
                source: ModelError::SingularP { .. },
                ..
            }
        )
    });
    // W pointing against the null vector: a negative.
    let text = robot(&finger(
        "f",
        "j1 j2",
        &format!("{TENSION}{TENDONS}    <sinew:internal weights=\"-1 -1 -1\"/>\n"),
    ));
    expect(&text, "<sinew:internal", |p| {
        matches!(
            p,
            Problem::Model {
                source: ModelError::NonPositiveInternal { .. },
                ..
            }
        )
    });
    // Wrong length and a non-number.
    let text = robot(&finger(
        "f",
        "j1 j2",
        &format!("{TENSION}{TENDONS}    <sinew:internal weights=\"1 1\"/>\n"),
    ));
    expect(&text, "<sinew:internal", |p| {
        matches!(
            p,
            Problem::InternalLength {
                len: 2,
                expected: 3,
                ..
            }
        )
    });
    let text = robot(&finger(
        "f",
        "j1 j2",
        &format!("{TENSION}{TENDONS}    <sinew:internal weights=\"1 x 1\"/>\n"),
    ));
    expect(
        &text,
        "<sinew:internal",
        |p| matches!(p, Problem::InvalidNumber { value, .. } if value == "x"),
    );
    // A valid explicit W is kept as given.
    let text = robot(&finger(
        "f",
        "j1 j2",
        &format!("{TENSION}{TENDONS}    <sinew:internal weights=\"1 1 1\"/>\n"),
    ));
    let hand = Hand::from_str(&text, FILE).unwrap();
    assert_eq!(hand.fingers()[0].map().internal_row(), [1.0, 1.0, 1.0]);
}

#[test]
fn optional_tendon_parameters() {
    let with = |attrs: &str| {
        robot(&finger(
            "f",
            "j1 j2",
            &format!(
                "{TENSION}{}",
                TENDONS.replace("name=\"t2\"", &format!("name=\"t2\" {attrs}"))
            ),
        ))
    };
    let text =
        with("stiffness=\"15000\" damping=\"2.5\" conduit_friction=\"0.12\" wrap_angle=\"1.5\"");
    let hand = Hand::from_str(&text, FILE).unwrap();
    let t = &hand.fingers()[0].tendons();
    assert_eq!(t[1].stiffness, Some(15000.0));
    assert_eq!(t[1].damping, Some(2.5));
    assert_eq!(t[1].conduit_friction, Some(0.12));
    assert_eq!(t[1].wrap_angle, Some(1.5));
    assert_eq!(
        (
            t[0].stiffness,
            t[0].damping,
            t[0].conduit_friction,
            t[0].wrap_angle
        ),
        (None, None, None, None)
    );
    for attr in ["stiffness", "damping", "conduit_friction", "wrap_angle"] {
        let text = with(&format!("{attr}=\"-1\""));
        expect(
            &text,
            "name=\"t2\"",
            |p| matches!(p, Problem::NegativeValue { attribute, tendon, .. } if *attribute == attr && tendon == "t2"),
        );
        let text = with(&format!("{attr}=\"NaN\""));
        expect(
            &text,
            "name=\"t2\"",
            |p| matches!(p, Problem::InvalidNumber { attribute, .. } if attribute == attr),
        );
    }
}

/// `gauge_offset` (N, signed, default 0): parsed, negative allowed, a non-number or a
/// non-finite one an error at its line and column.
#[test]
fn the_gauge_offset_attribute() {
    let with = |attrs: &str| {
        robot(&finger(
            "f",
            "j1 j2",
            &format!(
                "{TENSION}{}",
                TENDONS.replace("name=\"t2\"", &format!("name=\"t2\" {attrs}"))
            ),
        ))
    };
    let hand = Hand::from_str(&with("gauge_offset=\"-0.375\""), FILE).unwrap();
    let t = hand.fingers()[0].tendons();
    assert_eq!(t[1].gauge_offset, Some(-0.375));
    assert_eq!(t[1].gauge_offset_or_default(), -0.375);
    assert_eq!(t[0].gauge_offset, None);
    assert_eq!(
        t[0].gauge_offset_or_default(),
        sinew_urdf::DEFAULT_GAUGE_OFFSET
    );
    assert_eq!(sinew_urdf::DEFAULT_GAUGE_OFFSET, 0.0);
    for bad in ["NaN", "inf", "-inf", "0.2 N", ""] {
        let text = with(&format!("gauge_offset=\"{bad}\""));
        let p = expect(
            &text,
            "name=\"t2\"",
            |p| matches!(p, Problem::InvalidNumber { attribute, value, .. } if attribute == "gauge_offset" && value == bad),
        );
        let line = text.lines().nth(p.location.line as usize - 1).unwrap();
        let column = line.find("gauge_offset").unwrap() + 1;
        assert_eq!(p.location.column as usize, column, "{p}");
        assert!(p.to_string().contains("gauge_offset"), "{p}");
    }
}

#[test]
fn the_tension_gauge_attribute() {
    let gauged = |value: &str| {
        robot(&good_finger().replace(
            "joints=\"j1 j2\"",
            &format!("joints=\"j1 j2\" tension_gauge=\"{value}\""),
        ))
    };
    // Absent: the file does not say.
    let hand = Hand::from_str(&robot(&good_finger()), FILE).unwrap();
    assert_eq!(hand.fingers()[0].tension_gauge(), None);
    for g in TensionGauge::ALL {
        let hand = Hand::from_str(&gauged(g.name()), FILE).unwrap();
        assert_eq!(hand.fingers()[0].tension_gauge(), Some(g));
    }
    // Anything else is refused at the attribute, naming the allowed words.
    let err = expect(
        &gauged("palm"),
        "tension_gauge=",
        |p| matches!(p, Problem::InvalidChoice { attribute: "tension_gauge", value, .. } if value == "palm"),
    );
    let text = gauged("palm");
    let column = text
        .lines()
        .nth(err.location.line as usize - 1)
        .unwrap()
        .find("tension_gauge")
        .unwrap()
        + 1;
    assert_eq!(err.location.column as usize, column);
    let message = err.to_string();
    assert!(message.contains("\"actuator\" or \"finger\""), "{message}");
}

#[test]
fn unknown_attributes_and_misplaced_elements() {
    let text = robot(&finger(
        "f",
        "j1 j2",
        &format!(
            "{TENSION}{}",
            TENDONS.replace("radius=\"-0.012\"", "radious=\"-0.012\"")
        ),
    ));
    expect(
        &text,
        "radious",
        |p| matches!(p, Problem::UnknownAttribute { attribute, .. } if attribute == "radious"),
    );
    expect(&text, "radious", |p| {
        matches!(
            p,
            Problem::MissingAttribute {
                attribute: "radius",
                ..
            }
        )
    });
    let text = robot(&finger(
        "f",
        "j1 j2",
        &format!("{TENSION}{TENDONS}    <sinew:tendons/>\n    <joint name=\"inner\"/>\n"),
    ));
    expect(
        &text,
        "<sinew:tendons/>",
        |p| matches!(p, Problem::UnexpectedElement { element, .. } if element == "sinew:tendons"),
    );
    expect(
        &text,
        "name=\"inner\"",
        |p| matches!(p, Problem::UnexpectedElement { element, .. } if element == "joint"),
    );
    let text = robot(&format!(
        "{}  <link name=\"lx\"><sinew:route joint=\"j1\" radius=\"1\"/></link>\n",
        good_finger()
    ));
    expect(
        &text,
        "name=\"lx\"",
        |p| matches!(p, Problem::UnexpectedElement { element, .. } if element == "sinew:route"),
    );
}

#[test]
fn hands_without_fingers() {
    let text = robot("");
    expect(
        &text,
        "<robot",
        |p| matches!(p, Problem::NoFingers { hint } if hint.is_empty()),
    );
    let text = robot(&good_finger().replace("sinew:", "s:")).replace(
        "xmlns:sinew=\"urn:sinew:tendon:1\"",
        "xmlns:sinew=\"urn:sinew:tendon:1\" xmlns:s=\"urn:sinew:tendon:2\"",
    );
    expect(
        &text,
        "<robot",
        |p| matches!(p, Problem::NoFingers { hint } if hint.contains("urn:sinew:tendon:2")),
    );
}

#[test]
fn all_problems_are_reported_in_file_order() {
    let body = format!(
        "  <link name=\"l1\"/>\n{}",
        finger(
            "f",
            "j1 j2",
            &format!(
                "    <sinew:tension min=\"-3\" max=\"100\"/>\n{}",
                TENDONS.replace("radius=\"-0.012\"", "radius=\"oops\"")
            )
        )
    );
    let text = robot(&body);
    let all = problems(&text);
    assert!(all.len() >= 3, "{all:#?}");
    assert!(
        all.iter()
            .any(|p| matches!(p.problem, Problem::DuplicateLink { .. }))
    );
    assert!(all.iter().any(|p| matches!(
        p.problem,
        Problem::Bounds {
            source: BoundsError::NegativeMin { .. },
            ..
        }
    )));
    assert!(
        all.iter()
            .any(|p| matches!(&p.problem, Problem::InvalidNumber { value, .. } if value == "oops"))
    );
    let lines: Vec<u32> = all.iter().map(|p| p.location.line).collect();
    assert!(lines.windows(2).all(|w| w[0] <= w[1]), "{lines:?}");
    // Display: one `PATH:LINE:COL: error: …` line per problem.
    let err = Hand::from_str(&text, FILE).unwrap_err();
    let shown = err.to_string();
    assert_eq!(shown.lines().count(), all.len());
    for (line, p) in shown.lines().zip(&all) {
        let prefix = format!("{FILE}:{}:{}: error: ", p.location.line, p.location.column);
        assert!(line.starts_with(&prefix), "{line}");
    }
}

#[test]
fn absurd_nesting_is_refused_not_a_crash() {
    // urdf-rs recurses per level; 100 000 levels would overflow the stack (an abort, worse
    // than a panic). The loader refuses it at the first element beyond the limit.
    let depth = 100_000;
    let text = format!(
        "<robot name=\"r\" xmlns:sinew=\"urn:sinew:tendon:1\">\n{}{}\n</robot>\n",
        "<a>".repeat(depth),
        "</a>".repeat(depth)
    );
    let all = problems(&text);
    let p = all
        .iter()
        .find(|p| matches!(p.problem, Problem::TooDeep { .. }))
        .expect("too deep");
    assert_eq!(p.location.line, 2);
    // The element at depth MAX_DEPTH + 1 (robot is level 1, the first <a> level 2).
    assert_eq!(
        p.location.column as usize,
        1 + 3 * (sinew_urdf::MAX_DEPTH - 1)
    );
}

#[test]
fn unreadable_files_are_io_errors() {
    let err = Hand::from_file(hands_dir().join("no/such/hand.urdf")).unwrap_err();
    assert!(matches!(err, HandError::Io { .. }));
    assert!(err.problems().is_empty());
    assert!(err.to_string().contains("hand.urdf: error: cannot read"));
}

// ---------------------------------------------------------------------------------------
// Fuzz-style: truncated and mutated copies of every hand file must not panic the loader.

/// xorshift64: deterministic, no dependency.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

#[test]
fn truncated_and_mutated_hand_files_never_panic() {
    const PIECES: [&str; 22] = [
        "<",
        ">",
        "\"",
        "/",
        "-",
        "0",
        "NaN",
        "inf",
        "1e308",
        " ",
        "</sinew:tendon>",
        "<sinew:tendon name=\"z\">",
        "<sinew:route joint=\"index_yaw\" radius=\"1\"/>",
        "&",
        "&amp;",
        "joint",
        "<!--",
        "-->",
        "é",
        "sinew:",
        "<mimic joint=\"x\"/>",
        "<link name=\"palm\"/>",
    ];
    let mut rng = Rng(0x5eed_cafe_f00d_1234);
    let (mut tried, mut rejected) = (0usize, 0usize);
    for path in hand_files() {
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(Hand::from_str(&text, "orig").is_ok());
        let bytes = text.as_bytes();
        // Every truncation at a stride (lossy UTF-8 at the cut).
        for cut in (0..bytes.len()).step_by(11) {
            let s = String::from_utf8_lossy(&bytes[..cut]);
            tried += 1;
            rejected += usize::from(Hand::from_str(&s, "cut").is_err());
        }
        // Random deletions, insertions and byte replacements.
        for _ in 0..600 {
            let mut b = bytes.to_vec();
            for _ in 0..1 + rng.below(4) {
                let pos = rng.below(b.len().max(1));
                match rng.below(3) {
                    0 => {
                        let end = (pos + rng.below(24)).min(b.len());
                        b.drain(pos..end);
                    }
                    1 => {
                        let piece = PIECES[rng.below(PIECES.len())];
                        b.splice(pos..pos, piece.bytes());
                    }
                    _ if !b.is_empty() => {
                        b[pos] = b" <>\"=/0123456789.-abz"[rng.below(21)];
                    }
                    _ => {}
                }
            }
            let s = String::from_utf8_lossy(&b);
            tried += 1;
            if let Err(e) = Hand::from_str(&s, "mutant") {
                rejected += 1;
                // Every reported problem has a position inside the text.
                for p in e.problems() {
                    assert!(p.location.line >= 1 && p.location.column >= 1);
                    assert!(p.location.line as usize <= s.lines().count().max(1) + 1);
                }
            }
        }
    }
    assert!(tried > 2000);
    // Truncations of a file can only load once the whole file is there.
    assert!(rejected > tried / 2, "{rejected} of {tried} rejected");
}

/// Issue "Hardening": with CR-only line endings every position was on line 1; lines now end
/// at `\n`, `\r\n` or a lone `\r` alike.
#[test]
fn positions_count_lines_with_any_line_ending() {
    for eol in ["\n", "\r\n", "\r"] {
        let text = [
            r#"<?xml version="1.0"?>"#,
            r#"<robot name="r" xmlns:sinew="urn:sinew:tendon:1">"#,
            r#"<link name="base"/>"#,
            r#"<sinew:finger name="f" joints="nope">"#,
            r#"</sinew:finger>"#,
            r#"</robot>"#,
        ]
        .join(eol);
        let Err(HandError::Invalid { problems }) = Hand::from_str(&text, "eol.urdf") else {
            panic!("accepted with {eol:?}");
        };
        let l = &problems[0].location;
        assert_eq!((l.line, l.column), (4, 24), "{eol:?}: {problems:?}");
    }
}

/// Issue "Hardening": a device, FIFO or directory given as a hand file blocked or read
/// forever; UTF-16 and other non-UTF-8 files said only "stream did not contain valid UTF-8".
#[test]
fn only_regular_utf8_files_are_read_and_bad_ones_are_named() {
    for path in ["/dev/urandom", "/dev/null", "/"] {
        if std::path::Path::new(path).exists() {
            let err = Hand::from_file(path).unwrap_err();
            assert!(matches!(err, HandError::Io { .. }));
            assert!(err.to_string().contains("not a regular file"), "{err}");
        }
    }
    let dir = std::env::temp_dir().join(format!("sinew-encoding-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (bytes, want) in [
        (&b"\xff\xfe<\x00r\x00"[..], "UTF-16"),
        (&b"<robot>\xe9</robot>"[..], "byte 7"),
    ] {
        let path = dir.join("bad.urdf");
        std::fs::write(&path, bytes).unwrap();
        let err = Hand::from_file(&path).unwrap_err().to_string();
        assert!(err.contains(want), "{err}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// Issue "Hardening": a missing `xmlns:sinew` declaration said only "unknown namespace
/// prefix 'sinew'".
#[test]
fn an_undeclared_sinew_prefix_says_what_to_declare() {
    let text = std::fs::read_to_string(format!(
        "{}/../hands/examples/planar_2dof.urdf",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
    .replace(r#" xmlns:sinew="urn:sinew:tendon:1""#, "");
    let err = Hand::from_str(&text, "nons.urdf").unwrap_err().to_string();
    assert!(err.contains(r#"xmlns:sinew="urn:sinew:tendon:1""#), "{err}");
}

/// Issue "Hardening": a zero or NaN `<axis>` was silently replaced by the x axis; the loader
/// (and so `check`) reports it at the axis element.
#[test]
fn a_zero_or_nan_axis_is_reported_at_the_axis() {
    let good = std::fs::read_to_string(format!(
        "{}/../hands/examples/planar_2dof.urdf",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap();
    for bad in ["0 0 0", "NaN 1 0", "1 0", "x y z"] {
        let text = good.replacen(
            r#"<axis xyz="0 1 0"/>"#,
            &format!(r#"<axis xyz="{bad}"/>"#),
            1,
        );
        let Err(HandError::Invalid { problems }) = Hand::from_str(&text, "axis.urdf") else {
            panic!("axis {bad:?} accepted");
        };
        let p = problems
            .iter()
            .find(|p| matches!(p.problem, Problem::BadAxis { .. }))
            .unwrap_or_else(|| panic!("axis {bad:?}: {problems:?}"));
        assert_eq!(
            p.location.line,
            line_of(&text, &format!(r#"<axis xyz="{bad}"/>"#))
        );
    }
}

/// Issue 25 ("Hardening, second round"): 20 000 links that no joint connects, all on one
/// line, load (every column was counted from the start of its line: quadratic on one line).
/// Checks the result, not the time (the load time is in the criterion bench
/// `load_hand/unconnected_links_one_line`).
#[test]
fn twenty_thousand_unconnected_links_on_one_line_load() {
    let good = std::fs::read_to_string(hands_dir().join("examples/planar_2dof.urdf")).unwrap();
    let base = Hand::from_str(&good, "planar.urdf").unwrap();
    let extra: String = (0..20_000)
        .map(|i| format!("<link name=\"u{i}\"/>"))
        .collect();
    let text = good.replacen("</robot>", &format!("{extra}</robot>"), 1);
    let hand = Hand::from_str(&text, "unconnected.urdf").unwrap();
    assert_eq!(hand.robot().links.len(), base.robot().links.len() + 20_000);
    assert_eq!(hand.robot().joints.len(), base.robot().joints.len());
    assert_eq!(hand.robot().links.last().unwrap().name, "u19999");
    assert_eq!(hand.fingers().len(), base.fingers().len());
    for (a, b) in hand.fingers().iter().zip(base.fingers()) {
        assert_eq!(a.joints(), b.joints());
        assert_eq!(a.map().radii(0), b.map().radii(0));
    }
}

/// Columns on a long line count characters, not bytes, however far along the line (the
/// column is now read from a table of character counts): 5 000 duplicate links after a
/// multi-byte name on one line, each reported at its own column.
#[test]
fn columns_on_a_long_line_count_characters() {
    let head = r#"<robot name="r" xmlns:sinew="urn:sinew:tendon:1">"#;
    let first = "<link name=\"ü€𝄞\"/>";
    let dup = "<link name=\"d\"/>";
    let text = format!("{head}{first}{}\n</robot>", dup.repeat(5_001));
    let Err(HandError::Invalid { problems }) = Hand::from_str(&text, "long.urdf") else {
        panic!("accepted");
    };
    let dups: Vec<&LoadError> = problems
        .iter()
        .filter(|p| matches!(p.problem, Problem::DuplicateLink { .. }))
        .collect();
    assert_eq!(dups.len(), 5_000);
    let before = head.chars().count() + first.chars().count();
    for (i, p) in dups.iter().enumerate() {
        let expected = before + (i + 1) * dup.chars().count() + 1;
        assert_eq!((p.location.line, p.location.column as usize), (1, expected));
    }
}

// ---------------------------------------------------------------------------------------
// Hardening, second round (issue 25): hands `check` used to accept and MuJoCo then refused
// or stepped to non-finite states, now refused at load at their element or attribute.

/// The inline hand with `extra` URDF elements after the kinematics (links and joints) and
/// `replace` applied to the whole text.
fn hardened(extra: &str, replace: &[(&str, &str)]) -> String {
    let mut text = robot(&format!("{extra}{}", good_finger()));
    for (from, to) in replace {
        assert!(text.contains(from), "{from:?} not in the test text");
        text = text.replacen(from, to, 1);
    }
    text
}

/// The 1-based (line, column) of the first `needle` in `text`, the column in characters.
fn position_of(text: &str, needle: &str) -> (u32, u32) {
    let i = text
        .find(needle)
        .unwrap_or_else(|| panic!("{needle:?} not in the text"));
    let line_start = text[..i].rfind('\n').map_or(0, |j| j + 1);
    let line = text[..i].matches('\n').count() as u32 + 1;
    (line, text[line_start..i].chars().count() as u32 + 1)
}

/// Asserts an `Implausible` problem on `attribute` at exactly the attribute `needle` starts.
fn expect_implausible(text: &str, needle: &str, attribute: &str, range_has: &str) {
    let all = problems(text);
    let p = all
        .iter()
        .find(|p| matches!(&p.problem, Problem::Implausible { attribute: a, .. } if a == attribute))
        .unwrap_or_else(|| panic!("no Implausible {attribute}; got:\n{all:#?}"));
    assert_eq!(
        (p.location.line, p.location.column),
        position_of(text, needle),
        "{p}"
    );
    let msg = p.to_string();
    assert!(
        msg.contains("plausible range") && msg.contains(range_has),
        "{msg}"
    );
}

#[test]
fn an_empty_tendon_or_finger_name_is_refused_at_the_attribute() {
    let text = hardened(
        "",
        &[("<sinew:tendon name=\"t3\"", "<sinew:tendon name=\"\"")],
    );
    let all = problems(&text);
    let p = all
        .iter()
        .find(|p| matches!(&p.problem, Problem::EmptyName { element } if element == "sinew:tendon"))
        .unwrap_or_else(|| panic!("{all:#?}"));
    let (line, col) = position_of(&text, "name=\"\"");
    assert_eq!((p.location.line, p.location.column), (line, col));
    assert!(p.to_string().contains("empty name"), "{p}");
    for (from, to, element) in [
        (
            "<sinew:finger name=\"f\"",
            "<sinew:finger name=\" \"",
            "sinew:finger",
        ),
        (
            "<link name=\"l6\"/>",
            "<link name=\"l6\"/><link name=\"\"/>",
            "link",
        ),
    ] {
        let text = hardened("", &[(from, to)]);
        assert!(
            problems(&text)
                .iter()
                .any(|p| matches!(&p.problem, Problem::EmptyName { element: e } if e == element)),
            "{element}"
        );
    }
}

#[test]
fn mimic_factors_that_are_nan_or_huge_are_refused_at_the_attribute() {
    for (attr, value) in [
        ("multiplier", "NaN"),
        ("offset", "NaN"),
        ("multiplier", "1e308"),
        ("offset", "-inf"),
        ("multiplier", "1001"),
    ] {
        let needle = format!("{attr}=\"{value}\"");
        let text = hardened(
            "",
            &[(
                "<mimic joint=\"j2\"/>",
                &format!("<mimic joint=\"j2\" {needle}/>"),
            )],
        );
        expect_implausible(&text, &needle, attr, "1e3");
    }
    // The shipped range's edge is accepted.
    let text = hardened(
        "",
        &[(
            "<mimic joint=\"j2\"/>",
            "<mimic joint=\"j2\" multiplier=\"-1000\" offset=\"1000\"/>",
        )],
    );
    assert!(Hand::from_str(&text, FILE).is_ok());
}

#[test]
fn physically_absurd_masses_lengths_and_limits_are_refused_saying_the_range() {
    // A mass and a centre of mass of 1e308.
    let inertial = |mass: &str, xyz: &str| {
        format!(
            "  <link name=\"heavy\"><inertial><origin xyz=\"{xyz}\"/><mass value=\"{mass}\"/>\
             <inertia ixx=\"1e-6\" ixy=\"0\" ixz=\"0\" iyy=\"1e-6\" iyz=\"0\" izz=\"1e-6\"/>\
             </inertial></link>\n  <joint name=\"hf\" type=\"fixed\"><parent link=\"l6\"/>\
             <child link=\"heavy\"/></joint>\n"
        )
    };
    let text = hardened(&inertial("1e308", "0 0 0"), &[]);
    expect_implausible(&text, "value=\"1e308\"", "value", "1e3 kg");
    let text = hardened(&inertial("0.1", "0 1e308 0"), &[]);
    expect_implausible(&text, "xyz=\"0 1e308 0\"", "xyz", "1e3 m");
    let text = hardened(
        &inertial("0.1", "0 0 0").replace("ixy=\"0\"", "ixy=\"-2e3\""),
        &[],
    );
    expect_implausible(&text, "ixy=\"-2e3\"", "ixy", "kg·m²");
    // Joint limits of 1e308, and a passive prismatic joint locked at −1e299.
    let text = hardened(
        "",
        &[(
            "<limit lower=\"0\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\n  <joint name=\"j2\"",
            "<limit lower=\"0\" upper=\"1e308\" effort=\"1\" velocity=\"1\"/></joint>\n  <joint name=\"j2\"",
        )],
    );
    expect_implausible(&text, "upper=\"1e308\"", "upper", "1e3");
    let text = hardened(
        "",
        &[(
            "<limit lower=\"0\" upper=\"0.01\"",
            "<limit lower=\"-1e299\" upper=\"-1e299\"",
        )],
    );
    expect_implausible(&text, "lower=\"-1e299\"", "lower", "1e3");
    // A joint origin far away, and ±inf limits (no limit) are still fine.
    let text = hardened(
        "",
        &[(
            "<joint name=\"jf\" type=\"fixed\">",
            "<joint name=\"jf\" type=\"fixed\"><origin xyz=\"2e3 0 0\"/>",
        )],
    );
    expect_implausible(&text, "xyz=\"2e3 0 0\"", "xyz", "1e3 m");
    let text = hardened(
        "",
        &[(
            "<limit lower=\"0\" upper=\"0.01\"",
            "<limit lower=\"-inf\" upper=\"inf\"",
        )],
    );
    assert!(Hand::from_str(&text, FILE).is_ok());
}

#[test]
fn colours_outside_zero_one_are_refused_at_the_rgba() {
    let link = |rgba: &str| {
        format!(
            "  <link name=\"painted\"><visual><geometry><sphere radius=\"0.01\"/></geometry>\
             <material name=\"m\"><color rgba=\"{rgba}\"/></material></visual></link>\n  \
             <joint name=\"pf\" type=\"fixed\"><parent link=\"l6\"/><child link=\"painted\"/></joint>\n"
        )
    };
    for bad in ["1e308 0 0 1", "0 0 0 1.5", "0 -0.1 0 1", "NaN 0 0 1"] {
        let text = hardened(&link(bad), &[]);
        expect_implausible(&text, &format!("rgba=\"{bad}\""), "rgba", "[0, 1]");
    }
    assert!(Hand::from_str(&hardened(&link("0 0.5 1 1"), &[]), FILE).is_ok());
}

#[test]
fn a_joint_that_mimics_itself_or_a_ball_joint_is_refused_at_the_mimic() {
    let text = hardened("", &[("<mimic joint=\"j2\"/>", "<mimic joint=\"jm\"/>")]);
    let all = problems(&text);
    let p = all
        .iter()
        .find(|p| matches!(&p.problem, Problem::BadMimic { joint, target, .. } if joint == "jm" && target == "jm"))
        .unwrap_or_else(|| panic!("{all:#?}"));
    assert_eq!(
        (p.location.line, p.location.column),
        position_of(&text, "<mimic joint=\"jm\"/>")
    );
    assert!(p.to_string().contains("itself"), "{p}");
    let ball = "  <link name=\"lb\"/><link name=\"lbm\"/>\n  <joint name=\"jb\" type=\"spherical\">\
                <parent link=\"l6\"/><child link=\"lb\"/></joint>\n  <joint name=\"jbm\" \
                type=\"revolute\"><parent link=\"lb\"/><child link=\"lbm\"/><axis xyz=\"0 1 0\"/>\
                <limit lower=\"0\" upper=\"1\" effort=\"1\" velocity=\"1\"/><mimic joint=\"jb\"/></joint>\n";
    let text = hardened(ball, &[]);
    let all = problems(&text);
    let p = all
        .iter()
        .find(|p| matches!(&p.problem, Problem::BadMimic { target, .. } if target == "jb"))
        .unwrap_or_else(|| panic!("{all:#?}"));
    assert_eq!(
        (p.location.line, p.location.column),
        position_of(&text, "<mimic joint=\"jb\"/>")
    );
    assert!(
        p.to_string()
            .contains("revolute, continuous, prismatic or fixed"),
        "{p}"
    );
}

#[test]
fn a_chain_of_links_deeper_than_the_limit_is_refused_at_the_joint() {
    use sinew_urdf::plausibility::MAX_TREE_DEPTH;
    let chain = |n: usize| {
        let mut s = String::new();
        for i in 0..n {
            let parent = if i == 0 {
                "l6".to_owned()
            } else {
                format!("c{}", i - 1)
            };
            s.push_str(&format!(
                "  <link name=\"c{i}\"/><joint name=\"cj{i}\" type=\"fixed\"><parent link=\"{parent}\"/><child link=\"c{i}\"/></joint>\n"
            ));
        }
        s
    };
    // l6 is 6 links below the root: the chain's link k is 7 + k deep.
    let fits = MAX_TREE_DEPTH - 6;
    assert!(Hand::from_str(&hardened(&chain(fits), &[]), FILE).is_ok());
    // 497 deep, as the fuzz run's hand (MuJoCo: XML_ELEMENT_DEPTH_EXCEEDED).
    let text = hardened(&chain(497), &[]);
    let all = problems(&text);
    let deep: Vec<&LoadError> = all
        .iter()
        .filter(|p| matches!(p.problem, Problem::TreeTooDeep { .. }))
        .collect();
    assert_eq!(deep.len(), 1, "{all:#?}");
    let first = format!("<joint name=\"cj{fits}\"");
    assert_eq!(
        (deep[0].location.line, deep[0].location.column),
        position_of(&text, &first)
    );
    assert!(
        deep[0].to_string().contains(&format!("c{fits}")),
        "{}",
        deep[0]
    );
}

#[test]
fn thousands_of_collision_shapes_are_refused_at_the_first_too_many() {
    use sinew_urdf::plausibility::MAX_COLLISION_SHAPES;
    let spheres = |n: usize| {
        let one = "<collision><geometry><sphere radius=\"0.05\"/></geometry></collision>";
        format!(
            "  <link name=\"blob\">{}</link>\n  <joint name=\"bj\" type=\"fixed\"><parent link=\"l6\"/><child link=\"blob\"/></joint>\n",
            one.repeat(n)
        )
    };
    assert!(Hand::from_str(&hardened(&spheres(MAX_COLLISION_SHAPES), &[]), FILE).is_ok());
    let text = hardened(&spheres(3_000), &[]);
    let all = problems(&text);
    let many: Vec<&LoadError> = all
        .iter()
        .filter(|p| matches!(p.problem, Problem::TooManyShapes { .. }))
        .collect();
    assert_eq!(many.len(), 1, "{all:#?}");
    let one = "<collision><geometry><sphere radius=\"0.05\"/></geometry></collision>";
    let (line, col) = position_of(&text, "<link name=\"blob\">");
    assert_eq!(many[0].location.line, line);
    let expected_col =
        col as usize + "<link name=\"blob\">".len() + MAX_COLLISION_SHAPES * one.len();
    assert_eq!(many[0].location.column as usize, expected_col);
}

#[test]
fn joint_damping_and_friction_outside_zero_to_1e3_are_refused_at_the_attribute() {
    for (attr, value) in [
        ("damping", "-1e308"),
        ("friction", "1e308"),
        ("damping", "NaN"),
    ] {
        let needle = format!("{attr}=\"{value}\"");
        let text = hardened(
            "",
            &[(
                "<joint name=\"jc\" type=\"continuous\"><parent link=\"l2\"/>",
                &format!(
                    "<joint name=\"jc\" type=\"continuous\"><dynamics {needle}/><parent link=\"l2\"/>"
                ),
            )],
        );
        expect_implausible(&text, &needle, attr, "[0, 1e3]");
    }
}
