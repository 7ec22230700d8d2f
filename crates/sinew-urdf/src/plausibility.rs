//! Checks that the numbers of the plain-URDF part are physically plausible (not merely
//! finite), that names are not empty, that `<mimic>` couplings can be expressed, and that the
//! link tree and the geometry stay within what a simulator (and MuJoCo, see docs/mujoco.md)
//! can take. The ranges are generous: a hand is far inside all of them, and a value outside
//! one is a typo or a corrupted file. Each range is documented in docs/hand-format.md.

use std::collections::HashMap;

use roxmltree::{Attribute, Node};

use crate::Problem;
use crate::source::{SINEW_NS, Source, display_name, is_sinew};

/// Largest mass of one link, kg.
pub const MAX_MASS: f64 = 1e3;
/// Largest magnitude of an inertia-tensor entry, kg·m².
pub const MAX_INERTIA: f64 = 1e3;
/// Largest magnitude of a length (an origin, a shape's size, a site position, a prismatic
/// limit), m.
pub const MAX_LENGTH: f64 = 1e3;
/// Largest magnitude of an angle (an `rpy`, a revolute limit), rad.
pub const MAX_ANGLE: f64 = 1e3;
/// Largest magnitude of a `<mimic>` multiplier (dimensionless) and offset (rad or m).
pub const MAX_MIMIC: f64 = 1e3;
/// Largest joint damping (N·m·s/rad or N·s/m) and friction (N·m or N).
pub const MAX_DYNAMICS: f64 = 1e3;
/// Deepest chain of links from a root (a hand needs a few dozen; MuJoCo's XML reader refuses
/// bodies nested more than 496 deep).
pub const MAX_TREE_DEPTH: usize = 256;
/// Most collision shapes in one file: `<collision>` elements, counting the `<visual>`s of a
/// link without `<collision>` (the MJCF export makes them collision geoms by default). Each
/// pair of shapes on different links may touch, and a simulator allocates for every contact.
pub const MAX_COLLISION_SHAPES: usize = 256;

const MASS_RANGE: &str = "a mass of at most 1e3 kg";
const INERTIA_RANGE: &str = "entries within ±1e3 kg·m²";
const LENGTH_RANGE: &str = "lengths within ±1e3 m";
const SIZE_RANGE: &str = "sizes of at most 1e3 m";
const ANGLE_RANGE: &str = "angles within ±1e3 rad";
const LIMIT_RANGE: &str = "limits within ±1e3 (rad or m), or ±inf for none";
const MIMIC_RANGE: &str = "a finite number within ±1e3";
const RGBA_RANGE: &str = "four numbers in [0, 1]";
const DYNAMICS_RANGE: &str = "a value in [0, 1e3] (N·m·s/rad or N·s/m; N·m or N)";

fn is_urdf(node: Node<'_, '_>, name: &str) -> bool {
    node.is_element()
        && node.tag_name().name() == name
        && node.tag_name().namespace() != Some(SINEW_NS)
}

fn child<'a, 'input>(node: Node<'a, 'input>, name: &str) -> Option<Node<'a, 'input>> {
    node.children().find(|n| is_urdf(*n, name))
}

/// Reports `attr` of `node` unless every number in it is accepted by `ok`. Text that does not
/// parse as numbers is left to urdf-rs.
fn check_numbers(
    src: &mut Source<'_, '_>,
    node: Node<'_, '_>,
    attribute: &str,
    ok: impl Fn(f64) -> bool,
    range: &'static str,
) {
    let Some(attr) = node.attributes().find(|a| a.name() == attribute) else {
        return;
    };
    let Ok(values) = attr
        .value()
        .split_whitespace()
        .map(str::parse::<f64>)
        .collect::<Result<Vec<f64>, _>>()
    else {
        return;
    };
    if values.iter().any(|v| !ok(*v)) {
        report(src, node, &attr, range);
    }
}

