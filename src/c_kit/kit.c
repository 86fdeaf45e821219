/*
 * The controller's kit (see the header): hand-written, not derived, the C of the Rust
 * API's checks (pgk-generated/src/robot.rs), LU solve (lu.rs) and forward kinematics
 * (forward.rs), operation for operation where a decision depends on it.
 */

#define KIT_REAL @real@
#define KIT_C(v) @literal@
#define KIT_FABS @fabs@
#define KIT_SQRT @sqrt@
#define KIT_COS @cos@
#define KIT_SIN @sin@
#define KIT_FMAX @fmax@
#define KIT_RPY @rpy@
#define KIT_ORIENTATION_EPS KIT_C(@orientation_eps@)
#define KIT_STALLED KIT_C(@stalled@)
#define KIT_MAX_MULTIPLIER KIT_C(8.0)
#define KIT_MAX_GROWTH KIT_C(32.0)

const struct @p@limits @p@robot_limits = {
    @limits@
};

const struct @p@fk_options @p@fk_defaults = {KIT_C(@fk_tolerance@), 30, KIT_C(0.5)};

const char *@p@status_name(int status)
{
    switch (status) {
    case @P@OK: return "ok";
    case @P@NON_FINITE_INPUT: return "non-finite input";
    case @P@UNREACHABLE: return "unreachable";
    case @P@STROKE: return "stroke";
    case @P@SINGULAR: return "singular";
    case @P@ORIENTATION_SINGULAR: return "orientation singular";
    case @P@NON_FINITE_RESULT: return "non-finite result";
    case @P@NO_CONVERGENCE: return "no convergence";
    case @P@GUESS_UNREACHABLE: return "guess unreachable";
    case @P@ASSEMBLY_MODE: return "assembly mode";
    case @P@MASS_NOT_POSITIVE_DEFINITE: return "mass not positive definite";
    default: return "unknown";
    }
}

/* Sets *err (when not NULL) to `status` with every other field zero and returns it. */
static int @p@refuse(struct @p@error *err, enum @p@status status)
{
    if (err) {
        err->status = status;
        err->leg = 0;
        err->argument = 0;
        err->index = 0;
        err->value = 0;
        err->min = 0;
        err->max = 0;
        err->iterations = 0;
    }
    return (int)status;
}

static int @p@refuse_value(struct @p@error *err, enum @p@status status, int leg, KIT_REAL value)
{
    @p@refuse(err, status);
    if (err) {
        err->leg = leg;
        err->value = value;
    }
    return (int)status;
}

static void @p@fill_nan(KIT_REAL *v, int n)
{
    for (int i = 0; i < n; ++i)
        v[i] = (KIT_REAL)NAN;
}

static int @p@all_finite(const KIT_REAL *v, int n)
{
    for (int i = 0; i < n; ++i)
        if (!isfinite(v[i]))
            return 0;
    return 1;
}

/* The first non-finite element of argument `name` (Error::NonFinite). */
static int @p@check_input(const char *name, const KIT_REAL v[6], struct @p@error *err)
{
    for (int i = 0; i < 6; ++i)
        if (!isfinite(v[i])) {
            @p@refuse(err, @P@NON_FINITE_INPUT);
            if (err) {
                err->argument = name;
                err->index = i;
            }
            return @P@NON_FINITE_INPUT;
        }
    return @P@OK;
}

/* Robot::check_reach: the first leg with a NaN or negative margin. */
static int @p@check_reach(const KIT_REAL reach[6], struct @p@error *err)
{
    for (int i = 0; i < 6; ++i)
        if (isnan(reach[i]) || reach[i] < 0)
            return @p@refuse_value(err, @P@UNREACHABLE, i + 1, reach[i]);
    return @P@OK;
}

/* Robot::check_stroke. */
static int @p@check_stroke(const KIT_REAL q[6], struct @p@error *err)
{
    for (int i = 0; i < 6; ++i) {
        KIT_REAL lo = @p@robot_limits.stroke[i][0], hi = @p@robot_limits.stroke[i][1];
        if (!(lo <= q[i] && q[i] <= hi)) {
            @p@refuse_value(err, @P@STROKE, i + 1, q[i]);
            if (err) {
                err->min = lo;
                err->max = hi;
            }
            return @P@STROKE;
        }
    }
    return @P@OK;
}

/* Robot::orientation_singular, the range test first as there. */
static int @p@orientation_singular(const KIT_REAL x[6])
{
#if KIT_RPY
    return KIT_FABS(x[4]) > KIT_C(1.5) && KIT_FABS(KIT_COS(x[4])) < KIT_ORIENTATION_EPS;
#else
    KIT_REAL a = KIT_FABS(x[5]);
    return !(KIT_C(0.1) <= a && a <= KIT_C(3.0)) && KIT_FABS(KIT_SIN(x[5])) < KIT_ORIENTATION_EPS;
#endif
}

