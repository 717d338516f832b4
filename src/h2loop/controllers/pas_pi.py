"""Pedal-assist (PAS) logic with an optional sampled PI speed loop and an armature current limit.

The controller of the fuel-cell bicycle (Hung & Lim 2020, section 3.4; completed by the ``hung2020``
reference specification). Every sample ``t_n = n T_s``, from ``n = 0`` on, with ``τ̄_{-1} = 0``,
``d_{-1} = 0`` and ``I_0 = 0``:

1. torque sensor: ``τ̄_n = τ̄_{n-1} + (T_s/τ_f)(τ_c(θ_n) − τ̄_{n-1})`` with ``τ_c = L_c F_h |cos θ|``;
   assist level ``s_n = clamp(τ̄_n / τ_on, 0, 1)``;
2. demand: ``u_n = d_0`` without speed control, ``u_n = d_0 + K_p e_n + I_n`` with it, ``e_n = v_ref − v_n``;
3. current limit: ``d_lim = (K_b ω_n + R_a I_max) / V_s,n`` with ``ω_n = v_n / R_w`` and the stack voltage
   measured at ``t_n`` with the still-held ``d_{n-1}``; it caps the quasi-steady armature current at I_max;
4. applied ratio ``d_n = max(0, min(s_n clamp(u_n, 0, u_max), d_lim))``, held on ``[t_n, t_{n+1})``;
5. conditional-integration anti-windup: ``I_{n+1} = I_n + K_i T_s e_n`` except when
   ``(d_n < u_n and e_n > 0)`` or ``(u_n < 0 and e_n < 0)`` (output saturation, PAS gating, current limit).

A stack voltage ≤ 0 gives ``d_lim = 0`` (no drive) instead of a division by zero.

Option ``derate`` (the chain of chain spec §5.6): the name of an upstream signal ``s_p`` (e.g. a buffer-pressure
derate) that multiplies the assist level in step 4, ``d_n = max(0, min(s_n s_p clamp(u_n, 0, u_max), d_lim))``;
without it the controller is the one above.
"""

from __future__ import annotations

import math

import equinox as eqx
import jax.numpy as jnp

from ..core.controller import AbstractController
from ..core.declare import Param
from ..core.errors import ParameterError
from ..core.variable import Variable

__all__ = ["PasPI", "PAS_PI_KEYS", "PAS_PI_PARAMETERS", "assist_share"]


def assist_share(y, tau_bar, ts, p):
    """``(τ̄_n, s_n)``: the rider's crank torque τ_c = l_c F_h |cos θ| low-pass filtered over one sample ``ts``
    (τ̄_n = τ̄_{n-1} + (T_s/T_f)(τ_c − τ̄_{n-1})) and the assist share s_n = clamp(τ̄_n / τ_full, 0, 1), shared
    by the PAS speed laws (PI, fuzzy-PID, the hybrid's bus law)."""
    tau_c = p["crank_length"] * p["pedal_force"] * jnp.abs(jnp.cos(y["crank angle"]))
    tau_bar = tau_bar + (ts / p["filter_time"]) * (tau_c - tau_bar)
    return tau_bar, jnp.clip(tau_bar / p["full_assist_torque"], 0.0, 1.0)

PAS_PI_PARAMETERS = (
    Param("pas.filter_time", "s", path=("filter_time",)), Param("pas.full_assist_torque", "N m",
                                                                 path=("full_assist_torque",)),
    Param("current_limit", "A"), Param("nominal_ratio", "-"), Param("kp", "s/m"), Param("ki", "1/m"),
    Param("u_max", "-"), Param("speed_reference", "m/s"), Param("speed_control", "-"),
    Param("back_emf_constant", "V s/rad", key="plant.motor.back_emf_constant"),
    Param("resistance", "Ohm", key="plant.motor.resistance"),
    Param("wheel_radius", "m", key="plant.bike.wheel_radius"),
    Param("crank_length", "m", key="plant.bike.crank_length"),
    Param("pedal_force", "N", key="plant.rider.pedal_force"),
)
"""What the controller reads under ``controller.``: its own numbers and, by their own keys, the plant constants
of its current limit and torque sensor (one key, one value: nothing is copied)."""
PAS_PI_KEYS = tuple(p.where[-1] for p in PAS_PI_PARAMETERS if p.name != "speed_control")
_POSITIVE = ("filter_time", "full_assist_torque", "back_emf_constant", "resistance", "wheel_radius")


