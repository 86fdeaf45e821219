//! `pgk study`: a study's files. `results.csv` (one row per design × task, written in
//! design order as the designs finish), then `ranking.csv`, `summary.json` and the
//! pictures, all computed from `results.csv` read back, so that a single run, a resumed
//! run and a merge of shards rank exactly the same rows the same way.
//!
//! **Key design decision:** a study writes into a *resumable* staging directory
//! ([`crate::outdir::OutputDir::create_resumable`]) holding `run.json` (what study it
//! is: [`RunRecord`], written first) and the rows so far. A run that stops for any reason
//! and at any moment (Ctrl-C, SIGKILL, a full disk) leaves it; `--resume` cuts
//! `results.csv` back to its last complete design and continues from there, or, when
//! every design is there, writes the files after the rows again and commits. Once a run
//! has written its record, nothing is removed from the staging directory before its
//! commit (a run starting afresh empties it with the record last), so no moment leaves a
//! state `--resume` cannot read. Rows are a pure function of the study and the design, so the
//! finished files are byte-identical to those of an uninterrupted run.

use std::io::{BufRead as _, Write as _};
use std::path::{Path, PathBuf};

use pgk_sim::export::Provenance;
use pgk_sim::metric::Metric;
use pgk_sim::rank::{Entry, Ranking};
use pgk_sim::sizing::{ActuatorSizing, RunSizing};
use pgk_sim::study::{AxisValue, Study};
use rayon::prelude::*;
use sha2::{Digest as _, Sha256};

use crate::columnar::ResultsParquet;
use crate::error::{Error, Result};
use crate::outdir::OutputDir;
use crate::output::{self, decimal};

/// The file of the rows.
pub const RESULTS: &str = "results.csv";
/// The record of the run ([`RunRecord`]): written first into a staging directory, so
/// that it says what study a partial run is, and kept in the output as its provenance.
const RUN: &str = "run.json";

/// `run.json` of a study: what reproduces its output and what a partial run must match to
/// be continued.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RunRecord {
    /// The version of pgk that wrote it.
    pub pgk_version: String,
    /// The command line that began the study (a resumed run keeps its first run's).
    pub command: Vec<String>,
    /// SHA-256 (hex) of the pgk version, the study file, the robot file and the shard:
    /// `--resume` continues a partial run only when its record has this run's.
    pub study_fingerprint: String,
    /// The study file's absolute path (what `pgk study export` reads the study from;
    /// empty in a record written before it was recorded).
    #[serde(default)]
    pub study_file: String,
    /// SHA-256 (hex) of the study file's text.
    #[serde(default)]
    pub study_sha256: String,
    /// SHA-256 (hex) of the robot file's text.
    #[serde(default)]
    pub robot_sha256: String,
    /// SHA-256 (hex) of each trajectory task's CSV file, in task order (none without
    /// trajectory tasks).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub trajectory_sha256: Vec<String>,
    /// The shard `[k, n]` of a `--shard k/n` run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<[u64; 2]>,
}

impl RunRecord {
    /// The record of this pgk running `study` as `shard`, recording `command` as the
    /// command line [default: this process's].
    fn of(study: &Study, shard: Option<(u64, u64)>, command: Option<&[String]>) -> RunRecord {
        // The text that was loaded and checked, not the file read again.
        let text = study.text.as_bytes();
        RunRecord {
            pgk_version: env!("CARGO_PKG_VERSION").to_owned(),
            command: command.map_or_else(output::command_line, <[String]>::to_vec),
            study_fingerprint: fingerprint(text, study, shard),
            study_file: std::path::absolute(&study.path)
                .unwrap_or_else(|_| study.path.clone())
                .display()
                .to_string(),
            study_sha256: sha256_hex(text),
            robot_sha256: sha256_hex(study.robot_text.as_bytes()),
            trajectory_sha256: trajectory_hashes(study),
            shard: shard.map(|(k, n)| [k, n]),
        }
    }

    /// The record of a run in `dir`, if it has one pgk can read (a regular file, not a
    /// link).
    pub fn read(dir: &Path) -> Option<RunRecord> {
        let text = crate::files::read_own(&dir.join(RUN)).ok()?;
        serde_json::from_str(&text).ok()
    }

    /// Why a shard with this record is not of the study `ours` describes, if it is not:
    /// the first of the version, the study file, the robot file and the shard that
    /// differs.
    fn differs_from(&self, ours: &RunRecord) -> Option<String> {
        if self.pgk_version != ours.pgk_version {
            Some(format!(
                "written by pgk {}, not {}",
                self.pgk_version, ours.pgk_version
            ))
        } else if self.study_sha256 != ours.study_sha256 {
            Some("run with another study file (its text differs from the one given)".into())
        } else if self.robot_sha256 != ours.robot_sha256 {
            Some("run with another robot file (its text differs from the study's)".into())
        } else if self.trajectory_sha256 != ours.trajectory_sha256 {
            Some(
                "run with another trajectory file (the text of a trajectory task's CSV differs from the study's)"
                    .into(),
            )
        } else if self.shard != ours.shard {
            Some(format!(
                "run as shard {}, not {}",
                self.shard
                    .map_or("none".into(), |[k, n]| format!("{k}/{n}")),
                ours.shard
                    .map_or("none".into(), |[k, n]| format!("{k}/{n}"))
            ))
        } else if self.study_fingerprint != ours.study_fingerprint {
            Some("its study fingerprint differs".into())
        } else {
            None
        }
    }

