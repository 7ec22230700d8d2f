//! Default gains for any finger, derived from its tendon map, its tension bounds, the tendon
//! stiffness the controller sees and the control period (see `docs/controllers.md`, "Default
//! gains for any finger").
//!
//! Table I ([`crate::table_i`]) holds the paper's gains for the Robonaut-2 index finger. They
//! are sized for its three joints and its radii; [`DefaultGains::derive`] gives a complete,
//! consistent set for a finger with 1 to 8 joints:
//!
//! * **Joint-space law** (eq. 22). With an ideal inner loop and tendon springs S = diag(k_s),
//!   one tick maps the error of τ̄ = (τ, t) by τ̄ ← τ̄ + P S Pᵀ K_p (τ̄_d − τ̄). K_p is the Jacobi
//!   (diagonal) preconditioner of P S Pᵀ, K_p,j ∝ 1 / (P S Pᵀ)_jj, scaled so that the largest
//!   eigenvalue of P S Pᵀ K_p is [`JOINT_SPACE_DESIGN_GAIN`] (< 2): every mode contracts.
//! * **Tendon-space law** (eq. 18). f_k ← f_k + k_s,k k_p (f_d,k − f_k): k_p =
//!   [`TENDON_SPACE_DESIGN_GAIN`] / max_k k_s,k.
//! * **k_d** = [`DEFAULT_K_D`] (Table I's 10 ms, a property of the drive rather than of the
//!   finger).
//! * **Stiffness K** (eq. 13). K_i = [`STIFFNESS_TORQUE_FRACTION`] · τ_avail,i / (1 rad), with
//!   τ_avail,i the largest torque the bounds let joint i produce alone (mean of its two
//!   directions): a 1 rad error asks for that fraction of it.
//! * **Position integrator** on the stiffness law's position error ([`PositionIntegrator`]):
//!   rate [`POSITION_INTEGRATOR_RATE`], range [`POSITION_INTEGRATOR_LIMIT`], widened on a
//!   finger whose conduits can hold more torque than K gives at that range
//!   ([`conduit_holding_torque`]). It removes the steady-state error that gravity and
//!   friction leave against K.
//! * **PI baselines**: the same proportional gains with the integral time
//!   [`PI_INTEGRAL_TIME_PERIODS`] control periods and no derivative term; windup ranges from
//!   the travel the integrators must supply.

#[cfg(feature = "alloc")]
use alloc::{vec, vec::Vec};

use sinew_core::{FixedVector, MAX_JOINTS, MAX_TENDONS, TendonMap, TensionBounds};
#[cfg(feature = "alloc")]
use sinew_core::{RoutingEval, TendonRouting};

use crate::{
    ControlError, JointPiGains, JointSpaceGains, LawKind, PositionIntegrator, TendonPiGains,
    TendonSpaceGains, TensionLaw, TorqueLaw,
};

/// Largest eigenvalue of the joint-space law's per-tick map P S Pᵀ K_p (ideal inner loop).
/// **Design choice**: 1.5, below the stability limit 2, so that the slower modes (the
/// eigenvalues spread below it when the rows of P are not orthogonal) are not too slow. Table
/// I's gains give 1.49 on the reference hand; measured in closed loop, 1.5 met more of the
/// tautness targets than 1.0 (`docs/controllers.md`).
pub const JOINT_SPACE_DESIGN_GAIN: f64 = 1.5;

/// Per-tick gain k_s k_p of the tendon-space law on the stiffest tendon (ideal inner loop).
/// **Design choice**: 1 (deadbeat; Table I's k_p gives 1.14 on the reference hand's 20 kN/m
/// tendons).
pub const TENDON_SPACE_DESIGN_GAIN: f64 = 1.0;

/// Default k_d of both laws, s. Table I's value (10 ms); it damps the inner loop's coasting
/// and is a property of the drive, not of the finger.
pub const DEFAULT_K_D: f64 = 0.01;

/// K_i per newton-metre of available torque on joint i, per radian of error. **Design
/// choice**: a 1 rad error asks for what the bounds can deliver on that joint alone (mean of
/// both directions), so steps of a sizeable fraction of a radian scale α only mildly, while a
/// 0.1 rad error still asks for a tenth of the joint's torque (enough to overcome conduit
/// friction on the reference hand; half of it was not, measured).
pub const STIFFNESS_TORQUE_FRACTION: f64 = 1.0;

/// Rate of the default position integrator, 1/s. **Design choice**: a 0.2 s time constant,
/// slow against the torque loop (which settles in tens of milliseconds), so that it corrects
/// the steady state and adds little overshoot. Measured on generated fingers against 2 and
/// 10 /s (`docs/controllers.md`, "Position integrator").
pub const POSITION_INTEGRATOR_RATE: f64 = 5.0;

