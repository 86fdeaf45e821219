//! The geometry checks of docs/model.md section 11: clearances between the robot's parts
//! (guides, sliders, rods) and the angles its rod joints turn through, at one pose or over
//! the samples of a run.
//!
//! - [`Envelopes`]: the parts' sizes and the joints' limit and mounting pose.
//! - [`PoseGeometry`]: the sliders `A_i`, platform joints `C_i` and rotation `R` at a pose,
//!   from the actuator positions (the checked inverse kinematics, `Robot::actuator_positions`,
//!   in [`PoseGeometry::at`]), or from what the generated evaluation already computed
//!   ([`PoseGeometry::from_joints`]: `R` and `C_i − P`, as a run's samples carry them).
//! - One function per check, each usable alone: [`guide_guide`] (the geometry alone),
//!   [`slider_slider`], [`rod_rod`], [`rod_guide`] and [`joint_angles`] at one pose.
//! - [`GeometryTracker`]: the samples of a run one by one, without allocating, keeping each
//!   clearance's minimum and each joint's largest angle with where and when; its
//!   [`GeometryReport`] says whether the design interferes or exceeds its joint limit, and
//!   why ([`GeometryReport::reason`]).
//!
//! Distances are the exact smallest distances between segments ([`crate::segment`]).
//! Legs are numbered 1–6 in every pair, leg and message; lengths in m, angles in degrees
//! where a name ends in `_deg`, times in s.

use core::fmt;

use nalgebra::{Matrix3, Vector3};
use pgk_generated::{Evaluation, Robot};
use pgk_params::{Convention, LEGS, Params, rules};
use serde::Serialize;

use crate::error::{Error, Result};
use crate::segment::{Prepared, Segment};

/// The pairs `i < j` of legs (0-based), in the order `(0, 1), (0, 2), …, (4, 5)`: the
/// order in which ties between pairs are decided (the first pair is kept).
const PAIRS: [[usize; 2]; 15] = {
    let mut out = [[0; 2]; 15];
    let mut n = 0;
    let mut i = 0;
    while i < LEGS {
        let mut j = i + 1;
        while j < LEGS {
            out[n] = [i, j];
            n += 1;
            j += 1;
        }
        i += 1;
    }
    out
};

/// The sizes of the robot's parts and its joints' limit (docs/model.md section 11; robot
/// file keys in brackets). The defaults are section 11's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Envelopes {
    /// Radius `r_g` of every guide, a cylinder about its segment (m) [`guide.radius`;
    /// 0.02].
    pub guide_radius: f64,
    /// Radius `r_s` of every slider, a ball about `A_i` (m) [`slider.radius`; 0.035].
    pub slider_radius: f64,
    /// Diameter `d_i` of each rod, a cylinder about `A_iC_i` (m) [`rod.diameter`; 0.016].
    pub rod_diameter: [f64; LEGS],
    /// Largest angle `β_max` a rod joint may turn through from its mounting pose
    /// (degrees) [`joints.max_angle_deg`; 90].
    pub max_joint_angle_deg: f64,
    /// The pose `x_h` the joints are mounted at, `(X, Y, Z, a1, a2, a3)` in m and rad, in
    /// the convention of the robot it is used with [`joints.home`, whose angles are in
    /// degrees; (0, 0, 0.5, 0, 0, 0)]. It must be reachable and inside the strokes.
    pub home: [f64; 6],
}

impl Default for Envelopes {
    fn default() -> Envelopes {
        Envelopes {
            guide_radius: 0.02,
            slider_radius: 0.035,
            rod_diameter: [0.016; LEGS],
            max_joint_angle_deg: 90.0,
            home: [0.0, 0.0, 0.5, 0.0, 0.0, 0.0],
        }
    }
}

impl Envelopes {
    /// Checks every value, naming its robot-file key (and leg) as `<robot>`'s: radii and
    /// diameters finite and ≥ 0, the joint limit in (0°, 180°], the home pose finite.
    /// (Whether the home pose is reachable is [`Home::new`]'s check.)
    pub fn validate(&self) -> Result<()> {
        let key = |key: &str, leg: Option<usize>, message: String| Error::Key {
            file: "<robot>".to_owned(),
            line: None,
            key: key.to_owned(),
            leg,
            message,
        };
        let radius = |name: &str, v: f64, leg: Option<usize>| {
            if (rules::RADIUS.holds)(v) {
                Ok(())
            } else {
                Err(key(name, leg, format!("{} (got {v})", rules::RADIUS.says)))
            }
        };
        radius("guide.radius", self.guide_radius, None)?;
        radius("slider.radius", self.slider_radius, None)?;
        for (i, &d) in self.rod_diameter.iter().enumerate() {
            radius("rod.diameter", d, Some(i + 1))?;
        }
        let b = self.max_joint_angle_deg;
        if !(rules::MAX_JOINT_ANGLE.holds)(b) {
            return Err(key(
                "joints.max_angle_deg",
                None,
                format!("{} (got {b})", rules::MAX_JOINT_ANGLE.says),
            ));
        }
        if let Some(k) = self.home.iter().position(|v| !v.is_finite()) {
            return Err(key(
                "joints.home",
                None,
                format!(
                    "must be finite (got {} at position {})",
                    self.home[k],
                    k + 1
                ),
            ));
        }
        Ok(())
    }
}

/// The rotation `R` (oxyz → OXYZ) of the pose angles `a = (a1, a2, a3)` (rad) in
/// `convention` (docs/model.md section 1): `rpy` `Rz(a3)·Ry(a2)·Rx(a1)`, `zxz`
/// `Rz(a1)·Rx(a3)·Rz(a2)`, multiplied out as the generated code does.
pub fn rotation(convention: Convention, a: [f64; 3]) -> Matrix3<f64> {
    match convention {
        Convention::Rpy => {
            let (sa, ca) = a[0].sin_cos();
            let (sb, cb) = a[1].sin_cos();
            let (sg, cg) = a[2].sin_cos();
            Matrix3::new(
                cg * cb,
                cg * sb * sa - sg * ca,
                cg * sb * ca + sg * sa,
                sg * cb,
                sg * sb * sa + cg * ca,
                sg * sb * ca - cg * sa,
                -sb,
                cb * sa,
                cb * ca,
            )
        }
        Convention::Zxz => {
            // (a1, a2, a3) = (ψ, φ, θ).
            let (sp, cp) = a[0].sin_cos();
            let (sf, cf) = a[1].sin_cos();
            let (st, ct) = a[2].sin_cos();
            Matrix3::new(
                cp * cf - sp * ct * sf,
                -cp * sf - sp * ct * cf,
                sp * st,
                sp * cf + cp * ct * sf,
                -sp * sf + cp * ct * cf,
                -cp * st,
                st * sf,
                st * cf,
                ct,
            )
        }
    }
}

