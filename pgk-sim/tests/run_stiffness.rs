//! A run's stiffness (docs/model.md section 12) against independent computations: the
//! cheap per-sample route (the Schur complement and a closed-form eigenvalue) equals the
//! full 6×6 inverse; a run's largest deflection and smallest translational stiffness equal
//! the section's definitions evaluated at every sample from the reference's kinematics;
//! a study's metrics equal the run's; and a task's `max_deflection_m` makes a run that
//! exceeds it fail.

use std::path::{Path, PathBuf};

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};
use pgk_generated::{Convention, Robot};
use pgk_reference::Reference;
use pgk_sim::clearance::PoseGeometry;
use pgk_sim::motion::MotionConfig;
use pgk_sim::robot_file::{self, RobotDescription};
use pgk_sim::stiffness::{PoseStiffness, Stiffness, Translational, largest_eigenvalue};
use pgk_sim::study::Study;
use pgk_testkit::Rng;

fn relative(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// A random robot near the default, rods of 10–20 mm, moduli and actuators varied, and a
/// pose near home.
fn case(rng: &mut Rng) -> (Robot, [f64; 6], Stiffness, [f64; 6]) {
    let d = pgk_testkit::robot_near_default(rng);
    let robot = Robot::new(d.params(), Convention::Rpy).expect("robot");
    let diameter: [f64; 6] = core::array::from_fn(|_| rng.range(0.01, 0.02));
    let stiffness = Stiffness {
        youngs_modulus: core::array::from_fn(|_| rng.range(70e9, 210e9)),
        actuator: core::array::from_fn(|_| rng.range(5e7, 5e8)),
    };
    let [x, ..] = pgk_testkit::state_near_home(rng);
    (robot, diameter, stiffness, x)
}

#[test]
fn the_cheap_route_equals_the_full_inverse() {
    let mut rng = Rng::new(0x5C_4E);
    let mut near_singular = 0;
    for _ in 0..500 {
        let (robot, diameter, s, x) = case(&mut rng);
        let g = PoseGeometry::at(&robot, &x).expect("reachable");
        let p = Vector3::new(x[0], x[1], x[2]);
        let w = Vector6::from_fn(|_, _| rng.signed(0.0, 200.0));
        let full = PoseStiffness::new(robot.params(), &diameter, &s, &g, &p);
        // Near a parallel singularity (cond(K) > 1e8: P moves metres under newtons) no
        // two routes agree to 1e-9; such poses are counted, and must be rare.
        let e = full.matrix.symmetric_eigenvalues();
        if e.max() / e.min() > 1e8 {
            near_singular += 1;
            continue;
        }
        let cheap = Translational::new(robot.params(), &diameter, &s, &g, &p, &w);
        let d = full.translation(&w).expect("regular");
        assert!(
            relative(cheap.deflection, d) < 1e-9,
            "{} {d}",
            cheap.deflection
        );
        let k = full.min_translational();
        assert!(
            relative(cheap.stiffness, k) < 1e-9,
            "{} {k}",
            cheap.stiffness
        );
    }
    assert!(near_singular <= 10, "{near_singular}");
}

#[test]
fn the_largest_eigenvalue_holds_where_eigenvalues_coincide() {
    let mut rng = Rng::new(0xE16);
    for _ in 0..2000 {
        // A random rotation of eigenvalues spread over up to eight decades, some equal.
        let spread = 10f64.powf(rng.range(0.0, 8.0));
        let mut e = [1.0, rng.range(1.0, spread), spread];
        let u = rng.range(0.0, 1.0);
        if u < 0.2 {
            // The two largest coincide (a symmetric robot's horizontal compliances).
            e[1] = e[2];
        } else if u < 0.3 {
            // ... or nearly so.
            e[1] = e[2] * (1.0 - 1e-9);
        } else if u < 0.4 {
            // The two smallest coincide.
            e[1] = e[0];
        } else if u < 0.5 {
            // Nearly a multiple of the identity.
            e = [spread, spread * (1.0 + 1e-7), spread * (1.0 - 2e-7)];
        } else if u < 0.55 {
            e = [spread; 3];
        }
        e.swap(0, (u * 1e4) as usize % 3);
        let axis = Vector3::from_fn(|_, _| rng.signed(0.1, 1.0));
        let r = nalgebra::Rotation3::new(axis).into_inner();
        let a: Matrix3<f64> = r * Matrix3::from_diagonal(&Vector3::from(e)) * r.transpose();
        let a = (a + a.transpose()) * 0.5;
        let ours = largest_eigenvalue(&a);
        let theirs = a.symmetric_eigenvalues().max();
        assert!(relative(ours, theirs) < 1e-12, "{ours} {theirs} of {e:?}");
    }
    assert_eq!(largest_eigenvalue(&Matrix3::identity()), 1.0);
    assert_eq!(
        largest_eigenvalue(&Matrix3::from_diagonal(&Vector3::new(1.0, 5.0, 2.0))),
        5.0
    );
}

/// Section 12 at pose `x` from the reference's kinematics and a 6×6 LU inverse: `(|δp|,
/// 1/λ_max(C_tt))` under `w`.
fn independent(
    robot: &Robot,
    diameter: &[f64; 6],
    s: &Stiffness,
    x: &[f64; 6],
    w: &Vector6<f64>,
) -> (f64, f64) {
    let p = robot.params();
    let r = Reference::new(p, Convention::Rpy);
    let xv = Vector6::from(*x);
    let q = r.actuator_positions(&xv).expect("q");
    let rot = r.rotation(&xv);
    let pos = Vector3::new(x[0], x[1], x[2]);
    let tool = Vector3::from(p.tool);
    let mut k = Matrix6::zeros();
    for i in 0..6 {
        let u = Vector3::from(p.guide[i]);
        let a = Vector3::from(p.base[i]) + q[i] * u;
        let c = pos + rot * (Vector3::from(p.joint[i]) - tool);
        let n = (c - a).normalize();
        let k_rod =
            s.youngs_modulus[i] * std::f64::consts::PI * diameter[i].powi(2) / (4.0 * p.rod[i]);
        let leg = 1.0 / (1.0 / k_rod + n.dot(&u).powi(2) / s.actuator[i]);
        let m = (c - pos).cross(&n);
        let ai = Vector6::new(n.x, n.y, n.z, m.x, m.y, m.z);
        k += leg * ai * ai.transpose();
    }
    let c = k.lu().try_inverse().expect("regular");
    let d = c * w;
    let ctt: Matrix3<f64> = c.fixed_view::<3, 3>(0, 0).into_owned();
    let ctt = (ctt + ctt.transpose()) * 0.5;
    (
        d.fixed_rows::<3>(0).norm(),
        1.0 / ctt.symmetric_eigenvalues().max(),
    )
}

/// A robot near the default with rods and actuators of its own, as a robot description.
fn description(rng: &mut Rng) -> RobotDescription {
    let mut r = robot_file::parse(robot_file::DEFAULT_TOML, "default.toml").expect("default");
    r.design = pgk_testkit::robot_near_default(rng);
    r.envelopes.rod_diameter = core::array::from_fn(|_| rng.range(0.01, 0.02));
    r.stiffness = Stiffness {
        youngs_modulus: core::array::from_fn(|_| rng.range(70e9, 210e9)),
        actuator: core::array::from_fn(|_| rng.range(5e7, 5e8)),
    };
    r
}

#[test]
fn a_runs_extremes_are_the_definitions_at_every_sample() {
    let mut rng = Rng::new(0xDEF1);
    let mut compared = 0;
    for k in 0..12 {
        let mut robot = description(&mut rng);
        if k % 3 == 0 {
            // The default design, whose parts keep clear: the study's route runs.
            robot.design = robot_file::parse(robot_file::DEFAULT_TOML, "d.toml")
                .expect("default")
                .design;
        }
        let config = MotionConfig {
            path: Some(if k % 2 == 0 {
                pgk_sim::motion::PathKind::Rectilinear
            } else {
                pgk_sim::motion::PathKind::Curvilinear
            }),
            samples: Some(61),
            period: Some(rng.range(0.5, 5.0)),
            cutting_force: Some(rng.range(10.0, 300.0)),
            height: Some(rng.range(0.25, 0.35)),
            ..MotionConfig::default()
        };
        let job = pgk_sim::paper::job(&robot, "run", &config).expect("job");
        let run = pgk_sim::simulate::run_job(&job).expect("run");
        let report = run.stiffness.expect("a run has its stiffness");
        let model = &job.robot;
        let (mut dmax, mut tmax, mut kmin, mut tmin) = (0.0, 0.0, f64::INFINITY, 0.0);
        for s in &run.samples {
            let x: [f64; 6] = s.state.x.into();
            let (d, kk) = independent(
                model,
                &robot.envelopes.rod_diameter,
                &robot.stiffness,
                &x,
                &s.state.wrench,
            );
            assert!(relative(s.deflection, d) < 1e-9, "{} {d}", s.deflection);
            assert!(relative(s.stiffness, kk) < 1e-9, "{} {kk}", s.stiffness);
            if d > dmax {
                (dmax, tmax) = (d, s.state.t);
            }
            if kk < kmin {
                (kmin, tmin) = (kk, s.state.t);
            }
        }
        assert!(relative(report.max_deflection.value, dmax) < 1e-9);
        assert!(relative(report.min_translational_stiffness.value, kmin) < 1e-9);
        // The time of the extreme, unless two samples are within rounding of it.
        let near = |v: f64, f: &dyn Fn(&pgk_sim::simulate::Sample) -> f64| {
            run.samples
                .iter()
                .filter(|s| relative(f(s), v) < 1e-9)
                .count()
        };
        if near(dmax, &|s| s.deflection) == 1 {
            assert_eq!(report.max_deflection.t, Some(tmax));
        }
        if near(kmin, &|s| s.stiffness) == 1 {
            assert_eq!(report.min_translational_stiffness.t, Some(tmin));
        }
        assert!(report.max_deflection.value > 0.0);
        // The study's route (no samples kept) gives the run's numbers to the bit, or the
        // run's geometry failure.
        let evaluator = pgk_sim::simulate::Evaluator::default();
        match pgk_sim::simulate::sizing_of_job(&job, evaluator) {
            Ok(sizing) => {
                compared += 1;
                assert_eq!(sizing.max_deflection, run.sizing.max_deflection);
                assert_eq!(
                    sizing.min_translational_stiffness,
                    run.sizing.min_translational_stiffness
                );
            }
            Err(pgk_sim::Error::Geometry(reason)) => {
                assert_eq!(run.geometry.and_then(|g| g.reason()), Some(reason));
            }
            Err(e) => panic!("{e}"),
        }
        assert_eq!(run.sizing.max_deflection, report.max_deflection.value);
    }
    assert!(compared >= 4, "{compared}");
}

/// A fresh directory holding `robot.toml` (the default robot).
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "pgk-sim-run-stiffness-{}-{name}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("dir");
    std::fs::write(dir.join("robot.toml"), robot_file::DEFAULT_TOML).expect("write");
    dir
}

