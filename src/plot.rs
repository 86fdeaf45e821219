//! Plots of runs: against time, six panels (actuators 1–6) with one curve per run, the
//! capacity drawn as limits and saturation shaded; force against speed with the capacity
//! curve; the all-actuator minimum force index; a top view of the robot. Each is drawn as
//! SVG by plotters and rendered to an anti-aliased PNG by resvg. Text is DejaVu Sans,
//! embedded in the binary (`assets/fonts/`) and outlined for the PNG (`plot_text`), so the
//! plots render the same on a machine without system fonts.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;

use crate::error::{Error, Result};
pub(crate) use crate::plot_style::Drawn;
use crate::plot_style::{
    Chart, Key, Swatch, curve_style, draw_curve, draw_mesh, headline, limit_style,
};
use pgk_sim::simulate::Run;

/// DejaVu Sans (Bitstream Vera license, `assets/fonts/DejaVuSans-LICENSE.txt`).
static FONT: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");

/// The quantity a plot shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    /// Actuator forces `τ_i` (N).
    Force,
    /// Actuator force index (%).
    Afi,
}

impl Quantity {
    fn axis(self) -> &'static str {
        match self {
            Quantity::Force => "actuator force τ (N)",
            Quantity::Afi => "actuator force index AFI (%)",
        }
    }

    fn value(self, run: &Run, sample: usize, leg: usize) -> f64 {
        let s = &run.samples[sample];
        match self {
            Quantity::Force => s.tau[leg],
            Quantity::Afi => s.afi[leg],
        }
    }
}

/// Registers the embedded font as `sans-serif` (once).
fn register_font() -> Result<()> {
    static DONE: OnceLock<bool> = OnceLock::new();
    let ok = *DONE.get_or_init(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, FONT).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(Error::Plot {
            path: "assets/fonts/DejaVuSans.ttf".into(),
            message: "the embedded font is invalid".into(),
        })
    }
}

/// Most points drawn per curve.
const MAX_POINTS: usize = 101;

/// Image size (pixels).
const SIZE: (u32, u32) = (1500, 960);

/// Writes `<stem>.svg` and `<stem>.png`: `quantity` of each run (curves styled by
/// [`plot_style::curve_style`]) against time for actuators 1–6. The x axis is `t` (s)
/// when the runs share one period, else `t/T`.
pub fn plot(runs: &[Run], quantity: Quantity, title: &str, stem: &Path) -> Result<Vec<PathBuf>> {
    figure(stem, SIZE, |root| draw(root, runs, quantity, title))
}

/// Draws `f` into `<stem>.svg` and renders that to `<stem>.png`.
pub(crate) fn figure(
    stem: &Path,
    size: (u32, u32),
    f: impl for<'a> Fn(&DrawingArea<SVGBackend<'a>, Shift>) -> Drawn<SVGBackend<'a>>,
) -> Result<Vec<PathBuf>> {
    register_font()?;
    let svg = stem.with_extension("svg");
    let png = stem.with_extension("png");
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, size).into_drawing_area();
        f(&root).map_err(|e| plot_error(&svg, e))?;
        root.present().map_err(|e| plot_error(&svg, e))?;
    }
    crate::output::write(&svg, &text)?;
    render_png(&text, &png)?;
    Ok(vec![svg, png])
}

/// Renders SVG `text` to the PNG file `png`, anti-aliased, its text outlined from the
/// embedded font (so the result does not depend on the machine's fonts).
fn render_png(text: &str, png: &Path) -> Result<()> {
    let fail = |message: String| Error::Plot {
        path: png.display().to_string(),
        message,
    };
    let (tree, _) = svg_tree(text).map_err(fail)?;
    let size = tree.size().to_int_size();
    let mut pixmap = resvg::tiny_skia::Pixmap::new(size.width(), size.height())
        .ok_or_else(|| fail("empty image".into()))?;
    resvg::render(
        &tree,
        resvg::tiny_skia::Transform::default(),
        &mut pixmap.as_mut(),
    );
    let bytes = pixmap.encode_png().map_err(|e| fail(e.to_string()))?;
    crate::output::write(png, bytes)
}

/// SVG `text` parsed as the PNG is rendered: each text element outlined in the embedded
/// font (`crate::plot_text`) as the path whose id is `pgk-text-K`, and the words of the
/// `K`-th of them.
pub fn svg_tree(text: &str) -> std::result::Result<(resvg::usvg::Tree, Vec<String>), String> {
    let outlined = crate::plot_text::outline(text, FONT)?;
    let opt = resvg::usvg::Options::default();
    let tree = resvg::usvg::Tree::from_str(&outlined.svg, &opt).map_err(|e| e.to_string())?;
    Ok((tree, outlined.words))
}

