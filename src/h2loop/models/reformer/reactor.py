"""The three-stage low-temperature ethanol steam reformer as a method-of-lines plant (spec §2-§8).

Feed → S1 (SnO2, furnace T_F1) → S2 (Co(Fe)/ZnO, T_F2) → S3 (shift, T_F3) → outlet. 1-D plug flow,
pseudo-homogeneous, isobaric, ideal gas; each stage exchanges heat with its own furnace through the wall.
``N`` nodes per stage with first-order backward differences (spec §7; the seed's 15 nodes per stage give 285
states in layout ``"285"``, 360 in ``"360"``); the node balances are in :mod:`.balances`, the state layouts
in :mod:`.layout`.

Inputs (Table 2 of García et al. 2012 nominal in brackets): ``F_E`` ethanol feed [1.34e-3 mol/s], ``F_W``
water feed [8.21e-3 mol/s], ``T_in`` feed gas temperature T_gas,e [648 K], ``T_F1``, ``T_F2``, ``T_F3``
furnace temperatures [648, 678, 613 K]. Boundary: stage-1 inlet ``F = (F_E, 0, F_W, 0, 0, 0, 0)``,
``T = T_in``; later stages start from the previous stage's last node.

Outputs: the outlet flows ``F_H2``, ``F_CO`` (the controlled variables), ``F_CO2``, ``F_CH4``, ``F_H2O``,
``F_EtOH``, ``F_AcH`` [mol/s], the outlet temperature ``T_out`` [K] and the H2 yield [mol H2 / mol EtOH].

The plant exposes :meth:`ReformerPlant.block_structure` (node blocks of its nearly block lower-bidiagonal
Jacobian) for the structure-exploiting stiff solver ``"rosenbrock"`` of :mod:`h2loop.sim`.
"""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp
import numpy as np

from ...core.errors import ParameterError
from ...core.plant import AbstractPlant
from ...core.variable import variables
from . import layout as lay
from .balances import node_balances
from .parameters import PARAMETERS, SHAPES, nominal_inputs, stage_constants

__all__ = ["ReformerPlant", "INPUTS", "OUTPUTS", "PARAM_KEYS"]

INPUTS = variables(
    ("F_E", "mol/s", "ethanol feed"),
    ("F_W", "mol/s", "water feed"),
    ("T_in", "K", "feed gas temperature T_gas,e"),
    ("T_F1", "K", "furnace temperature of S1"),
    ("T_F2", "K", "furnace temperature of S2"),
    ("T_F3", "K", "furnace temperature of S3"),
)
OUTPUTS = variables(
    ("F_H2", "mol/s", "outlet H2 flow"),
    ("F_CO", "mol/s", "outlet CO flow"),
    ("F_CO2", "mol/s"),
    ("F_CH4", "mol/s"),
    ("F_H2O", "mol/s"),
    ("F_EtOH", "mol/s"),
    ("F_AcH", "mol/s"),
    ("T_out", "K", "outlet temperature"),
    ("H2 yield", "-", "mol H2 per mol ethanol fed"),
)

PARAM_KEYS = tuple(q.name for q in PARAMETERS)
"""The declared keys (relative to ``plant.``) of the parameter pytree (:mod:`.parameters`)."""


def _leaf(params, q):
    node = params
    for part in q.where:
        if not isinstance(node, dict) or part not in node:
            raise ParameterError(f"params[{q.name!r}]", None, "the declared parameters " + ", ".join(PARAM_KEYS))
        node = node[part]
    return node


