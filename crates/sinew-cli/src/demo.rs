//! `sinew demo [--hands DIR] [--out DIR]`: the paper on the reference hand in one command —
//! the Sec. II-D sweep and the three Robonaut-2 scenarios (Fig. 3 step response, coupling,
//! Fig. 4 torque ramp) — with a short Markdown report linking the plots.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::Context as _;
use serde_json::Value;

use crate::simulate::simulate;
use crate::sweep::SweepArgs;
use crate::{Context, FingerArgs, Subcommand, Units};

/// The scenarios the demo runs, in `hands/robonaut2/scenarios/`.
pub const SCENARIOS: [&str; 3] = ["step-response.toml", "coupling.toml", "torque-ramp.toml"];

/// Arguments of `sinew demo`.
#[derive(Debug, clap::Args)]
pub struct DemoArgs {
    /// The folder holding `robonaut2/` (default: `hands`, relative to the current folder).
    #[arg(long, default_value = "hands")]
    pub hands: PathBuf,
    /// Folder for the report, plots and data.
    #[arg(long, default_value = "out/demo")]
    pub out: PathBuf,
}

fn sweep_json(hand: &Path) -> anyhow::Result<Value> {
    let args = SweepArgs {
        target: FingerArgs {
            hand: hand.display().to_string(),
            finger: "index".into(),
            f_min: Some(2.0),
            f_max: Some(40.0),
        },
        torque_range: vec![-50.0, 100.0],
        points: 151,
        tolerance: None,
    };
    let (mut out, mut err) = (Vec::new(), Vec::new());
    let mut ctx = Context {
        out: &mut out,
        err: &mut err,
        units: Units::Imperial,
        json: true,
        progress: false,
    };
    args.run(&mut ctx)?;
    Ok(serde_json::from_slice(&out)?)
}

fn figure(v: &Value, key: &str) -> String {
    v[key]
        .as_f64()
        .map_or_else(|| "—".into(), |x| format!("{x:.3}"))
}

impl Subcommand for DemoArgs {
    fn run(&self, ctx: &mut Context<'_>) -> anyhow::Result<()> {
        let r2 = self.hands.join("robonaut2");
        let hand = r2.join("hand.urdf");
        if !hand.exists() {
            anyhow::bail!(
                "no reference hand at {} (run from the repository's top folder, or pass --hands DIR)",
                hand.display()
            );
        }
        std::fs::create_dir_all(&self.out)
            .with_context(|| format!("creating {}", self.out.display()))?;
        let mut md =
            String::from("# sinew demo: Abdallah et al. on the Robonaut-2 reference hand\n\n");
        md.push_str("All figures below were measured by this run; the model's parameters that the paper does not give are assumptions (`docs/simulation.md`).\n\n");

        writeln!(
            ctx.err,
            "sweep: Sec. II-D grid, 151^3 points, bounds [2, 40] lb"
        )?;
        let sweep = sweep_json(&hand)?;
        md.push_str("## Sec. II-D: tension distribution over the torque grid\n\n");
        md.push_str("τ_i ∈ [−50, 100] in·lb at 1 in·lb (151³ points), f ∈ [2, 40] lb.\n\n");
        md.push_str("| method | max tension (lb) | min tension (lb) | out of bounds | scaled | time (s) |\n|---|---|---|---|---|---|\n");
        for (name, label) in [
            ("paper_first", "paper, first scaled solution"),
            ("paper_capped", "paper, capped at one iteration"),
            ("exact", "exact (sinew)"),
        ] {
            let m = &sweep["methods"][name];
            let pct = |k: &str| {
                m[k].as_f64()
                    .map_or_else(|| "—".into(), |x| format!("{:.3} %", 100.0 * x))
            };
            let _ = writeln!(
                md,
                "| {label} | {} | {} | {} | {} | {} |",
                figure(m, "max_tension"),
                figure(m, "min_tension"),
                pct("out_of_bounds_fraction"),
                pct("scaled_fraction"),
                figure(m, "elapsed_s")
            );
        }
        md.push_str("\nThe paper reports, for the first scaled solution, < 2 % of points out of bounds with extremes 41.1 / 1.2 lb, and with one iteration 0 % with 40.2 / 2.0 lb.\n");

        for file in SCENARIOS {
            let path = r2.join("scenarios").join(file);
            let stem = file.trim_end_matches(".toml");
            writeln!(ctx.err, "simulate: {}", path.display())?;
            let done = simulate(&path, Some(&self.out.join(stem)), ctx.progress)?;
            let _ = writeln!(
                md,
                "\n## Scenario `{}`\n\n{}\n",
                done.scenario.name(),
                done.scenario.description()
            );
            let mut text = Vec::new();
            crate::simulate::print_summary(&mut text, &done.summary, Units::Si)?;
            md.push_str("```text\n");
            md.push_str(&String::from_utf8_lossy(&text));
            md.push_str("```\n\n");
            for f in &done.files {
                if f.extension().is_some_and(|e| e == "png") {
                    if let Some(name) = f.file_name() {
                        let _ = writeln!(
                            md,
                            "![{}]({stem}/{})\n",
                            name.to_string_lossy(),
                            name.to_string_lossy()
                        );
                    }
                }
            }
        }
        let report = self.out.join("report.md");
        std::fs::write(&report, md).with_context(|| format!("writing {}", report.display()))?;
        if ctx.json {
            writeln!(
                ctx.out,
                "{}",
                serde_json::json!({ "report": report.display().to_string(), "sweep": sweep })
            )?;
        } else {
            writeln!(ctx.out, "wrote {}", report.display())?;
        }
        Ok(())
    }
}
