//! Tendon radii designed for a task: the radii of one finger of a hand file optimised to
//! maximise the capacity margin of a required torque box (sinew-core's `capability`), keeping
//! each entry's sign and its zeros (the routing), with the file's tension bounds; written back
//! into the file's text so that only the changed `radius="…"` values differ.
//!
//! The optimiser is COBYLA (the `cobyla` crate, a Rust translation of NLopt's): derivative-free
//! and with inequality constraints, which suits an objective (the margin, a minimum over
//! facets) that is continuous but not smooth. The variables are the magnitudes of the non-zero
//! radii, scaled by their values in the file; the constraints are tendon-controllability
//! (R of full rank with a strictly positive null vector: the map builds) and eq. 9 with the
//! file's bounds (f_max ≥ f_min · max a / min a). With `keep_balanced` every candidate is first
//! made balanced (eq. 11: each row's positive and negative radii scaled to the same sum), so
//! the constraint holds by construction.

use roxmltree::Document;
use sinew_core::{TendonMap, TensionBounds, TorquePolytope, max_joint_torques};

use crate::{Hand, HandError, SINEW_NS};

/// Why a design could not be made.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DesignError {
    /// The hand file does not load.
    #[error("the hand file does not load: {0}")]
    Hand(#[from] HandError),
    /// No finger of that name.
    #[error("the hand has no finger `{name}`")]
    NoFinger {
        /// The name asked for.
        name: String,
    },
    /// Fingers with guide sites (posture-dependent arms) are not designed.
    #[error(
        "finger `{finger}` has guide sites (its moment arms depend on the posture); only fingers \
         with constant radii can be designed"
    )]
    PostureDependent {
        /// The finger.
        finger: String,
    },
    /// The radius range is empty, non-positive or non-finite.
    #[error("the radius range [{min}, {max}] m is not 0 < MIN ≤ MAX, both finite")]
    BadRange {
        /// Lower end, m.
        min: f64,
        /// Upper end, m.
        max: f64,
    },
    /// The required box is malformed.
    #[error("the required torque box: {0}")]
    Box(#[from] sinew_core::CapabilityError),
    /// A route's radius attribute was not found where the loader read it (cannot happen for
    /// a file that loads).
    #[error("finger `{finger}`: no radius attribute for tendon {tendon} on joint {joint}")]
    NoRadiusAttribute {
        /// The finger.
        finger: String,
        /// Tendon index.
        tendon: usize,
        /// Joint index.
        joint: usize,
    },
}

/// What to design for.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignOptions {
    /// The required torque box, N·m, one entry per joint.
    pub lo: Vec<f64>,
    /// The required torque box, N·m.
    pub hi: Vec<f64>,
    /// [MIN, MAX] of every |radius|, m; default: [½ · smallest, 2 · largest] non-zero |radius|
    /// of the finger.
    pub radius_range: Option<[f64; 2]>,
    /// Keep the finger balanced (eq. 11).
    pub keep_balanced: bool,
    /// Most objective evaluations of the optimiser.
    pub max_evaluations: usize,
}

/// The figures of one set of radii, SI.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignFigures {
    /// R, one row per joint, m.
    pub radii: Vec<Vec<f64>>,
    /// The capacity margin for the required box, N·m.
    pub margin: f64,
    /// [min, max] torque of each joint alone, N·m.
    pub max_torques: Vec<[f64; 2]>,
    /// The least f_max eq. 9 asks at the file's f_min, N.
    pub required_f_max: f64,
    /// max a / min a (1 when balanced).
    pub imbalance: f64,
    /// Whether balanced (eq. 11).
    pub balanced: bool,
}

/// A design: the new file text and the figures before and after.
#[derive(Debug, Clone, PartialEq)]
pub struct Design {
    /// The new hand file: the input with only the changed radius values replaced.
    pub text: String,
    /// The finger as in the input.
    pub before: DesignFigures,
    /// The finger as designed (as read back from `text`).
    pub after: DesignFigures,
    /// How many radius values were rewritten.
    pub changed: usize,
    /// Objective evaluations used.
    pub evaluations: usize,
    /// The radius range used, m.
    pub radius_range: [f64; 2],
}

