//! The stiffness of docs/model.md section 12 against independent computations: the
//! section's sum built from the reference's kinematics, the twist Jacobian's route
//! `K = Jᵀ·diag(k_i (n_i·u_i)²)·J`, and the Hessian of the legs' spring energy by finite
//! differences; the deflection and the smallest translational stiffness by their
//! definitions; the robot-file keys. And a run's stiffness: the cheap per-sample route (the
//! Schur complement and the 3×3 eigenvalue) against the full 6×6 inverse; a run's largest
//! deflection and smallest translational stiffness against the section's definitions at
//! every sample; a study's metrics against the run's; a task's `max_deflection_m`.

use nalgebra::{Matrix3, Matrix6, Rotation3, Vector3, Vector6};
use pgk_generated::{Convention, Robot};
use pgk_reference::Reference;
use pgk_sim::clearance::PoseGeometry;
use pgk_sim::robot_file;
use std::path::{Path, PathBuf};

use pgk_sim::motion::MotionConfig;
use pgk_sim::robot_file::RobotDescription;
use pgk_sim::stiffness::{
    PoseStiffness, Stiffness, Translational, largest_eigenvalue, rod_stiffness,
};
use pgk_sim::study::Study;
use pgk_testkit::Rng;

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

fn at(robot: &Robot, diameter: &[f64; 6], s: &Stiffness, x: &[f64; 6]) -> PoseStiffness {
    let g = PoseGeometry::at(robot, x).expect("reachable");
    PoseStiffness::new(
        robot.params(),
        diameter,
        s,
        &g,
        &Vector3::new(x[0], x[1], x[2]),
    )
}

fn relative(a: &Matrix6<f64>, b: &Matrix6<f64>) -> f64 {
    (a - b).amax() / b.amax()
}

/// Section 12 from the reference's kinematics (its own rotation and inverse kinematics):
/// the legs' stiffnesses and `K = Σ k_i a_i a_iᵀ`.
fn independent(robot: &Robot, diameter: &[f64; 6], s: &Stiffness, x: &[f64; 6]) -> Matrix6<f64> {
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
    k
}

#[test]
fn the_stiffness_is_section_12s_by_three_routes() {
    let mut rng = Rng::new(0x57_1FF);
    for _ in 0..200 {
        let (robot, diameter, s, x) = case(&mut rng);
        let ours = at(&robot, &diameter, &s, &x);
        // The section's sum from the reference's kinematics.
        let theirs = independent(&robot, &diameter, &s, &x);
        assert!(
            relative(&ours.matrix, &theirs) < 1e-9,
            "{}",
            relative(&ours.matrix, &theirs)
        );
        // Through the generated twist Jacobian: J_i = a_i/(n_i·u_i).
        let j = robot.twist_jacobian(&Vector6::from(x)).expect("J");
        let g = PoseGeometry::at(&robot, &x).expect("g");
        let weights = Matrix6::from_diagonal(&Vector6::from_fn(|i, _| {
            let n = (g.c[i] - g.a[i]) / robot.params().rod[i];
            let nu = n.dot(&Vector3::from(robot.params().guide[i]));
            ours.legs[i] * nu * nu
        }));
        let via_j = j.transpose() * weights * j;
        assert!(
            relative(&ours.matrix, &via_j) < 1e-9,
            "{}",
            relative(&ours.matrix, &via_j)
        );
        // Symmetric positive definite away from singularities.
        assert!(ours.matrix.cholesky().is_some());
    }
}

