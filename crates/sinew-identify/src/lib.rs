//! # sinew-identify
//!
//! From a real hand to its file: fits a finger's tendon parameters (pulley radii, guide
//! sites, tendon stiffness, tension-gauge offsets, conduit friction) to a logged motion, says which of them
//! the log cannot determine, and writes the corrected hand file (`docs/identification.md`).
//!
//! ## The model
//!
//! Per tendon k of a pulley finger, at every row of the log ([`Log`]):
//!
//! x_k = c_k + Σ_i R_ik q_i + (f_k − o_k) · e^{−β_k w_k} / k_k
//!
//! * x_k the actuator position, q the joint angles, f_k the gauge's tension (eq. 15's plant,
//!   f = k (x − Rᵀq), with the excursion Rᵀq of eq. 21);
//! * c_k a constant (where the actuator sits at q = 0 with the tendon just taut);
//! * o_k the gauge's offset (it reads f + o);
//! * β_k = μ_k Θ_k the conduit's capstan exponent (`docs/simulation.md`), w_k ∈ [−1, 1] its
//!   friction state: the Dahl model of `sinew_sim::conduit` (with μ_s = μ_c, presliding s₀)
//!   driven by the tendon's sliding ½ (ẋ_k + ė_k), integrated from the log. The gauge on the
//!   actuator side reads e^{β w} times the finger-side tension that stretches the tendon;
//!   on the finger side, β drops out (friction is then not observable).
//!
//! Given β_k the equation is linear in (c_k, R_·k, 1/k_k): a linear least-squares fit (SVD
//! with unit-norm columns); β_k is found by a one-dimensional search of the residual over
//! [0, 3] (the linear part eliminated: variable projection). No nonlinear least-squares
//! crate is needed for pulley fingers. Each tendon's equation is one channel: its rows are
//! weighted equally and its noise σ_k is estimated from its residuals (standard errors
//! σ_k² (JᵀJ)⁻¹, J the Jacobian including ∂/∂β). The offsets come from the torque balance at
//! quasi-static rows, R D (f − o) = g(q) + F tanh(q̇/ω_f) with D = diag(e^{−β w}), g the
//! gravity torque of the file's masses (sinew-sim's RNEA) and F each joint's Coulomb friction
//! (fitted alongside: a creeping joint is held partly by it), with Huber weights (rows pressed
//! against something break the balance); the two fits alternate three times.
//!
//! A finger with guide sites goes through [`sites::fit_sites`] (x_k = e_k(q; sites) + c_k +
//! f_k/k_k, Levenberg–Marquardt), on the finger-side tensions of the file's conduit friction;
//! its tendons without sites as above. Friction and offsets are not fitted for it yet.
//!
//! ASSUMPTIONS (not in the paper): the Dahl friction model with the simulator's presliding
//! distance and μ_s = μ_c; tendon damping neglected in the excursion equation; joint friction
//! of the simulator's tanh form; the quasi-static thresholds of [`IdentifyOptions`].
//!
//! [`write_hand`] writes the determined values into the hand file, the offsets as each
//! tendon's `gauge_offset` (the minimum-norm estimate: zero along an unobservable
//! combination), which the closed loop and the hardware loop subtract from the readings.
//!
//! ## What a log cannot determine
//!
//! * Offsets along the null vector of R D: with the friction states constant, R D o = 0 for
//!   o ∝ D⁻¹ W (W the null vector of R): an offset there looks like internal tension at rest.
//!   [`OffsetFit::unobservable`] names these directions; the estimate has no component along
//!   them ([`OffsetFit::observable_part`] projects a truth for comparison).
//! * In the excursion equation, o_k/k_k merges with c_k while w_k is constant.
//! * A radius whose joint never moved, a stiffness whose tension never changed, friction of
//!   a tendon that never slid: dropped from the fit (the file's value kept) and listed in
//!   [`Identification::undetermined`].
//! * Friction with the gauges on the finger side.
//! * The offsets to better than about (joint friction)/(radius) without the joint-friction
//!   term; with it, to the noise (0.01–0.04 N in the tests).
//!
//! ## Example
//!
//! ```no_run
//! use sinew_identify::{IdentifyOptions, Log, LogColumns, identify, write_hand};
//! use sinew_urdf::Hand;
//!
//! let text = std::fs::read_to_string("hand.urdf").unwrap();
//! let hand = Hand::from_str(&text, "hand.urdf").unwrap();
//! let finger = hand.finger("index").unwrap();
//! let csv = std::fs::read_to_string("index.csv").unwrap();
//! let log = Log::from_csv(&csv, &LogColumns::of_finger(finger)).unwrap();
//! let id = identify(&hand, "index", &log, &IdentifyOptions::default()).unwrap();
//! for t in &id.tendons {
//!     println!("{}: k = {:.0} ± {:.0} N/m", t.name, t.stiffness.value, t.stiffness.std_error);
//! }
//! let corrected = write_hand(&text, "hand.urdf", &id).unwrap();
//! std::fs::write("hand-identified.urdf", corrected).unwrap();
//! ```

pub mod excite;
pub mod fit;
pub mod log;
pub mod report;
pub mod residuals;
pub mod sites;
pub mod write;

pub use excite::{ExciteError, ExciteOptions, excitation_scenario};
pub use fit::{
    Estimate, FitSet, Identification, IdentifyError, IdentifyOptions, OffsetFit, Quantity,
    TendonFit, identify,
};
pub use log::{Log, LogColumns, LogError, MIN_ROWS};
pub use residuals::excursion_residuals;
pub use write::{WriteError, write_hand};
