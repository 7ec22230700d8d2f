//! Bounded tension distribution (Sec. II-B): the paper's algorithm and the exact closed form.
//!
//! Both methods search the same family of solutions (eq. 7),
//! f = α A τ + a t, with 0 < α ≤ 1 scaling the commanded torques and t the internal tension.
//! Writing f_i = a_i (α c_i + t) with c_i = (A τ)_i / a_i, lo_i = f_min / a_i and
//! hi_i = f_max / a_i, the bounds become lo_i ≤ α c_i + t ≤ hi_i — one division per tendon
//! folded into precomputed rows, so a call is a small mat-vec plus a few comparisons.
//! See `docs/algorithm.md` for the derivation and the proof that [`Method::Exact`] is always
//! in bounds when eq. 9 holds.

use core::hint::select_unpredictable;

use crate::{
    BatchError, BoundsError, DistributionError, FixedVector, MAX_JOINTS, MAX_TENDONS, TendonMap,
    TensionBounds, abs,
};

/// Torques whose largest magnitude exceeds this are normalised first so that A τ cannot
/// overflow (the result is the same; only α absorbs the scale).
const HUGE_TORQUE: f64 = 1e150;

/// The most tendon pairs of a map: M (M − 1) / 2 for M = [`MAX_TENDONS`].
const MAX_PAIRS: usize = MAX_TENDONS * (MAX_TENDONS - 1) / 2;

/// Relative slack (× f_max) in the paper's exit tests, so that rounding in eq. 8 does not
/// trigger a needless iteration.
pub const EXIT_TOLERANCE: f64 = 1e-12;

/// How the tensions are distributed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum Method {
    /// The exact optimum over f = α A τ + a t: maximise α ∈ (0, 1], then minimise t.
    /// Closed form, no LP solver, no open iteration; always within bounds when eq. 9 holds,
    /// for any finger. The default.
    #[default]
    Exact,
    /// The paper's algorithm (Sec. II-B, steps 1–5): the initial solution (eqs. 5–6), then up
    /// to `1 + iterations` scaled solutions (eqs. 7–8). `iterations: 1` is the paper's cap;
    /// `iterations: 0` stops after the first scaled solution. It may leave the bounds slightly
    /// for an unbalanced finger with f_min > 0 (Sec. II-C).
    Paper {
        /// Re-solves of eq. 8 after the first scaled solution.
        iterations: u8,
    },
}

impl Method {
    /// The paper's algorithm with its cap of one iteration.
    pub const PAPER: Method = Method::Paper { iterations: 1 };

    /// A short name: `"exact"` or `"paper"`.
    pub fn name(&self) -> &'static str {
        match self {
            Method::Exact => "exact",
            Method::Paper { .. } => "paper",
        }
    }
}

/// The result of one distribution: tensions, α, t and how they were obtained.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Distribution {
    tensions: FixedVector,
    /// The torque scale α ∈ (0, 1] of eq. 7: the torques actually produced are α τ.
    pub alpha: f64,
    /// The internal tension t of eq. 2 (t = W f).
    pub internal: f64,
    /// The method that produced it.
    pub method: Method,
    /// Scaled solutions (eq. 8) computed: 0 when the initial solution fits. For
    /// [`Method::Exact`], 1 whenever scaling was needed.
    pub scaled_solutions: u8,
    /// [`Method::Paper`] only: eq. 8 was degenerate (d ≥ 0 after an iteration re-assigned l
    /// and h), so the exact solution was returned instead.
    pub fallback: bool,
}

impl Distribution {
    /// The n + 1 tendon tensions, N.
    pub fn tensions(&self) -> &[f64] {
        &self.tensions
    }

    /// Whether the torques were scaled down (α < 1).
    pub fn scaled(&self) -> bool {
        self.alpha < 1.0
    }

    /// An empty result for `tendons` tendons (all zero, α = 1), e.g. to initialise a buffer.
    pub fn zeroed(tendons: usize) -> Self {
        Self {
            tensions: FixedVector::zeros(tendons),
            alpha: 1.0,
            internal: 0.0,
            method: Method::Exact,
            scaled_solutions: 0,
            fallback: false,
        }
    }
}

