//! The paper's test motions (docs/model.md section 6): a path for the tool point P, a
//! rest-to-rest motion law `s(t)` from 0 to 1 along it, the orientation held at zero
//! (`rpy` convention), and a cutting force opposing the feed.
//!
//! Everything is exact: the path's derivatives and the law's `s`, `ṡ`, `s̈` are closed
//! forms, so `ẋ = P'(s)·ṡ` and `ẍ = P''(s)·ṡ² + P'(s)·s̈` carry no discretisation error.

use std::f64::consts::PI;

use nalgebra::{Vector3, Vector6};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// A rest-to-rest motion law `s(τ)`, `τ = t/T ∈ [0, 1]`, with `s(0) = 0`, `s(1) = 1` and
/// `ṡ(0) = ṡ(1) = 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Law {
    /// `s = 10τ³ − 15τ⁴ + 6τ⁵` (the paper's law): zero velocity and acceleration at both
    /// ends.
    Quintic,
    /// `s = τ − sin(2πτ)/(2π)`: zero velocity and acceleration at both ends.
    Cycloidal,
    /// Trapezoidal velocity: constant acceleration for the fraction `ramp` of T, constant
    /// velocity, then constant deceleration for the same fraction (`1e-6 ≤ ramp ≤ ½`). The
    /// acceleration jumps at the phase boundaries; at a boundary the later phase's value
    /// is used.
    Trapezoidal {
        /// Fraction of T spent accelerating (and again decelerating); default ⅓.
        ramp: f64,
    },
}

impl Law {
    /// `(s, ds/dτ, d²s/dτ²)` at `τ ∈ [0, 1]` (clamped), dimensionless.
    #[inline]
    pub fn normalized(&self, tau: f64) -> [f64; 3] {
        let t = tau.clamp(0.0, 1.0);
        match *self {
            Law::Quintic => {
                let (t2, t3) = (t * t, t * t * t);
                [
                    t3 * (10.0 - 15.0 * t + 6.0 * t2),
                    30.0 * t2 * (1.0 - 2.0 * t + t2),
                    60.0 * t * (1.0 - 3.0 * t + 2.0 * t2),
                ]
            }
            Law::Cycloidal => {
                let w = 2.0 * PI * t;
                [t - w.sin() / (2.0 * PI), 1.0 - w.cos(), 2.0 * PI * w.sin()]
            }
            Law::Trapezoidal { ramp: a } => {
                let v = 1.0 / (1.0 - a);
                let acc = v / a;
                if t < a {
                    [0.5 * acc * t * t, acc * t, acc]
                } else if t < 1.0 - a {
                    [v * (t - 0.5 * a), v, 0.0]
                } else {
                    let r = 1.0 - t;
                    [1.0 - 0.5 * acc * r * r, acc * r, -acc]
                }
            }
        }
    }

    /// `(s, ṡ, s̈)` at time `t` of a motion of duration `period` (s): `ṡ` in 1/s, `s̈` in
    /// 1/s².
    pub fn at(&self, t: f64, period: f64) -> [f64; 3] {
        self.at_fraction(t / period, period)
    }

    /// `(s, ṡ, s̈)` at `τ = t/T`, for a motion of duration `period` (s).
    #[inline]
    pub fn at_fraction(&self, tau: f64, period: f64) -> [f64; 3] {
        let [s, ds, dds] = self.normalized(tau);
        [s, ds / period, dds / (period * period)]
    }

    /// The law's name: `quintic`, `cycloidal` or `trapezoidal`.
    pub fn name(&self) -> &'static str {
        match self {
            Law::Quintic => "quintic",
            Law::Cycloidal => "cycloidal",
            Law::Trapezoidal { .. } => "trapezoidal",
        }
    }
}

/// The geometric path `P(s)`, `s ∈ [0, 1]`, of the tool point P in OXYZ (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Path {
    /// `P = start + s·length·w` with the unit direction `w` (docs/model.md section 6).
    Rectilinear {
        /// `P_start` (m).
        start: Vector3<f64>,
        /// Unit direction `w`.
        direction: Vector3<f64>,
        /// Travel `ΔS` (m), > 0.
        length: f64,
    },
    /// Half a turn about OZ: `P = (r cos πs, r sin πs, z_start + (z_stop − z_start)·s)`.
    Curvilinear {
        /// Radius `r` (m), > 0 unless the rise is non-zero.
        radius: f64,
        /// `Z_start` (m).
        z_start: f64,
        /// `Z_stop` (m).
        z_stop: f64,
    },
}

