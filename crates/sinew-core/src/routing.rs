//! Tendon routes through guide sites: the moment arms R(q) and path lengths l(q) of a finger
//! at any posture (`docs/algorithm.md`, "At a posture").
//!
//! A tendon runs from the actuator end through sites p_1 … p_s fixed on the finger's links;
//! its path length is l_k(q) = Σ_j |p_{j+1}(q) − p_j(q)| and its moment arm on joint i is
//!
//! R_ik(q) = R⁰_ik − ∂l_k/∂q_i,
//!
//! with R⁰ the constant radii of the tendon's pulleys (`<sinew:route>`). A positive arm still
//! means that pulling turns the joint positively: pulling a tendon in shortens its path, and
//! the joint that shortens it is the one it turns. The derivative is exact (no finite
//! differences): a site moved by a revolute joint with unit axis ω through c has
//! ∂p/∂θ = ω × (p − c), so segment u = (p_b − p_a)/|p_b − p_a| contributes
//! u · (ω × (p_b − c)) for a joint that moves p_b only and −u · (ω × (p_a − c)) for one that
//! moves p_a only (a joint that moves both turns the segment rigidly and changes no length).
//!
//! [`TendonRouting`] is the immutable model (frames, sites, R⁰), built once; its evaluation
//! works on fixed-size arrays, never allocates and does O(frames + sites) work, so the
//! controller can call it every tick. Without `std`, sines and cosines come from `libm`.

use crate::tendon_map::{Radii, norm};
use crate::{MAX_JOINTS, MAX_TENDONS, ModelError, TendonMap};

/// Most guide sites a tendon may have.
pub const MAX_SITES: usize = 16;
/// Most moving frames (finger joints and the mimic joints that move sites) a routing may have.
pub const MAX_FRAMES: usize = 24;

/// A joint frame of the finger's chain, in parent-first order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RoutingFrame {
    /// The parent frame's index, or `None` for the finger's base frame.
    pub parent: Option<usize>,
    /// The fixed rotation from the parent frame to this joint's frame (row-major; the URDF
    /// joint origin's `rpy`, composed with any fixed joints in between).
    pub rotation: [[f64; 3]; 3],
    /// The fixed translation of this joint's frame in the parent frame, m.
    pub translation: [f64; 3],
    /// The joint axis in this joint's frame (normalised by [`TendonRouting::new`]).
    pub axis: [f64; 3],
    /// The finger joint (row of R) that drives it.
    pub joint: usize,
    /// θ = multiplier · q_joint + offset: 1 and 0 for a finger joint, the `<mimic>` values
    /// for a joint that follows one.
    pub multiplier: f64,
    /// See [`multiplier`](Self::multiplier), rad.
    pub offset: f64,
}

/// A guide site: a point fixed in a frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RoutingSite {
    /// The frame it is fixed in ([`RoutingFrame`] index), `None` for the base frame.
    pub frame: Option<usize>,
    /// Its coordinates in that frame, m.
    pub point: [f64; 3],
}

/// Why a routing was rejected.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RoutingError {
    /// The number of joints is 0 or above [`MAX_JOINTS`], or R⁰ has the wrong shape.
    #[error(
        "a routing needs 1 to {max} joints and n + 1 tendons; got {joints} joints and {tendons} tendons"
    )]
    Shape {
        /// Joints given.
        joints: usize,
        /// Tendons given.
        tendons: usize,
        /// [`MAX_JOINTS`].
        max: usize,
    },
    /// More frames than [`MAX_FRAMES`].
    #[error("the routing has {frames} moving frames; at most {max} are supported")]
    TooManyFrames {
        /// Frames given.
        frames: usize,
        /// [`MAX_FRAMES`].
        max: usize,
    },
    /// A frame's parent is not an earlier frame, or it names a joint outside the finger.
    #[error(
        "frame {frame} names parent {parent:?} and joint {joint}: parents must come earlier and joints be rows of R"
    )]
    BadFrame {
        /// The frame.
        frame: usize,
        /// Its parent.
        parent: Option<usize>,
        /// Its joint.
        joint: usize,
    },
    /// A frame's numbers are not finite, or its axis is (nearly) zero.
    #[error("frame {frame} has a non-finite number or a zero axis")]
    BadFrameNumbers {
        /// The frame.
        frame: usize,
    },
    /// A tendon has one site, or more than [`MAX_SITES`].
    #[error("tendon {tendon} has {sites} sites; a tendon has none or 2 to {max}")]
    SiteCount {
        /// The tendon.
        tendon: usize,
        /// Sites given.
        sites: usize,
        /// [`MAX_SITES`].
        max: usize,
    },
    /// A site names a frame that does not exist, or has a non-finite coordinate.
    #[error("site {site} of tendon {tendon} has an unknown frame or a non-finite coordinate")]
    BadSite {
        /// The tendon.
        tendon: usize,
        /// The site (0-based, from the actuator end).
        site: usize,
    },
    /// A constant radius is not finite.
    #[error("the pulley radius of tendon {tendon} on joint {joint} is not finite")]
    BadRadius {
        /// The joint.
        joint: usize,
        /// The tendon.
        tendon: usize,
    },
}

