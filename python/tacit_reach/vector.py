"""A vector environment of the arm: :class:`ReachVectorEnv`, ``num_envs``
copies of :class:`tacit_reach.env.ReachEnv` stepped together in one native
call, Gymnasium's ``VectorEnv`` API (1.x).

``gymnasium.make_vec("TacitReachRigid-v0", num_envs=16)`` gives it (the
registered ids' ``vector_entry_point``; ``vectorization_mode="sync"`` gives
Gymnasium's ``SyncVectorEnv`` of lone environments instead). On the rigid
engine with semi-implicit Euler and a 3-segment arm, as in the registered
rigid id, the arms go four to a lane group of the batched engine and the
step releases the GIL; on ODE (``TacitReach-v0``) or another arm each arm is
a lone simulation's, stepped in turn in the same call with the GIL held (an
ODE arm may not leave the thread of its world).

Each sub-environment is the lone environment: under the same actions and
seeds, sub-environment j gives the bits of ``ReachEnv`` (the observations,
the default reward, terminated and truncated) reset with ``seed + j``, as
Gymnasium's own vector environments seed theirs, and autoresets as they do
(``AutoresetMode.NEXT_STEP``: the step after an episode ends resets that
sub-environment, ignores its action, and returns its first observation with
reward 0). ``max_episode_steps`` truncates as Gymnasium's ``TimeLimit``: through
``gymnasium.make_vec`` the registered ids give 10,000 control steps, also
for ``max_episode_steps=None``, as ``gymnasium.make`` does, and ``-1`` turns
the limit off; made directly, None or -1 leave the configuration's
``sim.duration`` as the only end.

Spaces: ``single_observation_space`` and ``single_action_space`` are the lone
environment's; ``observation_space`` and ``action_space`` are batched
(``(num_envs, 2 n + 4)`` and ``(num_envs, n)``). ``infos`` holds, per
sub-environment, ``"t"`` (s) and ``"step"``, and ``"cos"`` and ``"sin"`` as
``(num_envs, n)`` float arrays (a lone environment's lists, stacked), each
with Gymnasium's ``"_key"`` mask; a sub-environment that diverged has its
message in ``"error"`` (an object array), its ``"t"`` and ``"step"`` NaN and
-1, and ends terminated (``terminate_on_divergence=False`` raises
:class:`tacit_reach.SimulationError` instead, after the other arms have
stepped).

The default reward only (``energy_weight``): a reward function of Python
would cost the Python call per sub-environment that the vector environment
saves; wrap the vector environment, or use ``SyncVectorEnv`` of lone
environments with ``reward=``. No rendering (``render_mode`` None).

Pickling and ``copy.copy``/``copy.deepcopy`` give a vector environment of the
same configuration and options that starts anew: call ``reset()``. It is
used from the thread that made it (else :class:`tacit_reach.SimulationError`).
"""

from __future__ import annotations

from threading import current_thread
from typing import Any, Optional, Sequence, Union

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import _native
from ._native import Config, SimulationError
from .env import (
    MAX_START_SPREAD_DEG,
    check_options,
    observation_box,
    spread_deg,
    start_config,
    start_phase,
)