impl Path {
    /// `(P, dP/ds, d²P/ds²)` at `s` (m).
    #[inline]
    pub fn point(&self, s: f64) -> [Vector3<f64>; 3] {
        match *self {
            Path::Rectilinear {
                start,
                direction,
                length,
            } => [
                start + direction * (s * length),
                direction * length,
                Vector3::zeros(),
            ],
            Path::Curvilinear {
                radius,
                z_start,
                z_stop,
            } => {
                let (sin, cos) = (PI * s).sin_cos();
                let rise = z_stop - z_start;
                [
                    Vector3::new(radius * cos, radius * sin, z_start + rise * s),
                    Vector3::new(-radius * PI * sin, radius * PI * cos, rise),
                    Vector3::new(-radius * PI * PI * cos, -radius * PI * PI * sin, 0.0),
                ]
            }
        }
    }

    /// The unit tangent `t̂ = P'(s)/|P'(s)|` of the geometric path at a point where
    /// `dP/ds` is `d`: the direction of travel, defined also where the motion is at rest.
    #[inline]
    pub fn tangent(d: Vector3<f64>) -> Vector3<f64> {
        d / d.norm()
    }

    /// `rectilinear` or `curvilinear`.
    pub fn name(&self) -> &'static str {
        match self {
            Path::Rectilinear { .. } => "rectilinear",
            Path::Curvilinear { .. } => "curvilinear",
        }
    }
}

/// One instant of a motion (or of a trajectory, [`crate::trajectory`]): the pose, its
/// rates and the wrench on P.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State {
    /// Time `t` (s).
    pub t: f64,
    /// `(s, ṡ, s̈)` of the law (1, 1/s, 1/s²); for a trajectory, which has no law, the
    /// fraction `(t − t_0)/(t_{n−1} − t_0)` of its duration, its rate and 0.
    pub s: [f64; 3],
    /// Pose `x = (X, Y, Z, α, β, γ)` (m, rad), `rpy` convention.
    pub x: Vector6<f64>,
    /// `ẋ` (m/s, rad/s).
    pub xd: Vector6<f64>,
    /// `ẍ` (m/s², rad/s²).
    pub xdd: Vector6<f64>,
    /// The external wrench `(F, N)` at P in OXYZ (N, N·m; docs/model.md section 4): for
    /// a test motion `F = −F_c·t̂`, `N = 0`; for a trajectory, its columns `w1 … w6`.
    pub wrench: Vector6<f64>,
}

/// A test motion: path, law, duration, sampling and cutting force. The orientation is
/// held at zero in the `rpy` convention (docs/model.md section 6).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion {
    /// The path of P.
    pub path: Path,
    /// The motion law.
    pub law: Law,
    /// Duration `T` (s), in `[MIN_PERIOD, MAX_PERIOD]`.
    pub period: f64,
    /// Number of equally spaced samples from `t = 0` to `t = T`, both included (≥ 2).
    pub samples: usize,
    /// Cutting force magnitude `F_c` (N), in `[0, MAX_CUTTING_FORCE]`.
    pub cutting_force: f64,
}

