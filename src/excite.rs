//! `pgk excite`: an exciting trajectory for identification, written out:
//! `trajectory.csv` (the columns `pgk simulate --trajectory` reads, with exact rates),
//! `excitation.json` (`cond₂(W)` before and after, the coefficients, the limits and how
//! close the motion comes to each), `pose.svg`/`.png` (the six pose coordinates over one
//! period) and `run.json`, in an [`OutputDir`]. The mathematics is
//! `pgk_sim::excite`'s.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use pgk_sim::excite::{self, Approach, Excitation, ExciteOptions, fourier::COORDINATES};
use pgk_sim::robot_file;
use serde::Serialize;

use crate::error::Result;
use crate::outdir::OutputDir;
use crate::output::{self, decimal};
use crate::plot::{Panel, time_series};

/// What `pgk excite` was asked for: plain values, the flags' meaning; `None` takes
/// [`ExciteOptions::default_for`]'s value.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ExciteRequest {
    /// The robot file.
    pub robot: PathBuf,
    /// Harmonics per coordinate.
    pub harmonics: Option<usize>,
    /// Base frequency (Hz).
    pub frequency: Option<f64>,
    /// The centre pose: X, Y, Z (m), roll, pitch, yaw (rad, `rpy`).
    pub center: Option<[f64; 6]>,
    /// Intervals of the sampled period.
    pub samples: Option<usize>,
    /// Largest actuator speed (m/s).
    pub max_speed: Option<f64>,
    /// Fraction of each limit kept free.
    pub margin: Option<f64>,
    /// BFGS iterations per start.
    pub iterations: Option<usize>,
    /// Random starts.
    pub restarts: Option<usize>,
    /// Seed of the starts.
    pub seed: Option<u64>,
    /// Write into a directory pgk did not write.
    pub force: bool,
}

impl ExciteRequest {
    /// The library's options for `robot`: the defaults where the request has none.
    pub fn options(&self, robot: &robot_file::RobotDescription) -> ExciteOptions {
        let d = ExciteOptions::default_for(robot);
        ExciteOptions {
            harmonics: self.harmonics.unwrap_or(d.harmonics),
            frequency: self.frequency.unwrap_or(d.frequency),
            center: self.center.unwrap_or(d.center),
            samples: self.samples.unwrap_or(d.samples),
            max_speed: self.max_speed.or(d.max_speed),
            margin: self.margin.unwrap_or(d.margin),
            iterations: self.iterations.unwrap_or(d.iterations),
            restarts: self.restarts.unwrap_or(d.restarts),
            seed: self.seed.unwrap_or(d.seed),
        }
    }
}

/// The finished excitation.
pub struct Excited {
    /// The result.
    pub excitation: Excitation,
    /// `excitation.json`'s text.
    pub summary_json: String,
    /// The trajectory file written (in the committed directory).
    pub trajectory: PathBuf,
}

/// `trajectory.csv`: `t, x1..x6, xd1..xd6, xdd1..xdd6`, one row per instant of the
/// period, numbers in round-trip decimals: what `pgk simulate --trajectory` reads
/// (docs/model.md section 6.1) and, with `tau1..tau6` added, `pgk identify --data`.
pub fn trajectory_csv(e: &Excitation) -> String {
    let mut s = String::from("t");
    for p in ["x", "xd", "xdd"] {
        for i in 1..=6 {
            let _ = write!(s, ",{p}{i}");
        }
    }
    s.push('\n');
    for (t, st) in e.samples() {
        output::push_decimal(&mut s, t);
        for row in st {
            for v in row {
                s.push(',');
                output::push_decimal(&mut s, v);
            }
        }
        s.push('\n');
    }
    s
}

#[derive(Serialize)]
struct Coefficients {
    coordinate: &'static str,
    unit: &'static str,
    center: f64,
    sin: Vec<f64>,
    cos: Vec<f64>,
    peak_deviation: f64,
}

