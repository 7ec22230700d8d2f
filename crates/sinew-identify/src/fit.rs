//! The fit of a pulley finger's parameters to a log (see the crate docs for the model).

use std::fmt;
use std::str::FromStr;

use nalgebra::{DMatrix, DVector, Vector3};
use sinew_core::UnknownName;
use sinew_sim::{Kinematics, PlantOptions, TensionGauge};
use sinew_urdf::{Finger, Hand};

use crate::log::Log;

/// One kind of parameter `identify` can fit (`--fit` names them, comma-separated).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Quantity {
    /// The moment arms R (pulley radii), the entries the file routes.
    Radii,
    /// Guide-site positions of guided tendons.
    Sites,
    /// Tendon stiffness k_k.
    Stiffness,
    /// Tension-gauge offsets o_k.
    Offsets,
    /// Conduit friction μ_k (capstan, with the file's wrap angle Θ_k).
    Friction,
}

impl Quantity {
    /// Every quantity, in the order they are listed.
    pub const ALL: [Quantity; 5] = [
        Quantity::Radii,
        Quantity::Sites,
        Quantity::Stiffness,
        Quantity::Offsets,
        Quantity::Friction,
    ];
    /// Its name (as `--fit` spells it).
    pub fn name(self) -> &'static str {
        match self {
            Quantity::Radii => "radii",
            Quantity::Sites => "sites",
            Quantity::Stiffness => "stiffness",
            Quantity::Offsets => "offsets",
            Quantity::Friction => "friction",
        }
    }
}

/// The names of [`Quantity::ALL`].
const QUANTITY_NAMES: [&str; 5] = ["radii", "sites", "stiffness", "offsets", "friction"];

impl fmt::Display for Quantity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Quantity {
    type Err = UnknownName;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Quantity::ALL
            .into_iter()
            .find(|q| q.name() == s)
            .ok_or(UnknownName::new("quantity to fit", &QUANTITY_NAMES))
    }
}

/// The set of quantities to fit. Parsed from and displayed as a comma-separated list
/// (`radii,stiffness`); the default is every quantity that applies to the finger.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FitSet {
    bits: u8,
}

impl FitSet {
    /// Every quantity.
    pub fn all() -> Self {
        Self { bits: 0x1f }
    }
    /// No quantity.
    pub fn none() -> Self {
        Self { bits: 0 }
    }
    fn bit(q: Quantity) -> u8 {
        1 << Quantity::ALL.iter().position(|&x| x == q).unwrap_or(0)
    }
    /// This set with `q` added.
    pub fn with(self, q: Quantity) -> Self {
        Self {
            bits: self.bits | Self::bit(q),
        }
    }
    /// This set without `q`.
    pub fn without(self, q: Quantity) -> Self {
        Self {
            bits: self.bits & !Self::bit(q),
        }
    }
    /// Whether `q` is in the set.
    pub fn contains(self, q: Quantity) -> bool {
        self.bits & Self::bit(q) != 0
    }
    /// The quantities in the set.
    pub fn iter(self) -> impl Iterator<Item = Quantity> {
        Quantity::ALL.into_iter().filter(move |&q| self.contains(q))
    }
}

impl Default for FitSet {
    fn default() -> Self {
        Self::all()
    }
}

impl fmt::Display for FitSet {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let names: Vec<&str> = self.iter().map(Quantity::name).collect();
        f.write_str(&names.join(","))
    }
}

impl FromStr for FitSet {
    type Err = UnknownName;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let mut set = FitSet::none();
        for part in s.split(',').map(str::trim).filter(|p| !p.is_empty()) {
            set = set.with(part.parse()?);
        }
        Ok(set)
    }
}

/// How to fit.
#[derive(Debug, Clone, PartialEq)]
pub struct IdentifyOptions {
    /// What to fit (default: everything that applies).
    pub fit: FitSet,
    /// Gravity in the hand's root frame, m/s², for the torque balance of the offsets
    /// (default: sinew-sim's, (0, 0, −g₀)).
    pub gravity: [f64; 3],
    /// Where the gauges sit; `None`: as the hand file says for the finger, else the actuator
    /// side. Friction is observable only with the gauges on the actuator side.
    pub tension_gauge: Option<TensionGauge>,
    /// Whether the conduits have friction when friction is not fitted: the file's
    /// (`conduit_friction` and `wrap_angle`, or their defaults) if true, none if false.
    pub conduit_friction: bool,
    /// Presliding distance s₀ of the conduit friction model, m (ASSUMPTION: sinew-sim's
    /// default, [`sinew_sim::conduit::DEFAULT_PRESLIDING`]).
    pub presliding: f64,
    /// A row is quasi-static when every joint speed stays below this, rad/s, for
    /// [`quasi_static_window`](Self::quasi_static_window) either side (ASSUMPTION).
    pub quasi_static_speed: f64,
    /// Half-width of that window, s (ASSUMPTION).
    pub quasi_static_window: f64,
    /// The largest standard error, N, of an offset combination that counts as determined;
    /// combinations the log knows worse are reported as unobservable (ASSUMPTION: half the
    /// 0.1 N accuracy asked of the offsets).
    pub offset_resolution: f64,
}

impl Default for IdentifyOptions {
    fn default() -> Self {
        Self {
            fit: FitSet::all(),
            gravity: PlantOptions::default().gravity,
            tension_gauge: None,
            conduit_friction: true,
            presliding: sinew_sim::conduit::DEFAULT_PRESLIDING,
            quasi_static_speed: 0.02,
            quasi_static_window: 0.02,
            offset_resolution: 0.05,
        }
    }
}

