//! Step-response and saturation figures computed from a recorded time series.
//!
//! These are the figures Sec. IV reports (settling time, coupling) and the ones the scenario
//! summary prints: per setpoint change, for each joint, settling time (2 % band of the step),
//! overshoot, 10–90 % rise time, steady-state error (settling and rise are measured against
//! the value the joint settles to, since these loops have steady-state error), and, for joints whose setpoint did not
//! change, the peak deviation (the transient-coupling figure of Fig. 3).

/// Time after the start of a run during which tensions are not held to the band, s (the
/// controllers' first pull from the pre-tension).
pub const TENSION_SETTLE_S: f64 = 0.05;
/// The tension band a closed loop must hold: [`BAND_LOW`] f_min … [`BAND_HIGH`] f_max.
pub const BAND_LOW: f64 = 0.9;
/// Upper factor of the tension band.
pub const BAND_HIGH: f64 = 1.1;
/// A sensed tension below this fraction of f_min counts as slack.
pub const SLACK_FRACTION: f64 = 0.5;

/// How well a run kept its tendons taut.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TensionFigures {
    /// The fraction of control ticks after [`TENSION_SETTLE_S`] on which every sensed tension
    /// lies in [0.9 f_min, 1.1 f_max]; `None` if there is no such tick.
    pub in_bounds_fraction: Option<f64>,
    /// Ticks (of the whole run) on which a sensed tension is below 0.5 f_min or not finite.
    pub slack_ticks: usize,
}

/// Accumulates [`TensionFigures`] and the tension extremes tick by tick, without storing a
/// trace (no allocation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TensionMeter {
    lo: f64,
    hi: f64,
    slack: f64,
    counted: usize,
    inside: usize,
    slack_ticks: usize,
    min: f64,
    max: f64,
}

impl TensionMeter {
    /// A meter for the bounds [f_min, f_max], N.
    pub fn new(f_min: f64, f_max: f64) -> Self {
        Self {
            lo: BAND_LOW * f_min,
            hi: BAND_HIGH * f_max,
            slack: SLACK_FRACTION * f_min,
            counted: 0,
            inside: 0,
            slack_ticks: 0,
            min: f64::INFINITY,
            max: f64::NEG_INFINITY,
        }
    }

    /// Records the sensed tensions `f` (N) of the tick at time `t` (s from the start).
    pub fn record(&mut self, t: f64, f: &[f64]) {
        if f.iter().any(|&x| !(x >= self.slack)) {
            self.slack_ticks += 1;
        }
        for &x in f {
            self.min = self.min.min(x);
            self.max = self.max.max(x);
        }
        if t >= TENSION_SETTLE_S {
            self.counted += 1;
            if f.iter().all(|&x| x >= self.lo && x <= self.hi) {
                self.inside += 1;
            }
        }
    }

    /// The figures so far.
    pub fn figures(&self) -> TensionFigures {
        TensionFigures {
            in_bounds_fraction: (self.counted > 0)
                .then(|| self.inside as f64 / self.counted as f64),
            slack_ticks: self.slack_ticks,
        }
    }

    /// The lowest and highest finite tension recorded, N (`None` before any).
    pub fn extremes(&self) -> Option<(f64, f64)> {
        (self.min <= self.max).then_some((self.min, self.max))
    }
}

/// The [`TensionFigures`] of the sensed tensions `f[i]` at times `t[i]` (s from the start of
/// the run) for the bounds [f_min, f_max]. A non-finite tension is never in the band and
/// always slack.
pub fn tension_figures<'a>(
    t: &[f64],
    f: impl IntoIterator<Item = &'a [f64]>,
    f_min: f64,
    f_max: f64,
) -> TensionFigures {
    let mut meter = TensionMeter::new(f_min, f_max);
    for (&ti, fi) in t.iter().zip(f) {
        meter.record(ti, fi);
    }
    meter.figures()
}

/// Band for the settling time, as a fraction of the step size.
pub const SETTLING_BAND: f64 = 0.02;

