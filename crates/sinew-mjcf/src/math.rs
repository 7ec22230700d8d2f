//! The little rigid-body algebra the export needs: URDF rpy to quaternions, poses, rotated
//! inertia tensors and the symmetric 3 × 3 eigen-decomposition (cyclic Jacobi), written out so
//! that the crate needs no linear-algebra dependency.

/// A 3-vector.
pub(crate) type Vec3 = [f64; 3];
/// A 3 × 3 matrix, `m[row][column]`.
pub(crate) type Mat3 = [[f64; 3]; 3];

/// A unit quaternion (w, x, y, z), MuJoCo's order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Quat {
    pub w: f64,
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

impl Quat {
    pub(crate) const IDENTITY: Quat = Quat {
        w: 1.0,
        x: 0.0,
        y: 0.0,
        z: 0.0,
    };

    /// URDF `rpy`: fixed-axis roll about x, then pitch about y, then yaw about z, i.e.
    /// R = R_z(yaw) R_y(pitch) R_x(roll).
    pub(crate) fn from_rpy(rpy: Vec3) -> Quat {
        let (sr, cr) = (0.5 * rpy[0]).sin_cos();
        let (sp, cp) = (0.5 * rpy[1]).sin_cos();
        let (sy, cy) = (0.5 * rpy[2]).sin_cos();
        Quat {
            w: cr * cp * cy + sr * sp * sy,
            x: sr * cp * cy - cr * sp * sy,
            y: cr * sp * cy + sr * cp * sy,
            z: cr * cp * sy - sr * sp * cy,
        }
    }

    /// The rotation by `angle` about the unit vector `axis`.
    pub(crate) fn from_axis_angle(axis: Vec3, angle: f64) -> Quat {
        let (s, c) = (0.5 * angle).sin_cos();
        Quat {
            w: c,
            x: s * axis[0],
            y: s * axis[1],
            z: s * axis[2],
        }
    }

    /// The Hamilton product `self ⊗ o` (first `o`, then `self`, for column vectors).
    pub(crate) fn mul(self, o: Quat) -> Quat {
        Quat {
            w: self.w * o.w - self.x * o.x - self.y * o.y - self.z * o.z,
            x: self.w * o.x + self.x * o.w + self.y * o.z - self.z * o.y,
            y: self.w * o.y - self.x * o.z + self.y * o.w + self.z * o.x,
            z: self.w * o.z + self.x * o.y - self.y * o.x + self.z * o.w,
        }
    }

    /// The rotation matrix.
    pub(crate) fn matrix(self) -> Mat3 {
        let Quat { w, x, y, z } = self;
        [
            [
                1.0 - 2.0 * (y * y + z * z),
                2.0 * (x * y - w * z),
                2.0 * (x * z + w * y),
            ],
            [
                2.0 * (x * y + w * z),
                1.0 - 2.0 * (x * x + z * z),
                2.0 * (y * z - w * x),
            ],
            [
                2.0 * (x * z - w * y),
                2.0 * (y * z + w * x),
                1.0 - 2.0 * (x * x + y * y),
            ],
        ]
    }

    /// The quaternion of a proper rotation matrix (Shepperd's method), w ≥ 0.
    pub(crate) fn from_matrix(m: &Mat3) -> Quat {
        let tr = m[0][0] + m[1][1] + m[2][2];
        let q = if tr > 0.0 {
            let s = (tr + 1.0).sqrt() * 2.0;
            Quat {
                w: 0.25 * s,
                x: (m[2][1] - m[1][2]) / s,
                y: (m[0][2] - m[2][0]) / s,
                z: (m[1][0] - m[0][1]) / s,
            }
        } else if m[0][0] > m[1][1] && m[0][0] > m[2][2] {
            let s = (1.0 + m[0][0] - m[1][1] - m[2][2]).sqrt() * 2.0;
            Quat {
                w: (m[2][1] - m[1][2]) / s,
                x: 0.25 * s,
                y: (m[0][1] + m[1][0]) / s,
                z: (m[0][2] + m[2][0]) / s,
            }
        } else if m[1][1] > m[2][2] {
            let s = (1.0 + m[1][1] - m[0][0] - m[2][2]).sqrt() * 2.0;
            Quat {
                w: (m[0][2] - m[2][0]) / s,
                x: (m[0][1] + m[1][0]) / s,
                y: 0.25 * s,
                z: (m[1][2] + m[2][1]) / s,
            }
        } else {
            let s = (1.0 + m[2][2] - m[0][0] - m[1][1]).sqrt() * 2.0;
            Quat {
                w: (m[1][0] - m[0][1]) / s,
                x: (m[0][2] + m[2][0]) / s,
                y: (m[1][2] + m[2][1]) / s,
                z: 0.25 * s,
            }
        };
        let n = (q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z).sqrt();
        let sign = if q.w < 0.0 { -1.0 } else { 1.0 } / n;
        Quat {
            w: q.w * sign,
            x: q.x * sign,
            y: q.y * sign,
            z: q.z * sign,
        }
    }

    /// Whether this is exactly the identity (nothing to write).
    pub(crate) fn is_identity(self) -> bool {
        self == Quat::IDENTITY
    }

    /// The four numbers in MuJoCo's order.
    pub(crate) fn wxyz(self) -> [f64; 4] {
        [self.w, self.x, self.y, self.z]
    }
}

/// `m v`.
pub(crate) fn mat_vec(m: &Mat3, v: Vec3) -> Vec3 {
    [0, 1, 2].map(|r| m[r][0] * v[0] + m[r][1] * v[1] + m[r][2] * v[2])
}

/// `a b`.
pub(crate) fn mat_mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut out = [[0.0; 3]; 3];
    for r in 0..3 {
        for c in 0..3 {
            out[r][c] = (0..3).map(|k| a[r][k] * b[k][c]).sum();
        }
    }
    out
}

