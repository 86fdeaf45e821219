//! The two ways of evaluating a run's samples (`pgk_sim::simulate::Evaluator`) give the
//! same runs to the bit: every sample, the sizing metrics, and the same first failure;
//! and a study's run without its samples (`pgk_sim::simulate::sizing_on`, by either
//! evaluator) gives the same metrics or failure as the run.

use pgk_sim::motion::{MotionConfig, PathKind};
use pgk_sim::paper;
use pgk_sim::robot_file::{self, RobotDescription};
use pgk_sim::simulate::{Evaluator, simulate_on, sizing_on};

const BALLSCREW: &str = include_str!("../../robots/ballscrew.toml");

/// `Debug` prints every `f64` as the shortest decimal that reads back as it, so equal
/// text is equal bits (and `0.0` differs from `-0.0`).
fn both(robot: &RobotDescription, config: &MotionConfig) -> [String; 2] {
    let job = paper::job(robot, "run", config).expect("job");
    [Evaluator::Batched, Evaluator::PerCall].map(|e| {
        let run = simulate_on(&job.robot, &job.capacities, &job.motion, "run", e);
        let sizing = sizing_on(&job.robot, &job.capacities, &job.motion, "run", e);
        assert_eq!(
            format!("{sizing:?}"),
            format!("{:?}", run.as_ref().map(|r| r.sizing)),
            "{e:?}"
        );
        format!("{run:?}")
    })
}

#[test]
fn batched_and_per_call_runs_are_the_same() {
    let drive = robot_file::parse(BALLSCREW, "robots/ballscrew.toml").expect("valid");
    let plain = RobotDescription::default_robot();
    // Every sample count from one group of lanes to past several chunks, with tails.
    for (k, samples) in [2, 3, 4, 5, 31, 32, 33, 64, 65, 97, 128, 129, 257, 401]
        .into_iter()
        .enumerate()
    {
        for path in [PathKind::Rectilinear, PathKind::Curvilinear] {
            let config = MotionConfig {
                path: Some(path),
                period: Some(1.0 + k as f64 * 0.1),
                samples: Some(samples),
                cutting_force: Some(100.0),
                ..MotionConfig::default()
            };
            for robot in [&plain, &drive] {
                let [batched, per_call] = both(robot, &config);
                assert!(batched.starts_with("Ok("), "{batched:.200}");
                assert_eq!(batched, per_call, "{samples} samples, {path:?}");
            }
        }
    }
    // A run that leaves the workspace part of the way: the same first failure.
    let far = MotionConfig {
        path: Some(PathKind::Rectilinear),
        start: Some([0.0, 0.0, 0.5]),
        length: Some(1.5),
        samples: Some(101),
        ..MotionConfig::default()
    };
    let [batched, per_call] = both(&plain, &far);
    assert!(
        batched.starts_with("Err(Sample") && !batched.contains("index: 0,"),
        "{batched:.300}"
    );
    assert_eq!(batched, per_call);
    // The same with the failure past the first chunks of `sizing_on` (which stops at the
    // first chunk that fails).
    let far = MotionConfig {
        samples: Some(1001),
        ..far
    };
    let [batched, per_call] = both(&plain, &far);
    let job = paper::job(&plain, "run", &far).expect("job");
    let sizing = sizing_on(
        &job.robot,
        &job.capacities,
        &job.motion,
        "run",
        Evaluator::Batched,
    );
    let Err(pgk_sim::error::Error::Sample { index, .. }) = sizing else {
        panic!("{sizing:?}");
    };
    assert!(index > pgk_sim::simulate::CHUNK, "{batched:.300}");
    assert_eq!(batched, per_call);
}
