//! `pgk identify`: a built robot's base parameters (docs/model.md section 15) printed
//! (`--base`), or estimated from measurements and written out: `summary.json`,
//! `identified.toml` (the robot file with every parameter identifiable on its own
//! replaced), `base_parameters.csv`, `run.json` and the pictures of
//! [`crate::identify_plot`]. The mathematics is `pgk_sim::identify`'s.

use std::path::{Path, PathBuf};

use pgk_generated::{Convention, Robot};
use pgk_params::standard::{STANDARD, index};
use pgk_sim::identify::{self, BaseParameters, Identification, base::parameter_name};
use pgk_sim::robot_file::{self, Drive, RobotDescription};
use serde::Serialize;

use crate::error::Result;
use crate::identify_plot;
use crate::outdir::OutputDir;
use crate::output;

/// A %σ above this is flagged (%).
pub const FLAG_PERCENT: f64 = 10.0;

/// What `pgk identify` was asked for: plain values, the flags' meaning.
#[derive(Clone, Debug, PartialEq)]
pub struct IdentifyOptions {
    /// The robot file.
    pub robot: PathBuf,
    /// The pose angles' convention of the data.
    pub convention: Convention,
    /// The measurements (`None`: print the base parameters only).
    pub data: Option<PathBuf>,
    /// Held-back measurements to validate on.
    pub validate: Option<PathBuf>,
    /// Write into a directory pgk did not write.
    pub force: bool,
}

/// The robot of a robot file, and its base parameters at its joints' home pose.
pub fn base_of(
    robot: &RobotDescription,
    convention: Convention,
) -> Result<(Robot, BaseParameters)> {
    let r =
        Robot::new(robot.design.params(), convention).map_err(|source| pgk_sim::Error::Model {
            context: format!("robot `{}`", robot.name),
            source,
        })?;
    // The home pose, its angles in radians already (`Envelopes::home`).
    let base = identify::base_parameters(&r, &robot.envelopes.home)?;
    Ok((r, base))
}

/// The base parameters as `pgk identify --base` prints them: one line each, then the
/// standard parameters the forces do not depend on.
pub fn base_table(base: &BaseParameters) -> String {
    let mut s = format!(
        "{} base parameters of {} standard parameters (docs/model.md section 15):\n",
        base.len(),
        STANDARD
    );
    for b in 0..base.len() {
        s.push_str(&format!("{:>3}  {}\n", b + 1, base.expression(b)));
    }
    if !base.unidentifiable.is_empty() {
        let names: Vec<String> = base
            .unidentifiable
            .iter()
            .map(|&k| parameter_name(k))
            .collect();
        s.push_str(&format!("not in the forces at all: {}\n", names.join(", ")));
    }
    s
}

#[derive(Serialize)]
struct BaseEntry {
    name: String,
    expression: String,
    value: f64,
    std: f64,
    rel_std_percent: f64,
}

#[derive(Serialize)]
struct Validation {
    file: String,
    samples: usize,
    #[serde(rename = "rms_N")]
    rms_n: [f64; 6],
    #[serde(rename = "range_N")]
    range_n: [f64; 6],
    rms_percent_of_range: [f64; 6],
}

#[derive(Serialize)]
struct Summary {
    robot: String,
    data: String,
    samples: usize,
    rates: String,
    estimator: &'static str,
    base_parameters: Vec<BaseEntry>,
    flagged_above_10_percent: Vec<String>,
    condition_number: f64,
    #[serde(rename = "residual_rms_N")]
    residual_rms_n: [f64; 6],
    #[serde(rename = "ols_residual_rms_N")]
    ols_residual_rms_n: [f64; 6],
    validation: Option<Validation>,
    not_in_the_forces: Vec<String>,
    identified_toml_replaced: Vec<String>,
    identified_toml_not_identifiable_alone: Vec<String>,
}

/// `%σ`: `100·std/|value|` (∞ for a zero estimate).
fn percent(std: f64, value: f64) -> f64 {
    if value == 0.0 {
        f64::INFINITY
    } else {
        100.0 * std / value.abs()
    }
}

/// Each actuator's range `max τ − min τ` (N).
fn ranges(tau: &[[f64; 6]]) -> [f64; 6] {
    core::array::from_fn(|i| {
        let (lo, hi) = tau
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), t| {
                (a.min(t[i]), b.max(t[i]))
            });
        hi - lo
    })
}

