/* C reference for the safe ODE wrapper: a planar hinge chain built and
 * stepped through ODE's C API directly, with no Rust in between.
 *
 * The chain is the arm of the experiment: segment i hangs from joint i, joint 0
 * is the shoulder at the origin (attached to the static environment), gravity
 * acts along -y, every hinge axis is +z. ODE must be initialised by the caller
 * (dInitODE2 once per process, dAllocateODEDataForThread in this thread). */
#ifndef REACH_HINGE_CHAIN_H
#define REACH_HINGE_CHAIN_H

#include <stddef.h>

#define HC_MAX_SEGMENTS 16

typedef struct {
    int n;                     /* number of segments, 1..HC_MAX_SEGMENTS */
    const double *length;      /* m, per segment */
    const double *mass;        /* kg, per segment (already scaled) */
    const double *inertia;     /* kg m^2 about the centre of mass, per segment (already scaled) */
    const double *com;         /* centre of mass as a fraction of the length from the proximal joint */
    const double *theta0;      /* rad, initial joint angles (theta1 absolute from -y, others relative) */
    double gravity[3];         /* m/s^2 */
    double erp;
    double cfm;
    int quick_step;            /* 0: dWorldStep, 1: dWorldQuickStep */
} hc_params;

/* Values written per recorded step, in this order for each joint i:
 * raw hinge angle (rad), hinge rate (rad/s), body i's x (m), body i's y (m). */
#define HC_VALUES_PER_JOINT 4

/* Steps the chain `steps` control periods of `substeps` ODE steps of size dt (s).
 * torques[k * n + i] (N m) is applied to joint i, held over the sub-steps of
 * period k; after each period the state is written to
 * out[k * n * HC_VALUES_PER_JOINT ...]. Returns 0 on success, -1 on bad arguments,
 * -2 when a joint rate exceeds 1e4 rad/s before a step (divergence; stopped
 * before ODE could abort). */
int hc_run(const hc_params *p, double dt, int substeps, size_t steps,
           const double *torques, double *out);

/* Gains of eq. (1) for the C controller loop; per-joint arrays of length n. */
typedef struct {
    double k;                  /* N/m */
    const double *a;           /* N m/rad */
    const double *b;           /* N m s/rad */
    const double *c;           /* 1/s */
    const double *neutral;     /* rad */
    int integral;              /* 0: PD, 1: tacit "feedback" mode, 2: tacit "output" mode */
    double target_center[2];   /* m */
    double target_amplitude;   /* m */
    double target_frequency;   /* Hz */
} hc_controller;

/* The whole experiment loop in C: the chain of hc_run driven by the controller
 * of the root crate's src/sim/control.rs at control period dt with one ODE step per period, for
 * `steps` periods. Writes the final joint angles (rad, the project's convention: docs/model.md) to
 * final_theta[n]. The benchmark baseline for the Rust driver over the wrapper.
 * Returns 0 on success, -1 on bad arguments, -2 when a joint rate exceeds
 * 1e4 rad/s (divergence; stopped before ODE could abort). */
int hc_run_controlled(const hc_params *p, const hc_controller *ctl, double dt,
                      size_t steps, double *final_theta);

#endif
