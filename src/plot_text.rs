//! The plots' text as outlines, for the PNG. plotters writes each label as an SVG `<text>`
//! element (kept as text in the `.svg` file, for viewers and search); before the SVG is
//! rendered to PNG, every `<text>` is replaced by one `<path>` of its glyphs' outlines in
//! the embedded font, laid out as SVG lays out a single line: the advance widths and the
//! font's kerning, anchored at `start`, `middle` or `end`, the baseline moved by `dy`
//! (`em` is the font size, `ex` half of it, as resvg takes it), white space collapsed.
//! The renderer then needs no text engine and no font database.

use std::fmt::Write as _;

use ab_glyph::{Font, FontRef, GlyphId, OutlineCurve};

/// An SVG with its text elements outlined.
pub(crate) struct Outlined {
    /// The SVG, each `<text>` element replaced by `<path id="pgk-text-K" …/>`.
    pub svg: String,
    /// The words of the text elements, the `K`-th of the path `pgk-text-K`. A text with no
    /// visible glyph (empty, or white space only) has no path and no entry.
    pub words: Vec<String>,
}

/// The prefix of the outlined text paths' ids.
pub(crate) const TEXT_ID: &str = "pgk-text-";

/// `svg` with every `<text>` element drawn as the outline of its glyphs in `font`. Fails,
/// naming the element, on what plotters does not write: a transform other than a
/// rotation, a bold or slanted face, an unreadable number.
pub(crate) fn outline(svg: &str, font: &[u8]) -> Result<Outlined, String> {
    let font = FontRef::try_from_slice(font).map_err(|e| format!("the embedded font: {e}"))?;
    let doc = roxmltree::Document::parse(svg).map_err(|e| e.to_string())?;
    let mut out = String::with_capacity(svg.len());
    let mut words = Vec::new();
    let mut copied = 0;
    for node in doc.descendants().filter(|n| n.tag_name().name() == "text") {
        let range = node.range();
        out.push_str(&svg[copied..range.start]);
        copied = range.end;
        let label = Label::of(node).map_err(|e| format!("text at byte {}: {e}", range.start))?;
        if let Some(d) = label.path(&font) {
            let _ = write!(
                out,
                "<path id=\"{TEXT_ID}{}\" d=\"{d}\" fill=\"{}\" fill-opacity=\"{}\"/>",
                words.len(),
                label.fill,
                label.opacity
            );
            words.push(label.words);
        }
    }
    out.push_str(&svg[copied..]);
    Ok(Outlined { svg: out, words })
}

/// Where a line of text starts along its baseline.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Anchor {
    Start,
    Middle,
    End,
}

/// One `<text>` element, read.
struct Label {
    words: String,
    /// The anchor point (pixels, the image's frame, y down).
    x: f64,
    y: f64,
    /// The baseline's shift below `y` (pixels).
    dy: f64,
    anchor: Anchor,
    size: f64,
    fill: String,
    opacity: String,
    /// A rotation `(degrees, centre x, centre y)` applied after the layout.
    rotate: Option<(f64, f64, f64)>,
}

impl Label {
    fn of(node: roxmltree::Node) -> Result<Label, String> {
        let number = |key: &str, default: Option<f64>| -> Result<f64, String> {
            match node.attribute(key) {
                Some(v) => v
                    .trim()
                    .parse()
                    .map_err(|_| format!("`{key}` is `{v}`, not a number")),
                None => default.ok_or_else(|| format!("no `{key}`")),
            }
        };
        for key in ["font-weight", "font-style"] {
            if let Some(v) = node.attribute(key).filter(|v| *v != "normal") {
                return Err(format!("`{key}` `{v}` (the embedded font has one face)"));
            }
        }
        let size = number("font-size", Some(16.0))?;
        let dy = match node.attribute("dy").map(str::trim) {
            None => 0.0,
            Some(v) => length(v, size).ok_or_else(|| format!("`dy` is `{v}`"))?,
        };
        let anchor = match node.attribute("text-anchor").unwrap_or("start") {
            "start" => Anchor::Start,
            "middle" => Anchor::Middle,
            "end" => Anchor::End,
            other => return Err(format!("`text-anchor` is `{other}`")),
        };
        let rotate = match node.attribute("transform") {
            None => None,
            Some(t) => Some(rotation(t).ok_or_else(|| format!("`transform` is `{t}`"))?),
        };
        let raw: String = node
            .descendants()
            .filter(|n| n.is_text())
            .filter_map(|n| n.text())
            .collect();
        Ok(Label {
            words: collapse(&raw),
            x: number("x", Some(0.0))?,
            y: number("y", Some(0.0))?,
            dy,
            anchor,
            size,
            fill: node.attribute("fill").unwrap_or("#000000").to_owned(),
            opacity: node.attribute("opacity").unwrap_or("1").to_owned(),
            rotate,
        })
    }

