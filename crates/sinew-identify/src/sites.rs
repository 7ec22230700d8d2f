//! Guide-site positions from a logged motion (issue 22, the guided part).
//!
//! A tendon through guide sites (`<sinew:site link xyz>`, `docs/hand-format.md`, "Guide
//! sites") has the excursion e_k(q) = Σ_i R⁰_ik q_i − (l_k(q) − l_k(0))
//! ([`TendonRouting::excursions`]), l_k the length of its path through the sites. Given
//! logged postures q and actuator positions x, [`fit_sites`] fits the sites' coordinates
//! (in each site's link frame, as the file writes them) by weighted nonlinear least squares
//! to the model
//!
//! x_k = e_k(q; sites) [+ c_k] [+ w_k f_k],
//!
//! with, optionally, an offset c_k per tendon and a compliance w_k = 1/k_k per tendon (given
//! the tendon tensions f_k), fitted jointly. Without them, pass the routing excursion
//! y_k = x_k − c_k − f_k/k_k as x.
//!
//! **Observability.** Not every coordinate changes the data: a coordinate along every joint
//! axis (the y of a planar finger) moves no length to first order, a site whose segments all
//! lie within one link cancels out of l(q) − l(0), and turning both ends of a segment across
//! one joint together about its axis changes no length at all. A segment across one joint
//! with ends at distances a and v from the axis has l² = a² + v² − 2av cos(θ + φ): when the
//! file puts both ends at one distance (a = v, as `hands/examples/guided_3dof.urdf` does),
//! moving one end out and the other in changes no length to first order either, so the log
//! determines 2 of the 4 in-plane coordinates of such a segment at the file's sites (and the
//! split between a and v is ambiguous: a and v swapped give the same lengths). The weighted
//! Jacobian's SVD at the file's sites gives the number r of determined directions (singular
//! values above [`SiteFitOptions::rank_tolerance`] times the largest column); a
//! column-pivoted Gram–Schmidt then keeps r coordinates free and holds the others at the
//! file's values, each named ([`Unobservable`]). When that fit still misses the log by more
//! than its noise (reduced χ² beyond [`CHI_SQUARE_SIGMAS`] standard deviations of a model
//! that holds: the true sites break a symmetry of the file's), the held coordinates that the
//! Jacobian at the solution determines are freed and the fit repeated, at most
//! [`MAX_PASSES`] times in all; [`SiteFit::unobservable`] names those still held. The fit is Levenberg–Marquardt with Marquardt's diagonal scaling on
//! the analytic Jacobian: a site p_j on segments with unit vectors u_{j−1} (into it) and u_j
//! (out of it) has ∂l/∂p_j = (u_{j−1} − u_j)ᵀ Rot_j(q) T_j, Rot_j(q) the rotation of its
//! routing frame at q ([`TendonRouting::site_poses`]) and T_j the rotation from its link
//! frame ([`sinew_urdf::Site::frame_transform`]).
//!
//! Standard errors are the square roots of the diagonal of (JᵀJ)⁻¹ σ² at the solution (J
//! unweighted; σ the noise of x, [`SiteFitOptions::sigma`]): valid for Gaussian noise of that
//! σ, independent between samples, and a model that holds. The **assumptions** (not from the
//! paper): one σ for every tendon; taut straight segments between the sites, as the routing
//! models them; postures measured without error.
//!
//! [`write_sites`] rewrites each changed site's `xyz` in the hand file's text and leaves
//! every other byte as it was; fitted coordinates are rounded to 1 nm
//! ([`WRITE_RESOLUTION`]) before the fitted routing is built, so that the written file
//! re-parses to exactly [`SiteFit::routing`].

use nalgebra::{DMatrix, DVector};
use sinew_core::routing::MAX_SITES;
use sinew_core::{RoutingError, RoutingEval, RoutingSite, TendonRouting};
use sinew_urdf::{Finger, Location};

/// The default relative tolerance below which a singular value of the weighted Jacobian
/// counts as zero (an undetermined direction).
pub const DEFAULT_RANK_TOLERANCE: f64 = 1e-7;
/// The default most Levenberg–Marquardt iterations.
pub const DEFAULT_MAX_ITERATIONS: usize = 100;
/// Levenberg–Marquardt stops when an accepted step lowers Σ r² by less than this fraction
/// (MINPACK's default `ftol` is √ε ≈ 1.5 × 10⁻⁸), or when the residual is orthogonal to every
/// free column to 10⁻⁸.
pub const RELATIVE_DECREASE: f64 = 1e-8;
/// Most fits in a row (the first from the file's sites, the next each freeing coordinates
/// the last solution determines).
pub const MAX_PASSES: usize = 4;
/// A fit explains the log when Σ r² / dof ≤ 1 + this × √(2 / dof) (this many standard
/// deviations of the reduced χ² of a model that holds); otherwise held coordinates that the
/// solution determines are freed and the fit repeated.
pub const CHI_SQUARE_SIGMAS: f64 = 5.0;
/// Fitted coordinates are rounded to this, m (1 nm), so that the written file re-parses to
/// the fitted routing exactly.
pub const WRITE_RESOLUTION: f64 = 1e-9;

/// How to fit ([`fit_sites`]).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct SiteFitOptions {
    /// The noise σ of every logged x, m (the weight of the fit and the scale of the standard
    /// errors).
    pub sigma: f64,
    /// Fit an offset c_k per guided tendon jointly.
    pub fit_offsets: bool,
    /// Fit a compliance w_k = 1/k_k per guided tendon jointly (needs the tensions).
    pub fit_compliance: bool,
    /// Singular values of the weighted Jacobian below this times the largest count as zero.
    pub rank_tolerance: f64,
    /// Most Levenberg–Marquardt iterations before [`SiteFitError::NoConvergence`].
    pub max_iterations: usize,
}

