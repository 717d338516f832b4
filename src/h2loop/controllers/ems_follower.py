"""Power follower with an SOC correction (hybrid.md §5 b); the pipeline's ramp limit makes it ramp-limited.

``P_raw = P̄_m/η_fc + K_s (z_ref − z)``, ``K_s = 3600 Q_p U_nom/τ_soc``, ``U_nom = N_s × 3.7127 V`` (the
Huria cell's 20 °C OCV at z = 0.5): the battery's charge error is returned in ``τ_soc``.
"""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp

__all__ = ["Follower", "NOMINAL_CELL_VOLTAGE"]

NOMINAL_CELL_VOLTAGE = 3.7127
"""U_nom per cell [V] of the SOC gain (hybrid.md §5 b)."""


class Follower(eqx.Module):
    """The follower strategy (module docstring)."""

    floor: bool = eqx.field(static=True, default=True)

    def raw(self, m, p, mode):
        """``(P_raw, mode, 0)``."""
        k_s = 3600.0 * m["q_p"] * p["series"] * NOMINAL_CELL_VOLTAGE / p["soc_time"]
        return m["p_bar"] / p["fc_efficiency"] + k_s * (p["soc_ref"] - m["z"]), mode, jnp.zeros(())
