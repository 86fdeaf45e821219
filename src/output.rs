//! What the commands write: a CSV of every sample, `summary.json` and a table on stdout.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use serde::Serialize;

use crate::error::{Error, Result};
use pgk_params::Params;
use pgk_sim::motion::{self, Law, Motion};
use pgk_sim::simulate::Run;
use pgk_sim::sizing::ActuatorSizing;
use pgk_sim::source::Source;
use pgk_sim::trajectory::Trajectory;

/// One run's summary (`summary.json`): the headline numbers, the sizing metrics of
/// every actuator (docs/model.md section 9) and the run's inputs.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunSummary {
    /// The run's label.
    pub label: String,
    /// `max |τ_i(t)|` over time and actuators (N).
    pub max_abs_force: f64,
    /// `min AFI_i(t)` over time and actuators (%).
    pub min_afi: f64,
    /// Whether any actuator's force exceeds its capacity for some time.
    pub saturated: bool,
    /// `min_t min_i AFI_i(t)` (%).
    pub all_actuator_min_afi_percent: f64,
    /// `min_t 1/cond₂(J)` of the rods' twist Jacobian.
    pub min_inverse_condition: f64,
    /// Legs 1–6 in order.
    pub actuators: Vec<ActuatorSummary>,
    /// The clearances and joint angles (docs/model.md section 11): `clearances`,
    /// `min_clearance_m`, `interferes`, `max_slider_joint_angle_deg`,
    /// `max_platform_joint_angle_deg`, `joint_limit_exceeded`.
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub geometry: Option<pgk_sim::clearance::GeometryReport>,
    /// The stiffness (docs/model.md section 12): `max_deflection_m` and
    /// `max_deflection_time_s`, `min_translational_stiffness_N_per_m` and
    /// `min_translational_stiffness_time_s`, and with a tolerance `max_deflection_limit_m`
    /// and `deflection_exceeds_limit`.
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub stiffness: Option<StiffnessSummary>,
    /// The motion or trajectory that was simulated.
    pub inputs: Inputs,
}

/// A run's stiffness as `summary.json` states it (docs/model.md section 12).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[allow(non_snake_case, reason = "the keys carry their units: `_N_per_m`")]
pub struct StiffnessSummary {
    /// The largest translational deflection of P under the run's wrench (m).
    pub max_deflection_m: f64,
    /// When it first occurs (s).
    pub max_deflection_time_s: Option<f64>,
    /// The smallest translational stiffness of P (N/m).
    pub min_translational_stiffness_N_per_m: f64,
    /// When it first occurs (s).
    pub min_translational_stiffness_time_s: Option<f64>,
    /// The task's tolerance on the deflection (m), when it gives one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_deflection_limit_m: Option<f64>,
    /// Whether the deflection exceeds the tolerance (only with one).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub deflection_exceeds_limit: Option<bool>,
}

impl StiffnessSummary {
    /// The summary of the report `k`.
    pub fn of(k: &pgk_sim::stiffness::StiffnessReport) -> StiffnessSummary {
        StiffnessSummary {
            max_deflection_m: k.max_deflection.value,
            max_deflection_time_s: k.max_deflection.t,
            min_translational_stiffness_N_per_m: k.min_translational_stiffness.value,
            min_translational_stiffness_time_s: k.min_translational_stiffness.t,
            max_deflection_limit_m: k.limit,
            deflection_exceeds_limit: k.limit.map(|_| k.exceeds_limit()),
        }
    }
}

/// What a run sampled, as its summary states it.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Inputs {
    /// A test motion.
    Motion(MotionSummary),
    /// A trajectory file.
    Trajectory(TrajectorySummary),
}

impl Inputs {
    /// The summary of `source`, run on a robot with parameters `p`.
    pub fn of(source: &Source, p: &Params) -> Inputs {
        match source {
            Source::Motion(m) => Inputs::Motion(MotionSummary::of(m, p)),
            Source::Trajectory(t) => Inputs::Trajectory(TrajectorySummary::of(t, p)),
        }
    }
}

/// The trajectory of a run (docs/model.md section 6.1): the file by its name and
/// content, and what was made of it.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[allow(non_snake_case, reason = "the keys carry their units: `start_s`")]
pub struct TrajectorySummary {
    /// The file's name (its last path component, the same on every machine).
    pub trajectory: String,
    /// SHA-256 (hex) of the file's bytes.
    pub sha256: String,
    /// Number of samples (data rows).
    pub samples: usize,
    /// The first sample's time (s), as written.
    pub start_s: f64,
    /// From the first sample to the last (s).
    pub duration_s: f64,
    /// Where ẋ and ẍ come from: `given` (the columns) or `not-a-knot cubic spline`.
    pub rates: &'static str,
    /// The wrench columns the file gives (`w1` … `w6`; the others are zero).
    pub wrench_columns: Vec<String>,
    /// Each guide's tilt λ_i from the vertical in the robot simulated (degrees).
    pub guide_tilt_deg: [f64; 6],
}

impl TrajectorySummary {
    /// The summary of `t`, run on a robot with parameters `p`.
    pub fn of(t: &Trajectory, p: &Params) -> TrajectorySummary {
        TrajectorySummary {
            trajectory: t.name.clone(),
            sha256: t.sha256_hex(),
            samples: t.len(),
            start_s: t.start(),
            duration_s: t.duration(),
            rates: t.rates.name(),
            wrench_columns: (1..=6)
                .filter(|i| t.wrench_columns[i - 1])
                .map(|i| format!("w{i}"))
                .collect(),
            guide_tilt_deg: tilts_deg(p),
        }
    }
}