impl SiteFitOptions {
    /// Noise σ of x (m); no offsets or compliances fitted (x is the routing excursion);
    /// [`DEFAULT_RANK_TOLERANCE`], [`DEFAULT_MAX_ITERATIONS`].
    pub fn new(sigma: f64) -> Self {
        Self {
            sigma,
            fit_offsets: false,
            fit_compliance: false,
            rank_tolerance: DEFAULT_RANK_TOLERANCE,
            max_iterations: DEFAULT_MAX_ITERATIONS,
        }
    }
}

/// A logged motion: per sample the finger's posture, each tendon's actuator position and,
/// for a compliance fit, each tendon's tension.
#[derive(Debug, Clone, Copy)]
pub struct SiteLog<'a> {
    /// Joint angles q, one row of n per sample, rad.
    pub postures: &'a [Vec<f64>],
    /// Actuator positions x (pulled in positive), one row of n + 1 per sample, m; the
    /// columns of tendons without sites are not used.
    pub excursions: &'a [Vec<f64>],
    /// Tendon tensions f, one row of n + 1 per sample, N: needed with
    /// [`SiteFitOptions::fit_compliance`], otherwise not used.
    pub tensions: Option<&'a [Vec<f64>]>,
}

/// One coordinate of a guide site, as the hand file writes it.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct SiteCoordinate {
    /// The tendon's name.
    pub tendon: String,
    /// The tendon's index (column of R).
    pub tendon_index: usize,
    /// The site's index along the tendon, 0 at the actuator end.
    pub site: usize,
    /// The link it is fixed in.
    pub link: String,
    /// 0, 1, 2 for x, y, z of the link frame.
    pub axis: usize,
}

impl std::fmt::Display for SiteCoordinate {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let axis = ["x", "y", "z"][self.axis.min(2)];
        write!(
            f,
            "{} site {} ({}) {axis}",
            self.tendon, self.site, self.link
        )
    }
}

/// Why a coordinate is not determined by the log.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum UnobservableKind {
    /// The data do not depend on it (to first order): its Jacobian column is zero.
    NoEffect,
    /// Its effect is a combination of the fitted coordinates' (a symmetry, such as turning
    /// both ends of a segment together about the joint axis it crosses).
    Dependent,
}

/// A site coordinate held at the file's value because the log does not determine it.
#[derive(Debug, Clone, PartialEq)]
pub struct Unobservable {
    /// The coordinate.
    pub coordinate: SiteCoordinate,
    /// Why.
    pub kind: UnobservableKind,
}

/// A fitted number with its standard error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// The estimate.
    pub value: f64,
    /// Its standard error (from (JᵀJ)⁻¹ σ²).
    pub std_error: f64,
}

/// One guide site after the fit, in its link's frame.
#[derive(Debug, Clone, PartialEq)]
pub struct FittedSite {
    /// The tendon's index (column of R).
    pub tendon_index: usize,
    /// The site's index along the tendon.
    pub site: usize,
    /// The link it is fixed in.
    pub link: String,
    /// The file's coordinates, m.
    pub file: [f64; 3],
    /// The fitted coordinates (the file's where held), rounded to [`WRITE_RESOLUTION`], m.
    pub fitted: [f64; 3],
    /// The standard error of each fitted coordinate, m; `None` where held.
    pub std_error: [Option<f64>; 3],
}

/// One guided tendon after the fit.
#[derive(Debug, Clone, PartialEq)]
pub struct TendonFit {
    /// The tendon's name.
    pub tendon: String,
    /// Its index (column of R).
    pub tendon_index: usize,
    /// RMS of x − model over the samples, m.
    pub residual_rms: f64,
    /// The offset c_k, m, when fitted.
    pub offset: Option<Estimate>,
    /// The compliance w_k = 1/k_k, m/N, when fitted.
    pub compliance: Option<Estimate>,
}

/// The result of [`fit_sites`].
#[derive(Debug, Clone, PartialEq)]
pub struct SiteFit {
    /// Every site of every guided tendon, tendon by tendon from the actuator end.
    pub sites: Vec<FittedSite>,
    /// Every guided tendon (those with sites), in column order.
    pub tendons: Vec<TendonFit>,
    /// The coordinates held at the file's values.
    pub unobservable: Vec<Unobservable>,
    /// cond of the weighted Jacobian of the free parameters at the solution, each column
    /// scaled to unit length (independent of units): how well the log separates them.
    pub condition: f64,
    /// Σ r² / (residuals − free parameters), r = (x − model)/σ: near 1 when σ is right and
    /// the model holds.
    pub reduced_chi_square: f64,
    /// Levenberg–Marquardt iterations taken.
    pub iterations: usize,
    /// Samples used.
    pub samples: usize,
    routing: TendonRouting,
    xyz: Vec<Vec<[f64; 3]>>,
}

impl SiteFit {
    /// The routing with the fitted sites (the finger's frames and pulley radii).
    pub fn routing(&self) -> &TendonRouting {
        &self.routing
    }

    /// The fitted coordinates of every tendon's sites in their link frames (empty for a
    /// tendon without sites), in the shape [`write_sites`] takes.
    pub fn link_xyz(&self) -> &[Vec<[f64; 3]>] {
        &self.xyz
    }
}

