/* A computed-torque step in C on the generated 6-PGK dynamics: the counterpart of
 * examples/computed_torque.rs for controllers written in C or C++.
 *
 *   pgk generate --lang c --robot robots/default.toml --out examples/c/gen
 *   cc -std=c99 -O2 -Iexamples/c/gen examples/c/computed_torque.c examples/c/gen/pgk_robot.c -lm
 *
 * Given the measured pose and rates and a desired trajectory point, the commanded
 * acceleration is a = ẍ_d + K_d (ẋ_d − ẋ) + K_p (x_d − x), and the actuator forces are
 * τ = J⁻ᵀ·(W − W_ext) + f_s from pgk_inverse_dynamics (the twist-coordinate terms) and a
 * 6×6 solve of Jᵀ·y = W − W_ext with partial pivoting. Prints τ (N), one per line, legs
 * 1–6, or a one-line error and exit status 1. No allocation. */

#include <math.h>
#include <stdio.h>

#include "pgk_robot.h"

/* Solves a·y = b (6×6, row-major) by Gaussian elimination with partial pivoting; 0 when a
 * is singular to working precision. a and b are overwritten. */
static int solve6(double a[36], double b[6], double y[6])
{
    for (int k = 0; k < 6; ++k) {
        int p = k;
        for (int i = k + 1; i < 6; ++i)
            if (fabs(a[6 * i + k]) > fabs(a[6 * p + k]))
                p = i;
        if (fabs(a[6 * p + k]) < 1e-12)
            return 0;
        for (int j = 0; j < 6; ++j) {
            double t = a[6 * k + j];
            a[6 * k + j] = a[6 * p + j];
            a[6 * p + j] = t;
        }
        double t = b[k];
        b[k] = b[p];
        b[p] = t;
        for (int i = k + 1; i < 6; ++i) {
            double f = a[6 * i + k] / a[6 * k + k];
            for (int j = k; j < 6; ++j)
                a[6 * i + j] -= f * a[6 * k + j];
            b[i] -= f * b[k];
        }
    }
    for (int i = 5; i >= 0; --i) {
        double s = b[i];
        for (int j = i + 1; j < 6; ++j)
            s -= a[6 * i + j] * y[j];
        y[i] = s / a[6 * i + i];
    }
    return 1;
}

/* τ for the state (x, xd), the commanded acceleration a and the wrench w at P. */
static int actuator_forces(const double x[6], const double xd[6], const double a[6],
                           const double w[6], double tau[6])
{
    double q[6], j[36], pw[6], fs[6], reach[6], jt[36], y[6];
    pgk_inverse_dynamics(x, xd, a, w, q, j, pw, fs, reach);
    for (int i = 0; i < 6; ++i)
        if (!(reach[i] >= 0.0)) {
            fprintf(stderr, "error: actuator %d cannot reach the pose\n", i + 1);
            return 0;
        }
    for (int i = 0; i < 6; ++i)
        for (int k = 0; k < 6; ++k)
            jt[6 * i + k] = j[6 * k + i];
    if (!solve6(jt, pw, y)) {
        fprintf(stderr, "error: the rods' Jacobian is singular\n");
        return 0;
    }
    for (int i = 0; i < 6; ++i)
        tau[i] = y[i] + fs[i];
    return 1;
}

int main(void)
{
    /* Measured state, a little off the desired one; desired point of a slow motion. */
    const double x[6] = {0.01, -0.005, 0.302, 0.002, -0.001, 0.003};
    const double xd[6] = {0.02, 0.01, 0.0, 0.0, 0.0, 0.01};
    const double x_d[6] = {0.0, 0.0, 0.3, 0.0, 0.0, 0.0};
    const double xd_d[6] = {0.025, 0.012, 0.0, 0.0, 0.0, 0.0};
    const double xdd_d[6] = {0.1, -0.05, 0.0, 0.0, 0.0, 0.0};
    const double wrench[6] = {-43.3, -25.0, 0.0, 0.0, 0.0, 0.0}; /* cutting force at P (N) */
    const double kp = 400.0, kd = 40.0;                          /* 1/s², 1/s */
    double a[6], tau[6];
    for (int i = 0; i < 6; ++i)
        a[i] = xdd_d[i] + kd * (xd_d[i] - xd[i]) + kp * (x_d[i] - x[i]);
    if (!actuator_forces(x, xd, a, wrench, tau))
        return 1;
    for (int i = 0; i < 6; ++i)
        printf("%.17g\n", tau[i]);
    return 0;
}
