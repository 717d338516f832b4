"""A stiff solver for plants with a block lower-triangular Jacobian: Rosenbrock ROS3 with block substitution.

Method (linearly implicit, no Newton iterations): ROS3 of Sandu et al. (1997), "Benchmarking stiff ODE
solvers for atmospheric chemistry problems II: Rosenbrock solvers", Atmos. Environ. 31, 3459 — 3 stages,
order 3, L-stable, embedded order-2 error estimate, 2 right-hand sides per step. In the formulation of the
KPP Rosenbrock integrator, with ``J = ∂f/∂x`` at the step start and ``M = I/(hγ) − J``::

    M K_i = f(t + α_i h, x + Σ_j a_ij K_j) + Σ_j (c_ij / h) K_j + γ_i h ∂f/∂t
    x_new = x + Σ_i m_i K_i,      err = Σ_i e_i K_i

The coefficients are the validated :data:`.solvers.tableau.ROS3_TABLEAU`; the step-size control, the state
carried across intervals and the dense output are in :class:`.solvers.ros3.ROS3`. This module holds the
linear algebra.

Structure: a plant may declare :meth:`~h2loop.core.AbstractPlant.block_structure` ``-> (sizes, far)``: its
state splits into consecutive blocks of the given sizes, and block b depends only on itself, on block b − 1 and
on block ``far[b]`` (an earlier block, −1 for none). Then

- the Jacobian is assembled from ``n_colors × max(sizes)`` Jacobian-vector products instead of n, by a
  greedy colouring of column blocks whose row footprints do not overlap (a reactor chain needs 2 colours, one
  more for a far dependency);
- ``M`` is block lower-triangular: the diagonal blocks are inverted together (a batched small inverse) and
  every linear solve is a block forward substitution (one ``lax.scan`` step per block, or unrolled), so a
  step costs O(n m²) instead of the O(n³) of a dense LU. Blocks are padded to the largest size.

A plant without ``block_structure`` is one dense block (plain Rosenbrock with a dense inverse).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from ..core.errors import ParameterError

__all__ = ["BlockPattern", "block_pattern", "difference_blocks", "jacobian_blocks", "linearize", "make_stepper"]


class BlockPattern:
    """Static description of a block lower-triangular Jacobian (built once, in numpy, before tracing)."""

    def __init__(self, sizes, far):
        sizes = tuple(int(s) for s in sizes)
        far = tuple(int(f) for f in far)
        nb = len(sizes)
        if len(far) != nb or any(s < 1 for s in sizes):
            raise ParameterError("block_structure", (sizes, far), "one size >= 1 and one far index per block")
        if any(not (f == -1 or 0 <= f < b - 1) for b, f in enumerate(far)):
            raise ParameterError("block_structure far", far, "far[b] < b - 1 (an earlier block) or -1")
        self.sizes, self.far, self.nb = sizes, far, nb
        self.m = max(sizes)
        self.n = int(sum(sizes))
        off = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(int)
        j = np.arange(self.m)
        valid = j[None, :] < np.asarray(sizes)[:, None]
        self.valid = valid
        self.pad_idx = np.where(valid, off[:, None] + j[None, :], self.n)  # n: the padding sentinel
        self.unpad_pos = np.flatnonzero(valid.reshape(-1))  # padded positions in state order
        rows = [{c, c + 1} - {nb} for c in range(nb)]
        for b, f in enumerate(far):
            if f >= 0:
                rows[f].add(b)
        color = []
        for c in range(nb):
            used = {color[d] for d in range(c) if rows[d] & rows[c]}
            color.append(next(k for k in range(nb + 1) if k not in used))
        self.color = np.asarray(color)
        self.n_colors = int(self.color.max()) + 1
        seeds = np.zeros((self.n_colors * self.m, self.n))
        for c in range(nb):
            for jj in range(sizes[c]):
                seeds[self.color[c] * self.m + jj, off[c] + jj] = 1.0
        self.seeds = seeds
        cols = self.color[:, None] * self.m + j[None, :]
        self.cols_diag = cols
        self.cols_sub = np.concatenate([cols[:1] * 0, cols[:-1]], axis=0)
        self.mask_sub = np.concatenate([np.zeros((1, self.m), bool), valid[:-1]], axis=0)
        farc = np.asarray([f if f >= 0 else 0 for f in far])
        self.cols_far = cols[farc]
        self.mask_far = valid[farc] & (np.asarray(far) >= 0)[:, None]
        self.far_idx = farc
        self.prev_idx = np.maximum(np.arange(nb) - 1, 0)


def block_pattern(plant, n: int) -> BlockPattern:
    """The plant's :class:`BlockPattern`, or one dense block when it declares none."""
    bs = plant.block_structure()
    if bs is None:
        return BlockPattern((n,), (-1,))
    sizes, far = bs
    if sum(sizes) != n:
        raise ParameterError("block_structure sizes", f"sum {sum(sizes)}", f"the plant's {n} states")
    return BlockPattern(sizes, far)


