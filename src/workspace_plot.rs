//! The pictures of `pgk workspace` (docs/model.md section 13), SVG and PNG as every plot
//! of pgk ([`crate::plot`]): `slices` (horizontal layers at six heights through the
//! inside, coloured by `1/cond₂(J)`, the outside by reason), `section` (the vertical
//! section through the box's centre, X against Z) and `inside_3d` (the inside from two
//! directions). Axes in metres; one colour scale, with the same limits, in every picture.

use std::path::Path;

use pgk_sim::workspace::{Point, Reason, Summary, Workspace};
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::error::Result;
use crate::plot::figure;
use crate::plot_style::{Drawn, tick, titled};

/// Most cells drawn along a side of a slice or the section (the grid is sampled beyond).
const MAX_CELLS: usize = 140;

/// Most points of the inside kept for the 3-D view.
const MAX_CLOUD: usize = 24_000;

/// How many heights the slices show.
const SLICES: usize = 6;

/// One cell as the pictures need it.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Cell {
    reason: Option<Reason>,
    inverse_condition: f64,
}

impl Cell {
    const UNSET: Cell = Cell {
        reason: Some(Reason::Reach),
        inverse_condition: f64::NAN,
    };

    fn of(p: &Point) -> Cell {
        Cell {
            reason: p.reason,
            inverse_condition: p.inverse_condition,
        }
    }
}

/// What the pictures keep of a scan: the section through the box's centre and a
/// regular sample of the inside.
#[derive(Clone, Debug)]
pub struct Pictures {
    counts: [usize; 3],
    /// The layer of Y the section is (the middle one).
    row: usize,
    /// `n_x × n_z` cells, Z-major.
    section: Vec<Cell>,
    /// The inside's sample: every `stride`-th cell along each axis.
    stride: usize,
    cloud: Vec<([f64; 3], f64)>,
}

impl Pictures {
    /// Nothing kept yet, for the scan of `w`.
    pub fn new(w: &Workspace) -> Pictures {
        let counts = w.counts();
        let mut stride = 1;
        while counts
            .iter()
            .map(|&n| n.div_ceil(stride))
            .product::<usize>()
            > MAX_CLOUD
        {
            stride += 1;
        }
        Pictures {
            counts,
            row: counts[1] / 2,
            section: vec![Cell::UNSET; counts[0] * counts[2]],
            stride,
            cloud: Vec::new(),
        }
    }

    /// Keeps what it needs of the scan's `points`, the first of which is point `first`.
    pub fn keep(&mut self, w: &Workspace, first: u64, points: &[Point]) {
        let _ = w;
        let [nx, ny, _] = self.counts.map(|n| n as u64);
        for (k, p) in (first..).zip(points) {
            let (i, j, l) = (k % nx, (k / nx) % ny, k / (nx * ny));
            let (i, j, l) = (i as usize, j as usize, l as usize);
            if j == self.row {
                self.section[l * self.counts[0] + i] = Cell::of(p);
            }
            let s = self.stride;
            if p.inside() && i % s == 0 && j % s == 0 && l % s == 0 {
                self.cloud.push((p.position, p.inverse_condition));
            }
        }
    }

