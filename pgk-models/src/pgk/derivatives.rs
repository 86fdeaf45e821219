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
//! What is differentiated is the twist-space residual `ρ = W − W_ext + Jᵀ·(f_s − τ)`, with
//! `r = blockdiag(I, H)ᵀ·ρ` ([`twist_residual`]), and `q̇`. Each direction is one
//! [`Derivation`] in one of the eighteen twist coordinates ([`Direction`]: the position of
//! P, a turn of the platform about an axis of OXYZ with `ω` and `ε` held, `v`, `ω`, `a_P`,
//! `ε`), carried through every binding of the model in order (a bound symbol's derivative
//! is its definition's) except those whose derivative the direction tells: the actuator
//! positions `q_i`, whose derivative is the twist Jacobian's entry (the implicit rule of
//! eq. 9), so that the square root of eq. 6 is never differentiated, and, for a turn
//! `δθ·e_k`, every body-fixed vector `b` (`R`'s columns, `R·p`, `R(c_i − p)`), which moves
//! by `e_k × b`, and `ω`, `ε` for their own directions. [`PoseColumns`] carries the twist
//! partials to `x`, `ẋ`, `ẍ` by the chain rule through `H`, `ω(a, ȧ)` and `ε(a, ȧ, ä)`,
//! whose explicit partials the engine takes. The same derivations give `∂q̇/∂x`, which the
//! drive's viscous friction needs.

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
    /// `∂q̇/∂ẋ = L` by the same chain rule, row `i` leg `i` (m/m, m/rad).
    pub d_qd_d_vel: Vec<Vec<Id>>,
}

/// Which twist coordinate a direction differentiates by (`k` an axis of OXYZ).
#[derive(Clone, Copy)]
enum Direction {
    /// `P_k`: the pose's position.
    Position(usize),
    /// `θ_k`: the platform turned about OXYZ's axis `k` (`R → [e_k]×·R`), `ω` and `ε` held.
    Rotation(usize),
    /// `v_k = Ẋ_k`.
    Velocity(usize),
    /// `ω_k`, `ε` held.
    AngularVelocity(usize),
    /// `a_P,k = Ẍ_k`.
    Acceleration(usize),
    /// `ε_k`.
    AngularAcceleration(usize),
}

/// The derivatives of some expressions in the eighteen twist coordinates, `[k][n]`:
/// direction `k` (an axis), expression `n`.
pub(super) struct TwistColumns {
    pub(super) position: Vec<Vec<Id>>,
    pub(super) rotation: Vec<Vec<Id>>,
    pub(super) velocity: Vec<Vec<Id>>,
    pub(super) angular_velocity: Vec<Vec<Id>>,
    pub(super) acceleration: Vec<Vec<Id>>,
    pub(super) angular_acceleration: Vec<Vec<Id>>,
}

impl TwistColumns {
    /// The eighteen columns in order: positions, turns, velocities, angular velocities,
    /// accelerations, angular accelerations (three axes each).
    pub(super) fn all(&self) -> impl Iterator<Item = &Vec<Id>> {
        self.position
            .iter()
            .chain(&self.rotation)
            .chain(&self.velocity)
            .chain(&self.angular_velocity)
            .chain(&self.acceleration)
            .chain(&self.angular_acceleration)
    }

    /// The columns of [`TwistColumns::all`]'s order from eighteen columns.
    pub(super) fn from_all(mut cols: Vec<Vec<Id>>) -> TwistColumns {
        let mut next = || cols.drain(..3).collect::<Vec<_>>();
        TwistColumns {
            position: next(),
            rotation: next(),
            velocity: next(),
            angular_velocity: next(),
            acceleration: next(),
            angular_acceleration: next(),
        }
    }
}

/// The symbols `tau_1 … tau_6` of the actuator forces (N) the residual takes.
pub fn tau_symbols(g: &mut Graph) -> [Symbol; LEGS] {
    core::array::from_fn(|i| g.symbol(&format!("tau_{}", i + 1)))
}

