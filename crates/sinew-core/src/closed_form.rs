//! P⁻¹ = [A a] in closed form, without an SVD and without an allocator, for a tendon map whose
//! R changes with the posture (`docs/algorithm.md`, "At a posture").
//!
//! * The null vector of R (n × (n + 1)) is c_k = (−1)^k det R₍₋ₖ₎, the signed n × n minors
//!   (R with column k removed): every row of R is orthogonal to it, since Σ_k R_ik c_k is the
//!   determinant of R with row i repeated. By Cauchy–Binet, |c|² = det(R Rᵀ).
//! * R⁺ = Rᵀ (R Rᵀ)⁻¹: the n × n Gram matrix inverted by its adjugate for n ≤ 3, by a
//!   Cholesky factorisation above.
//! * With W = ĉ (the default): a = W⁺ = ĉ and A = R⁺ (eq. 3). With a given W:
//!   a = ĉ / (W·ĉ), A = R⁺ − a (W R⁺), as in [`TendonMap::new`](crate::TendonMap::new).
//!
//! Work is O(n⁴) for the minors (n + 1 LU factorisations of n × n) and O(n³) for the rest:
//! bounded, branch-light, and on fixed-size arrays for n ≤ [`MAX_JOINTS`].

use crate::tendon_map::{POSITIVITY_TOLERANCE, Radii};
use crate::{FixedVector, MAX_JOINTS, MAX_TENDONS, ModelError, abs};

/// Relative tolerance on the volume |c| / Π_i |R_i| (0 for a rank-deficient R, at most 1 by
/// Hadamard's inequality) below which R counts as rank-deficient.
pub const VOLUME_TOLERANCE: f64 = 1e-10;

/// The parts of P⁻¹ computed from R (and W), written into a map's inline storage.
pub(crate) struct InverseOut<'a> {
    pub(crate) r: &'a mut Radii,
    pub(crate) w: &'a mut [f64; MAX_TENDONS],
    pub(crate) a_mat: &'a mut [[f64; MAX_JOINTS]; MAX_TENDONS],
    pub(crate) a_vec: &'a mut [f64; MAX_TENDONS],
}

/// The determinant of `m` (destroyed): explicit for n ≤ 3, else LU with partial pivoting.
#[inline(always)]
fn det<const N: usize>(m: &mut [[f64; N]; N]) -> f64 {
    if N <= 3 {
        let mut t = [[0.0; 3]; 3];
        for i in 0..N {
            for j in 0..N {
                t[i][j] = m[i][j];
            }
        }
        return match N {
            1 => t[0][0],
            2 => t[0][0] * t[1][1] - t[0][1] * t[1][0],
            _ => {
                t[0][0] * (t[1][1] * t[2][2] - t[1][2] * t[2][1])
                    - t[0][1] * (t[1][0] * t[2][2] - t[1][2] * t[2][0])
                    + t[0][2] * (t[1][0] * t[2][1] - t[1][1] * t[2][0])
            }
        };
    }
    det_lu(m)
}

/// The determinant of `m` (destroyed) by LU with partial pivoting.
#[inline(always)]
fn det_lu<const N: usize>(m: &mut [[f64; N]; N]) -> f64 {
    let mut d = 1.0;
    for c in 0..N {
        let mut p = c;
        for r in c + 1..N {
            if abs(m[r][c]) > abs(m[p][c]) {
                p = r;
            }
        }
        if m[p][c] == 0.0 {
            return 0.0;
        }
        if p != c {
            m.swap(p, c);
            d = -d;
        }
        let pivot = m[c][c];
        d *= pivot;
        let inv = 1.0 / pivot;
        for r in c + 1..N {
            let f = m[r][c] * inv;
            for k in c + 1..N {
                m[r][k] -= f * m[c][k];
            }
        }
    }
    d
}

