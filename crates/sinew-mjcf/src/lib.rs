//! # sinew-mjcf
//!
//! Exports a sinew hand (a URDF file with `urn:sinew:tendon:1` annotations, loaded into a
//! [`Hand`](sinew_urdf::Hand)) as an [MJCF](https://mujoco.readthedocs.io) model for MuJoCo:
//!
//! * one `<body>` per URDF link, nested as the URDF tree (joint origin → body `pos`/`quat`),
//!   with the link's `<inertial>` (mass, centre of mass, the full inertia tensor rotated into
//!   the body frame) — `<compiler inertiafromgeom="false">`, so geoms never add mass and
//!   MuJoCo's mass matrix is the URDF's;
//! * finger and mimic joints as `hinge` (or `slide`) joints with the URDF axis, limits
//!   (`range`, `limited`), `<dynamics damping>` → `damping`, `friction` → `frictionloss`;
//!   no armature;
//! * each `<mimic>` joint as a joint equality constraint q_mimic = offset + multiplier ·
//!   q_master;
//! * passive joints (movable, but driven by no finger) locked where the simulator locks them,
//!   or kept as free joints ([`PassiveJoints`]);
//! * URDF `<visual>` primitives as visual-only geoms, `<collision>` primitives as collision
//!   geoms, and for links without `<collision>` collision geoms copied from the visuals
//!   ([`MissingCollision`]);
//! * each sinew tendon k as a `<fixed>` tendon with `coef` = R\[i\]\[k\] on the finger's joint
//!   i — or, for a tendon through guide sites (`<sinew:site>`), a `<spatial>` tendon through
//!   `<site>`s in the bodies of the sites' links, whose length is the path length l(q) and
//!   whose moment arms are ∂l/∂q = −R(q) — and one actuator per tendon, pull-only: [`ActuatorKind::Ideal`] (the commanded
//!   tension, a `<motor>`) or [`ActuatorKind::Elastic`] (a drive position servo in series with
//!   the tendon's stiffness, a `<general>` actuator), the force limited to [0, f_max].
//!
//! ```
//! let hand = sinew_urdf::Hand::from_file(concat!(
//!     env!("CARGO_MANIFEST_DIR"),
//!     "/../../hands/examples/planar_2dof.urdf"
//! ))?;
//! let xml = sinew_mjcf::export(&hand, &sinew_mjcf::ExportOptions::default())?;
//! assert!(xml.contains(r#"<fixed name="planar_t1">"#));
//! assert!(xml.contains(r#"<joint joint="joint1" coef="0.01"/>"#));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! ## Sign convention
//!
//! sinew's tendon map says a tension f ≥ 0 applies τ = R f (eq. 1), and the length of
//! tendon taken in at the finger is the excursion e(q) = Rᵀ q (`docs/simulation.md`). A MuJoCo
//! fixed tendon has the length L = Σ_i coef_i q_i, and a tendon actuator with gear g and force
//! F applies qfrc_actuator = g F ∂L/∂q. The export writes **coef = R\[i\]\[k\]** and **gear =
//! 1**, so
//!
//! * MuJoCo's `ten_length[k]` is e_k(q) = (Rᵀ q)_k: it *grows* as the tendon is pulled in
//!   (it is not the tendon's path length, which shrinks by the same amount), and changes by
//!   Rᵀ δq;
//! * the actuator force F is the tension, F = f ∈ [0, f_max] (`forcerange="0 f_max"`), and
//!   qfrc_actuator = R f exactly;
//! * for the elastic actuator, `ctrl` is the drive position x measured like e (pulled in is
//!   positive, the simulator's x), and F = clamp(k (x − e) − c ė, 0, f_max): x = e is "just
//!   taut".
//!
//! A `<spatial>` tendon's length l(q) *shrinks* as the tendon is pulled in, so its actuator
//! has **gear = −1**: the actuator length is −l(q), its moment −∂l/∂q = R(q), and F = f ≥ 0
//! again applies qfrc_actuator = R(q) f. For the elastic actuator the bias's constant term is
//! −k l(0), so that F = clamp(k (x − e) − c ė, 0, f_max) with e(q) = l(0) − l(q), the
//! simulator's excursion of such a tendon (x keeps its meaning). A tendon with both pulley
//! routes and sites has no exact MJCF form (it would need wrapping geometry) and is refused
//! ([`ExportError::MixedTendon`]).
//!
//! ## Limitations
//!
//! * **Meshes are not exported.** A `<mesh>` visual or collision is skipped with a comment
//!   and a note in the [`ExportReport`]; give primitive `<collision>` shapes for contacts.
//!   Visual colours come from a URDF `<material>` colour only (no textures).
//! * **Mimic coupling is a soft constraint** in MuJoCo (an equality constraint), where the
//!   simulator couples the joints exactly; by default its time constant is two physics steps
//!   ([`Solref::Stiff`]), the smallest MuJoCo's documentation recommends.
//! * **Joint limits** are MuJoCo's soft limit constraints (the same `solref`), not the
//!   simulator's spring-damper stops (50 N·m/rad, 0.05 N·m·s/rad); **joint friction** is
//!   MuJoCo's `frictionloss` (a dry-friction constraint), not the simulator's smooth tanh law.
//! * **Elastic actuators**: the damping term acts on ė only (MuJoCo's affine bias has the
//!   actuator length and velocity, not ẋ), and the tension is clamped to [0, f_max], so a
//!   slack tendon that is shortening fast can still carry a small damping force where the
//!   simulator's is exactly 0. There is no conduit (capstan) friction and no drive dynamics
//!   (mass, PD loop, force and speed limits): the servo is ideal.
//! * **Passive joints** are locked at 0 (or the nearer limit) by default, like the simulator's
//!   locked branches; joints above a finger's base are locked there too (the simulator takes
//!   them at 0 for the base pose). Planar and floating joints can only be locked.
//! * **Inertia** must be physical: negative masses, tensors that are not positive
//!   semi-definite or break the triangle inequality are refused ([`ExportError::BadInertia`]),
//!   because MuJoCo refuses them. A moving body whose weld group (itself and the bodies fixed
//!   to it) has no link with a mass and a positive-definite inertia is padded with
//!   [`PAD_INERTIA`] (and [`PAD_MASS`] if massless), which MuJoCo needs and the simulator does
//!   not; such a body is listed in the report's notes. Near MuJoCo's bounds (a moment within
//!   rounding of the triangle inequality, a near-zero moment) the inertia is written as
//!   principal axes and balanced principal moments, which MuJoCo accepts exactly.
//! * **MuJoCo's limits** (docs/mujoco.md, "What MuJoCo refuses"): axes are written as unit
//!   vectors (MuJoCo refuses axes shorter than [`MJ_MIN_AXIS`]); colours are clamped to
//!   [0, 1]; a body tree deeper than [`MJ_MAX_BODY_DEPTH`] is refused
//!   ([`ExportError::TooDeep`]); `<size memory>` is written when the collision geometry can
//!   make more contacts than MuJoCo's default arena holds.
//! * The URDF `effort` and `velocity` limits, `<calibration>`, `<safety_controller>`,
//!   transmissions and Gazebo extensions are not exported; neither are the finger's f_min,
//!   W or conduit parameters (controller and simulator matters). Contact parameters,
//!   `armature` and joint `ref` are MuJoCo's defaults (0 for the last two).
//! * The links must form a tree ([`ExportError::NotATree`]); several root links become
//!   several bodies fixed in the world. A root link called `world` (a common URDF idiom) is
//!   MuJoCo's world body itself; a link called `world` elsewhere is refused.

mod error;
mod export;
mod math;
mod options;
mod xml;

pub use error::ExportError;
pub use export::{
    Export, ExportReport, MJ_MAX_BODY_DEPTH, MJ_MIN_AXIS, PAD_INERTIA, PAD_MASS, export,
    export_with_report,
};
pub use options::{
    ActuatorKind, DEFAULT_GRAVITY, DEFAULT_TENDON_DAMPING, DEFAULT_TENDON_STIFFNESS,
    DEFAULT_TIMESTEP, ExportOptions, Integrator, MissingCollision, PassiveJoints, Solref,
};
