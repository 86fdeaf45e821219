
/*
 * The derivatives of the dynamics (see the header): the C of
 * pgk-generated/src/derivatives.rs, over the kit's checks, LU and Cholesky above.
 */

/* The generated @p@residual_derivatives' outputs. */
struct @p@raw {
    KIT_REAL r[6], dr_dx[36], dr_dxd[36], m[36], l[36], dqd_dx[36];
};

/* Leg i's numbers in leg 1's place, for the leg kernel (pgk-models' leg_elements order). */
static const KIT_REAL @p@leg_numbers[6][@n_leg@] = {
    @leg_numbers@
};

/* derivatives.rs's residual_raw: the residual's outputs in the generated pieces (the
 * platform's share, the one leg kernel run for each leg, the sums, the chain rule), its
 * reach and finiteness checked. */
static int @p@residual_raw(const KIT_REAL x[6], const KIT_REAL xd[6], const KIT_REAL xdd[6],
                           const KIT_REAL w[6], const KIT_REAL tau[6], struct @p@raw *o,
                           struct @p@error *err)
{
    KIT_REAL motion[15], rho[6], tw[6 * 18], twq[6 * 18], reach[6];
    KIT_REAL share[6], d[6 * 18], dqd[18], r[1];
    int s;
    @p@platform_twist_partials(x, xd, xdd, w, motion, rho, tw);
    for (int i = 0; i < 6; ++i) {
        @p@leg_twist_partials(@p@leg_numbers[i], x, xd, xdd, motion, &tau[i], share, d, dqd, r);
        reach[i] = r[0];
        for (int k = 0; k < 6; ++k)
            rho[k] += share[k];
        for (int k = 0; k < 6 * 18; ++k)
            tw[k] += d[k];
        for (int c = 0; c < 18; ++c)
            twq[6 * c + i] = dqd[c];
    }
    if ((s = @p@check_reach(reach, err)))
        return s;
    @p@pose_partials(x, xd, xdd, rho, tw, twq, o->r, o->dr_dx, o->dr_dxd, o->m, o->l, o->dqd_dx);
    if (!@p@all_finite(o->r, 6) || !@p@all_finite(o->dr_dx, 36) ||
        !@p@all_finite(o->dr_dxd, 36) || !@p@all_finite(o->m, 36) ||
        !@p@all_finite(o->l, 36) || !@p@all_finite(o->dqd_dx, 36))
        return @p@refuse(err, @P@NON_FINITE_RESULT);
    return @P@OK;
}

/* q̇ = L·ẋ (m/s), L row-major. */
static void @p@rates(const KIT_REAL l[36], const KIT_REAL xd[6], KIT_REAL qd[6])
{
    for (int i = 0; i < 6; ++i) {
        KIT_REAL s = 0;
        for (int j = 0; j < 6; ++j)
            s += l[6 * i + j] * xd[j];
        qd[i] = s;
    }
}

/* The first error of derivatives' outputs: `status` with every output NaN. */
static int @p@refused_outputs(int status, KIT_REAL v[6], KIT_REAL a[36], KIT_REAL b[36],
                              KIT_REAL c[36])
{
    @p@fill_nan(v, 6);
    @p@fill_nan(a, 36);
    @p@fill_nan(b, 36);
    @p@fill_nan(c, 36);
    return status;
}

int @p@residual_partials(const KIT_REAL x[6], const KIT_REAL xd[6], const KIT_REAL xdd[6],
                         const KIT_REAL w[6], const KIT_REAL tau[6], KIT_REAL r[6],
                         KIT_REAL dr_dx[36], KIT_REAL dr_dxd[36], KIT_REAL m[36],
                         KIT_REAL l[36], struct @p@error *err)
{
    struct @p@raw o;
    int s;
    if ((s = @p@check_input("x", x, err)) || (s = @p@check_input("xd", xd, err)) ||
        (s = @p@check_input("xdd", xdd, err)) || (s = @p@check_input("wrench", w, err)) ||
        (s = @p@check_input("tau", tau, err)) ||
        (s = @p@residual_raw(x, xd, xdd, w, tau, &o, err))) {
        @p@fill_nan(r, 6);
        @p@fill_nan(dr_dx, 36);
        @p@fill_nan(dr_dxd, 36);
        @p@fill_nan(m, 36);
        @p@fill_nan(l, 36);
        return s;
    }
    for (int i = 0; i < 6; ++i)
        r[i] = o.r[i];
    for (int k = 0; k < 36; ++k) {
        dr_dx[k] = o.dr_dx[k];
        dr_dxd[k] = o.dr_dxd[k];
        m[k] = o.m[k];
        l[k] = o.l[k];
    }
    @p@refuse(err, @P@OK);
    return @P@OK;
}

