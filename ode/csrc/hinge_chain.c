/* See hinge_chain.h. The call order in build_chain is the contract that the
 * Rust arm builder (the root crate's src/sim/engine/ode_arm.rs) follows, so that both produce the
 * same bits. */
#include "hinge_chain.h"

#include <math.h>
#include <ode/ode.h>

/* The limits of the Rust driver: past them a run has diverged, and a further
 * step could make ODE abort. */
#define HC_MAX_RATE 1e4   /* rad/s */
#define HC_MAX_TORQUE 1e9 /* N m */

typedef struct {
    dWorldID world;
    dThreadingImplementationID threading;
    dBodyID body[HC_MAX_SEGMENTS];
    dJointID joint[HC_MAX_SEGMENTS];
} chain;

static void free_chain(chain *c)
{
    dWorldDestroy(c->world);
    dThreadingFreeImplementation(c->threading);
}

/* Builds the chain of `p` in a new world. Returns 0, or -1 on failure. */
static int build_chain(const hc_params *p, chain *c)
{
    const int n = p->n;
    c->world = dWorldCreate();
    /* ODE's default stepping implementation is process-global and not
     * thread-safe; a world of its own lets references run in parallel. */
    c->threading = dThreadingAllocateSelfThreadedImplementation();
    if (!c->threading) {
        dWorldDestroy(c->world);
        return -1;
    }
    dWorldSetStepThreadingImplementation(
        c->world, dThreadingImplementationGetFunctions(c->threading), c->threading);
    dWorldSetGravity(c->world, p->gravity[0], p->gravity[1], p->gravity[2]);
    dWorldSetERP(c->world, p->erp);
    dWorldSetCFM(c->world, p->cfm);

    double joint_x[HC_MAX_SEGMENTS], joint_y[HC_MAX_SEGMENTS];
    /* Rest geometry: phi is the absolute segment angle from the downward vertical. */
    double phi = 0.0, px = 0.0, py = 0.0;
    for (int i = 0; i < n; i++) {
        phi = phi + p->theta0[i];
        const double ux = sin(phi);
        const double uy = -cos(phi);
        const double d = p->com[i] * p->length[i];
        joint_x[i] = px;
        joint_y[i] = py;

        c->body[i] = dBodyCreate(c->world);
        dMass m;
        dMassSetParameters(&m, p->mass[i], 0.0, 0.0, 0.0,
                           p->inertia[i], p->inertia[i], p->inertia[i], 0.0, 0.0, 0.0);
        dBodySetMass(c->body[i], &m);
        dBodySetPosition(c->body[i], px + d * ux, py + d * uy, 0.0);

        px = px + p->length[i] * ux;
        py = py + p->length[i] * uy;
    }
    for (int i = 0; i < n; i++) {
        c->joint[i] = dJointCreateHinge(c->world, 0);
        dJointAttach(c->joint[i], c->body[i], i > 0 ? c->body[i - 1] : 0);
        dJointSetHingeAnchor(c->joint[i], joint_x[i], joint_y[i], 0.0);
        dJointSetHingeAxis(c->joint[i], 0.0, 0.0, 1.0);
    }
    return 0;
}

/* Whether some joint of the chain moves faster than HC_MAX_RATE. */
static int diverged(const chain *c, int n)
{
    for (int i = 0; i < n; i++)
        if (!(fabs(dJointGetHingeAngleRate(c->joint[i])) <= HC_MAX_RATE))
            return 1;
    return 0;
}