/// The legs at one pose (docs/model.md section 2): the sliders, the platform joints and
/// the platform's rotation, all in OXYZ. Leg `i` is index `i − 1`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PoseGeometry {
    /// The sliders `A_i = B_i + q_i·u_i` (m).
    pub a: [Vector3<f64>; LEGS],
    /// The platform joint centres `C_i = P + R·(c_i − p)` (m).
    pub c: [Vector3<f64>; LEGS],
    /// The platform's rotation `R` at the pose.
    pub rotation: Matrix3<f64>,
}

impl PoseGeometry {
    /// The legs of the robot `params` at pose `x` (m, rad, angles in `convention`) with
    /// actuator positions `q` (m), which must be the inverse kinematics' at `x` (as a run's
    /// samples carry them; [`PoseGeometry::at`] computes them).
    #[inline]
    pub fn new(
        params: &Params,
        convention: Convention,
        q: &[f64; LEGS],
        x: &[f64; 6],
    ) -> PoseGeometry {
        let rotation = rotation(convention, [x[3], x[4], x[5]]);
        let p = Vector3::new(x[0], x[1], x[2]);
        let tool = Vector3::from(params.tool);
        PoseGeometry {
            a: core::array::from_fn(|i| {
                Vector3::from(params.base[i]) + q[i] * Vector3::from(params.guide[i])
            }),
            c: core::array::from_fn(|i| p + rotation * (Vector3::from(params.joint[i]) - tool)),
            rotation,
        }
    }

    /// The legs of the robot `params` at a pose with position `P = (x[0], x[1], x[2])` (m)
    /// and actuator positions `q` (m), from the rotation `R` and the platform joints
    /// relative to P, `s_i = R(c_i − p)`, as the generated evaluation computed them
    /// (`Evaluation::rotation`, `Evaluation::joints`): `C_i = P + s_i`, no trigonometry.
    /// The same as [`PoseGeometry::new`] to rounding: the generated code takes its sines
    /// and cosines from `libm` and sums in its own order, so `R` and `C_i` may differ from
    /// [`rotation`]'s and [`PoseGeometry::new`]'s in the last bits.
    #[inline]
    pub fn from_joints(
        params: &Params,
        q: &[f64; LEGS],
        x: &[f64; 6],
        rotation: &Matrix3<f64>,
        joints: &[Vector3<f64>; LEGS],
    ) -> PoseGeometry {
        let p = Vector3::new(x[0], x[1], x[2]);
        PoseGeometry {
            a: core::array::from_fn(|i| {
                Vector3::from(params.base[i]) + q[i] * Vector3::from(params.guide[i])
            }),
            c: core::array::from_fn(|i| p + joints[i]),
            rotation: *rotation,
        }
    }

    /// [`PoseGeometry::from_joints`] of the evaluation `e` of the robot `params` at pose `x`
    /// (`Robot::evaluation`, `Robot::evaluation_batch`).
    #[inline]
    pub fn of_evaluation(params: &Params, x: &[f64; 6], e: &Evaluation) -> PoseGeometry {
        PoseGeometry::from_joints(params, &e.q.into(), x, &e.rotation, &e.joints)
    }

    /// The legs of `robot` at pose `x`, the actuator positions by its checked inverse
    /// kinematics (`Robot::actuator_positions`: refused where a leg cannot reach `x` or
    /// leaves its stroke).
    pub fn at(robot: &Robot, x: &[f64; 6]) -> Result<PoseGeometry, pgk_generated::Error> {
        let q: [f64; LEGS] = robot.actuator_positions(&(*x).into())?.into();
        Ok(PoseGeometry::new(robot.params(), robot.convention(), &q, x))
    }

    /// Rod `i` (0-based) as the segment from `A_i` to `C_i`.
    pub fn rod(&self, i: usize) -> Segment {
        Segment::new(self.a[i], self.c[i])
    }

    /// The rods as segments for the distance computation.
    #[inline(always)]
    pub(crate) fn rods(&self) -> [Prepared; LEGS] {
        core::array::from_fn(|i| Prepared::from_origin(self.a[i], self.c[i] - self.a[i]))
    }
}

/// The guide of leg `i`: the segment `G_i` from `B_i + q_min,i·u_i` to `B_i + q_max,i·u_i`.
pub fn guide(params: &Params, i: usize) -> Segment {
    let b = Vector3::from(params.base[i]);
    let u = Vector3::from(params.guide[i]);
    let [lo, hi] = params.stroke[i];
    Segment::new(b + lo * u, b + hi * u)
}

/// Every leg's guide ([`guide`]).
pub fn guides(params: &Params) -> [Segment; LEGS] {
    core::array::from_fn(|i| guide(params, i))
}

/// A clearance: the smallest distance between two parts' surfaces, negative where they
/// overlap, with the parts and (over a run) the time.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Clearance {
    /// The clearance (m): the distance between the parts' axes or centres less their radii.
    pub value_m: f64,
    /// The legs of the two parts, 1–6: `[i, j]` with `i < j` for parts of one kind; for a
    /// rod and a guide, the rod's leg first.
    pub pair: [usize; 2],
    /// When it occurs (s): the first sample at which it does, for clearances that change
    /// with the pose; none for the guides' and at a single pose.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub t_s: Option<f64>,
}

impl Clearance {
    /// The clearance in words, its parts named as `kind`'s:
    /// `rods 2 and 3: clearance -0.004 m at t = 0.41 s` (to 0.1 mm and 1 ms, as
    /// [`GeometryReport::reason`] gives them).
    pub fn describe(&self, kind: ClearanceKind) -> String {
        format!(
            "{}: clearance {} m{}",
            kind.parts(self.pair),
            short(self.value_m, 4),
            at_time(self.t_s)
        )
    }

    /// What nothing has been compared with yet: infinite.
    const NONE: Clearance = Clearance {
        value_m: f64::INFINITY,
        pair: [0, 0],
        t_s: None,
    };
}

/// The smallest of `value(i, j)` over the pairs `i < j` (0-based), the first pair on ties.
#[inline(always)]
fn min_over_pairs(mut value: impl FnMut(usize, usize) -> f64) -> Clearance {
    let (mut best, mut at) = (f64::INFINITY, 0);
    for (k, [i, j]) in PAIRS.into_iter().enumerate() {
        let v = value(i, j);
        if v < best {
            (best, at) = (v, k);
        }
    }
    let [i, j] = PAIRS[at];
    Clearance {
        value_m: best,
        pair: [i + 1, j + 1],
        t_s: None,
    }
}

/// guide–guide clearance: `min over i < j of dist(G_i, G_j) − 2·r_g` (the geometry alone).
pub fn guide_guide(params: &Params, env: &Envelopes) -> Clearance {
    let g: [Prepared; LEGS] = core::array::from_fn(|i| Prepared::new(&guide(params, i)));
    min_over_pairs(|i, j| g[i].closest(&g[j]).0.sqrt() - 2.0 * env.guide_radius)
}

