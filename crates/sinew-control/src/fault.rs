//! Faults: bad sensor data or setpoints detected by the tick.

/// Which input a fault was found in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Signal {
    /// Joint positions q.
    JointPosition,
    /// Joint velocities q̇.
    JointVelocity,
    /// Actuator positions x.
    ActuatorPosition,
    /// Actuator velocities ẋ.
    ActuatorVelocity,
    /// Tendon tensions f.
    Tension,
    /// Setpoint q_d.
    DesiredPosition,
    /// Setpoint q̇_d.
    DesiredVelocity,
    /// Setpoint torque.
    SetpointTorque,
}

impl Signal {
    /// The signal's symbol, e.g. `"q"`, `"x_dot"`.
    pub fn name(&self) -> &'static str {
        match self {
            Signal::JointPosition => "q",
            Signal::JointVelocity => "q_dot",
            Signal::ActuatorPosition => "x",
            Signal::ActuatorVelocity => "x_dot",
            Signal::Tension => "f",
            Signal::DesiredPosition => "q_d",
            Signal::DesiredVelocity => "q_dot_d",
            Signal::SetpointTorque => "tau",
        }
    }
}

/// Why a tick produced a safe (holding) command instead of the control law's.
///
/// While a fault is present the command holds the current actuator positions (x_d = x for
/// every finite x, the last valid x otherwise), the integrators are frozen, and the fault is
/// counted; the next tick with valid inputs resumes normal control.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Fault {
    /// The measurement or setpoint is for a different number of joints.
    #[error("{what} is for {got} joints, but the controller has {expected}")]
    WrongSize {
        /// `"measurement"` or `"setpoint"`.
        what: &'static str,
        /// Joints of the controller.
        expected: usize,
        /// Joints given.
        got: usize,
    },
    /// A reading or setpoint value is NaN or infinite.
    #[error("{}[{index}] = {value} is not finite", signal.name())]
    NonFinite {
        /// The input.
        signal: Signal,
        /// Entry index.
        index: usize,
        /// The value found.
        value: f64,
    },
    /// A tension reading is outside the plausibility limits (negative or absurd).
    #[error(
        "tension reading f[{tendon}] = {value} N is outside the plausible range [{min}, {max}] N"
    )]
    TensionOutOfRange {
        /// Tendon index.
        tendon: usize,
        /// The value found.
        value: f64,
        /// Lowest plausible reading.
        min: f64,
        /// Highest plausible reading.
        max: f64,
    },
    /// A position or velocity reading is outside its plausibility limit (finite but absurd).
    #[error(
        "{}[{index}] = {value} is beyond the plausible magnitude {limit} (SensorLimits)",
        signal.name()
    )]
    OutOfRange {
        /// The input.
        signal: Signal,
        /// Entry index.
        index: usize,
        /// The value found.
        value: f64,
        /// The largest plausible magnitude.
        limit: f64,
    },
    /// The law produced a non-finite torque or position (inputs so large that the arithmetic
    /// overflowed).
    #[error("the control law overflowed (finite but extreme inputs); holding position")]
    Overflow,
    /// A finger whose moment arms depend on the posture is at a posture where its tendon map
    /// is not valid (rank-deficient or not tendon-controllable) or where the bounds break
    /// eq. 9: outside the workspace its file was validated over.
    #[error(
        "the tendon map is not valid at the measured posture (not tendon-controllable, or the \
         bounds break eq. 9 there); holding position"
    )]
    Posture,
    /// No new measurement of this finger arrived in time for the tick (lost, late, or a
    /// duplicate or reordered packet of one already used): a hardware loop's holding command
    /// ([`crate::FingerController::hold`]). The next fresh measurement resumes control.
    #[error("no new measurement for {ticks} tick(s) (lost, late or repeated); holding position")]
    NoMeasurement {
        /// Consecutive ticks without a fresh measurement, this one included.
        ticks: u64,
    },
}
