"""``ROS3``: the adaptive linearly implicit stiff solver (block Rosenbrock), its state carried across intervals.

Method: the validated tableau :data:`.tableau.ROS3_TABLEAU` with the block linear algebra of
:mod:`h2loop.sim.block_rosenbrock` (the plant's :meth:`~h2loop.core.AbstractPlant.block_structure`).
Step-size control: ``‖err‖ = rms(err / (atol + rtol max(|x|, |x_new|)))``, accept when ≤ 1, next
``h ← h · clip(0.9 ‖err‖^(−1/3), 0.2, 6)``; after a rejection the Jacobian at the same point is reused.

Carried state (``carry=True``), as CVODE carries its state across output times:

- the step size, from one interval to the next;
- when an interval *continues* the previous one (same start time, the state it returned, the same inputs),
  the integration goes on from where it stopped: steps may run past the interval's end, the state at the end
  is the cubic Hermite interpolant of the last step (from ``x`` and ``f`` at both ends, error O(h⁴) like the
  step's), and the Jacobian and ``f`` at the last point are reused. An interval with new inputs or a changed
  state restarts from ``(t0, x)`` and does not step past its end (the inputs may change again);
- ``carry=False`` restarts every interval with the whole interval as the first trial step.
"""

from __future__ import annotations

from typing import ClassVar, NamedTuple

import jax
import jax.numpy as jnp

from ...core.solver import AbstractSolver, SolverStatus
from ..block_rosenbrock import block_pattern, linearize, rosenbrock_step
from .tableau import ROS3_TABLEAU

__all__ = ["ROS3", "ROS3State"]


class ROS3State(NamedTuple):
    """What :class:`ROS3` carries between intervals."""

    t: jax.Array  # where the integration stands (may lie past the last interval's end)
    x: jax.Array
    lin: tuple  # (Jacobian blocks, f, ∂f/∂t) at (t, x) when lin_ok
    lin_ok: jax.Array
    t_prev: jax.Array  # start of the last accepted step (dense output on [t_prev, t])
    x_prev: jax.Array
    f_prev: jax.Array
    h: jax.Array  # next trial step
    u: jax.Array  # inputs of the last interval
    t_out: jax.Array  # end of the last interval and the state returned there
    x_out: jax.Array
    started: jax.Array
    n_steps: jax.Array  # steps tried so far (accepted and rejected), for diagnostics


