"""The bicycle's speed loop as seed 001's hybrid fuzzy-PID: PAS gating and current limit of :class:`PasPI`, the
demand from an ideal-form PI whose proportional gain a Mamdani FIS schedules on error and power.

Every sample ``t_n = n T_s`` (steps 1, 3, 4 and the derate as :class:`~h2loop.controllers.pas_pi.PasPI`):

1. torque sensor and assist level ``s_n`` (PasPI step 1);
2. demand ``u_n = d_0 + K_p,n (e_n + I_n)``, ``e_n = v_ref − v_n``, with the gain of seed 001 (Maghfiroh et al.
   2020, eq. 4; the 25 rules of :func:`~h2loop.controllers.fuzzy_pid.kp_scheduler`)::

       K_p,n = k_max · FIS(e_n / e_scale, P_n / p_scale),   I_{n+1} = I_n + K_I T_s e_n

   scaled to this motor as seed 001 scales its own: the medium gain (FIS = 0.5) is the bicycle's PI gain
   (``k_max = 2 K_p``, ``K_I = K_i / K_p``, so at FIS = 0.5 the loop is PasPI's), ``e_scale`` the speed error
   that saturates that PI (``(u_max − d_0) / K_p``), ``p_scale`` twice the stack power of the hardest cruise
   (``controller.fuzzy.power_scale``, as seed 001 takes twice its motor's rating); ``P_n`` is the stack power
   measured at ``t_n``. No derivative term: the bicycle's reference loop is a PI and the speed carries the
   pedalling ripple;
3. current limit and applied ratio ``d_n = max(0, min(s_n s_p clamp(u_n, 0, u_max), d_lim))`` (PasPI 3-4);
4. conditional integration as PasPI's: ``I`` holds when ``(d_n < u_n and e_n > 0)`` or ``(u_n < 0 and e_n < 0)``.
"""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp

from ..core.declare import Param
from ..core.errors import ParameterError
from .fuzzy import MamdaniFIS
from .fuzzy_pid import kp_scheduler
from .pas_pi import PAS_PI_PARAMETERS, PasPI, assist_share

__all__ = ["PasFuzzyPID", "PAS_FUZZY_PARAMETERS"]

PAS_FUZZY_PARAMETERS = PAS_PI_PARAMETERS + (Param("fuzzy.power_scale", "W", path=("p_scale",)),)
"""PasPI's parameters and the power scale of the FIS (``controller.fuzzy.power_scale``)."""


class PasFuzzyPID(PasPI):
    """PAS gating with the fuzzy-scheduled PI demand (module docstring); arguments as :class:`PasPI`, plus
    ``fis`` (two inputs, error and power, output on [0, 1]; default seed 001's 25-rule scheduler)."""

    fis: MamdaniFIS
    power: str = eqx.field(static=True, default="stack power")
    parameters = PAS_FUZZY_PARAMETERS

    def __init__(self, params, sample_time: float = 0.01, speed_control: bool | None = None,
                 output: str = "converter ratio", derate: str | None = None, fis: MamdaniFIS | None = None):
        super().__init__(params, sample_time, speed_control, output, derate)
        p_scale = float(params["p_scale"])
        if not p_scale > 0:
            raise ParameterError("controller.fuzzy.power_scale", p_scale, "(0, inf) W")
        kp = self.params["kp"]
        if not kp > 0:
            raise ParameterError("controller.kp", kp, "(0, inf) for the fuzzy-PID (its medium gain)")
        self.params = {**self.params, "p_scale": p_scale}
        self.fis = kp_scheduler() if fis is None else fis
        if len(self.fis.inputs) != 2:
            raise ParameterError("fis inputs", self.fis.input_names, "two inputs (error, power)")

    def step(self, t, y, r, state, p):
        """Steps 1-4 of the module docstring; ``y`` needs ``crank angle``, ``speed``, ``stack voltage``, power."""
        tau_bar, integ = state
        ts = self.sample_time
        v = y["speed"]
        tau_bar, s = assist_share(y, tau_bar, ts, p)
        e = p["speed_reference"] - v
        e_scale = (p["u_max"] - p["nominal_ratio"]) / p["kp"]
        gain = 2.0 * p["kp"] * self.fis(e / e_scale, y[self.power] / p["p_scale"])
        on = p["speed_control"] > 0.5
        u = jnp.where(on, p["nominal_ratio"] + gain * (e + integ), p["nominal_ratio"])
        v_s = y["stack voltage"]
        num = p["back_emf_constant"] * v / p["wheel_radius"] + p["resistance"] * p["current_limit"]
        d_lim = jnp.where(v_s > 0.0, num / jnp.where(v_s > 0.0, v_s, 1.0), 0.0)
        gate = s if self.derate is None else s * r[self.derate]
        d = jnp.maximum(0.0, jnp.minimum(gate * jnp.clip(u, 0.0, p["u_max"]), d_lim))
        hold = ((d < u) & (e > 0.0)) | ((u < 0.0) & (e < 0.0)) | ~on
        integ = jnp.where(hold, integ, integ + (p["ki"] / p["kp"]) * ts * e)
        out = {self.outputs[0].name: d, "assist level": s, "speed demand": u}
        return out, (tau_bar, integ)