/// The figures of one joint over one step segment. `None` where a figure does not apply
/// (a joint whose setpoint did not change has no settling time; a moving joint no peak
/// deviation) or was not reached within the segment.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct JointStepMetrics {
    /// Time from the setpoint change until the joint stays within 2 % of the step of the value
    /// it settles to, s. `None` if it is still moving in the last 10 % of the segment.
    pub settling_time_s: Option<f64>,
    /// Largest excursion beyond the settled value, as a fraction of the travel (0 if none).
    pub overshoot: Option<f64>,
    /// Time from 10 % to 90 % of the travel to the settled value, s.
    pub rise_time_s: Option<f64>,
    /// |q_d − q| averaged over the last 10 % of the segment, rad.
    pub steady_state_error_rad: Option<f64>,
    /// For a joint whose setpoint did not change: the largest |q(t) − q(t_start)|, rad.
    pub peak_deviation_rad: Option<f64>,
    /// For a joint whose setpoint changed: whether its steady-state error is within
    /// [`REACH_BAND`] of the step.
    pub reached_setpoint: Option<bool>,
}

/// Figures of one joint over samples `t[i]`, `q[i]` (one segment), where the setpoint moved
/// from `from` to `to` at `t[0]`. A step smaller than `min_step` counts as "did not change".
pub fn joint_step_metrics(
    t: &[f64],
    q: &[f64],
    from: f64,
    to: f64,
    min_step: f64,
) -> JointStepMetrics {
    let n = t.len().min(q.len());
    if n == 0 {
        return JointStepMetrics::default();
    }
    let (t, q) = (&t[..n], &q[..n]);
    let step = to - from;
    let tail_start = n - (n / 10).max(1);
    let tail = &q[tail_start..];
    let steady = tail.iter().map(|x| (to - x).abs()).sum::<f64>() / tail.len() as f64;
    if step.abs() < min_step {
        let q0 = q[0];
        let peak = q.iter().map(|x| (x - q0).abs()).fold(0.0, f64::max);
        return JointStepMetrics {
            steady_state_error_rad: Some(steady),
            peak_deviation_rad: Some(peak),
            ..Default::default()
        };
    }
    let band = SETTLING_BAND * step.abs();
    let t0 = t[0];
    // Settling is measured around the value the joint settles to (the mean of the last 10 %
    // of the segment), as is usual for a loop with steady-state error: the first sample after
    // the last one outside the band. `None` if the joint was still outside it at the end.
    let settled = tail.iter().sum::<f64>() / tail.len() as f64;
    let settling_time_s = match q.iter().rposition(|x| (x - settled).abs() > band) {
        None => Some(0.0),
        Some(i) if i + 1 < tail_start => Some(t[i + 1] - t0),
        Some(_) => None,
    };
    // Progress of the travel from the starting angle to the settled value (0 → 1); the
    // setpoint stands in when the joint hardly moved, so that the ratio stays meaningful.
    let start = q[0];
    let travel = if (settled - start).abs() >= 0.1 * step.abs() {
        settled - start
    } else {
        to - start
    };
    let progress = |x: f64| (x - start) / travel;
    let overshoot = Some(q.iter().map(|&x| progress(x) - 1.0).fold(0.0, f64::max));
    let first_at = |level: f64| q.iter().position(|&x| progress(x) >= level).map(|i| t[i]);
    let rise_time_s = match (first_at(0.1), first_at(0.9)) {
        (Some(a), Some(b)) => Some(b - a),
        _ => None,
    };
    JointStepMetrics {
        settling_time_s,
        overshoot,
        rise_time_s,
        steady_state_error_rad: Some(steady),
        peak_deviation_rad: None,
        reached_setpoint: Some(steady <= REACH_BAND * step.abs()),
    }
}

/// A joint counts as having reached its setpoint when its steady-state error is at most this
/// fraction of the step (10 %).
pub const REACH_BAND: f64 = 0.1;

/// The segments of a setpoint signal: where it jumps (a step) and where it moves on
/// consecutive samples (a ramp or a triangle's flank).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Segments {
    /// Indices of the step segments' first samples (0 always: the start of the run).
    pub steps: Vec<usize>,
    /// Index ranges `[start, end)` over which the setpoint moves sample after sample.
    pub ramps: Vec<(usize, usize)>,
}

impl Segments {
    /// Every boundary (step starts, ramp starts and ends), sorted.
    pub fn boundaries(&self) -> Vec<usize> {
        let mut b: Vec<usize> = self.steps.clone();
        for &(a, e) in &self.ramps {
            b.push(a);
            b.push(e);
        }
        b.sort_unstable();
        b.dedup();
        b
    }
}

