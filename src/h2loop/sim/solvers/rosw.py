"""``ROS34PW2``: a Rosenbrock-W stiff solver that keeps its Jacobian and factorisation over many steps and ticks.

Method: the W-method :data:`.tableau.ROS34PW2_TABLEAU` (order 3 with any matrix ``W`` in place of ``∂f/∂x``)
with the block linear algebra of :mod:`h2loop.sim.block_rosenbrock`. Because its order does not need the exact
Jacobian, the solver keeps, as CVODE does:

- ``W`` (the Jacobian at some earlier point, also under earlier inputs) for up to ``jacobian_age`` steps, and
  recomputes it after ``jacobian_rejects`` steps rejected in a row with an older one. A single rejection says
  the step was too long more often than that ``W`` is stale: in the structure-1 closed loop (inputs changed
  at every 1 s tick) recomputing after every rejection took 72 Jacobians in 300 ticks, after three in a row 10,
  with the same number of steps (557) and rejections (106);
- the factorisation of ``I/(hγ) − W`` while the step size stays within ``[h_f, 1.5 h_f]`` of the factored
  ``h_f`` (the step is then ``h_f``, slightly shorter than proposed);
- the step size and, with the inputs held, the step past an interval's end (cubic Hermite dense output from
  ``x`` and ``f`` at both ends of the last step), as :class:`.ros3.ROS3` does.

``W`` is by default the Jacobian by forward differences over the plant's coloured column blocks
(:func:`~h2loop.sim.block_rosenbrock.difference_blocks`: one batched evaluation of ``f``, entries within about
1e-7 relative, which the W-method's order does not depend on); ``jacobian="exact"`` takes it by forward-mode AD
instead (:func:`~h2loop.sim.block_rosenbrock.linearize`). The differences compile faster: the reformer's open
loop in a fresh process (``python -m benchmarks.bench_reformer --jacobian-only exact|differences``, three of
each alternated) 2.97-3.33 → 2.46-2.55 s wall, with the same steps and final states within 2e-11 relative.

Step-size control: ``‖err‖ = rms(err / (atol + rtol max(|x|, |x_new|)))``, accept when ≤ 1, next
``h ← h · clip(0.9 ‖err‖^(−1/3), 0.2, 6)``. The stages run as one loop (one trace of ``f``): four evaluations of
``f`` per step (stages 2-4 and the end point, which is the next step's first stage and the dense output's end
slope; ``f`` at the start of an interval that does not continue the last one is evaluated once more) and four
block solves.
"""

from __future__ import annotations

from typing import ClassVar, NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from ...core.errors import ParameterError
from ...core.solver import AbstractSolver, SolverStatus
from ..block_rosenbrock import _factor, _solve, block_pattern, difference_blocks, linearize
from .ros3 import _hermite
from .tableau import ROS34PW2_TABLEAU

__all__ = ["ROS34PW2", "ROSWState"]

TAB = ROS34PW2_TABLEAU
UNROLL = 128  # block substitutions unrolled up to this many blocks (faster runs, longer compilation)
JACOBIANS = ("differences", "exact")


class ROSWState(NamedTuple):
    """What :class:`ROS34PW2` carries between intervals."""

    t: jax.Array
    x: jax.Array
    fx: jax.Array  # f(t, x) under u
    t_prev: jax.Array
    x_prev: jax.Array
    f_prev: jax.Array
    h: jax.Array
    W: tuple  # (Jacobian blocks, ∂f/∂t) at some earlier point
    w_ok: jax.Array
    w_age: jax.Array  # steps since W was computed
    w_fails: jax.Array  # steps rejected in a row with this W
    fac: tuple  # factorisation of I/(h_f γ) − W
    h_fac: jax.Array  # its step size, 0 for none
    u: jax.Array
    t_out: jax.Array
    x_out: jax.Array
    started: jax.Array
    n_steps: jax.Array
    n_jac: jax.Array  # Jacobians computed so far (diagnostics)


