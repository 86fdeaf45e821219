//! `pgk study`: designs in grid order, one row per design × task with the sizing metrics
//! of a direct simulation, failed designs as rows with their reason, the same results for
//! one and two threads, bad study files refused before any work.

use std::path::Path;
use std::process::{Command, Output};

use pgk_sim::study::Study;

fn pgk(args: &[&str], threads: Option<&str>) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_pgk"));
    c.args(args);
    if let Some(t) = threads {
        c.env("RAYON_NUM_THREADS", t);
    }
    c.output().expect("the pgk binary runs")
}

fn s(p: &Path) -> String {
    p.display().to_string()
}

const STUDY: &str = r#"
robot = "robot.toml"

[[axis]]
key = "guide.tilt_deg"
values = [0, 20, [20, -20, 20, -20, 20, -20]]

[[axis]]
key = "rod.length"
values = [0.15, 0.75, 0.8]

[[task]]
name = "line"
path = "rectilinear"
period = 2.0
samples = 41

[[task]]
name = "arc, F_c = 100 N"
path = "curvilinear"
period = 1.0
cutting_force = 100.0
samples = 41
"#;

fn setup(dir: &Path, study: &str) -> std::path::PathBuf {
    std::fs::write(dir.join("robot.toml"), pgk_sim::robot_file::DEFAULT_TOML).expect("write");
    let path = dir.join("study.toml");
    std::fs::write(&path, study).expect("write");
    path
}

fn rows(path: &Path) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(path).expect("results");
    text.lines()
        .map(|l| {
            // The task names here have one quoted comma at most.
            let mut cells = Vec::new();
            let mut cur = String::new();
            let mut quoted = false;
            for c in l.chars() {
                match c {
                    '"' => quoted = !quoted,
                    ',' if !quoted => cells.push(std::mem::take(&mut cur)),
                    _ => cur.push(c),
                }
            }
            cells.push(cur);
            cells
        })
        .collect()
}

/// `results.parquet` holds `results.csv`'s columns, named and ordered as its header, and
/// in each cell the value its CSV cell reads as (the same bits for a double), null for an
/// empty cell; `design` is an integer, `feasible` and `saturated` booleans, `task` and
/// `reason` strings. Read with the parquet crate's record reader; the CSV split by this
/// file's own `rows`.
fn assert_parquet_is_the_csv(out: &Path) {
    use parquet::file::reader::{FileReader as _, SerializedFileReader};
    use parquet::record::Field;
    let table = rows(&out.join("results.csv"));
    let file = std::fs::File::open(out.join("results.parquet")).expect("results.parquet");
    let reader = SerializedFileReader::new(file).expect("a Parquet file");
    let schema = reader.metadata().file_metadata().schema_descr();
    let names: Vec<String> = schema
        .columns()
        .iter()
        .map(|c| c.name().to_owned())
        .collect();
    assert_eq!(names, table[0], "the columns");
    let mut n = 0;
    for (k, row) in reader.get_row_iter(None).expect("rows").enumerate() {
        let row = row.expect("a row");
        let csv = &table[1 + k];
        for (j, (name, field)) in row.get_column_iter().enumerate() {
            let cell = &csv[j];
            let same = match field {
                Field::Null => cell.is_empty(),
                Field::Long(v) => {
                    *v == cell.parse::<i64>().expect("an integer") && name == "design"
                }
                Field::Bool(v) => cell == if *v { "true" } else { "false" },
                // An empty cell is null, not an empty string.
                Field::Str(v) => !cell.is_empty() && v == cell,
                Field::Double(v) => v.to_bits() == cell.parse::<f64>().expect("a number").to_bits(),
                other => panic!("{name}: {other:?}"),
            };
            assert!(same, "row {k}, {name}: {field:?} against `{cell}`");
        }
        n += 1;
    }
    assert_eq!(n, table.len() - 1, "the rows");
}