int hc_run(const hc_params *p, double dt, int substeps, size_t steps,
           const double *torques, double *out)
{
    if (!p || p->n < 1 || p->n > HC_MAX_SEGMENTS || !(dt > 0) || substeps < 1 || !torques || !out)
        return -1;
    const int n = p->n;
    chain c;
    if (build_chain(p, &c) != 0)
        return -1;

    for (size_t k = 0; k < steps; k++) {
        for (int s = 0; s < substeps; s++) {
            if (diverged(&c, n)) {
                free_chain(&c);
                return -2;
            }
            for (int i = 0; i < n; i++)
                dJointAddHingeTorque(c.joint[i], torques[k * (size_t)n + (size_t)i]);
            if (p->quick_step)
                dWorldQuickStep(c.world, dt);
            else
                dWorldStep(c.world, dt);
        }
        double *row = out + k * (size_t)n * HC_VALUES_PER_JOINT;
        for (int i = 0; i < n; i++) {
            const dReal *pos = dBodyGetPosition(c.body[i]);
            row[HC_VALUES_PER_JOINT * i + 0] = dJointGetHingeAngle(c.joint[i]);
            row[HC_VALUES_PER_JOINT * i + 1] = dJointGetHingeAngleRate(c.joint[i]);
            row[HC_VALUES_PER_JOINT * i + 2] = pos[0];
            row[HC_VALUES_PER_JOINT * i + 3] = pos[1];
        }
    }

    free_chain(&c);
    return 0;
}

int hc_run_controlled(const hc_params *p, const hc_controller *ctl, double dt,
                      size_t steps, double *final_theta)
{
    if (!p || !ctl || p->n < 1 || p->n > HC_MAX_SEGMENTS || !(dt > 0) || !final_theta)
        return -1;
    const int n = p->n;
    chain c;
    if (build_chain(p, &c) != 0)
        return -1;

    double theta[HC_MAX_SEGMENTS], omega[HC_MAX_SEGMENTS], u[HC_MAX_SEGMENTS];
    double acc[HC_MAX_SEGMENTS] = {0};
    const double two_pi = 6.283185307179586;
    for (size_t k = 0; k < steps; k++) {
        const double t = (double)k * dt;
        if (diverged(&c, n)) {
            free_chain(&c);
            return -2;
        }
        for (int i = 0; i < n; i++) {
            theta[i] = p->theta0[i] + dJointGetHingeAngle(c.joint[i]);
            omega[i] = dJointGetHingeAngleRate(c.joint[i]);
        }
        /* Fingertip, and each segment's J^T contribution, tip inwards: the
         * same operations, in the same order, as src/sim/kinematics.rs and
         * src/sim/control.rs of the root crate. */
        double tipx = 0.0, tipy = 0.0, ph = 0.0;
        for (int i = 0; i < n; i++) {
            ph += theta[i];
            tipx += p->length[i] * sin(ph);
            tipy += -p->length[i] * cos(ph);
        }
        const double rx = ctl->target_center[0];
        const double ry = ctl->target_center[1]
            - ctl->target_amplitude * sin(two_pi * ctl->target_frequency * t);
        const double fx = -ctl->k * (tipx - rx), fy = -ctl->k * (tipy - ry);
        ph = 0.0;
        for (int i = 0; i < n; i++) {
            ph += theta[i];
            u[i] = p->length[i] * (cos(ph) * fx + sin(ph) * fy);
        }
        for (int i = n - 2; i >= 0; i--)
            u[i] += u[i + 1];
        for (int i = 0; i < n; i++) {
            u[i] += -ctl->a[i] * (theta[i] - ctl->neutral[i]) - ctl->b[i] * omega[i];
            double tau = u[i];
            if (ctl->integral) {
                tau = u[i] + ctl->c[i] * acc[i];
                acc[i] += (ctl->integral == 1 ? u[i] : tau) * dt;
            }
            if (!(fabs(tau) <= HC_MAX_TORQUE)) { /* diverged (or a NaN gain): stop */
                free_chain(&c);
                return -2;
            }
            dJointAddHingeTorque(c.joint[i], tau);
        }
        dWorldStep(c.world, dt);
    }
    for (int i = 0; i < n; i++)
        final_theta[i] = p->theta0[i] + dJointGetHingeAngle(c.joint[i]);

    free_chain(&c);
    return 0;
}
