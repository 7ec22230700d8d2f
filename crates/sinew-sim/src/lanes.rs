//! The scalar of the rigid-body dynamics: `f64` for one finger, [`F64x2`] for two fingers of
//! the same shape in the two lanes of one SSE2 register.
//!
//! Lane-wise IEEE addition, subtraction, multiplication, division and negation give, in each lane,
//! exactly the bits of the scalar operation, and the dynamics (`crate::dynamics`) runs the
//! same generic code for both scalars; so two fingers computed together are bit-identical to
//! each computed alone, with half the arithmetic instructions. The sines and cosines are
//! the same polynomial for both ([`crate::sincos`]), two angles at once in an `F64x2`.

use core::fmt;
use core::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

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
    + Div<Output = Self>
{
    /// The number of lanes (1 for `f64`).
    const LANES: usize;

    /// Lane `i` (`i < LANES`).
    fn lane(self, i: usize) -> f64;

    /// `v` in every lane.
    fn from_f64(v: f64) -> Self;

    /// Lanes `a` and `b` (`f64`: `a`).
    fn from_lanes(a: f64, b: f64) -> Self;

    /// The quadrant step of [`crate::sincos`], per lane: with q the two lowest bits of
    /// `t`'s representation (k mod 4), (sin, cos) = (s, c), (c, −s), (−s, −c), (−c, s) for
    /// q = 0, 1, 2, 3 (a swap and sign flips: a branch for `f64`, bit operations on both
    /// lanes at once for [`F64x2`]; the same values).
    fn quadrant(t: Self, s: Self, c: Self) -> (Self, Self);

    /// The sine and cosine of `self`, per lane ([`crate::sincos`]); angles equal to the ones
    /// in `prev` (a 1:1 mimic joint repeating its master) take `prev_sc` instead.
    fn sin_cos_reusing(self, prev: Self, prev_sc: (Self, Self)) -> (Self, Self);

    /// A lane with NaN in every entry (no angle equals it).
    fn nan() -> Self;
}

impl Lane for f64 {
    const LANES: usize = 1;

    #[inline(always)]
    fn lane(self, _: usize) -> f64 {
        self
    }

    #[inline(always)]
    fn from_f64(v: f64) -> Self {
        v
    }

    #[inline(always)]
    fn from_lanes(a: f64, _: f64) -> Self {
        a
    }

    #[inline(always)]
    fn quadrant(t: Self, s: Self, c: Self) -> (Self, Self) {
        // The same values as `quadrant_bits` (a negation is the sign flip), by a branch: a
        // joint mostly stays in its quadrant, and the scalar step is latency-bound.
        match t.to_bits() & 3 {
            0 => (s, c),
            1 => (c, -s),
            2 => (-s, -c),
            _ => (-c, s),
        }
    }

    #[inline(always)]
    fn sin_cos_reusing(self, prev: Self, prev_sc: (Self, Self)) -> (Self, Self) {
        if self == prev {
            prev_sc
        } else {
            crate::sincos::sin_cos(self)
        }
    }

    #[inline(always)]
    fn nan() -> Self {
        f64::NAN
    }
}

