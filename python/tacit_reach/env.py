"""A Gymnasium environment of the arm: :class:`ReachEnv`.

One step is one control period of ``reach run`` (1 ms in the paper preset):
the action, the three joint torques (N m), is held over the period on ODE or
the rigid engine through :class:`tacit_reach.Simulation`, the same per-step
loop as ``reach run``'s driver. An episode is one run of the configuration
(``sim.duration``; 60 s, 60000 steps, in the paper preset); it ends
*truncated* at the final time (Gymnasium's time limit), never terminated.

Observation (float64): theta_1..n (rad), omega_1..n (rad/s), the fingertip
(x, y in m) and the target (x, y in m), the frame of docs/model.md (x
forward, y up, the shoulder at the origin).

The observation space bounds the fingertip by the arm's reach (the sum of
the segment lengths, m) and the target by its centre plus and minus its
amplitude; the angles and rates are unbounded (the joints have no stops).

Action (float64): the joint torques tau_1..n (N m), clipped to
[-torque_bound, torque_bound] (default 20 N m per joint, about twice the
largest torque of the paper's runs). With ``normalize_actions=True`` the
action space is float32 in [-1, 1] instead, what most agents expect, and
the torque is the action (clipped to [-1, 1], in float64) times
``torque_bound``; the default keeps the torques in N m, bit for bit as
before.

Reward, by default, of the step from t_k to t_k + dt::

    r_k = -(|x_k - r_k| + energy_weight * sum_i |tau_i omega_i(t_k)|) * dt

the tracking error (m) at t_k plus the weighted power (W) of the torque held
over the step, each integrated over the step, so that the return is minus the
integral of the tracking error (m s) minus ``energy_weight`` times the work
|W| (J) that ``reach``'s energy E = 2 pi * |W| counts. ``energy_weight``
(m s per J) defaults to 0.01. Pass ``reward=f`` for another:
``f(observation, action, next_observation, info) -> float``.

``info`` holds "t" (s) and "step" of the new observation, and "cos" and
"sin", each segment's direction as the engine computed it, which a
controller needs for the Jacobian (see :mod:`tacit_reach.controllers`).

``reset(seed=...)`` seeds ``self.np_random``; the arm starts at rest in the
configuration's initial posture, or, with ``start_spread_deg`` (at most 30
deg; 0 by default and in the registered ids), with each joint's angle drawn
uniformly within +- that of it from ``np_random`` (``reset(seed=k)`` then
gives the same posture every time; ``options={"start_spread_deg": x}`` sets
one episode's). The target starts at the paper's phase (at its centre at t = 0,
moving down), or, with ``random_target_phase=True`` (off in the
registered ids), at a phase drawn uniformly in [0, 360) deg from
``np_random`` after the posture (the task's time shifted by that part of its
period; ``options={"target_phase_deg": x}`` sets one episode's, 0 to 360).
``reach``'s own runs always start at the paper's phase.

``render_mode="rgb_array"`` makes ``render()`` return the arm at the last
observation, drawn by the project's own renderer (``reach animate``'s
frame: 480 x 480 RGB, uint8), with the target and the fingertip's trail
over the last cycle; it records the series for the trail (``record=True``).
These are the frames Gymnasium's ``RecordVideo`` wrapper films (with
moviepy installed; tested).

A step the engine cannot take (the arm diverging, such as a joint spun
past the rigid engine's 1e4 rad/s under full torque) ends the episode as
*terminated*, its message in ``info["error"]`` (``info["t"]`` NaN, ``info["step"]`` -1) and the last observation
returned, so that a training loop goes on with ``reset()``;
``terminate_on_divergence=False`` raises :class:`tacit_reach.SimulationError`
instead. An action that is not finite raises ``ValueError``.

Pickling, ``copy.copy`` and ``copy.deepcopy`` give an environment of the same
configuration and options that starts anew (an ODE world cannot cross
processes): call ``reset()`` on the copy. So ``AsyncVectorEnv`` with the
``spawn`` context works (tested), as should Stable-Baselines3's
``SubprocVecEnv``, which pickles its environment functions the same way
(not tested here); a ``reward`` function must itself pickle for that.
"""

from __future__ import annotations

import copy
import math
from typing import Callable, Optional

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ._native import Config, SimulationError
from .simulation import Simulation

RewardFn = Callable[[np.ndarray, np.ndarray, np.ndarray, dict], float]

#: The largest spread of a randomised start posture (deg, each joint).
MAX_START_SPREAD_DEG = 30.0


def spread_deg(value) -> float:
    """The start posture's spread (deg), checked: in [0, MAX_START_SPREAD_DEG]."""
    v = float(value)
    if not (np.isfinite(v) and 0.0 <= v <= MAX_START_SPREAD_DEG):
        raise ValueError(f"start_spread_deg: {value!r} must be in [0, {MAX_START_SPREAD_DEG}] (deg)")
    return v


