//! What a sampled motion is judged by: the condition number of its stacked base regressor
//! and how close it comes to each of the robot's limits, sample by sample, with the
//! checked API's refusals (out of reach, outside a stroke, singular) as refusals.
//!
//! The limits, each as a **slack**, the fraction of its range the motion leaves unused
//! (1 far from the limit, 0 at it, negative beyond), its smallest value over the samples:
//!
//! | limit | slack at a sample | from |
//! |---|---|---|
//! | stroke, per leg | `min(q_i − q_min,i, q_max,i − q_i)/(q_max,i − q_min,i)` | docs/model.md section 2, eq. 7 |
//! | speed, per leg | `(v_max,i − \|q̇_i\|)/v_max,i` | the speed limit (none: no slack) |
//! | force, per leg | `(C_i(\|q̇_i\|) − \|τ_i\|)/C_i(0)`, τ with the drive's friction | section 9, the capacity curve or `Q_max,i` |
//! | joint angles | `(β_max − β)/β_max`, the largest slider or platform joint angle | section 11 |
//! | clearances | `c/c_centre`, the smallest slider–slider, rod–rod or rod–guide clearance over the one at the centre pose | section 11 |
//!
//! The guide–guide clearance does not change with the pose: it is the robot's, checked
//! once at the centre ([`Limits::new`]).

use nalgebra::{DMatrix, DVector, Vector6};
use pgk_generated::{DynamicState, Robot};
use pgk_params::LEGS;
use serde::Serialize;

use crate::clearance::{ClearanceKind, Envelopes, GeometryReport, GeometryTracker};
use crate::drive::Capacities;
use crate::error::{Error, Result};
use crate::identify::BaseParameters;

/// A motion's samples: `(t, [x, ẋ, ẍ])` (s; m, rad and their rates).
pub type Samples = [(f64, [[f64; 6]; 3])];

/// The robot's limits an excitation must keep, with the base parameters whose regressor
/// it excites.
#[derive(Clone, Debug)]
pub struct Limits {
    robot: Robot,
    capacities: Capacities,
    max_speed: [Option<f64>; LEGS],
    base: BaseParameters,
    tracker: GeometryTracker,
    /// The smallest pose-dependent clearance at the centre pose (m), what the clearance
    /// slack is measured against.
    center_clearance: f64,
}

/// How close a motion comes to one limit.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Approach {
    /// The slack (the table of the module): 1 far from the limit, 0 at it.
    pub slack: f64,
    /// The value at the closest sample (m for a stroke's distance to its nearer end and
    /// a clearance, m/s, N, degrees for a joint angle).
    pub value: f64,
    /// The limit it is measured against, in the same unit (the stroke's length, the
    /// speed limit, the capacity at that sample's speed, `β_max`, the centre's
    /// clearance).
    pub limit: f64,
    /// The leg (1–6), or for a clearance the first leg of its pair.
    pub leg: usize,
    /// The time of the closest sample (s).
    pub t_s: f64,
}

impl Approach {
    const NONE: Approach = Approach {
        slack: f64::INFINITY,
        value: f64::NAN,
        limit: f64::NAN,
        leg: 0,
        t_s: f64::NAN,
    };

    fn keep(&mut self, slack: f64, value: f64, limit: f64, leg: usize, t: f64) {
        if slack < self.slack {
            *self = Approach {
                slack,
                value,
                limit,
                leg,
                t_s: t,
            };
        }
    }
}

/// How a sampled motion fares: `cond₂(W)` and its approach to every limit.
#[derive(Clone, Debug, PartialEq)]
pub struct Assessment {
    /// `cond₂` of the stacked base regressor `W` (`6·samples × n_b`), from the
    /// eigenvalues of `WᵀW` (the optimiser's value; [`condition`] is the exact one).
    pub condition: f64,
    /// Per leg, the stroke's approach.
    pub stroke: [Approach; LEGS],
    /// Per leg, the speed limit's approach (`None` without a speed limit).
    pub speed: [Option<Approach>; LEGS],
    /// Per leg, the capacity's approach.
    pub force: [Approach; LEGS],
    /// The largest joint angle's approach to `β_max`.
    pub joint: Approach,
    /// The smallest pose-dependent clearance's approach, which kind of parts it is
    /// between, and their legs (1–6; for a rod and a guide, the rod's first).
    pub clearance: (Approach, ClearanceKind, [usize; 2]),
    /// The stacked base regressor `W`.
    pub regressor: DMatrix<f64>,
}

impl Assessment {
    /// Every slack, in a fixed order: the strokes, the speeds (those with a limit), the
    /// forces, the joints, the clearance.
    pub fn slacks(&self) -> Vec<f64> {
        let mut s: Vec<f64> = self.stroke.iter().map(|a| a.slack).collect();
        s.extend(self.speed.iter().flatten().map(|a| a.slack));
        s.extend(self.force.iter().map(|a| a.slack));
        s.push(self.joint.slack);
        s.push(self.clearance.0.slack);
        s
    }

