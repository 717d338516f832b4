"""Linear time-invariant plant ``dx/dt = A x + B u``, ``y = C x + D u``.

The generic plant of textbook examples and tests; any linearisation exported by :mod:`h2loop.analysis` can be
simulated with it.
"""

from __future__ import annotations

import equinox as eqx
import jax
import numpy as np

from ..core.errors import ParameterError
from ..core.plant import AbstractPlant
from ..core.variable import Variable

__all__ = ["LinearPlant"]


def _names(given, prefix, n, unit="-"):
    if given is None:
        return tuple(Variable(f"{prefix}{i + 1}", unit) for i in range(n))
    vs = tuple(v if isinstance(v, Variable) else Variable(*v) if isinstance(v, tuple) else Variable(v)
               for v in given)
    if len(vs) != n:
        raise ParameterError(f"{prefix} names", [v.name for v in vs], f"{n} names")
    return vs


class LinearPlant(AbstractPlant):
    """``dx/dt = A x + B u``, ``y = C x + D u``; parameters ``{"A", "B", "C", "D"}`` as arrays.

    Parameters
    ----------
    A, B, C, D : array_like
        System matrices of shapes (n, n), (n, m), (p, n), (p, m). ``C`` defaults to the identity and ``D``
        to zeros.
    states, inputs, outputs : sequence of str, (name, unit) or Variable, optional
        Names; default ``x1.., u1.., y1..``.
    """

    params: dict
    states: tuple = eqx.field(static=True)
    inputs: tuple = eqx.field(static=True)
    outputs: tuple = eqx.field(static=True)

    def __init__(self, A, B, C=None, D=None, *, states=None, inputs=None, outputs=None):
        A = np.atleast_2d(np.asarray(A, dtype=float))
        B = np.asarray(B, dtype=float).reshape(A.shape[0], -1)
        n, m = B.shape
        if A.shape != (n, n):
            raise ParameterError("A", A.tolist(), f"a square matrix of size {n}")
        C = np.eye(n) if C is None else np.asarray(C, dtype=float).reshape(-1, n)
        D = np.zeros((C.shape[0], m)) if D is None else np.asarray(D, dtype=float).reshape(C.shape[0], m)
        for name, M in (("A", A), ("B", B), ("C", C), ("D", D)):
            if not np.all(np.isfinite(M)):
                raise ParameterError(name, M.tolist(), "finite numbers")
        # device_put, not jnp.asarray: the latter compiles a program per new shape (~25 ms each at start-up)
        self.params = {"A": jax.device_put(A), "B": jax.device_put(B), "C": jax.device_put(C), "D": jax.device_put(D)}
        self.states = _names(states, "x", n)
        self.inputs = _names(inputs, "u", m)
        self.outputs = _names(outputs, "y", C.shape[0])

    def f(self, t, x, u, p):
        return p["A"] @ x + p["B"] @ u

    def g(self, t, x, u, p):
        return p["C"] @ x + p["D"] @ u
