"""Exact fast centroid of ``A_k = max_c min(W_c, mu_c(y_k))`` for output terms that form a chain.

When the output terms, in order, overlap only pairwise and monotonically, i.e. between the first non-zero
sample ``F_c`` of term c and ``F_{c+1}`` only terms c-1 and c are non-zero, with ``mu_{c-1}`` non-increasing
and
``mu_c`` non-decreasing there (every Ruspini partition of triangles, trapezoids and shoulders; before ``F_1``
only the first term, after the last sample of term C-2 only the last), the sample sums
``Σ A_k`` and ``Σ y_k A_k`` follow from prefix sums of the tables and a few threshold indices:

- on a segment, ``f1 = min(W_a, mu_a)`` is non-increasing and ``f2 = min(W_b, mu_b)`` non-decreasing, so
  ``{f2 >= f1}`` is a suffix starting at ``k* = min(iB, kx)`` if ``W_b >= W_a`` else ``max(iA, min(kx, iB))``,
  with ``iB`` the first ``mu_b >= W_a``, ``iA`` the first ``mu_a <= W_b`` and ``kx`` the first ``mu_b >=
  mu_a``;
- ``Σ f1`` over ``[s, k*)`` is ``W_a`` times the samples where ``mu_a >= W_a`` plus the prefix sum of ``mu_a``
  over the rest (likewise ``f2``).

All indices come from exact comparisons of the sampled tables, so the result equals the plain sums up to the
rounding of the prefix differences (< 1e-13 relative): O(terms · log samples) work instead of O(terms ·
samples) per evaluation. Used by :class:`~h2loop.controllers.MamdaniFIS` for min implication and the sampled
centroid whenever :func:`chain_plan` accepts the output terms.
"""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np

__all__ = ["chain_plan", "chain_sums"]


def chain_plan(table: np.ndarray):
    """Segments ``(s, e, a, b, kx)`` covering the samples, or ``None`` when the terms do not form a chain."""
    C, n = table.shape
    nz = [np.nonzero(t > 0)[0] for t in table]
    if C < 2 or any(z.size == 0 for z in nz):
        return None
    first = [int(z[0]) for z in nz]
    bounds = [0] + first[1:] + [int(nz[C - 2][-1]) + 1, n]
    if any(b < a for a, b in zip(bounds, bounds[1:], strict=False)):
        return None
    segs = []
    for j in range(C + 1):
        s, e = bounds[j], bounds[j + 1]
        if e <= s:
            continue
        a = j - 1 if j >= 1 else None
        b = j if j < C else None
        others = [c for c in range(C) if c not in (a, b)]
        if others and np.any(table[others, s:e] != 0):
            return None
        if a is not None and np.any(np.diff(table[a, s:e]) > 0):
            return None
        if b is not None and np.any(np.diff(table[b, s:e]) < 0):
            return None
        if a is not None and b is not None:
            ge = np.nonzero(table[b, s:e] >= table[a, s:e])[0]
            kx = s + (int(ge[0]) if ge.size else e - s)
        else:
            kx = s if a is None else e
        segs.append((s, e, a, b, kx))
    return tuple(segs)


def _prefix(v):
    return np.concatenate([[0.0], np.cumsum(v)])


def chain_sums(table: np.ndarray, y: np.ndarray, plan, W):
    """``(Σ A_k, Σ y_k A_k)`` for consequent levels ``W`` of shape (batch..., C)."""
    P0 = [_prefix(t) for t in table]
    P1 = [_prefix(y * t) for t in table]
    Y1 = _prefix(y)
    s0 = jnp.zeros(W.shape[:-1])
    s1 = jnp.zeros(W.shape[:-1])

    def take(arr, idx):
        return jnp.asarray(arr)[idx]

    for s, e, a, b, kx in plan:
        Ta = None if a is None else table[a, s:e]
        Tb = None if b is None else table[b, s:e]
        Wa = None if a is None else W[..., a]
        Wb = None if b is None else W[..., b]
        if a is None:
            ks = jnp.full(W.shape[:-1], s)
        elif b is None:
            ks = jnp.full(W.shape[:-1], e)
        else:
            iB = s + jnp.searchsorted(jnp.asarray(Tb), Wa, side="left")
            iA = s + jnp.searchsorted(jnp.asarray(-Ta), -Wb, side="left")
            ks = jnp.where(Wb >= Wa, jnp.minimum(iB, kx), jnp.maximum(iA, jnp.minimum(kx, iB)))
        if a is not None:  # f1 = min(Wa, Ta) on [s, ks)
            j1 = s + jnp.searchsorted(jnp.asarray(-Ta), -Wa, side="right")
            lo1 = jnp.clip(j1, s, ks)
            s0 = s0 + Wa * (lo1 - s) + take(P0[a], ks) - take(P0[a], lo1)
            s1 = s1 + Wa * (take(Y1, lo1) - Y1[s]) + take(P1[a], ks) - take(P1[a], lo1)
        if b is not None:  # f2 = min(Wb, Tb) on [ks, e)
            j2 = s + jnp.searchsorted(jnp.asarray(Tb), Wb, side="left")
            hi2 = jnp.clip(j2, ks, e)
            s0 = s0 + take(P0[b], hi2) - take(P0[b], ks) + Wb * (e - hi2)
            s1 = s1 + take(P1[b], hi2) - take(P1[b], ks) + Wb * (Y1[e] - take(Y1, hi2))
    return s0, s1
