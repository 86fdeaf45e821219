//! Design studies: a base robot, axes over any robot-file key, tasks (motions,
//! trajectories, static pose grids), every design × task simulated and measured with the sizing metrics, the designs ranked.
//!
//! **Key design decision:** a design is the base robot *file* with the axes' values set
//! at their dotted keys and read back through [`crate::robot_file::parse`], so every
//! robot-file key (`guide.tilt_deg`, `rod.length`, `drive.rotor_inertia`, …) is an axis,
//! a scalar sets every leg and an array of six sets the legs one by one (a mirrored tilt
//! is `[30, -30, 30, -30, 30, -30]`), and an invalid design is refused with the robot
//! file's own message, naming the key: a row with its reason, never an abort.
//!
//! Designs are numbered from 0 in grid order, the last axis varying fastest; they are
//! evaluated in parallel in chunks and reported in design order, so the results are the
//! same for any number of threads and memory does not grow with the number of designs.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use serde::Deserialize;

use crate::error::{Error, Result};
use crate::motion::MotionConfig;
use crate::poses::PoseGrid;
use crate::rank::{Rank, RawRank};
use crate::robot_file::{self, KeyShape, RobotDescription};
use crate::simulate::{Evaluator, Job};
use crate::sizing::RunSizing;
use crate::trajectory::Trajectory;

/// Largest number of designs a study runs unless its file raises `max_designs`.
pub const DEFAULT_MAX_DESIGNS: u64 = 100_000;

/// The most `max_designs` may be raised to: a sampled study holds every axis's value of
/// every design in memory (56 bytes each, 560 MB per axis at this bound), and a million
/// designs of one short task take about 20 s on two cores (docs/studies.md), so this is
/// hours of work and gigabytes of results.
pub const MAX_DESIGNS_LIMIT: u64 = 10_000_000;

/// What an axis over the robot-file key `key` varies: a number for every leg (or a
/// scalar key's number), or one per leg; `Err` says why the key cannot be an axis.
fn axis_key(key: &str) -> std::result::Result<KeyShape, String> {
    let what = match robot_file::key_shape(key) {
        None => return Err(format!("`{key}` is not a key of the robot file")),
        Some(shape @ (KeyShape::Number | KeyShape::PerLeg)) => return Ok(shape),
        Some(KeyShape::Text) => "the robot's name, not a number",
        Some(KeyShape::Vector3) => "a 3-vector",
        Some(KeyShape::Stroke) => "a pair [q_min, q_max] per leg",
        Some(KeyShape::Curves) => "a capacity curve of points [speed, force] per leg",
        Some(KeyShape::Pose) => "a pose of six numbers",
    };
    Err(format!(
        "`{key}` is {what}: an axis varies one number (every leg) or six (one per leg)"
    ))
}

/// One axis of a study: a robot-file key and the values it takes.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// The dotted robot-file key, e.g. `guide.tilt_deg`.
    pub key: String,
    /// The values, each a number (every leg) or six numbers (leg by leg).
    pub values: Vec<AxisValue>,
}

/// One value of an axis.
#[derive(Clone, Debug, PartialEq)]
pub enum AxisValue {
    /// One number, for every leg (or a scalar key).
    One(f64),
    /// One number per leg, legs 1–6.
    Legs([f64; 6]),
}

/// One task: a named motion, trajectory or static pose grid.
#[derive(Clone, Debug, PartialEq)]
pub struct Task {
    /// Its name, the `task` column of the results.
    pub name: String,
    /// What the design is run through.
    pub kind: TaskKind,
    /// The tolerance on the deflection of P (m, `max_deflection_m`; docs/model.md section
    /// 12): a design whose run exceeds it is infeasible for the task.
    pub max_deflection: Option<f64>,
}

/// What a task runs.
#[derive(Clone, Debug, PartialEq)]
pub enum TaskKind {
    /// A motion (the keys of a motion file).
    Motion(MotionConfig),
    /// A static pose grid with gravity and a wrench at every pose.
    Poses(PoseGrid),
    /// A trajectory file (`trajectory = "FILE"`, relative to the study file), read and
    /// checked with the study (docs/model.md section 6.1).
    Trajectory(Arc<Trajectory>),
    /// A constant-orientation workspace (`[task.workspace]`, docs/model.md section 13):
    /// its volume and inside fraction.
    Workspace(crate::workspace::WorkspaceTask),
}

/// Each task's motion (`None` for a pose grid), or why it is not valid, in words.
type Motions = Vec<Option<std::result::Result<crate::motion::Motion, String>>>;

/// The coordinates of a `poses` table, in [`PoseGrid`]'s order: positions in m, angles in
/// degrees.
const COORDINATES: [&str; 6] = ["x", "y", "z", "roll_deg", "pitch_deg", "yaw_deg"];

/// How a coordinate of a pose grid may be written.
const COORDINATE_FORMS: &str =
    "a number (fixed), or `{ range = [lo, hi], steps = n }` with lo < hi and n ≥ 2";

/// A number as written (an integer or a float).
fn number(v: &toml::Value) -> Option<f64> {
    v.as_float().or_else(|| v.as_integer().map(|i| i as f64))
}

/// What a TOML value is, in words, for a message.
fn type_of(v: &toml::Value) -> &'static str {
    match v {
        toml::Value::String(_) => "a string",
        toml::Value::Integer(_) | toml::Value::Float(_) => "a number",
        toml::Value::Boolean(_) => "a boolean",
        toml::Value::Datetime(_) => "a date",
        toml::Value::Array(_) => "an array",
        toml::Value::Table(_) => "a table",
    }
}

