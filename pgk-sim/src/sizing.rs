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
    RunSizing::of_actuators(
        actuators(samples, params),
        crate::conditioning::min_inverse_condition(samples.iter().map(|s| &s.twist_jacobian)),
    )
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

/// One actuator's values at one sample, what its metrics are computed from
/// ([`actuator`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LegPoint {
    /// Time (s).
    pub t: f64,
    /// Actuator position `q_i` (m).
    pub q: f64,
    /// Actuator velocity `q̇_i` (m/s).
    pub qd: f64,
    /// Actuator force `τ_i` (N), the drive's friction included.
    pub tau: f64,
    /// The rod's axial force (N, tension positive).
    pub rod_force: f64,
    /// The capacity the force is measured against (N).
    pub capacity: f64,
    /// Actuator force index against that capacity (%).
    pub afi: f64,
}

impl LegPoint {
    /// Leg `i`'s (0-based) values at sample `s`.
    #[inline(always)]
    pub fn of(s: &Sample, i: usize) -> LegPoint {
        LegPoint {
            t: s.state.t,
            q: s.q[i],
            qd: s.qd[i],
            tau: s.tau[i],
            rod_force: s.rod_force[i],
            capacity: s.capacity[i],
            afi: s.afi[i],
        }
    }
}

/// Actuator `leg`'s (0-based) metrics over the `n` samples of a run whose values `at(k)`
/// gives, in time order: one pass over the samples per actuator, its running values in
/// locals (a pass over all six at once kept them in arrays, about 90 values stored per
/// sample; this form is a little faster, 1.41 against 1.40 to 1.38 in `study_throughput`,
/// and reads of each sample only what it uses). Extremes are the first sample's that
/// attains them; the
/// integrals are trapezoidal sums in time order, the time over capacity exact for `τ`
/// and the capacity linear between samples. Times and the capacity at the peak are those
/// of the first sample (0 and `Q_max,i` when no sample attains one: NaN forces).
#[inline(always)]
pub fn actuator(
    leg: usize,
    params: &Params,
    n: usize,
    at: impl Fn(usize) -> LegPoint,
) -> ActuatorSizing {
    let [q_min, q_max] = params.stroke[leg];
    let (mut peak_force, mut peak_force_time, mut capacity) =
        (f64::NEG_INFINITY, 0.0, params.max_force[leg]);
    let (mut neg_min_afi, mut min_afi_time) = (f64::NEG_INFINITY, 0.0);
    let (mut peak_speed, mut peak_power) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    // Sums start at −0.0, as `Iterator::sum` does.
    let (mut square, mut work, mut over) = (-0.0, -0.0, -0.0);
    let mut stroke_margin = f64::INFINITY;
    let (mut rod_min, mut rod_max) = (f64::INFINITY, f64::NEG_INFINITY);
    let (mut first, mut previous): (Option<f64>, Option<LegPoint>) = (None, None);
    for k in 0..n {
        let s = at(k);
        let (tau, qd) = (s.tau, s.qd);
        if tau.abs() > peak_force {
            (peak_force, peak_force_time, capacity) = (tau.abs(), s.t, s.capacity);
        }
        if -s.afi > neg_min_afi {
            (neg_min_afi, min_afi_time) = (-s.afi, s.t);
        }
        if qd.abs() > peak_speed {
            peak_speed = qd.abs();
        }
        if (tau * qd).abs() > peak_power {
            peak_power = (tau * qd).abs();
        }
        if let Some(p) = previous {
            let dt = s.t - p.t;
            let (pt, pq) = (p.tau, p.qd);
            square += 0.5 * (pt * pt + tau * tau) * dt;
            work += 0.5 * ((pt * pq).max(0.0) + (tau * qd).max(0.0)) * dt;
            over += dt * over_fraction(pt, tau, p.capacity, s.capacity);
        }
        stroke_margin = stroke_margin.min((s.q - q_min).min(q_max - s.q));
        rod_min = rod_min.min(s.rod_force);
        rod_max = rod_max.max(s.rod_force);
        first = first.or(Some(s.t));
        previous = Some(s);
    }
    let duration = match (first, previous) {
        (Some(a), Some(b)) => b.t - a,
        _ => f64::NAN,
    };
    ActuatorSizing {
        leg: leg + 1,
        peak_force,
        peak_force_time,
        rms_force: (square / duration).sqrt(),
        peak_speed,
        peak_power,
        positive_work: work,
        // The capacity at the peak's sample (its speed, when it depends on speed).
        capacity,
        time_over_capacity: over,
        min_afi: -neg_min_afi,
        min_afi_time,
        stroke_margin,
        rod_force_min: rod_min,
        rod_force_max: rod_max,
    }
}

impl RunSizing {
    /// The run's metrics from its actuators' ([`actuator`]) and `min_inverse_condition`.
    pub fn of_actuators(
        actuators: [ActuatorSizing; LEGS],
        min_inverse_condition: f64,
    ) -> RunSizing {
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

/// Every actuator's metrics over the samples ([`actuator`]).
fn actuators(samples: &[Sample], params: &Params) -> [ActuatorSizing; LEGS] {
    core::array::from_fn(|i| actuator(i, params, samples.len(), |k| LegPoint::of(&samples[k], i)))
}
