//! The derivatives of the checked API (docs/model.md section 14) against the hand-written
//! reference (`pgk_reference`) differentiated independently: Richardson-extrapolated
//! central differences of the reference's actuator forces (with the drive's friction of
//! docs/model.md section 9 added at the reference's q̇) and of its forward dynamics
//! (`ẍ = M⁻¹·(Lᵀ·τ − Q(ẍ = 0))` from its own M, Q and L), on random robots with rod mass,
//! reflected rotor mass and friction, both conventions.
//!
//! Tolerances, relative to the largest magnitude of each column of the derivative (each
//! column has its own unit), with their reasons:
//!
//! | check | tolerance | why |
//! |---|---|---|
//! | every derivative | 1e-8 of the column + rounding + the difference's error estimate | truncation O(h⁴) of the extrapolated difference (h = 1e-4), below 1e-12 at most states; the reference's rounding (a few hundred ulps of its values, [`ROUNDING`]) divided by h; the estimate `|R(h) − R(2h)|` covers the most curved states |

#![allow(clippy::unwrap_used)]

use nalgebra::{Matrix6, Vector6};
use pgk_generated::{Convention, Design, Params, Robot, State};
use pgk_reference::Reference;
use pgk_testkit::Rng;

/// The relative tolerance of every derivative (see the table above).
const TOL: f64 = 1e-8;
/// The relative rounding of the reference's values that a difference divides by h.
const ROUNDING: f64 = 1e-13;
/// The difference step (m, rad, m/s, rad/s, m/s², rad/s², N).
const H: f64 = 1e-4;

/// A random robot near the default one with rod mass, rotor mass and friction.
fn random_params(rng: &mut Rng) -> Params {
    let mut d: Design = pgk_testkit::robot_near_default(rng);
    d.tool_point = [
        rng.range(-0.05, 0.05),
        rng.range(-0.05, 0.05),
        rng.range(0.0, 0.1),
    ];
    d.payload_mass = rng.range(0.5, 4.0);
    let mut p = d.params();
    for i in 0..6 {
        p.viscous[i] = rng.range(0.0, 200.0);
        p.coulomb[i] = rng.range(0.0, 30.0);
    }
    p
}

/// Richardson-extrapolated central difference of `f` in `v` (column `j` the direction
/// `e_j`) and its error estimate `|R(h) − R(2h)|`.
fn richardson(
    f: &dyn Fn(&Vector6<f64>) -> Option<Vector6<f64>>,
    v: &Vector6<f64>,
) -> Option<(Matrix6<f64>, Matrix6<f64>)> {
    let central = |j: usize, h: f64| -> Option<Vector6<f64>> {
        let (mut a, mut b) = (*v, *v);
        a[j] += h;
        b[j] -= h;
        Some((f(&a)? - f(&b)?) / (2.0 * h))
    };
    let (mut m, mut e) = (Matrix6::zeros(), Matrix6::zeros());
    for j in 0..6 {
        let (d1, d2, d4) = (central(j, H / 2.0)?, central(j, H)?, central(j, 2.0 * H)?);
        let r1 = (4.0 * d1 - d2) / 3.0;
        let r2 = (4.0 * d2 - d4) / 3.0;
        m.set_column(j, &r1);
        e.set_column(j, &(r1 - r2).abs());
    }
    Some((m, e))
}

fn close(what: &str, a: &Matrix6<f64>, fd: &(Matrix6<f64>, Matrix6<f64>), f_scale: f64) {
    let (b, est) = fd;
    for j in 0..6 {
        let scale = b.column(j).amax();
        for i in 0..6 {
            let e = (a[(i, j)] - b[(i, j)]).abs();
            let allowed = TOL * scale + ROUNDING * f_scale / H + est[(i, j)];
            assert!(
                e <= allowed,
                "{what}[{i}][{j}]: generated {}, reference {}, error {e:e}, allowed {allowed:e}",
                a[(i, j)],
                b[(i, j)]
            );
        }
    }
}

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

