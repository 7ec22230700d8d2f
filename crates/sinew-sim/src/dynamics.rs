//! Rigid-body dynamics of a finger chain: forward kinematics, the joint-space mass matrix
//! M(q) by the composite-rigid-body algorithm (CRBA) and the bias forces h(q, q̇) = C(q, q̇) q̇ +
//! g(q) by the recursive Newton–Euler algorithm (RNEA), so that M q̈ + h = τ.
//!
//! Both run over all moving bodies (actuated and mimic joints) in the base frame and project
//! to the actuated joints with the constant coupling G (q_full = G q + o): M = Gᵀ M_full G,
//! h = Gᵀ h_full. Storage is inline ([`MAX_BODIES`] bodies, [`MAX_ACTUATED`] joints); nothing
//! here allocates.

use nalgebra::{Matrix3, Scalar, Vector3};

use crate::SimError;
use crate::chain::{FingerChain, MAX_ACTUATED, MAX_BODIES};
use crate::lanes::{F64x2, Lane};

/// An n × n joint-space matrix, inline (only the leading n × n block is used).
pub type JointMatrix = [[f64; MAX_ACTUATED]; MAX_ACTUATED];
/// A joint-space vector, inline (only the first n entries are used).
pub type JointVector = [f64; MAX_ACTUATED];

/// The constants of one body that the dynamics reads per step, in the dynamics' scalar `T`
/// (`f64`, or one finger per lane of [`F64x2`]), and the body's *shape*: the flags that pick
/// the code path, which the lanes of an [`F64x2`] share.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct BodyLanes<T: Scalar> {
    /// Shape: the origin rotation is the identity (rpy = 0): skip the product.
    origin_identity: bool,
    /// Shape: the axis is ±e_a: `Some(a)`, so the joint rotation is a planar rotation.
    principal_axis: Option<usize>,
    /// Shape: the inertia tensor is diagonal in the body frame (the usual URDF case).
    inertia_is_diagonal: bool,
    /// Shape: the actuated joint that drives the body (column of G).
    master: usize,
    /// The sign of the principal axis (±1).
    sign: T,
    origin_rot: Matrix3<T>,
    origin_xyz: Vector3<T>,
    /// Axis in the joint frame, its cross-product matrix K and K² (Rodrigues).
    axis: Vector3<T>,
    k: Matrix3<T>,
    k2: Matrix3<T>,
    /// The principal moments (with a diagonal inertia).
    diag: [T; 3],
    /// The inertia tensor about the centre of mass, body axes.
    inertia: Matrix3<T>,
    mass: T,
    /// Centre of mass, body frame.
    com: Vector3<T>,
    /// G\[body\]\[master\] and the mimic offset o (q_full = G q + o).
    g: T,
    offset: T,
}

impl<T: Lane> BodyLanes<T> {
    fn empty() -> Self {
        Self {
            origin_identity: true,
            principal_axis: None,
            inertia_is_diagonal: true,
            master: 0,
            sign: T::one(),
            origin_rot: Matrix3::identity(),
            origin_xyz: Vector3::zeros(),
            axis: Vector3::zeros(),
            k: Matrix3::zeros(),
            k2: Matrix3::zeros(),
            diag: [T::zero(); 3],
            inertia: Matrix3::zeros(),
            mass: T::zero(),
            com: Vector3::zeros(),
            g: T::zero(),
            offset: T::zero(),
        }
    }

    /// The flags that pick the code path.
    fn shape(&self) -> (bool, Option<usize>, bool, usize) {
        (
            self.origin_identity,
            self.principal_axis,
            self.inertia_is_diagonal,
            self.master,
        )
    }
}

/// The per-step constants of a whole chain ([`BodyLanes`] per body): built once with the
/// chain (`f64`), or for two chains of the same shape, one per lane ([`ChainLanes::pair`]).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ChainLanes<T: Scalar> {
    nb: usize,
    n: usize,
    bodies: [BodyLanes<T>; MAX_BODIES],
}

impl<T: Lane> ChainLanes<T> {
    /// Moving bodies.
    #[inline]
    pub(crate) fn bodies(&self) -> usize {
        self.nb
    }

    /// Actuated joints.
    #[inline]
    pub(crate) fn joints(&self) -> usize {
        self.n
    }

    /// No bodies (a placeholder).
    pub(crate) fn empty() -> Self {
        Self {
            nb: 0,
            n: 0,
            bodies: [BodyLanes::empty(); MAX_BODIES],
        }
    }
}