/// slider–slider clearance at one pose: `min over i < j of |A_i − A_j| − 2·r_s`.
pub fn slider_slider(env: &Envelopes, g: &PoseGeometry) -> Clearance {
    let mut best = min_over_pairs(|i, j| (g.a[i] - g.a[j]).norm_squared());
    best.value_m = best.value_m.sqrt() - 2.0 * env.slider_radius;
    best
}

/// rod–rod clearance at one pose: `min over i < j of dist(A_iC_i, A_jC_j) − d_i/2 − d_j/2`.
pub fn rod_rod(env: &Envelopes, g: &PoseGeometry) -> Clearance {
    let rods = g.rods();
    let d = &env.rod_diameter;
    min_over_pairs(|i, j| rods[i].closest(&rods[j]).0.sqrt() - 0.5 * (d[i] + d[j]))
}

/// rod–guide clearance at one pose: `min over i ≠ j of dist(A_iC_i, G_j) − d_i/2 − r_g`
/// (the pair names the rod's leg first; a rod and its own guide are not compared).
pub fn rod_guide(params: &Params, env: &Envelopes, g: &PoseGeometry) -> Clearance {
    let guides: [Prepared; LEGS] = core::array::from_fn(|i| Prepared::new(&guide(params, i)));
    let (value_m, pair) = min_rod_guide(&g.rods(), &guides, env);
    Clearance {
        value_m,
        pair,
        t_s: None,
    }
}

/// [`rod_guide`]'s minimum over the 30 ordered pairs (rod first), the first on ties.
#[inline(always)]
pub(crate) fn min_rod_guide(
    rods: &[Prepared; LEGS],
    guides: &[Prepared; LEGS],
    env: &Envelopes,
) -> (f64, [usize; 2]) {
    let mut best = (f64::INFINITY, [0, 0]);
    for (i, rod) in rods.iter().enumerate() {
        let r = 0.5 * env.rod_diameter[i] + env.guide_radius;
        for (j, guide) in guides.iter().enumerate() {
            if i != j {
                let v = rod.closest(guide).0.sqrt() - r;
                if v < best.0 {
                    best = (v, [i + 1, j + 1]);
                }
            }
        }
    }
    best
}

/// The rods' directions at the joints' mounting pose `x_h`, what the joint angles are
/// measured from: `n_i(x_h)` in OXYZ (the slider joints translate with the slider, so
/// they keep OXYZ's axes) and `R_hᵀ·n_i(x_h)` in oxyz (the platform joints turn with it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Home {
    /// `n_i(x_h) = (C_i − A_i)/ρ_i` at `x_h`, in OXYZ.
    pub slider: [Vector3<f64>; LEGS],
    /// `R_hᵀ·n_i(x_h)`, in oxyz.
    pub platform: [Vector3<f64>; LEGS],
    /// `1/ρ_i`: every pose's `n_i` is scaled by the same factor as the home's, so that at
    /// the home pose the angles are exactly 0.
    inv_rod: [f64; LEGS],
}

impl Home {
    /// The directions of `robot`'s rods at the home pose `env.home` (in the robot's
    /// convention), by its checked inverse kinematics. An error when a leg cannot reach
    /// the home pose or would leave its stroke there, naming the pose and the leg.
    pub fn new(robot: &Robot, env: &Envelopes) -> Result<Home> {
        let x = env.home;
        let g = PoseGeometry::at(robot, &x).map_err(|e| {
            Error::model(
                format!(
                    "joints.home: the home pose (X, Y, Z = {}, {}, {} m; a1, a2, a3 = {}°, {}°, {}°)",
                    x[0],
                    x[1],
                    x[2],
                    x[3].to_degrees(),
                    x[4].to_degrees(),
                    x[5].to_degrees()
                ),
                e,
            )
        })?;
        Ok(Home::of(robot.params(), &g))
    }

    /// The directions of the rods of `params` in the geometry `g` of the home pose.
    pub fn of(params: &Params, g: &PoseGeometry) -> Home {
        let inv_rod: [f64; LEGS] = core::array::from_fn(|i| 1.0 / params.rod[i]);
        let slider: [Vector3<f64>; LEGS] = core::array::from_fn(|i| (g.c[i] - g.a[i]) * inv_rod[i]);
        Home {
            slider,
            platform: core::array::from_fn(|i| g.rotation.tr_mul(&slider[i])),
            inv_rod,
        }
    }
}

/// Leg `i`'s joint angle pairs `(y, x)`, proportional to `(sin β, cos β)`: the slider
/// joint's `|n × n_h|, n·n_h` and the platform joint's `|Rᵀn × R_hᵀn_h|, Rᵀn·R_hᵀn_h`, with
/// `n = (C_i − A_i)/ρ_i`. The angle is `atan2(y, x)`, accurate near 0 and 180°, where
/// `acos` of the normalised dot product loses half the digits.
#[inline(always)]
fn joint_pairs(home: &Home, g: &PoseGeometry, i: usize) -> [(f64, f64); 2] {
    let n = (g.c[i] - g.a[i]) * home.inv_rod[i];
    let m = g.rotation.tr_mul(&n);
    let s = &home.slider[i];
    let p = &home.platform[i];
    [(n.cross(s).norm(), n.dot(s)), (m.cross(p).norm(), m.dot(p))]
}

/// Every leg's joint angles at one pose (degrees): `(β_s,i, β_p,i)`, the slider joint's
/// `angle(n_i, n_i(x_h))` and the platform joint's `angle(Rᵀn_i, R_hᵀn_i(x_h))`
/// (docs/model.md section 11), `n_i = (C_i − A_i)/ρ_i`.
pub fn joint_angles(home: &Home, g: &PoseGeometry) -> [(f64, f64); LEGS] {
    core::array::from_fn(|i| {
        let [(ys, xs), (yp, xp)] = joint_pairs(home, g, i);
        (ys.atan2(xs).to_degrees(), yp.atan2(xp).to_degrees())
    })
}

/// Whether the angle of `(y1, x1)` exceeds that of `(y2, x2)`, both `y ≥ 0` (angles in
/// `[0, π]`, lengths arbitrary), without computing either: `sin(β1 − β2) > 0`, or the
/// angles differ by π or not at all and `cos β1 < cos β2`.
#[inline(always)]
fn wider((y1, x1): (f64, f64), (y2, x2): (f64, f64)) -> bool {
    let s = y1 * x2 - x1 * y2;
    s > 0.0 || (s == 0.0 && x1 * y2.hypot(x2) < x2 * y1.hypot(x1))
}

/// The largest angle of one kind of joint, with its leg and time.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct JointAngle {
    /// The angle (degrees).
    pub value_deg: f64,
    /// The leg, 1–6.
    pub leg: usize,
    /// When it first occurs (s); none at a single pose.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub t_s: Option<f64>,
}