/// The finished identification of `pgk identify --data`.
pub struct Identified {
    /// The estimate and statistics.
    pub result: Identification,
    /// The validation file's RMS error per actuator (N), if one was given.
    pub validation_rms: Option<[f64; 6]>,
    /// The summary's text.
    pub summary_json: String,
}

/// Runs `pgk identify --data`: every input read and checked first, then the
/// identification, then the output directory written whole.
pub fn run(opts: &IdentifyOptions, data_path: &Path, out: &Path) -> Result<Identified> {
    let robot = robot_file::load(&opts.robot)?;
    let (r, base) = base_of(&robot, opts.convention)?;
    let kinematics = Some(identify::data::Kinematics {
        robot: &r,
        start: &robot.envelopes.home,
    });
    let data = identify::data::load(data_path, kinematics)?;
    let validation = opts
        .validate
        .as_deref()
        .map(|v| identify::data::load(v, kinematics))
        .transpose()?;
    let result = identify::identify(&r, &base, &data)?;
    let wls = &result.wls;
    let predicted = identify::predict(&r, &base, &wls.values, &data)?;
    let validated = match &validation {
        Some(v) => Some((v, identify::predict(&r, &base, &wls.values, v)?)),
        None => None,
    };
    let mut inputs: Vec<&Path> = vec![opts.robot.as_path(), data_path];
    if let Some(v) = &opts.validate {
        inputs.push(v);
    }
    let dir = OutputDir::create(out, &inputs, opts.force)?;
    let staging = dir.staging().to_owned();
    let names: Vec<String> = base.columns.iter().map(|&k| parameter_name(k)).collect();
    let rel: Vec<f64> = (0..base.len())
        .map(|b| percent(wls.std[b], wls.values[b]))
        .collect();
    let entries: Vec<BaseEntry> = (0..base.len())
        .map(|b| BaseEntry {
            name: names[b].clone(),
            expression: base.expression(b),
            value: wls.values[b],
            std: wls.std[b],
            rel_std_percent: rel[b],
        })
        .collect();
    let validation_summary = validated.as_ref().map(|(v, p)| {
        let rms = identify::rms_error(&v.tau, p);
        let range = ranges(&v.tau);
        Validation {
            file: v.file.clone(),
            samples: v.len(),
            rms_n: rms,
            range_n: range,
            rms_percent_of_range: core::array::from_fn(|i| 100.0 * rms[i] / range[i]),
        }
    });
    let (toml, replaced, alone) = identified_toml(&robot, &base, &wls.values);
    let summary = Summary {
        robot: robot.name.clone(),
        data: data.file.clone(),
        samples: data.len(),
        rates: if data.rates_given {
            "given".into()
        } else {
            format!(
                "Savitzky–Golay cubic, {} samples, cutoff about {} Hz",
                2 * identify::differentiate::HALF_WIDTH + 1,
                output::decimal(identify::differentiate::cutoff(
                    &data.t,
                    identify::differentiate::HALF_WIDTH
                ))
            )
        },
        estimator: "weighted least squares, each actuator by 1/σ_i of its OLS residual",
        flagged_above_10_percent: (0..base.len())
            .filter(|&b| rel[b] > FLAG_PERCENT)
            .map(|b| names[b].clone())
            .collect(),
        base_parameters: entries,
        condition_number: result.condition,
        residual_rms_n: wls.residual_rms,
        ols_residual_rms_n: result.ols.residual_rms,
        validation: validation_summary,
        not_in_the_forces: base
            .unidentifiable
            .iter()
            .map(|&k| parameter_name(k))
            .collect(),
        identified_toml_replaced: replaced,
        identified_toml_not_identifiable_alone: alone,
    };
    let summary_json = serde_json::to_string_pretty(&summary)? + "\n";
    output::write(&staging.join("summary.json"), &summary_json)?;
    output::write(&staging.join("identified.toml"), toml)?;
    output::write(&staging.join("run.json"), output::provenance()?)?;
    let title = |what: &str| format!("{}: {what} ({})", robot.name, data.file);
    identify_plot::per_actuator(
        &data.t,
        &[("measured", &data.tau), ("predicted", &predicted)],
        &title("measured and predicted actuator forces"),
        "τ (N)",
        &staging.join("forces"),
    )?;
    let residual: Vec<[f64; 6]> = data
        .tau
        .iter()
        .zip(&predicted)
        .map(|(m, p)| core::array::from_fn(|i| m[i] - p[i]))
        .collect();
    identify_plot::per_actuator(
        &data.t,
        &[("measured − predicted", &residual)],
        &title("residuals"),
        "residual (N)",
        &staging.join("residuals"),
    )?;
    identify_plot::rel_std_bars(
        &names,
        &rel,
        &title("relative standard deviation of each base parameter"),
        &staging.join("rel_std"),
    )?;
    if let Some((v, p)) = &validated {
        identify_plot::per_actuator(
            &v.t,
            &[("measured", &v.tau), ("predicted", p)],
            &format!(
                "{}: validation, measured and predicted forces ({})",
                robot.name, v.file
            ),
            "τ (N)",
            &staging.join("validation"),
        )?;
    }
    dir.commit()?;
    let validation_rms = validated.map(|(v, p)| identify::rms_error(&v.tau, &p));
    Ok(Identified {
        result,
        validation_rms,
        summary_json,
    })
}

