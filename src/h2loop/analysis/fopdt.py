"""First-order-plus-dead-time (FOPDT) models ``G(s) = K e^{−L s} / (T s + 1)`` fitted to a step response.

The step response to an input change ``Δu`` at ``t0`` from the steady value ``y0`` is::

    y(t) = y0 + K Δu (1 − exp(−(t − t0 − L) / T))   for t > t0 + L,   y0 before.

Three fits of a measured or simulated step (the "process reaction curve"):

* ``"tangent"`` (Ziegler & Nichols 1942; Ogata, Modern Control Engineering, §8-2, Fig. 8-2): the tangent at
  the inflection point (steepest slope) crosses the initial value at ``t0 + L`` and the final value at
  ``t0 + L + T``;
* ``"two_point"`` (Smith 1972): from the 28.3 % and 63.2 % times, ``T = 1.5 (t63 − t28)``,
  ``L = t63 − T − t0``;
* ``"least_squares"``: ``K, L, T`` minimising the squared error of the analytic response to the samples
  (scipy.optimize.least_squares), started from the two-point fit.

``K = (y_final − y0) / Δu`` in all three, ``y_final`` the last sample unless given.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..core.errors import ParameterError

__all__ = ["FOPDT", "fit_fopdt", "FIT_METHODS"]

FIT_METHODS = ("tangent", "two_point", "least_squares")


@dataclasses.dataclass(frozen=True)
class FOPDT:
    """``K e^{−L s} / (T s + 1)``.

    Attributes
    ----------
    gain : float
        K [output unit / input unit].
    dead_time : float
        L [s], ≥ 0.
    time_constant : float
        T [s], > 0.
    method : str
        How it was obtained (a fit method, or ``"given"``).
    """

    gain: float
    dead_time: float
    time_constant: float
    method: str = "given"

    def __post_init__(self):
        for name in ("gain", "dead_time", "time_constant"):
            try:
                object.__setattr__(self, name, float(getattr(self, name)))
            except (TypeError, ValueError):
                raise ParameterError(name, getattr(self, name), "a real number") from None
        if not np.isfinite(self.gain) or self.gain == 0:
            raise ParameterError("gain", self.gain, "a finite non-zero process gain K")
        if not (np.isfinite(self.dead_time) and self.dead_time >= 0):
            raise ParameterError("dead_time", self.dead_time, "L >= 0 [s]")
        if not (np.isfinite(self.time_constant) and self.time_constant > 0):
            raise ParameterError("time_constant", self.time_constant, "T > 0 [s]")

    def step_response(self, t, du: float = 1.0, y0: float = 0.0, t0: float = 0.0) -> np.ndarray:
        """``y(t)`` for an input step ``du`` at ``t0`` from the steady output ``y0``."""
        s = np.maximum(np.asarray(t, dtype=float) - t0 - self.dead_time, 0.0)
        return y0 + self.gain * du * -np.expm1(-s / self.time_constant)

    def frequency_response(self, w) -> np.ndarray:
        """``G(jω)`` at angular frequencies ``w`` [rad/s]."""
        w = np.asarray(w, dtype=float)
        return self.gain * np.exp(-1j * w * self.dead_time) / (1j * w * self.time_constant + 1.0)


def _crossing(t, y, level):
    """First time ``y`` reaches ``level`` (linear interpolation between samples), ``nan`` if never."""
    idx = np.flatnonzero(y >= level)
    if idx.size == 0:
        return float("nan")
    k = int(idx[0])
    if k == 0:
        return float(t[0])
    return float(t[k - 1] + (level - y[k - 1]) * (t[k] - t[k - 1]) / (y[k] - y[k - 1]))


def fit_fopdt(t, y, du: float = 1.0, t0: float = 0.0, *, y0: float | None = None,
              y_final: float | None = None, method: str = "least_squares") -> FOPDT:
    """Fit ``K e^{−L s}/(T s + 1)`` to the response ``y(t)`` of an input step ``du`` applied at ``t0``.

    Parameters
    ----------
    t, y : array_like
        Samples (increasing ``t`` [s]); the response should have settled by the last sample.
    du : float
        Size of the input step (input units), non-zero.
    t0 : float
        Time of the step [s].
    y0 : float, optional
        Output before the step; default the last sample at or before ``t0`` (or the first sample).
    y_final : float, optional
        Final value; default the last sample.
    method : {"tangent", "two_point", "least_squares"}
        See the module docstring.

    Returns
    -------
    FOPDT
    """
    t, y = np.asarray(t, dtype=float).reshape(-1), np.asarray(y, dtype=float).reshape(-1)
    if t.shape != y.shape or t.size < 4 or not np.all(np.diff(t) > 0):
        raise ParameterError("t", f"{t.size} samples", "at least 4 strictly increasing times, as many as y")
    if not np.all(np.isfinite(y)):
        raise ParameterError("y", "non-finite samples", "finite response samples")
    if method not in FIT_METHODS:
        raise ParameterError("method", method, " | ".join(FIT_METHODS))
    if not np.isfinite(du) or du == 0:
        raise ParameterError("du", du, "a finite non-zero input step")
    before = np.flatnonzero(t <= t0)
    y0 = float(y[before[-1]] if before.size else y[0]) if y0 is None else float(y0)
    yf = float(y[-1]) if y_final is None else float(y_final)
    if yf == y0:
        raise ParameterError("y", "no change", "a response that moves after the step")
    K = (yf - y0) / du
    mask = t >= t0
    ts, z = t[mask], (y[mask] - y0) / (yf - y0)  # normalised 0 -> 1 response
    if method == "tangent":
        return _tangent(ts, z, K, t0)
    two = _two_point(ts, z, K, t0)
    if method == "two_point":
        return two
    return _least_squares(ts, y[mask], K, y0, du, t0, two)


def _tangent(ts, z, K, t0):
    slope = np.diff(z) / np.diff(ts)
    k = int(np.argmax(slope))
    if slope[k] <= 0:
        raise ParameterError("y", "no rising response", "a step response with a positive steepest slope")
    tm, zm = 0.5 * (ts[k] + ts[k + 1]), 0.5 * (z[k] + z[k + 1])  # the steepest chord's midpoint
    t_start = tm - zm / slope[k]
    t_end = tm + (1.0 - zm) / slope[k]
    return FOPDT(K, max(t_start - t0, 0.0), t_end - t_start, "tangent")


def _two_point(ts, z, K, t0):
    t28, t63 = _crossing(ts, z, 1.0 - np.exp(-1.0 / 3.0)), _crossing(ts, z, 1.0 - np.exp(-1.0))
    if not (np.isfinite(t28) and np.isfinite(t63)) or t63 <= t28:
        raise ParameterError("y", "no 28 % / 63 % crossings", "a step response that rises past 63 %")
    T = 1.5 * (t63 - t28)
    return FOPDT(K, max(t63 - T - t0, 0.0), T, "two_point")


def _least_squares(ts, ys, K, y0, du, t0, start):
    from scipy.optimize import least_squares

    scale = abs(K * du)
    span = ts[-1] - t0

    def resid(q):
        k, L, T = q
        s = np.maximum(ts - t0 - L, 0.0)
        return (y0 + k * du * -np.expm1(-s / T) - ys) / scale

    q0 = [K, start.dead_time, start.time_constant]
    lo = [-np.inf, 0.0, 1e-9 * span]
    hi = [np.inf, span, np.inf]
    sol = least_squares(resid, q0, bounds=(lo, hi), x_scale=[abs(K), span, span], xtol=1e-14, ftol=1e-14,
                        gtol=1e-14)
    k, L, T = sol.x
    return FOPDT(float(k), float(L), float(T), "least_squares")
