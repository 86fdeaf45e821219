
/*
 * The derivatives of the dynamics (docs/model.md section 14; docs/control.md maps them
 * onto an optimal-control model), as the Rust API's (pgk-generated/src/derivatives.rs):
 * the residual's partials from the generated pieces (@p@platform_twist_partials, the one
 * @p@leg_twist_partials run for each leg, @p@pose_partials: the same outputs as the single
 * @p@residual_derivatives, in code that stays in the instruction cache), then one
 * factorisation here. Coordinates as
 * everywhere in this file: x the pose (m, rad), xd and xdd its rates and accelerations
 * (m/s, rad/s; m/s², rad/s²; angle rates, not the angular velocity), w the wrench (F, N)
 * at P in OXYZ (N, N·m), tau the actuator forces along the guides (N). Every matrix is
 * 6×6 ROW-MAJOR, 36 values: d_a_d_b[6*k + j] = ∂a_k/∂b_j, row k the output a_k, column
 * j the input b_j, so its units are a_k's over b_j's. Every output must be given (not
 * NULL); err may be NULL. Refused: status not 0, every output NaN.
 */

/* The implicit residual r = M·ẍ + C·ẋ + G − Q_ext − Lᵀ·τ (N, N·m per rad) at the sliders'
 * net forces tau (N; the drives' less their friction) and its partials ∂r/∂x, ∂r/∂ẋ,
 * ∂r/∂ẍ = M (m) and L (l; ∂r/∂τ = −Lᵀ): Robot::residual_derivatives, for collocation
 * and implicit integrators, with no linear solve. Refuses a non-finite x, xd, xdd, w or
 * tau (in that order), an unreachable leg and a non-finite result. */
int @p@residual_partials(const @real@ x[6], const @real@ xd[6], const @real@ xdd[6],
                         const @real@ w[6], const @real@ tau[6], @real@ r[6],
                         @real@ dr_dx[36], @real@ dr_dxd[36], @real@ m[36], @real@ l[36],
                         struct @p@error *err);

/* The actuator forces τ (N) of @p@actuator_forces, the drives' friction included when
 * @P@HAS_FRICTION, and their derivatives ∂τ/∂x (N/m, N/rad), ∂τ/∂ẋ (N·s/m, N·s/rad)
 * and ∂τ/∂ẍ (N·s²/m, N·s²/rad): Robot::inverse_dynamics_derivatives. τ solves the
 * residual r = M·ẍ + C·ẋ + G − Q_ext − Lᵀ·τ = 0, so ∂τ/∂(x, ẋ, ẍ) = L⁻ᵀ·∂r/∂(x, ẋ, ẍ)
 * (∂r/∂ẍ = M) through one LU of Lᵀ; the friction adds diag(c_v)·∂q̇/∂x and
 * diag(c_v)·L (the Coulomb term's derivative taken as zero, also at q̇_i = 0). Refuses
 * what @p@actuator_forces refuses, in its order, then a non-finite residual term, a
 * singular or ill-conditioned Lᵀ (@P@SINGULAR; Lᵀ = blockdiag(I, H)ᵀ·Jᵀ, so also angles
 * so close to the convention's singularity that H takes its condition estimate past
 * @P@MAX_CONDITION, where the forces are still given) and a non-finite result. */
int @p@inverse_dynamics_derivatives(const @real@ x[6], const @real@ xd[6], const @real@ xdd[6],
                                     const @real@ w[6], @real@ tau[6], @real@ dtau_dx[36],
                                     @real@ dtau_dxd[36], @real@ dtau_dxdd[36],
                                     struct @p@error *err);

/* @p@inverse_dynamics_derivatives without the friction
 * (Robot::inverse_dynamics_derivatives_rigid): τ of @p@actuator_forces_rigid; equal to
 * it when the robot has no friction. */
int @p@inverse_dynamics_derivatives_rigid(const @real@ x[6], const @real@ xd[6],
                                           const @real@ xdd[6], const @real@ w[6],
                                           @real@ tau[6], @real@ dtau_dx[36],
                                           @real@ dtau_dxd[36], @real@ dtau_dxdd[36],
                                           struct @p@error *err);

/* Forward dynamics: the accelerations ẍ (m/s², rad/s²) under the drives' forces tau (N)
 * and their derivatives ∂ẍ/∂x (1/s², per m or rad), ∂ẍ/∂ẋ (1/s) and ∂ẍ/∂τ
 * (m/(N·s²), rad/(N·s²)), the inverse of @p@inverse_dynamics_derivatives' map: with
 * @P@HAS_FRICTION, Robot::forward_dynamics_derivatives_with_friction (the sliders get
 * τ − c_v·q̇ − F_c·sign(q̇), q̇ = L·ẋ), else Robot::forward_dynamics_derivatives. ẍ
 * solves M·ẍ = Lᵀ·τ_net − (C·ẋ + G − Q_ext) by a Cholesky factorisation of M, and
 * ∂ẍ/∂x = −M⁻¹·∂r/∂x, ∂ẍ/∂ẋ = −M⁻¹·∂r/∂ẋ, ∂ẍ/∂τ = M⁻¹·Lᵀ through the same factors
 * (with friction ∂r gains Lᵀ·diag(c_v)·∂q̇/∂(x, ẋ)). Refuses, in this order: a
 * non-finite input (x, xd, tau, wrench), an unreachable leg, a mass matrix not
 * positive definite, a non-finite result. No stroke or orientation check, as in the
 * Rust API: a simulation may pass them. */
int @p@forward_dynamics_derivatives(const @real@ x[6], const @real@ xd[6], const @real@ tau[6],
                                     const @real@ w[6], @real@ xdd[6], @real@ dxdd_dx[36],
                                     @real@ dxdd_dxd[36], @real@ dxdd_dtau[36],
                                     struct @p@error *err);

/* @p@forward_dynamics_derivatives without the friction
 * (Robot::forward_dynamics_derivatives): tau is what the actuators apply to the sliders;
 * equal to it when the robot has no friction. */
int @p@forward_dynamics_derivatives_rigid(const @real@ x[6], const @real@ xd[6],
                                           const @real@ tau[6], const @real@ w[6],
                                           @real@ xdd[6], @real@ dxdd_dx[36],
                                           @real@ dxdd_dxd[36], @real@ dxdd_dtau[36],
                                           struct @p@error *err);
