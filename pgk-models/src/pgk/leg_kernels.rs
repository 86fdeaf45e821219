//! The residual's derivatives in pieces small enough to stay in the instruction cache
//! (docs/model.md section 14; BENCHMARKS.md, "Derivatives of the dynamics"): the one
//! function `residual_derivatives` is about 100 KB of straight-line code, and code of that
//! length is read from the second-level cache at every call. The pieces:
//!
//! - `platform_twist_partials`: the platform's rotation `R`, `ω` and `ε`, and the
//!   platform's share of the twist residual, `W − W_ext` with every leg's masses zero,
//!   with its partials in the eighteen twist coordinates.
//! - `leg_twist_partials`: the share of leg 1 (its slider, rotor and rod, and `J_1ᵀ·(f_s,1 −
//!   τ_1)`), with the platform's, the payload's and the other legs' masses zero, and
//!   `q̇_1`, with their twist partials. It reads `R`, `ω`, `ε` as inputs, so it computes no
//!   trigonometry; run with a parameter set whose leg 1 is leg `i` it gives leg `i`'s share
//!   (`Params::with_leg_first`), so one kernel serves the six legs.
//! - `pose_partials`: from the sums of the shares, the residual and its partials in the
//!   pose coordinates by the chain rule through `H`, `ω(a, ȧ)` and `ε(a, ȧ, ä)`, the same
//!   outputs as `residual_derivatives`.
//!
//! The split is exact: the twist residual `ρ = W − W_ext + Jᵀ·(f_s − τ)` is a sum of the
//! platform's and payload's terms (each a multiple of one of their masses, or `W_ext`) and
//! one term per leg (multiples of that leg's masses, and `−J_iᵀ·τ_i`), so setting the
//! other parameters to zero keeps exactly one share, and the shares add up to `ρ`.

use pgk_codegen::{Function, Input};
use pgk_params::{Element, Field, LEGS};
use pgk_symbolic::{Graph, Id, Result, Symbol};

use super::derivatives::{TwistColumns, from_twist, tau_symbols, twist_columns, twist_residual};
use super::{Derived, ParamSymbols, fold_function};
use crate::lagrange::flatten;

/// The functions of this module's parametric build; a folded build has the first, the
/// second (with the robot's rods) and the last.
pub const NAMES: [&str; 4] = [
    "platform_twist_partials",
    "leg_twist_partials",
    "leg_twist_partials_massless_rods",
    "pose_partials",
];

/// The twist columns' order, eighteen of them: positions, turns, velocities, angular
/// velocities, accelerations, angular accelerations (three axes each).
pub const TWIST_COLUMNS: usize = 18;

/// How the kernels take the robot's parameters.
pub enum Build<'a> {
    /// Every parameter symbolic, read from `p`: the three functions, and the leg's kernel
    /// once more with every rod's mass zero (`leg_twist_partials_massless_rods`).
    Parametric,
    /// One robot's numbers folded in (`map`: each parameter symbol to its number), but
    /// leg 1's per-leg numbers ([`leg_elements`]) an input `leg` of the leg kernel, so
    /// that one kernel still serves the six legs; `rods`: whether some rod has mass (else
    /// the kernel is the massless one).
    Folded {
        /// Each parameter symbol and its number.
        map: &'a [(Symbol, Id)],
        /// Whether some rod of the robot has mass.
        rods: bool,
    },
}

/// The per-leg parameters of leg 1 in the order of the folded leg kernel's input `leg`
/// (`pgk_params::Element::all`'s order): the same elements with `leg: Some(i)` are leg
/// `i`'s numbers.
pub fn leg_elements() -> Vec<Element> {
    Element::all()
        .into_iter()
        .filter(|e| e.leg == Some(0))
        .collect()
}

