//! Measurements for identification: a CSV file of samples `t`, the pose `x1..x6` (columns
//! as `pgk simulate --trajectory` reads them, docs/model.md section 6.1), optional
//! `xd1..xd6` and `xdd1..xdd6` (together), and the measured forces `tau1..tau6` (N). The
//! first row names the columns, in any order. Every refusal names the file and the line.
//! Without rates they come from [`super::differentiate`].

use std::path::Path;

use crate::trajectory::MAX_TRAJECTORY_BYTES;
use crate::{Error, Result};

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

/// Reads `path` (at most [`MAX_TRAJECTORY_BYTES`]).
pub fn load(path: &Path) -> Result<Data> {
    let file = path.display().to_string();
    let text = crate::input::read_text_limited(path, MAX_TRAJECTORY_BYTES, "measurement file")
        .map_err(|source| Error::Io {
            path: file.clone(),
            source,
        })?;
    parse(&text, &file)
}

/// Parses a measurement file's text; `file` names it in errors.
pub fn parse(text: &str, file: &str) -> Result<Data> {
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
            || ["x", "xd", "xdd", "tau"]
                .iter()
                .any(|p| (1..=6).any(|i| *h == format!("{p}{i}")));
        if !known {
            return Err(csv(
                file,
                1,
                format!(
                    "column {} `{h}` is not one of t, x1..x6, xd1..xd6, xdd1..xdd6, tau1..tau6",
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
    let x_cols = need("x")?;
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
    if !has_rates {
        let (xd, xdd) = super::differentiate::rates(&d.t, &d.x, super::differentiate::HALF_WIDTH);
        d.xd = xd;
        d.xdd = xdd;
    }
    Ok(d)
}
