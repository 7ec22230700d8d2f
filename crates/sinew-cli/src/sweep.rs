//! `sinew sweep`: the computational study of Sec. II-D — every torque combination of a
//! K^n grid spanning [LO, HI] on each joint, distributed by the paper's algorithm stopped
//! after the first scaled solution (`paper_first`), the paper's algorithm with its cap of one
//! iteration (`paper_capped`) and the exact method (`exact`); reports the extreme tensions,
//! how often a tension left [f_min, f_max] (beyond 1e-9 · f_max), how often the torques were
//! scaled, and the speed.
//!
//! The grid is walked in parallel with rayon: each task takes whole rows of K points along
//! the first joint, with a per-thread [`Distribution`] buffer filled by
//! [`TensionDistributor::distribute_into`], so the walk allocates nothing per point.

use std::io::Write as _;
use std::ops::Range;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context as _;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use serde_json::{Value, json};
use sinew_core::{Distribution, MAX_JOINTS, Method, TensionDistributor};

use crate::{Context, FingerArgs, Subcommand, Units, find_finger, load_hand, num, resolve_bounds};

/// Largest grid the sweep accepts (points).
pub const MAX_POINTS: u64 = 10_000_000_000;
/// Largest number of grid points per joint (K); the K values are kept in memory.
pub const MAX_POINTS_PER_JOINT: u32 = 1_000_000;

/// Default relative tolerance (× f_max) beyond which a tension counts as out of bounds.
pub const OUT_OF_BOUNDS_TOLERANCE: f64 = 1e-9;

/// The default out-of-bounds tolerance for `bounds`: 1e-9 · f_max, N.
pub fn default_tolerance(bounds: &sinew_core::TensionBounds) -> f64 {
    OUT_OF_BOUNDS_TOLERANCE * bounds.f_max()
}

/// Arguments of `sinew sweep`.
#[derive(Debug, clap::Args)]
pub struct SweepArgs {
    /// Hand, finger and bounds.
    #[command(flatten)]
    pub target: FingerArgs,
    /// Torque range LO,HI applied to every joint (N·m, or in·lbf with --units imperial).
    #[arg(
        long,
        value_delimiter = ',',
        allow_hyphen_values = true,
        required = true,
        num_args = 1
    )]
    pub torque_range: Vec<f64>,
    /// Grid points K per joint (2 ≤ K ≤ 10⁶, LO and HI included); the grid has K^n points.
    #[arg(long, allow_hyphen_values = true)]
    pub points: u32,
    /// Count a tension as out of bounds only beyond this margin (N, or lbf with --units
    /// imperial); default 1e-9 · f_max.
    #[arg(long, allow_hyphen_values = true)]
    pub tolerance: Option<f64>,
    /// Write every point that left the bounds to this CSV file: method, the joint torques
    /// and the tensions, in the units of --units.
    #[arg(long, value_name = "FILE")]
    pub out_of_bounds_csv: Option<PathBuf>,
}

/// A K^n grid of joint torques: the same K values (N·m) on every joint.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    values: Vec<f64>,
    joints: usize,
}

impl Grid {
    /// K evenly spaced torques from `lo` to `hi` (both included) on each of `joints` joints:
    /// lo + (hi − lo) · i / (K − 1), so an integer range with an integer step is exact.
    ///
    /// # Errors
    /// Non-finite or unordered range, K < 2, no joints or more than `MAX_JOINTS`, or more
    /// than [`MAX_POINTS`] points.
    pub fn new(lo: f64, hi: f64, k: u32, joints: usize) -> anyhow::Result<Grid> {
        if !(lo.is_finite() && hi.is_finite()) {
            anyhow::bail!("the torque range {lo},{hi} is not two finite numbers");
        }
        if !(lo < hi) {
            anyhow::bail!("the torque range must have LO < HI; got LO = {lo}, HI = {hi}");
        }
        if !(hi - lo).is_finite() {
            anyhow::bail!(
                "the torque range {lo:e},{hi:e} is too wide: HI − LO overflows; use a range whose width is a finite number"
            );
        }
        if k < 2 {
            anyhow::bail!("--points must be at least 2 (LO and HI are both grid points); got {k}");
        }
        if k > MAX_POINTS_PER_JOINT {
            anyhow::bail!(
                "--points {k} exceeds the limit of {MAX_POINTS_PER_JOINT} points per joint; use fewer --points"
            );
        }
        if joints == 0 || joints > MAX_JOINTS {
            anyhow::bail!("a grid needs 1 to {MAX_JOINTS} joints; got {joints}");
        }
        let points = u64::from(k)
            .checked_pow(joints as u32)
            .filter(|&p| p <= MAX_POINTS)
            .with_context(|| {
                format!(
                    "{k}^{joints} grid points exceed the limit of {MAX_POINTS}; use fewer --points"
                )
            })?;
        debug_assert!(points >= 2);
        let span = hi - lo;
        let values = (0..k)
            .map(|i| lo + span * f64::from(i) / f64::from(k - 1))
            .collect();
        Ok(Grid { values, joints })
    }