#[test]
fn a_study_runs_every_design_and_task_and_ranks_them() {
    let dir = tempfile::tempdir().expect("temp dir");
    let study = setup(dir.path(), STUDY);
    let out = dir.path().join("out");
    let o = pgk(&["study", &s(&study), "--out", &s(&out)], None);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // stderr is not a terminal here: no progress bar, nothing at all.
    assert!(
        o.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_parquet_is_the_csv(&out);
    let table = rows(&out.join("results.csv"));
    let header = &table[0];
    let col = |name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("{name}"))
    };
    assert_eq!(table.len(), 1 + 9 * 2, "3 × 3 designs × 2 tasks");
    // Grid order, the last axis fastest: design 4 is tilt 20°, rod 0.75 m.
    let r = &table[1 + 4 * 2];
    assert_eq!(r[col("design")], "4");
    assert_eq!(r[col("guide.tilt_deg[1]")], "20");
    assert_eq!(r[col("guide.tilt_deg[2]")], "20");
    assert_eq!(r[col("rod.length")], "0.75");
    assert_eq!(r[col("task")], "line");
    // Mirrored: legs alternate.
    assert_eq!(table[1 + 7 * 2][col("guide.tilt_deg[2]")], "-20");
    // Rods of 0.15 m cannot reach: rows with a reason, and the study went on.
    let short = &table[1];
    assert_eq!(short[col("feasible")], "false");
    assert!(
        short[col("reason")].contains("cannot reach"),
        "{}",
        short[col("reason")]
    );
    assert_eq!(table[3][col("feasible")], "true");
    // A row's metrics are those of the design simulated directly.
    let st = Study::load(&study).expect("study");
    let robot = st.design(4).expect("design 4");
    let run = st.tasks[0]
        .run(&robot)
        .expect("a motion task")
        .expect("run");
    for leg in 1..=6 {
        let got: f64 = r[col(&format!("peak_force_N_{leg}"))]
            .parse()
            .expect("number");
        assert_eq!(got, run.sizing.actuators[leg - 1].peak_force, "leg {leg}");
    }
    // The ranking: feasible designs by their largest peak force over tasks and actuators.
    let ranking = rows(&out.join("ranking.csv"));
    assert_eq!(ranking.len(), 1 + 6, "the six designs with reachable rods");
    let objective: Vec<f64> = ranking[1..]
        .iter()
        .map(|r| r.last().expect("objective").parse().expect("number"))
        .collect();
    assert!(objective.windows(2).all(|w| w[0] <= w[1]), "{objective:?}");
    let best: usize = ranking[1][1].parse().expect("design");
    let worst_of = |d: usize| {
        table[1..]
            .iter()
            .filter(|r| r[col("design")] == d.to_string())
            .flat_map(|r| {
                (1..=6)
                    .map(|leg| {
                        r[col(&format!("peak_force_N_{leg}"))]
                            .parse::<f64>()
                            .expect("number")
                    })
                    .collect::<Vec<_>>()
            })
            .fold(0.0, f64::max)
    };
    assert_eq!(worst_of(best), objective[0]);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("summary"))
            .expect("json");
    assert_eq!(summary["designs"], 9);
    assert_eq!(summary["feasible_designs"], 6);
    assert_eq!(summary["best"][0]["design"], best);
    // The pictures: the objective against each axis, the best designs' curves per task.
    for f in [
        "objective_vs_guide_tilt_deg.png",
        "objective_vs_rod_length.png",
        "best_task_1.png",
        "best_task_2.png",
    ] {
        assert!(
            std::fs::metadata(out.join(f)).is_ok_and(|m| m.len() > 10_000),
            "{f}"
        );
    }
    pgk::outdir::verify(&out).expect("a complete result");
}

#[test]
fn results_are_the_same_for_one_and_two_threads() {
    let dir = tempfile::tempdir().expect("temp dir");
    let study = setup(dir.path(), STUDY);
    let read = |threads: &str| {
        let out = dir.path().join(format!("out{threads}"));
        let o = pgk(&["study", &s(&study), "--out", &s(&out)], Some(threads));
        assert!(o.status.success());
        (
            std::fs::read(out.join("results.csv")).expect("results"),
            std::fs::read(out.join("ranking.csv")).expect("ranking"),
            std::fs::read(out.join("results.parquet")).expect("parquet"),
        )
    };
    assert!(read("1") == read("2"), "thread count changed the results");
}

#[test]
fn bad_study_files_are_refused_before_any_work() {
    let dir = tempfile::tempdir().expect("temp dir");
    let cases: [(&str, &str, &[&str]); 5] = [
        (
            "key = \"rod.length\"",
            "key = \"rod.lenght\"",
            &["axis[2].key", "not a key of the robot file", "line 9"],
        ),
        (
            "values = [0.15, 0.75, 0.8]",
            "values = []",
            &["axis[2]", "no values", "line 8"],
        ),
        (
            "values = [0.15, 0.75, 0.8]",
            "range = [0.5, 0.8]\nsteps = 100000",
            &["max_designs", "300000 designs"],
        ),
        ("period = 2.0", "period = -2.0", &["task[1]", "period"]),
        (
            "values = [0.15, 0.75, 0.8]",
            "values = [0.15, nan]",
            &["axis[2]", "finite"],
        ),
    ];
    for (old, new, wanted) in cases {
        assert!(STUDY.contains(old), "{old}");
        let study = setup(dir.path(), &STUDY.replacen(old, new, 1));
        let out = dir.path().join("never");
        let o = pgk(&["study", &s(&study), "--out", &s(&out)], None);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{new}: succeeded");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains("study.toml"), "{err}");
        for w in wanted {
            assert!(err.contains(w), "{err:?} lacks {w:?}");
        }
        assert!(!out.exists(), "no output for a refused study");
    }
}

#[test]
fn latin_and_random_sampling_are_seeded_and_stratified() {
    let dir = tempfile::tempdir().expect("temp dir");
    let study = |sampling: &str, seed: u64| {
        format!(
            "robot = \"robot.toml\"\nsampling = \"{sampling}\"\nsamples = 10\nseed = {seed}\n\n\
             [[axis]]\nkey = \"guide.tilt_deg\"\nrange = [0, 40]\n\n\
             [[axis]]\nkey = \"rod.length\"\nrange = [0.7, 0.8]\n\n\
             [[task]]\nname = \"line\"\nperiod = 2.0\nsamples = 21\n"
        )
    };
    let run = |text: &str, name: &str| {
        let path = setup(dir.path(), text);
        let out = dir.path().join(name);
        let o = pgk(&["study", &s(&path), "--out", &s(&out)], None);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        rows(&out.join("results.csv"))
    };
    let latin = run(&study("latin", 3), "latin");
    assert_eq!(latin.len(), 1 + 10);
    // Every axis: one design in each tenth of its range.
    for (col, lo, hi) in [(1, 0.0, 40.0), (2, 0.7, 0.8)] {
        let mut strata: Vec<usize> = latin[1..]
            .iter()
            .map(|r| {
                let v: f64 = r[col].parse().expect("number");
                assert!((lo..hi).contains(&v), "{v}");
                ((v - lo) / (hi - lo) * 10.0) as usize
            })
            .collect();
        strata.sort_unstable();
        assert_eq!(strata, (0..10).collect::<Vec<_>>(), "column {col}");
    }
    // Seeded: the same seed, the same designs; another seed, others.
    assert_eq!(run(&study("latin", 3), "again"), latin);
    assert_ne!(run(&study("latin", 4), "other"), latin);
    let random = run(&study("random", 3), "random");
    assert_eq!(random.len(), 1 + 10);
    assert!(
        random[1..].iter().all(|r| r[4] == "true"),
        "every sampled design is a valid robot"
    );
}