class ReachVectorEnv(VectorEnv):
    """``num_envs`` arms of ``config`` (default: the paper preset) on
    ``engine`` ("ode" or "rigid"; default the configuration's
    ``sim.engine``); ``torque_bound``, ``energy_weight``,
    ``normalize_actions``, ``terminate_on_divergence`` and
    ``start_spread_deg`` and ``random_target_phase`` as
    :class:`tacit_reach.env.ReachEnv`'s."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(
        self,
        num_envs: int = 1,
        config: Optional[Config] = None,
        engine: Optional[str] = None,
        torque_bound: float = 20.0,
        energy_weight: float = 0.01,
        normalize_actions: bool = False,
        terminate_on_divergence: bool = True,
        start_spread_deg: float = 0.0,
        random_target_phase: bool = False,
        max_episode_steps: Optional[int] = None,
        render_mode: Optional[str] = None,
    ):
        self._args = dict(
            num_envs=num_envs,
            config=config,
            engine=engine,
            torque_bound=torque_bound,
            energy_weight=energy_weight,
            normalize_actions=normalize_actions,
            terminate_on_divergence=terminate_on_divergence,
            start_spread_deg=start_spread_deg,
            random_target_phase=random_target_phase,
            max_episode_steps=max_episode_steps,
            render_mode=render_mode,
        )
        if render_mode is not None:
            raise ValueError(f"render_mode: {render_mode!r} must be None (no rendering)")
        if not (np.isfinite(torque_bound) and torque_bound > 0):
            raise ValueError(f"torque_bound: {torque_bound!r} must be finite and > 0 (N m)")
        if not (np.isfinite(energy_weight) and energy_weight >= 0):
            raise ValueError(f"energy_weight: {energy_weight!r} must be finite and >= 0 (m s/J)")
        if max_episode_steps == -1:
            # Gymnasium's make: -1 turns the time limit off.
            max_episode_steps = None
        if max_episode_steps is not None and not (
            isinstance(max_episode_steps, (int, np.integer)) and max_episode_steps >= 1
        ):
            raise ValueError(
                f"max_episode_steps: {max_episode_steps!r} must be an integer >= 1, -1 or None"
            )
        self.start_spread_deg = spread_deg(start_spread_deg)
        self.random_target_phase = bool(random_target_phase)
        # Whether episodes start from the sub-environments' generators
        # (otherwise the native step makes its autoresets itself).
        self._drawn = self.start_spread_deg > 0.0 or self.random_target_phase
        self.config = config if config is not None else Config.preset("paper")
        self._owner = current_thread()
        # The options are checked, and the actions turned into torques, by
        # the native simulation, as the lone environment does in Python.
        self._sim = _native.VectorSimulation(
            self.config,
            int(num_envs),
            engine=engine,
            torque_bound=float(torque_bound),
            normalize_actions=bool(normalize_actions),
            energy_weight=float(energy_weight),
            max_episode_steps=None if max_episode_steps is None else int(max_episode_steps),
        )
        self.num_envs = self._sim.num_envs
        # Read once here: the native object answers on its own thread only.
        self._engine, self._batched = self._sim.engine, self._sim.batched
        n = self._sim.joints
        self.torque_bound = float(torque_bound)
        self.energy_weight = float(energy_weight)
        self.normalize_actions = bool(normalize_actions)
        self.terminate_on_divergence = bool(terminate_on_divergence)
        self.max_episode_steps = None if max_episode_steps is None else int(max_episode_steps)
        self.render_mode = None
        self.dt = self._sim.control_period
        if self.normalize_actions:
            self.single_action_space = spaces.Box(-1.0, 1.0, (n,), np.float32)
        else:
            self.single_action_space = spaces.Box(
                -self.torque_bound, self.torque_bound, (n,), np.float64
            )
        self.single_observation_space = observation_box(self.config, self._sim.lengths, n)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self._rngs: list = [None] * self.num_envs
        self._started = False
        # With a spread start posture, the sub-environments whose episode
        # ended at the last step (reset here, from their generators, before
        # the next step; otherwise the native step resets them itself).
        self._pending: Optional[np.ndarray] = None

    @property
    def engine(self) -> str:
        """The engine: "ode" or "rigid"."""
        return self._engine

    @property
    def batched(self) -> bool:
        """Whether the arms step in the batched engine's lanes."""
        return self._batched

    def _check_thread(self) -> None:
        if current_thread() is not self._owner:
            raise SimulationError(
                f"a ReachVectorEnv is used only from the thread that made it "
                f"({self._owner.name}); this is {current_thread().name}: make one per thread"
            )

    def _reset_one(self, j: int, spread: float, phase=None, autoreset: bool = False) -> None:
        """Sub-environment j's new episode, its posture and target phase
        drawn from its own generator as the lone environment draws them."""
        if self._rngs[j] is None:
            self._rngs[j], _ = seeding.np_random(None)
        config = start_config(self.config, spread, self._rngs[j])
        phase = start_phase(phase, self.random_target_phase, self._rngs[j])
        self._sim.reset(j, None if config is self.config else config, autoreset, phase)

    def reset(
        self,
        *,
        seed: Optional[Union[int, Sequence[Optional[int]]]] = None,
        options: Optional[dict] = None,
    ):
        """Resets every sub-environment: sub-environment j seeded with
        ``seed + j`` (or ``seed[j]`` from a list; None keeps its generator).
        ``options`` may hold ``"start_spread_deg"`` and
        ``"target_phase_deg"``, as the lone environment's (for every
        sub-environment, this reset only), and Gymnasium's ``"reset_mask"``
        (a bool array of ``num_envs``): then only those sub-environments are
        reset, the others keep their episodes, and the infos' masks name the
        reset ones."""
        self._check_thread()
        options = dict(options or {})
        mask = self._reset_mask(options.pop("reset_mask", None))
        options = check_options(options)
        spread = spread_deg(options.get("start_spread_deg", self.start_spread_deg))
        phase = options.get("target_phase_deg")
        if seed is None:
            seeds = [None] * self.num_envs
        elif isinstance(seed, (int, np.integer)):
            seeds = [int(seed) + j for j in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"seed: {len(seeds)} seeds for {self.num_envs} sub-environments")
        if mask is not None and not self._started:
            raise RuntimeError("call reset() without reset_mask first")
        chosen = range(self.num_envs) if mask is None else np.flatnonzero(mask)
        for j in chosen:
            if seeds[j] is not None:
                self._rngs[j], _ = seeding.np_random(seeds[j])
            self._reset_one(int(j), spread, phase)
        self._started = True
        if mask is None:
            self._pending = None
        elif self._pending is not None:
            self._pending[mask] = False
        obs, cos, sin, t, step = self._sim.state()
        return obs, self._infos(t, step, cos, sin, [], mask)

    def _reset_mask(self, mask) -> Optional[np.ndarray]:
        """Gymnasium's reset_mask, checked as SyncVectorEnv checks it."""
        if mask is None:
            return None
        if not isinstance(mask, np.ndarray) or mask.dtype != np.bool_:
            raise TypeError(f"options['reset_mask']: {mask!r} must be a numpy bool array")
        if mask.shape != (self.num_envs,):
            raise ValueError(
                f"options['reset_mask']: shape {mask.shape} must be ({self.num_envs},)"
            )
        if not mask.any():
            raise ValueError("options['reset_mask'] must hold at least one True value")
        return mask.copy()

    def step(self, actions):
        """One control period of every sub-environment (those whose episode
        ended at the last step are reset instead, their actions ignored)."""
        if current_thread() is not self._owner:
            self._check_thread()
        if not self._started:
            raise RuntimeError("call reset() before step()")
        if self._pending is not None:
            for j in np.flatnonzero(self._pending):
                self._reset_one(int(j), self.start_spread_deg, autoreset=True)
            self._pending = None
        out = self._sim.step(np.asarray(actions, dtype=np.float64))
        obs, rewards, terminated, truncated, cos, sin, t, step, failed = out
        if failed and not self.terminate_on_divergence:
            j, message = failed[0]
            self._started = False
            raise SimulationError(f"sub-environment {j}: {message}")
        if self._drawn:
            self._pending = terminated | truncated
        return obs, rewards, terminated, truncated, self._infos(t, step, cos, sin, failed)

    def _infos(self, t, step, cos, sin, failed, reset_mask=None) -> dict:
        # Each key is set for every sub-environment (those reset, after a
        # reset with a mask), but cos and sin not for one that failed, as a
        # lone environment's info lacks them then; one mask array per key.
        every = np.ones(self.num_envs, dtype=bool) if reset_mask is None else reset_mask
        posed = every.copy()
        for j, _ in failed:
            posed[j] = False
            cos[j], sin[j] = np.nan, np.nan
        infos: dict[str, Any] = {
            "t": t,
            "_t": every.copy(),
            "step": step,
            "_step": every.copy(),
            "cos": cos,
            "_cos": posed,
            "sin": sin,
            "_sin": posed.copy(),
        }
        if failed:
            errors = np.full(self.num_envs, None, dtype=object)
            mask = np.zeros(self.num_envs, dtype=bool)
            for j, message in failed:
                errors[j], mask[j] = message, True
            infos["error"], infos["_error"] = errors, mask
        return infos

    def __getstate__(self) -> dict:
        # What the vector environment was made with: a copy starts anew.
        return dict(self._args)

    def __setstate__(self, state: dict) -> None:
        self.__init__(**state)

    def __copy__(self) -> "ReachVectorEnv":
        new = type(self).__new__(type(self))
        new.__setstate__(self.__getstate__())
        return new

    def __deepcopy__(self, memo) -> "ReachVectorEnv":
        return self.__copy__()

    def __repr__(self) -> str:
        return (
            f"ReachVectorEnv(num_envs={self.num_envs}, engine={self.engine!r}, "
            f"batched={self.batched})"
        )


__all__ = ["MAX_START_SPREAD_DEG", "ReachVectorEnv"]