fn plot_error<E: std::error::Error + Send + Sync>(
    path: &Path,
    e: DrawingAreaErrorKind<E>,
) -> Error {
    Error::Plot {
        path: path.display().to_string(),
        message: e.to_string().replace('\n', " "),
    }
}

/// `max |v_k − v_0|` over samples, actuators and runs `k ≥ 1` sampled alike; `None` for
/// fewer than two runs or different sample counts.
/// `max |v_k − v_0|` over samples, actuators and runs `k ≥ 1` sampled alike; `None` for
/// fewer than two runs or different sample counts.
pub fn largest_difference(runs: &[Run], quantity: Quantity) -> Option<f64> {
    let first = runs.first()?;
    let n = first.samples.len();
    if runs.len() < 2 || runs.iter().any(|r| r.samples.len() != n) {
        return None;
    }
    let mut d: f64 = 0.0;
    for run in &runs[1..] {
        for i in 0..n {
            for leg in 0..6 {
                d = d.max((quantity.value(run, i, leg) - quantity.value(first, i, leg)).abs());
            }
        }
    }
    Some(d)
}

/// `12.34`, `5`, `0.0123` or `1.2e-13`: two decimals at most, trailing zeros dropped.
fn readable(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if v.abs() >= 0.01 {
        crate::plot_style::tick(v, 1.0)
    } else {
        format!("{v:.1e}")
    }
}

/// The keys of `runs`' curves, then the limits `(mark, label)`, then `note` if any.
fn keys(runs: &[Run], (mark, limit): (Swatch, &str), note: Option<String>) -> Vec<Key> {
    let mut keys: Vec<Key> = runs
        .iter()
        .enumerate()
        .map(|(k, r)| Key(Swatch::Curve(k), r.label.clone()))
        .collect();
    keys.push(Key(mark, limit.to_owned()));
    keys.extend(note.map(|n| Key(Swatch::Note, n)));
    keys
}

/// How the runs' time is drawn: against `t` (s) when they share one span of time, else
/// against the fraction of each run's own span `t/T`.
pub(crate) struct TimeAxis {
    same_period: bool,
}

impl TimeAxis {
    /// The axis the runs share.
    pub(crate) fn of(runs: &[Run]) -> TimeAxis {
        let span = |r: &Run| (r.motion.start(), r.motion.duration());
        TimeAxis {
            same_period: runs.windows(2).all(|w| span(&w[0]) == span(&w[1])),
        }
    }

    /// The axis's name, with its unit.
    pub(crate) fn label(&self) -> &'static str {
        if self.same_period {
            "time t (s)"
        } else {
            "normalised time t / T"
        }
    }

    /// The axis's ends.
    pub(crate) fn range(&self, runs: &[Run]) -> (f64, f64) {
        match runs.first() {
            Some(r) if self.same_period => {
                (r.motion.start(), r.motion.start() + r.motion.duration())
            }
            _ => (0.0, 1.0),
        }
    }

    /// Where time `t` of `run` lies on the axis.
    pub(crate) fn at(&self, run: &Run, t: f64) -> f64 {
        if self.same_period {
            t
        } else {
            (t - run.motion.start()) / run.motion.duration()
        }
    }
}