/* max(a, b) as lu.rs's `larger`: b only when b > a. */
static KIT_REAL @p@larger(KIT_REAL a, KIT_REAL b)
{
    return b > a ? b : a;
}

/* lu.rs's Lu: P·A = L·U, perm[i] the row of A that became row i, inv_diag = 1/U_ii. */
struct @p@lu {
    KIT_REAL lu[6][6];
    int perm[6];
    KIT_REAL inv_diag[6];
};

/* Lu::unpivoted: 1 when its multipliers and growth are accepted. */
static int @p@lu_unpivoted(const KIT_REAL a[6][6], struct @p@lu *f)
{
    KIT_REAL max_l[6] = {0, 0, 0, 0, 0, 0};
    for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j)
            f->lu[i][j] = a[i][j];
    for (int k = 0; k < 6; ++k) {
        KIT_REAL pivot[6];
        for (int j = 0; j < 6; ++j)
            pivot[j] = f->lu[k][j];
        KIT_REAL inv = KIT_C(1.0) / pivot[k];
        f->inv_diag[k] = inv;
        for (int i = k + 1; i < 6; ++i) {
            KIT_REAL m = f->lu[i][k] * inv;
            max_l[i] = @p@larger(max_l[i], KIT_FABS(m));
            f->lu[i][k] = m;
            for (int j = k + 1; j < 6; ++j)
                f->lu[i][j] -= m * pivot[j];
        }
    }
    KIT_REAL max_u[6] = {0, 0, 0, 0, 0, 0}, max_a[6] = {0, 0, 0, 0, 0, 0};
    for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j) {
            max_a[j] = @p@larger(max_a[j], KIT_FABS(a[i][j]));
            if (j >= i)
                max_u[j] = @p@larger(max_u[j], KIT_FABS(f->lu[i][j]));
        }
    KIT_REAL mu = 0, ma = 0, ml = 0;
    int finite = 1;
    for (int j = 0; j < 6; ++j) {
        mu = @p@larger(mu, max_u[j]);
        ma = @p@larger(ma, max_a[j]);
        ml = @p@larger(ml, max_l[j]);
        finite = finite && isfinite(f->inv_diag[j]);
    }
    if (!(finite && ml <= KIT_MAX_MULTIPLIER && mu <= KIT_MAX_GROWTH * ma))
        return 0;
    for (int i = 0; i < 6; ++i)
        f->perm[i] = i;
    return 1;
}

/* Lu::pivoted: 0 when a pivot is zero or not finite. */
static int @p@lu_pivoted(const KIT_REAL a[6][6], struct @p@lu *f)
{
    for (int i = 0; i < 6; ++i) {
        f->perm[i] = i;
        for (int j = 0; j < 6; ++j)
            f->lu[i][j] = a[i][j];
    }
    for (int k = 0; k < 6; ++k) {
        int p = k;
        for (int i = k + 1; i < 6; ++i)
            if (KIT_FABS(f->lu[i][k]) > KIT_FABS(f->lu[p][k]))
                p = i;
        if (f->lu[p][k] == 0 || !isfinite(f->lu[p][k]))
            return 0;
        for (int j = 0; j < 6; ++j) {
            KIT_REAL t = f->lu[k][j];
            f->lu[k][j] = f->lu[p][j];
            f->lu[p][j] = t;
        }
        int t = f->perm[k];
        f->perm[k] = f->perm[p];
        f->perm[p] = t;
        KIT_REAL inv = KIT_C(1.0) / f->lu[k][k];
        f->inv_diag[k] = inv;
        for (int i = k + 1; i < 6; ++i) {
            KIT_REAL m = f->lu[i][k] * inv;
            f->lu[i][k] = m;
            for (int j = k + 1; j < 6; ++j)
                f->lu[i][j] -= m * f->lu[k][j];
        }
    }
    return 1;
}

/* Lu::new. */
static int @p@lu_new(const KIT_REAL a[6][6], struct @p@lu *f)
{
    return @p@lu_unpivoted(a, f) || @p@lu_pivoted(a, f);
}

/* Lu::solve: y = A⁻¹·b. */
static void @p@lu_solve(const struct @p@lu *f, const KIT_REAL b[6], KIT_REAL y[6])
{
    for (int i = 0; i < 6; ++i) {
        KIT_REAL s = b[f->perm[i]];
        for (int j = 0; j < i; ++j)
            s -= f->lu[i][j] * y[j];
        y[i] = s;
    }
    for (int i = 5; i >= 0; --i) {
        KIT_REAL s = y[i];
        for (int j = i + 1; j < 6; ++j)
            s -= f->lu[i][j] * y[j];
        y[i] = s * f->inv_diag[i];
    }
}