/// Range of the default position integrator, rad. **Design choice**: twice the 0.1 rad
/// accuracy the closed-loop example asks for. With K from [`STIFFNESS_TORQUE_FRACTION`] it
/// adds at most a fifth of a joint's available torque.
pub const POSITION_INTEGRATOR_LIMIT: f64 = 0.2;

/// The default position integrator of the derived defaults on a finger without conduit
/// friction: [`POSITION_INTEGRATOR_RATE`], [`POSITION_INTEGRATOR_LIMIT`]
/// ([`DefaultGains::position_integrator`] widens the range where conduit friction needs it).
pub const DEFAULT_POSITION_INTEGRATOR: PositionIntegrator = PositionIntegrator {
    rate: POSITION_INTEGRATOR_RATE,
    limit: POSITION_INTEGRATOR_LIMIT,
};

/// Integral time of the PI baselines, in control periods. **Design choice** (50 ms at 1 kHz).
pub const PI_INTEGRAL_TIME_PERIODS: f64 = 50.0;

/// Joint travel the joint-space PI's integrator may supply, rad (anti-windup). **Design
/// choice**: π, more than the range of a finger joint.
pub const PI_WINDUP_JOINT: f64 = core::f64::consts::PI;

/// What the defaults are derived from, besides the tendon map and the bounds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantInfo<'a> {
    /// Per-tendon stiffness the controller sees, N/m (> 0, one per tendon): the tendon's
    /// stiffness, in series with the drive's static stiffness if the drive has one (a drive
    /// with an integrating position loop has none).
    pub tendon_stiffness: &'a [f64],
    /// Control period Δt, s (> 0).
    pub period: f64,
    /// Per-tendon largest tension ratio its conduit can hold, e^{μ_s Θ} (finite, ≥ 1; one per
    /// tendon), or empty for frictionless conduits. It sizes the position integrator's range.
    pub conduit_ratio: &'a [f64],
}

/// A complete default configuration for one finger: stiffness K and the gains of all four
/// tension laws. Built by [`DefaultGains::derive`].
#[derive(Debug, Clone, PartialEq)]
pub struct DefaultGains {
    stiffness: FixedVector,
    available_torque: FixedVector,
    tendon_space: TendonSpaceGains,
    joint_space: JointSpaceGains,
    tendon_pi: TendonPiGains,
    joint_pi: JointPiGains,
    joint_space_modes: FixedVector,
    position_integrator: PositionIntegrator,
}

