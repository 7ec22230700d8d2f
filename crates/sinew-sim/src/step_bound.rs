//! The largest stable physics step of a finger model, derived from its stiffnesses and
//! inertias (see `docs/simulation.md`, "Step bound").
//!
//! The integrator (`finger_sim`) is semi-implicit Euler with the joint damping, joint
//! friction, stop damping, actuator loop damping and conduit state treated implicitly. What
//! stays explicit is the stiffness of the tendons, of the actuator position loops and of the
//! stops, and the tendon damping. Linearised about a configuration q, the coupled finger and
//! drives are M_s ÿ + C_s ẏ + K_s y = 0 over y = (q, x), with
//!
//! M_s = diag(M(q), m_a),  K_s = [[R K̃ Rᵀ + Gᵀ K_stop G, −R K̃], [−K̃ Rᵀ, K̃ + K_p]],
//!
//! K̃ = diag(k_s,k · e^{μ_s,k Θ_k}) (the conduit can raise the actuator-side force by at most that
//! ratio) and C_s of the same shape with c_s in place of k_s. For a mode with ω² = λ_max(M_s⁻¹K_s)
//! and explicit damping rate λ_c = λ_max(M_s⁻¹C_s), semi-implicit Euler on ÿ = −ω² y − λ_c ẏ
//! is stable for h < 2 / (λ_c/2 + √(ω² + λ_c²/4)) (for λ_c = 0 the classic ω h < 2). M depends
//! on q, so the bound is the minimum over sampled configurations (the corners and centre of the
//! joint ranges), times the safety factor [`STEP_SAFETY`].
//!
//! The drives' integral terms are one more, explicit state per drive. Their corner ω_i is far
//! below ω_a, but the bound checks it: for each drive alone, against a slack tendon and against
//! a tendon tied to a locked finger (load stiffness k̃), the one-step map of (x, ẋ, I) —
//! ẋ⁺ = (m_a ẋ + h (−(k_p + k_load) x + I)) / (m_a + h (k_d + b_a)), x⁺ = x + h ẋ⁺,
//! I⁺ = I − h k_i x — must have spectral radius ≤ 1; the largest such h (bisection), times
//! [`STEP_SAFETY`], caps the bound.
//!
//! ## The implicit step
//! For [`Integrator::Implicit`] the stiffnesses and tendon damping above are in the step's
//! Jacobian and the drives' integral terms are taken at the θ point, and the θ-method is
//! stable for every step on that linear system; the same one-step check of each drive (with
//! the θ-method's drive update) still runs and passes, so the bound is [`IMPLICIT_STEP_CAP`]
//! (see `derive_implicit` and `docs/simulation.md`).
//!
//! ## Guided fingers
//! With guide sites the moment arms R(q) change over the workspace (the chain's joint limits,
//! [−π, π] for a joint without). The routing is first evaluated on a grid of the workspace
//! ([`routing_grid_points`] per joint, endpoints included, so the corners are sampled) for
//! the largest |R_ik| and the largest |∂R_ik/∂q_l| (central differences). At every mass
//! sample the bound is then taken twice and the smaller kept: with R(q) there (the
//! linearisation at that posture) and with the *envelope* R̂_ik = ±max_q |R_ik(q)|, signed as
//! R_ik(q) there (the largest arms found anywhere, against the inertia here). Both add the
//! geometric stiffness of the tensions, ∂(R(q) f)/∂q, bounded by the diagonal
//! D_ii = Σ_l Σ_k F_k max_q |∂R_ik/∂q_l| (Gershgorin: D ± K_geo is positive semidefinite),
//! with F_k = F_max,k e^{μ_s,k Θ_k} the finger-side tension a saturated drive can hold. A
//! finger without routing takes none of this and gets the same bound as before.
//!
//! ## Bounded work
//! Every matrix entry is checked finite before an eigenvalue iteration sees it
//! ([`SimError::StepBoundInput`]: k_p = m_a ω_a² overflows for an absurd drive, and an
//! iteration on NaN or infinite entries need never converge). Each eigenvalue iteration
//! stops after [`EIGEN_MAX_ITERATIONS`] sweeps ([`SimError::StepBoundNoConvergence`]), the
//! bisection of a drive's step after 60 halvings; the sample counts are fixed by n.

