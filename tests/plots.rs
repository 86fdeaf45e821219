//! Every kind of picture the command writes (the paper's figures and variant layouts,
//! `simulate`'s plots and layout, a study's pictures, `compare`'s plots, `identify`'s and
//! `excite`'s), read back as the PNG is rendered (each text element outlined in the
//! embedded font): every text element lies inside the image, no number reads as negative
//! zero and no number carries a bare trailing `.0`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use resvg::usvg::{Group, Node};

fn pgk(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pgk"))
        .args(args)
        .output()
        .expect("the pgk binary runs")
}

fn s(p: &Path) -> String {
    p.display().to_string()
}

fn root(rel: &str) -> String {
    format!("{}/{rel}", env!("CARGO_MANIFEST_DIR"))
}

/// Every text element under `g` (outlined as the path `pgk-text-K`): its words (the
/// `K`-th of `words`) and its box in image pixels.
fn texts(g: &Group, words: &[String], out: &mut Vec<(String, resvg::usvg::Rect)>) {
    for node in g.children() {
        if let Node::Group(g) = node {
            texts(g, words, out);
        } else if let Some(k) = node.id().strip_prefix("pgk-text-") {
            let k: usize = k.parse().expect("a text's index");
            let b = node.abs_bounding_box().expect("a drawn text has a box");
            out.push((words[k].clone(), b));
        }
    }
}

/// The SVG files under `dir`, sorted.
fn svgs(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir).expect("dir") {
        let p = entry.expect("entry").path();
        if p.is_dir() {
            out.extend(svgs(&p));
        } else if p.extension().is_some_and(|e| e == "svg") {
            out.push(p);
        }
    }
    out.sort();
    out
}

/// What is wrong with a number written in `words`: a negative zero or a trailing `.0`.
fn bad_number(words: &str) -> Option<String> {
    words
        .split(|c: char| c.is_whitespace() || matches!(c, ',' | '(' | ')' | '[' | ']' | ':' | ';'))
        .find_map(|token| {
            let v: f64 = token.parse().ok()?;
            let trailing_zero = token.contains('.') && token.trim_end_matches('0').ends_with('.');
            if v == 0.0 && token.starts_with('-') {
                Some(format!("negative zero `{token}`"))
            } else if trailing_zero {
                Some(format!("trailing zero `{token}`"))
            } else {
                None
            }
        })
}

/// What is wrong with the SVG picture `svg` named `name`, one line per text element.
fn problems(name: &str, svg: &str) -> Vec<String> {
    let (tree, words) = pgk::plot::svg_tree(svg).expect("parses");
    let (w, h) = (tree.size().width(), tree.size().height());
    let mut found = Vec::new();
    texts(tree.root(), &words, &mut found);
    let mut out = Vec::new();
    if found.is_empty() {
        out.push(format!("{name}: no text"));
    }
    if found.len() != words.len() {
        out.push(format!(
            "{name}: {} texts outlined, {} drawn",
            words.len(),
            found.len()
        ));
    }
    for (words, b) in found {
        if b.left() < 0.0 || b.top() < 0.0 || b.right() > w || b.bottom() > h {
            out.push(format!(
                "{name}: `{words}` at [{:.0}, {:.0}]–[{:.0}, {:.0}] leaves the {w}×{h} image",
                b.left(),
                b.top(),
                b.right(),
                b.bottom()
            ));
        }
        if let Some(p) = bad_number(&words) {
            out.push(format!("{name}: `{words}`: {p}"));
        }
    }
    out
}

/// Checks every picture under `dir`; returns how many were checked.
fn check_pictures(dir: &Path) -> usize {
    let files = svgs(dir);
    let mut found = Vec::new();
    for f in &files {
        let name = f.file_name().map(|n| n.to_string_lossy().into_owned());
        let svg = std::fs::read_to_string(f).expect("svg");
        found.extend(problems(&name.unwrap_or_default(), &svg));
    }
    assert!(found.is_empty(), "{}", found.join("\n"));
    files.len()
}

