//! Why an export failed.

/// Why a hand could not be exported, or an option was refused.
///
/// Every variant names what is at fault (the option, link, joint or tendon) and what would
/// be accepted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ExportError {
    /// An export option has a value outside its range (or a name that is not one of its
    /// choices).
    #[error("option `{option}` = {value} is invalid: expected {expected}")]
    BadOption {
        /// The option, as named in [`ExportOptions`](crate::ExportOptions) (the CLI flag and
        /// the Python keyword are the same words).
        option: &'static str,
        /// The value given, as text.
        value: String,
        /// What is accepted.
        expected: &'static str,
    },
    /// A joint names a link that the hand file does not define.
    #[error("joint `{joint}` names link `{link}`, which the hand file does not define")]
    UnknownLink {
        /// The joint.
        joint: String,
        /// The missing link.
        link: String,
    },
    /// The links and joints do not form a tree (MJCF bodies must nest).
    #[error("the links do not form a tree at link `{link}`: {reason}")]
    NotATree {
        /// A link where the tree breaks.
        link: String,
        /// What is wrong there.
        reason: &'static str,
    },
    /// A joint whose type MJCF cannot express in the role it has.
    #[error("joint `{joint}` is {kind}: {reason}")]
    UnsupportedJoint {
        /// The joint.
        joint: String,
        /// Its URDF type.
        kind: &'static str,
        /// Why it cannot be exported, and what would work.
        reason: &'static str,
    },
    /// A moving joint's axis is zero or not finite.
    #[error("joint `{joint}` has the axis {axis:?}; a moving joint needs a finite, non-zero axis")]
    BadAxis {
        /// The joint.
        joint: String,
        /// The `<axis xyz>` as read.
        axis: [f64; 3],
    },
    /// A link's inertial is not one MuJoCo accepts (negative mass, an inertia tensor that is
    /// not positive semi-definite or breaks the triangle inequality, non-finite numbers).
    #[error("the inertial of link `{link}` is not physical: {reason}")]
    BadInertia {
        /// The link.
        link: String,
        /// What is wrong, with the numbers.
        reason: String,
    },
    /// A tendon has both pulley routes (`<sinew:route>` with a non-zero radius) and guide
    /// sites (`<sinew:site>`). MJCF's `<fixed>` tendons are linear in the joints and its
    /// `<spatial>` tendons are straight lines through sites (or wrap around geoms); neither
    /// adds a constant pulley arm to a site path, so an exact export would need wrapping
    /// geometry modelled after the pulleys. Give the tendon routes only, or sites only.
    #[error(
        "tendon `{tendon}` of finger `{finger}` has both pulley routes and guide sites: MJCF \
         cannot express a site path plus a constant pulley arm exactly (it would need wrapping \
         geometry); route the tendon over pulleys only (a <fixed> tendon) or through sites only \
         (a <spatial> tendon)"
    )]
    MixedTendon {
        /// The finger.
        finger: String,
        /// The tendon.
        tendon: String,
    },
    /// A guide site names a link the URDF does not define.
    #[error(
        "site {site} of tendon `{tendon}` is on link `{link}`, which the hand file does not define"
    )]
    UnknownSiteLink {
        /// The tendon.
        tendon: String,
        /// The site (0-based, from the actuator end).
        site: usize,
        /// The missing link.
        link: String,
    },
    /// The link tree is deeper than MuJoCo's XML reader accepts (its element-depth limit).
    #[error(
        "link `{link}` is more than {max} bodies deep; MuJoCo refuses deeper nesting \
         (XML_ELEMENT_DEPTH_EXCEEDED): merge links joined by fixed joints"
    )]
    TooDeep {
        /// The first link too deep.
        link: String,
        /// The deepest body nesting MuJoCo accepts.
        max: usize,
    },
    /// A number of the hand file the model needs is out of range (a non-finite origin, a
    /// negative damping, a tendon stiffness of zero for an elastic actuator, …).
    #[error("{what} is {value}; expected {expected}")]
    BadValue {
        /// What the number is, with the element it belongs to.
        what: String,
        /// The value.
        value: f64,
        /// What is accepted.
        expected: &'static str,
    },
}
