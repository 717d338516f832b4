"""Steady state of the reformer by node-by-node marching (spec §10).

With backward differences node k depends only on node k−1, so the steady state ``f(x) = 0`` splits into
3N small problems solved in flow order (the stages form one chain of 3N nodes): for each node, the eight
balances of :mod:`.balances` ``b_F(F_k, T_k; F_{k−1}, T_{k−1}) = 0`` and ``b_T(...) = 0`` are solved for
``(F_k, T_k)`` by Newton's method (exact 8 × 8 Jacobian by ``jax.jacfwd``), starting from the upstream
node. Residuals are scaled (species by Δz / ΣF_feed, energy by Δz A / (ΣF Cp · 1000 K)) and each node is
converged to a scaled residual of 1e-14, so the atom balances close to rounding (spec §13.5). Each node is
a step of one ``lax.scan``; the whole march is jit-compiled (2 ms at N = 15 after compile).
"""

from __future__ import annotations

import functools

import jax
import jax.numpy as jnp
import numpy as np

from . import layout as lay
from .balances import node_balances
from .parameters import nominal_inputs, stage_constants
from .thermo import cp

__all__ = ["steady_state", "march", "NEWTON_MAX_ITER", "NEWTON_TOL"]

NEWTON_MAX_ITER = 40
NEWTON_TOL = 1e-14
T_SCALE = 1000.0  # K: the energy residual is relative to this temperature


def _node_residual(z, up, dz, T_F, k_ref, E, p, fscale):
    F, T = z[:7] * fscale, z[7]
    F_up, T_up = up[:7] * fscale, up[7]
    bF, bT, _, _ = node_balances(F, T, F_up, T_up, dz, T_F, k_ref, E, p)
    A = jnp.pi * p["tube_diameter"] ** 2 / 4.0
    cflux = jnp.sum(jnp.abs(F) * cp(jnp.clip(T, 400.0, 900.0)))
    return jnp.concatenate([bF * dz / fscale, jnp.reshape(bT * dz * A / cflux / T_SCALE, (1,))])


def _solve_node(up, dz, T_F, k_ref, E, p, fscale):
    res = lambda z: _node_residual(z, up, dz, T_F, k_ref, E, p, fscale)  # noqa: E731

    def cond(c):
        _, r, i = c
        return (jnp.max(jnp.abs(r)) > NEWTON_TOL) & (i < NEWTON_MAX_ITER)

    def body(c):
        z, r, i = c
        J = jax.jacfwd(res)(z)
        z = z - jnp.linalg.solve(J, r)
        return z, res(z), i + 1

    z0 = up
    z, r, i = jax.lax.while_loop(cond, body, (z0, res(z0), jnp.asarray(0)))
    return z, jnp.max(jnp.abs(r)), i


@functools.partial(jax.jit, static_argnums=2)
def march(u, p, nodes: int):
    """The steady stage arrays by marching.

    Parameters
    ----------
    u : array (6,)
        Inputs (F_E, F_W, T_in, T_F1, T_F2, T_F3) in SI units.
    p : dict
        Plant parameters (the declared pytree, :data:`~.parameters.PARAMETERS`).
    nodes : int
        Nodes per stage.

    Returns
    -------
    X : array (3, N, 8)
        Flows [mol/s] and temperatures [K] at every node.
    residual : float
        Largest scaled node residual reached (<= 1e-14 when converged).
    iterations : int
        Largest Newton iteration count of any node.
    """
    u = jnp.asarray(u, dtype=float)
    fscale = u[0] + u[1]
    up = jnp.concatenate([jnp.stack([u[0], 0.0, u[1], 0.0, 0.0, 0.0, 0.0]) / fscale, u[2:3]])
    stage = np.repeat(np.arange(3), nodes)  # the 3N nodes form one chain; constants per node
    L, k_ref, E = stage_constants(p)
    xs = ((L / nodes)[stage], u[3:6][stage], k_ref[stage], E[stage])

    def step(z_up, c):
        z, r, i = _solve_node(z_up, *c, p, fscale)
        return z, (z, r, i)

    _, (Z, r, i) = jax.lax.scan(step, up, xs)
    Z = Z.reshape(3, nodes, 8)
    X = jnp.concatenate([Z[..., :7] * fscale, Z[..., 7:]], axis=-1)
    worst, iters = jnp.max(r), jnp.max(i)
    return X, worst, iters


def steady_state(plant, u, p=None):
    """The steady state vector of ``plant`` (a :class:`~.reactor.ReformerPlant`) at inputs ``u`` (None: the
    nominal inputs of ``p``).

    ``plant.f(0, x, u, p)`` vanishes at the result to rounding (max |f| ~ 1e-15 in SI units at the
    ``garcia2012`` nominal point). One compiled program (the march and the packing into the state layout): a
    call outside a trace costs one dispatch (a single run evaluates it before its loop, :mod:`h2loop.sim`).
    """
    p = plant.params if p is None else p
    p = jax.tree_util.tree_map(_f64, p)
    return _packed(None if u is None else _f64(u), p, plant.nodes, plant.layout)


@functools.partial(jax.jit, static_argnums=(2, 3))
def _packed(u, p, nodes: int, layout: str):
    X, _, _ = march(nominal_inputs(p) if u is None else u, p, nodes)
    return lay.pack(X, layout)


def _f64(v):
    """``v`` as float64: numpy for concrete numbers (no dispatch; the same cache key as a JAX array), JAX for
    tracers."""
    return jnp.asarray(v, dtype=float) if isinstance(v, jax.core.Tracer) else np.asarray(v, dtype=float)