use nalgebra::{DMatrix, Schur, SymmetricEigen};

use sinew_core::{MAX_TENDONS, RoutingEval, TendonRouting};

use crate::SimError;
use crate::actuator::ActuatorParams;
use crate::chain::{FingerChain, MAX_ACTUATED};
use crate::conduit::ConduitParams;
use crate::contact::{HardStop, StopParams};
use crate::dynamics::{JointMatrix, Kinematics};
use crate::integrator::{IMPLICIT_THETA, Integrator};
use crate::tendon::TendonParams;

/// Fraction of the derived stability limit that is accepted as the largest step (margin for
/// configurations between the samples and for the nonlinear terms).
pub const STEP_SAFETY: f64 = 0.8;

/// Most iterations one eigenvalue computation of the bound may take (a converging one takes a
/// few per eigenvalue on these matrices of at most 2 · 6 + 1 rows).
pub const EIGEN_MAX_ITERATIONS: usize = 10_000;

/// The first non-finite entry of `m`, as [`SimError::StepBoundInput`] naming `what`.
fn finite_entries(what: &'static str, m: &DMatrix<f64>) -> Result<(), SimError> {
    match m.iter().find(|x| !x.is_finite()) {
        Some(&value) => Err(SimError::StepBoundInput { what, value }),
        None => Ok(()),
    }
}

/// The largest eigenvalue (at least 0) of the symmetric matrix L⁻¹ `mat` L⁻ᵀ, bounded work.
fn lambda_max(linv: &DMatrix<f64>, mat: &DMatrix<f64>) -> Result<f64, SimError> {
    let s = linv * mat * linv.transpose();
    let s = 0.5 * (&s + s.transpose());
    finite_entries("an entry of M⁻¹K (mass-normalised stiffness)", &s)?;
    let eig = SymmetricEigen::try_new(s, f64::EPSILON, EIGEN_MAX_ITERATIONS).ok_or(
        SimError::StepBoundNoConvergence {
            what: "symmetric eigenvalue iteration of M⁻¹K",
            iterations: EIGEN_MAX_ITERATIONS,
        },
    )?;
    Ok(eig.eigenvalues.max().max(0.0))
}

/// The largest stable step and what limits it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepBound {
    /// Largest accepted physics step, s (already multiplied by [`STEP_SAFETY`]).
    pub max_step: f64,
    /// Highest natural frequency ω_max found, rad/s.
    pub omega_max: f64,
    /// The stiffness that dominates ω_max.
    pub limited_by: &'static str,
}

/// Inputs of the bound (borrowed from the finger model being built).
pub(crate) struct BoundInputs<'a> {
    pub chain: &'a FingerChain,
    pub radii: &'a [[f64; MAX_TENDONS]; MAX_ACTUATED],
    /// A guided finger's routing (then `radii` is unused).
    pub routing: Option<&'a TendonRouting>,
    pub tendons: &'a [TendonParams],
    pub conduits: &'a [ConduitParams],
    pub actuators: &'a [ActuatorParams],
    pub limit_stops: &'a StopParams,
    pub hard_stops: &'a [HardStop],
    /// The scheme the bound is for.
    pub integrator: Integrator,
}

const KIND_TENDON: &str = "tendon stiffness reflected through R into joint space";
const KIND_ACTUATOR: &str = "actuator position loop (k_p against the drive mass)";
const KIND_STOP: &str = "joint-limit and contact stop stiffness";
const KIND_DRIVE_INTEGRAL: &str = "actuator position loop with its integral term";
const KIND_IMPLICIT_CAP: &str = "accuracy cap of the implicit step (no explicit stiffness left)";

