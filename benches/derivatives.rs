//! The derivatives of the dynamics (docs/model.md section 14) against the functions they
//! differentiate, paired: for each pair both sides run in alternating blocks over the same
//! 64 states (`benches/common/paired.rs`), and the ratio is taken block by block.
//! Inverse dynamics (`Robot::actuator_forces`) against its derivatives
//! (`Robot::inverse_dynamics_derivatives_rigid`, the same plus ∂τ/∂x, ∂τ/∂ẋ, ∂τ/∂ẍ),
//! forward dynamics (`Robot::forward_dynamics`) against
//! `Robot::forward_dynamics_derivatives`, and the generated functions alone
//! (`inverse_dynamics` against `residual_derivatives`), for the default robot (massless
//! rods) and the same with 1 kg rods; then the batched derivatives
//! (`Robot::…_derivatives_batch`, the residual's pieces over lanes) against one call per
//! state. Run: `cargo bench --bench derivatives` (about three minutes); BENCHMARKS.md has
//! the tables.

#![allow(missing_docs, clippy::unwrap_used)]

use std::hint::black_box;

use pgk_generated::{
    Convention, DynamicState, Error, LANES, Params, Robot, State, Vector6, lane_code, rpy, zxz,
};

// The shared states; the shared reference calls are for the other benches.
#[allow(dead_code)]
mod common;
use common::{Case, states};
#[path = "common/paired.rs"]
mod paired;
use paired::{paired, paired_blocks};

