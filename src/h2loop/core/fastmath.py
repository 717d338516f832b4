"""``log`` and ``cos`` for right-hand sides: the C library for single runs, SIMD-friendly forms for batches.

XLA's CPU backend evaluates float64 ``log`` and ``cos`` by calling the C library once per element (about 4 and
10 ns); over a batch of designs that is most of a right-hand side's cost. Within :func:`vector_math` (the
engine enters it while it traces a batch) these functions use only additions, multiplications, one division,
comparisons and exponent bit manipulation, which XLA compiles to vector code, and agree with the C library to
within 3 units in the last place (tests/test_fastmath.py checks them against numpy over many decades of
arguments). The bicycle's RK4 loop over 1000 designs: 128 → 85 ns per design-step (``python -m
benchmarks.bench_rhs``). Outside it they are ``jnp.log`` and ``jnp.cos``: a single run's kernels are
scalar, and there the C library is faster. No library offers float64 versions that XLA vectorises, hence
these.

- :func:`log`: ``x = 2^e m`` with ``m ∈ (√½, √2]`` (from the bits of ``x``), ``log m = 2 atanh(s)``,
  ``s = (m − 1)/(m + 1)``, by its series to ``s²¹`` (``|s| ≤ 0.172``: truncation below 3e-17 relative),
  ``e ln 2`` in two parts. ``log 0 = −inf``, negative arguments give NaN, ``log inf = inf``; subnormal
  arguments count as 0, as in XLA's own ``log`` on CPU, which flushes them to zero.
- :func:`cos`: ``x = k π/2 + r`` with ``|r| ≤ π/4`` (Cody-Waite reduction with π/2 in three parts, exact for
  ``|x| < 2²³ π/2 ≈ 1.3e7``; beyond, the absolute error grows like ``1e-16 |x|``), then the Taylor series
  of ``sin r`` to ``r¹⁵`` or ``cos r`` to ``r¹⁶`` (truncation below 5e-17) chosen by ``k mod 4``. NaN and
  ±inf give NaN.
"""

from __future__ import annotations

import contextlib
import contextvars
import math

import jax
import jax.numpy as jnp
from jax import lax

__all__ = ["log", "cos", "vector_math"]

_LN2_HI = 0.6931471806019545  # ln 2 rounded to 32 significant bits: e * _LN2_HI is exact
_LN2_LO = -4.2009150726810846e-11
_SQRT2 = math.sqrt(2.0)
_ATANH = tuple(2.0 / (2 * i + 1) for i in range(11))  # 2 atanh(s) = Σ 2 s^(2i+1) / (2i+1)

_PIO2_1 = 1.5707963276654482  # π/2 in three parts of 30, 30 and 53 bits (k * _PIO2_1 exact for |k| < 2^23)
_PIO2_2 = -8.705515692000731e-10
_PIO2_3 = -3.50343439808993e-19
_TWO_OVER_PI = 0.6366197723675814
_SIN = tuple((-1) ** i / math.factorial(2 * i + 1) for i in range(8))  # r, r^3, ..., r^15
_COS = tuple((-1) ** i / math.factorial(2 * i) for i in range(9))  # 1, r^2, ..., r^16


_VECTOR = contextvars.ContextVar("h2loop_vector_math", default=False)


@contextlib.contextmanager
def vector_math(enabled: bool = True):
    """Within this context (while tracing), :func:`log` and :func:`cos` take their vectorisable form.

    Outside it they are ``jnp.log`` and ``jnp.cos``: for a single run, whose kernels are scalar, the C library
    is faster. The engine enters it when it traces a batch of designs (its compiled loops are keyed on the
    plan, which says so). The form is chosen at tracing time: a function compiled with ``jax.jit`` keeps the
    form of its first trace for later calls with the same shapes (both agree to 3 ulp).
    """
    token = _VECTOR.set(bool(enabled))
    try:
        yield
    finally:
        _VECTOR.reset(token)


def _horner(z, coefficients):
    acc = coefficients[-1]
    for c in reversed(coefficients[:-1]):
        acc = acc * z + c
    return acc


def log(x):
    """Natural logarithm (elementwise): ``jnp.log``, or within :func:`vector_math` the form above."""
    if not _VECTOR.get():
        return jnp.log(x)
    return _log(jnp.asarray(x, dtype=jnp.float64))


@jax.custom_jvp
def _log(x):
    bits = lax.bitcast_convert_type(x, jnp.int64)
    e = (bits >> 52) - 1023  # x = 2^e m, m in [1, 2) from the mantissa bits
    m = lax.bitcast_convert_type((bits & 0x000FFFFFFFFFFFFF) | 0x3FF0000000000000, jnp.float64)
    high = m > _SQRT2
    m = jnp.where(high, 0.5 * m, m)  # now m in (√½, √2]
    ef = (e.astype(jnp.int32) + high.astype(jnp.int32)).astype(jnp.float64)
    s = (m - 1.0) / (m + 1.0)
    out = ef * _LN2_HI + (ef * _LN2_LO + s * _horner(s * s, _ATANH))
    out = jnp.where(x == 0.0, -jnp.inf, out)
    out = jnp.where(x == jnp.inf, jnp.inf, out)
    return jnp.where((x < 0.0) | jnp.isnan(x), jnp.nan, out)


@_log.defjvp
def _log_jvp(primals, tangents):  # the bits of x carry no derivative: d log x = dx / x
    (x,), (dx,) = primals, tangents
    return _log(x), dx / x


def cos(x):
    """Cosine (elementwise): ``jnp.cos``, or within :func:`vector_math` the form above."""
    if not _VECTOR.get():
        return jnp.cos(x)
    x = jnp.asarray(x, dtype=jnp.float64)
    k = jnp.round(x * _TWO_OVER_PI)
    r = ((x - k * _PIO2_1) - k * _PIO2_2) - k * _PIO2_3
    z = r * r
    c = _horner(z, _COS)
    s = r * _horner(z, _SIN)
    q = jnp.mod(k, 4.0)  # cos(kπ/2 + r) = cos r, −sin r, −cos r, sin r
    out = jnp.where(q == 0.0, c, jnp.where(q == 1.0, -s, jnp.where(q == 2.0, -c, s)))
    return jnp.where(jnp.isfinite(x), out, jnp.nan)
