"""Loop-invariant hoisting into one packed vector: ``fun(inv, var)`` split into ``pre(inv)`` and ``post(c, var)``.

Inside a loop a right-hand side is evaluated many times with the same parameters (and, within a tick, the same
held inputs). :func:`split` traces ``fun`` once, evaluates every operation that depends only on ``inv`` in
``pre`` and packs the values the rest needs into a single float vector ``c`` (or a tuple of a few, see
``chunk``); ``post(c, var)`` does the rest, reading its inputs from ``c`` by static slices.
``post(pre(inv), var) == fun(inv, var)`` exactly (the same operations on the same numbers, only in another
place).

Performance note (XLA on CPU): XLA hoists loop invariants by itself, but leaves each hoisted value in its own
buffer, and a loop-body kernel reading thirty such scalars costs the thunk executor several times more per
call than one reading a single vector (the bicycle's 120 s RK4 loop: 58 → 36 ms, ``python -m
benchmarks.bench_rhs``). Traced in several lanes (a ``vmap`` outside the loop: a fit's tangent directions), a
vector of more than 512 bytes over all lanes sends the loop body's kernels to the thread pool (see
``h2loop.sim.engine._ticks_per_block``): ``chunk`` splits the pack into vectors under that size.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np
from jax.extend import core as jcore

__all__ = ["split"]


def _is_var(v) -> bool:
    return not isinstance(v, jcore.Literal)


def _eval(eqns, env: dict, outvars) -> list:
    """Evaluate ``eqns`` with the inputs in ``env``; return the values of ``outvars``."""
    ins = list(env)
    info = jcore.DebugInfo("h2loop.sim.hoist", "split", tuple(f"in{i}" for i in range(len(ins))),
                           tuple(f"out{i}" for i in range(len(outvars))))
    jaxpr = jcore.Jaxpr([], ins, list(outvars), list(eqns), debug_info=info)
    return jax.core.eval_jaxpr(jaxpr, [], *[env[v] for v in ins])


def _cse(jaxpr):
    """``(eqns, outvars)`` of ``jaxpr`` with repeated equations merged (same primitive, parameters and inputs).

    A composite plant evaluates a component's equations once per pattern of ready inputs
    (:mod:`h2loop.core.composite`), so the same parameter-only expressions appear several times. XLA would merge
    them, but only before they are packed: two packed copies of one invariant read different slots, and the
    varying computations built on them are then computed twice. Equations with effects or sub-jaxprs are kept
    as they are.
    """
    subst: dict = {}
    seen: dict = {}
    eqns = []

    def sub(v):
        return subst.get(v, v) if _is_var(v) else v

    for eqn in jaxpr.eqns:
        invars = [sub(v) for v in eqn.invars]
        key = None
        if not eqn.effects:
            try:
                ins = tuple(id(v) if _is_var(v) else ("literal", repr(v.val), str(v.aval)) for v in invars)
                key = (eqn.primitive, ins, tuple(sorted(eqn.params.items())))
                hash(key)
            except TypeError:
                key = None
        if key is not None and key in seen:
            for a, b in zip(eqn.outvars, seen[key], strict=True):
                subst[a] = b
            continue
        new = eqn.replace(invars=invars) if invars != list(eqn.invars) else eqn
        if key is not None:
            seen[key] = new.outvars
        eqns.append(new)
    return eqns, [sub(v) for v in jaxpr.outvars]


def split(fun, inv, var, chunk=None):
    """Split ``fun(inv, var)`` into ``(pre, post)`` with ``post(pre(inv), var) == fun(inv, var)``.

    Parameters
    ----------
    fun : callable
        ``fun(inv, var) -> pytree``, traceable by JAX.
    inv, var : pytree
        Example arguments (values or tracers: only shapes and dtypes are used). ``inv`` holds what stays the
        same across the loop, ``var`` what changes.
    chunk : int, optional
        Most numbers per packed vector (a value larger than that gets a vector of its own); None: one vector.

    Returns
    -------
    pre : callable
        ``pre(inv) -> c``, a 1-d float vector of every invariant value that the varying part reads (with
        ``chunk``, a tuple of such vectors where one would hold more).
    post : callable
        ``post(c, var)``, the varying part.
    """
    closed = jax.make_jaxpr(fun)(inv, var)
    eqns, outvars = _cse(closed.jaxpr)
    jaxpr = closed.jaxpr.replace(eqns=eqns, outvars=outvars)
    out_tree = jax.tree_util.tree_structure(jax.eval_shape(fun, inv, var))
    n_inv = len(jax.tree_util.tree_leaves(inv))
    consts = dict(zip(jaxpr.constvars, closed.consts, strict=True))
    inv_eqns, var_eqns, varying = _partition(jaxpr, n_inv)
    dtype = jnp.result_type(float)
    packed, direct = _read_by_varying(jaxpr, var_eqns, varying, consts, dtype)
    layout, groups = _layout(packed, chunk)
    direct_consts = [v for v in direct if v in consts]
    direct_other = [v for v in direct if v not in consts]

    def pre(inv_):
        env = dict(consts)
        env.update(zip(jaxpr.invars[:n_inv], jax.tree_util.tree_leaves(inv_), strict=True))
        values = _eval(inv_eqns, env, packed + direct_other) if inv_eqns else \
            [env[v] for v in packed + direct_other]
        flat = [jnp.ravel(jnp.asarray(a).astype(dtype)) for a in values[:len(packed)]]
        vecs = tuple(jnp.concatenate([flat[i] for i in group]) if group else jnp.zeros((0,), dtype)
                     for group in groups)
        c = vecs[0] if len(vecs) == 1 else vecs
        return (c, *values[len(packed):]) if direct_other else c

    def post(c, var_):
        if direct_other:
            c, *others = c
        else:
            others = []
        vecs = c if isinstance(c, tuple) else (c,)
        env = {v: consts[v] for v in direct_consts}
        env.update(zip(direct_other, others, strict=True))
        for v, k, o, s in layout:
            env[v] = jnp.reshape(vecs[k][o:o + s], v.aval.shape).astype(v.aval.dtype)
        env.update(zip(jaxpr.invars[n_inv:], jax.tree_util.tree_leaves(var_), strict=True))
        wanted = [v for v in jaxpr.outvars if _is_var(v)]
        values = dict(zip(wanted, _eval(var_eqns, env, wanted), strict=True))
        outs = [values[v] if _is_var(v) else jnp.asarray(v.val, v.aval.dtype) for v in jaxpr.outvars]
        return jax.tree_util.tree_unflatten(out_tree, outs)

    return pre, post


def _partition(jaxpr, n_inv):
    """``(inv_eqns, var_eqns, varying)``: the equations that depend on a varying input (or have effects), the
    others, and the set of varying variables."""
    varying = set(jaxpr.invars[n_inv:])
    inv_eqns, var_eqns = [], []
    for eqn in jaxpr.eqns:
        if eqn.effects or any(_is_var(v) and v in varying for v in eqn.invars):
            var_eqns.append(eqn)
            varying.update(eqn.outvars)
        else:
            inv_eqns.append(eqn)
    return inv_eqns, var_eqns, varying


def _read_by_varying(jaxpr, var_eqns, varying, consts, dtype):
    """The invariant values the varying part reads: ``(packed, direct)``, those packed into the float vector
    (floats no wider than ``dtype``, booleans, integers of 32 bits at most) and those passed as they are."""
    packed, direct, seen = [], [], set()
    for v in [w for e in var_eqns for w in e.invars] + list(jaxpr.outvars):
        if not _is_var(v) or v in varying or v in seen:
            continue
        seen.add(v)
        packable = v not in consts and (jnp.issubdtype(v.aval.dtype, jnp.floating) and
                                     jnp.finfo(v.aval.dtype).bits <= jnp.finfo(dtype).bits
                                     or jnp.issubdtype(v.aval.dtype, jnp.bool_)
                                     or jnp.issubdtype(v.aval.dtype, jnp.integer)
                                     and jnp.iinfo(v.aval.dtype).bits <= 32)
        (packed if packable else direct).append(v)
    return packed, direct


def _layout(packed, chunk=None):
    """``(variable, vector, offset, size)`` of each packed value and the values of each vector: consecutive
    values share a vector up to ``chunk`` numbers (None: one vector)."""
    layout, groups, offset = [], [[]], 0
    for i, v in enumerate(packed):
        size = int(np.prod(v.aval.shape, dtype=int))
        if chunk is not None and offset and offset + size > chunk:
            groups.append([])
            offset = 0
        layout.append((v, len(groups) - 1, offset, size))
        groups[-1].append(i)
        offset += size
    return layout, groups
