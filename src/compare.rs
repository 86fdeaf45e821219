//! `pgk compare A.toml B.toml … --out DIR`: two or more robots through the same tasks
//! (the paper's six test sets, or a study file's tasks), their curves overlaid on shared
//! axes and a table of differences per task, actuator and metric: the paper's "compare
//! one design with a competing design" in one command.
//!
//! The first robot is the reference: every difference is `other − first`, and relative
//! differences are to the first robot's value.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use pgk_sim::metric::{Metric, Worse};
use pgk_sim::robot_file::{self, RobotDescription};
use pgk_sim::simulate::Run;
use pgk_sim::sizing::RunSizing;
use pgk_sim::study::{Study, Task};

use crate::error::{Error, Result};
use crate::outdir::OutputDir;
use crate::output::{self, csv_field, decimal};
use crate::plot::{self, Quantity};

/// Most robots one comparison takes (the curves stay distinguishable).
pub const MAX_ROBOTS: usize = 6;

/// One robot's outcome on one task.
struct Outcome {
    sizing: std::result::Result<RunSizing, String>,
    run: Option<Run>,
}

/// Labels for the robots: their file stems, made unique by their position where two are
/// the same.
fn labels(paths: &[PathBuf]) -> Vec<String> {
    let stems: Vec<String> = paths
        .iter()
        .map(|p| {
            p.file_stem().map_or_else(
                || p.display().to_string(),
                |s| s.to_string_lossy().into_owned(),
            )
        })
        .collect();
    stems
        .iter()
        .enumerate()
        .map(|(i, s)| {
            if stems.iter().filter(|t| *t == s).count() > 1 {
                format!("{s}#{}", i + 1)
            } else {
                s.clone()
            }
        })
        .collect()
}

/// What `pgk compare` is asked to do.
#[derive(Clone, Debug)]
pub struct CompareOptions {
    /// The robot files; the first is the reference.
    pub robots: Vec<PathBuf>,
    /// A study file whose tasks to run instead of the paper's test sets.
    pub study: Option<PathBuf>,
    /// Write into a directory pgk did not write.
    pub force: bool,
}

/// What a comparison prints.
#[derive(Clone, Debug, PartialEq)]
pub struct Compared {
    /// The table for stdout.
    pub table: String,
    /// One line per robot and task whose parts collide or whose joints leave their limit
    /// (`ROBOT, TASK: interference: …`), for stderr.
    pub warnings: Vec<String>,
}

/// Runs the comparison into `out_dir`.
pub fn run(opts: &CompareOptions, out_dir: &Path) -> Result<Compared> {
    if !(2..=MAX_ROBOTS).contains(&opts.robots.len()) {
        return Err(Error::Input(format!(
            "pgk compare needs 2 to {MAX_ROBOTS} robot files, got {}",
            opts.robots.len()
        )));
    }
    let robots: Vec<RobotDescription> = opts
        .robots
        .iter()
        .map(|p| robot_file::load(p))
        .collect::<std::result::Result<_, _>>()?;
    let (tasks, trajectories): (Vec<Task>, Vec<PathBuf>) = match &opts.study {
        Some(s) => {
            let study = Study::load(s)?;
            (study.tasks, study.trajectory_paths)
        }
        None => (pgk_sim::study::paper_tasks(), Vec::new()),
    };
    let mut inputs: Vec<&Path> = opts.robots.iter().map(PathBuf::as_path).collect();
    inputs.extend(opts.study.as_deref());
    inputs.extend(trajectories.iter().map(PathBuf::as_path));
    let dir = OutputDir::create(out_dir, &inputs, opts.force)?;
    let out = dir.staging().to_owned();
    let names = labels(&opts.robots);
    // Every task × robot, in parallel.
    use rayon::prelude::*;
    let outcomes: Vec<Vec<Outcome>> = tasks
        .par_iter()
        .map(|t| {
            robots
                .iter()
                .zip(&names)
                .map(|(r, name)| outcome(t, r, name))
                .collect()
        })
        .collect();
    let mut drawn = vec![false; tasks.len()];
    for (k, (t, o)) in tasks.iter().zip(&outcomes).enumerate() {
        let runs: Vec<Run> = o.iter().filter_map(|o| o.run.clone()).collect();
        if runs.is_empty() {
            continue;
        }
        drawn[k] = true;
        for (q, what, suffix) in [
            (Quantity::Force, "actuator forces", "forces"),
            (Quantity::Afi, "actuator force index", "afi"),
        ] {
            let stem = out.join(format!("task_{}_{suffix}", k + 1));
            plot::plot(&runs, q, &format!("{}: {what}", t.name), &stem)?;
        }
    }
    output::write(&out.join("tasks.csv"), task_index(&tasks, &drawn))?;
    output::write(
        &out.join("differences.csv"),
        differences(&tasks, &names, &outcomes),
    )?;
    output::write(
        &out.join("summary.json"),
        &output::json_text(&summary(&tasks, &names, &opts.robots, &outcomes))?,
    )?;
    output::write(&out.join("run.json"), &output::provenance()?)?;
    dir.commit()?;
    let mut warnings = Vec::new();
    for (t, o) in tasks.iter().zip(&outcomes) {
        for (name, o) in names.iter().zip(o) {
            if let Some(reason) = o.run.as_ref().and_then(|r| r.geometry?.reason()) {
                warnings.push(format!("{name}, {}: {reason}", t.name));
            }
        }
    }
    Ok(Compared {
        table: table(&tasks, &names, &outcomes),
        warnings,
    })
}

