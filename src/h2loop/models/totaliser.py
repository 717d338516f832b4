"""Totalisers: components that integrate flows (or a shaft power) for the ledgers of a chain.

:class:`Totaliser` passes rates through unchanged (output ``"<rate> out"``) and integrates each,
``dN_i/dt = F_i``; :class:`ShaftMeter` integrates the mechanical power delivered at a shaft,
``dW/dt = (T_em − T_f) ω`` (the wheel energy W_m = ∫(K_b i_a⁺ − B_1 ω_m) ω_m dt of chain spec §3.5).
"""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp

from ..core.plant import AbstractPlant
from ..core.variable import Variable, variables

__all__ = ["Totaliser", "ShaftMeter"]


class Totaliser(AbstractPlant):
    """Rates in, the same rates out, their integrals as states.

    Parameters
    ----------
    pairs : sequence of (Variable or tuple, Variable or tuple)
        ``(rate, total)`` per channel, e.g. ``(("F_E", "mol/s"), ("ethanol used", "mol"))``.
    """

    params: dict
    states: tuple = eqx.field(static=True)
    inputs: tuple = eqx.field(static=True)
    outputs: tuple = eqx.field(static=True)

    def __init__(self, pairs):
        rates = variables(*[r for r, _ in pairs])
        self.states = variables(*[s for _, s in pairs])
        self.inputs = rates
        self.outputs = tuple(Variable(f"{v.name} out", v.unit, v.description) for v in rates)
        self.params = {}

    def feedthrough(self):
        return {o.name: (i.name,) for i, o in zip(self.inputs, self.outputs, strict=True)}

    def f(self, t, x, u, p):
        return u

    def evaluate_outputs(self, t, x, u, p, xp=jnp):
        return u

    def g(self, t, x, u, p):
        return u


class ShaftMeter(AbstractPlant):
    """``dW/dt = (T_em − T_f) ω`` [J]; no outputs."""

    params: dict
    states: tuple = eqx.field(static=True, default=variables(("energy", "J", "∫(T_em − T_f) ω dt")))
    inputs: tuple = eqx.field(static=True, default=(
        Variable("electromagnetic torque", "N m"), Variable("friction torque", "N m"),
        Variable("angular speed", "rad/s")))
    outputs: tuple = eqx.field(static=True, default=())

    def __init__(self):
        self.params = {}

    def f(self, t, x, u, p):
        return jnp.reshape((u[0] - u[1]) * u[2], (1,))