def jacobian_blocks(f, t, x, pat: BlockPattern):
    """Diagonal, sub-diagonal and far blocks of ∂f/∂x at (t, x), each of shape (nb, m, m)."""
    S = jnp.asarray(pat.seeds)
    Jc = jax.vmap(lambda v: jax.jvp(lambda z: f(t, z), (x,), (v,))[1])(S)  # (n_seeds, n)
    return _blocks(Jc, pat)


def linearize(f, t, x, pat: BlockPattern):
    """``(blocks, f(t, x), ∂f/∂t)`` from one batch of Jacobian-vector products (one trace of ``f``'s JVP).

    The seeds of :func:`jacobian_blocks` plus one in the time direction; the primal output is ``f(t, x)``.
    """
    k = pat.seeds.shape[0]
    Sx = jnp.concatenate([jnp.asarray(pat.seeds), jnp.zeros((1, pat.n))])
    St = jnp.concatenate([jnp.zeros(k), jnp.ones(1)])
    t = jnp.asarray(t, float)
    F, T = jax.vmap(lambda st, sx: jax.jvp(f, (t, x), (st, sx)))(St, Sx)
    return _blocks(T[:k], pat), F[0], T[k]


def difference_blocks(f, t, x, fx, pat: BlockPattern, scale):
    """``(blocks, ∂f/∂t)`` at ``(t, x)`` by forward differences, ``fx = f(t, x)`` given: one batched evaluation
    of ``f`` at ``x`` displaced along the colour seeds of :func:`jacobian_blocks` (each column ``j`` by ``δ_j``),
    plus one at ``t + δ_t``.

    ``δ_j = √ε · max(|x_j|, scale)`` (rounded so that ``x_j + δ_j − x_j`` is exact), ``δ_t = √ε · max(|t|, 1)``;
    ``scale`` > 0 is the magnitude below which a state counts as zero (a solver passes ``atol / rtol``). On the
    reformer the blocks lie within about 1e-7 of their largest AD entry (sub-diagonal blocks 3e-6): enough for
    a W-method, whose order holds with any matrix in place of the Jacobian. Against :func:`linearize` it traces
    ``f`` once, not its JVP, and compiles faster (the reformer's open loop in a fresh process, ``python -m
    benchmarks.bench_reformer --jacobian-only exact|differences``: 2.97-3.33 → 2.46-2.55 s wall; the same 164
    steps, final states within 2e-11 relative)."""
    root = jnp.sqrt(jnp.finfo(x.dtype).eps)
    d = (x + root * jnp.maximum(jnp.abs(x), scale)) - x
    dt = root * jnp.maximum(jnp.abs(t), 1.0)
    X = jnp.concatenate([x[None, :] + jnp.asarray(pat.seeds) * d[None, :], x[None, :]])
    T = jnp.concatenate([jnp.broadcast_to(t, (pat.seeds.shape[0],)), jnp.reshape(t + dt, (1,))])
    dF = jax.vmap(f)(T, X) - fx[None, :]
    D, L, Fb = _blocks(dF[:-1], pat)
    dp = jnp.concatenate([d, jnp.ones((1,))])[jnp.asarray(pat.pad_idx)]  # δ of each padded column (nb, m)
    sub = jnp.concatenate([jnp.ones((1, pat.m)), dp[:-1]])
    return (D / dp[:, None, :], L / sub[:, None, :], Fb / dp[jnp.asarray(pat.far_idx)][:, None, :]), dF[-1] / dt


def _blocks(Jc, pat: BlockPattern):
    Jp = jnp.concatenate([Jc.T, jnp.zeros((1, Jc.shape[0]))], axis=0)[jnp.asarray(pat.pad_idx)]
    rowmask = jnp.asarray(pat.valid)[:, :, None]

    def take(cols, colmask):
        blk = jnp.take_along_axis(Jp, jnp.asarray(cols)[:, None, :].repeat(pat.m, axis=1), axis=2)
        return jnp.where(rowmask & jnp.asarray(colmask)[:, None, :], blk, 0.0)

    return (
        take(pat.cols_diag, pat.valid),
        take(pat.cols_sub, pat.mask_sub),
        take(pat.cols_far, pat.mask_far),
    )


