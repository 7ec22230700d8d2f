//! The sine and cosine of the kinematics' joint angles, generic over the lane type: one
//! angle (`f64`) or two at once, one per lane of [`F64x2`](crate::lanes::F64x2), with the same
//! operations per lane, so a finger of a hand's pair gets exactly the values it gets stepped
//! alone.
//!
//! The argument is reduced to r = x − k π/2, |r| ≤ π/4 (k the nearest integer to x · 2/π;
//! π/2 in three parts of which the first two have 33 significant bits, so that k times
//! them is exact for |k| < 2²⁰: fdlibm's `__ieee754_rem_pio2` medium case without its tail
//! word), then sin r and cos r are fdlibm's kernel polynomials (`__kernel_sin`,
//! `__kernel_cos`, degree 13 and 14, error below 1 ulp on [−π/4, π/4]) and the quadrant
//! k mod 4 swaps and negates them. Arguments beyond [`REDUCED_RANGE`] (and NaN, ±∞) take the
//! C library's `sin_cos` instead.
//!
//! Accuracy (measured, `tests::within_one_ulp_of_the_c_library`): against the C library's
//! `sin` and `cos` (glibc's, which are themselves within 1 ulp, nearly always correctly
//! rounded) at most 1 ulp apart over [−4π, 4π] (2 · 10⁶ evenly spaced points, and the
//! multiples of π/4 ± 64 ulp): at 30 % of those points the sine or the cosine differs from
//! glibc's in its last bit. So these are not the C library's bits: replacing it changed the
//! physics by rounding only (`docs/performance.md`, "Simulation"). Without FMA (the build
//! targets baseline x86-64) a two-lane polynomial costs about as much as one libm call.

// The polynomial and reduction constants as fdlibm publishes them (decimal strings that
// parse to the intended doubles).
#![allow(clippy::excessive_precision)]

use sinew_core::fdlibm::{C1, C2, C3, C4, C5, C6, ROUNDER, S1, S2, S3, S4, S5, S6};

use crate::lanes::Lane;

/// |x| up to which the polynomial path is taken (k < 2²⁰ is needed; far inside it).
pub(crate) const REDUCED_RANGE: f64 = 1.0e5;

/// 2/π.
const TWO_OVER_PI: f64 = core::f64::consts::FRAC_2_PI;
/// π/2 = P1 + P2 + P3: P1 and P2 with 33 significant bits (fdlibm's pio2_1, pio2_2), P3 the
/// rest (pio2_2t).
const P1: f64 = 1.57079632673412561417e+00;
const P2: f64 = 6.07710050630396597660e-11;
const P3: f64 = 2.02226624879595063154e-21;

/// (sin x, cos x) per lane (module docs: the method and its accuracy). Each lane's result
/// depends only on that lane's angle.
#[inline(always)]
pub(crate) fn sin_cos<T: Lane>(x: T) -> (T, T) {
    let c = T::from_f64;
    let t = x * c(TWO_OVER_PI) + c(ROUNDER);
    let k = t - c(ROUNDER);
    let r = ((x - k * c(P1)) - k * c(P2)) - k * c(P3);
    let z = r * r;
    // __kernel_sin with no tail word.
    let ps = c(S2) + z * (c(S3) + z * (c(S4) + z * (c(S5) + z * c(S6))));
    let sin_r = r + z * r * (c(S1) + z * ps);
    // __kernel_cos with no tail word: w + (((1 − w) − z/2) + z · z q).
    let pc = z * (c(C1) + z * (c(C2) + z * (c(C3) + z * (c(C4) + z * (c(C5) + z * c(C6))))));
    let hz = c(0.5) * z;
    let w = c(1.0) - hz;
    let cos_r = w + (((c(1.0) - w) - hz) + z * pc);
    let (s, co) = T::quadrant(t, sin_r, cos_r);
    let within = (0..T::LANES).all(|i| x.lane(i).abs() <= REDUCED_RANGE);
    if within {
        (s, co)
    } else {
        beyond_range(x, s, co)
    }
}

/// [`sin_cos`] with a lane beyond [`REDUCED_RANGE`] or not finite: that lane's values from
/// the C library, the others' as computed (`s`, `c`).
#[cold]
#[inline(never)]
fn beyond_range<T: Lane>(x: T, s: T, c: T) -> (T, T) {
    let lane = |i: usize| {
        let xi = x.lane(i);
        if xi.abs() <= REDUCED_RANGE {
            (s.lane(i), c.lane(i))
        } else {
            xi.sin_cos()
        }
    };
    let (s0, c0) = lane(0);
    let (s1, c1) = if T::LANES > 1 { lane(1) } else { (s0, c0) };
    (T::from_lanes(s0, s1), T::from_lanes(c0, c1))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lanes::F64x2;

    /// Distance in units in the last place (same sign; a zero pair counts 0).
    fn ulps(a: f64, b: f64) -> u64 {
        if a == b {
            return 0;
        }
        let key = |v: f64| {
            let bits = v.to_bits() as i64;
            if bits < 0 { i64::MIN - bits } else { bits }
        };
        key(a).abs_diff(key(b))
    }

    #[test]
    fn within_one_ulp_of_the_c_library() {
        let lim = 4.0 * std::f64::consts::PI;
        let count = 2_000_000;
        let mut worst = (0, 0);
        let mut differ = 0usize;
        let mut check = |x: f64| {
            let (s, c) = sin_cos(x);
            let (es, ec) = x.sin_cos();
            let (us, uc) = (ulps(s, es), ulps(c, ec));
            worst = (worst.0.max(us), worst.1.max(uc));
            differ += usize::from(us + uc > 0);
            // Two lanes: each lane its own scalar value, bit for bit.
            let (s2, c2) = sin_cos(F64x2::new(x, -0.5 * x));
            let (s3, c3) = sin_cos(-0.5 * x);
            assert_eq!(s2.lanes().map(f64::to_bits), [s.to_bits(), s3.to_bits()]);
            assert_eq!(c2.lanes().map(f64::to_bits), [c.to_bits(), c3.to_bits()]);
        };
        for i in 0..=count {
            check(-lim + 2.0 * lim * i as f64 / count as f64);
        }
        // Around the multiples of π/4 (the reduction's and the quadrants' edges).
        for m in -16i32..=16 {
            let x0 = m as f64 * std::f64::consts::FRAC_PI_4;
            for d in -64i64..=64 {
                check(f64::from_bits((x0.to_bits() as i64 + d) as u64));
            }
        }
        for x in [0.0, -0.0, 1e-300, -1e-300, 1e-9, 99_999.0, 1.0e5] {
            check(x);
        }
        assert!(worst.0 <= 1 && worst.1 <= 1, "worst ulps {worst:?}");
        assert!(differ > 0, "not the C library's function");
    }

    #[test]
    fn outside_the_range_it_is_the_c_library() {
        for x in [1.0e5 + 1.0, -3.0e7, 1e300, f64::INFINITY, f64::NEG_INFINITY] {
            let (s, c) = sin_cos(x);
            let (es, ec) = x.sin_cos();
            assert_eq!((s.to_bits(), c.to_bits()), (es.to_bits(), ec.to_bits()));
        }
        let (s, c) = sin_cos(f64::NAN);
        assert!(s.is_nan() && c.is_nan());
    }
}
