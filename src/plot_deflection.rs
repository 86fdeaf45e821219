//! The deflection of the tool point against time (docs/model.md section 12): one curve per
//! run of `|δp|` under the run's wrench, in µm, with the task's tolerance drawn where it
//! gives one, and each run's smallest translational stiffness in the legend.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use crate::error::Result;
use crate::plot::{Drawn, PALETTE, figure};
use pgk_sim::simulate::Run;

/// Image size (pixels).
const SIZE: (u32, u32) = (1500, 700);

/// Dash and gap (pixels) of run `k`: solid, dashed, dash-dotted-like short dashes, so the
/// runs differ by line style as well as colour (and print in grey).
fn dashes(k: usize) -> Option<(u32, u32)> {
    [None, Some((16, 8)), Some((6, 6))][k % 3]
}

/// Run `k`'s line: its colour, 3 px.
fn style(k: usize) -> ShapeStyle {
    PALETTE[k % PALETTE.len()].stroke_width(3)
}

/// The tolerance's line: dark grey, dashed.
fn limit_style() -> ShapeStyle {
    BLACK.mix(0.6).stroke_width(2)
}

/// Writes `<stem>.svg` and `<stem>.png`: the deflection of P against time for each run
/// that has its stiffness (runs without are left out; nothing is written when none has).
/// The x axis is `t` (s) when the runs share one span of time, else `t/T`.
pub fn deflection(runs: &[Run], title: &str, stem: &Path) -> Result<Vec<PathBuf>> {
    let with: Vec<&Run> = runs.iter().filter(|r| r.stiffness.is_some()).collect();
    if with.is_empty() {
        return Ok(Vec::new());
    }
    figure(stem, SIZE, |root| draw(root, &with, title))
}

/// A number of µm as a legend writes it: three significant digits, no negative zero.
fn micrometres(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let s = if v >= 100.0 {
        format!("{v:.0}")
    } else if v >= 10.0 {
        format!("{v:.1}")
    } else if v >= 0.01 {
        format!("{v:.2}")
    } else {
        format!("{v:.1e}")
    };
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        "0".into()
    } else {
        s
    }
}

/// A stiffness (N/m) as `3.7e6 N/m`.
fn newtons_per_metre(v: f64) -> String {
    if v > 0.0 && v.is_finite() {
        format!("{v:.2e} N/m")
    } else {
        "0 N/m (singular)".into()
    }
}

/// Tick labels over a range of width `span` with about eight ticks: as many decimals as
/// the tick step needs (`2`, `0.5`, `0.02`), and never `-0`.
fn tick(v: f64, span: f64) -> String {
    let step = span / 8.0;
    let digits = if step > 0.0 && step.is_finite() {
        (-step.log10()).ceil().clamp(0.0, 6.0) as usize
    } else {
        0
    };
    let s = format!("{v:.digits$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_owned()
    } else {
        s
    }
}

