//! An exciting trajectory for identification (docs/identification.md, "Excitation"): the
//! periodic Fourier motion of the platform pose about a centre pose whose coefficients
//! minimise `cond₂(W)` of the base regressor stacked over the sampled period
//! (docs/model.md section 15), keeping the strokes, the speed limit, the drive's
//! capacity, the joint angles and the clearances (sections 2, 9 and 11) at every sample.
//!
//! - [`fourier`]: the series, its exact rates, and the coefficients that start and end it
//!   at rest in the centre pose;
//! - [`limits`]: a sampled motion's `cond₂(W)` and its approach to every limit;
//! - [`optimise`]: BFGS on a penalised objective, with restarts;
//! - [`excite`]: the options checked, the starts, the best result.
//!
//! **Key design decision:** the motion is at rest in the centre pose at `t = 0` and at
//! `t = T` (pose, rate and acceleration), and periodic, so one period is a trajectory that
//! starts and ends at rest and can also be repeated; the conditions are linear in the
//! coefficients and built into the parameters ([`fourier::RestBasis`]), so the optimiser
//! never leaves them.

pub mod fourier;
pub mod limits;
pub mod optimise;

use std::sync::atomic::{AtomicUsize, Ordering};

use pgk_generated::Robot;
use pgk_params::{Convention, LEGS};

use crate::error::{Error, Result};
use crate::identify::base_parameters;
use crate::motion::{MAX_EXTENT, MAX_PERIOD, MAX_SAMPLES};
use crate::robot_file::RobotDescription;

pub use fourier::{Fourier, RestBasis};
pub use limits::{Approach, Assessment, Limits, condition};

/// What an excitation is asked for; [`ExciteOptions::default_for`] gives the defaults.
#[derive(Clone, Debug, PartialEq)]
pub struct ExciteOptions {
    /// Harmonics `L` per coordinate (`--harmonics`; default 5).
    pub harmonics: usize,
    /// Base frequency `f` (Hz; `--frequency`; default 0.2): the period is `1/f`.
    pub frequency: f64,
    /// The centre pose (m, rad, `rpy`; `--center`; default the robot's `joints.home`).
    pub center: [f64; 6],
    /// Intervals the period is sampled in (`--samples`; default 200): the trajectory
    /// has `samples + 1` rows, both ends at rest in the centre.
    pub samples: usize,
    /// Largest actuator speed (m/s; `--max-speed`), the same for every leg; `None`: the
    /// last speed of each leg's capacity curve, or no speed limit without one.
    pub max_speed: Option<f64>,
    /// Fraction of each limit's range kept free (`--margin`; default 0.05).
    pub margin: f64,
    /// BFGS iterations per start (`--iterations`; default 40).
    pub iterations: usize,
    /// Random starts (`--restarts`; default 3).
    pub restarts: usize,
    /// Seed of the starts (`--seed`; default 1).
    pub seed: u64,
}

impl ExciteOptions {
    /// The defaults for `robot`: the centre at its joints' home pose.
    pub fn default_for(robot: &RobotDescription) -> ExciteOptions {
        ExciteOptions {
            harmonics: 5,
            frequency: 0.2,
            center: robot.envelopes.home,
            samples: 200,
            max_speed: None,
            margin: 0.05,
            iterations: 40,
            restarts: 3,
            seed: 1,
        }
    }

