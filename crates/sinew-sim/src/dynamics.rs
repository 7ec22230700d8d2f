//! Rigid-body dynamics of a finger chain: forward kinematics, the joint-space mass matrix
//! M(q) by the composite-rigid-body algorithm (CRBA) and the bias forces h(q, q̇) = C(q, q̇) q̇ +
//! g(q) by the recursive Newton–Euler algorithm (RNEA), so that M q̈ + h = τ.
//!
//! Both run over all moving bodies (actuated and mimic joints) in the base frame and project
//! to the actuated joints with the constant coupling G (q_full = G q + o): M = Gᵀ M_full G,
//! h = Gᵀ h_full. Storage is inline ([`MAX_BODIES`] bodies, [`MAX_ACTUATED`] joints); nothing
//! here allocates.

use nalgebra::{Matrix3, Vector3};

use crate::SimError;
use crate::chain::{FingerChain, MAX_ACTUATED, MAX_BODIES};

/// An n × n joint-space matrix, inline (only the leading n × n block is used).
pub type JointMatrix = [[f64; MAX_ACTUATED]; MAX_ACTUATED];
/// A joint-space vector, inline (only the first n entries are used).
pub type JointVector = [f64; MAX_ACTUATED];

/// Kinematic state of every body for one (q, q̇), in the base frame, and the scratch of the
/// dynamics algorithms. Create once with [`Kinematics::new`], refresh with
/// [`Kinematics::update`] (no allocation).
#[derive(Debug, Clone)]
pub struct Kinematics {
    nb: usize,
    q_full: [f64; MAX_BODIES],
    qd_full: [f64; MAX_BODIES],
    /// Orientation of each body frame.
    rot: [Matrix3<f64>; MAX_BODIES],
    /// Joint point (body frame origin).
    pos: [Vector3<f64>; MAX_BODIES],
    /// Joint axis, unit.
    axis: [Vector3<f64>; MAX_BODIES],
    /// Centre of mass.
    com: [Vector3<f64>; MAX_BODIES],
    /// Moment of the joint axis about the base origin, z × p (the CRBA's inner products).
    axis_moment: [Vector3<f64>; MAX_BODIES],
    /// RNEA scratch: force of each body and its moment about the base origin.
    wrench_force: [Vector3<f64>; MAX_BODIES],
    wrench_moment: [Vector3<f64>; MAX_BODIES],
    /// Inertia about the centre of mass, base axes (symmetric: six entries).
    inertia: [Sym3; MAX_BODIES],
}

/// A symmetric 3 × 3 matrix (an inertia tensor) by its six distinct entries.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Sym3 {
    xx: f64,
    yy: f64,
    zz: f64,
    xy: f64,
    xz: f64,
    yz: f64,
}

impl Sym3 {
    /// R diag(d) Rᵀ = Σ_k d_k r_k r_kᵀ (r_k the columns of R): 27 products instead of 54.
    #[inline]
    fn rotated_diagonal(r: &Matrix3<f64>, d: &[f64; 3]) -> Self {
        let (c0, c1, c2) = (r.column(0), r.column(1), r.column(2));
        let (s0, s1, s2) = (c0 * d[0], c1 * d[1], c2 * d[2]);
        Self::from_entries(|a, b| s0[a] * c0[b] + s1[a] * c1[b] + s2[a] * c2[b])
    }

    /// R I Rᵀ for a general symmetric `i` (only the upper triangle of the product is formed).
    #[inline]
    fn rotated(r: &Matrix3<f64>, i: &Matrix3<f64>) -> Self {
        let t = r * i;
        Self::from_entries(|a, b| t.row(a).dot(&r.row(b)))
    }