/// The largest step [`Integrator::Implicit`] accepts when no explicit term limits it, s
/// (before [`STEP_SAFETY`]). **Assumption** (an accuracy cap, not a stability limit): at
/// 5 ms a drive at the default 40 Hz bandwidth is resolved with ω_a h ≈ 1.26.
pub const IMPLICIT_STEP_CAP: f64 = 5e-3;

/// Moment arms, rows = joints.
type Arms = [[f64; MAX_TENDONS]; MAX_ACTUATED];

/// Grid points per joint at which a guided finger's routing is sampled for the step bound
/// (endpoints of the joint range included): 17 for 1–2 joints, 9 for 3, 5 for 4, 3 for 5–6,
/// 2 (the corners) beyond, so at most a few thousand evaluations.
pub fn routing_grid_points(joints: usize) -> usize {
    match joints {
        0..=2 => 17,
        3 => 9,
        4 => 5,
        5 | 6 => 3,
        _ => 2,
    }
}

/// Angle step of the central differences for ∂R/∂q, rad.
const DIFF_STEP: f64 = 1e-6;

/// What the bound needs of a guided finger's routing over its workspace.
struct RoutingEnvelope {
    /// max_q |R_ik(q)|.
    arms: Arms,
    /// The geometric-stiffness bound D_ii (see the module docs), N·m/rad.
    geometric: [f64; MAX_ACTUATED],
}

/// Samples `routing` over the workspace of `chain` (see the module docs).
fn routing_envelope(inp: &BoundInputs<'_>, routing: &TendonRouting) -> RoutingEnvelope {
    let chain = inp.chain;
    let n = chain.joints();
    let m = inp.tendons.len();
    let mut range = [(0.0, 0.0); MAX_ACTUATED];
    for (a, r) in range.iter_mut().enumerate().take(n) {
        *r = chain
            .joint_limits(a)
            .unwrap_or((-std::f64::consts::PI, std::f64::consts::PI));
    }
    let g = routing_grid_points(n);
    let count = g.pow(n as u32);
    let mut arms = [[0.0; MAX_TENDONS]; MAX_ACTUATED];
    // max |∂R_ik/∂q_l|, [i][k][l].
    let mut slope = [[[0.0; MAX_ACTUATED]; MAX_TENDONS]; MAX_ACTUATED];
    let mut eval = RoutingEval::default();
    let mut plus = RoutingEval::default();
    for s in 0..count {
        let mut q = [0.0; MAX_ACTUATED];
        let mut idx = s;
        for a in 0..n {
            let (lo, hi) = range[a];
            q[a] = lo + (hi - lo) * (idx % g) as f64 / (g - 1) as f64;
            idx /= g;
        }
        routing.evaluate(&q[..n], &mut eval);
        for i in 0..n {
            for k in 0..m {
                arms[i][k] = f64::max(arms[i][k], eval.radii[i][k].abs());
            }
        }
        for l in 0..n {
            let mut qp = q;
            qp[l] += DIFF_STEP;
            routing.evaluate(&qp[..n], &mut plus);
            qp[l] -= 2.0 * DIFF_STEP;
            routing.evaluate(&qp[..n], &mut eval);
            for i in 0..n {
                for k in 0..m {
                    let d = ((plus.radii[i][k] - eval.radii[i][k]) / (2.0 * DIFF_STEP)).abs();
                    slope[i][k][l] = f64::max(slope[i][k][l], d);
                }
            }
        }
    }
    let mut geometric = [0.0; MAX_ACTUATED];
    for i in 0..n {
        for k in 0..m {
            let tension = inp.actuators[k].force_limit * inp.conduits[k].max_ratio();
            geometric[i] += tension * slope[i][k][..n].iter().sum::<f64>();
        }
    }
    RoutingEnvelope { arms, geometric }
}

