//! The derivatives of the dynamics (docs/model.md section 14), the generated function and
//! the checked API's pieces, against the engine's interpreter evaluating the same derivation, against the mass matrix of the pose-form
//! Hessian, and against central finite differences of the checked functions
//! (`actuator_forces`, `forward_dynamics`, `generalized_forces`), on random robots with
//! and without rod mass, rotor mass and friction, both conventions.

#![allow(clippy::unwrap_used, missing_docs)]

use pgk_generated::{Convention, Design, Error, Matrix6, Params, Robot, State, Vector6, rpy, zxz};
use pgk_models::pgk::{derivatives, derive, eval, param_values};
use pgk_symbolic::{Env, Id};
use pgk_testkit::Rng;

/// Tolerances, relative to the largest magnitude of each column (each column has its own
/// unit: metres or radians), with their reasons.
mod tol {
    /// Generated code and interpreter compute the same DAG in different association
    /// orders: rounding of the largest intermediate term, as in tests/interpreter.rs.
    pub const INTERPRETER: f64 = 1e-12;
    /// `∂r/∂ẍ` (forward mode through the twist-form Q) against `mass_matrix` (the
    /// Hessian of T in pose coordinates): two derivations whose rounding differs in whole
    /// paths, as tests/interpreter.rs's FORMULATIONS.
    pub const FORMULATIONS: f64 = 1e-11;
    /// Richardson-extrapolated central differences (steps h and h/2, h = 1e-4 in m, rad,
    /// m/s, …, N): truncation O(h⁴), below 1e-12 of the scale at most states but 1.4e-8 at
    /// h = 3e-4 and 1.7e-6 at h = 1e-3 at the most curved one drawn (zxz case 4, where
    /// ∂τ/∂Z is 4.6e4 N/m), against rounding of the checked functions' results (a few
    /// ulps through a 6×6 solve) amplified by 1/h: 2e-11 to 7e-11 of the scale at
    /// h = 1e-4 (measured). 1e-8 of the column's scale, plus the rounding below, plus
    /// the difference's own error estimate |R(h) − R(2h)| (which covers the most curved
    /// states: rpy case 9, ∂τ/∂Z ≈ 3e5 N/m, is off by 1.5e-8 at h = 1e-4).
    pub const FINITE_DIFFERENCES: f64 = 1e-8;
    /// Forward dynamics with friction against the inverse of inverse dynamics' derivatives
    /// (a 6×6 inverse of M·L⁻ᵀ's transpose, condition up to ~1e3 here, and τ's own
    /// rounding through two different solves): rounding only.
    pub const INVERSE: f64 = 1e-9;
    /// The relative rounding of the checked functions' values that a difference divides
    /// by h: a few hundred ulps (a 6×6 solve of condition up to ~1e2 on terms that cancel
    /// to a tenth of their size). Measured: 3e-8 N·s/m at |τ| ≈ 1e4 N, h = 1e-4, i.e.
    /// 3e-16 of |τ|/h.
    pub const ROUNDING: f64 = 1e-13;
}

/// A random robot near the default one, every mass perturbed; `rods`: with rod mass;
/// `drive`: with friction.
fn random_robot(rng: &mut Rng, conv: Convention, rods: bool, drive: bool) -> Robot {
    let mut d: Design = pgk_testkit::robot_near_default(rng);
    d.tool_point = [
        rng.range(-0.05, 0.05),
        rng.range(-0.05, 0.05),
        rng.range(0.0, 0.1),
    ];
    d.platform_mass = rng.range(4.0, 12.0);
    d.payload_mass = rng.range(0.5, 4.0);
    let mut p: Params = d.params();
    for i in 0..6 {
        if !rods {
            p.rod_mass[i] = 0.0;
        }
        if drive {
            p.viscous[i] = rng.range(0.0, 200.0);
            p.coulomb[i] = rng.range(0.0, 30.0);
        }
    }
    Robot::new(p, conv).unwrap()
}