#: What ``reset(options=...)`` takes.
RESET_OPTIONS = ("start_spread_deg", "target_phase_deg")


def check_options(options: Optional[dict]) -> dict:
    """``options`` of a reset, refusing a key it does not know."""
    options = options or {}
    unknown = set(options) - set(RESET_OPTIONS)
    if unknown:
        raise ValueError(
            f"reset options: {sorted(unknown)} unknown (known: {', '.join(RESET_OPTIONS)})"
        )
    return options


def phase_deg(value) -> float:
    """A target phase (deg), checked: in [0, 360]."""
    v = float(value)
    if not (np.isfinite(v) and 0.0 <= v <= 360.0):
        raise ValueError(f"target_phase_deg: {value!r} must be in [0, 360] (deg)")
    return v


def start_phase(given, random_phase: bool, rng: np.random.Generator) -> float:
    """An episode's target phase (deg): ``given`` when not None, else drawn
    uniformly in [0, 360) from ``rng`` when ``random_phase``, else 0."""
    if given is not None:
        return phase_deg(given)
    return float(rng.uniform(0.0, 360.0)) if random_phase else 0.0


def start_config(config: Config, spread: float, rng: np.random.Generator) -> Config:
    """An episode's configuration: ``config`` itself for ``spread`` 0, else
    with each joint's initial angle drawn uniformly within +-``spread`` deg
    of ``config``'s from ``rng`` (a new configuration, checked as any is)."""
    if spread <= 0.0:
        return config
    base = np.asarray(config.get("arm.initial_angles_deg"), dtype=np.float64)
    drawn = base + rng.uniform(-spread, spread, base.shape)
    return config.with_overrides({"arm.initial_angles_deg": drawn.tolist()})


def observation_box(config: Config, lengths, n: int) -> spaces.Box:
    """The observation space of ``n`` joints: theta and omega unbounded; the
    fingertip within the reach (the sum of ``lengths``), the target within
    its centre +- amplitude (m), each widened by a relative 1e-9 so that
    round-off cannot step outside."""
    reach = sum(lengths) * (1 + 1e-9)
    cx, cy = config.get("target.center")
    amp = abs(config.get("target.amplitude"))
    slack = 1e-9 * max(abs(cx), abs(cy), amp, 1.0)
    low = np.full(2 * n + 4, -np.inf)
    high = np.full(2 * n + 4, np.inf)
    low[2 * n : 2 * n + 2], high[2 * n : 2 * n + 2] = -reach, reach
    low[2 * n + 2 : 2 * n + 4] = [cx - slack, cy - amp - slack]
    high[2 * n + 2 : 2 * n + 4] = [cx + slack, cy + amp + slack]
    return spaces.Box(low, high, (2 * n + 4,), np.float64)


