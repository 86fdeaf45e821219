/* CasADi's generated inverse dynamics and Jacobians against pgk's generated C, in one
 * process, on the same states (BENCHMARKS.md, "CasADi against pgk"; run.sh builds it).
 * CasADi's C holds two models of the robot (generate.py): the Newton-Euler and virtual
 * power form (casadi_id*) and the Lagrangian form (casadi_lag_id*).
 *
 * First the check: at every state each model's τ, ∂τ/∂x, ∂τ/∂ẋ and ∂τ/∂ẍ
 * (casadi_id_jac3, casadi_lag_id_jac3) agree with pgk's (the largest difference of each
 * block, relative to the block's largest magnitude, printed per model; above 1e-9 the
 * harness stops with exit status 1). Then the timing, in alternating blocks: each block
 * times one pass of pgk's call and one of CasADi's over all states, the order swapped every
 * block, so that the machine's drifts fall on both; per pair it prints the median time per
 * call of each and the median ratio CasADi / pgk with its quartiles over the blocks.
 *
 * The pairs (same inputs x, ẋ, ẍ, w; pgk's calls check their inputs and the
 * conditioning, CasADi's check nothing):
 *   pgk_inverse_dynamics_derivatives (τ and three 6×6)   casadi_id_jac3 (the same)
 *   pgk_inverse_dynamics_derivatives                      casadi_id_jac2 (τ, ∂τ/∂x, ∂τ/∂ẋ)
 *   pgk_actuator_forces (τ)                               casadi_id (τ)
 *   generated pgk_residual_derivatives (r, ∂r/∂x, ∂r/∂ẋ, M, L, ∂q̇/∂x: no solve,
 *     no check)                                           casadi_id_jac3
 *   pgk_inverse_dynamics_derivatives                      casadi_lag_id_jac3 (τ and
 *                                                           three 6×6, Lagrangian)
 *   pgk_actuator_forces                                   casadi_lag_id (τ, Lagrangian) */

#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "casadi_id.h"
#include "pgk_robot.h"

#define STATES 64
#define BLOCKS 201

struct state {
    double x[6], xd[6], xdd[6], w[6];
};

static struct state states[STATES];
/* pgk's actuator forces at each state, the residual's τ. */
static double tau_of[STATES][6];
static volatile double sink;

/* A fixed linear congruential sequence in [-1, 1). */
static double uniform(unsigned long long *s)
{
    *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(*s >> 11) / 4503599627370496.0 - 1.0;
}

static void make_states(void)
{
    unsigned long long seed = 0x6d9cULL;
    for (int k = 0; k < STATES; ++k) {
        struct state *s = &states[k];
        for (int i = 0; i < 6; ++i) {
            s->x[i] = (i < 3 ? 0.05 : 0.1) * uniform(&seed);
            s->xd[i] = 0.2 * uniform(&seed);
            s->xdd[i] = 1.0 * uniform(&seed);
            s->w[i] = (i < 3 ? 50.0 : 5.0) * uniform(&seed);
        }
        s->x[2] += 0.3;
    }
}

/* CasADi's work arrays, sized once for the largest function. */
static const casadi_real *arg[8];
static casadi_real *res[8];
static casadi_int iw[4096];
static casadi_real work[65536];

static void casadi_work_fits(int (*work_fn)(casadi_int *, casadi_int *, casadi_int *, casadi_int *))
{
    casadi_int a, r, i, w;
    work_fn(&a, &r, &i, &w);
    if (a > 8 || r > 8 || i > 4096 || w > 65536) {
        fprintf(stderr, "CasADi's work arrays do not fit\n");
        exit(1);
    }
}

typedef int (*casadi_fn)(const casadi_real **, casadi_real **, casadi_int *, casadi_real *, int);

static int call_casadi(casadi_fn f, const struct state *s, double *out, int outputs)
{
    arg[0] = s->x;
    arg[1] = s->xd;
    arg[2] = s->xdd;
    arg[3] = s->w;
    res[0] = out;
    for (int k = 1; k < outputs; ++k)
        res[k] = out + 6 + 36 * (k - 1);
    return f(arg, res, iw, work, 0);
}

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* pgk's side of a pair. */
enum pgk_call { DERIVATIVES, FORCES, RESIDUAL };

static const struct pair {
    enum pgk_call pgk;
    casadi_fn casadi;
    int outputs;
    const char *pgk_name, *casadi_name;
} pairs[] = {
    {DERIVATIVES, casadi_id_jac3, 4, "pgk_inverse_dynamics_derivatives",
     "casadi_id_jac3 (tau, dx, dxd, dxdd)"},
    {DERIVATIVES, casadi_id_jac2, 3, "pgk_inverse_dynamics_derivatives",
     "casadi_id_jac2 (tau, dx, dxd)"},
    {FORCES, casadi_id, 1, "pgk_actuator_forces", "casadi_id (tau)"},
    {RESIDUAL, casadi_id_jac3, 4, "pgk_residual_derivatives",
     "casadi_id_jac3 (tau, dx, dxd, dxdd)"},
    {DERIVATIVES, casadi_lag_id_jac3, 4, "pgk_inverse_dynamics_derivatives",
     "casadi_lag_id_jac3 (tau, dx, dxd, dxdd)"},
    {FORCES, casadi_lag_id, 1, "pgk_actuator_forces", "casadi_lag_id (tau)"},
};
#define PAIRS ((int)(sizeof pairs / sizeof pairs[0]))

