//! The one look of every plot: the curves' styles (colour, dash pattern, width and marker,
//! chosen so that curves stay apart in greyscale print and where they coincide), the tick
//! labels (the shortest decimal at the axis's precision, never `-0`), the grid, and text
//! fitted to the width it has.
//!
//! **Key design decision:** a curve's style is a function of its index alone
//! ([`curve_style`]), so the k-th variant, robot or design looks the same in every picture
//! of a run; markers are placed at offsets that depend on the index and the number of
//! curves, so coinciding curves show every marker side by side.

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

/// What a drawing function returns.
pub(crate) type Drawn<DB> =
    std::result::Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// A chart with `f64` axes.
pub(crate) type Chart<'a, 'b, DB> =
    ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The marker drawn along a curve.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Marker {
    /// A filled disc.
    Circle,
    /// A filled triangle, apex up.
    Triangle,
    /// A filled square.
    Square,
    /// A filled diamond.
    Diamond,
    /// An upright cross.
    Cross,
}

/// How curve `k` is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct CurveStyle {
    /// Its colour.
    pub color: RGBColor,
    /// Its width (pixels, at least 2).
    pub width: u32,
    /// Dash and gap (pixels), `None` for a solid line.
    pub dash: Option<(u32, u32)>,
    /// Its marker.
    pub marker: Marker,
}

/// The curve styles in order: the Okabe–Ito colours (distinct for colour-blind readers),
/// with grey levels (Rec. 601 luma) 60, 119 and 162 for the first three, each with its
/// own dash pattern and marker; the first is wide and solid, so that the others, drawn on
/// top, stay visible where they coincide with it.
const STYLES: [CurveStyle; 8] = [
    CurveStyle {
        color: RGBColor(0, 72, 156),
        width: 5,
        dash: None,
        marker: Marker::Circle,
    },
    CurveStyle {
        color: RGBColor(213, 94, 0),
        width: 3,
        dash: Some((16, 7)),
        marker: Marker::Triangle,
    },
    CurveStyle {
        color: RGBColor(230, 159, 0),
        width: 3,
        dash: Some((5, 5)),
        marker: Marker::Square,
    },
    CurveStyle {
        color: RGBColor(0, 0, 0),
        width: 2,
        dash: Some((10, 4)),
        marker: Marker::Diamond,
    },
    CurveStyle {
        color: RGBColor(204, 121, 167),
        width: 3,
        dash: None,
        marker: Marker::Cross,
    },
    CurveStyle {
        color: RGBColor(0, 158, 115),
        width: 3,
        dash: Some((24, 8)),
        marker: Marker::Circle,
    },
    CurveStyle {
        color: RGBColor(86, 180, 233),
        width: 3,
        dash: Some((3, 6)),
        marker: Marker::Triangle,
    },
    CurveStyle {
        color: RGBColor(120, 94, 0),
        width: 2,
        dash: None,
        marker: Marker::Square,
    },
];

/// How curve `k` (0-based) is drawn; the styles repeat after eight.
pub(crate) fn curve_style(k: usize) -> CurveStyle {
    STYLES[k % STYLES.len()]
}

/// Markers per curve.
const MARKERS: usize = 8;

/// Marker size (pixels, half the width).
const MARKER_SIZE: i32 = 6;

/// The capacity's line: dark grey, dashed (in legends too).
pub(crate) fn limit_style() -> ShapeStyle {
    BLACK.mix(0.55).stroke_width(2)
}

/// The grid's line.
fn grid_style() -> ShapeStyle {
    BLACK.mix(0.12).stroke_width(1)
}

/// Draws marker `m` of `style` centred at `at` (backend pixels).
fn draw_marker<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    at: (i32, i32),
    style: &CurveStyle,
) -> Drawn<DB> {
    let s = MARKER_SIZE;
    let fill = style.color.filled();
    let edge = WHITE.stroke_width(1);
    let shape: Vec<(i32, i32)> = match style.marker {
        Marker::Circle => {
            area.draw(&Circle::new(at, s, fill))?;
            return area.draw(&Circle::new(at, s, edge));
        }
        Marker::Cross => {
            let line = style.color.stroke_width(3);
            area.draw(&PathElement::new(
                vec![(at.0 - s, at.1), (at.0 + s, at.1)],
                line,
            ))?;
            return area.draw(&PathElement::new(
                vec![(at.0, at.1 - s), (at.0, at.1 + s)],
                line,
            ));
        }
        Marker::Triangle => vec![(0, -s - 1), (s + 1, s), (-s - 1, s)],
        Marker::Square => vec![
            (-s + 1, -s + 1),
            (s - 1, -s + 1),
            (s - 1, s - 1),
            (-s + 1, s - 1),
        ],
        Marker::Diamond => vec![(0, -s - 1), (s + 1, 0), (0, s + 1), (-s - 1, 0)],
    };
    let points: Vec<(i32, i32)> = shape.iter().map(|&(x, y)| (at.0 + x, at.1 + y)).collect();
    let mut outline = points.clone();
    outline.push(points[0]);
    area.draw(&Polygon::new(points, fill))?;
    area.draw(&PathElement::new(outline, edge))
}

