//! A survey of a posture-dependent finger over its joint box: the range of every moment arm,
//! of the imbalance max a / min a (eq. 11) and of cond(R), and the posture that needs the
//! largest f_max by eq. 9. Built once, when a hand is loaded; not for the hot path.
//!
//! The postures are [`sample_postures`]: the 2ⁿ corners of the joint box, its centre and a
//! deterministic Halton set of min([`HALTON_CAP`], [`HALTON_PER_JOINT`] · n) points.

use crate::{BoundsError, MAX_JOINTS, ModelError, Radii, RoutingEval, TendonMap, TendonRouting};
use crate::{TensionBounds, abs};

/// Halton points per joint in [`sample_postures`].
pub const HALTON_PER_JOINT: usize = 256;
/// Most Halton points in [`sample_postures`].
pub const HALTON_CAP: usize = 4096;

/// The first [`MAX_JOINTS`] primes, the bases of the Halton sequence (one per joint).
const PRIMES: [u64; MAX_JOINTS] = [2, 3, 5, 7, 11, 13, 17, 19];

/// The radical inverse of `i` in base `b`: the digits of `i` mirrored about the point.
fn radical_inverse(mut i: u64, b: u64) -> f64 {
    let mut inv = 1.0 / b as f64;
    let mut out = 0.0;
    while i > 0 {
        out += (i % b) as f64 * inv;
        i /= b;
        inv /= b as f64;
    }
    out
}

/// The postures at which a finger is checked, in this order: the 2ⁿ corners of the box
/// `limits` (joint i at its lower bound when bit i of the corner's index is 0), its centre,
/// then Halton points 1 … min([`HALTON_CAP`], [`HALTON_PER_JOINT`] · n) (bases 2, 3, 5, …;
/// point 0, a corner, is skipped). Deterministic. At most [`MAX_JOINTS`] joints are used.
pub fn sample_postures(limits: &[[f64; 2]]) -> Vec<Vec<f64>> {
    let n = limits.len().min(MAX_JOINTS);
    let limits = &limits[..n];
    let halton = (HALTON_PER_JOINT * n).min(HALTON_CAP);
    let mut out = Vec::with_capacity((1 << n) + 1 + halton);
    for corner in 0..(1usize << n) {
        out.push(
            limits
                .iter()
                .enumerate()
                .map(|(i, l)| if corner >> i & 1 == 0 { l[0] } else { l[1] })
                .collect(),
        );
    }
    out.push(limits.iter().map(|l| 0.5 * (l[0] + l[1])).collect());
    for h in 1..=halton as u64 {
        out.push(
            limits
                .iter()
                .zip(PRIMES)
                .map(|(l, b)| l[0] + (l[1] - l[0]) * radical_inverse(h, b))
                .collect(),
        );
    }
    out
}

/// The condition number σ_max / σ_min of the n × (n + 1) matrix R, from the eigenvalues of
/// the symmetric R Rᵀ (cyclic Jacobi rotations; ∞ when R is singular).
pub fn condition_number(radii: &Radii, n: usize) -> f64 {
    let m = n + 1;
    let mut g = [[0.0; MAX_JOINTS]; MAX_JOINTS];
    for i in 0..n {
        for j in 0..n {
            g[i][j] = (0..m).map(|k| radii[i][k] * radii[j][k]).sum();
        }
    }
    for _sweep in 0..64 {
        let off: f64 = (0..n)
            .flat_map(|i| (0..n).filter(move |&j| j != i).map(move |j| (i, j)))
            .map(|(i, j)| g[i][j] * g[i][j])
            .sum();
        let diag: f64 = (0..n).map(|i| g[i][i] * g[i][i]).sum();
        if off <= 1e-30 * diag {
            break;
        }
        for p in 0..n {
            for q in p + 1..n {
                if g[p][q] == 0.0 {
                    continue;
                }
                let theta = (g[q][q] - g[p][p]) / (2.0 * g[p][q]);
                let t = theta.signum() / (abs(theta) + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..n {
                    let gkp = g[k][p];
                    let gkq = g[k][q];
                    g[k][p] = c * gkp - s * gkq;
                    g[k][q] = s * gkp + c * gkq;
                }
                for k in 0..n {
                    let gpk = g[p][k];
                    let gqk = g[q][k];
                    g[p][k] = c * gpk - s * gqk;
                    g[q][k] = s * gpk + c * gqk;
                }
            }
        }
    }
    let (lo, hi) = (0..n).fold((f64::INFINITY, 0.0_f64), |(lo, hi), i| {
        (lo.min(g[i][i]), hi.max(g[i][i]))
    });
    if lo > 0.0 {
        (hi / lo).sqrt()
    } else {
        f64::INFINITY
    }
}

/// Where a finger's map is not valid: the first sampled posture at which it fails, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct WorkspaceFailure {
    /// The posture, rad.
    pub posture: Vec<f64>,
    /// The core's reason (rank deficiency, a null vector that is not strictly positive, …).
    pub error: ModelError,
}