/// A tendon map with bounds and a method, ready to distribute torques in real time.
///
/// Built once with [`TensionDistributor::new`] (which checks eq. 9); bounds and method can be
/// changed later without allocation. [`distribute`](Self::distribute) reads only.
#[derive(Debug, Clone, PartialEq)]
pub struct TensionDistributor {
    n: usize,
    /// Rows of A divided by a_i: c = Â τ.
    a_hat: [[f64; MAX_JOINTS]; MAX_TENDONS],
    a: [f64; MAX_TENDONS],
    /// 1 / a_k.
    inv_a: [f64; MAX_TENDONS],
    lo: [f64; MAX_TENDONS],
    hi: [f64; MAX_TENDONS],
    /// The numerators of the pair limits on α, pair by pair (see [`PairGaps`]).
    gaps: PairGaps,
    bounds: TensionBounds,
    ratio: f64,
    method: Method,
}

impl TensionDistributor {
    /// Pairs `map` with `bounds` and `method`.
    ///
    /// # Errors
    /// [`BoundsError::BelowExistenceBound`] when f_max < f_min · max a / min a (eq. 9).
    pub fn new(
        map: &TendonMap,
        bounds: TensionBounds,
        method: Method,
    ) -> Result<Self, BoundsError> {
        map.check_bounds(&bounds)?;
        let n = map.joints();
        let mut a_hat = [[0.0; MAX_JOINTS]; MAX_TENDONS];
        let mut a = [0.0; MAX_TENDONS];
        let mut inv_a = [0.0; MAX_TENDONS];
        for (k, row) in map.a_matrix_raw().iter().enumerate().take(n + 1) {
            a[k] = map.a()[k];
            inv_a[k] = 1.0 / a[k];
            for j in 0..n {
                a_hat[k][j] = row[j] / a[k];
            }
        }
        let mut d = Self {
            n,
            a_hat,
            a,
            inv_a,
            lo: [0.0; MAX_TENDONS],
            hi: [0.0; MAX_TENDONS],
            gaps: PairGaps::ZERO,
            bounds,
            ratio: map.imbalance(),
            method,
        };
        d.store_bounds(bounds);
        Ok(d)
    }

    /// Replaces the tendon map by `map` (same number of joints), for a finger whose R changes
    /// with the posture: re-derives the precomputed rows and checks eq. 9 at this map. No
    /// allocation; O(n²) work.
    ///
    /// # Errors
    /// [`BoundsError::BelowExistenceBound`] when the bounds in force violate eq. 9 for `map`;
    /// the distributor is then unchanged. A map with another number of joints is refused the
    /// same way (with a ratio of infinity), as no bounds fit it.
    pub fn set_map(&mut self, map: &TendonMap) -> Result<(), BoundsError> {
        if map.joints() != self.n {
            return Err(BoundsError::BelowExistenceBound {
                f_min: self.bounds.f_min(),
                f_max: self.bounds.f_max(),
                required: f64::INFINITY,
                ratio: f64::INFINITY,
            });
        }
        match self.n {
            1 => self.set_map_sized::<1, 2>(map),
            2 => self.set_map_sized::<2, 3>(map),
            3 => self.set_map_sized::<3, 4>(map),
            4 => self.set_map_sized::<4, 5>(map),
            5 => self.set_map_sized::<5, 6>(map),
            6 => self.set_map_sized::<6, 7>(map),
            7 => self.set_map_sized::<7, 8>(map),
            _ => self.set_map_sized::<8, 9>(map),
        }
    }