/* derivatives.rs's inverse_parts, plus the friction's step unless `rigid`. */
static int @p@inverse_derivatives(const KIT_REAL x[6], const KIT_REAL xd[6],
                                  const KIT_REAL xdd[6], const KIT_REAL w[6], KIT_REAL tau[6],
                                  KIT_REAL d_x[36], KIT_REAL d_xd[36], KIT_REAL d_xdd[36],
                                  struct @p@error *err, int rigid)
{
    KIT_REAL qd[6], t[6], lt[6][6], b[6][18], y[6][18];
    struct @p@raw o;
    struct @p@lu f;
    const KIT_REAL *from[3];
    KIT_REAL *to[3];
    /* τ as pgk_actuator_forces_rigid computes and checks it. */
    int s = @p@forces(x, xd, xdd, w, t, err, 1);
    if (s == @P@OK)
        s = @p@residual_raw(x, xd, xdd, w, t, &o, err);
    if (s == @P@OK) {
        for (int i = 0; i < 6; ++i)
            for (int k = 0; k < 6; ++k)
                lt[i][k] = o.l[6 * k + i];
        s = @p@checked_lu((const KIT_REAL(*)[6])lt, &f, err);
    }
    if (s != @P@OK)
        return @p@refused_outputs(s, tau, d_x, d_xd, d_xdd);
    /* ∂τ/∂(x, ẋ, ẍ) = L⁻ᵀ·∂r/∂(x, ẋ, ẍ): the 18 columns side by side, one pass. */
    from[0] = o.dr_dx;
    from[1] = o.dr_dxd;
    from[2] = o.m;
    to[0] = d_x;
    to[1] = d_xd;
    to[2] = d_xdd;
    for (int n = 0; n < 3; ++n)
        for (int k = 0; k < 6; ++k)
            for (int j = 0; j < 6; ++j)
                b[k][6 * n + j] = from[n][6 * k + j];
    @p@lu_solve_columns(&f, (const KIT_REAL(*)[18])b, y);
    for (int n = 0; n < 3; ++n)
        for (int i = 0; i < 6; ++i)
            for (int j = 0; j < 6; ++j)
                to[n][6 * i + j] = y[i][6 * n + j];
    if (!@p@all_finite(d_x, 36) || !@p@all_finite(d_xd, 36) || !@p@all_finite(d_xdd, 36))
        return @p@refused_outputs(@p@refuse(err, @P@NON_FINITE_RESULT), tau, d_x, d_xd, d_xdd);
#if @P@HAS_FRICTION
    if (!rigid) {
        /* τ gains c_v·q̇ + F_c·sign(q̇), ∂τ/∂x gains diag(c_v)·∂q̇/∂x, ∂τ/∂ẋ diag(c_v)·L. */
        KIT_REAL fr[6];
        @p@rates(o.l, xd, qd);
        @p@friction(qd, fr);
        for (int i = 0; i < 6; ++i) {
            KIT_REAL cv = @p@robot_limits.viscous[i];
            /* Robot::with_friction, as forces adds it: a leg without friction keeps its
             * force exactly. */
            if (cv != 0 || @p@robot_limits.coulomb[i] != 0)
                t[i] = t[i] + fr[i];
            for (int j = 0; j < 6; ++j) {
                d_x[6 * i + j] += cv * o.dqd_dx[6 * i + j];
                d_xd[6 * i + j] += cv * o.l[6 * i + j];
            }
        }
        if (!@p@all_finite(t, 6) || !@p@all_finite(d_x, 36) || !@p@all_finite(d_xd, 36))
            return @p@refused_outputs(@p@refuse(err, @P@NON_FINITE_RESULT), tau, d_x, d_xd,
                                      d_xdd);
    }
#else
    (void)rigid;
    (void)qd;
#endif
    for (int i = 0; i < 6; ++i)
        tau[i] = t[i];
    @p@refuse(err, @P@OK);
    return @P@OK;
}

