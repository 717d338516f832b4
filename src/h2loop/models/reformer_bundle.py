"""σ identical reformer tubes in parallel, as one flow source of the chain (chain spec §3.1).

Each tube is the :class:`~h2loop.models.reformer.ReformerPlant` of García et al. (2012), unchanged; the bundle
splits the total feeds equally and multiplies the outlet::

    u_tube = (F_E / σ, F_W / σ, T_in, T_F1, T_F2, T_F3),    F_out = σ · (H2, CO, CO2, CH4, 0, H2O, EtOH, AcH)_outlet

(equivalently, the cross-section is scaled at constant a_w = 4/D). The reformer stays at its own pressure and
downstream pressure does not act back on it. The outlet flows read the state only (no direct feedthrough), and
the bundle keeps the tube's node-block structure for the ``"rosenbrock"`` solver.
"""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp
import numpy as np

from ..core.declare import Param
from ..core.errors import ParameterError
from ..core.plant import AbstractPlant
from ..core.variable import variables
from .reformer import ReformerPlant
from .streams import stream_variables

__all__ = ["ReformerBundle", "OUTLET_ORDER"]

OUTLET_ORDER = (3, 4, 5, 6, None, 2, 0, 1)
"""Index of each chain species in the tube's node vector (EtOH, AcH, H2O, H2, CO, CO2, CH4, T); N2 is absent."""


class ReformerBundle(AbstractPlant):
    """``scale`` σ tubes (module docstring).

    Parameters
    ----------
    tube : ReformerPlant
        One tube, with its own parameters.
    scale : float
        σ [-] in [1, 10] (``plant.reformer.scale``).
    initial_state : array, optional
        The tube state the bundle starts from (:meth:`initial_state`); default the tube's nominal steady state.
    """

    parameters = (Param("scale", "-"),)
    params: dict
    tube: ReformerPlant
    states: tuple = eqx.field(static=True)
    inputs: tuple = eqx.field(static=True, default=variables(
        ("F_E", "mol/s", "ethanol feed (all tubes)"), ("F_W", "mol/s", "water feed (all tubes)"),
        ("T_in", "K", "feed gas temperature"), ("T_F1", "K"), ("T_F2", "K"), ("T_F3", "K")))
    outputs: tuple = eqx.field(static=True, default=stream_variables() + variables(("T_out", "K")))

    def __init__(self, tube: ReformerPlant, scale: float, initial_state=None):
        s = float(scale)
        if not 1.0 <= s <= 10.0:
            raise ParameterError("plant.reformer.scale", s, "[1, 10]")
        x0 = np.asarray(tube.initial_state(tube.params) if initial_state is None else initial_state, dtype=float)
        if x0.shape != (len(tube.states),) or not np.all(np.isfinite(x0)):
            raise ParameterError("initial_state", initial_state, f"{len(tube.states)} finite tube states")
        self.tube = tube
        self.params = {"scale": s, "tube": tube.params, "x0": jnp.asarray(x0)}
        self.states = tube.states

    def feedthrough(self):
        return {}

    def tube_inputs(self, u, p):
        """Per-tube inputs of the bundle's inputs ``u``."""
        return jnp.concatenate([u[:2] / p["scale"], u[2:]])

    def f(self, t, x, u, p):
        return self.tube.f(t, x, self.tube_inputs(u, p), p["tube"])

    def outlet(self, x, p, xp=jnp):
        """σ × the tube outlet node, as the chain's 8 species and T_out."""
        X = self.tube.stage_arrays(x)
        o = X[2, -1]
        rows = [p["scale"] * o[i] if i is not None else 0.0 * o[7] for i in OUTLET_ORDER]
        return xp.stack(rows + [o[7]])

    def g(self, t, x, u, p):
        return self.outlet(x, p)

    def initial_state(self, p):
        """The tube state given at construction (a steady state)."""
        return p["x0"]

    def evaluate_outputs(self, t, x, u, p, xp=jnp):
        if xp is jnp:
            return self.g(t, x, u, p)
        import jax

        return np.asarray(jax.vmap(lambda xi: self.outlet(xi, p))(jnp.asarray(np.reshape(x, (x.shape[0], -1)).T))).T

    def block_structure(self):
        return self.tube.block_structure()
