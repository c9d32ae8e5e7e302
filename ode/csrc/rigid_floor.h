/* The plain-C floor of the rigid engine's step (rigid_floor.c). */
#ifndef RIGID_FLOOR_H
#define RIGID_FLOOR_H

#include <stddef.h>

typedef struct {
    /* The 3 segments: length (m), mass (kg), inertia about the centre of
     * mass (kg m^2), centre of mass as a fraction of the length; the
     * initial joint angles (rad); gravity (m/s^2). */
    double length[3], mass[3], inertia[3], com_fraction[3], theta0[3];
    double gravity[2];
    /* Eq. (1): k (N/m), A (N m/rad), B (N m s/rad), C (1/s), theta_n (rad);
     * integral 0 for PD, 1 for the feedback mode, 2 for the output mode. */
    double k, a[3], b[3], c[3], neutral[3];
    int integral;
    /* The target: centre (m), amplitude (m), frequency (Hz). */
    double center[2], amplitude, frequency;
} rf_params;

/* Runs `steps` control steps of `dt` (s), one physics step each; writes the
 * final angles and rates to state. 0 on success, 1 for a state out of
 * range, 2 for a torque out of range, 3 for a singular mass matrix. */
int rf_run(const rf_params *p, double dt, size_t steps, double state[6]);

#endif
