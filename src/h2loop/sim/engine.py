"""The hybrid loop: discrete controllers with zero-order hold over a continuous plant.

At every base tick ``t_n = n·T``:

1. the scenario's signals are sampled, ``r_n``;
2. the plant is measured with the inputs still held from the previous tick, ``y_n = (x_n, g(t_n, x_n, u_{n-1}))``;
3. each controller whose sample time divides ``n`` steps, in the given order (later ones see the outputs of
   earlier ones among ``r``); the others hold their outputs;
4. the plant inputs ``u_n`` are assembled by name (controller outputs, else signals) and held on
   ``[t_n, t_{n+1})``; the sample ``(t_n, x_n, u_n, g(t_n, x_n, u_n), ...)`` is logged (``t_n⁺``);
5. the plant is integrated to ``t_{n+1}``.

Ticks run under ``lax.scan`` (in small blocks, see :func:`_ticks_per_block`); the last tick ``n = N`` updates and
logs without integrating.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp

from ..core import fastmath
from .plan import Plan
from .rk4 import rk4_advance

__all__ = ["run"]

STATUS_MESSAGES = {
    0: "ok",
    1: "the solver failed (step limit or no convergence): try a smaller step, looser tolerances or a larger "
       "simulation.max_steps",
    2: "the state became NaN or infinite: check the parameters and initial state",
}


def _advance(plant, plan: Plan, signals):
    if plan.method == "cosim":  # the plant's own tick scheme, sampling the scenario's signals at its own rates
        return plant.tick_advance(signals, plan.batched)
    main = (plan.method, plan.steps_per_tick, plan.rtol, plan.atol, plan.max_steps)
    if plan.groups:  # multirate: each group of components with its own solver (see .multirate)
        from .multirate import multirate_advance

        return multirate_advance(plant, plan.groups,
                                 lambda g, o: _solver(g, main if o is None else o, plan.batched))
    return _solver(plant, main, plan.batched)


def _solver(plant, opts, batched):
    method, steps_per_tick, rtol, atol, max_steps = opts
    if method == "rk4":
        return rk4_advance(plant, steps_per_tick, pack_invariants=not batched)
    if method == "rosenbrock":
        from .block_rosenbrock import block_rosenbrock_advance

        return block_rosenbrock_advance(plant, rtol, atol, max_steps)
    from .adaptive import adaptive_advance  # diffrax is imported only when an adaptive solver is used

    return adaptive_advance(plant, method, rtol, atol, max_steps)


def run(plant, controllers, signals, pp, cps, plan: Plan):
    """Run one simulation; return ``(rows, status, fail_tick)`` with ``rows`` of shape (n_logs + 1, n_cols).

    Traced with the vectorisable ``log``/``cos`` of :mod:`h2loop.core.fastmath` when ``plan.batched``.
    """
    with fastmath.vector_math(plan.batched):
        return _run(plant, controllers, signals, pp, cps, plan)


def _run(plant, controllers, signals, pp, cps, plan: Plan):
    advance = _advance(plant, plan, signals)
    tick = plan.tick
    state_names = [v.name for v in plant.states]
    output_names = [v.name for v in plant.outputs]
    input_names = plan.input_names

    def sample_signals(t):
        return {name: signals[name](t) for name in plan.signal_names}

    def measure(t, x, u):
        y = dict(zip(state_names, x, strict=True))
        out = plant.g(t, x, u, pp)
        y.update(zip(output_names, out, strict=True))
        return y, out

    def update(n, x, u_prev, held, cstates):
        t = n * tick
        r = sample_signals(t)
        y, _ = measure(t, x, u_prev)
        bus = dict(r)
        new_held, new_states = [], []
        for i, c in enumerate(controllers):
            u_i, s_i = c.step(t, y, bus, cstates[i], cps[i])
            u_i = {v.name: jnp.asarray(u_i[v.name], dtype=float) for v in c.outputs}
            if plan.multiples[i] > 1:
                active = (n % plan.multiples[i]) == 0
                def hold(a, b, active=active):
                    return jnp.where(active, a, b)

                u_i = jax.tree_util.tree_map(hold, u_i, held[i])
                s_i = jax.tree_util.tree_map(hold, s_i, cstates[i])
            bus.update(u_i)
            new_held.append(u_i)
            new_states.append(s_i)
        u = jnp.stack([bus[name] for name in input_names]) if input_names else jnp.zeros((0,))
        _, out = measure(t, x, u)
        extra = [bus[key] for key in plan.extra_keys]
        row = jnp.concatenate([jnp.reshape(t, (1,)), x, u, out, jnp.asarray(extra, dtype=float).reshape(-1)])
        return u, new_held, new_states, row

    # Fixed-step RK4 cannot fail by itself, so with every tick logged the finiteness of the state is checked
    # on the logged rows after the loop (row k holds x_k) instead of inside every tick.
    check_rows = plan.method == "rk4" and plan.log_every == 1 and not plan.groups

    def tick_fn(carry, n):
        if check_rows:
            x, u_prev, held, cstates = carry
        else:
            x, u_prev, held, cstates, status, fail = carry
        u, held, cstates, row = update(n, x, u_prev, held, cstates)
        x1, st = advance(n * tick, tick, x, u, pp)
        if check_rows:
            return (x1, u, held, cstates), row
        st = jnp.maximum(st, jnp.where(jnp.all(jnp.isfinite(x1)), 0, 2).astype(jnp.int32))
        fail = jnp.where((fail < 0) & (st > 0), n, fail).astype(jnp.int32)
        return (x1, u, held, cstates, jnp.maximum(status, st), fail), row

    x0 = plant.initial_state(pp)
    x0 = jnp.asarray(x0, dtype=float)
    for idx, value in plan.initial:
        x0 = x0.at[idx].set(value)
    held0 = [c.initial_output(cp) for c, cp in zip(controllers, cps, strict=True)]
    held0 = [{v.name: jnp.asarray(h[v.name], dtype=float) for v in c.outputs}
             for c, h in zip(controllers, held0, strict=True)]
    cstates0 = [c.init(cp) for c, cp in zip(controllers, cps, strict=True)]
    bus0 = sample_signals(jnp.zeros(()))
    for h in held0:
        bus0.update(h)
    u0 = jnp.stack([jnp.asarray(bus0[name], dtype=float) for name in input_names]) if input_names \
        else jnp.zeros((0,))
    carry = (x0, u0, held0, cstates0)
    if not check_rows:
        carry += (jnp.zeros((), jnp.int32), jnp.asarray(-1, jnp.int32))

    L = plan.log_every
    n_blocks = plan.n_ticks // L
    B = _ticks_per_block(plan)
    if L == 1 and B:
        def ticks(carry, b):
            return jax.lax.scan(tick_fn, carry, b * B + jnp.arange(B))

        carry, rows = jax.lax.scan(ticks, carry, jnp.arange(plan.n_ticks // B))
        rows = rows.reshape(plan.n_ticks, len(plan.columns))
    elif L == 1:
        carry, rows = jax.lax.scan(tick_fn, carry, jnp.arange(plan.n_ticks))
    else:
        def block(carry, b):
            def inner(c, j):
                c2, row = tick_fn(c[0], b * L + j)
                return (c2, jnp.where(j == 0, row, c[1])), None

            (carry, row), _ = jax.lax.scan(inner, (carry, jnp.zeros(len(plan.columns))), jnp.arange(L))
            return carry, row

        carry, rows = jax.lax.scan(block, carry, jnp.arange(n_blocks))
    x, u_prev, held, cstates = carry[:4]
    *_, last = update(jnp.asarray(plan.n_ticks), x, u_prev, held, cstates)
    rows = jnp.concatenate([rows, last[None, :]], axis=0)
    if check_rows:
        bad = ~jnp.all(jnp.isfinite(rows[1:, 1:1 + len(state_names)]), axis=1)
        status = jnp.zeros((), jnp.int32)
        fail = jnp.where(jnp.any(bad), jnp.argmax(bad), -1).astype(jnp.int32)
    else:
        status, fail = carry[4:]
    status = jnp.maximum(status, jnp.where(jnp.all(jnp.isfinite(rows)), 0, 2).astype(jnp.int32))
    return rows, status, fail


def _ticks_per_block(plan: Plan) -> int:
    """Ticks per inner loop whose logged rows fit in 512 bytes (0: a row alone is larger).

    Performance note (XLA on CPU): the thunk executor runs a loop body's kernels one after another on the
    calling thread only when every buffer it touches is at most 512 bytes (or it has at most 8 kernels);
    otherwise it dispatches them to the thread pool, which costs more than the small kernels themselves. A
    tick that writes into the whole table of logged rows is such a body, so the ticks run in blocks of ``B``
    whose rows (``B × n_cols`` numbers) stay under that size, and the blocks' small loop writes them.
    """
    cap = 512 // (8 * len(plan.columns))
    for b in range(min(cap, plan.n_ticks), 0, -1):
        if plan.n_ticks % b == 0:
            return b
    return 0
