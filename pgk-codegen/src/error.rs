//! The one error type of pgk-codegen.

use core::fmt;
use std::path::PathBuf;

/// What can go wrong while deriving a model or generating code from it.
#[derive(Debug)]
pub enum Error {
    /// The symbolic engine rejected an operation (division by zero, domain error, …).
    Symbolic(pgk_symbolic::Error),
    /// An output depends on a symbol that none of the function's inputs provides.
    UnboundSymbol {
        /// The function being generated.
        function: String,
        /// The symbol's name.
        symbol: String,
    },
    /// A constant in an output is NaN or infinite.
    NonFiniteConstant {
        /// The function being generated.
        function: String,
        /// The constant.
        value: f64,
    },
    /// A finite constant that the chosen scalar type cannot hold: it rounds to an
    /// infinity, or from non-zero to zero.
    ConstantOutOfRange {
        /// The function being generated.
        function: String,
        /// The constant.
        value: f64,
        /// The scalar type.
        scalar: crate::Scalar,
    },
    /// A function, input or output name is not a Rust identifier, or names clash.
    InvalidName(String),
    /// The model is inconsistent (wrong sizes, a missing output, …).
    Model(String),
    /// The emitted tokens did not parse as Rust; a bug in the generator.
    Syntax(String),
    /// Writing the generated file failed.
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Symbolic(e) => write!(f, "symbolic engine: {e}"),
            Error::UnboundSymbol { function, symbol } => {
                write!(
                    f,
                    "function `{function}` depends on `{symbol}`, which no input provides"
                )
            }
            Error::NonFiniteConstant { function, value } => {
                write!(
                    f,
                    "function `{function}` contains the non-finite constant {value}"
                )
            }
            Error::ConstantOutOfRange {
                function,
                value,
                scalar,
            } => {
                write!(
                    f,
                    "function `{function}` contains the constant {value}, which {} cannot hold",
                    scalar.name()
                )
            }
            Error::InvalidName(n) => write!(f, "invalid name: {n}"),
            Error::Model(m) => write!(f, "invalid model: {m}"),
            Error::Syntax(m) => write!(f, "generated code does not parse (generator bug): {m}"),
            Error::Io { path, source } => write!(f, "{}: {source}", path.display()),
        }
    }
}

impl std::error::Error for Error {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Error::Symbolic(e) => Some(e),
            Error::Io { source, .. } => Some(source),
            _ => None,
        }
    }
}

impl From<pgk_symbolic::Error> for Error {
    fn from(e: pgk_symbolic::Error) -> Self {
        Error::Symbolic(e)
    }
}

/// Result with this crate's [`Error`].
pub type Result<T> = core::result::Result<T, Error>;
