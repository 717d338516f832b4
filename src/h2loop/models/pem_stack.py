"""PEM fuel-cell stack: polarisation, consumption, flows and efficiency (Hung & Lim 2020, eqs. 14-21).

Cell voltage at current density ``j = I_st / A_cell`` [A/cm²]::

    E_N    = E0(T) + (R T / 2F) ln(P_H2 · P_O2^½ / a_H2O)      (15)   E0(T) = E0 − s (T − 298.15 K)
    V_act  = (R T / (α n F)) ln((j + j_n) / j_0)               (16)   Tafel with crossover current j_n
    V_ohm  = j r,  r = R_i + R_e  [Ω·cm²]                       (17)
    V_conc = B_c ln(j_L / (j_L − j))                           (18)
    V_s    = k (E_N − V_act − V_ohm − V_conc)                  (19)

with pressures in bar (standard state 1 bar), dry hydrogen ``P_H2 = P_fuel``, ``P_O2 = x_O2 P_air`` and liquid
product water (``a_H2O = 1``). Consumption of a stack of ``k`` cells at current ``I_st`` [A]::

    ṅ_H2 = k I_st / (2F),   ṅ_O2 = k I_st / (4F)  [mol/s]      (20)-(21), W = M ṅ  [g/s]

Flows in lpm are at stack temperature and supply pressure (``ṅ R T / P``), the air flow at λ = 1
(``ṅ_O2 / x_O2``); standard flows (SLPM) at 0 °C and 1 atm. Efficiency ``η = V_cell / V_LHV`` (1.253 V).

Two families of functions share these equations:

- the stand-alone functions (:func:`cell_voltage`, :func:`stack_voltage`, :func:`polarization_curve`, ...)
  take numbers or arrays, validate them and raise :class:`~h2loop.core.ParameterError` for a pressure ≤ 0,
  fewer than 1 cell, a temperature outside [273.15, 373.15] K or a current density at or above ``j_L``;
- :func:`cell_voltage_rhs` is the jit-able version used in a plant's right-hand side: it never raises and
  clamps ``j`` to ``0.999 j_L`` in all three loss terms (reference spec, section 2).

A stack is described by a mapping with the keys of the ``plant.stack.*`` parameters of ``hung2020``
(``cells``, ``fuel_pressure`` [bar], ``air_pressure`` [bar], ``temperature`` [K], ``cell_area`` [cm²],
``standard_potential``, ``potential_slope``, ``oxygen_fraction``, ``transfer_coefficient``, ``electrons``,
``exchange_current_density``, ``crossover_current_density``, ``area_resistance``,
``limiting_current_density``, ``concentration_coefficient``, ``lhv_voltage``), optionally with
``gas_constant`` and ``faraday`` (default: CODATA 2018).
"""

from __future__ import annotations

from collections.abc import Mapping

import jax.numpy as jnp
import numpy as np

from ..core import fastmath
from ..core.errors import ParameterError

__all__ = [
    "GAS_CONSTANT", "FARADAY", "MOLAR_MASS_H2", "MOLAR_MASS_O2", "STACK_KEYS", "J_CLAMP",
    "check_stack", "nernst_voltage", "activation_loss", "ohmic_loss", "concentration_loss",
    "cell_voltage", "cell_voltage_rhs", "open_circuit_voltage", "stack_voltage", "stack_power",
    "polarization_curve", "efficiency", "hydrogen_consumption", "oxygen_consumption", "hydrogen_mass_flow",
    "oxygen_mass_flow", "hydrogen_flow_lpm", "air_flow_lpm", "standard_flow_slpm",
]

GAS_CONSTANT = 8.314462618
"""R [J/(mol·K)], CODATA 2018."""
FARADAY = 96485.33212
"""F [C/mol], CODATA 2018."""
MOLAR_MASS_H2 = 2.01588
"""M_H2 [g/mol]."""
MOLAR_MASS_O2 = 31.9988
"""M_O2 [g/mol]."""
J_CLAMP = 0.999
"""Inside the right-hand side ``j`` is limited to ``J_CLAMP · j_L``."""
T_STANDARD = 273.15
P_STANDARD = 101325.0
_LPM = 6e4  # m³/s -> L/min
_BAR = 1e5

STACK_KEYS = ("cells", "fuel_pressure", "air_pressure", "temperature", "cell_area", "standard_potential",
              "potential_slope", "oxygen_fraction", "transfer_coefficient", "electrons",
              "exchange_current_density", "crossover_current_density", "area_resistance",
              "limiting_current_density", "concentration_coefficient", "lhv_voltage")