/// The non-zero entries of R: (joint, tendon, sign, |value|).
type Entries = Vec<(usize, usize, f64, f64)>;

fn figures(
    map: &TendonMap,
    bounds: &TensionBounds,
    lo: &[f64],
    hi: &[f64],
) -> Result<DesignFigures, DesignError> {
    let n = map.joints();
    let margin = TorquePolytope::of(map, bounds).capacity_margin(lo, hi)?;
    let mut max_torques = vec![[0.0; 2]; n];
    // A map with eq. 9 holding always has torques alone; report zeros otherwise.
    let _ = max_joint_torques(map, bounds, &mut max_torques);
    Ok(DesignFigures {
        radii: (0..n).map(|i| map.radii(i).to_vec()).collect(),
        margin,
        max_torques,
        required_f_max: map.required_f_max(bounds.f_min()),
        imbalance: map.imbalance(),
        balanced: map.is_balanced(),
    })
}

/// R from the magnitudes `x` (scale factors of the entries' magnitudes), balanced if asked.
fn radii_of(entries: &Entries, x: &[f64], balanced: bool) -> sinew_core::Radii {
    let mut r = [[0.0; sinew_core::MAX_TENDONS]; sinew_core::MAX_JOINTS];
    for (e, &(i, k, sign, mag)) in entries.iter().enumerate() {
        r[i][k] = sign * mag * x[e];
    }
    if balanced {
        for row in r.iter_mut() {
            let pos: f64 = row.iter().filter(|v| **v > 0.0).sum();
            let neg: f64 = -row.iter().filter(|v| **v < 0.0).sum::<f64>();
            if pos > 0.0 && neg > 0.0 {
                let mid = 0.5 * (pos + neg);
                for v in row.iter_mut() {
                    *v *= if *v > 0.0 { mid / pos } else { mid / neg };
                }
            }
        }
    }
    r
}

/// The byte ranges of the `radius` values of finger `name`'s routes in the hand file's
/// `text`: `[tendon][joint]` (`None` where the tendon has no route over the joint); `None`
/// if the text does not parse or has no such finger. For writing radii back into the text
/// (here and in `sinew-identify`).
pub fn radius_ranges(
    text: &str,
    name: &str,
    joints: &[String],
) -> Option<Vec<Vec<Option<std::ops::Range<usize>>>>> {
    let doc = Document::parse(text).ok()?;
    let finger = doc.descendants().find(|n| {
        n.tag_name().namespace() == Some(SINEW_NS)
            && n.tag_name().name() == "finger"
            && n.attribute("name") == Some(name)
    })?;
    let mut out = Vec::new();
    for tendon in finger
        .children()
        .filter(|n| n.tag_name().namespace() == Some(SINEW_NS) && n.tag_name().name() == "tendon")
    {
        let mut row = vec![None; joints.len()];
        for route in tendon.children().filter(|n| {
            n.tag_name().namespace() == Some(SINEW_NS) && n.tag_name().name() == "route"
        }) {
            let joint = route.attribute("joint")?;
            let i = joints.iter().position(|j| j == joint)?;
            let attr = route.attributes().find(|a| a.name() == "radius")?;
            row[i] = Some(attr.range_value());
        }
        out.push(row);
    }
    Some(out)
}

