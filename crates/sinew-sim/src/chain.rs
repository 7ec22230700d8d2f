//! A finger's serial chain: joint origins and axes, link inertials, joint damping, friction and
//! limits, and `<mimic>` coupling, read from a URDF or given as plain data.
//!
//! The state of a finger is the vector q of its n *actuated* joints (the joints of the tendon
//! map R, eq. 1). A mimic joint j (R2's distal joint follows the medial joint, Fig. 2) is a
//! kinematic coupling: q_j = multiplier · q_master + offset. Over all moving bodies this is
//! q_full = G q + o with a constant matrix G (one 1 or one multiplier per row), so the dynamics
//! of the full chain project to M = Gᵀ M_full G and h = Gᵀ h_full (see `dynamics`).
//! Fixed joints are folded into their parent body (their link's mass and inertia are added to
//! it, their origin is composed into the next joint's origin).

use std::collections::{HashMap, HashSet};

use crate::urdf_rs;

use nalgebra::{Isometry3, Matrix3, Translation3, Unit, UnitQuaternion, Vector3};

use crate::SimError;
use crate::dynamics::ChainLanes;

/// Largest number of actuated joints per finger (the tendon map's n).
pub const MAX_ACTUATED: usize = sinew_core::MAX_JOINTS;
/// Largest number of moving bodies (actuated plus mimic joints) per finger.
pub const MAX_BODIES: usize = 16;

/// How a body's joint angle is set from the actuated state q.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Coupling {
    /// The joint is actuated joint number `index` of the finger (row `index` of R).
    Actuated(usize),
    /// The joint follows actuated joint `master`: angle = multiplier · q_master + offset.
    Mimic {
        /// Zero-based actuated joint followed.
        master: usize,
        /// Gear ratio (URDF `multiplier`, default 1).
        multiplier: f64,
        /// Angle offset, rad (URDF `offset`, default 0).
        offset: f64,
    },
}

/// One moving body of the chain and the revolute joint that carries it.
///
/// Body `i`'s parent is body `i − 1`; body 0's parent is the finger's base link, which is
/// fixed in the hand.
#[derive(Debug, Clone, PartialEq)]
pub struct BodySpec {
    /// Name of the joint (for messages and look-ups).
    pub joint: String,
    /// Pose of the joint frame in the parent body's frame (URDF `<origin xyz rpy>`, with any
    /// fixed joints between the two folded in).
    pub origin: Isometry3<f64>,
    /// Rotation axis in the joint frame (unit vector, URDF `<axis>`).
    pub axis: Unit<Vector3<f64>>,
    /// Actuated or mimic.
    pub coupling: Coupling,
    /// Mass of the body (its link plus fixed-attached links), kg.
    pub mass: f64,
    /// Centre of mass in the body frame, m.
    pub com: Vector3<f64>,
    /// Inertia tensor about the centre of mass, in the body frame's axes, kg·m².
    pub inertia: Matrix3<f64>,
    /// Viscous joint damping (URDF `<dynamics damping>`), N·m·s/rad.
    pub damping: f64,
    /// Coulomb joint friction (URDF `<dynamics friction>`), N·m.
    pub friction: f64,
    /// Joint limits \[lower, upper\], rad, or `None` (continuous or unlimited).
    pub limits: Option<(f64, f64)>,
    /// URDF effort limit, N·m (kept for reference; a tendon-driven joint has no motor of its own).
    pub effort: f64,
    /// URDF velocity limit, rad/s (kept for reference).
    pub velocity: f64,
}

impl BodySpec {
    /// A revolute body with the given origin translation, axis, mass, centre of mass and
    /// diagonal principal inertia; no damping, friction or limits. For tests and examples.
    pub fn simple(
        joint: &str,
        coupling: Coupling,
        origin_xyz: [f64; 3],
        axis: [f64; 3],
        mass: f64,
        com: [f64; 3],
        inertia_diag: [f64; 3],
    ) -> Self {
        Self {
            joint: joint.to_string(),
            origin: Isometry3::translation(origin_xyz[0], origin_xyz[1], origin_xyz[2]),
            axis: Unit::new_normalize(Vector3::from(axis)),
            coupling,
            mass,
            com: Vector3::from(com),
            inertia: Matrix3::from_diagonal(&Vector3::from(inertia_diag)),
            damping: 0.0,
            friction: 0.0,
            limits: None,
            effort: 0.0,
            velocity: 0.0,
        }
    }
}