    /// [`set_map`](Self::set_map) for n = N joints, M = N + 1 tendons (loops the compiler
    /// unrolls; a guided finger calls it every tick).
    #[inline(always)]
    fn set_map_sized<const N: usize, const M: usize>(
        &mut self,
        map: &TendonMap,
    ) -> Result<(), BoundsError> {
        let a_vec = map.a_vector_raw();
        let ratio = crate::tendon_map::imbalance_of(&a_vec[..M]);
        self.bounds.check_existence(ratio)?;
        let (f_min, f_max) = (self.bounds.f_min(), self.bounds.f_max());
        let rows = map.a_matrix_raw();
        // One division per tendon; the rows, bounds and gaps by multiplication.
        for k in 0..M {
            let a = a_vec[k];
            let inv = 1.0 / a;
            self.a[k] = a;
            self.inv_a[k] = inv;
            for j in 0..N {
                self.a_hat[k][j] = rows[k][j] * inv;
            }
            self.lo[k] = f_min * inv;
            self.hi[k] = f_max * inv;
        }
        self.gaps.store(&self.lo, &self.hi, M);
        self.ratio = ratio;
        Ok(())
    }

    fn store_bounds(&mut self, bounds: TensionBounds) {
        for k in 0..=self.n {
            self.lo[k] = bounds.f_min() / self.a[k];
            self.hi[k] = bounds.f_max() / self.a[k];
        }
        self.gaps.store(&self.lo, &self.hi, self.n + 1);
        self.bounds = bounds;
    }

    /// Replaces the bounds (no allocation).
    ///
    /// # Errors
    /// [`BoundsError::BelowExistenceBound`] when they violate eq. 9; the old bounds stay.
    pub fn set_bounds(&mut self, bounds: TensionBounds) -> Result<(), BoundsError> {
        bounds.check_existence(self.ratio)?;
        self.store_bounds(bounds);
        Ok(())
    }

    /// Replaces the method.
    pub fn set_method(&mut self, method: Method) {
        self.method = method;
    }

    /// 1 / a_k for each tendon (n + 1 entries; a = W⁺ of the map in force, all positive).
    #[inline]
    pub fn inverse_a(&self) -> &[f64] {
        &self.inv_a[..self.n + 1]
    }

    /// The bounds in force.
    pub fn bounds(&self) -> TensionBounds {
        self.bounds
    }

    /// The method in force.
    pub fn method(&self) -> Method {
        self.method
    }

    /// Number of joints n.
    pub fn joints(&self) -> usize {
        self.n
    }

    /// Distributes joint torques `tau` (n values, N·m) to n + 1 tensions within the bounds.
    ///
    /// Never allocates, never panics, never returns NaN.
    ///
    /// # Errors
    /// Wrong torque count or a non-finite torque.
    pub fn distribute(&self, tau: &[f64]) -> Result<Distribution, DistributionError> {
        let mut out = Distribution::zeroed(self.n + 1);
        self.distribute_into(tau, &mut out)?;
        Ok(out)
    }

    /// [`distribute`](Self::distribute) into a caller-owned result, which avoids moving the
    /// result on return; the form for tight loops. On error `out` is left unchanged.
    ///
    /// # Errors
    /// Wrong torque count or a non-finite torque.
    pub fn distribute_into(
        &self,
        tau: &[f64],
        out: &mut Distribution,
    ) -> Result<(), DistributionError> {
        if tau.len() != self.n {
            return Err(DistributionError::WrongTorqueCount {
                expected: self.n,
                got: tau.len(),
            });
        }
        // One monomorphised kernel per size: constant loop bounds, unrolled, no bounds checks.
        match self.n {
            1 => self.run::<1, 2, 1>(tau, out),
            2 => self.run::<2, 3, 3>(tau, out),
            3 => self.run::<3, 4, 6>(tau, out),
            4 => self.run::<4, 5, 10>(tau, out),
            5 => self.run::<5, 6, 15>(tau, out),
            6 => self.run::<6, 7, 21>(tau, out),
            7 => self.run::<7, 8, 28>(tau, out),
            _ => self.run::<8, 9, 36>(tau, out),
        }
    }

