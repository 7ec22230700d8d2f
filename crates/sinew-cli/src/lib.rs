//! # sinew-cli
//!
//! The `sinew` command-line tool, as a library so that it can be tested without spawning
//! processes: [`run`] parses the arguments, runs one subcommand and writes to the given
//! writers.
//!
//! * `sinew check HAND` — validate a hand file and print each finger's tendon model.
//! * `sinew distribute HAND --finger F --torque T1,T2,…` — one tension distribution.
//! * `sinew sweep HAND --finger F --torque-range=LO,HI --points K` — the computational study
//!   of Sec. II-D on a K^n torque grid, in parallel.
//! * `sinew simulate SCENARIO [--out DIR]` — closed-loop simulation of a scenario file.
//! * `sinew demo` — the sweep and the three Robonaut-2 scenarios with a Markdown report.
//! * `sinew export mjcf HAND [-o FILE]` — an MJCF model of the hand for MuJoCo.
//! * `sinew analyze HAND [--finger F] [--required LO:HI,…]` — what each finger can do: its
//!   torque polytope, each joint's torque alone and the capacity margin for a required box.
//! * `sinew design HAND --finger F --required LO:HI,… [-o OUT]` — radii optimised for a
//!   required torque box, written into a copy of the hand file.
//! * `sinew identify LOG.csv --hand HAND --finger F [--fit …] [-o OUT]` — a finger's radii,
//!   stiffness, gauge offsets and conduit friction fitted to a logged motion.
//! * `sinew excite HAND --finger F [-o SCENARIO]` — a scenario whose log excites them all.
//!
//! Every command takes `--units si|imperial` and `--json`. Adding a subcommand is one
//! [`Command`] variant and one file with its `Args` type implementing [`Subcommand`].

use std::ffi::OsString;
use std::io::Write;

use anyhow::Context as _;
use clap::Parser;
use sinew_urdf::{Finger, Hand, HandError};

pub mod analyze;
pub mod analyze_plots;
pub mod check;
pub mod demo;
pub mod design;
pub mod distribute;
pub mod excite;
pub mod export;
pub mod identify;
pub mod simulate;
pub mod sweep;
pub mod units;

pub use units::Units;

/// Command-line arguments of `sinew`.
#[derive(Debug, Parser)]
#[command(
    name = "sinew",
    version,
    about = "Tendon-driven fingers: check hand files, distribute tensions, sweep torque grids, simulate, export to MuJoCo"
)]
pub struct Cli {
    /// Units of inputs and outputs: si (N, m, N·m) or imperial (lbf, in, in·lbf).
    #[arg(long, value_enum, global = true, default_value_t = Units::Si)]
    pub units: Units,
    /// Print machine-readable JSON on stdout instead of text.
    #[arg(long, global = true)]
    pub json: bool,
    /// The subcommand.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, clap::Subcommand)]
pub enum Command {
    /// Validate a hand file and print each finger's tendon model.
    Check(check::CheckArgs),
    /// Distribute joint torques of one finger to tendon tensions.
    Distribute(distribute::DistributeArgs),
    /// Run the tension distribution over a K^n grid of joint torques (Sec. II-D).
    Sweep(sweep::SweepArgs),
    /// Simulate a scenario file: closed-loop runs, CSV, PNG plots and a summary.
    Simulate(simulate::SimulateArgs),
    /// Reproduce the paper on the reference hand: the Sec. II-D sweep and three scenarios.
    Demo(demo::DemoArgs),
    /// Export the hand to another format (MJCF for MuJoCo).
    Export(export::ExportArgs),
    /// What each finger can do: torque polytope, torques alone, capacity margin.
    Analyze(analyze::AnalyzeArgs),
    /// Optimise a finger's tendon radii for a required torque box; write a new hand file.
    Design(design::DesignArgs),
    /// Fit a finger's radii, stiffness, gauge offsets and friction to a logged motion.
    Identify(identify::IdentifyArgs),
    /// Write a scenario that excites every parameter `identify` fits.
    Excite(excite::ExciteArgs),
}

impl Command {
    fn subcommand(&self) -> &dyn Subcommand {
        match self {
            Command::Check(a) => a,
            Command::Distribute(a) => a,
            Command::Sweep(a) => a,
            Command::Simulate(a) => a,
            Command::Demo(a) => a,
            Command::Export(a) => a,
            Command::Analyze(a) => a,
            Command::Design(a) => a,
            Command::Identify(a) => a,
            Command::Excite(a) => a,
        }
    }
}

/// The hand file, finger and optional bound overrides shared by `distribute` and `sweep`.
#[derive(Debug, clap::Args)]
pub struct FingerArgs {
    /// The hand file.
    pub hand: String,
    /// The finger.
    #[arg(long)]
    pub finger: String,
    /// Lower tension bound (default: the finger's).
    #[arg(long, allow_hyphen_values = true)]
    pub f_min: Option<f64>,
    /// Upper tension bound (default: the finger's).
    #[arg(long, allow_hyphen_values = true)]
    pub f_max: Option<f64>,
}

/// What a subcommand is given besides its own arguments.
pub struct Context<'a> {
    /// Standard output.
    pub out: &'a mut dyn Write,
    /// Standard error (warnings; errors are printed by [`run`]).
    pub err: &'a mut dyn Write,
    /// `--units`.
    pub units: Units,
    /// `--json`.
    pub json: bool,
    /// Whether progress bars may be drawn (stdout and stderr are terminals, not `--json`).
    pub progress: bool,
}

