//! Sizing metrics of a run (docs/model.md section 9): what each actuator must deliver
//! over a motion, the numbers an actuator is selected with. Peaks, the RMS force (the
//! continuous or thermal rating), speed, power and positive work, how long the force
//! exceeds the capacity, the smallest force index, the stroke margin; and for the run,
//! whether any actuator saturates, the all-actuator minimum index and how close the motion
//! came to a singularity.
//!
//! Integrals use the trapezoidal rule over the samples; the time over capacity takes `τ_i`
//! linear between samples and is exact for that interpolation.

use nalgebra::Vector6;
use pgk_params::{LEGS, Params};

use crate::sample::Sample;

/// One actuator's metrics over a run. SI units; times from the start of the motion.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ActuatorSizing {
    /// The leg, 1–6.
    pub leg: usize,
    /// `max_t |τ_i|` (N).
    pub peak_force: f64,
    /// When the peak force first occurs (s).
    pub peak_force_time: f64,
    /// `sqrt((1/T)·∫ τ_i² dt)` (N).
    pub rms_force: f64,
    /// `max_t |q̇_i|` (m/s).
    pub peak_speed: f64,
    /// `max_t |τ_i·q̇_i|` (W).
    pub peak_power: f64,
    /// `∫ max(τ_i·q̇_i, 0) dt` (J): the work the actuator delivers.
    pub positive_work: f64,
    /// The capacity the force index uses at the peak force's speed (N; `Q_max,i` without
    /// a speed-dependent capacity).
    pub capacity: f64,
    /// The measure of `{t : |τ_i(t)| > C_i(t)}` (s).
    pub time_over_capacity: f64,
    /// `min_t AFI_i` (%).
    pub min_afi: f64,
    /// When the minimum force index first occurs (s).
    pub min_afi_time: f64,
    /// `min_t min(q_i − q_min,i, q_max,i − q_i)` (m): how close the slider came to a
    /// stroke end.
    pub stroke_margin: f64,
    /// The rod's smallest axial force (N, tension positive).
    pub rod_force_min: f64,
    /// The rod's largest axial force (N, tension positive).
    pub rod_force_max: f64,
}

/// A run's sizing metrics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunSizing {
    /// Per actuator, legs 1–6 in order.
    pub actuators: [ActuatorSizing; LEGS],
    /// Whether any actuator's force exceeds its capacity for some time.
    pub saturated: bool,
    /// `min_t min_i AFI_i(t)` (%): the index that accounts for every actuator at once.
    pub all_actuator_min_afi: f64,
    /// `min_t 1/cond₂(J)`, `J` the rods' twist Jacobian: 1 for a perfectly conditioned
    /// pose, 0 at a parallel singularity.
    pub min_inverse_condition: f64,
}

impl RunSizing {
    /// The actuators that saturate, worst (longest over capacity) first.
    pub fn saturating(&self) -> Vec<&ActuatorSizing> {
        let mut over: Vec<&ActuatorSizing> = self
            .actuators
            .iter()
            .filter(|a| a.time_over_capacity > 0.0)
            .collect();
        over.sort_by(|a, b| b.time_over_capacity.total_cmp(&a.time_over_capacity));
        over
    }
}

/// The sizing metrics of a run's `samples` (in time order, at least two), simulated on a
/// robot with parameters `params` (its strokes and capacities).
pub fn of(samples: &[Sample], params: &Params) -> RunSizing {
    let mut a = Accumulator::new(params);
    for s in samples {
        a.push(&Point::of(s));
    }
    a.finish(crate::conditioning::min_inverse_condition(
        samples.iter().map(|s| &s.twist_jacobian),
    ))
}

/// The sizing metrics of a static pose grid's `samples` (at rest, at least one), on a
/// robot with parameters `params`. What is a time in a motion is NaN here (the peak's and
/// the minimum index's times, the time over capacity); the RMS force is
/// `sqrt(mean_k τ_i,k²)` over the poses; speeds, powers and work are zero; an actuator
/// saturates when `|τ_i| > C_i(0)` at some pose.
pub fn of_static(samples: &[Sample], params: &Params) -> RunSizing {
    let all = actuators(samples, params);
    let actuators: [ActuatorSizing; LEGS] = core::array::from_fn(|i| {
        let mut a = all[i];
        let n = samples.len() as f64;
        a.peak_force_time = f64::NAN;
        a.min_afi_time = f64::NAN;
        a.rms_force = (samples.iter().map(|s| s.tau[i] * s.tau[i]).sum::<f64>() / n).sqrt();
        a.peak_speed = 0.0;
        a.peak_power = 0.0;
        a.positive_work = 0.0;
        a.time_over_capacity = f64::NAN;
        a
    });
    let saturated = samples
        .iter()
        .any(|s| (0..LEGS).any(|i| s.tau[i].abs() > s.capacity[i]));
    RunSizing {
        actuators,
        saturated,
        all_actuator_min_afi: actuators
            .iter()
            .map(|a| a.min_afi)
            .fold(f64::INFINITY, f64::min),
        min_inverse_condition: crate::conditioning::min_inverse_condition(
            samples.iter().map(|s| &s.twist_jacobian),
        ),
    }
}