/// Derives the residual and its partials from `d`'s twist-form `Q` (new symbols `tau_i`
/// are created in `g`).
pub fn derive(g: &mut Graph, d: &Derived) -> Result<Derivatives> {
    let tau = tau_symbols(g);
    let rho = twist_residual(g, d, &tau);
    // What is differentiated: ρ (6) and q̇ (6).
    let mut of = rho.clone();
    of.extend(&d.twist.qd);
    let lets = pgk_codegen::lower::needed_lets(g, &d.lets, std::slice::from_ref(&of));
    let tc = twist_columns(g, d, &lets, &of)?;
    from_twist(g, d, tau, &rho, &tc)
}

/// The derivatives of `of` in the eighteen twist coordinates, each direction carried
/// through the bindings `lets` in order ([`direction`]).
pub(super) fn twist_columns(
    g: &mut Graph,
    d: &Derived,
    lets: &[(Symbol, Id)],
    of: &[Id],
) -> Result<TwistColumns> {
    let cols = |g: &mut Graph, dir: fn(usize) -> Direction| {
        (0..3)
            .map(|k| {
                let mut der = direction(g, d, lets, dir(k))?;
                of.iter().map(|&e| der.apply(g, e)).collect()
            })
            .collect::<Result<Vec<Vec<Id>>>>()
    };
    Ok(TwistColumns {
        position: cols(g, Direction::Position)?,
        rotation: cols(g, Direction::Rotation)?,
        velocity: cols(g, Direction::Velocity)?,
        angular_velocity: cols(g, Direction::AngularVelocity)?,
        acceleration: cols(g, Direction::Acceleration)?,
        angular_acceleration: cols(g, Direction::AngularAcceleration)?,
    })
}

/// The residual `r = blockdiag(I, H)ᵀ·ρ` and its partials in `x`, `ẋ`, `ẍ` from the
/// twist-space residual `ρ` and the twist columns `tc` of `(ρ, q̇)` (12 expressions each),
/// by the chain rule ([`PoseColumns`]).
pub(super) fn from_twist(
    g: &mut Graph,
    d: &Derived,
    tau: [Symbol; LEGS],
    rho: &[Id],
    tc: &TwistColumns,
) -> Result<Derivatives> {
    let pose = PoseColumns::of(g, d, tc)?;
    let residual = to_pose(g, d, rho);
    let h = &d.orientation.h;
    let angles = [d.inputs.x[3], d.inputs.x[4], d.inputs.x[5]];
    // r = blockdiag(I, H)ᵀ·ρ: each column of ρ's partials through Hᵀ, and the angles'
    // columns also ∂Hᵀ/∂a_j·ρ.
    let mut dr_dx = Vec::with_capacity(6);
    for (j, col) in pose.pose.iter().enumerate() {
        let mut c = to_pose(g, d, &col[..6]);
        if j >= 3 {
            for m in 0..3 {
                let mut terms = vec![c[3 + m]];
                for k in 0..3 {
                    let dh = g.diff(h[k][m], angles[j - 3])?;
                    terms.push(g.mul(dh, rho[3 + k]));
                }
                c[3 + m] = g.sum(&terms);
            }
        }
        dr_dx.push(c);
    }
    let mut through_h = |cols: &[Vec<Id>]| -> Vec<Vec<Id>> {
        cols.iter().map(|c| to_pose(g, d, &c[..6])).collect()
    };
    let dr_dxd = through_h(&pose.vel);
    let dr_dxdd = through_h(&pose.acc);
    let dqd: Vec<Vec<Id>> = pose.pose.iter().map(|c| c[6..].to_vec()).collect();
    let rates: Vec<Vec<Id>> = pose.vel.iter().map(|c| c[6..].to_vec()).collect();
    let rows = |cols: &[Vec<Id>]| -> Vec<Vec<Id>> {
        (0..6)
            .map(|k| (0..6).map(|j| cols[j][k]).collect())
            .collect()
    };
    Ok(Derivatives {
        tau,
        residual,
        d_pose: rows(&dr_dx),
        d_vel: rows(&dr_dxd),
        d_acc: rows(&dr_dxdd),
        d_qd_d_pose: rows(&dqd),
        d_qd_d_vel: rows(&rates),
    })
}