/// One subcommand: parse-time arguments that know how to run.
pub trait Subcommand {
    /// Runs the command.
    ///
    /// # Errors
    /// Anything that should end the program with a non-zero status; a [`HandError`] is
    /// printed as its located lines, anything else as one `error: …` line.
    fn run(&self, ctx: &mut Context<'_>) -> anyhow::Result<()>;
}

/// Exit status for success.
pub const EXIT_OK: u8 = 0;
/// Exit status when the command failed (invalid hand, bad values, I/O).
pub const EXIT_FAILURE: u8 = 1;
/// Exit status for unusable command-line syntax.
pub const EXIT_USAGE: u8 = 2;

/// Parses `args` (including the program name) and runs the command. `terminal` says whether
/// stdout and stderr are terminals (progress bars are drawn only then). Returns the exit
/// status. Never panics on bad input.
pub fn run<I, T>(args: I, out: &mut dyn Write, err: &mut dyn Write, terminal: bool) -> u8
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let cli = match Cli::try_parse_from(args) {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
                let _ = write!(out, "{}", e.render());
                return EXIT_OK;
            }
            if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
                let _ = write!(err, "{}", e.render());
                return EXIT_USAGE;
            }
            // One line: clap's first line ("error: …"), without the usage block.
            let text = e.render().to_string();
            let first = text.lines().next().unwrap_or("error: invalid arguments");
            let _ = writeln!(err, "{first} (see `sinew --help`)");
            return EXIT_USAGE;
        }
    };
    let mut ctx = Context {
        out,
        err,
        units: cli.units,
        json: cli.json,
        progress: terminal && !cli.json,
    };
    match cli.command.subcommand().run(&mut ctx) {
        Ok(()) => EXIT_OK,
        Err(e) => {
            if let Some(hand) = e.downcast_ref::<HandError>() {
                let _ = writeln!(ctx.err, "{hand}");
            } else {
                let _ = writeln!(ctx.err, "error: {}", one_line(&without_repeats(&e)));
            }
            EXIT_FAILURE
        }
    }
}

/// A number for messages: at most 6 decimals, trailing zeros trimmed (`18.75`, `2`).
pub fn num(x: f64) -> String {
    let s = format!("{x:.6}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        s
    }
}

/// The error and its causes, each cause left out when the text so far already says it (the
/// library errors include their cause in their own message).
fn without_repeats(e: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in e.chain() {
        let part = cause.to_string();
        if text.is_empty() || part.contains(&text) {
            text = part;
        } else if !text.contains(&part) {
            text.push_str(": ");
            text.push_str(&part);
        }
    }
    text
}

fn one_line(s: &str) -> String {
    s.lines().map(str::trim).collect::<Vec<_>>().join(" ")
}

/// Loads a hand file; its error is kept as a [`HandError`] so that [`run`] prints its
/// located lines.
pub fn load_hand(path: &str) -> anyhow::Result<Hand> {
    Ok(Hand::from_file(path)?)
}

/// The finger `name` of `hand`, or an error naming the fingers it has.
pub fn find_finger<'h>(hand: &'h Hand, name: &str) -> anyhow::Result<&'h Finger> {
    hand.finger(name).with_context(|| {
        let names: Vec<&str> = hand.fingers().iter().map(Finger::name).collect();
        format!(
            "hand `{}` has no finger `{name}`; its fingers are: {}",
            hand.name(),
            names.join(", ")
        )
    })
}

/// Bounds from the finger's defaults, overridden by `--f-min` / `--f-max` (given in `units`),
/// checked for sign, order and eq. 9 with messages in `units`.
pub fn resolve_bounds(
    finger: &Finger,
    f_min: Option<f64>,
    f_max: Option<f64>,
    units: Units,
) -> anyhow::Result<sinew_core::TensionBounds> {
    use sinew_core::{BoundsError, TensionBounds};
    let u = units.force_unit();
    let lo = f_min.map_or(finger.bounds().f_min(), |x| units.force_to_si(x));
    let hi = f_max.map_or(finger.bounds().f_max(), |x| units.force_to_si(x));
    let show = |x: f64| num(units.force_from_si(x));
    let bounds = TensionBounds::new(lo, hi).map_err(|e| match e {
        BoundsError::NonFinite { which, .. } => {
            anyhow::anyhow!("tension bound {which} is not a finite number; give a number in {u}")
        }
        BoundsError::NegativeMin { .. } => anyhow::anyhow!(
            "f_min = {} {u} is negative; tendons can only pull, so f_min must be ≥ 0",
            show(lo)
        ),
        BoundsError::MaxNotAboveMin { .. } => anyhow::anyhow!(
            "f_max = {} {u} must be greater than f_min = {} {u}",
            show(hi),
            show(lo)
        ),
        other => anyhow::anyhow!("{other}"),
    })?;
    if let Err(BoundsError::BelowExistenceBound {
        required, ratio, ..
    }) = finger.map().check_bounds(&bounds)
    {
        anyhow::bail!(
            "f_max = {} {u} is below the existence bound of eq. 9 for finger `{}`: with f_min = {} \
             {u} it must be at least {} {u} (f_min · max a / min a = f_min · {ratio:.6})",
            show(hi),
            finger.name(),
            show(lo),
            show(required)
        );
    }
    Ok(bounds)
}