/// The tendon stiffness and damping blocks of K_s and C_s for moment arms `radii`.
fn tendon_matrices(
    inp: &BoundInputs<'_>,
    radii: &Arms,
    dof: usize,
) -> (DMatrix<f64>, DMatrix<f64>) {
    let n = inp.chain.joints();
    let mut k_tendon = DMatrix::<f64>::zeros(dof, dof);
    let mut c_tendon = DMatrix::<f64>::zeros(dof, dof);
    for k in 0..inp.tendons.len() {
        let ratio = inp.conduits[k].max_ratio();
        let ks = inp.tendons[k].stiffness * ratio;
        let cs = inp.tendons[k].damping * ratio;
        for (mat, s) in [(&mut k_tendon, ks), (&mut c_tendon, cs)] {
            for i in 0..n {
                for l in 0..n {
                    mat[(i, l)] += s * radii[i][k] * radii[l][k];
                }
                mat[(i, n + k)] -= s * radii[i][k];
                mat[(n + k, i)] -= s * radii[i][k];
            }
            mat[(n + k, n + k)] += s;
        }
    }
    (k_tendon, c_tendon)
}

/// Lowers `best` to the bound of one linearisation (mass factor `linv`, tendon blocks
/// `k_tendon`, `c_tendon`) if it is smaller.
fn consider(
    best: &mut StepBound,
    linv: &DMatrix<f64>,
    k_tendon: &DMatrix<f64>,
    c_tendon: &DMatrix<f64>,
    k_act: &DMatrix<f64>,
    k_stop: &DMatrix<f64>,
) -> Result<(), SimError> {
    let lam = |mat: &DMatrix<f64>| lambda_max(linv, mat);
    finite_entries("an entry of the tendon stiffness matrix", k_tendon)?;
    finite_entries("an entry of the tendon damping matrix", c_tendon)?;
    let k_all = k_tendon + k_act + k_stop;
    let lk = lam(&k_all)?;
    let lc = lam(c_tendon)?;
    let h = 2.0 / (0.5 * lc + (lk + 0.25 * lc * lc).sqrt());
    if h < best.max_step {
        let parts = [
            (lam(k_tendon)?, KIND_TENDON),
            (lam(k_act)?, KIND_ACTUATOR),
            (lam(k_stop)?, KIND_STOP),
        ];
        let mut limited_by = KIND_TENDON;
        let mut top = -1.0;
        for (v, kind) in parts {
            if v > top {
                top = v;
                limited_by = kind;
            }
        }
        *best = StepBound {
            max_step: h,
            omega_max: lk.sqrt(),
            limited_by,
        };
    }
    Ok(())
}

/// Derives the bound for the inputs' integrator. Allocates (construction time only).
pub(crate) fn derive(inp: &BoundInputs<'_>) -> Result<StepBound, SimError> {
    match inp.integrator {
        Integrator::Implicit => derive_implicit(inp),
        _ => derive_semi_implicit(inp),
    }
}