/// The immutable, validated serial-chain model of one finger.
#[derive(Debug, Clone, PartialEq)]
pub struct FingerChain {
    bodies: Vec<BodySpec>,
    n: usize,
    actuated_names: Vec<String>,
    base_link: String,
    base_pose: Isometry3<f64>,
    /// Movable joints branching off the chain's moving links, locked and folded in.
    locked: Vec<LockedJoint>,
    /// G: row = body, column = actuated joint.
    g: [[f64; MAX_ACTUATED]; MAX_BODIES],
    /// Which actuated joint drives each body (the column of G that is non-zero).
    master: [usize; MAX_BODIES],
    /// G\[body\]\[master\[body\]\], the one non-zero entry of each row of G.
    gain: [f64; MAX_BODIES],
    offset: [f64; MAX_BODIES],
    /// Per body, precomputed for the hot path: origin rotation, axis in the joint frame, its
    /// cross-product matrix K and K².
    fast: [FastBody; MAX_BODIES],
    /// The constants of the dynamics, per body (built from the above once).
    lanes: ChainLanes<f64>,
    /// Which construction this chain (or a clone of it) comes from.
    id: ChainId,
}

/// The construction a chain comes from: clones share it, chains built separately never do.
/// It only tells a hand that a finger's chain is still the one its paired dynamics were
/// built for; it takes no part in comparing chains (every two ids compare equal: chains are
/// equal by value).
#[derive(Debug, Clone, Copy)]
struct ChainId(u64);

impl PartialEq for ChainId {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl ChainId {
    fn next() -> Self {
        use std::sync::atomic::{AtomicU64, Ordering};
        static NEXT: AtomicU64 = AtomicU64::new(0);
        Self(NEXT.fetch_add(1, Ordering::Relaxed))
    }
}

/// Constant per-body data of the kinematics hot path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct FastBody {
    /// The origin rotation is the identity (rpy = 0): skip the product.
    pub origin_identity: bool,
    /// The axis is ±e_i: Some((i, sign)), so the joint rotation is a planar rotation.
    pub principal_axis: Option<(usize, f64)>,
    pub origin_rot: Matrix3<f64>,
    pub origin_xyz: Vector3<f64>,
    pub axis: Vector3<f64>,
    pub k: Matrix3<f64>,
    pub k2: Matrix3<f64>,
    /// The principal moments when the body's inertia tensor is diagonal in its frame (the
    /// usual URDF case): the base-frame inertia is then Σ_k d_k r_k r_kᵀ.
    pub inertia_diag: Option<[f64; 3]>,
}

fn bad(what: String, value: f64, expected: &'static str) -> SimError {
    SimError::BadParameter {
        what,
        value,
        expected,
    }
}

impl FingerChain {
    /// Builds a chain from plain data. Body `i`'s parent is body `i − 1`. The actuated indices
    /// must be exactly 0..n, each once; mimic masters must be actuated indices.
    pub fn new(bodies: Vec<BodySpec>) -> Result<Self, SimError> {
        Self::build(bodies, "base".to_string(), Isometry3::identity())
    }

