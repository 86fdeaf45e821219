//! The pictures of `pgk identify`, in the one style of every plot (`plot_style`):
//! measured against predicted force per actuator, the residuals, and each base
//! parameter's relative standard deviation (%σ) with the 10 % flag drawn.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::error::Result;
use crate::plot::figure;
use crate::plot_style::{Drawn, Key, Swatch, draw_curve, draw_mesh, headline, limit_style, titled};

/// At most this many points per curve (evenly strided), so that a million samples draw.
const POINTS: usize = 4000;

/// Every `k`-th index so that at most [`POINTS`] remain.
fn stride(n: usize) -> usize {
    n.div_ceil(POINTS).max(1)
}

/// `<stem>.svg`/`.png`: six panels, actuator by actuator, of `curves` (each a name and
/// per-sample forces) against time `t`.
pub fn per_actuator(
    t: &[f64],
    curves: &[(&str, &[[f64; 6]])],
    title: &str,
    y_desc: &str,
    stem: &Path,
) -> Result<Vec<PathBuf>> {
    figure(stem, (1600, 1200), |root| {
        let keys: Vec<Key> = curves
            .iter()
            .enumerate()
            .map(|(k, (name, _))| Key(Swatch::Curve(k), (*name).to_owned()))
            .collect();
        let body = headline(root, title, &keys)?;
        for (i, panel) in body.split_evenly((3, 2)).iter().enumerate() {
            panel_of(panel, t, curves, i, y_desc)?;
        }
        Ok(())
    })
}

fn panel_of<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    t: &[f64],
    curves: &[(&str, &[[f64; 6]])],
    i: usize,
    y_desc: &str,
) -> Drawn<DB> {
    let body = titled(area, &format!("actuator {}", i + 1), 22)?;
    let step = stride(t.len());
    let series: Vec<Vec<(f64, f64)>> = curves
        .iter()
        .map(|(_, v)| {
            (0..t.len())
                .step_by(step)
                .map(|k| (t[k], v[k][i]))
                .collect()
        })
        .collect();
    let (lo, hi) = series
        .iter()
        .flatten()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.1), b.max(p.1))
        });
    let pad = ((hi - lo) * 0.08).max(1e-9);
    let (t0, t1) = (t[0], t[t.len() - 1]);
    let mut chart = ChartBuilder::on(&body)
        .margin(10)
        .margin_right(30)
        .x_label_area_size(44)
        .y_label_area_size(80)
        .build_cartesian_2d(t0..t1, (lo - pad)..(hi + pad))?;
    draw_mesh(&mut chart, ("time t (s)", y_desc), (6, 5), 16, None)?;
    for (k, points) in series.iter().enumerate() {
        draw_curve(&mut chart, points, k, series.len())?;
    }
    Ok(())
}

/// `<stem>.svg`/`.png`: each base parameter's %σ as a bar (log scale), the 10 % flag as a
/// dashed line; bars over it in the second style's colour.
pub fn rel_std_bars(
    names: &[String],
    rel_std: &[f64],
    title: &str,
    stem: &Path,
) -> Result<Vec<PathBuf>> {
    figure(stem, (1600, 900), |root| {
        let keys = [
            Key(Swatch::Curve(0), "%σ ≤ 10 %".into()),
            Key(Swatch::Curve(1), "%σ > 10 % (flagged)".into()),
            Key(Swatch::Dashed, "10 %".into()),
        ];
        let body = headline(root, title, &keys)?;
        let finite: Vec<f64> = rel_std
            .iter()
            .copied()
            .filter(|v| v.is_finite() && *v > 0.0)
            .collect();
        let lo = finite.iter().copied().fold(1.0_f64, f64::min).max(1e-6) / 2.0;
        let hi = finite.iter().copied().fold(10.0_f64, f64::max).min(1e6) * 2.0;
        let n = rel_std.len().max(1);
        let mut chart = ChartBuilder::on(&body)
            .margin(20)
            .margin_right(40)
            .x_label_area_size(56)
            .y_label_area_size(100)
            .build_cartesian_2d(0.0..n as f64, (lo..hi).log_scale())?;
        let label = |v: &f64| {
            let k = v.floor() as usize;
            if (v - v.floor() - 0.5).abs() < 1e-9 && k < names.len() {
                format!("{}", k + 1)
            } else {
                String::new()
            }
        };
        chart
            .configure_mesh()
            .x_desc("base parameter (number, as in summary.json)")
            .y_desc("relative standard deviation %σ (%)")
            .x_labels(2 * n + 1)
            .x_label_formatter(&label)
            .y_label_formatter(&|v: &f64| crate::output::decimal(*v))
            .label_style(("sans-serif", 16))
            .axis_desc_style(("sans-serif", 18))
            .light_line_style(WHITE.mix(0.0))
            .draw()?;
        for (k, &v) in rel_std.iter().enumerate() {
            let v = if v.is_finite() { v.clamp(lo, hi) } else { hi };
            let style = crate::plot_style::curve_style(usize::from(v > 10.0));
            chart.draw_series([Rectangle::new(
                [(k as f64 + 0.15, lo), (k as f64 + 0.85, v)],
                style.color.filled(),
            )])?;
        }
        chart.draw_series(DashedLineSeries::new(
            [(0.0, 10.0), (n as f64, 10.0)],
            10,
            6,
            limit_style(),
        ))?;
        Ok(())
    })
}