    /// The smallest slack and what it is, in words (`stroke of leg 3`).
    pub fn tightest(&self) -> (f64, String) {
        let mut best = (f64::INFINITY, String::new());
        let mut take = |a: &Approach, what: String| {
            if a.slack < best.0 {
                best = (a.slack, what);
            }
        };
        for a in &self.stroke {
            take(a, format!("the stroke of leg {}", a.leg));
        }
        for a in self.speed.iter().flatten() {
            take(
                a,
                format!("the speed limit of leg {} ({} m/s)", a.leg, a.limit),
            );
        }
        for a in &self.force {
            take(a, format!("the force capacity of leg {}", a.leg));
        }
        take(
            &self.joint,
            format!(
                "the joint limit ({}°) of leg {}",
                self.joint.limit, self.joint.leg
            ),
        );
        let (c, kind, pair) = &self.clearance;
        take(c, format!("the clearance of {}", kind.parts(*pair)));
        best
    }
}

/// Why a motion was refused: the model refused a sample (or there was none).
#[derive(Clone, Debug)]
pub struct Refusal {
    /// The sample's time (s).
    pub t: f64,
    /// The model's reason.
    pub reason: String,
}

impl Limits {
    /// The limits of `robot` (speed limits `max_speed`, m/s per leg; the capacities; the
    /// envelopes `env`), the base parameters `base`, and the centre pose `center` (m,
    /// rad), which must be reachable, keep every slack at least `margin` and not make
    /// the guides interfere. Errors name the flag `--center` or the robot.
    pub fn new(
        robot: &Robot,
        capacities: Capacities,
        max_speed: [Option<f64>; LEGS],
        env: &Envelopes,
        base: BaseParameters,
        center: &[f64; 6],
        margin: f64,
    ) -> Result<Limits> {
        let tracker = GeometryTracker::new(robot, env)?;
        let mut limits = Limits {
            robot: *robot,
            capacities,
            max_speed,
            base,
            tracker,
            center_clearance: 1.0,
        };
        let at_rest = [(0.0, [*center, [0.0; 6], [0.0; 6]])];
        let centre =
            |why: String| Error::Excite(format!("--center {}: {why}", center_words(center)));
        let (a, geometry) = limits.assess(&at_rest).map_err(|r| centre(r.reason))?;
        let gg = geometry.clearances.guide_guide;
        if gg.value_m < 0.0 {
            return Err(Error::Excite(format!(
                "the robot's guides {} and {} interfere at every pose (clearance {} m)",
                gg.pair[0], gg.pair[1], gg.value_m
            )));
        }
        let moving = moving_clearance(&geometry).1.value_m;
        if moving <= 0.0 {
            return Err(centre(format!(
                "the parts interfere there (clearance {moving} m)"
            )));
        }
        limits.center_clearance = moving;
        let a = Assessment {
            clearance: (
                Approach {
                    slack: 1.0,
                    ..a.clearance.0
                },
                a.clearance.1,
                a.clearance.2,
            ),
            ..a
        };
        let (slack, what) = a.tightest();
        if slack < margin {
            return Err(centre(format!(
                "at rest there {what} has {:.1} % of its range left, less than the margin \
                 of {:.1} % (--margin)",
                100.0 * slack,
                100.0 * margin
            )));
        }
        Ok(limits)
    }

    /// The robot.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// The base parameters.
    pub fn base(&self) -> &BaseParameters {
        &self.base
    }

    /// The speed limits (m/s per leg).
    pub fn max_speed(&self) -> &[Option<f64>; LEGS] {
        &self.max_speed
    }

    /// The smallest pose-dependent clearance at the centre pose (m).
    pub fn center_clearance(&self) -> f64 {
        self.center_clearance
    }