/// Why a site fit or a write-back failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SiteFitError {
    /// The finger has no guide sites (constant moment arms).
    #[error("finger {finger} has no guide sites: there are no site positions to fit")]
    NoSites {
        /// The finger.
        finger: String,
    },
    /// An input has the wrong length.
    #[error("{what}: {} has {len} entries; expected {expected}", row_text(*row))]
    WrongLength {
        /// Which input (`postures`, `excursions`, `tensions`, `sites`).
        what: &'static str,
        /// The row (sample or tendon); `None` for the number of rows itself.
        row: Option<usize>,
        /// Its length.
        len: usize,
        /// The length it must have.
        expected: usize,
    },
    /// An input number is NaN or infinite.
    #[error("{what}: row {row}, column {column} is not finite ({value})")]
    NonFinite {
        /// Which input.
        what: &'static str,
        /// The row (sample or tendon).
        row: usize,
        /// The column (joint, tendon or coordinate).
        column: usize,
        /// The value.
        value: f64,
    },
    /// An option is out of range.
    #[error("option {name} = {value} is out of range: it must be {expected}")]
    BadOption {
        /// The option.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What it must be.
        expected: &'static str,
    },
    /// A compliance fit without tensions.
    #[error("fitting the compliances needs the tendon tensions; none were given")]
    MissingTensions,
    /// No more residuals (samples × guided tendons) than candidate parameters (3 per site,
    /// plus the offsets and compliances fitted), or than free parameters.
    #[error(
        "{samples} samples give {residuals} residuals for {parameters} free parameters: more samples are needed"
    )]
    TooFewSamples {
        /// Samples given.
        samples: usize,
        /// Residuals they give (samples × guided tendons).
        residuals: usize,
        /// Parameters.
        parameters: usize,
    },
    /// An offset or compliance is not determined by the log (e.g. a constant tension).
    #[error("the {parameter} of tendon {tendon} is not determined by the log")]
    Undetermined {
        /// `offset` or `compliance`.
        parameter: &'static str,
        /// The tendon.
        tendon: String,
    },
    /// Levenberg–Marquardt did not converge.
    #[error(
        "the site fit did not converge in {iterations} iterations (weighted residual RMS {rms})"
    )]
    NoConvergence {
        /// Iterations taken.
        iterations: usize,
        /// RMS of the weighted residuals when it stopped.
        rms: f64,
    },
    /// The sites give an invalid routing (e.g. coincident sites).
    #[error("the fitted sites give an invalid routing: {source}")]
    Routing {
        /// What the routing said.
        source: RoutingError,
    },
    /// The text does not hold the finger's site where the hand said it was (another text
    /// than the hand was read from).
    #[error(
        "{location}: the xyz of site {site} of tendon {tendon} is not in the text where the hand read it"
    )]
    TextMismatch {
        /// The tendon.
        tendon: String,
        /// The site.
        site: usize,
        /// The site element in the hand file.
        location: Location,
    },
}

/// "row R", or "the number of rows" for `None` ([`SiteFitError::WrongLength`]).
fn row_text(row: Option<usize>) -> String {
    row.map_or_else(|| "the number of rows".to_owned(), |r| format!("row {r}"))
}

/// The fixed part of a fit: the finger, its guided tendons, the parameter layout, the data.
struct Problem<'a> {
    routing: &'a TendonRouting,
    finger: &'a Finger,
    /// Guided tendons (with sites), in column order.
    guided: Vec<usize>,
    /// Per guided tendon: index of its first site coordinate.
    first: Vec<usize>,
    /// Per site coordinate: (tendon, site, axis).
    coords: Vec<(usize, usize, usize)>,
    q: &'a [Vec<f64>],
    x: &'a [Vec<f64>],
    f: Option<&'a [Vec<f64>]>,
    sigma: f64,
    fit_offsets: bool,
    fit_compliance: bool,
}