/// The same robot without the drive's friction: its actuator forces are the rigid ones
/// whether or not `Robot::actuator_forces` includes the friction.
fn frictionless(r: &Robot) -> Robot {
    let mut p = *r.params();
    p.viscous = [0.0; 6];
    p.coulomb = [0.0; 6];
    Robot::new(p, r.convention()).unwrap()
}

/// A random state near home: pose, rates, accelerations, wrench.
fn random_state(rng: &mut Rng, conv: Convention) -> [Vector6<f64>; 4] {
    let [mut x, xd, xdd, w] = pgk_testkit::state_near_home(rng);
    if conv == Convention::Zxz {
        let psi = rng.range(-3.0, 3.0);
        x[3] = psi;
        x[4] = -psi + rng.range(-0.3, 0.3);
        x[5] = rng.range(0.2, 0.5);
    }
    [x.into(), xd.into(), xdd.into(), w.into()]
}

/// `a` against `b` column by column: within `tol` of the largest magnitude of `b`'s
/// column, plus `abs`.
fn close_columns(what: &str, a: &Matrix6<f64>, b: &Matrix6<f64>, tol: f64, abs: f64) {
    close_fd(what, a, &(*b, Matrix6::zeros()), tol, abs);
}

/// `a` against a finite difference `(value, error estimate)`: within `tol` of the largest
/// magnitude of the value's column, plus `abs`, plus the difference's own error estimate.
fn close_fd(what: &str, a: &Matrix6<f64>, fd: &(Matrix6<f64>, Matrix6<f64>), tol: f64, abs: f64) {
    let (b, est) = fd;
    for j in 0..6 {
        let scale = b.column(j).amax();
        for i in 0..6 {
            let e = (a[(i, j)] - b[(i, j)]).abs();
            assert!(
                e <= tol * scale + abs + est[(i, j)],
                "{what}[{i}][{j}]: {} vs {}, error {e:e}, column scale {scale:e}, \
                 difference's error estimate {:e}",
                a[(i, j)],
                b[(i, j)],
                est[(i, j)]
            );
        }
    }
}

/// What rounding in the differenced function's values `f` (magnitude `f_scale`) adds to a
/// central difference of step [`H`]: `tol::ROUNDING·f_scale/H`.
fn rounding(f_scale: f64) -> f64 {
    tol::ROUNDING * f_scale / H
}

/// Richardson-extrapolated central difference of `f` in direction `e_j` of argument
/// `v`, column `j`: `R(h) = (4·D(h/2) − D(h))/3` with
/// `D(h) = (f(v + h e_j) − f(v − h e_j))/(2h)`, and its error estimate `|R(h) − R(2h)|`
/// (the truncation error is O(h⁴), so R(2h)'s is sixteen times R(h)'s where it dominates).
fn richardson(
    f: &dyn Fn(&Vector6<f64>) -> Vector6<f64>,
    v: &Vector6<f64>,
    h: f64,
) -> (Matrix6<f64>, Matrix6<f64>) {
    let central = |j: usize, h: f64| {
        let (mut a, mut b) = (*v, *v);
        a[j] += h;
        b[j] -= h;
        (f(&a) - f(&b)) / (2.0 * h)
    };
    let (mut m, mut e) = (Matrix6::zeros(), Matrix6::zeros());
    for j in 0..6 {
        let (d1, d2, d4) = (central(j, h / 2.0), central(j, h), central(j, 2.0 * h));
        let r1 = (4.0 * d1 - d2) / 3.0;
        let r2 = (4.0 * d2 - d4) / 3.0;
        m.set_column(j, &r1);
        e.set_column(j, &(r1 - r2).abs());
    }
    (m, e)
}

const H: f64 = 1e-4;