/// The running maximum of a joint's angle: its `(y, x)` pair ([`joint_pairs`]), the leg
/// (1-based) and the time.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Widest {
    pair: (f64, f64),
    /// `|pair|²`, what [`Turns`] compares with.
    norm_sq: f64,
    leg: usize,
    t: Option<f64>,
}

impl Widest {
    /// Nothing compared yet (`leg == 0`): the first sample's angle is always taken.
    const NONE: Widest = Widest {
        pair: (0.0, 1.0),
        norm_sq: 1.0,
        leg: 0,
        t: None,
    };

    fn angle(&self) -> JointAngle {
        JointAngle {
            value_deg: self.pair.0.atan2(self.pair.1).to_degrees(),
            leg: self.leg,
            t_s: self.t,
        }
    }
}

/// The clearances of a run, each with its pair and time (`guide_guide` without).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Clearances {
    /// Between the guides ([`guide_guide`]).
    #[serde(rename = "guide_guide_m")]
    pub guide_guide: Clearance,
    /// Between the sliders ([`slider_slider`]).
    #[serde(rename = "slider_slider_m")]
    pub slider_slider: Clearance,
    /// Between the rods ([`rod_rod`]).
    #[serde(rename = "rod_rod_m")]
    pub rod_rod: Clearance,
    /// Between a rod and another leg's guide ([`rod_guide`]).
    #[serde(rename = "rod_guide_m")]
    pub rod_guide: Clearance,
}

/// Which parts a clearance is between.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ClearanceKind {
    /// Two guides.
    GuideGuide,
    /// Two sliders.
    SliderSlider,
    /// Two rods.
    RodRod,
    /// A rod (the pair's first leg) and a guide (its second).
    RodGuide,
}

impl ClearanceKind {
    /// The two parts in words: `guides 1 and 2`, `rod 2 and guide 3`.
    pub fn parts(self, [i, j]: [usize; 2]) -> String {
        match self {
            ClearanceKind::GuideGuide => format!("guides {i} and {j}"),
            ClearanceKind::SliderSlider => format!("sliders {i} and {j}"),
            ClearanceKind::RodRod => format!("rods {i} and {j}"),
            ClearanceKind::RodGuide => format!("rod {i} and guide {j}"),
        }
    }
}

impl Clearances {
    /// The smallest of the four and its kind; on ties the first in the order guide–guide,
    /// slider–slider, rod–rod, rod–guide.
    pub fn smallest(&self) -> (ClearanceKind, Clearance) {
        [
            (ClearanceKind::GuideGuide, self.guide_guide),
            (ClearanceKind::SliderSlider, self.slider_slider),
            (ClearanceKind::RodRod, self.rod_rod),
            (ClearanceKind::RodGuide, self.rod_guide),
        ]
        .into_iter()
        .reduce(|best, c| {
            if c.1.value_m < best.1.value_m {
                c
            } else {
                best
            }
        })
        .expect("four clearances")
    }
}

/// The geometry checks of a run (docs/model.md section 11): each clearance's minimum with
/// its pair and time, the smallest of them, the largest joint angles with leg and time,
/// and the verdicts. Serialised with the keys `clearances` (`guide_guide_m`,
/// `slider_slider_m`, `rod_rod_m`, `rod_guide_m`, each `{value_m, pair, t_s}`),
/// `min_clearance_m`, `interferes`, `max_slider_joint_angle_deg` and
/// `max_platform_joint_angle_deg` (each `{value_deg, leg, t_s}`), `joint_limit_exceeded`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct GeometryReport {
    /// Each clearance's minimum.
    pub clearances: Clearances,
    /// The smallest of the four clearances (m).
    pub min_clearance_m: f64,
    /// Whether the design interferes: `min_clearance_m < 0`.
    pub interferes: bool,
    /// The largest slider joint angle `β_s`.
    pub max_slider_joint_angle_deg: JointAngle,
    /// The largest platform joint angle `β_p`.
    pub max_platform_joint_angle_deg: JointAngle,
    /// Whether some joint angle exceeds `β_max`.
    pub joint_limit_exceeded: bool,
    /// `β_max` (degrees), for [`GeometryReport::reason`].
    #[serde(skip)]
    pub max_joint_angle_limit_deg: f64,
}

/// `v` rounded to `decimals` with the trailing zeros dropped (`-0.004`, `0.41`), or in
/// scientific notation when it rounds to zero but is not.
pub(crate) fn short(v: f64, decimals: usize) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let s = format!("{v:.decimals$}");
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        s
    };
    if v != 0.0 && s.trim_start_matches('-') == "0" {
        format!("{v:.1e}")
    } else {
        s
    }
}

/// ` at t = 0.41 s`, or nothing without a time.
fn at_time(t: Option<f64>) -> String {
    t.map(|t| format!(" at t = {} s", short(t, 3)))
        .unwrap_or_default()
}

impl GeometryReport {
    /// Why the design is infeasible, in the order docs/model.md section 13 checks (the
    /// joint angles, then the clearances), or `None` when it is not:
    /// `joint limit: leg 4 slider joint 93.2° > 90° at t = 0.41 s` (the wider of the two
    /// kinds of joint where both exceed it), or
    /// `interference: rods 2 and 3, clearance -0.004 m at t = 0.41 s` (the smallest
    /// clearance; clearances to 0.1 mm, times to 1 ms, angles to 0.1°).
    pub fn reason(&self) -> Option<String> {
        if self.joint_limit_exceeded {
            let (s, p) = (
                &self.max_slider_joint_angle_deg,
                &self.max_platform_joint_angle_deg,
            );
            let (kind, a) = if p.value_deg > s.value_deg {
                ("platform", p)
            } else {
                ("slider", s)
            };
            return Some(format!(
                "joint limit: leg {} {kind} joint {:.1}° > {}°{}",
                a.leg,
                a.value_deg,
                self.max_joint_angle_limit_deg,
                at_time(a.t_s)
            ));
        }
        if self.interferes {
            let (kind, c) = self.clearances.smallest();
            return Some(format!(
                "interference: {}, clearance {} m{}",
                kind.parts(c.pair),
                short(c.value_m, 4),
                at_time(c.t_s)
            ));
        }
        None
    }
}

impl fmt::Display for GeometryReport {
    /// The reason ([`GeometryReport::reason`]) of an infeasible design, else the margins:
    /// `geometry: clearance 0.0987 m, slider joints up to 10.4°, platform joints up to 13.5°`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.reason() {
            Some(r) => f.write_str(&r),
            None => write!(
                f,
                "geometry: clearance {} m, slider joints up to {:.1}°, platform joints up to {:.1}°",
                short(self.min_clearance_m, 4),
                self.max_slider_joint_angle_deg.value_deg,
                self.max_platform_joint_angle_deg.value_deg
            ),
        }
    }
}

