"""The chain's 1 s supervisory controller: PrOx air, purge, buffer pressure, reformer structure 1 (chain spec §5).

At every tick ``t_k = k T`` (T = 1 s), from the instantaneous measurements (reformer outlet, buffer), in order:

1. PrOx air by ratio: ``F_air = λ_set F_CO,meas / (2 y_O2)``;
2. purge: ``F_I = (CO + CO2 + CH4 + EtOH + AcH)_meas + (1 − y_O2) F_air``;
   ``u_ratio = F_I / [(1 − x_ref)(1 − x_H2O) C_v (p_B − p_amb)]`` (1 if ``p_B − p_amb ≤ 1e-9``),
   ``u_rel = clamp((p_B − p_rel)/Δp_rel, 0, 1)``, ``u_p = min(max(u_ratio, u_rel), 1)``;
3. outer PI on buffer pressure: ``F_H2,ref = clamp(F_H2,0 + K_p,B (p_set − p_B) + I_B, lo, hi)``, both gains
   scaled by ``V / V_gain`` (the volume they are tuned for, ``controller.buffer.gain_volume``);
4. loop 1 (F_E → F_H2): ``F_E = clamp(F_E,ff + K_p1 (F_H2,ref − F_H2) + I_1)``, ``F_E,ff = F_H2,ref / Y_0``;
5. loop 2 (F_W → CO/H2): ``F_W = clamp(F_W,ff + K_p2 (r_CO F_H2 − F_CO) + I_2)``, ``F_W,ff = F_E,ff F_W,0/F_E,0``;

and the assist derate of the bicycle's PAS/PI, ``s_p = clamp((p_B − p_min)/(p_low − p_min), 0, 1)``. The PI
laws are :class:`~h2loop.controllers.decentralized.DecentralizedPI` (conditional-integration anti-windup): the
outer loop one loop about ``F_H2,0``, the inner the two loops of structure 1, whose bias is the set-point
feedforward of this tick. All integrators start at 0 (bumpless from the initial steady state).
"""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp

from ..core.controller import AbstractController
from ..core.declare import Param
from ..core.variable import variables
from .decentralized import DecentralizedPI

__all__ = ["ChainSupervisor", "SUPERVISOR_PARAMETERS", "MEASURED"]

SUPERVISOR_PARAMETERS = (
    Param("prox.lambda", "-", path=("lambda",)), Param("purge.h2_fraction", "-", path=("x_ref",)),
    Param("purge.relief_pressure", "bar", path=("p_rel",)), Param("purge.relief_band", "bar", path=("dp_rel",)),
    Param("buffer.pressure_setpoint", "bar", path=("p_set",)),
    Param("reformer.co_ratio", "-", path=("co_ratio",)), Param("pas.derate_pressures", "bar", path=("derate",)),
    Param("y_o2", "-", key="plant.prox.air_oxygen_fraction"),
    Param("c_v", "mol/(s bar)", key="plant.buffer.valve_coefficient"),
    Param("p_amb", "bar", key="plant.buffer.ambient_pressure"),
    Param("volume", "m^3", key="plant.buffer.volume"), Param("buffer.gain_volume", "m^3", path=("v_ref",)),
)
"""The numbers the supervisor reads under ``controller.`` (and three plant constants by their own keys)."""

MEASURED = ("reformer H2", "reformer CO", "reformer CO2", "reformer CH4", "reformer EtOH", "reformer AcH",
            "buffer pressure", "anode H2O fraction")
"""The measurements the supervisor reads (public names of the chain's outputs)."""


