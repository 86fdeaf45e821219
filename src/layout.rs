//! The layout picture (`layout.svg`, `layout.png`): the robot of a run from above (X–Y)
//! and from the side (X–Z, seen from −Y), its parts drawn as the envelopes the clearance
//! checks of docs/model.md section 11 measure, at the pose of the run's smallest
//! clearance, the closest pair marked and named in the legend.
//!
//! **Key design decision:** what is drawn is computed first, in metres, as a [`Scene`]
//! and its [`Shape`]s ([`Scene::shapes`]), from the run's own parameters (its tilts and
//! per-leg geometry) and its robot's envelopes; the drawing only maps those shapes to
//! pixels. The scale is fixed by the robot alone ([`Scene::bounds`]: its guides over
//! their strokes, widened by the longest rod), one scale for both views and both axes,
//! so the pictures of runs of one robot compare at a glance.

use std::path::{Path, PathBuf};

use nalgebra::Vector3;
use pgk_params::{Convention, LEGS, Params};
use pgk_sim::clearance::{self, Clearance, ClearanceKind, Envelopes, PoseGeometry};
use pgk_sim::segment;
use pgk_sim::simulate::Run;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::error::Result;
use crate::plot::figure;
use crate::plot_style::{Drawn, draw_mesh, fitted_text};

/// A part of the robot, by leg (1–6).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Part {
    /// A guide: a cylinder of radius `[guide] radius` about its axis over the stroke.
    Guide(usize),
    /// A slider: a ball of radius `[slider] radius` about `A_i`.
    Slider(usize),
    /// A rod: a cylinder of diameter `[rod] diameter` about `A_iC_i`.
    Rod(usize),
}

/// A direction the robot is seen from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum View {
    /// From above: X to the right, Y up.
    Top,
    /// From the side, seen from −Y: X to the right, Z up.
    Side,
}

impl View {
    /// `v` in this view's plane (m).
    pub fn project(self, v: &Vector3<f64>) -> (f64, f64) {
        match self {
            View::Top => (v.x, v.y),
            View::Side => (v.x, v.z),
        }
    }

    /// The indices of its two coordinates.
    fn axes(self) -> [usize; 2] {
        match self {
            View::Top => [0, 1],
            View::Side => [0, 2],
        }
    }
}

/// A part's outline in one view (m, closed), and whether it is one of the closest pair.
#[derive(Clone, Debug, PartialEq)]
pub struct Shape {
    /// The part.
    pub part: Part,
    /// Its outline: the envelope's projection, a capsule about the part's axis (a disk
    /// for a ball or a guide seen along its axis).
    pub outline: Vec<(f64, f64)>,
    /// Whether it is one of the pair of the smallest clearance.
    pub marked: bool,
}

/// What the picture shows: a robot's parts at one pose.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// The parameters of the robot drawn (the run's).
    pub params: Params,
    /// Its parts' sizes.
    pub envelopes: Envelopes,
    /// The pose `(X, Y, Z, α, β, γ)` (m, rad, `rpy`).
    pub x: [f64; 6],
    /// The legs at that pose.
    pub legs: PoseGeometry,
    /// The time of the pose in its run (s).
    pub t: f64,
    /// The smallest clearance of the run and its kind, where the run has its geometry.
    pub closest: Option<(ClearanceKind, Clearance)>,
}

/// Points per half circle of an outline.
const ARC: usize = 16;

/// The outline of the capsule of radius `r` about the segment `p`–`q` (2D, m).
fn capsule(p: (f64, f64), q: (f64, f64), r: f64) -> Vec<(f64, f64)> {
    let (dx, dy) = (q.0 - p.0, q.1 - p.1);
    let len = dx.hypot(dy);
    // Along the segment; any direction for a point (the outline is then a circle).
    let a = if len > 1e-12 { dy.atan2(dx) } else { 0.0 };
    let arc = |c: (f64, f64), from: f64| {
        (0..=ARC).map(move |k| {
            let phi = from + std::f64::consts::PI * k as f64 / ARC as f64;
            (c.0 + r * phi.cos(), c.1 + r * phi.sin())
        })
    };
    let half = std::f64::consts::FRAC_PI_2;
    let mut out: Vec<(f64, f64)> = arc(q, a - half).chain(arc(p, a + half)).collect();
    out.push(out[0]);
    out
}

