//! The `pgk` binary against hostile command lines: every refusal is one line on stderr,
//! `error: …`, with the documented exit status (2 for a malformed command line, 1 for a
//! value the command refuses), naming the flag the user gave and why, in numbers short
//! enough to read. Motion values out of range or that would do nothing, `pgk study`
//! without its arguments, forward kinematics where the pose is not unique.

#![allow(clippy::unwrap_used, missing_docs)]

use std::path::Path;
use std::process::{Command, Output};

use pgk_generated::{Convention, Robot, Vector6};

fn pgk(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pgk"))
        .args(args)
        .output()
        .expect("the pgk binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The longest run of decimal digits in `s`.
fn longest_digit_run(s: &str) -> usize {
    s.split(|c: char| !c.is_ascii_digit())
        .map(str::len)
        .max()
        .unwrap_or(0)
}

/// Exits with `status`, exactly one line on stderr beginning `error:`, containing every
/// `wanted`, without a panic and without a number of more than 20 digits.
#[track_caller]
fn refused(o: &Output, status: i32, wanted: &[&str]) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(status), "stderr {err:?}");
    assert_eq!(err.lines().count(), 1, "not one line: {err:?}");
    assert!(err.starts_with("error:"), "{err:?}");
    assert!(!err.contains("panicked"), "{err:?}");
    assert!(
        longest_digit_run(&err) <= 20,
        "a number too long to read: {err:?}"
    );
    for w in wanted {
        assert!(err.contains(w), "{err:?} lacks {w:?}");
    }
}