    /// The path data of the label's glyphs, or `None` when nothing is drawn.
    fn path(&self, font: &FontRef) -> Option<String> {
        let upem = f64::from(font.units_per_em()?);
        let scale = self.size / upem;
        let glyphs: Vec<GlyphId> = self.words.chars().map(|c| font.glyph_id(c)).collect();
        // Pen positions in font units along the baseline, kerned.
        let mut pens = Vec::with_capacity(glyphs.len());
        let mut pen = 0.0;
        for (k, &g) in glyphs.iter().enumerate() {
            if k > 0 {
                pen += f64::from(font.kern_unscaled(glyphs[k - 1], g));
            }
            pens.push(pen);
            pen += f64::from(font.h_advance_unscaled(g));
        }
        let width = pen * scale;
        let left = match self.anchor {
            Anchor::Start => self.x,
            Anchor::Middle => self.x - width / 2.0,
            Anchor::End => self.x - width,
        };
        let baseline = self.y + self.dy;
        let place = |pen: f64, p: ab_glyph::Point| -> (f64, f64) {
            let (px, py) = (
                left + (pen + f64::from(p.x)) * scale,
                baseline - f64::from(p.y) * scale,
            );
            match self.rotate {
                None => (px, py),
                Some((deg, cx, cy)) => {
                    let (s, c) = deg.to_radians().sin_cos();
                    let (dx, dy) = (px - cx, py - cy);
                    (cx + c * dx - s * dy, cy + s * dx + c * dy)
                }
            }
        };
        let mut d = String::new();
        for (&g, &pen) in glyphs.iter().zip(&pens) {
            let Some(outline) = font.outline(g) else {
                continue;
            };
            let mut last: Option<ab_glyph::Point> = None;
            for curve in &outline.curves {
                let (start, points): (ab_glyph::Point, Vec<ab_glyph::Point>) = match *curve {
                    OutlineCurve::Line(a, b) => (a, vec![b]),
                    OutlineCurve::Quad(a, b, c) => (a, vec![b, c]),
                    OutlineCurve::Cubic(a, b, c, e) => (a, vec![b, c, e]),
                };
                if last != Some(start) {
                    if last.is_some() {
                        d.push('Z');
                    }
                    push(&mut d, 'M', &[place(pen, start)]);
                }
                let cmd = match points.len() {
                    1 => 'L',
                    2 => 'Q',
                    _ => 'C',
                };
                let placed: Vec<(f64, f64)> = points.iter().map(|&p| place(pen, p)).collect();
                push(&mut d, cmd, &placed);
                last = points.last().copied();
            }
            if last.is_some() {
                d.push('Z');
            }
        }
        (!d.is_empty()).then_some(d)
    }
}

/// Appends the command `cmd` with `points` to the path data `d`, to 1/100 pixel.
fn push(d: &mut String, cmd: char, points: &[(f64, f64)]) {
    d.push(cmd);
    for (k, (x, y)) in points.iter().enumerate() {
        if k > 0 {
            d.push(' ');
        }
        let _ = write!(d, "{x:.2} {y:.2}");
    }
}

/// A length `v` in pixels, `em` or `ex` at the font size `size`.
fn length(v: &str, size: f64) -> Option<f64> {
    let (number, unit) = if let Some(n) = v.strip_suffix("em") {
        (n, size)
    } else if let Some(n) = v.strip_suffix("ex") {
        (n, size / 2.0)
    } else if let Some(n) = v.strip_suffix("px") {
        (n, 1.0)
    } else {
        (v, 1.0)
    };
    number.trim().parse::<f64>().ok().map(|n| n * unit)
}

/// `rotate(a)` or `rotate(a, cx, cy)` as `(a, cx, cy)`; `None` for any other transform.
fn rotation(t: &str) -> Option<(f64, f64, f64)> {
    let inner = t.trim().strip_prefix("rotate(")?.strip_suffix(')')?;
    let v: Vec<f64> = inner
        .split([',', ' '])
        .filter(|s| !s.is_empty())
        .map(|s| s.parse().ok())
        .collect::<Option<_>>()?;
    match v[..] {
        [a] => Some((a, 0.0, 0.0)),
        [a, cx, cy] => Some((a, cx, cy)),
        _ => None,
    }
}