# (key, low, high, low inclusive) for the stand-alone checks
_RANGES = (
    ("cells", 1.0, np.inf, True), ("fuel_pressure", 0.0, np.inf, False), ("air_pressure", 0.0, np.inf, False),
    ("temperature", 273.15, 373.15, True), ("cell_area", 0.0, np.inf, False),
    ("oxygen_fraction", 0.0, 1.0, False), ("transfer_coefficient", 0.0, 1.0, False),
    ("electrons", 0.0, np.inf, False), ("exchange_current_density", 0.0, np.inf, False),
    ("crossover_current_density", 0.0, np.inf, True), ("area_resistance", 0.0, np.inf, True),
    ("limiting_current_density", 0.0, np.inf, False), ("concentration_coefficient", 0.0, np.inf, True),
    ("lhv_voltage", 0.0, np.inf, False),
)


def _RF(sp):
    return sp.get("gas_constant", GAS_CONSTANT), sp.get("faraday", FARADAY)


def check_stack(sp: Mapping) -> dict:
    """Validate a stack mapping; return it as a dict of floats.

    Raises
    ------
    ParameterError
        Naming ``plant.stack.<key>``, its value and the valid range (e.g. a pressure ≤ 0, ``cells < 1``,
        a temperature outside [273.15, 373.15] K); also for a missing key.
    """
    out = {}
    for key in STACK_KEYS:
        if key not in sp:
            raise ParameterError(f"plant.stack.{key}", None, "a number (the key is missing)")
    for key, value in sp.items():
        out[key] = float(value)
    for key, lo, hi, incl in _RANGES:
        v = out[key]
        ok = np.isfinite(v) and (v >= lo if incl else v > lo) and v <= hi
        if not ok:
            lb = "[" if incl else "("
            hb = "]" if np.isfinite(hi) else ")"
            raise ParameterError(f"plant.stack.{key}", v, f"{lb}{lo:g}, {hi:g}{hb}")
    return out


def _check_j(j, sp):
    j = np.asarray(j, dtype=float)
    jl = sp["limiting_current_density"]
    bad = ~np.isfinite(j) | (j < 0) | (j >= jl)
    if np.any(bad):
        v = j[bad].ravel()[0] if j.ndim else float(j)
        raise ParameterError("current density", float(v), f"[0, {jl:g}) A/cm² (below the limiting current "
                             "density plant.stack.limiting_current_density)")
    return j


# -- the equations (jnp, no checks; shared by both families) -----------------------------------------
def nernst_voltage(sp, xp=jnp):
    """E_N [V] of eq. 15: ``E0(T) + (RT/2F) ln(P_H2 · (x_O2 P_air)^½)`` with ``a_H2O = 1``."""
    R, F = _RF(sp)
    T = sp["temperature"]
    e0 = sp["standard_potential"] - sp["potential_slope"] * (T - 298.15)
    p_o2 = sp["oxygen_fraction"] * sp["air_pressure"]
    return e0 + R * T / (2.0 * F) * xp.log(sp["fuel_pressure"] * xp.sqrt(p_o2))


def activation_loss(j, sp, xp=jnp):
    """V_act [V] of eq. 16 with crossover: ``(RT/(α n F)) ln((j + j_n)/j_0)``, j in A/cm²."""
    R, F = _RF(sp)
    b = R * sp["temperature"] / (sp["transfer_coefficient"] * sp["electrons"] * F)
    return b * xp.log((j + sp["crossover_current_density"]) / sp["exchange_current_density"])


def ohmic_loss(j, sp):
    """V_ohm [V] of eq. 17: ``j r``."""
    return j * sp["area_resistance"]


def concentration_loss(j, sp, xp=jnp):
    """V_conc [V] of eq. 18: ``B_c ln(j_L / (j_L − j))``."""
    jl = sp["limiting_current_density"]
    return sp["concentration_coefficient"] * xp.log(jl / (jl - j))


def _cell(j, sp, xp):
    return (nernst_voltage(sp, xp) - activation_loss(j, sp, xp) - ohmic_loss(j, sp)
            - concentration_loss(j, sp, xp))


def cell_voltage_rhs(j, sp, xp=jnp):
    """Cell voltage [V] for the right-hand side: no checks, ``j`` clamped to ``0.999 j_L`` in the losses.

    The same equations as :func:`cell_voltage`, arranged for speed: the logarithms are split so that the
    parameter-only terms (``ln j_0``, ``ln j_L``, ``E_N``) are loop invariants and no division remains; the
    current-dependent ones use :func:`h2loop.core.fastmath.log` (vectorisable in a batch). ``xp`` is the
    array namespace (``jax.numpy``, or ``numpy`` to evaluate logged samples without compiling).
    """
    R, F = _RF(sp)
    jl = sp["limiting_current_density"]
    j = xp.minimum(j, J_CLAMP * jl)
    log = fastmath.log if xp is jnp else xp.log
    b = R * sp["temperature"] / (sp["transfer_coefficient"] * sp["electrons"] * F)
    v_act = b * (log(j + sp["crossover_current_density"]) - xp.log(sp["exchange_current_density"]))
    v_conc = sp["concentration_coefficient"] * (xp.log(jl) - log(jl - j))
    return nernst_voltage(sp, xp) - v_act - ohmic_loss(j, sp) - v_conc