/// The three functions of the module for `build`.
pub fn functions(g: &mut Graph, d: &Derived, build: &Build<'_>) -> Result<Vec<Function>> {
    let inp = &d.inputs;
    let ps = &inp.params;
    let zero = g.int(0);
    let tau = tau_symbols(g);
    let (x, xd, xdd) = (
        Input::array("x", &inp.x),
        Input::array("xd", &inp.xd),
        Input::array("xdd", &inp.xdd),
    );
    let wrench = Input::array("wrench", &inp.wrench);
    let p = ps.input();
    let rot: Vec<Symbol> = d.rotation.iter().flatten().copied().collect();
    let (om, eps) = (d.twist.omega, d.twist.epsilon);
    let leg_masses = [Field::SliderMass, Field::RotorMass, Field::RodMass];

    // The platform's share: every leg's masses and forces zero.
    let mut platform = Vec::new();
    for (i, &t) in tau.iter().enumerate() {
        for f in leg_masses {
            platform.push((ps.leg(f, i), zero));
        }
        platform.push((t, zero));
    }
    let Share { lets, of: rho, tc } = share(g, d, &tau, &platform)?;
    let motion: Vec<Id> = rot
        .iter()
        .chain(&om)
        .chain(&eps)
        .map(|&s| g.sym(s))
        .collect();
    let d_platform: Vec<Id> = tc.all().flat_map(|c| c[..6].to_vec()).collect();
    let mut out = vec![
        Function::new(
            "platform_twist_partials",
            "The platform's share of the residual's derivatives (docs/model.md section 14): \
             R, ω and ε, and W − W_ext with every leg's masses zero, with its partials in \
             the eighteen twist coordinates (P, a turn about OXYZ's axes with ω and ε \
             held, v, ω, a_P, ε).",
        )
        .input(p.clone())
        .input(x.clone())
        .input(xd.clone())
        .input(xdd.clone())
        .input(wrench)
        .lets(&lets)
        .output(
            "motion",
            motion,
            "R (9, row-major), ω (3, rad/s) and ε (3, rad/s²), OXYZ",
        )
        .output(
            "rho",
            rho[..6].to_vec(),
            "W − W_ext: force (N), moment about P (N·m)",
        )
        .output(
            "d",
            d_platform,
            "its partials, column by column (18 columns of 6: the twist coordinates in order)",
        ),
    ];

    // Leg 1's share: the platform's, the payload's and the other legs' masses zero, no
    // external wrench, the other legs' forces zero.
    let variants: &[bool] = match build {
        Build::Parametric => &[true, false],
        Build::Folded { rods, .. } => std::slice::from_ref(rods),
    };
    for &rods in variants {
        let mut leg = vec![
            (ps.scalar(Field::PlatformMass), zero),
            (ps.scalar(Field::PayloadMass), zero),
        ];
        leg.extend(ps.vec3(Field::Inertia).map(|s| (s, zero)));
        leg.extend(inp.wrench.map(|s| (s, zero)));
        for (i, &t) in tau.iter().enumerate() {
            for f in leg_masses {
                if i > 0 || (f == Field::RodMass && !rods) {
                    leg.push((ps.leg(f, i), zero));
                }
            }
            if i > 0 {
                leg.push((t, zero));
            }
        }
        let Share { lets, of: rho, tc } = share(g, d, &tau, &leg)?;
        // R, ω and ε are the kernel's inputs, not computed again for each leg.
        let given: Vec<Symbol> = rot.iter().chain(&om).chain(&eps).copied().collect();
        let lets: Vec<(Symbol, Id)> = lets
            .into_iter()
            .filter(|(s, _)| !given.contains(s))
            .collect();
        let cols: Vec<Id> = tc.all().flat_map(|c| c[..6].to_vec()).collect();
        let rates: Vec<Id> = tc.all().map(|c| c[6]).collect();
        let name = if rods || matches!(build, Build::Folded { .. }) {
            "leg_twist_partials"
        } else {
            "leg_twist_partials_massless_rods"
        };
        out.push(
            Function::new(
                name,
                "Leg 1's share of the residual's derivatives (docs/model.md section 14): its \
                 slider's, rotor's and rod's terms and −J_1ᵀ·τ_1 with every other mass and \
                 force zero, and q̇_1, with their partials in the eighteen twist \
                 coordinates; with the parameters of leg i in leg 1's place, leg i's share. \
                 R, ω and ε as platform_twist_partials gives them.",
            )
            .input(p.clone())
            .input(x.clone())
            .input(xd.clone())
            .input(xdd.clone())
            .input(Input::array("motion", &given))
            .input(Input::array("tau", &tau[..1]))
            .lets(&lets)
            .output(
                "rho",
                rho[..6].to_vec(),
                "the leg's share of ρ (N, N·m about P)",
            )
            .output(
                "d",
                cols,
                "the share's partials, column by column (18 columns of 6: the twist \
                 coordinates in order)",
            )
            .output("dqd", rates, "q̇_1's partials in the same 18 coordinates")
            .output(
                "reach",
                d.reach[..1].to_vec(),
                "b_1² − c_1 (m²): negative where the leg cannot reach the pose",
            ),
        );
    }

    // The chain rule from the summed shares.
    let rho_in: Vec<Symbol> = (0..6).map(|k| g.symbol(&format!("rho_{k}"))).collect();
    let rho_cols: Vec<Symbol> = (0..TWIST_COLUMNS * 6)
        .map(|n| g.symbol(&format!("tw_{}_{}", n / 6, n % 6)))
        .collect();
    let rate_cols: Vec<Symbol> = (0..TWIST_COLUMNS * LEGS)
        .map(|n| g.symbol(&format!("twq_{}_{}", n / LEGS, n % LEGS)))
        .collect();
    let rho_e: Vec<Id> = rho_in.iter().map(|&s| g.sym(s)).collect();
    let cols: Vec<Vec<Id>> = (0..TWIST_COLUMNS)
        .map(|c| {
            rho_cols[6 * c..6 * c + 6]
                .iter()
                .chain(&rate_cols[LEGS * c..LEGS * c + LEGS])
                .map(|&s| g.sym(s))
                .collect()
        })
        .collect();
    let dv = from_twist(g, d, tau, &rho_e, &TwistColumns::from_all(cols))?;
    let outs = [
        dv.residual.clone(),
        flatten(&dv.d_pose),
        flatten(&dv.d_vel),
        flatten(&dv.d_acc),
        flatten(&dv.d_qd_d_vel),
        flatten(&dv.d_qd_d_pose),
    ];
    let lets = pgk_codegen::lower::needed_lets(g, &d.lets, &outs);
    let [r, dr_dx, dr_dxd, m, l, dqd_dx] = outs;
    out.push(
        Function::new(
            "pose_partials",
            "The residual r = blockdiag(I, H)ᵀ·ρ and its partials in the pose coordinates \
             (docs/model.md section 14) from ρ and its twist partials (platform_twist_\
             partials' and the six legs' shares summed: tw, 18 columns of 6) and q̇'s \
             (twq, 18 columns of the six legs), by the chain rule \
             through H, ω(a, ȧ) and ε(a, ȧ, ä): residual_derivatives' outputs.",
        )
        .input(x)
        .input(xd)
        .input(xdd)
        .input(Input::array("rho", &rho_in))
        .input(Input::array("tw", &rho_cols))
        .input(Input::array("twq", &rate_cols))
        .lets(&lets)
        .output("r", r, "r (N, N·m per rad)")
        .output("dr_dx", dr_dx, "∂r/∂x, 6×6 row-major")
        .output("dr_dxd", dr_dxd, "∂r/∂ẋ, 6×6 row-major")
        .output("m", m, "∂r/∂ẍ = M, 6×6 row-major")
        .output("l", l, "L = ∂q̇/∂ẋ, 6×6 row-major")
        .output("dqd_dx", dqd_dx, "∂q̇/∂x, 6×6 row-major"),
    );
    if let Build::Folded { map, .. } = build {
        for f in &mut out {
            fold(g, f, map, ps)?;
        }
    }
    Ok(out)
}