/// Text content as SVG shows it by default: line breaks and tabs as spaces, runs of
/// spaces as one, none at the ends.
fn collapse(raw: &str) -> String {
    raw.split([' ', '\n', '\r', '\t'])
        .filter(|w| !w.is_empty())
        .collect::<Vec<_>>()
        .join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    static FONT: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");

    fn svg(text: &str) -> String {
        format!(
            "<svg width=\"200\" height=\"100\" viewBox=\"0 0 200 100\" \
             xmlns=\"http://www.w3.org/2000/svg\">\n<rect x=\"0\" y=\"0\" width=\"200\" \
             height=\"100\" fill=\"#FFFFFF\"/>\n{text}</svg>"
        )
    }

    /// The extent `(x0, y0, x1, y1)` of the points of path data `d`.
    fn extent(d: &str) -> (f64, f64, f64, f64) {
        let v: Vec<f64> = d
            .split(|c: char| c.is_ascii_alphabetic() || c == ' ')
            .filter(|s| !s.is_empty())
            .map(|s| s.parse().expect("number"))
            .collect();
        let (xs, ys): (Vec<f64>, Vec<f64>) = v.chunks(2).map(|p| (p[0], p[1])).unzip();
        let min = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
        let max = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        (min(&xs), min(&ys), max(&xs), max(&ys))
    }

    fn only_path(text: &str) -> (String, String) {
        let o = outline(&svg(text), FONT).expect("outlined");
        assert!(!o.svg.contains("<text"), "{}", o.svg);
        let start = o.svg.find(" d=\"").expect("a path") + 4;
        let end = start + o.svg[start..].find('"').expect("end");
        assert_eq!(o.words.len(), 1);
        (o.words[0].clone(), o.svg[start..end].to_owned())
    }

    #[test]
    fn anchors_and_baseline_place_the_glyphs() {
        let t = |anchor: &str, dy: &str| {
            format!(
                "<text x=\"100\" y=\"50\" dy=\"{dy}\" text-anchor=\"{anchor}\" \
                 font-size=\"20\" opacity=\"1\" fill=\"#000000\">\nHx\n</text>\n"
            )
        };
        let (words, start) = only_path(&t("start", "0"));
        assert_eq!(words, "Hx");
        let s = extent(&start);
        // Starts at the anchor (H's left bearing is under 2 px at 20 px), sits on the
        // baseline, and H is about 0.73 em tall.
        assert!(s.0 > 100.0 && s.0 < 102.0, "{s:?}");
        assert!((s.3 - 50.0).abs() < 0.01, "{s:?}");
        assert!((50.0 - s.1 - 0.729 * 20.0).abs() < 0.2, "{s:?}");
        let m = extent(&only_path(&t("middle", "0")).1);
        let e = extent(&only_path(&t("end", "0")).1);
        // End-anchored, the word moves left by its advance width.
        let w = s.0 - e.0;
        assert!(w > 20.0 && w < 30.0, "{s:?} {e:?}");
        assert!((m.0 - (s.0 - w / 2.0)).abs() < 0.02, "{s:?} {m:?} {e:?}");
        assert!(e.2 < 100.0 && e.2 > 98.0, "{e:?}");
        // 0.5ex is a quarter of the font size, 0.76em 0.76 of it.
        let ex = extent(&only_path(&t("start", "0.5ex")).1);
        assert!((ex.3 - 55.0).abs() < 0.01, "{ex:?}");
        let em = extent(&only_path(&t("start", "0.76em")).1);
        assert!((em.3 - 65.2).abs() < 0.01, "{em:?}");
    }

    #[test]
    fn a_rotation_turns_the_outline_about_its_centre() {
        let (_, d) = only_path(
            "<text x=\"50\" y=\"50\" font-size=\"20\" transform=\"rotate(270, 50, 50)\">Hx</text>",
        );
        let r = extent(&d);
        // Upright the word spans x in [50, 50 + w] and y in [50 − 14.6, 50]; turned by
        // 270° about (50, 50) it spans x in [50 − 14.6, 50] and y in [50 − w, 50].
        assert!(
            (r.2 - 50.0).abs() < 0.01 && (50.0 - r.0 - 14.58).abs() < 0.2,
            "{r:?}"
        );
        assert!(r.3 < 50.0 && r.1 < 40.0, "{r:?}");
    }

    #[test]
    fn white_space_collapses_and_blank_text_draws_nothing() {
        let (words, _) = only_path("<text x=\"10\" y=\"50\">\n  a &amp;  b\t&lt;c\n</text>");
        assert_eq!(words, "a & b <c");
        let o = outline(&svg("<text x=\"10\" y=\"50\">  \n </text>"), FONT).expect("ok");
        assert!(o.words.is_empty() && !o.svg.contains("<text") && !o.svg.contains("<path"));
    }

    #[test]
    fn what_plotters_does_not_write_is_refused_by_name() {
        for (attr, named) in [
            ("transform=\"scale(2)\"", "`transform`"),
            ("font-weight=\"bold\"", "`font-weight`"),
            ("text-anchor=\"left\"", "`text-anchor`"),
            ("dy=\"1furlong\"", "`dy`"),
            ("font-size=\"big\"", "`font-size`"),
        ] {
            let e = outline(
                &svg(&format!("<text x=\"1\" y=\"1\" {attr}>a</text>")),
                FONT,
            )
            .err()
            .expect("refused");
            assert!(e.contains(named), "{attr}: {e}");
        }
    }
}
