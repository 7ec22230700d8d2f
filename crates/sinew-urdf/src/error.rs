//! Located load errors: where in the file ([`Location`]), what is wrong ([`Problem`]), and the
//! error of a whole load ([`HandError`]), which lists every problem found.

use std::fmt;

use sinew_core::{BoundsError, ModelError, RoutingError};

/// A position in a hand file: the file name as given, 1-based line and column.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Location {
    /// The file path or source name given to the loader.
    pub file: String,
    /// 1-based line.
    pub line: u32,
    /// 1-based column (in characters).
    pub column: u32,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}", self.file, self.line, self.column)
    }
}

/// What is wrong with one element or attribute of a hand file.
///
/// Each message says what was found and what would be right. The element or attribute it
/// refers to is given by the [`LoadError::location`] it comes with.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Problem {
    /// The text is not well-formed XML (or uses an undeclared namespace prefix).
    #[error(
        "malformed XML: {message}; the file must be a well-formed XML document{}",
        namespace_hint(message)
    )]
    MalformedXml {
        /// The XML parser's description.
        message: String,
    },
    /// The root element is not `<robot>`.
    #[error("the root element is <{found}>; a hand file is a URDF whose root element is <robot>")]
    NotARobot {
        /// The root element's name.
        found: String,
    },
    /// Elements nested deeper than any URDF needs (the URDF parser is not handed such input).
    #[error(
        "elements are nested more than {limit} levels deep here; a URDF needs only a few levels"
    )]
    TooDeep {
        /// The nesting limit.
        limit: usize,
    },
    /// urdf-rs refused the kinematic description.
    #[error("the URDF part was rejected by urdf-rs: {message}")]
    Urdf {
        /// urdf-rs's description.
        message: String,
    },
    /// Two `<link>` elements share a name.
    #[error(
        "duplicate link name `{name}` (first defined on line {first_line}); link names must be unique"
    )]
    DuplicateLink {
        /// The repeated name.
        name: String,
        /// Line of the first definition.
        first_line: u32,
    },
    /// Two `<joint>` elements share a name.
    #[error(
        "duplicate joint name `{name}` (first defined on line {first_line}); joint names must be unique"
    )]
    DuplicateJoint {
        /// The repeated name.
        name: String,
        /// Line of the first definition.
        first_line: u32,
    },
    /// A joint's `<parent>` or `<child>` names a link that does not exist.
    #[error(
        "joint `{joint}` has {role} link `{link}`, which is not defined; define <link name=\"{link}\"> or name one of the links in the file"
    )]
    DanglingLink {
        /// The joint.
        joint: String,
        /// `"parent"` or `"child"`.
        role: &'static str,
        /// The missing link.
        link: String,
    },
    /// A `<mimic joint="…">` names a joint that does not exist.
    #[error(
        "joint `{joint}` mimics joint `{target}`, which is not defined; name an existing joint"
    )]
    DanglingMimic {
        /// The mimicking joint.
        joint: String,
        /// The missing joint.
        target: String,
    },
    /// A required attribute is missing.
    #[error("<{element}> has no `{attribute}` attribute; add {attribute}=\"{expected}\"")]
    MissingAttribute {
        /// Element name as written.
        element: String,
        /// The attribute.
        attribute: &'static str,
        /// What the value should be.
        expected: &'static str,
    },
    /// An attribute the format does not define (often a typo).
    #[error("<{element}> has unknown attribute `{attribute}`; allowed: {allowed}")]
    UnknownAttribute {
        /// Element name as written.
        element: String,
        /// The attribute found.
        attribute: String,
        /// The allowed attributes, comma-separated.
        allowed: &'static str,
    },
    /// An element in the sinew namespace where the format does not allow it.
    #[error("unexpected element <{element}> inside <{parent}>; allowed here: {allowed}")]
    UnexpectedElement {
        /// Element name as written.
        element: String,
        /// The enclosing element.
        parent: String,
        /// The allowed elements.
        allowed: &'static str,
    },
    /// An element that may appear at most once appears again.
    #[error(
        "<{element}> appears more than once in finger `{finger}` (first on line {first_line}); give it once"
    )]
    RepeatedElement {
        /// Element name as written.
        element: String,
        /// The finger.
        finger: String,
        /// Line of the first one.
        first_line: u32,
    },
    /// A number attribute that does not parse to a finite value.
    #[error("{attribute}=\"{value}\" on <{element}> is not a finite number; give {expected}")]
    InvalidNumber {
        /// Element name as written.
        element: String,
        /// The attribute.
        attribute: String,
        /// The text found.
        value: String,
        /// What it should be.
        expected: &'static str,
    },
    /// A keyword attribute whose value is not one of the allowed words.
    #[error("{attribute}=\"{value}\" on <{element}> is not allowed; give {allowed}")]
    InvalidChoice {
        /// Element name as written.
        element: String,
        /// The attribute.
        attribute: &'static str,
        /// The text found.
        value: String,
        /// The allowed values.
        allowed: &'static str,
    },
    /// An optional physical tendon parameter that is negative.
    #[error("{attribute}={value} on tendon `{tendon}` is negative; it must be ≥ 0 ({unit})")]
    NegativeValue {
        /// The tendon.
        tendon: String,
        /// The attribute.
        attribute: &'static str,
        /// The value found.
        value: f64,
        /// Its unit.
        unit: &'static str,
    },
    /// The hand has no `<sinew:finger>`.
    #[error(
        "no <sinew:finger> element found{hint}; declare xmlns:sinew=\"urn:sinew:tendon:1\" on <robot> and describe at least one finger"
    )]
    NoFingers {
        /// Extra advice (e.g. a wrong namespace URI was found), may be empty.
        hint: String,
    },
    /// Two fingers share a name.
    #[error(
        "duplicate finger name `{name}` (first defined on line {first_line}); finger names must be unique"
    )]
    DuplicateFinger {
        /// The repeated name.
        name: String,
        /// Line of the first definition.
        first_line: u32,
    },
    /// Two tendons of the hand share a name.
    #[error(
        "duplicate tendon name `{name}` (first defined on line {first_line}); tendon names must be unique in the hand"
    )]
    DuplicateTendon {
        /// The repeated name.
        name: String,
        /// Line of the first definition.
        first_line: u32,
    },
    /// A finger's `joints` list is empty.
    #[error(
        "finger `{finger}` lists no joints; give joints=\"j1 j2 …\" with its n actuated joints in order"
    )]
    NoJoints {
        /// The finger.
        finger: String,
    },
    /// More finger joints than the core supports.
    #[error("finger `{finger}` lists {joints} joints; at most {max} are supported")]
    TooManyJoints {
        /// The finger.
        finger: String,
        /// Joints listed.
        joints: usize,
        /// The supported maximum.
        max: usize,
    },
    /// A finger's joint is not defined in the URDF.
    #[error(
        "finger `{finger}` lists joint `{joint}`, which is not defined in the URDF; defined revolute/continuous joints: {candidates}"
    )]
    UnknownFingerJoint {
        /// The finger.
        finger: String,
        /// The missing joint.
        joint: String,
        /// Joints that could be used, comma-separated.
        candidates: String,
    },
    /// A joint appears twice in a finger's `joints` list.
    #[error("finger `{finger}` lists joint `{joint}` twice; list each actuated joint once")]
    JointListedTwice {
        /// The finger.
        finger: String,
        /// The joint.
        joint: String,
    },
    /// A joint belongs to two fingers.
    #[error(
        "joint `{joint}` is listed by finger `{finger}` and already by finger `{other}`; a joint belongs to one finger"
    )]
    JointInTwoFingers {
        /// The finger listing it again.
        finger: String,
        /// The joint.
        joint: String,
        /// The finger listing it first.
        other: String,
    },
    /// A finger's joint has a type other than revolute or continuous.
    #[error(
        "finger `{finger}` lists joint `{joint}` of type `{joint_type}`; finger joints must be revolute or continuous"
    )]
    WrongJointType {
        /// The finger.
        finger: String,
        /// The joint.
        joint: String,
        /// Its URDF type.
        joint_type: String,
    },
    /// A finger's joint is a `<mimic>` of another joint, so no tendon drives it independently.
    #[error(
        "finger `{finger}` lists joint `{joint}`, which mimics `{mimicked}`; a mimic joint is not actuated, remove it from the finger's joints"
    )]
    MimicJoint {
        /// The finger.
        finger: String,
        /// The joint.
        joint: String,
        /// The joint it follows.
        mimicked: String,
    },
    /// A route names a joint that is not one of its finger's joints.
    #[error(
        "tendon `{tendon}` routes over joint `{joint}`, which is not one of finger `{finger}`'s joints ({joints}); route over one of those"
    )]
    UnknownRouteJoint {
        /// The tendon.
        tendon: String,
        /// The joint named.
        joint: String,
        /// The finger.
        finger: String,
        /// The finger's joints, space-separated.
        joints: String,
    },
    /// A tendon routes over the same joint twice.
    #[error(
        "tendon `{tendon}` routes over joint `{joint}` twice (first on line {first_line}); give one signed radius per joint"
    )]
    DuplicateRoute {
        /// The tendon.
        tendon: String,
        /// The joint.
        joint: String,
        /// Line of the first route.
        first_line: u32,
    },
    /// A finger joint that no tendon routes over (a zero row of R).
    #[error(
        "no tendon of finger `{finger}` routes over joint `{joint}`, so no torque can be produced on it; add a <sinew:route joint=\"{joint}\" radius=\"…\"/> to its tendons"
    )]
    UnroutedJoint {
        /// The finger.
        finger: String,
        /// The joint.
        joint: String,
    },
    /// The finger does not have n + 1 tendons.
    #[error(
        "finger `{finger}` has {tendons} tendons for {joints} joints; an n-joint finger needs exactly n + 1 = {expected} tendons"
    )]
    TendonCount {
        /// The finger.
        finger: String,
        /// Joints n.
        joints: usize,
        /// Tendons found.
        tendons: usize,
        /// n + 1.
        expected: usize,
    },
    /// `<sinew:internal weights>` does not have n + 1 entries.
    #[error("finger `{finger}` has {len} internal weights; give one per tendon ({expected})")]
    InternalLength {
        /// The finger.
        finger: String,
        /// Weights given.
        len: usize,
        /// Tendons n + 1.
        expected: usize,
    },
    /// The finger has no `<sinew:tension>`.
    #[error(
        "finger `{finger}` has no <sinew:tension min=\"…\" max=\"…\"/>; give its default tension bounds in newtons"
    )]
    MissingTension {
        /// The finger.
        finger: String,
    },
    /// The finger is not tendon-controllable; names the first tendon that cannot be pulled
    /// against the others.
    #[error("finger `{finger}`: tendon `{tendon}` cannot be pulled against the others — {source}")]
    NotTendonControllable {
        /// The finger.
        finger: String,
        /// The tendon the core pointed at (its column of R).
        tendon: String,
        /// The core's reason, with the null vector.
        source: ModelError,
    },
    /// A name is longer than [`crate::MAX_NAME_LEN`] characters.
    #[error(
        "the `{attribute}` attribute names something {len} characters long; names may have at most {max} characters"
    )]
    NameTooLong {
        /// The attribute (`name`, `joint`, `link` or `joints`).
        attribute: String,
        /// Characters in the longest name.
        len: usize,
        /// The limit.
        max: usize,
    },
    /// A movable joint's `<axis xyz>` is zero, not finite or not three numbers.
    #[error(
        "joint `{joint}` has axis xyz=\"{xyz}\", which is not a non-zero vector of three finite \
         numbers; give the joint's axis, e.g. xyz=\"0 1 0\" (it is normalised)"
    )]
    BadAxis {
        /// The joint.
        joint: String,
        /// The `xyz` attribute as written.
        xyz: String,
    },
    /// The core rejected the finger's tendon map (rank, controllability, W).
    #[error("finger `{finger}`: {source}")]
    Model {
        /// The finger.
        finger: String,
        /// The core's reason.
        source: ModelError,
    },
    /// The core rejected the finger's default tension bounds (sign, order, eq. 9).
    #[error("finger `{finger}`: {source}")]
    Bounds {
        /// The finger.
        finger: String,
        /// The core's reason.
        source: BoundsError,
    },
    /// A `<sinew:site>` names a link that is not defined in the URDF.
    #[error(
        "tendon `{tendon}` has a site on link `{link}`, which is not defined in the URDF; name \
         the finger's base link or a link its joints move"
    )]
    UnknownSiteLink {
        /// The tendon.
        tendon: String,
        /// The link named.
        link: String,
    },
    /// A site's link is neither the finger's base link nor a link moved by its joints
    /// (through revolute/continuous finger joints, mimics of them, and fixed joints).
    #[error(
        "tendon `{tendon}` has a site on link `{link}`, which is outside finger `{finger}`'s \
         chain: {}; put the site on `{base}` (the finger's base link) or on a link moved by \
         the finger's joints",
        off_chain_reason(base, via.as_deref())
    )]
    SiteOffChain {
        /// The tendon.
        tendon: String,
        /// The link named.
        link: String,
        /// The finger.
        finger: String,
        /// The finger's base link (the parent of its joint nearest the root).
        base: String,
        /// The first joint between the base link and `link` that is neither one of the
        /// finger's joints, a mimic of one, nor fixed; `None` when `link` is not below the
        /// base link at all.
        via: Option<String>,
    },
    /// A tendon has exactly one guide site (a path needs two).
    #[error(
        "tendon `{tendon}` has a single <sinew:site>; a tendon's sites make a path, so give \
         none or at least two"
    )]
    SingleSite {
        /// The tendon.
        tendon: String,
    },
    /// A site's `xyz` is not three finite numbers.
    #[error(
        "xyz=\"{xyz}\" on a site of tendon `{tendon}` is not three finite numbers; give the \
         point in the link's frame in metres, e.g. xyz=\"0.005 0 0.02\""
    )]
    BadSiteXyz {
        /// The tendon.
        tendon: String,
        /// The attribute as written.
        xyz: String,
    },
    /// A tendon has a pulley radius on a joint that its sites also cross, which would count
    /// that joint's moment arm twice.
    #[error(
        "tendon `{tendon}` has a route radius on joint `{joint}`, but its sites on lines \
         {} and {} lie on either side of that joint, which already gives the moment arm; \
         remove the route or the sites across `{joint}`",
        site_lines[0], site_lines[1]
    )]
    RouteCrossedBySites {
        /// The tendon.
        tendon: String,
        /// The joint.
        joint: String,
        /// Lines of the two consecutive sites on either side of the joint.
        site_lines: [u32; 2],
    },
    /// A segment between consecutive sites crosses a mimic joint (passive for the tendon
    /// model, so its moment arm cannot be carried).
    #[error(
        "the segment of tendon `{tendon}` from the site on line {} to this one crosses joint \
         `{joint}`, which mimics `{mimicked}` and is passive for the tendon model; place the \
         sites so that no segment spans a mimic joint",
        site_lines[0]
    )]
    SegmentCrossesMimic {
        /// The tendon.
        tendon: String,
        /// The mimic joint.
        joint: String,
        /// The joint it follows.
        mimicked: String,
        /// Lines of the segment's two sites.
        site_lines: [u32; 2],
    },
    /// Two consecutive sites of a tendon (nearly) coincide at a sampled posture, where the
    /// segment's direction and so the moment arm are undefined.
    #[error(
        "the sites of tendon `{tendon}` on lines {} and {} are {distance:.3e} m apart at \
         posture q = {} rad (closer than {min:e} m); move them apart so that they stay \
         distinct over the joint limits",
        site_lines[0], site_lines[1], posture_text(posture)
    )]
    CoincidentSites {
        /// The tendon.
        tendon: String,
        /// Lines of the two sites.
        site_lines: [u32; 2],
        /// Their distance at that posture, m.
        distance: f64,
        /// The smallest distance allowed, m.
        min: f64,
        /// The first sampled posture where they coincide, rad.
        posture: Vec<f64>,
    },
    /// A posture-dependent finger's map is not valid (rank-deficient or not
    /// tendon-controllable) at some sampled posture within its joint limits.
    #[error(
        "finger `{finger}` is not valid at posture q = {} rad (within its joint limits; the \
         first failing of {samples} sampled postures): {source}",
        posture_text(posture)
    )]
    WorkspaceModel {
        /// The finger.
        finger: String,
        /// The first failing posture, rad.
        posture: Vec<f64>,
        /// Postures sampled.
        samples: usize,
        /// The core's reason there.
        source: ModelError,
    },
    /// A posture-dependent finger's default bounds break eq. 9 at its worst sampled posture.
    #[error(
        "finger `{finger}` at its worst sampled posture q = {} rad: {source}",
        posture_text(posture)
    )]
    WorkspaceBounds {
        /// The finger.
        finger: String,
        /// The posture of the largest imbalance max a / min a, rad.
        posture: Vec<f64>,
        /// The eq. 9 failure there.
        source: BoundsError,
    },
    /// A joint of a posture-dependent finger has limits that do not make an interval.
    #[error(
        "finger `{finger}`'s joint `{joint}` has <limit lower=\"{lower}\" upper=\"{upper}\">, \
         not an interval; the moment arms are checked over the limits, so give lower ≤ upper"
    )]
    BadJointLimits {
        /// The finger.
        finger: String,
        /// The joint.
        joint: String,
        /// Lower limit, rad.
        lower: f64,
        /// Upper limit, rad.
        upper: f64,
    },
    /// The core rejected the finger's routing (too many sites or moving frames).
    #[error("finger `{finger}`: {source}")]
    Routing {
        /// The finger.
        finger: String,
        /// The core's reason.
        source: RoutingError,
    },
    /// A `name` attribute that is empty (or only whitespace).
    #[error("<{element}> has an empty name; give a non-empty, unique name")]
    EmptyName {
        /// Element name as written.
        element: String,
    },
    /// A number outside the physically plausible range (docs/hand-format.md lists them).
    #[error("{attribute}=\"{value}\" on <{element}> is outside the plausible range; give {range}")]
    Implausible {
        /// Element name as written.
        element: String,
        /// The attribute.
        attribute: String,
        /// The value as written.
        value: String,
        /// The plausible range, with its unit.
        range: &'static str,
    },
    /// A `<mimic>` coupling that cannot be expressed (a joint mimicking itself, or a
    /// non-scalar joint).
    #[error("joint `{joint}` mimics joint `{target}`: {reason}")]
    BadMimic {
        /// The mimicking joint.
        joint: String,
        /// The mimicked joint.
        target: String,
        /// What is wrong.
        reason: &'static str,
    },
    /// A chain of links deeper than the loader accepts.
    #[error(
        "link `{link}` is more than {max} links below the root; a hand's link tree must be \
         at most {max} deep (merge links joined by fixed joints)"
    )]
    TreeTooDeep {
        /// The first link too deep.
        link: String,
        /// The deepest chain accepted.
        max: usize,
    },
    /// More collision shapes than the loader accepts.
    #[error(
        "more than {max} collision shapes (<collision>s, and the <visual>s of links without \
         one); a simulator allocates for every pair that may touch, so give at most {max}"
    )]
    TooManyShapes {
        /// The most accepted.
        max: usize,
    },
}

