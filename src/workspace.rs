//! `pgk workspace`: a robot's constant-orientation workspace (docs/model.md section 13)
//! written out. `workspace.csv` and `workspace.parquet` (one row per grid point, in grid
//! order), `summary.json` (the totals and the inputs), `run.json`, and the pictures of
//! [`crate::workspace_plot`].
//!
//! **Key design decision:** the rows are written as the scan hands them on, chunk by
//! chunk in grid order ([`pgk_sim::workspace::Workspace::scan`]), so memory does not grow
//! with the grid; what the pictures need (the section through the box's centre, a
//! sample of the inside, a few layers scanned again) is kept apart and small. Every
//! file goes into the output directory's staging directory ([`crate::outdir`]), so an
//! interrupted run leaves the target as it was.

use std::io::Write as _;
use std::path::{Path, PathBuf};

use pgk_generated::Convention;
use pgk_sim::robot_file::RobotDescription;
use pgk_sim::workspace::{Field, Point, Summary, Workspace, WorkspaceGrid};
use serde::Serialize;

use crate::error::{Error, Result};
use crate::outdir::OutputDir;
use crate::output;
use crate::workspace_parquet::PointsParquet;
use crate::workspace_plot::Pictures;

/// The rows' file.
pub const CSV: &str = "workspace.csv";
/// The rows' columns, in order (the Parquet file's too).
pub use crate::workspace_parquet::COLUMNS;

/// What `pgk workspace` was asked for: plain values, the flags' meaning.
#[derive(Clone, Debug, PartialEq)]
pub struct WorkspaceOptions {
    /// The robot file (`None`: the default robot).
    pub robot: Option<PathBuf>,
    /// The convention of `orientation_deg`.
    pub convention: Convention,
    /// `(a1, a2, a3)` (degrees).
    pub orientation_deg: [f64; 3],
    /// `X0, X1, Y0, Y1, Z0, Z1` (m), or `None`: the robot's reach
    /// ([`WorkspaceGrid::default_bounds`]).
    pub bounds: Option<[f64; 6]>,
    /// The cell size (m), or `None`: [`pgk_sim::workspace::DEFAULT_STEP`].
    pub step: Option<f64>,
    /// The conditioning threshold (0: none).
    pub min_inverse_condition: f64,
    /// Write into a directory pgk did not write.
    pub force: bool,
    /// Draw a progress bar on a terminal.
    pub progress: bool,
}

/// The inputs as `summary.json` records them.
#[derive(Clone, Debug, Serialize)]
struct Inputs {
    robot: String,
    convention: &'static str,
    orientation_deg: [f64; 3],
    box_m: [[f64; 2]; 3],
    box_from_reach: bool,
    step_m: f64,
    cells: [usize; 3],
    min_inverse_condition: f64,
    joint_limit_deg: f64,
}

#[derive(Serialize)]
struct SummaryFile<'a> {
    inputs: &'a Inputs,
    #[serde(flatten)]
    summary: &'a Summary,
}

/// The workspace of `opts` on its robot, every input checked before any work (each
/// refusal naming its flag).
pub fn workspace(opts: &WorkspaceOptions, robot: &RobotDescription) -> Result<Workspace> {
    let params = robot.design.params();
    let orientation = opts.orientation_deg.map(f64::to_radians);
    let flag = |f: Field| f.flag().to_owned();
    let step = opts.step.unwrap_or(pgk_sim::workspace::DEFAULT_STEP);
    let bounds = match opts.bounds {
        Some(b) => [[b[0], b[1]], [b[2], b[3]], [b[4], b[5]]],
        None => {
            // The step is checked first: the default box is made of whole steps.
            let probe = WorkspaceGrid {
                orientation,
                bounds: [[0.0, step]; 3],
                step,
            };
            probe.check(&flag)?;
            WorkspaceGrid::default_bounds(&params, opts.convention, orientation, step)
                .ok_or_else(|| {
                    Error::Input(format!(
                        "--orientation: no position of P is within reach of every leg at {:?}° ({})",
                        opts.orientation_deg,
                        opts.convention.name()
                    ))
                })?
        }
    };
    let grid = WorkspaceGrid {
        orientation,
        bounds,
        step,
    };
    Ok(Workspace::new(
        &params,
        opts.convention,
        &robot.envelopes,
        &robot.stiffness,
        &grid,
        opts.min_inverse_condition,
        &flag,
    )?)
}

