"""The Gymnasium ids of the package, registered on import where Gymnasium
is installed (the rest of the package needs numpy only).

Each id fixes the arm and the task (the paper preset: its 3-joint arm,
masses x 0.3, and the target moving 0.2 m up and down at 0.5 Hz), the
engine, the action space (joint torques in N m within +-20, float64, unless
``normalize_actions=True`` is passed to ``gymnasium.make``), the default
reward, and an episode of 10,000 control steps: five cycles of the target
(10 s at the paper's 1-ms control period), cut by Gymnasium's TimeLimit.
Every keyword of :class:`tacit_reach.env.ReachEnv` may be given to
``gymnasium.make`` beside the id. ``gymnasium.make_vec(id, num_envs=N)``
gives the package's own vector environment
(:class:`tacit_reach.vector.ReachVectorEnv`, the ids' ``vector_entry_point``:
all N arms stepped in one native call, on the rigid id in the batched
engine's lanes), each sub-environment the lone environment's bits;
``vectorization_mode="sync"`` or ``"async"`` gives Gymnasium's own. In a process that has not imported the
package (a spawned worker), ``gymnasium.make("tacit_reach:TacitReach-v0")``
imports it first.
"""

from __future__ import annotations

from typing import Dict

#: The control steps of a registered episode: 5 cycles of the paper's 2-s
#: target at its 1-ms control period.
EPISODE_STEPS = 10_000

#: Each id and what it fixes beyond the paper preset's arm and task.
GYM_IDS: Dict[str, dict] = {
    "TacitReach-v0": {"engine": "ode"},
    "TacitReachRigid-v0": {"engine": "rigid"},
}


def register_gym_ids() -> bool:
    """Registers :data:`GYM_IDS` with Gymnasium (once); False where Gymnasium
    is not installed."""
    try:
        import gymnasium
    except ImportError:
        return False
    for name, kwargs in GYM_IDS.items():
        if name not in gymnasium.registry:
            gymnasium.register(
                id=name,
                entry_point="tacit_reach.env:ReachEnv",
                vector_entry_point="tacit_reach.registration:make_vector_env",
                kwargs=dict(kwargs),
                max_episode_steps=EPISODE_STEPS,
            )
    return True


def make_vector_env(num_envs: int = 1, max_episode_steps=None, **kwargs):
    """The registered ids' ``vector_entry_point``: a
    :class:`tacit_reach.vector.ReachVectorEnv` whose time limit reads
    ``max_episode_steps`` as ``gymnasium.make`` does for a lone environment
    (None: the registered :data:`EPISODE_STEPS`; -1: none)."""
    from .vector import ReachVectorEnv

    if max_episode_steps is None:
        max_episode_steps = EPISODE_STEPS
    return ReachVectorEnv(num_envs=num_envs, max_episode_steps=max_episode_steps, **kwargs)