/// One actuator's sizing metrics, SI units in the key names.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[allow(non_snake_case, reason = "the keys carry their units: `peak_force_N`")]
pub struct ActuatorSummary {
    /// 1…6.
    pub leg: usize,
    /// `max_t |τ_i|` (N).
    pub peak_force_N: f64,
    /// When (s).
    pub peak_force_time_s: f64,
    /// `sqrt((1/T)·∫ τ_i² dt)` (N).
    pub rms_force_N: f64,
    /// `max_t |q̇_i|` (m/s).
    pub peak_speed_m_s: f64,
    /// `max_t |τ_i·q̇_i|` (W).
    pub peak_power_W: f64,
    /// `∫ max(τ_i·q̇_i, 0) dt` (J).
    pub positive_work_J: f64,
    /// The capacity at the peak force's sample, `C_i(|q̇_i|)` there (N; docs/model.md
    /// section 9).
    pub capacity_N: f64,
    /// How long `|τ_i|` exceeds the capacity (s).
    pub time_over_capacity_s: f64,
    /// `min_t AFI_i` (%).
    pub min_afi_percent: f64,
    /// When (s).
    pub min_afi_time_s: f64,
    /// `min_t` distance from `q_i` to the nearer stroke limit (m).
    pub stroke_margin_m: f64,
    /// The rod's smallest axial force over the run (N, tension positive).
    pub rod_force_min_N: f64,
    /// The rod's largest axial force over the run (N, tension positive).
    pub rod_force_max_N: f64,
}

/// The motion of a run, as simulated (every default resolved).
#[derive(Clone, Debug, PartialEq, Serialize)]
#[allow(non_snake_case, reason = "the keys carry their units: `period_s`")]
pub struct MotionSummary {
    /// `rectilinear` or `curvilinear`.
    pub path: &'static str,
    /// Rectilinear: the start point of P (m, OXYZ).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub start_m: Option<[f64; 3]>,
    /// Rectilinear: the unit direction of travel.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub direction: Option<[f64; 3]>,
    /// Rectilinear: the travel (m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub length_m: Option<f64>,
    /// Curvilinear: the radius (m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub radius_m: Option<f64>,
    /// Curvilinear: the start and stop heights (m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub z_start_stop_m: Option<[f64; 2]>,
    /// `quintic`, `cycloidal` or `trapezoidal`.
    pub law: &'static str,
    /// Trapezoidal: the fraction of T spent accelerating.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ramp: Option<f64>,
    /// Duration T (s).
    pub period_s: f64,
    /// Number of samples.
    pub samples: usize,
    /// Cutting force F_c (N).
    pub cutting_force_N: f64,
    /// Each guide's tilt λ_i from the vertical in the robot simulated (degrees).
    pub guide_tilt_deg: [f64; 6],
}

impl MotionSummary {
    /// The summary of `m`, run on a robot with parameters `p`.
    pub fn of(m: &Motion, p: &Params) -> MotionSummary {
        let (mut start_m, mut direction, mut length_m, mut radius_m, mut z) =
            (None, None, None, None, None);
        match m.path {
            motion::Path::Rectilinear {
                start,
                direction: d,
                length,
            } => {
                start_m = Some(start.into());
                direction = Some(d.into());
                length_m = Some(length);
            }
            motion::Path::Curvilinear {
                radius,
                z_start,
                z_stop,
            } => {
                radius_m = Some(radius);
                z = Some([z_start, z_stop]);
            }
        }
        MotionSummary {
            path: m.path.name(),
            start_m,
            direction,
            length_m,
            radius_m,
            z_start_stop_m: z,
            law: m.law.name(),
            ramp: match m.law {
                Law::Trapezoidal { ramp } => Some(ramp),
                _ => None,
            },
            period_s: m.period,
            samples: m.samples,
            cutting_force_N: m.cutting_force,
            guide_tilt_deg: tilts_deg(p),
        }
    }
}

impl ActuatorSummary {
    /// The summary of one actuator's metrics.
    pub fn of(a: &ActuatorSizing) -> ActuatorSummary {
        ActuatorSummary {
            leg: a.leg,
            peak_force_N: a.peak_force,
            peak_force_time_s: a.peak_force_time,
            rms_force_N: a.rms_force,
            peak_speed_m_s: a.peak_speed,
            peak_power_W: a.peak_power,
            positive_work_J: a.positive_work,
            capacity_N: a.capacity,
            time_over_capacity_s: a.time_over_capacity,
            min_afi_percent: a.min_afi,
            min_afi_time_s: a.min_afi_time,
            stroke_margin_m: a.stroke_margin,
            rod_force_min_N: a.rod_force_min,
            rod_force_max_N: a.rod_force_max,
        }
    }
}

impl RunSummary {
    /// The summary of `run`.
    pub fn of(run: &Run) -> RunSummary {
        let z = &run.sizing;
        RunSummary {
            label: run.label.clone(),
            max_abs_force: run.max_abs_force().value,
            min_afi: run.min_afi().value,
            saturated: z.saturated,
            all_actuator_min_afi_percent: z.all_actuator_min_afi,
            min_inverse_condition: z.min_inverse_condition,
            actuators: z.actuators.iter().map(ActuatorSummary::of).collect(),
            geometry: run.geometry,
            stiffness: run.stiffness.as_ref().map(StiffnessSummary::of),
            inputs: Inputs::of(&run.motion, &run.params),
        }
    }
}

