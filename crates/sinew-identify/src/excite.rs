//! A scenario that excites every parameter of a finger, for recording a log to identify
//! (`sinew excite`; the file format is `docs/scenarios.md`).
//!
//! Every joint follows its own staircase of setpoints, then all sweep their span up and back
//! down together ([`SWEEP_S`] each way, in fine steps). A new level every
//! [`ExciteOptions::hold_s`] (every fourth held three times as long), drawn (from a fixed pseudo-random sequence, different per
//! joint) across the middle [`ExciteOptions::range_fraction`] of its range. The steps make
//! every joint move both ways (radii; friction in both sliding directions), their
//! transients load the tendons far from the gravity torque of the posture (tension varying
//! independently of q: stiffness), and the holds give quasi-static rows at many postures
//! (offsets, through the torque balance). The internal tension varies too: the lower tension
//! bound steps between the file's f_min and 2 and 1.5 times it (`f_min_steps_n`, where eq. 9
//! accepts them; pulley fingers only), so that every tendon's tension changes at rest,
//! independently of the posture's torques (stiffness).

use std::fmt::Write as _;

use sinew_urdf::Hand;

/// How to excite.
#[derive(Debug, Clone, PartialEq)]
pub struct ExciteOptions {
    /// Seconds per level (ASSUMPTION: long enough for the derived gains to settle).
    pub hold_s: f64,
    /// Levels per joint.
    pub levels: usize,
    /// The fraction of each joint's range the levels span, around its middle.
    pub range_fraction: f64,
    /// Control rate, Hz (one log row per control tick).
    pub control_rate_hz: f64,
}

impl Default for ExciteOptions {
    fn default() -> Self {
        Self {
            hold_s: 0.4,
            levels: 20,
            range_fraction: 0.7,
            control_rate_hz: 1000.0,
        }
    }
}

/// Every this many levels, one is held longer (ASSUMPTION).
const LONG_EVERY: usize = 4;
/// By this factor (ASSUMPTION).
const LONG_HOLD: f64 = 3.0;

/// The lower tension bounds the excitation steps through, as multiples of the file's f_min
/// (ASSUMPTION: enough to vary the internal tension, far from f_max on the shipped hands).
const INTERNAL_TENSION_MULTIPLES: [f64; 3] = [1.0, 2.0, 1.5];

/// Seconds of the final sweep each way (ASSUMPTION: slow against the derived gains' settling,
/// so that the finger follows it quasi-statically).
const SWEEP_S: f64 = 2.0;

/// Steps of the sweep each way (50 ms apart with [`SWEEP_S`]).
const SWEEP_INCREMENTS: usize = 40;

/// The range used for a joint without finite limits, rad (ASSUMPTION).
const CONTINUOUS_RANGE: [f64; 2] = [-0.5, 0.5];

/// Why no scenario can be written.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ExciteError {
    /// No finger of that name.
    #[error("the hand has no finger `{name}`")]
    NoFinger {
        /// The name asked for.
        name: String,
    },
    /// A bad option.
    #[error("option `{name}` = {value}: {expected}")]
    BadOption {
        /// The option.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What is accepted.
        expected: &'static str,
    },
}