class ROS3(AbstractSolver):
    """Adaptive Rosenbrock ROS3 (order 3, L-stable) with block substitution; for stiff plants.

    Parameters
    ----------
    rtol, atol : float
        Relative and absolute tolerances of the local error.
    max_steps : int
        Most steps within one interval before it reports :attr:`SolverStatus.STEP_LIMIT`.
    carry : bool
        Carry the step size, the Jacobian and the step past an interval's end across intervals (module note);
        ``False`` restarts each interval.
    """

    rtol: float = 1e-6
    atol: float = 1e-10
    max_steps: int = 4096
    carry: bool = True
    name: ClassVar[str] = "rosenbrock"

    def init(self, plant, t0, x0, u, p):
        pat = block_pattern(plant, len(plant.states))
        x0 = jnp.asarray(x0, float)
        z = jnp.zeros(())
        lin = (tuple(jnp.zeros((pat.nb, pat.m, pat.m)) for _ in range(3)), jnp.zeros_like(x0), jnp.zeros_like(x0))
        no = jnp.asarray(False)
        return ROS3State(z, x0, lin, no, z, x0, jnp.zeros_like(x0), jnp.asarray(jnp.inf), jnp.asarray(u, float), z,
                         x0, no, jnp.asarray(0))

    def advance(self, plant, t0, dt, x, u, p, state):
        pat = block_pattern(plant, len(plant.states))
        f = lambda t, z: plant.f(t, z, u, p)  # noqa: E731
        t0 = jnp.asarray(t0, float)
        t1 = t0 + dt
        tol_t = 1e-12 * jnp.maximum(1.0, jnp.abs(t1))
        s = state
        cont = jnp.asarray(self.carry) & s.started & (s.t_out == t0) & jnp.all(s.x_out == x) & jnp.all(s.u == u)
        pick = lambda a, b: jax.tree_util.tree_map(lambda p_, q: jnp.where(cont, p_, q), a, b)  # noqa: E731
        h0 = jnp.minimum(s.h, dt) if self.carry else jnp.asarray(dt, float)
        c = (pick(s.t, t0), pick(s.x, x), s.lin, cont & s.lin_ok, pick(s.t_prev, t0), pick(s.x_prev, x),
             s.f_prev, jnp.where(cont, s.h, h0), jnp.asarray(0))

        def need(c):  # f at a point past t1 is needed for the interpolant
            return ~c[3] & (c[0] > t1 + tol_t)

        def cond(c):
            return (c[8] < self.max_steps) & ((c[0] < t1 - tol_t) | need(c))

        def body(c):
            t, y, lin, ok, *rest = c
            lin = jax.lax.cond(ok, lambda: lin, lambda: linearize(f, t, y, pat))
            c = (t, y, lin, jnp.asarray(True), *rest)
            return jax.lax.cond(t < t1 - tol_t, lambda: self._step(f, pat, c, t1, cont), lambda: c)

        t, y, lin, lin_ok, t_prev, x_prev, f_prev, h, i = jax.lax.while_loop(cond, body, c)
        done = t >= t1 - tol_t
        x1 = jnp.where(t > t1 + tol_t, _hermite(t_prev, x_prev, f_prev, t, y, lin[1], t1), y)
        x1 = plant.constrain(x1, p)
        new = ROS3State(t, y, lin, lin_ok, t_prev, x_prev, f_prev, h, jnp.asarray(u, float), t1, x1,
                        jnp.asarray(True), s.n_steps + i)
        status = jnp.where(done, SolverStatus.OK, SolverStatus.STEP_LIMIT).astype(jnp.int32)
        return x1, new, status

    def _step(self, f, pat, c, t1, past):
        """One trial step from ``c``; ``past``: the step may run past ``t1``."""
        t, y, lin, _, t_prev, x_prev, f_prev, h, i = c
        hs = jnp.where(past, h, jnp.minimum(h, t1 - t))
        y1, err = rosenbrock_step(f, pat, ROS3_TABLEAU, t, y, hs, lin)
        sc = self.atol + self.rtol * jnp.maximum(jnp.abs(y), jnp.abs(y1))
        en = jnp.sqrt(jnp.mean((err / sc) ** 2))
        en = jnp.where(jnp.isfinite(en) & jnp.all(jnp.isfinite(y1)), en, jnp.inf)
        ok = en <= 1.0
        fac = jnp.clip(0.9 * jnp.maximum(en, 1e-10) ** (-1.0 / ROS3_TABLEAU.order), 0.2, 6.0)
        fac = jnp.where(ok, fac, jnp.minimum(fac, 1.0))
        # a step shortened to land on t1 and accepted says nothing against the longer proposal
        h_next = jnp.where(ok & (hs < h), jnp.maximum(h, hs * fac), hs * fac)
        keep = lambda new, old: jnp.where(ok, new, old)  # noqa: E731
        return (keep(t + hs, t), keep(y1, y), lin, ~ok, keep(t, t_prev), keep(y, x_prev), keep(lin[1], f_prev),
                h_next, i + 1)


def _hermite(ta, xa, fa, tb, xb, fb, t):
    """Cubic Hermite interpolant on ``[ta, tb]`` through ``(x, dx/dt)`` at both ends, evaluated at ``t``."""
    hs = tb - ta
    th = (t - ta) / hs
    h00 = (1 + 2 * th) * (1 - th) ** 2
    h10 = th * (1 - th) ** 2
    h01 = th**2 * (3 - 2 * th)
    h11 = th**2 * (th - 1)
    return h00 * xa + hs * (h10 * fa + h11 * fb) + h01 * xb
