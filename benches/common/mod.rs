//! The fixed set of states both benchmark targets use.

use pgk_generated::{Convention, Params, Robot, Vector6, rpy, zxz};

/// Number of states per iteration; times are reported per call.
pub const STATES: usize = 64;

/// Pose, rates, accelerations and external wrench of one state.
pub struct Case {
    pub x: [f64; 6],
    pub xd: [f64; 6],
    pub xdd: [f64; 6],
    pub w: [f64; 6],
}

/// A fixed, deterministic set of reachable states near the workspace centre.
pub fn states(conv: Convention) -> Vec<Case> {
    let mut s = 0x2545_F491_4F6C_DD1D_u64;
    let mut rnd = |lo: f64, hi: f64| {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        lo + (hi - lo) * ((s >> 11) as f64 / (1u64 << 53) as f64)
    };
    let robot = Robot::new(Params::default(), conv).unwrap();
    let mut out = Vec::with_capacity(STATES);
    while out.len() < STATES {
        let mut x = [
            rnd(-0.1, 0.1),
            rnd(-0.1, 0.1),
            rnd(0.25, 0.6),
            rnd(-0.2, 0.2),
            rnd(-0.2, 0.2),
            rnd(-0.3, 0.3),
        ];
        if conv == Convention::Zxz {
            x[5] = rnd(0.2, 0.4);
        }
        let c = Case {
            x,
            xd: core::array::from_fn(|_| rnd(-0.3, 0.3)),
            xdd: core::array::from_fn(|_| rnd(-1.0, 1.0)),
            w: core::array::from_fn(|_| rnd(-50.0, 50.0)),
        };
        let v = Vector6::from;
        if robot
            .actuator_forces(&v(c.x), &v(c.xd), &v(c.xdd), &v(c.w))
            .is_ok()
        {
            out.push(c);
        }
    }
    out
}

/// The actuator forces from the generated terms and one unchecked nalgebra LU solve, as
/// the reference computes them: `τ = J⁻ᵀ·(W − W_ext) + f_s` (no strokes, no condition
/// check). `None` where the LU finds `Jᵀ` singular; also returns the reach margins.
pub fn generated_tau(p: &Params, conv: Convention, k: &Case) -> (Option<Vector6<f64>>, [f64; 6]) {
    let (mut q, mut j, mut w, mut fs, mut r) = ([0.0; 6], [0.0; 36], [0.0; 6], [0.0; 6], [0.0; 6]);
    let x = std::hint::black_box(&k.x);
    match conv {
        Convention::Rpy => rpy::inverse_dynamics(
            p, x, &k.xd, &k.xdd, &k.w, &mut q, &mut j, &mut w, &mut fs, &mut r,
        ),
        Convention::Zxz => zxz::inverse_dynamics(
            p, x, &k.xd, &k.xdd, &k.w, &mut q, &mut j, &mut w, &mut fs, &mut r,
        ),
    }
    // `j` is row-major J, so read column-major it is Jᵀ.
    let jt = nalgebra::Matrix6::from_column_slice(&j);
    let y = jt.lu().solve(&Vector6::from(w));
    (y.map(|y| y + Vector6::from(fs)), r)
}
