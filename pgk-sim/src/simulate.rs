//! Inverse dynamics along a motion or a trajectory ([`Source`]): at every sample the actuator positions, velocities,
//! accelerations and forces and the actuator force index, with the model's reachability,
//! stroke and singularity checks, by one of two [`Evaluator`]s that give the same bits
//! (one checked call per sample, or the batched checked API over chunks of [`CHUNK`]).
//! Samples of one run, and the runs of a sweep, are computed in parallel (rayon); the
//! first failing sample in time order is reported.

use pgk_generated::{DynamicState, Evaluation, Params, Robot};
use rayon::prelude::*;

use crate::clearance::{Envelopes, GeometryReport, GeometryTracker};
pub use crate::conditioning::inverse_condition;
use crate::drive::{Capacities, force_index};
use crate::error::{Error, Result};
use crate::motion::State;
use crate::robot_file::RobotDescription;
pub use crate::sample::Sample;
use crate::sizing::{self, LegPoints, Metrics, RunSizing};
use crate::source::Source;
use crate::stiffness::{Stiffness, StiffnessReport, StiffnessTracker};

/// A simulated motion or trajectory.
#[derive(Clone, Debug, PartialEq)]
pub struct Run {
    /// The run's label (e.g. `Z_p = 0.3 m`).
    pub label: String,
    /// What was sampled: the test motion or the trajectory.
    pub motion: Source,
    /// Every sample, in time order.
    pub samples: Vec<Sample>,
    /// The sizing metrics of the samples, on the robot simulated.
    pub sizing: RunSizing,
    /// The parameters of the robot simulated.
    pub params: Params,
    /// Its clearances and joint angles over the samples (docs/model.md section 11):
    /// [`run_job`]'s runs have them; `None` from [`simulate_on`], which has no envelopes.
    pub geometry: Option<GeometryReport>,
    /// Its stiffness over the samples (docs/model.md section 12): [`run_job`]'s runs have
    /// it (and each sample its deflection and stiffness); `None` from [`simulate_on`].
    pub stiffness: Option<StiffnessReport>,
}

/// Where an extreme value occurs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Extreme {
    /// The value.
    pub value: f64,
    /// 0-based sample index.
    pub sample: usize,
    /// Time (s).
    pub t: f64,
    /// Actuator, 1–6.
    pub actuator: usize,
}

impl Run {
    /// `max |τ_i(t)|` over time and actuators (N).
    pub fn max_abs_force(&self) -> Extreme {
        self.extreme(|s, i| s.tau[i].abs(), |a, b| a > b)
    }

    /// `min AFI_i(t)` over time and actuators (%).
    pub fn min_afi(&self) -> Extreme {
        self.extreme(|s, i| s.afi[i], |a, b| a < b)
    }

    fn extreme(
        &self,
        f: impl Fn(&Sample, usize) -> f64,
        better: impl Fn(f64, f64) -> bool,
    ) -> Extreme {
        let mut best = Extreme {
            value: f64::NAN,
            sample: 0,
            t: 0.0,
            actuator: 1,
        };
        for s in &self.samples {
            for i in 0..6 {
                let v = f(s, i);
                if best.value.is_nan() || better(v, best.value) {
                    best = Extreme {
                        value: v,
                        sample: s.index,
                        t: s.state.t,
                        actuator: i + 1,
                    };
                }
            }
        }
        best
    }
}

/// The inverse dynamics of one state: the actuators' motion and rigid-body forces from
/// one checked call (`Robot::evaluation`; the reflected rotor masses included), plus the
/// drives' friction, and the force index against the capacity at the actuator's speed.
pub fn evaluate(
    robot: &Robot,
    capacities: &Capacities,
    index: usize,
    state: &State,
) -> Result<Sample, pgk_generated::Error> {
    let e = robot.evaluation(&dynamic(state))?;
    Ok(sample_of(robot, capacities, index, state, &e))
}

/// The robot's view of a motion's state.
fn dynamic(s: &State) -> DynamicState {
    DynamicState {
        x: s.x,
        xd: s.xd,
        xdd: s.xdd,
        wrench: s.wrench,
    }
}

