//! A study's pictures of its best designs, one per task (`best_task_<k>`, k the task's
//! place in the file): a motion's or trajectory's largest actuator force and smallest
//! force index against the fraction of its period, a pose grid's at each pose of the grid,
//! one fixed scale for every task, the rank-1 design drawn last and boldest.

use std::path::Path;

use plotters::prelude::*;
use rayon::prelude::*;

use crate::error::Result;
use crate::plot::figure;
use crate::plot_style::{Drawn, draw_curve, draw_mesh, legend_sample, titled};
use pgk_sim::rank::Entry;
use pgk_sim::simulate::Sample;
use pgk_sim::study::{AxisValue, Study, Task, TaskKind};

/// Image size (pixels).
const SIZE: (u32, u32) = (1500, 960);

/// One best design's envelope curves on one task: `(x, max_i |τ_i|)`, `(x, min_i AFI_i)`.
struct Envelope {
    design: u64,
    axes: Vec<String>,
    force: Vec<(f64, f64)>,
    afi: Vec<(f64, f64)>,
}

/// Most points per curve.
const CURVE_POINTS: usize = 201;

/// Design `d`'s axis values in words, `key = value`, per-leg values in brackets.
fn axes_label(study: &Study, d: u64) -> Vec<String> {
    let choice = study.choice(d);
    study
        .axes
        .iter()
        .zip(&choice)
        .map(|(a, &c)| match &a.values[c] {
            AxisValue::One(x) => format!("{} = {}", a.key, short(*x)),
            AxisValue::Legs(l) => format!(
                "{} = [{}]",
                a.key,
                l.iter().map(|&x| short(x)).collect::<Vec<_>>().join(", ")
            ),
        })
        .collect()
}

/// The largest `|τ_i|` of a sample (N).
fn largest_force(s: &Sample) -> f64 {
    s.tau.iter().fold(0.0, |m: f64, x| m.max(x.abs()))
}

/// The smallest `AFI_i` of a sample (%).
fn smallest_afi(s: &Sample) -> f64 {
    s.afi.iter().copied().fold(f64::INFINITY, f64::min)
}

/// The design's curves on `task`: against `t/T` for a motion, against the pose's number
/// (1, 2, …, in grid order) for a pose grid; `None` where the design or the task fails.
fn envelope(study: &Study, task: &Task, e: &Entry) -> Option<Envelope> {
    let robot = study.design(e.design).ok()?;
    let points: Vec<(f64, &Sample)>;
    let samples: Vec<Sample>;
    let run;
    match &task.kind {
        TaskKind::Poses(grid) => {
            let model =
                pgk_generated::Robot::new(robot.design.params(), pgk_generated::Convention::Rpy)
                    .ok()?;
            samples = grid.samples(&model, &robot.capacities(), &task.name).ok()?;
            points = samples
                .iter()
                .enumerate()
                .map(|(k, s)| ((k + 1) as f64, s))
                .collect();
        }
        _ => {
            run = task.run(&robot)?.ok()?;
            let (start, period) = (run.motion.start(), run.motion.duration());
            let n = run.samples.len();
            let step = n.div_ceil(CURVE_POINTS).max(1);
            points = (0..n)
                .filter(|&i| i % step == 0 || i + 1 == n)
                .map(|i| {
                    let s = &run.samples[i];
                    ((s.state.t - start) / period, s)
                })
                .collect();
        }
    }
    Some(Envelope {
        design: e.design,
        axes: axes_label(study, e.design),
        force: points.iter().map(|&(x, s)| (x, largest_force(s))).collect(),
        afi: points.iter().map(|&(x, s)| (x, smallest_afi(s))).collect(),
    })
}

