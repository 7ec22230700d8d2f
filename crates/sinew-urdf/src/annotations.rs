//! Reading and validating the `urn:sinew:tendon:1` annotations: fingers, tendons, routes,
//! tension bounds and internal weights, into validated [`Finger`]s.

use std::collections::HashMap;

use roxmltree::{Attribute, Node};
use sinew_core::{
    MAX_JOINTS, ModelError, RoutingEval, TendonMap, TensionBounds, WorkspaceSurvey, sample_postures,
};

use crate::kinematics::JointTable;
use crate::source::{Source, display_name, is_sinew};
use crate::{Finger, Location, Problem, Site, Tendon, TensionGauge, sites};

const FINGER_ATTRS: &str = "name, joints, tension_gauge";
const TENSION_ATTRS: &str = "min, max";
const TENDON_ATTRS: &str = "name, stiffness, damping, conduit_friction, wrap_angle, gauge_offset";
const ROUTE_ATTRS: &str = "joint, radius";
const SITE_ATTRS: &str = "link, xyz";
const TENDON_CHILDREN: &str = "<sinew:route>, <sinew:site>";
const INTERNAL_ATTRS: &str = "weights";
const FINGER_CHILDREN: &str = "<sinew:tension>, <sinew:tendon>, <sinew:internal>";

/// Names already taken in the hand: fingers, tendons and joints, with where they were first
/// used.
#[derive(Default)]
struct Taken {
    fingers: HashMap<String, u32>,
    tendons: HashMap<String, u32>,
    joints: HashMap<String, String>,
}

/// Reads every `<sinew:finger>` under `robot`. Problems go to `src`; only fingers without
/// problems are returned.
pub(crate) fn read_fingers(
    src: &mut Source<'_, '_>,
    robot: Node<'_, '_>,
    joints: &JointTable,
) -> Vec<Finger> {
    check_placement(src, robot);
    let mut taken = Taken::default();
    let mut fingers = Vec::new();
    let mut any = false;
    for node in robot.children().filter(|n| is_sinew(*n)) {
        if node.tag_name().name() != "finger" {
            continue; // reported by check_placement
        }
        any = true;
        let before = src.problems.len();
        let finger = read_finger(src, node, joints, &mut taken);
        if src.problems.len() == before {
            fingers.extend(finger);
        }
    }
    if !any {
        let stray = robot
            .children()
            .find(|n| n.is_element() && n.tag_name().name() == "finger");
        let hint = match stray.and_then(|n| n.tag_name().namespace()) {
            Some(ns) => format!(" (a <finger> in namespace \"{ns}\" was found and ignored)"),
            None if stray.is_some() => {
                " (a <finger> without namespace was found and ignored)".into()
            }
            None => String::new(),
        };
        src.report(src.node(robot), Problem::NoFingers { hint });
    }
    fingers
}

/// Reports sinew elements where the format has no place for them.
fn check_placement(src: &mut Source<'_, '_>, robot: Node<'_, '_>) {
    for node in robot.descendants().filter(|n| is_sinew(*n)) {
        let Some(parent) = node.parent_element() else {
            continue;
        };
        let (ok, allowed) = if parent == robot {
            (node.tag_name().name() == "finger", "<sinew:finger>")
        } else if is_sinew(parent) {
            // Children of sinew elements are checked where those are read.
            continue;
        } else {
            (
                false,
                "nothing from the sinew namespace (annotations go under <robot>)",
            )
        };
        if !ok {
            src.report(
                src.node(node),
                Problem::UnexpectedElement {
                    element: display_name(node),
                    parent: display_name(parent),
                    allowed,
                },
            );
        }
    }
}

/// Reports attributes of `node` not in `allowed`.
fn check_attributes(src: &mut Source<'_, '_>, node: Node<'_, '_>, allowed: &'static str) {
    for attr in node.attributes() {
        if !allowed.split(", ").any(|a| a == attr.name()) {
            src.report(
                src.attr(&attr),
                Problem::UnknownAttribute {
                    element: display_name(node),
                    attribute: attr.name().to_owned(),
                    allowed,
                },
            );
        }
    }
}

/// Reports element children of a leaf element (route, tension, internal).
fn check_leaf(src: &mut Source<'_, '_>, node: Node<'_, '_>) {
    for child in node.children().filter(Node::is_element) {
        src.report(
            src.node(child),
            Problem::UnexpectedElement {
                element: display_name(child),
                parent: display_name(node),
                allowed: "no child elements",
            },
        );
    }
}

