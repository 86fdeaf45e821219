/*
 * The controller's kit: checked calls over the functions above, the C counterparts of
 * the Rust API's (pgk_generated::Robot) checks, solve and Newton iteration, with the
 * same decisions, thresholds and errors (docs/codegen.md, "The controller's kit"). Every
 * one is re-entrant: no allocation, no global that changes, all state on the caller's
 * stack. Each returns 0 (@P@OK) or an enum @p@status, never a NaN with status 0; where
 * `err` is not NULL it says why, with the leg where there is one.
 */

/* Why a checked call refused (0: it did not). */
enum @p@status {
    @P@OK = 0,
    /* An input is NaN or infinite: err->argument ("x", "xd", "xdd", "wrench", "tau",
     * "q", "guess") and err->index (its element, 0-5). */
    @P@NON_FINITE_INPUT = 1,
    /* Leg err->leg cannot reach the pose: err->value = b² − c < 0 (m², docs/model.md
     * section 2). */
    @P@UNREACHABLE = 2,
    /* Actuator err->leg would leave its stroke: err->value = q (m) outside
     * [err->min, err->max] (m). */
    @P@STROKE = 3,
    /* The matrix solved (Jᵀ for the forces, Lᵀ for their derivatives, L = ∂q/∂x in
     * forward kinematics) is singular or its 1-norm condition estimate err->value exceeds @P@MAX_CONDITION (INFINITY when
     * exactly singular). */
    @P@SINGULAR = 4,
    /* The orientation is on the convention's singularity (rpy: cos a2 = 0; zxz:
     * sin a3 = 0), where angle rates do not determine the motion. */
    @P@ORIENTATION_SINGULAR = 5,
    /* Finite inputs gave a non-finite result (overflow). */
    @P@NON_FINITE_RESULT = 6,
    /* Forward kinematics found no pose in the guess's assembly mode: err->iterations,
     * err->value = the smallest residual max_i |q_i(x) − q_i| reached (m; INFINITY when
     * no iterate was reachable by every leg). */
    @P@NO_CONVERGENCE = 7,
    /* Forward kinematics' guess is unreachable by actuator err->leg. */
    @P@GUESS_UNREACHABLE = 8,
    /* Forward kinematics found q only in another assembly mode: err->value = its
     * distance from the guess (m and rad, max norm). */
    @P@ASSEMBLY_MODE = 9,
    /* The mass matrix M is not positive definite (at a convention's singularity), so
     * forward dynamics cannot solve M·ẍ = … for ẍ. */
    @P@MASS_NOT_POSITIVE_DEFINITE = 10
};

/* What a refused call says. Fields a status does not name are 0 (argument NULL). */
struct @p@error {
    enum @p@status status;
    /* 1-6 for @P@UNREACHABLE, @P@STROKE, @P@GUESS_UNREACHABLE; 0 otherwise. */
    int leg;
    /* @P@NON_FINITE_INPUT: the argument's name (a string literal) and the element. */
    const char *argument;
    int index;
    /* See each status. */
    @real@ value;
    /* @P@STROKE: the stroke (m). */
    @real@ min;
    @real@ max;
    /* @P@NO_CONVERGENCE: the iterations made. */
    int iterations;
};

/* The status's name ("ok", "unreachable", …), a string literal; "unknown" for others. */
const char *@p@status_name(int status);

/* Largest 1-norm condition estimate of the matrix a checked call solves for which it
 * answers (the Rust API's MAX_CONDITION@kind_note@). */
#define @P@MAX_CONDITION @max_condition@

/* The robot's limits, from its file: the stroke [min, max] of each actuator (m), its
 * force capacity Q_max (N), and the drive's friction, viscous c_v (N·s/m) and Coulomb
 * F_c (N), zero without a [drive] table. Index i is leg i + 1. */
struct @p@limits {
    @real@ stroke[6][2];
    @real@ max_force[6];
    @real@ viscous[6];
    @real@ coulomb[6];
};

/* This robot's limits. */
extern const struct @p@limits @p@robot_limits;

/* Whether some leg's drive has friction (c_v or F_c nonzero): then @p@actuator_forces
 * includes it. @has_friction_note@ */