int @p@inverse_dynamics_derivatives(const KIT_REAL x[6], const KIT_REAL xd[6],
                                     const KIT_REAL xdd[6], const KIT_REAL w[6],
                                     KIT_REAL tau[6], KIT_REAL dtau_dx[36],
                                     KIT_REAL dtau_dxd[36], KIT_REAL dtau_dxdd[36],
                                     struct @p@error *err)
{
    return @p@inverse_derivatives(x, xd, xdd, w, tau, dtau_dx, dtau_dxd, dtau_dxdd, err, 0);
}

int @p@inverse_dynamics_derivatives_rigid(const KIT_REAL x[6], const KIT_REAL xd[6],
                                           const KIT_REAL xdd[6], const KIT_REAL w[6],
                                           KIT_REAL tau[6], KIT_REAL dtau_dx[36],
                                           KIT_REAL dtau_dxd[36], KIT_REAL dtau_dxdd[36],
                                           struct @p@error *err)
{
    return @p@inverse_derivatives(x, xd, xdd, w, tau, dtau_dx, dtau_dxd, dtau_dxdd, err, 1);
}

/* derivatives.rs's cholesky_solve_columns: M⁻¹·B in place for 18 right-hand sides side by
 * side, from the lower triangle of c, the Cholesky factor of M: forward substitution, then
 * back substitution, each row by the reciprocal of its pivot, in the Rust's order. */
static void @p@cholesky_solve_columns(const KIT_REAL c[6][6], KIT_REAL b[6][18])
{
    for (int i = 0; i < 6; ++i) {
        KIT_REAL row[18];
        for (int n = 0; n < 18; ++n)
            row[n] = b[i][n];
        for (int k = 0; k < i; ++k) {
            KIT_REAL f = c[i][k];
            for (int n = 0; n < 18; ++n)
                row[n] -= f * b[k][n];
        }
        KIT_REAL inv = KIT_C(1.0) / c[i][i];
        for (int n = 0; n < 18; ++n)
            b[i][n] = row[n] * inv;
    }
    for (int i = 5; i >= 0; --i) {
        KIT_REAL row[18];
        for (int n = 0; n < 18; ++n)
            row[n] = b[i][n];
        for (int k = i + 1; k < 6; ++k) {
            KIT_REAL f = c[k][i];
            for (int n = 0; n < 18; ++n)
                row[n] -= f * b[k][n];
        }
        KIT_REAL inv = KIT_C(1.0) / c[i][i];
        for (int n = 0; n < 18; ++n)
            b[i][n] = row[n] * inv;
    }
}

