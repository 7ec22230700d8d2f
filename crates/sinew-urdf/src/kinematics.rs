//! Checks of the plain-URDF part that urdf-rs does not make: unique link and joint names,
//! parent/child links and mimic targets that exist. Also collects the joint table that the
//! finger checks use, with positions.

use std::collections::{HashMap, HashSet};

use roxmltree::Node;

use crate::Problem;
use crate::source::Source;

/// What the finger checks need to know about one URDF joint.
#[derive(Debug, Clone)]
pub(crate) struct JointInfo {
    /// The `type` attribute as written (empty when missing).
    pub(crate) joint_type: String,
    /// The joint named by `<mimic joint="…">`, if any.
    pub(crate) mimic: Option<String>,
    /// `<mimic multiplier offset>` (defaults 1 and 0).
    pub(crate) mimic_factors: (f64, f64),
    /// The `<parent link>` (empty when missing).
    pub(crate) parent: String,
    /// The `<child link>` (empty when missing).
    pub(crate) child: String,
    /// `<origin xyz>` (default 0), m; NaN where a number does not parse (urdf-rs reports it).
    pub(crate) xyz: [f64; 3],
    /// `<origin rpy>` (default 0), rad.
    pub(crate) rpy: [f64; 3],
    /// `<axis xyz>` (default 1 0 0).
    pub(crate) axis: [f64; 3],
    /// `<limit lower upper>` (defaults 0, as urdf-rs).
    pub(crate) limits: [f64; 2],
}

/// The URDF joints by name (first definition wins), in document order of names.
#[derive(Debug, Default)]
pub(crate) struct JointTable {
    pub(crate) joints: HashMap<String, JointInfo>,
    pub(crate) order: Vec<String>,
    /// The defined links.
    pub(crate) links: HashSet<String>,
    /// The joint whose child each link is (first definition wins).
    pub(crate) parent_joint: HashMap<String, String>,
}

impl JointTable {
    /// Joints usable in a finger (revolute or continuous, not mimic), comma-separated.
    pub(crate) fn candidates(&self) -> String {
        let names: Vec<&str> = self
            .order
            .iter()
            .filter(|n| {
                self.joints.get(*n).is_some_and(|j| {
                    j.mimic.is_none() && matches!(j.joint_type.as_str(), "revolute" | "continuous")
                })
            })
            .map(String::as_str)
            .collect();
        if names.is_empty() {
            "none".to_owned()
        } else {
            names.join(", ")
        }
    }
}

/// Whether `node` is a plain URDF element called `name` (urdf-rs ignores namespaces, and so
/// do we for URDF elements, except our own).
fn is_urdf(node: Node<'_, '_>, name: &str) -> bool {
    node.is_element()
        && node.tag_name().name() == name
        && node.tag_name().namespace() != Some(crate::source::SINEW_NS)
}

