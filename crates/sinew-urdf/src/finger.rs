//! One finger of a hand: its joints, tendons, validated tendon map and default bounds.

use sinew_core::{
    ModelError, RoutingEval, TendonMap, TendonRouting, TensionBounds, WorkspaceSurvey,
};

use crate::Location;

/// One tendon of a finger (a column of R), with its optional physical parameters.
///
/// The optional parameters are not used by the tension distribution; they are for
/// simulation (tendon elasticity and conduit friction) and for reading its tension gauge
/// (`gauge_offset`). Each is `None` when absent, and finite when present (and ≥ 0, but for
/// the signed `gauge_offset`).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Tendon {
    /// The tendon's name (unique in the hand).
    pub name: String,
    /// Axial stiffness of the tendon, N/m (`stiffness` attribute).
    pub stiffness: Option<f64>,
    /// Axial damping of the tendon, N·s/m (`damping` attribute).
    pub damping: Option<f64>,
    /// Capstan friction coefficient μ of its conduit, dimensionless (`conduit_friction`).
    pub conduit_friction: Option<f64>,
    /// Total wrap angle Θ of its conduit, rad (`wrap_angle`); the capstan ratio is e^{μΘ}.
    pub wrap_angle: Option<f64>,
    /// What its tension gauge reads at zero tension, N (`gauge_offset`; the reading is
    /// f + gauge_offset). Signed; [`DEFAULT_GAUGE_OFFSET`] (0) when absent. The closed loop
    /// and the hardware loop subtract it from the readings before the controller sees them;
    /// `sinew identify` writes it.
    pub gauge_offset: Option<f64>,
    /// Its guide sites (`<sinew:site>`), in order from the actuator end: none, or at least 2.
    pub sites: Vec<Site>,
    /// Where its `<sinew:tendon>` element starts.
    pub location: Location,
}

/// A guide site of a tendon (`<sinew:site link xyz>`): a point fixed in a link's URDF frame.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Site {
    /// The link it is fixed in: the finger's base link or a link moved by its joints.
    pub link: String,
    /// Its coordinates in the link's frame, m.
    pub xyz: [f64; 3],
    /// Where its `<sinew:site>` element starts.
    pub location: Location,
    /// The byte range of its `xyz` attribute's value in the text the hand was read from
    /// (between the quotes), for writing a corrected position back.
    pub xyz_span: std::ops::Range<usize>,
    /// From the link's frame to the frame of the finger's routing the site is fixed in
    /// ([`sinew_core::RoutingSite::point`] = `frame_transform.apply(xyz)`): the fixed joints
    /// between them folded together; the identity when the link is the frame's own.
    pub frame_transform: SiteTransform,
}

/// A rigid transform p ↦ rotation · p + translation, as from a site's link frame to its
/// routing frame ([`Site::frame_transform`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SiteTransform {
    /// Rotation, row-major.
    pub rotation: [[f64; 3]; 3],
    /// Translation, m.
    pub translation: [f64; 3],
}

impl SiteTransform {
    /// The identity.
    pub const IDENTITY: SiteTransform = SiteTransform {
        rotation: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        translation: [0.0; 3],
    };

    /// rotation · p + translation.
    pub fn apply(&self, p: &[f64; 3]) -> [f64; 3] {
        let r = &self.rotation;
        [0, 1, 2].map(|i| r[i][0] * p[0] + r[i][1] * p[1] + r[i][2] * p[2] + self.translation[i])
    }

    /// The inverse map: rotationᵀ · (p − translation).
    pub fn invert(&self, p: &[f64; 3]) -> [f64; 3] {
        let r = &self.rotation;
        let d = [0, 1, 2].map(|i| p[i] - self.translation[i]);
        [0, 1, 2].map(|j| r[0][j] * d[0] + r[1][j] * d[1] + r[2][j] * d[2])
    }
}

/// Assumed tendon stiffness when the hand file gives none, N/m (not in the paper). The one
/// default of the `stiffness` attribute: the simulator's tendon and the derived gains use it.
pub const DEFAULT_TENDON_STIFFNESS: f64 = 20_000.0;
/// The `gauge_offset` of a tendon whose hand file gives none, N: the gauge reads the
/// tension itself (a calibrated gauge).
pub const DEFAULT_GAUGE_OFFSET: f64 = 0.0;
/// Assumed tendon damping when the hand file gives none, N·s/m (not in the paper).
pub const DEFAULT_TENDON_DAMPING: f64 = 5.0;
/// Assumed static friction coefficient μ_s of a conduit when the hand file gives no
/// `conduit_friction` (not in the paper). A `conduit_friction` μ from the file is both the
/// static and the sliding coefficient.
pub const DEFAULT_CONDUIT_STATIC_FRICTION: f64 = 0.10;
/// Assumed total wrap angle Θ of a conduit when the hand file gives no `wrap_angle`, rad (not
/// in the paper).
pub const DEFAULT_WRAP_ANGLE: f64 = core::f64::consts::FRAC_PI_2;