class ChainSupervisor(AbstractController):
    """The supervisor (module docstring).

    Parameters
    ----------
    params : mapping
        As bound from :data:`SUPERVISOR_PARAMETERS`.
    outer : DecentralizedPI
        One loop, measurement ``buffer pressure``, reference ``pressure setpoint``, output ``H2 setpoint``, about
        ``F_H2,0`` within the F_H2 limits.
    inner : DecentralizedPI
        Structure 1: loop 1 (``reformer H2`` → ``ethanol feed``, reference ``H2 setpoint``) and loop 2
        (``reformer CO`` → ``water feed``, reference ``CO setpoint``), biases ``F_E,0``, ``F_W,0``.
    initial : mapping
        ``air``, ``purge`` (the outputs held before the first tick).
    """

    params: dict
    outer: DecentralizedPI
    inner: DecentralizedPI
    sample_time: float = eqx.field(static=True)
    outputs: tuple = eqx.field(static=True, default=variables(
        ("air to PrOx", "mol/s", "F_air"), ("purge opening", "-", "u_p"), ("H2 setpoint", "mol/s", "F_H2,ref"),
        ("ethanol feed", "mol/s", "F_E"), ("water feed", "mol/s", "F_W"), ("PAS derate", "-", "s_p")))

    parameters = SUPERVISOR_PARAMETERS

    def __init__(self, params, outer: DecentralizedPI, inner: DecentralizedPI, initial, sample_time: float = 1.0):
        self.outer, self.inner = outer, inner
        self.sample_time = float(sample_time)
        self.params = {**{k: jnp.asarray(v, dtype=float) for k, v in params.items()},
                       "outer": outer.params, "inner": inner.params,
                       "initial": {k: jnp.asarray(float(v)) for k, v in initial.items()}}

    def init(self, p):
        return (self.outer.init(p["outer"]), self.inner.init(p["inner"]))

    def initial_output(self, p):
        inner = p["inner"]
        return {"air to PrOx": p["initial"]["air"], "purge opening": p["initial"]["purge"],
                "H2 setpoint": p["outer"]["loop1"]["u0"], "ethanol feed": inner["loop1"]["u0"],
                "water feed": inner["loop2"]["u0"],
                "PAS derate": jnp.ones(())}

    def step(self, t, y, r, state, p):
        """Items 1-5 of the module docstring and the derate, in that order."""
        h2, co, p_b = y["reformer H2"], y["reformer CO"], y["buffer pressure"]
        air = p["lambda"] * co / (2.0 * p["y_o2"])
        inert = co + y["reformer CO2"] + y["reformer CH4"] + y["reformer EtOH"] + y["reformer AcH"]
        inert = inert + (1.0 - p["y_o2"]) * air
        dp = p_b - p["p_amb"]
        open_dp = dp > 1e-9
        den = (1.0 - p["x_ref"]) * (1.0 - y["anode H2O fraction"]) * p["c_v"] * jnp.where(open_dp, dp, 1.0)
        u_ratio = jnp.where(open_dp, inert / den, 1.0)
        u_rel = jnp.clip((p_b - p["p_rel"]) / p["dp_rel"], 0.0, 1.0)
        purge = jnp.minimum(jnp.maximum(u_ratio, u_rel), 1.0)
        scale = p["volume"] / p["v_ref"]  # the outer gains scale with the buffer volume (spec §5)
        lp = p["outer"]["loop1"]
        outer_p = {"loop1": {**lp, "kp": lp["kp"] * scale, "ki": lp["ki"] * scale}}
        ref, s_outer = self.outer.step(t, y, {"pressure setpoint": p["p_set"]}, state[0], outer_p)
        h2_ref = ref["H2 setpoint"]
        e0, w0 = p["inner"]["loop1"]["u0"], p["inner"]["loop2"]["u0"]
        e_ff = h2_ref * (e0 / p["outer"]["loop1"]["u0"])  # F_H2,ref / Y_0, Y_0 = F_H2,0 / F_E,0
        w_ff = e_ff * (w0 / e0)
        inner_p = {"loop1": {**p["inner"]["loop1"], "u0": e_ff}, "loop2": {**p["inner"]["loop2"], "u0": w_ff}}
        bus = {"H2 setpoint": h2_ref, "CO setpoint": p["co_ratio"] * h2}
        u, s_inner = self.inner.step(t, y, bus, state[1], inner_p)
        p_min, p_low = p["derate"][0], p["derate"][1]
        derate = jnp.clip((p_b - p_min) / (p_low - p_min), 0.0, 1.0)
        out = {"air to PrOx": air, "purge opening": purge, "H2 setpoint": h2_ref, "ethanol feed": u["ethanol feed"],
               "water feed": u["water feed"], "PAS derate": derate}
        return out, (s_outer, s_inner)
