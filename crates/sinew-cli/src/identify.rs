//! `sinew identify LOG.csv --hand HAND --finger F [--fit radii,stiffness,offsets,friction]
//! [-o OUT.urdf]`: the finger's parameters fitted to a logged motion (`sinew_identify`): the
//! log is the CSV `sinew simulate` writes per finger (columns `t_s`, `q_<joint>_rad`,
//! `f_<tendon>_n`, `x_<tendon>_m`; others ignored). Prints the estimates with standard
//! errors, each tendon's residual RMS and condition number, and what the log cannot
//! determine (`--json`: the same as JSON); with `-o`, writes the hand file with the
//! identified values, the gauge offsets as `gauge_offset` among them (every other byte
//! unchanged; `sinew_identify::write_hand`).

use std::path::PathBuf;

use anyhow::Context as _;
use serde_json::json;
use sinew_identify::{Estimate, FitSet, IdentifyOptions, Log, LogColumns, identify, write_hand};

use crate::{Context, Subcommand, find_finger, load_hand};

/// Arguments of `sinew identify`.
#[derive(Debug, clap::Args)]
pub struct IdentifyArgs {
    /// The log (CSV, SI units).
    pub log: PathBuf,
    /// The hand file (the nominal values).
    #[arg(long)]
    pub hand: String,
    /// The finger the log is of.
    #[arg(long)]
    pub finger: String,
    /// What to fit, comma-separated: radii, sites, stiffness, offsets, friction (default:
    /// all that apply).
    #[arg(long)]
    pub fit: Option<String>,
    /// Where the gauges sat: actuator or finger (default: as the hand file says).
    #[arg(long)]
    pub tension_gauge: Option<String>,
    /// Write the hand file with the identified values here.
    #[arg(short = 'o', long)]
    pub output: Option<PathBuf>,
}

fn est_text(e: &Estimate, scale: f64, digits: usize) -> String {
    if e.determined {
        format!(
            "{:.*} ± {:.*} (file {:.*})",
            digits,
            e.value * scale,
            digits,
            e.std_error * scale,
            digits,
            e.file * scale
        )
    } else {
        format!("{:.*} (file, not fitted)", digits, e.value * scale)
    }
}

impl Subcommand for IdentifyArgs {
    fn run(&self, ctx: &mut Context<'_>) -> anyhow::Result<()> {
        if ctx.units != crate::Units::Si {
            anyhow::bail!(
                "sinew identify reads the log and prints its estimates in SI units only (drop --units)"
            );
        }
        let hand = load_hand(&self.hand)?;
        let finger = find_finger(&hand, &self.finger)?;
        let mut options = IdentifyOptions::default();
        if let Some(fit) = &self.fit {
            options.fit = fit
                .parse::<FitSet>()
                .map_err(|e| anyhow::anyhow!("--fit: {e}"))?;
        }
        if let Some(g) = &self.tension_gauge {
            options.tension_gauge = Some(
                g.parse()
                    .map_err(|e| anyhow::anyhow!("--tension-gauge: {e}"))?,
            );
        }
        let csv = sinew_urdf::read_text_file(&self.log)
            .with_context(|| format!("cannot read the log {}", self.log.display()))?;
        let log = Log::from_csv(&csv, &LogColumns::of_finger(finger))
            .with_context(|| format!("{}", self.log.display()))?;
        let id = identify(&hand, &self.finger, &log, &options)?;
        if let Some(out) = &self.output {
            let text = sinew_urdf::read_text_file(std::path::Path::new(&self.hand))
                .with_context(|| format!("cannot read {}", self.hand))?;
            let new = write_hand(&text, &self.hand, &id)?;
            std::fs::write(out, new).with_context(|| format!("cannot write {}", out.display()))?;
        }
        if ctx.json {
            let mut v = sinew_identify::report::to_json(&id);
            v["output"] = json!(self.output.as_ref().map(|p| p.display().to_string()));
            writeln!(ctx.out, "{}", serde_json::to_string_pretty(&v)?)?;
            return Ok(());
        }
        let mut s = format!(
            "finger `{}`: {} rows, fitted {} (gauges on the {} side); condition {:.3}\n",
            id.finger, id.rows, id.fit, id.tension_gauge, id.condition
        );
        for t in &id.tendons {
            s += &format!(
                "tendon {} (residual RMS {:.3} µm, condition {:.3})\n",
                t.name,
                t.residual_rms * 1e6,
                t.condition
            );
            for (e, j) in t.radii.iter().zip(&id.joints) {
                if let Some(e) = e {
                    s += &format!("  radius @{j:<16} {} mm\n", est_text(e, 1e3, 4));
                }
            }
            s += &format!(
                "  stiffness {:>15} {} N/m\n",
                "",
                est_text(&t.stiffness, 1.0, 0)
            );
            s += &format!(
                "  conduit_friction {:>8} {} (Θ = {:.4} rad)\n",
                "",
                est_text(&t.friction, 1.0, 4),
                t.wrap_angle
            );
        }
        if let Some(o) = &id.offsets {
            s += &format!(
                "gauge offsets ({} quasi-static rows, torque residual RMS {:.3e} N·m):\n",
                o.rows, o.residual_rms
            );
            for (t, e) in id.tendons.iter().zip(&o.value) {
                s += &format!("  {:<20} {:+.4} ± {:.4} N\n", t.name, e.value, e.std_error);
            }
        }
        for u in &id.undetermined {
            s += &format!("not determined by the log: {u}\n");
        }
        for w in &id.warnings {
            s += &format!("warning: {w}\n");
        }
        if let Some(out) = &self.output {
            s += &format!("wrote {}\n", out.display());
        }
        write!(ctx.out, "{s}")?;
        Ok(())
    }
}