impl DefaultGains {
    /// Derives the defaults for `map` with tension `bounds` on `plant`.
    ///
    /// # Errors
    /// [`ControlError::Bounds`] if the bounds violate eq. 9 for this map;
    /// [`ControlError::WrongGainCount`] if `plant.tendon_stiffness` does not have one entry per
    /// tendon; [`ControlError::InvalidPlant`] for a stiffness that is not finite and > 0;
    /// [`ControlError::InvalidPeriod`] for a period that is not finite and > 0.
    pub fn derive(
        map: &TendonMap,
        bounds: TensionBounds,
        plant: &PlantInfo<'_>,
    ) -> Result<Self, ControlError> {
        let n = map.joints();
        let m = map.tendons();
        map.check_bounds(&bounds)?;
        if plant.tendon_stiffness.len() != m {
            return Err(ControlError::WrongGainCount {
                gain: "tendon_stiffness",
                len: plant.tendon_stiffness.len(),
                expected: m,
            });
        }
        for (index, &value) in plant.tendon_stiffness.iter().enumerate() {
            if !(value > 0.0) || !value.is_finite() {
                return Err(ControlError::InvalidPlant {
                    what: "tendon_stiffness (N/m)",
                    index,
                    value,
                });
            }
        }
        let period = plant.period;
        if !(period > 0.0) || !period.is_finite() {
            return Err(ControlError::InvalidPeriod { value: period });
        }
        if !plant.conduit_ratio.is_empty() && plant.conduit_ratio.len() != m {
            return Err(ControlError::WrongGainCount {
                gain: "conduit_ratio",
                len: plant.conduit_ratio.len(),
                expected: m,
            });
        }
        for (index, &value) in plant.conduit_ratio.iter().enumerate() {
            if !(value >= 1.0) || !value.is_finite() {
                return Err(ControlError::InvalidPlant {
                    what: "conduit_ratio (e^{μΘ}, ≥ 1)",
                    index,
                    value,
                });
            }
        }
        let ks = plant.tendon_stiffness;
        let k_max = ks.iter().copied().fold(0.0, f64::max);

        // Rows of P = [R; W].
        let row = |j: usize| -> &[f64] {
            if j < n {
                map.radii(j)
            } else {
                map.internal_row()
            }
        };
        // G = P S Pᵀ, (n + 1) × (n + 1).
        let dim = n + 1;
        let mut g = [[0.0; MAX_TENDONS]; MAX_TENDONS];
        for (a, ga) in g.iter_mut().enumerate().take(dim) {
            for (b, gab) in ga.iter_mut().enumerate().take(dim) {
                *gab = (0..m).map(|k| row(a)[k] * ks[k] * row(b)[k]).sum();
            }
        }
        // Jacobi preconditioner D = diag(1 / G_jj); the per-tick map G D has the eigenvalues of
        // the symmetric D^½ G D^½ (unit diagonal).
        let mut d = [0.0; MAX_TENDONS];
        for j in 0..dim {
            d[j] = 1.0 / g[j][j];
        }
        let mut s = [[0.0; MAX_TENDONS]; MAX_TENDONS];
        for a in 0..dim {
            for b in 0..dim {
                s[a][b] = g[a][b] * libm::sqrt(d[a] * d[b]);
            }
        }
        let mut modes = symmetric_eigenvalues(&mut s, dim);
        let lambda_max = modes.iter().copied().fold(0.0, f64::max);
        let scale = JOINT_SPACE_DESIGN_GAIN / lambda_max;
        for v in &mut d[..dim] {
            *v *= scale;
        }
        for v in &mut modes {
            *v *= scale;
        }
        modes.sort_unstable_by(f64::total_cmp);

        let mut available = FixedVector::zeros(n);
        let mut stiffness = FixedVector::zeros(n);
        for i in 0..n {
            available[i] = available_torque(map, bounds, i);
            stiffness[i] = STIFFNESS_TORQUE_FRACTION * available[i];
        }
        let available_torque = available;

        // The integrator's range must let K (e + z) reach the torque the conduits can hold.
        let holding = conduit_holding_torque(map, bounds, plant.conduit_ratio);
        let limit = holding
            .iter()
            .zip(&stiffness)
            .map(|(t, k)| t / k)
            .fold(POSITION_INTEGRATOR_LIMIT, f64::max);
        let position_integrator = PositionIntegrator {
            rate: POSITION_INTEGRATOR_RATE,
            limit,
        };

        let tendon_k_p = TENDON_SPACE_DESIGN_GAIN / k_max;
        let integral_time = PI_INTEGRAL_TIME_PERIODS * period;
        // Travel the tendon-space PI's integrator supplies without a feed-forward of x: the
        // excursion of every joint over π rad plus the stretch at f_max, on the worst tendon.
        let windup_tendon = (0..m)
            .map(|k| {
                let excursion: f64 = (0..n).map(|i| map.radii(i)[k].abs()).sum();
                excursion * PI_WINDUP_JOINT + bounds.f_max() / ks[k]
            })
            .fold(0.0, f64::max);
        // Internal travel θ that would bring every tendon to f_max (f = S Wᵀ θ).
        let windup_internal = map
            .internal_row()
            .iter()
            .zip(ks)
            .map(|(w, k)| bounds.f_max() / (w.abs() * k))
            .fold(0.0, f64::max);
        let joint_k_p = FixedVector::from_slice(&d[..n]);
        let mut joint_k_i = joint_k_p;
        for k in joint_k_i.iter_mut() {
            *k /= integral_time;
        }
        let internal_k_p = d[n];
        Ok(Self {
            stiffness,
            available_torque,
            tendon_space: TendonSpaceGains {
                k_p: tendon_k_p,
                k_d: DEFAULT_K_D,
            },
            joint_space: JointSpaceGains {
                k_p: joint_k_p,
                k_p_internal: internal_k_p,
                k_d: DEFAULT_K_D,
                integrator: None,
            },
            tendon_pi: TendonPiGains {
                k_p: tendon_k_p,
                k_i: tendon_k_p / integral_time,
                k_d: 0.0,
                windup: windup_tendon,
            },
            joint_pi: JointPiGains {
                k_i: joint_k_i,
                k_p: joint_k_p,
                k_p_internal: internal_k_p,
                k_i_internal: internal_k_p / integral_time,
                k_d: 0.0,
                windup_joint: PI_WINDUP_JOINT,
                windup_internal,
            },
            joint_space_modes: modes,
            position_integrator,
        })
    }

