//! The export itself: the URDF tree to nested bodies, inertials, joints and geoms; mimic
//! joints to equality constraints; each sinew tendon to a `<fixed>` tendon (pulleys) or a
//! `<spatial>` tendon through `<site>`s (guide sites) and an actuator.

use std::collections::{HashMap, HashSet};

use sinew_urdf::Hand;
use sinew_urdf::urdf_rs::{self, Geometry, JointType};

use crate::math::{self, Mat3, Quat, Vec3};
use crate::xml::{Xml, num, nums};
use crate::{ActuatorKind, ExportError, ExportOptions, MissingCollision, PassiveJoints};

/// Mass given to a moving body that MuJoCo would otherwise refuse (no link of its weld
/// group has a mass and a positive-definite inertia), kg. Written only then, with a comment.
/// A gram: small beside a finger's links, large enough that the full tendon tension on such
/// a body gives accelerations MuJoCo steps (1e-9 kg with 1e-12 kg·m² gave mjWARN_BADQACC).
pub const PAD_MASS: f64 = 1e-3;
/// Isotropic inertia added to such a body, kg·m² (a gram at 3 cm): a torque of 1 N·m on it
/// accelerates it at 1e6 rad/s², far below MuJoCo's 1e10 bound on qacc.
pub const PAD_INERTIA: f64 = 1e-6;
/// MuJoCo's smallest accepted joint axis length (its "axis too small" below it, measured
/// with MuJoCo 4.2): the exporter writes unit axes, so any axis the loader accepts passes.
pub const MJ_MIN_AXIS: f64 = 1e-7;
/// Deepest body nesting MuJoCo's XML reader accepts under `<worldbody>` (tinyxml2's element
/// depth limit of 500, less `<mujoco>`, `<worldbody>` and a body's children): a chain of 497
/// bodies gives XML_ELEMENT_DEPTH_EXCEEDED.
pub const MJ_MAX_BODY_DEPTH: usize = 496;
/// Relative margin by which an inertia must be inside MuJoCo's rules (positive principal
/// moments, the triangle inequality) to be written as `fullinertia`, which MuJoCo
/// re-diagonalises with its own rounding; otherwise the principal axes (`quat`) and the
/// balanced principal moments (`diaginertia`) are written.
const FULLINERTIA_MARGIN: f64 = 1e-6;
/// Arena bytes per contact for MuJoCo's `mjContact` record (about 560 bytes), rounded up.
const CONTACT_BYTES: u64 = 640;
/// Constraint rows per contact (a pyramidal friction cone of condim 3 has 4).
const CONTACT_ROWS: u64 = 4;
/// Contacts' arena need below which `<size memory>` is left to MuJoCo (whose default for a
/// small model is about 13 MB), bytes.
const ARENA_DEFAULT_BYTES: u64 = 4 << 20;
/// Added to the contacts' need for everything else in the arena, bytes.
const ARENA_BASE_BYTES: u64 = 16 << 20;
/// The name of MuJoCo's world body (a URDF root link of this name becomes it).
const WORLD: &str = "world";
/// MuJoCo's `mjMINVAL`: the smallest mass and principal inertia it accepts on a moving body.
const MJ_MINVAL: f64 = 1e-15;
/// The drawn radius of a guide site, m (sites have no mass and no contacts).
const SITE_SIZE: f64 = 0.001;

/// An exported model: the MJCF text and what went into it.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Export {
    /// The MJCF document (UTF-8 XML).
    pub xml: String,
    /// Counts and notes.
    pub report: ExportReport,
}

/// What an export wrote, and what it had to approximate or leave out.
#[derive(Debug, Clone, Default, PartialEq)]
#[non_exhaustive]
pub struct ExportReport {
    /// `<body>` elements (one per URDF link, except a root link called `world`, which is
    /// MuJoCo's world body).
    pub bodies: usize,
    /// `<joint>` elements of bodies (finger joints, mimic joints, kept passive joints).
    pub joints: usize,
    /// Passive joints exported as fixed, with the value they are locked at (rad or m).
    pub locked_joints: Vec<(String, f64)>,
    /// Joint equality constraints (one per exported `<mimic>` joint).
    pub equalities: usize,
    /// Tendons (one per sinew tendon): `<fixed>` for pulley-only tendons, `<spatial>` for
    /// tendons through guide sites.
    pub tendons: usize,
    /// Of [`tendons`](Self::tendons), the `<spatial>` ones (tendons with guide sites).
    pub spatial_tendons: usize,
    /// `<site>` elements (the guide sites of the spatial tendons).
    pub sites: usize,
    /// Actuators (one per sinew tendon).
    pub actuators: usize,
    /// Visual-only geoms.
    pub visual_geoms: usize,
    /// Collision geoms.
    pub collision_geoms: usize,
    /// Things left out or approximated, one sentence each (also written as comments in the
    /// file): mesh geometry skipped, degenerate shapes skipped, inertias padded, revolute
    /// joints without a valid range exported unlimited.
    pub notes: Vec<String>,
}

/// Exports `hand` as an MJCF document.
///
/// # Errors
/// [`ExportError::BadOption`] for an option out of range, otherwise the first problem of the
/// hand that MJCF cannot express (see [`ExportError`]).
pub fn export(hand: &Hand, options: &ExportOptions) -> Result<String, ExportError> {
    export_with_report(hand, options).map(|e| e.xml)
}

/// [`export`], with the [`ExportReport`] of what was written.
///
/// # Errors
/// As [`export`].
pub fn export_with_report(hand: &Hand, options: &ExportOptions) -> Result<Export, ExportError> {
    options.validate()?;
    let model = Model::build(hand, options)?;
    Ok(model.write(hand, options))
}