impl ChainLanes<f64> {
    /// The constants of `chain`.
    pub(crate) fn of(chain: &FingerChain) -> Self {
        let mut out = Self::empty();
        out.nb = chain.bodies().min(MAX_BODIES);
        out.n = chain.joints();
        for (i, b) in chain.body_specs().iter().enumerate().take(MAX_BODIES) {
            let f = chain.fast(i);
            let (master, g) = chain.master_of(i);
            out.bodies[i] = BodyLanes {
                origin_identity: f.origin_identity,
                principal_axis: f.principal_axis.map(|(a, _)| a),
                inertia_is_diagonal: f.inertia_diag.is_some(),
                master,
                sign: f.principal_axis.map_or(1.0, |(_, s)| s),
                origin_rot: f.origin_rot,
                origin_xyz: f.origin_xyz,
                axis: f.axis,
                k: f.k,
                k2: f.k2,
                diag: f.inertia_diag.unwrap_or([0.0; 3]),
                inertia: b.inertia,
                mass: b.mass,
                com: b.com,
                g,
                offset: chain.offset(i),
            };
        }
        out
    }
}

impl ChainLanes<F64x2> {
    /// Chain `a` in the first lane and `b` in the second, if the two have the same shape
    /// (bodies, joints, and per body the same code path and master joint); `None` otherwise.
    pub(crate) fn pair(a: &ChainLanes<f64>, b: &ChainLanes<f64>) -> Option<Self> {
        if a.nb != b.nb || a.n != b.n {
            return None;
        }
        let mut out = Self::empty();
        out.nb = a.nb;
        out.n = a.n;
        for i in 0..a.nb {
            let (x, y) = (&a.bodies[i], &b.bodies[i]);
            if x.shape() != y.shape() {
                return None;
            }
            let m = |p: &Matrix3<f64>, q: &Matrix3<f64>| p.zip_map(q, F64x2::new);
            let v = |p: &Vector3<f64>, q: &Vector3<f64>| p.zip_map(q, F64x2::new);
            out.bodies[i] = BodyLanes {
                origin_identity: x.origin_identity,
                principal_axis: x.principal_axis,
                inertia_is_diagonal: x.inertia_is_diagonal,
                master: x.master,
                sign: F64x2::new(x.sign, y.sign),
                origin_rot: m(&x.origin_rot, &y.origin_rot),
                origin_xyz: v(&x.origin_xyz, &y.origin_xyz),
                axis: v(&x.axis, &y.axis),
                k: m(&x.k, &y.k),
                k2: m(&x.k2, &y.k2),
                diag: [0, 1, 2].map(|d| F64x2::new(x.diag[d], y.diag[d])),
                inertia: m(&x.inertia, &y.inertia),
                mass: F64x2::new(x.mass, y.mass),
                com: v(&x.com, &y.com),
                g: F64x2::new(x.g, y.g),
                offset: F64x2::new(x.offset, y.offset),
            };
        }
        Some(out)
    }
}

/// Kinematic state of every body for one (q, q̇), in the base frame, and the scratch of the
/// dynamics algorithms, in the scalar `T` (one finger per lane for [`F64x2`]).
#[derive(Debug, Clone)]
pub(crate) struct Frames<T: Scalar> {
    nb: usize,
    q_full: [T; MAX_BODIES],
    qd_full: [T; MAX_BODIES],
    /// Orientation of each body frame (kept by the one-finger frames only, `T = f64`).
    rot: [Matrix3<T>; MAX_BODIES],
    /// Joint point (body frame origin).
    pos: [Vector3<T>; MAX_BODIES],
    /// Joint axis, unit.
    axis: [Vector3<T>; MAX_BODIES],
    /// Centre of mass.
    com: [Vector3<T>; MAX_BODIES],
    /// Moment of the joint axis about the base origin, z × p (the CRBA's inner products).
    axis_moment: [Vector3<T>; MAX_BODIES],
    /// RNEA scratch: force of each body and its moment about the base origin.
    wrench_force: [Vector3<T>; MAX_BODIES],
    wrench_moment: [Vector3<T>; MAX_BODIES],
    /// Inertia about the centre of mass, base axes (symmetric: six entries).
    inertia: [Sym3<T>; MAX_BODIES],
}