/// `identified.toml`: `robot` with every standard parameter that is a base parameter on
/// its own (a single term) and has a robot-file key replaced by its estimate: the rods'
/// masses, viscous and Coulomb friction (a negative estimate is not written, and named).
/// Returns the text, what was replaced and what is not identifiable on its own.
fn identified_toml(
    robot: &RobotDescription,
    base: &BaseParameters,
    values: &[f64],
) -> (String, Vec<String>, Vec<String>) {
    let mut alone = [None; STANDARD];
    for (b, t) in base.terms.iter().enumerate() {
        if t.len() == 1 {
            alone[t[0].0] = Some(values[b]);
        }
    }
    let mut out = robot.clone();
    let mut replaced = Vec::new();
    let mut kept = Vec::new();
    let mut drive = out.drive.clone().unwrap_or_default();
    let mut set = |k: usize, target: &mut f64, key: &str| match alone[k] {
        Some(v) if v >= 0.0 => {
            *target = v;
            replaced.push(format!(
                "{key} leg {} = {}",
                standard::leg_of(k),
                output::decimal(v)
            ));
        }
        Some(v) => kept.push(format!(
            "{key} leg {}: estimate {} < 0, not written",
            standard::leg_of(k),
            output::decimal(v)
        )),
        None => kept.push(format!("{key} leg {}", standard::leg_of(k))),
    };
    let mut rod = out.design.rod_mass;
    let mut viscous = drive.viscous.unwrap_or(out.design.viscous);
    let mut coulomb = drive.coulomb.unwrap_or(out.design.coulomb);
    for i in 0..6 {
        set(index::ROD + i, &mut rod[i], "rod.mass");
        set(index::VISCOUS + i, &mut viscous[i], "drive.viscous");
        set(index::COULOMB + i, &mut coulomb[i], "drive.coulomb");
    }
    out.design.rod_mass = rod;
    out.rod_density = None;
    out.design.viscous = viscous;
    out.design.coulomb = coulomb;
    drive.viscous = Some(viscous);
    drive.coulomb = Some(coulomb);
    out.drive = Some(Drive { ..drive });
    let mut not_alone: Vec<String> = (0..STANDARD)
        .filter(|&k| {
            alone[k].is_none() && !matches!(k, x if (index::ROD..index::OFFSET).contains(&x))
        })
        .map(parameter_name)
        .collect();
    not_alone.extend(kept);
    let mut text = String::from(
        "# Identified by `pgk identify` (docs/identification.md): the rods' masses and the drives'\n\
         # friction replaced where each is a base parameter on its own. Not identifiable on\n\
         # their own, kept as the original file has them (see summary.json's base_parameters\n\
         # for the combinations that were estimated):\n",
    );
    for n in &not_alone {
        text.push_str(&format!("#   {n}\n"));
    }
    text.push_str(&robot_file::to_toml(&out));
    (text, replaced, not_alone)
}

mod standard {
    /// The leg (1–6) of per-leg standard parameter `k`.
    pub fn leg_of(k: usize) -> usize {
        pgk_params::standard::leg(k).map_or(0, |i| i + 1)
    }
}
