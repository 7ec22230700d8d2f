//! Analysis figures of a tendon map: conditioning, balance (eq. 11), the eq. 9 factor.

use crate::TendonMap;

/// Figures that describe a finger's tendon map; computed on demand (not on the hot path).
#[derive(Debug, Clone, PartialEq)]
pub struct MapReport {
    /// Singular values of R, largest first.
    pub singular_values: Vec<f64>,
    /// σ_max / σ_min of R.
    pub condition_number: f64,
    /// Balanced configuration (eq. 11), within [`crate::tendon_map::BALANCE_TOLERANCE`].
    pub balanced: bool,
    /// max a / min a (1 when balanced); also the eq. 9 factor: f_max ≥ f_min · imbalance.
    pub imbalance: f64,
    /// R · 1, the net torque of equal unit tensions (eq. 11: zero when balanced), N·m per N.
    pub column_sums: Vec<f64>,
    /// The unit null vector of R (all positive).
    pub null_vector: Vec<f64>,
    /// max_i |cos ∠(R_i, W)|: 0 when W ⟂ R and eq. 3 holds.
    pub orthogonality_residual: f64,
    /// max |P·[A a] − I|.
    pub inverse_residual: f64,
}

impl TendonMap {
    /// Computes the [`MapReport`] (runs one SVD of R).
    pub fn report(&self) -> MapReport {
        let n = self.joints();
        let m = n + 1;
        let r = faer::Mat::<f64>::from_fn(n, m, |i, k| self.radii(i)[k]);
        let singular_values = match r.singular_values() {
            Ok(s) => s,
            Err(_) => vec![f64::NAN; n],
        };
        let condition_number = singular_values[0] / singular_values[n - 1];
        let column_sums = (0..n).map(|i| self.radii(i).iter().sum()).collect();
        let a = self.a();
        let norm = a.iter().map(|x| x * x).sum::<f64>().sqrt();
        MapReport {
            singular_values,
            condition_number,
            balanced: self.is_balanced(),
            imbalance: self.imbalance(),
            column_sums,
            null_vector: a.iter().map(|x| x / norm).collect(),
            orthogonality_residual: self.orthogonality_residual(),
            inverse_residual: self.inverse_residual(),
        }
    }
}