/// Kinematic state of every body for one (q, q̇), in the base frame, and the scratch of the
/// dynamics algorithms. Create once with [`Kinematics::new`], refresh with
/// [`Kinematics::update`] (no allocation).
#[derive(Debug, Clone)]
pub struct Kinematics(Frames<f64>);

/// A symmetric 3 × 3 matrix (an inertia tensor) by its six distinct entries.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Sym3<T> {
    xx: T,
    yy: T,
    zz: T,
    xy: T,
    xz: T,
    yz: T,
}

impl<T: Lane> Sym3<T> {
    fn zero() -> Self {
        Self::from_entries(|_, _| T::zero())
    }

    /// R diag(d) Rᵀ = Σ_k d_k r_k r_kᵀ (r_k the columns of R): 27 products instead of 54.
    #[inline]
    fn rotated_diagonal(r: &Matrix3<T>, d: &[T; 3]) -> Self {
        let (c0, c1, c2) = (r.column(0), r.column(1), r.column(2));
        let (s0, s1, s2) = (c0 * d[0], c1 * d[1], c2 * d[2]);
        Self::from_entries(|a, b| s0[a] * c0[b] + s1[a] * c1[b] + s2[a] * c2[b])
    }

    /// R I Rᵀ for a general symmetric `i` (only the upper triangle of the product is formed).
    #[inline]
    fn rotated(r: &Matrix3<T>, i: &Matrix3<T>) -> Self {
        let t = r * i;
        Self::from_entries(|a, b| t.row(a).dot(&r.row(b)))
    }

    /// The symmetric matrix whose upper-triangle entry (a, b) is `e(a, b)`.
    #[inline(always)]
    fn from_entries(e: impl Fn(usize, usize) -> T) -> Self {
        Self {
            xx: e(0, 0),
            yy: e(1, 1),
            zz: e(2, 2),
            xy: e(0, 1),
            xz: e(0, 2),
            yz: e(1, 2),
        }
    }

    /// `self + m (|c|² E − c cᵀ)`: the parallel-axis shift of mass `m` at `c`.
    #[inline]
    fn shifted(&self, m: T, c: &Vector3<T>) -> Self {
        // |c|² as nalgebra's norm_squared forms it for a 3-vector.
        let n2 = c.dot(c);
        Self {
            xx: self.xx + m * (n2 - c.x * c.x),
            yy: self.yy + m * (n2 - c.y * c.y),
            zz: self.zz + m * (n2 - c.z * c.z),
            xy: self.xy - m * (c.x * c.y),
            xz: self.xz - m * (c.x * c.z),
            yz: self.yz - m * (c.y * c.z),
        }
    }

    #[inline]
    fn add(&self, o: &Self) -> Self {
        Self {
            xx: self.xx + o.xx,
            yy: self.yy + o.yy,
            zz: self.zz + o.zz,
            xy: self.xy + o.xy,
            xz: self.xz + o.xz,
            yz: self.yz + o.yz,
        }
    }

    #[inline]
    fn mul(&self, v: &Vector3<T>) -> Vector3<T> {
        Vector3::new(
            self.xx * v.x + self.xy * v.y + self.xz * v.z,
            self.xy * v.x + self.yy * v.y + self.yz * v.z,
            self.xz * v.x + self.yz * v.y + self.zz * v.z,
        )
    }
}

impl Default for Kinematics {
    fn default() -> Self {
        Self::new()
    }
}

impl Kinematics {
    /// Zeroed workspace.
    pub fn new() -> Self {
        Self(Frames::new())
    }

    /// Forward kinematics for actuated positions `q` and velocities `qd` (n entries each).
    pub fn update(&mut self, chain: &FingerChain, q: &[f64], qd: &[f64]) {
        self.0.update(chain.lanes(), q, qd);
    }

    /// Joint angles of all bodies, q_full = G q + o.
    pub fn q_full(&self) -> &[f64] {
        &self.0.q_full[..self.0.nb]
    }

    /// Joint angles of all bodies, to be written by the paired dynamics of a hand.
    pub(crate) fn q_full_mut(&mut self) -> &mut [f64; MAX_BODIES] {
        &mut self.0.q_full
    }

    /// Sets the number of bodies [`q_full`](Self::q_full) covers (paired dynamics).
    pub(crate) fn set_bodies(&mut self, nb: usize) {
        self.0.nb = nb.min(MAX_BODIES);
    }

