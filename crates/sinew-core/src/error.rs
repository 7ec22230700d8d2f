//! Typed errors for model building, bounds and distribution.
//!
//! Every variant carries the numbers a user needs to fix the input; the messages say what is
//! wrong and what would be right. None of them allocates, so they work without `std`.

use crate::FixedVector;

/// Why a tendon map (R, optional W) was rejected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ModelError {
    /// R has no rows.
    #[error("the tendon map R has no joints (rows); a finger needs at least 1 joint")]
    NoJoints,
    /// R has more rows than [`crate::MAX_JOINTS`].
    #[error("the tendon map R has {joints} joints (rows); at most {max} are supported")]
    TooManyJoints {
        /// Rows given.
        joints: usize,
        /// The supported maximum.
        max: usize,
    },
    /// A row of R does not have n + 1 entries.
    #[error(
        "row {row} of the tendon map R has {len} entries, but a finger with {joints} joints needs \
         exactly {expected} tendons (n + 1)"
    )]
    WrongTendonCount {
        /// Zero-based joint row.
        row: usize,
        /// Entries found in that row.
        len: usize,
        /// Joints n.
        joints: usize,
        /// n + 1.
        expected: usize,
    },
    /// An entry of R is NaN or infinite.
    #[error("R[{row}][{col}] = {value} is not a finite number; radii must be finite metres")]
    NonFiniteRadius {
        /// Joint row.
        row: usize,
        /// Tendon column.
        col: usize,
        /// The value found.
        value: f64,
    },
    /// The radii are all too small, or one is too large, to be a finger's (in metres).
    #[error(
        "the largest radius of R is {largest:e} m, outside [{min:e}, {max:e}] m; radii are in \
         metres (a 10 mm radius is 0.01)"
    )]
    RadiusScale {
        /// The largest |radius| given, m.
        largest: f64,
        /// The smallest accepted largest radius, m.
        min: f64,
        /// The largest accepted radius, m.
        max: f64,
    },
    /// R is not of full row rank n.
    #[error(
        "the tendon map R is rank-deficient (singular values {singular_values:.6e}; the smallest \
         is below {tolerance:.1e} × the largest): some joint torque cannot be produced; check for \
         a joint row that is zero or a multiple of another"
    )]
    RankDeficient {
        /// Singular values of R, largest first.
        singular_values: FixedVector,
        /// Relative tolerance used.
        tolerance: f64,
    },
    /// The null vector of R has entries of both signs or a zero: not tendon-controllable.
    #[error(
        "the finger is not tendon-controllable: the null vector of R, {null_vector:.6}, is not \
         strictly positive, so no set of positive tensions produces zero torque (tendon {tendon} \
         is the offender); flip or re-route tendons so that every tendon can be pulled against \
         the others"
    )]
    NotTendonControllable {
        /// The unit null vector of R (sign chosen so that its sum is non-negative).
        null_vector: FixedVector,
        /// Zero-based index of the first entry that is not positive.
        tendon: usize,
    },
    /// W has the wrong length.
    #[error("the internal-tension row W has {len} entries; it needs one per tendon ({expected})")]
    WrongInternalLength {
        /// Entries in W.
        len: usize,
        /// Tendons n + 1.
        expected: usize,
    },
    /// An entry of W is NaN or infinite.
    #[error("W[{index}] = {value} is not a finite number")]
    NonFiniteInternal {
        /// Zero-based tendon index.
        index: usize,
        /// The value found.
        value: f64,
    },
    /// W is (numerically) in the row space of R: P = [R; W] is singular.
    #[error(
        "P = [R; W] is singular: W has no component along the null vector of R (W·n = \
         {w_dot_null:.3e}); choose W with positive weights, e.g. the null vector itself"
    )]
    SingularP {
        /// W · n, with n the unit null vector of R.
        w_dot_null: f64,
    },
    /// W makes the internal-tension column a of P⁻¹ negative.
    #[error(
        "W gives a non-positive internal-tension column a of P⁻¹ (W·n = {w_dot_null:.3e} < 0): \
         an increase of internal tension t would slacken the tendons; flip the sign of W"
    )]
    NonPositiveInternal {
        /// W · n, with n the unit null vector of R.
        w_dot_null: f64,
    },
    /// Precomputed parts given to [`crate::TendonMap::from_parts`] are inconsistent.
    #[error(
        "the precomputed parts do not invert P: max |P·[A a] − I| = {residual:.3e} (allowed \
         {tolerance:.1e}); recompute A and a from R and W"
    )]
    InconsistentParts {
        /// Largest entry of P·[A a] − I.
        residual: f64,
        /// Tolerance used.
        tolerance: f64,
    },
    /// A precomputed entry of A or a is not finite, or a is not positive.
    #[error("precomputed entry {what}[{index}] = {value} is not valid (finite; a > 0)")]
    InvalidPart {
        /// `"A"` or `"a"`.
        what: &'static str,
        /// Flattened index.
        index: usize,
        /// The value found.
        value: f64,
    },
    /// R is (numerically) rank-deficient, found by the closed form of
    /// [`crate::TendonMap::set_radii`]: the volume |c| / Π_i |R_i| of its rows is too small.
    #[error(
        "the tendon map R is rank-deficient at this posture: the volume of its rows, |minors| /          Π |rows| = {volume:.3e}, is below {tolerance:.1e}; some joint torque cannot be produced          here"
    )]
    NearlySingular {
        /// |c| / Π_i |R_i| ∈ [0, 1], c the signed minors of R.
        volume: f64,
        /// The tolerance used.
        tolerance: f64,
    },
    /// A posture has the wrong number of joint angles.
    #[error("a posture of this finger has {expected} joint angles, got {len}")]
    WrongPostureLength {
        /// Angles given.
        len: usize,
        /// Joints n.
        expected: usize,
    },
    /// The SVD failed to converge (never seen in practice for these sizes).
    #[error("the singular value decomposition of R did not converge")]
    SvdFailed,
}