/// `pgk simulate ARGS --out DIR/o` (the motion is refused before anything is written).
fn simulate(dir: &Path, args: &[&str]) -> Output {
    let out = dir.join("o").display().to_string();
    let mut all = vec!["simulate"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--samples", "3", "--out", &out]);
    let o = pgk(&all);
    assert!(
        !dir.join("o").exists() || o.status.success(),
        "{args:?} wrote"
    );
    o
}

#[test]
fn every_numeric_motion_flag_names_itself_and_why() {
    let dir = tempfile::tempdir().unwrap();
    let c = "curvilinear";
    let t = "trapezoidal";
    let cases: &[(&[&str], &str, &str)] = &[
        (&["--path", c, "--rise", "inf"], "--rise", "finite"),
        (&["--path", c, "--rise", "nan"], "--rise", "finite"),
        (&["--path", c, "--rise", "1e308"], "--rise", "1e308"),
        (&["--height", "inf"], "--height", "finite"),
        (&["--height", "-1e300"], "--height", "-1e300"),
        (&["--path", c, "--height", "1e308"], "--height", "1e308"),
        (&["--length", "inf"], "--length", "finite"),
        (&["--length", "1e308"], "--length", "1e308"),
        (&["--length", "0"], "--length", "(0, "),
        (&["--start", "1e308,0,0.3"], "--start", "1e308"),
        (&["--alpha-deg", "1e300"], "--alpha-deg", "1e300"),
        (&["--path", c, "--radius", "inf"], "--radius", "finite"),
        (&["--path", c, "--radius", "-1e200"], "--radius", "-1e200"),
        (&["--tilt-deg", "inf"], "--tilt-deg", "finite"),
        (&["--tilt-deg", "1e300"], "--tilt-deg", "1e300"),
        (&["--period", "inf"], "--period", "inf"),
        (&["--period", "1e-300"], "--period", "1e-300"),
        (&["--period", "1e-100"], "--period", "[1e-3, 1e6] s"),
        (&["--period", "1e300"], "--period", "1e300"),
        (&["--cutting-force", "-1e300"], "--cutting-force", "-1e300"),
        (&["--cutting-force", "1e300"], "--cutting-force", "1e300"),
        (&["--law", t, "--ramp", "nan"], "--ramp", "NaN"),
        (&["--law", t, "--ramp", "0.7"], "--ramp", "0.5"),
        (&["--label", &"x".repeat(201)], "--label", "200"),
    ];
    for (args, flag, why) in cases {
        refused(&simulate(dir.path(), args), 1, &[flag, why]);
    }
    // `--samples 1` as well; `--samples` is read from the flag of that name.
    let mut o = pgk(&[
        "simulate",
        "--samples",
        "1",
        "--out",
        &dir.path().join("o").display().to_string(),
    ]);
    refused(&o, 1, &["--samples", "≥ 2"]);
    // A motion file's value is named by the file and its key, not as a flag.
    let file = dir.path().join("m.toml");
    std::fs::write(&file, "path = \"curvilinear\"\nrise = inf\n").unwrap();
    let f = file.display().to_string();
    o = simulate(dir.path(), &["--motion", &f]);
    refused(&o, 1, &[&f, "key `rise`", "finite"]);
}

#[test]
fn flags_that_would_do_nothing_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let c = "curvilinear";
    let cases: &[(&[&str], &str, &str)] = &[
        (
            &["--path", c, "--start", "0,0,0.3"],
            "--start",
            "rectilinear",
        ),
        (&["--path", c, "--length", "0.1"], "--length", "rectilinear"),
        (
            &["--path", c, "--alpha-deg", "10"],
            "--alpha-deg",
            "rectilinear",
        ),
        (&["--radius", "0.1"], "--radius", "curvilinear"),
        (
            &["--path", "rectilinear", "--rise", "0.1"],
            "--rise",
            "curvilinear",
        ),
        (
            &["--law", "cycloidal", "--ramp", "0.2"],
            "--ramp",
            "trapezoidal",
        ),
        (&["--ramp", "0.2"], "--ramp", "trapezoidal"),
        (
            &["--start", "0,0,0.3", "--height", "0.4"],
            "--height",
            "start",
        ),
        (&["--tilt-pattern", "mirrored"], "--tilt-pattern", "tilt"),
    ];
    for (args, flag, why) in cases {
        refused(&simulate(dir.path(), args), 1, &[flag, why]);
    }
    // Against a motion file: the flag is named when it is the one that does nothing, the
    // file's key when a flag changed the motion under it.
    let file = dir.path().join("m.toml");
    std::fs::write(&file, "path = \"curvilinear\"\nradius = 0.05\n").unwrap();
    let f = file.display().to_string();
    let o = simulate(dir.path(), &["--motion", &f, "--start", "0,0,0.3"]);
    refused(&o, 1, &["--start", "rectilinear"]);
    let o = simulate(dir.path(), &["--motion", &f, "--path", "rectilinear"]);
    refused(&o, 1, &[&f, "key `radius`", "curvilinear"]);
    // A file's value that a flag puts to use is no error: a file is checked alone only
    // for values no motion can have.
    for (text, flag) in [
        ("ramp = 0.2\n", ["--law", "trapezoidal"]),
        ("radius = 0.05\n", ["--path", "curvilinear"]),
        ("tilt_pattern = \"mirrored\"\n", ["--tilt-deg", "15"]),
    ] {
        std::fs::write(&file, text).unwrap();
        let out = dir.path().join("used");
        let o = pgk(&[
            "simulate",
            "--motion",
            &f,
            flag[0],
            flag[1],
            "--samples",
            "3",
            "--out",
            &out.display().to_string(),
        ]);
        assert!(o.status.success(), "{text:?} {flag:?}: {}", stderr(&o));
        std::fs::remove_dir_all(&out).unwrap();
        // Without the flag, the file's value is named as the file's key.
        let o = simulate(dir.path(), &["--motion", &f]);
        let key = text.split(' ').next().unwrap();
        refused(&o, 1, &[&f, &format!("key `{key}`")]);
    }
    // What pgk writes itself it reads back: a run from a start point writes no height.
    let out = dir.path().join("run");
    let o = pgk(&[
        "simulate",
        "--start",
        "-0.05,0,0.35",
        "--samples",
        "3",
        "--out",
        &out.display().to_string(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let written = std::fs::read_to_string(out.join("motion.toml")).unwrap();
    assert!(!written.contains("height"), "{written}");
    let again = dir.path().join("again");
    let o = pgk(&[
        "simulate",
        "--motion",
        &out.join("motion.toml").display().to_string(),
        "--out",
        &again.display().to_string(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn study_without_its_arguments_is_a_usage_error() {
    refused(&pgk(&["study"]), 2, &["STUDY.toml", "--out"]);
    refused(&pgk(&["study", "--out", "somewhere"]), 2, &["STUDY.toml"]);
    refused(&pgk(&["study", "some.toml"]), 2, &["--out"]);
    refused(&pgk(&["study", "merge"]), 2, &["--out"]);
    // A shard count beyond u64 is too large, not "not a whole number".
    let shard = |s: &str| pgk(&["study", "some.toml", "--out", "somewhere", "--shard", s]);
    refused(
        &shard("1/99999999999999999999"),
        2,
        &["--shard", "N is too large"],
    );
    refused(&shard("3/2"), 2, &["--shard", "K = 3, N = 2"]);
}

/// `q` as a flag's value, digits that read back as the same numbers.
fn q_flag(q: &[f64]) -> String {
    q.iter()
        .map(|v| format!("{v:?}"))
        .collect::<Vec<_>>()
        .join(",")
}

/// The six numbers of `key` in pgk's JSON output.
fn six(stdout: &[u8], key: &str) -> Vec<f64> {
    let v: serde_json::Value = serde_json::from_slice(stdout).unwrap();
    v[key]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn forward_kinematics_says_singular_where_the_pose_is_not_unique() {
    // `zxz` at the zero orientation: every split of ψ + φ has these positions.
    let o = pgk(&["eval", "--pose", "0,0,0.3,0,0,0"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let q = q_flag(&six(&o.stdout, "q"));
    for guess in [None, Some("0,0,0.3,0.5,0.2,0.1")] {
        let mut args = vec!["fk", "--convention", "zxz", "--q", &q];
        args.extend(guess.iter().flat_map(|g| ["--guess", g]));
        refused(&pgk(&args), 1, &["--q", "singular", "no unique solution"]);
    }
    // A parallel singularity: the default robot rolled about X until its rods' lines of
    // action are dependent (tests/near_singular.rs), strokes widened so that only the
    // singularity decides.
    let dir = tempfile::tempdir().unwrap();
    let robot_file = dir.path().join("wide.toml");
    let text =
        pgk_sim::robot_file::DEFAULT_TOML.replacen("stroke = [0.1, 1.6]", "stroke = [-10, 10]", 1);
    assert_ne!(text, pgk_sim::robot_file::DEFAULT_TOML);
    std::fs::write(&robot_file, &text).unwrap();
    let r = robot_file.display().to_string();
    let robot = Robot::new(
        pgk_sim::robot_file::load(&robot_file)
            .unwrap()
            .design
            .params(),
        Convention::Rpy,
    )
    .unwrap();
    let pose = |a: f64| Vector6::new(0.0, 0.0, 0.3, a, 0.0, 0.0);
    let inverse_condition = |a: f64| {
        let s = robot.twist_jacobian(&pose(a)).unwrap().singular_values();
        s.min() / s.max()
    };
    let (mut lo, mut hi) = (1.45, 1.62);
    let phi = 0.5 * (5.0_f64.sqrt() - 1.0);
    while hi - lo > 1e-15 {
        let (a, b) = (hi - phi * (hi - lo), lo + phi * (hi - lo));
        if inverse_condition(a) < inverse_condition(b) {
            hi = b;
        } else {
            lo = a;
        }
    }
    let star = pose(0.5 * (lo + hi));
    let star_flag = q_flag(star.as_slice());
    refused(
        &pgk(&["eval", "--robot", &r, "--pose", &star_flag]),
        1,
        &["singular"],
    );
    let q = q_flag(robot.actuator_positions(&star).unwrap().as_slice());
    refused(
        &pgk(&["fk", "--robot", &r, "--q", &q, "--guess", &star_flag]),
        1,
        &["--q", "singular", "no unique solution"],
    );
    // From elsewhere: refused, or a pose at which `pgk eval` answers.
    for guess in ["0,0,0.3,1.5,0,0", "0,0,0.3,0,0,0"] {
        let o = pgk(&["fk", "--robot", &r, "--q", &q, "--guess", guess]);
        if o.status.success() {
            let pose = q_flag(&six(&o.stdout, "pose"));
            let e = pgk(&["eval", "--robot", &r, "--pose", &pose]);
            assert!(e.status.success(), "fk gave {pose}, eval: {}", stderr(&e));
        } else {
            refused(&o, 1, &["singular"]);
        }
    }
}

#[test]
fn fk_and_eval_name_the_flag_in_numbers_that_read() {
    refused(
        &pgk(&["fk", "--q", "1e300,1,1,1,1,1"]),
        2,
        &["--q", "1e300"],
    );
    refused(
        &pgk(&["fk", "--q", "2,1,1,1,1,1"]),
        1,
        &["--q", "actuator 1", "stroke"],
    );
    refused(
        &pgk(&["fk", "--q", "1,1,1,1,1,1", "--guess", "5,0,0.3,0,0,0"]),
        1,
        &["--guess", "actuator 1"],
    );
    refused(
        &pgk(&["fk", "--q", "1,1,1,1,1,1", "--guess", "1e300,0,0.3,0,0,0"]),
        2,
        &["--guess", "1e300"],
    );
    refused(
        &pgk(&["eval", "--pose", "0,0,1e150,0,0,0"]),
        2,
        &["--pose", "1e150"],
    );
    refused(
        &pgk(&["eval", "--pose", "-1e100,0,0.3,0,0,0"]),
        2,
        &["--pose", "-1e100"],
    );
}

/// An overflow from finite velocities, accelerations or wrenches names the flags.
#[test]
fn an_overflow_in_eval_names_the_flags() {
    let o = pgk(&[
        "eval",
        "--pose",
        "0,0,0.3,0,0,0",
        "--vel",
        "1e300,0,0,0,0,0",
    ]);
    refused(&o, 1, &["--vel", "too large"]);
}