/* Lu::solve_columns: Y = A⁻¹·B for 18 right-hand sides side by side (b[k][j]: row k of
 * column j), in one pass over the factors; each column by the operations of lu_solve in
 * its order, so each equals that column's lu_solve to the bit. */
static void @p@lu_solve_columns(const struct @p@lu *f, const KIT_REAL b[6][18],
                                KIT_REAL y[6][18])
{
    for (int i = 0; i < 6; ++i) {
        KIT_REAL s[18];
        for (int c = 0; c < 18; ++c)
            s[c] = b[f->perm[i]][c];
        for (int j = 0; j < i; ++j) {
            KIT_REAL l = f->lu[i][j];
            for (int c = 0; c < 18; ++c)
                s[c] -= l * y[j][c];
        }
        for (int c = 0; c < 18; ++c)
            y[i][c] = s[c];
    }
    for (int i = 5; i >= 0; --i) {
        KIT_REAL s[18];
        for (int c = 0; c < 18; ++c)
            s[c] = y[i][c];
        for (int j = i + 1; j < 6; ++j) {
            KIT_REAL u = f->lu[i][j];
            for (int c = 0; c < 18; ++c)
                s[c] -= u * y[j][c];
        }
        for (int c = 0; c < 18; ++c)
            y[i][c] = s[c] * f->inv_diag[i];
    }
}

/* Lu::solve_transposed: z = A⁻ᵀ·b. */
static void @p@lu_solve_transposed(const struct @p@lu *f, const KIT_REAL b[6], KIT_REAL z[6])
{
    KIT_REAL w[6];
    for (int i = 0; i < 6; ++i) {
        KIT_REAL s = b[i];
        for (int j = 0; j < i; ++j)
            s -= f->lu[j][i] * w[j];
        w[i] = s * f->inv_diag[i];
    }
    for (int i = 5; i >= 0; --i) {
        KIT_REAL s = w[i];
        for (int j = i + 1; j < 6; ++j)
            s -= f->lu[j][i] * w[j];
        w[i] = s;
    }
    for (int i = 0; i < 6; ++i)
        z[f->perm[i]] = w[i];
}

static KIT_REAL @p@sum_abs(const KIT_REAL v[6])
{
    KIT_REAL s = 0;
    for (int i = 0; i < 6; ++i)
        s += KIT_FABS(v[i]);
    return s;
}

/* Lu::inverse_norm1_estimate (Hager's method). */
static KIT_REAL @p@lu_inverse_norm1_estimate(const struct @p@lu *f)
{
    KIT_REAL start[6], y[6], z[6], sign[6], e[6];
    for (int i = 0; i < 6; ++i)
        start[i] = KIT_C(1.0) / KIT_C(6.0);
    @p@lu_solve(f, start, y);
    KIT_REAL est = @p@sum_abs(y);
    int last = -1;
    for (int it = 0; it < 4; ++it) {
        for (int i = 0; i < 6; ++i)
            sign[i] = y[i] >= 0 ? KIT_C(1.0) : KIT_C(-1.0);
        @p@lu_solve_transposed(f, sign, z);
        int j = 0;
        for (int i = 0; i < 6; ++i)
            if (KIT_FABS(z[i]) > KIT_FABS(z[j]))
                j = i;
        KIT_REAL ztx;
        if (last < 0) {
            KIT_REAL s = 0;
            for (int i = 0; i < 6; ++i)
                s += z[i];
            ztx = s / KIT_C(6.0);
        } else {
            ztx = z[last];
        }
        if (j == last || KIT_FABS(z[j]) <= ztx)
            break;
        last = j;
        for (int i = 0; i < 6; ++i)
            e[i] = 0;
        e[j] = 1;
        @p@lu_solve(f, e, y);
        KIT_REAL now = @p@sum_abs(y);
        if (now <= est)
            break;
        est = now;
    }
    return est;
}

/* Lu::inverse_norm1_bound (comparison matrices, Higham section 8.3). */
static KIT_REAL @p@lu_inverse_norm1_bound(const struct @p@lu *f)
{
    KIT_REAL zu[6], zl[6];
    for (int i = 0; i < 6; ++i) {
        KIT_REAL s = 1;
        for (int j = 0; j < i; ++j)
            s += KIT_FABS(f->lu[j][i]) * zu[j];
        zu[i] = s * KIT_FABS(f->inv_diag[i]);
    }
    for (int i = 5; i >= 0; --i) {
        KIT_REAL s = 1;
        for (int j = i + 1; j < 6; ++j)
            s += KIT_FABS(f->lu[j][i]) * zl[j];
        zl[i] = s;
    }
    KIT_REAL all = 0, mu = 0, ml = 0;
    for (int i = 0; i < 6; ++i)
        all += zu[i];
    for (int i = 0; i < 6; ++i)
        all += zl[i];
    for (int i = 0; i < 6; ++i) {
        mu = @p@larger(mu, zu[i]);
        ml = @p@larger(ml, zl[i]);
    }
    return isfinite(all) ? mu * ml : (KIT_REAL)INFINITY;
}