impl Scene {
    /// The scene of `run`, whose robot has the envelopes `envelopes`: the run's robot at
    /// the sample of its smallest clearance (its first sample where that clearance has no
    /// time, as the guides' has not, or the run has no geometry). `None` for a run without
    /// samples.
    pub fn of_run(run: &Run, envelopes: &Envelopes) -> Option<Scene> {
        let closest = run.geometry.map(|g| g.clearances.smallest());
        let at = closest.and_then(|(_, c)| c.t_s);
        let sample = at
            .and_then(|t| run.samples.iter().find(|s| s.state.t == t))
            .or_else(|| run.samples.first())?;
        let x: [f64; 6] = sample.state.x.into();
        let q: [f64; LEGS] = sample.q.into();
        Some(Scene {
            params: run.params,
            envelopes: *envelopes,
            x,
            legs: PoseGeometry::new(&run.params, Convention::Rpy, &q, &x),
            t: sample.state.t,
            closest,
        })
    }

    /// The parts of the pair of the smallest clearance (none without a geometry).
    pub fn marked(&self) -> Vec<Part> {
        let Some((kind, c)) = self.closest else {
            return Vec::new();
        };
        let [i, j] = c.pair;
        match kind {
            ClearanceKind::GuideGuide => vec![Part::Guide(i), Part::Guide(j)],
            ClearanceKind::SliderSlider => vec![Part::Slider(i), Part::Slider(j)],
            ClearanceKind::RodRod => vec![Part::Rod(i), Part::Rod(j)],
            ClearanceKind::RodGuide => vec![Part::Rod(i), Part::Guide(j)],
        }
    }

    /// The closest points of the marked pair's axes or centres at this pose (m, OXYZ).
    pub fn closest_points(&self) -> Option<[Vector3<f64>; 2]> {
        let (kind, c) = self.closest?;
        let [i, j] = c.pair.map(|k| k.checked_sub(1).filter(|&k| k < LEGS));
        let (i, j) = (i?, j?);
        let guide = |k: usize| clearance::guide(&self.params, k);
        let (p, q) = match kind {
            ClearanceKind::SliderSlider => return Some([self.legs.a[i], self.legs.a[j]]),
            ClearanceKind::GuideGuide => (guide(i), guide(j)),
            ClearanceKind::RodRod => (self.legs.rod(i), self.legs.rod(j)),
            ClearanceKind::RodGuide => (self.legs.rod(i), guide(j)),
        };
        let near = segment::segment_segment(&p, &q);
        Some([p.point(near.s), q.point(near.t)])
    }

    /// Every part's outline in `view`: the guides, then the rods, then the sliders (the
    /// order they are drawn in), legs 1–6 each.
    pub fn shapes(&self, view: View) -> Vec<Shape> {
        let marked = self.marked();
        let e = &self.envelopes;
        let mut out = Vec::with_capacity(3 * LEGS);
        let mut push = |part: Part, outline: Vec<(f64, f64)>| {
            out.push(Shape {
                part,
                outline,
                marked: marked.contains(&part),
            });
        };
        for i in 0..LEGS {
            let g = clearance::guide(&self.params, i);
            let outline = capsule(view.project(&g.start), view.project(&g.end), e.guide_radius);
            push(Part::Guide(i + 1), outline);
        }
        for i in 0..LEGS {
            let outline = capsule(
                view.project(&self.legs.a[i]),
                view.project(&self.legs.c[i]),
                e.rod_diameter[i] / 2.0,
            );
            push(Part::Rod(i + 1), outline);
        }
        for i in 0..LEGS {
            let a = view.project(&self.legs.a[i]);
            push(Part::Slider(i + 1), capsule(a, a, e.slider_radius));
        }
        out
    }

