//! `sinew check HAND`: validate a hand file and print each finger's tendon model: n, tendon
//! names, R, W, A, a, balance (eq. 11), condition number, the eq. 9 bound, default bounds;
//! for a finger whose moment arms depend on the posture (guide sites), also the ranges of the
//! arms, of the imbalance and of cond(R) over the sampled joint box, and eq. 9 at its worst
//! posture.

use std::io::Write;

use serde_json::{Value, json};
use sinew_urdf::{Finger, Hand, HandError, TensionGauge};

use crate::{Context, Subcommand, Units, load_hand};

/// Arguments of `sinew check`.
#[derive(Debug, clap::Args)]
pub struct CheckArgs {
    /// The hand file (URDF with sinew tendon annotations).
    pub hand: String,
}

impl Subcommand for CheckArgs {
    fn run(&self, ctx: &mut Context<'_>) -> anyhow::Result<()> {
        let hand = match load_hand(&self.hand) {
            Ok(hand) => hand,
            Err(e) => {
                // With --json the problems go to stdout as JSON too (the exit stays non-zero).
                if ctx.json {
                    let v = problems_json(&self.hand, e.downcast_ref::<HandError>());
                    writeln!(ctx.out, "{}", serde_json::to_string_pretty(&v)?)?;
                }
                return Err(e);
            }
        };
        if ctx.json {
            let v = report_json(&hand, ctx.units);
            writeln!(ctx.out, "{}", serde_json::to_string_pretty(&v)?)?;
        } else {
            write_text(&mut *ctx.out, &hand, &self.hand, ctx.units)?;
        }
        Ok(())
    }
}

/// `{"hand_file", "valid": false, "problems": [{"file", "line", "column", "message"}]}` for a
/// hand file that did not load (line and column null when the file could not be read).
pub fn problems_json(path: &str, error: Option<&HandError>) -> Value {
    let problems: Vec<Value> = match error {
        Some(HandError::Invalid { problems }) => problems
            .iter()
            .map(|p| {
                json!({
                    "file": p.location.file,
                    "line": p.location.line,
                    "column": p.location.column,
                    "message": p.problem.to_string(),
                })
            })
            .collect(),
        other => vec![json!({
            "file": path,
            "line": Value::Null,
            "column": Value::Null,
            "message": other.map_or_else(|| "cannot load the hand file".to_string(), ToString::to_string),
        })],
    };
    json!({ "hand_file": path, "valid": false, "problems": problems })
}

/// The figures `check` reports for one finger, in display units.
struct FingerFigures {
    r: Vec<Vec<f64>>,
    w: Vec<f64>,
    a_mat: Vec<Vec<f64>>,
    a: Vec<f64>,
    balanced: bool,
    imbalance: f64,
    condition_number: f64,
    f_min: f64,
    f_max: f64,
    f_max_required: f64,
    workspace: Option<WorkspaceFigures>,
}

/// The figures over the sampled joint box of a posture-dependent finger, in display units.
struct WorkspaceFigures {
    samples: usize,
    r_min: Vec<Vec<f64>>,
    r_max: Vec<Vec<f64>>,
    imbalance: [f64; 2],
    condition_number: [f64; 2],
    worst_posture: Vec<f64>,
    f_max_required: f64,
}

fn workspace_figures(finger: &Finger, units: Units) -> Option<WorkspaceFigures> {
    let survey = finger.workspace()?;
    let ends = |end: usize| -> Vec<Vec<f64>> {
        survey
            .arm_ranges
            .iter()
            .map(|row| row.iter().map(|r| units.length_from_si(r[end])).collect())
            .collect()
    };
    Some(WorkspaceFigures {
        samples: survey.samples,
        r_min: ends(0),
        r_max: ends(1),
        imbalance: survey.imbalance_range,
        condition_number: survey.condition_range,
        worst_posture: survey.worst_posture.clone(),
        f_max_required: units.force_from_si(survey.required_f_max(finger.bounds().f_min())),
    })
}