/// Exactly `N` numbers, or what is wrong (`what` names them, e.g. `[lo, hi]`).
fn numbers<const N: usize>(v: &toml::Value, what: &str) -> std::result::Result<[f64; N], String> {
    let items = v
        .as_array()
        .ok_or_else(|| format!("expected {N} numbers {what}, got {}", type_of(v)))?;
    if items.len() != N {
        return Err(format!("expected {N} numbers {what}, got {}", items.len()));
    }
    let mut out = [0.0; N];
    for (k, item) in items.iter().enumerate() {
        out[k] = number(item).ok_or_else(|| {
            format!(
                "element {}: expected a number, got {}",
                k + 1,
                type_of(item)
            )
        })?;
    }
    Ok(out)
}

/// A coordinate of a pose grid: `(range, steps)` in the file's units, a fixed one as a
/// range of one point.
fn coordinate(v: &toml::Value) -> std::result::Result<([f64; 2], usize), String> {
    if let Some(x) = number(v) {
        return Ok(([x, x], 1));
    }
    let Some(t) = v.as_table() else {
        return Err(format!("expected {COORDINATE_FORMS}, got {}", type_of(v)));
    };
    if let Some(k) = t.keys().find(|k| !["range", "steps"].contains(&k.as_str())) {
        return Err(format!(
            "`{k}` is not accepted: expected {COORDINATE_FORMS}"
        ));
    }
    let (Some(range), Some(steps)) = (t.get("range"), t.get("steps")) else {
        return Err(format!(
            "expected {COORDINATE_FORMS}: both `range` and `steps`"
        ));
    };
    let [lo, hi] = numbers::<2>(range, "[lo, hi] in `range`")?;
    let steps = match steps.as_integer() {
        Some(n) if n >= 2 => usize::try_from(n).unwrap_or(usize::MAX),
        _ => {
            return Err(format!(
                "`steps` must be an integer ≥ 2 (both ends are poses), got {steps}; \
                 a fixed coordinate is the number itself"
            ));
        }
    };
    Ok(([lo, hi], steps))
}

/// The pose grid of a task's `poses` table (`where_` names the task), checked: every
/// coordinate well formed and the number of poses at most [`crate::poses::MAX_POSES`]
/// before anything is made.
fn pose_grid(poses: toml::Value, file: &str, where_: &str) -> Result<PoseGrid> {
    let at = |k: &str| format!("{where_}.poses.{k}");
    let toml::Value::Table(mut t) = poses else {
        return Err(bad(
            file,
            &format!("{where_}.poses"),
            format!("expected a table of coordinates, got {}", type_of(&poses)),
        ));
    };
    let mut grid = PoseGrid {
        ranges: [[0.0; 2]; 6],
        steps: [1; 6],
        wrench: [0.0; 6],
    };
    for (c, name) in COORDINATES.iter().enumerate() {
        let unit = if c < 3 { 1.0 } else { 1f64.to_radians() };
        match t.remove(*name) {
            Some(v) => {
                let (range, steps) = coordinate(&v).map_err(|m| bad(file, &at(name), m))?;
                grid.ranges[c] = range.map(|v| v * unit);
                grid.steps[c] = steps;
            }
            None if *name == "z" => {
                return Err(bad(
                    file,
                    &at("z"),
                    format!("missing: the height Z of the grid (m), {COORDINATE_FORMS}"),
                ));
            }
            None => {}
        }
    }
    if let Some(w) = t.remove("wrench") {
        grid.wrench = numbers::<6>(&w, "[F_x, F_y, F_z, N_x, N_y, N_z] (N, N·m)")
            .map_err(|m| bad(file, &at("wrench"), m))?;
    }
    if let Some(k) = t.keys().next() {
        return Err(bad(
            file,
            &at(k),
            format!(
                "unknown key; expected one of {}, wrench",
                COORDINATES.join(", ")
            ),
        ));
    }
    grid.check().map_err(|(k, m)| match k {
        Some(k) => bad(file, &at(k), m),
        None => bad(file, &format!("{where_}.poses"), m),
    })?;
    Ok(grid)
}

/// The paper's six test sets (Fig. 3–8), three variants each, as 18 motion tasks named
/// by their labels (`fig3 Z_p = 0.3 m`, …), in docs/model.md section 6's order.
pub fn paper_tasks() -> Vec<Task> {
    let mut tasks = Vec::new();
    for set in crate::paper::test_sets().into_iter().take(6) {
        for v in set.variants {
            tasks.push(Task {
                name: format!("{} {}", set.id, v.label),
                max_deflection: v.config.max_deflection_m,
                kind: TaskKind::Motion(v.config),
            });
        }
    }
    tasks
}

/// A task's name, checked: not empty or blank (it is the `task` cell of every row, and
/// tells the tasks apart) and at most [`crate::motion::MAX_LABEL_CHARS`] characters (it
/// titles the pictures). Control characters were refused with the file.
fn task_name(v: toml::Value, file: &str, key: &str) -> Result<String> {
    let toml::Value::String(name) = v else {
        return Err(bad(
            file,
            key,
            format!("must be a string, got {}", type_of(&v)),
        ));
    };
    if name.trim().is_empty() {
        return Err(bad(
            file,
            key,
            "empty: a task's name is its `task` column in the results".into(),
        ));
    }
    let chars = name.chars().count();
    if chars > crate::motion::MAX_LABEL_CHARS {
        return Err(bad(
            file,
            key,
            format!(
                "longer than {} characters ({chars}); it titles the pictures",
                crate::motion::MAX_LABEL_CHARS
            ),
        ));
    }
    Ok(name)
}

