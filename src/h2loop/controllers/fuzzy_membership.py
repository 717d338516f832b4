"""Membership functions of fuzzy sets, as pure ``jax.numpy`` functions (MATLAB Fuzzy Logic Toolbox names).

Piecewise-linear shapes are written as ``mu = min(up(x), down(x))`` (``docs/controllers.md``)::

    up(x)   = 1 if x >= b, 0 if x <= a, else (x - a) / (b - a)      (a = -inf: always 1)
    down(x) = 1 if x <= c, 0 if x >= d, else (d - x) / (d - c)      (d = +inf: always 1)

so no 0/0 occurs where a = b or c = d, and the values are bit-identical to the usual piecewise definitions
(those of scikit-fuzzy and MATLAB).

=========  ===============  ==============================================
kind       parameters       shape
=========  ===============  ==============================================
trimf      a, b, c          triangle, peak 1 at b
trapmf     a, b, c, d       trapezoid, 1 on [b, c]
gaussmf    sigma, c         ``exp(-(x - c)² / (2 sigma²))``
linzmf     a, b             open left shoulder: 1 below a, 0 from b on
linsmf     a, b             open right shoulder: 0 below a, 1 from b on
=========  ===============  ==============================================
"""

from __future__ import annotations

import math

import jax.numpy as jnp

from ..core.errors import ParameterError

__all__ = ["MF_KINDS", "check_mf", "membership", "trapezoid"]

MF_KINDS = {"trimf": 3, "trapmf": 4, "gaussmf": 2, "linzmf": 2, "linsmf": 2}


def check_mf(kind: str, params, where: str = "membership function") -> tuple[float, ...]:
    """Validate ``kind`` and its parameters; return them as floats."""
    if kind not in MF_KINDS:
        raise ParameterError(f"{where} kind", kind, "one of " + ", ".join(MF_KINDS))
    ps = tuple(float(v) for v in params)
    if len(ps) != MF_KINDS[kind]:
        raise ParameterError(f"{where} parameters", list(params), f"{MF_KINDS[kind]} numbers for {kind}")
    if not all(math.isfinite(v) for v in ps):
        raise ParameterError(f"{where} parameters", list(params), "finite numbers")
    if kind == "gaussmf" and not ps[0] > 0:
        raise ParameterError(f"{where} sigma", ps[0], "(0, inf)")
    ordered = all(a <= b for a, b in zip(ps, ps[1:], strict=False))
    if kind in ("trimf", "trapmf", "linzmf", "linsmf") and not ordered:
        raise ParameterError(f"{where} parameters", list(ps), "non-decreasing breakpoints")
    return ps


def trapezoid(x, a, b, c, d):
    """``min(up, down)`` of the trapezoid (a, b, c, d); ``a = b = -inf`` or ``c = d = inf`` for open sides."""
    up = jnp.where(x >= b, 1.0, jnp.where(x <= a, 0.0, (x - a) / jnp.where(b > a, b - a, 1.0)))
    down = jnp.where(x <= c, 1.0, jnp.where(x >= d, 0.0, (d - x) / jnp.where(d > c, d - c, 1.0)))
    return jnp.minimum(up, down)


def membership(kind: str, params, x):
    """Degree of membership of ``x`` (any shape) in the set ``kind(params)``."""
    x = jnp.asarray(x, dtype=float)
    inf = math.inf
    if kind == "trimf":
        a, b, c = params
        return trapezoid(x, a, b, b, c)
    if kind == "trapmf":
        return trapezoid(x, *params)
    if kind == "linzmf":
        a, b = params
        return trapezoid(x, -inf, -inf, a, b)
    if kind == "linsmf":
        a, b = params
        return trapezoid(x, a, b, inf, inf)
    if kind == "gaussmf":
        sigma, c = params
        return jnp.exp(-((x - c) ** 2.0) / (2.0 * sigma ** 2.0))
    raise ParameterError("membership function kind", kind, "one of " + ", ".join(MF_KINDS))