impl Motion {
    /// Checks the motion's numbers.
    pub fn validate(&self) -> Result<()> {
        let bad = |key: &'static str, message: String| Err(Error::Motion { key, message });
        if !(MIN_PERIOD..=MAX_PERIOD).contains(&self.period) {
            return bad(
                "period",
                format!(
                    "must be in [{MIN_PERIOD:e}, {MAX_PERIOD:e}] s, got {}",
                    compact(self.period)
                ),
            );
        }
        if self.samples < 2 {
            return bad(
                "samples",
                format!("must be ≥ 2 (both ends are sampled), got {}", self.samples),
            );
        }
        if self.samples > MAX_SAMPLES {
            return bad(
                "samples",
                format!("must be ≤ {MAX_SAMPLES}, got {}", self.samples),
            );
        }
        if !(0.0..=MAX_CUTTING_FORCE).contains(&self.cutting_force) {
            return bad(
                "cutting-force",
                format!(
                    "must be in [0, {}] N, got {}",
                    compact(MAX_CUTTING_FORCE),
                    compact(self.cutting_force)
                ),
            );
        }
        if let Law::Trapezoidal { ramp } = self.law {
            if !(MIN_RAMP..=0.5).contains(&ramp) {
                return bad(
                    "ramp",
                    format!("must be in [{MIN_RAMP:e}, 0.5], got {}", compact(ramp)),
                );
            }
        }
        match self.path {
            Path::Rectilinear {
                start,
                direction,
                length,
            } => {
                if start.iter().any(|v| !v.is_finite()) {
                    return bad("start", "must be finite".into());
                }
                if (direction.norm() - 1.0).abs().is_nan()
                    || (direction.norm() - 1.0).abs() >= 1e-12
                {
                    return bad("alpha-deg", "the direction must be a unit vector".into());
                }
                if !(length.is_finite() && length > 0.0) {
                    return bad(
                        "length",
                        format!("must be > 0 (m), got {}", compact(length)),
                    );
                }
            }
            Path::Curvilinear {
                radius,
                z_start,
                z_stop,
            } => {
                if !(radius.is_finite() && radius >= 0.0) {
                    return bad(
                        "radius",
                        format!("must be ≥ 0 (m), got {}", compact(radius)),
                    );
                }
                if !z_start.is_finite() {
                    return bad(
                        "height",
                        format!("must be finite, got {}", compact(z_start)),
                    );
                }
                if !z_stop.is_finite() {
                    return bad(
                        "rise",
                        format!(
                            "the stop height Z_start + rise must be finite, got {}",
                            compact(z_stop)
                        ),
                    );
                }
                if radius == 0.0 && z_start == z_stop {
                    return bad(
                        "radius",
                        "the path has zero length (radius 0 and no rise)".into(),
                    );
                }
            }
        }
        // Finite numbers can still overflow on the way (a very short period): the laws'
        // extremes lie on this grid or at the trapezoidal ramp's ends.
        let mut probes: Vec<f64> = (0..=100).map(|k| f64::from(k) / 100.0).collect();
        if let Law::Trapezoidal { ramp } = self.law {
            probes.extend([ramp, 1.0 - ramp]);
        }
        for tau in probes {
            let st = self.state_at_fraction(tau);
            let all = st.x.iter().chain(&st.xd).chain(&st.xdd).chain(&st.wrench);
            if !all.into_iter().all(|v| v.is_finite()) {
                return bad(
                    "period",
                    format!(
                        "the motion is too fast to compute: velocities or accelerations \
                         overflow at t = {} s (T = {} s)",
                        compact(tau * self.period),
                        compact(self.period)
                    ),
                );
            }
        }
        Ok(())
    }

    /// `τ_k = k/(N − 1)` for the N samples; the last is exactly 1.
    pub fn fractions(&self) -> Vec<f64> {
        (0..self.samples.max(2)).map(|k| self.fraction(k)).collect()
    }

    /// Sample `k`'s `τ_k = k/(N − 1)`; from the last sample on, exactly 1.
    #[inline]
    pub fn fraction(&self, k: usize) -> f64 {
        let n = self.samples.max(2);
        if k >= n - 1 {
            1.0
        } else {
            k as f64 / (n - 1) as f64
        }
    }

    /// The state at `τ = t/T ∈ [0, 1]`.
    #[inline]
    pub fn state_at_fraction(&self, tau: f64) -> State {
        let [s, sd, sdd] = self.law.at_fraction(tau, self.period);
        let [p, dp, ddp] = self.path.point(s);
        let v = dp * sd;
        let a = ddp * (sd * sd) + dp * sdd;
        let f = -Path::tangent(dp) * self.cutting_force;
        State {
            t: if tau >= 1.0 {
                self.period
            } else {
                tau * self.period
            },
            s: [s, sd, sdd],
            x: Vector6::new(p.x, p.y, p.z, 0.0, 0.0, 0.0),
            xd: Vector6::new(v.x, v.y, v.z, 0.0, 0.0, 0.0),
            xdd: Vector6::new(a.x, a.y, a.z, 0.0, 0.0, 0.0),
            wrench: Vector6::new(f.x, f.y, f.z, 0.0, 0.0, 0.0),
        }
    }

    /// The state at time `t` (s), clamped to `[0, T]`.
    pub fn state(&self, t: f64) -> State {
        self.state_at_fraction(t / self.period)
    }

    /// Every sample's state, in time order.
    pub fn states(&self) -> Vec<State> {
        self.fractions()
            .into_iter()
            .map(|tau| self.state_at_fraction(tau))
            .collect()
    }
}

/// Path shape for [`MotionConfig`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum PathKind {
    /// A straight line parallel to XY at angle α to X.
    Rectilinear,
    /// Half a turn about OZ with a rise.
    Curvilinear,
}

/// Motion law for [`MotionConfig`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum LawKind {
    /// 10τ³ − 15τ⁴ + 6τ⁵ (the paper's law).
    Quintic,
    /// τ − sin(2πτ)/(2π).
    Cycloidal,
    /// Trapezoidal velocity (ramps of `ramp`·T).
    Trapezoidal,
}