/// Computes P⁻¹ for R (`r`, n rows) and, if `given_w`, the internal row already in `out.w`
/// (else W = ĉ), into `out` (R copied too). Nothing is written on error.
pub(crate) fn inverse(
    r: &Radii,
    n: usize,
    given_w: bool,
    out: InverseOut<'_>,
) -> Result<(), ModelError> {
    match n {
        1 => inverse_n::<1, 2>(r, given_w, out),
        2 => inverse_n::<2, 3>(r, given_w, out),
        3 => inverse_n::<3, 4>(r, given_w, out),
        4 => inverse_n::<4, 5>(r, given_w, out),
        5 => inverse_n::<5, 6>(r, given_w, out),
        6 => inverse_n::<6, 7>(r, given_w, out),
        7 => inverse_n::<7, 8>(r, given_w, out),
        _ => inverse_n::<8, 9>(r, given_w, out),
    }
}

/// [`inverse`] for n = N joints, M = N + 1 tendons (fixed sizes: unrolled, no bounds checks).
#[inline(always)]
fn inverse_n<const N: usize, const M: usize>(
    radii: &Radii,
    given_w: bool,
    out: InverseOut<'_>,
) -> Result<(), ModelError> {
    let mut r = [[0.0; M]; N];
    for i in 0..N {
        for k in 0..M {
            let v = radii[i][k];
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
    // Null vector c_k = (−1)^k det R₍₋ₖ₎ and the rank test on its length against Hadamard's
    // bound.
    let mut c = [0.0; M];
    if N == 3 {
        minors3(&r, &mut c);
    } else {
        minors_n::<N, M>(&r, &mut c);
    }

    // Squared, so that the test needs no square root per row: |c|² > tol² Π |R_i|².
    let mut c2 = 0.0;
    for v in &c {
        c2 += v * v;
    }
    let mut rows2 = 1.0;
    for row in &r {
        let mut s = 0.0;
        for v in row {
            s += v * v;
        }
        rows2 *= s;
    }
    let volume = || {
        if rows2 > 0.0 {
            crate::tendon_map::sqrt(c2 / rows2)
        } else {
            0.0
        }
    };
    if !(rows2 > 0.0 && c2 > VOLUME_TOLERANCE * VOLUME_TOLERANCE * rows2) {
        return Err(ModelError::NearlySingular {
            volume: volume(),
            tolerance: VOLUME_TOLERANCE,
        });
    }
    let sum: f64 = c.iter().sum();
    let sign = if sum < 0.0 { -1.0 } else { 1.0 };
    // Positivity is scale-invariant: tested on the signed minors, so that it need not wait
    // for the square root and the division that normalise them.
    let mut largest = 0.0_f64;
    for v in &c {
        largest = largest.max(abs(*v));
    }
    let mut positive = true;
    for v in &c {
        positive &= sign * v > POSITIVITY_TOLERANCE * largest;
    }
    let scale = sign / crate::tendon_map::sqrt(c2);
    if !positive {
        return Err(not_tendon_controllable(&c, sign, largest, scale));
    }
    for v in &mut c {
        *v *= scale;
    }
    let pinv = if N <= 3 {
        pinv_adjugate::<N, M>(&r)
    } else {
        pinv_cholesky::<N, M>(&r)
    };
    let Some(pinv) = pinv else {
        return Err(ModelError::NearlySingular {
            volume: volume(),
            tolerance: VOLUME_TOLERANCE,
        });
    };
    if given_w {
        let w = &out.w;
        let w_norm = crate::tendon_map::norm(&w[..M]);
        let mut w_dot_null = 0.0;
        for k in 0..M {
            w_dot_null += w[k] * c[k];
        }
        if abs(w_dot_null) <= 1e-12 * w_norm || w_norm == 0.0 {
            return Err(ModelError::SingularP { w_dot_null });
        }
        if w_dot_null < 0.0 {
            return Err(ModelError::NonPositiveInternal { w_dot_null });
        }
        let mut w_pinv = [0.0; N];
        for j in 0..N {
            for k in 0..M {
                w_pinv[j] += w[k] * pinv[k][j];
            }
        }
        for k in 0..M {
            let a = c[k] / w_dot_null;
            out.a_vec[k] = a;
            for j in 0..N {
                out.a_mat[k][j] = pinv[k][j] - a * w_pinv[j];
            }
        }
    } else {
        for k in 0..M {
            out.w[k] = c[k];
            out.a_vec[k] = c[k];
            out.a_mat[k][..N].copy_from_slice(&pinv[k]);
        }
    }
    for i in 0..N {
        out.r[i][..M].copy_from_slice(&r[i]);
    }
    Ok(())
}

/// R⁺ = Rᵀ G⁻¹ (G = R Rᵀ) with G⁻¹ = adj(G) / det G, for n ≤ 3 (no square roots); `None`
/// if G is not positive definite.
/// The error for signed minors `c` (largest magnitude `largest`) with an entry whose sign
/// `sign` does not make strictly positive; `scale` normalises them for the report (cold).
#[cold]
#[inline(never)]
fn not_tendon_controllable(c: &[f64], sign: f64, largest: f64, scale: f64) -> ModelError {
    let tendon = c
        .iter()
        .position(|&v| !(sign * v > POSITIVITY_TOLERANCE * largest))
        .unwrap_or(0);
    let mut unit = FixedVector::from_slice(c);
    for v in unit.iter_mut() {
        *v *= scale;
    }
    ModelError::NotTendonControllable {
        null_vector: unit,
        tendon,
    }
}

#[inline(always)]
fn pinv_adjugate<const N: usize, const M: usize>(r: &[[f64; M]; N]) -> Option<[[f64; N]; M]> {
    let mut g = [[0.0; 3]; 3];
    for i in 0..N {
        for j in 0..=i {
            let mut v = 0.0;
            for k in 0..M {
                v += r[i][k] * r[j][k];
            }
            g[i][j] = v;
            g[j][i] = v;
        }
    }
    let mut inv = [[0.0; 3]; 3];
    match N {
        1 => {
            if !(g[0][0] > 0.0) {
                return None;
            }
            inv[0][0] = 1.0 / g[0][0];
        }
        2 => {
            let det = g[0][0] * g[1][1] - g[0][1] * g[1][0];
            if !(det > 0.0 && g[0][0] > 0.0) {
                return None;
            }
            let d = 1.0 / det;
            inv[0][0] = g[1][1] * d;
            inv[1][1] = g[0][0] * d;
            inv[0][1] = -g[0][1] * d;
            inv[1][0] = inv[0][1];
        }
        _ => {
            let c00 = g[1][1] * g[2][2] - g[1][2] * g[2][1];
            let c01 = g[1][2] * g[2][0] - g[1][0] * g[2][2];
            let c02 = g[1][0] * g[2][1] - g[1][1] * g[2][0];
            let det = g[0][0] * c00 + g[0][1] * c01 + g[0][2] * c02;
            if !(det > 0.0 && g[0][0] > 0.0 && c22_positive(&g)) {
                return None;
            }
            let d = 1.0 / det;
            inv[0][0] = c00 * d;
            inv[0][1] = c01 * d;
            inv[0][2] = c02 * d;
            inv[1][1] = (g[0][0] * g[2][2] - g[0][2] * g[2][0]) * d;
            inv[1][2] = (g[0][1] * g[2][0] - g[0][0] * g[2][1]) * d;
            inv[2][2] = (g[0][0] * g[1][1] - g[0][1] * g[1][0]) * d;
            inv[1][0] = inv[0][1];
            inv[2][0] = inv[0][2];
            inv[2][1] = inv[1][2];
        }
    }
    let mut pinv = [[0.0; N]; M];
    for k in 0..M {
        for j in 0..N {
            let mut v = 0.0;
            for i in 0..N {
                v += r[i][k] * inv[i][j];
            }
            pinv[k][j] = v;
        }
    }
    Some(pinv)
}

/// The leading 2 × 2 minor of a 3 × 3 Gram matrix is positive (with det G > 0 and G₀₀ > 0,
/// Sylvester's criterion for positive definiteness).
#[inline(always)]
fn c22_positive(g: &[[f64; 3]; 3]) -> bool {
    g[0][0] * g[1][1] - g[0][1] * g[1][0] > 0.0
}

/// R⁺ = Rᵀ G⁻¹ by a Cholesky factorisation of G = R Rᵀ and two triangular solves per tendon;
/// `None` if G is not positive definite.
#[inline(always)]
fn pinv_cholesky<const N: usize, const M: usize>(r: &[[f64; M]; N]) -> Option<[[f64; N]; M]> {
    let mut l = [[0.0; N]; N];
    let mut inv_diag = [0.0; N];
    for i in 0..N {
        for j in 0..=i {
            let mut g = 0.0;
            for k in 0..M {
                g += r[i][k] * r[j][k];
            }
            for p in 0..j {
                g -= l[i][p] * l[j][p];
            }
            if i == j {
                if !(g > 0.0) {
                    return None;
                }
                l[i][i] = crate::tendon_map::sqrt(g);
                inv_diag[i] = 1.0 / l[i][i];
            } else {
                l[i][j] = g * inv_diag[j];
            }
        }
    }
    // Row k of R⁺ solves G x = R_{·k} (G symmetric).
    let mut pinv = [[0.0; N]; M];
    for k in 0..M {
        let mut y = [0.0; N];
        for i in 0..N {
            let mut v = r[i][k];
            for p in 0..i {
                v -= l[i][p] * y[p];
            }
            y[i] = v * inv_diag[i];
        }
        for i in (0..N).rev() {
            let mut v = y[i];
            for p in i + 1..N {
                v -= l[p][i] * pinv[k][p];
            }
            pinv[k][i] = v * inv_diag[i];
        }
    }
    Some(pinv)
}

/// The signed minors c_k = (−1)^k det R₍₋ₖ₎ of an n × (n + 1) R.
#[inline(always)]
fn minors_n<const N: usize, const M: usize>(r: &[[f64; M]; N], c: &mut [f64; M]) {
    for k in 0..M {
        let mut sub = [[0.0; N]; N];
        for i in 0..N {
            for j in 0..N {
                sub[i][j] = r[i][if j < k { j } else { j + 1 }];
            }
        }
        let d = det::<N>(&mut sub);
        c[k] = if k % 2 == 0 { d } else { -d };
    }
}

/// [`minors_n`] for 3 × 4, from the six 2 × 2 minors of rows 1 and 2 (each shared by two of
/// the four 3 × 3 minors, expanded along row 0).
#[inline(always)]
fn minors3<const N: usize, const M: usize>(r: &[[f64; M]; N], c: &mut [f64; M]) {
    let mut t = [[0.0; 4]; 3];
    for i in 0..N.min(3) {
        for k in 0..M.min(4) {
            t[i][k] = r[i][k];
        }
    }
    let m = |a: usize, b: usize| t[1][a] * t[2][b] - t[1][b] * t[2][a];
    let (m01, m02, m03, m12, m13, m23) = (m(0, 1), m(0, 2), m(0, 3), m(1, 2), m(1, 3), m(2, 3));
    let d = [
        t[0][1] * m23 - t[0][2] * m13 + t[0][3] * m12,
        t[0][0] * m23 - t[0][2] * m03 + t[0][3] * m02,
        t[0][0] * m13 - t[0][1] * m03 + t[0][3] * m01,
        t[0][0] * m12 - t[0][1] * m02 + t[0][2] * m01,
    ];
    for k in 0..M.min(4) {
        c[k] = if k % 2 == 0 { d[k] } else { -d[k] };
    }
}
