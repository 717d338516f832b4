"""Energy management of a fuel-cell + battery bus: the common pipeline around a strategy (hybrid.md §5).

Every EMS tick (sample time T_e), from the measurements ``P_md = V_bus I_md``, ``z``, ``V_bus``, ``I_b``,
``P_fc`` and ``E = V_bus + R0_p I_b``:

1. demand filter ``P̄_m = P̄_{m−1} + (T_e/τ_d)(P_md − P̄_{m−1})``, ``P̄_{−1} = 0``;
2. the strategy's raw stack power ``P_raw`` (:mod:`.ems_thermostat`, :mod:`.ems_follower`, :mod:`.ems_fuzzy`,
   :mod:`.ems_ecms`);
3. SOC overrides: ``z ≤ z_min → P_max``, ``z ≥ z_max → P_lo``;
4. clamp to ``[P_lo, P_hi]``: ``P_lo = 0`` (thermostat) or ``P_idle = P_fc(j_idle)``, ``P_hi = min(P_max,
   P_conv,max, P_fc(j_r))``, ``j_r = min(j_max, root of k V_cell(j) = V_bus/r_max)`` (converter ratio limit);
5. ramp ``P_m = P_{m−1} + clamp(P_c − P_{m−1}, −R_dn T_e, R_up T_e)`` (when ``ramp_limit``), ``P_{−1} = P_idle``
   (0 for the thermostat);
6. charge protection ``I_ch = max(0, min(c_ch Q_p, (N_s V_cell,max − E)/R0_p))``,
   ``P_m ← min(P_m, (P_md + (E + R0_p I_ch) I_ch)/η_fc)`` (also the ramp memory);
7. ``j*`` = root of ``k A j V_cell(j) = P_m`` on ``[0, j_max]`` (60 bisection halvings, midpoint),
   ``I*_st = A j*``.

``P_fc(j) = k A j V_cell(j)`` with the stack's polarisation ``V_cell`` (given by the system, so this module
imports no model); ``j_max`` is the root of ``V_cell(j) = V_cell,min`` on ``[0, 0.999 j_L]``, ``P_max =
P_fc(j_max)``.
"""

from __future__ import annotations

from collections.abc import Callable

import equinox as eqx
import jax
import jax.numpy as jnp

from ..core.controller import AbstractController
from ..core.declare import Param
from ..core.errors import ParameterError
from ..core.variable import Variable

__all__ = ["EnergyManager", "EMS_PARAMETERS", "bisect", "stack_limits"]

_E = "ems."
EMS_PARAMETERS = tuple(Param(_E + k, u, path=(k,)) for k, u in (
    ("demand_filter_time", "s"), ("soc_ref", "-"), ("soc_min", "-"), ("soc_max", "-"), ("ramp_limit", "-"),
    ("ramp_up", "W/s"), ("ramp_down", "W/s"), ("soc_time", "s"), ("soc_on", "-"), ("soc_off", "-"),
    ("on_fraction", "-"), ("equivalence_factor", "-"), ("soc_penalty", "-"))) + (
    Param("fc_efficiency", "-", key="plant.fc_converter.efficiency"),
    Param("max_ratio", "-", key="plant.fc_converter.max_ratio"),
    Param("max_converter_power", "W", key="plant.fc_converter.max_power"),
    Param("min_cell_voltage", "V", key="plant.stack.min_cell_voltage"),
    Param("idle_current_density", "A/cm^2", key="plant.stack.idle_current_density"),
    Param("series", "-", key="plant.battery.series"), Param("parallel", "-", key="plant.battery.parallel"),
    Param("cell_capacity", "A h", key="plant.battery.capacity"),
    Param("max_charge_rate", "1/h", key="plant.battery.max_charge_rate"),
    Param("max_discharge_rate", "1/h", key="plant.battery.max_discharge_rate"),
    Param("max_battery_cell_voltage", "V", key="plant.battery.max_cell_voltage"),
)
"""The EMS keys under ``controller.`` and the plant numbers the pipeline needs; the stack's own parameters go
under ``params["stack"]`` (bound by the system with the stack's declaration)."""


def bisect(fn, target, lo, hi, increasing=True, n=60):
    """Midpoint after ``n`` halvings of ``[lo, hi]`` towards the root of ``fn(j) = target``."""
    def body(_, b):
        a, c = b
        mid = 0.5 * (a + c)
        below = fn(mid) < target if increasing else fn(mid) > target
        return jnp.where(below, mid, a), jnp.where(below, c, mid)

    a, c = jax.lax.fori_loop(0, n, body, (jnp.asarray(lo, dtype=float), jnp.asarray(hi, dtype=float)))
    return 0.5 * (a + c)


def stack_limits(cell_voltage, sp, p):
    """``(j_max, P_max, P_idle)`` of the stack parameters ``sp`` under the EMS parameters ``p``."""
    j_max = bisect(lambda j: cell_voltage(j, sp), p["min_cell_voltage"], 0.0,
                   0.999 * sp["limiting_current_density"], increasing=False)
    power = stack_power_fn(cell_voltage, sp)
    return j_max, power(j_max), power(jnp.asarray(p["idle_current_density"], dtype=float))


def stack_power_fn(cell_voltage, sp):
    """``j ↦ k A j V_cell(j)`` [W]."""
    return lambda j: sp["cells"] * sp["cell_area"] * j * cell_voltage(j, sp)