/// Splits a setpoint signal (one vector per sample) into step and ramp segments: a change of
/// more than `min_step` on one sample alone is a step; changes on consecutive samples are a
/// ramp.
pub fn segments(setpoints: &[Vec<f64>], min_step: f64) -> Segments {
    let n = setpoints.len();
    let changed: Vec<bool> = (0..n)
        .map(|i| {
            i > 0
                && setpoints[i]
                    .iter()
                    .zip(&setpoints[i - 1])
                    .any(|(a, b)| (a - b).abs() > min_step)
        })
        .collect();
    let mut out = Segments {
        steps: if n > 0 { vec![0] } else { Vec::new() },
        ramps: Vec::new(),
    };
    let mut i = 1;
    while i < n {
        if !changed[i] {
            i += 1;
            continue;
        }
        let start = i;
        while i < n && changed[i] {
            i += 1;
        }
        if i - start == 1 {
            out.steps.push(start);
        } else {
            // The ramp moves from the sample before its first change to its last change.
            out.ramps.push((start - 1, i));
        }
    }
    out
}

/// Indices of the step segments' starts ([`segments`]; index 0 is always a start).
pub fn step_starts(setpoints: &[Vec<f64>], min_step: f64) -> Vec<usize> {
    segments(setpoints, min_step).steps
}

/// How one joint tracked a moving setpoint over one ramp segment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RampMetrics {
    /// RMS of q_d − q, rad.
    pub rms_error_rad: f64,
    /// Largest |q_d − q|, rad.
    pub peak_error_rad: f64,
    /// The mean error divided by the mean setpoint rate: how far behind in time the joint
    /// follows, s (`None` where the setpoint of this joint does not move).
    pub lag_s: Option<f64>,
}

/// [`RampMetrics`] of samples `t`, `q`, `q_d` of one joint over one ramp segment.
pub fn ramp_metrics(t: &[f64], q: &[f64], q_d: &[f64]) -> RampMetrics {
    let k = t.len().min(q.len()).min(q_d.len());
    if k == 0 {
        return RampMetrics {
            rms_error_rad: 0.0,
            peak_error_rad: 0.0,
            lag_s: None,
        };
    }
    let e: Vec<f64> = (0..k).map(|i| q_d[i] - q[i]).collect();
    let rms = (e.iter().map(|x| x * x).sum::<f64>() / k as f64).sqrt();
    let peak = e.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let span = t[k - 1] - t[0];
    let rate = if span > 0.0 {
        (q_d[k - 1] - q_d[0]) / span
    } else {
        0.0
    };
    let mean_e = e.iter().sum::<f64>() / k as f64;
    RampMetrics {
        rms_error_rad: rms,
        peak_error_rad: peak,
        lag_s: (rate.abs() > 1e-12).then(|| mean_e / rate),
    }
}

