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

#[test]
fn a_study_runs_every_design_and_task_and_ranks_them() {
    let dir = tempfile::tempdir().expect("temp dir");
    let study = setup(dir.path(), STUDY);
    let out = dir.path().join("out");
    let o = pgk(&["study", &s(&study), "--out", &s(&out)], None);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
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
    let job = pgk_sim::paper::job(&robot, "line", &st.tasks[0].motion).expect("job");
    let run = pgk_sim::simulate::simulate_with(&job.robot, &job.capacities, &job.motion, "line")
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
    assert_eq!(summary["best"]["design"], best);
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
            &["axis[2].key", "not a key of the robot file"],
        ),
        (
            "values = [0.15, 0.75, 0.8]",
            "values = []",
            &["axis[2]", "no values"],
        ),
        (
            "values = [0.15, 0.75, 0.8]",
            "range = [0.5, 0.8]\nsteps = 100000",
            &["max_designs", "300000 designs"],
        ),
        ("period = 2.0", "period = -2.0", &["task `line`", "period"]),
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
    let merged = dir.path().join("merged");
    let mut args = vec!["study".to_owned(), "merge".to_owned(), s(&study)];
    args.extend([shards[2].clone(), shards[0].clone(), shards[1].clone()]);
    args.extend(["--out".to_owned(), s(&merged)]);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = pgk(&args, None);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in ["results.csv", "ranking.csv", "summary.json"] {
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