fn find_attr<'a, 'input>(node: Node<'a, 'input>, name: &str) -> Option<Attribute<'a, 'input>> {
    node.attributes().find(|a| a.name() == name)
}

/// A required attribute; reports it when missing.
fn required<'a, 'input>(
    src: &mut Source<'_, '_>,
    node: Node<'a, 'input>,
    attribute: &'static str,
    expected: &'static str,
) -> Option<Attribute<'a, 'input>> {
    let found = find_attr(node, attribute);
    if found.is_none() {
        src.report(
            src.node(node),
            Problem::MissingAttribute {
                element: display_name(node),
                attribute,
                expected,
            },
        );
    }
    found
}

/// Parses one finite number; reports it otherwise.
fn number(
    src: &mut Source<'_, '_>,
    node: Node<'_, '_>,
    attr: &Attribute<'_, '_>,
    expected: &'static str,
) -> Option<f64> {
    match attr.value().trim().parse::<f64>() {
        Ok(v) if v.is_finite() => Some(v),
        _ => {
            src.report(
                src.attr(attr),
                Problem::InvalidNumber {
                    element: display_name(node),
                    attribute: attr.name().to_owned(),
                    value: attr.value().to_owned(),
                    expected,
                },
            );
            None
        }
    }
}

/// A required finite-number attribute.
fn required_number(
    src: &mut Source<'_, '_>,
    node: Node<'_, '_>,
    attribute: &'static str,
    expected: &'static str,
) -> Option<f64> {
    let attr = required(src, node, attribute, expected)?;
    number(src, node, &attr, expected)
}

/// A `<sinew:route>` as read.
pub(crate) struct Route {
    /// Row index in the finger's joints.
    pub(crate) joint: usize,
    /// The signed radius, m.
    pub(crate) radius: f64,
    /// Where the element starts.
    pub(crate) at: Location,
}

/// A tendon as read, before the model is built.
pub(crate) struct RawTendon {
    pub(crate) tendon: Tendon,
    pub(crate) routes: Vec<Route>,
    /// Where each site's `link` attribute starts (parallel to `tendon.sites`).
    pub(crate) site_link_at: Vec<Location>,
}

