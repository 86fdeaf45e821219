//! The derivatives of the dynamics for model-predictive control, optimal control and
//! identification (docs/model.md section 14): the implicit residual with its partials, the
//! outputs of the generated `residual_derivatives` computed in its pieces (the platform's
//! share, one leg kernel run for each leg, the chain rule), and from it, by one
//! factorisation here, the derivatives of inverse and forward dynamics.
//!
//! Coordinates are those of the rest of the API: the pose `x` of the robot's convention
//! (m, rad), its rates `ẋ` and accelerations `ẍ` (angle rates, not angular velocity), the
//! wrench `(F, N)` at P in OXYZ and the actuator forces `τ` along the guides (N). A matrix
//! `d_a_d_b` has row `k` for output `a_k` and column `j` for input `b_j`.

use nalgebra::{Cholesky, Matrix6, U6, Vector6};

use crate::forward::DynamicsTerms;
use crate::robot::{actuator_from, arr, by_rods, checked_lu, generated, mat6};
use crate::{Error, Robot, State};
use pgk_params::LEGS;

/// The implicit residual `r = M·ẍ + C·ẋ + G − Q_ext − Lᵀ·τ` of the equations of motion
/// in pose coordinates (N, N·m per rad) and its partial derivatives
/// ([`Robot::residual_derivatives`]): what a collocation method or an implicit integrator
/// needs, without a linear solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ResidualDerivatives {
    /// `r` (N, N·m per rad); zero where `τ` are the actuator forces of the state.
    pub residual: Vector6<f64>,
    /// `∂r/∂x`.
    pub d_pose: Matrix6<f64>,
    /// `∂r/∂ẋ`.
    pub d_vel: Matrix6<f64>,
    /// `∂r/∂ẍ = M`, the mass matrix (kg, kg·m, kg·m²).
    pub d_acc: Matrix6<f64>,
    /// `∂r/∂τ = −Lᵀ` (m/m, m/rad).
    pub d_force: Matrix6<f64>,
}

/// The actuator forces of a state and their derivatives
/// ([`Robot::inverse_dynamics_derivatives`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InverseDynamicsDerivatives {
    /// `τ` (N).
    pub tau: Vector6<f64>,
    /// `∂τ/∂x` (N/m, N/rad).
    pub d_pose: Matrix6<f64>,
    /// `∂τ/∂ẋ` (N·s/m, N·s/rad).
    pub d_vel: Matrix6<f64>,
    /// `∂τ/∂ẍ` (N·s²/m, N·s²/rad).
    pub d_acc: Matrix6<f64>,
}

/// The accelerations of forward dynamics and their derivatives
/// ([`Robot::forward_dynamics_derivatives`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForwardDynamicsDerivatives {
    /// `ẍ` (m/s², rad/s²), as [`Robot::forward_dynamics`] gives it.
    pub xdd: Vector6<f64>,
    /// `∂ẍ/∂x` (1/s², …).
    pub d_pose: Matrix6<f64>,
    /// `∂ẍ/∂ẋ` (1/s).
    pub d_vel: Matrix6<f64>,
    /// `∂ẍ/∂τ` (m/(N·s²), rad/(N·s²)).
    pub d_force: Matrix6<f64>,
}

/// The outputs of the generated `residual_derivatives`, `(r, ∂r/∂x, ∂r/∂ẋ, M, L, ∂q̇/∂x)`,
/// each 6×6 row-major.
pub(crate) struct Raw {
    pub(crate) r: [f64; 6],
    pub(crate) dr_dx: [f64; 36],
    pub(crate) dr_dxd: [f64; 36],
    pub(crate) m: [f64; 36],
    pub(crate) l: [f64; 36],
    pub(crate) dqd_dx: [f64; 36],
}

/// Where a derivative call evaluates the residual: its inputs, checked, and the actuator
/// forces `τ` (N) of the residual.
pub(crate) struct At {
    pub(crate) x: [f64; 6],
    pub(crate) xd: [f64; 6],
    pub(crate) xdd: [f64; 6],
    pub(crate) w: [f64; 6],
    pub(crate) tau: [f64; 6],
}

