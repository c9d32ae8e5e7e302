"""The per-step cost of driving the arm from Python, against `reach run`.

Usage: python python/bench.py [REACH_BINARY]   (make bench-python)

Times, on the paper preset's 60-s run (60000 control steps of 1 ms) on ODE
and on the rigid engine:
- `reach run` as a process (REACH_BINARY, default target/release/reach),
  writing its CSV, as a user runs it;
- `tacit_reach.run`, the same simulation in this process, without a file;
- `Simulation.step` called from Python with a fixed torque (the extension's
  own cost per step), and the same through the native class alone, without
  the wrapper's check of the thread;
- `ReachEnv.step` (Gymnasium's API: the action array, the reward, the info
  dict) with a fixed action;
- `ReachEnv.step` driven by tacit learning written in Python
  (tacit_reach.controllers), the loop of the equivalence test.
Each is the best of REPEATS; the overhead per step is its time per step minus
`tacit_reach.run`'s. Build with `make python` (a release build) first: a debug
build's numbers mean nothing.
"""

import os
import subprocess
import sys
import tempfile
import time

import numpy as np

import tacit_reach as tr
from tacit_reach import controllers
from tacit_reach.env import ReachEnv

REPEATS = 5


def best(f):
    times = []
    for _ in range(REPEATS):
        start = time.perf_counter()
        f()
        times.append(time.perf_counter() - start)
    return min(times)


def main():
    reach = sys.argv[1] if len(sys.argv) > 1 else "target/release/reach"
    config = tr.Config.preset("paper")
    steps = round(config.duration / config.control_period)
    print(f"paper preset, {config.duration:g} s, {steps} control steps; best of {REPEATS}")
    print(f"{'':52} {'s':>7} {'steps/s':>10} {'us/step':>8} {'overhead us/step':>17}")
    for engine in ("ode", "rigid"):
        rows = []
        with tempfile.TemporaryDirectory() as d:
            out = os.path.join(d, "run.csv")
            rows.append((f"reach run --engine {engine} (process, CSV)", best(lambda: subprocess.run(
                [reach, "run", "--controller", "tacit", "--engine", engine, "--out", out],
                check=True, capture_output=True))))
        native = best(lambda: tr.run(config, controller="tacit", engine=engine))
        rows.append((f"tacit_reach.run ({engine})", native))

        sim = tr.Simulation(config, engine=engine)
        tau = [0.1, 0.05, 0.01]

        def raw():
            sim.reset()
            for _ in range(steps):
                sim.step(tau)

        rows.append((f"Simulation.step, fixed torque ({engine})", best(raw)))
        # The native class alone, without the wrapper's thread check: what
        # the check costs a step.
        bare = tr._native.Simulation(config, engine=engine)

        def native_raw():
            bare.reset()
            for _ in range(steps):
                bare.step(tau)

        rows.append((f"_native.Simulation.step, no thread check ({engine})", best(native_raw)))
        env = ReachEnv(config, engine=engine)
        action = np.array(tau)

        def gym_fixed():
            env.reset()
            for _ in range(steps):
                env.step(action)

        rows.append((f"ReachEnv.step, fixed action ({engine})", best(gym_fixed)))

        def gym_tacit():
            ctrl = controllers.tacit(config.gains(), config.lengths)
            obs, info = env.reset()
            for _ in range(steps):
                obs, _, _, _, info = env.step(ctrl.torque(obs, info["cos"], info["sin"]))

        rows.append((f"ReachEnv.step + tacit in Python ({engine})", best(gym_tacit)))
        for name, s in rows:
            per = s / steps * 1e6
            over = per - native / steps * 1e6
            print(f"{name:52} {s:7.3f} {steps / s:10.0f} {per:8.2f} {over:17.2f}")


if __name__ == "__main__":
    main()
