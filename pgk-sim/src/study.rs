//! Design studies: a base robot, axes over any robot-file key, tasks (motions), every
//! design × task simulated and measured with the sizing metrics, the designs ranked.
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

use serde::Deserialize;

use crate::error::{Error, Result};
use crate::motion::MotionConfig;
use crate::poses::PoseGrid;
use crate::rank::{Rank, RawRank};
use crate::robot_file::{self, RobotDescription};
use crate::simulate::{Evaluator, simulate_with};
use crate::sizing::RunSizing;

/// Largest number of designs a study runs unless its file raises `max_designs`.
pub const DEFAULT_MAX_DESIGNS: u64 = 100_000;

/// The keys of a `[drive]` table (docs/model.md section 9), which a base robot need not
/// have.
const DRIVE_KEYS: [&str; 5] = ["lead", "rotor_inertia", "viscous", "coulomb", "capacity"];

/// Whether `key` (dotted) is a key of the robot file `doc`, or a drive key.
fn is_robot_key(doc: &toml::Table, key: &str) -> bool {
    if let Some(k) = key.strip_prefix("drive.") {
        return DRIVE_KEYS.contains(&k);
    }
    let mut t = doc;
    let parts: Vec<&str> = key.split('.').collect();
    for (i, p) in parts.iter().enumerate() {
        match t.get(*p) {
            Some(toml::Value::Table(inner)) if i + 1 < parts.len() => t = inner,
            Some(toml::Value::Table(_)) => return false,
            Some(_) => return i + 1 == parts.len(),
            None => return false,
        }
    }
    false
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

/// One task: a named motion or static pose grid.
#[derive(Clone, Debug, PartialEq)]
pub struct Task {
    /// Its name, the `task` column of the results.
    pub name: String,
    /// What the design is run through.
    pub kind: TaskKind,
}

/// What a task runs.
#[derive(Clone, Debug, PartialEq)]
pub enum TaskKind {
    /// A motion (the keys of a motion file).
    Motion(MotionConfig),
    /// A static pose grid with gravity and a wrench at every pose.
    Poses(PoseGrid),
}

/// Each task's motion (`None` for a pose grid), or why it is not valid, in words.
type Motions = Vec<Option<std::result::Result<crate::motion::Motion, String>>>;

/// A coordinate of a pose grid as written: fixed, or a range with its points.
#[derive(Deserialize)]
#[serde(untagged)]
enum RawCoordinate {
    Fixed(f64),
    Range { range: [f64; 2], steps: usize },
}

/// A `poses` table as written (positions in m, angles in degrees).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPoses {
    x: Option<RawCoordinate>,
    y: Option<RawCoordinate>,
    z: RawCoordinate,
    roll_deg: Option<RawCoordinate>,
    pitch_deg: Option<RawCoordinate>,
    yaw_deg: Option<RawCoordinate>,
    wrench: Option<[f64; 6]>,
}

impl RawPoses {
    fn grid(self) -> PoseGrid {
        let mut grid = PoseGrid {
            ranges: [[0.0; 2]; 6],
            steps: [1; 6],
            wrench: self.wrench.unwrap_or([0.0; 6]),
        };
        let coords = [
            self.x,
            self.y,
            Some(self.z),
            self.roll_deg,
            self.pitch_deg,
            self.yaw_deg,
        ];
        for (c, coord) in coords.into_iter().enumerate() {
            let unit = if c < 3 { 1.0 } else { 1f64.to_radians() };
            let (range, steps) = match coord {
                None => ([0.0, 0.0], 1),
                Some(RawCoordinate::Fixed(v)) => ([v, v], 1),
                Some(RawCoordinate::Range { range, steps }) => (range, steps),
            };
            grid.ranges[c] = range.map(|v| v * unit);
            grid.steps[c] = steps;
        }
        grid
    }
}

/// The paper's six test sets (Fig. 3–8), three variants each, as 18 motion tasks named
/// by their labels (`fig3 Z_p = 0.3 m`, …), in docs/model.md section 6's order.
pub fn paper_tasks() -> Vec<Task> {
    let mut tasks = Vec::new();
    for set in crate::paper::test_sets().into_iter().take(6) {
        for v in set.variants {
            tasks.push(Task {
                name: format!("{} {}", set.id, v.label),
                kind: TaskKind::Motion(v.config),
            });
        }
    }
    tasks
}