/// The generated `residual_derivatives` (and its `…_massless_rods` variant) against the
/// interpreter on the derivation's own expressions.
fn interpreter(conv: Convention, seed: u64) {
    let (mut g, d) = derive(conv).unwrap();
    let dv = derivatives::derive(&mut g, &d).unwrap();
    let flat = |m: &[Vec<Id>]| -> Vec<Id> { m.iter().flatten().copied().collect() };
    let outs = [
        dv.residual.clone(),
        flat(&dv.d_pose),
        flat(&dv.d_vel),
        flat(&dv.d_acc),
        flat(&d.l),
        flat(&dv.d_qd_d_pose),
    ];
    let mut rng = Rng::new(seed);
    let mut cases = 0;
    for n in 0..40 {
        let rods = n % 2 == 0;
        let robot = random_robot(&mut rng, conv, rods, false);
        let p = *robot.params();
        let [x, xd, xdd, w] = random_state(&mut rng, conv).map(|v| -> [f64; 6] { v.into() });
        let tau: [f64; 6] = core::array::from_fn(|_| rng.range(-300.0, 300.0));
        let mut o = (
            [0.0; 6], [0.0; 36], [0.0; 36], [0.0; 36], [0.0; 36], [0.0; 36],
        );
        let mut reach = [0.0; 6];
        macro_rules! call {
            ($m:ident :: $f:ident) => {
                $m::$f(
                    &p, &x, &xd, &xdd, &w, &tau, &mut o.0, &mut o.1, &mut o.2, &mut o.3, &mut o.4,
                    &mut o.5, &mut reach,
                )
            };
        }
        match (conv, rods) {
            (Convention::Rpy, true) => call!(rpy::residual_derivatives),
            (Convention::Rpy, false) => call!(rpy::residual_derivatives_massless_rods),
            (Convention::Zxz, true) => call!(zxz::residual_derivatives),
            (Convention::Zxz, false) => call!(zxz::residual_derivatives_massless_rods),
        }
        if reach.iter().any(|r| *r < 0.0) {
            continue;
        }
        let mut env = Env::new();
        for (s, v) in param_values(&d.inputs, &p) {
            env.set(s, v);
        }
        env.set_all(&d.inputs.x, &x)
            .set_all(&d.inputs.xd, &xd)
            .set_all(&d.inputs.xdd, &xdd)
            .set_all(&d.inputs.wrench, &w)
            .set_all(&dv.tau, &tau);
        let mut against_interpreter = |what: &str, got: &[&[f64]]| {
            for (k, (roots, values)) in outs.iter().zip(got).enumerate() {
                let want = eval(&g, &d.lets, &mut env, roots).unwrap();
                let scale = want.iter().fold(1e-300_f64, |m, v| m.max(v.abs()));
                for (i, (a, b)) in values.iter().zip(&want).enumerate() {
                    assert!(
                        (a - b).abs() <= tol::INTERPRETER * scale,
                        "{conv:?} case {n} output {k}[{i}]: {what} {a}, interpreter {b}"
                    );
                }
            }
        };
        against_interpreter("generated", &[&o.0, &o.1, &o.2, &o.3, &o.4, &o.5]);
        // The checked API computes the same outputs in pieces (pgk-models' leg_kernels:
        // the platform's share, one leg kernel per leg, the chain rule).
        let rd = robot
            .residual_derivatives(&x.into(), &xd.into(), &xdd.into(), &w.into(), &tau.into())
            .unwrap();
        let row_major = |m: &Matrix6<f64>| m.transpose().as_slice().to_vec();
        let checked = [
            rd.residual.as_slice().to_vec(),
            row_major(&rd.d_pose),
            row_major(&rd.d_vel),
            row_major(&rd.d_acc),
            row_major(&(-rd.d_force.transpose())),
        ];
        let pieces: Vec<&[f64]> = checked.iter().map(Vec::as_slice).collect();
        against_interpreter("in pieces", &pieces);
        // ∂r/∂ẍ is the mass matrix of the pose-form Hessian.
        let m = robot.mass_matrix(&x.into()).unwrap();
        let m_d = Matrix6::from_row_slice(&o.3);
        close_columns("M", &m_d, &m, tol::FORMULATIONS, 0.0);
        cases += 1;
    }
    assert!(cases >= 30, "{cases} reachable cases");
}

#[test]
fn generated_equals_interpreter_rpy() {
    interpreter(Convention::Rpy, 1);
}

