//! pgk-codegen: from symbolic expressions to straight-line Rust.
//!
//! **Key design decision:** the generator is a library with a pure entry point,
//! [`generate`] (a graph and function specifications in, source text out), and a
//! prost-build style [`Config`] for build scripts that writes the text to a directory
//! (only when it changed). Between the DAG and the tokens sits a straight-line program
//! ([`lower`]): every shared node computed once, dead nodes never visited, `sin`/`cos`
//! pairs from one `sin_cos`, small integer powers as multiplications. Tokens are built with
//! `quote!`, checked by parsing with `syn` and formatted by `prettyplease`, so the output
//! is readable without rustfmt and identical from run to run.
#![deny(missing_docs)]
#![forbid(unsafe_code)]

pub mod check;
mod config;
mod emit;
pub mod emit_c;
mod emit_lanes;
mod error;
pub mod lower;
pub mod program;
mod spec;
mod varying;

pub use config::{Config, write_if_changed};
pub use emit::{generate, generate_each, op_counts};
pub use emit_c::{CFiles, COptions, generate_c};
pub use emit_lanes::generate_with_lanes;
pub use error::{Error, Result};
pub use spec::{FieldPath, Function, Input, LaneOptions, Math, Model, Options, Output, Scalar};
