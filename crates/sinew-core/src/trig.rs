//! sin and cos together for the routing's joint angles, without `std` and faster than a
//! general library call for the angles a finger has.
//!
//! |x| ≤ 10⁵ rad: reduced to r ∈ [−π/4, π/4] by x = k π/2 + r (Cody–Waite, π/2 in a 33-bit
//! head and its tail, exact in k π/2 for |k| < 2²⁰), then fdlibm's minimax kernels (the
//! coefficients of its `__kernel_sin` / `__kernel_cos`, < 1 ulp on [−π/4, π/4]). Larger
//! angles go to the platform's (or libm's) `sin`/`cos`. Checked against `std` in the tests.

// fdlibm's coefficients as published (more digits than an f64 holds; the compiler rounds).
#![allow(clippy::excessive_precision)]
const PIO2_HI: f64 = 1.570_796_326_734_125_614_17e0; // first 33 bits of π/2
const PIO2_LO: f64 = 6.077_100_506_506_192_249_32e-11; // π/2 − PIO2_HI
const TWO_OVER_PI: f64 = core::f64::consts::FRAC_2_PI;
const LARGE: f64 = 1e5;

const S1: f64 = -1.666_666_666_666_663_243_48e-1;
const S2: f64 = 8.333_333_333_322_489_461_24e-3;
const S3: f64 = -1.984_126_982_985_794_931_34e-4;
const S4: f64 = 2.755_731_370_707_006_767_89e-6;
const S5: f64 = -2.505_076_025_340_686_341_95e-8;
const S6: f64 = 1.589_690_995_211_550_102_21e-10;

const C1: f64 = 4.166_666_666_666_660_190_37e-2;
const C2: f64 = -1.388_888_888_887_410_957_49e-3;
const C3: f64 = 2.480_158_728_947_672_941_78e-5;
const C4: f64 = -2.755_731_435_139_066_330_35e-7;
const C5: f64 = 2.087_572_321_298_174_827_90e-9;
const C6: f64 = -1.135_964_755_778_819_482_65e-11;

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

/// (sin x, cos x).
#[inline(always)]
pub(crate) fn sin_cos(x: f64) -> (f64, f64) {
    if !(x.abs() <= LARGE) {
        return sin_cos_library(x);
    }
    let k = round(x * TWO_OVER_PI);
    let r = (x - k * PIO2_HI) - k * PIO2_LO;
    let (s, c) = (kernel_sin(r), kernel_cos(r));
    match (k as i64) & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// Round half away from zero, for |x| ≤ 10⁵ · 2/π (no `std` needed).
#[inline(always)]
fn round(x: f64) -> f64 {
    let t = (x + if x < 0.0 { -0.5 } else { 0.5 }) as i64;
    t as f64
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
    use super::sin_cos;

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
}
