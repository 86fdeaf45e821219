//! The 6-PGK robot (docs/model.md), derived from its Lagrangian by the engine.
//!
//! The derivation starts from the geometry and the energies, not from the paper's expanded
//! formulas:
//!
//! - `R(a)` for the convention; `ω`, `H` and `ε` from `[ω]× = Ṙ·Rᵀ` by the engine's time
//!   derivative ([`orientation`]).
//! - Body-fixed vectors, `R(c_i − p)` for each joint and `R·p`, enter the rest of the model
//!   as bound symbols whose derivatives the engine is told: `d/dt (R·v) = ω × R·v` and
//!   `∂(R·v)/∂a_k = H_k × R·v` (`H_k` the k-th column of `H`), which is what `ω = H·ȧ`
//!   means. Each generated function computes `R` (bound as `r_jk`) and each vector once.
//! - Leg `i` (eq. 1–6): `C_i = P + R(c_i − p)`, `A_i = B_i + q_i·u_i` and the closure
//!   `f_i = |C_i − A_i|² − ρ_i² = 0`, which is eq. 5 (`q_i² − 2b_i q_i + c_i`, since
//!   `|u_i| = 1`). `q_i = b_i + σ_i·√(b_i² − c_i)` is a symbol too, and its derivative in
//!   any direction is the implicit-function rule of eq. 9:
//!   `dq_i = −(df_i with q_i held)/(∂f_i/∂q_i)`. So `q̇_i`, the inverse Jacobian
//!   `L_ij = ∂q̇_i/∂ẋ_j` and `q̈_i = dq̇_i/dt` never differentiate the square root.
//! - `T` and `V` of docs/model.md section 3; `M` = Hessian of `T` in `ẋ`; `G = ∂V/∂x`; the
//!   Christoffel matrix `C` from `∂M/∂x`.
//! - `C·ẋ` without the Christoffel tensor: for the platform and payload,
//!   `Ṁ_p·ẋ − ∂T_p/∂x`; for the sliders, whose `T_s = ½ Σ m_i q̇_i²` with `q̇ = L·ẋ` and
//!   `L = ∂q/∂x` a gradient, Lagrange's equations reduce exactly to `Lᵀ·diag(m)·q̈`, so
//!   their share of `C·ẋ` is `Lᵀ·diag(m)·(q̈ at ẍ = 0)` and of `M·ẍ + C·ẋ` is
//!   `Lᵀ·diag(m)·q̈`. Tests check both against the Christoffel form.
//! - `Q = M·ẍ + C·ẋ + G − Q_ext`, `Q_ext = (F, Hᵀ·N)` (docs/model.md section 4).
//!
//! That is the pose-coordinate derivation, kept whole for `M`, the Christoffel `C` and as
//! the check of the second one: [`twist`] differentiates the same energies in twist
//! coordinates (`ν = (v_P, ω)`, Euler–Poincaré for the rotation, the closures
//! differentiated twice for `q̈`), which needs far fewer operations. The generated `q̇`,
//! `q̈`, `C·ẋ`, `G`, `Q` and the actuator-force terms come from it; `L = J·blockdiag(I, H)`
//! from its twist Jacobian `J`. Tests compare every one of them with the pose form above.

pub mod derivatives;
pub mod leg_kernels;
pub mod orientation;
pub mod regressor;
pub mod twist;

use pgk_params::{ELEMENTS, Element, Field, LEGS, Params};
use pgk_symbolic::{Derivation, Env, Graph, Id, Mat3, Result, Symbol, Vec3};

pub use orientation::{Convention, Orientation};

use crate::lagrange::{christoffel, dot, flatten, mat_vec};
use pgk_codegen::Model;
use pgk_codegen::{FieldPath, Function, Input};

/// The symbols of the model's inputs.
#[derive(Clone, Debug)]
pub struct Inputs {
    /// Pose `x = (X_p, Y_p, Z_p, a1, a2, a3)` (m, rad).
    pub x: [Symbol; 6],
    /// Pose rates `ẋ`.
    pub xd: [Symbol; 6],
    /// Pose accelerations `ẍ`.
    pub xdd: [Symbol; 6],
    /// External wrench at P in OXYZ: `(F_x, F_y, F_z, N_x, N_y, N_z)` (N, N·m).
    pub wrench: [Symbol; 6],
    /// One symbol per number of [`Params`] that the generated code reads.
    pub params: ParamSymbols,
}

/// Every quantity of the derivation, as expressions. Those that mention the binding
/// symbols (`r_jk`, the body vectors `e`, `s_i`, and `q_i`, `l_ij`, `qd_i`) need
/// [`Derived::lets`] to be evaluated.
#[derive(Clone, Debug)]
pub struct Derived {
    /// The convention.
    pub convention: Convention,
    /// Input symbols.
    pub inputs: Inputs,
    /// Orientation quantities (explicit in the angles).
    pub orientation: Orientation,
    /// Bindings in order: `r_jk = R_jk(a)`, `e = R·p`, `s_i = R(c_i − p)`,
    /// `q_i = b_i + σ_i√(b_i² − c_i)`, `l_ij = ∂q̇_i/∂ẋ_j`, `qd_i = q̇_i`.
    pub lets: Vec<(Symbol, Id)>,
    /// `b_i² − c_i` per leg: negative where the pose is unreachable for leg `i`.
    pub reach: Vec<Id>,
    /// `b_i`, `c_i` of eq. 6 per leg.
    pub b: Vec<Id>,
    /// `c_i` of eq. 6 per leg.
    pub c: Vec<Id>,
    /// The symbols `q_i`.
    pub q_sym: Vec<Symbol>,
    /// `q̇_i` (in terms of `q_i`).
    pub qd: Vec<Id>,
    /// `q̈_i`.
    pub qdd: Vec<Id>,
    /// Inverse Jacobian `L`, 6×6.
    pub l: Vec<Vec<Id>>,
    /// Kinetic energy `T`.
    pub t: Id,
    /// The sliders' share of `T`, `½ Σ m_i q̇_i²` with `q̇ = L·ẋ` (eq. 8).
    pub t_sliders: Id,
    /// The platform's rotational energy `½ ωᵀ(R J Rᵀ)ω`, computed as `½ Σ J_k ω_b,k²`.
    pub t_rotation: Id,
    /// Potential energy `V`.
    pub v: Id,
    /// Mass matrix `M`.
    pub mass: Vec<Vec<Id>>,
    /// Christoffel-form Coriolis matrix `C`.
    pub coriolis: Vec<Vec<Id>>,
    /// Coriolis vector `C·ẋ`.
    pub coriolis_vector: Vec<Id>,
    /// Gravity `G`.
    pub gravity: Vec<Id>,
    /// `Q_ext = (F, Hᵀ·N)`.
    pub external: Vec<Id>,
    /// Generalized forces `Q = M·ẍ + C·ẋ + G − Q_ext`.
    pub forces: Vec<Id>,
    /// The same dynamics differentiated in twist coordinates ([`twist`]), which the
    /// generated code uses for `q̇`, `q̈`, `C·ẋ`, `G`, `Q` and `τ`.
    pub twist: twist::Twist,
    /// The bound symbols `r_jk` of `R` (row `j`, column `k`).
    pub rotation: [[Symbol; 3]; 3],
    /// The bound symbols of the body vectors `s_i = R(c_i − p)` (`s1x … s6z`), leg by leg:
    /// the platform joints `C_i = P + s_i` relative to P, in OXYZ.
    pub joints: Vec<[Symbol; 3]>,
    /// The bound symbols of the body vector `e = R·p` (`ex`, `ey`, `ez`), from the
    /// platform's origin o to P, in OXYZ.
    pub tool: [Symbol; 3],
}