/// The motion of a task's table of motion keys, checked; every error names the study
/// file and the key inside the task (`task[2].samples`).
fn task_motion(mut t: toml::Table, file: &str, where_: &str) -> Result<MotionConfig> {
    if t.contains_key("label") {
        return Err(bad(
            file,
            &format!("{where_}.label"),
            "a study's task is named by `name`; `label` would change nothing".into(),
        ));
    }
    // A fixed-size array takes its first elements and ignores the rest when deserialised:
    // the point is checked here.
    if let Some(v) = t.get("start") {
        let p = numbers::<3>(v, "[X, Y, Z] (m)")
            .map_err(|m| bad(file, &format!("{where_}.start"), m))?;
        t.insert(
            "start".into(),
            toml::Value::Array(p.iter().map(|&x| toml::Value::Float(x)).collect()),
        );
    }
    let config: MotionConfig =
        crate::tomlio::from_table(t, file, &[]).map_err(|e| within(e, where_))?;
    match config.motion() {
        Ok(_) => Ok(config),
        Err(Error::Motion { key, message }) => Err(bad(
            file,
            &format!("{where_}.{}", key.replace('-', "_")),
            message,
        )),
        Err(e) => Err(bad(file, where_, e.to_string())),
    }
}

/// `e`, an error of a key inside the table `where_` of the study file, with its key
/// written from the file's top (`samples` → `task[2].samples`).
fn within(e: Error, where_: &str) -> Error {
    match e {
        Error::Key {
            file,
            line,
            key,
            leg,
            message,
        } => Error::Key {
            file,
            line,
            key: format!("{where_}.{key}"),
            leg,
            message,
        },
        Error::Syntax { file, message, .. } => Error::Key {
            file,
            line: None,
            key: where_.to_owned(),
            leg: None,
            message,
        },
        other => other,
    }
}

/// The tasks of a `[[task]]` table: one motion, one pose grid, one trajectory (read from
/// its file, relative to the study file at `path`), or (`paper = true`) the paper's six
/// test sets, three variants each, named by their labels (`fig3 Z_p = 0.3 m`, after the
/// table's `name` if it has one).
fn tasks_of(
    mut t: toml::Table,
    path: &Path,
    file: &str,
    where_: &str,
    paths: &mut Vec<PathBuf>,
) -> Result<Vec<Task>> {
    let name = t
        .remove("name")
        .map(|v| task_name(v, file, &format!("{where_}.name")))
        .transpose()?;
    match t.remove("paper") {
        Some(toml::Value::Boolean(true)) => {
            if let Some(k) = t.keys().next() {
                return Err(bad(
                    file,
                    &format!("{where_}.{k}"),
                    "a `paper = true` task takes only `name`".into(),
                ));
            }
            let mut tasks = paper_tasks();
            if let Some(n) = &name {
                for t in &mut tasks {
                    t.name = format!("{n} {}", t.name);
                }
            }
            return Ok(tasks);
        }
        Some(toml::Value::Boolean(false)) | None => {}
        Some(_) => {
            return Err(bad(
                file,
                &format!("{where_}.paper"),
                "must be `true` or `false`".into(),
            ));
        }
    }
    let name =
        name.ok_or_else(|| bad(file, &format!("{where_}.name"), "missing (a string)".into()))?;
    if let Some(v) = t.remove("trajectory") {
        let max_deflection = max_deflection_of(&mut t, file, where_)?;
        if let Some(k) = t.keys().next() {
            return Err(bad(
                file,
                &format!("{where_}.{k}"),
                "a trajectory task takes only `name`, `trajectory` and `max_deflection_m`".into(),
            ));
        }
        let key = format!("{where_}.trajectory");
        let toml::Value::String(relative) = v else {
            return Err(bad(
                file,
                &key,
                format!(
                    "must be a string, the CSV file's path relative to the study file, got {}",
                    type_of(&v)
                ),
            ));
        };
        if relative.trim().is_empty() {
            return Err(bad(
                file,
                &key,
                "empty: the trajectory's CSV file, relative to the study file".into(),
            ));
        }
        let csv = path.parent().unwrap_or(Path::new(".")).join(&relative);
        // A file that cannot be read is the study's error at the key; a file that is not
        // a valid trajectory is its own (file, line, column).
        let trajectory = Trajectory::load(&csv).map_err(|e| match e {
            Error::Io { path, source } => bad(file, &key, format!("{path}: {source}")),
            other => other,
        })?;
        paths.push(csv);
        return Ok(vec![Task {
            name,
            kind: TaskKind::Trajectory(Arc::new(trajectory)),
            max_deflection,
        }]);
    }
    if let Some(w) = t.remove("workspace") {
        if let Some(k) = t.keys().next() {
            return Err(bad(
                file,
                &format!("{where_}.{k}"),
                "a workspace task takes only `name` and `workspace`".into(),
            ));
        }
        let kind = TaskKind::Workspace(crate::workspace::WorkspaceTask::parse(w, file, where_)?);
        return Ok(vec![Task {
            name,
            kind,
            max_deflection: None,
        }]);
    }
    let (kind, max_deflection) = match t.remove("poses") {
        Some(poses) => {
            let max_deflection = max_deflection_of(&mut t, file, where_)?;
            if let Some(k) = t.keys().next() {
                return Err(bad(
                    file,
                    &format!("{where_}.{k}"),
                    "a pose-grid task takes only `name`, `poses` and `max_deflection_m`".into(),
                ));
            }
            (
                TaskKind::Poses(pose_grid(poses, file, where_)?),
                max_deflection,
            )
        }
        None => {
            let config = task_motion(t, file, where_)?;
            let max_deflection = config.max_deflection_m;
            (TaskKind::Motion(config), max_deflection)
        }
    };
    Ok(vec![Task {
        name,
        kind,
        max_deflection,
    }])
}

