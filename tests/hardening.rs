//! What a hostile user cannot make pgk do: write through a link planted in a partial
//! study, write into an inode with other names, hang on a FIFO, delete a file it did not
//! write after one `--force`, merge into one of its inputs or merge shards of another
//! study, leave staging directories after SIGINT or SIGTERM, or replace another study's
//! results with `--resume`. Every refusal is one `error:` line.

use std::os::unix::fs::FileTypeExt as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use pgk::outdir::verify;

fn pgk(args: &[&str]) -> Output {
    pgk_env(args, &[])
}

fn pgk_env(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_pgk"));
    c.args(args).stdin(Stdio::null());
    for (k, v) in env {
        c.env(k, v);
    }
    let mut child = c
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the pgk binary runs");
    // No case may hang: past 20 s the run is killed and the test fails.
    let t0 = Instant::now();
    while child.try_wait().expect("wait").is_none() {
        if t0.elapsed() > Duration::from_secs(20) {
            let _ = child.kill();
            panic!("pgk {args:?} hung");
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    child.wait_with_output().expect("output")
}

fn s(p: &Path) -> String {
    p.display().to_string()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// One line `error: …` containing every `wanted`, status 1.
fn refused(o: &Output, wanted: &[&str]) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert_eq!(err.lines().count(), 1, "{err:?}");
    assert!(err.starts_with("error: "), "{err:?}");
    for w in wanted {
        assert!(err.contains(w), "{err:?} lacks {w:?}");
    }
}

const STUDY: &str = r#"
robot = "robot.toml"

[[axis]]
key = "rod.length"
values = [0.7, 0.75, 0.8, 0.85]

[[task]]
name = "line"
path = "rectilinear"
period = 2.0
samples = 11
"#;

/// A study file (and its robot file) in `dir`.
fn study(dir: &Path, name: &str, text: &str) -> PathBuf {
    std::fs::write(dir.join("robot.toml"), pgk_sim::robot_file::DEFAULT_TOML).expect("write");
    let path = dir.join(name);
    std::fs::write(&path, text).expect("write");
    path
}

/// Every regular file below `dir` with its bytes, by relative name.
fn contents(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_owned()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).expect("read_dir").flatten() {
            let t = e.file_type().expect("type");
            if t.is_dir() {
                stack.push(e.path());
            } else {
                let rel = e
                    .path()
                    .strip_prefix(dir)
                    .expect("rel")
                    .display()
                    .to_string();
                out.push((rel, std::fs::read(e.path()).unwrap_or_default()));
            }
        }
    }
    out.sort();
    out
}

/// The files of a study's output that are the same in every run (`run.json` holds the
/// command line, `manifest.json` its hash).
fn results(dir: &Path) -> Vec<(String, Vec<u8>)> {
    contents(dir)
        .into_iter()
        .filter(|(n, _)| n != "run.json" && n != "manifest.json")
        .collect()
}

/// How a planted entry replaces a staging file.
#[derive(Clone, Copy, Debug)]
enum Plant {
    Symlink,
    HardLink,
    Fifo,
}

/// Makes a FIFO at `path`.
fn mkfifo(path: &Path) {
    let made = Command::new("mkfifo").arg(path).status().expect("mkfifo");
    assert!(made.success(), "mkfifo {}", path.display());
}

fn plant(how: Plant, at: &Path, victim: &Path) {
    std::fs::remove_file(at).expect("rm");
    match how {
        Plant::Symlink => std::os::unix::fs::symlink(victim, at).expect("symlink"),
        Plant::HardLink => std::fs::hard_link(victim, at).expect("hard link"),
        Plant::Fifo => mkfifo(at),
    }
}

