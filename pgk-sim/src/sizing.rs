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
    /// `C_i(|q̇_i|)` at the peak force's sample (N): the capacity at the speed of the first
    /// sample where `|τ_i|` reaches [`Self::peak_force`], the sample of
    /// [`Self::peak_force_time`]; `Q_max,i` without a speed-dependent capacity
    /// (docs/model.md section 9). Not the run's smallest capacity: the time over capacity
    /// and the minimum force index account for every sample.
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
    /// The smallest clearance between the parts over the run (m; docs/model.md section
    /// 11), NaN where the geometry was not checked.
    pub min_clearance: f64,
    /// The largest joint angle over the run, slider or platform (degrees; docs/model.md
    /// section 11), NaN where the geometry was not checked.
    pub max_joint_angle: f64,
    /// The largest translational deflection of P under the run's wrench (m; docs/model.md
    /// section 12), NaN where the stiffness was not computed.
    pub max_deflection: f64,
    /// The smallest translational stiffness of P over the run (N/m; docs/model.md section
    /// 12), NaN where the stiffness was not computed.
    pub min_translational_stiffness: f64,
    /// The volume of a constant-orientation workspace (m³, docs/model.md section 13), NaN
    /// for a task that is not one.
    pub workspace_volume_m3: f64,
    /// The fraction of a workspace grid's points inside, NaN for a task that is not one.
    pub workspace_inside_fraction: f64,
}

impl RunSizing {
    /// The run with the deflection and stiffness extremes of `k`.
    pub fn with_stiffness(mut self, k: &crate::stiffness::StiffnessReport) -> RunSizing {
        self.max_deflection = k.max_deflection.value;
        self.min_translational_stiffness = k.min_translational_stiffness.value;
        self
    }

    /// The run with the clearance and joint angle of its geometry `g`.
    pub fn with_geometry(mut self, g: &crate::clearance::GeometryReport) -> RunSizing {
        self.min_clearance = g.min_clearance_m;
        self.max_joint_angle = g
            .max_slider_joint_angle_deg
            .value_deg
            .max(g.max_platform_joint_angle_deg.value_deg);
        self
    }
}

impl RunSizing {
    /// The metrics of a workspace task (docs/model.md section 13): its volume and inside
    /// fraction; every other metric NaN (nothing moves, nothing is loaded).
    pub fn of_workspace(s: &crate::workspace::Summary) -> RunSizing {
        let nan = f64::NAN;
        let actuators = core::array::from_fn(|i| ActuatorSizing {
            leg: i + 1,
            peak_force: nan,
            peak_force_time: nan,
            rms_force: nan,
            peak_speed: nan,
            peak_power: nan,
            positive_work: nan,
            capacity: nan,
            time_over_capacity: nan,
            min_afi: nan,
            min_afi_time: nan,
            stroke_margin: nan,
            rod_force_min: nan,
            rod_force_max: nan,
        });
        RunSizing {
            actuators,
            saturated: false,
            all_actuator_min_afi: nan,
            min_inverse_condition: nan,
            min_clearance: nan,
            max_joint_angle: nan,
            max_deflection: nan,
            min_translational_stiffness: nan,
            workspace_volume_m3: s.volume_m3,
            workspace_inside_fraction: s.inside_fraction,
        }
    }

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
        of_samples(samples, params),
        crate::conditioning::min_inverse_condition(samples.iter().map(|s| &s.twist_jacobian)),
    )
}

/// The sizing metrics of a static pose grid's `samples` (at rest, at least one), on a
/// robot with parameters `params`. What is a time in a motion is NaN here (the peak's and
/// the minimum index's times, the time over capacity); the RMS force is
/// `sqrt(mean_k τ_i,k²)` over the poses; speeds, powers and work are zero; an actuator
/// saturates when `|τ_i| > C_i(0)` at some pose.
pub fn of_static(samples: &[Sample], params: &Params) -> RunSizing {
    let all = of_samples(samples, params);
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
        min_clearance: f64::NAN,
        max_joint_angle: f64::NAN,
        max_deflection: f64::NAN,
        min_translational_stiffness: f64::NAN,
        workspace_volume_m3: f64::NAN,
        workspace_inside_fraction: f64::NAN,
    }
}