/// What the forward derivatives need besides the residual's outputs.
pub(crate) struct ForwardAt {
    /// The residual's point: `ẍ` of forward dynamics, `τ` net of friction.
    pub(crate) at: At,
    /// `L`.
    l: Matrix6<f64>,
    /// The Cholesky factorisation of `M`.
    chol: Cholesky<f64, U6>,
}

/// `M⁻¹·B` in place for the 18 columns of `b` side by side, from the lower triangle of
/// `l`, the Cholesky factor of `M = L·Lᵀ` (nalgebra's `Cholesky::l_dirty`): forward
/// substitution `L·Y = B`, then back substitution `Lᵀ·X = Y`, each row by the reciprocal
/// of its pivot, the columns in one pass (as fast again as nalgebra's solve of a 6×18
/// right-hand side, measured).
fn cholesky_solve_columns(l: &Matrix6<f64>, b: &mut [[f64; 18]; 6]) {
    for i in 0..6 {
        let mut row = b[i];
        for k in 0..i {
            let f = l[(i, k)];
            for (r, y) in row.iter_mut().zip(&b[k]) {
                *r -= f * y;
            }
        }
        let inv = 1.0 / l[(i, i)];
        for (y, r) in b[i].iter_mut().zip(row) {
            *y = r * inv;
        }
    }
    for i in (0..6).rev() {
        let mut row = b[i];
        for k in i + 1..6 {
            let f = l[(k, i)];
            for (r, x) in row.iter_mut().zip(&b[k]) {
                *r -= f * x;
            }
        }
        let inv = 1.0 / l[(i, i)];
        for (x, r) in b[i].iter_mut().zip(row) {
            *x = r * inv;
        }
    }
}

impl Raw {
    /// Every output zero, to be written over.
    pub(crate) const ZERO: Raw = Raw {
        r: [0.0; 6],
        dr_dx: [0.0; 36],
        dr_dxd: [0.0; 36],
        m: [0.0; 36],
        l: [0.0; 36],
        dqd_dx: [0.0; 36],
    };

    /// Every output finite, or [`Error::NonFiniteResult`].
    pub(crate) fn check(&self) -> Result<(), Error> {
        let all = [
            &self.r[..],
            &self.dr_dx,
            &self.dr_dxd,
            &self.m,
            &self.l,
            &self.dqd_dx,
        ];
        if all.iter().all(|a| a.iter().all(|v| v.is_finite())) {
            Ok(())
        } else {
            Err(Error::NonFiniteResult)
        }
    }
}

impl Robot {
    /// The outputs of the generated `residual_derivatives` at one state, its reachability
    /// checked, computed in the pieces of pgk-models' `leg_kernels` (docs/model.md section
    /// 14): the platform's share of the twist residual `ρ` with its eighteen twist
    /// partials, each leg's share by the one leg kernel run with that leg's numbers in leg
    /// 1's place ([`crate::Params::set_first_leg`]), their sums, and the chain rule to the pose
    /// coordinates. The same quantities as the single generated function, in code small
    /// enough to stay in the instruction cache (BENCHMARKS.md, "Derivatives of the
    /// dynamics"); they agree to rounding (`tests/derivatives.rs`).
    pub(crate) fn residual_raw(
        &self,
        x: &[f64; 6],
        xd: &[f64; 6],
        xdd: &[f64; 6],
        w: &[f64; 6],
        tau: &[f64; 6],
        o: &mut Raw,
    ) -> Result<(), Error> {
        let p = self.params();
        // The summed twist columns, 18 of ρ's six (the platform's share first), and q̇'s,
        // 18 of the six legs.
        let (mut motion, mut rho, mut tw, mut twq) =
            ([0.0; 15], [0.0; 6], [0.0; 6 * 18], [0.0; 6 * 18]);
        generated!(
            self,
            platform_twist_partials(p, x, xd, xdd, w, &mut motion, &mut rho, &mut tw)
        );
        let mut leg = *p;
        let mut reach = [0.0; 6];
        // Written over by each leg's call.
        let (mut share, mut d, mut dqd, mut r) = ([0.0; 6], [0.0; 6 * 18], [0.0; 18], [0.0; 1]);
        for i in 0..LEGS {
            leg.set_first_leg(p, i);
            by_rods!(
                generated,
                self,
                leg_twist_partials
                    | leg_twist_partials_massless_rods(
                        &leg,
                        x,
                        xd,
                        xdd,
                        &motion,
                        &[tau[i]],
                        &mut share,
                        &mut d,
                        &mut dqd,
                        &mut r
                    )
            );
            reach[i] = r[0];
            add_leg(i, [&mut rho, &mut tw, &mut twq], [&share, &d, &dqd]);
        }
        self.check_reach(&reach)?;
        generated!(
            self,
            pose_partials(
                x,
                xd,
                xdd,
                &rho,
                &tw,
                &twq,
                &mut o.r,
                &mut o.dr_dx,
                &mut o.dr_dxd,
                &mut o.m,
                &mut o.l,
                &mut o.dqd_dx
            )
        );
        o.check()
    }