/// One line on the saturation of `run`, naming the worst actuator, or `None` when no
/// actuator exceeds its capacity.
pub fn saturation_warning(run: &Run) -> Option<String> {
    let over = run.sizing.saturating();
    let worst = over.first()?;
    let others = match over.len() - 1 {
        0 => String::new(),
        1 => " (and 1 more actuator)".to_owned(),
        n => format!(" (and {n} more actuators)"),
    };
    Some(format!(
        "{}: actuator {} exceeds its capacity of {} N for {:.4} s, peak {:.1} N at t = {:.4} s{others}",
        run.label,
        worst.leg,
        // To 0.1 N, without a trailing `.0`: `400`, `547.1`.
        decimal((worst.capacity * 10.0).round() / 10.0),
        worst.time_over_capacity,
        worst.peak_force,
        worst.peak_force_time
    ))
}

/// One line on the geometry of `run` when its parts collide or a joint exceeds its limit
/// (`LABEL: interference: rods 2 and 3, clearance -0.004 m at t = 0.41 s`), else `None`.
pub fn geometry_warning(run: &Run) -> Option<String> {
    let reason = run.geometry?.reason()?;
    Some(format!("{}: {reason}", run.label))
}

/// One line on the deflection of `run` when it exceeds the task's tolerance
/// (`LABEL: deflection: 12.3 µm > 10 µm (max_deflection_m = 1e-5) at t = 0.41 s`), else
/// `None`.
pub fn deflection_failure(run: &Run) -> Option<String> {
    let reason = run.stiffness?.reason()?;
    Some(format!("{}: {reason}", run.label))
}

/// One line on the stiffness of `runs`: the largest deflection of P and the smallest
/// translational stiffness, each with its time and, when there are several runs, the run
/// where it occurs (`None` when no run has its stiffness).
pub fn stiffness_summary(runs: &[&Run]) -> Option<String> {
    let with: Vec<(&Run, pgk_sim::stiffness::StiffnessReport)> = runs
        .iter()
        .filter_map(|r| Some((*r, r.stiffness?)))
        .collect();
    let (rd, d) = with.iter().copied().reduce(|a, b| {
        if b.1.max_deflection.value > a.1.max_deflection.value {
            b
        } else {
            a
        }
    })?;
    let (rk, k) = with.iter().copied().reduce(|a, b| {
        if b.1.min_translational_stiffness.value < a.1.min_translational_stiffness.value {
            b
        } else {
            a
        }
    })?;
    let of = |r: &Run| {
        if with.len() > 1 {
            format!(" ({})", r.label)
        } else {
            String::new()
        }
    };
    let at = |t: Option<f64>| {
        t.map(|t| format!(" at t = {} s", decimal((t * 1e3).round() / 1e3)))
            .unwrap_or_default()
    };
    Some(format!(
        "stiffness: largest deflection of P {} µm{}{}; smallest translational stiffness {:.3e} N/m{}{}",
        decimal((d.max_deflection.value * 1e7).round() / 10.0),
        at(d.max_deflection.t),
        of(rd),
        k.min_translational_stiffness.value,
        at(k.min_translational_stiffness.t),
        of(rk),
    ))
}

/// One line on the geometry of `runs`: the smallest clearance and the largest joint
/// angles, each with the run where it occurs when there are several (`None` when no run
/// has its geometry).
pub fn geometry_summary(runs: &[&Run]) -> Option<String> {
    let with: Vec<(&Run, pgk_sim::clearance::GeometryReport)> = runs
        .iter()
        .filter_map(|r| Some((*r, r.geometry?)))
        .collect();
    let worst = |value: &dyn Fn(&pgk_sim::clearance::GeometryReport) -> f64, lower: bool| {
        with.iter().copied().reduce(|a, b| {
            let (va, vb) = (value(&a.1), value(&b.1));
            if (lower && vb < va) || (!lower && vb > va) {
                b
            } else {
                a
            }
        })
    };
    let (rc, c) = worst(&|g| g.min_clearance_m, true)?;
    let (rs, s) = worst(&|g| g.max_slider_joint_angle_deg.value_deg, false)?;
    let (rp, p) = worst(&|g| g.max_platform_joint_angle_deg.value_deg, false)?;
    let of = |r: &Run| {
        if with.len() > 1 {
            format!(" ({})", r.label)
        } else {
            String::new()
        }
    };
    let (kind, pair) = c.clearances.smallest();
    Some(format!(
        "geometry: smallest clearance {} m, {}{}{}; largest joint angles: slider {:.1}° (leg {}){}, platform {:.1}° (leg {}){}",
        decimal((c.min_clearance_m * 1e4).round() / 1e4),
        kind.parts(pair.pair),
        pair.t_s
            .map(|t| format!(" at t = {} s", decimal((t * 1e3).round() / 1e3)))
            .unwrap_or_default(),
        of(rc),
        s.max_slider_joint_angle_deg.value_deg,
        s.max_slider_joint_angle_deg.leg,
        of(rs),
        p.max_platform_joint_angle_deg.value_deg,
        p.max_platform_joint_angle_deg.leg,
        of(rp),
    ))
}

