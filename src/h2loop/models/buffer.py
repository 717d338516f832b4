"""Hydrogen buffer / anode volume with a continuous purge bleed: chain spec §3.4.

Ideal gas in a volume V at T_B; state the moles n (8 species, :data:`~h2loop.models.streams.SPECIES`)::

    p_B = Σn R T_B / (V · 1e5)  [bar],   x = n / Σn
    dn/dt = F_in − F_p x − W_st e_H2 − F_cond e_H2O
    F_p = C_v u_p max(p_B − p_amb, 0)                      (purge bleed at the anode composition)

The stack takes H2 only (W_st); the vapour is held at or below saturation n_sat = p_sat(T_B) V / (R T_B): with
r = F_in,H2O − F_p x_H2O, F_cond = r while n_H2O ≥ n_sat (1 − 1e-12) and r > 0, else 0; after every fixed step
n_H2O is clipped to n_sat and the clipped amount added to the condensate (:meth:`Buffer.constrain`). The anode
channels are lumped into V: the stack sees p_B and x. Further states totalise, for the balances, the purged moles
of each species, the condensate and the stack's H2 [mol].
"""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp
import numpy as np

from ..core.declare import Param
from ..core.errors import ParameterError
from ..core.plant import AbstractPlant
from ..core.variable import variables
from .streams import CO, H2, H2O, SPECIES, saturation_pressure, stream_variables

__all__ = ["Buffer", "BUFFER_PARAMETERS", "saturated_moles"]

BUFFER_PARAMETERS = (
    Param("volume", "m^3"), Param("temperature", "K"), Param("ambient_pressure", "bar"),
    Param("valve_coefficient", "mol/(s bar)"),
    Param("gas_constant", "J/(mol K)", key="plant.constants.gas_constant"),
)
_NS = len(SPECIES)
SATURATED = 1.0 - 1e-12
P_FLOOR = 1e-9  # bar: the floor of the H2 partial pressure the stack sees (spec §3.5)


def saturated_moles(p, xp=jnp):
    """n_sat = p_sat(T_B) · 1e5 · V / (R T_B) [mol]."""
    return saturation_pressure(p["temperature"]) * 1e5 * p["volume"] / (p["gas_constant"] * p["temperature"])


class Buffer(AbstractPlant):
    """The buffer (module docstring).

    Parameters
    ----------
    params : mapping
        ``volume`` V [m³] > 0, ``temperature`` T_B [K] in [304, 333], ``ambient_pressure`` p_amb [bar] > 0,
        ``valve_coefficient`` C_v [mol/(s·bar)] > 0 (``plant.buffer.*``) and ``gas_constant`` R.

    States: ``<species> inventory`` [mol], ``<species> purged`` [mol], ``condensate`` [mol], ``H2 consumed`` [mol].
    Inputs: the inflow stream (mol/s), ``stack uptake`` W_st [mol/s], ``purge opening`` u_p [-].
    """

    parameters = BUFFER_PARAMETERS
    params: dict
    states: tuple = eqx.field(static=True, default=stream_variables("mol", " inventory", "moles held")
                              + stream_variables("mol", " purged", "moles purged")
                              + variables(("condensate", "mol", "liquid water removed"),
                                          ("H2 consumed", "mol", "∫W_st dt")))
    inputs: tuple = eqx.field(static=True, default=stream_variables() + variables(
        ("stack uptake", "mol/s", "H2 taken by the stack W_st"), ("purge opening", "-", "purge valve u_p")))
    outputs: tuple = eqx.field(static=True, default=variables(
        ("pressure", "bar", "p_B"), ("H2 fraction", "-", "x_H2 (wet)"), ("H2O fraction", "-", "x_H2O"),
        ("H2 pressure", "bar", "max(x_H2 p_B, 1e-9)"), ("CO pressure", "bar", "x_CO p_B"),
        ("CO", "ppm", "x_CO (wet)"), ("purge flow", "mol/s", "F_p"), ("condensation", "mol/s", "F_cond")))

    def __init__(self, params):
        checks = (("volume", 0.0, np.inf), ("temperature", 304.0, 333.0), ("ambient_pressure", 0.0, np.inf),
                  ("valve_coefficient", 0.0, np.inf), ("gas_constant", 0.0, np.inf))
        out = {}
        for key, lo, hi in checks:
            v = float(params[key])
            if not (np.isfinite(v) and lo < v <= hi) or (key == "temperature" and v < lo):
                name = key if key == "gas_constant" else f"plant.buffer.{key}"
                raise ParameterError(name, v, f"({lo:g}, {hi:g}]" if key != "temperature" else "[304, 333] K")
            out[key] = v
        self.params = out

    def feedthrough(self):
        flows = tuple(SPECIES)
        return {"purge flow": ("purge opening",), "condensation": (*flows, "purge opening")}

    def terms(self, x, u, p, xp=jnp) -> dict:
        """p_B, x, F_p and F_cond of state ``x`` and inputs ``u`` (arrays of samples allowed)."""
        n = [x[i] for i in range(_NS)]
        total = sum(n)
        p_b = total * p["gas_constant"] * p["temperature"] / (p["volume"] * 1e5)
        frac = [ni / total for ni in n]
        f_p = p["valve_coefficient"] * u[_NS + 1] * xp.maximum(p_b - p["ambient_pressure"], 0.0)
        r = u[H2O] - f_p * frac[H2O]
        sat = (n[H2O] >= saturated_moles(p, xp) * SATURATED) & (r > 0.0)
        return {"p": p_b, "x": frac, "purge": f_p, "cond": xp.where(sat, r, 0.0)}

    def f(self, t, x, u, p):
        q = self.terms(x, u, p)
        out = [u[i] - q["purge"] * q["x"][i] for i in range(_NS)]
        out[H2] = out[H2] - u[_NS]
        out[H2O] = out[H2O] - q["cond"]
        purged = [q["purge"] * q["x"][i] for i in range(_NS)]
        return jnp.stack(out + purged + [q["cond"], u[_NS]])

    def evaluate_outputs(self, t, x, u, p, xp=jnp):
        q = self.terms(x, u, p, xp)
        x_h2, x_co = q["x"][H2], q["x"][CO]
        return xp.stack([q["p"], x_h2, q["x"][H2O], xp.maximum(x_h2 * q["p"], P_FLOOR), x_co * q["p"],
                         1e6 * x_co, q["purge"], q["cond"]])

    def g(self, t, x, u, p):
        return self.evaluate_outputs(t, x, u, p)

    def constrain(self, x, p):
        """``n_H2O ← min(n_H2O, n_sat)``, the clipped water added to the condensate."""
        excess = jnp.maximum(x[H2O] - saturated_moles(p), 0.0)
        return x.at[H2O].add(-excess).at[2 * _NS].add(excess)