    /// The box every pose of the robot lies in (m, OXYZ, `[lo, hi]` per coordinate): the
    /// guides over their strokes, widened by the longest rod and the largest envelope.
    /// It depends on the robot alone, not on the pose.
    pub fn bounds(&self) -> [[f64; 2]; 3] {
        let p = &self.params;
        let e = &self.envelopes;
        let reach = p.rod.iter().copied().fold(0.0, f64::max)
            + e.rod_diameter
                .iter()
                .map(|d| d / 2.0)
                .fold(e.guide_radius.max(e.slider_radius), f64::max);
        let mut b = [[f64::INFINITY, f64::NEG_INFINITY]; 3];
        for i in 0..LEGS {
            let g = clearance::guide(p, i);
            for v in [g.start, g.end] {
                for k in 0..3 {
                    b[k][0] = b[k][0].min(v[k] - reach);
                    b[k][1] = b[k][1].max(v[k] + reach);
                }
            }
        }
        b
    }

    /// Each view's square window `[x_lo, x_hi] × [y_lo, y_hi]` (m): the same side for both
    /// views, the largest extent of [`Scene::bounds`], centred on the bounds.
    pub fn window(&self, view: View) -> [[f64; 2]; 2] {
        let b = self.bounds();
        let side = b.iter().map(|r| r[1] - r[0]).fold(0.0, f64::max);
        view.axes().map(|k| {
            let mid = (b[k][0] + b[k][1]) / 2.0;
            [mid - side / 2.0, mid + side / 2.0]
        })
    }
}

/// The square plotting area of each view (pixels).
const AREA: u32 = 620;
/// Around each view: margin, the y axis's labels, the caption, the x axis's labels.
const MARGIN: u32 = 12;
const Y_LABELS: u32 = 70;
const CAPTION: u32 = 34;
const X_LABELS: u32 = 50;
/// The title above the views and the legend below them (pixels).
const HEAD: u32 = 84;
const LEGEND: u32 = 150;
const PANEL: (u32, u32) = (
    MARGIN * 2 + Y_LABELS + AREA,
    CAPTION + MARGIN * 2 + AREA + X_LABELS,
);
/// The picture (pixels).
const SIZE: (u32, u32) = (2 * PANEL.0, HEAD + PANEL.1 + LEGEND);

const GUIDE: RGBColor = RGBColor(127, 127, 127);
const ROD: RGBColor = RGBColor(255, 127, 14);
const SLIDER: RGBColor = RGBColor(31, 119, 180);
const PLATFORM: RGBColor = RGBColor(44, 160, 44);
const MARKED: RGBColor = RGBColor(214, 39, 40);

/// Writes `<stem>.svg` and `<stem>.png`: `scene` from above and from the side under
/// `title` (in smaller type, or cut, where it would not fit the width).
pub fn draw(scene: &Scene, title: &str, stem: &Path) -> Result<Vec<PathBuf>> {
    figure(stem, SIZE, |root| draw_scene(root, scene, title))
}

/// The legend's words for the scene's smallest clearance.
fn closest_words(scene: &Scene) -> String {
    match scene.closest {
        Some((kind, c)) if c.value_m.is_finite() => {
            let what = if c.value_m < 0.0 {
                "interference"
            } else {
                "the closest pair"
            };
            format!("{} ({what})", c.describe(kind))
        }
        _ => "no clearance computed for this run".to_owned(),
    }
}