/// The per-actuator sizing table of one run.
pub fn sizing_table(run: &Run) -> String {
    let mut s = format!(
        "{:>3}  {:>11}  {:>8}  {:>9}  {:>10}  {:>10}  {:>9}  {:>8}  {:>9}  {:>8}  {:>8}\n",
        "leg",
        "peak|τ| N",
        "at t s",
        "RMS τ N",
        "peak|q̇| m/s",
        "peak P W",
        "work+ J",
        "cap. N",
        "over s",
        "min AFI%",
        "stroke m"
    );
    for a in &run.sizing.actuators {
        let _ = writeln!(
            s,
            "{:>3}  {:>11}  {:>8}  {:>9}  {:>10}  {:>10}  {:>9}  {:>8}  {:>9}  {:>8}  {:>8}",
            a.leg,
            table_number(a.peak_force, 3),
            table_number(a.peak_force_time, 4),
            table_number(a.rms_force, 3),
            table_number(a.peak_speed, 4),
            table_number(a.peak_power, 3),
            table_number(a.positive_work, 3),
            table_number(a.capacity, 1),
            table_number(a.time_over_capacity, 4),
            table_number(a.min_afi, 2),
            table_number(a.stroke_margin, 4)
        );
    }
    let z = &run.sizing;
    let _ = writeln!(
        s,
        "saturated: {}; all-actuator min AFI {} %; min 1/cond(J) {}",
        if z.saturated { "yes" } else { "no" },
        table_number(z.all_actuator_min_afi, 2),
        table_number(z.min_inverse_condition, 4)
    );
    s
}

/// The CSV header (units in the column names; legs 1–6): the run, its parameters as
/// numbers, then the sample. For a trajectory `period_s` is its duration, `samples` its
/// rows, `cutting_force_N` empty (its wrench is in the sample's columns) and `start_Z_m`
/// the first sample's Z.
pub fn csv_header() -> String {
    let mut cols: Vec<String> = [
        "run",
        "period_s",
        "samples",
        "cutting_force_N",
        "start_Z_m",
        "tilt1_deg",
        "tilt2_deg",
        "tilt3_deg",
        "tilt4_deg",
        "tilt5_deg",
        "tilt6_deg",
        "sample",
        "t_s",
        "s",
        "sd_1_s",
        "sdd_1_s2",
        "X_m",
        "Y_m",
        "Z_m",
        "roll_rad",
        "pitch_rad",
        "yaw_rad",
        "Xd_m_s",
        "Yd_m_s",
        "Zd_m_s",
        "Xdd_m_s2",
        "Ydd_m_s2",
        "Zdd_m_s2",
        "Fx_N",
        "Fy_N",
        "Fz_N",
    ]
    .map(String::from)
    .to_vec();
    for (name, unit) in [
        ("q", "m"),
        ("qd", "m_s"),
        ("qdd", "m_s2"),
        ("tau", "N"),
        ("afi", "pct"),
        ("rod", "N"),
        ("cap", "N"),
    ] {
        cols.extend((1..=6).map(|i| format!("{name}{i}_{unit}")));
    }
    cols.extend(["deflection_m".to_owned(), "stiffness_N_per_m".to_owned()]);
    cols.join(",")
}

/// `s` as one CSV cell (RFC 4180): quoted, quotes doubled, when it holds a comma, a
/// quote or a line break (LF or CR).
pub fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_owned()
    }
}

/// Each guide's tilt λ_i from the vertical (degrees), signed as in the robot file: from
/// `u_i = (sin λ sin Δ, −sin λ cos Δ, cos λ)` with the base angle `Δ_i` of
/// `B_i = L_i (cos Δ, sin Δ, 0)` (docs/model.md section 2); unsigned where `L_i = 0`.
fn tilts_deg(p: &Params) -> [f64; 6] {
    core::array::from_fn(|i| {
        let (b, u) = (p.base[i], p.guide[i]);
        let r = b[0].hypot(b[1]);
        let sin = if r > 0.0 {
            (u[0] * b[1] - u[1] * b[0]) / r
        } else {
            u[0].hypot(u[1])
        };
        // As the user wrote it: 60, not 59.99999999999999 (the round trip through radians
        // and the guide's direction moves it by a few units in the last place).
        pgk_sim::points::snapped(sin.atan2(u[2]).to_degrees())
    })
}

/// `x` as the shortest text that reads back as the same `f64`: plain decimal notation
/// (`0.05`, not `5e-2`; `0`, not `-0`) for `1e-5 ≤ |x| < 1e16`, scientific notation
/// outside that range (`1e-300`, not 300 digits; `2.5e-17` for a rounding residue).
pub fn decimal(x: f64) -> String {
    let mut s = String::new();
    push_decimal(&mut s, x);
    s
}

/// `x` for a table on stdout: `digits` decimals for `1e-4 ≤ |x| < 1e7` (and 0),
/// scientific notation with `digits` decimals outside that range (`1.2e-7`, `3.5e9`),
/// never `-0` (a value that rounds to zero is `0`, whatever its sign); `inf` and `NaN` as
/// such.
pub fn table_number(x: f64, digits: usize) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    let s = if x == 0.0 || (1e-4..1e7).contains(&x.abs()) {
        format!("{x:.digits$}")
    } else {
        format!("{x:.digits$e}")
    };
    match s.strip_prefix('-') {
        Some(rest) if rest.parse::<f64>().is_ok_and(|v| v == 0.0) => rest.to_owned(),
        _ => s,
    }
}

