//! sinew-mjcf: every hand in `hands/` exports to MJCF that parses; one `<fixed>` tendon per
//! sinew tendon with coef = its column of R, one pull-only actuator per tendon (force range
//! [0, f_max]); bodies nested as the URDF tree with its inertials, joint limits, damping,
//! friction and mimic equalities; passive joints locked or kept; geometry; typed errors for
//! bad options and hands MJCF cannot express; `sinew export mjcf`.
//!
//! MuJoCo itself loads the exports in the Python tests (`crates/sinew-python/tests/
//! test_mujoco.py`: mass matrix, bias, actuator forces and tendon lengths against sinew's).

use std::collections::HashMap;
use std::path::Path;

use roxmltree::{Document, Node};
use sinew_mjcf::{
    ActuatorKind, ExportError, ExportOptions, Integrator, MissingCollision, PAD_INERTIA, PAD_MASS,
    PassiveJoints, Solref, export, export_with_report,
};
use sinew_sim::nalgebra::{Matrix3, UnitQuaternion};
use sinew_urdf::{Hand, urdf_rs};

use crate::support::sinew;
use crate::urdf_hands::{hand_files, hands_dir};

fn nums(s: &str) -> Vec<f64> {
    s.split_whitespace().map(|x| x.parse().unwrap()).collect()
}

fn attr_nums(n: Node<'_, '_>, a: &str) -> Vec<f64> {
    nums(
        n.attribute(a)
            .unwrap_or_else(|| panic!("<{}> has no {a}", n.tag_name().name())),
    )
}

fn elements<'a, 'i>(doc: &'a Document<'i>, tag: &str) -> Vec<Node<'a, 'i>> {
    doc.descendants().filter(|n| n.has_tag_name(tag)).collect()
}

fn named<'a, 'i>(doc: &'a Document<'i>, tag: &str, name: &str) -> Vec<Node<'a, 'i>> {
    elements(doc, tag)
        .into_iter()
        .filter(|n| n.attribute("name") == Some(name))
        .collect()
}

/// The `<joint>` elements of bodies (not those of tendons or equalities).
fn body_joint<'a, 'i>(doc: &'a Document<'i>, name: &str) -> Option<Node<'a, 'i>> {
    named(doc, "joint", name)
        .into_iter()
        .find(|n| n.parent().is_some_and(|p| p.has_tag_name("body")))
}

fn all_options() -> Vec<ExportOptions> {
    let mut out = Vec::new();
    for actuator in [ActuatorKind::Ideal, ActuatorKind::elastic()] {
        for passive in [PassiveJoints::Lock, PassiveJoints::Keep] {
            let mut o = ExportOptions::with_actuator(actuator);
            o.passive_joints = passive;
            out.push(o);
        }
    }
    out
}

/// The mimic joints of a finger: name → (master as written, multiplier, offset), for mimics
/// that resolve (through other mimics) to one of `joints`.
fn finger_mimics(robot: &urdf_rs::Robot, joints: &[String]) -> HashMap<String, (String, f64, f64)> {
    let by_name: HashMap<&str, &urdf_rs::Joint> =
        robot.joints.iter().map(|j| (j.name.as_str(), j)).collect();
    let mut out = HashMap::new();
    for j in &robot.joints {
        let Some(m) = &j.mimic else { continue };
        let mut cur = m.joint.as_str();
        for _ in 0..=robot.joints.len() {
            if joints.iter().any(|n| n == cur) {
                out.insert(
                    j.name.clone(),
                    (
                        m.joint.clone(),
                        m.multiplier.unwrap_or(1.0),
                        m.offset.unwrap_or(0.0),
                    ),
                );
                break;
            }
            match by_name.get(cur).and_then(|n| n.mimic.as_ref()) {
                Some(next) => cur = next.joint.as_str(),
                None => break,
            }
        }
    }
    out
}

#[test]
fn every_hand_exports_one_fixed_tendon_and_one_pull_only_actuator_per_tendon() {
    let files = hand_files();
    assert!(files.len() >= 5, "{files:?}");
    for path in &files {
        let hand = Hand::from_file(path).unwrap();
        // Hands with guided fingers export <spatial> tendons too: checked by
        // `every_guided_hand_exports_spatial_tendons_for_its_site_tendons` below.
        if hand.fingers().iter().any(|f| f.posture_dependent()) {
            continue;
        }
        for options in all_options() {
            let xml = export(&hand, &options).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            let doc = Document::parse(&xml).unwrap();
            let root = doc.root_element();
            assert!(root.has_tag_name("mujoco"));
            assert_eq!(root.attribute("model"), Some(hand.name()));
            let compiler = elements(&doc, "compiler")[0];
            assert_eq!(compiler.attribute("inertiafromgeom"), Some("false"));
            assert_eq!(compiler.attribute("angle"), Some("radian"));
            let total: usize = hand.fingers().iter().map(|f| f.tendons().len()).sum();
            assert_eq!(elements(&doc, "fixed").len(), total);
            let actuators: Vec<Node<'_, '_>> = elements(&doc, "actuator")[0]
                .children()
                .filter(Node::is_element)
                .collect();
            assert_eq!(actuators.len(), total);
            for finger in hand.fingers() {
                let map = finger.map();
                let f_max = finger.bounds().f_max();
                for (k, tendon) in finger.tendons().iter().enumerate() {
                    let fixed = named(&doc, "fixed", &tendon.name);
                    assert_eq!(fixed.len(), 1, "{}", tendon.name);
                    let mut coef: HashMap<&str, f64> = HashMap::new();
                    for j in fixed[0].children().filter(Node::is_element) {
                        assert!(j.has_tag_name("joint"));
                        let name = j.attribute("joint").unwrap();
                        assert!(coef.insert(name, attr_nums(j, "coef")[0]).is_none());
                    }
                    for name in coef.keys() {
                        assert!(
                            finger.joint_index(name).is_some(),
                            "{name} is not a finger joint"
                        );
                    }
                    // coef = the column of R, exactly (numbers are written to read back).
                    for (i, joint) in finger.joints().iter().enumerate() {
                        let want = map.radii(i)[k];
                        assert_eq!(
                            coef.get(joint.as_str()).copied().unwrap_or(0.0),
                            want,
                            "{}: R[{joint}][{}]",
                            path.display(),
                            tendon.name
                        );
                    }
                    let act: Vec<&Node<'_, '_>> = actuators
                        .iter()
                        .filter(|a| a.attribute("tendon") == Some(tendon.name.as_str()))
                        .collect();
                    assert_eq!(act.len(), 1, "{}", tendon.name);
                    let a = act[0];
                    assert_eq!(a.attribute("name"), Some(tendon.name.as_str()));
                    assert_eq!(a.attribute("gear"), Some("1"));
                    assert_eq!(a.attribute("forcelimited"), Some("true"));
                    assert_eq!(attr_nums(*a, "forcerange"), [0.0, f_max]);
                    match options.actuator {
                        ActuatorKind::Ideal => {
                            assert!(a.has_tag_name("motor"));
                            assert_eq!(a.attribute("ctrllimited"), Some("true"));
                            assert_eq!(attr_nums(*a, "ctrlrange"), [0.0, f_max]);
                        }
                        _ => {
                            assert!(a.has_tag_name("general"));
                            let k_s = tendon.stiffness.unwrap_or(20_000.0);
                            let c_s = tendon.damping.unwrap_or(5.0);
                            assert_eq!(attr_nums(*a, "gainprm"), [k_s]);
                            assert_eq!(attr_nums(*a, "biasprm"), [0.0, -k_s, -c_s]);
                            assert_eq!(a.attribute("biastype"), Some("affine"));
                        }
                    }
                }
            }
        }
    }
}