    /// The defaults for a finger whose moment arms depend on the posture, sized over the
    /// tendon maps `maps` at sampled postures ([`workspace_maps`]; the first is the reference
    /// posture's, and a single map gives [`derive`](Self::derive) exactly). Each gain is
    /// derived at every posture and the most conservative value kept:
    ///
    /// * K_i and τ_avail,i: the smallest (so a 1 rad error never asks for more than joint i
    ///   can give at its weakest posture);
    /// * the joint-space and joint-PI K_p (and k_i): the smallest per entry. For each posture's
    ///   P S Pᵀ, shrinking a diagonal K_p only lowers the largest eigenvalue of the per-tick
    ///   map, so it stays ≤ [`JOINT_SPACE_DESIGN_GAIN`] at every sampled posture;
    /// * windup ranges and the position integrator's range: the largest;
    /// * the joint-space modes are those of the reference posture with the kept gains.
    ///
    /// # Errors
    /// As [`derive`](Self::derive), for the first posture that fails;
    /// [`ControlError::WrongGainCount`] for an empty `maps`.
    pub fn derive_over(
        maps: &[TendonMap],
        bounds: TensionBounds,
        plant: &PlantInfo<'_>,
    ) -> Result<Self, ControlError> {
        let Some((first, rest)) = maps.split_first() else {
            return Err(ControlError::WrongGainCount {
                gain: "workspace maps",
                len: 0,
                expected: 1,
            });
        };
        Self::derive_over_parts(first, rest, bounds, plant)
    }

    /// [`derive_over`](Self::derive_over) the maps `first` then `rest`, without collecting
    /// them into one slice (no allocation).
    pub(crate) fn derive_over_parts(
        first: &TendonMap,
        rest: &[TendonMap],
        bounds: TensionBounds,
        plant: &PlantInfo<'_>,
    ) -> Result<Self, ControlError> {
        let mut out = Self::derive(first, bounds, plant)?;
        if rest.is_empty() {
            return Ok(out);
        }
        let min_into =
            |a: &mut [f64], b: &[f64]| a.iter_mut().zip(b).for_each(|(x, y)| *x = x.min(*y));
        for map in rest {
            let d = Self::derive(map, bounds, plant)?;
            min_into(&mut out.stiffness, &d.stiffness);
            min_into(&mut out.available_torque, &d.available_torque);
            min_into(&mut out.joint_space.k_p, &d.joint_space.k_p);
            out.joint_space.k_p_internal =
                out.joint_space.k_p_internal.min(d.joint_space.k_p_internal);
            min_into(&mut out.joint_pi.k_p, &d.joint_pi.k_p);
            min_into(&mut out.joint_pi.k_i, &d.joint_pi.k_i);
            out.joint_pi.k_p_internal = out.joint_pi.k_p_internal.min(d.joint_pi.k_p_internal);
            out.joint_pi.k_i_internal = out.joint_pi.k_i_internal.min(d.joint_pi.k_i_internal);
            out.joint_pi.windup_internal =
                out.joint_pi.windup_internal.max(d.joint_pi.windup_internal);
            out.tendon_pi.windup = out.tendon_pi.windup.max(d.tendon_pi.windup);
        }
        // The integrator's range with the kept (smallest) K, at every posture.
        let mut limit = POSITION_INTEGRATOR_LIMIT;
        for map in core::iter::once(first).chain(rest) {
            let holding = conduit_holding_torque(map, bounds, plant.conduit_ratio);
            for (t, k) in holding.iter().zip(&out.stiffness) {
                limit = limit.max(t / k);
            }
        }
        out.position_integrator.limit = limit;
        let mut k_p = [0.0; MAX_TENDONS];
        let n = first.joints();
        k_p[..n].copy_from_slice(&out.joint_space.k_p);
        k_p[n] = out.joint_space.k_p_internal;
        out.joint_space_modes = per_tick_modes(first, plant.tendon_stiffness, &k_p);
        Ok(out)
    }

    /// The position integrator of the stiffness law: rate [`POSITION_INTEGRATOR_RATE`], range
    /// the larger of [`POSITION_INTEGRATOR_LIMIT`] and max_i τ_c,i / K_i, with τ_c the torque
    /// the conduits can hold at the pre-tension ([`conduit_holding_torque`]). So K (e + z) can
    /// reach that torque before z saturates; on every shipped hand the range is 0.2 rad.
    pub fn position_integrator(&self) -> PositionIntegrator {
        self.position_integrator
    }

    /// diag K of eq. 13, N·m/rad, one per joint.
    pub fn stiffness(&self) -> &[f64] {
        &self.stiffness
    }

    /// The stiffness law τ_d = K (q_d − q) with [`stiffness`](Self::stiffness).
    pub fn stiffness_law(&self) -> TorqueLaw {
        TorqueLaw::Stiffness {
            stiffness: self.stiffness,
        }
    }

    /// τ_avail,i, N·m: the largest torque joint i can produce alone (the other joints' torques
    /// zero) within the bounds, the mean of its two directions.
    pub fn available_torque(&self) -> &[f64] {
        &self.available_torque
    }

    /// The tension law `kind` with these gains.
    pub fn law(&self, kind: LawKind) -> TensionLaw {
        match kind {
            LawKind::TendonSpace => TensionLaw::TendonSpace(self.tendon_space()),
            LawKind::TendonPi => TensionLaw::TendonPi(self.tendon_pi()),
            LawKind::JointPi => TensionLaw::JointPi(self.joint_pi()),
            LawKind::JointSpace => TensionLaw::JointSpace(self.joint_space()),
        }
    }

