//! Bounded tension distribution (Sec. II-B): the paper's algorithm and the exact closed form.
//!
//! Both methods search the same family of solutions (eq. 7),
//! f = α A τ + a t, with 0 < α ≤ 1 scaling the commanded torques and t the internal tension.
//! Writing f_i = a_i (α c_i + t) with c_i = (A τ)_i / a_i, lo_i = f_min / a_i and
//! hi_i = f_max / a_i, the bounds become lo_i ≤ α c_i + t ≤ hi_i — one division per tendon
//! folded into precomputed rows, so a call is a small mat-vec plus a few comparisons.
//! See `docs/algorithm.md` for the derivation and the proof that [`Method::Exact`] is always
//! in bounds when eq. 9 holds.

use crate::{
    BoundsError, DistributionError, FixedVector, MAX_JOINTS, MAX_TENDONS, TendonMap, TensionBounds,
    abs,
};

/// Torques whose largest magnitude exceeds this are normalised first so that A τ cannot
/// overflow (the result is the same; only α absorbs the scale).
const HUGE_TORQUE: f64 = 1e150;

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
    lo: [f64; MAX_TENDONS],
    hi: [f64; MAX_TENDONS],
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
        for (k, row) in map.a_matrix_raw().iter().enumerate().take(n + 1) {
            a[k] = map.a()[k];
            for j in 0..n {
                a_hat[k][j] = row[j] / a[k];
            }
        }
        let mut d = Self {
            n,
            a_hat,
            a,
            lo: [0.0; MAX_TENDONS],
            hi: [0.0; MAX_TENDONS],
            bounds,
            ratio: map.imbalance(),
            method,
        };
        d.store_bounds(bounds);
        Ok(d)
    }

    fn store_bounds(&mut self, bounds: TensionBounds) {
        for k in 0..=self.n {
            self.lo[k] = bounds.f_min() / self.a[k];
            self.hi[k] = bounds.f_max() / self.a[k];
        }
        self.bounds = bounds;
    }

    /// Replaces the bounds (no allocation).
    ///
    /// # Errors
    /// [`BoundsError::BelowExistenceBound`] when they violate eq. 9; the old bounds stay.
    pub fn set_bounds(&mut self, bounds: TensionBounds) -> Result<(), BoundsError> {
        let required = bounds.f_min() * self.ratio;
        if bounds.f_max() < required * (1.0 - 4.0 * f64::EPSILON) {
            return Err(BoundsError::BelowExistenceBound {
                f_min: bounds.f_min(),
                f_max: bounds.f_max(),
                required,
                ratio: self.ratio,
            });
        }
        self.store_bounds(bounds);
        Ok(())
    }

    /// Replaces the method.
    pub fn set_method(&mut self, method: Method) {
        self.method = method;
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
        let n = self.n;
        if tau.len() != n {
            return Err(DistributionError::WrongTorqueCount {
                expected: n,
                got: tau.len(),
            });
        }
        let mut largest = 0.0_f64;
        for (joint, &value) in tau.iter().enumerate() {
            if !value.is_finite() {
                return Err(DistributionError::NonFiniteTorque { joint, value });
            }
            largest = largest.max(abs(value));
        }
        // Normalise huge torques so that Â τ cannot overflow: c' = Â (τ / s), α' = α s ≤ cap = s.
        let m = n + 1;
        let mut c = [0.0; MAX_TENDONS];
        let cap = if largest > HUGE_TORQUE {
            let mut unit = [0.0; MAX_JOINTS];
            for (u, &t) in unit.iter_mut().zip(tau) {
                *u = t / largest;
            }
            self.normalised_torques(&unit[..n], &mut c[..m]);
            largest
        } else {
            self.normalised_torques(tau, &mut c[..m]);
            1.0
        };
        Ok(match self.method {
            Method::Exact => self.exact(&c, cap),
            Method::Paper { iterations } => self.paper(&c, cap, iterations),
        })
    }

    /// c = Â τ, i.e. c_i = (A τ)_i / a_i.
    #[inline(always)]
    fn normalised_torques(&self, tau: &[f64], c: &mut [f64]) {
        for (ck, row) in c.iter_mut().zip(&self.a_hat) {
            *ck = row[..tau.len()]
                .iter()
                .zip(tau)
                .map(|(a, t)| a * t)
                .sum::<f64>();
        }
    }

    /// t = max_i (lo_i − α c_i): the least internal tension that keeps every f_i ≥ f_min
    /// (eq. 5 in normalised form).
    #[inline(always)]
    fn least_internal(&self, c: &[f64; MAX_TENDONS], alpha: f64) -> f64 {
        let m = self.n + 1;
        self.lo[..m]
            .iter()
            .zip(&c[..m])
            .map(|(lo, c)| lo - alpha * c)
            .fold(f64::NEG_INFINITY, f64::max)
    }

    #[inline(always)]
    fn assemble(
        &self,
        c: &[f64; MAX_TENDONS],
        alpha_prime: f64,
        t: f64,
        cap: f64,
        clamp: bool,
    ) -> Distribution {
        let m = self.n + 1;
        let mut tensions = FixedVector::zeros(m);
        let (f_min, f_max) = (self.bounds.f_min(), self.bounds.f_max());
        for ((f, a), c) in tensions.iter_mut().zip(&self.a[..m]).zip(&c[..m]) {
            let v = a * (alpha_prime * c + t);
            *f = if clamp { v.clamp(f_min, f_max) } else { v };
        }
        Distribution {
            tensions,
            alpha: alpha_prime / cap,
            internal: t,
            method: self.method,
            scaled_solutions: 0,
            fallback: false,
        }
    }

    /// The exact optimum: α' = min(cap, min over pairs with c_h > c_l of
    /// (hi_h − lo_l) / (c_h − c_l)), then t = max_i (lo_i − α' c_i).
    fn exact(&self, c: &[f64; MAX_TENDONS], cap: f64) -> Distribution {
        let m = self.n + 1;
        if cap == 1.0 {
            // Fast path: does the initial solution (α = 1) fit?
            let mut low = f64::NEG_INFINITY;
            let mut high = f64::INFINITY;
            for k in 0..m {
                low = low.max(self.lo[k] - c[k]);
                high = high.min(self.hi[k] - c[k]);
            }
            if low <= high {
                return self.assemble(c, 1.0, low, 1.0, true);
            }
        }
        // Smallest ratio num / den over the pairs, compared by cross-multiplication.
        let (mut num, mut den) = (cap, 1.0);
        for l in 0..m {
            for h in 0..m {
                let dc = c[h] - c[l];
                if dc > 0.0 {
                    let gap = self.hi[h] - self.lo[l];
                    if gap * den < num * dc {
                        num = gap;
                        den = dc;
                    }
                }
            }
        }
        let alpha_prime = num / den;
        let t = self.least_internal(c, alpha_prime);
        let mut out = self.assemble(c, alpha_prime, t, cap, true);
        out.scaled_solutions = u8::from(out.alpha < 1.0);
        out
    }

    /// Sec. II-B, steps 1–5, in the normalised form of eq. 8:
    /// α = (hi_h − lo_l) / (c_h − c_l), t = lo_l − α c_l, identical to eq. 8 divided through
    /// by a_l a_h (d = a_l a_h (c_l − c_h)).
    fn paper(&self, c: &[f64; MAX_TENDONS], cap: f64, iterations: u8) -> Distribution {
        let m = self.n + 1;
        let (f_min, f_max) = (self.bounds.f_min(), self.bounds.f_max());
        // Exit tests allow rounding (1e-12 f_max), so an exactly-solved bound does not count
        // as exceeded.
        let slack = EXIT_TOLERANCE * f_max;
        // Step 1: the initial solution (eqs. 5–6) at α' = cap, evaluated as f⁰ / cap so that
        // it stays finite for normalised huge torques (for cap = 1 it is f⁰ itself).
        let u = self.lo[..m]
            .iter()
            .zip(&c[..m])
            .map(|(lo, c)| lo / cap - c)
            .fold(f64::NEG_INFINITY, f64::max);
        let mut keys = [0.0; MAX_TENDONS];
        for ((k, a), c) in keys[..m].iter_mut().zip(&self.a[..m]).zip(&c[..m]) {
            *k = a * (c + u);
        }
        // Step 2: extremes. Step 3: exit if the highest tension fits.
        let (mut l, mut h) = extremes(&keys[..m]);
        if keys[h] <= (f_max + slack) / cap {
            return self.assemble(c, cap, cap * u, cap, false);
        }
        let mut solutions = 0u8;
        loop {
            // Eq. 8 (normalised). Guard: d = a_l a_h (c_l − c_h) must be negative and α' in
            // (0, cap]; eq. 9 guarantees both, so only rounding can trip this.
            let dc = c[h] - c[l];
            let alpha_prime = (self.hi[h] - self.lo[l]) / dc;
            if !(dc > 0.0 && alpha_prime > 0.0 && alpha_prime <= cap) {
                let mut exact = self.exact(c, cap);
                exact.method = self.method;
                exact.fallback = true;
                exact.scaled_solutions = solutions + 1;
                return exact;
            }
            let t = self.lo[l] - alpha_prime * c[l];
            let mut f = self.assemble(c, alpha_prime, t, cap, false);
            solutions += 1;
            f.scaled_solutions = solutions;
            if solutions > iterations {
                return f;
            }
            // Step 4: re-assign the extremes. Step 5: exit if both fit.
            (l, h) = extremes(&f.tensions[..m]);
            if f.tensions[h] <= f_max + slack && f.tensions[l] >= f_min - slack {
                return f;
            }
        }
    }
}

/// Indices of the lowest and highest entries (first of equals).
#[inline(always)]
fn extremes(f: &[f64]) -> (usize, usize) {
    let (mut l, mut h) = (0, 0);
    for (k, &v) in f.iter().enumerate().skip(1) {
        if v < f[l] {
            l = k;
        }
        if v > f[h] {
            h = k;
        }
    }
    (l, h)
}