/* norm1: the largest column sum. */
static KIT_REAL @p@norm1(const KIT_REAL a[6][6])
{
    KIT_REAL n = 0;
    for (int j = 0; j < 6; ++j) {
        KIT_REAL s = 0;
        for (int i = 0; i < 6; ++i)
            s += KIT_FABS(a[i][j]);
        n = @p@larger(n, s);
    }
    return n;
}

/* robot.rs's checked_lu: the LU factors of a into *f, refusing a singular or
 * ill-conditioned a. */
static int @p@checked_lu(const KIT_REAL a[6][6], struct @p@lu *f, struct @p@error *err)
{
    if (!@p@lu_new(a, f))
        return @p@refuse_value(err, @P@SINGULAR, 0, (KIT_REAL)INFINITY);
    KIT_REAL norm = @p@norm1(a);
    KIT_REAL bound = norm * @p@lu_inverse_norm1_bound(f);
    if (!(bound <= @P@MAX_CONDITION)) {
        KIT_REAL condition = norm * @p@lu_inverse_norm1_estimate(f);
        if (isnan(condition) || condition > @P@MAX_CONDITION)
            return @p@refuse_value(err, @P@SINGULAR, 0, condition);
    }
    return @P@OK;
}

/* robot.rs's solve_rows: a·y = b, refusing a singular or ill-conditioned a. */
static int @p@solve_rows(const KIT_REAL a[6][6], const KIT_REAL b[6], KIT_REAL y[6],
                         struct @p@error *err)
{
    struct @p@lu f;
    int s = @p@checked_lu(a, &f, err);
    if (s != @P@OK)
        return s;
    @p@lu_solve(&f, b, y);
    if (!@p@all_finite(y, 6))
        return @p@refuse(err, @P@NON_FINITE_RESULT);
    return @P@OK;
}

void @p@friction(const KIT_REAL qd[6], KIT_REAL f[6])
{
    for (int i = 0; i < 6; ++i) {
        KIT_REAL cv = @p@robot_limits.viscous[i], fc = @p@robot_limits.coulomb[i];
        KIT_REAL sign = qd[i] > 0 ? KIT_C(1.0) : qd[i] < 0 ? KIT_C(-1.0) : KIT_C(0.0);
        f[i] = (cv != 0 || fc != 0) ? cv * qd[i] + fc * sign : KIT_C(0.0);
    }
}

int @p@check_state(const KIT_REAL x[6], const KIT_REAL xd[6], KIT_REAL q[6], KIT_REAL qd[6],
                   struct @p@error *err)
{
    KIT_REAL pos[6], vel[6], reach[6];
    int s = @p@check_input("x", x, err);
    if (s == @P@OK) {
        @p@actuator_positions(x, pos, reach);
        s = @p@check_reach(reach, err);
    }
    if (s == @P@OK)
        s = @p@check_stroke(pos, err);
    if (s == @P@OK && !@p@all_finite(pos, 6))
        s = @p@refuse(err, @P@NON_FINITE_RESULT);
    if (s == @P@OK)
        s = @p@check_input("xd", xd, err);
    if (s == @P@OK) {
        @p@actuator_velocities(x, xd, vel, reach);
        s = @p@check_reach(reach, err);
    }
    if (s == @P@OK && !@p@all_finite(vel, 6))
        s = @p@refuse(err, @P@NON_FINITE_RESULT);
    if (s != @P@OK) {
        @p@fill_nan(pos, 6);
        @p@fill_nan(vel, 6);
    } else {
        @p@refuse(err, @P@OK);
    }
    for (int i = 0; i < 6; ++i) {
        if (q)
            q[i] = pos[i];
        if (qd)
            qd[i] = vel[i];
    }
    return s;
}

/* Robot::twist_forces (and twist_forces_and_rates with friction): the checks and the
 * solve, τ − f_s into rods, f_s into fs, q̇ into qd (NaN without friction); j the twist
 * Jacobian (row-major) when not NULL. */
