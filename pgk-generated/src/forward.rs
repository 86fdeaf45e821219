//! Forward kinematics (Newton–Raphson on the leg closures with the generated inverse
//! Jacobian) and forward dynamics (`ẍ = M⁻¹(Lᵀτ + Q_ext − C·ẋ − G)`, docs/model.md section 4)
//! with a fourth-order Runge–Kutta step.

use nalgebra::{Matrix6, Vector6};

use crate::Convention;
use crate::Error;
use crate::MAX_CONDITION;
use crate::lu::{Lu, norm1};
use crate::robot::{Robot, arr, by_rods, generated, mat6, solve_checked, solve_rows};

/// Largest residual (m) at which Newton–Raphson that stops short of the tolerance at an
/// ill-conditioned `L` reports [`Error::Singular`] rather than
/// [`Error::NoConvergence`]: about the square root of the default tolerance, the accuracy
/// Newton's method reaches at a singular root before its steps stall.
const STALLED_AT_SINGULARITY: f64 = 1e-6;

/// The rows of a row-major 6×6 matrix.
fn rows(m: &[f64; 36]) -> [[f64; 6]; 6] {
    core::array::from_fn(|i| core::array::from_fn(|k| m[6 * i + k]))
}

/// Options of [`Robot::forward_kinematics`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FkOptions {
    /// Convergence: `max_i |q_i(x) − q_i| ≤ tolerance` (m).
    pub tolerance: f64,
    /// Iterations before giving up.
    pub max_iterations: usize,
    /// Largest accepted distance of the solution from the guess (max norm, m and rad);
    /// a solution farther away is reported as another assembly mode.
    pub max_distance: f64,
}

impl Default for FkOptions {
    fn default() -> Self {
        FkOptions {
            tolerance: 1e-12,
            max_iterations: 30,
            max_distance: 0.5,
        }
    }
}

/// A forward kinematics solution.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FkSolution {
    /// The pose `x` (m, rad).
    pub pose: Vector6<f64>,
    /// Newton iterations used.
    pub iterations: usize,
    /// `max_i |q_i(x) − q_i|` at the solution (m).
    pub residual: f64,
}

/// A state, actuator forces and wrench checked, and the generated `dynamics_terms` at them
/// (row-major M and L, the bias C·ẋ + G − Q_ext), as [`Robot::dynamics_terms_checked`]
/// gives them.
pub(crate) struct DynamicsTerms {
    /// The pose x (m, rad).
    pub x: [f64; 6],
    /// The pose rates ẋ.
    pub xd: [f64; 6],
    /// The actuator forces τ (N).
    pub tau: [f64; 6],
    /// The wrench at P (N, N·m), OXYZ.
    pub wrench: [f64; 6],
    /// M, 6×6 row-major.
    pub m: [f64; 36],
    /// L, 6×6 row-major.
    pub l: [f64; 36],
    /// C·ẋ + G − Q_ext.
    pub bias: [f64; 6],
}

/// A state of the platform: pose and pose rates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State {
    /// Pose `x` (m, rad).
    pub x: Vector6<f64>,
    /// Pose rates `ẋ` (m/s, rad/s).
    pub xd: Vector6<f64>,
}

impl Robot {
    /// The home pose for forward kinematics guesses: P above the base centre at the height
    /// where the legs' average stroke is mid-range, zero orientation for `rpy`, a small
    /// tilt `θ = 0.1` rad for `zxz` (whose home orientation is singular).
    pub fn home_pose(&self) -> Vector6<f64> {
        let p = self.params();
        let mid = (0..6)
            .map(|i| 0.5 * (p.stroke[i][0] + p.stroke[i][1]))
            .sum::<f64>()
            / 6.0;
        let mut x = Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        if self.convention() == Convention::Zxz {
            x[5] = 0.1;
        }
        // Height: the slider sits at `mid` along a vertical-ish guide, the rod hangs below.
        let rod = p.rod.iter().sum::<f64>() / 6.0;
        x[2] = (mid - 0.5 * rod).max(0.0);
        x
    }

