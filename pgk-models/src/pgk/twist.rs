//! The same Lagrangian differentiated in twist coordinates.
//!
//! The pose-coordinate derivation in [`super`] differentiates `T` and `V` in `x`, so every
//! angle derivative of the platform's energy carries `H(a)`'s trigonometry through the
//! product and quotient rules. Here the same energies (docs/model.md section 3) are written in
//! the twist `ν = (v, ω)` (`v = Ṗ`, `ω` in OXYZ, docs/model.md section 1), and the rotation
//! enters through body-fixed vectors `b` (`R·p`, `R(c_i − p)`) with `ḃ = ω × b`:
//!
//! - each point mass `m` at `r = P + b` (the platform's mass at `o = P − R·p`, the payload
//!   at P): `T = ½ m |ṙ|²`, `V = g m r_z`; `F = d/dt (∂T/∂ṙ) + ∂V/∂r` with
//!   `ṙ = v + ω × b` substituted, and since a small motion `(δP, δθ)` moves it by
//!   `δP + δθ × b` it loads P with `(F, b × F)`;
//! - the platform's rotation: `T_rot = ½ Σ J_k Ω_k²` in the body angular velocity
//!   `Ω = Rᵀω` (with `Ω̇ = Rᵀε`); with the inertia constant in the body frame
//!   Euler–Poincaré gives `N_b = d/dt (∂T_rot/∂Ω) + Ω × ∂T_rot/∂Ω`, in OXYZ `R·N_b`.
//!   (Euler–Poincaré in OXYZ, with `R`'s columns as body vectors, was the first try: it
//!   needs cancellations between `ḣ` and `ω × h` that the engine cannot see.)
//!
//! The sliders, `T_s = ½ Σ (m_i + m_r,i) q̇_i²` with `q̇ = J·ν` (`m_r,i` the reflected
//! rotor mass, docs/model.md section 9), contribute `Jᵀ·f_s` with
//! `f_s,i = (m_i + m_r,i) q̈_i + ∂V/∂q_i` (the same reduction as in pose coordinates:
//! `L = J·blockdiag(I, H)` is a gradient there). Virtual power maps everything to pose
//! coordinates, `Q = blockdiag(I, H)ᵀ·(W − W_ext + Jᵀ·f_s)`, which is docs/model.md section 4's
//! `Q` wherever `H` is regular, and `τ = L⁻ᵀ·Q = J⁻ᵀ·(W − W_ext) + f_s` (eq. 18).
//!
//! The leg rates are implicit functions of the closures `f_i = 0` (eq. 9):
//! `q̇_i = −ḟ_i|q/∂f_i/∂q_i`, `J_ij = ∂q̇_i/∂ν_j`, and `q̈_i = −f̈_i|q̈/∂f_i/∂q_i`, the
//! closure differentiated twice with `q̈_i` held at zero, which never applies the quotient
//! rule to `q̇_i`.
//!
//! Tests check every quantity against the pose-coordinate derivation with the interpreter.

use pgk_params::LEGS;
use pgk_symbolic::{Derivation, Graph, Id, Result, Symbol, Vec3};

use pgk_params::Field;

use super::{Inputs, vec3};

/// What the twist derivation needs from the pose derivation.
pub(super) struct Setup<'a> {
    /// Input symbols.
    pub inputs: &'a Inputs,
    /// `ω(a, ȧ)` in OXYZ.
    pub omega: Vec3,
    /// The symbols standing for `ω` in `qd` and `jacobian` (bound here to `omega`).
    pub omega_symbols: [Symbol; 3],
    /// `q̇_i` by the implicit rule in twist form (`Ṗ = v`, `ḃ = ω × b`).
    pub qd: Vec<Id>,
    /// The twist Jacobian `∂q̇/∂(v, ω)` of `qd`.
    pub jacobian: Vec<Vec<Id>>,
    /// `ε(a, ȧ, ä)` in OXYZ.
    pub epsilon: Vec3,
    /// `ε` with `ä = 0`.
    pub epsilon_no_acc: Vec3,
    /// `H(a)`, `ω = H·ȧ`.
    pub h: [[Id; 3]; 3],
    /// The bound symbols `r_jk` of `R`.
    pub r: [[Symbol; 3]; 3],
    /// `e = R·p` (bound symbols).
    pub e: [Symbol; 3],
    /// The body vectors `R(c_i − p)` (bound symbols), leg by leg.
    pub s: Vec<[Symbol; 3]>,
    /// Per leg: `q_i`, the closure `f_i`, `∂f_i/∂q_i`.
    pub legs: Vec<(Symbol, Id, Id)>,
    /// Potential energy `V` (docs/model.md section 3).
    pub v: Id,
}