fn figures(finger: &Finger, units: Units) -> FingerFigures {
    let map = finger.map();
    let n = map.joints();
    let report = map.report();
    let bounds = finger.bounds();
    FingerFigures {
        r: (0..n)
            .map(|i| {
                map.radii(i)
                    .iter()
                    .map(|&x| units.length_from_si(x))
                    .collect()
            })
            .collect(),
        w: map.internal_row().to_vec(),
        a_mat: (0..=n)
            .map(|k| {
                map.a_row(k)
                    .iter()
                    .map(|&x| units.inverse_length_from_si(x))
                    .collect()
            })
            .collect(),
        a: map.a().to_vec(),
        balanced: report.balanced,
        imbalance: report.imbalance,
        condition_number: report.condition_number,
        f_min: units.force_from_si(bounds.f_min()),
        f_max: units.force_from_si(bounds.f_max()),
        f_max_required: units.force_from_si(map.required_f_max(bounds.f_min())),
        workspace: workspace_figures(finger, units),
    }
}

/// The JSON report: `{"hand", "units", "fingers": [{"name", "joints", "tendons", "R", "W",
/// "A", "a", "balanced", "imbalance", "f_min", "f_max", "f_max_required",
/// "condition_number", "tension_gauge", "posture_dependent", "joint_limits",
/// "reference_posture", "workspace"}]}`, matrices as row lists; `tension_gauge` is the
/// file's `actuator` or `finger`, or null when it does not say. For a posture-dependent
/// finger, R … condition_number are at `reference_posture` (rad) and `workspace` is
/// `{"samples", "R_min", "R_max", "imbalance": [min, max], "condition_number": [min, max],
/// "worst_posture", "f_max_required"}` over the sampled joint box (`f_max_required` is eq. 9
/// at `worst_posture`); it is null for a finger with constant arms.
pub fn report_json(hand: &Hand, units: Units) -> Value {
    let fingers: Vec<Value> = hand
        .fingers()
        .iter()
        .map(|f| {
            let fig = figures(f, units);
            let tendons: Vec<&str> = f.tendons().iter().map(|t| t.name()).collect();
            json!({
                "name": f.name(),
                "joints": f.joints(),
                "tendons": tendons,
                "R": fig.r,
                "W": fig.w,
                "A": fig.a_mat,
                "a": fig.a,
                "balanced": fig.balanced,
                "imbalance": fig.imbalance,
                "f_min": fig.f_min,
                "f_max": fig.f_max,
                "f_max_required": fig.f_max_required,
                "condition_number": fig.condition_number,
                "tension_gauge": f.tension_gauge().map(|g| g.name()),
                "posture_dependent": f.posture_dependent(),
                "joint_limits": f.joint_limits(),
                "reference_posture": f.reference_posture(),
                "workspace": fig.workspace.as_ref().map(|w| json!({
                    "samples": w.samples,
                    "R_min": w.r_min,
                    "R_max": w.r_max,
                    "imbalance": w.imbalance,
                    "condition_number": w.condition_number,
                    "worst_posture": w.worst_posture,
                    "f_max_required": w.f_max_required,
                })),
            })
        })
        .collect();
    json!({ "hand": hand.name(), "valid": true, "units": units.name(), "fingers": fingers })
}

fn write_matrix(out: &mut dyn Write, rows: &[Vec<f64>], labels: &[String]) -> std::io::Result<()> {
    let width = labels.iter().map(|l| l.chars().count()).max().unwrap_or(0);
    for (row, label) in rows.iter().zip(labels) {
        // Padded by hand: `{:<width$}` panics for widths of 65 536 and more (a name that
        // long is valid in a hand file).
        let pad = width - label.chars().count();
        write!(out, "    {label}{} [", " ".repeat(pad))?;
        for x in row {
            write!(out, " {x:>11.6}")?;
        }
        writeln!(out, " ]")?;
    }
    Ok(())
}

