"""One controller for all five pairings of the garcia2012 study: the pairing is data, not structure.

:class:`~h2loop.controllers.DecentralizedPI` names the inputs its loops write, so each of Table 1's five
structures is a different program: the study compiled its closed loop once per structure and scenario
length (about 5 s each on this model, eleven times). :class:`PairingPI` writes all six reformer inputs: loop
``l`` (``l = 1`` → F_H2, ``l = 2`` → F_CO) drives input ``which[l]`` by the same PI law (spec §15, the shared
:func:`~h2loop.controllers.pid.pid_law`), every other input passes its scenario signal through, exactly as
the engine would route a signal to an input no controller writes. Runs of any structure (and open-loop
steps, ``which = (-1, -1)``) of the same length then share one compiled loop.
"""

from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from ...controllers.decentralized import DecentralizedPI
from ...controllers.pid import pid_law
from ...core.controller import AbstractController
from ...models.reformer.reactor import INPUTS

__all__ = ["PairingPI", "pairing_params", "open_loop_params", "MEASUREMENTS"]

MEASUREMENTS = ("F_H2", "F_CO")


class PairingPI(AbstractController):
    """Two sampled PI loops (F_H2, F_CO) writing the inputs ``p["which"]``; other inputs follow their signals.

    ``params``: the loop arrays of :class:`DecentralizedPI` (``kp, ki, u0, u_min, u_max, kd, tf, tt``, one
    entry per loop), ``which`` (index of each loop's input in the plant's inputs, −1 for none) and ``u_held``
    (the six inputs before the first tick, signals at t = 0 for the inputs no loop writes).
    """

    params: dict
    references: tuple = eqx.field(static=True)
    sample_time: float = eqx.field(static=True)
    outputs: tuple = eqx.field(static=True)

    def __init__(self, params, references, sample_time):
        self.params = params
        self.references = tuple(references)
        self.sample_time = float(sample_time)
        self.outputs = tuple(INPUTS)

    def tracks(self) -> dict:
        return dict(zip(self.references, MEASUREMENTS, strict=True))

    def init(self, p):
        z = jnp.zeros(2)
        return (z, z, z, jnp.zeros(2, dtype=bool))

    def _route(self, p, loops, passthrough):
        out = {}
        for i, v in enumerate(self.outputs):
            u = passthrough[i]
            for lp in (1, 0):  # loop 1 first, so loop 0 wins a (never used) shared input
                u = jnp.where(p["which"][lp] == i, loops[lp], u)
            out[v.name] = u
        return out

    def initial_output(self, p):
        return self._route(p, jnp.clip(p["u0"], p["u_min"], p["u_max"]), p["u_held"])

    def step(self, t, y, r, state, p):
        e = jnp.stack([r[ref] - y[m] for ref, m in zip(self.references, MEASUREMENTS, strict=True)])
        law = lambda e_, s_, p_: pid_law(e_, s_, p_, self.sample_time, "parallel", "clamping")  # noqa: E731
        loop_p = {k: p[k] for k in ("kp", "ki", "kd", "tf", "u0", "u_min", "u_max", "tt")}
        u, _, state = jax.vmap(law)(e, state, loop_p)
        return self._route(p, u, [r[v.name] for v in self.outputs]), state


def pairing_params(ctrl: DecentralizedPI, held: np.ndarray) -> dict:
    """:class:`PairingPI` parameters equal to the decentralised controller ``ctrl`` (inputs held ``held``)."""
    names = [v.name for v in INPUTS]
    which = np.array([names.index(v.name) for v in ctrl.outputs], dtype=float)
    return ctrl.loop_arrays(ctrl.params) | {"which": jnp.asarray(which), "u_held": jnp.asarray(np.asarray(held, float))}


def open_loop_params(held: np.ndarray) -> dict:
    """Parameters of no loop at all (``which = −1``): every input follows its signal."""
    one = jnp.ones(2)
    z = jnp.zeros(2)
    return {"kp": z, "ki": z, "kd": z, "tf": z, "u0": z, "u_min": -one, "u_max": one, "tt": one,
            "which": -one, "u_held": jnp.asarray(np.asarray(held, float))}