    /// The same grid with every value passed through `f` (e.g. a unit conversion to N·m).
    pub fn map(mut self, f: impl Fn(f64) -> f64) -> Grid {
        self.values.iter_mut().for_each(|x| *x = f(*x));
        self
    }

    /// The K torques per joint (N·m once converted).
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// Joints n.
    pub fn joints(&self) -> usize {
        self.joints
    }

    /// K^n.
    pub fn points(&self) -> u64 {
        (self.values.len() as u64).pow(self.joints as u32)
    }

    /// Rows of K points along the first joint: K^(n−1).
    pub fn rows(&self) -> u64 {
        (self.values.len() as u64).pow(self.joints as u32 - 1)
    }
}

/// What a sweep found, in SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tally {
    /// Points distributed.
    pub points: u64,
    /// Largest tension seen, N.
    pub max_tension: f64,
    /// Smallest tension seen, N.
    pub min_tension: f64,
    /// Points with a tension beyond [f_min, f_max] by more than 1e-9 · f_max.
    pub out_of_bounds: u64,
    /// Points whose torques were scaled (α < 1).
    pub scaled: u64,
    /// Points the distributor refused (never happens on a valid grid).
    pub errors: u64,
}

impl Default for Tally {
    fn default() -> Self {
        Self {
            points: 0,
            max_tension: f64::NEG_INFINITY,
            min_tension: f64::INFINITY,
            out_of_bounds: 0,
            scaled: 0,
            errors: 0,
        }
    }
}

impl Tally {
    /// Combines two tallies.
    pub fn merge(self, o: Tally) -> Tally {
        Tally {
            points: self.points + o.points,
            max_tension: self.max_tension.max(o.max_tension),
            min_tension: self.min_tension.min(o.min_tension),
            out_of_bounds: self.out_of_bounds + o.out_of_bounds,
            scaled: self.scaled + o.scaled,
            errors: self.errors + o.errors,
        }
    }
}

/// Distributes the grid rows `rows` sequentially into `tally`, using `buf` as the result
/// buffer; a tension beyond the bounds by more than `tol` (N) counts as out of bounds.
/// Allocates nothing.
pub fn sweep_rows(
    dist: &TensionDistributor,
    grid: &Grid,
    tol: f64,
    rows: Range<u64>,
    tally: &mut Tally,
    buf: &mut Distribution,
) {
    let n = grid.joints;
    let k = grid.values.len() as u64;
    let bounds = dist.bounds();
    let (lo, hi) = (bounds.f_min() - tol, bounds.f_max() + tol);
    let mut tau = [0.0; MAX_JOINTS];
    for row in rows {
        let mut r = row;
        for t in tau[1..n].iter_mut() {
            *t = grid.values[(r % k) as usize];
            r /= k;
        }
        for &t0 in &grid.values {
            tau[0] = t0;
            if dist.distribute_into(&tau[..n], buf).is_err() {
                tally.errors += 1;
                continue;
            }
            let (mut f_lo, mut f_hi) = (f64::INFINITY, f64::NEG_INFINITY);
            let mut inside = true;
            for &f in buf.tensions() {
                f_lo = f_lo.min(f);
                f_hi = f_hi.max(f);
                // A non-finite tension is never in bounds (min/max would skip a NaN).
                inside &= f >= lo && f <= hi;
            }
            tally.max_tension = tally.max_tension.max(f_hi);
            tally.min_tension = tally.min_tension.min(f_lo);
            tally.out_of_bounds += u64::from(!inside);
            tally.scaled += u64::from(buf.scaled());
        }
        tally.points += k;
    }
}

/// Distributes every point of `grid` in parallel (rayon), as [`sweep_rows`]; ticks
/// `progress` once per row.
pub fn sweep(
    dist: &TensionDistributor,
    grid: &Grid,
    tol: f64,
    progress: Option<&ProgressBar>,
) -> Tally {
    let m = dist.joints() + 1;
    // Rows fit in usize: Grid::new caps the points at MAX_POINTS.
    let rows = usize::try_from(grid.rows()).unwrap_or(usize::MAX);
    (0..rows)
        .into_par_iter()
        .with_min_len(8)
        .fold(
            || (Tally::default(), Distribution::zeroed(m)),
            |(mut tally, mut buf), row| {
                let row = row as u64;
                sweep_rows(dist, grid, tol, row..row + 1, &mut tally, &mut buf);
                if let Some(pb) = progress {
                    pb.inc(1);
                }
                (tally, buf)
            },
        )
        .map(|(tally, _)| tally)
        .reduce(Tally::default, Tally::merge)
}

