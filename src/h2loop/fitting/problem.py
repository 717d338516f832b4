"""The least-squares problem of a fit: free parameters → closed-loop simulation → weighted residuals.

The free parameters enter through the system's :class:`~h2loop.core.declare.Binding` (``system.values_for``),
so any declared number of any component can be fitted; the simulation is the engine's own loop
(:func:`h2loop.sim.engine.run`), traced, so JAX differentiates it exactly (forward mode: see
:mod:`.solve`). The residual of column ``c`` at data time ``t_k`` is ``w_c (y_c(t_k) - d_{c,k})`` with ``y_c``
the simulated column linearly interpolated between logged samples; a scalar target ``(column, statistic,
value, weight)`` adds the residual ``weight (s(y_c) - value)`` with ``s`` the final value, mean, maximum or
minimum of the logged column (a summary number of the run, such as a distance covered or a peak current).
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

__all__ = ["Problem", "make_problem", "NONFINITE_RESIDUAL", "STATISTICS"]

_STATISTICS = {"final": lambda y: y[-1], "mean": jnp.mean, "max": jnp.max, "min": jnp.min}
STATISTICS = tuple(_STATISTICS)
"""The statistics a scalar target may take of a logged column."""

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
    targets: dict  # name -> (column, statistic, value, weight)
    _index: np.ndarray
    _frac: np.ndarray
    _cols: tuple[int, ...]
    _tcols: tuple[int, ...]

    @property
    def n_residuals(self) -> int:
        """Number of residuals (data points times matched columns, plus the scalar targets)."""
        return len(self.times) * len(self.measured) + len(self.targets)

    def _rows(self, theta):
        values = {k: theta[i] for i, k in enumerate(self.keys)}
        pp, cps = self.system.values_for(values)
        rows, _, _ = run(self.system.plant, self.system.controllers, dict(self.scenario.signals), pp, cps,
                         self.plan)
        return rows

    def _at_times(self, rows):
        y = rows[:, list(self._cols)]
        return (y[self._index] * (1.0 - self._frac[:, None]) + y[self._index + 1] * self._frac[:, None]).T

    def simulated(self, theta):
        """The matched columns simulated with ``theta`` at the data times, shape (n_columns, n_times)."""
        return self._at_times(self._rows(theta))

    def statistics(self, theta):
        """The scalar targets' statistics simulated with ``theta``, shape (n_targets,)."""
        return self._statistics(self._rows(theta))

    def _statistics(self, rows):
        out = [_STATISTICS[stat](rows[:, i]) for i, (_, stat, _, _) in zip(self._tcols, self.targets.values(),
                                                                          strict=True)]
        return jnp.stack(out) if out else jnp.zeros((0,))

    def residuals(self, theta):
        """Weighted residuals, flat (column by column, then the targets); non-finite ones a large number."""
        rows = self._rows(theta)
        parts = []
        if self.measured:
            data = jnp.asarray(np.stack([self.measured[c] for c in self.measured]))
            w = jnp.asarray([self.weights[c] for c in self.measured])[:, None]
            parts.append((w * (self._at_times(rows) - data)).reshape(-1))
        if self.targets:
            value = jnp.asarray([t[2] for t in self.targets.values()])
            w = jnp.asarray([t[3] for t in self.targets.values()])
            parts.append(w * (self._statistics(rows) - value))
        r = jnp.concatenate(parts)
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


def make_problem(system, scenario, free: dict, match: dict, data: dict | None, targets: dict | None = None
                 ) -> Problem:
    """Check the free keys against the system's binding and the data against the run; build the problem.

    Parameters
    ----------
    system : System
        Built system (plant, controllers, binding).
    scenario : Scenario
        With the system's signals and initial state merged (:func:`h2loop.run.prepare`).
    free : dict
        ``key -> (start, lo, hi)``.
    match : dict
        ``column label -> weight``.
    data : dict or None
        ``"time [s]"`` and every matched column as arrays of one length (None when nothing is matched).
    targets : dict, optional
        ``name -> (column, statistic, value, weight)``, statistic one of :data:`STATISTICS`.
    """
    if system.binding is None:
        raise H2loopError(f"system of {type(system.plant).__name__} declares no parameter binding: nothing of "
                          "it can be fitted")
    for key in free:
        if key not in system.binding:
            raise UnknownNameError("fitted number of the built system (free.KEY)", key, system.binding.keys())
    plan = dataclasses.replace(make_plan(system.plant, system.controllers, scenario), batched=True)
    targets = dict(targets or {})
    cols = [_column(plan, col, "match.COLUMN") for col in match]
    tcols = []
    for name, (col, stat, _, _) in targets.items():
        if stat not in _STATISTICS:
            raise ParameterError(f"target.{name}.statistic", stat, "one of " + ", ".join(STATISTICS))
        tcols.append(_column(plan, col, f"target.{name}.column"))
    t, index, frac = _data_times(plan, scenario, data if match else None)
    n = len(t) * len(match) + len(targets)
    if n <= len(free):
        raise H2loopError(f"{n} residuals for {len(free)} free parameters: a fit needs more data points and "
                          "targets than parameters")
    start = np.array([v[0] for v in free.values()])
    tr = Transform([v[1] for v in free.values()], [v[2] for v in free.values()], start)
    measured = {c: np.asarray(data[c], dtype=float) for c in match}
    return Problem(system, scenario, plan, tuple(free), start, tr, t, measured, dict(match), targets, index, frac,
                   tuple(cols), tuple(tcols))


def _column(plan, col, where):
    if col not in plan.columns:
        raise UnknownNameError(f"trajectory column ({where})", col, plan.columns[1:])
    return plan.columns.index(col)


def _data_times(plan, scenario, data):
    """The data times and, for each, the logged sample before it and the interpolation fraction."""
    if data is None:
        return np.zeros(0), np.zeros(0, dtype=int), np.zeros(0)
    t = np.asarray(data["time [s]"], dtype=float)
    if t.ndim != 1 or len(t) < 1:
        raise H2loopError("the data need a 'time [s]' column with at least one row")
    if np.any(np.diff(t) <= 0):
        bad = int(np.argmax(np.diff(t) <= 0)) + 1
        raise ParameterError(f"data 'time [s]' row {bad}", float(t[bad]), "strictly increasing times")
    if t[0] < 0 or t[-1] > scenario.duration:
        raise ParameterError("data 'time [s]'", float(t[0] if t[0] < 0 else t[-1]),
                             f"times within the simulated [0, {scenario.duration:g}] s (simulation.duration)")
    dt = plan.tick * plan.log_every
    n_rows = plan.n_ticks // plan.log_every + 1
    pos = t / dt
    index = np.clip(np.floor(pos).astype(int), 0, n_rows - 2)
    return t, index, pos - index


def _twice(r):
    return r, r