/// The largest tension ratio e^{μ_s Θ} of a conduit with the hand file's optional
/// `conduit_friction` μ and `wrap_angle` Θ (rad), each taking its documented default
/// ([`DEFAULT_CONDUIT_STATIC_FRICTION`], [`DEFAULT_WRAP_ANGLE`]) when absent.
pub fn conduit_ratio(conduit_friction: Option<f64>, wrap_angle: Option<f64>) -> f64 {
    let mu = conduit_friction.unwrap_or(DEFAULT_CONDUIT_STATIC_FRICTION);
    let theta = wrap_angle.unwrap_or(DEFAULT_WRAP_ANGLE);
    (mu * theta).exp()
}

impl Tendon {
    /// The tendon's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Its axial stiffness, N/m: the file's `stiffness`, else [`DEFAULT_TENDON_STIFFNESS`].
    pub fn stiffness_or_default(&self) -> f64 {
        self.stiffness.unwrap_or(DEFAULT_TENDON_STIFFNESS)
    }

    /// Its axial damping, N·s/m: the file's `damping`, else [`DEFAULT_TENDON_DAMPING`].
    pub fn damping_or_default(&self) -> f64 {
        self.damping.unwrap_or(DEFAULT_TENDON_DAMPING)
    }

    /// Its conduit's static friction coefficient μ_s: the file's `conduit_friction`, else
    /// [`DEFAULT_CONDUIT_STATIC_FRICTION`].
    pub fn static_friction_or_default(&self) -> f64 {
        self.conduit_friction
            .unwrap_or(DEFAULT_CONDUIT_STATIC_FRICTION)
    }

    /// What its tension gauge reads at zero tension, N: the file's `gauge_offset`, else
    /// [`DEFAULT_GAUGE_OFFSET`] (0).
    pub fn gauge_offset_or_default(&self) -> f64 {
        self.gauge_offset.unwrap_or(DEFAULT_GAUGE_OFFSET)
    }

    /// Its conduit's wrap angle Θ, rad: the file's `wrap_angle`, else [`DEFAULT_WRAP_ANGLE`].
    pub fn wrap_angle_or_default(&self) -> f64 {
        self.wrap_angle.unwrap_or(DEFAULT_WRAP_ANGLE)
    }

    /// The largest tension ratio its conduit can hold, e^{μ_s Θ} (≥ 1), from
    /// [`static_friction_or_default`](Self::static_friction_or_default) and
    /// [`wrap_angle_or_default`](Self::wrap_angle_or_default). It sizes the default position
    /// integrator (`sinew_control::default_config`).
    pub fn conduit_ratio(&self) -> f64 {
        conduit_ratio(self.conduit_friction, self.wrap_angle)
    }
}

/// Where a finger's tension gauges (strain gauges) sit, and so which tension they read: the
/// optional `tension_gauge` attribute of `<sinew:finger>`, or a simulation option
/// (`docs/simulation.md`, "Sensors"). The paper places Robonaut-2's gauges "in the path of the
/// transmission" (Sec. IV-A) without saying on which side of the conduit, so either side is an
/// **assumption** for that hand.
///
/// Not `#[non_exhaustive]`: a conduit has two ends, so matches on it may be exhaustive.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum TensionGauge {
    /// Between the drive and the conduit (`"actuator"`, the default when a file says
    /// nothing): reads the actuator-side tension, so conduit friction lies outside the
    /// tension loop.
    #[default]
    Actuator,
    /// Between the conduit and the finger (`"finger"`): reads the finger-side tension, the one
    /// that makes the joint torque, so conduit friction lies inside the tension loop.
    Finger,
}

impl TensionGauge {
    /// Every side, in the order of [`TensionGauge::CHOICES`].
    pub const ALL: [TensionGauge; 2] = [TensionGauge::Actuator, TensionGauge::Finger];
    /// The names accepted in files, for messages.
    pub const CHOICES: &'static str = "\"actuator\" or \"finger\"";

    /// The name in files and summaries: `actuator` or `finger`.
    pub fn name(self) -> &'static str {
        match self {
            TensionGauge::Actuator => Self::NAMES[0],
            TensionGauge::Finger => Self::NAMES[1],
        }
    }

    /// Every side's name, in the order of [`ALL`](Self::ALL).
    pub const NAMES: [&'static str; 2] = ["actuator", "finger"];

    /// The side called `name` ([`name`](Self::name)), if any (`str::parse` says which names
    /// are accepted).
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|g| g.name() == name)
    }
}

impl std::fmt::Display for TensionGauge {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The side called `name` ([`TensionGauge::name`]); the error lists the accepted names.
impl std::str::FromStr for TensionGauge {
    type Err = sinew_core::UnknownName;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::from_name(s).ok_or(sinew_core::UnknownName::new(
            "tension gauge side",
            &Self::NAMES,
        ))
    }
}