    /// The implicit residual `r = M·ẍ + C·ẋ + G − Q_ext − Lᵀ·τ` (docs/model.md section 14)
    /// at actuator forces `τ` (N) and its partial derivatives `∂r/∂x`, `∂r/∂ẋ`,
    /// `∂r/∂ẍ = M` and `∂r/∂τ = −Lᵀ`, from the generated pieces of docs/model.md section
    /// 14 (the platform's share, one leg kernel run for each leg, the chain rule). The
    /// rigid-body residual: `τ` is what the actuators apply to the sliders, net of the
    /// drive's friction.
    /// Checks what [`Robot::generalized_forces`] checks: finite inputs, reachability,
    /// finite results.
    pub fn residual_derivatives(
        &self,
        x: &Vector6<f64>,
        xd: &Vector6<f64>,
        xdd: &Vector6<f64>,
        wrench: &Vector6<f64>,
        tau: &Vector6<f64>,
    ) -> Result<ResidualDerivatives, Error> {
        let a = residual_point(x, xd, xdd, wrench, tau)?;
        let mut o = Raw::ZERO;
        self.residual_raw(&a.x, &a.xd, &a.xdd, &a.w, &a.tau, &mut o)?;
        Ok(residual_from(&o))
    }

    /// The rigid-body actuator forces `τ` of [`Robot::actuator_forces`] without the
    /// drive's friction (docs/model.md section 4) and their derivatives in `x`, `ẋ`, `ẍ`:
    /// `τ` solves `r = 0`, so `∂τ/∂(x, ẋ, ẍ) = L⁻ᵀ·∂r/∂(x, ẋ, ẍ)` at that `τ`, through
    /// one LU factorisation of `Lᵀ`.
    ///
    /// Checks what [`Robot::actuator_forces`] checks, and refuses an `Lᵀ` as it refuses
    /// `Jᵀ` ([`Error::Singular`]; `L = J·blockdiag(I, H)`, so this also refuses angles so
    /// close to the convention's singularity that `H` takes Lᵀ's condition past
    /// [`crate::MAX_CONDITION`], where `actuator_forces` still answers).
    pub fn inverse_dynamics_derivatives_rigid(
        &self,
        x: &Vector6<f64>,
        xd: &Vector6<f64>,
        xdd: &Vector6<f64>,
        wrench: &Vector6<f64>,
    ) -> Result<InverseDynamicsDerivatives, Error> {
        let mut o = Raw::ZERO;
        Ok(self.inverse_parts(x, xd, xdd, wrench, &mut o)?.1)
    }

    /// The rigid derivatives with the point they were taken at, and into `o` the
    /// residual's outputs they came from.
    fn inverse_parts(
        &self,
        x: &Vector6<f64>,
        xd: &Vector6<f64>,
        xdd: &Vector6<f64>,
        wrench: &Vector6<f64>,
        o: &mut Raw,
    ) -> Result<(At, InverseDynamicsDerivatives), Error> {
        let at = self.inverse_at(x, xd, xdd, wrench)?;
        self.residual_raw(&at.x, &at.xd, &at.xdd, &at.w, &at.tau, o)?;
        let d = inverse_from(&at, o)?;
        Ok((at, d))
    }

