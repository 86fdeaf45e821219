//! The derivatives of the dynamics for optimal control and identification
//! (docs/model.md section 14), by the engine's forward-mode derivation of the generated
//! twist-form `Q`.
//!
//! What is derived is the implicit residual of the equations of motion in pose
//! coordinates,
//!
//! `r(x, ẋ, ẍ, τ, w) = Q(x, ẋ, ẍ, w) − Lᵀ(x)·τ = M·ẍ + C·ẋ + G − Q_ext − Lᵀ·τ`,
//!
//! with `τ` an input (the symbols `tau_i`), and its partial derivatives in `x`, `ẋ` and
//! `ẍ`: `∂r/∂ẍ = M`, and `∂r/∂τ = −Lᵀ` needs nothing new. Every other derivative the
//! checked API gives follows from these by one factorisation at run time, with no linear
//! solve in the generated code: `τ` of inverse dynamics solves `r = 0`, so
//! `∂τ/∂(x, ẋ, ẍ) = L⁻ᵀ·∂r/∂(x, ẋ, ẍ)` at that `τ`; forward dynamics' `ẍ` solves it too, so
//! `∂ẍ/∂(x, ẋ) = −M⁻¹·∂r/∂(x, ẋ)` and `∂ẍ/∂τ = M⁻¹·Lᵀ` at that `ẍ`.
//!
//! Each direction is one [`Derivation`] seeded with `1` for its input and carried through
//! every binding of the model in order (a bound symbol's derivative is its definition's),
//! except the actuator positions `q_i`, whose derivative in `x_j` is told: `l_ij`, the
//! implicit rule of eq. 9 (`∂q_i/∂x_j = L_ij`), so that the square root of eq. 6 is never
//! differentiated. The same derivations give `∂q̇/∂x` (the bound leg rates' derivatives,
//! computed on the way), which the drive's viscous friction needs.

use pgk_params::LEGS;
use pgk_symbolic::{Derivation, Graph, Id, Result, Symbol};

use super::Derived;

/// The residual and its partial derivatives, as expressions; matrices as rows
/// (`[k][j]` = `∂r_k/∂(input)_j`).
#[derive(Clone, Debug)]
pub struct Derivatives {
    /// The symbols `tau_1 … tau_6` of the actuator forces `τ` (N) the residual takes.
    pub tau: [Symbol; LEGS],
    /// `r = Q − Lᵀ·τ` (N, N·m per rad).
    pub residual: Vec<Id>,
    /// `∂r/∂x` (N/m, N per rad, N·m per rad per m, N·m per rad²).
    pub d_pose: Vec<Vec<Id>>,
    /// `∂r/∂ẋ` (N·s/m, …).
    pub d_vel: Vec<Vec<Id>>,
    /// `∂r/∂ẍ = M` (kg, kg·m, kg·m²).
    pub d_acc: Vec<Vec<Id>>,
    /// `∂q̇/∂x`, row `i` leg `i` (1/s, m/(rad·s)).
    pub d_qd_d_pose: Vec<Vec<Id>>,
}

/// Which input a direction differentiates by.
#[derive(Clone, Copy)]
enum Direction {
    Pose(usize),
    Vel(usize),
    Acc(usize),
}

/// Derives the residual and its partials from `d`'s twist-form `Q` (new symbols `tau_i`
/// are created in `g`).
pub fn derive(g: &mut Graph, d: &Derived) -> Result<Derivatives> {
    let tau: [Symbol; LEGS] = core::array::from_fn(|i| g.symbol(&format!("tau_{}", i + 1)));
    let residual = residual_in_twist_form(g, d, &tau);
    let mut roots = residual.clone();
    roots.extend(&d.twist.qd);
    let lets = pgk_codegen::lower::needed_lets(g, &d.lets, &[roots]);
    let columns = |g: &mut Graph, dir: fn(usize) -> Direction, of: &[Id]| {
        (0..6)
            .map(|j| {
                let mut der = direction(g, d, &lets, dir(j))?;
                of.iter().map(|&e| der.apply(g, e)).collect()
            })
            .collect::<Result<Vec<Vec<Id>>>>()
    };
    let qd = d.twist.qd.clone();
    let mut both = residual.clone();
    both.extend(&qd);
    let pose_cols = columns(g, Direction::Pose, &both)?;
    let vel_cols = columns(g, Direction::Vel, &residual)?;
    let acc_cols = columns(g, Direction::Acc, &residual)?;
    let rows = |cols: &[Vec<Id>], from: usize| -> Vec<Vec<Id>> {
        (0..6)
            .map(|k| (0..6).map(|j| cols[j][from + k]).collect())
            .collect()
    };
    Ok(Derivatives {
        tau,
        residual,
        d_pose: rows(&pose_cols, 0),
        d_vel: rows(&vel_cols, 0),
        d_acc: rows(&acc_cols, 0),
        d_qd_d_pose: rows(&pose_cols, 6),
    })
}

/// `r = Q − Lᵀ·τ` as `blockdiag(I, H)ᵀ·(W − W_ext + Jᵀ·(f_s − τ))`: the same residual,
/// since `Q = blockdiag(I, H)ᵀ·(W − W_ext + Jᵀ·f_s)` and `L = J·blockdiag(I, H)`
/// ([`super::twist`]), but with `τ` joining the sliders' forces before the one product with
/// `Jᵀ`, so that no direction differentiates `L` a second time beside `J`.
fn residual_in_twist_form(g: &mut Graph, d: &Derived, tau: &[Symbol; LEGS]) -> Vec<Id> {
    let tw = &d.twist;
    let net: Vec<Id> = (0..LEGS)
        .map(|i| {
            let t = g.sym(tau[i]);
            g.sub(tw.slider_forces[i], t)
        })
        .collect();
    let rho: Vec<Id> = (0..6)
        .map(|k| {
            let mut terms: Vec<Id> = (0..LEGS)
                .map(|i| g.mul(tw.jacobian[i][k], net[i]))
                .collect();
            terms.push(tw.platform_wrench[k]);
            g.sum(&terms)
        })
        .collect();
    let h = &d.orientation.h;
    let mut r = rho[..3].to_vec();
    for j in 0..3 {
        let terms: Vec<Id> = (0..3).map(|k| g.mul(h[k][j], rho[3 + k])).collect();
        r.push(g.sum(&terms));
    }
    r
}

/// The derivation `∂/∂(input)_j` over every binding in `lets` (in order).
fn direction(
    g: &mut Graph,
    d: &Derived,
    lets: &[(Symbol, Id)],
    dir: Direction,
) -> Result<Derivation> {
    let inputs = &d.inputs;
    let mut der = Derivation::new();
    let one = g.int(1);
    match dir {
        Direction::Pose(j) => {
            der.seed(inputs.x[j], one);
            // Eq. 9: ∂q_i/∂x_j = l_ij, not the derivative of the square root.
            for (&q, row) in d.q_sym.iter().zip(&d.l) {
                der.seed(q, row[j]);
            }
        }
        Direction::Vel(j) => {
            der.seed(inputs.xd[j], one);
        }
        Direction::Acc(j) => {
            der.seed(inputs.xdd[j], one);
        }
    }
    for &(s, e) in lets {
        if d.q_sym.contains(&s) {
            continue;
        }
        let de = der.apply(g, e)?;
        der.seed(s, de);
    }
    Ok(der)
}