static int @p@twist_forces(const KIT_REAL x[6], const KIT_REAL xd[6], const KIT_REAL xdd[6],
                           const KIT_REAL w[6], KIT_REAL rods[6], KIT_REAL fs[6],
                           KIT_REAL qd[6], struct @p@error *err)
{
    KIT_REAL q[6], j[36], pw[6], reach[6], jt[6][6];
    int s;
    if ((s = @p@check_input("x", x, err)) || (s = @p@check_input("xd", xd, err)) ||
        (s = @p@check_input("xdd", xdd, err)) || (s = @p@check_input("wrench", w, err)))
        return s;
    if (@p@orientation_singular(x))
        return @p@refuse(err, @P@ORIENTATION_SINGULAR);
#if @P@HAS_FRICTION
    {
        KIT_REAL qdd[6], r[9], sj[18];
        @p@simulation_terms(x, xd, xdd, w, q, qd, qdd, j, pw, fs, r, sj, reach);
    }
#else
    @p@inverse_dynamics(x, xd, xdd, w, q, j, pw, fs, reach);
    @p@fill_nan(qd, 6);
#endif
    if ((s = @p@check_reach(reach, err)) || (s = @p@check_stroke(q, err)))
        return s;
    if (!@p@all_finite(j, 36) || !@p@all_finite(pw, 6) || !@p@all_finite(fs, 6))
        return @p@refuse(err, @P@NON_FINITE_RESULT);
    for (int i = 0; i < 6; ++i)
        for (int k = 0; k < 6; ++k)
            jt[i][k] = j[6 * k + i];
    return @p@solve_rows((const KIT_REAL(*)[6])jt, pw, rods, err);
}

/* The rigid forces (rigid = 1) or the forces with friction. */
static int @p@forces(const KIT_REAL x[6], const KIT_REAL xd[6], const KIT_REAL xdd[6],
                     const KIT_REAL w[6], KIT_REAL tau[6], struct @p@error *err, int rigid)
{
    KIT_REAL rods[6], fs[6], qd[6], t[6];
    int s = @p@twist_forces(x, xd, xdd, w, rods, fs, qd, err);
    if (s == @P@OK) {
        for (int i = 0; i < 6; ++i)
            t[i] = rods[i] + fs[i];
        if (!@p@all_finite(t, 6))
            s = @p@refuse(err, @P@NON_FINITE_RESULT);
    }
#if @P@HAS_FRICTION
    if (s == @P@OK && !rigid) {
        KIT_REAL f[6];
        if (!@p@all_finite(qd, 6)) {
            s = @p@refuse(err, @P@NON_FINITE_RESULT);
        } else {
            /* Robot::with_friction: a leg without friction keeps its force exactly. */
            @p@friction(qd, f);
            for (int i = 0; i < 6; ++i)
                if (@p@robot_limits.viscous[i] != 0 || @p@robot_limits.coulomb[i] != 0)
                    t[i] = t[i] + f[i];
            if (!@p@all_finite(t, 6))
                s = @p@refuse(err, @P@NON_FINITE_RESULT);
        }
    }
#else
    (void)rigid;
#endif
    if (s != @P@OK) {
        @p@fill_nan(tau, 6);
        return s;
    }
    @p@refuse(err, @P@OK);
    for (int i = 0; i < 6; ++i)
        tau[i] = t[i];
    return @P@OK;
}

int @p@actuator_forces(const KIT_REAL x[6], const KIT_REAL xd[6], const KIT_REAL xdd[6],
                       const KIT_REAL w[6], KIT_REAL tau[6], struct @p@error *err)
{
    return @p@forces(x, xd, xdd, w, tau, err, 0);
}

int @p@actuator_forces_rigid(const KIT_REAL x[6], const KIT_REAL xd[6], const KIT_REAL xdd[6],
                             const KIT_REAL w[6], KIT_REAL tau[6], struct @p@error *err)
{
    return @p@forces(x, xd, xdd, w, tau, err, 1);
}

/* nalgebra's amax: the largest magnitude, NaN elements skipped (f64::max). */
static KIT_REAL @p@amax(const KIT_REAL v[6])
{
    KIT_REAL m = KIT_FABS(v[0]);
    for (int i = 1; i < 6; ++i)
        m = KIT_FMAX(m, KIT_FABS(v[i]));
    return m;
}

/* forward.rs's platform_normal_z: R₂₂, negative when upside down. */
static KIT_REAL @p@normal_z(const KIT_REAL x[6])
{
#if KIT_RPY
    return KIT_COS(x[4]) * KIT_COS(x[3]);
#else
    return KIT_COS(x[5]);
#endif
}

/* Cholesky of the symmetric a (lower part read) in place, as nalgebra's: a's lower
 * triangle becomes the factor; 0 where a pivot is not positive. */
static int @p@cholesky(KIT_REAL a[6][6])
{
    for (int j = 0; j < 6; ++j) {
        for (int k = 0; k < j; ++k) {
            KIT_REAL factor = a[j][k];
            for (int i = j; i < 6; ++i)
                a[i][j] -= factor * a[i][k];
        }
        KIT_REAL d = a[j][j];
        if (!(d > 0))
            return 0;
        KIT_REAL r = KIT_SQRT(d);
        a[j][j] = r;
        for (int i = j + 1; i < 6; ++i)
            a[i][j] /= r;
    }
    return 1;
}

