//! The speed of `pgk workspace`'s scan (docs/model.md section 13) on the default robot:
//! a 2 mm grid over the default box's X and Y, in a slab of Z through the middle of the
//! workspace (the whole default box at 2 mm is beyond the grid's point limit). Reported:
//! points per second on one thread and on every thread of the pool, the time of 1e6
//! points, and, paired block by block on one thread over the same points, the checked
//! inverse kinematics (`actuator_positions_batch`) with the checked inverse Jacobian
//! (`inverse_jacobian`) alone. Run: `cargo bench --bench workspace`; BENCHMARKS.md has
//! the numbers.

#![allow(missing_docs, clippy::unwrap_used)]

use std::hint::black_box;
use std::time::Instant;

use pgk_generated::{Convention, Robot, Vector6};
use pgk_sim::robot_file::RobotDescription;
use pgk_sim::workspace::{CHUNK, Field, Workspace, WorkspaceGrid};

/// Blocks per side of the paired timing.
const BLOCKS: usize = 40;

fn main() {
    let d = RobotDescription::default_robot();
    let p = d.design.params();
    let step = 0.002;
    let full = WorkspaceGrid::default_bounds(&p, Convention::Rpy, [0.0; 3], step).unwrap();
    let cells = |b: [f64; 2]| ((b[1] - b[0]) / step).round() as u64;
    println!(
        "default box at 2 mm: {:?} m, {} points",
        full,
        cells(full[0]) * cells(full[1]) * cells(full[2])
    );
    let mut bounds = full;
    bounds[2] = [0.292, 0.3];
    let grid = WorkspaceGrid {
        orientation: [0.0; 3],
        bounds,
        step,
    };
    let flag = |f: Field| f.flag().to_owned();
    let w = Workspace::new(
        &p,
        Convention::Rpy,
        &d.envelopes,
        &d.stiffness,
        &grid,
        0.0,
        &flag,
    )
    .unwrap();
    let n = w.len();
    println!("grid: {:?} cells, {n} points", w.counts());
    // The whole slab on every thread, as the command scans it.
    let t = Instant::now();
    let s = w.scan(|_, _| Ok::<(), ()>(()), |_| {}).unwrap();
    let all = t.elapsed().as_secs_f64();
    println!(
        "scan, {} threads: {all:.3} s, {:.3e} points/s ({} inside), 1e6 points in {:.2} s",
        rayon::current_num_threads(),
        n as f64 / all,
        s.inside,
        1e6 * all / n as f64
    );
    // One thread: the scan's chunks and the bare IK + inverse Jacobian over the same
    // points, alternating.
    let robot = Robot::new(p, Convention::Rpy).unwrap();
    let chunks = n.div_ceil(CHUNK as u64);
    let mut ratios = Vec::new();
    let (mut t_scan, mut t_bare, mut points) = (0.0, 0.0, 0u64);
    let mut ik = vec![Err(pgk_generated::Error::NonFiniteResult); CHUNK];
    for b in 0..BLOCKS as u64 {
        let c = b * chunks / BLOCKS as u64;
        let range = c * CHUNK as u64..((c + 1) * CHUNK as u64).min(n);
        let poses: Vec<Vector6<f64>> = range
            .clone()
            .map(|k| {
                let q = w.position(k);
                Vector6::new(q[0], q[1], q[2], 0.0, 0.0, 0.0)
            })
            .collect();
        let t = Instant::now();
        black_box(w.points(range.clone()));
        let a = t.elapsed().as_secs_f64();
        let t = Instant::now();
        robot.actuator_positions_batch(&poses, &mut ik[..poses.len()]);
        for x in &poses {
            black_box(robot.inverse_jacobian(x)).ok();
        }
        black_box(&ik);
        let bare = t.elapsed().as_secs_f64();
        ratios.push(a / bare);
        (t_scan, t_bare, points) = (t_scan + a, t_bare + bare, points + poses.len() as u64);
    }
    ratios.sort_by(f64::total_cmp);
    let q = |f: f64| ratios[((ratios.len() - 1) as f64 * f).round() as usize];
    println!(
        "one thread: scan {:.0} ns/point ({:.3e} points/s), checked IK + inverse Jacobian {:.0} ns/point; scan / bare {:.2}× (quartiles {:.2}–{:.2}, {BLOCKS} blocks of {CHUNK} points)",
        1e9 * t_scan / points as f64,
        points as f64 / t_scan,
        1e9 * t_bare / points as f64,
        q(0.5),
        q(0.25),
        q(0.75)
    );
}