/// A study stopped at each of its writes in turn leaves a resumable staging directory;
/// each file there is replaced by a symlink, a hard link or a FIFO of someone else's.
/// `--resume` never writes the victims and never hangs: it refuses in one line or
/// finishes with regular files only; `--restart` then gives the uninterrupted results.
#[test]
fn nothing_planted_in_a_partial_study_is_written_through() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = study(dir.path(), "study.toml", STUDY);
    let whole = dir.path().join("whole");
    let o = pgk(&["study", &s(&path), "--out", &s(&whole)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let expected = results(&whole);
    let out = dir.path().join("out");
    let staging = dir.path().join(".out.pgk-resumable");
    let victims = dir.path().join("victims");
    std::fs::create_dir(&victims).expect("mkdir");
    let mut planted = 0;
    for n in 1.. {
        let o = pgk_env(
            &["study", &s(&path), "--out", &s(&out), "--restart"],
            &[("PGK_INJECT_WRITE_FAILURE", &n.to_string())],
        );
        if o.status.success() {
            break;
        }
        assert!(n < 100, "the study never finished");
        for how in [Plant::Symlink, Plant::HardLink, Plant::Fifo] {
            let kept = contents(&staging);
            let mut names = Vec::new();
            for (name, bytes) in &kept {
                let victim = victims.join(format!("{n}-{how:?}-{}", name.replace('/', "_")));
                std::fs::write(&victim, b"precious").expect("write");
                plant(how, &staging.join(name), &victim);
                names.push((name.clone(), bytes.clone(), victim));
                planted += 1;
            }
            let o = pgk(&["study", &s(&path), "--out", &s(&out), "--resume"]);
            if !o.status.success() {
                refused(&o, &[]);
            } else {
                verify(&out).expect("complete");
                assert_eq!(results(&out), expected, "stop {n}, {how:?}");
            }
            for (name, _, victim) in &names {
                assert_eq!(
                    std::fs::read(victim).expect("victim"),
                    b"precious",
                    "stop {n}, {how:?}: {name} was written through"
                );
            }
            // Put the staging directory back as the stop left it.
            let _ = std::fs::remove_dir_all(&out);
            let _ = std::fs::remove_dir_all(&staging);
            std::fs::create_dir(&staging).expect("mkdir");
            for (name, bytes, _) in &names {
                let p = staging.join(name);
                std::fs::create_dir_all(p.parent().expect("parent")).expect("mkdir");
                std::fs::write(p, bytes).expect("write");
            }
        }
        let o = pgk(&["study", &s(&path), "--out", &s(&out), "--restart"]);
        assert!(o.status.success(), "{}", stderr(&o));
        assert_eq!(results(&out), expected, "--restart after stop {n}");
        let _ = std::fs::remove_dir_all(&out);
    }
    assert!(planted > 20, "only {planted} entries planted");
}

/// The resumable staging directory itself replaced by a link to a directory of the
/// user's: refused, and nothing is written there.
#[test]
fn a_linked_staging_directory_is_refused() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = study(dir.path(), "study.toml", STUDY);
    let theirs = dir.path().join("theirs");
    std::fs::create_dir(&theirs).expect("mkdir");
    std::os::unix::fs::symlink(&theirs, dir.path().join(".out.pgk-resumable")).expect("link");
    let out = dir.path().join("out");
    for extra in [None, Some("--resume"), Some("--restart")] {
        let mut args = vec!["study", "", "--out", ""];
        let (p, o) = (s(&path), s(&out));
        args[1] = &p;
        args[3] = &o;
        args.extend(extra);
        let o = pgk(&args);
        refused(&o, &[".out.pgk-resumable", "symbolic link"]);
        assert_eq!(std::fs::read_dir(&theirs).expect("read").count(), 0);
    }
}

