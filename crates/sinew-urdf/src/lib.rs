//! Hand description files (URDF + `urn:sinew:tendon:1` annotations). Work in progress.
