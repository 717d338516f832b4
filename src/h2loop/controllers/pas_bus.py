"""The pedal-assist motor controller on a battery-backed DC bus (reference spec hybrid.md §4).

The e-bike's PAS/PI (:mod:`h2loop.controllers.pas_pi`, steps 1-5) with the measured bus voltage ``V_bus,n`` in
place of the stack voltage, and three additions. Every sample ``t_n``:

- bus-current limit: with the quasi-steady ``i_a = (d V_bus − K_b ω)/R_a`` in ``d i_a/η_md ≤ I_lim``,
  ``d_lim,bus = [K_b ω + √((K_b ω)² + 4 V_bus η_md R_a I_lim)] / (2 V_bus)``,
  ``I_lim = min(I_bus,max, c_dis Q_p + η_fc P_fc,n / V_bus,n)`` (measured stack power);
- speed taper (EN 15194 cut-off, when ``cutoff``): ``c(v) = 1`` for ``v ≤ v_1``, ``(v_2 − v)/(v_2 − v_1)``
  between, ``0`` for ``v ≥ v_2``;
- applied ratio ``d_n = max(0, min(c(v_n) s_n clamp(u_n, 0, u_max), d_lim, d_lim,bus))``; the PI integrator
  holds when ``d_n < u_n`` and ``e_n > 0`` (conditional integration, as in the e-bike).

``mode = "ratio"`` (assist factor, the R200 cycle): current target ``i* = c(v) s r_a τ̄/(γ K_b)`` (motor torque =
``r_a`` × mean rider wheel torque) and ``d_n = max(0, min((K_b ω + R_a i*)/V_bus, u_max, d_lim, d_lim,bus))``; no
PI. The speed reference is the ``speed reference`` signal when the scenario (or a route) gives one (a NaN value
means none), else the ``speed_reference`` parameter.
"""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp

from ..core.controller import AbstractController
from ..core.declare import Param
from ..core.errors import ParameterError
from ..core.variable import Variable
from .pas_pi import PAS_PI_PARAMETERS, assist_share

__all__ = ["PasBus", "PAS_BUS_PARAMETERS"]

PAS_BUS_PARAMETERS = PAS_PI_PARAMETERS + (
    Param("bus_current_limit", "A"), Param("pas.assist_ratio", "-", path=("assist_ratio",)),
    Param("pas.cutoff", "-", path=("cutoff",)), Param("pas.taper_speed", "m/s", path=("taper_speed",)),
    Param("pas.cutoff_speed", "m/s", path=("cutoff_speed",)),
    Param("gear_ratio", "-", key="plant.bike.gear_ratio"),
    Param("drive_efficiency", "-", key="plant.converter.efficiency"),
    Param("fc_efficiency", "-", key="plant.fc_converter.efficiency"),
    Param("max_discharge_rate", "1/h", key="plant.battery.max_discharge_rate"),
    Param("cell_capacity", "A h", key="plant.battery.capacity"),
    Param("parallel", "-", key="plant.battery.parallel"),
)
"""The e-bike controller's keys plus the bus limit, the pedelec options and the plant numbers they need."""


