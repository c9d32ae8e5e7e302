/* See hinge_chain.h. The call order here is the contract that the Rust arm
 * builder (src/engine/ode_arm.rs) follows, so that both produce the same bits. */
#include "hinge_chain.h"

#include <math.h>
#include <ode/ode.h>

int hc_run(const hc_params *p, double dt, int substeps, size_t steps,
           const double *torques, double *out)
{
    if (!p || p->n < 1 || p->n > HC_MAX_SEGMENTS || !(dt > 0) || substeps < 1 || !torques || !out)
        return -1;

    const int n = p->n;
    dWorldID world = dWorldCreate();
    /* ODE's default stepping implementation is process-global and not
     * thread-safe; a world of its own lets references run in parallel. */
    dThreadingImplementationID threading = dThreadingAllocateSelfThreadedImplementation();
    if (!threading) {
        dWorldDestroy(world);
        return -1;
    }
    dWorldSetStepThreadingImplementation(world, dThreadingImplementationGetFunctions(threading), threading);
    dWorldSetGravity(world, p->gravity[0], p->gravity[1], p->gravity[2]);
    dWorldSetERP(world, p->erp);
    dWorldSetCFM(world, p->cfm);

    dBodyID body[HC_MAX_SEGMENTS];
    dJointID joint[HC_MAX_SEGMENTS];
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

        body[i] = dBodyCreate(world);
        dMass m;
        dMassSetParameters(&m, p->mass[i], 0.0, 0.0, 0.0,
                           p->inertia[i], p->inertia[i], p->inertia[i], 0.0, 0.0, 0.0);
        dBodySetMass(body[i], &m);
        dBodySetPosition(body[i], px + d * ux, py + d * uy, 0.0);

        px = px + p->length[i] * ux;
        py = py + p->length[i] * uy;
    }
    for (int i = 0; i < n; i++) {
        joint[i] = dJointCreateHinge(world, 0);
        dJointAttach(joint[i], body[i], i > 0 ? body[i - 1] : 0);
        dJointSetHingeAnchor(joint[i], joint_x[i], joint_y[i], 0.0);
        dJointSetHingeAxis(joint[i], 0.0, 0.0, 1.0);
    }

    for (size_t k = 0; k < steps; k++) {
        for (int s = 0; s < substeps; s++) {
            /* Diverged: stop before a runaway state makes ODE abort. */
            for (int i = 0; i < n; i++) {
                if (!(fabs(dJointGetHingeAngleRate(joint[i])) <= 1e4)) {
                    dWorldDestroy(world);
                    dThreadingFreeImplementation(threading);
                    return -2;
                }
            }
            for (int i = 0; i < n; i++)
                dJointAddHingeTorque(joint[i], torques[k * (size_t)n + (size_t)i]);
            if (p->quick_step)
                dWorldQuickStep(world, dt);
            else
                dWorldStep(world, dt);
        }
        double *row = out + k * (size_t)n * HC_VALUES_PER_JOINT;
        for (int i = 0; i < n; i++) {
            const dReal *pos = dBodyGetPosition(body[i]);
            row[HC_VALUES_PER_JOINT * i + 0] = dJointGetHingeAngle(joint[i]);
            row[HC_VALUES_PER_JOINT * i + 1] = dJointGetHingeAngleRate(joint[i]);
            row[HC_VALUES_PER_JOINT * i + 2] = pos[0];
            row[HC_VALUES_PER_JOINT * i + 3] = pos[1];
        }
    }

    dWorldDestroy(world);
    dThreadingFreeImplementation(threading);
    return 0;
}

int hc_run_controlled(const hc_params *p, const hc_controller *ctl, double dt,
                      size_t steps, double *final_theta)
{
    if (!p || !ctl || p->n < 1 || p->n > HC_MAX_SEGMENTS || !(dt > 0) || !final_theta)
        return -1;

    const int n = p->n;
    dWorldID world = dWorldCreate();
    dThreadingImplementationID threading = dThreadingAllocateSelfThreadedImplementation();
    if (!threading) {
        dWorldDestroy(world);
        return -1;
    }
    dWorldSetStepThreadingImplementation(world, dThreadingImplementationGetFunctions(threading), threading);
    dWorldSetGravity(world, p->gravity[0], p->gravity[1], p->gravity[2]);
    dWorldSetERP(world, p->erp);
    dWorldSetCFM(world, p->cfm);

    dBodyID body[HC_MAX_SEGMENTS];
    dJointID joint[HC_MAX_SEGMENTS];
    double joint_x[HC_MAX_SEGMENTS], joint_y[HC_MAX_SEGMENTS];
    double phi = 0.0, px = 0.0, py = 0.0;
    for (int i = 0; i < n; i++) {
        phi = phi + p->theta0[i];
        const double ux = sin(phi), uy = -cos(phi);
        const double d = p->com[i] * p->length[i];
        joint_x[i] = px;
        joint_y[i] = py;
        body[i] = dBodyCreate(world);
        dMass m;
        dMassSetParameters(&m, p->mass[i], 0.0, 0.0, 0.0,
                           p->inertia[i], p->inertia[i], p->inertia[i], 0.0, 0.0, 0.0);
        dBodySetMass(body[i], &m);
        dBodySetPosition(body[i], px + d * ux, py + d * uy, 0.0);
        px = px + p->length[i] * ux;
        py = py + p->length[i] * uy;
    }
    for (int i = 0; i < n; i++) {
        joint[i] = dJointCreateHinge(world, 0);
        dJointAttach(joint[i], body[i], i > 0 ? body[i - 1] : 0);
        dJointSetHingeAnchor(joint[i], joint_x[i], joint_y[i], 0.0);
        dJointSetHingeAxis(joint[i], 0.0, 0.0, 1.0);
    }

    double theta[HC_MAX_SEGMENTS], omega[HC_MAX_SEGMENTS], u[HC_MAX_SEGMENTS];
    double acc[HC_MAX_SEGMENTS] = {0};
    const double two_pi = 6.283185307179586;
    for (size_t k = 0; k < steps; k++) {
        const double t = (double)k * dt;
        for (int i = 0; i < n; i++) {
            theta[i] = p->theta0[i] + dJointGetHingeAngle(joint[i]);
            omega[i] = dJointGetHingeAngleRate(joint[i]);
            if (!(fabs(omega[i]) <= 1e4)) { /* diverged: stop before ODE aborts */
                dWorldDestroy(world);
                dThreadingFreeImplementation(threading);
                return -2;
            }
        }
        /* Fingertip, and each segment's J^T contribution, tip inwards. */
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
            if (!(fabs(tau) <= 1e9)) { /* diverged (or a NaN gain): stop */
                dWorldDestroy(world);
                dThreadingFreeImplementation(threading);
                return -2;
            }
            dJointAddHingeTorque(joint[i], tau);
        }
        dWorldStep(world, dt);
    }
    for (int i = 0; i < n; i++)
        final_theta[i] = p->theta0[i] + dJointGetHingeAngle(joint[i]);

    dWorldDestroy(world);
    dThreadingFreeImplementation(threading);
    return 0;
}