#define @P@HAS_FRICTION @has_friction@

/* The drives' friction f_i = c_v,i·q̇_i + F_c,i·sign(q̇_i) (N, sign(0) = 0) at actuator
 * velocities qd (m/s), exactly 0 for a leg without friction. Unchecked. */
void @p@friction(const @real@ qd[6], @real@ f[6]);

/* The checks of a state a controller is in, as the Rust API's actuator_positions then
 * actuator_velocities: x and xd finite, every leg reaching the pose, every actuator
 * within its stroke, q and q̇ finite. Writes q (m) and q̇ (m/s) where not NULL (NaN when
 * refused). */
int @p@check_state(const @real@ x[6], const @real@ xd[6], @real@ q[6], @real@ qd[6],
                   struct @p@error *err);

/* The actuator forces τ (N, along each guide) of Robot::actuator_forces: the rigid-body
 * τ = L⁻ᵀ·Q = J⁻ᵀ·(W − W_ext) + f_s from @p@@terms_function@ and the LU solve of Jᵀ
 * (the Rust API's: unpivoted where its multipliers and growth allow, else partial
 * pivoting; the condition estimate against @P@MAX_CONDITION), plus the drives' friction
 * at the actuators' q̇ when @P@HAS_FRICTION (as `pgk simulate` and `pgk eval` report it).
 * x the pose, xd, xdd its rates, w the wrench (F, N) at P in OXYZ (N, N·m). Refuses, in
 * this order: a non-finite input, the orientation singularity, an unreachable leg, a
 * stroke violation, a non-finite term, a singular or ill-conditioned Jᵀ, a non-finite
 * result. err may be NULL; tau is NaN when refused. */
int @p@actuator_forces(const @real@ x[6], const @real@ xd[6], const @real@ xdd[6],
                       const @real@ w[6], @real@ tau[6], struct @p@error *err);

/* @p@actuator_forces without the friction (Robot::actuator_forces_rigid): the same
 * checks; equal to it when the robot has no friction. */
int @p@actuator_forces_rigid(const @real@ x[6], const @real@ xd[6], const @real@ xdd[6],
                             const @real@ w[6], @real@ tau[6], struct @p@error *err);

/* Options of @p@forward_kinematics. */
struct @p@fk_options {
    /* Convergence: max_i |q_i(x) − q_i| <= tolerance (m). */
    @real@ tolerance;
    /* Newton iterations before giving up. */
    int max_iterations;
    /* Largest accepted distance of the solution from the guess (max norm, m and rad). */
    @real@ max_distance;
};

/* The defaults (Rust's FkOptions::default()@kind_note@): @fk_defaults_text@. */
extern const struct @p@fk_options @p@fk_defaults;

/* What @p@forward_kinematics reports besides the pose. */
struct @p@fk_result {
    /* Newton iterations used (all steps of a continuation counted). */
    int iterations;
    /* max_i |q_i(x) − q_i| at the solution (m). */
    @real@ residual;
    /* Why it was refused (status @P@OK when it was not). */
    struct @p@error error;
};

/* Forward kinematics of Robot::forward_kinematics: the pose x whose actuator positions
 * are q (m), in the assembly mode of guess (the previous pose in a control loop). Newton
 * from the guess (each step solves L·Δx = q − q(x) with the checked LU, damped least
 * squares where L is ill-conditioned); when that fails or lands farther than
 * max_distance from the guess, continuation: q moved from the guess's to the target in
 * 4, 16, then 64 steps; once within the tolerance, one more Newton step (kept when it
 * does not increase the residual) takes the pose to within rounding of the root. Refuses a non-finite input, positions outside the strokes, an
 * unreachable guess, another assembly mode, no convergence, and a pose q does not
 * determine (the orientation singularity; L or Jᵀ with a condition estimate above
 * @P@MAX_CONDITION), so every pose returned is one @p@actuator_forces answers at.
 * opt NULL: @p@fk_defaults; res may be NULL. x is NaN when refused. */
int @p@forward_kinematics(const @real@ q[6], const @real@ guess[6], @real@ x[6],
                          const struct @p@fk_options *opt, struct @p@fk_result *res);