#[test]
fn shards_merge_into_the_single_machine_result() {
    let dir = tempfile::tempdir().expect("temp dir");
    let study = setup(dir.path(), STUDY);
    let whole = dir.path().join("whole");
    let o = pgk(&["study", &s(&study), "--out", &s(&whole)], None);
    assert!(o.status.success());
    // Three shards as separate processes, merged in another order.
    let mut shards = Vec::new();
    for k in 1..=3 {
        let out = dir.path().join(format!("shard{k}"));
        let o = pgk(
            &[
                "study",
                &s(&study),
                "--shard",
                &format!("{k}/3"),
                "--out",
                &s(&out),
            ],
            None,
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        shards.push(s(&out));
    }
    // A shard writes no best files (its ranking is of its block); the merge does.
    assert!(std::fs::metadata(dir.path().join("shard1").join("best_1.toml")).is_err());
    let merged = dir.path().join("merged");
    let mut args = vec!["study".to_owned(), "merge".to_owned(), s(&study)];
    args.extend([shards[2].clone(), shards[0].clone(), shards[1].clone()]);
    args.extend(["--out".to_owned(), s(&merged)]);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = pgk(&args, None);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "results.csv",
        "results.parquet",
        "ranking.csv",
        "summary.json",
        "best_1.toml",
        "best_5.toml",
    ] {
        let a = std::fs::read(whole.join(f)).expect("whole");
        let b = std::fs::read(merged.join(f)).expect("merged");
        assert!(a == b, "{f} differs after merging");
    }
    // Missing a shard: refused.
    let o = pgk(
        &[
            "study",
            "merge",
            &s(&study),
            &shards[0],
            &shards[1],
            "--out",
            &s(&dir.path().join("bad")),
        ],
        None,
    );
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("shard"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// A study with constraints and a second objective: the ranking holds exactly the
/// designs that complete every task and meet every constraint, best first, and its
/// Pareto front is the non-dominated set (checked by brute force from results.csv).
#[test]
fn constraints_and_the_pareto_front() {
    let dir = tempfile::tempdir().expect("temp dir");
    let text = format!(
        "{}\n[rank]\nobjective = \"peak_force_N\"\nsecond = \"min_inverse_condition\"\nbest = 3\n\n\
         [[rank.constraint]]\nmetric = \"stroke_margin_m\"\nat_least = 0.0\n\n\
         [[rank.constraint]]\nmetric = \"peak_speed_m_s\"\nat_most = 0.3\n",
        STUDY.replace(
            "values = [0.15, 0.75, 0.8]",
            "range = [0.7, 0.8]\nsteps = 5"
        )
    );
    let study = setup(dir.path(), &text);
    let out = dir.path().join("out");
    let o = pgk(&["study", &s(&study), "--out", &s(&out)], None);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let table = rows(&out.join("results.csv"));
    let col = |name: &str| table[0].iter().position(|h| h == name).expect(name);
    let worst = |d: u64, key: &str, max: bool| {
        let cells = table[1..]
            .iter()
            .filter(|r| r[col("design")] == d.to_string())
            .flat_map(|r| {
                let cols: Vec<usize> = if key == "min_inverse_condition" {
                    vec![col(key)]
                } else {
                    (1..=6).map(|l| col(&format!("{key}_{l}"))).collect()
                };
                cols.into_iter()
                    .map(|c| r[c].parse::<f64>().expect("number"))
                    .collect::<Vec<_>>()
            });
        if max {
            cells.fold(f64::NEG_INFINITY, f64::max)
        } else {
            cells.fold(f64::INFINITY, f64::min)
        }
    };
    let designs = 15u64;
    let feasible: Vec<u64> = (0..designs)
        .filter(|&d| {
            table[1..]
                .iter()
                .filter(|r| r[col("design")] == d.to_string())
                .all(|r| r[col("feasible")] == "true")
                && worst(d, "stroke_margin_m", false) >= 0.0
                && worst(d, "peak_speed_m_s", true) <= 0.3
        })
        .collect();
    let ranking = rows(&out.join("ranking.csv"));
    let rcol = |name: &str| ranking[0].iter().position(|h| h == name).expect(name);
    let mut ranked: Vec<u64> = ranking[1..]
        .iter()
        .map(|r| r[rcol("design")].parse().expect("design"))
        .collect();
    let objective: Vec<f64> = ranking[1..]
        .iter()
        .map(|r| r[rcol("objective_peak_force_N")].parse().expect("number"))
        .collect();
    assert!(objective.windows(2).all(|w| w[0] <= w[1]), "{objective:?}");
    for (r, &d) in ranking[1..].iter().zip(&ranked) {
        assert_eq!(
            r[rcol("objective_peak_force_N")].parse::<f64>().expect("n"),
            worst(d, "peak_force_N", true)
        );
        let on_front = r[rcol("pareto_front")] == "true";
        let (f, c) = (
            worst(d, "peak_force_N", true),
            worst(d, "min_inverse_condition", false),
        );
        let dominated = feasible.iter().any(|&e| {
            let (f2, c2) = (
                worst(e, "peak_force_N", true),
                worst(e, "min_inverse_condition", false),
            );
            f2 <= f && c2 >= c && (f2 < f || c2 > c)
        });
        assert_eq!(on_front, !dominated, "design {d}");
    }
    ranked.sort_unstable();
    assert_eq!(ranked, feasible, "the ranked designs are the feasible ones");
    assert!(
        !feasible.is_empty() && feasible.len() < designs as usize,
        "the constraints bite: {feasible:?}"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("summary"))
            .expect("json");
    assert_eq!(summary["feasible_designs"], feasible.len());
    assert_eq!(
        summary["best"].as_array().map(Vec::len),
        Some(3.min(feasible.len()))
    );
    let violating: u64 = summary["violating_per_constraint"]
        .as_array()
        .expect("array")
        .iter()
        .map(|v| v["designs"].as_u64().expect("count"))
        .sum();
    let failed: u64 = summary["failed_per_task"]
        .as_array()
        .expect("array")
        .iter()
        .map(|v| v["designs"].as_u64().expect("count"))
        .sum();
    assert_eq!(violating + failed + feasible.len() as u64, designs);
    assert!(std::fs::metadata(out.join("pareto.png")).is_ok_and(|m| m.len() > 10_000));
}

/// A static pose grid's metrics are the forces of the checked API at its poses, and
/// `paper = true` stands for the paper's eighteen runs.
#[test]
fn pose_grids_and_the_paper_tasks() {
    let dir = tempfile::tempdir().expect("temp dir");
    let text = "robot = \"robot.toml\"\n\n[[axis]]\nkey = \"platform.mass\"\nvalues = [10, 20]\n\n\
                [[task]]\nname = \"workspace\"\n[task.poses]\nx = { range = [-0.05, 0.05], steps = 3 }\n\
                y = 0.02\nz = { range = [0.3, 0.4], steps = 2 }\nroll_deg = { range = [-10, 10], steps = 3 }\n\
                wrench = [0, 0, -200, 0, 0, 0]\n\n[[task]]\npaper = true\n";
    let study = setup(dir.path(), text);
    let out = dir.path().join("out");
    let o = pgk(&["study", &s(&study), "--out", &s(&out)], None);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_parquet_is_the_csv(&out);
    let st = Study::load(&study).expect("study");
    assert_eq!(st.tasks.len(), 1 + 18);
    assert_eq!(st.tasks[1].name, "fig3 Z_p = 0.3 m");
    let table = rows(&out.join("results.csv"));
    assert_eq!(table.len(), 1 + 2 * 19);
    let col = |name: &str| table[0].iter().position(|h| h == name).expect(name);
    for d in 0..2u64 {
        let row = &table[1 + d as usize * 19];
        assert_eq!(row[col("task")], "workspace");
        assert_eq!(row[col("feasible")], "true", "{}", row[col("reason")]);
        let robot = st.design(d).expect("design");
        let model =
            pgk_generated::Robot::new(robot.design.params(), pgk_generated::Convention::Rpy)
                .expect("robot");
        let mut peak = [0.0f64; 6];
        let mut n = 0;
        for x in [-0.05, 0.0, 0.05] {
            for z in [0.3, 0.4] {
                for roll in [-10.0f64, 0.0, 10.0] {
                    let pose = nalgebra::Vector6::new(x, 0.02, z, roll.to_radians(), 0.0, 0.0);
                    let tau = model
                        .actuator_forces(
                            &pose,
                            &nalgebra::Vector6::zeros(),
                            &nalgebra::Vector6::zeros(),
                            &nalgebra::Vector6::new(0.0, 0.0, -200.0, 0.0, 0.0, 0.0),
                        )
                        .expect("forces");
                    for i in 0..6 {
                        peak[i] = peak[i].max(tau[i].abs());
                    }
                    n += 1;
                }
            }
        }
        assert_eq!(n, 18);
        for leg in 1..=6 {
            let got: f64 = row[col(&format!("peak_force_N_{leg}"))]
                .parse()
                .expect("number");
            assert!(
                (got - peak[leg - 1]).abs() <= 1e-12 * peak[leg - 1],
                "leg {leg}: {got} vs {}",
                peak[leg - 1]
            );
            // Not a time: empty. At rest: no speed.
            assert_eq!(row[col(&format!("peak_force_time_s_{leg}"))], "");
            assert_eq!(row[col(&format!("peak_speed_m_s_{leg}"))], "0");
        }
    }
    // A heavier platform needs more force at rest.
    let peak = |d: usize| -> f64 {
        (1..=6)
            .map(|l| {
                table[1 + d * 19][col(&format!("peak_force_N_{l}"))]
                    .parse::<f64>()
                    .expect("n")
            })
            .fold(0.0, f64::max)
    };
    assert!(peak(1) > peak(0));
}

/// Every file of `dir` (a study's output has no subdirectory) with its bytes, by name.
fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .expect("dir")
        .flatten()
        .map(|e| {
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).expect("file"),
            )
        })
        .collect();
    v.sort();
    v
}