#[test]
fn generated_equals_interpreter_zxz() {
    interpreter(Convention::Zxz, 2);
}

/// Each derivative against Richardson-extrapolated central differences of the checked
/// function it differentiates: ∂τ/∂(x, ẋ, ẍ) of `actuator_forces` (of the frictionless
/// robot, the rigid forces) and, with friction, of the rigid forces plus
/// `Params::friction` at `q̇`; ∂ẍ/∂(x, ẋ, τ) of `forward_dynamics`; ∂r of
/// `generalized_forces − Lᵀ·τ`.
fn finite_differences(conv: Convention, seed: u64) {
    let mut rng = Rng::new(seed);
    let mut cases = 0;
    for n in 0..24 {
        let robot = random_robot(&mut rng, conv, n % 3 != 0, n % 2 == 0);
        let rigid = frictionless(&robot);
        let [x, xd, xdd, w] = random_state(&mut rng, conv);
        let Ok(dr) = robot.inverse_dynamics_derivatives_rigid(&x, &xd, &xdd, &w) else {
            continue;
        };
        let full = robot
            .inverse_dynamics_derivatives(&x, &xd, &xdd, &w)
            .unwrap();
        let tau_rigid = |x: &Vector6<f64>, xd: &Vector6<f64>, xdd: &Vector6<f64>| {
            rigid.actuator_forces(x, xd, xdd, &w).unwrap()
        };
        let tau_full = |x: &Vector6<f64>, xd: &Vector6<f64>, xdd: &Vector6<f64>| {
            let qd = robot.actuator_velocities(x, xd).unwrap();
            tau_rigid(x, xd, xdd) + Vector6::from_fn(|i, _| robot.params().friction(i, qd[i]))
        };
        let what = |s: &str| format!("{conv:?} case {n}: {s}");
        assert_eq!(dr.tau, tau_rigid(&x, &xd, &xdd), "{}", what("τ rigid"));
        for (name, d, f) in [
            (
                "rigid",
                &dr,
                &tau_rigid as &dyn Fn(&_, &_, &_) -> Vector6<f64>,
            ),
            ("with friction", &full, &tau_full),
        ] {
            let fd_x = richardson(&|v| f(v, &xd, &xdd), &x, H);
            let fd_xd = richardson(&|v| f(&x, v, &xdd), &xd, H);
            let fd_xdd = richardson(&|v| f(&x, &xd, v), &xdd, H);
            let (fd, abs) = (tol::FINITE_DIFFERENCES, rounding(d.tau.amax()));
            close_fd(&what(&format!("∂τ/∂x {name}")), &d.d_pose, &fd_x, fd, abs);
            close_fd(&what(&format!("∂τ/∂ẋ {name}")), &d.d_vel, &fd_xd, fd, abs);
            close_fd(&what(&format!("∂τ/∂ẍ {name}")), &d.d_acc, &fd_xdd, fd, abs);
        }
        let tol = tol::FINITE_DIFFERENCES * full.tau.amax();
        assert!(
            (full.tau - tau_full(&x, &xd, &xdd)).amax() <= tol,
            "{}",
            what("τ")
        );

        // Forward dynamics at the rigid τ plus a perturbation.
        let tau = dr.tau + Vector6::from_fn(|_, _| rng.range(-20.0, 20.0));
        let state = State { x, xd };
        let fwd = robot
            .forward_dynamics_derivatives(&state, &tau, &w)
            .unwrap();
        let acc = |x: &Vector6<f64>, xd: &Vector6<f64>, tau: &Vector6<f64>| {
            let s = State { x: *x, xd: *xd };
            robot.forward_dynamics(&s, tau, &w).unwrap()
        };
        assert_eq!(fwd.xdd, acc(&x, &xd, &tau), "{}", what("ẍ to the bit"));
        let (fd, abs) = (tol::FINITE_DIFFERENCES, rounding(fwd.xdd.amax()));
        let fd_x = richardson(&|v| acc(v, &xd, &tau), &x, H);
        let fd_xd = richardson(&|v| acc(&x, v, &tau), &xd, H);
        let fd_tau = richardson(&|v| acc(&x, &xd, v), &tau, H);
        close_fd(&what("∂ẍ/∂x"), &fwd.d_pose, &fd_x, fd, abs);
        close_fd(&what("∂ẍ/∂ẋ"), &fwd.d_vel, &fd_xd, fd, abs);
        close_fd(&what("∂ẍ/∂τ"), &fwd.d_force, &fd_tau, fd, abs);

        // With the drive's friction: the forward dynamics that inverts the full τ. At the
        // full τ of the state it gives back ẍ, and its derivatives are those of the
        // inverse function, (∂τ/∂ẍ)⁻¹ and −(∂τ/∂ẍ)⁻¹·∂τ/∂(x, ẋ).
        let fwf = robot
            .forward_dynamics_derivatives_with_friction(&state, &full.tau, &w)
            .unwrap();
        assert_eq!(
            robot
                .forward_dynamics_with_friction(&state, &full.tau, &w)
                .unwrap(),
            fwf.xdd,
            "{}",
            what("forward_dynamics_with_friction is the derivatives' ẍ")
        );
        let inv = full.d_acc.try_inverse().unwrap();
        let tol = tol::INVERSE;
        assert!(
            (fwf.xdd - xdd).amax() <= tol * xdd.amax(),
            "{}",
            what("ẍ with friction")
        );
        close_columns(&what("∂ẍ/∂τ = (∂τ/∂ẍ)⁻¹"), &fwf.d_force, &inv, tol, 0.0);
        close_columns(
            &what("∂ẍ/∂x = −(∂τ/∂ẍ)⁻¹·∂τ/∂x"),
            &fwf.d_pose,
            &(-inv * full.d_pose),
            tol,
            0.0,
        );
        close_columns(
            &what("∂ẍ/∂ẋ = −(∂τ/∂ẍ)⁻¹·∂τ/∂ẋ"),
            &fwf.d_vel,
            &(-inv * full.d_vel),
            tol,
            0.0,
        );
        // And against differences of forward_dynamics at the drives' force less friction.
        let acc_f = |x: &Vector6<f64>, xd: &Vector6<f64>, tau: &Vector6<f64>| {
            let qd = robot.actuator_velocities(x, xd).unwrap();
            let net = tau - Vector6::from_fn(|i, _| robot.params().friction(i, qd[i]));
            acc(x, xd, &net)
        };
        let abs = rounding(fwf.xdd.amax());
        let fd_x = richardson(&|v| acc_f(v, &xd, &tau), &x, H);
        let fd_xd = richardson(&|v| acc_f(&x, v, &tau), &xd, H);
        let fwf = robot
            .forward_dynamics_derivatives_with_friction(&state, &tau, &w)
            .unwrap();
        close_fd(&what("∂ẍ/∂x with friction"), &fwf.d_pose, &fd_x, fd, abs);
        close_fd(&what("∂ẍ/∂ẋ with friction"), &fwf.d_vel, &fd_xd, fd, abs);

        // The residual on its own, at that τ and a random ẍ.
        let res = robot.residual_derivatives(&x, &xd, &xdd, &w, &tau).unwrap();
        let r = |x: &Vector6<f64>, xd: &Vector6<f64>, xdd: &Vector6<f64>, tau: &Vector6<f64>| {
            let q = robot.generalized_forces(x, xd, xdd, &w).unwrap();
            q - robot.inverse_jacobian(x).unwrap().transpose() * tau
        };
        let r0 = r(&x, &xd, &xdd, &tau);
        assert!(
            (res.residual - r0).amax() <= 1e-11 * r0.amax().max(tau.amax()),
            "{}",
            what("r")
        );
        let fd_x = richardson(&|v| r(v, &xd, &xdd, &tau), &x, H);
        let fd_xd = richardson(&|v| r(&x, v, &xdd, &tau), &xd, H);
        let fd_xdd = richardson(&|v| r(&x, &xd, v, &tau), &xdd, H);
        let fd_tau = richardson(&|v| r(&x, &xd, &xdd, v), &tau, H);
        let abs = rounding(r0.amax().max(tau.amax()));
        close_fd(&what("∂r/∂x"), &res.d_pose, &fd_x, fd, abs);
        close_fd(&what("∂r/∂ẋ"), &res.d_vel, &fd_xd, fd, abs);
        close_fd(&what("∂r/∂ẍ"), &res.d_acc, &fd_xdd, fd, abs);
        close_fd(&what("∂r/∂τ"), &res.d_force, &fd_tau, fd, abs);
        cases += 1;
    }
    assert!(cases >= 18, "{cases} cases");
}