# -- stand-alone, validated --------------------------------------------------------------------------
def cell_voltage(current_density, sp: Mapping):
    """Cell voltage [V] at ``current_density`` [A/cm²] (array), validated (raises for j ≥ j_L)."""
    sp = check_stack(sp)
    j = _check_j(current_density, sp)
    return _cell(j, sp, np)


def open_circuit_voltage(sp: Mapping) -> float:
    """Cell voltage at zero current [V] (finite thanks to the crossover current j_n)."""
    return float(cell_voltage(0.0, sp))


def stack_voltage(current, sp: Mapping):
    """Stack voltage V_s [V] of eq. 19 at stack current ``current`` [A]."""
    sp = check_stack(sp)
    return sp["cells"] * cell_voltage(np.asarray(current, dtype=float) / sp["cell_area"], sp)


def stack_power(current, sp: Mapping):
    """Stack power ``V_s I_st`` [W]."""
    return stack_voltage(current, sp) * np.asarray(current, dtype=float)


def polarization_curve(sp: Mapping, n: int = 200, j_max: float | None = None) -> dict:
    """Polarisation and power curves on ``n`` current densities from 0 to ``j_max`` (default 0.99 j_L).

    Returns a dict of arrays: ``current density [A/cm²]``, ``cell voltage [V]``, ``power density [W/cm²]``,
    ``stack current [A]``, ``stack voltage [V]``, ``stack power [W]``, ``efficiency [-]``.
    """
    sp = check_stack(sp)
    if not (isinstance(n, int) and n >= 2):
        raise ParameterError("n", n, "an integer >= 2")
    jl = sp["limiting_current_density"]
    j_max = 0.99 * jl if j_max is None else float(j_max)
    j = np.linspace(0.0, j_max, n)
    v = cell_voltage(j, sp)
    i = j * sp["cell_area"]
    return {"current density [A/cm²]": j, "cell voltage [V]": v, "power density [W/cm²]": v * j,
            "stack current [A]": i, "stack voltage [V]": sp["cells"] * v,
            "stack power [W]": sp["cells"] * v * i, "efficiency [-]": v / sp["lhv_voltage"]}


def efficiency(cell_volts, sp: Mapping | None = None):
    """LHV efficiency ``V_cell / V_LHV`` [-] (Simulink Fuel Cell Stack convention, V_LHV = 1.253 V)."""
    v_lhv = 1.253 if sp is None else float(sp["lhv_voltage"])
    return np.asarray(cell_volts, dtype=float) / v_lhv


# -- consumption (eqs. 20-21) and flows; jnp so the plant can use them ---------------------------------
def hydrogen_consumption(current, cells, faraday: float = FARADAY):
    """ṅ_H2 = k I_st / (2F) [mol/s] (eq. 20)."""
    return cells * current * (0.5 / faraday)


def oxygen_consumption(current, cells, faraday: float = FARADAY):
    """ṅ_O2 = k I_st / (4F) [mol/s] (eq. 21)."""
    return cells * current * (0.25 / faraday)


def hydrogen_mass_flow(current, cells, faraday: float = FARADAY):
    """W_H2 = M_H2 ṅ_H2 [g/s] (eq. 20)."""
    return MOLAR_MASS_H2 * hydrogen_consumption(current, cells, faraday)


def oxygen_mass_flow(current, cells, faraday: float = FARADAY):
    """W_O2 = M_O2 ṅ_O2 [g/s] (eq. 21)."""
    return MOLAR_MASS_O2 * oxygen_consumption(current, cells, faraday)


def hydrogen_flow_lpm(current, sp: Mapping):
    """Hydrogen consumed [L/min] at stack temperature and fuel supply pressure: ``ṅ_H2 R T / P_fuel``."""
    R, F = _RF(sp)
    n = hydrogen_consumption(current, sp["cells"], F)
    return n * R * sp["temperature"] / (sp["fuel_pressure"] * _BAR) * _LPM


def air_flow_lpm(current, sp: Mapping):
    """Stoichiometric (λ = 1) air [L/min] at stack temperature and air pressure, ``(ṅ_O2/x_O2) R T/P_air``."""
    R, F = _RF(sp)
    n = oxygen_consumption(current, sp["cells"], F) / sp["oxygen_fraction"]
    return n * R * sp["temperature"] / (sp["air_pressure"] * _BAR) * _LPM


def standard_flow_slpm(moles_per_s, gas_constant: float = GAS_CONSTANT):
    """A molar flow [mol/s] as standard litres per minute (0 °C, 1 atm): ``ṅ R 273.15 K / 101325 Pa``."""
    return moles_per_s * gas_constant * T_STANDARD / P_STANDARD * _LPM