    /// Forward kinematics: the pose whose actuator positions are `q` (m), in the assembly
    /// mode of `guess` (the previous pose in a control loop, or [`Robot::home_pose`]).
    ///
    /// Refuses positions outside the strokes ([`Error::Stroke`]) and an unreachable guess
    /// ([`Error::GuessUnreachable`]). Newton–Raphson from the guess first (each step solves
    /// `L·Δx = q − q(x)`; where `L` is ill-conditioned the step is damped,
    /// Levenberg–Marquardt); when that fails or lands farther than `max_distance` from the
    /// guess, continuation: the actuator positions are moved from the guess's to `q` in
    /// 4, 16 and then 64 equal steps, each solved from the last, which follows the guess's
    /// assembly mode however far `q` is. Once an iterate is within the tolerance, one more
    /// Newton step, kept when it does not increase the residual and is not counted in
    /// [`FkSolution::iterations`], brings the pose from within the tolerance to within
    /// rounding of the root.
    ///
    /// Refuses a pose that `q` does not determine, where the forward kinematics has no
    /// unique solution: an orientation on the convention's singularity
    /// ([`Error::OrientationSingular`], the test of [`Robot::actuator_forces`]), and
    /// [`Error::Singular`] where the pose Jacobian `L = ∂q/∂x` that Newton inverts, or
    /// `Jᵀ` that [`Robot::actuator_forces`] solves, has a 1-norm condition estimate above
    /// [`crate::MAX_CONDITION`] (the estimate and the threshold of `actuator_forces`).
    /// Near such a pose a whole family of poses (at the `zxz` singularity, every split of
    /// ψ + φ) reproduces `q` within the tolerance; the test on `L` also catches an
    /// orientation merely near its singularity, whose angles `q` fixes to no useful digit.
    /// So every pose returned is one at which `actuator_forces` answers.
    pub fn forward_kinematics(
        &self,
        q: &Vector6<f64>,
        guess: &Vector6<f64>,
        options: &FkOptions,
    ) -> Result<FkSolution, Error> {
        let target = arr("q", q)?;
        let x0 = arr("guess", guess)?;
        self.check_stroke(&target)?;
        // The common case (a controller's previous pose) converges directly.
        let direct = self.newton(&target, x0, options);
        let first_error = match direct {
            Ok((sol, l)) if self.same_mode(&sol, guess, options) => return self.unique(sol, &l),
            Ok((sol, _)) => Error::AssemblyMode {
                distance: (sol.pose - guess).amax(),
            },
            Err(e) => e,
        };
        let (mut q0, mut l, mut reach) = ([0.0; 6], [0.0; 36], [0.0; 6]);
        generated!(
            self,
            kinematics(self.params(), &x0, &mut q0, &mut l, &mut reach)
        );
        if let Some(i) = reach.iter().position(|d| d.is_nan() || *d < 0.0) {
            return Err(Error::GuessUnreachable { leg: i + 1 });
        }
        let mut iterations = 0;
        for steps in [4usize, 16, 64] {
            let mut x = x0;
            let mut ok = true;
            for k in 1..=steps {
                let f = k as f64 / steps as f64;
                let qk: [f64; 6] = core::array::from_fn(|i| q0[i] + f * (target[i] - q0[i]));
                match self.newton(&qk, x, options) {
                    Ok((sol, _)) => {
                        iterations += sol.iterations;
                        x = sol.pose.into();
                    }
                    Err(_) => {
                        ok = false;
                        break;
                    }
                }
            }
            if ok && self.platform_normal_z(&x) > 0.0 {
                let (sol, l) = self.newton(&target, x, options)?;
                let sol = FkSolution {
                    iterations: iterations + sol.iterations,
                    ..sol
                };
                return self.unique(sol, &l);
            }
        }
        Err(first_error)
    }