impl Problem<'_> {
    fn rows(&self) -> usize {
        self.q.len() * self.guided.len()
    }

    /// Every parameter: site coordinates, then offsets, then compliances.
    fn params(&self) -> usize {
        let k = self.guided.len();
        self.coords.len()
            + if self.fit_offsets { k } else { 0 }
            + if self.fit_compliance { k } else { 0 }
    }

    /// The link-frame coordinates of every tendon's sites for the full parameter vector.
    fn xyz(&self, theta: &[f64]) -> Vec<Vec<[f64; 3]>> {
        let mut xyz: Vec<Vec<[f64; 3]>> = self
            .finger
            .tendons()
            .iter()
            .map(|t| t.sites.iter().map(|s| s.xyz).collect())
            .collect();
        for (i, &(k, j, a)) in self.coords.iter().enumerate() {
            xyz[k][j][a] += theta[i];
        }
        xyz
    }

    /// The routing with sites at `xyz` (link frames).
    fn build(&self, xyz: &[Vec<[f64; 3]>]) -> Result<TendonRouting, SiteFitError> {
        let m = self.routing.tendons();
        let sites: Vec<Vec<RoutingSite>> = (0..m)
            .map(|k| {
                let tendon = &self.finger.tendons()[k];
                self.routing
                    .sites(k)
                    .iter()
                    .zip(&tendon.sites)
                    .zip(&xyz[k])
                    .map(|((rs, s), p)| RoutingSite {
                        frame: rs.frame,
                        point: s.frame_transform.apply(p),
                    })
                    .collect()
            })
            .collect();
        self.routing
            .with_sites(&sites)
            .map_err(|source| SiteFitError::Routing { source })
    }

    /// Weighted residuals r = (model − x)/σ and, if asked, the weighted Jacobian of every
    /// parameter, at the full parameter vector `theta`.
    fn evaluate(
        &self,
        theta: &[f64],
        jacobian: Option<&mut DMatrix<f64>>,
    ) -> Result<DVector<f64>, SiteFitError> {
        self.evaluate_at(&self.xyz(theta), theta, jacobian)
    }

    /// [`evaluate`](Self::evaluate) with the sites at `xyz` (link frames); `theta` gives
    /// the offsets and compliances.
    fn evaluate_at(
        &self,
        xyz: &[Vec<[f64; 3]>],
        theta: &[f64],
        jacobian: Option<&mut DMatrix<f64>>,
    ) -> Result<DVector<f64>, SiteFitError> {
        let routing = self.build(xyz)?;
        let n = routing.joints();
        let kk = self.guided.len();
        let nc = self.coords.len();
        let mut r = DVector::zeros(self.rows());
        let mut eval = RoutingEval::default();
        let mut e = vec![0.0; n + 1];
        let zero = vec![0.0; n];
        let mut pos = [[0.0; 3]; MAX_SITES];
        let mut rot = [[[0.0; 3]; 3]; MAX_SITES];
        // ∂l(0)/∂ξ per coordinate (the reference length's share of ∂e).
        let mut grad0 = vec![0.0; nc];
        let mut grad = vec![0.0; nc];
        let want_j = jacobian.is_some();
        if want_j {
            for (g, &k) in self.guided.iter().enumerate() {
                routing.site_poses(&zero, k, &mut pos, &mut rot);
                self.length_gradient(k, &pos, &rot, &mut grad0[self.first[g]..]);
            }
        }
        let mut jac = jacobian;
        for (s, q) in self.q.iter().enumerate() {
            routing.evaluate(q, &mut eval);
            routing.excursions(&eval, q, &mut e);
            for (g, &k) in self.guided.iter().enumerate() {
                let row = s * kk + g;
                let mut model = e[k];
                if self.fit_offsets {
                    model += theta[nc + g];
                }
                if self.fit_compliance {
                    let w_at = nc + if self.fit_offsets { kk } else { 0 } + g;
                    let f = self.f.map_or(0.0, |f| f[s][k]);
                    model += theta[w_at] * f;
                    if let Some(j) = jac.as_deref_mut() {
                        j[(row, w_at)] = f / self.sigma;
                    }
                }
                r[row] = (model - self.x[s][k]) / self.sigma;
                if let Some(j) = jac.as_deref_mut() {
                    if self.fit_offsets {
                        j[(row, nc + g)] = 1.0 / self.sigma;
                    }
                    routing.site_poses(q, k, &mut pos, &mut rot);
                    let at = self.first[g];
                    self.length_gradient(k, &pos, &rot, &mut grad[at..]);
                    let count = routing.site_count(k) * 3;
                    for c in at..at + count {
                        // e = R⁰q − (l(q) − l(0)).
                        j[(row, c)] = -(grad[c] - grad0[c]) / self.sigma;
                    }
                }
            }
        }
        if r.iter().any(|v| !v.is_finite()) {
            return Err(SiteFitError::NoConvergence {
                iterations: 0,
                rms: f64::INFINITY,
            });
        }
        Ok(r)
    }

    /// ∂l_k/∂ξ for every coordinate of tendon k's sites (link frames) from their world
    /// positions and frame rotations, into `out[..3 · sites]`.
    fn length_gradient(&self, k: usize, pos: &[[f64; 3]], rot: &[[[f64; 3]; 3]], out: &mut [f64]) {
        let sites = &self.finger.tendons()[k].sites;
        let count = sites.len();
        let unit = |a: &[f64; 3], b: &[f64; 3]| {
            let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
            let l = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            if l > 0.0 { d.map(|x| x / l) } else { [0.0; 3] }
        };
        for j in 0..count {
            let mut g = [0.0; 3];
            if j > 0 {
                let u = unit(&pos[j - 1], &pos[j]);
                (0..3).for_each(|a| g[a] += u[a]);
            }
            if j + 1 < count {
                let u = unit(&pos[j], &pos[j + 1]);
                (0..3).for_each(|a| g[a] -= u[a]);
            }
            // gᵀ Rot_j(q) T_j: the derivative along each link-frame axis.
            let t = &sites[j].frame_transform.rotation;
            for a in 0..3 {
                let mut v = 0.0;
                for b in 0..3 {
                    let rt: f64 = (0..3).map(|c| rot[j][b][c] * t[c][a]).sum();
                    v += g[b] * rt;
                }
                out[3 * j + a] = v;
            }
        }
    }
}

fn check_rows(
    what: &'static str,
    rows: &[Vec<f64>],
    count: usize,
    width: usize,
) -> Result<(), SiteFitError> {
    if rows.len() != count {
        return Err(SiteFitError::WrongLength {
            what,
            row: None,
            len: rows.len(),
            expected: count,
        });
    }
    for (row, v) in rows.iter().enumerate() {
        if v.len() != width {
            return Err(SiteFitError::WrongLength {
                what,
                row: Some(row),
                len: v.len(),
                expected: width,
            });
        }
        if let Some(column) = v.iter().position(|x| !x.is_finite()) {
            return Err(SiteFitError::NonFinite {
                what,
                row,
                column,
                value: v[column],
            });
        }
    }
    Ok(())
}