/// What a URDF joint becomes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Role {
    /// `type="fixed"`.
    Fixed,
    /// One of a finger's actuated joints.
    Finger,
    /// A `<mimic>` that resolves (possibly through other mimics) to a finger joint.
    Mimic,
    /// Movable, but neither of the above.
    Passive,
}

/// A link's inertial in its body frame, as it will be written.
#[derive(Debug, Clone)]
struct Inertial {
    /// Whether there is anything to write (mass or inertia non-zero).
    present: bool,
    pos: Vec3,
    mass: f64,
    /// About the centre of mass, in the body frame's axes.
    tensor: Mat3,
    /// Whether MuJoCo counts this link as giving its weld group mass and inertia.
    qualifies: bool,
}

struct Model<'h> {
    robot: &'h urdf_rs::Robot,
    /// Per link: the joint it hangs from (index into `robot.joints`).
    parent: Vec<Option<usize>>,
    /// Per link: the joints hanging from it, in document order.
    children: Vec<Vec<usize>>,
    /// Link index of each joint's child.
    child_of: Vec<usize>,
    roots: Vec<usize>,
    roles: Vec<Role>,
    /// Per joint: exported as an MJCF joint.
    exported: Vec<bool>,
    inertials: Vec<Inertial>,
    /// Per link: the link was padded (MuJoCo would refuse its weld group).
    padded: Vec<bool>,
    /// Joint index by name (the first joint of a name, as the loader resolves mimics).
    joint_index: HashMap<&'h str, usize>,
    /// Per link: the guide sites fixed in it, (MJCF site name, position in the link's frame,
    /// which is its body's frame: every link keeps its own body).
    sites: Vec<Vec<(String, Vec3)>>,
}

/// The MJCF name of site `j` of tendon `tendon` (unique: tendon names are unique in a hand,
/// and the last `_site<digits>` of a name says which site it is).
fn site_name(tendon: &str, j: usize) -> String {
    format!("{tendon}_site{j}")
}

/// Whether tendon `k` of `finger` is exported as a `<spatial>` tendon (it has guide sites).
fn is_spatial(finger: &sinew_urdf::Finger, k: usize) -> bool {
    finger.routing().is_some_and(|r| r.site_count(k) > 0)
}

fn joint_kind(t: &JointType) -> &'static str {
    match t {
        JointType::Revolute => "revolute",
        JointType::Continuous => "continuous",
        JointType::Prismatic => "prismatic",
        JointType::Fixed => "fixed",
        JointType::Floating => "floating",
        JointType::Planar => "planar",
        JointType::Spherical => "spherical",
    }
}

fn finite(what: impl FnOnce() -> String, x: f64) -> Result<f64, ExportError> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(ExportError::BadValue {
            what: what(),
            value: x,
            expected: "a finite number",
        })
    }
}

fn finite3(what: impl Fn() -> String, v: &[f64; 3]) -> Result<Vec3, ExportError> {
    for x in v {
        finite(&what, *x)?;
    }
    Ok(*v)
}

/// The valid range of a revolute or prismatic joint: both limits finite, lower < upper.
fn valid_range(j: &urdf_rs::Joint) -> Option<(f64, f64)> {
    let (lo, hi) = (j.limit.lower, j.limit.upper);
    (matches!(j.joint_type, JointType::Revolute | JointType::Prismatic)
        && lo.is_finite()
        && hi.is_finite()
        && lo < hi)
        .then_some((lo, hi))
}

/// The value a passive joint is locked at: 0, or the nearer limit when 0 is outside them
/// (as the simulator locks branch joints).
fn lock_value(j: &urdf_rs::Joint) -> f64 {
    let (lo, hi) = (j.limit.lower, j.limit.upper);
    if matches!(j.joint_type, JointType::Revolute | JointType::Prismatic)
        && lo.is_finite()
        && hi.is_finite()
        && lo <= hi
    {
        0.0_f64.clamp(lo, hi)
    } else {
        0.0
    }
}

