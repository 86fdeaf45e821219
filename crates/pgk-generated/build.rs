//! Runs the 6-PGK derivation and writes the generated Rust into OUT_DIR: one file per
//! orientation convention with every robot parameter symbolic, plus a specialised `rpy`
//! build with the default robot's numbers folded in. Set `PGK_GENERATED_DIR` to also
//! write a copy there for people to read. Errors are reported as one line and a non-zero
//! exit, never a panic.

use std::path::PathBuf;

use pgk_codegen::models::pgk::{Convention, model};
use pgk_codegen::{Options, generate, write_if_changed};

fn run() -> Result<(), String> {
    let out = PathBuf::from(std::env::var_os("OUT_DIR").ok_or("OUT_DIR is not set")?);
    let copy = std::env::var_os("PGK_GENERATED_DIR").map(PathBuf::from);
    let default_robot = pgk_params::Params::default();
    let builds = [
        (Convention::Rpy, None, "rpy"),
        (Convention::Zxz, None, "zxz"),
        (Convention::Rpy, Some(&default_robot), "rpy_default"),
    ];
    for (conv, fold, name) in builds {
        let m = model(conv, fold).map_err(|e| format!("deriving the {name} model: {e}"))?;
        let what = match fold {
            None => "all robot parameters symbolic",
            Some(_) => "the default robot's numbers (MODEL.md section 7) folded in",
        };
        let options = Options {
            header: vec![format!(
                "6-PGK dynamics, `{}` convention, {what}.",
                conv.name()
            )],
            ..Options::default()
        };
        let text = generate(&m.graph, &m.functions, &options)
            .map_err(|e| format!("generating {name}.rs: {e}"))?;
        for dir in std::iter::once(&out).chain(copy.as_ref()) {
            write_if_changed(&dir.join(format!("{name}.rs")), &text).map_err(|e| e.to_string())?;
        }
    }
    Ok(())
}

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-env-changed=PGK_GENERATED_DIR");
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