/// How a replacement guide tilt λ is laid on the six legs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum TiltPattern {
    /// λ on every leg (the paper's Fig. 5–6): every guide leans the same way round the
    /// base, so paired legs push against each other.
    Uniform,
    /// `+λ, −λ` on each pair of neighbouring legs (1–2, 3–4, 5–6): each pair's guides
    /// mirror each other about the pair's mid-plane.
    Mirrored,
}

impl TiltPattern {
    /// Both patterns.
    pub const ALL: [TiltPattern; 2] = [TiltPattern::Uniform, TiltPattern::Mirrored];

    /// The lower-case name, as in a motion file and on the command line.
    pub const fn name(self) -> &'static str {
        match self {
            TiltPattern::Uniform => "uniform",
            TiltPattern::Mirrored => "mirrored",
        }
    }

    /// The tilt of each leg (degrees) for `lambda_deg`.
    pub fn tilts_deg(self, lambda_deg: f64) -> [f64; 6] {
        match self {
            TiltPattern::Uniform => [lambda_deg; 6],
            TiltPattern::Mirrored => {
                core::array::from_fn(|i| if i % 2 == 0 { lambda_deg } else { -lambda_deg })
            }
        }
    }
}

impl PathKind {
    /// Every path shape.
    pub const ALL: [PathKind; 2] = [PathKind::Rectilinear, PathKind::Curvilinear];

    /// The lower-case name, as in a motion file and on the command line.
    pub const fn name(self) -> &'static str {
        match self {
            PathKind::Rectilinear => "rectilinear",
            PathKind::Curvilinear => "curvilinear",
        }
    }
}

impl LawKind {
    /// Every motion law.
    pub const ALL: [LawKind; 3] = [LawKind::Quintic, LawKind::Cycloidal, LawKind::Trapezoidal];

    /// The lower-case name, as in a motion file and on the command line.
    pub const fn name(self) -> &'static str {
        match self {
            LawKind::Quintic => "quintic",
            LawKind::Cycloidal => "cycloidal",
            LawKind::Trapezoidal => "trapezoidal",
        }
    }
}

/// Every parameter of docs/model.md section 6, each optional (unset means the default): the
/// keys of a motion TOML file, and what `pgk simulate`'s flags fill in (same names, with
/// `-` for `_`; flags override the file).
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MotionConfig {
    /// A label for the outputs [default: `PATH, LAW, T = PERIOD s`].
    pub label: Option<String>,
    /// Path of P: a straight line or half a turn about OZ [default: rectilinear].
    pub path: Option<PathKind>,
    /// Motion law s(t) [default: quintic].
    pub law: Option<LawKind>,
    /// Trapezoidal law only: fraction of T spent accelerating, and again decelerating,
    /// in [1e-6, 0.5] [default: 0.3333…].
    pub ramp: Option<f64>,
    /// Duration T of the motion (s), in [1e-3, 1e6] [default: 20].
    pub period: Option<f64>,
    /// Number of equally spaced samples from t = 0 to t = T, both ends included
    /// [default: 401].
    pub samples: Option<usize>,
    /// Cutting force F_c (N), applied at P against the direction of travel, in [0, 1e9]
    /// [default: 50].
    pub cutting_force: Option<f64>,
    /// Height Z_p of the path (m): the rectilinear path's Z and the curvilinear path's
    /// Z_start; not with `start`, whose Z is then the height [default: 0.3].
    pub height: Option<f64>,
    /// Rectilinear: angle α of the direction w to the X axis (degrees) [default: 30].
    pub alpha_deg: Option<f64>,
    /// Rectilinear: travel ΔS (m) [default: 0.2].
    pub length: Option<f64>,
    /// Rectilinear: start point X,Y,Z of P (m) [default: centred on OZ,
    /// (−ΔS/2·cos α, −ΔS/2·sin α, Z_p)]. Exactly three numbers in a file.
    #[serde(default, deserialize_with = "three_numbers")]
    pub start: Option<[f64; 3]>,
    /// Curvilinear: radius r of the half turn about OZ (m) [default: 0.1].
    pub radius: Option<f64>,
    /// Curvilinear: rise Z_stop − Z_start over the half turn (m) [default: 0.05].
    pub rise: Option<f64>,
    /// Guide tilt λ of every leg (degrees), replacing the robot file's `guide.tilt_deg`
    /// [default: the robot's].
    pub tilt_deg: Option<f64>,
    /// How `tilt_deg` is laid on the legs (only with `tilt_deg`) [default: uniform].
    pub tilt_pattern: Option<TiltPattern>,
    /// The tolerance on the deflection of P under the cutting force (m, docs/model.md
    /// section 12): a run whose largest deflection exceeds it fails, like a stroke
    /// violation [default: none].
    pub max_deflection_m: Option<f64>,
}

