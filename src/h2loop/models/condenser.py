"""Condenser (water knock-out to saturation), chain spec §3.2.

The gas is cooled to ``T_c`` at the pressure ``p_c`` [bar] of the buffer downstream. The water left in the gas is
at most the saturated amount; the rest leaves as liquid condensate; organics stay in the gas::

    F_H2O,out = min(F_H2O,in, F_dry,in · p_sat(T_c) / (p_c − p_sat(T_c)))
    F_cond    = F_H2O,in − F_H2O,out,         d(condensate)/dt = F_cond  [mol]

with ``F_dry`` the sum of every species but water and ``p_sat`` of :func:`~h2loop.models.streams.
saturation_pressure`. Algebraic (residence ≪ 1 s); the one state totalises the condensate for the balances.
"""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp

from ..core.declare import Param
from ..core.errors import ParameterError
from ..core.plant import AbstractPlant
from ..core.variable import Variable, variables
from .streams import H2O, SPECIES, saturation_pressure, stream_variables

__all__ = ["Condenser", "knock_out"]


def knock_out(flows, pressure, temperature, xp=jnp):
    """``(gas out, condensate flow)`` of a stream ``flows`` (8, ...) [mol/s] at ``pressure`` [bar], ``temperature`` [K].

    Species run along the first axis (a trailing axis of samples is allowed). ``pressure`` must exceed
    ``p_sat(temperature)``; the component keeps it there (see :class:`Condenser`).
    """
    rows = [flows[i] for i in range(len(SPECIES))]
    ps = saturation_pressure(temperature)
    dry = sum(rows[i] for i in range(len(SPECIES)) if i != H2O)
    water = xp.minimum(rows[H2O], dry * ps / (pressure - ps))
    cond = rows[H2O] - water
    rows[H2O] = water
    return xp.stack(rows), cond


class Condenser(AbstractPlant):
    """Water knock-out (module docstring).

    Parameters
    ----------
    params : mapping
        ``temperature`` T_c [K] in [304, 333] (the Antoine range), bound from ``plant.condenser.temperature``.

    Inputs are the inlet stream (one port per species, mol/s) and ``pressure`` [bar]; outputs the outlet stream
    and ``condensate flow`` [mol/s]. Pressures at or below ``1.001 p_sat(T_c)`` are raised to it (a saturated
    gas cannot be cooled further at that pressure).
    """

    parameters = (Param("temperature", "K"),)
    params: dict
    states: tuple = eqx.field(static=True, default=variables(("condensate", "mol", "liquid water removed")))
    inputs: tuple = eqx.field(static=True, default=stream_variables()
                              + (Variable("pressure", "bar", "gas pressure p_c"),))
    outputs: tuple = eqx.field(static=True, default=stream_variables()
                               + (Variable("condensate flow", "mol/s", "liquid water removed"),))

    def __init__(self, params):
        t = float(params["temperature"])
        if not 304.0 <= t <= 333.0:
            raise ParameterError("plant.condenser.temperature", t, "[304, 333] K (the Antoine range of p_sat)")
        self.params = {"temperature": t}

    def feedthrough(self):
        names = tuple(v.name for v in self.inputs)
        return {v.name: names for v in self.outputs}

    def _split(self, u, p, xp):
        ps = saturation_pressure(p["temperature"])
        return knock_out(u[:8], xp.maximum(u[8], 1.001 * ps), p["temperature"], xp)

    def f(self, t, x, u, p):
        return jnp.reshape(self._split(u, p, jnp)[1], (1,))

    def evaluate_outputs(self, t, x, u, p, xp=jnp):
        gas, cond = self._split(u, p, xp)
        return xp.concatenate([gas, cond[None]])

    def g(self, t, x, u, p):
        return self.evaluate_outputs(t, x, u, p)
