"""First-order lag ``τ dy/dt = −y + K (u + d)``: the smallest plant, with declared parameters.

States ``output`` y [-]; inputs ``control input`` u [-] and ``disturbance`` d [-]; output ``measured output``
y [-]. Parameters (keys under the plant's prefix): ``gain`` K [-] and ``time_constant`` τ [s]. The equation is
evaluated as ``a y + (b u + b d)`` with ``a = −1/τ``, ``b = K/τ``, the same arithmetic as the
:class:`~h2loop.models.lti.LinearPlant` ``A = [[−1/τ]]``, ``B = [[K/τ, K/τ]]`` it replaces. Analytic step
response: ``y(t) = K Δu (1 − e^{−t/τ})``.
"""

from __future__ import annotations

import math

import equinox as eqx
import jax.numpy as jnp

from ..core.declare import Param
from ..core.errors import ParameterError
from ..core.plant import AbstractPlant
from ..core.variable import variables

__all__ = ["FirstOrderLag"]


class FirstOrderLag(AbstractPlant):
    """``τ dy/dt = −y + K (u + d)`` (module docstring).

    Parameters
    ----------
    params : mapping
        ``{"gain": K, "time_constant": τ}`` (τ > 0), e.g. ``bind(FirstOrderLag.parameters, ps, "plant")``.
    """

    params: dict
    states: tuple = eqx.field(static=True, default=variables(("output", "-")))
    inputs: tuple = eqx.field(static=True, default=variables(("control input", "-"), ("disturbance", "-")))
    outputs: tuple = eqx.field(static=True, default=variables(("measured output", "-")))

    parameters = (Param("gain", "-"), Param("time_constant", "s"))

    def __init__(self, params):
        K, tau = float(params["gain"]), float(params["time_constant"])
        if not math.isfinite(K):
            raise ParameterError("plant.gain", K, "a finite number")
        if not (tau > 0 and math.isfinite(tau)):
            raise ParameterError("plant.time_constant", tau, "(0, inf) s")
        self.params = {"gain": jnp.asarray(K), "time_constant": jnp.asarray(tau)}

    def f(self, t, x, u, p):
        a, b = -1.0 / p["time_constant"], p["gain"] / p["time_constant"]
        return jnp.stack([a * x[0] + (b * u[0] + b * u[1])])

    def g(self, t, x, u, p):
        return jnp.stack([x[0]])
