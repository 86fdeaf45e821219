//! What the commands write: a CSV of every sample, `summary.json` and a table on stdout.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use serde::Serialize;

use crate::error::{Error, Result};
use pgk_sim::simulate::Run;

/// One run's summary (`summary.json`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunSummary {
    /// The run's label.
    pub label: String,
    /// `max |τ_i(t)|` over time and actuators (N).
    pub max_abs_force: f64,
    /// `min AFI_i(t)` over time and actuators (%).
    pub min_afi: f64,
}

impl RunSummary {
    /// The summary of `run`.
    pub fn of(run: &Run) -> RunSummary {
        RunSummary {
            label: run.label.clone(),
            max_abs_force: run.max_abs_force().value,
            min_afi: run.min_afi().value,
        }
    }
}

/// The CSV header (units in the column names; legs 1–6).
pub fn csv_header() -> String {
    let mut cols: Vec<String> = [
        "run",
        "sample",
        "t_s",
        "s",
        "sd_1_s",
        "sdd_1_s2",
        "X_m",
        "Y_m",
        "Z_m",
        "roll_rad",
        "pitch_rad",
        "yaw_rad",
        "Xd_m_s",
        "Yd_m_s",
        "Zd_m_s",
        "Xdd_m_s2",
        "Ydd_m_s2",
        "Zdd_m_s2",
        "Fx_N",
        "Fy_N",
        "Fz_N",
    ]
    .map(String::from)
    .to_vec();
    for (name, unit) in [
        ("q", "m"),
        ("qd", "m_s"),
        ("qdd", "m_s2"),
        ("tau", "N"),
        ("afi", "pct"),
    ] {
        cols.extend((1..=6).map(|i| format!("{name}{i}_{unit}")));
    }
    cols.join(",")
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_owned()
    }
}

/// Every sample of `runs` as CSV text (one header line, one line per sample).
pub fn csv(runs: &[Run]) -> String {
    let mut out = csv_header();
    out.push('\n');
    for run in runs {
        let label = csv_field(&run.label);
        for s in &run.samples {
            let st = &s.state;
            let mut v: Vec<f64> = vec![st.t, st.s[0], st.s[1], st.s[2]];
            v.extend(st.x.iter());
            v.extend(st.xd.iter().take(3));
            v.extend(st.xdd.iter().take(3));
            v.extend(st.wrench.iter().take(3));
            for vec in [&s.q, &s.qd, &s.qdd, &s.tau, &s.afi] {
                v.extend(vec.iter());
            }
            let _ = write!(out, "{label},{}", s.index);
            for x in v {
                let _ = write!(out, ",{x:e}");
            }
            out.push('\n');
        }
    }
    out
}

/// Writes `text` to `path`.
pub fn write(path: &Path, text: &str) -> Result<()> {
    std::fs::write(path, text).map_err(|e| Error::io(path, e))
}

/// Creates directory `dir` (and parents).
pub fn create_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))
}

/// `summary.json` of the paper run: `{ "fig3": [ {label, max_abs_force, min_afi}, … ], … }`.
pub fn summary_json(figures: &BTreeMap<String, Vec<RunSummary>>) -> Result<String> {
    Ok(serde_json::to_string_pretty(figures)? + "\n")
}

/// The summary as a text table (one row per run).
pub fn table(rows: &[(String, RunSummary)]) -> String {
    let w = rows
        .iter()
        .map(|(_, r)| r.label.chars().count())
        .chain(std::iter::once(7))
        .max()
        .unwrap_or(7);
    let g = rows
        .iter()
        .map(|(f, _)| f.chars().count())
        .chain(std::iter::once(6))
        .max()
        .unwrap_or(6);
    let mut s = format!(
        "{:<g$}  {:<w$}  {:>14}  {:>12}\n",
        "figure", "variant", "max |τ| (N)", "min AFI (%)"
    );
    for (fig, r) in rows {
        let _ = writeln!(
            s,
            "{fig:<g$}  {:<w$}  {:>14.3}  {:>12.3}",
            r.label, r.max_abs_force, r.min_afi
        );
    }
    s
}
