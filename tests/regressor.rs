//! The regressor `Y(x, ẋ, ẍ)` of the standard parameters (docs/model.md section 15)
//! against the actuator forces: `Y·π` equals the rigid forces of `Robot::actuator_forces_rigid`
//! plus `Params::friction` (added here explicitly to the rigid forces, which leave the
//! friction out), and the reference's forces plus friction, on random robots
//! with massive rods, an off-axis tool point and friction, in both conventions; and the
//! platform's columns for a full inertia tensor and an arbitrary first moment against the
//! Newton–Euler equations about P written out here.

#![allow(clippy::unwrap_used, missing_docs)]

use nalgebra::{Matrix3, SVector, Vector3, Vector6};
use pgk_generated::standard::{self, STANDARD, index};
use pgk_generated::{Convention, Params, Robot};
use pgk_reference::Reference;
use pgk_testkit::{Rng, robot_near_default, state_near_home};

/// Y·π against the forces: sums of a few dozen terms of the same size, a few ulps each.
const TOL: f64 = 1e-12;

fn random_params(rng: &mut Rng) -> Params {
    let mut p = robot_near_default(rng).params();
    p.tool = [
        rng.range(-0.05, 0.05),
        rng.range(-0.05, 0.05),
        rng.range(0.0, 0.1),
    ];
    p.payload_mass = rng.range(0.5, 3.0);
    for i in 0..6 {
        p.viscous[i] = rng.range(0.0, 40.0);
        p.coulomb[i] = rng.range(0.0, 10.0);
    }
    p
}

struct Case {
    x: Vector6<f64>,
    xd: Vector6<f64>,
    xdd: Vector6<f64>,
}

fn random_case(rng: &mut Rng, conv: Convention) -> Case {
    let [mut x, xd, xdd, _] = state_near_home(rng);
    if conv == Convention::Zxz {
        x[5] += 0.5; // θ away from the convention's singularity
    }
    Case {
        x: x.into(),
        xd: xd.into(),
        xdd: xdd.into(),
    }
}

fn rel(a: &Vector6<f64>, b: &Vector6<f64>) -> f64 {
    (a - b).amax() / b.amax().max(1.0)
}

#[test]
fn y_times_pi_is_the_actuator_forces_with_friction() {
    let mut rng = Rng::new(2801);
    let zero = Vector6::zeros();
    for conv in [Convention::Rpy, Convention::Zxz] {
        let mut worst = (0.0_f64, 0.0_f64);
        for case in 0..200 {
            let p = random_params(&mut rng);
            let robot = Robot::new(p, conv).unwrap();
            let reference = Reference::new(&p, conv);
            let c = random_case(&mut rng, conv);
            let pi = SVector::<f64, STANDARD>::from(standard::from_params(&p));
            let y = robot.regressor(&c.x, &c.xd, &c.xdd).unwrap();
            let tau_y = y * pi;
            let qd = robot.actuator_velocities(&c.x, &c.xd).unwrap();
            let friction = Vector6::from_fn(|i, _| p.friction(i, qd[i]));
            let rigid = robot
                .actuator_forces_rigid(&c.x, &c.xd, &c.xdd, &zero)
                .unwrap();
            let by_ref = reference
                .actuator_forces(&c.x, &c.xd, &c.xdd, &zero)
                .unwrap();
            let (e_gen, e_ref) = (
                rel(&tau_y, &(rigid + friction)),
                rel(&tau_y, &(by_ref + friction)),
            );
            assert!(
                e_gen <= TOL,
                "{conv:?} case {case}: {e_gen:e} against actuator_forces"
            );
            assert!(
                e_ref <= TOL,
                "{conv:?} case {case}: {e_ref:e} against the reference"
            );
            worst = (worst.0.max(e_gen), worst.1.max(e_ref));
        }
        println!(
            "{conv:?}: worst relative error {:.1e} (generated), {:.1e} (reference)",
            worst.0, worst.1
        );
    }
}

/// Newton–Euler about P for a rigid body of mass `m`, first moment `h` and inertia `i`
/// about P (both oxyz): the wrench `(F, N)` the rods must apply, in OXYZ.
fn newton_euler_about_p(
    (m, h, i): (f64, Vector3<f64>, Matrix3<f64>),
    r: &Matrix3<f64>,
    (a, w, e): (Vector3<f64>, Vector3<f64>, Vector3<f64>),
    g: f64,
) -> Vector6<f64> {
    let hw = r * h;
    let iw = r * i * r.transpose();
    let ag = a + Vector3::new(0.0, 0.0, g);
    let f = m * ag + e.cross(&hw) + w.cross(&w.cross(&hw));
    let n = iw * e + w.cross(&(iw * w)) + hw.cross(&ag);
    Vector6::new(f[0], f[1], f[2], n[0], n[1], n[2])
}