fn vec3(g: &Graph, s: [Symbol; 3]) -> Vec3 {
    s.map(|x| g.sym(x))
}

/// One symbol per [`Element`] of [`Params`], indexed by [`Element::position`]. Named
/// `base_1x`, `rod_1`, `tool_x`, `gravity`: field, leg 1–6, axis.
#[derive(Clone, Debug)]
pub struct ParamSymbols {
    symbols: [Symbol; ELEMENTS],
}

impl ParamSymbols {
    /// Creates the symbols in [`Element::all`]'s order.
    fn new(g: &mut Graph) -> ParamSymbols {
        const AXES: [&str; 3] = ["x", "y", "z"];
        let symbols = Element::all().map(|e| {
            let name = e.field.name();
            let leg = e.leg.map(|i| (i + 1).to_string()).unwrap_or_default();
            match e.axis {
                Some(k) => g.symbol(&format!("{name}_{leg}{}", AXES[k])),
                None if e.leg.is_some() => g.symbol(&format!("{name}_{leg}")),
                None => g.symbol(name),
            }
        });
        ParamSymbols { symbols }
    }

    /// The symbol of one number.
    pub fn get(&self, e: Element) -> Symbol {
        self.symbols[e.position()]
    }

    /// A scalar field's symbol.
    pub fn scalar(&self, field: Field) -> Symbol {
        self.get(Element {
            field,
            leg: None,
            axis: None,
        })
    }

    /// A 3-vector field's symbols.
    pub fn vec3(&self, field: Field) -> [Symbol; 3] {
        core::array::from_fn(|k| {
            self.get(Element {
                field,
                leg: None,
                axis: Some(k),
            })
        })
    }

    /// A per-leg field's symbol for leg `i` (0-based).
    pub fn leg(&self, field: Field, i: usize) -> Symbol {
        self.get(Element {
            field,
            leg: Some(i),
            axis: None,
        })
    }

    /// A per-leg 3-vector field's symbols for leg `i` (0-based).
    pub fn leg_vec3(&self, field: Field, i: usize) -> [Symbol; 3] {
        core::array::from_fn(|k| {
            self.get(Element {
                field,
                leg: Some(i),
                axis: Some(k),
            })
        })
    }

    /// Every element with its symbol, in [`Element::all`]'s order.
    pub fn iter(&self) -> impl Iterator<Item = (Element, Symbol)> + '_ {
        Element::all().into_iter().zip(self.symbols)
    }

    /// The struct input `p: &Params` that provides them.
    pub fn input(&self) -> Input {
        let fields = self
            .iter()
            .map(|(e, s)| (FieldPath::new(e.field.name(), e.indices()), s))
            .collect();
        Input::fields("p", "Params", fields)
    }
}

/// The numeric value of each parameter symbol for `params`, for folding a robot's numbers
/// into the generated code or evaluating with the interpreter.
pub fn param_values(inputs: &Inputs, params: &Params) -> Vec<(Symbol, f64)> {
    inputs
        .params
        .iter()
        .map(|(e, s)| (s, e.get(params)))
        .collect()
}

/// The implicit rule of eq. 9 in the direction given by `seeds` (the independent
/// symbols' derivatives): for each leg `(q_i, f_i, ∂f_i/∂q_i)`,
/// `dq_i = −(df_i with q_i held)/(∂f_i/∂q_i)`.
fn implicit(g: &mut Graph, seeds: &[(Symbol, Id)], legs: &[(Symbol, Id, Id)]) -> Result<Vec<Id>> {
    let mut held = Derivation::new();
    for &(s, v) in seeds {
        held.seed(s, v);
    }
    legs.iter()
        .map(|&(_, f, fq)| {
            let df = held.apply(g, f)?;
            let ratio = g.div(df, fq)?;
            Ok(g.neg(ratio))
        })
        .collect()
}

/// Evaluates `roots` with the interpreter: the bindings `lets` first, in order, each
/// bound into `env`, then the roots. This is how the engine's own evaluator computes the
/// model, independently of the generated code.
pub fn eval(g: &Graph, lets: &[(Symbol, Id)], env: &mut Env, roots: &[Id]) -> Result<Vec<f64>> {
    let lets = pgk_codegen::lower::needed_lets(g, lets, &[roots.to_vec()]);
    for (s, e) in lets {
        let v = g.eval1(e, env)?;
        env.set(s, v);
    }
    g.eval(roots, env)
}

/// Derives every quantity of the model for one convention, with all robot parameters
/// symbolic: a driver over the named steps below, in the order their results are needed.
pub fn derive(conv: Convention) -> Result<(Graph, Derived)> {
    let mut g = Graph::new();
    let inputs = input_symbols(&mut g);
    let (x, xd, xdd) = (inputs.x, inputs.xd, inputs.xdd);
    let or = orientation::derive(&mut g, conv, angles(x), angles(xd), angles(xdd))?;

    let mut bind = Bindings::rotation(&mut g, &or);
    let pos = vec3(&g, [x[0], x[1], x[2]]);
    let tool = vec3(&g, inputs.params.vec3(Field::Tool));
    // e = R·p, from o to P in OXYZ.
    let rp = bind.body_vector(&mut g, "e", tool);
    let cl = leg_closures(&mut g, &inputs.params, pos, tool, &mut bind)?;
    for (&q, &qd) in cl.q_sym.iter().zip(&cl.q_defs) {
        bind.lets.push((q, qd));
    }
    let mut td = time_derivative(&mut g, &inputs, or.omega, &mut bind, &cl)?;
    let ij = inverse_jacobian(&mut g, &inputs, &or.h, &mut bind, &cl)?;
    let mut partial = partial_derivations(&mut g, &x, &or.h, &bind.body, &cl.q_sym, &ij)?;
    // d/dt of l_ij from its definition (for Ṁ of the slider part, used by the tests).
    for (syms, defs) in ij.l_sym.iter().zip(&ij.l_defs) {
        for (&s, &def) in syms.iter().zip(defs) {
            let dl = td.dt.apply(&mut g, def)?;
            td.dt.seed(s, dl);
        }
    }
    // q̈ = d(q̇)/dt.
    let qdd: Vec<Id> = td
        .qd_defs
        .iter()
        .map(|&e| td.dt.apply(&mut g, e))
        .collect::<Result<_>>()?;

    let rod_ends: Vec<Vec3> = bind.body[1..].iter().map(|v| vec3(&g, *v)).collect();
    let legs = LegTerms {
        q_sym: &cl.q_sym,
        l: &ij.l,
        rod_ends: &rod_ends,
    };
    let en = energies(&mut g, &inputs, &or, pos, rp, &legs, &mut td.dt)?;
    let mass = g.hessian(en.t, &xd)?;
    let mass_p = g.hessian(en.t_p, &xd)?;
    let gravity: Vec<Id> = (0..6)
        .map(|j| partial[j].apply(&mut g, en.v))
        .collect::<Result<_>>()?;
    let mut dynamics = Dynamics {
        mass_p: &mass_p,
        gravity: &gravity,
        partial: &mut partial,
        qdd: &qdd,
        l: &ij.l,
    };
    let (coriolis_vector, external, forces) =
        coriolis_and_forces(&mut g, &inputs, &or, &en, &mut dynamics, &mut td.dt)?;
    // Christoffel C from ∂M/∂x.
    let xd_e: Vec<Id> = xd.iter().map(|&s| g.sym(s)).collect();
    let coriolis = christoffel(&mut g, &mass, &xd_e, |g, l, e| partial[l].apply(g, e))?;

    // The twist form.
    let zero = g.int(0);
    let no_ang_acc: Vec<(Symbol, Id)> = angles(xdd).iter().map(|&s| (s, zero)).collect();
    let eps0 = g.substitute(&or.epsilon, &no_ang_acc)?;
    let setup = twist::Setup {
        inputs: &inputs,
        omega: or.omega,
        omega_symbols: ij.om,
        qd: ij.qd_twist,
        jacobian: ij.twist_jacobian,
        epsilon: or.epsilon,
        epsilon_no_acc: [eps0[0], eps0[1], eps0[2]],
        h: or.h,
        r: bind.r_symbols,
        e: bind.body[0],
        s: bind.body[1..].to_vec(),
        legs: cl.legs.clone(),
        v: en.v,
    };
    let (rotation, joints, tool_vector) = (bind.r_symbols, bind.body[1..].to_vec(), bind.body[0]);
    let mut lets = bind.lets;
    let twist = twist::derive(&mut g, &setup, &mut lets)?;

    let derived = Derived {
        convention: conv,
        inputs,
        orientation: or,
        lets,
        reach: cl.reach,
        b: cl.b,
        c: cl.c,
        q_sym: cl.q_sym,
        qd: td.qd_defs,
        qdd,
        l: ij.l,
        t: en.t,
        t_sliders: en.t_s,
        t_rotation: en.t_rotation,
        v: en.v,
        mass,
        coriolis,
        coriolis_vector,
        gravity,
        external,
        forces,
        twist,
        rotation,
        joints,
        tool: tool_vector,
    };
    Ok((g, derived))
}