fn read_finger(
    src: &mut Source<'_, '_>,
    node: Node<'_, '_>,
    joints: &JointTable,
    taken: &mut Taken,
) -> Option<Finger> {
    check_attributes(src, node, FINGER_ATTRS);
    let location = src.node(node);
    let name = required(src, node, "name", "a unique finger name")
        .map(|a| a.value().to_owned())
        .unwrap_or_else(|| "<unnamed>".to_owned());
    let line = location.line;
    if let Some(&first_line) = taken.fingers.get(&name) {
        src.report(
            location.clone(),
            Problem::DuplicateFinger {
                name: name.clone(),
                first_line,
            },
        );
    } else {
        taken.fingers.insert(name.clone(), line);
    }

    let joint_names = read_joint_list(src, node, &name, joints, taken);
    let tension_gauge = read_tension_gauge(src, node);

    let mut tension: Option<(Node<'_, '_>, Option<(f64, f64)>)> = None;
    let mut internal: Option<(Node<'_, '_>, Option<Vec<f64>>)> = None;
    let mut tendons: Vec<(Node<'_, '_>, RawTendon)> = Vec::new();
    for child in node.children().filter(Node::is_element) {
        let kind = if is_sinew(child) {
            child.tag_name().name()
        } else {
            ""
        };
        match kind {
            "tension" => {
                if let Some((first, _)) = tension {
                    repeated(src, child, &name, first);
                    continue;
                }
                tension = Some((child, read_tension(src, child)));
            }
            "internal" => {
                if let Some((first, _)) = internal {
                    repeated(src, child, &name, first);
                    continue;
                }
                internal = Some((child, read_internal(src, child)));
            }
            "tendon" => {
                if let Some(t) = read_tendon(src, child, &name, &joint_names, joints, taken) {
                    tendons.push((child, t));
                }
            }
            _ => src.report(
                src.node(child),
                Problem::UnexpectedElement {
                    element: display_name(child),
                    parent: display_name(node),
                    allowed: FINGER_CHILDREN,
                },
            ),
        }
    }
    let joint_names = joint_names?;
    let n = joint_names.len();
    let tendon_count = node
        .children()
        .filter(|c| is_sinew(*c) && c.tag_name().name() == "tendon")
        .count();
    if tendon_count != n + 1 {
        src.report(
            location.clone(),
            Problem::TendonCount {
                finger: name.clone(),
                joints: n,
                tendons: tendon_count,
                expected: n + 1,
            },
        );
    }
    let Some((tension_node, tension_values)) = tension else {
        src.report(
            location.clone(),
            Problem::MissingTension {
                finger: name.clone(),
            },
        );
        return None;
    };
    let bounds = match tension_values.map(|(lo, hi)| TensionBounds::new(lo, hi)) {
        Some(Ok(b)) => Some(b),
        Some(Err(source)) => {
            src.report(
                src.node(tension_node),
                Problem::Bounds {
                    finger: name.clone(),
                    source,
                },
            );
            None
        }
        None => None,
    };
    if let Some((inode, Some(w))) = &internal
        && w.len() != n + 1
    {
        src.report(
            src.node(*inode),
            Problem::InternalLength {
                finger: name.clone(),
                len: w.len(),
                expected: n + 1,
            },
        );
        return None;
    }
    if tendons.len() != tendon_count || tendon_count != n + 1 {
        return None;
    }
    // R: rows = joints, columns = tendons in document order.
    let mut rows = vec![vec![0.0; n + 1]; n];
    for (k, (_, t)) in tendons.iter().enumerate() {
        for route in &t.routes {
            rows[route.joint][k] = route.radius;
        }
    }
    let mut raw: Vec<RawTendon> = tendons.into_iter().map(|(_, t)| t).collect();
    let resolved = if raw.iter().any(|t| !t.tendon.sites.is_empty()) {
        Some(sites::resolve(
            src,
            &name,
            &joint_names,
            joints,
            &mut raw,
            &location,
        )?)
    } else {
        None
    };
    let joint_limits: Vec<[f64; 2]> = joint_names
        .iter()
        .map(|j| match joints.joints.get(j) {
            Some(info) if info.joint_type == "continuous" => {
                [-std::f64::consts::PI, std::f64::consts::PI]
            }
            Some(info) => info.limits,
            None => [0.0, 0.0],
        })
        .collect();
    let reference_posture: Vec<f64> = joint_limits
        .iter()
        .map(|&[lo, hi]| if lo <= hi { 0.0_f64.clamp(lo, hi) } else { 0.0 })
        .collect();
    let unrouted = |i: usize, row: &[f64]| {
        row.iter().all(|&r| r == 0.0)
            && resolved
                .as_ref()
                .is_none_or(|res| res.crossed.iter().all(|c| !c[i]))
    };
    for (i, row) in rows.iter().enumerate() {
        if unrouted(i, row) {
            src.report(
                location.clone(),
                Problem::UnroutedJoint {
                    finger: name.clone(),
                    joint: joint_names[i].clone(),
                },
            );
        }
    }
    let internal_node = internal.as_ref().map(|(inode, _)| *inode);
    let w = match internal {
        Some((_, None)) => return None,
        Some((_, Some(w))) => Some(w),
        None => None,
    };
    if rows.iter().enumerate().any(|(i, row)| unrouted(i, row)) {
        return None;
    }
    if let Some(res) = &resolved {
        let mut bad = false;
        for (&[lower, upper], joint) in joint_limits.iter().zip(&joint_names) {
            if !(lower <= upper) {
                src.report(
                    location.clone(),
                    Problem::BadJointLimits {
                        finger: name.clone(),
                        joint: joint.clone(),
                        lower,
                        upper,
                    },
                );
                bad = true;
            }
        }
        if bad {
            return None;
        }
        let mut eval = RoutingEval::default();
        res.routing.evaluate(&reference_posture, &mut eval);
        for (i, row) in rows.iter_mut().enumerate() {
            row.copy_from_slice(&eval.radii[i][..n + 1]);
        }
    }
    let map = match TendonMap::new(&rows, w.as_deref()) {
        Ok(map) => map,
        Err(source) => {
            let at = match &source {
                ModelError::NotTendonControllable { tendon, .. } => raw
                    .get(*tendon)
                    .map(|t| t.tendon.location.clone())
                    .unwrap_or_else(|| location.clone()),
                ModelError::WrongInternalLength { .. }
                | ModelError::NonFiniteInternal { .. }
                | ModelError::SingularP { .. }
                | ModelError::NonPositiveInternal { .. } => internal_node
                    .map(|inode| src.node(inode))
                    .unwrap_or_else(|| location.clone()),
                _ => location.clone(),
            };
            let problem = match &source {
                ModelError::NotTendonControllable { tendon, .. } => {
                    Problem::NotTendonControllable {
                        finger: name.clone(),
                        tendon: raw
                            .get(*tendon)
                            .map_or("?", |t| t.tendon.name.as_str())
                            .to_owned(),
                        source,
                    }
                }
                _ => Problem::Model {
                    finger: name.clone(),
                    source,
                },
            };
            src.report(at, problem);
            return None;
        }
    };
    // A posture-dependent finger must be valid over its whole joint box (sampled).
    let workspace = match &resolved {
        None => None,
        Some(res) => {
            let postures = sample_postures(&joint_limits);
            if !sites::check_segments(src, &res.routing, &raw, &postures) {
                return None;
            }
            match WorkspaceSurvey::new(&res.routing, &map, &postures) {
                Ok(survey) => Some(survey),
                Err(failure) => {
                    src.report(
                        location.clone(),
                        Problem::WorkspaceModel {
                            finger: name.clone(),
                            posture: failure.posture,
                            samples: postures.len(),
                            source: failure.error,
                        },
                    );
                    return None;
                }
            }
        }
    };
    let bounds = bounds?;
    if let Err(source) = map.check_bounds(&bounds) {
        src.report(
            src.node(tension_node),
            Problem::Bounds {
                finger: name.clone(),
                source,
            },
        );
        return None;
    }
    if let Some(survey) = &workspace
        && let Err(source) = survey.check_bounds(&bounds)
    {
        src.report(
            src.node(tension_node),
            Problem::WorkspaceBounds {
                finger: name.clone(),
                posture: survey.worst_posture.clone(),
                source,
            },
        );
        return None;
    }
    Some(Finger {
        name,
        joints: joint_names,
        tendons: raw.into_iter().map(|t| t.tendon).collect(),
        map,
        bounds,
        tension_gauge: tension_gauge?,
        location,
        routing: resolved.map(|r| r.routing),
        joint_limits,
        reference_posture,
        workspace,
    })
}