#[derive(Serialize)]
struct Conditions {
    initial: f64,
    optimised: f64,
    of: String,
}

#[derive(Serialize)]
struct StartSummary {
    initial: f64,
    optimised: f64,
    iterations: usize,
    restored_scale: f64,
}

#[derive(Serialize)]
struct Optimiser {
    method: &'static str,
    iterations_per_start: usize,
    restarts: usize,
    seed: u64,
    margin: f64,
    penalty: f64,
    evaluations: usize,
    starts: Vec<StartSummary>,
}

#[derive(Serialize)]
struct LimitSummary {
    stroke_m: [[f64; 2]; 6],
    max_speed_m_s: [Option<f64>; 6],
    capacity: &'static str,
    #[serde(rename = "capacity_at_rest_N")]
    capacity_at_rest_n: [f64; 6],
    max_joint_angle_deg: f64,
    center_clearance_m: f64,
}

#[derive(Serialize)]
struct ClearanceApproach {
    #[serde(flatten)]
    approach: Approach,
    parts: String,
}

#[derive(Serialize)]
struct Closest {
    stroke_m: [Approach; 6],
    speed_m_s: [Option<Approach>; 6],
    #[serde(rename = "force_N")]
    force_n: [Approach; 6],
    joint_angle_deg: Approach,
    clearance_m: ClearanceApproach,
    tightest: String,
}

#[derive(Serialize)]
struct Summary {
    robot: String,
    convention: &'static str,
    motion: &'static str,
    harmonics: usize,
    #[serde(rename = "base_frequency_Hz")]
    base_frequency_hz: f64,
    period_s: f64,
    samples: usize,
    center_m_rad: [f64; 6],
    center_m_deg: [f64; 6],
    base_parameters: usize,
    condition_number: Conditions,
    optimiser: Optimiser,
    coefficients: Vec<Coefficients>,
    limits: LimitSummary,
    closest: Closest,
    geometry: pgk_sim::clearance::GeometryReport,
}

fn summary(robot: &robot_file::RobotDescription, e: &Excitation) -> Summary {
    let f = &e.fourier;
    let o = &e.options;
    let peak = f.peak_deviation(o.samples);
    let p = robot.design.params();
    let a = &e.assessment;
    let (c, kind, pair) = a.clearance;
    let caps = robot.capacities();
    Summary {
        robot: robot.name.clone(),
        convention: "rpy",
        motion: "x_k(t) = c_k + Σ_l a_kl·sin(2π·l·f·t) + b_kl·cos(2π·l·f·t), l = 1..L \
                 (sin: a_kl, cos: b_kl); at rest in the centre pose at t = 0 and t = 1/f \
                 (pose, rate and acceleration), periodic",
        harmonics: o.harmonics,
        base_frequency_hz: o.frequency,
        period_s: f.period(),
        samples: o.samples + 1,
        center_m_rad: o.center,
        center_m_deg: core::array::from_fn(|k| {
            if k < 3 {
                o.center[k]
            } else {
                o.center[k].to_degrees()
            }
        }),
        base_parameters: e.base_parameters,
        condition_number: Conditions {
            initial: e.initial_condition,
            optimised: e.condition,
            of: format!(
                "cond₂ of the base regressor W stacked over the {} samples ({}×{}), \
                 unscaled, as pgk identify's condition_number; initial: the best start's \
                 feasible starting motion",
                o.samples + 1,
                6 * (o.samples + 1),
                e.base_parameters
            ),
        },
        optimiser: Optimiser {
            method: "BFGS on ln cond₂(W) + ρ·Σ max(0, margin − slack)², forward-difference \
                     gradients, Armijo backtracking; every start and optimum scaled down to \
                     keep every limit (bisection); seeded random starts",
            iterations_per_start: o.iterations,
            restarts: o.restarts,
            seed: o.seed,
            margin: o.margin,
            penalty: excite::optimise::PENALTY,
            evaluations: e.evaluations,
            starts: e
                .starts
                .iter()
                .map(|s| StartSummary {
                    initial: s.initial,
                    optimised: s.optimised,
                    iterations: s.iterations,
                    restored_scale: s.restored_scale,
                })
                .collect(),
        },
        coefficients: (0..6)
            .map(|k| Coefficients {
                coordinate: COORDINATES[k],
                unit: if k < 3 { "m" } else { "rad" },
                center: f.center[k],
                sin: f.sin[k].clone(),
                cos: f.cos[k].clone(),
                peak_deviation: peak[k],
            })
            .collect(),
        limits: LimitSummary {
            stroke_m: p.stroke,
            max_speed_m_s: e.max_speed,
            capacity: if caps.as_curves().is_some() {
                "drive.capacity, against speed"
            } else {
                "actuator.max_force, at every speed"
            },
            capacity_at_rest_n: core::array::from_fn(|i| caps.at(&p, i, 0.0)),
            max_joint_angle_deg: robot.envelopes.max_joint_angle_deg,
            center_clearance_m: e.center_clearance,
        },
        closest: Closest {
            stroke_m: a.stroke,
            speed_m_s: a.speed,
            force_n: a.force,
            joint_angle_deg: a.joint,
            clearance_m: ClearanceApproach {
                approach: c,
                parts: kind.parts(pair),
            },
            tightest: {
                let (s, what) = a.tightest();
                format!("{what}: {:.1} % of its range left", 100.0 * s)
            },
        },
        geometry: e.geometry,
    }
}

