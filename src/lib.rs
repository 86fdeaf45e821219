//! The presentation side of the `pgk` command, as a library so that the examples draw
//! and write the same way the command does: plots with the embedded font ([`plot`]) and
//! the result files (CSV, `summary.json`, the summary table: [`output`]), written so that
//! an output directory is complete or absent ([`outdir`]), never written through a link
//! ([`files`]) and removed when a signal stops the run ([`cleanup`]). The command
//! line itself is the binary's (`src/main.rs`, `src/cli.rs`) and is not library API; the
//! robot files, motions and simulations it runs are pgk-sim's.
//!
//! Units are SI (m, kg, s, N, rad) unless a name says otherwise; legs are numbered 1–6.
#![deny(missing_docs)]
#![forbid(unsafe_code)]

pub mod c_kit;
pub mod cleanup;
pub mod columnar;
pub mod compare;
pub mod error;
pub mod export;
pub mod files;
pub mod layout;
pub mod outdir;
pub mod output;
pub mod plot;
pub mod plot_deflection;
pub mod plot_style;
pub mod study;
mod study_curves;
mod study_plot;
pub mod workspace;
pub mod workspace_parquet;
pub mod workspace_plot;

pub use error::{Error, Result};
