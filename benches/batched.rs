//! Batched evaluation against one call per state, in one process: for each function the
//! per-call side (the generated function, or the checked API, once per state) and the
//! batched side (`pgk_generated::{rpy,zxz}_lanes`, or `Robot::…_batch`, once per group of
//! `LANES` states) process the same 64 states (`benches/common/`) in alternating blocks,
//! and the ratio is taken block by block (`benches/common/paired.rs`); then the
//! hand-written reference against the batched side the same way. Times are per state.
//! Run: `cargo bench --bench batched [-- WORD] [-- --baseline-lanes]` (only the rows whose
//! name contains WORD; `--baseline-lanes`: the batched side takes the baseline path even
//! where the CPU has AVX2, on x86_64 the scalar code lane by lane), and with
//! `RUSTFLAGS="-C target-cpu=native"` in a target directory of its own; BENCHMARKS.md
//! ("Batched evaluation") has the tables.

#![allow(missing_docs, clippy::unwrap_used)]

use std::hint::black_box;

use pgk_generated::{
    Convention, DynamicState, Error, LANES, Lane, Params, Robot, Vector6, lane_code, lanes_sin_cos,
    rpy, rpy_lanes, with_baseline_lanes, zxz, zxz_lanes,
};
use pgk_reference::Reference;

mod common;
use common::{Case, states};
#[path = "common/paired.rs"]
#[allow(
    dead_code,
    reason = "`paired` (one call per state) is the other benches'"
)]
mod paired;
use paired::paired_blocks;

/// One group of `LANES` states in lanes: `x`, `ẋ`, `ẍ`, wrench.
type Group = [[Lane; 6]; 4];

fn groups(cases: &[Case]) -> Vec<Group> {
    cases
        .chunks_exact(LANES)
        .map(|g| {
            let col = |f: fn(&Case) -> &[f64; 6]| -> [Lane; 6] {
                core::array::from_fn(|i| Lane(core::array::from_fn(|k| f(&g[k])[i])))
            };
            [
                col(|c| &c.x),
                col(|c| &c.xd),
                col(|c| &c.xdd),
                col(|c| &c.w),
            ]
        })
        .collect()
}

/// τ of each lane from the batched terms by one unchecked nalgebra LU solve per state,
/// as `common::generated_tau` does per call.
fn lanes_tau(j: &[Lane; 36], w: &[Lane; 6], fs: &[Lane; 6]) -> [Option<Vector6<f64>>; LANES] {
    core::array::from_fn(|k| {
        let jt = nalgebra::Matrix6::from_fn(|r, c| j[6 * c + r].0[k]);
        let y = jt.lu().solve(&Vector6::from_fn(|i, _| w[i].0[k]));
        y.map(|y| y + Vector6::from_fn(|i, _| fs[i].0[k]))
    })
}

fn ratio_cell(t: (f64, f64, [f64; 3])) -> String {
    let (_, _, r) = t;
    format!("{:.2}× ({:.2}–{:.2})", r[1], r[0], r[2])
}