#[test]
fn no_text_leaves_any_picture_and_no_number_reads_as_negative_zero() {
    let dir = tempfile::tempdir().expect("dir");
    let d = dir.path();
    let paper = d.join("paper");
    let o = pgk(&["paper", "--out", &s(&paper)]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // Five plots for each of eight figures (forces, force index, force against speed,
    // minimum index, deflection), a layout per variant of the four tilt figures, and the
    // closest run's layout.
    assert_eq!(check_pictures(&paper), 8 * 5 + 4 * 3 + 1);

    let sim = d.join("simulate");
    let o = pgk(&[
        "simulate",
        "--path",
        "curvilinear",
        "--period",
        "1",
        "--tilt-deg",
        "35",
        "--tilt-pattern",
        "mirrored",
        "--label",
        "a long label: the curvilinear half turn in one second with mirrored guides tilted by ±35°",
        "--out",
        &s(&sim),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(check_pictures(&sim) >= 5);

    let study = d.join("study");
    let o = pgk(&[
        "study",
        &root("studies/tilt_and_rods.toml"),
        "--out",
        &s(&study),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // Two axes, the front, a picture per task (two motions and a pose grid).
    assert_eq!(check_pictures(&study), 2 + 1 + 3);

    let compare = d.join("compare");
    let o = pgk(&[
        "compare",
        &root("robots/default.toml"),
        &root("robots/ballscrew.toml"),
        "--out",
        &s(&compare),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(check_pictures(&compare) >= 12);
}

#[test]
fn the_number_check_finds_what_it_looks_for() {
    assert!(bad_number("-0").is_some());
    assert!(bad_number("a tick -0.000").is_some());
    assert!(bad_number("100.0").is_some());
    assert!(bad_number("(-0.0, 2)").is_some());
    assert!(bad_number("100 -20 0.25 Z_p = 0.3 m λ = ±30° -0.04 m").is_none());
}

#[test]
fn the_canvas_check_finds_text_past_an_edge() {
    let svg = |x: i32, words: &str| {
        format!(
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="400" height="100"><text x="{x}" y="50" font-family="sans-serif" font-size="20">{words}</text></svg>"#
        )
    };
    assert!(problems("inside", &svg(10, "a headline")).is_empty());
    let cut = problems("cut", &svg(330, "a headline"));
    assert!(
        cut.len() == 1 && cut[0].contains("leaves the 400×100 image"),
        "{cut:?}"
    );
    assert_eq!(problems("zero", &svg(10, "-0.000")).len(), 1);
}

/// `pgk identify`'s pictures (forces, residuals, %σ bars, validation) on measurements of
/// the default robot along a five-harmonic motion, its forces from the model.
#[test]
#[expect(
    clippy::needless_range_loop,
    reason = "pose, rate and acceleration indexed alike"
)]
fn identify_pictures_keep_their_text_inside() {
    use pgk_generated::{Convention, Params, Robot, Vector6};
    let robot = Robot::new(Params::default(), Convention::Rpy).expect("robot");
    let mut csv = String::from(
        "t,x1,x2,x3,x4,x5,x6,xd1,xd2,xd3,xd4,xd5,xd6,xdd1,xdd2,xdd3,xdd4,xdd5,xdd6,tau1,tau2,tau3,tau4,tau5,tau6\n",
    );
    for k in 0..2001 {
        let t = k as f64 * 2e-3;
        let mut s = [[0.0; 6]; 3];
        s[0][2] = 0.5;
        for c in 0..6 {
            let a = if c < 3 { 0.02 } else { 0.04 };
            for l in 1..=5 {
                let (w, ph) = (2.5 * l as f64 + 0.3 * c as f64, 0.7 * (c * l) as f64);
                s[0][c] += a / l as f64 * (w * t + ph).sin();
                s[1][c] += a / l as f64 * w * (w * t + ph).cos();
                s[2][c] -= a / l as f64 * w * w * (w * t + ph).sin();
            }
        }
        let tau = robot
            .actuator_forces(&s[0].into(), &s[1].into(), &s[2].into(), &Vector6::zeros())
            .expect("forces");
        // A little deterministic "noise" so that the residuals and %σ are not all zero.
        let row: Vec<String> = std::iter::once(t)
            .chain(s.iter().flatten().copied())
            .chain((0..6).map(|i| tau[i] + 0.01 * ((k * 7 + i * 13) as f64).sin()))
            .map(|v| format!("{v:?}"))
            .collect();
        csv.push_str(&row.join(","));
        csv.push('\n');
    }
    let dir = tempfile::tempdir().expect("dir");
    let data = dir.path().join("run.csv");
    std::fs::write(&data, csv).expect("data");
    let out = dir.path().join("id");
    let o = pgk(&[
        "identify",
        "--robot",
        &root("robots/default.toml"),
        "--data",
        &s(&data),
        "--validate",
        &s(&data),
        "--out",
        &s(&out),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(check_pictures(&out), 4);
}

/// `pgk excite`'s picture of the six pose coordinates over one period.
#[test]
fn excite_picture_keeps_its_text_inside() {
    let dir = tempfile::tempdir().expect("dir");
    let out = dir.path().join("ex");
    let o = pgk(&[
        "excite",
        "--robot",
        &root("robots/default.toml"),
        "--harmonics",
        "3",
        "--samples",
        "40",
        "--iterations",
        "2",
        "--restarts",
        "1",
        "--out",
        &s(&out),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(check_pictures(&out), 1);
}