    /// Writes it as `dir/run.json`.
    fn write(&self, dir: &Path) -> Result<()> {
        output::write(
            &dir.join(RUN),
            &(serde_json::to_string_pretty(self)? + "\n"),
        )
    }
}

/// The axis columns of a study's results: one per axis named by its key, or `key[1]` …
/// `key[6]` for an axis with per-leg values.
#[derive(Clone, Debug, PartialEq)]
pub struct AxisColumns {
    /// Their names, in order.
    pub names: Vec<String>,
    /// Per axis: whether it has per-leg columns.
    pub per_leg: Vec<bool>,
}

impl AxisColumns {
    /// The columns of `study`'s axes.
    pub fn of(study: &Study) -> AxisColumns {
        let per_leg: Vec<bool> = study
            .axes
            .iter()
            .map(|a| a.values.iter().any(|v| matches!(v, AxisValue::Legs(_))))
            .collect();
        let names = study
            .axes
            .iter()
            .zip(&per_leg)
            .flat_map(|(a, &legs)| {
                if legs {
                    (1..=6)
                        .map(|i| format!("{}[{i}]", a.key))
                        .collect::<Vec<_>>()
                } else {
                    vec![a.key.clone()]
                }
            })
            .collect();
        AxisColumns { names, per_leg }
    }

    /// The header cells, CSV-quoted where needed, joined by commas.
    pub fn header(&self) -> String {
        let cells: Vec<String> = self.names.iter().map(|n| output::csv_field(n)).collect();
        cells.join(",")
    }

    /// Design `d`'s values in these columns.
    pub fn values(&self, study: &Study, d: u64) -> Vec<f64> {
        let choice = study.choice(d);
        let mut cols = Vec::with_capacity(self.names.len());
        for ((a, &c), &legs) in study.axes.iter().zip(&choice).zip(&self.per_leg) {
            match (&a.values[c], legs) {
                (AxisValue::One(x), false) => cols.push(*x),
                (AxisValue::One(x), true) => cols.extend([*x; 6]),
                (AxisValue::Legs(l), _) => cols.extend(l),
            }
        }
        cols
    }

    /// Design `d`'s values as CSV cells.
    pub fn csv(&self, study: &Study, d: u64) -> String {
        let v: Vec<String> = self.values(study, d).into_iter().map(decimal).collect();
        v.join(",")
    }
}

/// Design `d`'s axis values as JSON (`{key: value or [six]}`).
pub fn axis_json(study: &Study, d: u64) -> serde_json::Value {
    let choice = study.choice(d);
    let mut m = serde_json::Map::new();
    for (a, &c) in study.axes.iter().zip(&choice) {
        let v = match &a.values[c] {
            AxisValue::One(x) => serde_json::json!(x),
            AxisValue::Legs(l) => serde_json::json!(l),
        };
        m.insert(a.key.clone(), v);
    }
    serde_json::Value::Object(m)
}

/// The metric columns of the results: `<metric>_<leg>` for each per-actuator metric and
/// leg ([`Metric::ACTUATOR`]), then the run-level ones ([`Metric::RUN`]).
pub fn metric_columns() -> Vec<String> {
    let mut cols = Vec::new();
    for m in Metric::ACTUATOR {
        cols.extend((1..=6).map(|leg| format!("{}_{leg}", m.key())));
    }
    cols.extend(Metric::RUN.map(|m| m.key().to_owned()));
    cols
}

/// The header line of `results.csv` (with its newline).
pub fn results_header(study: &Study) -> String {
    format!(
        "design,{},task,feasible,reason,{}\n",
        AxisColumns::of(study).header(),
        metric_columns().join(",")
    )
}

/// A metric's cell appended to `s`: [`decimal`], empty for NaN (a time of a static pose
/// grid).
fn push_cell(s: &mut String, x: f64) {
    if !x.is_nan() {
        output::push_decimal(s, x);
    }
}

/// One row of the results: design, axes (as [`AxisColumns::csv`]), task, feasibility,
/// reason, metrics. Built in one string (no string per cell).
pub fn row(
    d: u64,
    axes: &str,
    task: &str,
    result: &std::result::Result<RunSizing, String>,
) -> String {
    use std::fmt::Write as _;
    let task = output::csv_field(task);
    let mut s = String::with_capacity(2048);
    match result {
        Ok(z) => {
            // The empty reason, then a comma before each metric.
            let _ = write!(s, "{d},{axes},{task},true,");
            for m in Metric::ACTUATOR {
                for a in &z.actuators {
                    s.push(',');
                    push_cell(&mut s, m.of_actuator(a));
                }
            }
            let _ = write!(s, ",{}", z.saturated);
            // `saturated` is Metric::RUN's first, written above as true or false.
            for m in &Metric::RUN[1..] {
                s.push(',');
                push_cell(&mut s, m.worst_in(z));
            }
        }
        Err(reason) => {
            // One line per row, whatever the message.
            let reason = reason.replace(['\n', '\r'], " ");
            let _ = write!(s, "{d},{axes},{task},false,{}", output::csv_field(&reason));
            for _ in 0..Metric::ACTUATOR.len() * 6 + Metric::RUN.len() {
                s.push(',');
            }
        }
    }
    s.push('\n');
    s
}

