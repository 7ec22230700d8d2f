//! Finger controllers (Sec. III). Work in progress.
