//! Multi-finger simulation (Sec. IV). Work in progress.