    fn build(
        bodies: Vec<BodySpec>,
        base_link: String,
        base_pose: Isometry3<f64>,
    ) -> Result<Self, SimError> {
        if bodies.len() > MAX_BODIES {
            return Err(SimError::TooLarge {
                what: "moving bodies",
                count: bodies.len(),
                max: MAX_BODIES,
            });
        }
        let mut names: Vec<Option<String>> = vec![None; MAX_ACTUATED];
        let mut n = 0;
        for b in &bodies {
            if let Coupling::Actuated(i) = b.coupling {
                if i >= MAX_ACTUATED {
                    return Err(SimError::TooLarge {
                        what: "actuated joints",
                        count: i + 1,
                        max: MAX_ACTUATED,
                    });
                }
                if names[i].is_some() {
                    return Err(SimError::DuplicateJoint {
                        joint: b.joint.clone(),
                    });
                }
                names[i] = Some(b.joint.clone());
                n = n.max(i + 1);
            }
        }
        if n == 0 {
            return Err(SimError::NoJoints);
        }
        let mut actuated_names = Vec::with_capacity(n);
        for (i, name) in names.iter().take(n).enumerate() {
            match name {
                Some(s) => actuated_names.push(s.clone()),
                None => {
                    return Err(bad(
                        format!("actuated joint index {i}"),
                        i as f64,
                        "present: actuated indices must be 0..n without gaps",
                    ));
                }
            }
        }
        let mut g = [[0.0; MAX_ACTUATED]; MAX_BODIES];
        let mut master = [0; MAX_BODIES];
        let mut offset = [0.0; MAX_BODIES];
        let mut fast = [FastBody {
            origin_identity: true,
            principal_axis: None,
            origin_rot: Matrix3::identity(),
            origin_xyz: Vector3::zeros(),
            axis: Vector3::x(),
            k: Matrix3::zeros(),
            k2: Matrix3::zeros(),
            inertia_diag: None,
        }; MAX_BODIES];
        for (j, b) in bodies.iter().enumerate() {
            let finite_vec = b.com.iter().all(|v| v.is_finite())
                && b.inertia.iter().all(|v| v.is_finite())
                && b.origin.translation.vector.iter().all(|v| v.is_finite())
                && b.origin.rotation.coords.iter().all(|v| v.is_finite())
                && b.axis.iter().all(|v| v.is_finite());
            if !finite_vec {
                return Err(bad(
                    format!("a pose, axis or inertia entry of joint `{}`", b.joint),
                    f64::NAN,
                    "finite",
                ));
            }
            if !(b.mass >= 0.0) || !b.mass.is_finite() {
                return Err(bad(
                    format!("mass of the link of joint `{}`", b.joint),
                    b.mass,
                    "finite and ≥ 0 kg",
                ));
            }
            let sym = (b.inertia - b.inertia.transpose()).abs().max();
            let min_eig = b.inertia.symmetric_eigenvalues().min();
            if sym > 1e-12 * (1.0 + b.inertia.abs().max()) || min_eig < -1e-12 {
                return Err(bad(
                    format!(
                        "inertia tensor of the link of joint `{}` (smallest eigenvalue)",
                        b.joint
                    ),
                    min_eig,
                    "symmetric positive semi-definite, kg·m²",
                ));
            }
            for (what, v) in [("damping", b.damping), ("friction", b.friction)] {
                if !(v >= 0.0) || !v.is_finite() {
                    return Err(bad(
                        format!("{what} of joint `{}`", b.joint),
                        v,
                        "finite and ≥ 0",
                    ));
                }
            }
            if let Some((lo, hi)) = b.limits
                && (!(lo < hi) || !lo.is_finite() || !hi.is_finite())
            {
                return Err(bad(
                    format!("lower limit of joint `{}` (upper {hi})", b.joint),
                    lo,
                    "finite and below the upper limit",
                ));
            }
            let a = b.axis.into_inner();
            let k = Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0);
            let origin_rot = *b.origin.rotation.to_rotation_matrix().matrix();
            let principal_axis = (0..3).find_map(|i| {
                let others_zero = (0..3).all(|l| l == i || a[l] == 0.0);
                (others_zero && a[i].abs() == 1.0).then_some((i, a[i]))
            });
            fast[j] = FastBody {
                origin_identity: origin_rot == Matrix3::identity(),
                principal_axis,
                origin_rot,
                origin_xyz: b.origin.translation.vector,
                axis: a,
                k,
                k2: k * k,
                inertia_diag: (0..3)
                    .all(|r| (0..3).all(|c| r == c || b.inertia[(r, c)] == 0.0))
                    .then(|| [0, 1, 2].map(|d| b.inertia[(d, d)])),
            };
            match b.coupling {
                Coupling::Actuated(i) => {
                    g[j][i] = 1.0;
                    master[j] = i;
                }
                Coupling::Mimic {
                    master: m,
                    multiplier,
                    offset: o,
                } => {
                    if m >= n {
                        return Err(SimError::BadMimic {
                            joint: b.joint.clone(),
                            master: format!("actuated joint {m}"),
                        });
                    }
                    if !multiplier.is_finite() || !o.is_finite() {
                        return Err(bad(
                            format!("mimic multiplier/offset of joint `{}`", b.joint),
                            if multiplier.is_finite() {
                                o
                            } else {
                                multiplier
                            },
                            "finite",
                        ));
                    }
                    g[j][m] = multiplier;
                    master[j] = m;
                    offset[j] = o;
                }
            }
        }
        let gain = std::array::from_fn(|j| g[j][master[j]]);
        let mut chain = Self {
            bodies,
            n,
            actuated_names,
            base_link,
            base_pose,
            locked: Vec::new(),
            g,
            master,
            gain,
            offset,
            fast,
            lanes: ChainLanes::empty(),
            id: ChainId::next(),
        };
        chain.lanes = ChainLanes::of(&chain);
        Ok(chain)
    }

    /// Precomputed constant data of body `j`.
    #[inline]
    pub(crate) fn fast(&self, j: usize) -> &FastBody {
        &self.fast[j]
    }

    /// The mimic offset o of body `j` (q_full = G q + o).
    #[inline]
    pub(crate) fn offset(&self, j: usize) -> f64 {
        self.offset[j]
    }

    /// The constants of the dynamics.
    #[inline]
    pub(crate) fn lanes(&self) -> &ChainLanes<f64> {
        &self.lanes
    }

    /// Identifies the construction this chain comes from (shared by its clones only).
    #[inline]
    pub(crate) fn id(&self) -> u64 {
        self.id.0
    }

    /// Builds the chain of one finger from a parsed URDF and the names of its actuated joints
    /// (in the order of the rows of the finger's tendon map).
    ///
    /// Walks from the parent link of the shallowest actuated joint (the base, fixed in the
    /// hand) down to the deepest chain joint. Chain joints are the named ones plus every
    /// `<mimic>` joint that follows one of them (directly or through other mimics). Fixed
    /// joints are folded into their parent body, including fixed links below the last joint
    /// (e.g. a fingertip). A movable joint that branches off a moving link of the chain (and
    /// is not a chain joint) is *locked*: folded in like a fixed joint at the angle nearest 0
    /// within its limits, with its subtree, and listed by [`locked_joints`](Self::locked_joints)
    /// — its mass is never dropped. A movable joint *on* the chain that is not a chain joint is
    /// an error.
    ///
    /// The order of `actuated` is the order of the state and must be the order of the rows of
    /// the finger's tendon map; [`from_finger`](Self::from_finger) takes it from the finger so
    /// that the two cannot disagree.
    pub fn from_urdf<S: AsRef<str>>(
        robot: &urdf_rs::Robot,
        actuated: &[S],
    ) -> Result<Self, SimError> {
        let actuated: Vec<&str> = actuated.iter().map(AsRef::as_ref).collect();
        if actuated.is_empty() {
            return Err(SimError::NoJoints);
        }
        if actuated.len() > MAX_ACTUATED {
            return Err(SimError::TooLarge {
                what: "actuated joints",
                count: actuated.len(),
                max: MAX_ACTUATED,
            });
        }
        let joints: HashMap<&str, &urdf_rs::Joint> =
            robot.joints.iter().map(|j| (j.name.as_str(), j)).collect();
        let links: HashMap<&str, &urdf_rs::Link> =
            robot.links.iter().map(|l| (l.name.as_str(), l)).collect();
        // The joint whose child is a link.
        let parent_joint: HashMap<&str, &urdf_rs::Joint> = robot
            .joints
            .iter()
            .map(|j| (j.child.link.as_str(), j))
            .collect();
        let mut children: HashMap<&str, Vec<&urdf_rs::Joint>> = HashMap::new();
        for j in &robot.joints {
            children.entry(j.parent.link.as_str()).or_default().push(j);
        }

        // Actuated joints and their indices.
        let mut index: HashMap<&str, usize> = HashMap::new();
        for (i, &name) in actuated.iter().enumerate() {
            let j = joints.get(name).ok_or_else(|| SimError::UnknownJoint {
                joint: name.to_string(),
            })?;
            check_type(j)?;
            if index.insert(j.name.as_str(), i).is_some() {
                return Err(SimError::DuplicateJoint {
                    joint: name.to_string(),
                });
            }
        }
        // Mimic closure: resolve every mimic joint to an actuated master, if it has one.
        let mut coupling: HashMap<&str, Coupling> = index
            .iter()
            .map(|(&k, &i)| (k, Coupling::Actuated(i)))
            .collect();
        for j in &robot.joints {
            if coupling.contains_key(j.name.as_str()) {
                continue;
            }
            let (mut mult, mut off) = (1.0, 0.0);
            let mut cur: &urdf_rs::Joint = j;
            let mut hops = 0;
            let resolved = loop {
                let Some(m) = &cur.mimic else { break None };
                let a = m.multiplier.unwrap_or(1.0);
                let b = m.offset.unwrap_or(0.0);
                // cur = a · master + b, master = mult' ... compose: q_j = mult·q_cur + off.
                off += mult * b;
                mult *= a;
                if let Some(&i) = index.get(m.joint.as_str()) {
                    break Some(i);
                }
                match joints.get(m.joint.as_str()) {
                    Some(next) if hops < robot.joints.len() => {
                        cur = *next;
                        hops += 1;
                    }
                    _ => break None,
                }
            };
            if let Some(i) = resolved {
                check_type(j)?;
                coupling.insert(
                    j.name.as_str(),
                    Coupling::Mimic {
                        master: i,
                        multiplier: mult,
                        offset: off,
                    },
                );
            }
        }
        // Path from the root to each chain joint.
        let path_of = |joint: &'_ urdf_rs::Joint| -> Vec<String> {
            let mut path = vec![joint.name.clone()];
            let mut link = joint.parent.link.as_str();
            while let Some(pj) = parent_joint.get(link) {
                if path.len() > robot.joints.len() {
                    break; // a cycle; urdf-rs does not check trees
                }
                path.push(pj.name.clone());
                link = pj.parent.link.as_str();
            }
            path.reverse();
            path
        };
        let mut deepest: Option<Vec<String>> = None;
        for name in coupling.keys() {
            let p = path_of(joints[name]);
            if deepest.as_ref().is_none_or(|d| p.len() > d.len()) {
                deepest = Some(p);
            }
        }
        let path = deepest.unwrap_or_default();
        for name in coupling.keys() {
            if !path.iter().any(|p| p == name) {
                return Err(SimError::NotSerial {
                    joint: name.to_string(),
                });
            }
        }
        // Trim to start at the shallowest chain joint.
        let start = path
            .iter()
            .position(|p| coupling.contains_key(p.as_str()))
            .unwrap_or(0);
        let path = &path[start..];
        let first = joints[path[0].as_str()];
        let base_link = first.parent.link.clone();
        // Base pose in the root frame (joints above the base at zero).
        let mut base_pose = Isometry3::identity();
        {
            let mut link = base_link.as_str();
            let mut hops = 0;
            while let Some(pj) = parent_joint.get(link) {
                base_pose = pose(&pj.origin) * base_pose;
                link = pj.parent.link.as_str();
                hops += 1;
                if hops > robot.joints.len() {
                    break;
                }
            }
        }
        // Walk the path: each chain joint starts a body.
        let on_path: HashSet<&str> = path.iter().map(String::as_str).collect();
        let tree = Tree {
            links: &links,
            children: &children,
            on_path: &on_path,
        };
        let mut locked: Vec<LockedJoint> = Vec::new();
        let mut bodies: Vec<BodySpec> = Vec::new();
        let mut pending_origin = Isometry3::identity(); // from the current body frame
        let mut acc: Option<Accum> = None;
        for name in path.iter() {
            let j = joints[name.as_str()];
            let Some(&c) = coupling.get(name.as_str()) else {
                if j.joint_type != urdf_rs::JointType::Fixed {
                    return Err(SimError::UnlistedJoint {
                        joint: name.clone(),
                    });
                }
                pending_origin *= pose(&j.origin);
                continue;
            };
            if let Some(a) = acc.take() {
                finish(&mut bodies, a);
            }
            let origin = pending_origin * pose(&j.origin);
            pending_origin = Isometry3::identity();
            let mut a = Accum::new(j, origin, c)?;
            // Fold the child link and every fixed or locked subtree hanging off it; a joint
            // that is on the path continues the path instead.
            fold_link(
                &mut a,
                j.child.link.as_str(),
                Isometry3::identity(),
                &tree,
                j.name.as_str(),
                &mut locked,
            )?;
            acc = Some(a);
        }
        if let Some(a) = acc.take() {
            finish(&mut bodies, a);
        }
        // Fixed links on the path were folded by `fold_link` (they are fixed subtrees of the
        // body before them); the walk only composed their origins, so each is counted once.
        if bodies.len() > MAX_BODIES {
            return Err(SimError::TooLarge {
                what: "moving bodies",
                count: bodies.len(),
                max: MAX_BODIES,
            });
        }
        let mut chain = Self::build(bodies, base_link, base_pose)?;
        chain.locked = locked;
        Ok(chain)
    }

    /// The chain of `finger` of `hand`, with the actuated joints in the order of the rows of
    /// the finger's tendon map (so that the state order and R always agree).
    pub fn from_finger(
        hand: &sinew_urdf::Hand,
        finger: &sinew_urdf::Finger,
    ) -> Result<Self, SimError> {
        Self::from_urdf(hand.robot(), finger.joints())
    }

    /// Movable joints that branch off the chain's moving links and were locked (folded in as
    /// fixed at the angle given), in the order found. Empty for a plain serial finger.
    pub fn locked_joints(&self) -> &[LockedJoint] {
        &self.locked
    }

    /// Number of actuated joints n.
    pub fn joints(&self) -> usize {
        self.n
    }

    /// Number of moving bodies (actuated plus mimic joints).
    pub fn bodies(&self) -> usize {
        self.bodies.len()
    }

    /// The moving bodies, base to tip.
    pub fn body_specs(&self) -> &[BodySpec] {
        &self.bodies
    }

    /// Names of the actuated joints, in state order.
    pub fn actuated_names(&self) -> &[String] {
        &self.actuated_names
    }

    /// The URDF limits (lower, upper) of actuated joint `i`, rad; `None` for a continuous
    /// joint or one without a valid range.
    pub fn joint_limits(&self, i: usize) -> Option<(f64, f64)> {
        let name = self.actuated_names.get(i)?;
        self.bodies.iter().find(|b| &b.joint == name)?.limits
    }

    /// Index of the body carried by the joint called `joint`, if it is on the chain.
    pub fn body_index(&self, joint: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.joint == joint)
    }

    /// The base link (fixed in the hand).
    pub fn base_link(&self) -> &str {
        &self.base_link
    }

    /// Pose of the base link in the URDF root frame (joints above the base at zero).
    pub fn base_pose(&self) -> &Isometry3<f64> {
        &self.base_pose
    }

    /// G\[body\]\[joint\]: ∂q_full/∂q.
    pub fn coupling_matrix(&self) -> &[[f64; MAX_ACTUATED]; MAX_BODIES] {
        &self.g
    }

    /// The actuated joint that drives body `body` and the factor G\[body\]\[master\].
    #[inline]
    pub fn master_of(&self, body: usize) -> (usize, f64) {
        (self.master[body], self.gain[body])
    }

    /// Expands actuated positions (or, with `with_offset = false`, velocities) to all bodies:
    /// q_full = G q + o.
    #[inline]
    pub fn expand(&self, q: &[f64], with_offset: bool, out: &mut [f64; MAX_BODIES]) {
        for j in 0..self.bodies.len() {
            let (m, g) = self.master_of(j);
            let qm = q.get(m).copied().unwrap_or(0.0);
            out[j] = g * qm + if with_offset { self.offset[j] } else { 0.0 };
        }
    }

    /// Projects body-joint torques onto the actuated joints: τ = Gᵀ τ_full.
    #[inline]
    pub fn project(&self, tau_full: &[f64; MAX_BODIES], out: &mut [f64; MAX_ACTUATED]) {
        out.fill(0.0);
        for j in 0..self.bodies.len() {
            let (m, g) = self.master_of(j);
            out[m] += g * tau_full[j];
        }
    }
}