/// A trajectory's or a pose grid's `max_deflection_m` (m), taken out of its table and
/// checked: finite and > 0 (a motion task's is one of its motion keys).
fn max_deflection_of(t: &mut toml::Table, file: &str, where_: &str) -> Result<Option<f64>> {
    let Some(v) = t.remove("max_deflection_m") else {
        return Ok(None);
    };
    let key = format!("{where_}.max_deflection_m");
    match number(&v) {
        Some(d) if d > 0.0 && d.is_finite() => Ok(Some(d)),
        Some(d) => Err(bad(
            file,
            &key,
            format!("must be finite and > 0 (m), got {d}"),
        )),
        None => Err(bad(
            file,
            &key,
            format!("must be a number (m), got {}", type_of(&v)),
        )),
    }
}

/// A study, read from its file.
#[derive(Clone, Debug)]
pub struct Study {
    /// The study file's path, as given to [`Study::load`].
    pub path: PathBuf,
    /// The base robot file's path (relative to the study file in the file).
    pub robot_path: PathBuf,
    /// The base robot file's text.
    pub robot_text: String,
    /// The study file's text, as read and checked (what a run's fingerprint is to hash,
    /// rather than reading the file again).
    pub text: String,
    /// The trajectory tasks' CSV files (relative to the study file in the file), in task
    /// order: inputs an output must never replace.
    pub trajectory_paths: Vec<PathBuf>,
    /// The base robot file, parsed (each design is a copy with the axes' values set).
    robot_doc: toml::Table,
    /// The axes, in the file's order.
    pub axes: Vec<Axis>,
    /// The tasks, in the file's order.
    pub tasks: Vec<Task>,
    /// How the designs are drawn. For sampled studies each axis holds one value per
    /// design.
    pub sampling: Sampling,
    /// How the designs are ranked.
    pub rank: Rank,
    /// How each run's samples are evaluated (the results are the same either way; the
    /// benches compare the two).
    pub evaluator: Evaluator,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawStudy {
    robot: String,
    #[serde(default)]
    axis: Vec<RawAxis>,
    task: Vec<toml::Table>,
    max_designs: Option<u64>,
    sampling: Option<String>,
    samples: Option<u64>,
    seed: Option<u64>,
    rank: Option<RawRank>,
}

/// How the designs are drawn from the axes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sampling {
    /// Every combination of the axes' values (full factorial).
    Grid,
    /// `n` designs, each axis drawn independently and uniformly (seeded).
    Random(u64),
    /// `n` designs, each axis stratified into `n` equal parts, one design per part, the
    /// parts paired at random across axes (a Latin hypercube, seeded).
    Latin(u64),
}

/// An axis as written: its values, or a range.
enum Spec {
    Values(Vec<AxisValue>),
    Range {
        lo: f64,
        hi: f64,
        log: bool,
        steps: u64,
    },
}

impl Spec {
    /// How many values it gives on a grid (nothing made).
    fn count(&self) -> u64 {
        match self {
            Spec::Values(v) => v.len() as u64,
            Spec::Range { steps, .. } => *steps,
        }
    }

    /// The grid's values (`count` of them, which the study has checked).
    fn grid(&self) -> Vec<AxisValue> {
        match self {
            Spec::Values(v) => v.clone(),
            &Spec::Range {
                lo,
                hi,
                log,
                steps: n,
            } => (0..n)
                .map(|i| {
                    // Ends as written, round steps exact (crate::points).
                    AxisValue::One(if log {
                        crate::points::logarithmic(lo, hi, i, n)
                    } else {
                        crate::points::linear(lo, hi, i, n)
                    })
                })
                .collect(),
        }
    }

    /// The value at fraction `f ∈ [0, 1]` of a range (linear or logarithmic).
    fn at(&self, f: f64) -> f64 {
        match *self {
            Spec::Range {
                lo, hi, log: true, ..
            } => (lo.ln() + f * (hi.ln() - lo.ln())).exp(),
            Spec::Range { lo, hi, .. } => lo + f * (hi - lo),
            Spec::Values(_) => f64::NAN,
        }
    }

    /// `n` sampled values, one per design, from a generator seeded by `seed` and the
    /// axis's index `k`: uniform fractions, or (Latin) one per stratum in random order.
    fn sampled(&self, n: u64, seed: u64, k: usize, latin: bool) -> Vec<AxisValue> {
        let mut rng =
            fastrand::Rng::with_seed(seed ^ (k as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15));
        let strata: Vec<u64> = if latin {
            let mut p: Vec<u64> = (0..n).collect();
            rng.shuffle(&mut p);
            p
        } else {
            Vec::new()
        };
        (0..n)
            .map(|d| {
                let u = rng.f64();
                let f = if latin {
                    (strata[d as usize] as f64 + u) / n as f64
                } else {
                    u
                };
                match self {
                    Spec::Values(v) => {
                        let i = ((f * v.len() as f64) as usize).min(v.len() - 1);
                        v[i].clone()
                    }
                    Spec::Range { .. } => AxisValue::One(self.at(f)),
                }
            })
            .collect()
    }
}

