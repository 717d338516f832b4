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

**Reformate feed** (option ``feed="reformate"``, chain spec §3.5): the anode gas comes from a buffer, so two
more inputs, the anode H2 partial pressure ``P_H2`` [bar] (wet basis, ``max(x_H2 p_B, 1e-9)``) and CO partial
pressure ``p_CO`` [bar], and four changes::

    E_N with P_H2 for P_fuel and P_O2 = y_c P_air,   y_c = ½[x_O2 + x_O2 (λ_air − 1)/(λ_air − x_O2)]
    η_CO = b_CO ln(1 + z),   z = (p_CO / p*_CO) √(j / P_H2)         (j the clamped density [A/cm²])
    V_cell = E_N − V_act − V_ohm − V_conc − η_CO
    W_st = k (I + j_n A) / (2F)                                      (H2 uptake, crossover counted as a loss)

y_c is the mean of the dry cathode inlet and outlet O2 fractions at air stoichiometry λ_air (λ_air → ∞ gives
x_O2); η_CO is the site-blocking CO overpotential of a PtRu anode (Springer et al. 2001; b_CO = 0.210 V/ln 10,
Enbäck & Lindbergh 2005). The state ``hydrogen used`` stays ``k I / 2F``; the uptake is the output
``hydrogen uptake``. The three extra parameters are ``plant.stack.air_stoichiometry``, ``co_tafel_slope`` [V]
and ``co_reference_pressure`` [bar] (:data:`REFORMATE_PARAMETERS`). With ``P_H2 = P_fuel``, ``p_CO = 0`` and
λ_air → ∞ the reformate stack is the hydrogen stack.
"""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp
import numpy as np

from ..core import fastmath
from ..core.declare import Param
from ..core.errors import ParameterError
from ..core.plant import AbstractPlant
from ..core.variable import Variable, variables
from . import pem_stack as eqs

__all__ = ["PemStack", "STACK_PARAMETERS", "REFORMATE_PARAMETERS", "FEEDS"]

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
REFORMATE_PARAMETERS = (Param("air_stoichiometry", "-"), Param("co_tafel_slope", "V"),
                        Param("co_reference_pressure", "bar"))
"""What the reformate-fed stack reads in addition (chain spec §3.5)."""
FEEDS = ("hydrogen", "reformate")
_REFORMATE_INPUTS = variables(("current", "A", "stack current I_st"),
                              ("H2 pressure", "bar", "anode H2 partial pressure P_H2"),
                              ("CO pressure", "bar", "anode CO partial pressure p_CO"))
_REFORMATE_OUTPUTS = variables(("hydrogen uptake", "mol/s", "k (I + j_n A) / 2F"),
                               ("CO overpotential", "V", "η_CO per cell"))
_REFORMATE_RANGES = {"air_stoichiometry": (1.0, np.inf), "co_tafel_slope": (0.0, np.inf),
                     "co_reference_pressure": (0.0, np.inf)}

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
        :func:`~h2loop.models.pem_stack.check_stack`; with ``feed="reformate"`` also the keys of
        :data:`REFORMATE_PARAMETERS` (bind them with :meth:`declaration`).
    feed : {"hydrogen", "reformate"}
        Pure hydrogen at ``fuel_pressure`` (Hung & Lim 2020, the default) or reformate from a buffer (module
        docstring: inputs ``H2 pressure`` and ``CO pressure``, outputs ``hydrogen uptake`` and ``CO overpotential``).
    """

    parameters = STACK_PARAMETERS
    elementwise_inputs = True
    params: dict
    states: tuple = eqx.field(static=True, default=variables(
        ("energy", "J", "stack electrical energy ∫P dt"), ("hydrogen used", "mol", "hydrogen consumed n_H2")))
    inputs: tuple = eqx.field(static=True, default=variables(("current", "A", "stack current I_st")))
    outputs: tuple = eqx.field(static=True, default=OUTPUTS)
    feed: str = eqx.field(static=True, default="hydrogen")

    def __init__(self, params, feed: str = "hydrogen"):
        if feed not in FEEDS:
            raise ParameterError("feed", feed, "one of " + ", ".join(repr(f) for f in FEEDS))
        checked = eqs.check_stack({k: params[k] for k in eqs.STACK_KEYS if k in params})
        self.params = {**checked, "gas_constant": float(params["gas_constant"]),
                       "faraday": float(params["faraday"])}
        self.feed = feed
        if feed == "reformate":
            for key, (lo, hi) in _REFORMATE_RANGES.items():
                v = float(params[key])
                if not (lo < v <= hi) or np.isnan(v):
                    raise ParameterError(f"plant.stack.{key}", v, f"({lo:g}, {hi:g}]")
                self.params[key] = v
            self.inputs = _REFORMATE_INPUTS
            self.outputs = OUTPUTS + _REFORMATE_OUTPUTS

    @staticmethod
    def declaration(feed: str = "hydrogen") -> tuple:
        """The parameters the stack of ``feed`` reads (:data:`STACK_PARAMETERS`, plus the reformate ones)."""
        return STACK_PARAMETERS + (REFORMATE_PARAMETERS if feed == "reformate" else ())

    def feedthrough(self):
        if self.feed == "hydrogen":
            return None
        names = tuple(v.name for v in self.inputs)
        return {v.name: names for v in self.outputs}

    def _reformate_cell(self, j, p_h2, p_co, p, xp):
        """``(V_cell, η_CO)`` on reformate (module docstring)."""
        x_o2, lam = p["oxygen_fraction"], p["air_stoichiometry"]
        y_c = 0.5 * (x_o2 + x_o2 * (lam - 1.0) / (lam - x_o2))
        v = eqs.cell_voltage_rhs(j, {**p, "fuel_pressure": p_h2, "oxygen_fraction": y_c}, xp)
        jc = xp.maximum(xp.minimum(j, eqs.J_CLAMP * p["limiting_current_density"]), 0.0)
        log = fastmath.log if xp is jnp else xp.log  # vectorisable in a batch, as the losses of cell_voltage_rhs
        eta = p["co_tafel_slope"] * log(1.0 + p_co / p["co_reference_pressure"] * xp.sqrt(jc / p_h2))
        return v - eta, eta

    def terms(self, i_st, p, xp=jnp, u=None) -> dict:
        """Every quantity at stack current ``i_st`` (array of samples allowed); ``u`` the full inputs
        (reformate feed)."""
        j = i_st * (1.0 / p["cell_area"])
        if self.feed == "reformate":
            v_cell, eta = self._reformate_cell(j, u[1], u[2], p, xp)
        else:
            v_cell = eqs.cell_voltage_rhs(j, p, xp)
        v_s = p["cells"] * v_cell
        n_h2 = eqs.hydrogen_consumption(i_st, p["cells"], p["faraday"])
        extra = {}
        if self.feed == "reformate":
            crossover = p["crossover_current_density"] * p["cell_area"]
            extra = {"hydrogen uptake": eqs.hydrogen_consumption(i_st + crossover, p["cells"], p["faraday"]),
                     "CO overpotential": eta}
        return extra | {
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
        q = self.terms(u[0], p, u=u)
        return jnp.stack([q["power"], q["hydrogen consumption"]])

    def evaluate_outputs(self, t, x, u, p, xp=jnp):
        q = self.terms(u[0], p, xp, u)
        return xp.stack([q[v.label] if v.label in q else q[v.name] for v in self.outputs])

    def g(self, t, x, u, p):
        return self.evaluate_outputs(t, x, u, p)
