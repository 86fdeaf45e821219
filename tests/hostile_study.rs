//! `pgk study` and the robot, motion and study files of every command against hostile
//! input: each is refused up front, exit status 1, exactly one line on stderr beginning
//! `error:` that names the file and the key (and the line where it is written), and no
//! output directory. Duplicate and malformed axes, names that would break the files they
//! go into, counts that would exhaust memory, axes over keys that are not one number or
//! one per leg, inputs that are not regular files (a FIFO must not hang the command), and
//! keys that do nothing or messages that named the wrong key.

#![allow(clippy::unwrap_used, missing_docs)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// Longest a refusal may take: it comes before any work, so a run that reaches this has
/// hung (a FIFO waited on) or started working.
const LIMIT: Duration = Duration::from_secs(5);

/// `pgk ARGS`, killed after [`LIMIT`] if it has not finished.
fn pgk(args: &[&str]) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_pgk"))
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the pgk binary runs");
    let start = Instant::now();
    while child.try_wait().expect("wait").is_none() {
        if start.elapsed() > LIMIT {
            let _ = child.kill();
            let o = child.wait_with_output().expect("output");
            panic!(
                "pgk {args:?} still running after {LIMIT:?}; stderr {:?}",
                String::from_utf8_lossy(&o.stderr)
            );
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    child.wait_with_output().expect("output")
}

fn s(p: &Path) -> String {
    p.display().to_string()
}

/// Exit status 1, exactly one line on stderr beginning `error:`, no panic, every `wanted`
/// in it.
#[track_caller]
fn refused(o: &Output, wanted: &[&str]) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "stderr {err:?}");
    assert_eq!(err.lines().count(), 1, "not one line: {err:?}");
    assert!(err.starts_with("error: "), "{err:?}");
    assert!(
        !err.contains("panicked") && !err.contains("internal error"),
        "{err:?}"
    );
    for w in wanted {
        assert!(err.contains(w), "{err:?} lacks {w:?}");
    }
}

/// A directory with the default robot as `robot.toml`.
fn setup() -> tempfile::TempDir {
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(
        dir.path().join("robot.toml"),
        pgk_sim::robot_file::DEFAULT_TOML,
    )
    .expect("write");
    dir
}

/// `pgk study DIR/NAME --out DIR/never` with `study` as the file: refused naming the file
/// and `wanted`, and nothing written (neither the output nor its staging directory).
#[track_caller]
fn study_refused(dir: &Path, name: &str, study: &str, wanted: &[&str]) {
    let path = dir.join(name);
    std::fs::write(&path, study).expect("write");
    let out = dir.join("never");
    let o = pgk(&["study", &s(&path), "--out", &s(&out)]);
    let mut all = vec![name];
    all.extend_from_slice(wanted);
    refused(&o, &all);
    assert!(!out.exists(), "{study}: an output directory");
    let left: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("list")
        .map(|e| e.expect("entry").path())
        .filter(|p| {
            p.file_name()
                .is_some_and(|n| n.to_string_lossy().contains("never"))
        })
        .collect();
    assert!(left.is_empty(), "{study}: left {left:?}");
}

const HEAD: &str = "robot = \"robot.toml\"\n[[task]]\nname = \"line\"\nsamples = 11\n";

fn axis(body: &str) -> String {
    format!("{HEAD}[[axis]]\n{body}\n")
}