/// `got` has the files of `expected`, each with the same bytes but `run.json` and
/// `manifest.json` (which record the command and the output directory).
fn assert_same_results(got: &[(String, Vec<u8>)], expected: &[(String, Vec<u8>)], what: &str) {
    let names = |f: &[(String, Vec<u8>)]| f.iter().map(|x| x.0.clone()).collect::<Vec<_>>();
    assert_eq!(names(got), names(expected), "{what}");
    for ((name, a), (_, b)) in got.iter().zip(expected) {
        if name != "run.json" && name != "manifest.json" {
            assert!(a == b, "{what}: {name} differs");
        }
    }
}

/// Killed at random moments, many times, `--resume` finishes the study with the same
/// bytes as an uninterrupted run; without `--resume` a partial run is refused, and
/// `--restart` discards it.
#[test]
fn an_interrupted_study_resumes_without_loss() {
    use std::time::Instant;
    let dir = tempfile::tempdir().expect("temp dir");
    let text = STUDY.replace(
        "values = [0.15, 0.75, 0.8]",
        "range = [0.7, 0.8]\nsteps = 40",
    );
    let study = setup(dir.path(), &text);
    let whole = dir.path().join("whole");
    let t0 = Instant::now();
    let o = pgk(&["study", &s(&study), "--out", &s(&whole)], Some("1"));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let length = t0.elapsed();
    let expected = files(&whole);
    let mut rng = pgk_testkit::Rng::new(7);
    let out = dir.path().join("out");
    let (mut refused, mut resumed_partial) = (0, 0);
    for round in 0..12 {
        let _ = std::fs::remove_dir_all(&out);
        // Kill the first run, and then each resume, until one finishes.
        let mut args = vec!["study".to_owned(), s(&study), "--out".to_owned(), s(&out)];
        for attempt in 0.. {
            let mut child = Command::new(env!("CARGO_BIN_EXE_pgk"))
                .args(&args)
                .env("RAYON_NUM_THREADS", "1")
                .stdout(std::process::Stdio::null())
                .stderr(std::process::Stdio::null())
                .spawn()
                .expect("spawn");
            // Up to three kills at random moments over 0–1.2 run lengths, then the last
            // resume runs to its end.
            let killed = attempt < 3 && {
                std::thread::sleep(length.mul_f64(rng.range(0.0, 1.2)));
                child.try_wait().expect("wait").is_none()
            };
            if killed {
                child.kill().expect("kill");
            }
            let status = child.wait().expect("wait");
            if !killed && status.success() {
                break;
            }
            if attempt == 0 && killed {
                // Without --resume: refused, and nothing lost.
                let o = pgk(&["study", &s(&study), "--out", &s(&out)], None);
                let err = String::from_utf8_lossy(&o.stderr);
                if !o.status.success() {
                    assert!(err.contains("--resume"), "{err}");
                    refused += 1;
                } else {
                    // It finished in between: nothing to resume.
                    break;
                }
                let partial = dir.path().join(".out.pgk-resumable").join("results.csv");
                if std::fs::metadata(&partial).is_ok_and(|m| m.len() > 2000) {
                    resumed_partial += 1;
                }
            }
            args = vec![
                "study".to_owned(),
                s(&study),
                "--out".to_owned(),
                s(&out),
                "--resume".to_owned(),
            ];
            assert!(
                attempt < 3,
                "round {round}: the uninterrupted resume failed"
            );
        }
        assert_same_results(&files(&out), &expected, &format!("round {round}"));
    }
    assert!(
        refused > 0 && resumed_partial > 0,
        "refused {refused}, partial {resumed_partial}: the kills never landed mid-run"
    );
    // --restart discards a partial run.
    let mut child = Command::new(env!("CARGO_BIN_EXE_pgk"))
        .args(["study", &s(&study), "--out", &s(&out), "--restart"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("spawn");
    std::thread::sleep(length.mul_f64(0.5));
    let _ = child.kill();
    let _ = child.wait();
    let o = pgk(&["study", &s(&study), "--out", &s(&out), "--restart"], None);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        files(&out)
            .iter()
            .zip(&expected)
            .all(|(a, b)| a.0 != "results.csv" || a.1 == b.1)
    );
}

/// A study stopped before each of its writes in turn (`PGK_INJECT_WRITE_FAILURE=N`
/// fails the N-th as a full disk would, leaving the files as a kill there would):
/// `--resume` finishes every one of them with the bytes of an uninterrupted run. Among
/// the stops are those after the last row and before the commit, where every design is
/// done and only the files after the rows and the manifest are left.
#[test]
fn a_study_stopped_before_any_write_resumes_with_the_same_bytes() {
    let dir = tempfile::tempdir().expect("temp dir");
    let study = setup(dir.path(), STUDY);
    let whole = dir.path().join("whole");
    let o = pgk(&["study", &s(&study), "--out", &s(&whole)], None);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let expected = files(&whole);
    let out = dir.path().join("out");
    let staging = dir.path().join(".out.pgk-resumable");
    let mut stops = 0;
    for n in 1.. {
        assert!(n < 1000, "the study never finished");
        let _ = std::fs::remove_dir_all(&out);
        let o = Command::new(env!("CARGO_BIN_EXE_pgk"))
            .args(["study", &s(&study), "--out", &s(&out)])
            .env("PGK_INJECT_WRITE_FAILURE", n.to_string())
            .output()
            .expect("runs");
        if o.status.success() {
            break;
        }
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains("injected"), "write {n}: {err}");
        assert!(!out.exists(), "write {n}: a partial output in place");
        stops += 1;
        let o = pgk(&["study", &s(&study), "--out", &s(&out), "--resume"], None);
        assert!(
            o.status.success(),
            "stopped before write {n}, --resume failed: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(!staging.exists(), "write {n}: the staging directory stays");
        assert_same_results(
            &files(&out),
            &expected,
            &format!("stopped before write {n}"),
        );
        pgk::outdir::verify(&out).expect("a complete result");
    }
    // The record, the header, ranking.csv, summary.json, the pictures, the manifest.
    assert!(stops >= 6, "only {stops} writes");
}

/// `pgk compare`: two robots through a study's tasks; each value of differences.csv is
/// the robot's own simulation, and the differences are to the first robot.
#[test]
fn compare_two_robots() {
    let dir = tempfile::tempdir().expect("temp dir");
    let study = setup(dir.path(), STUDY);
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let (a, b) = (
        root.join("robots/default.toml"),
        root.join("robots/ballscrew.toml"),
    );
    let out = dir.path().join("cmp");
    let o = pgk(
        &[
            "compare",
            &s(&a),
            &s(&b),
            "--study",
            &s(&study),
            "--out",
            &s(&out),
        ],
        None,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("ballscrew") && stdout.contains("peak_force_N"),
        "{stdout}"
    );
    // Peak speed and power too, every task's name in full, and on what "better" rests.
    for want in ["peak_speed_m_s", "peak_power_W", pgk::compare::BETTER_NOTE] {
        assert!(stdout.contains(want), "{want}: {stdout}");
    }
    let st = Study::load(&study).expect("study");
    for (k, t) in st.tasks.iter().enumerate() {
        assert!(
            stdout.contains(&format!("task {}: {}\n", k + 1, t.name)),
            "{stdout}"
        );
    }
    // The index from N of the task_N files to the task.
    let index = rows(&out.join("tasks.csv"));
    assert_eq!(index[0], ["n", "task", "forces", "afi"]);
    assert_eq!(index.len(), st.tasks.len() + 1);
    for (k, t) in st.tasks.iter().enumerate() {
        assert_eq!(index[k + 1][0], (k + 1).to_string());
        assert_eq!(index[k + 1][1], t.name);
        if !index[k + 1][2].is_empty() {
            assert!(out.join(&index[k + 1][2]).is_file());
        }
    }
    let table = rows(&out.join("differences.csv"));
    assert_eq!(
        table[0][..5],
        ["task", "leg", "metric", "default", "ballscrew"]
    );
    let robots = [
        pgk_sim::robot_file::load(&a).expect("a"),
        pgk_sim::robot_file::load(&b).expect("b"),
    ];
    let sizing: Vec<Vec<pgk_sim::sizing::RunSizing>> = st
        .tasks
        .iter()
        .map(|t| robots.iter().map(|r| t.sizing(r).expect("runs")).collect())
        .collect();
    let mut checked = 0;
    for r in &table[1..] {
        if r[2] != "peak_force_N" && r[2] != "min_afi_percent" {
            continue;
        }
        let t = st.tasks.iter().position(|t| t.name == r[0]).expect("task");
        let leg: usize = r[1].parse().expect("leg");
        let m = pgk_sim::metric::Metric::from_key(&r[2]).expect("metric");
        let va = m.of_actuator(&sizing[t][0].actuators[leg - 1]);
        let vb = m.of_actuator(&sizing[t][1].actuators[leg - 1]);
        assert_eq!(r[3].parse::<f64>().expect("a"), va);
        assert_eq!(r[4].parse::<f64>().expect("b"), vb);
        assert_eq!(r[5].parse::<f64>().expect("d"), vb - va);
        checked += 1;
    }
    assert_eq!(checked, 2 * 2 * 6, "two tasks, two metrics, six legs");
    for f in ["task_1_forces.png", "task_2_afi.png", "summary.json"] {
        assert!(out.join(f).is_file(), "{f}");
    }
    pgk::outdir::verify(&out).expect("a complete result");
    // One robot is not a comparison.
    let o = pgk(
        &["compare", &s(&a), "--out", &s(&dir.path().join("x"))],
        None,
    );
    assert!(!o.status.success());
}

/// A study in which no design is feasible still completes: every row with its reason, an
/// empty ranking, no pictures, and one warning line.
#[test]
fn a_study_without_a_feasible_design() {
    let dir = tempfile::tempdir().expect("temp dir");
    let study = setup(
        dir.path(),
        &STUDY.replace("values = [0.15, 0.75, 0.8]", "values = [0.15, 0.2]"),
    );
    let out = dir.path().join("out");
    let o = pgk(&["study", &s(&study), "--out", &s(&out)], None);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("no design is feasible"), "{err}");
    assert!(String::from_utf8_lossy(&o.stdout).contains("0 feasible"));
    let table = rows(&out.join("results.csv"));
    assert_eq!(table.len(), 1 + 6 * 2);
    assert!(
        table[1..]
            .iter()
            .all(|r| r[table[0].iter().position(|h| h == "feasible").expect("col")] == "false")
    );
    assert_eq!(rows(&out.join("ranking.csv")).len(), 1, "the header only");
    let pictures = std::fs::read_dir(&out)
        .expect("dir")
        .flatten()
        .filter(|e| e.path().extension().is_some_and(|x| x == "png"))
        .count();
    assert_eq!(pictures, 0);
    pgk::outdir::verify(&out).expect("a complete result");
}