    /// `sol`, if its pose is the only one near it with its actuator positions: its
    /// orientation off the convention's singularity, and both `l` (`L` at the pose,
    /// row-major) and the transposed twist Jacobian conditioned as
    /// [`Robot::actuator_forces`] requires (see [`Robot::forward_kinematics`]).
    fn unique(&self, sol: FkSolution, l: &[f64; 36]) -> Result<FkSolution, Error> {
        let x: [f64; 6] = sol.pose.into();
        self.check_orientation(&x)?;
        let l = rows(l);
        // `L`: the test of `solve_rows` (a cheap bound first, Hager's estimate where it is
        // inconclusive), keeping the factorisation and the bound.
        let lu = Lu::new(&l).ok_or(Error::Singular {
            condition: f64::INFINITY,
        })?;
        let (norm, inverse_bound) = (norm1(&l), lu.inverse_norm1_bound());
        let conclusive = norm * inverse_bound <= MAX_CONDITION; // false for NaN
        if !conclusive {
            let condition = norm * lu.inverse_norm1_estimate();
            if condition.is_nan() || condition > MAX_CONDITION {
                return Err(Error::Singular { condition });
            }
        }
        // Almost everywhere a bound from `L` shows that `Jᵀ` passes, without evaluating
        // `J` (a control loop's forward kinematics stays as fast); the factor 2 covers
        // the rounding of the bound and of the estimate it stands for.
        let bound = self.transposed_twist_condition_bound(&sol.pose, &l, inverse_bound);
        if 2.0 * bound <= MAX_CONDITION {
            return Ok(sol);
        }
        let zero = [0.0; 6];
        let j = self.twist_jacobian(&sol.pose)?;
        let jt: [[f64; 6]; 6] = core::array::from_fn(|i| core::array::from_fn(|k| j[(k, i)]));
        solve_rows(&jt, &zero)?;
        Ok(sol)
    }

    /// An upper bound on the 1-norm condition number of `Jᵀ` at `pose` from `L` there
    /// (`l`, rows), or infinity: `L = J·D` with `D = blockdiag(I, H)`, so
    /// `cond₁(Jᵀ) = ‖J‖∞·‖J⁻¹‖∞ ≤ ‖L‖∞·‖D⁻¹‖∞ · ‖D‖∞·6‖L⁻¹‖₁`, and `‖L⁻¹‖₁` is bounded
    /// from above by `inverse_bound` ([`Lu::inverse_norm1_bound`]). Since Hager's estimate, which
    /// [`Robot::actuator_forces`] compares with [`MAX_CONDITION`], is at most the
    /// condition number, a bound below the threshold means `Jᵀ` is accepted there.
    fn transposed_twist_condition_bound(
        &self,
        pose: &Vector6<f64>,
        l: &[[f64; 6]; 6],
        inverse_bound: f64,
    ) -> f64 {
        let Ok(h) = self.angular_velocity_matrix(pose) else {
            return f64::INFINITY;
        };
        // H⁻¹ = adj(H)/det H.
        let c = |i: usize, j: usize| {
            let (i1, i2, j1, j2) = ((i + 1) % 3, (i + 2) % 3, (j + 1) % 3, (j + 2) % 3);
            h[(j1, i1)] * h[(j2, i2)] - h[(j1, i2)] * h[(j2, i1)]
        };
        let det = h[(0, 0)] * c(0, 0) + h[(0, 1)] * c(1, 0) + h[(0, 2)] * c(2, 0);
        // The largest row sum, NaN if any element is.
        let norm_inf = |m: &dyn Fn(usize, usize) -> f64, n: usize| {
            (0..n)
                .map(|i| (0..n).map(|j| m(i, j).abs()).sum::<f64>())
                .fold(0.0, |a: f64, r| {
                    if a.is_nan() || r.is_nan() {
                        f64::NAN
                    } else {
                        a.max(r)
                    }
                })
        };
        let h_norm = norm_inf(&|i, j| h[(i, j)], 3);
        let h_inv_norm = norm_inf(&|i, j| c(i, j) / det, 3);
        let l_norm = norm_inf(&|i, j| l[i][j], 6);
        let bound = l_norm * h_inv_norm.max(1.0) * h_norm.max(1.0) * 6.0 * inverse_bound;
        if det != 0.0
            && [h_norm, h_inv_norm, l_norm, bound]
                .iter()
                .all(|v| v.is_finite())
        {
            bound
        } else {
            f64::INFINITY
        }
    }

    /// Whether `sol` is in `guess`'s assembly mode: near it and upright.
    fn same_mode(&self, sol: &FkSolution, guess: &Vector6<f64>, options: &FkOptions) -> bool {
        (sol.pose - guess).amax() <= options.max_distance
            && self.platform_normal_z(&sol.pose.into()) > 0.0
    }