/// Which site coordinates the log determines, given that the parameters `forced` are free:
/// `free[i]` for every parameter, and the held site coordinates named. A forced offset or
/// compliance that the log does not determine is an error; a forced site coordinate is kept.
fn observability(
    p: &Problem<'_>,
    j: &DMatrix<f64>,
    tol: f64,
    forced: &[bool],
) -> Result<(Vec<bool>, Vec<Unobservable>), SiteFitError> {
    let nc = p.coords.len();
    let np = j.ncols();
    let mut free = forced.to_vec();
    let raw_norm: Vec<f64> = (0..np).map(|c| j.column(c).norm()).collect();
    // The scale of "zero": the largest site column.
    let max_norm = raw_norm[..nc].iter().copied().fold(0.0, f64::max);
    // Orthonormal basis of the forced columns.
    let mut basis: Vec<DVector<f64>> = Vec::new();
    for c in (0..np).filter(|&c| forced[c]) {
        let mut v = j.column(c).into_owned();
        for b in &basis {
            let d = b.dot(&v);
            v -= b * d;
        }
        let norm = v.norm();
        if !(norm > tol * raw_norm[c]) || raw_norm[c] == 0.0 {
            if c < nc {
                continue;
            }
            let kk = p.guided.len();
            let (parameter, g) = if p.fit_offsets && c < nc + kk {
                ("offset", c - nc)
            } else {
                ("compliance", c - nc - if p.fit_offsets { kk } else { 0 })
            };
            return Err(SiteFitError::Undetermined {
                parameter,
                tendon: p.finger.tendons()[p.guided[g]].name.clone(),
            });
        }
        basis.push(v / norm);
    }
    // The other site columns with the forced ones projected out.
    let candidates: Vec<usize> = (0..nc).filter(|&c| !forced[c]).collect();
    let mut cols: Vec<DVector<f64>> = candidates
        .iter()
        .map(|&c| {
            let mut v = j.column(c).into_owned();
            for b in &basis {
                let d = b.dot(&v);
                v -= b * d;
            }
            v
        })
        .collect();
    let rank = if cols.is_empty() || max_norm == 0.0 {
        0
    } else {
        let block = DMatrix::from_columns(&cols);
        let s = block.svd(false, false).singular_values;
        s.iter().filter(|&&v| v > tol * max_norm).count()
    };
    // Column-pivoted Gram–Schmidt: free `rank` more columns, the largest remaining first.
    let mut kept = vec![false; cols.len()];
    for _ in 0..rank {
        // Among (nearly) equal norms, the first: symmetric geometry makes exact ties, which
        // rounding must not decide.
        let largest = (0..cols.len())
            .filter(|&i| !kept[i])
            .map(|i| cols[i].norm())
            .fold(0.0, f64::max);
        let Some((best, norm)) = (0..cols.len())
            .filter(|&i| !kept[i])
            .map(|i| (i, cols[i].norm()))
            .find(|&(_, norm)| norm >= (1.0 - 1e-9) * largest)
        else {
            break;
        };
        if !(norm > 0.0) {
            break;
        }
        kept[best] = true;
        let b = &cols[best] / norm;
        for i in 0..cols.len() {
            if !kept[i] {
                let d = b.dot(&cols[i]);
                cols[i] -= &b * d;
            }
        }
    }
    let mut held = Vec::new();
    for (i, &c) in candidates.iter().enumerate() {
        if kept[i] {
            free[c] = true;
            continue;
        }
        let (k, s, a) = p.coords[c];
        let tendon = &p.finger.tendons()[k];
        held.push(Unobservable {
            coordinate: SiteCoordinate {
                tendon: tendon.name.clone(),
                tendon_index: k,
                site: s,
                link: tendon.sites[s].link.clone(),
                axis: a,
            },
            kind: if raw_norm[c] <= tol * max_norm {
                UnobservableKind::NoEffect
            } else {
                UnobservableKind::Dependent
            },
        });
    }
    Ok((free, held))
}

/// Levenberg–Marquardt on the parameters `free` from `theta` (Marquardt's scaling,
/// λ diag(JᵀJ)), at most `max_iterations` iterations. Returns the parameters, Σ r² and the
/// iterations taken; `Err(iterations)` when it did not converge.
fn levenberg_marquardt(
    p: &Problem<'_>,
    mut theta: Vec<f64>,
    free: &[usize],
    max_iterations: usize,
) -> Result<(Vec<f64>, f64, usize), (f64, usize)> {
    let rows = p.rows();
    let np = p.params();
    let mut j_full = DMatrix::zeros(rows, np);
    let Ok(mut r) = p.evaluate(&theta, Some(&mut j_full)) else {
        return Err((f64::INFINITY, 0));
    };
    let mut cost = r.norm_squared();
    let mut lambda = 1e-3;
    let mut iterations = 0;
    loop {
        let j = select(&j_full, free);
        let g = j.tr_mul(&r);
        let h = j.tr_mul(&j);
        // Converged when the residual is (nearly) orthogonal to every free column.
        let cosine = (0..free.len())
            .map(|i| g[i].abs() / (h[(i, i)] * cost).sqrt().max(f64::MIN_POSITIVE))
            .fold(0.0, f64::max);
        if cosine <= 1e-8 || cost == 0.0 {
            return Ok((theta, cost, iterations));
        }
        if iterations >= max_iterations {
            return Err((cost, iterations));
        }
        iterations += 1;
        let mut accepted = None;
        while lambda < 1e16 {
            let mut a = h.clone();
            for i in 0..free.len() {
                a[(i, i)] += lambda * h[(i, i)].max(f64::MIN_POSITIVE);
            }
            let Some(chol) = a.cholesky() else {
                lambda *= 10.0;
                continue;
            };
            let step = chol.solve(&(-&g));
            let mut trial = theta.clone();
            for (i, &c) in free.iter().enumerate() {
                trial[c] += step[i];
            }
            let mut j_trial = DMatrix::zeros(rows, np);
            match p.evaluate(&trial, Some(&mut j_trial)) {
                Ok(r_trial) if r_trial.norm_squared() < cost => {
                    accepted = Some((trial, r_trial, j_trial));
                    lambda = (lambda / 3.0).max(1e-12);
                    break;
                }
                _ => lambda *= 4.0,
            }
        }
        let Some((trial, r_trial, j_trial)) = accepted else {
            // No step lowers the cost: a minimum to machine precision (or residuals a
            // millionth of σ, at rounding), or a failure.
            return if cosine <= 1e-6 || cost <= 1e-12 * rows as f64 {
                Ok((theta, cost, iterations))
            } else {
                Err((cost, iterations))
            };
        };
        let new_cost = r_trial.norm_squared();
        let small = cost - new_cost <= RELATIVE_DECREASE * cost;
        (theta, r, j_full, cost) = (trial, r_trial, j_trial, new_cost);
        if small {
            return Ok((theta, cost, iterations));
        }
    }
}

