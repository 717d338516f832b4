"""The PEM fuel-cell stack as a component: current in, voltage out, energy and hydrogen integrated.

Hung & Lim (2020), eqs. 15-21 (:mod:`h2loop.models.pem_stack` holds the equations). With the stack current
``I`` [A] as input and ``k`` cells of active area ``A`` [cm²]::

    j = I / A,   V_s = k V_cell(j),   P = V_s I
    dE/dt = P                       (stack electrical energy [J])
    dn_H2/dt = k I / (2F)           (hydrogen consumed [mol], eq. 20)

``V_cell`` is the clamped polarisation of :func:`~h2loop.models.pem_stack.cell_voltage_rhs` (Nernst,
activation with crossover, ohmic and concentration losses). Outputs: stack voltage, power, cell voltage,
current density, efficiency ``V_cell / V_LHV``, hydrogen consumption [mol/s] and the flows in lpm (supply
conditions) and SLPM (0 °C, 1 atm); the air flows are the stoichiometric (λ = 1) air.
"""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp

from ..core.declare import Param
from ..core.plant import AbstractPlant
from ..core.variable import Variable, variables
from . import pem_stack as eqs

__all__ = ["PemStack", "STACK_PARAMETERS"]

_UNITS = {"cells": "-", "fuel_pressure": "bar", "air_pressure": "bar", "temperature": "K", "cell_area": "cm^2",
          "standard_potential": "V", "potential_slope": "V/K", "oxygen_fraction": "-",
          "transfer_coefficient": "-", "electrons": "-", "exchange_current_density": "A/cm^2",
          "crossover_current_density": "A/cm^2", "area_resistance": "Ohm cm^2",
          "limiting_current_density": "A/cm^2", "concentration_coefficient": "V", "lhv_voltage": "V"}
STACK_PARAMETERS = tuple(Param(k, _UNITS[k]) for k in eqs.STACK_KEYS) + (
    Param("gas_constant", "J/(mol K)", key="plant.constants.gas_constant"),
    Param("faraday", "C/mol", key="plant.constants.faraday"),
)
"""What the stack reads: ``plant.stack.*`` and the two physical constants."""

OUTPUTS = tuple(Variable(*v) for v in (
    ("voltage", "V", "stack voltage V_s"), ("power", "W", "electrical power V_s I"),
    ("cell voltage", "V"), ("current density", "A/cm^2"), ("efficiency", "-", "V_cell / V_LHV"),
    ("hydrogen consumption", "mol/s", "k I / (2F)"),
    ("hydrogen flow", "lpm", "hydrogen consumed at stack temperature and fuel pressure"),
    ("hydrogen flow", "SLPM", "hydrogen consumed at 0 °C, 1 atm"),
    ("air flow", "lpm", "stoichiometric (λ = 1) air at stack temperature and air pressure"),
    ("air flow", "SLPM", "stoichiometric (λ = 1) air at 0 °C, 1 atm"),
))


class PemStack(AbstractPlant):
    """The stack component (module docstring); ``params`` as bound from :data:`STACK_PARAMETERS`.

    Parameters
    ----------
    params : mapping
        ``plant.stack.*`` values by short key plus ``gas_constant`` and ``faraday``; validated by
        :func:`~h2loop.models.pem_stack.check_stack`.
    """

    parameters = STACK_PARAMETERS
    elementwise_inputs = True
    params: dict
    states: tuple = eqx.field(static=True, default=variables(
        ("energy", "J", "stack electrical energy ∫P dt"), ("hydrogen used", "mol", "hydrogen consumed n_H2")))
    inputs: tuple = eqx.field(static=True, default=variables(("current", "A", "stack current I_st")))
    outputs: tuple = eqx.field(static=True, default=OUTPUTS)

    def __init__(self, params):
        checked = eqs.check_stack({k: params[k] for k in eqs.STACK_KEYS if k in params})
        self.params = {**checked, "gas_constant": float(params["gas_constant"]),
                       "faraday": float(params["faraday"])}

    def terms(self, i_st, p, xp=jnp) -> dict:
        """Every quantity at stack current ``i_st`` (array of samples allowed)."""
        j = i_st * (1.0 / p["cell_area"])
        v_cell = eqs.cell_voltage_rhs(j, p, xp)
        v_s = p["cells"] * v_cell
        n_h2 = eqs.hydrogen_consumption(i_st, p["cells"], p["faraday"])
        return {
            "voltage": v_s, "power": v_s * i_st, "cell voltage": v_cell, "current density": j,
            "efficiency": v_cell / p["lhv_voltage"], "hydrogen consumption": n_h2,
            "hydrogen flow [lpm]": eqs.hydrogen_flow_lpm(i_st, p),
            "hydrogen flow [SLPM]": eqs.standard_flow_slpm(n_h2, p["gas_constant"]),
            "air flow [lpm]": eqs.air_flow_lpm(i_st, p),
            "air flow [SLPM]": eqs.standard_flow_slpm(
                eqs.oxygen_consumption(i_st, p["cells"], p["faraday"]) / p["oxygen_fraction"], p["gas_constant"]),
        }

    def f(self, t, x, u, p):
        """``(dE/dt, dn_H2/dt) = (V_s I, k I / 2F)``."""
        q = self.terms(u[0], p)
        return jnp.stack([q["power"], q["hydrogen consumption"]])

    def evaluate_outputs(self, t, x, u, p, xp=jnp):
        q = self.terms(u[0], p, xp)
        return xp.stack([q[v.label] if v.label in q else q[v.name] for v in self.outputs])

    def g(self, t, x, u, p):
        return self.evaluate_outputs(t, x, u, p)
