"""The tacit-reach replication from Python.

Hayashibe & Shimoda's 3-joint arm, PD control and tacit learning, simulated
in the Open Dynamics Engine (or the pure-Rust rigid engine) by the same
library as the ``reach`` command:

>>> import tacit_reach as tr
>>> config = tr.Config.preset("paper", {"sim.duration": 6})
>>> run = tr.run(config, controller="tacit", engine="rigid")
>>> run.series["theta1"].shape
(6000,)

- :class:`Config`: a configuration from a preset, a TOML file or text, and
  overrides with ``reach --set``'s keys and messages (:class:`ConfigError`
  names the key).
- :func:`run`: one run; the series as numpy arrays, the per-cycle metrics.
- :func:`table1`: Table I of runs of several controllers, as a record array.
- :func:`replicate`: the replication in memory, as ``reach replicate``
  computes it: Table I, the claims C1-C7 of each learner against the
  baseline, the verdicts, optionally the assessment, as plain dicts and
  lists.
- :data:`LAWS`: the registered control laws by name (``"pd"`` and
  ``"tacit"``), what ``controller=`` and ``controllers=`` take.
- :func:`decompose`: the joint-torque decomposition of a series.
- :class:`Simulation`: the arm stepped one control period at a time, on
  which :class:`tacit_reach.env.ReachEnv` (a Gymnasium environment) is built;
  used from another thread than its own, it raises :class:`SimulationError`.
- Gymnasium ids, registered on import where Gymnasium is installed
  (:data:`GYM_IDS`): ``gymnasium.make("TacitReach-v0")``, and
  ``gymnasium.make_vec("TacitReachRigid-v0", num_envs=16)``, the package's
  own vector environment (:class:`tacit_reach.vector.ReachVectorEnv`: every
  arm stepped in one native call, each sub-environment the lone one's bits).
- :class:`Config`, :class:`Simulation` and the environment pickle and copy
  (a simulation's copy starts anew: call ``reset()``).
- ``run``, ``replicate`` and :class:`Simulation` check the memory they would
  hold first, as ``reach`` does (``REACH_MEMORY_LIMIT``, else half of the
  machine's memory), raising ``MemoryError``; Ctrl-C stops ``run`` within
  milliseconds (``KeyboardInterrupt``).
- :mod:`tacit_reach.controllers`: PD and tacit learning written in Python,
  which reproduce ``reach run`` bit for bit through :class:`Simulation`.
"""

from ._native import (
    LAWS,
    PRESETS,
    Config,
    ConfigError,
    Run,
    SimulationError,
    __version__,
    decompose,
    read_series,
    replicate,
    run,
    table1,
)
from .registration import GYM_IDS, register_gym_ids
from .simulation import Simulation

register_gym_ids()

__all__ = [
    "GYM_IDS",
    "LAWS",
    "PRESETS",
    "Config",
    "ConfigError",
    "Run",
    "Simulation",
    "SimulationError",
    "__version__",
    "decompose",
    "read_series",
    "replicate",
    "run",
    "register_gym_ids",
    "table1",
]