    /// Newton–Raphson (damped near singularities) for the pose with actuator positions
    /// `target`, from `x`; the solution and `L` there (row-major).
    fn newton(
        &self,
        target: &[f64; 6],
        mut x: [f64; 6],
        options: &FkOptions,
    ) -> Result<(FkSolution, [f64; 36]), Error> {
        let mut residual = f64::INFINITY;
        let mut best = f64::INFINITY;
        let mut best_l = [0.0; 36];
        let mut iterations = 0;
        for it in 0..=options.max_iterations {
            iterations = it;
            let (mut qx, mut l, mut reach) = ([0.0; 6], [0.0; 36], [0.0; 6]);
            generated!(
                self,
                kinematics(self.params(), &x, &mut qx, &mut l, &mut reach)
            );
            let unreachable = reach.iter().any(|d| d.is_nan() || *d < 0.0);
            let r = Vector6::from_fn(|i, _| target[i] - qx[i]);
            let prev = residual;
            residual = if unreachable { f64::INFINITY } else { r.amax() };
            if residual < best {
                (best, best_l) = (residual, l);
            }
            if residual <= options.tolerance {
                let sol = FkSolution {
                    pose: Vector6::from(x),
                    iterations: it,
                    residual,
                };
                return Ok(self.refined(target, sol, &l, &r));
            }
            let diverging = residual.is_nan() || residual >= 10.0 * prev.max(1e-3);
            if it == options.max_iterations || unreachable || diverging {
                break;
            }
            let lm = mat6(&l);
            let step = match solve_checked(&lm, &r) {
                Ok(s) => s,
                Err(_) => {
                    // Damped least squares near singularities.
                    let mu2 = 1e-6 * (lm.transpose() * lm).trace() / 6.0;
                    let a = lm.transpose() * lm + Matrix6::identity() * mu2;
                    let b = lm.transpose() * r;
                    match a.cholesky() {
                        Some(c) => c.solve(&b),
                        None => break,
                    }
                }
            };
            for k in 0..6 {
                x[k] += step[k];
            }
        }
        // Stalled within a micrometre of `target` where `L` is ill-conditioned: at a
        // singularity, where poses a micrometre apart in q lie far apart (the damped
        // steps creep along the valley), so the pose is not determined.
        if best <= STALLED_AT_SINGULARITY {
            if let Err(e @ Error::Singular { .. }) = solve_rows(&rows(&best_l), &[0.0; 6]) {
                return Err(e);
            }
        }
        // `best` is infinite only when no iterate was a pose every leg can reach.
        Err(Error::NoConvergence {
            iterations,
            residual: best,
        })
    }

    /// `sol` (within the tolerance at its pose, `l` and `r = target − q` there) after one
    /// more Newton step, kept when it leaves every leg reaching the pose and the residual
    /// no larger; else `sol`. Not counted as an iteration. The step takes the pose from
    /// within the tolerance (which leaves the angles uncertain by about
    /// `tolerance·‖L⁻¹‖`) to within rounding of the root, so that two computations of
    /// it, the C kit's and this, agree to rounding rather than to the tolerance.
    fn refined(
        &self,
        target: &[f64; 6],
        sol: FkSolution,
        l: &[f64; 36],
        r: &Vector6<f64>,
    ) -> (FkSolution, [f64; 36]) {
        let Ok(step) = solve_rows(&rows(l), &(*r).into()) else {
            return (sol, *l);
        };
        let x: [f64; 6] = core::array::from_fn(|k| sol.pose[k] + step[k]);
        let (mut qx, mut lx, mut reach) = ([0.0; 6], [0.0; 36], [0.0; 6]);
        generated!(
            self,
            kinematics(self.params(), &x, &mut qx, &mut lx, &mut reach)
        );
        let residual = Vector6::from_fn(|i, _| target[i] - qx[i]).amax();
        // Not at most the residual before (NaN included): keep the solution as it was.
        let no_better = !matches!(
            residual.partial_cmp(&sol.residual),
            Some(core::cmp::Ordering::Less | core::cmp::Ordering::Equal)
        );
        if reach.iter().any(|d| d.is_nan() || *d < 0.0) || no_better {
            return (sol, *l);
        }
        let refined = FkSolution {
            pose: Vector6::from(x),
            residual,
            ..sol
        };
        (refined, lx)
    }