/// Every actuator's values at one sample, what their metrics are computed from
/// ([`actuators`]); entry `i` is leg `i + 1`'s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LegPoints {
    /// Time (s).
    pub t: f64,
    /// Actuator positions `q_i` (m).
    pub q: [f64; LEGS],
    /// Actuator velocities `q̇_i` (m/s).
    pub qd: [f64; LEGS],
    /// Actuator forces `τ_i` (N), the drives' friction included.
    pub tau: [f64; LEGS],
    /// The rods' axial forces (N, tension positive).
    pub rod_force: [f64; LEGS],
    /// The capacities the forces are measured against (N).
    pub capacity: [f64; LEGS],
    /// Actuator force indices against those capacities (%).
    pub afi: [f64; LEGS],
}

impl LegPoints {
    /// Every value NaN.
    pub const NAN: LegPoints = LegPoints {
        t: f64::NAN,
        q: [f64::NAN; LEGS],
        qd: [f64::NAN; LEGS],
        tau: [f64::NAN; LEGS],
        rod_force: [f64::NAN; LEGS],
        capacity: [f64::NAN; LEGS],
        afi: [f64::NAN; LEGS],
    };

    /// The actuators' values at sample `s`.
    #[inline(always)]
    pub fn of(s: &Sample) -> LegPoints {
        LegPoints {
            t: s.state.t,
            q: s.q.into(),
            qd: s.qd.into(),
            tau: s.tau.into(),
            rod_force: s.rod_force.into(),
            capacity: s.capacity.into(),
            afi: s.afi.into(),
        }
    }
}

/// Legs side by side in one pass of [`Metrics`]: one SSE2 register per running value,
/// so that a pass's fourteen values stay in registers (all six legs in one pass spilled
/// them to the stack and were slower than one pass per leg with branches).
const WIDTH: usize = 2;

/// `if c { a } else { b }` of every leg of a pass: branch-free, so that the legs'
/// updates run side by side in SIMD registers.
#[inline(always)]
fn select(c: [bool; WIDTH], a: [f64; WIDTH], b: [f64; WIDTH]) -> [f64; WIDTH] {
    core::array::from_fn(|i| if c[i] { a[i] } else { b[i] })
}

/// `f` of every leg of a pass.
#[inline(always)]
fn each<T>(f: impl FnMut(usize) -> T) -> [T; WIDTH] {
    core::array::from_fn(f)
}

/// Per leg, the measure of `{s ∈ [0, 1] : g(s) > 0}` for `g` linear from `a` at 0 to `b`
/// at 1: 1 or 0 when both ends are on one side, else the positive end over the ends'
/// difference. The time over capacity of a step is `dt` times this for `τ − C` plus this
/// for `−τ − C` (`τ` and `C` linear over the step), the parts above `C` and below `−C`,
/// which are disjoint. Without branches but one: the divisions only when some leg's `g`
/// changes sign, which is rare (in every step they would be four divisions per leg).
#[inline(always)]
fn positive_fractions(a: [f64; WIDTH], b: [f64; WIDTH]) -> [f64; WIDTH] {
    let (pa, pb) = (each(|i| a[i] > 0.0), each(|i| b[i] > 0.0));
    let ends = each(|i| if pa[i] { 1.0 } else { 0.0 });
    if pa == pb {
        return ends;
    }
    each(|i| {
        let (top, bottom) = if pa[i] {
            (a[i], a[i] - b[i])
        } else {
            (b[i], b[i] - a[i])
        };
        let mixed = top / bottom;
        if pa[i] == pb[i] { ends[i] } else { mixed }
    })
}

/// Every actuator's metrics over the `n` samples of a run whose values `at(k)` gives, in
/// time order ([`Metrics`] fed once).
#[inline(always)]
pub fn actuators(
    params: &Params,
    n: usize,
    at: impl Fn(usize) -> LegPoints,
) -> [ActuatorSizing; LEGS] {
    let mut m = Metrics::new(params);
    m.extend(n, at);
    m.finish()
}