/// The figures of a posture-dependent finger over sampled postures ([`WorkspaceSurvey::new`]).
/// Lengths in metres, angles in radians.
#[derive(Debug, Clone, PartialEq)]
pub struct WorkspaceSurvey {
    /// The number of postures sampled.
    pub samples: usize,
    /// [min, max] of each moment arm R_ik over the samples: `arm_ranges[i][k]` for joint i
    /// and tendon k, m.
    pub arm_ranges: Vec<Vec<[f64; 2]>>,
    /// [min, max] of the imbalance max a / min a (eq. 11) over the samples.
    pub imbalance_range: [f64; 2],
    /// The posture of the largest imbalance: where eq. 9 asks the most of f_max, rad.
    pub worst_posture: Vec<f64>,
    /// [min, max] of cond(R) = σ_max / σ_min over the samples.
    pub condition_range: [f64; 2],
}

impl WorkspaceSurvey {
    /// Evaluates `routing` at every posture of `postures` into a copy of `map` (a map of the
    /// same finger, whose W is kept if it was given) and collects the figures.
    ///
    /// # Errors
    /// The first posture at which the map is not valid (rank-deficient or not
    /// tendon-controllable), or an empty `postures`.
    pub fn new(
        routing: &TendonRouting,
        map: &TendonMap,
        postures: &[Vec<f64>],
    ) -> Result<Self, WorkspaceFailure> {
        let n = routing.joints();
        let m = n + 1;
        let mut eval = RoutingEval::default();
        let mut map = map.clone();
        let mut arm_ranges = vec![vec![[f64::INFINITY, f64::NEG_INFINITY]; m]; n];
        let mut imbalance_range = [f64::INFINITY, f64::NEG_INFINITY];
        let mut condition_range = [f64::INFINITY, f64::NEG_INFINITY];
        let mut worst_posture = Vec::new();
        for q in postures {
            if q.len() != n {
                return Err(WorkspaceFailure {
                    posture: q.clone(),
                    error: ModelError::WrongPostureLength {
                        len: q.len(),
                        expected: n,
                    },
                });
            }
            if let Err(error) = routing.map_at(q, &mut eval, &mut map) {
                return Err(WorkspaceFailure {
                    posture: q.clone(),
                    error,
                });
            }
            for (i, row) in arm_ranges.iter_mut().enumerate() {
                for (k, range) in row.iter_mut().enumerate() {
                    let r = eval.radii[i][k];
                    range[0] = range[0].min(r);
                    range[1] = range[1].max(r);
                }
            }
            let imbalance = map.imbalance();
            imbalance_range[0] = imbalance_range[0].min(imbalance);
            if imbalance > imbalance_range[1] {
                imbalance_range[1] = imbalance;
                worst_posture.clone_from(q);
            }
            let cond = condition_number(&eval.radii, n);
            condition_range[0] = condition_range[0].min(cond);
            condition_range[1] = condition_range[1].max(cond);
        }
        if postures.is_empty() {
            return Err(WorkspaceFailure {
                posture: Vec::new(),
                error: ModelError::WrongPostureLength {
                    len: 0,
                    expected: n,
                },
            });
        }
        Ok(Self {
            samples: postures.len(),
            arm_ranges,
            imbalance_range,
            worst_posture,
            condition_range,
        })
    }

    /// The smallest f_max for which the scaled solution exists at every sampled posture
    /// (eq. 9 at [`worst_posture`](Self::worst_posture)): f_min · max imbalance.
    pub fn required_f_max(&self, f_min: f64) -> f64 {
        f_min * self.imbalance_range[1]
    }

