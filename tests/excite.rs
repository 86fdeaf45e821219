//! `pgk excite` end to end (docs/identification.md, "Excitation"): its trajectory.csv
//! runs through `pgk simulate --trajectory`, the simulated forces added as tau1..tau6
//! make a measurement file for `pgk identify --data`, and identification on these
//! noise-free data recovers the default robot's base parameters, with the cond(W) that
//! excite reported. Also the command's refusals, each one line naming its flag.

#![allow(clippy::unwrap_used, missing_docs)]

use std::path::Path;
use std::process::Command;

use pgk_generated::standard::from_params;
use pgk_generated::{Convention, Params, Robot};
use pgk_sim::identify::base_parameters;

fn pgk(args: &[&str], extra: &[&Path]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_pgk"))
        .args(args)
        .args(extra)
        .output()
        .unwrap()
}

fn ok(out: &std::process::Output) -> String {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout.clone()).unwrap()
}

/// The rows of a CSV file as named cells.
fn table(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_owned)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(str::to_owned).collect())
        .collect();
    (header, rows)
}

#[test]
fn excite_then_simulate_then_identify_recovers_the_base_parameters() {
    let dir = tempfile::tempdir().unwrap();
    let ex = dir.path().join("excite");
    let out = pgk(
        &[
            "excite",
            "--robot",
            "robots/default.toml",
            "--harmonics",
            "4",
            "--samples",
            "60",
            "--iterations",
            "6",
            "--restarts",
            "1",
            "--out",
        ],
        &[&ex],
    );
    let text = ok(&out);
    println!("{text}");
    assert!(text.starts_with("excite: cond(W) "), "{text}");
    assert!(text.contains("trajectory.csv"), "{text}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(ex.join("excitation.json")).unwrap())
            .unwrap();
    let cond = &summary["condition_number"];
    let (before, after) = (
        cond["initial"].as_f64().unwrap(),
        cond["optimised"].as_f64().unwrap(),
    );
    assert!(after < before, "{cond}");
    for f in ["trajectory.csv", "pose.svg", "pose.png", "run.json"] {
        assert!(ex.join(f).is_file(), "{f}");
    }

    // The trajectory as `pgk simulate --trajectory` reads it.
    let sim = dir.path().join("sim");
    ok(&pgk(
        &["simulate", "--robot", "robots/default.toml", "--trajectory"],
        &[&ex.join("trajectory.csv"), Path::new("--out"), &sim],
    ));
    let (th, trajectory) = table(&ex.join("trajectory.csv"));
    let (sh, simulated) = table(&sim.join("motion.csv"));
    assert_eq!(trajectory.len(), 61);
    assert_eq!(simulated.len(), trajectory.len());
    let col = |name: &str| sh.iter().position(|h| h == name).unwrap();
    let (t_col, tau_cols): (usize, Vec<usize>) = (
        col("t_s"),
        (1..=6).map(|i| col(&format!("tau{i}_N"))).collect(),
    );

    // τ added: a measurement file.
    let mut data = th.join(",");
    data.push_str(",tau1,tau2,tau3,tau4,tau5,tau6\n");
    for (row, s) in trajectory.iter().zip(&simulated) {
        assert_eq!(
            row[0].parse::<f64>().unwrap(),
            s[t_col].parse::<f64>().unwrap()
        );
        data.push_str(&row.join(","));
        for &c in &tau_cols {
            data.push(',');
            data.push_str(&s[c]);
        }
        data.push('\n');
    }
    let data_path = dir.path().join("data.csv");
    std::fs::write(&data_path, data).unwrap();
    let id = dir.path().join("id");
    ok(&pgk(
        &["identify", "--robot", "robots/default.toml", "--data"],
        &[&data_path, Path::new("--out"), &id],
    ));
    let identified: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(id.join("summary.json")).unwrap()).unwrap();
    // The same samples, the same W: identify's cond(W) is excite's.
    let c = identified["condition_number"].as_f64().unwrap();
    assert!((c - after).abs() <= 1e-9 * after, "{c} against {after}");

    // Noise-free forces of the default robot: its base parameters come back.
    let p = Params::default();
    let robot = Robot::new(p, Convention::Rpy).unwrap();
    let base = base_parameters(&robot, &[0.0, 0.0, 0.5, 0.0, 0.0, 0.0]).unwrap();
    let truth = base.values(&from_params(&p));
    let estimates = identified["base_parameters"].as_array().unwrap();
    assert_eq!(estimates.len(), truth.len());
    let mut worst = 0.0_f64;
    for (b, (e, t)) in estimates.iter().zip(&truth).enumerate() {
        assert_eq!(e["expression"].as_str().unwrap(), base.expression(b));
        let v = e["value"].as_f64().unwrap();
        let err = (v - t).abs() / (1.0 + t.abs());
        worst = worst.max(err);
        assert!(err < 1e-7, "{}: {v} against {t}", base.expression(b));
    }
    println!("largest error of a base parameter, relative to 1 + |value|: {worst:.2e}");
}

#[test]
fn bad_options_give_one_line_naming_the_flag() {
    let dir = tempfile::tempdir().unwrap();
    for (flag, value, start) in [
        ("--harmonics", "0", "error: --harmonics 0: must be 2 to 50"),
        (
            "--frequency",
            "-1",
            "error: --frequency -1: must be a finite",
        ),
        (
            "--center",
            "2,0,0.5,0,0,0",
            "error: --center 2,0,0.5,0,0,0: leg 1 cannot reach the pose",
        ),
        (
            "--frequency",
            "200",
            "error: --frequency 200 Hz with --harmonics 5: no motion",
        ),
    ] {
        let out_dir = dir.path().join("out");
        let out = pgk(
            &[
                "excite",
                "--robot",
                "robots/default.toml",
                flag,
                value,
                "--out",
            ],
            &[&out_dir],
        );
        let err = String::from_utf8(out.stderr).unwrap();
        assert!(!out.status.success(), "{flag} {value}");
        assert!(err.starts_with(start), "{flag} {value}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(
            !out_dir.exists(),
            "{flag} {value} wrote {}",
            out_dir.display()
        );
    }
}