/// Draws `points` as curve `k` of `of` curves: its line in its colour, width and dashes,
/// then its markers at fractions of the points that differ between the curves (so
/// coinciding curves show every curve's markers).
pub(crate) fn draw_curve<DB: DrawingBackend>(
    chart: &mut Chart<'_, '_, DB>,
    points: &[(f64, f64)],
    k: usize,
    of: usize,
) -> Drawn<DB> {
    let style = curve_style(k);
    let line = style.color.stroke_width(style.width);
    match style.dash {
        None => chart.draw_series(LineSeries::new(points.iter().copied(), line))?,
        Some((dash, gap)) => chart.draw_series(DashedLineSeries::new(
            points.iter().copied(),
            dash,
            gap,
            line,
        ))?,
    };
    let n = points.len();
    if n < 2 {
        return Ok(());
    }
    let area = chart.plotting_area();
    let (xr, yr) = (area.get_x_range(), area.get_y_range());
    let root = area.strip_coord_spec();
    let of = of.max(1);
    for j in 0..MARKERS {
        let f = (j as f64 + (k % of + 1) as f64 / (of + 1) as f64) / MARKERS as f64;
        let p = points[((f * (n - 1) as f64).round() as usize).min(n - 1)];
        if !(xr.start..=xr.end).contains(&p.0) || !(yr.start..=yr.end).contains(&p.1) {
            continue;
        }
        let at = area.map_coordinate(&p);
        let (x0, y0) = root.get_base_pixel();
        draw_marker(&root, (at.0 - x0, at.1 - y0), &style)?;
    }
    Ok(())
}

/// Curve `k`'s legend sample, `width` pixels long from `(x, y)`: its line and marker.
pub(crate) fn legend_sample<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    (x, y): (i32, i32),
    width: i32,
    k: usize,
) -> Drawn<DB> {
    let style = curve_style(k);
    let line = style.color.stroke_width(style.width);
    let path = vec![(x, y), (x + width, y)];
    match style.dash {
        None => area.draw(&PathElement::new(path, line))?,
        Some((dash, gap)) => area.draw(&DashedPathElement::new(path, dash, gap, line))?,
    }
    draw_marker(area, (x + width / 2, y), &style)
}

/// `v` as a tick label on an axis of width `span`: rounded to two decimals more than the
/// span's order of magnitude asks, then written as the shortest decimal (`100`, `0.25`,
/// `2.5`), never as negative zero.
pub fn tick(v: f64, span: f64) -> String {
    let digits = if span > 0.0 && span.is_finite() {
        (2.0 - span.log10().floor()).clamp(0.0, 12.0) as i32
    } else {
        6
    };
    let scale = 10f64.powi(digits);
    let r = (v * scale).round() / scale;
    if r == 0.0 || !r.is_finite() {
        if r.is_finite() {
            "0".into()
        } else {
            format!("{v}")
        }
    } else {
        format!("{r}")
    }
}

/// Draws the grid, axes and tick labels of `chart`: one grid line per labelled tick, no
/// minor grid, tick labels from [`tick`] (or `x_format` for the x axis), `font`-pixel
/// labels and `font + 2`-pixel axis names.
pub(crate) fn draw_mesh<DB: DrawingBackend>(
    chart: &mut Chart<'_, '_, DB>,
    (x_desc, y_desc): (&str, &str),
    (x_labels, y_labels): (usize, usize),
    font: u32,
    x_format: Option<&dyn Fn(&f64) -> String>,
) -> Drawn<DB> {
    let area = chart.plotting_area();
    let (xr, yr) = (area.get_x_range(), area.get_y_range());
    let (xs, ys) = (xr.end - xr.start, yr.end - yr.start);
    let xfmt = |v: &f64| tick(*v, xs);
    let yfmt = |v: &f64| tick(*v, ys);
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(x_desc)
        .y_desc(y_desc)
        .x_labels(x_labels)
        .y_labels(y_labels)
        .y_label_formatter(&yfmt)
        .label_style(("sans-serif", font))
        .axis_desc_style(("sans-serif", font + 2))
        .light_line_style(WHITE.mix(0.0))
        .bold_line_style(grid_style());
    match x_format {
        Some(f) => mesh.x_label_formatter(f),
        None => mesh.x_label_formatter(&xfmt),
    };
    mesh.draw()
}