class PasBus(AbstractController):
    """PAS + PI (or assist-ratio) converter-ratio controller on the bus (module docstring).

    Parameters
    ----------
    params : mapping
        As bound from :data:`PAS_BUS_PARAMETERS`.
    sample_time : float
        T_s [s].
    mode : {"pi", "ratio"}
        Structural (``controller.pas.mode``).
    """

    params: dict
    sample_time: float = eqx.field(static=True)
    mode: str = eqx.field(static=True)
    outputs: tuple = eqx.field(static=True, default=(
        Variable("converter ratio", "-", "motor-drive ratio d_n"), Variable("assist level", "-", "PAS level s_n"),
        Variable("speed demand", "-", "demand u_n before gating and limits"),
        Variable("speed reference", "m/s", "v_ref,n")))

    parameters = PAS_BUS_PARAMETERS

    def __init__(self, params, sample_time: float = 0.01, mode: str = "pi"):
        if mode not in ("pi", "ratio"):
            raise ParameterError("controller.pas.mode", mode, "'pi' or 'ratio'")
        if not 0 < float(sample_time) < float("inf"):
            raise ParameterError("controller.sample_time", sample_time, "(0, inf) s")
        vals = {k: float(v) for k, v in params.items()}
        for k in ("bus_current_limit", "drive_efficiency", "fc_efficiency", "gear_ratio", "back_emf_constant",
                  "resistance", "wheel_radius", "filter_time", "full_assist_torque"):
            if not vals[k] > 0:
                raise ParameterError(f"controller.{k}", vals[k], "(0, inf)")
        if not vals["cutoff_speed"] > vals["taper_speed"] >= 0:
            raise ParameterError("controller.pas.cutoff_speed", vals["cutoff_speed"],
                                 f"above controller.pas.taper_speed = {vals['taper_speed']:g} m/s")
        self.params, self.sample_time, self.mode = vals, float(sample_time), mode

    def init(self, p):
        """``(τ̄_{-1}, I_0) = (0, 0)``."""
        return (jnp.zeros(()), jnp.zeros(()))

    def initial_output(self, p):
        return {"converter ratio": jnp.zeros(()), "assist level": jnp.zeros(()), "speed demand": jnp.zeros(()),
                "speed reference": jnp.asarray(p["speed_reference"], dtype=float)}

    def limits(self, v, v_bus, p_fc, p):
        """``(d_lim, d_lim,bus)`` at speed ``v``, bus voltage ``v_bus`` and measured stack power ``p_fc``."""
        ok = v_bus > 0.0
        vb = jnp.where(ok, v_bus, 1.0)
        kw = p["back_emf_constant"] * v / p["wheel_radius"]
        d_lim = jnp.where(ok, (kw + p["resistance"] * p["current_limit"]) / vb, 0.0)
        q_p = p["cell_capacity"] * p["parallel"]
        i_lim = jnp.minimum(p["bus_current_limit"], p["max_discharge_rate"] * q_p + p["fc_efficiency"] * p_fc / vb)
        rad = kw * kw + 4.0 * vb * p["drive_efficiency"] * p["resistance"] * jnp.maximum(i_lim, 0.0)
        d_bus = jnp.where(ok, (kw + jnp.sqrt(rad)) / (2.0 * vb), 0.0)
        return d_lim, d_bus

    def step(self, t, y, r, state, p):
        """One sample (module docstring); ``y`` needs crank angle, speed, bus voltage, stack power."""
        tau_bar, integ = state
        ts = self.sample_time
        v = y["speed"]
        tau_bar, s = assist_share(y, tau_bar, ts, p)
        taper = jnp.clip((p["cutoff_speed"] - v) / (p["cutoff_speed"] - p["taper_speed"]), 0.0, 1.0)
        c = jnp.where(p["cutoff"] > 0.5, taper, 1.0)
        v_ref = jnp.asarray(p["speed_reference"], dtype=float)
        if "speed reference" in r:  # a signal (NaN: not given, the parameter holds)
            v_ref = jnp.where(jnp.isnan(r["speed reference"]), v_ref, r["speed reference"])
        v_bus = y["bus voltage"]
        d_lim, d_bus = self.limits(v, v_bus, y["stack power"], p)
        if self.mode == "ratio":
            i_star = c * s * p["assist_ratio"] * tau_bar / (p["gear_ratio"] * p["back_emf_constant"])
            kw = p["back_emf_constant"] * v / p["wheel_radius"]
            u = jnp.where(v_bus > 0.0, (kw + p["resistance"] * i_star) / jnp.where(v_bus > 0.0, v_bus, 1.0), 0.0)
            d = jnp.maximum(0.0, jnp.minimum(jnp.minimum(u, p["u_max"]), jnp.minimum(d_lim, d_bus)))
            out = {"converter ratio": d, "assist level": s, "speed demand": u, "speed reference": v_ref}
            return out, (tau_bar, integ)
        e = v_ref - v
        on = p["speed_control"] > 0.5
        u = jnp.where(on, p["nominal_ratio"] + p["kp"] * e + integ, p["nominal_ratio"])
        d = jnp.maximum(0.0, jnp.minimum(c * s * jnp.clip(u, 0.0, p["u_max"]), jnp.minimum(d_lim, d_bus)))
        hold = ((d < u) & (e > 0.0)) | ((u < 0.0) & (e < 0.0)) | ~on
        integ = jnp.where(hold, integ, integ + p["ki"] * ts * e)
        return {"converter ratio": d, "assist level": s, "speed demand": u, "speed reference": v_ref}, (tau_bar, integ)
