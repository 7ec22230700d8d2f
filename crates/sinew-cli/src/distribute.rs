//! `sinew distribute HAND --finger F --torque T1,T2,…`: one bounded tension distribution
//! (Sec. II-B) with the finger's default bounds or `--f-min` / `--f-max`.

use anyhow::Context as _;
use serde_json::json;
use sinew_core::{Method, TensionDistributor};

use crate::{Context, FingerArgs, Subcommand, find_finger, load_hand, num, resolve_bounds};

/// `--method`: a [`Method`] name, parsed by its `FromStr` (whose error lists the names).
fn parse_method(s: &str) -> Result<Method, sinew_core::UnknownName> {
    s.parse()
}

/// Arguments of `sinew distribute`.
#[derive(Debug, clap::Args)]
pub struct DistributeArgs {
    /// Hand, finger and bounds.
    #[command(flatten)]
    pub target: FingerArgs,
    /// Joint torques, comma-separated, one per joint in the finger's order (N·m, or in·lbf
    /// with --units imperial).
    #[arg(
        long,
        value_delimiter = ',',
        allow_hyphen_values = true,
        required = true,
        num_args = 1
    )]
    pub torque: Vec<f64>,
    /// Distribution method: exact (the exact optimum, always within bounds when eq. 9 holds)
    /// or paper (the paper's algorithm capped at one iteration, Sec. II-B).
    #[arg(long, default_value = "exact", value_parser = parse_method)]
    pub method: Method,
}

impl Subcommand for DistributeArgs {
    fn run(&self, ctx: &mut Context<'_>) -> anyhow::Result<()> {
        let units = ctx.units;
        let hand = load_hand(&self.target.hand)?;
        let finger = find_finger(&hand, &self.target.finger)?;
        let n = finger.joints().len();
        if self.torque.len() != n {
            anyhow::bail!(
                "got {} torques, but finger `{}` has {n} joints ({}); give {n} comma-separated values",
                self.torque.len(),
                finger.name(),
                finger.joints().join(", ")
            );
        }
        if let Some((i, t)) = self.torque.iter().enumerate().find(|(_, t)| !t.is_finite()) {
            anyhow::bail!(
                "torque on joint `{}` is {t}, not a finite number",
                finger.joints()[i]
            );
        }
        let bounds = resolve_bounds(finger, self.target.f_min, self.target.f_max, units)?;
        let dist = TensionDistributor::new(finger.map(), bounds, self.method)
            .context("cannot pair the finger with these bounds")?;
        let tau: Vec<f64> = self.torque.iter().map(|&t| units.torque_to_si(t)).collect();
        let d = dist.distribute(&tau)?;
        let tensions: Vec<f64> = d
            .tensions()
            .iter()
            .map(|&f| units.force_from_si(f))
            .collect();
        let internal = units.force_from_si(d.internal);
        if ctx.json {
            let v = json!({
                "tensions": tensions,
                "alpha": d.alpha,
                "internal": internal,
                "scaled": d.scaled(),
                "method": d.method.name(),
                "units": units.name(),
            });
            writeln!(ctx.out, "{}", serde_json::to_string_pretty(&v)?)?;
            return Ok(());
        }
        let fu = units.force_unit();
        writeln!(
            ctx.out,
            "finger `{}`, method {}, bounds [{}, {}] {fu}",
            finger.name(),
            d.method.name(),
            num(units.force_from_si(bounds.f_min())),
            num(units.force_from_si(bounds.f_max()))
        )?;
        for (t, f) in finger.tendons().iter().zip(&tensions) {
            writeln!(ctx.out, "  {:<16} {f:>12.6} {fu}", t.name)?;
        }
        writeln!(
            ctx.out,
            "  alpha = {:.6}{}, internal tension t = {internal:.6} {fu}",
            d.alpha,
            if d.scaled() {
                " (torques scaled down to stay within f_max)"
            } else {
                ""
            }
        )?;
        Ok(())
    }
}