/// The rows of designs `evaluated` (each design's rows in task order), written to `w`:
/// what `pgk study` writes for each chunk of designs.
///
/// # Errors
/// The writer's.
pub fn write_rows(
    w: &mut impl std::io::Write,
    study: &Study,
    columns: &AxisColumns,
    evaluated: &Evaluated,
) -> std::io::Result<()> {
    for (d, tasks) in evaluated {
        let axes = columns.csv(study, *d);
        for (t, r) in study.tasks.iter().zip(tasks) {
            w.write_all(row(*d, &axes, &t.name, r).as_bytes())?;
        }
    }
    Ok(())
}

/// One row of `results.csv`, read back.
#[derive(Clone, Debug, PartialEq)]
pub struct ResultRow {
    /// The design's index.
    pub design: u64,
    /// The task's name.
    pub task: String,
    /// Its metrics, or why it failed.
    pub result: std::result::Result<RunSizing, String>,
}

/// Reads the rows of a `results.csv` with a known header.
#[derive(Clone, Debug)]
pub struct RowReader {
    task: usize,
    feasible: usize,
    reason: usize,
    /// First metric column.
    metrics: usize,
}

impl RowReader {
    /// A reader for `study`'s results, whose header must be `header` (without its
    /// newline).
    pub fn new(study: &Study, header: &str) -> std::result::Result<RowReader, String> {
        let expected = results_header(study);
        if header != expected.trim_end() {
            return Err("its columns are not those of this study".into());
        }
        let cells = output::csv_cells(header);
        let at = |name: &str| cells.iter().position(|c| c == name).unwrap_or(0);
        let reason = at("reason");
        Ok(RowReader {
            task: at("task"),
            feasible: at("feasible"),
            reason,
            metrics: reason + 1,
        })
    }

    /// The row of `line`, or what is wrong with it.
    pub fn read(&self, line: &str) -> std::result::Result<ResultRow, String> {
        let cells = output::csv_cells(line);
        let n = self.metrics + Metric::ACTUATOR.len() * 6 + Metric::RUN.len();
        if cells.len() != n {
            return Err(format!("{} cells, expected {n}", cells.len()));
        }
        let design = cells[0]
            .parse()
            .map_err(|_| "a design that is not a number")?;
        let task = cells[self.task].clone().into_owned();
        let num = |c: &str| -> std::result::Result<f64, String> {
            if c.is_empty() {
                Ok(f64::NAN)
            } else {
                c.parse().map_err(|_| format!("`{c}` is not a number"))
            }
        };
        let result = match &*cells[self.feasible] {
            "false" => Err(cells[self.reason].clone().into_owned()),
            "true" => {
                let mut actuators: [ActuatorSizing; 6] = core::array::from_fn(|i| ActuatorSizing {
                    leg: i + 1,
                    ..ActuatorSizing::default()
                });
                let mut k = self.metrics;
                for m in Metric::ACTUATOR {
                    for a in &mut actuators {
                        m.set_actuator(a, num(&cells[k])?);
                        k += 1;
                    }
                }
                let saturated = match &*cells[k] {
                    "true" => true,
                    "false" => false,
                    other => return Err(format!("saturated `{other}`")),
                };
                let mut z = RunSizing {
                    actuators,
                    saturated,
                    all_actuator_min_afi: f64::NAN,
                    min_inverse_condition: f64::NAN,
                    min_clearance: f64::NAN,
                    max_joint_angle: f64::NAN,
                    max_deflection: f64::NAN,
                    min_translational_stiffness: f64::NAN,
                    workspace_volume_m3: f64::NAN,
                    workspace_inside_fraction: f64::NAN,
                };
                for (j, m) in Metric::RUN[1..].iter().enumerate() {
                    m.set_run(&mut z, num(&cells[k + 1 + j])?);
                }
                Ok(z)
            }
            other => return Err(format!("feasible `{other}`")),
        };
        Ok(ResultRow {
            design,
            task,
            result,
        })
    }
}

/// How `pgk study` treats a partial run left by an earlier one.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Partial {
    /// Refuse to start, saying how much there is (the default: nothing is lost).
    Refuse,
    /// Continue it (`--resume`); start afresh when there is none.
    Resume,
    /// Discard it (`--restart`).
    Restart,
}

/// What `pgk study` is asked to do.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// Only block `K` of `N` (1-based) of the designs.
    pub shard: Option<(u64, u64)>,
    /// Write into a directory pgk did not write.
    pub force: bool,
    /// What to do with a partial run.
    pub partial: Partial,
    /// Show a progress bar on stderr (drawn only when it is a terminal).
    pub progress: bool,
    /// The command line `run.json` records [default: this process's; a resumed run keeps
    /// the first run's].
    pub command: Option<Vec<String>>,
}