/// `mᵀ`.
pub(crate) fn transpose(m: &Mat3) -> Mat3 {
    [0, 1, 2].map(|r| [0, 1, 2].map(|c| m[c][r]))
}

/// `r i rᵀ`, symmetrised: a tensor given in a frame rotated by `r`, in the outer frame.
pub(crate) fn rotate_tensor(r: &Mat3, i: &Mat3) -> Mat3 {
    let t = mat_mul(&mat_mul(r, i), &transpose(r));
    let mut s = t;
    for a in 0..3 {
        for b in 0..3 {
            s[a][b] = 0.5 * (t[a][b] + t[b][a]);
        }
    }
    s
}

/// Whether the off-diagonal entries are exactly zero.
pub(crate) fn is_diagonal(m: &Mat3) -> bool {
    m[0][1] == 0.0
        && m[0][2] == 0.0
        && m[1][2] == 0.0
        && m[1][0] == 0.0
        && m[2][0] == 0.0
        && m[2][1] == 0.0
}

/// Eigenvalues and eigenvectors of a symmetric matrix by cyclic Jacobi rotations: returns
/// (d, v) with `a = v diag(d) vᵀ`, the columns of `v` orthonormal and det v = +1. Bounded work
/// (at most 64 sweeps of three rotations); converges quadratically, in a few sweeps.
pub(crate) fn sym_eigen(a: &Mat3) -> (Vec3, Mat3) {
    let mut a = *a;
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for _ in 0..64 {
        let off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
        let diag = a[0][0] * a[0][0] + a[1][1] * a[1][1] + a[2][2] * a[2][2];
        if off == 0.0 || off <= 1e-36 * diag {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if a[p][q] == 0.0 {
                continue;
            }
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let t = if theta.abs() > 1e150 {
                0.5 / theta
            } else {
                theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt())
            };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            for k in 0..3 {
                let (akp, akq) = (a[k][p], a[k][q]);
                a[k][p] = c * akp - s * akq;
                a[k][q] = s * akp + c * akq;
            }
            for k in 0..3 {
                let (apk, aqk) = (a[p][k], a[q][k]);
                a[p][k] = c * apk - s * aqk;
                a[q][k] = s * apk + c * aqk;
            }
            for row in &mut v {
                let (vkp, vkq) = (row[p], row[q]);
                row[p] = c * vkp - s * vkq;
                row[q] = s * vkp + c * vkq;
            }
        }
    }
    let det = v[0][0] * (v[1][1] * v[2][2] - v[1][2] * v[2][1])
        - v[0][1] * (v[1][0] * v[2][2] - v[1][2] * v[2][0])
        + v[0][2] * (v[1][0] * v[2][1] - v[1][1] * v[2][0]);
    if det < 0.0 {
        for row in &mut v {
            row[2] = -row[2];
        }
    }
    ([a[0][0], a[1][1], a[2][2]], v)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    #[test]
    fn rpy_matches_the_product_of_elementary_rotations() {
        let (r, p, y) = (0.3_f64, -0.7_f64, 1.1_f64);
        let rx = [
            [1.0, 0.0, 0.0],
            [0.0, r.cos(), -r.sin()],
            [0.0, r.sin(), r.cos()],
        ];
        let ry = [
            [p.cos(), 0.0, p.sin()],
            [0.0, 1.0, 0.0],
            [-p.sin(), 0.0, p.cos()],
        ];
        let rz = [
            [y.cos(), -y.sin(), 0.0],
            [y.sin(), y.cos(), 0.0],
            [0.0, 0.0, 1.0],
        ];
        let want = mat_mul(&rz, &mat_mul(&ry, &rx));
        let got = Quat::from_rpy([r, p, y]).matrix();
        for i in 0..3 {
            for j in 0..3 {
                assert!(close(got[i][j], want[i][j], 1e-15), "{got:?} vs {want:?}");
            }
        }
        let back = Quat::from_matrix(&want).matrix();
        for i in 0..3 {
            for j in 0..3 {
                assert!(close(back[i][j], want[i][j], 1e-15));
            }
        }
    }

    #[test]
    fn composition_is_matrix_product() {
        let a = Quat::from_rpy([0.1, 0.2, 0.3]);
        let b = Quat::from_axis_angle([0.0, 0.6, 0.8], 0.9);
        let want = mat_mul(&a.matrix(), &b.matrix());
        let got = a.mul(b).matrix();
        for i in 0..3 {
            for j in 0..3 {
                assert!(close(got[i][j], want[i][j], 1e-15));
            }
        }
    }

    #[test]
    fn jacobi_reconstructs_the_tensor() {
        let r = Quat::from_rpy([0.4, -1.2, 2.5]).matrix();
        let i = rotate_tensor(
            &r,
            &[[1e-6, 0.0, 0.0], [0.0, 3e-6, 0.0], [0.0, 0.0, 3.5e-6]],
        );
        let (d, v) = sym_eigen(&i);
        let mut sorted = d;
        sorted.sort_by(f64::total_cmp);
        for (got, want) in sorted.iter().zip([1e-6, 3e-6, 3.5e-6]) {
            assert!(close(*got, want, 1e-20), "{d:?}");
        }
        let back = rotate_tensor(&v, &[[d[0], 0.0, 0.0], [0.0, d[1], 0.0], [0.0, 0.0, d[2]]]);
        for a in 0..3 {
            for b in 0..3 {
                assert!(close(back[a][b], i[a][b], 1e-20));
            }
        }
        let q = Quat::from_matrix(&v).matrix();
        for a in 0..3 {
            for b in 0..3 {
                assert!(close(q[a][b], v[a][b], 1e-14));
            }
        }
    }
}