/// Runs `pgk excite`: the robot read, the excitation optimised, then the output
/// directory written whole.
pub fn run(req: &ExciteRequest, out: &Path) -> Result<Excited> {
    let robot = robot_file::load(&req.robot)?;
    let opts = req.options(&robot);
    opts.validate()?;
    let dir = OutputDir::create(out, &[req.robot.as_path()], req.force)?;
    let e = excite::excite(&robot, &opts)?;
    let staging = dir.staging().to_owned();
    let summary_json = output::json_text(&summary(&robot, &e))?;
    output::write(&staging.join("trajectory.csv"), trajectory_csv(&e))?;
    output::write(&staging.join("excitation.json"), &summary_json)?;
    output::write(&staging.join("run.json"), output::provenance()?)?;
    picture(&robot.name, &e, &staging.join("pose"))?;
    dir.commit()?;
    Ok(Excited {
        excitation: e,
        summary_json,
        trajectory: out.join("trajectory.csv"),
    })
}

/// `pose.svg`/`.png`: the pose coordinates' deviations from the centre over one
/// period, positions in mm and angles in degrees.
fn picture(name: &str, e: &Excitation, stem: &Path) -> Result<Vec<PathBuf>> {
    let samples = e.samples();
    let series = |k: usize, label: &str, unit: f64| -> (String, Vec<(f64, f64)>) {
        (
            label.to_owned(),
            samples
                .iter()
                .map(|(t, s)| (*t, (s[0][k] - e.fourier.center[k]) * unit))
                .collect(),
        )
    };
    let mm = 1e3;
    let deg = 180.0 / core::f64::consts::PI;
    let panels = [
        Panel {
            y_label: "position − centre (mm)".into(),
            series: vec![series(0, "X", mm), series(1, "Y", mm), series(2, "Z", mm)],
        },
        Panel {
            y_label: "angle − centre (°)".into(),
            series: vec![
                series(3, "roll α", deg),
                series(4, "pitch β", deg),
                series(5, "yaw γ", deg),
            ],
        },
    ];
    let title = format!(
        "{name}: excitation, {} harmonics of {} Hz, cond(W) {:.3e}",
        e.options.harmonics,
        decimal(e.options.frequency),
        e.condition
    );
    time_series(stem, &title, &panels)
}
