/* One implicit-Euler step of the 6-PGK under given drive forces, solved by Gauss–Newton
 * on its collocation residual with the kit's derivatives (docs/control.md):
 *
 *   pgk generate --lang c --robot robots/ballscrew.toml --out examples/c/gen
 *   cc -std=c99 -O2 -Iexamples/c/gen examples/c/implicit_euler.c examples/c/gen/pgk_robot.c -lm
 *
 * From the state (x0, ẋ0), under the drives' forces τ held over the step h, implicit
 * Euler asks for the rates v = ẋ1 at the step's end such that x1 = x0 + h·v and the
 * dynamics hold at (x1, v) with ẍ1 = (v − ẋ0)/h:
 *
 *   F(v) = τ_id(x0 + h·v, v, (v − ẋ0)/h, w) − τ = 0   (N, one per actuator),
 *
 * τ_id the inverse dynamics with the drives' friction (pgk_inverse_dynamics_derivatives),
 * a collocation residual in the actuators' forces. Its Jacobian by the chain rule is
 *
 *   ∂F/∂v = h·∂τ/∂x + ∂τ/∂ẋ + (1/h)·∂τ/∂ẍ,
 *
 * and each Gauss–Newton step solves ∂F/∂v·Δv = −F (square, so the least-squares step
 * is this solve). Exact derivatives make the residual fall quadratically: each line
 * `residual k value` prints max_i |F_i| (N) before step k. At the solution, the kit's
 * forward dynamics under τ gives the step's acceleration (v − ẋ0)/h back
 * (`forward_acc_error`, m/s² and rad/s², max norm), and its ∂ẍ/∂τ is the inverse of the
 * inverse dynamics' ∂τ/∂ẍ (`inverse_error`, max |∂ẍ/∂τ·∂τ/∂ẍ − I|): the linearisation
 * A = ∂(ẋ, ẍ)/∂(x, ẋ), B = ∂(ẋ, ẍ)/∂τ of a linear MPC there. Prints those lines and
 * `tau`, `x1`, `v` (17 digits), or a one-line error and exit status 1. No allocation. */

#include <math.h>
#include <stdio.h>

#include "pgk_robot.h"

/* One line on stderr for a refused call. */
static int refused(const char *what, const struct pgk_error *e)
{
    fprintf(stderr, "error: %s: %s", what, pgk_status_name(e->status));
    if (e->leg)
        fprintf(stderr, " (leg %d)", e->leg);
    if (e->argument)
        fprintf(stderr, " (%s[%d])", e->argument, e->index);
    fprintf(stderr, "\n");
    return 1;
}

static void print_vector(const char *name, const double v[6])
{
    printf("%s", name);
    for (int i = 0; i < 6; ++i)
        printf(" %.17g", v[i]);
    printf("\n");
}

/* a·y = b by Gaussian elimination with partial pivoting (a, b overwritten); 0 if a pivot
 * is zero. */
static int solve6(double a[6][6], double b[6], double y[6])
{
    for (int k = 0; k < 6; ++k) {
        int p = k;
        for (int i = k + 1; i < 6; ++i)
            if (fabs(a[i][k]) > fabs(a[p][k]))
                p = i;
        if (a[p][k] == 0)
            return 0;
        for (int j = 0; j < 6; ++j) {
            double t = a[k][j];
            a[k][j] = a[p][j];
            a[p][j] = t;
        }
        double t = b[k];
        b[k] = b[p];
        b[p] = t;
        for (int i = k + 1; i < 6; ++i) {
            double m = a[i][k] / a[k][k];
            for (int j = k; j < 6; ++j)
                a[i][j] -= m * a[k][j];
            b[i] -= m * b[k];
        }
    }
    for (int i = 5; i >= 0; --i) {
        double s = b[i];
        for (int j = i + 1; j < 6; ++j)
            s -= a[i][j] * y[j];
        y[i] = s / a[i][i];
    }
    return 1;
}