/// Every actuator's metrics over a run whose samples come chunk by chunk, in time order
/// ([`Metrics::extend`]), so that each chunk is taken while it is in cache: one pass over
/// a chunk per two legs, their running values side by side in SIMD registers and
/// updated without branches. Each leg's values come from the same operations in the same
/// order as one actuator's alone, whatever the chunks. Extremes are the first sample's
/// that attains them; the integrals are trapezoidal sums in time order, the time over
/// capacity exact for `τ` and the capacity linear between samples. Times and the
/// capacity at the peak are those of the first sample (0 and `Q_max,i` when no sample
/// attains one: NaN forces).
#[derive(Clone, Copy, Debug)]
pub struct Metrics {
    /// Legs 1–2, 3–4 and 5–6.
    passes: (Pass<0>, Pass<2>, Pass<4>),
}

impl Metrics {
    /// No sample yet, on a robot with parameters `params` (its strokes and capacities).
    pub fn new(params: &Params) -> Metrics {
        Metrics {
            passes: (Pass::new(params), Pass::new(params), Pass::new(params)),
        }
    }

    /// Takes the next `n` samples of the run, whose values `at(k)` gives, in time order.
    #[inline(always)]
    pub fn extend(&mut self, n: usize, at: impl Fn(usize) -> LegPoints) {
        let (a, b, c) = &mut self.passes;
        a.extend(n, &at);
        b.extend(n, &at);
        c.extend(n, &at);
    }

    /// The metrics of the samples taken.
    pub fn finish(&self) -> [ActuatorSizing; LEGS] {
        let (a, b, c) = &self.passes;
        let [a, b, c] = [a.finish(), b.finish(), c.finish()];
        [a[0], a[1], b[0], b[1], c[0], c[1]]
    }
}

/// A pass's last sample: its time, and the legs' forces, speeds and capacities.
type Last = (f64, [f64; WIDTH], [f64; WIDTH], [f64; WIDTH]);

/// The running values of [`WIDTH`] legs, from `FIRST` (0-based): per leg, its strokes'
/// ends and the running values of [`ActuatorSizing`]'s fields (the smallest index
/// negated, the RMS force's and the work's sums before their scaling).
#[derive(Clone, Copy, Debug)]
struct Pass<const FIRST: usize> {
    q_min: [f64; WIDTH],
    q_max: [f64; WIDTH],
    peak_force: [f64; WIDTH],
    peak_force_time: [f64; WIDTH],
    capacity: [f64; WIDTH],
    neg_min_afi: [f64; WIDTH],
    min_afi_time: [f64; WIDTH],
    peak_speed: [f64; WIDTH],
    peak_power: [f64; WIDTH],
    square: [f64; WIDTH],
    work: [f64; WIDTH],
    over: [f64; WIDTH],
    stroke_margin: [f64; WIDTH],
    rod_min: [f64; WIDTH],
    rod_max: [f64; WIDTH],
    /// The first sample's time.
    start: Option<f64>,
    /// The last sample's.
    previous: Option<Last>,
}

impl<const FIRST: usize> Pass<FIRST> {
    /// No sample yet.
    fn new(params: &Params) -> Self {
        Pass {
            q_min: each(|i| params.stroke[FIRST + i][0]),
            q_max: each(|i| params.stroke[FIRST + i][1]),
            peak_force: [f64::NEG_INFINITY; WIDTH],
            peak_force_time: [0.0; WIDTH],
            capacity: each(|i| params.max_force[FIRST + i]),
            neg_min_afi: [f64::NEG_INFINITY; WIDTH],
            min_afi_time: [0.0; WIDTH],
            peak_speed: [f64::NEG_INFINITY; WIDTH],
            peak_power: [f64::NEG_INFINITY; WIDTH],
            // Sums start at −0.0, as `Iterator::sum` does.
            square: [-0.0; WIDTH],
            work: [-0.0; WIDTH],
            over: [-0.0; WIDTH],
            stroke_margin: [f64::INFINITY; WIDTH],
            rod_min: [f64::INFINITY; WIDTH],
            rod_max: [f64::NEG_INFINITY; WIDTH],
            start: None,
            previous: None,
        }
    }

