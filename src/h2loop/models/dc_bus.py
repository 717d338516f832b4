"""The DC bus: battery directly on the bus, the stack converter feeding it, the motor drive drawing from it.

Kirchhoff's current law at the bus node with the battery as ``E − R0_p I_b`` (:mod:`h2loop.models.battery`),
the stack converter as a power source ``P_in = η_fc P_fc`` (:mod:`h2loop.models.fc_converter`) and the motor
drive as a current sink ``I_md`` (reference spec hybrid.md §3, eq. 1)::

    (E − V_bus)/R0_p = I_md − P_in / V_bus
    V_bus = ½ [a + √(a² + 4 R0_p P_in)],   a = E − R0_p I_md
    I_b = (E − V_bus)/R0_p,   P_b = V_bus I_b

The positive root is always real and positive for ``P_in ≥ 0`` and satisfies ``P_in + P_b = V_bus I_md``: the
bus stores nothing. State ``drive energy`` [J] = ``E_md = ∫ V_bus I_md dt``.

Inputs ``electromotive force`` E [V], ``series resistance`` R0_p [Ω], ``drive current`` I_md [A], ``source
power`` P_in [W]; outputs ``voltage`` V_bus [V], ``battery current`` I_b [A], ``battery power`` P_b [W] and
``drive power`` V_bus I_md [W].
"""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp

from ..core.plant import AbstractPlant
from ..core.variable import variables

__all__ = ["DcBus", "bus_voltage"]


def bus_voltage(e, r0, i_md, p_in, xp=jnp):
    """``V_bus`` of eq. (1) [V] (arrays allowed)."""
    a = e - r0 * i_md
    return 0.5 * (a + xp.sqrt(a * a + 4.0 * r0 * xp.maximum(p_in, 0.0)))


class DcBus(AbstractPlant):
    """The bus node (module docstring); it has no parameters of its own."""

    parameters = ()
    params: dict
    states: tuple = eqx.field(static=True, default=variables(("drive energy", "J", "E_md = ∫ V_bus I_md dt")))
    inputs: tuple = eqx.field(static=True, default=variables(
        ("electromotive force", "V", "battery E = U_oc,p − V_1"), ("series resistance", "Ohm", "battery R0_p"),
        ("drive current", "A", "motor-drive bus current I_md"), ("source power", "W", "η_fc P_fc")))
    outputs: tuple = eqx.field(static=True, default=variables(
        ("voltage", "V", "V_bus, eq. (1)"), ("battery current", "A", "I_b = (E − V_bus)/R0_p"),
        ("battery power", "W", "P_b = V_bus I_b"), ("drive power", "W", "V_bus I_md")))

    def __init__(self, params=None):
        self.params = {}

    def terms(self, u, xp=jnp):
        """``(V_bus, I_b, P_b, V_bus I_md)`` at inputs ``u``."""
        e, r0, i_md, p_in = u[0], u[1], u[2], u[3]
        v = bus_voltage(e, r0, i_md, p_in, xp)
        i_b = (e - v) / r0
        return v, i_b, v * i_b, v * i_md

    def f(self, t, x, u, p):
        return jnp.stack([self.terms(u)[3]])

    def evaluate_outputs(self, t, x, u, p, xp=jnp):
        return xp.stack(self.terms(u, xp))

    def g(self, t, x, u, p):
        return self.evaluate_outputs(t, x, u, p)