/// The optional `tension_gauge` attribute of `<sinew:finger>`: `Some(None)` when absent,
/// `None` (after reporting) when not one of the names.
fn read_tension_gauge(
    src: &mut Source<'_, '_>,
    node: Node<'_, '_>,
) -> Option<Option<TensionGauge>> {
    let Some(attr) = find_attr(node, "tension_gauge") else {
        return Some(None);
    };
    match TensionGauge::from_name(attr.value()) {
        Some(g) => Some(Some(g)),
        None => {
            src.report(
                src.attr(&attr),
                Problem::InvalidChoice {
                    element: display_name(node),
                    attribute: "tension_gauge",
                    value: attr.value().to_owned(),
                    allowed: TensionGauge::CHOICES,
                },
            );
            None
        }
    }
}

fn repeated(src: &mut Source<'_, '_>, node: Node<'_, '_>, finger: &str, first: Node<'_, '_>) {
    src.report(
        src.node(node),
        Problem::RepeatedElement {
            element: display_name(node),
            finger: finger.to_owned(),
            first_line: src.line(first),
        },
    );
}

/// The `joints` attribute: each name defined, revolute/continuous, not mimic, listed once and
/// in no other finger. `None` when anything is wrong.
fn read_joint_list(
    src: &mut Source<'_, '_>,
    node: Node<'_, '_>,
    finger: &str,
    joints: &JointTable,
    taken: &mut Taken,
) -> Option<Vec<String>> {
    let attr = required(
        src,
        node,
        "joints",
        "the finger's actuated joints, space-separated",
    )?;
    let at = src.attr(&attr);
    let names: Vec<String> = attr.value().split_whitespace().map(str::to_owned).collect();
    let mut ok = true;
    let mut bad = |src: &mut Source<'_, '_>, problem: Problem| {
        src.report(at.clone(), problem);
        ok = false;
    };
    if names.is_empty() {
        bad(
            src,
            Problem::NoJoints {
                finger: finger.to_owned(),
            },
        );
    }
    if names.len() > MAX_JOINTS {
        bad(
            src,
            Problem::TooManyJoints {
                finger: finger.to_owned(),
                joints: names.len(),
                max: MAX_JOINTS,
            },
        );
    }
    for (i, joint) in names.iter().enumerate() {
        if names[..i].contains(joint) {
            bad(
                src,
                Problem::JointListedTwice {
                    finger: finger.to_owned(),
                    joint: joint.clone(),
                },
            );
            continue;
        }
        let Some(info) = joints.joints.get(joint) else {
            bad(
                src,
                Problem::UnknownFingerJoint {
                    finger: finger.to_owned(),
                    joint: joint.clone(),
                    candidates: joints.candidates(),
                },
            );
            continue;
        };
        if !matches!(info.joint_type.as_str(), "revolute" | "continuous") {
            bad(
                src,
                Problem::WrongJointType {
                    finger: finger.to_owned(),
                    joint: joint.clone(),
                    joint_type: info.joint_type.clone(),
                },
            );
        }
        if let Some(mimicked) = &info.mimic {
            bad(
                src,
                Problem::MimicJoint {
                    finger: finger.to_owned(),
                    joint: joint.clone(),
                    mimicked: mimicked.clone(),
                },
            );
        }
        match taken.joints.get(joint) {
            Some(other) if other != finger => bad(
                src,
                Problem::JointInTwoFingers {
                    finger: finger.to_owned(),
                    joint: joint.clone(),
                    other: other.clone(),
                },
            ),
            Some(_) => {}
            None => {
                taken.joints.insert(joint.clone(), finger.to_owned());
            }
        }
    }
    ok.then_some(names)
}

