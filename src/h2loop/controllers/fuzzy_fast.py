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
samples) per evaluation. The threshold indices are searched in a bucket of the level (:func:`_searcher`):
the levels lie in [0, 1], so ``floor(W · 1024)`` (exact: a power-of-two scaling) picks one of 1024 buckets
whose index bounds are tabulated from the same comparisons; what remains is a binary search over the few
samples inside one bucket (one comparison for the ramps of triangles and trapezoids) instead of ~8 over
the whole segment. Used by :class:`~h2loop.controllers.MamdaniFIS` for min implication and the sampled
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


_BUCKETS = 1024


def _searcher(arr: np.ndarray, side: str, negate: bool):
    """``q -> searchsorted(arr, q, side)`` for queries ``q = -W`` (``negate``) or ``q = W``, ``W`` in [0, 1].

    ``W`` in bucket ``b = floor(1024 W)`` (``W = 1`` in the last) lies in ``[b/1024, (b+1)/1024]``; searchsorted
    is monotone in the query, so the index lies between those of the bucket's edges (tabulated here), and a
    fixed number of bisection steps (enough for the widest bucket) finds it with the exact comparisons.
    """
    edges = np.arange(_BUCKETS + 1) / _BUCKETS
    at = np.searchsorted(arr, -edges if negate else edges, side=side)
    lo, hi = (at[1:], at[:-1]) if negate else (at[:-1], at[1:])
    steps = int(np.ceil(np.log2(int(np.max(hi - lo)) + 1)))
    n = len(arr)
    bounds, a = jnp.asarray(np.stack([lo, hi], axis=-1), jnp.int32), jnp.asarray(arr)

    def search(W):
        b = jnp.clip(jnp.floor(W * _BUCKETS), 0, _BUCKETS - 1).astype(jnp.int32)
        q = -W if negate else W
        lohi = bounds[b]  # one gather for both bounds
        lo, hi = lohi[..., 0], lohi[..., 1]
        for _ in range(steps):
            mid = (lo + hi) >> 1
            v = a[jnp.minimum(mid, n - 1)]
            right = (v <= q) if side == "right" else (v < q)
            active = lo < hi
            lo = jnp.where(active & right, mid + 1, lo)
            hi = jnp.where(active & ~right, mid, hi)
        return lo

    return search


def _prefix(v):
    return np.concatenate([[0.0], np.cumsum(v)])


def _rows(idx, *cols):
    """The prefix columns at ``idx``: one gather of their stacked rows (constants for a fixed index)."""
    if isinstance(idx, int):
        return [c[idx] for c in cols]
    g = jnp.asarray(np.stack(cols, axis=-1))[idx]
    return [g[..., i] for i in range(len(cols))]


def chain_sums(table: np.ndarray, y: np.ndarray, plan, W):
    """``(Σ A_k, Σ y_k A_k)`` for consequent levels ``W`` of shape (batch..., C)."""
    P0 = [_prefix(t) for t in table]
    P1 = [_prefix(y * t) for t in table]
    Y1 = _prefix(y)
    W = jnp.clip(W, 0.0, 1.0)  # levels lie in [0, 1]; a rounding excess would change no A_k = min(W, mu_k)
    s0 = jnp.zeros(W.shape[:-1])
    s1 = jnp.zeros(W.shape[:-1])
    for s, e, a, b, kx in plan:
        Ta = None if a is None else table[a, s:e]
        Tb = None if b is None else table[b, s:e]
        Wa = None if a is None else W[..., a]
        Wb = None if b is None else W[..., b]
        if a is None:
            ks = s
        elif b is None:
            ks = e
        else:
            iB = s + _searcher(Tb, "left", False)(Wa)
            iA = s + _searcher(-Ta, "left", True)(Wb)
            ks = jnp.where(Wb >= Wa, jnp.minimum(iB, kx), jnp.maximum(iA, jnp.minimum(kx, iB)))
        at_ks = _rows(ks, *([] if a is None else [P0[a], P1[a]]), *([] if b is None else [P0[b], P1[b]]))
        if a is not None:  # f1 = min(Wa, Ta) on [s, ks)
            lo1 = jnp.clip(s + _searcher(-Ta, "right", True)(Wa), s, ks)
            p0, p1, y1 = _rows(lo1, P0[a], P1[a], Y1)
            s0 = s0 + Wa * (lo1 - s) + at_ks[0] - p0
            s1 = s1 + Wa * (y1 - Y1[s]) + at_ks[1] - p1
        if b is not None:  # f2 = min(Wb, Tb) on [ks, e)
            hi2 = jnp.clip(s + _searcher(Tb, "left", False)(Wb), ks, e)
            p0, p1, y1 = _rows(hi2, P0[b], P1[b], Y1)
            s0 = s0 + p0 - at_ks[-2] + Wb * (e - hi2)
            s1 = s1 + p1 - at_ks[-1] + Wb * (Y1[e] - y1)
    return s0, s1
