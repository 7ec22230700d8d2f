//! The scalar of the rigid-body dynamics: `f64` for one finger, [`F64x2`] for two fingers of
//! the same shape in the two lanes of one SSE2 register.
//!
//! Lane-wise IEEE addition, subtraction, multiplication and negation give, in each lane,
//! exactly the bits of the scalar operation, and the dynamics (`crate::dynamics`) runs the
//! same generic code for both scalars; so two fingers computed together are bit-identical to
//! each computed alone, with half the arithmetic instructions. The sines and cosines are
//! computed per lane with `f64::sin_cos`.

use core::fmt;
use core::ops::{Add, AddAssign, Mul, MulAssign, Neg, Sub, SubAssign};

use nalgebra::{ClosedAddAssign, ClosedMulAssign, ClosedSubAssign, Scalar};
use num_traits::{One, Zero};

/// A scalar the dynamics can run on: `f64`, or two of them side by side ([`F64x2`]).
pub(crate) trait Lane:
    Scalar
    + Copy
    + Zero
    + One
    + ClosedAddAssign
    + ClosedSubAssign
    + ClosedMulAssign
    + Neg<Output = Self>
{
    /// The sine and cosine of `self`, per lane; a lane whose angle equals the one in `prev`
    /// (a 1:1 mimic joint repeating its master) takes its value from `prev_sc` instead, as the
    /// scalar kinematics always did.
    fn sin_cos_reusing(self, prev: Self, prev_sc: (Self, Self)) -> (Self, Self);

    /// A lane with NaN in every entry (no angle equals it).
    fn nan() -> Self;
}

impl Lane for f64 {
    #[inline(always)]
    fn sin_cos_reusing(self, prev: Self, prev_sc: (Self, Self)) -> (Self, Self) {
        if self == prev {
            prev_sc
        } else {
            self.sin_cos()
        }
    }

    #[inline(always)]
    fn nan() -> Self {
        f64::NAN
    }
}

/// Two `f64` lanes, 16-byte aligned: LLVM keeps them in one SSE2 register (baseline on
/// x86-64) and turns the lane-wise operations below into packed ones.
#[derive(Clone, Copy)]
#[repr(C, align(16))]
pub struct F64x2([f64; 2]);

impl F64x2 {
    /// Lanes `a` (first) and `b` (second).
    #[inline(always)]
    pub fn new(a: f64, b: f64) -> Self {
        Self([a, b])
    }

    /// Both lanes.
    #[inline(always)]
    pub fn lanes(self) -> [f64; 2] {
        self.0
    }

    /// The same value in both lanes.
    #[inline(always)]
    pub fn splat(v: f64) -> Self {
        Self::new(v, v)
    }

    /// Entries `k` and `k + 1` of `a` (one 16-byte load where LLVM can).
    ///
    /// # Panics
    /// If `k + 1` is out of bounds (callers bound `k` visibly).
    #[inline(always)]
    pub fn load(a: &[f64], k: usize) -> Self {
        Self::new(a[k], a[k + 1])
    }

    /// Writes the lanes to entries `k` and `k + 1` of `a`.
    ///
    /// # Panics
    /// If `k + 1` is out of bounds (callers bound `k` visibly).
    #[inline(always)]
    pub fn store(self, a: &mut [f64], k: usize) {
        a[k] = self.0[0];
        a[k + 1] = self.0[1];
    }
}

impl fmt::Debug for F64x2 {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_tuple("F64x2").field(&self.lanes()).finish()
    }
}

impl PartialEq for F64x2 {
    fn eq(&self, o: &Self) -> bool {
        self.lanes() == o.lanes()
    }
}

impl Add for F64x2 {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Self([self.0[0] + o.0[0], self.0[1] + o.0[1]])
    }
}

impl Sub for F64x2 {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Self([self.0[0] - o.0[0], self.0[1] - o.0[1]])
    }
}

impl Mul for F64x2 {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        Self([self.0[0] * o.0[0], self.0[1] * o.0[1]])
    }
}

impl Neg for F64x2 {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Self([-self.0[0], -self.0[1]])
    }
}

impl AddAssign for F64x2 {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}

impl SubAssign for F64x2 {
    #[inline(always)]
    fn sub_assign(&mut self, o: Self) {
        *self = *self - o;
    }
}

impl MulAssign for F64x2 {
    #[inline(always)]
    fn mul_assign(&mut self, o: Self) {
        *self = *self * o;
    }
}

impl Zero for F64x2 {
    #[inline(always)]
    fn zero() -> Self {
        Self([0.0; 2])
    }

    #[inline(always)]
    fn is_zero(&self) -> bool {
        self.lanes() == [0.0; 2]
    }
}

impl One for F64x2 {
    #[inline(always)]
    fn one() -> Self {
        F64x2::splat(1.0)
    }
}

impl Lane for F64x2 {
    #[inline(always)]
    fn sin_cos_reusing(self, prev: Self, prev_sc: (Self, Self)) -> (Self, Self) {
        let ([a, b], [pa, pb]) = (self.lanes(), prev.lanes());
        let ([sa0, sb0], [ca0, cb0]) = (prev_sc.0.lanes(), prev_sc.1.lanes());
        let (sa, ca) = a.sin_cos_reusing(pa, (sa0, ca0));
        let (sb, cb) = b.sin_cos_reusing(pb, (sb0, cb0));
        (F64x2::new(sa, sb), F64x2::new(ca, cb))
    }

    #[inline(always)]
    fn nan() -> Self {
        F64x2::splat(f64::NAN)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lanes_are_the_scalar_operations_bit_for_bit() {
        let xs = [
            0.3,
            -1.7e-9,
            2.0f64.sqrt(),
            -0.0,
            1e300,
            f64::MIN_POSITIVE / 3.0,
        ];
        for &a in &xs {
            for &b in &xs {
                let (va, vb) = (F64x2::new(a, b), F64x2::new(b, a));
                let bits = |v: F64x2| v.lanes().map(f64::to_bits);
                assert_eq!(bits(va + vb), [(a + b).to_bits(), (b + a).to_bits()]);
                assert_eq!(bits(va - vb), [(a - b).to_bits(), (b - a).to_bits()]);
                assert_eq!(bits(va * vb), [(a * b).to_bits(), (b * a).to_bits()]);
                assert_eq!(bits(-va), [(-a).to_bits(), (-b).to_bits()]);
            }
        }
        assert_eq!(F64x2::new(1.0, 2.0).lanes(), [1.0, 2.0]);
    }
}
