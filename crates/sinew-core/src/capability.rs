//! What a finger can do at one posture: the set of joint torques its tendons can produce,
//! T = { R f : f_min ≤ f ≤ f_max } (eq. 1 with the bounds of Sec. II-A), a zonotope.
//!
//! * [`TorquePolytope`] — T as facets { τ : nⱼ · τ ≤ bⱼ } (unit normals, offsets), computed
//!   exactly by hyperplane shifting; its vertices for n ≤ 3; the capacity margin against a
//!   required torque box and the largest (weighted) isotropic torque.
//! * [`max_joint_torques`] — the largest torque each joint can produce alone (the others
//!   at zero), both signs.
//!
//! Both use the structure of an n + 1 tendon finger, P⁻¹ = [A a] (eqs. 2–3): every facet
//! normal is orthogonal to n − 1 of the n + 1 columns of R, i.e. to all but two, k and l, and
//! then it is (up to scale) aₗ Aₖ − aₖ Aₗ — the vector d of eq. 8 — because R a = 0 and
//! R A = I. So T has at most n (n + 1) facets ([`MAX_FACETS`]), found in O(n³) with no
//! convex hull. Everything here works on caller-owned fixed arrays: no allocation, no panic.

use crate::{MAX_JOINTS, MAX_TENDONS, TendonMap, TensionBounds, abs};

/// Most facets T can have: two for each pair of tendons, n (n + 1) ≤ 8 · 9.
pub const MAX_FACETS: usize = MAX_JOINTS * MAX_TENDONS;
/// Most vertices [`TorquePolytope::vertices`] returns: 2ⁿ⁺¹ for n ≤ 3.
pub const MAX_VERTICES: usize = 16;
/// Relative size below which a candidate normal counts as zero (its two tendons' columns of
/// A are parallel with a, so the other n − 1 columns of R do not span a hyperplane).
pub const DEGENERACY_TOLERANCE: f64 = 1e-12;
/// Two unit normals whose dot product exceeds 1 − this are the same facet.
pub const PARALLEL_TOLERANCE: f64 = 1e-10;

/// Why a capability figure could not be computed.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CapabilityError {
    /// An input vector has the wrong number of entries.
    #[error("{what} has {len} entries; the finger has {expected} joints")]
    WrongLength {
        /// Which input (`"tau_lo"`, `"tau_hi"`, `"weights"`, `"torques"`, `"out"`).
        what: &'static str,
        /// Entries given.
        len: usize,
        /// Entries expected.
        expected: usize,
    },
    /// An input entry is NaN or infinite.
    #[error("{what}[{index}] = {value} is not a finite number")]
    NonFinite {
        /// Which input.
        what: &'static str,
        /// Zero-based joint.
        index: usize,
        /// The value.
        value: f64,
    },
    /// A required box has a lower end above its upper end.
    #[error("required torque on joint {joint}: lower end {lo} is above upper end {hi}")]
    InvertedBox {
        /// Zero-based joint.
        joint: usize,
        /// Lower end, N·m.
        lo: f64,
        /// Upper end, N·m.
        hi: f64,
    },
    /// An isotropy weight is not positive.
    #[error("weight of joint {joint} is {value}; weights must be positive")]
    BadWeight {
        /// Zero-based joint.
        joint: usize,
        /// The value.
        value: f64,
    },
    /// No tensions within the bounds produce a torque on this joint alone (with these
    /// bounds, eq. 9 fails badly enough that not even zero torque is reachable nearby).
    #[error("no tensions within the bounds produce a torque on joint {joint} alone")]
    NoTorqueAlone {
        /// Zero-based joint.
        joint: usize,
    },
    /// [`TorquePolytope::vertices`] is for n ≤ 3.
    #[error("vertices are listed for fingers of at most 3 joints; this one has {joints}")]
    TooManyJointsForVertices {
        /// Joints n.
        joints: usize,
    },
    /// The polytope has not been computed ([`TorquePolytope::compute`]).
    #[error("the torque polytope is empty: compute it from a tendon map first")]
    Empty,
}

/// T = { R f : f_min ≤ f ≤ f_max } as { τ : nⱼ · τ ≤ bⱼ, j < [`len`](Self::len) } with unit
/// normals nⱼ (N·m per N·m) and offsets bⱼ (N·m). Inline storage for [`MAX_FACETS`] facets;
/// [`compute`](Self::compute) refills it without allocating.
#[derive(Debug, Clone, PartialEq)]
pub struct TorquePolytope {
    n: usize,
    count: usize,
    normals: [[f64; MAX_JOINTS]; MAX_FACETS],
    offsets: [f64; MAX_FACETS],
}

