//! CasADi's parametric inverse dynamics against pgk's Rust API, in one process
//! (BENCHMARKS.md, "CasADi against pgk", its parametric subsection). Both read every
//! robot number at run time: `pgk_generated::Robot` from its `Params`, CasADi's functions
//! (`benches/casadi/generate.py --parametric`) from the input vector `p`, filled here
//! from the same `Params` (`pgk_cbench::casadi::parameters`).
//!
//! First the check, at the 64 states of `benches/common/` (near home, random rates,
//! accelerations and wrench): each CasADi model's τ, ∂τ/∂x, ∂τ/∂ẋ and ∂τ/∂ẍ against
//! `Robot::inverse_dynamics_derivatives_rigid`, and each model's τ alone against
//! `Robot::actuator_forces`, the largest difference per block relative to the block's
//! largest magnitude, above 1e-9 a panic; for the default robot (timed) and for one with
//! other masses, inertia, tool point, gravity and nonzero rotor masses (checked only, that
//! `p` is read). Then each pair in alternating blocks (`benches/common/paired.rs`): the
//! median time per state of each side and the ratio CasADi / pgk's median and quartiles
//! over the blocks.
//!
//! Compiled in only when `PGK_CASADI_PARAMETRIC_C` was set at build time (pgk-cbench's
//! build script); without it this prints so and exits. Run:
//! `benches/casadi/run_parametric.sh`.

#![allow(missing_docs, clippy::unwrap_used)]

#[cfg(not(pgk_casadi_parametric))]
fn main() {
    println!(
        "casadi_parametric: PGK_CASADI_PARAMETRIC_C was not set at build time, nothing to run \
         (benches/casadi/run_parametric.sh)"
    );
}

#[cfg(pgk_casadi_parametric)]
#[path = "../../common/mod.rs"]
#[allow(dead_code, reason = "generated_tau is the root benches'")]
mod common;
#[cfg(pgk_casadi_parametric)]
#[path = "../../common/paired.rs"]
#[allow(dead_code, reason = "this bench times whole blocks, paired_blocks")]
mod paired;

#[cfg(pgk_casadi_parametric)]
fn main() {
    parametric::run();
}

#[cfg(pgk_casadi_parametric)]
mod parametric {
    use std::hint::black_box;

    use pgk_cbench::build_info;
    use pgk_cbench::casadi::{Casadi, Jacobians, Model, parameters};
    use pgk_generated::{
        Convention, DynamicState, Error, InverseDynamicsDerivatives, Matrix6, Params, Robot,
        Vector6,
    };

    use super::common::{Case, STATES, states};
    use super::paired::paired_blocks;

    /// The largest agreed difference, relative to a block's largest magnitude.
    const TOLERANCE: f64 = 1e-9;

    /// The largest `|a − b|` over a block, relative to the block's largest `|a|`.
    fn relative(a: impl Iterator<Item = f64> + Clone, b: impl Iterator<Item = f64>) -> f64 {
        let scale = a.clone().fold(0.0, |m: f64, v| m.max(v.abs()));
        let d = a.zip(b).fold(0.0, |m: f64, (u, v)| m.max((u - v).abs()));
        d / scale
    }

    /// pgk's 6×6 (nalgebra, indexed (row, column)) against CasADi's column-major one.
    fn matrix(p: &Matrix6<f64>, c: &[f64; 36]) -> f64 {
        let pgk = (0..36).map(|k| p[(k % 6, k / 6)]);
        relative(pgk, c.iter().copied())
    }

    /// The check of one model at `robot`'s states; prints the worst differences, panics
    /// above [`TOLERANCE`]. Returns how many states were checked.
    fn check(
        casadi: &mut Casadi,
        name: &str,
        robot: &Robot,
        params: &Params,
        cases: &[Case],
        model: Model,
    ) -> usize {
        let p = parameters(params);
        let mut worst = [0.0_f64; 5];
        let mut checked = 0;
        let v = Vector6::from;
        for k in cases {
            let Ok(d) =
                robot.inverse_dynamics_derivatives_rigid(&v(k.x), &v(k.xd), &v(k.xdd), &v(k.w))
            else {
                continue;
            };
            let forces = robot
                .actuator_forces(&v(k.x), &v(k.xd), &v(k.xdd), &v(k.w))
                .unwrap();
            let mut c = Jacobians::ZERO;
            casadi.jac3(model, [&k.x, &k.xd, &k.xdd, &k.w], &p, &mut c);
            let mut tau = [0.0; 6];
            casadi.tau(model, [&k.x, &k.xd, &k.xdd, &k.w], &p, &mut tau);
            let got = [
                relative(d.tau.iter().copied(), c.tau.iter().copied()),
                matrix(&d.d_pose, &c.d_pose),
                matrix(&d.d_vel, &c.d_vel),
                matrix(&d.d_acc, &c.d_acc),
                relative(forces.iter().copied(), tau.iter().copied()),
            ];
            for (w, g) in worst.iter_mut().zip(got) {
                // NaN propagates as a failure.
                *w = if g.is_nan() { f64::NAN } else { w.max(g) };
            }
            checked += 1;
        }
        println!(
            "check of {name} over {checked} states: largest difference relative to the block's \
             largest value: tau {:.1e}, dtau/dx {:.1e}, dtau/dxd {:.1e}, dtau/dxdd {:.1e}; \
             its tau alone against actuator_forces {:.1e}",
            worst[0], worst[1], worst[2], worst[3], worst[4]
        );
        assert!(
            checked > 0 && worst.iter().all(|&w| w <= TOLERANCE),
            "{name}: CasADi and pgk differ by more than {TOLERANCE:e}"
        );
        checked
    }

