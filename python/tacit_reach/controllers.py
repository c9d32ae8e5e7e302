"""PD control and tacit learning (the paper's eq. 1) written in Python.

Each computes, from an observation of :class:`tacit_reach.Simulation` (or of
:class:`tacit_reach.env.ReachEnv`), the torques that ``reach run``'s Rust
controller computes, in the same order of floating-point operations, so that
stepping the simulation with them reproduces ``reach run``'s series bit for
bit (python/tests/test_env.py, test_python_controllers_reproduce_reach_run_bit_for_bit). Everything that needs sin or cos
(the fingertip, the target, the segments' directions for the Jacobian) comes
from Rust, in the observation and :meth:`tacit_reach.Simulation.pose`::

    tau = -J^T(theta) k (x - r) - A (theta - theta_n) - B thetadot + C * integral

with the integral over [0, t) of the feedback torque u (``integral =
"feedback"``, the default reading) or of tau itself (``"output"``).
"""

from __future__ import annotations

from typing import List, Sequence


class TacitController:
    """Eq. (1) with the integral term; ``learning=False`` gives PD.

    ``gains`` is :meth:`tacit_reach.Config.gains`'s dict (k, a, b, c,
    neutral in rad, integral, dt); ``lengths`` the segment lengths (m).
    """

    def __init__(self, gains: dict, lengths: Sequence[float], learning: bool = True):
        self.k = float(gains["k"])
        self.a = [float(x) for x in gains["a"]]
        self.b = [float(x) for x in gains["b"]]
        self.c = [float(x) for x in gains["c"]]
        self.neutral = [float(x) for x in gains["neutral"]]
        self.mode = gains["integral"]
        self.dt = float(gains["dt"])
        self.lengths = [float(x) for x in lengths]
        self.learning = learning
        self.accumulated = [0.0] * len(self.lengths)

    def reset(self) -> None:
        """Forgets what was learned (the integral back to zero)."""
        self.accumulated = [0.0] * len(self.lengths)

    def feedback(
        self, observation: Sequence[float], cos: Sequence[float], sin: Sequence[float]
    ) -> List[float]:
        """u = -J^T k dx - A (theta - theta_n) - B thetadot (N m)."""
        n = len(self.lengths)
        obs = [float(x) for x in observation]
        theta, omega = obs[:n], obs[n : 2 * n]
        tip, target = obs[2 * n : 2 * n + 2], obs[2 * n + 2 : 2 * n + 4]
        dx0 = tip[0] - target[0]
        dx1 = tip[1] - target[1]
        f0 = -self.k * dx0
        f1 = -self.k * dx1
        # J^T f: each segment's own term, then suffix sums from the tip inwards.
        u = [self.lengths[i] * (cos[i] * f0 + sin[i] * f1) for i in range(n)]
        for i in range(n - 2, -1, -1):
            u[i] += u[i + 1]
        for i in range(n):
            u[i] += -self.a[i] * (theta[i] - self.neutral[i]) - self.b[i] * omega[i]
        return u

    def torque(
        self, observation: Sequence[float], cos: Sequence[float], sin: Sequence[float]
    ) -> List[float]:
        """The torques (N m) to hold over the next control period; advances
        the integral by dt."""
        u = self.feedback(observation, cos, sin)
        if not self.learning:
            return u
        tau = []
        for i in range(len(u)):
            t = u[i] + self.c[i] * self.accumulated[i]
            # The integral over [0, t): this step's torque used what was
            # accumulated before it.
            self.accumulated[i] += (u[i] if self.mode == "feedback" else t) * self.dt
            tau.append(t)
        return tau


def pd(gains: dict, lengths: Sequence[float]) -> TacitController:
    """The paper's PD controller: eq. (1) without the integral."""
    return TacitController(gains, lengths, learning=False)


def tacit(gains: dict, lengths: Sequence[float]) -> TacitController:
    """Tacit learning: eq. (1) with the integral."""
    return TacitController(gains, lengths, learning=True)