    /// The assessment of the motion `samples`, or the first sample the model refuses.
    /// Also the run's geometry report (docs/model.md section 11).
    pub fn assess(
        &self,
        samples: &Samples,
    ) -> core::result::Result<(Assessment, GeometryReport), Refusal> {
        let p = self.robot.params();
        let n = self.base.len();
        let mut w = DMatrix::zeros(6 * samples.len(), n);
        let mut stroke = [Approach::NONE; LEGS];
        let mut speed: [Option<Approach>; LEGS] =
            core::array::from_fn(|i| self.max_speed[i].map(|_| Approach::NONE));
        let mut force = [Approach::NONE; LEGS];
        let mut tracker = self.tracker.clone();
        for (j, &(t, s)) in samples.iter().enumerate() {
            let refused = |e: pgk_generated::Error| Refusal {
                t,
                reason: e.to_string(),
            };
            let (x, xd, xdd) = (
                Vector6::from(s[0]),
                Vector6::from(s[1]),
                Vector6::from(s[2]),
            );
            let e = self
                .robot
                .evaluation(&DynamicState {
                    x,
                    xd,
                    xdd,
                    wrench: Vector6::zeros(),
                })
                .map_err(refused)?;
            let qd: [f64; 6] = e.qd.into();
            let tau = self.robot.with_friction(&e.forces.actuator.into(), &qd);
            for i in 0..LEGS {
                let [lo, hi] = p.stroke[i];
                let q = e.q[i];
                let d = (q - lo).min(hi - q);
                stroke[i].keep(d / (hi - lo), d, hi - lo, i + 1, t);
                if let (Some(v), Some(a)) = (self.max_speed[i], speed[i].as_mut()) {
                    a.keep((v - qd[i].abs()) / v, qd[i].abs(), v, i + 1, t);
                }
                let c = self.capacities.at(p, i, qd[i]);
                let c0 = self.capacities.at(p, i, 0.0);
                force[i].keep((c - tau[i].abs()) / c0, tau[i].abs(), c, i + 1, t);
            }
            tracker.add_evaluation(t, &s[0], &e);
            let y = self.robot.regressor(&x, &xd, &xdd).map_err(refused)?;
            for r in 0..6 {
                for (c, &k) in self.base.columns.iter().enumerate() {
                    w[(6 * j + r, c)] = y[(r, k)];
                }
            }
        }
        let geometry = tracker.report().ok_or(Refusal {
            t: f64::NAN,
            reason: "no samples".into(),
        })?;
        let widest = if geometry.max_platform_joint_angle_deg.value_deg
            > geometry.max_slider_joint_angle_deg.value_deg
        {
            geometry.max_platform_joint_angle_deg
        } else {
            geometry.max_slider_joint_angle_deg
        };
        let limit = geometry.max_joint_angle_limit_deg;
        let joint = Approach {
            slack: (limit - widest.value_deg) / limit,
            value: widest.value_deg,
            limit,
            leg: widest.leg,
            t_s: widest.t_s.unwrap_or(f64::NAN),
        };
        let (kind, c) = moving_clearance(&geometry);
        let clearance = Approach {
            slack: c.value_m / self.center_clearance,
            value: c.value_m,
            limit: self.center_clearance,
            leg: c.pair[0],
            t_s: c.t_s.unwrap_or(f64::NAN),
        };
        let condition = gram_condition(&w);
        Ok((
            Assessment {
                condition,
                stroke,
                speed,
                force,
                joint,
                clearance: (clearance, kind, c.pair),
                regressor: w,
            },
            geometry,
        ))
    }
}

/// The smallest of the clearances that change with the pose, and its kind.
fn moving_clearance(g: &GeometryReport) -> (ClearanceKind, crate::clearance::Clearance) {
    let c = &g.clearances;
    [
        (ClearanceKind::SliderSlider, c.slider_slider),
        (ClearanceKind::RodRod, c.rod_rod),
        (ClearanceKind::RodGuide, c.rod_guide),
    ]
    .into_iter()
    .fold((ClearanceKind::SliderSlider, c.slider_slider), |best, k| {
        if k.1.value_m < best.1.value_m {
            k
        } else {
            best
        }
    })
}

/// `cond₂(W) = √(λ_max/λ_min)` of `WᵀW`; `1e16` where `λ_min` is below `1e-32·λ_max`
/// (the Gram matrix then holds no digit of `σ_min`).
pub fn gram_condition(w: &DMatrix<f64>) -> f64 {
    let g = w.tr_mul(w);
    let e = g.symmetric_eigenvalues();
    let (lo, hi) = e
        .iter()
        .fold((f64::INFINITY, 0.0_f64), |(a, b), &v| (a.min(v), b.max(v)));
    if hi > 0.0 && lo > 1e-32 * hi {
        (hi / lo).sqrt()
    } else {
        1e16
    }
}

/// `cond₂(W) = σ_max/σ_min` from the singular values of `W` itself (what
/// `pgk identify` reports as `condition_number`).
pub fn condition(w: &DMatrix<f64>) -> f64 {
    let s: DVector<f64> = w.singular_values();
    let (lo, hi) = s
        .iter()
        .fold((f64::INFINITY, 0.0_f64), |(a, b), &v| (a.min(v), b.max(v)));
    if lo > 0.0 { hi / lo } else { f64::INFINITY }
}

/// The centre pose as the flag `--center` writes it: `X,Y,Z` in m, angles in rad.
pub fn center_words(c: &[f64; 6]) -> String {
    c.map(|v| v.to_string()).join(",")
}