/* derivatives.rs's forward_parts, with the friction unless `rigid`. */
static int @p@forward_derivatives(const KIT_REAL x[6], const KIT_REAL xd[6],
                                  const KIT_REAL tau[6], const KIT_REAL w[6], KIT_REAL xdd[6],
                                  KIT_REAL d_x[36], KIT_REAL d_xd[36], KIT_REAL d_tau[36],
                                  struct @p@error *err, int rigid)
{
    KIT_REAL m[36], l[36], lt[36], bias[6], reach[6], qd[6], net[6], rhs[6], c[6][6];
    KIT_REAL b[6][18];
    struct @p@raw o;
    int s;
    if ((s = @p@check_input("x", x, err)) || (s = @p@check_input("xd", xd, err)) ||
        (s = @p@check_input("tau", tau, err)) || (s = @p@check_input("wrench", w, err)))
        return @p@refused_outputs(s, xdd, d_x, d_xd, d_tau);
    @p@dynamics_terms(x, xd, w, m, l, bias, reach);
    if ((s = @p@check_reach(reach, err)))
        return @p@refused_outputs(s, xdd, d_x, d_xd, d_tau);
    @p@rates(l, xd, qd);
    /* The sliders' net force: the drives' less their friction. */
    for (int i = 0; i < 6; ++i)
        net[i] = tau[i];
#if @P@HAS_FRICTION
    if (!rigid) {
        KIT_REAL fr[6];
        @p@friction(qd, fr);
        for (int i = 0; i < 6; ++i)
            net[i] = tau[i] - fr[i];
    }
#endif
    /* M·ẍ = Lᵀ·net − bias, in Robot::forward_dynamics' operations. */
    for (int i = 0; i < 6; ++i)
        for (int k = 0; k < 6; ++k)
            lt[6 * i + k] = l[6 * k + i];
    for (int i = 0; i < 6; ++i) {
        KIT_REAL sum = 0;
        for (int k = 0; k < 6; ++k)
            sum += lt[6 * i + k] * net[k];
        rhs[i] = sum - bias[i];
    }
    for (int i = 0; i < 6; ++i)
        for (int k = 0; k < 6; ++k)
            c[i][k] = m[6 * i + k];
    if (!@p@cholesky(c))
        return @p@refused_outputs(@p@refuse(err, @P@MASS_NOT_POSITIVE_DEFINITE), xdd, d_x,
                                  d_xd, d_tau);
    @p@cholesky_solve_factored((const KIT_REAL(*)[6])c, rhs, xdd);
    if (!@p@all_finite(xdd, 6))
        return @p@refused_outputs(@p@refuse(err, @P@NON_FINITE_RESULT), xdd, d_x, d_xd,
                                  d_tau);
    if ((s = @p@residual_raw(x, xd, xdd, w, net, &o, err)))
        return @p@refused_outputs(s, xdd, d_x, d_xd, d_tau);
#if @P@HAS_FRICTION
    if (!rigid) {
        /* r = Q − Lᵀ·(τ − f(q̇)): ∂r/∂(x, ẋ) gain Lᵀ·diag(c_v)·∂q̇/∂(x, ẋ). */
        for (int i = 0; i < 6; ++i)
            for (int j = 0; j < 6; ++j) {
                KIT_REAL sx = 0, sv = 0;
                for (int k = 0; k < 6; ++k) {
                    KIT_REAL a = lt[6 * i + k] * @p@robot_limits.viscous[k];
                    sx += a * o.dqd_dx[6 * k + j];
                    sv += a * l[6 * k + j];
                }
                o.dr_dx[6 * i + j] += sx;
                o.dr_dxd[6 * i + j] += sv;
            }
    }
#else
    (void)rigid;
#endif
    /* The three right-hand sides side by side: one pass of the substitution. */
    for (int k = 0; k < 6; ++k)
        for (int j = 0; j < 6; ++j) {
            b[k][j] = o.dr_dx[6 * k + j];
            b[k][6 + j] = o.dr_dxd[6 * k + j];
            b[k][12 + j] = lt[6 * k + j];
        }
    @p@cholesky_solve_columns((const KIT_REAL(*)[6])c, b);
    for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j) {
            d_x[6 * i + j] = -b[i][j];
            d_xd[6 * i + j] = -b[i][6 + j];
            d_tau[6 * i + j] = b[i][12 + j];
        }
    if (!@p@all_finite(d_x, 36) || !@p@all_finite(d_xd, 36) || !@p@all_finite(d_tau, 36))
        return @p@refused_outputs(@p@refuse(err, @P@NON_FINITE_RESULT), xdd, d_x, d_xd,
                                  d_tau);
    @p@refuse(err, @P@OK);
    return @P@OK;
}

int @p@forward_dynamics_derivatives(const KIT_REAL x[6], const KIT_REAL xd[6],
                                     const KIT_REAL tau[6], const KIT_REAL w[6],
                                     KIT_REAL xdd[6], KIT_REAL dxdd_dx[36],
                                     KIT_REAL dxdd_dxd[36], KIT_REAL dxdd_dtau[36],
                                     struct @p@error *err)
{
    return @p@forward_derivatives(x, xd, tau, w, xdd, dxdd_dx, dxdd_dxd, dxdd_dtau, err, 0);
}

int @p@forward_dynamics_derivatives_rigid(const KIT_REAL x[6], const KIT_REAL xd[6],
                                           const KIT_REAL tau[6], const KIT_REAL w[6],
                                           KIT_REAL xdd[6], KIT_REAL dxdd_dx[36],
                                           KIT_REAL dxdd_dxd[36], KIT_REAL dxdd_dtau[36],
                                           struct @p@error *err)
{
    return @p@forward_derivatives(x, xd, tau, w, xdd, dxdd_dx, dxdd_dxd, dxdd_dtau, err, 1);
}
