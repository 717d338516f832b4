"""The stack's current-controlled, unidirectional DC/DC converter (a 4-switch buck-boost) as a component.

An ideal current loop: the stack current follows the held command, ``I_st = max(I*_st, 0)``, and the converter
delivers ``P_out = η_fc V_s I_st`` to the DC bus (constant efficiency ``η_fc``). Its limits (voltage ratio
``V_bus/V_s`` in ``[0.5, 4]``, rating 1200 W) are the energy manager's to respect (reference spec hybrid.md
§3), not the plant's.

Inputs ``current command`` [A] and ``stack voltage`` [V]; outputs ``stack current`` [A] (reads only the command,
so command → converter → stack → converter is no algebraic loop) and ``output power`` [W].
"""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp

from ..core.declare import Param
from ..core.errors import ParameterError
from ..core.plant import AbstractPlant
from ..core.variable import variables

__all__ = ["FcConverter"]


class FcConverter(AbstractPlant):
    """The stack converter (module docstring); ``params = {"efficiency": η_fc}`` with ``0 < η_fc ≤ 1``."""

    parameters = (Param("efficiency", "-"),)
    params: dict
    states: tuple = eqx.field(static=True, default=())
    inputs: tuple = eqx.field(static=True, default=variables(
        ("current command", "A", "stack current command I*_st"), ("stack voltage", "V", "stack voltage V_s")))
    outputs: tuple = eqx.field(static=True, default=variables(
        ("stack current", "A", "I_st = max(I*_st, 0)"), ("output power", "W", "η_fc V_s I_st into the bus")))

    def __init__(self, params):
        eta = float(params["efficiency"])
        if not 0 < eta <= 1:
            raise ParameterError("plant.fc_converter.efficiency", eta, "(0, 1]")
        self.params = {"efficiency": eta}

    def feedthrough(self):
        return {"stack current": ("current command",), "output power": ("current command", "stack voltage")}

    def f(self, t, x, u, p):
        return jnp.zeros((0,), dtype=jnp.result_type(float))

    def evaluate_outputs(self, t, x, u, p, xp=jnp):
        i_st = xp.maximum(u[0], 0.0)
        return xp.stack([i_st, p["efficiency"] * u[1] * i_st])

    def g(self, t, x, u, p):
        return self.evaluate_outputs(t, x, u, p)