fn main() {
    println!(
        "| convention | rods | pair | base (ns) | derivatives (ns) | derivatives / base (median, quartiles) |"
    );
    println!("|---|---|---|---:|---:|---:|");
    let mut batched = Vec::new();
    for conv in [Convention::Rpy, Convention::Zxz] {
        let cases = states(conv);
        for rods in [false, true] {
            let mut p = Params::default();
            if rods {
                p.rod_mass = [1.0; 6];
            }
            let robot = Robot::new(p, conv).unwrap();
            let v = |a: &[f64; 6]| Vector6::from(*a);
            let taus: Vec<Vector6<f64>> = cases
                .iter()
                .map(|k| {
                    robot
                        .actuator_forces(&v(&k.x), &v(&k.xd), &v(&k.xdd), &v(&k.w))
                        .unwrap()
                })
                .collect();
            let tau_of = |k: &Case| {
                let i = (k as *const Case as usize - cases.as_ptr() as usize) / size_of::<Case>();
                taus[i]
            };
            let row = |name: &str, a: &mut dyn FnMut(&Case), b: &mut dyn FnMut(&Case)| {
                let (ta, tb, r) = paired(&cases, a, b);
                println!(
                    "| {} | {} | {name} | {ta:.0} | {tb:.0} | {:.2}× ({:.2}–{:.2}) |",
                    conv.name(),
                    if rods { "1 kg" } else { "massless" },
                    r[1],
                    r[0],
                    r[2]
                );
            };
            row(
                "actuator_forces / inverse_dynamics_derivatives_rigid",
                &mut |k| {
                    black_box(robot.actuator_forces(&v(&k.x), &v(&k.xd), &v(&k.xdd), &v(&k.w)))
                        .unwrap();
                },
                &mut |k| {
                    black_box(robot.inverse_dynamics_derivatives_rigid(
                        &v(&k.x),
                        &v(&k.xd),
                        &v(&k.xdd),
                        &v(&k.w),
                    ))
                    .unwrap();
                },
            );
            row(
                "actuator_forces / residual_derivatives (checked, no solve)",
                &mut |k| {
                    black_box(robot.actuator_forces(&v(&k.x), &v(&k.xd), &v(&k.xdd), &v(&k.w)))
                        .unwrap();
                },
                &mut |k| {
                    black_box(robot.residual_derivatives(
                        &v(&k.x),
                        &v(&k.xd),
                        &v(&k.xdd),
                        &v(&k.w),
                        &tau_of(k),
                    ))
                    .unwrap();
                },
            );
            row(
                "forward_dynamics / forward_dynamics_derivatives",
                &mut |k| {
                    let s = State {
                        x: v(&k.x),
                        xd: v(&k.xd),
                    };
                    black_box(robot.forward_dynamics(&s, &tau_of(k), &v(&k.w))).unwrap();
                },
                &mut |k| {
                    let s = State {
                        x: v(&k.x),
                        xd: v(&k.xd),
                    };
                    black_box(robot.forward_dynamics_derivatives(&s, &tau_of(k), &v(&k.w)))
                        .unwrap();
                },
            );
            let (gen_id, gen_rd) = if rods {
                (
                    [rpy::inverse_dynamics, zxz::inverse_dynamics],
                    [rpy::residual_derivatives, zxz::residual_derivatives],
                )
            } else {
                (
                    [
                        rpy::inverse_dynamics_massless_rods,
                        zxz::inverse_dynamics_massless_rods,
                    ],
                    [
                        rpy::residual_derivatives_massless_rods,
                        zxz::residual_derivatives_massless_rods,
                    ],
                )
            };
            let c = usize::from(conv == Convention::Zxz);
            row(
                "generated inverse_dynamics / residual_derivatives",
                &mut |k| {
                    let (mut q, mut j, mut w, mut fs, mut r) =
                        ([0.0; 6], [0.0; 36], [0.0; 6], [0.0; 6], [0.0; 6]);
                    gen_id[c](
                        &p, &k.x, &k.xd, &k.xdd, &k.w, &mut q, &mut j, &mut w, &mut fs, &mut r,
                    );
                    black_box((q, j, w, fs, r));
                },
                &mut |k| {
                    let t: [f64; 6] = tau_of(k).into();
                    let (mut r6, mut a, mut b, mut m, mut l, mut d) = (
                        [0.0; 6], [0.0; 36], [0.0; 36], [0.0; 36], [0.0; 36], [0.0; 36],
                    );
                    let mut r = [0.0; 6];
                    gen_rd[c](
                        &p, &k.x, &k.xd, &k.xdd, &k.w, &t, &mut r6, &mut a, &mut b, &mut m, &mut l,
                        &mut d, &mut r,
                    );
                    black_box((r6, a, b, m, l, d, r));
                },
            );

            // The batched calls against one call per state, over the same states.
            let dynamic: Vec<DynamicState> = cases
                .iter()
                .map(|k| DynamicState {
                    x: v(&k.x),
                    xd: v(&k.xd),
                    xdd: v(&k.xdd),
                    wrench: v(&k.w),
                })
                .collect();
            let motion: Vec<State> = dynamic.iter().map(|s| State { x: s.x, xd: s.xd }).collect();
            let wrenches: Vec<Vector6<f64>> = dynamic.iter().map(|s| s.wrench).collect();
            let n = cases.len();
            let mut inv = vec![Err(Error::NonFiniteResult); n];
            let mut fwd = vec![Err(Error::NonFiniteResult); n];
            let mut batch_row =
                |name: &str, batch: &mut dyn FnMut(), per_call: &mut dyn FnMut()| {
                    let (tb, tp, r) = paired_blocks(batch, per_call);
                    batched.push(format!(
                        "| {} | {} | {name} | {tp:.0} | {tb:.0} | {:.2}× ({:.2}–{:.2}) |",
                        conv.name(),
                        if rods { "1 kg" } else { "massless" },
                        r[1],
                        r[0],
                        r[2]
                    ));
                };
            batch_row(
                "inverse_dynamics_derivatives_rigid",
                &mut || {
                    robot.inverse_dynamics_derivatives_rigid_batch(black_box(&dynamic), &mut inv);
                    assert!(inv.iter().all(Result::is_ok));
                },
                &mut || {
                    for s in &dynamic {
                        black_box(robot.inverse_dynamics_derivatives_rigid(
                            black_box(&s.x),
                            &s.xd,
                            &s.xdd,
                            &s.wrench,
                        ))
                        .unwrap();
                    }
                },
            );
            batch_row(
                "forward_dynamics_derivatives",
                &mut || {
                    robot.forward_dynamics_derivatives_batch(
                        black_box(&motion),
                        &taus,
                        &wrenches,
                        &mut fwd,
                    );
                    assert!(fwd.iter().all(Result::is_ok));
                },
                &mut || {
                    for ((s, t), w) in motion.iter().zip(&taus).zip(&wrenches) {
                        black_box(robot.forward_dynamics_derivatives(black_box(s), t, w)).unwrap();
                    }
                },
            );
        }
    }
    println!();
    println!(
        "Batched ({LANES} states a call, kernels: {:?}):",
        lane_code()
    );
    println!();
    println!(
        "| convention | rods | function | per call (ns/state) | batched (ns/state) | per call / batched (median, quartiles) |"
    );
    println!("|---|---|---|---:|---:|---:|");
    for r in &batched {
        println!("{r}");
    }
}
