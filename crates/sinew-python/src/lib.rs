//! Python bindings of sinew (the `sinew` package's compiled module `sinew._sinew`).
//!
//! One file per Python class group: hands and fingers ([`hand`]), tension distribution
//! ([`distribution`]), controllers ([`control`]), the closed loop ([`closed_loop`]) and
//! scenario runs ([`simulate`]) and identification from logs ([`identify`]). Exceptions are the Python classes of `sinew.errors`
//! ([`errors`]); arrays cross as numpy arrays: inputs are read in place where they are
//! float64 and contiguous, outputs are Rust buffers handed to numpy without a copy.

use pyo3::prelude::*;

mod arrays;
mod batch_arrays;
mod capability;
mod closed_loop;
mod control;
mod distribution;
mod errors;
mod hand;
mod identify;
mod simulate;

/// How much work a long call does between checks for signals (Ctrl-C): `ClosedLoop.tick`,
/// `Distributor.distribute_batch` and `simulate` take the GIL back this often (about) to call
/// `Python::check_signals`, which raises `KeyboardInterrupt`.
pub const SIGNAL_CHECK: std::time::Duration = std::time::Duration::from_millis(10);

/// The compiled part of the `sinew` package (see `sinew/_sinew.pyi`).
#[pymodule]
fn _sinew(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("MAX_JOINTS", sinew_core::MAX_JOINTS)?;
    m.add("METRES_PER_INCH", sinew_core::units::METRES_PER_INCH)?;
    m.add("NEWTONS_PER_LBF", sinew_core::units::NEWTONS_PER_LBF)?;
    m.add(
        "NEWTON_METRES_PER_INCH_LBF",
        sinew_core::units::NEWTON_METRES_PER_INCH_LBF,
    )?;
    m.add("RADIANS_PER_DEGREE", sinew_core::units::RADIANS_PER_DEGREE)?;
    m.add("STANDARD_GRAVITY", sinew_sim::STANDARD_GRAVITY)?;
    // The one table of gain names shared with scenario files.
    let gain_names: Vec<(&str, &str, &str, Vec<&str>)> = sinew_control::GAIN_NAMES
        .iter()
        .map(|g| {
            (
                g.python,
                g.toml,
                g.unit,
                g.laws.iter().map(|l| l.name()).collect(),
            )
        })
        .collect();
    m.add("GAIN_NAMES", gain_names)?;
    m.add_class::<hand::PyFinger>()?;
    m.add_class::<hand::PyHand>()?;
    m.add_class::<distribution::PyDistributor>()?;
    m.add_class::<control::PyFault>()?;
    m.add_class::<control::PyCommand>()?;
    m.add_class::<control::PyFingerController>()?;
    m.add_class::<control::PyHandController>()?;
    m.add_class::<closed_loop::PyClosedLoop>()?;
    m.add_function(wrap_pyfunction!(simulate::simulate_raw, m)?)?;
    m.add_function(wrap_pyfunction!(capability::design_radii, m)?)?;
    m.add_function(wrap_pyfunction!(identify::identify_raw, m)?)?;
    m.add_function(wrap_pyfunction!(identify::excite_raw, m)?)?;
    Ok(())
}