#[test]
fn duplicate_and_malformed_axes_are_refused() {
    let dir = setup();
    let cases: Vec<(String, Vec<&str>)> = vec![
        (
            format!(
                "{HEAD}[[axis]]\nkey = \"rod.length\"\nvalues = [0.7]\n\
                 [[axis]]\nkey = \"rod.length\"\nvalues = [0.8]\n"
            ),
            vec!["line 9: key `axis[2].key`", "also the key of axis[1]"],
        ),
        (
            axis("key = \"rod.length\"\nrange = [0.7, 0.8, 0.9]\nsteps = 3"),
            vec!["line 7: key `axis[1].range`", "two numbers"],
        ),
        (
            axis("key = \"rod.length\"\nrange = [0.75, 0.75]\nsteps = 4"),
            vec!["key `axis[1].range`", "ends are equal"],
        ),
        (
            axis("key = \"rod.length\"\nvalues = [0.7, 0.8]\nscale = \"log\""),
            vec!["line 8: key `axis[1].scale`", "applies to a `range`"],
        ),
        (
            axis("key = \"rod.length\"\nvalues = [0.7, 0.8]\nsteps = 2"),
            vec!["key `axis[1].steps`", "applies to a `range`"],
        ),
        (
            axis("key = \"platform.mass\"\nvalues = [[8, 8, 8, 8, 8, 9]]"),
            vec!["key `axis[1].values`", "one number, not one per leg"],
        ),
        (
            axis("key = \"payload.point\"\nvalues = [[0, 0, 0.1], [0, 0, 0.2]]"),
            vec!["line 6: key `axis[1].key`", "`payload.point` is a 3-vector"],
        ),
        (
            axis("key = \"guide.stroke\"\nvalues = [0.2]"),
            vec!["key `axis[1].key`", "a pair [q_min, q_max] per leg"],
        ),
        (
            format!(
                "{HEAD}[[task]]\nname = \"box\"\n[task.poses]\nz = {{ values = [0.3, 0.4] }}\n"
            ),
            vec![
                "line 8: key `task[2].poses.z`",
                "{ range = [lo, hi], steps = n }",
            ],
        ),
        (
            format!(
                "{HEAD}[[task]]\nname = \"box\"\n[task.poses]\nz = 0.3\nwrench = [0, 0, -1, 0, 0, 0, 0]\n"
            ),
            vec!["key `task[2].poses.wrench`", "expected 6 numbers"],
        ),
    ];
    for (study, wanted) in cases {
        study_refused(dir.path(), "axes.toml", &study, &wanted);
    }
}

#[test]
fn names_that_would_break_the_outputs_are_refused() {
    let dir = setup();
    for (name, wanted) in [
        ("two\\nlines", "control character (U+000A)"),
        ("back\\rto the start", "control character (U+000D)"),
        ("\\u001b[31mred", "control character (U+001B)"),
        ("nul\\u0000", "control character (U+0000)"),
        ("", "empty"),
        ("   ", "empty"),
    ] {
        let study = HEAD.replace("name = \"line\"", &format!("name = \"{name}\""));
        study_refused(
            dir.path(),
            "names.toml",
            &study,
            &["line 3: key `task[1].name`", wanted],
        );
    }
    // The robot's name titles every plot of every command.
    let robot = dir.path().join("named.toml");
    std::fs::write(
        &robot,
        pgk_sim::robot_file::DEFAULT_TOML.replace("\"6-PGK default\"", "\"6-PGK\\n\\u001b[2J\""),
    )
    .expect("write");
    let out = dir.path().join("never");
    let o = pgk(&[
        "simulate",
        "--robot",
        &s(&robot),
        "--samples",
        "3",
        "--out",
        &s(&out),
    ]);
    refused(
        &o,
        &["named.toml", "line 4: key `name`", "control character"],
    );
    assert!(!out.exists());
}

#[test]
fn counts_are_checked_before_anything_is_made() {
    let dir = setup();
    for (steps, wanted) in [
        ("1000000000", "1000000000 designs, more than 100000"),
        (
            "18446744073709551615",
            "18446744073709551615 designs, more than 100000",
        ),
    ] {
        let study = axis(&format!(
            "key = \"rod.length\"\nrange = [0.7, 0.8]\nsteps = {steps}"
        ));
        let t = Instant::now();
        study_refused(
            dir.path(),
            "huge.toml",
            &study,
            &["key `max_designs`", wanted],
        );
        assert!(t.elapsed() < Duration::from_secs(1), "{:?}", t.elapsed());
    }
    study_refused(
        dir.path(),
        "huge.toml",
        "robot = \"robot.toml\"\nmax_designs = 1000000000000\n[[task]]\nname = \"t\"\n",
        &["line 2: key `max_designs`", "at most 10000000"],
    );
    study_refused(
        dir.path(),
        "huge.toml",
        &HEAD.replace("samples = 11", "samples = 1000000000000"),
        &["line 4: key `task[1].samples`", "≤ 1000000"],
    );
    let grid = "[[task]]\nname = \"box\"\n[task.poses]\n\
                x = { range = [-0.1, 0.1], steps = 4294967296 }\n\
                y = { range = [-0.1, 0.1], steps = 4294967296 }\nz = 0.3\n";
    study_refused(
        dir.path(),
        "huge.toml",
        &format!("robot = \"robot.toml\"\n{grid}"),
        &["key `task[1].poses`", "more than 1000000 poses"],
    );
}