fn check_type(j: &urdf_rs::Joint) -> Result<(), SimError> {
    use urdf_rs::JointType as T;
    let kind = match j.joint_type {
        T::Revolute | T::Continuous => return Ok(()),
        T::Fixed => "fixed",
        T::Prismatic => "prismatic",
        T::Floating => "floating",
        T::Planar => "planar",
        T::Spherical => "spherical",
    };
    Err(SimError::UnsupportedJoint {
        joint: j.name.clone(),
        kind,
    })
}

/// URDF `<origin xyz rpy>` as an isometry (rpy = fixed-axis roll about x, pitch about y,
/// yaw about z: R = Rz(y) Ry(p) Rx(r)).
fn pose(p: &urdf_rs::Pose) -> Isometry3<f64> {
    let t = Translation3::new(p.xyz[0], p.xyz[1], p.xyz[2]);
    let r = UnitQuaternion::from_euler_angles(p.rpy[0], p.rpy[1], p.rpy[2]);
    Isometry3::from_parts(t, r)
}

/// Mass, first moment and inertia about the body origin, accumulated while folding links.
struct Accum {
    spec: BodySpec,
    mass: f64,
    first: Vector3<f64>,
    inertia_o: Matrix3<f64>,
}

impl Accum {
    fn new(
        j: &urdf_rs::Joint,
        origin: Isometry3<f64>,
        coupling: Coupling,
    ) -> Result<Self, SimError> {
        let axis = joint_axis(j)?;
        let limits = match j.joint_type {
            urdf_rs::JointType::Revolute
                if j.limit.lower.is_finite()
                    && j.limit.upper.is_finite()
                    && j.limit.lower < j.limit.upper =>
            {
                Some((j.limit.lower, j.limit.upper))
            }
            _ => None,
        };
        let (damping, friction) = j
            .dynamics
            .as_ref()
            .map(|d| (d.damping, d.friction))
            .unwrap_or((0.0, 0.0));
        Ok(Self {
            spec: BodySpec {
                joint: j.name.clone(),
                origin,
                axis,
                coupling,
                mass: 0.0,
                com: Vector3::zeros(),
                inertia: Matrix3::zeros(),
                damping,
                friction,
                limits,
                effort: j.limit.effort,
                velocity: j.limit.velocity,
            },
            mass: 0.0,
            first: Vector3::zeros(),
            inertia_o: Matrix3::zeros(),
        })
    }

