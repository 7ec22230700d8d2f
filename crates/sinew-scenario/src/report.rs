//! Outputs of a scenario: the JSON summary, CSV time series and PNG plots.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use plotters::prelude::*;
use serde_json::{Value, json};

use crate::metrics::{
    SETTLING_BAND, joint_step_metrics, ramp_metrics, scaling_onset, segments, tension_figures,
};
use crate::run::{FingerTrace, RunTrace};
use crate::scenario::Mode;

/// The units of a scenario's outputs. Angles are radians in the summary and CSV in both, and
/// degrees in the plots.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum OutputUnits {
    /// N, N·m, m.
    #[default]
    Si,
    /// The paper's: lbf, in·lbf, in.
    Imperial,
}

impl OutputUnits {
    /// (factor from N, unit) of forces.
    pub fn force(self) -> (f64, &'static str) {
        match self {
            OutputUnits::Si => (1.0, "N"),
            OutputUnits::Imperial => (1.0 / sinew_core::units::NEWTONS_PER_LBF, "lbf"),
        }
    }
    /// (factor from N·m, unit) of torques.
    pub fn torque(self) -> (f64, &'static str) {
        match self {
            OutputUnits::Si => (1.0, "N·m"),
            OutputUnits::Imperial => (
                1.0 / sinew_core::units::NEWTON_METRES_PER_INCH_LBF,
                "in·lbf",
            ),
        }
    }
    /// (factor from m, unit) of lengths.
    pub fn length(self) -> (f64, &'static str) {
        match self {
            OutputUnits::Si => (1.0, "m"),
            OutputUnits::Imperial => (1.0 / sinew_core::units::METRES_PER_INCH, "in"),
        }
    }
    /// The summary's `units` string.
    pub fn describe(self) -> &'static str {
        match self {
            OutputUnits::Si => "SI (s, rad, N, N·m, m)",
            OutputUnits::Imperial => "imperial (s, rad, lbf, in·lbf, in)",
        }
    }
}

/// `v` with every value under a key ending in `_n` (N) or `_nm` (N·m) converted to `units`,
/// the key renamed to `_lbf` / `_inlbf`.
fn convert_keys(v: Value, units: OutputUnits) -> Value {
    if units == OutputUnits::Si {
        return v;
    }
    let (fk, _) = units.force();
    let (tk, _) = units.torque();
    match v {
        Value::Object(map) => Value::Object(
            map.into_iter()
                .map(|(k, v)| {
                    let scaled = |v: Value, f: f64| match v {
                        Value::Number(n) => n.as_f64().map_or(Value::Null, |x| json!(x * f)),
                        other => convert_keys(other, units),
                    };
                    if let Some(stem) = k.strip_suffix("_nm") {
                        (format!("{stem}_inlbf"), scaled(v, tk))
                    } else if let Some(stem) = k.strip_suffix("_n") {
                        (format!("{stem}_lbf"), scaled(v, fk))
                    } else {
                        (k, convert_keys(v, units))
                    }
                })
                .collect(),
        ),
        Value::Array(a) => Value::Array(a.into_iter().map(|x| convert_keys(x, units)).collect()),
        other => other,
    }
}

/// Setpoint changes smaller than this (rad or N·m) do not start a new step.
const MIN_STEP: f64 = 1e-9;

fn opt(v: Option<f64>) -> Value {
    v.map_or(Value::Null, |x| json!(x))
}

