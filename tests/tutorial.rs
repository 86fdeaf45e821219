//! docs/tutorial.md, run: every shell line of its `sh` blocks (a `cp` from the repository
//! or a `target/release/pgk` command) and every `toml` block that names its file in its
//! first line (`# my_study.toml`) is executed in order in a temporary directory, and every
//! number the page marks, `VALUE<!-- key -->`, must equal the run's value formatted as the
//! page writes it. The page and the runs must agree both ways: an unmarked key the test
//! computes, a marked key it does not know, or a number that drifts on either side fails.

#![allow(clippy::unwrap_used)]

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

const PAGE: &str = include_str!("../docs/tutorial.md");

/// One step of the page, in order.
enum Step {
    /// `cp SRC DST`: SRC relative to the repository, DST to the working directory.
    Copy(String, String),
    /// `target/release/pgk ARGS…` (no quoting: the page's commands need none).
    Pgk(Vec<String>),
    /// A `toml` block whose first line is `# NAME`: written to NAME.
    Write(String, String),
}

/// The page's steps: its `sh` lines and its named `toml` blocks, in order.
fn steps(page: &str) -> Vec<Step> {
    let mut out = Vec::new();
    let mut lines = page.lines();
    while let Some(line) = lines.next() {
        let lang = match line.strip_prefix("```") {
            Some(l) if !l.is_empty() => l.trim().to_owned(),
            _ => continue,
        };
        let block: Vec<&str> = lines.by_ref().take_while(|l| *l != "```").collect();
        match lang.as_str() {
            "sh" => {
                for l in block.iter().map(|l| l.trim()).filter(|l| !l.is_empty()) {
                    let words: Vec<String> = l.split_whitespace().map(str::to_owned).collect();
                    match words[0].as_str() {
                        "cp" => {
                            assert_eq!(words.len(), 3, "`{l}`: cp SRC DST");
                            out.push(Step::Copy(words[1].clone(), words[2].clone()));
                        }
                        "target/release/pgk" => out.push(Step::Pgk(words[1..].to_vec())),
                        other => panic!("docs/tutorial.md: `{other}` in an sh block"),
                    }
                }
            }
            "toml" => {
                let name = block[0]
                    .strip_prefix("# ")
                    .expect("a toml block names its file in its first line");
                out.push(Step::Write(name.to_owned(), block.join("\n") + "\n"));
            }
            other => panic!("docs/tutorial.md: a `{other}` block"),
        }
    }
    out
}

/// The page's marked numbers: `VALUE<!-- key -->`, VALUE the word before the comment
/// with its unit after a space (`347.1 N<!-- … -->`) or without (`15°`, `13.2 %`).
fn marked(page: &str) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    let flat = page.replace('\n', " ");
    for (i, _) in flat.match_indices("<!-- ") {
        let key_end = flat[i..].find(" -->").unwrap() + i;
        let key = flat[i + 5..key_end].to_owned();
        let before: Vec<&str> = flat[..i].split_whitespace().rev().take(2).collect();
        // `347.1 N` → "347.1"; `15°` → "15"; `13.2 %` → "13.2"; `1` → "1".
        let last = before[0].trim_end_matches(['°', '%']);
        let value = if last.parse::<f64>().is_ok() {
            last
        } else {
            before[1]
        };
        let value = value.trim_start_matches(['(', '*']).to_owned();
        assert!(
            out.insert(key.clone(), value).is_none(),
            "{key} marked twice"
        );
    }
    out
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn the_tutorial_runs_and_quotes_its_runs() {
    let root = env!("CARGO_MANIFEST_DIR");
    let dir = tempfile::tempdir().unwrap();
    let work = dir.path();
    let steps = steps(PAGE);
    assert!(steps.len() >= 5, "the page's steps");
    for step in &steps {
        match step {
            Step::Copy(src, dst) => {
                std::fs::copy(Path::new(root).join(src), work.join(dst)).unwrap();
            }
            Step::Write(name, text) => std::fs::write(work.join(name), text).unwrap(),
            Step::Pgk(args) => {
                let o = Command::new(env!("CARGO_BIN_EXE_pgk"))
                    .args(args)
                    .current_dir(work)
                    .output()
                    .unwrap();
                assert!(
                    o.status.success(),
                    "pgk {}: {}",
                    args.join(" "),
                    String::from_utf8_lossy(&o.stderr)
                );
            }
        }
    }

    let first = json(&work.join("out/first/summary.json"));
    let study = json(&work.join("out/study/summary.json"));
    let chosen = json(&work.join("out/chosen/summary.json"));
    let f = |v: &serde_json::Value| v.as_f64().unwrap();
    let peak_leg = |s: &serde_json::Value| {
        let legs = s["actuators"].as_array().unwrap();
        let top = legs
            .iter()
            .fold(f64::NEG_INFINITY, |m, a| m.max(f(&a["peak_force_N"])));
        legs.iter()
            .find(|a| f(&a["peak_force_N"]) == top)
            .map(|a| a["leg"].to_string())
            .unwrap()
    };
    let best = &study["best"][0];
    let mut runs = BTreeMap::new();
    let mut put = |k: &str, v: String| {
        runs.insert(k.to_owned(), v);
    };
    put("first.leg", peak_leg(&first));
    put("first.peak", format!("{:.1}", f(&first["max_abs_force"])));
    put(
        "first.min_afi",
        format!("{:.1}", f(&first["all_actuator_min_afi_percent"])),
    );
    put(
        "first.clearance",
        format!("{:.4}", f(&first["min_clearance_m"])),
    );
    put("study.designs", study["designs"].to_string());
    put("study.feasible", study["feasible_designs"].to_string());
    put("best.design", best["design"].to_string());
    put(
        "best.tilt",
        format!("{}", f(&best["axes"]["guide.tilt_deg"])),
    );
    put("best.rod", format!("{}", f(&best["axes"]["rod.length"])));
    put(
        "best.peak",
        format!("{:.1}", f(&best["objective_peak_force_N"])),
    );
    put("chosen.peak", format!("{:.1}", f(&chosen["max_abs_force"])));
    put(
        "chosen.min_afi",
        format!("{:.1}", f(&chosen["all_actuator_min_afi_percent"])),
    );
    put(
        "chosen.clearance",
        format!("{:.4}", f(&chosen["min_clearance_m"])),
    );
    assert_eq!(marked(PAGE), runs, "docs/tutorial.md against its runs");

    // What the page says in words: the exported design runs to the study's number to the
    // bit, it is the whole Pareto front, and neither run saturates.
    assert_eq!(
        f(&chosen["max_abs_force"]).to_bits(),
        f(&best["objective_peak_force_N"]).to_bits()
    );
    assert_eq!(study["pareto_front"].as_array().unwrap().len(), 1);
    assert_eq!(study["pareto_front"][0]["design"], best["design"]);
    assert_eq!(first["saturated"], false);
    assert_eq!(chosen["saturated"], false);
}