/// The twist-form quantities (see the module documentation).
#[derive(Clone, Debug)]
pub struct Twist {
    /// `q̇_i` (in the bound symbols `om_k = ω_k`).
    pub qd: Vec<Id>,
    /// `q̈_i`.
    pub qdd: Vec<Id>,
    /// The twist Jacobian `J = ∂q̇/∂ν`, 6×6, row `i` leg `i`, columns `(v, ω)`.
    pub jacobian: Vec<Vec<Id>>,
    /// `W − W_ext`: the wrench about P (OXYZ) that the rods must apply to platform and
    /// payload, net of the external wrench, `(F, N)`.
    pub platform_wrench: Vec<Id>,
    /// `f_s,i = (m_i + m_r,i) q̈_i + ∂V/∂q_i`: what slider `i` needs along its guide (N).
    pub slider_forces: Vec<Id>,
    /// Generalized forces `Q` (pose coordinates).
    pub forces: Vec<Id>,
    /// `C·ẋ` (pose coordinates).
    pub coriolis_vector: Vec<Id>,
    /// `G` (pose coordinates).
    pub gravity: Vec<Id>,
    /// The substitution that sets `ẍ = 0`: `ẍ_k ↦ 0` and the bound `ε` symbols to those of
    /// `ε` at `ä = 0`.
    pub no_acceleration: Vec<(Symbol, Id)>,
    /// The time derivative in twist form as its seeds: `P → v`, `v → a_P`, `ω → ε`, each
    /// body vector `b → ω × b`, `q_i → q̇_i` (bound as `qw_i`, held at zero themselves) and
    /// the body angular velocity `Ω → Rᵀε`, for derivations beside this one
    /// ([`super::regressor`]).
    pub time_seeds: Vec<(Symbol, Id)>,
    /// The bound symbols of the body angular velocity `Ω = Rᵀω`.
    pub omega_body: [Symbol; 3],
    /// The bound symbols of `ω` (OXYZ).
    pub omega: [Symbol; 3],
    /// The bound symbols of `ε` (OXYZ).
    pub epsilon: [Symbol; 3],
}

fn bind3(g: &mut Graph, lets: &mut Vec<(Symbol, Id)>, name: &str, def: Vec3) -> [Symbol; 3] {
    core::array::from_fn(|k| {
        let s = g.symbol(&format!("{name}_{}", ["x", "y", "z"][k]));
        lets.push((s, def[k]));
        s
    })
}

/// A point mass `m` at `r = P + b` (docs/model.md section 3): its kinetic and potential
/// energies `T = ½ m |ṙ|²`, `V = g m r_z` are differentiated in the point's own velocity
/// and position (`∂T/∂ṙ`, `∂V/∂r`), `ṙ = v + ω × b` is substituted and `d/dt` applied.
/// Returns the inertial wrench `(F, b × F)` and the gravity wrench about P.
#[allow(clippy::too_many_arguments)]
fn point_mass(
    g: &mut Graph,
    dt: &mut Derivation,
    name: &str,
    m: Id,
    grav: Id,
    b: Vec3,
    w: Vec3,
    v: Vec3,
) -> Result<(Vec3, Vec3, Vec3, Vec3)> {
    let rd: [Symbol; 3] = core::array::from_fn(|k| g.symbol(&format!("{name}_vel_{k}")));
    let r: [Symbol; 3] = core::array::from_fn(|k| g.symbol(&format!("{name}_pos_{k}")));
    let rde = vec3(g, rd);
    let rd2 = g.norm2(rde);
    let mrd2 = g.mul(m, rd2);
    let t = g.linear(0.0, &[(mrd2, 0.5)]);
    let rz = g.sym(r[2]);
    let pot = g.product(&[grav, m, rz]);
    let wxb = g.cross(w, b);
    let vel = g.vadd(v, wxb);
    let map: Vec<(Symbol, Id)> = (0..3).map(|k| (rd[k], vel[k])).collect();
    let zero = g.int(0);
    let (mut f, mut gf) = ([zero; 3], [zero; 3]);
    for k in 0..3 {
        let p = g.diff(t, rd[k])?;
        let p = g.substitute(&[p], &map)?[0];
        f[k] = dt.apply(g, p)?;
        gf[k] = g.diff(pot, r[k])?;
    }
    let n = g.cross(b, f);
    let gn = g.cross(b, gf);
    Ok((f, n, gf, gn))
}