fn read_tension(src: &mut Source<'_, '_>, node: Node<'_, '_>) -> Option<(f64, f64)> {
    check_attributes(src, node, TENSION_ATTRS);
    check_leaf(src, node);
    let lo = required_number(src, node, "min", "the lower tension bound f_min in newtons");
    let hi = required_number(src, node, "max", "the upper tension bound f_max in newtons");
    Some((lo?, hi?))
}

fn read_internal(src: &mut Source<'_, '_>, node: Node<'_, '_>) -> Option<Vec<f64>> {
    check_attributes(src, node, INTERNAL_ATTRS);
    check_leaf(src, node);
    let attr = required(
        src,
        node,
        "weights",
        "one weight per tendon, space-separated",
    )?;
    let mut out = Vec::new();
    let mut ok = true;
    for word in attr.value().split_whitespace() {
        match word.parse::<f64>() {
            Ok(v) if v.is_finite() => out.push(v),
            _ => {
                src.report(
                    src.attr(&attr),
                    Problem::InvalidNumber {
                        element: display_name(node),
                        attribute: "weights".into(),
                        value: word.to_owned(),
                        expected: "finite numbers, one weight per tendon",
                    },
                );
                ok = false;
            }
        }
    }
    ok.then_some(out)
}

/// An optional non-negative finite number.
fn optional_parameter(
    src: &mut Source<'_, '_>,
    node: Node<'_, '_>,
    tendon: &str,
    attribute: &'static str,
    unit: &'static str,
) -> Option<f64> {
    let attr = find_attr(node, attribute)?;
    let v = number(src, node, &attr, "a finite number ≥ 0")?;
    if v < 0.0 {
        src.report(
            src.attr(&attr),
            Problem::NegativeValue {
                tendon: tendon.to_owned(),
                attribute,
                value: v,
                unit,
            },
        );
        return None;
    }
    Some(v)
}