    /// Distributes a batch of torque vectors: row r of `taus` (row-major, n torques a row,
    /// N·m) into row r of `tensions` (n + 1 a row, N), `alpha[r]` and `internal[r]` (the
    /// [`Distribution`]'s `alpha` and `internal` of that row), each row bit for bit what
    /// [`distribute_into`](Self::distribute_into) gives. The kernel is picked for n once for
    /// all rows and writes straight into the caller's slices: the form for large batches
    /// (Python's `distribute_batch` runs it per task). Never allocates, never panics.
    ///
    /// # Errors
    /// [`BatchError::Shape`] when the four lengths do not make the same number of whole
    /// rows (nothing is written); [`BatchError::Row`] with the first row whose torques are
    /// not finite (the rows before it are written, the rest are not).
    pub fn distribute_rows(
        &self,
        taus: &[f64],
        tensions: &mut [f64],
        alpha: &mut [f64],
        internal: &mut [f64],
    ) -> Result<(), BatchError> {
        let (n, rows) = (self.n, alpha.len());
        if taus.len() != rows * n || tensions.len() != rows * (n + 1) || internal.len() != rows {
            return Err(BatchError::Shape {
                joints: n,
                taus: taus.len(),
                tensions: tensions.len(),
                alpha: alpha.len(),
                internal: internal.len(),
            });
        }
        match n {
            1 => self.rows::<1, 2, 1>(taus, tensions, alpha, internal),
            2 => self.rows::<2, 3, 3>(taus, tensions, alpha, internal),
            3 => self.rows::<3, 4, 6>(taus, tensions, alpha, internal),
            4 => self.rows::<4, 5, 10>(taus, tensions, alpha, internal),
            5 => self.rows::<5, 6, 15>(taus, tensions, alpha, internal),
            6 => self.rows::<6, 7, 21>(taus, tensions, alpha, internal),
            7 => self.rows::<7, 8, 28>(taus, tensions, alpha, internal),
            _ => self.rows::<8, 9, 36>(taus, tensions, alpha, internal),
        }
    }

    /// [`distribute_rows`](Self::distribute_rows) for n = N (the lengths already checked).
    #[inline(always)]
    fn rows<const N: usize, const M: usize, const P: usize>(
        &self,
        taus: &[f64],
        tensions: &mut [f64],
        alpha: &mut [f64],
        internal: &mut [f64],
    ) -> Result<(), BatchError> {
        let rows = taus
            .chunks_exact(N)
            .zip(tensions.chunks_exact_mut(M))
            .zip(alpha.iter_mut().zip(internal.iter_mut()));
        for (row, ((tau, f), (a, t))) in rows.enumerate() {
            let (Some(tau), Some(f)) = (tau.first_chunk::<N>(), f.first_chunk_mut::<M>()) else {
                continue; // chunks_exact: never taken
            };
            let s = self
                .solve::<N, M, P>(tau)
                .map_err(|error| BatchError::Row { row, error })?;
            *f = s.tensions;
            *a = s.alpha;
            *t = s.internal;
        }
        Ok(())
    }

    /// [`distribute_into`](Self::distribute_into) for n = N.
    #[inline(never)]
    fn run<const N: usize, const M: usize, const P: usize>(
        &self,
        tau: &[f64],
        out: &mut Distribution,
    ) -> Result<(), DistributionError> {
        let Some(tau) = tau.first_chunk::<N>() else {
            return Err(DistributionError::WrongTorqueCount {
                expected: self.n,
                got: tau.len(),
            });
        };
        let s = self.solve::<N, M, P>(tau)?;
        out.tensions.set(&s.tensions);
        out.alpha = s.alpha;
        out.internal = s.internal;
        out.method = self.method;
        out.scaled_solutions = s.solutions;
        out.fallback = s.fallback;
        Ok(())
    }

    /// The kernel for n = N joints, M = N + 1 tendons and P = M (M − 1) / 2 tendon pairs.
    #[inline(always)]
    fn solve<const N: usize, const M: usize, const P: usize>(
        &self,
        tau: &[f64; N],
    ) -> Result<Solved<M>, DistributionError> {
        let (Some(lo), Some(hi), Some(a)) = (
            self.lo.first_chunk::<M>(),
            self.hi.first_chunk::<M>(),
            self.a.first_chunk::<M>(),
        ) else {
            return Err(DistributionError::WrongTorqueCount {
                expected: self.n,
                got: tau.len(),
            });
        };
        // One test for the usual case: Σ |τ_j| ≤ HUGE_TORQUE holds only for finite torques
        // (a NaN or infinite one makes the sum NaN or infinite), and then no torque needs
        // normalising. Anything else takes the general path, out of line.
        let mut sum = abs(tau[0]);
        for &value in &tau[1..] {
            sum += abs(value);
        }
        if sum <= HUGE_TORQUE {
            Ok(self.solve_unit::<N, M, P>(tau, 1.0, lo, hi, a))
        } else {
            self.solve_general::<N, M, P>(tau, lo, hi, a)
        }
    }