/// At most `n` of `run`'s sample indices, evenly spaced, the last one always.
fn thinned(run: &Run, n: usize) -> impl Iterator<Item = usize> + Clone {
    let len = run.samples.len();
    let step = len.div_ceil(n).max(1);
    (0..len).filter(move |&i| i % step == 0 || i + 1 == len)
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    runs: &[Run],
    quantity: Quantity,
    title: &str,
) -> Drawn<DB> {
    // One grey capacity where the runs share it, else each run's in its colour.
    let shared = runs.windows(2).all(|w| {
        w[0].samples.len() == w[1].samples.len()
            && w[0]
                .samples
                .iter()
                .zip(&w[1].samples)
                .all(|(a, b)| a.capacity == b.capacity)
    });
    let limit = match quantity {
        Quantity::Force if shared => (Swatch::Dashed, "± capacity"),
        Quantity::Force => (Swatch::Dashed, "± capacity (thin, in each curve's colour)"),
        Quantity::Afi => (Swatch::Shaded, "AFI < 0: saturated"),
    };
    let note = largest_difference(runs, quantity).map(|d| {
        let unit = match quantity {
            Quantity::Force => "N",
            Quantity::Afi => "%",
        };
        format!(
            "largest difference from the first curve at equal t/T: {} {unit}",
            readable(d)
        )
    });
    let body = headline(root, title, &keys(runs, limit, note))?;

    let time = TimeAxis::of(runs);
    let (xmin, xmax) = time.range(runs);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut capacity: f64 = 0.0;
    for run in runs {
        for (k, s) in run.samples.iter().enumerate() {
            for leg in 0..6 {
                let v = quantity.value(run, k, leg);
                lo = lo.min(v);
                hi = hi.max(v);
                capacity = capacity.max(s.capacity[leg]);
            }
        }
    }
    if !(lo.is_finite() && hi.is_finite()) {
        (lo, hi) = (0.0, 1.0);
    }
    // Fixed, comparable scales: the forces always show ± the largest capacity, the index
    // always 0 and 100 (and down to −25 %, where saturation begins to show). A force index
    // far below that (a zero capacity reads as the most negative number) is clipped at
    // −500 %: the summary has the exact value.
    let (lo, hi) = match quantity {
        Quantity::Force => {
            let c = if capacity.is_finite() { capacity } else { 0.0 };
            let (lo, hi) = (lo.min(-c), hi.max(c));
            let pad = ((hi - lo) * 0.06).max(0.5);
            (lo - pad, hi + pad)
        }
        Quantity::Afi => (lo.clamp(-500.0, -25.0) - 5.0, hi.max(100.0) + 5.0),
    };
    let panels = body.split_evenly((2, 3));
    for (leg, panel) in panels.iter().enumerate() {
        let mut chart = ChartBuilder::on(panel)
            .caption(format!("actuator {}", leg + 1), ("sans-serif", 22))
            .margin(12)
            .margin_right(28)
            .x_label_area_size(48)
            .y_label_area_size(72)
            .build_cartesian_2d(xmin..xmax, lo..hi)?;
        draw_mesh(
            &mut chart,
            (
                if leg >= 3 { time.label() } else { "" },
                if leg % 3 == 0 { quantity.axis() } else { "" },
            ),
            (6, 8),
            16,
            None,
        )?;
        // The zero line, and the limits: ± the capacity of the first run, or the
        // saturated region of the force index with each run's time over capacity.
        chart.draw_series(LineSeries::new(
            [(xmin, 0.0), (xmax, 0.0)],
            BLACK.mix(0.6).stroke_width(1),
        ))?;
        match quantity {
            Quantity::Force => {
                let drawn = if shared {
                    &runs[..runs.len().min(1)]
                } else {
                    runs
                };
                for (k, run) in drawn.iter().enumerate() {
                    let style = if shared {
                        limit_style()
                    } else {
                        curve_style(k).color.stroke_width(2)
                    };
                    for sign in [1.0, -1.0] {
                        let points: Vec<(f64, f64)> = thinned(run, MAX_POINTS)
                            .map(|i| {
                                let s = &run.samples[i];
                                (time.at(run, s.state.t), sign * s.capacity[leg])
                            })
                            .collect();
                        chart.draw_series(DashedLineSeries::new(points, 10, 6, style))?;
                    }
                }
            }
            Quantity::Afi => {
                shade_saturated(&mut chart, (xmin, xmax), lo)?;
                for (k, run) in runs.iter().enumerate() {
                    let c = curve_style(k).color.mix(0.18).filled();
                    // Consecutive saturated sample intervals merged into one span each.
                    let mut spans: Vec<(f64, f64)> = Vec::new();
                    for w in run.samples.windows(2) {
                        if w[0].afi[leg] < 0.0 || w[1].afi[leg] < 0.0 {
                            let (t0, t1) = (time.at(run, w[0].state.t), time.at(run, w[1].state.t));
                            match spans.last_mut() {
                                Some(last) if last.1 == t0 => last.1 = t1,
                                _ => spans.push((t0, t1)),
                            }
                        }
                    }
                    chart.draw_series(
                        spans
                            .into_iter()
                            .map(|(t0, t1)| Rectangle::new([(t0, lo), (t1, 0.0)], c)),
                    )?;
                }
            }
        }
        for (k, run) in runs.iter().enumerate() {
            // Thick lines are polygonised on integer pixels, where samples closer than a
            // pixel make spikes: draw at most MAX_POINTS of them (the CSV has them all).
            let points: Vec<(f64, f64)> = thinned(run, MAX_POINTS)
                .map(|i| {
                    let s = &run.samples[i];
                    (time.at(run, s.state.t), quantity.value(run, i, leg).max(lo))
                })
                .collect();
            draw_curve(&mut chart, &points, k, runs.len())?;
        }
    }
    Ok(())
}