/// The JSON `text` with every number as a string of its digits, so that it is read by
/// Rust's correctly rounded `str::parse` rather than serde_json's faster reader (which
/// may be one ulp off).
fn numbers_as_text(text: &str) -> serde_json::Value {
    let mut out = String::with_capacity(text.len() * 2);
    let (mut in_string, mut escaped, mut in_number) = (false, false, false);
    for c in text.chars() {
        if in_number && !matches!(c, '0'..='9' | '-' | '+' | '.' | 'e' | 'E') {
            out.push('"');
            in_number = false;
        }
        if in_string {
            in_string = escaped || c != '"';
            escaped = !escaped && c == '\\';
        } else if c == '"' {
            in_string = true;
        } else if !in_number && matches!(c, '0'..='9' | '-') {
            out.push('"');
            in_number = true;
        }
        out.push(c);
    }
    serde_json::from_str(&out).expect("json")
}

/// The cells of design `d`'s row for `task` in `table` (results.csv split by `rows`),
/// by column name.
fn row_of<'a>(table: &'a [Vec<String>], d: u64, task: &str) -> Vec<(&'a str, &'a str)> {
    let row = table[1..]
        .iter()
        .find(|r| r[0] == d.to_string() && r.contains(&task.to_owned()))
        .unwrap_or_else(|| panic!("design {d}, task {task}"));
    table[0]
        .iter()
        .map(String::as_str)
        .zip(row.iter().map(String::as_str))
        .collect()
}