class PasPI(AbstractController):
    """PAS + PI converter-ratio controller (module docstring).

    Parameters
    ----------
    params : mapping
        As bound from :data:`PAS_PI_PARAMETERS`: the numbers of :data:`PAS_PI_KEYS`, ``filter_time`` τ_f [s],
        ``full_assist_torque`` τ_on [N·m],
        ``current_limit`` I_max [A], ``nominal_ratio`` d_0 [-], ``kp`` [s/m], ``ki`` [1/m], ``u_max`` [-],
        ``speed_reference`` v_ref [m/s], and the plant's ``back_emf_constant`` K_b [V·s/rad],
        ``resistance`` R_a [Ω], ``wheel_radius`` R_w [m], ``crank_length`` L_c [m], ``pedal_force`` F_h [N].
    sample_time : float
        T_s [s] (0.01 in the reference).
    speed_control : bool, optional
        Whether the PI loop sets the demand (else ``u = d_0``); kept in ``params`` as 1.0 / 0.0 so that runs
        with and without control can share one compiled loop (and one vmapped batch). Default: the value of
        ``params["speed_control"]``, else off.
    output : str
        Name of the written plant input (default ``"converter ratio"``).
    derate : str, optional
        Name of an upstream signal multiplying the assist level (module docstring); default none.
    """

    params: dict
    sample_time: float = eqx.field(static=True)
    outputs: tuple = eqx.field(static=True)
    derate: str | None = eqx.field(static=True, default=None)

    parameters = PAS_PI_PARAMETERS

    def __init__(self, params, sample_time: float = 0.01, speed_control: bool | None = None,
                 output: str = "converter ratio", derate: str | None = None):
        if speed_control is None:
            speed_control = bool(params.get("speed_control", 0.0))
        missing = [k for k in PAS_PI_KEYS if k not in params]
        if missing:
            raise ParameterError("controller", sorted(params), f"a mapping with keys {list(PAS_PI_KEYS)} "
                                 f"(missing {missing})")
        vals = {k: float(params[k]) for k in PAS_PI_KEYS}
        keys = {q.where[-1]: q.full_key("controller") for q in PAS_PI_PARAMETERS}
        for k, v in vals.items():
            if not math.isfinite(v) or (v <= 0 if k in _POSITIVE else v < 0):
                raise ParameterError(keys[k], v, "(0, inf)" if k in _POSITIVE else "[0, inf)")
        if not (isinstance(sample_time, int | float) and 0 < sample_time < float("inf")):
            raise ParameterError("controller.sample_time", sample_time, "(0, inf) s")
        if not isinstance(speed_control, bool):
            raise ParameterError("controller.speed_control", speed_control, "true or false")
        vals["speed_control"] = 1.0 if speed_control else 0.0  # a number, so one compiled loop serves both
        self.params = vals
        self.sample_time = float(sample_time)
        self.derate = derate
        self.outputs = (Variable(output, "-", "converter voltage ratio d_n"),
                        Variable("assist level", "-", "PAS assist level s_n"),
                        Variable("speed demand", "-", "demand u_n before PAS gating and limits"))

    def init(self, p):
        """``(τ̄_{-1}, I_0) = (0, 0)``."""
        return (jnp.zeros(()), jnp.zeros(()))

    def step(self, t, y, r, state, p):
        """Steps 1-5 of the module docstring; ``y`` needs ``crank angle``, ``speed``, ``stack voltage``."""
        tau_bar, integ = state
        ts = self.sample_time
        v = y["speed"]
        tau_bar, s = assist_share(y, tau_bar, ts, p)
        e = p["speed_reference"] - v
        on = p["speed_control"] > 0.5
        u = jnp.where(on, p["nominal_ratio"] + p["kp"] * e + integ, p["nominal_ratio"])
        v_s = y["stack voltage"]
        omega = v / p["wheel_radius"]
        num = p["back_emf_constant"] * omega + p["resistance"] * p["current_limit"]
        d_lim = jnp.where(v_s > 0.0, num / jnp.where(v_s > 0.0, v_s, 1.0), 0.0)
        gate = s if self.derate is None else s * r[self.derate]
        d = jnp.maximum(0.0, jnp.minimum(gate * jnp.clip(u, 0.0, p["u_max"]), d_lim))
        hold = ((d < u) & (e > 0.0)) | ((u < 0.0) & (e < 0.0)) | ~on
        integ = jnp.where(hold, integ, integ + p["ki"] * ts * e)
        out = {self.outputs[0].name: d, "assist level": s, "speed demand": u}
        return out, (tau_bar, integ)

    def initial_output(self, p):
        """``d_{-1} = 0``: the motor is unpowered until the first sample."""
        return {v.name: jnp.zeros(()) for v in self.outputs}