#[test]
fn platform_columns_hold_a_full_inertia_tensor() {
    let mut rng = Rng::new(2802);
    for conv in [Convention::Rpy, Convention::Zxz] {
        for case in 0..50 {
            let p = random_params(&mut rng);
            let robot = Robot::new(p, conv).unwrap();
            let reference = Reference::new(&p, conv);
            let c = random_case(&mut rng, conv);
            let y = robot.regressor(&c.x, &c.xd, &c.xdd).unwrap();
            let m = rng.range(1.0, 10.0);
            let h = Vector3::from_fn(|_, _| rng.range(-0.5, 0.5));
            let mut i = Matrix3::from_fn(|_, _| rng.range(-0.1, 0.1));
            i = i * i.transpose() + Matrix3::identity() * 0.2;
            let mut pi = SVector::<f64, STANDARD>::zeros();
            pi[index::PLATFORM_MASS] = m;
            for k in 0..3 {
                pi[index::FIRST_MOMENT + k] = h[k];
            }
            for (n, (a, b)) in [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)]
                .into_iter()
                .enumerate()
            {
                pi[index::INERTIA + n] = i[(a, b)];
            }
            let tau_y = y * pi;
            let rot = reference.rotation(&c.x);
            let w = reference.angular_velocity(&c.x, &c.xd).unwrap();
            let e = reference.angular_acceleration(&c.x, &c.xd, &c.xdd).unwrap();
            let a = Vector3::new(c.xdd[0], c.xdd[1], c.xdd[2]);
            let wrench = newton_euler_about_p((m, h, i), &rot, (a, w, e), p.gravity);
            let jt = robot.twist_jacobian(&c.x).unwrap().transpose();
            let tau = jt.lu().solve(&wrench).unwrap();
            let err = rel(&tau_y, &tau);
            assert!(err <= 1e-10, "{conv:?} case {case}: {err:e}");
        }
    }
}

#[test]
fn params_from_pi_where_representable() {
    let mut rng = Rng::new(2803);
    let p = random_params(&mut rng);
    let pi = standard::from_params(&p);
    let mut back = Params {
        tool: p.tool,
        ..Params::default()
    };
    let un = standard::to_params(&pi, &mut back);
    for k in 0..3 {
        assert!((back.inertia[k] - p.inertia[k]).abs() < 1e-14);
        assert!(un.first_moment[k].abs() < 1e-14 && un.products[k].abs() < 1e-14);
    }
    assert_eq!(
        (back.rod_mass, back.viscous, back.coulomb),
        (p.rod_mass, p.viscous, p.coulomb)
    );
    // A first moment off −m·p and products of inertia are named, not written.
    let mut pi2 = pi;
    pi2[index::FIRST_MOMENT] += 0.1;
    pi2[index::INERTIA + 1] += 0.01;
    let un = standard::to_params(&pi2, &mut back);
    assert!((un.first_moment[0] - 0.1).abs() < 1e-14 && (un.products[0] - 0.01).abs() < 1e-14);
}