    /// Orientation of body `i` in the base frame.
    pub fn rotation(&self, i: usize) -> &Matrix3<f64> {
        &self.0.rot[i]
    }

    /// Joint point (frame origin) of body `i` in the base frame, m.
    pub fn position(&self, i: usize) -> &Vector3<f64> {
        &self.0.pos[i]
    }

    /// Centre of mass of body `i` in the base frame, m.
    pub fn com(&self, i: usize) -> &Vector3<f64> {
        &self.0.com[i]
    }

    /// The joint-space mass matrix M(q) = Gᵀ M_full G (CRBA), leading n × n block of `m`.
    pub fn mass_matrix(&self, chain: &FingerChain, m: &mut JointMatrix) {
        self.0.mass_matrix(chain.lanes(), m);
    }

    /// The bias forces h(q, q̇) = C q̇ + g(q) (RNEA with q̈ = 0), projected: h = Gᵀ h_full.
    /// `gravity` is the gravity acceleration in the base frame, m/s².
    pub fn bias(&mut self, chain: &FingerChain, gravity: &Vector3<f64>, h: &mut JointVector) {
        self.0.bias(chain.lanes(), gravity, h);
    }

    /// Kinetic energy Σ ½ m |v_c|² + ½ ωᵀ I ω, J (from the body velocities, independent of M).
    pub fn kinetic_energy(&self, chain: &FingerChain) -> f64 {
        let k = &self.0;
        let mut w_prev = Vector3::zeros();
        let mut v_prev = Vector3::zeros();
        let mut p_prev = Vector3::zeros();
        let mut e = 0.0;
        for i in 0..k.nb {
            let b = &chain.body_specs()[i];
            let p = k.pos[i];
            let v_p = v_prev + w_prev.cross(&(p - p_prev));
            let w = w_prev + k.axis[i] * k.qd_full[i];
            let v_c = v_p + w.cross(&(k.com[i] - p));
            e += 0.5 * b.mass * v_c.norm_squared() + 0.5 * w.dot(&k.inertia[i].mul(&w));
            w_prev = w;
            v_prev = v_p;
            p_prev = p;
        }
        e
    }

    /// Gravitational potential energy −Σ m g·c, J (zero at the base origin).
    pub fn potential_energy(&self, chain: &FingerChain, gravity: &Vector3<f64>) -> f64 {
        (0..self.0.nb)
            .map(|i| -chain.body_specs()[i].mass * gravity.dot(&self.0.com[i]))
            .sum()
    }
}

impl<T: Lane> Frames<T> {
    /// Zeroed workspace.
    pub(crate) fn new() -> Self {
        Self {
            nb: 0,
            q_full: [T::zero(); MAX_BODIES],
            qd_full: [T::zero(); MAX_BODIES],
            rot: [Matrix3::identity(); MAX_BODIES],
            pos: [Vector3::zeros(); MAX_BODIES],
            axis: [Vector3::zeros(); MAX_BODIES],
            com: [Vector3::zeros(); MAX_BODIES],
            axis_moment: [Vector3::zeros(); MAX_BODIES],
            wrench_force: [Vector3::zeros(); MAX_BODIES],
            wrench_moment: [Vector3::zeros(); MAX_BODIES],
            inertia: [Sym3::zero(); MAX_BODIES],
        }
    }

    /// Joint angles of all bodies, q_full = G q + o (all [`MAX_BODIES`] entries; the first
    /// `nb` are used).
    pub(crate) fn q_full_lanes(&self) -> &[T; MAX_BODIES] {
        &self.q_full
    }