    /// Checks every option, each refusal one line naming its flag.
    pub fn validate(&self) -> Result<()> {
        let bad = |m: String| Err(Error::Excite(m));
        let most = 50;
        if self.harmonics < RestBasis::MIN_HARMONICS || self.harmonics > most {
            return bad(format!(
                "--harmonics {}: must be {} to {most} (a motion that starts and ends at rest \
                 needs at least {} harmonics per coordinate)",
                self.harmonics,
                RestBasis::MIN_HARMONICS,
                RestBasis::MIN_HARMONICS
            ));
        }
        let f = self.frequency;
        if !(f.is_finite() && f > 0.0 && 1.0 / f <= MAX_PERIOD) {
            return bad(format!(
                "--frequency {f}: must be a finite frequency above 0 Hz, with a period 1/f of \
                 at most {MAX_PERIOD} s"
            ));
        }
        let fewest = (4 * self.harmonics).max(20);
        if self.samples < fewest || self.samples >= MAX_SAMPLES {
            return bad(format!(
                "--samples {}: must be {fewest} to {} (four per period of the highest \
                 harmonic, and at least 20)",
                self.samples,
                MAX_SAMPLES - 1
            ));
        }
        if let Some(k) = self.center.iter().position(|v| !v.is_finite()) {
            return bad(format!("--center: value {} is not finite", k + 1));
        }
        if let Some(k) = self.center[..3].iter().position(|v| v.abs() > MAX_EXTENT) {
            return bad(format!(
                "--center: value {} must be within ±{MAX_EXTENT} m, got {}",
                k + 1,
                self.center[k]
            ));
        }
        if let Some(v) = self.max_speed {
            if !(v.is_finite() && v > 0.0) {
                return bad(format!(
                    "--max-speed {v}: must be a finite speed above 0 m/s"
                ));
            }
        }
        if !(self.margin.is_finite() && (0.0..0.5).contains(&self.margin)) {
            return bad(format!(
                "--margin {}: must be at least 0 and below 0.5 (a fraction of each limit's range)",
                self.margin
            ));
        }
        if self.iterations > 10_000 {
            return bad(format!(
                "--iterations {}: must be at most 10000",
                self.iterations
            ));
        }
        if self.restarts == 0 || self.restarts > 100 {
            return bad(format!("--restarts {}: must be 1 to 100", self.restarts));
        }
        Ok(())
    }
}

/// One start of the optimisation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Start {
    /// `cond₂(W)` of the feasible start (Gram matrix).
    pub initial: f64,
    /// `cond₂(W)` after optimisation (Gram matrix), never above `initial`.
    pub optimised: f64,
    /// BFGS iterations taken.
    pub iterations: usize,
    /// The factor the optimum's amplitudes were scaled by to keep every limit (1: none).
    pub restored_scale: f64,
}

/// An optimised excitation.
#[derive(Clone, Debug)]
pub struct Excitation {
    /// The motion.
    pub fourier: Fourier,
    /// The options it was made with.
    pub options: ExciteOptions,
    /// The speed limit of each leg (m/s), `None` without one.
    pub max_speed: [Option<f64>; LEGS],
    /// `cond₂(W)` of the best start's feasible starting motion, from the singular values of
    /// `W` (as `pgk identify` reports it).
    pub initial_condition: f64,
    /// `cond₂(W)` of the result, from the singular values of `W`.
    pub condition: f64,
    /// Every start, in order.
    pub starts: Vec<Start>,
    /// The result's approach to every limit.
    pub assessment: Assessment,
    /// The result's geometry checks (docs/model.md section 11).
    pub geometry: crate::clearance::GeometryReport,
    /// Number of base parameters `n_b`.
    pub base_parameters: usize,
    /// The smallest pose-dependent clearance at the centre (m).
    pub center_clearance: f64,
    /// Objective evaluations, in all.
    pub evaluations: usize,
}

impl Excitation {
    /// The trajectory: `samples + 1` instants `(t, [x, ẋ, ẍ])` over one period.
    pub fn samples(&self) -> Vec<(f64, [[f64; 6]; 3])> {
        self.fourier.sampled(self.options.samples)
    }
}

/// The speed limits: `max_speed` for every leg, else the last speed of each leg's
/// capacity curve, else none.
fn speed_limits(robot: &RobotDescription, max_speed: Option<f64>) -> [Option<f64>; LEGS] {
    let curves = robot.capacities();
    core::array::from_fn(|i| {
        max_speed.or_else(|| {
            curves
                .as_curves()
                .and_then(|c| c.get(i))
                .and_then(|c| c.points().last().map(|p| p[0]))
        })
    })
}

