"""A stiff solver for plants with a block lower-triangular Jacobian: Rosenbrock ROS3 with block substitution.

Method (linearly implicit, no Newton iterations): ROS3 of Sandu et al. (1997), "Benchmarking stiff ODE
solvers for atmospheric chemistry problems II: Rosenbrock solvers", Atmos. Environ. 31, 3459 — 3 stages,
order 3, L-stable, embedded order-2 error estimate, 2 right-hand sides per step. In the formulation of the
KPP Rosenbrock integrator, with ``J = ∂f/∂x`` at the step start and ``M = I/(hγ) − J``::

    M K_i = f(t + α_i h, x + Σ_j a_ij K_j) + Σ_j (c_ij / h) K_j + γ_i h ∂f/∂t
    x_new = x + Σ_i m_i K_i,      err = Σ_i e_i K_i

Step-size control: ``‖err‖ = rms(err / (atol + rtol max(|x|, |x_new|)))``, accept when ≤ 1, next
``h ← h · clip(0.9 ‖err‖^(−1/3), 0.2, 6)``. Each tick is its own initial-value problem (the engine restarts
at every controller tick); the first trial step is the whole tick.

Structure: a plant may declare ``block_structure() -> (sizes, far)``: its state splits into consecutive
blocks of the given sizes, and block b depends only on itself, on block b − 1 and on block ``far[b]`` (an
earlier block, −1 for none). Then

- the Jacobian is assembled from ``n_colors × max(sizes)`` Jacobian-vector products instead of n, by a
  greedy colouring of column blocks whose row footprints do not overlap (a reactor chain needs 2 colours, one
  more for a far dependency);
- ``M`` is block lower-triangular: the diagonal blocks are inverted together (a batched small inverse) and
  every linear solve is a block forward substitution, one ``lax.scan`` step per block, so a step costs
  O(n m²) instead of the O(n³) of a dense LU. Blocks are padded to the largest size.

A plant without ``block_structure`` is one dense block (plain Rosenbrock with a dense inverse).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from ..core.errors import ParameterError

__all__ = [
    "BlockPattern",
    "block_pattern",
    "jacobian_blocks",
    "make_stepper",
    "block_rosenbrock_advance",
    "ROS3",
]

_G = 0.43586652150845899941601945119356
ROS3 = {
    "gamma": _G,
    "a21": 1.0,
    "a31": 1.0,
    "a32": 0.0,
    "c21": -0.10156171083877702091975600115545e1,
    "c31": 0.40759956452537699824805835358067e1,
    "c32": 0.92076794298330791242156818474003e1,
    "m": (1.0, 0.61697947043828245592553615689730e1, -0.42772256543218573326238373806514),
    "e": (0.5, -0.29079558716805469821718236208017e1, 0.22354069897811569627360909276199),
    "alpha": (0.0, _G, _G),
    "gammas": (_G, 0.24291996454816804366592249683314, 0.21851380027664058511513169485832e1),
    "order": 3,
}
"""ROS3 coefficients (KPP ``Ros3``; stage 3 reuses the right-hand side of stage 2)."""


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
    bs = getattr(plant, "block_structure", None)
    structure = bs() if bs is not None else None
    if structure is None:
        return BlockPattern((n,), (-1,))
    sizes, far = structure
    if sum(sizes) != n:
        raise ParameterError("block_structure sizes", f"sum {sum(sizes)}", f"the plant's {n} states")
    return BlockPattern(sizes, far)


def jacobian_blocks(f, t, x, pat: BlockPattern):
    """Diagonal, sub-diagonal and far blocks of ∂f/∂x at (t, x), each of shape (nb, m, m)."""
    S = jnp.asarray(pat.seeds)
    Jc = jax.vmap(lambda v: jax.jvp(lambda z: f(t, z), (x,), (v,))[1])(S)  # (n_seeds, n)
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


def _solve(fac, rhs, pat: BlockPattern):
    """Solve ``M k = rhs`` (M = I/(hγ) − J, block lower-triangular) by block forward substitution."""
    Minv, G, H = fac
    r = jnp.concatenate([rhs, jnp.zeros((1,))])[jnp.asarray(pat.pad_idx)]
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


def make_stepper(f, pat: BlockPattern, tab=ROS3):
    """``step(t, x, h, blocks=None) -> (x_new, err)``: one ROS3 step of ``dx/dt = f(t, x)``.

    ``blocks`` (from :func:`jacobian_blocks`) may be passed to reuse the Jacobian at the same ``(t, x)``.
    """
    g = tab["gamma"]

    def step(t, x, h, blocks=None):
        blocks = jacobian_blocks(f, t, x, pat) if blocks is None else blocks
        fac = _factor(blocks, h * g, pat)
        dfdt = jax.jvp(lambda s: f(s, x), (t,), (jnp.ones_like(t),))[1]
        solve = lambda rhs: _solve(fac, rhs, pat)  # noqa: E731
        F1 = f(t, x)
        K1 = solve(F1 + h * tab["gammas"][0] * dfdt)
        F2 = f(t + tab["alpha"][1] * h, x + tab["a21"] * K1)
        K2 = solve(F2 + (tab["c21"] / h) * K1 + h * tab["gammas"][1] * dfdt)
        K3 = solve(F2 + (tab["c31"] * K1 + tab["c32"] * K2) / h + h * tab["gammas"][2] * dfdt)
        m, e = tab["m"], tab["e"]
        return x + m[0] * K1 + m[1] * K2 + m[2] * K3, e[0] * K1 + e[1] * K2 + e[2] * K3

    return step


def block_rosenbrock_advance(plant, rtol: float, atol: float, max_steps: int):
    """Return ``advance(t0, dt, x, u, p) -> (x1, status)`` for the engine (solver name ``"rosenbrock"``)."""
    n = len(plant.states)
    pat = block_pattern(plant, n)
    order = ROS3["order"]

    def advance(t0, dt, x, u, p):
        f = lambda t, z: plant.f(t, z, u, p)  # noqa: E731
        step = make_stepper(f, pat)
        t1 = t0 + dt
        tol_t = 1e-12 * jnp.maximum(1.0, jnp.abs(t1))

        def cond(c):
            t, _, _, i, _ = c
            return (t < t1 - tol_t) & (i < max_steps)

        def body(c):
            t, y, h, i, blocks = c
            h = jnp.minimum(h, t1 - t)
            y1, err = step(t, y, h, blocks)
            sc = atol + rtol * jnp.maximum(jnp.abs(y), jnp.abs(y1))
            en = jnp.sqrt(jnp.mean((err / sc) ** 2))
            en = jnp.where(jnp.isfinite(en) & jnp.all(jnp.isfinite(y1)), en, jnp.inf)
            ok = en <= 1.0
            fac = jnp.clip(0.9 * jnp.maximum(en, 1e-10) ** (-1.0 / order), 0.2, 6.0)
            fac = jnp.where(ok, fac, jnp.minimum(fac, 1.0))
            t, y = jnp.where(ok, t + h, t), jnp.where(ok, y1, y)
            # the Jacobian is reused after a rejected step (same t, x); recomputed after an accepted one
            blocks = jax.lax.cond(
                ok & (t < t1 - tol_t), lambda: jacobian_blocks(f, t, y, pat), lambda: blocks
            )
            return (t, y, h * fac, i + 1, blocks)

        t0 = jnp.asarray(t0, float)
        c0 = (t0, x, jnp.asarray(dt, float), jnp.asarray(0), jacobian_blocks(f, t0, x, pat))
        t, y, _, i, _ = jax.lax.while_loop(cond, body, c0)
        done = t >= t1 - tol_t
        return plant.constrain(y, p), jnp.where(done, 0, 1).astype(jnp.int32)

    return advance