/// `--force` into a directory with the user's file, then a plain run: refused, the
/// user's file kept (it would be deleted if the first run had marked the directory as
/// wholly pgk's). A second `--force` keeps it too.
#[test]
fn one_force_never_lets_a_later_run_delete_the_users_files() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = study(dir.path(), "study.toml", STUDY);
    let robot = s(&dir.path().join("robot.toml"));
    let (p, mine) = (s(&path), dir.path().join("mine"));
    let runs: [Vec<&str>; 3] = [
        vec!["simulate", "--samples", "5"],
        vec!["study", &p],
        vec!["generate", "--lang", "c", "--robot", &robot],
    ];
    for args in runs {
        let _ = std::fs::remove_dir_all(&mine);
        std::fs::create_dir(&mine).expect("mkdir");
        std::fs::write(mine.join("mine.txt"), "mine").expect("write");
        let m = s(&mine);
        let with = |extra: &[&'static str]| {
            let mut a = args.clone();
            a.extend(["--out", &m]);
            a.extend(extra);
            pgk(&a)
        };
        let o = with(&["--force"]);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        let o = with(&[]);
        refused(&o, &["mine.txt is not in its manifest.json", "--force"]);
        assert_eq!(
            std::fs::read_to_string(mine.join("mine.txt")).expect("kept"),
            "mine"
        );
        let o = with(&["--force"]);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        assert_eq!(
            std::fs::read_to_string(mine.join("mine.txt")).expect("kept"),
            "mine"
        );
        // A pgk output the user added a file to is not pgk's any more either.
        let fresh = dir.path().join("fresh");
        let _ = std::fs::remove_dir_all(&fresh);
        let f = s(&fresh);
        let mut a = args.clone();
        a.extend(["--out", &f]);
        assert!(pgk(&a).status.success());
        std::fs::write(fresh.join("notes.txt"), "notes").expect("write");
        refused(&pgk(&a), &["notes.txt"]);
        assert!(fresh.join("notes.txt").exists());
    }
}