/// The designs of block `k` of `n` (1-based) of a study of `designs` designs.
pub fn shard_range(designs: u64, (k, n): (u64, u64)) -> std::ops::Range<u64> {
    let at = |i: u64| ((u128::from(designs) * u128::from(i)) / u128::from(n)) as u64;
    at(k - 1)..at(k)
}

/// What a partial run must match to be continued: the study file's text, the robot
/// file, the trajectory files (by their SHA-256, in task order), the shard and pgk's
/// version, hashed.
fn fingerprint(text: &[u8], study: &Study, shard: Option<(u64, u64)>) -> String {
    let mut h = Sha256::new();
    let trajectories = trajectory_hashes(study).concat();
    let shard = format!("{shard:?}");
    let mut parts = vec![
        env!("CARGO_PKG_VERSION").as_bytes(),
        text,
        study.robot_text.as_bytes(),
    ];
    // Only a study with trajectory tasks has this part: the fingerprint of any other
    // study stays what it was before trajectories were tasks.
    if !trajectories.is_empty() {
        parts.push(trajectories.as_bytes());
    }
    parts.push(shard.as_bytes());
    for part in parts {
        h.update((part.len() as u64).to_le_bytes());
        h.update(part);
    }
    hex(&h.finalize())
}

/// The SHA-256 (hex) of each trajectory task's file, in task order.
fn trajectory_hashes(study: &Study) -> Vec<String> {
    study
        .tasks
        .iter()
        .filter_map(|t| match &t.kind {
            pgk_sim::study::TaskKind::Trajectory(t) => Some(hex(&t.sha256)),
            _ => None,
        })
        .collect()
}

/// SHA-256 of `bytes`, in hex.
pub fn sha256_hex(bytes: &[u8]) -> String {
    hex(&Sha256::digest(bytes))
}

/// Where a design exported from `study` comes from: the study file's name and the
/// SHA-256 of its text (what `run.json` records), and why the design is infeasible, if it
/// is.
pub fn provenance(study: &Study, infeasible: Option<String>) -> Provenance {
    Provenance {
        study_file: study.path.file_name().map_or_else(
            || study.path.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        ),
        study_sha256: sha256_hex(study.text.as_bytes()),
        infeasible,
    }
}

/// The file of the `k`-th best design (from 1) in a study's output.
pub fn best_file(k: usize) -> String {
    format!("best_{k}.toml")
}

/// `bytes` in lower-case hex.
fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// The complete designs of a partial `results.csv`: the byte length up to the end of the
/// last design whose rows are all there, and how many designs that is. Rows of a design
/// come together, in design order from `first`.
fn complete_prefix(
    path: &Path,
    header: &str,
    tasks: usize,
    first: u64,
) -> std::result::Result<(u64, u64), String> {
    let file = crate::files::open_own(path).map_err(|e| e.to_string())?;
    let mut r = std::io::BufReader::new(file);
    let mut line = String::new();
    r.read_line(&mut line).map_err(|e| e.to_string())?;
    if !line.ends_with('\n') && header.starts_with(&line) {
        // Stopped while writing the header: no rows.
        return Ok((0, 0));
    }
    if line != header {
        return Err("its header is not this study's".into());
    }
    let (mut offset, mut good, mut designs, mut rows) =
        (line.len() as u64, line.len() as u64, 0u64, 0usize);
    loop {
        line.clear();
        let n = r.read_line(&mut line).map_err(|e| e.to_string())?;
        if n == 0 || !line.ends_with('\n') {
            break;
        }
        let design: Option<u64> = line.split(',').next().and_then(|c| c.parse().ok());
        if design != Some(first + designs) {
            break;
        }
        offset += n as u64;
        rows += 1;
        if rows == tasks {
            rows = 0;
            designs += 1;
            good = offset;
        }
    }
    Ok((good, designs))
}

/// A chunk of evaluated designs: each design's index and its tasks' sizing metrics or
/// why each failed (`Study::evaluate_range`).
pub type Evaluated = Vec<(u64, Vec<std::result::Result<RunSizing, String>>)>;

/// What a study run did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Outcome {
    /// The designs of the run (of its shard, for a `--shard` run).
    pub designs: u64,
    /// How many of them are feasible.
    pub feasible: u64,
    /// `--resume` found the study's output already complete and wrote nothing.
    pub already_complete: bool,
}

