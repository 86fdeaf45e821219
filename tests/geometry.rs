//! A run's clearances and joint angles (docs/model.md section 11) reach its outputs:
//! `summary.json`'s keys, one line on stdout, a warning on stderr when the parts collide
//! and `--fail-on-interference` failing after the outputs are written.

use std::path::Path;
use std::process::{Command, Output};

fn pgk(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pgk"))
        .args(args)
        .output()
        .expect("the pgk binary runs")
}

fn s(p: &Path) -> String {
    p.display().to_string()
}

/// `text` as `dir/study.toml`, beside the default robot's file as `dir/robot.toml`.
fn study_file(dir: &Path, text: &str) -> std::path::PathBuf {
    std::fs::write(dir.join("robot.toml"), pgk_sim::robot_file::DEFAULT_TOML).expect("write");
    let study = dir.join("study.toml");
    std::fs::write(&study, text).expect("write");
    study
}

fn summary(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("summary.json")).expect("summary");
    serde_json::from_str(&text).expect("json")
}

#[test]
fn a_run_reports_its_clearances_and_joint_angles() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("run");
    let o = pgk(&["simulate", "--samples", "21", "--out", &s(&out)]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    let line = stdout
        .lines()
        .find(|l| l.starts_with("geometry: smallest clearance"))
        .expect("the geometry line");
    assert!(line.contains("largest joint angles"), "{line}");
    assert!(
        o.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v = summary(&out);
    for key in [
        "guide_guide_m",
        "slider_slider_m",
        "rod_rod_m",
        "rod_guide_m",
    ] {
        let c = &v["clearances"][key];
        assert!(c["value_m"].as_f64().is_some(), "{key}: {c}");
        assert_eq!(c["pair"].as_array().map(Vec::len), Some(2), "{key}");
        // Only the guides' clearance is of the geometry alone, without a time.
        assert_eq!(c["t_s"].is_null(), key == "guide_guide_m", "{key}: {c}");
    }
    let min = v["min_clearance_m"].as_f64().expect("min");
    assert!(min > 0.0 && v["interferes"] == false, "{v}");
    assert_eq!(v["joint_limit_exceeded"], false);
    for key in ["max_slider_joint_angle_deg", "max_platform_joint_angle_deg"] {
        assert!(
            v[key]["value_deg"].as_f64().is_some_and(|a| a >= 0.0),
            "{key}"
        );
        assert!(
            v[key]["leg"].as_u64().is_some_and(|l| (1..=6).contains(&l)),
            "{key}"
        );
    }
    // The same numbers as the library's checks of the same run.
    let robot = pgk_sim::robot_file::RobotDescription::default_robot();
    let config = pgk_sim::motion::MotionConfig {
        samples: Some(21),
        ..Default::default()
    };
    let job = pgk_sim::paper::job(&robot, "run", &config).expect("job");
    let run = pgk_sim::simulate::run_job(&job).expect("run");
    let g = run.geometry.expect("geometry");
    assert_eq!(g.min_clearance_m, min);
    assert_eq!(
        g.clearances.rod_rod.value_m,
        v["clearances"]["rod_rod_m"]["value_m"]
            .as_f64()
            .expect("rod")
    );
}

#[test]
fn interference_warns_and_fails_only_when_asked() {
    let dir = tempfile::tempdir().expect("temp dir");
    // Guides mirrored by ±30°: those of legs 1 and 6 cross (docs/model.md section 11).
    let robot = dir.path().join("mirrored.toml");
    let text = pgk_sim::robot_file::DEFAULT_TOML.replacen(
        "tilt_deg = 0.0",
        "tilt_deg = [30, -30, 30, -30, 30, -30]",
        1,
    );
    assert_ne!(text, pgk_sim::robot_file::DEFAULT_TOML);
    std::fs::write(&robot, text).expect("write");
    for fail in [false, true] {
        let out = dir.path().join(format!("run-{fail}"));
        let mut args = vec!["simulate", "--samples", "21", "--robot"];
        let (r, o) = (s(&robot), s(&out));
        args.extend([r.as_str(), "--out", o.as_str()]);
        if fail {
            args.push("--fail-on-interference");
        }
        let o = pgk(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.success(), !fail, "{err}");
        let warning = err
            .lines()
            .find(|l| l.starts_with("warning: "))
            .expect("a warning");
        assert!(
            warning.contains("interference: guides") && warning.contains("clearance -"),
            "{warning}"
        );
        if fail {
            assert!(err.contains("error: 1 run(s) interfere"), "{err}");
        }
        // Written either way.
        let v = summary(&out);
        assert_eq!(v["interferes"], true);
        assert!(
            v["clearances"]["guide_guide_m"]["value_m"]
                .as_f64()
                .expect("gg")
                < 0.0
        );
    }
}

/// In a study a design whose parts collide is infeasible, on every task (motions and pose
/// grids), with a reason naming the kind, the pair and, where it depends on time, when;
/// the others rank as before.
#[test]
fn an_interfering_design_is_infeasible_with_its_reason() {
    let dir = tempfile::tempdir().expect("temp dir");
    let study = study_file(
        dir.path(),
        r#"
robot = "robot.toml"

[[axis]]
key = "guide.tilt_deg"
values = [0, [30, -30, 30, -30, 30, -30]]

[[task]]
name = "line"
path = "rectilinear"
period = 2.0
samples = 21

[[task]]
name = "at rest"
[task.poses]
x = { range = [-0.05, 0.05], steps = 2 }
z = 0.35
"#,
    );
    let out = dir.path().join("out");
    let o = pgk(&["study", &s(&study), "--out", &s(&out)]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(out.join("results.csv")).expect("results");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).expect(name);
    let (design, feasible, reason) = (col("design"), col("feasible"), col("reason"));
    let rows: Vec<Vec<String>> = lines
        .map(|l| {
            pgk::output::csv_cells(l)
                .into_iter()
                .map(|c| c.into_owned())
                .collect()
        })
        .collect();
    assert_eq!(rows.len(), 4);
    for r in &rows {
        // Design 0 (vertical guides) is clear; design 1's mirrored guides cross.
        if r[design] == "0" {
            assert_eq!(r[feasible], "true", "{r:?}");
        } else {
            assert_eq!(r[feasible], "false", "{r:?}");
            let why = &r[reason];
            assert!(
                why.starts_with("interference: guides ") && why.contains("clearance -0.04 m"),
                "{why}"
            );
        }
    }
    let summary = summary(&out);
    assert_eq!(summary["feasible_designs"], 1);
}

/// `min_clearance_m` and `max_joint_angle_deg` are study metrics: columns of
/// `results.csv` equal to the run's own geometry, usable as the objective and in
/// constraints.
#[test]
fn clearance_and_joint_angle_are_study_metrics() {
    let dir = tempfile::tempdir().expect("temp dir");
    let study = study_file(
        dir.path(),
        r#"
robot = "robot.toml"

[[axis]]
key = "guide.tilt_deg"
values = [0, 10]

[[task]]
name = "line"
path = "rectilinear"
period = 2.0
samples = 21

[rank]
objective = "min_clearance_m"
second = "max_joint_angle_deg"

[[rank.constraint]]
metric = "max_joint_angle_deg"
at_most = 90
"#,
    );
    let out = dir.path().join("out");
    let o = pgk(&["study", &s(&study), "--out", &s(&out)]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(out.join("results.csv")).expect("results");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).expect(name);
    let (c, a) = (col("min_clearance_m"), col("max_joint_angle_deg"));
    let robot = pgk_sim::robot_file::RobotDescription::default_robot();
    let mut clearances = Vec::new();
    for (d, line) in lines.enumerate() {
        let cells: Vec<&str> = line.split(',').collect();
        let mut r = robot.clone();
        r.design.tilt = [(10.0 * d as f64).to_radians(); 6];
        let config = pgk_sim::motion::MotionConfig {
            path: Some(pgk_sim::motion::PathKind::Rectilinear),
            period: Some(2.0),
            samples: Some(21),
            ..Default::default()
        };
        let job = pgk_sim::paper::job(&r, "line", &config).expect("job");
        let g = pgk_sim::simulate::run_job(&job)
            .expect("run")
            .geometry
            .expect("geometry");
        let clearance: f64 = cells[c].parse().expect("clearance");
        assert_eq!(clearance, g.min_clearance_m, "design {d}");
        let angle: f64 = cells[a].parse().expect("angle");
        assert_eq!(
            angle,
            g.max_slider_joint_angle_deg
                .value_deg
                .max(g.max_platform_joint_angle_deg.value_deg),
            "design {d}"
        );
        clearances.push(clearance);
    }
    assert_eq!(clearances.len(), 2);
    assert_ne!(clearances[0], clearances[1]);
    // The larger clearance ranks first.
    let best = if clearances[0] > clearances[1] { 0 } else { 1 };
    assert_eq!(summary(&out)["best"][0]["design"], best);
}

/// `pgk compare` warns of each robot and task whose parts collide, compares their
/// clearances in `differences.csv`, and fails on it only when asked.
#[test]
fn compare_warns_of_interference() {
    let dir = tempfile::tempdir().expect("temp dir");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mirrored = dir.path().join("mirrored.toml");
    std::fs::write(
        &mirrored,
        pgk_sim::robot_file::DEFAULT_TOML.replacen(
            "tilt_deg = 0.0",
            "tilt_deg = [30, -30, 30, -30, 30, -30]",
            1,
        ),
    )
    .expect("write");
    let default = s(&root.join("robots/default.toml"));
    for fail in [false, true] {
        let out = dir.path().join(format!("cmp-{fail}"));
        let mut args = vec!["compare", &default, "", "--out", ""];
        let (m, o) = (s(&mirrored), s(&out));
        args[2] = &m;
        args[4] = &o;
        if fail {
            args.push("--fail-on-interference");
        }
        let o = pgk(&args);
        assert_eq!(o.status.success(), !fail);
        let err = String::from_utf8_lossy(&o.stderr);
        let warnings: Vec<&str> = err.lines().filter(|l| l.starts_with("warning: ")).collect();
        assert!(!warnings.is_empty(), "{err}");
        assert!(
            warnings
                .iter()
                .all(|w| w.starts_with("warning: mirrored, ") && w.contains(": interference: ")),
            "{err}"
        );
        let diff = std::fs::read_to_string(out.join("differences.csv")).expect("written");
        assert!(diff.contains(",all,min_clearance_m,"), "no clearance row");
    }
}
