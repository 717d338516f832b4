"""Scalar targets: summary numbers of a run (a statistic of one column, over the run or a window) and their values.

A target's statistic ``s`` is one of

- ``final``: the last logged sample;
- ``mean``: the mean of the logged samples in the window (all of them without one);
- ``max`` / ``min``: their maximum / minimum;

with the window ``[a, b)`` half-open on the logged times (the samples ``a <= t_k < b``, as the studies'
window means are taken). The window's samples are fixed by the run's time grid, not by the parameters, so
``mean`` is linear in the column and ``max``/``min`` pick one sample: every statistic is exactly
differentiable (``max`` has the derivative of its arg-max sample; where two samples tie, one of them).

A target *relative to* a reference statistic ``s_ref`` (of its own scenario, or of another of the fit) is the
gain ``100 (s / s_ref - 1)`` [%]: a published "+6.9 % distance from k = 30 to k = 40" or a "speed drop of
10.7 %" (the gain ``-10.7``). The residual of a target is ``weight (statistic - value)``.
"""

from __future__ import annotations

import dataclasses

import jax.numpy as jnp
import numpy as np

from ..core.errors import ParameterError

__all__ = ["Stat", "Target", "STATISTICS", "as_target", "window_index"]

STATISTICS = ("final", "mean", "max", "min")
"""The statistics a target may take of a logged column."""

_REDUCE = {"mean": jnp.mean, "max": jnp.max, "min": jnp.min}


@dataclasses.dataclass(frozen=True)
class Stat:
    """A statistic of one logged column of one scenario of the fit (``scenario`` None: the fit's only one)."""

    column: str
    statistic: str = "final"
    window: tuple[float, float] | None = None
    scenario: str | None = None

    def describe(self) -> str:
        """``mean stack power [W] over [110, 120) s`` (words for tables and figures)."""
        where = "" if self.window is None else f" over [{self.window[0]:g}, {self.window[1]:g}) s"
        return f"{self.statistic} {self.column}{where}" + (f" ({self.scenario})" if self.scenario else "")

    def as_dict(self) -> dict:
        """The statistic as plain data (``fit.json``)."""
        d = {"column": self.column, "statistic": self.statistic}
        if self.window is not None:
            d["window"] = list(self.window)
        if self.scenario is not None:
            d["scenario"] = self.scenario
        return d


@dataclasses.dataclass(frozen=True)
class Target:
    """A scalar target: ``stat`` (or its gain in % against ``relative_to``) should be ``value``."""

    stat: Stat
    value: float
    weight: float = 1.0
    relative_to: Stat | None = None

    def as_dict(self) -> dict:
        """The target as plain data (``fit.json``), without the fitted value."""
        d = self.stat.as_dict() | {"target": self.value, "weight": self.weight}
        if self.relative_to is not None:
            d["relative to"] = self.relative_to.as_dict()
            d["unit"] = "%"
        return d


def as_target(name: str, t) -> Target:
    """A :class:`Target`, or ``(column, statistic, value, weight)`` as a tuple, checked."""
    if isinstance(t, tuple):
        column, statistic, value, weight = t
        t = Target(Stat(column, statistic), float(value), float(weight))
    for s, where in ((t.stat, ""), (t.relative_to, ".relative_to")):
        if s is None:
            continue
        if s.statistic not in STATISTICS:
            raise ParameterError(f"target.{name}{where}.statistic", s.statistic, "one of " + ", ".join(STATISTICS))
        if s.window is not None:
            a, b = s.window
            if not (np.isfinite(a) and np.isfinite(b) and 0 <= a < b):
                raise ParameterError(f"target.{name}{where}.window", list(s.window), "[a, b] with 0 <= a < b")
            if s.statistic == "final":
                raise ParameterError(f"target.{name}{where}.statistic", "final", "mean, max or min with a window "
                                     "(a window has no final value: use its statistic, or drop the window)")
    if not (t.weight > 0 and np.isfinite(t.weight)):
        raise ParameterError(f"target.{name}.weight", t.weight, "a finite number > 0")
    return t


def window_index(times: np.ndarray, window, where: str) -> np.ndarray:
    """Indices of the logged samples in ``[a, b)`` (a relative tolerance of 1e-9 on the ends)."""
    a, b = window
    tol = 1e-9 * max(1.0, abs(b))
    idx = np.flatnonzero((times >= a - tol) & (times < b - tol))
    if idx.size == 0 or times[-1] < b - tol - (times[1] - times[0] if times.size > 1 else 0.0):
        raise ParameterError(f"{where}.window", [a, b], f"a window inside the logged run [0, {times[-1]:g}] s "
                             "holding at least one sample")
    return idx


def reduce(column, statistic: str, index):
    """The statistic of a (JAX) column over the samples ``index`` (None: all of them)."""
    if statistic == "final":
        return column[-1]
    return _REDUCE[statistic](column if index is None else column[index])
