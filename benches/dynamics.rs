//! Generated code against the hand-written reference, function by function, on one
//! fixed set of reachable states, in one run (the machine is shared: only ratios within a
//! run mean anything). Run: `cargo bench --bench dynamics`; BENCHMARKS.md has the table.
//!
//! Three implementations per function:
//! - `generated`: the raw generated function (`pgk_generated::rpy::…`), flat arrays in
//!   and out, no checks; what a controller embeds.
//! - `api`: the checked `pgk_generated::Robot` call (input checks, reach check, nalgebra
//!   types); what a Rust user calls.
//! - `reference`: the hand-written nalgebra reference (`pgk_reference`), which also checks
//!   reachability.

#![allow(missing_docs, clippy::unwrap_used)]

use std::hint::black_box;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use pgk_generated::{Convention, Params, Robot, Vector6, rpy, rpy_default, zxz};
use pgk_reference::Reference;

mod common;
use common::states;

fn bench(c: &mut Criterion) {
    let p = Params::default();
    for conv in [Convention::Rpy, Convention::Zxz] {
        let cases = states(conv);
        let robot = Robot::new(p, conv).unwrap();
        let reference = Reference::new(&p, conv);
        let v = |a: &[f64; 6]| Vector6::from(*a);
        let mut group = c.benchmark_group(conv.name());

        macro_rules! raw {
            ($name:literal, |$k:ident| $body:expr) => {
                group.bench_function(BenchmarkId::new($name, "generated"), |b| {
                    b.iter(|| {
                        for $k in &cases {
                            black_box($body);
                        }
                    })
                });
            };
        }
        macro_rules! checked {
            ($name:literal, $who:literal, |$k:ident| $body:expr) => {
                group.bench_function(BenchmarkId::new($name, $who), |b| {
                    b.iter(|| {
                        for $k in &cases {
                            black_box($body.unwrap());
                        }
                    })
                });
            };
        }

        // The raw generated functions of one convention's module.
        macro_rules! raw_all {
            ($m:ident) => {
                raw!("inverse_kinematics", |k| {
                    let (mut q, mut r) = ([0.0; 6], [0.0; 6]);
                    $m::actuator_positions(&p, black_box(&k.x), &mut q, &mut r);
                    (q, r)
                });
                raw!("inverse_jacobian", |k| {
                    let (mut l, mut r) = ([0.0; 36], [0.0; 6]);
                    $m::inverse_jacobian(&p, black_box(&k.x), &mut l, &mut r);
                    (l, r)
                });
                raw!("mass_matrix", |k| {
                    let (mut m, mut r) = ([0.0; 36], [0.0; 6]);
                    $m::mass_matrix(&p, black_box(&k.x), &mut m, &mut r);
                    (m, r)
                });
                raw!("coriolis_vector", |k| {
                    let (mut o, mut r) = ([0.0; 6], [0.0; 6]);
                    $m::coriolis_vector(&p, black_box(&k.x), &k.xd, &mut o, &mut r);
                    (o, r)
                });
                raw!("coriolis_matrix", |k| {
                    let (mut o, mut r) = ([0.0; 36], [0.0; 6]);
                    $m::coriolis_matrix(&p, black_box(&k.x), &k.xd, &mut o, &mut r);
                    (o, r)
                });
                raw!("gravity", |k| {
                    let (mut o, mut r) = ([0.0; 6], [0.0; 6]);
                    $m::gravity(&p, black_box(&k.x), &mut o, &mut r);
                    (o, r)
                });
                raw!("generalized_forces", |k| {
                    let (mut o, mut r) = ([0.0; 6], [0.0; 6]);
                    $m::generalized_forces(
                        &p,
                        black_box(&k.x),
                        &k.xd,
                        &k.xdd,
                        &k.w,
                        &mut o,
                        &mut r,
                    );
                    (o, r)
                });
                raw!("actuator_forces", |k| common::generated_tau(&p, conv, k));
            };
        }

        match conv {
            Convention::Rpy => {
                raw_all!(rpy);
                // The specialised build, the default robot's numbers folded in.
                group.bench_function(BenchmarkId::new("mass_matrix", "specialised"), |b| {
                    b.iter(|| {
                        for k in &cases {
                            let (mut m, mut r) = ([0.0; 36], [0.0; 6]);
                            rpy_default::mass_matrix(black_box(&k.x), &mut m, &mut r);
                            black_box((m, r));
                        }
                    })
                });
                group.bench_function(BenchmarkId::new("generalized_forces", "specialised"), |b| {
                    b.iter(|| {
                        for k in &cases {
                            let (mut o, mut r) = ([0.0; 6], [0.0; 6]);
                            rpy_default::generalized_forces(
                                black_box(&k.x),
                                &k.xd,
                                &k.xdd,
                                &k.w,
                                &mut o,
                                &mut r,
                            );
                            black_box((o, r));
                        }
                    })
                });
                group.bench_function(BenchmarkId::new("inverse_jacobian", "specialised"), |b| {
                    b.iter(|| {
                        for k in &cases {
                            let (mut l, mut r) = ([0.0; 36], [0.0; 6]);
                            rpy_default::inverse_jacobian(black_box(&k.x), &mut l, &mut r);
                            black_box((l, r));
                        }
                    })
                });
            }
            Convention::Zxz => {
                raw_all!(zxz);
            }
        }

        checked!("inverse_kinematics", "api", |k| robot
            .actuator_positions(&v(black_box(&k.x))));
        checked!("inverse_kinematics", "reference", |k| reference
            .actuator_positions(&v(black_box(&k.x))));
        checked!("inverse_jacobian", "api", |k| robot
            .inverse_jacobian(&v(black_box(&k.x))));
        checked!("inverse_jacobian", "reference", |k| reference
            .inverse_jacobian(&v(black_box(&k.x))));
        checked!("mass_matrix", "api", |k| robot
            .mass_matrix(&v(black_box(&k.x))));
        checked!("mass_matrix", "reference", |k| reference
            .mass_matrix(&v(black_box(&k.x))));
        checked!("coriolis_vector", "api", |k| robot
            .coriolis_vector(&v(black_box(&k.x)), &v(&k.xd)));
        checked!("coriolis_vector", "reference", |k| reference
            .coriolis_vector(&v(black_box(&k.x)), &v(&k.xd)));
        checked!("gravity", "api", |k| robot.gravity(&v(black_box(&k.x))));
        checked!("gravity", "reference", |k| reference
            .gravity(&v(black_box(&k.x))));
        checked!("generalized_forces", "api", |k| robot.generalized_forces(
            &v(black_box(&k.x)),
            &v(&k.xd),
            &v(&k.xdd),
            &v(&k.w)
        ));
        checked!("generalized_forces", "reference", |k| reference
            .generalized_forces(
                &v(black_box(&k.x)),
                &v(&k.xd),
                &v(&k.xdd),
                &v(&k.w)
            ));
        checked!("actuator_forces", "api", |k| robot.actuator_forces(
            &v(black_box(&k.x)),
            &v(&k.xd),
            &v(&k.xdd),
            &v(&k.w)
        ));
        checked!("actuator_forces", "reference", |k| reference
            .actuator_forces(
                &v(black_box(&k.x)),
                &v(&k.xd),
                &v(&k.xdd),
                &v(&k.w)
            ));
        group.finish();
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2))
        .sample_size(30);
    targets = bench
}
criterion_main!(benches);