#[test]
fn keys_that_do_nothing_and_wrong_names_are_refused() {
    let dir = setup();
    study_refused(
        dir.path(),
        "keys.toml",
        &HEAD.replace(
            "robot = \"robot.toml\"\n",
            "robot = \"robot.toml\"\nseed = 42\n",
        ),
        &["line 2: key `seed`", "`random` and `latin`"],
    );
    study_refused(
        dir.path(),
        "keys.toml",
        &HEAD.replace("robot.toml", ""),
        &["line 1: key `robot`", "empty"],
    );
    study_refused(
        dir.path(),
        "keys.toml",
        &format!("{HEAD}[[rank.constraint]]\nmetric = \"saturated\"\nat_most = nan\n"),
        &["line 7: key `rank.constraint[1].at_most`", "finite"],
    );
    study_refused(
        dir.path(),
        "keys.toml",
        &HEAD.replace("name = \"line\"", "name = \"line\"\nlabel = \"another\""),
        &["line 4: key `task[1].label`", "named by `name`"],
    );
    // A lead so fine that the reflected rotor mass overflows: the base robot is refused
    // with its own message, naming its file, `drive.lead` and the leg.
    let robot = format!(
        "{}\n[drive]\nlead = [0.01, 0.01, 0.01, 0.01, 1e-300, 0.01]\nrotor_inertia = 1e-4\n",
        pgk_sim::robot_file::DEFAULT_TOML
    );
    std::fs::write(dir.path().join("fine.toml"), robot).expect("write");
    let study = dir.path().join("keys.toml");
    std::fs::write(&study, HEAD.replace("robot.toml", "fine.toml")).expect("write");
    let out = dir.path().join("never");
    // The line of `lead`: after the default file's lines, an empty one and `[drive]`.
    let at = format!(
        "fine.toml: line {}: key `drive.lead`",
        pgk_sim::robot_file::DEFAULT_TOML.lines().count() + 3
    );
    let o = pgk(&["study", &s(&study), "--out", &s(&out)]);
    refused(&o, &[&at, "leg 5", "overflows", "1e-300"]);
    assert!(!out.exists());
    let o = pgk(&[
        "simulate",
        "--robot",
        &s(&dir.path().join("fine.toml")),
        "--samples",
        "3",
        "--out",
        &s(&out),
    ]);
    refused(&o, &[&at, "leg 5"]);
    assert!(!out.exists());
    let robot = format!(
        "{}\n[drive]\ncapacity = [[0, 0], [1, 0]]\n",
        pgk_sim::robot_file::DEFAULT_TOML
    );
    std::fs::write(dir.path().join("weak.toml"), robot).expect("write");
    let o = pgk(&[
        "eval",
        "--robot",
        &s(&dir.path().join("weak.toml")),
        "--pose",
        "0,0,0.3,0,0,0",
    ]);
    refused(
        &o,
        &[
            "weak.toml",
            "key `drive.capacity`",
            "force at speed 0 must be > 0",
        ],
    );
}

/// A FIFO, a device node, a directory and a socket are refused at once as robot, study
/// and motion files, never waited on or read.
#[test]
fn inputs_that_are_not_regular_files_are_refused_at_once() {
    let dir = setup();
    let fifo = dir.path().join("fifo.toml");
    let made = Command::new("mkfifo").arg(&fifo).status().expect("mkfifo");
    assert!(made.success());
    let socket = dir.path().join("socket.toml");
    let _listener = std::os::unix::net::UnixListener::bind(&socket).expect("bind");
    let out = dir.path().join("never");
    let tmp = std::env::temp_dir();
    for (input, kind) in [
        (fifo.as_path(), "not a regular file (a FIFO)"),
        (Path::new("/dev/zero"), "not a regular file (a device node)"),
        (tmp.as_path(), "not a regular file (a directory)"),
        (socket.as_path(), "not a regular file (a socket)"),
    ] {
        let name = s(input);
        let t = Instant::now();
        let runs: [Vec<&str>; 3] = [
            vec!["simulate", "--robot", &name, "--samples", "3"],
            vec!["simulate", "--motion", &name, "--samples", "3"],
            vec!["study", &name],
        ];
        for mut args in runs {
            let o_s = s(&out);
            args.extend(["--out", &o_s]);
            let o = pgk(&args);
            refused(&o, &[&format!("{name}: {kind}")]);
            assert!(!out.exists(), "{args:?}: an output directory");
        }
        // As the base robot of a study: the study names its key.
        let study = dir.path().join("study.toml");
        std::fs::write(&study, HEAD.replace("robot.toml", &name)).expect("write");
        let o = pgk(&["study", &s(&study), "--out", &s(&out)]);
        refused(
            &o,
            &[
                "study.toml",
                "line 1: key `robot`",
                &format!("{name}: {kind}"),
            ],
        );
        assert!(!out.exists());
        assert!(t.elapsed() < LIMIT, "{name}: {:?}", t.elapsed());
    }
}
