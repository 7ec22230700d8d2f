//! The tendon map of one finger: R, W and the precomputed P⁻¹ = [A a] (eqs. 1–3).

#[cfg(feature = "std")]
use crate::FixedVector;
use crate::{BoundsError, MAX_JOINTS, MAX_TENDONS, ModelError, TensionBounds, abs};

/// Relative tolerance on the smallest singular value of R for full row rank.
pub const RANK_TOLERANCE: f64 = 1e-10;
/// Relative tolerance below which a null-vector entry counts as non-positive.
pub const POSITIVITY_TOLERANCE: f64 = 1e-9;
/// Relative tolerance on max a / min a − 1 below which a finger is balanced (eq. 11).
pub const BALANCE_TOLERANCE: f64 = 1e-9;
/// Allowed max |P·[A a] − I| for [`TendonMap::from_parts`].
pub const PARTS_TOLERANCE: f64 = 1e-8;

/// The validated, immutable tendon model of one finger (Sec. II-A).
///
/// * R ∈ ℝ^{n×(n+1)}: signed joint radii in metres; τ = R f (eq. 1).
/// * W ∈ ℝ^{n+1}: the internal-tension row, t = W f; by default the positive unit null
///   vector of R, which makes W orthogonal to R.
/// * P = [R; W] and its inverse P⁻¹ = [A a] (eq. 2), so that f = A τ + a t. When R Wᵀ = 0,
///   A = R⁺ and a = W⁺ (eq. 3).
///
/// Built once ([`TendonMap::new`], or [`TendonMap::from_parts`] without `std`); everything
/// afterwards only reads it. Storage is inline (no heap), sized for [`MAX_JOINTS`].
#[derive(Debug, Clone, PartialEq)]
pub struct TendonMap {
    n: usize,
    r: [[f64; MAX_TENDONS]; MAX_JOINTS],
    w: [f64; MAX_TENDONS],
    a_mat: [[f64; MAX_JOINTS]; MAX_TENDONS],
    a_vec: [f64; MAX_TENDONS],
    /// W was given (kept when R changes) rather than the unit null vector (re-derived).
    w_given: bool,
}

/// R stored inline: row i (joint), column k (tendon), metres.
pub type Radii = [[f64; MAX_TENDONS]; MAX_JOINTS];

/// Checks a joint count n: 1 to [`MAX_JOINTS`].
fn check_joint_count(n: usize) -> Result<(), ModelError> {
    if n == 0 {
        return Err(ModelError::NoJoints);
    }
    if n > MAX_JOINTS {
        return Err(ModelError::TooManyJoints {
            joints: n,
            max: MAX_JOINTS,
        });
    }
    Ok(())
}

/// Checks the shape and finiteness of R given as rows; returns n and the inline copy.
fn load_radii<Row: AsRef<[f64]>>(rows: &[Row]) -> Result<(usize, Radii), ModelError> {
    let n = rows.len();
    check_joint_count(n)?;
    let mut r = [[0.0; MAX_TENDONS]; MAX_JOINTS];
    for (i, row) in rows.iter().enumerate() {
        let row = row.as_ref();
        if row.len() != n + 1 {
            return Err(ModelError::WrongTendonCount {
                row: i,
                len: row.len(),
                joints: n,
                expected: n + 1,
            });
        }
        for (k, &v) in row.iter().enumerate() {
            if !v.is_finite() {
                return Err(ModelError::NonFiniteRadius {
                    row: i,
                    col: k,
                    value: v,
                });
            }
            r[i][k] = v;
        }
    }
    let largest = r.iter().flatten().fold(0.0_f64, |m, &x| m.max(abs(x)));
    if largest > 0.0 && !(MIN_RADIUS..=MAX_RADIUS).contains(&largest) {
        return Err(ModelError::RadiusScale {
            largest,
            min: MIN_RADIUS,
            max: MAX_RADIUS,
        });
    }
    Ok((n, r))
}