/// Runs the study at `study_path` into `out_dir`.
pub fn run(study_path: &Path, out_dir: &Path, opts: &RunOptions) -> Result<Outcome> {
    let study = Study::load(study_path)?;
    let mut record = RunRecord::of(&study, opts.shard, opts.command.as_deref());
    if opts.partial == Partial::Resume
        && let Some(done) = finished(out_dir, &record)?
    {
        return Ok(done);
    }
    let mut inputs = vec![study_path, study.robot_path.as_path()];
    inputs.extend(study.trajectory_paths.iter().map(PathBuf::as_path));
    let dir = OutputDir::create_resumable(out_dir, &inputs, opts.force)?;
    let staging = dir.staging().to_owned();
    let lock = Lock::take(&staging)?;
    let n = study.designs();
    let range = opts.shard.map_or(0..n, |s| shard_range(n, s));
    let header = results_header(&study);
    let results = staging.join(RESULTS);
    // The partial rows, reopened only as pgk's own regular file (never through a link).
    let continue_results = || {
        crate::files::open_own_to_continue(&results).map_err(|e| {
            Error::Input(format!(
                "{}: {e}; pass --restart to discard the interrupted run",
                results.display()
            ))
        })
    };
    // What an earlier run left.
    let left = RunRecord::read(&staging);
    let mut start = range.start;
    let same = left
        .as_ref()
        .is_some_and(|l| l.study_fingerprint == record.study_fingerprint);
    let has_partial = left.is_some() || std::fs::symlink_metadata(&results).is_ok();
    match (opts.partial, has_partial) {
        (_, false) | (Partial::Restart, _) => {}
        (Partial::Refuse, true) => {
            let prefix = same
                .then(|| complete_prefix(&results, &header, study.tasks.len(), range.start).ok())
                .flatten();
            let done = prefix.map_or(String::new(), |(_, d)| {
                format!(" ({d} of {} designs)", range.end - range.start)
            });
            return Err(Error::Input(format!(
                "--out {}: an interrupted run left {}{done}; pass --resume to finish it, or --restart to discard it",
                out_dir.display(),
                staging.display()
            )));
        }
        (Partial::Resume, true) => {
            if !same {
                let why = left
                    .as_ref()
                    .and_then(|l| l.differs_from(&record))
                    .map_or(String::new(), |w| format!(" ({w})"));
                return Err(Error::Input(format!(
                    "--out {}: the interrupted run in {} is of another study, shard or pgk version{why}; \
                     pass --restart to discard it",
                    out_dir.display(),
                    staging.display()
                )));
            }
            // A run stopped between its record and its first row has no rows to keep.
            if std::fs::symlink_metadata(&results).is_ok() {
                let (bytes, designs) =
                    complete_prefix(&results, &header, study.tasks.len(), range.start).map_err(
                        |e| {
                            Error::Input(format!(
                                "{}: {e}; pass --restart to discard it",
                                results.display()
                            ))
                        },
                    )?;
                let f = continue_results()?;
                f.set_len(bytes).map_err(|e| Error::io(&results, e))?;
                start = range.start + designs;
            }
            if let Some(first) = left {
                record.command = first.command;
            }
        }
    }
    if start == range.start {
        // Afresh: only what this run writes, the record first.
        clear(&staging)?;
        record.write(&staging)?;
        output::write(&results, &header)?;
    }
    let mut file = continue_results()?;
    std::io::Seek::seek(&mut file, std::io::SeekFrom::End(0))
        .map_err(|e| Error::io(&results, e))?;
    let mut w = std::io::BufWriter::new(file);
    let io = |e| Error::io(&results, e);
    let columns = AxisColumns::of(&study);
    let bar = progress_bar(opts.progress, range.end - range.start, start - range.start);
    let chunk = (rayon::current_num_threads() as u64 * 64).max(128);
    // Chunk k is written while chunk k + 1 is evaluated (`rayon::join`: the writer's
    // thread joins the evaluation when it is done). Each chunk reaches the file before
    // the one after the next starts: a stop loses at most two.
    let mut pending: Option<Evaluated> = None;
    while start < range.end || pending.is_some() {
        let end = (start + chunk).min(range.end);
        let current = pending.take();
        let (next, written) = rayon::join(
            || (start < end).then(|| study.evaluate_range(start..end)),
            || -> Result<()> {
                let Some(rows) = current else {
                    return Ok(());
                };
                write_rows(&mut w, &study, &columns, &rows).map_err(io)?;
                w.flush().map_err(io)?;
                if let Some((d, _)) = rows.last() {
                    bar.set_position(d + 1 - range.start);
                }
                Ok(())
            },
        );
        written?;
        pending = next;
        start = end;
    }
    bar.finish_and_clear();
    drop(w);
    let feasible = finish(&study, &staging, opts.shard.map(|s| (s, range.clone())))?;
    drop(lock);
    dir.commit()?;
    Ok(Outcome {
        designs: range.end - range.start,
        feasible,
        already_complete: false,
    })
}

