//! `sinew design HAND --finger F --required LO1:HI1,… [--radius-range MIN,MAX]
//! [--keep-balanced] [-o OUT]`: the finger's tendon radii optimised (COBYLA) to maximise the
//! capacity margin of the required box with the file's bounds, keeping each radius's sign and
//! zeros, tendon-controllability and eq. 9 (and balance, eq. 11, with `--keep-balanced`); the
//! new hand file differs from the input only in the changed radius values. With `-o` the file
//! goes to OUT and the before/after report to stdout; without, the file to stdout and the
//! report to stderr.

use std::path::PathBuf;

use anyhow::Context as _;
use serde_json::json;
use sinew_urdf::design::{DesignFigures, DesignOptions, design_radii};

use crate::analyze::parse_required;
use crate::{Context, Subcommand, Units, find_finger, load_hand};

/// Arguments of `sinew design`.
#[derive(Debug, clap::Args)]
pub struct DesignArgs {
    /// The hand file.
    pub hand: String,
    /// The finger to design.
    #[arg(long)]
    pub finger: String,
    /// The required torque box, LO:HI per joint, comma-separated (N·m, or in·lbf with
    /// --units imperial).
    #[arg(long, allow_hyphen_values = true)]
    pub required: String,
    /// MIN,MAX of every |radius| (m, or in with --units imperial); default ½ · the smallest
    /// and 2 · the largest of the finger's.
    #[arg(long, allow_hyphen_values = true)]
    pub radius_range: Option<String>,
    /// Keep the finger balanced (eq. 11: each joint's radii sum to zero).
    #[arg(long)]
    pub keep_balanced: bool,
    /// Write the new hand file here (default: stdout, with the report on stderr).
    #[arg(short = 'o', long)]
    pub output: Option<PathBuf>,
    /// Most objective evaluations of the optimiser.
    #[arg(long, default_value_t = 4000)]
    pub evaluations: usize,
}

/// Parses `--radius-range MIN,MAX` (in `units`) into metres.
fn parse_range(text: &str, units: Units) -> anyhow::Result<[f64; 2]> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let [a, b] = parts.as_slice() else {
        anyhow::bail!("--radius-range must be MIN,MAX (two numbers); got `{text}`");
    };
    let parse = |s: &str, which: &str| -> anyhow::Result<f64> {
        let v: f64 = s
            .parse()
            .map_err(|_| anyhow::anyhow!("--radius-range: {which} (`{s}`) is not a number"))?;
        if !v.is_finite() || v <= 0.0 {
            anyhow::bail!("--radius-range: {which} = {v} must be a finite length > 0");
        }
        Ok(match units {
            Units::Si => v,
            Units::Imperial => sinew_core::units::inches_to_metres(v),
        })
    };
    let (lo, hi) = (parse(a, "MIN")?, parse(b, "MAX")?);
    if lo > hi {
        anyhow::bail!("--radius-range is empty: MIN = {a} > MAX = {b}");
    }
    Ok([lo, hi])
}

fn figures_text(f: &DesignFigures, units: Units) -> String {
    let tu = units.torque_unit();
    let t = |x: f64| format!("{:.6}", units.torque_from_si(x));
    let alone: Vec<String> = f
        .max_torques
        .iter()
        .map(|r| format!("[{}, {}]", t(r[0]), t(r[1])))
        .collect();
    format!(
        "margin {} {tu}; torques alone {} {tu}; eq. 9 needs f_max ≥ {:.6} {}; imbalance max a / min a = {:.6}{}",
        t(f.margin),
        alone.join(" "),
        units.force_from_si(f.required_f_max),
        units.force_unit(),
        f.imbalance,
        if f.balanced { " (balanced)" } else { "" }
    )
}

fn figures_json(f: &DesignFigures, units: Units) -> serde_json::Value {
    json!({
        "radii": f.radii.iter().map(|r| r.iter().map(|&x| units.length_from_si(x)).collect::<Vec<_>>()).collect::<Vec<_>>(),
        "margin": units.torque_from_si(f.margin),
        "max_torques": f.max_torques.iter().map(|r| [units.torque_from_si(r[0]), units.torque_from_si(r[1])]).collect::<Vec<_>>(),
        "required_f_max": units.force_from_si(f.required_f_max),
        "imbalance": f.imbalance,
        "balanced": f.balanced,
    })
}

impl Subcommand for DesignArgs {
    fn run(&self, ctx: &mut Context<'_>) -> anyhow::Result<()> {
        let units = ctx.units;
        let hand = load_hand(&self.hand)?;
        let finger = find_finger(&hand, &self.finger)?;
        let (lo, hi) = parse_required(&self.required, finger, units, "--required")?;
        let radius_range = self
            .radius_range
            .as_deref()
            .map(|r| parse_range(r, units))
            .transpose()?;
        let text = sinew_urdf::read_text_file(std::path::Path::new(&self.hand))
            .with_context(|| format!("cannot read {}", self.hand))?;
        let opts = DesignOptions {
            lo,
            hi,
            radius_range,
            keep_balanced: self.keep_balanced,
            max_evaluations: self.evaluations,
        };
        let d = design_radii(&text, &self.hand, &self.finger, &opts)?;
        let report = if ctx.json {
            serde_json::to_string_pretty(&json!({
                "finger": self.finger,
                "units": units.name(),
                "before": figures_json(&d.before, units),
                "after": figures_json(&d.after, units),
                "changed": d.changed,
                "evaluations": d.evaluations,
                "radius_range": d.radius_range.map(|x| units.length_from_si(x)),
                "feasible": d.after.margin >= 0.0,
                "output": self.output.as_ref().map(|p| p.display().to_string()),
            }))?
        } else {
            let mut s = format!(
                "finger `{}`: {} radius values changed ({} evaluations, |radius| in [{:.6}, {:.6}] {})\n  before: {}\n  after:  {}\n",
                self.finger,
                d.changed,
                d.evaluations,
                units.length_from_si(d.radius_range[0]),
                units.length_from_si(d.radius_range[1]),
                units.length_unit(),
                figures_text(&d.before, units),
                figures_text(&d.after, units)
            );
            if d.after.margin < 0.0 {
                s.push_str(
                    "  the margin stays negative: no radii in the range put the whole required box inside T (best found above)\n",
                );
            }
            s
        };
        match &self.output {
            Some(path) => {
                std::fs::write(path, &d.text)
                    .with_context(|| format!("-o: cannot write {}", path.display()))?;
                writeln!(ctx.out, "{}", report.trim_end())?;
            }
            None => {
                write!(ctx.out, "{}", d.text)?;
                writeln!(ctx.err, "{}", report.trim_end())?;
            }
        }
        Ok(())
    }
}
