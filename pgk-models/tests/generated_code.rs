//! Compiles the snapshot files as Rust and runs them: every generated function must agree
//! with the engine's interpreter on the same DAG to 1e-12 (relative to the output's
//! scale), and the two-link arm must match its textbook closed form and the physics
//! identities (M symmetric positive definite, Ṁ − 2C skew-symmetric).

#![allow(clippy::unwrap_used, missing_docs)]

mod pendulum {
    include!("snapshots/pendulum.rs");
}
mod two_link {
    include!("snapshots/two_link.rs");
}
mod sharing {
    include!("snapshots/sharing.rs");
}
#[path = "sharing_model.rs"]
mod sharing_model;

use pgk_models::{self as models, Model};
use pgk_symbolic::Env;
use pgk_testkit::Rng;

/// Interpreter and generated code evaluate the same expressions in different orders, so
/// they agree to a few ulps of the largest term; 1e-12 relative leaves room for that.
const INTERP_TOL: f64 = 1e-12;

/// Evaluates the model's function `name` with the interpreter.
fn interp(model: &Model, name: &str, inputs: &[(&[pgk_symbolic::Symbol], &[f64])]) -> Vec<f64> {
    let f = model.functions.iter().find(|f| f.name == name).unwrap();
    let mut env = Env::new();
    for (syms, vals) in inputs {
        env.set_all(syms, vals);
    }
    let roots: Vec<_> = f.outputs[0].values.clone();
    model.graph.eval(&roots, &env).unwrap()
}

fn assert_close(a: &[f64], b: &[f64], what: &str) {
    let scale = b.iter().fold(1.0_f64, |m, x| m.max(x.abs()));
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= INTERP_TOL * scale,
            "{what}[{i}]: generated {x}, interpreter {y}"
        );
    }
}

fn syms(model: &Model, names: &[&str]) -> Vec<pgk_symbolic::Symbol> {
    names
        .iter()
        .map(|n| model.graph.lookup(n).unwrap())
        .collect()
}

#[test]
fn pendulum_matches_interpreter() {
    let model = models::pendulum::model().unwrap();
    let (q, qd, qdd) = (
        syms(&model, &["theta"]),
        syms(&model, &["theta_d"]),
        syms(&model, &["theta_dd"]),
    );
    let ps = syms(&model, &models::pendulum::PARAMS);
    let mut rng = Rng::new(7);
    for _ in 0..200 {
        let x = [rng.range(-3.0, 3.0)];
        let v = [rng.range(-5.0, 5.0)];
        let a = [rng.range(-5.0, 5.0)];
        let p = [rng.range(0.1, 3.0), rng.range(0.1, 2.0), 9.81];
        let mut m = [0.0; 1];
        pendulum::mass_matrix(&x, &p, &mut m);
        assert_close(
            &m,
            &interp(&model, "mass_matrix", &[(&q, &x), (&ps, &p)]),
            "M",
        );
        let mut tau = [0.0; 1];
        let mut gr = [0.0; 1];
        pendulum::gravity(&x, &p, &mut gr);
        assert_close(&gr, &interp(&model, "gravity", &[(&q, &x), (&ps, &p)]), "G");
        assert!((gr[0] - p[0] * p[2] * p[1] * x[0].sin()).abs() <= 1e-12 * gr[0].abs().max(1.0));
        let mut cv = [1.0; 1];
        pendulum::coriolis_vector(&x, &v, &p, &mut cv);
        assert_eq!(cv[0], 0.0, "one degree of freedom has no Coriolis term");
        pendulum::inverse_dynamics(&x, &v, &a, &p, &mut tau);
        let want = interp(
            &model,
            "inverse_dynamics",
            &[(&q, &x), (&qd, &v), (&qdd, &a), (&ps, &p)],
        );
        assert_close(&tau, &want, "Q");
        // Closed form: m l² θ̈ + m g l sin θ.
        let closed = p[0] * p[1] * p[1] * a[0] + p[0] * p[2] * p[1] * x[0].sin();
        assert!((tau[0] - closed).abs() <= 1e-12 * closed.abs().max(1.0));
    }
}

