//! The regressor of identification (docs/model.md section 15, docs/identification.md
//! section 5) against the inverse dynamics, paired: each pair runs in alternating blocks
//! over the same 64 states of the default robot (`benches/common/paired.rs`), the ratio
//! taken block by block. The base regressor `W` per sample as `pgk identify` forms it
//! (`pgk_sim::identify::base_regressor_into`, one buffer reused) against `Robot::actuator_forces` is the ratio the
//! requirement bounds (at most 2×); the other rows say where `W`'s time goes: the full
//! `Robot::regressor` (6×47), and the generated `regressor_terms` alone against the
//! generated `inverse_dynamics_massless_rods` the actuator forces run for this robot; and
//! the batched `Robot::regressor_batch` against the scalar call and against
//! `Robot::actuator_forces_batch`, per state.
//! Run: `cargo bench --bench regressor` (about a minute); BENCHMARKS.md has the table.

#![allow(missing_docs, clippy::unwrap_used)]

use std::hint::black_box;

use nalgebra::DMatrix;
use pgk_generated::{Convention, DynamicState, Params, Regressor, Robot, Vector6, rpy, zxz};
use pgk_sim::identify::{base_parameters, base_regressor_into};

// The shared states; the shared reference calls are for the other benches.
#[allow(dead_code)]
mod common;
use common::{Case, states};
#[path = "common/paired.rs"]
mod paired;
use paired::{paired, paired_blocks};

fn main() {
    println!(
        "| convention | pair | first (ns) | second (ns) | second / first (median, quartiles) |"
    );
    println!("|---|---|---:|---:|---:|");
    let p = Params::default();
    for conv in [Convention::Rpy, Convention::Zxz] {
        let cases = states(conv);
        let robot = Robot::new(p, conv).unwrap();
        let center = [
            0.0,
            0.0,
            0.5,
            0.0,
            0.0,
            if conv == Convention::Zxz { 0.3 } else { 0.0 },
        ];
        let base = base_parameters(&robot, &center).unwrap();
        let v = |a: &[f64; 6]| Vector6::from(*a);
        let zero = Vector6::zeros();
        let row = |name: &str, a: &mut dyn FnMut(&Case), b: &mut dyn FnMut(&Case)| {
            let (ta, tb, r) = paired(&cases, a, b);
            println!(
                "| {} | {name} | {ta:.0} | {tb:.0} | {:.2}× ({:.2}–{:.2}) |",
                conv.name(),
                r[1],
                r[0],
                r[2]
            );
        };
        let mut forces = |k: &Case| {
            black_box(robot.actuator_forces(&v(&k.x), &v(&k.xd), &v(&k.xdd), &zero)).unwrap();
        };
        let mut w = DMatrix::zeros(6, base.len());
        row(
            "actuator_forces / base_regressor_into W (6×n_b)",
            &mut forces,
            &mut |k| {
                base_regressor_into(&robot, &base, &k.x, &k.xd, &k.xdd, &mut w).unwrap();
                black_box(&w);
            },
        );
        row(
            "actuator_forces / regressor Y (6×47)",
            &mut forces,
            &mut |k| {
                black_box(robot.regressor(&v(&k.x), &v(&k.xd), &v(&k.xdd))).unwrap();
            },
        );
        let dynamic: Vec<DynamicState> = cases
            .iter()
            .map(|k| DynamicState {
                x: v(&k.x),
                xd: v(&k.xd),
                xdd: v(&k.xdd),
                wrench: zero,
            })
            .collect();
        let mut y = Regressor::zeros();
        let mut ys: Vec<Result<Regressor, pgk_generated::Error>> =
            (0..cases.len()).map(|_| Ok(Regressor::zeros())).collect();
        let mut taus = vec![Ok(Vector6::zeros()); cases.len()];
        let (ta, tb, r) = paired_blocks(
            &mut || {
                for k in &cases {
                    black_box(robot.regressor_into(&v(&k.x), &v(&k.xd), &v(&k.xdd), &mut y))
                        .unwrap();
                }
            },
            &mut || {
                robot.regressor_batch(black_box(&dynamic), &mut ys);
                black_box(&ys);
            },
        );
        println!(
            "| {} | regressor_into / regressor_batch, per state | {ta:.0} | {tb:.0} | {:.2}× ({:.2}–{:.2}) |",
            conv.name(),
            r[1],
            r[0],
            r[2]
        );
        let (ta, tb, r) = paired_blocks(
            &mut || {
                robot.actuator_forces_batch(black_box(&dynamic), &mut taus);
                black_box(&taus);
            },
            &mut || {
                robot.regressor_batch(black_box(&dynamic), &mut ys);
                black_box(&ys);
            },
        );
        println!(
            "| {} | actuator_forces_batch / regressor_batch, per state | {ta:.0} | {tb:.0} | {:.2}× ({:.2}–{:.2}) |",
            conv.name(),
            r[1],
            r[0],
            r[2]
        );
        let c = usize::from(conv == Convention::Zxz);
        let inverse = [
            rpy::inverse_dynamics_massless_rods,
            zxz::inverse_dynamics_massless_rods,
        ];
        let terms = [rpy::regressor_terms, zxz::regressor_terms];
        let mut generated_terms = |k: &Case| {
            let (mut q, mut qd, mut j, mut yw, mut ys, mut r) = (
                [0.0; 6], [0.0; 6], [0.0; 36], [0.0; 96], [0.0; 18], [0.0; 6],
            );
            terms[c](
                &p, &k.x, &k.xd, &k.xdd, &mut q, &mut qd, &mut j, &mut yw, &mut ys, &mut r,
            );
            black_box((q, qd, j, yw, ys, r));
        };
        row(
            "actuator_forces / generated regressor_terms",
            &mut forces,
            &mut generated_terms,
        );
        row(
            "generated inverse_dynamics_massless_rods / regressor_terms",
            &mut |k| {
                let (mut q, mut j, mut w, mut fs, mut r) =
                    ([0.0; 6], [0.0; 36], [0.0; 6], [0.0; 6], [0.0; 6]);
                inverse[c](
                    &p, &k.x, &k.xd, &k.xdd, &k.w, &mut q, &mut j, &mut w, &mut fs, &mut r,
                );
                black_box((q, j, w, fs, r));
            },
            &mut generated_terms,
        );
    }
}