/// Derives the twist form. New bindings (`ω`, `ε`, `ε` at `ä = 0`, `q̇`, `Ω`) are appended
/// to `lets`, after everything they use.
pub(super) fn derive(g: &mut Graph, s: &Setup<'_>, lets: &mut Vec<(Symbol, Id)>) -> Result<Twist> {
    let inp = s.inputs;
    let ps = &inp.params;
    let w = s.omega_symbols;
    lets.extend(w.into_iter().zip(s.omega));
    let eps = bind3(g, lets, "eps", s.epsilon);
    let eps0 = bind3(g, lets, "eps0", s.epsilon_no_acc);
    let we = vec3(g, w);
    let v = [inp.xd[0], inp.xd[1], inp.xd[2]];
    let ve = vec3(g, v);

    // Body vectors: e and the legs' s_i.
    let mut body: Vec<[Symbol; 3]> = vec![s.e];
    body.extend(s.s.iter().copied());

    // d/dt in twist form: P → v, v → a_P, ω → ε, b → ω × b; q_i get theirs below.
    let mut seeds: Vec<(Symbol, Id)> = Vec::new();
    for k in 0..3 {
        seeds.push((inp.x[k], ve[k]));
        seeds.push((v[k], g.sym(inp.xdd[k])));
        seeds.push((w[k], g.sym(eps[k])));
    }
    for b in &body {
        let be = vec3(g, *b);
        let d = g.cross(we, be);
        for k in 0..3 {
            seeds.push((b[k], d[k]));
        }
    }

    // Leg rates (eq. 9) bound as qw_i.
    let jacobian = s.jacobian.clone();
    let qw: Vec<Symbol> = (0..LEGS)
        .map(|i| g.symbol(&format!("qw{}", i + 1)))
        .collect();
    for (&sym, &def) in qw.iter().zip(&s.qd) {
        lets.push((sym, def));
    }
    let zero = g.int(0);
    for (leg, &sym) in s.legs.iter().zip(&qw) {
        let e = g.sym(sym);
        seeds.push((leg.0, e));
        // Held at zero: the second derivative of the closure without its q̈_i term.
        seeds.push((sym, zero));
    }
    let mut dt = Derivation::new();
    for &(sym, d) in &seeds {
        dt.seed(sym, d);
    }
    let qd: Vec<Id> = qw.iter().map(|&q| g.sym(q)).collect();
    let mut qdd = Vec::with_capacity(LEGS);
    for &(_, f, fq) in &s.legs {
        let f1 = dt.apply(g, f)?;
        let f2 = dt.apply(g, f1)?;
        let r = g.div(f2, fq)?;
        qdd.push(g.neg(r));
    }

    // Platform and payload (docs/model.md section 3), body by body. A point mass m at
    // r = P + b (b body-fixed or zero) has T = ½ m |ṙ|² and V = g m r_z: its force is
    // F = d/dt (∂T/∂ṙ) + ∂V/∂r with ṙ = v + ω × b, and a small motion (δP, δθ) moves it by
    // δP + δθ × b, so it loads P with (F, b × F). The platform's mass sits at o = P − e,
    // the payload's at P.
    let m_o = g.sym(ps.scalar(Field::PlatformMass));
    let m_p = g.sym(ps.scalar(Field::PayloadMass));
    let grav = g.sym(ps.scalar(Field::Gravity));
    let ee = vec3(g, s.e);
    let minus = g.int(-1);
    let neg_e = g.vscale(minus, ee);
    let mut wrench = [zero; 6];
    let mut g_wrench = [zero; 6];
    for (name, m, b) in [("o", m_o, neg_e), ("P", m_p, [zero; 3])] {
        let (f, n, gf, gn) = point_mass(g, &mut dt, name, m, grav, b, we, ve)?;
        for k in 0..3 {
            wrench[k] = g.add(wrench[k], f[k]);
            wrench[3 + k] = g.add(wrench[3 + k], n[k]);
            g_wrench[k] = g.add(g_wrench[k], gf[k]);
            g_wrench[3 + k] = g.add(g_wrench[3 + k], gn[k]);
        }
    }
    // The platform's rotation about o: T_rot = ½ Σ J_k Ω_k² in the body angular velocity
    // Ω = Rᵀω (bound as omb_k), with Ω̇ = Rᵀε (the ω × R term of Ṙᵀ·ω vanishes). With the
    // inertia constant in the body frame, Euler–Poincaré gives the body moment
    // N_b = d/dt (∂T_rot/∂Ω) + Ω × ∂T_rot/∂Ω, in OXYZ R·N_b.
    let mut rt = [[zero; 3]; 3];
    for (j, row) in rt.iter_mut().enumerate() {
        for (k, e) in row.iter_mut().enumerate() {
            *e = g.sym(s.r[k][j]);
        }
    }
    let omb_def = g.mat_vec(&rt, we);
    let omb = bind3(g, lets, "omb", omb_def);
    let eps_e = vec3(g, eps);
    let ombd = g.mat_vec(&rt, eps_e);
    for k in 0..3 {
        dt.seed(omb[k], ombd[k]);
        seeds.push((omb[k], ombd[k]));
    }
    let omb_e = vec3(g, omb);
    let mut rot_terms = Vec::new();
    for (k, &om) in omb_e.iter().enumerate() {
        let jk = g.sym(ps.vec3(Field::Inertia)[k]);
        let w2 = g.powi(om, 2)?;
        rot_terms.push((g.mul(jk, w2), 0.5));
    }
    let t_rot = g.linear(0.0, &rot_terms);
    let mut l_omb = [zero; 3];
    let mut dl_omb = [zero; 3];
    for k in 0..3 {
        l_omb[k] = g.diff(t_rot, omb[k])?;
        dl_omb[k] = dt.apply(g, l_omb[k])?;
    }
    let gyro = g.cross(omb_e, l_omb);
    let n_body = g.vadd(dl_omb, gyro);
    let r_e: [[Id; 3]; 3] = s.r.map(|row| row.map(|x| g.sym(x)));
    let n_rot = g.mat_vec(&r_e, n_body);
    for k in 0..3 {
        wrench[3 + k] = g.add(wrench[3 + k], n_rot[k]);
    }

    // Sliders: f_s,i = (m_i + m_r,i) q̈_i + ∂V/∂q_i (the reflected rotor mass of
    // docs/model.md section 9 is kinetic only), and their gravity share ∂V/∂q_i alone.
    let mut slider_forces = Vec::with_capacity(LEGS);
    let mut slider_inertia = Vec::with_capacity(LEGS);
    let mut slider_gravity = Vec::with_capacity(LEGS);
    for (i, (&a, leg)) in qdd.iter().zip(&s.legs).enumerate() {
        let m = g.sym(ps.leg(Field::SliderMass, i));
        let m_r = g.sym(ps.leg(Field::RotorMass, i));
        let m_inertial = g.add(m, m_r);
        let mq = g.mul(m_inertial, a);
        let vq = g.diff(s.v, leg.0)?;
        slider_forces.push(g.add(mq, vq));
        slider_inertia.push(mq);
        slider_gravity.push(vq);
    }
    // Rods (docs/model.md section 10): T_rod = (m_rod/6)(|Ȧ|² + Ȧ·Ċ + |Ċ|²) in the slider
    // rate ȧ_i (Ȧ = ȧ_i u_i) and the joint velocity Ċ, whose coefficients are constants, so
    // the generalized momenta's time derivatives are the momenta at (q̈_i, C̈). Lagrange's
    // equations in (q_i, C_i) map to the twist by the virtual displacements
    // (δq_i, δP + δθ × s_i): f_q,i joins the slider's force, F_C,i loads P with
    // (F_C, s_i × F_C). V_rod's share at A_i is in ∂V/∂q_i above; its share at C_i,
    // m_rod g C_z/2, is differentiated here.
    for i in 0..LEGS {
        let m_rod = g.sym(ps.leg(Field::RodMass, i));
        let u = vec3(g, ps.leg_vec3(Field::Guide, i));
        let ad = g.symbol(&format!("rod{}_qd", i + 1));
        let cd: [Symbol; 3] = core::array::from_fn(|k| g.symbol(&format!("rod{}_vel_{k}", i + 1)));
        let cz = g.symbol(&format!("rod{}_pos_z", i + 1));
        let ade = g.sym(ad);
        let cde = vec3(g, cd);
        let a_dot = g.vscale(ade, u);
        let aa = g.norm2(a_dot);
        let ac = g.dot(a_dot, cde);
        let cc = g.norm2(cde);
        let sum = g.sum(&[aa, ac, cc]);
        let ms = g.mul(m_rod, sum);
        let t_rod = g.linear(0.0, &[(ms, 1.0 / 6.0)]);
        let cze = g.sym(cz);
        let pot = g.product(&[grav, m_rod, cze]);
        let pot = g.linear(0.0, &[(pot, 0.5)]);
        // The accelerations: q̈_i, and C̈ = d/dt (v + ω × s_i).
        let s_i = vec3(g, s.s[i]);
        let wxs = g.cross(we, s_i);
        let c_vel = g.vadd(ve, wxs);
        let mut acc = Derivation::new();
        acc.seed(ad, qdd[i]);
        for k in 0..3 {
            let cdd = dt.apply(g, c_vel[k])?;
            acc.seed(cd[k], cdd);
        }
        let pq = g.diff(t_rod, ad)?;
        let f_q = acc.apply(g, pq)?;
        let mut f_c = [zero; 3];
        let mut gf_c = [zero; 3];
        for k in 0..3 {
            let pc = g.diff(t_rod, cd[k])?;
            f_c[k] = acc.apply(g, pc)?;
        }
        gf_c[2] = g.diff(pot, cz)?;
        let n_c = g.cross(s_i, f_c);
        let gn_c = g.cross(s_i, gf_c);
        for k in 0..3 {
            wrench[k] = g.add(wrench[k], f_c[k]);
            wrench[3 + k] = g.add(wrench[3 + k], n_c[k]);
            g_wrench[k] = g.add(g_wrench[k], gf_c[k]);
            g_wrench[3 + k] = g.add(g_wrench[3 + k], gn_c[k]);
        }
        slider_forces[i] = g.add(slider_forces[i], f_q);
        slider_inertia[i] = g.add(slider_inertia[i], f_q);
    }
    let (force, moment) = (
        [wrench[0], wrench[1], wrench[2]],
        [wrench[3], wrench[4], wrench[5]],
    );
    let g_force = [g_wrench[0], g_wrench[1], g_wrench[2]];
    let g_moment = [g_wrench[3], g_wrench[4], g_wrench[5]];
    let jt = |g: &mut Graph, f: &[Id], k: usize| -> Id {
        let terms: Vec<Id> = (0..LEGS).map(|i| g.mul(jacobian[i][k], f[i])).collect();
        g.sum(&terms)
    };
    let ht = g.transpose(&s.h);
    let to_pose = |g: &mut Graph, wr: [Id; 6]| -> Vec<Id> {
        let n = [wr[3], wr[4], wr[5]];
        let hn = g.mat_vec(&ht, n);
        vec![wr[0], wr[1], wr[2], hn[0], hn[1], hn[2]]
    };

    let ext: [Id; 6] = inp.wrench.map(|x| g.sym(x));
    let mut net = [zero; 6];
    let mut total = [zero; 6];
    let mut inertial = [zero; 6];
    let mut grav_total = [zero; 6];
    let pw = [force, moment].concat();
    let gw = [g_force, g_moment].concat();
    for k in 0..6 {
        net[k] = g.linear(0.0, &[(pw[k], 1.0), (gw[k], 1.0), (ext[k], -1.0)]);
        let js = jt(g, &slider_forces, k);
        total[k] = g.add(net[k], js);
        let ji = jt(g, &slider_inertia, k);
        inertial[k] = g.add(pw[k], ji);
        let jg = jt(g, &slider_gravity, k);
        grav_total[k] = g.add(gw[k], jg);
    }
    let forces = to_pose(g, total);
    let gravity = to_pose(g, grav_total);

    let mut no_acceleration: Vec<(Symbol, Id)> = Vec::new();
    for k in 0..6 {
        no_acceleration.push((inp.xdd[k], zero));
    }
    for k in 0..3 {
        no_acceleration.push((eps[k], g.sym(eps0[k])));
    }
    let inertial = to_pose(g, inertial);
    let coriolis_vector = g.substitute(&inertial, &no_acceleration)?;

    Ok(Twist {
        qd,
        qdd,
        jacobian,
        platform_wrench: net.to_vec(),
        slider_forces,
        forces,
        coriolis_vector,
        gravity,
        no_acceleration,
        time_seeds: seeds,
        omega_body: omb,
        omega: w,
        epsilon: eps,
    })
}