    /// Forward kinematics for actuated positions `q` and velocities `qd` (n entries each).
    pub(crate) fn update(&mut self, chain: &ChainLanes<T>, q: &[T], qd: &[T]) {
        let nb = chain.nb.min(MAX_BODIES);
        self.nb = nb;
        // q_full = G q + o, q̇_full = G q̇ (+ 0, as the scalar code always added).
        for (j, b) in chain.bodies.iter().enumerate().take(nb) {
            let qm = q.get(b.master).copied().unwrap_or(T::zero());
            let qdm = qd.get(b.master).copied().unwrap_or(T::zero());
            self.q_full[j] = b.g * qm + b.offset;
            self.qd_full[j] = b.g * qdm + T::zero();
        }
        let mut r_prev = Matrix3::identity();
        let mut p_prev = Vector3::zeros();
        let mut last_angle = T::nan();
        let mut last_sc = (T::zero(), T::one());
        for (i, f) in chain.bodies.iter().enumerate().take(nb) {
            let r_joint = if f.origin_identity {
                r_prev
            } else {
                r_prev * f.origin_rot
            };
            let p = p_prev + r_prev * f.origin_xyz;
            // A 1:1 mimic joint repeats its master's angle: reuse the sine and cosine.
            let angle = self.q_full[i];
            let (s, c) = angle.sin_cos_reusing(last_angle, last_sc);
            last_angle = angle;
            last_sc = (s, c);
            let (r, z) = match f.principal_axis {
                // Rotation about ±e_a: only the two other columns of the frame turn.
                Some(a) => planar_rotation(&r_joint, a, f.sign * s, c, f.sign),
                None => {
                    // Rodrigues: Rot(k, q) = I + sin q K + (1 − cos q) K².
                    let rot_q = Matrix3::identity() + f.k * s + f.k2 * (T::one() - c);
                    (r_joint * rot_q, r_joint * f.axis)
                }
            };
            // Only the one-finger frames keep their rotations (`Kinematics::rotation`);
            // nothing reads a pair's.
            if T::LANES == 1 {
                self.rot[i] = r;
            }
            self.pos[i] = p;
            self.axis[i] = z;
            self.axis_moment[i] = z.cross(&p);
            self.com[i] = p + r * f.com;
            self.inertia[i] = if f.inertia_is_diagonal {
                Sym3::rotated_diagonal(&r, &f.diag)
            } else {
                Sym3::rotated(&r, &f.inertia)
            };
            r_prev = r;
            p_prev = p;
        }
    }

    /// The joint-space mass matrix M(q) = Gᵀ M_full G (CRBA), leading n × n block of `m`.
    pub(crate) fn mass_matrix(
        &self,
        chain: &ChainLanes<T>,
        m: &mut [[T; MAX_ACTUATED]; MAX_ACTUATED],
    ) {
        let nb = self.nb.min(MAX_BODIES);
        zero_rows(m, chain.n);
        let mut comp = Composite::new();
        for i in (0..nb).rev() {
            self.crba_body(chain, i, &mut comp, m);
        }
    }

    /// The bias forces h(q, q̇) = C q̇ + g(q) (RNEA with q̈ = 0), projected: h = Gᵀ h_full.
    /// `gravity` is the gravity acceleration in the base frame, m/s².
    pub(crate) fn bias(
        &mut self,
        chain: &ChainLanes<T>,
        gravity: &Vector3<T>,
        h: &mut [T; MAX_ACTUATED],
    ) {
        let nb = self.nb.min(MAX_BODIES);
        self.rnea_forward(chain, gravity);
        let mut tau = [T::zero(); MAX_BODIES];
        let mut sums = (Vector3::zeros(), Vector3::zeros());
        for i in (0..nb).rev() {
            tau[i] = self.rnea_body(i, &mut sums);
        }
        self.project(chain, &tau, h);
    }

    /// One body of the CRBA, from the tip: adds body `i` to the composite `comp` (bodies
    /// i..nb) and its column of M_full, projected with G, to `m`.
    #[inline(always)]
    fn crba_body(
        &self,
        chain: &ChainLanes<T>,
        i: usize,
        comp: &mut Composite<T>,
        m: &mut [[T; MAX_ACTUATED]; MAX_ACTUATED],
    ) {
        // Composite bodies i..nb: mass, first moment, inertia about the base origin.
        let b = &chain.bodies[i];
        let c = self.com[i];
        comp.mass += b.mass;
        comp.first += c * b.mass;
        comp.inertia = comp.inertia.add(&self.inertia[i].shifted(b.mass, &c));
        let (mc, first) = (comp.mass, comp.first);
        // Spatial force of the composite moving with unit rate about joint i, in the base
        // origin: f = m_c z × (c_c − p) = z × first − m_c (z × p) and the moment
        // I_c z + c_c × f = I_O z − first × (z × p) (parallel-axis theorem; no division).
        let zi = self.axis[i];
        let zp = self.axis_moment[i];
        let force = zi.cross(&first) - zp * mc;
        let u = comp.inertia.mul(&zi) - first.cross(&zp);
        // About p_j the moment is u − p_j × f, so z_j·(u − p_j × f) = z_j·u − (z_j × p_j)·f.
        let (mi, gi) = (b.master, b.g);
        for j in 0..=i {
            // M_full[j][i] = M_full[i][j]; project with G (one entry per row).
            let v = self.axis[j].dot(&u) - self.axis_moment[j].dot(&force);
            let (mj, gj) = (chain.bodies[j].master, chain.bodies[j].g);
            let w = gi * gj * v;
            m[mj][mi] += w;
            if j != i {
                m[mi][mj] += w;
            }
        }
    }