/// The sample of `state` from the checked API's evaluation of it ([`evaluate`]).
fn sample_of(
    robot: &Robot,
    capacities: &Capacities,
    index: usize,
    state: &State,
    e: &Evaluation,
) -> Sample {
    let mut s = Sample::failed(index, *state);
    fill(&Points::new(robot, capacities), e, &mut s);
    s
}

/// Sets every result of sample `s` (all but its index and state) from the checked API's
/// evaluation of its state ([`Points`]). In place, so a batched chunk writes each sample
/// once.
fn fill(points: &Points, e: &Evaluation, s: &mut Sample) {
    let p = points.legs(s.state.t, e);
    s.tau = p.tau.into();
    s.capacity = p.capacity.into();
    s.afi = p.afi.into();
    s.q = e.q;
    s.qd = e.qd;
    s.qdd = e.qdd;
    s.rod_force = e.forces.rod;
    s.twist_jacobian = e.forces.twist_jacobian;
    s.rotation = e.rotation;
    s.joints = e.joints;
}

/// What turns the checked API's evaluations into sizing values, decided once for a
/// run: the capacities when they do not depend on speed.
struct Points<'a> {
    robot: &'a Robot,
    capacities: &'a Capacities,
    /// The capacities `Q_max,i`, when they do not depend on speed.
    constant: Option<[f64; 6]>,
}

impl<'a> Points<'a> {
    fn new(robot: &'a Robot, capacities: &'a Capacities) -> Points<'a> {
        let p = robot.params();
        Points {
            robot,
            capacities,
            constant: capacities
                .as_curves()
                .is_none()
                .then(|| core::array::from_fn(|i| capacities.at(p, i, 0.0))),
        }
    }

    /// Every leg's values at the sample at time `t` evaluated as `e`: the rigid-body
    /// force plus the drive's friction, the capacity at the actuator's speed and the
    /// force index against it.
    #[inline(always)]
    fn legs(&self, t: f64, e: &Evaluation) -> LegPoints {
        let p = self.robot.params();
        let qd: [f64; 6] = e.qd.into();
        // The one sum of `Robot::actuator_forces` (legs without friction left exactly as
        // computed), so a sample's force is the checked API's to the bit.
        let tau = self.robot.with_friction(&e.forces.actuator.into(), &qd);
        let capacity: [f64; 6] = match self.constant {
            Some(c) => c,
            None => core::array::from_fn(|i| self.capacities.at(p, i, qd[i])),
        };
        LegPoints {
            t,
            q: e.q.into(),
            qd,
            tau,
            rod_force: e.forces.rod.into(),
            capacity,
            afi: core::array::from_fn(|i| force_index(tau[i], capacity[i])),
        }
    }
}

/// How a run's samples are evaluated. Both give the same samples to the bit
/// (`Robot::evaluation_batch` equals `Robot::evaluation` state by state; tested), so the
/// choice is one of speed only.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Evaluator {
    /// Chunks of [`CHUNK`] samples, each by one call of the batched checked API
    /// (`Robot::evaluation_batch`: groups of `pgk_generated::LANES` states in SIMD lanes).
    Batched,
    /// One checked call per sample (`Robot::evaluation`), over the same chunks.
    PerCall,
}

impl Default for Evaluator {
    /// The faster on this CPU, as measured end to end (`cargo bench --bench
    /// study_throughput`, BENCHMARKS.md "A study's throughput"): batched where the batched
    /// kernels run their AVX2 copy (`pgk_generated::lane_code`), per call otherwise
    /// (without AVX2 the batched calls compute lane by lane and are slower).
    fn default() -> Evaluator {
        match pgk_generated::lane_code() {
            pgk_generated::LaneCode::Avx2Fma => Evaluator::Batched,
            _ => Evaluator::PerCall,
        }
    }
}

/// Samples per batched call: a multiple of `pgk_generated::LANES` (and of the batched
/// API's blocks of groups), small enough that a run's chunks spread over rayon's threads.
/// Measured end to end (per-call / batched time, `study_throughput`): 0.97–0.99 at 32,
/// 1.04–1.06 at 128, 1.04–1.05 at 256.
pub const CHUNK: usize = 128;

