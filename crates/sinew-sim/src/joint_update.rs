//! The joint side of the semi-implicit step (`finger_sim`, "Per step", step 5):
//! (M + h D) q̈ = τ − h(q, q̇), then q̇⁺ = q̇ + h q̈ and q⁺ = q + h q̇⁺.
//!
//! Generic over the lane type: `f64` for one finger, or two fingers of the same shape in the
//! lanes of [`F64x2`](crate::lanes::F64x2) (a hand's pair, whose M and h are computed in lanes
//! already), so a pair builds, solves and integrates its two systems at once. Each lane does
//! the scalar operations in the scalar order: the same bits.

use crate::chain::{FingerChain, MAX_ACTUATED, MAX_BODIES};
use crate::lanes::{F64x2, Lane};

/// What a finger's own step (tendons, stops, damping, friction, external torques) gives the
/// joint update. Only the first n joint and nb body entries are used.
#[derive(Debug, Clone, Copy)]
pub(crate) struct JointInputs {
    /// The tendon torques τ_t = R f_f (eq. 1), N·m.
    pub tendon: [f64; MAX_ACTUATED],
    /// The other joint torques: stops, damping and friction projected on the actuated
    /// joints, plus the external torques, N·m.
    pub other: [f64; MAX_ACTUATED],
    /// Per body, h G² times its damping slope: its term on M's diagonal (h D), N·m·s².
    pub diag: [f64; MAX_BODIES],
}

impl JointInputs {
    /// Zeroed.
    pub(crate) fn new() -> Self {
        Self {
            tendon: [0.0; MAX_ACTUATED],
            other: [0.0; MAX_ACTUATED],
            diag: [0.0; MAX_BODIES],
        }
    }
}

/// [`JointInputs`] in the lane type `T`: one finger's for `f64`, a pair's (one finger per
/// lane, packed as read) for [`F64x2`].
pub(crate) trait JointSource<T> {
    /// Tendon torque of joint `i`.
    fn tendon(&self, i: usize) -> T;
    /// The other torques of joint `i`.
    fn other(&self, i: usize) -> T;
    /// The diagonal term of body `j`.
    fn diag(&self, j: usize) -> T;
}

impl JointSource<f64> for JointInputs {
    #[inline(always)]
    fn tendon(&self, i: usize) -> f64 {
        self.tendon[i]
    }
    #[inline(always)]
    fn other(&self, i: usize) -> f64 {
        self.other[i]
    }
    #[inline(always)]
    fn diag(&self, j: usize) -> f64 {
        self.diag[j]
    }
}

impl JointSource<F64x2> for [JointInputs; 2] {
    #[inline(always)]
    fn tendon(&self, i: usize) -> F64x2 {
        F64x2::new(self[0].tendon[i], self[1].tendon[i])
    }
    #[inline(always)]
    fn other(&self, i: usize) -> F64x2 {
        F64x2::new(self[0].other[i], self[1].other[i])
    }
    #[inline(always)]
    fn diag(&self, j: usize) -> F64x2 {
        F64x2::new(self[0].diag[j], self[1].diag[j])
    }
}

/// (M + h D) in `a` (M(q) on entry) and τ − h in `rhs`, for `chain`'s joints (a pair's
/// chains have the same masters): each body's diagonal term added to its master joint, in
/// body order, and τ_t + (τ_other − h) per joint.
#[inline]
pub(crate) fn semi_implicit_system<T: Lane>(
    chain: &FingerChain,
    a: &mut [[T; MAX_ACTUATED]; MAX_ACTUATED],
    h: &[T; MAX_ACTUATED],
    inputs: &impl JointSource<T>,
    rhs: &mut [T; MAX_ACTUATED],
) {
    let n = chain.joints().min(MAX_ACTUATED);
    for j in 0..chain.bodies().min(MAX_BODIES) {
        let (mj, _) = chain.master_of(j);
        a[mj][mj] += inputs.diag(j);
    }
    for i in 0..n {
        rhs[i] = inputs.tendon(i) + (inputs.other(i) - h[i]);
    }
}

/// The semi-implicit Euler update of the first `n` joints: q̇⁺ = q̇ + h q̈, q⁺ = q + h q̇⁺.
#[inline]
pub(crate) fn semi_implicit_joints<T: Lane>(
    n: usize,
    dt: T,
    q: &[T; MAX_ACTUATED],
    qd: &[T; MAX_ACTUATED],
    qdd: &[T; MAX_ACTUATED],
    q1: &mut [T; MAX_ACTUATED],
    qd1: &mut [T; MAX_ACTUATED],
) {
    for i in 0..n.min(MAX_ACTUATED) {
        qd1[i] = qd[i] + dt * qdd[i];
        q1[i] = q[i] + dt * qd1[i];
    }
}
