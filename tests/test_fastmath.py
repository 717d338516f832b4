"""The vectorisable log and cos of h2loop.core.fastmath.

Oracle: the C library through numpy (correctly rounded to within 1 ulp), on arguments spread over every decade
of the float64 range; the special values of IEEE 754 (log 0 = -inf, log of a negative number = NaN, ...).
"""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from h2loop.core import fastmath


def _vector(fn):
    def run(x):
        with fastmath.vector_math():
            return fn(x)

    return jax.jit(run)


@pytest.fixture(scope="module")
def rng():
    return np.random.default_rng(20261213)


def test_log_within_three_ulp_over_the_float64_range(rng):
    x = np.concatenate([10.0 ** rng.uniform(-307, 308, 200_000), rng.uniform(0.0, 3.0, 100_000),
                        1.0 + rng.uniform(-1e-6, 1e-6, 10_000), [1.0, 2.0, 0.5, np.sqrt(2.0), np.sqrt(0.5)]])
    got = np.asarray(_vector(fastmath.log)(x))
    ref = np.log(x)
    ulp = np.abs(got - ref) / np.spacing(np.maximum(np.abs(ref), np.finfo(float).tiny))
    assert ulp.max() <= 3.0
    assert got[-5] == 0.0  # log 1 exactly


def test_log_special_values():
    x = np.array([0.0, -0.0, -1.0, np.inf, -np.inf, np.nan])
    got = np.asarray(_vector(fastmath.log)(x))
    np.testing.assert_array_equal(got[:2], [-np.inf, -np.inf])
    assert np.isnan(got[2]) and got[3] == np.inf and np.isnan(got[4]) and np.isnan(got[5])


def test_cos_within_two_ulp_where_reduction_is_exact(rng):
    x = np.concatenate([rng.uniform(-10.0, 10.0, 100_000), rng.uniform(-1e4, 1e4, 100_000),
                        rng.uniform(-1.3e7, 1.3e7, 100_000), np.arange(-8, 9) * (np.pi / 4)])
    got = np.asarray(_vector(fastmath.cos)(x))
    ref = np.cos(x)
    assert np.max(np.abs(got - ref)) <= 2.3e-16
    big = np.abs(ref) > 0.1
    assert np.max(np.abs(got - ref)[big] / np.spacing(np.abs(ref[big]))) <= 2.0


def test_cos_of_non_finite_is_nan():
    got = np.asarray(_vector(fastmath.cos)(np.array([np.inf, -np.inf, np.nan])))
    assert np.all(np.isnan(got))


def _primitives(fn, x):
    # a fresh function each time: JAX caches traces by function and shapes, not by the vector_math context
    return {e.primitive.name for e in jax.make_jaxpr(lambda y: fn(y))(x).jaxpr.eqns}


def test_outside_vector_math_they_are_jax_own():
    x = jnp.linspace(0.1, 30.0, 101)
    np.testing.assert_array_equal(fastmath.log(x), jnp.log(x))
    np.testing.assert_array_equal(fastmath.cos(x), jnp.cos(x))
    assert "cos" in _primitives(fastmath.cos, x) and "log" in _primitives(fastmath.log, x)
    with fastmath.vector_math():
        assert "cos" not in _primitives(fastmath.cos, x)  # the vector form: arithmetic only
        with fastmath.vector_math(False):  # nested contexts restore the outer setting
            assert "log" in _primitives(fastmath.log, x)
        assert "cos" not in _primitives(fastmath.cos, x)
    assert "cos" in _primitives(fastmath.cos, x)


def test_gradients_match_the_derivatives():
    """Oracle: d log x / dx = 1/x and d cos x / dx = -sin x (autodiff through the vector forms)."""
    x = jnp.array([0.3, 1.7, 42.0])
    with fastmath.vector_math():
        g_log = jax.vmap(jax.grad(fastmath.log))(x)
        g_cos = jax.vmap(jax.grad(fastmath.cos))(x)
    np.testing.assert_allclose(g_log, 1.0 / x, rtol=1e-14)
    np.testing.assert_allclose(g_cos, -np.sin(np.asarray(x)), rtol=1e-13, atol=1e-15)