fn write_text(out: &mut dyn Write, hand: &Hand, path: &str, units: Units) -> std::io::Result<()> {
    writeln!(
        out,
        "{path}: hand `{}` is valid: {} finger(s); units {}",
        hand.name(),
        hand.fingers().len(),
        units.name()
    )?;
    let f_unit = units.force_unit();
    let l_unit = units.length_unit();
    for finger in hand.fingers() {
        let fig = figures(finger, units);
        let n = finger.joints().len();
        let tendons: Vec<String> = finger.tendons().iter().map(|t| t.name.clone()).collect();
        writeln!(out)?;
        writeln!(
            out,
            "finger `{}`: n = {n} joints, {} tendons",
            finger.name(),
            n + 1
        )?;
        writeln!(out, "  joints:  {}", finger.joints().join(", "))?;
        writeln!(out, "  tendons: {}", tendons.join(", "))?;
        if finger.posture_dependent() {
            writeln!(
                out,
                "  moment arms depend on the posture (guide sites); R … eq. 9 below are at the \
                 reference posture q = {} rad",
                posture_text(finger.reference_posture())
            )?;
        }
        writeln!(
            out,
            "  R ({l_unit}; rows = joints, columns = tendons; τ = R f):"
        )?;
        write_matrix(out, &fig.r, finger.joints())?;
        writeln!(out, "  W (internal-tension row, t = W f):")?;
        write_matrix(out, std::slice::from_ref(&fig.w), &["W".to_owned()])?;
        writeln!(out, "  A (1/{l_unit}; rows = tendons; f = A τ + a t):")?;
        write_matrix(out, &fig.a_mat, &tendons)?;
        writeln!(out, "  a:")?;
        write_matrix(out, std::slice::from_ref(&fig.a), &["a".to_owned()])?;
        writeln!(
            out,
            "  balanced (eq. 11): {} (imbalance max a / min a − 1 = {:.3e}; balanced means ≤ {:e})",
            if fig.balanced { "yes" } else { "no" },
            fig.imbalance - 1.0,
            sinew_core::tendon_map::BALANCE_TOLERANCE
        )?;
        writeln!(out, "  condition number of R: {:.6}", fig.condition_number)?;
        writeln!(
            out,
            "  eq. 9: f_max ≥ f_min · {:.6} = {:.6} {f_unit}",
            fig.imbalance, fig.f_max_required
        )?;
        writeln!(
            out,
            "  default bounds: f_min = {:.6} {f_unit}, f_max = {:.6} {f_unit}",
            fig.f_min, fig.f_max
        )?;
        let gauges = match finger.tension_gauge() {
            Some(TensionGauge::Actuator) => {
                "between drive and conduit (tension_gauge=\"actuator\")"
            }
            Some(TensionGauge::Finger) => "between conduit and finger (tension_gauge=\"finger\")",
            None => "not given (a simulation reads the actuator side)",
        };
        writeln!(out, "  tension gauges: {gauges}")?;
        if let Some(w) = &fig.workspace {
            write_workspace(out, finger, w, units)?;
        }
    }
    Ok(())
}

fn write_workspace(
    out: &mut dyn Write,
    finger: &Finger,
    w: &WorkspaceFigures,
    units: Units,
) -> std::io::Result<()> {
    let l_unit = units.length_unit();
    let f_unit = units.force_unit();
    let limits: Vec<String> = finger
        .joints()
        .iter()
        .zip(finger.joint_limits())
        .map(|(j, l)| format!("{j} [{:.4}, {:.4}]", l[0], l[1]))
        .collect();
    writeln!(
        out,
        "  over the joint limits ({} rad): {} sampled postures (corners, centre, Halton points)",
        limits.join(", "),
        w.samples
    )?;
    writeln!(out, "    R min ({l_unit}):")?;
    write_matrix(out, &w.r_min, finger.joints())?;
    writeln!(out, "    R max ({l_unit}):")?;
    write_matrix(out, &w.r_max, finger.joints())?;
    writeln!(
        out,
        "    imbalance max a / min a (eq. 11): [{:.6}, {:.6}]",
        w.imbalance[0], w.imbalance[1]
    )?;
    writeln!(
        out,
        "    condition number of R: [{:.6}, {:.6}]",
        w.condition_number[0], w.condition_number[1]
    )?;
    writeln!(
        out,
        "    eq. 9 at the worst posture q = {} rad: f_max ≥ f_min · {:.6} = {:.6} {f_unit}",
        posture_text(&w.worst_posture),
        w.imbalance[1],
        w.f_max_required
    )
}

/// A posture as `[0.1000, -0.2000]`.
fn posture_text(q: &[f64]) -> String {
    let parts: Vec<String> = q.iter().map(|x| format!("{x:.4}")).collect();
    format!("[{}]", parts.join(", "))
}
