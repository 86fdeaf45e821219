//! The regressor of the inertial parameters (docs/model.md section 15): the columns
//! `∂W/∂π_k` and `∂f_s/∂π_k` of the twist-form wrench and slider forces of [`super::twist`],
//! for the standard parameters `π` that enter them linearly.
//!
//! The platform gets a parametrisation of its own, not the robot file's: a rigid body of
//! mass `m`, first moment `h = m·(o − P)` (kg·m) and inertia tensor `I` about P
//! (kg·m², six components), both in oxyz. Its energies, in the body velocities of P,
//! `V_b = Rᵀ v` and `Ω = Rᵀ ω`, are
//!
//! - `T = ½ m |V_b|² + V_b·(Ω × h) + ½ Ωᵀ I Ω`,
//! - `V = g (m Z_P + (R h)_z)`,
//!
//! and Euler–Poincaré on the body frame at P gives the wrench about P that the rods must
//! apply, `F_b = d/dt (∂T/∂V_b) + Ω × ∂T/∂V_b`,
//! `N_b = d/dt (∂T/∂Ω) + Ω × ∂T/∂Ω + V_b × ∂T/∂V_b`, in OXYZ `(R F_b, R N_b)`, plus the
//! gravity wrench `(∂V/∂P, h_w × ∂V/∂h_w)` with `h_w = R h` (`d/dt V_b = Rᵀ a − Ω × V_b`,
//! `d/dt Ω = Rᵀ ε`). `T` and `V` are linear in `(m, h, I)`, so each column is the engine's
//! derivative of the wrench in that symbol, free of the symbols themselves.
//!
//! The sliders', rotors' and rods' columns are the derivatives of [`super::twist`]'s own
//! wrench and slider forces in `m_i`, `m_r,i` and `m_rod,i`: those terms are linear in
//! their masses already. The payload's column is the platform mass's (both are masses at
//! P); friction and the force offsets are diagonal per leg and are added by the checked API.

use pgk_params::{Field, LEGS};
use pgk_symbolic::{Derivation, Graph, Id, Result, Symbol, Vec3};

use super::{Derived, vec3};

/// The platform's ten standard parameters in their order: mass, first moment about P
/// (oxyz) and the inertia tensor about P (oxyz) as `xx, xy, xz, yy, yz, zz`.
pub const PLATFORM: [&str; 10] = [
    "m", "hx", "hy", "hz", "Ixx", "Ixy", "Ixz", "Iyy", "Iyz", "Izz",
];

/// The regressor's generated columns.
#[derive(Clone, Debug)]
pub struct Columns {
    /// `∂W/∂π_k` for the platform's parameters ([`PLATFORM`]) and then every rod's mass,
    /// column by column (16 columns of the six wrench components `(F, N)`, N per unit).
    pub wrench: Vec<Id>,
    /// `∂f_s,i/∂π` per leg, the sliders' masses, then the rotors', then the rods'
    /// (18 values, each the diagonal entry of leg `i`; N per kg).
    pub slider: Vec<Id>,
    /// The platform's symbols (for the tests: no column may contain them).
    pub symbols: [Symbol; 10],
}

fn bind3(g: &mut Graph, lets: &mut Vec<(Symbol, Id)>, name: &str, def: Vec3) -> [Symbol; 3] {
    core::array::from_fn(|k| {
        let s = g.symbol(&format!("{name}_{}", ["x", "y", "z"][k]));
        lets.push((s, def[k]));
        s
    })
}