    fn add(&mut self, link: &urdf_rs::Link, frame: &Isometry3<f64>) {
        let ine = &link.inertial;
        let m = ine.mass.value;
        let com_pose = frame * pose(&ine.origin);
        let c = com_pose.translation.vector;
        let r = com_pose.rotation.to_rotation_matrix();
        let i = &ine.inertia;
        let local = Matrix3::new(
            i.ixx, i.ixy, i.ixz, //
            i.ixy, i.iyy, i.iyz, //
            i.ixz, i.iyz, i.izz,
        );
        let rot = r.matrix() * local * r.matrix().transpose();
        self.mass += m;
        self.first += m * c;
        self.inertia_o += rot + m * (c.norm_squared() * Matrix3::identity() - c * c.transpose());
    }
}

fn finish(bodies: &mut Vec<BodySpec>, a: Accum) {
    let mut spec = a.spec;
    spec.mass = a.mass;
    if a.mass > 0.0 {
        let c = a.first / a.mass;
        spec.com = c;
        spec.inertia =
            a.inertia_o - a.mass * (c.norm_squared() * Matrix3::identity() - c * c.transpose());
        spec.inertia = 0.5 * (spec.inertia + spec.inertia.transpose());
    } else {
        spec.inertia = a.inertia_o;
    }
    bodies.push(spec);
}