/// How far a computed distance may lie below the true one by rounding, with room to
/// spare (m): a pair is skipped only when its bound clears the minimum by this much.
fn rounding_margin(v: f64) -> f64 {
    1e-9 + 1e-12 * v.abs()
}

/// The pairs `k` (bit `k`) whose `bound[k] − drift[k]`, a lower bound of their distance
/// now, is below `limit`: those that can be a new minimum. Branch-free over the 15.
#[inline(always)]
fn below(bound: &[f64; PAIRS.len()], drift: &[f64; PAIRS.len()], limit: f64) -> u32 {
    let mut out = 0;
    for k in 0..PAIRS.len() {
        out |= u32::from(bound[k] - drift[k] < limit) << k;
    }
    out
}

/// The rods' ends of a sample: the sliders `A_i` and the platform joints `C_i`.
type RodEnds = ([Vector3<f64>; LEGS], [Vector3<f64>; LEGS]);

/// What lets [`GeometryTracker`] skip the segment distances that cannot be a new minimum.
/// When the endpoints of two segments each move by at most `δ₁`, `δ₂`, so does every point
/// of each (a point is a convex combination of the endpoints), and their distance changes by
/// at most `δ₁ + δ₂`. So each rod accumulates a bound of how far it has moved
/// (`drift`: the sum over the samples of its larger endpoint displacement), each pair keeps
/// its distance (or clearance) when it was last computed plus the drifts then, and the
/// pair's distance now is at least that less the drifts now. The sliders are the rods'
/// ends, so the same drifts bound their motion. Along a run the rods move little from
/// sample to sample, so most pairs stay well clear of the minimum for many samples and are
/// skipped; the minima are the same as with every pair computed (a pair is skipped only
/// when it cannot be below the minimum, with a margin for rounding, [`rounding_margin`];
/// computing a pair that could have been skipped changes nothing either).
#[derive(Clone, Debug, PartialEq)]
struct Skip {
    /// The previous sample's sliders and platform joints (none before the first).
    last: Option<RodEnds>,
    /// Per rod, the bound of how far it has moved since the first sample (m).
    drift: [f64; LEGS],
    /// Per pair of rods (in [`PAIRS`]' order), the clearance when last computed plus both
    /// drifts then (m); −∞ until computed.
    rod_rod_clear: [f64; PAIRS.len()],
    /// Per rod and guide, the clearance when last computed plus the rod's drift then (m);
    /// −∞ until computed, ∞ for a rod and its own guide (never compared).
    rod_guide_clear: [[f64; LEGS]; LEGS],
    /// Per pair (in [`PAIRS`]' order), the sum of the two rods' drifts now (m).
    pair_drift: [f64; PAIRS.len()],
    /// Per pair of sliders (in [`PAIRS`]' order), the distance between their centres when
    /// last computed plus both rods' drifts then (m); −∞ until computed. A slider is a
    /// rod's end, so it moves by no more than its rod's drift.
    slider_slider: [f64; PAIRS.len()],
    /// The distance between the centres of the pair of sliders of the slider–slider
    /// minimum (m, its square root as [`slider_slider`] takes it), ∞ before the first.
    slider_best: f64,
    /// The previous sample's rotation (the identity before the first).
    last_rotation: Matrix3<f64>,
}

impl Skip {
    const NONE: Skip = Skip {
        last: None,
        drift: [0.0; LEGS],
        rod_rod_clear: [f64::NEG_INFINITY; PAIRS.len()],
        rod_guide_clear: {
            let mut out = [[f64::NEG_INFINITY; LEGS]; LEGS];
            let mut i = 0;
            while i < LEGS {
                out[i][i] = f64::INFINITY;
                i += 1;
            }
            out
        },
        pair_drift: [0.0; PAIRS.len()],
        slider_slider: [f64::NEG_INFINITY; PAIRS.len()],
        slider_best: f64::INFINITY,
        last_rotation: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
    };

    /// Adds the displacements of the rods from the previous sample to `g`, and returns
    /// them (each rod's larger endpoint displacement, m) with `‖R − R_prev‖_F`, the
    /// Frobenius norm of the rotation's change (zeros at the first sample).
    #[inline(always)]
    fn moved_to(&mut self, g: &PoseGeometry) -> ([f64; LEGS], f64) {
        let mut step = [0.0; LEGS];
        let mut rotated = 0.0;
        if let Some((a, c)) = &self.last {
            for i in 0..LEGS {
                let da = (g.a[i] - a[i]).norm_squared();
                let dc = (g.c[i] - c[i]).norm_squared();
                step[i] = da.max(dc).sqrt();
                self.drift[i] += step[i];
            }
            rotated = (g.rotation - self.last_rotation).norm();
            for (k, [i, j]) in PAIRS.into_iter().enumerate() {
                self.pair_drift[k] = self.drift[i] + self.drift[j];
            }
        }
        self.last = Some((g.a, g.c));
        self.last_rotation = g.rotation;
        (step, rotated)
    }
}

/// How far below the largest angle so far (rad) a joint angle must provably stay for
/// [`Turns`] to skip it; far above every rounding error of the angles, the bounds and
/// their sums (each below 1e-14 rad along any run shorter than 10⁵ s at 1 ms).
const ANGLE_MARGIN: f64 = 1e-9;