    /// Draws the three pictures into `dir`.
    pub fn draw(&self, w: &Workspace, summary: &Summary, name: &str, dir: &Path) -> Result<()> {
        let g = w.grid();
        let [nx, ny, nz] = self.counts;
        // The heights: evenly through the inside's layers (the box's without an inside).
        let (lo, hi) = match summary.inside_bounds_m {
            Some(b) => (layer_of(w, b[2][0]), layer_of(w, b[2][1])),
            None => (0, nz - 1),
        };
        let mut layers: Vec<usize> = (0..SLICES)
            .map(|s| lo + ((hi - lo) as f64 * (s as f64 + 0.5) / SLICES as f64) as usize)
            .collect();
        layers.dedup();
        let slices: Vec<(f64, Vec<Cell>)> = layers
            .iter()
            .map(|&l| (g.centre(2, l), w.layer(l).iter().map(Cell::of).collect()))
            .collect();
        let scale = Scale::of(
            slices
                .iter()
                .flat_map(|s| s.1.iter())
                .chain(&self.section)
                .filter(|c| c.reason.is_none())
                .map(|c| c.inverse_condition)
                .chain(self.cloud.iter().map(|c| c.1)),
        );
        let orientation = g
            .orientation
            .map(|a| crate::output::decimal(pgk_sim::points::snapped(a.to_degrees())));
        let at = format!(
            "{name}, orientation ({}, {}, {})°, step {} mm",
            orientation[0],
            orientation[1],
            orientation[2],
            fmt(g.step * 1e3)
        );
        let xy = [g.bounds[0], g.bounds[1]];
        figure(&dir.join("slices"), (1800, 1160), |root| {
            let body = titled(root, &format!("Workspace slices at constant Z: {at}"), 26)?;
            let (panels, side) = body.split_horizontally(1800 - 250);
            let rows = panels.split_evenly((2, 3));
            for (area, (z, cells)) in rows.iter().zip(&slices) {
                heat_map(
                    area,
                    &format!("Z = {} m", fmt(*z)),
                    cells,
                    [nx, ny],
                    xy,
                    ("X (m)", "Y (m)"),
                    &scale,
                )?;
            }
            key(&side, &scale)
        })?;
        let y = g.centre(1, self.row);
        figure(&dir.join("section"), (1400, 1100), |root| {
            let body = titled(
                root,
                &format!("Workspace section at Y = {} m: {at}", fmt(y)),
                24,
            )?;
            let (area, side) = body.split_horizontally(1400 - 250);
            heat_map(
                &area,
                "",
                &self.section,
                [nx, nz],
                [g.bounds[0], g.bounds[2]],
                ("X (m)", "Z (m)"),
                &scale,
            )?;
            key(&side, &scale)
        })?;
        figure(&dir.join("inside_3d"), (1800, 950), |root| {
            let body = titled(
                root,
                &format!(
                    "Workspace, the inside seen from two directions ({} of {} points): {at}",
                    self.cloud.len(),
                    summary.inside
                ),
                24,
            )?;
            let (views, side) = body.split_horizontally(1800 - 250);
            let (a, b) = views.split_horizontally((1800 - 250) / 2);
            for (area, azimuth) in [(a, 30.0), (b, 120.0)] {
                cloud(&area, &self.cloud, g.bounds, azimuth, &scale)?;
            }
            key(&side, &scale)
        })?;
        Ok(())
    }
}

/// The layer of Z whose centre is `z` (m).
fn layer_of(w: &Workspace, z: f64) -> usize {
    let g = w.grid();
    let l = ((z - g.bounds[2][0]) / g.step - 0.5).round();
    (l.max(0.0) as usize).min(w.counts()[2] - 1)
}

