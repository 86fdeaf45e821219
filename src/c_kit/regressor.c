
/*
 * The regressor (see the header): the C of pgk-generated/src/regressor.rs over the
 * generated @p@regressor_terms and the kit's checks and LU above.
 */

/* The first column of each group (pgk_params::standard::index). */
#define KIT_Y_PAYLOAD @index_payload@
#define KIT_Y_SLIDER @index_slider@
#define KIT_Y_ROTOR @index_rotor@
#define KIT_Y_ROD @index_rod@
#define KIT_Y_VISCOUS @index_viscous@
#define KIT_Y_COULOMB @index_coulomb@
#define KIT_Y_OFFSET @index_offset@
/* The generated wrench columns: the platform's ten (π's first ten), then the rods' six. */
#define KIT_Y_WRENCH 16

const char *const @p@standard_names[@P@N_STANDARD] = {
    @standard_names@
};

const char *const @p@standard_units[@P@N_STANDARD] = {
    @standard_units@
};

const KIT_REAL @p@robot_standard[@P@N_STANDARD] = {
    @robot_standard@
};

/* regressor.rs's sign: sign(0) = 0. */
static KIT_REAL @p@sign(KIT_REAL v)
{
    return v > 0 ? KIT_C(1.0) : v < 0 ? KIT_C(-1.0) : KIT_C(0.0);
}

/* Robot::regressor_into: the checks in its order, the solve, the entries. */
static int @p@regressor_entries(const KIT_REAL x[6], const KIT_REAL xd[6], const KIT_REAL xdd[6],
                                KIT_REAL y[6 * @P@N_STANDARD], struct @p@error *err)
{
    KIT_REAL q[6], qd[6], j[36], yw[6 * KIT_Y_WRENCH], ys[18], reach[6], jt[6][6];
    struct @p@lu f;
    int s;
    if ((s = @p@check_input("x", x, err)) || (s = @p@check_input("xd", xd, err)) ||
        (s = @p@check_input("xdd", xdd, err)))
        return s;
    if (@p@orientation_singular(x))
        return @p@refuse(err, @P@ORIENTATION_SINGULAR);
    @p@regressor_terms(x, xd, xdd, q, qd, j, yw, ys, reach);
    if ((s = @p@check_reach(reach, err)) || (s = @p@check_stroke(q, err)))
        return s;
    if (!@p@all_finite(qd, 6) || !@p@all_finite(j, 36) || !@p@all_finite(ys, 18))
        return @p@refuse(err, @P@NON_FINITE_RESULT);
    for (int i = 0; i < 6; ++i)
        for (int k = 0; k < 6; ++k)
            jt[i][k] = j[6 * k + i];
    if ((s = @p@checked_lu((const KIT_REAL(*)[6])jt, &f, err)))
        return s;
    for (int n = 0; n < 6 * @P@N_STANDARD; ++n)
        y[n] = 0;
    /* Jᵀ·Y_k = ∂W/∂π_k, column by column through the one factorisation. */
    for (int c = 0; c < KIT_Y_WRENCH; ++c) {
        KIT_REAL solved[6];
        int k = c < 10 ? c : KIT_Y_ROD + c - 10;
        @p@lu_solve(&f, yw + 6 * c, solved);
        if (!@p@all_finite(solved, 6))
            return @p@refuse(err, @P@NON_FINITE_RESULT);
        for (int r = 0; r < 6; ++r) {
            y[@P@N_STANDARD * r + k] = solved[r];
            if (c == 0)
                y[@P@N_STANDARD * r + KIT_Y_PAYLOAD] = solved[r];
        }
    }
    for (int i = 0; i < 6; ++i) {
        KIT_REAL *row = y + @P@N_STANDARD * i;
        row[KIT_Y_SLIDER + i] = ys[i];
        row[KIT_Y_ROTOR + i] = ys[6 + i];
        row[KIT_Y_ROD + i] += ys[12 + i];
        row[KIT_Y_VISCOUS + i] = qd[i];
        row[KIT_Y_COULOMB + i] = @p@sign(qd[i]);
        row[KIT_Y_OFFSET + i] = KIT_C(1.0);
    }
    /* Only the rods' sums with ys can still overflow. */
    for (int i = 0; i < 6; ++i)
        if (!isfinite(y[@P@N_STANDARD * i + KIT_Y_ROD + i]))
            return @p@refuse(err, @P@NON_FINITE_RESULT);
    return @P@OK;
}

int @p@regressor(const KIT_REAL x[6], const KIT_REAL xd[6], const KIT_REAL xdd[6],
                 KIT_REAL y[6 * @P@N_STANDARD], struct @p@error *err)
{
    int s = @p@regressor_entries(x, xd, xdd, y, err);
    if (s != @P@OK) {
        @p@fill_nan(y, 6 * @P@N_STANDARD);
        return s;
    }
    @p@refuse(err, @P@OK);
    return @P@OK;
}
