//! Trajectory files end to end (docs/model.md section 6.1): `pgk simulate --trajectory`
//! writes what a motion's run writes, named by the file's name and the same from any
//! directory; it is refused with the motion flags; a bad file is one line naming the file,
//! line and column, and nothing is written; a trajectory task in a study, whose
//! fingerprint holds the CSV's content; the committed example is its generator's output.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use sha2::{Digest as _, Sha256};

#[allow(dead_code, reason = "only the generator's `csv` is used")]
#[path = "../examples/pocket_milling.rs"]
mod pocket_milling;

fn pgk(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pgk"))
        .args(args)
        .output()
        .expect("the pgk binary runs")
}

fn s(p: &Path) -> String {
    p.display().to_string()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn example() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/pocket_milling.csv")
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).expect("read")).expect("json")
}

/// Exits with `status`, exactly one line on stderr, `error: …`, holding each of `wanted`.
fn refused(o: &Output, status: i32, wanted: &[&str]) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(status), "{err}");
    assert_eq!(err.lines().count(), 1, "{err:?}");
    assert!(
        err.starts_with("error: ") && !err.contains("panicked"),
        "{err}"
    );
    for w in wanted {
        assert!(err.contains(w), "{err:?} lacks {w:?}");
    }
}

#[test]
fn the_committed_example_is_what_its_generator_writes() {
    let committed = std::fs::read_to_string(example()).expect("examples/pocket_milling.csv");
    assert!(
        committed == pocket_milling::csv(),
        "examples/pocket_milling.csv differs from `cargo run --example pocket_milling`"
    );
    assert!(committed.len() < 200_000, "{} bytes", committed.len());
}

