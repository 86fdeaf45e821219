//! Nothing a user types breaks the C that `pgk generate --lang c` writes: robot files
//! whose path and name hold every sequence with a meaning inside a C comment, output
//! directories with such names, and then the header and source compiled with
//! `cc -std=c99 -Wall -Wextra -Werror -pedantic` (the output directory on the include
//! path) and the header included from C++; and the `--name` values that would break the
//! build (not identifiers, keywords, reserved names, standard headers) refused with one
//! line, as `--name` and `--prefix` with Rust output, where they do nothing.

use std::ffi::OsString;
use std::os::unix::ffi::OsStringExt as _;
use std::path::Path;
use std::process::{Command, Output};

fn pgk<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pgk"))
        .args(args)
        .output()
        .expect("the pgk binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The default robot's file with its `name` replaced by `name` (TOML basic-string text).
fn robot_text(name: &str) -> String {
    let default =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/robots/default.toml"))
            .expect("robots/default.toml");
    let line = default
        .lines()
        .find(|l| l.starts_with("name = "))
        .expect("a name line");
    default.replace(line, &format!("name = \"{name}\""))
}

/// Runs `cmd` in `dir` and asserts it succeeded.
fn succeeds(cmd: &str, args: &[&str], dir: &Path, what: &str) {
    let o = Command::new(cmd)
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap_or_else(|e| panic!("{cmd} runs: {e}"));
    assert!(o.status.success(), "{what}: {cmd} {args:?}: {}", stderr(&o));
}

/// One generation: the robot file at `robot` (written there, its `name` line `name`),
/// output into `out` with the extra flags `flags`, then `NAME.c` compiled as C99 with the
/// output directory on the include path and `NAME.h` included from C++.
fn generate_and_compile(robot: &Path, name: &str, out: &Path, flags: &[&str], scratch: &Path) {
    std::fs::create_dir_all(robot.parent().expect("a parent")).expect("robot directory");
    std::fs::write(robot, robot_text(name)).expect("robot file");
    let mut args: Vec<OsString> = ["generate", "--lang", "c", "--robot"]
        .map(OsString::from)
        .to_vec();
    args.push(robot.into());
    args.push("--out".into());
    args.push(out.into());
    args.extend(flags.iter().map(OsString::from));
    let o = pgk(&args);
    assert!(o.status.success(), "{name:?}: {}", stderr(&o));
    let file = flags
        .iter()
        .position(|f| *f == "--name")
        .map_or("pgk_robot", |i| flags[i + 1]);
    let header = std::fs::read_to_string(out.join(format!("{file}.h"))).expect("the header");
    assert!(header.contains("robot \""), "the header names the robot");
    let object = scratch.join(format!("{file}.o"));
    let object = object.to_str().expect("a UTF-8 scratch path");
    let c = format!("{file}.c");
    succeeds(
        "cc",
        &[
            "-std=c99",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-pedantic",
            "-I.",
            "-c",
            &c,
            "-o",
            object,
        ],
        out,
        name,
    );
    let cpp = scratch.join("includes_the_header.cpp");
    std::fs::write(
        &cpp,
        format!("#include \"{file}.h\"\n#include <cmath>\nint main() {{ return 0; }}\n"),
    )
    .expect("write");
    let include = format!("-I{}", out.to_str().expect("a UTF-8 output path"));
    succeeds(
        "c++",
        &[
            "-Wall",
            "-Wextra",
            "-Werror",
            &include,
            "-c",
            "includes_the_header.cpp",
            "-o",
            "includes_the_header.o",
        ],
        scratch,
        name,
    );
}

/// Every sequence with a meaning in a C comment or C source that a robot file lets a name
/// hold (TOML escapes; control characters are refused there, so they come in the path):
/// comment openers and closers, a line comment, trigraphs (`??/` is a backslash to
/// `-std=c99`), backslashes, quotes, a bidirectional override, a byte-order mark,
/// non-ASCII.
const HOSTILE_NAME: &str =
    r#"n/*m*/ /*/ */* // ??/ ??= ??' \\ \" ' \u202e \ufeff \u2028 µ-robot é ??/"#;

#[test]
fn hostile_paths_and_names_compile_as_c_and_cpp() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let root = tmp.path();
    let scratch = root.join("scratch");
    std::fs::create_dir(&scratch).expect("scratch");
    // A path with a comment opener and closer, a line comment, a trigraph, backslashes,
    // quotes, CR, ESC, a bidirectional override and non-ASCII, given with `//` in it.
    let dirs = [
        "*",
        "q??",
        " back\\slash",
        "\r cr",
        "\u{1b} esc",
        "µ \u{202e} bidi",
        "\"quo'te\\",
    ];
    let robot = dirs.iter().fold(root.to_owned(), |p, d| p.join(d));
    std::fs::create_dir_all(&robot).expect("dirs");
    let typed = format!(
        "{}/*//q??/{}/robot.toml",
        root.display(),
        dirs[2..].join("/")
    );
    assert_eq!(
        std::fs::canonicalize(&robot).expect("exists"),
        std::fs::canonicalize(Path::new(&typed).parent().expect("a parent"))
            .expect("the same directory")
    );
    let out = root.join("out */ ??/ /*").join("c \\");
    generate_and_compile(Path::new(&typed), HOSTILE_NAME, &out, &[], &scratch);
    // Non-UTF-8 bytes in the path (shown lossily) and a name ending in a backslash, in
    // single precision with another file name and prefix.
    let bytes = root.join(OsString::from_vec(b"bytes \xff\xfe ??/".to_vec()));
    generate_and_compile(
        &bytes.join("r.toml"),
        r"ends in a backslash \\",
        &root.join("f32"),
        &["--scalar", "f32", "--name", "Robot_2", "--prefix", "r2_"],
        &scratch,
    );
}

