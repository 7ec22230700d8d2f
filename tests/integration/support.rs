//! Shared helpers: random tendon-controllable maps, an independent LP, reference formulas.

use microlp::{ComparisonOp, OptimizationDirection, Problem};
use proptest::prelude::*;
use sinew_core::TendonMap;

/// Property-test case count: `SINEW_PROPTEST_CASES` or `default`.
pub fn cases(default: u32) -> u32 {
    std::env::var("SINEW_PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

/// A finger spec: R rows built so that R ν = 0 for the chosen positive `null`.
#[derive(Debug, Clone)]
pub struct MapSpec {
    pub radii: Vec<Vec<f64>>,
    #[allow(dead_code)] // shown in failure reports
    pub null: Vec<f64>,
}

impl MapSpec {
    pub fn build(&self) -> Option<TendonMap> {
        TendonMap::new(&self.radii, None).ok()
    }
}

/// R with n rows, n + 1 columns (radii of a few mm to a few cm), projected so that R ν = 0.
pub fn map_spec(n: usize, balanced: bool) -> impl Strategy<Value = MapSpec> {
    let m = n + 1;
    let null = if balanced {
        Just(vec![1.0; m]).boxed()
    } else {
        proptest::collection::vec(0.2f64..1.0, m).boxed()
    };
    let rows = proptest::collection::vec(proptest::collection::vec(-0.02f64..0.02, m), n);
    (null, rows).prop_map(|(null, mut radii)| {
        let nn: f64 = null.iter().map(|x| x * x).sum();
        for row in &mut radii {
            let d: f64 = row.iter().zip(&null).map(|(r, v)| r * v).sum::<f64>() / nn;
            for (r, v) in row.iter_mut().zip(&null) {
                *r -= d * v;
            }
        }
        MapSpec { radii, null }
    })
}

/// A torque component: ordinary, tiny, huge or zero (N·m).
pub fn torque_component() -> impl Strategy<Value = f64> {
    prop_oneof![
        6 => -20.0f64..20.0,
        1 => (-12i32..-3, -1.0f64..1.0).prop_map(|(e, u)| u * 10f64.powi(e)),
        1 => (3i32..300, -1.0f64..1.0).prop_map(|(e, u)| u * 10f64.powi(e)),
        1 => Just(0.0),
    ]
}

/// The LP of the exact method solved by microlp: maximise α ∈ [0, 1], then minimise t,
/// subject to f_min ≤ α (A τ)_i + a_i t ≤ f_max. Torques are normalised by their largest
/// magnitude s (α' = α s ∈ [0, s]) so that huge torques stay well-scaled. Returns (α, t).
pub fn lp_reference(map: &TendonMap, tau: &[f64], f_min: f64, f_max: f64) -> Option<(f64, f64)> {
    let s = tau.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let (s, cap) = if s > 1.0 { (s, s) } else { (1.0, 1.0) };
    let m = map.tendons();
    let b: Vec<f64> = (0..m)
        .map(|k| map.a_row(k).iter().zip(tau).map(|(a, t)| a * t / s).sum())
        .collect();
    // microlp loses accuracy when a variable's bound is far larger than its optimum, so α' is
    // first left unbounded above and the cap added only if the optimum exceeds it (the same
    // LP either way).
    let solve = |alpha_fixed: Option<f64>, upper: f64| -> Option<(f64, f64)> {
        let dir = if alpha_fixed.is_some() {
            OptimizationDirection::Minimize
        } else {
            OptimizationDirection::Maximize
        };
        let mut p = Problem::new(dir);
        let (alpha, t) = match alpha_fixed {
            None => (
                p.add_var(1.0, (0.0, upper)),
                p.add_var(0.0, (f64::NEG_INFINITY, f64::INFINITY)),
            ),
            // α within 1e-10 of the first stage's optimum: a collapsed t-interval stays feasible.
            Some(a) => (
                p.add_var(0.0, (a * (1.0 - 1e-10), a)),
                p.add_var(1.0, (f64::NEG_INFINITY, f64::INFINITY)),
            ),
        };
        for k in 0..m {
            let a = map.a()[k];
            p.add_constraint([(alpha, b[k]), (t, a)], ComparisonOp::Ge, f_min);
            p.add_constraint([(alpha, b[k]), (t, a)], ComparisonOp::Le, f_max);
        }
        let sol = p.solve().ok()?;
        Some((*sol.var_value(alpha), *sol.var_value(t)))
    };
    let alpha = match solve(None, f64::INFINITY) {
        Some((a, _)) if a <= cap => a,
        _ => solve(None, cap)?.0,
    };
    let (alpha, t) = solve(Some(alpha), f64::INFINITY)?;
    Some((alpha / s, t))
}

/// The initial solution (eqs. 5–6) computed directly from A and a.
pub fn initial_solution(map: &TendonMap, tau: &[f64], f_min: f64) -> Vec<f64> {
    let m = map.tendons();
    let b: Vec<f64> = (0..m)
        .map(|k| map.a_row(k).iter().zip(tau).map(|(a, t)| a * t).sum())
        .collect();
    let t0 = (0..m)
        .map(|k| (f_min - b[k]) / map.a()[k])
        .fold(f64::NEG_INFINITY, f64::max);
    (0..m).map(|k| b[k] + map.a()[k] * t0).collect()
}

/// R f computed directly from the map's rows.
pub fn torques_of(map: &TendonMap, f: &[f64]) -> Vec<f64> {
    (0..map.joints())
        .map(|i| map.radii(i).iter().zip(f).map(|(r, f)| r * f).sum())
        .collect()
}

/// What one `sinew` CLI run printed, through its library entry point.
pub struct CliRun {
    pub code: u8,
    pub stdout: String,
    pub stderr: String,
}

/// Runs the `sinew` CLI with `args` (without the program name) in this process.
pub fn sinew(args: &[&str]) -> CliRun {
    let mut out = Vec::new();
    let mut err = Vec::new();
    let argv = std::iter::once("sinew").chain(args.iter().copied());
    let code = sinew_cli::run(argv, &mut out, &mut err, false);
    CliRun {
        code,
        stdout: String::from_utf8(out).unwrap(),
        stderr: String::from_utf8(err).unwrap(),
    }
}

/// The opening of a generated hand file: `<robot name>` with the sinew namespace, a `base`
/// link and a serial chain along x of links `l0 …` (lengths m, `masses` kg, a slender
/// inertia) on revolute joints `j0 …` about `axis` with `limits` [lower, upper] rad.
/// The caller adds the `<sinew:finger>` and closes `</robot>`.
pub fn chain_urdf(
    name: &str,
    lengths: &[f64],
    masses: &[f64],
    axis: &str,
    limits: &[[f64; 2]],
) -> String {
    use std::fmt::Write as _;
    let mut s = format!(
        "<?xml version=\"1.0\"?>\n<robot name=\"{name}\" xmlns:sinew=\"urn:sinew:tendon:1\">\n<link name=\"base\"/>\n"
    );
    for (i, (&l, &m)) in lengths.iter().zip(masses).enumerate() {
        let (ixx, iyy) = (m * 1e-5, m * l * l / 12.0 + m * 1e-5);
        let _ = writeln!(
            s,
            "<link name=\"l{i}\"><inertial><origin xyz=\"{} 0 0\"/><mass value=\"{m}\"/><inertia ixx=\"{ixx}\" ixy=\"0\" ixz=\"0\" iyy=\"{iyy}\" iyz=\"0\" izz=\"{iyy}\"/></inertial></link>",
            l / 2.0
        );
        let parent = if i == 0 {
            "base".to_string()
        } else {
            format!("l{}", i - 1)
        };
        let x = if i == 0 { 0.0 } else { lengths[i - 1] };
        let [lo, hi] = limits[i];
        let _ = writeln!(
            s,
            "<joint name=\"j{i}\" type=\"revolute\"><parent link=\"{parent}\"/><child link=\"l{i}\"/><origin xyz=\"{x} 0 0\"/><axis xyz=\"{axis}\"/><limit lower=\"{lo}\" upper=\"{hi}\" effort=\"5\" velocity=\"5\"/><dynamics damping=\"0.001\" friction=\"0.0005\"/></joint>"
        );
    }
    s
}