/// The partials in the pose coordinates `x`, `ẋ`, `ẍ` (column `j` for input `j`, each
/// column the same expressions as [`TwistColumns`]'), from the twist columns by the chain
/// rule through `ω(a, ȧ)` and `ε(a, ȧ, ä)`: turning the angle `a_j` turns the platform by
/// `H_j` (`∂R/∂a_j = [H_j]×·R`, which is what `ω = H·ȧ` means) and changes `ω` and `ε` by
/// their explicit partials, so
///
/// - `∂/∂a_j = Σ_k H_kj ∂/∂θ_k + ∂ω_k/∂a_j ∂/∂ω_k + ∂ε_k/∂a_j ∂/∂ε_k`,
/// - `∂/∂ȧ_j = Σ_k ∂ω_k/∂ȧ_j ∂/∂ω_k + ∂ε_k/∂ȧ_j ∂/∂ε_k`,
/// - `∂/∂ä_j = Σ_k ∂ε_k/∂ä_j ∂/∂ε_k`,
///
/// and the position, velocity and acceleration of P are twist coordinates themselves.
struct PoseColumns {
    pose: Vec<Vec<Id>>,
    vel: Vec<Vec<Id>>,
    acc: Vec<Vec<Id>>,
}

/// Three twist columns (one per axis) and the coefficients `[k][j]` of axis `k` in pose
/// column `j`.
type Part<'a> = (&'a Vec<Vec<Id>>, &'a [[Id; 3]; 3]);

impl PoseColumns {
    fn of(g: &mut Graph, d: &Derived, tc: &TwistColumns) -> Result<PoseColumns> {
        let or = &d.orientation;
        let inp = &d.inputs;
        let n = tc.position[0].len();
        // The explicit partials of ω and ε in the angles, their rates and accelerations,
        // `[k][j]` = ∂(·)_k/∂(·)_j.
        let partials = |g: &mut Graph, v: &[Id; 3], s: &[Symbol; 6]| -> Result<[[Id; 3]; 3]> {
            let mut m = [[v[0]; 3]; 3];
            for (k, row) in m.iter_mut().enumerate() {
                for (j, e) in row.iter_mut().enumerate() {
                    *e = g.diff(v[k], s[3 + j])?;
                }
            }
            Ok(m)
        };
        let w_a = partials(g, &or.omega, &inp.x)?;
        let w_ad = partials(g, &or.omega, &inp.xd)?;
        let e_a = partials(g, &or.epsilon, &inp.x)?;
        let e_ad = partials(g, &or.epsilon, &inp.xd)?;
        let e_add = partials(g, &or.epsilon, &inp.xdd)?;
        let h = or.h;
        // Σ over (columns, coefficients) pairs of Σ_k cols[k][·]·coef[k][j].
        let combine = |g: &mut Graph, parts: &[Part<'_>], j: usize| {
            (0..n)
                .map(|e| {
                    let mut terms = Vec::with_capacity(9);
                    for (cols, coef) in parts {
                        for k in 0..3 {
                            terms.push(g.mul(cols[k][e], coef[k][j]));
                        }
                    }
                    g.sum(&terms)
                })
                .collect::<Vec<Id>>()
        };
        let mut pose = tc.position.clone();
        let mut vel = tc.velocity.clone();
        let mut acc = tc.acceleration.clone();
        let (rot, om, ep) = (&tc.rotation, &tc.angular_velocity, &tc.angular_acceleration);
        for j in 0..3 {
            pose.push(combine(g, &[(rot, &h), (om, &w_a), (ep, &e_a)], j));
            vel.push(combine(g, &[(om, &w_ad), (ep, &e_ad)], j));
            acc.push(combine(g, &[(ep, &e_add)], j));
        }
        Ok(PoseColumns { pose, vel, acc })
    }
}