/// The columns `free` of `j`.
fn select(j: &DMatrix<f64>, free: &[usize]) -> DMatrix<f64> {
    DMatrix::from_fn(j.nrows(), free.len(), |r, c| j[(r, free[c])])
}

/// Fits the guide-site positions of `finger` (and, per [`SiteFitOptions`], an offset and a
/// compliance per guided tendon) to a logged motion, starting from the file's sites; the
/// coordinates the log does not determine are held at the file's values and named. See the
/// module documentation for the model and the method.
///
/// # Errors
/// [`SiteFitError`]: a finger without sites, rows of the wrong length, a non-finite input,
/// an option out of range, no tensions for a compliance fit, too few samples, an undetermined
/// offset or compliance, a routing the fitted sites make invalid, no convergence.
pub fn fit_sites(
    finger: &Finger,
    log: &SiteLog<'_>,
    options: &SiteFitOptions,
) -> Result<SiteFit, SiteFitError> {
    let Some(routing) = finger.routing() else {
        return Err(SiteFitError::NoSites {
            finger: finger.name().to_owned(),
        });
    };
    let n = routing.joints();
    let m = n + 1;
    if !(options.sigma > 0.0 && options.sigma.is_finite()) {
        return Err(SiteFitError::BadOption {
            name: "sigma",
            value: options.sigma,
            expected: "a finite number > 0 (metres)",
        });
    }
    if !(options.rank_tolerance > 0.0 && options.rank_tolerance < 1.0) {
        return Err(SiteFitError::BadOption {
            name: "rank_tolerance",
            value: options.rank_tolerance,
            expected: "in (0, 1)",
        });
    }
    let samples = log.postures.len();
    check_rows("postures", log.postures, samples, n)?;
    check_rows("excursions", log.excursions, samples, m)?;
    let tensions = match (options.fit_compliance, log.tensions) {
        (true, None) => return Err(SiteFitError::MissingTensions),
        (true, Some(f)) => {
            check_rows("tensions", f, samples, m)?;
            Some(f)
        }
        (false, _) => None,
    };
    let guided: Vec<usize> = (0..m).filter(|&k| routing.site_count(k) > 0).collect();
    let mut first = Vec::new();
    let mut coords = Vec::new();
    for &k in &guided {
        first.push(coords.len());
        for s in 0..routing.site_count(k) {
            for a in 0..3 {
                coords.push((k, s, a));
            }
        }
    }
    let p = Problem {
        routing,
        finger,
        guided,
        first,
        coords,
        q: log.postures,
        x: log.excursions,
        f: tensions,
        sigma: options.sigma,
        fit_offsets: options.fit_offsets,
        fit_compliance: options.fit_compliance,
    };
    let rows = p.rows();
    let np = p.params();
    // More residuals than candidate parameters, so that the rank found below is the
    // structure's, not the sample count's.
    if rows <= np {
        return Err(SiteFitError::TooFewSamples {
            samples,
            residuals: rows,
            parameters: np,
        });
    }
    let mut theta = vec![0.0; np];
    let mut j_full = DMatrix::zeros(rows, np);
    p.evaluate(&theta, Some(&mut j_full))?;
    // Fit with the coordinates determined at the file's sites free; then, while the fit
    // misses the log by more than its noise, free any held coordinate the Jacobian at the
    // solution determines (a symmetry of the file's geometry that the fitted one breaks) and
    // fit again.
    let mut free_mask: Vec<bool> = (0..np).map(|i| i >= p.coords.len()).collect();
    let mut unobservable;
    let mut iterations = 0;
    let mut cost = f64::INFINITY;
    let mut pass = 0;
    loop {
        let (mask, held) = observability(&p, &j_full, options.rank_tolerance, &free_mask)?;
        let added = mask != free_mask || pass == 0;
        (free_mask, unobservable) = (mask, held);
        let free: Vec<usize> = (0..np).filter(|&i| free_mask[i]).collect();
        if rows <= free.len() {
            return Err(SiteFitError::TooFewSamples {
                samples,
                residuals: rows,
                parameters: free.len(),
            });
        }
        if !added && pass > 0 {
            break;
        }
        let budget = options.max_iterations.saturating_sub(iterations);
        match levenberg_marquardt(&p, theta, &free, budget) {
            Ok((t, c, its)) => {
                (theta, cost, iterations) = (t, c, iterations + its);
            }
            Err((c, its)) => {
                return Err(SiteFitError::NoConvergence {
                    iterations: iterations + its,
                    rms: (c / rows as f64).sqrt(),
                });
            }
        }
        p.evaluate(&theta, Some(&mut j_full))?;
        pass += 1;
        // The model explains the log to within its noise: free nothing more.
        let dof = (rows - free.len()) as f64;
        if pass >= MAX_PASSES || cost / dof <= 1.0 + CHI_SQUARE_SIGMAS * (2.0 / dof).sqrt() {
            break;
        }
    }
    let free: Vec<usize> = (0..np).filter(|&i| free_mask[i]).collect();
    let rms_w = (cost / rows as f64).sqrt();
    // Round the fitted coordinates for writing, and build the routing from exactly those.
    let nc = p.coords.len();
    let mut xyz = p.xyz(&vec![0.0; np]);
    for (i, &(k, s, a)) in p.coords.iter().enumerate() {
        if free_mask[i] {
            let v = xyz[k][s][a] + theta[i];
            xyz[k][s][a] = (v / WRITE_RESOLUTION).round() * WRITE_RESOLUTION;
        }
    }
    let fitted_routing = p.build(&xyz)?;
    let r = p.evaluate_at(&xyz, &theta, Some(&mut j_full))?;
    let j = select(&j_full, &free);
    let h = j.tr_mul(&j);
    let cov = h
        .clone()
        .cholesky()
        .map(|c| c.inverse())
        .ok_or(SiteFitError::NoConvergence {
            iterations,
            rms: rms_w,
        })?;
    let mut std_error = vec![None; np];
    for (i, &c) in free.iter().enumerate() {
        std_error[c] = Some(cov[(i, i)].max(0.0).sqrt());
    }
    // Condition of the column-normalised Jacobian.
    let scaled = DMatrix::from_fn(j.nrows(), j.ncols(), |row, c| {
        let norm = h[(c, c)].sqrt();
        if norm > 0.0 { j[(row, c)] / norm } else { 0.0 }
    });
    let sv = scaled.svd(false, false).singular_values;
    let condition = if sv.is_empty() {
        1.0
    } else {
        sv.max() / sv.min()
    };
    let kk = p.guided.len();
    let sites = p
        .coords
        .chunks(3)
        .enumerate()
        .map(|(c, chunk)| {
            let (k, s, _) = chunk[0];
            let site = &finger.tendons()[k].sites[s];
            FittedSite {
                tendon_index: k,
                site: s,
                link: site.link.clone(),
                file: site.xyz,
                fitted: xyz[k][s],
                std_error: [0, 1, 2].map(|a| std_error[3 * c + a]),
            }
        })
        .collect();
    let tendons = p
        .guided
        .iter()
        .enumerate()
        .map(|(g, &k)| {
            let ss: f64 = (0..samples).map(|s| r[s * kk + g].powi(2)).sum();
            let estimate = |at: usize| Estimate {
                value: theta[at],
                std_error: std_error[at].unwrap_or(0.0),
            };
            TendonFit {
                tendon: finger.tendons()[k].name.clone(),
                tendon_index: k,
                residual_rms: (ss / samples as f64).sqrt() * options.sigma,
                offset: options.fit_offsets.then(|| estimate(nc + g)),
                compliance: options
                    .fit_compliance
                    .then(|| estimate(nc + if options.fit_offsets { kk } else { 0 } + g)),
            }
        })
        .collect();
    Ok(SiteFit {
        sites,
        tendons,
        unobservable,
        condition,
        reduced_chi_square: r.norm_squared() / (rows - free.len()) as f64,
        iterations,
        samples,
        routing: fitted_routing,
        xyz,
    })
}