#[test]
fn bodies_joints_limits_inertials_and_mimic_equalities_follow_the_urdf() {
    for path in hand_files() {
        let hand = Hand::from_file(&path).unwrap();
        let robot = hand.robot();
        let (xml, report) = {
            let e = export_with_report(&hand, &ExportOptions::default()).unwrap();
            (e.xml, e.report)
        };
        let doc = Document::parse(&xml).unwrap();
        let at = path.display();
        // One body per link, nested as the URDF tree.
        assert_eq!(elements(&doc, "body").len(), robot.links.len(), "{at}");
        assert_eq!(report.bodies, robot.links.len());
        for j in &robot.joints {
            let child = named(&doc, "body", &j.child.link);
            assert_eq!(child.len(), 1, "{at}: {}", j.child.link);
            let parent = child[0].parent().unwrap();
            assert_eq!(
                parent.attribute("name"),
                Some(j.parent.link.as_str()),
                "{at}"
            );
            // Body pose = joint origin (no passive joint locked away from 0 in these hands).
            let pos = child[0].attribute("pos").map_or(vec![0.0; 3], nums);
            assert_eq!(pos, j.origin.xyz.0, "{at}: {}", j.name);
            let q = UnitQuaternion::from_euler_angles(
                j.origin.rpy[0],
                j.origin.rpy[1],
                j.origin.rpy[2],
            );
            let got = child[0]
                .attribute("quat")
                .map_or(vec![1.0, 0.0, 0.0, 0.0], nums);
            let want = [q.w, q.i, q.j, q.k];
            for (g, w) in got.iter().zip(want) {
                assert!(
                    (g - w).abs() < 1e-15,
                    "{at}: {} quat {got:?} vs {want:?}",
                    j.name
                );
            }
        }
        // Inertials: the URDF's (these hands have diagonal tensors, no rpy).
        for link in &robot.links {
            let body = named(&doc, "body", &link.name)[0];
            let ine: Vec<Node<'_, '_>> = body
                .children()
                .filter(|n| n.has_tag_name("inertial"))
                .collect();
            let i = &link.inertial;
            if i.mass.value == 0.0 {
                assert!(ine.is_empty(), "{at}: {}", link.name);
                continue;
            }
            assert_eq!(ine.len(), 1);
            assert_eq!(attr_nums(ine[0], "mass"), [i.mass.value]);
            assert_eq!(attr_nums(ine[0], "pos"), i.origin.xyz.0);
            assert_eq!(i.origin.rpy.0, [0.0; 3]);
            assert_eq!(
                attr_nums(ine[0], "diaginertia"),
                [i.inertia.ixx, i.inertia.iyy, i.inertia.izz]
            );
        }
        // Finger and mimic joints: hinge, axis, limits, damping and friction.
        let mut chain_joints = 0;
        let mut mimics_seen = 0;
        for finger in hand.fingers() {
            let mimics = finger_mimics(robot, finger.joints());
            let names = finger.joints().iter().chain(mimics.keys());
            for name in names {
                chain_joints += 1;
                let j = robot.joints.iter().find(|j| &j.name == name).unwrap();
                let e = body_joint(&doc, name).unwrap_or_else(|| panic!("{at}: no joint {name}"));
                assert_eq!(
                    e.parent().unwrap().attribute("name"),
                    Some(j.child.link.as_str())
                );
                assert_eq!(e.attribute("type"), Some("hinge"));
                assert_eq!(attr_nums(e, "axis"), j.axis.xyz.0);
                let valid = j.joint_type == urdf_rs::JointType::Revolute
                    && j.limit.lower.is_finite()
                    && j.limit.upper.is_finite()
                    && j.limit.lower < j.limit.upper;
                if valid {
                    assert_eq!(e.attribute("limited"), Some("true"), "{at}: {name}");
                    assert_eq!(attr_nums(e, "range"), [j.limit.lower, j.limit.upper]);
                    assert_eq!(attr_nums(e, "solreflimit"), [2e-4, 1.0]);
                } else {
                    assert_eq!(e.attribute("limited"), Some("false"), "{at}: {name}");
                }
                let (d, fr) = j
                    .dynamics
                    .as_ref()
                    .map_or((0.0, 0.0), |d| (d.damping, d.friction));
                assert_eq!(e.attribute("damping").map_or(0.0, |v| nums(v)[0]), d);
                assert_eq!(e.attribute("frictionloss").map_or(0.0, |v| nums(v)[0]), fr);
                assert_eq!(e.attribute("armature"), None);
            }
            for (name, (master, a, b)) in &mimics {
                mimics_seen += 1;
                let eq: Vec<Node<'_, '_>> = elements(&doc, "equality")[0]
                    .children()
                    .filter(|n| n.is_element() && n.attribute("joint1") == Some(name.as_str()))
                    .collect();
                assert_eq!(eq.len(), 1, "{at}: {name}");
                assert!(eq[0].has_tag_name("joint"));
                assert_eq!(eq[0].attribute("joint2"), Some(master.as_str()));
                assert_eq!(attr_nums(eq[0], "polycoef"), [*b, *a, 0.0, 0.0, 0.0]);
                assert_eq!(attr_nums(eq[0], "solref"), [2e-4, 1.0]);
            }
        }
        assert_eq!(report.joints, chain_joints, "{at}");
        assert_eq!(report.equalities, mimics_seen, "{at}");
        // Nothing in the shipped hands needs padding or is skipped.
        assert!(report.notes.is_empty(), "{at}: {:?}", report.notes);
    }
    // The checks above ran on a hand with a mimic joint.
    let r2 = Hand::from_file(hands_dir().join("robonaut2/hand.urdf")).unwrap();
    assert_eq!(
        export_with_report(&r2, &ExportOptions::default())
            .unwrap()
            .report
            .equalities,
        2
    );
}

#[test]
fn mimic_equalities_carry_multiplier_and_offset() {
    // j2 follows j1 (0.8 q1 + 0.1); j3 follows j2 (−0.5 q2 + 0.2), so j1 drives both; jp
    // follows a fixed joint: passive (locked, or held at its offset when kept).
    let link = |n: &str| {
        format!(
            r#"<link name="{n}"><inertial><origin xyz="0.01 0 0"/><mass value="0.005"/>
      <inertia ixx="1e-8" ixy="0" ixz="0" iyy="2e-8" iyz="0" izz="2e-8"/></inertial></link>"#
        )
    };
    let joint = |n: &str, p: &str, c: &str, mimic: &str| {
        format!(
            r#"<joint name="{n}" type="revolute"><parent link="{p}"/><child link="{c}"/>
    <origin xyz="0.03 0 0"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/>{mimic}</joint>"#
        )
    };
    let extra = [
        link("l2"),
        link("l3"),
        link("lp"),
        link("lf"),
        joint(
            "j2",
            "l1",
            "l2",
            r#"<mimic joint="j1" multiplier="0.8" offset="0.1"/>"#,
        ),
        joint(
            "j3",
            "l2",
            "l3",
            r#"<mimic joint="j2" multiplier="-0.5" offset="0.2"/>"#,
        ),
        r#"<joint name="jf" type="fixed"><parent link="base"/><child link="lf"/></joint>"#
            .to_owned(),
        joint(
            "jp",
            "lf",
            "lp",
            r#"<mimic joint="jf" multiplier="2" offset="0.3"/>"#,
        ),
    ]
    .join("\n");
    let hand = load(&inline_hand(&extra));
    let equality = |o: &ExportOptions| {
        let xml = export(&hand, o).unwrap();
        let doc = Document::parse(&xml).unwrap();
        let mut out: HashMap<String, (Option<String>, Vec<f64>)> = HashMap::new();
        for e in elements(&doc, "equality")[0]
            .children()
            .filter(Node::is_element)
        {
            out.insert(
                e.attribute("joint1").unwrap().to_owned(),
                (
                    e.attribute("joint2").map(str::to_owned),
                    attr_nums(e, "polycoef"),
                ),
            );
        }
        out
    };
    let locked = equality(&ExportOptions::default());
    assert_eq!(locked.len(), 2, "{locked:?}");
    assert_eq!(
        locked["j2"],
        (Some("j1".to_owned()), vec![0.1, 0.8, 0.0, 0.0, 0.0])
    );
    assert_eq!(
        locked["j3"],
        (Some("j2".to_owned()), vec![0.2, -0.5, 0.0, 0.0, 0.0])
    );
    let mut keep = ExportOptions::default();
    keep.passive_joints = PassiveJoints::Keep;
    let kept = equality(&keep);
    assert_eq!(kept.len(), 3);
    assert_eq!(kept["jp"], (None, vec![0.3, 0.0, 0.0, 0.0, 0.0]));
}