/// The first failure of a chunk: sample index, time, error.
type Failure = (usize, f64, pgk_generated::Error);

/// The checked API's evaluation of each of `states` into `results` by `evaluator` (one
/// batched call, or one checked call per state).
///
/// # Panics
/// If `states` and `results` differ in length.
fn evaluate_states(
    robot: &Robot,
    states: &[DynamicState],
    results: &mut [std::result::Result<Evaluation, pgk_generated::Error>],
    evaluator: Evaluator,
) {
    match evaluator {
        Evaluator::Batched => robot.evaluation_batch(states, results),
        Evaluator::PerCall => {
            for (s, r) in states.iter().zip(results) {
                *r = robot.evaluation(s);
            }
        }
    }
}

/// Evaluates the samples `first …` of `motion`, as many as `out` holds, into `out` by
/// `evaluator` ([`evaluate_states`]; the chunk's states and results, about 90 kB, on the
/// heap); a failed sample gets a NaN placeholder. Returns the first failure.
fn chunk_into(
    robot: &Robot,
    capacities: &Capacities,
    motion: &Source,
    first: usize,
    out: &mut [Sample],
    evaluator: Evaluator,
) -> Option<Failure> {
    // The states go straight into their samples' places (each sample is written once).
    for (k, o) in out.iter_mut().enumerate() {
        o.index = first + k;
        o.state = motion.at_sample(first + k);
    }
    let points = Points::new(robot, capacities);
    let mut failure = None;
    let mut record =
        |o: &mut Sample, r: &std::result::Result<Evaluation, pgk_generated::Error>| match r {
            Ok(e) => fill(&points, e, o),
            Err(e) => {
                failure = failure.or(Some((o.index, o.state.t, *e)));
                *o = Sample::failed(o.index, o.state);
            }
        };
    let states: Vec<DynamicState> = out.iter().map(|o| dynamic(&o.state)).collect();
    let mut results = vec![Err(pgk_generated::Error::NonFiniteResult); states.len()];
    evaluate_states(robot, &states, &mut results, evaluator);
    for (o, r) in out.iter_mut().zip(&results) {
        record(o, r);
    }
    failure
}

/// Simulates `motion` on `robot` (whose convention must be `rpy`, the test motions' and
/// the trajectories') with the constant capacities `Q_max,i`: every sample, or the first
/// failing sample in time order.
pub fn simulate(robot: &Robot, motion: &Source, label: &str) -> Result<Run> {
    simulate_with(robot, &Capacities::constant(), motion, label)
}

/// [`simulate`] with the force index against `capacities`.
pub fn simulate_with(
    robot: &Robot,
    capacities: &Capacities,
    motion: &Source,
    label: &str,
) -> Result<Run> {
    simulate_on(robot, capacities, motion, label, Evaluator::default())
}

/// [`simulate_with`] by the given [`Evaluator`].
pub fn simulate_on(
    robot: &Robot,
    capacities: &Capacities,
    motion: &Source,
    label: &str,
    evaluator: Evaluator,
) -> Result<Run> {
    motion.validate()?;
    // One vector of samples, each computed from its time (no vector of states, no second
    // vector of results; a batched chunk has its own states while it runs): the memory of
    // a run is its samples'. A failed sample leaves a NaN placeholder; each chunk reports
    // its first failure, and the first in time order is reported.
    let n = motion.len();
    let last = n - 1;
    let mut samples = vec![Sample::failed(0, motion.at_sample(0)); n];
    let failures: Vec<Option<Failure>> = samples
        .par_chunks_mut(CHUNK)
        .enumerate()
        .map(|(c, out)| chunk_into(robot, capacities, motion, c * CHUNK, out, evaluator))
        .collect();
    let failure = failures.into_iter().flatten().next();
    if let Some((index, t, source)) = failure {
        return Err(Error::Sample {
            label: label.to_owned(),
            index,
            last,
            t,
            source,
        });
    }
    let sizing = sizing::of(&samples, robot.params());
    Ok(Run {
        label: label.to_owned(),
        motion: motion.clone(),
        samples,
        sizing,
        params: *robot.params(),
        geometry: None,
        stiffness: None,
    })
}