/// Runs shard `k` of `n` of `study` into `out`.
fn shard(study: &Path, k: u64, n: u64, out: &Path) {
    let o = pgk(&[
        "study",
        &s(study),
        "--shard",
        &format!("{k}/{n}"),
        "--out",
        &s(out),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
}

/// The study of [`STUDY`] in `dir` and its two shards `dir/a` and `dir/b`.
fn two_shards(dir: &Path) -> (PathBuf, PathBuf, PathBuf) {
    let path = study(dir, "study.toml", STUDY);
    let (a, b) = (dir.join("a"), dir.join("b"));
    shard(&path, 1, 2, &a);
    shard(&path, 2, 2, &b);
    (path, a, b)
}

/// `study merge --out` that is, lies inside or contains one of the shards: refused,
/// the shard intact.
#[test]
fn a_merge_never_writes_into_its_shards() {
    let dir = tempfile::tempdir().expect("temp dir");
    let (path, a, b) = two_shards(dir.path());
    let before = contents(&a);
    let nested = dir.path().join("both");
    std::fs::create_dir(&nested).expect("mkdir");
    let inner = nested.join("a");
    shard(&path, 1, 2, &inner);
    for (out, shards, relation) in [
        (a.clone(), [a.clone(), b.clone()], "is the input"),
        (
            a.join("merged"),
            [a.clone(), b.clone()],
            "lies inside the input",
        ),
        (
            nested.clone(),
            [inner.clone(), b.clone()],
            "contains the input",
        ),
    ] {
        for force in [false, true] {
            let mut args = vec![
                "study".to_owned(),
                "merge".to_owned(),
                s(&path),
                s(&shards[0]),
                s(&shards[1]),
                "--out".to_owned(),
                s(&out),
            ];
            if force {
                args.push("--force".into());
            }
            let args: Vec<&str> = args.iter().map(String::as_str).collect();
            refused(&pgk(&args), &[relation]);
        }
    }
    assert_eq!(contents(&a), before);
    verify(&a).expect("intact");
    verify(&inner).expect("intact");
}

/// Shards of another study (another robot file, another task period, another axis
/// range, another shard count) are refused by name; the right shards merge.
#[test]
fn shards_of_another_study_are_not_merged() {
    let dir = tempfile::tempdir().expect("temp dir");
    let (path, a, b) = two_shards(dir.path());
    let merge = |shards: &[&Path]| {
        let out = dir.path().join("merged");
        let _ = std::fs::remove_dir_all(&out);
        let mut args = vec!["study".to_owned(), "merge".to_owned(), s(&path)];
        args.extend(shards.iter().map(|p| s(p)));
        args.extend(["--out".to_owned(), s(&out)]);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        pgk(&args)
    };
    assert!(merge(&[&a, &b]).status.success());
    let other = |name: &str, text: String| {
        let d = dir.path().join(name);
        std::fs::create_dir(&d).expect("mkdir");
        std::fs::write(d.join("robot.toml"), pgk_sim::robot_file::DEFAULT_TOML).expect("write");
        std::fs::write(d.join("study.toml"), text).expect("write");
        let out = d.join("b");
        shard(&d.join("study.toml"), 2, 2, &out);
        out
    };
    let period = other("period", STUDY.replace("period = 2.0", "period = 3.0"));
    let axis = other("axis", STUDY.replace("0.85]", "0.9]"));
    let robot = {
        let d = dir.path().join("robot");
        std::fs::create_dir(&d).expect("mkdir");
        let text = pgk_sim::robot_file::DEFAULT_TOML.replacen("\n", "\n# another robot\n", 1);
        std::fs::write(d.join("robot.toml"), text).expect("write");
        std::fs::write(d.join("study.toml"), STUDY).expect("write");
        let out = d.join("b");
        shard(&d.join("study.toml"), 2, 2, &out);
        out
    };
    for (shard_b, why) in [
        (&period, "another study file"),
        (&axis, "another study file"),
        (&robot, "another robot file"),
    ] {
        refused(&merge(&[&a, shard_b]), &[&s(shard_b), why]);
    }
    let third = dir.path().join("third");
    shard(&path, 2, 3, &third);
    refused(&merge(&[&a, &third]), &[&s(&third), "2/3"]);
    refused(&merge(&[&a, &a]), &["both shard 1/2"]);
}

/// SIGINT and SIGTERM stop every command without a staging directory or temporary file
/// left beside the output (`PGK_INJECT_WRITE_STALL` holds the run after its first
/// write, when the staging directory exists), with the shell's status 128 + signal.
#[test]
fn signals_leave_nothing_behind() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = study(dir.path(), "study.toml", STUDY);
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    shard(&path, 1, 2, &a);
    shard(&path, 2, 2, &b);
    let robot = s(&dir.path().join("robot.toml"));
    let ball = s(&root.join("robots/ballscrew.toml"));
    let (p, sa, sb) = (s(&path), s(&a), s(&b));
    let work = dir.path().join("work");
    std::fs::create_dir(&work).expect("mkdir");
    let out = s(&work.join("out"));
    let out_rs = s(&work.join("out.rs"));
    let cases: Vec<Vec<&str>> = vec![
        vec!["simulate", "--samples", "5", "--out", &out],
        vec!["paper", "--out", &out],
        vec!["compare", &robot, &ball, "--study", &p, "--out", &out],
        vec!["study", "merge", &p, &sa, &sb, "--out", &out],
        vec!["generate", "--robot", &robot, "--out", &out_rs],
        vec!["generate", "--lang", "c", "--robot", &robot, "--out", &out],
    ];
    for args in &cases {
        for (signal, code) in [("INT", 130), ("TERM", 143)] {
            let mut child = Command::new(env!("CARGO_BIN_EXE_pgk"))
                .args(args)
                .env("PGK_INJECT_WRITE_STALL", "1")
                .stdin(Stdio::null())
                .stdout(Stdio::null())
                .stderr(Stdio::piped())
                .spawn()
                .expect("spawn");
            // Until the first file is written beside the target.
            let t0 = Instant::now();
            let staged = || {
                std::fs::read_dir(&work)
                    .expect("read")
                    .flatten()
                    .any(|e| e.file_name().to_string_lossy().contains(".pgk-partial-"))
            };
            while !staged() {
                assert!(
                    t0.elapsed() < Duration::from_secs(20),
                    "{args:?}: nothing staged"
                );
                assert!(child.try_wait().expect("wait").is_none(), "{args:?} ended");
                std::thread::sleep(Duration::from_millis(5));
            }
            let sent = Command::new("kill")
                .args([&format!("-{signal}"), &child.id().to_string()])
                .status()
                .expect("kill");
            assert!(sent.success());
            let o = child.wait_with_output().expect("wait");
            assert_eq!(o.status.code(), Some(code), "{args:?}: {}", stderr(&o));
            assert!(
                stderr(&o).contains(&format!("SIG{signal}")),
                "{}",
                stderr(&o)
            );
            let left: Vec<_> = std::fs::read_dir(&work)
                .expect("read")
                .flatten()
                .map(|e| e.file_name())
                .collect();
            assert!(left.is_empty(), "{args:?} after SIG{signal} left {left:?}");
        }
    }
}

/// `--resume` onto the finished output of another study: refused, the output intact;
/// onto its own finished output: nothing to do, nothing written.
#[test]
fn resume_never_replaces_another_studys_results() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = study(dir.path(), "study.toml", STUDY);
    let other = study(
        dir.path(),
        "other.toml",
        &STUDY.replace("period = 2.0", "period = 3.0"),
    );
    let out = dir.path().join("out");
    assert!(
        pgk(&["study", &s(&path), "--out", &s(&out)])
            .status
            .success()
    );
    let before = contents(&out);
    let o = pgk(&["study", &s(&other), "--out", &s(&out), "--resume"]);
    refused(&o, &["another study", "--resume"]);
    assert_eq!(contents(&out), before);
    let o = pgk(&["study", &s(&path), "--out", &s(&out), "--resume"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("already complete"),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    assert_eq!(contents(&out), before);
    // A directory of other files is not resumed into either.
    let theirs = dir.path().join("theirs");
    std::fs::create_dir(&theirs).expect("mkdir");
    std::fs::write(theirs.join("notes.txt"), "notes").expect("write");
    let o = pgk(&["study", &s(&path), "--out", &s(&theirs), "--resume"]);
    refused(&o, &["not a study's output"]);
}

/// A generated source's `--out` that is not a regular file (a FIFO, a socket, a device
/// node, a directory) is refused at once, even with `--force`, and left as it was.
#[test]
fn generated_sources_go_to_regular_files_only() {
    let dir = tempfile::tempdir().expect("temp dir");
    std::fs::write(
        dir.path().join("robot.toml"),
        pgk_sim::robot_file::DEFAULT_TOML,
    )
    .expect("write");
    let robot = s(&dir.path().join("robot.toml"));
    let fifo = dir.path().join("fifo.rs");
    mkfifo(&fifo);
    let socket = dir.path().join("socket.rs");
    let _listener = std::os::unix::net::UnixListener::bind(&socket).expect("socket");
    let device = dir.path().join("null.rs");
    // A device node needs root; without it the case is the others'.
    let made_device = Command::new("mknod")
        .args([&s(&device), "c", "1", "3"])
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|st| st.success());
    let mut targets = vec![(fifo.clone(), "a FIFO"), (socket.clone(), "a socket")];
    if made_device {
        targets.push((device.clone(), "a device node"));
    }
    for (target, kind) in &targets {
        for force in [false, true] {
            let mut args = vec!["generate", "--robot", &robot, "--out"];
            let t = s(target);
            args.push(&t);
            if force {
                args.push("--force");
            }
            refused(&pgk(&args), &[kind]);
        }
        let t = std::fs::symlink_metadata(target)
            .expect("still there")
            .file_type();
        assert!(t.is_fifo() || t.is_socket() || t.is_char_device());
    }
}

/// An `--out` whose name is too long for the staging name beside it: one line saying
/// so, not the file system's "File name too long" of a name the user never gave.
#[test]
fn a_long_out_name_is_refused_plainly() {
    let dir = tempfile::tempdir().expect("temp dir");
    let long = dir.path().join("d".repeat(245));
    let o = pgk(&["simulate", "--samples", "5", "--out", &s(&long)]);
    refused(&o, &["245 bytes", "at most 200"]);
    std::fs::write(
        dir.path().join("robot.toml"),
        pgk_sim::robot_file::DEFAULT_TOML,
    )
    .expect("write");
    let robot = s(&dir.path().join("robot.toml"));
    let o = pgk(&[
        "generate",
        "--robot",
        &robot,
        "--out",
        &s(&long.with_extension("rs")),
    ]);
    refused(&o, &["248 bytes", "at most 200"]);
}

/// RFC 4180: a cell with a separator, a quote or a line break (LF or CR) is quoted.
#[test]
fn csv_cells_are_quoted_by_rfc_4180() {
    use pgk::output::csv_field;
    assert_eq!(csv_field("plain"), "plain");
    assert_eq!(csv_field("a,b"), "\"a,b\"");
    assert_eq!(csv_field("say \"x\""), "\"say \"\"x\"\"\"");
    assert_eq!(csv_field("a\nb"), "\"a\nb\"");
    assert_eq!(csv_field("a\rb"), "\"a\rb\"");
}

/// `--force` into a directory of the user's whose `motions/` is a link to another
/// directory, or where a file's name is a FIFO: refused before any file moves, nothing
/// written through the link, the FIFO left.
#[test]
fn force_never_writes_into_a_linked_subdirectory_or_over_a_fifo() {
    let dir = tempfile::tempdir().expect("temp dir");
    let mine = dir.path().join("mine");
    std::fs::create_dir(&mine).expect("mkdir");
    std::fs::write(mine.join("mine.txt"), "mine").expect("write");
    let elsewhere = dir.path().join("elsewhere");
    std::fs::create_dir(&elsewhere).expect("mkdir");
    std::os::unix::fs::symlink(&elsewhere, mine.join("motions")).expect("symlink");
    let before = contents(&mine);
    let o = pgk(&["paper", "--out", &s(&mine), "--force"]);
    refused(&o, &["motions is a symbolic link"]);
    assert_eq!(std::fs::read_dir(&elsewhere).expect("read").count(), 0);
    assert_eq!(contents(&mine), before, "a file moved before the refusal");
    std::fs::remove_file(mine.join("motions")).expect("rm");
    let fifo = mine.join("summary.json");
    mkfifo(&fifo);
    let o = pgk(&["simulate", "--samples", "5", "--out", &s(&mine), "--force"]);
    refused(&o, &["summary.json is a FIFO"]);
    assert!(
        std::fs::symlink_metadata(&fifo)
            .expect("kept")
            .file_type()
            .is_fifo()
    );
    assert!(
        !mine.join("motion.csv").exists(),
        "a file moved before the refusal"
    );
}

/// `--out` that is a FIFO or a device node: refused at once, naming what it is.
#[test]
fn an_out_that_is_a_fifo_or_a_device_is_named() {
    let dir = tempfile::tempdir().expect("temp dir");
    let fifo = dir.path().join("fifo");
    mkfifo(&fifo);
    for args in [
        vec!["simulate", "--samples", "5", "--out"],
        vec!["paper", "--out"],
    ] {
        for (target, what) in [
            (s(&fifo), "is a FIFO"),
            ("/dev/null".to_owned(), "is a device node"),
        ] {
            let mut a = args.clone();
            a.push(&target);
            refused(&pgk(&a), &[what, "not a directory"]);
        }
    }
}

/// A write that fails names the file as the user will find it in `--out`, not the
/// staging directory's name.
#[test]
fn a_failed_write_names_the_file_in_out() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("run");
    let o = pgk_env(
        &["simulate", "--samples", "5", "--out", &s(&out)],
        &[("PGK_INJECT_WRITE_FAILURE", "2")],
    );
    refused(&o, &[&format!("{}/", s(&out)), "no space left on device"]);
    assert!(!stderr(&o).contains(".pgk-partial-"), "{}", stderr(&o));
}
