//! P⁻¹ = [A a] in closed form, without an SVD and without an allocator, for a tendon map whose
//! R changes with the posture (`docs/algorithm.md`, "At a posture").
//!
//! * The null vector of R (n × (n + 1)) is c_k = (−1)^k det R₍₋ₖ₎, the signed n × n minors
//!   (R with column k removed): every row of R is orthogonal to it, since Σ_k R_ik c_k is the
//!   determinant of R with row i repeated. By Cauchy–Binet, |c|² = det(R Rᵀ).
//! * R⁺ = Rᵀ (R Rᵀ)⁻¹ by a Cholesky factorisation of the n × n Gram matrix.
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

/// The parts of P⁻¹ computed from R (and W).
pub(crate) struct Inverse {
    pub(crate) w: [f64; MAX_TENDONS],
    pub(crate) a_mat: [[f64; MAX_JOINTS]; MAX_TENDONS],
    pub(crate) a_vec: [f64; MAX_TENDONS],
}

/// The determinant of the leading `n × n` block of `m` (destroyed): LU with partial pivoting.
fn det(m: &mut [[f64; MAX_JOINTS]; MAX_JOINTS], n: usize) -> f64 {
    let mut d = 1.0;
    for c in 0..n {
        let mut p = c;
        for r in c + 1..n {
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
        for r in c + 1..n {
            let f = m[r][c] / pivot;
            for k in c + 1..n {
                m[r][k] -= f * m[c][k];
            }
        }
    }
    d
}

/// The signed minors c_k = (−1)^k det R₍₋ₖ₎ (an unnormalised null vector of R).
fn minors(r: &Radii, n: usize) -> [f64; MAX_TENDONS] {
    let mut c = [0.0; MAX_TENDONS];
    let m = n + 1;
    for k in 0..m {
        let mut sub = [[0.0; MAX_JOINTS]; MAX_JOINTS];
        for i in 0..n {
            let mut col = 0;
            for j in 0..m {
                if j != k {
                    sub[i][col] = r[i][j];
                    col += 1;
                }
            }
        }
        let d = det(&mut sub, n);
        c[k] = if k % 2 == 0 { d } else { -d };
    }
    c
}

/// Computes P⁻¹ for R (n rows) and, if `w` is given, that internal row; else W = ĉ.
pub(crate) fn inverse(
    r: &Radii,
    n: usize,
    w: Option<&[f64; MAX_TENDONS]>,
) -> Result<Inverse, ModelError> {
    let m = n + 1;
    for i in 0..n {
        for k in 0..m {
            if !r[i][k].is_finite() {
                return Err(ModelError::NonFiniteRadius {
                    row: i,
                    col: k,
                    value: r[i][k],
                });
            }
        }
    }
    // Null vector and the rank test on its length against Hadamard's bound.
    let mut c = minors(r, n);
    let c_norm = crate::tendon_map::norm(&c[..m]);
    let mut rows = 1.0;
    for row in &r[..n] {
        rows *= crate::tendon_map::norm(&row[..m]);
    }
    let volume = if rows > 0.0 { c_norm / rows } else { 0.0 };
    if !(volume > VOLUME_TOLERANCE) {
        return Err(ModelError::NearlySingular {
            volume,
            tolerance: VOLUME_TOLERANCE,
        });
    }
    let sum: f64 = c[..m].iter().sum();
    let sign = if sum < 0.0 { -1.0 } else { 1.0 };
    for v in &mut c[..m] {
        *v *= sign / c_norm;
    }
    let scale = c[..m].iter().fold(0.0_f64, |acc, &x| acc.max(abs(x)));
    if let Some(tendon) = c[..m]
        .iter()
        .position(|&x| !(x > POSITIVITY_TOLERANCE * scale))
    {
        return Err(ModelError::NotTendonControllable {
            null_vector: FixedVector::from_slice(&c[..m]),
            tendon,
        });
    }
    // Gram matrix G = R Rᵀ and its Cholesky factor L (G = L Lᵀ).
    let mut l = [[0.0; MAX_JOINTS]; MAX_JOINTS];
    for i in 0..n {
        for j in 0..=i {
            let mut g: f64 = (0..m).map(|k| r[i][k] * r[j][k]).sum();
            for p in 0..j {
                g -= l[i][p] * l[j][p];
            }
            if i == j {
                if !(g > 0.0) {
                    return Err(ModelError::NearlySingular {
                        volume,
                        tolerance: VOLUME_TOLERANCE,
                    });
                }
                l[i][i] = crate::tendon_map::sqrt(g);
            } else {
                l[i][j] = g / l[j][j];
            }
        }
    }
    // R⁺ = Rᵀ G⁻¹: row k of R⁺ solves G x = R_{·k} (G symmetric), by two triangular solves.
    let mut pinv = [[0.0; MAX_JOINTS]; MAX_TENDONS];
    for k in 0..m {
        let mut y = [0.0; MAX_JOINTS];
        for i in 0..n {
            let mut v = r[i][k];
            for p in 0..i {
                v -= l[i][p] * y[p];
            }
            y[i] = v / l[i][i];
        }
        for i in (0..n).rev() {
            let mut v = y[i];
            for p in i + 1..n {
                v -= l[p][i] * pinv[k][p];
            }
            pinv[k][i] = v / l[i][i];
        }
    }
    let mut out = Inverse {
        w: [0.0; MAX_TENDONS],
        a_mat: pinv,
        a_vec: [0.0; MAX_TENDONS],
    };
    match w {
        None => {
            out.w[..m].copy_from_slice(&c[..m]);
            out.a_vec[..m].copy_from_slice(&c[..m]);
        }
        Some(w) => {
            let w_norm = crate::tendon_map::norm(&w[..m]);
            let w_dot_null: f64 = (0..m).map(|k| w[k] * c[k]).sum();
            if abs(w_dot_null) <= 1e-12 * w_norm || w_norm == 0.0 {
                return Err(ModelError::SingularP { w_dot_null });
            }
            if w_dot_null < 0.0 {
                return Err(ModelError::NonPositiveInternal { w_dot_null });
            }
            out.w = *w;
            for k in 0..m {
                out.a_vec[k] = c[k] / w_dot_null;
            }
            let mut w_pinv = [0.0; MAX_JOINTS];
            for j in 0..n {
                w_pinv[j] = (0..m).map(|k| w[k] * pinv[k][j]).sum();
            }
            for k in 0..m {
                for j in 0..n {
                    out.a_mat[k][j] = pinv[k][j] - out.a_vec[k] * w_pinv[j];
                }
            }
        }
    }
    Ok(out)
}