#[test]
fn passive_joints_are_locked_or_kept() {
    let hand = Hand::from_file(hands_dir().join("examples/gripper_3finger.urdf")).unwrap();
    let locked = export_with_report(&hand, &ExportOptions::default()).unwrap();
    let doc = Document::parse(&locked.xml).unwrap();
    assert!(body_joint(&doc, "hook_nail_joint").is_none());
    assert_eq!(
        locked.report.locked_joints,
        [("hook_nail_joint".to_owned(), 0.0)]
    );
    assert!(
        locked
            .xml
            .contains("joint `hook_nail_joint` (revolute) moves no finger: locked at 0")
    );
    // The nail's body and mass stay, welded to the hook.
    let nail = named(&doc, "body", "hook_nail")[0];
    assert_eq!(nail.parent().unwrap().attribute("name"), Some("hook_link"));
    assert!(nail.children().any(|n| n.has_tag_name("inertial")));

    let mut o = ExportOptions::default();
    o.passive_joints = PassiveJoints::Keep;
    let kept = export_with_report(&hand, &o).unwrap();
    let doc = Document::parse(&kept.xml).unwrap();
    let j = body_joint(&doc, "hook_nail_joint").unwrap();
    assert_eq!(attr_nums(j, "range"), [-0.2, 0.2]);
    assert!(kept.report.locked_joints.is_empty());
    assert_eq!(kept.report.joints, locked.report.joints + 1);
    // No tendon reaches it.
    assert!(!kept.xml.contains("joint=\"hook_nail_joint\""));
}

/// A one-finger hand around `extra` links and joints; the finger is j1 (base → l1).
fn inline_hand(extra: &str) -> String {
    format!(
        r#"<robot name="inline" xmlns:sinew="urn:sinew:tendon:1">
  <link name="base"/>
  <link name="l1">
    <inertial><origin xyz="0.02 0 0"/><mass value="0.01"/>
      <inertia ixx="1e-7" ixy="0" ixz="0" iyy="2e-7" iyz="0" izz="2e-7"/></inertial>
  </link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  {extra}
  <sinew:finger name="f" joints="j1">
    <sinew:tension min="1" max="50"/>
    <sinew:tendon name="flex"><sinew:route joint="j1" radius="0.01"/></sinew:tendon>
    <sinew:tendon name="ext"><sinew:route joint="j1" radius="-0.01"/></sinew:tendon>
  </sinew:finger>
</robot>"#
    )
}