/// The summary of one finger in one run (the keys are listed in `docs/scenarios.md`).
pub fn finger_summary(trace: &FingerTrace) -> Value {
    let s = &trace.samples;
    let n = trace.joints.len();
    let m = trace.tendons.len();
    let t: Vec<f64> = s.iter().map(|x| x.t).collect();
    let q_d: Vec<Vec<f64>> = s.iter().map(|x| x.q_d[..n].to_vec()).collect();
    let seg = segments(&q_d, MIN_STEP);
    let bounds = seg.boundaries();
    let next_boundary = |i: usize| bounds.iter().copied().find(|&b| b > i).unwrap_or(s.len());
    let mut steps = Vec::new();
    for &start in &seg.steps {
        let end = next_boundary(start);
        let mut joints = Vec::new();
        for j in 0..n {
            let q: Vec<f64> = s[start..end].iter().map(|x| x.q[j]).collect();
            let to = s[start].q_d[j];
            let from = if start == 0 { to } else { s[start - 1].q_d[j] };
            let mm = joint_step_metrics(&t[start..end], &q, from, to, MIN_STEP);
            joints.push(json!({
                "name": trace.joints[j],
                "reached_setpoint": mm.reached_setpoint,
                "settling_time_s": opt(mm.settling_time_s),
                "overshoot": opt(mm.overshoot),
                "rise_time_s": opt(mm.rise_time_s),
                "steady_state_error_rad": opt(mm.steady_state_error_rad),
                "peak_deviation_rad": opt(mm.peak_deviation_rad),
            }));
        }
        steps.push(json!({ "t_start_s": t[start], "joints": joints }));
    }
    let mut ramps = Vec::new();
    for &(start, end) in &seg.ramps {
        let joints: Vec<Value> = (0..n)
            .map(|j| {
                let q: Vec<f64> = s[start..end].iter().map(|x| x.q[j]).collect();
                let qd: Vec<f64> = s[start..end].iter().map(|x| x.q_d[j]).collect();
                let r = ramp_metrics(&t[start..end], &q, &qd);
                json!({
                    "name": trace.joints[j],
                    "rms_error_rad": r.rms_error_rad,
                    "peak_error_rad": r.peak_error_rad,
                    "lag_s": opt(r.lag_s),
                })
            })
            .collect();
        ramps.push(json!({
            "t_start_s": t[start],
            "t_end_s": t[end - 1],
            "joints": joints,
        }));
    }
    let (mut f_lo, mut f_hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for x in s {
        for &f in &x.f[..m] {
            f_lo = f_lo.min(f);
            f_hi = f_hi.max(f);
        }
    }
    // Off-axis joints: those whose reference never changes from zero.
    let reference = |x: &crate::run::Sample, j: usize| match trace.mode {
        Mode::Torque => x.tau_ref[j],
        Mode::Stiffness => x.q_d[j],
    };
    let off_axis: Vec<usize> = (0..n)
        .filter(|&j| s.iter().all(|x| reference(x, j) == 0.0))
        .collect();
    let offaxis_peak = if off_axis.is_empty() {
        None
    } else {
        Some(
            s.iter()
                .flat_map(|x| off_axis.iter().map(move |&j| x.tau[j].abs()))
                .fold(0.0, f64::max),
        )
    };
    let alpha: Vec<f64> = s.iter().map(|x| x.alpha).collect();
    let refs: Vec<Vec<f64>> = s
        .iter()
        .map(|x| match trace.mode {
            Mode::Torque => x.tau_ref[..n].to_vec(),
            Mode::Stiffness => x.tau_d[..n].to_vec(),
        })
        .collect();
    let onset = scaling_onset(&t, &alpha, &refs).map_or(
        Value::Null,
        |(time_s, torque)| json!({ "time_s": time_s, "reference_torque_nm": torque }),
    );
    let taut = tension_figures(&t, s.iter().map(|x| &x.f[..m]), trace.f_min, trace.f_max);
    json!({
        "name": trace.name,
        "steps": steps,
        "ramps": ramps,
        "tension_min_n": if f_lo.is_finite() { json!(f_lo) } else { Value::Null },
        "tension_max_n": if f_hi.is_finite() { json!(f_hi) } else { Value::Null },
        "f_min_n": trace.f_min,
        "f_max_n": trace.f_max,
        "tension_gauge": trace.tension_gauge.name(),
        "position_integrator": trace.position_integrator.map(|p| json!({
            "rate_per_s": p.rate,
            "limit_rad": p.limit,
        })),
        "tension_in_bounds_fraction": opt(taut.in_bounds_fraction),
        "slack_ticks": taut.slack_ticks,
        "offaxis_torque_peak_nm": opt(offaxis_peak),
        "scaling_onset": onset,
        "fault_ticks": s.iter().filter(|x| x.fault).count(),
    })
}

/// The summary of a whole scenario: `{"scenario": …, "runs": [{"controller", "label",
/// "conduit_friction", "tension_gauge", "taut_guard", "fingers": [...]}]}`; each finger's
/// `position_integrator` is `null` (off) or `{"rate_per_s", "limit_rad"}`.
pub fn summary(scenario: &str, runs: &[RunTrace]) -> Value {
    summary_in(scenario, runs, OutputUnits::Si)
}

/// [`summary`] in `units`: forces and torques converted, their keys renamed (`_n` → `_lbf`,
/// `_nm` → `_inlbf`), `units` saying which.
pub fn summary_in(scenario: &str, runs: &[RunTrace], units: OutputUnits) -> Value {
    let runs: Vec<Value> = runs
        .iter()
        .map(|r| {
            json!({
                "controller": r.controller,
                "label": r.label,
                "conduit_friction": r.conduit_friction,
                "tension_gauge": r.tension_gauge.map(|g| g.name()),
                "taut_guard": r.taut_guard,
                "fingers": r.fingers.iter().map(finger_summary).collect::<Vec<_>>(),
            })
        })
        .collect();
    convert_keys(
        json!({ "scenario": scenario, "units": units.describe(), "runs": runs }),
        units,
    )
}

/// The time series of one finger as CSV: t, then per joint q, q_d, tau, tau_d, then per
/// tendon f, f_d, x, x_d, then alpha (SI units; header names carry the joint/tendon names).
pub fn csv(trace: &FingerTrace) -> String {
    csv_in(trace, OutputUnits::Si)
}

/// [`csv`] in `units` (the header names carry the units: `_nm`/`_inlbf`, `_n`/`_lbf`,
/// `_m`/`_in`).
pub fn csv_in(trace: &FingerTrace, units: OutputUnits) -> String {
    let (fk, fu) = units.force();
    let (tk, tu) = units.torque();
    let (lk, lu) = units.length();
    let (fu, tu) = (fu.to_lowercase(), tu.replace('·', "").to_lowercase());
    let mut out = String::from("t_s");
    for j in &trace.joints {
        let _ = write!(out, ",q_{j}_rad,q_d_{j}_rad,tau_{j}_{tu},tau_d_{j}_{tu}");
    }
    for k in &trace.tendons {
        let _ = write!(out, ",f_{k}_{fu},f_d_{k}_{fu},x_{k}_{lu},x_d_{k}_{lu}");
    }
    out.push_str(",alpha\n");
    let (n, m) = (trace.joints.len(), trace.tendons.len());
    for s in &trace.samples {
        let _ = write!(out, "{}", s.t);
        for j in 0..n {
            let _ = write!(
                out,
                ",{},{},{},{}",
                s.q[j],
                s.q_d[j],
                s.tau[j] * tk,
                s.tau_d[j] * tk
            );
        }
        for k in 0..m {
            let _ = write!(
                out,
                ",{},{},{},{}",
                s.f[k] * fk,
                s.f_d[k] * fk,
                s.x[k] * lk,
                s.x_d[k] * lk
            );
        }
        let _ = writeln!(out, ",{}", s.alpha);
    }
    out
}

/// A file-name-safe form of a label.
pub fn slug(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '-'
            }
        })
        .collect()
}

/// Registers the embedded DejaVu Sans as plotters' "sans-serif" (once per process), so that
/// every PNG sinew draws has its text without a system font.
pub fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
    });
}

type PlotResult = Result<(), String>;

/// One plotted line: label, points (t, value), dashed.
/// How a line is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Pen {
    /// Solid, in the next colour of the palette.
    Solid,
    /// Dashed, in the colour of the `i`-th solid line of the panel (a setpoint beside its
    /// signal).
    Dashed(usize),
    /// A reference line (bounds, a shared setpoint): dark, dashed, drawn over the data.
    Reference,
}

type Line = (String, Vec<(f64, f64)>, Pen);

fn range_of(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if !lo.is_finite() || !hi.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = ((hi - lo) * 0.08).max(1e-6);
    (lo - pad, hi + pad)
}

/// Line colours, in order; ten, so that a panel of up to ten lines (a scenario's runs, a
/// finger's n + 1 ≤ 9 tendons) never repeats one.
const COLORS: [RGBColor; 10] = [
    RGBColor(0, 90, 181),
    RGBColor(220, 50, 32),
    RGBColor(0, 150, 80),
    RGBColor(150, 80, 200),
    RGBColor(230, 140, 0),
    RGBColor(90, 90, 90),
    RGBColor(0, 175, 205),
    RGBColor(205, 0, 125),
    RGBColor(140, 95, 40),
    RGBColor(120, 165, 0),
];