    /// `R₂₂`, the OXYZ z component of the platform's z axis: negative when upside down.
    fn platform_normal_z(&self, x: &[f64; 6]) -> f64 {
        match self.convention() {
            // R = Rz(γ)Ry(β)Rx(α): R₂₂ = cos β cos α.
            Convention::Rpy => libm::cos(x[4]) * libm::cos(x[3]),
            // R = Rz(ψ)Rx(θ)Rz(φ): R₂₂ = cos θ.
            Convention::Zxz => libm::cos(x[5]),
        }
    }

    /// The inputs of forward dynamics checked (x, ẋ, τ, the wrench, in that order) and the
    /// generated `dynamics_terms` at them, the reach checked: what [`Robot::forward_dynamics`]
    /// and its derivatives start from.
    pub(crate) fn dynamics_terms_checked(
        &self,
        state: &State,
        tau: &Vector6<f64>,
        wrench: &Vector6<f64>,
    ) -> Result<DynamicsTerms, Error> {
        let (x, xd, tau, w) = (
            arr("x", &state.x)?,
            arr("xd", &state.xd)?,
            arr("tau", tau)?,
            arr("wrench", wrench)?,
        );
        let (mut m, mut l, mut bias, mut reach) = ([0.0; 36], [0.0; 36], [0.0; 6], [0.0; 6]);
        by_rods!(
            generated,
            self,
            dynamics_terms
                | dynamics_terms_massless_rods(
                    self.params(),
                    &x,
                    &xd,
                    &w,
                    &mut m,
                    &mut l,
                    &mut bias,
                    &mut reach
                )
        );
        self.check_reach(&reach)?;
        Ok(DynamicsTerms {
            x,
            xd,
            tau,
            wrench: w,
            m,
            l,
            bias,
        })
    }

    /// Forward dynamics: `ẍ` from `M·ẍ = Lᵀ·τ + Q_ext − C·ẋ − G` by a fixed-size Cholesky
    /// solve, for actuator forces `τ` (N) and the wrench `(F, N)` at P in OXYZ.
    pub fn forward_dynamics(
        &self,
        state: &State,
        tau: &Vector6<f64>,
        wrench: &Vector6<f64>,
    ) -> Result<Vector6<f64>, Error> {
        let DynamicsTerms {
            tau, m, l, bias, ..
        } = self.dynamics_terms_checked(state, tau, wrench)?;
        let m = mat6(&m);
        let rhs = mat6(&l).transpose() * Vector6::from(tau) - Vector6::from(bias);
        let xdd = m
            .cholesky()
            .ok_or(Error::MassNotPositiveDefinite)?
            .solve(&rhs);
        if xdd.iter().all(|v| v.is_finite()) {
            Ok(xdd)
        } else {
            Err(Error::NonFiniteResult)
        }
    }

    /// One classical fourth-order Runge–Kutta step of length `dt` (s) with `τ` and the
    /// wrench held constant over the step.
    pub fn rk4_step(
        &self,
        s: &State,
        tau: &Vector6<f64>,
        wrench: &Vector6<f64>,
        dt: f64,
    ) -> Result<State, Error> {
        let f = |st: &State| -> Result<(Vector6<f64>, Vector6<f64>), Error> {
            Ok((st.xd, self.forward_dynamics(st, tau, wrench)?))
        };
        let add = |st: &State, k: &(Vector6<f64>, Vector6<f64>), h: f64| State {
            x: st.x + k.0 * h,
            xd: st.xd + k.1 * h,
        };
        let k1 = f(s)?;
        let k2 = f(&add(s, &k1, 0.5 * dt))?;
        let k3 = f(&add(s, &k2, 0.5 * dt))?;
        let k4 = f(&add(s, &k3, dt))?;
        Ok(State {
            x: s.x + (k1.0 + k2.0 * 2.0 + k3.0 * 2.0 + k4.0) * (dt / 6.0),
            xd: s.xd + (k1.1 + k2.1 * 2.0 + k3.1 * 2.0 + k4.1) * (dt / 6.0),
        })
    }