/// One finger: n actuated joints (rows of R), n + 1 tendons (columns), the validated
/// [`TendonMap`] (R, W, P⁻¹ = [A a], eqs. 1–3) and the default [`TensionBounds`] (already
/// checked against eq. 9).
#[derive(Debug, Clone, PartialEq)]
pub struct Finger {
    pub(crate) name: String,
    pub(crate) joints: Vec<String>,
    pub(crate) tendons: Vec<Tendon>,
    pub(crate) map: TendonMap,
    pub(crate) bounds: TensionBounds,
    pub(crate) tension_gauge: Option<TensionGauge>,
    pub(crate) location: Location,
    /// The routing through guide sites; `Some` iff a tendon has sites.
    pub(crate) routing: Option<TendonRouting>,
    /// [lower, upper] of each finger joint, rad (continuous joints: [−π, π]).
    pub(crate) joint_limits: Vec<[f64; 2]>,
    /// The posture at which [`Finger::map`] is evaluated.
    pub(crate) reference_posture: Vec<f64>,
    /// The survey over the sampled joint box; `Some` iff `routing` is.
    pub(crate) workspace: Option<WorkspaceSurvey>,
}

impl Finger {
    /// The finger's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The finger's actuated joints, in the order of the rows of R.
    pub fn joints(&self) -> &[String] {
        &self.joints
    }

    /// Index of joint `name` in [`joints`](Self::joints) (its row of R).
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j == name)
    }

    /// The finger's tendons, in the order of the columns of R (document order).
    pub fn tendons(&self) -> &[Tendon] {
        &self.tendons
    }

    /// The validated tendon map; for a finger whose moment arms depend on the posture
    /// ([`posture_dependent`](Self::posture_dependent)), the map at
    /// [`reference_posture`](Self::reference_posture).
    pub fn map(&self) -> &TendonMap {
        &self.map
    }

    /// The routing through guide sites, when a tendon has any (then R depends on q).
    pub fn routing(&self) -> Option<&TendonRouting> {
        self.routing.as_ref()
    }

    /// Whether the moment arms change with the posture (a tendon has guide sites).
    pub fn posture_dependent(&self) -> bool {
        self.routing.is_some()
    }

    /// [lower, upper] of each finger joint from the URDF `<limit>`, rad; [−π, π] for a
    /// continuous joint. In the order of [`joints`](Self::joints).
    pub fn joint_limits(&self) -> &[[f64; 2]] {
        &self.joint_limits
    }

    /// The posture of [`map`](Self::map): q = 0 clamped into the joint limits, rad.
    pub fn reference_posture(&self) -> &[f64] {
        &self.reference_posture
    }

    /// The tendon map at posture `q` (n angles, rad): [`map`](Self::map) itself for a finger
    /// with constant arms, R(q) in closed form otherwise.
    ///
    /// # Errors
    /// The map is not valid at `q` (outside the validated workspace, it may be
    /// rank-deficient or not tendon-controllable), `q` has the wrong length
    /// ([`ModelError::WrongPostureLength`]) or a non-finite angle (reported as the
    /// non-finite radius it gives).
    pub fn map_at(&self, q: &[f64]) -> Result<TendonMap, ModelError> {
        let mut map = self.map.clone();
        if let Some(routing) = &self.routing {
            let n = self.joints.len();
            if q.len() != n {
                return Err(ModelError::WrongPostureLength {
                    len: q.len(),
                    expected: n,
                });
            }
            let mut eval = RoutingEval::default();
            routing.map_at(q, &mut eval, &mut map)?;
        }
        Ok(map)
    }

    /// For a finger whose moment arms depend on the posture, the figures over the postures
    /// sampled when it was loaded (the corners and centre of its joint box and a Halton set,
    /// [`sinew_core::sample_postures`]): the range of every moment arm, of the imbalance
    /// (eq. 11) and of cond(R), and the posture where eq. 9 asks the most of f_max. The map
    /// was valid at every one of them. `None` for a finger with constant arms.
    pub fn workspace(&self) -> Option<&WorkspaceSurvey> {
        self.workspace.as_ref()
    }

    /// The default tension bounds from `<sinew:tension>`, newtons (eq. 9 holds; for a
    /// posture-dependent finger, at every sampled posture).
    pub fn bounds(&self) -> TensionBounds {
        self.bounds
    }

    /// Where the file says the finger's tension gauges sit (`tension_gauge` attribute), or
    /// `None` when it does not say; a simulation then reads the actuator side unless told
    /// otherwise ([`TensionGauge`]).
    pub fn tension_gauge(&self) -> Option<TensionGauge> {
        self.tension_gauge
    }

    /// Where the `<sinew:finger>` element starts.
    pub fn location(&self) -> &Location {
        &self.location
    }
}