/// Derives the columns from the twist form of `d`. New bindings (`V_b`) are appended to
/// `lets`.
pub fn derive(g: &mut Graph, d: &Derived, lets: &mut Vec<(Symbol, Id)>) -> Result<Columns> {
    let inp = &d.inputs;
    let ps = &inp.params;
    let tw = &d.twist;
    let zero = g.int(0);
    let sym: [Symbol; 10] = PLATFORM.map(|n| g.symbol(&format!("pi_{n}")));
    let e: Vec<Id> = sym.iter().map(|&s| g.sym(s)).collect();
    let (m, h) = (e[0], [e[1], e[2], e[3]]);
    let inertia = [[e[4], e[5], e[6]], [e[5], e[7], e[8]], [e[6], e[8], e[9]]];

    let r: [[Id; 3]; 3] = d.rotation.map(|row| row.map(|x| g.sym(x)));
    let rt = g.transpose(&r);
    let v = vec3(g, [inp.xd[0], inp.xd[1], inp.xd[2]]);
    let a = vec3(g, [inp.xdd[0], inp.xdd[1], inp.xdd[2]]);
    let vb_def = g.mat_vec(&rt, v);
    let vb = bind3(g, lets, "vb", vb_def);
    let vbe = vec3(g, vb);
    let om = vec3(g, tw.omega_body);
    let mut dt = Derivation::new();
    for &(s, x) in &tw.time_seeds {
        dt.seed(s, x);
    }
    let rta = g.mat_vec(&rt, a);
    let oxv = g.cross(om, vbe);
    let vbd = g.vsub(rta, oxv);
    for k in 0..3 {
        dt.seed(vb[k], vbd[k]);
    }

    // T = ½ m |V_b|² + V_b·(Ω × h) + ½ Ωᵀ I Ω.
    let v2 = g.norm2(vbe);
    let mv2 = g.mul(m, v2);
    let oxh = g.cross(om, h);
    let coupling = g.dot(vbe, oxh);
    let io = g.mat_vec(&inertia, om);
    let oio = g.dot(om, io);
    let t = g.linear(0.0, &[(mv2, 0.5), (coupling, 1.0), (oio, 0.5)]);
    let mut p_lin = [zero; 3];
    let mut p_ang = [zero; 3];
    for k in 0..3 {
        p_lin[k] = g.diff(t, vb[k])?;
        p_ang[k] = g.diff(t, tw.omega_body[k])?;
    }
    let mut dp_lin = [zero; 3];
    let mut dp_ang = [zero; 3];
    for k in 0..3 {
        dp_lin[k] = dt.apply(g, p_lin[k])?;
        dp_ang[k] = dt.apply(g, p_ang[k])?;
    }
    let op = g.cross(om, p_lin);
    let f_b = g.vadd(dp_lin, op);
    let oa = g.cross(om, p_ang);
    let vp = g.cross(vbe, p_lin);
    let n_b0 = g.vadd(dp_ang, oa);
    let n_b = g.vadd(n_b0, vp);
    let f = g.mat_vec(&r, f_b);
    let n = g.mat_vec(&r, n_b);

    // V = g (m Z_P + h_w,z), h_w = R h: the force ∂V/∂P, the moment h_w × ∂V/∂h_w.
    let grav = g.sym(ps.scalar(Field::Gravity));
    let hw_sym: [Symbol; 3] = core::array::from_fn(|k| g.symbol(&format!("pi_hw_{k}")));
    let zp = g.sym(inp.x[2]);
    let mz = g.mul(m, zp);
    let hwz = g.sym(hw_sym[2]);
    let height = g.add(mz, hwz);
    let pot = g.mul(grav, height);
    let mut gf = [zero; 3];
    let mut gh = [zero; 3];
    for k in 0..3 {
        gf[k] = g.diff(pot, inp.x[k])?;
        gh[k] = g.diff(pot, hw_sym[k])?;
    }
    let hw = g.mat_vec(&r, h);
    let gn = g.cross(hw, gh);
    let mut wrench = [zero; 6];
    for k in 0..3 {
        wrench[k] = g.add(f[k], gf[k]);
        wrench[3 + k] = g.add(n[k], gn[k]);
    }

    let mut cols = Vec::with_capacity(16 * 6);
    for &s in &sym {
        for &w in &wrench {
            cols.push(g.diff(w, s)?);
        }
    }
    for i in 0..LEGS {
        let s = ps.leg(Field::RodMass, i);
        for &w in &tw.platform_wrench {
            cols.push(g.diff(w, s)?);
        }
    }
    let mut slider = Vec::with_capacity(3 * LEGS);
    for field in [Field::SliderMass, Field::RotorMass, Field::RodMass] {
        for (i, &fs) in tw.slider_forces.iter().enumerate() {
            slider.push(g.diff(fs, ps.leg(field, i))?);
        }
    }
    Ok(Columns {
        wrench: cols,
        slider,
        symbols: sym,
    })
}