/// An axis's specification: `values`, or `range` (with `steps` on a grid) and `scale`,
/// checked against the shape of its key's value (`shape`) and whatever cannot mean what
/// it says refused (`axis` names it, `axis[2]`). Nothing is made for a range.
fn axis_spec(a: &RawAxis, file: &str, axis: &str, shape: KeyShape, grid: bool) -> Result<Spec> {
    let at = |field: &str| format!("{axis}.{field}");
    match (&a.values, &a.range) {
        (Some(v), None) => {
            for (field, given) in [("steps", a.steps.is_some()), ("scale", a.scale.is_some())] {
                if given {
                    return Err(bad(
                        file,
                        &at(field),
                        "applies to a `range`, not to `values`".into(),
                    ));
                }
            }
            let values = v
                .iter()
                .map(|x| {
                    axis_value(x).ok_or_else(|| {
                        bad(
                            file,
                            axis,
                            format!("a value must be a number or six numbers, got {x}"),
                        )
                    })
                })
                .collect::<Result<Vec<_>>>()?;
            if values.is_empty() {
                return Err(bad(file, axis, "no values".into()));
            }
            if values.iter().any(|v| match v {
                AxisValue::One(x) => !x.is_finite(),
                AxisValue::Legs(l) => l.iter().any(|x| !x.is_finite()),
            }) {
                return Err(bad(file, axis, "values must be finite".into()));
            }
            if shape == KeyShape::Number {
                if let Some(j) = values.iter().position(|v| matches!(v, AxisValue::Legs(_))) {
                    return Err(bad(
                        file,
                        &at("values"),
                        format!(
                            "value {}: `{}` is one number, not one per leg",
                            j + 1,
                            a.key
                        ),
                    ));
                }
            }
            if grid {
                // By value (0 and -0 alike; the values are finite), in O(n log n): a file
                // may hold a hundred thousand values.
                let mut first = std::collections::BTreeMap::new();
                for (j, v) in values.iter().enumerate() {
                    let bits = |x: f64| (x + 0.0).to_bits();
                    let key = match v {
                        AxisValue::One(x) => (false, [bits(*x); 6]),
                        AxisValue::Legs(l) => (true, l.map(bits)),
                    };
                    if let Some(i) = first.insert(key, j) {
                        return Err(bad(
                            file,
                            &at("values"),
                            format!(
                                "value {} repeats value {}: on a grid it would be the same designs twice",
                                j + 1,
                                i + 1
                            ),
                        ));
                    }
                }
            }
            Ok(Spec::Values(values))
        }
        (None, Some(range)) => {
            let &[lo, hi] = range.as_slice() else {
                return Err(bad(
                    file,
                    &at("range"),
                    format!("expected two numbers [lo, hi], got {}", range.len()),
                ));
            };
            if !lo.is_finite() || !hi.is_finite() {
                return Err(bad(file, axis, "range needs finite ends".into()));
            }
            if lo == hi {
                return Err(bad(
                    file,
                    &at("range"),
                    "the ends are equal; for one value write `values = [v]`".into(),
                ));
            }
            let steps = match (grid, a.steps) {
                (true, Some(n)) if n >= 2 => n,
                (true, Some(n)) => {
                    return Err(bad(
                        file,
                        &at("steps"),
                        format!(
                            "must be ≥ 2 (both ends are values), got {n}; for one value write `values = [v]`"
                        ),
                    ));
                }
                (true, None) => {
                    return Err(bad(
                        file,
                        axis,
                        "a range on a grid needs `steps` ≥ 2".into(),
                    ));
                }
                (false, None) => 0,
                (false, Some(_)) => {
                    return Err(bad(
                        file,
                        &at("steps"),
                        "`steps` applies to grid sampling (a sampled range is continuous)".into(),
                    ));
                }
            };
            let log = match a.scale.as_deref() {
                None | Some("linear") => false,
                Some("log") if lo > 0.0 && hi > 0.0 => true,
                Some("log") => {
                    return Err(bad(
                        file,
                        &at("scale"),
                        "a log scale needs a positive range".into(),
                    ));
                }
                Some(s) => {
                    return Err(bad(
                        file,
                        &at("scale"),
                        format!("`{s}`: expected `linear` or `log`"),
                    ));
                }
            };
            Ok(Spec::Range { lo, hi, log, steps })
        }
        (Some(_), Some(_)) => Err(bad(file, axis, "give `values` or `range`, not both".into())),
        (None, None) => Err(bad(
            file,
            axis,
            "give `values = [...]`, or `range = [a, b]` (with `steps = n` on a grid)".into(),
        )),
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawAxis {
    key: String,
    values: Option<Vec<toml::Value>>,
    range: Option<Vec<f64>>,
    steps: Option<u64>,
    scale: Option<String>,
    tilt_pattern: Option<String>,
}

/// An axis's `tilt_pattern`: `mirrored` (true) turns each tilt λ into (+λ, −λ, +λ, −λ,
/// +λ, −λ), `uniform` (false, the default) gives every leg λ. Only on a `guide.tilt_deg`
/// axis of one number per value.
fn tilt_pattern(a: &RawAxis, file: &str, axis: &str) -> Result<bool> {
    let Some(p) = &a.tilt_pattern else {
        return Ok(false);
    };
    let at = format!("{axis}.tilt_pattern");
    if a.key != "guide.tilt_deg" {
        return Err(bad(
            file,
            &at,
            format!("applies to a `guide.tilt_deg` axis, not to `{}`", a.key),
        ));
    }
    let mirrored = match p.as_str() {
        "mirrored" => true,
        "uniform" => false,
        other => {
            return Err(bad(
                file,
                &at,
                format!("`{other}`: expected `uniform` or `mirrored`"),
            ));
        }
    };
    if mirrored
        && a.values
            .as_ref()
            .is_some_and(|v| v.iter().any(|x| x.is_array()))
    {
        return Err(bad(
            file,
            &at,
            "a mirrored pattern takes one angle per value and makes the six; give numbers".into(),
        ));
    }
    Ok(mirrored)
}

/// `v` as the mirrored pattern (+λ, −λ, +λ, −λ, +λ, −λ).
fn mirror(v: AxisValue) -> AxisValue {
    match v {
        AxisValue::One(x) => AxisValue::Legs([x, -x, x, -x, x, -x]),
        legs => legs,
    }
}

fn bad(file: &str, key: &str, message: String) -> Error {
    Error::Key {
        file: file.to_owned(),
        line: None,
        key: key.to_owned(),
        leg: None,
        message,
    }
}

fn axis_value(v: &toml::Value) -> Option<AxisValue> {
    match v {
        toml::Value::Array(items) if items.len() == 6 => {
            let legs: Option<Vec<f64>> = items.iter().map(number).collect();
            legs.and_then(|l| l.try_into().ok()).map(AxisValue::Legs)
        }
        other => number(other).map(AxisValue::One),
    }
}

/// What to do about too many designs under the limit `max`.
fn raise(max: u64) -> String {
    if max < MAX_DESIGNS_LIMIT {
        format!("raise `max_designs` (at most {MAX_DESIGNS_LIMIT}) to run them")
    } else {
        format!("{MAX_DESIGNS_LIMIT} is the most a study may have")
    }
}

/// The base robot file of the study at `path` (its key `robot`, relative to the study
/// file): its path and text, the design checked. A path that cannot be read is the
/// study's error at the key `robot`; a robot file that is not valid is its own error.
fn base_robot(path: &Path, file: &str, robot: &str) -> Result<(PathBuf, String)> {
    if robot.trim().is_empty() {
        return Err(bad(
            file,
            "robot",
            "empty: the base robot file, relative to the study file".into(),
        ));
    }
    let robot_path = path.parent().unwrap_or(Path::new(".")).join(robot);
    let robot_text = crate::tomlio::read(&robot_path).map_err(|e| match e {
        Error::Io { path, source } => bad(file, "robot", format!("{path}: {source}")),
        other => other,
    })?;
    // The base design must itself be valid.
    robot_file::parse(&robot_text, &robot_path.display().to_string())?;
    Ok((robot_path, robot_text))
}

/// The sampling of a study: its `sampling`, with `samples` and `seed` where they apply.
fn sampling_of(raw: &RawStudy, file: &str) -> Result<Sampling> {
    let sampling = match (raw.sampling.as_deref(), raw.samples) {
        (None | Some("grid"), None) => Sampling::Grid,
        (None | Some("grid"), Some(_)) => {
            return Err(bad(
                file,
                "samples",
                "applies to `random` and `latin` sampling".into(),
            ));
        }
        (Some("random"), Some(n)) if n > 0 => Sampling::Random(n),
        (Some("latin"), Some(n)) if n > 0 => Sampling::Latin(n),
        (Some("random" | "latin"), _) => {
            return Err(bad(
                file,
                "samples",
                "random and latin sampling need `samples` ≥ 1".into(),
            ));
        }
        (Some(other), _) => {
            return Err(bad(
                file,
                "sampling",
                format!("`{other}`: expected `grid`, `random` or `latin`"),
            ));
        }
    };
    if sampling == Sampling::Grid && raw.seed.is_some() {
        return Err(bad(
            file,
            "seed",
            "applies to `random` and `latin` sampling (a grid draws nothing)".into(),
        ));
    }
    Ok(sampling)
}

impl Task {
    /// The task's run on `robot`, every sample, with its geometry ([`crate::simulate::run_job`];
    /// `None` for a pose grid, which has no time).
    pub fn run(&self, robot: &RobotDescription) -> Option<Result<crate::simulate::Run>> {
        match &self.kind {
            TaskKind::Motion(m) => Some(
                crate::paper::job(robot, &self.name, m)
                    .and_then(|job| crate::simulate::run_job(&job)),
            ),
            TaskKind::Trajectory(t) => Some(
                Job::new(robot, &robot.design, &self.name, Arc::clone(t).into()).and_then(
                    |mut job| {
                        job.max_deflection = self.max_deflection;
                        crate::simulate::run_job(&job)
                    },
                ),
            ),
            TaskKind::Poses(_) | TaskKind::Workspace(_) => None,
        }
    }

    /// The task's sizing metrics on `robot`.
    pub fn sizing(&self, robot: &RobotDescription) -> Result<RunSizing> {
        self.sizing_on(robot, Evaluator::default())
    }

    /// [`Task::sizing`], a motion's samples evaluated by `evaluator`. A task whose parts
    /// collide or whose joints leave their limit (docs/model.md section 11) is an
    /// [`Error::Geometry`] naming the kind, the pair or leg and the time: the design is
    /// infeasible for it.
    pub fn sizing_on(&self, robot: &RobotDescription, evaluator: Evaluator) -> Result<RunSizing> {
        match &self.kind {
            TaskKind::Motion(m) => {
                let job = crate::paper::job(robot, &self.name, m)?;
                crate::simulate::sizing_of_job(&job, evaluator)
            }
            TaskKind::Trajectory(t) => {
                let mut job = Job::new(robot, &robot.design, &self.name, Arc::clone(t).into())?;
                job.max_deflection = self.max_deflection;
                crate::simulate::sizing_of_job(&job, evaluator)
            }
            TaskKind::Poses(grid) => {
                let model = pgk_generated::Robot::new(
                    robot.design.params(),
                    pgk_generated::Convention::Rpy,
                )
                .map_err(|e| Error::model(format!("{}: the robot", self.name), e))?;
                grid.sizing(
                    &model,
                    &robot.capacities(),
                    &robot.envelopes,
                    &robot.stiffness,
                    self.max_deflection,
                    &self.name,
                )
            }
            TaskKind::Workspace(w) => w.sizing(robot),
        }
    }
}

impl Study {
    /// Reads and checks the study file at `path` (with its robot file): every error names
    /// the file and the key, and nothing runs before the whole study is valid.
    pub fn load(path: &Path) -> Result<Study> {
        let file = path.display().to_string();
        let text = crate::tomlio::read(path)?;
        Study::from_text(path, &file, &text).map_err(|e| match e {
            // The line of a key the checks below name, where the parser did not.
            Error::Key {
                file: f,
                line: None,
                key,
                leg,
                message,
            } if f == file => Error::Key {
                line: crate::tomlio::line_of(&text, &key),
                file: f,
                key,
                leg,
                message,
            },
            other => other,
        })
    }

    /// The study of `text`, the file at `path` (named `file` in errors), checked in the
    /// order that makes nothing before it is known to be small enough: the file, the base
    /// robot, the sampling, each axis's key and form, the number of designs (counted
    /// without making a value), then the values, the tasks and the ranking.
    fn from_text(path: &Path, file: &str, text: &str) -> Result<Study> {
        let file = file.to_owned();
        let raw: RawStudy = crate::tomlio::parse(text, &file, &[])?;
        let (robot_path, robot_text) = base_robot(path, &file, &raw.robot)?;
        let robot_doc: toml::Table = robot_text
            .parse()
            .map_err(|e| bad(&file, "robot", format!("{e}")))?;
        let sampling = sampling_of(&raw, &file)?;
        let max = raw.max_designs.unwrap_or(DEFAULT_MAX_DESIGNS);
        if max > MAX_DESIGNS_LIMIT {
            return Err(bad(
                &file,
                "max_designs",
                format!(
                    "{max}: at most {MAX_DESIGNS_LIMIT} (a sampled axis holds a value per design in memory, and that many designs take hours)"
                ),
            ));
        }
        let grid = sampling == Sampling::Grid;
        let mut specs = Vec::with_capacity(raw.axis.len());
        let mut mirrored = Vec::with_capacity(raw.axis.len());
        for (k, a) in raw.axis.iter().enumerate() {
            let axis = format!("axis[{}]", k + 1);
            let shape = axis_key(&a.key).map_err(|m| bad(&file, &format!("{axis}.key"), m))?;
            if let Some(j) = raw.axis[..k].iter().position(|b| b.key == a.key) {
                return Err(bad(
                    &file,
                    &format!("{axis}.key"),
                    format!(
                        "`{}` is also the key of axis[{}]: one axis per key (the last would set every design's value, and the results would have two columns of one name)",
                        a.key,
                        j + 1
                    ),
                ));
            }
            specs.push(axis_spec(a, &file, &axis, shape, grid)?);
            mirrored.push(tilt_pattern(a, &file, &axis)?);
        }
        let designs = match sampling {
            Sampling::Grid => specs.iter().try_fold(1u64, |n, s| n.checked_mul(s.count())),
            Sampling::Random(n) | Sampling::Latin(n) => Some(n),
        };
        match designs {
            Some(n) if n <= max => {}
            Some(n) if !grid => {
                return Err(bad(
                    &file,
                    "max_designs",
                    format!("{n} samples, more than {max}; {}", raise(max)),
                ));
            }
            Some(n) => {
                return Err(bad(
                    &file,
                    "max_designs",
                    format!("the axes make {n} designs, more than {max}; {}", raise(max)),
                ));
            }
            None => {
                return Err(bad(
                    &file,
                    "max_designs",
                    format!(
                        "the axes make more than {} designs (the product of their numbers of values overflows), more than {max}",
                        u64::MAX
                    ),
                ));
            }
        }
        let seed = raw.seed.unwrap_or(0);
        let axes = raw
            .axis
            .iter()
            .zip(&specs)
            .zip(&mirrored)
            .enumerate()
            .map(|(k, ((a, spec), &mirrored))| {
                let values = match sampling {
                    Sampling::Grid => spec.grid(),
                    Sampling::Random(n) | Sampling::Latin(n) => {
                        spec.sampled(n, seed, k, matches!(sampling, Sampling::Latin(_)))
                    }
                };
                Axis {
                    key: a.key.clone(),
                    values: if mirrored {
                        values.into_iter().map(mirror).collect()
                    } else {
                        values
                    },
                }
            })
            .collect();
        let mut tasks: Vec<Task> = Vec::with_capacity(raw.task.len());
        let mut names = std::collections::BTreeSet::new();
        let mut trajectory_paths = Vec::new();
        for (k, t) in raw.task.into_iter().enumerate() {
            let where_ = format!("task[{}]", k + 1);
            for task in tasks_of(t, path, &file, &where_, &mut trajectory_paths)? {
                if !names.insert(task.name.clone()) {
                    return Err(bad(
                        &file,
                        &format!("{where_}.name"),
                        format!("a second task named `{}`", task.name),
                    ));
                }
                tasks.push(task);
            }
        }
        if tasks.is_empty() {
            return Err(bad(
                &file,
                "task",
                "a study needs at least one [[task]]".into(),
            ));
        }
        let rank = raw
            .rank
            .unwrap_or_default()
            .check()
            .map_err(|(k, m)| bad(&file, &format!("rank.{k}"), m))?;
        let study = Study {
            path: path.to_owned(),
            robot_path,
            robot_text,
            text: text.to_owned(),
            trajectory_paths,
            robot_doc,
            axes,
            tasks,
            sampling,
            rank,
            evaluator: Evaluator::default(),
        };
        study.check_tilt_axes(&file)?;
        Ok(study)
    }

    /// Refuses an axis over `guide.tilt_deg` when every task sets its own tilt
    /// (`tilt_deg`), which replaces the axis's: the axis would change nothing.
    fn check_tilt_axes(&self, file: &str) -> Result<()> {
        let every_task_tilts = self.tasks.iter().all(|t| match &t.kind {
            TaskKind::Motion(m) => m.tilt_deg.is_some(),
            TaskKind::Poses(_) | TaskKind::Trajectory(_) | TaskKind::Workspace(_) => false,
        });
        match self.axes.iter().position(|a| a.key == "guide.tilt_deg") {
            Some(k) if every_task_tilts => Err(bad(
                file,
                &format!("axis[{}].key", k + 1),
                "every task sets its own `tilt_deg`, which replaces the robot's tilt: the axis would change nothing".into(),
            )),
            _ => Ok(()),
        }
    }

    /// How many designs the study has: the axes' values multiplied on a grid, the
    /// samples otherwise.
    pub fn designs(&self) -> u64 {
        match self.sampling {
            Sampling::Grid => self
                .axes
                .iter()
                .map(|a| a.values.len() as u64)
                .fold(1u64, u64::saturating_mul),
            Sampling::Random(n) | Sampling::Latin(n) => n,
        }
    }

    /// The value index of each axis for design `d`: on a grid the last axis varies
    /// fastest; a sampled study's axes hold design `d`'s value at index `d`.
    pub fn choice(&self, mut d: u64) -> Vec<usize> {
        if self.sampling != Sampling::Grid {
            return vec![d as usize; self.axes.len()];
        }
        let mut out = vec![0; self.axes.len()];
        for (k, a) in self.axes.iter().enumerate().rev() {
            let n = a.values.len() as u64;
            out[k] = (d % n) as usize;
            d /= n;
        }
        out
    }

    /// The robot file of a design: the base file's table with each axis's value at its
    /// key.
    pub(crate) fn design_table(
        &self,
        choice: &[usize],
    ) -> std::result::Result<toml::Table, String> {
        let mut doc = self.robot_doc.clone();
        for (a, &c) in self.axes.iter().zip(choice) {
            let value = match &a.values[c] {
                AxisValue::One(x) => toml::Value::Float(*x),
                AxisValue::Legs(l) => {
                    toml::Value::Array(l.iter().map(|&x| toml::Value::Float(x)).collect())
                }
            };
            let parts: Vec<&str> = a.key.split('.').collect();
            let (last, tables) = parts.split_last().ok_or("empty key")?;
            let mut t = &mut doc;
            for p in tables {
                t = t
                    .entry(p.to_string())
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()))
                    .as_table_mut()
                    .ok_or_else(|| format!("`{p}` is not a table"))?;
            }
            t.insert(last.to_string(), value);
        }
        Ok(doc)
    }

    /// Design `d`: its robot, or why it is not a valid robot (the robot file's message).
    pub fn design(&self, d: u64) -> std::result::Result<RobotDescription, String> {
        let doc = self.design_table(&self.choice(d))?;
        robot_file::from_table(doc, &format!("design {d}")).map_err(|e| e.to_string())
    }

    /// Every task of design `d`: its sizing metrics, or why it failed (in words).
    pub fn evaluate(&self, d: u64) -> Vec<std::result::Result<RunSizing, String>> {
        self.evaluate_with(d, &self.motions())
    }

    /// Each task's motion, made and validated once for every design (`None` for a pose
    /// grid or a trajectory, read and checked with the study), or why it is not valid (in
    /// words).
    fn motions(&self) -> Motions {
        self.tasks
            .iter()
            .map(|t| match &t.kind {
                TaskKind::Motion(m) => Some(m.motion().map_err(|e| e.to_string())),
                TaskKind::Poses(_) | TaskKind::Trajectory(_) | TaskKind::Workspace(_) => None,
            })
            .collect()
    }

    /// [`Study::evaluate`] with the tasks' motions made: what [`Task::sizing_on`] gives,
    /// the motion not made again for every design.
    fn evaluate_with(
        &self,
        d: u64,
        motions: &Motions,
    ) -> Vec<std::result::Result<RunSizing, String>> {
        let robot = match self.design(d) {
            Ok(r) => r,
            Err(e) => return vec![Err(e); self.tasks.len()],
        };
        self.tasks
            .iter()
            .zip(motions)
            .map(|(t, motion)| match (&t.kind, motion) {
                (TaskKind::Motion(config), Some(Ok(motion))) => {
                    crate::paper::job_with(&robot, &t.name, config, *motion)
                        .and_then(|job| crate::simulate::sizing_of_job(&job, self.evaluator))
                        .map_err(|e| e.to_string())
                }
                (_, Some(Err(e))) => Err(e.clone()),
                _ => t
                    .sizing_on(&robot, self.evaluator)
                    .map_err(|e| e.to_string()),
            })
            .collect()
    }

    /// Designs `range` evaluated in parallel (rayon), in design order: the same for any
    /// number of threads.
    pub fn evaluate_range(
        &self,
        range: std::ops::Range<u64>,
    ) -> Vec<(u64, Vec<std::result::Result<RunSizing, String>>)> {
        use rayon::prelude::*;
        let motions = self.motions();
        range
            .into_par_iter()
            .map(|d| (d, self.evaluate_with(d, &motions)))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use crate::tomlio::line_of;

    const TEXT: &str = "robot = \"r.toml\"\nsamples = 3\n\n[[axis]]\nkey = \"a\"\n\n[[axis]]\nkey = \"b\"\nvalues = [1]\n\n[[task]]\nname = \"t\"\n[task.poses]\nx = 1\n\n[rank]\nobjective = \"x\"\n\n[[rank.constraint]]\nmetric = \"m\"\n";

    #[test]
    fn lines_of_keys() {
        assert_eq!(line_of(TEXT, "robot"), Some(1));
        assert_eq!(line_of(TEXT, "samples"), Some(2));
        assert_eq!(line_of(TEXT, "axis[1].key"), Some(5));
        assert_eq!(line_of(TEXT, "axis[2].key"), Some(8));
        assert_eq!(line_of(TEXT, "axis[2].values"), Some(9));
        assert_eq!(line_of(TEXT, "axis[2]"), Some(7));
        assert_eq!(line_of(TEXT, "task[1].name"), Some(12));
        assert_eq!(line_of(TEXT, "task[1].poses.x"), Some(14));
        assert_eq!(line_of(TEXT, "rank.objective"), Some(17));
        assert_eq!(line_of(TEXT, "rank.constraint[1].metric"), Some(20));
        assert_eq!(line_of(TEXT, "axis[3].key"), None);
        assert_eq!(line_of(TEXT, "axis[1].values"), None);
    }
}