#[test]
fn two_link_matches_interpreter_and_closed_form() {
    let model = models::two_link::model().unwrap();
    let q = syms(&model, &["q1", "q2"]);
    let qd = syms(&model, &["q1_d", "q2_d"]);
    let qdd = syms(&model, &["q1_dd", "q2_dd"]);
    let ps = syms(&model, &models::two_link::PARAMS);
    let mut rng = Rng::new(11);
    for _ in 0..300 {
        let x = [rng.range(-3.0, 3.0), rng.range(-3.0, 3.0)];
        let v = [rng.range(-4.0, 4.0), rng.range(-4.0, 4.0)];
        let a = [rng.range(-4.0, 4.0), rng.range(-4.0, 4.0)];
        let [l1, lc1, lc2, m1, m2, i1, i2] = core::array::from_fn(|_| rng.range(0.1, 2.0));
        let p = [l1, lc1, lc2, m1, m2, i1, i2, 9.81];
        let inputs2: [(&[_], &[f64]); 2] = [(&q, &x), (&ps, &p)];
        let inputs3: [(&[_], &[f64]); 3] = [(&q, &x), (&qd, &v), (&ps, &p)];
        let inputs4: [(&[_], &[f64]); 4] = [(&q, &x), (&qd, &v), (&qdd, &a), (&ps, &p)];

        let mut m = [0.0; 4];
        two_link::mass_matrix(&x, &p, &mut m);
        assert_close(&m, &interp(&model, "mass_matrix", &inputs2), "M");
        let mut c = [0.0; 4];
        two_link::coriolis_matrix(&x, &v, &p, &mut c);
        assert_close(&c, &interp(&model, "coriolis_matrix", &inputs3), "C");
        let mut cv = [0.0; 2];
        two_link::coriolis_vector(&x, &v, &p, &mut cv);
        assert_close(&cv, &interp(&model, "coriolis_vector", &inputs3), "C·q̇");
        let mut gr = [0.0; 2];
        two_link::gravity(&x, &p, &mut gr);
        assert_close(&gr, &interp(&model, "gravity", &inputs2), "G");
        let mut tau = [0.0; 2];
        two_link::inverse_dynamics(&x, &v, &a, &p, &mut tau);
        assert_close(&tau, &interp(&model, "inverse_dynamics", &inputs4), "Q");

        // Textbook closed form of the mass matrix and the Coriolis vector.
        let c2 = x[1].cos();
        let s2 = x[1].sin();
        let m11 = i1 + i2 + m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2.0 * l1 * lc2 * c2);
        let m12 = i2 + m2 * (lc2 * lc2 + l1 * lc2 * c2);
        let m22 = i2 + m2 * lc2 * lc2;
        assert_close(&m, &[m11, m12, m12, m22], "M closed form");
        let h = m2 * l1 * lc2 * s2;
        let cv_closed = [-h * (2.0 * v[0] * v[1] + v[1] * v[1]), h * v[0] * v[0]];
        let scale = [m11 * v[0] * v[0], m11 * v[1] * v[1]]
            .iter()
            .fold(1.0_f64, |a, b| a.max(*b));
        for j in 0..2 {
            assert!(
                (cv[j] - cv_closed[j]).abs() <= 1e-12 * scale,
                "C·q̇ closed form"
            );
        }
        // C·q̇ from the Christoffel matrix equals the Coriolis vector.
        let cq = [c[0] * v[0] + c[1] * v[1], c[2] * v[0] + c[3] * v[1]];
        assert_close(&cq, &cv, "C·q̇ from C");
        // M symmetric positive definite.
        assert_eq!(m[1], m[2]);
        assert!(m[0] > 0.0 && m[0] * m[3] - m[1] * m[2] > 0.0);
        // Ṁ − 2C skew-symmetric, Ṁ by central differences along q̇ (step h: the error is
        // O(h²·|M'''|) ≈ 1e-10, far below the 1e-6 tolerance, which is far below |C|).
        let hstep = 1e-5;
        let (mut mp, mut mm) = ([0.0; 4], [0.0; 4]);
        two_link::mass_matrix(&[x[0] + hstep * v[0], x[1] + hstep * v[1]], &p, &mut mp);
        two_link::mass_matrix(&[x[0] - hstep * v[0], x[1] - hstep * v[1]], &p, &mut mm);
        let n: Vec<f64> = (0..4)
            .map(|i| (mp[i] - mm[i]) / (2.0 * hstep) - 2.0 * c[i])
            .collect();
        assert!(
            n[0].abs() < 1e-6 && n[3].abs() < 1e-6 && (n[1] + n[2]).abs() < 1e-6,
            "Ṁ − 2C = {n:?}"
        );
    }
}

#[test]
fn repeated_reciprocals_and_pairs_match_the_interpreter() {
    let model = sharing_model::model();
    let v_syms = syms(&model, &["m", "x", "y", "n", "a", "b"]);
    let mut rng = Rng::new(11);
    for _ in 0..100 {
        let v: [f64; 6] = core::array::from_fn(|_| rng.range(0.5, 2.0));
        let mut o = [0.0; 4];
        sharing::sharing(&v, &mut o);
        assert_close(&o, &interp(&model, "sharing", &[(&v_syms, &v)]), "sharing");
    }
}