/// Smallest largest-radius of a tendon map, m (1 µm). A map whose radii are all smaller is no
/// finger, and its pseudoinverse (≈ 1/r) would overflow for any torque.
pub const MIN_RADIUS: f64 = 1e-6;
/// Largest radius of a tendon map, m (1 km: radii are metres, not millimetres).
pub const MAX_RADIUS: f64 = 1e3;

/// Checks the length and finiteness of W.
fn load_internal(w: &[f64], m: usize) -> Result<[f64; MAX_TENDONS], ModelError> {
    if w.len() != m {
        return Err(ModelError::WrongInternalLength {
            len: w.len(),
            expected: m,
        });
    }
    let mut out = [0.0; MAX_TENDONS];
    for (k, &v) in w.iter().enumerate() {
        if !v.is_finite() {
            return Err(ModelError::NonFiniteInternal { index: k, value: v });
        }
        out[k] = v;
    }
    Ok(out)
}

impl TendonMap {
    /// Builds and validates the map of a finger from R (one row per joint, n + 1 radii per row,
    /// metres) and an optional internal-tension row W (default: the positive unit null
    /// vector of R).
    ///
    /// Uses faer's SVD for the rank test, the null vector and R⁺; then
    /// a = n / (W·n) and A = R⁺ − a (W R⁺), which is P⁻¹ = [A a] for any admissible W and
    /// reduces to eq. 3 (A = R⁺, a = W⁺) when R Wᵀ = 0.
    ///
    /// # Errors
    /// A [`ModelError`] naming the offending row, entry or figure: wrong shape, non-finite
    /// values, rank deficiency (with the singular values), a null space that is not strictly
    /// positive (with the null vector), or a W that makes P singular or a non-positive.
    #[cfg(feature = "std")]
    pub fn new<Row: AsRef<[f64]>>(
        radii: &[Row],
        internal: Option<&[f64]>,
    ) -> Result<Self, ModelError> {
        let (n, r) = load_radii(radii)?;
        let m = n + 1;
        let rm = faer::Mat::<f64>::from_fn(n, m, |i, k| r[i][k]);
        let svd = rm.svd().map_err(|_| ModelError::SvdFailed)?;
        let s = svd.S().column_vector();
        let sigma_max = s[0];
        let sigma_min = s[n - 1];
        if !(sigma_max > 0.0) || sigma_min <= RANK_TOLERANCE * sigma_max {
            let mut sv = FixedVector::zeros(n);
            for i in 0..n {
                sv[i] = s[i];
            }
            return Err(ModelError::RankDeficient {
                singular_values: sv,
                tolerance: RANK_TOLERANCE,
            });
        }
        // The null space of a full-row-rank n × (n+1) matrix is the last right singular vector.
        let v = svd.V();
        let mut null = FixedVector::zeros(m);
        for k in 0..m {
            null[k] = v[(k, m - 1)];
        }
        if null.iter().sum::<f64>() < 0.0 {
            null.iter_mut().for_each(|x| *x = -*x);
        }
        let scale = null.iter().fold(0.0_f64, |acc, &x| acc.max(abs(x)));
        if let Some(tendon) = null.iter().position(|&x| x <= POSITIVITY_TOLERANCE * scale) {
            return Err(ModelError::NotTendonControllable {
                null_vector: null,
                tendon,
            });
        }
        let w = match internal {
            Some(w) => load_internal(w, m)?,
            None => {
                let mut w = [0.0; MAX_TENDONS];
                w[..m].copy_from_slice(&null);
                w
            }
        };
        let w_norm = w[..m].iter().map(|x| x * x).sum::<f64>().sqrt();
        let w_dot_null: f64 = w[..m].iter().zip(null.iter()).map(|(a, b)| a * b).sum();
        if abs(w_dot_null) <= 1e-12 * w_norm || w_norm == 0.0 {
            return Err(ModelError::SingularP { w_dot_null });
        }
        if w_dot_null < 0.0 {
            return Err(ModelError::NonPositiveInternal { w_dot_null });
        }
        let pinv = svd.pseudoinverse(); // m × n
        let mut a_vec = [0.0; MAX_TENDONS];
        for k in 0..m {
            a_vec[k] = null[k] / w_dot_null;
        }
        // W R⁺ (a row of n entries)
        let mut w_pinv = [0.0; MAX_JOINTS];
        for (j, wp) in w_pinv.iter_mut().enumerate().take(n) {
            *wp = (0..m).map(|k| w[k] * pinv[(k, j)]).sum();
        }
        let mut a_mat = [[0.0; MAX_JOINTS]; MAX_TENDONS];
        for k in 0..m {
            for j in 0..n {
                a_mat[k][j] = pinv[(k, j)] - a_vec[k] * w_pinv[j];
            }
        }
        Ok(Self {
            n,
            r,
            w,
            a_mat,
            a_vec,
            w_given: internal.is_some(),
        })
    }