/// One panel of lines `(label, points, pen)` with a title and axis labels; `y_range` fixes
/// the vertical range (else it fits the data).
fn panel(
    area: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    title: &str,
    y_label: &str,
    t_max: f64,
    lines: &[Line],
    y_range: Option<(f64, f64)>,
) -> PlotResult {
    let (lo, hi) = y_range
        .unwrap_or_else(|| range_of(lines.iter().flat_map(|(_, p, _)| p.iter().map(|x| x.1))));
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 18))
        .margin(8)
        .x_label_area_size(32)
        .y_label_area_size(64)
        .build_cartesian_2d(0.0..t_max, lo..hi)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .y_desc(y_label)
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(|e| e.to_string())?;
    // Data first, reference lines last so that they stay visible over the data.
    let order = lines
        .iter()
        .filter(|l| l.2 != Pen::Reference)
        .chain(lines.iter().filter(|l| l.2 == Pen::Reference));
    let mut solid = 0;
    for (label, points, pen) in order {
        let (color, width, dashed) = match *pen {
            Pen::Solid => {
                solid += 1;
                (COLORS[(solid - 1) % COLORS.len()], 2, false)
            }
            Pen::Dashed(i) => (COLORS[i % COLORS.len()], 2, true),
            Pen::Reference => (RGBColor(30, 30, 30), 2, true),
        };
        let style = ShapeStyle {
            color: color.to_rgba(),
            filled: false,
            stroke_width: width,
        };
        let series = if dashed {
            // Dashed by thinning: draw every other short segment (a two-point line is
            // resampled first so that it has segments to thin).
            let dense: Vec<(f64, f64)> = if points.len() == 2 {
                let ((t0, y0), (t1, y1)) = (points[0], points[1]);
                (0..=400)
                    .map(|i| {
                        let a = f64::from(i) / 400.0;
                        (t0 + a * (t1 - t0), y0 + a * (y1 - y0))
                    })
                    .collect()
            } else {
                points.clone()
            };
            let segments: Vec<Vec<(f64, f64)>> = dense
                .chunks(8)
                .enumerate()
                .filter(|(k, _)| k % 2 == 0)
                .map(|(_, c)| c.to_vec())
                .collect();
            chart
                .draw_series(
                    segments
                        .into_iter()
                        .map(move |seg| PathElement::new(seg, style)),
                )
                .map_err(|e| e.to_string())?
        } else {
            chart
                .draw_series(LineSeries::new(points.iter().copied(), style))
                .map_err(|e| e.to_string())?
        };
        series
            .label(label.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 12))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(|e| e.to_string())?;
    Ok(())
}

/// Plots one finger of one run: joint angles with setpoints, tensions with the bounds, joint
/// torques, and α.
pub fn plot_finger(path: &Path, title: &str, trace: &FingerTrace) -> PlotResult {
    plot_finger_in(path, title, trace, OutputUnits::Si)
}

/// [`plot_finger`] with tensions and torques in `units` (angles in degrees either way).
pub fn plot_finger_in(
    path: &Path,
    title: &str,
    trace: &FingerTrace,
    units: OutputUnits,
) -> PlotResult {
    let (fk, fu) = units.force();
    let (tk, tu) = units.torque();
    register_font();
    let s = &trace.samples;
    let t_max = s.last().map_or(1.0, |x| x.t).max(1e-3);
    let (n, m) = (trace.joints.len(), trace.tendons.len());
    let root = BitMapBackend::new(path, (1100, 1200)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let root = root
        .titled(title, ("sans-serif", 22))
        .map_err(|e| e.to_string())?;
    let areas = root.split_evenly((4, 1));
    let deg = 180.0 / std::f64::consts::PI;
    let mut angle_lines = Vec::new();
    for j in 0..n {
        angle_lines.push((
            format!("q {}", trace.joints[j]),
            s.iter().map(|x| (x.t, x.q[j] * deg)).collect(),
            Pen::Solid,
        ));
    }
    if trace.mode == Mode::Stiffness {
        for j in 0..n {
            angle_lines.push((
                format!("q_d {}", trace.joints[j]),
                s.iter().map(|x| (x.t, x.q_d[j] * deg)).collect(),
                Pen::Dashed(j),
            ));
        }
    }
    panel(&areas[0], "joint angles", "deg", t_max, &angle_lines, None)?;
    let mut tension_lines: Vec<Line> = (0..m)
        .map(|k| {
            (
                format!("f {}", trace.tendons[k]),
                s.iter().map(|x| (x.t, x.f[k] * fk)).collect(),
                Pen::Solid,
            )
        })
        .collect();
    tension_lines.push((
        "f_min".into(),
        vec![(0.0, trace.f_min * fk), (t_max, trace.f_min * fk)],
        Pen::Reference,
    ));
    tension_lines.push((
        "f_max".into(),
        vec![(0.0, trace.f_max * fk), (t_max, trace.f_max * fk)],
        Pen::Reference,
    ));
    let tension_title = match trace.tension_gauge {
        sinew_sim::TensionGauge::Actuator => "tensions (sensed between drive and conduit)",
        sinew_sim::TensionGauge::Finger => "tensions (sensed between conduit and finger)",
    };
    panel(&areas[1], tension_title, fu, t_max, &tension_lines, None)?;
    let mut torque_lines: Vec<Line> = (0..n)
        .map(|j| {
            (
                format!("τ {}", trace.joints[j]),
                s.iter().map(|x| (x.t, x.tau[j] * tk)).collect(),
                Pen::Solid,
            )
        })
        .collect();
    if trace.mode == Mode::Torque {
        for j in 0..n {
            if s.iter().any(|x| x.tau_ref[j] != 0.0) {
                torque_lines.push((
                    format!("τ_ref {}", trace.joints[j]),
                    s.iter().map(|x| (x.t, x.tau_ref[j] * tk)).collect(),
                    Pen::Dashed(j),
                ));
            }
        }
    }
    panel(
        &areas[2],
        "joint torques from sensed tensions (eq. 1)",
        tu,
        t_max,
        &torque_lines,
        None,
    )?;
    panel(
        &areas[3],
        "torque scale α of the distribution",
        "α",
        t_max,
        &[(
            "α".into(),
            s.iter().map(|x| (x.t, x.alpha)).collect(),
            Pen::Solid,
        )],
        // α ∈ (0, 1]: a fixed range, so that a constant α = 1 is a line, not eleven "1.0"s.
        Some((0.0, 1.05)),
    )?;
    root.present().map_err(|e| e.to_string())?;
    Ok(())
}

/// Time the comparison plot shows before each step, s.
pub const WINDOW_BEFORE_S: f64 = 0.05;
/// Shortest time the comparison plot shows after a step, s (unless the segment is shorter).
pub const WINDOW_MIN_S: f64 = 0.3;
/// The comparison plot shows this many times the step's typical settling time after it.
pub const WINDOW_SETTLING_FACTOR: f64 = 3.0;
/// With more steps than this, the comparison plot shows the whole run instead of one column
/// per step.
pub const MAX_STEP_WINDOWS: usize = 8;

/// The time window of one column of the comparison plot: one setpoint step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepWindow {
    /// When the setpoint stepped, s.
    pub t_step: f64,
    /// Start of the window: [`WINDOW_BEFORE_S`] before the step (not before the first
    /// sample), s.
    pub start: f64,
    /// End of the window, s: [`WINDOW_SETTLING_FACTOR`] × `settling_s` after the step, at
    /// least [`WINDOW_MIN_S`], and never past the end of the step's segment (the next step,
    /// ramp or the end of the run); the whole segment if `settling_s` is `None`.
    pub end: f64,
    /// The settling time the window was sized from, s: the median over the runs of each
    /// run's slowest joint (the upper median; a run that never settles counts as slowest).
    /// `None` if that run did not settle within the segment.
    pub settling_s: Option<f64>,
}