fn draw_scene<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    scene: &Scene,
    title: &str,
) -> Drawn<DB> {
    root.fill(&WHITE)?;
    let (head, rest) = root.split_vertically(HEAD);
    let (views, legend) = rest.split_vertically(PANEL.1);
    let width = SIZE.0 - 60;
    fitted_text(&head, title, (30, 14), 24, width)?;
    let when = match scene.closest {
        Some((_, c)) if c.t_s.is_none() => "(the guides' clearance, the same at every pose)",
        _ => "(the pose of the run's smallest clearance)",
    };
    fitted_text(
        &head,
        &format!(
            "at t = {} s {when}; the parts as the envelopes the clearances are measured between",
            pgk_sim::motion::compact(scene.t)
        ),
        (30, 50),
        17,
        width,
    )?;
    let (top, side) = views.split_horizontally(PANEL.0);
    draw_view(&top, scene, View::Top)?;
    draw_view(&side, scene, View::Side)?;
    draw_legend(&legend, scene)
}

fn draw_view<DB: DrawingBackend>(
    panel: &DrawingArea<DB, Shift>,
    scene: &Scene,
    view: View,
) -> Drawn<DB> {
    let (caption, body) = panel.split_vertically(CAPTION);
    let (name, y_name) = match view {
        View::Top => ("from above (X–Y)", "Y (m)"),
        View::Side => ("from the side (X–Z, seen from −Y)", "Z (m)"),
    };
    caption.draw(&Text::new(
        name,
        ((MARGIN + Y_LABELS) as i32, 8),
        ("sans-serif", 20).into_font(),
    ))?;
    let [wx, wy] = scene.window(view);
    let mut chart = ChartBuilder::on(&body)
        .margin(MARGIN)
        .x_label_area_size(X_LABELS)
        .y_label_area_size(Y_LABELS)
        .build_cartesian_2d(wx[0]..wx[1], wy[0]..wy[1])?;
    draw_mesh(&mut chart, ("X (m)", y_name), (10, 10), 15, None)?;
    let legs = &scene.legs;
    let p = &scene.params;
    // The platform through its joints C_i, and the tool point P.
    let joints: Vec<(f64, f64)> = (0..=LEGS)
        .map(|i| view.project(&legs.c[i % LEGS]))
        .collect();
    if view == View::Top {
        chart.draw_series(std::iter::once(Polygon::new(
            joints.clone(),
            PLATFORM.mix(0.15).filled(),
        )))?;
    }
    chart.draw_series(LineSeries::new(joints, PLATFORM.stroke_width(2)))?;
    let tool = view.project(&Vector3::new(scene.x[0], scene.x[1], scene.x[2]));
    chart.draw_series(std::iter::once(Cross::new(tool, 7, BLACK.stroke_width(2))))?;
    // The guides' base points B_i, under the parts.
    for i in 0..LEGS {
        let at = view.project(&Vector3::from(p.base[i]));
        chart.draw_series(std::iter::once(Circle::new(at, 4, BLACK.filled())))?;
    }
    for shape in scene.shapes(view) {
        let colour = match (shape.marked, shape.part) {
            (true, _) => MARKED,
            (_, Part::Guide(_)) => GUIDE,
            (_, Part::Rod(_)) => ROD,
            (_, Part::Slider(_)) => SLIDER,
        };
        let fill = match shape.part {
            Part::Guide(_) => 0.25,
            _ => 0.55,
        };
        let line = if shape.marked { 2 } else { 1 };
        chart.draw_series(std::iter::once(Polygon::new(
            shape.outline.clone(),
            colour.mix(if shape.marked { 0.45 } else { fill }).filled(),
        )))?;
        chart.draw_series(LineSeries::new(shape.outline, colour.stroke_width(line)))?;
    }
    if let Some([a, b]) = scene.closest_points() {
        chart.draw_series(LineSeries::new(
            [view.project(&a), view.project(&b)],
            MARKED.stroke_width(3),
        ))?;
    }
    for (text, at, pos) in labels(scene, view) {
        chart.draw_series(std::iter::once(Text::new(
            text,
            at,
            ("sans-serif", 18)
                .into_font()
                .into_text_style(panel)
                .pos(pos),
        )))?;
    }
    Ok(())
}