    /// Checks `bounds` against eq. 9 at the worst sampled posture, with the tolerance of
    /// [`TendonMap::check_bounds`].
    ///
    /// # Errors
    /// [`BoundsError::BelowExistenceBound`] with the worst posture's ratio.
    pub fn check_bounds(&self, bounds: &TensionBounds) -> Result<(), BoundsError> {
        bounds.check_existence(self.imbalance_range[1])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{RoutingFrame, RoutingSite};

    #[test]
    fn samples_are_corners_centre_and_halton_points_in_the_box() {
        let limits = [[-0.5, 1.0], [0.0, 2.0]];
        let s = sample_postures(&limits);
        assert_eq!(s.len(), 4 + 1 + 512);
        assert_eq!(s[0], [-0.5, 0.0]);
        assert_eq!(s[1], [1.0, 0.0]);
        assert_eq!(s[3], [1.0, 2.0]);
        assert_eq!(s[4], [0.25, 1.0]);
        // Halton point 1: 1/2 in base 2, 1/3 in base 3.
        assert!((s[5][0] - 0.25).abs() < 1e-15 && (s[5][1] - 2.0 / 3.0).abs() < 1e-15);
        assert!(
            s.iter()
                .all(|q| (-0.5..=1.0).contains(&q[0]) && (0.0..=2.0).contains(&q[1]))
        );
        assert_eq!(sample_postures(&[[0.0, 1.0]; 8]).len(), 256 + 1 + 2048);
        assert_eq!(sample_postures(&limits), s, "deterministic");
    }

    #[test]
    fn condition_number_matches_known_singular_values() {
        let mut r: Radii = [[0.0; crate::MAX_TENDONS]; MAX_JOINTS];
        r[0][..3].copy_from_slice(&[3.0, 0.0, 0.0]);
        r[1][..3].copy_from_slice(&[0.0, 0.0, 0.5]);
        assert!((condition_number(&r, 2) - 6.0).abs() < 1e-12);
        // A rotated copy has the same singular values.
        let (s, c) = 0.3_f64.sin_cos();
        let mut rot = r;
        for k in 0..3 {
            rot[0][k] = c * r[0][k] - s * r[1][k];
            rot[1][k] = s * r[0][k] + c * r[1][k];
        }
        assert!((condition_number(&rot, 2) - 6.0).abs() < 1e-10);
    }

    /// A one-joint finger: a flexor through two sites on either side of the joint and a
    /// constant-radius extensor pulley. The flexor's arm is d·cos(θ/2)-like and the survey
    /// brackets the arm at the two ends of the box.
    #[test]
    fn survey_brackets_the_arms_and_finds_the_worst_posture() {
        let frame = RoutingFrame {
            parent: None,
            rotation: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            translation: [0.0; 3],
            axis: [0.0, 1.0, 0.0],
            joint: 0,
            multiplier: 1.0,
            offset: 0.0,
        };
        let sites = [
            vec![
                RoutingSite {
                    frame: None,
                    point: [0.005, 0.0, -0.004],
                },
                RoutingSite {
                    frame: Some(0),
                    point: [0.005, 0.0, 0.004],
                },
            ],
            vec![],
        ];
        let routing = TendonRouting::new(&[[0.0, -0.006]], &[frame], &sites).unwrap();
        let mut eval = RoutingEval::default();
        routing.evaluate(&[0.0], &mut eval);
        let map = TendonMap::from_radii(1, &eval.radii, None).unwrap();
        let postures = sample_postures(&[[-0.2, 1.2]]);
        let survey = WorkspaceSurvey::new(&routing, &map, &postures).unwrap();
        assert_eq!(survey.samples, 2 + 1 + 256);
        let arm = |q: f64| {
            let mut e = RoutingEval::default();
            routing.evaluate(&[q], &mut e);
            e.radii[0][0]
        };
        let [lo, hi] = survey.arm_ranges[0][0];
        assert_eq!(lo, arm(-0.2).min(arm(1.2)));
        assert_eq!(hi, arm(-0.2).max(arm(1.2)));
        assert!(hi / lo > 1.3, "the arm varies: {lo} … {hi}");
        assert_eq!(survey.arm_ranges[0][1], [-0.006, -0.006]);
        // One joint: a ∝ (1/r₁, 1/r₂), so the worst imbalance is at the arm farthest from 6 mm.
        let worst = survey.worst_posture[0];
        let imb = |r: f64| (r / 0.006).max(0.006 / r);
        assert!((survey.imbalance_range[1] - imb(arm(worst))).abs() < 1e-12);
        assert!(
            postures
                .iter()
                .all(|q| imb(arm(q[0])) <= imb(arm(worst)) + 1e-12)
        );
        assert!(survey.condition_range == [1.0, 1.0]);
        let bounds = TensionBounds::new(5.0, 5.0 * survey.imbalance_range[1]).unwrap();
        assert!(survey.check_bounds(&bounds).is_ok());
        let tight = TensionBounds::new(5.0, 0.99 * 5.0 * survey.imbalance_range[1]).unwrap();
        assert!(matches!(
            survey.check_bounds(&tight),
            Err(BoundsError::BelowExistenceBound { .. })
        ));
        // Past the coincidence of the two sites the flexor pushes: refused, with the posture.
        let bad = WorkspaceSurvey::new(&routing, &map, &sample_postures(&[[0.0, 2.5]]));
        let failure = bad.unwrap_err();
        assert_eq!(failure.posture, [2.5]);
    }
}