/// `f` with `map`'s numbers substituted into its bindings and outputs, and its input `p`
/// gone; in the leg kernel, leg 1's per-leg parameters stay symbols, the input `leg`
/// ([`leg_elements`]) in `p`'s place.
fn fold(g: &mut Graph, f: &mut Function, map: &[(Symbol, Id)], ps: &ParamSymbols) -> Result<()> {
    let leg_kernel = f.name == "leg_twist_partials";
    let kept: Vec<Symbol> = if leg_kernel {
        leg_elements().into_iter().map(|e| ps.get(e)).collect()
    } else {
        Vec::new()
    };
    let map: Vec<(Symbol, Id)> = map
        .iter()
        .filter(|(s, _)| !kept.contains(s))
        .copied()
        .collect();
    let at = fold_function(g, f, &map)?;
    if let (Some(at), true) = (at, leg_kernel) {
        f.inputs.insert(at, Input::array("leg", &kept));
        let names: Vec<String> = leg_elements()
            .iter()
            .map(|e| match e.axis {
                Some(a) => format!("{}.{}", e.field.name(), ["x", "y", "z"][a]),
                None => e.field.name().to_owned(),
            })
            .collect();
        f.doc.push_str(&format!(
            " With the robot's other numbers folded in, `leg` holds leg i's: {} (m and kg, \
             the guide a unit vector, the branch ±1, the rotor's mass the reflected one).",
            names.join(", ")
        ));
    }
    Ok(())
}

/// One share of `(ρ, q̇)`: its bindings, its expressions and their twist columns.
struct Share {
    lets: Vec<(Symbol, Id)>,
    of: Vec<Id>,
    tc: TwistColumns,
}

/// The share of `(ρ, q̇)` that `subst` (parameters and forces to zero) leaves, applied to
/// the bindings and the expressions before the derivation.
fn share(
    g: &mut Graph,
    d: &Derived,
    tau: &[Symbol; LEGS],
    subst: &[(Symbol, Id)],
) -> Result<Share> {
    let mut of = twist_residual(g, d, tau);
    of.extend(&d.twist.qd);
    let lets = pgk_codegen::lower::needed_lets(g, &d.lets, std::slice::from_ref(&of));
    let exprs: Vec<Id> = lets.iter().map(|&(_, e)| e).collect();
    let new = g.substitute(&exprs, subst)?;
    let lets: Vec<(Symbol, Id)> = lets.iter().zip(new).map(|(&(s, _), e)| (s, e)).collect();
    let of = g.substitute(&of, subst)?;
    let tc = twist_columns(g, d, &lets, &of)?;
    Ok(Share { lets, of, tc })
}