/// The sampled postures of the bound (the corners and centre of the joint ranges, see the
/// module docs): calls `visit(q, L⁻¹)` with `L` the Cholesky factor of the mass matrix of
/// the joints and `extra_mass` (one diagonal entry per drive, appended) at each.
fn for_each_sample(
    chain: &FingerChain,
    extra_mass: &[f64],
    mut visit: impl FnMut(&[f64; MAX_ACTUATED], &DMatrix<f64>) -> Result<(), SimError>,
) -> Result<(), SimError> {
    let n = chain.joints();
    let dof = n + extra_mass.len();
    let mut values = [[0.0; 3]; MAX_ACTUATED];
    for a in 0..n {
        let lim = chain
            .body_specs()
            .iter()
            .find(|b| b.coupling == crate::chain::Coupling::Actuated(a))
            .and_then(|b| b.limits);
        values[a] = match lim {
            Some((lo, hi)) => [lo, 0.5 * (lo + hi), hi],
            None => [
                -std::f64::consts::FRAC_PI_2,
                0.0,
                std::f64::consts::FRAC_PI_2,
            ],
        };
    }
    let grid = n <= 6;
    let count = if grid {
        3usize.pow(n as u32)
    } else {
        1 + 2 * n
    };
    let mut kin = Kinematics::new();
    let mut mm: JointMatrix = [[0.0; MAX_ACTUATED]; MAX_ACTUATED];
    let zero = [0.0; MAX_ACTUATED];
    for s in 0..count {
        let mut q = [0.0; MAX_ACTUATED];
        if grid {
            let mut idx = s;
            for a in 0..n {
                q[a] = values[a][idx % 3];
                idx /= 3;
            }
        } else {
            for a in 0..n {
                q[a] = values[a][1];
            }
            if s > 0 {
                let a = (s - 1) / 2;
                q[a] = values[a][if (s - 1) % 2 == 0 { 0 } else { 2 }];
            }
        }
        kin.update(chain, &q[..n], &zero[..n]);
        kin.mass_matrix(chain, &mut mm);
        let mut ms = DMatrix::<f64>::zeros(dof, dof);
        for i in 0..n {
            for l in 0..n {
                ms[(i, l)] = mm[i][l];
            }
        }
        for (k, &mass) in extra_mass.iter().enumerate() {
            ms[(n + k, n + k)] = mass;
        }
        finite_entries("an entry of the mass matrix", &ms)?;
        let chol = nalgebra::Cholesky::new(ms).ok_or(SimError::SingularMass {
            pivot: 0,
            value: 0.0,
        })?;
        let linv = chol.l().try_inverse().ok_or(SimError::SingularMass {
            pivot: 0,
            value: 0.0,
        })?;
        visit(&q, &linv)?;
    }
    Ok(())
}

/// Lowers `best` to the largest step at which every drive with integral action is stable
/// alone, against a slack tendon and against one tied to a locked finger (module docs), for
/// the drive update of `integrator`.
fn cap_by_drive_integrals(
    inp: &BoundInputs<'_>,
    integrator: Integrator,
    best: &mut StepBound,
) -> Result<(), SimError> {
    for (a, c) in inp.actuators.iter().zip(inp.conduits) {
        if a.integral_rate > 0.0 {
            let k = inp.tendons.iter().map(|t| t.stiffness).fold(0.0, f64::max) * c.max_ratio();
            for load in [0.0, k] {
                let h = drive_step_limit(a, load, best.max_step, integrator)?;
                if h < best.max_step {
                    best.max_step = h;
                    best.limited_by = KIND_DRIVE_INTEGRAL;
                }
            }
        }
    }
    Ok(())
}

/// Multiplies the bound by [`STEP_SAFETY`] and checks that it is a step.
fn finish(mut best: StepBound) -> Result<StepBound, SimError> {
    best.max_step *= STEP_SAFETY;
    if !best.max_step.is_finite() || !(best.max_step > 0.0) {
        return Err(SimError::NonFinite {
            what: "derived maximum stable step",
            value: best.max_step,
        });
    }
    Ok(best)
}

/// The bound of [`Integrator::Implicit`] (see `docs/simulation.md`, "Step bound"): the tendon
/// springs and dampers, drive k_p and k_d, stop stiffnesses and (for a guided finger) the
/// geometric stiffness of the tensions are in the step's Jacobian, and on the linear system
/// M_s ÿ + C_s ẏ + K_s y = 0 (K_s and C_s positive semidefinite after scaling the drive rows
/// by 1/ρ) the step is the θ-method with θ = [`IMPLICIT_THETA`] ≥ 1/2, stable for every h.
/// The drives' integral terms are taken at the θ point too; their one-step map of (x, ẋ, I)
/// is still checked (spectral radius ≤ 1, against a slack tendon and one tied to a locked
/// finger) and passes at every step, so [`IMPLICIT_STEP_CAP`] (an accuracy cap) sets the
/// bound.
fn derive_implicit(inp: &BoundInputs<'_>) -> Result<StepBound, SimError> {
    let mut best = StepBound {
        max_step: IMPLICIT_STEP_CAP,
        omega_max: 0.0,
        limited_by: KIND_IMPLICIT_CAP,
    };
    cap_by_drive_integrals(inp, Integrator::Implicit, &mut best)?;
    finish(best)
}

