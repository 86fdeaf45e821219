//! What reaches the C backend's output from its caller: the text of comments (header
//! lines, function and output documentation), escaped wherever it would mean something to
//! a C or C++ compiler, so that any text compiles with `-Wall -Wextra -Werror -pedantic`;
//! the header name and the prefix, refused when the files or the names they make would not
//! compile or would shadow a system header; and the names of a model that C or C++ cannot
//! take.

use std::path::{Path, PathBuf};
use std::process::Command;

use pgk_codegen::{COptions, Config, Error, Function, Input, Model, Options, generate, generate_c};
use pgk_symbolic::Graph;

/// `out = [m·sin(theta) + sqrt(m)]`, documented by `doc` (the function and the output).
fn model(doc: &str) -> (Graph, Vec<Function>) {
    let mut g = Graph::new();
    let vars = ["theta", "m"].map(|n| g.symbol(n));
    let e = g.parse("m*sin(theta) + sqrt(m)").expect("parses");
    let f = Function::new("f", doc)
        .input(Input::array("v", &vars))
        .output("out", vec![e], doc);
    (g, vec![f])
}

/// A fresh directory under the system's temporary one.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("pgk-codegen-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch directory");
    dir
}

fn succeeds(cmd: &str, args: &[&str], dir: &Path) {
    let o = Command::new(cmd)
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap_or_else(|e| panic!("{cmd} runs: {e}"));
    assert!(
        o.status.success(),
        "{cmd} {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// Every sequence with a meaning inside a `/* … */` comment, to C99 (trigraphs on) or to
/// C++, or to a compiler's warnings.
const HOSTILE: [&str; 14] = [
    "opens /* a comment, closes */ one, /*/ both */*/ and /*/*/",
    "ends in a backslash \\",
    "ends in a backslash and spaces \\   ",
    "ends in a trigraph backslash ??/",
    "trigraphs ??= ??( ??/ ??) ??' ??< ??! ??> ??- ???/ in the middle",
    "a line comment // and a \"quoted\" 'string",
    "a CR\r, an LF\n, a CRLF\r\n, a NUL \0, ESC \u{1b}, DEL \u{7f}, a tab\t, a form feed \u{c}",
    "a vertical tab \u{b} and a backslash before them \\\u{b}",
    "bidirectional overrides \u{202e} \u{2066} \u{200f} and a BOM \u{feff} unpaired",
    "line and paragraph separators \u{2028} \u{2029}, a non-character \u{fffe}",
    "non-ASCII kept: µ, é, N·m, τ, 日本",
    "*/ at the start",
    "/* at the start",
    "??/",
];

#[test]
fn any_comment_text_compiles_as_c_and_cpp() {
    let dir = scratch("c-text");
    for (i, text) in HOSTILE.iter().enumerate() {
        let (g, fs) = model(text);
        let files = generate_c(
            &g,
            &fs,
            &COptions {
                header_name: "hostile".into(),
                header: vec![text.to_string(), format!("{text} and more")],
                ..COptions::default()
            },
        )
        .unwrap_or_else(|e| panic!("{text:?}: {e}"));
        let case = dir.join(format!("case{i}"));
        std::fs::create_dir_all(&case).expect("case directory");
        std::fs::write(case.join("hostile.h"), &files.header).expect("write");
        std::fs::write(case.join("hostile.c"), &files.source).expect("write");
        std::fs::write(
            case.join("main.cpp"),
            "#include \"hostile.h\"\nint main() { return 0; }\n",
        )
        .expect("write");
        let c99 = [
            "-std=c99",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-pedantic",
            "-c",
            "hostile.c",
        ];
        succeeds("cc", &c99, &case);
        succeeds(
            "c++",
            &["-Wall", "-Wextra", "-Werror", "-c", "main.cpp"],
            &case,
        );
    }
    std::fs::remove_dir_all(&dir).expect("remove scratch");
}

#[test]
fn ordinary_text_stays_readable() {
    let line = "robot \"6-PGK default\" (/home/u/robots/default.toml, C:\\robots\\x.toml) folded in; N·m, µ, // kept";
    let (g, fs) = model("Doc.");
    let files = generate_c(
        &g,
        &fs,
        &COptions {
            header: vec![line.into()],
            ..COptions::default()
        },
    )
    .expect("generates");
    assert!(
        files.header.contains(&format!(" * {line}\n")),
        "{}",
        files.header
    );
    // What has a meaning is written as its escape, in the notation Rust's Debug uses.
    let (g, fs) = model("Doc.");
    let files = generate_c(
        &g,
        &fs,
        &COptions {
            header: vec!["a/*b*/c ??/ \u{202e}\r\\".into()],
            ..COptions::default()
        },
    )
    .expect("generates");
    assert!(
        files
            .header
            .contains(" * a/\\u{2a}b*\\u{2f}c ?\\u{3f}/ \\u{202e}\\r\\u{5c}\n"),
        "{}",
        files.header
    );
}

#[test]
fn rust_comments_hold_no_bidirectional_override() {
    // rustc refuses them in comments (text_direction_codepoint_in_comment, deny by default).
    let (g, fs) = model("Doc.");
    let text = generate(
        &g,
        &fs,
        &Options {
            header: vec!["robot (/tmp/\u{202e}lmth.rs) \u{2066}x\u{feff}".into()],
            ..Options::default()
        },
    )
    .expect("generates");
    for c in ['\u{202e}', '\u{2066}', '\u{feff}'] {
        assert!(!text.contains(c), "{c:?} in {text}");
    }
    assert!(text.contains("// robot (/tmp/\\u{202e}lmth.rs) \\u{2066}x\\u{feff}\n"));
}

fn header_name_error(name: &str) -> String {
    let (g, fs) = model("Doc.");
    let options = COptions {
        header_name: name.into(),
        ..COptions::default()
    };
    match generate_c(&g, &fs, &options) {
        Err(Error::InvalidName(why)) => why,
        other => panic!("{name:?}: {other:?}"),
    }
}

#[test]
fn header_names_that_would_break_the_build_are_refused() {
    assert_eq!(
        header_name_error("math"),
        "header name `math`: names the C standard header <math.h>, which the generated math.h would shadow; choose another name"
    );
    for (name, wanted) in [
        ("stdio", "<stdio.h>"),
        ("stdbit", "<stdbit.h>"),
        ("Math", "case-insensitive"),
        ("TIME", "<time.h>"),
        ("unistd", "POSIX header <unistd.h>"),
        ("features", "system header <features.h>"),
        ("Windows", "<windows.h>"),
        ("nul", "Windows device NUL"),
        ("int", "keyword"),
        ("typename", "keyword"),
        ("xor", "keyword"),
        ("_robot", "`_ROBOT_H`"),
        ("_Robot", "reserves"),
        ("pgk__robot", "`PGK__ROBOT_H`"),
        ("", "letters, digits"),
        ("pgk-robot", "letters, digits"),
        ("../robot", "letters, digits"),
    ] {
        let why = header_name_error(name);
        assert!(why.contains(wanted), "{name:?}: {why}");
    }
    // Config::compile_c refuses as well, before writing anything.
    let dir = scratch("c-names");
    let (graph, functions) = model("Doc.");
    let m = Model { graph, functions };
    let e = Config::new()
        .out_dir(&dir)
        .compile_c(&m, "stdlib", "pgk_")
        .expect_err("refused");
    assert!(e.to_string().contains("<stdlib.h>"), "{e}");
    assert_eq!(std::fs::read_dir(&dir).expect("dir").count(), 0);
    let (h, _) = Config::new()
        .out_dir(&dir)
        .compile_c(&m, "robot_math", "pgk_")
        .expect("an ordinary name");
    assert!(h.ends_with("robot_math.h"));
    std::fs::remove_dir_all(&dir).expect("remove scratch");
}

#[test]
fn prefixes_and_the_names_they_make_are_checked() {
    let (g, fs) = model("Doc.");
    let with_prefix = |prefix: &str| {
        generate_c(
            &g,
            &fs,
            &COptions {
                prefix: prefix.into(),
                ..COptions::default()
            },
        )
    };
    for (prefix, wanted) in [
        ("_p", "begins with `_`"),
        ("a__", "`__`"),
        ("a b", "letters, digits"),
        // `pow` and the function `f` make `powf`, a function of <math.h>.
        ("pow", "`powf` is a function of <math.h>"),
    ] {
        match with_prefix(prefix) {
            Err(Error::InvalidName(why)) => assert!(why.contains(wanted), "{prefix:?}: {why}"),
            other => panic!("{prefix:?}: {other:?}"),
        }
    }
    let files = with_prefix("").expect("no prefix");
    assert!(files.header.contains("void f(const double *v"));
    assert!(with_prefix("s").is_ok());
}

#[test]
fn model_names_c_or_cpp_cannot_take_are_refused() {
    // A binding named `sin` would hide the function the body calls; a parameter `and` is
    // an operator in C++; a type made of a Rust path is no C name.
    let mut g = Graph::new();
    let x = g.symbol("x");
    let s = g.symbol("sin");
    let bound = g.parse("2*x").expect("parses");
    let e = g.parse("sin*sin(x)").expect("parses");
    let binding = Function::new("f", "")
        .input(Input::array("v", &[x]))
        .lets(&[(s, bound)])
        .output("out", vec![e], "");
    let e = g.parse("x + 1").expect("parses");
    let operator = Function::new("f", "")
        .input(Input::array("and", &[x]))
        .output("out", vec![e], "");
    let path = Function::new("f", "")
        .input(Input::fields(
            "p",
            "Params<f32>",
            vec![(pgk_codegen::FieldPath::new("x", []), x)],
        ))
        .output("out", vec![e], "");
    for (f, wanted) in [
        (binding, "`sin`"),
        (operator, "`and`"),
        (path, "type `pgk_params<f32>`"),
    ] {
        match generate_c(&g, &[f], &COptions::default()) {
            Err(Error::InvalidName(why)) => assert!(why.contains(wanted), "{why}"),
            other => panic!("{wanted}: {other:?}"),
        }
    }
}
