//! Measurements for identification: a CSV file of samples `t`, the pose `x1..x6` (columns
//! as `pgk simulate --trajectory` reads them, docs/model.md section 6.1) or instead the
//! measured actuator positions `q1..q6` (m; the poses then by forward kinematics, each
//! sample's from the previous one's), optional `xd1..xd6` and `xdd1..xdd6` (together), and
//! the measured forces `tau1..tau6` (N). The first row names the columns, in any order.
//! Every refusal names the file and the line. Without rates they come from
//! [`super::differentiate`].

use std::path::Path;

use pgk_generated::{FkOptions, Robot, Vector6};

use crate::trajectory::MAX_TRAJECTORY_BYTES;
use crate::{Error, Result};

/// What turns measured actuator positions into poses: the robot, and the pose the first
/// sample's forward kinematics starts from (m, rad; its home pose, say).
#[derive(Clone, Copy)]
pub struct Kinematics<'a> {
    /// The robot measured.
    pub robot: &'a Robot,
    /// The first guess (m, rad).
    pub start: &'a [f64; 6],
}

/// The fewest samples a file may have (the differentiator's window).
pub const MIN_SAMPLES: usize = 7;

/// Measured samples.
#[derive(Clone, Debug, PartialEq)]
pub struct Data {
    /// The file's name, as given.
    pub file: String,
    /// Times (s), strictly increasing.
    pub t: Vec<f64>,
    /// Poses (m, rad).
    pub x: Vec<[f64; 6]>,
    /// Rates, given or differentiated.
    pub xd: Vec<[f64; 6]>,
    /// Accelerations, given or differentiated.
    pub xdd: Vec<[f64; 6]>,
    /// Measured actuator forces (N).
    pub tau: Vec<[f64; 6]>,
    /// Whether the file gave the rates.
    pub rates_given: bool,
    /// Whether the poses came from measured actuator positions `q1..q6`.
    pub poses_from_actuators: bool,
}

impl Data {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// The file line of sample `k` (the header is line 1).
    pub fn line(&self, k: usize) -> usize {
        k + 2
    }
}

fn csv(file: &str, line: usize, message: String) -> Error {
    Error::Csv {
        file: file.to_owned(),
        line,
        column: None,
        message,
    }
}

/// Reads `path` (at most [`MAX_TRAJECTORY_BYTES`]); `kinematics` solves the poses of a
/// file of actuator positions.
pub fn load(path: &Path, kinematics: Option<Kinematics>) -> Result<Data> {
    let file = path.display().to_string();
    let text = crate::input::read_text_limited(path, MAX_TRAJECTORY_BYTES, "measurement file")
        .map_err(|source| Error::Io {
            path: file.clone(),
            source,
        })?;
    parse_with(&text, &file, kinematics)
}

/// Parses a measurement file's text of poses; `file` names it in errors.
pub fn parse(text: &str, file: &str) -> Result<Data> {
    parse_with(text, file, None)
}

