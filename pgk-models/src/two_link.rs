//! A planar two-link arm in a vertical plane: joint angles `q1` (link 1 from the x axis)
//! and `q2` (link 2 relative to link 1), link 1 of length `l1`, mass centres at
//! `lc1`, `lc2`, masses `m1`, `m2` and inertias `i1`, `i2` about their mass centres,
//! gravity `g` along −y.
//!
//! The energies are written from the geometry; velocities come from the engine's time
//! derivative and every term of the dynamics from [`crate::lagrange::derive`].

use pgk_symbolic::{Graph, Id, Result};

use crate::lagrange::{Coordinates, derive, flatten};
use pgk_codegen::Model;
use pgk_codegen::{Function, Input};

/// Parameter order of the `p` input (SI units).
pub const PARAMS: [&str; 8] = ["l1", "lc1", "lc2", "m1", "m2", "i1", "i2", "g"];

/// Derives the arm's dynamics and the functions to generate.
pub fn model() -> Result<Model> {
    let mut g = Graph::new();
    let c = Coordinates::new(&mut g, &["q1", "q2"]);
    let p: Vec<_> = PARAMS.iter().map(|n| g.symbol(n)).collect();
    let [l1, lc1, lc2, m1, m2, i1, i2, grav]: [Id; 8] = core::array::from_fn(|i| g.sym(p[i]));
    let q1 = g.sym(c.q[0]);
    let q2 = g.sym(c.q[1]);
    let q12 = g.add(q1, q2);
    let (c1, s1, c12, s12) = (g.cos(q1), g.sin(q1), g.cos(q12), g.sin(q12));
    // Mass centres.
    let p1 = [g.mul(lc1, c1), g.mul(lc1, s1)];
    let e1 = [g.mul(l1, c1), g.mul(l1, s1)];
    let r2 = [g.mul(lc2, c12), g.mul(lc2, s12)];
    let p2 = [g.add(e1[0], r2[0]), g.add(e1[1], r2[1])];
    let mut td = c.time_derivative(&g);
    let mut speed2 = |g: &mut Graph, p: [Id; 2]| -> Result<Id> {
        let vx = td.apply(g, p[0])?;
        let vy = td.apply(g, p[1])?;
        let a = g.mul(vx, vx);
        let b = g.mul(vy, vy);
        Ok(g.add(a, b))
    };
    let v1 = speed2(&mut g, p1)?;
    let v2 = speed2(&mut g, p2)?;
    let w1 = g.sym(c.qd[0]);
    let w2 = {
        let b = g.sym(c.qd[1]);
        g.add(w1, b)
    };
    let w1s = g.mul(w1, w1);
    let w2s = g.mul(w2, w2);
    let t2 = [g.mul(m1, v1), g.mul(i1, w1s), g.mul(m2, v2), g.mul(i2, w2s)];
    let t = g.linear(0.0, &t2.map(|x| (x, 0.5)));
    let h = [g.mul(m1, p1[1]), g.mul(m2, p2[1])];
    let hs = g.sum(&h);
    let v = g.mul(grav, hs);
    let d = derive(&mut g, &c, t, v)?;

    let q = Input::array("q", &c.q);
    let qd = Input::array("qd", &c.qd);
    let qdd = Input::array("qdd", &c.qdd);
    let pp = Input::array("p", &p);
    let functions = vec![
        Function::new(
            "mass_matrix",
            "Mass matrix M(q) of the arm (kg·m²), row-major.",
        )
        .input(q.clone())
        .input(pp.clone())
        .output("m", flatten(&d.mass), "M, 2×2 row-major"),
        Function::new(
            "coriolis_matrix",
            "Christoffel-form Coriolis matrix C(q, q̇) (kg·m²/s), row-major.",
        )
        .input(q.clone())
        .input(qd.clone())
        .input(pp.clone())
        .output("c", flatten(&d.coriolis), "C, 2×2 row-major"),
        Function::new(
            "coriolis_vector",
            "Coriolis and centrifugal torques C·q̇ (N·m).",
        )
        .input(q.clone())
        .input(qd.clone())
        .input(pp.clone())
        .output("c", d.coriolis_vector.clone(), "C·q̇"),
        Function::new("gravity", "Gravity torques G(q) (N·m).")
            .input(q.clone())
            .input(pp.clone())
            .output("g", d.gravity.clone(), "G"),
        Function::new("inverse_dynamics", "Joint torques Q = M·q̈ + C·q̇ + G (N·m).")
            .input(q)
            .input(qd)
            .input(qdd)
            .input(pp)
            .output("tau", d.forces.clone(), "Q"),
    ];
    Ok(Model {
        graph: g,
        functions,
    })
}
