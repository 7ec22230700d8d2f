//! Tension bounds \[f_min, f_max\] (Sec. II-A).

use crate::BoundsError;

/// The largest upper bound accepted, N (10⁹ N, a million times any finger's tendon). Beyond
/// it the products of tensions, radii and A's entries could overflow to ±∞ and the
/// distribution could then produce NaN; no tendon comes near it.
pub const MAX_TENSION: f64 = 1e9;

/// Lower and upper tension bounds in newtons, with 0 ≤ f_min < f_max ≤ [`MAX_TENSION`].
///
/// Whether f_max is high enough for a given finger (eq. 9) is checked when the bounds are
/// paired with a map, in [`crate::TensionDistributor::new`] or
/// [`TendonMap::check_bounds`](crate::TendonMap::check_bounds).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TensionBounds {
    f_min: f64,
    f_max: f64,
}

impl TensionBounds {
    /// Validates `0 ≤ f_min < f_max ≤` [`MAX_TENSION`] (newtons), both finite.
    pub fn new(f_min: f64, f_max: f64) -> Result<Self, BoundsError> {
        if !f_min.is_finite() {
            return Err(BoundsError::NonFinite {
                which: "f_min",
                value: f_min,
            });
        }
        if !f_max.is_finite() {
            return Err(BoundsError::NonFinite {
                which: "f_max",
                value: f_max,
            });
        }
        if f_min < 0.0 {
            return Err(BoundsError::NegativeMin { f_min });
        }
        if f_max <= f_min {
            return Err(BoundsError::MaxNotAboveMin { f_min, f_max });
        }
        if f_max > MAX_TENSION {
            return Err(BoundsError::TooLarge {
                f_max,
                max: MAX_TENSION,
            });
        }
        Ok(Self { f_min, f_max })
    }

    /// Lower bound, N.
    pub fn f_min(&self) -> f64 {
        self.f_min
    }

    /// Upper bound, N.
    pub fn f_max(&self) -> f64 {
        self.f_max
    }

    /// Checks eq. 9 for a finger whose max a / min a is `ratio`: f_max ≥ f_min · ratio, with
    /// the last few ulps allowed so that f_max = the bound (computed the same way) passes.
    ///
    /// # Errors
    /// [`BoundsError::BelowExistenceBound`] naming the required f_max and the ratio.
    pub fn check_existence(&self, ratio: f64) -> Result<(), BoundsError> {
        let required = self.f_min * ratio;
        if self.f_max < required * (1.0 - 4.0 * f64::EPSILON) {
            return Err(BoundsError::BelowExistenceBound {
                f_min: self.f_min,
                f_max: self.f_max,
                required,
                ratio,
            });
        }
        Ok(())
    }

    /// Whether `f` lies in \[f_min − tol, f_max + tol\].
    pub fn contains(&self, f: f64, tol: f64) -> bool {
        f >= self.f_min - tol && f <= self.f_max + tol
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_bad_bounds() {
        assert!(matches!(
            TensionBounds::new(-1.0, 2.0),
            Err(BoundsError::NegativeMin { .. })
        ));
        assert!(matches!(
            TensionBounds::new(2.0, 2.0),
            Err(BoundsError::MaxNotAboveMin { .. })
        ));
        assert!(matches!(
            TensionBounds::new(f64::NAN, 2.0),
            Err(BoundsError::NonFinite { which: "f_min", .. })
        ));
        assert!(matches!(
            TensionBounds::new(0.0, f64::INFINITY),
            Err(BoundsError::NonFinite { which: "f_max", .. })
        ));
        let b = TensionBounds::new(0.0, 1.0).unwrap();
        assert_eq!((b.f_min(), b.f_max()), (0.0, 1.0));
        assert!(b.contains(1.0, 0.0) && !b.contains(1.1, 0.05));
    }
}