fn load(text: &str) -> Hand {
    Hand::from_str(text, "inline.urdf").unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn geometry_primitives_meshes_and_escaped_names() {
    let extra = r#"
  <link name="a&amp;b&lt;c&gt;&quot;">
    <inertial><mass value="0.001"/><inertia ixx="1e-9" ixy="0" ixz="0" iyy="1e-9" iyz="0" izz="1e-9"/></inertial>
    <visual><origin xyz="0.01 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.005" length="0.03"/></geometry>
      <material name="red"><color rgba="1 0 0 1"/></material></visual>
    <visual><geometry><mesh filename="package://hand/tip.stl"/></geometry></visual>
    <collision><geometry><box size="0.02 0.04 0.06"/></geometry></collision>
    <collision><origin xyz="0 0 0.01"/><geometry><sphere radius="0.004"/></geometry></collision>
    <collision><geometry><box size="0 0.04 0.06"/></geometry></collision>
  </link>
  <joint name="tipfix" type="fixed"><parent link="l1"/><child link="a&amp;b&lt;c&gt;&quot;"/>
    <origin xyz="0.04 0 0"/></joint>
  <link name="vis_only">
    <visual><geometry><capsule radius="0.003" length="0.01"/></geometry></visual>
  </link>
  <joint name="visfix" type="fixed"><parent link="l1"/><child link="vis_only"/></joint>"#;
    let hand = load(&inline_hand(extra));
    let e = export_with_report(&hand, &ExportOptions::default()).unwrap();
    let doc = Document::parse(&e.xml).unwrap();
    let tip = named(&doc, "body", "a&b<c>\"");
    assert_eq!(tip.len(), 1, "{}", e.xml);
    let geoms: Vec<Node<'_, '_>> = tip[0]
        .children()
        .filter(|n| n.has_tag_name("geom"))
        .collect();
    // The cylinder visual, then the box and the sphere collisions; the mesh and the zero-size
    // box skipped with a note and a comment.
    assert_eq!(geoms.len(), 3, "{}", e.xml);
    assert_eq!(geoms[0].attribute("class"), Some("sinew_visual"));
    assert_eq!(geoms[0].attribute("type"), Some("cylinder"));
    assert_eq!(attr_nums(geoms[0], "size"), [0.005, 0.015]);
    assert_eq!(attr_nums(geoms[0], "rgba"), [1.0, 0.0, 0.0, 1.0]);
    let q = attr_nums(geoms[0], "quat");
    let h = std::f64::consts::FRAC_PI_4;
    assert!(
        (q[0] - h.cos()).abs() < 1e-15 && (q[2] - h.sin()).abs() < 1e-15,
        "{q:?}"
    );
    assert_eq!(geoms[1].attribute("class"), Some("sinew_collision"));
    assert_eq!(geoms[1].attribute("type"), Some("box"));
    assert_eq!(attr_nums(geoms[1], "size"), [0.01, 0.02, 0.03]);
    assert_eq!(geoms[2].attribute("type"), Some("sphere"));
    assert_eq!(attr_nums(geoms[2], "pos"), [0.0, 0.0, 0.01]);
    assert_eq!(e.report.notes.len(), 2, "{:?}", e.report.notes);
    assert!(e.report.notes[0].contains("mesh `package://hand/tip.stl`"));
    assert!(e.report.notes[1].contains("a box of size"));
    assert!(
        e.xml
            .contains("<!-- link `a&b<c>\"`: visual geometry skipped")
    );
    // A link without <collision> collides with its visual primitives by default …
    let vis = named(&doc, "body", "vis_only")[0];
    let classes: Vec<&str> = vis
        .children()
        .filter(|n| n.has_tag_name("geom"))
        .map(|g| g.attribute("class").unwrap())
        .collect();
    assert_eq!(classes, ["sinew_visual", "sinew_collision"]);
    let cap = vis.children().find(|n| n.has_tag_name("geom")).unwrap();
    assert_eq!(cap.attribute("type"), Some("capsule"));
    assert_eq!(attr_nums(cap, "size"), [0.003, 0.005]);
    // … or with nothing; and visuals can be left out.
    let mut o = ExportOptions::default();
    o.missing_collision = MissingCollision::None;
    o.visuals = false;
    let bare = export_with_report(&hand, &o).unwrap();
    assert_eq!(bare.report.visual_geoms, 0);
    assert_eq!(bare.report.collision_geoms, 2);
    assert_eq!(e.report.visual_geoms, 2);
    assert_eq!(e.report.collision_geoms, 3);
    let doc = Document::parse(&bare.xml).unwrap();
    assert!(
        named(&doc, "body", "vis_only")[0]
            .children()
            .all(|n| !n.has_tag_name("geom"))
    );
}

#[test]
fn a_root_link_called_world_is_the_world_body() {
    let text = inline_hand("").replace(
        r#"<link name="base"/>"#,
        r#"<link name="world"><visual><geometry><box size="1 1 0.01"/></geometry></visual></link>
  <link name="base"/>
  <joint name="mount" type="fixed"><parent link="world"/><child link="base"/><origin xyz="0 0 0.1"/></joint>"#,
    );
    let e = export_with_report(&load(&text), &ExportOptions::default()).unwrap();
    let doc = Document::parse(&e.xml).unwrap();
    assert!(named(&doc, "body", "world").is_empty());
    let base = named(&doc, "body", "base")[0];
    assert!(base.parent().unwrap().has_tag_name("worldbody"));
    assert_eq!(attr_nums(base, "pos"), [0.0, 0.0, 0.1]);
    assert_eq!(e.report.bodies, 2);
    let world_geoms: Vec<Node<'_, '_>> = elements(&doc, "worldbody")[0]
        .children()
        .filter(|n| n.has_tag_name("geom"))
        .collect();
    assert_eq!(world_geoms.len(), 2); // visual + collision copy
    // Anywhere else the name would clash with MuJoCo's world body.
    let text = inline_hand(
        r#"<link name="world"/>
  <joint name="w" type="fixed"><parent link="l1"/><child link="world"/></joint>"#,
    );
    assert!(matches!(
        export(&load(&text), &ExportOptions::default()),
        Err(ExportError::NotATree { link, .. }) if link == "world"
    ));
}

#[test]
fn a_rotated_inertial_is_written_in_the_body_frame() {
    let extra = r#"
  <link name="l2">
    <inertial><origin xyz="0.01 0.002 -0.003" rpy="0.3 -0.4 1.1"/><mass value="0.02"/>
      <inertia ixx="1e-6" ixy="1e-8" ixz="0" iyy="3e-6" iyz="-2e-8" izz="3.5e-6"/></inertial>
  </link>
  <joint name="j2" type="continuous"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.04 0 0" rpy="0 0 0.5"/><axis xyz="0 0 1"/>
    <dynamics damping="0.01" friction="0.02"/></joint>"#;
    let hand = load(&inline_hand(extra));
    let mut o = ExportOptions::default();
    o.passive_joints = PassiveJoints::Keep;
    let xml = export(&hand, &o).unwrap();
    let doc = Document::parse(&xml).unwrap();
    let l2 = named(&doc, "body", "l2")[0];
    let ine = l2.children().find(|n| n.has_tag_name("inertial")).unwrap();
    let r = UnitQuaternion::from_euler_angles(0.3, -0.4, 1.1).to_rotation_matrix();
    let i = Matrix3::new(1e-6, 1e-8, 0.0, 1e-8, 3e-6, -2e-8, 0.0, -2e-8, 3.5e-6);
    let want = r.matrix() * i * r.matrix().transpose();
    let got = attr_nums(ine, "fullinertia");
    let want = [
        want[(0, 0)],
        want[(1, 1)],
        want[(2, 2)],
        want[(0, 1)],
        want[(0, 2)],
        want[(1, 2)],
    ];
    for (g, w) in got.iter().zip(want) {
        assert!((g - w).abs() < 1e-21, "{got:?} vs {want:?}");
    }
    assert_eq!(attr_nums(ine, "pos"), [0.01, 0.002, -0.003]);
    assert!(ine.attribute("quat").is_none());
    // A continuous passive joint kept: a hinge without limits, with damping and friction.
    let j2 = body_joint(&doc, "j2").unwrap();
    assert_eq!(j2.attribute("limited"), Some("false"));
    assert!(j2.attribute("range").is_none());
    assert_eq!(attr_nums(j2, "damping"), [0.01]);
    assert_eq!(attr_nums(j2, "frictionloss"), [0.02]);
    assert_eq!(attr_nums(l2, "pos"), [0.04, 0.0, 0.0]);
}

#[test]
fn a_passive_joint_locked_away_from_zero_is_rotated_into_its_body() {
    let extra = r#"
  <link name="l2"><inertial><mass value="0.01"/>
      <inertia ixx="1e-7" ixy="0" ixz="0" iyy="1e-7" iyz="0" izz="1e-7"/></inertial></link>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.04 0 0"/><axis xyz="0 0 2"/><limit lower="0.5" upper="1" effort="1" velocity="1"/></joint>"#;
    let hand = load(&inline_hand(extra));
    let e = export_with_report(&hand, &ExportOptions::default()).unwrap();
    assert_eq!(e.report.locked_joints, [("j2".to_owned(), 0.5)]);
    let doc = Document::parse(&e.xml).unwrap();
    let q = attr_nums(named(&doc, "body", "l2")[0], "quat");
    let want = [0.25_f64.cos(), 0.0, 0.0, 0.25_f64.sin()];
    for (g, w) in q.iter().zip(want) {
        assert!((g - w).abs() < 1e-15, "{q:?}");
    }
}

#[test]
fn a_moving_body_mujoco_would_refuse_is_padded_and_named() {
    // A massless intermediate link between two finger joints (a universal joint).
    let text = r#"<robot name="u" xmlns:sinew="urn:sinew:tendon:1">
  <link name="base"/><link name="cross"/>
  <link name="l2"><inertial><origin xyz="0.02 0 0"/><mass value="0.01"/>
      <inertia ixx="1e-7" ixy="0" ixz="0" iyy="2e-7" iyz="0" izz="2e-7"/></inertial></link>
  <joint name="yaw" type="revolute"><parent link="base"/><child link="cross"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="pitch" type="revolute"><parent link="cross"/><child link="l2"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <sinew:finger name="f" joints="yaw pitch">
    <sinew:tension min="1" max="50"/>
    <sinew:tendon name="t1"><sinew:route joint="yaw" radius="0.01"/><sinew:route joint="pitch" radius="0.01"/></sinew:tendon>
    <sinew:tendon name="t2"><sinew:route joint="yaw" radius="-0.01"/><sinew:route joint="pitch" radius="0.01"/></sinew:tendon>
    <sinew:tendon name="t3"><sinew:route joint="pitch" radius="-0.02"/></sinew:tendon>
  </sinew:finger>
</robot>"#;
    let hand = load(text);
    let e = export_with_report(&hand, &ExportOptions::default()).unwrap();
    assert_eq!(e.report.notes.len(), 1, "{:?}", e.report.notes);
    assert!(e.report.notes[0].contains("link `cross` moves"));
    let doc = Document::parse(&e.xml).unwrap();
    let ine = named(&doc, "body", "cross")[0]
        .children()
        .find(|n| n.has_tag_name("inertial"))
        .unwrap();
    assert_eq!(attr_nums(ine, "mass"), [PAD_MASS]);
    assert_eq!(attr_nums(ine, "diaginertia"), [PAD_INERTIA; 3]);
    // l2 is fine as it is.
    let l2 = named(&doc, "body", "l2")[0]
        .children()
        .find(|n| n.has_tag_name("inertial"))
        .unwrap();
    assert_eq!(attr_nums(l2, "mass"), [0.01]);
}

fn bad_option(o: &ExportOptions) -> &'static str {
    let hand = Hand::from_file(hands_dir().join("examples/planar_2dof.urdf")).unwrap();
    match export(&hand, o) {
        Err(ExportError::BadOption { option, .. }) => option,
        other => panic!("expected a BadOption error, got {other:?}"),
    }
}