/// Shades the saturated region `AFI < 0` (down to `lo`) over `[x0, x1]` and draws the
/// zero line.
fn shade_saturated<DB: DrawingBackend>(
    chart: &mut Chart<'_, '_, DB>,
    (x0, x1): (f64, f64),
    lo: f64,
) -> Drawn<DB> {
    chart.draw_series(std::iter::once(Rectangle::new(
        [(x0, lo), (x1, 0.0)],
        RED.mix(0.06).filled(),
    )))?;
    chart.draw_series(LineSeries::new(
        [(x0, 0.0), (x1, 0.0)],
        BLACK.mix(0.6).stroke_width(1),
    ))?;
    Ok(())
}

/// Writes `<stem>.svg` and `<stem>.png`: per actuator, the operating points `(q̇_i, τ_i)`
/// of each run over its motion, against the capacity `±C_i(|q̇|)` of each run's robot
/// (`capacity(run, i, speed)`, N): the picture a motor is chosen from. One scale for all
/// six panels.
pub fn force_speed(
    runs: &[Run],
    capacity: &dyn Fn(usize, usize, f64) -> f64,
    title: &str,
    stem: &Path,
) -> Result<Vec<PathBuf>> {
    figure(stem, SIZE, |root| {
        draw_force_speed(root, runs, capacity, title)
    })
}

fn draw_force_speed<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    runs: &[Run],
    capacity: &dyn Fn(usize, usize, f64) -> f64,
    title: &str,
) -> Drawn<DB> {
    let limit = (Swatch::Dashed, "± capacity C(|q̇|)");
    let body = headline(root, title, &keys(runs, limit, None))?;
    let (mut vmax, mut fmax) = (0.0_f64, 0.0_f64);
    for run in runs {
        for s in &run.samples {
            for leg in 0..6 {
                vmax = vmax.max(s.qd[leg].abs());
                fmax = fmax.max(s.tau[leg].abs()).max(s.capacity[leg]);
            }
        }
    }
    let vmax = if vmax > 0.0 && vmax.is_finite() {
        1.15 * vmax
    } else {
        1.0
    };
    let fmax = if fmax > 0.0 && fmax.is_finite() {
        1.1 * fmax
    } else {
        1.0
    };
    for (leg, panel) in body.split_evenly((2, 3)).iter().enumerate() {
        let mut chart = ChartBuilder::on(panel)
            .caption(format!("actuator {}", leg + 1), ("sans-serif", 22))
            .margin(12)
            .margin_right(28)
            .x_label_area_size(48)
            .y_label_area_size(72)
            .build_cartesian_2d(-vmax..vmax, -fmax..fmax)?;
        draw_mesh(
            &mut chart,
            (
                if leg >= 3 {
                    "actuator velocity q̇ (m/s)"
                } else {
                    ""
                },
                if leg % 3 == 0 {
                    "actuator force τ (N)"
                } else {
                    ""
                },
            ),
            (7, 8),
            16,
            None,
        )?;
        for axis in [[(-vmax, 0.0), (vmax, 0.0)], [(0.0, -fmax), (0.0, fmax)]] {
            chart.draw_series(LineSeries::new(axis, BLACK.mix(0.6).stroke_width(1)))?;
        }
        let n = 200;
        for r in 0..runs.len() {
            for sign in [1.0, -1.0] {
                let points: Vec<(f64, f64)> = (0..=n)
                    .map(|k| {
                        let v = -vmax + 2.0 * vmax * k as f64 / n as f64;
                        (v, sign * capacity(r, leg, v))
                    })
                    .collect();
                chart.draw_series(DashedLineSeries::new(points, 10, 6, limit_style()))?;
            }
        }
        for (k, run) in runs.iter().enumerate() {
            let points: Vec<(f64, f64)> = thinned(run, MAX_POINTS)
                .map(|i| (run.samples[i].qd[leg], run.samples[i].tau[leg]))
                .collect();
            draw_curve(&mut chart, &points, k, runs.len())?;
        }
    }
    Ok(())
}

/// Most buckets of samples a minimum force index curve is drawn from.
const MIN_AFI_BUCKETS: usize = 300;

/// Writes `<stem>.svg` and `<stem>.png`: the all-actuator minimum force index
/// `min_i AFI_i(t)` of each run, the index that accounts for every actuator at once, on the
/// force index's fixed scale with the saturated region shaded, against `t` (s) when the
/// runs share one period, else `t/T`.
pub fn min_afi(runs: &[Run], title: &str, stem: &Path) -> Result<Vec<PathBuf>> {
    figure(stem, (1500, 760), |root| draw_min_afi(root, runs, title))
}