/// The three angles of every state of `benches/common/` (what the generated functions
/// take `sin_cos` of): `libm::sincos`, the scalar generated code's, against `std`'s (glibc's
/// on Linux) one call per angle, and against `Lane::sin_cos` (through the copy the CPU
/// gets) one call per four angles.
fn sin_cos_rows(filter: &[String]) {
    if !filter.is_empty() && !filter.iter().any(|f| "sin_cos".contains(f.as_str())) {
        return;
    }
    let angles: Vec<f64> = states(Convention::Rpy)
        .iter()
        .flat_map(|c| c.x[3..].to_vec())
        .collect();
    let lanes: Vec<Lane> = angles
        .chunks_exact(LANES)
        .map(|a| Lane(core::array::from_fn(|k| a[k])))
        .collect();
    let mut libm_side = || {
        for &a in &angles {
            black_box(libm::sincos(black_box(a)));
        }
    };
    let mut std_side = || {
        for &a in &angles {
            black_box(black_box(a).sin_cos());
        }
    };
    let mut lane_side = || {
        for &l in &lanes {
            black_box(lanes_sin_cos(black_box(l)));
        }
    };
    // Per state: three angles each.
    let per_state = |t: f64| format!("{:.1}", t);
    let std_libm = paired_blocks(&mut libm_side, &mut std_side);
    println!(
        "| – | sin_cos of 3 angles: std (glibc) / libm | {} | {} | {} | – | – |",
        per_state(std_libm.1),
        per_state(std_libm.0),
        ratio_cell(std_libm)
    );
    let libm_lanes = paired_blocks(&mut lane_side, &mut libm_side);
    println!(
        "| – | sin_cos of 3 angles: libm / Lane::sin_cos | {} | {} | {} | – | – |",
        per_state(libm_lanes.1),
        per_state(libm_lanes.0),
        ratio_cell(libm_lanes)
    );
}

fn main() {
    if std::env::args().any(|a| a == "--baseline-lanes") {
        with_baseline_lanes(run);
    } else {
        run();
    }
}

