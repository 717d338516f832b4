"""Equivalent consumption minimisation (hybrid.md §5 d), after Paganelli, Delprat, Guerra, Rimaux & Santin
(2002), IEEE VTC Spring: minimise hydrogen power plus ``s`` × battery chemical power at every EMS tick.

Over the grid ``j_i = j_idle + i (j_max − j_idle)/N``, ``i = 0..N``, with ``P_b,i = P̄_m − η_fc P_fc(j_i)``::

    J_i = k A j_i V_LHV + s_m E I_b,i,     I_b,i = [E − √(E² − 4 R0_p P_b,i)] / (2 R0_p)
    s_m = s_0 + k_s (z_ref − z)                                  (charge-sustaining correction)

(hydrogen in watts of its lower heating value; the battery at its chemical power ``E I_b``, so its ohmic loss
is priced). Feasible points: a real root, ``−I_ch ≤ I_b,i ≤ c_dis Q_p``, no charging when ``z ≥ z_max``, no
discharging when ``z ≤ z_min``, ``V_s(j_i) ≥ (E − R0_p I_b,i)/r_max``, ``P_fc(j_i) ≤ P_conv,max``. ``P_raw =
P_fc(j_i*)`` for the first minimiser ``i*``; with no feasible point, ``i* = N`` when a discharge-side test fails
at ``i = N`` (no real root, ``I_b,N > c_dis Q_p``, or ``I_b,N > 0`` with ``z ≤ z_min``), else 0.
"""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp

__all__ = ["Ecms"]


class Ecms(eqx.Module):
    """The ECMS strategy (module docstring); ``grid`` = N (structural)."""

    grid: int = eqx.field(static=True, default=100)
    cell_voltage: object = eqx.field(static=True, default=None)
    floor: bool = eqx.field(static=True, default=True)

    def choose(self, m, p):
        """``(i*, P_raw, s_m, J)`` on the grid."""
        sp = p["stack"]
        n = self.grid
        j = p["idle_current_density"] + jnp.arange(n + 1) * ((m["j_max"] - p["idle_current_density"]) / n)
        v_cell = self.cell_voltage(j, sp)
        p_fc = sp["cells"] * sp["cell_area"] * j * v_cell
        e, r0, z = m["e"], m["r0"], m["z"]
        p_b = m["p_bar"] - p["fc_efficiency"] * p_fc
        disc = e * e - 4.0 * r0 * p_b
        real = disc >= 0.0
        i_b = (e - jnp.sqrt(jnp.where(real, disc, 0.0))) / (2.0 * r0)
        s = p["equivalence_factor"] + p["soc_penalty"] * (p["soc_ref"] - z)
        cost = sp["cells"] * sp["cell_area"] * j * sp["lhv_voltage"] + s * e * i_b
        dis_fail = ~real | (i_b > p["max_discharge_rate"] * m["q_p"]) | ((i_b > 0.0) & (z <= p["soc_min"]))
        ok = ~dis_fail & (i_b >= -m["i_ch"]) & ~((i_b < 0.0) & (z >= p["soc_max"]))
        ok &= sp["cells"] * v_cell >= (e - r0 * i_b) / p["max_ratio"]
        ok &= p_fc <= p["max_converter_power"]
        best = jnp.argmin(jnp.where(ok, cost, jnp.inf))
        pick = jnp.where(jnp.any(ok), best, jnp.where(dis_fail[n], n, 0))
        return pick, p_fc[pick], s, cost

    def raw(self, m, p, mode):
        """``(P_raw, mode, s_m)``."""
        _, p_raw, s, _ = self.choose(m, p)
        return p_raw, mode, s