/// Robot `robot` on task `t`: a motion's run (with its curves), or a pose grid's
/// metrics.
fn outcome(t: &Task, robot: &RobotDescription, name: &str) -> Outcome {
    match t.run(robot) {
        Some(Ok(mut run)) => {
            run.label = name.to_owned();
            Outcome {
                sizing: Ok(run.sizing),
                run: Some(run),
            }
        }
        Some(Err(e)) => Outcome {
            sizing: Err(e.to_string()),
            run: None,
        },
        None => Outcome {
            sizing: t.sizing(robot).map_err(|e| e.to_string()),
            run: None,
        },
    }
}

/// `differences.csv`: per task, actuator (or `all` for a run-level metric) and metric,
/// each robot's value, then each other robot's difference to the first and its ratio.
fn differences(tasks: &[Task], names: &[String], outcomes: &[Vec<Outcome>]) -> String {
    let mut csv = String::from("task,leg,metric");
    for n in names {
        let _ = write!(csv, ",{}", csv_field(n));
    }
    for n in &names[1..] {
        let _ = write!(
            csv,
            ",{},{}",
            csv_field(&format!("{n}_minus_{}", names[0])),
            csv_field(&format!("{n}_vs_{}_percent", names[0]))
        );
    }
    csv.push('\n');
    let cell = |x: f64| {
        if x.is_finite() {
            decimal(x)
        } else {
            String::new()
        }
    };
    for (t, o) in tasks.iter().zip(outcomes) {
        let mut rows: Vec<(String, Metric, Vec<f64>)> = Vec::new();
        for m in Metric::ACTUATOR {
            for leg in 0..6 {
                let v = o
                    .iter()
                    .map(|o| {
                        o.sizing
                            .as_ref()
                            .map_or(f64::NAN, |z| m.of_actuator(&z.actuators[leg]))
                    })
                    .collect();
                rows.push(((leg + 1).to_string(), m, v));
            }
        }
        for m in Metric::RUN {
            let v = o
                .iter()
                .map(|o| o.sizing.as_ref().map_or(f64::NAN, |z| m.worst_in(z)))
                .collect();
            rows.push(("all".into(), m, v));
        }
        for (leg, m, v) in rows {
            let _ = write!(csv, "{},{leg},{}", csv_field(&t.name), m.key());
            for x in &v {
                let _ = write!(csv, ",{}", cell(*x));
            }
            for x in &v[1..] {
                let d = x - v[0];
                let pct = if v[0] != 0.0 {
                    100.0 * d / v[0].abs()
                } else {
                    f64::NAN
                };
                let _ = write!(csv, ",{},{}", cell(d), cell(pct));
            }
            csv.push('\n');
        }
    }
    csv
}

/// `summary.json`: the robots, and per task each robot's metrics or why it failed.
fn summary(
    tasks: &[Task],
    names: &[String],
    paths: &[PathBuf],
    outcomes: &[Vec<Outcome>],
) -> serde_json::Value {
    let num = |x: f64| {
        if x.is_finite() {
            serde_json::json!(x)
        } else {
            serde_json::Value::Null
        }
    };
    let robots: Vec<serde_json::Value> = names
        .iter()
        .zip(paths)
        .map(|(n, p)| serde_json::json!({"label": n, "file": p.display().to_string()}))
        .collect();
    let per_task: Vec<serde_json::Value> = tasks
        .iter()
        .zip(outcomes)
        .map(|(t, o)| {
            let results: Vec<serde_json::Value> = names
                .iter()
                .zip(o)
                .map(|(n, o)| match &o.sizing {
                    Err(e) => serde_json::json!({"robot": n, "feasible": false, "reason": e}),
                    Ok(z) => {
                        let actuators: Vec<serde_json::Value> = z
                            .actuators
                            .iter()
                            .map(|a| {
                                let mut m = serde_json::Map::new();
                                m.insert("leg".into(), serde_json::json!(a.leg));
                                for k in Metric::ACTUATOR {
                                    m.insert(k.key().into(), num(k.of_actuator(a)));
                                }
                                serde_json::Value::Object(m)
                            })
                            .collect();
                        serde_json::json!({
                            "robot": n,
                            "feasible": true,
                            "saturated": z.saturated,
                            "all_actuator_min_afi_percent": num(z.all_actuator_min_afi),
                            "min_inverse_condition": num(z.min_inverse_condition),
                            "actuators": actuators,
                        })
                    }
                })
                .collect();
            serde_json::json!({"task": t.name, "results": results})
        })
        .collect();
    serde_json::json!({
        "reference": names[0],
        "robots": robots,
        "tasks": per_task,
    })
}