class EnergyManager(AbstractController):
    """The EMS pipeline (module docstring) around ``strategy``.

    Parameters
    ----------
    params : mapping
        As bound from :data:`EMS_PARAMETERS`, plus ``"stack"``: the stack's parameters (``plant.stack.*`` and
        the gas and Faraday constants).
    strategy : eqx.Module
        ``strategy.raw(m, p, mode) -> (P_raw, mode, s)`` with the measurement dict ``m``; ``strategy.floor``
        says whether ``P_lo = P_idle`` (True) or 0.
    cell_voltage : callable
        ``cell_voltage(j, stack_params) -> V_cell`` (the stack model's polarisation).
    sample_time : float
        T_e [s].
    """

    params: dict
    sample_time: float = eqx.field(static=True)
    strategy: eqx.Module
    cell_voltage: Callable = eqx.field(static=True)
    outputs: tuple = eqx.field(static=True, default=(
        Variable("stack current command", "A", "I*_st = A j*"), Variable("stack power command", "W", "P_m"),
        Variable("demand power", "W", "filtered bus demand P̄_m"),
        Variable("equivalence factor", "-", "ECMS s_m (0 for the other strategies)"),
        Variable("thermostat mode", "-", "thermostat q_m (0 for the other strategies)")))

    parameters = EMS_PARAMETERS

    def __init__(self, params, strategy, cell_voltage, sample_time: float = 0.1):
        self.params = {k: (v if k == "stack" else float(v)) for k, v in params.items()}
        p = self.params
        for k in ("demand_filter_time", "ramp_up", "ramp_down", "soc_time", "fc_efficiency", "max_ratio"):
            if not p[k] > 0:
                raise ParameterError(f"controller.ems.{k}", p[k], "(0, inf)")
        if not 0 <= p["soc_min"] < p["soc_max"] <= 1:
            raise ParameterError("controller.ems.soc_min", p["soc_min"], f"[0, soc_max = {p['soc_max']:g})")
        if not 0 < float(sample_time) < float("inf"):
            raise ParameterError("controller.ems.sample_time", sample_time, "(0, inf) s")
        self.sample_time, self.strategy, self.cell_voltage = float(sample_time), strategy, cell_voltage

    def init(self, p):
        """``(P̄_{−1}, P_{−1}, q_{−1})`` = ``(0, P_idle or 0, 0)``."""
        _, _, p_idle = stack_limits(self.cell_voltage, p["stack"], p)
        return (jnp.zeros(()), p_idle if self.strategy.floor else jnp.zeros(()), jnp.zeros(()))

    def measure(self, y, p, p_bar_prev):
        """Step 1 and the quantities every strategy reads."""
        sp = p["stack"]
        j_max, p_max, p_idle = stack_limits(self.cell_voltage, sp, p)
        v_bus, i_b, r0 = y["bus voltage"], y["battery current"], y["battery series resistance"]
        e = v_bus + r0 * i_b
        p_md = v_bus * y["drive current"]
        p_bar = p_bar_prev + (self.sample_time / p["demand_filter_time"]) * (p_md - p_bar_prev)
        q_p = p["parallel"] * p["cell_capacity"]
        i_ch = jnp.maximum(0.0, jnp.minimum(p["max_charge_rate"] * q_p,
                                            (p["series"] * p["max_battery_cell_voltage"] - e) / r0))
        return {"z": y["battery SOC"], "v_bus": v_bus, "i_b": i_b, "r0": r0, "e": e, "p_md": p_md,
                "p_bar": p_bar, "j_max": j_max, "p_max": p_max, "p_idle": p_idle, "i_ch": i_ch, "q_p": q_p,
                "power": stack_power_fn(self.cell_voltage, sp)}

    def step(self, t, y, r, state, p):
        """Steps 1-7 of the module docstring."""
        p_bar_prev, p_prev, mode = state
        sp = p["stack"]
        m = self.measure(y, p, p_bar_prev)
        p_raw, mode, s = self.strategy.raw(m, p, mode)
        p_lo = m["p_idle"] if self.strategy.floor else jnp.zeros(())
        p_raw = jnp.where(m["z"] <= p["soc_min"], m["p_max"], jnp.where(m["z"] >= p["soc_max"], p_lo, p_raw))
        j_r = jnp.minimum(m["j_max"], bisect(lambda j: sp["cells"] * self.cell_voltage(j, sp),
                                             m["v_bus"] / p["max_ratio"], 0.0,
                                             0.999 * sp["limiting_current_density"], increasing=False))
        p_hi = jnp.minimum(jnp.minimum(m["p_max"], p["max_converter_power"]), m["power"](j_r))
        p_c = jnp.clip(p_raw, p_lo, p_hi)
        te = self.sample_time
        ramped = p_prev + jnp.clip(p_c - p_prev, -p["ramp_down"] * te, p["ramp_up"] * te)
        p_m = jnp.where(p["ramp_limit"] > 0.5, ramped, p_c)
        i_ch = m["i_ch"]
        p_m = jnp.minimum(p_m, (m["p_md"] + (m["e"] + m["r0"] * i_ch) * i_ch) / p["fc_efficiency"])
        j_star = bisect(m["power"], p_m, 0.0, m["j_max"])
        out = {"stack current command": sp["cell_area"] * j_star, "stack power command": p_m,
               "demand power": m["p_bar"], "equivalence factor": s, "thermostat mode": mode}
        return out, (m["p_bar"], p_m, mode)