fn load(dir: &Path, study: &str) -> Result<Study, pgk_sim::Error> {
    let path = dir.join("study.toml");
    std::fs::write(&path, study).expect("write");
    Study::load(&path)
}

#[test]
fn a_task_tolerance_makes_a_design_that_exceeds_it_infeasible() {
    let dir = scratch("tolerance");
    // The default robot's line at F_c = 50 N deflects P by 13.6 µm at most.
    let study = |limit: &str| {
        format!(
            "robot = \"robot.toml\"\n\
             [[axis]]\nkey = \"rod.length\"\nvalues = [0.75]\n\
             [[task]]\nname = \"line\"\nsamples = 41\nmax_deflection_m = {limit}\n\
             [[task]]\nname = \"still\"\nmax_deflection_m = {limit}\n\
             [task.poses]\nx = 0.0\ny = 0.0\nz = {{ range = [0.3, 0.4], steps = 3 }}\n\
             roll_deg = 0\npitch_deg = 0\nyaw_deg = 0\nwrench = [50.0, 0.0, 0.0, 0.0, 0.0, 0.0]\n"
        )
    };
    let loose = load(&dir, &study("1e-3")).expect("valid");
    let rows = loose.evaluate(0);
    let line = rows[0].as_ref().expect("feasible");
    assert!(
        line.max_deflection > 1e-6 && line.max_deflection < 1e-3,
        "{}",
        line.max_deflection
    );
    assert!(line.min_translational_stiffness > 1e6);
    let still = rows[1].as_ref().expect("feasible");
    assert!(still.max_deflection > 0.0);
    let tight = load(&dir, &study("1e-7")).expect("valid");
    for r in tight.evaluate(0) {
        let reason = r.expect_err("infeasible");
        assert!(reason.starts_with("deflection: "), "{reason}");
        assert!(
            reason.contains("> 0.1 µm (max_deflection_m = 1e-7)"),
            "{reason}"
        );
    }
    // The time of the largest deflection, for the motion.
    let reason = tight.evaluate(0).remove(0).expect_err("infeasible");
    assert!(reason.contains(" at t = "), "{reason}");
    for (bad, wanted) in [
        ("0", "> 0"),
        ("-1e-5", "> 0"),
        ("\"x\"", "\"x\""),
        ("inf", "> 0"),
    ] {
        let e = load(&dir, &study(bad)).expect_err("refused").to_string();
        assert_eq!(e.lines().count(), 1, "{e}");
        assert!(e.contains("max_deflection_m"), "{e}");
        assert!(e.contains(wanted), "{e} lacks {wanted}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