/// The clearances and joint angles of `samples` (in time order) of a run on `robot` with
/// the envelopes `env` (docs/model.md section 11), and its stiffness with the moduli and
/// actuators of `stiffness` and the tolerance `limit` (m; section 12): each sample's
/// deflection under its wrench and smallest translational stiffness set. One pass, each
/// sample's legs computed once for both. An error when the joints' home pose is not
/// reached by `robot` inside its strokes.
pub fn checks_of(
    robot: &Robot,
    env: &Envelopes,
    stiffness: &Stiffness,
    limit: Option<f64>,
    samples: &mut [Sample],
) -> Result<(GeometryReport, StiffnessReport)> {
    let params = robot.params();
    let mut geometry = GeometryTracker::new(robot, env)?;
    let mut k = StiffnessTracker::new(params, &env.rod_diameter, stiffness, limit);
    for s in samples.iter_mut() {
        let x: [f64; 6] = s.state.x.into();
        let g = crate::clearance::PoseGeometry::from_joints(
            params,
            &s.q.into(),
            &x,
            &s.rotation,
            &s.joints,
        );
        geometry.add_geometry(s.state.t, &g);
        let p = nalgebra::Vector3::new(x[0], x[1], x[2]);
        let t = s.state.t.is_finite().then_some(s.state.t);
        let at = k.add(t, &g, &p, &s.state.wrench);
        s.deflection = at.deflection;
        s.stiffness = at.stiffness;
    }
    // A run has at least one sample.
    geometry
        .report()
        .zip(k.report())
        .ok_or_else(|| Error::Geometry("a run without samples has no geometry".into()))
}

/// `job` simulated ([`simulate_with`]) with its clearances and joint angles
/// ([`Run::geometry`]) and its stiffness ([`Run::stiffness`]). A run that exceeds the
/// job's tolerance on the deflection is still a run (its report says so,
/// [`StiffnessReport::exceeds_limit`]): the caller decides, as `pgk simulate` writes it
/// before it fails and a study's sizing ([`Task::sizing_on`](crate::study::Task::sizing_on))
/// makes the design infeasible.
pub fn run_job(job: &Job) -> Result<Run> {
    let mut run = simulate_with(&job.robot, &job.capacities, &job.motion, &job.label)?;
    let (g, k) = checks_of(
        &job.robot,
        &job.envelopes,
        &job.stiffness,
        job.max_deflection,
        &mut run.samples,
    )
    .map_err(|e| Error::Geometry(format!("{}: {e}", job.label)))?;
    run.sizing = run.sizing.with_geometry(&g).with_stiffness(&k);
    run.geometry = Some(g);
    run.stiffness = Some(k);
    Ok(run)
}

/// The sizing metrics of `motion` on `robot` by `evaluator`, without its samples: what
/// `simulate_on(…)` gives as its run's `sizing`, to the bit, or the same first failure.
/// The states are evaluated into the thread's buffers [`CHUNK`] at a time (one batched
/// call per chunk, or one checked call per state), each chunk's metrics taken at once,
/// while it is in cache ([`Metrics`]), and the conditioning computed from the Jacobians
/// where they lie: no [`Sample`] (1,040 bytes) is written. What a study computes for each design and task; it
/// runs on the calling thread (a study is parallel over its designs).
pub fn sizing_on(
    robot: &Robot,
    capacities: &Capacities,
    motion: &Source,
    label: &str,
    evaluator: Evaluator,
) -> Result<RunSizing> {
    motion.validate()?;
    sizing_in(robot, capacities, motion, label, evaluator, None)
}

/// What a job's sizing checks beyond the forces: the geometry with its envelopes
/// (docs/model.md section 11) and the stiffness with the tolerance on the deflection
/// (section 12).
struct Checks<'a> {
    envelopes: &'a Envelopes,
    stiffness: &'a Stiffness,
    max_deflection: Option<f64>,
}

