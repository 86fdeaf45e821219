//! The 6-PGK derivation checked against the paper's own formulas, where they are right,
//! with the engine's interpreter: eq. 10 (ω, zxz), eq. 11 with its misprint corrected (ε),
//! eq. 13 (the literal kinetic energy gives the same mass matrix when p = 0), eq. 5–6
//! (the closure), and docs/model.md section 7's rest state.

#![allow(clippy::unwrap_used, missing_docs)]

use pgk_models::pgk::{Convention, Derived, derive, eval, param_values};
use pgk_params::Field;
use pgk_params::Params;
use pgk_symbolic::{Env, Graph, Id};
use pgk_testkit::Rng;

/// Interpreter against closed forms of moderate size: a few ulps of the largest term.
const TOL: f64 = 1e-12;

fn env(d: &Derived, p: &Params, x: &[f64; 6], xd: &[f64; 6], xdd: &[f64; 6]) -> Env {
    let mut e = Env::new();
    for (s, v) in param_values(&d.inputs, p) {
        e.set(s, v);
    }
    e.set_all(&d.inputs.x, x)
        .set_all(&d.inputs.xd, xd)
        .set_all(&d.inputs.xdd, xdd);
    e.set_all(&d.inputs.wrench, &[0.0; 6]);
    e
}

fn ev(g: &Graph, d: &Derived, e: &mut Env, roots: &[Id]) -> Vec<f64> {
    eval(g, &d.lets, e, roots).unwrap()
}

#[test]
fn zxz_angular_velocity_is_eq_10_and_acceleration_is_corrected_eq_11() {
    let (g, d) = derive(Convention::Zxz).unwrap();
    let mut rng = Rng::new(3);
    let mut misprint_seen = false;
    for _ in 0..200 {
        let x: [f64; 6] = core::array::from_fn(|i| if i < 3 { 0.0 } else { rng.range(-3.0, 3.0) });
        let xd: [f64; 6] = core::array::from_fn(|_| rng.range(-2.0, 2.0));
        let xdd: [f64; 6] = core::array::from_fn(|_| rng.range(-2.0, 2.0));
        let mut e = env(&d, &Params::default(), &x, &xd, &xdd);
        let w = ev(&g, &d, &mut e, &d.orientation.omega);
        let eps = ev(&g, &d, &mut e, &d.orientation.epsilon);
        let (psi, phi, th) = (x[3], x[4], x[5]);
        let (psd, phd, thd) = (xd[3], xd[4], xd[5]);
        let (psdd, phdd, thdd) = (xdd[3], xdd[4], xdd[5]);
        let (sps, cps, sth, cth) = (psi.sin(), psi.cos(), th.sin(), th.cos());
        let _ = phi;
        // Eq. 10.
        let w10 = [
            phd * sth * sps + thd * cps,
            -phd * sth * cps + thd * sps,
            psd + phd * cth,
        ];
        // Eq. 11, with ε_y's last term θ̇·ψ̇·cos ψ (docs/model.md section 1).
        let e11 = [
            phdd * sth * sps + thdd * cps + phd * thd * cth * sps + phd * psd * sth * cps
                - thd * psd * sps,
            -phdd * sth * cps + thdd * sps - phd * thd * cth * cps
                + phd * psd * sth * sps
                + thd * psd * cps,
            psdd + phdd * cth - phd * thd * sth,
        ];
        let misprint_y = e11[1] - thd * psd * cps + thd * psd * sps;
        for k in 0..3 {
            assert!(
                (w[k] - w10[k]).abs() <= TOL * (1.0 + w10[k].abs()),
                "ω[{k}]"
            );
            assert!(
                (eps[k] - e11[k]).abs() <= TOL * (1.0 + e11[k].abs()),
                "ε[{k}]"
            );
        }
        misprint_seen |= (eps[1] - misprint_y).abs() > 1e-6;
    }
    assert!(
        misprint_seen,
        "the paper's printed ε_y should disagree with dω/dt"
    );
}

#[test]
fn zxz_angular_velocity_is_eq_10_symbolically() {
    // The engine's canonical form of ω is the same node as eq. 10 typed in.
    let (mut g, d) = derive(Convention::Zxz).unwrap();
    let eq10 = [
        "a2_d*sin(a3)*sin(a1) + a3_d*cos(a1)",
        "-a2_d*sin(a3)*cos(a1) + a3_d*sin(a1)",
        "a1_d + a2_d*cos(a3)",
    ];
    for (k, text) in eq10.iter().enumerate() {
        let e = g.parse(text).unwrap();
        assert_eq!(
            e,
            d.orientation.omega[k],
            "ω[{k}]: engine {} vs eq. 10 {}",
            g.to_string(d.orientation.omega[k]),
            g.to_string(e)
        );
    }
}

