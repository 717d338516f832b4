"""The reformer of García et al. (2012) as the study uses it: the plant, its nominal point, its steady map.

One :class:`Context` per parameter set (``garcia2012``) holds the plant of docs/models/reformer.md, its
nominal inputs and outputs and a jitted steady-state map ``y_ss(U)`` (node marching, vmapped over input rows),
which the controllability analysis, the reachability of the targets and the tuning's final values use.
"""

from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np

from ...core import SolverOptions
from ...models.reformer import march
from ...models.reformer.reactor import INPUTS
from ...systems import reformer as ref

__all__ = ["Context", "context", "INPUT_NAMES", "OUTPUT_NAMES", "SOLVER", "SOLVER_BY_STRUCTURE", "SEGMENT",
           "NON_MANIPULATED"]

INPUT_NAMES = tuple(v.name for v in INPUTS)
"""The six plant inputs: F_E, F_W, T_in, T_F1, T_F2, T_F3."""
OUTPUT_NAMES = ("F_H2", "F_CO")
SOLVER = SolverOptions("ros34pw2", rtol=1e-6, atol=1e-10)
"""ROS34PW2 keeps its Jacobian and step size across the 1 s ticks: 2-6x faster than ROS3 on structures 1-4."""
SOLVER_BY_STRUCTURE = {5: SolverOptions("rosenbrock", rtol=1e-6, atol=1e-10)}
"""Structure 5's closed loop keeps ROS3: under ROS34PW2 it takes 6-7 steps per 1 s tick after about 1000 s (2.6 ms
of CPU per tick against ROS3's 0.11 ms), once both furnace temperatures saturate."""
SEGMENT = 500
"""Ticks per compiled segment (``simulate(..., segment=)``): runs of every length share one compiled loop."""
"""The solver of every run of the study."""
NON_MANIPULATED = {s: tuple(n for n in INPUT_NAMES if n not in ref.STRUCTURES[s]) for s in ref.STRUCTURES}
"""The four inputs no loop of a structure writes (the disturbance tests step them)."""


@dataclasses.dataclass
class Context:
    """The plant, its nominal inputs/outputs and the steady outlet map ``y_ss(U)`` (rows of inputs)."""

    params: object
    plant: object
    u0: np.ndarray
    y0: np.ndarray
    outlet: object

    def steady(self, U) -> np.ndarray:
        """Steady (F_H2, F_CO) for input rows ``U`` (shape (k, 6) or (6,))."""
        U = np.atleast_2d(np.asarray(U, dtype=float))
        return np.asarray(self.outlet(jnp.asarray(U)))[:, [3, 4]]


def context(params) -> Context:
    """Build the study context from a ``garcia2012`` parameter set."""
    plant = ref.make_plant(params)
    p = plant.params
    outlet = jax.jit(jax.vmap(lambda u: march(u, p, plant.nodes)[0][2, -1]))
    u0 = np.asarray(plant.nominal_inputs(p))
    ctx = Context(params, plant, u0, np.zeros(2), outlet)
    ctx.y0 = ctx.steady(u0)[0]
    return ctx
