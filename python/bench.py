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
`tacit_reach.run`'s.

Then the vector environment at N = 16 sub-environments, per env-step (one
sub-environment's step), on random actions drawn once: the package's own
(`gymnasium.make_vec(id, num_envs=16)`, the ids' vector_entry_point) against
Gymnasium's SyncVectorEnv of lone ReachEnv (`vectorization_mode="sync"`), on
both engines, with the speed-up; and EnvPool's Pendulum-v1 with 16 envs on
one thread and Gymnasium's SyncVectorEnv of its Pendulum-v1, as the issue's
yardstick (EnvPool from the package index, installed by make bench-python). Build with `make python` (a release build) first: a debug
build's numbers mean nothing.
"""

import os
import subprocess
import sys
import tempfile
import time

import numpy as np

# Run as python/bench.py, Python puts python/ first on sys.path, where a
# `maturin develop` build (the tests' debug one) may sit beside the sources
# and shadow the installed release build: measure the installed package.
HERE = os.path.dirname(os.path.abspath(__file__))
sys.path = [p for p in sys.path if os.path.abspath(p or os.curdir) != HERE]

import tacit_reach as tr  # noqa: E402
from tacit_reach import controllers  # noqa: E402
from tacit_reach.env import ReachEnv  # noqa: E402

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
    print(f"tacit_reach from {os.path.dirname(tr.__file__)}")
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


VECTOR_ENVS = 16
VECTOR_STEPS = 2000


def per_env_step(env, actions, seeded=True) -> float:
    """The best of REPEATS of VECTOR_STEPS steps of `env` (reset first, not
    timed), in us per env-step."""

    def go():
        for a in actions:
            env.step(a)

    times = []
    for _ in range(REPEATS):
        env.reset(seed=0) if seeded else env.reset()
        start = time.perf_counter()
        go()
        times.append(time.perf_counter() - start)
    return min(times) / (len(actions) * actions.shape[1]) * 1e6


def vectors():
    import gymnasium as gym

    n = VECTOR_ENVS
    rng = np.random.default_rng(0)
    actions = rng.uniform(-2.0, 2.0, (VECTOR_STEPS, n, 3))
    print(f"\nvector environments, {n} sub-environments, {VECTOR_STEPS} steps; best of {REPEATS}")
    print(f"{'':60} {'us/env-step':>12} {'speed-up':>9}")
    for name in ("TacitReachRigid-v0", "TacitReach-v0"):
        own = gym.make_vec(name, num_envs=n)
        sync = gym.make_vec(name, num_envs=n, vectorization_mode="sync")
        t_own, t_sync = per_env_step(own, actions), per_env_step(sync, actions)
        print(f"{'SyncVectorEnv of ReachEnv, ' + name:60} {t_sync:12.2f}")
        print(f"{'ReachVectorEnv (vector_entry_point), ' + name:60} {t_own:12.2f} {t_sync / t_own:8.1f}x")
    pendulum = rng.uniform(-2.0, 2.0, (VECTOR_STEPS, n, 1)).astype(np.float32)
    sync = gym.make_vec("Pendulum-v1", num_envs=n, vectorization_mode="sync")
    print(f"{'SyncVectorEnv of Pendulum-v1':60} {per_env_step(sync, pendulum):12.2f}")
    try:
        import envpool
    except ImportError:
        print(f"{'EnvPool Pendulum-v1':60} {'(envpool not installed)':>12}")
        return
    # EnvPool takes its seed when made (reset(seed=) is ignored, with a warning).
    pool = envpool.make(
        "Pendulum-v1", env_type="gymnasium", num_envs=n, batch_size=n, num_threads=1, seed=0
    )
    print(f"{'EnvPool Pendulum-v1, 1 thread (envpool ' + envpool.__version__ + ')':60} "
          f"{per_env_step(pool, pendulum, seeded=False):12.2f}")


if __name__ == "__main__":
    main()
    vectors()