#[test]
fn bad_options_are_typed_errors_naming_the_option() {
    let with = |f: &dyn Fn(&mut ExportOptions)| {
        let mut o = ExportOptions::default();
        f(&mut o);
        o
    };
    assert_eq!(bad_option(&with(&|o| o.timestep = 0.0)), "timestep");
    assert_eq!(bad_option(&with(&|o| o.timestep = f64::NAN)), "timestep");
    assert_eq!(bad_option(&with(&|o| o.timestep = -1e-4)), "timestep");
    assert_eq!(
        bad_option(&with(&|o| o.gravity = [0.0, f64::INFINITY, 0.0])),
        "gravity"
    );
    let elastic = |k: f64, c: f64| {
        with(&move |o| {
            o.actuator = ActuatorKind::Elastic {
                default_stiffness: k,
                default_damping: c,
            }
        })
    };
    assert_eq!(bad_option(&elastic(0.0, 5.0)), "tendon_stiffness");
    assert_eq!(bad_option(&elastic(f64::NAN, 5.0)), "tendon_stiffness");
    assert_eq!(bad_option(&elastic(2e4, -1.0)), "tendon_damping");
    assert_eq!(
        bad_option(&with(&|o| o.solref = Solref::Given([0.0, 1.0]))),
        "solref"
    );
    assert_eq!(
        bad_option(&with(&|o| o.solref = Solref::Given([0.01, f64::NAN]))),
        "solref"
    );
    // Names of choices.
    let option = |e: ExportError| match e {
        ExportError::BadOption { option, .. } => option,
        other => panic!("{other:?}"),
    };
    assert_eq!(
        option("idael".parse::<ActuatorKind>().unwrap_err()),
        "actuator"
    );
    assert_eq!(
        option("verlet".parse::<Integrator>().unwrap_err()),
        "integrator"
    );
    assert_eq!(
        option("mesh".parse::<MissingCollision>().unwrap_err()),
        "collision"
    );
    assert_eq!(
        option("free".parse::<PassiveJoints>().unwrap_err()),
        "passive_joints"
    );
    assert_eq!(option("0.01".parse::<Solref>().unwrap_err()), "solref");
    assert_eq!(
        "elastic".parse::<ActuatorKind>().unwrap(),
        ActuatorKind::elastic()
    );
    assert_eq!("RK4".parse::<Integrator>().unwrap(), Integrator::Rk4);
    assert_eq!(
        "from_visual".parse::<MissingCollision>().unwrap(),
        MissingCollision::FromVisual
    );
    assert_eq!(
        "keep".parse::<PassiveJoints>().unwrap(),
        PassiveJoints::Keep
    );
    assert_eq!(
        "0.001,0.5".parse::<Solref>().unwrap(),
        Solref::Given([0.001, 0.5])
    );
    // The message says what is wrong and what would be right.
    let msg = export(
        &Hand::from_file(hands_dir().join("examples/planar_2dof.urdf")).unwrap(),
        &with(&|o| o.timestep = 0.0),
    )
    .unwrap_err()
    .to_string();
    assert_eq!(
        msg,
        "option `timestep` = 0 is invalid: expected a finite step > 0 s"
    );
}