    /// Gains of the tendon-space law (eq. 18).
    pub fn tendon_space(&self) -> TendonSpaceGains {
        self.tendon_space
    }

    /// Gains of the joint-space law (eq. 22), without the limited-range integrator.
    pub fn joint_space(&self) -> JointSpaceGains {
        self.joint_space.clone()
    }

    /// Gains of the tendon-space PI baseline.
    pub fn tendon_pi(&self) -> TendonPiGains {
        self.tendon_pi
    }

    /// Gains of the joint-space PI baseline.
    pub fn joint_pi(&self) -> JointPiGains {
        self.joint_pi.clone()
    }

    /// The eigenvalues of the joint-space law's per-tick map P S Pᵀ K_p (ideal inner loop),
    /// ascending; the largest is [`JOINT_SPACE_DESIGN_GAIN`]. Mode j's error is multiplied by
    /// 1 − λ_j per tick.
    pub fn joint_space_modes(&self) -> &[f64] {
        &self.joint_space_modes
    }
}

/// Per joint, the torque the conduits can hold against the controller at the pre-tension, N·m:
/// τ_c,i = Σ_k |R_ik| f̄_k (ρ_k − 1), with f̄ = f_min a / min(a) the tensions at rest (eq. 3)
/// and ρ_k = e^{μ_s Θ} the largest tension ratio of conduit k (`conduit_ratio`, empty for
/// none). A tendon held by stiction may read up to f̄_k (ρ_k − 1) away from the tension its
/// finger end sees, on whichever side of the conduit the gauge sits; the sum bounds the torque
/// error that leaves on joint i. An estimate: the tensions of a step are higher than f̄.
pub fn conduit_holding_torque(
    map: &TendonMap,
    bounds: TensionBounds,
    conduit_ratio: &[f64],
) -> FixedVector {
    let n = map.joints();
    let mut out = FixedVector::zeros(n);
    if conduit_ratio.is_empty() {
        return out;
    }
    let a = map.a();
    let a_min = a.iter().copied().fold(f64::INFINITY, f64::min);
    for (i, t) in out.iter_mut().enumerate() {
        *t = map
            .radii(i)
            .iter()
            .zip(a)
            .zip(conduit_ratio)
            .map(|((r, ak), rho)| r.abs() * bounds.f_min() * ak / a_min * (rho - 1.0))
            .sum();
    }
    out
}

/// The largest |τ_i| joint `i` can produce with the other torques zero and every tension in
/// `bounds`, the mean of the two directions.
///
/// With f = A_i τ + a t, the internal tension t exists iff for every pair (l, h)
/// (f_min − A_li τ) / a_l ≤ (f_max − A_hi τ) / a_h, i.e. τ (Â_h − Â_l) ≤ f_max / a_h −
/// f_min / a_l with Â_k = A_ki / a_k; the right-hand side is ≥ 0 by eq. 9.
/// The eigenvalues (ascending) of the joint-space law's per-tick map P S Pᵀ K_p for diagonal
/// `k_p` (n + 1 entries), as the symmetric K_p^½ P S Pᵀ K_p^½.
fn per_tick_modes(map: &TendonMap, ks: &[f64], k_p: &[f64; MAX_TENDONS]) -> FixedVector {
    let n = map.joints();
    let dim = n + 1;
    let row = |j: usize| -> &[f64] {
        if j < n {
            map.radii(j)
        } else {
            map.internal_row()
        }
    };
    let mut s = [[0.0; MAX_TENDONS]; MAX_TENDONS];
    for a in 0..dim {
        for b in 0..dim {
            let g: f64 = (0..dim).map(|k| row(a)[k] * ks[k] * row(b)[k]).sum();
            s[a][b] = g * libm::sqrt(k_p[a] * k_p[b]);
        }
    }
    let mut modes = symmetric_eigenvalues(&mut s, dim);
    modes.sort_unstable_by(f64::total_cmp);
    modes
}

/// Most postures [`workspace_maps`] samples.
pub const WORKSPACE_GAIN_POSTURES: usize = 1 + (1 << MAX_JOINTS) + 1;

