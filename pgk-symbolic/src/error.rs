//! The one error type of pgk-symbolic.

use core::fmt;

/// What a caller of the engine can get wrong.
#[derive(Clone, Debug, PartialEq)]
pub enum Error {
    /// A constant that is NaN or infinite was given to the engine.
    NonFiniteConstant(f64),
    /// A division (or negative power) whose denominator is the constant zero.
    DivisionByZero,
    /// A constant argument outside a function's real domain, such as `sqrt(-1)`.
    Domain {
        /// The function, for example `"sqrt"`.
        function: &'static str,
        /// The constant argument.
        argument: f64,
    },
    /// Evaluation met a symbol that has no value.
    UnboundSymbol(String),
    /// A symbol name that is not known to the graph.
    UnknownSymbol(String),
    /// An `Id` that does not belong to this graph.
    InvalidId(u32),
    /// Text that the expression parser cannot read; `position` is a byte offset.
    Parse {
        /// Byte offset of the problem in the input.
        position: usize,
        /// What was expected or found.
        message: String,
    },
    /// Vectors or matrices of mismatched sizes.
    Shape(String),
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::NonFiniteConstant(v) => write!(f, "constant {v} is not finite"),
            Error::DivisionByZero => write!(f, "division by the constant zero"),
            Error::Domain { function, argument } => {
                write!(f, "{function}({argument}) is outside the real domain")
            }
            Error::UnboundSymbol(s) => write!(f, "symbol `{s}` has no value"),
            Error::UnknownSymbol(s) => write!(f, "unknown symbol `{s}`"),
            Error::InvalidId(i) => write!(f, "expression id {i} does not belong to this graph"),
            Error::Parse { position, message } => {
                write!(f, "parse error at byte {position}: {message}")
            }
            Error::Shape(s) => write!(f, "shape mismatch: {s}"),
        }
    }
}

impl std::error::Error for Error {}

/// Result with this crate's [`Error`].
pub type Result<T> = core::result::Result<T, Error>;
