//! What `pgk simulate` and `pgk paper` do once their arguments are read, for every front
//! (the command line, the Python package): read the robot, motion and trajectory files,
//! run, write the output directory (complete or absent, [`crate::outdir`]) and return the
//! summary as the text the command prints, with the warnings each run raised. The fronts
//! only turn their arguments into [`SimulateOptions`] and [`PaperOptions`] and show the
//! [`Report`].
//!
//! Units are SI (m, kg, s, N, rad) unless a name says otherwise; legs are numbered 1–6.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use pgk_sim::motion::MotionConfig;
use pgk_sim::paper;
use pgk_sim::robot_file::{self, RobotDescription};
use pgk_sim::simulate::{self, Run};

use crate::error::{Error, Result};
use crate::outdir::OutputDir;
use crate::output::{self, RunSummary};
use crate::plot::{self, Quantity};

/// One simulation (`pgk simulate`): a test motion (a motion file, overridden by the
/// parameters set in `config`) or a trajectory file.
#[derive(Clone, Debug, Default)]
pub struct SimulateOptions {
    /// The robot file [default: the built-in default robot].
    pub robot: Option<PathBuf>,
    /// The motion file (TOML, the keys of [`MotionConfig`]); `config` overrides it.
    pub motion: Option<PathBuf>,
    /// A trajectory CSV (docs/model.md section 6.1) to run instead of a test motion; then
    /// only `config.label` and `config.max_deflection_m` may be set.
    pub trajectory: Option<PathBuf>,
    /// The motion's parameters given one by one (the command's flags); unset ones are the
    /// motion file's, else the defaults.
    pub config: MotionConfig,
    /// Write into an existing directory pgk did not write (never over an input).
    pub force: bool,
    /// The command line `run.json` records [default: this process's].
    pub command: Option<Vec<String>>,
}

/// The paper's test sets (`pgk paper`).
#[derive(Clone, Debug, Default)]
pub struct PaperOptions {
    /// The robot file [default: the built-in default robot].
    pub robot: Option<PathBuf>,
    /// Write into an existing directory pgk did not write (never over an input).
    pub force: bool,
    /// The command line `run.json` records [default: this process's].
    pub command: Option<Vec<String>>,
}

/// What a run or a paper reproduction wrote and found.
#[derive(Clone, Debug, Default)]
pub struct Report {
    /// The summary the command prints on stdout (tables and the geometry and stiffness
    /// lines), each line ending in `\n`.
    pub text: String,
    /// Every run's warning that an actuator exceeds its capacity.
    pub saturation: Vec<String>,
    /// Every run's warning that its parts collide or a joint exceeds its limit.
    pub interference: Vec<String>,
    /// Every run whose deflection of P exceeds its task's tolerance (always a failure).
    pub deflection: Vec<String>,
}

impl Report {
    /// The report of `runs`: their warnings, and `text` followed by their geometry and
    /// stiffness lines.
    fn of(runs: &[&Run], mut text: String) -> Report {
        for line in [
            output::geometry_summary(runs),
            output::stiffness_summary(runs),
        ]
        .into_iter()
        .flatten()
        {
            text.push_str(&line);
            text.push('\n');
        }
        let each = |warning: fn(&Run) -> Option<String>| -> Vec<String> {
            runs.iter().filter_map(|r| warning(r)).collect()
        };
        Report {
            text,
            saturation: each(output::saturation_warning),
            interference: each(output::geometry_warning),
            deflection: each(output::deflection_failure),
        }
    }
}

/// The robot file at `path`, or the built-in default robot.
pub fn load_robot(path: Option<&Path>) -> Result<RobotDescription> {
    match path {
        Some(p) => Ok(robot_file::load(p)?),
        None => Ok(RobotDescription::default_robot()),
    }
}

/// `pgk simulate`: runs the motion or trajectory of `opts` and writes into `out`
/// `motion.csv`, the plots, the layout, `summary.json`, `robot.toml` (the robot as
/// simulated), `motion.toml` (a test motion's resolved parameters) and `run.json`.
pub fn simulate(opts: &SimulateOptions, out: &Path) -> Result<Report> {
    let robot = load_robot(opts.robot.as_deref())?;
    let mut inputs: Vec<&Path> = opts.robot.iter().map(PathBuf::as_path).collect();
    if let Some(path) = &opts.trajectory {
        let trajectory = pgk_sim::trajectory::Trajectory::load(path)?;
        let label = opts
            .config
            .label
            .clone()
            .unwrap_or_else(|| format!("trajectory {}", trajectory.name));
        MotionConfig {
            label: Some(label.clone()),
            max_deflection_m: opts.config.max_deflection_m,
            ..MotionConfig::default()
        }
        .check_values()
        .map_err(|e| motion_error(e, &opts.config, &MotionConfig::default(), None))?;
        let mut job = simulate::Job::new(&robot, &robot.design, &label, trajectory.into())?;
        job.max_deflection = opts.config.max_deflection_m;
        inputs.push(path);
        return write_simulation(opts, out, &robot, &job, &inputs, None);
    }
    let file = match &opts.motion {
        Some(p) => MotionConfig::load_checked(p)?,
        None => MotionConfig::default(),
    };
    let flags = opts.config.clone();
    let config = file.clone().overridden_by(flags.clone());
    let motion = config
        .motion()
        .map_err(|e| motion_error(e, &flags, &file, opts.motion.as_deref()))?;
    let label = config.label_for(&motion);
    let job = paper::job(&robot, &label, &config)?;
    inputs.extend(opts.motion.as_deref());
    let tilted = RobotDescription {
        name: robot.name.clone(),
        design: paper::with_tilt(&robot.design, &config),
        drive: robot.drive.clone(),
        envelopes: robot.envelopes,
        rod_density: robot.rod_density,
        stiffness: robot.stiffness,
    };
    write_simulation(
        opts,
        out,
        &tilted,
        &job,
        &inputs,
        Some(&config.resolved().to_toml()),
    )
}