/// [`decimal`] appended to `s` (no string of its own: a row of `results.csv` is built in
/// one).
pub fn push_decimal(s: &mut String, x: f64) {
    use std::fmt::Write as _;
    // Writing into a String cannot fail.
    if x == 0.0 {
        s.push('0');
    } else if x.is_finite() && !(1e-5..1e16).contains(&x.abs()) {
        let _ = write!(s, "{x:e}");
    } else {
        let _ = write!(s, "{x}");
    }
}

/// Every sample of `runs` as CSV text (one header line, one line per sample), numbers in
/// [`decimal`] notation.
pub fn csv(runs: &[Run]) -> String {
    let mut out = Vec::new();
    // Writing into a Vec cannot fail, and the text is UTF-8.
    let _ = write_csv_to(&mut out, runs);
    String::from_utf8(out).unwrap_or_default()
}

/// Writes [`csv`] of `runs` to `path` line by line, without holding the text in memory.
pub fn write_csv(path: &Path, runs: &[Run]) -> Result<()> {
    let mut w = create(path)?;
    write_csv_to(&mut w, runs).map_err(|e| Error::io(path, e))?;
    std::io::Write::flush(&mut w).map_err(|e| Error::io(path, e))
}

fn write_csv_to(out: &mut impl std::io::Write, runs: &[Run]) -> std::io::Result<()> {
    writeln!(out, "{}", csv_header())?;
    let mut line = String::new();
    for run in runs {
        let label = csv_field(&run.label);
        // A trajectory has no cutting force magnitude: its cell is empty.
        let mut params = match &run.motion {
            Source::Motion(m) => {
                let start_z = match m.path {
                    motion::Path::Rectilinear { start, .. } => start.z,
                    motion::Path::Curvilinear { z_start, .. } => z_start,
                };
                vec![
                    Some(m.period),
                    Some(m.samples as f64),
                    Some(m.cutting_force),
                    Some(start_z),
                ]
            }
            Source::Trajectory(t) => vec![
                Some(t.duration()),
                Some(t.len() as f64),
                None,
                Some(t.at_sample(0).x[2]),
            ],
        };
        params.extend(tilts_deg(&run.params).map(Some));
        let params: Vec<String> = params
            .into_iter()
            .map(|v| v.map(decimal).unwrap_or_default())
            .collect();
        let params = params.join(",");
        for s in &run.samples {
            let st = &s.state;
            let mut v: Vec<f64> = vec![st.t, st.s[0], st.s[1], st.s[2]];
            v.extend(st.x.iter());
            v.extend(st.xd.iter().take(3));
            v.extend(st.xdd.iter().take(3));
            v.extend(st.wrench.iter().take(3));
            for vec in [
                &s.q,
                &s.qd,
                &s.qdd,
                &s.tau,
                &s.afi,
                &s.rod_force,
                &s.capacity,
            ] {
                v.extend(vec.iter());
            }
            v.extend([s.deflection, s.stiffness]);
            line.clear();
            let _ = write!(line, "{label},{params},{}", s.index);
            for x in v {
                let _ = write!(line, ",{}", decimal(x));
            }
            line.push('\n');
            out.write_all(line.as_bytes())?;
        }
    }
    Ok(())
}

/// `run.json`: what reproduces an output directory besides its robot and motion files,
/// the pgk version and the command line as given.
pub fn provenance() -> Result<String> {
    provenance_of(None)
}

/// [`provenance`] recording `command` as the command line, if given (a front other than
/// the command line records the `pgk` command that does what it did).
pub fn provenance_of(command: Option<&[String]>) -> Result<String> {
    let v = serde_json::json!({
        "pgk_version": env!("CARGO_PKG_VERSION"),
        "command": command.map_or_else(command_line, <[String]>::to_vec),
    });
    Ok(serde_json::to_string_pretty(&v)? + "\n")
}

/// This process's command line, each argument as text (lossy where it is not UTF-8).
pub fn command_line() -> Vec<String> {
    std::env::args_os()
        .map(|a| a.to_string_lossy().into_owned())
        .collect()
}

/// Writes `contents` to `path` (in a staging directory of [`crate::outdir::OutputDir`])
/// as a new file: whatever held the name is replaced, never written through
/// ([`crate::files::create_new`]).
///
/// Fault injection for tests: with `PGK_INJECT_WRITE_FAILURE=N` in the environment, the
/// N-th write of the process (1-based) fails as a full disk would; with
/// `PGK_INJECT_WRITE_STALL=N`, the process waits (up to a minute) after its N-th write,
/// so that a test can stop it there with a signal.
pub fn write(path: &Path, contents: impl AsRef<[u8]>) -> Result<()> {
    let n = injected_failure(path)?;
    crate::files::write_new(path, contents.as_ref()).map_err(|e| Error::io(path, e))?;
    injected_stall(n);
    Ok(())
}

/// Creates `path` for writing line by line (a file too large to build in memory first),
/// new as in [`write()`] and with the same fault injection.
pub fn create(path: &Path) -> Result<std::io::BufWriter<std::fs::File>> {
    let n = injected_failure(path)?;
    let file = crate::files::create_new(path).map_err(|e| Error::io(path, e))?;
    injected_stall(n);
    Ok(std::io::BufWriter::new(file))
}

