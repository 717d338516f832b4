"""Adaptive integration over one tick with diffrax: Tsit5 and Dopri5 (explicit), Kvaerno5 (implicit, stiff).

Each tick is its own initial-value problem on ``[t_n, t_{n+1}]`` with the inputs held, so no step straddles a
discontinuity. The first step size of a tick is the last accepted step of the previous one. A failure (step
limit, non-convergence) is returned as a status code rather than raised, so one failing design of a batch does
not abort the others; :func:`h2loop.sim.simulate` raises it for single runs.
"""

from __future__ import annotations

import diffrax
import jax.numpy as jnp

__all__ = ["adaptive_advance", "DIFFRAX_SOLVERS"]

DIFFRAX_SOLVERS = {"tsit5": diffrax.Tsit5, "dopri5": diffrax.Dopri5, "kvaerno5": diffrax.Kvaerno5}


def adaptive_advance(plant, method: str, rtol: float, atol: float, max_steps: int):
    """Return ``advance(t0, dt, x, u, p) -> (x1, status)`` using the diffrax solver named ``method``."""
    solver = DIFFRAX_SOLVERS[method]()
    term = diffrax.ODETerm(lambda t, x, args: plant.f(t, x, args[0], args[1]))
    controller = diffrax.PIDController(rtol=rtol, atol=atol)

    def advance(t0, dt, x, u, p):
        sol = diffrax.diffeqsolve(
            term, solver, t0=t0, t1=t0 + dt, dt0=dt, y0=x, args=(u, p),
            saveat=diffrax.SaveAt(t1=True), stepsize_controller=controller,
            max_steps=max_steps, throw=False,
        )
        x1 = plant.constrain(sol.ys[-1], p)
        status = jnp.where(sol.result == diffrax.RESULTS.successful, 0, 1).astype(jnp.int32)
        return x1, status

    return advance
