//! `pgk.simulate`, `pgk.paper`, `pgk.study` and the study's merge, in Rust: the root
//! package's library functions (the same the `pgk` command calls), with the GIL released.
//! The Python side (python/pgk/runs.py) builds the options and reads the results.

use std::path::PathBuf;

use pgk_sim::motion::{LawKind, MotionConfig, PathKind, TiltPattern};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::pool;
use crate::errors;

/// What a run reports: the text the command prints and the runs' warnings of
/// saturation, interference and deflection.
type Report = (String, Vec<String>, Vec<String>, Vec<String>);

fn report(r: pgk::run::Report) -> Report {
    (r.text, r.saturation, r.interference, r.deflection)
}

fn named<T: Copy, const N: usize>(
    key: &str,
    v: &Bound<'_, PyAny>,
    all: [T; N],
    name: fn(T) -> &'static str,
) -> PyResult<T> {
    let s: String = v
        .extract()
        .map_err(|_| PyTypeError::new_err(format!("{key}: expected a str")))?;
    all.into_iter().find(|&t| name(t) == s).ok_or_else(|| {
        let names: Vec<&str> = all.iter().map(|&t| name(t)).collect();
        PyValueError::new_err(format!("{key}: expected one of {names:?}, got {s:?}"))
    })
}

fn number(key: &str, v: &Bound<'_, PyAny>) -> PyResult<f64> {
    v.extract()
        .map_err(|_| PyTypeError::new_err(format!("{key}: expected a number")))
}

/// The motion parameters of `config` (the keys of a motion file; unknown keys refused).
fn motion_config(config: Option<&Bound<'_, PyDict>>) -> PyResult<MotionConfig> {
    let mut c = MotionConfig::default();
    let Some(config) = config else {
        return Ok(c);
    };
    for (k, v) in config.iter() {
        if v.is_none() {
            continue;
        }
        let key: String = k.extract()?;
        let f = || number(&key, &v).map(Some);
        match key.as_str() {
            "label" => c.label = Some(v.extract()?),
            "path" => c.path = Some(named(&key, &v, PathKind::ALL, PathKind::name)?),
            "law" => c.law = Some(named(&key, &v, LawKind::ALL, LawKind::name)?),
            "tilt_pattern" => {
                c.tilt_pattern = Some(named(&key, &v, TiltPattern::ALL, TiltPattern::name)?);
            }
            "samples" => {
                c.samples =
                    Some(v.extract().map_err(|_| {
                        PyTypeError::new_err("samples: expected a non-negative int")
                    })?);
            }
            "start" => {
                c.start = Some(v.extract().map_err(|_| {
                    PyTypeError::new_err("start: expected three numbers (X, Y, Z in m)")
                })?);
            }
            "ramp" => c.ramp = f()?,
            "period" => c.period = f()?,
            "cutting_force" => c.cutting_force = f()?,
            "height" => c.height = f()?,
            "alpha_deg" => c.alpha_deg = f()?,
            "length" => c.length = f()?,
            "radius" => c.radius = f()?,
            "rise" => c.rise = f()?,
            "tilt_deg" => c.tilt_deg = f()?,
            "max_deflection_m" => c.max_deflection_m = f()?,
            other => {
                return Err(PyTypeError::new_err(format!(
                    "unexpected motion parameter {other:?}"
                )));
            }
        }
    }
    Ok(c)
}

/// `pgk simulate` into `out`.
#[pyfunction]
#[pyo3(signature = (out, *, robot = None, motion = None, trajectory = None, config = None, force = false, command = None))]
#[allow(clippy::too_many_arguments)]
pub fn simulate(
    py: Python<'_>,
    out: PathBuf,
    robot: Option<PathBuf>,
    motion: Option<PathBuf>,
    trajectory: Option<PathBuf>,
    config: Option<&Bound<'_, PyDict>>,
    force: bool,
    command: Option<Vec<String>>,
) -> PyResult<Report> {
    let opts = pgk::run::SimulateOptions {
        robot,
        motion,
        trajectory,
        config: motion_config(config)?,
        force,
        command,
    };
    py.detach(|| pool().install(|| pgk::run::simulate(&opts, &out)))
        .map(report)
        .map_err(|e| errors::from_pgk(&e))
}

/// `pgk paper` into `out`.
#[pyfunction]
#[pyo3(signature = (out, *, robot = None, force = false, command = None))]
pub fn paper(
    py: Python<'_>,
    out: PathBuf,
    robot: Option<PathBuf>,
    force: bool,
    command: Option<Vec<String>>,
) -> PyResult<Report> {
    let opts = pgk::run::PaperOptions {
        robot,
        force,
        command,
    };
    py.detach(|| pool().install(|| pgk::run::paper(&opts, &out)))
        .map(report)
        .map_err(|e| errors::from_pgk(&e))
}

/// `pgk study` of the study file `path` into `out`; returns (designs, feasible designs,
/// whether `--resume` found it complete).
#[pyfunction]
#[pyo3(signature = (path, out, *, shard = None, force = false, resume = false, restart = false, progress = false, command = None))]
#[allow(clippy::too_many_arguments)]
pub fn study(
    py: Python<'_>,
    path: PathBuf,
    out: PathBuf,
    shard: Option<(u64, u64)>,
    force: bool,
    resume: bool,
    restart: bool,
    progress: bool,
    command: Option<Vec<String>>,
) -> PyResult<(u64, u64, bool)> {
    if let Some((k, n)) = shard
        && (n == 0 || k == 0 || k > n)
    {
        return Err(PyValueError::new_err(format!(
            "shard: need 1 ≤ K ≤ N, got K = {k}, N = {n}"
        )));
    }
    if resume && restart {
        return Err(PyValueError::new_err(
            "resume and restart: give at most one of them",
        ));
    }
    let opts = pgk::study::RunOptions {
        shard,
        force,
        partial: match (resume, restart) {
            (true, _) => pgk::study::Partial::Resume,
            (false, true) => pgk::study::Partial::Restart,
            (false, false) => pgk::study::Partial::Refuse,
        },
        progress,
        command,
    };
    py.detach(|| pool().install(|| pgk::study::run(&path, &out, &opts)))
        .map(|o| (o.designs, o.feasible, o.already_complete))
        .map_err(|e| errors::from_pgk(&e))
}

/// `pgk study merge`: the complete shard outputs `shards` of the study `path` into `out`.
#[pyfunction]
#[pyo3(signature = (path, shards, out, *, force = false, command = None))]
pub fn study_merge(
    py: Python<'_>,
    path: PathBuf,
    shards: Vec<PathBuf>,
    out: PathBuf,
    force: bool,
    command: Option<Vec<String>>,
) -> PyResult<()> {
    py.detach(|| {
        pool().install(|| {
            pgk::study::merge_recording(&path, &shards, &out, force, command.as_deref())
        })
    })
    .map_err(|e| errors::from_pgk(&e))
}

/// The number of designs of the study file `path` (its axes' product).
#[pyfunction]
pub fn study_designs(path: PathBuf) -> PyResult<u64> {
    pgk_sim::study::Study::load(&path)
        .map(|s| s.designs())
        .map_err(|e| errors::from_sim(&e))
}