fn run() {
    // `cargo bench --bench batched -- WORD` runs only the rows whose name contains WORD.
    let filter: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with("--"))
        .collect();
    let p = Params::default();
    println!("LANES = {LANES}, batched kernels: {:?}", lane_code());
    println!(
        "| convention | function | per call (ns/state) | batched (ns/state) | per call / batched (median, quartiles) | reference (ns/state) | reference / batched (median, quartiles) |"
    );
    println!("|---|---|---:|---:|---:|---:|---:|");
    sin_cos_rows(&filter);
    for conv in [Convention::Rpy, Convention::Zxz] {
        let cases = states(conv);
        let gs = groups(&cases);
        let robot = Robot::new(p, conv).unwrap();
        let reference = Reference::new(&p, conv);
        let dynamic: Vec<DynamicState> = cases
            .iter()
            .map(|c| DynamicState {
                x: c.x.into(),
                xd: c.xd.into(),
                xdd: c.xdd.into(),
                wrench: c.w.into(),
            })
            .collect();
        let poses: Vec<Vector6<f64>> = dynamic.iter().map(|s| s.x).collect();
        let v = |a: &[f64; 6]| Vector6::from(*a);
        let z6 = || [Lane::splat(0.0); 6];
        let z36 = || [Lane::splat(0.0); 36];
        macro_rules! scalar {
            ($f:ident($($arg:expr),*)) => {
                match conv {
                    Convention::Rpy => rpy::$f($($arg),*),
                    Convention::Zxz => zxz::$f($($arg),*),
                }
            };
        }
        macro_rules! batched {
            ($f:ident($($arg:expr),*)) => {
                match conv {
                    Convention::Rpy => rpy_lanes::$f($($arg),*),
                    Convention::Zxz => zxz_lanes::$f($($arg),*),
                }
            };
        }
        let row = |name: &str,
                   per_call: &mut dyn FnMut(),
                   batch: &mut dyn FnMut(),
                   re: Option<&mut dyn FnMut()>| {
            if !filter.is_empty() && !filter.iter().any(|f| name.contains(f.as_str())) {
                return;
            }
            let speedup = paired_blocks(batch, per_call);
            let (re_t, re_cell) = match re {
                Some(re) => {
                    let r = paired_blocks(batch, re);
                    (format!("{:.0}", r.1), ratio_cell(r))
                }
                None => ("–".into(), "–".into()),
            };
            println!(
                "| {} | {name} | {:.0} | {:.0} | {} | {re_t} | {re_cell} |",
                conv.name(),
                speedup.1,
                speedup.0,
                ratio_cell(speedup),
            );
        };

        // The generated functions, raw.
        row(
            "actuator_positions",
            &mut || {
                for k in &cases {
                    let (mut q, mut r) = ([0.0; 6], [0.0; 6]);
                    scalar!(actuator_positions(&p, black_box(&k.x), &mut q, &mut r));
                    black_box((q, r));
                }
            },
            &mut || {
                for g in &gs {
                    let (mut q, mut r) = (z6(), z6());
                    batched!(actuator_positions(&p, black_box(&g[0]), &mut q, &mut r));
                    black_box((q, r));
                }
            },
            Some(&mut || {
                for k in &cases {
                    black_box(reference.actuator_positions(&v(black_box(&k.x)))).ok();
                }
            }),
        );
        row(
            "actuator_accelerations",
            &mut || {
                for k in &cases {
                    let (mut q, mut r) = ([0.0; 6], [0.0; 6]);
                    scalar!(actuator_accelerations(
                        &p,
                        black_box(&k.x),
                        &k.xd,
                        &k.xdd,
                        &mut q,
                        &mut r
                    ));
                    black_box((q, r));
                }
            },
            &mut || {
                for g in &gs {
                    let (mut q, mut r) = (z6(), z6());
                    batched!(actuator_accelerations(
                        &p,
                        black_box(&g[0]),
                        &g[1],
                        &g[2],
                        &mut q,
                        &mut r
                    ));
                    black_box((q, r));
                }
            },
            None,
        );
        row(
            "mass_matrix",
            &mut || {
                for k in &cases {
                    let (mut m, mut r) = ([0.0; 36], [0.0; 6]);
                    scalar!(mass_matrix(&p, black_box(&k.x), &mut m, &mut r));
                    black_box((m, r));
                }
            },
            &mut || {
                for g in &gs {
                    let (mut m, mut r) = (z36(), z6());
                    batched!(mass_matrix(&p, black_box(&g[0]), &mut m, &mut r));
                    black_box((m, r));
                }
            },
            Some(&mut || {
                for k in &cases {
                    black_box(reference.mass_matrix(&v(black_box(&k.x)))).ok();
                }
            }),
        );
        row(
            "generalized_forces",
            &mut || {
                for k in &cases {
                    let (mut q, mut r) = ([0.0; 6], [0.0; 6]);
                    scalar!(generalized_forces(
                        &p,
                        black_box(&k.x),
                        &k.xd,
                        &k.xdd,
                        &k.w,
                        &mut q,
                        &mut r
                    ));
                    black_box((q, r));
                }
            },
            &mut || {
                for g in &gs {
                    let (mut q, mut r) = (z6(), z6());
                    batched!(generalized_forces(
                        &p,
                        black_box(&g[0]),
                        &g[1],
                        &g[2],
                        &g[3],
                        &mut q,
                        &mut r
                    ));
                    black_box((q, r));
                }
            },
            Some(&mut || {
                for k in &cases {
                    black_box(reference.generalized_forces(
                        &v(black_box(&k.x)),
                        &v(&k.xd),
                        &v(&k.xdd),
                        &v(&k.w),
                    ))
                    .ok();
                }
            }),
        );
        row(
            "inverse_dynamics (terms)",
            &mut || {
                for k in &cases {
                    let (mut q, mut j, mut w, mut fs, mut r) =
                        ([0.0; 6], [0.0; 36], [0.0; 6], [0.0; 6], [0.0; 6]);
                    scalar!(inverse_dynamics(
                        &p,
                        black_box(&k.x),
                        &k.xd,
                        &k.xdd,
                        &k.w,
                        &mut q,
                        &mut j,
                        &mut w,
                        &mut fs,
                        &mut r
                    ));
                    black_box((q, j, w, fs, r));
                }
            },
            &mut || {
                for g in &gs {
                    let (mut q, mut j, mut w, mut fs, mut r) = (z6(), z36(), z6(), z6(), z6());
                    batched!(inverse_dynamics(
                        &p,
                        black_box(&g[0]),
                        &g[1],
                        &g[2],
                        &g[3],
                        &mut q,
                        &mut j,
                        &mut w,
                        &mut fs,
                        &mut r
                    ));
                    black_box((q, j, w, fs, r));
                }
            },
            None,
        );
        row(
            "actuator_forces (terms + LU)",
            &mut || {
                for k in &cases {
                    black_box(common::generated_tau(&p, conv, k));
                }
            },
            &mut || {
                for g in &gs {
                    let (mut q, mut j, mut w, mut fs, mut r) = (z6(), z36(), z6(), z6(), z6());
                    batched!(inverse_dynamics(
                        &p,
                        black_box(&g[0]),
                        &g[1],
                        &g[2],
                        &g[3],
                        &mut q,
                        &mut j,
                        &mut w,
                        &mut fs,
                        &mut r
                    ));
                    black_box((lanes_tau(&j, &w, &fs), r));
                }
            },
            Some(&mut || {
                for k in &cases {
                    black_box(reference.actuator_forces(
                        &v(black_box(&k.x)),
                        &v(&k.xd),
                        &v(&k.xdd),
                        &v(&k.w),
                    ))
                    .ok();
                }
            }),
        );

        // The checked API; both sides store every state's result in a slice, as a caller
        // keeping the results does.
        let n = cases.len();
        let (mut m_out, mut m_one) = (
            vec![Err(Error::NonFiniteResult); n],
            vec![Err(Error::NonFiniteResult); n],
        );
        let (mut v_out, mut v_one) = (
            vec![Err(Error::NonFiniteResult); n],
            vec![Err(Error::NonFiniteResult); n],
        );
        let (mut f_out, mut f_one) = (
            vec![Err(Error::NonFiniteResult); n],
            vec![Err(Error::NonFiniteResult); n],
        );
        let (mut e_out, mut e_one) = (
            vec![Err(Error::NonFiniteResult); n],
            vec![Err(Error::NonFiniteResult); n],
        );
        row(
            "API mass_matrix",
            &mut || {
                for (x, o) in poses.iter().zip(&mut m_one) {
                    *o = robot.mass_matrix(black_box(x));
                }
                black_box(&m_one);
            },
            &mut || {
                robot.mass_matrix_batch(black_box(&poses), &mut m_out);
                black_box(&m_out);
            },
            Some(&mut || {
                for x in &poses {
                    black_box(reference.mass_matrix(black_box(x))).ok();
                }
            }),
        );
        row(
            "API generalized_forces",
            &mut || {
                for (s, o) in dynamic.iter().zip(&mut v_one) {
                    *o = robot.generalized_forces(black_box(&s.x), &s.xd, &s.xdd, &s.wrench);
                }
                black_box(&v_one);
            },
            &mut || {
                robot.generalized_forces_batch(black_box(&dynamic), &mut v_out);
                black_box(&v_out);
            },
            Some(&mut || {
                for s in &dynamic {
                    black_box(reference.generalized_forces(
                        black_box(&s.x),
                        &s.xd,
                        &s.xdd,
                        &s.wrench,
                    ))
                    .ok();
                }
            }),
        );
        row(
            "API actuator_forces",
            &mut || {
                for (s, o) in dynamic.iter().zip(&mut f_one) {
                    *o = robot.actuator_forces(black_box(&s.x), &s.xd, &s.xdd, &s.wrench);
                }
                black_box(&f_one);
            },
            &mut || {
                robot.actuator_forces_batch(black_box(&dynamic), &mut f_out);
                black_box(&f_out);
            },
            Some(&mut || {
                for s in &dynamic {
                    black_box(reference.actuator_forces(black_box(&s.x), &s.xd, &s.xdd, &s.wrench))
                        .ok();
                }
            }),
        );
        row(
            "API evaluation (q, q̇, q̈, forces)",
            &mut || {
                for (s, o) in dynamic.iter().zip(&mut e_one) {
                    *o = robot.evaluation(black_box(s));
                }
                black_box(&e_one);
            },
            &mut || {
                robot.evaluation_batch(black_box(&dynamic), &mut e_out);
                black_box(&e_out);
            },
            None,
        );
    }
}
