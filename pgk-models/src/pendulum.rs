//! A simple pendulum: a point mass `m` on a massless rod of length `l`, angle `θ` from
//! the downward vertical, gravity `g`.
//!
//! `T = ½ m l² θ̇²`, `V = −m g l cos θ`.

use pgk_symbolic::{Graph, Result};

use crate::lagrange::{Coordinates, derive, flatten};
use pgk_codegen::Model;
use pgk_codegen::{Function, Input};

/// Parameter order of the `p` input: mass (kg), rod length (m), gravity (m/s²).
pub const PARAMS: [&str; 3] = ["m", "l", "g"];

/// Derives the pendulum's dynamics and the functions to generate.
pub fn model() -> Result<Model> {
    let mut g = Graph::new();
    let c = Coordinates::new(&mut g, &["theta"]);
    let p: Vec<_> = PARAMS.iter().map(|n| g.symbol(n)).collect();
    let (m, l, grav) = (g.sym(p[0]), g.sym(p[1]), g.sym(p[2]));
    let th = g.sym(c.q[0]);
    // Position of the mass, and its velocity by the engine's time derivative.
    let sx = g.sin(th);
    let cy = g.cos(th);
    let px = g.mul(l, sx);
    let lc = g.mul(l, cy);
    let py = g.neg(lc);
    let mut td = c.time_derivative(&g);
    let vx = td.apply(&mut g, px)?;
    let vy = td.apply(&mut g, py)?;
    let v2 = {
        let a = g.mul(vx, vx);
        let b = g.mul(vy, vy);
        g.add(a, b)
    };
    let mv2 = g.mul(m, v2);
    let t = g.scale(0.5, mv2);
    let v = g.product(&[m, grav, py]);
    let d = derive(&mut g, &c, t, v)?;

    let q = Input::array("q", &c.q);
    let qd = Input::array("qd", &c.qd);
    let qdd = Input::array("qdd", &c.qdd);
    let pp = Input::array("p", &p);
    let functions = vec![
        Function::new("mass_matrix", "Mass matrix of the pendulum (kg·m²).")
            .input(q.clone())
            .input(pp.clone())
            .output("m", flatten(&d.mass), "M, 1×1"),
        Function::new(
            "coriolis_vector",
            "Coriolis vector C·q̇ (N·m); zero for one degree of freedom.",
        )
        .input(q.clone())
        .input(qd.clone())
        .input(pp.clone())
        .output("c", d.coriolis_vector.clone(), "C·q̇"),
        Function::new("gravity", "Gravity torque G (N·m).")
            .input(q.clone())
            .input(pp.clone())
            .output("g", d.gravity.clone(), "G"),
        Function::new("inverse_dynamics", "Torque Q = M·q̈ + C·q̇ + G (N·m).")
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