/// The legs' numbers in `view`, each with where it is drawn (m) and how it is anchored:
/// from above beside each base point `B_i` with the guide's signed tilt, from the side
/// under the guides' feet, legs whose feet coincide there in one label (`1, 2`). Every
/// label is kept inside the view's window.
fn labels(scene: &Scene, view: View) -> Vec<(String, (f64, f64), Pos)> {
    let p = &scene.params;
    let [wx, wy] = scene.window(view);
    let span = wx[1] - wx[0];
    let inside = |(x, y): (f64, f64)| {
        (
            x.clamp(wx[0] + 0.03 * span, wx[1] - 0.03 * span),
            y.clamp(wy[0] + 0.03 * span, wy[1] - 0.03 * span),
        )
    };
    let mut out = Vec::new();
    match view {
        View::Top => {
            for i in 0..LEGS {
                let b = Vector3::from(p.base[i]);
                let at = view.project(&b);
                let r = b.x.hypot(b.y).max(1e-9);
                let (radial, tangent) = ((b.x / r, b.y / r), (-b.y / r, b.x / r));
                // Outwards, and along the circle away from the pair's other leg.
                let side = if i % 2 == 0 { -1.0 } else { 1.0 };
                let (dr, dt) = (0.045 * span, 0.035 * span * side);
                let label = (
                    at.0 + dr * radial.0 + dt * tangent.0,
                    at.1 + dr * radial.1 + dt * tangent.1,
                );
                // The text grows away from the base point: leftwards on the left half.
                let h = if label.0 < at.0 - 0.01 * span {
                    HPos::Right
                } else if label.0 > at.0 + 0.01 * span {
                    HPos::Left
                } else {
                    HPos::Center
                };
                // Signed, as in the robot file: u_i = (sin λ sin Δ, −sin λ cos Δ, cos λ)
                // with B_i = L (cos Δ, sin Δ, 0) (docs/model.md section 2, eq. 4).
                let u = p.guide[i];
                let sin_tilt = u[0] * b.y / r - u[1] * b.x / r;
                let tilt = sin_tilt.atan2(u[2]).to_degrees();
                let text = if u[0].hypot(u[1]) > 1e-12 {
                    let deg = crate::plot_style::tick(tilt, 100.0);
                    format!("{} (λ = {deg}°)", i + 1)
                } else {
                    format!("{}", i + 1)
                };
                out.push((text, inside(label), Pos::new(h, VPos::Center)));
            }
        }
        View::Side => {
            let mut feet: Vec<(f64, f64, usize)> = (0..LEGS)
                .map(|i| {
                    let (x, z) = view.project(&Vector3::from(p.base[i]));
                    (x, z, i + 1)
                })
                .collect();
            feet.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.2.cmp(&b.2)));
            let mut groups: Vec<Vec<(f64, f64, usize)>> = Vec::new();
            for f in feet {
                match groups.last_mut() {
                    Some(g) if f.0 - g[g.len() - 1].0 < 0.03 * span => g.push(f),
                    _ => groups.push(vec![f]),
                }
            }
            for g in groups {
                let mut legs: Vec<usize> = g.iter().map(|f| f.2).collect();
                legs.sort_unstable();
                let names: Vec<String> = legs.iter().map(usize::to_string).collect();
                let x = g.iter().map(|f| f.0).sum::<f64>() / g.len() as f64;
                let z = g.iter().map(|f| f.1).fold(f64::INFINITY, f64::min);
                out.push((
                    names.join(", "),
                    inside((x, z - 0.02 * span)),
                    Pos::new(HPos::Center, VPos::Top),
                ));
            }
        }
    }
    out
}

