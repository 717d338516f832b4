"""A one-quadrant DC/DC converter between the stack and the motor, as a component.

Hung & Lim (2020), eq. 19 with a constant efficiency: voltage ratio ``d`` (the controller's command),
``U_a = d V_s`` and the power balance ``V_s I_st η = U_a i_a⁺``, so::

    I_st = d i_a⁺ / η        U_a = d V_s

with ``i_a⁺ = max(i_a, 0)`` (no regeneration through the one-quadrant stage). ``d > 1`` steps the voltage up: a
controller limit ``d ≤ u_max`` with ``u_max > 1`` (1.6 in ``hung2020``) means a boost stage.

Inputs ``ratio`` [-], ``motor current`` [A], ``stack voltage`` [V]; outputs ``stack current`` [A] (reads ratio
and motor current) and ``armature voltage`` [V] (reads ratio and stack voltage) — declared as
:meth:`feedthrough`, so that converter → stack → converter is not an algebraic loop.
"""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp

from ..core.declare import Param
from ..core.errors import ParameterError
from ..core.plant import AbstractPlant
from ..core.variable import variables
from . import dc_motor as motor_eqs

__all__ = ["DcDcConverter"]


class DcDcConverter(AbstractPlant):
    """The converter (module docstring); ``params = {"efficiency": η}`` with ``0 < η ≤ 1``."""

    parameters = (Param("efficiency", "-"),)
    elementwise_inputs = True
    params: dict
    states: tuple = eqx.field(static=True, default=())
    inputs: tuple = eqx.field(static=True, default=variables(
        ("ratio", "-", "voltage ratio d = U_a / V_s"), ("motor current", "A", "armature current i_a"),
        ("stack voltage", "V", "stack voltage V_s")))
    outputs: tuple = eqx.field(static=True, default=variables(
        ("stack current", "A", "I_st = d i_a⁺ / η"), ("armature voltage", "V", "U_a = d V_s")))

    def __init__(self, params):
        eta = float(params["efficiency"])
        if not 0 < eta <= 1:
            raise ParameterError("plant.converter.efficiency", eta, "(0, 1]")
        self.params = {"efficiency": eta}

    def feedthrough(self):
        return {"stack current": ("ratio", "motor current"), "armature voltage": ("ratio", "stack voltage")}

    def f(self, t, x, u, p):
        return jnp.zeros((0,), dtype=jnp.result_type(float))

    def evaluate_outputs(self, t, x, u, p, xp=jnp):
        d = u[0]
        return xp.stack([motor_eqs.stack_current(d, u[1], p["efficiency"], xp), d * u[2]])

    def g(self, t, x, u, p):
        return self.evaluate_outputs(t, x, u, p)
