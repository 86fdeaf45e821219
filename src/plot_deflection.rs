//! The deflection of the tool point against time (docs/model.md section 12): one curve per
//! run of `|δp|` under the run's wrench, in µm, with the task's tolerance drawn where it
//! gives one, and each run's largest deflection and smallest translational stiffness in
//! the legend. Drawn in the one style of every plot (`plot_style`).

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::error::Result;
use crate::plot::{TimeAxis, figure};
use crate::plot_style::{Drawn, Key, Swatch, draw_curve, draw_mesh, headline, limit_style};
use pgk_sim::simulate::Run;

/// Image size (pixels).
const SIZE: (u32, u32) = (1500, 800);

/// Writes `<stem>.svg` and `<stem>.png`: the deflection of P against time of every run,
/// when every run has its stiffness (nothing is written otherwise). The x axis is `t` (s)
/// when the runs share one span of time, else `t/T`.
pub fn deflection(runs: &[Run], title: &str, stem: &Path) -> Result<Vec<PathBuf>> {
    if runs.is_empty() || runs.iter().any(|r| r.stiffness.is_none()) {
        return Ok(Vec::new());
    }
    figure(stem, SIZE, |root| draw(root, runs, title))
}

/// A deflection in µm as a legend writes it: three significant digits, `0` for zero.
fn micrometres(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if v >= 100.0 {
        format!("{v:.0}")
    } else if v >= 10.0 {
        format!("{v:.1}")
    } else if v >= 0.01 {
        format!("{v:.2}")
    } else {
        format!("{v:.1e}")
    }
}

/// A stiffness (N/m) as `3.66e6 N/m`.
fn newtons_per_metre(v: f64) -> String {
    if v > 0.0 && v.is_finite() {
        format!("{v:.2e} N/m")
    } else {
        "0 N/m (singular)".into()
    }
}

fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, runs: &[Run], title: &str) -> Drawn<DB> {
    let time = TimeAxis::of(runs);
    let um = |m: f64| m * 1e6;
    let limit = runs
        .iter()
        .filter_map(|r| r.stiffness.and_then(|k| k.limit))
        .fold(f64::NAN, f64::min);
    let mut keys: Vec<Key> = runs
        .iter()
        .enumerate()
        .map(|(k, r)| {
            let words = match r.stiffness {
                Some(s) => format!(
                    "{}: max {} µm, min stiffness {}",
                    r.label,
                    micrometres(um(s.max_deflection.value)),
                    newtons_per_metre(s.min_translational_stiffness.value)
                ),
                None => r.label.clone(),
            };
            Key(Swatch::Curve(k), words)
        })
        .collect();
    if limit.is_finite() {
        keys.push(Key(
            Swatch::Dashed,
            format!("tolerance max_deflection_m: {} µm", micrometres(um(limit))),
        ));
    }
    let body = headline(root, title, &keys)?;
    let curves: Vec<Vec<(f64, f64)>> = runs
        .iter()
        .map(|r| {
            r.samples
                .iter()
                .filter(|s| s.deflection.is_finite())
                .map(|s| (time.at(r, s.state.t), um(s.deflection)))
                .collect()
        })
        .collect();
    // A fixed scale from zero: the largest deflection or the tolerance, whichever is
    // larger, with a margin.
    let top = curves
        .iter()
        .flatten()
        .map(|p| p.1)
        .fold(0.0, f64::max)
        .max(if limit.is_finite() { um(limit) } else { 0.0 });
    let hi = if top > 0.0 { top * 1.15 } else { 1.0 };
    let (x0, x1) = time.range(runs);
    let mut chart = ChartBuilder::on(&body)
        .margin(20)
        .margin_right(40)
        .x_label_area_size(56)
        .y_label_area_size(90)
        .build_cartesian_2d(x0..x1, 0.0..hi)?;
    draw_mesh(
        &mut chart,
        (time.label(), "deflection of P |δp| (µm)"),
        (10, 8),
        18,
        None,
    )?;
    if limit.is_finite() {
        chart.draw_series(DashedLineSeries::new(
            [(x0, um(limit)), (x1, um(limit))],
            10,
            6,
            limit_style(),
        ))?;
    }
    for (k, points) in curves.iter().enumerate() {
        draw_curve(&mut chart, points, k, curves.len())?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::{micrometres, newtons_per_metre};

    #[test]
    fn numbers_read_as_written() {
        assert_eq!(micrometres(0.4123), "0.41");
        assert_eq!(micrometres(12.34), "12.3");
        assert_eq!(micrometres(123.4), "123");
        assert_eq!(micrometres(0.0), "0");
        assert_eq!(micrometres(0.004), "4.0e-3");
        assert_eq!(newtons_per_metre(3.654e6), "3.65e6 N/m");
        assert_eq!(newtons_per_metre(0.0), "0 N/m (singular)");
    }
}
