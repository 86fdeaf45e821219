//! The 6-PGK parallel robot: the hand-written reference model, the paper's
//! simulations and the `pgk` command line.
//!
//! - [`robot_file`]: robot files (TOML, MODEL.md section 8) → [`pgk_params::Design`].
//! - [`motion`]: the paper's test motions (MODEL.md section 6): paths, laws, cutting force.
//! - [`simulate`]: inverse dynamics along a motion, and parallel sweeps.
//! - [`paper`]: the six test sets of the paper's Fig. 3–8.
//! - [`plot`], [`output`]: plots (SVG, PNG), CSV, summary.json and the summary table.
//! - [`cli`]: the `pgk` command.
//!
//! Units are SI (m, kg, s, N, rad) unless a name says otherwise; legs are numbered 1–6.

pub mod reference;

pub mod cli;
pub mod error;
pub mod motion;
pub mod output;
pub mod paper;
pub mod plot;
pub mod robot_file;
pub mod simulate;
mod tomlio;

pub use error::{Error, Result};
