//! The Python package `pgk` (its native module `pgk._pgk`): the robot's checked API over
//! numpy arrays ([`robot`], [`arrays`]), and the runs, paper reproductions and studies of
//! the root package's library ([`runs`]), so that the Python front and the command line
//! write the same files. Rust errors become `pgk.Error` subclasses ([`errors`]) with the
//! command's one-line message.
//!
//! Units are SI (m, kg, s, N, rad); poses are (X, Y, Z, a1, a2, a3) in the robot's
//! convention; legs and actuators are numbered 1–6 in messages, 0–5 as array indices.

pub mod arrays;
pub mod errors;
mod params;
pub mod robot;
pub mod runs;

use pyo3::prelude::*;

/// The native module.
#[pymodule]
fn _pgk(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<robot::Robot>()?;
    errors::register(m)?;
    m.add("STATUS", arrays::STATUS_NAMES.to_vec())?;
    m.add("BATCH_BLOCK", arrays::BLOCK)?;
    m.add_function(wrap_pyfunction!(runs::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(runs::paper, m)?)?;
    m.add_function(wrap_pyfunction!(runs::study, m)?)?;
    m.add_function(wrap_pyfunction!(runs::study_merge, m)?)?;
    m.add_function(wrap_pyfunction!(runs::study_designs, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