/// `pgk study export DIR --design N` writes the design as a robot file that
/// `pgk simulate` runs to the study's row, every metric to the bit; the study's own
/// best_K.toml are those files, named in summary.json and listed in the manifest.
#[test]
fn an_exported_design_simulates_to_its_results_row_bit_for_bit() {
    let dir = tempfile::tempdir().expect("temp dir");
    let study = setup(dir.path(), STUDY);
    let out = dir.path().join("out");
    let o = pgk(&["study", &s(&study), "--out", &s(&out)], None);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let table = rows(&out.join("results.csv"));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("summary"))
            .expect("json");
    let best = summary["best"].as_array().expect("best");
    assert_eq!(
        best.len(),
        5,
        "[rank] best = 5 by default, six feasible designs"
    );
    let motions = [
        (
            "line",
            "path = \"rectilinear\"\nperiod = 2.0\nsamples = 41\n",
        ),
        (
            "arc, F_c = 100 N",
            "path = \"curvilinear\"\nperiod = 1.0\ncutting_force = 100.0\nsamples = 41\n",
        ),
    ];
    for (k, b) in best.iter().enumerate() {
        let d = b["design"].as_u64().expect("design");
        let name = format!("best_{}.toml", k + 1);
        assert_eq!(b["file"], name.as_str());
        assert_eq!(b["rank"], k + 1);
        let file = dir.path().join(format!("design{d}.toml"));
        let o = pgk(
            &[
                "study",
                "export",
                &s(&out),
                "--design",
                &d.to_string(),
                "--out",
                &s(&file),
            ],
            None,
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let text = std::fs::read_to_string(&file).expect("exported");
        assert_eq!(
            text,
            std::fs::read_to_string(out.join(&name)).expect("best"),
            "{name} is the exported design {d}"
        );
        let sha = pgk::study::sha256_hex(&std::fs::read(&study).expect("study"));
        assert!(
            text.starts_with(&format!(
                "# pgk study design {d} of study.toml\n# study file SHA-256 {sha}\n"
            )),
            "{text}"
        );
        for (task, motion) in motions {
            let m = dir.path().join("motion.toml");
            std::fs::write(&m, motion).expect("motion");
            let sim = dir.path().join(format!("sim{d}"));
            let o = pgk(
                &[
                    "simulate",
                    "--robot",
                    &s(&file),
                    "--motion",
                    &s(&m),
                    "--out",
                    &s(&sim),
                    "--force",
                ],
                None,
            );
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            let run = numbers_as_text(
                &std::fs::read_to_string(sim.join("summary.json")).expect("summary"),
            );
            let cells = row_of(&table, d, task);
            let cell = |name: &str| {
                cells
                    .iter()
                    .find(|c| c.0 == name)
                    .unwrap_or_else(|| panic!("{name}"))
                    .1
            };
            assert_eq!(cell("feasible"), "true");
            let same = |name: &str, v: &serde_json::Value| {
                let a: f64 = cell(name).parse().expect("a number");
                let b: f64 = v
                    .as_str()
                    .and_then(|t| t.parse().ok())
                    .unwrap_or_else(|| panic!("{name}: {v}"));
                assert_eq!(a.to_bits(), b.to_bits(), "design {d}, {task}, {name}");
            };
            let mut compared = 0;
            for m in pgk_sim::metric::Metric::ACTUATOR {
                for leg in 1..=6 {
                    same(
                        &format!("{}_{leg}", m.key()),
                        &run["actuators"][leg - 1][m.key()],
                    );
                    compared += 1;
                }
            }
            for key in [
                "all_actuator_min_afi_percent",
                "min_inverse_condition",
                "min_clearance_m",
            ] {
                same(key, &run[key]);
                compared += 1;
            }
            let joint = |k: &str| -> f64 {
                run[k]["value_deg"]
                    .as_str()
                    .and_then(|t| t.parse().ok())
                    .expect("angle")
            };
            let widest =
                joint("max_slider_joint_angle_deg").max(joint("max_platform_joint_angle_deg"));
            same(
                "max_joint_angle_deg",
                &serde_json::json!(format!("{widest:?}")),
            );
            assert_eq!(cell("saturated"), run["saturated"].to_string());
            assert_eq!(compared, 13 * 6 + 3);
        }
    }
    // The best files are the study's own: listed in its manifest with their hashes.
    pgk::outdir::verify(&out).expect("a complete result");
    let manifest = std::fs::read_to_string(out.join("manifest.json")).expect("manifest");
    for k in 1..=5 {
        assert!(
            manifest.contains(&format!("\"best_{k}.toml\"")),
            "{manifest}"
        );
    }
    assert!(std::fs::metadata(out.join("best_6.toml")).is_err());
}