/// The columns of a 3×3 matrix (`H_k`, the k-th column of `H`).
fn columns(m: &Mat3) -> [Vec3; 3] {
    core::array::from_fn(|k| [m[0][k], m[1][k], m[2][k]])
}

/// The angles `(a1, a2, a3)` of a pose-like array.
fn angles(x: [Symbol; 6]) -> [Symbol; 3] {
    [x[3], x[4], x[5]]
}

/// The input symbols: pose `x = (X, Y, Z, a1, a2, a3)`, its rates `_d` and accelerations
/// `_dd`, the wrench `(Fx … Nz)` and one symbol per parameter.
fn input_symbols(g: &mut Graph) -> Inputs {
    let names = ["X", "Y", "Z", "a1", "a2", "a3"];
    let x: [Symbol; 6] = names.map(|n| g.symbol(n));
    let xd: [Symbol; 6] = names.map(|n| g.symbol(&format!("{n}_d")));
    let xdd: [Symbol; 6] = names.map(|n| g.symbol(&format!("{n}_dd")));
    let wrench: [Symbol; 6] = ["Fx", "Fy", "Fz", "Nx", "Ny", "Nz"].map(|n| g.symbol(n));
    let params = ParamSymbols::new(g);
    Inputs {
        x,
        xd,
        xdd,
        wrench,
        params,
    }
}

/// The bindings of the derivation, in order, and the body-fixed vectors among them.
struct Bindings {
    lets: Vec<(Symbol, Id)>,
    /// `R` as the expressions of its bound symbols.
    rsym: Mat3,
    /// The bound symbols `r_jk`.
    r_symbols: [[Symbol; 3]; 3],
    /// The body-fixed vectors `R·v` bound so far (`e` first, then `s_1 … s_6`).
    body: Vec<[Symbol; 3]>,
}

impl Bindings {
    /// `R` as nine bound symbols (computed once; only the body vectors' definitions use
    /// them).
    fn rotation(g: &mut Graph, or: &Orientation) -> Bindings {
        let mut lets: Vec<(Symbol, Id)> = Vec::new();
        let mut rsym = [[g.int(0); 3]; 3];
        let r_symbols: [[Symbol; 3]; 3] = core::array::from_fn(|i| {
            core::array::from_fn(|j| {
                let s = g.symbol(&format!("r{i}{j}"));
                lets.push((s, or.r[i][j]));
                rsym[i][j] = g.sym(s);
                s
            })
        });
        Bindings {
            lets,
            rsym,
            r_symbols,
            body: Vec::new(),
        }
    }

    /// A body-fixed vector `R·v` as three bound symbols `name{x,y,z}`, whose derivatives
    /// the derivations are told: `d/dt (R·v) = ω × R·v` and `∂(R·v)/∂a_k = H_k × R·v`,
    /// which is what `ω = H·ȧ` means (docs/model.md section 1).
    fn body_vector(&mut self, g: &mut Graph, name: &str, v: Vec3) -> Vec3 {
        let def = g.mat_vec(&self.rsym, v);
        let syms: [Symbol; 3] =
            core::array::from_fn(|k| g.symbol(&format!("{name}{}", ["x", "y", "z"][k])));
        for k in 0..3 {
            self.lets.push((syms[k], def[k]));
        }
        self.body.push(syms);
        syms.map(|s| g.sym(s))
    }
}

/// The legs' closures (eq. 1–6).
struct Closures {
    /// Per leg: `q_i`, the closure `f_i`, `∂f_i/∂q_i`.
    legs: Vec<(Symbol, Id, Id)>,
    q_sym: Vec<Symbol>,
    reach: Vec<Id>,
    b: Vec<Id>,
    c: Vec<Id>,
    /// `q_i = b_i + σ_i√(b_i² − c_i)`.
    q_defs: Vec<Id>,
}

/// Leg `i` (eq. 1–6): `C_i = P + R(c_i − p)`, `A_i = B_i + q_i·u_i`, the closure
/// `f_i = |C_i − A_i|² − ρ_i²` and its solution `q_i = b_i + σ_i√(b_i² − c_i)`.
fn leg_closures(
    g: &mut Graph,
    ps: &ParamSymbols,
    pos: Vec3,
    tool: Vec3,
    bind: &mut Bindings,
) -> Result<Closures> {
    let mut cl = Closures {
        legs: Vec::with_capacity(LEGS),
        q_sym: Vec::with_capacity(LEGS),
        reach: Vec::new(),
        b: Vec::new(),
        c: Vec::new(),
        q_defs: Vec::new(),
    };
    for i in 0..LEGS {
        let bp = vec3(g, ps.leg_vec3(Field::Base, i));
        let u = vec3(g, ps.leg_vec3(Field::Guide, i));
        let cj = vec3(g, ps.leg_vec3(Field::Joint, i));
        let rho = g.sym(ps.leg(Field::Rod, i));
        let sigma = g.sym(ps.leg(Field::Branch, i));
        let w = g.vsub(cj, tool);
        let rw = bind.body_vector(g, &format!("s{}", i + 1), w);
        let cpt = g.vadd(pos, rw);
        let d = g.vsub(cpt, bp);
        let b = g.dot(d, u);
        let d2 = g.norm2(d);
        let rho2 = g.powi(rho, 2)?;
        let c = g.sub(d2, rho2);
        let b2 = g.powi(b, 2)?;
        let disc = g.sub(b2, c);
        let root = g.sqrt(disc)?;
        let sr = g.mul(sigma, root);
        let q_def = g.add(b, sr);
        let q = g.symbol(&format!("q{}", i + 1));
        let qe = g.sym(q);
        let qu = g.vscale(qe, u);
        let n = g.vsub(d, qu);
        let n2 = g.norm2(n);
        let f = g.sub(n2, rho2);
        let fq = g.diff(f, q)?;
        cl.legs.push((q, f, fq));
        cl.q_sym.push(q);
        cl.reach.push(disc);
        cl.b.push(b);
        cl.c.push(c);
        cl.q_defs.push(q_def);
    }
    Ok(cl)
}

/// The time derivative and what it gives the legs.
struct TimeDerivatives {
    /// `q̇_i` by eq. 9, bound as `qd_i`.
    qd_defs: Vec<Id>,
    /// `d/dt`, seeded for every symbol (`q_i` by `qd_i`).
    dt: Derivation,
}