/// The note under the table: on what "better" rests.
pub const BETTER_NOTE: &str = "✓: better than the first robot on that metric alone. The force index \
AFI = 100 (C − |τ|)/C rests on each robot's own capacity C: a higher capacity alone makes AFI \
better at equal forces; the forces, speeds and powers compare the mechanics alone.";

/// The table on stdout: per task (its name in full on a line of its own), each robot's
/// worst peak force, RMS force, peak speed, peak power and minimum force index over its
/// actuators, and the others' change against the first; then [`BETTER_NOTE`].
fn table(tasks: &[Task], names: &[String], outcomes: &[Vec<Outcome>]) -> String {
    let metrics = [
        (Metric::PeakForce, 1),
        (Metric::RmsForce, 1),
        (Metric::PeakSpeed, 4),
        (Metric::PeakPower, 1),
        (Metric::MinAfi, 1),
    ];
    let w = names
        .iter()
        .map(|n| n.chars().count())
        .chain(std::iter::once(5))
        .max()
        .unwrap_or(5);
    let mut s = String::new();
    let _ = writeln!(
        s,
        "worst over the actuators; in brackets the change against {} (✓: better)",
        names[0]
    );
    let _ = write!(s, "  {:<w$}", "robot");
    for (m, _) in metrics {
        let _ = write!(s, " {:>24}", m.key());
    }
    s.push('\n');
    for (k, (t, per_robot)) in tasks.iter().zip(outcomes).enumerate() {
        let _ = writeln!(s, "task {}: {}", k + 1, t.name);
        for (r, (n, o)) in names.iter().zip(per_robot).enumerate() {
            let _ = write!(s, "  {n:<w$}");
            match (&o.sizing, &per_robot[0].sizing) {
                (Err(_), _) => {
                    let _ = write!(s, " {:>24}", "failed");
                }
                (Ok(z), first) => {
                    for (m, digits) in metrics {
                        let v = m.worst_in(z);
                        let change = match first {
                            Ok(f) if r > 0 => {
                                let f = m.worst_in(f);
                                let better = match m.worse() {
                                    Worse::Lower => v > f,
                                    _ => v < f,
                                };
                                let pct = if f != 0.0 {
                                    output::table_number(100.0 * (v - f) / f.abs(), 1)
                                } else {
                                    "n/a".into()
                                };
                                let zero = pct.parse::<f64>().is_ok_and(|p| p == 0.0);
                                let sign = if pct.starts_with('-') || zero || pct == "n/a" {
                                    ""
                                } else {
                                    "+"
                                };
                                let unit = if pct == "n/a" { "" } else { "%" };
                                let mark = if better { " ✓" } else { "" };
                                format!(" ({sign}{pct}{unit}{mark})")
                            }
                            _ => String::new(),
                        };
                        let cell = format!("{}{change}", output::table_number(v, digits));
                        let _ = write!(s, " {cell:>24}");
                    }
                }
            }
            s.push('\n');
        }
    }
    s.push_str(BETTER_NOTE);
    s.push('\n');
    s
}

/// `tasks.csv`: task number N (as in the `task_N_*` file names), the task's name, and
/// its pictures (none for a pose grid, which has no curves).
fn task_index(tasks: &[Task], drawn: &[bool]) -> String {
    let mut csv = String::from("n,task,forces,afi\n");
    for (k, (t, &d)) in tasks.iter().zip(drawn).enumerate() {
        let n = k + 1;
        let (f, a) = if d {
            (format!("task_{n}_forces.png"), format!("task_{n}_afi.png"))
        } else {
            (String::new(), String::new())
        };
        let _ = writeln!(csv, "{n},{},{f},{a}", csv_field(&t.name));
    }
    csv
}
