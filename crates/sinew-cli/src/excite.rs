//! `sinew excite HAND --finger F [-o scenario.toml]`: a scenario (`docs/scenarios.md`) that
//! excites every parameter `sinew identify` fits (`sinew_identify::excite`): each joint steps
//! through a staircase of levels across its range. Run it with `sinew simulate` (or replay its
//! setpoints on the real hand) to record the log.

use std::path::{Path, PathBuf};

use anyhow::Context as _;
use sinew_identify::{ExciteOptions, excitation_scenario};

use crate::{Context, Subcommand, find_finger, load_hand};

/// Arguments of `sinew excite`.
#[derive(Debug, clap::Args)]
pub struct ExciteArgs {
    /// The hand file.
    pub hand: String,
    /// The finger to excite.
    #[arg(long)]
    pub finger: String,
    /// Write the scenario here (default: stdout); its `hand` is then relative to it.
    #[arg(short = 'o', long)]
    pub output: Option<PathBuf>,
    /// Seconds per level.
    #[arg(long, default_value_t = ExciteOptions::default().hold_s)]
    pub hold: f64,
    /// Levels per joint.
    #[arg(long, default_value_t = ExciteOptions::default().levels)]
    pub levels: usize,
}

/// `target` relative to the directory `from` when both resolve, else `target` absolute.
fn relative_to(target: &Path, from: &Path) -> String {
    let (Ok(t), Ok(f)) = (target.canonicalize(), from.canonicalize()) else {
        return target.display().to_string();
    };
    let (tc, fc): (Vec<_>, Vec<_>) = (t.components().collect(), f.components().collect());
    let common = tc.iter().zip(&fc).take_while(|(a, b)| a == b).count();
    let mut out = PathBuf::new();
    for _ in common..fc.len() {
        out.push("..");
    }
    for c in &tc[common..] {
        out.push(c);
    }
    out.display().to_string()
}

impl Subcommand for ExciteArgs {
    fn run(&self, ctx: &mut Context<'_>) -> anyhow::Result<()> {
        let hand = load_hand(&self.hand)?;
        find_finger(&hand, &self.finger)?;
        let options = ExciteOptions {
            hold_s: self.hold,
            levels: self.levels,
            ..ExciteOptions::default()
        };
        let hand_path = Path::new(&self.hand);
        let hand_ref = match &self.output {
            Some(out) => {
                let dir = out.parent().filter(|p| !p.as_os_str().is_empty());
                relative_to(hand_path, dir.unwrap_or(Path::new(".")))
            }
            None => relative_to(hand_path, Path::new(".")),
        };
        let text = excitation_scenario(&hand, &self.finger, &hand_ref, &options)?;
        match &self.output {
            Some(out) => {
                std::fs::write(out, &text)
                    .with_context(|| format!("cannot write {}", out.display()))?;
                writeln!(ctx.err, "wrote {}", out.display())?;
            }
            None => write!(ctx.out, "{text}")?,
        }
        Ok(())
    }
}
