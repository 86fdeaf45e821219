//! The one error type of the root package: every failure of the `pgk` command, each
//! rendered as one readable line (those of robot files, motions and simulations come
//! from pgk-sim and are shown as they are).

/// Why a command was refused. `Display` gives one
/// line naming the cause (the file and key, the sample and leg, …); legs are numbered 1–6.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A robot file, a motion or a simulation was refused (pgk-sim's message).
    #[error(transparent)]
    Sim(#[from] pgk_sim::Error),
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file or directory.
        path: String,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The model refused a single evaluation (`pgk eval`) or a robot.
    #[error("{context}: {source}")]
    Model {
        /// What was being computed.
        context: String,
        /// The model's reason.
        #[source]
        source: pgk_generated::Error,
    },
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
    /// Serialising JSON failed.
    #[error("writing JSON: {0}")]
    Json(#[from] serde_json::Error),
}

impl Error {
    /// An I/O error on `path`.
    pub fn io(path: impl AsRef<std::path::Path>, source: std::io::Error) -> Error {
        Error::Io {
            path: path.as_ref().display().to_string(),
            source,
        }
    }

    /// The model refused `context`.
    pub fn model(context: impl Into<String>, source: pgk_generated::Error) -> Error {
        Error::Model {
            context: context.into(),
            source,
        }
    }
}

/// The package's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;
