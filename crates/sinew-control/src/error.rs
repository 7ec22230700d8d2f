//! Typed errors for building and re-configuring controllers.

#[cfg(feature = "alloc")]
use alloc::{boxed::Box, string::String};

use sinew_core::BoundsError;

/// Why a controller configuration, a gain update or an input buffer was rejected.
///
/// Returned by construction and by the setters; the tick itself never fails (bad sensor data
/// becomes a [`crate::Fault`] in the command).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ControlError {
    /// A gain vector has the wrong number of entries.
    #[error(
        "gain `{gain}` has {len} entries, but this finger has {expected} joints (give one per \
         joint, or one value for all)"
    )]
    WrongGainCount {
        /// Name of the gain (e.g. `"stiffness"`).
        gain: &'static str,
        /// Entries given.
        len: usize,
        /// Entries required.
        expected: usize,
    },
    /// A gain is NaN or infinite.
    #[error(
        "gain `{gain}`[{index}] = {value} is not a finite number; gains must be finite SI values"
    )]
    NonFiniteGain {
        /// Name of the gain.
        gain: &'static str,
        /// Entry index (0 for scalars).
        index: usize,
        /// The value found.
        value: f64,
    },
    /// A gain is negative.
    #[error("gain `{gain}`[{index}] = {value} is negative; gains must be ≥ 0")]
    NegativeGain {
        /// Name of the gain.
        gain: &'static str,
        /// Entry index (0 for scalars).
        index: usize,
        /// The value found.
        value: f64,
    },
    /// The control period is not a positive finite number of seconds.
    #[error("control period {value} s is not valid; it must be a finite number of seconds > 0")]
    InvalidPeriod {
        /// The value found.
        value: f64,
    },
    /// The tension bounds are invalid for this finger (including eq. 9).
    #[error("tension bounds rejected: {0}")]
    Bounds(#[from] BoundsError),
    /// The sensor plausibility limits do not contain the tension bounds or are not finite.
    #[error(
        "sensor limits [{min_tension}, {max_tension}] N are not valid: they must be finite and \
         contain the tension bounds [{f_min}, {f_max}] N (min_tension ≤ f_min, max_tension ≥ \
         f_max), and the position and velocity limits finite and > 0"
    )]
    InvalidSensorLimits {
        /// Lowest plausible tension reading given.
        min_tension: f64,
        /// Highest plausible tension reading given.
        max_tension: f64,
        /// Lower tension bound.
        f_min: f64,
        /// Upper tension bound.
        f_max: f64,
    },
    /// A routing (R(q)) for another number of joints than the tendon map.
    #[error("the routing has {routing} joints but the tendon map has {map}")]
    RoutingMismatch {
        /// Joints of the map.
        map: usize,
        /// Joints of the routing.
        routing: usize,
    },
    /// A setter was called for a gain the controller's law does not have.
    #[error("gain `{gain}` does not exist for the {law} law; it has {expected}")]
    GainNotInLaw {
        /// The gain the caller tried to set.
        gain: &'static str,
        /// The controller's law.
        law: &'static str,
        /// What the law does have.
        expected: &'static str,
    },
    /// An input slice (q, x, f, …) has the wrong length.
    #[error("`{signal}` has {len} entries, but {expected} are needed")]
    WrongSignalLength {
        /// Name of the signal.
        signal: &'static str,
        /// Entries given.
        len: usize,
        /// Entries required.
        expected: usize,
    },
    /// More joints than [`sinew_core::MAX_JOINTS`].
    #[error("{joints} joints requested; at most {max} are supported")]
    TooManyJoints {
        /// Joints requested.
        joints: usize,
        /// The supported maximum.
        max: usize,
    },
    /// A finger's controller could not be built (in a hand). Needs the `alloc` feature.
    #[cfg(feature = "alloc")]
    #[error("finger `{finger}`: {source}")]
    Finger {
        /// The finger's name.
        finger: String,
        /// Why.
        source: Box<ControlError>,
    },
    /// A hand was given a different number of configurations than it has fingers.
    #[error(
        "{given} controller configurations for a hand of {fingers} fingers (give one per finger)"
    )]
    ConfigCount {
        /// Configurations given.
        given: usize,
        /// Fingers of the hand.
        fingers: usize,
    },
    /// A plant property given to [`crate::DefaultGains::derive`] is not finite and > 0.
    #[error("plant value `{what}`[{index}] = {value} is not valid; it must be finite and > 0")]
    InvalidPlant {
        /// Which value.
        what: &'static str,
        /// Entry index.
        index: usize,
        /// The value found.
        value: f64,
    },
    /// A tension-gauge offset is not finite (`HandController::set_gauge_offsets`).
    #[error("gauge offset of finger {finger}, tendon {tendon} is {value} N; it must be finite")]
    InvalidGaugeOffset {
        /// The finger's index.
        finger: usize,
        /// The tendon's index in the finger.
        tendon: usize,
        /// The value given.
        value: f64,
    },
    /// Two fingers of a hand share a name. Needs the `alloc` feature.
    #[cfg(feature = "alloc")]
    #[error("finger name `{name}` is used twice; finger names must be unique within a hand")]
    DuplicateFinger {
        /// The repeated name.
        name: String,
    },
}
