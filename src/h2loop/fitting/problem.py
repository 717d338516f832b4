"""The least-squares problem of a fit: free parameters → closed-loop simulation → weighted residuals.

The free parameters enter through the system's :class:`~h2loop.core.declare.Binding` (``system.values_for``),
so any declared number of any component can be fitted; the simulation is the engine's own loop
(:func:`h2loop.sim.engine.run`), traced, so JAX differentiates it exactly (forward mode: see
:mod:`.solve`). The residual of column ``c`` at data time ``t_k`` is ``w_c (y_c(t_k) - d_{c,k})`` with ``y_c``
the simulated column linearly interpolated between logged samples.
"""

from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np

from ..core.errors import H2loopError, ParameterError, UnknownNameError
from ..sim.engine import run
from ..sim.plan import make_plan
from .transform import Transform

__all__ = ["Problem", "make_problem", "NONFINITE_RESIDUAL"]

NONFINITE_RESIDUAL = 1e8
"""Residual given where the simulation is not finite (a failed design): the optimiser rejects such a step."""


@dataclasses.dataclass(frozen=True, eq=False)
class Problem:
    """A fit's residual function and everything needed to read its answer."""

    system: object
    scenario: object
    plan: object
    keys: tuple[str, ...]
    start: np.ndarray
    transform: Transform
    times: np.ndarray
    measured: dict  # column -> array at ``times``
    weights: dict  # column -> weight
    _index: np.ndarray
    _frac: np.ndarray
    _cols: tuple[int, ...]

    @property
    def n_residuals(self) -> int:
        """Number of residuals (data points times matched columns)."""
        return len(self.times) * len(self.measured)

    def simulated(self, theta):
        """The matched columns simulated with ``theta`` at the data times, shape (n_columns, n_times)."""
        values = {k: theta[i] for i, k in enumerate(self.keys)}
        pp, cps = self.system.values_for(values)
        rows, _, _ = run(self.system.plant, self.system.controllers, dict(self.scenario.signals), pp, cps,
                         self.plan)
        y = rows[:, list(self._cols)]
        return (y[self._index] * (1.0 - self._frac[:, None]) + y[self._index + 1] * self._frac[:, None]).T

    def residuals(self, theta):
        """Weighted residuals, flat (column by column); non-finite ones replaced by a large number."""
        sim = self.simulated(theta)
        data = jnp.asarray(np.stack([self.measured[c] for c in self.measured]))
        w = jnp.asarray([self.weights[c] for c in self.measured])[:, None]
        r = (w * (sim - data)).reshape(-1)
        return jnp.where(jnp.isfinite(r), r, NONFINITE_RESIDUAL)

    def residuals_z(self, z, _args=None):
        """Residuals of the internal (unbounded) parameters, with a forward-mode Jacobian rule (:func:`dense_jvp`)."""
        return dense_jvp(lambda z: self.residuals(self.transform.to_physical(z)))(z)


def dense_jvp(fn):
    """``fn`` whose derivative is one forward pass for the whole Jacobian, kept as a dense matrix.

    ``jax.linearize`` (what optimistix's ``jac="fwd"`` uses) of the plain simulation keeps every intermediate
    value of every RK4 stage of every tick for its tangent pass, as reverse mode does, and repeats that pass for
    each product with the Jacobian; here the primal and all ``n`` tangent directions run together in one
    simulation (``jax.jacfwd``) and only the ``m x n`` Jacobian is kept (measured on the 60 s bicycle ride with
    two free parameters: 23.7 s -> 6.7 s of CPU for 28 iterations).
    """

    @jax.custom_jvp
    def f(z):
        return fn(z)

    @f.defjvp
    def f_jvp(primals, tangents):
        (z,), (dz,) = primals, tangents
        J, r = jax.jacfwd(lambda x: _twice(fn(x)), has_aux=True)(z)
        return r, J @ dz

    return f


def make_problem(system, scenario, free: dict, match: dict, data: dict) -> Problem:
    """Check the free keys against the system's binding and the data against the run; build the problem.

    Parameters
    ----------
    system : System
        Built system (plant, controllers, binding).
    scenario : Scenario
        With the system's signals and initial state merged (:func:`h2loop.io.run.prepare`).
    free : dict
        ``key -> (start, lo, hi)``.
    match : dict
        ``column label -> weight``.
    data : dict
        ``"time [s]"`` and every matched column as arrays of one length.
    """
    if system.binding is None:
        raise H2loopError(f"system of {type(system.plant).__name__} declares no parameter binding: nothing of "
                          "it can be fitted")
    for key in free:
        if key not in system.binding:
            raise UnknownNameError("fitted number of the built system (free.KEY)", key, system.binding.keys())
    plan = dataclasses.replace(make_plan(system.plant, system.controllers, scenario), batched=True)
    cols = []
    for col in match:
        if col not in plan.columns:
            raise UnknownNameError("trajectory column (match.COLUMN)", col, plan.columns[1:])
        cols.append(plan.columns.index(col))
    t = np.asarray(data["time [s]"], dtype=float)
    if t.ndim != 1 or len(t) < 1:
        raise H2loopError("the data need a 'time [s]' column with at least one row")
    if np.any(np.diff(t) <= 0):
        bad = int(np.argmax(np.diff(t) <= 0)) + 1
        raise ParameterError(f"data 'time [s]' row {bad}", float(t[bad]), "strictly increasing times")
    if t[0] < 0 or t[-1] > scenario.duration:
        raise ParameterError("data 'time [s]'", float(t[0] if t[0] < 0 else t[-1]),
                             f"times within the simulated [0, {scenario.duration:g}] s (simulation.duration)")
    n = len(t) * len(match)
    if n <= len(free):
        raise H2loopError(f"{n} residuals for {len(free)} free parameters: a fit needs more data points than "
                          "parameters")
    dt = plan.tick * plan.log_every
    n_rows = plan.n_ticks // plan.log_every + 1
    pos = t / dt
    index = np.clip(np.floor(pos).astype(int), 0, n_rows - 2)
    frac = pos - index
    start = np.array([v[0] for v in free.values()])
    tr = Transform([v[1] for v in free.values()], [v[2] for v in free.values()], start)
    measured = {c: np.asarray(data[c], dtype=float) for c in match}
    return Problem(system, scenario, plan, tuple(free), start, tr, t, measured, dict(match), index, frac,
                   tuple(cols))


def _twice(r):
    return r, r
