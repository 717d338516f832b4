"""The least-squares problem of a fit: free parameters → closed-loop simulations → weighted residuals.

The free parameters enter through each system's :class:`~h2loop.core.declare.Binding` (``system.values_for``),
so any declared number of any component can be fitted; the simulations are the engine's own loop
(:func:`h2loop.sim.engine.run`), traced, so JAX differentiates them exactly (forward mode: see
:mod:`.solve`). A fit holds one or several scenarios (:mod:`.cases`). The residual of a matched column ``c`` of
the data's scenario at data time ``t_k`` is ``w_c (y_c(t_k) - d_{c,k})`` with ``y_c`` the simulated column
linearly interpolated between logged samples; a scalar target (:mod:`.targets`) on any scenario adds the
residual ``weight (s - value)`` with ``s`` a statistic of a logged column (final value, window mean, maximum,
minimum) or its gain in % against another such statistic.
"""

from __future__ import annotations

import dataclasses

import jax.numpy as jnp
import numpy as np

from ..core.errors import H2loopError, ParameterError
from .cases import Case, make_groups
from .gradient import JACOBIAN_LIMIT, NONFINITE_RESIDUAL, Gradient, dense_jvp
from .targets import STATISTICS, as_target, reduce, window_index
from .transform import Transform

__all__ = ["Problem", "make_problem", "make_cases_problem", "NONFINITE_RESIDUAL", "JACOBIAN_LIMIT", "STATISTICS",
           "MAIN", "dense_jvp"]

MAIN = "scenario"
"""Label of a single-scenario fit's scenario (the one its data are matched against)."""


@dataclasses.dataclass(frozen=True, eq=False)
class Problem:
    """A fit's residual function and everything needed to read its answer."""

    groups: tuple
    keys: tuple[str, ...]
    start: np.ndarray
    transform: Transform
    main: str | None  # label of the scenario the data are matched against (None: no data)
    times: np.ndarray
    measured: dict  # column -> array at ``times``
    weights: dict  # column -> weight
    targets: dict  # name -> Target
    _index: np.ndarray
    _frac: np.ndarray
    _tindex: tuple  # per target: (window index of its statistic, of its reference) (None: no window)
    gradient: Gradient = Gradient("forward")  # how the residuals are differentiated (resolved, :mod:`.gradient`)

    @property
    def n_residuals(self) -> int:
        """Number of residuals (data points times matched columns, plus the scalar targets)."""
        return len(self.times) * len(self.measured) + len(self.targets)

    @property
    def labels(self) -> tuple[str, ...]:
        """The fit's scenarios."""
        return tuple(lab for g in self.groups for lab in g.labels)

    def _columns(self, theta) -> dict:
        values = {k: theta[i] for i, k in enumerate(self.keys)}
        out = {}
        for g in self.groups:
            out.update(g.columns(values))
        return out

    def _at_times(self, cols):
        if not self.measured:
            return jnp.zeros((0, 0))
        y = jnp.stack([cols[self.main][c] for c in self.measured], axis=1)
        return (y[self._index] * (1.0 - self._frac[:, None]) + y[self._index + 1] * self._frac[:, None]).T

    def simulated(self, theta):
        """The matched columns simulated with ``theta`` at the data times, shape (n_columns, n_times)."""
        return self._at_times(self._columns(theta))

    def statistics(self, theta):
        """The scalar targets' statistics simulated with ``theta``, shape (n_targets,)."""
        return self._statistics(self._columns(theta))

    def _statistics(self, cols):
        out = []
        for t, (idx, ref_idx) in zip(self.targets.values(), self._tindex, strict=True):
            s = reduce(cols[t.stat.scenario][t.stat.column], t.stat.statistic, idx)
            if t.relative_to is not None:
                r = t.relative_to
                s = 100.0 * (s / reduce(cols[r.scenario][r.column], r.statistic, ref_idx) - 1.0)
            out.append(s)
        return jnp.stack(out) if out else jnp.zeros((0,))

    def residuals(self, theta):
        """Weighted residuals, flat (column by column, then the targets); non-finite ones a large number."""
        cols = self._columns(theta)
        parts = []
        if self.measured:
            data = jnp.asarray(np.stack([self.measured[c] for c in self.measured]))
            w = jnp.asarray([self.weights[c] for c in self.measured])[:, None]
            parts.append((w * (self._at_times(cols) - data)).reshape(-1))
        if self.targets:
            value = jnp.asarray([t.value for t in self.targets.values()])
            w = jnp.asarray([t.weight for t in self.targets.values()])
            parts.append(w * (self._statistics(cols) - value))
        r = jnp.concatenate(parts)
        return jnp.where(jnp.isfinite(r), r, NONFINITE_RESIDUAL)

    def residuals_z(self, z, _args=None):
        """Residuals of the internal (unbounded) parameters, with a forward-mode Jacobian rule (:func:`dense_jvp`)."""
        return dense_jvp(lambda z: self.residuals(self.transform.to_physical(z)), self.jacobian_mode)(z)

    @property
    def jacobian_mode(self) -> str:
        """:func:`dense_jvp`'s mode: ``"rev"`` in reverse mode, else ``"fwd"`` (:mod:`.gradient`)."""
        return "rev" if self.gradient.method == "reverse" else "fwd"