impl Default for TorquePolytope {
    fn default() -> Self {
        Self {
            n: 0,
            count: 0,
            normals: [[0.0; MAX_JOINTS]; MAX_FACETS],
            offsets: [0.0; MAX_FACETS],
        }
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

impl TorquePolytope {
    /// An empty polytope (no joints, no facets), to be filled by [`compute`](Self::compute).
    pub fn new() -> Self {
        Self::default()
    }

    /// T of `map` with `bounds` ([`compute`](Self::compute) into a new value).
    pub fn of(map: &TendonMap, bounds: &TensionBounds) -> Self {
        let mut p = Self::default();
        p.compute(map, bounds);
        p
    }

    /// Recomputes the facets for `map` and `bounds` by hyperplane shifting: for each pair of
    /// tendons k < l, the normal u = aₗ Aₖ − aₖ Aₗ (orthogonal to the other n − 1 columns of R),
    /// normalised, both signs, offset = the support value of T along it; candidates of
    /// relative size below [`DEGENERACY_TOLERANCE`] are skipped and parallel duplicates
    /// ([`PARALLEL_TOLERANCE`]) kept once. For n = 1 the facets are ±1. Never allocates.
    pub fn compute(&mut self, map: &TendonMap, bounds: &TensionBounds) {
        let n = map.joints();
        let m = n + 1;
        self.n = n;
        self.count = 0;
        let a = map.a();
        let mut norms2 = [0.0; MAX_TENDONS];
        for k in 0..m {
            norms2[k] = dot(map.a_row(k), map.a_row(k));
        }
        for k in 0..m {
            for l in k + 1..m {
                let (ak, al) = (map.a_row(k), map.a_row(l));
                let mut u = [0.0; MAX_JOINTS];
                for i in 0..n {
                    u[i] = a[l] * ak[i] - a[k] * al[i];
                }
                // |u| against a_l |A_k| + a_k |A_l| (within a factor √2), squared: one root
                // per facet pair.
                let size2 = dot(&u[..n], &u[..n]);
                let scale2 = a[l] * a[l] * norms2[k] + a[k] * a[k] * norms2[l];
                if !(size2 > DEGENERACY_TOLERANCE * DEGENERACY_TOLERANCE * scale2) {
                    continue;
                }
                let inv = 1.0 / crate::tendon_map::sqrt(size2);
                let mut v = [0.0; MAX_JOINTS];
                for i in 0..n {
                    v[i] = u[i] * inv;
                }
                self.push_pair(map, bounds, &v);
            }
        }
    }

    /// Adds facets `v` (unit) and −`v` unless a parallel pair is there. The pairs are stored
    /// next to each other (+v at an even index), so only the even ones are compared.
    fn push_pair(&mut self, map: &TendonMap, bounds: &TensionBounds, v: &[f64; MAX_JOINTS]) {
        let n = self.n;
        let duplicate = self.normals[..self.count]
            .iter()
            .step_by(2)
            .any(|w| abs(dot(&w[..n], &v[..n])) > 1.0 - PARALLEL_TOLERANCE);
        if duplicate || self.count + 2 > MAX_FACETS {
            return;
        }
        // The offsets are the support values of T along ±v, max over the tension box of
        // ±v · R f = Σₖ gₖ f_k with gₖ = v · rₖ: f_max where the sign of ±gₖ is positive,
        // f_min elsewhere — the hyperplane-shifting offset c · v + Σₖ |gₖ| (f_max − f_min) / 2
        // with c = R 1 (f_min + f_max) / 2. Both in one pass.
        let r = map.radii_matrix();
        let (lo, hi) = (bounds.f_min(), bounds.f_max());
        let (mut up, mut down) = (0.0, 0.0);
        for k in 0..n + 1 {
            let mut g = 0.0;
            for i in 0..n {
                g += v[i] * r[i][k];
            }
            if g > 0.0 {
                up += g * hi;
                down -= g * lo;
            } else {
                up += g * lo;
                down -= g * hi;
            }
        }
        self.normals[self.count] = *v;
        self.offsets[self.count] = up;
        let mut w = [0.0; MAX_JOINTS];
        for i in 0..n {
            w[i] = -v[i];
        }
        self.normals[self.count + 1] = w;
        self.offsets[self.count + 1] = down;
        self.count += 2;
    }

    /// Joints n (0 before [`compute`](Self::compute)).
    pub fn joints(&self) -> usize {
        self.n
    }

    /// Number of facets.
    pub fn len(&self) -> usize {
        self.count
    }

    /// Whether there are no facets (not computed yet).
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// Unit normal of facet `j` (n entries). Panics if `j ≥ len()`.
    pub fn normal(&self, j: usize) -> &[f64] {
        &self.normals[..self.count][j][..self.n]
    }

    /// The offsets bⱼ, N·m.
    pub fn offsets(&self) -> &[f64] {
        &self.offsets[..self.count]
    }

    /// min over facets of bⱼ − nⱼ · τ: the distance from τ to the boundary of T when τ is
    /// inside (≥ 0), minus the largest facet violation when it is outside. `tau` must have n
    /// entries (only the first n are read; a shorter slice gives −∞).
    pub fn slack(&self, tau: &[f64]) -> f64 {
        let n = self.n;
        if tau.len() < n || self.count == 0 {
            return f64::NEG_INFINITY;
        }
        let mut worst = f64::INFINITY;
        for j in 0..self.count {
            let s = self.offsets[j] - dot(&self.normals[j][..n], &tau[..n]);
            worst = if s.is_nan() {
                f64::NEG_INFINITY
            } else {
                worst.min(s)
            };
        }
        worst
    }

    /// The capacity margin for the required torque box [`lo`, `hi`] (n entries each, N·m):
    /// the smallest [`slack`](Self::slack) over the box's 2ⁿ corners — the distance from the
    /// box to T's boundary when the whole box is inside T (the minimum of the concave slack
    /// over a box is at a corner), and otherwise minus the worst facet violation. Computed
    /// per facet in O(n), without listing the corners. A point
    /// box `lo = hi = 0` gives the largest isotropic torque.
    ///
    /// # Errors
    /// Wrong lengths, non-finite entries, `lo > hi`, or an empty polytope.
    pub fn capacity_margin(&self, lo: &[f64], hi: &[f64]) -> Result<f64, CapabilityError> {
        let n = self.n;
        if self.count == 0 {
            return Err(CapabilityError::Empty);
        }
        check_vector("tau_lo", lo, n)?;
        check_vector("tau_hi", hi, n)?;
        for i in 0..n {
            if lo[i] > hi[i] {
                return Err(CapabilityError::InvertedBox {
                    joint: i,
                    lo: lo[i],
                    hi: hi[i],
                });
            }
        }
        // min over corners of min over facets = min over facets of bⱼ − max over the box of
        // nⱼ · τ, and that maximum is Σᵢ max(nⱼᵢ loᵢ, nⱼᵢ hiᵢ): O(facets · n), not 2ⁿ.
        let mut worst = f64::INFINITY;
        for j in 0..self.count {
            let nj = &self.normals[j][..n];
            let mut reach = 0.0;
            for i in 0..n {
                reach += (nj[i] * lo[i]).max(nj[i] * hi[i]);
            }
            let s = self.offsets[j] - reach;
            worst = if s.is_nan() {
                f64::NEG_INFINITY
            } else {
                worst.min(s)
            };
        }
        Ok(worst)
    }

    /// The largest isotropic torque: the largest ρ such that every τ = W u with ‖u‖ ≤ ρ lies
    /// in T, W = diag(`weights`) (all 1 when `None`): min over facets of bⱼ / ‖W nⱼ‖, N·m.
    /// Negative when 0 is outside T.
    ///
    /// # Errors
    /// Wrong length, non-finite or non-positive weights, or an empty polytope.
    pub fn isotropic_torque(&self, weights: Option<&[f64]>) -> Result<f64, CapabilityError> {
        let n = self.n;
        if self.count == 0 {
            return Err(CapabilityError::Empty);
        }
        let mut w = [1.0; MAX_JOINTS];
        if let Some(given) = weights {
            check_vector("weights", given, n)?;
            for (i, &x) in given.iter().enumerate() {
                if !(x > 0.0) {
                    return Err(CapabilityError::BadWeight { joint: i, value: x });
                }
                w[i] = x;
            }
        }
        let mut best = f64::INFINITY;
        for j in 0..self.count {
            let mut s = 0.0;
            for i in 0..n {
                let x = w[i] * self.normals[j][i];
                s += x * x;
            }
            best = best.min(self.offsets[j] / crate::tendon_map::sqrt(s));
        }
        Ok(best)
    }

    /// The vertices of T for n ≤ 3 into `out` (first n coordinates of each, N·m); returns how
    /// many: always 2ⁿ⁺¹ − 2, unordered.
    ///
    /// A corner of the tension box (sign vector s: +1 where f_k = f_max) maps to a vertex iff
    /// some u has sₖ (u · rₖ) > 0 for every k. The vectors Rᵀu are exactly those orthogonal to
    /// the null vector ν of R, and ν > 0 (tendon-controllability), so every sign pattern is
    /// reachable except all-positive and all-negative: the vertices are the images of the
    /// 2ⁿ⁺¹ − 2 mixed corners (distinct, since two corners differ by a multiple of ν only
    /// when they are the two uniform ones). No tolerance is involved.
    ///
    /// # Errors
    /// [`CapabilityError::TooManyJointsForVertices`] for n > 3; an empty polytope.
    pub fn vertices(
        &self,
        map: &TendonMap,
        bounds: &TensionBounds,
        out: &mut [[f64; 3]; MAX_VERTICES],
    ) -> Result<usize, CapabilityError> {
        let n = self.n;
        if self.count == 0 || map.joints() != n {
            return Err(CapabilityError::Empty);
        }
        if n > 3 {
            return Err(CapabilityError::TooManyJointsForVertices { joints: n });
        }
        let m = n + 1;
        let mut count = 0;
        let mut f = [0.0; MAX_TENDONS];
        let mut tau = [0.0; MAX_JOINTS];
        for c in 1..(1usize << m) - 1 {
            for k in 0..m {
                f[k] = if c >> k & 1 == 0 {
                    bounds.f_min()
                } else {
                    bounds.f_max()
                };
            }
            map.apply(&f[..m], &mut tau[..n]);
            out[count] = [tau[0], tau[1], tau[2]];
            count += 1;
        }
        Ok(count)
    }
}

fn check_vector(what: &'static str, v: &[f64], n: usize) -> Result<(), CapabilityError> {
    if v.len() != n {
        return Err(CapabilityError::WrongLength {
            what,
            len: v.len(),
            expected: n,
        });
    }
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return Err(CapabilityError::NonFinite {
            what,
            index: i,
            value: v[i],
        });
    }
    Ok(())
}

/// The largest torque joint `joint` can produce alone, both signs: [min, max] of τ such that
/// R f = τ eᵢ has a solution with f_min ≤ f ≤ f_max, N·m.
///
/// The LP is one-dimensional in the structure of eq. 2: the tensions with R f = τ eᵢ are the
/// line f = Aᵢ τ + a t (Aᵢ the column i of A, t free), and t is feasible iff
/// maxₖ (f_min − Aₖᵢ τ) / aₖ ≤ minₗ (f_max − Aₗᵢ τ) / aₗ, i.e. for every pair (k, l)
/// τ (cₗ − cₖ) ≤ f_max / aₗ − f_min / aₖ with cₖ = Aₖᵢ / aₖ. O(n²) per joint.
///
/// # Errors
/// [`CapabilityError::NoTorqueAlone`] when no τ is feasible (eq. 9 fails badly); `joint`
/// out of range is reported as [`CapabilityError::WrongLength`].
pub fn max_joint_torque(
    map: &TendonMap,
    bounds: &TensionBounds,
    joint: usize,
) -> Result<[f64; 2], CapabilityError> {
    let n = map.joints();
    if joint >= n {
        return Err(CapabilityError::WrongLength {
            what: "joint",
            len: joint,
            expected: n,
        });
    }
    let m = n + 1;
    let a = map.a();
    let (f_lo, f_hi) = (bounds.f_min(), bounds.f_max());
    let c = |k: usize| map.a_row(k)[joint] / a[k];
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    for k in 0..m {
        for l in 0..m {
            let rhs = f_hi / a[l] - f_lo / a[k];
            let slope = c(l) - c(k);
            if slope > 0.0 {
                hi = hi.min(rhs / slope);
            } else if slope < 0.0 {
                lo = lo.max(rhs / slope);
            } else if rhs < 0.0 {
                return Err(CapabilityError::NoTorqueAlone { joint });
            }
        }
    }
    if !(lo <= hi) {
        return Err(CapabilityError::NoTorqueAlone { joint });
    }
    Ok([lo, hi])
}

/// [`max_joint_torque`] for every joint into `out[..n]` ([min, max] per joint, N·m).
///
/// # Errors
/// `out` shorter than n, or a joint with no feasible torque.
pub fn max_joint_torques(
    map: &TendonMap,
    bounds: &TensionBounds,
    out: &mut [[f64; 2]],
) -> Result<(), CapabilityError> {
    let n = map.joints();
    if out.len() < n {
        return Err(CapabilityError::WrongLength {
            what: "out",
            len: out.len(),
            expected: n,
        });
    }
    for (i, slot) in out[..n].iter_mut().enumerate() {
        *slot = max_joint_torque(map, bounds, i)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn r2() -> (TendonMap, TensionBounds) {
        let inch = 0.0254;
        let rows = [
            [0.15, 0.15, -0.15, -0.15],
            [0.265, -0.195, 0.265, -0.195],
            [0.0, 0.0, 0.195, -0.195],
        ];
        let mut r = [[0.0; MAX_TENDONS]; MAX_JOINTS];
        for i in 0..3 {
            for k in 0..4 {
                r[i][k] = rows[i][k] * inch;
            }
        }
        let map = TendonMap::from_radii(3, &r, None).unwrap();
        (map, TensionBounds::new(8.9, 177.9).unwrap())
    }

    #[test]
    fn facets_contain_every_corner_image_and_touch_some() {
        let (map, b) = r2();
        let p = TorquePolytope::of(&map, &b);
        assert!(p.len() >= 2 * 3 && p.len() <= 12, "{} facets", p.len());
        let mut touched = [false; MAX_FACETS];
        for c in 0..16 {
            let f: [f64; 4] = core::array::from_fn(|k| {
                if c >> k & 1 == 0 {
                    b.f_min()
                } else {
                    b.f_max()
                }
            });
            let mut tau = [0.0; 3];
            map.apply(&f, &mut tau);
            for j in 0..p.len() {
                let s = p.offsets()[j] - dot(p.normal(j), &tau);
                assert!(s >= -1e-9, "corner {c} outside facet {j} by {s}");
                touched[j] |= s <= 1e-9;
            }
        }
        assert!(touched[..p.len()].iter().all(|&t| t));
    }

    #[test]
    fn one_joint_is_an_interval() {
        let mut r = [[0.0; MAX_TENDONS]; MAX_JOINTS];
        r[0][..2].copy_from_slice(&[0.01, -0.02]);
        let map = TendonMap::from_radii(1, &r, None).unwrap();
        let b = TensionBounds::new(1.0, 10.0).unwrap();
        let p = TorquePolytope::of(&map, &b);
        assert_eq!(p.len(), 2);
        // τ = 0.01 f1 − 0.02 f2 ∈ [0.01 − 0.2, 0.1 − 0.02].
        let [lo, hi] = max_joint_torque(&map, &b, 0).unwrap();
        assert!(
            (lo + 0.19).abs() < 1e-12 && (hi - 0.08).abs() < 1e-12,
            "{lo} {hi}"
        );
        assert!((p.capacity_margin(&[0.0], &[0.0]).unwrap() - 0.08).abs() < 1e-12);
        assert!((p.capacity_margin(&[-0.2], &[0.0]).unwrap() + 0.01).abs() < 1e-12);
        let mut v = [[0.0; 3]; MAX_VERTICES];
        assert_eq!(p.vertices(&map, &b, &mut v).unwrap(), 2);
    }

    #[test]
    fn bad_inputs_are_errors() {
        let (map, b) = r2();
        let p = TorquePolytope::of(&map, &b);
        assert!(matches!(
            p.capacity_margin(&[0.0; 2], &[0.0; 3]),
            Err(CapabilityError::WrongLength { what: "tau_lo", .. })
        ));
        assert!(matches!(
            p.capacity_margin(&[1.0, 0.0, 0.0], &[0.0; 3]),
            Err(CapabilityError::InvertedBox { joint: 0, .. })
        ));
        assert!(matches!(
            p.capacity_margin(&[f64::NAN, 0.0, 0.0], &[0.0; 3]),
            Err(CapabilityError::NonFinite { .. })
        ));
        assert!(matches!(
            p.isotropic_torque(Some(&[1.0, 0.0, 1.0])),
            Err(CapabilityError::BadWeight { joint: 1, .. })
        ));
        assert!(matches!(
            TorquePolytope::new().capacity_margin(&[], &[]),
            Err(CapabilityError::Empty)
        ));
    }
}