fn report(
    src: &mut Source<'_, '_>,
    node: Node<'_, '_>,
    attr: &Attribute<'_, '_>,
    range: &'static str,
) {
    src.report(
        src.attr(attr),
        Problem::Implausible {
            element: display_name(node),
            attribute: attr.name().to_owned(),
            value: attr.value().to_owned(),
            range,
        },
    );
}

fn within(max: f64) -> impl Fn(f64) -> bool {
    move |v| v.abs() <= max
}

fn check_origin(src: &mut Source<'_, '_>, node: Node<'_, '_>) {
    if let Some(o) = child(node, "origin") {
        check_numbers(src, o, "xyz", within(MAX_LENGTH), LENGTH_RANGE);
        check_numbers(src, o, "rpy", within(MAX_ANGLE), ANGLE_RANGE);
    }
}

fn check_empty_name(src: &mut Source<'_, '_>, node: Node<'_, '_>) {
    if let Some(attr) = node.attributes().find(|a| a.name() == "name")
        && attr.value().trim().is_empty()
    {
        src.report(
            src.attr(&attr),
            Problem::EmptyName {
                element: display_name(node),
            },
        );
    }
}

/// The shapes and colours of one `<visual>` or `<collision>`.
fn check_shape(src: &mut Source<'_, '_>, node: Node<'_, '_>) {
    check_origin(src, node);
    if let Some(g) = child(node, "geometry") {
        // Degenerate (zero or negative) shapes are skipped by the export, with a note.
        let size = within(MAX_LENGTH);
        for (shape, attrs) in [
            ("box", &["size"][..]),
            ("cylinder", &["radius", "length"][..]),
            ("capsule", &["radius", "length"][..]),
            ("sphere", &["radius"][..]),
        ] {
            for s in g.children().filter(|n| is_urdf(*n, shape)) {
                for a in attrs {
                    check_numbers(src, s, a, &size, SIZE_RANGE);
                }
            }
        }
    }
    for m in node.children().filter(|n| is_urdf(*n, "material")) {
        check_colour(src, m);
    }
}

fn check_colour(src: &mut Source<'_, '_>, material: Node<'_, '_>) {
    for c in material.children().filter(|n| is_urdf(*n, "color")) {
        check_numbers(src, c, "rgba", |v| (0.0..=1.0).contains(&v), RGBA_RANGE);
    }
}