fn draw_legend<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, scene: &Scene) -> Drawn<DB> {
    let e = &scene.envelopes;
    let d = e.rod_diameter;
    let (lo, hi) = d
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    let diameter = if lo == hi {
        format!("d = {} m", pgk_sim::motion::compact(lo))
    } else {
        format!(
            "d = {}–{} m by leg",
            pgk_sim::motion::compact(lo),
            pgk_sim::motion::compact(hi)
        )
    };
    let items: [(RGBColor, String); 6] = [
        (
            GUIDE,
            format!(
                "guide: cylinder of radius {} m over its stroke",
                pgk_sim::motion::compact(e.guide_radius)
            ),
        ),
        (ROD, format!("rod A_iC_i: cylinder of diameter {diameter}")),
        (
            SLIDER,
            format!(
                "slider A_i: ball of radius {} m",
                pgk_sim::motion::compact(e.slider_radius)
            ),
        ),
        (
            PLATFORM,
            "platform through its joints C_i; + the tool point P".into(),
        ),
        (BLACK, "guide base point B_i, numbered by leg".into()),
        (MARKED, closest_words(scene)),
    ];
    for (k, (colour, text)) in items.iter().enumerate() {
        // Two columns of three; the marked pair alone on the last line, full width.
        let (x, y) = if k == 5 {
            (40, 16 + 3 * 30)
        } else {
            (
                40 + (k / 3) as i32 * (PANEL.0 as i32),
                16 + (k % 3) as i32 * 30,
            )
        };
        area.draw(&Rectangle::new(
            [(x, y), (x + 28, y + 16)],
            colour.mix(0.6).filled(),
        ))?;
        let room = if k == 5 || k >= 3 {
            SIZE.0 as i32 - x - 70
        } else {
            PANEL.0 as i32 - x - 50
        };
        fitted_text(area, text, (x + 40, y), 18, room.max(1) as u32)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A run of `robot_text` through a short rectilinear motion, with its geometry.
    fn run(robot_text: &str) -> (Run, Envelopes) {
        let robot = pgk_sim::robot_file::parse(robot_text, "robot.toml").expect("robot");
        let config = pgk_sim::motion::MotionConfig {
            samples: Some(41),
            ..Default::default()
        };
        let job = pgk_sim::paper::job(&robot, "line", &config).expect("job");
        (
            pgk_sim::simulate::run_job(&job).expect("run"),
            robot.envelopes,
        )
    }

    fn mirrored(tilt: f64) -> String {
        pgk_sim::robot_file::DEFAULT_TOML.replacen(
            "tilt_deg = 0.0",
            &format!("tilt_deg = [{tilt}, -{tilt}, {tilt}, -{tilt}, {tilt}, -{tilt}]"),
            1,
        )
    }

    /// The marked parts are the pair the run's geometry reports, at the sample of that
    /// clearance, and the shapes are the run's robot's: its tilted guides, its sliders at
    /// that sample, its rods' diameters.
    #[test]
    fn the_marked_pair_is_the_reported_one_on_the_runs_robot() {
        let (r, env) = run(&mirrored(35.0));
        let g = r.geometry.expect("geometry");
        assert!(g.interferes, "a mirrored ±35° tilt interferes");
        let (kind, c) = g.clearances.smallest();
        let scene = Scene::of_run(&r, &env).expect("scene");
        let expected = match kind {
            ClearanceKind::GuideGuide => [Part::Guide(c.pair[0]), Part::Guide(c.pair[1])],
            ClearanceKind::SliderSlider => [Part::Slider(c.pair[0]), Part::Slider(c.pair[1])],
            ClearanceKind::RodRod => [Part::Rod(c.pair[0]), Part::Rod(c.pair[1])],
            ClearanceKind::RodGuide => [Part::Rod(c.pair[0]), Part::Guide(c.pair[1])],
        };
        for view in [View::Top, View::Side] {
            let shapes = scene.shapes(view);
            assert_eq!(shapes.len(), 18);
            let mut marked: Vec<Part> =
                shapes.iter().filter(|s| s.marked).map(|s| s.part).collect();
            marked.sort();
            let mut want = expected.to_vec();
            want.sort();
            assert_eq!(marked, want, "{view:?}");
        }
        // The pose is the reported clearance's sample.
        if let Some(t) = c.t_s {
            assert_eq!(scene.t, t);
        }
        let s = r
            .samples
            .iter()
            .find(|s| s.state.t == scene.t)
            .expect("a sample");
        for i in 0..LEGS {
            let a = Vector3::from(r.params.base[i]) + s.q[i] * Vector3::from(r.params.guide[i]);
            assert!((scene.legs.a[i] - a).norm() < 1e-12, "slider {}", i + 1);
        }
        // The closest points are the clearance's: their distance less the radii.
        let [p, q] = scene.closest_points().expect("points");
        let radii = match kind {
            ClearanceKind::GuideGuide => 2.0 * env.guide_radius,
            ClearanceKind::SliderSlider => 2.0 * env.slider_radius,
            ClearanceKind::RodRod => {
                (env.rod_diameter[c.pair[0] - 1] + env.rod_diameter[c.pair[1] - 1]) / 2.0
            }
            ClearanceKind::RodGuide => env.rod_diameter[c.pair[0] - 1] / 2.0 + env.guide_radius,
        };
        assert!(((p - q).norm() - radii - c.value_m).abs() < 1e-9);
        // From above, a tilted guide is a long band; the default robot's upright guides
        // are disks of the guide's radius.
        let width = |shape: &Shape| {
            let span = |c: fn(&(f64, f64)) -> f64| {
                let v = shape.outline.iter().map(c);
                v.clone().fold(f64::NEG_INFINITY, f64::max) - v.fold(f64::INFINITY, f64::min)
            };
            span(|p| p.0).max(span(|p| p.1))
        };
        let (upright, env0) = run(pgk_sim::robot_file::DEFAULT_TOML);
        let plain = Scene::of_run(&upright, &env0).expect("scene");
        let tilted = &scene.shapes(View::Top)[0];
        let straight = &plain.shapes(View::Top)[0];
        assert_eq!(tilted.part, Part::Guide(1));
        assert!((width(straight) - 2.0 * env0.guide_radius).abs() < 1e-12);
        assert!(width(tilted) > 0.5, "{}", width(tilted));
        // One scale for both views, fixed by the robot: the same windows at every pose.
        let [a, b] = scene.window(View::Top);
        let [c2, d] = scene.window(View::Side);
        assert_eq!(a[1] - a[0], b[1] - b[0]);
        assert_eq!(a[1] - a[0], d[1] - d[0]);
        assert_eq!(a, c2);
        let mut later = scene.clone();
        later.legs = plain.legs;
        assert_eq!(later.window(View::Side), scene.window(View::Side));
    }

    /// The picture is drawn for an interfering run, naming the pair in its legend, and
    /// every outline lies inside its window.
    #[test]
    fn an_interfering_run_is_drawn_with_its_pair_named() {
        let (r, env) = run(&mirrored(35.0));
        let scene = Scene::of_run(&r, &env).expect("scene");
        for view in [View::Top, View::Side] {
            let [wx, wy] = scene.window(view);
            for s in scene.shapes(view) {
                assert!(
                    s.outline
                        .iter()
                        .all(|p| (wx[0]..=wx[1]).contains(&p.0) && (wy[0]..=wy[1]).contains(&p.1)),
                    "{:?} leaves the {view:?} window",
                    s.part
                );
            }
        }
        let dir = tempfile::tempdir().expect("dir");
        let stem = dir.path().join("layout");
        draw(&scene, "a mirrored ±35° tilt", &stem).expect("drawn");
        let svg = std::fs::read_to_string(stem.with_extension("svg")).expect("svg");
        let (kind, c) = scene.closest.expect("closest");
        assert!(svg.contains(&c.describe(kind)), "{}", c.describe(kind));
        assert!(svg.contains("(interference)"));
        assert!(std::fs::metadata(stem.with_extension("png")).is_ok_and(|m| m.len() > 10_000));
    }
}
