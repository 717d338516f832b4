"""Weighted least squares by Levenberg-Marquardt (optimistix) in the bounded transform, with multistart.

The Jacobian of the residuals is taken in forward mode (``jax.jacfwd`` through the simulation): a fit has few
parameters and thousands of residuals, and on the 60 s bicycle ride with two free parameters the forward
Jacobian cost 0.17 s of CPU against 1.6 s for reverse mode's gradient of the scalar cost alone (reverse mode
stores every RK4 stage of every tick; benchmarks/bench_fit.py). A scenario on one of diffrax's adaptive
solvers is differentiated in reverse mode by default (``[options] gradient``, :mod:`.gradient`). Several starts
(a Latin hypercube within the bounds, the given start first) are solved at once under ``jax.vmap``; the best cost wins.
"""

from __future__ import annotations

import dataclasses

import jax
import jax.numpy as jnp
import numpy as np

from ..core.compiler import ENGINE_COMPILER_OPTIONS
from .problem import Problem

__all__ = ["Solution", "solve", "latin_hypercube"]


@dataclasses.dataclass(frozen=True)
class Solution:
    """The best start's answer: physical ``theta``, cost ``r.r``, iterations, status; all starts' costs; the
    residuals and their Jacobian at ``theta`` (for :mod:`.stats`)."""

    theta: np.ndarray
    cost: float
    iterations: int
    status: str
    starts: np.ndarray  # (n_starts, n) physical start points
    costs: np.ndarray  # (n_starts,) final cost of each start
    residuals: np.ndarray  # (m,) at theta
    jacobian: np.ndarray  # (m, n) d residuals / d theta (physical units) at theta


def latin_hypercube(problem: Problem, n: int, seed: int) -> np.ndarray:
    """``n`` start points in physical units: the given start, then ``n - 1`` from a Latin hypercube.

    Finite bounds are sampled uniformly between them (excluding the ends), an infinite side within two
    units of the internal variable around the start.
    """
    k = len(problem.keys)
    rng = np.random.default_rng(seed)
    m = n - 1
    pts = [problem.start]
    if m:
        u = (rng.permuted(np.tile(np.arange(m), (k, 1)), axis=1).T + rng.uniform(size=(m, k))) / m
        u = np.clip(u, 1e-6, 1 - 1e-6)
        tr = problem.transform
        z0 = tr.to_internal(problem.start)
        z_box = np.where(tr.kind == 0, np.log(u) - np.log1p(-u), z0 + 4.0 * (u - 0.5))
        pts.extend(np.asarray(tr.to_physical(jnp.asarray(z_box))))
    return np.asarray(pts, dtype=float)


def _status(result) -> str:
    import optimistix as optx

    if bool(result == optx.RESULTS.successful):
        return "converged"
    for name, text in (("nonlinear_max_steps_reached", "max_steps reached (raise [options] max_steps, or "
                        "start closer)"), ("nonlinear_divergence", "failed: the iteration diverged"),
                       ("singular", "failed: a singular linear system (parameters the data do not determine)"),
                       ("nonfinite", "failed: non-finite residuals (the simulation failed at the trial values)")):
        if bool(result == getattr(optx.RESULTS, name)):
            return text
    return "failed: the optimiser stopped without converging"


def solve(problem: Problem, starts: int = 1, seed: int = 0, max_steps: int = 200, rtol: float = 1e-8,
          atol: float = 1e-10) -> Solution:
    """Minimise ``sum(r**2)`` over the free parameters from ``starts`` start points; the best one is returned."""
    import optimistix as optx

    solver = optx.LevenbergMarquardt(rtol=rtol, atol=atol)
    x0 = latin_hypercube(problem, starts, seed)
    z0 = jnp.asarray(problem.transform.to_internal(x0))

    def one(z):
        sol = optx.least_squares(problem.residuals_z, solver, z, options={"jac": "fwd"}, max_steps=max_steps,
                                 throw=False)
        J, r = jax.jacfwd(lambda x: _twice(problem.residuals_z(x)), has_aux=True)(sol.value)
        J = J / jax.vmap(jax.grad(problem.transform.to_physical_1))(sol.value, jnp.arange(len(z)))
        return sol.value, jnp.sum(r * r), sol.stats["num_steps"], sol.result, r, J

    # compiled as the engine compiles a run (its gradient of a 120 s bicycle run: 4.2x against 4.9x the forward
    # run with XLA's default emitter; benchmarks/bench_fit.py)
    z, cost, steps, result, r, J = jax.jit(jax.vmap(one), compiler_options=ENGINE_COMPILER_OPTIONS)(z0)
    cost = np.asarray(cost)
    best = int(np.nanargmin(np.where(np.isfinite(cost), cost, np.inf)))
    theta = np.asarray(problem.transform.to_physical(z[best]))
    res_best = jax.tree_util.tree_map(lambda a: a[best], result)
    return Solution(theta, float(cost[best]), int(np.asarray(steps)[best]), _status(res_best), x0, cost,
                    np.asarray(r[best]), np.asarray(J[best]))


def _twice(r):
    return r, r