def make_problem(system, scenario, free: dict, match: dict, data: dict | None, targets: dict | None = None,
                 gradient: Gradient | None = None) -> Problem:
    """The problem of one scenario: check the free keys against the system's binding, the data against the run.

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
        ``name -> Target`` (:mod:`.targets`) or ``(column, statistic, value, weight)``.
    gradient : Gradient, optional
        Forward or reverse mode, checkpoint, adjoint (:mod:`.gradient`; default: the faster for the solver).
    """
    return make_cases_problem({MAIN: Case(system, scenario)}, free, match, data, targets, main=MAIN,
                              gradient=gradient)


def make_cases_problem(cases: dict, free: dict, match: dict | None = None, data: dict | None = None,
                       targets: dict | None = None, main: str | None = None, gradient: Gradient | None = None
                       ) -> Problem:
    """The problem of several scenarios (``label -> Case``); ``data`` are matched against case ``main``.

    A target's statistic names its scenario (``Stat.scenario``); with a single case it may leave it None.
    """
    match = dict(match or {})
    if match and main not in cases:
        raise H2loopError(f"the data's scenario {main!r} is not among the fit's scenarios {list(cases)}")
    targets = {name: _placed(name, as_target(name, t), cases) for name, t in (targets or {}).items()}
    needed: dict = {}
    for col in match:
        needed.setdefault(main, []).append((col, "match.COLUMN"))
    for name, t in targets.items():
        for s, where in ((t.stat, "column"), (t.relative_to, "relative_to.column")):
            if s is not None:
                needed.setdefault(s.scenario, []).append((s.column, f"target.{name}.{where}"))
    groups, gradient = make_groups(cases, free, needed, gradient or Gradient())
    times = {lab: g.times for g in groups for lab in g.labels}
    tindex = tuple(tuple(None if s is None or s.window is None else
                         window_index(times[s.scenario], s.window, f"target.{name}" + where)
                         for s, where in ((t.stat, ""), (t.relative_to, ".relative_to")))
                   for name, t in targets.items())
    main_case = cases.get(main)
    t, index, frac = _data_times(times.get(main), main_case.scenario if main_case else None,
                                 data if match else None)
    n = len(t) * len(match) + len(targets)
    if n <= len(free):
        raise H2loopError(f"{n} residuals for {len(free)} free parameters: a fit needs more data points and "
                          "targets than parameters")
    start = np.array([v[0] for v in free.values()])
    tr = Transform([v[1] for v in free.values()], [v[2] for v in free.values()], start)
    measured = {c: np.asarray(data[c], dtype=float) for c in match}
    return Problem(groups, tuple(free), start, tr, main if match else None, t, measured, match, targets, index,
                   frac, tindex, gradient)


def _placed(name, t, cases):
    """``t`` with every statistic's scenario named and known: a target's, the only one when there is one; a
    reference's, the target's own by default."""
    def place(s, where, default=None):
        if s is None:
            return None
        label = s.scenario if s.scenario is not None else default
        if label is None:
            if len(cases) != 1:
                raise ParameterError(f"target.{name}{where}.scenario", None, "one of " + ", ".join(cases))
            label = next(iter(cases))
        elif label not in cases:
            raise ParameterError(f"target.{name}{where}.scenario", label, "one of " + ", ".join(cases))
        return dataclasses.replace(s, scenario=label)

    stat = place(t.stat, "")
    return dataclasses.replace(t, stat=stat, relative_to=place(t.relative_to, ".relative_to", stat.scenario))


def _data_times(logged, scenario, data):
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
    dt = logged[1] - logged[0]
    pos = t / dt
    index = np.clip(np.floor(pos).astype(int), 0, len(logged) - 2)
    return t, index, pos - index