#[test]
fn finite_differences_rpy() {
    finite_differences(Convention::Rpy, 3);
}

#[test]
fn finite_differences_zxz() {
    finite_differences(Convention::Zxz, 4);
}

/// The derivatives refuse what the functions they differentiate refuse, with the same
/// errors.
#[test]
fn refusals_are_those_of_the_checked_functions() {
    let robot = Robot::new(Params::default(), Convention::Rpy).unwrap();
    let z = Vector6::zeros();
    let home = robot.home_pose();
    let mut nan = home;
    nan[2] = f64::NAN;
    let far = Vector6::new(0.0, 0.0, 5.0, 0.0, 0.0, 0.0);
    let mut singular = home;
    singular[4] = core::f64::consts::FRAC_PI_2;
    for x in [nan, far, singular] {
        let want = robot.actuator_forces(&x, &z, &z, &z).unwrap_err();
        for got in [
            robot.inverse_dynamics_derivatives(&x, &z, &z, &z),
            robot.inverse_dynamics_derivatives_rigid(&x, &z, &z, &z),
        ] {
            assert_eq!(got.unwrap_err(), want, "at {x:?}");
        }
        let s = State { x, xd: z };
        if let Err(want) = robot.forward_dynamics(&s, &z, &z) {
            assert_eq!(
                robot.forward_dynamics_derivatives(&s, &z, &z).unwrap_err(),
                want
            );
        }
        if let Err(want) = robot.generalized_forces(&x, &z, &z, &z) {
            assert_eq!(
                robot.residual_derivatives(&x, &z, &z, &z, &z).unwrap_err(),
                want
            );
        }
    }
    let mut bad = z;
    bad[3] = f64::INFINITY;
    assert_eq!(
        robot
            .residual_derivatives(&home, &z, &z, &z, &bad)
            .unwrap_err(),
        Error::NonFinite {
            argument: "tau",
            index: 3
        }
    );
    assert_eq!(
        robot
            .forward_dynamics_derivatives(&State { x: home, xd: z }, &bad, &z)
            .unwrap_err(),
        Error::NonFinite {
            argument: "tau",
            index: 3
        }
    );
}