/// Runs every check of this module on the children of `<robot>`.
pub(crate) fn check(src: &mut Source<'_, '_>, robot: Node<'_, '_>) {
    for node in robot.descendants().filter(Node::is_element) {
        let sinew = is_sinew(node);
        let named = matches!(node.tag_name().name(), "link" | "joint" | "material")
            && !sinew
            && node.parent_element() == Some(robot);
        if named || (sinew && matches!(node.tag_name().name(), "finger" | "tendon")) {
            check_empty_name(src, node);
        }
        if sinew && node.tag_name().name() == "site" {
            // Non-finite numbers are reported by the site reader.
            let ok = |v: f64| !v.is_finite() || v.abs() <= MAX_LENGTH;
            check_numbers(src, node, "xyz", ok, LENGTH_RANGE);
        }
    }
    let mut collisions = 0usize;
    for link in robot.children().filter(|n| is_urdf(*n, "link")) {
        if let Some(ine) = child(link, "inertial") {
            check_origin(src, ine);
            if let Some(m) = child(ine, "mass") {
                check_numbers(
                    src,
                    m,
                    "value",
                    // A negative mass is refused by the export and the simulator.
                    within(MAX_MASS),
                    MASS_RANGE,
                );
            }
            if let Some(i) = child(ine, "inertia") {
                for a in ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"] {
                    check_numbers(src, i, a, within(MAX_INERTIA), INERTIA_RANGE);
                }
            }
        }
        for v in link.children().filter(|n| is_urdf(*n, "visual")) {
            check_shape(src, v);
        }
        let has_collision = child(link, "collision").is_some();
        for c in link
            .children()
            .filter(|n| is_urdf(*n, "collision") || !has_collision && is_urdf(*n, "visual"))
        {
            collisions += 1;
            if collisions == MAX_COLLISION_SHAPES + 1 {
                src.report(
                    src.node(c),
                    Problem::TooManyShapes {
                        max: MAX_COLLISION_SHAPES,
                    },
                );
            }
            if is_urdf(c, "collision") {
                check_shape(src, c);
            }
        }
    }
    for m in robot.children().filter(|n| is_urdf(*n, "material")) {
        check_colour(src, m);
    }

    // Joints: numbers, mimic couplings, and the depth of the link tree.
    let joints: Vec<Node<'_, '_>> = robot.children().filter(|n| is_urdf(*n, "joint")).collect();
    let mut kind: HashMap<&str, &str> = HashMap::new();
    let mut parent_of: HashMap<&str, (&str, Node<'_, '_>)> = HashMap::new();
    for j in &joints {
        if let Some(name) = j.attribute("name") {
            kind.entry(name)
                .or_insert(j.attribute("type").unwrap_or(""));
        }
        let link = |role: &str| child(*j, role).and_then(|n| n.attribute("link"));
        if let (Some(p), Some(c)) = (link("parent"), link("child")) {
            parent_of.entry(c).or_insert((p, *j));
        }
    }
    for j in &joints {
        check_origin(src, *j);
        let name = j.attribute("name").unwrap_or("");
        if let Some(l) = child(*j, "limit") {
            let ok = |v: f64| v.is_infinite() || v.abs() <= MAX_LENGTH.max(MAX_ANGLE);
            check_numbers(src, l, "lower", ok, LIMIT_RANGE);
            check_numbers(src, l, "upper", ok, LIMIT_RANGE);
        }
        if let Some(d) = child(*j, "dynamics") {
            let ok = |v: f64| (0.0..=MAX_DYNAMICS).contains(&v);
            check_numbers(src, d, "damping", ok, DYNAMICS_RANGE);
            check_numbers(src, d, "friction", ok, DYNAMICS_RANGE);
        }
        if let Some(m) = child(*j, "mimic") {
            check_numbers(src, m, "multiplier", within(MAX_MIMIC), MIMIC_RANGE);
            check_numbers(src, m, "offset", within(MAX_MIMIC), MIMIC_RANGE);
            let target = m.attribute("joint").unwrap_or("");
            let reason = if target == name && !name.is_empty() {
                Some("a joint cannot mimic itself")
            } else {
                match kind.get(target) {
                    // A fixed master holds the mimic at its offset; an unknown one is reported
                    // by the kinematics checks.
                    Some(&("revolute" | "continuous" | "prismatic" | "fixed")) | None => None,
                    Some(_) => Some(
                        "the mimicked joint must be revolute, continuous, prismatic or fixed (a \
                         coupling is between two scalar joint values)",
                    ),
                }
            };
            if let Some(reason) = reason {
                src.report(
                    src.node(m),
                    Problem::BadMimic {
                        joint: name.to_owned(),
                        target: target.to_owned(),
                        reason,
                    },
                );
            }
        }
    }
    // Depth of each joint's child link, memoised; a cycle (reported elsewhere) stops the walk.
    let mut depth: HashMap<&str, usize> = HashMap::new();
    for j in &joints {
        let Some(start) = child(*j, "child").and_then(|n| n.attribute("link")) else {
            continue;
        };
        let mut path: Vec<&str> = Vec::new();
        let mut cur = start;
        let base = loop {
            if let Some(&d) = depth.get(cur) {
                break d;
            }
            match parent_of.get(cur) {
                Some(&(p, _)) if path.len() <= joints.len() => {
                    path.push(cur);
                    cur = p;
                }
                _ => break 0,
            }
        };
        for (k, link) in path.iter().rev().enumerate() {
            depth.insert(link, base + k + 1);
        }
        let d = depth.get(start).copied().unwrap_or(0);
        if d == MAX_TREE_DEPTH + 1 && parent_of.get(start).is_some_and(|(_, n)| n == j) {
            src.report(
                src.node(*j),
                Problem::TreeTooDeep {
                    link: start.to_owned(),
                    max: MAX_TREE_DEPTH,
                },
            );
        }
    }
}