/// The parsed hand as the chain walk needs it.
struct Tree<'a> {
    links: &'a HashMap<&'a str, &'a urdf_rs::Link>,
    children: &'a HashMap<&'a str, Vec<&'a urdf_rs::Joint>>,
    /// Joints on the path from the base to the deepest chain joint.
    on_path: &'a HashSet<&'a str>,
}

/// A movable joint off the chain, locked and folded into the body it hangs from.
#[derive(Debug, Clone, PartialEq)]
pub struct LockedJoint {
    /// The joint's name.
    pub joint: String,
    /// The angle it is locked at, rad: 0, or the nearer limit if 0 is outside them.
    pub angle: f64,
}

/// The unit axis of a movable joint, or an error for a zero or non-finite `<axis>`.
fn joint_axis(j: &urdf_rs::Joint) -> Result<Unit<Vector3<f64>>, SimError> {
    let ax = Vector3::new(j.axis.xyz[0], j.axis.xyz[1], j.axis.xyz[2]);
    if !ax.iter().all(|v| v.is_finite()) {
        return Err(SimError::BadAxis {
            joint: j.name.clone(),
            axis: j.axis.xyz.0,
        });
    }
    Unit::try_new(ax, 1e-12).ok_or_else(|| SimError::BadAxis {
        joint: j.name.clone(),
        axis: j.axis.xyz.0,
    })
}