/// `(t, min_i AFI_i)` of `run` on `time`'s axis: at most [`MIN_AFI_BUCKETS`] buckets of
/// samples, each drawn at its smallest index (clipped at −500 %), so that no dip is lost.
fn min_afi_curve(run: &Run, time: &TimeAxis) -> Vec<(f64, f64)> {
    let step = run.samples.len().div_ceil(MIN_AFI_BUCKETS).max(1);
    run.samples
        .chunks(step)
        .filter_map(|c| {
            c.iter()
                .map(|s| (time.at(run, s.state.t), s.afi.min().max(-500.0)))
                .min_by(|a, b| a.1.total_cmp(&b.1))
        })
        .collect()
}

fn draw_min_afi<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    runs: &[Run],
    title: &str,
) -> Drawn<DB> {
    let time = TimeAxis::of(runs);
    let curves: Vec<Vec<(f64, f64)>> = runs.iter().map(|r| min_afi_curve(r, &time)).collect();
    let note = (curves.len() > 1 && curves.iter().all(|c| c.len() == curves[0].len())).then(|| {
        let d = curves[1..]
            .iter()
            .flat_map(|c| c.iter().zip(&curves[0]).map(|(a, b)| (a.1 - b.1).abs()))
            .fold(0.0, f64::max);
        format!(
            "largest difference from the first curve at equal t/T: {} %",
            readable(d)
        )
    });
    let limit = (Swatch::Shaded, "AFI < 0: saturated");
    let body = headline(root, title, &keys(runs, limit, note))?;
    let (x0, x1) = time.range(runs);
    let lo = curves.iter().flatten().map(|p| p.1).fold(-25.0, f64::min) - 5.0;
    let hi = curves.iter().flatten().map(|p| p.1).fold(100.0, f64::max) + 5.0;
    let mut chart = ChartBuilder::on(&body)
        .margin(20)
        .margin_right(40)
        .x_label_area_size(56)
        .y_label_area_size(90)
        .build_cartesian_2d(x0..x1, lo..hi)?;
    draw_mesh(
        &mut chart,
        (time.label(), "min over actuators of AFI_i (%)"),
        (10, 8),
        18,
        None,
    )?;
    shade_saturated(&mut chart, (x0, x1), lo)?;
    for (k, points) in curves.iter().enumerate() {
        draw_curve(&mut chart, points, k, curves.len())?;
    }
    Ok(())
}

/// One panel of [`time_series`]: a y-axis label and named curves `(t, y)`.
#[derive(Clone, Debug)]
pub struct Panel {
    /// Y-axis label, with units.
    pub y_label: String,
    /// `(name, points)` per curve.
    pub series: Vec<(String, Vec<(f64, f64)>)>,
}

/// Writes `<stem>.svg` and `<stem>.png`: the panels stacked vertically against time t (s),
/// every curve with its own style (numbered across the panels) and named in the headline.
pub fn time_series(stem: &Path, title: &str, panels: &[Panel]) -> Result<Vec<PathBuf>> {
    figure(stem, SIZE, |root| draw_series(root, title, panels))
}

fn draw_series<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    panels: &[Panel],
) -> Drawn<DB> {
    let keys: Vec<Key> = panels
        .iter()
        .flat_map(|p| p.series.iter().map(|(name, _)| name.clone()))
        .enumerate()
        .map(|(k, name)| Key(Swatch::Curve(k), name))
        .collect();
    let body = headline(root, title, &keys)?;
    let mut first = 0;
    for (panel, area) in panels
        .iter()
        .zip(body.split_evenly((panels.len().max(1), 1)))
    {
        let pts = panel.series.iter().flat_map(|(_, p)| p.iter());
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for &(x, y) in pts {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        let n = panel.series.len();
        if x0 > x1 {
            first += n;
            continue;
        }
        let pad = ((y1 - y0) * 0.05).max(1e-9);
        let mut chart = ChartBuilder::on(&area)
            .margin(20)
            .margin_right(40)
            .x_label_area_size(50)
            .y_label_area_size(90)
            .build_cartesian_2d(x0..x1.max(x0 + 1e-9), (y0 - pad)..(y1 + pad))?;
        draw_mesh(
            &mut chart,
            ("time t (s)", &panel.y_label),
            (10, 8),
            18,
            None,
        )?;
        for (k, (_, points)) in panel.series.iter().enumerate() {
            draw_curve(&mut chart, points, first + k, first + n)?;
        }
        first += n;
    }
    Ok(())
}
