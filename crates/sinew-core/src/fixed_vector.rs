//! A vector of at most [`MAX_TENDONS`] values stored inline: no heap, `Copy`.

use core::fmt;
use core::ops::{Deref, DerefMut};

use crate::MAX_TENDONS;

/// Up to [`MAX_TENDONS`] `f64` values stored inline (no heap). Dereferences to `[f64]`.
///
/// Used for tensions, null vectors and singular values in results and errors, so that neither
/// needs an allocator.
/// Two vectors are equal when their entries are (the storage past `len` is not compared).
#[derive(Clone, Copy)]
pub struct FixedVector {
    data: [f64; MAX_TENDONS],
    len: u8,
}

impl FixedVector {
    /// A vector of `len` zeros. `len` is clamped to [`MAX_TENDONS`].
    pub const fn zeros(len: usize) -> Self {
        let len = if len > MAX_TENDONS { MAX_TENDONS } else { len };
        Self {
            data: [0.0; MAX_TENDONS],
            len: len as u8,
        }
    }

    /// A vector of `len` copies of `value`. `len` is clamped to [`MAX_TENDONS`].
    pub const fn filled(value: f64, len: usize) -> Self {
        let mut v = Self::zeros(len);
        let mut i = 0;
        while i < v.len as usize {
            v.data[i] = value;
            i += 1;
        }
        v
    }

    /// Copies up to [`MAX_TENDONS`] values from `values` (the rest are dropped; where the
    /// length is user input, use [`try_from_slice`](Self::try_from_slice)).
    pub fn from_slice(values: &[f64]) -> Self {
        let mut v = Self::zeros(values.len());
        let len = v.len();
        v.data[..len].copy_from_slice(&values[..len]);
        v
    }

    /// Copies `values`, or `None` if there are more than [`MAX_TENDONS`] of them.
    pub fn try_from_slice(values: &[f64]) -> Option<Self> {
        (values.len() <= MAX_TENDONS).then(|| Self::from_slice(values))
    }

    /// The most entries a vector can hold, [`MAX_TENDONS`].
    pub const CAPACITY: usize = MAX_TENDONS;
}

impl FixedVector {
    /// Replaces the contents with `values` (at most [`MAX_TENDONS`]; the rest are dropped).
    #[inline(always)]
    pub fn set(&mut self, values: &[f64]) {
        let len = values.len().min(MAX_TENDONS);
        self.data[..len].copy_from_slice(&values[..len]);
        self.len = len as u8;
    }
}

impl PartialEq for FixedVector {
    fn eq(&self, other: &Self) -> bool {
        **self == **other
    }
}

impl Default for FixedVector {
    fn default() -> Self {
        Self::zeros(0)
    }
}

impl Deref for FixedVector {
    type Target = [f64];
    fn deref(&self) -> &[f64] {
        &self.data[..self.len as usize]
    }
}

impl DerefMut for FixedVector {
    fn deref_mut(&mut self) -> &mut [f64] {
        &mut self.data[..self.len as usize]
    }
}

impl fmt::Debug for FixedVector {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_list().entries(self.iter()).finish()
    }
}

fn write_list(
    v: &FixedVector,
    f: &mut fmt::Formatter<'_>,
    one: fn(f64, &mut fmt::Formatter<'_>) -> fmt::Result,
) -> fmt::Result {
    f.write_str("[")?;
    for (i, &x) in v.iter().enumerate() {
        if i > 0 {
            f.write_str(", ")?;
        }
        one(x, f)?;
    }
    f.write_str("]")
}

/// Formats as `[1, 2.5, -3]`; a precision applies to each value (`{:.3}`).
impl fmt::Display for FixedVector {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write_list(self, f, |x, f| match f.precision() {
            Some(p) => write!(f, "{x:.p$}"),
            None => write!(f, "{x}"),
        })
    }
}

/// Formats as `[1e0, 2.5e0]`; a precision applies to each value (`{:.3e}`).
impl fmt::LowerExp for FixedVector {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write_list(self, f, |x, f| match f.precision() {
            Some(p) => write!(f, "{x:.p$e}"),
            None => write!(f, "{x:e}"),
        })
    }
}

impl<'a> IntoIterator for &'a FixedVector {
    type Item = &'a f64;
    type IntoIter = core::slice::Iter<'a, f64>;
    fn into_iter(self) -> Self::IntoIter {
        self.iter()
    }
}

impl<'a> IntoIterator for &'a mut FixedVector {
    type Item = &'a mut f64;
    type IntoIter = core::slice::IterMut<'a, f64>;
    fn into_iter(self) -> Self::IntoIter {
        self.iter_mut()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equality_is_of_the_entries_only() {
        let mut a = FixedVector::from_slice(&[1.0, 2.0, 3.0]);
        a.set(&[0.5, 0.5]);
        assert_eq!(a, FixedVector::filled(0.5, 2));
        assert_ne!(a, FixedVector::filled(0.5, 3));
        assert_eq!(
            &*FixedVector::filled(2.0, MAX_TENDONS + 3),
            &[2.0; MAX_TENDONS]
        );
        assert!(FixedVector::try_from_slice(&[0.0; MAX_TENDONS + 1]).is_none());
        assert_eq!(FixedVector::CAPACITY, MAX_TENDONS);
    }
}