/// `pgk paper`: the paper's six test sets and the mirrored tilt sets into `out`: per
/// figure its CSV and plots, the variants' layouts, `summary.json`, `robot.toml`, each
/// variant's motion file in `motions/`, `run.json` and the layout of the run whose parts
/// come closest.
pub fn paper(opts: &PaperOptions, out_dir: &Path) -> Result<Report> {
    let robot = load_robot(opts.robot.as_deref())?;
    let inputs: Vec<&Path> = opts.robot.iter().map(PathBuf::as_path).collect();
    let dir = OutputDir::create(out_dir, &inputs, opts.force)?;
    let out = dir.staging().to_owned();
    let figures = paper::run(&robot)?;
    let mut summary = BTreeMap::new();
    let mut rows = Vec::new();
    for fig in &figures {
        output::write_csv(&out.join(format!("{}.csv", fig.id)), &fig.runs)?;
        plots(&fig.runs, fig.title, &robot, &out, &format!("{}_", fig.id))?;
        let s: Vec<RunSummary> = fig.runs.iter().map(RunSummary::of).collect();
        rows.extend(s.iter().map(|r| (fig.id.to_owned(), r.clone())));
        summary.insert(fig.id.to_owned(), s);
    }
    output::write(&out.join("summary.json"), &output::summary_json(&summary)?)?;
    output::write(&out.join("robot.toml"), robot_file::to_toml(&robot))?;
    // Each variant's motion as a motion file (`pgk simulate --robot robot.toml --motion
    // motions/fig5_2.toml` reruns it).
    let motions = out.join("motions");
    output::create_dir(&motions)?;
    for set in paper::test_sets() {
        for (k, v) in set.variants.iter().enumerate() {
            let config = MotionConfig {
                label: Some(v.label.clone()),
                ..v.config.clone()
            };
            output::write(
                &motions.join(format!("{}_{}.toml", set.id, k + 1)),
                config.resolved().to_toml(),
            )?;
        }
    }
    output::write(
        &out.join("run.json"),
        &output::provenance_of(opts.command.as_deref())?,
    )?;
    variant_layouts(&figures, &robot, &out)?;
    // The run whose parts come closest, of every figure (the first on ties).
    let closest = figures
        .iter()
        .flat_map(|f| f.runs.iter().map(move |r| (f.id, r)))
        .min_by(|a, b| {
            let c = |r: &Run| r.geometry.map_or(f64::INFINITY, |g| g.min_clearance_m);
            c(a.1).total_cmp(&c(b.1))
        });
    if let Some((id, run)) = closest {
        layout(
            run,
            &robot,
            &format!(
                "{}: {id} {}, the paper's run whose parts come closest",
                robot.name, run.label
            ),
            &out,
        )?;
    }
    dir.commit()?;
    let runs: Vec<&Run> = figures.iter().flat_map(|f| &f.runs).collect();
    Ok(Report::of(&runs, output::table(&rows)))
}

/// A motion's refusal, naming the value as the user gave it: the flag (`--rise`) when a
/// flag set it, else the motion file's key when the file did (a value no motion can have
/// was refused when the file was read; here it is one that does nothing in the merged
/// motion, or its combination with the others), else the parameter, whose default is at
/// fault.
fn motion_error(
    e: pgk_sim::Error,
    flags: &MotionConfig,
    file: &MotionConfig,
    file_path: Option<&Path>,
) -> Error {
    match e {
        pgk_sim::Error::Motion { key, message } if flags.is_set(key) => {
            Error::Input(format!("--{key}: {message}"))
        }
        pgk_sim::Error::Motion { key, message } => match file_path {
            Some(path) if file.is_set(key) => Error::Sim(pgk_sim::Error::Key {
                file: path.display().to_string(),
                line: None,
                key: key.replace('-', "_"),
                leg: None,
                message,
            }),
            _ => Error::Sim(pgk_sim::Error::Motion { key, message }),
        },
        e => Error::Sim(e),
    }
}