/// The fault injection of [`write()`]: counts the process's writes and fails the N-th;
/// returns this write's number.
fn injected_failure(path: &Path) -> Result<usize> {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static WRITES: AtomicUsize = AtomicUsize::new(0);
    let n = WRITES.fetch_add(1, Ordering::Relaxed) + 1;
    let fail_at = std::env::var("PGK_INJECT_WRITE_FAILURE")
        .ok()
        .and_then(|v| v.parse::<usize>().ok());
    if fail_at == Some(n) {
        let e =
            std::io::Error::other("no space left on device (injected by PGK_INJECT_WRITE_FAILURE)");
        return Err(Error::io(path, e));
    }
    Ok(n)
}

/// The stall of [`write()`]: after write `n`, waits up to a minute if
/// `PGK_INJECT_WRITE_STALL` is `n` (a signal ends the process meanwhile).
fn injected_stall(n: usize) {
    let stall_at = std::env::var("PGK_INJECT_WRITE_STALL")
        .ok()
        .and_then(|v| v.parse::<usize>().ok());
    if stall_at == Some(n) {
        std::thread::sleep(std::time::Duration::from_secs(60));
    }
}
/// Writes one file that pgk owns (a generated source): refuses anything but a regular
/// file (a directory, a symlink, a FIFO, a device node, a socket: even with `force`), an
/// input of the command, and a file pgk did not write (it does not begin with `marker`)
/// unless `force`; writes a temporary file in the same directory and renames it over, so
/// the file is the old one or the new one, never a truncated mix, and no inode of the
/// old file is written. The temporary file is removed if a signal stops the run. A missing
/// directory on the way is made, as for an output directory.
pub fn write_owned_file(
    path: &Path,
    text: &str,
    marker: &str,
    inputs: &[&Path],
    force: bool,
) -> Result<()> {
    let refuse = |why: &str| Err(Error::Input(format!("--out {}: {why}", path.display())));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    if name.len() > crate::files::MAX_NAME_BYTES {
        return refuse(&format!(
            "its last part is {} bytes long; pgk needs at most {} \
             (it writes beside it into .NAME.pgk-partial-PID first)",
            name.len(),
            crate::files::MAX_NAME_BYTES
        ));
    }
    if let Ok(m) = std::fs::symlink_metadata(path) {
        if !m.is_file() {
            return refuse(&format!(
                "is {}; pgk writes only regular files and does not replace it",
                crate::files::kind(m.file_type())
            ));
        }
        let canonical = std::fs::canonicalize(path).map_err(|e| Error::io(path, e))?;
        if inputs
            .iter()
            .any(|i| std::fs::canonicalize(i).is_ok_and(|i| i == canonical))
        {
            return refuse("is an input of this command; pgk does not write over it");
        }
        if !force && !begins_with(path, marker.as_bytes()) {
            return refuse("exists and was not written by pgk; pass --force to replace it");
        }
    }
    // The directory it goes into, made with its parents as for an output directory.
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        create_dir(parent)?;
    }
    let tmp = path.with_file_name(format!(".{name}.pgk-partial-{}", std::process::id()));
    let pending = crate::cleanup::Pending::new(&tmp);
    if let Err(e) = write(&tmp, text) {
        let _ = std::fs::remove_file(&tmp);
        return Err(e);
    }
    let mut held = crate::cleanup::hold();
    let renamed = std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        Error::io(path, e)
    });
    pending.done(&mut held);
    renamed
}

/// Whether the regular file at `path` begins with `marker` (read without following a
/// link or blocking).
fn begins_with(path: &Path, marker: &[u8]) -> bool {
    use std::io::Read as _;
    let mut head = Vec::with_capacity(marker.len());
    crate::files::open_own(path)
        .and_then(|f| f.take(marker.len() as u64).read_to_end(&mut head))
        .is_ok_and(|_| head == marker)
}

/// Creates directory `dir` (and parents), a directory itself and not a link to one.
pub fn create_dir(dir: &Path) -> Result<()> {
    crate::files::create_dir(dir).map_err(|e| Error::io(dir, e))
}

/// `summary.json` of the paper run: `{ "fig3": [ {label, max_abs_force, min_afi}, … ], … }`.
pub fn summary_json(figures: &BTreeMap<String, Vec<RunSummary>>) -> Result<String> {
    json_text(figures)
}

/// `value` as pretty-printed JSON text with a final newline, every `-0` written as `0`,
/// the keys in the order the value gives them (a struct's fields in their order).
pub fn json_text<T: serde::Serialize + ?Sized>(value: &T) -> Result<String> {
    let formatter = NoNegativeZero(serde_json::ser::PrettyFormatter::new());
    Ok(json_with(value, formatter)? + "\n")
}

/// `value` as one line of JSON text with a final newline, every `-0` written as `0`.
pub fn json_line<T: serde::Serialize + ?Sized>(value: &T) -> Result<String> {
    Ok(json_with(value, NoNegativeZero(serde_json::ser::CompactFormatter))? + "\n")
}

fn json_with<T: serde::Serialize + ?Sized, F: serde_json::ser::Formatter>(
    value: &T,
    formatter: F,
) -> Result<String> {
    let mut out = Vec::new();
    let mut ser = serde_json::Serializer::with_formatter(&mut out, formatter);
    value.serialize(&mut ser)?;
    // serde_json writes UTF-8.
    Ok(String::from_utf8(out).unwrap_or_default())
}

/// A JSON formatter that writes a negative zero as `0.0` and is `F` otherwise.
struct NoNegativeZero<F>(F);