/// The tasks of a `[[task]]` table: one motion, one pose grid, or (`paper = true`) the
/// paper's six test sets, three variants each, named by their labels (`fig3 Z_p = 0.3 m`,
/// after the table's `name` if it has one).
fn tasks_of(mut t: toml::Table, file: &str, where_: &str) -> Result<Vec<Task>> {
    let name = match t.remove("name") {
        Some(toml::Value::String(n)) => Some(n),
        None => None,
        Some(_) => {
            return Err(bad(
                file,
                &format!("{where_}.name"),
                "must be a string".into(),
            ));
        }
    };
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
    let kind = match t.remove("poses") {
        Some(poses) => {
            if let Some(k) = t.keys().next() {
                return Err(bad(
                    file,
                    &format!("{where_}.{k}"),
                    "a pose-grid task takes only `name` and `poses`".into(),
                ));
            }
            let text = toml::to_string(&toml::Table::from_iter([("poses".to_owned(), poses)]))
                .unwrap_or_default();
            #[derive(Deserialize)]
            #[serde(deny_unknown_fields)]
            struct Wrapper {
                poses: RawPoses,
            }
            let raw: Wrapper = crate::tomlio::parse(&text, &format!("{file} {where_}"), &[])?;
            let grid = raw.poses.grid();
            grid.check()
                .map_err(|(k, m)| bad(file, &format!("{where_}.poses.{k}"), m))?;
            TaskKind::Poses(grid)
        }
        None => {
            let motion = MotionConfig::parse(
                &toml::to_string(&t).unwrap_or_default(),
                &format!("{file} {where_}"),
            )?;
            motion
                .motion()
                .map_err(|e| bad(file, where_, e.to_string()))?;
            TaskKind::Motion(motion)
        }
    };
    Ok(vec![Task { name, kind }])
}

/// A study, read from its file.
#[derive(Clone, Debug)]
pub struct Study {
    /// The base robot file's path (relative to the study file in the file).
    pub robot_path: PathBuf,
    /// The base robot file's text.
    pub robot_text: String,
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
        steps: usize,
    },
}