/// The reference of finger trace samples: q_d in stiffness mode, τ_ref in torque mode.
fn reference_of(mode: Mode, x: &crate::run::Sample, n: usize) -> Vec<f64> {
    match mode {
        Mode::Stiffness => x.q_d[..n].to_vec(),
        Mode::Torque => x.tau_ref[..n].to_vec(),
    }
}

/// The time a run's finger took to settle after the step at sample `start` (segment
/// `start..end`): the slowest of its joints. A joint in `changed` settles as
/// [`joint_step_metrics`] says; in stiffness mode another joint settles once it stays within
/// [`SETTLING_BAND`] of the largest step of the value it
/// settles to (its coupled transient has died out). `None` if a joint never settled.
fn run_settling(f: &FingerTrace, start: usize, end: usize, changed: &[usize]) -> Option<f64> {
    let s = &f.samples;
    let end = end.min(s.len());
    if start >= end || start == 0 {
        return None;
    }
    let t: Vec<f64> = s[start..end].iter().map(|x| x.t).collect();
    let tail_start = t.len() - (t.len() / 10).max(1);
    let settled_of =
        |q: &[f64]| q[tail_start..].iter().sum::<f64>() / (q.len() - tail_start) as f64;
    let largest_step = changed
        .iter()
        .map(|&j| (s[start].q_d[j] - s[start - 1].q_d[j]).abs())
        .fold(0.0, f64::max);
    let mut slowest = 0.0_f64;
    for j in 0..f.joints.len() {
        let q: Vec<f64> = s[start..end].iter().map(|x| x.q[j]).collect();
        let settling = match (f.mode, changed.contains(&j)) {
            (Mode::Stiffness, true) => {
                let (from, to) = (s[start - 1].q_d[j], s[start].q_d[j]);
                joint_step_metrics(&t, &q, from, to, MIN_STEP).settling_time_s
            }
            (Mode::Stiffness, false) => {
                let (settled, band) = (settled_of(&q), SETTLING_BAND * largest_step);
                match q.iter().rposition(|x| (x - settled).abs() > band) {
                    None => Some(0.0),
                    Some(i) if i + 1 < tail_start => Some(t[i + 1] - t[0]),
                    Some(_) => None,
                }
            }
            // A torque step has no angle to settle at: the travel to where the joint ends up
            // (none against a stop: settled at once).
            (Mode::Torque, true) => {
                let to = settled_of(&q);
                if (to - q[0]).abs() < 1e-4 {
                    Some(0.0)
                } else {
                    joint_step_metrics(&t, &q, q[0], to, MIN_STEP).settling_time_s
                }
            }
            (Mode::Torque, false) => Some(0.0),
        };
        slowest = slowest.max(settling?);
    }
    Some(slowest)
}

/// The step windows of finger `finger` for [`plot_comparison`]: one per setpoint step after
/// the start of the run (found by [`segments`] in the first run's q_d, or τ_ref in torque
/// mode), each sized from how the runs settled (see [`StepWindow`]). Empty if the setpoints
/// never step (ramps and triangles only, or constant), or there are no runs.
pub fn step_windows(runs: &[RunTrace], finger: usize) -> Vec<StepWindow> {
    let Some(first) = runs.first().and_then(|r| r.fingers.get(finger)) else {
        return Vec::new();
    };
    let s = &first.samples;
    let n = first.joints.len();
    let refs: Vec<Vec<f64>> = s.iter().map(|x| reference_of(first.mode, x, n)).collect();
    let seg = segments(&refs, MIN_STEP);
    let bounds = seg.boundaries();
    let mut windows = Vec::new();
    for &start in seg.steps.iter().filter(|&&i| i > 0) {
        let end = bounds
            .iter()
            .copied()
            .find(|&b| b > start)
            .unwrap_or(s.len());
        let t_step = s[start].t;
        let t_seg_end = s[end.min(s.len()) - 1].t.max(t_step);
        let changed: Vec<usize> = (0..n)
            .filter(|&j| (refs[start][j] - refs[start - 1][j]).abs() > MIN_STEP)
            .collect();
        let mut settling: Vec<f64> = runs
            .iter()
            .filter_map(|r| r.fingers.get(finger))
            .map(|f| run_settling(f, start, end, &changed).unwrap_or(f64::INFINITY))
            .collect();
        settling.sort_by(f64::total_cmp);
        let median = settling
            .get(settling.len() / 2)
            .copied()
            .filter(|x| x.is_finite());
        let span = t_seg_end - t_step;
        let after = median.map_or(span, |m| {
            (WINDOW_SETTLING_FACTOR * m).max(WINDOW_MIN_S).min(span)
        });
        let start_t = (t_step - WINDOW_BEFORE_S).max(s[0].t);
        windows.push(StepWindow {
            t_step,
            start: start_t,
            end: (t_step + after).max(start_t + 1e-3),
            settling_s: median,
        });
    }
    windows
}