/// d/dt: `x → ẋ → ẍ`, `R·v → ω × R·v`, and `q_i` by eq. 9 (bound as the symbols `qd_i`).
fn time_derivative(
    g: &mut Graph,
    inputs: &Inputs,
    omega: Vec3,
    bind: &mut Bindings,
    cl: &Closures,
) -> Result<TimeDerivatives> {
    let (x, xd, xdd) = (inputs.x, inputs.xd, inputs.xdd);
    let mut tseeds: Vec<(Symbol, Id)> = Vec::new();
    for k in 0..6 {
        tseeds.push((x[k], g.sym(xd[k])));
        tseeds.push((xd[k], g.sym(xdd[k])));
    }
    for v in &bind.body {
        let ve = v.map(|s| g.sym(s));
        let d = g.cross(omega, ve);
        for k in 0..3 {
            tseeds.push((v[k], d[k]));
        }
    }
    let qd_defs = implicit(g, &tseeds, &cl.legs)?;
    let qd_sym: Vec<Symbol> = (0..LEGS)
        .map(|i| g.symbol(&format!("qd{}", i + 1)))
        .collect();
    let mut dt = Derivation::new();
    for &(s, v) in &tseeds {
        dt.seed(s, v);
    }
    for (&q, &qd) in cl.q_sym.iter().zip(&qd_sym) {
        let e = g.sym(qd);
        dt.seed(q, e);
    }
    for (&s, &e) in qd_sym.iter().zip(&qd_defs) {
        bind.lets.push((s, e));
    }
    Ok(TimeDerivatives { qd_defs, dt })
}

/// The inverse Jacobian and the twist Jacobian it comes from.
struct InverseJacobian {
    /// The symbols `om_k` standing for `ω` in the twist form.
    om: [Symbol; 3],
    /// `q̇_i` in twist form (`Ṗ = v`, `ḃ = ω × b`).
    qd_twist: Vec<Id>,
    /// `J = ∂q̇/∂(v, ω)`.
    twist_jacobian: Vec<Vec<Id>>,
    /// `L = J·blockdiag(I, H)`, entry by entry.
    l_defs: Vec<Vec<Id>>,
    /// The bound symbols `l_ij`.
    l_sym: Vec<Vec<Symbol>>,
    /// `L` as the expressions of its bound symbols.
    l: Vec<Vec<Id>>,
}

/// `L = ∂q̇/∂ẋ`, bound as symbols `l_ij` (so each entry is computed once). The entries
/// come from the twist Jacobian `J = ∂q̇/∂(v, ω)` (the implicit rule with
/// `d/dt b = ω × b` for the body vectors and `ω` as symbols `om_k`) and the chain rule
/// through `ω = H·ȧ`: `L = J·blockdiag(I, H)` (eq. 8–9). This is `∂q̇/∂ẋ` of the pose
/// form's `q̇`, in fewer operations (tests compare the two).
fn inverse_jacobian(
    g: &mut Graph,
    inputs: &Inputs,
    h: &Mat3,
    bind: &mut Bindings,
    cl: &Closures,
) -> Result<InverseJacobian> {
    let (x, xd) = (inputs.x, inputs.xd);
    let om: [Symbol; 3] = ["om_x", "om_y", "om_z"].map(|n| g.symbol(n));
    let om_e = vec3(g, om);
    let mut jseeds: Vec<(Symbol, Id)> = (0..3).map(|k| (x[k], g.sym(xd[k]))).collect();
    for v in &bind.body {
        let ve = v.map(|s| g.sym(s));
        let d = g.cross(om_e, ve);
        for k in 0..3 {
            jseeds.push((v[k], d[k]));
        }
    }
    let qd_twist = implicit(g, &jseeds, &cl.legs)?;
    let nu = [xd[0], xd[1], xd[2], om[0], om[1], om[2]];
    let twist_jacobian: Vec<Vec<Id>> = qd_twist
        .iter()
        .map(|&q| g.gradient(q, &nu))
        .collect::<Result<_>>()?;
    let mut l_defs: Vec<Vec<Id>> = Vec::with_capacity(LEGS);
    for j in &twist_jacobian {
        let mut row = j[..3].to_vec();
        for col in columns(h) {
            let terms: Vec<Id> = (0..3).map(|m| g.mul(j[3 + m], col[m])).collect();
            row.push(g.sum(&terms));
        }
        l_defs.push(row);
    }
    let mut l_sym = vec![vec![x[0]; 6]; LEGS];
    let mut l = vec![vec![g.int(0); 6]; LEGS];
    // The l_ij bindings go before the qd_i ones, which use them.
    for i in 0..LEGS {
        for j in 0..6 {
            let s = g.symbol(&format!("l{}{}", i + 1, j + 1));
            l_sym[i][j] = s;
            l[i][j] = g.sym(s);
            let at = bind.lets.len() - LEGS;
            bind.lets.insert(at, (s, l_defs[i][j]));
        }
    }
    Ok(InverseJacobian {
        om,
        qd_twist,
        twist_jacobian,
        l_defs,
        l_sym,
        l,
    })
}

/// The partial derivations `∂/∂x_j`: `∂q_i/∂x_j = l_ij`, `∂(R·v)/∂a_k = H_k × R·v`, and
/// `∂l_ik/∂x_j` from `l_ik`'s definition.
fn partial_derivations(
    g: &mut Graph,
    x: &[Symbol; 6],
    h: &Mat3,
    body: &[[Symbol; 3]],
    q_sym: &[Symbol],
    ij: &InverseJacobian,
) -> Result<Vec<Derivation>> {
    let h_cols = columns(h);
    let mut partial: Vec<Derivation> = Vec::with_capacity(6);
    for j in 0..6 {
        let mut d = Derivation::new();
        let one = g.int(1);
        d.seed(x[j], one);
        if j >= 3 {
            for v in body {
                let ve = v.map(|s| g.sym(s));
                let dv = g.cross(h_cols[j - 3], ve);
                for k in 0..3 {
                    d.seed(v[k], dv[k]);
                }
            }
        }
        for (&q, row) in q_sym.iter().zip(&ij.l) {
            d.seed(q, row[j]);
        }
        for i in 0..LEGS {
            for k in 0..6 {
                let dl = d.apply(g, ij.l_defs[i][k])?;
                d.seed(ij.l_sym[i][k], dl);
            }
        }
        partial.push(d);
    }
    Ok(partial)
}

/// The energies of docs/model.md section 3.
struct Energies {
    /// `T`.
    t: Id,
    /// The share of `T` differentiated as it stands: platform, payload and rods.
    t_p: Id,
    /// The sliders' share `½ Σ m_i q̇_i²`.
    t_s: Id,
    /// The platform's rotational energy.
    t_rotation: Id,
    /// `V`.
    v: Id,
    /// The sliders' inertial masses `m_i + m_r,i` (the reflected rotor mass moves with
    /// the slider; docs/model.md section 9).
    m_inertial: Vec<Id>,
}

/// What the energies read of the legs.
struct LegTerms<'a> {
    /// The symbols `q_i`.
    q_sym: &'a [Symbol],
    /// `L` (bound symbols).
    l: &'a [Vec<Id>],
    /// `C_i − P = R(c_i − p)` per leg (bound symbols).
    rod_ends: &'a [Vec3],
}