    /// [`solve`](Self::solve) for torques that are not finite or may need normalising: names a
    /// non-finite torque, else normalises huge ones (c' = Â (τ / s), α' = α s ≤ cap = s).
    #[inline(never)]
    #[cold]
    fn solve_general<const N: usize, const M: usize, const P: usize>(
        &self,
        tau: &[f64; N],
        lo: &[f64; M],
        hi: &[f64; M],
        a: &[f64; M],
    ) -> Result<Solved<M>, DistributionError> {
        if let Some((joint, &value)) = tau.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(DistributionError::NonFiniteTorque { joint, value });
        }
        let mut largest = abs(tau[0]);
        for &value in &tau[1..] {
            largest = larger(largest, abs(value));
        }
        if largest > HUGE_TORQUE {
            let mut unit = *tau;
            unit.iter_mut().for_each(|t| *t /= largest);
            Ok(self.solve_unit::<N, M, P>(&unit, largest, lo, hi, a))
        } else {
            Ok(self.solve_unit::<N, M, P>(tau, 1.0, lo, hi, a))
        }
    }

    /// The kernel proper, for finite torques `unit` = τ / cap (cap = 1 unless they were
    /// normalised).
    #[inline(always)]
    fn solve_unit<const N: usize, const M: usize, const P: usize>(
        &self,
        unit: &[f64; N],
        cap: f64,
        lo: &[f64; M],
        hi: &[f64; M],
        a: &[f64; M],
    ) -> Solved<M> {
        // c = Â τ, started from the first product rather than 0 (one add fewer on the
        // kernel's longest chain; the same value, but for the sign of a zero).
        let mut c = [0.0; M];
        for (ck, row) in c.iter_mut().zip(&self.a_hat) {
            let mut acc = row[0] * unit[0];
            for j in 1..N {
                acc += row[j] * unit[j];
            }
            *ck = acc;
        }
        let (f_min, f_max) = (self.bounds.f_min(), self.bounds.f_max());
        let (alpha_prime, t, solutions, fallback, clamp) = match self.method {
            Method::Exact => {
                let (alpha_prime, t) = exact_kernel::<M, P>(&c, lo, hi, &self.gaps, cap);
                (alpha_prime, t, u8::from(alpha_prime < cap), false, true)
            }
            Method::Paper { iterations } => {
                let p =
                    paper_kernel::<M, P>(&c, lo, hi, a, &self.gaps, cap, f_min, f_max, iterations);
                (
                    p.alpha_prime,
                    p.internal,
                    p.solutions,
                    p.fallback,
                    p.fallback,
                )
            }
        };
        let mut f = [0.0; M];
        for k in 0..M {
            let v = a[k] * (alpha_prime * c[k] + t);
            f[k] = if clamp { clamp_to(v, f_min, f_max) } else { v };
        }
        Solved {
            tensions: f,
            alpha: if cap == 1.0 {
                alpha_prime
            } else {
                alpha_prime / cap
            },
            internal: t,
            solutions,
            fallback,
        }
    }
}

/// The numerators of the exact method's pair limits, stored pair by pair so that the kernel
/// reads them as contiguous vectors: for the p-th pair (i, j), i < j, in the order
/// (0, 1), (0, 2), …, (1, 2), …, `rising[p]` = hi_j − lo_i is the numerator when c_j > c_i
/// and `falling[p]` = hi_i − lo_j the one when c_j < c_i (both ≥ 0 by eq. 9).
#[derive(Debug, Clone, PartialEq)]
struct PairGaps {
    rising: [f64; MAX_PAIRS],
    falling: [f64; MAX_PAIRS],
}