    /// Assembles a map from parts precomputed elsewhere (e.g. on a host, for a `no_std`
    /// target): R (n rows of n + 1), W (n + 1), A ((n + 1) rows of n) and a (n + 1).
    ///
    /// Checks shapes, finiteness, a > 0 and that [A a] inverts P = [R; W] to within
    /// [`PARTS_TOLERANCE`]. Needs no SVD, so it is available without `std`.
    pub fn from_parts<RRow: AsRef<[f64]>, ARow: AsRef<[f64]>>(
        radii: &[RRow],
        internal: &[f64],
        a_matrix: &[ARow],
        a_column: &[f64],
    ) -> Result<Self, ModelError> {
        let (n, r) = load_radii(radii)?;
        let m = n + 1;
        let w = load_internal(internal, m)?;
        let mut a_mat = [[0.0; MAX_JOINTS]; MAX_TENDONS];
        let mut a_vec = [0.0; MAX_TENDONS];
        if a_matrix.len() != m || a_column.len() != m {
            return Err(ModelError::InconsistentParts {
                residual: f64::INFINITY,
                tolerance: PARTS_TOLERANCE,
            });
        }
        for k in 0..m {
            let row = a_matrix[k].as_ref();
            if row.len() != n {
                return Err(ModelError::InconsistentParts {
                    residual: f64::INFINITY,
                    tolerance: PARTS_TOLERANCE,
                });
            }
            for j in 0..n {
                if !row[j].is_finite() {
                    return Err(ModelError::InvalidPart {
                        what: "A",
                        index: k * n + j,
                        value: row[j],
                    });
                }
                a_mat[k][j] = row[j];
            }
            let v = a_column[k];
            if !(v.is_finite() && v > 0.0) {
                return Err(ModelError::InvalidPart {
                    what: "a",
                    index: k,
                    value: v,
                });
            }
            a_vec[k] = v;
        }
        let map = Self {
            n,
            r,
            w,
            a_mat,
            a_vec,
            w_given: true,
        };
        let residual = map.inverse_residual();
        if !(residual <= PARTS_TOLERANCE) {
            return Err(ModelError::InconsistentParts {
                residual,
                tolerance: PARTS_TOLERANCE,
            });
        }
        Ok(map)
    }

    /// Builds a map from R (`n` rows of `radii`, n + 1 columns) in closed form, without an SVD
    /// or an allocator (so also without `std`): the null vector from the signed minors of R,
    /// R⁺ from a Cholesky factorisation of R Rᵀ (`closed_form`, `docs/algorithm.md`). `internal`
    /// is W (n + 1 entries) or `None` for the unit null vector.
    ///
    /// # Errors
    /// As [`TendonMap::new`], with [`ModelError::NearlySingular`] for a rank-deficient R.
    pub fn from_radii(
        n: usize,
        radii: &Radii,
        internal: Option<&[f64]>,
    ) -> Result<Self, ModelError> {
        check_joint_count(n)?;
        let w = internal.map(|w| load_internal(w, n + 1)).transpose()?;
        let mut map = Self {
            n,
            r: [[0.0; MAX_TENDONS]; MAX_JOINTS],
            w: w.unwrap_or([0.0; MAX_TENDONS]),
            a_mat: [[0.0; MAX_JOINTS]; MAX_TENDONS],
            a_vec: [0.0; MAX_TENDONS],
            w_given: w.is_some(),
        };
        map.set_radii(radii)?;
        Ok(map)
    }