def _factor(blocks, hg, pat: BlockPattern):
    """Factor ``M = I/(hγ) − J``: ``(Minv, G, H)`` with ``G_b = Minv_b J_b,b−1`` and ``H_b = Minv_b J_b,far``.

    Then ``M k = r`` reads ``k_b = Minv_b r_b + G_b k_{b−1} + H_b k_far[b]``, block by block.
    """
    D, L, Fb = blocks
    eye = jnp.eye(pat.m)
    valid = jnp.asarray(pat.valid)
    M = jnp.where(valid[:, :, None] & valid[:, None, :], eye / hg - D, 0.0) + (~valid)[:, :, None] * eye
    Minv = jnp.linalg.inv(M)
    return Minv, Minv @ L, Minv @ Fb


def _solve(fac, rhs, pat: BlockPattern, unroll: bool = False):
    """Solve ``M k = rhs`` (M = I/(hγ) − J, block lower-triangular) by block forward substitution.

    ``unroll``: one static slice per block instead of a ``lax.scan`` over blocks, whose every iteration reads
    and writes the whole carried array: on the reformer's 45 blocks a ROS34PW2 run takes about 0.56× the time
    (bitwise the same numbers), its compilation about 1.3× (measured in one process, CPU time). The unrolled
    products are written as element-wise products summed over the last axis, not as ``dot``: XLA's CPU backend
    runs each small ``dot`` as a library call of its own, the element-wise form as fused loops (a solve on the
    reformer's 45 blocks 9.7 → 5.0 µs CPU, compiled in 1.0 s instead of 1.4 s; equal to rounding)."""
    Minv, G, H = fac
    r = jnp.concatenate([rhs, jnp.zeros((1,))])[jnp.asarray(pat.pad_idx)]
    if unroll:
        c = jnp.sum(Minv * r[:, None, :], axis=2)
        ks = []
        for b in range(pat.nb):
            k = c[b] if b == 0 else c[b] + jnp.sum(G[b] * ks[b - 1][None, :], axis=1)
            ks.append(k if pat.far[b] < 0 else k + jnp.sum(H[b] * ks[pat.far[b]][None, :], axis=1))
        return jnp.concatenate(ks)[jnp.asarray(pat.unpad_pos)]
    c = jnp.einsum("bij,bj->bi", Minv, r)
    if pat.nb == 1:
        return c.reshape(-1)[jnp.asarray(pat.unpad_pos)]
    has_far = any(f >= 0 for f in pat.far)

    def body(K, xs):
        b, cb, Gb, Hb, ip, jf = xs
        k = cb + Gb @ K[ip]
        if has_far:
            k = k + Hb @ K[jf]
        return K.at[b].set(k), None

    xs = (jnp.arange(pat.nb), c, G, H, jnp.asarray(pat.prev_idx), jnp.asarray(pat.far_idx))
    K, _ = jax.lax.scan(body, jnp.zeros((pat.nb, pat.m)), xs)
    return K.reshape(-1)[jnp.asarray(pat.unpad_pos)]


def rosenbrock_step(f, pat: BlockPattern, tab, t, x, h, lin):
    """One step of the Rosenbrock method ``tab`` from ``(t, x)`` with ``lin = (blocks, f(t, x), ∂f/∂t)``.

    Returns ``(x_new, err)`` (the transformed form of :mod:`.solvers.tableau`).
    """
    blocks, F, dfdt = lin
    fac = _factor(blocks, h * tab.gamma, pat)
    Ks = []
    for i in range(tab.stages):
        if i > 0 and tab.new_f(i):
            F = f(t + tab.alpha[i] * h, x + sum(a * K for a, K in zip(tab.a[i], Ks, strict=True)))
        rhs = F + sum((c / h) * K for c, K in zip(tab.c[i], Ks, strict=True)) + (h * tab.gammas[i]) * dfdt
        Ks.append(_solve(fac, rhs, pat))
    x_new = x + sum(m * K for m, K in zip(tab.m, Ks, strict=True))
    return x_new, sum(e * K for e, K in zip(tab.e, Ks, strict=True))


def make_stepper(f, pat: BlockPattern, tab=None):
    """``step(t, x, h, blocks=None) -> (x_new, err)``: one step of ``dx/dt = f(t, x)`` (ROS3 by default).

    ``blocks`` (from :func:`jacobian_blocks`) may be passed to reuse the Jacobian at the same ``(t, x)``.
    """

    if tab is None:
        from .solvers.tableau import ROS3_TABLEAU as tab

    def step(t, x, h, blocks=None):
        lin = linearize(f, t, x, pat)
        if blocks is not None:
            lin = (blocks,) + lin[1:]
        return rosenbrock_step(f, pat, tab, t, x, h, lin)

    return step