/* The solve of a·y = b with the Cholesky factor of @p@cholesky, as nalgebra's. */
static void @p@cholesky_solve_factored(const KIT_REAL a[6][6], const KIT_REAL b[6], KIT_REAL y[6])
{
    for (int i = 0; i < 6; ++i)
        y[i] = b[i];
    for (int i = 0; i < 6; ++i) {
        y[i] /= a[i][i];
        for (int k = i + 1; k < 6; ++k)
            y[k] -= a[k][i] * y[i];
    }
    for (int i = 5; i >= 0; --i) {
        KIT_REAL s = y[i];
        for (int k = i + 1; k < 6; ++k)
            s -= a[k][i] * y[k];
        y[i] = s / a[i][i];
    }
}

/* Cholesky of a (overwritten) and the solve of a·y = b; 0 where a pivot is not
 * positive. */
static int @p@cholesky_solve(KIT_REAL a[6][6], const KIT_REAL b[6], KIT_REAL y[6])
{
    if (!@p@cholesky(a))
        return 0;
    @p@cholesky_solve_factored((const KIT_REAL(*)[6])a, b, y);
    return 1;
}

/* forward.rs's refined: one more Newton step from x (within the tolerance, L = l and
 * r = target − q there, *residual its residual), kept (x, l, *residual updated) when
 * every leg reaches the new pose and its residual is no larger. */
static void @p@refined(const KIT_REAL target[6], KIT_REAL x[6], KIT_REAL l[6][6],
                       const KIT_REAL r[6], KIT_REAL *residual)
{
    KIT_REAL step[6], xs[6], qx[6], lx[36], reach[6], d[6];
    if (@p@solve_rows((const KIT_REAL(*)[6])l, r, step, 0) != @P@OK)
        return;
    for (int k = 0; k < 6; ++k)
        xs[k] = x[k] + step[k];
    @p@kinematics(xs, qx, lx, reach);
    for (int i = 0; i < 6; ++i) {
        if (isnan(reach[i]) || reach[i] < 0)
            return;
        d[i] = target[i] - qx[i];
    }
    KIT_REAL now = @p@amax(d);
    if (!(now <= *residual))
        return;
    *residual = now;
    for (int k = 0; k < 6; ++k)
        x[k] = xs[k];
    for (int i = 0; i < 6; ++i)
        for (int k = 0; k < 6; ++k)
            l[i][k] = lx[6 * i + k];
}

/* forward.rs's newton: the pose with actuator positions target, from x (updated), and L
 * there (rows). Returns a status; *iterations and *residual as FkSolution's. */
static int @p@newton(const KIT_REAL target[6], KIT_REAL x[6], const struct @p@fk_options *o,
                     KIT_REAL l_out[6][6], int *iterations, KIT_REAL *residual_out,
                     struct @p@error *err)
{
    KIT_REAL residual = (KIT_REAL)INFINITY, best = (KIT_REAL)INFINITY;
    KIT_REAL best_l[6][6] = {{0}};
    int its = 0;
    for (int it = 0; it <= o->max_iterations; ++it) {
        KIT_REAL qx[6], l[36], reach[6], r[6], lr[6][6], step[6];
        its = it;
        @p@kinematics(x, qx, l, reach);
        int unreachable = 0;
        for (int i = 0; i < 6; ++i)
            unreachable = unreachable || isnan(reach[i]) || reach[i] < 0;
        for (int i = 0; i < 6; ++i)
            r[i] = target[i] - qx[i];
        for (int i = 0; i < 6; ++i)
            for (int k = 0; k < 6; ++k)
                lr[i][k] = l[6 * i + k];
        KIT_REAL prev = residual;
        residual = unreachable ? (KIT_REAL)INFINITY : @p@amax(r);
        if (residual < best) {
            best = residual;
            for (int i = 0; i < 6; ++i)
                for (int k = 0; k < 6; ++k)
                    best_l[i][k] = lr[i][k];
        }
        if (residual <= o->tolerance) {
            *iterations = it;
            @p@refined(target, x, lr, r, &residual);
            *residual_out = residual;
            for (int i = 0; i < 6; ++i)
                for (int k = 0; k < 6; ++k)
                    l_out[i][k] = lr[i][k];
            return @P@OK;
        }
        int diverging = isnan(residual) || residual >= KIT_C(10.0) * KIT_FMAX(prev, KIT_C(1e-3));
        if (it == o->max_iterations || unreachable || diverging)
            break;
        if (@p@solve_rows((const KIT_REAL(*)[6])lr, r, step, 0) != @P@OK) {
            /* Damped least squares near singularities. */
            KIT_REAL a[6][6], b[6], trace = 0;
            for (int i = 0; i < 6; ++i)
                for (int k = 0; k < 6; ++k) {
                    KIT_REAL s = 0;
                    for (int m = 0; m < 6; ++m)
                        s += lr[m][i] * lr[m][k];
                    a[i][k] = s;
                }
            for (int i = 0; i < 6; ++i)
                trace += a[i][i];
            KIT_REAL mu2 = KIT_C(1e-6) * trace / KIT_C(6.0);
            for (int i = 0; i < 6; ++i) {
                KIT_REAL s = 0;
                for (int m = 0; m < 6; ++m)
                    s += lr[m][i] * r[m];
                b[i] = s;
                a[i][i] += mu2;
            }
            if (!@p@cholesky_solve(a, b, step))
                break;
        }
        for (int k = 0; k < 6; ++k)
            x[k] += step[k];
    }
    if (best <= KIT_STALLED) {
        KIT_REAL zero[6] = {0, 0, 0, 0, 0, 0}, y[6];
        struct @p@error e;
        if (@p@solve_rows((const KIT_REAL(*)[6])best_l, zero, y, &e) == @P@SINGULAR)
            return @p@refuse_value(err, @P@SINGULAR, 0, e.value);
    }
    @p@refuse_value(err, @P@NO_CONVERGENCE, 0, best);
    if (err)
        err->iterations = its;
    return @P@NO_CONVERGENCE;
}

