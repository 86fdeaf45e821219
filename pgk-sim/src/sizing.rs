//! Sizing metrics of a run (docs/model.md section 9): what each actuator must deliver
//! over a motion, the numbers an actuator is selected with. Peaks, the RMS force (the
//! continuous or thermal rating), speed, power and positive work, how long the force
//! exceeds the capacity, the smallest force index, the stroke margin; and for the run,
//! whether any actuator saturates, the all-actuator minimum index and how close the motion
//! came to a singularity.
//!
//! Integrals use the trapezoidal rule over the samples; the time over capacity takes `τ_i`
//! linear between samples and is exact for that interpolation.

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
    let actuators = actuators(samples, params);
    let all_actuator_min_afi = actuators
        .iter()
        .map(|a: &ActuatorSizing| a.min_afi)
        .fold(f64::INFINITY, f64::min);
    let min_inverse_condition =
        crate::conditioning::min_inverse_condition(samples.iter().map(|s| &s.twist_jacobian));
    RunSizing {
        actuators,
        saturated: actuators.iter().any(|a| a.time_over_capacity > 0.0),
        all_actuator_min_afi,
        min_inverse_condition,
    }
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

/// Every actuator's metrics in one pass over the samples (a run's samples are far larger
/// than the cache, so one pass per metric and actuator would read them sixty times).
/// Extremes are the first sample's that attains them; the integrals are trapezoidal
/// sums in time order, the time over capacity exact for `τ` and the capacity linear
/// between samples.
fn actuators(samples: &[Sample], params: &Params) -> [ActuatorSizing; LEGS] {
    // Sums start at −0.0, as `Iterator::sum` does.
    let mut peak_force = [f64::NEG_INFINITY; LEGS];
    let mut at_peak: [Option<&Sample>; LEGS] = [None; LEGS];
    let mut neg_min_afi = [f64::NEG_INFINITY; LEGS];
    let mut at_min_afi: [Option<&Sample>; LEGS] = [None; LEGS];
    let mut peak_speed = [f64::NEG_INFINITY; LEGS];
    let mut peak_power = [f64::NEG_INFINITY; LEGS];
    let mut square = [-0.0; LEGS];
    let mut work = [-0.0; LEGS];
    let mut over = [-0.0; LEGS];
    let mut stroke_margin = [f64::INFINITY; LEGS];
    let mut rod_min = [f64::INFINITY; LEGS];
    let mut rod_max = [f64::NEG_INFINITY; LEGS];
    let mut previous: Option<&Sample> = None;
    for s in samples {
        for i in 0..LEGS {
            let [q_min, q_max] = params.stroke[i];
            let (tau, qd) = (s.tau[i], s.qd[i]);
            if tau.abs() > peak_force[i] {
                (peak_force[i], at_peak[i]) = (tau.abs(), Some(s));
            }
            if -s.afi[i] > neg_min_afi[i] {
                (neg_min_afi[i], at_min_afi[i]) = (-s.afi[i], Some(s));
            }
            if qd.abs() > peak_speed[i] {
                peak_speed[i] = qd.abs();
            }
            if (tau * qd).abs() > peak_power[i] {
                peak_power[i] = (tau * qd).abs();
            }
            if let Some(p) = previous {
                let dt = s.state.t - p.state.t;
                let (pt, pq) = (p.tau[i], p.qd[i]);
                square[i] += 0.5 * (pt * pt + tau * tau) * dt;
                work[i] += 0.5 * ((pt * pq).max(0.0) + (tau * qd).max(0.0)) * dt;
                over[i] += dt * over_fraction(pt, tau, p.capacity[i], s.capacity[i]);
            }
            stroke_margin[i] = stroke_margin[i].min((s.q[i] - q_min).min(q_max - s.q[i]));
            rod_min[i] = rod_min[i].min(s.rod_force[i]);
            rod_max[i] = rod_max[i].max(s.rod_force[i]);
        }
        previous = Some(s);
    }
    let time = |s: Option<&Sample>| s.map_or(0.0, |s| s.state.t);
    let duration = match (samples.first(), samples.last()) {
        (Some(a), Some(b)) => b.state.t - a.state.t,
        _ => f64::NAN,
    };
    core::array::from_fn(|i| ActuatorSizing {
        leg: i + 1,
        peak_force: peak_force[i],
        peak_force_time: time(at_peak[i]),
        rms_force: (square[i] / duration).sqrt(),
        peak_speed: peak_speed[i],
        peak_power: peak_power[i],
        positive_work: work[i],
        // The capacity at the peak's sample (its speed, when it depends on speed).
        capacity: at_peak[i].map_or(params.max_force[i], |s| s.capacity[i]),
        time_over_capacity: over[i],
        min_afi: -neg_min_afi[i],
        min_afi_time: time(at_min_afi[i]),
        stroke_margin: stroke_margin[i],
        rod_force_min: rod_min[i],
        rod_force_max: rod_max[i],
    })
}