/// How the comparison plot draws a run: a colour per controller law, a line pattern per
/// variant (what the label adds to the controller's name: `no_friction`, `drive_gauges`, …).
#[derive(Debug, Clone, PartialEq)]
struct RunStyle {
    color: RGBColor,
    /// On/off lengths in pixels; empty: solid.
    dash: &'static [f64],
}

/// Line patterns of the variants, in order (on, off, … in pixels).
const DASHES: [&[f64]; 5] = [
    &[],
    &[10.0, 5.0],
    &[2.5, 3.5],
    &[12.0, 4.0, 2.5, 4.0],
    &[20.0, 6.0],
];

/// The variant named by a run's label: the label without its controller's name, "as
/// shipped" if that leaves nothing.
fn variant_of(run: &RunTrace) -> String {
    match run.label.strip_prefix(run.controller) {
        Some(rest) => {
            let rest = rest.trim_start_matches(['_', '-', ' ']);
            if rest.is_empty() {
                "as shipped".to_string()
            } else {
                rest.to_string()
            }
        }
        None => run.label.clone(),
    }
}

/// A legend entry: text, colour, pattern.
type Key = (String, RGBColor, &'static [f64]);

/// The style of every run and the legend's rows (heading, entries; with a key for the
/// setpoint if `setpoint`). Colour by controller and pattern by variant when that tells every
/// run apart; else a colour per run.
fn run_styles(runs: &[RunTrace], setpoint: bool) -> (Vec<RunStyle>, Vec<(String, Vec<Key>)>) {
    let mut laws: Vec<&str> = Vec::new();
    let mut variants: Vec<String> = Vec::new();
    let mut pairs = Vec::new();
    for r in runs {
        if !laws.contains(&r.controller) {
            laws.push(r.controller);
        }
        let v = variant_of(r);
        if !variants.contains(&v) {
            variants.push(v.clone());
        }
        let li = laws.iter().position(|&l| l == r.controller).unwrap_or(0);
        let vi = variants.iter().position(|x| *x == v).unwrap_or(0);
        pairs.push((li, vi));
    }
    let mut seen = pairs.clone();
    seen.sort_unstable();
    seen.dedup();
    let grouped = seen.len() == pairs.len()
        && laws.len() <= COLORS.len()
        && variants.len() <= DASHES.len()
        && runs.len() > 1;
    if grouped {
        let styles = pairs
            .iter()
            .map(|&(l, v)| RunStyle {
                color: COLORS[l],
                dash: DASHES[v],
            })
            .collect();
        let mut law_row: Vec<Key> = laws
            .iter()
            .enumerate()
            .map(|(i, l)| (l.to_string(), COLORS[i], DASHES[0]))
            .collect();
        let setpoint = setpoint.then(|| ("q_d (setpoint)".to_string(), SETPOINT_COLOR, DASHES[0]));
        if variants.len() > 1 {
            let mut line_row: Vec<Key> = variants
                .iter()
                .enumerate()
                .map(|(i, v)| (v.clone(), RGBColor(60, 60, 60), DASHES[i]))
                .collect();
            line_row.extend(setpoint);
            let rows = vec![
                ("colour: controller".to_string(), law_row),
                ("line: variant".to_string(), line_row),
            ];
            (styles, rows)
        } else {
            law_row.extend(setpoint);
            (styles, vec![("colour: controller".to_string(), law_row)])
        }
    } else {
        let styles: Vec<RunStyle> = (0..runs.len())
            .map(|i| RunStyle {
                color: COLORS[i % COLORS.len()],
                dash: DASHES[(i / COLORS.len()) % DASHES.len()],
            })
            .collect();
        let mut keys: Vec<Key> = runs
            .iter()
            .zip(&styles)
            .map(|(r, s)| (r.label.clone(), s.color, s.dash))
            .collect();
        if setpoint {
            keys.push(("q_d (setpoint)".into(), SETPOINT_COLOR, DASHES[0]));
        }
        (styles, vec![(String::new(), keys)])
    }
}

/// The setpoint's colour in the comparison plot (drawn wide, under the runs).
const SETPOINT_COLOR: RGBColor = RGBColor(175, 175, 175);

/// `points` (data coordinates, `pixels` their backend coordinates) cut into the visible
/// pieces of the on/off pattern `dash` (pixels); one piece if `dash` is empty.
fn dashed(points: &[(f64, f64)], pixels: &[(f64, f64)], dash: &[f64]) -> Vec<Vec<(f64, f64)>> {
    if dash.is_empty() || points.len() < 2 {
        return vec![points.to_vec()];
    }
    let mut pieces = Vec::new();
    let mut current = vec![points[0]];
    let (mut k, mut rem) = (0usize, dash[0]);
    for i in 1..points.len().min(pixels.len()) {
        let (d0, d1) = (points[i - 1], points[i]);
        let (p0, p1) = (pixels[i - 1], pixels[i]);
        let len = (p1.0 - p0.0).hypot(p1.1 - p0.1);
        let mut pos = 0.0;
        while len - pos > rem {
            pos += rem;
            let a = pos / len;
            let cut = (d0.0 + a * (d1.0 - d0.0), d0.1 + a * (d1.1 - d0.1));
            if k % 2 == 0 {
                current.push(cut);
                pieces.push(std::mem::take(&mut current));
            } else {
                current = vec![cut];
            }
            k = (k + 1) % dash.len();
            rem = dash[k].max(0.5);
        }
        rem -= len - pos;
        if k % 2 == 0 {
            current.push(d1);
        }
    }
    if k % 2 == 0 && current.len() > 1 {
        pieces.push(current);
    }
    pieces
}

/// One panel of the comparison plot: `lines` (points, style) over x ∈ `x_range`, with the
/// setpoint `reference` drawn under them; no legend (the figure has its own strip).
fn comparison_panel(
    area: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    title: &str,
    x_desc: &str,
    x_range: (f64, f64),
    lines: &[(Vec<(f64, f64)>, RunStyle)],
    reference: Option<&[(f64, f64)]>,
) -> PlotResult {
    let values = lines
        .iter()
        .flat_map(|(p, _)| p.iter().map(|x| x.1))
        .chain(reference.into_iter().flatten().map(|x| x.1));
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        if v.is_finite() {
            (lo.min(v), hi.max(v))
        } else {
            (lo, hi)
        }
    });
    let (lo, hi) = if lo.is_finite() && hi.is_finite() {
        // At least ±0.5 deg, so that a joint that stays put is a line, not a blur of labels.
        let pad = ((hi - lo) * 0.08).max(0.5);
        (lo - pad, hi + pad)
    } else {
        (-1.0, 1.0)
    };
    let span = x_range.1 - x_range.0;
    let decimals = match span {
        s if s >= 50.0 => 0,
        s if s >= 5.0 => 1,
        s if s >= 0.5 => 2,
        _ => 3,
    };
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 16))
        .margin(8)
        .x_label_area_size(34)
        .y_label_area_size(52)
        .build_cartesian_2d(x_range.0..x_range.1, lo..hi)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc("deg")
        .x_label_formatter(&|x| format!("{:.*}", decimals, x))
        .x_labels(8)
        .y_labels(7)
        .label_style(("sans-serif", 13))
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(|e| e.to_string())?;
    if let Some(r) = reference {
        let style = ShapeStyle {
            color: SETPOINT_COLOR.to_rgba(),
            filled: false,
            stroke_width: 5,
        };
        chart
            .draw_series(std::iter::once(PathElement::new(r.to_vec(), style)))
            .map_err(|e| e.to_string())?;
    }
    for (points, run) in lines {
        let style = ShapeStyle {
            color: run.color.to_rgba(),
            filled: false,
            stroke_width: 2,
        };
        let pixels: Vec<(f64, f64)> = points
            .iter()
            .map(|p| {
                let (x, y) = chart.backend_coord(p);
                (f64::from(x), f64::from(y))
            })
            .collect();
        chart
            .draw_series(
                dashed(points, &pixels, run.dash)
                    .into_iter()
                    .map(move |piece| PathElement::new(piece, style)),
            )
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// One line of the legend: items `(x, text, key)` (a heading has no key).
type LegendLine = Vec<(i32, String, Option<(RGBColor, &'static [f64])>)>;

/// Lays out the legend rows `(heading, keys)` in `width` pixels, wrapping long rows.
fn legend_lines(rows: &[(String, Vec<Key>)], width: i32) -> Vec<LegendLine> {
    let font = ("sans-serif", 14).into_font();
    let text_w = |s: &str| {
        font.box_size(s)
            .map_or(8 * s.chars().count() as i32, |(w, _)| w as i32)
    };
    let mut lines = Vec::new();
    for (heading, keys) in rows {
        let mut line: LegendLine = Vec::new();
        let mut x = 20;
        if !heading.is_empty() {
            line.push((x, heading.clone(), None));
            x += text_w(heading).max(150) + 16;
        }
        for (text, color, dash) in keys {
            let w = 40 + text_w(text) + 26;
            if x + w > width && !line.is_empty() {
                lines.push(std::mem::take(&mut line));
                x = 186;
            }
            line.push((x, text.clone(), Some((*color, *dash))));
            x += w;
        }
        lines.push(line);
    }
    lines
}

/// Draws the legend `lines` in `area`, one 24-pixel line each.
fn draw_legend(
    area: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    lines: &[LegendLine],
) -> PlotResult {
    for (row, line) in lines.iter().enumerate() {
        let y = 12 + 24 * row as i32;
        for (x, text, key) in line {
            let mut tx = *x;
            if let Some((color, dash)) = key {
                let (width, points) = if *color == SETPOINT_COLOR {
                    (5, vec![(*x as f64, y as f64), (*x as f64 + 34.0, y as f64)])
                } else {
                    (
                        2,
                        (0..=34).map(|i| (*x as f64 + i as f64, y as f64)).collect(),
                    )
                };
                let style = ShapeStyle {
                    color: color.to_rgba(),
                    filled: false,
                    stroke_width: width,
                };
                for piece in dashed(&points, &points, dash) {
                    let piece: Vec<(i32, i32)> = piece
                        .iter()
                        .map(|p| (p.0.round() as i32, p.1.round() as i32))
                        .collect();
                    area.draw(&PathElement::new(piece, style))
                        .map_err(|e| e.to_string())?;
                }
                tx += 40;
            }
            let style = ("sans-serif", 14).into_font().color(&BLACK).pos(
                plotters::style::text_anchor::Pos::new(
                    plotters::style::text_anchor::HPos::Left,
                    plotters::style::text_anchor::VPos::Center,
                ),
            );
            area.draw(&Text::new(text.clone(), (tx, y), style))
                .map_err(|e| e.to_string())?;
        }
    }
    Ok(())
}

/// Overlays the joint angles of every run: the Fig. 3 comparison. One row per joint; when
/// the setpoints step, one column per step ([`step_windows`]: from shortly before the step
/// until the runs have settled, x in ms after the step), else one column over the whole run.
/// A run's colour is its controller law and its line pattern its variant (the rest of its
/// label), explained in a legend strip above the panels; the setpoint is the wide grey line.
pub fn plot_comparison(path: &Path, title: &str, runs: &[RunTrace], finger: usize) -> PlotResult {
    register_font();
    let Some(first) = runs.first().and_then(|r| r.fingers.get(finger)) else {
        return Ok(());
    };
    let n = first.joints.len();
    let t0 = first.samples.first().map_or(0.0, |x| x.t);
    let t_max = first.samples.last().map_or(1.0, |x| x.t).max(t0 + 1e-3);
    let windows = step_windows(runs, finger);
    let windowed = !windows.is_empty() && windows.len() <= MAX_STEP_WINDOWS;
    let cols = if windowed { windows.len() } else { 1 };
    let width = (80 + 520 * cols as u32).max(1100);
    let row_h = if windowed { 270 } else { 300 };
    let (styles, mut rows) = run_styles(runs, first.mode == Mode::Stiffness);
    if windowed {
        rows.push((
            format!(
                "columns: from {:.0} ms before each step to {}× the median run's settling time (at least {} s); slower runs leave them still moving",
                WINDOW_BEFORE_S * 1000.0,
                WINDOW_SETTLING_FACTOR,
                WINDOW_MIN_S
            ),
            Vec::new(),
        ));
    }
    // Lay the legend out first, to know the height of its strip.
    let legend = legend_lines(&rows, width as i32 - 20);
    let strip = 24 * legend.len() as u32 + 8;
    let height = 40 + strip + row_h * n.max(1) as u32;
    let root = BitMapBackend::new(path, (width, height)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let root = root
        .titled(title, ("sans-serif", 22))
        .map_err(|e| e.to_string())?;
    let (legend_area, plots) = root.split_vertically(strip);
    draw_legend(&legend_area, &legend)?;
    let areas = plots.split_evenly((n.max(1), cols));
    let deg = 180.0 / std::f64::consts::PI;
    let traces: Vec<(&FingerTrace, RunStyle)> = runs
        .iter()
        .zip(styles)
        .filter_map(|(r, s)| r.fingers.get(finger).map(|f| (f, s)))
        .collect();
    for j in 0..n {
        for c in 0..cols {
            let (from, to, origin, scale) = if windowed {
                let w = windows[c];
                (w.start, w.end, w.t_step, 1000.0)
            } else {
                (t0, t_max, 0.0, 1.0)
            };
            let x = |t: f64| (t - origin) * scale;
            let inside = |t: f64| t >= from && t <= to;
            let lines: Vec<(Vec<(f64, f64)>, RunStyle)> = traces
                .iter()
                .map(|(f, s)| {
                    let points = f
                        .samples
                        .iter()
                        .filter(|p| inside(p.t))
                        .map(|p| (x(p.t), p.q.get(j).copied().unwrap_or(f64::NAN) * deg))
                        .filter(|p| p.1.is_finite())
                        .collect();
                    (points, s.clone())
                })
                .collect();
            let reference: Option<Vec<(f64, f64)>> = (first.mode == Mode::Stiffness).then(|| {
                first
                    .samples
                    .iter()
                    .filter(|p| inside(p.t))
                    .map(|p| (x(p.t), p.q_d[j] * deg))
                    .collect()
            });
            let (panel_title, x_desc) = if windowed {
                (
                    format!("{} — step at {:.2} s", first.joints[j], windows[c].t_step),
                    "ms after the step",
                )
            } else {
                (format!("{} (deg)", first.joints[j]), "t (s)")
            };
            comparison_panel(
                &areas[j * cols + c],
                &panel_title,
                x_desc,
                (x(from), x(to)),
                &lines,
                reference.as_deref(),
            )?;
        }
    }
    root.present().map_err(|e| e.to_string())?;
    Ok(())
}

/// Writes the CSV files and plots of every run into `dir`; returns the files written.
pub fn write_outputs(
    dir: &Path,
    scenario: &str,
    runs: &[RunTrace],
) -> Result<Vec<PathBuf>, String> {
    write_outputs_in(dir, scenario, runs, OutputUnits::Si)
}

/// [`write_outputs`] in `units` (summary, CSV and plots alike).
pub fn write_outputs_in(
    dir: &Path,
    scenario: &str,
    runs: &[RunTrace],
    units: OutputUnits,
) -> Result<Vec<PathBuf>, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut written = Vec::new();
    let base = slug(scenario);
    for run in runs {
        for trace in &run.fingers {
            let stem = format!("{base}-{}-{}", slug(&run.label), slug(&trace.name));
            let csv_path = dir.join(format!("{stem}.csv"));
            std::fs::write(&csv_path, csv_in(trace, units))
                .map_err(|e| format!("{}: {e}", csv_path.display()))?;
            written.push(csv_path);
            let png = dir.join(format!("{stem}.png"));
            plot_finger_in(
                &png,
                &format!("{scenario}: {} — finger {}", run.label, trace.name),
                trace,
                units,
            )
            .map_err(|e| format!("{}: {e}", png.display()))?;
            written.push(png);
        }
    }
    if runs.len() > 1 {
        let nf = runs[0].fingers.len();
        for f in 0..nf {
            let png = dir.join(format!(
                "{base}-compare-{}.png",
                slug(&runs[0].fingers[f].name)
            ));
            plot_comparison(
                &png,
                &format!(
                    "{scenario}: joint angles, all runs — finger {}",
                    runs[0].fingers[f].name
                ),
                runs,
                f,
            )
            .map_err(|e| format!("{}: {e}", png.display()))?;
            written.push(png);
        }
    }
    let summary_path = dir.join(format!("{base}-summary.json"));
    let text = serde_json::to_string_pretty(&summary_in(scenario, runs, units))
        .map_err(|e| e.to_string())?;
    std::fs::write(&summary_path, text).map_err(|e| format!("{}: {e}", summary_path.display()))?;
    written.push(summary_path);
    Ok(written)
}

/// Faulted control ticks: a warning per finger that had some, or an error if a finger
/// faulted on every tick (its controller only ever held the actuators: the run says
/// nothing). What `sinew simulate` and the Python `sinew.simulate` report.
///
/// # Errors
/// The message for the first finger that faulted on every tick.
pub fn fault_report(runs: &[RunTrace]) -> Result<Vec<String>, String> {
    let mut warnings = Vec::new();
    for r in runs {
        for f in &r.fingers {
            let faults = f.samples.iter().filter(|x| x.fault).count();
            let ticks = f.samples.len();
            if faults > 0 && faults == ticks {
                return Err(format!(
                    "run `{}`, finger `{}`: the controller faulted on every one of its {ticks} control ticks (implausible or non-finite sensor readings), so it only held the actuators; check the [plant] sensor settings",
                    r.label, f.name
                ));
            }
            if faults > 0 {
                warnings.push(format!(
                    "run `{}`, finger `{}`: the controller faulted on {faults} of {ticks} control ticks (it held the actuators there)",
                    r.label, f.name
                ));
            }
        }
    }
    Ok(warnings)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::Sample;

    /// A one-joint finger sampled at 1 kHz for `duration` s in stiffness mode: the setpoint is
    /// `q_d(t)` and the joint follows it with time constant `tau` (s); a negative `tau` makes
    /// it oscillate forever (0.2 rad at 5 Hz) instead of settling.
    fn trace(duration: f64, q_d: impl Fn(f64) -> f64, tau: f64) -> FingerTrace {
        let mut q = 0.0;
        let samples = (0..(duration * 1000.0) as usize)
            .map(|i| {
                let t = i as f64 * 1e-3;
                let mut s = Sample::zeroed(t);
                s.q_d[0] = q_d(t);
                if tau > 0.0 {
                    s.q[0] = q;
                    q += (s.q_d[0] - q) * (1e-3 / tau);
                } else {
                    s.q[0] = 0.2 * (std::f64::consts::TAU * 5.0 * t).sin();
                }
                s
            })
            .collect();
        FingerTrace {
            name: "f".into(),
            joints: vec!["j".into()],
            tendons: Vec::new(),
            mode: Mode::Stiffness,
            f_min: 1.0,
            f_max: 10.0,
            tension_gauge: sinew_sim::TensionGauge::Finger,
            position_integrator: None,
            samples,
        }
    }

    fn run(label: &str, controller: &'static str, finger: FingerTrace) -> RunTrace {
        RunTrace {
            controller,
            label: label.into(),
            conduit_friction: true,
            tension_gauge: None,
            taut_guard: true,
            fingers: vec![finger],
        }
    }

    /// Up at 0.5 s, back down at 2.5 s, over 4 s.
    fn two_steps(t: f64) -> f64 {
        if (0.5..2.5).contains(&t) { 1.0 } else { 0.0 }
    }

    #[test]
    fn one_window_per_step_sized_from_the_median_run() {
        // Settling times (2 %) τ ln 50: 0.078 s and 0.196 s; the upper median of two is the
        // slower one, so each window ends 3 × 0.196 s after its step.
        let runs = [
            run("a", "joint_space", trace(4.0, two_steps, 0.02)),
            run("b", "tendon_space", trace(4.0, two_steps, 0.05)),
        ];
        let w = step_windows(&runs, 0);
        assert_eq!(w.len(), 2, "{w:?}");
        for (w, t) in w.iter().zip([0.5, 2.5]) {
            assert!((w.t_step - t).abs() < 1e-9, "{w:?}");
            assert!((w.start - (t - WINDOW_BEFORE_S)).abs() < 1e-9);
            let settling = w.settling_s.unwrap();
            assert!((settling - 0.05 * 50f64.ln()).abs() < 0.01, "{w:?}");
            assert!((w.end - w.t_step - WINDOW_SETTLING_FACTOR * settling).abs() < 1e-9);
        }
        // A fast response still gets the shortest window.
        let fast = [run("a", "joint_space", trace(4.0, two_steps, 0.005))];
        let w = step_windows(&fast, 0);
        assert_eq!(w.len(), 2);
        assert!(
            (w[0].end - w[0].t_step - WINDOW_MIN_S).abs() < 1e-9,
            "{w:?}"
        );
    }

    #[test]
    fn a_run_that_never_settles_widens_the_window_to_the_segment() {
        // Two of three runs never settle: the median run has not settled, so each window runs
        // to the end of its segment (the next step, or the end of the run).
        let runs = [
            run("a", "joint_space", trace(4.0, two_steps, 0.02)),
            run("b", "joint_space_pi", trace(4.0, two_steps, -1.0)),
            run("c", "tendon_space", trace(4.0, two_steps, -1.0)),
        ];
        let w = step_windows(&runs, 0);
        assert_eq!(w.len(), 2);
        assert_eq!(w[0].settling_s, None);
        assert!((w[0].end - 2.5).abs() < 2e-3, "{w:?}");
        assert!((w[1].end - 3.999).abs() < 2e-3, "{w:?}");
    }

    #[test]
    fn no_steps_no_windows() {
        let ramp = |t: f64| 0.1 * t;
        let flat = |_: f64| 0.3;
        for f in [trace(1.0, ramp, 0.02), trace(1.0, flat, 0.02)] {
            assert!(step_windows(&[run("a", "joint_space", f)], 0).is_empty());
        }
        let empty = trace(0.0, two_steps, 0.02);
        assert!(empty.samples.is_empty());
        assert!(step_windows(&[run("a", "joint_space", empty)], 0).is_empty());
        assert!(step_windows(&[], 0).is_empty());
        let one = [run("a", "joint_space", trace(1.0, two_steps, 0.02))];
        assert!(step_windows(&one, 1).is_empty(), "no such finger");
        // A step on the last sample: a window of its own, never inverted.
        let last = [run(
            "a",
            "joint_space",
            trace(1.0, |t| f64::from(t > 0.9985), 0.02),
        )];
        let w = step_windows(&last, 0);
        assert_eq!(w.len(), 1);
        assert!(w[0].end > w[0].start);
    }

    #[test]
    fn styles_group_by_controller_and_variant_and_tell_runs_apart() {
        let f = || trace(0.1, two_steps, 0.02);
        let runs = [
            run("tendon_space", "tendon_space", f()),
            run("joint_space", "joint_space", f()),
            run("tendon_space_no_friction", "tendon_space", f()),
            run("joint_space_no_friction", "joint_space", f()),
        ];
        let (styles, rows) = run_styles(&runs, true);
        assert_eq!(styles[0].color, styles[2].color);
        assert_ne!(styles[0].color, styles[1].color);
        assert_eq!(styles[0].dash, styles[1].dash);
        assert_ne!(styles[0].dash, styles[2].dash);
        assert_eq!(rows.len(), 2, "a row of laws and one of variants");
        // Two runs of one law and variant cannot be told apart by group: a colour each.
        let same = [
            run("x", "joint_space", f()),
            run("joint_space_x", "joint_space", f()),
        ];
        let (styles, rows) = run_styles(&same, true);
        assert_ne!(styles[0], styles[1]);
        assert_eq!(rows[0].1.len(), 3, "both runs and the setpoint");
    }

    #[test]
    fn dashes_cut_a_line_into_pieces() {
        let line: Vec<(f64, f64)> = (0..=100).map(|i| (f64::from(i), 0.0)).collect();
        assert_eq!(dashed(&line, &line, &[]).len(), 1);
        let pieces = dashed(&line, &line, &[10.0, 5.0]);
        assert_eq!(pieces.len(), 7, "{pieces:?}");
        assert!((pieces[0].last().unwrap().0 - 10.0).abs() < 1e-9);
        assert!((pieces[1][0].0 - 15.0).abs() < 1e-9);
    }

    #[test]
    fn odd_runs_still_plot() {
        let dir = std::env::temp_dir().join(format!("sinew-compare-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let cases = [
            vec![run("a", "joint_space", trace(1.0, two_steps, 0.02))],
            vec![
                run("a", "joint_space", trace(4.0, two_steps, -1.0)),
                run("b", "joint_space", trace(4.0, |t| 0.1 * t, 0.02)),
            ],
            vec![run("a", "joint_space", trace(0.0, two_steps, 0.02))],
            Vec::new(),
        ];
        for (i, runs) in cases.iter().enumerate() {
            let p = dir.join(format!("c{i}.png"));
            plot_comparison(&p, "t", runs, 0).unwrap();
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
