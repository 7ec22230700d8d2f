//! sin and cos together for the routing's joint angles, without `std` and faster than a
//! general library call for the angles a finger has.
//!
//! |x| ≤ 10⁵ rad: reduced to r ∈ [−π/4, π/4] by x = k π/2 + r (k the nearest integer to 2x/π;
//! Cody–Waite, π/2 in a 33-bit head and its tail, exact in k π/2 for |k| < 2²⁰), then fdlibm's minimax kernels (the
//! coefficients of its `__kernel_sin` / `__kernel_cos`, < 1 ulp on [−π/4, π/4]). Larger
//! angles go to the platform's (or libm's) `sin`/`cos`. Checked against `std` in the tests.

// fdlibm's coefficients as published (more digits than an f64 holds; the compiler rounds).
#![allow(clippy::excessive_precision)]

use crate::fdlibm::{C1, C2, C3, C4, C5, C6, ROUNDER, S1, S2, S3, S4, S5, S6};

const PIO2_HI: f64 = 1.570_796_326_734_125_614_17e0; // first 33 bits of π/2
const PIO2_LO: f64 = 6.077_100_506_506_192_249_32e-11; // π/2 − PIO2_HI
const TWO_OVER_PI: f64 = core::f64::consts::FRAC_2_PI;
const LARGE: f64 = 1e5;

#[inline(always)]
fn kernel_sin(x: f64) -> f64 {
    let z = x * x;
    let w = z * z;
    let r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    x + z * x * (S1 + z * r)
}

#[inline(always)]
fn kernel_cos(x: f64) -> f64 {
    let z = x * x;
    let w = z * z;
    let r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let one_minus = 1.0 - hz;
    one_minus + (((1.0 - one_minus) - hz) + z * r)
}

/// (sin x, cos x): one lane of [`sin_cos_lanes`], so that both give the same bits.
#[inline(always)]
pub(crate) fn sin_cos(x: f64) -> (f64, f64) {
    let (mut s, mut c) = ([0.0], [0.0]);
    sin_cos_lanes(&[x], &mut s, &mut c);
    (s[0], c[0])
}

/// sin and cos of every `x[j]` into `s[j]`, `c[j]` (the three slices as long as `x`), as
/// [`sin_cos`] computes them but without a branch per angle, so that the compiler runs
/// several angles at once in vector registers: the quadrant k comes from the rounding trick
/// ([`ROUNDER`]), and the quadrant's swap and signs are bit operations. Angles beyond
/// |x| ≤ 10⁵ go to the library afterwards.
#[inline(always)]
pub(crate) fn sin_cos_lanes(x: &[f64], s: &mut [f64], c: &mut [f64]) {
    let count = x.len().min(s.len()).min(c.len());
    let (x, s, c) = (&x[..count], &mut s[..count], &mut c[..count]);
    for j in 0..count {
        let t = x[j] * TWO_OVER_PI + ROUNDER;
        let q = t.to_bits();
        let k = t - ROUNDER;
        let r = (x[j] - k * PIO2_HI) - k * PIO2_LO;
        let (sr, cr) = (kernel_sin(r).to_bits(), kernel_cos(r).to_bits());
        // Odd quadrants swap sin and cos; sin is negated in quadrants 2 and 3, cos in 1 and 2
        // (the sign bit flipped).
        let swap = (q & 1).wrapping_neg();
        let a = (sr & !swap) | (cr & swap);
        let b = (cr & !swap) | (sr & swap);
        s[j] = f64::from_bits(a ^ ((q & 2) << 62));
        c[j] = f64::from_bits(b ^ ((q.wrapping_add(1) & 2) << 62));
    }
    for j in 0..count {
        if !(x[j].abs() <= LARGE) {
            (s[j], c[j]) = sin_cos_library(x[j]);
        }
    }
}

#[cfg(feature = "std")]
fn sin_cos_library(x: f64) -> (f64, f64) {
    x.sin_cos()
}

#[cfg(not(feature = "std"))]
fn sin_cos_library(x: f64) -> (f64, f64) {
    (libm::sin(x), libm::cos(x))
}

#[cfg(all(test, feature = "std"))]
mod tests {
    use super::{sin_cos, sin_cos_lanes};

    #[test]
    fn matches_std_to_a_few_ulps() {
        let mut worst = 0.0_f64;
        let mut x = -20.0;
        while x <= 20.0 {
            let (s, c) = sin_cos(x);
            worst = worst.max((s - x.sin()).abs()).max((c - x.cos()).abs());
            x += 0.000_731;
        }
        assert!(worst <= 4.0 * f64::EPSILON, "worst error {worst:e}");
        for x in [
            0.0,
            -0.0,
            1e-300,
            core::f64::consts::FRAC_PI_4,
            3.0e4,
            -9.9e4,
        ] {
            let (s, c) = sin_cos(x);
            assert!(
                (s - x.sin()).abs() <= 1e-11 && (c - x.cos()).abs() <= 1e-11,
                "{x}"
            );
        }
        let (s, c) = sin_cos(1e9);
        assert_eq!((s, c), (1e9_f64.sin(), 1e9_f64.cos()));
        assert!(sin_cos(f64::NAN).0.is_nan());
    }

    #[test]
    fn lanes_match_std_to_a_few_ulps_and_send_large_angles_to_the_library() {
        let mut x = [0.0; 64];
        let (mut s, mut c) = ([0.0; 64], [0.0; 64]);
        let mut worst = 0.0_f64;
        let mut start = -20.0;
        while start <= 20.0 {
            for (j, v) in x.iter_mut().enumerate() {
                *v = start + j as f64 * 0.000_731;
            }
            // Odd lengths too, so that a remainder lane is covered.
            sin_cos_lanes(&x[..63], &mut s, &mut c);
            for j in 0..63 {
                worst = worst
                    .max((s[j] - x[j].sin()).abs())
                    .max((c[j] - x[j].cos()).abs());
            }
            start += 0.046;
        }
        assert!(worst <= 4.0 * f64::EPSILON, "worst error {worst:e}");
        // Quadrant edges, both signs, and the library's range.
        let pio4 = core::f64::consts::FRAC_PI_4;
        let edges = [
            0.0,
            -0.0,
            pio4,
            -pio4,
            3.0 * pio4,
            -3.0 * pio4,
            5.0 * pio4,
            -5.0 * pio4,
            7.0 * pio4,
            -7.0 * pio4,
            3.0e4,
            -9.9e4,
            1e9,
            -1e9,
        ];
        let n = edges.len();
        sin_cos_lanes(&edges, &mut s[..n], &mut c[..n]);
        for (j, &v) in edges.iter().enumerate() {
            assert!(
                (s[j] - v.sin()).abs() <= 1e-11 && (c[j] - v.cos()).abs() <= 1e-11,
                "{v}: {} {}",
                s[j],
                c[j]
            );
        }
        sin_cos_lanes(&[f64::NAN, f64::INFINITY], &mut s[..2], &mut c[..2]);
        assert!(s[0].is_nan() && c[0].is_nan() && s[1].is_nan() && c[1].is_nan());
    }
}