impl Spec {
    /// The grid's values.
    fn grid(&self) -> Vec<AxisValue> {
        match self {
            Spec::Values(v) => v.clone(),
            &Spec::Range { steps: n, .. } => (0..n)
                .map(|i| {
                    let f = if n == 1 {
                        0.0
                    } else {
                        i as f64 / (n - 1) as f64
                    };
                    AxisValue::One(self.at(f))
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

/// An axis's specification: `values`, or `range` (with `steps` on a grid) and `scale`.
fn axis_spec(a: &RawAxis, file: &str, key: &str, grid: bool) -> Result<Spec> {
    match (&a.values, a.range, a.steps) {
        (Some(v), None, None) => {
            let values = v
                .iter()
                .map(|x| {
                    axis_value(x).ok_or_else(|| {
                        bad(
                            file,
                            key,
                            format!("a value must be a number or six numbers, got {x}"),
                        )
                    })
                })
                .collect::<Result<Vec<_>>>()?;
            if values.is_empty() {
                return Err(bad(file, key, "no values".into()));
            }
            Ok(Spec::Values(values))
        }
        (None, Some([lo, hi]), steps) => {
            let steps = match (grid, steps) {
                (true, Some(n)) if n >= 1 => n,
                (true, _) => {
                    return Err(bad(file, key, "a range on a grid needs `steps` ≥ 1".into()));
                }
                (false, None) => 0,
                (false, Some(_)) => {
                    return Err(bad(file, key, "`steps` applies to grid sampling".into()));
                }
            };
            if !lo.is_finite() || !hi.is_finite() {
                return Err(bad(file, key, "range needs finite ends".into()));
            }
            let log = match a.scale.as_deref() {
                None | Some("linear") => false,
                Some("log") if lo > 0.0 && hi > 0.0 => true,
                Some("log") => {
                    return Err(bad(file, key, "a log scale needs a positive range".into()));
                }
                Some(s) => {
                    return Err(bad(
                        file,
                        key,
                        format!("scale `{s}`: expected `linear` or `log`"),
                    ));
                }
            };
            Ok(Spec::Range { lo, hi, log, steps })
        }
        _ => Err(bad(
            file,
            key,
            "give `values = [...]`, or `range = [a, b]` (with `steps = n` on a grid)".into(),
        )),
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawAxis {
    key: String,
    values: Option<Vec<toml::Value>>,
    range: Option<[f64; 2]>,
    steps: Option<usize>,
    scale: Option<String>,
}

/// The 1-based line of a dotted key with array indices (`axis[2].key`, `task[1]`,
/// `rank.constraint[1].metric`, `samples`) in the TOML `text`: the key's own line, or its
/// table's header line when the key is a table. `None` when it is not written there.
fn line_of(text: &str, key: &str) -> Option<usize> {
    // The key as (name, index) segments; the last one, without an index, is the key
    // inside its table.
    let mut segs: Vec<(String, Option<usize>)> = Vec::new();
    for part in key.split('.') {
        match part.split_once('[') {
            Some((name, rest)) => {
                let idx = rest.trim_end_matches(']').parse().ok()?;
                segs.push((name.to_owned(), Some(idx)));
            }
            None => segs.push((part.to_owned(), None)),
        }
    }
    let (table, leaf) = match segs.last() {
        Some((name, None)) => (&segs[..segs.len() - 1], Some(name.clone())),
        _ => (&segs[..], None),
    };
    let table_name: Vec<&str> = table.iter().map(|s| s.0.as_str()).collect();
    let table_name = table_name.join(".");
    // How many elements each array of tables has had so far.
    let mut counts: std::collections::BTreeMap<String, usize> = Default::default();
    let mut current = String::new();
    let mut header_line = if table.is_empty() { Some(0) } else { None };
    for (n, line) in text.lines().enumerate() {
        let t = line.trim();
        let header = t
            .strip_prefix("[[")
            .and_then(|h| h.strip_suffix("]]"))
            .map(|h| (h.trim(), true))
            .or_else(|| {
                t.strip_prefix('[')
                    .and_then(|h| h.strip_suffix(']'))
                    .map(|h| (h.trim(), false))
            });
        if let Some((h, array)) = header {
            if array {
                *counts.entry(h.to_owned()).or_default() += 1;
            }
            current = h.to_owned();
            // In the wanted table, at the wanted element of every array on its path?
            let here = current == table_name
                && table.iter().enumerate().all(|(k, (_, idx))| {
                    idx.is_none_or(|i| {
                        let prefix: Vec<&str> = table[..=k].iter().map(|s| s.0.as_str()).collect();
                        counts.get(&prefix.join(".")) == Some(&i)
                    })
                });
            if here {
                header_line = Some(n + 1);
            } else if header_line.is_some() {
                // Past the wanted table: the key is not written in it.
                if leaf.is_some() {
                    return None;
                }
            }
            continue;
        }
        if let (Some(h), Some(k)) = (header_line, &leaf) {
            let written = t
                .strip_prefix(k.as_str())
                .is_some_and(|rest| rest.trim_start().starts_with('='));
            if written && (h > 0 || current.is_empty()) {
                return Some(n + 1);
            }
        }
    }
    match leaf {
        None => header_line.filter(|&h| h > 0),
        Some(_) => None,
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
    let num = |v: &toml::Value| v.as_float().or_else(|| v.as_integer().map(|i| i as f64));
    match v {
        toml::Value::Array(items) if items.len() == 6 => {
            let legs: Option<Vec<f64>> = items.iter().map(num).collect();
            legs.and_then(|l| l.try_into().ok()).map(AxisValue::Legs)
        }
        other => num(other).map(AxisValue::One),
    }
}

impl Task {
    /// The task's run on `robot`, every sample (`None` for a pose grid, which has no
    /// time).
    pub fn run(&self, robot: &RobotDescription) -> Option<Result<crate::simulate::Run>> {
        match &self.kind {
            TaskKind::Motion(m) => Some(crate::paper::job(robot, &self.name, m).and_then(|job| {
                simulate_with(&job.robot, &job.capacities, &job.motion, &self.name)
            })),
            TaskKind::Poses(_) => None,
        }
    }

    /// The task's sizing metrics on `robot`.
    pub fn sizing(&self, robot: &RobotDescription) -> Result<RunSizing> {
        self.sizing_on(robot, Evaluator::default())
    }

    /// [`Task::sizing`], a motion's samples evaluated by `evaluator`.
    pub fn sizing_on(&self, robot: &RobotDescription, evaluator: Evaluator) -> Result<RunSizing> {
        match &self.kind {
            TaskKind::Motion(m) => {
                let job = crate::paper::job(robot, &self.name, m)?;
                crate::simulate::sizing_of_job(&job, evaluator)
            }
            TaskKind::Poses(grid) => {
                let model = pgk_generated::Robot::new(
                    robot.design.params(),
                    pgk_generated::Convention::Rpy,
                )
                .map_err(|e| Error::model(format!("{}: the robot", self.name), e))?;
                grid.sizing(&model, &robot.capacities(), &self.name)
            }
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
                line: line_of(&text, &key),
                file: f,
                key,
                leg,
                message,
            },
            other => other,
        })
    }

    fn from_text(path: &Path, file: &str, text: &str) -> Result<Study> {
        let file = file.to_owned();
        let raw: RawStudy = crate::tomlio::parse(text, &file, &[])?;
        let robot_path = path.parent().unwrap_or(Path::new(".")).join(&raw.robot);
        let robot_text = crate::tomlio::read(&robot_path)?;
        // The base design must itself be valid.
        robot_file::parse(&robot_text, &robot_path.display().to_string())?;
        let sampling = match (raw.sampling.as_deref(), raw.samples) {
            (None | Some("grid"), None) => Sampling::Grid,
            (None | Some("grid"), Some(_)) => {
                return Err(bad(
                    &file,
                    "samples",
                    "applies to `random` and `latin` sampling".into(),
                ));
            }
            (Some("random"), Some(n)) if n > 0 => Sampling::Random(n),
            (Some("latin"), Some(n)) if n > 0 => Sampling::Latin(n),
            (Some("random" | "latin"), _) => {
                return Err(bad(
                    &file,
                    "samples",
                    "random and latin sampling need `samples` ≥ 1".into(),
                ));
            }
            (Some(other), _) => {
                return Err(bad(
                    &file,
                    "sampling",
                    format!("`{other}`: expected `grid`, `random` or `latin`"),
                ));
            }
        };
        let max = raw.max_designs.unwrap_or(DEFAULT_MAX_DESIGNS);
        if let Sampling::Random(n) | Sampling::Latin(n) = sampling {
            if n > max {
                return Err(bad(
                    &file,
                    "max_designs",
                    format!("{n} samples, more than {max}; raise `max_designs` to run them"),
                ));
            }
        }
        let mut axes = Vec::with_capacity(raw.axis.len());
        for (k, a) in raw.axis.iter().enumerate() {
            let key = format!("axis[{}]", k + 1);
            let spec = axis_spec(a, &file, &key, sampling == Sampling::Grid)?;
            let values = match sampling {
                Sampling::Grid => spec.grid(),
                Sampling::Random(n) | Sampling::Latin(n) => spec.sampled(
                    n,
                    raw.seed.unwrap_or(0),
                    k,
                    matches!(sampling, Sampling::Latin(_)),
                ),
            };
            if values.is_empty() {
                return Err(bad(&file, &key, "no values".into()));
            }
            if values.iter().any(|v| match v {
                AxisValue::One(x) => !x.is_finite(),
                AxisValue::Legs(l) => l.iter().any(|x| !x.is_finite()),
            }) {
                return Err(bad(&file, &key, "values must be finite".into()));
            }
            axes.push(Axis {
                key: a.key.clone(),
                values,
            });
        }
        let mut tasks: Vec<Task> = Vec::with_capacity(raw.task.len());
        for (k, t) in raw.task.into_iter().enumerate() {
            let where_ = format!("task[{}]", k + 1);
            for task in tasks_of(t, &file, &where_)? {
                if tasks.iter().any(|t| t.name == task.name) {
                    return Err(bad(
                        &file,
                        &format!("{where_}.name"),
                        format!("a second task named `{}`", task.name),
                    ));
                }
                tasks.push(task);
            }
        }
        let rank = raw
            .rank
            .unwrap_or_default()
            .check()
            .map_err(|(k, m)| bad(&file, &format!("rank.{k}"), m))?;
        let robot_doc: toml::Table = robot_text
            .parse()
            .map_err(|e| bad(&file, "robot", format!("{e}")))?;
        let study = Study {
            robot_path,
            robot_text,
            robot_doc,
            axes,
            tasks,
            sampling,
            rank,
            evaluator: Evaluator::default(),
        };
        if study.tasks.is_empty() {
            return Err(bad(
                &file,
                "task",
                "a study needs at least one [[task]]".into(),
            ));
        }
        if study.designs() > max {
            return Err(bad(
                &file,
                "max_designs",
                format!(
                    "the axes make {} designs, more than {max}; raise `max_designs` to run them",
                    study.designs()
                ),
            ));
        }
        // Every axis key must be a key of the robot file (or of its optional `[drive]`).
        for (k, a) in study.axes.iter().enumerate() {
            if !is_robot_key(&study.robot_doc, &a.key) {
                return Err(bad(
                    &file,
                    &format!("axis[{}].key", k + 1),
                    format!("`{}` is not a key of the robot file", a.key),
                ));
            }
        }
        Ok(study)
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
    fn design_table(&self, choice: &[usize]) -> std::result::Result<toml::Table, String> {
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
    /// grid), or why it is not valid (in words).
    fn motions(&self) -> Motions {
        self.tasks
            .iter()
            .map(|t| match &t.kind {
                TaskKind::Motion(m) => Some(m.motion().map_err(|e| e.to_string())),
                TaskKind::Poses(_) => None,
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
    use super::line_of;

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
