//! # sinew-identify
//!
//! From a real hand to its file: fits a finger's tendon parameters (pulley radii, guide-site
//! positions, tendon stiffness, tension-sensor offsets, conduit friction) to a logged motion,
//! says which of them the log cannot determine, and writes the corrected hand file
//! (`docs/identification.md`).

pub mod sites;
