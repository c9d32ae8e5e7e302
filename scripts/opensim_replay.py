"""Replays a time series open loop in OpenSim: loads an OpenSim model
written by `reach model export --format osim`, adds an ideal torque
actuator (a CoordinateActuator, optimal force 1 N m) on each coordinate,
starts from the series' first state, and integrates with Simbody's
error-controlled integrator (OpenSim's Manager, Runge-Kutta-Merson) over
each control period [t_k, t_k+1) with row k's torques held (the series'
zero-order hold: its row k is the state at t_k and the torque applied over
the period that follows). The integrator is restarted at every period's
start, so that no step straddles a change of torque. Prints the largest
difference (rad) between OpenSim's joint angles and the series' at every
row after the first, then the time (s) at which it occurred. Used by
tests/opensim.rs; run as
    python opensim_replay.py MODEL.osim SERIES.csv ACCURACY
"""
import csv
import sys

import opensim as osim


def main(model_path, csv_path, accuracy):
    osim.Logger.setLevelString("Warn")
    model = osim.Model(model_path)
    coords = model.getCoordinateSet()
    n = coords.getSize()
    actuators = []
    for i in range(n):
        a = osim.CoordinateActuator(coords.get(i).getName())
        a.setName(f"tau{i + 1}")
        a.setOptimalForce(1.0)
        a.setMinControl(-1e12)
        a.setMaxControl(1e12)
        model.addForce(a)
        actuators.append(a)
    state = model.initSystem()
    with open(csv_path) as f:
        rows = list(csv.DictReader(f))
    t = [float(r["t"]) for r in rows]
    theta = [[float(r[f"theta{i + 1}"]) for i in range(n)] for r in rows]
    omega = [[float(r[f"omega{i + 1}"]) for i in range(n)] for r in rows]
    tau = [[float(r[f"tau{i + 1}"]) for i in range(n)] for r in rows]
    for i in range(n):
        coords.get(i).setValue(state, theta[0][i], False)
        coords.get(i).setSpeedValue(state, omega[0][i])
        actuators[i].overrideActuation(state, True)
    state.setTime(t[0])
    model.assemble(state)
    worst, when = 0.0, t[0]
    for k in range(len(rows) - 1):
        for i in range(n):
            actuators[i].setOverrideActuation(state, tau[k][i])
        manager = osim.Manager(model)
        manager.setIntegratorMethod(osim.Manager.IntegratorMethod_RungeKuttaMerson)
        manager.setIntegratorAccuracy(accuracy)
        manager.initialize(state)
        # A copy: what integrate returns lives in the manager.
        state = osim.State(manager.integrate(t[k + 1]))
        for i in range(n):
            d = abs(coords.get(i).getValue(state) - theta[k + 1][i])
            if d > worst:
                worst, when = d, t[k + 1]
    print(f"{worst:.3e} {when}")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], float(sys.argv[3]))
