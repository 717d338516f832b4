"""Classical fixed-step Runge-Kutta (RK4) over one tick.

A tick of length ``T`` is split into ``m = round(T / h)`` equal steps (so the step never straddles a tick).
After each step the plant's ``constrain`` projection is applied. Global error is O(h⁴).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp

__all__ = ["rk4_advance"]


def rk4_advance(plant, steps_per_tick: int, unroll: int = 1):
    """Return ``advance(t0, dt, x, u, p) -> (x1, status)`` integrating ``plant.f`` over ``[t0, t0 + dt]``."""
    m = int(steps_per_tick)

    def advance(t0, dt, x, u, p):
        h = dt / m

        def body(j, x):
            t = t0 + j * h
            k1 = plant.f(t, x, u, p)
            k2 = plant.f(t + 0.5 * h, x + 0.5 * h * k1, u, p)
            k3 = plant.f(t + 0.5 * h, x + 0.5 * h * k2, u, p)
            k4 = plant.f(t + h, x + h * k3, u, p)
            x = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
            return plant.constrain(x, p)

        x1 = jax.lax.fori_loop(0, m, body, x, unroll=min(unroll, m))
        return x1, jnp.zeros((), dtype=jnp.int32)

    return advance