impl PairGaps {
    const ZERO: Self = Self {
        rising: [0.0; MAX_PAIRS],
        falling: [0.0; MAX_PAIRS],
    };

    /// Derives the gaps of the first `m` tendons from their normalised bounds.
    #[inline(always)]
    fn store(&mut self, lo: &[f64; MAX_TENDONS], hi: &[f64; MAX_TENDONS], m: usize) {
        let mut p = 0;
        for i in 0..m {
            for j in i + 1..m {
                // Never below 0 (eq. 9 makes them ≥ 0 but for rounding): a limit is then ≥ 0
                // and α* needs no clamp at 0.
                self.rising[p] = larger(hi[j] - lo[i], 0.0);
                self.falling[p] = larger(hi[i] - lo[j], 0.0);
                p += 1;
            }
        }
    }
}

/// One solved torque vector of [`TensionDistributor::solve`] (what a [`Distribution`] holds,
/// but for the method).
struct Solved<const M: usize> {
    tensions: [f64; M],
    alpha: f64,
    internal: f64,
    solutions: u8,
    fallback: bool,
}

/// t = max_i (lo_i − α c_i): the least internal tension that keeps every f_i ≥ f_min
/// (eq. 5 in normalised form).
#[inline(always)]
fn least_internal<const M: usize>(c: &[f64; M], lo: &[f64; M], alpha: f64) -> f64 {
    let mut t = [0.0; M];
    for k in 0..M {
        t[k] = lo[k] - alpha * c[k];
    }
    tree_max(t)
}

/// `v.clamp(lo, hi)`'s value (its tests in its order), without its check that lo ≤ hi.
#[inline(always)]
fn clamp_to(v: f64, lo: f64, hi: f64) -> f64 {
    let v = if v < lo { lo } else { v };
    if v > hi { hi } else { v }
}

/// The larger of `a` and `b`, for values that are never NaN: one `maxsd` (`f64::max` also
/// skips a NaN, at three more instructions).
#[inline(always)]
fn larger(a: f64, b: f64) -> f64 {
    if a > b { a } else { b }
}

/// The smaller of `a` and `b`, for values that are never NaN (see [`larger`]).
#[inline(always)]
fn smaller(a: f64, b: f64) -> f64 {
    if a < b { a } else { b }
}

/// The largest entry of `v` (never NaN), reduced as a balanced tree: ⌈log₂ P⌉ dependent
/// operations instead of P − 1 for a fold. The kernel's time is mostly such chains (c, the
/// pair limits, α, t, f), so the shorter chain is what makes it cheaper.
#[inline(always)]
fn tree_max<const P: usize>(v: [f64; P]) -> f64 {
    tree_reduce(v, larger)
}

/// The smallest entry of `v` (never NaN), as [`tree_max`].
#[inline(always)]
fn tree_min<const P: usize>(v: [f64; P]) -> f64 {
    tree_reduce(v, smaller)
}

/// The smallest of `v`'s entries and `extra` (never NaN), as one balanced tree over the
/// P + 1 values: one level fewer than [`tree_min`] followed by a comparison with `extra`
/// whenever P + 1 is not a power of two beyond P's.
#[inline(always)]
fn tree_min_with<const P: usize>(mut v: [f64; P], extra: f64) -> f64 {
    // The first level over w = v ++ [extra] (length P + 1): w_i against w_(P − i).
    let half = P.div_ceil(2);
    v[0] = smaller(v[0], extra);
    for i in 1..half {
        v[i] = smaller(v[i], v[P - i]);
    }
    // Left: v[..half], and w_half = v[half] when P + 1 is odd (P even).
    reduce_prefix(v, (P + 1).div_ceil(2), smaller)
}

/// `v` reduced by `pick` as a balanced tree (the first half against the mirrored second).
#[inline(always)]
fn tree_reduce<const P: usize>(v: [f64; P], pick: impl Fn(f64, f64) -> f64) -> f64 {
    reduce_prefix(v, P, pick)
}

