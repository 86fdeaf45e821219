//! pgk's generated C against its generated Rust in one process: for each function, the
//! Rust (`pgk_generated::rpy`, `rpy_default`) and the C (pgk-cbench's FFI wrappers over the
//! same derivation's C, compiled by the `cc` crate) run in alternating blocks over the same
//! 64 states as `benches/ratios.rs` (`benches/common/`), and the ratio C / Rust is taken
//! block by block. Prints the compilers and flags, then the table of BENCHMARKS.md
//! ("C against Rust"). Run: `cargo bench -p pgk-cbench`.

#![allow(missing_docs, clippy::unwrap_used)]

use std::hint::black_box;

use pgk_cbench::{CParams, build_info, folded, parametric};
use pgk_generated::{Convention, Params, rpy, rpy_default};

#[path = "../../common/mod.rs"]
#[allow(dead_code, reason = "generated_tau is the root benches'")]
mod common;
use common::{Case, states};
#[path = "../../common/paired.rs"]
mod paired;
use paired::paired;

fn main() {
    println!("C: {} ({})", build_info::C_COMPILER, build_info::C_FLAGS);
    println!("Rust: {} ({})", build_info::RUSTC, build_info::RUST_FLAGS);
    println!();
    println!("| robot | function | Rust (ns) | C (ns) | C / Rust (median, quartiles) |");
    println!("|---|---|---:|---:|---:|");
    let p = Params::default();
    let cp = CParams::from(&p);
    let cases = states(Convention::Rpy);
    let row = |robot: &str, name: &str, rust: &mut dyn FnMut(&Case), c: &mut dyn FnMut(&Case)| {
        let (tr, tc, r) = paired(&cases, rust, c);
        println!(
            "| {robot} | {name} | {tr:.0} | {tc:.0} | {:.2}× ({:.2}–{:.2}) |",
            r[1], r[0], r[2]
        );
    };
    row(
        "parametric",
        "actuator_positions",
        &mut |k| {
            let mut o = ([0.0; 6], [0.0; 6]);
            rpy::actuator_positions(&p, &k.x, &mut o.0, &mut o.1);
            black_box(o);
        },
        &mut |k| {
            let mut o = ([0.0; 6], [0.0; 6]);
            parametric::actuator_positions(&cp, &k.x, &mut o.0, &mut o.1);
            black_box(o);
        },
    );
    row(
        "parametric",
        "mass_matrix",
        &mut |k| {
            let mut o = ([0.0; 36], [0.0; 6]);
            rpy::mass_matrix(&p, &k.x, &mut o.0, &mut o.1);
            black_box(o);
        },
        &mut |k| {
            let mut o = ([0.0; 36], [0.0; 6]);
            parametric::mass_matrix(&cp, &k.x, &mut o.0, &mut o.1);
            black_box(o);
        },
    );
    row(
        "parametric",
        "generalized_forces",
        &mut |k| {
            let mut o = ([0.0; 6], [0.0; 6]);
            rpy::generalized_forces(&p, &k.x, &k.xd, &k.xdd, &k.w, &mut o.0, &mut o.1);
            black_box(o);
        },
        &mut |k| {
            let mut o = ([0.0; 6], [0.0; 6]);
            parametric::generalized_forces(&cp, &k.x, &k.xd, &k.xdd, &k.w, &mut o.0, &mut o.1);
            black_box(o);
        },
    );
    row(
        "parametric",
        "inverse_dynamics",
        &mut |k| {
            let mut o = ([0.0; 6], [0.0; 36], [0.0; 6], [0.0; 6], [0.0; 6]);
            rpy::inverse_dynamics(
                &p, &k.x, &k.xd, &k.xdd, &k.w, &mut o.0, &mut o.1, &mut o.2, &mut o.3, &mut o.4,
            );
            black_box(o);
        },
        &mut |k| {
            let mut o = ([0.0; 6], [0.0; 36], [0.0; 6], [0.0; 6], [0.0; 6]);
            parametric::inverse_dynamics(
                &cp, &k.x, &k.xd, &k.xdd, &k.w, &mut o.0, &mut o.1, &mut o.2, &mut o.3, &mut o.4,
            );
            black_box(o);
        },
    );
    row(
        "default (folded)",
        "actuator_positions",
        &mut |k| {
            let mut o = ([0.0; 6], [0.0; 6]);
            rpy_default::actuator_positions(&k.x, &mut o.0, &mut o.1);
            black_box(o);
        },
        &mut |k| {
            let mut o = ([0.0; 6], [0.0; 6]);
            folded::actuator_positions(&k.x, &mut o.0, &mut o.1);
            black_box(o);
        },
    );
    row(
        "default (folded)",
        "mass_matrix",
        &mut |k| {
            let mut o = ([0.0; 36], [0.0; 6]);
            rpy_default::mass_matrix(&k.x, &mut o.0, &mut o.1);
            black_box(o);
        },
        &mut |k| {
            let mut o = ([0.0; 36], [0.0; 6]);
            folded::mass_matrix(&k.x, &mut o.0, &mut o.1);
            black_box(o);
        },
    );
    row(
        "default (folded)",
        "generalized_forces",
        &mut |k| {
            let mut o = ([0.0; 6], [0.0; 6]);
            rpy_default::generalized_forces(&k.x, &k.xd, &k.xdd, &k.w, &mut o.0, &mut o.1);
            black_box(o);
        },
        &mut |k| {
            let mut o = ([0.0; 6], [0.0; 6]);
            folded::generalized_forces(&k.x, &k.xd, &k.xdd, &k.w, &mut o.0, &mut o.1);
            black_box(o);
        },
    );
    row(
        "default (folded)",
        "inverse_dynamics",
        &mut |k| {
            let mut o = ([0.0; 6], [0.0; 36], [0.0; 6], [0.0; 6], [0.0; 6]);
            rpy_default::inverse_dynamics(
                &k.x, &k.xd, &k.xdd, &k.w, &mut o.0, &mut o.1, &mut o.2, &mut o.3, &mut o.4,
            );
            black_box(o);
        },
        &mut |k| {
            let mut o = ([0.0; 6], [0.0; 36], [0.0; 6], [0.0; 6], [0.0; 6]);
            folded::inverse_dynamics(
                &k.x, &k.xd, &k.xdd, &k.w, &mut o.0, &mut o.1, &mut o.2, &mut o.3, &mut o.4,
            );
            black_box(o);
        },
    );
}
