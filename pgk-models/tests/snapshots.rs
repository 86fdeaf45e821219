//! Snapshot tests of generated code: the text generated for the tiny models must equal
//! the golden files in `tests/snapshots/`. Run with `UPDATE_EXPECT=1` to rewrite them, and
//! review the diff. The same files are compiled and run by `tests/generated_code.rs`.

use std::path::PathBuf;

use pgk_codegen::{Math, Options, generate};
use pgk_models::{self as models, Model};

fn options() -> Options {
    Options {
        math: Math::Std,
        header: vec!["Snapshot of a test model.".into()],
        ..Options::default()
    }
}

fn check(name: &str, model: Model) {
    let text = generate(&model.graph, &model.functions, &options()).expect("generation");
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/snapshots")
        .join(name);
    if std::env::var_os("UPDATE_EXPECT").is_some() {
        std::fs::write(&path, &text).expect("write snapshot");
        return;
    }
    let old = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        old == text,
        "generated code for {name} differs from {}; rerun with UPDATE_EXPECT=1 and review the diff\n{text}",
        path.display()
    );
}

#[test]
fn pendulum_snapshot() {
    check(
        "pendulum.rs",
        models::pendulum::model().expect("derivation"),
    );
}

#[test]
fn two_link_snapshot() {
    check(
        "two_link.rs",
        models::two_link::model().expect("derivation"),
    );
}

#[path = "sharing_model.rs"]
mod sharing_model;

#[test]
fn sharing_snapshot() {
    check("sharing.rs", sharing_model::model());
}

#[test]
fn output_is_deterministic() {
    let a = models::two_link::model().expect("derivation");
    let b = models::two_link::model().expect("derivation");
    let ta = generate(&a.graph, &a.functions, &options()).expect("generation");
    let tb = generate(&b.graph, &b.functions, &options()).expect("generation");
    assert_eq!(ta, tb);
    assert_eq!(
        ta,
        generate(&a.graph, &a.functions, &options()).expect("generation")
    );
}