/// The derivation `∂/∂(twist coordinate)` over every binding in `lets` (in order), the
/// bindings whose derivative the direction tells skipped.
fn direction(
    g: &mut Graph,
    d: &Derived,
    lets: &[(Symbol, Id)],
    dir: Direction,
) -> Result<Derivation> {
    let inputs = &d.inputs;
    let tw = &d.twist;
    let mut der = Derivation::new();
    let one = g.int(1);
    // Eq. 9: ∂q_i/∂(·) = the Jacobian's entry, not the derivative of the square root.
    let mut told: Vec<Symbol> = d.q_sym.clone();
    match dir {
        Direction::Position(k) => {
            der.seed(inputs.x[k], one);
            for (&q, row) in d.q_sym.iter().zip(&tw.jacobian) {
                der.seed(q, row[k]);
            }
        }
        Direction::Rotation(k) => {
            // A small turn δθ about axis k moves every body-fixed vector b by δθ·e_k × b,
            // and so R's columns; q_i by J_i,3+k δθ (eq. 9 in twist form).
            let zero = g.int(0);
            let mut axis = [zero; 3];
            axis[k] = one;
            let mut turn = |g: &mut Graph, b: [Symbol; 3], told: &mut Vec<Symbol>| {
                let be = b.map(|s| g.sym(s));
                let db = g.cross(axis, be);
                for m in 0..3 {
                    der.seed(b[m], db[m]);
                    told.push(b[m]);
                }
            };
            for c in 0..3 {
                let column = core::array::from_fn(|m| d.rotation[m][c]);
                turn(g, column, &mut told);
            }
            turn(g, d.tool, &mut told);
            for &s in &d.joints {
                turn(g, s, &mut told);
            }
            for (&q, row) in d.q_sym.iter().zip(&tw.jacobian) {
                der.seed(q, row[3 + k]);
            }
        }
        Direction::Velocity(k) => {
            der.seed(inputs.xd[k], one);
        }
        Direction::AngularVelocity(k) => {
            der.seed(tw.omega[k], one);
            told.extend(tw.omega);
        }
        Direction::Acceleration(k) => {
            der.seed(inputs.xdd[k], one);
        }
        Direction::AngularAcceleration(k) => {
            der.seed(tw.epsilon[k], one);
            told.extend(tw.epsilon);
        }
    }
    for &(s, e) in lets {
        if told.contains(&s) {
            continue;
        }
        let de = der.apply(g, e)?;
        der.seed(s, de);
    }
    Ok(der)
}

/// `blockdiag(I, H)ᵀ·v` of a twist-space 6-vector `v` (forces and moments about P) in pose
/// coordinates (docs/model.md section 4).
fn to_pose(g: &mut Graph, d: &Derived, v: &[Id]) -> Vec<Id> {
    let ht = g.transpose(&d.orientation.h);
    let mut r = v[..3].to_vec();
    for row in &ht {
        let terms: Vec<Id> = (0..3).map(|k| g.mul(row[k], v[3 + k])).collect();
        r.push(g.sum(&terms));
    }
    r
}

/// The residual in twist space, `ρ = W − W_ext + Jᵀ·(f_s − τ)`, with
/// `r = blockdiag(I, H)ᵀ·ρ`: the same residual as `Q − Lᵀ·τ`, since
/// `Q = blockdiag(I, H)ᵀ·(W − W_ext + Jᵀ·f_s)` and `L = J·blockdiag(I, H)` ([`super::twist`]),
/// but with `τ` joining the sliders' forces before the one product with `Jᵀ`, so that no
/// direction differentiates `L` beside `J`.
pub(super) fn twist_residual(g: &mut Graph, d: &Derived, tau: &[Symbol; LEGS]) -> Vec<Id> {
    let tw = &d.twist;
    let net: Vec<Id> = (0..LEGS)
        .map(|i| {
            let t = g.sym(tau[i]);
            g.sub(tw.slider_forces[i], t)
        })
        .collect();
    (0..6)
        .map(|k| {
            let mut terms: Vec<Id> = (0..LEGS)
                .map(|i| g.mul(tw.jacobian[i][k], net[i]))
                .collect();
            terms.push(tw.platform_wrench[k]);
            g.sum(&terms)
        })
        .collect()
}