/// What lets [`GeometryTracker`] skip the joint angles that cannot be a new largest one.
///
/// A joint angle is the angle between a rod direction and a fixed home direction: `n_i`
/// and `n_i(x_h)` for the slider joint, `Rᵀn_i` and `R_hᵀn_i(x_h)` for the platform joint.
/// By the triangle inequality for angles between directions, between two samples the
/// angle changes by at most the angle the direction turned through, and over several
/// samples by at most the sum of the turns of each step. So each joint keeps a *slack*:
/// when its angle `β` is computed, the largest angle so far `β*` less `β` less
/// [`ANGLE_MARGIN`]; every sample takes the step's turn bound off it; while it stays
/// positive, the joint's angle is at least the margin below `β*` (and `β*` never
/// decreases), so [`wider`] would not take it and it is skipped. [`wider`]'s test of two
/// angles in `[0, π]` that differ by more than rounding gives their exact order: where
/// `β₁ < β₂` its sine `y₁x₂ − x₁y₂` is negative beyond rounding, or, with `β₂ − β₁` within
/// rounding of π, `x₁ > 0 > x₂` makes it ≤ 0 exactly and the tie test false. So a skipped
/// joint is one that would not have changed the largest angle, its leg or time.
///
/// The turn of a step: the rod vector `v = C_i − A_i` changes by at most `d = |ΔA_i| +
/// |ΔC_i| ≤ 2·step_i`, and a vector `v` turns by at most `asin(d/|v|)` when moved by `d`
/// (the widest angle a ball of radius `d` about `v` subtends at the origin); for
/// `d/|v| ≤ ½`, `asin(d/|v|) ≤ 1.0472·d/|v|`. With `|v| ≥ 0.99·ρ_i` (checked each sample:
/// the inverse kinematics makes it `ρ_i`) the slider joint's turn is at most
/// `1.05·d/(0.99·ρ_i)`; otherwise it counts as unbounded (the joint is computed). The
/// platform direction `Rᵀv` turns by at most that plus the rotation angle `φ` of the step
/// (`Rᵀv` against `R_prevᵀv_prev`: first `v` turns, then a rotation by `φ` turns any
/// direction by at most `φ`), and `‖R − R_prev‖_F = 2√2·sin(φ/2)`, so for
/// `‖ΔR‖_F ≤ √2`, `φ ≤ 2·1.0472·‖ΔR‖_F/(2√2) ≤ 0.75·‖ΔR‖_F`. Each bound is inflated by a
/// relative 1e-9 and an absolute 1e-15 rad, more than the rounding of its computation and
/// of its subtraction from a slack below 4.
#[derive(Clone, Debug, PartialEq)]
struct Turns {
    /// Per leg, `(0.99·ρ_i)²`: the smallest `|v|²` the turn bound holds for.
    min_len_sq: [f64; LEGS],
    /// Per leg, `0.5·0.99·ρ_i`: the largest `d` it holds for.
    max_d: [f64; LEGS],
    /// Per leg, `1.05/(0.99·ρ_i)`, inflated.
    per_m: [f64; LEGS],
    /// Per leg, the slider joint's and the platform joint's slack (rad); −∞ until computed.
    slack: [[f64; LEGS]; 2],
}

impl Turns {
    fn new(params: &Params) -> Turns {
        let rho = |i: usize| 0.99 * params.rod[i];
        Turns {
            min_len_sq: core::array::from_fn(|i| rho(i) * rho(i)),
            max_d: core::array::from_fn(|i| 0.5 * rho(i)),
            per_m: core::array::from_fn(|i| 1.05 / rho(i) * (1.0 + 1e-9)),
            slack: [[f64::NEG_INFINITY; LEGS]; 2],
        }
    }

    /// The rotation angle bound of a step whose rotation changed by `rotated` (rad).
    #[inline(always)]
    fn rotation(rotated: f64) -> f64 {
        if rotated <= core::f64::consts::SQRT_2 {
            0.75 * (1.0 + 1e-9) * rotated + 1e-15
        } else {
            f64::INFINITY
        }
    }

    /// The turn bound of rod `i`'s direction over a step that moved its ends by at most
    /// `step` each, `v` its vector now (rad).
    #[inline(always)]
    fn rod(&self, i: usize, step: f64, v: &Vector3<f64>) -> f64 {
        let d = 2.0 * step;
        if v.norm_squared() >= self.min_len_sq[i] && d <= self.max_d[i] {
            self.per_m[i] * d + 1e-15
        } else {
            f64::INFINITY
        }
    }
}

/// A sample's rods as segments for the distance computation ([`PoseGeometry::rods`]),
/// each prepared when a pair first needs it: most samples skip every pair of some rods.
/// A rod prepared here is the same, to the bit, as one prepared up front.
struct Rods<'a> {
    g: &'a PoseGeometry,
    rods: [Option<Prepared>; LEGS],
}

impl<'a> Rods<'a> {
    #[inline(always)]
    fn new(g: &'a PoseGeometry) -> Rods<'a> {
        Rods {
            g,
            rods: [None; LEGS],
        }
    }

    /// Rod `i` (0-based).
    #[inline(always)]
    fn get(&mut self, i: usize) -> Prepared {
        let g = self.g;
        *self.rods[i].get_or_insert_with(|| Prepared::from_origin(g.a[i], g.c[i] - g.a[i]))
    }

    /// The squared distance and closest parameters of rods `i` and `j`, as
    /// `rods[i].closest(&rods[j])`.
    #[inline(always)]
    fn pair(&mut self, i: usize, j: usize) -> (f64, f64, f64) {
        let (p, q) = (self.get(i), self.get(j));
        p.closest(&q)
    }
}

/// The geometry checks over the samples of a run, fed one by one in time order
/// ([`GeometryTracker::add`], or [`GeometryTracker::add_joints`] and
/// [`GeometryTracker::add_evaluation`] with the rotation and platform joints the generated
/// evaluation computed): the minimum of each clearance with its pair and time and the
/// largest joint angles with leg and time. Nothing is allocated. A sample costs the legs'
/// points (and through [`GeometryTracker::add`] the rotation), the rods' displacements,
/// and of the 15 slider–slider
/// point distances, 15 rod–rod and 30 rod–guide segment distances and 12 joint angles (no
/// trigonometry beyond the rotation's) only those that can be a new minimum or maximum: a
/// pair that was, when last computed, farther from the minimum than the rods have moved
/// since is skipped (exactly, see [`Skip`]), and so is a joint whose angle was, when last
/// computed, further below the largest than its rod can have turned since ([`Turns`]); a
/// rod is prepared as a segment only when one of its pairs is computed. So along a run
/// most samples compute few of them. The results are those of
/// [`slider_slider`], [`rod_rod`], [`rod_guide`] and [`joint_angles`] at every sample, to
/// the bit.
#[derive(Clone, Debug, PartialEq)]
pub struct GeometryTracker {
    robot: Robot,
    env: Envelopes,
    home: Home,
    guides: [Prepared; LEGS],
    guide_guide: Clearance,
    slider_slider: Clearance,
    rod_rod: Clearance,
    rod_guide: Clearance,
    slider_joint: Widest,
    platform_joint: Widest,
    samples: usize,
    skip: Skip,
    turns: Turns,
}

impl GeometryTracker {
    /// A tracker for `robot` with the envelopes `env` (validated, [`Envelopes::validate`]),
    /// the rods' home directions computed at `env.home` ([`Home::new`]: an error when the
    /// home pose is not reachable or outside the strokes) and the guide–guide clearance.
    pub fn new(robot: &Robot, env: &Envelopes) -> Result<GeometryTracker> {
        env.validate()?;
        let home = Home::new(robot, env)?;
        let p = robot.params();
        Ok(GeometryTracker {
            robot: *robot,
            env: *env,
            home,
            guides: core::array::from_fn(|i| Prepared::new(&guide(p, i))),
            guide_guide: guide_guide(p, env),
            slider_slider: Clearance::NONE,
            rod_rod: Clearance::NONE,
            rod_guide: Clearance::NONE,
            slider_joint: Widest::NONE,
            platform_joint: Widest::NONE,
            samples: 0,
            skip: Skip::NONE,
            turns: Turns::new(p),
        })
    }