/// Exits 1 with exactly one line on stderr, `error: …`, holding each of `wanted`.
fn assert_refused(args: &[&str], wanted: &[&str]) {
    let o = pgk(args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{args:?}: {err:?}");
    assert_eq!(err.lines().count(), 1, "{args:?}: not one line: {err:?}");
    assert!(err.starts_with("error: "), "{err:?}");
    assert!(!err.contains("panicked"), "{err:?}");
    for w in wanted {
        assert!(err.contains(w), "{args:?}: {err:?} lacks {w:?}");
    }
}

#[test]
fn names_that_would_break_the_c_are_refused() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let robot = concat!(env!("CARGO_MANIFEST_DIR"), "/robots/default.toml");
    let out = tmp.path().join("c");
    let out = out.to_str().expect("UTF-8");
    let c = |name: &str, wanted: &[&str]| {
        let mut w = vec!["--name"];
        w.extend(wanted);
        assert_refused(
            &[
                "generate", "--lang", "c", "--robot", robot, "--out", out, "--name", name,
            ],
            &w,
        );
    };
    c(
        "math",
        &[
            "--name math: names the C standard header <math.h>, which the generated math.h would shadow; choose another name",
        ],
    );
    c("stdio", &["<stdio.h>", "C standard header"]);
    c("stdckdint", &["<stdckdint.h>"]);
    c("Math", &["<math.h>", "Math.h", "case-insensitive"]);
    c("STDLIB", &["<stdlib.h>"]);
    c("unistd", &["<unistd.h>", "POSIX"]);
    c("pthread", &["<pthread.h>"]);
    c("features", &["<features.h>"]);
    c("con", &["Windows"]);
    for keyword in ["int", "restrict", "class", "namespace", "and", "nullptr"] {
        c(keyword, &[keyword, "keyword"]);
    }
    for reserved in ["_Robot", "_robot", "__robot", "pgk__robot"] {
        c(reserved, &[reserved, "reserve"]);
    }
    for not_identifier in ["", "1robot", "pgk-robot", "a b", "../x", "robot.h", "µ"] {
        c(not_identifier, &["letters, digits and `_`"]);
    }
    assert!(
        !Path::new(out).exists(),
        "nothing is written for a refused name"
    );
    for flag in ["--name", "--prefix"] {
        assert_refused(
            &[
                "generate",
                "--robot",
                robot,
                "--out",
                &format!("{out}.rs"),
                flag,
                "robot_",
            ],
            &[flag, "--lang c"],
        );
    }
}