impl<F: serde_json::ser::Formatter> serde_json::ser::Formatter for NoNegativeZero<F> {
    fn write_f64<W: ?Sized + std::io::Write>(&mut self, w: &mut W, v: f64) -> std::io::Result<()> {
        self.0.write_f64(w, if v == 0.0 { 0.0 } else { v })
    }
    fn write_f32<W: ?Sized + std::io::Write>(&mut self, w: &mut W, v: f32) -> std::io::Result<()> {
        self.0.write_f32(w, if v == 0.0 { 0.0 } else { v })
    }
    fn begin_array<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.0.begin_array(w)
    }
    fn end_array<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.0.end_array(w)
    }
    fn begin_array_value<W: ?Sized + std::io::Write>(
        &mut self,
        w: &mut W,
        first: bool,
    ) -> std::io::Result<()> {
        self.0.begin_array_value(w, first)
    }
    fn end_array_value<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.0.end_array_value(w)
    }
    fn begin_object<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.0.begin_object(w)
    }
    fn end_object<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.0.end_object(w)
    }
    fn begin_object_key<W: ?Sized + std::io::Write>(
        &mut self,
        w: &mut W,
        first: bool,
    ) -> std::io::Result<()> {
        self.0.begin_object_key(w, first)
    }
    fn end_object_key<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.0.end_object_key(w)
    }
    fn begin_object_value<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.0.begin_object_value(w)
    }
    fn end_object_value<W: ?Sized + std::io::Write>(&mut self, w: &mut W) -> std::io::Result<()> {
        self.0.end_object_value(w)
    }
}

/// The summary as a text table (one row per run): the headline numbers and the worst
/// actuator's time over capacity.
pub fn table(rows: &[(String, RunSummary)]) -> String {
    let w = rows
        .iter()
        .map(|(_, r)| r.label.chars().count())
        .chain(std::iter::once(7))
        .max()
        .unwrap_or(7);
    let g = rows
        .iter()
        .map(|(f, _)| f.chars().count())
        .chain(std::iter::once(6))
        .max()
        .unwrap_or(6);
    let mut s = format!(
        "{:<g$}  {:<w$}  {:>14}  {:>12}  {:>15}  {:>13}\n",
        "figure", "variant", "max |τ| (N)", "min AFI (%)", "over cap. (s)", "min 1/cond(J)"
    );
    for (fig, r) in rows {
        let over = r
            .actuators
            .iter()
            .map(|a| a.time_over_capacity_s)
            .fold(0.0, f64::max);
        let _ = writeln!(
            s,
            "{fig:<g$}  {:<w$}  {:>14}  {:>12}  {:>15}  {:>13}",
            r.label,
            table_number(r.max_abs_force, 3),
            table_number(r.min_afi, 3),
            table_number(over, 4),
            table_number(r.min_inverse_condition, 4)
        );
    }
    s
}

/// The cells of one CSV line as [`csv_field`] writes them (quoted cells with doubled
/// quotes). A cell without a quote is borrowed from `line` (a study's read-back splits
/// ninety cells a row, a million rows); one with a quote is unquoted into its own string.
pub fn csv_cells(line: &str) -> Vec<std::borrow::Cow<'_, str>> {
    use std::borrow::Cow;
    let bytes = line.as_bytes();
    let mut cells = Vec::new();
    let mut start = 0;
    loop {
        // Commas and quotes are ASCII: byte positions are character boundaries.
        let next = bytes[start..]
            .iter()
            .position(|&b| b == b',' || b == b'"')
            .map(|k| start + k);
        match next {
            Some(k) if bytes[k] == b'"' => {
                let (cell, end) = quoted_cell(line, start);
                cells.push(Cow::Owned(cell));
                match end {
                    Some(comma) => start = comma + 1,
                    None => break,
                }
            }
            Some(comma) => {
                cells.push(Cow::Borrowed(&line[start..comma]));
                start = comma + 1;
            }
            None => {
                cells.push(Cow::Borrowed(&line[start..]));
                break;
            }
        }
    }
    cells
}

/// The cell of `line` from byte `start`, which holds a quote: its text with the quotes
/// removed (a doubled quote inside quotes is one quote), and the position of the comma
/// that ends it (`None` at the line's end).
fn quoted_cell(line: &str, start: usize) -> (String, Option<usize>) {
    let mut cell = String::new();
    let mut quoted = false;
    let mut chars = line[start..].char_indices().peekable();
    while let Some((i, c)) = chars.next() {
        match c {
            '"' if quoted && chars.peek().is_some_and(|&(_, d)| d == '"') => {
                cell.push('"');
                chars.next();
            }
            '"' => quoted = !quoted,
            ',' if !quoted => return (cell, Some(start + i)),
            _ => cell.push(c),
        }
    }
    (cell, None)
}

#[cfg(test)]
mod tests {
    use super::table_number;
    use proptest::prelude::*;

    /// The plain splitter: one state machine over the whole line, every cell its own
    /// string (what `csv_cells` did before it borrowed).
    fn cells_plainly(line: &str) -> Vec<String> {
        let mut cells = Vec::new();
        let mut cur = String::new();
        let mut quoted = false;
        let mut chars = line.chars().peekable();
        while let Some(c) = chars.next() {
            match c {
                '"' if quoted && chars.peek() == Some(&'"') => {
                    cur.push('"');
                    chars.next();
                }
                '"' => quoted = !quoted,
                ',' if !quoted => cells.push(std::mem::take(&mut cur)),
                _ => cur.push(c),
            }
        }
        cells.push(cur);
        cells
    }