/// For `--resume` with nothing interrupted: the outcome of `out_dir` if it is this
/// study's complete output (nothing to do), `None` if it is absent or holds an
/// interrupted run, and a refusal if it holds anything else (resuming means continuing
/// this study, never replacing another's results).
fn finished(out_dir: &Path, ours: &RunRecord) -> Result<Option<Outcome>> {
    let staging = crate::outdir::resumable_staging(out_dir);
    if staging.is_some_and(|s| std::fs::symlink_metadata(s).is_ok())
        || std::fs::symlink_metadata(out_dir).is_err()
    {
        return Ok(None);
    }
    let refuse = |why: String| {
        Err(Error::Input(format!(
            "--out {}: {why}; --resume continues an interrupted run of this study only \
             (run without --resume to replace it)",
            out_dir.display()
        )))
    };
    if let Err(why) = crate::outdir::wholly_pgks(out_dir) {
        return refuse(format!("not a study's output ({why})"));
    }
    let Some(theirs) = RunRecord::read(out_dir) else {
        return refuse("holds no study's run.json".into());
    };
    if let Some(why) = theirs.differs_from(ours) {
        return refuse(format!(
            "holds the finished results of another study ({why})"
        ));
    }
    let summary: serde_json::Value = crate::files::read_own(&out_dir.join("summary.json"))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
        .unwrap_or_default();
    let count = |key: &str| summary[key].as_u64();
    match (count("designs_run"), count("feasible_designs")) {
        (Some(designs), Some(feasible)) => Ok(Some(Outcome {
            designs,
            feasible,
            already_complete: true,
        })),
        _ => refuse("its summary.json is not a study's".into()),
    }
}

/// Removes every file of `dir` but the lock: `results.csv` first and the record
/// (`run.json`) last, so that a stop in between never leaves rows without the record
/// that says whose they are.
fn clear(dir: &Path) -> Result<()> {
    let remove = |p: &Path| crate::files::remove_entry(p).map_err(|e| Error::io(p, e));
    remove(&dir.join(RESULTS))?;
    for e in std::fs::read_dir(dir)
        .map_err(|e| Error::io(dir, e))?
        .flatten()
    {
        if e.file_name() != Lock::NAME && e.file_name() != RUN {
            remove(&e.path())?;
        }
    }
    remove(&dir.join(RUN))
}

/// A staging directory's lock: the writing process's id, so two runs never write into
/// one staging directory.
struct Lock(PathBuf);

impl Lock {
    const NAME: &'static str = "pgk.pid";

    fn take(dir: &Path) -> Result<Lock> {
        let path = dir.join(Lock::NAME);
        if let Some(pid) = crate::files::read_own(&path)
            .ok()
            .and_then(|p| p.trim().parse::<u32>().ok())
            && pid != std::process::id()
            && crate::outdir::is_alive(pid)
        {
            return Err(Error::Input(format!(
                "{}: another pgk (process {pid}) is writing this study",
                dir.display()
            )));
        }
        crate::files::write_new(&path, std::process::id().to_string().as_bytes())
            .map_err(|e| Error::io(&path, e))?;
        Ok(Lock(path))
    }
}

impl Drop for Lock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

/// A bar of `len` designs on stderr from `done`, with rate and ETA; drawn only when
/// stderr is a terminal (indicatif hides it otherwise) and `show`.
fn progress_bar(show: bool, len: u64, done: u64) -> indicatif::ProgressBar {
    if !show {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(len);
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "{elapsed_precise} [{wide_bar}] {pos}/{len} designs, {per_sec}, ETA {eta}",
    ) {
        bar.set_style(style);
    }
    bar.set_position(done);
    bar.reset_eta();
    bar
}

/// `pgk study merge`: the shards' rows in design order into `out_dir`, ranked and
/// summarised exactly as one machine would. Every shard must be a complete output of
/// this study (its `run.json` of this pgk version, this study file, this robot file and
/// its shard of N), and `out_dir` must not be, hold or lie inside a shard.
pub fn merge(study_path: &Path, shards: &[PathBuf], out_dir: &Path, force: bool) -> Result<()> {
    merge_recording(study_path, shards, out_dir, force, None)
}