/// [`Lane::quadrant`] on the representations: q = t mod 4 selects the swap (q odd) and the
/// sign flips (sin negated for q = 2, 3; cos for q = 1, 2), without branches.
#[inline(always)]
fn quadrant_bits(t: u64, s: u64, c: u64) -> (u64, u64) {
    let swap = (t & 1).wrapping_neg();
    let (s1, c1) = ((s & !swap) | (c & swap), (c & !swap) | (s & swap));
    (s1 ^ ((t & 2) << 62), c1 ^ (((t + 1) & 2) << 62))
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

impl Div for F64x2 {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        Self([self.0[0] / o.0[0], self.0[1] / o.0[1]])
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
    const LANES: usize = 2;

    #[inline(always)]
    fn lane(self, i: usize) -> f64 {
        self.0[i & 1]
    }

    #[inline(always)]
    fn from_f64(v: f64) -> Self {
        F64x2::splat(v)
    }

    #[inline(always)]
    fn from_lanes(a: f64, b: f64) -> Self {
        F64x2::new(a, b)
    }

    #[inline(always)]
    fn quadrant(t: Self, s: Self, c: Self) -> (Self, Self) {
        // The same bit operations on both lanes, written lane-wise for packed integer code.
        let bits = |v: Self| v.0.map(f64::to_bits);
        let (t, s, c) = (bits(t), bits(s), bits(c));
        let r0 = quadrant_bits(t[0], s[0], c[0]);
        let r1 = quadrant_bits(t[1], s[1], c[1]);
        (
            Self([f64::from_bits(r0.0), f64::from_bits(r1.0)]),
            Self([f64::from_bits(r0.1), f64::from_bits(r1.1)]),
        )
    }

    #[inline(always)]
    fn sin_cos_reusing(self, prev: Self, prev_sc: (Self, Self)) -> (Self, Self) {
        // Both lanes at once (each lane's value depends on its angle only, so reusing one
        // lane and computing the other would give the same bits).
        if self.lanes() == prev.lanes() {
            prev_sc
        } else {
            crate::sincos::sin_cos(self)
        }
    }

    #[inline(always)]
    fn nan() -> Self {
        F64x2::splat(f64::NAN)
    }
}

/// Lane-wise comparisons, selects and clamps (the tendon side of the step: tensions and
/// drives), each lane's result exactly the scalar operation's: `f64` is the scalar itself,
/// [`F64x2`] does it per lane (a select picks per lane the value the scalar branch would
/// have).
pub(crate) trait Select: Lane {
    /// The result of a lane-wise comparison.
    type Mask: Copy;
    /// Both masks, per lane.
    fn and_masks(a: Self::Mask, b: Self::Mask) -> Self::Mask;
    /// Some lane of the mask is set.
    fn any(m: Self::Mask) -> bool;
    /// `self > o` per lane.
    fn gt_lanes(self, o: Self) -> Self::Mask;
    /// `self < o` per lane.
    fn lt_lanes(self, o: Self) -> Self::Mask;
    /// `self == o` per lane.
    fn eq_lanes(self, o: Self) -> Self::Mask;
    /// `if mask { a } else { b }` per lane.
    fn select(mask: Self::Mask, a: Self, b: Self) -> Self;
    /// `f64::min` per lane.
    fn min_lanes(self, o: Self) -> Self;
    /// `f64::abs` per lane.
    fn abs_lanes(self) -> Self;
    /// `f64::exp` per lane (the C library's, one call per lane).
    fn exp_lanes(self) -> Self;
    /// `f64::max` per lane.
    fn max_lanes(self, o: Self) -> Self;
    /// `f64::clamp` per lane (`lo ≤ hi`).
    fn clamp_lanes(self, lo: Self, hi: Self) -> Self;
}

impl Select for f64 {
    type Mask = bool;
    #[inline(always)]
    fn and_masks(a: bool, b: bool) -> bool {
        a && b
    }
    #[inline(always)]
    fn any(m: bool) -> bool {
        m
    }
    #[inline(always)]
    fn gt_lanes(self, o: Self) -> bool {
        self > o
    }
    #[inline(always)]
    fn lt_lanes(self, o: Self) -> bool {
        self < o
    }
    #[inline(always)]
    fn eq_lanes(self, o: Self) -> bool {
        self == o
    }
    #[inline(always)]
    fn select(mask: bool, a: Self, b: Self) -> Self {
        if mask { a } else { b }
    }
    #[inline(always)]
    fn min_lanes(self, o: Self) -> Self {
        self.min(o)
    }
    #[inline(always)]
    fn abs_lanes(self) -> Self {
        self.abs()
    }
    #[inline(always)]
    fn exp_lanes(self) -> Self {
        self.exp()
    }
    #[inline(always)]
    fn max_lanes(self, o: Self) -> Self {
        self.max(o)
    }
    #[inline(always)]
    fn clamp_lanes(self, lo: Self, hi: Self) -> Self {
        self.clamp(lo, hi)
    }
}

impl Select for F64x2 {
    type Mask = [bool; 2];
    #[inline(always)]
    fn and_masks(a: [bool; 2], b: [bool; 2]) -> [bool; 2] {
        [a[0] && b[0], a[1] && b[1]]
    }
    #[inline(always)]
    fn any(m: [bool; 2]) -> bool {
        m[0] | m[1]
    }
    #[inline(always)]
    fn gt_lanes(self, o: Self) -> [bool; 2] {
        [self.0[0] > o.0[0], self.0[1] > o.0[1]]
    }
    #[inline(always)]
    fn lt_lanes(self, o: Self) -> [bool; 2] {
        [self.0[0] < o.0[0], self.0[1] < o.0[1]]
    }
    #[inline(always)]
    fn eq_lanes(self, o: Self) -> [bool; 2] {
        [self.0[0] == o.0[0], self.0[1] == o.0[1]]
    }
    #[inline(always)]
    fn select(mask: [bool; 2], a: Self, b: Self) -> Self {
        Self([
            if mask[0] { a.0[0] } else { b.0[0] },
            if mask[1] { a.0[1] } else { b.0[1] },
        ])
    }
    #[inline(always)]
    fn min_lanes(self, o: Self) -> Self {
        Self([self.0[0].min(o.0[0]), self.0[1].min(o.0[1])])
    }
    #[inline(always)]
    fn abs_lanes(self) -> Self {
        Self([self.0[0].abs(), self.0[1].abs()])
    }
    #[inline(always)]
    fn exp_lanes(self) -> Self {
        Self([self.0[0].exp(), self.0[1].exp()])
    }
    #[inline(always)]
    fn max_lanes(self, o: Self) -> Self {
        Self([self.0[0].max(o.0[0]), self.0[1].max(o.0[1])])
    }
    /// `f64::clamp`'s own steps (raise to `lo` below it, then lower to `hi` above it), per
    /// lane, without its check of `lo ≤ hi` (the callers' bounds are validated).
    #[inline(always)]
    fn clamp_lanes(self, lo: Self, hi: Self) -> Self {
        let x = Self::select(self.lt_lanes(lo), lo, self);
        Self::select(x.gt_lanes(hi), hi, x)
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
                assert_eq!(bits(va / vb), [(a / b).to_bits(), (b / a).to_bits()]);
            }
        }
        assert_eq!(F64x2::new(1.0, 2.0).lanes(), [1.0, 2.0]);
    }

    #[test]
    fn selects_and_clamps_are_the_scalar_ones_bit_for_bit() {
        let xs = [0.3, -0.3, -0.0, 0.0, 2.5, -2.5, f64::NAN, f64::INFINITY];
        let bits = |v: F64x2| v.lanes().map(f64::to_bits);
        for &a in &xs {
            for &b in &xs {
                let (va, vb) = (F64x2::new(a, b), F64x2::new(b, a));
                let (lo, hi) = (F64x2::splat(-1.0), F64x2::splat(1.0));
                assert_eq!(
                    bits(va.clamp_lanes(lo, hi)),
                    [a.clamp(-1.0, 1.0).to_bits(), b.clamp(-1.0, 1.0).to_bits()]
                );
                assert_eq!(bits(va.abs_lanes()), [a.abs().to_bits(), b.abs().to_bits()]);
                assert_eq!(bits(va.exp_lanes()), [a.exp().to_bits(), b.exp().to_bits()]);
                assert_eq!(
                    bits(va.min_lanes(vb)),
                    [a.min(b).to_bits(), b.min(a).to_bits()]
                );
                assert_eq!(
                    bits(va.max_lanes(vb)),
                    [a.max(b).to_bits(), b.max(a).to_bits()]
                );
                let pick = |m: [bool; 2]| bits(F64x2::select(m, va, vb));
                let scalar = |m: bool, x: f64, y: f64| if m { x } else { y }.to_bits();
                assert_eq!(
                    pick(va.gt_lanes(vb)),
                    [scalar(a > b, a, b), scalar(b > a, b, a)]
                );
                assert_eq!(
                    pick(va.lt_lanes(vb)),
                    [scalar(a < b, a, b), scalar(b < a, b, a)]
                );
                assert_eq!(
                    pick(va.eq_lanes(vb)),
                    [scalar(a == b, a, b), scalar(b == a, b, a)]
                );
                let both = F64x2::and_masks(va.gt_lanes(vb), va.lt_lanes(F64x2::splat(1.0)));
                assert_eq!(
                    pick(both),
                    [
                        scalar(a > b && a < 1.0, a, b),
                        scalar(b > a && b < 1.0, b, a)
                    ]
                );
            }
        }
    }
}
