//! What pgk writes can be trusted: an output directory is complete or absent, never a mix,
//! even when the run is interrupted (SIGINT, SIGKILL) or a write fails; no file pgk did
//! not write is replaced without `--force`, no input is written over, no symlink is
//! followed; inputs are read with a size limit; no file name reaches generated code as
//! code; no input makes pgk panic.

use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use pgk::outdir::{MANIFEST, verify};

fn pgk(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pgk"))
        .args(args)
        .output()
        .expect("the pgk binary runs")
}

/// `pgk args` with its `n`-th write failing as a full disk would
/// (`PGK_INJECT_WRITE_FAILURE`).
fn pgk_failing_write(n: usize, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pgk"))
        .args(args)
        .env("PGK_INJECT_WRITE_FAILURE", n.to_string())
        .output()
        .expect("the pgk binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// One line `error: …` containing every `wanted`, a non-zero status, no panic.
fn refused(o: &Output, wanted: &[&str]) {
    let err = stderr(o);
    assert!(!o.status.success(), "succeeded: {err}");
    assert_ne!(o.status.code(), Some(101), "a panic: {err}");
    assert_eq!(err.lines().count(), 1, "{err:?}");
    assert!(err.starts_with("error: "), "{err:?}");
    for w in wanted {
        assert!(err.contains(w), "{err:?} lacks {w:?}");
    }
}

fn s(p: &Path) -> String {
    p.display().to_string()
}

/// The heavier robot of the interrupted runs: another name and payload, so its result
/// differs from the default robot's in every file.
fn heavy(dir: &Path) -> std::path::PathBuf {
    let path = dir.join("heavy.toml");
    let text = pgk_sim::robot_file::DEFAULT_TOML
        .replacen("name = \"6-PGK default\"", "name = \"heavy\"", 1)
        .replacen("mass = 2.0 ", "mass = 6.0 ", 1);
    std::fs::write(&path, text).expect("write");
    path
}

/// Which complete result `out` holds (its robot's name), after checking its manifest.
fn complete_result(out: &Path) -> String {
    verify(out).unwrap_or_else(|e| panic!("{} is not a complete result: {e}", out.display()));
    let robot = std::fs::read_to_string(out.join("robot.toml")).expect("robot.toml");
    robot.lines().next().expect("a name line").to_owned()
}

#[test]
fn interrupted_runs_leave_the_previous_or_the_new_complete_result() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("paper");
    let heavy = heavy(dir.path());
    let o = pgk(&["paper", "--out", &s(&out)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let before = complete_result(&out);
    // How long a whole run takes here, to spread the interrupts over it.
    let t0 = Instant::now();
    let o = pgk(&[
        "paper",
        "--robot",
        &s(&heavy),
        "--out",
        &s(&dir.path().join("timed")),
    ]);
    assert!(o.status.success());
    let full = t0.elapsed();
    let (mut old, mut new) = (0, 0);
    let args: Vec<String> = ["paper", "--robot", &s(&heavy), "--out", &s(&out)]
        .map(String::from)
        .to_vec();
    for k in 0..16u32 {
        // Deterministic moments from 0 to 1.2 × the run's length.
        interrupt(&args, full.mul_f64(1.2 * f64::from(k) / 15.0), k % 2 == 0);
        let now = complete_result(&out);
        if now == before {
            old += 1;
        } else {
            new += 1;
        }
        // Back to the default result for the next round.
        if now != before {
            let o = pgk(&["paper", "--out", &s(&out)]);
            assert!(o.status.success());
        }
    }
    // On a loaded machine (the other tests run beside this one) a run can take longer
    // than the one timed: interrupt later and later until one finishes first. A run that
    // has not committed after 16 of its lengths is stuck, and fails the assertion.
    let mut factor = 2.4;
    while new == 0 && factor <= 16.0 {
        interrupt(&args, full.mul_f64(factor), true);
        if complete_result(&out) != before {
            new += 1;
        }
        factor *= 2.0;
    }
    assert!(
        old > 0 && new > 0,
        "interrupts hit before and after the commit: {old} old, {new} new"
    );
}

#[test]
fn a_failed_write_leaves_the_previous_result_and_no_partial_directory() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("sim");
    let o = pgk(&["simulate", "--samples", "11", "--out", &s(&out)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let before = std::fs::read(out.join("summary.json")).expect("summary");
    for n in 1..=4 {
        let o = pgk_failing_write(n, &["simulate", "--samples", "21", "--out", &s(&out)]);
        refused(&o, &["no space left on device"]);
        verify(&out).expect("the previous result is complete");
        assert_eq!(
            std::fs::read(out.join("summary.json")).expect("summary"),
            before
        );
        let leftovers: Vec<String> = std::fs::read_dir(dir.path())
            .expect("dir")
            .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
            .filter(|n| n.contains("pgk-partial"))
            .collect();
        assert!(leftovers.is_empty(), "{leftovers:?}");
    }
    // A failed first run leaves no directory at all.
    let fresh = dir.path().join("fresh");
    let o = pgk_failing_write(3, &["paper", "--out", &s(&fresh)]);
    refused(&o, &["injected"]);
    assert!(!fresh.exists());
}

/// A run killed between its two renames (the previous result moved aside to
/// `.NAME.pgk-old-PID`, its own not yet in place) leaves no target: the next run puts the
/// previous result back first, so even a next run that fails leaves it in place; a
/// leftover beside a target that exists is removed.
#[test]
fn a_result_moved_aside_by_a_killed_run_is_put_back() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("sim");
    let o = pgk(&["simulate", "--samples", "11", "--out", &s(&out)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let before = std::fs::read(out.join("summary.json")).expect("summary");
    // A process that has ended and been reaped: its id is not alive.
    let mut gone = Command::new("true").spawn().expect("spawn");
    let pid = gone.id();
    gone.wait().expect("wait");
    let old = dir.path().join(format!(".sim.pgk-old-{pid}"));
    std::fs::rename(&out, &old).expect("rename");
    let o = pgk_failing_write(1, &["simulate", "--samples", "21", "--out", &s(&out)]);
    refused(&o, &["injected"]);
    verify(&out).expect("the previous result is back");
    assert_eq!(
        std::fs::read(out.join("summary.json")).expect("summary"),
        before
    );
    assert!(!old.exists());
    // Beside a result in place, the leftover is superseded.
    std::fs::create_dir(&old).expect("mkdir");
    std::fs::write(old.join(MANIFEST), "{}").expect("write");
    let o = pgk(&["simulate", "--samples", "21", "--out", &s(&out)]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!old.exists());
    verify(&out).expect("the new result");
}

#[test]
fn user_files_and_inputs_are_never_overwritten() {
    let dir = tempfile::tempdir().expect("temp dir");
    let user = dir.path().join("user");
    std::fs::create_dir(&user).expect("mkdir");
    let robot = user.join("robot.toml");
    let text = format!(
        "# my robot, with my comments\n{}",
        pgk_sim::robot_file::DEFAULT_TOML
    );
    std::fs::write(&robot, &text).expect("write");
    // A directory of the user's: refused, and with --force still never over the input.
    let o = pgk(&["paper", "--robot", &s(&robot), "--out", &s(&user)]);
    refused(&o, &["holds files pgk did not write", "--force"]);
    let o = pgk(&[
        "paper",
        "--robot",
        &s(&robot),
        "--out",
        &s(&user),
        "--force",
    ]);
    refused(&o, &["is an input of this command"]);
    assert_eq!(std::fs::read_to_string(&robot).expect("read"), text);
    // generate onto its own robot file, onto a file of the user's, onto a directory.
    let o = pgk(&["generate", "--robot", &s(&robot), "--out", &s(&robot)]);
    refused(&o, &["is an input of this command"]);
    let notes = dir.path().join("notes.rs");
    std::fs::write(&notes, "fn mine() {}\n").expect("write");
    let o = pgk(&["generate", "--robot", &s(&robot), "--out", &s(&notes)]);
    refused(&o, &["was not written by pgk", "--force"]);
    assert_eq!(
        std::fs::read_to_string(&notes).expect("read"),
        "fn mine() {}\n"
    );
    let o = pgk(&["generate", "--robot", &s(&robot), "--out", &s(&user)]);
    refused(&o, &["is a directory"]);
    // A generated file is pgk's to replace.
    let generated = dir.path().join("gen.rs");
    for _ in 0..2 {
        let o = pgk(&["generate", "--robot", &s(&robot), "--out", &s(&generated)]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    // --out naming a file.
    let o = pgk(&["simulate", "--samples", "5", "--out", &s(&notes)]);
    refused(&o, &["is a file, not a directory"]);
    assert_eq!(
        std::fs::read_to_string(&notes).expect("read"),
        "fn mine() {}\n"
    );
    assert!(std::fs::read_to_string(&robot).expect("read") == text);
}

#[test]
fn symlinks_planted_in_the_output_are_not_followed() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("out");
    let o = pgk(&["simulate", "--samples", "5", "--out", &s(&out)]);
    assert!(o.status.success());
    // A link where pgk writes, pointing at a file of the user's.
    let victim = dir.path().join("victim.txt");
    std::fs::write(&victim, "precious").expect("write");
    std::fs::remove_file(out.join("summary.json")).expect("rm");
    std::os::unix::fs::symlink(&victim, out.join("summary.json")).expect("symlink");
    // The link is not pgk's: the directory is no longer wholly pgk's, so it is not
    // replaced (which would delete the link) without --force.
    let o = pgk(&["simulate", "--samples", "5", "--out", &s(&out)]);
    refused(&o, &["summary.json is a symbolic link", "--force"]);
    assert_eq!(std::fs::read_to_string(&victim).expect("read"), "precious");
    let o = pgk(&["simulate", "--samples", "5", "--out", &s(&out), "--force"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&victim).expect("read"), "precious");
    verify(&out).expect("complete");
    // The same with --force into a directory of the user's.
    let mine = dir.path().join("mine");
    std::fs::create_dir(&mine).expect("mkdir");
    std::fs::write(mine.join("readme.txt"), "mine").expect("write");
    std::os::unix::fs::symlink(&victim, mine.join("motion.csv")).expect("symlink");
    let o = pgk(&["simulate", "--samples", "5", "--out", &s(&mine), "--force"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&victim).expect("read"), "precious");
    assert_eq!(
        std::fs::read_to_string(mine.join("readme.txt")).expect("read"),
        "mine"
    );
    assert!(mine.join(MANIFEST).exists());
    // --out itself a symlink.
    let link = dir.path().join("link");
    std::os::unix::fs::symlink(dir.path(), &link).expect("symlink");
    let o = pgk(&["simulate", "--samples", "5", "--out", &s(&link)]);
    refused(&o, &["symbolic link"]);
}

#[test]
fn inputs_are_read_with_a_limit() {
    let t = Instant::now();
    let o = pgk(&["eval", "--robot", "/dev/zero", "--pose", "0,0,0.3,0,0,0"]);
    refused(&o, &["/dev/zero", "not a regular file (a device node)"]);
    let dir = tempfile::tempdir().expect("temp dir");
    let big = dir.path().join("big.toml");
    let name = "x".repeat(50_000_000);
    let text = pgk_sim::robot_file::DEFAULT_TOML.replacen("6-PGK default", &name, 1);
    std::fs::write(&big, text).expect("write");
    let o = pgk(&[
        "paper",
        "--robot",
        &s(&big),
        "--out",
        &s(&dir.path().join("o")),
    ]);
    refused(&o, &["larger than"]);
    let long = dir.path().join("long.toml");
    let text = pgk_sim::robot_file::DEFAULT_TOML.replacen("6-PGK default", &"y".repeat(5000), 1);
    std::fs::write(&long, text).expect("write");
    let o = pgk(&[
        "paper",
        "--robot",
        &s(&long),
        "--out",
        &s(&dir.path().join("o")),
    ]);
    refused(&o, &["key `name`", "longer than 200 characters"]);
    assert!(
        t.elapsed() < Duration::from_secs(30),
        "bounded inputs are refused quickly"
    );
}

#[test]
fn a_long_label_is_an_error_not_a_panic() {
    let dir = tempfile::tempdir().expect("temp dir");
    let label = "l".repeat(65_536);
    let o = pgk(&[
        "simulate",
        "--samples",
        "5",
        "--label",
        &label,
        "--out",
        &s(&dir.path().join("o")),
    ]);
    refused(&o, &["label", "longer than 200 characters"]);
    assert!(!dir.path().join("o").exists());
}

#[test]
fn file_names_do_not_reach_generated_code_as_code() {
    let dir = tempfile::tempdir().expect("temp dir");
    let sub = dir
        .path()
        .join("x\npub fn injected() {}\nconst _: u8 = 0; ");
    std::fs::create_dir(&sub).expect("mkdir");
    let robot = sub.join("r.toml");
    std::fs::write(&robot, pgk_sim::robot_file::DEFAULT_TOML).expect("write");
    let out = dir.path().join("gen.rs");
    let o = pgk(&["generate", "--robot", &s(&robot), "--out", &s(&out)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&out).expect("generated");
    assert!(
        !text
            .lines()
            .any(|l| l.trim_start().starts_with("pub fn injected")),
        "the path escaped its comment"
    );
    assert!(
        text.contains("x\\npub fn injected() {}\\nconst _: u8 = 0; "),
        "the path is kept, escaped"
    );
}

/// Runs `args` and interrupts it after `delay`, by SIGINT (`int`) or SIGKILL.
fn interrupt(args: &[String], delay: Duration, int: bool) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_pgk"))
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("spawn");
    std::thread::sleep(delay);
    if int {
        let _ = Command::new("kill")
            .args(["-INT", &child.id().to_string()])
            .status();
    } else {
        let _ = child.kill();
    }
    let _ = child.wait();
}

#[test]
fn interrupted_simulate_and_generate_leave_a_complete_result() {
    let dir = tempfile::tempdir().expect("temp dir");
    let heavy = heavy(dir.path());
    // simulate: a long run (20,001 samples) over a short one.
    let out = dir.path().join("sim");
    let o = pgk(&["simulate", "--samples", "11", "--out", &s(&out)]);
    assert!(o.status.success());
    let args: Vec<String> = [
        "simulate",
        "--samples",
        "20001",
        "--robot",
        &s(&heavy),
        "--out",
        &s(&out),
    ]
    .map(String::from)
    .to_vec();
    let t0 = Instant::now();
    let o = Command::new(env!("CARGO_BIN_EXE_pgk"))
        .args(&args)
        .output()
        .expect("runs");
    assert!(o.status.success());
    let full = t0.elapsed();
    for k in 0..8u32 {
        interrupt(&args, full.mul_f64(1.2 * f64::from(k) / 7.0), k % 2 == 0);
        complete_result(&out);
    }
    // generate: the file is the old one or the new one, byte for byte.
    let file = dir.path().join("robot.rs");
    let robot = dir.path().join("default.toml");
    std::fs::write(&robot, pgk_sim::robot_file::DEFAULT_TOML).expect("write");
    let generate = |r: &Path| {
        let o = pgk(&["generate", "--robot", &s(r), "--out", &s(&file)]);
        assert!(o.status.success(), "{}", stderr(&o));
        std::fs::read(&file).expect("generated")
    };
    let new = generate(&heavy);
    let old = generate(&robot);
    let args: Vec<String> = ["generate", "--robot", &s(&heavy), "--out", &s(&file)]
        .map(String::from)
        .to_vec();
    let t0 = Instant::now();
    let _ = Command::new(env!("CARGO_BIN_EXE_pgk")).args(&args).output();
    let full = t0.elapsed();
    for k in 0..8u32 {
        let _ = generate(&robot);
        interrupt(&args, full.mul_f64(1.2 * f64::from(k) / 7.0), k % 2 == 1);
        let now = std::fs::read(&file).expect("still there");
        assert!(now == old || now == new, "a mix after interrupt {k}");
    }
}

#[test]
fn an_interrupted_study_leaves_a_complete_result() {
    let dir = tempfile::tempdir().expect("temp dir");
    let study = concat!(env!("CARGO_MANIFEST_DIR"), "/studies/tilt_and_rods.toml");
    let out = dir.path().join("study");
    let o = pgk(&["study", study, "--out", &s(&out)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let before = std::fs::read(out.join("results.csv")).expect("results");
    let args: Vec<String> = ["study", study, "--out", &s(&out)]
        .map(String::from)
        .to_vec();
    let t0 = Instant::now();
    let _ = Command::new(env!("CARGO_BIN_EXE_pgk")).args(&args).output();
    let full = t0.elapsed();
    for k in 0..6u32 {
        interrupt(&args, full.mul_f64(1.2 * f64::from(k) / 5.0), k % 2 == 0);
        verify(&out).expect("a complete result");
        assert_eq!(
            std::fs::read(out.join("results.csv")).expect("results"),
            before
        );
    }
}