/// What `pgk study export` cannot export is refused in one line naming the flag, the
/// directory or the file, and nothing is written: a design out of range or that the
/// robot file refuses, a directory that is not a complete study output (or a shard's),
/// a study file changed since, an existing --out without --force, --out inside DIR or
/// a link. An infeasible design is written, saying why.
#[test]
fn study_export_refuses_what_it_cannot_export() {
    let dir = tempfile::tempdir().expect("temp dir");
    let study = setup(dir.path(), STUDY);
    let out = dir.path().join("out");
    assert!(
        pgk(&["study", &s(&study), "--out", &s(&out)], None)
            .status
            .success()
    );
    let file = dir.path().join("design.toml");
    let export = |dir: &Path, design: &str, to: &Path, more: &[&str]| {
        let mut args = vec!["study", "export"];
        let (dir, to) = (s(dir), s(to));
        args.extend([dir.as_str(), "--design", design, "--out", to.as_str()]);
        args.extend(more);
        pgk(&args, None)
    };
    let refused = |o: Output, says: &[&str]| {
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        for w in says {
            assert!(err.contains(w), "{w} in {err}");
        }
    };
    refused(
        export(&out, "9", &file, &[]),
        &["--design 9", "9 designs, numbered 0 to 8"],
    );
    // Rods of 0.15 m do not reach the joints' home pose: no such robot.
    refused(
        export(&out, "0", &file, &[]),
        &["--design 0", "not a valid robot", "joints.home"],
    );
    assert!(std::fs::metadata(&file).is_err());
    // Not a study's output; a shard's.
    refused(
        export(dir.path(), "1", &file, &[]),
        &["not a complete study output"],
    );
    let shard = dir.path().join("shard");
    assert!(
        pgk(
            &["study", &s(&study), "--shard", "1/2", "--out", &s(&shard)],
            None
        )
        .status
        .success()
    );
    refused(export(&shard, "1", &file, &[]), &["shard 1/2", "merge"]);
    // A study output whose files were changed.
    let copy = dir.path().join("copy");
    std::fs::create_dir(&copy).expect("dir");
    for e in std::fs::read_dir(&out).expect("dir").flatten() {
        std::fs::copy(e.path(), copy.join(e.file_name())).expect("copy");
    }
    std::fs::write(copy.join("results.csv"), "design\n").expect("write");
    refused(
        export(&copy, "1", &file, &[]),
        &["not a complete study output"],
    );
    // Written; then an existing --out is refused without --force, replaced with it.
    let o = export(&out, "1", &file, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    refused(
        export(&out, "2", &file, &[]),
        &["--out", "exists; pass --force"],
    );
    let o = export(&out, "2", &file, &["--force"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        std::fs::read_to_string(&file)
            .expect("file")
            .starts_with("# pgk study design 2 ")
    );
    // Never inside DIR, never through a link (its target untouched), never over an input.
    refused(
        export(&out, "1", &out.join("x.toml"), &[]),
        &["inside the study's output"],
    );
    let target = dir.path().join("target.toml");
    std::fs::write(&target, "theirs").expect("write");
    let link = dir.path().join("link.toml");
    std::os::unix::fs::symlink(&target, &link).expect("link");
    refused(export(&out, "1", &link, &["--force"]), &["symbolic link"]);
    assert_eq!(std::fs::read_to_string(&target).expect("target"), "theirs");
    refused(
        export(&out, "1", &study, &["--force"]),
        &["an input of this command"],
    );
    // An infeasible design is written with why: mirrored 30° tilts put guides 1 and 6
    // through each other.
    let clash_dir = dir.path().join("clash");
    std::fs::create_dir(&clash_dir).expect("dir");
    let clash = setup(
        &clash_dir,
        &STUDY
            .replace(
                "values = [0, 20, [20, -20, 20, -20, 20, -20]]",
                "values = [0, [30, -30, 30, -30, 30, -30]]",
            )
            .replace("values = [0.15, 0.75, 0.8]", "values = [0.75]"),
    );
    let clash_out = clash_dir.join("out");
    assert!(
        pgk(&["study", &s(&clash), "--out", &s(&clash_out)], None)
            .status
            .success()
    );
    let table = rows(&clash_out.join("results.csv"));
    let cells = row_of(&table, 1, "line");
    let cell = |name: &str| cells.iter().find(|c| c.0 == name).expect("column").1;
    assert_eq!(cell("feasible"), "false");
    assert!(
        cell("reason").starts_with("interference: guides"),
        "{}",
        cell("reason")
    );
    let o = export(&clash_out, "1", &file, &["--force"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("infeasible in the study"));
    let text = std::fs::read_to_string(&file).expect("file");
    assert!(
        text.contains(&format!(
            "\n# infeasible in the study: task `line`: {}\n",
            cell("reason")
        )),
        "{text}"
    );
    assert!(text.contains("\ntilt_deg = [30.0, -30.0, 30.0, -30.0, 30.0, -30.0]   # °\n"));
    // The study file changed since: refused, naming it.
    std::fs::write(&study, format!("{STUDY}\n# edited\n")).expect("write");
    refused(
        export(&out, "1", &file, &["--force"]),
        &["study.toml", "has changed since the study"],
    );
}

/// A range axis is written as the numbers meant: the ends as given and round steps
/// exact (0.9, not 0.8999999999999999), a log range's round points round (10, 100).
#[test]
fn range_axes_are_written_as_short_decimals() {
    let dir = tempfile::tempdir().expect("temp dir");
    let study = setup(
        dir.path(),
        r#"
robot = "robot.toml"

[[axis]]
key = "payload.mass"
range = [0.1, 1.0]
steps = 10

[[axis]]
key = "actuator.max_force"
range = [1, 1000]
steps = 4
scale = "log"

[[task]]
name = "line"
path = "rectilinear"
period = 2.0
samples = 11
"#,
    );
    let out = dir.path().join("out");
    let o = pgk(&["study", &s(&study), "--out", &s(&out)], None);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let table = rows(&out.join("results.csv"));
    let column = |key: &str| {
        let c = table[0].iter().position(|h| h == key).expect(key);
        let mut v: Vec<String> = table[1..].iter().map(|r| r[c].clone()).collect();
        v.dedup();
        v.sort_by(|a, b| a.parse::<f64>().unwrap().total_cmp(&b.parse().unwrap()));
        v.dedup();
        v
    };
    assert_eq!(
        column("payload.mass"),
        [
            "0.1", "0.2", "0.3", "0.4", "0.5", "0.6", "0.7", "0.8", "0.9", "1"
        ]
    );
    assert_eq!(column("actuator.max_force"), ["1", "10", "100", "1000"]);
}
