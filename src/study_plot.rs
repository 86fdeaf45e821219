//! A study's pictures: each axis against the objective and the Pareto front of the two
//! objectives (the best designs' curves per task are [`crate::study_curves`]'s).
//!
//! Scatter plots draw at most [`MAX_POINTS`] designs: all of them when there are fewer,
//! otherwise every k-th by rank (the best one always), and the title says how many of how
//! many. Infeasible designs are not drawn; the title counts them. The legend is in the
//! headline, above the plot area, so it never covers a design. In the picture of one
//! axis the designs are coloured and marked by another axis with few values, and set side
//! by side within a column where the axis has few values, so that the designs of one
//! column are told apart.

use crate::study_curves::short;
use std::collections::{HashMap, HashSet};
use std::path::Path;

use plotters::prelude::*;
use rayon::prelude::*;

use crate::error::Result;
use crate::plot::figure;
use crate::plot_style::{Drawn, Key, Swatch, draw_markers, draw_mesh, headline};
use pgk_sim::rank::Entry;
use pgk_sim::study::{AxisValue, Study};

/// Most designs one scatter plot draws.
pub const MAX_POINTS: usize = 5_000;

/// Most values an axis may have to colour another axis's picture.
const MAX_GROUPS: usize = 8;

/// Most distinct values of an axis whose columns are spread by group.
const MAX_COLUMNS: usize = 20;

/// Image size (pixels).
const SIZE: (u32, u32) = (1500, 960);

/// The entries drawn: all, or every k-th by rank.
fn drawn(entries: &[Entry]) -> Vec<&Entry> {
    let step = entries.len().div_ceil(MAX_POINTS).max(1);
    entries.iter().step_by(step).collect()
}

