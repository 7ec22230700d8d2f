//! # sinew-urdf
//!
//! Hand description files: an ordinary URDF file whose `<robot>` carries tendon annotations
//! in the namespace `urn:sinew:tendon:1`, loaded into a [`Hand`]: the kinematic model
//! (parsed by urdf-rs) plus one validated [`Finger`] per `<sinew:finger>`, each with its
//! [`TendonMap`](sinew_core::TendonMap) (R, W, P⁻¹ = [A a], eqs. 1–3 of Abdallah et al.) and
//! default [`TensionBounds`](sinew_core::TensionBounds) (checked against eq. 9).
//!
//! ```
//! let text = r#"<robot name="demo" xmlns:sinew="urn:sinew:tendon:1">
//!   <link name="base"/> <link name="l1"/> <link name="l2"/>
//!   <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
//!     <axis xyz="0 1 0"/><limit lower="0" upper="1.5" effort="2" velocity="3"/></joint>
//!   <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
//!     <axis xyz="0 1 0"/><limit lower="0" upper="1.5" effort="2" velocity="3"/></joint>
//!   <sinew:finger name="f" joints="j1 j2">
//!     <sinew:tension min="5" max="100"/>
//!     <sinew:tendon name="t1"><sinew:route joint="j1" radius="0.010"/>
//!                             <sinew:route joint="j2" radius="0.008"/></sinew:tendon>
//!     <sinew:tendon name="t2"><sinew:route joint="j1" radius="-0.010"/>
//!                             <sinew:route joint="j2" radius="0.008"/></sinew:tendon>
//!     <sinew:tendon name="t3"><sinew:route joint="j2" radius="-0.012"/></sinew:tendon>
//!   </sinew:finger>
//! </robot>"#;
//! let hand = sinew_urdf::Hand::from_str(text, "demo.urdf")?;
//! let finger = hand.finger("f").unwrap();
//! assert_eq!(finger.joints(), ["j1", "j2"]);
//! assert_eq!(finger.map().radii(1), [0.008, 0.008, -0.012]);
//! assert_eq!(finger.bounds().f_max(), 100.0);
//! # Ok::<(), sinew_urdf::HandError>(())
//! ```
//!
//! The format is documented in `docs/hand-format.md`. Every problem is reported with the
//! file, line and column of the offending element or attribute ([`LoadError`]), and all
//! problems of a file are reported at once ([`HandError`], which displays one
//! `PATH:LINE:COL: error: …` line per problem). No input makes the loader panic.
//!
//! ## What is checked
//! * well-formed XML, root element `<robot>`, and whatever urdf-rs itself checks;
//! * link and joint names unique, parent/child links and `<mimic>` targets defined;
//! * names not empty; numbers physically plausible (masses ≤ 10³ kg, lengths and inertia
//!   entries within ±10³, mimic factors finite within ±10³, colours in [0, 1], …: the ranges
//!   are in [`plausibility`] and `docs/hand-format.md`); no joint mimicking itself or a
//!   non-scalar joint; a link tree at most [`plausibility::MAX_TREE_DEPTH`] deep and at most
//!   [`plausibility::MAX_COLLISION_SHAPES`] collision shapes;
//! * per finger: name unique, joints defined, revolute or continuous, not mimic, listed once
//!   and in one finger only; n + 1 tendons with hand-unique names; routes over the finger's
//!   own joints, once per joint, with finite radii; every joint routed; finite tension
//!   bounds with 0 ≤ f_min < f_max and f_max at least the eq. 9 bound; R of full rank with a
//!   strictly positive null space (tendon-controllable); W (if given) of length n + 1 with a
//!   non-singular P and a positive a;
//! * guide sites (`<sinew:site link xyz>`): none or at least two per tendon, on a defined
//!   link of the finger's chain, three finite coordinates; no segment across a mimic joint,
//!   no pulley radius on a joint the same tendon's sites cross; and, over the joint box
//!   sampled at its corners, centre and a Halton set ([`sinew_core::sample_postures`]),
//!   consecutive sites at least 1 µm apart, R(q) tendon-controllable, and eq. 9 at the worst
//!   sample ([`Finger::workspace`]);
//! * optional tendon parameters (`stiffness`, `damping`, `conduit_friction`, `wrap_angle`)
//!   finite and ≥ 0, `gauge_offset` (N, signed) finite; the optional finger attribute `tension_gauge` is `actuator` or
//!   `finger` ([`TensionGauge`]); no unknown attributes or misplaced elements in the sinew
//!   namespace.
//!
//! ## Limitations
//! * A `<sinew:route>` is a constant signed radius (as in the paper), not pulley geometry.
//!   Guide sites make R depend on the posture, R(q) = R⁰ − ∂l/∂q, with the tendon modelled
//!   as taut straight segments between points fixed in the links: no wrapping around
//!   pulleys or surfaces between sites, no friction or sliding at a site, no sheath
//!   curvature. Sites may sit on the finger's base link and on links moved by its joints
//!   (through its joints, mimics of them and fixed joints); a segment may not cross a mimic
//!   joint. Validity over the joint limits is checked at sampled postures only, not between
//!   them; the limits of a finger without sites are read but not checked.
//! * Of the URDF, only what urdf-rs parses is kept ([`Hand::robot`]); transmissions,
//!   `<gazebo>` and other extension elements are ignored, and so is everything in other
//!   namespaces. Xacro is not expanded: give a plain URDF.
//! * The loader does not check that the links form a tree (single root, no cycles, one
//!   parent per link), that inertias are physically valid (positive definite, triangle
//!   inequality), that masses are positive, that joint axes are non-zero, or that joint
//!   limits contain the working range; nor that mimic joints form no loops. Mesh files
//!   referenced by `<visual>`/`<collision>` are neither opened nor checked.
//! * A joint's axis sign matters for the sign of the radii (positive radius = positive torque
//!   about the URDF axis) but is not cross-checked against the routing.
//! * Prismatic, planar, floating and fixed joints cannot be finger joints; a mimic joint is
//!   passive as far as the tendon model is concerned.
//! * The optional tendon parameters and `tension_gauge` are only range-checked; the tension
//!   distribution does not use them.
//! * Positions are reported for the element or attribute at fault; problems found by
//!   urdf-rs carry no position of their own and are reported at `<robot>`.
//! * Files must be UTF-8; a DTD (`<!DOCTYPE …>`) is rejected as malformed; elements may be
//!   nested at most [`MAX_DEPTH`] levels deep.

mod annotations;
pub mod design;
mod error;
mod finger;
mod hand;
mod kinematics;
pub mod plausibility;
mod sites;
mod source;
mod text_file;

pub use error::{HandError, LoadError, Location, Problem};
pub use finger::{
    DEFAULT_CONDUIT_STATIC_FRICTION, DEFAULT_GAUGE_OFFSET, DEFAULT_TENDON_DAMPING,
    DEFAULT_TENDON_STIFFNESS, DEFAULT_WRAP_ANGLE, Finger, Site, SiteTransform, Tendon,
    TensionGauge, conduit_ratio,
};
pub use hand::{Hand, MAX_DEPTH, MAX_NAME_LEN};
pub use source::SINEW_NS;
pub use text_file::{MAX_FILE_BYTES, read_text_file};

/// Re-export of urdf-rs, whose [`Robot`](urdf_rs::Robot) [`Hand::robot`] returns.
pub use urdf_rs;
