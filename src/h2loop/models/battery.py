"""A lithium-ion pack as a component: open-circuit voltage, series resistance R0 and one RC pair.

Huria, Ceraolo, Gazzarri & Jackey (2012), *High fidelity electrical model with thermal dependence for
characterization and simulation of high power lithium battery cells*, IEEE IEVC: tables of ``U_oc``, ``R0``,
``R1``, ``C1`` over state of charge ``z`` (rows) and temperature ``T`` (columns), looked up linearly in ``z``,
then linearly in ``T`` (both clamped to the table). The cell of capacity ``Q_c`` is the table cell
(``Q_H`` = 27.625 Ah) scaled by area::

    R_x,c = f_x R_x,H Q_H / Q_c  (x = 0, 1),     C1_c = f_C C1_H Q_c / Q_H      (τ = R1 C1 unchanged)

and the pack of ``N_s`` series × ``N_p`` parallel cells has ``U_oc,p = N_s U_oc``, ``R_x,p = (N_s/N_p) R_x,c``,
``C1_p = (N_p/N_s) C1_c``, ``Q_p = N_p Q_c``. With the battery current ``I_b`` (input, > 0 discharging) and
``E = U_oc,p(z, T) − V_1``::

    dz/dt   = −η_q I_b / (3600 Q_p)        η_q = 1 for I_b ≥ 0, η_c (coulombic efficiency) for I_b < 0
    dV_1/dt = I_b / C1_p − V_1 / (R1_p C1_p)
    V_t     = E − R0_p I_b                  (terminal voltage)

and the accounting states ``∫ V_t I_b dt`` (battery energy), ``∫ U_oc,p I_b dt`` (chemical energy E_bch),
``∫ (R0_p I_b² + V_1 I_b) dt`` (loss energy E_bl: ohmic and RC branch, so E_bch = energy + E_bl exactly) and
``∫ |I_b| dt / 3600`` (throughput [A h]). The temperature is the isothermal ``temperature`` parameter, or,
with ``thermal`` (``plant.battery.thermal``), a seventh state ``temperature`` T_b (a lumped pack)::

    C_th dT_b/dt = R0_p I_b² + V_1²/R1_p − G_th (T_b − T_amb),     C_th = c_Q N_s N_p Q_c,   T_b(0) = T_amb

(``heat_capacity`` c_Q [J/(K A h)], ``conductance`` G_th [W/K], ``ambient_temperature`` T_amb [K]): the heat of
the ohmic and RC-branch resistances, lost to the ambient through G_th; the tables are then looked up at T_b
(constant extrapolation outside their columns, 278.15-313.15 K for the Huria tables).

Outputs (read no input but the current: ``feedthrough``): ``electromotive force`` E, ``series resistance``
R0_p (what a bus solves its terminal voltage with, :mod:`h2loop.models.dc_bus`), ``OCV`` U_oc,p, and
``terminal voltage`` V_t and ``power`` V_t I_b.
"""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp
import numpy as np

from ..core.declare import Param
from ..core.errors import ParameterError
from ..core.plant import AbstractPlant
from ..core.variable import variables

__all__ = ["Battery", "BATTERY_PARAMETERS", "pack_values"]

BATTERY_PARAMETERS = (
    Param("series", "-"), Param("parallel", "-"), Param("capacity", "A h"), Param("reference_capacity", "A h"),
    Param("r0_factor", "-"), Param("r1_factor", "-"), Param("c1_factor", "-"),
    Param("coulombic_efficiency", "-"), Param("temperature", "K"), Param("ambient_temperature", "K"),
    Param("heat_capacity", "J/(K A h)"), Param("conductance", "W/K"),
    Param("max_discharge_rate", "1/h"), Param("max_charge_rate", "1/h"), Param("max_cell_voltage", "V"),
    Param("min_cell_voltage", "V"), Param("soc_min", "-", key="controller.ems.soc_min"),
    Param("soc_max", "-", key="controller.ems.soc_max"),
    Param("soc_breakpoints", "-"), Param("temperature_breakpoints", "K"), Param("ocv_table", "V"),
    Param("r0_table", "Ohm"), Param("r1_table", "Ohm"), Param("c1_table", "F"),
)
"""What the battery reads under ``plant.battery.``: pack layout, cell capacity, the Huria tables (rows SOC,
columns temperature), their multipliers, the thermal constants, and the limits the plant does not enforce
(C-rates, cell-voltage window, the energy manager's soft SOC window ``controller.ems.soc_min/max``): carried in
its parameters so that a run's flags (:mod:`h2loop.systems.hybrid_metrics`) read each design's own values."""

_POSITIVE = ("series", "parallel", "capacity", "reference_capacity", "r0_factor", "r1_factor", "c1_factor",
             "coulombic_efficiency", "temperature", "ambient_temperature", "heat_capacity", "conductance",
             "max_discharge_rate", "max_charge_rate", "max_cell_voltage", "min_cell_voltage")