/* One pass of the pair's side `which` (0 pgk, 1 CasADi) over every state; s per call. */
static double pass(int pair, int which)
{
    const struct pair *c = &pairs[pair];
    double out[114], acc = 0;
    struct pgk_error e;
    double t0 = now();
    for (int k = 0; k < STATES; ++k) {
        const struct state *s = &states[k];
        if (which == 1)
            call_casadi(c->casadi, s, out, c->outputs);
        else if (c->pgk == DERIVATIVES)
            pgk_inverse_dynamics_derivatives(s->x, s->xd, s->xdd, s->w, out, out + 6,
                                             out + 42, out + 78, &e);
        else if (c->pgk == FORCES)
            pgk_actuator_forces(s->x, s->xd, s->xdd, s->w, out, &e);
        else {
            double raw[186];
            pgk_residual_derivatives(s->x, s->xd, s->xdd, s->w, tau_of[k], raw, raw + 6,
                                     raw + 42, raw + 78, raw + 114, raw + 150, out);
            out[0] = raw[0];
            out[7] = raw[7];
        }
        acc += out[0] + out[7];
    }
    double t = (now() - t0) / STATES;
    sink += acc;
    return t;
}

static int by_value(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double quantile(double *v, int n, double q)
{
    qsort(v, (size_t)n, sizeof *v, by_value);
    return v[(int)(q * (n - 1) + 0.5)];
}

/* The check of one CasADi function of (tau, dx, dxd, dxdd) against pgk: the largest
 * relative difference per block over every state. */
static int check(casadi_fn f, const char *name)
{
    double worst[4] = {0, 0, 0, 0};
    for (int k = 0; k < STATES; ++k) {
        const struct state *s = &states[k];
        double p[114], c[114];
        struct pgk_error e;
        if (pgk_inverse_dynamics_derivatives(s->x, s->xd, s->xdd, s->w, p, p + 6, p + 42,
                                             p + 78, &e)) {
            fprintf(stderr, "state %d: pgk refused it: %s\n", k, pgk_status_name(e.status));
            return 1;
        }
        memcpy(tau_of[k], p, sizeof tau_of[k]);
        call_casadi(f, s, c, 4);
        for (int b = 0; b < 4; ++b) {
            int n = b == 0 ? 6 : 36, at = b == 0 ? 0 : 6 + 36 * (b - 1);
            double scale = 0, d = 0;
            for (int m = 0; m < n; ++m)
                scale = fmax(scale, fabs(p[at + m]));
            for (int m = 0; m < n; ++m) {
                /* pgk row-major, CasADi column-major. */
                int cm = b == 0 ? m : (m % 6) * 6 + m / 6;
                d = fmax(d, fabs(p[at + m] - c[at + cm]));
            }
            worst[b] = fmax(worst[b], d / scale);
        }
    }
    printf("check of %s over %d states: largest difference relative to the block's largest "
           "value: tau %.2e, dtau/dx %.2e, dtau/dxd %.2e, dtau/dxdd %.2e\n",
           name, STATES, worst[0], worst[1], worst[2], worst[3]);
    for (int b = 0; b < 4; ++b)
        if (!(worst[b] <= 1e-9))
            return 1;
    return 0;
}

int main(void)
{
    casadi_work_fits(casadi_id_jac3_work);
    casadi_work_fits(casadi_id_jac2_work);
    casadi_work_fits(casadi_id_work);
    casadi_work_fits(casadi_lag_id_jac3_work);
    casadi_work_fits(casadi_lag_id_work);
    make_states();
    if (check(casadi_id_jac3, "casadi_id_jac3") ||
        check(casadi_lag_id_jac3, "casadi_lag_id_jac3"))
        return 1;
    printf("%-34s %-42s %10s %10s %22s\n", "pgk", "CasADi", "pgk (ns)", "CasADi (ns)",
           "CasADi / pgk");
    for (int pair = 0; pair < PAIRS; ++pair) {
        static double tp[BLOCKS], tc[BLOCKS], ratio[BLOCKS];
        pass(pair, 0); /* warm the caches */
        pass(pair, 1);
        for (int b = 0; b < BLOCKS; ++b) {
            if (b % 2 == 0) {
                tp[b] = pass(pair, 0);
                tc[b] = pass(pair, 1);
            } else {
                tc[b] = pass(pair, 1);
                tp[b] = pass(pair, 0);
            }
            ratio[b] = tc[b] / tp[b];
        }
        double q1 = quantile(ratio, BLOCKS, 0.25), q3 = quantile(ratio, BLOCKS, 0.75);
        double med = quantile(ratio, BLOCKS, 0.5);
        printf("%-34s %-42s %10.0f %10.0f %8.2fx (%.2f-%.2f)\n", pairs[pair].pgk_name,
               pairs[pair].casadi_name, 1e9 * quantile(tp, BLOCKS, 0.5),
               1e9 * quantile(tc, BLOCKS, 0.5), med, q1, q3);
    }
    return 0;
}