/// Writes every point of `grid` that `dist` leaves out of bounds (beyond `tol`) as CSV rows
/// `method,τ…,f…` into `out`, in `units`. Sequential; returns the rows written.
pub fn write_out_of_bounds(
    out: &mut dyn std::io::Write,
    method: &str,
    dist: &TensionDistributor,
    grid: &Grid,
    tol: f64,
    units: Units,
) -> std::io::Result<u64> {
    let n = grid.joints;
    let k = grid.values.len() as u64;
    let bounds = dist.bounds();
    let (lo, hi) = (bounds.f_min() - tol, bounds.f_max() + tol);
    let mut buf = Distribution::zeroed(n + 1);
    let mut tau = [0.0; MAX_JOINTS];
    let mut written = 0;
    for row in 0..grid.rows() {
        let mut r = row;
        for t in tau[1..n].iter_mut() {
            *t = grid.values[(r % k) as usize];
            r /= k;
        }
        for &t0 in &grid.values {
            tau[0] = t0;
            if dist.distribute_into(&tau[..n], &mut buf).is_err() {
                continue;
            }
            if buf.tensions().iter().all(|&f| f >= lo && f <= hi) {
                continue;
            }
            write!(out, "{method}")?;
            for &t in &tau[..n] {
                write!(out, ",{}", units.torque_from_si(t))?;
            }
            for &f in buf.tensions() {
                write!(out, ",{}", units.force_from_si(f))?;
            }
            writeln!(out)?;
            written += 1;
        }
    }
    Ok(written)
}

/// The three methods of the study, by report name.
pub const METHODS: [(&str, Method); 3] = [
    ("paper_first", Method::Paper { iterations: 0 }),
    ("paper_capped", Method::PAPER),
    ("exact", Method::Exact),
];

/// One method's result with its wall time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MethodResult {
    /// What the sweep found.
    pub tally: Tally,
    /// Wall time of the sweep, s.
    pub elapsed_s: f64,
}

impl MethodResult {
    /// Points per second of wall time.
    pub fn points_per_second(&self) -> f64 {
        self.tally.points as f64 / self.elapsed_s
    }

    fn json(&self, units: Units) -> Value {
        let p = self.tally.points as f64;
        json!({
            "max_tension": units.force_from_si(self.tally.max_tension),
            "min_tension": units.force_from_si(self.tally.min_tension),
            "out_of_bounds_fraction": self.tally.out_of_bounds as f64 / p,
            "scaled_fraction": self.tally.scaled as f64 / p,
            "elapsed_s": self.elapsed_s,
            "points_per_second": self.points_per_second(),
            "out_of_bounds": self.tally.out_of_bounds,
            "scaled": self.tally.scaled,
        })
    }
}

fn progress_bar(rows: u64, name: &str) -> ProgressBar {
    let pb = ProgressBar::with_draw_target(Some(rows), ProgressDrawTarget::stderr());
    if let Ok(style) =
        ProgressStyle::with_template("{prefix:>12} [{bar:40}] {percent:>3}% {elapsed_precise}")
    {
        pb.set_style(style.progress_chars("=> "));
    }
    pb.set_prefix(crate::simulate::fit(name, 12));
    pb
}

