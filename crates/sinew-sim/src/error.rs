//! Typed errors of model building and stepping.
//!
//! Every variant carries the numbers a user needs to fix the input; the messages say what is
//! wrong and what would be right. Building and formatting an error never happens on the
//! real-time path except for [`SimError::StepTooLarge`] and [`SimError::NonFinite`], whose fields
//! are plain numbers and `&'static str` (no allocation).

/// Why a simulation model was rejected or a step failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// A joint named in the actuated list is not in the URDF.
    #[error(
        "joint `{joint}` is not in the hand file; name an existing revolute or continuous joint"
    )]
    UnknownJoint {
        /// The missing joint name.
        joint: String,
    },
    /// A link referenced by a joint is not in the URDF.
    #[error("link `{link}` referenced by joint `{joint}` is not in the hand file")]
    UnknownLink {
        /// The missing link.
        link: String,
        /// The joint referencing it.
        joint: String,
    },
    /// A joint on the chain has a type the simulation does not model.
    #[error(
        "joint `{joint}` is {kind}; a finger chain may only hold revolute, continuous or fixed joints"
    )]
    UnsupportedJoint {
        /// The joint.
        joint: String,
        /// Its type as written.
        kind: &'static str,
    },
    /// No actuated joints were named.
    #[error("a finger chain needs at least 1 actuated joint; none were named")]
    NoJoints,
    /// The same actuated joint was named twice.
    #[error("joint `{joint}` is named twice in the actuated list; name each joint once")]
    DuplicateJoint {
        /// The joint.
        joint: String,
    },
    /// Too many actuated joints or bodies for the inline storage.
    #[error("the chain has {count} {what}; at most {max} are supported")]
    TooLarge {
        /// "actuated joints" or "moving bodies".
        what: &'static str,
        /// How many were found.
        count: usize,
        /// The supported maximum.
        max: usize,
    },
    /// The named joints do not lie on one serial chain.
    #[error(
        "joint `{joint}` is not on the serial chain through the other actuated joints; a finger \
         must be one chain from its base link to its tip"
    )]
    NotSerial {
        /// The joint off the chain.
        joint: String,
    },
    /// A finger named in the plant options is not in the hand.
    #[error("no finger `{finger}` in the hand")]
    UnknownFinger {
        /// The name given.
        finger: String,
    },
    /// A movable joint's `<axis>` is zero or not finite.
    #[error(
        "joint `{joint}` has axis {axis:?}, which is zero or not finite; give a non-zero \
         `<axis xyz=\"…\"/>` (it is normalised)"
    )]
    BadAxis {
        /// The joint.
        joint: String,
        /// The axis as written.
        axis: [f64; 3],
    },
    /// A movable joint on the chain is neither named as actuated nor a mimic of one.
    #[error(
        "joint `{joint}` lies on the finger chain and moves, but is neither in the actuated list \
         nor a <mimic> of an actuated joint; list it or make it fixed"
    )]
    UnlistedJoint {
        /// The joint.
        joint: String,
    },
    /// A mimic joint follows a joint that is not part of this finger.
    #[error(
        "joint `{joint}` mimics `{master}`, which is not an actuated joint of this finger (or the \
         mimic chain loops)"
    )]
    BadMimic {
        /// The mimic joint.
        joint: String,
        /// Its master.
        master: String,
    },
    /// A numeric model parameter is out of range.
    #[error("{what} = {value} is invalid; it must be {expected}")]
    BadParameter {
        /// Which parameter (with its index where relevant).
        what: String,
        /// The value given.
        value: f64,
        /// What would be right.
        expected: &'static str,
    },
    /// The tendon map's size does not match the chain.
    #[error(
        "the tendon map has {map_joints} joints but the finger chain has {chain_joints} actuated \
         joints; they must match"
    )]
    MapMismatch {
        /// Joints of the tendon map.
        map_joints: usize,
        /// Actuated joints of the chain.
        chain_joints: usize,
    },
    /// A guided finger's routing has another number of joints or tendons than its chain and
    /// tendon map.
    #[error(
        "the tendon routing has {routing_joints} joints and {routing_tendons} tendons but the \
         finger has {joints} actuated joints and {tendons} tendons; they must match"
    )]
    RoutingMismatch {
        /// Joints of the routing.
        routing_joints: usize,
        /// Tendons of the routing.
        routing_tendons: usize,
        /// Actuated joints of the chain.
        joints: usize,
        /// Tendons of the map.
        tendons: usize,
    },
    /// A per-tendon or per-finger slice has the wrong length.
    #[error("{what} has {len} entries; expected {expected}")]
    WrongLength {
        /// What was passed.
        what: &'static str,
        /// Entries given.
        len: usize,
        /// Entries expected.
        expected: usize,
    },
    /// The mass matrix is not positive definite (a body without mass or inertia on an axis).
    #[error(
        "the joint-space mass matrix is not positive definite at pivot {pivot} (value {value}); \
         every moving link needs positive mass and inertia about its joint axis"
    )]
    SingularMass {
        /// Zero-based pivot where the Cholesky factorisation failed.
        pivot: usize,
        /// The non-positive pivot value.
        value: f64,
    },
    /// The time step exceeds the model's stability bound.
    #[error(
        "time step {dt} s exceeds the largest stable step {max_stable:.3e} s of this model \
         (limited by the {limited_by}); use a physics step of at most {max_stable:.3e} s (a \
         physics rate of at least {:.0} Hz)", (1.0 / max_stable).ceil()
    )]
    StepTooLarge {
        /// The step requested.
        dt: f64,
        /// The largest stable step derived from the model.
        max_stable: f64,
        /// The dominant stiffness in the bound.
        limited_by: &'static str,
    },
    /// The time step is not a positive finite number.
    #[error("time step {dt} s is invalid; it must be a positive finite number of seconds")]
    BadStep {
        /// The step requested.
        dt: f64,
    },
    /// An entry of the matrices the step bound is derived from (stiffnesses, masses, drive
    /// gains) is NaN or infinite, e.g. k_p = m_a ω_a² overflowing for an absurd drive.
    #[error(
        "the largest stable step cannot be derived: {what} is {value}; the stiffnesses, masses \
         and drive gains of the model must be finite"
    )]
    StepBoundInput {
        /// Which quantity.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// An iterative computation of the step bound (an eigenvalue iteration) did not converge
    /// within its iteration cap.
    #[error(
        "the largest stable step cannot be derived: the {what} did not converge in {iterations} \
         iterations"
    )]
    StepBoundNoConvergence {
        /// Which computation.
        what: &'static str,
        /// The iteration cap.
        iterations: usize,
    },
    /// A command or the state became NaN or infinite; the step was not applied.
    #[error(
        "the simulation faulted: {what} is not finite ({value}); the state was left as it was \
         before the step"
    )]
    NonFinite {
        /// Which quantity.
        what: &'static str,
        /// Its value.
        value: f64,
    },
}