#[test]
fn literal_eq_13_gives_the_same_mass_matrix_when_p_is_zero() {
    let (mut g, d) = derive(Convention::Rpy).unwrap();
    // Eq. 13: ½(m_o + m_p)|v_P|² + ½ ωᵀ(R J Rᵀ)ω + ½ Σ m_i q̇_i².
    let m_o = g.sym(d.inputs.params.scalar(Field::PlatformMass));
    let m_p = g.sym(d.inputs.params.scalar(Field::PayloadMass));
    let vp: Vec<Id> = d.inputs.xd[..3].iter().map(|&s| g.sym(s)).collect();
    let v2 = pgk_models::lagrange::dot(&mut g, &vp, &vp);
    let mtot = g.add(m_o, m_p);
    let kin = g.mul(mtot, v2);
    let t_lit = g.linear(0.0, &[(kin, 0.5), (d.t_rotation, 1.0), (d.t_sliders, 1.0)]);
    let m_lit = g.hessian(t_lit, &d.inputs.xd).unwrap();
    let m_lit: Vec<Id> = m_lit.into_iter().flatten().collect();
    let m_ours: Vec<Id> = d.mass.iter().flatten().copied().collect();
    let mut rng = Rng::new(5);
    let mut differs_with_p = false;
    for trial in 0..40 {
        let tool = if trial % 2 == 0 {
            [0.0; 3]
        } else {
            [0.03, -0.02, 0.05]
        };
        let p = Params {
            tool,
            ..Params::default()
        };
        let x = [
            rng.range(-0.05, 0.05),
            rng.range(-0.05, 0.05),
            rng.range(0.25, 0.35),
            rng.range(-0.2, 0.2),
            rng.range(-0.2, 0.2),
            rng.range(-0.2, 0.2),
        ];
        let mut e = env(&d, &p, &x, &[0.0; 6], &[0.0; 6]);
        let a = ev(&g, &d, &mut e, &m_lit);
        let b = ev(&g, &d, &mut e, &m_ours);
        let scale = b.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let maxdiff = a
            .iter()
            .zip(&b)
            .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
        if trial % 2 == 0 {
            assert!(
                maxdiff <= TOL * scale,
                "p = 0: eq. 13 and docs/model.md differ by {maxdiff}"
            );
        } else {
            differs_with_p |= maxdiff > 1e-6 * scale;
        }
    }
    assert!(
        differs_with_p,
        "with p ≠ 0 the literal eq. 13 must differ (docs/model.md section 3)"
    );
}

#[test]
fn closure_and_rest_state() {
    let (g, d) = derive(Convention::Rpy).unwrap();
    let p = Params::default();
    let x = [0.0, 0.0, 0.3, 0.0, 0.0, 0.0];
    let mut e = env(&d, &p, &x, &[0.0; 6], &[0.0; 6]);
    let q_e: Vec<Id> = d.q_sym.iter().map(|&s| g.sym(s)).collect();
    let q = ev(&g, &d, &mut e, &q_e);
    let b = ev(&g, &d, &mut e, &d.b);
    let c = ev(&g, &d, &mut e, &d.c);
    for i in 0..6 {
        // docs/model.md section 7: every q_i ≈ 0.966 m at rest.
        assert!((q[i] - 0.966).abs() < 5e-4, "q{} = {}", i + 1, q[i]);
        // Eq. 6.
        assert!((q[i] * q[i] - 2.0 * b[i] * q[i] + c[i]).abs() < 1e-12);
    }
    // Far to the side (the guides are lines, so height alone never makes a leg
    // unreachable): every rod is too short.
    let mut e = env(
        &d,
        &p,
        &[3.0, 0.0, 0.3, 0.0, 0.0, 0.0],
        &[0.0; 6],
        &[0.0; 6],
    );
    let reach = ev(&g, &d, &mut e, &d.reach);
    assert!(reach.iter().all(|r| *r < 0.0));
}

#[test]
fn generated_source_is_deterministic() {
    // Two derivations in one process (fresh graphs, fresh hash maps) give the same text,
    // for both conventions and the specialised build.
    use pgk_codegen::{Options, generate};
    use pgk_models::pgk::model;
    let text = |conv, fold: Option<&Params>| {
        let m = model(conv, fold).unwrap();
        generate(&m.graph, &m.functions, &Options::default()).unwrap()
    };
    for conv in Convention::ALL {
        assert_eq!(text(conv, None), text(conv, None), "{}", conv.name());
    }
    let p = Params::default();
    assert_eq!(
        text(Convention::Rpy, Some(&p)),
        text(Convention::Rpy, Some(&p))
    );
}
