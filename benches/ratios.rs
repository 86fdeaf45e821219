//! Paired speed ratios, robust to a shared and noisy machine: for each function, the
//! generated code (and the checked API) and the reference run in alternating blocks over
//! the same 64 states, and the ratio is taken block by block, so a change of clock speed
//! or a neighbour's load hits both sides of each ratio alike. Reported: the median
//! ratio with its quartiles, and median times per call. Run: `cargo bench --bench
//! ratios` (about a minute); BENCHMARKS.md has the table.

#![allow(missing_docs, clippy::unwrap_used)]

use std::hint::black_box;

use pgk_generated::{Convention, Params, Robot, Vector6, rpy, zxz};
use pgk_reference::Reference;

mod common;
use common::{Case, states};
#[path = "common/paired.rs"]
mod paired;
use paired::paired;

fn main() {
    let p = Params::default();
    println!(
        "| convention | function | generated (ns) | checked API (ns) | reference (ns) | reference / generated (median, quartiles) | reference / API (median, quartiles) |"
    );
    println!("|---|---|---:|---:|---:|---:|---:|");
    for conv in [Convention::Rpy, Convention::Zxz] {
        let cases = states(conv);
        let robot = Robot::new(p, conv).unwrap();
        let reference = Reference::new(&p, conv);
        let v = |a: &[f64; 6]| Vector6::from(*a);
        macro_rules! gen_call {
            ($f:ident($($arg:expr),*) -> $n:literal) => {{
                let mut o = [0.0; $n];
                let mut r = [0.0; 6];
                match conv {
                    Convention::Rpy => rpy::$f(&p, $($arg,)* &mut o, &mut r),
                    Convention::Zxz => zxz::$f(&p, $($arg,)* &mut o, &mut r),
                }
                black_box((o, r));
            }};
        }
        let row = |name: &str,
                   g: &mut dyn FnMut(&Case),
                   api: &mut dyn FnMut(&Case),
                   re: &mut dyn FnMut(&Case)| {
            let (tg, tr1, rg) = paired(&cases, g, re);
            let (ta, tr2, ra) = paired(&cases, api, re);
            println!(
                "| {} | {name} | {tg:.0} | {ta:.0} | {:.0} | {:.2}× ({:.2}–{:.2}) | {:.2}× ({:.2}–{:.2}) |",
                conv.name(),
                0.5 * (tr1 + tr2),
                rg[1],
                rg[0],
                rg[2],
                ra[1],
                ra[0],
                ra[2]
            );
        };
        row(
            "inverse_kinematics",
            &mut |k| gen_call!(actuator_positions(&k.x) -> 6),
            &mut |k| {
                black_box(robot.actuator_positions(&v(&k.x))).ok();
            },
            &mut |k| {
                black_box(reference.actuator_positions(&v(&k.x))).ok();
            },
        );
        row(
            "inverse_jacobian",
            &mut |k| gen_call!(inverse_jacobian(&k.x) -> 36),
            &mut |k| {
                black_box(robot.inverse_jacobian(&v(&k.x))).ok();
            },
            &mut |k| {
                black_box(reference.inverse_jacobian(&v(&k.x))).ok();
            },
        );
        row(
            "mass_matrix",
            &mut |k| gen_call!(mass_matrix(&k.x) -> 36),
            &mut |k| {
                black_box(robot.mass_matrix(&v(&k.x))).ok();
            },
            &mut |k| {
                black_box(reference.mass_matrix(&v(&k.x))).ok();
            },
        );
        row(
            "coriolis_vector",
            &mut |k| gen_call!(coriolis_vector(&k.x, &k.xd) -> 6),
            &mut |k| {
                black_box(robot.coriolis_vector(&v(&k.x), &v(&k.xd))).ok();
            },
            &mut |k| {
                black_box(reference.coriolis_vector(&v(&k.x), &v(&k.xd))).ok();
            },
        );
        row(
            "gravity",
            &mut |k| gen_call!(gravity(&k.x) -> 6),
            &mut |k| {
                black_box(robot.gravity(&v(&k.x))).ok();
            },
            &mut |k| {
                black_box(reference.gravity(&v(&k.x))).ok();
            },
        );
        row(
            "generalized_forces",
            &mut |k| gen_call!(generalized_forces(&k.x, &k.xd, &k.xdd, &k.w) -> 6),
            &mut |k| {
                black_box(robot.generalized_forces(&v(&k.x), &v(&k.xd), &v(&k.xdd), &v(&k.w))).ok();
            },
            &mut |k| {
                black_box(reference.generalized_forces(&v(&k.x), &v(&k.xd), &v(&k.xdd), &v(&k.w)))
                    .ok();
            },
        );
        row(
            "actuator_forces",
            &mut |k| {
                black_box(common::generated_tau(&p, conv, k));
            },
            &mut |k| {
                black_box(robot.actuator_forces(&v(&k.x), &v(&k.xd), &v(&k.xdd), &v(&k.w))).ok();
            },
            &mut |k| {
                black_box(reference.actuator_forces(&v(&k.x), &v(&k.xd), &v(&k.xdd), &v(&k.w)))
                    .ok();
            },
        );
    }
}