static double max_abs(const double *v, int n)
{
    double m = 0;
    for (int i = 0; i < n; ++i)
        m = fabs(v[i]) > m ? fabs(v[i]) : m;
    return m;
}

int main(void)
{
    /* The state at the step's start: every slider moving, so the Coulomb friction is
     * smooth along the step. */
    const double x0[6] = {0.01, -0.005, 0.302, 0.002, -0.001, 0.003};
    const double xd0[6] = {0.02, 0.01, 0.05, 0.0, 0.0, 0.01};
    const double wrench[6] = {-43.3, -25.0, 0.0, 0.0, 0.0, 0.0}; /* cutting force at P (N) */
    const double h = 0.01;                                        /* s */
    /* The drives' forces: those that would give the acceleration a_cmd at the start. */
    const double a_cmd[6] = {0.5, -0.2, 0.3, 0.0, 0.0, 0.1};
    double tau[6], v[6], x1[6], a1[6], f[6];
    double dtau_dx[36], dtau_dxd[36], dtau_dxdd[36];
    struct pgk_error err;

    if (pgk_actuator_forces(x0, xd0, a_cmd, wrench, tau, &err))
        return refused("the drives' forces", &err);
    print_vector("tau", tau);

    /* Gauss–Newton from v = ẋ0 (no acceleration). */
    for (int i = 0; i < 6; ++i)
        v[i] = xd0[i];
    for (int k = 0; k <= 4; ++k) {
        double jac[6][6], rhs[6], dv[6];
        for (int i = 0; i < 6; ++i) {
            x1[i] = x0[i] + h * v[i];
            a1[i] = (v[i] - xd0[i]) / h;
        }
        if (pgk_inverse_dynamics_derivatives(x1, v, a1, wrench, f, dtau_dx, dtau_dxd,
                                             dtau_dxdd, &err))
            return refused("inverse dynamics derivatives", &err);
        for (int i = 0; i < 6; ++i)
            f[i] -= tau[i];
        printf("residual %d %.3e\n", k, max_abs(f, 6));
        if (k == 4)
            break;
        for (int i = 0; i < 6; ++i) {
            for (int j = 0; j < 6; ++j)
                jac[i][j] = h * dtau_dx[6 * i + j] + dtau_dxd[6 * i + j] +
                            dtau_dxdd[6 * i + j] / h;
            rhs[i] = -f[i];
        }
        if (!solve6(jac, rhs, dv)) {
            fprintf(stderr, "error: the collocation Jacobian is singular\n");
            return 1;
        }
        for (int i = 0; i < 6; ++i)
            v[i] += dv[i];
    }
    for (int i = 0; i < 6; ++i) {
        x1[i] = x0[i] + h * v[i];
        a1[i] = (v[i] - xd0[i]) / h;
    }
    print_vector("x1", x1);
    print_vector("v", v);

    /* The forward dynamics at the step's end, under the same forces. */
    {
        double xdd[6], dxdd_dx[36], dxdd_dxd[36], dxdd_dtau[36], d[6], worst = 0;
        if (pgk_forward_dynamics_derivatives(x1, v, tau, wrench, xdd, dxdd_dx, dxdd_dxd,
                                             dxdd_dtau, &err))
            return refused("forward dynamics derivatives", &err);
        for (int i = 0; i < 6; ++i)
            d[i] = xdd[i] - a1[i];
        printf("forward_acc_error %.3e\n", max_abs(d, 6));
        if (pgk_inverse_dynamics_derivatives(x1, v, a1, wrench, f, dtau_dx, dtau_dxd,
                                             dtau_dxdd, &err))
            return refused("inverse dynamics derivatives", &err);
        for (int i = 0; i < 6; ++i)
            for (int j = 0; j < 6; ++j) {
                double s = 0;
                for (int k = 0; k < 6; ++k)
                    s += dxdd_dtau[6 * i + k] * dtau_dxdd[6 * k + j];
                s -= i == j ? 1.0 : 0.0;
                worst = fabs(s) > worst ? fabs(s) : worst;
            }
        printf("inverse_error %.3e\n", worst);
    }
    return 0;
}