/// The tendon maps at which the defaults of a finger with guide sites are sized
/// ([`DefaultGains::derive_over`]): `map` (the reference posture's) first, then the 2^n
/// corners of the joint box `limits` ([lower, upper] per joint, rad) and its centre.
/// Postures where the map is invalid (outside what the hand file was validated for) are
/// skipped; the loader refuses fingers that are invalid anywhere in the box. Needs the
/// `alloc` feature (it returns a `Vec`).
#[cfg(feature = "alloc")]
pub fn workspace_maps(
    map: &TendonMap,
    routing: &TendonRouting,
    limits: &[[f64; 2]],
) -> Vec<TendonMap> {
    let n = map.joints();
    let mut maps = vec![map.clone()];
    if limits.len() != n || routing.joints() != n {
        return maps;
    }
    let mut eval = RoutingEval::default();
    let mut q = [0.0; MAX_JOINTS];
    for corner in 0..=(1usize << n) {
        for i in 0..n {
            let [lo, hi] = limits[i];
            q[i] = if corner == 1 << n {
                0.5 * (lo + hi)
            } else if corner >> i & 1 == 1 {
                hi
            } else {
                lo
            };
        }
        let mut m = map.clone();
        if routing.map_at(&q[..n], &mut eval, &mut m).is_ok() {
            maps.push(m);
        }
    }
    maps
}

fn available_torque(map: &TendonMap, bounds: TensionBounds, i: usize) -> f64 {
    let m = map.tendons();
    let a = map.a();
    let hat = |k: usize| map.a_row(k)[i] / a[k];
    let mut best = [f64::INFINITY; 2];
    for l in 0..m {
        for h in 0..m {
            let gap = bounds.f_max() / a[h] - bounds.f_min() / a[l];
            let slope = hat(h) - hat(l);
            for (b, sign) in best.iter_mut().zip([1.0, -1.0]) {
                if sign * slope > 0.0 {
                    *b = b.min(gap / (sign * slope));
                }
            }
        }
    }
    0.5 * (best[0] + best[1])
}