    /// The home directions the joint angles are measured from.
    pub fn home(&self) -> &Home {
        &self.home
    }

    /// How many samples were added.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// Adds the sample at time `t` (s; NaN for a pose without one, e.g. of a static grid)
    /// with pose `x` (m, rad, the robot's convention) and actuator positions `q` (m), the
    /// inverse kinematics' at `x` as the run computed them. Both must be finite.
    #[inline]
    pub fn add(&mut self, t: f64, q: &[f64; LEGS], x: &[f64; 6]) {
        debug_assert!(q.iter().chain(x).all(|v| v.is_finite()));
        let g = PoseGeometry::new(self.robot.params(), self.robot.convention(), q, x);
        self.add_geometry(t, &g);
    }

    /// [`GeometryTracker::add`] of a sample whose rotation `R` and platform joints relative
    /// to P, `s_i = R(c_i − p)`, the generated evaluation computed
    /// ([`PoseGeometry::from_joints`]): no trigonometry. What a run's samples and a study's
    /// evaluations are tracked with.
    #[inline]
    pub fn add_joints(
        &mut self,
        t: f64,
        q: &[f64; LEGS],
        x: &[f64; 6],
        rotation: &Matrix3<f64>,
        joints: &[Vector3<f64>; LEGS],
    ) {
        debug_assert!(q.iter().chain(x).all(|v| v.is_finite()));
        let g = PoseGeometry::from_joints(self.robot.params(), q, x, rotation, joints);
        self.add_geometry(t, &g);
    }

    /// [`GeometryTracker::add_joints`] of the evaluation `e` at pose `x`
    /// ([`PoseGeometry::of_evaluation`]).
    #[inline]
    pub fn add_evaluation(&mut self, t: f64, x: &[f64; 6], e: &Evaluation) {
        self.add_joints(t, &e.q.into(), x, &e.rotation, &e.joints);
    }

    /// [`GeometryTracker::add`] of a sample whose legs are already computed.
    #[inline]
    pub fn add_geometry(&mut self, t: f64, g: &PoseGeometry) {
        let t = t.is_finite().then_some(t);
        let (step, rotated) = self.skip.moved_to(g);
        self.add_slider_slider(t, g);
        let mut rods = Rods::new(g);
        self.add_rod_rod(t, &mut rods);
        self.add_rod_guide(t, &mut rods);
        // The joint angles of joint_pairs, leg by leg, each skipped while its slack shows
        // it cannot be wider (see Turns).
        let phi = Turns::rotation(rotated);
        let home = &self.home;
        // Bit i: leg i's slider joint is computed; bit 6 + i: its platform joint. The two
        // kinds keep separate maxima, each taken leg by leg in order.
        let mut left = 0u32;
        for i in 0..LEGS {
            let turn = self.turns.rod(i, step[i], &(g.c[i] - g.a[i]));
            let [slider_slack, platform_slack] = &mut self.turns.slack;
            slider_slack[i] -= turn;
            platform_slack[i] -= turn + phi;
            left |= u32::from(slider_slack[i] <= 0.0) << i;
            left |= u32::from(platform_slack[i] <= 0.0) << (LEGS + i);
        }
        while left != 0 {
            let b = left.trailing_zeros() as usize;
            left &= left - 1;
            let i = b % LEGS;
            let n = (g.c[i] - g.a[i]) * home.inv_rod[i];
            if b < LEGS {
                let s = &home.slider[i];
                let pair = (n.cross(s).norm(), n.dot(s));
                self.turns.slack[0][i] = Self::widen(&mut self.slider_joint, pair, i, t);
            } else {
                let m = g.rotation.tr_mul(&n);
                let p = &home.platform[i];
                let pair = (m.cross(p).norm(), m.dot(p));
                self.turns.slack[1][i] = Self::widen(&mut self.platform_joint, pair, i, t);
            }
        }
        self.samples += 1;
    }

    /// The rod pairs of a sample at time `t` into the rod–rod minimum, in [`PAIRS`]' order
    /// (so the first pair on ties, as [`rod_rod`]), skipping those that cannot be below it.
    /// Leg `i`'s joint angle `pair` at time `t` into the largest so far, `best`; returns the
    /// joint's new slack ([`Turns`]).
    ///
    /// The slack is a lower bound of `β* − β` less the margin, without trigonometry: with
    /// `S = y*·x − x*·y = |p*||p|·sin(β* − β)` for the pairs `p* = (y*, x*)` of the largest
    /// angle and `p = (y, x)` of this one, `β* − β ≥ sin(β* − β) = S/(|p*||p|)` when
    /// `S > 0` (then `β* − β ∈ (0, π)`); when `S ≤ 0` the slack is negative either way and
    /// the joint is computed again at the next sample.
    #[inline(always)]
    fn widen(best: &mut Widest, pair: (f64, f64), i: usize, t: Option<f64>) -> f64 {
        let norm_sq = pair.0 * pair.0 + pair.1 * pair.1;
        if best.leg == 0 || wider(pair, best.pair) {
            *best = Widest {
                pair,
                norm_sq,
                leg: i + 1,
                t,
            };
            return -ANGLE_MARGIN;
        }
        let s = best.pair.0 * pair.1 - best.pair.1 * pair.0;
        s / (best.norm_sq * norm_sq).sqrt() - ANGLE_MARGIN
    }

    /// The slider pairs of a sample at time `t` into the slider–slider minimum, skipping
    /// those that cannot be below it. [`slider_slider`] takes the pair of the smallest
    /// squared distance (the first on ties) and the square root of that less `2·r_s`,
    /// kept when below the minimum so far; here the same over the pairs not skipped. A
    /// pair is skipped only when its distance is provably above the minimum's centre
    /// distance `m` (its bound, the distance when computed less the drifts since, clears
    /// `m` by the rounding margin), so its squared distance, had it been computed, would
    /// exceed `m²` as computed, and its clearance, `√ − 2·r_s` being non-decreasing, could
    /// not be below the minimum. Then the sample's result is unchanged: either its
    /// smallest pair is not skipped, and is found first among the pairs not skipped (a
    /// skipped pair cannot tie it, being above `m²`, unless the sample's minimum is itself
    /// above `m²` and changes nothing), or it is skipped, and the sample changes nothing
    /// either way.
    #[inline(always)]
    fn add_slider_slider(&mut self, t: Option<f64>, g: &PoseGeometry) {
        let drifts = &self.skip.pair_drift;
        let m = self.skip.slider_best;
        let limit = m + rounding_margin(m);
        let (mut best, mut at) = (f64::INFINITY, usize::MAX);
        let mut left = below(&self.skip.slider_slider, drifts, limit);
        while left != 0 {
            let k = left.trailing_zeros() as usize;
            left &= left - 1;
            let [i, j] = PAIRS[k];
            let sq = (g.a[i] - g.a[j]).norm_squared();
            self.skip.slider_slider[k] = sq.sqrt() + drifts[k];
            if sq < best {
                (best, at) = (sq, k);
            }
        }
        if at == usize::MAX {
            return;
        }
        let dist = best.sqrt();
        let value_m = dist - 2.0 * self.env.slider_radius;
        if value_m < self.slider_slider.value_m {
            let [i, j] = PAIRS[at];
            self.slider_slider = Clearance {
                value_m,
                pair: [i + 1, j + 1],
                t_s: t,
            };
            self.skip.slider_best = dist;
        }
    }