/// The whitespace-separated tokens of `s` as byte ranges.
fn tokens(s: &str) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, c) in s.char_indices() {
        match (c.is_whitespace(), start) {
            (false, None) => start = Some(i),
            (true, Some(b)) => {
                out.push(b..i);
                start = None;
            }
            _ => {}
        }
    }
    if let Some(b) = start {
        out.push(b..s.len());
    }
    out
}

/// The hand file's `text` (the text `finger`'s hand was read from) with the `xyz` of every
/// site of every tendon set to `xyz[k][j]` (in the site's link frame, m), every other byte
/// unchanged: a coordinate equal to the file's keeps its text, a changed one is written as
/// the shortest decimal that reads back to it. `xyz` has one entry per tendon and, for each,
/// one per site ([`SiteFit::link_xyz`]). The result is loaded like any hand file: sites
/// that make R(q) invalid somewhere in the joint box (not tendon-controllable, coincident
/// sites) are rejected by the loader, not here.
///
/// # Errors
/// [`SiteFitError::WrongLength`] or [`SiteFitError::NonFinite`] for `xyz`;
/// [`SiteFitError::TextMismatch`] when `text` does not hold a site's `xyz` where the hand
/// read it.
pub fn write_sites(
    text: &str,
    finger: &Finger,
    xyz: &[Vec<[f64; 3]>],
) -> Result<String, SiteFitError> {
    let tendons = finger.tendons();
    if xyz.len() != tendons.len() {
        return Err(SiteFitError::WrongLength {
            what: "sites",
            row: None,
            len: xyz.len(),
            expected: tendons.len(),
        });
    }
    let mut edits: Vec<(std::ops::Range<usize>, String)> = Vec::new();
    for (k, (tendon, new)) in tendons.iter().zip(xyz).enumerate() {
        if new.len() != tendon.sites.len() {
            return Err(SiteFitError::WrongLength {
                what: "sites",
                row: Some(k),
                len: new.len(),
                expected: tendon.sites.len(),
            });
        }
        for (j, (site, p)) in tendon.sites.iter().zip(new).enumerate() {
            if let Some(a) = p.iter().position(|v| !v.is_finite()) {
                return Err(SiteFitError::NonFinite {
                    what: "sites",
                    row: k,
                    column: 3 * j + a,
                    value: p[a],
                });
            }
            let mismatch = || SiteFitError::TextMismatch {
                tendon: tendon.name.clone(),
                site: j,
                location: site.location.clone(),
            };
            let span = site.xyz_span.clone();
            let value = text.get(span.clone()).ok_or_else(mismatch)?;
            let toks = tokens(value);
            let parsed: Vec<Option<f64>> =
                toks.iter().map(|t| value[t.clone()].parse().ok()).collect();
            if toks.len() != 3
                || (0..3).any(|a| parsed[a].map(f64::to_bits) != Some(site.xyz[a].to_bits()))
            {
                return Err(mismatch());
            }
            for a in 0..3 {
                if p[a].to_bits() != site.xyz[a].to_bits() {
                    let t = &toks[a];
                    edits.push((
                        span.start + t.start..span.start + t.end,
                        format!("{}", p[a]),
                    ));
                }
            }
        }
    }
    edits.sort_by_key(|(range, _)| range.start);
    let mut out = String::with_capacity(text.len() + 16 * edits.len());
    let mut at = 0;
    for (range, new) in edits {
        out.push_str(&text[at..range.start]);
        out.push_str(&new);
        at = range.end;
    }
    out.push_str(&text[at..]);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    const GUIDED: &str = include_str!("../../../hands/examples/guided_3dof.urdf");

    /// The analytic Jacobian of every site coordinate, offset and compliance against central
    /// differences (h = 1 µm) on the example finger at scattered postures.
    /// The example with fdp's fifth site on a link fixed to the medial phalanx by a turned
    /// and shifted joint (so that its frame transform is not the identity).
    fn with_fixed_link() -> String {
        let text = GUIDED
            .replacen(
                "  <sinew:finger",
                "  <link name=\"pad\"/>\n  <joint name=\"pad_fix\" type=\"fixed\"><parent \
                 link=\"medial\"/><child link=\"pad\"/><origin xyz=\"0.001 0.0005 0.01\" \
                 rpy=\"0.3 0.2 0.1\"/></joint>\n  <sinew:finger",
                1,
            )
            .replacen(
                "<sinew:site link=\"medial\" xyz=\"0.003 0 0.006\"/>",
                "<sinew:site link=\"pad\" xyz=\"0.002 -0.0005 -0.004\"/>",
                1,
            );
        assert!(text.contains("link=\"pad\" xyz"));
        text
    }

    #[test]
    fn the_analytic_jacobian_matches_central_differences() {
        jacobian_check(GUIDED);
        let text = with_fixed_link();
        let hand = sinew_urdf::Hand::from_str(&text, "fixed.urdf").unwrap();
        let site = &hand.finger("finger").unwrap().tendons()[0].sites[4];
        assert!(site.frame_transform.rotation[0][2].abs() > 0.1);
        jacobian_check(&text);
    }

    fn jacobian_check(text: &str) {
        let hand = sinew_urdf::Hand::from_str(text, "guided_3dof.urdf").unwrap();
        let finger = hand.finger("finger").unwrap();
        let q: Vec<Vec<f64>> = (0..12)
            .map(|s| {
                let t = s as f64 / 11.0;
                vec![-0.2 + 1.1 * t, (3.7 * t).fract(), 0.9 * (5.3 * t).fract()]
            })
            .collect();
        let x = vec![vec![0.0; 4]; q.len()];
        let f: Vec<Vec<f64>> = (0..q.len())
            .map(|s| (0..4).map(|k| 3.0 + (s * 4 + k) as f64).collect())
            .collect();
        let p = Problem {
            routing: finger.routing().unwrap(),
            finger,
            guided: vec![0, 1, 2, 3],
            first: vec![0, 21, 36, 45],
            coords: (0..4)
                .flat_map(|k| {
                    let count = finger.tendons()[k].sites.len();
                    (0..count).flat_map(move |s| (0..3).map(move |a| (k, s, a)))
                })
                .collect(),
            q: &q,
            x: &x,
            f: Some(&f),
            sigma: 1.0,
            fit_offsets: true,
            fit_compliance: true,
        };
        let np = p.params();
        assert_eq!(np, 66 + 8);
        let theta: Vec<f64> = (0..np).map(|i| 1e-4 * ((i * 7) % 5) as f64).collect();
        let mut j = DMatrix::zeros(p.rows(), np);
        p.evaluate(&theta, Some(&mut j)).unwrap();
        let h = 1e-6;
        for c in 0..np {
            let (mut plus, mut minus) = (theta.clone(), theta.clone());
            plus[c] += h;
            minus[c] -= h;
            let rp = p.evaluate(&plus, None).unwrap();
            let rm = p.evaluate(&minus, None).unwrap();
            for r in 0..p.rows() {
                let numeric = (rp[r] - rm[r]) / (2.0 * h);
                assert!(
                    (j[(r, c)] - numeric).abs() < 1e-6 * numeric.abs().max(1.0),
                    "row {r} column {c:?} {:?}: {} vs {numeric}",
                    p.coords.get(c),
                    j[(r, c)]
                );
            }
        }
    }
}