/// Why a finger cannot be identified from a log.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum IdentifyError {
    /// No finger of that name.
    #[error("the hand has no finger `{name}`")]
    NoFinger {
        /// The name asked for.
        name: String,
    },
    /// The finger has guide sites but `sites` is not in the fit set (its excursions cannot
    /// be modelled without fitting them).
    #[error(
        "finger `{finger}` has tendons through guide sites: add `sites` to the quantities to fit"
    )]
    GuidedNeedsSites {
        /// The finger.
        finger: String,
    },
    /// The guide-site fit failed.
    #[error("the guide-site fit: {0}")]
    Sites(#[from] crate::sites::SiteFitError),
    /// The log's shape does not match the finger.
    #[error("the log has {found} {what} per row; finger `{finger}` has {expected}")]
    Shape {
        /// The finger.
        finger: String,
        /// `joints` or `tendons`.
        what: &'static str,
        /// In the log.
        found: usize,
        /// In the finger.
        expected: usize,
    },
    /// The plant model (for the gravity torque) cannot be built.
    #[error("the plant of finger `{finger}`: {source}")]
    Plant {
        /// The finger.
        finger: String,
        /// Why.
        #[source]
        source: sinew_sim::HandSimError,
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
    /// A tendon's regression has not a single parameter left to fit.
    #[error("nothing to fit for tendon `{tendon}` with --fit {fit}")]
    NothingToFit {
        /// The tendon.
        tendon: String,
        /// The set asked for.
        fit: FitSet,
    },
    /// Residual series ([`crate::excursion_residuals`]) are computed for pulley fingers only.
    #[error(
        "finger `{finger}` has guide sites: residual series are computed for pulley fingers only (the sites fit reports each guided tendon's residual RMS)"
    )]
    GuidedResiduals {
        /// The finger.
        finger: String,
    },
}

/// An estimate with its standard error and the hand file's value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// The identified value (the file's where [`determined`](Self::determined) is false).
    pub value: f64,
    /// Its standard error (1σ); 0 when not fitted.
    pub std_error: f64,
    /// The hand file's value.
    pub file: f64,
    /// Whether the log determined it (false: not fitted, or not excited; then `value` is
    /// the file's).
    pub determined: bool,
}

impl Estimate {
    fn fixed(file: f64) -> Self {
        Self {
            value: file,
            std_error: 0.0,
            file,
            determined: false,
        }
    }
}

/// The fit of one tendon's excursion equation,
/// x_k = c_k + Σ_i R_ik q_i + (f_k − o_k) e^{−β_k w_k} / k_k.
#[derive(Debug, Clone, PartialEq)]
pub struct TendonFit {
    /// The tendon's name.
    pub name: String,
    /// R_ik for each joint i, m; `None` where the file does not route the tendon over the
    /// joint (a structural zero, kept).
    pub radii: Vec<Option<Estimate>>,
    /// Stiffness k_k, N/m.
    pub stiffness: Estimate,
    /// Conduit friction μ_k (β_k = μ_k Θ_k with the file's wrap angle Θ_k).
    pub friction: Estimate,
    /// The file's (or the default) wrap angle Θ_k, rad.
    pub wrap_angle: f64,
    /// The constant c_k (actuator position at q = 0 with a slack tendon), m.
    pub excursion_offset: Estimate,
    /// RMS of the residual of the excursion equation, m.
    pub residual_rms: f64,
    /// Condition number of the regression with every column scaled to unit norm: large
    /// (≳ 10⁴) means some combination of the parameters is barely excited.
    pub condition: f64,
}

/// The gauge offsets from the torque balance R D (f − o) = g(q) at quasi-static rows (D the
/// conduit's e^{−βw}; g the gravity torque of the file's masses).
#[derive(Debug, Clone, PartialEq)]
pub struct OffsetFit {
    /// o_k per tendon, N: the gauge's offset, the file's `gauge_offset` ([`Estimate::file`])
    /// plus what the log, read through it, left over; the leftover is the minimum-norm
    /// solution (no component along [`unobservable`](Self::unobservable)).
    pub value: Vec<Estimate>,
    /// Unit vectors of the offset combinations the log cannot determine (with constant
    /// friction states: the null vector of R scaled by D⁻¹, i.e. internal tension at rest).
    pub unobservable: Vec<Vec<f64>>,
    /// Each joint's Coulomb friction F_i, N·m, fitted alongside (a creeping joint is held by
    /// −F_i tanh(q̇_i / ω_f)); not written to the file.
    pub joint_friction: Vec<Estimate>,
    /// Quasi-static rows used.
    pub rows: usize,
    /// RMS of the torque-balance residual, N·m.
    pub residual_rms: f64,
}

impl OffsetFit {
    /// `o` with its components along [`unobservable`](Self::unobservable) removed: the part of
    /// a vector of offsets that the log determines (compare estimates and truths with it).
    pub fn observable_part(&self, o: &[f64]) -> Vec<f64> {
        let mut v = o.to_vec();
        for u in &self.unobservable {
            let d: f64 = v.iter().zip(u).map(|(a, b)| a * b).sum();
            for (a, b) in v.iter_mut().zip(u) {
                *a -= d * b;
            }
        }
        v
    }
}

/// What `identify` found for one finger.
#[derive(Debug, Clone, PartialEq)]
pub struct Identification {
    /// The finger.
    pub finger: String,
    /// Its joints, in order.
    pub joints: Vec<String>,
    /// What was fitted.
    pub fit: FitSet,
    /// Where the gauges sat.
    pub tension_gauge: TensionGauge,
    /// One fit per tendon, in the file's order.
    pub tendons: Vec<TendonFit>,
    /// The offsets, when fitted.
    pub offsets: Option<OffsetFit>,
    /// The largest condition number of the tendons' regressions.
    pub condition: f64,
    /// The parameters the log cannot determine, named (`radius index_t1@index_yaw`,
    /// `stiffness index_t1`, `offset combination (…)`, …); their values stay the file's.
    pub undetermined: Vec<String>,
    /// Warnings (weak excitation, too few quasi-static rows, …).
    pub warnings: Vec<String>,
    /// Rows of the log used.
    pub rows: usize,
    /// The guide-site fit of a guided finger ([`crate::sites`]).
    pub sites: Option<crate::sites::SiteFit>,
}

