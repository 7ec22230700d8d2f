//! The laws of Sec. III, one function per equation, in the order a tick applies them
//! (`FingerController::tick` calls them; `docs/controllers.md` has the pipeline):
//!
//! 1. [`eq13_desired_torque`]: τ_d = K (q_d − q) (eq. 13), its impedance extension, or the
//!    commanded torque;
//! 2. the distribution of Sec. II (eq. 14, in `sinew-core`);
//! 3. the error the tension law acts on: [`eq18_tension_error`] (tendon-space, f_d − f) or
//!    [`eq22_torque_error`] (joint-space, τ̄_d − P f with τ̄ = P f from eq. 1);
//! 4. the correction: v itself (eq. 18) or [`eq22_correction`] (Pᵀ v, eq. 22), with v the
//!    gains times the error (and the PI baselines' integrals).
//!
//! All work on fixed-size arrays for n = N joints and M = N + 1 tendons, inline.

use sinew_core::{MAX_JOINTS, MAX_TENDONS};

pub(crate) use crate::gains::TorqueMode;

/// Eq. 13 and its extensions: the desired joint torques τ_d, N·m.
/// * stiffness: τ_d = K (q_d − q + z) + τ_ff (z the position integrator's state, already in
///   `q_err`);
/// * impedance: τ_d = K (q_d − q + z) + D (q̇_d − q̇) + τ_ff, with q̇ from `q_dot()`;
/// * torque: τ_d = τ (the setpoint).
#[inline(always)]
pub(crate) fn eq13_desired_torque<const N: usize>(
    mode: TorqueMode,
    stiffness: &[f64; MAX_JOINTS],
    damping: &[f64; MAX_JOINTS],
    q_err: &[f64; N],
    q_dot: impl FnOnce() -> [f64; N],
    q_dot_d: &[f64; MAX_JOINTS],
    tau: &[f64; MAX_JOINTS],
) -> [f64; N] {
    let mut out = [0.0; N];
    match mode {
        TorqueMode::Torque => out.copy_from_slice(&tau[..N]),
        TorqueMode::Stiffness => {
            for i in 0..N {
                out[i] = stiffness[i] * q_err[i] + tau[i];
            }
        }
        TorqueMode::Impedance => {
            let q_dot = q_dot();
            for i in 0..N {
                out[i] = stiffness[i] * q_err[i] + damping[i] * (q_dot_d[i] - q_dot[i]) + tau[i];
            }
        }
    }
    out
}

/// Eq. 18's error (tendon-space law, eqs. 14–18): e_k = f_d,k − f_k, with the desired
/// tensions f_d raised along a by `raise` ≥ 0 (the taut guard's lift of the internal tension;
/// 0 leaves eq. 18 as printed).
#[inline(always)]
pub(crate) fn eq18_tension_error<const M: usize>(
    f_d: &[f64; M],
    a: &[f64; MAX_TENDONS],
    raise: f64,
    f: &[f64; MAX_TENDONS],
) -> [f64; M] {
    let mut e = [0.0; M];
    for k in 0..M {
        e[k] = f_d[k] + a[k] * raise - f[k];
    }
    e
}

/// Eq. 22's error (joint-space law, eqs. 19–22): τ̄_d − τ̄ with τ̄ = P f (eq. 1) and
/// τ̄_d = (α τ_d, t_d); the internal entry is raised to at least `lift` (the taut guard;
/// −∞ leaves eq. 22 as printed). P's rows are R (n) then W.
#[inline(always)]
pub(crate) fn eq22_torque_error<const N: usize, const M: usize>(
    p: &[[f64; MAX_TENDONS]; MAX_TENDONS],
    f: &[f64; MAX_TENDONS],
    alpha: f64,
    tau: &[f64; N],
    t_d: f64,
    lift: f64,
) -> [f64; M] {
    let mut e = [0.0; M];
    for i in 0..M {
        let mut acc = 0.0;
        for k in 0..M {
            acc += p[i][k] * f[k];
        }
        e[i] = if i < N {
            alpha * tau[i] - acc
        } else {
            (t_d - acc).max(lift)
        };
    }
    e
}

/// Eq. 22's correction Δx = Pᵀ v (v = K_p times the error of [`eq22_torque_error`]).
#[inline(always)]
pub(crate) fn eq22_correction<const M: usize>(
    p: &[[f64; MAX_TENDONS]; MAX_TENDONS],
    v: &[f64; M],
) -> [f64; M] {
    let mut dx = [0.0; M];
    for k in 0..M {
        let mut acc = 0.0;
        for i in 0..M {
            acc += p[i][k] * v[i];
        }
        dx[k] = acc;
    }
    dx
}
