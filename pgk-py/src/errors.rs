//! The exceptions of `pgk`: every Rust error becomes a [`Error`] subclass whose message is
//! the one line the `pgk` command prints after `error: `.

use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;

create_exception!(
    pgk,
    Error,
    PyException,
    "Every error of pgk's Rust core (the message is the one line `pgk` prints)."
);
create_exception!(
    pgk,
    ModelError,
    Error,
    "The model refused a state or a robot: unreachable, out of stroke, singular, non-finite."
);
create_exception!(
    pgk,
    InputError,
    Error,
    "A robot, motion, trajectory or study file, or a value given, was refused."
);
create_exception!(
    pgk,
    FileError,
    Error,
    "A file could not be read or written."
);
create_exception!(
    pgk,
    CheckError,
    Error,
    "Runs saturated, interfered or deflected beyond a tolerance that was asked to fail."
);

/// The exception of a root-package error, with its one-line message (the paths of staging
/// directories written as the output directory's, as the command does).
pub fn from_pgk(e: &pgk::Error) -> PyErr {
    let message = pgk::outdir::as_given(&e.to_string()).replace('\n', " ");
    match e {
        pgk::Error::Sim(s) => from_sim_message(s, message),
        pgk::Error::Saturated(_) | pgk::Error::Interference(_) | pgk::Error::Deflection(_) => {
            CheckError::new_err(message)
        }
        pgk::Error::Input(_) => InputError::new_err(message),
        pgk::Error::Plot { .. } | pgk::Error::Json(_) => FileError::new_err(message),
        pgk::Error::Codegen(_) => Error::new_err(message),
    }
}

/// The exception of a pgk-sim error.
pub fn from_sim(e: &pgk_sim::Error) -> PyErr {
    from_sim_message(e, e.to_string().replace('\n', " "))
}

fn from_sim_message(e: &pgk_sim::Error, message: String) -> PyErr {
    match e {
        pgk_sim::Error::Io { .. } => FileError::new_err(message),
        pgk_sim::Error::Model { .. }
        | pgk_sim::Error::Sample { .. }
        | pgk_sim::Error::Pose { .. } => ModelError::new_err(message),
        _ => InputError::new_err(message),
    }
}

/// The exception of the model's refusal of `what`.
pub fn from_model(e: &pgk_generated::Error) -> PyErr {
    ModelError::new_err(e.to_string().replace('\n', " "))
}

/// Adds the exceptions to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("Error", py.get_type::<Error>())?;
    m.add("ModelError", py.get_type::<ModelError>())?;
    m.add("InputError", py.get_type::<InputError>())?;
    m.add("FileError", py.get_type::<FileError>())?;
    m.add("CheckError", py.get_type::<CheckError>())?;
    Ok(())
}