/// `v[..len]` reduced by `pick` as a balanced tree (see [`tree_reduce`]).
#[inline(always)]
fn reduce_prefix<const P: usize>(
    mut v: [f64; P],
    mut len: usize,
    pick: impl Fn(f64, f64) -> f64,
) -> f64 {
    while len > 1 {
        let half = len / 2;
        for i in 0..half {
            v[i] = pick(v[i], v[len - 1 - i]);
        }
        len -= half;
    }
    v[0]
}

/// The exact optimum (α*, t): α* = min(cap, min over pairs (l, h) with c_h > c_l of
/// (hi_h − lo_l) / (c_h − c_l)) and t = max_i (lo_i − α* c_i), over the P = M (M − 1) / 2
/// pairs.
///
/// The numerators are precomputed with the bounds, pair by pair ([`PairGaps`], ≥ 0). Each
/// unordered pair {i, j} gives one limit, for whichever of its two orderings has c_h > c_l:
/// with d = c_j − c_i it is `rising` / |d| for d > 0 and `falling` / |d| for d < 0 (the
/// numerator picked by a select, one division and no multiplication; the other ordering's
/// ratio is ≤ 0 and constrains nothing). A pair with d = 0 constrains nothing (its g / 0
/// would be +∞ or NaN) and gives `cap`. So the loop has no data-dependent branch: P selects
/// of values (`select_unpredictable`: LLVM otherwise selects the address and loads through
/// it, a longer chain) and divisions, then the minimum of the limits (and of the bounds' fit
/// test, and t) as balanced trees of numbers, all ≥ 0 since the gaps are.
#[inline(always)]
fn exact_kernel<const M: usize, const P: usize>(
    c: &[f64; M],
    lo: &[f64; M],
    hi: &[f64; M],
    gaps: &PairGaps,
    cap: f64,
) -> (f64, f64) {
    const { assert!(P == M * (M - 1) / 2) };
    // Does the initial solution (α' = cap) fit?
    let (mut low, mut high) = ([0.0; M], [0.0; M]);
    for k in 0..M {
        let ac = cap * c[k];
        low[k] = lo[k] - ac;
        high[k] = hi[k] - ac;
    }
    let low = tree_max(low);
    if low <= tree_min(high) {
        return (cap, low);
    }
    let (Some(rising), Some(falling)) = (
        gaps.rising.first_chunk::<P>(),
        gaps.falling.first_chunk::<P>(),
    ) else {
        return (cap, low); // P ≤ MAX_PAIRS: never taken
    };
    let mut dc = [0.0; P];
    let mut p = 0;
    for i in 0..M {
        for j in i + 1..M {
            dc[p] = c[j] - c[i];
            p += 1;
        }
    }
    let mut limits = [0.0; P];
    for p in 0..P {
        let g = select_unpredictable(dc[p] > 0.0, rising[p], falling[p]);
        let limit = g / dc[p].abs();
        limits[p] = if dc[p] != 0.0 { limit } else { cap };
    }
    let alpha = tree_min_with(limits, cap);
    (alpha, least_internal(c, lo, alpha))
}

/// What the paper's algorithm settled on.
struct PaperOutcome {
    alpha_prime: f64,
    internal: f64,
    solutions: u8,
    fallback: bool,
}