    /// The RNEA's outward pass with q̈_full = 0: each body's wrench about the base origin.
    fn rnea_forward(&mut self, chain: &ChainLanes<T>, gravity: &Vector3<T>) {
        let nb = self.nb.min(MAX_BODIES);
        if nb == 0 {
            return;
        }
        // Body 0 moves off the fixed base, whose ω and α vanish: its joint point accelerates
        // with −g, ω = z q̇ and α = 0 (the general step's zero terms left out).
        let mut w_prev = self.axis[0] * self.qd_full[0];
        let mut al_prev = Vector3::zeros();
        let mut a_prev = -gravity;
        let mut p_prev = self.pos[0];
        self.rnea_wrench(chain, 0, &w_prev, &al_prev, &a_prev);
        for i in 1..nb {
            let p = self.pos[i];
            let d = p - p_prev;
            let a_p = a_prev + al_prev.cross(&d) + w_prev.cross(&w_prev.cross(&d));
            let wz = self.axis[i] * self.qd_full[i];
            let w = w_prev + wz;
            let al = al_prev + w_prev.cross(&wz);
            self.rnea_wrench(chain, i, &w, &al, &a_p);
            w_prev = w;
            al_prev = al;
            a_prev = a_p;
            p_prev = p;
        }
    }

    /// The wrench of body `i` about the base origin, from its angular velocity `w`, angular
    /// acceleration `al` and its joint point's acceleration `a_p` (the outward pass).
    #[inline(always)]
    fn rnea_wrench(
        &mut self,
        chain: &ChainLanes<T>,
        i: usize,
        w: &Vector3<T>,
        al: &Vector3<T>,
        a_p: &Vector3<T>,
    ) {
        let b = &chain.bodies[i];
        let c = self.com[i];
        let rc = c - self.pos[i];
        let a_c = a_p + al.cross(&rc) + w.cross(&w.cross(&rc));
        let force = a_c * b.mass;
        let moment = self.inertia[i].mul(al) + w.cross(&self.inertia[i].mul(w));
        self.wrench_force[i] = force;
        self.wrench_moment[i] = moment + c.cross(&force);
    }

    /// One body of the RNEA's inward pass, from the tip: `sums` becomes the wrench (F, N) of
    /// bodies i..nb about the base origin; about p_i the moment is N − p_i × F, so the joint
    /// torque is τ_i = z_i·(N − p_i × F) = z_i·N − (z_i × p_i)·F.
    #[inline(always)]
    fn rnea_body(&self, i: usize, sums: &mut (Vector3<T>, Vector3<T>)) -> T {
        sums.0 += self.wrench_force[i];
        sums.1 += self.wrench_moment[i];
        self.axis[i].dot(&sums.1) - self.axis_moment[i].dot(&sums.0)
    }

    /// h = Gᵀ τ_full.
    #[inline]
    fn project(&self, chain: &ChainLanes<T>, tau: &[T; MAX_BODIES], h: &mut [T; MAX_ACTUATED]) {
        *h = [T::zero(); MAX_ACTUATED];
        for (j, b) in chain.bodies.iter().enumerate().take(self.nb) {
            h[b.master] += b.g * tau[j];
        }
    }
}

/// The CRBA's composite of bodies i..nb: mass, first moment, inertia about the base origin.
struct Composite<T> {
    mass: T,
    first: Vector3<T>,
    inertia: Sym3<T>,
}

impl<T: Lane> Composite<T> {
    fn new() -> Self {
        Self {
            mass: T::zero(),
            first: Vector3::zeros(),
            inertia: Sym3::zero(),
        }
    }
}

/// Zeroes the first `n` rows of `m`, whole rows of constant size (stores, not a memset call
/// per row).
#[inline]
fn zero_rows<T: Lane>(m: &mut [[T; MAX_ACTUATED]; MAX_ACTUATED], n: usize) {
    for row in m.iter_mut().take(n) {
        *row = [T::zero(); MAX_ACTUATED];
    }
}