/// The fraction of the step from one sample to the next over which `|τ| > c`, for `τ`
/// from `a` to `b` and the capacity `c ≥ 0` from `ca` to `cb`, both linear in between:
/// the parts above `c` and below `−c`, which are disjoint.
fn over_fraction(a: f64, b: f64, ca: f64, cb: f64) -> f64 {
    positive_fraction(a - ca, b - cb) + positive_fraction(-a - ca, -b - cb)
}

/// The measure of `{s ∈ [0, 1] : g(s) > 0}` for `g` linear from `a` at 0 to `b` at 1.
fn positive_fraction(a: f64, b: f64) -> f64 {
    match (a > 0.0, b > 0.0) {
        (true, true) => 1.0,
        (false, false) => 0.0,
        (true, false) => a / (a - b),
        (false, true) => b / (b - a),
    }
}

/// One sample's values the metrics are computed from: what [`Accumulator::push`] takes.
/// Vectors over actuators, legs 1–6 at indices 0–5.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Point {
    /// Time (s).
    pub t: f64,
    /// Actuator positions `q` (m).
    pub q: Vector6<f64>,
    /// Actuator velocities `q̇` (m/s).
    pub qd: Vector6<f64>,
    /// Actuator forces `τ` (N), the drives' friction included.
    pub tau: Vector6<f64>,
    /// The rods' axial forces (N, tension positive).
    pub rod_force: Vector6<f64>,
    /// The capacity each force is measured against (N).
    pub capacity: Vector6<f64>,
    /// Actuator force index against that capacity (%).
    pub afi: Vector6<f64>,
}

impl Point {
    /// The values of `s`.
    pub fn of(s: &Sample) -> Point {
        Point {
            t: s.state.t,
            q: s.q,
            qd: s.qd,
            tau: s.tau,
            rod_force: s.rod_force,
            capacity: s.capacity,
            afi: s.afi,
        }
    }
}

/// Every actuator's metrics accumulated sample by sample in time order, so that a run's
/// samples need not be kept (a study's runs: [`crate::simulate::sizing_on`]) and the
/// metrics are those of a pass over them ([`of`]), to the bit. Extremes are the first
/// sample's that attains them; the integrals are trapezoidal sums in time order, the
/// time over capacity exact for `τ` and the capacity linear between samples.
#[derive(Clone, Debug)]
pub struct Accumulator {
    /// Each stroke `[q_min, q_max]` (m).
    stroke: [[f64; 2]; LEGS],
    /// Each `Q_max,i` (N): the capacity reported when no sample attains a peak (NaN forces).
    max_force: [f64; LEGS],
    peak_force: [f64; LEGS],
    /// Time and capacity of each peak force's first sample.
    at_peak: [Option<(f64, f64)>; LEGS],
    neg_min_afi: [f64; LEGS],
    /// Time of each smallest force index's first sample.
    at_min_afi: [Option<f64>; LEGS],
    peak_speed: [f64; LEGS],
    peak_power: [f64; LEGS],
    square: [f64; LEGS],
    work: [f64; LEGS],
    over: [f64; LEGS],
    stroke_margin: [f64; LEGS],
    rod_min: [f64; LEGS],
    rod_max: [f64; LEGS],
    first: Option<f64>,
    /// What the integrals need of the last sample: its time, `τ`, `q̇` and capacity.
    previous: Option<(f64, [[f64; LEGS]; 3])>,
}