/// The largest step ≤ `h_max` at which `radius(h)` ≤ 1: `h_max` itself if it passes, else a
/// bisection of 60 halvings.
fn stable_step(radius: impl Fn(f64) -> Result<f64, SimError>, h_max: f64) -> Result<f64, SimError> {
    let stable = |h: f64| radius(h).map(|r| r <= 1.0 + 1e-12);
    if !h_max.is_finite() || stable(h_max)? {
        return Ok(h_max);
    }
    let (mut lo, mut hi) = (0.0, h_max);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if stable(mid)? {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(lo)
}

/// The bound of [`Integrator::SemiImplicit`] (the module docs).
fn derive_semi_implicit(inp: &BoundInputs<'_>) -> Result<StepBound, SimError> {
    let chain = inp.chain;
    let n = chain.joints();
    let m = inp.tendons.len();
    let dof = n + m;
    // Joint stop stiffness per body (limits and hard stops; worst case: all engaged).
    let mut k_body = [0.0; crate::chain::MAX_BODIES];
    for (j, b) in chain.body_specs().iter().enumerate() {
        if b.limits.is_some() {
            k_body[j] += inp.limit_stops.stiffness;
        }
    }
    for s in inp.hard_stops {
        k_body[s.body] += s.params.stiffness;
    }
    let g = chain.coupling_matrix();
    let mut k_act = DMatrix::<f64>::zeros(dof, dof);
    let mut k_stop = DMatrix::<f64>::zeros(dof, dof);
    for k in 0..m {
        k_act[(n + k, n + k)] = inp.actuators[k].kp();
    }
    // Constant arms: one pair of tendon blocks for every sample.
    let constant = match inp.routing {
        None => Some(tendon_matrices(inp, inp.radii, dof)),
        Some(_) => None,
    };
    let envelope = inp.routing.map(|r| (r, routing_envelope(inp, r)));
    for j in 0..chain.bodies() {
        for a in 0..n {
            for b in 0..n {
                k_stop[(a, b)] += g[j][a] * k_body[j] * g[j][b];
            }
        }
    }
    finite_entries("an actuator position gain k_p = m_a ω_a², N/m", &k_act)?;
    finite_entries("an entry of the stop stiffness matrix", &k_stop)?;

    let drive_mass: Vec<f64> = inp.actuators.iter().map(|a| a.mass).collect();
    let mut best = StepBound {
        max_step: f64::INFINITY,
        omega_max: 0.0,
        limited_by: KIND_TENDON,
    };
    for_each_sample(chain, &drive_mass, |q, linv| {
        if let Some((k_tendon, c_tendon)) = &constant {
            consider(&mut best, linv, k_tendon, c_tendon, &k_act, &k_stop)?;
        }
        if let Some((routing, env)) = &envelope {
            let mut eval = RoutingEval::default();
            routing.evaluate(&q[..n], &mut eval);
            let here: Arms = eval.radii;
            let mut signed: Arms = [[0.0; MAX_TENDONS]; MAX_ACTUATED];
            for i in 0..n {
                for k in 0..m {
                    signed[i][k] = env.arms[i][k].copysign(here[i][k]);
                }
            }
            for radii in [&here, &signed] {
                let (mut k_tendon, c_tendon) = tendon_matrices(inp, radii, dof);
                for i in 0..n {
                    k_tendon[(i, i)] += env.geometric[i];
                }
                consider(&mut best, linv, &k_tendon, &c_tendon, &k_act, &k_stop)?;
            }
        }
        Ok(())
    })?;
    cap_by_drive_integrals(inp, Integrator::SemiImplicit, &mut best)?;
    finish(best)
}

/// Spectral radius of one drive's (x, ẋ, I) update at step `h` against a load stiffness
/// `load` (N/m), x_d = 0 (see the module docs). Bounded work: non-finite entries are an
/// error, and so is a Schur iteration that has not converged in [`EIGEN_MAX_ITERATIONS`].
fn drive_radius(
    a: &ActuatorParams,
    load: f64,
    h: f64,
    integrator: Integrator,
) -> Result<f64, SimError> {
    let stiffness = a.kp() + load;
    let damping = a.kd() + a.viscous;
    let m = if integrator == Integrator::Implicit {
        // The θ-method with the integral term at the θ point too, I_θ = I + θ h İ(x_θ),
        // İ = −k_i x: (m + θ h c + θ² h² k + θ³ h³ k_i) Δẋ = h (−(k + θ h k_i) x
        // − (c + θ h k + θ² h² k_i) ẋ + I), ẋ⁺ = ẋ + Δẋ, x⁺ = x + h (ẋ + θ Δẋ),
        // I⁺ = I − h k_i (x + θ (x⁺ − x)).
        let th = IMPLICIT_THETA;
        let ki = a.ki();
        let (th_h, th2_h2) = (th * h, th * th * h * h);
        let den = a.mass + th_h * damping + th2_h2 * stiffness + th_h * th2_h2 * ki;
        let d = [
            -h * (stiffness + th_h * ki) / den,
            -h * (damping + th_h * stiffness + th2_h2 * ki) / den,
            h / den,
        ];
        let dx = [h * th * d[0], h * (1.0 + th * d[1]), h * th * d[2]];
        nalgebra::Matrix3::new(
            1.0 + dx[0],
            dx[1],
            dx[2],
            d[0],
            1.0 + d[1],
            d[2],
            -h * ki * (1.0 + th * dx[0]),
            -h * ki * th * dx[1],
            1.0 - h * ki * th * dx[2],
        )
    } else {
        let den = a.mass + h * damping;
        let v = [-h * stiffness / den, a.mass / den, h / den];
        nalgebra::Matrix3::new(
            1.0 + h * v[0],
            h * v[1],
            h * v[2],
            v[0],
            v[1],
            v[2],
            -h * a.ki(),
            0.0,
            1.0,
        )
    };
    if let Some(&value) = m.iter().find(|x| !x.is_finite()) {
        return Err(SimError::StepBoundInput {
            what: "an entry of a drive's one-step map (k_p, k_d, k_i against the drive mass)",
            value,
        });
    }
    let schur = Schur::try_new(m, f64::EPSILON, EIGEN_MAX_ITERATIONS).ok_or(
        SimError::StepBoundNoConvergence {
            what: "Schur iteration of a drive's one-step map",
            iterations: EIGEN_MAX_ITERATIONS,
        },
    )?;
    Ok(schur
        .complex_eigenvalues()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max))
}