/* forward.rs's transposed_twist_condition_bound: an upper bound on cond₁(Jᵀ) from L. */
static KIT_REAL @p@twist_condition_bound(const KIT_REAL pose[6], const KIT_REAL l[6][6],
                                         KIT_REAL inverse_bound)
{
    KIT_REAL h[9], c[3][3];
    @p@angular_velocity_matrix(pose, h);
    if (!@p@all_finite(h, 9))
        return (KIT_REAL)INFINITY;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            int i1 = (i + 1) % 3, i2 = (i + 2) % 3, j1 = (j + 1) % 3, j2 = (j + 2) % 3;
            c[i][j] = h[3 * j1 + i1] * h[3 * j2 + i2] - h[3 * j1 + i2] * h[3 * j2 + i1];
        }
    KIT_REAL det = h[0] * c[0][0] + h[1] * c[1][0] + h[2] * c[2][0];
    /* The largest row sums, NaN if any element is. */
    KIT_REAL h_norm = 0, h_inv_norm = 0, l_norm = 0;
    for (int i = 0; i < 3; ++i) {
        KIT_REAL s = 0, t = 0;
        for (int j = 0; j < 3; ++j) {
            s += KIT_FABS(h[3 * i + j]);
            t += KIT_FABS(c[i][j] / det);
        }
        h_norm = (isnan(h_norm) || isnan(s)) ? (KIT_REAL)NAN : KIT_FMAX(h_norm, s);
        h_inv_norm = (isnan(h_inv_norm) || isnan(t)) ? (KIT_REAL)NAN : KIT_FMAX(h_inv_norm, t);
    }
    for (int i = 0; i < 6; ++i) {
        KIT_REAL s = 0;
        for (int j = 0; j < 6; ++j)
            s += KIT_FABS(l[i][j]);
        l_norm = (isnan(l_norm) || isnan(s)) ? (KIT_REAL)NAN : KIT_FMAX(l_norm, s);
    }
    KIT_REAL bound = l_norm * KIT_FMAX(h_inv_norm, KIT_C(1.0)) * KIT_FMAX(h_norm, KIT_C(1.0)) *
                     KIT_C(6.0) * inverse_bound;
    if (det != 0 && isfinite(h_norm) && isfinite(h_inv_norm) && isfinite(l_norm) &&
        isfinite(bound))
        return bound;
    return (KIT_REAL)INFINITY;
}

/* forward.rs's unique: the pose determined by q (orientation, L and Jᵀ conditioned). */
static int @p@unique(const KIT_REAL x[6], const KIT_REAL l[6][6], struct @p@error *err)
{
    struct @p@lu f;
    if (@p@orientation_singular(x))
        return @p@refuse(err, @P@ORIENTATION_SINGULAR);
    if (!@p@lu_new(l, &f))
        return @p@refuse_value(err, @P@SINGULAR, 0, (KIT_REAL)INFINITY);
    KIT_REAL norm = @p@norm1(l), inverse_bound = @p@lu_inverse_norm1_bound(&f);
    if (!(norm * inverse_bound <= @P@MAX_CONDITION)) {
        KIT_REAL condition = norm * @p@lu_inverse_norm1_estimate(&f);
        if (isnan(condition) || condition > @P@MAX_CONDITION)
            return @p@refuse_value(err, @P@SINGULAR, 0, condition);
    }
    if (KIT_C(2.0) * @p@twist_condition_bound(x, l, inverse_bound) <= @P@MAX_CONDITION)
        return @P@OK;
    /* Robot::twist_jacobian, then the solve of Jᵀ. */
    {
        KIT_REAL zero[6] = {0, 0, 0, 0, 0, 0}, q[6], j[36], pw[6], fs[6], reach[6], jt[6][6], y[6];
        int s;
        @p@inverse_dynamics(x, zero, zero, zero, q, j, pw, fs, reach);
        if ((s = @p@check_reach(reach, err)))
            return s;
        if (!@p@all_finite(j, 36))
            return @p@refuse(err, @P@NON_FINITE_RESULT);
        for (int i = 0; i < 6; ++i)
            for (int k = 0; k < 6; ++k)
                jt[i][k] = j[6 * k + i];
        return @p@solve_rows((const KIT_REAL(*)[6])jt, zero, y, err);
    }
}

