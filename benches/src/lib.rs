//! Shared workloads for the criterion benches and the `sinew-bench` report binary.

use sinew_core::fixtures::r2_index;
use sinew_core::units::{inch_lbf_to_newton_metres, lbf_to_newtons};
use sinew_core::{MAX_JOINTS, MAX_TENDONS, Method, TendonMap, TensionBounds, TensionDistributor};

/// `count` torque vectors (N·m) spread evenly over the paper's Sec. II-D grid,
/// τ_i ∈ [−50, 100] in·lb at 1 in·lb resolution (151³ points), in a scrambled order so that
/// branch prediction sees the grid's mix of scaled and unscaled points.
pub fn paper_grid_sample(count: usize) -> Vec<[f64; 3]> {
    let total: u64 = 151 * 151 * 151;
    let mut out = Vec::with_capacity(count);
    // A multiplicative walk over the grid indices (coprime step) visits distinct points.
    let step: u64 = 1_000_003;
    let mut idx: u64 = 12_345;
    for _ in 0..count {
        idx = (idx + step) % total;
        let (a, b, c) = (idx / (151 * 151), (idx / 151) % 151, idx % 151);
        out.push([a, b, c].map(|k| inch_lbf_to_newton_metres(k as f64 - 50.0)));
    }
    out
}

/// The R2 index finger with the study's bounds (2 lb, 40 lb).
pub fn r2_distributor(method: Method) -> TensionDistributor {
    let bounds =
        TensionBounds::new(lbf_to_newtons(2.0), lbf_to_newtons(40.0)).expect("valid bounds");
    TensionDistributor::new(&r2_index(), bounds, method).expect("eq. 9 holds")
}

/// The bare product A τ with the same inline storage and loops as the distributor: the
/// baseline the distribution is measured against.
pub struct MatVec {
    n: usize,
    a: [[f64; MAX_JOINTS]; MAX_TENDONS],
}

impl MatVec {
    /// A of `map`.
    pub fn new(map: &TendonMap) -> Self {
        let mut a = [[0.0; MAX_JOINTS]; MAX_TENDONS];
        for (k, row) in a.iter_mut().enumerate().take(map.tendons()) {
            row[..map.joints()].copy_from_slice(map.a_row(k));
        }
        Self { n: map.joints(), a }
    }

    /// out = A τ, with loops over the map's n (the baseline of the figures).
    #[inline(never)]
    pub fn apply(&self, tau: &[f64], out: &mut [f64; MAX_TENDONS]) {
        let n = self.n;
        for (o, row) in out[..n + 1].iter_mut().zip(&self.a) {
            *o = row[..n].iter().zip(tau).map(|(a, t)| a * t).sum();
        }
    }

    /// out = A τ with loops of constant length, one copy per size, as the distributor's
    /// kernel computes its c = Â τ: the cost of the product alone inside the distribution.
    #[inline(never)]
    pub fn apply_sized(&self, tau: &[f64], out: &mut [f64; MAX_TENDONS]) {
        match self.n {
            1 => self.sized::<1, 2>(tau, out),
            2 => self.sized::<2, 3>(tau, out),
            3 => self.sized::<3, 4>(tau, out),
            4 => self.sized::<4, 5>(tau, out),
            5 => self.sized::<5, 6>(tau, out),
            6 => self.sized::<6, 7>(tau, out),
            7 => self.sized::<7, 8>(tau, out),
            _ => self.sized::<8, 9>(tau, out),
        }
    }

    #[inline(always)]
    fn sized<const N: usize, const M: usize>(&self, tau: &[f64], out: &mut [f64; MAX_TENDONS]) {
        let Some(tau) = tau.first_chunk::<N>() else {
            return;
        };
        for k in 0..M {
            let mut acc = 0.0;
            for j in 0..N {
                acc += self.a[k][j] * tau[j];
            }
            out[k] = acc;
        }
    }
}

/// The exact method's LP solved by microlp (maximise α, then minimise t), the way a user
/// without sinew's closed form would. Returns (α, t).
pub fn lp_distribute(map: &TendonMap, tau: &[f64], f_min: f64, f_max: f64) -> Option<(f64, f64)> {
    use microlp::{ComparisonOp, OptimizationDirection, Problem};
    let m = map.tendons();
    let b: Vec<f64> = (0..m)
        .map(|k| map.a_row(k).iter().zip(tau).map(|(a, t)| a * t).sum())
        .collect();
    let stage = |fixed: Option<f64>| -> Option<(f64, f64)> {
        let dir = if fixed.is_some() {
            OptimizationDirection::Minimize
        } else {
            OptimizationDirection::Maximize
        };
        let mut p = Problem::new(dir);
        let alpha = match fixed {
            None => p.add_var(1.0, (0.0, 1.0)),
            Some(a) => p.add_var(0.0, (a * (1.0 - 1e-10), a)),
        };
        let t = p.add_var(
            if fixed.is_some() { 1.0 } else { 0.0 },
            (f64::NEG_INFINITY, f64::INFINITY),
        );
        for k in 0..m {
            let a = map.a()[k];
            p.add_constraint([(alpha, b[k]), (t, a)], ComparisonOp::Ge, f_min);
            p.add_constraint([(alpha, b[k]), (t, a)], ComparisonOp::Le, f_max);
        }
        let s = p.solve().ok()?;
        Some((*s.var_value(alpha), *s.var_value(t)))
    };
    let (alpha, _) = stage(None)?;
    stage(Some(alpha))
}