#[test]
fn hands_mjcf_cannot_express_are_typed_errors() {
    // Two joints with the same child link.
    let two_parents = inline_hand(
        r#"<link name="l2"/>
  <joint name="a" type="fixed"><parent link="base"/><child link="l2"/></joint>
  <joint name="b" type="fixed"><parent link="l1"/><child link="l2"/></joint>"#,
    );
    // (The loader does not check the tree; the export must.)
    assert!(matches!(
        export(&load(&two_parents), &ExportOptions::default()),
        Err(ExportError::NotATree { link, .. }) if link == "l2"
    ));
    // A cycle (l2 ↔ l3, hanging from nothing else).
    let cycle = inline_hand(
        r#"<link name="l2"/><link name="l3"/>
  <joint name="a" type="fixed"><parent link="l2"/><child link="l3"/></joint>
  <joint name="b" type="fixed"><parent link="l3"/><child link="l2"/></joint>"#,
    );
    match export(&load(&cycle), &ExportOptions::default()) {
        Err(e @ ExportError::NotATree { .. }) => assert!(e.to_string().contains("cycle"), "{e}"),
        other => panic!("{other:?}"),
    }
    // An inertia breaking the triangle inequality (MuJoCo refuses it).
    let hand = load(&inline_hand(
        r#"<link name="l2"><inertial><mass value="0.01"/>
      <inertia ixx="1e-7" ixy="0" ixz="0" iyy="1e-7" iyz="0" izz="3e-7"/></inertial></link>
  <joint name="fx" type="fixed"><parent link="l1"/><child link="l2"/></joint>"#,
    ));
    match export(&hand, &ExportOptions::default()) {
        Err(ExportError::BadInertia { link, reason }) => {
            assert_eq!(link, "l2");
            assert!(reason.contains("triangle"), "{reason}");
        }
        other => panic!("{other:?}"),
    }
    // A negative mass.
    let hand = load(&inline_hand(
        r#"<link name="l2"><inertial><mass value="-0.01"/>
      <inertia ixx="1e-7" ixy="0" ixz="0" iyy="1e-7" iyz="0" izz="1e-7"/></inertial></link>
  <joint name="fx" type="fixed"><parent link="l1"/><child link="l2"/></joint>"#,
    ));
    assert!(matches!(
        export(&hand, &ExportOptions::default()),
        Err(ExportError::BadInertia { link, .. }) if link == "l2"
    ));
    // A passive planar joint can be locked, not kept.
    let hand = load(&inline_hand(
        r#"<link name="l2"/>
  <joint name="pl" type="planar"><parent link="l1"/><child link="l2"/><axis xyz="0 0 1"/></joint>"#,
    ));
    assert!(export(&hand, &ExportOptions::default()).is_ok());
    let mut keep = ExportOptions::default();
    keep.passive_joints = PassiveJoints::Keep;
    assert!(matches!(
        export(&hand, &keep),
        Err(ExportError::UnsupportedJoint { joint, kind: "planar", .. }) if joint == "pl"
    ));
    // An elastic actuator needs a tendon stiffness > 0.
    let text = inline_hand("").replace(
        r#"<sinew:tendon name="flex">"#,
        r#"<sinew:tendon name="flex" stiffness="0">"#,
    );
    let hand = load(&text);
    assert!(export(&hand, &ExportOptions::default()).is_ok());
    match export(
        &hand,
        &ExportOptions::with_actuator(ActuatorKind::elastic()),
    ) {
        Err(ExportError::BadValue { what, value, .. }) => {
            assert!(what.contains("`flex`"), "{what}");
            assert_eq!(value, 0.0);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn the_defaults_are_the_simulators() {
    assert_eq!(
        sinew_mjcf::DEFAULT_TENDON_STIFFNESS,
        sinew_sim::tendon::DEFAULT_STIFFNESS
    );
    assert_eq!(
        sinew_mjcf::DEFAULT_TENDON_DAMPING,
        sinew_sim::tendon::DEFAULT_DAMPING
    );
    assert_eq!(
        sinew_mjcf::DEFAULT_TIMESTEP,
        sinew_sim::hand_model::DEFAULT_PHYSICS_STEP
    );
    assert_eq!(
        sinew_mjcf::DEFAULT_GRAVITY,
        [0.0, 0.0, -sinew_sim::finger_sim::STANDARD_GRAVITY]
    );
    let o = ExportOptions::default();
    assert_eq!(o.actuator, ActuatorKind::Ideal);
    assert_eq!(o.passive_joints, PassiveJoints::Lock);
    assert_eq!(o.solref.resolve(o.timestep), Some([2e-4, 1.0]));
    assert_eq!(Solref::MujocoDefault.resolve(1e-4), None);
}

#[test]
fn the_cli_exports_to_stdout_or_a_file() {
    let r2 = hands_dir().join("robonaut2/hand.urdf");
    let r2 = r2.to_str().unwrap();
    let hand = Hand::from_file(r2).unwrap();
    // stdout: exactly the library's export.
    let run = sinew(&["export", "mjcf", r2]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    assert_eq!(
        run.stdout,
        export(&hand, &ExportOptions::default()).unwrap()
    );
    assert!(run.stderr.is_empty(), "{}", run.stderr);
    // Options reach the library.
    let run = sinew(&[
        "export",
        "mjcf",
        r2,
        "--actuator",
        "elastic",
        "--timestep",
        "5e-5",
        "--gravity=0,-9.81,0",
        "--passive-joints",
        "keep",
        "--collision",
        "none",
        "--no-visuals",
        "--integrator",
        "rk4",
        "--solref",
        "0.001,0.7",
        "--tendon-stiffness",
        "1000",
        "--tendon-damping",
        "2",
    ]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let mut o = ExportOptions::with_actuator(ActuatorKind::Elastic {
        default_stiffness: 1000.0,
        default_damping: 2.0,
    });
    o.timestep = 5e-5;
    o.gravity = [0.0, -9.81, 0.0];
    o.passive_joints = PassiveJoints::Keep;
    o.missing_collision = MissingCollision::None;
    o.visuals = false;
    o.integrator = Integrator::Rk4;
    o.solref = Solref::Given([0.001, 0.7]);
    assert_eq!(run.stdout, export(&hand, &o).unwrap());
    // -o FILE, with a summary (text, or JSON).
    let dir = std::env::temp_dir().join(format!("sinew-mjcf-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("r2.xml");
    let f = file.to_str().unwrap();
    let run = sinew(&["export", "mjcf", r2, "-o", f]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    assert!(
        run.stdout
            .starts_with(&format!("wrote {f}: hand `robonaut2_hand`")),
        "{}",
        run.stdout
    );
    assert!(
        run.stdout.contains("8 tendons with 8 ideal actuators"),
        "{}",
        run.stdout
    );
    assert_eq!(
        std::fs::read_to_string(&file).unwrap(),
        export(&hand, &ExportOptions::default()).unwrap()
    );
    let run = sinew(&[
        "export",
        "mjcf",
        r2,
        "-o",
        f,
        "--json",
        "--actuator",
        "elastic",
    ]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let v: serde_json::Value = serde_json::from_str(&run.stdout).unwrap();
    assert_eq!(v["actuator"], "elastic");
    assert_eq!(v["tendons"], 8);
    assert_eq!(
        (v["spatial_tendons"].as_u64(), v["sites"].as_u64()),
        (Some(0), Some(0))
    );
    assert_eq!(v["equalities"], 2);
    assert!(
        std::fs::read_to_string(&file)
            .unwrap()
            .contains("<general ")
    );
    // A hand with guide sites: its tendons are spatial, counted in both summaries.
    let guided = hands_dir().join("examples/guided_3dof.urdf");
    let guided = guided.to_str().unwrap();
    let run = sinew(&["export", "mjcf", guided, "-o", f, "--json"]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let v: serde_json::Value = serde_json::from_str(&run.stdout).unwrap();
    assert_eq!(
        (v["tendons"].as_u64(), v["spatial_tendons"].as_u64()),
        (Some(4), Some(4))
    );
    assert_eq!(v["sites"].as_u64(), Some(22));
    let run = sinew(&["export", "mjcf", guided, "-o", f]);
    assert!(
        run.stdout
            .contains("4 tendons (4 spatial through 22 sites) with 4 ideal actuators"),
        "{}",
        run.stdout
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn cli_errors_name_the_argument() {
    let r2 = hands_dir().join("robonaut2/hand.urdf");
    let r2 = r2.to_str().unwrap();
    let fails = |args: &[&str], code: u8, needle: &str| {
        let run = sinew(args);
        assert_eq!(run.code, code, "{args:?}: {}", run.stderr);
        assert!(run.stderr.contains(needle), "{args:?}: {}", run.stderr);
        assert!(run.stdout.is_empty(), "{args:?}: {}", run.stdout);
    };
    fails(
        &["export", "mjcf", r2, "--actuator", "ideall"],
        2,
        "--actuator",
    );
    fails(
        &["export", "mjcf", r2, "--passive-joints", "free"],
        2,
        "--passive-joints",
    );
    fails(&["export", "mjcf", r2, "--solref", "soft"], 2, "--solref");
    fails(
        &["export", "mjcf", r2, "--timestep", "0"],
        1,
        "error: --timestep 0 is invalid",
    );
    fails(
        &["export", "mjcf", r2, "--timestep", "nan"],
        1,
        "--timestep",
    );
    fails(
        &["export", "mjcf", r2, "--gravity=0,0"],
        1,
        "--gravity takes three",
    );
    fails(
        &[
            "export",
            "mjcf",
            r2,
            "--actuator",
            "elastic",
            "--tendon-damping",
            "-1",
        ],
        1,
        "--tendon-damping -1 is invalid",
    );
    fails(
        &["export", "mjcf", r2, "--tendon-stiffness", "1e4"],
        1,
        "--actuator elastic only",
    );
    fails(&["export", "mjcf", r2, "--json"], 1, "-o FILE");
    fails(
        &["export", "mjcf", r2, "--units", "imperial"],
        1,
        "--units imperial",
    );
    fails(
        &["export", "mjcf", "no/such/hand.urdf"],
        1,
        "no/such/hand.urdf: error: cannot read",
    );
    let missing = Path::new("no/such/dir/out.xml");
    fails(
        &["export", "mjcf", r2, "-o", missing.to_str().unwrap()],
        1,
        "cannot write the MJCF file `no/such/dir/out.xml` (-o)",
    );
    fails(&["export", "urdf", r2], 2, "urdf");
}

/// A one-joint finger whose two tendons run through guide sites (one of them on `pad`, a link
/// behind a rotated fixed joint), hanging from a root `world` by a fixed joint, with `flex`'s
/// pulley routes `flex_routes` (none: a sites-only finger) and a third, pulley-only finger.
fn guided_hand(flex_routes: &str) -> String {
    format!(
        r#"<robot name="guided" xmlns:sinew="urn:sinew:tendon:1">
  <link name="world"/>
  <link name="base"/>
  <link name="l1">
    <inertial><origin xyz="0.02 0 0"/><mass value="0.01"/>
      <inertia ixx="1e-7" ixy="0" ixz="0" iyy="2e-7" iyz="0" izz="2e-7"/></inertial>
  </link>
  <link name="pad"/>
  <link name="l2">
    <inertial><origin xyz="0.02 0 0"/><mass value="0.01"/>
      <inertia ixx="1e-7" ixy="0" ixz="0" iyy="2e-7" iyz="0" izz="2e-7"/></inertial>
  </link>
  <joint name="mount" type="fixed"><parent link="world"/><child link="base"/>
    <origin xyz="0 0 0.1" rpy="0.3 0 0"/></joint>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <axis xyz="0 1 0"/><limit lower="-0.5" upper="0.5" effort="1" velocity="1"/></joint>
  <joint name="pad_fixed" type="fixed"><parent link="l1"/><child link="pad"/>
    <origin xyz="0.01 0 0" rpy="0 0 0.4"/></joint>
  <joint name="j2" type="revolute"><parent link="world"/><child link="l2"/>
    <axis xyz="0 1 0"/><limit lower="-0.5" upper="0.5" effort="1" velocity="1"/></joint>
  <sinew:finger name="guided" joints="j1">
    <sinew:tension min="1" max="50"/>
    <sinew:tendon name="flex" stiffness="12000">{flex_routes}
      <sinew:site link="base" xyz="-0.01 0 0.006"/>
      <sinew:site link="l1" xyz="0.01 0 0.006"/>
    </sinew:tendon>
    <sinew:tendon name="ext">
      <sinew:site link="base" xyz="-0.01 0 -0.006"/>
      <sinew:site link="pad" xyz="0.002 0 -0.006"/>
    </sinew:tendon>
  </sinew:finger>
  <sinew:finger name="plain" joints="j2">
    <sinew:tension min="1" max="50"/>
    <sinew:tendon name="p_flex"><sinew:route joint="j2" radius="0.01"/></sinew:tendon>
    <sinew:tendon name="p_ext"><sinew:route joint="j2" radius="-0.01"/></sinew:tendon>
  </sinew:finger>
</robot>"#
    )
}

#[test]
fn tendons_through_guide_sites_are_spatial_tendons_through_sites_on_their_links_bodies() {
    let hand = load(&guided_hand(""));
    let guided = &hand.fingers()[0];
    assert!(guided.posture_dependent());
    let l0 = guided.routing().unwrap().reference_lengths().to_vec();
    // The path lengths at q = 0, from the file's numbers: base → l1 is a straight 20 mm; the
    // pad site is (0.01 + 0.002 cos 0.4, 0.002 sin 0.4, −0.006) in l1.
    let (c, s) = (0.4_f64.cos(), 0.4_f64.sin());
    let ext = ((0.02 + 0.002 * c).powi(2) + (0.002 * s).powi(2)).sqrt();
    assert!(
        (l0[0] - 0.02).abs() < 1e-15 && (l0[1] - ext).abs() < 1e-15,
        "{l0:?}"
    );

    for actuator in [ActuatorKind::Ideal, ActuatorKind::elastic()] {
        let e = export_with_report(&hand, &ExportOptions::with_actuator(actuator)).unwrap();
        let doc = Document::parse(&e.xml).unwrap();
        assert_eq!(e.report.tendons, 4);
        assert_eq!(e.report.spatial_tendons, 2);
        assert_eq!(e.report.sites, 4);
        assert_eq!(e.report.actuators, 4);
        // Each site in the body of its link (`pad` keeps its own body, welded into l1's), at
        // the file's coordinates (a link's body frame is the link's frame).
        for (site, body, pos) in [
            ("flex_site0", "base", [-0.01, 0.0, 0.006]),
            ("flex_site1", "l1", [0.01, 0.0, 0.006]),
            ("ext_site0", "base", [-0.01, 0.0, -0.006]),
            ("ext_site1", "pad", [0.002, 0.0, -0.006]),
        ] {
            let nodes = named(&doc, "site", site);
            assert_eq!(nodes.len(), 1, "{site}");
            let parent = nodes[0].parent().unwrap();
            assert!(parent.has_tag_name("body"), "{site}");
            assert_eq!(parent.attribute("name"), Some(body), "{site}");
            assert_eq!(attr_nums(nodes[0], "pos"), pos, "{site}");
        }
        let pad = named(&doc, "body", "pad")[0];
        assert_eq!(pad.parent().unwrap().attribute("name"), Some("l1"));
        assert!(!pad.children().any(|n| n.has_tag_name("joint")));
        // The spatial tendons list their sites from the actuator end; the pulley-only finger
        // keeps its fixed tendons.
        for (tendon, sites) in [
            ("flex", ["flex_site0", "flex_site1"]),
            ("ext", ["ext_site0", "ext_site1"]),
        ] {
            let t = named(&doc, "spatial", tendon);
            assert_eq!(t.len(), 1);
            let listed: Vec<&str> = t[0]
                .children()
                .filter(|n| n.has_tag_name("site"))
                .map(|n| n.attribute("site").unwrap())
                .collect();
            assert_eq!(listed, sites);
            assert!(named(&doc, "fixed", tendon).is_empty());
        }
        assert_eq!(elements(&doc, "fixed").len(), 2);
        assert_eq!(elements(&doc, "spatial").len(), 2);
        // Actuators: gear −1 on the spatial tendons (f ≥ 0 applies −f ∂l/∂q = R(q) f), 1 on
        // the fixed ones; pull-only force range as for every tendon.
        let tag = if actuator == ActuatorKind::Ideal {
            "motor"
        } else {
            "general"
        };
        for (k, (name, gear)) in [
            ("flex", -1.0),
            ("ext", -1.0),
            ("p_flex", 1.0),
            ("p_ext", 1.0),
        ]
        .into_iter()
        .enumerate()
        {
            let a = named(&doc, tag, name);
            assert_eq!(a.len(), 1, "{name}");
            assert_eq!(a[0].attribute("tendon"), Some(name));
            assert_eq!(attr_nums(a[0], "gear"), [gear], "{name}");
            assert_eq!(attr_nums(a[0], "forcerange"), [0.0, 50.0], "{name}");
            if let ActuatorKind::Elastic {
                default_stiffness,
                default_damping,
            } = actuator
            {
                // x measured like e = l(0) − l(q): the bias's constant term is −k l(0).
                let kk = if name == "flex" {
                    12000.0
                } else {
                    default_stiffness
                };
                let offset = if k < 2 { -kk * l0[k] } else { 0.0 };
                assert_eq!(
                    attr_nums(a[0], "biasprm"),
                    [offset, -kk, -default_damping],
                    "{name}"
                );
            }
        }
    }
}

#[test]
fn a_tendon_with_pulley_routes_and_guide_sites_is_refused_naming_it() {
    // `ext` has a pulley on j1 and sites across j2 only (the loader refuses a pulley on a
    // joint that the sites already cross).
    let hand = load(
        r#"<robot name="mixed" xmlns:sinew="urn:sinew:tendon:1">
  <link name="base"/>
  <link name="l1"><inertial><origin xyz="0 0 0.02"/><mass value="0.01"/>
    <inertia ixx="2e-7" ixy="0" ixz="0" iyy="2e-7" iyz="0" izz="1e-7"/></inertial></link>
  <link name="l2"><inertial><origin xyz="0 0 0.015"/><mass value="0.01"/>
    <inertia ixx="2e-7" ixy="0" ixz="0" iyy="2e-7" iyz="0" izz="1e-7"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <axis xyz="0 1 0"/><limit lower="-0.2" upper="1.4" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.04"/>
    <axis xyz="0 1 0"/><limit lower="0" upper="1.5" effort="1" velocity="1"/></joint>
  <sinew:finger name="finger" joints="j1 j2">
    <sinew:tension min="5" max="150"/>
    <sinew:tendon name="flex1">
      <sinew:site link="base" xyz="0.004 0 -0.020"/>
      <sinew:site link="base" xyz="0.004 0 -0.006"/>
      <sinew:site link="l1" xyz="0.004 0 0.006"/>
      <sinew:site link="l1" xyz="0.004 0 0.034"/>
      <sinew:site link="l2" xyz="0.004 0 0.006"/>
    </sinew:tendon>
    <sinew:tendon name="flex2">
      <sinew:site link="base" xyz="-0.006 0 -0.020"/>
      <sinew:site link="base" xyz="-0.006 0 -0.002"/>
      <sinew:site link="l1" xyz="-0.006 0 0.002"/>
      <sinew:site link="l1" xyz="0.0045 0 0.034"/>
      <sinew:site link="l2" xyz="0.0045 0 0.006"/>
    </sinew:tendon>
    <sinew:tendon name="ext">
      <sinew:route joint="j1" radius="-0.001"/>
      <sinew:site link="l1" xyz="-0.006 0 0.038"/>
      <sinew:site link="l2" xyz="-0.006 0 0.002"/>
    </sinew:tendon>
  </sinew:finger>
</robot>"#,
    );
    for o in all_options() {
        let err = export(&hand, &o).unwrap_err();
        assert_eq!(
            err,
            ExportError::MixedTendon {
                finger: "finger".into(),
                tendon: "ext".into()
            }
        );
        let message = err.to_string();
        assert!(message.contains("tendon `ext`") && message.contains("wrapping"));
    }
}

#[test]
fn every_guided_hand_exports_spatial_tendons_for_its_site_tendons() {
    for path in hand_files() {
        let hand = Hand::from_file(&path).unwrap();
        if !hand.fingers().iter().any(|f| f.posture_dependent()) {
            continue;
        }
        for o in all_options() {
            let e =
                export_with_report(&hand, &o).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            let doc = Document::parse(&e.xml).unwrap();
            let mut spatial = 0;
            let mut sites = 0;
            for finger in hand.fingers() {
                for (k, t) in finger.tendons().iter().enumerate() {
                    let guided = finger.routing().is_some_and(|r| r.site_count(k) > 0);
                    let tag = if guided { "spatial" } else { "fixed" };
                    assert_eq!(named(&doc, tag, &t.name).len(), 1, "{}", t.name);
                    if guided {
                        spatial += 1;
                        sites += t.sites.len();
                        for (j, s) in t.sites.iter().enumerate() {
                            let node = named(&doc, "site", &format!("{}_site{j}", t.name));
                            assert_eq!(node.len(), 1);
                            let body = node[0].parent().unwrap();
                            assert_eq!(body.attribute("name"), Some(s.link.as_str()));
                            assert_eq!(attr_nums(node[0], "pos"), s.xyz);
                        }
                    }
                    let gear = elements(&doc, "actuator")[0]
                        .children()
                        .find(|a| a.attribute("tendon") == Some(t.name.as_str()))
                        .map(|a| attr_nums(a, "gear"));
                    assert_eq!(gear, Some(vec![if guided { -1.0 } else { 1.0 }]));
                }
            }
            assert_eq!((e.report.spatial_tendons, e.report.sites), (spatial, sites));
            assert!(spatial > 0);
        }
    }
}

#[test]
fn hands_without_guide_sites_have_no_spatial_tendons_or_sites() {
    for path in hand_files() {
        let hand = Hand::from_file(&path).unwrap();
        if hand.fingers().iter().any(|f| f.posture_dependent()) {
            continue;
        }
        for o in all_options() {
            let e = export_with_report(&hand, &o).unwrap();
            assert_eq!((e.report.spatial_tendons, e.report.sites), (0, 0));
            assert!(!e.xml.contains("<spatial") && !e.xml.contains("<site"));
            assert!(!e.xml.contains("gear=\"-1\""));
        }
    }
}

// ---------------------------------------------------------------------------------------
// Hardening, second round (issue 25): what MuJoCo refused is written so that it loads
// (crates/sinew-python/tests/test_mujoco_hardening.py loads and steps the same cases).

/// A moving link `m` on joint `jm` (below l1) with the given `<inertial>` body.
fn moving_link(inertial: &str, axis: &str) -> String {
    format!(
        r#"<link name="m"><inertial>{inertial}</inertial></link>
  <joint name="jm" type="revolute"><parent link="l1"/><child link="m"/>
    <axis xyz="{axis}"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
    <mimic joint="j1"/></joint>"#
    )
}

/// The principal moments written for link `name`, and whether a `quat` came with them.
fn written_moments(xml: &str, name: &str) -> (Vec<f64>, bool) {
    let doc = Document::parse(xml).unwrap();
    let body = named(&doc, "body", name)[0];
    let ine = body
        .children()
        .find(|n| n.has_tag_name("inertial"))
        .unwrap();
    assert!(ine.attribute("fullinertia").is_none(), "{xml}");
    (
        attr_nums(ine, "diaginertia"),
        ine.attribute("quat").is_some(),
    )
}

/// MuJoCo's test, exactly as it makes it: every moment ≥ 0 and A + B ≥ C in doubles.
fn mujoco_accepts(d: &[f64]) -> bool {
    d.iter().all(|&e| e >= 0.0) && (0..3).all(|k| d[(k + 1) % 3] + d[(k + 2) % 3] >= d[k])
}

#[test]
fn inertias_at_mujocos_bounds_are_written_as_balanced_principal_moments() {
    // The triangle inequality broken by one ulp (the fuzz run's 1e-19 relative rounds here).
    let c = f64::from_bits(2e-6_f64.to_bits() + 1);
    let diag = format!(
        r#"<mass value="0.01"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="{c:e}"/>"#
    );
    // Met with equality, then rotated by the inertial rpy.
    let equal_rotated = r#"<origin rpy="0.3 -0.7 1.1"/><mass value="0.01"/>
      <inertia ixx="1e-6" ixy="0" ixz="0" iyy="2e-6" iyz="0" izz="3e-6"/>"#;
    // A near rod (ixx = 1e-14), rotated.
    let rod_rotated = r#"<origin rpy="0.4 0.2 -0.9"/><mass value="0.01"/>
      <inertia ixx="1e-14" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/>"#;
    for (what, inertial, rotated) in [
        ("one ulp over", diag.as_str(), false),
        ("equal, rotated", equal_rotated, true),
        ("rod, rotated", rod_rotated, true),
    ] {
        let hand = load(&inline_hand(&moving_link(inertial, "0 1 0")));
        let xml = export(&hand, &ExportOptions::default()).unwrap();
        let (d, quat) = written_moments(&xml, "m");
        assert_eq!(quat, rotated, "{what}: {xml}");
        assert!(mujoco_accepts(&d), "{what}: {d:?}");
        let trace: f64 = d.iter().sum();
        let want = match what {
            "one ulp over" => 4e-6,
            "equal, rotated" => 6e-6,
            _ => 2e-6 + 1e-14,
        };
        assert!((trace - want).abs() < 1e-15, "{what}: {d:?}");
    }
    // A tensor well inside the bounds keeps its exact fullinertia.
    let inside = r#"<origin rpy="0.3 -0.7 1.1"/><mass value="0.01"/>
      <inertia ixx="1e-6" ixy="0" ixz="0" iyy="1.5e-6" iyz="0" izz="2e-6"/>"#;
    let hand = load(&inline_hand(&moving_link(inside, "0 1 0")));
    let xml = export(&hand, &ExportOptions::default()).unwrap();
    let doc = Document::parse(&xml).unwrap();
    let body = named(&doc, "body", "m")[0];
    let ine = body
        .children()
        .find(|n| n.has_tag_name("inertial"))
        .unwrap();
    assert!(ine.attribute("fullinertia").is_some(), "{xml}");
}

#[test]
fn a_tiny_joint_axis_is_written_as_a_unit_axis() {
    // Length 1e-11: passes the loader's 1e-12, but MuJoCo refuses axes under MJ_MIN_AXIS.
    let inertial = r#"<mass value="0.01"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/>"#;
    let hand = load(&inline_hand(&moving_link(inertial, "0 6e-12 8e-12")));
    let xml = export(&hand, &ExportOptions::default()).unwrap();
    let doc = Document::parse(&xml).unwrap();
    let axis = attr_nums(body_joint(&doc, "jm").unwrap(), "axis");
    let n = axis.iter().map(|a| a * a).sum::<f64>().sqrt();
    assert!(
        (n - 1.0).abs() < 1e-15 && n > sinew_mjcf::MJ_MIN_AXIS,
        "{axis:?}"
    );
    assert!(
        (axis[1] - 0.6).abs() < 1e-15 && (axis[2] - 0.8).abs() < 1e-15,
        "{axis:?}"
    );
    // A unit axis is written as given.
    let xml = export(&load(&inline_hand("")), &ExportOptions::default()).unwrap();
    assert!(xml.contains("axis=\"0 1 0\""), "{xml}");
}

#[test]
fn padding_is_large_enough_to_step_and_the_arena_is_sized_for_many_contacts() {
    const { assert!(PAD_MASS >= 1e-3 && PAD_INERTIA >= 1e-6) };
    // 128 overlapping spheres on a moving link and 128 on the base: up to 16 384 contacts.
    let spheres = |n: usize| {
        "<collision><geometry><sphere radius=\"0.05\"/></geometry></collision>".repeat(n)
    };
    let text = inline_hand(&format!(
        r#"<link name="blob">{}</link>
  <joint name="bf" type="fixed"><parent link="l1"/><child link="blob"/></joint>"#,
        spheres(128)
    ))
    .replace(
        "<link name=\"base\"/>",
        &format!("<link name=\"base\">{}</link>", spheres(128)),
    );
    let xml = export(&load(&text), &ExportOptions::default()).unwrap();
    let doc = Document::parse(&xml).unwrap();
    let size = elements(&doc, "size");
    assert_eq!(size.len(), 1, "{xml}");
    let mem = size[0].attribute("memory").unwrap();
    let mib: u64 = mem.strip_suffix('M').unwrap().parse().unwrap();
    // At least 1 KiB per possible contact.
    assert!(mib >= 16_384 / 1024 + 16, "{mem}");
    // A hand with a few shapes leaves the arena to MuJoCo.
    for path in hand_files() {
        let xml = export(&Hand::from_file(&path).unwrap(), &ExportOptions::default()).unwrap();
        assert!(!xml.contains("<size"), "{}", path.display());
    }
}

#[test]
fn a_shape_whose_half_size_rounds_to_zero_is_skipped_with_a_note() {
    // MuJoCo: "size must be positive"; 0.5 · 5e-324 is 0.
    let text = inline_hand("").replace(
        "<link name=\"base\"/>",
        r#"<link name="base"><collision><geometry><box size="0.02 5e-324 0.06"/></geometry></collision></link>"#,
    );
    let e = export_with_report(&load(&text), &ExportOptions::default()).unwrap();
    assert_eq!(e.report.collision_geoms, 0, "{}", e.xml);
    assert!(
        e.report.notes.iter().any(|n| n.contains("not positive")),
        "{:?}",
        e.report.notes
    );
}