fn against_reference(conv: Convention, seed: u64) {
    let mut rng = Rng::new(seed);
    let mut cases = 0;
    for n in 0..30 {
        let p = random_params(&mut rng);
        let robot = Robot::new(p, conv).unwrap();
        let re = Reference::new(&p, conv);
        let [x, xd, xdd, w] = random_state(&mut rng, conv);
        let Ok(d) = robot.inverse_dynamics_derivatives(&x, &xd, &xdd, &w) else {
            continue;
        };
        // The reference's τ with the drive's friction at its q̇.
        let tau = |x: &Vector6<f64>, xd: &Vector6<f64>, xdd: &Vector6<f64>| {
            let t = re.actuator_forces(x, xd, xdd, &w).ok()?;
            let qd = re.actuator_velocities(x, xd).ok()?;
            Some(t + Vector6::from_fn(|i, _| p.friction(i, qd[i])))
        };
        let Some(fd_x) = richardson(&|v| tau(v, &xd, &xdd), &x) else {
            continue;
        };
        let fd_xd = richardson(&|v| tau(&x, v, &xdd), &xd).unwrap();
        let fd_xdd = richardson(&|v| tau(&x, &xd, v), &xdd).unwrap();
        let what = |s: &str| format!("{conv:?} case {n}: {s}");
        let f_scale = d.tau.amax();
        close(&what("∂τ/∂x"), &d.d_pose, &fd_x, f_scale);
        close(&what("∂τ/∂ẋ"), &d.d_vel, &fd_xd, f_scale);
        close(&what("∂τ/∂ẍ"), &d.d_acc, &fd_xdd, f_scale);

        // Forward dynamics at the rigid τ of the state plus a perturbation.
        let applied = robot
            .inverse_dynamics_derivatives_rigid(&x, &xd, &xdd, &w)
            .unwrap()
            .tau
            + Vector6::from_fn(|_, _| rng.range(-20.0, 20.0));
        let f = robot
            .forward_dynamics_derivatives(&State { x, xd }, &applied, &w)
            .unwrap();
        let acc = |x: &Vector6<f64>, xd: &Vector6<f64>, tau: &Vector6<f64>| {
            let m = re.mass_matrix(x).ok()?;
            let bias = re.generalized_forces(x, xd, &Vector6::zeros(), &w).ok()?;
            let l = re.inverse_jacobian(x).ok()?;
            m.cholesky().map(|c| c.solve(&(l.transpose() * tau - bias)))
        };
        let f_scale = f.xdd.amax();
        let fd_x = richardson(&|v| acc(v, &xd, &applied), &x).unwrap();
        let fd_xd = richardson(&|v| acc(&x, v, &applied), &xd).unwrap();
        let fd_tau = richardson(&|v| acc(&x, &xd, v), &applied).unwrap();
        close(&what("∂ẍ/∂x"), &f.d_pose, &fd_x, f_scale);
        close(&what("∂ẍ/∂ẋ"), &f.d_vel, &fd_xd, f_scale);
        close(&what("∂ẍ/∂τ"), &f.d_force, &fd_tau, f_scale);
        // With the drive's friction: the drives' force less the friction at the reference's q̇.
        let f = robot
            .forward_dynamics_derivatives_with_friction(&State { x, xd }, &applied, &w)
            .unwrap();
        let acc_f = |x: &Vector6<f64>, xd: &Vector6<f64>, tau: &Vector6<f64>| {
            let qd = re.actuator_velocities(x, xd).ok()?;
            acc(
                x,
                xd,
                &(tau - Vector6::from_fn(|i, _| p.friction(i, qd[i]))),
            )
        };
        let f_scale = f.xdd.amax();
        let fd_x = richardson(&|v| acc_f(v, &xd, &applied), &x).unwrap();
        let fd_xd = richardson(&|v| acc_f(&x, v, &applied), &xd).unwrap();
        close(&what("∂ẍ/∂x with friction"), &f.d_pose, &fd_x, f_scale);
        close(&what("∂ẍ/∂ẋ with friction"), &f.d_vel, &fd_xd, f_scale);
        cases += 1;
    }
    assert!(cases >= 20, "{cases} cases");
}

#[test]
fn derivatives_equal_the_reference_differentiated_rpy() {
    against_reference(Convention::Rpy, 41);
}

#[test]
fn derivatives_equal_the_reference_differentiated_zxz() {
    against_reference(Convention::Zxz, 42);
}