/// `T` and `V` (docs/model.md section 3, eq. 13–15): platform mass at o, payload at P,
/// rotation `½ Σ J_k ω_b,k²`, sliders `½ Σ (m_i + m_r,i) q̇_i²` with `q̇ = L·ẋ` (eq. 8;
/// the reflected rotor mass `m_r,i` of section 9 is kinetic only: `V` has `m_i` alone),
/// and the rods of section 10.
fn energies(
    g: &mut Graph,
    inputs: &Inputs,
    or: &Orientation,
    pos: Vec3,
    rp: Vec3,
    legs: &LegTerms<'_>,
    dt: &mut Derivation,
) -> Result<Energies> {
    let (q_sym, l, rod_ends) = (legs.q_sym, legs.l, legs.rod_ends);
    let ps = &inputs.params;
    let xd = inputs.xd;
    let m_o = g.sym(ps.scalar(Field::PlatformMass));
    let m_p = g.sym(ps.scalar(Field::PayloadMass));
    let grav = g.sym(ps.scalar(Field::Gravity));
    let inertia = vec3(g, ps.vec3(Field::Inertia));
    let o = g.vsub(pos, rp);
    let v_o = [dt.apply(g, o[0])?, dt.apply(g, o[1])?, dt.apply(g, o[2])?];
    let v_p = vec3(g, [xd[0], xd[1], xd[2]]);
    let vo2 = g.norm2(v_o);
    let vp2 = g.norm2(v_p);
    let mut rot_terms = Vec::new();
    for (&wk, &jk) in or.omega_body.iter().zip(&inertia) {
        let wk2 = g.powi(wk, 2)?;
        rot_terms.push((g.mul(jk, wk2), 0.5));
    }
    let t_rotation = g.linear(0.0, &rot_terms);
    let mut tp_terms = vec![
        (g.mul(m_o, vo2), 0.5),
        (g.mul(m_p, vp2), 0.5),
        (t_rotation, 1.0),
    ];
    let m_s: Vec<Id> = (0..LEGS)
        .map(|i| g.sym(ps.leg(Field::SliderMass, i)))
        .collect();
    let m_inertial: Vec<Id> = (0..LEGS)
        .map(|i| {
            let m_r = g.sym(ps.leg(Field::RotorMass, i));
            g.add(m_s[i], m_r)
        })
        .collect();
    let mut ts_terms = Vec::new();
    let xd_v: Vec<Id> = xd.iter().map(|&s| g.sym(s)).collect();
    let mut qd = Vec::with_capacity(LEGS);
    for i in 0..LEGS {
        // Eq. 8: q̇_i = Σ_j l_ij ẋ_j.
        let qdi = dot(g, &l[i], &xd_v);
        let q2 = g.powi(qdi, 2)?;
        ts_terms.push((g.mul(m_inertial[i], q2), 0.5));
        qd.push(qdi);
    }
    let t_s = g.linear(0.0, &ts_terms);
    // The rods (docs/model.md section 10): a uniform slender bar from A_i = B_i + q_i u_i
    // to C_i = P + R(c_i − p), T_rod = (m_rod/6)(|Ȧ|² + Ȧ·Ċ + |Ċ|²) and
    // V_rod = m_rod g (A_z + C_z)/2. Their energy is not of the form ½ m q̇², so it joins
    // the platform's share, which is differentiated as it stands.
    let mut rod_t = Vec::with_capacity(LEGS);
    let mut rod_v = Vec::with_capacity(LEGS);
    for i in 0..LEGS {
        let m_rod = g.sym(ps.leg(Field::RodMass, i));
        let u = vec3(g, ps.leg_vec3(Field::Guide, i));
        let bp = vec3(g, ps.leg_vec3(Field::Base, i));
        let s_i = rod_ends[i];
        let qe = g.sym(q_sym[i]);
        let a_dot = g.vscale(qd[i], u);
        let c = g.vadd(pos, s_i);
        let c_dot = [dt.apply(g, c[0])?, dt.apply(g, c[1])?, dt.apply(g, c[2])?];
        let aa = g.norm2(a_dot);
        let ac = g.dot(a_dot, c_dot);
        let cc = g.norm2(c_dot);
        let sum = g.sum(&[aa, ac, cc]);
        rod_t.push((g.mul(m_rod, sum), 1.0 / 6.0));
        let qu = g.mul(qe, u[2]);
        let heights = g.sum(&[bp[2], qu, c[2]]);
        let mh = g.mul(m_rod, heights);
        rod_v.push(g.linear(0.0, &[(mh, 0.5)]));
    }
    let t_rods = g.linear(0.0, &rod_t);
    tp_terms.push((t_rods, 1.0));
    let t_p = g.linear(0.0, &tp_terms);
    let t = g.add(t_p, t_s);
    let z_o = o[2];
    let mut v_terms = vec![g.mul(m_o, z_o), g.mul(m_p, pos[2])];
    for i in 0..LEGS {
        let uz = g.sym(ps.leg_vec3(Field::Guide, i)[2]);
        let qe = g.sym(q_sym[i]);
        v_terms.push(g.product(&[m_s[i], qe, uz]));
    }
    v_terms.extend(rod_v);
    let vsum = g.sum(&v_terms);
    let v = g.mul(grav, vsum);
    Ok(Energies {
        t,
        t_p,
        t_s,
        t_rotation,
        v,
        m_inertial,
    })
}

/// What [`coriolis_and_forces`] needs of the earlier steps.
struct Dynamics<'a> {
    /// The platform's mass matrix `M_p = ∂²T_p/∂ẋ²`.
    mass_p: &'a [Vec<Id>],
    /// `G = ∂V/∂x`.
    gravity: &'a [Id],
    /// The partial derivations `∂/∂x_j`.
    partial: &'a mut [Derivation],
    /// `q̈`.
    qdd: &'a [Id],
    /// `L`.
    l: &'a [Vec<Id>],
}

/// `C·ẋ`, `Q_ext = (F, Hᵀ·N)` and `Q = M·ẍ + C·ẋ + G − Q_ext` (docs/model.md section 4):
/// for the platform `Ṁ_p·ẋ − ∂T_p/∂x`, for the sliders `Lᵀ·diag(m)·(q̈ at ẍ = 0)` in
/// `C·ẋ` and `Lᵀ·diag(m)·q̈` in `M·ẍ + C·ẋ`.
fn coriolis_and_forces(
    g: &mut Graph,
    inputs: &Inputs,
    or: &Orientation,
    en: &Energies,
    dy: &mut Dynamics<'_>,
    dt: &mut Derivation,
) -> Result<(Vec<Id>, Vec<Id>, Vec<Id>)> {
    let (xd, xdd, wrench) = (inputs.xd, inputs.xdd, inputs.wrench);
    let xd_e: Vec<Id> = xd.iter().map(|&s| g.sym(s)).collect();
    let xdd_e: Vec<Id> = xdd.iter().map(|&s| g.sym(s)).collect();
    let zero = g.int(0);
    let no_acc: Vec<(Symbol, Id)> = xdd.iter().map(|&s| (s, zero)).collect();
    let qdd0 = g.substitute(dy.qdd, &no_acc)?;
    let mut coriolis_vector = Vec::with_capacity(6);
    let mut forces = Vec::with_capacity(6);
    let f_n = vec3(g, [wrench[3], wrench[4], wrench[5]]);
    let ht = g.transpose(&or.h);
    let htn = g.mat_vec(&ht, f_n);
    let external: Vec<Id> = vec![
        g.sym(wrench[0]),
        g.sym(wrench[1]),
        g.sym(wrench[2]),
        htn[0],
        htn[1],
        htn[2],
    ];
    let mp_xdd = mat_vec(g, dy.mass_p, &xdd_e);
    for j in 0..6 {
        let mdot: Vec<Id> = dy.mass_p[j]
            .iter()
            .map(|&m| dt.apply(g, m))
            .collect::<Result<_>>()?;
        let a1 = dot(g, &mdot, &xd_e);
        let a2 = dy.partial[j].apply(g, en.t_p)?;
        let cp = g.sub(a1, a2);
        let lj: Vec<Id> = (0..LEGS)
            .map(|i| g.mul(en.m_inertial[i], dy.l[i][j]))
            .collect();
        let s0 = dot(g, &lj, &qdd0);
        let s1 = dot(g, &lj, dy.qdd);
        coriolis_vector.push(g.add(cp, s0));
        let qj = g.linear(
            0.0,
            &[
                (mp_xdd[j], 1.0),
                (cp, 1.0),
                (s1, 1.0),
                (dy.gravity[j], 1.0),
                (external[j], -1.0),
            ],
        );
        forces.push(qj);
    }
    Ok((coriolis_vector, external, forces))
}