/// The Coulomb term contributes no derivative: with Coulomb friction only, the
/// derivatives equal the rigid ones and τ differs by `F_c·sign(q̇)`.
#[test]
fn coulomb_friction_has_zero_derivative() {
    let p = Params {
        coulomb: [10.0, 20.0, 30.0, 40.0, 50.0, 60.0],
        ..Params::default()
    };
    let robot = Robot::new(p, Convention::Rpy).unwrap();
    let x = robot.home_pose();
    let xd = Vector6::new(0.1, -0.2, 0.05, 0.1, 0.0, -0.1);
    let z = Vector6::zeros();
    let full = robot.inverse_dynamics_derivatives(&x, &xd, &z, &z).unwrap();
    let rigid = robot
        .inverse_dynamics_derivatives_rigid(&x, &xd, &z, &z)
        .unwrap();
    assert_eq!(full.d_pose, rigid.d_pose);
    assert_eq!(full.d_vel, rigid.d_vel);
    let qd = robot.actuator_velocities(&x, &xd).unwrap();
    for i in 0..6 {
        assert!(qd[i] != 0.0);
        let want = rigid.tau[i] + p.coulomb[i] * qd[i].signum();
        assert!((full.tau[i] - want).abs() <= 1e-12 * want.abs());
    }
}