    /// The inverse derivatives' first step: the rigid actuator forces, checked as
    /// [`Robot::actuator_forces`] checks them, and the inputs.
    pub(crate) fn inverse_at(
        &self,
        x: &Vector6<f64>,
        xd: &Vector6<f64>,
        xdd: &Vector6<f64>,
        wrench: &Vector6<f64>,
    ) -> Result<At, Error> {
        let tau = actuator_from(&self.twist_forces(x, xd, xdd, wrench)?)?;
        Ok(At {
            x: arr("x", x)?,
            xd: arr("xd", xd)?,
            xdd: arr("xdd", xdd)?,
            w: arr("wrench", wrench)?,
            tau: tau.into(),
        })
    }

    /// [`Robot::inverse_dynamics_derivatives`] from the rigid ones `d` and the residual's
    /// outputs `o` they came from: the friction's step, its forces added by
    /// [`Robot::with_friction`] as the actuator forces' are.
    pub(crate) fn derivatives_with_friction(
        &self,
        mut d: InverseDynamicsDerivatives,
        o: &Raw,
        xd: &[f64; 6],
    ) -> Result<InverseDynamicsDerivatives, Error> {
        let p = self.params();
        let l = mat6(&o.l);
        let qd = l * Vector6::from(*xd);
        let dqd_dx = mat6(&o.dqd_dx);
        d.tau = self.with_friction(&d.tau.into(), &qd.into()).into();
        for i in 0..6 {
            let cv = p.viscous[i];
            for j in 0..6 {
                d.d_pose[(i, j)] += cv * dqd_dx[(i, j)];
                d.d_vel[(i, j)] += cv * l[(i, j)];
            }
        }
        if d.tau.iter().all(|v| v.is_finite()) {
            Ok(d)
        } else {
            Err(Error::NonFiniteResult)
        }
    }

    /// The actuator forces with the drive's friction, `τ = τ_rigid + c_v·q̇ + F_c·sign(q̇)`
    /// (docs/model.md section 9; `τ_rigid` of
    /// [`Robot::inverse_dynamics_derivatives_rigid`]), and their derivatives: the
    /// friction's own step adds `∂(c_v q̇)/∂x = diag(c_v)·∂q̇/∂x` and
    /// `∂(c_v q̇)/∂ẋ = diag(c_v)·L` (`∂q̇/∂x` from the same generated pieces). The Coulomb
    /// term's derivative is zero wherever `q̇_i ≠ 0`; at `q̇_i = 0` it has none, and it is
    /// taken as zero there too (the one-sided slopes are zero; the jump is
    /// `2·F_c,i`). Without a drive (zero friction) this is the rigid call's result.
    pub fn inverse_dynamics_derivatives(
        &self,
        x: &Vector6<f64>,
        xd: &Vector6<f64>,
        xdd: &Vector6<f64>,
        wrench: &Vector6<f64>,
    ) -> Result<InverseDynamicsDerivatives, Error> {
        let mut o = Raw::ZERO;
        let (at, d) = self.inverse_parts(x, xd, xdd, wrench, &mut o)?;
        self.derivatives_with_friction(d, &o, &at.xd)
    }

    /// Forward dynamics' `ẍ` ([`Robot::forward_dynamics`], to the bit) and its
    /// derivatives: `ẍ` solves `r = 0` too, so `∂ẍ/∂x = −M⁻¹·∂r/∂x`, `∂ẍ/∂ẋ = −M⁻¹·∂r/∂ẋ`
    /// and `∂ẍ/∂τ = M⁻¹·Lᵀ` at that `ẍ`, all through the one Cholesky factorisation of `M`
    /// that gives `ẍ`. `τ` is what the actuators apply to the sliders, as in
    /// [`Robot::forward_dynamics`]. Checks and refuses what it does.
    pub fn forward_dynamics_derivatives(
        &self,
        state: &State,
        tau: &Vector6<f64>,
        wrench: &Vector6<f64>,
    ) -> Result<ForwardDynamicsDerivatives, Error> {
        self.forward_parts(state, tau, wrench, false)
    }

