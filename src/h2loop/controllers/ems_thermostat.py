"""SOC thermostat with hysteresis (hybrid.md §5 a): the stack on at a fixed power below ``z_on``, off above
``z_off``.

``q_m = 1`` if ``z ≤ z_on``, ``0`` if ``z ≥ z_off``, else ``q_{m−1}`` (``q_{−1} = 0``);
``P_raw = q_m f_on P_max``. The pipeline's floor is 0 (the stack may switch off) and the ramp memory starts
at 0 (:mod:`h2loop.controllers.ems`).
"""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp

__all__ = ["Thermostat"]


class Thermostat(eqx.Module):
    """The thermostat strategy (module docstring)."""

    floor: bool = eqx.field(static=True, default=False)

    def raw(self, m, p, mode):
        """``(P_raw, q_m, 0)``."""
        z = m["z"]
        q = jnp.where(z <= p["soc_on"], 1.0, jnp.where(z >= p["soc_off"], 0.0, mode))
        return q * p["on_fraction"] * m["p_max"], q, jnp.zeros(())
