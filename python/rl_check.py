"""A real agent library on the registered environment: Stable-Baselines3's
PPO through SubprocVecEnv (workers started with ``spawn``, so the
environment travels by pickle) on ``TacitReachRigid-v0`` with normalised
actions, then the trained policy driving a lone environment.

Usage: python python/rl_check.py   (make rl-check, outside make test: SB3
pulls PyTorch, a download of some gigabytes; see the Makefile)

It checks what an RL user leans on, not that PPO learns the task in a few
thousand steps: the run completes, its returns are finite, the policy's
actions lie in the action space, and a saved and reloaded model acts the
same.
"""

import os
import sys
import tempfile
import time

import gymnasium as gym
import numpy as np
from stable_baselines3 import PPO
from stable_baselines3.common.env_checker import check_env
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import SubprocVecEnv

import tacit_reach  # noqa: F401  (registers the ids)

ID = "TacitReachRigid-v0"
STEPS = 4096


def main() -> int:
    start = time.perf_counter()
    check_env(gym.make(ID, normalize_actions=True).unwrapped)
    envs = make_vec_env(
        ID,
        n_envs=2,
        seed=0,
        vec_env_cls=SubprocVecEnv,
        vec_env_kwargs={"start_method": "spawn"},
        env_kwargs={"normalize_actions": True},
    )
    model = PPO("MlpPolicy", envs, n_steps=1024, batch_size=256, seed=0, device="cpu", verbose=0)
    model.learn(total_timesteps=STEPS)
    envs.close()
    env = gym.make(ID, normalize_actions=True)
    obs, _ = env.reset(seed=1)
    total = 0.0
    for _ in range(500):
        action, _ = model.predict(obs, deterministic=True)
        assert env.action_space.contains(action), action
        obs, reward, terminated, truncated, _ = env.step(action)
        total += reward
        assert not terminated
    assert np.isfinite(total), total
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "ppo")
        model.save(path)
        again = PPO.load(path, device="cpu")
        probe, _ = gym.make(ID, normalize_actions=True).reset(seed=2)
        a1, _ = model.predict(probe, deterministic=True)
        a2, _ = again.predict(probe, deterministic=True)
        assert np.array_equal(a1, a2)
    print(
        f"rl-check: PPO ({STEPS} steps, SubprocVecEnv of 2 spawned workers) on {ID}: "
        f"ran; a 500-step greedy rollout returned {total:.4f}; "
        f"saved and reloaded alike; {time.perf_counter() - start:.1f} s"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
