//! The one error type of the root package: every failure of the `pgk` command, each
//! rendered as one readable line (those of robot files, motions and simulations come
//! from pgk-sim and are shown as they are).

/// Why a command was refused. `Display` gives one
/// line naming the cause (the file and key, the sample and leg, …); legs are numbered 1–6.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A robot file, a motion or a simulation was refused, a file could not be read or
    /// written, or the model refused a state or a robot (pgk-sim's message).
    #[error(transparent)]
    Sim(#[from] pgk_sim::Error),
    /// A command-line value is malformed.
    #[error("{0}")]
    Input(String),
    /// Drawing a plot failed.
    #[error("plot {path}: {message}")]
    Plot {
        /// The image file.
        path: String,
        /// The drawing backend's message.
        message: String,
    },
    /// Deriving or emitting the specialised source failed.
    #[error("generating code: {0}")]
    Codegen(String),
    /// Runs saturated and the command was asked to fail on saturation.
    #[error("{0} run(s) exceed an actuator's capacity (see the warnings above)")]
    Saturated(usize),
    /// Runs interfere or exceed a joint limit and the command was asked to fail on that.
    #[error("{0} run(s) interfere or exceed a joint limit (see the warnings above)")]
    Interference(usize),
    /// Runs exceed the task's tolerance on the deflection of P (`max_deflection_m`).
    #[error("{0} run(s) exceed the tolerance on the deflection of P (see the warnings above)")]
    Deflection(usize),
    /// Serialising JSON failed.
    #[error("writing JSON: {0}")]
    Json(#[from] serde_json::Error),
}

impl Error {
    /// An I/O error on `path`.
    pub fn io(path: impl AsRef<std::path::Path>, source: std::io::Error) -> Error {
        Error::Sim(pgk_sim::Error::io(path, source))
    }

    /// The model refused `context`.
    pub fn model(context: impl Into<String>, source: pgk_generated::Error) -> Error {
        Error::Sim(pgk_sim::Error::model(context, source))
    }
}

/// The package's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;