    /// Forward dynamics with the drive's friction, the inverse of
    /// [`Robot::inverse_dynamics_derivatives`]' map: `ẍ` solves
    /// `M·ẍ = Lᵀ·(τ − c_v·q̇ − F_c·sign(q̇)) − (C·ẋ + G − Q_ext)` for the drives' forces `τ`
    /// (N), and its derivatives add the friction's own step to those of
    /// [`Robot::forward_dynamics_derivatives`]: `−M⁻¹·Lᵀ·diag(c_v)·∂q̇/∂x` and
    /// `−M⁻¹·Lᵀ·diag(c_v)·L` (the Coulomb term's derivative taken as zero, as there).
    /// `q̇ = L·ẋ`. Without a drive this is [`Robot::forward_dynamics_derivatives`].
    pub fn forward_dynamics_derivatives_with_friction(
        &self,
        state: &State,
        tau: &Vector6<f64>,
        wrench: &Vector6<f64>,
    ) -> Result<ForwardDynamicsDerivatives, Error> {
        self.forward_parts(state, tau, wrench, true)
    }

    /// Forward dynamics for the drives' forces `τ` (N): [`Robot::forward_dynamics`] of the
    /// sliders' net force `τ − c_v·q̇ − F_c·sign(q̇)` (`q̇ = L·ẋ`), the inverse of
    /// [`Robot::actuator_forces`]' map (the friction included); the `ẍ` of
    /// [`Robot::forward_dynamics_derivatives_with_friction`], to the bit, with its checks.
    /// Without a drive this is [`Robot::forward_dynamics`].
    pub fn forward_dynamics_with_friction(
        &self,
        state: &State,
        tau: &Vector6<f64>,
        wrench: &Vector6<f64>,
    ) -> Result<Vector6<f64>, Error> {
        Ok(self.forward_at(state, tau, wrench, true)?.at.xdd.into())
    }

    /// Forward dynamics' derivatives, with or without the drive's friction.
    fn forward_parts(
        &self,
        state: &State,
        tau: &Vector6<f64>,
        wrench: &Vector6<f64>,
        friction: bool,
    ) -> Result<ForwardDynamicsDerivatives, Error> {
        let f = self.forward_at(state, tau, wrench, friction)?;
        let mut o = Raw::ZERO;
        let a = &f.at;
        self.residual_raw(&a.x, &a.xd, &a.xdd, &a.w, &a.tau, &mut o)?;
        self.forward_from(&f, &o, friction)
    }

    /// The forward derivatives' first step: `ẍ` by the operations of
    /// [`Robot::forward_dynamics`], so that it is the same to the bit, with its checks.
    pub(crate) fn forward_at(
        &self,
        state: &State,
        tau: &Vector6<f64>,
        wrench: &Vector6<f64>,
        friction: bool,
    ) -> Result<ForwardAt, Error> {
        let DynamicsTerms {
            x,
            xd,
            tau: tau_a,
            wrench: w,
            m,
            l,
            bias,
        } = self.dynamics_terms_checked(state, tau, wrench)?;
        let l = mat6(&l);
        let qd = l * state.xd;
        let p = self.params();
        // The sliders' net force: the drives' less their friction.
        let net = if friction {
            Vector6::from_fn(|i, _| tau_a[i] - p.friction(i, qd[i]))
        } else {
            Vector6::from(tau_a)
        };
        let lt = l.transpose();
        let rhs = lt * net - Vector6::from(bias);
        let chol: Cholesky<f64, U6> = mat6(&m).cholesky().ok_or(Error::MassNotPositiveDefinite)?;
        let xdd = chol.solve(&rhs);
        if !xdd.iter().all(|v| v.is_finite()) {
            return Err(Error::NonFiniteResult);
        }
        Ok(ForwardAt {
            at: At {
                x,
                xd,
                xdd: xdd.into(),
                w,
                tau: net.into(),
            },
            l,
            chol,
        })
    }