class ReachEnv(gym.Env):
    """The arm of ``config`` (default: the paper preset) on ``engine``
    ("ode" or "rigid"; default the configuration's ``sim.engine``).

    ``record=True`` keeps the episode's series, as ``Run.series``
    (:meth:`series`); the per-cycle metrics (:meth:`cycles`) are always
    measured.
    """

    # render_fps: a frame per control step (the instance's own, set below).
    metadata = {"render_modes": ["rgb_array"], "render_fps": 1000}

    def __init__(
        self,
        config: Optional[Config] = None,
        engine: Optional[str] = None,
        torque_bound: float = 20.0,
        energy_weight: float = 0.01,
        reward: Optional[RewardFn] = None,
        record: bool = False,
        normalize_actions: bool = False,
        render_mode: Optional[str] = None,
        terminate_on_divergence: bool = True,
        start_spread_deg: float = 0.0,
        random_target_phase: bool = False,
    ):
        self.start_spread_deg = spread_deg(start_spread_deg)
        self.random_target_phase = bool(random_target_phase)
        if not (np.isfinite(torque_bound) and torque_bound > 0):
            raise ValueError(f"torque_bound: {torque_bound!r} must be finite and > 0 (N m)")
        if not (np.isfinite(energy_weight) and energy_weight >= 0):
            raise ValueError(f"energy_weight: {energy_weight!r} must be finite and >= 0 (m s/J)")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode: {render_mode!r} must be None or 'rgb_array'")
        self.render_mode = render_mode
        self.terminate_on_divergence = bool(terminate_on_divergence)
        self.config = config if config is not None else Config.preset("paper")
        # A frame draws the fingertip's trail from the recorded series.
        record = record or render_mode == "rgb_array"
        self.sim = Simulation(self.config, engine=engine, record=record)
        n = self.sim.joints
        self.torque_bound = float(torque_bound)
        self.energy_weight = float(energy_weight)
        self.reward_fn = reward
        self.normalize_actions = bool(normalize_actions)
        self.dt = self.sim.control_period
        # A frame per step, played at the simulation's own pace.
        self.metadata = {**self.metadata, "render_fps": round(1.0 / self.dt)}
        if self.normalize_actions:
            self.action_space = spaces.Box(-1.0, 1.0, (n,), np.float32)
        else:
            self.action_space = spaces.Box(-self.torque_bound, self.torque_bound, (n,), np.float64)
        self.observation_space = observation_box(self.config, self.sim.lengths, n)
        self._obs: Optional[np.ndarray] = None

    def _start(self, spread: float) -> None:
        """The simulation of this episode (see :func:`start_config`)."""
        if spread > 0.0:
            config = start_config(self.config, spread, self.np_random)
            if config != self.sim.config:
                self.sim = Simulation(config, engine=self.sim.engine, record=self.sim.record)
        elif self.sim.config != self.config:
            self.sim = Simulation(self.config, engine=self.sim.engine, record=self.sim.record)

    def __copy__(self) -> "ReachEnv":
        # A shallow copy sharing the simulation would let one reset the
        # other's episode: the copy gets a new simulation, as a pickle does.
        new = type(self).__new__(type(self))
        new.__dict__.update(self.__getstate__())
        new.sim = copy.copy(self.sim)
        return new

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        # The simulation pickles as a new one; the episode does not travel.
        state["_obs"] = None
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)

    def _info(self) -> dict:
        cos, sin = self.sim.pose()
        return {"t": self.sim.t, "step": self.sim.step_index, "cos": cos, "sin": sin}

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        """Starts an episode. ``options`` may hold ``"start_spread_deg"``,
        this episode's spread of the start posture (default: the
        environment's ``start_spread_deg``), and ``"target_phase_deg"``,
        its target's phase (default: drawn with ``random_target_phase``,
        else 0)."""
        super().reset(seed=seed)
        options = check_options(options)
        self._start(spread_deg(options.get("start_spread_deg", self.start_spread_deg)))
        phase = start_phase(
            options.get("target_phase_deg"), self.random_target_phase, self.np_random
        )
        self._obs = self.sim.reset(phase)
        return self._obs, self._info()

    def step(self, action):
        if self._obs is None:
            raise RuntimeError("call reset() before step()")
        if self.normalize_actions:
            tau = np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0) * self.torque_bound
        else:
            tau = np.clip(
                np.asarray(action, dtype=np.float64), -self.torque_bound, self.torque_bound
            )
        if not np.all(np.isfinite(tau)):
            raise ValueError(f"action: {action!r} must be finite")
        before = self._obs
        try:
            self._obs = self.sim.step(tau.tolist())
        except SimulationError as e:
            if not self.terminate_on_divergence:
                raise
            # The arm left what the engine integrates (such as a joint
            # spinning past 1e4 rad/s): a terminal state, the episode over
            # until reset(); the observation is the last one it had.
            self._obs = None
            info = {"t": math.nan, "step": -1, "error": str(e)}
            return before, self._reward(before, tau, before, info), True, False, info
        info = self._info()
        reward = self._reward(before, tau, self._obs, info)
        return self._obs, reward, False, self.sim.done, info

    def _reward(self, before: np.ndarray, tau: np.ndarray, after: np.ndarray, info: dict) -> float:
        """The step's reward: ``reward(before, tau, after, info)`` when
        given, else :meth:`default_reward` of the state before it."""
        if self.reward_fn is not None:
            return float(self.reward_fn(before, tau, after, info))
        return self.default_reward(before, tau)

    def default_reward(self, observation: np.ndarray, action: np.ndarray) -> float:
        """-(|x - r| + energy_weight * sum |tau_i omega_i|) * dt at the state
        ``observation`` under the torques ``action``."""
        n = self.sim.joints
        o = observation.tolist()
        # In this order, so that the vector environment's native code gives
        # the same bits (math.hypot and sum() differ across Python versions).
        ex, ey = o[2 * n] - o[2 * n + 2], o[2 * n + 1] - o[2 * n + 3]
        error = math.sqrt(ex * ex + ey * ey)
        power = 0.0
        for t, w in zip(action.tolist(), o[n : 2 * n]):
            power += abs(t * w)
        return -(error + self.energy_weight * power) * self.dt

    def render(self) -> Optional[np.ndarray]:
        """With ``render_mode="rgb_array"``, the arm at the last observation
        as ``reach animate`` draws it (the target, the fingertip's trail over
        the last cycle): a (480, 480, 3) uint8 array; None otherwise."""
        if self.render_mode != "rgb_array":
            return None
        if self._obs is None:
            raise RuntimeError("call reset() before render()")
        return self.sim.render()

    def series(self) -> Optional[dict]:
        """The episode's series (with ``record=True``), as ``Run.series``."""
        return self.sim.series()

    def cycles(self) -> dict:
        """The metrics of the episode's complete cycles, as ``Run.cycles``."""
        return self.sim.cycles()
