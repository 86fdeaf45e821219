//! A study's throughput against the bare checked τ, in one run: inverse-dynamics samples
//! per second per core end to end (designs read, motions sampled, τ, rod forces, the
//! twist Jacobian's conditioning, every sizing metric, the rows formatted and written to
//! `results.csv`), against `Robot::actuator_forces` alone on the same states; each
//! run's conditioning alone (`min_inverse_condition` on its Jacobians), the batched
//! checked evaluation alone (`Robot::evaluation_batch` on the same states, in chunks of
//! `simulate::CHUNK`) and the motions' states alone; and end to end by
//! both evaluators of `pgk_sim::simulate` (batched, per call). They alternate in blocks
//! on one thread, so the machine's drift hits all alike; reported is the median of the
//! block ratios (45 blocks: with 15, runs of the same code on this shared machine
//! scattered from 1.15 to 1.42), with their quartiles, and the ratio of each side's
//! fastest block (the least disturbed). Then the end-to-end rate on every thread, and the
//! projected time of a 10,000-design and a 10⁶-design study.
//!
//! Run: `cargo bench --bench study_throughput` (under a minute); BENCHMARKS.md has the
//! numbers.

#![allow(missing_docs, clippy::unwrap_used)]

use std::hint::black_box;
use std::io::Write as _;
use std::time::Instant;

use pgk_generated::Robot;
use pgk_sim::study::{Study, TaskKind};

/// Designs per block: 10 tilts × 5 rod lengths.
const STUDY: &str = r#"
robot = "robot.toml"
[[axis]]
key = "guide.tilt_deg"
range = [0, 40]
steps = 10
[[axis]]
key = "rod.length"
range = [0.7, 0.85]
steps = 5
[[task]]
name = "line"
path = "rectilinear"
period = 2.0
samples = 401
[[task]]
name = "arc"
path = "curvilinear"
period = 1.0
cutting_force = 150.0
samples = 401
"#;

const BLOCKS: usize = 45;

/// One sample as a study's geometry tracker takes it: actuator positions, pose, time, and
/// the rotation and platform joints of the evaluation (`GeometryTracker::add_joints`).
type Leg = (
    [f64; 6],
    [f64; 6],
    f64,
    nalgebra::Matrix3<f64>,
    [nalgebra::Vector3<f64>; 6],
);