class ROS34PW2(AbstractSolver):
    """Adaptive Rosenbrock-W ROS34PW2 (order 3, L-stable) with block substitution; for stiff plants.

    Parameters
    ----------
    rtol, atol : float
        Relative and absolute tolerances of the local error.
    max_steps : int
        Most steps within one interval before it reports :attr:`SolverStatus.STEP_LIMIT`.
    jacobian_age : int
        Most steps one Jacobian serves.
    jacobian_rejects : int
        Steps rejected in a row with an older Jacobian before it is recomputed (1: after every rejection).
    jacobian : str
        ``"differences"`` (forward differences, the default) or ``"exact"`` (forward-mode AD): how ``W`` is
        computed (module note).
    """

    rtol: float = 1e-6
    atol: float = 1e-10
    max_steps: int = 4096
    jacobian_age: int = 50
    jacobian_rejects: int = 3
    jacobian: str = "differences"
    name: ClassVar[str] = "ros34pw2"

    def __check_init__(self):
        if self.jacobian not in JACOBIANS:
            raise ParameterError("jacobian", self.jacobian, " or ".join(f'"{j}"' for j in JACOBIANS))

    def init(self, plant, t0, x0, u, p):
        pat = block_pattern(plant, len(plant.states))
        x0 = jnp.asarray(x0, float)
        z, no, zx = jnp.zeros(()), jnp.asarray(False), jnp.zeros_like(x0)
        blk = tuple(jnp.zeros((pat.nb, pat.m, pat.m)) for _ in range(3))
        zi = jnp.asarray(0)
        return ROSWState(z, x0, zx, z, x0, zx, jnp.asarray(jnp.inf), (blk, zx), no, zi, zi, blk, z,
                         jnp.asarray(u, float), z, x0, no, zi, zi)

    def advance(self, plant, t0, dt, x, u, p, state):
        pat = block_pattern(plant, len(plant.states))
        f = lambda t, z: plant.f(t, z, u, p)  # noqa: E731
        t0 = jnp.asarray(t0, float)
        t1 = t0 + dt
        tol_t = 1e-12 * jnp.maximum(1.0, jnp.abs(t1))
        s = state
        cont = s.started & (s.t_out == t0) & jnp.all(s.x_out == x) & jnp.all(s.u == u)
        pick = lambda a, b: jnp.where(cont, a, b)  # noqa: E731
        # f at the start point: carried when the call continues the last one, else evaluated here
        fx = jax.lax.cond(cont, lambda: s.fx, lambda: f(t0, x))
        c = s._replace(t=pick(s.t, t0), x=pick(s.x, x), fx=fx, t_prev=pick(s.t_prev, t0), x_prev=pick(s.x_prev, x),
                       h=pick(s.h, jnp.minimum(s.h, dt)))
        c = (c, jnp.asarray(0))

        def cond(c):
            return (c[1] < self.max_steps) & (c[0].t < t1 - tol_t)

        def body(c):
            return self._step(f, pat, c[0], t1, cont), c[1] + 1

        c, i = jax.lax.while_loop(cond, body, c)
        done = c.t >= t1 - tol_t
        x1 = jnp.where(c.t > t1 + tol_t, _hermite(c.t_prev, c.x_prev, c.f_prev, c.t, c.x, c.fx, t1), c.x)
        x1 = plant.constrain(x1, p)
        new = c._replace(u=jnp.asarray(u, float), t_out=t1, x_out=x1, started=jnp.asarray(True),
                         n_steps=c.n_steps + i)
        return x1, new, jnp.where(done, SolverStatus.OK, SolverStatus.STEP_LIMIT).astype(jnp.int32)

    def _step(self, f, pat, c: ROSWState, t1, past):
        """One trial step; ``past``: the step may run past ``t1``."""
        need = ~c.w_ok | (c.w_age >= self.jacobian_age)
        W = jax.lax.cond(need, lambda: self._lin(f, c.t, c.x, c.fx, pat), lambda: c.W)
        hp = jnp.where(past, c.h, jnp.minimum(c.h, t1 - c.t))
        reuse = ~need & (c.h_fac > 0) & (hp >= c.h_fac) & (hp <= 1.5 * c.h_fac)
        hs = jnp.where(reuse, c.h_fac, hp)
        fac = jax.lax.cond(reuse, lambda: c.fac, lambda: _factor(W[0], hs * TAB.gamma, pat))
        y1, err, f1 = _stages(f, pat, c.t, c.x, c.fx, hs, fac, W[1])
        sc = self.atol + self.rtol * jnp.maximum(jnp.abs(c.x), jnp.abs(y1))
        en = jnp.sqrt(jnp.mean((err / sc) ** 2))
        en = jnp.where(jnp.isfinite(en) & jnp.all(jnp.isfinite(y1)), en, jnp.inf)
        ok = en <= 1.0
        g = jnp.clip(0.9 * jnp.maximum(en, 1e-10) ** (-1.0 / TAB.order), 0.2, 6.0)
        g = jnp.where(ok, g, jnp.minimum(g, 1.0))
        h_next = jnp.where(ok & (hs < c.h), jnp.maximum(c.h, hs * g), hs * g)
        age = jnp.where(need, 0, c.w_age)
        fails = jnp.where(ok, 0, jnp.where(need, 0, c.w_fails) + 1)
        keep = lambda new, old: jnp.where(ok, new, old)  # noqa: E731
        return c._replace(
            t=keep(c.t + hs, c.t), x=keep(y1, c.x), fx=keep(f1, c.fx), t_prev=keep(c.t, c.t_prev),
            x_prev=keep(c.x, c.x_prev), f_prev=keep(c.fx, c.f_prev), h=h_next, W=W,
            w_ok=ok | (age == 0) | (fails < self.jacobian_rejects), w_age=age + ok, w_fails=fails, fac=fac, h_fac=hs,
            n_jac=c.n_jac + need)


    def _lin(self, f, t, x, fx, pat):
        """``W`` at ``(t, x)`` (``fx = f(t, x)``): ``(blocks, ∂f/∂t)``."""
        if self.jacobian == "differences":
            return difference_blocks(f, t, x, fx, pat, max(self.atol / max(self.rtol, 1e-300), 1e-12))
        blocks, _, dfdt = linearize(f, t, x, pat)
        return blocks, dfdt