    /// Takes the next `n` samples, legs `FIRST..FIRST + WIDTH` of `at(k)`, in a local
    /// copy (so in registers).
    #[inline(always)]
    fn extend(&mut self, n: usize, at: &impl Fn(usize) -> LegPoints) {
        let leg = |v: &[f64; LEGS]| -> [f64; WIDTH] { each(|i| v[FIRST + i]) };
        let mut r = *self;
        for k in 0..n {
            let p = at(k);
            let (t, tau, qd, cap) = (p.t, leg(&p.tau), leg(&p.qd), leg(&p.capacity));
            let (q, afi, rod) = (leg(&p.q), leg(&p.afi), leg(&p.rod_force));
            let force = each(|i| tau[i].abs());
            let up = each(|i| force[i] > r.peak_force[i]);
            r.peak_force = select(up, force, r.peak_force);
            r.peak_force_time = select(up, [t; WIDTH], r.peak_force_time);
            r.capacity = select(up, cap, r.capacity);
            let neg_afi = each(|i| -afi[i]);
            let up = each(|i| neg_afi[i] > r.neg_min_afi[i]);
            r.neg_min_afi = select(up, neg_afi, r.neg_min_afi);
            r.min_afi_time = select(up, [t; WIDTH], r.min_afi_time);
            let speed = each(|i| qd[i].abs());
            r.peak_speed = select(each(|i| speed[i] > r.peak_speed[i]), speed, r.peak_speed);
            let power = each(|i| tau[i] * qd[i]);
            let power_abs = each(|i| power[i].abs());
            r.peak_power = select(
                each(|i| power_abs[i] > r.peak_power[i]),
                power_abs,
                r.peak_power,
            );
            if let Some((pt_time, pt, pq, pc)) = r.previous {
                let dt = t - pt_time;
                for i in 0..WIDTH {
                    r.square[i] += 0.5 * (pt[i] * pt[i] + tau[i] * tau[i]) * dt;
                    r.work[i] += 0.5 * ((pt[i] * pq[i]).max(0.0) + power[i].max(0.0)) * dt;
                }
                let above = positive_fractions(each(|i| pt[i] - pc[i]), each(|i| tau[i] - cap[i]));
                let below =
                    positive_fractions(each(|i| -pt[i] - pc[i]), each(|i| -tau[i] - cap[i]));
                for i in 0..WIDTH {
                    r.over[i] += dt * (above[i] + below[i]);
                }
            }
            for i in 0..WIDTH {
                r.stroke_margin[i] =
                    r.stroke_margin[i].min((q[i] - r.q_min[i]).min(r.q_max[i] - q[i]));
                r.rod_min[i] = r.rod_min[i].min(rod[i]);
                r.rod_max[i] = r.rod_max[i].max(rod[i]);
            }
            r.start = r.start.or(Some(t));
            r.previous = Some((t, tau, qd, cap));
        }
        *self = r;
    }

    /// The legs' metrics.
    fn finish(&self) -> [ActuatorSizing; WIDTH] {
        let duration = match (self.start, self.previous) {
            (Some(a), Some((b, ..))) => b - a,
            _ => f64::NAN,
        };
        each(|i| ActuatorSizing {
            leg: FIRST + i + 1,
            peak_force: self.peak_force[i],
            peak_force_time: self.peak_force_time[i],
            rms_force: (self.square[i] / duration).sqrt(),
            peak_speed: self.peak_speed[i],
            peak_power: self.peak_power[i],
            positive_work: self.work[i],
            // The capacity at the peak's sample (its speed, when it depends on speed).
            capacity: self.capacity[i],
            time_over_capacity: self.over[i],
            min_afi: -self.neg_min_afi[i],
            min_afi_time: self.min_afi_time[i],
            stroke_margin: self.stroke_margin[i],
            rod_force_min: self.rod_min[i],
            rod_force_max: self.rod_max[i],
        })
    }
}

impl RunSizing {
    /// The run's metrics from its actuators' ([`actuators`]) and `min_inverse_condition`.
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
            min_clearance: f64::NAN,
            max_joint_angle: f64::NAN,
            max_deflection: f64::NAN,
            min_translational_stiffness: f64::NAN,
            workspace_volume_m3: f64::NAN,
            workspace_inside_fraction: f64::NAN,
        }
    }
}

/// Every actuator's metrics over the samples ([`actuators`]).
fn of_samples(samples: &[Sample], params: &Params) -> [ActuatorSizing; LEGS] {
    actuators(params, samples.len(), |k| LegPoints::of(&samples[k]))
}