/// `[lo, hi]` of `values` padded by 5 % (a unit span around a single value).
fn span(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if lo > hi {
        return (0.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(hi.abs().max(1.0) * 1e-3);
    (lo - pad, hi + pad)
}

/// Draws every picture of a study into `out`, side by side (each picture is one file's
/// bytes whichever thread draws it; the first error in picture order is returned).
pub fn draw(study: &Study, out: &Path, entries: &[Entry]) -> Result<()> {
    let infeasible = study.designs() - entries.len() as u64;
    let shown = drawn(entries);
    let count = format!(
        "{} of {} feasible designs drawn; {infeasible} infeasible not drawn",
        shown.len(),
        entries.len()
    );
    let objective = metric_label(study.rank.objective);
    let axes = || -> Result<()> {
        let drawn: Vec<Result<()>> = (0..study.axes.len())
            .into_par_iter()
            .map(|k| axis_figure(study, out, entries, &shown, &count, &objective, k))
            .collect();
        drawn.into_iter().collect()
    };
    let rest = || -> Result<()> {
        if let Some(second) = study.rank.second {
            let points: Vec<(f64, f64)> = shown
                .iter()
                .filter_map(|e| Some((e.objective, e.second?)))
                .collect();
            let mut front: Vec<(f64, f64)> = entries
                .iter()
                .filter(|e| e.pareto)
                .filter_map(|e| Some((e.objective, e.second?)))
                .collect();
            front.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
            let title = format!("Pareto front ({count}; {} on the front)", front.len());
            let groups = [Group {
                name: "a feasible design".into(),
                points,
            }];
            figure(&out.join("pareto"), SIZE, |root| {
                scatter(
                    root,
                    &title,
                    &groups,
                    (None, &front),
                    (&objective, &metric_label(second)),
                    &[],
                )
            })?;
        }
        crate::study_curves::draw(study, out, entries)
    };
    let (axes, rest) = rayon::join(axes, rest);
    axes.and(rest)
}

/// The distinct values of `values`, in the order they first appear, and for each value
/// its place among them. Linear in the number of values: a sampled study's axis holds one
/// value per design (10⁵ and more).
fn distinct(values: &[AxisValue]) -> (Vec<&AxisValue>, Vec<usize>) {
    let mut seen: HashMap<[u64; 6], usize> = HashMap::new();
    let mut out: Vec<&AxisValue> = Vec::new();
    let place = values
        .iter()
        .map(|v| {
            *seen.entry(bits(v)).or_insert_with(|| {
                out.push(v);
                out.len() - 1
            })
        })
        .collect();
    (out, place)
}

/// `v`'s numbers as bits, equal exactly when the values are (`-0` as `0`).
fn bits(v: &AxisValue) -> [u64; 6] {
    let b = |x: f64| (x + 0.0).to_bits();
    match v {
        AxisValue::One(x) => [b(*x), 0, 0, 0, 0, u64::MAX],
        AxisValue::Legs(l) => l.map(b),
    }
}

/// How many distinct values `values` has, counted up to `limit + 1`.
fn count_distinct(values: &[AxisValue], limit: usize) -> usize {
    let mut seen: HashSet<[u64; 6]> = HashSet::new();
    for v in values {
        seen.insert(bits(v));
        if seen.len() > limit {
            break;
        }
    }
    seen.len()
}

/// The axis other than `k` that colours `k`'s picture: the one with the fewest distinct
/// values, at least 2 and at most [`MAX_GROUPS`] (the first such in the file), if any.
fn colour_axis(study: &Study, k: usize) -> Option<usize> {
    (0..study.axes.len())
        .filter(|&j| j != k)
        .map(|j| (count_distinct(&study.axes[j].values, MAX_GROUPS), j))
        .filter(|&(n, _)| (2..=MAX_GROUPS).contains(&n))
        .min()
        .map(|(_, j)| j)
}

/// Designs drawn alike: their legend words and `(x, objective)` points.
struct Group {
    name: String,
    points: Vec<(f64, f64)>,
}

/// The picture of axis `k` against the objective, `shown` the entries drawn and `count`
/// the title's count of them.
fn axis_figure(
    study: &Study,
    out: &Path,
    entries: &[Entry],
    shown: &[&Entry],
    count: &str,
    objective: &str,
    k: usize,
) -> Result<()> {
    let axis = &study.axes[k];
    let per_leg = axis.values.iter().any(|v| matches!(v, AxisValue::Legs(_)));
    let unit = pgk_sim::robot_file::unit(&axis.key).unwrap_or("1");
    // An axis with per-leg values is categorical: its distinct values, in the order
    // they first appear, at x = 0, 1, 2, … and named on the axis.
    let (columns, column_of) = distinct(&axis.values);
    // A numeric axis's value (without per-leg values, every value is one number).
    let number = |v: &AxisValue| match v {
        AxisValue::One(x) => *x,
        AxisValue::Legs(l) => l[0],
    };
    let x_of = |i: usize| {
        if per_leg {
            column_of[i] as f64
        } else {
            number(&axis.values[i])
        }
    };
    let x_name = if per_leg {
        format!("{}, legs 1–6 ({unit})", axis.key)
    } else {
        format!("{} ({unit})", axis.key)
    };
    let categories: Vec<String> = if per_leg {
        columns.iter().map(|v| value_label(v)).collect()
    } else {
        Vec::new()
    };
    // The designs of one column set apart by the colouring axis's value: by a fraction
    // of the smallest gap between columns.
    let by = colour_axis(study, k).map(|j| (j, distinct(&study.axes[j].values)));
    let groups_n = by.as_ref().map_or(1, |(_, (values, _))| values.len());
    let mut xs: Vec<f64> = if per_leg {
        (0..columns.len()).map(|c| c as f64).collect()
    } else {
        columns.iter().map(|v| number(v)).collect()
    };
    xs.sort_by(f64::total_cmp);
    let gap = xs
        .windows(2)
        .map(|w| w[1] - w[0])
        .filter(|d| *d > 0.0)
        .fold(f64::INFINITY, f64::min);
    let spread = if columns.len() <= MAX_COLUMNS && gap.is_finite() && groups_n > 1 {
        0.6 * gap / groups_n as f64
    } else {
        0.0
    };
    let group_of = |e: &Entry| -> usize {
        by.as_ref()
            .map_or(0, |(j, (_, place))| place[study.choice(e.design)[*j]])
    };
    let point = |e: &Entry| {
        let g = group_of(e) as f64 - (groups_n as f64 - 1.0) / 2.0;
        (x_of(study.choice(e.design)[k]) + g * spread, e.objective)
    };
    let mut groups: Vec<Group> = match &by {
        Some((j, (values, _))) => values
            .iter()
            .map(|v| Group {
                name: format!("{} = {}", study.axes[*j].key, value_label(v)),
                points: Vec::new(),
            })
            .collect(),
        None => vec![Group {
            name: "a feasible design".into(),
            points: Vec::new(),
        }],
    };
    for e in shown {
        groups[group_of(e)].points.push(point(e));
    }
    let best = entries.first().map(point);
    let title = format!("objective against {} ({count})", axis.key);
    let stem = out.join(format!("objective_vs_{}", file_safe(&axis.key)));
    figure(&stem, SIZE, |root| {
        scatter(
            root,
            &title,
            &groups,
            (best, &[]),
            (&x_name, objective),
            &categories,
        )
    })?;
    Ok(())
}

/// A metric's axis label: the design's worst value, with the unit.
fn metric_label(m: pgk_sim::metric::Metric) -> String {
    let worst = match m.worse() {
        pgk_sim::metric::Worse::Lower => "smallest",
        _ => "largest",
    };
    let over = if m.per_actuator() {
        "tasks and legs"
    } else {
        "tasks"
    };
    format!("{worst} {} over {over} ({})", m.key(), m.unit())
}

/// An axis value for a label: the number, or the six legs' numbers.
pub(crate) fn value_label(v: &AxisValue) -> String {
    match v {
        AxisValue::One(x) => short(*x),
        AxisValue::Legs(l) => l.iter().map(|&x| short(x)).collect::<Vec<_>>().join(", "),
    }
}

/// A file-name-safe form of a key: letters, digits, `_` and `-` kept, others `_`.
fn file_safe(key: &str) -> String {
    key.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '_' | '-') {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// A point of a scatter plot (its axes' units).
type Point = (f64, f64);

/// A tick label's text.
type Format<'a> = &'a dyn Fn(&f64) -> String;

/// The grey of the designs of a picture with one group.
const GREY: RGBColor = RGBColor(110, 110, 110);
/// The Pareto front's colour.
const FRONT: RGBColor = RGBColor(213, 94, 0);

/// A scatter plot of `groups` (one group in grey dots, several in [`draw_markers`]'s
/// marker styles), the best design ringed, a front drawn as a line, the legend in the
/// headline.
fn scatter<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    groups: &[Group],
    (best, front): (Option<Point>, &[Point]),
    (x_label, y_label): (&str, &str),
    categories: &[String],
) -> Drawn<DB> {
    let one = groups.len() == 1;
    let mut keys: Vec<Key> = groups
        .iter()
        .enumerate()
        .map(|(g, group)| {
            let swatch = if one {
                Swatch::Dot(GREY)
            } else {
                Swatch::Marker(g)
            };
            Key(swatch, group.name.clone())
        })
        .collect();
    if !front.is_empty() {
        keys.push(Key(Swatch::Line(FRONT), "Pareto front".into()));
    }
    if best.is_some() {
        keys.push(Key(Swatch::Ring(BLACK), "the best design".into()));
    }
    let body = headline(root, title, &keys)?;
    let all = || groups.iter().flat_map(|g| g.points.iter()).chain(front);
    let (x0, x1) = if categories.is_empty() {
        span(all().map(|p| p.0))
    } else {
        (-0.5, categories.len() as f64 - 0.5)
    };
    let (y0, y1) = span(all().map(|p| p.1));
    let mut chart = ChartBuilder::on(&body)
        .margin(20)
        .margin_right(40)
        .x_label_area_size(60)
        .y_label_area_size(110)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    let category = |x: &f64| {
        let k = x.round();
        if (x - k).abs() < 1e-6 && k >= 0.0 {
            categories.get(k as usize).cloned().unwrap_or_default()
        } else {
            String::new()
        }
    };
    let (x_labels, x_format): (usize, Option<Format<'_>>) = if categories.is_empty() {
        (10, None)
    } else {
        (categories.len() * 2 + 1, Some(&category))
    };
    draw_mesh(&mut chart, (x_label, y_label), (x_labels, 10), 20, x_format)?;
    for (g, group) in groups.iter().enumerate() {
        if one {
            chart.draw_series(
                group
                    .points
                    .iter()
                    .map(|&p| Circle::new(p, 4, GREY.mix(0.5).filled())),
            )?;
        } else {
            draw_markers(&mut chart, &group.points, g)?;
        }
    }
    if !front.is_empty() {
        chart.draw_series(LineSeries::new(
            front.iter().copied(),
            FRONT.stroke_width(3),
        ))?;
        chart.draw_series(front.iter().map(|&p| Circle::new(p, 6, FRONT.filled())))?;
    }
    if let Some(b) = best {
        chart.draw_series(std::iter::once(Circle::new(b, 13, BLACK.stroke_width(3))))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distinct_values_keep_their_first_order_and_each_value_its_place() {
        let legs = AxisValue::Legs([30.0, -30.0, 30.0, -30.0, 30.0, -30.0]);
        let values = [
            AxisValue::One(0.5),
            legs.clone(),
            AxisValue::One(-0.0),
            AxisValue::One(0.5),
            AxisValue::One(0.0),
            legs.clone(),
        ];
        let (out, place) = distinct(&values);
        assert_eq!(out, [&values[0], &values[1], &values[2]]);
        assert_eq!(place, [0, 1, 2, 0, 2, 1]);
        assert_eq!(count_distinct(&values, 8), 3);
        assert_eq!(
            count_distinct(&values, 1),
            2,
            "counted up to the limit and one more"
        );
    }
}
