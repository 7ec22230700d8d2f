//! Capability over a finger's workspace: the figures of [`crate::capability`] at every posture
//! of a grid, for fingers whose moment arms depend on the posture (R(q) through guide sites,
//! [`TendonRouting`]), with the fraction of postures at which a required torque box is
//! feasible and the worst posture. Also the 2D slices of T used for plots. Not for the hot
//! path (it allocates its results).

use crate::capability::{CapabilityError, TorquePolytope, max_joint_torques};
use crate::{MAX_JOINTS, RoutingEval, TendonMap, TendonRouting, TensionBounds};

/// Most postures [`posture_grid`] makes.
pub const MAX_GRID_POSTURES: usize = 1 << 20;

/// A tensor grid over the joint box `limits`: `points` values per joint, evenly spaced ends
/// included (the centre for `points = 1`), joint 0 varying fastest. `None` when the grid
/// would have more than [`MAX_GRID_POSTURES`] postures, `points = 0`, or more than
/// [`MAX_JOINTS`] joints.
pub fn posture_grid(limits: &[[f64; 2]], points: usize) -> Option<Vec<Vec<f64>>> {
    let n = limits.len();
    if points == 0 || n > MAX_JOINTS {
        return None;
    }
    let total = (0..n).try_fold(1usize, |t, _| t.checked_mul(points))?;
    if total > MAX_GRID_POSTURES {
        return None;
    }
    let value = |l: &[f64; 2], s: usize| {
        if points == 1 {
            0.5 * (l[0] + l[1])
        } else {
            l[0] + (l[1] - l[0]) * s as f64 / (points - 1) as f64
        }
    };
    Some(
        (0..total)
            .map(|mut idx| {
                limits
                    .iter()
                    .map(|l| {
                        let s = idx % points;
                        idx /= points;
                        value(l, s)
                    })
                    .collect()
            })
            .collect(),
    )
}

/// The capability of a finger at one posture.
#[derive(Debug, Clone, PartialEq)]
pub struct PostureCapability {
    /// The posture, rad.
    pub posture: Vec<f64>,
    /// `None` where the map is not valid (rank-deficient or not tendon-controllable); the
    /// posture then counts as infeasible.
    pub figures: Option<CapabilityFigures>,
}

/// The capability figures of one tendon map with bounds.
#[derive(Debug, Clone, PartialEq)]
pub struct CapabilityFigures {
    /// [min, max] torque of each joint alone, N·m ([`max_joint_torques`]).
    pub max_torques: Vec<[f64; 2]>,
    /// The capacity margin for the required box, N·m.
    pub margin: f64,
    /// The largest isotropic torque (unweighted), N·m.
    pub isotropic: f64,
    /// Facets of T.
    pub facets: usize,
}

impl CapabilityFigures {
    /// The figures of `map` with `bounds` for the required box [`lo`, `hi`].
    ///
    /// # Errors
    /// A bad box ([`TorquePolytope::capacity_margin`]) or a joint with no torque alone.
    pub fn of(
        map: &TendonMap,
        bounds: &TensionBounds,
        lo: &[f64],
        hi: &[f64],
    ) -> Result<Self, CapabilityError> {
        let n = map.joints();
        let p = TorquePolytope::of(map, bounds);
        let margin = p.capacity_margin(lo, hi)?;
        let isotropic = p.isotropic_torque(None)?;
        let mut max_torques = vec![[0.0; 2]; n];
        max_joint_torques(map, bounds, &mut max_torques)?;
        Ok(Self {
            max_torques,
            margin,
            isotropic,
            facets: p.len(),
        })
    }
}

/// The capability of a posture-dependent finger over a set of postures.
#[derive(Debug, Clone, PartialEq)]
pub struct CapabilitySurvey {
    /// Every posture with its figures, in the order given.
    pub points: Vec<PostureCapability>,
    /// The fraction of the postures at which the required box lies inside T (margin ≥ 0).
    pub feasible_fraction: f64,
    /// The index in [`points`](Self::points) of the smallest margin (an invalid map first).
    pub worst: usize,
    /// [min, max] torque of each joint alone that the finger reaches at every valid posture:
    /// the largest lower end and the smallest upper end over the postures, N·m.
    pub guaranteed_torques: Vec<[f64; 2]>,
    /// The smallest isotropic torque over the valid postures, N·m.
    pub isotropic_min: f64,
}