/// A radius for the file: micrometre precision when that keeps the value, else shortest
/// round-trip.
fn format_radius(v: f64, exact: bool) -> String {
    if exact {
        return format!("{v}");
    }
    let s = format!("{v:.7}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.to_string() }
}

/// Designs the radii of finger `finger` of the hand file `text` (loaded as `source_name`).
///
/// # Errors
/// The file does not load, no such finger, a posture-dependent finger, a bad range or box.
pub fn design_radii(
    text: &str,
    source_name: &str,
    finger: &str,
    opts: &DesignOptions,
) -> Result<Design, DesignError> {
    let hand = Hand::from_str(text, source_name)?;
    let f = hand.finger(finger).ok_or_else(|| DesignError::NoFinger {
        name: finger.to_string(),
    })?;
    if f.posture_dependent() {
        return Err(DesignError::PostureDependent {
            finger: finger.to_string(),
        });
    }
    let map = f.map();
    let bounds = f.bounds();
    let n = map.joints();
    let before = figures(map, &bounds, &opts.lo, &opts.hi)?;
    let mut entries: Entries = Vec::new();
    for i in 0..n {
        for (k, &v) in map.radii(i).iter().enumerate() {
            if v != 0.0 {
                entries.push((i, k, v.signum(), v.abs()));
            }
        }
    }
    let (smallest, largest) = entries.iter().fold((f64::INFINITY, 0.0_f64), |(s, l), e| {
        (s.min(e.3), l.max(e.3))
    });
    let range = opts.radius_range.unwrap_or([0.5 * smallest, 2.0 * largest]);
    if !(range[0] > 0.0 && range[0] <= range[1] && range[1].is_finite()) {
        return Err(DesignError::BadRange {
            min: range[0],
            max: range[1],
        });
    }
    let w = map.internal_row().to_vec();
    let w_given = map.orthogonality_residual() > 1e-9;
    // The user data of every function is whether candidates are made balanced first.
    let build = |x: &[f64], bal: bool| -> Option<TendonMap> {
        let r = radii_of(&entries, x, bal);
        TendonMap::from_radii(n, &r, w_given.then_some(w.as_slice())).ok()
    };
    let ratio_limit = if bounds.f_min() > 0.0 {
        bounds.f_max() / bounds.f_min()
    } else {
        f64::INFINITY
    };
    let scale = before.margin.abs().max(1e-9);
    let objective = |x: &[f64], bal: &mut bool| -> f64 {
        match build(x, *bal) {
            Some(m) => TorquePolytope::of(&m, &bounds)
                .capacity_margin(&opts.lo, &opts.hi)
                .map_or(1e6, |v| -v / scale),
            None => 1e6,
        }
    };
    // Constraints (≥ 0): the map builds and meets eq. 9; every radius within the range
    // (after balancing).
    let eq9 = |x: &[f64], bal: &mut bool| -> f64 {
        match build(x, *bal) {
            Some(m) if ratio_limit.is_finite() => (ratio_limit - m.imbalance()) / ratio_limit,
            Some(_) => 1.0,
            None => -1.0,
        }
    };
    let in_range = |x: &[f64], bal: &mut bool| -> f64 {
        let r = radii_of(&entries, x, *bal);
        entries
            .iter()
            .map(|&(i, k, _, _)| {
                let v = r[i][k].abs();
                ((v - range[0]) / range[0]).min((range[1] - v) / range[1])
            })
            .fold(f64::INFINITY, f64::min)
    };
    let cons: Vec<&dyn cobyla::Func<bool>> = vec![&eq9, &in_range];
    let x0: Vec<f64> = vec![1.0; entries.len()];
    let xb: Vec<(f64, f64)> = entries
        .iter()
        .map(|e| (range[0] / e.3, range[1] / e.3))
        .collect();
    let start: Vec<f64> = x0.iter().zip(&xb).map(|(x, b)| x.clamp(b.0, b.1)).collect();
    let evaluations = std::cell::Cell::new(0usize);
    let counted = |x: &[f64], u: &mut bool| {
        evaluations.set(evaluations.get() + 1);
        objective(x, u)
    };
    let keep = opts.keep_balanced;
    let feasible =
        |x: &[f64]| eq9(x, &mut keep.clone()) >= 0.0 && in_range(x, &mut keep.clone()) >= -1e-12;
    // Starts: the file's radii, the same scaled up uniformly to the top of the range, and
    // both made balanced (balanced radii meet eq. 9 for any bounds); the best feasible end
    // point of COBYLA from any of them wins. Each run is cheap (a map and a polytope per
    // evaluation, well under a microsecond each).
    let top = xb
        .iter()
        .map(|b| b.1)
        .fold(f64::INFINITY, f64::min)
        .max(1.0);
    let balanced_start = |x: &[f64]| -> Vec<f64> {
        let r = radii_of(&entries, x, true);
        entries
            .iter()
            .zip(&xb)
            .map(|(&(i, k, _, mag), b)| (r[i][k].abs() / mag).clamp(b.0, b.1))
            .collect()
    };
    let scaled: Vec<f64> = start
        .iter()
        .zip(&xb)
        .map(|(x, b)| (x * top).clamp(b.0, b.1))
        .collect();
    let starts = [
        start.clone(),
        scaled.clone(),
        balanced_start(&start),
        balanced_start(&scaled),
    ];
    let per_run = (opts.max_evaluations / (starts.len() + 1)).max(10);
    let run = |s0: &[f64], bal: bool| -> Vec<f64> {
        let result = cobyla::minimize(
            counted,
            s0,
            &xb,
            &cons,
            bal,
            per_run,
            cobyla::RhoBeg::All(0.1),
            Some(cobyla::StopTols {
                xtol_rel: 1e-7,
                ..cobyla::StopTols::default()
            }),
        );
        match result {
            Ok((_, x, _)) | Err((_, x, _)) => x,
        }
    };
    // The magnitudes of x after balancing, as a point of the unbalanced problem.
    let unbalance = |x: &[f64]| -> Vec<f64> {
        let r = radii_of(&entries, x, true);
        entries
            .iter()
            .map(|&(i, k, _, mag)| r[i][k].abs() / mag)
            .collect()
    };
    let mut candidates: Vec<Vec<f64>> = Vec::new();
    for s0 in &starts {
        candidates.push(s0.clone());
        let x = run(s0, keep);
        if !keep {
            // The balanced optimum from the same start, then polished without balance:
            // the unbalanced problem's local optima are many (the margin is a minimum).
            let xb_opt = unbalance(&run(s0, true));
            candidates.push(run(&xb_opt, false));
            candidates.push(xb_opt);
        }
        candidates.push(x);
    }
    let mut best: Option<(f64, Vec<f64>)> = None;
    for candidate in candidates {
        if feasible(&candidate) {
            let value = objective(&candidate, &mut keep.clone());
            if best.as_ref().is_none_or(|b| value < b.0) {
                best = Some((value, candidate));
            }
        }
    }
    // Keep the input when nothing feasible is better.
    let input_ok = feasible(&start) && (!opts.keep_balanced || before.balanced);
    let chosen: Vec<f64> = match best {
        Some((value, x)) if !input_ok || value < objective(&start, &mut keep.clone()) => x,
        _ => start.clone(),
    };
    let r = radii_of(&entries, &chosen, opts.keep_balanced);

    let ranges =
        radius_ranges(text, finger, f.joints()).ok_or_else(|| DesignError::NoRadiusAttribute {
            finger: finger.to_string(),
            tendon: 0,
            joint: 0,
        })?;
    let write = |exact: bool| -> Result<(String, usize), DesignError> {
        let mut edits = Vec::new();
        for &(i, k, _, _) in &entries {
            let old = map.radii(i)[k];
            let new = r[i][k];
            let range = ranges
                .get(k)
                .and_then(|row| row[i].clone())
                .ok_or_else(|| DesignError::NoRadiusAttribute {
                    finger: finger.to_string(),
                    tendon: k,
                    joint: i,
                })?;
            let value = format_radius(new, exact);
            if value.parse::<f64>().ok() != Some(old) && text[range.clone()].trim() != value {
                edits.push((range, value));
            }
        }
        edits.sort_by_key(|e| std::cmp::Reverse(e.0.start));
        let mut out = text.to_string();
        for (range, value) in &edits {
            out.replace_range(range.clone(), value);
        }
        Ok((out, edits.len()))
    };
    // Micrometres where the rounded file still loads, meets eq. 9 and does not lose margin;
    // the exact values otherwise (always with --keep-balanced: rounding would unbalance).
    let reload = |t: &str| -> Option<DesignFigures> {
        let h = Hand::from_str(t, source_name).ok()?;
        let g = h.finger(finger)?;
        figures(g.map(), &g.bounds(), &opts.lo, &opts.hi).ok()
    };
    let mut written = None;
    for exact in [opts.keep_balanced, true] {
        let (t, changed) = write(exact)?;
        if let Some(after) = reload(&t)
            && after.margin >= before.margin
            && (!opts.keep_balanced || after.balanced)
        {
            written = Some((t, changed, after));
            break;
        }
    }
    let (text, changed, after) = match written {
        Some(w) => w,
        None => (text.to_string(), 0, before.clone()),
    };
    Ok(Design {
        text,
        before,
        after,
        changed,
        evaluations: evaluations.get(),
        radius_range: range,
    })
}