_STATES = variables(
    ("SOC", "-", "state of charge z"), ("RC voltage", "V", "pack RC-pair voltage V_1"),
    ("energy", "J", "∫ V_t I_b dt (delivered to the terminals)"),
    ("chemical energy", "J", "E_bch = ∫ U_oc,p I_b dt"),
    ("loss energy", "J", "E_bl = ∫ (R0_p I_b² + V_1 I_b) dt"),
    ("throughput", "A h", "∫ |I_b| dt / 3600"))
_THERMAL = variables(("temperature", "K", "pack temperature T_b (thermal only)"))


def _weights(temp, ts, xp):
    """Interpolation weights of the temperature columns at ``temp`` (clamped): the interpolant of each unit
    vector, so that ``Σ_c w_c col_c`` is the linear interpolation between columns."""
    n = np.shape(ts)[0]
    if n == 1:
        return [1.0]
    return [xp.interp(temp, ts, np.eye(n)[c]) for c in range(n)]


def _segment(z, zs, xp):
    """Segment index and fraction of ``z`` on the breakpoints ``zs`` (clamped: constant extrapolation)."""
    zs = xp.asarray(zs)
    k = xp.clip(xp.searchsorted(zs, z, side="right") - 1, 0, np.shape(zs)[0] - 2)
    lo, hi = zs[k], zs[k + 1]
    return k, xp.clip((z - lo) / (hi - lo), 0.0, 1.0)


def _lookup(table, weights, k, frac, xp):
    """Linear in z (segment ``k``, fraction ``frac``) of the temperature-weighted column of ``table``.

    Linear interpolation is linear in the tabulated values, so weighting the columns first and interpolating
    in z once equals interpolating every column in z and then in temperature (done so for an array of
    temperatures, one per sample).
    """
    if any(np.ndim(w) for w in weights):  # a temperature per sample (the logged states of a thermal pack)
        return sum(w * (table[k, c] + frac * (table[k + 1, c] - table[k, c])) for c, w in enumerate(weights))
    col = xp.asarray(sum(w * table[:, c] for c, w in enumerate(weights)))
    return col[k] + frac * (col[k + 1] - col[k])


def pack_values(z, p, xp=jnp, temp=None) -> dict:
    """``U_oc,p``, ``R0_p``, ``R1_p``, ``C1_p`` [V, Ω, Ω, F] and ``Q_p`` [A h] at SOC ``z`` (scalar)."""
    temp = p["temperature"] if temp is None else temp
    w = _weights(temp, p["temperature_breakpoints"], xp)
    k, frac = _segment(z, p["soc_breakpoints"], xp)
    ns, n_p = p["series"], p["parallel"]
    area = p["capacity"] / p["reference_capacity"]  # Q_c / Q_H
    r0 = _lookup(p["r0_table"], w, k, frac, xp) * p["r0_factor"] / area
    r1 = _lookup(p["r1_table"], w, k, frac, xp) * p["r1_factor"] / area
    c1 = _lookup(p["c1_table"], w, k, frac, xp) * p["c1_factor"] * area
    return {"ocv": ns * _lookup(p["ocv_table"], w, k, frac, xp), "r0": ns / n_p * r0, "r1": ns / n_p * r1,
            "c1": n_p / ns * c1, "capacity": n_p * p["capacity"]}


def _check(params) -> dict:
    p = {k: float(params[k]) for k in _POSITIVE}
    for k in _POSITIVE:
        if not np.isfinite(p[k]) or p[k] <= 0:
            raise ParameterError(f"plant.battery.{k}", p[k], "(0, inf)")
    if p["coulombic_efficiency"] > 1:
        raise ParameterError("plant.battery.coulombic_efficiency", p["coulombic_efficiency"], "(0, 1]")
    if not p["min_cell_voltage"] < p["max_cell_voltage"]:
        raise ParameterError("plant.battery.min_cell_voltage", p["min_cell_voltage"],
                             f"below plant.battery.max_cell_voltage = {p['max_cell_voltage']:g} V")
    for k in ("soc_min", "soc_max"):
        p[k] = float(params[k])
        if not 0.0 <= p[k] <= 1.0:
            raise ParameterError(f"controller.ems.{k}", p[k], "[0, 1]")
    zs = np.asarray(params["soc_breakpoints"], dtype=float)
    ts = np.asarray(params["temperature_breakpoints"], dtype=float).reshape(-1)
    if zs.ndim != 1 or zs.size < 2 or np.any(np.diff(zs) <= 0):
        raise ParameterError("plant.battery.soc_breakpoints", zs.tolist(), "at least 2 increasing values")
    if np.any(np.diff(ts) <= 0):
        raise ParameterError("plant.battery.temperature_breakpoints", ts.tolist(), "increasing values")
    p["soc_breakpoints"], p["temperature_breakpoints"] = zs, ts
    for k in ("ocv_table", "r0_table", "r1_table", "c1_table"):
        tab = np.asarray(params[k], dtype=float).reshape(zs.size, -1) if np.size(params[k]) == zs.size * ts.size \
            else None
        if tab is None or tab.shape != (zs.size, ts.size) or not np.all(np.isfinite(tab)) or np.any(tab <= 0):
            raise ParameterError(f"plant.battery.{k}", np.asarray(params[k]).tolist(),
                                 f"{zs.size} rows (SOC) × {ts.size} columns (temperature) of positive numbers")
        p[k] = tab
    return p