/// The levels of joint `joint` (0-based) of a finger: `levels` values in [lo, hi].
fn levels(joint: usize, count: usize, lo: f64, hi: f64) -> Vec<f64> {
    // A fixed LCG per joint; consecutive levels at least a quarter of the span apart.
    let mut s: u64 = 0x9E37_79B9_7F4A_7C15 ^ ((joint as u64 + 1) * 0xD1B5_4A32_D192_ED03);
    let mut next = || {
        s = s
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut out: Vec<f64> = Vec::with_capacity(count);
    let mut u_prev = 0.5;
    for _ in 0..count {
        let mut u = next();
        if (u - u_prev).abs() < 0.25 {
            u = (u + 0.5) % 1.0;
        }
        u_prev = u;
        out.push(lo + u * (hi - lo));
    }
    out
}

/// The scenario text for finger `finger` of `hand`, whose file the scenario names as
/// `hand_ref` (relative to where the scenario is written, or absolute).
///
/// # Errors
/// [`ExciteError`]: no such finger, a bad option.
pub fn excitation_scenario(
    hand: &Hand,
    finger: &str,
    hand_ref: &str,
    options: &ExciteOptions,
) -> Result<String, ExciteError> {
    let f = hand.finger(finger).ok_or_else(|| ExciteError::NoFinger {
        name: finger.to_string(),
    })?;
    for (name, v, ok) in [
        ("hold_s", options.hold_s, options.hold_s > 0.0),
        (
            "range_fraction",
            options.range_fraction,
            options.range_fraction > 0.0 && options.range_fraction <= 1.0,
        ),
        (
            "control_rate_hz",
            options.control_rate_hz,
            options.control_rate_hz > 0.0,
        ),
        ("levels", options.levels as f64, options.levels >= 2),
    ] {
        if !ok || !v.is_finite() {
            return Err(ExciteError::BadOption {
                name,
                value: v,
                expected: "hold_s > 0, 0 < range_fraction ≤ 1, control_rate_hz > 0, levels ≥ 2",
            });
        }
    }
    // Level l starts at starts[l]; every LONG_EVERY-th level is held LONG_HOLD times longer,
    // so that even a finger whose joints settle slowly has rows where all of them are still
    // at once (the quasi-static rows the offsets need).
    let mut starts = Vec::with_capacity(options.levels);
    let mut t = 0.5 * options.hold_s;
    for l in 0..options.levels {
        starts.push(t);
        t += options.hold_s
            * if l % LONG_EVERY == LONG_EVERY - 1 {
                LONG_HOLD
            } else {
                1.0
            };
    }
    // Then every joint sweeps its span up and back down together, in fine steps: the
    // tendons slide steadily through their conduits in both directions (friction) over the
    // whole range (radii away from the levels' postures).
    let sweep_start = t;
    let duration = sweep_start + 2.0 * SWEEP_S + 0.5 * options.hold_s;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Excitation for identifying finger `{finger}` (sinew excite): each joint steps through\n\
         # {} levels across the middle {:.0} % of its range, one every {} s (every\n\
         # fourth held three times as long), then sweeps it up and back down over {} s, while\n\
         # the lower tension bound steps (internal tension), so that radii, stiffness,\n\
         # friction and gauge offsets are all excited. Run it with `sinew simulate`\n\
         # (or replay the setpoints on the real hand) and identify the finger's CSV with\n\
         # `sinew identify`.",
        options.levels,
        100.0 * options.range_fraction,
        options.hold_s,
        2.0 * SWEEP_S
    );
    let _ = writeln!(s, "name = \"excite-{finger}\"");
    let _ = writeln!(
        s,
        "description = \"staircase excitation of every joint of {finger} for sinew identify\""
    );
    let _ = writeln!(s, "hand = {}", toml_string(hand_ref));
    let _ = writeln!(s, "duration_s = {}", short(duration));
    let _ = writeln!(s, "control_rate_hz = {}", options.control_rate_hz);
    let _ = writeln!(s, "gain_defaults = \"derived\"\n");
    let _ = writeln!(s, "[[fingers]]\nname = \"{finger}\"\nmode = \"stiffness\"");
    // The internal tension: the lower bound steps between the file's f_min and multiples of
    // it (those eq. 9 accepts with the file's f_max), one change every third level, half-way
    // through its hold (the finger at rest), so that the tensions vary at a posture
    // independently of its torques.
    let bounds = f.bounds();
    let multiples: Vec<f64> = INTERNAL_TENSION_MULTIPLES
        .iter()
        .copied()
        .filter(|&c| {
            sinew_core::TensionBounds::new(c * bounds.f_min(), bounds.f_max())
                .is_ok_and(|b| f.map().check_bounds(&b).is_ok())
        })
        .collect();
    // Not for a guided finger: on guided_3dof with these steps the sites fit stopped without
    // converging (42 iterations, its residual already at the noise); left for later.
    if bounds.f_min() > 0.0 && multiples.len() > 1 && !f.posture_dependent() {
        // Not during the long holds: those give the offsets' quasi-static rows, where a
        // change of the tension would make the conduits' friction states slide.
        let steps: Vec<String> = (1..options.levels)
            .step_by(3)
            .filter(|l| l % LONG_EVERY != LONG_EVERY - 1)
            .enumerate()
            .map(|(i, l)| {
                let c = multiples[(i + 1) % multiples.len()];
                format!(
                    "[{}, {}]",
                    short(starts[l] + 0.5 * options.hold_s),
                    short(c * bounds.f_min())
                )
            })
            .collect();
        let _ = writeln!(s, "f_min_steps_n = [{}]", steps.join(", "));
    }
    for (i, (joint, lim)) in f.joints().iter().zip(f.joint_limits()).enumerate() {
        let [lo, hi] = if lim[0].is_finite() && lim[1].is_finite() && lim[1] > lim[0] {
            *lim
        } else {
            CONTINUOUS_RANGE
        };
        let mid = 0.5 * (lo + hi);
        let half = 0.5 * (hi - lo) * options.range_fraction;
        let values = levels(i, options.levels, mid - half, mid + half);
        let (a, b) = (mid - half, mid + half);
        let dt = SWEEP_S / SWEEP_INCREMENTS as f64;
        let sweep = (0..=2 * SWEEP_INCREMENTS).map(|i| {
            let u = if i <= SWEEP_INCREMENTS {
                i as f64 / SWEEP_INCREMENTS as f64
            } else {
                (2 * SWEEP_INCREMENTS - i) as f64 / SWEEP_INCREMENTS as f64
            };
            (sweep_start + i as f64 * dt, a + u * (b - a))
        });
        let steps: Vec<String> = (values.iter().enumerate())
            .map(|(l, &v)| (starts[l], v))
            .chain(sweep)
            .map(|(t, v)| format!("[{}, {v:.4}]", short(t)))
            .collect();
        let _ = writeln!(
            s,
            "\n  [[fingers.setpoints]]\n  joint = \"{joint}\"\n  steps = [{}]",
            steps.join(", ")
        );
    }
    let _ = writeln!(
        s,
        "\n[[runs]]\ncontroller = \"joint_space\"\nlabel = \"excite\""
    );
    Ok(s)
}

/// A time for the file: at most 6 decimals, trailing zeros trimmed.
fn short(v: f64) -> String {
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

/// `v` as a TOML basic string.
fn toml_string(v: &str) -> String {
    let mut out = String::from("\"");
    for c in v.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c.is_control() => {
                let _ = write!(out, "\\u{:04X}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}