    proptest! {
        /// Any line, well-formed or not (quotes anywhere, commas, non-ASCII), splits as
        /// the plain splitter splits it; a line of `csv_field`s gives back the fields.
        #[test]
        fn csv_cells_split_as_the_plain_splitter(
            line in "[a-c,\"λ ]{0,24}",
            fields in proptest::collection::vec("[a-c,\"λ\n ]{0,6}", 1..6),
        ) {
            let got: Vec<String> = super::csv_cells(&line).into_iter().map(|c| c.into_owned()).collect();
            prop_assert_eq!(got, cells_plainly(&line));
            let joined: Vec<String> = fields.iter().map(|f| super::csv_field(f)).collect();
            let joined = joined.join(",");
            let back: Vec<String> = super::csv_cells(&joined).into_iter().map(|c| c.into_owned()).collect();
            prop_assert_eq!(back, fields);
        }
    }

    use super::decimal;

    /// `summary.json`'s actuator keys are the metric table's, in its order, so a study's
    /// columns, its ranking and `pgk compare` name exactly what `summary.json` reports.
    #[test]
    fn summary_keys_are_the_metric_table() {
        let a = pgk_sim::sizing::ActuatorSizing {
            peak_force: 1.0,
            peak_force_time: 2.0,
            rms_force: 3.0,
            peak_speed: 4.0,
            peak_power: 5.0,
            positive_work: 6.0,
            capacity: 7.0,
            time_over_capacity: 8.0,
            min_afi: 9.0,
            min_afi_time: 10.0,
            stroke_margin: 11.0,
            rod_force_min: 12.0,
            rod_force_max: 13.0,
            leg: 1,
        };
        // The text keeps the struct's order (a `Value` would sort the keys).
        let text = serde_json::to_string(&super::ActuatorSummary::of(&a)).expect("json");
        let v: serde_json::Value = serde_json::from_str(&text).expect("json");
        assert_eq!(
            v.as_object().expect("object").len(),
            pgk_sim::metric::Metric::ACTUATOR.len() + 1
        );
        let at: Vec<usize> = pgk_sim::metric::Metric::ACTUATOR
            .iter()
            .map(|m| {
                text.find(&format!("\"{}\":", m.key()))
                    .unwrap_or(usize::MAX)
            })
            .collect();
        assert!(
            at.windows(2).all(|w| w[0] < w[1]),
            "the order differs: {text}"
        );
        for m in pgk_sim::metric::Metric::ACTUATOR {
            assert_eq!(v[m.key()].as_f64(), Some(m.of_actuator(&a)), "{}", m.key());
        }
    }

    #[test]
    fn table_numbers_are_fixed_inside_1e_4_to_1e7_and_never_negative_zero() {
        let cases: &[(f64, usize, &str)] = &[
            (547.123, 1, "547.1"),
            (0.0, 3, "0.000"),
            (-0.0, 3, "0.000"),
            (-0.00004, 3, "-4.000e-5"),
            (-0.0004, 1, "0.0"),
            (0.0001, 4, "0.0001"),
            (9_999_999.0, 0, "9999999"),
            (12_345_678.0, 2, "1.23e7"),
            (-2.5e-9, 1, "-2.5e-9"),
            (f64::INFINITY, 1, "inf"),
        ];
        for &(x, d, want) in cases {
            assert_eq!(table_number(x, d), want, "table_number({x}, {d})");
        }
    }

    #[test]
    fn json_has_no_negative_zero() {
        let text = super::json_text(&serde_json::json!({"a": [-0.0, 1.5], "b": {"c": -0.0}}))
            .expect("json");
        assert!(!text.contains("-0"), "{text}");
        assert!(text.contains("0.0") && text.contains("1.5"));
        let line = super::json_line(&[-0.0_f64]).expect("json");
        assert_eq!(line, "[0.0]\n");
    }

    #[test]
    fn decimal_is_plain() {
        assert_eq!(decimal(0.05), "0.05");
        assert_eq!(decimal(-0.0), "0");
        assert_eq!(decimal(0.0), "0");
        assert_eq!(decimal(20.0), "20");
        assert_eq!(decimal(-43.30127018922194), "-43.30127018922194");
        assert_eq!(decimal(1e-5), "0.00001");
        assert_eq!(decimal(1e-300), "1e-300");
        assert_eq!(decimal(-2.5e-17), "-2.5e-17");
        assert_eq!(decimal(1e16), "1e16");
        assert_eq!(decimal(f64::MAX), "1.7976931348623157e308");
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 10_000, ..ProptestConfig::default() })]

        #[test]
        fn decimal_reads_back_as_the_same_number(x in any::<f64>().prop_filter("finite", |x| x.is_finite())) {
            let text = decimal(x);
            // Plain in the range of the numbers a run has, short everywhere.
            prop_assert!(text.contains('e') != (x == 0.0 || (1e-5..1e16).contains(&x.abs())), "{text}");
            prop_assert!(text.len() <= 24, "{text}");
            let back: f64 = text.parse().expect("a number");
            prop_assert!(back == x, "{x:?} → {text} → {back:?}");
        }
    }

    #[test]
    fn degrees_read_as_given() {
        for given in [60.0, -30.0, 15.0, 0.1, 45.5, 0.0, 12.345678901] {
            let rad: f64 = f64::to_radians(given);
            let (s, c) = rad.sin_cos();
            assert_eq!(pgk_sim::points::snapped(s.atan2(c).to_degrees()), given);
        }
    }
}