/// [`sizing_on`] of a job made by `paper::job`, whose motion it validated
/// (`MotionConfig::motion`), so it is not validated again here: the validation samples
/// 101 states of the motion, a quarter of a 401-sample run's (measured 2.8 µs a run, about
/// 2 % of a study's time).
///
/// The geometry of docs/model.md section 11 is checked too, with the job's envelopes: a
/// run whose parts collide or whose joints leave their limit is an
/// [`Error::Geometry`] with the reason (`interference: rods 2 and 3, clearance -0.004 m
/// at t = 0.41 s`), as a study's infeasible design.
pub fn sizing_of_job(job: &Job, evaluator: Evaluator) -> Result<RunSizing> {
    sizing_in(
        &job.robot,
        &job.capacities,
        &job.motion,
        &job.label,
        evaluator,
        Some(Checks {
            envelopes: &job.envelopes,
            stiffness: &job.stiffness,
            max_deflection: job.max_deflection,
        }),
    )
}

/// A thread's buffers for [`sizing_on`], reused from run to run (they keep the size of the
/// longest run the thread has evaluated): freed after every run, their pages went back to
/// the system and were faulted in again by the next (ten times the page faults of
/// `simulate_on`, and a study 10 % slower on two threads).
struct Scratch {
    states: Vec<DynamicState>,
    times: Vec<f64>,
    results: Vec<std::result::Result<Evaluation, pgk_generated::Error>>,
}

impl Scratch {
    const fn new() -> Scratch {
        Scratch {
            states: Vec::new(),
            times: Vec::new(),
            results: Vec::new(),
        }
    }
}

thread_local! {
    static SCRATCH: std::cell::RefCell<Scratch> = const { std::cell::RefCell::new(Scratch::new()) };
}

/// `f` on the thread's buffers, or on buffers of its own when they are in use (a run
/// started on this thread inside another, as rayon's work stealing could do): never a
/// second borrow.
fn with_scratch<T>(f: impl FnOnce(&mut Scratch) -> T) -> T {
    SCRATCH.with(|cell| match cell.try_borrow_mut() {
        Ok(mut scratch) => f(&mut scratch),
        Err(_) => f(&mut Scratch::new()),
    })
}

/// [`sizing_on`] of a valid motion, in the thread's buffers.
fn sizing_in(
    robot: &Robot,
    capacities: &Capacities,
    motion: &Source,
    label: &str,
    evaluator: Evaluator,
    checks: Option<Checks>,
) -> Result<RunSizing> {
    let mut tracker = checks
        .as_ref()
        .map(|c| GeometryTracker::new(robot, c.envelopes))
        .transpose()?;
    let mut stiffness = checks.as_ref().map(|c| {
        StiffnessTracker::new(
            robot.params(),
            &c.envelopes.rod_diameter,
            c.stiffness,
            c.max_deflection,
        )
    });
    with_scratch(|scratch| {
        let Scratch {
            states,
            times,
            results,
        } = scratch;
        let last = motion.len() - 1;
        states.clear();
        times.clear();
        for k in 0..=last {
            let s = motion.at_sample(k);
            times.push(s.t);
            states.push(dynamic(&s));
        }
        results.resize(states.len(), Err(pgk_generated::Error::NonFiniteResult));
        // Chunk by chunk, each chunk's metrics taken while its evaluations are in cache
        // (taken from a whole run's buffer, 215 kB, they cost twice as much).
        let points = Points::new(robot, capacities);
        let mut metrics = Metrics::new(robot.params());
        for (c, (states, results)) in states
            .chunks(CHUNK)
            .zip(results.chunks_mut(CHUNK))
            .enumerate()
        {
            evaluate_states(robot, states, results, evaluator);
            let first = c * CHUNK;
            if let Some((k, e)) = results
                .iter()
                .enumerate()
                .find_map(|(k, r)| Some((k, r.as_ref().err()?)))
            {
                let index = first + k;
                return Err(Error::Sample {
                    label: label.to_owned(),
                    index,
                    last,
                    t: times[index],
                    source: *e,
                });
            }
            let times = &times[first..];
            if let (Some(tracker), Some(stiffness)) = (tracker.as_mut(), stiffness.as_mut()) {
                let params = robot.params();
                for (k, r) in results.iter().enumerate() {
                    if let Ok(e) = r {
                        let x: [f64; 6] = states[k].x.into();
                        let g = crate::clearance::PoseGeometry::of_evaluation(params, &x, e);
                        tracker.add_geometry(times[k], &g);
                        let p = nalgebra::Vector3::new(x[0], x[1], x[2]);
                        stiffness.add(Some(times[k]), &g, &p, &states[k].wrench);
                    }
                }
            }
            metrics.extend(
                results.len(),
                #[inline(always)]
                |k| match &results[k] {
                    Ok(e) => points.legs(times[k], e),
                    // Not reached: every result of the chunk is an evaluation.
                    Err(_) => LegPoints::NAN,
                },
            );
        }
        let geometry = tracker.as_ref().and_then(GeometryTracker::report);
        if let Some(reason) = geometry.and_then(|g| g.reason()) {
            return Err(Error::Geometry(reason));
        }
        let stiffness = stiffness.as_ref().and_then(StiffnessTracker::report);
        if let Some(reason) = stiffness.and_then(|k| k.reason()) {
            return Err(Error::Deflection(reason));
        }
        let actuators = metrics.finish();
        let jacobians = results.iter().flatten().map(|e| &e.forces.twist_jacobian);
        let sizing = RunSizing::of_actuators(
            actuators,
            crate::conditioning::min_inverse_condition(jacobians),
        );
        let sizing = match geometry {
            Some(g) => sizing.with_geometry(&g),
            None => sizing,
        };
        Ok(match stiffness {
            Some(k) => sizing.with_stiffness(&k),
            None => sizing,
        })
    })
}