/// The width and height of `text` at `size` pixels (in pixels, as the font lays it out).
pub(crate) fn text_size<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    size: u32,
) -> std::result::Result<(u32, u32), DrawingAreaErrorKind<DB::ErrorType>> {
    area.estimate_text_size(text, &("sans-serif", size).into_text_style(area))
}

/// Draws `text` at `(x, y)` in `size`-pixel type, smaller (down to 60 % of `size`) where
/// it would be wider than `width` pixels, and cut with an ellipsis where even that is too
/// wide.
pub(crate) fn fitted_text<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    (x, y): (i32, i32),
    size: u32,
    width: u32,
) -> Drawn<DB> {
    let smallest = (size * 3 / 5).max(10);
    let mut s = size;
    while s > smallest && text_size(area, text, s)?.0 > width {
        s -= 1;
    }
    let mut shown = text.to_owned();
    while text_size(area, &shown, s)?.0 > width && shown.chars().count() > 1 {
        let n = shown.chars().count();
        shown = shown.chars().take(n.saturating_sub(2)).collect();
        shown.push('…');
    }
    area.draw(&Text::new(shown, (x, y), ("sans-serif", s).into_font()))
}

/// What a legend entry shows before its words.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Swatch {
    /// Curve `k`'s line and marker ([`curve_style`]).
    Curve(usize),
    /// The capacity's dashed grey line.
    Dashed,
    /// The saturated region's light red.
    Shaded,
    /// Marker group `k`'s marker ([`curve_style`]'s colour and marker, no line).
    Marker(usize),
    /// A filled disc of this colour.
    Dot(RGBColor),
    /// A ring of this colour.
    Ring(RGBColor),
    /// A solid line of this colour.
    Line(RGBColor),
    /// Nothing: the words are a remark, in grey.
    Note,
}

/// A legend entry: what it shows and its words.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Key(pub Swatch, pub String);

/// Legend type size (pixels).
const KEY_FONT: u32 = 20;
/// A legend row's height (pixels).
const KEY_ROW: i32 = 34;
/// Where the legend rows begin below the top of a headline (pixels).
const KEY_TOP: i32 = 56;
/// A swatch's width and the space after it (pixels).
const SWATCH: i32 = 60;

/// Each key's position `(x, row)` when the keys flow left to right in rows up to `width`
/// pixels, from `x = 30`.
fn flow<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    keys: &[Key],
    width: i32,
) -> std::result::Result<Vec<(i32, i32)>, DrawingAreaErrorKind<DB::ErrorType>> {
    let (mut x, mut row) = (30, 0);
    let mut at = Vec::with_capacity(keys.len());
    for Key(swatch, words) in keys {
        let w = match swatch {
            Swatch::Note => text_size(area, words, KEY_FONT - 2)?.0 as i32 + 20,
            _ => SWATCH + 10 + text_size(area, words, KEY_FONT)?.0 as i32 + 34,
        };
        if x > 30 && x + w > width {
            (x, row) = (30, row + 1);
        }
        at.push((x, row));
        x += w;
    }
    Ok(at)
}

/// Draws swatch `s` from `(x, y)` (its middle line at `y`).
fn draw_swatch<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    s: Swatch,
    (x, y): (i32, i32),
) -> Drawn<DB> {
    let mid = (x + SWATCH / 2, y);
    match s {
        Swatch::Curve(k) => legend_sample(area, (x, y), SWATCH, k),
        Swatch::Dashed => area.draw(&DashedPathElement::new(
            vec![(x, y), (x + SWATCH, y)],
            10,
            6,
            limit_style(),
        )),
        Swatch::Shaded => area.draw(&Rectangle::new(
            [(x, y - 11), (x + SWATCH, y + 11)],
            RED.mix(0.12).filled(),
        )),
        Swatch::Marker(k) => draw_marker(area, mid, &curve_style(k)),
        Swatch::Dot(c) => area.draw(&Circle::new(mid, 6, c.filled())),
        Swatch::Ring(c) => area.draw(&Circle::new(mid, 10, c.stroke_width(3))),
        Swatch::Line(c) => area.draw(&PathElement::new(
            vec![(x, y), (x + SWATCH, y)],
            c.stroke_width(3),
        )),
        Swatch::Note => Ok(()),
    }
}

