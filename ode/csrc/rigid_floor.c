/*
 * The plain-C floor of the rigid engine's step, for the benchmarks only:
 * the paper's 3-link arm on the closed-form dynamics of
 * src/sim/engine/planar3.rs, stepped by semi-implicit Euler under the
 * controller of eq. (1) (src/sim/control.rs) following the vertical sine
 * target, with the driver's checks of the state and the torques
 * (src/sim/driver.rs): the same algorithm and operation order as
 * `reach run --engine rigid` without its metrics, with glibc's sincos and
 * sin. It shares no code with the Rust engine.
 */
#define _GNU_SOURCE
#include <float.h>
#include <math.h>
#include <stddef.h>

#include "rigid_floor.h"

/* The posture's trigonometry: joints' and segments' cosines and sines. */
typedef struct {
    double cq[3], sq[3], c23, s23, cphi[3], sphi[3];
} trig3;

static void trig_of(const double q[3], trig3 *t) {
    double s1, c1, s2, c2, s3, c3;
    sincos(q[0], &s1, &c1);
    sincos(q[1], &s2, &c2);
    sincos(q[2], &s3, &c3);
    double cp2 = c1 * c2 - s1 * s2, sp2 = s1 * c2 + c1 * s2;
    t->cq[0] = c1; t->cq[1] = c2; t->cq[2] = c3;
    t->sq[0] = s1; t->sq[1] = s2; t->sq[2] = s3;
    t->c23 = c2 * c3 - s2 * s3;
    t->s23 = s2 * c3 + c2 * s3;
    t->cphi[0] = c1; t->cphi[1] = cp2; t->cphi[2] = cp2 * c3 - sp2 * s3;
    t->sphi[0] = s1; t->sphi[1] = sp2; t->sphi[2] = sp2 * c3 + cp2 * s3;
}

int rf_run(const rf_params *p, double dt, size_t steps, double state[6]) {
    /* The closed-form constants (Planar3::new). */
    const double *l = p->length, *m = p->mass;
    double d[3], beyond[3] = {m[1] + m[2], m[2], 0.0}, bm[3], diag[3];
    for (int j = 0; j < 3; j++) {
        d[j] = l[j] * p->com_fraction[j];
        bm[j] = m[j] * d[j] + l[j] * beyond[j];
        diag[j] = p->inertia[j] + m[j] * d[j] * d[j] + l[j] * l[j] * beyond[j];
    }
    double a12 = l[0] * bm[1], a13 = l[0] * m[2] * d[2], a23 = l[1] * bm[2];
    double gx = p->gravity[0], gy = p->gravity[1];

    double q[3] = {p->theta0[0], p->theta0[1], p->theta0[2]};
    double qd[3] = {0.0, 0.0, 0.0}, acc[3] = {0.0, 0.0, 0.0};
    trig3 t;
    trig_of(q, &t);
    for (size_t k = 0; k <= steps; k++) {
        double time = (double)k * dt;
        for (int j = 0; j < 3; j++)
            if (!(fabs(q[j]) <= DBL_MAX) || !(fabs(qd[j]) <= 1e4)) return 1;
        if (k == steps) break;
        /* The fingertip, the target and the controller. */
        double tip[2] = {0.0, 0.0};
        for (int j = 0; j < 3; j++) {
            tip[0] += l[j] * t.sphi[j];
            tip[1] += -l[j] * t.cphi[j];
        }
        double s = sin(2.0 * M_PI * p->frequency * time);
        double tx = p->center[0], ty = p->center[1] - p->amplitude * s;
        double f0 = -p->k * (tip[0] - tx), f1 = -p->k * (tip[1] - ty);
        double u[3], tau[3];
        for (int j = 0; j < 3; j++) u[j] = l[j] * (t.cphi[j] * f0 + t.sphi[j] * f1);
        u[1] += u[2];
        u[0] += u[1];
        for (int j = 0; j < 3; j++) {
            u[j] += -p->a[j] * (q[j] - p->neutral[j]) - p->b[j] * qd[j];
            if (p->integral == 0) {
                tau[j] = u[j];
            } else {
                tau[j] = u[j] + p->c[j] * acc[j];
                acc[j] += (p->integral == 2 ? tau[j] : u[j]) * dt;
            }
            if (!(fabs(tau[j]) <= 1e8)) return 2;
        }
        /* The dynamics in absolute coordinates, solved by the adjugate. */
        double w[3] = {qd[0], qd[0] + qd[1], qd[0] + qd[1] + qd[2]};
        double d12 = a12 * t.cq[1], d13 = a13 * t.c23, d23 = a23 * t.cq[2];
        double w1 = w[0] * w[0], w2 = w[1] * w[1], w3 = w[2] * w[2];
        double h0 = -a12 * t.sq[1] * w2 - a13 * t.s23 * w3;
        double h1 = a12 * t.sq[1] * w1 - a23 * t.sq[2] * w3;
        double h2 = a13 * t.s23 * w1 + a23 * t.sq[2] * w2;
        double g[3];
        for (int j = 0; j < 3; j++) g[j] = -bm[j] * (gx * t.cphi[j] + gy * t.sphi[j]);
        double r0 = tau[0] - tau[1] - h0 - g[0];
        double r1 = tau[1] - tau[2] - h1 - g[1];
        double r2 = tau[2] - h2 - g[2];
        double a = diag[0], e = diag[1], c = diag[2];
        double adj00 = e * c - d23 * d23, adj11 = a * c - d13 * d13, adj22 = a * e - d12 * d12;
        double adj01 = d13 * d23 - d12 * c, adj02 = d12 * d23 - e * d13;
        double adj12 = d12 * d13 - a * d23;
        double det = a * adj00 + d12 * adj01 + d13 * adj02;
        if (!(a > 0.0 && adj22 > 0.0 && det > 0.0)) return 3;
        double inv = 1.0 / det;
        double al0 = (adj00 * r0 + adj01 * r1 + adj02 * r2) * inv;
        double al1 = (adj01 * r0 + adj11 * r1 + adj12 * r2) * inv;
        double al2 = (adj02 * r0 + adj12 * r1 + adj22 * r2) * inv;
        double qdd[3] = {al0, al1 - al0, al2 - al1};
        for (int j = 0; j < 3; j++) {
            qd[j] += dt * qdd[j];
            q[j] += dt * qd[j];
        }
        trig_of(q, &t);
    }
    for (int j = 0; j < 3; j++) {
        state[j] = q[j];
        state[3 + j] = qd[j];
    }
    return 0;
}