impl Accumulator {
    /// No samples yet, on a robot with parameters `params` (its strokes and capacities).
    pub fn new(params: &Params) -> Accumulator {
        Accumulator {
            stroke: params.stroke,
            max_force: params.max_force,
            peak_force: [f64::NEG_INFINITY; LEGS],
            at_peak: [None; LEGS],
            neg_min_afi: [f64::NEG_INFINITY; LEGS],
            at_min_afi: [None; LEGS],
            peak_speed: [f64::NEG_INFINITY; LEGS],
            peak_power: [f64::NEG_INFINITY; LEGS],
            // Sums start at −0.0, as `Iterator::sum` does.
            square: [-0.0; LEGS],
            work: [-0.0; LEGS],
            over: [-0.0; LEGS],
            stroke_margin: [f64::INFINITY; LEGS],
            rod_min: [f64::INFINITY; LEGS],
            rod_max: [f64::NEG_INFINITY; LEGS],
            first: None,
            previous: None,
        }
    }

    /// Adds the next sample in time order.
    #[inline(always)]
    pub fn push(&mut self, s: &Point) {
        for i in 0..LEGS {
            let [q_min, q_max] = self.stroke[i];
            let (tau, qd) = (s.tau[i], s.qd[i]);
            if tau.abs() > self.peak_force[i] {
                (self.peak_force[i], self.at_peak[i]) = (tau.abs(), Some((s.t, s.capacity[i])));
            }
            if -s.afi[i] > self.neg_min_afi[i] {
                (self.neg_min_afi[i], self.at_min_afi[i]) = (-s.afi[i], Some(s.t));
            }
            if qd.abs() > self.peak_speed[i] {
                self.peak_speed[i] = qd.abs();
            }
            if (tau * qd).abs() > self.peak_power[i] {
                self.peak_power[i] = (tau * qd).abs();
            }
            if let Some((t, [p_tau, p_qd, p_capacity])) = &self.previous {
                let dt = s.t - t;
                let (pt, pq) = (p_tau[i], p_qd[i]);
                self.square[i] += 0.5 * (pt * pt + tau * tau) * dt;
                self.work[i] += 0.5 * ((pt * pq).max(0.0) + (tau * qd).max(0.0)) * dt;
                self.over[i] += dt * over_fraction(pt, tau, p_capacity[i], s.capacity[i]);
            }
            self.stroke_margin[i] = self.stroke_margin[i].min((s.q[i] - q_min).min(q_max - s.q[i]));
            self.rod_min[i] = self.rod_min[i].min(s.rod_force[i]);
            self.rod_max[i] = self.rod_max[i].max(s.rod_force[i]);
        }
        self.first = self.first.or(Some(s.t));
        self.previous = Some((s.t, [s.tau.into(), s.qd.into(), s.capacity.into()]));
    }

    /// Every actuator's metrics over the samples pushed.
    pub fn actuators(&self) -> [ActuatorSizing; LEGS] {
        let duration = match (self.first, &self.previous) {
            (Some(a), Some((b, _))) => b - a,
            _ => f64::NAN,
        };
        core::array::from_fn(|i| ActuatorSizing {
            leg: i + 1,
            peak_force: self.peak_force[i],
            peak_force_time: self.at_peak[i].map_or(0.0, |(t, _)| t),
            rms_force: (self.square[i] / duration).sqrt(),
            peak_speed: self.peak_speed[i],
            peak_power: self.peak_power[i],
            positive_work: self.work[i],
            // The capacity at the peak's sample (its speed, when it depends on speed).
            capacity: self.at_peak[i].map_or(self.max_force[i], |(_, c)| c),
            time_over_capacity: self.over[i],
            min_afi: -self.neg_min_afi[i],
            min_afi_time: self.at_min_afi[i].unwrap_or(0.0),
            stroke_margin: self.stroke_margin[i],
            rod_force_min: self.rod_min[i],
            rod_force_max: self.rod_max[i],
        })
    }

    /// The run's metrics: [`Accumulator::actuators`], and `min_inverse_condition`
    /// given (it needs every sample's Jacobian, which the accumulator does not keep).
    pub fn finish(&self, min_inverse_condition: f64) -> RunSizing {
        let actuators = self.actuators();
        RunSizing {
            actuators,
            saturated: actuators.iter().any(|a| a.time_over_capacity > 0.0),
            all_actuator_min_afi: actuators
                .iter()
                .map(|a| a.min_afi)
                .fold(f64::INFINITY, f64::min),
            min_inverse_condition,
        }
    }
}

/// Every actuator's metrics in one pass over the samples ([`Accumulator`]; a run's
/// samples are far larger than the cache, so one pass per metric and actuator would read
/// them sixty times).
fn actuators(samples: &[Sample], params: &Params) -> [ActuatorSizing; LEGS] {
    let mut a = Accumulator::new(params);
    for s in samples {
        a.push(&Point::of(s));
    }
    a.actuators()
}