/// The angle a branch joint is locked at: 0, clamped into its limits when it has them.
fn lock_angle(j: &urdf_rs::Joint) -> f64 {
    let (lo, hi) = (j.limit.lower, j.limit.upper);
    if j.joint_type == urdf_rs::JointType::Revolute && lo.is_finite() && hi.is_finite() && lo <= hi
    {
        0.0_f64.clamp(lo, hi)
    } else {
        0.0
    }
}

fn fold_link(
    a: &mut Accum,
    link: &str,
    frame: Isometry3<f64>,
    tree: &Tree<'_>,
    joint: &str,
    locked: &mut Vec<LockedJoint>,
) -> Result<(), SimError> {
    let l = tree.links.get(link).ok_or_else(|| SimError::UnknownLink {
        link: link.to_string(),
        joint: joint.to_string(),
    })?;
    a.add(l, &frame);
    if let Some(kids) = tree.children.get(link) {
        for j in kids {
            let child_frame = if j.joint_type == urdf_rs::JointType::Fixed {
                // A fixed joint on the path is folded here too (its link belongs to this
                // body); the path walk only composes its origin for the next chain joint.
                frame * pose(&j.origin)
            } else if tree.on_path.contains(j.name.as_str()) {
                // A chain joint (or an unlisted movable joint, which the walk refuses).
                continue;
            } else {
                // A movable branch off this moving link: locked, never dropped.
                check_type(j)?;
                let axis = joint_axis(j)?;
                let angle = lock_angle(j);
                locked.push(LockedJoint {
                    joint: j.name.clone(),
                    angle,
                });
                frame * pose(&j.origin) * UnitQuaternion::from_axis_angle(&axis, angle)
            };
            fold_link(
                a,
                j.child.link.as_str(),
                child_frame,
                tree,
                j.name.as_str(),
                locked,
            )?;
        }
    }
    Ok(())
}
