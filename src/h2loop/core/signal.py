"""Schedules of time: constants, steps, staircases, ramps and piecewise-linear profiles.

Signals are pure functions of time for set-points, disturbances, slopes and loads. The engine samples them at
every base tick and holds the value until the next tick, exactly as the controllers' outputs are held, so no
integration step straddles a discontinuity. A step at ``time`` takes effect at the first tick ``t_n >= time``
(with a relative tolerance of 1e-9 of the tick, so ``n * Ts`` rounding never delays a step by a tick).
"""

from __future__ import annotations

import abc

import equinox as eqx
import jax.numpy as jnp
import numpy as np

from .errors import ParameterError

__all__ = ["AbstractSignal", "Constant", "Step", "Steps", "Ramp", "PiecewiseLinear"]

_EPS = 1e-9  # relative tolerance on switching times, in units of the time itself


def _switched(t, t0):
    return t >= t0 - _EPS * jnp.maximum(1.0, jnp.abs(t0))


class AbstractSignal(eqx.Module):
    """A scalar function of time."""

    @abc.abstractmethod
    def __call__(self, t):
        """Value at time ``t`` (seconds)."""

    @property
    def breakpoints(self) -> tuple[float, ...]:
        """Times where the signal or its slope jumps."""
        return ()


class Constant(AbstractSignal):
    """``value`` for all time."""

    value: float

    def __call__(self, t):
        return jnp.asarray(self.value, dtype=float) + 0.0 * t


class Step(AbstractSignal):
    """``before`` until ``time``, then ``after``."""

    time: float
    before: float
    after: float

    def __call__(self, t):
        return jnp.where(_switched(t, self.time), self.after, self.before)

    @property
    def breakpoints(self):
        return (float(self.time),)


class Steps(AbstractSignal):
    """A staircase: ``values[i]`` from ``times[i]`` on (``values[0]`` also before ``times[0]``)."""

    times: np.ndarray
    values: np.ndarray

    def __init__(self, times, values):
        times = np.asarray(times, dtype=float)
        values = np.asarray(values, dtype=float)
        _check_times("times", times, values, "values")
        self.times, self.values = times, values

    def __call__(self, t):
        k = jnp.sum(_switched(t, jnp.asarray(self.times)[1:]))
        return jnp.asarray(self.values)[k]

    @property
    def breakpoints(self):
        return tuple(float(x) for x in self.times[1:])


class Ramp(AbstractSignal):
    """``initial`` until ``start``, then rising at ``slope`` per second until ``stop`` (if given), then held."""

    start: float
    slope: float
    initial: float = 0.0
    stop: float | None = None

    def __call__(self, t):
        end = jnp.inf if self.stop is None else self.stop
        tau = jnp.clip(t, self.start, end) - self.start
        return self.initial + self.slope * tau

    @property
    def breakpoints(self):
        return (float(self.start),) + (() if self.stop is None else (float(self.stop),))


class PiecewiseLinear(AbstractSignal):
    """Linear interpolation through ``(times[i], values[i])``, held constant outside the given range."""

    times: np.ndarray
    values: np.ndarray

    def __init__(self, times, values):
        times = np.asarray(times, dtype=float)
        values = np.asarray(values, dtype=float)
        _check_times("times", times, values, "values")
        self.times, self.values = times, values

    def __call__(self, t):
        return jnp.interp(t, jnp.asarray(self.times), jnp.asarray(self.values))

    @property
    def breakpoints(self):
        return tuple(float(x) for x in self.times)


def _check_times(tname, times, values, vname):
    if times.ndim != 1 or times.size == 0:
        raise ParameterError(tname, times.tolist(), "a non-empty list of times")
    if values.shape != times.shape:
        raise ParameterError(vname, values.tolist(), f"a list of {times.size} values, one per time")
    if np.any(np.diff(times) <= 0):
        raise ParameterError(tname, times.tolist(), "strictly increasing times")
    if not (np.all(np.isfinite(times)) and np.all(np.isfinite(values))):
        raise ParameterError(vname, values.tolist(), "finite numbers")