/// Parses a measurement file's text; `file` names it in errors; `kinematics` solves the
/// poses of a file of actuator positions (without it such a file is refused).
pub fn parse_with(text: &str, file: &str, kinematics: Option<Kinematics>) -> Result<Data> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lines = text.lines().map(|l| l.trim_end_matches('\r'));
    let header: Vec<String> = lines
        .next()
        .ok_or_else(|| csv(file, 1, "the file is empty".into()))?
        .split(',')
        .map(|c| c.trim().to_owned())
        .collect();
    let col = |name: &str| header.iter().position(|h| h == name);
    for (k, h) in header.iter().enumerate() {
        let known = h == "t"
            || ["x", "q", "xd", "xdd", "tau"]
                .iter()
                .any(|p| (1..=6).any(|i| *h == format!("{p}{i}")));
        if !known {
            return Err(csv(
                file,
                1,
                format!(
                    "column {} `{h}` is not one of t, x1..x6, q1..q6, xd1..xd6, xdd1..xdd6, \
                     tau1..tau6",
                    k + 1
                ),
            ));
        }
        if header[..k].contains(h) {
            return Err(csv(file, 1, format!("column `{h}` appears twice")));
        }
    }
    let group =
        |p: &str| -> Vec<Option<usize>> { (1..=6).map(|i| col(&format!("{p}{i}"))).collect() };
    let t_col = col("t").ok_or_else(|| csv(file, 1, "missing column `t`".into()))?;
    let need = |p: &str| -> Result<[usize; 6]> {
        let g = group(p);
        let mut out = [0; 6];
        for (i, c) in g.iter().enumerate() {
            out[i] = c.ok_or_else(|| csv(file, 1, format!("missing column `{p}{}`", i + 1)))?;
        }
        Ok(out)
    };
    let from_actuators = group("q").iter().any(Option::is_some);
    if from_actuators && group("x").iter().any(Option::is_some) {
        return Err(csv(
            file,
            1,
            "both poses x1..x6 and actuator positions q1..q6: give one of them".into(),
        ));
    }
    let x_cols = need(if from_actuators { "q" } else { "x" })?;
    let tau_cols = need("tau")?;
    let has_rates =
        group("xd").iter().any(Option::is_some) || group("xdd").iter().any(Option::is_some);
    let rate_cols = if has_rates {
        Some((need("xd")?, need("xdd")?))
    } else {
        None
    };
    let mut d = Data {
        file: file.to_owned(),
        t: Vec::new(),
        x: Vec::new(),
        xd: Vec::new(),
        xdd: Vec::new(),
        tau: Vec::new(),
        rates_given: has_rates,
        poses_from_actuators: from_actuators,
    };
    let mut ended = None;
    for (n, raw) in lines.enumerate() {
        let line = n + 2;
        if raw.trim().is_empty() {
            ended.get_or_insert(line);
            continue;
        }
        if let Some(blank) = ended {
            return Err(csv(file, blank, "a blank line between rows".into()));
        }
        let cells: Vec<&str> = raw.split(',').map(str::trim).collect();
        if cells.len() != header.len() {
            return Err(csv(
                file,
                line,
                format!("{} cells, the header has {}", cells.len(), header.len()),
            ));
        }
        let num = |c: usize| -> Result<f64> {
            let v: f64 = cells[c].parse().map_err(|_| Error::Csv {
                file: file.to_owned(),
                line,
                column: Some((c + 1, header[c].clone())),
                message: format!("`{}` is not a number", cells[c]),
            })?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(Error::Csv {
                    file: file.to_owned(),
                    line,
                    column: Some((c + 1, header[c].clone())),
                    message: format!("`{}` is not finite", cells[c]),
                })
            }
        };
        let t = num(t_col)?;
        if let Some(&prev) = d.t.last() {
            if t <= prev {
                return Err(csv(
                    file,
                    line,
                    format!("t = {t} s is not after the previous row's {prev} s"),
                ));
            }
        }
        let six = |cols: &[usize; 6]| -> Result<[f64; 6]> {
            let mut v = [0.0; 6];
            for (i, &c) in cols.iter().enumerate() {
                v[i] = num(c)?;
            }
            Ok(v)
        };
        d.t.push(t);
        d.x.push(six(&x_cols)?);
        d.tau.push(six(&tau_cols)?);
        if let Some((xd, xdd)) = &rate_cols {
            d.xd.push(six(xd)?);
            d.xdd.push(six(xdd)?);
        }
    }
    if d.t.len() < MIN_SAMPLES {
        return Err(csv(
            file,
            d.t.len() + 1,
            format!(
                "{} samples; identification needs at least {MIN_SAMPLES}",
                d.t.len()
            ),
        ));
    }
    if from_actuators {
        let k = kinematics.ok_or_else(|| {
            csv(
                file,
                1,
                "actuator positions q1..q6 need the robot to solve the poses".into(),
            )
        })?;
        d.x = poses(&d, k)?;
    }
    if !has_rates {
        let (xd, xdd) = super::differentiate::rates(&d.t, &d.x, super::differentiate::HALF_WIDTH);
        d.xd = xd;
        d.xdd = xdd;
    }
    Ok(d)
}

/// The poses whose actuator positions are `d.x` (read from `q1..q6`), by forward
/// kinematics from the previous sample's pose (the first from `k.start`).
fn poses(d: &Data, k: Kinematics) -> Result<Vec<[f64; 6]>> {
    let options = FkOptions::default();
    let mut guess = Vector6::from(*k.start);
    let mut out = Vec::with_capacity(d.x.len());
    for (s, q) in d.x.iter().enumerate() {
        let sol = k
            .robot
            .forward_kinematics(&Vector6::from(*q), &guess, &options)
            .map_err(|e| {
                csv(
                    &d.file,
                    d.line(s),
                    format!("forward kinematics of q1..q6: {e}"),
                )
            })?;
        guess = sol.pose;
        out.push(sol.pose.into());
    }
    Ok(out)
}