/// [`merge`], its `run.json` recording `command` as the command line [default: this
/// process's] (a front that ran the shards itself records the one-machine `pgk study`
/// command whose result the merge is).
pub fn merge_recording(
    study_path: &Path,
    shards: &[PathBuf],
    out_dir: &Path,
    force: bool,
    command: Option<&[String]>,
) -> Result<()> {
    let study = Study::load(study_path)?;
    let n = study.designs();
    let of = shards.len() as u64;
    let mut parts: Vec<(u64, PathBuf)> = Vec::new();
    for dir in shards {
        let bad = |why: String| Error::Input(format!("shard {}: {why}", dir.display()));
        crate::outdir::verify(dir)
            .map_err(|e| bad(format!("not a complete study output ({e})")))?;
        let record = RunRecord::read(dir).ok_or_else(|| bad("holds no study's run.json".into()))?;
        let Some([k, their_of]) = record.shard else {
            return Err(bad("not the output of a --shard run".into()));
        };
        if their_of != of || k == 0 || k > of {
            return Err(bad(format!(
                "shard {k}/{their_of}, but {of} shards are merged"
            )));
        }
        let ours = RunRecord::of(&study, Some((k, of)), None);
        if let Some(why) = record.differs_from(&ours) {
            return Err(bad(format!(
                "not a shard of {} ({why})",
                study_path.display()
            )));
        }
        let text = crate::files::read_own(&dir.join("summary.json"))
            .map_err(|e| Error::io(dir.join("summary.json"), e))?;
        let v: serde_json::Value = serde_json::from_str(&text)?;
        if v["designs"].as_u64() != Some(n) {
            return Err(bad(format!(
                "a shard of a study of {} designs; this study has {n}",
                v["designs"]
            )));
        }
        parts.push((k, dir.clone()));
    }
    parts.sort();
    if let Some(w) = parts.windows(2).find(|w| w[0].0 == w[1].0) {
        return Err(Error::Input(format!(
            "shards {} and {} are both shard {}/{of}",
            w[0].1.display(),
            w[1].1.display(),
            w[0].0
        )));
    }
    let mut inputs: Vec<&Path> = vec![study_path, study.robot_path.as_path()];
    inputs.extend(shards.iter().map(PathBuf::as_path));
    inputs.extend(study.trajectory_paths.iter().map(PathBuf::as_path));
    let dir = OutputDir::create(out_dir, &inputs, force)?;
    let out = dir.staging().to_owned();
    let header = results_header(&study);
    let path = out.join(RESULTS);
    let mut w = output::create(&path)?;
    w.write_all(header.as_bytes())
        .map_err(|e| Error::io(&path, e))?;
    for (k, d) in &parts {
        let p = d.join(RESULTS);
        let file = crate::files::open_own(&p).map_err(|e| Error::io(&p, e))?;
        let mut r = std::io::BufReader::new(file);
        let mut first = String::new();
        r.read_line(&mut first).map_err(|e| Error::io(&p, e))?;
        if first != header {
            return Err(Error::Input(format!(
                "shard {k}/{of} ({}): {RESULTS} has another study's columns",
                d.display()
            )));
        }
        std::io::copy(&mut r, &mut w).map_err(|e| Error::io(&path, e))?;
    }
    w.flush().map_err(|e| Error::io(&path, e))?;
    drop(w);
    RunRecord::of(&study, None, command).write(&out)?;
    finish(&study, &out, None)?;
    dir.commit()
}

/// The rows of `results` (a study's `results.csv`, opened as pgk's own file) after its
/// header, and the reader of that header's columns.
pub(crate) fn open_results(
    study: &Study,
    results: &Path,
) -> Result<(std::io::Lines<std::io::BufReader<std::fs::File>>, RowReader)> {
    let file = crate::files::open_own(results).map_err(|e| Error::io(results, e))?;
    let mut lines = std::io::BufReader::new(file).lines();
    let header = lines
        .next()
        .transpose()
        .map_err(|e| Error::io(results, e))?
        .unwrap_or_default();
    let reader = RowReader::new(study, &header)
        .map_err(|m| Error::Input(format!("{}: {m}", results.display())))?;
    Ok((lines, reader))
}

/// Lines of `results.csv` parsed side by side when a study's ranking reads it back.
const READ_BATCH: usize = 2_048;

/// The ranking of the rows of `results` (checked: every design of the range, in order,
/// each with every task), each row also appended to `columnar` with its design's values
/// in `columns`.
fn rank_results(
    study: &Study,
    results: &Path,
    range: &std::ops::Range<u64>,
    columns: &AxisColumns,
    columnar: &mut ResultsParquet,
) -> Result<(Vec<Entry>, Ranking)> {
    let bad = |m: String| Error::Input(format!("{}: {m}", results.display()));
    let (mut lines, reader) = open_results(study, results)?;
    let tasks = study.tasks.len();
    let mut ranking = Ranking::new(&study.rank, tasks);
    let mut block: Vec<ResultRow> = Vec::with_capacity(tasks);
    let mut expected = range.start;
    // The rows parsed in parallel, a batch of lines at a time (so memory does not grow
    // with the study), and ranked in order.
    let mut batch: Vec<String> = Vec::with_capacity(READ_BATCH);
    let mut parsed: Vec<std::result::Result<ResultRow, String>> = Vec::new();
    let mut first_line = 2;
    let mut axes = Vec::new();
    loop {
        batch.clear();
        for line in lines.by_ref().take(READ_BATCH) {
            batch.push(line.map_err(|e| Error::io(results, e))?);
        }
        if batch.is_empty() {
            break;
        }
        batch
            .par_iter()
            .map(|line| reader.read(line))
            .collect_into_vec(&mut parsed);
        for (k, r) in parsed.drain(..).enumerate() {
            let line = first_line + k;
            let r = r.map_err(|e| bad(format!("line {line}: {e}")))?;
            let t = block.len();
            if r.design != expected || r.task != study.tasks[t].name {
                return Err(bad(format!(
                    "line {line}: expected design {expected}, task `{}`",
                    study.tasks[t].name
                )));
            }
            if t == 0 {
                axes = columns.values(study, r.design);
            }
            columnar.push(r.design, &axes, &r.task, &r.result)?;
            block.push(r);
            if block.len() == tasks {
                let verdict = study
                    .rank
                    .judge(block.iter().map(|r| (r.task.as_str(), &r.result)));
                let failed = block.iter().position(|r| r.result.is_err());
                ranking.push(expected, verdict, failed);
                block.clear();
                expected += 1;
            }
        }
        first_line += batch.len();
    }
    if expected != range.end || !block.is_empty() {
        return Err(bad(format!(
            "rows for designs {}..{expected}, expected {}..{}",
            range.start, range.start, range.end
        )));
    }
    Ok(ranking.finish(&study.rank))
}