/* forward.rs's same_mode: near the guess and upright. */
static int @p@same_mode(const KIT_REAL x[6], const KIT_REAL guess[6], const struct @p@fk_options *o)
{
    KIT_REAL d[6];
    for (int i = 0; i < 6; ++i)
        d[i] = x[i] - guess[i];
    return @p@amax(d) <= o->max_distance && @p@normal_z(x) > 0;
}

/* Robot::forward_kinematics, without the output's bookkeeping. */
static int @p@fk(const KIT_REAL q[6], const KIT_REAL guess[6], KIT_REAL x[6],
                 const struct @p@fk_options *o, int *iterations, KIT_REAL *residual,
                 struct @p@error *err)
{
    KIT_REAL l[6][6], q0[6], l0[36], reach[6];
    struct @p@error first;
    int s;
    if ((s = @p@check_input("q", q, err)) || (s = @p@check_input("guess", guess, err)) ||
        (s = @p@check_stroke(q, err)))
        return s;
    for (int i = 0; i < 6; ++i)
        x[i] = guess[i];
    s = @p@newton(q, x, o, l, iterations, residual, &first);
    if (s == @P@OK) {
        if (@p@same_mode(x, guess, o))
            return @p@unique(x, (const KIT_REAL(*)[6])l, err);
        KIT_REAL d[6];
        for (int i = 0; i < 6; ++i)
            d[i] = x[i] - guess[i];
        @p@refuse_value(&first, @P@ASSEMBLY_MODE, 0, @p@amax(d));
    }
    @p@kinematics(guess, q0, l0, reach);
    for (int i = 0; i < 6; ++i)
        if (isnan(reach[i]) || reach[i] < 0)
            return @p@refuse_value(err, @P@GUESS_UNREACHABLE, i + 1, 0);
    int total = 0;
    static const int steps_of[3] = {4, 16, 64};
    for (int n = 0; n < 3; ++n) {
        int steps = steps_of[n], ok = 1;
        for (int i = 0; i < 6; ++i)
            x[i] = guess[i];
        for (int k = 1; k <= steps; ++k) {
            KIT_REAL fr = (KIT_REAL)k / (KIT_REAL)steps, qk[6], lk[6][6], rk;
            int ik;
            for (int i = 0; i < 6; ++i)
                qk[i] = q0[i] + fr * (q[i] - q0[i]);
            KIT_REAL xs[6];
            for (int i = 0; i < 6; ++i)
                xs[i] = x[i];
            if (@p@newton(qk, xs, o, lk, &ik, &rk, 0) != @P@OK) {
                ok = 0;
                break;
            }
            total += ik;
            for (int i = 0; i < 6; ++i)
                x[i] = xs[i];
        }
        if (ok && @p@normal_z(x) > 0) {
            if ((s = @p@newton(q, x, o, l, iterations, residual, err)))
                return s;
            *iterations += total;
            return @p@unique(x, (const KIT_REAL(*)[6])l, err);
        }
    }
    if (err)
        *err = first;
    return (int)first.status;
}

int @p@forward_kinematics(const KIT_REAL q[6], const KIT_REAL guess[6], KIT_REAL x[6],
                          const struct @p@fk_options *opt, struct @p@fk_result *res)
{
    int iterations = 0;
    KIT_REAL residual = (KIT_REAL)INFINITY;
    struct @p@error e;
    const struct @p@fk_options *o = opt ? opt : &@p@fk_defaults;
    int s = @p@fk(q, guess, x, o, &iterations, &residual, &e);
    if (s != @P@OK)
        @p@fill_nan(x, 6);
    else
        @p@refuse(&e, @P@OK);
    if (res) {
        res->iterations = s == @P@OK ? iterations : 0;
        res->residual = s == @P@OK ? residual : (KIT_REAL)NAN;
        res->error = e;
    }
    return s;
}