impl CapabilitySurvey {
    /// Evaluates `routing` into a copy of `map` (a map of the same finger) at every posture
    /// and collects the figures for the required box [`lo`, `hi`].
    ///
    /// # Errors
    /// A bad box, no postures, or a posture of the wrong length.
    pub fn new(
        routing: &TendonRouting,
        map: &TendonMap,
        bounds: &TensionBounds,
        postures: &[Vec<f64>],
        lo: &[f64],
        hi: &[f64],
    ) -> Result<Self, CapabilityError> {
        let n = map.joints();
        // Check the box once, on the given map.
        TorquePolytope::of(map, bounds).capacity_margin(lo, hi)?;
        if postures.is_empty() {
            return Err(CapabilityError::WrongLength {
                what: "postures",
                len: 0,
                expected: n,
            });
        }
        let mut eval = RoutingEval::default();
        let mut local = map.clone();
        let mut points = Vec::with_capacity(postures.len());
        for q in postures {
            if q.len() != n {
                return Err(CapabilityError::WrongLength {
                    what: "posture",
                    len: q.len(),
                    expected: n,
                });
            }
            let figures = match routing.map_at(q, &mut eval, &mut local) {
                Ok(()) => CapabilityFigures::of(&local, bounds, lo, hi).ok(),
                Err(_) => None,
            };
            points.push(PostureCapability {
                posture: q.clone(),
                figures,
            });
        }
        let margin =
            |p: &PostureCapability| p.figures.as_ref().map_or(f64::NEG_INFINITY, |f| f.margin);
        let feasible = points.iter().filter(|p| margin(p) >= 0.0).count();
        let worst = (0..points.len())
            .min_by(|&a, &b| margin(&points[a]).total_cmp(&margin(&points[b])))
            .unwrap_or(0);
        let mut guaranteed = vec![[f64::NEG_INFINITY, f64::INFINITY]; n];
        let mut isotropic_min = f64::INFINITY;
        for f in points.iter().filter_map(|p| p.figures.as_ref()) {
            for (g, t) in guaranteed.iter_mut().zip(&f.max_torques) {
                g[0] = g[0].max(t[0]);
                g[1] = g[1].min(t[1]);
            }
            isotropic_min = isotropic_min.min(f.isotropic);
        }
        Ok(Self {
            feasible_fraction: feasible as f64 / points.len() as f64,
            worst,
            guaranteed_torques: guaranteed,
            isotropic_min,
            points,
        })
    }

    /// The worst posture (smallest margin), rad.
    pub fn worst_posture(&self) -> &[f64] {
        &self.points[self.worst].posture
    }

    /// The smallest margin over the postures, N·m (−∞ if a map was invalid).
    pub fn worst_margin(&self) -> f64 {
        self.points[self.worst]
            .figures
            .as_ref()
            .map_or(f64::NEG_INFINITY, |f| f.margin)
    }
}

/// The slice of T through the plane of joints `i` and `j` with every other joint torque at
/// zero: { (τᵢ, τⱼ) : nₖᵢ τᵢ + nₖⱼ τⱼ ≤ bₖ }, as the polygon's vertices in counter-clockwise
/// order (N·m). Empty when the slice is empty (0 outside T in the other joints' directions)
/// or `i`, `j` are not two different joints.
pub fn slice_polygon(p: &TorquePolytope, i: usize, j: usize) -> Vec<[f64; 2]> {
    let n = p.joints();
    if i >= n || j >= n || i == j {
        return Vec::new();
    }
    let lines: Vec<[f64; 3]> = (0..p.len())
        .map(|k| [p.normal(k)[i], p.normal(k)[j], p.offsets()[k]])
        .collect();
    let scale = lines
        .iter()
        .fold(0.0_f64, |s, l| s.max(l[2].abs()))
        .max(1e-300);
    let tol = 1e-9 * scale;
    let mut pts: Vec<[f64; 2]> = Vec::new();
    for (a, la) in lines.iter().enumerate() {
        for lb in &lines[a + 1..] {
            let det = la[0] * lb[1] - la[1] * lb[0];
            if det.abs() < 1e-12 {
                continue;
            }
            let x = (la[2] * lb[1] - la[1] * lb[2]) / det;
            let y = (la[0] * lb[2] - la[2] * lb[0]) / det;
            if lines.iter().all(|l| l[0] * x + l[1] * y <= l[2] + tol)
                && !pts
                    .iter()
                    .any(|q| (q[0] - x).abs() <= tol && (q[1] - y).abs() <= tol)
            {
                pts.push([x, y]);
            }
        }
    }
    if pts.is_empty() {
        return pts;
    }
    let cx = pts.iter().map(|q| q[0]).sum::<f64>() / pts.len() as f64;
    let cy = pts.iter().map(|q| q[1]).sum::<f64>() / pts.len() as f64;
    pts.sort_by(|a, b| {
        let ta = (a[1] - cy).atan2(a[0] - cx);
        let tb = (b[1] - cy).atan2(b[0] - cx);
        ta.total_cmp(&tb)
    });
    pts
}