impl Subcommand for SweepArgs {
    fn run(&self, ctx: &mut Context<'_>) -> anyhow::Result<()> {
        let units = ctx.units;
        let hand = load_hand(&self.target.hand)?;
        let finger = find_finger(&hand, &self.target.finger)?;
        let [lo, hi] = self.torque_range[..] else {
            anyhow::bail!(
                "--torque-range takes two comma-separated values LO,HI; got {}",
                self.torque_range.len()
            );
        };
        let bounds = resolve_bounds(finger, self.target.f_min, self.target.f_max, units)?;
        // Grid values in the input units, then converted: a 1 in·lbf step stays exact.
        let grid =
            Grid::new(lo, hi, self.points, finger.joints().len())?.map(|x| units.torque_to_si(x));
        let tol = match self.tolerance {
            None => default_tolerance(&bounds),
            Some(t) if t.is_finite() && t >= 0.0 => units.force_to_si(t),
            Some(t) => anyhow::bail!("--tolerance must be a finite number ≥ 0; got {t}"),
        };
        // Warm-up: every method once over the first rows (threads started, caches warm), so
        // that no method's time is biased by running first; its throughput estimates the
        // run's time for a large grid.
        let warm_rows = grid.rows().min(256);
        let warm = Instant::now();
        for (_, method) in METHODS {
            let dist = TensionDistributor::new(finger.map(), bounds, method)?;
            let mut tally = Tally::default();
            let mut buf = Distribution::zeroed(finger.joints().len() + 1);
            sweep_rows(&dist, &grid, tol, 0..warm_rows, &mut tally, &mut buf);
        }
        let per_point = warm.elapsed().as_secs_f64()
            / (warm_rows * grid.values().len() as u64 * METHODS.len() as u64).max(1) as f64;
        let estimate = per_point * grid.points() as f64 * METHODS.len() as f64
            / rayon::current_num_threads().max(1) as f64;
        if estimate > 10.0 {
            writeln!(
                ctx.err,
                "sweep: {} points × {} methods, about {} s (estimated from a warm-up on {} threads)",
                grid.points(),
                METHODS.len(),
                num(estimate.round()),
                rayon::current_num_threads()
            )?;
        }
        let mut csv = match &self.out_of_bounds_csv {
            Some(path) => {
                let mut f = std::io::BufWriter::new(
                    std::fs::File::create(path)
                        .with_context(|| format!("--out-of-bounds-csv {}", path.display()))?,
                );
                write!(f, "method")?;
                for j in finger.joints() {
                    write!(f, ",tau_{j}_{}", units.torque_unit().replace('·', ""))?;
                }
                for t in finger.tendons() {
                    write!(f, ",f_{}_{}", t.name, units.force_unit())?;
                }
                writeln!(f)?;
                Some(f)
            }
            None => None,
        };
        let mut results = Vec::with_capacity(METHODS.len());
        for (name, method) in METHODS {
            let dist = TensionDistributor::new(finger.map(), bounds, method)?;
            let pb = ctx.progress.then(|| progress_bar(grid.rows(), name));
            let start = Instant::now();
            let tally = sweep(&dist, &grid, tol, pb.as_ref());
            let elapsed_s = start.elapsed().as_secs_f64();
            if let Some(pb) = pb {
                pb.finish_and_clear();
            }
            if tally.errors > 0 {
                anyhow::bail!(
                    "{} grid points were refused by the distributor",
                    tally.errors
                );
            }
            if let Some(f) = csv.as_mut() {
                write_out_of_bounds(f, name, &dist, &grid, tol, units)?;
            }
            results.push((name, MethodResult { tally, elapsed_s }));
        }
        if let Some(mut f) = csv {
            f.flush()?;
        }
        let fu = units.force_unit();
        let tu = units.torque_unit();
        if ctx.json {
            let methods: serde_json::Map<String, Value> = results
                .iter()
                .map(|(name, r)| ((*name).to_owned(), r.json(units)))
                .collect();
            let v = json!({
                "points": grid.points(),
                "methods": methods,
                "finger": finger.name(),
                "units": units.name(),
                "torque_range": [lo, hi],
                "points_per_joint": self.points,
                "f_min": units.force_from_si(bounds.f_min()),
                "f_max": units.force_from_si(bounds.f_max()),
                "tolerance": units.force_from_si(tol),
            });
            writeln!(ctx.out, "{}", serde_json::to_string_pretty(&v)?)?;
            return Ok(());
        }
        writeln!(
            ctx.out,
            "sweep of finger `{}`: {}^{} = {} torque points on [{lo}, {hi}] {tu} per joint, bounds [{}, {}] {fu}",
            finger.name(),
            self.points,
            grid.joints(),
            grid.points(),
            num(units.force_from_si(bounds.f_min())),
            num(units.force_from_si(bounds.f_max())),
        )?;
        writeln!(
            ctx.out,
            "{:<13} {:>12} {:>12} {:>14} {:>10} {:>10} {:>14}",
            "method",
            format!("max f ({fu})"),
            format!("min f ({fu})"),
            "out of bounds",
            "scaled",
            "time (s)",
            "points/s"
        )?;
        for (name, r) in &results {
            let p = r.tally.points as f64;
            writeln!(
                ctx.out,
                "{:<13} {:>12.4} {:>12.4} {:>13.4}% {:>9.3}% {:>10.4} {:>14.4e}",
                name,
                units.force_from_si(r.tally.max_tension),
                units.force_from_si(r.tally.min_tension),
                100.0 * r.tally.out_of_bounds as f64 / p,
                100.0 * r.tally.scaled as f64 / p,
                r.elapsed_s,
                r.points_per_second()
            )?;
        }
        Ok(())
    }
}