/// `label` in lines of at most `width` characters, broken at spaces (a longer word is
/// cut), at most `lines` of them, the last ending in `…` when text is left over.
fn wrap(label: &str, width: usize, lines: usize) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    let mut line = String::new();
    for word in label.split(' ') {
        let fits = line.chars().count() + 1 + word.chars().count() <= width;
        if line.is_empty() || fits {
            if !line.is_empty() {
                line.push(' ');
            }
            line.push_str(word);
        } else {
            out.push(std::mem::take(&mut line));
            line.push_str(word);
        }
    }
    out.push(line);
    let cut = out.len() > lines;
    out.truncate(lines);
    for l in &mut out {
        if l.chars().count() > width {
            *l = l.chars().take(width).collect();
        }
    }
    if cut && let Some(last) = out.last_mut() {
        let keep = last.chars().count().min(width - 1);
        *last = last.chars().take(keep).collect::<String>() + "…";
    }
    out
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    runs: &[&Run],
    title: &str,
) -> Drawn<DB> {
    root.fill(&WHITE)?;
    let (head, body) = root.split_vertically(84);
    // The title inside the canvas: on one line at 30 px if it fits, else broken after its
    // first `: ` and each line shrunk until it fits.
    let room = SIZE.0 - 60;
    let fits = |text: &str, size: u32| {
        head.estimate_text_size(text, &("sans-serif", size).into_text_style(&head))
            .is_ok_and(|(w, _)| w <= room)
    };
    let lines: Vec<String> = if fits(title, 30) {
        vec![title.to_owned()]
    } else {
        match title.split_once(": ") {
            Some((a, b)) => vec![format!("{a}:"), b.to_owned()],
            None => vec![title.to_owned()],
        }
    };
    let size = (12..=if lines.len() == 1 { 30 } else { 26 })
        .rev()
        .find(|&size| lines.iter().all(|l| fits(l, size)))
        .unwrap_or(12);
    for (k, line) in lines.iter().enumerate() {
        head.draw(&Text::new(
            line.clone(),
            (30, 10 + k as i32 * (size as i32 + 8)),
            ("sans-serif", size).into_font(),
        ))?;
    }
    let span = |r: &Run| (r.motion.start(), r.motion.duration());
    let same = runs.windows(2).all(|w| span(w[0]) == span(w[1]));
    let (xmin, xmax, xlabel) = match runs.first() {
        Some(r) if same => (
            r.motion.start(),
            r.motion.start() + r.motion.duration(),
            "time t (s)",
        ),
        _ => (0.0, 1.0, "normalised time t / T"),
    };
    let time = |r: &Run, t: f64| {
        if same {
            t
        } else {
            (t - r.motion.start()) / r.motion.duration()
        }
    };
    let um = |m: f64| m * 1e6;
    let limit = runs
        .iter()
        .filter_map(|r| r.stiffness.and_then(|k| k.limit))
        .fold(f64::NAN, f64::min);
    // A fixed scale from zero: the largest deflection or the tolerance, whichever is
    // larger, with a margin.
    let top = runs
        .iter()
        .flat_map(|r| r.samples.iter().map(|s| s.deflection))
        .filter(|d| d.is_finite())
        .fold(0.0, f64::max)
        .max(if limit.is_nan() { 0.0 } else { limit });
    let hi = if top > 0.0 { um(top) * 1.15 } else { 1.0 };
    let (left, plot) = body.split_horizontally(SIZE.0 as i32 - 470);
    let mut chart = ChartBuilder::on(&left)
        .margin(16)
        .margin_right(30)
        .x_label_area_size(56)
        .y_label_area_size(90)
        .build_cartesian_2d(xmin..xmax, 0.0..hi)?;
    let (xspan, yspan) = (xmax - xmin, hi);
    let xfmt = |v: &f64| tick(*v, xspan);
    let yfmt = |v: &f64| tick(*v, yspan);
    chart
        .configure_mesh()
        .x_desc(xlabel)
        .y_desc("deflection of P |δp| (µm)")
        .x_labels(8)
        .y_labels(8)
        .x_label_formatter(&xfmt)
        .y_label_formatter(&yfmt)
        .label_style(("sans-serif", 18))
        .axis_desc_style(("sans-serif", 20))
        .light_line_style(WHITE.mix(0.0))
        .bold_line_style(BLACK.mix(0.12))
        .draw()?;
    if limit.is_finite() {
        chart.draw_series(DashedLineSeries::new(
            [(xmin, um(limit)), (xmax, um(limit))],
            12,
            8,
            limit_style(),
        ))?;
    }
    for (k, run) in runs.iter().enumerate() {
        let points: Vec<(f64, f64)> = run
            .samples
            .iter()
            .filter(|s| s.deflection.is_finite())
            .map(|s| (time(run, s.state.t), um(s.deflection)))
            .collect();
        match dashes(k) {
            None => chart.draw_series(LineSeries::new(points, style(k)))?,
            Some((dash, gap)) => {
                chart.draw_series(DashedLineSeries::new(points, dash, gap, style(k)))?
            }
        };
    }
    // The legend to the right of the plot: each run's line, label, largest deflection
    // and smallest translational stiffness; then the tolerance.
    let mut y = 40;
    let font = ("sans-serif", 18).into_font();
    for (k, run) in runs.iter().enumerate() {
        let path = vec![(10, y + 9), (60, y + 9)];
        match dashes(k) {
            None => plot.draw(&PathElement::new(path, style(k)))?,
            Some((dash, gap)) => plot.draw(&DashedPathElement::new(path, dash, gap, style(k)))?,
        }
        let mut lines = wrap(&run.label, 34, 2);
        if let Some(s) = run.stiffness {
            lines.push(format!(
                "max {} µm",
                micrometres(um(s.max_deflection.value))
            ));
            lines.push(format!(
                "min stiffness {}",
                newtons_per_metre(s.min_translational_stiffness.value)
            ));
        }
        for (j, l) in lines.iter().enumerate() {
            plot.draw(&Text::new(l.clone(), (70, y + 24 * j as i32), font.clone()))?;
        }
        y += 24 * lines.len() as i32 + 16;
    }
    if limit.is_finite() {
        plot.draw(&DashedPathElement::new(
            vec![(10, y + 9), (60, y + 9)],
            12,
            8,
            limit_style(),
        ))?;
        plot.draw(&Text::new(
            format!("tolerance {} µm", micrometres(um(limit))),
            (70, y),
            font.clone(),
        ))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::{micrometres, tick, wrap};

    #[test]
    fn numbers_read_as_written_and_never_as_negative_zero() {
        assert_eq!(micrometres(0.4123), "0.41");
        assert_eq!(micrometres(12.34), "12.3");
        assert_eq!(micrometres(123.4), "123");
        assert_eq!(micrometres(0.0), "0");
        assert_eq!(tick(-0.0001, 1.0), "0.0");
        assert_eq!(tick(2.5, 4.0), "2.5");
        assert_eq!(tick(4.0, 10.0), "4");
        assert_eq!(tick(14.0, 16.0), "14");
        assert_eq!(tick(-0.0, 100.0), "0");
    }

    #[test]
    fn labels_wrap_at_spaces_and_end_in_an_ellipsis_when_cut() {
        assert_eq!(wrap("a bc def", 4, 3), ["a bc", "def"]);
        assert_eq!(wrap("a bc def gh", 4, 2), ["a bc", "def…"]);
        assert_eq!(wrap("abcdefgh", 4, 2), ["abcd"]);
    }
}