/// Eigenvalues of the symmetric `dim` × `dim` matrix in `s` (overwritten) by cyclic Jacobi
/// rotations.
fn symmetric_eigenvalues(s: &mut [[f64; MAX_TENDONS]; MAX_TENDONS], dim: usize) -> FixedVector {
    for _sweep in 0..64 {
        let off: f64 = (0..dim)
            .flat_map(|p| (0..dim).filter(move |&q| q != p).map(move |q| (p, q)))
            .map(|(p, q)| s[p][q] * s[p][q])
            .sum();
        let diag: f64 = (0..dim).map(|p| s[p][p] * s[p][p]).sum();
        if off <= 1e-30 * diag {
            break;
        }
        for p in 0..dim {
            for q in p + 1..dim {
                if s[p][q] == 0.0 {
                    continue;
                }
                let theta = (s[q][q] - s[p][p]) / (2.0 * s[p][q]);
                let t = theta.signum() / (theta.abs() + libm::sqrt(theta * theta + 1.0));
                let c = 1.0 / libm::sqrt(t * t + 1.0);
                let sn = t * c;
                for k in 0..dim {
                    let (skp, skq) = (s[k][p], s[k][q]);
                    s[k][p] = c * skp - sn * skq;
                    s[k][q] = sn * skp + c * skq;
                }
                for k in 0..dim {
                    let (spk, sqk) = (s[p][k], s[q][k]);
                    s[p][k] = c * spk - sn * sqk;
                    s[q][k] = sn * spk + c * sqk;
                }
            }
        }
    }
    let mut out = FixedVector::zeros(dim);
    for (p, v) in out.iter_mut().enumerate() {
        *v = s[p][p];
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use sinew_core::fixtures::r2_index;

    /// A balanced chain map with n joints: joint i pulled by tendon i, pushed by tendon i + 1.
    fn chain_map(n: usize, r: f64) -> TendonMap {
        let rows: Vec<Vec<f64>> = (0..n)
            .map(|i| {
                let mut row = vec![0.0; n + 1];
                row[i] = r;
                row[i + 1] = -r;
                row
            })
            .collect();
        TendonMap::new(&rows, None).unwrap()
    }

    /// The per-tick map M = P S Pᵀ K_p of the joint-space law, computed directly.
    fn per_tick_map(map: &TendonMap, ks: &[f64], gains: &JointSpaceGains) -> Vec<Vec<f64>> {
        let n = map.joints();
        let row = |j: usize| {
            if j < n {
                map.radii(j).to_vec()
            } else {
                map.internal_row().to_vec()
            }
        };
        let kp = |j: usize| {
            if j < n {
                gains.k_p[j]
            } else {
                gains.k_p_internal
            }
        };
        (0..=n)
            .map(|a| {
                (0..=n)
                    .map(|b| {
                        let g: f64 = (0..=n).map(|k| row(a)[k] * ks[k] * row(b)[k]).sum();
                        g * kp(b)
                    })
                    .collect()
            })
            .collect()
    }

    /// Largest eigenvalue of `m` (similar to a symmetric PSD matrix) by power iteration.
    fn power_lambda(m: &[Vec<f64>]) -> f64 {
        let d = m.len();
        let mut v: Vec<f64> = (0..d).map(|i| 1.0 + 0.1 * i as f64).collect();
        let mut lambda = 0.0;
        for _ in 0..5000 {
            let w: Vec<f64> = (0..d)
                .map(|a| (0..d).map(|b| m[a][b] * v[b]).sum())
                .collect();
            let norm = w.iter().map(|x| x * x).sum::<f64>().sqrt();
            lambda = norm / v.iter().map(|x| x * x).sum::<f64>().sqrt();
            v = w.iter().map(|x| x / norm).collect();
        }
        lambda
    }

    fn derive(map: &TendonMap, f: (f64, f64), ks: &[f64]) -> DefaultGains {
        let plant = PlantInfo {
            tendon_stiffness: ks,
            period: 1e-3,
            conduit_ratio: &[],
        };
        DefaultGains::derive(map, TensionBounds::new(f.0, f.1).unwrap(), &plant).unwrap()
    }

    #[test]
    fn joint_space_contraction_is_the_designed_one() {
        let map = r2_index();
        let ks = [20_000.0, 18_000.0, 22_000.0, 20_000.0];
        let d = derive(&map, (8.9, 178.0), &ks);
        let m = per_tick_map(&map, &ks, &d.joint_space());
        // Largest eigenvalue by an independent method; the trace equals the sum of the modes.
        let lambda = power_lambda(&m);
        assert!(
            (lambda - JOINT_SPACE_DESIGN_GAIN).abs() < 1e-6,
            "λ_max {lambda}"
        );
        let trace: f64 = (0..m.len()).map(|i| m[i][i]).sum();
        let sum: f64 = d.joint_space_modes().iter().sum();
        assert!((trace - sum).abs() < 1e-9, "trace {trace} vs modes {sum}");
        // Every mode contracts: 0 < λ ≤ design gain < 2, so |1 − λ| < 1 per tick.
        let modes = d.joint_space_modes();
        assert!(
            modes
                .iter()
                .all(|&l| l > 0.0 && l <= JOINT_SPACE_DESIGN_GAIN + 1e-9)
        );
        assert!((modes[modes.len() - 1] - JOINT_SPACE_DESIGN_GAIN).abs() < 1e-9);
        // Jacobi scaling: every diagonal entry of M is the same.
        for i in 1..m.len() {
            assert!(
                (m[i][i] - m[0][0]).abs() < 1e-9,
                "diagonal {i}: {}",
                m[i][i]
            );
        }
        // Tendon space: k_s k_p on the stiffest tendon is the design gain.
        let ts = d.tendon_space();
        assert!((ts.k_p * 22_000.0 - TENDON_SPACE_DESIGN_GAIN).abs() < 1e-12);
        assert_eq!(ts.k_d, DEFAULT_K_D);
    }

    /// The position integrator's range: 0.2 rad unless the conduits can hold more torque than
    /// K gives at 0.2 rad, then τ_c / K on the joint that needs most (hand-computed here).
    #[test]
    fn position_integrator_range_covers_the_conduit_holding_torque() {
        let map = chain_map(2, 0.01);
        let bounds = TensionBounds::new(10.0, 100.0).unwrap();
        let ks = [20_000.0; 3];
        let derive = |ratio: &[f64]| {
            DefaultGains::derive(
                &map,
                bounds,
                &PlantInfo {
                    tendon_stiffness: &ks,
                    period: 1e-3,
                    conduit_ratio: ratio,
                },
            )
        };
        let with = |ratio: &[f64]| derive(ratio).unwrap();
        let none = with(&[]);
        assert_eq!(none.position_integrator(), DEFAULT_POSITION_INTEGRATOR);
        assert_eq!(
            with(&[1.0; 3]).position_integrator(),
            DEFAULT_POSITION_INTEGRATOR
        );
        // a ∝ (1, 1, 1): f̄ = f_min on every tendon; joint i has |R| = 0.01 on two tendons.
        let rho = 3.0;
        let holding = conduit_holding_torque(&map, bounds, &[rho; 3]);
        for t in &holding {
            assert!((t - 2.0 * 0.01 * 10.0 * (rho - 1.0)).abs() < 1e-12, "{t}");
        }
        let k = none.stiffness();
        let wide = with(&[rho; 3]).position_integrator();
        let want = (holding[0] / k[0]).max(holding[1] / k[1]);
        assert!(
            want > POSITION_INTEGRATOR_LIMIT,
            "the case must widen the range"
        );
        assert!((wide.limit - want).abs() < 1e-12);
        assert_eq!(wide.rate, POSITION_INTEGRATOR_RATE);
        // A small ratio leaves the range at its floor.
        assert_eq!(
            with(&[1.01; 3]).position_integrator().limit,
            POSITION_INTEGRATOR_LIMIT
        );
        // Bad ratios are refused by name.
        let bad = derive;
        assert!(matches!(
            bad(&[1.0; 2]),
            Err(ControlError::WrongGainCount {
                gain: "conduit_ratio",
                ..
            })
        ));
        for v in [0.5, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                bad(&[1.0, v, 1.0]),
                Err(ControlError::InvalidPlant { index: 1, .. })
            ));
        }
    }

    #[test]
    fn one_joint_finger_gets_the_hand_computed_gains() {
        // R = [0.01, −0.01], bounds [5, 100] N: joint torque (f₁ − f₂) · 0.01 ≤ 0.95 N·m either
        // way; P S Pᵀ = diag(2 r² k_s, 2 w² k_s) with W = (1, 1)/√2 → both entries equal, so
        // both modes are the design gain.
        let map = chain_map(1, 0.01);
        let d = derive(&map, (5.0, 100.0), &[20_000.0; 2]);
        assert!((d.available_torque()[0] - 0.95).abs() < 1e-12);
        assert!((d.stiffness()[0] - STIFFNESS_TORQUE_FRACTION * 0.95).abs() < 1e-12);
        let js = d.joint_space();
        let k_p = JOINT_SPACE_DESIGN_GAIN / (2.0 * 0.01 * 0.01 * 20_000.0);
        assert!(
            (js.k_p[0] - k_p).abs() < 1e-9 * k_p,
            "{} vs {k_p}",
            js.k_p[0]
        );
        let w2: f64 = map.internal_row().iter().map(|w| w * w).sum();
        let k_t = JOINT_SPACE_DESIGN_GAIN / (w2 * 20_000.0);
        assert!((js.k_p_internal - k_t).abs() < 1e-9 * k_t);
        for l in d.joint_space_modes() {
            assert!((l - JOINT_SPACE_DESIGN_GAIN).abs() < 1e-9);
        }
        // PI baselines: the same proportional gains, integral time 50 periods.
        let pi = d.joint_pi();
        assert_eq!(pi.k_p, js.k_p);
        assert!((pi.k_i[0] - js.k_p[0] / (PI_INTEGRAL_TIME_PERIODS * 1e-3)).abs() < 1e-9);
        let tpi = d.tendon_pi();
        assert!((tpi.k_i * PI_INTEGRAL_TIME_PERIODS * 1e-3 - tpi.k_p).abs() < 1e-15);
        assert!(tpi.windup > 100.0 / 20_000.0);
    }

    #[test]
    fn eight_joint_finger_is_derived_and_usable() {
        let map = chain_map(8, 0.006);
        let d = derive(&map, (5.0, 100.0), &[20_000.0; 9]);
        assert_eq!(d.stiffness().len(), 8);
        assert!(d.stiffness().iter().all(|&k| k > 0.0 && k.is_finite()));
        let m = per_tick_map(&map, &[20_000.0; 9], &d.joint_space());
        assert!((power_lambda(&m) - JOINT_SPACE_DESIGN_GAIN).abs() < 1e-6);
        assert_eq!(d.joint_space_modes().len(), 9);
        // The gains build a controller.
        let config = crate::ControllerConfig::new(
            d.stiffness_law(),
            crate::TensionLaw::JointSpace(d.joint_space()),
            TensionBounds::new(5.0, 100.0).unwrap(),
        );
        assert!(crate::FingerController::new(&map, &config).is_ok());
    }

    #[test]
    fn bad_inputs_are_rejected() {
        let map = r2_index();
        let bounds = TensionBounds::new(8.9, 178.0).unwrap();
        let ok = [20_000.0; 4];
        let with = |ks: &[f64], period: f64| {
            DefaultGains::derive(
                &map,
                bounds,
                &PlantInfo {
                    tendon_stiffness: ks,
                    period,
                    conduit_ratio: &[],
                },
            )
        };
        assert!(with(&ok, 1e-3).is_ok());
        assert!(matches!(
            with(&ok[..3], 1e-3),
            Err(ControlError::WrongGainCount { expected: 4, .. })
        ));
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let ks = [20_000.0, bad, 20_000.0, 20_000.0];
            assert!(matches!(
                with(&ks, 1e-3),
                Err(ControlError::InvalidPlant { index: 1, .. })
            ));
            assert!(matches!(
                with(&ok, bad),
                Err(ControlError::InvalidPeriod { .. })
            ));
        }
        // Eq. 9: the R2 map needs f_max ≥ 1.875 f_min.
        let tight = TensionBounds::new(10.0, 15.0).unwrap();
        let plant = PlantInfo {
            tendon_stiffness: &ok,
            period: 1e-3,
            conduit_ratio: &[],
        };
        assert!(matches!(
            DefaultGains::derive(&map, tight, &plant),
            Err(ControlError::Bounds(_))
        ));
    }
}