    /// The default robot with other numbers everywhere `p` has one but the geometry:
    /// masses, inertia, tool point, gravity, rotor masses.
    fn other_robot() -> Params {
        Params {
            slider_mass: [1.2, 1.7, 1.4, 1.9, 1.1, 1.6],
            rotor_mass: [0.3, 0.2, 0.4, 0.25, 0.35, 0.15],
            platform_mass: 6.5,
            inertia: [0.21, 0.28, 0.4],
            payload_mass: 3.5,
            tool: [0.01, -0.02, 0.07],
            gravity: 9.79,
            ..Params::default()
        }
    }

    pub fn run() {
        println!(
            "C: {} (CasADi's file: {})",
            build_info::C_COMPILER,
            env!("PGK_CASADI_C_FLAGS")
        );
        println!("Rust: {} ({})", build_info::RUSTC, build_info::RUST_FLAGS);
        let mut casadi = Casadi::new().unwrap();
        let cases = states(Convention::Rpy);
        assert_eq!(cases.len(), STATES);
        let (ne, lag) = (Model::NewtonEuler, Model::Lagrangian);
        let params = Params::default();
        let robot = Robot::new(params, Convention::Rpy).unwrap();
        for (name, model) in [("casadi_par_id_jac3", ne), ("casadi_par_lag_id_jac3", lag)] {
            let n = check(&mut casadi, name, &robot, &params, &cases, model);
            assert_eq!(n, STATES, "pgk refused a state of the default robot");
        }
        let other = other_robot();
        let other_robot = Robot::new(other, Convention::Rpy).unwrap();
        for (name, model) in [
            ("casadi_par_id_jac3, other robot", ne),
            ("casadi_par_lag_id_jac3, other robot", lag),
        ] {
            check(&mut casadi, name, &other_robot, &other, &cases, model);
        }

        let p = parameters(&params);
        let v = Vector6::from;
        let dynamic: Vec<DynamicState> = cases
            .iter()
            .map(|k| DynamicState {
                x: v(k.x),
                xd: v(k.xd),
                xdd: v(k.xdd),
                wrench: v(k.w),
            })
            .collect();
        let mut batch_out: Vec<Result<InverseDynamicsDerivatives, Error>> =
            vec![Err(Error::NonFiniteResult); STATES];
        // The batched call gives the per-call results (pgk-generated's tests: to the bit).
        robot.inverse_dynamics_derivatives_rigid_batch(&dynamic, &mut batch_out);
        for (s, b) in dynamic.iter().zip(&batch_out) {
            let one = robot.inverse_dynamics_derivatives_rigid(&s.x, &s.xd, &s.xdd, &s.wrench);
            assert_eq!(b, &one, "the batched call differs from the per-call one");
        }
        println!();
        println!(
            "| pgk (Rust, parametric) | CasADi (C, parametric) | pgk (ns) | CasADi (ns) | CasADi / pgk (median, quartiles) |"
        );
        println!("|---|---|---:|---:|---:|");
        let row = |pgk: &str, cas: &str, a: &mut dyn FnMut(), b: &mut dyn FnMut()| {
            let (ta, tb, r) = paired_blocks(a, b);
            println!(
                "| {pgk} | {cas} | {ta:.0} | {tb:.0} | {:.2}× ({:.2}–{:.2}) |",
                r[1], r[0], r[2]
            );
        };
        let mut derivatives = || {
            for s in &dynamic {
                black_box(robot.inverse_dynamics_derivatives_rigid(
                    black_box(&s.x),
                    &s.xd,
                    &s.xdd,
                    &s.wrench,
                ))
                .unwrap();
            }
        };
        let mut batch = || {
            robot.inverse_dynamics_derivatives_rigid_batch(black_box(&dynamic), &mut batch_out);
            black_box(&batch_out);
        };
        let mut forces = || {
            for s in &dynamic {
                black_box(robot.actuator_forces(black_box(&s.x), &s.xd, &s.xdd, &s.wrench))
                    .unwrap();
            }
        };
        let jac3 = |model: Model, casadi: &mut Casadi| {
            let mut o = Jacobians::ZERO;
            for k in &cases {
                casadi.jac3(model, [black_box(&k.x), &k.xd, &k.xdd, &k.w], &p, &mut o);
                black_box(&o);
            }
        };
        let tau = |model: Model, casadi: &mut Casadi| {
            let mut o = [0.0; 6];
            for k in &cases {
                casadi.tau(model, [black_box(&k.x), &k.xd, &k.xdd, &k.w], &p, &mut o);
                black_box(&o);
            }
        };
        let c = &mut casadi;
        row(
            "`inverse_dynamics_derivatives_rigid`",
            "`casadi_par_id_jac3`",
            &mut derivatives,
            &mut || jac3(ne, c),
        );
        row(
            "`inverse_dynamics_derivatives_rigid`",
            "`casadi_par_lag_id_jac3`",
            &mut derivatives,
            &mut || jac3(lag, c),
        );
        row(
            "`inverse_dynamics_derivatives_rigid_batch` (per state)",
            "`casadi_par_id_jac3`",
            &mut batch,
            &mut || jac3(ne, c),
        );
        row(
            "`inverse_dynamics_derivatives_rigid_batch` (per state)",
            "`casadi_par_lag_id_jac3`",
            &mut batch,
            &mut || jac3(lag, c),
        );
        row(
            "`actuator_forces`",
            "`casadi_par_id`",
            &mut forces,
            &mut || tau(ne, c),
        );
        row(
            "`actuator_forces`",
            "`casadi_par_lag_id`",
            &mut forces,
            &mut || tau(lag, c),
        );
    }
}