/// Runs `pgk workspace` into `out`: checks everything, scans, writes; returns the totals.
pub fn run(opts: &WorkspaceOptions, out: &Path) -> Result<Summary> {
    let robot = match &opts.robot {
        Some(p) => pgk_sim::robot_file::load(p)?,
        None => RobotDescription::default_robot(),
    };
    let w = workspace(opts, &robot)?;
    let inputs: Vec<&Path> = opts.robot.iter().map(PathBuf::as_path).collect();
    let dir = OutputDir::create(out, &inputs, opts.force)?;
    let staging = dir.staging().to_owned();
    let g = w.grid();
    let record = Inputs {
        robot: robot.name.clone(),
        convention: opts.convention.name(),
        orientation_deg: opts.orientation_deg,
        box_m: g.bounds,
        box_from_reach: opts.bounds.is_none(),
        step_m: g.step,
        cells: w.counts(),
        min_inverse_condition: opts.min_inverse_condition,
        joint_limit_deg: robot.envelopes.max_joint_angle_deg,
    };
    let summary = write_rows(&w, &staging, opts.progress)?;
    let text = serde_json::to_string_pretty(&SummaryFile {
        inputs: &record,
        summary: &summary.0,
    })? + "\n";
    output::write(&staging.join("summary.json"), text)?;
    output::write(&staging.join("run.json"), output::provenance()?)?;
    summary.1.draw(&w, &summary.0, &robot.name, &staging)?;
    dir.commit()?;
    Ok(summary.0)
}

/// Scans `w`, writing `workspace.csv` and `workspace.parquet` into `dir` and keeping
/// what the pictures need.
fn write_rows(w: &Workspace, dir: &Path, progress: bool) -> Result<(Summary, Pictures)> {
    let csv_path = dir.join(CSV);
    let mut csv = output::create(&csv_path)?;
    writeln!(csv, "{}", COLUMNS.join(",")).map_err(|e| Error::io(&csv_path, e))?;
    let mut parquet = PointsParquet::create(&dir.join(crate::workspace_parquet::PARQUET))?;
    let mut pictures = Pictures::new(w);
    let bar = progress_bar(progress, w.len());
    let mut line = String::with_capacity(CHUNK_TEXT);
    let summary = w.scan(
        |first, points| -> Result<()> {
            line.clear();
            for p in points {
                push_row(&mut line, p);
            }
            csv.write_all(line.as_bytes())
                .map_err(|e| Error::io(&csv_path, e))?;
            parquet.push(points)?;
            pictures.keep(w, first, points);
            Ok(())
        },
        |done| bar.set_position(done),
    )?;
    bar.finish_and_clear();
    csv.flush().map_err(|e| Error::io(&csv_path, e))?;
    parquet.finish()?;
    Ok((summary, pictures))
}

/// Bytes of CSV text one chunk takes, about.
const CHUNK_TEXT: usize = pgk_sim::workspace::CHUNK * 120;

/// Appends `p`'s row: its columns ([`COLUMNS`]), empty cells for NaN.
pub fn push_row(s: &mut String, p: &Point) {
    for (k, &x) in p.position.iter().enumerate() {
        if k > 0 {
            s.push(',');
        }
        output::push_decimal(s, x);
    }
    s.push_str(if p.inside() { ",true," } else { ",false," });
    if let Some(r) = p.reason {
        s.push_str(r.name());
    }
    for x in [
        p.inverse_condition,
        p.max_joint_angle_deg,
        p.min_clearance_m,
        p.min_translational_stiffness,
    ] {
        s.push(',');
        if !x.is_nan() {
            output::push_decimal(s, x);
        }
    }
    s.push('\n');
}

/// A bar of `len` points on stderr, drawn only when stderr is a terminal and `show`.
fn progress_bar(show: bool, len: u64) -> indicatif::ProgressBar {
    if !show {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(len);
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "{elapsed_precise} [{wide_bar}] {pos}/{len} points, {per_sec}, ETA {eta}",
    ) {
        bar.set_style(style);
    }
    bar
}