/// What the generated functions output, as expressions; matrices flattened row by row.
struct Outputs {
    /// `q_i` (the bound symbols).
    q: Vec<Id>,
    /// `q̇` (twist form).
    qd: Vec<Id>,
    /// `q̈` (twist form).
    qdd: Vec<Id>,
    /// `L`.
    l: Vec<Id>,
    /// `ω`.
    omega: Vec<Id>,
    /// `ε`.
    epsilon: Vec<Id>,
    /// `H`.
    h: Vec<Id>,
    /// `M`.
    mass: Vec<Id>,
    /// Christoffel `C`.
    coriolis: Vec<Id>,
    /// `C·ẋ` (twist form).
    coriolis_vector: Vec<Id>,
    /// `G` (twist form).
    gravity: Vec<Id>,
    /// `Q` (twist form).
    forces: Vec<Id>,
    /// `b_i² − c_i`.
    reach: Vec<Id>,
    /// The twist Jacobian `J`.
    jacobian: Vec<Id>,
    /// `W − W_ext` about P.
    platform_wrench: Vec<Id>,
    /// The sliders' own forces `f_s`.
    slider_forces: Vec<Id>,
    /// The bias `C·ẋ + G − Q_ext`: `Q` at `ẍ = 0`, for forward dynamics.
    bias: Vec<Id>,
    /// `[T, V]`.
    energy: Vec<Id>,
    /// `R`, row-major (the bound symbols `r_jk`).
    rotation: Vec<Id>,
    /// `s_i = R(c_i − p)` leg by leg (the bound symbols).
    joints: Vec<Id>,
}

impl Outputs {
    fn of(g: &mut Graph, d: &Derived) -> Result<Outputs> {
        Ok(Outputs {
            q: d.q_sym.iter().map(|&s| g.sym(s)).collect(),
            qd: d.twist.qd.clone(),
            qdd: d.twist.qdd.clone(),
            l: flatten(&d.l),
            omega: d.orientation.omega.to_vec(),
            epsilon: d.orientation.epsilon.to_vec(),
            h: d.orientation.h.iter().flatten().copied().collect(),
            mass: flatten(&d.mass),
            coriolis: flatten(&d.coriolis),
            coriolis_vector: d.twist.coriolis_vector.clone(),
            gravity: d.twist.gravity.clone(),
            forces: d.twist.forces.clone(),
            reach: d.reach.clone(),
            jacobian: flatten(&d.twist.jacobian),
            platform_wrench: d.twist.platform_wrench.clone(),
            slider_forces: d.twist.slider_forces.clone(),
            bias: g.substitute(&d.twist.forces, &d.twist.no_acceleration)?,
            energy: vec![d.t, d.v],
            rotation: d.rotation.iter().flatten().map(|&s| g.sym(s)).collect(),
            joints: d.joints.iter().flatten().map(|&s| g.sym(s)).collect(),
        })
    }

    /// Every output, in declaration order.
    fn each_mut(&mut self) -> [&mut Vec<Id>; 20] {
        [
            &mut self.q,
            &mut self.qd,
            &mut self.qdd,
            &mut self.l,
            &mut self.omega,
            &mut self.epsilon,
            &mut self.h,
            &mut self.mass,
            &mut self.coriolis,
            &mut self.coriolis_vector,
            &mut self.gravity,
            &mut self.forces,
            &mut self.reach,
            &mut self.jacobian,
            &mut self.platform_wrench,
            &mut self.slider_forces,
            &mut self.bias,
            &mut self.energy,
            &mut self.rotation,
            &mut self.joints,
        ]
    }
}

/// Each parameter symbol with `params`' number as a constant.
fn fold_map(g: &mut Graph, inputs: &Inputs, params: &Params) -> Result<Vec<(Symbol, Id)>> {
    param_values(inputs, params)
        .iter()
        .map(|&(s, v)| g.constant(v).map(|c| (s, c)))
        .collect()
}

/// Substitutes `params`' numbers for the parameter symbols in the bindings and the
/// outputs (a specialised build).
fn fold_params(
    g: &mut Graph,
    inputs: &Inputs,
    params: &Params,
    lets: &mut [(Symbol, Id)],
    outs: &mut Outputs,
) -> Result<()> {
    let map = fold_map(g, inputs, params)?;
    let let_exprs: Vec<Id> = lets.iter().map(|&(_, e)| e).collect();
    let new_lets = g.substitute(&let_exprs, &map)?;
    for (l, e) in lets.iter_mut().zip(new_lets) {
        l.1 = e;
    }
    for o in outs.each_mut() {
        *o = g.substitute(o, &map)?;
    }
    Ok(())
}

/// `f` with `map`'s numbers (each parameter symbol to its constant) substituted into its
/// bindings and outputs, and without its parameters input `p`: a folded build's function
/// made from a parametric one. Returns where `p` stood among the inputs, if it did.
pub(super) fn fold_function(
    g: &mut Graph,
    f: &mut Function,
    map: &[(Symbol, Id)],
) -> Result<Option<usize>> {
    let exprs: Vec<Id> = f.lets.iter().map(|&(_, e)| e).collect();
    let new = g.substitute(&exprs, map)?;
    for (l, e) in f.lets.iter_mut().zip(new) {
        l.1 = e;
    }
    for o in &mut f.outputs {
        o.values = g.substitute(&o.values, map)?;
    }
    let at = f.inputs.iter().position(|i| i.name() == "p");
    if let Some(at) = at {
        f.inputs.remove(at);
    }
    Ok(at)
}