/// One run of a sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct Job {
    /// Its label.
    pub label: String,
    /// The robot.
    pub robot: Robot,
    /// Its actuators' capacities.
    pub capacities: Capacities,
    /// What it samples: a test motion or a trajectory.
    pub motion: Source,
    /// The parts' sizes and the joints (docs/model.md section 11).
    pub envelopes: Envelopes,
    /// What the legs' stiffness is made of (docs/model.md section 12).
    pub stiffness: Stiffness,
    /// The tolerance on the deflection of P (m), the task's `max_deflection_m`, if any:
    /// a run that exceeds it fails ([`Error::Deflection`]).
    pub max_deflection: Option<f64>,
}

impl Job {
    /// The job of `motion` on `robot` with the design `design` (the robot's own, or one
    /// with another guide tilt, [`crate::paper::with_tilt`]), `rpy` convention: its
    /// capacities and envelopes are `robot`'s.
    pub fn new(
        robot: &RobotDescription,
        design: &pgk_params::Design,
        label: &str,
        motion: Source,
    ) -> Result<Job> {
        let model = Robot::new(design.params(), pgk_generated::Convention::Rpy)
            .map_err(|e| Error::model(format!("{label}: the robot"), e))?;
        Ok(Job {
            label: label.to_owned(),
            robot: model,
            capacities: robot.capacities(),
            motion,
            envelopes: robot.envelopes,
            stiffness: robot.stiffness,
            max_deflection: None,
        })
    }
}

/// Runs every job in parallel ([`run_job`]); results in the jobs' order.
pub fn sweep(jobs: &[Job]) -> Vec<Result<Run>> {
    jobs.par_iter().map(run_job).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A run started while the thread's buffers are in use (as a run nested by rayon's work
    /// stealing would be) takes buffers of its own and gives the same metrics.
    #[test]
    fn nested_runs_take_buffers_of_their_own() {
        let job = Job {
            label: "run".into(),
            robot: Robot::new(Params::default(), pgk_generated::Convention::Rpy).expect("valid"),
            capacities: Capacities::constant(),
            motion: crate::motion::MotionConfig::default()
                .motion()
                .expect("valid")
                .into(),
            envelopes: Envelopes::default(),
            stiffness: Stiffness::default(),
            max_deflection: None,
        };
        let alone = sizing_of_job(&job, Evaluator::default()).expect("runs");
        // Inside `with_scratch` the thread's buffers are borrowed: a second borrow of them
        // would panic.
        let nested =
            with_scratch(|_in_use| sizing_of_job(&job, Evaluator::default()).expect("runs"));
        assert_eq!(format!("{alone:?}"), format!("{nested:?}"));
        assert!(SCRATCH.with(|c| c.try_borrow_mut().is_ok()));
    }
}