impl Identification {
    /// R as identified, one row per joint, m.
    pub fn radii(&self) -> Vec<Vec<f64>> {
        (0..self.joints.len())
            .map(|i| {
                (self.tendons.iter())
                    .map(|t| t.radii[i].map_or(0.0, |e| e.value))
                    .collect()
            })
            .collect()
    }
    /// Stiffness per tendon as identified, N/m.
    pub fn stiffness(&self) -> Vec<f64> {
        self.tendons.iter().map(|t| t.stiffness.value).collect()
    }
    /// Conduit friction μ per tendon as identified.
    pub fn friction(&self) -> Vec<f64> {
        self.tendons.iter().map(|t| t.friction.value).collect()
    }
    /// Gauge offsets per tendon, N (zeros when not fitted).
    pub fn offsets(&self) -> Vec<f64> {
        self.offsets.as_ref().map_or_else(
            || vec![0.0; self.tendons.len()],
            |o| o.value.iter().map(|e| e.value).collect(),
        )
    }
}

/// Least squares of `a x ≈ b` with the columns scaled to unit norm: the solution, the
/// residual sum of squares, (AᵀA)⁻¹ (unscaled), the scaled singular values and right
/// singular vectors (rows of Vᵀ).
struct Lsq {
    x: Vec<f64>,
    rss: f64,
    inv: DMatrix<f64>,
    singular: Vec<f64>,
    vt: DMatrix<f64>,
}

/// Singular values below this fraction of the largest count as zero (a parameter the data
/// cannot determine).
const RANK_TOLERANCE: f64 = 1e-7;

fn lsq(a: &DMatrix<f64>, b: &DVector<f64>) -> Lsq {
    let p = a.ncols();
    let scale: Vec<f64> = (0..p)
        .map(|j| {
            let s = a.column(j).norm();
            if s > 0.0 { s } else { 1.0 }
        })
        .collect();
    let mut an = a.clone();
    for j in 0..p {
        an.column_mut(j).unscale_mut(scale[j]);
    }
    let svd = an.svd(true, true);
    let smax = svd.singular_values.max();
    let tol = smax * RANK_TOLERANCE;
    let (u, vt) = (
        svd.u.clone().unwrap_or_default(),
        svd.v_t.clone().unwrap_or_default(),
    );
    let mut xs = DVector::zeros(p);
    let mut inv = DMatrix::zeros(p, p);
    for (i, &s) in svd.singular_values.iter().enumerate() {
        if s > tol {
            let c = u.column(i).dot(b) / s;
            xs += vt.row(i).transpose() * c;
            let v = vt.row(i).transpose();
            inv += &v * v.transpose() / (s * s);
        }
    }
    let x: Vec<f64> = (0..p).map(|j| xs[j] / scale[j]).collect();
    for i in 0..p {
        for j in 0..p {
            inv[(i, j)] /= scale[i] * scale[j];
        }
    }
    let r = b - a * DVector::from_column_slice(&x);
    Lsq {
        x,
        rss: r.norm_squared(),
        inv,
        singular: svd.singular_values.iter().copied().collect(),
        vt,
    }
}

/// σ of white noise on a smooth signal, from its second differences (robust: the median of
/// their magnitudes).
fn noise_of(v: &[f64]) -> f64 {
    if v.len() < 3 {
        return 0.0;
    }
    let mut d: Vec<f64> = v
        .windows(3)
        .map(|w| (w[2] - 2.0 * w[1] + w[0]).abs())
        .collect();
    d.sort_by(f64::total_cmp);
    1.4826 * d[d.len() / 2] / 6f64.sqrt()
}

/// The normalised friction state w ∈ [−1, 1] of a conduit along the log: the sliding
/// coordinate s = ½ (x + e) (the simulator's conduit speed ½ (ẋ + ė), integrated) through a
/// play operator of half-width 3σ (σ its noise) and then the Dahl model of
/// `sinew_sim::conduit` with μ_s = μ_c: w⁺ = (w + Δs/s₀) / (1 + |Δs|/s₀), from w = 0.
fn friction_state(s: &[f64], presliding: f64) -> Vec<f64> {
    let band = 3.0 * noise_of(s);
    let mut w = 0.0;
    let mut played = s.first().copied().unwrap_or(0.0);
    let mut out = Vec::with_capacity(s.len());
    for &v in s {
        let next = played.clamp(v - band, v + band);
        let ds = next - played;
        played = next;
        w = (w + ds / presliding) / (1.0 + ds.abs() / presliding);
        out.push(w);
    }
    out
}

/// The tendon-level data of a pulley finger shared by the fits.
pub(crate) struct Data<'a> {
    pub(crate) log: &'a Log,
    pub(crate) n: usize,
    pub(crate) m: usize,
}

