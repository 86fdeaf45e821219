//! Generates the C of the benchmarked functions (the `rpy` convention with every parameter
//! symbolic, prefix `pgkp_`, and with the default robot folded in, prefix `pgkd_`) through
//! `pgk_codegen::Config::compile_c`, compiles it with the `cc` crate at the profile's
//! optimisation level, and records the C compiler, its flags and the Rust flags for the
//! benchmark's report. Errors are one line and a non-zero exit.
//!
//! Optionally, when `PGK_CASADI_PARAMETRIC_C` names CasADi's parametric C
//! (`benches/casadi/generate.py --parametric`, casadi_par_id.c), it compiles that file too,
//! at the same optimisation level, and sets the cfg `pgk_casadi_parametric`, which turns on
//! the crate's `casadi` module and the `casadi_parametric` bench. Without the variable
//! neither exists.

use std::fmt::Write as _;
use std::path::Path;
use std::process::Command;

use pgk_codegen::{Config, Input, Model};
use pgk_models::pgk::{Convention, model};
use pgk_params::{ELEMENTS, Element, Params};

/// The functions linked into the benchmark (the generated files hold only these).
const FUNCTIONS: [&str; 4] = [
    "actuator_positions",
    "mass_matrix",
    "generalized_forces",
    "inverse_dynamics",
];

/// `conv`'s model with `fold` folded in, reduced to [`FUNCTIONS`].
fn reduced(fold: Option<&Params>) -> Result<Model, String> {
    let mut m = model(Convention::Rpy, fold).map_err(|e| format!("deriving: {e}"))?;
    m.functions.retain(|f| FUNCTIONS.contains(&f.name.as_str()));
    if m.functions.len() != FUNCTIONS.len() {
        return Err(format!("expected the functions {FUNCTIONS:?}"));
    }
    Ok(m)
}

/// The Rust side passes the parameters as `ELEMENTS` doubles in `Element::all()`'s order;
/// that is the C struct's layout only if the struct input lists every element in that
/// order (the C struct's fields follow the input's order, each array as deep as its
/// indices; a struct of doubles has no padding). Checked here, for every function.
fn check_layout(m: &Model) -> Result<(), String> {
    for f in &m.functions {
        for input in &f.inputs {
            if let Input::Struct { fields, .. } = input {
                let same = fields.len() == ELEMENTS
                    && fields.iter().zip(Element::all()).all(|((path, _), e)| {
                        path.field == e.field.name() && path.indices.iter().copied().eq(e.indices())
                    });
                if !same {
                    return Err(format!(
                        "{}: the parameter struct is not Element::all() in order",
                        f.name
                    ));
                }
            }
        }
    }
    Ok(())
}

/// The first line of `program --version`.
fn version(program: &Path) -> String {
    Command::new(program)
        .arg("--version")
        .output()
        .ok()
        .and_then(|o| String::from_utf8(o.stdout).ok())
        .and_then(|s| s.lines().next().map(str::to_owned))
        .unwrap_or_else(|| "unknown".to_owned())
}

fn run() -> Result<(), String> {
    let out = std::env::var_os("OUT_DIR").ok_or("OUT_DIR is not set")?;
    let out = Path::new(&out);
    let parametric = reduced(None)?;
    check_layout(&parametric)?;
    let folded = reduced(Some(&Params::default()))?;
    let mut config = Config::new();
    config.header_line("6-PGK dynamics, `rpy` convention, for pgk-cbench.");
    let (_, param_c) = config
        .compile_c(&parametric, "pgk_param", "pgkp_")
        .map_err(|e| e.to_string())?;
    let (_, folded_c) = config
        .compile_c(&folded, "pgk_folded", "pgkd_")
        .map_err(|e| e.to_string())?;
    let mut build = cc::Build::new();
    build
        .file(&param_c)
        .file(&folded_c)
        .include(out)
        .std("c99")
        .warnings(true)
        .extra_warnings(true)
        .warnings_into_errors(true);
    let compiler = build.get_compiler();
    build
        .try_compile("pgk_c")
        .map_err(|e| format!("compiling the C: {e}"))?;

    let c_flags: Vec<String> = compiler
        .args()
        .iter()
        .map(|a| a.to_string_lossy().into_owned())
        .collect();
    let rustc = std::env::var_os("RUSTC").unwrap_or_else(|| "rustc".into());
    let rust_flags: Vec<String> = std::env::var("CARGO_ENCODED_RUSTFLAGS")
        .unwrap_or_default()
        .split('\x1f')
        .filter(|s| !s.is_empty())
        .map(str::to_owned)
        .collect();
    let opt = std::env::var("OPT_LEVEL").unwrap_or_default();
    let target = std::env::var("TARGET").unwrap_or_default();
    let mut info = String::new();
    let _ = writeln!(
        info,
        "/// The C compiler (`--version`, first line).\npub const C_COMPILER: &str = {:?};",
        version(compiler.path())
    );
    let _ = writeln!(
        info,
        "/// The flags the `cc` crate compiled the C with.\npub const C_FLAGS: &str = {:?};",
        c_flags.join(" ")
    );
    let _ = writeln!(
        info,
        "/// rustc (`--version`).\npub const RUSTC: &str = {:?};",
        version(Path::new(&rustc))
    );
    let _ = writeln!(
        info,
        "/// The Rust side's optimisation level, target and extra RUSTFLAGS.\npub const RUST_FLAGS: &str = {:?};",
        format!(
            "-C opt-level={opt} --target {target} RUSTFLAGS=[{}]",
            rust_flags.join(" ")
        )
    );
    pgk_codegen::write_if_changed(&out.join("build_info.rs"), &info).map_err(|e| e.to_string())
}

/// CasADi's parametric C, if `PGK_CASADI_PARAMETRIC_C` names it: compiled with the `cc`
/// crate at the profile's optimisation level (its warnings off: the file is CasADi's),
/// the cfg set, and its flags passed to the crate as `PGK_CASADI_C_FLAGS`.
fn casadi() -> Result<(), String> {
    println!("cargo::rustc-check-cfg=cfg(pgk_casadi_parametric)");
    println!("cargo::rerun-if-env-changed=PGK_CASADI_PARAMETRIC_C");
    let Some(file) = std::env::var_os("PGK_CASADI_PARAMETRIC_C") else {
        return Ok(());
    };
    let file = Path::new(&file);
    if !file.is_file() {
        return Err(format!(
            "PGK_CASADI_PARAMETRIC_C: {} is not a file",
            file.display()
        ));
    }
    println!("cargo::rerun-if-changed={}", file.display());
    let mut build = cc::Build::new();
    build.file(file).std("c99").warnings(false);
    let flags: Vec<String> = build
        .get_compiler()
        .args()
        .iter()
        .map(|a| a.to_string_lossy().into_owned())
        .collect();
    build
        .try_compile("casadi_par")
        .map_err(|e| format!("compiling {}: {e}", file.display()))?;
    println!("cargo::rustc-cfg=pgk_casadi_parametric");
    // For the bench's report.
    println!("cargo::rustc-env=PGK_CASADI_C_FLAGS={}", flags.join(" "));
    Ok(())
}

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    if let Err(e) = run().and_then(|()| casadi()) {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
