"""Classical fixed-step Runge-Kutta (RK4) over one tick.

A tick of length ``T`` is split into ``m = round(T / h)`` equal steps (so the step never straddles a tick).
After each step the plant's ``constrain`` projection is applied. Global error is O(h⁴).

Performance note (XLA on CPU): the ``m`` steps of a tick run as their own small loop, never unrolled into the
tick. That loop's body holds only small buffers, so XLA's thunk executor runs it sequentially on the calling
thread; unrolled into the tick (whose body also writes the large buffer of logged rows) the same kernels were
dispatched one by one to the thread pool, which cost 3-5 times more than the arithmetic (the 120 s bicycle
scenario: 340 ms and 6 s of compilation before, 90 ms and 1.5 s after; the 4-state engine benchmark: 0.62 to
0.12 µs per step).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp

from .hoist import split

__all__ = ["rk4_advance"]


def rk4_advance(plant, steps_per_tick: int, pack_invariants: bool = True, pack: int = 0):
    """Return ``advance(t0, dt, x, u, p) -> (x1, status)`` integrating ``plant.f`` over ``[t0, t0 + dt]``.

    Parameters
    ----------
    plant : AbstractPlant
    steps_per_tick : int
        Number ``m`` of equal RK4 steps per tick (the loop is not unrolled: see the module note).
    pack_invariants : bool
        Evaluate what depends only on the parameters and the held inputs once per tick, packed into one
        vector (:func:`.hoist.split`); otherwise XLA hoists it by itself.
    pack : int
        At most this many numbers per packed vector (0: one vector).
    """
    m = int(steps_per_tick)

    def advance(t0, dt, x, u, p):
        h = dt / m
        # what depends only on (p, u) is computed once per tick, packed in one vector (see .hoist)
        if pack_invariants:
            pre, post = split(lambda inv, var: plant.f(var[0], var[1], inv[1], inv[0]), (p, u), (t0, x),
                              pack or None)
            c = pre((p, u))

            def f(t, x):
                return post(c, (t, x))
        else:
            def f(t, x):
                return plant.f(t, x, u, p)

        def body(j, x):
            t = t0 + j * h
            k1 = f(t, x)
            k2 = f(t + 0.5 * h, x + 0.5 * h * k1)
            k3 = f(t + 0.5 * h, x + 0.5 * h * k2)
            k4 = f(t + h, x + h * k3)
            x = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
            return plant.constrain(x, p)

        x1 = jax.lax.fori_loop(0, m, body, x)
        return x1, jnp.zeros((), dtype=jnp.int32)

    return advance
