/* A computed-torque step in C on the generated 6-PGK dynamics: the counterpart of
 * examples/computed_torque.rs for controllers written in C or C++.
 *
 *   pgk generate --lang c --robot robots/default.toml --out examples/c/gen
 *   cc -std=c99 -O2 -Iexamples/c/gen examples/c/computed_torque.c examples/c/gen/pgk_robot.c -lm
 *
 * The measured actuator positions give the pose by forward kinematics (from the last
 * pose, as a control loop would); with the measured pose rates and a desired trajectory
 * point, the commanded acceleration is a = ẍ_d + K_d (ẋ_d − ẋ) + K_p (x_d − x), and the
 * actuator forces τ come from pgk_actuator_forces: the checked τ of the Rust API
 * (Robot::actuator_forces), the drives' friction included when the robot has a drive.
 * Prints τ (N), one per line, legs 1–6, or a one-line error naming the leg and exit
 * status 1. No allocation. */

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

int main(void)
{
    /* The measured actuator positions (m) of the pose (0.01, -0.005, 0.302, 0.002,
     * -0.001, 0.003), and the pose of the previous control step as the guess. */
    const double x_true[6] = {0.01, -0.005, 0.302, 0.002, -0.001, 0.003};
    const double xd[6] = {0.02, 0.01, 0.0, 0.0, 0.0, 0.01};
    const double x_last[6] = {0.0099, -0.0051, 0.302, 0.002, -0.001, 0.003};
    /* Desired point of a slow motion. */
    const double x_d[6] = {0.0, 0.0, 0.3, 0.0, 0.0, 0.0};
    const double xd_d[6] = {0.025, 0.012, 0.0, 0.0, 0.0, 0.0};
    const double xdd_d[6] = {0.1, -0.05, 0.0, 0.0, 0.0, 0.0};
    const double wrench[6] = {-43.3, -25.0, 0.0, 0.0, 0.0, 0.0}; /* cutting force at P (N) */
    const double kp = 400.0, kd = 40.0;                          /* 1/s², 1/s */
    double q[6], x[6], a[6], tau[6];
    struct pgk_error err;
    struct pgk_fk_result fk;

    /* Stands in for the encoders: q of the true pose, with the state's checks. */
    if (pgk_check_state(x_true, xd, q, NULL, &err))
        return refused("the measured state", &err);
    if (pgk_forward_kinematics(q, x_last, x, NULL, &fk))
        return refused("forward kinematics", &fk.error);
    for (int i = 0; i < 6; ++i)
        a[i] = xdd_d[i] + kd * (xd_d[i] - xd[i]) + kp * (x_d[i] - x[i]);
    if (pgk_actuator_forces(x, xd, a, wrench, tau, &err))
        return refused("actuator forces", &err);
    for (int i = 0; i < 6; ++i) {
        if (tau[i] > pgk_robot_limits.max_force[i] || tau[i] < -pgk_robot_limits.max_force[i])
            fprintf(stderr, "warning: actuator %d beyond its capacity\n", i + 1);
        printf("%.17g\n", tau[i]);
    }
    return 0;
}