class Battery(AbstractPlant):
    """The pack (module docstring); ``params`` as bound from :data:`BATTERY_PARAMETERS`.

    Parameters
    ----------
    params : mapping
        ``series`` N_s, ``parallel`` N_p, ``capacity`` Q_c [A h], ``reference_capacity`` Q_H [A h], the factors
        f_0, f_1, f_C, ``coulombic_efficiency`` η_c, ``temperature`` T_b [K] (isothermal), the breakpoints and
        the tables (rows SOC, columns temperature; ``U_oc`` [V], ``R0``, ``R1`` [Ω], ``C1`` [F] of the reference
        cell), ``ambient_temperature`` T_amb [K], ``heat_capacity`` c_Q [J/(K A h)], ``conductance`` G_th [W/K].
    initial_soc : float
        z at t = 0 (a scenario's ``initial.battery SOC`` overrides it).
    thermal : bool
        Structural: whether T_b is a state (module docstring) rather than the ``temperature`` parameter.
    """

    parameters = BATTERY_PARAMETERS
    params: dict
    initial_soc: float = eqx.field(static=True)
    thermal: bool = eqx.field(static=True)
    states: tuple = eqx.field(static=True)
    inputs: tuple = eqx.field(static=True, default=variables(("current", "A", "I_b, > 0 discharging")))
    outputs: tuple = eqx.field(static=True, default=variables(
        ("electromotive force", "V", "E = U_oc,p − V_1"), ("series resistance", "Ohm", "R0_p(z, T)"),
        ("OCV", "V", "U_oc,p(z, T)"), ("terminal voltage", "V", "E − R0_p I_b"), ("power", "W", "V_t I_b")))

    def __init__(self, params, initial_soc: float = 0.7, thermal: bool = False):
        self.params = _check(params)
        if not 0.0 <= float(initial_soc) <= 1.0:
            raise ParameterError("initial.battery SOC", initial_soc, "[0, 1]")
        if not isinstance(thermal, bool | np.bool_):
            raise ParameterError("plant.battery.thermal", thermal, "true or false")
        self.initial_soc, self.thermal = float(initial_soc), bool(thermal)
        self.states = _STATES + (_THERMAL if self.thermal else ())

    def feedthrough(self):
        return {"terminal voltage": ("current",), "power": ("current",)}

    def initial_state(self, p):
        if self.thermal:
            return jnp.stack([jnp.asarray(v, dtype=float) for v in (self.initial_soc, 0.0, 0.0, 0.0, 0.0, 0.0,
                                                                     p["ambient_temperature"])])
        return jnp.asarray([self.initial_soc, 0.0, 0.0, 0.0, 0.0, 0.0])

    def temperature(self, x, p):
        """T_b [K]: the state when ``thermal``, else the ``temperature`` parameter."""
        return x[6] if self.thermal else p["temperature"]

    def heat_capacity(self, p):
        """``C_th = c_Q N_s N_p Q_c`` [J/K]."""
        return p["heat_capacity"] * p["series"] * p["parallel"] * p["capacity"]

    def f(self, t, x, u, p):
        """``(dz/dt, dV_1/dt, P_b, U_oc,p I_b, R0_p I_b² + V_1 I_b, |I_b|/3600[, dT_b/dt])``."""
        z, v1, i_b = x[0], x[1], u[0]
        q = pack_values(z, p, temp=self.temperature(x, p))
        eta = jnp.where(i_b >= 0.0, 1.0, p["coulombic_efficiency"])
        loss = q["r0"] * i_b * i_b + v1 * i_b
        chem = q["ocv"] * i_b
        rates = [-eta * i_b / (3600.0 * q["capacity"]), i_b / q["c1"] - v1 / (q["r1"] * q["c1"]),
                 chem - loss, chem, loss, jnp.abs(i_b) / 3600.0]
        if self.thermal:
            heat = q["r0"] * i_b * i_b + v1 * v1 / q["r1"] - p["conductance"] * (x[6] - p["ambient_temperature"])
            rates.append(heat / self.heat_capacity(p))
        return jnp.stack(rates)

    def evaluate_outputs(self, t, x, u, p, xp=jnp):
        q = pack_values(x[0], p, xp, temp=x[6] if self.thermal else None)
        e = q["ocv"] - x[1]
        v_t = e - q["r0"] * u[0]
        return xp.stack([e, q["r0"], q["ocv"], v_t, v_t * u[0]])

    def g(self, t, x, u, p):
        return self.evaluate_outputs(t, x, u, p)