/// The functions to generate for one convention. With `fold`, that robot's numbers are
/// substituted for the parameter symbols (a specialised build without a `p` input).
pub fn model(conv: Convention, fold: Option<&Params>) -> Result<Model> {
    let (mut g, d) = derive(conv)?;
    let x = Input::array("x", &d.inputs.x);
    let xd = Input::array("xd", &d.inputs.xd);
    let xdd = Input::array("xdd", &d.inputs.xdd);
    let wrench = Input::array("wrench", &d.inputs.wrench);
    let p = d.inputs.params.input();
    let mut lets = d.lets.clone();
    let mut outs = Outputs::of(&mut g, &d)?;
    let with_p = fold.is_none();
    if let Some(params) = fold {
        fold_params(&mut g, &d.inputs, params, &mut lets, &mut outs)?;
    }
    let Outputs {
        q,
        qd,
        qdd,
        l,
        omega: w,
        epsilon: e,
        h,
        mass: m,
        coriolis: c,
        coriolis_vector: cv,
        gravity: gr,
        forces: gf,
        reach,
        jacobian: jac,
        platform_wrench: pw,
        slider_forces: fs,
        bias,
        energy,
        rotation,
        joints,
    } = outs;
    let reach_doc = "b_i² − c_i per leg (m²): negative where leg i cannot reach the pose (docs/model.md section 2)";
    let jac_doc = "J, 6×6 row-major: row i is ∂q̇_i/∂(v_P, ω) (m/m, m/rad)";
    let pw_doc = "W − W_ext: force (N) and moment about P (N·m), OXYZ";
    let r_doc = "R, 3×3 row-major: the platform's rotation oxyz → OXYZ (docs/model.md section 1)";
    let s_doc = "s_i = R(c_i − p) leg by leg, (x, y, z) each (m): the platform joints C_i = P + s_i \
                 relative to P, OXYZ (docs/model.md section 2)";
    let fs_doc = "f_s,i = (m_i + m_r,i) q̈_i + m_i g u_i,z, and the rod's share at its slider \
                  end (docs/model.md section 10) (N)";
    let leg_fn = |name: &str, doc: &str, ins: Vec<&Input>| {
        let mut f = Function::new(name, doc);
        if with_p {
            f = f.input(p.clone());
        }
        for i in ins {
            f = f.input(i.clone());
        }
        f.lets(&lets)
    };
    let functions = vec![
        leg_fn(
            "actuator_positions",
            "Actuator positions q (m) by the inverse kinematics (docs/model.md section 2, eq. 5–6).",
            vec![&x],
        )
        .output("q", q.clone(), "q_i (m)")
        .output("reach", reach.clone(), reach_doc),
        leg_fn(
            "actuator_velocities",
            "Actuator velocities q̇ = L·ẋ (m/s) (eq. 8–9).",
            vec![&x, &xd],
        )
        .output("qd", qd.clone(), "q̇_i (m/s)")
        .output("reach", reach.clone(), reach_doc),
        leg_fn(
            "actuator_accelerations",
            "Actuator accelerations q̈ = L·ẍ + L̇·ẋ (m/s²).",
            vec![&x, &xd, &xdd],
        )
        .output("qdd", qdd.clone(), "q̈_i (m/s²)")
        .output("reach", reach.clone(), reach_doc),
        leg_fn(
            "inverse_jacobian",
            "Inverse Jacobian L = ∂q/∂x (docs/model.md section 2, eq. 9); row i is leg i.",
            vec![&x],
        )
        .output("l", l.clone(), "L, 6×6 row-major (m/m, m/rad)")
        .output("reach", reach.clone(), reach_doc),
        Function::new(
            "angular_velocity",
            "Angular velocity ω in OXYZ (rad/s), `[ω]× = Ṙ·Rᵀ` (eq. 10 for zxz).",
        )
        .input(x.clone())
        .input(xd.clone())
        .output("w", w, "ω (rad/s), OXYZ"),
        Function::new(
            "angular_acceleration",
            "Angular acceleration ε = dω/dt in OXYZ (rad/s²) (eq. 11 for zxz).",
        )
        .input(x.clone())
        .input(xd.clone())
        .input(xdd.clone())
        .output("e", e, "ε (rad/s²), OXYZ"),
        Function::new(
            "angular_velocity_matrix",
            "H(a) with ω = H·ȧ (docs/model.md section 1).",
        )
        .input(x.clone())
        .output("h", h, "H, 3×3 row-major"),
        leg_fn(
            "mass_matrix",
            "Mass matrix M = ∂²T/∂ẋ² (docs/model.md section 4).",
            vec![&x],
        )
        .output("m", m.clone(), "M, 6×6 row-major (kg, kg·m, kg·m²)")
        .output("reach", reach.clone(), reach_doc),
        leg_fn(
            "coriolis_matrix",
            "Christoffel-form Coriolis matrix C (docs/model.md section 4); Ṁ − 2C is skew-symmetric.",
            vec![&x, &xd],
        )
        .output("c", c, "C, 6×6 row-major")
        .output("reach", reach.clone(), reach_doc),
        leg_fn(
            "coriolis_vector",
            "Coriolis and centrifugal terms C·ẋ (N, N·m per rad).",
            vec![&x, &xd],
        )
        .output("c", cv, "C·ẋ")
        .output("reach", reach.clone(), reach_doc),
        leg_fn(
            "gravity",
            "Gravity terms G = ∂V/∂x (N, N·m per rad).",
            vec![&x],
        )
        .output("g", gr, "G")
        .output("reach", reach.clone(), reach_doc),
        leg_fn(
            "generalized_forces",
            "Generalized forces Q = M·ẍ + C·ẋ + G − Q_ext (docs/model.md section 4).",
            vec![&x, &xd, &xdd, &wrench],
        )
        .output("gf", gf.clone(), "Q (N, N·m per rad)")
        .output("reach", reach.clone(), reach_doc),
        leg_fn(
            "energies",
            "Kinetic and potential energy [T, V] (J) of docs/model.md sections 3 and 10; V is \
             zero at Z = 0 and q = 0.",
            vec![&x, &xd],
        )
        .output("e", energy, "[T, V] (J)")
        .output("reach", reach.clone(), reach_doc),
        leg_fn(
            "kinematics",
            "Actuator positions and the inverse Jacobian in one pass, for forward kinematics.",
            vec![&x],
        )
        .output("q", q.clone(), "q_i (m)")
        .output("l", l.clone(), "L, 6×6 row-major")
        .output("reach", reach.clone(), reach_doc),
        leg_fn(
            "dynamics_terms",
            "What forward dynamics needs in one pass: M, L and the bias C·ẋ + G − Q_ext, so \
             that M·ẍ = Lᵀ·τ − bias (docs/model.md section 4).",
            vec![&x, &xd, &wrench],
        )
        .output("m", m.clone(), "M, 6×6 row-major")
        .output("l", l.clone(), "L, 6×6 row-major")
        .output("bias", bias, "C·ẋ + G − Q_ext")
        .output("reach", reach.clone(), reach_doc),
        leg_fn(
            "inverse_dynamics",
            "Everything the actuator forces need, in one pass, in twist coordinates: q, the \
             twist Jacobian J (q̇ = J·(v_P, ω)), the wrench W − W_ext about P that the rods \
             must apply to platform and payload, and the sliders' own forces f_s, so that \
             τ = L⁻ᵀ·Q = J⁻ᵀ·(W − W_ext) + f_s (docs/model.md section 4, eq. 18).",
            vec![&x, &xd, &xdd, &wrench],
        )
        .output("q", q.clone(), "q_i (m)")
        .output("j", jac.clone(), jac_doc)
        .output("w", pw.clone(), pw_doc)
        .output("fs", fs.clone(), fs_doc)
        .output("reach", reach.clone(), reach_doc),
        leg_fn(
            "simulation_terms",
            "Everything an inverse-dynamics simulation needs at one state, in one pass: the \
             actuators' q, q̇ and q̈ (as actuator_positions, actuator_velocities and \
             actuator_accelerations give them) and the terms of inverse_dynamics, sharing \
             the inverse kinematics; and the rotation R and the platform joints relative to \
             P that it computes on the way, for the geometry checks (docs/model.md section \
             11).",
            vec![&x, &xd, &xdd, &wrench],
        )
        .output("q", q, "q_i (m)")
        .output("qd", qd, "q̇_i (m/s)")
        .output("qdd", qdd, "q̈_i (m/s²)")
        .output("j", jac, jac_doc)
        .output("w", pw, pw_doc)
        .output("fs", fs, fs_doc)
        .output("r", rotation, r_doc)
        .output("s", joints, s_doc)
        .output("reach", reach, reach_doc),
    ];
    let mut functions = functions;
    let ins = [&x, &xd, &xdd, &wrench];
    let fold_with = match fold {
        Some(params) => Some(fold_map(&mut g, &d.inputs, params)?),
        None => None,
    };
    let p_input = with_p.then_some(&p);
    let rd = residual_derivatives(&mut g, &d, p_input, ins, &lets, fold_with.as_deref())?;
    functions.push(rd);
    if with_p {
        functions.extend(massless_rods(&mut g, &d.inputs, &functions)?);
        functions.extend(leg_kernels::functions(
            &mut g,
            &d,
            &leg_kernels::Build::Parametric,
        )?);
    }
    let ins = [&x, &xd, &xdd];
    let rt = regressor_function(&mut g, &d, p_input, ins, &lets, fold_with.as_deref())?;
    functions.push(rt);
    if let (Some(map), Some(params)) = (fold_with.as_deref(), fold) {
        let rods = params.rod_mass.iter().any(|&m| m != 0.0);
        let build = leg_kernels::Build::Folded { map, rods };
        functions.extend(leg_kernels::functions(&mut g, &d, &build)?);
    }
    Ok(Model {
        graph: g,
        functions,
    })
}

