"""``RK4``: classical fixed-step Runge-Kutta (see :mod:`h2loop.sim.rk4` for the loop and its performance notes)."""

from __future__ import annotations

import math
from typing import ClassVar

from ...core.scenario import check_bound
from ...core.solver import AbstractSolver
from ..rk4 import rk4_advance

__all__ = ["RK4"]


class RK4(AbstractSolver):
    """Classical RK4 with a fixed step; global error O(h⁴). For non-stiff plants.

    Parameters
    ----------
    step : float
        Largest step [s]: an interval ``dt`` is split into ``ceil(dt / step)`` equal steps, so no step
        straddles an interval's end.
    hoist : bool
        Evaluate what depends only on the parameters and the held inputs once per interval, packed into one
        vector (:mod:`h2loop.sim.hoist`); a batch leaves it to XLA (:meth:`batched`).
    pack : int
        With ``hoist``, at most this many numbers per packed vector (0: one vector).

    Carries no state (``init`` returns an empty tuple) and cannot fail by itself.
    """

    step: float = 1e-3
    hoist: bool = True
    pack: int = 0
    name: ClassVar[str] = "rk4"

    def __check_init__(self):
        check_bound("step", self.step)

    def steps(self, dt: float) -> int:
        """Number of equal steps over an interval of length ``dt``."""
        return max(1, math.ceil(dt / self.step * (1 - 1e-12)))

    def init(self, plant, t0, x0, u, p):
        return ()

    def advance(self, plant, t0, dt, x, u, p, state):
        x1, status = rk4_advance(plant, self.steps(float(dt)), pack_invariants=self.hoist,
                                 pack=self.pack)(t0, dt, x, u, p)
        return x1, state, status

    def batched(self):
        return RK4(self.step, hoist=False)