/// Frame `r` turned about its own column `a` (signed by `sign`) by the angle with sine
/// `s` (already signed) and cosine `c`: columns u = a + 1, v = a + 2 (mod 3) become
/// c·u + s·v and c·v − s·u; also returns the signed axis. Constant column indices keep the
/// matrix in registers.
#[inline]
fn planar_rotation<T: Lane>(
    r: &Matrix3<T>,
    a: usize,
    s: T,
    c: T,
    sign: T,
) -> (Matrix3<T>, Vector3<T>) {
    let c0 = r.column(0).into_owned();
    let c1 = r.column(1).into_owned();
    let c2 = r.column(2).into_owned();
    match a {
        0 => (
            Matrix3::from_columns(&[c0, c1 * c + c2 * s, c2 * c - c1 * s]),
            c0 * sign,
        ),
        1 => (
            Matrix3::from_columns(&[c0 * c - c2 * s, c1, c2 * c + c0 * s]),
            c1 * sign,
        ),
        _ => (
            Matrix3::from_columns(&[c0 * c + c1 * s, c1 * c - c0 * s, c2]),
            c2 * sign,
        ),
    }
}

/// Solves A x = b in place for the leading n × n block of a symmetric positive-definite `a`
/// (square-root-free Cholesky, A = L D Lᵀ with unit lower-triangular L: L overwrites the
/// strict lower triangle, D the diagonal; `b` becomes x). A pivot D_j ≤ 0 (the Cholesky
/// pivot L_jj²) is [`SimError::SingularMass`]. No allocation.
pub fn cholesky_solve(a: &mut JointMatrix, n: usize, b: &mut JointVector) -> Result<(), SimError> {
    pivot_result(ldlt_solve_n(a, n, b)[0])
}

/// [`cholesky_solve`] for two systems at once, one per lane of [`F64x2`] (the same
/// arithmetic per lane: each lane's solution has the bits of the scalar solve); per lane, the
/// first failed pivot ([`pivot_result`] makes it the error). A lane whose pivot fails does not
/// disturb the other.
#[inline]
pub(crate) fn cholesky_solve_lanes(
    a: &mut [[F64x2; MAX_ACTUATED]; MAX_ACTUATED],
    n: usize,
    b: &mut [F64x2; MAX_ACTUATED],
) -> PivotFailures {
    ldlt_solve_n(a, n, b)
}

/// Per lane, the first pivot D_j ≤ 0 of an L D Lᵀ factorisation and its value (`None`: the
/// lane's matrix is positive definite); only the first [`Lane::LANES`] entries are used.
pub(crate) type PivotFailures = [Option<(usize, f64)>; 2];

/// A lane's failed pivot as [`SimError::SingularMass`].
#[inline]
pub(crate) fn pivot_result(failed: Option<(usize, f64)>) -> Result<(), SimError> {
    match failed {
        None => Ok(()),
        Some((pivot, value)) => Err(SimError::SingularMass { pivot, value }),
    }
}

/// The L D Lᵀ solve of [`cholesky_solve`], generic over the scalar (`f64`, or two systems in
/// the lanes of [`F64x2`]).
#[inline]
fn ldlt_solve_n<T: Lane>(
    a: &mut [[T; MAX_ACTUATED]; MAX_ACTUATED],
    n: usize,
    b: &mut [T; MAX_ACTUATED],
) -> PivotFailures {
    // One fully unrolled body per size: the loops below have constant bounds.
    match n {
        0 => [None; 2],
        1 => ldlt_solve::<T, 1>(a, b),
        2 => ldlt_solve::<T, 2>(a, b),
        3 => ldlt_solve::<T, 3>(a, b),
        4 => ldlt_solve::<T, 4>(a, b),
        5 => ldlt_solve::<T, 5>(a, b),
        6 => ldlt_solve::<T, 6>(a, b),
        7 => ldlt_solve::<T, 7>(a, b),
        _ => ldlt_solve::<T, MAX_ACTUATED>(a, b),
    }
}

/// Records, for each lane of `d` (column `j`'s pivot) that is not positive and has no failure
/// yet, the column and the value.
#[cold]
#[inline(never)]
fn record_pivot_failures<T: Lane>(failed: &mut PivotFailures, j: usize, d: T) {
    for (lane, f) in failed.iter_mut().enumerate().take(T::LANES) {
        let v = d.lane(lane);
        if !(v > 0.0) && f.is_none() {
            *f = Some((j, v));
        }
    }
}