def _stages(f, pat, t, x, fx, h, fac, dfdt):
    """The four stages and ``f`` at the new point, as one loop: ``(x_new, err, f(t + h, x_new))``.

    ``fx = f(t, x)`` (carried from the previous step) is the first stage's right-hand side; iteration ``j``
    solves for ``K_j`` and evaluates ``f`` where stage ``j + 1`` needs it, the last one at ``x_new`` (``a`` of
    the row after the last stage is ``m``): four evaluations and four solves per step, no branch in the loop."""
    A, C, m, e, alpha, gammas = TAB.dense()
    s = TAB.stages
    A1 = jnp.asarray(np.vstack([A[1:], m]))  # the point of the next stage, then x_new = x + Σ m_j K_j
    al1 = jnp.asarray(np.append(alpha[1:], 1.0))
    C = jnp.asarray(C)
    g = jnp.asarray(gammas)

    def body(c, j):
        K, F = c
        rhs = F + (C[j] @ K) / h + (h * g[j]) * dfdt
        K = K.at[j].set(_solve(fac, rhs, pat, unroll=pat.nb <= UNROLL))
        return (K, f(t + al1[j] * h, x + A1[j] @ K)), None

    (K, f1), _ = jax.lax.scan(body, (jnp.zeros((s, x.shape[0])), fx), jnp.arange(s))
    return x + jnp.asarray(m) @ K, jnp.asarray(e) @ K, f1
