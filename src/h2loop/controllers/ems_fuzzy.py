"""Fuzzy energy management (hybrid.md §5 c): a Mamdani system of power demand × SOC → stack power.

Inputs ``D = P̄_m/(η_fc P_max)`` and ``S = z``; output ``F = P_raw/P_max`` of a
:class:`~h2loop.controllers.fuzzy.MamdaniFIS` (shipped as ``params/hybrid_ems.fis``: five trapezoids on D and
F, three on S, 15 rules, min/min/max, centroid on 1001 samples with plain sums).
"""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp

from .fuzzy import MamdaniFIS

__all__ = ["FuzzyEms"]


class FuzzyEms(eqx.Module):
    """The fuzzy strategy (module docstring); ``fis`` has inputs (D, S) and output F, all on [0, 1]."""

    fis: MamdaniFIS
    floor: bool = eqx.field(static=True, default=True)

    def raw(self, m, p, mode):
        """``(P_raw, mode, 0)``."""
        d = m["p_bar"] / (p["fc_efficiency"] * m["p_max"])
        return self.fis(d, m["z"]) * m["p_max"], mode, jnp.zeros(())