    /// The forward derivatives from the residual's outputs `o` at `f`: the three
    /// right-hand sides through the Cholesky factor of `M`.
    pub(crate) fn forward_from(
        &self,
        f: &ForwardAt,
        o: &Raw,
        friction: bool,
    ) -> Result<ForwardDynamicsDerivatives, Error> {
        let (l, lt) = (f.l, f.l.transpose());
        let (mut dr_dx, mut dr_dxd) = (mat6(&o.dr_dx), mat6(&o.dr_dxd));
        if friction {
            // r = Q − Lᵀ·(τ − f(q̇)): the friction's step adds Lᵀ·diag(c_v)·∂q̇/∂(x, ẋ).
            let cv = Matrix6::from_diagonal(&Vector6::from(self.params().viscous));
            dr_dx += lt * cv * mat6(&o.dqd_dx);
            dr_dxd += lt * cv * l;
        }
        // The three right-hand sides side by side: one pass of the Cholesky solve.
        let mut s: [[f64; 18]; 6] = core::array::from_fn(|k| {
            core::array::from_fn(|c| match c / 6 {
                0 => dr_dx[(k, c)],
                1 => dr_dxd[(k, c - 6)],
                _ => lt[(k, c - 12)],
            })
        });
        cholesky_solve_columns(f.chol.l_dirty(), &mut s);
        if !s.iter().flatten().all(|v| v.is_finite()) {
            return Err(Error::NonFiniteResult);
        }
        let block = |from: usize, sign: f64| Matrix6::from_fn(|k, j| sign * s[k][from + j]);
        Ok(ForwardDynamicsDerivatives {
            xdd: f.at.xdd.into(),
            d_pose: block(0, -1.0),
            d_vel: block(6, -1.0),
            d_force: block(12, 1.0),
        })
    }
}

/// The residual's inputs, each checked finite in [`Robot::residual_derivatives`]' order.
pub(crate) fn residual_point(
    x: &Vector6<f64>,
    xd: &Vector6<f64>,
    xdd: &Vector6<f64>,
    wrench: &Vector6<f64>,
    tau: &Vector6<f64>,
) -> Result<At, Error> {
    Ok(At {
        x: arr("x", x)?,
        xd: arr("xd", xd)?,
        xdd: arr("xdd", xdd)?,
        w: arr("wrench", wrench)?,
        tau: arr("tau", tau)?,
    })
}

/// [`Robot::residual_derivatives`]' result from the residual's outputs.
pub(crate) fn residual_from(o: &Raw) -> ResidualDerivatives {
    ResidualDerivatives {
        residual: o.r.into(),
        d_pose: mat6(&o.dr_dx),
        d_vel: mat6(&o.dr_dxd),
        d_acc: mat6(&o.m),
        d_force: -mat6(&o.l).transpose(),
    }
}

/// Adds leg `i`'s share of the twist residual to the sums `[ρ, its 18 twist columns of
/// 6, q̇'s 18 columns of the six legs]`: `[its ρ, its columns, its q̇'s columns]`, in
/// the one order of the single call and the batched one (`T` a number or a lane), so
/// that both give the same bits.
pub(crate) fn add_leg<T: Copy + core::ops::Add<Output = T>>(
    i: usize,
    [rho, tw, twq]: [&mut [T]; 3],
    [share, d, dqd]: [&[T]; 3],
) {
    for (a, b) in rho.iter_mut().zip(share) {
        *a = *a + *b;
    }
    for (a, b) in tw.iter_mut().zip(d) {
        *a = *a + *b;
    }
    for (c, v) in dqd.iter().enumerate() {
        twq[LEGS * c + i] = *v;
    }
}

/// The rigid inverse derivatives from the residual's outputs `o` at `at`: `∂τ/∂(x, ẋ, ẍ) =
/// L⁻ᵀ·∂r/∂(x, ẋ, ẍ)` through one checked LU factorisation of `Lᵀ`.
pub(crate) fn inverse_from(at: &At, o: &Raw) -> Result<InverseDynamicsDerivatives, Error> {
    let tau = Vector6::from(at.tau);
    let lt: [[f64; 6]; 6] = core::array::from_fn(|i| core::array::from_fn(|k| o.l[6 * k + i]));
    let lu = checked_lu(&lt)?;
    // The three right-hand sides ∂r/∂x, ∂r/∂ẋ, M side by side: one pass over the factors.
    let b: [[f64; 18]; 6] = core::array::from_fn(|k| {
        core::array::from_fn(|c| {
            let j = c % 6;
            match c / 6 {
                0 => o.dr_dx[6 * k + j],
                1 => o.dr_dxd[6 * k + j],
                _ => o.m[6 * k + j],
            }
        })
    });
    let s = lu.solve_columns(&b);
    if !s.iter().flatten().all(|v| v.is_finite()) {
        return Err(Error::NonFiniteResult);
    }
    let block = |from: usize| Matrix6::from_fn(|k, j| s[k][from + j]);
    Ok(InverseDynamicsDerivatives {
        tau,
        d_pose: block(0),
        d_vel: block(6),
        d_acc: block(12),
    })
}