    /// The symmetric matrix whose upper-triangle entry (a, b) is `e(a, b)`.
    #[inline(always)]
    fn from_entries(e: impl Fn(usize, usize) -> f64) -> Self {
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
    fn shifted(&self, m: f64, c: &Vector3<f64>) -> Self {
        let n2 = c.norm_squared();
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
    fn mul(&self, v: &Vector3<f64>) -> Vector3<f64> {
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
        Self {
            nb: 0,
            q_full: [0.0; MAX_BODIES],
            qd_full: [0.0; MAX_BODIES],
            rot: [Matrix3::identity(); MAX_BODIES],
            pos: [Vector3::zeros(); MAX_BODIES],
            axis: [Vector3::zeros(); MAX_BODIES],
            com: [Vector3::zeros(); MAX_BODIES],
            axis_moment: [Vector3::zeros(); MAX_BODIES],
            wrench_force: [Vector3::zeros(); MAX_BODIES],
            wrench_moment: [Vector3::zeros(); MAX_BODIES],
            inertia: [Sym3::default(); MAX_BODIES],
        }
    }

    /// Forward kinematics for actuated positions `q` and velocities `qd` (n entries each).
    pub fn update(&mut self, chain: &FingerChain, q: &[f64], qd: &[f64]) {
        let nb = chain.bodies().min(MAX_BODIES);
        self.nb = nb;
        chain.expand(q, true, &mut self.q_full);
        chain.expand(qd, false, &mut self.qd_full);
        let mut r_prev = Matrix3::identity();
        let mut p_prev = Vector3::zeros();
        let mut last_angle = f64::NAN;
        let mut last_sc = (0.0, 1.0);
        for (i, b) in chain.body_specs().iter().enumerate() {
            let f = chain.fast(i);
            let r_joint = if f.origin_identity {
                r_prev
            } else {
                r_prev * f.origin_rot
            };
            let p = p_prev + r_prev * f.origin_xyz;
            // A 1:1 mimic joint repeats its master's angle: reuse the sine and cosine.
            let angle = self.q_full[i];
            let (s, c) = if i > 0 && angle == last_angle {
                last_sc
            } else {
                angle.sin_cos()
            };
            last_angle = angle;
            last_sc = (s, c);
            let (r, z) = match f.principal_axis {
                // Rotation about ±e_a: only the two other columns of the frame turn.
                Some((a, sign)) => planar_rotation(&r_joint, a, sign * s, c, sign),
                None => {
                    // Rodrigues: Rot(k, q) = I + sin q K + (1 − cos q) K².
                    let rot_q = Matrix3::identity() + s * f.k + (1.0 - c) * f.k2;
                    (r_joint * rot_q, r_joint * f.axis)
                }
            };
            self.rot[i] = r;
            self.pos[i] = p;
            self.axis[i] = z;
            self.axis_moment[i] = z.cross(&p);
            self.com[i] = p + r * b.com;
            self.inertia[i] = match &f.inertia_diag {
                Some(d) => Sym3::rotated_diagonal(&r, d),
                None => Sym3::rotated(&r, &b.inertia),
            };
            r_prev = r;
            p_prev = p;
        }
    }

    /// Joint angles of all bodies, q_full = G q + o.
    pub fn q_full(&self) -> &[f64] {
        &self.q_full[..self.nb]
    }

    /// Orientation of body `i` in the base frame.
    pub fn rotation(&self, i: usize) -> &Matrix3<f64> {
        &self.rot[i]
    }

    /// Joint point (frame origin) of body `i` in the base frame, m.
    pub fn position(&self, i: usize) -> &Vector3<f64> {
        &self.pos[i]
    }

    /// Centre of mass of body `i` in the base frame, m.
    pub fn com(&self, i: usize) -> &Vector3<f64> {
        &self.com[i]
    }

    /// The joint-space mass matrix M(q) = Gᵀ M_full G (CRBA), leading n × n block of `m`.
    pub fn mass_matrix(&self, chain: &FingerChain, m: &mut JointMatrix) {
        let nb = self.nb.min(MAX_BODIES);
        let n = chain.joints();
        // Whole rows of constant size: stores, not a memset call per row.
        for row in m.iter_mut().take(n) {
            *row = [0.0; MAX_ACTUATED];
        }
        // Composite bodies i..nb: mass, first moment, inertia about the base origin.
        let mut mc = 0.0;
        let mut first = Vector3::zeros();
        let mut inertia_o = Sym3::default();
        for i in (0..nb).rev() {
            let b = &chain.body_specs()[i];
            let c = self.com[i];
            mc += b.mass;
            first += b.mass * c;
            inertia_o = inertia_o.add(&self.inertia[i].shifted(b.mass, &c));
            // Spatial force of the composite moving with unit rate about joint i, in the base
            // origin: f = m_c z × (c_c − p) = z × first − m_c (z × p) and the moment
            // I_c z + c_c × f = I_O z − first × (z × p) (parallel-axis theorem; no division).
            let zi = self.axis[i];
            let zp = self.axis_moment[i];
            let force = zi.cross(&first) - mc * zp;
            let u = inertia_o.mul(&zi) - first.cross(&zp);
            // About p_j the moment is u − p_j × f, so z_j·(u − p_j × f) = z_j·u − (z_j × p_j)·f.
            let (mi, gi) = chain.master_of(i);
            for j in 0..=i {
                // M_full[j][i] = M_full[i][j]; project with G (one entry per row).
                let v = self.axis[j].dot(&u) - self.axis_moment[j].dot(&force);
                let (mj, gj) = chain.master_of(j);
                let w = gi * gj * v;
                m[mj][mi] += w;
                if j != i {
                    m[mi][mj] += w;
                }
            }
        }
    }

    /// The bias forces h(q, q̇) = C q̇ + g(q) (RNEA with q̈ = 0), projected: h = Gᵀ h_full.
    /// `gravity` is the gravity acceleration in the base frame, m/s².
    pub fn bias(&mut self, chain: &FingerChain, gravity: &Vector3<f64>, h: &mut JointVector) {
        let mut tau = [0.0; MAX_BODIES];
        self.rnea(chain, gravity, &mut tau);
        chain.project(&tau, h);
    }

    /// RNEA over all bodies with q̈_full = 0; torques per body joint.
    fn rnea(&mut self, chain: &FingerChain, gravity: &Vector3<f64>, tau: &mut [f64; MAX_BODIES]) {
        let nb = self.nb.min(MAX_BODIES);
        let mut w_prev = Vector3::zeros();
        let mut al_prev = Vector3::zeros();
        let mut a_prev = -gravity;
        let mut p_prev = Vector3::zeros();
        for (i, b) in chain.body_specs().iter().enumerate().take(nb) {
            let p = self.pos[i];
            let d = p - p_prev;
            let a_p = a_prev + al_prev.cross(&d) + w_prev.cross(&w_prev.cross(&d));
            let wz = self.axis[i] * self.qd_full[i];
            let w = w_prev + wz;
            let al = al_prev + w_prev.cross(&wz);
            let c = self.com[i];
            let rc = c - p;
            let a_c = a_p + al.cross(&rc) + w.cross(&w.cross(&rc));
            let force = b.mass * a_c;
            let moment = self.inertia[i].mul(&al) + w.cross(&self.inertia[i].mul(&w));
            // Body wrench about the base origin.
            self.wrench_force[i] = force;
            self.wrench_moment[i] = moment + c.cross(&force);
            w_prev = w;
            al_prev = al;
            a_prev = a_p;
            p_prev = p;
        }
        // Wrench of bodies i..nb about the base origin (F, N); about p_i the moment is
        // N − p_i × F, so τ_i = z_i·(N − p_i × F) = z_i·N − (z_i × p_i)·F.
        let mut f_sum = Vector3::zeros();
        let mut n_sum = Vector3::zeros();
        for i in (0..nb).rev() {
            f_sum += self.wrench_force[i];
            n_sum += self.wrench_moment[i];
            tau[i] = self.axis[i].dot(&n_sum) - self.axis_moment[i].dot(&f_sum);
        }
    }

    /// Kinetic energy Σ ½ m |v_c|² + ½ ωᵀ I ω, J (from the body velocities, independent of M).
    pub fn kinetic_energy(&self, chain: &FingerChain) -> f64 {
        let mut w_prev = Vector3::zeros();
        let mut v_prev = Vector3::zeros();
        let mut p_prev = Vector3::zeros();
        let mut e = 0.0;
        for i in 0..self.nb {
            let b = &chain.body_specs()[i];
            let p = self.pos[i];
            let v_p = v_prev + w_prev.cross(&(p - p_prev));
            let w = w_prev + self.axis[i] * self.qd_full[i];
            let v_c = v_p + w.cross(&(self.com[i] - p));
            e += 0.5 * b.mass * v_c.norm_squared() + 0.5 * w.dot(&self.inertia[i].mul(&w));
            w_prev = w;
            v_prev = v_p;
            p_prev = p;
        }
        e
    }

    /// Gravitational potential energy −Σ m g·c, J (zero at the base origin).
    pub fn potential_energy(&self, chain: &FingerChain, gravity: &Vector3<f64>) -> f64 {
        (0..self.nb)
            .map(|i| -chain.body_specs()[i].mass * gravity.dot(&self.com[i]))
            .sum()
    }
}

/// Frame `r` turned about its own column `a` (signed by `sign`) by the angle with sine
/// `s` (already signed) and cosine `c`: columns u = a + 1, v = a + 2 (mod 3) become
/// c·u + s·v and c·v − s·u; also returns the signed axis. Constant column indices keep the
/// matrix in registers.
#[inline]
fn planar_rotation(
    r: &Matrix3<f64>,
    a: usize,
    s: f64,
    c: f64,
    sign: f64,
) -> (Matrix3<f64>, Vector3<f64>) {
    let c0 = r.column(0).into_owned();
    let c1 = r.column(1).into_owned();
    let c2 = r.column(2).into_owned();
    match a {
        0 => (
            Matrix3::from_columns(&[c0, c * c1 + s * c2, c * c2 - s * c1]),
            sign * c0,
        ),
        1 => (
            Matrix3::from_columns(&[c * c0 - s * c2, c1, c * c2 + s * c0]),
            sign * c1,
        ),
        _ => (
            Matrix3::from_columns(&[c * c0 + s * c1, c * c1 - s * c0, c2]),
            sign * c2,
        ),
    }
}

/// Solves A x = b in place for the leading n × n block of a symmetric positive-definite `a`
/// (square-root-free Cholesky, A = L D Lᵀ with unit lower-triangular L: L overwrites the
/// strict lower triangle, D the diagonal; `b` becomes x). A pivot D_j ≤ 0 (the Cholesky
/// pivot L_jj²) is [`SimError::SingularMass`]. No allocation.
pub fn cholesky_solve(a: &mut JointMatrix, n: usize, b: &mut JointVector) -> Result<(), SimError> {
    // One fully unrolled body per size: the loops below have constant bounds.
    match n {
        0 => Ok(()),
        1 => ldlt_solve::<1>(a, b),
        2 => ldlt_solve::<2>(a, b),
        3 => ldlt_solve::<3>(a, b),
        4 => ldlt_solve::<4>(a, b),
        5 => ldlt_solve::<5>(a, b),
        6 => ldlt_solve::<6>(a, b),
        7 => ldlt_solve::<7>(a, b),
        _ => ldlt_solve::<MAX_ACTUATED>(a, b),
    }
}

/// [`cholesky_solve`] for the leading `N` × `N` block.
#[inline]
fn ldlt_solve<const N: usize>(a: &mut JointMatrix, b: &mut JointVector) -> Result<(), SimError> {
    // Reciprocal pivots: one division per column.
    let mut inv = [0.0; N];
    // Row j of L times D, for the updates of the rows below.
    let mut ld = [0.0; N];
    for j in 0..N {
        let mut d = a[j][j];
        for k in 0..j {
            ld[k] = a[j][k] * a[k][k];
            d -= ld[k] * a[j][k];
        }
        if !(d > 0.0) {
            return Err(SimError::SingularMass { pivot: j, value: d });
        }
        let r = 1.0 / d;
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
    Ok(())
}