/// `x` for a label: the shortest decimal that reads back as `x` between 1e-3 and 1e6,
/// scientific notation outside (`1e300`, not three hundred digits).
pub fn compact(x: f64) -> String {
    if x == 0.0 {
        "0".to_owned()
    } else if (1e-3..1e6).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// The interval a motion value must lie in, and its unit.
#[derive(Clone, Copy)]
struct Range {
    /// Lower end.
    lo: f64,
    /// Whether `lo` itself is allowed (`[lo, hi]`, else `(lo, hi]`).
    closed: bool,
    /// Upper end, allowed.
    hi: f64,
    /// `m` or `°`.
    unit: &'static str,
}

impl Range {
    /// Positions within ±[`MAX_EXTENT`] (m).
    const POSITION: Range = Range {
        lo: -MAX_EXTENT,
        closed: true,
        hi: MAX_EXTENT,
        unit: "m",
    };
    /// Angles within ±[`MAX_ANGLE_DEG`] (degrees).
    const ANGLE: Range = Range {
        lo: -MAX_ANGLE_DEG,
        closed: true,
        hi: MAX_ANGLE_DEG,
        unit: "°",
    };

    /// Why `v` is not in the range, in words with the unit, or `None` when it is.
    fn refuses(self, v: f64) -> Option<String> {
        let above_lo = if self.closed {
            v >= self.lo
        } else {
            v > self.lo
        };
        if above_lo && v <= self.hi {
            return None; // false for NaN
        }
        let unit = match self.unit {
            "°" => "°".to_owned(),
            u => format!(" {u}"),
        };
        let finite = if v.is_finite() {
            ""
        } else {
            "a finite number "
        };
        Some(format!(
            "must be {finite}in {}{}, {}]{unit}, got {}",
            if self.closed { "[" } else { "(" },
            compact(self.lo),
            compact(self.hi),
            compact(v)
        ))
    }
}

/// Largest magnitude of a motion's positions and lengths (`height`, `start`, `length`,
/// `radius`, `rise`; m): a thousand kilometres, far beyond any parallel robot's reach, so
/// a larger value is a typo. It is refused by name here, where it would otherwise overflow
/// inside the model (`1e308` squared) and fail at sample 0 as a leg that cannot reach.
pub const MAX_EXTENT: f64 = 1e6;
/// Shortest duration `T` of a motion (s): a millisecond. Over the default path a motion
/// that short already accelerates at about 10⁵ g; far shorter ones (`1e-100`) give forces
/// of hundreds of digits, so they are a typo rather than a motion.
pub const MIN_PERIOD: f64 = 1e-3;
/// Longest duration `T` of a motion (s): about eleven days, so that a typo (`1e300`) is
/// refused rather than tabulated.
pub const MAX_PERIOD: f64 = 1e6;
/// Largest cutting force `F_c` (N): a million times a machining force, so a larger value
/// is a typo; the actuator forces it gives stay numbers a table can print.
pub const MAX_CUTTING_FORCE: f64 = 1e9;
/// Largest magnitude of a motion's angles (`alpha_deg`, `tilt_deg`; degrees): one turn.
/// A larger angle names a direction a smaller one names too, and far beyond it (`1e17`)
/// no digit of the direction is left.
pub const MAX_ANGLE_DEG: f64 = 360.0;
/// Longest label (characters): it titles the plots and rows of the tables.
pub const MAX_LABEL_CHARS: usize = 200;
/// Default duration T (s).
pub const DEFAULT_PERIOD: f64 = 20.0;
/// Largest number of samples a motion may have: every sample is kept in memory (576
/// bytes each) and streamed to the CSV (about 1.1 kB a line), so at this bound a run takes
/// 0.6 GB of memory, 1.1 GB of CSV and about 15 s on the 2-core development machine
/// (`/usr/bin/time -v pgk simulate --samples 1000000`), instead of letting a typo exhaust
/// the machine.
pub const MAX_SAMPLES: usize = 1_000_000;
/// Default number of samples.
pub const DEFAULT_SAMPLES: usize = 401;
/// Default cutting force F_c (N).
pub const DEFAULT_CUTTING_FORCE: f64 = 50.0;
/// Default height Z_p (m).
pub const DEFAULT_HEIGHT: f64 = 0.3;
/// Default rectilinear direction α (degrees).
pub const DEFAULT_ALPHA_DEG: f64 = 30.0;
/// Default rectilinear travel ΔS (m).
pub const DEFAULT_LENGTH: f64 = 0.2;
/// Default curvilinear radius r (m).
pub const DEFAULT_RADIUS: f64 = 0.1;
/// Default curvilinear rise Z_stop − Z_start (m).
pub const DEFAULT_RISE: f64 = 0.05;
/// Shortest trapezoidal ramp fraction accepted: the peak of `d²s/dτ²` is about `1/ramp`,
/// so shorter ramps are a typo rather than a motion (and `1e-320` would overflow).
pub const MIN_RAMP: f64 = 1e-6;
/// Default trapezoidal ramp fraction.
pub const DEFAULT_RAMP: f64 = 1.0 / 3.0;

impl MotionConfig {
    /// Reads a motion TOML file (keys as the fields of [`MotionConfig`]).
    pub fn load(path: &std::path::Path) -> Result<MotionConfig> {
        let text = crate::tomlio::read(path)?;
        MotionConfig::parse(&text, &path.display().to_string())
    }

    /// Parses and validates a motion file: a value it sets that no motion can have is an
    /// error naming the file and the key. Whether each value does something
    /// ([`MotionConfig::check_combination`]) and the values it leaves unset are checked
    /// where the motion is made, after flags are merged in: `radius` in a file is
    /// refused only if the path is not made curvilinear by a flag.
    pub fn load_checked(path: &std::path::Path) -> Result<MotionConfig> {
        let config = MotionConfig::load(path)?;
        match config
            .check_values()
            .and_then(|()| config.build().validate())
        {
            Err(Error::Motion { key, message }) => Err(Error::Key {
                file: path.display().to_string(),
                line: None,
                key: key.replace('-', "_"),
                leg: None,
                message,
            }),
            Err(e) => Err(e),
            Ok(()) => Ok(config),
        }
    }

    /// Parses the text of a motion file; `file` names it in errors.
    pub fn parse(text: &str, file: &str) -> Result<MotionConfig> {
        crate::tomlio::parse(text, file, &[])
    }

    /// The motion file of `self` (only the keys that are set; strings escaped as TOML
    /// requires), which [`MotionConfig::parse`] reads back as `self`.
    pub fn to_toml(&self) -> String {
        // Serialising a struct of numbers, strings and enums into TOML cannot fail.
        toml::to_string(self).unwrap_or_default()
    }

    /// `self` with every value the motion uses set explicitly (the defaults filled in),
    /// so that a file of it reproduces the motion whatever the defaults become.
    pub fn resolved(&self) -> MotionConfig {
        let path = self.path.unwrap_or(PathKind::Rectilinear);
        let law = self.law.unwrap_or(LawKind::Quintic);
        let rect = path == PathKind::Rectilinear;
        let curv = path == PathKind::Curvilinear;
        MotionConfig {
            label: self.label.clone(),
            path: Some(path),
            law: Some(law),
            ramp: (law == LawKind::Trapezoidal).then(|| self.ramp.unwrap_or(DEFAULT_RAMP)),
            period: Some(self.period.unwrap_or(DEFAULT_PERIOD)),
            samples: Some(self.samples.unwrap_or(DEFAULT_SAMPLES)),
            cutting_force: Some(self.cutting_force.unwrap_or(DEFAULT_CUTTING_FORCE)),
            // A start point gives the rectilinear path its height.
            height: (curv || self.start.is_none()).then(|| self.height.unwrap_or(DEFAULT_HEIGHT)),
            alpha_deg: rect.then(|| self.alpha_deg.unwrap_or(DEFAULT_ALPHA_DEG)),
            length: rect.then(|| self.length.unwrap_or(DEFAULT_LENGTH)),
            start: if rect { self.start } else { None },
            radius: curv.then(|| self.radius.unwrap_or(DEFAULT_RADIUS)),
            rise: curv.then(|| self.rise.unwrap_or(DEFAULT_RISE)),
            tilt_deg: self.tilt_deg,
            tilt_pattern: self
                .tilt_deg
                .map(|_| self.tilt_pattern.unwrap_or(TiltPattern::Uniform)),
            max_deflection_m: self.max_deflection_m,
        }
    }

    /// `self` with every value set in `over` replaced by `over`'s.
    pub fn overridden_by(self, over: MotionConfig) -> MotionConfig {
        MotionConfig {
            label: over.label.or(self.label),
            path: over.path.or(self.path),
            law: over.law.or(self.law),
            ramp: over.ramp.or(self.ramp),
            period: over.period.or(self.period),
            samples: over.samples.or(self.samples),
            cutting_force: over.cutting_force.or(self.cutting_force),
            height: over.height.or(self.height),
            alpha_deg: over.alpha_deg.or(self.alpha_deg),
            length: over.length.or(self.length),
            start: over.start.or(self.start),
            radius: over.radius.or(self.radius),
            rise: over.rise.or(self.rise),
            tilt_deg: over.tilt_deg.or(self.tilt_deg),
            tilt_pattern: over.tilt_pattern.or(self.tilt_pattern),
            max_deflection_m: over.max_deflection_m.or(self.max_deflection_m),
        }
    }

    /// The motion, with defaults for unset values, validated: each value set is checked
    /// on its own first ([`MotionConfig::check_values`]), then that it does something in
    /// this motion ([`MotionConfig::check_combination`]), then the motion as a whole
    /// ([`Motion::validate`]). Every refusal names the parameter at fault.
    pub fn motion(&self) -> Result<Motion> {
        self.check_values()?;
        self.check_combination()?;
        let motion = self.build();
        motion.validate()?;
        Ok(motion)
    }

    /// The motion with defaults for unset values, unchecked (a value that does nothing
    /// in it is left out).
    fn build(&self) -> Motion {
        let height = self.height.unwrap_or(DEFAULT_HEIGHT);
        let law = match self.law.unwrap_or(LawKind::Quintic) {
            LawKind::Quintic => Law::Quintic,
            LawKind::Cycloidal => Law::Cycloidal,
            LawKind::Trapezoidal => Law::Trapezoidal {
                ramp: self.ramp.unwrap_or(DEFAULT_RAMP),
            },
        };
        let path = match self.path.unwrap_or(PathKind::Rectilinear) {
            PathKind::Rectilinear => {
                let alpha = self.alpha_deg.unwrap_or(DEFAULT_ALPHA_DEG).to_radians();
                let length = self.length.unwrap_or(DEFAULT_LENGTH);
                let direction = Vector3::new(alpha.cos(), alpha.sin(), 0.0);
                let start = match self.start {
                    Some([x, y, z]) => Vector3::new(x, y, z),
                    None => {
                        let c = direction * (-0.5 * length);
                        Vector3::new(c.x, c.y, height)
                    }
                };
                Path::Rectilinear {
                    start,
                    direction,
                    length,
                }
            }
            PathKind::Curvilinear => Path::Curvilinear {
                radius: self.radius.unwrap_or(DEFAULT_RADIUS),
                z_start: height,
                z_stop: height + self.rise.unwrap_or(DEFAULT_RISE),
            },
        };
        Motion {
            path,
            law,
            period: self.period.unwrap_or(DEFAULT_PERIOD),
            samples: self.samples.unwrap_or(DEFAULT_SAMPLES),
            cutting_force: self.cutting_force.unwrap_or(DEFAULT_CUTTING_FORCE),
        }
    }

    /// Checks each value that is set on its own: finite, and in its range. Positions and
    /// lengths lie within ±[`MAX_EXTENT`] m and angles within ±[`MAX_ANGLE_DEG`]°; the
    /// ranges of `period`, `samples`, `cutting_force` and `ramp` are
    /// [`Motion::validate`]'s.
    pub fn check_values(&self) -> Result<()> {
        let bad = |key: &'static str, message: String| Err(Error::Motion { key, message });
        if let Some(l) = self
            .label
            .as_ref()
            .filter(|l| l.chars().count() > MAX_LABEL_CHARS)
        {
            return bad(
                "label",
                format!(
                    "longer than {MAX_LABEL_CHARS} characters ({}); it titles the plots",
                    l.chars().count()
                ),
            );
        }
        if let Some(c) = self
            .label
            .as_ref()
            .and_then(|l| l.chars().find(|c| c.is_control()))
        {
            return bad(
                "label",
                format!(
                    "contains a control character (U+{:04X}); a label goes into CSV cells, \
                     JSON, plot titles and one-line messages",
                    u32::from(c)
                ),
            );
        }
        let length = Range {
            lo: 0.0,
            closed: false,
            ..Range::POSITION
        };
        let radius = Range {
            lo: 0.0,
            ..Range::POSITION
        };
        let ranges = [
            ("height", self.height, Range::POSITION),
            ("alpha-deg", self.alpha_deg, Range::ANGLE),
            ("length", self.length, length),
            ("radius", self.radius, radius),
            ("rise", self.rise, Range::POSITION),
            ("tilt-deg", self.tilt_deg, Range::ANGLE),
        ];
        for (key, value, range) in ranges {
            if let Some(message) = value.and_then(|v| range.refuses(v)) {
                return bad(key, message);
            }
        }
        if let Some(start) = self.start {
            for (c, v) in ["X", "Y", "Z"].into_iter().zip(start) {
                if let Some(message) = Range::POSITION.refuses(v) {
                    return bad("start", format!("{c} {message}"));
                }
            }
        }
        Ok(())
    }

    /// Checks that every value set does something in this motion: `ramp` only with the
    /// trapezoidal law, `alpha_deg`, `length` and `start` only on the rectilinear path,
    /// `radius` and `rise` only on the curvilinear one, `height` not with `start` (whose Z
    /// is then the path's height), `tilt_pattern` only with `tilt_deg`. A value that
    /// would be ignored is refused, naming it, rather than silently dropped.
    pub fn check_combination(&self) -> Result<()> {
        let bad = |key: &'static str, message: String| Err(Error::Motion { key, message });
        let law = self.law.unwrap_or(LawKind::Quintic);
        if self.ramp.is_some() && law != LawKind::Trapezoidal {
            return bad(
                "ramp",
                format!(
                    "applies to the trapezoidal law only (the law is {})",
                    law.name()
                ),
            );
        }
        let path = self.path.unwrap_or(PathKind::Rectilinear);
        // Each path's own parameters, refused on the other path.
        let own = [
            ("alpha-deg", self.alpha_deg.is_some(), PathKind::Rectilinear),
            ("length", self.length.is_some(), PathKind::Rectilinear),
            ("start", self.start.is_some(), PathKind::Rectilinear),
            ("radius", self.radius.is_some(), PathKind::Curvilinear),
            ("rise", self.rise.is_some(), PathKind::Curvilinear),
        ];
        if let Some((key, _, of)) = own.into_iter().find(|&(_, set, of)| set && of != path) {
            return bad(
                key,
                format!(
                    "applies to the {} path only (the path is {})",
                    of.name(),
                    path.name()
                ),
            );
        }
        if path == PathKind::Rectilinear && self.start.is_some() && self.height.is_some() {
            return bad(
                "height",
                "does nothing with a start point given: the path runs at the start point's Z"
                    .into(),
            );
        }
        if let Some(d) = self.max_deflection_m
            && !(d > 0.0 && d.is_finite())
        {
            return bad(
                "max-deflection-m",
                format!("must be finite and > 0 (m), got {}", compact(d)),
            );
        }
        if self.tilt_pattern.is_some() && self.tilt_deg.is_none() {
            return bad(
                "tilt-pattern",
                "does nothing without a guide tilt λ to lay on the legs (tilt-deg)".into(),
            );
        }
        Ok(())
    }

    /// Whether the parameter named `key` (as in [`Error::Motion`]: `-` for `_`) is set.
    pub fn is_set(&self, key: &str) -> bool {
        match key {
            "label" => self.label.is_some(),
            "path" => self.path.is_some(),
            "law" => self.law.is_some(),
            "ramp" => self.ramp.is_some(),
            "period" => self.period.is_some(),
            "samples" => self.samples.is_some(),
            "cutting-force" => self.cutting_force.is_some(),
            "height" => self.height.is_some(),
            "alpha-deg" => self.alpha_deg.is_some(),
            "length" => self.length.is_some(),
            "start" => self.start.is_some(),
            "radius" => self.radius.is_some(),
            "rise" => self.rise.is_some(),
            "tilt-deg" => self.tilt_deg.is_some(),
            "tilt-pattern" => self.tilt_pattern.is_some(),
            "max-deflection-m" => self.max_deflection_m.is_some(),
            _ => false,
        }
    }

    /// The label: the configured one or a description of the run: path, law, T, the start
    /// height, F_c and, when set, the guide tilt.
    pub fn label_for(&self, m: &Motion) -> String {
        self.label.clone().unwrap_or_else(|| {
            let z = match m.path {
                Path::Rectilinear { start, .. } => start.z,
                Path::Curvilinear { z_start, .. } => z_start,
            };
            let mut label = format!(
                "{}, {}, T = {} s, Z = {} m, F_c = {} N",
                m.path.name(),
                m.law.name(),
                compact(m.period),
                compact(z),
                compact(m.cutting_force)
            );
            if let Some(t) = self.tilt_deg {
                let t = compact(t);
                match self.tilt_pattern.unwrap_or(TiltPattern::Uniform) {
                    TiltPattern::Uniform => label.push_str(&format!(", λ = {t}°")),
                    TiltPattern::Mirrored => label.push_str(&format!(", λ = ±{t}°")),
                }
            }
            label
        })
    }
}

/// `start` as written in a motion file: exactly three numbers (an array of any other
/// length is refused, not cut or padded).
fn three_numbers<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> std::result::Result<Option<[f64; 3]>, D::Error> {
    use serde::Deserialize as _;
    let v: Option<Vec<f64>> = Option::deserialize(d)?;
    v.map(|v| {
        <[f64; 3]>::try_from(v.as_slice())
            .map_err(|_| serde::de::Error::invalid_length(v.len(), &"three numbers X, Y, Z (m)"))
    })
    .transpose()
}