/// The routing of a finger's n + 1 tendons: constant pulley radii R⁰ plus guide sites on the
/// links, evaluated at any posture into R(q), l(q) and P⁻¹(q). Immutable after
/// [`TendonRouting::new`]; every evaluation is allocation-free.
#[derive(Debug, Clone, PartialEq)]
pub struct TendonRouting {
    n: usize,
    radii: Radii,
    frames: [RoutingFrame; MAX_FRAMES],
    /// Bit f set: frame f is frame g itself or one of its ancestors (entry g).
    ancestors: [u32; MAX_FRAMES],
    frame_count: usize,
    sites: [[RoutingSite; MAX_SITES]; MAX_TENDONS],
    site_count: [usize; MAX_TENDONS],
    /// The segments across one joint, of every tendon, in one flat table (the per-tick path
    /// runs through it without branching on the kind of segment).
    joints: SegmentTable,
    joint_count: usize,
    /// (tendon, first site) of the segments that need world poses.
    general_segments: [(u8, u8); MAX_SEGMENTS],
    general_count: usize,
    /// Per tendon, the summed length of its segments within one frame, m.
    fixed_length: [f64; MAX_TENDONS],
    /// l(0): the path lengths at the zero posture (the excursions' reference), m.
    reference: [f64; MAX_TENDONS],
}

/// Most segments a routing has, over all tendons.
const MAX_SEGMENTS: usize = MAX_TENDONS * (MAX_SITES - 1);

/// A segment of a tendon's path, in the form its evaluation needs.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Segment {
    /// Both sites in one frame: a constant length, m.
    Fixed(f64),
    /// Across exactly one joint.
    Joint(JointSegment),
    /// Anything else (across several joints): world poses of both sites.
    General,
}

/// A segment across exactly one joint frame `frame` (one site in it, the other in its
/// parent), evaluated in the joint's frame before its rotation, where the axis k is fixed and
/// passes through the origin: the moving site's point v rotates to
/// Rv = v cos θ + (k × v) sin θ + k (k·v)(1 − cos θ), the length is |Rv − a| (a the other site
/// in that frame), and ∂l/∂θ = (Rv − a) · (k × Rv) / l with
/// k × Rv = (k × v) cos θ + (k (k·v) − v) sin θ.
#[derive(Debug, Clone, Copy, PartialEq)]
struct JointSegment {
    tendon: usize,
    frame: usize,
    joint: usize,
    multiplier: f64,
    a: [f64; 3],
    v: [f64; 3],
    k_x_v: [f64; 3],
    k_kv_minus_v: [f64; 3],
    k_kv: [f64; 3],
}

/// [`JointSegment`]s stored by field (one array per coordinate), so that the per-tick loop
/// over them is a straight run of arithmetic the compiler can vectorise.
#[derive(Debug, Clone, PartialEq)]
struct SegmentTable {
    tendon: [usize; MAX_SEGMENTS],
    joint: [usize; MAX_SEGMENTS],
    frame: [usize; MAX_SEGMENTS],
    multiplier: [f64; MAX_SEGMENTS],
    a: [[f64; MAX_SEGMENTS]; 3],
    v: [[f64; MAX_SEGMENTS]; 3],
    k_x_v: [[f64; MAX_SEGMENTS]; 3],
    k_kv_minus_v: [[f64; MAX_SEGMENTS]; 3],
    k_kv: [[f64; MAX_SEGMENTS]; 3],
}

impl SegmentTable {
    fn new(segments: &[JointSegment]) -> Self {
        let z = [0.0; MAX_SEGMENTS];
        let mut t = Self {
            tendon: [0; MAX_SEGMENTS],
            joint: [0; MAX_SEGMENTS],
            frame: [0; MAX_SEGMENTS],
            multiplier: z,
            a: [z; 3],
            v: [z; 3],
            k_x_v: [z; 3],
            k_kv_minus_v: [z; 3],
            k_kv: [z; 3],
        };
        for (j, seg) in segments.iter().enumerate() {
            t.tendon[j] = seg.tendon;
            t.joint[j] = seg.joint;
            t.frame[j] = seg.frame;
            t.multiplier[j] = seg.multiplier;
            for x in 0..3 {
                t.a[x][j] = seg.a[x];
                t.v[x][j] = seg.v[x];
                t.k_x_v[x][j] = seg.k_x_v[x];
                t.k_kv_minus_v[x][j] = seg.k_kv_minus_v[x];
                t.k_kv[x][j] = seg.k_kv[x];
            }
        }
        t
    }
}

/// One evaluation of a routing at a posture (caller-owned, `Copy`, no heap): the results and
/// the frame poses it computed them from (scratch, so that a call initialises nothing it does
/// not use).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RoutingEval {
    /// R(q), rows = joints, columns = tendons, m (entries beyond n × (n + 1) unspecified).
    pub radii: Radii,
    /// l(q), the site-path lengths (0 for a tendon without sites), m.
    pub lengths: [f64; MAX_TENDONS],
    poses: Poses,
    /// θ, sin θ and cos θ of each frame.
    frame_angle: [f64; MAX_FRAMES],
    frame_sin: [f64; MAX_FRAMES],
    frame_cos: [f64; MAX_FRAMES],
    /// Per joint-crossing segment: sin θ, cos θ of its joint, its length and −∂l/∂θ · m.
    seg_sin: [f64; MAX_SEGMENTS],
    seg_cos: [f64; MAX_SEGMENTS],
    seg_len: [f64; MAX_SEGMENTS],
    seg_dl: [f64; MAX_SEGMENTS],
}

impl Default for RoutingEval {
    fn default() -> Self {
        Self {
            radii: [[0.0; MAX_TENDONS]; MAX_JOINTS],
            lengths: [0.0; MAX_TENDONS],
            poses: Poses {
                rot: [IDENTITY; MAX_FRAMES],
                origin: [[0.0; 3]; MAX_FRAMES],
                axis: [[0.0; 3]; MAX_FRAMES],
            },
            frame_angle: [0.0; MAX_FRAMES],
            frame_sin: [0.0; MAX_FRAMES],
            frame_cos: [1.0; MAX_FRAMES],
            seg_sin: [0.0; MAX_SEGMENTS],
            seg_cos: [0.0; MAX_SEGMENTS],
            seg_len: [0.0; MAX_SEGMENTS],
            seg_dl: [0.0; MAX_SEGMENTS],
        }
    }
}