/// `K` is the Hessian of the legs' spring energy `U = ½ Σ k_i (|C_i(δ) − A_i| − ρ_i)²` in
/// the twist `δ = (δp, δθ)` of P, `C_i(δ) = P + δp + exp([δθ]×)·(C_i − P)`, by central
/// differences.
#[test]
fn the_stiffness_is_the_hessian_of_the_legs_energy() {
    let mut rng = Rng::new(0x57_1F0);
    for _ in 0..20 {
        let (robot, diameter, s, x) = case(&mut rng);
        let ours = at(&robot, &diameter, &s, &x);
        let g = PoseGeometry::at(&robot, &x).expect("g");
        let p = Vector3::new(x[0], x[1], x[2]);
        let rho = robot.params().rod;
        let energy = |d: &Vector6<f64>| -> f64 {
            let rot = Rotation3::new(Vector3::new(d[3], d[4], d[5]));
            (0..6)
                .map(|i| {
                    let c = p + Vector3::new(d[0], d[1], d[2]) + rot * (g.c[i] - p);
                    0.5 * ours.legs[i] * ((c - g.a[i]).norm() - rho[i]).powi(2)
                })
                .sum()
        };
        let h = 1e-5;
        let mut fd = Matrix6::zeros();
        for a in 0..6 {
            for b in 0..6 {
                let e = |k: usize| Vector6::ith(k, h);
                let f = |da: f64, db: f64| energy(&(e(a) * da + e(b) * db));
                fd[(a, b)] =
                    (f(1.0, 1.0) - f(1.0, -1.0) - f(-1.0, 1.0) + f(-1.0, -1.0)) / (4.0 * h * h);
            }
        }
        assert!(
            relative(&fd, &ours.matrix) < 1e-5,
            "{}",
            relative(&fd, &ours.matrix)
        );
    }
}

#[test]
fn deflection_and_the_softest_direction_follow_their_definitions() {
    let mut rng = Rng::new(0x57_1F1);
    for _ in 0..100 {
        let (robot, diameter, s, x) = case(&mut rng);
        let k = at(&robot, &diameter, &s, &x);
        let w = Vector6::from_fn(|_, _| rng.signed(1.0, 100.0));
        let d = k.deflection(&w).expect("regular");
        assert!((k.matrix * d - w).amax() <= 1e-9 * w.amax());
        // 1/λ_max(C_tt): no unit force moves P farther than 1/k_min, and the softest
        // direction (C_tt's top eigenvector) moves it exactly that far.
        let c = k.compliance.expect("regular");
        let ctt: Matrix3<f64> = c.fixed_view::<3, 3>(0, 0).into_owned();
        let k_min = k.min_translational();
        for _ in 0..50 {
            let f = Vector3::from_fn(|_, _| rng.signed(0.0, 1.0)).normalize();
            assert!(f.dot(&(ctt * f)) <= (1.0 + 1e-12) / k_min);
        }
        let eig = ctt.symmetric_eigen();
        let top = eig.eigenvalues.imax();
        let f: Vector3<f64> = eig.eigenvectors.column(top).into_owned();
        let stretch = f.dot(&(ctt * f));
        assert!((stretch * k_min - 1.0).abs() < 1e-12, "{}", stretch * k_min);
    }
}

#[test]
fn the_default_robot_at_home() {
    // Steel rods of 16 mm and 0.75 m: k_rod = 210e9·π·0.016²/(4·0.75) = 5.63e7 N/m.
    let k_rod = rod_stiffness(210e9, 0.016, 0.75);
    assert!((k_rod / 5.63e7 - 1.0).abs() < 1e-3, "{k_rod}");
    let robot = Robot::new(pgk_params::Params::default(), Convention::Rpy).expect("robot");
    let home = [0.0, 0.0, 0.5, 0.0, 0.0, 0.0];
    let k = at(&robot, &[0.016; 6], &Stiffness::default(), &home);
    let down = k
        .translation(&Vector6::new(0.0, 0.0, -100.0, 0.0, 0.0, 0.0))
        .expect("δ");
    let kmin = k.min_translational();
    // The numbers as measured (printed for the docs): P moves micrometres under 100 N.
    println!("default robot at home: 100 N down moves P {down:e} m; k_min {kmin:e} N/m");
    assert!(down > 0.0 && down < 1e-5, "{down}");
    assert!(kmin > 1e6 && kmin < k_rod * 6.0, "{kmin}");
}

