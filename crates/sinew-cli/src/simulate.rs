//! `sinew simulate SCENARIO [--out DIR]`: runs every run of a scenario file (closed loop:
//! `sinew-control` controllers around the `sinew-sim` plant), writes CSV time series, PNG
//! plots and the JSON summary into the output folder, and prints the summary (JSON with
//! `--json`, in SI units throughout).

use std::path::{Path, PathBuf};

use anyhow::Context as _;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde_json::Value;
use sinew::scenario::report;
use sinew::scenario::run::{RunTrace, run};
use sinew::scenario::scenario::Scenario;

use crate::{Context, Subcommand, Units, num};

/// Arguments of `sinew simulate`.
#[derive(Debug, clap::Args)]
pub struct SimulateArgs {
    /// The scenario file (TOML).
    pub scenario: String,
    /// Folder for the CSV, PNG and JSON outputs (default: `out/<scenario name>`).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// The runs of one scenario and where their outputs went.
pub struct Simulated {
    /// The validated scenario.
    pub scenario: Scenario,
    /// One trace per run.
    pub runs: Vec<RunTrace>,
    /// The JSON summary.
    pub summary: Value,
    /// Files written.
    pub files: Vec<PathBuf>,
    /// Warnings for a person: fingers whose controller faulted on some ticks.
    pub warnings: Vec<String>,
}

/// Loads, runs and writes one scenario. `progress` draws a bar on stderr.
pub fn simulate(path: &Path, out: Option<&Path>, progress: bool) -> anyhow::Result<Simulated> {
    simulate_in(path, out, progress, report::OutputUnits::Si)
}

/// The report units of `units`.
pub fn output_units(units: Units) -> report::OutputUnits {
    match units {
        Units::Si => report::OutputUnits::Si,
        Units::Imperial => report::OutputUnits::Imperial,
    }
}

/// [`simulate`] with the summary, CSV files and plots in `units` (`--units`).
pub fn simulate_in(
    path: &Path,
    out: Option<&Path>,
    progress: bool,
    units: report::OutputUnits,
) -> anyhow::Result<Simulated> {
    simulate_scenario(Scenario::from_file(path)?, out, progress, units)
}

/// Wall time above which `sinew simulate` prints its estimate before running, s.
pub const ESTIMATE_NOTICE_S: f64 = 10.0;

/// The note `sinew simulate` prints on stderr before a scenario whose runs are estimated to
/// take more than [`ESTIMATE_NOTICE_S`] ([`Scenario::work_estimate`]), else `None`.
pub fn estimate_notice(scenario: &Scenario) -> Option<String> {
    let w = scenario.work_estimate();
    (w.seconds > ESTIMATE_NOTICE_S).then(|| {
        format!(
            "{} run(s) of {} control tick(s) per finger and {} physics steps each; expect about {} s",
            w.runs,
            num(w.control_ticks),
            num(w.physics_steps),
            num(w.seconds.round())
        )
    })
}

/// [`simulate_in`] for a scenario already read.
pub fn simulate_scenario(
    scenario: Scenario,
    out: Option<&Path>,
    progress: bool,
    units: report::OutputUnits,
) -> anyhow::Result<Simulated> {
    let mut runs = Vec::new();
    for i in 0..scenario.runs().len() {
        let bar = if progress {
            let bar = ProgressBar::with_draw_target(Some(1000), ProgressDrawTarget::stderr());
            if let Ok(style) = ProgressStyle::with_template("{msg:24} [{bar:40}] {percent:>3}%") {
                bar.set_style(style.progress_chars("=> "));
            }
            // At most 24 characters, so that a long name cannot wrap the bar's line (which
            // leaves cursor artefacts): the end of the label is kept, it tells runs apart.
            let full = format!("{} / {}", scenario.name(), scenario.runs()[i].label);
            bar.set_message(fit(&full, 24));
            Some(bar)
        } else {
            None
        };
        let mut tick = |fraction: f64| {
            if let Some(bar) = &bar {
                bar.set_position((fraction * 1000.0) as u64);
            }
        };
        let trace = run(&scenario, i, &mut tick)
            .with_context(|| format!("run `{}`", scenario.runs()[i].label))?;
        if let Some(bar) = bar {
            bar.finish_and_clear();
        }
        runs.push(trace);
    }
    let dir = out
        .map(Path::to_path_buf)
        .unwrap_or_else(|| Path::new("out").join(report::slug(scenario.name())));
    let files = report::write_outputs_in(&dir, scenario.name(), &runs, units)
        .map_err(|e| anyhow::anyhow!("writing outputs: {e}"))?;
    let summary = report::summary_in(scenario.name(), &runs, units);
    let mut warnings = scenario.warnings().to_vec();
    warnings.extend(report::fault_report(&runs).map_err(anyhow::Error::msg)?);
    Ok(Simulated {
        scenario,
        runs,
        summary,
        files,
        warnings,
    })
}

/// `text` in at most `width` characters: as is, or "…" and its last `width − 1` characters.
pub fn fit(text: &str, width: usize) -> String {
    let n = text.chars().count();
    if n <= width {
        text.to_owned()
    } else {
        let tail: String = text.chars().skip(n + 1 - width).collect();
        format!("…{tail}")
    }
}

fn fmt_opt(v: &Value, scale: f64) -> String {
    v.as_f64()
        .map_or_else(|| "—".to_string(), |x| num(x * scale))
}

/// Prints the text form of a summary.
pub fn print_summary(
    out: &mut dyn std::io::Write,
    summary: &Value,
    units: Units,
) -> anyhow::Result<()> {
    let (fu, tu) = (units.force_unit(), units.torque_unit());
    writeln!(
        out,
        "scenario {}",
        summary["scenario"].as_str().unwrap_or("?")
    )?;
    for r in summary["runs"].as_array().into_iter().flatten() {
        let on_off = |v: &Value| {
            if v.as_bool() == Some(false) {
                "off"
            } else {
                "on"
            }
        };
        let gauges = match r["tension_gauge"].as_str() {
            Some(side) => format!("at the {side} side"),
            None => "as the hand file says".to_string(),
        };
        writeln!(
            out,
            "run {} (controller {}, conduit friction {}, tension gauges {gauges}, taut guard {})",
            r["label"].as_str().unwrap_or("?"),
            r["controller"].as_str().unwrap_or("?"),
            r["conduit_friction"],
            on_off(&r["taut_guard"]),
        )?;
        for f in r["fingers"].as_array().into_iter().flatten() {
            let integrator = match &f["position_integrator"] {
                Value::Object(p) => format!("{} /s, {} rad", p["rate_per_s"], p["limit_rad"]),
                _ => "off".to_string(),
            };
            let t_min = f["tension_min_n"].as_f64().map(|x| units.force_from_si(x));
            let t_max = f["tension_max_n"].as_f64().map(|x| units.force_from_si(x));
            writeln!(
                out,
                "  finger {} (gauges at the {} side, position integrator {integrator}): tensions {} .. {} {fu} ({} % of ticks after 50 ms in [0.9 f_min, 1.1 f_max], {} below 0.5 f_min), off-axis torque peak {} {tu}",
                f["name"].as_str().unwrap_or("?"),
                f["tension_gauge"].as_str().unwrap_or("?"),
                t_min.map_or("—".into(), num),
                t_max.map_or("—".into(), num),
                f["tension_in_bounds_fraction"]
                    .as_f64()
                    .map_or("—".into(), |x| num((1000.0 * x).round() / 10.0)),
                f["slack_ticks"],
                f["offaxis_torque_peak_nm"]
                    .as_f64()
                    .map_or("—".into(), |x| num(units.torque_from_si(x))),
            )?;
            if let Some(onset) = f["scaling_onset"].as_object() {
                writeln!(
                    out,
                    "    scaling from t = {} s at a reference torque of {} {tu}",
                    fmt_opt(&onset["time_s"], 1.0),
                    onset["reference_torque_nm"]
                        .as_f64()
                        .map_or("—".into(), |x| num(units.torque_from_si(x))),
                )?;
            }
            for s in f["steps"].as_array().into_iter().flatten() {
                writeln!(out, "    step at t = {} s", fmt_opt(&s["t_start_s"], 1.0))?;
                for j in s["joints"].as_array().into_iter().flatten() {
                    if j["settling_time_s"].is_null() && j["rise_time_s"].is_null() {
                        writeln!(
                            out,
                            "      {:<18} still: peak deviation {} rad",
                            j["name"].as_str().unwrap_or("?"),
                            fmt_opt(&j["peak_deviation_rad"], 1.0)
                        )?;
                    } else if j["reached_setpoint"] == false {
                        writeln!(
                            out,
                            "      {:<18} did not reach its setpoint: {} rad short at the end of the segment",
                            j["name"].as_str().unwrap_or("?"),
                            fmt_opt(&j["steady_state_error_rad"], 1.0),
                        )?;
                    } else {
                        writeln!(
                            out,
                            "      {:<18} settling {} s, rise {} s, overshoot {}, steady-state error {} rad",
                            j["name"].as_str().unwrap_or("?"),
                            fmt_opt(&j["settling_time_s"], 1.0),
                            fmt_opt(&j["rise_time_s"], 1.0),
                            fmt_opt(&j["overshoot"], 1.0),
                            fmt_opt(&j["steady_state_error_rad"], 1.0),
                        )?;
                    }
                }
            }
            for r in f["ramps"].as_array().into_iter().flatten() {
                writeln!(
                    out,
                    "    ramp from t = {} s to {} s",
                    fmt_opt(&r["t_start_s"], 1.0),
                    fmt_opt(&r["t_end_s"], 1.0)
                )?;
                for j in r["joints"].as_array().into_iter().flatten() {
                    writeln!(
                        out,
                        "      {:<18} tracking error RMS {} rad, peak {} rad, lag {} s",
                        j["name"].as_str().unwrap_or("?"),
                        fmt_opt(&j["rms_error_rad"], 1.0),
                        fmt_opt(&j["peak_error_rad"], 1.0),
                        fmt_opt(&j["lag_s"], 1.0),
                    )?;
                }
            }
        }
    }
    Ok(())
}

impl Subcommand for SimulateArgs {
    fn run(&self, ctx: &mut Context<'_>) -> anyhow::Result<()> {
        let scenario = Scenario::from_file(Path::new(&self.scenario))?;
        if let Some(note) = estimate_notice(&scenario) {
            writeln!(ctx.err, "note: {note}")?;
        }
        let done = simulate_scenario(
            scenario,
            self.out.as_deref(),
            ctx.progress,
            output_units(ctx.units),
        )?;
        for w in &done.warnings {
            writeln!(ctx.err, "warning: {w}")?;
        }
        if ctx.json {
            writeln!(ctx.out, "{}", serde_json::to_string_pretty(&done.summary)?)?;
        } else {
            // The text is printed from the SI summary, converted as it is printed.
            let si = report::summary(done.scenario.name(), &done.runs);
            print_summary(ctx.out, &si, ctx.units)?;
            if let Some(dir) = done.files.first().and_then(|f| f.parent()) {
                writeln!(
                    ctx.out,
                    "wrote {} files to {}",
                    done.files.len(),
                    dir.display()
                )?;
            }
        }
        Ok(())
    }
}
