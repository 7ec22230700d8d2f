//! Built-in reference data: the Robonaut-2 index finger of eq. 12.
//!
//! The hand file `hands/robonaut2/hand.urdf` carries the same numbers; this module keeps them
//! available to `no_std` users and to tests that must not depend on a file.

use crate::units::METRES_PER_INCH;

/// R of the Robonaut-2 index finger as printed in eq. 12, **inches**. Rows: yaw, proximal,
/// medial; columns: tendons 1–4.
pub const R2_INDEX_RADII_INCHES: [[f64; 4]; 3] = [
    [0.15, 0.15, -0.15, -0.15],
    [0.265, -0.195, 0.265, -0.195],
    [0.0, 0.0, 0.195, -0.195],
];

/// W of the Robonaut-2 index finger as printed in eq. 12 (the last row of P; dimensionless).
pub const R2_INDEX_INTERNAL: [f64; 4] = [0.195, 0.367, 0.281, 0.281];

/// The paper's tension bounds for the computational study of Sec. II-D, pounds-force.
pub const R2_STUDY_BOUNDS_LBF: (f64, f64) = (2.0, 40.0);

/// The paper's tension bounds for the torque-regulation experiment of Sec. IV-C, lbf.
pub const R2_EXPERIMENT_BOUNDS_LBF: (f64, f64) = (1.0, 8.0);

/// R of the Robonaut-2 index finger in **metres** (eq. 12 × 0.0254).
pub fn r2_index_radii() -> [[f64; 4]; 3] {
    let mut r = R2_INDEX_RADII_INCHES;
    for row in &mut r {
        for x in row {
            *x *= METRES_PER_INCH;
        }
    }
    r
}

/// The Robonaut-2 index finger as a validated [`crate::TendonMap`], SI units, W as printed.
#[cfg(feature = "std")]
pub fn r2_index() -> crate::TendonMap {
    match crate::TendonMap::new(&r2_index_radii(), Some(&R2_INDEX_INTERNAL)) {
        Ok(map) => map,
        // The fixture is constant data checked by the tests; this arm is unreachable.
        Err(e) => unreachable!("the built-in R2 index finger is invalid: {e}"),
    }
}