    /// Kinetic energy `T` (J) and potential energy `V` (J, docs/model.md sections 3 and 10;
    /// zero at Z = 0 and q = 0) of a state, from the generated `energies`.
    pub fn energy(&self, s: &State) -> Result<(f64, f64), Error> {
        let p = self.params();
        let x = arr("x", &s.x)?;
        let xd = arr("xd", &s.xd)?;
        let (mut e, mut reach) = ([0.0; 2], [0.0; 6]);
        generated!(self, energies(p, &x, &xd, &mut e, &mut reach));
        self.check_reach(&reach)?;
        Ok((e[0], e[1]))
    }
}

#[cfg(all(test, feature = "std"))]
#[allow(clippy::unwrap_used, reason = "tests")]
mod tests {
    use super::*;
    use crate::Params;

    /// `cond₁(Jᵀ)` from the exact inverse.
    fn condition(robot: &Robot, x: &Vector6<f64>) -> f64 {
        let jt = robot.twist_jacobian(x).unwrap().transpose();
        let inv = jt.try_inverse().unwrap();
        let norm1 = |m: &Matrix6<f64>| {
            (0..6)
                .map(|j| (0..6).map(|i| m[(i, j)].abs()).sum::<f64>())
                .fold(0.0, f64::max)
        };
        norm1(&jt) * norm1(&inv)
    }

    /// The bound that lets forward kinematics skip evaluating `J` is never below the
    /// condition number it stands for: on random poses of both conventions, near the
    /// `zxz` singularity and along the roll to the parallel singularity; and it spares
    /// the evaluation at nine poses in ten.
    #[test]
    fn the_bound_from_l_is_never_below_the_condition_of_jt() {
        let mut rng = pgk_testkit::Rng::new(0x5EED_F0F0_1234_0001);
        let mut p = Params::default();
        for s in &mut p.stroke {
            *s = [-10.0, 10.0];
        }
        let (mut checked, mut skipped) = (0, 0);
        for conv in [Convention::Rpy, Convention::Zxz] {
            let robot = Robot::new(p, conv).unwrap();
            let mut poses: std::vec::Vec<Vector6<f64>> = (0..300)
                .map(|_| {
                    Vector6::new(
                        rng.range(-0.1, 0.1),
                        rng.range(-0.1, 0.1),
                        rng.range(0.2, 0.7),
                        rng.range(-0.6, 0.6),
                        rng.range(-0.6, 0.6),
                        rng.range(-0.6, 0.6),
                    )
                })
                .collect();
            poses.extend([1e-3, 1e-6, 1e-9].map(|t| Vector6::new(0.0, 0.0, 0.3, 0.2, -0.2, t)));
            poses.extend(
                [1.0, 1.5, 1.55, 1.558, 1.559].map(|a| Vector6::new(0.0, 0.0, 0.3, a, 0.0, 0.0)),
            );
            for x in &poses {
                let (mut q, mut l, mut reach) = ([0.0; 6], [0.0; 36], [0.0; 6]);
                let xa: [f64; 6] = (*x).into();
                generated!(
                    robot,
                    kinematics(robot.params(), &xa, &mut q, &mut l, &mut reach)
                );
                if reach.iter().any(|d| d.is_nan() || *d < 0.0) || robot.orientation_singular(&xa) {
                    continue;
                }
                let l = rows(&l);
                let Some(lu) = Lu::new(&l) else { continue };
                let bound = robot.transposed_twist_condition_bound(x, &l, lu.inverse_norm1_bound());
                let exact = condition(&robot, x);
                assert!(
                    bound >= exact * (1.0 - 1e-9),
                    "{conv:?} {x:?}: bound {bound:e} < {exact:e}"
                );
                checked += 1;
                skipped += usize::from(2.0 * bound <= MAX_CONDITION);
            }
        }
        assert!(checked > 500, "{checked} poses checked");
        // And it is tight enough to spare evaluating `J` almost everywhere.
        assert!(
            skipped * 10 >= checked * 9,
            "{skipped} of {checked} skipped"
        );
    }
}