/// One tendon's fit at friction β: the linear solution and what it is made of.
struct TendonSolve {
    lsq: Lsq,
    /// Column names of the regression.
    columns: Vec<Column>,
    /// The regression matrix (for the Jacobian).
    a: DMatrix<f64>,
    rows: usize,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Column {
    Constant,
    Radius(usize),
    Compliance,
}

/// What one tendon's regression holds fixed and what it fits.
struct TendonSetup {
    k: usize,
    fit_radii: Vec<usize>,
    fixed_radii: Vec<(usize, f64)>,
    fit_compliance: bool,
    compliance: f64,
    offset: f64,
}

fn solve_tendon(d: &Data<'_>, s: &TendonSetup, beta: f64, w: &[f64]) -> TendonSolve {
    let rows = d.log.len();
    let mut columns = vec![Column::Constant];
    columns.extend(s.fit_radii.iter().map(|&i| Column::Radius(i)));
    if s.fit_compliance {
        columns.push(Column::Compliance);
    }
    let p = columns.len();
    let mut a = DMatrix::zeros(rows, p);
    let mut b = DVector::zeros(rows);
    for r in 0..rows {
        let g = (d.log.f[r][s.k] - s.offset) * (-beta * w[r]).exp();
        let mut y = d.log.x[r][s.k];
        for &(i, v) in &s.fixed_radii {
            y -= v * d.log.q[r][i];
        }
        if !s.fit_compliance {
            y -= g * s.compliance;
        }
        for (j, c) in columns.iter().enumerate() {
            a[(r, j)] = match *c {
                Column::Constant => 1.0,
                Column::Radius(i) => d.log.q[r][i],
                Column::Compliance => g,
            };
        }
        b[r] = y;
    }
    TendonSolve {
        lsq: lsq(&a, &b),
        columns,
        a,
        rows,
    }
}

/// Minimises `f` over [lo, hi]: a grid of 24 points, then golden-section search around the
/// best.
fn minimise(f: impl Fn(f64) -> f64, lo: f64, hi: f64) -> f64 {
    const GRID: usize = 24;
    let h = (hi - lo) / GRID as f64;
    let best = (0..=GRID)
        .map(|i| lo + h * i as f64)
        .map(|x| (x, f(x)))
        .fold((lo, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
    let (mut a, mut b) = ((best.0 - h).max(lo), (best.0 + h).min(hi));
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut c, mut e) = (b - g * (b - a), a + g * (b - a));
    let (mut fc, mut fe) = (f(c), f(e));
    for _ in 0..40 {
        if fc < fe {
            b = e;
            e = c;
            fe = fc;
            c = b - g * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = e;
            fc = fe;
            e = a + g * (b - a);
            fe = f(e);
        }
    }
    let x = 0.5 * (a + b);
    if f(x) <= best.1 { x } else { best.0 }
}

/// The most log rows the guide-site fit uses (ASSUMPTION: enough for every coordinate it can
/// determine; rows are taken evenly spaced).
const GUIDED_ROWS: usize = 2000;

/// The largest friction β = μΘ searched, dimensionless (a tension ratio of e³ ≈ 20).
const MAX_BETA: f64 = 3.0;

/// The gravity torque g(q) of a finger's links at each row (the joint torque that holds the
/// finger still), N·m.
fn gravity_torques(
    hand: &Hand,
    finger: &Finger,
    log: &Log,
    gravity: [f64; 3],
) -> Result<Vec<Vec<f64>>, IdentifyError> {
    let plant = PlantOptions {
        gravity,
        ..PlantOptions::default()
    };
    let model = sinew_sim::HandModel::from_hand_fingers(hand, &[finger.name()], &plant).map_err(
        |source| IdentifyError::Plant {
            finger: finger.name().to_string(),
            source,
        },
    )?;
    let fm = &model.fingers()[0];
    let g = model.gravity(0).copied().unwrap_or_else(Vector3::zeros);
    let chain = fm.chain();
    let n = finger.joints().len();
    let mut kin = Kinematics::new();
    let zero = vec![0.0; n];
    let mut h = [0.0; sinew_sim::MAX_ACTUATED];
    Ok(log
        .q
        .iter()
        .map(|q| {
            kin.update(chain, q, &zero);
            kin.bias(chain, &g, &mut h);
            h[..n].to_vec()
        })
        .collect())
}

/// [`IdentifyError::Shape`] unless every row of `log` has one angle per joint of `f` and one
/// tension and position per tendon.
pub(crate) fn check_shape(f: &Finger, log: &Log) -> Result<(), IdentifyError> {
    let (n, m) = (f.joints().len(), f.tendons().len());
    let shape = |what, found, expected| IdentifyError::Shape {
        finger: f.name().to_string(),
        what,
        found,
        expected,
    };
    if let Some(r) = log.q.iter().find(|r| r.len() != n) {
        return Err(shape("joints", r.len(), n));
    }
    if let Some(r) = (log.f.iter().chain(&log.x)).find(|r| r.len() != m) {
        return Err(shape("tendons", r.len(), m));
    }
    Ok(())
}

/// Identifies finger `finger` of `hand` from `log` (see the crate docs).
///
/// # Errors
/// [`IdentifyError`]: no such finger, a guided finger, a log of the wrong shape, a plant
/// that cannot be built, a bad option, or nothing left to fit.
pub fn identify(
    hand: &Hand,
    finger: &str,
    log: &Log,
    options: &IdentifyOptions,
) -> Result<Identification, IdentifyError> {
    let f = hand.finger(finger).ok_or_else(|| IdentifyError::NoFinger {
        name: finger.to_string(),
    })?;
    for (name, v, ok) in [
        ("presliding", options.presliding, options.presliding > 0.0),
        (
            "quasi_static_speed",
            options.quasi_static_speed,
            options.quasi_static_speed > 0.0,
        ),
        (
            "quasi_static_window",
            options.quasi_static_window,
            options.quasi_static_window >= 0.0,
        ),
        (
            "offset_resolution",
            options.offset_resolution,
            options.offset_resolution > 0.0,
        ),
    ] {
        if !ok || !v.is_finite() {
            return Err(IdentifyError::BadOption {
                name,
                value: v,
                expected: "finite and > 0 (the window ≥ 0)",
            });
        }
    }
    let (n, m) = (f.joints().len(), f.tendons().len());
    check_shape(f, log)?;
    let gauge = options
        .tension_gauge
        .or(f.tension_gauge())
        .unwrap_or_default();
    let mut fit = if f.posture_dependent() {
        options.fit
    } else {
        options.fit.without(Quantity::Sites)
    };
    let mut warnings = Vec::new();
    let mut undetermined = Vec::new();
    if fit.contains(Quantity::Friction) && gauge == TensionGauge::Finger {
        fit = fit.without(Quantity::Friction);
        warnings.push(
            "friction is not observable with the gauges on the finger side of the conduits; not fitted"
                .to_string(),
        );
    }
    let rows = log.len();
    let data = Data { log, n, m };
    let map = f.map();
    let file_radii: Vec<Vec<f64>> = (0..n).map(|i| map.radii(i).to_vec()).collect();
    let file_beta: Vec<f64> = f
        .tendons()
        .iter()
        .map(|t| {
            if !options.conduit_friction || gauge == TensionGauge::Finger {
                0.0
            } else {
                sinew_sim::ConduitParams::of_tendon(t).coulomb * t.wrap_angle_or_default()
            }
        })
        .collect();
    if f.posture_dependent() {
        return identify_guided(f, &data, fit, gauge, &file_beta, warnings);
    }
    let mut radii = file_radii.clone();
    let mut beta = file_beta.clone();
    let mut offsets = vec![0.0; m];
    let mut fits: Vec<TendonFit> = Vec::new();
    let mut offset_fit = None;
    let gravity = if fit.contains(Quantity::Offsets) {
        Some(gravity_torques(hand, f, log, options.gravity)?)
    } else {
        None
    };
    // Alternate: the tendons' excursion fits (R, k, β given o), then the offsets (o given R,
    // β); three passes settle both to well below their standard errors.
    let passes = if fit.contains(Quantity::Offsets) {
        3
    } else {
        1
    };
    for pass in 0..passes {
        let last = pass + 1 == passes;
        let states = friction_states(&data, &radii, options.presliding);
        fits.clear();
        for k in 0..m {
            let tf = fit_tendon(
                &data,
                f,
                k,
                fit,
                &file_radii,
                file_beta[k],
                offsets[k],
                &states[k],
                last.then_some(&mut undetermined),
            )?;
            for i in 0..n {
                if let Some(e) = tf.radii[i] {
                    radii[i][k] = e.value;
                }
            }
            beta[k] = tf.friction.value * tf.wrap_angle;
            fits.push(tf);
        }
        if let Some(g) = &gravity {
            let of = fit_offsets(
                &data,
                options,
                &radii,
                &beta,
                &states,
                g,
                f.joint_limits(),
                &mut warnings,
            );
            offsets = of.value.iter().map(|e| e.value).collect();
            offset_fit = Some(of);
        }
    }
    // The log's tensions are the readings with the file's `gauge_offset`s taken out (what
    // sinew's loops read and log): the fit found what is left, the gauge's offset is the sum.
    if let Some(of) = &mut offset_fit {
        for (e, t) in of.value.iter_mut().zip(f.tendons()) {
            e.file = t.gauge_offset_or_default();
            e.value += e.file;
        }
    }
    if let Some(of) = &offset_fit {
        for u in &of.unobservable {
            let names: Vec<String> = (f.tendons().iter().zip(u))
                .map(|(t, v)| format!("{v:+.3} {}", t.name()))
                .collect();
            undetermined.push(format!("offset combination ({})", names.join(", ")));
        }
        if of.rows == 0 {
            undetermined.push("offsets (no quasi-static rows)".to_string());
        }
    }
    warnings.dedup();
    let condition = fits.iter().map(|t| t.condition).fold(0.0, f64::max);
    if condition > 1e4 {
        warnings.push(format!(
            "condition number {condition:.3e}: the log barely excites some parameters (see their standard errors)"
        ));
    }
    Ok(Identification {
        finger: finger.to_string(),
        joints: f.joints().to_vec(),
        fit,
        tension_gauge: gauge,
        tendons: fits,
        offsets: offset_fit,
        condition,
        undetermined,
        warnings,
        rows,
        sites: None,
    })
}

/// A guided finger: the guide sites, each guided tendon's excursion offset and (with
/// `stiffness` in the set) its compliance by [`crate::sites::fit_sites`], on the tensions the
/// finger side sees with the file's conduit friction; tendons without sites as on a pulley
/// finger. Friction and offsets are not fitted for guided fingers (warnings say so).
fn identify_guided(
    f: &Finger,
    d: &Data<'_>,
    fit: FitSet,
    gauge: TensionGauge,
    file_beta: &[f64],
    mut warnings: Vec<String>,
) -> Result<Identification, IdentifyError> {
    use crate::sites::{SiteFitOptions, SiteLog, fit_sites};
    if !fit.contains(Quantity::Sites) {
        return Err(IdentifyError::GuidedNeedsSites {
            finger: f.name().to_string(),
        });
    }
    let Some(routing) = f.routing() else {
        return Err(IdentifyError::GuidedNeedsSites {
            finger: f.name().to_string(),
        });
    };
    let (n, m) = (d.n, d.m);
    let mut fit = fit;
    for (q, why) in [
        (
            Quantity::Friction,
            "conduit friction is not fitted for guided fingers; the file's is used",
        ),
        (
            Quantity::Offsets,
            "gauge offsets are not fitted for guided fingers (the torque balance with R(q) is not implemented)",
        ),
    ] {
        if fit.contains(q) {
            fit = fit.without(q);
            warnings.push(why.to_string());
        }
    }
    let pulley: Vec<Vec<f64>> = (0..n)
        .map(|i| routing.pulley_radii()[i][..m].to_vec())
        .collect();
    // Finger-side tensions with the file's friction, the sliding coordinate from
    // e ≈ x − f/k (the stretch is small beside the motion).
    let tensions: Vec<Vec<f64>> = {
        let states: Vec<Vec<f64>> = (0..m)
            .map(|k| {
                let kf = f.tendons()[k].stiffness_or_default();
                let s: Vec<f64> = (0..d.log.len())
                    .map(|r| d.log.x[r][k] - 0.5 * d.log.f[r][k] / kf)
                    .collect();
                friction_state(&s, sinew_sim::conduit::DEFAULT_PRESLIDING)
            })
            .collect();
        (0..d.log.len())
            .map(|r| {
                (0..m)
                    .map(|k| d.log.f[r][k] * (-file_beta[k] * states[k][r]).exp())
                    .collect()
            })
            .collect()
    };
    let mut noise: Vec<f64> = (0..m)
        .map(|k| noise_of(&d.log.x.iter().map(|x| x[k]).collect::<Vec<_>>()))
        .collect();
    noise.sort_by(f64::total_cmp);
    // ASSUMPTION: at least 1 µm, so that a noise-free simulated log still has a scale.
    let sigma = noise[m / 2].max(1e-6);
    let mut options = SiteFitOptions::new(sigma);
    options.fit_offsets = true;
    options.fit_compliance = fit.contains(Quantity::Stiffness);
    // At most GUIDED_ROWS rows, evenly spaced: the nonlinear fit's cost grows with them and
    // neighbouring rows of a 1 kHz log add little.
    let stride = d.log.len().div_ceil(GUIDED_ROWS).max(1);
    let pick = |v: &[Vec<f64>]| -> Vec<Vec<f64>> { v.iter().step_by(stride).cloned().collect() };
    let (postures, excursions, tensions) = (pick(&d.log.q), pick(&d.log.x), pick(&tensions));
    let log = SiteLog {
        postures: &postures,
        excursions: &excursions,
        tensions: Some(&tensions),
    };
    let sf = fit_sites(f, &log, &options)?;
    let mut undetermined: Vec<String> = (sf.unobservable.iter())
        .map(|u| format!("site coordinate {} ({:?})", u.coordinate, u.kind))
        .collect();
    let mut tendons = Vec::with_capacity(m);
    let zero_w = vec![0.0; d.log.len()];
    for (k, t) in f.tendons().iter().enumerate() {
        let fixed_radii = || -> Vec<Option<Estimate>> {
            (0..n)
                .map(|i| (pulley[i][k] != 0.0).then(|| Estimate::fixed(pulley[i][k])))
                .collect()
        };
        if let Some(g) = sf.tendons.iter().find(|g| g.tendon_index == k) {
            let file_k = t.stiffness_or_default();
            let stiffness = match g.compliance {
                Some(c) if c.value > 0.0 => Estimate {
                    value: 1.0 / c.value,
                    std_error: c.std_error / (c.value * c.value),
                    file: file_k,
                    determined: true,
                },
                _ => Estimate::fixed(file_k),
            };
            let excursion_offset = g.offset.map_or(Estimate::fixed(0.0), |c| Estimate {
                value: c.value,
                std_error: c.std_error,
                file: 0.0,
                determined: true,
            });
            let theta = t.wrap_angle_or_default();
            tendons.push(TendonFit {
                name: t.name().to_string(),
                radii: fixed_radii(),
                stiffness,
                friction: Estimate::fixed(if theta > 0.0 {
                    file_beta[k] / theta
                } else {
                    0.0
                }),
                wrap_angle: theta,
                excursion_offset,
                residual_rms: g.residual_rms,
                condition: sf.condition,
            });
        } else {
            tendons.push(fit_tendon(
                d,
                f,
                k,
                fit.without(Quantity::Friction),
                &pulley,
                0.0,
                0.0,
                &zero_w,
                Some(&mut undetermined),
            )?);
        }
    }
    let condition = tendons
        .iter()
        .map(|t| t.condition)
        .fold(sf.condition, f64::max);
    Ok(Identification {
        finger: f.name().to_string(),
        joints: f.joints().to_vec(),
        fit,
        tension_gauge: gauge,
        tendons,
        offsets: None,
        condition,
        undetermined,
        warnings,
        rows: d.log.len(),
        sites: Some(sf),
    })
}

/// Every tendon's friction state along the log, with the conduit speed from `radii`.
pub(crate) fn friction_states(d: &Data<'_>, radii: &[Vec<f64>], presliding: f64) -> Vec<Vec<f64>> {
    (0..d.m)
        .map(|k| {
            let s: Vec<f64> = (0..d.log.len())
                .map(|r| {
                    let e: f64 = (0..d.n).map(|i| radii[i][k] * d.log.q[r][i]).sum();
                    0.5 * (d.log.x[r][k] + e)
                })
                .collect();
            friction_state(&s, presliding)
        })
        .collect()
}

#[allow(clippy::too_many_arguments)]
fn fit_tendon(
    d: &Data<'_>,
    f: &Finger,
    k: usize,
    fit: FitSet,
    file_radii: &[Vec<f64>],
    file_beta: f64,
    offset: f64,
    w: &[f64],
    undetermined: Option<&mut Vec<String>>,
) -> Result<TendonFit, IdentifyError> {
    let tendon = &f.tendons()[k];
    let name = tendon.name().to_string();
    let routed: Vec<usize> = (0..d.n).filter(|&i| file_radii[i][k] != 0.0).collect();
    let file_k = tendon.stiffness_or_default();
    let theta = tendon.wrap_angle_or_default();
    let mut setup = TendonSetup {
        k,
        fit_radii: if fit.contains(Quantity::Radii) {
            routed.clone()
        } else {
            Vec::new()
        },
        fixed_radii: Vec::new(),
        fit_compliance: fit.contains(Quantity::Stiffness),
        compliance: 1.0 / file_k,
        offset,
    };
    let mut fit_friction = fit.contains(Quantity::Friction) && theta > 0.0;
    // Drop parameters the log cannot determine (a joint that never moved, a tension that
    // never changed) until the regression has full rank; they keep the file's values.
    let mut dropped: Vec<String> = Vec::new();
    let solution = loop {
        setup.fixed_radii = routed
            .iter()
            .filter(|i| !setup.fit_radii.contains(i))
            .map(|&i| (i, file_radii[i][k]))
            .collect();
        let beta = if fit_friction {
            minimise(|b| solve_tendon(d, &setup, b, w).lsq.rss, 0.0, MAX_BETA)
        } else {
            file_beta
        };
        let sol = solve_tendon(d, &setup, beta, w);
        // The Jacobian: the regression's columns, and ∂/∂β when β is fitted.
        let mut jac = sol.a.clone();
        let mut names: Vec<String> = sol
            .columns
            .iter()
            .map(|c| match *c {
                Column::Constant => format!("excursion offset {name}"),
                Column::Radius(i) => format!("radius {name}@{}", f.joints()[i]),
                Column::Compliance => format!("stiffness {name}"),
            })
            .collect();
        if fit_friction {
            let a = sol
                .columns
                .iter()
                .position(|c| *c == Column::Compliance)
                .map_or(setup.compliance, |j| sol.lsq.x[j]);
            let col = DVector::from_iterator(
                sol.rows,
                (0..sol.rows).map(|r| -a * (d.log.f[r][k] - offset) * w[r] * (-beta * w[r]).exp()),
            );
            let cols = jac.ncols();
            jac = jac.insert_column(cols, 0.0);
            let last = jac.ncols() - 1;
            jac.set_column(last, &col);
            names.push(format!("friction {name}"));
        }
        let jl = lsq(&jac, &DVector::zeros(sol.rows));
        let smax = jl.singular.iter().copied().fold(0.0, f64::max);
        let (imin, smin) = (jl.singular.iter().copied().enumerate())
            .fold((0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
        if smin > smax * 1e-6 || jac.ncols() <= 1 {
            let condition = smax / smin;
            break (sol, beta, jl, names, condition);
        }
        // The parameter with the largest weight in the weakest direction (not the constant).
        let v = jl.vt.row(imin);
        let worst = (1..jac.ncols())
            .max_by(|&a, &b| v[a].abs().total_cmp(&v[b].abs()))
            .unwrap_or(0);
        dropped.push(names[worst].clone());
        if fit_friction && worst == jac.ncols() - 1 {
            fit_friction = false;
        } else {
            match sol.columns.get(worst) {
                Some(Column::Radius(i)) => setup.fit_radii.retain(|x| x != i),
                Some(Column::Compliance) => setup.fit_compliance = false,
                _ => fit_friction = false,
            }
        }
    };
    let (sol, beta, jl, _names, condition) = solution;
    if let Some(u) = undetermined {
        u.extend(dropped);
    }
    let p = jl.x.len();
    let dof = sol.rows.saturating_sub(p).max(1);
    let sigma2 = sol.lsq.rss / dof as f64;
    let se = |j: usize| (sigma2 * jl.inv[(j, j)]).max(0.0).sqrt();
    let mut radii: Vec<Option<Estimate>> = (0..d.n)
        .map(|i| (file_radii[i][k] != 0.0).then(|| Estimate::fixed(file_radii[i][k])))
        .collect();
    let mut stiffness = Estimate::fixed(file_k);
    let mut excursion_offset = Estimate::fixed(0.0);
    for (j, c) in sol.columns.iter().enumerate() {
        let (v, s) = (sol.lsq.x[j], se(j));
        match *c {
            Column::Constant => {
                excursion_offset = Estimate {
                    value: v,
                    std_error: s,
                    file: 0.0,
                    determined: true,
                }
            }
            Column::Radius(i) => {
                radii[i] = Some(Estimate {
                    value: v,
                    std_error: s,
                    file: file_radii[i][k],
                    determined: true,
                })
            }
            Column::Compliance => {
                stiffness = if v > 0.0 {
                    Estimate {
                        value: 1.0 / v,
                        std_error: s / (v * v),
                        file: file_k,
                        determined: true,
                    }
                } else {
                    Estimate::fixed(file_k)
                }
            }
        }
    }
    let file_mu = if theta > 0.0 { file_beta / theta } else { 0.0 };
    let friction = if fit_friction && theta > 0.0 {
        Estimate {
            value: beta / theta,
            std_error: se(p - 1) / theta,
            file: file_mu,
            determined: true,
        }
    } else {
        Estimate::fixed(file_mu)
    };
    if sol.columns.len() == 1 && !fit_friction && !fit.contains(Quantity::Offsets) {
        let only_constant = !fit.contains(Quantity::Radii) && !fit.contains(Quantity::Stiffness);
        if only_constant {
            return Err(IdentifyError::NothingToFit { tendon: name, fit });
        }
    }
    Ok(TendonFit {
        name,
        radii,
        stiffness,
        friction,
        wrap_angle: theta,
        excursion_offset,
        residual_rms: (sol.lsq.rss / sol.rows as f64).sqrt(),
        condition,
    })
}

/// The offsets from the torque balance at quasi-static rows, with Huber-weighted iterations
/// (rows pressed against a stop or an obstacle break the balance; they get small weights).
#[allow(clippy::too_many_arguments)]
fn fit_offsets(
    d: &Data<'_>,
    options: &IdentifyOptions,
    radii: &[Vec<f64>],
    beta: &[f64],
    states: &[Vec<f64>],
    gravity: &[Vec<f64>],
    limits: &[[f64; 2]],
    warnings: &mut Vec<String>,
) -> OffsetFit {
    let (n, m) = (d.n, d.m);
    let t = &d.log.t;
    let rows = d.log.len();
    // Quasi-static: over the window either side, every joint's span stays within what the
    // speed limit allows plus six noise σ; and away from the joint limits.
    let noise: Vec<f64> = (0..n)
        .map(|i| noise_of(&d.log.q.iter().map(|q| q[i]).collect::<Vec<_>>()))
        .collect();
    let mut chosen = Vec::new();
    let mut speeds: Vec<Vec<f64>> = Vec::new();
    let (mut lo, mut hi) = (0usize, 0usize);
    for r in 0..rows {
        while t[r] - t[lo] > options.quasi_static_window {
            lo += 1;
        }
        while hi + 1 < rows && t[hi + 1] - t[r] <= options.quasi_static_window {
            hi += 1;
        }
        let near_limit = (0..n).any(|i| {
            let q = d.log.q[r][i];
            q < limits[i][0] + 0.02 || q > limits[i][1] - 0.02
        });
        let still = (0..n).all(|i| {
            let (a, b) = (d.log.q[lo..=hi].iter().map(|q| q[i]))
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                    (a.min(v), b.max(v))
                });
            b - a <= options.quasi_static_speed * (t[hi] - t[lo]) + 6.0 * noise[i]
        });
        if !near_limit && still && hi > lo {
            chosen.push(r);
            // Each joint's speed: the slope of a straight line through the window.
            let tm = t[lo..=hi].iter().sum::<f64>() / (hi - lo + 1) as f64;
            let stt: f64 = t[lo..=hi].iter().map(|x| (x - tm).powi(2)).sum();
            speeds.push(
                (0..n)
                    .map(|i| {
                        let qm = d.log.q[lo..=hi].iter().map(|q| q[i]).sum::<f64>()
                            / (hi - lo + 1) as f64;
                        let sqt: f64 = (lo..=hi).map(|j| (t[j] - tm) * (d.log.q[j][i] - qm)).sum();
                        sqt / stt
                    })
                    .collect::<Vec<f64>>(),
            );
        }
    }
    let nothing = || OffsetFit {
        value: (0..m).map(|_| Estimate::fixed(0.0)).collect(),
        joint_friction: (0..n).map(|_| Estimate::fixed(0.0)).collect(),
        unobservable: Vec::new(),
        rows: 0,
        residual_rms: 0.0,
    };
    if chosen.len() < 10 {
        warnings.push(format!(
            "only {} quasi-static rows (every joint slower than {} rad/s for ±{} s): offsets not fitted",
            chosen.len(),
            options.quasi_static_speed,
            options.quasi_static_window
        ));
        return nothing();
    }
    // Unknowns: the m offsets, then each joint's Coulomb friction F_i (N·m), which holds
    // a creeping joint as −F_i tanh(q̇_i / ω_f) (the simulator's joint friction, ω_f its
    // DEFAULT_FRICTION_SPEED: ASSUMPTION); without it, joint friction of 1 mN·m on a 5 mm
    // radius biases the offsets by 0.2 N.
    let p = m + n;
    let eq = chosen.len() * n;
    let mut a = DMatrix::zeros(eq, p);
    let mut b = DVector::zeros(eq);
    for (e, &r) in chosen.iter().enumerate() {
        for i in 0..n {
            let row = e * n + i;
            a[(row, m + i)] = (speeds[e][i] / sinew_sim::finger_sim::DEFAULT_FRICTION_SPEED).tanh();
            let mut rhs = -gravity[r][i];
            for k in 0..m {
                let dk = (-beta[k] * states[k][r]).exp();
                a[(row, k)] = radii[i][k] * dk;
                rhs += radii[i][k] * dk * d.log.f[r][k];
            }
            b[row] = rhs;
        }
    }
    // Huber IRLS: weights 1 within 1.5 robust σ, falling as 1/|r| beyond.
    let mut weights = vec![1.0; eq];
    let mut sol = lsq(&a, &b);
    let mut aw = a.clone();
    for _ in 0..8 {
        let res = &b - &a * DVector::from_column_slice(&sol.x);
        let mut absr: Vec<f64> = res.iter().map(|v| v.abs()).collect();
        absr.sort_by(f64::total_cmp);
        let s = (1.4826 * absr[absr.len() / 2]).max(1e-12);
        for (w, r) in weights.iter_mut().zip(res.iter()) {
            let u = r.abs() / (1.5 * s);
            *w = if u <= 1.0 { 1.0 } else { 1.0 / u };
        }
        aw = a.clone();
        let mut bw = b.clone();
        for (row, &w) in weights.iter().enumerate() {
            let sw = w.sqrt();
            aw.row_mut(row).scale_mut(sw);
            bw[row] *= sw;
        }
        sol = lsq(&aw, &bw);
    }
    let wsum: f64 = weights.iter().sum();
    let sigma2 = sol.rss / (wsum - m as f64).max(1.0);
    // Directions the balance cannot see. First the internal tension at rest: the null
    // vector of R D̄ (D̄ the mean friction factor of each tendon over the rows used), which the
    // log could tell apart only through the friction states' variation between holds; that
    // rests on the friction model's stiction, so it is not trusted (ASSUMPTION). Then any
    // other combination whose standard error σ / s_i (s_i a singular value of the weighted
    // system projected off the first, in N since every column is in N) exceeds the
    // resolution asked for, or that is numerically null.
    // Square (zero rows below R D̄), so that the SVD has all m right singular vectors.
    let mut rd = DMatrix::zeros(m.max(n), m);
    let mut unobservable_o: Vec<Vec<f64>> = Vec::new();
    for k in 0..m {
        let mean = chosen
            .iter()
            .map(|&r| (-beta[k] * states[k][r]).exp())
            .sum::<f64>()
            / chosen.len() as f64;
        for i in 0..n {
            rd[(i, k)] = radii[i][k] * mean;
        }
    }
    let null = rd.svd(false, true);
    let mut unobservable: Vec<Vec<f64>> = Vec::new();
    if let Some(vt) = null.v_t.as_ref() {
        let (imin, smin) = null.singular_values.argmin();
        if smin < 1e-6 * null.singular_values.max() {
            let v: Vec<f64> = vt.row(imin).iter().copied().collect();
            let sign = if v.iter().sum::<f64>() < 0.0 {
                -1.0
            } else {
                1.0
            };
            let mut u: Vec<f64> = v.iter().map(|x| sign * x).collect();
            unobservable_o.push(u.clone());
            u.resize(p, 0.0);
            unobservable.push(u);
        }
    }
    let mut proj = DMatrix::<f64>::identity(p, p);
    for u in &unobservable {
        let uv = DVector::from_column_slice(u);
        proj -= &uv * uv.transpose();
    }
    let svd = (&aw * &proj).svd(false, true);
    let vt = svd.v_t.unwrap_or_default();
    let smax = svd.singular_values.max();
    let sigma = sigma2.sqrt();
    let mut variance = vec![0.0; p];
    for (i, &s) in svd.singular_values.iter().enumerate() {
        let v: Vec<f64> = vt.row(i).iter().copied().collect();
        let along_known = unobservable
            .iter()
            .map(|u| u.iter().zip(&v).map(|(a, b)| a * b).sum::<f64>().abs())
            .fold(0.0, f64::max);
        if along_known > 0.5 {
            continue;
        }
        if s < OFFSET_TOLERANCE * smax || sigma / s > options.offset_resolution {
            // Its offset part, if it has one (a direction of joint friction alone is the
            // friction of a joint that never crept, not an offset).
            let norm = v[..m].iter().map(|x| x * x).sum::<f64>().sqrt();
            if norm > 0.3 {
                let sign = if v[..m].iter().sum::<f64>() < 0.0 {
                    -1.0
                } else {
                    1.0
                };
                unobservable_o.push(v[..m].iter().map(|x| sign * x / norm).collect());
            }
            unobservable.push(v);
        } else {
            for k in 0..p {
                variance[k] += (sigma * v[k] / s).powi(2);
            }
        }
    }
    let mut fit = OffsetFit {
        value: (0..m)
            .map(|k| Estimate {
                value: sol.x[k],
                std_error: variance[k].sqrt(),
                file: 0.0,
                determined: true,
            })
            .collect(),
        joint_friction: (0..n)
            .map(|i| Estimate {
                value: sol.x[m + i],
                std_error: variance[m + i].sqrt(),
                file: 0.0,
                determined: true,
            })
            .collect(),
        unobservable: unobservable_o,
        rows: chosen.len(),
        residual_rms: (sol.rss / wsum.max(1.0)).sqrt(),
    };
    // The minimum-norm solution in the unscaled offsets.
    let o: Vec<f64> = fit.value.iter().map(|e| e.value).collect();
    let o = fit.observable_part(&o);
    for (e, v) in fit.value.iter_mut().zip(o) {
        e.value = v;
    }
    fit
}

/// Singular values of the offsets' (column-scaled) system below this fraction of the largest
/// mark an unobservable combination (ASSUMPTION: a ratio of 10³ between the best and the
/// worst determined direction).
const OFFSET_TOLERANCE: f64 = 1e-3;
