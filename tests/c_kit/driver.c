/* The C side of tests/c_kit.rs: reads one call a line from standard input and prints its
 * result a line, every number with 17 significant digits.
 *
 *   F x[6] xd[6] xdd[6] w[6]   pgk_actuator_forces
 *   R x[6] xd[6] xdd[6] w[6]   pgk_actuator_forces_rigid
 *   K q[6] guess[6]            pgk_forward_kinematics (default options)
 *   S x[6] xd[6]               pgk_check_state
 *   D qd[6]                    pgk_friction
 *   I x[6] xd[6] xdd[6] w[6]   pgk_inverse_dynamics_derivatives
 *   J x[6] xd[6] xdd[6] w[6]   pgk_inverse_dynamics_derivatives_rigid
 *   A x[6] xd[6] tau[6] w[6]   pgk_forward_dynamics_derivatives
 *   B x[6] xd[6] tau[6] w[6]   pgk_forward_dynamics_derivatives_rigid
 *   E x[6] xd[6] xdd[6] w[6] tau[6]   pgk_residual_partials
 *   Y x[6] xd[6] xdd[6]        pgk_regressor
 *   P                          pgk_robot_standard
 *
 * Output: status leg argument index value min max iterations, then the six results (and
 * for K the iterations and residual of the result, for S q then q̇, for I, J, A, B the
 * three 6×6 derivatives after them, row-major; for E r, then ∂r/∂x, ∂r/∂ẋ, M and L,
 * row-major; for Y the 6 × PGK_N_STANDARD regressor,
 * row-major, for P the PGK_N_STANDARD parameters instead). */

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pgk_robot.h"

typedef REAL real;

typedef int (*derivatives_fn)(const real *, const real *, const real *, const real *, real *,
                              real *, real *, real *, struct pgk_error *);

static int read_numbers(char **p, real *v, int n)
{
    for (int i = 0; i < n; ++i) {
        char *end;
        v[i] = (real)strtod(*p, &end);
        if (end == *p)
            return 0;
        *p = end;
    }
    return 1;
}

static void print_error(int status, const struct pgk_error *e)
{
    printf("%d %d %s %d %.17g %.17g %.17g %d", status, e->leg, e->argument ? e->argument : "-",
           e->index, (double)e->value, (double)e->min, (double)e->max, e->iterations);
}

static void print_values(const real *v, int n)
{
    for (int i = 0; i < n; ++i)
        printf(" %.17g", (double)v[i]);
}

int main(void)
{
    static char line[8192];
    while (fgets(line, sizeof line, stdin)) {
        char *p = line + 1;
        real a[30], out[12], d[2][150], y[2][6 * PGK_N_STANDARD];
        struct pgk_error e;
        memset(&e, 0x5a, sizeof e); /* every field set by the call, or the test sees garbage */
        int s;
        switch (line[0]) {
        case 'F':
        case 'R':
            if (!read_numbers(&p, a, 24))
                return 2;
            s = (line[0] == 'F' ? pgk_actuator_forces : pgk_actuator_forces_rigid)(
                a, a + 6, a + 12, a + 18, out, &e);
            print_error(s, &e);
            print_values(out, 6);
            /* The same call without an error struct gives the same status. */
            if ((line[0] == 'F' ? pgk_actuator_forces : pgk_actuator_forces_rigid)(
                    a, a + 6, a + 12, a + 18, out + 6, NULL) != s)
                return 3;
            break;
        case 'K': {
            struct pgk_fk_result r;
            memset(&r, 0x5a, sizeof r);
            if (!read_numbers(&p, a, 12))
                return 2;
            s = pgk_forward_kinematics(a, a + 6, out, NULL, &r);
            print_error(s, &r.error);
            if ((int)r.error.status != s)
                return 4;
            print_values(out, 6);
            printf(" %d %.17g", r.iterations, (double)r.residual);
            if (pgk_forward_kinematics(a, a + 6, out + 6, &pgk_fk_defaults, NULL) != s)
                return 3;
            break;
        }
        case 'S':
            if (!read_numbers(&p, a, 12))
                return 2;
            s = pgk_check_state(a, a + 6, out, out + 6, &e);
            print_error(s, &e);
            print_values(out, 12);
            if (pgk_check_state(a, a + 6, NULL, NULL, NULL) != s)
                return 3;
            break;
        case 'D':
            if (!read_numbers(&p, a, 6))
                return 2;
            pgk_friction(a, out);
            memset(&e, 0, sizeof e);
            print_error(0, &e);
            print_values(out, 6);
            break;
        case 'I':
        case 'J':
        case 'A':
        case 'B': {
            derivatives_fn f = line[0] == 'I'   ? pgk_inverse_dynamics_derivatives
                               : line[0] == 'J' ? pgk_inverse_dynamics_derivatives_rigid
                               : line[0] == 'A' ? pgk_forward_dynamics_derivatives
                                                : pgk_forward_dynamics_derivatives_rigid;
            if (!read_numbers(&p, a, 24))
                return 2;
            s = f(a, a + 6, a + 12, a + 18, d[0], d[0] + 6, d[0] + 42, d[0] + 78, &e);
            print_error(s, &e);
            print_values(d[0], 114);
            if (f(a, a + 6, a + 12, a + 18, d[1], d[1] + 6, d[1] + 42, d[1] + 78, NULL) != s)
                return 3;
            break;
        }
        case 'E':
            if (!read_numbers(&p, a, 30))
                return 2;
            s = pgk_residual_partials(a, a + 6, a + 12, a + 18, a + 24, d[0], d[0] + 6,
                                      d[0] + 42, d[0] + 78, d[0] + 114, &e);
            print_error(s, &e);
            print_values(d[0], 150);
            if (pgk_residual_partials(a, a + 6, a + 12, a + 18, a + 24, d[1], d[1] + 6,
                                      d[1] + 42, d[1] + 78, d[1] + 114, NULL) != s)
                return 3;
            break;
        case 'Y':
            if (!read_numbers(&p, a, 18))
                return 2;
            s = pgk_regressor(a, a + 6, a + 12, y[0], &e);
            print_error(s, &e);
            print_values(y[0], 6 * PGK_N_STANDARD);
            if (pgk_regressor(a, a + 6, a + 12, y[1], NULL) != s)
                return 3;
            break;
        case 'P':
            memset(&e, 0, sizeof e);
            print_error(0, &e);
            print_values(pgk_robot_standard, PGK_N_STANDARD);
            break;
        default:
            return 2;
        }
        printf("\n");
    }
    return 0;
}