/// `best_task_<k>.png` for each task (k its place in the file, from 1): the best
/// designs' largest actuator force and smallest force index, one scale for all tasks.
pub fn draw(study: &Study, out: &Path, entries: &[Entry]) -> Result<()> {
    let best: Vec<&Entry> = entries.iter().take(study.rank.best).collect();
    // The best designs' curves, task by task side by side.
    let per_task: Vec<Vec<Envelope>> = study
        .tasks
        .par_iter()
        .map(|task| {
            best.iter()
                .filter_map(|e| envelope(study, task, e))
                .collect()
        })
        .collect();
    // One scale for every task.
    let all = || per_task.iter().flatten();
    let f_max = all()
        .flat_map(|e| e.force.iter().map(|p| p.1))
        .fold(0.0, f64::max);
    let a_min = all()
        .flat_map(|e| e.afi.iter().map(|p| p.1))
        .fold(0.0, f64::min);
    let drawn: Vec<Result<()>> = per_task
        .par_iter()
        .enumerate()
        .filter(|(_, curves)| !curves.is_empty())
        .map(|(t, curves)| {
            let task = &study.tasks[t];
            let (x_label, x_range) = match &task.kind {
                TaskKind::Poses(grid) => (
                    "pose of the grid, in grid order (the last coordinate fastest)".to_owned(),
                    (1.0, grid.len().max(2) as f64),
                ),
                _ => ("time over the task's period t/T (1)".to_owned(), (0.0, 1.0)),
            };
            let title = format!(
                "task `{}`: the best {} designs, largest |τ_i| and smallest AFI_i over the legs",
                task.name,
                curves.len()
            );
            let stem = out.join(format!("best_task_{}", t + 1));
            figure(&stem, SIZE, |root| {
                envelopes(
                    root,
                    &title,
                    curves,
                    (&x_label, x_range),
                    (f_max * 1.05, a_min - 5.0),
                )
            })?;
            Ok(())
        })
        .collect();
    drawn.into_iter().collect()
}

fn envelopes<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    curves: &[Envelope],
    (x_label, (x0, x1)): (&str, (f64, f64)),
    (f_max, a_min): (f64, f64),
) -> Drawn<DB> {
    let body = titled(root, title, 24)?;
    let (plots, legend) = body.split_horizontally(1040);
    let panels = plots.split_evenly((2, 1));
    let specs = [
        (
            "largest actuator force max_i |τ_i| (N)",
            0.0,
            f_max.max(1.0),
        ),
        (
            "smallest force index min_i AFI_i (%)",
            a_min.min(-5.0),
            105.0,
        ),
    ];
    for (p, (area, (label, y0, y1))) in panels.iter().zip(specs).enumerate() {
        let mut chart = ChartBuilder::on(area)
            .margin(20)
            .margin_right(30)
            .x_label_area_size(50)
            .y_label_area_size(100)
            .build_cartesian_2d(x0..x1, y0..y1)?;
        draw_mesh(&mut chart, (x_label, label), (10, 8), 18, None)?;
        if p == 1 {
            // AFI below 0: the force exceeds the capacity.
            chart.draw_series(std::iter::once(Rectangle::new(
                [(x0, y0), (x1, 0.0)],
                RED.mix(0.06).filled(),
            )))?;
            chart.draw_series(LineSeries::new(
                [(x0, 0.0), (x1, 0.0)],
                BLACK.mix(0.6).stroke_width(2),
            ))?;
        }
        // The rank-1 design last, on top of the others, in the widest line.
        for (k, e) in curves.iter().enumerate().rev() {
            let pts = if p == 0 { &e.force } else { &e.afi };
            draw_curve(&mut chart, pts, k, curves.len())?;
        }
    }
    // One legend for both panels, beside them: rank, design, its axis values.
    let mut y = 40;
    for (k, e) in curves.iter().enumerate() {
        legend_sample(&legend, (10, y + 10), 60, k)?;
        let rank = if k == 0 {
            format!("rank 1: design {} (on top)", e.design)
        } else {
            format!("rank {}: design {}", k + 1, e.design)
        };
        legend.draw(&Text::new(rank, (80, y), ("sans-serif", 19).into_font()))?;
        for (i, part) in e.axes.iter().enumerate() {
            legend.draw(&Text::new(
                part.to_owned(),
                (80, y + 24 * (i as i32 + 1)),
                ("sans-serif", 16).into_font(),
            ))?;
        }
        y += 24 * (e.axes.len() as i32 + 1) + 16;
    }
    legend.draw(&PathElement::new(
        vec![(10, y + 10), (70, y + 10)],
        BLACK.mix(0.6).stroke_width(2),
    ))?;
    legend.draw(&Text::new(
        "AFI = 0: at capacity (shaded: over)",
        (80, y),
        ("sans-serif", 17).into_font(),
    ))?;
    Ok(())
}

/// `x` with at most four decimals, trailing zeros dropped, never `-0`.
pub(crate) fn short(x: f64) -> String {
    let s = format!("{x:.4}");
    let t = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        &s
    };
    if t == "-0" { "0".into() } else { t.to_owned() }
}