/// The excitation of `robot` (its `rpy` model, its limits, its base parameters at its
/// joints' home pose, as `pgk identify` has them) for `opts`: the options checked, the
/// centre checked, [`ExciteOptions::restarts`] seeded starts made feasible and
/// optimised, the best kept. Refused, in one line each: a bad option (its flag named), a
/// centre out of reach or at a limit, limits that leave no motion at this frequency.
pub fn excite(robot: &RobotDescription, opts: &ExciteOptions) -> Result<Excitation> {
    opts.validate()?;
    let r = Robot::new(robot.design.params(), Convention::Rpy).map_err(|source| Error::Model {
        context: format!("robot `{}`", robot.name),
        source,
    })?;
    let base = base_parameters(&r, &robot.envelopes.home)?;
    let n_b = base.len();
    let max_speed = speed_limits(robot, opts.max_speed);
    let limits = Limits::new(
        &r,
        robot.capacities(),
        max_speed,
        &robot.envelopes,
        base,
        &opts.center,
        opts.margin,
    )?;
    let basis = RestBasis::new(opts.harmonics);
    let problem = optimise::Problem {
        limits: &limits,
        basis: &basis,
        center: opts.center,
        frequency: opts.frequency,
        samples: opts.samples,
        margin: opts.margin,
        evaluations: AtomicUsize::new(0),
    };
    let mut rng = fastrand::Rng::with_seed(opts.seed);
    let mut outcomes = Vec::with_capacity(opts.restarts);
    for _ in 0..opts.restarts {
        let drawn = problem.draw(&mut rng);
        let (alpha, kept) = problem.feasible(&drawn);
        let Some(a) = kept.filter(|_| alpha >= 1e-3) else {
            return Err(no_room(&problem, &drawn, alpha, opts));
        };
        let start: Vec<f64> = drawn.iter().map(|v| v * alpha).collect();
        outcomes.push(problem.optimise(start, a.condition, opts.iterations));
    }
    let best = outcomes
        .iter()
        .enumerate()
        .min_by(|(_, a), (_, b)| a.condition.total_cmp(&b.condition))
        .map(|(k, _)| k)
        .unwrap_or(0);
    let o = &outcomes[best];
    let fourier = problem.fourier(&o.best);
    let samples = fourier.sampled(opts.samples);
    let (assessment, geometry) = limits.assess(&samples).map_err(|r| {
        Error::Excite(format!(
            "the optimised motion at t = {} s: {}",
            r.t, r.reason
        ))
    })?;
    let start_samples = problem.fourier(&o.start).sampled(opts.samples);
    let initial = limits
        .assess(&start_samples)
        .map_err(|r| {
            Error::Excite(format!(
                "the starting motion at t = {} s: {}",
                r.t, r.reason
            ))
        })?
        .0;
    Ok(Excitation {
        initial_condition: condition(&initial.regressor),
        condition: condition(&assessment.regressor),
        fourier,
        options: opts.clone(),
        max_speed,
        starts: outcomes
            .iter()
            .map(|o| Start {
                initial: o.start_condition,
                optimised: o.condition,
                iterations: o.iterations,
                restored_scale: o.restored_scale,
            })
            .collect(),
        assessment,
        geometry,
        base_parameters: n_b,
        center_clearance: limits.center_clearance(),
        evaluations: problem.evaluations.load(Ordering::Relaxed),
    })
}

/// The refusal when a start must be scaled below `1e-3` of its size (`alpha`) to keep
/// the limits: the limit the smallest step beyond it breaks, in words.
fn no_room(p: &optimise::Problem, drawn: &[f64], alpha: f64, opts: &ExciteOptions) -> Error {
    let beyond: Vec<f64> = drawn.iter().map(|v| v * (2.0 * alpha).max(1e-6)).collect();
    let mut speed = false;
    let why = match p.assess(&beyond) {
        Some(a) => {
            let (slack, what) = a.tightest();
            speed = what.starts_with("the speed limit");
            if slack < 0.0 {
                format!("exceeds {what} by {:.1} % of its range", -100.0 * slack)
            } else {
                format!(
                    "leaves {what} {:.1} % of its range, less than --margin {}",
                    100.0 * slack,
                    opts.margin
                )
            }
        }
        None => "leaves the robot's reach or a stroke".into(),
    };
    Error::Excite(format!(
        "--frequency {} Hz with --harmonics {}: no motion larger than a thousandth of \
         0.05 m and 0.1 rad keeps the limits (one that small already {why}); lower \
         --frequency or --harmonics{}",
        opts.frequency,
        opts.harmonics,
        if speed { ", or raise --max-speed" } else { "" }
    ))
}