/// Writes `results.parquet`, `ranking.csv`, `summary.json` and the pictures into `out`, from its
/// `results.csv` (a shard's summary records which block it ran); returns how many designs
/// are feasible.
fn finish(
    study: &Study,
    out: &Path,
    shard: Option<((u64, u64), std::ops::Range<u64>)>,
) -> Result<u64> {
    let range = shard.as_ref().map_or(0..study.designs(), |s| s.1.clone());
    let columns = AxisColumns::of(study);
    let mut columnar = ResultsParquet::create(
        &out.join(crate::columnar::RESULTS_PARQUET),
        &columns.names,
        &metric_columns(),
    )?;
    let (entries, ranking) =
        rank_results(study, &out.join(RESULTS), &range, &columns, &mut columnar)?;
    columnar.finish()?;
    let rank = &study.rank;
    let objective = format!("objective_{}", rank.objective.key());
    let second = rank.second.map(|m| format!("second_{}", m.key()));
    // Line by line: a million feasible designs make 60 MB of ranking.
    let path = out.join("ranking.csv");
    let io = |e| Error::io(&path, e);
    let mut w = output::create(&path)?;
    write!(w, "rank,design,{},{objective}", columns.header()).map_err(io)?;
    if let Some(s) = &second {
        write!(w, ",{s},pareto_front").map_err(io)?;
    }
    writeln!(w).map_err(io)?;
    for (k, e) in entries.iter().enumerate() {
        write!(
            w,
            "{},{},{},{}",
            k + 1,
            e.design,
            columns.csv(study, e.design),
            decimal(e.objective)
        )
        .map_err(io)?;
        if second.is_some() {
            write!(
                w,
                ",{},{}",
                e.second.map_or(String::new(), decimal),
                e.pareto
            )
            .map_err(io)?;
        }
        writeln!(w).map_err(io)?;
    }
    w.flush().map_err(io)?;
    drop(w);
    // The best designs as robot files, where the pictures are drawn (a shard's are the
    // merge's).
    let best = &entries[..entries.len().min(rank.best)];
    let whole = shard.is_none();
    if whole {
        let provenance = provenance(study, None);
        for (k, e) in best.iter().enumerate() {
            let text = study
                .export_design(e.design, &provenance)
                .map_err(|why| Error::Input(format!("{}: {why}", best_file(k + 1))))?;
            output::write(&out.join(best_file(k + 1)), text)?;
        }
    }
    let design_json = |e: &Entry| {
        let mut v = serde_json::json!({
            "design": e.design,
            objective.as_str(): e.objective,
            "axes": axis_json(study, e.design),
        });
        if let (Some(s), Some(x)) = (&second, e.second) {
            v[s.as_str()] = serde_json::json!(x);
        }
        v
    };
    let mut summary = serde_json::json!({
        "designs": study.designs(),
        "tasks": study.tasks.iter().map(|t| t.name.clone()).collect::<Vec<_>>(),
        "designs_run": ranking.designs,
        "designs_completing_every_task": ranking.ran,
        "feasible_designs": entries.len(),
        "failed_per_task": study.tasks.iter().zip(&ranking.failed_per_task)
            .map(|(t, n)| serde_json::json!({"task": t.name, "designs": n}))
            .collect::<Vec<_>>(),
        "violating_per_constraint": rank.constraints.iter().zip(&ranking.violating)
            .map(|(c, n)| serde_json::json!({"constraint": c.describe(), "designs": n}))
            .collect::<Vec<_>>(),
        "objective": describe(rank.objective),
        "best": best.iter().enumerate().map(|(k, e)| {
            let mut v = design_json(e);
            v["rank"] = serde_json::json!(k + 1);
            if whole {
                v["file"] = serde_json::json!(best_file(k + 1));
            }
            v
        }).collect::<Vec<_>>(),
    });
    if let Some(s) = rank.second {
        summary["second_objective"] = serde_json::json!(describe(s));
        summary["pareto_front"] = serde_json::json!(
            entries
                .iter()
                .filter(|e| e.pareto)
                .map(design_json)
                .collect::<Vec<_>>()
        );
    }
    if let Some(((k, n), range)) = &shard {
        summary["shard"] = serde_json::json!({
            "index": k,
            "of": n,
            "designs": [range.start, range.end],
        });
    }
    output::write(&out.join("summary.json"), &output::json_text(&summary)?)?;
    // Pictures of the feasible designs, when there are any (a shard's are drawn by the
    // merge).
    if shard.is_none() && !entries.is_empty() {
        crate::study_plot::draw(study, out, &entries)?;
    }
    Ok(entries.len() as u64)
}

/// An objective in words.
fn describe(m: Metric) -> String {
    let (verb, worst) = match m.worse() {
        pgk_sim::metric::Worse::Lower => ("maximise", "smallest"),
        _ => ("minimise", "largest"),
    };
    let over = if m.per_actuator() {
        "tasks and actuators"
    } else {
        "tasks"
    };
    format!(
        "{verb} the {worst} {} over {over}, designs that complete every task and meet every constraint",
        m.key()
    )
}