/// `x` with at most four decimals, trailing zeros dropped.
fn fmt(x: f64) -> String {
    let s = format!("{x:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

/// The colour scale of `1/cond₂(J)`: limits from the values drawn (the same in every
/// picture).
#[derive(Clone, Copy, Debug)]
struct Scale {
    lo: f64,
    hi: f64,
}

impl Scale {
    fn of(values: impl Iterator<Item = f64>) -> Scale {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for v in values.filter(|v| v.is_finite()) {
            lo = lo.min(v);
            hi = hi.max(v);
        }
        if lo.partial_cmp(&hi) != Some(std::cmp::Ordering::Less) {
            // One value or none: a span around it.
            let c = if lo.is_finite() { lo } else { 0.5 };
            (lo, hi) = ((c - 0.01).max(0.0), c + 0.01);
        }
        Scale { lo, hi }
    }

    fn colour(&self, v: f64) -> RGBColor {
        viridis(((v - self.lo) / (self.hi - self.lo)).clamp(0.0, 1.0))
    }
}

/// The viridis colour map at `t ∈ [0, 1]` (linear between nine of its colours).
fn viridis(t: f64) -> RGBColor {
    const STOPS: [(u8, u8, u8); 9] = [
        (68, 1, 84),
        (71, 44, 122),
        (59, 81, 139),
        (44, 113, 142),
        (33, 144, 141),
        (39, 173, 129),
        (92, 200, 99),
        (170, 220, 50),
        (253, 231, 37),
    ];
    let x = t * 8.0;
    let k = (x.floor() as usize).min(7);
    let f = x - k as f64;
    let mix = |a: u8, b: u8| (f64::from(a) + f * (f64::from(b) - f64::from(a))).round() as u8;
    let (a, b) = (STOPS[k], STOPS[k + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// The colour of an outside cell, by its reason.
fn reason_colour(r: Reason) -> RGBColor {
    match r {
        Reason::Reach => RGBColor(225, 225, 225),
        Reason::Stroke => RGBColor(196, 176, 140),
        Reason::JointAngle => RGBColor(240, 150, 200),
        Reason::Clearance => RGBColor(230, 85, 55),
        Reason::Conditioning => RGBColor(105, 105, 105),
    }
}

fn cell_colour(c: &Cell, scale: &Scale) -> RGBColor {
    match c.reason {
        None => scale.colour(c.inverse_condition),
        Some(r) => reason_colour(r),
    }
}

/// A map of `cells` (`n[0] × n[1]`, the first axis fastest) over the ranges `span`,
/// sampled to at most [`MAX_CELLS`] along each side (each drawn cell the colour of its
/// lower-left grid cell, as large as the cells it stands for).
fn heat_map<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    caption: &str,
    cells: &[Cell],
    n: [usize; 2],
    span: [[f64; 2]; 2],
    (x_label, y_label): (&str, &str),
    scale: &Scale,
) -> Drawn<DB> {
    let mut builder = ChartBuilder::on(area);
    builder
        .margin(14)
        .x_label_area_size(48)
        .y_label_area_size(70);
    if !caption.is_empty() {
        builder.caption(caption, ("sans-serif", 22));
    }
    let mut chart = builder.build_cartesian_2d(span[0][0]..span[0][1], span[1][0]..span[1][1])?;
    let (xs, ys) = (span[0][1] - span[0][0], span[1][1] - span[1][0]);
    let xf = |v: &f64| tick(*v, xs);
    let yf = |v: &f64| tick(*v, ys);
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .x_labels(6)
        .y_labels(6)
        .x_label_formatter(&xf)
        .y_label_formatter(&yf)
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18))
        .draw()?;
    let stride = n[0].max(n[1]).div_ceil(MAX_CELLS).max(1);
    let (dx, dy) = (
        (span[0][1] - span[0][0]) / n[0] as f64,
        (span[1][1] - span[1][0]) / n[1] as f64,
    );
    let rects = (0..n[1]).step_by(stride).flat_map(|b| {
        (0..n[0]).step_by(stride).map(move |a| {
            let c = &cells[b * n[0] + a];
            let x0 = span[0][0] + a as f64 * dx;
            let y0 = span[1][0] + b as f64 * dy;
            let x1 = (x0 + stride as f64 * dx).min(span[0][1]);
            let y1 = (y0 + stride as f64 * dy).min(span[1][1]);
            Rectangle::new([(x0, y0), (x1, y1)], cell_colour(c, scale).filled())
        })
    });
    chart.draw_series(rects)?;
    Ok(())
}

/// The colour bar of `scale` and the reasons' colours, in `area`.
fn key<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, scale: &Scale) -> Drawn<DB> {
    let (bar, legend) = area.split_vertically(area.dim_in_pixel().1 * 55 / 100);
    let mut chart = ChartBuilder::on(&bar)
        .margin_top(30)
        .margin_bottom(10)
        .margin_right(150)
        .y_label_area_size(80)
        .caption("1/cond₂(J) (1)", ("sans-serif", 18))
        .build_cartesian_2d(0.0..1.0, scale.lo..scale.hi)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels(6)
        .y_label_formatter(&|v| format!("{v:.3}"))
        .label_style(("sans-serif", 16))
        .draw()?;
    let steps = 100;
    chart.draw_series((0..steps).map(|k| {
        let a = scale.lo + (scale.hi - scale.lo) * k as f64 / steps as f64;
        let b = scale.lo + (scale.hi - scale.lo) * (k + 1) as f64 / steps as f64;
        Rectangle::new([(0.0, a), (1.0, b)], scale.colour(0.5 * (a + b)).filled())
    }))?;
    legend.draw(&Text::new(
        "outside, first failing check:",
        (10, 10),
        ("sans-serif", 16).into_font(),
    ))?;
    for (k, r) in Reason::ALL.into_iter().enumerate() {
        let y = 40 + 30 * k as i32;
        legend.draw(&Rectangle::new(
            [(14, y), (38, y + 20)],
            reason_colour(r).filled(),
        ))?;
        legend.draw(&Rectangle::new([(14, y), (38, y + 20)], BLACK.mix(0.4)))?;
        legend.draw(&Text::new(
            r.name().replace('_', " "),
            (48, y + 1),
            ("sans-serif", 17).into_font(),
        ))?;
    }
    Ok(())
}

/// The inside's sample `points` seen from azimuth `azimuth` (degrees from +X towards
/// +Y) and 25° above, the nearer points drawn last, the box's edges in grey.
fn cloud<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    points: &[([f64; 3], f64)],
    bounds: [[f64; 2]; 3],
    azimuth: f64,
    scale: &Scale,
) -> Drawn<DB> {
    let (sa, ca) = azimuth.to_radians().sin_cos();
    let (se, ce) = 25f64.to_radians().sin_cos();
    let project = |p: [f64; 3]| {
        let toward = p[0] * ca + p[1] * sa;
        (
            -p[0] * sa + p[1] * ca,
            p[2] * ce - toward * se,
            toward * ce + p[2] * se,
        )
    };
    let corners: Vec<[f64; 3]> = (0..8)
        .map(|k| {
            [
                bounds[0][k & 1],
                bounds[1][(k >> 1) & 1],
                bounds[2][(k >> 2) & 1],
            ]
        })
        .collect();
    let (mut u0, mut u1, mut v0, mut v1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &c in &corners {
        let (u, v, _) = project(c);
        (u0, u1, v0, v1) = (u0.min(u), u1.max(u), v0.min(v), v1.max(v));
    }
    let mut chart = ChartBuilder::on(area)
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(70)
        .caption(
            format!("seen from azimuth {azimuth}°, elevation 25°"),
            ("sans-serif", 20),
        )
        .build_cartesian_2d(u0..u1, v0..v1)?;
    let (us, vs) = (u1 - u0, v1 - v0);
    let uf = |v: &f64| tick(*v, us);
    let vf = |v: &f64| tick(*v, vs);
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("across the view (m)")
        .y_desc("up the view (m)")
        .x_labels(6)
        .y_labels(6)
        .x_label_formatter(&uf)
        .y_label_formatter(&vf)
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18))
        .draw()?;
    let grey = RGBColor(150, 150, 150);
    for a in 0..8usize {
        for bit in [1usize, 2, 4] {
            let b = a | bit;
            if b != a {
                let (pa, pb) = (project(corners[a]), project(corners[b]));
                chart.draw_series(std::iter::once(PathElement::new(
                    vec![(pa.0, pa.1), (pb.0, pb.1)],
                    grey.stroke_width(1),
                )))?;
            }
        }
    }
    let mut order: Vec<(f64, f64, f64, f64)> = points
        .iter()
        .map(|&(p, c)| {
            let (u, v, d) = project(p);
            (d, u, v, c)
        })
        .collect();
    order.sort_by(|a, b| a.0.total_cmp(&b.0));
    chart.draw_series(
        order
            .iter()
            .map(|&(_, u, v, c)| Circle::new((u, v), 3, scale.colour(c).filled())),
    )?;
    Ok(())
}