    #[inline(always)]
    fn add_rod_rod(&mut self, t: Option<f64>, rods: &mut Rods) {
        let (d, drifts) = (&self.env.rod_diameter, &self.skip.pair_drift);
        let best = &mut self.rod_rod;
        // The pairs that can be below the minimum as it was before this sample (a pair
        // computed although the minimum fell in between changes nothing).
        let limit = best.value_m + rounding_margin(best.value_m);
        let mut left = below(&self.skip.rod_rod_clear, drifts, limit);
        while left != 0 {
            let k = left.trailing_zeros() as usize;
            left &= left - 1;
            let [i, j] = PAIRS[k];
            let r = 0.5 * (d[i] + d[j]);
            let dist = rods.pair(i, j).0.sqrt();
            self.skip.rod_rod_clear[k] = dist - r + drifts[k];
            if dist - r < best.value_m {
                *best = Clearance {
                    value_m: dist - r,
                    pair: [i + 1, j + 1],
                    t_s: t,
                };
            }
        }
    }

    /// The rod–guide pairs of a sample at time `t` into their minimum, rod by rod and guide
    /// by guide (as [`rod_guide`]), skipping those that cannot be below it.
    #[inline(always)]
    fn add_rod_guide(&mut self, t: Option<f64>, rods: &mut Rods) {
        let best = &mut self.rod_guide;
        let drift = &self.skip.drift;
        let limit = best.value_m + rounding_margin(best.value_m);
        // Bit `6·i + j`: rod i and guide j can be below the minimum as it was before this
        // sample (a rod and its own guide never: their bound is ∞).
        let mut left = 0u64;
        for (i, row) in self.skip.rod_guide_clear.iter().enumerate() {
            for (j, bound) in row.iter().enumerate() {
                left |= u64::from(*bound - drift[i] < limit) << (LEGS * i + j);
            }
        }
        while left != 0 {
            let b = left.trailing_zeros() as usize;
            left &= left - 1;
            let (i, j) = (b / LEGS, b % LEGS);
            let r = 0.5 * self.env.rod_diameter[i] + self.env.guide_radius;
            let dist = rods.get(i).closest(&self.guides[j]).0.sqrt();
            self.skip.rod_guide_clear[i][j] = dist - r + drift[i];
            if dist - r < best.value_m {
                *best = Clearance {
                    value_m: dist - r,
                    pair: [i + 1, j + 1],
                    t_s: t,
                };
            }
        }
    }

    /// Takes in the samples of `later`, a tracker of the same robot and envelopes fed the
    /// samples that follow this one's (a run's chunks tracked in parallel, merged in time
    /// order): the result is that of one tracker fed all the samples.
    pub fn merge(&mut self, later: &GeometryTracker) {
        if later.slider_slider.value_m < self.slider_slider.value_m {
            self.skip.slider_best = later.skip.slider_best;
        }
        for (mine, theirs) in [
            (&mut self.slider_slider, later.slider_slider),
            (&mut self.rod_rod, later.rod_rod),
            (&mut self.rod_guide, later.rod_guide),
        ] {
            if theirs.value_m < mine.value_m {
                *mine = theirs;
            }
        }
        for (mine, theirs) in [
            (&mut self.slider_joint, later.slider_joint),
            (&mut self.platform_joint, later.platform_joint),
        ] {
            if theirs.leg != 0 && (mine.leg == 0 || wider(theirs.pair, mine.pair)) {
                *mine = theirs;
            }
        }
        self.samples += later.samples;
    }

    /// The report of the samples added so far, `None` before the first.
    pub fn report(&self) -> Option<GeometryReport> {
        if self.samples == 0 {
            return None;
        }
        let clearances = Clearances {
            guide_guide: self.guide_guide,
            slider_slider: self.slider_slider,
            rod_rod: self.rod_rod,
            rod_guide: self.rod_guide,
        };
        let min_clearance_m = clearances.smallest().1.value_m;
        let slider = self.slider_joint.angle();
        let platform = self.platform_joint.angle();
        let limit = self.env.max_joint_angle_deg;
        Some(GeometryReport {
            clearances,
            min_clearance_m,
            interferes: min_clearance_m < 0.0,
            max_slider_joint_angle_deg: slider,
            max_platform_joint_angle_deg: platform,
            joint_limit_exceeded: slider.value_deg > limit || platform.value_deg > limit,
            max_joint_angle_limit_deg: limit,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pairs_are_the_fifteen_in_order() {
        assert_eq!(PAIRS[0], [0, 1]);
        assert_eq!(PAIRS[4], [0, 5]);
        assert_eq!(PAIRS[5], [1, 2]);
        assert_eq!(PAIRS[14], [4, 5]);
        assert!(PAIRS.windows(2).all(|w| w[0] < w[1]));
    }

    #[test]
    fn wider_orders_angles_like_atan2() {
        let mut rng = pgk_testkit::Rng::new(11);
        let mut pairs: Vec<(f64, f64)> = (0..400)
            .map(|_| {
                let b = rng.range(0.0, core::f64::consts::PI);
                let len = rng.range(0.1, 10.0);
                (len * b.sin().abs(), len * b.cos())
            })
            .collect();
        // The ends of the range: 0 and π, at different lengths.
        pairs.extend([(0.0, 2.0), (0.0, -3.0), (0.0, 0.5), (0.0, -0.25)]);
        for &a in &pairs {
            for &b in &pairs {
                let (ta, tb) = (a.0.atan2(a.1), b.0.atan2(b.1));
                if (ta - tb).abs() > 1e-12 {
                    assert_eq!(wider(a, b), ta > tb, "{a:?} {b:?}");
                }
            }
        }
        assert!(wider((0.0, -1.0), (0.0, 1.0)));
        assert!(!wider((0.0, 1.0), (0.0, -1.0)));
        assert!(!wider((0.0, 1.0), (0.0, 5.0)));
    }

    #[test]
    fn short_numbers() {
        assert_eq!(short(-0.004, 4), "-0.004");
        assert_eq!(short(0.41, 3), "0.41");
        assert_eq!(short(2.0, 3), "2");
        assert_eq!(short(0.0, 3), "0");
        assert_eq!(short(-0.00001234, 4), "-1.2e-5");
        assert_eq!(short(0.01234567, 4), "0.0123");
    }
}
