//! `sinew analyze HAND [--finger F] [--required LO1:HI1,…] [--points N] [--plot DIR]`: what
//! each finger can do — its torque polytope T = { R f : f_min ≤ f ≤ f_max } (facets), the
//! torque of each joint alone, the largest isotropic torque and the capacity margin for a
//! required torque box (sinew-core's `capability`); for a finger whose moment arms depend on
//! the posture, the same over an N-per-joint posture grid with the feasible fraction and the
//! worst posture. `--plot DIR` writes PNGs: a 2D slice of T for every joint pair with the
//! required box, and for posture-dependent fingers heatmaps of the margin over joint pairs.

use std::path::PathBuf;

use anyhow::Context as _;
use serde_json::{Value, json};
use sinew_core::{CapabilityFigures, CapabilitySurvey, TorquePolytope, posture_grid};
use sinew_urdf::Finger;

use crate::{Context, Subcommand, Units, find_finger, load_hand, num};

/// Most postures `--points` may ask for (N^n).
pub const MAX_ANALYZE_POSTURES: usize = 200_000;

/// Arguments of `sinew analyze`.
#[derive(Debug, clap::Args)]
pub struct AnalyzeArgs {
    /// The hand file.
    pub hand: String,
    /// Only this finger (default: every finger).
    #[arg(long)]
    pub finger: Option<String>,
    /// The required torque box, one LO:HI per joint in the finger's order, comma-separated
    /// (N·m, or in·lbf with --units imperial); default: the zero torque (then the margin is
    /// the largest isotropic torque). Only with --finger unless every finger has as many
    /// joints.
    #[arg(long, allow_hyphen_values = true)]
    pub required: Option<String>,
    /// Posture-grid points per joint for fingers whose moment arms depend on the posture.
    #[arg(long, default_value_t = 9)]
    pub points: usize,
    /// Write PNG plots into this directory.
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

/// Parses `--required LO1:HI1,LO2:HI2,…` for a finger of `n` joints (values in `units`),
/// into SI [lo], [hi]. `arg` names the argument in messages.
///
/// # Errors
/// Wrong count, a malformed or non-finite entry, or LO > HI, naming `arg` and the joint.
pub fn parse_required(
    text: &str,
    finger: &Finger,
    units: Units,
    arg: &str,
) -> anyhow::Result<(Vec<f64>, Vec<f64>)> {
    let n = finger.joints().len();
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != n {
        anyhow::bail!(
            "{arg} has {} entries, but finger `{}` has {n} joints ({}); give {n} comma-separated LO:HI pairs",
            parts.len(),
            finger.name(),
            finger.joints().join(", ")
        );
    }
    let (mut lo, mut hi) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for (i, part) in parts.iter().enumerate() {
        let joint = &finger.joints()[i];
        let (a, b) = part.split_once(':').with_context(|| {
            format!(
                "{arg}: entry {} (`{part}`, joint `{joint}`) is not LO:HI",
                i + 1
            )
        })?;
        let parse = |s: &str, which: &str| -> anyhow::Result<f64> {
            let v: f64 = s.trim().parse().map_err(|_| {
                anyhow::anyhow!("{arg}: {which} of joint `{joint}` (`{s}`) is not a number")
            })?;
            if !v.is_finite() {
                anyhow::bail!("{arg}: {which} of joint `{joint}` is {v}, not a finite number");
            }
            Ok(units.torque_to_si(v))
        };
        let (l, h) = (parse(a, "LO")?, parse(b, "HI")?);
        if l > h {
            anyhow::bail!(
                "{arg}: joint `{joint}` has LO = {} > HI = {}; give LO ≤ HI",
                a.trim(),
                b.trim()
            );
        }
        lo.push(l);
        hi.push(h);
    }
    Ok((lo, hi))
}

/// The figures of one finger, SI.
pub struct FingerAnalysis {
    /// Required box, N·m.
    pub lo: Vec<f64>,
    /// Required box, N·m.
    pub hi: Vec<f64>,
    /// T at the reference posture.
    pub polytope: TorquePolytope,
    /// Figures at the reference posture.
    pub figures: CapabilityFigures,
    /// Over the posture grid, for a posture-dependent finger.
    pub survey: Option<CapabilitySurvey>,
}

/// Analyses `finger` with its bounds for the box [lo, hi] (`points` per joint of posture grid).
///
/// # Errors
/// A map with no torque alone, or a grid too large.
pub fn analyze_finger(
    finger: &Finger,
    lo: Vec<f64>,
    hi: Vec<f64>,
    points: usize,
) -> anyhow::Result<FingerAnalysis> {
    let bounds = finger.bounds();
    let map = finger.map();
    let polytope = TorquePolytope::of(map, &bounds);
    let figures = CapabilityFigures::of(map, &bounds, &lo, &hi)
        .with_context(|| format!("finger `{}`", finger.name()))?;
    let survey = match finger.routing() {
        Some(routing) => {
            let postures = grid(finger, points)?;
            Some(
                CapabilitySurvey::new(routing, map, &bounds, &postures, &lo, &hi)
                    .with_context(|| format!("finger `{}`", finger.name()))?,
            )
        }
        None => None,
    };
    Ok(FingerAnalysis {
        lo,
        hi,
        polytope,
        figures,
        survey,
    })
}

/// The posture grid of `finger`, `points` per joint, or an error naming `--points`.
fn grid(finger: &Finger, points: usize) -> anyhow::Result<Vec<Vec<f64>>> {
    let n = finger.joints().len();
    if points < 2 {
        anyhow::bail!(
            "--points must be at least 2 (both joint limits are grid points); got {points}"
        );
    }
    let total = (0..n).try_fold(1usize, |t, _| t.checked_mul(points));
    match total {
        Some(t) if t <= MAX_ANALYZE_POSTURES => {}
        _ => anyhow::bail!(
            "--points {points} gives {points}^{n} postures for finger `{}`, more than {MAX_ANALYZE_POSTURES}; give fewer points",
            finger.name()
        ),
    }
    posture_grid(finger.joint_limits(), points).context("--points: grid too large")
}

/// A figure in `units`, 6 decimals.
fn t(units: Units, x: f64) -> String {
    format!("{:.6}", units.torque_from_si(x))
}

fn figures_json(f: &CapabilityFigures, units: Units) -> Value {
    json!({
        "max_torques": f.max_torques.iter().map(|r| [units.torque_from_si(r[0]), units.torque_from_si(r[1])]).collect::<Vec<_>>(),
        "margin": units.torque_from_si(f.margin),
        "isotropic": units.torque_from_si(f.isotropic),
        "facets": f.facets,
    })
}

/// The JSON object of one finger's analysis (torques in `units`, angles rad).
pub fn analysis_json(finger: &Finger, a: &FingerAnalysis, units: Units) -> Value {
    let p = &a.polytope;
    let survey = a.survey.as_ref().map(|s| {
        json!({
            "postures": s.points.len(),
            "feasible_fraction": s.feasible_fraction,
            "worst_posture": s.worst_posture(),
            "worst_margin": finite_or_null(units.torque_from_si(s.worst_margin())),
            "guaranteed_torques": s.guaranteed_torques.iter().map(|r| [units.torque_from_si(r[0]), units.torque_from_si(r[1])]).collect::<Vec<_>>(),
            "isotropic_min": finite_or_null(units.torque_from_si(s.isotropic_min)),
        })
    });
    json!({
        "name": finger.name(),
        "joints": finger.joints(),
        "bounds": [units.force_from_si(finger.bounds().f_min()), units.force_from_si(finger.bounds().f_max())],
        "required": {
            "lo": a.lo.iter().map(|&x| units.torque_from_si(x)).collect::<Vec<_>>(),
            "hi": a.hi.iter().map(|&x| units.torque_from_si(x)).collect::<Vec<_>>(),
        },
        "feasible": a.figures.margin >= 0.0,
        "polytope": {
            "normals": (0..p.len()).map(|j| p.normal(j).to_vec()).collect::<Vec<_>>(),
            "offsets": p.offsets().iter().map(|&b| units.torque_from_si(b)).collect::<Vec<_>>(),
        },
        "at_reference": figures_json(&a.figures, units),
        "reference_posture": finger.reference_posture(),
        "workspace": survey,
    })
}

fn finite_or_null(x: f64) -> Value {
    if x.is_finite() { json!(x) } else { Value::Null }
}

/// Writes the text table of one finger's analysis.
pub fn write_text(
    out: &mut dyn std::io::Write,
    finger: &Finger,
    a: &FingerAnalysis,
    units: Units,
) -> anyhow::Result<()> {
    let (tu, fu) = (units.torque_unit(), units.force_unit());
    let b = finger.bounds();
    writeln!(
        out,
        "finger `{}`: {} joints, {} tendons, tensions [{}, {}] {fu}",
        finger.name(),
        finger.joints().len(),
        finger.tendons().len(),
        num(units.force_from_si(b.f_min())),
        num(units.force_from_si(b.f_max()))
    )?;
    if finger.posture_dependent() {
        writeln!(
            out,
            "  at the reference posture q = ({}) rad:",
            finger
                .reference_posture()
                .iter()
                .map(|x| format!("{x:.3}"))
                .collect::<Vec<_>>()
                .join(", ")
        )?;
    }
    writeln!(out, "  torque polytope T: {} facets", a.figures.facets)?;
    writeln!(
        out,
        "  {:<18} {:>14} {:>14} {:>14} {:>14}",
        "joint", "min alone", "max alone", "required lo", "required hi"
    )?;
    for (i, j) in finger.joints().iter().enumerate() {
        let r = a.figures.max_torques[i];
        writeln!(
            out,
            "  {:<18} {:>14} {:>14} {:>14} {:>14}",
            j,
            t(units, r[0]),
            t(units, r[1]),
            t(units, a.lo[i]),
            t(units, a.hi[i])
        )?;
    }
    writeln!(out, "  ({tu})")?;
    writeln!(
        out,
        "  largest isotropic torque: {} {tu}",
        t(units, a.figures.isotropic)
    )?;
    let m = a.figures.margin;
    writeln!(
        out,
        "  capacity margin: {} {tu} ({})",
        t(units, m),
        if m >= 0.0 {
            "the required box is inside T"
        } else {
            "the required box is NOT inside T; negative by the worst violation"
        }
    )?;
    if let Some(s) = &a.survey {
        writeln!(
            out,
            "  over the posture grid ({} postures): required box feasible at {:.1} % of them",
            s.points.len(),
            100.0 * s.feasible_fraction
        )?;
        let wm = s.worst_margin();
        writeln!(
            out,
            "    worst posture q = ({}) rad, margin {}",
            s.worst_posture()
                .iter()
                .map(|x| format!("{x:.3}"))
                .collect::<Vec<_>>()
                .join(", "),
            if wm.is_finite() {
                format!("{} {tu}", t(units, wm))
            } else {
                "— (the map is not valid there)".to_string()
            }
        )?;
        writeln!(
            out,
            "    torque alone at every posture: {}",
            finger
                .joints()
                .iter()
                .zip(&s.guaranteed_torques)
                .map(|(j, r)| format!("{j} [{}, {}]", t(units, r[0]), t(units, r[1])))
                .collect::<Vec<_>>()
                .join(", ")
        )?;
        writeln!(
            out,
            "    smallest isotropic torque: {} {tu}",
            t(units, s.isotropic_min)
        )?;
    }
    Ok(())
}

impl Subcommand for AnalyzeArgs {
    fn run(&self, ctx: &mut Context<'_>) -> anyhow::Result<()> {
        let units = ctx.units;
        let hand = load_hand(&self.hand)?;
        let fingers: Vec<&Finger> = match &self.finger {
            Some(name) => vec![find_finger(&hand, name)?],
            None => hand.fingers().iter().collect(),
        };
        if let Some(dir) = &self.plot {
            std::fs::create_dir_all(dir)
                .with_context(|| format!("--plot: cannot create directory {}", dir.display()))?;
        }
        let mut results = Vec::new();
        let mut written = Vec::new();
        for finger in fingers {
            let n = finger.joints().len();
            let (lo, hi) = match &self.required {
                Some(text) => parse_required(text, finger, units, "--required")?,
                None => (vec![0.0; n], vec![0.0; n]),
            };
            let a = analyze_finger(finger, lo, hi, self.points)?;
            if let Some(dir) = &self.plot {
                written.extend(
                    crate::analyze_plots::write_plots(dir, finger, &a, units)
                        .map_err(|e| anyhow::anyhow!("--plot: {e}"))?,
                );
            }
            results.push((finger, a));
        }
        if ctx.json {
            let v = json!({
                "hand": hand.name(),
                "units": units.name(),
                "fingers": results.iter().map(|(f, a)| analysis_json(f, a, units)).collect::<Vec<_>>(),
                "plots": written.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
            });
            writeln!(ctx.out, "{}", serde_json::to_string_pretty(&v)?)?;
            return Ok(());
        }
        for (f, a) in &results {
            write_text(ctx.out, f, a, units)?;
        }
        for p in &written {
            writeln!(ctx.out, "wrote {}", p.display())?;
        }
        Ok(())
    }
}