class ReformerPlant(AbstractPlant):
    """Three-stage ethanol steam reformer, ``N`` nodes per stage, states node-major (spec §7).

    Parameters
    ----------
    params : dict
        The declared parameters (:data:`~.parameters.PARAMETERS`) as a nested pytree, e.g.
        ``h2loop.core.declare.bind(ReformerPlant.parameters, params.load("garcia2012"), "plant")``.
    nodes : int
        Nodes per stage N (>= 2; 15 in the seed).
    layout : {"285", "360"}
        State layout (spec §7); both give identical steady states.
    """

    params: dict
    nodes: int = eqx.field(static=True)
    layout: str = eqx.field(static=True)
    states: tuple = eqx.field(static=True)
    inputs: tuple = eqx.field(static=True, default=INPUTS)
    outputs: tuple = eqx.field(static=True, default=OUTPUTS)

    parameters = PARAMETERS

    def __init__(self, params, nodes=15, layout="285"):
        if layout not in lay.LAYOUTS:
            raise ParameterError("plant.layout", layout, "one of " + ", ".join(repr(x) for x in lay.LAYOUTS))
        if isinstance(nodes, bool) or not isinstance(nodes, int) or not 2 <= nodes <= 1000:
            raise ParameterError("plant.nodes", nodes, "an integer in [2, 1000]")
        p: dict = {}
        for q in PARAMETERS:
            value = jnp.asarray(_leaf(params, q), dtype=float)
            if value.shape != SHAPES.get(q.name, ()):
                raise ParameterError(f"params[{q.name!r}]", np.asarray(value).tolist(),
                                     f"an array of shape {SHAPES.get(q.name, ())}")
            node = p
            for part in q.where[:-1]:
                node = node.setdefault(part, {})
            node[q.where[-1]] = value
        self.params = p
        self.nodes, self.layout = nodes, layout
        self.states = variables(*lay.state_names(layout, nodes))

    # -- dynamics -----------------------------------------------------------------------------------------
    def stage_derivatives(self, X, u, p):
        """Time derivatives of the full stage arrays ``X`` (3, N, 8) under inputs ``u`` (6,).

        The 3N nodes form one chain (a stage's first node sees the previous stage's last node), so the
        balances are evaluated for all nodes at once with per-node stage constants.
        """
        N = self.nodes
        stage = np.repeat(np.arange(3), N)
        Z = X.reshape(3 * N, 8)
        F, T = Z[:, :7], Z[:, 7]
        zero = 0.0 * u[0]
        feed = jnp.stack([u[0], zero, u[1], zero, zero, zero, zero])
        F_up = jnp.concatenate([feed[None, :], F[:-1]], axis=0)
        T_up = jnp.concatenate([jnp.reshape(u[2], (1,)), T[:-1]])
        L, k_ref, E = stage_constants(p)
        dz = (L / N)[stage]
        T_F = u[3:6][stage]
        bF, bT, v, C = node_balances(F, T, F_up, T_up, dz, T_F, k_ref[stage], E[stage], p)
        dZ = jnp.concatenate([v[:, None] * bF, (bT / C)[:, None]], axis=1)
        return dZ.reshape(3, N, 8)

    def f(self, t, x, u, p):
        X = lay.unpack(x, self.layout, self.nodes)
        return lay.pack(self.stage_derivatives(X, u, p), self.layout)

    def g(self, t, x, u, p):
        o = lay.outlet(x, self.layout, self.nodes)
        return jnp.stack([o[3], o[4], o[5], o[6], o[2], o[0], o[1], o[7], o[3] / u[0]])

    costly_initial_state = True  # node marching: evaluated once before a single run's loop

    def initial_state(self, p):
        """The steady state at the nominal inputs (node marching, :mod:`.steady_state`)."""
        from .steady_state import steady_state

        return steady_state(self, None, p)

    def nominal_inputs(self, p=None):
        """The nominal inputs (6,) of ``p`` (default ``self.params``), in the order of :data:`INPUTS`."""
        return nominal_inputs(self.params if p is None else p)

    # -- structure ----------------------------------------------------------------------------------------
    def block_structure(self):
        """``(sizes, far)``: node blocks of the Jacobian (see :func:`.layout.block_structure`).

        The generic contract read by :mod:`h2loop.sim.block_rosenbrock`: the state splits into consecutive
        blocks of the given sizes; block b depends only on itself, on block b − 1 and on block ``far[b]``
        (an earlier block, or −1 for none).
        """
        return lay.block_structure(self.layout, self.nodes)

    def stage_arrays(self, x):
        """The full (3, N, 8) stage arrays of a state vector (passthrough filled in)."""
        return lay.unpack(x, self.layout, self.nodes)

    def atoms(self, F):
        """C, H, O atom flows [mol/s] of molar flows ``F`` (..., 7)."""
        from .thermo import ATOMS

        return F @ jnp.asarray(ATOMS).T

    def __repr__(self):
        return f"ReformerPlant(nodes={self.nodes}, layout={self.layout!r}, states={len(self.states)})"