/// `job` run and its outputs written into `out_dir` (never over one of `inputs`): the CSV
/// of every sample, the plots, the layout, `summary.json`, `robot` as simulated
/// (`robot.toml`), the motion file `motion_toml` when the run is a test motion,
/// `run.json`; then the tables and the warnings.
fn write_simulation(
    opts: &SimulateOptions,
    out_dir: &Path,
    robot: &RobotDescription,
    job: &simulate::Job,
    inputs: &[&Path],
    motion_toml: Option<&str>,
) -> Result<Report> {
    let run = simulate::run_job(job)?;
    let dir = OutputDir::create(out_dir, inputs, opts.force)?;
    let out = dir.staging().to_owned();
    let runs = [run];
    output::write_csv(&out.join("motion.csv"), &runs)?;
    plots(&runs, &job.label, robot, &out, "")?;
    layout(
        &runs[0],
        robot,
        &format!("{}: {}", robot.name, runs[0].label),
        &out,
    )?;
    let s = RunSummary::of(&runs[0]);
    output::write(&out.join("summary.json"), &output::json_text(&s)?)?;
    output::write(&out.join("robot.toml"), robot_file::to_toml(robot))?;
    if let Some(text) = motion_toml {
        output::write(&out.join("motion.toml"), text)?;
    }
    output::write(
        &out.join("run.json"),
        &output::provenance_of(opts.command.as_deref())?,
    )?;
    dir.commit()?;
    let text = output::table(&[("simulate".to_owned(), s)]) + &output::sizing_table(&runs[0]);
    Ok(Report::of(&[&runs[0]], text))
}

/// The plots of one set of runs: forces and force index against time, force against
/// speed, and the all-actuator minimum force index.
fn plots(
    runs: &[Run],
    title: &str,
    robot: &RobotDescription,
    dir: &Path,
    prefix: &str,
) -> Result<()> {
    let name = &robot.name;
    for (q, what, suffix) in [
        (Quantity::Force, "actuator forces", "forces"),
        (Quantity::Afi, "actuator force index", "afi"),
    ] {
        let stem = dir.join(format!("{prefix}{suffix}"));
        plot::plot(runs, q, &format!("{title}: {what} ({name})"), &stem)?;
    }
    if let Some(first) = runs.first() {
        let caps = robot.capacities();
        let capacity = |r: usize, i: usize, v: f64| {
            let params = runs.get(r).map_or(&first.params, |run| &run.params);
            caps.at(params, i, v)
        };
        plot::force_speed(
            runs,
            &capacity,
            &format!("{title}: force against speed ({name})"),
            &dir.join(format!("{prefix}force_speed")),
        )?;
    }
    plot::min_afi(
        runs,
        &format!("{title}: all-actuator minimum force index ({name})"),
        &dir.join(format!("{prefix}min_afi")),
    )?;
    crate::plot_deflection::deflection(
        runs,
        &format!("{title}: deflection of P under the cutting force ({name})"),
        &dir.join(format!("{prefix}deflection")),
    )?;
    Ok(())
}

/// `layout.svg`/`.png`: `run`'s robot (with the envelopes of `robot`) from above and from
/// the side at the pose of its smallest clearance, the closest pair marked.
fn layout(run: &Run, robot: &RobotDescription, title: &str, dir: &Path) -> Result<()> {
    if let Some(scene) = crate::layout::Scene::of_run(run, &robot.envelopes) {
        crate::layout::draw(&scene, title, &dir.join("layout"))?;
    }
    Ok(())
}

/// `<fig>_layout_<k>.svg`/`.png` for each variant `k` of each figure whose variants are
/// different robots (the tilted and mirrored guides of Fig. 5–6): each variant's robot
/// at the pose of its smallest clearance, drawn side by side.
fn variant_layouts(figures: &[paper::Figure], robot: &RobotDescription, out: &Path) -> Result<()> {
    use rayon::prelude::*;
    let jobs: Vec<(&str, usize, &Run)> = figures
        .iter()
        .filter(|f| f.runs.windows(2).any(|w| w[0].params != w[1].params))
        .flat_map(|f| f.runs.iter().enumerate().map(move |(k, r)| (f.id, k, r)))
        .collect();
    let drawn: Vec<Result<()>> = jobs
        .par_iter()
        .map(|&(id, k, run)| {
            let Some(scene) = crate::layout::Scene::of_run(run, &robot.envelopes) else {
                return Ok(());
            };
            let title = format!("{}: {id}, variant {} ({})", robot.name, k + 1, run.label);
            crate::layout::draw(&scene, &title, &out.join(format!("{id}_layout_{}", k + 1)))?;
            Ok(())
        })
        .collect();
    drawn.into_iter().collect()
}