#[test]
fn the_robot_file_keys_read_check_and_round_trip() {
    let default = robot_file::parse(robot_file::DEFAULT_TOML, "d.toml").expect("default");
    assert_eq!(default.stiffness, Stiffness::default());
    let text = robot_file::DEFAULT_TOML
        .replacen("[rod]\n", "[rod]\nyoungs_modulus = 70e9\n", 1)
        .replacen(
            "[actuator]\n",
            "[actuator]\nstiffness = [1e8, 2e8, 1e8, 2e8, 1e8, 2e8]\n",
            1,
        );
    let r = robot_file::parse(&text, "r.toml").expect("valid");
    assert_eq!(r.stiffness.youngs_modulus, [70e9; 6]);
    assert_eq!(r.stiffness.actuator, [1e8, 2e8, 1e8, 2e8, 1e8, 2e8]);
    let back = robot_file::parse(&robot_file::to_toml(&r), "back.toml").expect("back");
    assert_eq!(back.stiffness, r.stiffness);
    for (old, new, wanted) in [
        (
            "[rod]\n",
            "[rod]\nyoungs_modulus = 0\n",
            &["rod.youngs_modulus", "> 0"][..],
        ),
        (
            "[actuator]\n",
            "[actuator]\nstiffness = [1e8, 1e8, -1, 1e8, 1e8, 1e8]\n",
            &["actuator.stiffness", "leg 3"][..],
        ),
        (
            "[rod]\n",
            "[rod]\nyoungs_modulus = inf\n",
            &["rod.youngs_modulus"][..],
        ),
    ] {
        let e = robot_file::parse(&robot_file::DEFAULT_TOML.replacen(old, new, 1), "r.toml")
            .expect_err("refused")
            .to_string();
        assert_eq!(e.lines().count(), 1, "{e}");
        for w in wanted {
            assert!(e.contains(w), "{e} lacks {w}");
        }
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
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
        assert!(rel(cheap.deflection, d) < 1e-9, "{} {d}", cheap.deflection);
        let k = full.min_translational();
        assert!(rel(cheap.stiffness, k) < 1e-9, "{} {k}", cheap.stiffness);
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
        assert!(rel(ours, theirs) < 1e-12, "{ours} {theirs} of {e:?}");
    }
    assert_eq!(largest_eigenvalue(&Matrix3::identity()), 1.0);
    assert_eq!(
        largest_eigenvalue(&Matrix3::from_diagonal(&Vector3::new(1.0, 5.0, 2.0))),
        5.0
    );
}

/// Section 12 at pose `x` from the reference's kinematics ([`independent`]) and a 6×6 LU
/// inverse: `(|δp|, 1/λ_max(C_tt))` under `w`.
fn independent_translational(
    robot: &Robot,
    diameter: &[f64; 6],
    s: &Stiffness,
    x: &[f64; 6],
    w: &Vector6<f64>,
) -> (f64, f64) {
    let c = independent(robot, diameter, s, x)
        .lu()
        .try_inverse()
        .expect("regular");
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
            let (d, kk) = independent_translational(
                model,
                &robot.envelopes.rod_diameter,
                &robot.stiffness,
                &x,
                &s.state.wrench,
            );
            assert!(rel(s.deflection, d) < 1e-9, "{} {d}", s.deflection);
            assert!(rel(s.stiffness, kk) < 1e-9, "{} {kk}", s.stiffness);
            if d > dmax {
                (dmax, tmax) = (d, s.state.t);
            }
            if kk < kmin {
                (kmin, tmin) = (kk, s.state.t);
            }
        }
        assert!(rel(report.max_deflection.value, dmax) < 1e-9);
        assert!(rel(report.min_translational_stiffness.value, kmin) < 1e-9);
        // The time of the extreme, unless two samples are within rounding of it.
        let near = |v: f64, f: &dyn Fn(&pgk_sim::simulate::Sample) -> f64| {
            run.samples.iter().filter(|s| rel(f(s), v) < 1e-9).count()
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