/// Splits `root` (filled white) into a headline, `title` (fitted to the width) with the
/// legend `keys` in rows below it, and returns the area under the headline: the legend
/// never covers the data.
pub(crate) fn headline<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    keys: &[Key],
) -> std::result::Result<DrawingArea<DB, Shift>, DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let width = root.dim_in_pixel().0 as i32 - 30;
    let at = flow(root, keys, width)?;
    let rows = at.last().map_or(0, |p| p.1 + 1);
    let (head, body) = root.split_vertically(KEY_TOP + rows * KEY_ROW + 8);
    fitted_text(&head, title, (30, 14), 30, (width - 30).max(1) as u32)?;
    for (Key(swatch, words), &(x, row)) in keys.iter().zip(&at) {
        let y = KEY_TOP + row * KEY_ROW + 11;
        let (text_x, font) = match swatch {
            Swatch::Note => (
                x,
                ("sans-serif", KEY_FONT - 2)
                    .into_font()
                    .color(&BLACK.mix(0.7)),
            ),
            _ => (
                x + SWATCH + 10,
                ("sans-serif", KEY_FONT).into_font().color(&BLACK),
            ),
        };
        draw_swatch(&head, *swatch, (x, y))?;
        head.draw(&Text::new(words.clone(), (text_x, y - 11), font))?;
    }
    Ok(body)
}

/// Draws `points` as marker group `k`'s markers (no line).
pub(crate) fn draw_markers<DB: DrawingBackend>(
    chart: &mut Chart<'_, '_, DB>,
    points: &[(f64, f64)],
    k: usize,
) -> Drawn<DB> {
    let style = curve_style(k);
    let area = chart.plotting_area();
    let root = area.strip_coord_spec();
    let (x0, y0) = root.get_base_pixel();
    for p in points {
        let at = area.map_coordinate(p);
        draw_marker(&root, (at.0 - x0, at.1 - y0), &style)?;
    }
    Ok(())
}

/// Fills `root` white, writes `title` in a 60-pixel band at the top (`size`-pixel text,
/// fitted to the width) and returns the area below it.
pub(crate) fn titled<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    size: u32,
) -> std::result::Result<DrawingArea<DB, Shift>, DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let (head, body) = root.split_vertically(60);
    let width = root.dim_in_pixel().0.saturating_sub(60);
    fitted_text(&head, title, (30, 14), size, width)?;
    Ok(body)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_the_shortest_decimal_and_never_negative_zero() {
        let cases: &[(f64, f64, &str)] = &[
            (100.0, 135.0, "100"),
            (-20.0, 135.0, "-20"),
            (0.25, 2.0, "0.25"),
            (2.5, 20.0, "2.5"),
            (0.1 + 0.2, 1.0, "0.3"),
            (-0.0, 1.0, "0"),
            (-1e-17, 0.5, "0"),
            (-0.0004, 0.8, "0"),
            (-0.4, 0.8, "-0.4"),
            (1e-6, 1e-5, "0.000001"),
            (12_500.0, 50_000.0, "12500"),
        ];
        for &(v, span, want) in cases {
            assert_eq!(tick(v, span), want, "tick({v}, {span})");
        }
    }

    #[test]
    fn the_first_three_curves_differ_in_grey_dashes_and_markers() {
        let luma = |c: RGBColor| 0.299 * c.0 as f64 + 0.587 * c.1 as f64 + 0.114 * c.2 as f64;
        let s: Vec<CurveStyle> = (0..3).map(curve_style).collect();
        for i in 0..3 {
            assert!(s[i].width >= 2);
            for j in 0..i {
                assert!(
                    (luma(s[i].color) - luma(s[j].color)).abs() > 30.0,
                    "{i} {j}"
                );
                assert_ne!(s[i].dash, s[j].dash);
                assert_ne!(s[i].marker, s[j].marker);
            }
        }
        assert!((0..STYLES.len()).all(|k| curve_style(k).width >= 2));
    }
}