/// `regressor_terms`: what the checked API needs for the regressor `Y(x, ẋ, ẍ)` of the
/// standard parameters (docs/model.md section 15, [`regressor`]), in one pass, over the
/// bindings `lets`. With `fold`, one robot's numbers substituted into the bindings the
/// regressor adds and into every output (`lets` then hold them already), and no `p` input:
/// the same values as the parametric function at that robot's parameters.
fn regressor_function(
    g: &mut Graph,
    d: &Derived,
    p: Option<&Input>,
    [x, xd, xdd]: [&Input; 3],
    lets: &[(Symbol, Id)],
    fold: Option<&[(Symbol, Id)]>,
) -> Result<Function> {
    let mut lets = lets.to_vec();
    let cols = regressor::derive(g, d, &mut lets)?;
    let q: Vec<Id> = d.q_sym.iter().map(|&s| g.sym(s)).collect();
    let mut f = Function::new(
        "regressor_terms",
        "The regressor's generated part (docs/model.md section 15): q, q̇, the twist Jacobian \
         J and, for each standard parameter π_k that enters the platform's wrench W or the \
         sliders' forces f_s, its column ∂W/∂π_k and ∂f_s/∂π_k, so that \
         Y_k = J⁻ᵀ·∂W/∂π_k + ∂f_s/∂π_k.",
    );
    if let Some(p) = p {
        f = f.input(p.clone());
    }
    let mut f = f
        .input(x.clone())
        .input(xd.clone())
        .input(xdd.clone())
        .lets(&lets)
        .output("q", q, "q_i (m)")
        .output("qd", d.twist.qd.clone(), "q̇_i (m/s)")
        .output(
            "j",
            flatten(&d.twist.jacobian),
            "J, 6×6 row-major: row i is ∂q̇_i/∂(v_P, ω) (m/m, m/rad)",
        )
        .output(
            "yw",
            cols.wrench,
            "∂W/∂π_k, column by column (6 values each: force N, moment about P N·m, OXYZ), \
             for the platform's m, h (oxyz), I about P (xx, xy, xz, yy, yz, zz) and the rods' \
             masses 1–6",
        )
        .output(
            "ys",
            cols.slider,
            "∂f_s,i/∂π per leg (N per kg): the sliders' masses 1–6, the rotors' reflected \
             masses 1–6, the rods' masses 1–6",
        )
        .output(
            "reach",
            d.reach.clone(),
            "b_i² − c_i per leg (m²): negative where leg i cannot reach the pose (docs/model.md section 2)",
        );
    if let Some(map) = fold {
        fold_function(g, &mut f, map)?;
    }
    Ok(f)
}

/// The one generated function of the derivatives ([`derivatives`], docs/model.md section
/// 14): the residual `r = Q − Lᵀ·τ` at a given `τ` and its partials in `x`, `ẋ` and `ẍ`,
/// `L`, `∂q̇/∂x` and the reach margins; with `fold`, one robot's numbers substituted (the
/// bindings `lets` then hold them already).
fn residual_derivatives(
    g: &mut Graph,
    d: &Derived,
    p: Option<&Input>,
    [x, xd, xdd, wrench]: [&Input; 4],
    lets: &[(Symbol, Id)],
    fold: Option<&[(Symbol, Id)]>,
) -> Result<Function> {
    let dv = derivatives::derive(g, d)?;
    let tau = Input::array("tau", &dv.tau);
    let mut f = Function::new(
        "residual_derivatives",
        "The implicit residual r = Q − Lᵀ·τ = M·ẍ + C·ẋ + G − Q_ext − Lᵀ·τ at the actuator \
         forces τ (N) and its partial derivatives, derived in forward mode from Q \
         (docs/model.md section 14): ∂r/∂x, ∂r/∂ẋ, ∂r/∂ẍ = M; ∂r/∂τ = −Lᵀ from L; and \
         ∂q̇/∂x for the drive's viscous friction. No linear solve: the checked API turns \
         these into the derivatives of τ and of ẍ by one factorisation.",
    );
    if let Some(p) = p {
        f = f.input(p.clone());
    }
    let mut f = f
        .input(x.clone())
        .input(xd.clone())
        .input(xdd.clone())
        .input(wrench.clone())
        .input(tau)
        .lets(lets)
        .output("r", dv.residual, "r = Q − Lᵀ·τ (N, N·m per rad)")
        .output(
            "dr_dx",
            flatten(&dv.d_pose),
            "∂r/∂x, 6×6 row-major: row k is r_k, column j is x_j",
        )
        .output("dr_dxd", flatten(&dv.d_vel), "∂r/∂ẋ, 6×6 row-major")
        .output("m", flatten(&dv.d_acc), "∂r/∂ẍ = M, 6×6 row-major")
        .output("l", flatten(&d.l), "L, 6×6 row-major (∂r/∂τ = −Lᵀ)")
        .output(
            "dqd_dx",
            flatten(&dv.d_qd_d_pose),
            "∂q̇/∂x, 6×6 row-major: row i is leg i (1/s, m/(rad·s))",
        )
        .output(
            "reach",
            d.reach.clone(),
            "b_i² − c_i per leg (m²): negative where leg i cannot reach the pose (docs/model.md section 2)",
        );
    if let Some(map) = fold {
        fold_function(g, &mut f, map)?;
    }
    Ok(f)
}

/// The functions that the checked API runs at every sample or step, once more with every
/// rod's mass zero (docs/model.md section 10), named `…_massless_rods`: the API runs these
/// when every rod is massless, so the rods' terms cost nothing there.
pub const MASSLESS_RODS: [&str; 8] = [
    "mass_matrix",
    "coriolis_vector",
    "gravity",
    "generalized_forces",
    "dynamics_terms",
    "inverse_dynamics",
    "simulation_terms",
    "residual_derivatives",
];

/// [`MASSLESS_RODS`]'s functions of `functions` with the rods' masses substituted by zero.
fn massless_rods(g: &mut Graph, inputs: &Inputs, functions: &[Function]) -> Result<Vec<Function>> {
    let zero = g.int(0);
    let no_rods: Vec<(Symbol, Id)> = (0..LEGS)
        .map(|i| (inputs.params.leg(Field::RodMass, i), zero))
        .collect();
    let mut out = Vec::new();
    for name in MASSLESS_RODS {
        let Some(f) = functions.iter().find(|f| f.name == name) else {
            continue;
        };
        let mut v = f.clone();
        v.name = format!("{name}_massless_rods");
        v.doc = format!(
            "`{name}` with every rod's mass zero (docs/model.md section 10), which the \
             checked API runs for a robot of massless rods: the same outputs without the \
             rods' operations."
        );
        for o in &mut v.outputs {
            o.values = g.substitute(&o.values, &no_rods)?;
        }
        out.push(v);
    }
    Ok(out)
}
