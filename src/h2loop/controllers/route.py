"""Signals along a route: grade and speed reference as piecewise-constant functions of the distance state.

A route is rows ``x_0 = 0 < x_1 < ... < x_K = L`` with a value per segment ``[x_i, x_{i+1})``. At every sample
the controller reads the bicycle's measured distance ``x_n`` and writes the value of segment ``k``, where ``k``
counts the rows ``i ≥ 1`` with ``x_n ≥ x_i − 1e-9 max(1, |x_i|)`` (the time rule of
:class:`~h2loop.core.signal.Steps`, applied to distance; hybrid.md §6.1). Past the last row the grade is 0
and the speed reference and wind keep their last values. The outputs are held until the next sample, as any controller
output: grade and speed reference are sampled at the measured distance, not followed inside a step.
"""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp
import numpy as np

from ..core.controller import AbstractController
from ..core.errors import ParameterError
from ..core.variable import Variable

__all__ = ["RouteSchedule", "segment_index"]


def segment_index(x, distances):
    """``k`` = the number of rows ``i ≥ 1`` passed at distance ``x`` (tolerance ``1e-9 max(1, |x_i|)``)."""
    d = jnp.asarray(distances)[1:]
    return jnp.sum(x >= d - 1e-9 * jnp.maximum(1.0, jnp.abs(d)))


class RouteSchedule(AbstractController):
    """Grade (and optionally speed reference) by distance (module docstring).

    Parameters
    ----------
    distances : array (K + 1,)
        Row distances [m], from 0, strictly increasing.
    grade : array (K,)
        Grade of each segment [-].
    speed_reference : array (K,) or (K + 1,), optional
        Speed reference of each segment [m/s] (past the last row the last segment's), or of each row of a
        route file (row i on [x_i, x_{i+1}), the last row's value past L); written as ``speed reference``.
    sample_time : float
        [s] (the motor controller's sample time, so the route is sampled every tick).
    wind : array (K + 1,), optional
        Head wind of each row [m/s] (row i on [x_i, x_{i+1}), the last row's past L); written as ``wind speed``.
    """

    params: dict
    sample_time: float = eqx.field(static=True)
    outputs: tuple = eqx.field(static=True)

    def __init__(self, distances, grade, speed_reference=None, sample_time: float = 0.01, wind=None):
        x = np.asarray(distances, dtype=float)
        g = np.asarray(grade, dtype=float)
        if x.ndim != 1 or x.size < 2 or x[0] != 0 or np.any(np.diff(x) <= 0) or not np.all(np.isfinite(x)):
            raise ParameterError("route distance [m]", x.tolist(), "at least 2 finite rows from 0, increasing")
        if g.shape != (x.size - 1,) or not np.all(np.isfinite(g)):
            raise ParameterError("route grade", g.tolist(), f"{x.size - 1} finite values (one per segment)")
        self.params = {"distances": x, "grade": np.append(g, 0.0)}
        outs = [Variable("grade", "-", "road grade G(x_n)")]
        if speed_reference is not None:
            v = np.asarray(speed_reference, dtype=float)
            if v.shape not in (g.shape, x.shape) or not np.all(np.isfinite(v)):
                raise ParameterError("route speed reference [m/s]", v.tolist(),
                                     f"{g.size} or {x.size} finite values (per segment, or per row)")
            self.params["speed_reference"] = v if v.shape == x.shape else np.append(v, v[-1])
            outs.append(Variable("speed reference", "m/s", "v_ref(x_n)"))
        if wind is not None:
            w = np.asarray(wind, dtype=float)
            if w.shape != x.shape or not np.all(np.isfinite(w)):
                raise ParameterError("route wind [m/s]", w.tolist(), f"{x.size} finite values (one per row)")
            self.params["wind_speed"] = w
            outs.append(Variable("wind speed", "m/s", "head wind w(x_n)"))
        self.outputs = tuple(outs)
        self.sample_time = float(sample_time)

    @property
    def length(self) -> float:
        """Route length L [m]."""
        return float(self.params["distances"][-1])

    def init(self, p):
        return ()

    def initial_output(self, p):
        return {v.name: jnp.asarray(p[v.name.replace(" ", "_")][0], dtype=float) for v in self.outputs}

    def step(self, t, y, r, state, p):
        k = segment_index(y["distance"], p["distances"])
        return {v.name: jnp.asarray(p[v.name.replace(" ", "_")])[k] for v in self.outputs}, state