    /// Replaces R by `radii` (its first n rows and n + 1 columns; the rest is ignored) and
    /// recomputes P⁻¹ = [A a] in closed form: the real-time update of a finger whose moment
    /// arms change with the posture. W is kept if it was given, and otherwise re-derived as
    /// the unit null vector of the new R. Never allocates; on error the map is unchanged.
    ///
    /// # Errors
    /// A non-finite radius, a rank-deficient R ([`ModelError::NearlySingular`]), a null
    /// vector that is not strictly positive, or a given W that makes P singular.
    pub fn set_radii(&mut self, radii: &Radii) -> Result<(), ModelError> {
        crate::closed_form::inverse(
            radii,
            self.n,
            self.w_given,
            crate::closed_form::InverseOut {
                r: &mut self.r,
                w: &mut self.w,
                a_mat: &mut self.a_mat,
                a_vec: &mut self.a_vec,
            },
        )
    }

    /// R as stored (inline, rows beyond n and columns beyond n + 1 are zero).
    #[inline]
    pub fn radii_matrix(&self) -> &Radii {
        &self.r
    }

    /// Number of joints n.
    #[inline]
    pub fn joints(&self) -> usize {
        self.n
    }

    /// Number of tendons n + 1.
    #[inline]
    pub fn tendons(&self) -> usize {
        self.n + 1
    }

    /// Row `joint` of R (n + 1 radii, metres). Panics if `joint ≥ n`.
    #[inline]
    pub fn radii(&self, joint: usize) -> &[f64] {
        &self.r[..self.n][joint][..self.n + 1]
    }

    /// The internal-tension row W (n + 1 entries).
    #[inline]
    pub fn internal_row(&self) -> &[f64] {
        &self.w[..self.n + 1]
    }

    /// Row `tendon` of A (n entries, 1/m). Panics if `tendon ≥ n + 1`.
    #[inline]
    pub fn a_row(&self, tendon: usize) -> &[f64] {
        &self.a_mat[..self.n + 1][tendon][..self.n]
    }

    /// The internal-tension column a of P⁻¹ (n + 1 entries, all positive).
    #[inline]
    pub fn a(&self) -> &[f64] {
        &self.a_vec[..self.n + 1]
    }

    /// τ̄ = P f = (R f, W f): joint torques (N·m) in `torques[..n]` and returns the internal
    /// tension t (eq. 1). Only the first n + 1 tensions and n torque slots are used.
    ///
    /// # Panics
    /// If `tensions` is shorter than n + 1 or `torques` shorter than n.
    pub fn apply(&self, tensions: &[f64], torques: &mut [f64]) -> f64 {
        let m = self.n + 1;
        let f = &tensions[..m];
        for (tau, row) in torques[..self.n].iter_mut().zip(&self.r) {
            *tau = row[..m].iter().zip(f).map(|(r, f)| r * f).sum();
        }
        self.w[..m].iter().zip(f).map(|(w, f)| w * f).sum()
    }

    /// f = A τ + a t (eq. 2) into `tensions[..n+1]`.
    ///
    /// # Panics
    /// If `torques` is shorter than n or `tensions` shorter than n + 1.
    pub fn invert(&self, torques: &[f64], internal: f64, tensions: &mut [f64]) {
        let n = self.n;
        let tau = &torques[..n];
        for ((f, row), a) in tensions[..n + 1]
            .iter_mut()
            .zip(&self.a_mat)
            .zip(&self.a_vec)
        {
            *f = row[..n].iter().zip(tau).map(|(x, t)| x * t).sum::<f64>() + a * internal;
        }
    }