/// Why tension bounds were rejected.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum BoundsError {
    /// A bound is NaN or infinite.
    #[error("tension bound {which} = {value} N is not a finite number")]
    NonFinite {
        /// `"f_min"` or `"f_max"`.
        which: &'static str,
        /// The value found.
        value: f64,
    },
    /// f_min < 0: tendons can only pull.
    #[error("f_min = {f_min} N is negative; tendons can only pull, so f_min must be ≥ 0")]
    NegativeMin {
        /// The value found.
        f_min: f64,
    },
    /// f_max ≤ f_min.
    #[error("f_max = {f_max} N must be greater than f_min = {f_min} N")]
    MaxNotAboveMin {
        /// Lower bound.
        f_min: f64,
        /// Upper bound.
        f_max: f64,
    },
    /// f_max above [`crate::MAX_TENSION`].
    #[error(
        "f_max = {f_max} N is above the largest tension bound sinew accepts, {max} N; give the \
         tendon's real limit in newtons"
    )]
    TooLarge {
        /// Upper bound given.
        f_max: f64,
        /// The limit.
        max: f64,
    },
    /// f_max below the existence bound of eq. 9 for this finger.
    #[error(
        "f_max = {f_max} N is below the existence bound of eq. 9 for this finger: with f_min = \
         {f_min} N it must be at least {required:.4} N (f_min · max a / min a = f_min · \
         {ratio:.6})"
    )]
    BelowExistenceBound {
        /// Lower bound.
        f_min: f64,
        /// Upper bound given.
        f_max: f64,
        /// The smallest admissible f_max.
        required: f64,
        /// max a / min a of the finger.
        ratio: f64,
    },
}

/// Why a distribution call was refused. The call never returns NaN tensions.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DistributionError {
    /// The torque vector has the wrong length.
    #[error("got {got} joint torques, but this finger has {expected} joints")]
    WrongTorqueCount {
        /// Joints n.
        expected: usize,
        /// Torques given.
        got: usize,
    },
    /// A torque is NaN or infinite.
    #[error("torque on joint {joint} is {value}, not a finite number")]
    NonFiniteTorque {
        /// Zero-based joint index.
        joint: usize,
        /// The value found.
        value: f64,
    },
}

/// Why [`TensionDistributor::distribute_rows`](crate::TensionDistributor::distribute_rows)
/// refused a batch, or the row where it stopped.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum BatchError {
    /// The slices do not make the same number of whole rows (n torques, n + 1 tensions, one
    /// α and one internal tension a row).
    #[error(
        "batch of {alpha} rows for {joints} joints needs {} torques, {} tensions and {alpha} internal tensions; got {taus}, {tensions} and {internal}",
        alpha * joints,
        alpha * (joints + 1)
    )]
    Shape {
        /// Joints n of the finger.
        joints: usize,
        /// Length of the torque slice.
        taus: usize,
        /// Length of the tension slice.
        tensions: usize,
        /// Length of the α slice (the number of rows).
        alpha: usize,
        /// Length of the internal-tension slice.
        internal: usize,
    },
    /// A row's torques were refused (the rows before it are written).
    #[error("row {row}: {error}")]
    Row {
        /// Zero-based row index.
        row: usize,
        /// What was wrong with that row.
        error: DistributionError,
    },
}