fn main() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("robot.toml"),
        pgk_sim::robot_file::DEFAULT_TOML,
    )
    .unwrap();
    let path = dir.path().join("study.toml");
    std::fs::write(&path, STUDY).unwrap();
    let study = Study::load(&path).unwrap();
    let designs = study.designs();
    // The bare side's inputs: every design's robot and every task's states.
    let mut cases: Vec<(Robot, Vec<pgk_sim::motion::State>)> = Vec::new();
    for d in 0..designs {
        let robot = study.design(d).unwrap();
        for t in &study.tasks {
            let TaskKind::Motion(m) = &t.kind else {
                continue;
            };
            let job = pgk_sim::paper::job(&robot, &t.name, m).unwrap();
            let states = (0..job.motion.len())
                .map(|k| job.motion.at_sample(k))
                .collect();
            cases.push((job.robot, states));
        }
    }
    let samples: usize = cases.iter().map(|c| c.1.len()).sum();
    // The conditioning side's inputs: every run's twist Jacobians.
    let jacobians: Vec<Vec<nalgebra::Matrix6<f64>>> = cases
        .iter()
        .map(|(robot, states)| {
            states
                .iter()
                .map(|s| robot.twist_jacobian(&s.x).unwrap())
                .collect()
        })
        .collect();
    // The evaluation side's inputs: the same states as the checked API takes them.
    let dynamic: Vec<(Robot, Vec<pgk_generated::DynamicState>)> = cases
        .iter()
        .map(|(robot, states)| {
            let d = states
                .iter()
                .map(|s| pgk_generated::DynamicState {
                    x: s.x,
                    xd: s.xd,
                    xdd: s.xdd,
                    wrench: s.wrench,
                })
                .collect();
            (*robot, d)
        })
        .collect();
    // The geometry side's inputs: every sample's pose, actuator positions, rotation and
    // platform joints as the evaluation gives them, and each run's robot with its
    // envelopes.
    let envelopes = pgk_sim::clearance::Envelopes::default();
    let legs: Vec<Vec<Leg>> = cases
        .iter()
        .zip(&dynamic)
        .map(|((robot, states), (_, d))| {
            states
                .iter()
                .zip(d)
                .map(|(s, d)| {
                    let e = robot.evaluation(d).unwrap();
                    (e.q.into(), s.x.into(), s.t, e.rotation, e.joints)
                })
                .collect()
        })
        .collect();
    let motions: Vec<pgk_sim::source::Source> = (0..designs)
        .flat_map(|d| {
            let robot = study.design(d).unwrap();
            study
                .tasks
                .iter()
                .filter_map(|t| match &t.kind {
                    TaskKind::Motion(m) => {
                        Some(pgk_sim::paper::job(&robot, &t.name, m).unwrap().motion)
                    }
                    TaskKind::Poses(_) | TaskKind::Trajectory(_) | TaskKind::Workspace(_) => None,
                })
                .collect::<Vec<_>>()
        })
        .collect();
    let out = dir.path().join("results.csv");
    let columns = pgk::study::AxisColumns::of(&study);
    let mut per_call = study.clone();
    per_call.evaluator = pgk_sim::simulate::Evaluator::PerCall;
    let mut batched = study.clone();
    batched.evaluator = pgk_sim::simulate::Evaluator::Batched;
    let end_to_end_on = |study: &Study| {
        let t = Instant::now();
        let mut w = std::io::BufWriter::new(std::fs::File::create(&out).unwrap());
        w.write_all(pgk::study::results_header(study).as_bytes())
            .unwrap();
        let evaluated = study.evaluate_range(0..designs);
        pgk::study::write_rows(&mut w, study, &columns, &evaluated).unwrap();
        w.flush().unwrap();
        t.elapsed().as_secs_f64()
    };
    let bare = || {
        let t = Instant::now();
        let mut sink = 0.0;
        for (robot, states) in &cases {
            for s in states {
                let tau = robot
                    .actuator_forces(&s.x, &s.xd, &s.xdd, &s.wrench)
                    .unwrap();
                sink += black_box(tau)[0];
            }
        }
        black_box(sink);
        t.elapsed().as_secs_f64()
    };
    let conditioning = || {
        let t = Instant::now();
        let mut sink = 0.0;
        for js in &jacobians {
            sink += pgk_sim::conditioning::min_inverse_condition(black_box(js));
        }
        black_box(sink);
        t.elapsed().as_secs_f64()
    };
    // The batched checked evaluation alone, in the chunks `simulate` uses.
    let evaluation = || {
        let t = Instant::now();
        let mut results =
            vec![Err(pgk_generated::Error::NonFiniteResult); pgk_sim::simulate::CHUNK];
        for (robot, states) in &dynamic {
            for c in states.chunks(pgk_sim::simulate::CHUNK) {
                let r = &mut results[..c.len()];
                robot.evaluation_batch(black_box(c), r);
                black_box(r);
            }
        }
        t.elapsed().as_secs_f64()
    };
    // The clearances and joint angles alone (docs/model.md section 11), as a study's
    // tracker takes them.
    let geometry = || {
        let t = Instant::now();
        for ((robot, _), run) in cases.iter().zip(&legs) {
            let mut tracker = pgk_sim::clearance::GeometryTracker::new(robot, &envelopes).unwrap();
            for (q, x, t, r, s) in run {
                tracker.add_joints(*t, black_box(q), black_box(x), black_box(r), black_box(s));
            }
            black_box(tracker.report());
        }
        t.elapsed().as_secs_f64()
    };
    // The motions' states alone.
    let states = || {
        let t = Instant::now();
        for m in &motions {
            for k in 0..m.len() {
                black_box(m.at_sample(k));
            }
        }
        t.elapsed().as_secs_f64()
    };
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let end_to_end = || end_to_end_on(&batched);
    // Paired blocks on one thread: end to end (batched), the bare checked τ, the
    // conditioning alone and end to end with one checked call per sample.
    let (mut ratios, mut e2e, mut raw) = (Vec::new(), Vec::new(), Vec::new());
    let (mut cond, mut per_call_ratios, mut gains) = (Vec::new(), Vec::new(), Vec::new());
    let (mut evals, mut motion, mut shapes) = (Vec::new(), Vec::new(), Vec::new());
    one.install(|| {
        end_to_end();
        bare();
        end_to_end_on(&per_call);
        for _ in 0..BLOCKS {
            let (a, b, c) = (end_to_end(), bare(), conditioning());
            let (e, m) = (evaluation(), states());
            shapes.push(geometry() / a);
            evals.push(e / b);
            motion.push(m / b);
            let p = end_to_end_on(&per_call);
            ratios.push(a / b);
            cond.push(c / b);
            per_call_ratios.push(p / b);
            gains.push(p / a);
            e2e.push(a);
            raw.push(b);
        }
    });
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let fastest = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
    // The fastest block of each side: the least disturbed (the machine only ever adds).
    let least = fastest(&e2e) / fastest(&raw);
    let (r, a, b) = (median(&mut ratios), median(&mut e2e), median(&mut raw));
    let quartiles = [ratios[BLOCKS / 4], ratios[3 * BLOCKS / 4]];
    let (c, pr, g) = (
        median(&mut cond),
        median(&mut per_call_ratios),
        median(&mut gains),
    );
    let threads = rayon::current_num_threads();
    let (mut wall, mut wall_per_call) = (Vec::new(), Vec::new());
    for _ in 0..5 {
        wall.push(end_to_end());
        wall_per_call.push(end_to_end_on(&per_call));
    }
    let (w, wp) = (median(&mut wall), median(&mut wall_per_call));
    println!(
        "{designs} designs x {} tasks, {samples} inverse-dynamics samples per block, {BLOCKS} blocks; batched kernels {:?}, default evaluator {:?}",
        study.tasks.len(),
        pgk_generated::lane_code(),
        pgk_sim::simulate::Evaluator::default()
    );
    println!(
        "one thread, batched path: end to end {:.0} samples/s, bare checked tau {:.0} samples/s; end to end / bare time = {r:.2} (median of block ratios; quartiles {:.2}-{:.2}); fastest block of each: {least:.2}",
        samples as f64 / a,
        samples as f64 / b,
        quartiles[0],
        quartiles[1]
    );
    println!(
        "  of which (each alone, in bare-tau times): the batched checked evaluation {:.2}, the motions' states {:.2}, the smallest 1/cond2(J) of every run {c:.2}",
        median(&mut evals),
        median(&mut motion)
    );
    println!(
        "  the clearances and joint angles alone (docs/model.md section 11): {:.2} of the end-to-end time (median of block ratios)",
        median(&mut shapes)
    );
    println!(
        "one thread, per-call path (one checked call per sample): end to end / bare time = {pr:.2}; per-call / batched time = {g:.2}"
    );
    for (name, w) in [("batched", w), ("per-call", wp)] {
        println!(
            "{threads} threads, {name}: end to end {:.0} samples/s wall; 8,020,000 samples (10,000 designs x 2 tasks x 401) in {:.1} s; 10^6 designs x 2 x 401 in {:.0} s",
            samples as f64 / w,
            8_020_000.0 * w / samples as f64,
            802_000_000.0 * w / samples as f64
        );
    }
}
