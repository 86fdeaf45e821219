
/*
 * The regressor of the standard parameters (docs/model.md section 15), as the Rust API's
 * Robot::regressor (pgk-generated/src/regressor.rs): the actuator forces are linear in
 * the standard parameters π, τ = Y(x, ẋ, ẍ)·π, without an external wrench. Coordinates
 * as everywhere in this file: x the pose (m, rad), xd and xdd its rates and accelerations
 * (m/s, rad/s; m/s², rad/s²).
 */

/* Number of standard parameters: the platform's 10, the payload, and per leg the slider,
 * rotor and rod masses, viscous and Coulomb friction and a force offset. */
#define @P@N_STANDARD @n_standard@

/* The standard parameters' names, as `pgk identify` prints them ("m", "hx", …, "m_p",
 * "m_s1", …, "f_06"), and their units ("kg", "kg·m", "kg·m²", "N·s/m", "N"; UTF-8), in
 * the regressor's column order:
 *   0       m      the platform's mass (kg)
 *   1-3     hx hy hz  its first moment about P, oxyz (kg·m)
 *   4-9     Ixx Ixy Ixz Iyy Iyz Izz  its inertia tensor about P, oxyz (kg·m²)
 *   10      m_p    the payload's mass at P (kg)
 *   11-16   m_s1-6   the sliders' masses (kg)
 *   17-22   m_r1-6   the rotors' reflected masses (kg)
 *   23-28   m_rod1-6 the rods' masses (kg)
 *   29-34   c_v1-6   the viscous friction coefficients (N·s/m)
 *   35-40   F_c1-6   the Coulomb friction forces (N)
 *   41-46   f_01-6   the force offsets along the guides (N) */
extern const char *const @p@standard_names[@P@N_STANDARD];
extern const char *const @p@standard_units[@P@N_STANDARD];

/* This robot's π (pgk_params::standard::from_params of its file: the platform's mass at
 * o, its inertia moved to P, the masses, the friction; every offset zero), so that
 * Y·@p@robot_standard is @p@actuator_forces at w = 0. */
extern const @real@ @p@robot_standard[@P@N_STANDARD];

/* The regressor Y (6 × @P@N_STANDARD, ROW-MAJOR: y[@P@N_STANDARD*i + k] = ∂τ_i/∂π_k, in
 * N per unit of π_k, row i actuator i + 1, column k the standard parameter k above) at
 * the state (x, xd, xdd), so that τ = Y·π (N) is the actuator forces with the drives'
 * friction c_v,i·q̇_i + F_c,i·sign(q̇_i) and a force offset per leg: the platform's and
 * rods' columns J⁻ᵀ·∂W/∂π_k (+ ∂f_s/∂π_k) from the generated @p@regressor_terms, all
 * sixteen through one LU factorisation of Jᵀ (the kit's, as @p@actuator_forces'); the
 * payload's column the platform mass's; the sliders', rotors', friction and offset
 * columns diagonal: q̈_i + g·u_i,z, q̈_i, q̇_i, sign(q̇_i) (sign(0) = 0), 1. Refuses what
 * @p@actuator_forces refuses, in its order, with the same status and leg (a non-finite
 * x, xd, xdd; the orientation singularity; an unreachable leg; a stroke violation; a
 * non-finite term; a singular or ill-conditioned Jᵀ; a non-finite result). err may be
 * NULL; y is NaN when refused. No allocation, no global that changes. */
int @p@regressor(const @real@ x[6], const @real@ xd[6], const @real@ xdd[6],
                 @real@ y[6 * @P@N_STANDARD], struct @p@error *err);