/// One located problem of a hand file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{location}: error: {problem}")]
pub struct LoadError {
    /// Where the offending element or attribute starts.
    pub location: Location,
    /// What is wrong there.
    pub problem: Problem,
}

/// Why a hand could not be loaded.
///
/// Displays as one `PATH:LINE:COL: error: …` line per problem (no trailing newline).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum HandError {
    /// The file could not be read (missing, unreadable, not UTF-8).
    #[error("{path}: error: cannot read the hand file: {source}")]
    Io {
        /// The path given.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The file was read but has problems; all of them are listed, in file order.
    #[error("{}", list(problems))]
    Invalid {
        /// Every problem found (at least one).
        problems: Vec<LoadError>,
    },
}

impl HandError {
    /// The located problems (empty for [`HandError::Io`]).
    pub fn problems(&self) -> &[LoadError] {
        match self {
            HandError::Io { .. } => &[],
            HandError::Invalid { problems } => problems,
        }
    }
}

fn list(problems: &[LoadError]) -> String {
    let lines: Vec<String> = problems.iter().map(ToString::to_string).collect();
    lines.join("\n")
}

/// The fix for an undeclared `sinew:` prefix, the usual cause of that XML error.
fn namespace_hint(message: &str) -> &'static str {
    if message.contains("namespace prefix") && message.contains("sinew") {
        " (declare the tendon namespace on the root element: <robot name=\"…\" \
         xmlns:sinew=\"urn:sinew:tendon:1\">)"
    } else {
        ""
    }
}

/// A posture for messages: `[0.1000, -0.2000]` (rad).
pub(crate) fn posture_text(q: &[f64]) -> String {
    let parts: Vec<String> = q.iter().map(|x| format!("{x:.4}")).collect();
    format!("[{}]", parts.join(", "))
}

/// Why a site's link is off the finger's chain, for [`Problem::SiteOffChain`].
fn off_chain_reason(base: &str, via: Option<&str>) -> String {
    match via {
        None => format!("it is neither `{base}` nor below it in the URDF tree"),
        Some(j) => format!(
            "it is moved by joint `{j}`, which is neither one of the finger's joints, a mimic \
             of one, nor fixed"
        ),
    }
}