/// Checks links and joints under `robot`; returns the joint table.
pub(crate) fn check(src: &mut Source<'_, '_>, robot: Node<'_, '_>) -> JointTable {
    let mut links: HashMap<String, u32> = HashMap::new();
    for link in robot.children().filter(|n| is_urdf(*n, "link")) {
        let Some(name) = link.attribute("name") else {
            src.report(
                src.node(link),
                Problem::MissingAttribute {
                    element: "link".into(),
                    attribute: "name",
                    expected: "a unique link name",
                },
            );
            continue;
        };
        let line = src.line(link);
        if let Some(&first_line) = links.get(name) {
            src.report(
                src.node(link),
                Problem::DuplicateLink {
                    name: name.into(),
                    first_line,
                },
            );
        } else {
            links.insert(name.to_owned(), line);
        }
    }

    let mut table = JointTable {
        links: links.keys().cloned().collect(),
        ..JointTable::default()
    };
    let mut first_lines: HashMap<String, u32> = HashMap::new();
    let mut mimics: Vec<(Node<'_, '_>, String, String)> = Vec::new();
    for joint in robot.children().filter(|n| is_urdf(*n, "joint")) {
        let Some(name) = joint.attribute("name") else {
            src.report(
                src.node(joint),
                Problem::MissingAttribute {
                    element: "joint".into(),
                    attribute: "name",
                    expected: "a unique joint name",
                },
            );
            continue;
        };
        if let Some(&first_line) = first_lines.get(name) {
            src.report(
                src.node(joint),
                Problem::DuplicateJoint {
                    name: name.into(),
                    first_line,
                },
            );
            continue;
        }
        first_lines.insert(name.to_owned(), src.line(joint));
        for role in ["parent", "child"] {
            for end in joint.children().filter(|n| is_urdf(*n, role)) {
                match end.attribute("link") {
                    Some(link) if links.contains_key(link) => {}
                    Some(link) => src.report(
                        src.node(end),
                        Problem::DanglingLink {
                            joint: name.into(),
                            role: if role == "parent" { "parent" } else { "child" },
                            link: link.into(),
                        },
                    ),
                    None => src.report(
                        src.node(end),
                        Problem::MissingAttribute {
                            element: role.into(),
                            attribute: "link",
                            expected: "the name of a defined link",
                        },
                    ),
                }
            }
        }
        // A movable joint's axis must be a non-zero finite vector (urdf-rs accepts any).
        if matches!(
            joint.attribute("type"),
            Some("revolute" | "continuous" | "prismatic")
        ) && let Some(axis) = joint.children().find(|n| is_urdf(*n, "axis"))
            && let Some(xyz) = axis.attribute("xyz")
        {
            let v: Vec<f64> = xyz
                .split_whitespace()
                .map(|t| t.parse::<f64>().unwrap_or(f64::NAN))
                .collect();
            let usable = v.len() == 3
                && v.iter().all(|x| x.is_finite())
                && v.iter().map(|x| x * x).sum::<f64>() > 1e-24;
            if !usable {
                src.report(
                    src.node(axis),
                    Problem::BadAxis {
                        joint: name.into(),
                        xyz: xyz.into(),
                    },
                );
            }
        }
        let mimic = joint
            .children()
            .find(|n| is_urdf(*n, "mimic"))
            .map(|m| (m, m.attribute("joint").unwrap_or("").to_owned()));
        if let Some((node, target)) = &mimic {
            mimics.push((*node, name.to_owned(), target.clone()));
        }
        let info = joint_info(joint, mimic.map(|(_, t)| t));
        if !info.child.is_empty() {
            table
                .parent_joint
                .entry(info.child.clone())
                .or_insert_with(|| name.to_owned());
        }
        table.order.push(name.to_owned());
        table.joints.insert(name.to_owned(), info);
    }
    for (node, joint, target) in mimics {
        if !table.joints.contains_key(&target) {
            src.report(src.node(node), Problem::DanglingMimic { joint, target });
        }
    }
    table
}

/// Three numbers from an attribute, `default` when it is absent; NaN where a number does not
/// parse or the count is wrong (urdf-rs reports such a file).
fn triple(node: Option<Node<'_, '_>>, attribute: &str, default: [f64; 3]) -> [f64; 3] {
    let Some(text) = node.and_then(|n| n.attribute(attribute)) else {
        return default;
    };
    let v: Vec<f64> = text
        .split_whitespace()
        .map(|t| t.parse::<f64>().unwrap_or(f64::NAN))
        .collect();
    match v.as_slice() {
        [x, y, z] => [*x, *y, *z],
        _ => [f64::NAN; 3],
    }
}

/// One number from an attribute, `default` when absent, NaN when it does not parse.
fn single(node: Option<Node<'_, '_>>, attribute: &str, default: f64) -> f64 {
    node.and_then(|n| n.attribute(attribute))
        .map_or(default, |t| t.trim().parse().unwrap_or(f64::NAN))
}

/// The geometry, limits and mimic factors of one `<joint>`.
fn joint_info(joint: Node<'_, '_>, mimic: Option<String>) -> JointInfo {
    let child = |name: &str| joint.children().find(|n| is_urdf(*n, name));
    let link_of = |name: &str| {
        child(name)
            .and_then(|n| n.attribute("link"))
            .unwrap_or("")
            .to_owned()
    };
    let origin = child("origin");
    let limit = child("limit");
    let mimic_node = child("mimic");
    JointInfo {
        joint_type: joint.attribute("type").unwrap_or("").to_owned(),
        mimic,
        mimic_factors: (
            single(mimic_node, "multiplier", 1.0),
            single(mimic_node, "offset", 0.0),
        ),
        parent: link_of("parent"),
        child: link_of("child"),
        xyz: triple(origin, "xyz", [0.0; 3]),
        rpy: triple(origin, "rpy", [0.0; 3]),
        axis: triple(child("axis"), "xyz", [1.0, 0.0, 0.0]),
        limits: [single(limit, "lower", 0.0), single(limit, "upper", 0.0)],
    }
}
