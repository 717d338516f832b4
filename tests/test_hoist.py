"""Loop-invariant packing (h2loop.sim.hoist.split).

Oracle: the unsplit function. ``post(pre(inv), var)`` performs the same operations on the same numbers, so
values agree bitwise, under jit, vmap and grad alike.
"""

import jax
import jax.numpy as jnp
import numpy as np

from h2loop.sim.hoist import split

TABLE = jnp.linspace(0.0, 1.0, 7)  # a closed-over constant array


def fun(inv, var):
    p, u = inv
    t, x = var
    gain = jnp.log(p["k"]) / p["m"]  # invariant, expensive
    flag = p["k"] > 1.5  # invariant bool
    n = jnp.int32(3) * p["n"]  # invariant integer
    y = gain * x + u[0] * jnp.cos(t) + TABLE[n] * jnp.sum(x)
    return {"y": jnp.where(flag, y, -y), "gain": gain, "n": n, "literal": 2.0, "x": x}


INV = ({"k": jnp.asarray(2.0), "m": jnp.asarray(3.0), "n": jnp.asarray(2, jnp.int32)}, jnp.array([0.5, -1.0]))
VAR = (jnp.asarray(0.25), jnp.array([1.0, 2.0, 3.0]))


def _same(a, b):
    for la, lb in zip(jax.tree_util.tree_leaves(a), jax.tree_util.tree_leaves(b), strict=True):
        np.testing.assert_array_equal(np.asarray(la), np.asarray(lb))
        assert np.asarray(la).dtype == np.asarray(lb).dtype


def test_post_of_pre_equals_the_function_bitwise():
    pre, post = split(fun, INV, VAR)
    c = pre(INV)
    assert c.ndim == 1  # everything the varying part reads, in one vector
    _same(post(c, VAR), fun(INV, VAR))
    _same(jax.jit(lambda i, v: post(pre(i), v))(INV, VAR), jax.jit(fun)(INV, VAR))


def test_split_inside_jit_and_vmap_over_both_parts():
    def split_run(inv, var):
        pre, post = split(fun, inv, var)
        return post(pre(inv), var)

    invs = jax.tree_util.tree_map(lambda a: jnp.stack([a, a * 1.5 if a.dtype != jnp.int32 else a]), INV)
    vars_ = jax.tree_util.tree_map(lambda a: jnp.stack([a, a + 1.0]), VAR)
    _same(jax.jit(jax.vmap(split_run))(invs, vars_), jax.jit(jax.vmap(fun))(invs, vars_))


def test_gradients_through_the_split_equal_those_of_the_function():
    def loss(f):
        def run(k, x):
            inv = ({**INV[0], "k": k}, INV[1])
            var = (VAR[0], x)
            if f is split:
                pre, post = split(fun, inv, var)
                out = post(pre(inv), var)
            else:
                out = fun(inv, var)
            return jnp.sum(out["y"] ** 2) + out["gain"]
        return run

    g_split = jax.grad(loss(split), argnums=(0, 1))(jnp.asarray(2.0), VAR[1])
    g_ref = jax.grad(loss(None), argnums=(0, 1))(jnp.asarray(2.0), VAR[1])
    _same(g_split, g_ref)


def test_a_function_without_invariant_work_packs_nothing():
    pre, post = split(lambda inv, var: var * 2.0, jnp.zeros(()), jnp.ones(3))
    assert pre(jnp.zeros(())).shape == (0,)
    np.testing.assert_array_equal(post(pre(jnp.zeros(())), jnp.ones(3)), 2.0 * jnp.ones(3))


def test_repeated_invariant_expressions_are_packed_once():
    """Oracle: a function evaluating the same parameter-only expression twice (as a composite plant does, once
    per pattern of ready inputs) packs it once, and the result is bitwise that of the function."""
    def twice(inv, var):
        a = jnp.log(inv) * var
        b = jnp.log(inv) * 2.0 + var
        return a + b

    inv, var = jnp.asarray(3.0), jnp.asarray(1.5)
    pre, post = split(twice, inv, var)
    assert pre(inv).shape == (2,)  # log(inv) once (not twice) and log(inv) * 2
    _same(post(pre(inv), var), twice(inv, var))
