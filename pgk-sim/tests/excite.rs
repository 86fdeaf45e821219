//! `pgk_sim::excite` (docs/identification.md, "Excitation"): the optimised motion lowers
//! `cond₂(W)` and keeps every limit at every sample, each limit checked here by the
//! per-pose functions and the checked API, not by the optimiser's own bookkeeping; and
//! its refusals name their flag.

#![allow(clippy::unwrap_used, missing_docs)]

use pgk_generated::{Convention, Robot, Vector6};
use pgk_sim::clearance::{self, Home, PoseGeometry};
use pgk_sim::excite::{ExciteOptions, excite};
use pgk_sim::robot_file::{self, RobotDescription};

/// A small problem: few samples and iterations, so the test takes well under a second.
fn small(robot: &RobotDescription) -> ExciteOptions {
    ExciteOptions {
        harmonics: 3,
        samples: 40,
        iterations: 8,
        restarts: 2,
        max_speed: Some(0.4),
        ..ExciteOptions::default_for(robot)
    }
}

/// The smallest slider–slider, rod–rod and rod–guide clearance at pose `x` (m).
fn moving_clearance(robot: &Robot, env: &clearance::Envelopes, x: &[f64; 6]) -> f64 {
    let g = PoseGeometry::at(robot, x).unwrap();
    clearance::slider_slider(env, &g)
        .value_m
        .min(clearance::rod_rod(env, &g).value_m)
        .min(clearance::rod_guide(robot.params(), env, &g).value_m)
}

#[test]
fn the_optimised_motion_lowers_the_condition_and_keeps_every_limit() {
    let desc = robot_file::load(std::path::Path::new("../robots/default.toml")).unwrap();
    let opts = small(&desc);
    let e = excite(&desc, &opts).unwrap();
    println!(
        "cond(W) {:.4e} -> {:.4e}, {} evaluations",
        e.initial_condition, e.condition, e.evaluations
    );
    assert!(e.condition < e.initial_condition, "{e:?}");
    for s in &e.starts {
        assert!(s.optimised <= s.initial);
    }
    let robot = Robot::new(desc.design.params(), Convention::Rpy).unwrap();
    let p = robot.params();
    let env = &desc.envelopes;
    let m = opts.margin;
    let home = Home::new(&robot, env).unwrap();
    let c0 = moving_clearance(&robot, env, &opts.center);
    let samples = e.samples();
    assert_eq!(samples.len(), opts.samples + 1);
    // Nothing moves at either end.
    for end in [samples[0].1, samples[opts.samples].1] {
        assert_eq!(end, [opts.center, [0.0; 6], [0.0; 6]]);
    }
    let mut peak = 0.0_f64;
    for (t, s) in &samples {
        let (x, xd, xdd) = (
            Vector6::from(s[0]),
            Vector6::from(s[1]),
            Vector6::from(s[2]),
        );
        let q = robot.actuator_positions(&x).unwrap();
        let qd = robot.actuator_velocities(&x, &xd).unwrap();
        let tau = robot
            .actuator_forces(&x, &xd, &xdd, &Vector6::zeros())
            .unwrap();
        for i in 0..6 {
            let [lo, hi] = p.stroke[i];
            let room = (q[i] - lo).min(hi - q[i]) / (hi - lo);
            assert!(room >= m, "stroke, leg {} at t = {t}: {room}", i + 1);
            assert!(
                qd[i].abs() <= 0.4 * (1.0 - m),
                "speed, leg {} at t = {t}",
                i + 1
            );
            let cap = p.max_force[i];
            assert!(
                tau[i].abs() <= cap * (1.0 - m),
                "force, leg {} at t = {t}",
                i + 1
            );
            peak = peak.max(qd[i].abs());
        }
        let g = PoseGeometry::at(&robot, &s[0]).unwrap();
        for (i, (slider, platform)) in clearance::joint_angles(&home, &g).iter().enumerate() {
            let most = env.max_joint_angle_deg * (1.0 - m);
            assert!(*slider <= most && *platform <= most, "joint, leg {}", i + 1);
        }
        let c = moving_clearance(&robot, env, &s[0]);
        assert!(c >= m * c0, "clearance at t = {t}: {c} against {c0}");
    }
    // The motion is not the centre at rest: it moves the actuators.
    assert!(peak > 0.01, "peak actuator speed {peak} m/s");
}

#[test]
fn the_same_options_give_the_same_motion() {
    let desc = RobotDescription::default_robot();
    let opts = ExciteOptions {
        restarts: 1,
        iterations: 3,
        ..small(&desc)
    };
    let (a, b) = (excite(&desc, &opts).unwrap(), excite(&desc, &opts).unwrap());
    assert_eq!(a.fourier, b.fourier);
    assert_eq!(a.condition.to_bits(), b.condition.to_bits());
}

#[test]
fn bad_options_are_refused_naming_their_flag() {
    let desc = RobotDescription::default_robot();
    let base = small(&desc);
    let refused = |opts: ExciteOptions| -> String {
        let e = excite(&desc, &opts).unwrap_err().to_string();
        assert!(!e.contains('\n'), "{e}");
        e
    };
    let e = refused(ExciteOptions {
        harmonics: 0,
        ..base.clone()
    });
    assert!(e.starts_with("--harmonics 0: must be 2 to 50"), "{e}");
    let e = refused(ExciteOptions {
        frequency: 0.0,
        ..base.clone()
    });
    assert!(e.starts_with("--frequency 0: "), "{e}");
    let e = refused(ExciteOptions {
        samples: 5,
        ..base.clone()
    });
    assert!(e.starts_with("--samples 5: "), "{e}");
    let e = refused(ExciteOptions {
        margin: 0.7,
        ..base.clone()
    });
    assert!(e.starts_with("--margin 0.7: "), "{e}");
    // P 2 m off the axis: no leg reaches it.
    let e = refused(ExciteOptions {
        center: [2.0, 0.0, 0.5, 0.0, 0.0, 0.0],
        ..base.clone()
    });
    assert!(e.starts_with("--center 2,0,0.5,0,0,0: "), "{e}");
    // At 200 Hz the accelerations of even a millimetre's motion exceed the capacity.
    let e = refused(ExciteOptions {
        frequency: 200.0,
        ..base.clone()
    });
    assert!(
        e.starts_with("--frequency 200 Hz with --harmonics 3: no motion"),
        "{e}"
    );
    // A speed limit of 1 µm/s leaves no motion at 0.2 Hz either.
    let e = refused(ExciteOptions {
        max_speed: Some(1e-6),
        ..base
    });
    assert!(e.contains("no motion") && e.contains("speed limit"), "{e}");
}
