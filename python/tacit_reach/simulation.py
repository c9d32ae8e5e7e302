"""The arm stepped one control period at a time, held to one thread:
:class:`Simulation`.

The native simulation (``tacit_reach._native.Simulation``) owns an ODE
world, which lives on the thread that made it; used from another thread,
the native class would panic (``PanicException``, a ``BaseException`` that
``except Exception`` does not catch). This wrapper checks the thread first
and raises :class:`tacit_reach.SimulationError`, an ordinary exception,
naming both threads. Everything else is the native class's: see its
documentation (``help(tacit_reach._native.Simulation)``).
"""

from __future__ import annotations

from threading import current_thread
from typing import Optional

from . import _native
from ._native import Config, SimulationError


class Simulation:
    """The arm of ``config`` on ``engine`` ("ode" or "rigid"; default the
    configuration's ``sim.engine``), recording the series if ``record``:
    ``reset()`` builds it in its initial posture and gives the observation
    at t = 0, ``step(tau)`` holds the joint torques ``tau`` (N m) over one
    control period and gives the next observation (theta in rad, omega in
    rad/s, the fingertip and the target in m).

    Used only from the thread that made it (else :class:`SimulationError`);
    let go of from another thread (its last reference dropped there), its
    native part cannot be freed there and is leaked, with PyO3's message.
    A pickled or copied simulation is a new one of the same configuration,
    engine and recording, without the episode under way: call ``reset()``.
    """

    __slots__ = ("_native", "_owner", "__weakref__")

    def __init__(self, config: Config, engine: Optional[str] = None, record: bool = False):
        # The thread object, not its id: Python reuses an ended thread's id.
        self._owner = current_thread()
        self._native = _native.Simulation(config, engine=engine, record=record)

    def _sim(self) -> _native.Simulation:
        if current_thread() is not self._owner:
            self._refuse()
        return self._native

    def _refuse(self):
        raise SimulationError(
            f"a Simulation is used only from the thread that made it ({self._owner.name}); "
            f"this is {current_thread().name}: make one per thread"
        )

    def __reduce__(self):
        s = self._sim()
        return (Simulation, (s.config, s.engine, s.record))

    def reset(self, target_phase_deg: float = 0.0):
        """Builds the arm anew in its initial posture; the observation at t = 0.
        The target starts ``target_phase_deg`` (0 to 360) into its cycle."""
        return self._sim().reset(target_phase_deg)

    def step(self, tau):
        """Holds ``tau`` (N m) over one control period; the next observation."""
        # The check inlined: this is the call of every control step.
        if current_thread() is not self._owner:
            self._refuse()
        return self._native.step(tau)

    def observation(self):
        """The last observation."""
        return self._sim().observation()

    def pose(self):
        """cos and sin of each segment's absolute angle at the last observation."""
        if current_thread() is not self._owner:
            self._refuse()
        return self._native.pose()

    def series(self):
        """The series recorded since reset (as ``Run.series``), or None."""
        return self._sim().series()

    def render(self):
        """The arm at the last observation, drawn as ``reach animate`` draws
        it: a (480, 480, 3) uint8 array, with the fingertip's trail over the
        last cycle when recording."""
        return self._sim().render()

    def cycles(self):
        """The metrics of the cycles completed since reset (as ``Run.cycles``)."""
        return self._sim().cycles()

    @property
    def t(self) -> float:
        """The time of the last observation (s)."""
        return self._sim().t

    @property
    def step_index(self) -> int:
        """The control steps taken since reset."""
        return self._sim().step_index

    @property
    def done(self) -> bool:
        """True at the episode's final state (``sim.duration``)."""
        return self._sim().done

    @property
    def steps(self) -> int:
        """The control steps of an episode."""
        return self._sim().steps

    @property
    def control_period(self) -> float:
        """The control period (s)."""
        return self._sim().control_period

    @property
    def joints(self) -> int:
        """The number of joints."""
        return self._sim().joints

    @property
    def lengths(self):
        """The segment lengths (m), shoulder outwards."""
        return self._sim().lengths

    @property
    def config(self) -> Config:
        """The configuration simulated."""
        return self._sim().config

    @property
    def engine(self) -> str:
        """The engine: "ode" or "rigid"."""
        return self._sim().engine

    @property
    def record(self) -> bool:
        """Whether the series is recorded."""
        return self._sim().record

    def __repr__(self) -> str:
        s = self._sim()
        return f"Simulation(engine={s.engine!r}, joints={s.joints})"