/// The base regressor `W` (pgk_sim's, the base columns of `Y`): `W·π_base` equals the
/// actuator forces with friction to [`TOL`] on random robots of each convention, its
/// buffer-reusing form writes the same bits as the allocating one, and
/// `Robot::regressor_into` over a buffer full of NaN writes `Robot::regressor`'s bits.
#[test]
fn base_regressor_times_base_values_is_the_actuator_forces() {
    use pgk_sim::identify::{base_parameters, base_regressor, base_regressor_into};
    let mut rng = Rng::new(2802);
    let zero = Vector6::zeros();
    for conv in [Convention::Rpy, Convention::Zxz] {
        let mut w_reused = nalgebra::DMatrix::zeros(0, 0);
        let mut y_reused = pgk_generated::Regressor::from_element(f64::NAN);
        let mut worst = 0.0_f64;
        for robot_case in 0..4 {
            let p = random_params(&mut rng);
            let robot = Robot::new(p, conv).unwrap();
            let center = [
                0.0,
                0.0,
                0.35,
                0.0,
                0.0,
                if conv == Convention::Zxz { 0.5 } else { 0.0 },
            ];
            let base = base_parameters(&robot, &center).unwrap();
            assert_eq!(base.len(), 40, "{conv:?} robot {robot_case}");
            let values = nalgebra::DVector::from_vec(base.values(&standard::from_params(&p)));
            for case in 0..25 {
                let c = random_case(&mut rng, conv);
                let (x, xd, xdd) = (c.x.into(), c.xd.into(), c.xdd.into());
                let w = base_regressor(&robot, &base, &x, &xd, &xdd).unwrap();
                base_regressor_into(&robot, &base, &x, &xd, &xdd, &mut w_reused).unwrap();
                assert_eq!(w.shape(), (6, 40));
                assert!(
                    w.iter()
                        .zip(w_reused.iter())
                        .all(|(a, b)| a.to_bits() == b.to_bits())
                );
                let y = robot.regressor(&c.x, &c.xd, &c.xdd).unwrap();
                robot
                    .regressor_into(&c.x, &c.xd, &c.xdd, &mut y_reused)
                    .unwrap();
                assert!(
                    y.iter()
                        .zip(y_reused.iter())
                        .all(|(a, b)| a.to_bits() == b.to_bits())
                );
                for (b, &k) in base.columns.iter().enumerate() {
                    assert_eq!(w.column(b), y.column(k), "{conv:?} base column {b}");
                }
                let tau_w = Vector6::from_iterator((&w * &values).iter().copied());
                let qd = robot.actuator_velocities(&c.x, &c.xd).unwrap();
                let friction = Vector6::from_fn(|i, _| p.friction(i, qd[i]));
                let rigid = robot
                    .actuator_forces_rigid(&c.x, &c.xd, &c.xdd, &zero)
                    .unwrap();
                let e = rel(&tau_w, &(rigid + friction));
                assert!(e <= TOL, "{conv:?} robot {robot_case} case {case}: {e:e}");
                worst = worst.max(e);
            }
        }
        println!("{conv:?}: W·π_base, worst relative error {worst:.1e}");
        // A refused state is refused by both forms alike.
        let robot = Robot::new(Params::default(), conv).unwrap();
        let far = Vector6::new(0.0, 0.0, 5.0, 0.0, 0.0, 0.5);
        assert_eq!(
            robot.regressor_into(&far, &zero, &zero, &mut y_reused),
            robot.regressor(&far, &zero, &zero).map(|_| ())
        );
    }
}

/// `Robot::regressor_batch` equals `Robot::regressor` state by state to the bit, errors
/// included, with the AVX2 copy of the lanes and the baseline one: random robots (massive
/// rods, friction), 4·k + 3 states so that a tail goes through the scalar call, an
/// unreachable, a non-finite and (zxz) an orientation-singular state inside the groups,
/// over outputs that already hold matrices and errors.
#[test]
fn batched_regressor_is_the_scalar_one_to_the_bit() {
    use pgk_generated::{DynamicState, Error, Regressor, with_baseline_lanes};
    let mut rng = Rng::new(2803);
    for conv in [Convention::Rpy, Convention::Zxz] {
        for robot_case in 0..3 {
            let p = random_params(&mut rng);
            let robot = Robot::new(p, conv).unwrap();
            let mut states: Vec<DynamicState> = (0..23)
                .map(|_| {
                    let c = random_case(&mut rng, conv);
                    DynamicState {
                        x: c.x,
                        xd: c.xd,
                        xdd: c.xdd,
                        wrench: Vector6::zeros(),
                    }
                })
                .collect();
            states[1].x[2] = 5.0;
            states[6].xd[3] = f64::NAN;
            if conv == Convention::Zxz {
                states[9].x[4] = 0.0;
            }
            let scalar: Vec<Result<Regressor, Error>> = states
                .iter()
                .map(|s| robot.regressor(&s.x, &s.xd, &s.xdd))
                .collect();
            assert!(scalar[1].is_err() && scalar[6].is_err());
            assert!(scalar.iter().filter(|r| r.is_ok()).count() >= 18);
            for baseline in [false, true] {
                let mut out: Vec<Result<Regressor, Error>> = (0..states.len())
                    .map(|k| {
                        if k % 2 == 0 {
                            Ok(Regressor::from_element(f64::NAN))
                        } else {
                            Err(Error::NonFiniteResult)
                        }
                    })
                    .collect();
                let mut run = || robot.regressor_batch(&states, &mut out);
                if baseline {
                    with_baseline_lanes(run);
                } else {
                    run();
                }
                for (k, (b, s)) in out.iter().zip(&scalar).enumerate() {
                    let same = match (b, s) {
                        (Ok(b), Ok(s)) => b
                            .iter()
                            .zip(s.iter())
                            .all(|(u, v)| u.to_bits() == v.to_bits()),
                        (Err(b), Err(s)) => b == s,
                        _ => false,
                    };
                    assert!(
                        same,
                        "{conv:?} robot {robot_case} state {k} (baseline {baseline})"
                    );
                }
            }
        }
    }
}