/// [`ldlt_solve_n`] for the leading `N` × `N` block. A failed pivot is recorded for its lane
/// and the factorisation goes on (that lane's result is then unused; no panic, whatever the
/// values).
#[inline]
fn ldlt_solve<T: Lane, const N: usize>(
    a: &mut [[T; MAX_ACTUATED]; MAX_ACTUATED],
    b: &mut [T; MAX_ACTUATED],
) -> PivotFailures {
    let mut failed: PivotFailures = [None; 2];
    // Reciprocal pivots: one division per column.
    let mut inv = [T::zero(); N];
    // Row j of L times D, for the updates of the rows below.
    let mut ld = [T::zero(); N];
    for j in 0..N {
        let mut d = a[j][j];
        for k in 0..j {
            ld[k] = a[j][k] * a[k][k];
            d -= ld[k] * a[j][k];
        }
        // One test for the usual case (every lane's pivot positive); the lanes are looked
        // at one by one only when one is not.
        let mut positive = true;
        for lane in 0..T::LANES {
            positive &= d.lane(lane) > 0.0;
        }
        if !positive {
            record_pivot_failures(&mut failed, j, d);
        }
        let r = T::one() / d;
        a[j][j] = d;
        inv[j] = r;
        for i in (j + 1)..N {
            let mut s = a[i][j];
            for k in 0..j {
                s -= a[i][k] * ld[k];
            }
            a[i][j] = s * r;
        }
    }
    for i in 0..N {
        let mut s = b[i];
        for k in 0..i {
            s -= a[i][k] * b[k];
        }
        b[i] = s;
    }
    for i in (0..N).rev() {
        let mut s = b[i] * inv[i];
        for k in (i + 1)..N {
            s -= a[k][i] * b[k];
        }
        b[i] = s;
    }
    failed
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 3 × 3 system per lane: lane 0 positive definite, lane 1 with the pivots of columns 1
    /// and 2 not positive. Lane 0's solution is the scalar solve's, bit for bit; lane 1
    /// reports its first failed pivot (column 1), not the later one.
    #[test]
    fn a_failed_pivot_is_its_lanes_own_and_the_first_one() {
        let good = [[4.0, 1.0, 0.5], [1.0, 3.0, 0.2], [0.5, 0.2, 2.0]];
        // D_1 = 1 − 2·2 / 1 = −3 and D_2 also fails.
        let bad = [[1.0, 2.0, 0.0], [2.0, 1.0, 0.0], [0.0, 0.0, -1.0]];
        let rhs = [[1.0, 2.0, 3.0], [0.5, -1.0, 2.0]];
        let mut a = [[F64x2::splat(0.0); MAX_ACTUATED]; MAX_ACTUATED];
        let mut b = [F64x2::splat(0.0); MAX_ACTUATED];
        for i in 0..3 {
            for j in 0..3 {
                a[i][j] = F64x2::new(good[i][j], bad[i][j]);
            }
            b[i] = F64x2::new(rhs[0][i], rhs[1][i]);
        }
        let failed = cholesky_solve_lanes(&mut a, 3, &mut b);
        assert_eq!(failed[0], None);
        assert_eq!(failed[1], Some((1, -3.0)));
        assert!(pivot_result(failed[1]).is_err());

        let mut s: JointMatrix = [[0.0; MAX_ACTUATED]; MAX_ACTUATED];
        let mut x = [0.0; MAX_ACTUATED];
        for i in 0..3 {
            s[i][..3].copy_from_slice(&good[i]);
            x[i] = rhs[0][i];
        }
        cholesky_solve(&mut s, 3, &mut x).unwrap();
        for i in 0..3 {
            assert_eq!(b[i].lanes()[0].to_bits(), x[i].to_bits(), "row {i}");
        }
        // The scalar solve of the bad matrix fails at column 1 too.
        let mut s: JointMatrix = [[0.0; MAX_ACTUATED]; MAX_ACTUATED];
        for i in 0..3 {
            s[i][..3].copy_from_slice(&bad[i]);
        }
        let mut y = [1.0; MAX_ACTUATED];
        assert!(matches!(
            cholesky_solve(&mut s, 3, &mut y),
            Err(SimError::SingularMass { pivot: 1, value }) if value == -3.0
        ));
    }
}