/// The unit axis of a moving joint.
fn unit_axis(j: &urdf_rs::Joint) -> Result<Vec3, ExportError> {
    let a = j.axis.xyz.0;
    let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    // The loader's test (length > 1e-12); a finite axis whose squares overflow is scaled.
    let m = a.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    if !m.is_finite() || !(n > 1e-12) {
        return Err(ExportError::BadAxis {
            joint: j.name.clone(),
            axis: a,
        });
    }
    let s = a.map(|x| x / m);
    let n = (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt();
    Ok([s[0] / n, s[1] / n, s[2] / n])
}

impl<'h> Model<'h> {
    fn build(hand: &'h Hand, options: &ExportOptions) -> Result<Self, ExportError> {
        let robot = hand.robot();
        let link_index: HashMap<&str, usize> = robot
            .links
            .iter()
            .enumerate()
            .rev() // the first definition wins
            .map(|(i, l)| (l.name.as_str(), i))
            .collect();
        let nl = robot.links.len();
        let mut parent: Vec<Option<usize>> = vec![None; nl];
        let mut children: Vec<Vec<usize>> = vec![Vec::new(); nl];
        let mut child_of = Vec::with_capacity(robot.joints.len());
        for (ji, j) in robot.joints.iter().enumerate() {
            let find = |name: &str| {
                link_index
                    .get(name)
                    .copied()
                    .ok_or_else(|| ExportError::UnknownLink {
                        joint: j.name.clone(),
                        link: name.to_owned(),
                    })
            };
            let p = find(&j.parent.link)?;
            let c = find(&j.child.link)?;
            if parent[c].is_some() {
                return Err(ExportError::NotATree {
                    link: j.child.link.clone(),
                    reason: "it is the child of two joints; a link hangs from one joint",
                });
            }
            parent[c] = Some(ji);
            children[p].push(ji);
            child_of.push(c);
        }
        let roots: Vec<usize> = (0..nl).filter(|&l| parent[l].is_none()).collect();
        // Every link must be reachable from a root (otherwise it is on a cycle).
        let mut seen = vec![false; nl];
        let mut stack: Vec<usize> = roots.clone();
        while let Some(l) = stack.pop() {
            if std::mem::replace(&mut seen[l], true) {
                continue;
            }
            stack.extend(children[l].iter().map(|&j| child_of[j]));
        }
        if let Some(l) = (0..nl).find(|&l| !seen[l]) {
            return Err(ExportError::NotATree {
                link: robot.links[l].name.clone(),
                reason: "it is on a cycle of joints; the links must form a tree",
            });
        }
        if let Some(l) = (0..nl).find(|&l| parent[l].is_some() && robot.links[l].name == WORLD) {
            return Err(ExportError::NotATree {
                link: robot.links[l].name.clone(),
                reason: "MuJoCo's world body is called `world`; a link of that name must be the \
                         root of the tree",
            });
        }
        if roots.is_empty() {
            return Err(ExportError::NotATree {
                link: String::new(),
                reason: "the hand has no links",
            });
        }

        // Roles of the joints.
        let finger_joints: HashSet<&str> = hand
            .fingers()
            .iter()
            .flat_map(|f| f.joints().iter().map(String::as_str))
            .collect();
        let joint_index: HashMap<&str, usize> = robot
            .joints
            .iter()
            .enumerate()
            .rev()
            .map(|(i, j)| (j.name.as_str(), i))
            .collect();
        let mut roles = Vec::with_capacity(robot.joints.len());
        for j in &robot.joints {
            let role = if j.joint_type == JointType::Fixed {
                Role::Fixed
            } else if finger_joints.contains(j.name.as_str()) {
                Role::Finger
            } else {
                let mut cur = j;
                let mut hops = 0;
                loop {
                    let Some(m) = &cur.mimic else {
                        break Role::Passive;
                    };
                    if finger_joints.contains(m.joint.as_str()) {
                        break Role::Mimic;
                    }
                    match joint_index.get(m.joint.as_str()) {
                        Some(&next) if hops < robot.joints.len() => {
                            cur = &robot.joints[next];
                            hops += 1;
                        }
                        _ => break Role::Passive,
                    }
                }
            };
            roles.push(role);
        }
        let exported: Vec<bool> = roles
            .iter()
            .map(|r| match r {
                Role::Fixed => false,
                Role::Finger | Role::Mimic => true,
                Role::Passive => options.passive_joints == PassiveJoints::Keep,
            })
            .collect();
        for (ji, j) in robot.joints.iter().enumerate() {
            if !exported[ji] {
                continue;
            }
            let kind = joint_kind(&j.joint_type);
            match j.joint_type {
                JointType::Revolute | JointType::Continuous | JointType::Prismatic => {}
                JointType::Spherical if j.mimic.is_none() => {}
                JointType::Spherical => {
                    return Err(ExportError::UnsupportedJoint {
                        joint: j.name.clone(),
                        kind,
                        reason: "a <mimic> joint must be revolute, continuous or prismatic \
                                 (MuJoCo couples scalar joints only)",
                    });
                }
                _ => {
                    return Err(ExportError::UnsupportedJoint {
                        joint: j.name.clone(),
                        kind,
                        reason: "MJCF has no such joint inside a body tree; lock it \
                                 (passive_joints = lock) or make it fixed",
                    });
                }
            }
        }

        for (ji, j) in robot.joints.iter().enumerate() {
            let what = |w: &'static str| move || format!("the {w} of joint `{}`", j.name);
            finite3(what("origin xyz"), &j.origin.xyz.0)?;
            finite3(what("origin rpy"), &j.origin.rpy.0)?;
            let scalar = matches!(
                j.joint_type,
                JointType::Revolute | JointType::Continuous | JointType::Prismatic
            );
            if scalar && (exported[ji] || lock_value(j) != 0.0) {
                unit_axis(j)?;
            }
            if exported[ji] {
                for (w, v) in [
                    ("lower limit", j.limit.lower),
                    ("upper limit", j.limit.upper),
                ] {
                    if v.is_nan() {
                        return Err(ExportError::BadValue {
                            what: what(w)(),
                            value: v,
                            expected: "a number (±inf for no limit)",
                        });
                    }
                }
                if let Some(d) = &j.dynamics {
                    for (w, v) in [("damping", d.damping), ("friction", d.friction)] {
                        if !(v >= 0.0) || !v.is_finite() {
                            return Err(ExportError::BadValue {
                                what: what(w)(),
                                value: v,
                                expected: "a finite number ≥ 0",
                            });
                        }
                    }
                }
            }
        }
        if matches!(options.actuator, ActuatorKind::Elastic { .. }) {
            for t in hand.fingers().iter().flat_map(|f| f.tendons()) {
                if let Some(k) = t.stiffness.filter(|k| !(*k > 0.0)) {
                    return Err(ExportError::BadValue {
                        what: format!(
                            "the stiffness of tendon `{}` (an elastic actuator's gain), N/m",
                            t.name
                        ),
                        value: k,
                        expected: "> 0 (or leave it out for the default)",
                    });
                }
            }
        }

        // Guide sites: a tendon through sites is a <spatial> tendon through <site>s on the
        // bodies of their links; one that also has pulley arms cannot be exported exactly.
        let mut sites: Vec<Vec<(String, Vec3)>> = vec![Vec::new(); nl];
        for finger in hand.fingers() {
            for (k, t) in finger.tendons().iter().enumerate() {
                if !is_spatial(finger, k) {
                    continue;
                }
                if let Some(routing) = finger.routing() {
                    let pulleys = routing.pulley_radii();
                    if (0..finger.joints().len()).any(|i| pulleys[i][k] != 0.0) {
                        return Err(ExportError::MixedTendon {
                            finger: finger.name().to_owned(),
                            tendon: t.name.clone(),
                        });
                    }
                }
                for (j, site) in t.sites.iter().enumerate() {
                    let l = link_index.get(site.link.as_str()).copied().ok_or_else(|| {
                        ExportError::UnknownSiteLink {
                            tendon: t.name.clone(),
                            site: j,
                            link: site.link.clone(),
                        }
                    })?;
                    let pos = finite3(
                        || format!("the xyz of site {j} of tendon `{}`", t.name),
                        &site.xyz,
                    )?;
                    sites[l].push((site_name(&t.name, j), pos));
                }
            }
        }

        let mut inertials = Vec::with_capacity(nl);
        for l in &robot.links {
            inertials.push(inertial(l)?);
        }
        // MuJoCo refuses a moving body unless some link of its weld group (the body and the
        // bodies welded below it) has mass and a positive-definite inertia.
        let mut weld_root: Vec<usize> = (0..nl).collect();
        let mut order: Vec<usize> = Vec::with_capacity(nl);
        // Nesting depth of each body under <worldbody> (a root link `world` is depth 0).
        let mut depth: Vec<usize> = vec![0; nl];
        let mut stack: Vec<usize> = roots.iter().rev().copied().collect();
        for &r in &roots {
            depth[r] = usize::from(robot.links[r].name != WORLD);
        }
        while let Some(l) = stack.pop() {
            order.push(l);
            if depth[l] > MJ_MAX_BODY_DEPTH {
                return Err(ExportError::TooDeep {
                    link: robot.links[l].name.clone(),
                    max: MJ_MAX_BODY_DEPTH,
                });
            }
            for &j in children[l].iter().rev() {
                let c = child_of[j];
                weld_root[c] = if exported[j] { c } else { weld_root[l] };
                depth[c] = depth[l] + 1;
                stack.push(c);
            }
        }
        let mut group_ok = vec![false; nl];
        for &l in &order {
            if inertials[l].qualifies {
                group_ok[weld_root[l]] = true;
            }
        }
        let mut padded = vec![false; nl];
        for l in 0..nl {
            let moving = parent[l].is_some_and(|j| exported[j]);
            if moving && !group_ok[l] {
                padded[l] = true;
                let ine = &mut inertials[l];
                if !(ine.mass > MJ_MINVAL) {
                    ine.mass = PAD_MASS;
                }
                for d in 0..3 {
                    ine.tensor[d][d] += PAD_INERTIA;
                }
                ine.present = true;
            }
        }
        Ok(Self {
            robot,
            parent,
            children,
            child_of,
            roots,
            roles,
            exported,
            inertials,
            padded,
            joint_index,
            sites,
        })
    }

    fn write(&self, hand: &Hand, options: &ExportOptions) -> Export {
        let robot = self.robot;
        let mut report = ExportReport::default();
        let mut x = Xml::new();
        x.open("mujoco", &[("model", robot.name.clone())]);
        let file = std::path::Path::new(hand.source()).file_name().map_or_else(
            || hand.source().to_owned(),
            |f| f.to_string_lossy().into_owned(),
        );
        x.comment(&format!(
            "Exported by sinew-mjcf {} from the sinew hand `{}` ({file}); re-export rather than \
             edit. SI units, angles in radians. See docs/mujoco.md.",
            env!("CARGO_PKG_VERSION"),
            robot.name,
        ));
        x.comment(
            "Sign convention: the <fixed> tendon of sinew tendon k has coef R[i][k] on finger \
             joint i, so its MuJoCo length is e_k = (R^T q)_k, the length of tendon taken in \
             at the finger (it grows as the tendon is pulled in); its actuator (gear 1) \
             applies the tension f_k >= 0 along that length, so qfrc_actuator = R f.",
        );
        if self.sites.iter().any(|s| !s.is_empty()) {
            x.comment(
                "A <spatial> tendon (a sinew tendon through guide sites) has the MuJoCo length \
                 l(q), its path through the sites, and the moment arms dl/dq = -R(q); its \
                 actuator has gear -1, so it still applies f_k >= 0 as qfrc_actuator = R(q) f.",
            );
        }
        // Geoms never add mass: the URDF inertials are the only ones.
        x.empty(
            "compiler",
            &[
                ("angle", "radian".into()),
                ("inertiafromgeom", "false".into()),
            ],
        );
        x.empty(
            "option",
            &[
                ("timestep", num(options.timestep)),
                ("gravity", nums(&options.gravity)),
                ("integrator", options.integrator.name().into()),
            ],
        );
        x.open("default", &[]);
        x.open("default", &[("class", "sinew_visual".into())]);
        x.empty(
            "geom",
            &[
                ("contype", "0".into()),
                ("conaffinity", "0".into()),
                ("group", "1".into()),
            ],
        );
        x.close("default");
        x.open("default", &[("class", "sinew_collision".into())]);
        x.empty("geom", &[("group", "3".into())]);
        x.close("default");
        x.close("default");

        if let Some(bytes) = self.memory(options) {
            let mib = bytes.div_ceil(1 << 20);
            x.comment(&format!(
                "up to {} contacts between the collision geoms: arena sized for them \
                 (docs/mujoco.md)",
                self.contact_bound(options)
            ));
            x.empty("size", &[("memory", format!("{mib}M"))]);
        }
        x.open("worldbody", &[]);
        self.write_bodies(&mut x, options, &mut report);
        x.close("worldbody");

        self.write_equalities(&mut x, options, &mut report);
        write_tendons(&mut x, hand, options, &mut report);
        x.close("mujoco");
        Export {
            xml: x.finish(),
            report,
        }
    }

    fn write_bodies(&self, x: &mut Xml, options: &ExportOptions, report: &mut ExportReport) {
        enum Step {
            Enter(usize),
            Exit,
        }
        let robot = self.robot;
        let mut stack: Vec<Step> = self.roots.iter().rev().map(|&l| Step::Enter(l)).collect();
        while let Some(step) = stack.pop() {
            let l = match step {
                Step::Exit => {
                    x.close("body");
                    continue;
                }
                Step::Enter(l) => l,
            };
            let link = &robot.links[l];
            if self.parent[l].is_none() && link.name == WORLD {
                // MuJoCo's world body is called `world`: a URDF root link of that name *is*
                // it. Its geoms are static geoms of the world; its inertial is irrelevant.
                x.comment("the URDF root link `world` is MuJoCo's world body");
                write_geoms(x, robot, link, options, report);
                self.write_sites(x, l, report);
                for &ji in self.children[l].iter().rev() {
                    stack.push(Step::Enter(self.child_of[ji]));
                }
                continue;
            }
            let mut attrs = vec![("name", link.name.clone())];
            let mut lock_note = None;
            if let Some(ji) = self.parent[l] {
                let j = &robot.joints[ji];
                let pos = j.origin.xyz.0;
                let mut quat = Quat::from_rpy(j.origin.rpy.0);
                let mut pos = pos;
                if !self.exported[ji] && self.roles[ji] == Role::Passive {
                    let v = lock_value(j);
                    report.locked_joints.push((j.name.clone(), v));
                    lock_note = Some(format!(
                        "joint `{}` ({}) moves no finger: locked at {} ({})",
                        j.name,
                        joint_kind(&j.joint_type),
                        num(v),
                        if j.joint_type == JointType::Prismatic {
                            "m"
                        } else {
                            "rad"
                        }
                    ));
                    if v != 0.0 {
                        // `build` checked the axis of every joint locked away from 0.
                        let axis = unit_axis(j).unwrap_or([1.0, 0.0, 0.0]);
                        match j.joint_type {
                            JointType::Prismatic => {
                                let d = math::mat_vec(&quat.matrix(), axis);
                                for k in 0..3 {
                                    pos[k] += v * d[k];
                                }
                            }
                            _ => quat = quat.mul(Quat::from_axis_angle(axis, v)),
                        }
                    }
                }
                if pos != [0.0; 3] {
                    attrs.push(("pos", nums(&pos)));
                }
                if !quat.is_identity() {
                    attrs.push(("quat", nums(&quat.wxyz())));
                }
            }
            x.open("body", &attrs);
            report.bodies += 1;
            if let Some(note) = lock_note {
                x.comment(&note);
            }
            self.write_inertial(x, l, report);
            if let Some(ji) = self.parent[l]
                && self.exported[ji]
            {
                write_joint(x, &robot.joints[ji], options, report);
            }
            write_geoms(x, robot, link, options, report);
            self.write_sites(x, l, report);
            stack.push(Step::Exit);
            for &ji in self.children[l].iter().rev() {
                stack.push(Step::Enter(self.child_of[ji]));
            }
        }
    }

    /// Per link: the most contacts each of its collision geoms can make with one other geom
    /// (sphere 1, capsule 2, cylinder 4, box 8), as `write_geoms` will write them.
    fn collision_geoms(&self, options: &ExportOptions) -> Vec<Vec<u64>> {
        let per = |g: &Geometry| match shape(g) {
            Ok(("sphere", _)) => Some(1),
            Ok(("capsule", _)) => Some(2),
            Ok(("cylinder", _)) => Some(4),
            Ok(_) => Some(8),
            Err(_) => None,
        };
        self.robot
            .links
            .iter()
            .map(|link| {
                if !link.collision.is_empty() {
                    link.collision
                        .iter()
                        .filter_map(|c| per(&c.geometry))
                        .collect()
                } else if options.missing_collision == MissingCollision::FromVisual {
                    link.visual
                        .iter()
                        .filter_map(|v| per(&v.geometry))
                        .collect()
                } else {
                    Vec::new()
                }
            })
            .collect()
    }

    /// An upper bound on the contacts MuJoCo may find in one step: over every pair of
    /// collision geoms on different bodies, the fewer of their most contacts (geoms of one
    /// body never collide; the bound ignores MuJoCo's other filters).
    fn contact_bound(&self, options: &ExportOptions) -> u64 {
        let geoms = self.collision_geoms(options);
        let mut total = 0u64;
        let mut seen: Vec<u64> = Vec::new();
        for g in &geoms {
            for &a in g {
                total += seen.iter().map(|&b| a.min(b)).sum::<u64>();
            }
            seen.extend(g);
        }
        total
    }

    /// The arena (`<size memory>`) to write, bytes, when the contacts the geometry may make
    /// need more than MuJoCo's default gives a small model; `None` when they do not.
    fn memory(&self, options: &ExportOptions) -> Option<u64> {
        let nv: u64 = self
            .robot
            .joints
            .iter()
            .zip(&self.exported)
            .filter(|(_, e)| **e)
            .map(|(j, _)| {
                if j.joint_type == JointType::Spherical {
                    3
                } else {
                    1
                }
            })
            .sum();
        let need = self.contact_bound(options) * (CONTACT_BYTES + CONTACT_ROWS * 8 * (2 * nv + 40));
        (need > ARENA_DEFAULT_BYTES).then_some(need + ARENA_BASE_BYTES)
    }

    /// The guide sites fixed in link `l`, in its body (whose frame is the link's).
    fn write_sites(&self, x: &mut Xml, l: usize, report: &mut ExportReport) {
        for (name, pos) in &self.sites[l] {
            x.empty(
                "site",
                &[
                    ("name", name.clone()),
                    ("pos", nums(pos)),
                    ("size", num(SITE_SIZE)),
                ],
            );
            report.sites += 1;
        }
    }

    fn write_inertial(&self, x: &mut Xml, l: usize, report: &mut ExportReport) {
        let ine = &self.inertials[l];
        let name = &self.robot.links[l].name;
        if self.padded[l] {
            let note = format!(
                "link `{name}` moves but nothing in its weld group has a mass and a positive \
                 inertia, which MuJoCo refuses: padded with {PAD_INERTIA:e} kg·m² (and \
                 {PAD_MASS:e} kg if it had no mass)"
            );
            x.comment(&note);
            report.notes.push(note);
        }
        if !ine.present {
            return;
        }
        let mut attrs = vec![("pos", nums(&ine.pos)), ("mass", num(ine.mass))];
        let t = &ine.tensor;
        if math::is_diagonal(t) {
            let d = balanced([t[0][0], t[1][1], t[2][2]]);
            attrs.push(("diaginertia", nums(&d)));
        } else {
            let (d, v) = math::sym_eigen(t);
            if well_inside(d) {
                attrs.push((
                    "fullinertia",
                    nums(&[t[0][0], t[1][1], t[2][2], t[0][1], t[0][2], t[1][2]]),
                ));
            } else {
                // Near MuJoCo's bounds its own diagonalisation of fullinertia may round out
                // of them ("positive eigenvalues", "A + B >= C"): give the principal axes
                // and the balanced principal moments instead.
                attrs.push(("quat", nums(&Quat::from_matrix(&v).wxyz())));
                attrs.push(("diaginertia", nums(&balanced(d))));
            }
        }
        x.empty("inertial", &attrs);
    }

    fn write_equalities(&self, x: &mut Xml, options: &ExportOptions, report: &mut ExportReport) {
        let robot = self.robot;
        let joint_index = &self.joint_index;
        let mut any = false;
        for (ji, j) in robot.joints.iter().enumerate() {
            let Some(m) = &j.mimic else { continue };
            if !self.exported[ji] {
                continue;
            }
            if !any {
                x.open("equality", &[]);
                any = true;
            }
            let a = m.multiplier.unwrap_or(1.0);
            let b = m.offset.unwrap_or(0.0);
            let master = joint_index.get(m.joint.as_str()).copied();
            let mut attrs = vec![("name", j.name.clone()), ("joint1", j.name.clone())];
            match master {
                Some(mi) if self.exported[mi] => {
                    attrs.push(("joint2", m.joint.clone()));
                    attrs.push(("polycoef", nums(&[b, a, 0.0, 0.0, 0.0])));
                }
                _ => {
                    // The master does not move (fixed, or locked): the mimic joint is held at
                    // multiplier · (the master's value) + offset.
                    let v = master.map_or(0.0, |mi| {
                        if self.roles[mi] == Role::Fixed {
                            0.0
                        } else {
                            lock_value(&robot.joints[mi])
                        }
                    });
                    attrs.push(("polycoef", nums(&[a * v + b, 0.0, 0.0, 0.0, 0.0])));
                }
            }
            if let Some(s) = options.solref.resolve(options.timestep) {
                attrs.push(("solref", nums(&s)));
            }
            x.empty("joint", &attrs);
            report.equalities += 1;
        }
        if any {
            x.close("equality");
        }
    }
}

/// The link's inertial in its body frame, checked.
fn inertial(l: &urdf_rs::Link) -> Result<Inertial, ExportError> {
    let what = |w: &str| format!("the inertial {w} of link `{}`", l.name);
    let ine = &l.inertial;
    let pos = finite3(|| what("origin xyz"), &ine.origin.xyz.0)?;
    let rpy = finite3(|| what("origin rpy"), &ine.origin.rpy.0)?;
    let mass = finite(|| what("mass"), ine.mass.value)?;
    let i = &ine.inertia;
    for v in [i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz] {
        finite(|| what("inertia"), v)?;
    }
    let bad = |reason: String| ExportError::BadInertia {
        link: l.name.clone(),
        reason,
    };
    if mass < 0.0 {
        return Err(bad(format!("the mass is {mass} kg; it must be ≥ 0")));
    }
    let local = [
        [i.ixx, i.ixy, i.ixz],
        [i.ixy, i.iyy, i.iyz],
        [i.ixz, i.iyz, i.izz],
    ];
    let present = mass != 0.0 || local.iter().flatten().any(|v| *v != 0.0);
    let tensor = if rpy == [0.0; 3] {
        local
    } else {
        math::rotate_tensor(&Quat::from_rpy(rpy).matrix(), &local)
    };
    let d = if math::is_diagonal(&tensor) {
        [tensor[0][0], tensor[1][1], tensor[2][2]]
    } else {
        math::sym_eigen(&tensor).0
    };
    let scale = d.iter().fold(0.0_f64, |m, e| m.max(e.abs()));
    if d.iter().any(|&e| e < -1e-12 * scale) {
        return Err(bad(format!(
            "the principal moments are {d:?} kg·m²; an inertia tensor must be positive \
             semi-definite"
        )));
    }
    for k in 0..3 {
        let (a, b) = (d[(k + 1) % 3], d[(k + 2) % 3]);
        if a + b < d[k] - MJ_MINVAL.max(4.0 * f64::EPSILON * scale) {
            return Err(bad(format!(
                "the principal moments {d:?} kg·m² break the triangle inequality ({a:e} + {b:e} \
                 < {:e}), which MuJoCo refuses",
                d[k]
            )));
        }
    }
    Ok(Inertial {
        present,
        pos,
        mass,
        tensor,
        qualifies: mass > MJ_MINVAL && d.iter().all(|&e| e > MJ_MINVAL),
    })
}

/// Principal moments as MuJoCo accepts them: each ≥ 0, and each at most the sum of the other
/// two, compared as MuJoCo compares them (`A + B >= C`, exactly, in doubles). A moment above
/// the sum of the others (only by rounding: `inertial` refuses a larger break) is lowered to
/// that sum, a negative one (again only by rounding) raised to 0.
fn balanced(d: Vec3) -> Vec3 {
    let mut d = d.map(|e| e.max(0.0));
    for k in 0..3 {
        let s = d[(k + 1) % 3] + d[(k + 2) % 3];
        if d[k] > s {
            d[k] = s;
        }
    }
    d
}

/// Whether principal moments `d` are inside MuJoCo's rules by the relative
/// [`FULLINERTIA_MARGIN`] (and each above `mjMINVAL`), so that `fullinertia` is safe.
fn well_inside(d: Vec3) -> bool {
    let scale = d.iter().fold(0.0_f64, |m, e| m.max(e.abs()));
    let margin = FULLINERTIA_MARGIN * scale;
    d.iter().all(|&e| e > MJ_MINVAL && e > margin)
        && (0..3).all(|k| d[(k + 1) % 3] + d[(k + 2) % 3] - d[k] > margin)
}

fn write_joint(
    x: &mut Xml,
    j: &urdf_rs::Joint,
    options: &ExportOptions,
    report: &mut ExportReport,
) {
    let (kind, axis) = match j.joint_type {
        JointType::Prismatic => ("slide", true),
        JointType::Spherical => ("ball", false),
        _ => ("hinge", true),
    };
    let mut attrs = vec![("name", j.name.clone()), ("type", kind.to_owned())];
    if axis {
        // A unit axis (MuJoCo refuses axes shorter than MJ_MIN_AXIS; `build` checked it).
        let a = j.axis.xyz.0;
        let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
        let a = if (n - 1.0).abs() > 1e-12 {
            unit_axis(j).unwrap_or(a)
        } else {
            a
        };
        attrs.push(("axis", nums(&a)));
        match valid_range(j) {
            Some((lo, hi)) => {
                attrs.push(("limited", "true".into()));
                attrs.push(("range", nums(&[lo, hi])));
                if let Some(s) = options.solref.resolve(options.timestep) {
                    attrs.push(("solreflimit", nums(&s)));
                }
            }
            None => {
                attrs.push(("limited", "false".into()));
                if matches!(j.joint_type, JointType::Revolute | JointType::Prismatic) {
                    let note = format!(
                        "joint `{}` has no valid range (lower {} ≥ upper {}, or not finite): \
                         exported unlimited, as the simulator treats it",
                        j.name, j.limit.lower, j.limit.upper
                    );
                    x.comment(&note);
                    report.notes.push(note);
                }
            }
        }
    }
    if let Some(d) = &j.dynamics {
        if d.damping != 0.0 {
            attrs.push(("damping", num(d.damping)));
        }
        if d.friction != 0.0 {
            attrs.push(("frictionloss", num(d.friction)));
        }
    }
    x.empty("joint", &attrs);
    report.joints += 1;
}

/// The MJCF `type` and `size` of a URDF primitive, or why it is skipped. MuJoCo refuses a
/// size that is not positive: a half size that rounds to 0 (a denormal URDF size) is skipped
/// as a degenerate shape too.
fn shape(g: &Geometry) -> Result<(&'static str, Vec<f64>), String> {
    let (kind, size) = urdf_shape(g)?;
    if size.iter().all(|v| *v > 0.0) {
        Ok((kind, size))
    } else {
        Err(format!(
            "a {kind} whose MJCF size {size:?} is not positive (a URDF size below twice the \
             smallest double)"
        ))
    }
}

fn urdf_shape(g: &Geometry) -> Result<(&'static str, Vec<f64>), String> {
    let positive = |v: &[f64]| v.iter().all(|x| x.is_finite() && *x > 0.0);
    match g {
        Geometry::Box { size } => {
            let s = size.0;
            if positive(&s) {
                Ok(("box", s.iter().map(|v| 0.5 * v).collect()))
            } else {
                Err(format!("a box of size {s:?} (sizes must be > 0)"))
            }
        }
        Geometry::Cylinder { radius, length } | Geometry::Capsule { radius, length } => {
            let kind = if matches!(g, Geometry::Cylinder { .. }) {
                "cylinder"
            } else {
                "capsule"
            };
            if positive(&[*radius, *length]) {
                Ok((kind, vec![*radius, 0.5 * length]))
            } else {
                Err(format!(
                    "a {kind} of radius {radius} and length {length} (both must be > 0)"
                ))
            }
        }
        Geometry::Sphere { radius } => {
            if positive(&[*radius]) {
                Ok(("sphere", vec![*radius]))
            } else {
                Err(format!("a sphere of radius {radius} (it must be > 0)"))
            }
        }
        Geometry::Mesh { filename, .. } => Err(format!(
            "the mesh `{filename}` (meshes are not exported; add primitive <collision> shapes)"
        )),
    }
}

fn rgba(robot: &urdf_rs::Robot, m: Option<&urdf_rs::Material>) -> Option<[f64; 4]> {
    let m = m?;
    let color = m.color.as_ref().or_else(|| {
        robot
            .materials
            .iter()
            .find(|r| r.name == m.name)
            .and_then(|r| r.color.as_ref())
    })?;
    let c = color.rgba.0;
    // MuJoCo reads colours as single floats (1e308 is "number is too large"): clamp to [0, 1].
    c.iter()
        .all(|v| v.is_finite())
        .then(|| c.map(|v| v.clamp(0.0, 1.0)))
}

fn write_geoms(
    x: &mut Xml,
    robot: &urdf_rs::Robot,
    link: &urdf_rs::Link,
    options: &ExportOptions,
    report: &mut ExportReport,
) {
    let one = |x: &mut Xml,
               class: &str,
               origin: &urdf_rs::Pose,
               g: &Geometry,
               color: Option<[f64; 4]>,
               report: &mut ExportReport| {
        let what = if class == "sinew_visual" {
            "visual"
        } else {
            "collision"
        };
        let pose_ok = origin
            .xyz
            .0
            .iter()
            .chain(origin.rpy.0.iter())
            .all(|v| v.is_finite());
        let shape = if pose_ok {
            shape(g)
        } else {
            Err("a shape with a non-finite origin".to_owned())
        };
        match shape {
            Ok((kind, size)) => {
                let mut attrs = vec![
                    ("class", class.to_owned()),
                    ("type", kind.to_owned()),
                    ("size", nums(&size)),
                ];
                if origin.xyz.0 != [0.0; 3] {
                    attrs.push(("pos", nums(&origin.xyz.0)));
                }
                let q = Quat::from_rpy(origin.rpy.0);
                if !q.is_identity() {
                    attrs.push(("quat", nums(&q.wxyz())));
                }
                if let Some(c) = color {
                    attrs.push(("rgba", nums(&c)));
                }
                x.empty("geom", &attrs);
                if class == "sinew_visual" {
                    report.visual_geoms += 1;
                } else {
                    report.collision_geoms += 1;
                }
            }
            Err(why) => {
                let note = format!("link `{}`: {what} geometry skipped: {why}", link.name);
                x.comment(&note);
                report.notes.push(note);
            }
        }
    };
    if options.visuals {
        for v in &link.visual {
            let c = rgba(robot, v.material.as_ref());
            one(x, "sinew_visual", &v.origin, &v.geometry, c, report);
        }
    }
    if !link.collision.is_empty() {
        for c in &link.collision {
            one(x, "sinew_collision", &c.origin, &c.geometry, None, report);
        }
    } else if options.missing_collision == MissingCollision::FromVisual {
        for v in &link.visual {
            one(x, "sinew_collision", &v.origin, &v.geometry, None, report);
        }
    }
}

fn write_tendons(x: &mut Xml, hand: &Hand, options: &ExportOptions, report: &mut ExportReport) {
    x.open("tendon", &[]);
    for finger in hand.fingers() {
        let map = finger.map();
        if finger.routing().is_some() {
            x.comment(&format!(
                "finger `{}`: a tendon with guide sites is a spatial tendon through its sites \
                 (length l(q), moment arms -R(q)); a pulley-only tendon is a fixed tendon, \
                 coef = its column of R (m)",
                finger.name()
            ));
        } else {
            x.comment(&format!(
                "finger `{}`: one fixed tendon per sinew tendon, coef = its column of R (m)",
                finger.name()
            ));
        }
        for (k, t) in finger.tendons().iter().enumerate() {
            if is_spatial(finger, k) {
                x.open("spatial", &[("name", t.name.clone())]);
                for j in 0..t.sites.len() {
                    x.empty("site", &[("site", site_name(&t.name, j))]);
                }
                x.close("spatial");
                report.tendons += 1;
                report.spatial_tendons += 1;
                continue;
            }
            x.open("fixed", &[("name", t.name.clone())]);
            let mut routed = 0;
            for (i, joint) in finger.joints().iter().enumerate() {
                let r = map.radii(i)[k];
                if r != 0.0 {
                    x.empty("joint", &[("joint", joint.clone()), ("coef", num(r))]);
                    routed += 1;
                }
            }
            if routed == 0 {
                // Cannot happen for a validated finger (R's null vector is positive), but a
                // fixed tendon needs a joint.
                if let Some(joint) = finger.joints().first() {
                    x.empty("joint", &[("joint", joint.clone()), ("coef", "0".into())]);
                }
            }
            x.close("fixed");
            report.tendons += 1;
        }
    }
    x.close("tendon");

    x.open("actuator", &[]);
    for finger in hand.fingers() {
        let f_max = finger.bounds().f_max();
        match options.actuator {
            ActuatorKind::Ideal => x.comment(&format!(
                "finger `{}`: ctrl = tension f (N), pull-only, f in [0, f_max = {} N]",
                finger.name(),
                num(f_max)
            )),
            ActuatorKind::Elastic { .. } => x.comment(&format!(
                "finger `{}`: ctrl = drive position x (m, pulled in positive); tension \
                 f = clamp(k (x - e) - c de/dt, 0, f_max = {} N), e = tendon length",
                finger.name(),
                num(f_max)
            )),
        }
        if finger.routing().is_some() {
            x.comment(
                "spatial tendons: gear -1 (the tension acts to shorten the path, along -dl/dq \
                 = R(q)); elastic: e = l(0) - l(q), the bias's constant term -k l(0)",
            );
        }
        for (k, t) in finger.tendons().iter().enumerate() {
            let range = nums(&[0.0, f_max]);
            // A spatial tendon's MuJoCo length is the path length l(q), which shrinks as the
            // tendon is pulled in: gear -1 makes the actuator length -l(q) = e(q) - l(0).
            let (gear, l0) = match finger.routing() {
                Some(r) if is_spatial(finger, k) => ("-1", r.reference_lengths()[k]),
                _ => ("1", 0.0),
            };
            match options.actuator {
                ActuatorKind::Ideal => x.empty(
                    "motor",
                    &[
                        ("name", t.name.clone()),
                        ("tendon", t.name.clone()),
                        ("gear", gear.into()),
                        ("ctrllimited", "true".into()),
                        ("ctrlrange", range.clone()),
                        ("forcelimited", "true".into()),
                        ("forcerange", range),
                    ],
                ),
                ActuatorKind::Elastic {
                    default_stiffness,
                    default_damping,
                } => {
                    let k = t.stiffness.unwrap_or(default_stiffness);
                    let c = t.damping.unwrap_or(default_damping);
                    x.empty(
                        "general",
                        &[
                            ("name", t.name.clone()),
                            ("tendon", t.name.clone()),
                            ("gear", gear.into()),
                            ("ctrllimited", "false".into()),
                            ("forcelimited", "true".into()),
                            ("forcerange", range),
                            ("gaintype", "fixed".into()),
                            ("gainprm", num(k)),
                            ("biastype", "affine".into()),
                            ("biasprm", nums(&[-k * l0, -k, -c])),
                        ],
                    )
                }
            }
            report.actuators += 1;
        }
    }
    x.close("actuator");
}
