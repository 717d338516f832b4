"""The bounded transform: the optimiser works on unbounded ``z``, the model sees ``theta`` within its bounds.

- both bounds finite: ``theta = lo + (hi - lo) * sigmoid(z)`` (``z = logit((theta - lo) / (hi - lo))``);
- only a lower bound: ``theta = lo + s * exp(z)``; only an upper bound: ``theta = hi - s * exp(z)``;
- no bound: ``theta = s * z``,

with ``s`` the magnitude of the start (1 when it is 0), so that every ``z`` is of order one whatever the
parameter's unit: the Levenberg-Marquardt damping then acts alike on all directions.
"""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np

__all__ = ["Transform"]


class Transform:
    """Maps between internal ``z`` and physical ``theta`` for bounds ``lo``, ``hi`` (arrays, may be infinite)."""

    def __init__(self, lo, hi, start):
        self.lo = np.asarray(lo, dtype=float)
        self.hi = np.asarray(hi, dtype=float)
        start = np.asarray(start, dtype=float)
        self.scale = np.where(np.abs(start) > 0, np.abs(start), 1.0)
        flo, fhi = np.isfinite(self.lo), np.isfinite(self.hi)
        self.kind = np.where(flo & fhi, 0, np.where(flo, 1, np.where(fhi, 2, 3)))
        self._lo = np.where(flo, self.lo, 0.0)
        self._hi = np.where(fhi, self.hi, 0.0)
        self._width = np.where(flo & fhi, self._hi - self._lo, 1.0)

    def to_physical(self, z):
        """``theta`` of ``z`` (JAX-traceable, elementwise)."""
        both = self._lo + self._width * (0.5 * (jnp.tanh(0.5 * z) + 1.0))
        lower = self._lo + self.scale * jnp.exp(z)
        upper = self._hi - self.scale * jnp.exp(z)
        free = self.scale * z
        return jnp.select([self.kind == 0, self.kind == 1, self.kind == 2], [both, lower, upper], free)

    def to_physical_1(self, z, i):
        """Component ``i`` of :meth:`to_physical` for a scalar ``z`` (its derivative is the chain-rule factor)."""
        kind, lo, width, hi, s = (jnp.asarray(a)[i] for a in (self.kind, self._lo, self._width, self._hi,
                                                              self.scale))
        return jnp.select([kind == 0, kind == 1, kind == 2],
                          [lo + width * (0.5 * (jnp.tanh(0.5 * z) + 1.0)), lo + s * jnp.exp(z), hi - s * jnp.exp(z)],
                          s * z)

    def to_internal(self, theta):
        """``z`` of ``theta`` (numpy; ``theta`` strictly inside the bounds)."""
        theta = np.asarray(theta, dtype=float)
        with np.errstate(divide="ignore", invalid="ignore"):
            u = (theta - self._lo) / self._width
            both = np.log(u) - np.log1p(-u)
            lower = np.log((theta - self._lo) / self.scale)
            upper = np.log((self._hi - theta) / self.scale)
            free = theta / self.scale
        return np.select([self.kind == 0, self.kind == 1, self.kind == 2], [both, lower, upper], free)