/// The first sample at which α < 1 (scaling began), with the torque reference component of
/// largest magnitude at that sample: `(time, reference torque)`.
pub fn scaling_onset(
    t: &[f64],
    alpha: &[f64],
    torque_reference: &[Vec<f64>],
) -> Option<(f64, f64)> {
    let i = alpha.iter().position(|&a| a < 1.0)?;
    let tau = torque_reference.get(i)?;
    let largest = tau
        .iter()
        .copied()
        .fold(0.0_f64, |m, x| if x.abs() > m.abs() { x } else { m });
    Some((*t.get(i)?, largest))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A first-order response x(t) = 1 − e^{−t/τ}: 2 % settling at τ ln 50, 10–90 % rise τ ln 9.
    #[test]
    fn first_order_step_figures() {
        let tau = 0.1;
        let t: Vec<f64> = (0..20_000).map(|i| i as f64 * 1e-4).collect();
        let q: Vec<f64> = t.iter().map(|t| 1.0 - (-t / tau).exp()).collect();
        let m = joint_step_metrics(&t, &q, 0.0, 1.0, 1e-9);
        assert!((m.settling_time_s.unwrap() - tau * 50f64.ln()).abs() < 2e-4);
        assert!((m.rise_time_s.unwrap() - tau * 9f64.ln()).abs() < 2e-4);
        assert!(m.overshoot.unwrap() < 1e-6, "overshoot {:?}", m.overshoot);
        assert!(m.steady_state_error_rad.unwrap() < 1e-6);
        assert_eq!(m.peak_deviation_rad, None);
    }

    #[test]
    fn overshoot_negative_steps_and_coupling() {
        let t: Vec<f64> = (0..1000).map(|i| i as f64 * 1e-3).collect();
        // Downward step from 1 to 0 with 20 % overshoot (to −0.2), then settles.
        let q: Vec<f64> = t
            .iter()
            .map(|&t| {
                if t < 0.1 {
                    1.0 - 12.0 * t
                } else {
                    -0.2 * (-(t - 0.1) / 0.05).exp()
                }
            })
            .collect();
        let m = joint_step_metrics(&t, &q, 1.0, 0.0, 1e-9);
        assert!((m.overshoot.unwrap() - 0.2).abs() < 0.01);
        assert!(m.settling_time_s.unwrap() > 0.1);
        // A joint whose setpoint stayed: peak deviation only.
        let still: Vec<f64> = t.iter().map(|&t| 0.5 + 0.03 * (t * 20.0).sin()).collect();
        let m = joint_step_metrics(&t, &still, 0.5, 0.5, 1e-9);
        assert!((m.peak_deviation_rad.unwrap() - 0.03).abs() < 1e-3);
        assert_eq!(m.settling_time_s, None);
        // Never settles: None.
        let q: Vec<f64> = t.iter().map(|&t| t * 0.5).collect();
        assert_eq!(
            joint_step_metrics(&t, &q, 0.0, 1.0, 1e-9).settling_time_s,
            None
        );
    }

    #[test]
    fn tension_band_and_slack() {
        let t = [0.0, 0.04, 0.06, 0.08, 0.10, 0.12];
        let f: [[f64; 2]; 6] = [
            [0.0, 10.0],      // slack, before the settling time
            [9.0, 10.0],      // in band, before
            [9.0, 110.0],     // in band (0.9 f_min … 1.1 f_max)
            [8.9, 50.0],      // below 0.9 f_min: out of band, not slack
            [4.9, 50.0],      // slack
            [f64::NAN, 50.0], // never in band, slack
        ];
        let fig = tension_figures(&t, f.iter().map(|x| &x[..]), 10.0, 100.0);
        assert_eq!(fig.slack_ticks, 3);
        assert_eq!(fig.in_bounds_fraction, Some(0.25));
        let none = tension_figures(&t[..1], f.iter().map(|x| &x[..]), 10.0, 100.0);
        assert_eq!(none.in_bounds_fraction, None);
    }

    #[test]
    fn ramps_are_one_segment_and_steps_their_own() {
        // 0 … 0, a step to 1 at i = 3, a ramp 1 → 2 over i = 6..=10, then constant.
        let sp: Vec<Vec<f64>> = (0..15)
            .map(|i| {
                let v = match i {
                    0..=2 => 0.0,
                    3..=5 => 1.0,
                    6..=10 => 1.0 + 0.2 * f64::from(i - 5),
                    _ => 2.0,
                };
                vec![v]
            })
            .collect();
        let seg = segments(&sp, 1e-9);
        assert_eq!(seg.steps, vec![0, 3]);
        assert_eq!(seg.ramps, vec![(5, 11)]);
        assert_eq!(seg.boundaries(), vec![0, 3, 5, 11]);
        // A joint following the ramp 0.1 s late: lag 0.1 s, constant error 0.1 rad/s · 0.1 s.
        let t: Vec<f64> = (0..11).map(|i| f64::from(i) * 0.1).collect();
        let q_d: Vec<f64> = t.iter().map(|t| 0.1 * t).collect();
        let q: Vec<f64> = t.iter().map(|t| 0.1 * (t - 0.1)).collect();
        let r = ramp_metrics(&t, &q, &q_d);
        assert!((r.lag_s.unwrap() - 0.1).abs() < 1e-9);
        assert!((r.rms_error_rad - 0.01).abs() < 1e-9 && (r.peak_error_rad - 0.01).abs() < 1e-9);
    }

    #[test]
    fn segments_and_onset() {
        let sp = vec![
            vec![0.0, 0.0],
            vec![0.0, 0.0],
            vec![1.0, 0.0],
            vec![1.0, 0.0],
            vec![1.0, -1.0],
        ];
        assert_eq!(step_starts(&sp, 1e-9), vec![0, 2, 4]);
        let t = [0.0, 1.0, 2.0, 3.0];
        let alpha = [1.0, 1.0, 0.9, 0.8];
        let refs = vec![
            vec![0.0, 0.1],
            vec![0.0, 0.2],
            vec![0.05, -0.3],
            vec![0.0, 0.4],
        ];
        assert_eq!(scaling_onset(&t, &alpha, &refs), Some((2.0, -0.3)));
        assert_eq!(scaling_onset(&t, &[1.0; 4], &refs), None);
    }
}