#[test]
fn simulate_runs_the_example_and_reports_what_a_motion_run_does() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("run");
    let o = pgk(&[
        "simulate",
        "--robot",
        &s(&Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/default.toml")),
        "--trajectory",
        &s(&example()),
        "--out",
        &s(&out),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    // Reachable, inside the strokes, no interference, no saturation: no warning.
    assert!(o.stderr.is_empty(), "{}", stderr(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("trajectory pocket_milling.csv"), "{stdout}");
    assert!(stdout.contains("geometry: smallest clearance"), "{stdout}");
    let text = std::fs::read(example()).expect("read");
    let rows = text.iter().filter(|&&b| b == b'\n').count() - 1;
    let v = json(&out.join("summary.json"));
    assert_eq!(v["label"], "trajectory pocket_milling.csv");
    let inputs = &v["inputs"];
    assert_eq!(inputs["trajectory"], "pocket_milling.csv");
    let sha: String = Sha256::digest(&text)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    assert_eq!(inputs["sha256"], sha.as_str());
    assert_eq!(inputs["samples"], rows);
    assert_eq!(inputs["rates"], "not-a-knot cubic spline");
    assert_eq!(inputs["wrench_columns"].as_array().map(Vec::len), Some(6));
    assert_eq!(v["interferes"], false);
    assert_eq!(v["joint_limit_exceeded"], false);
    assert_eq!(v["saturated"], false);
    assert_eq!(v["actuators"].as_array().map(Vec::len), Some(6));
    let csv = std::fs::read_to_string(out.join("motion.csv")).expect("motion.csv");
    assert_eq!(csv.lines().count(), rows + 1);
    for f in [
        "forces.svg",
        "forces.png",
        "afi.png",
        "force_speed.png",
        "min_afi.png",
        "layout.png",
        "robot.toml",
        "run.json",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
    assert!(
        !out.join("motion.toml").exists(),
        "a trajectory has no motion file"
    );
    // The library's run of the same file: the same summary, every number to the bit.
    let robot = pgk_sim::robot_file::RobotDescription::default_robot();
    let trajectory = pgk_sim::trajectory::Trajectory::load(&example()).expect("valid");
    let job = pgk_sim::simulate::Job::new(
        &robot,
        &robot.design,
        "trajectory pocket_milling.csv",
        trajectory.into(),
    )
    .expect("job");
    let run = pgk_sim::simulate::run_job(&job).expect("run");
    let summary = pgk::output::RunSummary::of(&run);
    assert!(
        serde_json::to_string_pretty(&summary).expect("json") + "\n"
            == std::fs::read_to_string(out.join("summary.json")).expect("summary"),
        "summary.json is not the library's run"
    );
    // The same file elsewhere, by a relative path from another directory: the same bytes.
    let other = dir.path().join("elsewhere");
    std::fs::create_dir(&other).expect("dir");
    std::fs::copy(example(), other.join("pocket_milling.csv")).expect("copy");
    let o = Command::new(env!("CARGO_BIN_EXE_pgk"))
        .args([
            "simulate",
            "--trajectory",
            "pocket_milling.csv",
            "--out",
            "again",
        ])
        .current_dir(&other)
        .output()
        .expect("runs");
    assert!(o.status.success(), "{}", stderr(&o));
    for f in ["summary.json", "motion.csv", "forces.svg", "robot.toml"] {
        assert!(
            std::fs::read(out.join(f)).expect("first")
                == std::fs::read(other.join("again").join(f)).expect("second"),
            "{f} differs between the runs"
        );
    }
}

#[test]
fn a_trajectory_does_not_take_the_motion_flags() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = s(&dir.path().join("out"));
    let traj = s(&example());
    for flags in [
        &["--period", "3"][..],
        &["--samples", "11"],
        &["--cutting-force", "5"],
        &["--path", "curvilinear"],
        &["--tilt-deg", "10"],
        &["--motion", "m.toml"],
    ] {
        let mut args = vec!["simulate", "--trajectory", &traj, "--out", &out];
        args.extend_from_slice(flags);
        let o = pgk(&args);
        refused(&o, 2, &["--trajectory", flags[0], "cannot be used with"]);
    }
    assert!(!dir.path().join("out").exists());
    // A label is no motion parameter: it titles the run.
    let o = pgk(&[
        "simulate",
        "--trajectory",
        &traj,
        "--label",
        "pocket",
        "--out",
        &out,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        json(&dir.path().join("out/summary.json"))["label"],
        "pocket"
    );
}

#[test]
fn a_bad_trajectory_is_one_line_and_writes_nothing() {
    let dir = tempfile::tempdir().expect("temp dir");
    let bad = dir.path().join("bad.csv");
    std::fs::write(
        &bad,
        "t,x1,x2,x3,x4,x5,x6\n0,0,0,0.3,0,0,0\n0.1,0,0,0.3,0,0,0\n0.2,0,zero,0.3,0,0,0\n",
    )
    .expect("write");
    let out = dir.path().join("out");
    let o = pgk(&["simulate", "--trajectory", &s(&bad), "--out", &s(&out)]);
    refused(
        &o,
        1,
        &[&format!(
            "{}: line 4, column 3 (`x2`): `zero` is not a number",
            s(&bad)
        )],
    );
    assert!(!out.exists());
    let o = pgk(&[
        "simulate",
        "--trajectory",
        &s(&dir.path().join("absent.csv")),
        "--out",
        &s(&out),
    ]);
    refused(&o, 1, &["absent.csv: No such file or directory"]);
    // A leg that cannot reach: the sample and its time.
    std::fs::write(
        &bad,
        "t,x1,x2,x3,x4,x5,x6\n0,0,0,0.3,0,0,0\n1,0,0,0.3,0,0,0\n2,0,0,0.3,0,0,0\n3,3,0,0.3,0,0,0\n",
    )
    .expect("write");
    let o = pgk(&["simulate", "--trajectory", &s(&bad), "--out", &s(&out)]);
    refused(
        &o,
        1,
        &["trajectory bad.csv: sample 3 of 0..3 (t = 3.000000 s)"],
    );
    assert!(!out.exists());
}

#[test]
fn a_trajectory_that_saturates_warns_and_fails_when_asked() {
    let dir = tempfile::tempdir().expect("temp dir");
    let heavy = dir.path().join("heavy.csv");
    let mut text = String::from("t,x1,x2,x3,x4,x5,x6,w3\n");
    for k in 0..=20 {
        let t = k as f64 * 0.05;
        // A 3 kN push down on the tool for the middle of the run.
        let w = if (5..=15).contains(&k) { -3000.0 } else { 0.0 };
        text.push_str(&format!("{t},{},0,0.3,0,0,0,{w}\n", 0.01 * t));
    }
    std::fs::write(&heavy, text).expect("write");
    let out = dir.path().join("out");
    let o = pgk(&["simulate", "--trajectory", &s(&heavy), "--out", &s(&out)]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("warning: trajectory heavy.csv: actuator"),
        "{}",
        stderr(&o)
    );
    assert_eq!(json(&out.join("summary.json"))["saturated"], true);
    let out2 = dir.path().join("out2");
    let o = pgk(&[
        "simulate",
        "--trajectory",
        &s(&heavy),
        "--out",
        &s(&out2),
        "--fail-on-saturation",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        out2.join("summary.json").exists(),
        "the outputs are written first"
    );
}

const STUDY: &str = r#"
robot = "robot.toml"

[[axis]]
key = "rod.length"
values = [0.7, 0.8]

[[task]]
name = "pocket"
trajectory = "paths/pocket.csv"

[[task]]
name = "line"
samples = 21
"#;

fn study_dir(dir: &Path) -> PathBuf {
    std::fs::write(dir.join("robot.toml"), pgk_sim::robot_file::DEFAULT_TOML).expect("write");
    std::fs::create_dir(dir.join("paths")).expect("dir");
    std::fs::copy(example(), dir.join("paths/pocket.csv")).expect("copy");
    let study = dir.join("study.toml");
    std::fs::write(&study, STUDY).expect("write");
    study
}

#[test]
fn a_study_runs_a_trajectory_task_and_resumes_only_with_the_same_file() {
    let dir = tempfile::tempdir().expect("temp dir");
    let study = study_dir(dir.path());
    let out = dir.path().join("out");
    let o = pgk(&["study", &s(&study), "--out", &s(&out)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(out.join("results.csv")).expect("results");
    let rows: Vec<Vec<&str>> = text.lines().map(|l| l.split(',').collect()).collect();
    let col = |name: &str| rows[0].iter().position(|h| *h == name).expect(name);
    assert_eq!(rows.len(), 1 + 2 * 2);
    let st = pgk_sim::study::Study::load(&study).expect("study");
    for d in 0..2 {
        let row = &rows[1 + 2 * d];
        assert_eq!(row[col("task")], "pocket");
        assert_eq!(row[col("feasible")], "true");
        let run = st.tasks[0]
            .run(&st.design(d as u64).expect("design"))
            .expect("a trajectory has a run")
            .expect("runs");
        for leg in 1..=6 {
            let got: f64 = row[col(&format!("peak_force_N_{leg}"))]
                .parse()
                .expect("number");
            assert_eq!(
                got,
                run.sizing.actuators[leg - 1].peak_force,
                "design {d}, leg {leg}"
            );
        }
    }
    assert!(std::fs::metadata(out.join("best_task_1.png")).is_ok_and(|m| m.len() > 10_000));
    let record = json(&out.join("run.json"));
    let sha: String = Sha256::digest(std::fs::read(example()).expect("read"))
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    assert_eq!(record["trajectory_sha256"][0], sha.as_str());

    // Stopped after its record and before its rows, then the CSV changes: the partial run
    // is not resumed with it.
    let partial = dir.path().join("partial");
    let o = Command::new(env!("CARGO_BIN_EXE_pgk"))
        .args(["study", &s(&study), "--out", &s(&partial)])
        .env("PGK_INJECT_WRITE_FAILURE", "2")
        .output()
        .expect("runs");
    assert!(
        !o.status.success() && stderr(&o).contains("injected"),
        "{}",
        stderr(&o)
    );
    let csv = dir.path().join("paths/pocket.csv");
    let changed = std::fs::read_to_string(&csv).expect("read").replacen(
        "0.01,0.000001027",
        "0.01,0.000001028",
        1,
    );
    std::fs::write(&csv, changed).expect("write");
    let o = pgk(&["study", &s(&study), "--out", &s(&partial), "--resume"]);
    refused(&o, 1, &["another trajectory file"]);
    // With the file as it was, the run resumes and gives the uninterrupted run's rows.
    std::fs::copy(example(), &csv).expect("copy");
    let o = pgk(&["study", &s(&study), "--out", &s(&partial), "--resume"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        std::fs::read(partial.join("results.csv")).expect("resumed"),
        text.as_bytes()
    );
}

#[test]
fn a_bad_trajectory_task_names_the_study_key_or_the_csv_line() {
    let dir = tempfile::tempdir().expect("temp dir");
    let study = study_dir(dir.path());
    let out = s(&dir.path().join("out"));
    let with = |text: &str| {
        std::fs::write(&study, text).expect("write");
        pgk(&["study", &s(&study), "--out", &out])
    };
    let o = with(&STUDY.replace("paths/pocket.csv", "paths/absent.csv"));
    refused(
        &o,
        1,
        &[
            "study.toml: line 10: key `task[1].trajectory`: ",
            "absent.csv: No such file",
        ],
    );
    let o = with(&STUDY.replace(
        "trajectory = \"paths/pocket.csv\"",
        "trajectory = \"paths/pocket.csv\"\nperiod = 2",
    ));
    refused(
        &o,
        1,
        &[
            "key `task[1].period`: a trajectory task takes only `name`, `trajectory` and `max_deflection_m`",
        ],
    );
    let o = with(&STUDY.replace("trajectory = \"paths/pocket.csv\"", "trajectory = 3"));
    refused(&o, 1, &["key `task[1].trajectory`: must be a string"]);
    std::fs::write(
        dir.path().join("paths/pocket.csv"),
        "t,x1,x2,x3,x4,x5,x6\n0,0,0,0.3,0,0,0\n",
    )
    .expect("write");
    let o = with(STUDY);
    refused(&o, 1, &["pocket.csv: line 3: the file ends after 1 sample"]);
    assert!(!dir.path().join("out").exists());
}