const IDENTITY: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

fn mat_mul(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut out = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            out[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
        }
    }
    out
}

fn mat_vec(a: &[[f64; 3]; 3], v: &[f64; 3]) -> [f64; 3] {
    [
        a[0][0] * v[0] + a[0][1] * v[1] + a[0][2] * v[2],
        a[1][0] * v[0] + a[1][1] * v[1] + a[1][2] * v[2],
        a[2][0] * v[0] + a[2][1] * v[1] + a[2][2] * v[2],
    ]
}

fn sub(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot3(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

use crate::trig::sin_cos;

/// Rotation about unit axis `k` by θ (Rodrigues).
fn axis_angle(k: &[f64; 3], theta: f64) -> [[f64; 3]; 3] {
    let (s, c) = sin_cos(theta);
    let v = 1.0 - c;
    let [x, y, z] = *k;
    [
        [c + x * x * v, x * y * v - z * s, x * z * v + y * s],
        [y * x * v + z * s, c + y * y * v, y * z * v - x * s],
        [z * x * v - y * s, z * y * v + x * s, c + z * z * v],
    ]
}

/// The world pose of every frame at a posture: rotation, origin, world axis.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Poses {
    rot: [[[f64; 3]; 3]; MAX_FRAMES],
    origin: [[f64; 3]; MAX_FRAMES],
    axis: [[f64; 3]; MAX_FRAMES],
}

/// The evaluation form of the segment between sites `a` and `b` of tendon `tendon`.
fn classify(
    frames: &[RoutingFrame; MAX_FRAMES],
    a: &RoutingSite,
    b: &RoutingSite,
    tendon: usize,
) -> Segment {
    if a.frame == b.frame {
        return Segment::Fixed(norm(&sub(&b.point, &a.point)));
    }
    // The moving end in `frame`, the other in its parent.
    let across = match (a.frame, b.frame) {
        (_, Some(f)) if frames[f].parent == a.frame => Some((f, a.point, b.point)),
        (Some(f), _) if frames[f].parent == b.frame => Some((f, b.point, a.point)),
        _ => None,
    };
    let Some((frame, parent_point, v)) = across else {
        return Segment::General;
    };
    let fr = &frames[frame];
    // The parent-frame point in the joint's frame before its rotation: R0ᵀ (p − t).
    let p = sub(&parent_point, &fr.translation);
    let r0 = &fr.rotation;
    let a = [
        r0[0][0] * p[0] + r0[1][0] * p[1] + r0[2][0] * p[2],
        r0[0][1] * p[0] + r0[1][1] * p[1] + r0[2][1] * p[2],
        r0[0][2] * p[0] + r0[1][2] * p[1] + r0[2][2] * p[2],
    ];
    let k = fr.axis;
    let kv = dot3(&k, &v);
    let k_kv = [k[0] * kv, k[1] * kv, k[2] * kv];
    Segment::Joint(JointSegment {
        tendon,
        frame,
        joint: fr.joint,
        multiplier: fr.multiplier,
        a,
        v,
        k_x_v: cross(&k, &v),
        k_kv_minus_v: sub(&k_kv, &v),
        k_kv,
    })
}

impl TendonRouting {
    /// Builds a routing of `radii.len()` joints: `radii` are the constant pulley radii R⁰
    /// (n rows of n + 1, m; zero where a tendon has no pulley), `frames` the moving frames in
    /// parent-first order, `sites[k]` tendon k's guide sites from the actuator end (none, or
    /// 2 to [`MAX_SITES`]).
    ///
    /// # Errors
    /// A [`RoutingError`] naming the frame, tendon or site at fault.
    pub fn new<Row: AsRef<[f64]>, Sites: AsRef<[RoutingSite]>>(
        radii: &[Row],
        frames: &[RoutingFrame],
        sites: &[Sites],
    ) -> Result<Self, RoutingError> {
        let n = radii.len();
        let m = n + 1;
        if n == 0
            || n > MAX_JOINTS
            || sites.len() != m
            || radii.iter().any(|r| r.as_ref().len() != m)
        {
            return Err(RoutingError::Shape {
                joints: n,
                tendons: sites.len(),
                max: MAX_JOINTS,
            });
        }
        if frames.len() > MAX_FRAMES {
            return Err(RoutingError::TooManyFrames {
                frames: frames.len(),
                max: MAX_FRAMES,
            });
        }
        let mut r0 = [[0.0; MAX_TENDONS]; MAX_JOINTS];
        for (i, row) in radii.iter().enumerate() {
            for (k, &v) in row.as_ref().iter().enumerate() {
                if !v.is_finite() {
                    return Err(RoutingError::BadRadius {
                        joint: i,
                        tendon: k,
                    });
                }
                r0[i][k] = v;
            }
        }
        let blank = RoutingFrame {
            parent: None,
            rotation: IDENTITY,
            translation: [0.0; 3],
            axis: [0.0, 0.0, 1.0],
            joint: 0,
            multiplier: 0.0,
            offset: 0.0,
        };
        let mut stored = [blank; MAX_FRAMES];
        let mut ancestors = [0u32; MAX_FRAMES];
        for (f, frame) in frames.iter().enumerate() {
            if frame.parent.is_some_and(|p| p >= f) || frame.joint >= n {
                return Err(RoutingError::BadFrame {
                    frame: f,
                    parent: frame.parent,
                    joint: frame.joint,
                });
            }
            let finite = frame.rotation.iter().flatten().all(|x| x.is_finite())
                && frame.translation.iter().all(|x| x.is_finite())
                && frame.multiplier.is_finite()
                && frame.offset.is_finite();
            let len = norm(&frame.axis);
            if !finite || !(len > 1e-9) || !len.is_finite() {
                return Err(RoutingError::BadFrameNumbers { frame: f });
            }
            let mut fr = *frame;
            fr.axis = [
                frame.axis[0] / len,
                frame.axis[1] / len,
                frame.axis[2] / len,
            ];
            stored[f] = fr;
            ancestors[f] = (1u32 << f) | frame.parent.map_or(0, |p| ancestors[p]);
        }
        Self::assemble(n, r0, stored, ancestors, frames.len(), sites)
    }

    /// This routing with other guide sites (`sites[k]`: tendon k's, as for
    /// [`new`](Self::new)): the same frames, bit for bit, and pulley radii. For fitting site
    /// positions; [`new`](Self::new) with [`frames`](Self::frames) would normalise the axes
    /// again, which can move their last bit.
    ///
    /// # Errors
    /// [`RoutingError::Shape`] for a number of tendons other than n + 1, else as for
    /// [`new`](Self::new).
    pub fn with_sites<Sites: AsRef<[RoutingSite]>>(
        &self,
        sites: &[Sites],
    ) -> Result<Self, RoutingError> {
        if sites.len() != self.n + 1 {
            return Err(RoutingError::Shape {
                joints: self.n,
                tendons: sites.len(),
                max: MAX_JOINTS,
            });
        }
        Self::assemble(
            self.n,
            self.radii,
            self.frames,
            self.ancestors,
            self.frame_count,
            sites,
        )
    }

    /// The rest of [`new`](Self::new) from checked frames: checks and classifies the sites,
    /// and takes the reference lengths.
    fn assemble<Sites: AsRef<[RoutingSite]>>(
        n: usize,
        r0: Radii,
        stored: [RoutingFrame; MAX_FRAMES],
        ancestors: [u32; MAX_FRAMES],
        frame_count: usize,
        sites: &[Sites],
    ) -> Result<Self, RoutingError> {
        let m = n + 1;
        let origin = RoutingSite {
            frame: None,
            point: [0.0; 3],
        };
        let mut site_store = [[origin; MAX_SITES]; MAX_TENDONS];
        let mut site_count = [0usize; MAX_TENDONS];
        for (k, list) in sites.iter().enumerate() {
            let list = list.as_ref();
            if list.len() == 1 || list.len() > MAX_SITES {
                return Err(RoutingError::SiteCount {
                    tendon: k,
                    sites: list.len(),
                    max: MAX_SITES,
                });
            }
            for (j, s) in list.iter().enumerate() {
                if s.frame.is_some_and(|f| f >= frame_count)
                    || !s.point.iter().all(|x| x.is_finite())
                {
                    return Err(RoutingError::BadSite { tendon: k, site: j });
                }
                site_store[k][j] = *s;
            }
            site_count[k] = list.len();
        }
        let blank_segment = JointSegment {
            tendon: 0,
            frame: 0,
            joint: 0,
            multiplier: 0.0,
            a: [0.0; 3],
            v: [0.0; 3],
            k_x_v: [0.0; 3],
            k_kv_minus_v: [0.0; 3],
            k_kv: [0.0; 3],
        };
        let mut joint_segments = [blank_segment; MAX_SEGMENTS];
        let mut general_segments = [(0u8, 0u8); MAX_SEGMENTS];
        let (mut joint_count, mut general_count) = (0, 0);
        let mut fixed_length = [0.0; MAX_TENDONS];
        for k in 0..m {
            for j in 0..site_count[k].saturating_sub(1) {
                match classify(&stored, &site_store[k][j], &site_store[k][j + 1], k) {
                    Segment::Fixed(l) => fixed_length[k] += l,
                    Segment::Joint(seg) => {
                        joint_segments[joint_count] = seg;
                        joint_count += 1;
                    }
                    Segment::General => {
                        general_segments[general_count] = (k as u8, j as u8);
                        general_count += 1;
                    }
                }
            }
        }
        let mut routing = Self {
            n,
            radii: r0,
            frames: stored,
            ancestors,
            frame_count,
            sites: site_store,
            site_count,
            joints: SegmentTable::new(&joint_segments[..joint_count]),
            joint_count,
            general_segments,
            general_count,
            fixed_length,
            reference: [0.0; MAX_TENDONS],
        };
        let mut eval = RoutingEval::default();
        routing.evaluate(&[0.0; MAX_JOINTS][..n], &mut eval);
        routing.reference = eval.lengths;
        Ok(routing)
    }

    /// Number of joints n.
    pub fn joints(&self) -> usize {
        self.n
    }

    /// Number of tendons n + 1.
    pub fn tendons(&self) -> usize {
        self.n + 1
    }

    /// The constant pulley radii R⁰ (rows = joints), m.
    pub fn pulley_radii(&self) -> &Radii {
        &self.radii
    }

    /// How many sites tendon `k` has (0 for a pulley-only tendon).
    pub fn site_count(&self, k: usize) -> usize {
        self.site_count[k]
    }

    /// Whether any tendon has guide sites (and so R depends on the posture).
    pub fn has_sites(&self) -> bool {
        self.site_count[..self.n + 1].iter().any(|&c| c > 0)
    }

    /// The moving frames, in parent-first order (axes normalised).
    pub fn frames(&self) -> &[RoutingFrame] {
        &self.frames[..self.frame_count]
    }

    /// Tendon `k`'s guide sites from the actuator end (empty for a pulley-only tendon or a
    /// `k` beyond the last tendon).
    pub fn sites(&self, k: usize) -> &[RoutingSite] {
        if k > self.n {
            return &[];
        }
        &self.sites[k][..self.site_count[k]]
    }

    /// Where tendon `k`'s sites are at posture `q`: `positions[j]` = Rot_f(q) p_j + o_f(q) in
    /// the base frame, m, and `rotations[j]` = Rot_f(q), the rotation of site j's frame (so
    /// `∂positions[j]/∂p_j = rotations[j]`, for fitting site positions). Writes the first
    /// [`site_count`](Self::site_count)`(k)` entries of each, no more than the slices hold.
    /// Never allocates.
    ///
    /// # Panics
    /// If `q` has fewer than n entries.
    pub fn site_poses(
        &self,
        q: &[f64],
        k: usize,
        positions: &mut [[f64; 3]],
        rotations: &mut [[[f64; 3]; 3]],
    ) {
        let mut poses = Poses {
            rot: [IDENTITY; MAX_FRAMES],
            origin: [[0.0; 3]; MAX_FRAMES],
            axis: [[0.0; 3]; MAX_FRAMES],
        };
        self.poses_into(&q[..self.n], &mut poses);
        let sites = self.sites(k);
        for ((s, pos), rot) in sites.iter().zip(positions).zip(rotations) {
            *pos = self.site_position(&poses, s);
            *rot = s.frame.map_or(IDENTITY, |f| poses.rot[f]);
        }
    }

    /// The path lengths l(0) at the zero posture, m (0 without sites).
    pub fn reference_lengths(&self) -> &[f64] {
        &self.reference[..self.n + 1]
    }

    /// Poses of frames 0..frame_count at `q` into `p` (the rest is left as it was).
    #[inline(always)]
    fn poses_into(&self, q: &[f64], p: &mut Poses) {
        for f in 0..self.frame_count {
            let fr = &self.frames[f];
            let (prot, porg) = match fr.parent {
                Some(par) => (p.rot[par], p.origin[par]),
                None => (IDENTITY, [0.0; 3]),
            };
            let joint_rot = mat_mul(&prot, &fr.rotation);
            let t = mat_vec(&prot, &fr.translation);
            p.origin[f] = [porg[0] + t[0], porg[1] + t[1], porg[2] + t[2]];
            p.axis[f] = mat_vec(&joint_rot, &fr.axis);
            let theta = fr.multiplier * q[fr.joint] + fr.offset;
            p.rot[f] = mat_mul(&joint_rot, &axis_angle(&fr.axis, theta));
        }
    }

    fn site_position(&self, poses: &Poses, s: &RoutingSite) -> [f64; 3] {
        match s.frame {
            Some(f) => {
                let v = mat_vec(&poses.rot[f], &s.point);
                let o = poses.origin[f];
                [o[0] + v[0], o[1] + v[1], o[2] + v[2]]
            }
            None => s.point,
        }
    }

    /// R(q) and l(q) at posture `q` (n joint angles, rad) into `out`. Never allocates.
    ///
    /// # Panics
    /// If `q` has fewer than n entries.
    pub fn evaluate(&self, q: &[f64], out: &mut RoutingEval) {
        let n = self.n;
        let m = n + 1;
        let q = &q[..n];
        for i in 0..n {
            out.radii[i] = self.radii[i];
        }
        if !self.has_sites() {
            out.lengths[..m].fill(0.0);
            return;
        }
        // sin θ, cos θ of every frame, once (all frames together, in vector lanes).
        let frames = self.frame_count.min(MAX_FRAMES);
        for f in 0..frames {
            let fr = &self.frames[f];
            out.frame_angle[f] = fr.multiplier * q[fr.joint] + fr.offset;
        }
        crate::trig::sin_cos_lanes(
            &out.frame_angle[..frames],
            &mut out.frame_sin,
            &mut out.frame_cos,
        );
        out.lengths = self.fixed_length;
        let t = &self.joints;
        let count = self.joint_count.min(MAX_SEGMENTS);
        for j in 0..count {
            let f = t.frame[j].min(MAX_FRAMES - 1);
            out.seg_sin[j] = out.frame_sin[f];
            out.seg_cos[j] = out.frame_cos[f];
        }
        // The arithmetic, field by field (no indirection: vectorisable).
        for j in 0..count {
            let (s, c) = (out.seg_sin[j], out.seg_cos[j]);
            let one_c = 1.0 - c;
            let dx = t.v[0][j] * c + t.k_x_v[0][j] * s + t.k_kv[0][j] * one_c - t.a[0][j];
            let dy = t.v[1][j] * c + t.k_x_v[1][j] * s + t.k_kv[1][j] * one_c - t.a[1][j];
            let dz = t.v[2][j] * c + t.k_x_v[2][j] * s + t.k_kv[2][j] * one_c - t.a[2][j];
            let kx = t.k_x_v[0][j] * c + t.k_kv_minus_v[0][j] * s;
            let ky = t.k_x_v[1][j] * c + t.k_kv_minus_v[1][j] * s;
            let kz = t.k_x_v[2][j] * c + t.k_kv_minus_v[2][j] * s;
            let dd = dx * dx + dy * dy + dz * dz;
            let len = crate::tendon_map::sqrt(dd);
            let inv = if dd > 0.0 { 1.0 / len } else { 0.0 };
            out.seg_len[j] = len;
            out.seg_dl[j] = t.multiplier[j] * (dx * kx + dy * ky + dz * kz) * inv;
        }
        for j in 0..count {
            let k = t.tendon[j].min(MAX_TENDONS - 1);
            out.lengths[k] += out.seg_len[j];
            out.radii[t.joint[j].min(MAX_JOINTS - 1)][k] -= out.seg_dl[j];
        }
        if self.general_count > 0 {
            self.poses_into(q, &mut out.poses);
            for &(k, j) in &self.general_segments[..self.general_count] {
                let (k, j) = (k as usize, j as usize);
                out.lengths[k] += self.general_segment(&out.poses, k, j, &mut out.radii);
            }
        }
    }

    /// Segment j of tendon k from the world poses: adds −∂l/∂q to `radii`, returns l.
    fn general_segment(&self, poses: &Poses, k: usize, j: usize, radii: &mut Radii) -> f64 {
        let (from, to) = (&self.sites[k][j], &self.sites[k][j + 1]);
        let prev = self.site_position(poses, from);
        let here = self.site_position(poses, to);
        let prev_anc = from.frame.map_or(0, |f| self.ancestors[f]);
        let anc = to.frame.map_or(0, |f| self.ancestors[f]);
        let d = sub(&here, &prev);
        let len = norm(&d);
        if len > 0.0 {
            let u = [d[0] / len, d[1] / len, d[2] / len];
            // Frames that move `here` but not `prev` lengthen the segment by
            // u · (ω × (here − c)); those that move `prev` only, by −u · (ω × (prev − c)).
            let mut only = anc & !prev_anc;
            while only != 0 {
                let f = only.trailing_zeros() as usize;
                only &= only - 1;
                let arm = sub(&here, &poses.origin[f]);
                let dl = dot3(&u, &cross(&poses.axis[f], &arm));
                radii[self.frames[f].joint][k] -= self.frames[f].multiplier * dl;
            }
            let mut only = prev_anc & !anc;
            while only != 0 {
                let f = only.trailing_zeros() as usize;
                only &= only - 1;
                let arm = sub(&prev, &poses.origin[f]);
                let dl = -dot3(&u, &cross(&poses.axis[f], &arm));
                radii[self.frames[f].joint][k] -= self.frames[f].multiplier * dl;
            }
        }
        len
    }

    /// The length of segment `j` (sites j and j + 1) of tendon `k` at posture `q`, m: for
    /// checks that sites do not coincide. `None` if there is no such segment.
    pub fn segment_length(&self, q: &[f64], k: usize, j: usize) -> Option<f64> {
        if k > self.n || j + 1 >= self.site_count[k] {
            return None;
        }
        let mut eval = RoutingEval::default();
        self.poses_into(&q[..self.n], &mut eval.poses);
        let a = self.site_position(&eval.poses, &self.sites[k][j]);
        let b = self.site_position(&eval.poses, &self.sites[k][j + 1]);
        Some(norm(&sub(&b, &a)))
    }

    /// The excursions e(q) = R⁰ᵀ q − (l(q) − l(0)) (m, pulled in is positive; zero at q = 0):
    /// how far each tendon's actuator end must move for zero stretch. ė = R(q)ᵀ q̇.
    pub fn excursions(&self, eval: &RoutingEval, q: &[f64], out: &mut [f64]) {
        let n = self.n;
        for k in 0..=n {
            let mut e = 0.0;
            for i in 0..n {
                e += self.radii[i][k] * q[i];
            }
            if self.site_count[k] > 0 {
                e -= eval.lengths[k] - self.reference[k];
            }
            out[k] = e;
        }
    }

    /// Updates `map` (a map of this finger) to R(q) in closed form ([`TendonMap::set_radii`]);
    /// `eval` is the caller's scratch and holds R(q) and l(q) afterwards. Never allocates.
    ///
    /// # Errors
    /// The map is not valid at `q` (rank-deficient, not tendon-controllable); it is then left
    /// unchanged.
    pub fn map_at(
        &self,
        q: &[f64],
        eval: &mut RoutingEval,
        map: &mut TendonMap,
    ) -> Result<(), ModelError> {
        self.evaluate(q, eval);
        map.set_radii(&eval.radii)
    }
}

#[cfg(all(test, feature = "std"))]
mod tests {
    use super::*;

    /// A planar 2-joint finger (axes z, links 40 mm apart) with three guided tendons.
    fn planar() -> TendonRouting {
        let frame = |parent, x: f64, joint| RoutingFrame {
            parent,
            rotation: IDENTITY,
            translation: [x, 0.0, 0.0],
            axis: [0.0, 0.0, 1.0],
            joint,
            multiplier: 1.0,
            offset: 0.0,
        };
        let frames = [frame(None, 0.0, 0), frame(Some(0), 0.04, 1)];
        let s = |frame, x: f64, y: f64| RoutingSite {
            frame,
            point: [x, y, 0.0],
        };
        let sites = vec![
            vec![
                s(None, -0.03, 0.008),
                s(Some(0), 0.005, 0.008),
                s(Some(0), 0.035, 0.008),
                s(Some(1), 0.03, 0.002),
            ],
            vec![
                s(None, -0.03, -0.008),
                s(Some(0), 0.005, -0.008),
                s(Some(0), 0.035, -0.008),
                s(Some(1), 0.005, -0.006),
            ],
            vec![s(None, -0.03, 0.0), s(Some(0), 0.01, 0.0)],
        ];
        // Tendon 3 also has a pulley on joint 1 (its sites do not cross joint 1).
        let r0 = [[0.0, 0.0, 0.0], [0.0, 0.0, -0.004]];
        TendonRouting::new(&r0, &frames, &sites).unwrap()
    }

    /// −∂l/∂q by central differences (h = 1e-6 rad) plus the pulley radii, for a 2-joint,
    /// 3-tendon routing at `q`.
    fn numeric_arms(routing: &TendonRouting, q: [f64; 2]) -> [[f64; 3]; 2] {
        let mut eval = RoutingEval::default();
        let mut out = [[0.0; 3]; 2];
        let h = 1e-6;
        for i in 0..2 {
            let (mut qp, mut qm) = (q, q);
            qp[i] += h;
            qm[i] -= h;
            routing.evaluate(&qp, &mut eval);
            let lp = eval.lengths;
            routing.evaluate(&qm, &mut eval);
            let lm = eval.lengths;
            for k in 0..3 {
                out[i][k] = -(lp[k] - lm[k]) / (2.0 * h) + routing.pulley_radii()[i][k];
            }
        }
        out
    }

    #[test]
    fn arms_are_the_negative_gradient_of_the_path_length() {
        let routing = planar();
        let mut eval = RoutingEval::default();
        for q in [[0.0, 0.0], [0.3, -0.4], [-0.6, 0.9], [1.1, 0.2]] {
            routing.evaluate(&q, &mut eval);
            let radii = eval.radii;
            let numeric_arms = numeric_arms(&routing, q);
            for i in 0..2 {
                for k in 0..3 {
                    let numeric = numeric_arms[i][k];
                    assert!(
                        (radii[i][k] - numeric).abs() <= 1e-7 * radii[i][k].abs().max(1e-3),
                        "q {q:?} R[{i}][{k}] = {} vs {numeric}",
                        radii[i][k]
                    );
                }
            }
        }
        // The flexor's arm changes with the posture, and the excursion is zero at q = 0.
        routing.evaluate(&[0.0, 0.0], &mut eval);
        let r_flat = eval.radii[1][0];
        routing.evaluate(&[0.0, 1.0], &mut eval);
        assert!(
            (eval.radii[1][0] - r_flat).abs() > 0.1 * r_flat.abs(),
            "{} vs {r_flat}",
            eval.radii[1][0]
        );
        let mut e = [1.0; 3];
        routing.evaluate(&[0.0, 0.0], &mut eval);
        routing.excursions(&eval, &[0.0, 0.0], &mut e);
        assert!(e.iter().all(|x| x.abs() < 1e-15));
    }

    /// Segments that span two joints (world poses), across a rotated joint frame and a mimic
    /// multiplier, against central differences; and the per-joint fast path against the
    /// general one on the same geometry.
    #[test]
    fn general_and_single_joint_segments_agree_with_central_differences() {
        let rot = |t: f64| {
            let (s, c) = (t.sin(), t.cos());
            [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
        };
        let frames = [
            RoutingFrame {
                parent: None,
                rotation: rot(0.3),
                translation: [0.0, 0.01, 0.0],
                axis: [0.2, 0.1, 1.0],
                joint: 0,
                multiplier: 1.0,
                offset: 0.1,
            },
            RoutingFrame {
                parent: Some(0),
                rotation: rot(-0.2),
                translation: [0.04, 0.0, 0.002],
                axis: [0.0, 0.3, 1.0],
                joint: 1,
                multiplier: 0.8,
                offset: 0.0,
            },
        ];
        let s = |frame, x: f64, y: f64| RoutingSite {
            frame,
            point: [x, y, 0.001],
        };
        let sites = vec![
            // base → frame 1 directly: both joints at once (general).
            vec![s(None, -0.02, 0.006), s(Some(1), 0.01, 0.004)],
            // frame 1 → frame 0 → base (single joints, reversed order).
            vec![
                s(Some(1), 0.02, -0.005),
                s(Some(0), 0.03, -0.006),
                s(None, -0.02, -0.006),
            ],
            vec![
                s(None, -0.02, 0.0),
                s(Some(0), 0.01, 0.001),
                s(Some(0), 0.03, 0.0),
            ],
        ];
        let r0 = [[0.0; 3], [0.0, 0.0, -0.004]];
        let routing = TendonRouting::new(&r0, &frames, &sites).unwrap();
        assert_eq!((routing.joint_count, routing.general_count), (3, 1));
        let mut eval = RoutingEval::default();
        for q in [[0.0, 0.0], [0.4, -0.3], [-0.7, 1.1]] {
            routing.evaluate(&q, &mut eval);
            let radii = eval.radii;
            // Every segment through world poses gives the same lengths and arms.
            let mut general = routing.clone();
            general.joint_count = 0;
            general.general_count = 0;
            general.fixed_length = [0.0; MAX_TENDONS];
            for k in 0..3 {
                for j in 0..routing.site_count[k] - 1 {
                    general.general_segments[general.general_count] = (k as u8, j as u8);
                    general.general_count += 1;
                }
            }
            let mut slow = RoutingEval::default();
            general.evaluate(&q, &mut slow);
            for k in 0..3 {
                assert!((slow.lengths[k] - eval.lengths[k]).abs() < 1e-15);
                for i in 0..2 {
                    assert!((slow.radii[i][k] - radii[i][k]).abs() < 1e-15);
                }
            }
            let numeric_arms = numeric_arms(&routing, q);
            for i in 0..2 {
                for k in 0..3 {
                    let numeric = numeric_arms[i][k];
                    assert!(
                        (radii[i][k] - numeric).abs() <= 1e-9,
                        "q {q:?} R[{i}][{k}] = {} vs {numeric}",
                        radii[i][k]
                    );
                }
            }
        }
    }

    /// `with_sites` keeps the frames and radii: the same sites give the same routing, moved
    /// ones the routing `new` builds from them, and the accessors return what was given.
    #[test]
    fn with_sites_rebuilds_only_the_sites() {
        let routing = planar();
        let sites: Vec<Vec<RoutingSite>> = (0..3).map(|k| routing.sites(k).to_vec()).collect();
        assert_eq!(routing.with_sites(&sites).unwrap(), routing);
        let mut moved = sites.clone();
        moved[0][3].point[1] += 0.001;
        let rebuilt = routing.with_sites(&moved).unwrap();
        let r0 = [[0.0, 0.0, 0.0], [0.0, 0.0, -0.004]];
        assert_eq!(
            rebuilt,
            TendonRouting::new(&r0, routing.frames(), &moved).unwrap()
        );
        assert_ne!(rebuilt.reference_lengths(), routing.reference_lengths());
        assert_eq!(routing.frames().len(), 2);
        assert!(routing.sites(3).is_empty());
        assert!(matches!(
            routing.with_sites(&sites[..2]),
            Err(RoutingError::Shape { tendons: 2, .. })
        ));
        // site_poses: the world position of a site in frame 1 at q, and its frame's rotation.
        let (mut pos, mut rot) = ([[0.0; 3]; 4], [[[0.0; 3]; 3]; 4]);
        routing.site_poses(&[0.0, 0.5], 0, &mut pos, &mut rot);
        let (s, c) = 0.5f64.sin_cos();
        let p = sites[0][3].point;
        let expect = [0.04 + c * p[0] - s * p[1], s * p[0] + c * p[1], 0.0];
        for a in 0..3 {
            assert!((pos[3][a] - expect[a]).abs() < 1e-15, "{pos:?}");
        }
        assert!((rot[3][0][1] + s).abs() < 1e-15);
        assert_eq!(pos[0], sites[0][0].point);
    }

    /// The closed form against the SVD for every size, on maps around a positive null vector.
    #[test]
    fn the_closed_form_equals_the_svd_for_every_size() {
        for n in 1..=MAX_JOINTS {
            let m = n + 1;
            let null: Vec<f64> = (0..m).map(|k| 0.6 + 0.1 * (k % 3) as f64).collect();
            let nn: f64 = null.iter().map(|x| x * x).sum();
            let mut state = 0x5EED_u64 + n as u64;
            let mut next = move || {
                state = state
                    .wrapping_mul(6_364_136_223_846_793_005)
                    .wrapping_add(1_442_695_040_888_963_407);
                ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.02
            };
            let rows: Vec<Vec<f64>> = (0..n)
                .map(|_| {
                    let mut row: Vec<f64> = (0..m).map(|_| next()).collect();
                    let d: f64 = row.iter().zip(&null).map(|(r, v)| r * v).sum::<f64>() / nn;
                    row.iter_mut().zip(&null).for_each(|(r, v)| *r -= d * v);
                    row
                })
                .collect();
            let svd = TendonMap::new(&rows, None).unwrap();
            let mut radii = [[0.0; MAX_TENDONS]; MAX_JOINTS];
            for i in 0..n {
                radii[i][..m].copy_from_slice(&rows[i]);
            }
            let closed = TendonMap::from_radii(n, &radii, None).unwrap();
            for k in 0..m {
                assert!((svd.a()[k] - closed.a()[k]).abs() < 1e-12, "n = {n}");
                for j in 0..n {
                    let (x, y) = (svd.a_row(k)[j], closed.a_row(k)[j]);
                    assert!(
                        (x - y).abs() <= 1e-9 * x.abs().max(1.0),
                        "n = {n}: {x} vs {y}"
                    );
                }
            }
        }
    }

    #[test]
    fn the_closed_form_map_equals_the_svd_map() {
        let routing = planar();
        let mut eval = RoutingEval::default();
        routing.evaluate(&[0.2, 0.5], &mut eval);
        let rows: Vec<Vec<f64>> = (0..2).map(|i| eval.radii[i][..3].to_vec()).collect();
        let svd = TendonMap::new(&rows, None).unwrap();
        let mut closed = TendonMap::from_radii(2, &eval.radii, None).unwrap();
        for k in 0..3 {
            assert!((svd.a()[k] - closed.a()[k]).abs() < 1e-12);
            assert!((svd.internal_row()[k] - closed.internal_row()[k]).abs() < 1e-12);
            for j in 0..2 {
                assert!(
                    (svd.a_row(k)[j] - closed.a_row(k)[j]).abs()
                        < 1e-9 * svd.a_row(k)[j].abs().max(1.0)
                );
            }
        }
        assert!(closed.inverse_residual() < 1e-10);
        // A given W is kept through an update; a bad R leaves the map unchanged.
        let w = [1.0, 2.0, 1.5];
        let mut given = TendonMap::from_radii(2, &eval.radii, Some(&w)).unwrap();
        routing.evaluate(&[-0.3, 0.1], &mut eval);
        given.set_radii(&eval.radii).unwrap();
        assert_eq!(given.internal_row(), w);
        assert!(given.inverse_residual() < 1e-10);
        let before = closed.clone();
        let mut singular = eval.radii;
        singular[1] = singular[0];
        assert!(matches!(
            closed.set_radii(&singular),
            Err(ModelError::NearlySingular { .. })
        ));
        assert_eq!(closed, before);
    }
}
