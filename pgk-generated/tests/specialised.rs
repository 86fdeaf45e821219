//! The specialised build (default robot folded in) computes what the parametric build
//! computes with `Params::default()` (feature `specialised`).

#![cfg(feature = "specialised")]
#![allow(clippy::unwrap_used, missing_docs)]

use pgk_generated::{Params, rpy, rpy_default};

/// Folding turns parameter products into constants, so the two builds round differently:
/// a few ulps of each output's scale.
const TOL: f64 = 1e-12;

fn close(what: &str, a: &[f64], b: &[f64]) {
    let scale = b.iter().fold(1e-300_f64, |m, v| m.max(v.abs()));
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= TOL * scale,
            "{what}[{i}]: specialised {x}, parametric {y}"
        );
    }
}

#[test]
fn specialised_matches_parametric() {
    let p = Params::default();
    let mut s = 0x9E37_79B9_7F4A_7C15_u64;
    let mut rnd = |lo: f64, hi: f64| {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        lo + (hi - lo) * ((s >> 11) as f64 / (1u64 << 53) as f64)
    };
    for _ in 0..100 {
        let x = [
            rnd(-0.1, 0.1),
            rnd(-0.1, 0.1),
            rnd(0.25, 0.6),
            rnd(-0.2, 0.2),
            rnd(-0.2, 0.2),
            rnd(-0.5, 0.5),
        ];
        let xd: [f64; 6] = core::array::from_fn(|_| rnd(-0.5, 0.5));
        let xdd: [f64; 6] = core::array::from_fn(|_| rnd(-1.0, 1.0));
        let w: [f64; 6] = core::array::from_fn(|_| rnd(-50.0, 50.0));
        let (mut a, mut b, mut ra, mut rb) = ([0.0; 36], [0.0; 36], [0.0; 6], [0.0; 6]);
        rpy::mass_matrix(&p, &x, &mut a, &mut ra);
        rpy_default::mass_matrix(&x, &mut b, &mut rb);
        close("M", &b, &a);
        close("reach", &rb, &ra);
        rpy::inverse_jacobian(&p, &x, &mut a, &mut ra);
        rpy_default::inverse_jacobian(&x, &mut b, &mut rb);
        close("L", &b, &a);
        let (mut qa, mut qb) = ([0.0; 6], [0.0; 6]);
        rpy::generalized_forces(&p, &x, &xd, &xdd, &w, &mut qa, &mut ra);
        rpy_default::generalized_forces(&x, &xd, &xdd, &w, &mut qb, &mut rb);
        close("Q", &qb, &qa);
        rpy::coriolis_vector(&p, &x, &xd, &mut qa, &mut ra);
        rpy_default::coriolis_vector(&x, &xd, &mut qb, &mut rb);
        close("C·ẋ", &qb, &qa);
        // The regressor's terms (docs/model.md section 15), as `pgk generate` folds them.
        let (mut qd_a, mut qd_b, mut ja, mut jb) = ([0.0; 6], [0.0; 6], [0.0; 36], [0.0; 36]);
        let (mut ywa, mut ywb, mut ysa, mut ysb) = ([0.0; 96], [0.0; 96], [0.0; 18], [0.0; 18]);
        rpy::regressor_terms(
            &p, &x, &xd, &xdd, &mut qa, &mut qd_a, &mut ja, &mut ywa, &mut ysa, &mut ra,
        );
        rpy_default::regressor_terms(
            &x, &xd, &xdd, &mut qb, &mut qd_b, &mut jb, &mut ywb, &mut ysb, &mut rb,
        );
        close("regressor q", &qb, &qa);
        close("regressor q̇", &qd_b, &qd_a);
        close("regressor J", &jb, &ja);
        close("∂W/∂π", &ywb, &ywa);
        close("∂f_s/∂π", &ysb, &ysa);
        close("regressor reach", &rb, &ra);
    }
}