    /// max a / min a: 1 for a balanced finger (eq. 11), larger the more it is biased.
    pub fn imbalance(&self) -> f64 {
        imbalance_of(self.a())
    }

    /// Whether the finger has a balanced configuration (eq. 11): all a_i equal, i.e. the
    /// columns of R sum to zero, within [`BALANCE_TOLERANCE`].
    pub fn is_balanced(&self) -> bool {
        self.imbalance() - 1.0 <= BALANCE_TOLERANCE
    }

    /// The smallest f_max for which the scaled solution exists (eq. 9):
    /// f_min · max a / min a.
    pub fn required_f_max(&self, f_min: f64) -> f64 {
        f_min * self.imbalance()
    }

    /// Checks `bounds` against the existence bound of eq. 9 for this finger.
    pub fn check_bounds(&self, bounds: &TensionBounds) -> Result<(), BoundsError> {
        bounds.check_existence(self.imbalance())
    }

    /// How far W is from orthogonal to R: max over joints of |R_i · W| / (|R_i| |W|), the
    /// cosine of the angle between W and each row of R. 0 when eq. 3 holds exactly.
    pub fn orthogonality_residual(&self) -> f64 {
        let m = self.n + 1;
        let w = &self.w[..m];
        let w_norm = norm(w);
        self.r[..self.n]
            .iter()
            .map(|row| {
                let row = &row[..m];
                abs(dot(row, w)) / (norm(row) * w_norm)
            })
            .fold(0.0, f64::max)
    }

    /// max |P·[A a] − I|: how exactly the stored inverse inverts P.
    pub fn inverse_residual(&self) -> f64 {
        let n = self.n;
        let m = n + 1;
        let mut worst = 0.0_f64;
        for i in 0..m {
            let p_row = if i < n { &self.r[i][..m] } else { &self.w[..m] };
            for j in 0..m {
                let v: f64 = (0..m)
                    .map(|k| {
                        p_row[k]
                            * if j < n {
                                self.a_mat[k][j]
                            } else {
                                self.a_vec[k]
                            }
                    })
                    .sum();
                let target = if i == j { 1.0 } else { 0.0 };
                let e = abs(v - target);
                worst = if e.is_nan() {
                    f64::INFINITY
                } else {
                    worst.max(e)
                };
            }
        }
        worst
    }

    pub(crate) fn a_matrix_raw(&self) -> &[[f64; MAX_JOINTS]; MAX_TENDONS] {
        &self.a_mat
    }

    /// a as stored (inline, entries beyond n + 1 are zero).
    #[inline]
    pub(crate) fn a_vector_raw(&self) -> &[f64; MAX_TENDONS] {
        &self.a_vec
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

pub(crate) fn norm(a: &[f64]) -> f64 {
    sqrt(dot(a, a))
}

#[cfg(feature = "std")]
pub(crate) fn sqrt(x: f64) -> f64 {
    x.sqrt()
}

/// Square root without `std` (Newton's method from a bit-level guess; exact to ~1 ulp).
#[cfg(not(feature = "std"))]
pub(crate) fn sqrt(x: f64) -> f64 {
    if !(x > 0.0) || !x.is_finite() {
        return if x == 0.0 { 0.0 } else { x };
    }
    let mut y = f64::from_bits((x.to_bits() >> 1) + (1023_u64 << 51));
    for _ in 0..6 {
        y = 0.5 * (y + x / y);
    }
    y
}

/// max a / min a over the internal-tension column `a` (eq. 9's factor): one definition for
/// [`TendonMap::imbalance`] and the distributor's per-size update, where `a`'s length is a
/// constant and the fold unrolls.
#[inline(always)]
pub(crate) fn imbalance_of(a: &[f64]) -> f64 {
    let (lo, hi) = a.iter().fold((f64::INFINITY, 0.0_f64), |(lo, hi), &x| {
        (lo.min(x), hi.max(x))
    });
    hi / lo
}