/// The largest step ≤ `h_max` at which one drive's update is stable (spectral radius ≤ 1):
/// a bisection of 60 halvings.
fn drive_step_limit(
    a: &ActuatorParams,
    load: f64,
    h_max: f64,
    integrator: Integrator,
) -> Result<f64, SimError> {
    stable_step(|h| drive_radius(a, load, h, integrator), h_max)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// With the integral term at the θ point, a drive's one-step map is stable at every step
    /// (the old map, integral explicit, had radius 1.15 at 20 ms and 2.96 at 0.1 s unloaded);
    /// the semi-implicit map keeps its finite bound.
    #[test]
    fn the_implicit_drive_map_is_stable_at_every_step() {
        let a = ActuatorParams::default();
        for load in [0.0, 1e3, 1e5, 1e7] {
            for h in [1e-4, 1e-3, 5e-3, 2e-2, 1e-1, 1.0] {
                let r = drive_radius(&a, load, h, Integrator::Implicit).unwrap();
                assert!(r <= 1.0 + 1e-12, "load {load} N/m, step {h} s: radius {r}");
            }
        }
        let r = drive_radius(&a, 0.0, 1e-1, Integrator::SemiImplicit).unwrap();
        assert!(r > 1.0, "semi-implicit radius {r} at 0.1 s");
    }
}
