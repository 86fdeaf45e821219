//! What the `pgk` command does, as a library that every front (the command line, the
//! Python package pgk-py, the examples) calls: a run and the paper's test sets
//! ([`run`]), a study ([`study`]), a comparison ([`compare`]), a workspace
//! ([`workspace`]), each reading its inputs, writing its output directory and returning
//! what the command prints; plots with the embedded font ([`plot`]) and
//! the result files (CSV, `summary.json`, the summary table: [`output`]), written so that
//! an output directory is complete or absent ([`outdir`]), never written through a link
//! ([`files`]) and removed when a signal stops the run ([`cleanup`]). The command line
//! itself (clap's flags, printing) is the binary's (`src/main.rs`, `src/cli.rs`) and is
//! not library API; the robot files, motions and simulations it runs are pgk-sim's.
//!
//! Units are SI (m, kg, s, N, rad) unless a name says otherwise; legs are numbered 1–6.
#![deny(missing_docs)]
#![forbid(unsafe_code)]

pub mod c_kit;
pub mod cleanup;
pub mod columnar;
pub mod compare;
pub mod error;
pub mod excite;
pub mod export;
pub mod files;
pub mod identify;
mod identify_plot;
pub mod layout;
pub mod outdir;
pub mod output;
pub mod plot;
pub mod plot_deflection;
pub mod plot_style;
mod plot_text;
pub mod run;
pub mod study;
mod study_curves;
mod study_plot;
pub mod workspace;
pub mod workspace_parquet;
pub mod workspace_plot;

pub use error::{Error, Result};