fn read_tendon(
    src: &mut Source<'_, '_>,
    node: Node<'_, '_>,
    finger: &str,
    joints: &Option<Vec<String>>,
    table: &JointTable,
    taken: &mut Taken,
) -> Option<RawTendon> {
    check_attributes(src, node, TENDON_ATTRS);
    let before = src.problems.len();
    let location = src.node(node);
    let name = required(src, node, "name", "a unique tendon name")
        .map(|a| a.value().to_owned())
        .unwrap_or_else(|| "<unnamed>".to_owned());
    if let Some(&first_line) = taken.tendons.get(&name) {
        src.report(
            location.clone(),
            Problem::DuplicateTendon {
                name: name.clone(),
                first_line,
            },
        );
    } else {
        taken.tendons.insert(name.clone(), location.line);
    }
    let stiffness = optional_parameter(src, node, &name, "stiffness", "N/m");
    let damping = optional_parameter(src, node, &name, "damping", "N·s/m");
    let conduit_friction = optional_parameter(
        src,
        node,
        &name,
        "conduit_friction",
        "capstan coefficient, dimensionless",
    );
    let wrap_angle = optional_parameter(src, node, &name, "wrap_angle", "rad");
    // Signed: what the gauge reads at zero tension, N.
    let gauge_offset = find_attr(node, "gauge_offset")
        .and_then(|attr| number(src, node, &attr, "a finite number of newtons, e.g. 0.25"));
    let mut routes = Vec::new();
    let mut sites = Vec::new();
    let mut site_link_at = Vec::new();
    let mut site_nodes = Vec::new();
    let mut seen: HashMap<String, u32> = HashMap::new();
    for child in node.children().filter(Node::is_element) {
        let kind = if is_sinew(child) {
            child.tag_name().name()
        } else {
            ""
        };
        if kind == "site" {
            site_nodes.push(child);
            if let Some((site, link_at)) = read_site(src, child, &name, table) {
                sites.push(site);
                site_link_at.push(link_at);
            }
            continue;
        }
        if kind != "route" {
            src.report(
                src.node(child),
                Problem::UnexpectedElement {
                    element: display_name(child),
                    parent: display_name(node),
                    allowed: TENDON_CHILDREN,
                },
            );
            continue;
        }
        check_attributes(src, child, ROUTE_ATTRS);
        check_leaf(src, child);
        let joint = required(src, child, "joint", "one of the finger's joints");
        let radius = required_number(
            src,
            child,
            "radius",
            "the signed joint radius in metres, e.g. 0.006",
        );
        let Some(joint) = joint else { continue };
        let jname = joint.value();
        if let Some(&first_line) = seen.get(jname) {
            src.report(
                src.attr(&joint),
                Problem::DuplicateRoute {
                    tendon: name.clone(),
                    joint: jname.to_owned(),
                    first_line,
                },
            );
            continue;
        }
        seen.insert(jname.to_owned(), src.line(child));
        let Some(list) = joints else { continue };
        match list.iter().position(|j| j == jname) {
            Some(i) => {
                if let Some(radius) = radius {
                    routes.push(Route {
                        joint: i,
                        radius,
                        at: src.node(child),
                    });
                }
            }
            None => src.report(
                src.attr(&joint),
                Problem::UnknownRouteJoint {
                    tendon: name.clone(),
                    joint: jname.to_owned(),
                    finger: finger.to_owned(),
                    joints: list.join(" "),
                },
            ),
        }
    }
    if let [only] = site_nodes[..] {
        src.report(
            src.node(only),
            Problem::SingleSite {
                tendon: name.clone(),
            },
        );
    }
    (src.problems.len() == before).then_some(RawTendon {
        tendon: Tendon {
            name,
            stiffness,
            damping,
            conduit_friction,
            wrap_angle,
            gauge_offset,
            sites,
            location,
        },
        routes,
        site_link_at,
    })
}

/// One `<sinew:site link xyz>`: the site and where its `link` attribute starts. `None` (after
/// reporting) when an attribute is missing, the link is not defined or `xyz` is not three
/// finite numbers. (Whether the link is on the finger's chain is checked with the finger.)
fn read_site(
    src: &mut Source<'_, '_>,
    node: Node<'_, '_>,
    tendon: &str,
    table: &JointTable,
) -> Option<(Site, Location)> {
    check_attributes(src, node, SITE_ATTRS);
    check_leaf(src, node);
    let link = required(
        src,
        node,
        "link",
        "the finger's base link or a link moved by its joints",
    );
    let xyz = required(
        src,
        node,
        "xyz",
        "the point in the link's frame in metres, e.g. 0.005 0 0.02",
    );
    let point = xyz.as_ref().and_then(|attr| {
        let v: Vec<f64> = attr
            .value()
            .split_whitespace()
            .map(|t| t.parse::<f64>().unwrap_or(f64::NAN))
            .collect();
        match v[..] {
            [x, y, z] if v.iter().all(|c| c.is_finite()) => Some([x, y, z]),
            _ => {
                src.report(
                    src.attr(attr),
                    Problem::BadSiteXyz {
                        tendon: tendon.to_owned(),
                        xyz: attr.value().to_owned(),
                    },
                );
                None
            }
        }
    });
    let link = link?;
    if !table.links.contains(link.value()) {
        src.report(
            src.attr(&link),
            Problem::UnknownSiteLink {
                tendon: tendon.to_owned(),
                link: link.value().to_owned(),
            },
        );
        return None;
    }
    Some((
        Site {
            link: link.value().to_owned(),
            xyz: point?,
            location: src.node(node),
            xyz_span: xyz.as_ref().map_or(0..0, Attribute::range_value),
            frame_transform: crate::SiteTransform::IDENTITY,
        },
        src.attr(&link),
    ))
}