/// Sec. II-B, steps 1–5, in the normalised form of eq. 8:
/// α = (hi_h − lo_l) / (c_h − c_l), t = lo_l − α c_l, identical to eq. 8 divided through by
/// a_l a_h (d = a_l a_h (c_l − c_h)). Extremes are chosen by tension, as in the paper.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn paper_kernel<const M: usize, const P: usize>(
    c: &[f64; M],
    lo: &[f64; M],
    hi: &[f64; M],
    a: &[f64; M],
    gaps: &PairGaps,
    cap: f64,
    f_min: f64,
    f_max: f64,
    iterations: u8,
) -> PaperOutcome {
    // Exit tests allow rounding (1e-12 f_max), so an exactly-solved bound does not count as
    // exceeded.
    let slack = EXIT_TOLERANCE * f_max;
    // Step 1: the initial solution (eqs. 5–6) at α' = cap, evaluated as f⁰ / cap so that it
    // stays finite for normalised huge torques (for cap = 1 it is f⁰ itself).
    // (lo / cap is lo itself for cap = 1, the usual case: no division then.) A tree, as in
    // `exact_kernel`; no entry is NaN (lo, c finite, cap ≥ 1).
    let mut u = [0.0; M];
    for k in 0..M {
        let lo_k = if cap == 1.0 { lo[k] } else { lo[k] / cap };
        u[k] = lo_k - c[k];
    }
    let u = tree_max(u);
    let mut f = [0.0; M];
    for k in 0..M {
        f[k] = a[k] * (c[k] + u);
    }
    // Step 2: extremes. Step 3: exit if the highest tension fits.
    let (mut l, mut h, _, f_h) = extremes(&f);
    if f_h <= (f_max + slack) / cap {
        return PaperOutcome {
            alpha_prime: cap,
            internal: cap * u,
            solutions: 0,
            fallback: false,
        };
    }
    let mut solutions = 0u8;
    loop {
        // Eq. 8 (normalised). Guard: d = a_l a_h (c_l − c_h) must be negative and α' in
        // (0, cap]; eq. 9 guarantees both, so only rounding can trip this.
        let dc = c[h] - c[l];
        let alpha_prime = (hi[h] - lo[l]) / dc;
        if !(dc > 0.0 && alpha_prime > 0.0 && alpha_prime <= cap) {
            let (alpha_prime, internal) = exact_kernel::<M, P>(c, lo, hi, gaps, cap);
            return PaperOutcome {
                alpha_prime,
                internal,
                solutions: solutions + 1,
                fallback: true,
            };
        }
        let t = lo[l] - alpha_prime * c[l];
        solutions += 1;
        if solutions > iterations {
            return PaperOutcome {
                alpha_prime,
                internal: t,
                solutions,
                fallback: false,
            };
        }
        // Step 4: re-assign the extremes. Step 5: exit if both fit.
        for k in 0..M {
            f[k] = a[k] * (alpha_prime * c[k] + t);
        }
        let (f_l, f_h);
        (l, h, f_l, f_h) = extremes(&f);
        if f_h <= f_max + slack && f_l >= f_min - slack {
            return PaperOutcome {
                alpha_prime,
                internal: t,
                solutions,
                fallback: false,
            };
        }
    }
}

/// Indices of the lowest and highest entries (first of equals), and those entries. Branch-free: the running
/// extremes are kept in registers and chosen by selects, since which tendon is lowest or
/// highest changes from call to call (a branch per entry was mispredicted).
#[inline(always)]
fn extremes<const M: usize>(f: &[f64; M]) -> (usize, usize, f64, f64) {
    let (mut l, mut h) = (0, 0);
    let (mut f_l, mut f_h) = (f[0], f[0]);
    for k in 1..M {
        let v = f[k];
        let lower = v < f_l;
        l = if lower { k } else { l };
        f_l = if lower { v } else { f_l };
        let higher = v > f_h;
        h = if higher { k } else { h };
        f_h = if higher { v } else { f_h };
    }
    (l, h, f_l, f_h)
}

#[cfg(test)]
mod tests {
    use super::tree_min_with;

    /// Every value, `extra` included, is seen: with the smallest placed at each position in
    /// turn, the tree returns it, for each pair count of n = 1..8 joints.
    fn check<const P: usize>() {
        for at in 0..=P {
            let mut v = [0.0; P];
            for (i, x) in v.iter_mut().enumerate() {
                *x = 10.0 + i as f64;
            }
            let extra = if at == P { -1.0 } else { 50.0 };
            if at < P {
                v[at] = -1.0;
            }
            assert_eq!(tree_min_with(v, extra), -1.0, "P = {P}, smallest at {at}");
        }
    }

    #[test]
    fn tree_min_with_sees_every_value() {
        check::<1>();
        check::<3>();
        check::<6>();
        check::<10>();
        check::<15>();
        check::<21>();
        check::<28>();
        check::<36>();
    }
}
