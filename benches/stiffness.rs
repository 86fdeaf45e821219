//! What the stiffness of docs/model.md section 12 adds to a run's sample, paired on a
//! shared and noisy machine: the checked evaluation of a state alone (`Robot::evaluation`,
//! what a run computes per sample) against the same evaluation followed by the sample's
//! geometry and stiffness (`PoseGeometry::of_evaluation`, `Translational::new`: the
//! deflection under the state's wrench and the smallest translational stiffness), in
//! alternating blocks over the same 64 states. Also the full 6×6 route
//! (`PoseStiffness::new`, `pgk eval`'s) for scale. Run: `cargo bench --bench stiffness`
//! (about ten seconds); BENCHMARKS.md has the table.

#![allow(missing_docs, clippy::unwrap_used)]

use std::hint::black_box;

use nalgebra::Vector3;
use pgk_generated::{Convention, DynamicState, Params, Robot, Vector6};
use pgk_sim::clearance::PoseGeometry;
use pgk_sim::stiffness::{Legs, PoseStiffness, Stiffness, Translational};

// The shared states; the shared reference calls are for the other benches.
#[allow(dead_code)]
mod common;
use common::{Case, states};
#[path = "common/paired.rs"]
mod paired;
use paired::paired;

fn main() {
    let p = Params::default();
    let cases = states(Convention::Rpy);
    let robot = Robot::new(p, Convention::Rpy).unwrap();
    let (d, s) = ([0.016; 6], Stiffness::default());
    let state = |c: &Case| DynamicState {
        x: Vector6::from(c.x),
        xd: Vector6::from(c.xd),
        xdd: Vector6::from(c.xdd),
        wrench: Vector6::from(c.w),
    };
    let mut alone = |c: &Case| {
        black_box(robot.evaluation(&state(c)).unwrap());
    };
    // The legs' constants once, as a run's tracker computes them.
    let legs = Legs::new(&p, &d, &s);
    let mut with = |c: &Case| {
        let st = state(c);
        let e = robot.evaluation(&st).unwrap();
        let g = PoseGeometry::of_evaluation(&p, &c.x, &e);
        let at = Vector3::new(c.x[0], c.x[1], c.x[2]);
        black_box(Translational::of_legs(&legs, &g, &at, &st.wrench));
    };
    let (ta, tw, r) = paired(&cases, &mut alone, &mut with);
    println!("| per sample | time (ns) | with the stiffness / alone (median, quartiles) |");
    println!("|---|---:|---:|");
    println!("| checked evaluation | {ta:.0} | |");
    println!(
        "| evaluation + geometry + stiffness (`Translational`) | {tw:.0} | {:.3}× ({:.3}–{:.3}) |",
        r[1], r[0], r[2]
    );
    let mut full = |c: &Case| {
        let st = state(c);
        let e = robot.evaluation(&st).unwrap();
        let g = PoseGeometry::of_evaluation(&p, &c.x, &e);
        let at = Vector3::new(c.x[0], c.x[1], c.x[2]);
        let k = PoseStiffness::new(&p, &d, &s, &g, &at);
        black_box((k.translation(&st.wrench), k.min_translational()));
    };
    // The stiffness alone, from geometries computed beforehand (case by case: the cases'
    // index in the pair's loop is recovered from the state).
    let geometries: Vec<(PoseGeometry, Vector6<f64>)> = cases
        .iter()
        .map(|c| {
            let e = robot.evaluation(&state(c)).unwrap();
            (
                PoseGeometry::of_evaluation(&p, &c.x, &e),
                Vector6::from(c.w),
            )
        })
        .collect();
    let index = |c: &Case| cases.iter().position(|k| k.x == c.x).unwrap();
    let mut only = |c: &Case| {
        let (g, w) = &geometries[index(c)];
        let at = Vector3::new(c.x[0], c.x[1], c.x[2]);
        black_box(Translational::of_legs(&legs, g, &at, w));
    };
    let mut lookup = |c: &Case| {
        black_box(&geometries[index(c)]);
    };
    let (tl, to, _) = paired(&cases, &mut lookup, &mut only);
    println!(
        "| stiffness alone (`Translational`, the geometry given) | {:.0} | |",
        to - tl
    );
    let (_, tf, r) = paired(&cases, &mut alone, &mut full);
    println!(
        "| evaluation + geometry + 6×6 route (`PoseStiffness`) | {tf:.0} | {:.3}× ({:.3}–{:.3}) |",
        r[1], r[0], r[2]
    );
}
